//! The one declaration of every setting a run takes. [`declare_settings!`] writes a settings
//! struct (`algo::config::TrainConfig`, `envs::TaskSettings`) and its table of [`SettingDecl`]s
//! from one list of fields, so the CLI's flags (`cli/train.rs`), the experiment files' keys
//! (`sweep/settings.rs`), their checks and the logged config all come from the same field: its
//! serde name is the experiment key, its kebab-case form the flag, its doc comment the help, its
//! type the check. Adding a setting is adding a field.

use serde::{de::DeserializeOwned, Serialize};
use serde_json::Value as Json;

/// One setting: a field of a settings struct, as the CLI and the experiment files see it.
#[derive(Debug, Clone, Copy)]
pub struct SettingDecl {
    /// The field's name: the experiment-file key, and in kebab case the CLI flag.
    pub key: &'static str,
    /// Other CLI flag names (without `--`), e.g. `options` for `num_options`.
    pub aliases: &'static [&'static str],
    /// The field's doc comment (the CLI's help).
    pub doc: &'static str,
    /// The field's Rust type as written (the CLI's value name).
    pub type_name: &'static str,
    /// Reads a value from text (a CLI flag's argument) into the field's JSON form.
    pub read: fn(&str) -> Result<Json, String>,
    /// Checks a JSON value (an experiment file's) and returns it in the field's JSON form.
    pub check: fn(&Json) -> Result<Json, String>,
}

impl SettingDecl {
    /// The CLI flag's long name: the key in kebab case (`minibatch_size` → `minibatch-size`).
    pub fn flag(&self) -> String {
        self.key.replace('_', "-")
    }

    /// True for a `bool` setting (a CLI flag that may stand alone, meaning `true`).
    pub fn is_bool(&self) -> bool {
        self.type_name == "bool"
    }

    /// The help text: the doc comment's lines joined into one.
    pub fn help(&self) -> String {
        self.doc.split_whitespace().collect::<Vec<_>>().join(" ")
    }

    /// The value's name in the CLI's help (`f64`, `Option<f64>`, `Vec<usize>`, `DScope`).
    pub fn value_name(&self) -> String {
        self.type_name.replace(' ', "")
    }
}

/// Checks `value` as a `T` and returns it as `T` serialises (`1` for an `f64` becomes `1.0`).
pub fn check_value<T: Serialize + DeserializeOwned>(value: &Json) -> Result<Json, String> {
    let typed: T = serde_json::from_value(value.clone()).map_err(|e| e.to_string())?;
    serde_json::to_value(typed).map_err(|e| e.to_string())
}

/// Reads `text` as a `T`: a number or `true`/`false`, a name (`tdeoc`, `original`, a path), a
/// comma-separated list (`64,64`), or `none` for an absent optional value.
pub fn read_text<T: Serialize + DeserializeOwned>(text: &str) -> Result<Json, String> {
    let mut candidates = Vec::new();
    if let Ok(literal) = serde_json::from_str::<Json>(text) {
        if !literal.is_string() {
            candidates.push(literal);
        }
    }
    candidates.push(Json::String(text.to_string()));
    if matches!(text, "none" | "null") {
        candidates.push(Json::Null);
    }
    if let Ok(list @ Json::Array(_)) = serde_json::from_str::<Json>(&format!("[{text}]")) {
        candidates.push(list);
    }
    let mut first_error = None;
    for candidate in &candidates {
        match check_value::<T>(candidate) {
            Ok(v) => return Ok(v),
            Err(e) => {
                first_error.get_or_insert(e);
            }
        }
    }
    Err(first_error.unwrap_or_default())
}

/// Looks a key up in a table of settings.
pub fn find(table: &'static [SettingDecl], key: &str) -> Option<&'static SettingDecl> {
    table.iter().find(|s| s.key == key)
}

/// Why a setting could not be applied.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SettingError {
    /// No setting has this key.
    #[error("unknown setting `{key}`")]
    Unknown {
        /// The key given.
        key: String,
    },
    /// The value is not one of the setting's type.
    #[error("bad value {value} for `{key}`: {reason}")]
    BadValue {
        /// The setting.
        key: String,
        /// The value given (as JSON).
        value: String,
        /// What is wrong with it.
        reason: String,
    },
}

