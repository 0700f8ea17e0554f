//! Reading a recording's records in file order, with every length the file states bounded
//! before anything is allocated for it: the one reader for files that may be cut or corrupt
//! (`recover`, `read_messages`). The `mcap` crate's `MessageStream` trusts a record's length
//! field and allocates what it says (a flipped byte asked for 54 TB and aborted the process).

use std::fs::File;
use std::io::Read;
use std::path::Path;

use mcap::records::Record;
use mcap::sans_io::{LinearReadEvent, LinearReader, LinearReaderOptions};

use crate::error::RecordError;

/// The longest record (or decompressed chunk) read: 256 MiB. No record our writer makes comes
/// near it: chunks close at 1 MiB, a camera frame is under 1 MiB.
pub const MAX_RECORD: usize = 256 << 20;

/// Call `visit` with each record of the file at `path`, in order, until the file ends, a record
/// cannot be read, or `visit` refuses one. Returns why it stopped early (`None`: the file was
/// read to its end).
pub(crate) fn for_each_record(
    path: &Path,
    mut visit: impl FnMut(Record<'_>) -> Result<(), String>,
) -> Result<Option<String>, RecordError> {
    let io = |source| RecordError::Io {
        path: path.to_path_buf(),
        source,
    };
    let mut file = File::open(path).map_err(io)?;
    let mut reader = LinearReader::new_with_options(
        LinearReaderOptions::default().with_record_length_limit(MAX_RECORD),
    );
    while let Some(event) = reader.next_event() {
        match event {
            Ok(LinearReadEvent::ReadRequest(need)) => {
                let n = file.read(reader.insert(need)).map_err(io)?;
                reader.notify_read(n);
            }
            Ok(LinearReadEvent::Record { opcode, data }) => {
                let record = match mcap::parse_record(opcode, data) {
                    Ok(r) => r,
                    Err(e) => return Ok(Some(e.to_string())),
                };
                if let Err(why) = visit(record) {
                    return Ok(Some(why));
                }
            }
            Err(e) => return Ok(Some(e.to_string())),
        }
    }
    Ok(None)
}
