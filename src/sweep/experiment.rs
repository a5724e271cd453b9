//! Experiment files (`experiments/*.toml`): what runs a sweep makes. Parsed with `toml_edit` so
//! that every error names the file, line, column and key. Shape:
//!
//! ```toml
//! name = "quick"                      # folder name under --out
//! description = "…"                   # optional
//! tasks = ["hopper", "halfcheetah"]
//! algos = ["ppo", "oc", "tdeoc"]
//! seeds = [20, 21, 22]
//! steps = 1000000
//! checkpoint_every = 25               # optional, iterations
//! [settings]                          # optional: every run (TrainConfig field names, or task options)
//! deliberation_cost = 0.0
//! [grid]                              # optional: every combination of these values
//! clip_eps = [0.1, 0.2]
//! [task.halfcheetah]                  # optional: per task (may hold a [task.<name>.grid])
//! lr = 2e-4
//! [algo.tdeoc]                        # optional: per algorithm (may hold a [algo.<name>.grid])
//! tau = 0.5
//! ```
//! `eval_every`, `eval_episodes` and `trajectory_every` (top level) log evaluation episodes and
//! episode paths (`--eval-every`, `--eval-episodes`, `--trajectory-every`).
//! `[task.X]` and `[algo.X]` may also set `steps` (e.g. a shorter task in a transfer experiment)
//! and the three logging keys.
//! Precedence: per-algorithm over per-task over `[settings]`; a key may appear in one grid of a
//! run only. Unknown keys are errors. The keys themselves are checked when the runs are planned
//! (`plan.rs`), also before anything runs.
use super::error::{FilePos, SweepError};
use crate::algo::config::Algo;
use serde_json::Value as Json;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use toml_edit::{ImDocument, Item, Value};

/// One `key = value` of an experiment file, with where it is written.
#[derive(Debug, Clone, PartialEq)]
pub struct Setting {
    /// The setting's name.
    pub key: String,
    /// Its value (as JSON: the form `TrainConfig` deserialises from).
    pub value: Json,
    /// Where it is written.
    pub at: FilePos,
}

/// One axis of a grid: a setting and the values it takes.
#[derive(Debug, Clone, PartialEq)]
pub struct GridAxis {
    /// The setting's name.
    pub key: String,
    /// The values, in file order.
    pub values: Vec<Json>,
    /// Where it is written.
    pub at: FilePos,
}

/// What a run logs besides its training (top level, or per task or algorithm).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Logging {
    /// `eval_every`: evaluate the deterministic policy after every N iterations.
    pub eval_every: Option<u64>,
    /// `eval_episodes`: episodes per evaluation (default 10).
    pub eval_episodes: Option<u64>,
    /// `trajectory_every`: log episode paths every K iterations.
    pub trajectory_every: Option<u64>,
}

impl Logging {
    /// The keys, as written in a file.
    pub const KEYS: [&'static str; 3] = ["eval_every", "eval_episodes", "trajectory_every"];

    /// `self`'s values where set, else `under`'s.
    pub fn over(self, under: Logging) -> Logging {
        Logging {
            eval_every: self.eval_every.or(under.eval_every),
            eval_episodes: self.eval_episodes.or(under.eval_episodes),
            trajectory_every: self.trajectory_every.or(under.trajectory_every),
        }
    }

    fn set(&mut self, key: &str, v: u64) {
        match key {
            "eval_every" => self.eval_every = Some(v),
            "eval_episodes" => self.eval_episodes = Some(v),
            _ => self.trajectory_every = Some(v),
        }
    }
}

/// The settings and grid of one table (`[settings]`+`[grid]`, `[task.X]`, `[algo.X]`).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Overrides {
    /// `[task.X]`/`[algo.X]` only: a step budget for these runs instead of the top-level one.
    pub steps: Option<u64>,
    /// `[task.X]`/`[algo.X]` only: logging for these runs over the top-level one.
    pub logging: Logging,
    /// Fixed settings, in file order.
    pub settings: Vec<Setting>,
    /// Grid axes, in file order.
    pub grid: Vec<GridAxis>,
}

