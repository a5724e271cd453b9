//! The convolutional trunk of PPO for Atari (Mnih et al. 2015's "Nature" network, the original
//! code's `cnn_policy.py` with `kind='large'`): conv 32×8×8 stride 4, conv 64×4×4 stride 2,
//! conv 64×3×3 stride 1, dense 512, ReLU after each; inputs are u8 frames scaled to [0, 1]
//! (one f32 copy of the batch's frames). Forward and backward over a whole batch of frames,
//! each layer one GEMM (`conv.rs`, `gemm.rs`); the layer sizes are a [`CnnSpec`] so tests can
//! use small ones. Where the `direct` GEMM takes a convolution's forward and weight gradient
//! (f32), they read the im2col patches in the layer's input images
//! ([`ConvPatches`]); otherwise im2col builds their table. The same bits either way.
//!
//! Init (the original's TensorFlow baselines): conv filters uniform ±√(6/(fan_in+fan_out)),
//! the dense layer normc with gain 1, biases 0.

use std::ops::Range;

use rand::Rng;

use super::conv::{bias_relu, relu_backward, Conv2d, ImageShape};
use super::error::NnError;
use super::float::Float;
use super::gemm::{conv_forward, conv_weight_grad, direct_takes, ConvPatches, MatMut, MatRef, SMALL_DIM};
use super::kernels::{column_sums, matvec_t};
use super::linear::Linear;
use super::mlp::{sized, weights_t_blocks};

/// normc gain of the dense layer (the original's `normc_initializer(1.0)`).
pub const GAIN_DENSE: f64 = 1.0;

/// One convolution of a [`CnnSpec`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct ConvSpec {
    /// Output channels.
    pub filters: usize,
    /// Kernel size.
    pub kernel: usize,
    /// Stride.
    pub stride: usize,
}

/// The layers of a CNN trunk: convolutions, then one dense layer (ReLU after each).
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct CnnSpec {
    /// The convolutions, input side first.
    pub convs: Vec<ConvSpec>,
    /// Width of the dense layer (the trunk's features).
    pub dense: usize,
}

impl CnnSpec {
    /// PPO-for-Atari's trunk: 32×8×8/4, 64×4×4/2, 64×3×3/1, dense 512.
    pub fn atari() -> CnnSpec {
        let c = |filters, kernel, stride| ConvSpec { filters, kernel, stride };
        CnnSpec { convs: vec![c(32, 8, 4), c(64, 4, 2), c(64, 3, 1)], dense: 512 }
    }
}

/// A CNN trunk whose parameters live in a shared flat vector (from `offset`).
#[derive(Debug, Clone, PartialEq)]
pub struct Cnn {
    /// The input frame.
    pub input: ImageShape,
    /// The convolutions.
    pub convs: Vec<Conv2d>,
    /// The dense layer on the flattened (HWC) output of the last convolution.
    pub dense: Linear,
}

/// Activations of the last batched forward and the backward's buffers.
#[derive(Debug, Clone, Default)]
pub struct CnnCache<T> {
    /// The frames scaled to [0, 1] (B × the frame's values): the first convolution's input.
    frames: Vec<T>,
    /// im2col patches of each convolution's input (B·P × k·k·C_in), where built (`have_patches`):
    /// the `direct` GEMM reads the patches in the images instead.
    patches: Vec<Vec<T>>,
    /// Whether `patches[l]` holds the last forward's patches of convolution l.
    have_patches: Vec<bool>,
    /// ReLU outputs of each convolution (B·P × C_out).
    acts: Vec<Vec<T>>,
    /// ReLU output of the dense layer (B × dense): the features.
    features: Vec<T>,
    /// dL/d(output) of each convolution, and of the dense layer.
    d_acts: Vec<Vec<T>>,
    d_features: Vec<T>,
    /// dL/d(patches) of the convolution being backpropagated.
    d_patches: Vec<T>,
    /// The dense layer's input and output transposed (its forward as (W·xᵀ)ᵀ).
    dense_xt: Vec<T>,
    dense_zt: Vec<T>,
    /// Frames in the last forward.
    batch: usize,
}

