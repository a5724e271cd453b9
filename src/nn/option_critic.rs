//! The option-critic network (spec §2): layout, init, forward paths (the loss and its backprop
//! are in `option_critic_loss.rs`). K = 1 is plain PPO: no β and no π_Ω heads exist.
//!
//! Flat parameter layout (in this order): value trunk, Q head (K), policy trunk,
//! Gaussian mean head (K·act_dim, option-major), log-std (K·act_dim), π_Ω head (K), β head (K).

use std::ops::Range;

use nalgebra::{DMatrix, DVector};
use rand::Rng;
use rand_distr::StandardNormal;

use super::adam::ParamGroup;
use super::dist::{gaussian_log_prob, sigmoid, softmax};
use super::error::NnError;
use super::linear::Linear;
use super::mlp::{Mlp, MlpCache};

/// normc gain of hidden layers and of the Q, β and π_Ω heads (spec §2).
pub const GAIN_HIDDEN: f64 = 1.0;
/// normc gain of the Gaussian mean head (spec §2).
pub const GAIN_MEAN: f64 = 0.01;

/// Named ranges of the flat parameter vector (empty ranges for absent heads).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ParamLayout {
    /// Value trunk (all layers).
    pub value_trunk: Range<usize>,
    /// Q head (K outputs).
    pub q_head: Range<usize>,
    /// Policy trunk (all layers).
    pub policy_trunk: Range<usize>,
    /// Gaussian mean head (K·act_dim outputs).
    pub mean_head: Range<usize>,
    /// State-independent log-std parameters (K·act_dim).
    pub log_std: Range<usize>,
    /// π_Ω head (K outputs; empty for K = 1).
    pub pi_omega_head: Range<usize>,
    /// β head (K outputs; empty for K = 1).
    pub beta_head: Range<usize>,
}

/// Outputs for one observation (rollout hot path).
#[derive(Debug, Clone, PartialEq)]
pub struct ActOutputs {
    /// Number of options K.
    pub num_options: usize,
    /// Action dimension.
    pub act_dim: usize,
    /// Per-option action means, option-major (K·act_dim).
    pub mean: Vec<f64>,
    /// Per-option log-std, option-major (K·act_dim).
    pub log_std: Vec<f64>,
    /// Option values Q(s,·) (K).
    pub q: Vec<f64>,
    /// Termination probabilities β(s,·) (K; all 0 for K = 1).
    pub beta: Vec<f64>,
    /// Policy over options π_Ω(·|s) (K; [1] for K = 1).
    pub pi_omega: Vec<f64>,
}

impl ActOutputs {
    /// Zeroed buffers for K options and `act_dim` actions.
    pub fn new(num_options: usize, act_dim: usize) -> Self {
        Self {
            num_options,
            act_dim,
            mean: vec![0.0; num_options * act_dim],
            log_std: vec![0.0; num_options * act_dim],
            q: vec![0.0; num_options],
            beta: vec![0.0; num_options],
            pi_omega: vec![0.0; num_options],
        }
    }

    /// Action mean of option o.
    pub fn mean_of(&self, option: usize) -> &[f64] {
        &self.mean[option * self.act_dim..(option + 1) * self.act_dim]
    }

    /// Log-std of option o.
    pub fn log_std_of(&self, option: usize) -> &[f64] {
        &self.log_std[option * self.act_dim..(option + 1) * self.act_dim]
    }

    /// log π(action|s,o) of the Gaussian of option o.
    pub fn log_prob(&self, option: usize, action: &[f64]) -> f64 {
        gaussian_log_prob(action, self.mean_of(option), self.log_std_of(option))
    }

    /// V(s) = Σ_o π_Ω(o|s)·Q(s,o) (spec §6).
    pub fn value(&self) -> f64 {
        self.pi_omega.iter().zip(&self.q).map(|(p, q)| p * q).sum()
    }

    /// Draws a ~ π(·|s,o) = mean + exp(logstd)·N(0,1) into `action` (spec §2, unclipped).
    pub fn sample_action(&self, option: usize, rng: &mut impl Rng, action: &mut [f64]) {
        for ((a, m), ls) in action
            .iter_mut()
            .zip(self.mean_of(option))
            .zip(self.log_std_of(option))
        {
            let n: f64 = rng.sample(StandardNormal);
            *a = m + ls.exp() * n;
        }
    }
}

