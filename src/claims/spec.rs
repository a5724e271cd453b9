//! The claims file (`experiments/claims.toml`): claims, their checks, metrics and groups, parsed
//! and validated before anything is judged (the file's header documents the format).
use super::error::ClaimsError;
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The per-run number a check compares.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Metric {
    /// Mean return of the episodes in the last 10 % of iterations (the report's final score).
    FinalReturn,
    /// Goal tasks: success rate of the training episodes in the last 10 % of iterations.
    FinalSuccessRate,
    /// Transfer tasks: mean return over the N iterations before the switch.
    PreSwitchReturn,
    /// Transfer tasks: iterations after the switch until 90 % of the pre-switch level (∞ if never).
    RecoveryIterations,
    /// Share of the steps of the last half of the iterations taken by the run's most used option.
    DominantShare,
    /// Mean return of the last quarter of iterations minus the best of the three earlier quarters.
    LateDip,
    /// Area under the learning curve per step: mean over iterations of the iteration's mean return.
    Auc,
    /// Mean over iterations of the mean option duration (steps).
    MeanOptionDuration,
    /// TMaze: termination enrichment in the stem (rate inside / rate outside) over the recorded
    /// paths of the episodes before the switch (`crate::results::localisation`).
    StemEnrichmentBefore,
    /// The same over the episodes after the switch.
    StemEnrichmentAfter,
    /// Discrete actions: the more-turning of the two most-used options' share of turn actions
    /// minus the other's, over the last 10 % of iterations (`results::options`).
    TurnShareGap,
    /// How differently the two most-used options act over the last 10 % of iterations
    /// (`results::options::OptionProfile::specialisation`).
    OptionSpecialisation,
    /// Tasks with a floor: termination rate in the air / rate on the ground over the last half of
    /// the iterations (`results::localisation::RegionCounts::airborne`).
    AirborneEnrichment,
    /// Four-rooms: mean β near the hallways / mean β elsewhere after 1,000 episodes
    /// (`fourrooms::record::FourRoomsRun::hallway_ratio`).
    HallwayRatio,
    /// Four-rooms: mean steps per episode over the 100 episodes before the goal move.
    StepsBeforeMove,
    /// Four-rooms: mean steps per episode over the 100 episodes from the goal move; its curve
    /// (`peak_gap`) is the steps of each of the 30 episodes from the move.
    StepsAfterMove,
}

impl Metric {
    /// Every metric with its name in the claims file.
    pub const ALL: [(&'static str, Metric); 16] = [
        ("final_return", Metric::FinalReturn),
        ("final_success_rate", Metric::FinalSuccessRate),
        ("pre_switch_return", Metric::PreSwitchReturn),
        ("recovery_iterations", Metric::RecoveryIterations),
        ("dominant_share", Metric::DominantShare),
        ("late_dip", Metric::LateDip),
        ("auc", Metric::Auc),
        ("mean_option_duration", Metric::MeanOptionDuration),
        ("stem_enrichment_before", Metric::StemEnrichmentBefore),
        ("stem_enrichment_after", Metric::StemEnrichmentAfter),
        ("turn_share_gap", Metric::TurnShareGap),
        ("option_specialisation", Metric::OptionSpecialisation),
        ("airborne_enrichment", Metric::AirborneEnrichment),
        ("hallway_ratio", Metric::HallwayRatio),
        ("steps_before_move", Metric::StepsBeforeMove),
        ("steps_after_move", Metric::StepsAfterMove),
    ];

    /// The metric's name in the claims file and in `claims.csv`.
    pub fn name(self) -> &'static str {
        Metric::ALL.iter().find(|(_, m)| *m == self).map_or("?", |(n, _)| n)
    }

    /// Whether the metric has a per-episode curve (`claims::metric::run_curve`), as `peak_gap` needs.
    pub fn has_curve(self) -> bool {
        self == Metric::StepsAfterMove
    }

    fn parse(name: &str) -> Result<Metric, String> {
        Metric::ALL.iter().find(|(n, _)| *n == name).map(|(_, m)| *m).ok_or_else(|| {
            format!("unknown metric {name:?}; metrics: {}", Metric::ALL.iter().map(|(n, _)| *n).collect::<Vec<_>>().join(", "))
        })
    }
}

