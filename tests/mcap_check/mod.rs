//! The independent MCAP reader used by the tests: the PyPI `mcap` package via
//! scripts/check_mcap.py (installed by scripts/setup).
use std::path::Path;
use std::process::Command;

/// Runs scripts/check_mcap.py on `path`; fails (never skips) if python3 or `mcap` is missing.
pub fn check_with_python(path: &Path) -> serde_json::Value {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/check_mcap.py");
    let out = Command::new("python3")
        .arg(&script)
        .arg(path)
        .output()
        .unwrap_or_else(|e| panic!("cannot run python3 ({e}): install Python 3 and then `pip install mcap` to run this test"));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_ne!(out.status.code(), Some(3), "Python package `mcap` missing: run `pip install mcap` ({stderr})");
    serde_json::from_slice(&out.stdout).unwrap_or_else(|e| panic!("check_mcap.py printed no JSON ({e}); stderr: {stderr}"))
}
