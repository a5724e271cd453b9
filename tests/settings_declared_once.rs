//! Every setting is declared once (`deoc::settings`): each `TrainConfig` field and each task
//! setting is accepted under the same name by the CLI (`--kebab-case`) and by experiment files
//! (`snake_case`), and both give the run the same value. The values tried are other than the
//! defaults, so a flag or key that is parsed but not applied fails here.
use clap::Parser;
use deoc::algo::config::{Algo, TrainConfig, SETTINGS};
use deoc::cli::Cli;
use deoc::envs::{EnvOptions, TASK_SETTINGS};
use deoc::sweep::{plan, Experiment};
use serde_json::{json, Value as Json};
use std::path::Path;

/// A valid value other than `default`, for a field of hopper/TDEOC's config.
fn other_value(key: &str, default: &Json) -> Json {
    match default {
        Json::Bool(b) => json!(!b),
        Json::Null => json!(0.5),
        Json::Number(n) if n.is_u64() => json!(n.as_u64().unwrap() * 2),
        Json::Number(n) => {
            let x = n.as_f64().unwrap();
            json!(if x == 0.0 { 0.25 } else { x / 2.0 })
        }
        Json::Array(a) => Json::Array(a.iter().map(|v| json!(v.as_u64().unwrap() / 2)).collect()),
        Json::String(s) => json!(match s.as_str() {
            "tdeoc" => "oc",
            "constant" => "linear",
            "softmax-ce" => "gaussian-kl",
            "batch" => "option",
            "spec" => "original",
            "f32" => "f64",
            other => panic!("{key}: add another value than {other:?} to this test"),
        }),
        Json::Object(_) => panic!("{key}: a table setting; add it to this test"),
    }
}

/// `value` as a CLI argument.
fn as_text(value: &Json) -> String {
    match value {
        Json::String(s) => s.clone(),
        Json::Array(a) => a.iter().map(Json::to_string).collect::<Vec<_>>().join(","),
        other => other.to_string(),
    }
}

/// `value` as TOML.
fn as_toml(value: &Json) -> String {
    match value {
        Json::Array(a) => format!("[{}]", a.iter().map(Json::to_string).collect::<Vec<_>>().join(", ")),
        Json::Number(n) if n.is_f64() => format!("{:?}", n.as_f64().unwrap()),
        other => other.to_string(),
    }
}

/// The configuration and task options `mujoco-train <task> <args>` runs with.
fn from_cli(task: &str, args: &[String]) -> (TrainConfig, EnvOptions) {
    let cli = Cli::try_parse_from(["mujoco-train", task].into_iter().map(String::from).chain(args.iter().cloned()))
        .unwrap_or_else(|e| panic!("{task} {args:?}: {e}"));
    let train = cli.command.training().unwrap_or_else(|| panic!("{task} is a training subcommand")).1;
    deoc::cli::train::configure(task, train).unwrap_or_else(|e| panic!("{task} {args:?}: {e}"))
}

/// The one run of an experiment file on `task` with `algo`, seed 10, the task's default budget
/// and `settings`.
fn from_experiment(task: &str, algo: &str, settings: &str) -> (TrainConfig, EnvOptions) {
    let steps = TrainConfig::for_task(task, algo.parse().unwrap()).unwrap().total_steps;
    let text = format!("name = \"x\"\ntasks = [\"{task}\"]\nalgos = [\"{algo}\"]\nseeds = [10]\nsteps = {steps}\n[settings]\n{settings}\n");
    let experiment = Experiment::parse(Path::new("exp.toml"), &text).unwrap_or_else(|e| panic!("{text}: {e}"));
    let mut runs = plan(&experiment).unwrap_or_else(|e| panic!("{text}: {e}"));
    assert_eq!(runs.len(), 1);
    let run = runs.remove(0);
    (run.cfg, run.env_options)
}

fn field(cfg: &TrainConfig, key: &str) -> Json {
    serde_json::to_value(cfg).unwrap()[key].clone()
}

