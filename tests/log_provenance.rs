//! Provenance: the git revision and dirty flag of a checkout and of the binary's build, build-time rustc version, metadata round trip.

use std::path::Path;
use std::process::Command;
use std::time::{Duration, UNIX_EPOCH};

use deoc::log::Provenance;

/// Runs git in `dir`, panicking with the command on failure.
fn git(dir: &Path, args: &[&str]) {
    let ok = Command::new("git").arg("-C").arg(dir).args(args).status().expect("git installed").success();
    assert!(ok, "git {args:?} failed");
}

#[test]
fn git_revision_and_dirty_flag() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("log_provenance_repo");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    git(&dir, &["init", "-q"]);
    std::fs::write(dir.join("a.txt"), "a").unwrap();
    git(&dir, &["add", "a.txt"]);
    git(&dir, &["-c", "user.name=t", "-c", "user.email=t@t", "commit", "-q", "-m", "init"]);
    let start = UNIX_EPOCH + Duration::from_secs(1_797_176_580);
    let p = Provenance::collect_in(&dir, 42, "2.2.2", start);
    assert_eq!(p.git_revision.len(), 40, "{}", p.git_revision);
    assert!(p.git_revision.chars().all(|c| c.is_ascii_hexdigit()));
    assert_eq!(p.git_dirty, "false");
    assert_eq!(p.start_time_utc, "2026-12-13T15:43:00Z");
    assert_eq!(p.seed, "42");
    std::fs::write(dir.join("a.txt"), "changed").unwrap();
    assert_eq!(Provenance::collect_in(&dir, 42, "2.2.2", start).git_dirty, "true");
}

#[test]
fn outside_git_everything_is_unknown_not_an_error() {
    let dir = Path::new("/");
    let p = Provenance::collect_in(dir, 1, "2.2.2", UNIX_EPOCH);
    assert_eq!(p.git_revision, "unknown");
    assert_eq!(p.git_dirty, "unknown");
}

#[test]
fn build_time_versions_and_metadata_round_trip() {
    let p = Provenance::collect(5, "2.2.2");
    assert!(p.rustc_version.starts_with("rustc "), "{}", p.rustc_version);
    assert_eq!(p.crate_version, env!("CARGO_PKG_VERSION"));
    assert!(!p.host.is_empty());
    let m = p.to_metadata();
    assert_eq!(m.len(), 8);
    assert_eq!(Provenance::from_metadata(&m), p);
}

/// The provenance a run records is the binary's source revision (build time): here the test binary
/// was built from this checkout, so it matches the checkout's HEAD, and its dirty flag says whether
/// the build's inputs differed from HEAD.
#[test]
fn a_run_records_the_revision_its_binary_was_built_from() {
    let p = Provenance::collect(5, "2.2.2");
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let (head, _) = deoc::log::provenance::checkout_git(dir);
    assert_eq!(p.git_revision, head, "build.rs did not rerun after HEAD moved");
    let out = Command::new("git")
        .arg("-C")
        .arg(dir)
        .args(["status", "--porcelain", "--", "src", "mjcf", "build.rs", "Cargo.toml", "Cargo.lock"])
        .output()
        .unwrap();
    assert_eq!(p.git_dirty, (!out.stdout.is_empty()).to_string());
}
