//! Everything the commands print on stdout goes through here.
//!
//! Rust ignores SIGPIPE, so writing to a closed pipe (`rosie show t.yaml | head -1`) fails with
//! `EPIPE`, and `println!` panics on that error. A closed stdout only means the reader has seen
//! enough: [`out!`] and [`outln!`] return [`OutputError::Closed`] instead, the command stops at
//! once through `?`, and `main` ends quietly with exit code 0. Any other write error (a full
//! disk) is an error like any other.

use std::fmt;
use std::io::{self, Write};

/// Why the output could not be written.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// The reader closed stdout: not a failure, the command just stops.
    #[error("stdout is closed")]
    Closed,
    /// Any other write error.
    #[error("cannot write to stdout: {0}")]
    Io(io::Error),
}

impl From<io::Error> for OutputError {
    fn from(e: io::Error) -> Self {
        if e.kind() == io::ErrorKind::BrokenPipe {
            OutputError::Closed
        } else {
            OutputError::Io(e)
        }
    }
}

/// Writes to the locked stdout; use [`out!`] and [`outln!`].
pub fn print(args: fmt::Arguments<'_>) -> Result<(), OutputError> {
    io::stdout().lock().write_fmt(args)?;
    Ok(())
}

/// Flushes what is buffered (a last line without a newline); `main` calls it once at the end so
/// a failure to write is seen there rather than lost at exit.
pub fn flush() -> Result<(), OutputError> {
    io::stdout().lock().flush()?;
    Ok(())
}

/// Is this error a closed stdout (however it got here), which ends a command with exit 0?
pub fn is_closed(e: &(dyn std::error::Error + 'static)) -> bool {
    if let Some(o) = e.downcast_ref::<OutputError>() {
        return matches!(o, OutputError::Closed);
    }
    e.downcast_ref::<io::Error>()
        .is_some_and(|e| e.kind() == io::ErrorKind::BrokenPipe)
}

/// `print!` that returns [`OutputError`] instead of panicking.
macro_rules! out {
    ($($arg:tt)*) => {
        $crate::output::print(format_args!($($arg)*))
    };
}

/// `println!` that returns [`OutputError`] instead of panicking.
macro_rules! outln {
    ($($arg:tt)*) => {
        $crate::output::print(format_args!("{}\n", format_args!($($arg)*)))
    };
}

/// `eprintln!` that cannot panic: a closed stderr (`rosie validate x 2>&1 | head -1`) leaves
/// nowhere to report to, so the message is dropped and the command goes on to its exit code.
macro_rules! errln {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stderr().lock(), $($arg)*);
    }};
}

pub(crate) use {errln, out, outln};
