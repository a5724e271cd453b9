//! `TrainConfig`: every constant of the learners as a named field (spec §1–§9).
//!
//! Build one with [`TrainConfig::for_task`] (table values, `presets.rs`), change fields, then call
//! [`TrainConfig::validate`] (`validate.rs`). Serialises with serde (unknown fields rejected).

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

use super::diversity::{DiversityEstimator, DiversityParams};
use super::error::ConfigError;
use crate::nn::Precision;

/// The four learners of spec §1 (one learner, different settings).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Algo {
    /// PPO: K = 1, no termination, no policy over options, task reward.
    Ppo,
    /// Option-critic (PPOC): K ≥ 2, option-critic termination advantage, task reward.
    Oc,
    /// DEOC: as OC, critic learns (1−τ)·r + τ·R_bonus.
    Deoc,
    /// TDEOC: as DEOC, termination maximises β·D.
    Tdeoc,
}

/// Which objective trains the termination functions β (spec §6).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TerminationObjective {
    /// No terminations (PPO).
    None,
    /// Minimise β(s',o)·(Q(s',o) − V(s') + dc) (OC, DEOC).
    OptionCriticAdvantage,
    /// Maximise β(s',o)·D(s') (TDEOC, thesis Eq. 4.1).
    Diversity,
}

impl Algo {
    /// All algorithms, in CLI order.
    pub const ALL: [Algo; 4] = [Algo::Ppo, Algo::Oc, Algo::Deoc, Algo::Tdeoc];

    /// CLI name (`ppo`, `oc`, `deoc`, `tdeoc`).
    pub fn as_str(self) -> &'static str {
        match self {
            Algo::Ppo => "ppo",
            Algo::Oc => "oc",
            Algo::Deoc => "deoc",
            Algo::Tdeoc => "tdeoc",
        }
    }

    /// True for the option learners (OC, DEOC, TDEOC), which need K ≥ 2.
    pub fn uses_options(self) -> bool {
        self != Algo::Ppo
    }

    /// True if the critic learns the augmented reward (1−τ)·r + τ·R_bonus (DEOC, TDEOC).
    pub fn augments_reward(self) -> bool {
        matches!(self, Algo::Deoc | Algo::Tdeoc)
    }

    /// True if R_bonus must be computed during the rollout (DEOC, TDEOC — TDEOC even at τ = 0).
    pub fn needs_diversity_bonus(self) -> bool {
        self.augments_reward()
    }

    /// The termination objective of this algorithm (spec §1, §6).
    pub fn termination_objective(self) -> TerminationObjective {
        match self {
            Algo::Ppo => TerminationObjective::None,
            Algo::Oc | Algo::Deoc => TerminationObjective::OptionCriticAdvantage,
            Algo::Tdeoc => TerminationObjective::Diversity,
        }
    }
}

impl fmt::Display for Algo {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl FromStr for Algo {
    type Err = ConfigError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Self::ALL
            .into_iter()
            .find(|a| a.as_str() == s)
            .ok_or_else(|| ConfigError::UnknownAlgo { name: s.to_string(), valid: Self::ALL.map(|a| a.as_str()).join(", ") })
    }
}

/// Learning-rate schedule over the run (spec §7).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum LrSchedule {
    /// Constant lr (locomotion, transfer tasks, TMaze).
    #[default]
    Constant,
    /// Linear decay from lr to 0 over total_steps (pixel tasks).
    Linear,
}

impl LrSchedule {
    /// All schedules, in CLI order.
    pub const ALL: [LrSchedule; 2] = [LrSchedule::Constant, LrSchedule::Linear];

    /// CLI name (`constant`, `linear`).
    pub fn as_str(self) -> &'static str {
        match self {
            LrSchedule::Constant => "constant",
            LrSchedule::Linear => "linear",
        }
    }
}

impl FromStr for LrSchedule {
    type Err = ConfigError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Self::ALL
            .into_iter()
            .find(|l| l.as_str() == s)
            .ok_or_else(|| ConfigError::UnknownSchedule { name: s.to_string(), valid: Self::ALL.map(|l| l.as_str()).join(", ") })
    }
}

/// A behaviour where the original code differs from the spec (spec §9): the spec's (default) or
/// the original code's.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SpecOrOriginal {
    /// The spec's behaviour (the harness default).
    #[default]
    Spec,
    /// The original code's behaviour.
    Original,
}

