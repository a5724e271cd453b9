//! Typed errors of the `algo` module: bad inputs to the pure functions (`AlgoError`) and
//! impossible training configurations (`ConfigError`).

use thiserror::Error;

/// Invalid input to a pure algorithm function (GAE, diversity bonus, statistics).
#[derive(Debug, Clone, PartialEq, Error)]
pub enum AlgoError {
    /// An input slice does not have the length the others imply.
    #[error("length mismatch for `{name}`: expected {expected}, got {got}")]
    LengthMismatch {
        /// Name of the offending argument.
        name: &'static str,
        /// Length implied by the other arguments.
        expected: usize,
        /// Actual length.
        got: usize,
    },
    /// A size argument (number of options, action dimension) is zero.
    #[error("`{name}` must be at least 1, got 0")]
    ZeroSize {
        /// Name of the offending argument.
        name: &'static str,
    },
    /// A scalar argument lies outside its valid range (or is not finite).
    #[error("`{name}` = {value} is outside {range}")]
    OutOfRange {
        /// Name of the offending argument.
        name: &'static str,
        /// The value given.
        value: f64,
        /// Human-readable valid range, e.g. "[0, 1]".
        range: &'static str,
    },
}

/// An impossible or unknown training configuration (see `TrainConfig::validate`).
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ConfigError {
    /// The task name is not one the harness knows.
    #[error("unknown task `{name}`; valid tasks: {valid}")]
    UnknownTask {
        /// The name given.
        name: String,
        /// Comma-separated list of valid task names.
        valid: String,
    },
    /// The algorithm name is not one of the CLI names.
    #[error("unknown algorithm `{name}`; valid algorithms: {valid}")]
    UnknownAlgo {
        /// The name given.
        name: String,
        /// Comma-separated list of valid algorithm names.
        valid: String,
    },
    /// The diversity estimator name is unknown.
    #[error("unknown diversity estimator `{name}`; valid estimators: {valid}")]
    UnknownEstimator {
        /// The name given.
        name: String,
        /// Comma-separated list of valid estimator names.
        valid: String,
    },
    /// The learning-rate schedule name is unknown.
    #[error("unknown lr schedule `{name}`; valid schedules: {valid}")]
    UnknownSchedule {
        /// The name given.
        name: String,
        /// Comma-separated list of valid schedule names.
        valid: String,
    },
    /// `d_scope` got another value.
    #[error("unknown value `{name}` for d_scope; valid values: batch, option")]
    UnknownDScope {
        /// The value given.
        name: String,
    },
    /// A `spec | original` setting (spec §9) got another value.
    #[error("unknown value `{name}` for {setting}; valid values: spec, original")]
    UnknownSpecOrOriginal {
        /// The setting (e.g. `head_init`).
        setting: &'static str,
        /// The value given.
        name: String,
    },
    /// `head_init = original` describes the option learners' `dense3D2` heads; PPO (K = 1) used
    /// baselines ppo1's plain dense heads.
    #[error("head_init = original reproduces the option-critic code's per-option heads; PPO (K = 1) used plain dense heads, so use head_init = spec")]
    OriginalHeadInitWithoutOptions,
    /// `termination_adam = original` without options: PPO has no termination step.
    #[error("termination_adam = original steps the termination loss separately; PPO (K = 1) has none, so use termination_adam = spec")]
    OriginalTerminationAdamWithoutOptions,
    /// K = 0 options.
    #[error("num_options must be at least 1, got 0")]
    NoOptions,
    /// PPO is the K = 1 learner (spec §1).
    #[error("algorithm ppo requires num_options = 1, got {got}")]
    PpoNeedsOneOption {
        /// The K given.
        got: usize,
    },
    /// Option learners need K ≥ 2 (spec §1).
    #[error("algorithm {algo} requires num_options >= 2, got {got}")]
    TooFewOptions {
        /// CLI name of the algorithm.
        algo: &'static str,
        /// The K given.
        got: usize,
    },
    /// τ ≠ 0 for a learner without reward augmentation (PPO, OC; spec §1).
    #[error("algorithm {algo} does not augment the reward, so tau must be 0, got {tau}")]
    TauWithoutAugmentation {
        /// CLI name of the algorithm.
        algo: &'static str,
        /// The τ given.
        tau: f64,
    },
    /// An integer setting that must be positive is zero.
    #[error("`{field}` must be at least 1, got 0")]
    ZeroCount {
        /// Config field name.
        field: &'static str,
    },
    /// A real setting lies outside its valid range (or is not finite).
    #[error("`{field}` = {value} is outside {range}")]
    OutOfRange {
        /// Config field name.
        field: &'static str,
        /// The value given.
        value: f64,
        /// Human-readable valid range, e.g. "(0, 1]".
        range: &'static str,
    },
    /// A size setting above the harness's bound: the networks or the iteration's buffers would
    /// not fit in memory (the run would abort on its first allocation).
    #[error("`{field}` = {value} is above {max}, the largest the harness allocates ({why})")]
    TooLarge {
        /// Config field name.
        field: &'static str,
        /// The value given.
        value: usize,
        /// The bound.
        max: usize,
        /// What the bound protects.
        why: &'static str,
    },
    /// The minibatch is larger than the iteration's batch, so no full minibatch exists.
    #[error("minibatch_size {minibatch} exceeds steps_per_iteration {steps}")]
    MinibatchTooLarge {
        /// The minibatch size.
        minibatch: usize,
        /// The steps per iteration.
        steps: usize,
    },
    /// The sample-reuse minimum is below the minibatch size (spec §7).
    #[error("the sample-reuse minimum {min_samples} is below minibatch_size {minibatch}; an option trained on fewer samples than one minibatch would be dropped")]
    ReuseBelowMinibatch {
        /// The reuse minimum for this K.
        min_samples: usize,
        /// The minibatch size.
        minibatch: usize,
    },
}
