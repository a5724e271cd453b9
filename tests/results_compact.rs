//! Results that last: a sweep writes each finished run's compact record, `results add` copies
//! them into a results folder, and the report made from the records alone gives the same
//! `scores.csv` and `claims.csv` as the report made from the full logs. Records are small, the
//! same bytes every time, readable by the independent Python MCAP reader, and a resumed run's
//! record holds its joined parts.
use deoc::log::compact::{write_compact, CompactOptions, COMPACT_METADATA};
use deoc::log::read_run;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn tmp(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("results_compact_{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_mujoco-train"))
}

fn ok(o: Output) -> String {
    let text = format!("{}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr));
    assert!(o.status.success(), "{text}");
    text
}

/// PPO and TDEOC × three seeds of 6 short iterations on Hopper, with evaluation rounds, and on
/// TMaze switched after 3 iterations with every episode's path recorded.
fn experiment(dir: &Path) -> PathBuf {
    let path = dir.join("compact.toml");
    std::fs::write(&path, "name = \"compact\"\ntasks = [\"hopper\", \"tmaze\"]\nalgos = [\"ppo\", \"tdeoc\"]\nseeds = [1, 2, 3]\nsteps = 3072\neval_every = 3\neval_episodes = 2\n[settings]\nsteps_per_iteration = 512\nepochs = 2\n[task.tmaze]\nswitch_after_iterations = 3\ntrajectory_every = 1\n").unwrap();
    path
}

/// A claims file on that experiment: one claim per kind of number the report derives.
fn claims(dir: &Path) -> PathBuf {
    let path = dir.join("claims.toml");
    std::fs::write(
        &path,
        r#"[[claim]]
id = "x1"
figure = "-"
text = "tdeoc beats ppo"
experiment = "compact"
tasks = ["hopper"]
checks = [{ kind = "greater", x = "tdeoc", y = "ppo" }, { kind = "gap", x = "tdeoc", y = "ppo", at_least = 0 }]

[[claim]]
id = "x2"
figure = "-"
text = "tdeoc's dominant option, cut at step 2048"
experiment = "compact"
tasks = ["hopper"]
metric = "dominant_share"
at_step = 2048
checks = [{ kind = "at_most", group = "tdeoc", value = 0.75 }]
"#,
    )
    .unwrap();
    path
}

fn report(dir: &Path, out: &Path, claims: &Path) -> (String, String) {
    ok(bin().arg("report").arg(dir).arg("--out").arg(out).arg("--claims").arg(claims).arg("--resamples").arg("500").output().unwrap());
    (std::fs::read_to_string(out.join("scores.csv")).unwrap(), std::fs::read_to_string(out.join("claims.csv")).unwrap())
}

#[test]
fn the_report_from_compact_records_equals_the_report_from_full_logs() {
    let dir = tmp("equal");
    let file = experiment(&dir);
    let out = dir.join("runs");
    ok(bin().args(["sweep", "run"]).arg(&file).args(["--jobs", "2", "--out"]).arg(&out).output().unwrap());
    let sweep = out.join("compact");
    for run in ["hopper-ppo-s1", "hopper-tdeoc-s3"] {
        assert!(sweep.join(run).join(format!("{run}.record.mcap")).exists(), "the sweep wrote {run}'s record");
    }
    let results = dir.join("results").join("compact");
    let added = ok(bin().args(["results", "add"]).arg(&sweep).arg(&results).output().unwrap());
    assert!(added.contains("12 added"), "{added}");
    let again = ok(bin().args(["results", "add"]).arg(&sweep).arg(&results).output().unwrap());
    assert!(again.contains("0 added") && again.contains("12 unchanged"), "{again}");
    // Written again from the full logs by the same build: the same bytes as the sweep wrote.
    let rewritten = ok(bin().args(["results", "add", "--recompact"]).arg(&sweep).arg(&results).output().unwrap());
    assert!(rewritten.contains("0 added") && rewritten.contains("12 unchanged"), "{rewritten}");
    assert_eq!(std::fs::read_to_string(results.join("experiment.toml")).unwrap(), std::fs::read_to_string(&file).unwrap());
    let c = claims(&dir);
    let (full_scores, full_claims) = report(&sweep, &dir.join("report-full"), &c);
    let (compact_scores, compact_claims) = report(&results, &dir.join("report-compact"), &c);
    assert!(full_scores.contains("tmaze,tdeoc,1,{},pre_switch_return,"), "the transfer task's adaptation numbers:\n{full_scores}");
    assert_eq!(compact_scores, full_scores);
    // The trajectory figures (the last paths before and after the switch) are the same too.
    let figures = |r: &str| {
        let mut f: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir.join(r).join("figures"))
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.to_string_lossy().contains("trajectories_") && p.extension().is_some_and(|e| e == "svg"))
            .map(|p| (p.file_name().unwrap().to_string_lossy().into_owned(), std::fs::read(&p).unwrap()))
            .collect();
        f.sort();
        f
    };
    assert_eq!(figures("report-full").len(), 6, "one per TMaze run");
    assert!(figures("report-compact") == figures("report-full"));
    const { assert!(deoc::report::trajectory::EPISODES_PER_PANEL <= deoc::log::compact::PATHS_KEPT_PER_PHASE) };
    assert!(full_claims.lines().count() >= 4, "{full_claims}");
    assert!(!full_claims.contains("not run"), "{full_claims}");
    assert_eq!(compact_claims, full_claims);
    // A campaign continued elsewhere skips what the results folder holds.
    let elsewhere = dir.join("elsewhere");
    let skipped = ok(bin()
        .args(["sweep", "run"])
        .arg(&file)
        .args(["--jobs", "2", "--out"])
        .arg(&elsewhere)
        .arg("--skip-recorded")
        .arg(&results)
        .output()
        .unwrap());
    assert!(skipped.contains("12 of 12 runs already recorded"), "{skipped}");
    assert!(!elsewhere.join("compact").join("hopper-ppo-s1").exists(), "no run was started:\n{skipped}");
    let after = ok(bin().args(["results", "add"]).arg(elsewhere.join("compact")).arg(&results).output().unwrap());
    assert!(after.contains("0 added") && after.contains("12 unchanged"), "skipped runs are recorded, not unfinished: {after}");
    // ... and refuses records made with other settings, naming the setting.
    let changed = dir.join("changed.toml");
    std::fs::write(&changed, std::fs::read_to_string(&file).unwrap().replace("epochs = 2", "epochs = 3")).unwrap();
    let o = bin()
        .args(["sweep", "run"])
        .arg(&changed)
        .args(["--out"])
        .arg(dir.join("changed"))
        .arg("--skip-recorded")
        .arg(&results)
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && text.contains("epochs: 3 here, 2 in the record"), "{text}");
    // The README's status table, from the records, written between its markers.
    let readme = dir.join("README.md");
    std::fs::write(&readme, format!("# R\n{}\nold\n{}\ntail\n", deoc::claims::output::STATUS_BEGIN, deoc::claims::output::STATUS_END))
        .unwrap();
    let status = ok(bin()
        .args(["results", "status"])
        .arg(dir.join("results"))
        .arg("--claims")
        .arg(&c)
        .arg("--readme")
        .arg(&readme)
        .output()
        .unwrap());
    let table = std::fs::read_to_string(&readme).unwrap();
    assert!(table.starts_with("# R\n") && table.ends_with("\ntail\n") && !table.contains("\nold\n"), "{table}");
    for id in ["| x1 |", "| x2 |"] {
        assert!(table.contains(id) && status.contains(id), "{table}");
    }
    let verdict = |id: &str| full_claims.lines().find(|l| l.starts_with(&format!("{id},"))).unwrap().split(',').nth(2).unwrap().to_string();
    assert!(
        table.contains(&format!("| x1 | - | tdeoc beats ppo | **{}** | 1–3 |", verdict("x1"))),
        "the same verdict as the report's: {table}"
    );
    let no_markers =
        bin().args(["results", "status"]).arg(dir.join("results")).arg("--claims").arg(&c).arg("--readme").arg(&file).output().unwrap();
    assert!(!no_markers.status.success() && String::from_utf8_lossy(&no_markers.stderr).contains("no reproduction-status block"));
    // The full logs are larger than the records and the report read the records, not the logs.
    for e in std::fs::read_dir(results.join("runs")).unwrap() {
        let p = e.unwrap().path();
        let record = read_run(&p).unwrap();
        assert!(record.metadata.contains_key(COMPACT_METADATA));
        assert!(record.episodes.is_empty(), "a locomotion task's record keeps no episode messages");
        assert_eq!(record.iterations.len(), 6);
        let paths = record.other_topics.get("/train/trajectory").map_or(0, Vec::len);
        let tmaze = p.to_string_lossy().contains("tmaze");
        assert!(
            if tmaze { paths > 0 && paths <= 2 * deoc::log::compact::PATHS_KEPT_PER_PHASE } else { paths == 0 },
            "{} paths in {}",
            paths,
            p.display()
        );
    }
}

