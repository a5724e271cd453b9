//! The §9 settings on the training command line: `--head-init` and `--reuse-rule` reach the
//! configuration, are validated, and are written into the run log's config.
use clap::Parser;
use deoc::algo::config::SpecOrOriginal;
use deoc::cli::train::build_config;
use deoc::cli::Cli;
use std::path::Path;
use std::process::Command as Process;

fn parse(args: &[&str]) -> deoc::cli::train::TrainArgs {
    let cli = Cli::try_parse_from(std::iter::once("mujoco-train").chain(args.iter().copied())).unwrap();
    match cli.command.training() {
        Some(("hopper", a)) => a.clone(),
        other => panic!("parsed as {other:?}"),
    }
}

#[test]
fn flags_set_the_fields_and_default_to_spec() {
    let c = build_config("hopper", &parse(&["hopper"])).unwrap();
    assert_eq!((c.head_init, c.reuse_rule), (SpecOrOriginal::Spec, SpecOrOriginal::Spec));
    let c = build_config("hopper", &parse(&["hopper", "--algo", "oc", "--head-init", "original", "--reuse-rule", "original"])).unwrap();
    assert_eq!((c.head_init, c.reuse_rule), (SpecOrOriginal::Original, SpecOrOriginal::Original));
    let err = Cli::try_parse_from(["mujoco-train", "hopper", "--reuse-rule", "orig"]).unwrap_err().to_string();
    assert!(err.contains("--reuse-rule") && err.contains("unknown variant `orig`, expected `spec` or `original`"), "{err}");
    let err = build_config("hopper", &parse(&["hopper", "--algo", "ppo", "--head-init", "original"])).unwrap_err().to_string();
    assert!(err.contains("head_init = spec"), "{err}");
}

#[test]
fn the_settings_are_in_the_logged_config() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("cli_quirk_settings");
    let _ = std::fs::remove_dir_all(&dir);
    let out = Process::new(env!("CARGO_BIN_EXE_mujoco-train"))
        .args(["hopper", "--algo", "oc", "--steps", "512", "--steps-per-iteration", "512", "--epochs", "1", "--progress", "quiet"])
        .args(["--head-init", "original", "--reuse-rule", "original", "--out"])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let stdout = String::from_utf8_lossy(&out.stdout);
    let log = stdout.lines().find_map(|l| l.strip_prefix("log: ")).expect("log path");
    let run = deoc::log::read_run(Path::new(log)).unwrap();
    assert_eq!(run.config["head_init"], "original");
    assert_eq!(run.config["reuse_rule"], "original");
}
