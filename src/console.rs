//! Printing that never panics: [`outln!`](crate::outln) and [`errln!`](crate::errln) write a
//! line to stdout or stderr like `println!` and `eprintln!`, and a stream that cannot be
//! written (a full device, a closed file) ends the program with exit code 2 and, where stderr
//! still takes it, a message. A closed pipe (`tanah presets | head`) is no error: what would
//! go to it is dropped quietly and the program ends with its own exit code, whenever the
//! reader closed it.

use std::fmt::Arguments;
use std::io::{self, Write};
use std::sync::atomic::{AtomicBool, Ordering};

/// Set once stdout's or stderr's reader has closed the pipe.
static STDOUT_CLOSED: AtomicBool = AtomicBool::new(false);
static STDERR_CLOSED: AtomicBool = AtomicBool::new(false);

/// Writes one line to stdout (see the module).
pub fn out(args: Arguments) {
    write("stdout", &STDOUT_CLOSED, &mut io::stdout().lock(), |s| s.write_fmt(args).and_then(|()| s.write_all(b"\n")));
}

/// Writes text as it is (no newline added) to stdout (see the module).
pub fn out_text(text: &str) {
    write("stdout", &STDOUT_CLOSED, &mut io::stdout().lock(), |s| s.write_all(text.as_bytes()));
}

/// Writes one line to stderr (see the module).
pub fn err(args: Arguments) {
    write("stderr", &STDERR_CLOSED, &mut io::stderr().lock(), |s| s.write_fmt(args).and_then(|()| s.write_all(b"\n")));
}

/// Runs `f` on the locked `stream` and flushes it, unless its reader has closed it; a failed
/// write goes to [`unwritable`].
fn write<W: Write>(stream: &str, closed: &AtomicBool, s: &mut W, f: impl FnOnce(&mut W) -> io::Result<()>) {
    if closed.load(Ordering::Relaxed) {
        return;
    }
    if let Err(e) = f(s).and_then(|()| s.flush()) {
        unwritable(stream, &e);
    }
}

/// What a failed write to `stream` (`"stdout"` or `"stderr"`) does: a closed pipe marks the
/// stream closed and returns (later writes to it are dropped); after SIGHUP (the terminal is
/// gone) the line is dropped and the run goes on to write its files; anything else ends the
/// program with exit code 2, with a line on stderr if it takes one.
pub fn unwritable(stream: &str, e: &io::Error) {
    if e.kind() == io::ErrorKind::BrokenPipe {
        let closed = if stream == "stderr" { &STDERR_CLOSED } else { &STDOUT_CLOSED };
        closed.store(true, Ordering::Relaxed);
        return;
    }
    if crate::signals::hung_up() {
        return;
    }
    if stream != "stderr" {
        let _ = writeln!(io::stderr(), "error: cannot write to {stream}: {e}");
    }
    std::process::exit(2);
}

/// `println!` that never panics ([`console`](crate::console)).
#[macro_export]
macro_rules! outln {
    () => { $crate::console::out(format_args!("")) };
    ($($t:tt)*) => { $crate::console::out(format_args!($($t)*)) };
}

/// `eprintln!` that never panics ([`console`](crate::console)).
#[macro_export]
macro_rules! errln {
    ($($t:tt)*) => { $crate::console::err(format_args!($($t)*)) };
}
