//! Error messages that suggest a flag suggest one that exists: an unwritable output directory,
//! for training and for four-rooms, names the directory and suggests `--out`, and every `--flag`
//! the message mentions is listed in that subcommand's `--help`.
use std::path::Path;
use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_mujoco-train"))
}

/// Every `--word` in `text`.
fn flags_in(text: &str) -> Vec<String> {
    text.match_indices("--")
        .map(|(i, _)| text[i..].chars().take_while(|c| c.is_ascii_alphanumeric() || *c == '-').collect::<String>())
        .filter(|f| f.len() > 2)
        .collect()
}

fn check(subcommand: &str, extra: &[&str]) {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("cli_suggested_flags_{subcommand}"));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("a-file");
    std::fs::write(&file, b"x").unwrap();
    let out = bin().arg(subcommand).args(extra).arg("--out").arg(file.join("runs")).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{subcommand}: should fail: {err}");
    assert!(err.contains("a-file"), "{subcommand}: names the directory: {err}");
    let suggested = flags_in(err.lines().find(|l| l.starts_with("error:")).unwrap_or(&err));
    assert!(suggested.contains(&"--out".to_string()), "{subcommand}: suggests --out: {err}");
    let help = String::from_utf8(bin().args([subcommand, "--help"]).output().unwrap().stdout).unwrap();
    for flag in suggested {
        assert!(
            help.contains(&format!("{flag} ")) || help.contains(&format!("{flag}\n")) || help.contains(&format!("{flag} <")),
            "{subcommand}: suggests {flag}, which `{subcommand} --help` does not list"
        );
    }
}

#[test]
fn unwritable_output_directory_suggests_an_existing_flag_for_training() {
    check("hopper", &["--steps", "2048"]);
}

#[test]
fn unwritable_output_directory_suggests_an_existing_flag_for_fourrooms() {
    check("fourrooms", &["--runs", "1", "--episodes", "1"]);
}

#[test]
fn flag_extraction_finds_flags() {
    assert_eq!(flags_in("pass a writable directory (e.g. --log-dir runs/) or --out"), vec!["--log-dir", "--out"]);
}
