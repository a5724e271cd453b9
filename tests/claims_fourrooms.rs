//! Four-rooms claims (4.1, 4.2a, 4.2b) judged on a hand-made experiment with hand-computed
//! numbers, from its compact record and from its full log alike; `fourrooms` → `results add` →
//! `results status` end to end.
use deoc::claims::{judge_all, ClaimSet, ClaimVerdict, Verdict};
use deoc::fourrooms::config::{Algorithm, ExperimentConfig};
use deoc::fourrooms::env::NUM_STATES;
use deoc::fourrooms::experiment::{AlgorithmResult, ExperimentResult, RunResult};
use deoc::fourrooms::hallways::near_hallway_states;
use deoc::fourrooms::outputs::write_log;
use deoc::fourrooms::record::{expand, FourRoomsRun};
use deoc::results::read::read_runs;
use deoc::results::scores::StatsOptions;
use deoc::sweep::record::add_fourrooms_records as add_records;
use std::path::{Path, PathBuf};
use std::process::Command;

const RUNS: usize = 6;
const MOVE: usize = 100;
const EPISODES: usize = 200;

/// β maps with `near` at the cells near a hallway and `elsewhere` at the others, 4 options.
fn maps(near: f64, elsewhere: f64) -> Vec<Vec<f64>> {
    let n = near_hallway_states();
    vec![(0..NUM_STATES).map(|s| if n.contains(&s) { near } else { elsewhere }).collect(); 4]
}

/// Run r: 10 steps before the move; `first(r)` steps in each of the 30 episodes from it; 20 after.
fn run(first: impl Fn(usize) -> u32, r: usize, termination: Vec<Vec<f64>>) -> RunResult {
    let steps = (0..EPISODES)
        .map(|e| {
            if e < MOVE {
                10
            } else if e < MOVE + 30 {
                first(r)
            } else {
                20
            }
        })
        .collect();
    RunResult {
        initial_goal: 62,
        steps_per_episode: steps,
        moved_goal: Some(7),
        termination_at_snapshot: termination.clone(),
        termination_final: termination,
    }
}

/// OC: 100 + 10 r steps after the move, β 0.6 near the hallways vs 0.5 (ratio 1.2).
/// TDEOC: 40 + r steps, β 0.45 vs 0.5 (ratio 0.9).
fn experiment() -> ExperimentResult {
    let config =
        ExperimentConfig { runs: RUNS, episodes: EPISODES, goal_move_episode: Some(MOVE), root_seed: 3, ..ExperimentConfig::default() };
    ExperimentResult {
        config,
        algorithms: vec![
            AlgorithmResult {
                algorithm: Algorithm::Oc,
                runs: (0..RUNS).map(|r| run(|r| 100 + 10 * r as u32, r, maps(0.6, 0.5))).collect(),
            },
            AlgorithmResult { algorithm: Algorithm::Tdeoc, runs: (0..RUNS).map(|r| run(|r| 40 + r as u32, r, maps(0.45, 0.5))).collect() },
        ],
    }
}

const CLAIMS: &str = r#"
[[claim]]
id = "4.1"
figure = "4.1"
text = "hallways"
experiment = "fourrooms"
tasks = ["fourrooms"]
metric = "hallway_ratio"
checks = [{ kind = "at_least", group = "oc", value = 1.0 }, { kind = "at_least", group = "tdeoc", value = 1.0 }]

[[claim]]
id = "4.2a"
figure = "4.2"
text = "peak gap"
experiment = "fourrooms"
tasks = ["fourrooms"]
metric = "steps_after_move"
checks = [{ kind = "peak_gap", x = "oc", y = "tdeoc", at_least = 50 }]

[[claim]]
id = "4.2a-big"
figure = "4.2"
text = "a gap larger than any resample"
experiment = "fourrooms"
tasks = ["fourrooms"]
metric = "steps_after_move"
checks = [{ kind = "peak_gap", x = "oc", y = "tdeoc", at_least = 200 }]

[[claim]]
id = "4.2a-chance"
figure = "4.2"
text = "any positive peak"
experiment = "fourrooms"
tasks = ["fourrooms"]
metric = "steps_after_move"
checks = [{ kind = "peak_gap", x = "oc", y = "tdeoc", at_least = 0 }]

[[claim]]
id = "4.2b"
figure = "4.2"
text = "same before, lower spread after"
experiment = "fourrooms"
tasks = ["fourrooms"]
checks = [
  { kind = "same", groups = ["oc", "tdeoc"], metric = "steps_before_move" },
  { kind = "spread", x = "tdeoc", y = "oc", stat = "std", metric = "steps_after_move" },
]
"#;

fn tmp(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("claims_fourrooms_{name}"));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn verdicts(dir: &Path) -> Vec<ClaimVerdict> {
    let set = ClaimSet::parse(Path::new("claims.toml"), CLAIMS).unwrap();
    let (runs, read, _) = read_runs(dir, &mut |_| {}).unwrap();
    assert!(read.skipped.is_empty(), "{:?}", read.skipped);
    judge_all(&set, &runs, &StatsOptions::default())
}

