//! SIGINT / SIGTERM as a request to stop: the closed loop ends the run in progress at the next
//! control period (status `fault`, reason "interrupted by SIGINT ..."), no further run starts,
//! the recordings are finished with the runs so far and an `interrupted` record, and the
//! process exits with 130 (SIGINT) or 143 (SIGTERM). A second signal kills the process at once
//! (the handler is reset after the first), and the files being written then never replace an
//! earlier recording (they are renamed into place only when finished).
//!
//! The handler only stores the signal number in an atomic: async-signal-safe.

use std::sync::atomic::{AtomicI32, Ordering};

static SIGNAL: AtomicI32 = AtomicI32::new(0);

/// The signal that asked the process to stop, if any.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Interrupt {
    Int,
    Term,
}

impl Interrupt {
    /// The signal's name.
    pub fn name(self) -> &'static str {
        match self {
            Interrupt::Int => "SIGINT",
            Interrupt::Term => "SIGTERM",
        }
    }
    /// The exit code: 128 + the signal number (130, 143).
    pub fn exit_code(self) -> u8 {
        match self {
            Interrupt::Int => 130,
            Interrupt::Term => 143,
        }
    }
}

/// Whether a stop was requested (one atomic load: cheap enough for every control period).
#[inline]
pub fn requested() -> Option<Interrupt> {
    match SIGNAL.load(Ordering::Relaxed) {
        0 => None,
        s if s == libc::SIGTERM => Some(Interrupt::Term),
        _ => Some(Interrupt::Int),
    }
}

extern "C" fn on_signal(sig: libc::c_int) {
    SIGNAL.store(sig, Ordering::Relaxed);
}

/// Installs the SIGINT and SIGTERM handlers (one-shot: a second signal has the default
/// effect).
pub fn install() {
    // SAFETY: sigaction with a handler that only does an atomic store; SA_RESETHAND restores
    // the default disposition after the first delivery.
    unsafe {
        for sig in [libc::SIGINT, libc::SIGTERM] {
            let mut sa: libc::sigaction = std::mem::zeroed();
            sa.sa_sigaction = on_signal as extern "C" fn(libc::c_int) as usize;
            sa.sa_flags = libc::SA_RESETHAND | libc::SA_RESTART;
            libc::sigemptyset(&mut sa.sa_mask);
            libc::sigaction(sig, &sa, std::ptr::null_mut());
        }
    }
}

/// Ignores SIGXFSZ, so that a write beyond the file-size limit (`ulimit -f`) fails with EFBIG
/// (reported as a write error, exit 3) instead of killing the process.
pub fn ignore_file_size_signal() {
    // SAFETY: setting a signal's disposition to SIG_IGN.
    unsafe {
        libc::signal(libc::SIGXFSZ, libc::SIG_IGN);
    }
}