#[test]
fn a_record_is_the_same_bytes_every_time_and_the_python_reader_reads_it() {
    let dir = tmp("bytes");
    let run = dir.join("run");
    ok(bin()
        .args([
            "hopper",
            "--algo",
            "tdeoc",
            "--steps",
            "2048",
            "--steps-per-iteration",
            "512",
            "--epochs",
            "1",
            "--progress",
            "quiet",
            "--out",
        ])
        .arg(&run)
        .output()
        .unwrap());
    let log = std::fs::read_dir(&run).unwrap().map(|e| e.unwrap().path()).find(|p| p.extension().is_some_and(|e| e == "mcap")).unwrap();
    let full = read_run(&log).unwrap();
    let (a, b) = (dir.join("a.mcap"), dir.join("b.mcap"));
    let opts = CompactOptions { keep_episodes: true };
    let summary = write_compact(&full, &a, opts).unwrap();
    write_compact(&full, &b, opts).unwrap();
    assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
    assert!(summary.bytes < std::fs::metadata(&log).unwrap().len());
    let back = read_run(&a).unwrap();
    assert_eq!(back.episodes, full.episodes, "kept exactly");
    assert_eq!(back.events, full.events);
    assert_eq!(back.config, full.config);
    assert_eq!(back.iterations.len(), full.iterations.len());
    for (m, f) in back.iterations.iter().zip(&full.iterations) {
        assert_eq!(
            (m.global_step, m.episode_return_mean, m.episode_length_mean, &m.option_steps),
            (f.global_step, f.episode_return_mean, f.episode_length_mean, &f.option_steps),
            "exact"
        );
        let near = |a: Option<f64>, b: Option<f64>, tol: f64| a.zip(b).is_some_and(|(a, b)| (a - b).abs() <= tol);
        assert!(
            near(m.termination_rate, f.termination_rate, 5e-4)
                && near(m.beta_mean, f.beta_mean, 5e-4)
                && near(m.mean_option_duration, f.mean_option_duration, 5e-3),
            "option diagnostics to 3 and 2 decimals"
        );
        assert!(m.beta_quantiles.iter().zip(&f.beta_quantiles).all(|(a, b)| (a - b).abs() <= 5e-4) && m.beta_quantiles.len() == 3);
        assert!(m.policy_loss.is_nan() && m.update_s.is_nan() && m.log_std_mean.is_empty(), "diagnostics and timings are dropped");
    }
    let o = Command::new("python3").arg(concat!(env!("CARGO_MANIFEST_DIR"), "/scripts/check_mcap.py")).arg(&a).output().unwrap();
    let text = ok(o);
    let report: serde_json::Value = serde_json::from_str(&text[text.find('{').unwrap()..text.rfind('}').unwrap() + 1]).unwrap();
    assert_eq!(report["errors"], serde_json::json!([]), "{text}");
    assert_eq!(report["channels"]["/train/iteration"]["messages"], 4);
}