fn by_id<'a>(v: &'a [ClaimVerdict], id: &str) -> &'a ClaimVerdict {
    v.iter().find(|c| c.claim.id == id).unwrap()
}

#[test]
fn the_four_rooms_claims_come_out_as_computed_by_hand_from_the_record_and_the_full_log() {
    let out = tmp("out");
    let result = experiment();
    let (log, record) = write_log(&result, &out, 1.0, None, None).unwrap();
    // The record keeps the hallway means and drops the maps; the log keeps both.
    let maps_of = |path: &Path| {
        let r = deoc::log::read_run(path).unwrap();
        let m = r.other_topics["/fourrooms/run"][0].json.clone();
        (m["termination_at_snapshot"].as_array().unwrap().len(), (m["hallway_near"].as_f64().unwrap() * 1e9).round() / 1e9)
    };
    assert_eq!(maps_of(&record), (0, 0.6));
    assert_eq!(maps_of(&log), (4, 0.6));

    // Each run read back as its own run: seed = run index, episodes = steps, finished.
    let rec = deoc::log::read_run(&record).unwrap();
    let series = deoc::results::runs::RunSeries::from_record(&record, rec);
    let runs = expand(&series);
    assert_eq!(runs.len(), 2 * RUNS);
    assert_eq!(runs[7].algo, "tdeoc");
    assert_eq!(runs[7].seed, "1");
    assert_eq!(runs[7].episodes.len(), EPISODES);
    assert_eq!(runs[7].episodes[MOVE].length, 41);
    assert_eq!(runs[7].episodes.last().unwrap().global_step, 100 * 10 + 30 * 41 + 70 * 20);
    let fr = FourRoomsRun::of(&runs[0]).unwrap();
    assert!((fr.hallway_ratio().unwrap() - 1.2).abs() < 1e-12);
    assert_eq!(fr.steps_before_move(), Some(10.0));
    assert_eq!(fr.steps_after_move(), Some(44.0)); // (30 · 100 + 70 · 20) / 100

    let results = tmp("results");
    let added = add_records(&out, &results.join("fourrooms")).unwrap();
    assert_eq!(added.len(), 1);
    assert!(added[0].2, "new");
    assert!(!add_records(&out, &results.join("fourrooms")).unwrap()[0].2, "unchanged the second time");
    let from_record = verdicts(&results);
    // The full log alone (the record beside it is skipped by folder walks) gives the same.
    std::fs::remove_file(&record).unwrap();
    let from_log = verdicts(&out);
    for (a, b) in from_record.iter().zip(&from_log) {
        assert_eq!(a.verdict, b.verdict, "{}", a.claim.id);
        assert_eq!(a.findings.iter().map(|f| f.estimate).collect::<Vec<_>>(), b.findings.iter().map(|f| f.estimate).collect::<Vec<_>>());
    }
    let v = from_record;

    // 4.1: OC's ratio is 1.2 in every run (holds), TDEOC's 0.9 (contradicted).
    let c = by_id(&v, "4.1");
    assert_eq!(c.findings[0].verdict, Verdict::Holds);
    assert!((c.findings[0].estimate.unwrap().point - 1.2).abs() < 1e-12);
    assert_eq!(c.findings[1].verdict, Verdict::Contradicted);
    assert_eq!(c.verdict, Verdict::Contradicted);
    assert_eq!(c.findings[0].groups[0].seeds, (0..RUNS).map(|r| r.to_string()).collect::<Vec<_>>());
    assert_eq!(c.findings[0].budget_episodes, EPISODES as u64);

    // 4.2a: mean OC curve 125 in each of the 30 episodes, TDEOC 42.5: the peak gap is 82.5 at the
    // first one; a resample's gap lies in [100 − 45, 150 − 40] = [55, 110]; only the observed
    // labelling (1 in C(12, 6) = 924) reaches it, so p ≈ 1/2001 + 2000/924/2001 < 0.01.
    let c = by_id(&v, "4.2a");
    let f = &c.findings[0];
    assert_eq!(f.verdict, Verdict::Holds, "{}", f.detail);
    let e = f.estimate.unwrap();
    assert!((e.point - 82.5).abs() < 1e-9, "{e:?}");
    assert!(e.lo >= 55.0 - 1e-9 && e.hi <= 110.0 + 1e-9, "{e:?}");
    assert!(f.detail.contains("peak at episode 1 of 30"), "{}", f.detail);
    let p: f64 = f.detail.split("permutation p = ").nth(1).unwrap().split(' ').next().unwrap().parse().unwrap();
    assert!(p < 0.01, "{p}");
    assert_eq!(by_id(&v, "4.2a-big").verdict, Verdict::Contradicted, "every resample's gap is below 200");

    // 4.2b: 10 steps before the move in every run (P = 0.5 exactly: the same); after it, OC's run
    // means are 44 + 3r and TDEOC's 26 + 0.3r: std ratio 0.1 exactly.
    let c = by_id(&v, "4.2b");
    assert_eq!(c.findings[0].verdict, Verdict::Holds, "{}", c.findings[0].detail);
    assert_eq!(c.findings[1].verdict, Verdict::Holds);
    assert!((c.findings[1].estimate.unwrap().point - 0.1).abs() < 1e-12);
}

