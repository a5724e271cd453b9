//! SIGINT/SIGTERM handling: the training loop polls a flag, stops at the end of the iteration
//! and finishes the run file cleanly. A second signal while the flag is set exits at once.

use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use signal_hook::consts::{SIGINT, SIGTERM};
use signal_hook::flag;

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
