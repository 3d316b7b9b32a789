//! SIGINT, SIGTERM and SIGHUP (a closed terminal or SSH connection) stop a headless run at the
//! next step boundary: a final snapshot, the plate log flushed, summary.json saying
//! `"interrupted"`; a second signal ends the program at once.

use std::sync::atomic::{AtomicI32, Ordering};

/// The first signal caught (0: none).
static SIGNAL: AtomicI32 = AtomicI32::new(0);

#[cfg(unix)]
extern "C" fn on_signal(signal: libc::c_int) {
    // only async-signal-safe work here: a second signal ends the program at once
    if SIGNAL.swap(signal, Ordering::SeqCst) != 0 {
        // SAFETY: _exit is async-signal-safe.
        unsafe { libc::_exit(130) };
    }
}

/// Installs the handlers (see the module).
pub fn catch_interrupts() {
    #[cfg(unix)]
    // SAFETY: installs a handler that only touches an atomic (and _exit on a second signal).
    unsafe {
        let handler = on_signal as extern "C" fn(libc::c_int) as libc::sighandler_t;
        libc::signal(libc::SIGINT, handler);
        libc::signal(libc::SIGTERM, handler);
        libc::signal(libc::SIGHUP, handler);
    }
}

/// Has one of the signals arrived since [`catch_interrupts`]?
pub fn interrupted() -> bool {
    SIGNAL.load(Ordering::SeqCst) != 0
}

/// The name of the signal that arrived, if any.
pub fn signal_name() -> Option<&'static str> {
    #[cfg(unix)]
    {
        match SIGNAL.load(Ordering::SeqCst) {
            0 => None,
            libc::SIGINT => Some("SIGINT"),
            libc::SIGTERM => Some("SIGTERM"),
            libc::SIGHUP => Some("SIGHUP"),
            _ => Some("a signal"),
        }
    }
    #[cfg(not(unix))]
    None
}

/// Did the terminal go away (SIGHUP)? Then what cannot be printed is dropped, the run's files
/// still written.
pub fn hung_up() -> bool {
    signal_name() == Some("SIGHUP")
}