/// Both algorithms draw their steps after the move from one set of values (run r of OC and run
/// r + 6 of TDEOC from the same formula): any gap is chance.
fn experiment_by_chance() -> ExperimentResult {
    let mut result = experiment();
    for (a, offset) in result.algorithms.iter_mut().zip([0, RUNS]) {
        for (r, run) in a.runs.iter_mut().enumerate() {
            for e in MOVE..MOVE + 30 {
                run.steps_per_episode[e] = (((r + offset) * 7 + e * 13) % 11) as u32 * 10;
            }
        }
    }
    result
}

#[test]
fn a_peak_that_is_the_maximum_of_chance_differences_is_not_beyond_chance() {
    let out = tmp("chance");
    write_log(&experiment_by_chance(), &out, 1.0, None, None).unwrap();
    let v = verdicts(&out);
    let f = &by_id(&v, "4.2a-chance").findings[0];
    // The peak of 30 noisy differences is positive, and so is its bootstrap interval (alone it
    // would say "holds" for any gap ≥ 0); the label shuffles show such a peak is what chance gives.
    let e = f.estimate.unwrap();
    assert!(e.point > 0.0 && e.lo > 0.0, "{e:?}");
    let p: f64 = f.detail.split("permutation p = ").nth(1).unwrap().split(' ').next().unwrap().parse().unwrap();
    assert!(p > 0.05, "{p}: {}", f.detail);
    assert_eq!(f.verdict, Verdict::Undecided);
}

#[test]
fn a_peak_gap_needs_a_metric_with_a_curve() {
    let text = CLAIMS.replace(
        "metric = \"steps_after_move\"\nchecks = [{ kind = \"peak_gap\", x = \"oc\", y = \"tdeoc\", at_least = 50 }]",
        "metric = \"steps_before_move\"\nchecks = [{ kind = \"peak_gap\", x = \"oc\", y = \"tdeoc\", at_least = 50 }]",
    );
    let e = ClaimSet::parse(Path::new("claims.toml"), &text).unwrap_err().to_string();
    assert!(e.contains("4.2a") && e.contains("steps_after_move"), "{e}");
}

#[test]
fn fourrooms_then_results_add_then_status_judges_the_four_rooms_claims() {
    let bin = env!("CARGO_BIN_EXE_mujoco-train");
    let (out, results) = (tmp("cli_out"), tmp("cli_results"));
    let o = Command::new(bin)
        .args(["fourrooms", "--runs", "3", "--episodes", "230", "--goal-move", "110", "--threads", "1", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains("record: ") && stdout.contains("results add"), "{stdout}");
    let add = Command::new(bin).args(["results", "add"]).arg(&out).arg(results.join("fourrooms")).output().unwrap();
    assert!(add.status.success(), "{}", String::from_utf8_lossy(&add.stderr));
    assert!(String::from_utf8_lossy(&add.stdout).starts_with("added fourrooms-oc+tdeoc-s0-"));
    let status = Command::new(bin)
        .args(["results", "status"])
        .arg(&results)
        .args(["--claims", concat!(env!("CARGO_MANIFEST_DIR"), "/experiments/claims.toml")])
        .output()
        .unwrap();
    assert!(status.status.success(), "{}", String::from_utf8_lossy(&status.stderr));
    let table = String::from_utf8_lossy(&status.stdout);
    for id in ["4.1", "4.2a", "4.2b"] {
        let row = table.lines().find(|l| l.starts_with(&format!("| {id} |"))).unwrap_or_else(|| panic!("{table}"));
        assert!(!row.contains("not measured") && !row.contains("not run"), "{row}");
        assert!(row.contains("| 0–2 | 230 episodes |"), "{row}");
    }
    // The page of a results folder holding only the four-rooms record: its claims, judged.
    let page = results.join("page");
    let report = Command::new(bin)
        .arg("report")
        .arg(results.join("fourrooms"))
        .arg("--out")
        .arg(&page)
        .args(["--claims", concat!(env!("CARGO_MANIFEST_DIR"), "/experiments/claims.toml")])
        .output()
        .unwrap();
    assert!(report.status.success(), "{}", String::from_utf8_lossy(&report.stderr));
    let claims_csv = std::fs::read_to_string(page.join("claims.csv")).unwrap();
    for id in ["4.1", "4.2a", "4.2b"] {
        let row = claims_csv.lines().find(|l| l.starts_with(&format!("{id},"))).unwrap_or_else(|| panic!("{claims_csv}"));
        assert!(!row.contains("not run") && !row.contains("not measured"), "{row}");
    }
    assert!(std::fs::read_to_string(page.join("summary.md")).unwrap().contains("Four-rooms"));
    // A folder with neither an experiment file nor a four-rooms record is refused by name.
    let empty = tmp("cli_empty");
    std::fs::create_dir_all(&empty).unwrap();
    let bad = Command::new(bin).args(["results", "add"]).arg(&empty).arg(&results).output().unwrap();
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("four-rooms output folder"), "{}", String::from_utf8_lossy(&bad.stderr));
}