impl Cnn {
    /// The trunk `spec` on frames of shape `input`, parameters from `offset`.
    pub fn new(input: ImageShape, spec: &CnnSpec, offset: usize) -> Result<Cnn, NnError> {
        if spec.convs.is_empty() || spec.dense == 0 {
            return Err(NnError::InvalidSize {
                what: "CNN layers (at least one convolution and a dense width)",
                got: spec.dense.min(spec.convs.len()),
            });
        }
        let (mut shape, mut off, mut convs) = (input, offset, Vec::new());
        for c in &spec.convs {
            let conv = Conv2d::new(shape, c.filters, c.kernel, c.stride, off).ok_or(NnError::InvalidSize {
                what: "image side for the convolution kernel (frame too small)",
                got: shape.height.min(shape.width),
            })?;
            off = conv.range().end;
            shape = conv.output;
            convs.push(conv);
        }
        let dense = Linear::new(shape.len(), spec.dense, off);
        Ok(Cnn { input, convs, dense })
    }

    /// Number of parameters.
    pub fn num_params(&self) -> usize {
        self.range().len()
    }

    /// Range of all its parameters in the flat vector.
    pub fn range(&self) -> Range<usize> {
        self.convs[0].range().start..self.dense.range().end
    }

    /// Width of the features.
    pub fn out_dim(&self) -> usize {
        self.dense.out_dim
    }

    /// Initialises the parameters (see the module docs).
    pub fn init(&self, params: &mut [f64], rng: &mut impl Rng) {
        for c in &self.convs {
            c.init_glorot(params, rng);
        }
        self.dense.init_normc(params, GAIN_DENSE, rng);
    }

    /// FLOPs of one frame's forward.
    pub fn forward_flops(&self) -> usize {
        self.convs.iter().map(Conv2d::forward_flops).sum::<usize>() + 2 * self.dense.in_dim * self.dense.out_dim
    }

    /// FLOPs of one frame's backward (weight gradients everywhere, input gradients above the
    /// first convolution).
    pub fn backward_flops(&self) -> usize {
        2 * self.forward_flops() - self.convs[0].forward_flops()
    }

    /// The convolutions' filters as linear layers (their Wᵀ copies: [`WeightsT::refresh`](super::mlp::WeightsT::refresh)).
    pub fn conv_layers(&self) -> impl Iterator<Item = &Linear> + Clone {
        self.convs.iter().map(|c| &c.linear)
    }

    /// True if every convolution's forward product goes to the `direct` GEMM once its Wᵀ is
    /// row-major (f32, AVX-512, 16·n output channels): then a [`WeightsT`](super::mlp::WeightsT) of
    /// [`Cnn::conv_layers`] for [`Cnn::forward_frames_with`] pays for itself.
    pub fn forward_takes_weights_t<T: Float>(&self) -> bool {
        self.convs.iter().all(|c| direct_takes::<T>(c.patch_len(), c.output.channels))
    }

    /// Batched forward of u8 frames (each `input.len()` values, HWC), scaled by 1/255; the
    /// features are [`Cnn::features`].
    pub fn forward_frames<T: Float, F: AsRef<[u8]>>(&self, params: &[T], frames: &[F], cache: &mut CnnCache<T>) -> Result<(), NnError> {
        self.forward_frames_with(params, None, None, frames, cache)
    }

