//! The message structs of the known topics, each next to the field table its jsonschema is
//! generated from (spec §11 "What to log"). A test checks that struct and table agree.

use serde::{Deserialize, Deserializer, Serialize};

use super::schema::{FieldSpec, FieldType as T};
use super::topic::Topic;

/// A message type with a fixed topic and schema.
pub trait LogMessage: Serialize {
    /// The topic (channel name + schema) this message is logged on.
    fn topic() -> Topic;
}

/// Decodes JSON `null` as NaN: serde_json writes a non-finite `f64` as `null`, so a diverged
/// loss still reads back (the Python checker flags it, since the schema says "number").
fn null_as_nan<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
}

/// Topic name of [`IterationMetrics`].
pub const ITERATION_TOPIC: &str = "/train/iteration";
/// Topic name of [`EpisodeRecord`].
pub const EPISODE_TOPIC: &str = "/train/episode";
/// Topic name of [`Event`].
pub const EVENT_TOPIC: &str = "/event";

/// Metrics of one training iteration (one rollout + one update), spec §11.
/// Fields that are undefined this iteration (no finished episode; no options for PPO) are `None`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct IterationMetrics {
    /// Iteration index, from 0.
    pub iteration: u64,
    /// Environment steps taken so far over the whole run (after this iteration's rollout).
    pub global_step: u64,
    /// Seconds since the run started.
    #[serde(deserialize_with = "null_as_nan")]
    pub wall_time_s: f64,
    /// Mean unscaled task return of the episodes that finished this iteration.
    pub episode_return_mean: Option<f64>,
    /// Mean length (steps) of the episodes that finished this iteration.
    pub episode_length_mean: Option<f64>,
    /// Number of episodes that finished this iteration.
    pub episodes: u64,
    /// Steps each option was active this iteration (length K; PPO logs K = 1).
    pub option_steps: Vec<u64>,
    /// Fraction of steps at which the active option terminated (β fired).
    pub termination_rate: Option<f64>,
    /// Number of steps at which the active option changed.
    pub option_switches: u64,
    /// Mean number of steps an option stayed active before terminating.
    pub mean_option_duration: Option<f64>,
    /// Mean diversity bonus R_bonus added to the reward (spec §5).
    pub diversity_bonus_mean: Option<f64>,
    /// Mean of the option-diversity measure D over the batch.
    pub d_mean: Option<f64>,
    /// Standard deviation of D over the batch.
    pub d_std: Option<f64>,
    /// Mean termination probability β(s, o) of the active option.
    pub beta_mean: Option<f64>,
    /// β(s′, o) of the active option at the 10, 50 and 90 % quantiles over the iteration's
    /// termination decisions (empty for PPO, and in logs written before these were logged).
    #[serde(default)]
    pub beta_quantiles: Vec<f64>,
    /// Per option, the mean β(s′, o) over the termination decisions it took (length K; 0 for an
    /// option that did not act; empty for PPO and in older logs).
    #[serde(default)]
    pub beta_mean_by_option: Vec<f64>,
    /// Pearson correlation of β(s′, o) with the diversity signal D(s′) over those decisions
    /// (TDEOC; null when either is constant, for the other learners, and in older logs).
    #[serde(default)]
    pub beta_d_correlation: Option<f64>,
    /// Per option, the mean of D(s′) over the termination decisions it took (TDEOC, length K;
    /// 0 for an option that did not act): D is standardised over the whole batch, not per
    /// option, so this is what pushes an option's β up or down as a whole.
    #[serde(default)]
    pub d_mean_by_option: Vec<f64>,
    /// Option segment lengths (steps from an option's start to its termination or its episode's
    /// end) at the 10, 50, 90 and 100 % quantiles over the rollout (option learners; empty for
    /// PPO and in older logs; `algo::option_stats`).
    #[serde(default)]
    pub option_duration_quantiles: Vec<f64>,
    /// Continuous actions: per option, the mean of each action dimension over its steps (K ×
    /// act_dim, option-major; 0 for an option that did not act; empty in older logs).
    #[serde(default)]
    pub action_mean_by_option: Vec<f64>,
    /// Continuous actions: per option, the standard deviation of each action dimension over its
    /// steps (K × act_dim, option-major).
    #[serde(default)]
    pub action_std_by_option: Vec<f64>,
    /// Discrete actions: per option, the share of each action among its steps (K × n_actions,
    /// option-major; pixel tasks: turn left, turn right, forward, back).
    #[serde(default)]
    pub action_share_by_option: Vec<f64>,
    /// Tasks with a floor, option learners: the termination decisions at states in the air and
    /// on the ground, `[decisions in the air, of them terminations, decisions on the ground, of
    /// them terminations]` (empty otherwise and in older logs; `algo::option_stats`).
    #[serde(default)]
    pub airborne_counts: Vec<u64>,
    /// Clipped-surrogate policy loss (last epoch mean).
    #[serde(deserialize_with = "null_as_nan")]
    pub policy_loss: f64,
    /// Value / option-value loss (last epoch mean).
    #[serde(deserialize_with = "null_as_nan")]
    pub value_loss: f64,
    /// Policy-over-options loss π_Ω (option learners only).
    pub omega_loss: Option<f64>,
    /// Termination loss (option learners only).
    pub termination_loss: Option<f64>,
    /// Mean policy entropy.
    #[serde(deserialize_with = "null_as_nan")]
    pub entropy: f64,
    /// Approximate KL divergence between old and new policy.
    #[serde(deserialize_with = "null_as_nan")]
    pub approx_kl: f64,
    /// Fraction of samples whose ratio was clipped.
    #[serde(deserialize_with = "null_as_nan")]
    pub clip_fraction: f64,
    /// Explained variance of the value prediction (undefined when returns have zero variance).
    pub explained_variance: Option<f64>,
    /// Mean log-std of each option's Gaussian policy (length K).
    pub log_std_mean: Vec<f64>,
    /// Environment steps per second during the rollout.
    #[serde(deserialize_with = "null_as_nan")]
    pub env_steps_per_s: f64,
    /// Seconds spent in the update.
    #[serde(deserialize_with = "null_as_nan")]
    pub update_s: f64,
    /// Seconds spent in the rollout.
    #[serde(deserialize_with = "null_as_nan")]
    pub rollout_s: f64,
}