impl SettingError {
    /// The key the error is about.
    pub fn key(&self) -> &str {
        match self {
            SettingError::Unknown { key } | SettingError::BadValue { key, .. } => key,
        }
    }
}

/// `base` with `values` (key, JSON value; later ones win) applied, each checked by its own
/// field's type, so an error names the setting it is about.
pub fn apply<T: Serialize + DeserializeOwned>(
    table: &'static [SettingDecl],
    base: &T,
    values: &[(&str, &Json)],
) -> Result<T, SettingError> {
    let mut fields = match serde_json::to_value(base) {
        Ok(Json::Object(fields)) => fields,
        other => unreachable!("a settings struct serialises to an object, not {other:?}"),
    };
    let mut last_key = None;
    for &(key, value) in values {
        let decl = find(table, key).ok_or_else(|| SettingError::Unknown { key: key.to_string() })?;
        let checked =
            (decl.check)(value).map_err(|reason| SettingError::BadValue { key: key.to_string(), value: value.to_string(), reason })?;
        fields.insert(key.to_string(), checked);
        last_key = Some(key);
    }
    // Every field is of its own type, so this decodes; the error is kept for a future field
    // whose check is looser than the struct's.
    serde_json::from_value(Json::Object(fields)).map_err(|e| SettingError::BadValue {
        key: last_key.unwrap_or_default().to_string(),
        value: String::new(),
        reason: e.to_string(),
    })
}

/// The key of `candidates` closest to `key`, if it is close enough to be a likely typo.
pub fn closest<'a>(key: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    let best = candidates.into_iter().min_by_key(|k| distance(k, key))?;
    let d = distance(best, key);
    (d <= 2 || d <= key.len() / 3 || best.starts_with(key) || key.starts_with(best)).then_some(best)
}

/// Levenshtein distance (for "did you mean").
fn distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut prev = row[0];
        row[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let cur = row[j + 1];
            row[j + 1] = (prev + usize::from(ca != *cb)).min(row[j] + 1).min(cur + 1);
            prev = cur;
        }
    }
    row[b.len()]
}

/// Declares a settings struct and, from the same fields, its table of [`SettingDecl`]s:
///
/// ```ignore
/// declare_settings! {
///     /// Doc of the struct.
///     #[derive(Serialize, Deserialize)]
///     pub struct Example, table EXAMPLE_SETTINGS {
///         /// Help of the setting (and the field's doc).
///         @alias("k")
///         pub num_options: usize,
///     }
/// }
/// ```
///
/// Per field: doc comments, then `#[serde(...)]` attributes, then an optional `@alias(...)` of
/// extra CLI flag names.
macro_rules! declare_settings {
    (
        $(#[$struct_meta:meta])*
        pub struct $name:ident, table $table:ident {
            $(
                $(#[doc = $doc:literal])*
                $(#[serde($($serde:tt)*)])*
                $(@alias($($alias:literal),*))?
                pub $field:ident : $ty:ty,
            )*
        }
    ) => {
        $(#[$struct_meta])*
        pub struct $name {
            $(
                $(#[doc = $doc])*
                $(#[serde($($serde)*)])*
                pub $field: $ty,
            )*
        }

        #[doc = concat!("Every field of [`", stringify!($name), "`] as a setting, in declaration order.")]
        pub const $table: &[$crate::settings::SettingDecl] = &[
            $(
                $crate::settings::SettingDecl {
                    key: stringify!($field),
                    aliases: &[$($($alias),*)?],
                    doc: concat!($($doc),*),
                    type_name: stringify!($ty),
                    read: $crate::settings::read_text::<$ty>,
                    check: $crate::settings::check_value::<$ty>,
                },
            )*
        ];
    };
}
pub(crate) use declare_settings;