#[test]
fn the_table_lists_every_train_config_field_in_order() {
    let defaults = serde_json::to_value(TrainConfig::for_task("hopper", Algo::Tdeoc).unwrap()).unwrap();
    let fields: Vec<&str> = defaults.as_object().unwrap().keys().map(String::as_str).collect();
    let table: Vec<&str> = SETTINGS.iter().map(|s| s.key).collect();
    // serde_json's map is sorted; the table keeps declaration order.
    let mut sorted = table.clone();
    sorted.sort_unstable();
    assert_eq!(sorted, fields);
    assert_eq!(table.len(), 46, "{table:?}");
    for s in SETTINGS.iter().chain(TASK_SETTINGS) {
        assert!(!s.help().is_empty(), "{}: a doc comment is its help", s.key);
    }
}

#[test]
fn every_train_config_field_is_a_flag_and_an_experiment_key_under_one_name() {
    let defaults = serde_json::to_value(TrainConfig::for_task("hopper", Algo::Tdeoc).unwrap()).unwrap();
    let reserved_top_level = [("algorithm", "algos"), ("seed", "seeds"), ("total_steps", "steps")];
    let mut tried = 0;
    for s in SETTINGS {
        if s.key == "task" {
            continue; // the subcommand, and the experiment's `tasks`
        }
        let want = other_value(s.key, &defaults[s.key]);
        assert_ne!(want, defaults[s.key], "{}", s.key);
        let (cli_cfg, _) = from_cli("hopper", &[format!("--{}", s.flag()), as_text(&want)]);
        assert_eq!(field(&cli_cfg, s.key), want, "--{} {}", s.flag(), as_text(&want));
        let file_cfg = match reserved_top_level.iter().find(|(k, _)| *k == s.key) {
            // Set by the experiment's top-level key instead of a table's.
            Some((_, top)) => {
                let text = match *top {
                    "algos" => "name = \"x\"\ntasks = [\"hopper\"]\nalgos = [\"oc\"]\nseeds = [10]\nsteps = 1000000\n".to_string(),
                    "seeds" => format!("name = \"x\"\ntasks = [\"hopper\"]\nalgos = [\"tdeoc\"]\nseeds = [{want}]\nsteps = 1000000\n"),
                    _ => format!("name = \"x\"\ntasks = [\"hopper\"]\nalgos = [\"tdeoc\"]\nseeds = [10]\nsteps = {want}\n"),
                };
                plan(&Experiment::parse(Path::new("exp.toml"), &text).unwrap()).unwrap().remove(0).cfg
            }
            None => from_experiment("hopper", "tdeoc", &format!("{} = {}", s.key, as_toml(&want))).0,
        };
        assert_eq!(field(&file_cfg, s.key), want, "{} in an experiment file", s.key);
        // Everything else equal too: the flag and the key do the same to the whole config.
        assert_eq!(cli_cfg, file_cfg, "{}", s.key);
        tried += 1;
    }
    assert_eq!(tried, SETTINGS.len() - 1);
}

#[test]
fn the_short_flags_are_aliases_of_the_field_names() {
    let long = from_cli(
        "hopper",
        &["--algorithm", "oc", "--num-options", "3", "--total-steps", "4096", "--minibatch-size", "64", "--hidden-sizes", "32,16"]
            .map(String::from),
    );
    let short = from_cli(
        "hopper",
        &["--algo", "oc", "--options", "3", "--steps", "4096", "--minibatch", "64", "--hidden", "32,16"].map(String::from),
    );
    assert_eq!(long, short);
    assert_eq!((long.0.num_options, long.0.total_steps, long.0.minibatch_size), (3, 4096, 64));
    assert_eq!(long.0.hidden_sizes, [32, 16]);
}

#[test]
fn lr_without_termination_lr_keeps_the_two_thirds_ratio_on_both_paths() {
    for (cli_args, file) in
        [(vec!["--lr", "3e-4"], "lr = 3e-4"), (vec!["--lr", "3e-4", "--termination-lr", "1e-5"], "lr = 3e-4\ntermination_lr = 1e-5")]
    {
        let (cli, _) = from_cli("hopper", &cli_args.iter().map(|s| s.to_string()).collect::<Vec<_>>());
        let (exp, _) = from_experiment("hopper", "tdeoc", file);
        assert_eq!(cli, exp, "{file}");
    }
    let (cfg, _) = from_experiment("hopper", "tdeoc", "lr = 3e-4");
    assert_eq!(cfg.termination_lr, 3e-4 * 2.0 / 3.0);
    let (cfg, _) = from_experiment("hopper", "tdeoc", "termination_lr = 1e-5\nlr = 3e-4");
    assert_eq!(cfg.termination_lr, 1e-5);
}