impl IterationMetrics {
    /// Field table of the `/train/iteration` schema (one row per struct field, same order).
    pub const FIELDS: &'static [FieldSpec] = &[
        FieldSpec::req("iteration", T::Integer, "Iteration index, from 0."),
        FieldSpec::req("global_step", T::Integer, "Environment steps so far over the whole run."),
        FieldSpec::req("wall_time_s", T::Number, "Seconds since the run started."),
        FieldSpec::req("episode_return_mean", T::NullableNumber, "Mean unscaled return of episodes finished this iteration; null if none."),
        FieldSpec::req("episode_length_mean", T::NullableNumber, "Mean length of episodes finished this iteration; null if none."),
        FieldSpec::req("episodes", T::Integer, "Episodes finished this iteration."),
        FieldSpec::req("option_steps", T::IntegerArray, "Steps each option was active this iteration (length K)."),
        FieldSpec::req("termination_rate", T::NullableNumber, "Fraction of steps where the active option terminated."),
        FieldSpec::req("option_switches", T::Integer, "Steps at which the active option changed."),
        FieldSpec::req("mean_option_duration", T::NullableNumber, "Mean steps an option stayed active."),
        FieldSpec::req("diversity_bonus_mean", T::NullableNumber, "Mean diversity bonus R_bonus."),
        FieldSpec::req("d_mean", T::NullableNumber, "Mean of the diversity measure D."),
        FieldSpec::req("d_std", T::NullableNumber, "Standard deviation of D."),
        FieldSpec::req("beta_mean", T::NullableNumber, "Mean termination probability of the active option."),
        FieldSpec::opt(
            "beta_quantiles",
            T::NumberArray,
            "β of the active option at the 10, 50, 90 % quantiles over the termination decisions.",
        ),
        FieldSpec::opt("beta_mean_by_option", T::NumberArray, "Per option, mean β(s', o) over its termination decisions (length K)."),
        FieldSpec::opt(
            "beta_d_correlation",
            T::NullableNumber,
            "Pearson correlation of β(s', o) with D(s') over the termination decisions (TDEOC).",
        ),
        FieldSpec::opt("d_mean_by_option", T::NumberArray, "Per option, mean D(s') over its termination decisions (TDEOC, length K)."),
        FieldSpec::opt(
            "option_duration_quantiles",
            T::NumberArray,
            "Option segment lengths at the 10, 50, 90, 100 % quantiles over the rollout (option learners).",
        ),
        FieldSpec::opt("action_mean_by_option", T::NumberArray, "Continuous actions: per option, each dimension's mean (K × act_dim)."),
        FieldSpec::opt("action_std_by_option", T::NumberArray, "Continuous actions: per option, each dimension's std (K × act_dim)."),
        FieldSpec::opt("action_share_by_option", T::NumberArray, "Discrete actions: per option, each action's share of its steps (K × n)."),
        FieldSpec::opt(
            "airborne_counts",
            T::IntegerArray,
            "Termination decisions in the air, of them terminations, on the ground, of them terminations.",
        ),
        FieldSpec::req("policy_loss", T::Number, "Clipped-surrogate policy loss."),
        FieldSpec::req("value_loss", T::Number, "Value / option-value loss."),
        FieldSpec::req("omega_loss", T::NullableNumber, "Policy-over-options loss."),
        FieldSpec::req("termination_loss", T::NullableNumber, "Termination loss."),
        FieldSpec::req("entropy", T::Number, "Mean policy entropy."),
        FieldSpec::req("approx_kl", T::Number, "Approximate KL between old and new policy."),
        FieldSpec::req("clip_fraction", T::Number, "Fraction of clipped ratios."),
        FieldSpec::req("explained_variance", T::NullableNumber, "Explained variance of the value prediction."),
        FieldSpec::req("log_std_mean", T::NumberArray, "Mean log-std per option (length K)."),
        FieldSpec::req("env_steps_per_s", T::Number, "Environment steps per second in the rollout."),
        FieldSpec::req("update_s", T::Number, "Seconds spent in the update."),
        FieldSpec::req("rollout_s", T::Number, "Seconds spent in the rollout."),
    ];
}

