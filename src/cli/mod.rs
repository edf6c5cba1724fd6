//! The command line's verbs, one module each. `anyhow` lives here and in main.rs only.
//!
//! Output streams: results go to stdout through [`print_stdout`], which ends the command
//! quietly (exit 0) when the reader has gone away (`tcvt point | head -1`) and fails with
//! a message on any other write error (`> /dev/full`); messages go to stderr through
//! [`note!`], which never fails: a sweep whose stderr pipe was closed
//! (`tcvt sweep … 2>&1 | head -2`) still finishes and writes its tables.

use std::io::Write;

/// Write one line to stderr, ignoring failure (a closed pipe, a full disk): a message that
/// cannot be shown must never stop the work it reports on.
macro_rules! note {
    ($($arg:tt)*) => {
        $crate::cli::note_line(format_args!($($arg)*))
    };
}

pub mod accel;
pub mod bench;
pub mod collect;
pub mod design;
pub mod info;
pub mod plot;
pub mod point;
pub mod report;
pub mod sweep;
pub mod validate;

/// The reader of stdout went away (EPIPE): not an error; `main` exits 0 without a word.
#[derive(Debug, thiserror::Error)]
#[error("stdout was closed by its reader")]
pub struct StdoutClosed;

/// [`note!`]'s body: one line to stderr, errors ignored.
pub fn note_line(args: std::fmt::Arguments) {
    let mut e = std::io::stderr().lock();
    let _ = e.write_fmt(args);
    let _ = e.write_all(b"\n");
}

/// Write to stderr without a newline (progress bars), ignoring failure.
pub fn note_raw(text: &str) {
    let mut e = std::io::stderr().lock();
    let _ = e.write_all(text.as_bytes());
    let _ = e.flush();
}

/// Write `text` to stdout and flush it. EPIPE → [`StdoutClosed`]; any other failure (a
/// full disk: ENOSPC) → an error naming stdout.
pub fn print_stdout(text: &str) -> anyhow::Result<()> {
    let mut o = std::io::stdout().lock();
    match o.write_all(text.as_bytes()).and_then(|()| o.flush()) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Err(StdoutClosed.into()),
        Err(e) => Err(anyhow::Error::new(e).context("writing to stdout")),
    }
}
