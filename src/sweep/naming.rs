//! Run names, which are also the run folders' names and words of the Slurm array script:
//! `<task>-<algo>[-<key>=<value>…]-s<seed>`.
//!
//! A grid value is written **plain** — as before this module existed, so old sweep folders still
//! resume — when its text is made of letters, digits and `- _ . +` only and no other value of its
//! axis has the same text: a string as it is, a number or boolean as JSON writes it, an array of
//! such values joined with `x` (`[64, 64]` → `64x64`). Any other value is **encoded**: `@` and
//! the string percent-encoded (`m/hopper.xml` → `@m%2Fhopper.xml`), or, for a value that is not
//! a string, `@@` and its JSON text percent-encoded (`1` beside `"1"` → `@@1`). Percent-encoding
//! keeps letters, digits and `- _ . +` and writes every other byte as `%XX`.
//!
//! Why this is injective: plain texts contain neither `@` nor `%` and are unique within their
//! axis; encoded texts start with `@`, a string's never continues with `@` (it would be `%40`),
//! and percent-encoding and JSON text are both one-to-one. A name holds the axes of its
//! (task, algorithm) in a fixed order and no text contains `=`, so names differ when values do.
//! Every name is a safe file name and shell word: no `/`, no space, quote, `$`, `` ` ``, `~`,
//! `*` or newline, never `.` or `..`; at most [`MAX_NAME_BYTES`] bytes (checked by the plan).
use serde_json::Value as Json;

/// The longest run name: one path component on Linux, macOS and the usual cluster file systems.
pub const MAX_NAME_BYTES: usize = 255;

/// Whether `c` may appear in a plain value text (the characters run names always had).
fn plain_char(c: char) -> bool {
    c.is_ascii_alphanumeric() || "-_.+".contains(c)
}

/// The plain text of a value, if it has one (not yet checked for collisions within its axis).
fn plain_text(v: &Json) -> Option<String> {
    let text = match v {
        Json::String(s) => s.clone(),
        Json::Number(n) => n.to_string(),
        Json::Bool(b) => b.to_string(),
        Json::Array(a) if a.iter().all(|e| !e.is_array()) => a.iter().map(plain_text).collect::<Option<Vec<_>>>()?.join("x"),
        _ => return None,
    };
    (!text.is_empty() && text.chars().all(plain_char)).then_some(text)
}

/// Percent-encodes every byte of `s` that is not a plain character.
fn percent_encode(s: &str) -> String {
    s.bytes().map(|b| if plain_char(char::from(b)) { char::from(b).to_string() } else { format!("%{b:02X}") }).collect()
}

/// The encoded text of a value (`@…` for strings, `@@…` for the rest).
fn encoded_text(v: &Json) -> String {
    match v {
        Json::String(s) => format!("@{}", percent_encode(s)),
        other => format!("@@{}", percent_encode(&other.to_string())),
    }
}

/// The texts of an axis's values in run names, in the same order: plain where that is safe and
/// unambiguous within the axis, encoded otherwise (see the module docs).
pub fn axis_texts(values: &[Json]) -> Vec<String> {
    let plain: Vec<Option<String>> = values.iter().map(plain_text).collect();
    values
        .iter()
        .zip(&plain)
        .map(|(v, p)| match p {
            Some(text) if plain.iter().filter(|q| q.as_deref() == Some(text)).count() == 1 => text.clone(),
            _ => encoded_text(v),
        })
        .collect()
}

/// A run's name from its task, algorithm, `(key, value text)` pairs in axis order, and seed.
pub fn run_name(task: &str, algo: &str, grid: &[(&str, &str)], seed: u64) -> String {
    let grid: String = grid.iter().map(|(k, v)| format!("-{k}={v}")).collect();
    format!("{task}-{algo}{grid}-s{seed}")
}
