//! Four-rooms settings: the original's goal carry-over (algorithms.md §9 row 11), per-algorithm
//! agent settings, validation, every setting on the `fourrooms` command line (and in the logged
//! config), and `fourrooms --tune`.
use deoc::fourrooms::config::{AgentConfig, Algorithm, AlgorithmAgent, ExperimentConfig, LearningRates};
use deoc::fourrooms::env::{BOTTOM_RIGHT_ROOM, DEFAULT_GOAL};
use deoc::fourrooms::experiment::{run_experiment, run_single};
use deoc::fourrooms::summary::window_mean;
use deoc::fourrooms::tune::{apply, grid, tune, TuneConfig};
use std::path::{Path, PathBuf};
use std::process::Command;

fn small(runs: usize, seed: u64) -> ExperimentConfig {
    ExperimentConfig {
        runs,
        episodes: 60,
        goal_move_episode: Some(30),
        snapshot_after_episodes: 30,
        root_seed: seed,
        bootstrap_resamples: 200,
        ..ExperimentConfig::default()
    }
}

fn none(_: usize, _: usize) {}

#[test]
fn goal_carry_over_chains_the_runs_of_each_algorithm() {
    let default = run_experiment(&small(5, 9), &none).unwrap();
    let carried = run_experiment(&ExperimentConfig { goal_carry_over: true, threads: 3, ..small(5, 9) }, &none).unwrap();
    for (d, c) in default.algorithms.iter().zip(&carried.algorithms) {
        assert!(d.runs.iter().all(|r| r.initial_goal == DEFAULT_GOAL), "default: every run starts at 62");
        assert_eq!(c.runs[0], d.runs[0], "run 0 is the same in both modes");
        for i in 1..5 {
            assert_eq!(c.runs[i].initial_goal, c.runs[i - 1].moved_goal.unwrap(), "run {i} starts at run {}'s moved goal", i - 1);
            assert!(BOTTOM_RIGHT_ROOM.contains(&c.runs[i].initial_goal));
        }
        // A run that starts elsewhere learns differently (same RNG stream, different goal).
        assert!((1..5).any(|i| c.runs[i].steps_per_episode != d.runs[i].steps_per_episode));
    }
    // The chain does not depend on the thread count.
    let one_thread = run_experiment(&ExperimentConfig { goal_carry_over: true, threads: 1, ..small(5, 9) }, &none).unwrap();
    assert_eq!(one_thread.algorithms, carried.algorithms);
    // Without a goal move there is nothing to carry: every run starts at 62.
    let still = run_experiment(&ExperimentConfig { goal_carry_over: true, goal_move_episode: None, ..small(3, 9) }, &none).unwrap();
    assert!(still.algorithms.iter().flat_map(|a| &a.runs).all(|r| r.initial_goal == DEFAULT_GOAL && r.moved_goal.is_none()));
}

#[test]
fn agent_overrides_apply_to_their_algorithm_only() {
    let base = small(3, 2);
    let lr = LearningRates { critic: 0.25, action_critic: 0.25, intra: 0.02, termination: 0.2 };
    let tuned = ExperimentConfig {
        agent_overrides: vec![AlgorithmAgent { algorithm: Algorithm::Tdeoc, agent: base.agent.with_learning_rates(Algorithm::Tdeoc, lr) }],
        ..base.clone()
    };
    assert_eq!(tuned.agent_for(Algorithm::Oc), &base.agent);
    assert_eq!(tuned.agent_for(Algorithm::Tdeoc).learning_rates(Algorithm::Tdeoc), lr);
    assert_eq!(tuned.agent_for(Algorithm::Tdeoc).lr_term_oc, base.agent.lr_term_oc, "only TDEOC's termination lr changes");
    let (a, b) = (run_experiment(&base, &none).unwrap(), run_experiment(&tuned, &none).unwrap());
    assert_eq!(a.runs(Algorithm::Oc), b.runs(Algorithm::Oc));
    assert_ne!(a.runs(Algorithm::Tdeoc), b.runs(Algorithm::Tdeoc));
    assert_eq!(run_single(&tuned, Algorithm::Tdeoc, 1).unwrap(), b.runs(Algorithm::Tdeoc).unwrap()[1]);
}

