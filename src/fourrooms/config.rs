//! Configuration of the four-rooms agent and experiment with the spec's defaults (section 10,
//! thesis Table A.1). Every constant is a named field.

use std::fmt;
use std::str::FromStr;

use super::env::{BOTTOM_RIGHT_ROOM, DEFAULT_GOAL};
use super::error::FourRoomsError;

/// Which learner: option-critic or termination-DEOC (spec section 1 table).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Algorithm {
    /// Option-critic: terminations follow the option advantage.
    Oc,
    /// TDEOC: terminations maximise β·D with D = R_bonus − its running mean.
    Tdeoc,
}

impl Algorithm {
    /// CLI name (`oc`, `tdeoc`).
    pub fn name(self) -> &'static str {
        match self {
            Algorithm::Oc => "oc",
            Algorithm::Tdeoc => "tdeoc",
        }
    }

    /// Fixed id used in seed derivation (independent of the order algorithms are listed in).
    pub fn seed_id(self) -> u64 {
        match self {
            Algorithm::Oc => 1,
            Algorithm::Tdeoc => 2,
        }
    }
}

impl fmt::Display for Algorithm {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Algorithm {
    type Err = FourRoomsError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.to_ascii_lowercase().as_str() {
            "oc" => Ok(Algorithm::Oc),
            "tdeoc" => Ok(Algorithm::Tdeoc),
            _ => Err(FourRoomsError::UnknownAlgorithm(s.to_string())),
        }
    }
}

/// How the option pairs of the tabular R_bonus are chosen when there are more pairs than
/// `AgentConfig::bonus_pairs` (thesis A.1.2: "6 random pairs" for more than 3 options).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum PairSampling {
    /// Harness default: `min(bonus_pairs, K(K−1)/2)` distinct pairs drawn without replacement;
    /// when that is every pair (K ≤ 4 with 6 pairs) all pairs are used and no RNG is consumed.
    WithoutReplacement,
    /// The original TDEOC code: `min(K, 6)` pairs drawn uniformly *with* replacement, every step.
    OriginalWithReplacement,
}

impl PairSampling {
    /// All choices, in CLI order.
    pub const ALL: [PairSampling; 2] = [PairSampling::WithoutReplacement, PairSampling::OriginalWithReplacement];

    /// Config / CLI name (`without-replacement`, `original-with-replacement`).
    pub fn name(self) -> &'static str {
        match self {
            PairSampling::WithoutReplacement => "without-replacement",
            PairSampling::OriginalWithReplacement => "original-with-replacement",
        }
    }
}

impl FromStr for PairSampling {
    type Err = FourRoomsError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Self::ALL.into_iter().find(|p| p.name() == s).ok_or_else(|| FourRoomsError::UnknownChoice {
            setting: "bonus_pair_sampling",
            value: s.to_string(),
            valid: Self::ALL.map(PairSampling::name).join(", "),
        })
    }
}

/// The tabular agent's hyper-parameters (spec section 10 / Table A.1).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct AgentConfig {
    /// Number of options K.
    pub num_options: usize,
    /// Softmax temperature of the intra-option policies.
    pub intra_option_temperature: f64,
    /// Softmax temperature of π_Ω over Q_Ω(s,·).
    pub pi_omega_temperature: f64,
    /// Learning rate of the critic Q_Ω.
    pub lr_critic: f64,
    /// Learning rate of the action-critic Q_U.
    pub lr_action_critic: f64,
    /// Learning rate of the intra-option policy gradient.
    pub lr_intra: f64,
    /// Termination learning rate for OC.
    pub lr_term_oc: f64,
    /// Termination learning rate for TDEOC.
    pub lr_term_tdeoc: f64,
    /// Discount γ.
    pub discount: f64,
    /// Initial termination weight (β = sigmoid(weight), so 0 gives β = 0.5).
    pub termination_init: f64,
    /// Subtract Q_Ω(s,o) from Q_U(s,o,a) in the policy gradient (original `--baseline`, off).
    pub intra_option_baseline: bool,
    /// Number of option pairs averaged in R_bonus when K(K−1)/2 exceeds it.
    pub bonus_pairs: usize,
    /// How those pairs are drawn.
    pub bonus_pair_sampling: PairSampling,
    /// Lower clip of both distributions before the log in the cross-entropy (original: 1e-20).
    pub bonus_prob_clip: f64,
    /// Reproduce the original's Q_Ω TD error against the value cached one step earlier
    /// (stale after a self-transition); harness default `false` = the current table value.
    pub original_cached_critic_value: bool,
}