impl SpecOrOriginal {
    /// Config / CLI name (`spec`, `original`).
    pub fn as_str(self) -> &'static str {
        match self {
            SpecOrOriginal::Spec => "spec",
            SpecOrOriginal::Original => "original",
        }
    }

    /// Parses `spec` or `original` for the named setting.
    pub fn parse_for(setting: &'static str, s: &str) -> Result<Self, ConfigError> {
        match s {
            "spec" => Ok(SpecOrOriginal::Spec),
            "original" => Ok(SpecOrOriginal::Original),
            _ => Err(ConfigError::UnknownSpecOrOriginal { setting, name: s.to_string() }),
        }
    }
}

impl fmt::Display for SpecOrOriginal {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// Over which steps TDEOC standardises the diversity signal D (spec §5).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum DScope {
    /// Over the whole batch (spec §5, the thesis and the original code; the default). An
    /// option whose steps are more diverse than the batch's sees a mean D above 0, which pushes
    /// its β up at every state (logged as `d_mean_by_option`).
    #[default]
    Batch,
    /// Over each option's own steps of the batch: every option's D has mean 0, so the termination
    /// objective can only spread its β (higher where D is above its mean), not move it as a whole.
    Option,
}

impl DScope {
    /// Config / CLI name (`batch`, `option`).
    pub fn as_str(self) -> &'static str {
        match self {
            DScope::Batch => "batch",
            DScope::Option => "option",
        }
    }
}

impl std::str::FromStr for DScope {
    type Err = ConfigError;
    fn from_str(s: &str) -> Result<Self, ConfigError> {
        match s {
            "batch" => Ok(DScope::Batch),
            "option" => Ok(DScope::Option),
            _ => Err(ConfigError::UnknownDScope { name: s.to_string() }),
        }
    }
}