#[test]
fn bad_settings_are_rejected_with_the_field_named() {
    let check = |c: ExperimentConfig, needle: &str| {
        let err = run_experiment(&c, &none).unwrap_err().to_string();
        assert!(err.contains(needle), "{err}");
    };
    check(ExperimentConfig { agent: AgentConfig { lr_intra: -0.1, ..AgentConfig::default() }, ..small(1, 0) }, "lr_intra = -0.1");
    check(ExperimentConfig { agent: AgentConfig { lr_term_tdeoc: f64::NAN, ..AgentConfig::default() }, ..small(1, 0) }, "lr_term_tdeoc");
    check(
        ExperimentConfig { agent: AgentConfig { termination_init: f64::INFINITY, ..AgentConfig::default() }, ..small(1, 0) },
        "termination_init",
    );
    check(ExperimentConfig { bootstrap_resamples: 0, ..small(1, 0) }, "bootstrap_resamples");
    let mut c = small(1, 0);
    c.env.initial_goal = 104;
    check(c, "goal cell = 104");
    let bad_override = ExperimentConfig {
        agent_overrides: vec![AlgorithmAgent {
            algorithm: Algorithm::Oc,
            agent: AgentConfig { lr_critic: -1.0, ..AgentConfig::default() },
        }],
        ..small(1, 0)
    };
    check(bad_override, "lr_critic = -1");
}

#[test]
fn grid_crosses_the_factors_over_the_four_rates() {
    let base = AgentConfig::default().learning_rates(Algorithm::Oc);
    assert_eq!(base, LearningRates { critic: 0.5, action_critic: 0.5, intra: 1e-2, termination: 1e-1 });
    let g = grid(base, &[0.5, 1.0, 2.0]);
    assert_eq!(g.len(), 81);
    assert_eq!(g[0], LearningRates { critic: 0.25, action_critic: 0.25, intra: 5e-3, termination: 5e-2 });
    assert_eq!(g[40], base, "the middle point is Table A.1");
    assert_eq!(g[80], LearningRates { critic: 1.0, action_critic: 1.0, intra: 2e-2, termination: 2e-1 });
    assert_eq!(g[1].termination, 1e-1, "termination varies fastest");
    assert_eq!(AgentConfig::default().learning_rates(Algorithm::Tdeoc).termination, 5e-2);
}

#[test]
fn tuning_picks_the_lowest_score_and_scores_are_reproducible() {
    let config = small(3, 0);
    let t = TuneConfig { factors: vec![1.0, 2.0], runs: 3, seed: 5 };
    let result = tune(&config, &t, &none).unwrap();
    assert_eq!(result.window, (30, 60));
    for a in &result.algorithms {
        assert_eq!(a.points.len(), 16);
        assert_eq!(a.untuned, Some(0));
        assert_eq!(a.points[0].learning_rates, config.agent.learning_rates(a.algorithm));
        let min = a.points.iter().map(|p| p.score).fold(f64::INFINITY, f64::min);
        assert_eq!(a.best().score, min);
        assert_eq!(a.chosen, a.points.iter().position(|p| p.score == min).unwrap(), "ties go to the first point");
        // A point's score is the 30–60 mean of that setting run on the tuning seed.
        let p = &a.points[7];
        let direct = ExperimentConfig {
            algorithms: vec![a.algorithm],
            root_seed: 5,
            agent_overrides: vec![AlgorithmAgent {
                algorithm: a.algorithm,
                agent: config.agent.with_learning_rates(a.algorithm, p.learning_rates),
            }],
            ..config.clone()
        };
        let runs = run_experiment(&direct, &none).unwrap();
        assert_eq!(window_mean(runs.runs(a.algorithm).unwrap(), 30, 60).unwrap().mean, p.score);
    }
    let applied = apply(&config, &result);
    for a in &result.algorithms {
        assert_eq!(applied.agent_for(a.algorithm).learning_rates(a.algorithm), a.best().learning_rates);
    }
    assert_eq!(tune(&config, &t, &none).unwrap(), result, "same seed, same search");
    // Evaluating on the tuning seed is refused; so is tuning without a goal move.
    let err = tune(&config, &TuneConfig { seed: 0, ..t.clone() }, &none).unwrap_err().to_string();
    assert!(err.contains("equals the tuning seed"), "{err}");
    let err = tune(&ExperimentConfig { goal_move_episode: None, ..config }, &t, &none).unwrap_err().to_string();
    assert!(err.contains("goal_move_episode"), "{err}");
}

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_mujoco-train"))
}

