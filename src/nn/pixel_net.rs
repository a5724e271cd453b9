//! The option-critic network on pixels: one CNN trunk (`cnn.rs`, PPO-for-Atari's) under the
//! option-critic network of `option_critic.rs`, which reads the CNN's 512 features as its
//! observation — its two tanh trunks, Q, β, π_Ω and the (categorical) intra-option heads, and
//! its fused loss, are reused unchanged.
//!
//! Decisions (thesis 4.1.3 says only "a CNN like PPO's Atari network"; the original code is
//! `Termination_DEOC/cnn_policy.py`):
//! - One CNN shared by the value and policy sides, as in the original code (and in PPO for
//!   Atari): the original's value and policy MLP trunks (2 × 64, tanh) both read the same CNN
//!   features, so the CNN is trained by the critic and the intra-option policy terms; π_Ω and β
//!   read stopped features (spec §2), so their terms do not reach it. One CNN pass per frame
//!   serves all K options' heads (the rollout's batched inference).
//! - The CNN is the 32-64-64 / 512 "large" trunk; the original's default was the
//!   smaller A3C one (16×8×8/4, 32×4×4/2, dense 256).
//! - Intra-option policies are per option (K × n_actions logits, normc 0.01), as the spec
//!   describes; the original's `polfinal` was one dense layer shared by all options.
//! - No observation normalisation: frames are scaled by 1/255 (the original's `ob / 255.0`).
//! - Parameters: the option-critic network's flat vector with the CNN's appended at its end
//!   (in the main Adam group).

use std::ops::Range;
use std::sync::Arc;

use rand::Rng;

use super::cnn::{Cnn, CnnCache, CnnSpec};
use super::conv::ImageShape;
use super::dist::ActionDist;
use super::error::NnError;
use super::float::Float;
use super::gemm::SMALL_DIM;
use super::loss::{LossCoefs, LossStats, MinibatchRows, SampleTable, TableLayout, TerminationWeights};
use super::mlp::{sized, WeightsT};
use super::option_critic::{ActOutputs, OptionCriticNet, Policy};

/// Frames per block of the old-log-prob pass (bounds the im2col buffers).
const OLD_LOG_PROB_BLOCK: usize = 64;

/// The pixel option-critic network (see the module docs).
#[derive(Debug, Clone)]
pub struct PixelOptionCriticNet<T = f64> {
    head: OptionCriticNet<T>,
    cnn: Cnn,
    cache: CnnCache<T>,
    cache_next: CnnCache<T>,
    /// The convolutions' Wᵀ (row-major operands of the `direct` GEMM), stale whenever the
    /// parameters may have changed ([`Self::params_mut`], [`Self::head_mut`]).
    weights_t: WeightsT<T>,
    /// The dense layer's Wᵀ for the rollout's single frames (likewise stale on changes).
    dense_t: WeightsT<T>,
    /// The minibatch as the head's table: CNN features of s_t and s_{t+1}, then the columns.
    feature_table: SampleTable<T>,
    d_features: Vec<T>,
    features_f64: Vec<f64>,
}

impl<T: Float> PixelOptionCriticNet<T> {
    /// The network for frames of shape `frame` with K options over `n_actions` discrete actions;
    /// `hidden` are the option-critic trunks on the CNN features (the original: 64, 64).
    pub fn new(
        frame: ImageShape,
        cnn: &CnnSpec,
        n_actions: usize,
        num_options: usize,
        hidden: &[usize],
        rng: &mut impl Rng,
    ) -> Result<Self, NnError> {
        let mut head = OptionCriticNet::<T>::with_dist(cnn.dense, ActionDist::Categorical { n_actions }, num_options, hidden, rng)?;
        let cnn = Cnn::new(frame, cnn, head.num_params())?;
        let mut init = vec![0.0; cnn.range().end];
        cnn.init(&mut init, rng);
        let extra: Vec<T> = init[cnn.range()].iter().map(|v| T::of_f64(*v)).collect();
        head.append_params(&extra);
        let layout = TableLayout { obs_dim: cnn.out_dim(), act_dim: 1 };
        Ok(Self {
            head,
            cnn,
            cache: CnnCache::default(),
            cache_next: CnnCache::default(),
            weights_t: WeightsT::default(),
            dense_t: WeightsT::default(),
            feature_table: SampleTable::new(layout),
            d_features: Vec::new(),
            features_f64: Vec::new(),
        })
    }

    /// The option-critic network on the CNN features (its layout, heads and settings).
    pub fn head(&self) -> &OptionCriticNet<T> {
        &self.head
    }

    /// The option-critic network on the CNN features, mutable (init settings).
    pub fn head_mut(&mut self) -> &mut OptionCriticNet<T> {
        self.weights_t.params_changed();
        self.dense_t.params_changed();
        &mut self.head
    }

