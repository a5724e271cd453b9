//! Fuzzing every reader of user files (issue 19 §3): seeded mutations of the small real files in
//! `tests/fuzz_corpus/<reader>/` fed to the checkpoint decoder, the MCAP run reader, the
//! experiment-file and claims-file parsers and MJCF loading as `--model` does it. Every input must
//! give a typed error or a correct result: no panic, no input slower than `SLOW`, no single
//! allocation above `ALLOC_BOUND` (the counting allocator aborts on one).
//!
//! `FUZZ_INPUTS` inputs per reader (default 2000), seeded by `FUZZ_SEED` (default 19);
//! `scripts/fuzz-readers` runs the long version.
mod fuzz_support;

use std::path::{Path, PathBuf};

use deoc::envs::EnvOptions;
use fuzz_support::harness::{self, kind, Counting, Outcome, Tally};
use fuzz_support::mutate::{mutate_bytes, mutate_text};
use rand::Rng;

#[global_allocator]
static ALLOC: Counting = Counting;

const DEFAULT_INPUTS: u64 = 2000;

/// The files of `tests/fuzz_corpus/<reader>/`, sorted, with their names.
fn corpus(reader: &str) -> Vec<(String, Vec<u8>)> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fuzz_corpus").join(reader);
    let mut files: Vec<PathBuf> =
        std::fs::read_dir(&dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display())).map(|e| e.unwrap().path()).collect();
    files.sort();
    files.into_iter().map(|p| (p.file_name().unwrap().to_string_lossy().into_owned(), std::fs::read(&p).unwrap())).collect()
}