    /// [`Cnn::forward_frames`], reading the convolutions' Wᵀ from `weights_t` (a
    /// [`WeightsT::refresh`](super::mlp::WeightsT::refresh) of [`Cnn::conv_layers`]) when
    /// given, and for up to [`SMALL_DIM`] frames (the rollout's one) the dense layer's Wᵀ from
    /// `dense_t`: the same bits, the products from row-major weights. The dense layer's product
    /// runs as (W·xᵀ)ᵀ when the `direct` GEMM takes that (a batch of 16·n frames), again with
    /// the same bits.
    pub fn forward_frames_with<T: Float, F: AsRef<[u8]>>(
        &self,
        params: &[T],
        weights_t: Option<&[T]>,
        dense_t: Option<&[T]>,
        frames: &[F],
        cache: &mut CnnCache<T>,
    ) -> Result<(), NnError> {
        let b = frames.len();
        for f in frames {
            if f.as_ref().len() != self.input.len() {
                return Err(NnError::ShapeMismatch {
                    what: "frame length (height × width × 3)",
                    expected: self.input.len(),
                    got: f.as_ref().len(),
                });
            }
        }
        cache.batch = b;
        let n = self.convs.len();
        cache.patches.resize_with(n, Vec::new);
        cache.have_patches.resize(n, false);
        cache.acts.resize_with(n, Vec::new);
        // u8 → [0, 1] by a table of the 256 values (the same bits as converting each one).
        let scale = T::of_f64(1.0 / 255.0);
        let to_unit: [T; 256] = core::array::from_fn(|v| T::of_f64(v as f64) * scale);
        let len0 = self.input.len();
        let scaled = sized(&mut cache.frames, b * len0);
        for (dst, f) in scaled.chunks_exact_mut(len0.max(1)).zip(frames) {
            for (d, v) in dst.iter_mut().zip(f.as_ref()) {
                *d = to_unit[usize::from(*v)];
            }
        }
        let blocks = weights_t_blocks(self.conv_layers()).map(|(_, block)| block);
        for ((l, conv), block) in self.convs.iter().enumerate().zip(blocks) {
            let (p, k, c) = (conv.positions(), conv.patch_len(), conv.output.channels);
            let CnnCache { frames: scaled, patches, have_patches, acts, .. } = &mut *cache;
            let (below, above) = acts.split_at_mut(l);
            let input = if l == 0 { &scaled[..b * len0] } else { &below[l - 1][..b * conv.input.len()] };
            let out = sized(&mut above[0], b * p * c);
            let images = conv_patches(conv, input, b);
            // The patches read in the images by the `direct` GEMM, else im2col's table.
            let fused = weights_t.is_some_and(|wt| {
                conv_forward(MatMut::row_major(&mut out[..], b * p, c), &images, MatRef::row_major(&wt[block.clone()], k, c, c))
            });
            have_patches[l] = !fused;
            if fused {
                bias_relu(out, &params[conv.linear.bias_range()]);
            } else {
                let table = sized(&mut patches[l], b * p * k);
                im2col_batch(conv, input, b, table);
                conv.forward_relu(params, weights_t.map(|wt| &wt[block]), table, b, out);
            }
        }
        let flat = self.dense.in_dim;
        let CnnCache { acts, features, dense_xt, dense_zt, .. } = cache;
        let x = &acts[n - 1][..b * flat];
        let features = sized(features, b * self.out_dim());
        let dense = self.dense.affine();
        if let (Some(wt), true) = (dense_t, b <= SMALL_DIM) {
            // Row by row, each output the small-product loops' dot product (the same bits).
            for (xr, yr) in x.chunks_exact(flat).zip(features.chunks_exact_mut(self.out_dim())) {
                matvec_t(wt, xr, yr);
            }
        } else if direct_takes::<T>(flat, b) {
            dense.forward_linear_transposed(params, x, b, dense_xt, dense_zt, features);
        } else {
            dense.forward_linear(params, MatRef::row_major(x, b, flat, flat), features);
        }
        bias_relu(features, &params[self.dense.bias_range()]);
        Ok(())
    }

