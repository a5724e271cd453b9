//! Affine layer Y = X·Wᵀ + 1·bᵀ over a flat parameter vector (spec §2).
//!
//! W is out×in stored row-major at `offset` (each output unit's incoming weights contiguous,
//! which is also the column-major storage of Wᵀ, in×out), followed by b (out).

use std::ops::Range;

use nalgebra::{DMatrix, DMatrixView, DMatrixViewMut, DVector, Dyn};
use rand::Rng;

use super::init::normc;
use super::kernels::{matvec_bias, sum};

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

impl Linear {
    /// A layer at `offset` of the flat vector.
    pub fn new(in_dim: usize, out_dim: usize, offset: usize) -> Self {
        Self {
            in_dim,
            out_dim,
            offset,
        }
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

    /// Wᵀ (in×out) as a view into the flat vector.
    pub fn weight_t<'a>(&self, params: &'a [f64]) -> DMatrixView<'a, f64> {
        DMatrixView::from_slice(&params[self.weight_range()], self.in_dim, self.out_dim)
    }

    /// normc-initialises W with norm `gain` per output unit and sets b = 0 (spec §2).
    pub fn init_normc(&self, params: &mut [f64], gain: f64, rng: &mut impl Rng) {
        normc(&mut params[self.weight_range()], self.in_dim, gain, rng);
        params[self.bias_range()].iter_mut().for_each(|b| *b = 0.0);
    }

    /// Batched forward: `y` (resized to B×out) = x (B×in)·Wᵀ + b.
    pub fn forward(&self, params: &[f64], x: &DMatrix<f64>, y: &mut DMatrix<f64>) {
        ensure_shape(y, x.nrows(), self.out_dim);
        y.gemm(1.0, x, &self.weight_t(params), 0.0);
        let bias = &params[self.bias_range()];
        let rows = x.nrows();
        for (col, b) in y.as_mut_slice().chunks_exact_mut(rows.max(1)).zip(bias) {
            col.iter_mut().for_each(|v| *v += b);
        }
    }

    /// Single-sample forward: `y` (resized to out) = W·x + b, allocation-free once sized.
    pub fn forward_single(&self, params: &[f64], x: &DVector<f64>, y: &mut DVector<f64>) {
        if y.len() != self.out_dim {
            *y = DVector::zeros(self.out_dim);
        }
        matvec_bias(
            &params[self.weight_range()],
            &params[self.bias_range()],
            x.as_slice(),
            y.as_mut_slice(),
        );
    }

    /// Batched backward for dL/dY = `dy` (B×out): accumulates dL/dW and dL/db into `grad`
    /// (flat layout) and, when `dx` is given, writes dL/dX = dy·W (B×in) into it.
    pub fn backward(
        &self,
        params: &[f64],
        x: &DMatrix<f64>,
        dy: &DMatrix<f64>,
        grad: &mut [f64],
        dx: Option<&mut DMatrix<f64>>,
    ) {
        let b = x.nrows();
        // Products with every dimension above nalgebra's small-size threshold go to its
        // matrixmultiply path; transposes are strided views, not copies.
        let big = b > SMALL_DIM && self.in_dim > SMALL_DIM && self.out_dim > SMALL_DIM;
        // dWᵀ (in×out) += Xᵀ·dY.
        {
            let mut gw = DMatrixViewMut::from_slice(
                &mut grad[self.weight_range()],
                self.in_dim,
                self.out_dim,
            );
            if big {
                gw.gemm(1.0, &transposed(x), dy, 1.0);
            } else {
                gw.gemm_tr(1.0, x, dy, 1.0);
            }
        }
        let gb = &mut grad[self.bias_range()];
        for (g, col) in gb.iter_mut().zip(dy.as_slice().chunks_exact(b.max(1))) {
            *g += sum(col);
        }
        if let Some(dx) = dx {
            ensure_shape(dx, b, self.in_dim);
            // W (out×in) is the row-major block: a view with row stride `in`.
            let w = DMatrixView::from_slice_with_strides(
                &params[self.weight_range()],
                self.out_dim,
                self.in_dim,
                self.in_dim,
                1,
            );
            dx.gemm(1.0, dy, &w, 0.0);
        }
    }
}

/// nalgebra uses matrixmultiply only when every dimension exceeds this (its `SMALL_DIM`).
const SMALL_DIM: usize = 5;

/// Xᵀ of a column-major matrix as a strided view (no copy).
fn transposed(x: &DMatrix<f64>) -> DMatrixView<'_, f64, Dyn, Dyn> {
    let (r, c) = x.shape();
    DMatrixView::from_slice_with_strides(x.as_slice(), c, r, r, 1)
}

/// Resizes `m` to rows×cols (reallocating only when the shape changes).
pub(crate) fn ensure_shape(m: &mut DMatrix<f64>, rows: usize, cols: usize) {
    if m.shape() != (rows, cols) {
        *m = DMatrix::zeros(rows, cols);
    }
}
