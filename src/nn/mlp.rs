//! tanh MLP trunk (spec §2: two hidden layers of 64 by default) with cached activations and
//! hand-written backprop over the whole minibatch. Batched data is row-major (a sample a row).
//!
//! A trunk maps an input view (B×in) to features (B×out) and backpropagates dL/d(features);
//! `option_critic.rs` only uses that interface, so another trunk type (a CNN for pixels) can
//! stand beside this one.

use std::ops::Range;

use rand::Rng;

use super::float::Float;
use super::gemm::{direct_takes, matmul, MatMut, MatRef, SMALL_DIM};
use super::kernels::{bias_tanh, matvec_t_bias, tanh_backward, tanh_slice, transpose_into};
use super::linear::Linear;

/// Default hidden sizes of each trunk (spec §2).
pub const DEFAULT_HIDDEN: [usize; 2] = [64, 64];

/// A stack of tanh layers whose parameters live in a shared flat vector.
#[derive(Debug, Clone, PartialEq)]
pub struct Mlp {
    /// The affine layers; each is followed by tanh.
    pub layers: Vec<Linear>,
}

/// Per-trunk scratch: post-tanh activations of every layer and the backprop deltas, each
/// row-major B×hidden_i; buffers grow to the largest batch seen and are then reused.
#[derive(Debug, Clone, Default)]
pub struct MlpCache<T> {
    /// `acts[i]` = tanh output of layer i.
    pub acts: Vec<Vec<T>>,
    /// `deltas[i]` = dL/d(output of layer i), overwritten in place by dL/d(pre-activation).
    pub deltas: Vec<Vec<T>>,
    /// Single-sample activations (rollout hot path).
    pub single: Vec<Vec<T>>,
    /// dL/dWᵀ of a layer whose dL/dW the `direct` GEMM takes only transposed.
    pub grad_t: Vec<T>,
    /// Batch size of the last forward.
    pub batch: usize,
}

/// Wᵀ of every layer of a trunk (in×out row-major, one after the other), copied from the
/// parameters: the single-sample path's weights, and the batched forward's where the `direct`
/// products take them. The network marks it stale whenever its parameters may change.
#[derive(Debug, Clone, Default)]
pub struct WeightsT<T> {
    data: Vec<T>,
    fresh: bool,
}

impl<T> WeightsT<T> {
    /// Marks the copy as stale: the parameters it was made from changed.
    pub fn params_changed(&mut self) {
        self.fresh = false;
    }
}

impl<T: Float> WeightsT<T> {
    /// The Wᵀ of each of `layers` (laid out by [`weights_t_blocks`]), copied from `params`
    /// unless the copy is there already from the same parameters.
    pub fn refresh<'a, 'l>(&'a mut self, params: &[T], layers: impl Iterator<Item = &'l Linear> + Clone) -> &'a [T] {
        if !self.fresh {
            self.data.resize(layers.clone().map(|l| l.in_dim * l.out_dim).sum(), T::ZERO);
            for (l, block) in weights_t_blocks(layers) {
                transpose_into(&params[l.weight_range()], l.out_dim, l.in_dim, &mut self.data[block]);
            }
            self.fresh = true;
        }
        &self.data
    }
}

/// Each of `layers` with the range of its Wᵀ in a [`WeightsT`] buffer (one after the other).
pub fn weights_t_blocks<'l>(layers: impl Iterator<Item = &'l Linear>) -> impl Iterator<Item = (&'l Linear, Range<usize>)> {
    layers.scan(0, |at, l| {
        let start = *at;
        *at += l.in_dim * l.out_dim;
        Some((l, start..*at))
    })
}

/// `v` resized to `n` values (reallocating only when it grows past its capacity).
pub(crate) fn sized<T: Float>(v: &mut Vec<T>, n: usize) -> &mut [T] {
    v.resize(n, T::ZERO);
    &mut v[..n]
}