/// A parsed experiment file.
#[derive(Debug, Clone, PartialEq)]
pub struct Experiment {
    /// The file it was read from.
    pub file: PathBuf,
    /// Its text (snapshotted into the sweep folder).
    pub text: String,
    /// Name (the sweep folder under `--out`).
    pub name: String,
    /// Free text.
    pub description: String,
    /// Tasks, in file order.
    pub tasks: Vec<String>,
    /// Algorithms, in file order.
    pub algos: Vec<Algo>,
    /// Root seeds, in file order.
    pub seeds: Vec<u64>,
    /// Step budget of every run.
    pub steps: u64,
    /// Iterations between checkpoints (`None`: the default).
    pub checkpoint_every: Option<u64>,
    /// Evaluation and trajectory logging of every run (tables may override).
    pub logging: Logging,
    /// `[settings]` and `[grid]`.
    pub global: Overrides,
    /// `[task.<name>]` tables.
    pub per_task: BTreeMap<String, Overrides>,
    /// `[algo.<name>]` tables.
    pub per_algo: BTreeMap<Algo, Overrides>,
}

/// Top-level keys of an experiment file.
pub const TOP_LEVEL_KEYS: [&str; 14] = [
    "name",
    "description",
    "tasks",
    "algos",
    "seeds",
    "steps",
    "checkpoint_every",
    "eval_every",
    "eval_episodes",
    "trajectory_every",
    "settings",
    "grid",
    "task",
    "algo",
];

/// A node of the parsed file with its position.
struct Node<'a> {
    key: String,
    at: FilePos,
    item: NodeItem<'a>,
}