/// Batched outputs with the current weights (B×K each).
#[derive(Debug, Clone, PartialEq)]
pub struct BatchOutputs {
    /// Q(s,·).
    pub q: DMatrix<f64>,
    /// β(s,·) (zeros for K = 1).
    pub beta: DMatrix<f64>,
    /// π_Ω(·|s) (ones for K = 1).
    pub pi_omega: DMatrix<f64>,
}

impl BatchOutputs {
    /// V(s_i) = Σ_o π_Ω(o|s_i)·Q(s_i,o) for every row.
    pub fn value(&self) -> Vec<f64> {
        (0..self.q.nrows())
            .map(|i| self.q.row(i).dot(&self.pi_omega.row(i)))
            .collect()
    }
}

/// Reusable buffers so repeated calls do not reallocate.
#[derive(Debug, Clone, Default)]
pub(super) struct Scratch {
    pub(super) value: MlpCache,
    pub(super) value_next: MlpCache,
    pub(super) policy: MlpCache,
    pub(super) q: DMatrix<f64>,
    pub(super) means: DMatrix<f64>,
    pub(super) omega_logits: DMatrix<f64>,
    pub(super) beta_logits: DMatrix<f64>,
    pub(super) d_q: DMatrix<f64>,
    pub(super) d_means: DMatrix<f64>,
    pub(super) d_omega: DMatrix<f64>,
    pub(super) d_beta: DMatrix<f64>,
    pub(super) x: DVector<f64>,
    pub(super) head: DVector<f64>,
    pub(super) row: Vec<f64>,
    pub(super) row2: Vec<f64>,
    pub(super) d_mean_row: Vec<f64>,
    pub(super) d_log_std_row: Vec<f64>,
    pub(super) d_ls_sample: Vec<f64>,
}

/// Option-critic network with K options (spec §2); all parameters in one flat vector.
#[derive(Debug, Clone)]
pub struct OptionCriticNet {
    pub(super) obs_dim: usize,
    pub(super) act_dim: usize,
    pub(super) num_options: usize,
    pub(super) params: Vec<f64>,
    pub(super) value_trunk: Mlp,
    pub(super) q_head: Linear,
    pub(super) policy_trunk: Mlp,
    pub(super) mean_head: Linear,
    pub(super) log_std: Range<usize>,
    pub(super) pi_omega_head: Option<Linear>,
    pub(super) beta_head: Option<Linear>,
    pub(super) scratch: Scratch,
}

impl OptionCriticNet {
    /// Builds and normc-initialises the network (spec §2). `hidden` are the sizes of each trunk.
    pub fn new(
        obs_dim: usize,
        act_dim: usize,
        num_options: usize,
        hidden: &[usize],
        rng: &mut impl Rng,
    ) -> Result<Self, NnError> {
        for (what, got) in [
            ("obs_dim", obs_dim),
            ("act_dim", act_dim),
            ("num_options", num_options),
        ] {
            if got == 0 {
                return Err(NnError::InvalidSize { what, got });
            }
        }
        if hidden.is_empty() {
            return Err(NnError::InvalidSize {
                what: "number of hidden layers",
                got: 0,
            });
        }
        if let Some(&h) = hidden.iter().find(|&&h| h == 0) {
            return Err(NnError::InvalidSize {
                what: "hidden layer width",
                got: h,
            });
        }
        let k = num_options;
        let h = *hidden.last().unwrap_or(&1);
        let value_trunk = Mlp::new(obs_dim, hidden, 0);
        let q_head = Linear::new(h, k, value_trunk.range().end);
        let policy_trunk = Mlp::new(obs_dim, hidden, q_head.range().end);
        let mean_head = Linear::new(h, k * act_dim, policy_trunk.range().end);
        let log_std = mean_head.range().end..mean_head.range().end + k * act_dim;
        let (pi_omega_head, beta_head, end) = if k >= 2 {
            let pi = Linear::new(h, k, log_std.end);
            let beta = Linear::new(h, k, pi.range().end);
            let end = beta.range().end;
            (Some(pi), Some(beta), end)
        } else {
            (None, None, log_std.end)
        };
        let mut params = vec![0.0; end];
        value_trunk.init_normc(&mut params, GAIN_HIDDEN, rng);
        q_head.init_normc(&mut params, GAIN_HIDDEN, rng);
        policy_trunk.init_normc(&mut params, GAIN_HIDDEN, rng);
        mean_head.init_normc(&mut params, GAIN_MEAN, rng);
        // log-std starts at 0 (already zero).
        if let Some(pi) = &pi_omega_head {
            pi.init_normc(&mut params, GAIN_HIDDEN, rng);
        }
        if let Some(beta) = &beta_head {
            beta.init_normc(&mut params, GAIN_HIDDEN, rng);
        }
        Ok(Self {
            obs_dim,
            act_dim,
            num_options,
            params,
            value_trunk,
            q_head,
            policy_trunk,
            mean_head,
            log_std,
            pi_omega_head,
            beta_head,
            scratch: Scratch::default(),
        })
    }