/// True if layer `l`'s weight gradient over a batch of `b` goes to the `direct` GEMM only in
/// the transposed orientation dL/dWᵀ = Xᵀ·dZ (its input width is not a multiple of 16, its
/// output width is), every dimension is past the small-product loops either way, and the input
/// is no wider than the output (the copy back of a wide dWᵀ, Humanoid's 376×64, costs more than
/// the kernel saves: `scripts/profile-update humanoid ppo`).
fn weight_grad_takes_transposed<T: Float>(b: usize, l: &Linear) -> bool {
    b.min(l.in_dim).min(l.out_dim) > SMALL_DIM
        && l.in_dim <= l.out_dim
        && !direct_takes::<T>(b, l.in_dim)
        && direct_takes::<T>(b, l.out_dim)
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

    /// FLOPs of one sample's forward (2 per multiply-add of the products).
    pub fn forward_flops(&self) -> usize {
        self.layers.iter().map(|l| 2 * l.in_dim * l.out_dim).sum()
    }

    /// FLOPs of one sample's backward (weight gradients, and input gradients above layer 0).
    pub fn backward_flops(&self) -> usize {
        self.layers.iter().enumerate().map(|(i, l)| 2 * l.in_dim * l.out_dim * if i == 0 { 1 } else { 2 }).sum()
    }

    /// normc init with gain `gain` (1.0 for hidden layers, spec §2), biases 0.
    pub fn init_normc(&self, params: &mut [f64], gain: f64, rng: &mut impl Rng) {
        for l in &self.layers {
            l.init_normc(params, gain, rng);
        }
    }

    /// Batched forward of x (B×in); activations cached in `cache`, features = [`Mlp::features`].
    pub fn forward<T: Float>(&self, params: &[T], x: MatRef<'_, T>, cache: &mut MlpCache<T>) {
        self.forward_with(params, None, x, cache)
    }

    /// True if every layer's forward product x·Wᵀ is one the `direct` GEMM takes once Wᵀ is
    /// row-major: then [`Mlp::refresh_weights_t`] before a batched forward pays for itself.
    pub fn forward_takes_weights_t<T: Float>(&self) -> bool {
        self.layers.iter().all(|l| direct_takes::<T>(l.in_dim, l.out_dim))
    }

    /// Every layer's Wᵀ, copied into `wt` unless it is there already from the same parameters
    /// (see [`WeightsT::params_changed`]).
    pub fn refresh_weights_t<'a, T: Float>(&self, params: &[T], wt: &'a mut WeightsT<T>) -> &'a [T] {
        wt.refresh(params, self.layers.iter())
    }

    /// [`Mlp::forward`], reading the layers' Wᵀ from `weights_t` (from
    /// [`Mlp::refresh_weights_t`]) when given: the same bits, the products from row-major weights.
    pub fn forward_with<T: Float>(&self, params: &[T], weights_t: Option<&[T]>, x: MatRef<'_, T>, cache: &mut MlpCache<T>) {
        let b = x.rows;
        cache.batch = b;
        cache.acts.resize_with(self.layers.len(), Vec::new);
        for (i, (l, block)) in weights_t_blocks(self.layers.iter()).enumerate() {
            let (before, rest) = cache.acts.split_at_mut(i);
            let out = sized(&mut rest[0], b * l.out_dim);
            let input = if i == 0 { x } else { MatRef::row_major(&before[i - 1][..b * l.in_dim], b, l.in_dim, l.in_dim) };
            match weights_t {
                Some(wt) => l.affine().forward_linear_t(&wt[block], input, out),
                None => l.affine().forward_linear(params, input, out),
            }
            bias_tanh(out, &params[l.bias_range()]);
        }
    }

    /// Output features of the last forward (B×out_dim, row-major).
    pub fn features<'a, T>(&self, cache: &'a MlpCache<T>) -> &'a [T] {
        &cache.acts[self.layers.len() - 1][..cache.batch * self.out_dim()]
    }

    /// Buffer (B×out_dim) the caller fills with dL/d(features) before [`Mlp::backward`].
    pub fn top_delta<'a, T: Float>(&self, cache: &'a mut MlpCache<T>) -> &'a mut [T] {
        let n = cache.batch * self.out_dim();
        cache.deltas.resize_with(self.layers.len(), Vec::new);
        sized(&mut cache.deltas[self.layers.len() - 1], n)
    }

    /// Features and the top-delta buffer at once (heads read one and write the other).
    pub fn features_and_top_delta<'a, T: Float>(&self, cache: &'a mut MlpCache<T>) -> (&'a [T], &'a mut [T]) {
        let n = cache.batch * self.out_dim();
        let last = self.layers.len() - 1;
        cache.deltas.resize_with(self.layers.len(), Vec::new);
        let MlpCache { acts, deltas, .. } = cache;
        (&acts[last][..n], sized(&mut deltas[last], n))
    }

    /// Backprop of the delta in `top_delta` through all layers, writing (not accumulating) the
    /// trunk's gradient into `grad`. `x` must be the input of the last `forward`.
    pub fn backward<T: Float>(&self, params: &[T], x: MatRef<'_, T>, cache: &mut MlpCache<T>, grad: &mut [T]) {
        self.backward_to_input(params, x, cache, grad, None);
    }

    /// [`Mlp::backward`], and with `d_input = Some((dx, accumulate))` also dL/dx (B×in) written
    /// into (or, when `accumulate`, added to) `dx` — for a trunk under this one (the CNN).
    pub fn backward_to_input<T: Float>(
        &self,
        params: &[T],
        x: MatRef<'_, T>,
        cache: &mut MlpCache<T>,
        grad: &mut [T],
        d_input: Option<(&mut [T], bool)>,
    ) {
        let b = cache.batch;
        let MlpCache { acts, deltas, grad_t, .. } = cache;
        for i in (0..self.layers.len()).rev() {
            let l = &self.layers[i];
            let (lower, upper) = deltas.split_at_mut(i);
            let d = &mut upper[0][..b * l.out_dim];
            // through tanh, with the bias gradient in the same pass: dz = dh ⊙ (1 − h²), db = Σ dz
            tanh_backward(d, &acts[i][..b * l.out_dim], &mut grad[l.bias_range()]);
            let input = if i == 0 { x } else { MatRef::row_major(&acts[i - 1][..b * l.in_dim], b, l.in_dim, l.in_dim) };
            let a = l.affine();
            if weight_grad_takes_transposed::<T>(b, l) {
                // dL/dWᵀ = Xᵀ·dZ (the same sums in the same order), then into W's place.
                let n = l.in_dim * l.out_dim;
                let dz = MatRef::row_major(&d[..b * l.out_dim], b, l.out_dim, l.out_dim);
                matmul(MatMut::row_major(sized(grad_t, n), l.in_dim, l.out_dim), input.t(), dz, false);
                transpose_into(&grad_t[..n], l.in_dim, l.out_dim, &mut grad[l.weight_range()]);
            } else {
                a.weight_grad(input, d, grad);
            }
            if i > 0 {
                a.input_grad(params, d, b, sized(&mut lower[i - 1], b * l.in_dim));
            }
        }
        if let (Some((dx, accumulate)), Some(l)) = (d_input, self.layers.first()) {
            l.affine().input_grad_into(params, &deltas[0][..b * l.out_dim], b, dx, accumulate);
        }
    }

    /// Single-sample forward (allocation-free once sized); returns the output features. It
    /// reads each layer's Wᵀ from `wt`, refreshed when the parameters changed; the bits are
    /// those of the row-wise W·x + b.
    pub fn forward_single<'a, T: Float>(&self, params: &[T], wt: &mut WeightsT<T>, x: &[T], cache: &'a mut MlpCache<T>) -> &'a [T] {
        let wt = self.refresh_weights_t(params, wt);
        cache.single.resize_with(self.layers.len(), Vec::new);
        for (i, (l, block)) in weights_t_blocks(self.layers.iter()).enumerate() {
            let (before, rest) = cache.single.split_at_mut(i);
            let out = sized(&mut rest[0], l.out_dim);
            let input: &[T] = if i == 0 { x } else { &before[i - 1] };
            matvec_t_bias(&wt[block], &params[l.bias_range()], input, out);
            tanh_slice(out);
        }
        &cache.single[self.layers.len() - 1]
    }
}
