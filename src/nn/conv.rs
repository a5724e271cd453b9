//! 2-D convolution (VALID padding) as im2col + GEMM, on images stored height × width ×
//! channels (HWC, row 0 at the top) one after another. The filters are a [`Linear`] layer over
//! the im2col patches (in = k·k·C_in, out = C_out): one GEMM of all patches of a batch per
//! layer forward, and one each for the weight and the input gradient backward (col2im
//! scatter-adds the patch gradients back onto the image).
//!
//! A patch's values are ordered (ky, kx, c), so each of its k rows is k·C contiguous values
//! of the image; the output of image b is its P = out_h·out_w positions × C_out, again HWC.

use std::ops::Range;

use rand::Rng;

use super::float::Float;
use super::gemm::MatRef;
use super::linear::Linear;

/// Sizes of an HWC image.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct ImageShape {
    /// Rows.
    pub height: usize,
    /// Columns.
    pub width: usize,
    /// Channels.
    pub channels: usize,
}

impl ImageShape {
    /// Values of one image (height × width × channels).
    pub fn len(&self) -> usize {
        self.height * self.width * self.channels
    }

    /// True if the image has no values.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// A convolution layer: `filters` output channels of size `kernel` × `kernel`, stride `stride`,
/// no padding; its parameters (the filters row-major, each C_out's k·k·C_in weights
/// contiguous, then the biases) live in a shared flat vector.
#[derive(Debug, Clone, PartialEq)]
pub struct Conv2d {
    /// Input image.
    pub input: ImageShape,
    /// Output image (out_h = (H − k)/s + 1, out_w likewise, C_out channels).
    pub output: ImageShape,
    /// Kernel size k.
    pub kernel: usize,
    /// Stride s.
    pub stride: usize,
    /// The filters as a linear layer over patches.
    pub linear: Linear,
}

impl Conv2d {
    /// The layer on `input`, or `None` if the kernel does not fit (or a size is 0).
    pub fn new(input: ImageShape, filters: usize, kernel: usize, stride: usize, offset: usize) -> Option<Conv2d> {
        if kernel == 0 || stride == 0 || filters == 0 || input.channels == 0 || input.height < kernel || input.width < kernel {
            return None;
        }
        let output =
            ImageShape { height: (input.height - kernel) / stride + 1, width: (input.width - kernel) / stride + 1, channels: filters };
        let linear = Linear::new(kernel * kernel * input.channels, filters, offset);
        Some(Conv2d { input, output, kernel, stride, linear })
    }

    /// Output positions P per image.
    pub fn positions(&self) -> usize {
        self.output.height * self.output.width
    }

    /// Values of one patch (k·k·C_in).
    pub fn patch_len(&self) -> usize {
        self.linear.in_dim
    }

    /// Range of the layer's parameters.
    pub fn range(&self) -> Range<usize> {
        self.linear.range()
    }

    /// FLOPs of one image's forward (2 per multiply-add).
    pub fn forward_flops(&self) -> usize {
        2 * self.positions() * self.patch_len() * self.output.channels
    }

    /// Init of TensorFlow-era baselines' `conv2d` (the original code's): weights uniform in
    /// ±√(6 / (fan_in + fan_out)), fan_in = k·k·C_in, fan_out = k·k·C_out; biases 0.
    pub fn init_glorot(&self, params: &mut [f64], rng: &mut impl Rng) {
        let k2 = self.kernel * self.kernel;
        let bound = (6.0 / ((k2 * self.input.channels + k2 * self.output.channels) as f64)).sqrt();
        for w in &mut params[self.linear.weight_range()] {
            *w = rng.gen_range(-bound..bound);
        }
        params[self.linear.bias_range()].iter_mut().for_each(|b| *b = 0.0);
    }

    /// Writes the P × k·k·C_in patches of one image (`image`, HWC, converted by `to_t`) into
    /// `patches` (row-major, one patch a row).
    pub fn im2col<S: Copy, T: Float>(&self, image: &[S], to_t: impl Fn(S) -> T, patches: &mut [T]) {
        let (k, s, c) = (self.kernel, self.stride, self.input.channels);
        let (row_len, in_row) = (k * c, self.input.width * c);
        let mut out = patches.chunks_exact_mut(self.patch_len());
        for oy in 0..self.output.height {
            for ox in 0..self.output.width {
                let patch = out.next().expect("patches sized by the caller");
                for ky in 0..k {
                    let start = (oy * s + ky) * in_row + ox * s * c;
                    let src = &image[start..start + row_len];
                    for (d, v) in patch[ky * row_len..(ky + 1) * row_len].iter_mut().zip(src) {
                        *d = to_t(*v);
                    }
                }
            }
        }
    }

    /// Adds the patch gradients of one image (P × k·k·C_in) onto its image gradient (HWC).
    pub fn col2im_add<T: Float>(&self, d_patches: &[T], d_image: &mut [T]) {
        let (k, s, c) = (self.kernel, self.stride, self.input.channels);
        let (row_len, in_row) = (k * c, self.input.width * c);
        let mut rows = d_patches.chunks_exact(self.patch_len());
        for oy in 0..self.output.height {
            for ox in 0..self.output.width {
                let patch = rows.next().expect("patch gradients sized by the caller");
                for ky in 0..k {
                    let start = (oy * s + ky) * in_row + ox * s * c;
                    for (d, v) in d_image[start..start + row_len].iter_mut().zip(&patch[ky * row_len..(ky + 1) * row_len]) {
                        *d += *v;
                    }
                }
            }
        }
    }

    /// Forward of `batch` images' patches (B·P rows): `out` (B·P × C_out) = ReLU(patches·Wᵀ + b),
    /// reading Wᵀ from `weights_t` (this layer's, in×out row-major: the `direct` GEMM's operand)
    /// when given, else from the parameters in place; the same bits either way.
    pub fn forward_relu<T: Float>(&self, params: &[T], weights_t: Option<&[T]>, patches: &[T], batch: usize, out: &mut [T]) {
        let rows = batch * self.positions();
        let x = MatRef::row_major(&patches[..rows * self.patch_len()], rows, self.patch_len(), self.patch_len());
        let (affine, out) = (self.linear.affine(), &mut out[..rows * self.output.channels]);
        match weights_t {
            Some(wt) => affine.forward_linear_t(wt, x, out),
            None => affine.forward_linear(params, x, out),
        }
        bias_relu(out, &params[self.linear.bias_range()]);
    }
}

/// Each row of `x` ← max(0, row + `bias`) (the bias added, then ReLU: a negative sum becomes 0; −0 and NaN stay).
pub fn bias_relu<T: Float>(x: &mut [T], bias: &[T]) {
    for row in x.chunks_exact_mut(bias.len().max(1)) {
        for (v, b) in row.iter_mut().zip(bias) {
            let s = *v + *b;
            *v = if s < T::ZERO { T::ZERO } else { s };
        }
    }
}

/// dL/dz = dL/dy where the ReLU output y > 0, else 0 (in place on `d`).
pub fn relu_backward<T: Float>(d: &mut [T], y: &[T]) {
    for (g, v) in d.iter_mut().zip(y) {
        if *v <= T::ZERO {
            *g = T::ZERO;
        }
    }
}
