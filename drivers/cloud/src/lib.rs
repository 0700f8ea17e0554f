//! Point-cloud files, read and written in one place: PCD v0.7 (`ascii`, `binary`,
//! `binary_compressed`; organised or not; `VIEWPOINT`) and PLY (`ascii`,
//! `binary_little_endian`, `binary_big_endian`). `rosie perceive` reads users' captures with it,
//! `rosie sim frame` writes the simulated camera's frames, perception writes its clusters.
//!
//! ```
//! use rosie_cloud::parse_cloud;
//!
//! let pcd = "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 2\nHEIGHT 1\nDATA ascii\n\
//!            0 0 1\n0.1 0 1\n";
//! let cloud = parse_cloud(pcd.as_bytes(), "two.pcd")?;
//! assert_eq!(cloud.points, [[0.0, 0.0, 1.0], [0.1, 0.0, 1.0]]);
//! // 10^11 points announced, none there: an error, not a 1.2 TB allocation.
//! let big = "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 100000000000\nDATA binary\n";
//! let e = parse_cloud(big.as_bytes(), "big.pcd").unwrap_err();
//! assert!(e.to_string().starts_with("big.pcd: byte 66: the file ends"), "{e}");
//! # Ok::<(), rosie_cloud::ReadError>(())
//! ```
//!
//! # Hostile input
//!
//! A cloud file is input from anywhere, so no input panics, aborts, hangs or makes the reader
//! allocate more than a small multiple of the file's length. Files are read only when they are
//! regular files, and at most [`ReadOptions::max_bytes`] of them ([`DEFAULT_MAX_BYTES`], 1 GiB;
//! `/dev/zero` or a FIFO is an error at once). Every size a header gives (WIDTH x HEIGHT,
//! POINTS, SIZE x COUNT, the record size, PLY element counts x property sizes, the two sizes of
//! a compressed block) is computed with checked arithmetic and held against the bytes actually
//! left in the file before room is made for a single point. Every error is a [`ReadError`] that
//! names the file, the line or byte offset, and what is wrong. `tests/mutated_files.rs` feeds
//! the reader mutated bytes of valid files of every kind; the inputs that once failed are in
//! `tests/corpus/`.
//!
//! # Why our own reader
//!
//! A reader is a few hundred lines, and the crates are worse at the one thing that matters here:
//! - `pcd-rs` 0.13 panics on a 200-byte `binary_compressed` PCD whose uncompressed size is
//!   below POINTS x record size, and allocates from an unchecked header field (its LZF decoder
//!   makes a zeroed buffer of the file's announced uncompressed size before reading a byte of
//!   the block). It reads no PLY, which `rosie perceive` needs as well. (Found when the reader
//!   was chosen; pcd-rs is not a dependency, so nothing here re-runs it.)
//! - the `lzf` crate (for `binary_compressed`) is deprecated; our decoder ([`lzf`]) is 60
//!   lines and bounds its output by the announced size and the input's length.
//!
//! What it cost us not to harden, measured on the reader this crate replaced
//! (`skills/src/perception/cloud_io.rs` at commit 6795bda, given the inputs that
//! `tests/hostile_inputs.rs` now builds; history, not re-measured since): a 100-byte PCD announcing 10^12 points aborted the
//! process asking for 32 TB, WIDTH x HEIGHT past 2^64 and `COUNT 0` panicked, 20 MB of newlines
//! took 650 MB of memory, and `rosie perceive /dev/zero` grew until the machine ran out of
//! memory. Each is now a regression test in `tests/hostile_inputs.rs`.

#![deny(missing_docs)]

mod ascii;
mod binary;
mod cloud;
mod compressed;
mod error;
mod file;
mod header;
mod labelled;
mod layout;
pub mod lzf;
mod pcd;
mod ply;
mod read;
mod write;

pub use cloud::CloudFile;
pub use error::{Place, ReadError, WriteError};
pub use labelled::{PointLabel, object_colour, write_labelled_ply};
pub use read::{DEFAULT_MAX_BYTES, Format, ReadOptions, parse_cloud, read_cloud};
pub use write::{Column, PointTable, Values, write_pcd, write_ply};