impl fmt::Display for DScope {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

crate::settings::declare_settings! {
/// All hyper-parameters of one training run (spec §2–§9, thesis Appendix A). Each field is a
/// setting: the experiment files' key, the CLI's `--flag` in kebab case (`crate::settings`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrainConfig, table SETTINGS {
    /// Task name as accepted by `for_task` (e.g. `hopper`, `tmaze`).
    pub task: String,
    /// Which learner (spec §1): ppo, oc, deoc or tdeoc (the CLI's default: tdeoc).
    @alias("algo")
    pub algorithm: Algo,
    /// Number of options K (PPO: 1; option learners: ≥ 2, default 2).
    @alias("options")
    pub num_options: usize,
    /// Root seed of the run (thesis: 20 sequential seeds starting at 10).
    pub seed: u64,
    /// Environment-step budget of the run.
    @alias("steps")
    pub total_steps: u64,
    /// Environment steps T per iteration, across all parallel envs (spec §3).
    pub steps_per_iteration: usize,
    /// Epochs over each option's samples per iteration (spec §7).
    pub epochs: usize,
    /// Minibatch size; only full minibatches are used (32 with options, 64 PPO).
    @alias("minibatch")
    pub minibatch_size: usize,
    /// PPO clip ε of the intra-option surrogate (0.2; Humanoid 0.1).
    pub clip_eps: f64,
    /// Discount γ.
    pub gamma: f64,
    /// GAE λ.
    pub gae_lambda: f64,
    /// Intra-option policy entropy coefficient (0 on locomotion).
    pub ent_coef: f64,
    /// Critic loss weight.
    pub vf_coef: f64,
    /// Entropy coefficient c_Ω of the policy over options π_Ω.
    pub omega_ent_coef: f64,
    /// Main Adam learning rate (Table A.3, per task and algorithm).
    pub lr: f64,
    /// Termination (β) parameter-group lr; default 2/3 × lr, see `presets.rs` (spec §9 item 3).
    pub termination_lr: f64,
    /// Learning-rate schedule (constant on locomotion).
    pub lr_schedule: LrSchedule,
    /// Adam β1.
    pub adam_beta1: f64,
    /// Adam β2.
    pub adam_beta2: f64,
    /// Adam ε.
    pub adam_eps: f64,
    /// Gradient-norm clip; `None` = no clipping (spec §6).
    pub max_grad_norm: Option<f64>,
    /// Reward trade-off τ in r' = (1−τ)·r + τ·R_bonus; DEOC/TDEOC only, 0 for PPO/OC.
    pub tau: f64,
    /// Scale of the task reward entering learning (0.1 for K ≥ 2 on locomotion; 1 for PPO).
    pub reward_scale: f64,
    /// R_bonus scale (0.1 locomotion, 0.01 TMaze and pixel tasks; spec §4).
    pub bonus_scale: f64,
    /// R_bonus multiplier of the pair mean (2.0; spec §4).
    pub bonus_pair_factor: f64,
    /// Maximum option pairs averaged in R_bonus; more are subsampled (6; thesis A.1.2).
    pub bonus_max_pairs: usize,
    /// Estimator of R_bonus (`softmax-ce` default; spec §4).
    pub diversity: DiversityEstimator,
    /// Scale of the standardised diversity signal D (10; spec §5).
    pub d_scale: f64,
    /// Steps D is standardised over: `batch` (spec §5, default) or `option` (each option's own).
    #[serde(default)]
    pub d_scope: DScope,
    /// Deliberation cost dc subtracted from the reward at an option switch and added to every
    /// termination weight (0; spec §3; `algo::termination`).
    pub deliberation_cost: f64,
    /// Sample-reuse minimum per option when K < 3 (160; spec §7).
    pub reuse_min_samples_few_options: usize,
    /// Sample-reuse minimum per option when K ≥ 3 (200; spec §7).
    pub reuse_min_samples_many_options: usize,
    /// Bootstrap from the final observation at a time-limit truncation (spec §9 item 1; original: false).
    pub bootstrap_truncation: bool,
    /// Standardise advantages over the whole batch (spec §5).
    pub standardize_advantages: bool,
    /// Hidden layer widths of each trunk (tanh; spec §2).
    @alias("hidden")
    pub hidden_sizes: Vec<usize>,
    /// Normc gain of the hidden layers (1.0; spec §2).
    pub hidden_init_gain: f64,
    /// Normc gain of the Q, β and π_Ω heads (1.0; spec §2).
    pub head_init_gain: f64,
    /// Normc gain of the Gaussian mean head (0.01; spec §2).
    pub mean_head_init_gain: f64,
    /// Init of the Q, β and Gaussian-mean heads: `spec` = per-output-unit normc (§2); `original`
    /// = the original's `dense3D2` normc over the option axis (§9 row 9; `nn::init`).
    #[serde(default)]
    pub head_init: SpecOrOriginal,
    /// Reuse store when the store is short but the new batch alone reaches the minimum: `spec`
    /// trains on store + new, `original` on the new batch only (§9 row 10; `algo::reuse`).
    #[serde(default)]
    pub reuse_rule: SpecOrOriginal,
    /// How the termination loss is stepped (§9 row 3): `spec` = one step of the summed loss,
    /// the β parameters in their own group at `termination_lr`; `original` = the original
    /// code's one Adam stepped twice per minibatch, first on the termination loss alone at
    /// `termination_lr` for every parameter (the original's nominal 5e-7), then on the rest at
    /// `lr`, whose shared moments keep moving the β weights (`algo::update`).
    #[serde(default)]
    pub termination_adam: SpecOrOriginal,
    /// Initial value of the per-option log-std parameters (0; spec §2).
    pub log_std_init: f64,
    /// Clip of normalised observations to ±obs_clip (5; spec §2).
    pub obs_clip: f64,
    /// Floor of the observation normaliser's std (0.1, i.e. variance floor 1e-2; spec §2).
    pub obs_std_floor: f64,
    /// Initial count and sum-of-squares of the observation normaliser (1e-2; spec §2).
    pub obs_norm_init_count: f64,
    /// Float type of the networks and the optimiser: `f32` (default, as the original TensorFlow
    /// code) or `f64` (`src/nn/float.rs`).
    pub precision: Precision,
}
}

impl TrainConfig {
    /// Sample-reuse minimum m for this config's K: 160 if K < 3, else 200 (spec §7).
    pub fn reuse_min_samples(&self) -> usize {
        if self.num_options < 3 {
            self.reuse_min_samples_few_options
        } else {
            self.reuse_min_samples_many_options
        }
    }

    /// The scalars `diversity_bonus` needs (pair factor, scale, max pairs).
    pub fn diversity_params(&self) -> DiversityParams {
        DiversityParams { bonus_pair_factor: self.bonus_pair_factor, bonus_scale: self.bonus_scale, max_pairs: self.bonus_max_pairs }
    }

    /// Number of iterations the budget allows: ⌈total_steps / steps_per_iteration⌉ (0 if T = 0).
    pub fn num_iterations(&self) -> u64 {
        let t = self.steps_per_iteration as u64;
        if t == 0 {
            0
        } else {
            self.total_steps.div_ceil(t)
        }
    }
}
