//! Mutated bytes of valid files of every kind (PCD ascii, ascii unorganised, binary,
//! binary_compressed; PLY ascii, binary little- and big-endian) fed to the reader: bit flips,
//! byte insertions and deletions, header numbers changed (huge, zero, negative, past 2^64),
//! the compressed block's sizes changed, truncation. Whatever comes in, the reader returns: a
//! cloud whose shape holds together, or an error that names the file and a place inside it.
//! Never a panic, an abort or an allocation out of proportion to the input (a tracking
//! allocator checks every case).
//!
//! `PROPTEST_CASES` sets the number of cases (default 32768, about a second in the dev profile).
//! An input that takes more than 10 s fails as a hang.
//! Inputs that once failed are kept in `tests/corpus/` and read first.

mod common;

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Mutex, MutexGuard, OnceLock};

use proptest::prelude::*;
use rosie_cloud::{Place, ReadError, parse_cloud};

/// Records the largest single allocation; refuses anything above 1 GiB outright (the process
/// then aborts, which fails the run loudly).
struct Tracking;

static LARGEST: AtomicUsize = AtomicUsize::new(0);
const HARD_CAP: usize = 1 << 30;

unsafe impl GlobalAlloc for Tracking {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        LARGEST.fetch_max(layout.size(), Ordering::Relaxed);
        if layout.size() > HARD_CAP {
            return std::ptr::null_mut();
        }
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        LARGEST.fetch_max(layout.size(), Ordering::Relaxed);
        if layout.size() > HARD_CAP {
            return std::ptr::null_mut();
        }
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        LARGEST.fetch_max(new_size, Ordering::Relaxed);
        if new_size > HARD_CAP {
            return std::ptr::null_mut();
        }
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static ALLOCATOR: Tracking = Tracking;

/// One test at a time (each holds this while it reads, and while it fails: a panic's backtrace
/// takes megabytes), so the largest allocation seen is the reader's.
static SERIAL: Mutex<()> = Mutex::new(());

fn serial() -> MutexGuard<'static, ()> {
    SERIAL.lock().unwrap_or_else(|e| e.into_inner())
}

/// What the reader may allocate at most, in one piece, for `len` bytes of input: an expanded
/// LZF block (at most 88 bytes per input byte) or the points made from it (16 bytes per point,
/// a point takes at least 3 of those bytes: 470 per input byte), and a mebibyte for the rest.
fn allowed(len: usize) -> usize {
    480 * len + (1 << 20)
}

/// Reads `bytes` and checks whatever comes back.
fn check(name: &str, bytes: &[u8]) -> Result<(), String> {
    LARGEST.store(0, Ordering::Relaxed);
    let result = parse_cloud(bytes, name);
    let largest = LARGEST.load(Ordering::Relaxed);
    if largest > allowed(bytes.len()) {
        return Err(format!(
            "{name}: allocated {largest} bytes for {} of input",
            bytes.len()
        ));
    }
    let lines = bytes.iter().filter(|&&b| b == b'\n').count() + 1;
    match result {
        Ok(c) => {
            if c.width.checked_mul(c.height) != Some(c.points.len()) {
                return Err(format!(
                    "{name}: {} x {} but {} points",
                    c.width,
                    c.height,
                    c.points.len()
                ));
            }
            if c.confidence
                .as_ref()
                .is_some_and(|v| v.len() != c.points.len())
            {
                return Err(format!("{name}: confidence of the wrong length"));
            }
            if c.amplitude
                .as_ref()
                .is_some_and(|v| v.len() != c.points.len())
            {
                return Err(format!("{name}: amplitude of the wrong length"));
            }
            if c.viewpoint_values
                .as_ref()
                .is_some_and(|v| v.iter().any(|x| !x.is_finite()))
            {
                return Err(format!("{name}: viewpoint values that are not finite"));
            }
            let finite = |v: &nalgebra::Isometry3<f64>| {
                v.translation.vector.iter().all(|x| x.is_finite())
                    && v.rotation.coords.iter().all(|x| x.is_finite())
            };
            if c.viewpoint.as_ref().is_some_and(|v| !finite(v)) {
                return Err(format!("{name}: a viewpoint that is not finite"));
            }
        }
        Err(e) => {
            let text = e.to_string();
            if !text.starts_with(name) || text.len() > 600 || text.contains(char::is_control) {
                return Err(format!("{name}: a bad message: {text}"));
            }
            let inside = match &e {
                ReadError::Header { line, .. } => *line <= lines,
                ReadError::Data {
                    at: Place::Line(l), ..
                } => *l <= lines,
                ReadError::Data {
                    at: Place::Byte(b), ..
                } => *b <= bytes.len(),
                ReadError::Compressed { offset, .. } => *offset <= bytes.len(),
                ReadError::UnknownFormat { .. } => true,
                other => return Err(format!("{name}: an error bytes cannot give: {other}")),
            };
            if !inside {
                return Err(format!("{name}: a place outside the file: {text}"));
            }
        }
    }
    Ok(())
}