#[test]
fn every_task_setting_is_a_flag_and_an_experiment_key_under_one_name() {
    // (task, flags, experiment lines) giving each task setting a value other than its default.
    let cases: [(&str, &[&str], &str); 5] = [
        ("ant", &["--contact-forces"], "contact_forces = true"),
        ("hopper", &["--model", "mjcf/hopper.xml"], "model = \"mjcf/hopper.xml\""),
        ("tmaze", &["--switch-after-iterations", "50"], "switch_after_iterations = 50"),
        ("halfcheetah-hurdle", &["--obstacle-before", "0.3", "--obstacle-after", "0.5"], "obstacle_before = 0.3\nobstacle_after = 0.5"),
        ("oneroom", &["--actions", "miniworld3"], "actions = \"miniworld3\""),
    ];
    let mut covered: Vec<&str> = Vec::new();
    for (task, flags, lines) in cases {
        let (cfg, cli_env) = from_cli(task, &flags.iter().map(|s| s.to_string()).collect::<Vec<_>>());
        let (file_cfg, file_env) = from_experiment(task, "tdeoc", lines);
        assert_eq!(cfg, file_cfg, "{task}");
        assert_eq!(cli_env, file_env, "{task}");
        assert_ne!(cli_env, EnvOptions::default(), "{task}: {flags:?} changes the task");
        covered.extend(lines.lines().map(|l| l.split(" = ").next().unwrap()));
    }
    let mut all: Vec<&str> = TASK_SETTINGS.iter().map(|s| s.key).collect();
    all.sort_unstable();
    covered.sort_unstable();
    assert_eq!(covered, all);
}

#[test]
fn bad_values_are_refused_alike_with_the_setting_named() {
    let bad_cli = |args: &[&str]| Cli::try_parse_from(["mujoco-train", "hopper"].iter().chain(args)).err().map(|e| e.to_string());
    let err = bad_cli(&["--d-scope", "everywhere"]).expect("refused");
    assert!(err.contains("--d-scope") && err.contains("unknown variant `everywhere`") && err.contains("batch"), "{err}");
    let err = bad_cli(&["--epochs", "-1"]).expect("refused");
    assert!(err.contains("--epochs") && err.contains("-1"), "{err}");
    let err = bad_cli(&["--gamma", "fast"]).expect("refused");
    assert!(err.contains("--gamma") && err.contains("fast"), "{err}");
    let text =
        "name = \"x\"\ntasks = [\"hopper\"]\nalgos = [\"tdeoc\"]\nseeds = [10]\nsteps = 1000000\n[settings]\nd_scope = \"everywhere\"\n";
    let err = plan(&Experiment::parse(Path::new("exp.toml"), text).unwrap()).unwrap_err().to_string();
    assert!(err.contains("exp.toml:7") && err.contains("d_scope") && err.contains("unknown variant `everywhere`"), "{err}");
    // One obstacle without the other, on both paths.
    let cli = Cli::try_parse_from(["mujoco-train", "halfcheetah-hurdle", "--obstacle-before", "0.3"]).unwrap();
    let err = deoc::cli::train::configure("halfcheetah-hurdle", cli.command.training().unwrap().1).unwrap_err().to_string();
    assert!(err.contains("obstacle_after"), "{err}");
    let text = "name = \"x\"\ntasks = [\"halfcheetah-hurdle\"]\nalgos = [\"tdeoc\"]\nseeds = [10]\nsteps = 1000000\n[settings]\nobstacle_before = 0.3\n";
    let err = plan(&Experiment::parse(Path::new("exp.toml"), text).unwrap()).unwrap_err().to_string();
    assert!(err.contains("exp.toml:7") && err.contains("obstacle_after"), "{err}");
}