/// A group of runs: an algorithm, and the sweep settings (grid values) its runs must have.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct GroupSel {
    /// Algorithm name.
    pub algo: String,
    /// Settings the run's sweep overrides must hold, as JSON text of the value (`"3"`, `"0.1"`).
    pub settings: BTreeMap<String, String>,
}

impl GroupSel {
    /// Parses `tdeoc` or `tdeoc[num_options=3,lr=0.0001]`.
    pub fn parse(text: &str) -> Result<GroupSel, String> {
        let text = text.trim();
        let (algo, rest) = match text.split_once('[') {
            None => (text, None),
            Some((a, r)) => (
                a,
                Some(r.strip_suffix(']').ok_or_else(|| format!("{text:?}: a group's settings end with ']', e.g. tdeoc[num_options=3]"))?),
            ),
        };
        if algo.is_empty() || !algo.chars().all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_') {
            return Err(format!("{text:?}: a group is an algorithm name, optionally with settings, e.g. tdeoc[num_options=3]"));
        }
        let mut settings = BTreeMap::new();
        for pair in rest.into_iter().flat_map(|r| r.split(',')) {
            let (k, v) =
                pair.split_once('=').ok_or_else(|| format!("{text:?}: settings are key=value pairs, e.g. tdeoc[num_options=3]"))?;
            settings.insert(k.trim().to_string(), v.trim().to_string());
        }
        Ok(GroupSel { algo: algo.to_string(), settings })
    }

    /// The group as written: `tdeoc` or `tdeoc[num_options=3]`.
    pub fn label(&self) -> String {
        if self.settings.is_empty() {
            return self.algo.clone();
        }
        format!("{}[{}]", self.algo, self.settings.iter().map(|(k, v)| format!("{k}={v}")).collect::<Vec<_>>().join(","))
    }
}

/// How the spread of scores over runs is measured.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SpreadStat {
    /// Interquartile range (75th − 25th percentile, numpy's linear interpolation).
    Iqr,
    /// Sample standard deviation (n − 1).
    Std,
}

/// What a check asserts.
#[derive(Debug, Clone, PartialEq)]
pub enum CheckKind {
    /// P(X > Y) > 0.5.
    Greater {
        /// X.
        x: GroupSel,
        /// Y.
        y: GroupSel,
    },
    /// P(X < Y) > 0.5.
    Less {
        /// X.
        x: GroupSel,
        /// Y.
        y: GroupSel,
    },
    /// order[0] > order[1] > …, every adjacent pair as [`CheckKind::Greater`].
    Ordering(Vec<GroupSel>),
    /// IQM(X) − IQM(Y) ≥ at_least.
    Gap {
        /// X.
        x: GroupSel,
        /// Y.
        y: GroupSel,
        /// The claimed size.
        at_least: f64,
    },
    /// The group's IQM ≥ value.
    AtLeast {
        /// The group.
        group: GroupSel,
        /// The threshold.
        value: f64,
    },
    /// The group's IQM ≤ value.
    AtMost {
        /// The group.
        group: GroupSel,
        /// The threshold.
        value: f64,
    },
    /// stat(X) / stat(Y) < 1.
    Spread {
        /// X.
        x: GroupSel,
        /// Y.
        y: GroupSel,
        /// IQR or std.
        stat: SpreadStat,
    },
    /// No pair of the groups differs (every P(X > Y) CI contains 0.5).
    Same(Vec<GroupSel>),
    /// The peak over the episodes of the metric's curve of mean(X) − mean(Y) ≥ at_least, and
    /// beyond chance: a permutation test of the peak (labels shuffled across runs), p < 0.05.
    PeakGap {
        /// X.
        x: GroupSel,
        /// Y.
        y: GroupSel,
        /// The claimed size.
        at_least: f64,
    },
    /// Across the tasks: IQM of the baseline-normalised scores, X − Y > 0.
    Aggregate {
        /// X.
        x: GroupSel,
        /// Y.
        y: GroupSel,
    },
    /// A statistic the harness does not compute yet.
    NotMeasured(String),
}

