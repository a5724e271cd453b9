//! The fuzz loop: seeded inputs fed to one reader under `catch_unwind`, a per-input time bound
//! watched by a thread, the largest single allocation per input measured by a counting global
//! allocator, and the table of outcomes.
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::collections::BTreeMap;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::PathBuf;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Once;
use std::time::{Duration, Instant};

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// Largest single allocation a reader may make for one input (bytes): above it the allocator
/// reports the input and aborts (a length field driving an allocation is not bounded).
pub const ALLOC_BOUND: usize = 256 << 20;
/// An input taking longer than this counts as slow (a test failure).
pub const SLOW: Duration = Duration::from_secs(2);
/// An input still running after this is a hang: the watchdog aborts the process naming it.
pub const HANG: Duration = Duration::from_secs(60);

thread_local! {
    static LARGEST: Cell<usize> = const { Cell::new(0) };
    static WATCHING: Cell<bool> = const { Cell::new(false) };
}

/// The system allocator, recording the largest request of the current thread while it fuzzes
/// and refusing (with a message, then an abort) any request above [`ALLOC_BOUND`].
pub struct Counting;

// SAFETY: every call is forwarded to `System` unchanged; the thread-locals are const-initialised
// `Cell`s without destructors, so reading them never allocates.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        note(l.size());
        unsafe { System.alloc(l) }
    }
    unsafe fn alloc_zeroed(&self, l: Layout) -> *mut u8 {
        note(l.size());
        unsafe { System.alloc_zeroed(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { System.dealloc(p, l) }
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, new: usize) -> *mut u8 {
        note(new);
        unsafe { System.realloc(p, l, new) }
    }
}

fn note(size: usize) {
    let watching = WATCHING.try_with(|w| w.get()).unwrap_or(false);
    if !watching {
        return;
    }
    let _ = LARGEST.try_with(|l| l.set(l.get().max(size)));
    if size > ALLOC_BOUND {
        // No allocation from here on: a fixed message, then abort.
        let msg = b"fuzz: a reader asked for one allocation above ALLOC_BOUND (256 MiB); the input is target/fuzz-failures/<reader>.current.bin\n";
        // SAFETY: writing a static buffer to fd 2.
        unsafe { libc_write(2, msg.as_ptr(), msg.len()) };
        std::process::abort();
    }
}

extern "C" {
    #[link_name = "write"]
    fn libc_write(fd: i32, buf: *const u8, n: usize) -> isize;
}

/// What one input gave.
pub enum Outcome {
    /// A correct result.
    Ok,
    /// A typed error, by kind.
    Err(String),
}

/// The outcome counts of one reader's run.
#[derive(Debug, Default)]
pub struct Tally {
    /// The reader's name.
    pub reader: String,
    /// Inputs tried.
    pub inputs: u64,
    /// Inputs read correctly.
    pub ok: u64,
    /// Typed errors, by kind.
    pub errors: BTreeMap<String, u64>,
    /// Inputs that panicked.
    pub panics: u64,
    /// First panic message, if any.
    pub first_panic: Option<String>,
    /// Inputs slower than [`SLOW`].
    pub slow: u64,
    /// Slowest input.
    pub slowest: Duration,
    /// Its number in the stream (kept as `target/fuzz-failures/<reader>-slowest.bin`).
    pub slowest_at: u64,
    /// Largest single allocation of any input (bytes).
    pub largest_alloc: usize,
    /// The stream's seed.
    pub seed: u64,
}

impl Tally {
    /// The table rows of this run.
    pub fn table(&self) -> String {
        let errs: Vec<String> = self.errors.iter().map(|(k, n)| format!("{k} {n}")).collect();
        format!(
            "fuzz {:<10} seed {:<6} inputs {:>7}  ok {:>7}  errors {:>7}  panics {}  slow(>{}s) {}  slowest {:.1} ms (input {})  largest alloc {:.1} MiB\n    errors by kind: {}",
            self.reader,
            self.seed,
            self.inputs,
            self.ok,
            self.errors.values().sum::<u64>(),
            self.panics,
            SLOW.as_secs(),
            self.slow,
            self.slowest.as_secs_f64() * 1e3,
            self.slowest_at,
            self.largest_alloc as f64 / (1 << 20) as f64,
            errs.join(", ")
        )
    }
}

/// Inputs per reader: `FUZZ_INPUTS`, else `default`.
pub fn inputs(default: u64) -> u64 {
    std::env::var("FUZZ_INPUTS").ok().and_then(|s| s.parse().ok()).unwrap_or(default)
}

/// The stream's seed: `FUZZ_SEED`, else 19.
pub fn seed() -> u64 {
    std::env::var("FUZZ_SEED").ok().and_then(|s| s.parse().ok()).unwrap_or(19)
}

/// The kind of an error: its variant names from the `Debug` text (`Mcap(BadChunkLength`).
pub fn kind(debug: &str) -> String {
    let mut out = String::new();
    for part in debug.split(['{', '(']).take(3) {
        let name: String = part.trim().chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect();
        if name.is_empty() || !name.starts_with(|c: char| c.is_uppercase()) {
            break;
        }
        if !out.is_empty() {
            out.push('/');
        }
        out.push_str(&name);
        if !part.trim_end().ends_with(&name) {
            break;
        }
    }
    if out.is_empty() {
        "?".into()
    } else {
        out
    }
}

static STARTED_MS: AtomicU64 = AtomicU64::new(0);
static EPOCH: std::sync::OnceLock<Instant> = std::sync::OnceLock::new();

/// Starts the watchdog once: it aborts the process when one input runs longer than [`HANG`].
fn watchdog() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        let epoch = *EPOCH.get_or_init(Instant::now);
        std::thread::spawn(move || loop {
            std::thread::sleep(Duration::from_millis(500));
            let started = STARTED_MS.load(Ordering::Relaxed);
            if started != 0 && epoch.elapsed().as_millis() as u64 > started + HANG.as_millis() as u64 {
                eprintln!("fuzz: an input has run for over {} s: a hang; it is target/fuzz-failures/<reader>.current.bin", HANG.as_secs());
                std::process::abort();
            }
        });
    });
}