impl LogMessage for IterationMetrics {
    fn topic() -> Topic {
        Topic::from_fields(ITERATION_TOPIC, "deoc.IterationMetrics", "Metrics of one training iteration.", Self::FIELDS)
    }
}

/// One finished episode.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct EpisodeRecord {
    /// Global environment step at which the episode ended.
    pub global_step: u64,
    /// Unscaled task return of the episode.
    #[serde(deserialize_with = "null_as_nan")]
    pub r#return: f64,
    /// Episode length in steps.
    pub length: u64,
    /// Steps each option was active during the episode (length K), if recorded.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub option_steps: Option<Vec<u64>>,
}

impl EpisodeRecord {
    /// Field table of the `/train/episode` schema.
    pub const FIELDS: &'static [FieldSpec] = &[
        FieldSpec::req("global_step", T::Integer, "Global step at which the episode ended."),
        FieldSpec::req("return", T::Number, "Unscaled task return."),
        FieldSpec::req("length", T::Integer, "Episode length in steps."),
        FieldSpec::opt("option_steps", T::IntegerArray, "Steps each option was active in the episode."),
    ];
}

impl LogMessage for EpisodeRecord {
    fn topic() -> Topic {
        Topic::from_fields(EPISODE_TOPIC, "deoc.EpisodeRecord", "One finished episode.", Self::FIELDS)
    }
}

