//! Typed errors: unusable log directory, non-MCAP input, empty (killed before first flush) file.

use std::path::{Path, PathBuf};

use deoc::log::{read_run, LogError, RunLog};

/// A fresh directory for one test.
fn tempdir(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("log_errors_{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn directory_under_a_regular_file_is_a_clear_error() {
    let dir = tempdir("unwritable");
    let file = dir.join("plain-file");
    std::fs::write(&file, b"x").unwrap();
    let bad = file.join("runs");
    let err = RunLog::create(&bad, "run").expect_err("must fail");
    assert!(matches!(&err, LogError::DirNotWritable { path, .. } if path == &bad), "{err:?}");
    let msg = err.to_string();
    assert!(msg.contains(&bad.display().to_string()), "{msg}");
    assert!(msg.contains("writable directory"), "{msg}");
}

#[test]
fn creates_missing_directories() {
    let dir = tempdir("nested").join("a/b");
    let mut log = RunLog::create(&dir, "x").unwrap();
    log.finish().unwrap();
    assert!(dir.join("x.mcap").is_file());
}

#[test]
fn non_mcap_file_names_the_file() {
    let dir = tempdir("notmcap");
    let path = dir.join("notes.mcap");
    std::fs::write(&path, b"this is not an mcap file").unwrap();
    let err = read_run(&path).expect_err("must fail");
    assert!(matches!(&err, LogError::NotMcap { path: p } if p == &path), "{err:?}");
    assert!(err.to_string().contains("notes.mcap"));
}

#[test]
fn missing_file_is_an_io_error_naming_it() {
    let path = tempdir("missing").join("gone.mcap");
    let err = read_run(&path).expect_err("must fail");
    assert!(matches!(err, LogError::Io { .. }));
    assert!(err.to_string().contains("gone.mcap"));
}

#[test]
fn empty_file_is_an_empty_truncated_run() {
    let path = tempdir("empty").join("empty.mcap");
    std::fs::write(&path, b"").unwrap();
    let run = read_run(&path).unwrap();
    assert!(run.truncated);
    assert!(run.iterations.is_empty());
}

#[test]
fn config_must_be_an_object_and_topics_must_not_change_schema() {
    let dir = tempdir("config");
    let mut log = RunLog::create(&dir, "c").unwrap();
    let err = log.write_config(&vec![1, 2]).expect_err("array is no config");
    assert!(matches!(err, LogError::ConfigNotObject { .. }));
    let a = deoc::log::Topic::new("/t", "a", "{}");
    let b = deoc::log::Topic::new("/t", "b", "{}");
    log.log(&a, 0, &1).unwrap();
    let err = log.log(&b, 0, &1).expect_err("conflict");
    assert!(matches!(err, LogError::TopicConflict { .. }), "{err}");
    log.finish().unwrap();
    assert!(matches!(log.flush(), Err(LogError::Finished { .. })));
}

#[test]
fn a_record_claiming_2_to_the_60_bytes_in_a_zstd_chunk_is_refused_by_name() {
    // tests/fuzz_corpus/make_hostile_mcap.py: one zstd chunk whose first record claims 2^60
    // (and 2^64 - 1) bytes. The mcap crate's ChunkFlattener reserved that much and aborted.
    let dir = tempdir("hostile");
    for (name, claimed) in [("hostile-len60.mcap", "1152921504606846976"), ("hostile-lenmax.mcap", "18446744073709551615")] {
        let file = dir.join(name);
        std::fs::copy(Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fuzz_corpus/mcap").join(name), &file).unwrap();
        let err = read_run(&file).expect_err("a 2^60-byte record is refused");
        assert!(matches!(&err, LogError::RecordTooLarge { path, .. } if path == &file), "{err:?}");
        let msg = err.to_string();
        assert!(msg.contains(claimed) && msg.contains("64 MiB") && msg.contains(name), "{msg}");
    }
}