/// Where failing inputs are kept for reproduction.
pub fn failures_dir() -> PathBuf {
    let d = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("target/fuzz-failures");
    let _ = std::fs::create_dir_all(&d);
    d
}

/// Runs `n` inputs through `read`: input 0.. are the seeds unmutated, then `make(rng)` inputs.
/// `read` returns the outcome; a panic is caught and counted.
pub fn run(
    reader: &str,
    n: u64,
    seeds: &[Vec<u8>],
    mut make: impl FnMut(&mut ChaCha8Rng) -> Vec<u8>,
    mut read: impl FnMut(&[u8]) -> Outcome,
) -> Tally {
    watchdog();
    let epoch = *EPOCH.get_or_init(Instant::now);
    let seed = seed();
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ fnv(reader));
    let mut t = Tally { reader: reader.to_string(), seed, ..Tally::default() };
    let current = failures_dir().join(format!("{reader}.current.bin"));
    let hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(|_| {}));
    for i in 0..n {
        let input = if (i as usize) < seeds.len() { seeds[i as usize].clone() } else { make(&mut rng) };
        let _ = std::fs::write(&current, &input);
        LARGEST.with(|l| l.set(0));
        WATCHING.with(|w| w.set(true));
        STARTED_MS.store(epoch.elapsed().as_millis() as u64 + 1, Ordering::Relaxed);
        let start = Instant::now();
        let outcome = catch_unwind(AssertUnwindSafe(|| read(&input)));
        let took = start.elapsed();
        STARTED_MS.store(0, Ordering::Relaxed);
        WATCHING.with(|w| w.set(false));
        t.largest_alloc = t.largest_alloc.max(LARGEST.with(|l| l.get()));
        t.inputs += 1;
        if took > t.slowest {
            t.slowest = took;
            t.slowest_at = i;
            let _ = std::fs::write(failures_dir().join(format!("{reader}-slowest.bin")), &input);
        }
        if took > SLOW {
            t.slow += 1;
            let _ = std::fs::write(failures_dir().join(format!("{reader}-slow-{i}.bin")), &input);
        }
        match outcome {
            Ok(Outcome::Ok) => t.ok += 1,
            Ok(Outcome::Err(k)) => *t.errors.entry(k).or_default() += 1,
            Err(p) => {
                t.panics += 1;
                let msg =
                    p.downcast_ref::<String>().cloned().or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string())).unwrap_or_default();
                if t.first_panic.is_none() {
                    t.first_panic = Some(format!("input {i}: {msg}"));
                }
                let _ = std::fs::write(failures_dir().join(format!("{reader}-panic-{i}.bin")), &input);
            }
        }
    }
    std::panic::set_hook(hook);
    let _ = std::fs::remove_file(&current);
    t
}

fn fnv(s: &str) -> u64 {
    s.bytes().fold(0xcbf2_9ce4_8422_2325, |h, b| (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3))
}
