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

/// Found by the CLI fuzzer (issue 19 §3): an unknown flag of 48 KB took clap's "did you mean"
/// 2.9 s at the top level (quadratic in its length over every flag of every subcommand; 128 KB,
/// the most Linux passes in one word, about 20 s). A flag name above `MAX_FLAG_NAME` bytes is now
/// refused before clap, at once, with the error kind clap gives an unknown flag; the binary exits
/// with clap's code 2.
#[test]
fn an_over_long_flag_is_refused_at_once() {
    use deoc::cli::{parse_from, MAX_FLAG_NAME};
    assert_eq!(MAX_FLAG_NAME, 256);
    let long = format!("--{}", "a".repeat(48_000));
    for args in [vec!["mujoco-train", long.as_str()], vec!["mujoco-train", "hopper", long.as_str(), "--steps", "2048"]] {
        let start = std::time::Instant::now();
        let err = parse_from(&args).unwrap_err();
        assert!(start.elapsed() < std::time::Duration::from_millis(200), "{:?}", start.elapsed());
        assert_eq!(err.kind(), clap::error::ErrorKind::UnknownArgument);
        assert!(err.to_string().contains("48002 bytes"), "{err}");
    }
    // A value may be long (`--flag=VALUE` counts the name only); a name at the bound goes to clap.
    let value = format!("--out={}", "d".repeat(10_000));
    assert!(parse_from(["mujoco-train", "hopper", value.as_str()]).is_ok());
    let at_bound = format!("--{}", "b".repeat(MAX_FLAG_NAME - 2));
    let err = parse_from(["mujoco-train", "hopper", at_bound.as_str()]).unwrap_err();
    assert_eq!(err.kind(), clap::error::ErrorKind::UnknownArgument);
    assert!(!err.to_string().contains("bytes; a flag name"), "{err}");
    let out = bin().arg(&long).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("48002 bytes"));
}