impl Default for AgentConfig {
    fn default() -> Self {
        Self {
            num_options: 4,
            intra_option_temperature: 1e-3,
            pi_omega_temperature: 1e-3,
            lr_critic: 0.5,
            lr_action_critic: 0.5,
            lr_intra: 1e-2,
            lr_term_oc: 1e-1,
            lr_term_tdeoc: 5e-2,
            discount: 0.99,
            termination_init: 0.0,
            intra_option_baseline: false,
            bonus_pairs: 6,
            bonus_pair_sampling: PairSampling::WithoutReplacement,
            bonus_prob_clip: 1e-20,
            original_cached_critic_value: false,
        }
    }
}

impl AgentConfig {
    /// Termination learning rate of the given algorithm.
    pub fn lr_term(&self, algorithm: Algorithm) -> f64 {
        match algorithm {
            Algorithm::Oc => self.lr_term_oc,
            Algorithm::Tdeoc => self.lr_term_tdeoc,
        }
    }

    /// Rejects values the agent cannot work with.
    pub fn validate(&self) -> Result<(), FourRoomsError> {
        let bad = |field, value: String, reason| Err(FourRoomsError::InvalidConfig { field, value, reason });
        if self.num_options < 2 {
            return bad("num_options", self.num_options.to_string(), "option learners need K >= 2");
        }
        for (field, v) in [("intra_option_temperature", self.intra_option_temperature), ("pi_omega_temperature", self.pi_omega_temperature)]
        {
            if !(v.is_finite() && v > 0.0) {
                return bad(field, v.to_string(), "temperature must be finite and > 0");
            }
        }
        if !(0.0..=1.0).contains(&self.discount) {
            return bad("discount", self.discount.to_string(), "must be in [0, 1]");
        }
        for (field, v) in [
            ("lr_critic", self.lr_critic),
            ("lr_action_critic", self.lr_action_critic),
            ("lr_intra", self.lr_intra),
            ("lr_term_oc", self.lr_term_oc),
            ("lr_term_tdeoc", self.lr_term_tdeoc),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return bad(field, v.to_string(), "learning rate must be finite and >= 0");
            }
        }
        if !self.termination_init.is_finite() {
            return bad("termination_init", self.termination_init.to_string(), "must be finite");
        }
        if self.bonus_pairs == 0 {
            return bad("bonus_pairs", "0".into(), "must be at least 1");
        }
        if !(self.bonus_prob_clip > 0.0 && self.bonus_prob_clip <= 1.0) {
            return bad("bonus_prob_clip", self.bonus_prob_clip.to_string(), "must be in (0, 1]");
        }
        Ok(())
    }
}

/// The Table A.1 learning rates of one algorithm: the values `fourrooms --tune` searches over.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct LearningRates {
    /// Critic Q_Ω.
    pub critic: f64,
    /// Action-critic Q_U.
    pub action_critic: f64,
    /// Intra-option policies.
    pub intra: f64,
    /// Terminations (the algorithm's own: `lr_term_oc` or `lr_term_tdeoc`).
    pub termination: f64,
}

impl AgentConfig {
    /// The learning rates `algorithm` uses.
    pub fn learning_rates(&self, algorithm: Algorithm) -> LearningRates {
        LearningRates {
            critic: self.lr_critic,
            action_critic: self.lr_action_critic,
            intra: self.lr_intra,
            termination: self.lr_term(algorithm),
        }
    }