    /// Features of the last forward (B × out_dim, row-major).
    pub fn features<'a, T>(&self, cache: &'a CnnCache<T>) -> &'a [T] {
        &cache.features[..cache.batch * self.out_dim()]
    }

    /// Backprop of dL/d(features) (B × out_dim) through the trunk of the last forward, writing
    /// (not accumulating) the trunk's gradient into `grad`.
    pub fn backward<T: Float>(&self, params: &[T], cache: &mut CnnCache<T>, d_features: &[T], grad: &mut [T]) -> Result<(), NnError> {
        let b = cache.batch;
        let d_len = b * self.out_dim();
        if d_features.len() != d_len {
            return Err(NnError::ShapeMismatch { what: "CNN feature gradient length", expected: d_len, got: d_features.len() });
        }
        let n = self.convs.len();
        let CnnCache { frames: scaled, patches, have_patches, acts, features, d_acts, d_features: d_dense, d_patches, .. } = cache;
        d_acts.resize_with(n, Vec::new);
        let d = sized(d_dense, d_len);
        d.copy_from_slice(d_features);
        relu_backward(d, &features[..d_len]);
        let flat = self.dense.in_dim;
        let x = MatRef::row_major(&acts[n - 1][..b * flat], b, flat, flat);
        let dense = self.dense.affine();
        dense.backward_params(x, d, grad);
        dense.input_grad(params, d, b, sized(&mut d_acts[n - 1], b * flat));
        for l in (0..n).rev() {
            let conv = &self.convs[l];
            let (p, k, c) = (conv.positions(), conv.patch_len(), conv.output.channels);
            let rows = b * p;
            let (lower, upper) = d_acts.split_at_mut(l);
            let dl = &mut upper[0][..rows * c];
            relu_backward(dl, &acts[l][..rows * c]);
            let input = if l == 0 { &scaled[..b * self.input.len()] } else { &acts[l - 1][..b * conv.input.len()] };
            let images = conv_patches(conv, input, b);
            let affine = conv.linear.affine();
            let dlt = MatRef::row_major(&dl[..], rows, c, c).t();
            // dL/dW = dZᵀ·patches, the patches read in the images by the `direct` GEMM where
            // it takes the product, else from im2col's table (built now if the forward did not).
            if !have_patches[l] && conv_weight_grad(MatMut::row_major(&mut grad[affine.weights.clone()], c, k), dlt, &images) {
                column_sums(&dl[..], &mut grad[affine.biases.clone()]);
            } else {
                if !have_patches[l] {
                    im2col_batch(conv, input, b, sized(&mut patches[l], rows * k));
                    have_patches[l] = true;
                }
                let x = MatRef::row_major(&patches[l][..rows * k], rows, k, k);
                affine.backward_params(x, dl, grad);
            }
            if l > 0 {
                let dp = sized(d_patches, rows * k);
                affine.input_grad(params, dl, rows, dp);
                let len = conv.input.len();
                let below = sized(&mut lower[l - 1], b * len);
                below.iter_mut().for_each(|v| *v = T::ZERO);
                for i in 0..b {
                    conv.col2im_add(&dp[i * p * k..(i + 1) * p * k], &mut below[i * len..(i + 1) * len]);
                }
            }
        }
        Ok(())
    }
}

/// The convolution's patch matrix over `batch` images of `input` (HWC, one after another).
fn conv_patches<'a, T>(conv: &Conv2d, input: &'a [T], batch: usize) -> ConvPatches<'a, T> {
    let i = conv.input;
    ConvPatches { images: input, height: i.height, width: i.width, channels: i.channels, kernel: conv.kernel, stride: conv.stride, batch }
}

/// im2col of `batch` images of `input` into `table` (B·P × k·k·C_in).
fn im2col_batch<T: Float>(conv: &Conv2d, input: &[T], batch: usize, table: &mut [T]) {
    let (len, rows) = (conv.input.len(), conv.positions() * conv.patch_len());
    for i in 0..batch {
        conv.im2col(&input[i * len..(i + 1) * len], |v: T| v, &mut table[i * rows..(i + 1) * rows]);
    }
}
