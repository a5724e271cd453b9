//! Stop signals: SIGINT, SIGTERM and SIGUSR1 (Slurm's pre-emption warning) set a flag that the
//! training loop polls between iterations; it then writes a checkpoint, ends the run file with
//! an `interrupted` event and exits with [`EXIT_INTERRUPTED`]. A second SIGINT or SIGTERM while
//! the flag is set exits at once with code 130 (the checkpoint on disk is still whole: it is
//! written atomically).

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Arc;

use signal_hook::consts::{SIGINT, SIGTERM, SIGUSR1};
use signal_hook::flag;

/// Exit code of a run stopped by a signal after writing its checkpoint: resumable
/// (`EX_TEMPFAIL` of sysexits.h, "try again later").
pub const EXIT_INTERRUPTED: u8 = 75;

/// Why a run was asked to stop.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StopReason {
    /// SIGINT (Ctrl-C).
    Interrupt,
    /// SIGTERM (`kill`, `scancel`, `scontrol requeue`, a time limit).
    Terminate,
    /// SIGUSR1: Slurm's warning before a time limit or pre-emption (`--signal=B:USR1@…`): the run
    /// checkpoints and, under Slurm, requeues itself.
    Preempt,
    /// The local sweep that started the run is gone (killed, even by SIGKILL): the run stops as on
    /// SIGTERM (see `crate::sweep::parent`).
    SweepGone,
}

impl StopReason {
    /// The signal's name (for [`StopReason::SweepGone`], the event that stands for one).
    pub fn signal_name(self) -> &'static str {
        match self {
            StopReason::Interrupt => "SIGINT",
            StopReason::Terminate => "SIGTERM",
            StopReason::Preempt => "SIGUSR1",
            StopReason::SweepGone => "the death of its sweep",
        }
    }
    fn code(self) -> usize {
        match self {
            StopReason::Interrupt => 1,
            StopReason::Terminate => 2,
            StopReason::Preempt => 3,
            StopReason::SweepGone => 4,
        }
    }
    fn from_code(c: usize) -> Option<StopReason> {
        [StopReason::Interrupt, StopReason::Terminate, StopReason::Preempt, StopReason::SweepGone].into_iter().find(|r| r.code() == c)
    }
}

/// Something the training loop asks between iterations whether to stop.
pub trait StopSource: Sync {
    /// `Some(reason)` once a stop was requested.
    fn stop_reason(&self) -> Option<StopReason>;
}

impl StopSource for AtomicBool {
    fn stop_reason(&self) -> Option<StopReason> {
        self.load(Ordering::SeqCst).then_some(StopReason::Terminate)
    }
}

/// The flag set by the signal handlers of [`install_stop_handler`] (or by hand, in tests).
#[derive(Debug, Clone, Default)]
pub struct StopFlag {
    any: Arc<AtomicBool>,
    reason: Arc<AtomicUsize>,
}

impl StopFlag {
    /// A flag no signal is connected to.
    pub fn new() -> StopFlag {
        StopFlag::default()
    }
    /// Requests a stop (as the signal handler does).
    pub fn request(&self, reason: StopReason) {
        self.reason.store(reason.code(), Ordering::SeqCst);
        self.any.store(true, Ordering::SeqCst);
    }
}

impl StopSource for StopFlag {
    fn stop_reason(&self) -> Option<StopReason> {
        if !self.any.load(Ordering::SeqCst) {
            return None;
        }
        StopReason::from_code(self.reason.load(Ordering::SeqCst)).or(Some(StopReason::Terminate))
    }
}

/// Installs handlers for SIGINT, SIGTERM and SIGUSR1; the returned flag records the first (and
/// latest) one. A second SIGINT/SIGTERM after any stop request exits at once with code 130.
pub fn install_stop_handler() -> std::io::Result<StopFlag> {
    let f = StopFlag::new();
    for (sig, reason) in [(SIGINT, StopReason::Interrupt), (SIGTERM, StopReason::Terminate), (SIGUSR1, StopReason::Preempt)] {
        if sig != SIGUSR1 {
            // Order matters (signal-hook docs): the conditional shutdown must see the old value.
            flag::register_conditional_shutdown(sig, 130, Arc::clone(&f.any))?;
        }
        flag::register_usize(sig, Arc::clone(&f.reason), reason.code())?;
        flag::register(sig, Arc::clone(&f.any))?;
    }
    Ok(f)
}

/// Installs handlers for SIGINT and SIGTERM; the returned flag turns true on the first signal.
/// A second signal (flag already true) terminates the process with exit code 130.
pub fn install_interrupt_handler() -> std::io::Result<Arc<AtomicBool>> {
    let stop = Arc::new(AtomicBool::new(false));
    for sig in [SIGINT, SIGTERM] {
        // Order matters (signal-hook docs): the conditional shutdown must see the old value.
        flag::register_conditional_shutdown(sig, 130, Arc::clone(&stop))?;
        flag::register(sig, Arc::clone(&stop))?;
    }
    Ok(stop)
}
