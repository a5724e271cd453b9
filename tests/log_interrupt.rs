//! The interrupt flag turns true on SIGTERM (one test only: a second signal would exit).

use std::sync::atomic::Ordering;

#[test]
fn sigterm_sets_the_stop_flag() {
    let stop = deoc::log::install_interrupt_handler().expect("handlers installed");
    assert!(!stop.load(Ordering::SeqCst));
    signal_hook::low_level::raise(signal_hook::consts::SIGTERM).unwrap();
    assert!(stop.load(Ordering::SeqCst));
}
