//! Inputs, coefficients and statistics of the per-option minibatch loss (spec §6).

use nalgebra::DMatrix;

/// One minibatch of one option o (the learner trains per option, spec §7).
#[derive(Debug, Clone, PartialEq)]
pub struct Minibatch {
    /// The option o whose samples these are.
    pub option: usize,
    /// Normalised observations s_t (B×obs_dim).
    pub obs: DMatrix<f64>,
    /// Executed actions a_t (B×act_dim).
    pub actions: DMatrix<f64>,
    /// log π_old(a_t|s_t,o) stored at rollout time (B).
    pub old_log_prob: Vec<f64>,
    /// Standardised advantages A_t (B).
    pub advantages: Vec<f64>,
    /// Critic targets ret_t = A + Q (B).
    pub returns: Vec<f64>,
    /// Normalised next observations s_{t+1} (B×obs_dim), read by the termination loss only.
    pub next_obs: DMatrix<f64>,
    /// Constant weight of β(s_{t+1},o): Q(s',o) − V(s') + dc (OC/DEOC) or −D(s') (TDEOC).
    pub termination_weight: Vec<f64>,
}

/// Which loss terms are computed (all by default; single terms for tests and diagnostics).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LossTerms {
    /// Clipped-surrogate intra-option policy term (with its entropy bonus).
    pub policy: bool,
    /// Critic term.
    pub value: bool,
    /// Policy-over-options term (K ≥ 2 only).
    pub omega: bool,
    /// Termination term (K ≥ 2 only).
    pub termination: bool,
}

impl LossTerms {
    /// All four terms.
    pub const ALL: Self = Self {
        policy: true,
        value: true,
        omega: true,
        termination: true,
    };
    /// No term.
    pub const NONE: Self = Self {
        policy: false,
        value: false,
        omega: false,
        termination: false,
    };
}

impl Default for LossTerms {
    fn default() -> Self {
        Self::ALL
    }
}

/// Loss coefficients (spec §6, §8).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LossCoefs {
    /// PPO clip ε (0.2; Humanoid 0.1).
    pub clip_eps: f64,
    /// Intra-option entropy coefficient (0 on locomotion).
    pub ent_coef: f64,
    /// Critic weight (1).
    pub vf_coef: f64,
    /// Entropy coefficient c_Ω of π_Ω (0.1).
    pub omega_ent_coef: f64,
    /// Terms to include.
    pub terms: LossTerms,
}

impl Default for LossCoefs {
    fn default() -> Self {
        Self {
            clip_eps: 0.2,
            ent_coef: 0.0,
            vf_coef: 1.0,
            omega_ent_coef: 0.1,
            terms: LossTerms::ALL,
        }
    }
}

/// Values of the loss terms and PPO diagnostics for one minibatch (terms not computed are 0).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LossStats {
    /// Sum of the computed terms (the quantity whose gradient is returned).
    pub total: f64,
    /// −mean(min(ρA, clip(ρ)A)) − ent_coef·mean(entropy).
    pub policy_loss: f64,
    /// vf_coef·mean((Q(s,o) − ret)²).
    pub value_loss: f64,
    /// −mean(log π_Ω(o|s)·A) − c_Ω·mean(H(π_Ω(·|s))).
    pub omega_loss: f64,
    /// mean(β(s',o)·termination_weight).
    pub termination_loss: f64,
    /// Mean entropy of π(·|s,o).
    pub entropy: f64,
    /// Mean entropy of π_Ω(·|s).
    pub omega_entropy: f64,
    /// mean(old_logp − new_logp) (baselines/SB3 estimator).
    pub approx_kl: f64,
    /// Share of samples with |ρ − 1| > ε.
    pub clip_fraction: f64,
}
