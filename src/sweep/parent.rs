//! A run started by a local sweep stops when that sweep dies, even by SIGKILL or the OOM killer:
//! the sweep starts each run with a pipe as its standard input and keeps the write end open for
//! as long as it lives; the run (`sweep exec --stop-when-stdin-closes`) watches the read end on
//! a thread, and when it reads end-of-file — the kernel closes a dead process's files — it asks
//! the training loop to stop: the run finishes its iteration, writes its checkpoint and exits
//! 75 (resumable), as on SIGTERM. The next `sweep run` resumes it.
//!
//! Decisions: a pipe rather than `PR_SET_PDEATHSIG`. The death signal fires when the *thread*
//! that forked the child exits, it is lost if the parent died before the child set it (so the
//! child must compare `getppid` with a pid passed to it), and setting it needs `unsafe` code
//! between fork and exec; the pipe has none of these: a parent that died before the watcher
//! started leaves an end-of-file waiting for it. A byte written to the pipe is ignored. Without
//! the flag (Slurm tasks, a run started by hand) nothing is watched.
use crate::log::{StopFlag, StopReason};
use std::io::{Read, Write};

/// Starts the watcher thread: when standard input reaches end-of-file (or fails), `stop` is
/// requested with [`StopReason::SweepGone`] and one line says so on stderr.
pub fn stop_when_stdin_closes(stop: StopFlag) -> std::io::Result<()> {
    std::thread::Builder::new().name("sweep-watch".into()).spawn(move || {
        let mut buf = [0u8; 64];
        let mut stdin = std::io::stdin().lock();
        while matches!(stdin.read(&mut buf), Ok(n) if n > 0) {}
        // Not eprintln!: writing to a full disk must not panic.
        let _ = writeln!(
            std::io::stderr(),
            "the sweep that started this run is gone: stopping after this iteration (checkpoint, exit 75; `sweep run` resumes it)"
        );
        stop.request(StopReason::SweepGone);
    })?;
    Ok(())
}