enum NodeItem<'a> {
    Table(Vec<Node<'a>>),
    Value(&'a Value),
    Other(&'static str),
}

struct Parser<'a> {
    file: &'a Path,
    text: &'a str,
}

impl<'a> Parser<'a> {
    fn pos(&self, span: Option<std::ops::Range<usize>>) -> FilePos {
        let offset = span.map_or(0, |s| s.start).min(self.text.len());
        let before = &self.text[..offset];
        let line = before.matches('\n').count() + 1;
        let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
        FilePos { file: self.file.to_path_buf(), line, column }
    }

    fn invalid(&self, at: &FilePos, key: &str, reason: impl Into<String>) -> SweepError {
        SweepError::Invalid { at: at.clone(), key: key.to_string(), reason: reason.into() }
    }

    fn table_nodes(&self, prefix: &str, entries: Vec<(String, Option<std::ops::Range<usize>>, &'a Item)>) -> Vec<Node<'a>> {
        entries.into_iter().map(|(k, span, item)| self.node(&format!("{prefix}{k}"), span, item)).collect()
    }

    fn node(&self, key: &str, key_span: Option<std::ops::Range<usize>>, item: &'a Item) -> Node<'a> {
        let at = self.pos(key_span.or_else(|| item.span()));
        let prefix = format!("{key}.");
        let item = match item {
            Item::Table(t) => NodeItem::Table(
                self.table_nodes(&prefix, t.iter().map(|(k, i)| (k.to_string(), t.key(k).and_then(|k| k.span()), i)).collect()),
            ),
            Item::Value(Value::InlineTable(t)) => NodeItem::Table(self.table_nodes(&prefix, t.get_key_value_items().collect())),
            Item::Value(v) => NodeItem::Value(v),
            Item::ArrayOfTables(_) => NodeItem::Other("an array of tables"),
            Item::None => NodeItem::Other("nothing"),
        };
        Node { key: key.to_string(), at, item }
    }
}

/// A key, its span in the file and its item.
type KeyValueSpan<'a> = (String, Option<std::ops::Range<usize>>, &'a Item);

/// Inline tables' entries with their key spans (a helper trait for `toml_edit::InlineTable`).
trait InlineEntries<'a> {
    fn get_key_value_items(&'a self) -> Box<dyn Iterator<Item = KeyValueSpan<'a>> + 'a>;
}

impl<'a> InlineEntries<'a> for toml_edit::InlineTable {
    fn get_key_value_items(&'a self) -> Box<dyn Iterator<Item = KeyValueSpan<'a>> + 'a> {
        Box::new(self.iter().filter_map(move |(k, _)| self.get_key_value(k).map(|(key, item)| (k.to_string(), key.span(), item))))
    }
}

/// The JSON form of a TOML value.
fn to_json(v: &Value) -> Json {
    match v {
        Value::String(s) => Json::String(s.value().clone()),
        Value::Integer(i) => Json::from(*i.value()),
        Value::Float(f) => serde_json::Number::from_f64(*f.value()).map_or(Json::Null, Json::Number),
        Value::Boolean(b) => Json::Bool(*b.value()),
        Value::Datetime(d) => Json::String(d.value().to_string()),
        Value::Array(a) => Json::Array(a.iter().map(to_json).collect()),
        Value::InlineTable(t) => Json::Object(t.iter().map(|(k, v)| (k.to_string(), to_json(v))).collect()),
    }
}

fn kind(v: &Value) -> &'static str {
    match v {
        Value::String(_) => "a string",
        Value::Integer(_) => "an integer",
        Value::Float(_) => "a float",
        Value::Boolean(_) => "a boolean",
        Value::Datetime(_) => "a date",
        Value::Array(_) => "an array",
        Value::InlineTable(_) => "a table",
    }
}

impl Experiment {
    /// Reads and parses an experiment file.
    pub fn load(path: &Path) -> Result<Experiment, SweepError> {
        let text = std::fs::read_to_string(path).map_err(|source| SweepError::Read { path: path.to_path_buf(), source })?;
        Experiment::parse(path, &text)
    }

    /// Parses an experiment file's text (`path` is used in messages).
    pub fn parse(path: &Path, text: &str) -> Result<Experiment, SweepError> {
        let doc = ImDocument::parse(text.to_string())
            .map_err(|e| SweepError::Toml { path: path.to_path_buf(), message: e.to_string().trim_end().to_string() })?;
        let p = Parser { file: path, text };
        let root = doc.as_table();
        let top = p.table_nodes("", root.iter().map(|(k, i)| (k.to_string(), root.key(k).and_then(|k| k.span()), i)).collect());
        let start = FilePos { file: path.to_path_buf(), line: 1, column: 1 };
        let mut e = Experiment {
            file: path.to_path_buf(),
            text: text.to_string(),
            name: String::new(),
            description: String::new(),
            tasks: Vec::new(),
            algos: Vec::new(),
            seeds: Vec::new(),
            steps: 0,
            checkpoint_every: None,
            logging: Logging::default(),
            global: Overrides::default(),
            per_task: BTreeMap::new(),
            per_algo: BTreeMap::new(),
        };
        let mut seen = Vec::new();
        let (mut task_tables, mut algo_tables) = (Vec::new(), Vec::new());
        for node in top {
            seen.push(node.key.clone());
            match node.key.as_str() {
                "name" => e.name = p.sweep_name(&node)?,
                "description" => e.description = p.string(&node)?,
                "tasks" => e.tasks = p.task_list(&node)?,
                "algos" => e.algos = p.algo_list(&node)?,
                "seeds" => e.seeds = p.seed_list(&node)?,
                "steps" => e.steps = p.count(p.value(&node)?, &node.at, "steps", 1)?,
                "checkpoint_every" => e.checkpoint_every = Some(p.count(p.value(&node)?, &node.at, "checkpoint_every", 1)?),
                key @ ("eval_every" | "eval_episodes" | "trajectory_every") => {
                    e.logging.set(key, p.count(p.value(&node)?, &node.at, key, 1)?)
                }
                "settings" => e.global.settings = p.settings(&node)?,
                "grid" => e.global.grid = p.grid(&node)?,
                "task" => task_tables = p.children(node)?,
                "algo" => algo_tables = p.children(node)?,
                other => {
                    return Err(p.invalid(&node.at, other, format!("unknown key; an experiment file has {}", TOP_LEVEL_KEYS.join(", "))));
                }
            }
        }
        p.check_required(&seen, &e, &start)?;
        p.scoped_tables(&mut e, task_tables, algo_tables)?;
        Ok(e)
    }
}

impl<'a> Parser<'a> {
    /// The experiment's `name`: letters, digits, '-', '_' and '.', not starting with '.'.
    fn sweep_name(&self, node: &Node<'a>) -> Result<String, SweepError> {
        let name = self.string(node)?;
        if name.is_empty() || !name.chars().all(|c| c.is_ascii_alphanumeric() || "-_.".contains(c)) || name.starts_with('.') {
            return Err(self.invalid(&node.at, "name", "use letters, digits, '-', '_' and '.' only (it names the sweep folder)"));
        }
        Ok(name)
    }

    /// `tasks`: known task names, each once.
    fn task_list(&self, node: &Node<'a>) -> Result<Vec<String>, SweepError> {
        let mut tasks: Vec<String> = Vec::new();
        for (v, at) in self.array(node)? {
            let name = self.string_value(v, &at, "tasks")?;
            if !crate::algo::presets::TASK_NAMES.contains(&name.as_str()) {
                return Err(self.invalid(
                    &at,
                    "tasks",
                    format!("unknown task {name:?}; valid tasks: {}", crate::algo::presets::TASK_NAMES.join(", ")),
                ));
            }
            if tasks.contains(&name) {
                return Err(self.invalid(&at, "tasks", format!("{name} is listed twice")));
            }
            tasks.push(name);
        }
        Ok(tasks)
    }

    /// `algos`: algorithm names, each once.
    fn algo_list(&self, node: &Node<'a>) -> Result<Vec<Algo>, SweepError> {
        let mut algos = Vec::new();
        for (v, at) in self.array(node)? {
            let name = self.string_value(v, &at, "algos")?;
            let algo: Algo = name.parse().map_err(|err: crate::algo::error::ConfigError| self.invalid(&at, "algos", err.to_string()))?;
            if algos.contains(&algo) {
                return Err(self.invalid(&at, "algos", format!("{name} is listed twice")));
            }
            algos.push(algo);
        }
        Ok(algos)
    }

    /// `seeds`: whole numbers, each once, in the file's order.
    fn seed_list(&self, node: &Node<'a>) -> Result<Vec<u64>, SweepError> {
        let mut seeds = Vec::new();
        for (v, at) in self.array(node)? {
            let seed = self.count(v, &at, "seeds", 0)?;
            if seeds.contains(&seed) {
                return Err(self.invalid(&at, "seeds", format!("seed {seed} is listed twice")));
            }
            seeds.push(seed);
        }
        Ok(seeds)
    }

    /// The keys every experiment has (`seen` are the file's top-level keys), and lists that
    /// are not empty.
    fn check_required(&self, seen: &[String], e: &Experiment, start: &FilePos) -> Result<(), SweepError> {
        for required in ["name", "tasks", "algos", "seeds", "steps"] {
            if !seen.iter().any(|k| k == required) {
                return Err(self.invalid(start, required, "missing (an experiment needs name, tasks, algos, seeds and steps)"));
            }
        }
        for (what, list_empty) in [("tasks", e.tasks.is_empty()), ("algos", e.algos.is_empty()), ("seeds", e.seeds.is_empty())] {
            if list_empty {
                return Err(self.invalid(start, what, "must list at least one"));
            }
        }
        Ok(())
    }

    /// The `[task.NAME]` and `[algo.NAME]` tables into `e`: each for a task or algorithm the
    /// experiment lists.
    fn scoped_tables(&self, e: &mut Experiment, task_tables: Vec<Node<'a>>, algo_tables: Vec<Node<'a>>) -> Result<(), SweepError> {
        let p = self;
        for node in task_tables {
            let task = node.key.trim_start_matches("task.").to_string();
            if !e.tasks.contains(&task) {
                return Err(p.invalid(&node.at, &node.key, format!("{task} is not in tasks ({})", e.tasks.join(", "))));
            }
            e.per_task.insert(task, p.scoped(&node)?);
        }
        for node in algo_tables {
            let name = node.key.trim_start_matches("algo.").to_string();
            let algo: Algo =
                name.parse().map_err(|err: crate::algo::error::ConfigError| p.invalid(&node.at, &node.key, err.to_string()))?;
            if !e.algos.contains(&algo) {
                return Err(p.invalid(
                    &node.at,
                    &node.key,
                    format!("{name} is not in algos ({})", e.algos.iter().map(|a| a.as_str()).collect::<Vec<_>>().join(", ")),
                ));
            }
            e.per_algo.insert(algo, p.scoped(&node)?);
        }
        Ok(())
    }
}

impl<'a> Parser<'a> {
    fn value(&self, node: &Node<'a>) -> Result<&'a Value, SweepError> {
        match &node.item {
            NodeItem::Value(v) => Ok(v),
            NodeItem::Table(_) => Err(self.invalid(&node.at, &node.key, "expected a value, found a table")),
            NodeItem::Other(what) => Err(self.invalid(&node.at, &node.key, format!("expected a value, found {what}"))),
        }
    }

    fn string(&self, node: &Node<'a>) -> Result<String, SweepError> {
        let v = self.value(node)?;
        self.string_value(v, &node.at, &node.key)
    }

    fn string_value(&self, v: &Value, at: &FilePos, key: &str) -> Result<String, SweepError> {
        v.as_str().map(str::to_string).ok_or_else(|| self.invalid(at, key, format!("expected a string, found {}", kind(v))))
    }

    fn count(&self, v: &Value, at: &FilePos, key: &str, min: i64) -> Result<u64, SweepError> {
        match v.as_integer() {
            Some(i) if i >= min => Ok(i as u64),
            Some(i) => Err(self.invalid(at, key, format!("{i} is below {min}"))),
            None => Err(self.invalid(at, key, format!("expected an integer, found {}", kind(v)))),
        }
    }

    /// The elements of an array value, each with its position.
    fn array(&self, node: &Node<'a>) -> Result<Vec<(&'a Value, FilePos)>, SweepError> {
        match self.value(node)? {
            Value::Array(a) => Ok(a.iter().map(|v| (v, self.pos(v.span()).or(&node.at))).collect()),
            other => Err(self.invalid(&node.at, &node.key, format!("expected an array, found {}", kind(other)))),
        }
    }

    fn children(&self, node: Node<'a>) -> Result<Vec<Node<'a>>, SweepError> {
        match node.item {
            NodeItem::Table(children) => Ok(children),
            _ => Err(self.invalid(&node.at, &node.key, "expected a table of tables, e.g. [task.hopper]")),
        }
    }

    fn settings(&self, node: &Node<'a>) -> Result<Vec<Setting>, SweepError> {
        let NodeItem::Table(children) = &node.item else {
            return Err(self.invalid(&node.at, &node.key, "expected a table of settings"));
        };
        children
            .iter()
            .map(|c| {
                let v = self.value(c)?;
                Ok(Setting { key: leaf(&c.key), value: to_json(v), at: c.at.clone() })
            })
            .collect()
    }

    fn grid(&self, node: &Node<'a>) -> Result<Vec<GridAxis>, SweepError> {
        let NodeItem::Table(children) = &node.item else {
            return Err(self.invalid(&node.at, &node.key, "expected a table of value arrays, e.g. [grid] clip_eps = [0.1, 0.2]"));
        };
        children
            .iter()
            .map(|c| {
                let mut values: Vec<Json> = Vec::new();
                for (v, at) in self.array(c)? {
                    let value = to_json(v);
                    if values.contains(&value) {
                        return Err(self.invalid(
                            &at,
                            &c.key,
                            format!("the value {value} is listed twice (each value makes its own runs)"),
                        ));
                    }
                    values.push(value);
                }
                if values.is_empty() {
                    return Err(self.invalid(&c.at, &c.key, "a grid axis needs at least one value"));
                }
                Ok(GridAxis { key: leaf(&c.key), values, at: c.at.clone() })
            })
            .collect()
    }

    /// A `[task.X]` / `[algo.X]` table: settings plus an optional `grid` sub-table.
    fn scoped(&self, node: &Node<'a>) -> Result<Overrides, SweepError> {
        let NodeItem::Table(children) = &node.item else {
            return Err(self.invalid(&node.at, &node.key, "expected a table of settings"));
        };
        let mut o = Overrides::default();
        for c in children {
            if leaf(&c.key) == "grid" {
                o.grid = self.grid(c)?;
            } else if leaf(&c.key) == "steps" {
                o.steps = Some(self.count(self.value(c)?, &c.at, &c.key, 1)?);
            } else if Logging::KEYS.contains(&leaf(&c.key).as_str()) {
                o.logging.set(&leaf(&c.key), self.count(self.value(c)?, &c.at, &c.key, 1)?);
            } else {
                o.settings.push(Setting { key: leaf(&c.key), value: to_json(self.value(c)?), at: c.at.clone() });
            }
        }
        Ok(o)
    }
}

trait OrPos {
    fn or(self, fallback: &FilePos) -> FilePos;
}

impl OrPos for FilePos {
    /// Positions without a span come out as line 1, column 1: use the fallback then.
    fn or(self, fallback: &FilePos) -> FilePos {
        if self.line == 1 && self.column == 1 {
            fallback.clone()
        } else {
            self
        }
    }
}

/// The last component of a dotted key path.
fn leaf(key: &str) -> String {
    key.rsplit('.').next().unwrap_or(key).to_string()
}
