//! Affine layer Y = X·Wᵀ + 1·bᵀ over a flat parameter vector (spec §2).
//!
//! W is out×in stored row-major at `offset` (each output unit's incoming weights contiguous,
//! which is also the column-major storage of Wᵀ, in×out), followed by b (out). Batched data is
//! row-major (one sample a row); the products go through `gemm.rs` on views, without copies.

use std::ops::Range;

use rand::Rng;

use super::float::Float;
use super::gemm::{matmul, MatMut, MatRef};
use super::init::normc;
use super::kernels::{column_sums, matvec_bias, transpose_into};

/// A linear layer whose parameters live in a shared flat vector.
#[derive(Debug, Clone, PartialEq)]
pub struct Linear {
    /// Input width.
    pub in_dim: usize,
    /// Output width.
    pub out_dim: usize,
    /// Start of this layer's parameters (W then b) in the flat vector.
    pub offset: usize,
}

/// Some consecutive output units of a [`Linear`] (all of them, or one option's block of a head):
/// where their weights and biases are, and the batched products over them.
#[derive(Debug, Clone, PartialEq)]
pub struct Affine {
    /// Input width.
    pub in_dim: usize,
    /// Number of output units.
    pub out_dim: usize,
    /// Their weights (out_dim·in_dim, row-major).
    pub weights: Range<usize>,
    /// Their biases (out_dim).
    pub biases: Range<usize>,
}

impl Linear {
    /// A layer at `offset` of the flat vector.
    pub fn new(in_dim: usize, out_dim: usize, offset: usize) -> Self {
        Self { in_dim, out_dim, offset }
    }

    /// Number of parameters (out·in weights + out biases).
    pub fn num_params(&self) -> usize {
        self.in_dim * self.out_dim + self.out_dim
    }

    /// Range of all parameters of the layer in the flat vector.
    pub fn range(&self) -> Range<usize> {
        self.offset..self.offset + self.num_params()
    }

    /// Range of the weights W.
    pub fn weight_range(&self) -> Range<usize> {
        self.offset..self.offset + self.in_dim * self.out_dim
    }

    /// Range of the biases b.
    pub fn bias_range(&self) -> Range<usize> {
        let s = self.offset + self.in_dim * self.out_dim;
        s..s + self.out_dim
    }

    /// All output units.
    pub fn affine(&self) -> Affine {
        self.units(0, self.out_dim)
    }

    /// Output units `first..first + n`.
    pub fn units(&self, first: usize, n: usize) -> Affine {
        let w = self.offset + first * self.in_dim;
        let b = self.bias_range().start + first;
        Affine { in_dim: self.in_dim, out_dim: n, weights: w..w + n * self.in_dim, biases: b..b + n }
    }

    /// normc-initialises W with norm `gain` per output unit and sets b = 0 (spec §2).
    pub fn init_normc(&self, params: &mut [f64], gain: f64, rng: &mut impl Rng) {
        normc(&mut params[self.weight_range()], self.in_dim, gain, rng);
        params[self.bias_range()].iter_mut().for_each(|b| *b = 0.0);
    }

    /// Single-sample forward y = W·x + b (y has out_dim values), allocation-free.
    pub fn forward_single<T: Float>(&self, params: &[T], x: &[T], y: &mut [T]) {
        matvec_bias(&params[self.weight_range()], &params[self.bias_range()], x, y);
    }
}

