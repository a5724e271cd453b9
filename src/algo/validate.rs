//! `TrainConfig::validate`: typed errors for impossible settings (spec §1 and value ranges).
//! Checks run in field order and the first violation is returned. NaN fails every range check.
//! Sizes are bounded ([`MAX_OPTIONS`], [`MAX_HIDDEN_WIDTH`], [`MAX_HIDDEN_LAYERS`],
//! [`MAX_STEPS_PER_ITERATION`]) so that no accepted config aborts on an allocation.

use super::config::{Algo, SpecOrOriginal, TrainConfig};
use super::error::ConfigError;

/// Most options K (the thesis: 2–8). Per-option heads and the K² option pairs scale with it.
pub const MAX_OPTIONS: usize = 64;
/// Widest hidden layer (the thesis: 64): a 4096 × 4096 layer is 16.8 M weights per trunk.
pub const MAX_HIDDEN_WIDTH: usize = 4096;
/// Most hidden layers per trunk (the thesis: 2).
pub const MAX_HIDDEN_LAYERS: usize = 8;
/// Most environment steps per iteration (the thesis: 2048): the rollout buffers hold them all
/// (2²⁰ pixel observations are 15 GB).
pub const MAX_STEPS_PER_ITERATION: usize = 1 << 20;

impl TrainConfig {
    /// Check the config; the first impossible setting is returned as a typed error.
    pub fn validate(&self) -> Result<(), ConfigError> {
        self.validate_options()?;
        if self.total_steps == 0 {
            return Err(ConfigError::ZeroCount { field: "total_steps" });
        }
        count("steps_per_iteration", self.steps_per_iteration)?;
        at_most("steps_per_iteration", self.steps_per_iteration, MAX_STEPS_PER_ITERATION, "the rollout buffers hold every step")?;
        count("epochs", self.epochs)?;
        count("minibatch_size", self.minibatch_size)?;
        if self.minibatch_size > self.steps_per_iteration {
            return Err(ConfigError::MinibatchTooLarge { minibatch: self.minibatch_size, steps: self.steps_per_iteration });
        }
        // A reuse store released with fewer samples than one minibatch would be dropped untrained.
        if self.num_options > 1 && self.reuse_min_samples() < self.minibatch_size {
            return Err(ConfigError::ReuseBelowMinibatch { min_samples: self.reuse_min_samples(), minibatch: self.minibatch_size });
        }
        open_unit("clip_eps", self.clip_eps)?;
        closed_unit("gamma", self.gamma)?;
        closed_unit("gae_lambda", self.gae_lambda)?;
        non_negative("ent_coef", self.ent_coef)?;
        non_negative("vf_coef", self.vf_coef)?;
        non_negative("omega_ent_coef", self.omega_ent_coef)?;
        positive("lr", self.lr)?;
        non_negative("termination_lr", self.termination_lr)?;
        half_open_unit("adam_beta1", self.adam_beta1)?;
        half_open_unit("adam_beta2", self.adam_beta2)?;
        positive("adam_eps", self.adam_eps)?;
        if let Some(g) = self.max_grad_norm {
            positive("max_grad_norm", g)?;
        }
        positive("reward_scale", self.reward_scale)?;
        non_negative("bonus_scale", self.bonus_scale)?;
        non_negative("bonus_pair_factor", self.bonus_pair_factor)?;
        count("bonus_max_pairs", self.bonus_max_pairs)?;
        non_negative("d_scale", self.d_scale)?;
        non_negative("deliberation_cost", self.deliberation_cost)?;
        count("reuse_min_samples_few_options", self.reuse_min_samples_few_options)?;
        count("reuse_min_samples_many_options", self.reuse_min_samples_many_options)?;
        count("hidden_sizes.len()", self.hidden_sizes.len())?;
        at_most("hidden_sizes.len()", self.hidden_sizes.len(), MAX_HIDDEN_LAYERS, "layers per trunk")?;
        for &h in &self.hidden_sizes {
            count("hidden_sizes[..]", h)?;
            at_most("hidden_sizes[..]", h, MAX_HIDDEN_WIDTH, "the weights of a layer")?;
        }
        positive("hidden_init_gain", self.hidden_init_gain)?;
        positive("head_init_gain", self.head_init_gain)?;
        positive("mean_head_init_gain", self.mean_head_init_gain)?;
        finite("log_std_init", self.log_std_init)?;
        positive("obs_clip", self.obs_clip)?;
        positive("obs_std_floor", self.obs_std_floor)?;
        positive("obs_norm_init_count", self.obs_norm_init_count)?;
        Ok(())
    }

