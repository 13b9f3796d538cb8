//! SIGINT / SIGTERM as a request to stop.
//!
//! - While a `run` is running its controllers with a recording open ([`Graceful`]), the first
//!   signal is a request: the closed loop ends the run in progress at the next control period
//!   (status `fault`, reason "interrupted by SIGINT ..."; a process controller waiting for a
//!   reply stops waiting within 20 ms), no further run starts, the recordings are finished
//!   with the runs so far and an `interrupted` record and written beside any complete one
//!   (`NAME.interrupted.mcap` / `.rrd`, never over `NAME.mcap`), and the process exits with
//!   130 (SIGINT) or 143 (SIGTERM).
//! - Anywhere else (loading, planning, `check`, `sweep`, `montecarlo`, `merge`), and at a second
//!   signal, the process ends at once with that exit code, after killing the process group of
//!   every controller process still running: nothing half-written replaces a file (recordings
//!   and study files are renamed into place only when finished) and no controller process
//!   outlives the bench.
//!
//! The handler only does async-signal-safe work: atomic loads and stores, `kill`, `write` and
//! `_exit`.

use std::sync::atomic::{AtomicBool, AtomicI32, Ordering};

static SIGNAL: AtomicI32 = AtomicI32::new(0);
static GRACEFUL: AtomicBool = AtomicBool::new(false);

/// Process groups of the running controller processes (0: a free slot).
static GROUPS: [AtomicI32; MAX_GROUPS] = [const { AtomicI32::new(0) }; MAX_GROUPS];
const MAX_GROUPS: usize = 1024;

/// The signal that asked the process to stop, if any.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Interrupt {
    Int,
    Term,
}

impl Interrupt {
    /// The signal's name.
    pub(crate) fn name(self) -> &'static str {
        match self {
            Interrupt::Int => "SIGINT",
            Interrupt::Term => "SIGTERM",
        }
    }
    /// The exit code: 128 + the signal number (130, 143).
    pub(crate) fn exit_code(self) -> u8 {
        match self {
            Interrupt::Int => 130,
            Interrupt::Term => 143,
        }
    }
}

/// Whether a stop was requested (one atomic load: cheap enough for every control period).
#[inline]
pub(crate) fn requested() -> Option<Interrupt> {
    match SIGNAL.load(Ordering::Relaxed) {
        0 => None,
        s if s == libc::SIGTERM => Some(Interrupt::Term),
        _ => Some(Interrupt::Int),
    }
}

/// Asks the runs in progress to stop as a first SIGINT does while a `run` goes: each ends at
/// its next control period (status `fault`, "interrupted by SIGINT ..."), a process
/// controller's wait for a reply within 20 ms, and a run that starts ends at once. For a
/// front end that receives the signal itself (the Python package); nothing is killed and the
/// process does not exit. [`clear_stop`] lets later runs go again.
pub fn request_stop() {
    let _ = SIGNAL.compare_exchange(0, libc::SIGINT, Ordering::SeqCst, Ordering::SeqCst);
}

/// Forgets a stop requested by [`request_stop`] (or a signal), so that later runs go again.
pub fn clear_stop() {
    SIGNAL.store(0, Ordering::SeqCst);
}

/// While alive, the first signal is a request to finish (see the module docs); dropped, a
/// signal ends the process at once again.
pub(crate) struct Graceful(());

impl Graceful {
    pub(crate) fn begin() -> Self {
        GRACEFUL.store(true, Ordering::SeqCst);
        Graceful(())
    }
}

impl Drop for Graceful {
    fn drop(&mut self) {
        GRACEFUL.store(false, Ordering::SeqCst);
    }
}

/// A controller process's group, killed with the bench at a signal while registered.
pub(crate) struct GroupGuard(Option<usize>);

impl GroupGuard {
    /// Registers process group `pgid` (the bench kills its own children when they end; this
    /// covers the bench ending at a signal).
    pub(crate) fn register(pgid: i32) -> Self {
        for (i, slot) in GROUPS.iter().enumerate() {
            if slot
                .compare_exchange(0, pgid, Ordering::SeqCst, Ordering::SeqCst)
                .is_ok()
            {
                return GroupGuard(Some(i));
            }
        }
        GroupGuard(None)
    }
}

impl Drop for GroupGuard {
    fn drop(&mut self) {
        if let Some(i) = self.0 {
            GROUPS[i].store(0, Ordering::SeqCst);
        }
    }
}

fn kill_groups() {
    for slot in &GROUPS {
        let g = slot.load(Ordering::SeqCst);
        if g > 0 {
            // SAFETY: kill is async-signal-safe; a negative pid names the process group.
            unsafe {
                libc::kill(-g, libc::SIGKILL);
            }
        }
    }
}

extern "C" fn on_signal(sig: libc::c_int) {
    let first = SIGNAL
        .compare_exchange(0, sig, Ordering::SeqCst, Ordering::SeqCst)
        .is_ok();
    if first && GRACEFUL.load(Ordering::SeqCst) {
        return;
    }
    kill_groups();
    let msg: &[u8] = if sig == libc::SIGTERM {
        b"interrupted by SIGTERM: stopped; exit code 143\n"
    } else {
        b"interrupted by SIGINT: stopped; exit code 130\n"
    };
    // SAFETY: write and _exit are async-signal-safe.
    unsafe {
        libc::write(2, msg.as_ptr().cast(), msg.len());
        libc::_exit(128 + sig);
    }
}

/// Installs the SIGINT and SIGTERM handlers (see the module docs).
pub(crate) fn install() {
    // SAFETY: sigaction with a handler that only does async-signal-safe work.
    unsafe {
        for sig in [libc::SIGINT, libc::SIGTERM] {
            let mut sa: libc::sigaction = std::mem::zeroed();
            sa.sa_sigaction = on_signal as extern "C" fn(libc::c_int) as usize;
            sa.sa_flags = libc::SA_RESTART;
            libc::sigemptyset(&mut sa.sa_mask);
            libc::sigaction(sig, &sa, std::ptr::null_mut());
        }
    }
}

/// Ignores SIGXFSZ, so that a write beyond the file-size limit (`ulimit -f`) fails with EFBIG
/// (reported as a write error, exit 3) instead of killing the process.
pub(crate) fn ignore_file_size_signal() {
    // SAFETY: setting a signal's disposition to SIG_IGN.
    unsafe {
        libc::signal(libc::SIGXFSZ, libc::SIG_IGN);
    }
}