fn tmp(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("fourrooms_settings_{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn run_cli(args: &[&str], out: &Path) -> (String, deoc::log::RunRecord) {
    let o = bin().arg("fourrooms").args(args).arg("--out").arg(out).output().unwrap();
    assert!(o.status.success(), "{args:?}: {}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8(o.stdout).unwrap();
    let log = stdout.lines().find_map(|l| l.strip_prefix("log: ")).expect("log path").to_string();
    (stdout, deoc::log::read_run(Path::new(&log)).unwrap())
}

#[test]
fn every_setting_is_on_the_command_line_and_in_the_logged_config() {
    let args = [
        "--runs",
        "2",
        "--episodes",
        "40",
        "--goal-move",
        "20",
        "--seed",
        "4",
        "--options",
        "3",
        "--intra-option-temperature",
        "0.002",
        "--pi-omega-temperature",
        "0.003",
        "--lr-critic",
        "0.4",
        "--lr-action-critic",
        "0.3",
        "--lr-intra",
        "0.02",
        "--lr-term-oc",
        "0.2",
        "--lr-term-tdeoc",
        "0.07",
        "--discount",
        "0.98",
        "--termination-init",
        "-0.5",
        "--intra-option-baseline",
        "--bonus-pairs",
        "2",
        "--bonus-pair-sampling",
        "original-with-replacement",
        "--bonus-prob-clip",
        "1e-12",
        "--original-cached-critic-value",
        "--slip-probability",
        "0.25",
        "--max-steps",
        "500",
        "--initial-goal",
        "61",
        "--goal-move-cells",
        "70,71",
        "--snapshot-after",
        "10",
        "--goal-carry-over",
        "--bootstrap-resamples",
        "300",
    ];
    let (stdout, run) = run_cli(&args, &tmp("all"));
    let c = &run.config;
    let a = &c["agent"];
    for (key, want) in [
        ("intra_option_temperature", 0.002),
        ("pi_omega_temperature", 0.003),
        ("lr_critic", 0.4),
        ("lr_action_critic", 0.3),
        ("lr_intra", 0.02),
        ("lr_term_oc", 0.2),
        ("lr_term_tdeoc", 0.07),
        ("discount", 0.98),
        ("termination_init", -0.5),
        ("bonus_prob_clip", 1e-12),
    ] {
        assert_eq!(a[key].as_f64(), Some(want), "agent.{key}");
    }
    assert_eq!((a["num_options"].as_u64(), a["bonus_pairs"].as_u64()), (Some(3), Some(2)));
    assert_eq!(a["bonus_pair_sampling"], "original-with-replacement");
    assert_eq!((a["intra_option_baseline"].as_bool(), a["original_cached_critic_value"].as_bool()), (Some(true), Some(true)));
    assert_eq!(
        (c["env"]["slip_probability"].as_f64(), c["env"]["max_steps"].as_u64(), c["env"]["initial_goal"].as_u64()),
        (Some(0.25), Some(500), Some(61))
    );
    assert_eq!(c["env"]["goal_move_cells"], serde_json::json!([70, 71]));
    assert_eq!(
        (c["snapshot_after_episodes"].as_u64(), c["goal_carry_over"].as_bool(), c["bootstrap_resamples"].as_u64()),
        (Some(10), Some(true), Some(300))
    );
    // The runs followed the settings: run 0 starts at 61, run 1 at run 0's moved goal (70 or 71).
    let runs = &run.other_topics["/fourrooms/run"];
    let oc: Vec<&serde_json::Value> = runs.iter().map(|m| &m.json).filter(|j| j["algo"] == "oc").collect();
    assert_eq!(oc[0]["initial_goal"], 61);
    assert_eq!(oc[1]["initial_goal"], oc[0]["moved_goal"]);
    assert!(oc[0]["termination_final"].as_array().unwrap().len() == 3, "K = 3");
    // The recovery statistics are in the log and the summary.
    let rec = &run.other_topics["/fourrooms/recovery"][0].json;
    assert_eq!((rec["move_episode"].as_u64(), rec["resamples"].as_u64()), (Some(20), Some(300)));
    assert_eq!(rec["algorithms"].as_array().unwrap().len(), 2);
    assert_eq!(rec["gap"]["windows"].as_array().unwrap().len(), 3);
    assert!(stdout.contains("| peak per-episode mean, 20–40 |"), "{stdout}");
}

#[test]
fn bad_flag_values_fail_with_clear_messages() {
    let fails = |args: &[&str], needle: &str| {
        let o = bin().arg("fourrooms").args(args).arg("--out").arg(tmp("bad")).output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success() && err.contains(needle), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{err}");
    };
    fails(&["--lr-critic", "-1"], "lr_critic = -1");
    fails(&["--bonus-pair-sampling", "sometimes"], "valid values: without-replacement, original-with-replacement");
    fails(&["--initial-goal", "300"], "goal cell = 300");
    fails(&["--tune", "--tune-seed", "0", "--seed", "0", "--runs", "1", "--episodes", "20", "--goal-move", "10"], "equals the tuning seed");
    fails(&["--tune-runs", "3"], "--tune");
}

#[test]
fn tune_on_the_command_line_evaluates_the_chosen_rates_on_fresh_seeds() {
    let args = [
        "--tune",
        "--tune-factors",
        "1,2",
        "--tune-runs",
        "2",
        "--tune-seed",
        "8",
        "--runs",
        "2",
        "--episodes",
        "40",
        "--goal-move",
        "20",
        "--seed",
        "3",
        "--bootstrap-resamples",
        "100",
    ];
    let (stdout, run) = run_cli(&args, &tmp("tune"));
    assert!(
        stdout.contains("Tuning: 16 grid points per algorithm (2 runs each, seed 8), score = mean steps over episodes 20–40"),
        "{stdout}"
    );
    let tunes = &run.other_topics["/fourrooms/tune"];
    assert_eq!(tunes.len(), 2, "one message per algorithm");
    let overrides = run.config["agent_overrides"].as_array().unwrap();
    assert_eq!(overrides.len(), 2);
    for t in tunes.iter().map(|m| &m.json) {
        let points = t["points"].as_array().unwrap();
        assert_eq!(points.len(), 16);
        let chosen = &points[t["chosen"].as_u64().unwrap() as usize];
        let best = points.iter().map(|p| p["score"].as_f64().unwrap()).fold(f64::INFINITY, f64::min);
        assert_eq!(chosen["score"].as_f64(), Some(best));
        let o = overrides.iter().find(|o| o["algorithm"] == t["algorithm"]).unwrap();
        let lr = &chosen["learning_rates"];
        assert_eq!(o["agent"]["lr_critic"], lr["critic"]);
        assert_eq!(o["agent"]["lr_intra"], lr["intra"]);
        let term = if t["algorithm"] == "oc" { "lr_term_oc" } else { "lr_term_tdeoc" };
        assert_eq!(o["agent"][term], lr["termination"]);
    }
    assert_eq!(run.config["root_seed"], 3, "evaluated on --seed, not the tuning seed");
}

/// Found by the CLI fuzzer (issue 19 §3): `fourrooms --tune --tune-factors` with 200 factors
/// built its 200⁴-point grid whole before the first run and aborted (51 GB). The grid is bounded
/// at `MAX_GRID_POINTS` (10 factors); more are refused naming `tune_factors` before anything runs.
#[test]
fn tune_refuses_a_grid_above_its_bound() {
    use deoc::fourrooms::tune::{check, MAX_GRID_POINTS};
    assert_eq!(MAX_GRID_POINTS, 10_000);
    let config = small(1, 9);
    let ten = TuneConfig { factors: vec![1.0; 10], runs: 1, seed: 1 };
    assert_eq!(check(&config, &ten).unwrap(), (30, 60));
    for n in [11, 200, 70_000] {
        let t = TuneConfig { factors: vec![1.0; n], runs: 1, seed: 1 };
        let err = tune(&config, &t, &none).unwrap_err().to_string();
        assert!(err.contains("tune_factors") && err.contains(&format!("{n} factors")), "{n}: {err}");
    }
}