    /// K and τ against the algorithm (spec §1).
    fn validate_options(&self) -> Result<(), ConfigError> {
        let k = self.num_options;
        if k == 0 {
            return Err(ConfigError::NoOptions);
        }
        at_most("num_options", k, MAX_OPTIONS, "per-option heads and option pairs")?;
        match self.algorithm {
            Algo::Ppo if k != 1 => return Err(ConfigError::PpoNeedsOneOption { got: k }),
            a if a.uses_options() && k < 2 => return Err(ConfigError::TooFewOptions { algo: a.as_str(), got: k }),
            _ => {}
        }
        if self.head_init == SpecOrOriginal::Original && k < 2 {
            return Err(ConfigError::OriginalHeadInitWithoutOptions);
        }
        if self.termination_adam == SpecOrOriginal::Original && k < 2 {
            return Err(ConfigError::OriginalTerminationAdamWithoutOptions);
        }
        closed_unit("tau", self.tau)?;
        if !self.algorithm.augments_reward() && self.tau != 0.0 {
            return Err(ConfigError::TauWithoutAugmentation { algo: self.algorithm.as_str(), tau: self.tau });
        }
        Ok(())
    }
}

/// Error unless `value ≥ 1`.
fn count(field: &'static str, value: usize) -> Result<(), ConfigError> {
    if value == 0 {
        Err(ConfigError::ZeroCount { field })
    } else {
        Ok(())
    }
}

/// Error unless `value ≤ max`.
fn at_most(field: &'static str, value: usize, max: usize, why: &'static str) -> Result<(), ConfigError> {
    if value > max {
        Err(ConfigError::TooLarge { field, value, max, why })
    } else {
        Ok(())
    }
}

/// Error unless `ok` (the range check) holds.
fn range(field: &'static str, value: f64, ok: bool, range: &'static str) -> Result<(), ConfigError> {
    if ok {
        Ok(())
    } else {
        Err(ConfigError::OutOfRange { field, value, range })
    }
}

/// Error unless `value` is finite and > 0.
fn positive(field: &'static str, value: f64) -> Result<(), ConfigError> {
    range(field, value, value > 0.0 && value.is_finite(), "(0, inf)")
}

/// Error unless `value` is finite and ≥ 0.
fn non_negative(field: &'static str, value: f64) -> Result<(), ConfigError> {
    range(field, value, value >= 0.0 && value.is_finite(), "[0, inf)")
}

/// Error unless `value` is finite.
fn finite(field: &'static str, value: f64) -> Result<(), ConfigError> {
    range(field, value, value.is_finite(), "(-inf, inf)")
}

/// Error unless `value` ∈ [0, 1].
fn closed_unit(field: &'static str, value: f64) -> Result<(), ConfigError> {
    range(field, value, (0.0..=1.0).contains(&value), "[0, 1]")
}

/// Error unless `value` ∈ [0, 1).
fn half_open_unit(field: &'static str, value: f64) -> Result<(), ConfigError> {
    range(field, value, (0.0..1.0).contains(&value), "[0, 1)")
}

/// Error unless `value` ∈ (0, 1).
fn open_unit(field: &'static str, value: f64) -> Result<(), ConfigError> {
    range(field, value, value > 0.0 && value < 1.0, "(0, 1)")
}