/// One check of a claim, with the experiment, tasks, metric and cut it is judged on.
#[derive(Debug, Clone, PartialEq)]
pub struct Check {
    /// What it asserts.
    pub kind: CheckKind,
    /// Experiments to take the runs from: the first one with runs is used.
    pub experiments: Vec<String>,
    /// Tasks (the check must hold on each, except `aggregate`, which pools them).
    pub tasks: Vec<String>,
    /// The metric compared.
    pub metric: Metric,
    /// Read every run only up to this global step.
    pub at_step: Option<u64>,
}

/// One claim of the thesis.
#[derive(Debug, Clone, PartialEq)]
pub struct Claim {
    /// Id (e.g. `4.3hc`).
    pub id: String,
    /// The thesis's figure.
    pub figure: String,
    /// The claim in one line.
    pub text: String,
    /// Its checks.
    pub checks: Vec<Check>,
}

impl Claim {
    /// Every experiment the claim's checks may take runs from, in order, without repeats.
    pub fn experiments(&self) -> Vec<&str> {
        let mut out: Vec<&str> = Vec::new();
        for e in self.checks.iter().flat_map(|c| c.experiments.iter()) {
            if !out.contains(&e.as_str()) {
                out.push(e);
            }
        }
        out
    }
}

/// An experiment name or a list of alternatives.
#[derive(Debug, Clone, Deserialize)]
#[serde(untagged)]
enum OneOrMany {
    One(String),
    Many(Vec<String>),
}