impl Affine {
    /// Wᵀ (in×out) as a view of the flat vector.
    fn weight_t<'a, T>(&self, params: &'a [T]) -> MatRef<'a, T> {
        MatRef::row_major(&params[self.weights.clone()], self.out_dim, self.in_dim, self.in_dim).t()
    }

    /// `z` (B×out, row-major) = x·Wᵀ, without the bias (the caller adds it, fused with tanh).
    pub fn forward_linear<T: Float>(&self, params: &[T], x: MatRef<'_, T>, z: &mut [T]) {
        self.forward_from(self.weight_t(params), x, z);
    }

    /// [`Affine::forward_linear`] from `wt`, this block's Wᵀ copied out row-major (in×out).
    pub fn forward_linear_t<T: Float>(&self, wt: &[T], x: MatRef<'_, T>, z: &mut [T]) {
        self.forward_from(MatRef::row_major(&wt[..self.in_dim * self.out_dim], self.in_dim, self.out_dim, self.out_dim), x, z);
    }

    /// `z` = x·`w_t`, for a view `w_t` of this block's Wᵀ.
    fn forward_from<T: Float>(&self, w_t: MatRef<'_, T>, x: MatRef<'_, T>, z: &mut [T]) {
        let b = x.rows;
        matmul(MatMut::row_major(&mut z[..b * self.out_dim], b, self.out_dim), x, w_t, false);
    }

    /// `z` (B×out, row-major) = x·Wᵀ for the `batch` rows of `x` (B×in, contiguous), computed as
    /// (W·xᵀ)ᵀ with W read where it is: the same sums in the same order, so the same bits as
    /// [`Affine::forward_linear`], through the buffers `xt` (in×B) and `zt` (out×B). For a wide
    /// layer (the CNN's dense 1536 → 512) whose Wᵀ copy would cost more than xᵀ and zᵀ.
    pub fn forward_linear_transposed<T: Float>(&self, params: &[T], x: &[T], batch: usize, xt: &mut Vec<T>, zt: &mut Vec<T>, z: &mut [T]) {
        let (i, o) = (self.in_dim, self.out_dim);
        xt.resize(i * batch, T::ZERO);
        zt.resize(o * batch, T::ZERO);
        transpose_into(&x[..batch * i], batch, i, xt);
        let w = MatRef::row_major(&params[self.weights.clone()], o, i, i);
        matmul(MatMut::row_major(&mut zt[..], o, batch), w, MatRef::row_major(&xt[..], i, batch, batch), false);
        transpose_into(&zt[..], o, batch, &mut z[..batch * o]);
    }

    /// `y` (B×out, row-major) = x·Wᵀ + b.
    pub fn forward<T: Float>(&self, params: &[T], x: MatRef<'_, T>, y: &mut [T]) {
        self.forward_linear(params, x, y);
        let bias = &params[self.biases.clone()];
        for row in y[..x.rows * self.out_dim].chunks_exact_mut(self.out_dim.max(1)) {
            row.iter_mut().zip(bias).for_each(|(v, b)| *v += *b);
        }
    }

    /// dL/dW = dyᵀ·x written (not accumulated) into `grad` at this block's weights, for dL/dY =
    /// `dy` (B×out, row-major) and input `x`.
    pub fn weight_grad<T: Float>(&self, x: MatRef<'_, T>, dy: &[T], grad: &mut [T]) {
        let b = x.rows;
        let dyt = MatRef::row_major(&dy[..b * self.out_dim], b, self.out_dim, self.out_dim).t();
        matmul(MatMut::row_major(&mut grad[self.weights.clone()], self.out_dim, self.in_dim), dyt, x, false);
    }

    /// The weight gradient ([`Affine::weight_grad`]) and the bias gradient (column sums of `dy`).
    pub fn backward_params<T: Float>(&self, x: MatRef<'_, T>, dy: &[T], grad: &mut [T]) {
        self.weight_grad(x, dy, grad);
        column_sums(&dy[..x.rows * self.out_dim], &mut grad[self.biases.clone()]);
    }

    /// `dx` (B×in, row-major) = dy·W: dL/dX for dL/dY = `dy` (B×out).
    pub fn input_grad<T: Float>(&self, params: &[T], dy: &[T], batch: usize, dx: &mut [T]) {
        self.input_grad_into(params, dy, batch, dx, false);
    }

    /// [`Affine::input_grad`], added to `dx` when `accumulate`.
    pub fn input_grad_into<T: Float>(&self, params: &[T], dy: &[T], batch: usize, dx: &mut [T], accumulate: bool) {
        let w = MatRef::row_major(&params[self.weights.clone()], self.out_dim, self.in_dim, self.in_dim);
        let dyv = MatRef::row_major(&dy[..batch * self.out_dim], batch, self.out_dim, self.out_dim);
        matmul(MatMut::row_major(&mut dx[..batch * self.in_dim], batch, self.in_dim), dyv, w, accumulate);
    }
}
