//! The option-critic network (spec §2): layout, init, forward paths (the loss and its fused
//! backprop are in `option_critic_loss.rs`). K = 1 is plain PPO: no β and no π_Ω heads exist.
//! Generic over the float type `T` of its parameters and activations (`float.rs`); its inputs
//! and outputs at the boundary (observations, [`ActOutputs`], [`BatchOutputs`]) are f64.
//!
//! Flat parameter layout (in this order): value trunk, Q head (K), policy trunk,
//! Gaussian mean head (K·act_dim, option-major), log-std (K·act_dim), π_Ω head (K), β head (K).
//! The parameters are drawn in f64 (normc, spec §2) and rounded to `T` once.

use std::ops::Range;

use nalgebra::DMatrix;
use rand::Rng;
use rand_distr::StandardNormal;

use super::adam::ParamGroup;
use super::dist::{action_index, draw_index, gaussian_log_prob, log_softmax, sigmoid, softmax, ActionDist};
use super::error::NnError;
use super::float::Float;
use super::gemm::MatRef;
use super::linear::Linear;
use super::loss::{SampleTable, TableLayout};
use super::mlp::{sized, Mlp, MlpCache, WeightsT};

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
    /// Intra-option policy head: Gaussian means (K·act_dim outputs) or categorical logits
    /// (K·n_actions outputs), option-major.
    pub action_head: Range<usize>,
    /// State-independent log-std parameters (K·act_dim; empty for categorical policies).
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
    /// Values of one action (act_dim; 1 for categorical policies).
    pub act_dim: usize,
    /// The intra-option policies' distribution.
    pub dist: ActionDist,
    /// Per-option action means, option-major (K·act_dim; empty for categorical policies).
    pub mean: Vec<f64>,
    /// Per-option log-std, option-major (K·act_dim; empty for categorical policies).
    pub log_std: Vec<f64>,
    /// Per-option log π(a|s,o) of every discrete action, option-major (K·n_actions; empty for
    /// Gaussian policies).
    pub log_pi: Vec<f64>,
    /// Option values Q(s,·) (K).
    pub q: Vec<f64>,
    /// Termination probabilities β(s,·) (K; all 0 for K = 1).
    pub beta: Vec<f64>,
    /// Policy over options π_Ω(·|s) (K; [1] for K = 1).
    pub pi_omega: Vec<f64>,
}

impl ActOutputs {
    /// Zeroed buffers for K options with Gaussian policies over `act_dim` actions.
    pub fn new(num_options: usize, act_dim: usize) -> Self {
        Self::with_dist(num_options, ActionDist::Gaussian { act_dim })
    }