    /// Observation dimension.
    pub fn obs_dim(&self) -> usize {
        self.obs_dim
    }

    /// Action dimension.
    pub fn act_dim(&self) -> usize {
        self.act_dim
    }

    /// Number of options K.
    pub fn num_options(&self) -> usize {
        self.num_options
    }

    /// Total number of parameters.
    pub fn num_params(&self) -> usize {
        self.params.len()
    }

    /// The flat parameter vector.
    pub fn params(&self) -> &[f64] {
        &self.params
    }

    /// The flat parameter vector, mutable (optimiser steps, checkpoint loading).
    pub fn params_mut(&mut self) -> &mut [f64] {
        &mut self.params
    }

    /// Named ranges of the flat vector.
    pub fn layout(&self) -> ParamLayout {
        let empty = self.log_std.end..self.log_std.end;
        ParamLayout {
            value_trunk: self.value_trunk.range(),
            q_head: self.q_head.range(),
            policy_trunk: self.policy_trunk.range(),
            mean_head: self.mean_head.range(),
            log_std: self.log_std.clone(),
            pi_omega_head: self
                .pi_omega_head
                .as_ref()
                .map_or(empty.clone(), Linear::range),
            beta_head: self.beta_head.as_ref().map_or(empty, Linear::range),
        }
    }

    /// Range of option o's log-std parameters.
    pub fn log_std_range(&self, option: usize) -> Range<usize> {
        let s = self.log_std.start + option * self.act_dim;
        s..s + self.act_dim
    }

    /// Range of option o's rows of the mean head (its weights, then its biases).
    pub fn mean_head_option_ranges(&self, option: usize) -> [Range<usize>; 2] {
        let w = self.mean_head.weight_range().start + option * self.act_dim * self.mean_head.in_dim;
        let b = self.mean_head.bias_range().start + option * self.act_dim;
        [
            w..w + self.act_dim * self.mean_head.in_dim,
            b..b + self.act_dim,
        ]
    }

    /// The two Adam groups (spec §7, §9 item 3): [main (everything but β), termination (β head)].
    #[allow(clippy::single_range_in_vec_init)]
    pub fn param_groups(&self, main_lr: f64, termination_lr: f64) -> Vec<ParamGroup> {
        let beta = self.layout().beta_head;
        vec![
            ParamGroup {
                ranges: vec![0..beta.start],
                lr: main_lr,
            },
            ParamGroup {
                ranges: vec![beta],
                lr: termination_lr,
            },
        ]
    }

    /// Outputs for one normalised observation; allocation-free after the first call.
    pub fn act_outputs(&mut self, obs: &[f64], out: &mut ActOutputs) -> Result<(), NnError> {
        if obs.len() != self.obs_dim {
            return Err(NnError::ShapeMismatch {
                what: "observation length",
                expected: self.obs_dim,
                got: obs.len(),
            });
        }
        let (k, ad) = (self.num_options, self.act_dim);
        if out.num_options != k || out.act_dim != ad {
            *out = ActOutputs::new(k, ad);
        }
        let Self {
            params,
            value_trunk,
            q_head,
            policy_trunk,
            mean_head,
            log_std,
            pi_omega_head,
            beta_head,
            scratch,
            ..
        } = self;
        let Scratch {
            value,
            policy,
            x,
            head,
            ..
        } = scratch;
        if x.len() != obs.len() {
            *x = DVector::zeros(obs.len());
        }
        x.copy_from_slice(obs);
        let hv = value_trunk.forward_single(params, x, value);
        q_head.forward_single(params, hv, head);
        out.q.copy_from_slice(head.as_slice());
        match beta_head {
            Some(bh) => {
                bh.forward_single(params, hv, head);
                for (b, z) in out.beta.iter_mut().zip(head.iter()) {
                    *b = sigmoid(*z);
                }
            }
            None => out.beta.iter_mut().for_each(|b| *b = 0.0),
        }
        let hp = policy_trunk.forward_single(params, x, policy);
        mean_head.forward_single(params, hp, head);
        out.mean.copy_from_slice(head.as_slice());
        out.log_std.copy_from_slice(&params[log_std.clone()]);
        match pi_omega_head {
            Some(ph) => {
                ph.forward_single(params, hp, head);
                softmax(head.as_slice(), &mut out.pi_omega);
            }
            None => out.pi_omega.iter_mut().for_each(|p| *p = 1.0),
        }
        Ok(())
    }

