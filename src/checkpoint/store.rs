//! Checkpoint files in a run folder: atomic writes keeping the last two, loading with
//! fallback to the previous one, and finding the run a folder holds.
use super::format::{decode, encode};
use super::{Checkpoint, CheckpointError};
use std::fs::{File, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};

/// `<dir>/<stem>.ckpt`: the latest checkpoint.
pub fn checkpoint_path(dir: &Path, stem: &str) -> PathBuf {
    dir.join(format!("{stem}.ckpt"))
}

/// `<dir>/<stem>.prev.ckpt`: the one before it.
pub fn previous_path(dir: &Path, stem: &str) -> PathBuf {
    dir.join(format!("{stem}.prev.ckpt"))
}

/// `<dir>/<stem>.ckpt.corrupt`: a latest checkpoint that did not load, kept for inspection.
pub fn corrupt_path(dir: &Path, stem: &str) -> PathBuf {
    dir.join(format!("{stem}.ckpt.corrupt"))
}

/// Moves an unreadable latest checkpoint aside to [`corrupt_path`] (a run resuming from the
/// previous one does this), so that the next [`save`] keeps the good previous checkpoint
/// instead of rotating the bad file into its place; nothing to do when there is no latest.
pub fn set_aside_latest(dir: &Path, stem: &str) -> Result<Option<PathBuf>, CheckpointError> {
    let latest = checkpoint_path(dir, stem);
    if !latest.exists() {
        return Ok(None);
    }
    let aside = corrupt_path(dir, stem);
    std::fs::rename(&latest, &aside).map_err(io(&aside))?;
    Ok(Some(aside))
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> CheckpointError + '_ {
    move |source| CheckpointError::Io { path: path.to_path_buf(), source }
}

/// Writes `c` as the latest checkpoint of `stem` in `dir`, keeping the previous one; atomic
/// (a crash leaves either the old or the new file in place, never a partial one).
pub fn save(dir: &Path, stem: &str, c: &Checkpoint) -> Result<PathBuf, CheckpointError> {
    let path = checkpoint_path(dir, stem);
    let bytes = encode(c).map_err(|reason| CheckpointError::Decode { path: path.clone(), part: "payload", reason })?;
    let tmp = dir.join(format!("{stem}.ckpt.tmp"));
    let written = write_synced(&tmp, &bytes);
    if written.is_err() {
        // A failed write (a full disk, most often) leaves no partial file to fill the disk further.
        let _ = std::fs::remove_file(&tmp);
    }
    written?;
    if path.exists() {
        let prev = previous_path(dir, stem);
        std::fs::rename(&path, &prev).map_err(io(&prev))?;
    }
    std::fs::rename(&tmp, &path).map_err(io(&path))?;
    // The renames are durable once the folder is synced.
    File::open(dir).and_then(|d| d.sync_all()).map_err(io(dir))?;
    Ok(path)
}

/// Writes `bytes` to a new file at `path` and syncs it.
fn write_synced(path: &Path, bytes: &[u8]) -> Result<(), CheckpointError> {
    let mut f = OpenOptions::new().write(true).create(true).truncate(true).open(path).map_err(io(path))?;
    f.write_all(bytes).map_err(io(path))?;
    f.sync_all().map_err(io(path))
}

/// A loaded checkpoint and where it came from.
#[derive(Debug)]
pub struct Loaded {
    /// The checkpoint.
    pub checkpoint: Checkpoint,
    /// The file it was read from.
    pub path: PathBuf,
    /// Set when the latest file was unreadable and the previous one was used: why.
    pub fell_back: Option<String>,
}

/// The header of a checkpoint file, reading only its first bytes (for status tables).
pub fn read_header_file(path: &Path) -> Result<super::CheckpointHeader, CheckpointError> {
    use std::io::Read;
    let mut head = Vec::new();
    File::open(path).and_then(|f| f.take(64 * 1024).read_to_end(&mut head)).map_err(io(path))?;
    super::format::read_header(path, &head)
}

fn read(path: &Path) -> Result<Checkpoint, CheckpointError> {
    let bytes = std::fs::read(path).map_err(io(path))?;
    decode(path, &bytes)
}

/// Loads the latest checkpoint of `stem`, or the previous one if the latest is missing or
/// corrupt (saying why in `fell_back`).
pub fn load_latest(dir: &Path, stem: &str) -> Result<Loaded, CheckpointError> {
    let latest = checkpoint_path(dir, stem);
    match read(&latest) {
        Ok(checkpoint) => Ok(Loaded { checkpoint, path: latest, fell_back: None }),
        Err(e) => {
            let prev = previous_path(dir, stem);
            if !prev.exists() {
                return Err(CheckpointError::NoneReadable {
                    dir: dir.to_path_buf(),
                    stem: stem.to_string(),
                    latest: Box::new(e),
                    previous: "none kept".into(),
                });
            }
            match read(&prev) {
                Ok(checkpoint) => Ok(Loaded { checkpoint, path: prev, fell_back: Some(e.to_string()) }),
                Err(p) => Err(CheckpointError::NoneReadable {
                    dir: dir.to_path_buf(),
                    stem: stem.to_string(),
                    latest: Box::new(e),
                    previous: p.to_string(),
                }),
            }
        }
    }
}

/// The one run stem with a checkpoint in `dir` (`<stem>.ckpt` or `<stem>.prev.ckpt`); an error
/// if there is none or more than one.
pub fn find_run_stem(dir: &Path) -> Result<String, CheckpointError> {
    let mut stems: Vec<String> = std::fs::read_dir(dir)
        .map_err(io(dir))?
        .filter_map(|e| e.ok())
        .filter_map(|e| {
            let name = e.file_name().to_string_lossy().into_owned();
            name.strip_suffix(".prev.ckpt").or_else(|| name.strip_suffix(".ckpt")).map(str::to_string)
        })
        .collect();
    stems.sort();
    stems.dedup();
    match stems.len() {
        0 => Err(CheckpointError::NoCheckpoint { dir: dir.to_path_buf() }),
        1 => Ok(stems.remove(0)),
        _ => Err(CheckpointError::Ambiguous { dir: dir.to_path_buf(), candidates: stems }),
    }
}
