//! Resolves the inputs of `plot`, `summarize` and `report`: files as given, directories searched
//! recursively for `*.mcap`.

use std::path::{Path, PathBuf};

use super::error::ResultsError;

/// All run files named by `inputs`, sorted within each directory; explicit files are kept as is.
pub fn collect_run_files(inputs: &[PathBuf]) -> Result<Vec<PathBuf>, ResultsError> {
    let mut files = Vec::new();
    for input in inputs {
        if input.is_dir() {
            walk(input, &mut files)?;
        } else if input.exists() {
            files.push(input.clone());
        } else {
            return Err(ResultsError::InputMissing { path: input.clone() });
        }
    }
    Ok(files)
}

/// Appends the `*.mcap` files under `dir` (recursively, sorted by path).
fn walk(dir: &Path, out: &mut Vec<PathBuf>) -> Result<(), ResultsError> {
    let io_err = |source| ResultsError::Io { path: dir.to_path_buf(), source };
    let mut entries: Vec<PathBuf> =
        std::fs::read_dir(dir).map_err(io_err)?.map(|e| e.map(|e| e.path())).collect::<Result<_, _>>().map_err(io_err)?;
    entries.sort();
    for path in entries {
        if path.is_dir() {
            walk(&path, out)?;
        } else if path.extension().is_some_and(|e| e == "mcap") && !crate::log::parts::is_later_part(&path) && !is_record_beside_log(&path)
        {
            // A resumed run's later parts are read together with its first part; a compact
            // record beside its full log is the same run again.
            out.push(path);
        }
    }
    Ok(())
}

/// True for a compact record kept in a sweep's run folder (`<run>.record.mcap`): the full log
/// beside it is read instead.
fn is_record_beside_log(path: &Path) -> bool {
    path.file_name().is_some_and(|n| n.to_string_lossy().ends_with(crate::log::compact::RECORD_SUFFIX))
}
