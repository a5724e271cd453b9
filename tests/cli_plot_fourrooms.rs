//! `mujoco-train plot` on logs of real short runs, and `mujoco-train fourrooms` on a tiny budget.
use std::path::{Path, PathBuf};
use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_mujoco-train"))
}

fn tmp(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("cli_plot_{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn run_ok(cmd: &mut Command) -> String {
    let out = cmd.output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8_lossy(&out.stdout).into_owned()
}

fn is_png(p: &Path) -> bool {
    std::fs::read(p).is_ok_and(|b| b.len() > 1000 && b.starts_with(b"\x89PNG\r\n\x1a\n"))
}

fn is_svg(p: &Path) -> bool {
    std::fs::read_to_string(p).is_ok_and(|s| s.contains("<svg") && s.trim_end().ends_with("</svg>"))
}

#[test]
fn plot_reads_short_runs_and_writes_figures_and_a_csv_of_the_logged_values() {
    let runs = tmp("runs");
    for (algo, seed) in [("ppo", "1"), ("ppo", "2"), ("tdeoc", "1")] {
        run_ok(
            bin()
                .args([
                    "hopper",
                    "--algo",
                    algo,
                    "--seed",
                    seed,
                    "--steps",
                    "1536",
                    "--steps-per-iteration",
                    "512",
                    "--epochs",
                    "1",
                    "--progress",
                    "quiet",
                    "--out",
                ])
                .arg(&runs),
        );
    }
    std::fs::write(runs.join("notes.mcap"), b"not an mcap file").unwrap();
    let out = tmp("figs");
    let cmd = bin().arg("plot").arg(&runs).arg("--out").arg(&out).output().unwrap();
    assert!(cmd.status.success(), "{}", String::from_utf8_lossy(&cmd.stderr));
    let stderr = String::from_utf8_lossy(&cmd.stderr);
    assert!(stderr.contains("skipped") && stderr.contains("notes.mcap"), "the bad file is reported by name: {stderr}");
    let stdout = String::from_utf8_lossy(&cmd.stdout);
    assert!(stdout.contains("3 runs used"), "{stdout}");
    let figures: Vec<PathBuf> = stdout.lines().filter_map(|l| l.strip_prefix("figure: ")).map(PathBuf::from).collect();
    assert!(figures.iter().any(|f| f.file_name().unwrap().to_string_lossy().starts_with("learning_curve_hopper")));
    assert!(figures.iter().any(|f| f.file_name().unwrap().to_string_lossy().starts_with("option_activity_hopper-tdeoc")));
    for f in &figures {
        match f.extension().and_then(|e| e.to_str()) {
            Some("png") => assert!(is_png(f), "{f:?}"),
            Some("svg") => assert!(is_svg(f), "{f:?}"),
            other => panic!("unexpected figure {f:?} ({other:?})"),
        }
    }
    // Every logged return appears in the CSV with its run, task, algo, seed and step.
    let csv = std::fs::read_to_string(out.join("metrics.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    assert_eq!(header, "run,task,algo,seed,global_step,metric,value");
    for entry in std::fs::read_dir(&runs).unwrap() {
        let path = entry.unwrap().path();
        let Ok(run) = deoc::log::read_run(&path) else { continue };
        let name = path.file_stem().unwrap().to_string_lossy().to_string();
        for m in &run.iterations {
            if let Some(r) = m.episode_return_mean {
                let found = csv.lines().any(|l| {
                    let c: Vec<&str> = l.split(',').collect();
                    c[0] == name
                        && c[1] == "hopper"
                        && c[4] == m.global_step.to_string()
                        && c[5] == "episode_return_mean"
                        && c[6].parse::<f64>().unwrap() == r
                });
                assert!(found, "{name} step {}: return {r} missing from the CSV", m.global_step);
            }
        }
    }
}

#[test]
fn fourrooms_writes_log_figures_and_summary() {
    let out = tmp("fourrooms");
    let stdout = run_ok(bin().args(["fourrooms", "--runs", "4", "--episodes", "1200", "--seed", "3", "--out"]).arg(&out));
    assert!(stdout.contains("| 1000–1100 |"), "{stdout}");
    let log = stdout.lines().find_map(|l| l.strip_prefix("log: ")).expect("log path");
    let run = deoc::log::read_run(Path::new(log)).unwrap();
    let msgs = &run.other_topics["/fourrooms/run"];
    assert_eq!(msgs.len(), 8, "4 runs × 2 algorithms");
    let first = &msgs[0].json;
    assert_eq!(first["steps_per_episode"].as_array().unwrap().len(), 1200);
    assert_eq!(first["termination_final"].as_array().unwrap().len(), 4, "K = 4 options");
    assert_eq!(first["termination_final"][0].as_array().unwrap().len(), 104, "one β per free cell");
    for name in ["fig4_2_steps", "fig4_1_oc", "fig4_1_tdeoc"] {
        assert!(is_png(&out.join(format!("{name}.png"))), "{name}.png");
        assert!(is_svg(&out.join(format!("{name}.svg"))), "{name}.svg");
    }
    // Same seed, same numbers.
    let again = run_ok(bin().args(["fourrooms", "--runs", "4", "--episodes", "1200", "--seed", "3", "--out"]).arg(tmp("fourrooms2")));
    let table = |s: &str| s.lines().filter(|l| l.starts_with("| 9") || l.starts_with("| 1")).map(String::from).collect::<Vec<_>>();
    assert_eq!(table(&stdout), table(&again));
}
