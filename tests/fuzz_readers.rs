//! Fuzzing every reader of user files (issue 19 §3): seeded mutations of the small real files in
//! `tests/fuzz_corpus/<reader>/` fed to the checkpoint decoder, the MCAP run reader, the
//! experiment-file and claims-file parsers, MJCF loading as `--model` does it, and the command
//! line (clap's parse and the step that turns a training or four-rooms command into its
//! validated configuration) and what `report DIR` and `results status` make of a folder of run
//! records. Every input must
//! give a typed error or a correct result: no panic, no input slower than `SLOW`, no single
//! allocation above `ALLOC_BOUND` (the counting allocator aborts on one).
//!
//! `FUZZ_INPUTS` inputs per reader (default 2000; `cli_args` 1000, `report_dir` 500), seeded by `FUZZ_SEED` (default 19);
//! `scripts/fuzz-readers` runs the long version.
mod fuzz_support;

use std::path::{Path, PathBuf};

use deoc::envs::EnvOptions;
use fuzz_support::harness::{self, kind, Counting, Outcome, Tally};
use fuzz_support::mutate::{mutate_args, mutate_bytes, mutate_text, ArgWords};
use rand::Rng;

#[global_allocator]
static ALLOC: Counting = Counting;

const DEFAULT_INPUTS: u64 = 2000;
/// Inputs of `cli_args`' short run (clap builds the whole command, 13 tasks' settings, per input).
const CLI_INPUTS: u64 = 1000;
/// Inputs of `report_dir`'s short run (each writes a whole report: page, tables, figures).
const REPORT_INPUTS: u64 = 500;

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
    check_inputs(t, seeds, DEFAULT_INPUTS);
}