/// A fresh scratch folder for one reader.
fn scratch(reader: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("deoc-fuzz-{}-{reader}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Prints the table and asserts the bounds.
fn check(t: &Tally, seeds: usize) {
    println!("{}", t.table());
    assert_eq!(t.inputs, harness::inputs(DEFAULT_INPUTS).max(seeds as u64));
    assert_eq!(
        t.panics, 0,
        "{}: {} inputs panicked; first: {:?} (inputs kept in target/fuzz-failures/)",
        t.reader, t.panics, t.first_panic
    );
    assert_eq!(t.slow, 0, "{}: {} inputs took over {:?}", t.reader, t.slow, harness::SLOW);
    assert!(t.ok >= seeds as u64, "{}: only {} inputs read correctly, fewer than the {seeds} seeds", t.reader, t.ok);
}

/// Mutated bytes of one seed (splicing in another), chosen by the stream.
fn pick<'a>(rng: &mut rand_chacha::ChaCha8Rng, seeds: &'a [Vec<u8>]) -> (&'a [u8], &'a [u8]) {
    (&seeds[rng.gen_range(0..seeds.len())], &seeds[rng.gen_range(0..seeds.len())])
}

/// Rewrites a checkpoint's payload length and CRC to fit its (mutated) bytes, so the mutation
/// reaches the payload decoder instead of stopping at the checksum.
fn reseal(b: &mut [u8]) {
    let m = deoc::checkpoint::MAGIC.len();
    if b.len() < m + 4 || !b.starts_with(deoc::checkpoint::MAGIC) {
        return;
    }
    let hl = u32::from_le_bytes(b[m..m + 4].try_into().unwrap()) as usize;
    let at = m + 4 + hl;
    if b.len() < at + 8 + 4 {
        return;
    }
    let payload = (b.len() - at - 8 - 4) as u64;
    b[at..at + 8].copy_from_slice(&payload.to_le_bytes());
    let end = b.len() - 4;
    let crc = crc32fast::hash(&b[..end]);
    b[end..].copy_from_slice(&crc.to_le_bytes());
}

#[test]
fn checkpoint_decode() {
    let seeds: Vec<Vec<u8>> = corpus("checkpoint").into_iter().map(|(_, b)| b).collect();
    let path = Path::new("fuzz.ckpt");
    for s in &seeds {
        let c = deoc::checkpoint::decode(path, s).expect("a corpus checkpoint decodes");
        assert_eq!(&deoc::checkpoint::encode(&c).unwrap(), s, "a corpus checkpoint re-encodes to its bytes");
    }
    let t = harness::run(
        "checkpoint",
        harness::inputs(DEFAULT_INPUTS).max(seeds.len() as u64),
        &seeds,
        |rng| {
            let (a, b) = pick(rng, &seeds);
            let mut m = mutate_bytes(rng, a, b);
            if rng.gen_bool(0.7) {
                reseal(&mut m);
            }
            m
        },
        |input| {
            let header = deoc::checkpoint::read_header(path, input);
            match deoc::checkpoint::decode(path, input) {
                Ok(c) => {
                    assert_eq!(header.as_ref().ok(), Some(&c.header), "read_header agrees with decode");
                    Outcome::Ok
                }
                Err(e) => Outcome::Err(kind(&format!("{e:?}"))),
            }
        },
    );
    check(&t, seeds.len());
}

/// The kind of a run-log error, with the MCAP library's error kind for `Mcap`.
fn log_kind(e: &deoc::log::LogError) -> String {
    match e {
        deoc::log::LogError::Mcap { source, .. } => format!("Mcap/{}", kind(&format!("{source:?}"))),
        other => kind(&format!("{other:?}")),
    }
}

#[test]
fn mcap_read_run() {
    let named = corpus("mcap");
    let seeds: Vec<Vec<u8>> = named.iter().map(|(_, b)| b.clone()).collect();
    let dir = scratch("mcap");
    let file = dir.join("fuzz.mcap");
    for (name, s) in &named {
        std::fs::write(&file, s).unwrap();
        // The hostile seeds claim a record of 2^60 and 2^64 - 1 bytes inside a zstd chunk.
        match (name.starts_with("hostile"), deoc::log::read_run(&file)) {
            (false, Ok(r)) => assert!(!r.iterations.is_empty() && !r.truncated, "corpus run {name} reads whole"),
            (true, Err(deoc::log::LogError::RecordTooLarge { .. })) => {}
            (hostile, r) => panic!("corpus run {name} (hostile: {hostile}): {r:?}"),
        }
    }
    let t = harness::run(
        "mcap",
        harness::inputs(DEFAULT_INPUTS).max(seeds.len() as u64),
        &seeds,
        |rng| {
            let (a, b) = pick(rng, &seeds);
            mutate_bytes(rng, a, b)
        },
        |input| {
            std::fs::write(&file, input).unwrap();
            match deoc::log::read_run(&file) {
                Ok(_) => Outcome::Ok,
                Err(e) => Outcome::Err(log_kind(&e)),
            }
        },
    );
    let _ = std::fs::remove_dir_all(&dir);
    check(&t, seeds.len() - named.iter().filter(|(n, _)| n.starts_with("hostile")).count());
}

/// Fuzzes a TOML parser over the corpus of `reader` (text and token mutations).
fn toml_reader(reader: &str, parse: impl Fn(&Path, &str) -> Result<(), String>) -> Tally {
    let seeds: Vec<Vec<u8>> = corpus(reader).into_iter().map(|(_, b)| b).collect();
    let path = Path::new("fuzz.toml");
    for s in &seeds {
        parse(path, std::str::from_utf8(s).unwrap()).expect("a corpus file parses");
    }
    let texts: Vec<String> = seeds.iter().map(|s| String::from_utf8(s.clone()).unwrap()).collect();
    let t = harness::run(
        reader,
        harness::inputs(DEFAULT_INPUTS).max(seeds.len() as u64),
        &seeds,
        |rng| {
            let (a, b) = (rng.gen_range(0..texts.len()), rng.gen_range(0..texts.len()));
            mutate_text(rng, &texts[a], &texts[b]).into_bytes()
        },
        |input| {
            let text = String::from_utf8_lossy(input);
            match parse(path, &text) {
                Ok(()) => Outcome::Ok,
                Err(k) => Outcome::Err(k),
            }
        },
    );
    check(&t, seeds.len());
    t
}

#[test]
fn experiment_parse() {
    toml_reader("experiment", |p, t| deoc::sweep::Experiment::parse(p, t).map(|_| ()).map_err(|e| kind(&format!("{e:?}"))));
}

#[test]
fn claims_parse() {
    toml_reader("claims", |p, t| deoc::claims::ClaimSet::parse(p, t).map(|_| ()).map_err(|e| kind(&format!("{e:?}"))));
}

/// The task a corpus MJCF file is for: its name up to the first `.` or `-`.
fn task_of(name: &str) -> &str {
    name.split(['.', '-']).next().unwrap()
}

#[test]
fn mjcf_model() {
    let named = corpus("mjcf");
    let seeds: Vec<Vec<u8>> = named.iter().map(|(_, b)| b.clone()).collect();
    let dir = scratch("mjcf");
    let file = dir.join("model.xml");
    // Each input goes to the task of the seed it was made from (splices included).
    let task = std::cell::Cell::new(0usize);
    let load = |input: &[u8], task: &str| -> Outcome {
        std::fs::write(&file, input).unwrap();
        let options = EnvOptions { model_path: Some(file.clone()), ..EnvOptions::default() };
        let run = || -> Result<(), deoc::envs::EnvError> {
            let mut env = deoc::envs::make(task, &options)?;
            env.reset(Some(0))?;
            let action = vec![0.0; env.spec().act_dim];
            env.step(&action)?;
            Ok(())
        };
        match run() {
            Ok(()) => Outcome::Ok,
            Err(e) => Outcome::Err(kind(&format!("{e:?}"))),
        }
    };
    for (name, s) in &named {
        assert!(matches!(load(s, task_of(name)), Outcome::Ok), "corpus model {name} loads");
    }
    let mut i = 0usize;
    let t = harness::run(
        "mjcf",
        harness::inputs(DEFAULT_INPUTS).max(seeds.len() as u64),
        &seeds,
        |rng| {
            let (a, b) = (rng.gen_range(0..seeds.len()), rng.gen_range(0..seeds.len()));
            task.set(a);
            let (ta, tb) = (String::from_utf8_lossy(&seeds[a]).into_owned(), String::from_utf8_lossy(&seeds[b]).into_owned());
            if rng.gen_bool(0.5) {
                mutate_text(rng, &ta, &tb).into_bytes()
            } else {
                mutate_bytes(rng, &seeds[a], &seeds[b])
            }
        },
        |input| {
            let which = if i < named.len() { i } else { task.get() };
            i += 1;
            load(input, task_of(&named[which].0))
        },
    );
    let _ = std::fs::remove_dir_all(&dir);
    check(&t, seeds.len());
}