    /// The CNN trunk.
    pub fn cnn(&self) -> &Cnn {
        &self.cnn
    }

    /// Range of the CNN's parameters in the flat vector.
    pub fn cnn_range(&self) -> Range<usize> {
        self.cnn.range()
    }

    /// Total number of parameters.
    pub fn num_params(&self) -> usize {
        self.head.num_params()
    }

    /// The flat parameter vector (head, then CNN).
    pub fn params(&self) -> &[T] {
        self.head.params()
    }

    /// The flat parameter vector, mutable.
    pub fn params_mut(&mut self) -> &mut [T] {
        self.weights_t.params_changed();
        self.dense_t.params_changed();
        self.head.params_mut()
    }

    /// The columns of this network's training tables: no observation columns (frames beside
    /// the table), the action index, then the targets.
    pub fn table_layout(&self) -> TableLayout {
        TableLayout { obs_dim: 0, act_dim: 1 }
    }

    /// Batched outputs for frames (the features of all frames in one CNN pass, then the head
    /// per frame): `outs[i]` for `frames[i]`.
    pub fn act_outputs_batch<F: AsRef<[u8]>>(&mut self, frames: &[F], outs: &mut [ActOutputs]) -> Result<(), NnError> {
        if outs.len() != frames.len() {
            return Err(NnError::ShapeMismatch { what: "outputs per frame", expected: frames.len(), got: outs.len() });
        }
        let Self { head, cnn, cache, features_f64, weights_t, dense_t, .. } = self;
        let wt = conv_weights_t(cnn, head.params(), weights_t);
        // The rollout's frames: one at a time, each reading all 786K dense weights, whose
        // product vectorises across the outputs from a Wᵀ copy made once per update.
        let dense_t = (frames.len() <= SMALL_DIM).then(|| dense_t.refresh(head.params(), std::iter::once(&cnn.dense)));
        cnn.forward_frames_with(head.params(), wt, dense_t, frames, cache)?;
        let d = cnn.out_dim();
        let feats = cnn.features(cache);
        for (i, out) in outs.iter_mut().enumerate() {
            features_f64.clear();
            features_f64.extend(feats[i * d..(i + 1) * d].iter().map(|v| v.as_f64()));
            head.act_outputs(features_f64, out)?;
        }
        Ok(())
    }

    /// Fills the feature table for rows `rows` of the pixel table `table`: CNN features of
    /// s_t (kept in `cache` for the backward) and, with `next`, of s_{t+1}; the other columns
    /// copied.
    fn fill_feature_table(&mut self, table: &SampleTable<T>, rows: Range<usize>, next: bool) -> Result<(), NnError> {
        let Self { head, cnn, cache, cache_next, feature_table, weights_t, .. } = self;
        let params = head.params();
        let wt = conv_weights_t(cnn, params, weights_t);
        let frames = table.frames(rows.clone());
        if frames.len() != rows.len() {
            return Err(NnError::ShapeMismatch { what: "frames of the pixel table's rows", expected: rows.len(), got: frames.len() });
        }
        let obs: Vec<&Arc<[u8]>> = frames.iter().map(|f| &f.0).collect();
        cnn.forward_frames_with(params, wt, None, &obs, cache)?;
        let d = cnn.out_dim();
        let b = rows.len();
        feature_table.resize(b);
        let fl = feature_table.layout();
        let src = table.layout();
        let feats = cnn.features(cache);
        for i in 0..b {
            let row = feature_table.row_mut(i);
            row[..d].copy_from_slice(&feats[i * d..(i + 1) * d]);
            let from = rows.start + i;
            row[fl.action()] = table.get(from, src.action());
            for c in 0..5 {
                row[fl.old_log_prob() + c] = table.get(from, src.old_log_prob() + c);
            }
        }
        if next {
            let next_frames: Vec<&Arc<[u8]>> = frames.iter().map(|f| &f.1).collect();
            cnn.forward_frames_with(params, wt, None, &next_frames, cache_next)?;
            let feats = cnn.features(cache_next);
            for i in 0..b {
                feature_table.row_mut(i)[d..2 * d].copy_from_slice(&feats[i * d..(i + 1) * d]);
            }
        } else {
            for i in 0..b {
                feature_table.row_mut(i)[d..2 * d].iter_mut().for_each(|v| *v = T::ZERO);
            }
        }
        Ok(())
    }

    fn check_table(&self, table: &SampleTable<T>) -> Result<(), NnError> {
        if !table.is_pixels() || table.layout() != self.table_layout() {
            return Err(NnError::ShapeMismatch {
                what: "pixel training table (observation columns)",
                expected: 0,
                got: table.layout().obs_dim,
            });
        }
        Ok(())
    }