    /// Zeroed buffers for K options with policies of distribution `dist`.
    pub fn with_dist(num_options: usize, dist: ActionDist) -> Self {
        let (ls, n_logits) = match dist {
            ActionDist::Gaussian { act_dim } => (num_options * act_dim, 0),
            ActionDist::Categorical { n_actions } => (0, num_options * n_actions),
        };
        Self {
            num_options,
            act_dim: dist.action_width(),
            dist,
            mean: vec![0.0; ls],
            log_std: vec![0.0; ls],
            log_pi: vec![0.0; n_logits],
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

    /// log π(·|s,o) of every discrete action of option o (empty for Gaussian policies).
    pub fn log_pi_of(&self, option: usize) -> &[f64] {
        let n = self.dist.head_width();
        self.log_pi.get(option * n..(option + 1) * n).unwrap_or(&[])
    }

    /// π(·|s,o) of every option, option-major K × n_actions, into `probs` (categorical
    /// policies; the diversity bonus's input, spec §4).
    pub fn action_probs_into(&self, probs: &mut Vec<f64>) {
        probs.clear();
        probs.extend(self.log_pi.iter().map(|lp| lp.exp()));
    }

    /// log π(action|s,o) of option o: the Gaussian density, or the log-softmax at the stored
    /// index (−∞ for an index that is not an action).
    pub fn log_prob(&self, option: usize, action: &[f64]) -> f64 {
        match self.dist {
            ActionDist::Gaussian { .. } => gaussian_log_prob(action, self.mean_of(option), self.log_std_of(option)),
            ActionDist::Categorical { n_actions } => match action.first().and_then(|a| action_index(*a, n_actions)) {
                Some(i) => self.log_pi_of(option)[i],
                None => f64::NEG_INFINITY,
            },
        }
    }

    /// The most likely action of option o into `action`: the mean (Gaussian) or the index of
    /// the largest probability (categorical; the first on ties).
    pub fn mode_action(&self, option: usize, action: &mut [f64]) {
        match self.dist {
            ActionDist::Gaussian { .. } => action.copy_from_slice(self.mean_of(option)),
            ActionDist::Categorical { .. } => {
                let lp = self.log_pi_of(option);
                let best = (0..lp.len()).fold(0, |b, i| if lp[i] > lp[b] { i } else { b });
                action[0] = best as f64;
            }
        }
    }

    /// V(s) = Σ_o π_Ω(o|s)·Q(s,o) (spec §6).
    pub fn value(&self) -> f64 {
        self.pi_omega.iter().zip(&self.q).map(|(p, q)| p * q).sum()
    }

    /// Draws a ~ π(·|s,o) into `action`: mean + exp(logstd)·N(0,1) (spec §2, unclipped), or
    /// a discrete index by one uniform draw (its value as f64).
    pub fn sample_action(&self, option: usize, rng: &mut impl Rng, action: &mut [f64]) {
        if self.dist.is_categorical() {
            action[0] = draw_index(self.log_pi_of(option).iter().map(|lp| lp.exp()), rng) as f64;
            return;
        }
        for ((a, m), ls) in action.iter_mut().zip(self.mean_of(option)).zip(self.log_std_of(option)) {
            let n: f64 = rng.sample(StandardNormal);
            *a = m + ls.exp() * n;
        }
    }
}

/// The acting side of an option-critic network of either precision, as rollouts, evaluation
/// and anything else that only acts use it (object-safe: `&mut dyn Policy`).
pub trait Policy {
    /// Observation dimension.
    fn obs_dim(&self) -> usize;
    /// Values of one action (act_dim; 1 for categorical policies).
    fn act_dim(&self) -> usize;
    /// The intra-option policies' distribution.
    fn action_dist(&self) -> ActionDist;
    /// Number of options K.
    fn num_options(&self) -> usize;
    /// Outputs for one normalised observation (see [`OptionCriticNet::act_outputs`]).
    fn act_outputs(&mut self, obs: &[f64], out: &mut ActOutputs) -> Result<(), NnError>;
    /// Outputs for one u8 frame (pixel networks; others refuse).
    fn act_outputs_pixels(&mut self, frame: &[u8], out: &mut ActOutputs) -> Result<(), NnError> {
        let _ = (frame, out);
        Err(NnError::NotPixels)
    }
    /// log π(action|s,o) from the outputs of `act_outputs`.
    fn log_prob(&self, out: &ActOutputs, option: usize, action: &[f64]) -> f64 {
        out.log_prob(option, action)
    }
}

impl<T: Float> Policy for OptionCriticNet<T> {
    fn obs_dim(&self) -> usize {
        self.obs_dim
    }
    fn act_dim(&self) -> usize {
        self.act_dim
    }
    fn action_dist(&self) -> ActionDist {
        self.dist
    }
    fn num_options(&self) -> usize {
        self.num_options
    }
    fn act_outputs(&mut self, obs: &[f64], out: &mut ActOutputs) -> Result<(), NnError> {
        OptionCriticNet::act_outputs(self, obs, out)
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
        (0..self.q.nrows()).map(|i| self.q.row(i).dot(&self.pi_omega.row(i))).collect()
    }
}

/// Reusable buffers so repeated calls do not reallocate (row-major, B rows each).
#[derive(Debug, Clone, Default)]
pub(super) struct Scratch<T> {
    /// The trunks' transposed weights (stale after every [`OptionCriticNet::params_mut`]).
    pub(super) value_t: WeightsT<T>,
    pub(super) policy_t: WeightsT<T>,
    pub(super) value: MlpCache<T>,
    pub(super) value_next: MlpCache<T>,
    pub(super) policy: MlpCache<T>,
    pub(super) policy_next: MlpCache<T>,
    /// Q(s,o) (B) and its gradient.
    pub(super) q: Vec<T>,
    pub(super) d_q: Vec<T>,
    /// Option o's Gaussian means (B×act_dim) and their gradient.
    pub(super) means: Vec<T>,
    pub(super) d_means: Vec<T>,
    /// π_Ω logits (B×K) and their gradient.
    pub(super) omega_logits: Vec<T>,
    pub(super) d_omega: Vec<T>,
    /// β(s',o) logits (B) and their gradient.
    pub(super) beta_logits: Vec<T>,
    pub(super) d_beta: Vec<T>,
    /// Q(s',·) and π_Ω logits at s' (B×K) for the option-critic termination weights.
    pub(super) q_next: Vec<T>,
    pub(super) omega_next: Vec<T>,
    /// Single observation in `T`, head outputs of the single path.
    pub(super) x: Vec<T>,
    pub(super) head: Vec<T>,
    /// f64 rows of the element-wise parts.
    pub(super) row: Vec<f64>,
    pub(super) row2: Vec<f64>,
    pub(super) inv_std: Vec<f64>,
    pub(super) d_log_std_row: Vec<f64>,
}

/// Option-critic network with K options (spec §2); all parameters in one flat vector of `T`.
#[derive(Debug, Clone)]
pub struct OptionCriticNet<T = f64> {
    pub(super) obs_dim: usize,
    pub(super) act_dim: usize,
    pub(super) dist: ActionDist,
    pub(super) num_options: usize,
    pub(super) params: Vec<T>,
    pub(super) value_trunk: Mlp,
    pub(super) q_head: Linear,
    pub(super) policy_trunk: Mlp,
    pub(super) action_head: Linear,
    pub(super) log_std: Range<usize>,
    pub(super) pi_omega_head: Option<Linear>,
    pub(super) beta_head: Option<Linear>,
    pub(super) scratch: Scratch<T>,
}

impl<T: Float> OptionCriticNet<T> {
    /// Builds and normc-initialises the network with Gaussian policies (spec §2). `hidden` are
    /// the sizes of each trunk.
    pub fn new(obs_dim: usize, act_dim: usize, num_options: usize, hidden: &[usize], rng: &mut impl Rng) -> Result<Self, NnError> {
        Self::with_dist(obs_dim, ActionDist::Gaussian { act_dim }, num_options, hidden, rng)
    }

    /// Builds and normc-initialises the network with intra-option policies of distribution
    /// `dist` (the categorical logits head takes the Gaussian mean head's place and init).
    pub fn with_dist(obs_dim: usize, dist: ActionDist, num_options: usize, hidden: &[usize], rng: &mut impl Rng) -> Result<Self, NnError> {
        for (what, got) in [("obs_dim", obs_dim), ("action width (act_dim or n_actions)", dist.head_width()), ("num_options", num_options)]
        {
            if got == 0 {
                return Err(NnError::InvalidSize { what, got });
            }
        }
        if hidden.is_empty() {
            return Err(NnError::InvalidSize { what: "number of hidden layers", got: 0 });
        }
        if let Some(&h) = hidden.iter().find(|&&h| h == 0) {
            return Err(NnError::InvalidSize { what: "hidden layer width", got: h });
        }
        let k = num_options;
        let h = *hidden.last().unwrap_or(&1);
        let value_trunk = Mlp::new(obs_dim, hidden, 0);
        let q_head = Linear::new(h, k, value_trunk.range().end);
        let policy_trunk = Mlp::new(obs_dim, hidden, q_head.range().end);
        let action_head = Linear::new(h, k * dist.head_width(), policy_trunk.range().end);
        let log_std = action_head.range().end..action_head.range().end + k * dist.log_std_len();
        let (pi_omega_head, beta_head, end) = if k >= 2 {
            let pi = Linear::new(h, k, log_std.end);
            let beta = Linear::new(h, k, pi.range().end);
            let end = beta.range().end;
            (Some(pi), Some(beta), end)
        } else {
            (None, None, log_std.end)
        };
        let mut init = vec![0.0; end];
        value_trunk.init_normc(&mut init, GAIN_HIDDEN, rng);
        q_head.init_normc(&mut init, GAIN_HIDDEN, rng);
        policy_trunk.init_normc(&mut init, GAIN_HIDDEN, rng);
        action_head.init_normc(&mut init, GAIN_MEAN, rng);
        // log-std starts at 0 (already zero).
        if let Some(pi) = &pi_omega_head {
            pi.init_normc(&mut init, GAIN_HIDDEN, rng);
        }
        if let Some(beta) = &beta_head {
            beta.init_normc(&mut init, GAIN_HIDDEN, rng);
        }
        Ok(Self {
            obs_dim,
            act_dim: dist.action_width(),
            dist,
            num_options,
            params: init.iter().map(|v| T::of_f64(*v)).collect(),
            value_trunk,
            q_head,
            policy_trunk,
            action_head,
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

    /// Values of one action (act_dim; 1 for categorical policies).
    pub fn act_dim(&self) -> usize {
        self.act_dim
    }

    /// The intra-option policies' distribution.
    pub fn action_dist(&self) -> ActionDist {
        self.dist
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
    pub fn params(&self) -> &[T] {
        &self.params
    }

    /// The flat parameter vector, mutable (optimiser steps, checkpoint loading).
    pub fn params_mut(&mut self) -> &mut [T] {
        self.scratch.value_t.params_changed();
        self.scratch.policy_t.params_changed();
        &mut self.params
    }

    /// The columns of this network's training tables.
    pub fn table_layout(&self) -> TableLayout {
        TableLayout { obs_dim: self.obs_dim, act_dim: self.act_dim }
    }

    /// FLOPs of the products of one minibatch sample of the loss and its gradient (2 per
    /// multiply-add): both trunks forward and backward, the heads, the value trunk at s' and,
    /// with `option_critic_termination`, the policy trunk at s' too (the OC/DEOC weights).
    pub fn minibatch_flops_per_sample(&self, option_critic_termination: bool) -> usize {
        let (v, p) = (&self.value_trunk, &self.policy_trunk);
        let (h, k, ad) = (v.out_dim(), self.num_options, self.dist.head_width());
        let trunks = v.forward_flops() + v.backward_flops() + p.forward_flops() + p.backward_flops();
        // Q(s,o): forward, weight and input gradients; mean block the same; π_Ω forward + weights.
        let mut heads = 3 * 2 * h + 3 * 2 * h * ad;
        if k >= 2 {
            heads += 2 * 2 * h * k + v.forward_flops() + 2 * 2 * h;
            if option_critic_termination {
                heads += p.forward_flops() + 2 * 2 * h * k;
            }
        }
        trunks + heads
    }

    /// FLOPs of π_old's log-prob of one sample (policy trunk and one option's mean block).
    pub fn old_log_prob_flops_per_sample(&self) -> usize {
        self.policy_trunk.forward_flops() + 2 * self.policy_trunk.out_dim() * self.dist.head_width()
    }

    /// Appends `extra` parameters after the network's own (a trunk under it, e.g. the CNN of
    /// the pixel network, whose layers index this vector); returns their range.
    pub fn append_params(&mut self, extra: &[T]) -> Range<usize> {
        let start = self.params.len();
        self.params_mut();
        self.params.extend_from_slice(extra);
        start..self.params.len()
    }

    /// Named ranges of the flat vector.
    pub fn layout(&self) -> ParamLayout {
        let empty = self.log_std.end..self.log_std.end;
        ParamLayout {
            value_trunk: self.value_trunk.range(),
            q_head: self.q_head.range(),
            policy_trunk: self.policy_trunk.range(),
            action_head: self.action_head.range(),
            log_std: self.log_std.clone(),
            pi_omega_head: self.pi_omega_head.as_ref().map_or(empty.clone(), Linear::range),
            beta_head: self.beta_head.as_ref().map_or(empty, Linear::range),
        }
    }

    /// Range of option o's log-std parameters (empty for categorical policies).
    pub fn log_std_range(&self, option: usize) -> Range<usize> {
        let n = self.dist.log_std_len();
        let s = self.log_std.start + option * n;
        s..s + n
    }

    /// Range of option o's rows of the mean (or logits) head (its weights, then its biases).
    pub fn mean_head_option_ranges(&self, option: usize) -> [Range<usize>; 2] {
        let n = self.dist.head_width();
        let a = self.action_head.units(option * n, n);
        [a.weights, a.biases]
    }

    /// The two Adam groups (spec §7, §9 item 3): [main (everything but β, a trunk under the
    /// network included), termination (β head)].
    pub fn param_groups(&self, main_lr: f64, termination_lr: f64) -> Vec<ParamGroup> {
        let beta = self.layout().beta_head;
        let below = beta.end..self.params.len();
        let mut main: Vec<Range<usize>> = std::iter::once(0..beta.start).collect();
        if !below.is_empty() {
            main.push(below);
        }
        vec![ParamGroup { ranges: main, lr: main_lr }, ParamGroup { ranges: vec![beta], lr: termination_lr }]
    }

    /// Outputs for one normalised observation; allocation-free after the first call.
    pub fn act_outputs(&mut self, obs: &[f64], out: &mut ActOutputs) -> Result<(), NnError> {
        if obs.len() != self.obs_dim {
            return Err(NnError::ShapeMismatch { what: "observation length", expected: self.obs_dim, got: obs.len() });
        }
        let (k, dist) = (self.num_options, self.dist);
        let hw = dist.head_width();
        if out.num_options != k || out.dist != dist {
            *out = ActOutputs::with_dist(k, dist);
        }
        let Self { params, value_trunk, q_head, policy_trunk, action_head, log_std, pi_omega_head, beta_head, scratch, .. } = self;
        let Scratch { value_t, policy_t, value, policy, x, head, row, .. } = scratch;
        let x = sized(x, obs.len());
        super::float::convert_into(obs, x);
        let widen = |src: &[T], dst: &mut [f64]| dst.iter_mut().zip(src).for_each(|(d, s)| *d = s.as_f64());
        let hv = value_trunk.forward_single(params, value_t, x, value);
        q_head.forward_single(params, hv, sized(head, k));
        widen(&head[..k], &mut out.q);
        match beta_head {
            Some(bh) => {
                bh.forward_single(params, hv, sized(head, k));
                for (b, z) in out.beta.iter_mut().zip(head.iter()) {
                    *b = sigmoid(z.as_f64());
                }
            }
            None => out.beta.iter_mut().for_each(|b| *b = 0.0),
        }
        let hp = policy_trunk.forward_single(params, policy_t, x, policy);
        action_head.forward_single(params, hp, sized(head, k * hw));
        match dist {
            ActionDist::Gaussian { .. } => {
                widen(&head[..k * hw], &mut out.mean);
                widen(&params[log_std.clone()], &mut out.log_std);
            }
            ActionDist::Categorical { .. } => {
                for o in 0..k {
                    row.clear();
                    row.extend(head[o * hw..(o + 1) * hw].iter().map(|v| v.as_f64()));
                    log_softmax(row, &mut out.log_pi[o * hw..(o + 1) * hw]);
                }
            }
        }
        match pi_omega_head {
            Some(ph) => {
                ph.forward_single(params, hp, sized(head, k));
                row.clear();
                row.extend(head[..k].iter().map(|v| v.as_f64()));
                softmax(row, &mut out.pi_omega);
            }
            None => out.pi_omega.iter_mut().for_each(|p| *p = 1.0),
        }
        Ok(())
    }

    /// log π(action|s,o) from the outputs of `act_outputs` (stored as old log-prob).
    pub fn log_prob(&self, out: &ActOutputs, option: usize, action: &[f64]) -> f64 {
        out.log_prob(option, action)
    }

    /// Writes log π(a_i|s_i,o) with the current weights into the old-log-prob column of every
    /// row of `table` (π_old of the update), in blocks of at most 256 rows.
    pub fn write_old_log_probs(&mut self, table: &mut SampleTable<T>, option: usize) -> Result<(), NnError> {
        if table.layout() != self.table_layout() {
            return Err(NnError::ShapeMismatch {
                what: "training table observation width",
                expected: self.obs_dim,
                got: table.layout().obs_dim,
            });
        }
        if option >= self.num_options {
            return Err(NnError::OptionOutOfRange { option, num_options: self.num_options });
        }
        let (ad, hw, layout, dist) = (self.act_dim, self.dist.head_width(), table.layout(), self.dist);
        let log_std: Vec<f64> = self.params[self.log_std_range(option)].iter().map(|v| v.as_f64()).collect();
        let block = self.action_head.units(option * hw, hw);
        let mut start = 0;
        while start < table.rows() {
            let rows = start..(start + 256).min(table.rows());
            let n = rows.len();
            let Self { params, policy_trunk, scratch, .. } = self;
            policy_trunk.forward(params, table.block(rows.clone(), TableLayout::OBS, layout.obs_dim), &mut scratch.policy);
            let feats = policy_trunk.features(&scratch.policy);
            let means = sized(&mut scratch.means, n * hw);
            block.forward(params, MatRef::row_major(feats, n, policy_trunk.out_dim(), policy_trunk.out_dim()), means);
            scratch.row.resize(hw, 0.0);
            scratch.row2.resize(hw, 0.0);
            for i in 0..n {
                for d in 0..hw {
                    scratch.row2[d] = means[i * hw + d].as_f64();
                }
                let lp = match dist {
                    ActionDist::Gaussian { .. } => {
                        for d in 0..ad {
                            scratch.row[d] = table.get(start + i, layout.action() + d).as_f64();
                        }
                        gaussian_log_prob(&scratch.row, &scratch.row2, &log_std)
                    }
                    ActionDist::Categorical { n_actions } => {
                        let value = table.get(start + i, layout.action()).as_f64();
                        let a = action_index(value, n_actions).ok_or(NnError::ActionOutOfRange { value, n_actions })?;
                        log_softmax(&scratch.row2, &mut scratch.row);
                        scratch.row[a]
                    }
                };
                table.set(start + i, layout.old_log_prob(), T::of_f64(lp));
            }
            start = rows.end;
        }
        Ok(())
    }

    /// Batched Q, β and π_Ω of normalised observations (B×obs_dim) with the current weights.
    pub fn batch_outputs(&mut self, obs: &DMatrix<f64>) -> Result<BatchOutputs, NnError> {
        if obs.ncols() != self.obs_dim {
            return Err(NnError::ShapeMismatch { what: "obs columns", expected: self.obs_dim, got: obs.ncols() });
        }
        let (b, k, od) = (obs.nrows(), self.num_options, self.obs_dim);
        let x: Vec<T> = (0..b).flat_map(|i| (0..od).map(move |j| T::of_f64(obs[(i, j)]))).collect();
        let xv = MatRef::row_major(&x, b, od, od);
        let Self { params, value_trunk, q_head, policy_trunk, pi_omega_head, beta_head, scratch, .. } = self;
        let h = value_trunk.out_dim();
        value_trunk.forward(params, xv, &mut scratch.value);
        let hv = MatRef::row_major(value_trunk.features(&scratch.value), b, h, h);
        let to_matrix = |v: &[T], f: &dyn Fn(f64) -> f64| DMatrix::from_fn(b, k, |i, j| f(v[i * k + j].as_f64()));
        let mut head = vec![T::ZERO; b * k];
        q_head.affine().forward(params, hv, &mut head);
        let q = to_matrix(&head, &|v| v);
        let mut beta = DMatrix::zeros(b, k);
        if let Some(bh) = beta_head {
            bh.affine().forward(params, hv, &mut head);
            beta = to_matrix(&head, &sigmoid);
        }
        let mut pi_omega = DMatrix::from_element(b, k, 1.0);
        if let Some(ph) = pi_omega_head {
            policy_trunk.forward(params, xv, &mut scratch.policy);
            let hp = MatRef::row_major(policy_trunk.features(&scratch.policy), b, h, h);
            ph.affine().forward(params, hp, &mut head);
            let (mut logits, mut p) = (vec![0.0; k], vec![0.0; k]);
            for i in 0..b {
                for o in 0..k {
                    logits[o] = head[i * k + o].as_f64();
                }
                softmax(&logits, &mut p);
                for o in 0..k {
                    pi_omega[(i, o)] = p[o];
                }
            }
        }
        Ok(BatchOutputs { q, beta, pi_omega })
    }
}
