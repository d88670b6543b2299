//! Standard output for the commands' reports: a reader that has gone away (`montelux info
//! scene.xml | head -3`) ends the command quietly with status 141, as a Unix tool ended by
//! SIGPIPE would, instead of the panic `println!` gives on a closed pipe. The write unwinds
//! with a `ClosedPipe` payload (no panic message) to `main_with_args`, which returns the
//! status, so the Python package's `montelux` command ends the same way. Only reports go
//! to stdout, after any file a command writes is complete, so stopping there loses nothing.

use std::fmt;
use std::io::{ErrorKind, Write};

/// What the shell reports for a process ended by SIGPIPE (128 + 13).
pub const CLOSED_PIPE_STATUS: i32 = 141;

/// The unwind payload of a write to a closed stdout.
pub struct ClosedPipe;

/// Writes `args` to stdout; unwinds with `ClosedPipe` on a closed pipe, reports any other
/// failure on stderr.
pub fn write_stdout(args: fmt::Arguments<'_>) {
    let mut out = std::io::stdout().lock();
    if let Err(e) = out.write_fmt(args) {
        if e.kind() == ErrorKind::BrokenPipe {
            drop(out);
            std::panic::resume_unwind(Box::new(ClosedPipe));
        }
        eprintln!("montelux: cannot write to standard output: {e}");
    }
}

/// Runs a command, turning the unwind of a write to a closed stdout into its status.
pub fn catching_closed_pipe(command: impl FnOnce() -> i32) -> i32 {
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(command)) {
        Ok(status) => status,
        Err(payload) if payload.is::<ClosedPipe>() => CLOSED_PIPE_STATUS,
        Err(payload) => std::panic::resume_unwind(payload),
    }
}

/// `print!` that ends quietly on a closed pipe.
macro_rules! out {
    ($($arg:tt)*) => { $crate::stdout::write_stdout(format_args!($($arg)*)) };
}

/// `println!` that ends quietly on a closed pipe.
macro_rules! outln {
    () => { $crate::stdout::write_stdout(format_args!("\n")) };
    ($($arg:tt)*) => { $crate::stdout::write_stdout(format_args!("{}\n", format_args!($($arg)*))) };
}
