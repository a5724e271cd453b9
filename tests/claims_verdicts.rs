//! Claims judged on hand-written logs with hand-computed verdicts: one test per check kind and
//! per verdict (holds, contradicted, undecided, not run, not measured), the cut, the metrics, the
//! claims file's errors, and the report's Claims section and claims.csv.
use std::path::{Path, PathBuf};

use deoc::claims::judge::Finding;
use deoc::claims::{judge_all, ClaimSet, ClaimVerdict, Verdict};
use deoc::log::messages::{Event, EventKind};
use deoc::log::{read_run, IterationMetrics, RunLog};
use deoc::results::runs::RunSeries;
use deoc::results::scores::StatsOptions;
use deoc::results::stats::Bootstrap;
use serde_json::json;
use std::collections::BTreeMap;

/// Steps per iteration of the hand-written runs.
const STEPS: u64 = 100;

/// One hand-written run: its identity and per-iteration numbers.
struct Spec<'a> {
    experiment: &'a str,
    task: &'a str,
    algo: &'a str,
    seed: u64,
    overrides: &'a str,
    /// Mean return of each iteration (one episode each).
    returns: Vec<f64>,
    /// Steps of each option per iteration (default: one option).
    option_steps: Vec<u64>,
    /// Per-option share of each discrete action per iteration (K × n; default: not logged).
    action_share: Vec<f64>,
    /// The log ends with `run_end`.
    finished: bool,
}