    /// log π(action|s,o) from the outputs of `act_outputs` (stored as old log-prob).
    pub fn log_prob(&self, out: &ActOutputs, option: usize, action: &[f64]) -> f64 {
        out.log_prob(option, action)
    }

    /// log π(a_i|s_i,o) of every row of normalised observations `obs` (B×obs_dim) and actions
    /// (B×act_dim) with the current weights: the batched form of `act_outputs` + `log_prob`.
    pub fn log_probs(
        &mut self,
        obs: &DMatrix<f64>,
        actions: &DMatrix<f64>,
        option: usize,
    ) -> Result<Vec<f64>, NnError> {
        if obs.ncols() != self.obs_dim {
            return Err(NnError::ShapeMismatch {
                what: "obs columns",
                expected: self.obs_dim,
                got: obs.ncols(),
            });
        }
        if actions.shape() != (obs.nrows(), self.act_dim) {
            return Err(NnError::ShapeMismatch {
                what: "actions shape (rows, act_dim)",
                expected: self.act_dim,
                got: actions.ncols(),
            });
        }
        if option >= self.num_options {
            return Err(NnError::OptionOutOfRange {
                option,
                num_options: self.num_options,
            });
        }
        let ad = self.act_dim;
        let log_std_o = self.log_std_range(option);
        let Self {
            params,
            policy_trunk,
            mean_head,
            scratch,
            ..
        } = self;
        policy_trunk.forward(params, obs, &mut scratch.policy);
        mean_head.forward(
            params,
            policy_trunk.features(&scratch.policy),
            &mut scratch.means,
        );
        let log_std = &params[log_std_o];
        scratch.row.resize(ad, 0.0);
        scratch.row2.resize(ad, 0.0);
        let mut out = Vec::with_capacity(obs.nrows());
        for i in 0..obs.nrows() {
            for d in 0..ad {
                scratch.row[d] = actions[(i, d)];
                scratch.row2[d] = scratch.means[(i, option * ad + d)];
            }
            out.push(gaussian_log_prob(&scratch.row, &scratch.row2, log_std));
        }
        Ok(out)
    }

    /// Batched Q, β and π_Ω of normalised observations (B×obs_dim) with the current weights.
    pub fn evaluate(&mut self, obs: &DMatrix<f64>) -> Result<BatchOutputs, NnError> {
        if obs.ncols() != self.obs_dim {
            return Err(NnError::ShapeMismatch {
                what: "obs columns",
                expected: self.obs_dim,
                got: obs.ncols(),
            });
        }
        let (b, k) = (obs.nrows(), self.num_options);
        let Self {
            params,
            value_trunk,
            q_head,
            policy_trunk,
            pi_omega_head,
            beta_head,
            scratch,
            ..
        } = self;
        value_trunk.forward(params, obs, &mut scratch.value);
        let hv = value_trunk.features(&scratch.value);
        let mut q = DMatrix::zeros(b, k);
        q_head.forward(params, hv, &mut q);
        let mut beta = DMatrix::zeros(b, k);
        if let Some(bh) = beta_head {
            bh.forward(params, hv, &mut beta);
            beta.apply(|z| *z = sigmoid(*z));
        }
        let mut pi_omega = DMatrix::from_element(b, k, 1.0);
        if let Some(ph) = pi_omega_head {
            policy_trunk.forward(params, obs, &mut scratch.policy);
            let mut logits = DMatrix::zeros(b, k);
            ph.forward(params, policy_trunk.features(&scratch.policy), &mut logits);
            scratch.row.resize(k, 0.0);
            scratch.row2.resize(k, 0.0);
            for i in 0..b {
                for o in 0..k {
                    scratch.row[o] = logits[(i, o)];
                }
                softmax(&scratch.row, &mut scratch.row2);
                for o in 0..k {
                    pi_omega[(i, o)] = scratch.row2[o];
                }
            }
        }
        Ok(BatchOutputs { q, beta, pi_omega })
    }
}
