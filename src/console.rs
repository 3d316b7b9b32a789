//! Printing that never panics: [`outln!`](crate::outln) and [`errln!`](crate::errln) write a
//! line to stdout or stderr like `println!` and `eprintln!`, and a stream that cannot be
//! written (a full device, a closed file) ends the program with exit code 2 and, where stderr
//! still takes it, a message; a closed pipe ends it quietly.

use std::fmt::Arguments;
use std::io::{self, Write};

/// Writes one line to stdout (see the module).
pub fn out(args: Arguments) {
    let mut s = io::stdout().lock();
    if let Err(e) = s.write_fmt(args).and_then(|()| s.write_all(b"\n")).and_then(|()| s.flush()) {
        unwritable("stdout", &e);
    }
}

/// Writes one line to stderr (see the module).
pub fn err(args: Arguments) {
    let mut s = io::stderr().lock();
    if let Err(e) = s.write_fmt(args).and_then(|()| s.write_all(b"\n")).and_then(|()| s.flush()) {
        unwritable("stderr", &e);
    }
}

/// Ends the program for a stream that cannot be written: quietly for a closed pipe (as
/// SIGPIPE would), else exit 2 with a line on stderr if it takes one; after SIGHUP (the
/// terminal is gone) the line is dropped and the run goes on to write its files.
fn unwritable(stream: &str, e: &io::Error) {
    if crate::signals::hung_up() {
        return;
    }
    if e.kind() == io::ErrorKind::BrokenPipe {
        std::process::exit(141);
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
