//! Experiment files: expansion into runs (names, presets kept, overrides and their precedence,
//! grids) and every kind of bad file refused with the file, line and key before anything runs.
use deoc::algo::config::Algo;
use deoc::sweep::{plan, Experiment, SweepError};
use std::path::Path;

fn parse(text: &str) -> Result<Experiment, SweepError> {
    Experiment::parse(Path::new("exp.toml"), text)
}

fn runs(text: &str) -> Result<Vec<deoc::sweep::RunPlan>, SweepError> {
    plan(&parse(text)?)
}

const ISSUE_EXAMPLE: &str = r#"name = "quick"
tasks = ["hopper", "halfcheetah"]
algos = ["ppo", "oc", "tdeoc"]
seeds = [20, 21, 22]
steps = 1000000
[settings]
deliberation_cost = 0.0
[grid]
clip_eps = [0.1, 0.2]
[task.halfcheetah]
lr = 2e-4
[algo.tdeoc]
tau = 0.5
"#;

#[test]
fn the_issue_example_expands_to_every_combination_with_presets_kept() {
    let runs = runs(ISSUE_EXAMPLE).unwrap();
    assert_eq!(runs.len(), 2 * 3 * 2 * 3);
    let names: Vec<&str> = runs.iter().map(|r| r.name.as_str()).collect();
    assert_eq!(
        &names[..4],
        ["hopper-ppo-clip_eps=0.1-s20", "hopper-ppo-clip_eps=0.1-s21", "hopper-ppo-clip_eps=0.1-s22", "hopper-ppo-clip_eps=0.2-s20"]
    );
    let get = |name: &str| runs.iter().find(|r| r.name == name).unwrap();
    // Unset settings keep the per-task, per-algorithm presets.
    let ppo = get("hopper-ppo-clip_eps=0.2-s21");
    assert_eq!(
        (ppo.cfg.lr, ppo.cfg.num_options, ppo.cfg.tau, ppo.cfg.clip_eps, ppo.cfg.seed, ppo.cfg.total_steps),
        (3e-4, 1, 0.0, 0.2, 21, 1_000_000)
    );
    let tdeoc = get("hopper-tdeoc-clip_eps=0.1-s20");
    assert_eq!((tdeoc.cfg.lr, tdeoc.cfg.tau, tdeoc.cfg.clip_eps), (1e-4, 0.5, 0.1));
    // Per-task lr, and the termination lr keeps its 2/3 ratio as --lr does.
    let hc = get("halfcheetah-oc-clip_eps=0.1-s22");
    assert_eq!(hc.cfg.lr, 2e-4);
    assert_eq!(hc.cfg.termination_lr, 2e-4 * 2.0 / 3.0);
    // Per-algorithm over per-task: tdeoc on halfcheetah gets lr 2e-4 and tau 0.5.
    let hct = get("halfcheetah-tdeoc-clip_eps=0.2-s20");
    assert_eq!((hct.cfg.lr, hct.cfg.tau), (2e-4, 0.5));
    assert_eq!(hct.grid_values, serde_json::json!({"clip_eps": 0.2}).as_object().unwrap().clone());
    assert_eq!(hct.metadata("quick")["overrides"], r#"{"clip_eps":0.2}"#);
    assert_eq!(hct.algo, Algo::Tdeoc);
}

#[test]
fn grids_in_tables_and_task_options() {
    let text = r#"name = "opts"
tasks = ["hopper-icewall", "hopper"]
algos = ["oc", "tdeoc"]
seeds = [1]
steps = 4096
[algo.tdeoc.grid]
num_options = [2, 3, 4]
[task.hopper-icewall]
switch_after_iterations = 200
obstacle_before = 2.8
obstacle_after = 3.5
"#;
    let runs = runs(text).unwrap();
    assert_eq!(
        runs.iter().map(|r| r.name.as_str()).collect::<Vec<_>>(),
        [
            "hopper-icewall-oc-s1",
            "hopper-icewall-tdeoc-num_options=2-s1",
            "hopper-icewall-tdeoc-num_options=3-s1",
            "hopper-icewall-tdeoc-num_options=4-s1",
            "hopper-oc-s1",
            "hopper-tdeoc-num_options=2-s1",
            "hopper-tdeoc-num_options=3-s1",
            "hopper-tdeoc-num_options=4-s1",
        ]
    );
    let wall = &runs[2];
    assert_eq!(wall.cfg.num_options, 3);
    let switch = wall.env_options.transfer.as_ref().unwrap();
    assert_eq!(switch.switch_after_steps, 200 * 2048);
    assert!(format!("{:?}", switch.obstacle).contains("3.5"));
    assert!(runs[4].env_options.transfer.is_none());
}

/// Asserts the error is at `line` and its message contains every piece of `needles`.
fn refused(text: &str, line: usize, needles: &[&str]) {
    let err = runs(text).expect_err("the file must be refused");
    let msg = err.to_string();
    assert!(msg.contains(&format!("exp.toml:{line}:")) || (line == 0 && msg.starts_with("exp.toml")), "line {line} expected: {msg}");
    for n in needles {
        assert!(msg.contains(n), "{n:?} missing in: {msg}");
    }
}

const HEAD: &str = "name = \"x\"\ntasks = [\"hopper\"]\nalgos = [\"ppo\", \"tdeoc\"]\nseeds = [1, 2]\nsteps = 4096\n";

#[test]
fn bad_files_name_the_line_and_the_key() {
    // Unknown setting, with a suggestion.
    refused(&format!("{HEAD}[settings]\nclip_epsilon = 0.1\n"), 7, &["clip_epsilon", "unknown setting", "did you mean clip_eps"]);
    // Unknown top-level key: an error, not ignored.
    refused(&format!("{HEAD}sedes = [3]\n"), 6, &["sedes", "unknown key"]);
    // Unknown task and algorithm.
    refused("name = \"x\"\ntasks = [\"hoper\"]\nalgos = [\"ppo\"]\nseeds = [1]\nsteps = 1\n", 2, &["unknown task \"hoper\"", "hopper"]);
    refused("name = \"x\"\ntasks = [\"hopper\"]\nalgos = [\"ppo\", \"sac\"]\nseeds = [1]\nsteps = 1\n", 3, &["sac"]);
    // Bad value types, blamed on their own line.
    refused(&format!("{HEAD}[settings]\ngamma = 0.99\nlr = \"fast\"\n"), 8, &["lr", "bad value \"fast\""]);
    refused(&format!("{HEAD}steps = \"many\"\n"), 0, &["steps"]);
    // τ for PPO: the run is named, with the setting's line.
    refused(&format!("{HEAD}[settings]\ntau = 0.5\n"), 0, &["run hopper-ppo-s1", "tau", "line 7"]);
    // A table for a task or algorithm that is not in the lists.
    refused(&format!("{HEAD}[task.walker2d]\nlr = 1e-4\n"), 6, &["walker2d is not in tasks"]);
    refused(&format!("{HEAD}[algo.oc]\nlr = 1e-4\n"), 6, &["oc is not in algos"]);
    // Reserved keys, duplicates, empty grids, a key both fixed and gridded.
    refused(&format!("{HEAD}[settings]\nseed = 3\n"), 7, &["seed", "top-level `seeds`"]);
    refused("name = \"x\"\ntasks = [\"hopper\"]\nalgos = [\"ppo\"]\nseeds = [1, 1]\nsteps = 1\n", 4, &["seed 1 is listed twice"]);
    refused(&format!("{HEAD}[grid]\nclip_eps = []\n"), 7, &["at least one value"]);
    refused(&format!("{HEAD}[grid]\nclip_eps = [0.1]\n[algo.ppo]\nclip_eps = 0.3\n"), 7, &["clip_eps", "either fixed or a grid axis"]);
    // Task options on a task without a switch.
    refused(&format!("{HEAD}[settings]\nswitch_after_iterations = 3\n"), 7, &["transfer tasks only"]);
    // Missing required keys, TOML syntax.
    refused("name = \"x\"\ntasks = [\"hopper\"]\n", 1, &["algos", "missing"]);
    let err = runs("name = \"x\"\ntasks = [\"hopper\"\n").unwrap_err();
    assert!(matches!(err, SweepError::Toml { .. }) && err.to_string().contains("line 2"), "{err}");
}

#[test]
fn the_preset_experiment_files_are_valid() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("experiments");
    let mut seen = Vec::new();
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        // claims.toml is the report's list of the thesis's claims, not an experiment.
        if path.extension().is_some_and(|e| e == "toml") && !path.ends_with("claims.toml") {
            let e = Experiment::load(&path).unwrap_or_else(|err| panic!("{err}"));
            let n = plan(&e).unwrap_or_else(|err| panic!("{err}")).len();
            seen.push((e.name.clone(), n));
        }
    }
    seen.sort();
    let get = |name: &str| seen.iter().find(|(n, _)| n == name).map(|p| p.1);
    assert_eq!(get("quick"), Some(2 * 3 * 3));
    assert_eq!(get("thesis-fig4-3"), Some(4 * 4 * 20));
    assert_eq!(get("thesis-fig3-1"), Some(4 * 2 * 20));
    assert_eq!(get("thesis-humanoid"), Some(4 * 20));
    assert_eq!(get("thesis-options"), Some(4 * 2 * 3 * 20));
    assert_eq!(get("transfer"), Some(3 * 3 * 20));
    assert_eq!(get("transfer-quick"), Some(3 * 3 * 3));
    assert_eq!(get("oneroom"), Some(2 * 5), "a pixel task plans like any other");
}