/// One change to a file's bytes. Positions are taken modulo the length.
#[derive(Debug, Clone)]
enum Mutation {
    Flip {
        at: usize,
        bit: u8,
    },
    Insert {
        at: usize,
        bytes: Vec<u8>,
    },
    Delete {
        at: usize,
        len: usize,
    },
    Duplicate {
        at: usize,
        len: usize,
    },
    Truncate {
        keep: usize,
    },
    /// Replace the `nth` run of digits (in the header, or anywhere) with `with`.
    Number {
        header: bool,
        nth: usize,
        with: String,
    },
    /// Overwrite the compressed block's first (0) or second (1) size word.
    SizeWord {
        which: usize,
        value: u32,
    },
}

fn number_text() -> impl Strategy<Value = String> {
    prop_oneof![
        prop::sample::select(vec![
            "0",
            "1",
            "-1",
            "-0",
            "2",
            "3",
            "7",
            "8",
            "4294967295",
            "4294967296",
            "9223372036854775807",
            "18446744073709551615",
            "18446744073709551616",
            "1537228672809129302",
            "357913941",
            "99999999999999999999999999999",
            "1e308",
            "nan",
            "",
            "+3",
            "0x10",
        ])
        .prop_map(str::to_string),
        any::<u64>().prop_map(|v| v.to_string()),
        any::<i64>().prop_map(|v| v.to_string()),
        (0u64..100_000).prop_map(|v| v.to_string()),
    ]
}

fn size_word() -> impl Strategy<Value = u32> {
    prop_oneof![
        prop::sample::select(vec![0u32, 1, 4, 8, 12, 200, 65536, u32::MAX, u32::MAX - 3]),
        any::<u32>(),
        0u32..2000,
    ]
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        3 => (any::<usize>(), 0u8..8).prop_map(|(at, bit)| Mutation::Flip { at, bit }),
        2 => (any::<usize>(), prop::collection::vec(any::<u8>(), 1..8))
            .prop_map(|(at, bytes)| Mutation::Insert { at, bytes }),
        1 => (any::<usize>(), prop::sample::select(vec![b"\n".to_vec(), b" ".to_vec(), b"#".to_vec(), b"\0".to_vec()]))
            .prop_map(|(at, bytes)| Mutation::Insert { at, bytes }),
        2 => (any::<usize>(), 1usize..16).prop_map(|(at, len)| Mutation::Delete { at, len }),
        1 => (any::<usize>(), 1usize..64).prop_map(|(at, len)| Mutation::Duplicate { at, len }),
        2 => any::<usize>().prop_map(|keep| Mutation::Truncate { keep }),
        5 => (prop::bool::weighted(0.8), any::<usize>(), number_text())
            .prop_map(|(header, nth, with)| Mutation::Number { header, nth, with }),
        2 => (0usize..2, size_word()).prop_map(|(which, value)| Mutation::SizeWord { which, value }),
    ]
}

/// Where the header ends (after the `DATA` or `end_header` line), or the whole file.
fn header_end(b: &[u8]) -> usize {
    for key in [&b"\nDATA"[..], b"end_header"] {
        if let Some(p) = b.windows(key.len()).position(|w| w == key) {
            return b[p + 1..]
                .iter()
                .position(|&c| c == b'\n')
                .map_or(b.len(), |e| p + 1 + e + 1);
        }
    }
    b.len()
}

