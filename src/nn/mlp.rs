//! tanh MLP trunk (spec §2: two hidden layers of 64 by default) with cached activations and
//! hand-written backprop over the whole minibatch.

use std::ops::Range;

use nalgebra::{DMatrix, DVector};
use rand::Rng;

use super::kernels::tanh_slice;
use super::linear::{ensure_shape, Linear};

/// Default hidden sizes of each trunk (spec §2).
pub const DEFAULT_HIDDEN: [usize; 2] = [64, 64];

/// A stack of tanh layers whose parameters live in a shared flat vector.
#[derive(Debug, Clone, PartialEq)]
pub struct Mlp {
    /// The affine layers; each is followed by tanh.
    pub layers: Vec<Linear>,
}

/// Per-trunk scratch: post-tanh activations of every layer and the backprop deltas.
#[derive(Debug, Clone, Default)]
pub struct MlpCache {
    /// `acts[i]` = tanh output of layer i (B×hidden_i).
    pub acts: Vec<DMatrix<f64>>,
    /// `deltas[i]` = dL/d(output of layer i), overwritten in place by dL/d(pre-activation).
    pub deltas: Vec<DMatrix<f64>>,
    /// Single-sample activations (rollout hot path).
    pub single: Vec<DVector<f64>>,
}

impl Mlp {
    /// Trunk with input width `in_dim` and the given hidden sizes, parameters from `offset`.
    pub fn new(in_dim: usize, hidden: &[usize], offset: usize) -> Self {
        let mut layers = Vec::with_capacity(hidden.len());
        let (mut prev, mut off) = (in_dim, offset);
        for &h in hidden {
            let l = Linear::new(prev, h, off);
            off += l.num_params();
            prev = h;
            layers.push(l);
        }
        Self { layers }
    }

    /// Number of parameters of all layers.
    pub fn num_params(&self) -> usize {
        self.layers.iter().map(Linear::num_params).sum()
    }

    /// Range of all trunk parameters in the flat vector.
    pub fn range(&self) -> Range<usize> {
        match (self.layers.first(), self.layers.last()) {
            (Some(f), Some(l)) => f.offset..l.range().end,
            _ => 0..0,
        }
    }

    /// Width of the trunk's output features.
    pub fn out_dim(&self) -> usize {
        self.layers.last().map_or(0, |l| l.out_dim)
    }

    /// normc init with gain `gain` (1.0 for hidden layers, spec §2), biases 0.
    pub fn init_normc(&self, params: &mut [f64], gain: f64, rng: &mut impl Rng) {
        for l in &self.layers {
            l.init_normc(params, gain, rng);
        }
    }

    /// Batched forward of x (B×in); activations cached in `cache`, features = `cache.acts.last()`.
    pub fn forward(&self, params: &[f64], x: &DMatrix<f64>, cache: &mut MlpCache) {
        cache
            .acts
            .resize_with(self.layers.len(), || DMatrix::zeros(0, 0));
        for (i, l) in self.layers.iter().enumerate() {
            let (before, rest) = cache.acts.split_at_mut(i);
            let input = if i == 0 { x } else { &before[i - 1] };
            l.forward(params, input, &mut rest[0]);
            tanh_slice(rest[0].as_mut_slice());
        }
    }

    /// Output features of the last forward (B×out_dim).
    pub fn features<'a>(&self, cache: &'a MlpCache) -> &'a DMatrix<f64> {
        &cache.acts[self.layers.len() - 1]
    }

    /// Buffer (B×out_dim) the caller fills with dL/d(features) before `backward`.
    pub fn top_delta<'a>(&self, cache: &'a mut MlpCache, batch: usize) -> &'a mut DMatrix<f64> {
        cache
            .deltas
            .resize_with(self.layers.len(), || DMatrix::zeros(0, 0));
        let d = &mut cache.deltas[self.layers.len() - 1];
        ensure_shape(d, batch, self.out_dim());
        d
    }

    /// Backprop of the delta in `top_delta` through all layers, accumulating into `grad`.
    /// `x` must be the input of the last `forward`.
    pub fn backward(
        &self,
        params: &[f64],
        x: &DMatrix<f64>,
        cache: &mut MlpCache,
        grad: &mut [f64],
    ) {
        let MlpCache { acts, deltas, .. } = cache;
        for i in (0..self.layers.len()).rev() {
            let (lower, upper) = deltas.split_at_mut(i);
            let d = &mut upper[0];
            // through tanh: dL/dz = dL/dh ⊙ (1 − h²)
            for (dv, h) in d.as_mut_slice().iter_mut().zip(acts[i].as_slice()) {
                *dv *= 1.0 - h * h;
            }
            let input = if i == 0 { x } else { &acts[i - 1] };
            let dx = if i == 0 {
                None
            } else {
                Some(&mut lower[i - 1])
            };
            self.layers[i].backward(params, input, d, grad, dx);
        }
    }

    /// Single-sample forward (allocation-free once sized); returns the output features.
    pub fn forward_single<'a>(
        &self,
        params: &[f64],
        x: &DVector<f64>,
        cache: &'a mut MlpCache,
    ) -> &'a DVector<f64> {
        cache
            .single
            .resize_with(self.layers.len(), || DVector::zeros(0));
        for (i, l) in self.layers.iter().enumerate() {
            let (before, rest) = cache.single.split_at_mut(i);
            let input = if i == 0 { x } else { &before[i - 1] };
            l.forward_single(params, input, &mut rest[0]);
            tanh_slice(rest[0].as_mut_slice());
        }
        &cache.single[self.layers.len() - 1]
    }

    /// Backprop of a head reading this trunk's features: accumulates the head's gradient for
    /// dL/d(head output) = `d_head`, then backprops dL/d(features) through the trunk.
    pub fn backward_from_head(
        &self,
        params: &[f64],
        x: &DMatrix<f64>,
        cache: &mut MlpCache,
        head: &Linear,
        d_head: &DMatrix<f64>,
        grad: &mut [f64],
    ) {
        let last = self.layers.len() - 1;
        self.top_delta(cache, x.nrows());
        head.backward(
            params,
            &cache.acts[last],
            d_head,
            grad,
            Some(&mut cache.deltas[last]),
        );
        self.backward(params, x, cache, grad);
    }
}