/// [`check`] for a reader whose short run has `default` inputs.
fn check_inputs(t: &Tally, seeds: usize, default: u64) {
    println!("{}", t.table());
    assert_eq!(t.inputs, harness::inputs(default).max(seeds as u64));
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
            let action = vec![0.0; env.spec().act_dim()];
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

/// The words of a corpus command line: split at single spaces, `''` an empty word.
fn words(line: &str) -> Vec<Vec<u8>> {
    line.split(' ').map(|w| if w == "''" { Vec::new() } else { w.as_bytes().to_vec() }).collect()
}

/// An argument vector as fuzz input bytes: each word ends with a NUL (no word holds one).
fn encode_args(args: &[Vec<u8>]) -> Vec<u8> {
    args.iter().flat_map(|w| w.iter().copied().chain([0])).collect()
}

/// The words of a fuzz input (see [`encode_args`]; a last word without its NUL counts too).
fn decode_args(input: &[u8]) -> Vec<std::ffi::OsString> {
    use std::os::unix::ffi::OsStringExt;
    let mut parts: Vec<&[u8]> = input.split(|&b| b == 0).collect();
    if input.is_empty() || input.ends_with(&[0]) {
        parts.pop();
    }
    parts.into_iter().map(|w| std::ffi::OsString::from_vec(w.to_vec())).collect()
}

/// The words of the CLI for [`mutate_args`], per top-level subcommand: its long flags (aliases
/// included; of its own subcommands too), every flag, every subcommand name.
fn cli_words() -> std::collections::BTreeMap<String, ArgWords> {
    use std::collections::BTreeSet;
    fn flags(cmd: &clap::Command, out: &mut BTreeSet<String>, names: &mut BTreeSet<String>) {
        for a in cmd.get_arguments() {
            out.extend(a.get_long_and_visible_aliases().into_iter().flatten().map(|l| format!("--{l}")));
        }
        for sub in cmd.get_subcommands() {
            names.insert(sub.get_name().to_string());
            flags(sub, out, names);
        }
    }
    let cli = <deoc::cli::Cli as clap::CommandFactory>::command();
    let (mut all, mut names) = (BTreeSet::new(), BTreeSet::new());
    flags(&cli, &mut all, &mut names);
    let (all, subcommands): (Vec<String>, Vec<String>) = (all.into_iter().collect(), names.into_iter().collect());
    cli.get_subcommands()
        .map(|sub| {
            let mut own = BTreeSet::new();
            flags(sub, &mut own, &mut BTreeSet::new());
            let own = own.into_iter().collect();
            (sub.get_name().to_string(), ArgWords { own, all: all.clone(), subcommands: subcommands.clone() })
        })
        .collect()
}

/// The kind of an error of the configuration step, by its type and variant.
fn config_kind(e: &(dyn std::error::Error + 'static)) -> String {
    let debug = format!("{e:?}");
    let ty = if e.is::<deoc::algo::error::ConfigError>() {
        "Config"
    } else if e.is::<deoc::settings::SettingError>() {
        "Setting"
    } else if e.is::<deoc::envs::EnvError>() {
        "Env"
    } else if e.is::<deoc::fourrooms::error::FourRoomsError>() {
        "FourRooms"
    } else if e.is::<serde_json::Error>() {
        return "Json".into();
    } else {
        return format!("Other/{}", kind(&debug));
    };
    format!("{ty}/{}", kind(&debug))
}

/// The kind and message of a refused configuration, asserting that the message names the setting
/// a setting or range error is about.
fn refusal(e: &(dyn std::error::Error + 'static)) -> (String, String) {
    use deoc::algo::error::ConfigError;
    let message = e.to_string();
    let named = match (e.downcast_ref::<ConfigError>(), e.downcast_ref::<deoc::settings::SettingError>()) {
        (Some(ConfigError::OutOfRange { field, .. } | ConfigError::ZeroCount { field }), _) => Some(field.to_string()),
        (_, Some(s)) => Some(s.key().to_string()),
        _ => None,
    };
    if let Some(name) = named {
        assert!(message.contains(&name), "the error names its setting {name}: {message}");
    }
    (config_kind(e), message)
}

/// What one command line gives: `Ok` when it parses and (a training or four-rooms command)
/// configures, else the error's kind and message. Nothing runs and no file is written. An
/// accepted training configuration is checked: it validates, survives the JSON round trip of the
/// logged config (no NaN), holds every setting given as given, and has at least one iteration.
/// A refused setting's error names it.
fn cli_outcome(args: Vec<std::ffi::OsString>) -> Result<(), (String, String)> {
    use deoc::cli::Command;
    let argv = std::iter::once(std::ffi::OsString::from("mujoco-train")).chain(args);
    let cli = match deoc::cli::parse_from(argv) {
        Ok(cli) => cli,
        Err(e) => return Err((format!("Clap/{:?}", e.kind()), e.to_string())),
    };
    let boxed = |e: Box<dyn std::error::Error>| refusal(&*e);
    match &cli.command {
        Command::Train(t) => {
            let (task, args) = t.task();
            let (cfg, _env) = deoc::cli::train::configure(task, args).map_err(boxed)?;
            cfg.validate().expect("an accepted configuration validates");
            let json = serde_json::to_value(&cfg).unwrap();
            let back: deoc::algo::config::TrainConfig = serde_json::from_value(json.clone()).expect("the logged config reads back");
            assert_eq!(back, cfg, "the logged config reads back to the same settings (no NaN)");
            for (key, value) in &args.settings.given {
                if let Some(decl) = deoc::settings::find(deoc::algo::config::SETTINGS, key) {
                    assert_eq!(json[*key], (decl.check)(value).unwrap(), "--{} is applied as given", decl.flag());
                }
            }
            assert!(cfg.num_iterations() >= 1, "an accepted budget has an iteration");
            Ok(())
        }
        Command::Fourrooms(args) => {
            let c = deoc::cli::fourrooms::build_config(args).map_err(boxed)?;
            deoc::fourrooms::env::FourRooms::new(c.env.slip_probability, c.env.max_steps).map_err(|e| boxed(e.into()))?;
            if args.tuning.tune {
                let t = deoc::fourrooms::tune::TuneConfig {
                    factors: args.tuning.tune_factors.clone(),
                    runs: args.tuning.tune_runs,
                    seed: args.tuning.tune_seed,
                };
                deoc::fourrooms::tune::check(&c, &t).map_err(|e| boxed(e.into()))?;
                assert!(t.factors.len().pow(4) <= deoc::fourrooms::tune::MAX_GRID_POINTS, "an accepted grid is bounded");
            }
            Ok(())
        }
        _ => Ok(()),
    }
}

#[test]
fn cli_args() {
    let files: std::collections::BTreeMap<String, String> =
        corpus("cli").into_iter().map(|(n, b)| (n, String::from_utf8(b).unwrap())).collect();
    let lines =
        |name: &str| -> Vec<String> { files[name].lines().filter(|l| !l.is_empty() && !l.starts_with('#')).map(str::to_string).collect() };
    let accepted: Vec<Vec<Vec<u8>>> = lines("commands.txt").iter().map(|l| words(l)).collect();
    let refused: Vec<(Vec<Vec<u8>>, String)> = lines("refused.txt")
        .iter()
        .map(|l| {
            let (args, names) = l.split_once('\t').unwrap_or_else(|| panic!("refused.txt: no tab in {l:?}"));
            (words(args), names.to_string())
        })
        .collect();
    for a in &accepted {
        let shown = String::from_utf8_lossy(&a.join(&b' ')).into_owned();
        if let Err((k, m)) = cli_outcome(a.iter().map(|w| std::ffi::OsString::from(String::from_utf8(w.clone()).unwrap())).collect()) {
            panic!("corpus command {shown:?} is refused ({k}): {m}");
        }
    }
    for (a, names) in &refused {
        let shown = String::from_utf8_lossy(&a.join(&b' ')).into_owned();
        match cli_outcome(a.iter().map(|w| std::ffi::OsString::from(String::from_utf8(w.clone()).unwrap())).collect()) {
            Ok(()) => panic!("{shown:?} is accepted"),
            // The setting's key (a check of the value) or its flag (clap's parse of the word).
            Err((k, m)) => assert!(
                m.contains(names.as_str()) || m.contains(&names.replace('_', "-")),
                "{shown:?} is refused ({k}) without naming {names:?}: {m}"
            ),
        }
    }
    let seeds: Vec<Vec<u8>> = accepted.iter().chain(refused.iter().map(|r| &r.0)).map(|a| encode_args(a)).collect();
    let argvs: Vec<Vec<Vec<u8>>> = accepted.iter().cloned().chain(refused.iter().map(|r| r.0.clone())).collect();
    let words = cli_words();
    let t = harness::run(
        "cli",
        harness::inputs(CLI_INPUTS).max(seeds.len() as u64),
        &seeds,
        |rng| {
            // Three in four inputs start from an accepted command line.
            let a = if rng.gen_bool(0.75) { rng.gen_range(0..accepted.len()) } else { rng.gen_range(0..argvs.len()) };
            let b = rng.gen_range(0..argvs.len());
            let sub = String::from_utf8_lossy(argvs[a].first().map_or(&[][..], |w| w.as_slice())).into_owned();
            // A refused seed may name no subcommand (`hoper`): it takes hopper's flags.
            let w = words.get(&sub).unwrap_or(&words["hopper"]);
            encode_args(&mutate_args(rng, &argvs[a], &argvs[b], w))
        },
        |input| match cli_outcome(decode_args(input)) {
            Ok(()) => Outcome::Ok,
            Err((k, _)) => Outcome::Err(k),
        },
    );
    check_inputs(&t, accepted.len(), CLI_INPUTS);
}

/// Every how many inputs of `report_dir` the whole report is written (page and figures, 0.1 s).
const FULL_REPORT_EVERY: usize = 100;

/// The report's and `results status`' path over a sweep's folder: `tests/fuzz_corpus/report/`
/// holds two compact records (of `results/airborne-first-look`, cut to 8 iterations,
/// uncompressed chunks) and that sweep's `experiment.toml`. Each input is one of the three
/// mutated, written beside the other two unmutated (`DIR/experiment.toml`, `DIR/runs/*.mcap`).
/// Every input goes through what `report` and `results status` compute: `read_runs`, the cut of
/// `--at-step` (every third input), `group_runs`, the corpus claims judged (`judge_all`), the
/// status block, the score rows (50 bootstrap resamples) and the sweep's description; every
/// [`FULL_REPORT_EVERY`]-th input, and the seeds, through `write_report` (page, tables, figures
/// to a scratch folder). A damaged record is skipped with a warning (counted by its read error,
/// `Skipped/…`) and the rest reported; a record that reads is analysed (`Ok`).
#[test]
fn report_dir() {
    use deoc::report::{write_report, ReportOptions};
    let named = corpus("report");
    let seeds: Vec<Vec<u8>> = named.iter().map(|(_, b)| b.clone()).collect();
    let claims_path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fuzz_corpus/claims/claims.toml");
    let claims = deoc::claims::ClaimSet::parse(&claims_path, &std::fs::read_to_string(&claims_path).unwrap()).unwrap();
    let dir = scratch("report");
    let (sweep, out) = (dir.join("sweep"), dir.join("out"));
    std::fs::create_dir_all(sweep.join("runs")).unwrap();
    let place = |name: &str| if name.ends_with(".mcap") { sweep.join("runs").join(name) } else { sweep.join(name) };
    let which = std::cell::Cell::new(0usize);
    let mut options = ReportOptions::new(out.clone());
    options.stats.bootstrap.resamples = 50;
    options.claims = Some(claims);
    let mut report = |input: &[u8], mutated: usize, full: bool| -> Outcome {
        for (i, (name, seed)) in named.iter().enumerate() {
            std::fs::write(place(name), if i == mutated { input } else { seed.as_slice() }).unwrap();
        }
        options.at_step = input.len().is_multiple_of(3).then_some(8192);
        let record = named[mutated].0.ends_with(".mcap").then(|| deoc::log::read_run(&place(&named[mutated].0)));
        let (runs, read, files) = match deoc::results::read::read_runs(&sweep, &mut |_| {}) {
            Ok(r) => r,
            Err(e) => return Outcome::Err(format!("Read/{}", kind(&format!("{e:?}")))),
        };
        assert_eq!(files, 2, "both records are found");
        assert_eq!(read.used.len() + read.skipped.len(), 2, "every record is used or skipped");
        let runs: Vec<_> = match options.at_step {
            Some(n) => runs.iter().map(|r| deoc::results::cut::cut_run(r, n)).collect(),
            None => runs,
        };
        let verdicts = deoc::claims::judge_all(options.claims.as_ref().unwrap(), &runs, &options.stats);
        let _ = deoc::claims::output::status_block(&verdicts, "fuzz");
        let (tasks, aside) = deoc::results::group::group_runs(&runs, &mut Vec::new());
        let set_aside = aside.empty.len() + aside.fourrooms.len();
        let _ = deoc::results::scores::score_rows(&tasks, &options.stats);
        let _ = deoc::sweep::exec::descriptions(&sweep);
        if full {
            let _ = std::fs::remove_dir_all(&out);
            match write_report(&sweep, &options, &mut |_| {}) {
                Ok(o) => {
                    assert!(o.html.exists() && o.scores_csv.exists(), "the page and scores.csv are written");
                    // A record that reads but holds no iteration (after its cut) is left out, not analysed.
                    assert_eq!(o.runs + read.skipped.len() + set_aside, 2, "every record is analysed, skipped or left out");
                }
                Err(e) => return Outcome::Err(format!("Report/{}", kind(&format!("{e:?}")))),
            }
        }
        match record {
            Some(Err(e)) => {
                assert_eq!(read.skipped.len(), 1, "the damaged record is skipped, the other used");
                Outcome::Err(format!("Skipped/{}", log_kind(&e)))
            }
            _ => Outcome::Ok,
        }
    };
    for (i, seed) in seeds.iter().enumerate() {
        assert!(matches!(report(seed, i, true), Outcome::Ok), "the corpus folder reports");
    }
    let mut i = 0usize;
    let t = harness::run(
        "report",
        harness::inputs(REPORT_INPUTS).max(seeds.len() as u64),
        &seeds,
        |rng| {
            let (a, b) = (rng.gen_range(0..seeds.len()), rng.gen_range(0..seeds.len()));
            which.set(a);
            if named[a].0.ends_with(".toml") {
                let (ta, tb) = (String::from_utf8_lossy(&seeds[a]).into_owned(), String::from_utf8_lossy(&seeds[b]).into_owned());
                mutate_text(rng, &ta, &tb).into_bytes()
            } else {
                mutate_bytes(rng, &seeds[a], &seeds[b])
            }
        },
        |input| {
            let m = if i < named.len() { i } else { which.get() };
            let full = i < named.len() || i.is_multiple_of(FULL_REPORT_EVERY);
            i += 1;
            report(input, m, full)
        },
    );
    let _ = std::fs::remove_dir_all(&dir);
    check_inputs(&t, seeds.len(), REPORT_INPUTS);
}