fn apply(b: &mut Vec<u8>, m: &Mutation) {
    let len = b.len();
    let at = |p: usize| if len == 0 { 0 } else { p % len };
    match m {
        Mutation::Flip { at: p, bit } => {
            if len > 0 {
                b[at(*p)] ^= 1 << bit;
            }
        }
        Mutation::Insert { at: p, bytes } => {
            let p = if len == 0 { 0 } else { p % (len + 1) };
            b.splice(p..p, bytes.iter().copied());
        }
        Mutation::Delete { at: p, len: n } => {
            let p = at(*p);
            b.drain(p..(p + n).min(len));
        }
        Mutation::Duplicate { at: p, len: n } => {
            let p = at(*p);
            let piece = b[p..(p + n).min(len)].to_vec();
            b.splice(p..p, piece);
        }
        Mutation::Truncate { keep } => b.truncate(if len == 0 { 0 } else { keep % len }),
        Mutation::Number { header, nth, with } => {
            let end = if *header { header_end(b) } else { len };
            let mut runs = Vec::new();
            let mut i = 0;
            while i < end {
                if b[i].is_ascii_digit() {
                    let s = i;
                    while i < end && b[i].is_ascii_digit() {
                        i += 1;
                    }
                    runs.push(s..i);
                } else {
                    i += 1;
                }
            }
            if !runs.is_empty() {
                let r = runs[nth % runs.len()].clone();
                b.splice(r, with.bytes());
            }
        }
        Mutation::SizeWord { which, value } => {
            let p = header_end(b) + 4 * which;
            if p + 4 <= b.len() {
                b[p..p + 4].copy_from_slice(&value.to_le_bytes());
            }
        }
    }
}

fn cases() -> u32 {
    std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(32768)
}

#[test]
fn the_valid_seeds_are_read() {
    let _one = serial();
    for (name, bytes) in common::seeds() {
        check(name, &bytes).unwrap();
        assert!(parse_cloud(&bytes, name).is_ok(), "{name}");
    }
}

#[test]
fn every_input_that_once_failed_is_refused_or_read_safely() {
    let _one = serial();
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/corpus");
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        if name.ends_with(".md") {
            continue;
        }
        let bytes = std::fs::read(&path).unwrap();
        check(&name, &bytes).unwrap();
        n += 1;
    }
    assert!(n > 0, "no corpus in {}", dir.display());
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: cases(),
        failure_persistence: None,
        // The per-input time limit: each case runs on its own thread, and one that takes longer
        // fails as a hang (a bound for hangs, far above any real read's time; not a benchmark).
        timeout: 10_000,
        ..ProptestConfig::default()
    })]

    #[test]
    fn mutated_files_are_refused_or_read_safely(
        seed in 0usize..7,
        mutations in prop::collection::vec(mutation(), 1..6),
    ) {
        static SEEDS: OnceLock<Vec<(&'static str, Vec<u8>)>> = OnceLock::new();
        let seeds = SEEDS.get_or_init(common::seeds);
        let (name, mut bytes) = seeds[seed % seeds.len()].clone();
        for m in &mutations {
            apply(&mut bytes, m);
        }
        let _one = serial();
        if let Err(e) = check(name, &bytes) {
            return Err(TestCaseError::fail(format!("{e}\ninput: {bytes:?}")));
        }
    }
}

#[test]
fn a_header_line_that_is_not_text_costs_no_copy_of_its_length() {
    let _serial = serial();
    for head in [
        &b"# .PCD v0.7\nVERSION "[..],
        &b"ply\nformat ascii 1.0\ncomment "[..],
    ] {
        let mut bytes = head.to_vec();
        bytes.extend(std::iter::repeat_n(0xFFu8, 8 << 20));
        LARGEST.store(0, Ordering::Relaxed);
        let _ = parse_cloud(&bytes, "bad-line");
        let largest = LARGEST.load(Ordering::Relaxed);
        assert!(
            largest < 1 << 20,
            "allocated {largest} bytes for an 8 MiB line"
        );
    }
}