    /// A copy with `algorithm`'s learning rates replaced by `lr`.
    pub fn with_learning_rates(&self, algorithm: Algorithm, lr: LearningRates) -> AgentConfig {
        let mut c = self.clone();
        c.lr_critic = lr.critic;
        c.lr_action_critic = lr.action_critic;
        c.lr_intra = lr.intra;
        match algorithm {
            Algorithm::Oc => c.lr_term_oc = lr.termination,
            Algorithm::Tdeoc => c.lr_term_tdeoc = lr.termination,
        }
        c
    }
}

/// Environment settings (spec section 10).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct EnvConfig {
    /// Probability of the second, random move after a successful move.
    pub slip_probability: f64,
    /// Episode step cap.
    pub max_steps: usize,
    /// Goal at the start of every run.
    pub initial_goal: usize,
    /// Cells the goal can move to.
    pub goal_move_cells: Vec<usize>,
}

impl Default for EnvConfig {
    fn default() -> Self {
        Self { slip_probability: 1.0 / 3.0, max_steps: 1000, initial_goal: DEFAULT_GOAL, goal_move_cells: BOTTOM_RIGHT_ROOM.to_vec() }
    }
}

/// The experiment: runs × episodes for each algorithm (spec section 10).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ExperimentConfig {
    /// Algorithms to run.
    pub algorithms: Vec<Algorithm>,
    /// Independent runs per algorithm.
    pub runs: usize,
    /// Episodes per run.
    pub episodes: usize,
    /// Episode index (0-based) at whose start the goal moves; `None` = never.
    pub goal_move_episode: Option<usize>,
    /// Episodes completed when the first termination map is snapshotted (thesis: 1000).
    pub snapshot_after_episodes: usize,
    /// Root seed of every run's RNG.
    pub root_seed: u64,
    /// Reproduce the original's goal carry-over (spec §9 row 11): the environment was made once,
    /// so each run after the first started with the previous run's moved goal. Runs of one
    /// algorithm are then chained (run i+1 starts at run i's last goal) and run one after another.
    pub goal_carry_over: bool,
    /// Bootstrap resamples of the runs for the 95 % confidence intervals of the summary.
    pub bootstrap_resamples: usize,
    /// Worker threads (0 = available parallelism).
    pub threads: usize,
    /// Agent hyper-parameters.
    pub agent: AgentConfig,
    /// Per-algorithm agent settings that replace `agent` for that algorithm (`fourrooms --tune`
    /// puts each algorithm's chosen learning rates here); empty = `agent` for every algorithm.
    pub agent_overrides: Vec<AlgorithmAgent>,
    /// Environment settings.
    pub env: EnvConfig,
}

/// An algorithm's own agent settings (see `ExperimentConfig::agent_overrides`).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct AlgorithmAgent {
    /// The algorithm.
    pub algorithm: Algorithm,
    /// Its settings.
    pub agent: AgentConfig,
}

impl ExperimentConfig {
    /// The agent settings `algorithm` runs with.
    pub fn agent_for(&self, algorithm: Algorithm) -> &AgentConfig {
        self.agent_overrides.iter().find(|o| o.algorithm == algorithm).map_or(&self.agent, |o| &o.agent)
    }
}

impl Default for ExperimentConfig {
    fn default() -> Self {
        Self {
            algorithms: vec![Algorithm::Oc, Algorithm::Tdeoc],
            runs: 300,
            episodes: 2000,
            goal_move_episode: Some(1000),
            snapshot_after_episodes: 1000,
            root_seed: 0,
            goal_carry_over: false,
            bootstrap_resamples: 10_000,
            threads: 0,
            agent: AgentConfig::default(),
            agent_overrides: Vec::new(),
            env: EnvConfig::default(),
        }
    }
}