impl<'a> Spec<'a> {
    fn new(experiment: &'a str, task: &'a str, algo: &'a str, seed: u64, returns: Vec<f64>) -> Spec<'a> {
        Spec { experiment, task, algo, seed, overrides: "{}", returns, option_steps: vec![STEPS], action_share: Vec::new(), finished: true }
    }
}

/// Writes `spec` as an MCAP log under `dir` and reads it back as the report does.
fn write(dir: &Path, spec: &Spec) -> RunSeries {
    let name = format!("{}-{}-s{}", spec.task, spec.algo, spec.seed);
    let settings: String = spec.overrides.chars().filter(|c| c.is_ascii_alphanumeric()).collect();
    let sub = dir.join(spec.experiment).join(format!("{name}-{settings}"));
    let mut log = RunLog::create(&sub, &format!("{name}-20270101T000000Z")).unwrap();
    let n = spec.returns.len() as u64;
    log.write_config(&json!({"task": spec.task, "algorithm": spec.algo, "seed": spec.seed, "total_steps": n * STEPS})).unwrap();
    log.write_metadata(
        "sweep",
        BTreeMap::from([
            ("experiment".to_string(), spec.experiment.to_string()),
            ("run".to_string(), name.clone()),
            ("overrides".to_string(), spec.overrides.to_string()),
        ]),
    )
    .unwrap();
    for (i, r) in spec.returns.iter().enumerate() {
        let i = i as u64;
        let m = IterationMetrics {
            iteration: i,
            global_step: (i + 1) * STEPS,
            episode_return_mean: Some(*r),
            episodes: 1,
            option_steps: spec.option_steps.clone(),
            mean_option_duration: Some(5.0),
            action_share_by_option: spec.action_share.clone(),
            ..Default::default()
        };
        log.log_message(i, &m).unwrap();
    }
    if spec.finished {
        log.log_message(n, &Event::new(EventKind::RunEnd, n * STEPS, n, "budget reached")).unwrap();
    }
    log.finish().unwrap();
    let path = log.path().to_path_buf();
    RunSeries::from_record(&path, read_run(&path).unwrap())
}

/// A fresh folder for one test.
fn folder(test: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join("claims_verdicts").join(test);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Runs of `algo` on `task` in experiment `e`, one per final return (constant curves).
fn group(dir: &Path, e: &str, task: &str, algo: &str, finals: &[f64]) -> Vec<RunSeries> {
    finals.iter().enumerate().map(|(i, &f)| write(dir, &Spec::new(e, task, algo, 10 + i as u64, vec![f; 10]))).collect()
}

/// Judges the claims of `toml` (a claims file's text) on `runs`.
fn judge(toml: &str, runs: &[RunSeries]) -> Vec<ClaimVerdict> {
    let set = ClaimSet::parse(Path::new("test-claims.toml"), toml).unwrap();
    judge_all(
        &set,
        runs,
        &StatsOptions { bootstrap: Bootstrap { resamples: 2000, confidence: 0.95, seed: 0 }, adapt_window: 2, baseline: "ppo".into() },
    )
}

/// A claims file with one claim of the given checks on experiment `e`, tasks `tasks`.
fn claim(e: &str, tasks: &str, extra: &str, checks: &str) -> String {
    format!("[[claim]]\nid = \"c\"\nfigure = \"f\"\ntext = \"t\"\nexperiment = \"{e}\"\ntasks = [{tasks}]\n{extra}\nchecks = [{checks}]\n")
}

/// The only finding of the only claim.
fn only(v: &[ClaimVerdict]) -> &Finding {
    assert_eq!(v.len(), 1);
    assert_eq!(v[0].findings.len(), 1, "{:?}", v[0].findings);
    &v[0].findings[0]
}

#[test]
fn greater_holds_is_contradicted_or_undecided_by_the_interval() {
    let dir = folder("greater");
    let mut runs = group(&dir, "e", "hopper", "tdeoc", &[10.0, 11.0, 12.0]);
    runs.extend(group(&dir, "e", "hopper", "oc", &[1.0, 2.0, 3.0]));
    // Every tdeoc run beats every oc run: P = 1 in the data and in every resample.
    let v = judge(&claim("e", "\"hopper\"", "", r#"{ kind = "greater", x = "tdeoc", y = "oc" }"#), &runs);
    let f = only(&v);
    assert_eq!((f.verdict, v[0].verdict), (Verdict::Holds, Verdict::Holds));
    let e = f.estimate.unwrap();
    assert_eq!((e.point, e.lo, e.hi), (1.0, 1.0, 1.0));
    assert_eq!(f.groups[0].seeds, ["10", "11", "12"]);
    assert_eq!(f.budget, 1000);
    let v = judge(&claim("e", "\"hopper\"", "", r#"{ kind = "greater", x = "oc", y = "tdeoc" }"#), &runs);
    assert_eq!(only(&v).verdict, Verdict::Contradicted);
    assert_eq!(only(&v).estimate.unwrap().point, 0.0);
    // less: P(oc < tdeoc) = 1.
    let v = judge(&claim("e", "\"hopper\"", "", r#"{ kind = "less", x = "oc", y = "tdeoc" }"#), &runs);
    assert_eq!(only(&v).verdict, Verdict::Holds);
    // Interleaved: X = 1, 5, 9 against Y = 2, 6, 8: 4 of 9 pairs favour X.
    let dir = folder("greater-undecided");
    let mut runs = group(&dir, "e", "hopper", "tdeoc", &[1.0, 5.0, 9.0]);
    runs.extend(group(&dir, "e", "hopper", "oc", &[2.0, 6.0, 8.0]));
    let v = judge(&claim("e", "\"hopper\"", "", r#"{ kind = "greater", x = "tdeoc", y = "oc" }"#), &runs);
    let f = only(&v);
    assert_eq!(f.estimate.unwrap().point, 4.0 / 9.0);
    assert_eq!(f.verdict, Verdict::Undecided);
}

#[test]
fn an_ordering_holds_when_every_adjacent_pair_does_and_fails_on_one() {
    let dir = folder("ordering");
    let mut runs = group(&dir, "e", "ant", "tdeoc", &[20.0, 21.0, 22.0]);
    runs.extend(group(&dir, "e", "ant", "ppo", &[10.0, 11.0, 12.0]));
    runs.extend(group(&dir, "e", "ant", "oc", &[0.0, 1.0, 2.0]));
    let v = judge(&claim("e", "\"ant\"", "", r#"{ kind = "ordering", order = ["tdeoc", "ppo", "oc"] }"#), &runs);
    assert_eq!(v[0].findings.len(), 2, "one finding per adjacent pair");
    assert_eq!(v[0].verdict, Verdict::Holds);
    let v = judge(&claim("e", "\"ant\"", "", r#"{ kind = "ordering", order = ["tdeoc", "oc", "ppo"] }"#), &runs);
    assert_eq!(v[0].findings.iter().map(|f| f.verdict).collect::<Vec<_>>(), [Verdict::Holds, Verdict::Contradicted]);
    assert_eq!(v[0].verdict, Verdict::Contradicted);
}

#[test]
fn a_gap_is_judged_against_its_claimed_size() {
    let dir = folder("gap");
    let mut runs = group(&dir, "e", "walker2d", "tdeoc", &[100.0, 100.0, 100.0]);
    runs.extend(group(&dir, "e", "walker2d", "oc", &[0.0, 0.0, 0.0]));
    let gap = |size: f64| {
        judge(&claim("e", "\"walker2d\"", "", &format!(r#"{{ kind = "gap", x = "tdeoc", y = "oc", at_least = {size} }}"#)), &runs)
    };
    let v = gap(50.0);
    let e = only(&v).estimate.unwrap();
    assert_eq!((e.point, e.lo, e.hi), (100.0, 100.0, 100.0));
    assert_eq!(only(&v).verdict, Verdict::Holds);
    assert_eq!(only(&gap(100.0)).verdict, Verdict::Holds, "a lower end equal to the size holds (≥)");
    assert_eq!(only(&gap(150.0)).verdict, Verdict::Contradicted);
}

#[test]
fn thresholds_on_the_dominant_share_of_the_last_half() {
    let dir = folder("share");
    // oc: 90 of 100 steps in option 0 in the last half (the first half is even): share 0.9.
    let mut runs: Vec<RunSeries> = (0..3)
        .map(|s| {
            let mut spec = Spec::new("e", "halfcheetah", "oc", 10 + s, vec![1.0; 10]);
            spec.option_steps = vec![90, 10];
            write(&dir, &spec)
        })
        .collect();
    runs.extend((0..3).map(|s| {
        let mut spec = Spec::new("e", "halfcheetah", "tdeoc", 10 + s, vec![1.0; 10]);
        spec.option_steps = vec![60, 40];
        write(&dir, &spec)
    }));
    let toml = claim(
        "e",
        "\"halfcheetah\"",
        "metric = \"dominant_share\"",
        r#"{ kind = "at_least", group = "oc", value = 0.9 }, { kind = "at_most", group = "tdeoc", value = 0.75 }, { kind = "at_most", group = "oc", value = 0.75 }"#,
    );
    let v = judge(&toml, &runs);
    let verdicts: Vec<Verdict> = v[0].findings.iter().map(|f| f.verdict).collect();
    assert_eq!(verdicts, [Verdict::Holds, Verdict::Holds, Verdict::Contradicted]);
    assert_eq!(v[0].findings[0].estimate.unwrap().point, 0.9);
    assert_eq!(v[0].findings[1].estimate.unwrap().point, 0.6);
    assert_eq!(v[0].verdict, Verdict::Contradicted);
}

#[test]
fn a_smaller_spread_holds_with_its_ratio() {
    let dir = folder("spread");
    let tight: Vec<f64> = (0..8).map(|i| 10.0 + i as f64).collect();
    let wide: Vec<f64> = (0..8).map(|i| 20.0 * i as f64).collect();
    let mut runs = group(&dir, "e", "hopper", "tdeoc", &tight);
    runs.extend(group(&dir, "e", "hopper", "oc", &wide));
    let v = judge(&claim("e", "\"hopper\"", "", r#"{ kind = "spread", x = "tdeoc", y = "oc", stat = "iqr" }"#), &runs);
    // numpy: IQR of 10..17 is 13.25 − 11.75 = 3.5; of 0, 20, …, 140 it is 105 − 35 = 70.
    assert_eq!(only(&v).estimate.unwrap().point, 3.5 / 70.0);
    assert_eq!(only(&v).verdict, Verdict::Holds);
    let v = judge(&claim("e", "\"hopper\"", "", r#"{ kind = "spread", x = "oc", y = "tdeoc", stat = "std" }"#), &runs);
    assert_eq!(only(&v).verdict, Verdict::Contradicted);
}

#[test]
fn same_holds_when_no_pair_differs() {
    let dir = folder("same");
    let mut runs = group(&dir, "e", "hopper", "oc", &[1.0, 2.0, 3.0]);
    for (k, finals) in [(3, [1.0, 2.0, 3.0]), (4, [30.0, 31.0, 32.0])] {
        runs.extend(finals.iter().enumerate().map(|(i, &f)| {
            let mut s = Spec::new("e", "hopper", "oc", 20 + i as u64, vec![f; 10]);
            let o = format!("{{\"num_options\":{k}}}");
            s.overrides = Box::leak(o.into_boxed_str());
            write(&dir, &s)
        }));
    }
    // The runs without settings are not in a group that names num_options.
    let same = |groups: &str| judge(&claim("e", "\"hopper\"", "", &format!(r#"{{ kind = "same", groups = [{groups}] }}"#)), &runs);
    let v = same(r#""oc[num_options=3]", "oc[num_options=3]""#);
    assert_eq!(only(&v).verdict, Verdict::Holds);
    assert_eq!(only(&v).groups[0].seeds, ["20", "21", "22"]);
    let v = same(r#""oc[num_options=3]", "oc[num_options=4]""#);
    assert_eq!(only(&v).verdict, Verdict::Contradicted);
}

#[test]
fn the_aggregate_compares_baseline_normalised_iqms_across_tasks() {
    let dir = folder("aggregate");
    let mut runs = Vec::new();
    for task in ["hopper", "ant"] {
        runs.extend(group(&dir, "e", task, "ppo", &[10.0, 10.0, 10.0]));
        runs.extend(group(&dir, "e", task, "tdeoc", &[20.0, 20.0, 20.0]));
        runs.extend(group(&dir, "e", task, "oc", &[10.0, 10.0, 10.0]));
    }
    let v = judge(&claim("e", "\"hopper\", \"ant\"", "", r#"{ kind = "aggregate", x = "tdeoc", y = "oc" }"#), &runs);
    let f = only(&v);
    assert_eq!(f.task, "hopper+ant");
    let e = f.estimate.unwrap();
    assert_eq!((e.point, e.lo, e.hi), (1.0, 1.0, 1.0), "normalised 2 − 1");
    assert_eq!(f.verdict, Verdict::Holds);
}

#[test]
fn missing_or_unfinished_runs_are_not_run_and_unmeasured_checks_say_so() {
    let dir = folder("not-run");
    let mut runs = group(&dir, "e", "hopper", "tdeoc", &[10.0, 11.0, 12.0]);
    runs.extend((0..3).map(|s| {
        let mut spec = Spec::new("e", "hopper", "oc", 10 + s, vec![1.0; 10]);
        spec.finished = s == 0;
        write(&dir, &spec)
    }));
    let v = judge(&claim("e", "\"hopper\"", "", r#"{ kind = "greater", x = "tdeoc", y = "oc" }"#), &runs);
    assert_eq!(only(&v).verdict, Verdict::NotRun);
    assert!(only(&v).detail.contains("1 of 3 oc runs complete"), "{}", only(&v).detail);
    let v = judge(&claim("other", "\"hopper\"", "", r#"{ kind = "greater", x = "tdeoc", y = "oc" }"#), &runs);
    assert_eq!(only(&v).verdict, Verdict::NotRun);
    let md = deoc::claims::output::claims_md(&v, "test");
    assert!(md.contains("mujoco-train sweep run experiments/other.toml"), "{md}");
    let v = judge(&claim("e", "\"hopper\"", "", r#"{ kind = "not_measured", reason = "later" }"#), &runs);
    assert_eq!((only(&v).verdict, v[0].verdict), (Verdict::NotMeasured, Verdict::NotMeasured));
    // Contradicted beats not run, not run beats undecided and not measured.
    assert_eq!(Verdict::combine([Verdict::NotRun, Verdict::Contradicted, Verdict::Holds]), Verdict::Contradicted);
    assert_eq!(Verdict::combine([Verdict::Undecided, Verdict::NotRun]), Verdict::NotRun);
    assert_eq!(Verdict::combine([Verdict::Holds, Verdict::NotMeasured]), Verdict::NotMeasured);
    assert_eq!(Verdict::combine([Verdict::Holds, Verdict::Holds]), Verdict::Holds);
}

#[test]
fn a_cut_reads_every_run_only_up_to_its_step() {
    let dir = folder("cut");
    // tdeoc's return is the iteration index (0..19); oc's is 15 throughout.
    let mut runs: Vec<RunSeries> =
        (0..3).map(|s| write(&dir, &Spec::new("e", "hopper", "tdeoc", 10 + s, (0..20).map(f64::from).collect()))).collect();
    runs.extend((0..3).map(|s| write(&dir, &Spec::new("e", "hopper", "oc", 10 + s, vec![15.0; 20]))));
    // Uncut: the final window is the last 2 iterations (18, 19): 18.5 > 15.
    let v = judge(&claim("e", "\"hopper\"", "", r#"{ kind = "greater", x = "tdeoc", y = "oc" }"#), &runs);
    assert_eq!(only(&v).verdict, Verdict::Holds);
    // Cut at step 1000: iterations 0..9, final window the last one (9): 9 < 15.
    let v = judge(&claim("e", "\"hopper\"", "at_step = 1000", r#"{ kind = "greater", x = "tdeoc", y = "oc" }"#), &runs);
    assert_eq!(only(&v).verdict, Verdict::Contradicted);
    assert_eq!(only(&v).at_step, Some(1000));
    assert_eq!(only(&v).budget, 1000);
    // A cut beyond the runs' end: they finished, so they cover it with all they have.
    let v = judge(&claim("e", "\"hopper\"", "at_step = 5000", r#"{ kind = "greater", x = "tdeoc", y = "oc" }"#), &runs);
    assert_eq!(only(&v).verdict, Verdict::Holds);
}

#[test]
fn late_dip_auc_and_duration_by_hand() {
    let dir = folder("metrics");
    // Quarters of two iterations: means 1, 5, 3, 2 → dip 2 − 5 = −3; auc = mean of all = 2.75.
    let curve = vec![1.0, 1.0, 5.0, 5.0, 3.0, 3.0, 2.0, 2.0];
    let runs: Vec<RunSeries> = (0..3).map(|s| write(&dir, &Spec::new("e", "hopper", "oc", 10 + s, curve.clone()))).collect();
    let value = |metric: &str, check: &str| {
        let v = judge(&claim("e", "\"hopper\"", &format!("metric = \"{metric}\""), check), &runs);
        (only(&v).estimate.unwrap().point, only(&v).verdict)
    };
    assert_eq!(value("late_dip", r#"{ kind = "at_most", group = "oc", value = 0 }"#), (-3.0, Verdict::Holds));
    assert_eq!(value("late_dip", r#"{ kind = "at_least", group = "oc", value = 0 }"#), (-3.0, Verdict::Contradicted));
    assert_eq!(value("auc", r#"{ kind = "at_least", group = "oc", value = 2.75 }"#), (2.75, Verdict::Holds));
    assert_eq!(value("mean_option_duration", r#"{ kind = "at_least", group = "oc", value = 4 }"#), (5.0, Verdict::Holds));
}

#[test]
fn the_claims_file_names_what_is_wrong() {
    let err = |text: &str| ClaimSet::parse(Path::new("bad.toml"), text).unwrap_err().to_string();
    let e = err(&claim("e", "\"hopper\"", "colour = 1", r#"{ kind = "greater", x = "a", y = "b" }"#));
    assert!(e.contains("bad.toml") && e.contains("colour") && e.contains("line 7"), "{e}");
    let e = err(&claim("e", "\"hopper\"", "", r#"{ kind = "bigger", x = "a", y = "b" }"#));
    assert!(e.contains("claim c, check 1") && e.contains("unknown check kind \"bigger\""), "{e}");
    let e = err(&claim("e", "\"hopper\"", "", r#"{ kind = "gap", x = "a", y = "b" }"#));
    assert!(e.contains("needs a finite `at_least`"), "{e}");
    let e = err(&claim("e", "\"hopper\"", "metric = \"speed\"", r#"{ kind = "greater", x = "a", y = "b" }"#));
    assert!(e.contains("unknown metric \"speed\""), "{e}");
    let e = err(&claim("e", "\"hopper\"", "", r#"{ kind = "greater", x = "tdeoc[k=3", y = "b" }"#));
    assert!(e.contains("end with ']'"), "{e}");
    let twice = format!(
        "{}\n{}",
        claim("e", "\"hopper\"", "", r#"{ kind = "greater", x = "a", y = "b" }"#),
        claim("e", "\"hopper\"", "", r#"{ kind = "greater", x = "a", y = "b" }"#)
    );
    assert!(err(&twice).contains("the id is used twice"));
}

#[test]
fn the_built_in_claims_are_the_thesis_s_33() {
    let set = ClaimSet::built_in().unwrap();
    assert_eq!(set.claims.len(), 33);
    let on_disk = ClaimSet::load(Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/experiments/claims.toml"))).unwrap();
    assert_eq!(on_disk.claims, set.claims);
    // With no runs at all, every claim is not run or not measured, never a verdict on nothing.
    let v = judge_all(&set, &[], &StatsOptions::default());
    assert!(v.iter().all(|c| matches!(c.verdict, Verdict::NotRun | Verdict::NotMeasured)));
}

#[test]
fn runs_of_two_experiments_in_one_folder_are_grouped_apart() {
    let dir = folder("two_experiments");
    let mut runs = group(&dir, "a", "hopper", "tdeoc", &[1.0, 2.0, 3.0]);
    runs.extend(group(&dir, "b", "hopper", "tdeoc", &[4.0, 5.0, 6.0]));
    let (tasks, _) = deoc::results::group::group_runs(&runs, &mut Vec::new());
    let labels: Vec<(&str, usize)> = tasks[0].groups.iter().map(|g| (g.label.as_str(), g.runs.len())).collect();
    assert_eq!(labels, [("tdeoc {\"experiment\":\"a\"}", 3), ("tdeoc {\"experiment\":\"b\"}", 3)]);
    // One experiment: the groups are as before, without the experiment.
    let (one, _) = deoc::results::group::group_runs(&runs[..3], &mut Vec::new());
    assert_eq!(one[0].groups[0].label, "tdeoc");
}

#[test]
fn turn_share_gap_and_specialisation_of_scripted_options() {
    let dir = folder("turns");
    // tdeoc: option 0 only turns, option 1 only moves forward (gap 1, TV distance 1); oc: both
    // options turn 40 % of their steps alike (gap 0, distance 0). Both options act 50 steps.
    let make = |algo: &'static str, share: Vec<f64>| {
        (0..3).map(move |s| {
            let mut spec = Spec::new("e", "oneroom", algo, 10 + s, vec![1.0; 10]);
            spec.option_steps = vec![50, 50];
            spec.action_share = share.clone();
            spec
        })
    };
    let specs: Vec<Spec> = make("tdeoc", vec![0.5, 0.5, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0])
        .chain(make("oc", vec![0.2, 0.2, 0.6, 0.0, 0.1, 0.3, 0.5, 0.1]))
        .collect();
    let runs: Vec<RunSeries> = specs.iter().map(|s| write(&dir, s)).collect();
    let checks = r#"{ kind = "at_least", group = "tdeoc", value = 0.2 }, { kind = "at_least", group = "oc", value = 0.2 }"#;
    let v = judge(&claim("e", "\"oneroom\"", "metric = \"turn_share_gap\"", checks), &runs);
    let found: Vec<(f64, Verdict)> = v[0].findings.iter().map(|f| (f.estimate.unwrap().point, f.verdict)).collect();
    assert_eq!(found, [(1.0, Verdict::Holds), (0.0, Verdict::Contradicted)]);
    // oc's options: TV distance ½·(0.1 + 0.1 + 0.1 + 0.1) = 0.2.
    let checks = r#"{ kind = "at_least", group = "tdeoc", value = 0.9 }, { kind = "at_most", group = "oc", value = 0.25 }"#;
    let v = judge(&claim("e", "\"oneroom\"", "metric = \"option_specialisation\"", checks), &runs);
    let found: Vec<(f64, Verdict)> = v[0].findings.iter().map(|f| (f.estimate.unwrap().point, f.verdict)).collect();
    assert_eq!(found.len(), 2);
    assert_eq!(found[0], (1.0, Verdict::Holds));
    assert!((found[1].0 - 0.2).abs() < 1e-12 && found[1].1 == Verdict::Holds, "{found:?}");
}

#[test]
fn every_experiment_a_claim_names_is_a_file_that_runs_its_tasks() {
    // A claim that is not run prints `mujoco-train sweep run experiments/<experiment>.toml`:
    // that file must exist, be named so, and run the claim's tasks.
    let set = ClaimSet::built_in().unwrap();
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("experiments");
    let mut named = 0;
    for claim in &set.claims {
        for check in &claim.checks {
            let mut files = Vec::new();
            for name in &check.experiments {
                if name == deoc::fourrooms::record::EXPERIMENT {
                    continue;
                }
                let path = dir.join(format!("{name}.toml"));
                let e = deoc::sweep::Experiment::load(&path).unwrap_or_else(|err| panic!("claim {}: experiment {name}: {err}", claim.id));
                assert_eq!(&e.name, name, "claim {}: {} names another experiment", claim.id, path.display());
                files.push(e);
                named += 1;
            }
            if files.is_empty() {
                continue;
            }
            for task in &check.tasks {
                assert!(
                    files.iter().any(|e| e.tasks.contains(task)),
                    "claim {}: no experiment of {:?} runs {task}",
                    claim.id,
                    check.experiments
                );
            }
        }
    }
    assert!(named > 30, "only {named} experiment names checked");
}