    /// Writes log π(a_i|s_i,o) with the current weights into the old-log-prob column of every
    /// row of the pixel table `table` (π_old of the update).
    pub fn write_old_log_probs(&mut self, table: &mut SampleTable<T>, option: usize) -> Result<(), NnError> {
        self.check_table(table)?;
        let mut start = 0;
        while start < table.rows() {
            let rows = start..(start + OLD_LOG_PROB_BLOCK).min(table.rows());
            self.fill_feature_table(table, rows.clone(), false)?;
            let Self { head, feature_table, .. } = self;
            head.write_old_log_probs(feature_table, option)?;
            let (src, dst) = (feature_table.layout(), table.layout());
            for i in 0..rows.len() {
                table.set(rows.start + i, dst.old_log_prob(), feature_table.get(i, src.old_log_prob()));
            }
            start = rows.end;
        }
        Ok(())
    }

    /// The loss of a block of rows of a pixel table and, with `grad`, its gradient overwritten
    /// into `grad`: the head's fused loss on the CNN features (spec §6), then the CNN's backward
    /// of the head's gradient at its input.
    pub fn minibatch_loss(
        &mut self,
        mb: &MinibatchRows<'_, T>,
        coefs: &LossCoefs,
        mut grad: Option<&mut [T]>,
    ) -> Result<LossStats, NnError> {
        self.check_table(mb.table)?;
        if mb.rows.is_empty() {
            return Err(NnError::EmptyMinibatch);
        }
        if mb.rows.end > mb.table.rows() {
            return Err(NnError::ShapeMismatch { what: "minibatch rows end (table rows)", expected: mb.table.rows(), got: mb.rows.end });
        }
        let next = coefs.terms.termination && self.head.num_options() >= 2;
        self.fill_feature_table(mb.table, mb.rows.clone(), next)?;
        let start = mb.rows.start;
        let shifted;
        let termination = match &mb.termination {
            TerminationWeights::Column => TerminationWeights::Column,
            TerminationWeights::FromValues(f) => {
                shifted = move |row: usize, q: f64, v: f64| f(start + row, q, v);
                TerminationWeights::FromValues(&shifted)
            }
        };
        let b = mb.rows.len();
        let Self { head, cnn, cache, feature_table, d_features, .. } = self;
        let rows = MinibatchRows { option: mb.option, table: feature_table, rows: 0..b, termination };
        let d = sized(d_features, b * cnn.out_dim());
        let stats = match grad.as_deref_mut() {
            Some(g) => head.minibatch_loss_to_input(&rows, coefs, Some(g), Some(d))?,
            None => head.minibatch_loss(&rows, coefs, None)?,
        };
        if let Some(g) = grad {
            cnn.backward(head.params(), cache, d, g)?;
        }
        Ok(stats)
    }

    /// FLOPs of the products of one minibatch sample (the head's on the features, the CNN's
    /// forward and backward at s_t, and its forward at s_{t+1} for the termination term).
    pub fn minibatch_flops_per_sample(&self, option_critic_termination: bool) -> usize {
        let next = if self.head.num_options() >= 2 { self.cnn.forward_flops() } else { 0 };
        self.head.minibatch_flops_per_sample(option_critic_termination) + self.cnn.forward_flops() + self.cnn.backward_flops() + next
    }

    /// FLOPs of π_old's log-prob of one sample.
    pub fn old_log_prob_flops_per_sample(&self) -> usize {
        self.cnn.forward_flops() + self.head.old_log_prob_flops_per_sample()
    }
}

/// The convolutions' Wᵀ from `weights_t` (refreshed if stale) where the `direct` GEMM takes
/// them, else `None` (the products read the parameters in place).
fn conv_weights_t<'a, T: Float>(cnn: &Cnn, params: &[T], weights_t: &'a mut WeightsT<T>) -> Option<&'a [T]> {
    cnn.forward_takes_weights_t::<T>().then(|| weights_t.refresh(params, cnn.conv_layers()))
}

impl<T: Float> Policy for PixelOptionCriticNet<T> {
    fn obs_dim(&self) -> usize {
        self.cnn.input.len()
    }
    fn act_dim(&self) -> usize {
        1
    }
    fn action_dist(&self) -> ActionDist {
        self.head.action_dist()
    }
    fn num_options(&self) -> usize {
        self.head.num_options()
    }
    fn act_outputs(&mut self, _obs: &[f64], _out: &mut ActOutputs) -> Result<(), NnError> {
        Err(NnError::PixelsOnly)
    }
    fn act_outputs_pixels(&mut self, frame: &[u8], out: &mut ActOutputs) -> Result<(), NnError> {
        self.act_outputs_batch(&[frame], std::slice::from_mut(out))
    }
}