impl OneOrMany {
    fn into_vec(self) -> Vec<String> {
        match self {
            OneOrMany::One(s) => vec![s],
            OneOrMany::Many(v) => v,
        }
    }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FileSpec {
    claim: Vec<ClaimSpec>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ClaimSpec {
    id: String,
    figure: String,
    text: String,
    experiment: OneOrMany,
    tasks: Vec<String>,
    metric: Option<String>,
    at_step: Option<u64>,
    checks: Vec<CheckSpec>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct CheckSpec {
    kind: String,
    x: Option<String>,
    y: Option<String>,
    order: Option<Vec<String>>,
    groups: Option<Vec<String>>,
    group: Option<String>,
    value: Option<f64>,
    at_least: Option<f64>,
    stat: Option<String>,
    reason: Option<String>,
    experiment: Option<OneOrMany>,
    tasks: Option<Vec<String>>,
    metric: Option<String>,
    at_step: Option<u64>,
}

/// Check kinds and the keys each needs (for the error message).
const KINDS: &str = "greater {x, y}, less {x, y}, ordering {order}, gap {x, y, at_least}, at_least {group, value}, at_most {group, value}, spread {x, y, stat}, same {groups}, aggregate {x, y}, peak_gap {x, y, at_least}, not_measured {reason}";

/// What a claim sets for all of its checks.
struct ClaimDefaults<'a> {
    experiment: &'a OneOrMany,
    tasks: &'a [String],
    metric: Option<&'a str>,
    at_step: Option<u64>,
}

impl CheckSpec {
    fn into_check(self, claim: &ClaimDefaults) -> Result<Check, String> {
        let need = |v: Option<String>, key: &str| v.ok_or_else(|| format!("a {} check needs `{key}`", self.kind));
        let group = |v: Option<String>, key: &str| need(v, key).and_then(|s| GroupSel::parse(&s));
        let list = |v: Option<Vec<String>>, key: &str, min: usize| -> Result<Vec<GroupSel>, String> {
            let v = v.ok_or_else(|| format!("a {} check needs `{key}`", self.kind))?;
            if v.len() < min {
                return Err(format!("`{key}` needs at least {min} groups"));
            }
            v.iter().map(|s| GroupSel::parse(s)).collect()
        };
        let number =
            |v: Option<f64>, key: &str| v.filter(|v| v.is_finite()).ok_or_else(|| format!("a {} check needs a finite `{key}`", self.kind));
        let kind = match self.kind.as_str() {
            "greater" => CheckKind::Greater { x: group(self.x.clone(), "x")?, y: group(self.y.clone(), "y")? },
            "less" => CheckKind::Less { x: group(self.x.clone(), "x")?, y: group(self.y.clone(), "y")? },
            "ordering" => CheckKind::Ordering(list(self.order.clone(), "order", 2)?),
            "gap" => CheckKind::Gap {
                x: group(self.x.clone(), "x")?,
                y: group(self.y.clone(), "y")?,
                at_least: number(self.at_least, "at_least")?,
            },
            "at_least" => CheckKind::AtLeast { group: group(self.group.clone(), "group")?, value: number(self.value, "value")? },
            "at_most" => CheckKind::AtMost { group: group(self.group.clone(), "group")?, value: number(self.value, "value")? },
            "spread" => CheckKind::Spread {
                x: group(self.x.clone(), "x")?,
                y: group(self.y.clone(), "y")?,
                stat: match self.stat.as_deref() {
                    Some("iqr") | None => SpreadStat::Iqr,
                    Some("std") => SpreadStat::Std,
                    Some(other) => return Err(format!("stat {other:?}: use \"iqr\" or \"std\"")),
                },
            },
            "same" => CheckKind::Same(list(self.groups.clone(), "groups", 2)?),
            "aggregate" => CheckKind::Aggregate { x: group(self.x.clone(), "x")?, y: group(self.y.clone(), "y")? },
            "peak_gap" => CheckKind::PeakGap {
                x: group(self.x.clone(), "x")?,
                y: group(self.y.clone(), "y")?,
                at_least: number(self.at_least, "at_least")?,
            },
            "not_measured" => CheckKind::NotMeasured(need(self.reason.clone(), "reason")?),
            other => return Err(format!("unknown check kind {other:?}; kinds: {KINDS}")),
        };
        let metric = Metric::parse(self.metric.as_deref().or(claim.metric).unwrap_or("final_return"))?;
        if matches!(kind, CheckKind::PeakGap { .. }) && !metric.has_curve() {
            return Err(format!("a peak_gap check compares curves; metric {:?} has none (use steps_after_move)", metric.name()));
        }
        let tasks = self.tasks.unwrap_or_else(|| claim.tasks.to_vec());
        if tasks.is_empty() {
            return Err("no tasks: set `tasks` on the claim or the check".into());
        }
        let experiments = self.experiment.map_or_else(|| claim.experiment.clone().into_vec(), OneOrMany::into_vec);
        if experiments.is_empty() {
            return Err("no experiment: set `experiment` on the claim or the check".into());
        }
        Ok(Check { kind, experiments, tasks, metric, at_step: self.at_step.or(claim.at_step) })
    }
}

/// The claims of a file, in file order.
#[derive(Debug, Clone, PartialEq)]
pub struct ClaimSet {
    /// The file they were read from.
    pub path: PathBuf,
    /// The claims.
    pub claims: Vec<Claim>,
}

impl ClaimSet {
    /// Reads and validates a claims file.
    pub fn load(path: &Path) -> Result<ClaimSet, ClaimsError> {
        let text = std::fs::read_to_string(path).map_err(|source| ClaimsError::Read { path: path.to_path_buf(), source })?;
        ClaimSet::parse(path, &text)
    }

    /// Parses a claims file's text (`path` is used in messages).
    pub fn parse(path: &Path, text: &str) -> Result<ClaimSet, ClaimsError> {
        let file: FileSpec = toml_edit::de::from_str(text)
            .map_err(|e| ClaimsError::Toml { path: path.to_path_buf(), message: e.to_string().trim_end().to_string() })?;
        let mut claims: Vec<Claim> = Vec::new();
        for spec in file.claim {
            let invalid = |check: Option<usize>, reason: String| ClaimsError::Invalid {
                path: path.to_path_buf(),
                claim: spec.id.clone(),
                check,
                reason,
            };
            if claims.iter().any(|c| c.id == spec.id) {
                return Err(invalid(None, "the id is used twice".into()));
            }
            if spec.checks.is_empty() {
                return Err(invalid(None, "a claim needs at least one check".into()));
            }
            let defaults =
                ClaimDefaults { experiment: &spec.experiment, tasks: &spec.tasks, metric: spec.metric.as_deref(), at_step: spec.at_step };
            let mut checks = Vec::new();
            for (i, c) in spec.checks.into_iter().enumerate() {
                checks.push(c.into_check(&defaults).map_err(|r| invalid(Some(i + 1), r))?);
            }
            claims.push(Claim { id: spec.id, figure: spec.figure, text: spec.text, checks });
        }
        Ok(ClaimSet { path: path.to_path_buf(), claims })
    }
}