/// Topic name of [`EvalEpisodeRecord`].
pub const EVAL_EPISODE_TOPIC: &str = "/eval/episode";
/// Topic name of [`TrajectoryRecord`].
pub const TRAJECTORY_TOPIC: &str = "/train/trajectory";

/// One evaluation episode of the deterministic policy (`algo::evaluate`), on a separate
/// environment instance with its own reset seeds.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct EvalEpisodeRecord {
    /// Index of the training iteration after which the evaluation ran (as `/train/iteration`'s).
    pub iteration: u64,
    /// Global step of training at the evaluation.
    pub global_step: u64,
    /// Index of the episode within this evaluation round.
    pub episode: u64,
    /// Unscaled task return.
    #[serde(deserialize_with = "null_as_nan")]
    pub r#return: f64,
    /// Length in steps.
    pub length: u64,
    /// Steps each option was active (length K).
    #[serde(default)]
    pub option_steps: Vec<u64>,
}

impl EvalEpisodeRecord {
    /// Field table of the `/eval/episode` schema.
    pub const FIELDS: &'static [FieldSpec] = &[
        FieldSpec::req("iteration", T::Integer, "Index of the training iteration after which the evaluation ran."),
        FieldSpec::req("global_step", T::Integer, "Global training step at the evaluation."),
        FieldSpec::req("episode", T::Integer, "Episode index within the evaluation round."),
        FieldSpec::req("return", T::Number, "Unscaled task return of the deterministic policy."),
        FieldSpec::req("length", T::Integer, "Episode length in steps."),
        FieldSpec::req("option_steps", T::IntegerArray, "Steps each option was active (length K)."),
    ];
}

impl LogMessage for EvalEpisodeRecord {
    fn topic() -> Topic {
        Topic::from_fields(EVAL_EPISODE_TOPIC, "deoc.EvalEpisode", "One evaluation episode of the deterministic policy.", Self::FIELDS)
    }
}

/// One training episode's path with its options (thesis Fig. 4.13), recorded every k iterations.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct TrajectoryRecord {
    /// Index of the training iteration in which the episode ended.
    pub iteration: u64,
    /// Global step at the episode's end.
    pub global_step: u64,
    /// x of s_0 … s_n (`qpos[0]`).
    pub x: Vec<f64>,
    /// y of s_0 … s_n (`qpos[1]`: y on the TMaze, Ant, Humanoid; height on the planar tasks).
    pub y: Vec<f64>,
    /// Option that acted at step t (n values).
    pub option: Vec<u64>,
    /// The option terminated at s_{t+1} (n values).
    pub terminated: Vec<bool>,
    /// The task switch had happened before the episode started.
    pub task_switched: bool,
}

impl TrajectoryRecord {
    /// A path starting at `position` (x, y of s_0); `iteration` and `global_step` are set when
    /// the episode ends.
    pub fn start(position: [f64; 2], task_switched: bool) -> TrajectoryRecord {
        TrajectoryRecord { x: vec![position[0]], y: vec![position[1]], task_switched, ..Default::default() }
    }

    /// Adds one step: the option that acted, the position reached, and whether it terminated there.
    pub fn push(&mut self, option: usize, position: [f64; 2], terminated: bool) {
        self.option.push(option as u64);
        self.x.push(position[0]);
        self.y.push(position[1]);
        self.terminated.push(terminated);
    }

    /// Whether the array lengths agree (n + 1 positions, n options and terminations).
    pub fn is_consistent(&self) -> bool {
        let n = self.option.len();
        self.x.len() == n + 1 && self.y.len() == n + 1 && self.terminated.len() == n
    }

    /// Field table of the `/train/trajectory` schema.
    pub const FIELDS: &'static [FieldSpec] = &[
        FieldSpec::req("iteration", T::Integer, "Index of the training iteration in which the episode ended."),
        FieldSpec::req("global_step", T::Integer, "Global step at the episode's end."),
        FieldSpec::req("x", T::NumberArray, "x of s_0..s_n (qpos[0])."),
        FieldSpec::req("y", T::NumberArray, "y of s_0..s_n (qpos[1]; height on the planar tasks)."),
        FieldSpec::req("option", T::IntegerArray, "Option that acted at step t."),
        FieldSpec::req("terminated", T::BooleanArray, "The option terminated at s_{t+1}."),
        FieldSpec::req("task_switched", T::Boolean, "The task switch had happened before the episode started."),
    ];
}

impl LogMessage for TrajectoryRecord {
    fn topic() -> Topic {
        Topic::from_fields(TRAJECTORY_TOPIC, "deoc.Trajectory", "One training episode's path with its options.", Self::FIELDS)
    }
}

/// The kinds of `/event` messages the harness writes (the log stores their names, so a reader
/// also keeps events of kinds it does not know).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EventKind {
    /// First message of a run (or of its first part).
    RunStart,
    /// Last message of a completed run.
    RunEnd,
    /// The task changed mid-run (transfer experiments).
    TaskSwitch,
    /// The run stopped early on a signal, after writing its checkpoint.
    Interrupted,
    /// First message of a part that continues a run from its checkpoint.
    Resumed,
    /// A MuJoCo warning ended an episode (MuJoCo had reset the state).
    PhysicsWarning,
    /// The run failed, or an evaluation round did.
    Error,
}

impl EventKind {
    /// Every kind.
    pub const ALL: [EventKind; 7] = [
        EventKind::RunStart,
        EventKind::RunEnd,
        EventKind::TaskSwitch,
        EventKind::Interrupted,
        EventKind::Resumed,
        EventKind::PhysicsWarning,
        EventKind::Error,
    ];

    /// The kind's name in the log.
    pub fn as_str(self) -> &'static str {
        match self {
            EventKind::RunStart => "run_start",
            EventKind::RunEnd => "run_end",
            EventKind::TaskSwitch => "task_switch",
            EventKind::Interrupted => "interrupted",
            EventKind::Resumed => "resumed",
            EventKind::PhysicsWarning => "physics_warning",
            EventKind::Error => "error",
        }
    }

    /// The kind of a logged name; `None` for a name the harness does not write.
    pub fn parse(name: &str) -> Option<EventKind> {
        EventKind::ALL.into_iter().find(|k| k.as_str() == name)
    }
}

/// Something that happened once in a run (start, end, task switch, interruption, ...).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Event {
    /// Event kind, e.g. "run_start", "run_end", "task_switch", "interrupted".
    pub kind: String,
    /// Global environment step when it happened.
    pub global_step: u64,
    /// Iteration when it happened.
    pub iteration: u64,
    /// Human-readable message.
    pub message: String,
    /// Free JSON object with kind-specific details.
    pub details: serde_json::Value,
}

impl Event {
    /// An event with empty details.
    pub fn new(kind: EventKind, global_step: u64, iteration: u64, message: &str) -> Self {
        Self {
            kind: kind.as_str().into(),
            global_step,
            iteration,
            message: message.into(),
            details: serde_json::Value::Object(serde_json::Map::new()),
        }
    }

    /// Whether the event is of `kind`.
    pub fn is(&self, kind: EventKind) -> bool {
        self.kind == kind.as_str()
    }

    /// Field table of the `/event` schema.
    pub const FIELDS: &'static [FieldSpec] = &[
        FieldSpec::req("kind", T::String, "Event kind: run_start, run_end, task_switch, interrupted, ..."),
        FieldSpec::req("global_step", T::Integer, "Global step when it happened."),
        FieldSpec::req("iteration", T::Integer, "Iteration when it happened."),
        FieldSpec::req("message", T::String, "Human-readable message."),
        FieldSpec::req("details", T::Object, "Kind-specific details."),
    ];
}

impl LogMessage for Event {
    fn topic() -> Topic {
        Topic::from_fields(EVENT_TOPIC, "deoc.Event", "A one-off event of the run.", Self::FIELDS)
    }
}
