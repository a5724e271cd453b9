//! Matrix products of the batched network passes, C = A·B or C += A·B on strided views, with
//! three interchangeable backends compared inside the real update (`scripts/bench-gemm`):
//! - `direct` (the default): the AVX-512 or AVX2+FMA kernel of `direct.rs` for the f32 products
//!   it takes (C with a multiple of 16 columns: the MLP layers' and the CNN's forwards from Wᵀ
//!   copies, weight and input gradients), matrixmultiply for the rest. It gives the same bits
//!   as `matrixmultiply`.
//! - `matrixmultiply` (through nalgebra's safe `gemm`, which packs and runs its AVX-512/AVX2
//!   kernels once every dimension exceeds 5, and small loops otherwise);
//! - `faer` (its `matmul` with `Par::Seq`), compiled in with the cargo feature `faer`.
//!
//! Every view the network uses has one unit stride (row-major activations, the transposed
//! weight blocks of the flat parameter vector, the per-sample rows of the training table), so
//! every backend takes them without copies. The backend is process-wide ([`set_backend`]),
//! read on every product; faer changes results in the last bits only (other summation orders).

#[cfg(target_arch = "x86_64")]
mod direct;
/// Elsewhere than x86-64 the direct kernel takes nothing (every product goes to matrixmultiply).
#[cfg(not(target_arch = "x86_64"))]
mod direct {
    use super::{ConvPatches, MatMut, MatRef};
    pub(super) fn takes(_k: usize, _n: usize) -> bool {
        false
    }
    pub(super) fn try_gemm(_c: &mut MatMut<'_, f32>, _a: &MatRef<'_, f32>, _b: &MatRef<'_, f32>, _accumulate: bool) -> bool {
        false
    }
    pub(super) fn try_transpose(_src: &[f32], _rows: usize, _cols: usize, _dst: &mut [f32]) -> bool {
        false
    }
    pub(super) fn try_conv_forward(_c: &mut MatMut<'_, f32>, _p: &ConvPatches<'_, f32>, _b: &MatRef<'_, f32>) -> bool {
        false
    }
    pub(super) fn try_conv_weight_grad(_c: &mut MatMut<'_, f32>, _a: &MatRef<'_, f32>, _p: &ConvPatches<'_, f32>) -> bool {
        false
    }
}

use std::sync::atomic::{AtomicBool, AtomicU8, Ordering};

use nalgebra::{Dyn, MatrixView, MatrixViewMut};

use super::float::Float;

/// A read-only strided matrix: element (i, j) is `data[i·rs + j·cs]`.
#[derive(Debug, Clone, Copy)]
pub struct MatRef<'a, T> {
    /// Backing slice (starts at element (0, 0)).
    pub data: &'a [T],
    /// Number of rows.
    pub rows: usize,
    /// Number of columns.
    pub cols: usize,
    /// Distance between rows.
    pub rs: usize,
    /// Distance between columns.
    pub cs: usize,
}

/// A mutable strided matrix: element (i, j) is `data[i·rs + j·cs]`.
#[derive(Debug)]
pub struct MatMut<'a, T> {
    /// Backing slice (starts at element (0, 0)).
    pub data: &'a mut [T],
    /// Number of rows.
    pub rows: usize,
    /// Number of columns.
    pub cols: usize,
    /// Distance between rows.
    pub rs: usize,
    /// Distance between columns.
    pub cs: usize,
}

impl<'a, T> MatRef<'a, T> {
    /// Row-major rows×cols with row stride `rs` (≥ cols).
    pub fn row_major(data: &'a [T], rows: usize, cols: usize, rs: usize) -> Self {
        Self { data, rows, cols, rs, cs: 1 }
    }

    /// The transpose (a view, no copy).
    pub fn t(self) -> Self {
        Self { data: self.data, rows: self.cols, cols: self.rows, rs: self.cs, cs: self.rs }
    }

    /// Length of the slice the view needs.
    fn span(&self) -> usize {
        if self.rows == 0 || self.cols == 0 {
            0
        } else {
            (self.rows - 1) * self.rs + (self.cols - 1) * self.cs + 1
        }
    }
}

/// A batch of HWC images (one after another) read as the im2col patch matrix of a VALID
/// convolution: row b·P + oy·out_w + ox is the patch of output position (oy, ox) of image b,
/// its k·k·C values ordered (ky, kx, c), i.e. k runs of k·C contiguous image values.
#[derive(Debug, Clone, Copy)]
pub struct ConvPatches<'a, T> {
    /// The images (`batch` × height × width × channels values at least).
    pub images: &'a [T],
    /// Image rows.
    pub height: usize,
    /// Image columns.
    pub width: usize,
    /// Image channels.
    pub channels: usize,
    /// Kernel size k.
    pub kernel: usize,
    /// Stride.
    pub stride: usize,
    /// Images.
    pub batch: usize,
}

impl<T: Copy> ConvPatches<'_, T> {
    /// Output rows.
    pub fn out_h(&self) -> usize {
        (self.height - self.kernel) / self.stride + 1
    }
    /// Output columns.
    pub fn out_w(&self) -> usize {
        (self.width - self.kernel) / self.stride + 1
    }
    /// Patches per image.
    pub fn positions(&self) -> usize {
        self.out_h() * self.out_w()
    }
    /// Rows of the patch matrix (every image's patches).
    pub fn rows(&self) -> usize {
        self.batch * self.positions()
    }
    /// Columns of the patch matrix (k·k·C).
    pub fn cols(&self) -> usize {
        self.kernel * self.run()
    }
    /// Values of one contiguous run of a patch (k·C).
    pub fn run(&self) -> usize {
        self.kernel * self.channels
    }
    /// Values of one image row.
    pub fn in_row(&self) -> usize {
        self.width * self.channels
    }
    /// Where row `row`'s first run starts in `images`.
    pub fn base(&self, row: usize) -> usize {
        let p = self.positions();
        let (b, q) = (row / p, row % p);
        let (oy, ox) = (q / self.out_w(), q % self.out_w());
        b * self.height * self.in_row() + oy * self.stride * self.in_row() + ox * self.stride * self.channels
    }
    /// The patch matrix written out (rows × cols, row-major): the table that im2col builds.
    pub fn to_table(&self) -> Vec<T> {
        let mut out = Vec::with_capacity(self.rows() * self.cols());
        for r in 0..self.rows() {
            let b = self.base(r);
            for ky in 0..self.kernel {
                out.extend_from_slice(&self.images[b + ky * self.in_row()..b + ky * self.in_row() + self.run()]);
            }
        }
        out
    }

    /// True if the geometry is valid and `images` holds every image.
    pub fn fits(&self) -> bool {
        self.kernel > 0
            && self.stride > 0
            && self.channels > 0
            && self.kernel <= self.height
            && self.kernel <= self.width
            && self.images.len() >= self.batch * self.height * self.in_row()
    }
}

impl<'a, T> MatMut<'a, T> {
    /// Row-major rows×cols, contiguous.
    pub fn row_major(data: &'a mut [T], rows: usize, cols: usize) -> Self {
        Self { data, rows, cols, rs: cols, cs: 1 }
    }
}

/// A GEMM implementation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Backend {
    /// The `direct.rs` kernel (AVX-512 or AVX2+FMA) where it applies, matrixmultiply elsewhere (default).
    Direct,
    /// `matrixmultiply` through nalgebra.
    Matrixmultiply,
    /// `faer` (cargo feature `faer`).
    Faer,
}

impl Backend {
    /// Every backend.
    pub const ALL: [Backend; 3] = [Backend::Direct, Backend::Matrixmultiply, Backend::Faer];

    /// Name (`direct`, `matrixmultiply`, `faer`).
    pub fn as_str(self) -> &'static str {
        match self {
            Backend::Direct => "direct",
            Backend::Matrixmultiply => "matrixmultiply",
            Backend::Faer => "faer",
        }
    }

    /// True if this build has the backend.
    pub fn available(self) -> bool {
        self != Backend::Faer || cfg!(feature = "faer")
    }
}

/// A GEMM backend that is unknown or not compiled in.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum BackendError {
    /// Not a backend name.
    #[error("unknown GEMM backend {0:?} (valid: direct, matrixmultiply, faer)")]
    Unknown(String),
    /// faer requested in a build without it.
    #[error("this build has no faer backend: build with `cargo build --release --features faer`")]
    NotCompiled,
}

impl std::str::FromStr for Backend {
    type Err = BackendError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Self::ALL.into_iter().find(|b| b.as_str() == s).ok_or_else(|| BackendError::Unknown(s.to_string()))
    }
}

static BACKEND: AtomicU8 = AtomicU8::new(0);

/// Selects the backend for the whole process (benchmarks); an error if it is not compiled in.
pub fn set_backend(b: Backend) -> Result<(), BackendError> {
    if !b.available() {
        return Err(BackendError::NotCompiled);
    }
    BACKEND.store(b as u8, Ordering::Relaxed);
    Ok(())
}

static PATCH_TABLES: AtomicBool = AtomicBool::new(false);

/// Makes [`conv_forward`] and [`conv_weight_grad`] refuse every product (process-wide), so that
/// the CNN builds im2col's patch tables as it did before the `direct` kernel read the patches
/// in the images: the bench's "before" rows. The same bits either way.
pub fn set_patch_tables(tables: bool) {
    PATCH_TABLES.store(tables, Ordering::Relaxed);
}

/// The backend in use.
pub fn backend() -> Backend {
    let b = BACKEND.load(Ordering::Relaxed);
    Backend::ALL.into_iter().find(|x| *x as u8 == b).unwrap_or(Backend::Direct)
}

/// The scalar types the faer backend accepts (all f32/f64; no bound without the feature).
#[cfg(feature = "faer")]
pub trait GemmScalar: faer::traits::ComplexField {}
/// The scalar types the faer backend accepts (all f32/f64; no bound without the feature).
#[cfg(not(feature = "faer"))]
pub trait GemmScalar {}
impl GemmScalar for f32 {}
impl GemmScalar for f64 {}

/// The `direct` kernel's entry points by scalar type: f32 has them, f64 always falls back.
pub trait DirectScalar: Sized {
    /// C (+)= A·B by the direct kernel; false (C untouched) if it does not take these views.
    fn direct(_c: &mut MatMut<'_, Self>, _a: &MatRef<'_, Self>, _b: &MatRef<'_, Self>, _accumulate: bool) -> bool {
        false
    }
    /// True if the direct kernel takes row-major products of depth `k` with `n` columns here.
    fn direct_takes(_k: usize, _n: usize) -> bool {
        false
    }
    /// `dst` = the transpose of `src` (rows×cols) by AVX-512 blocks; false (untouched) if the
    /// type or CPU has none.
    fn transpose_fast(_src: &[Self], _rows: usize, _cols: usize, _dst: &mut [Self]) -> bool {
        false
    }
    /// C = P·B (P the patch matrix of `p`) by the direct kernel; false (C untouched) if not taken.
    fn direct_conv_forward(_c: &mut MatMut<'_, Self>, _p: &ConvPatches<'_, Self>, _b: &MatRef<'_, Self>) -> bool {
        false
    }
    /// C = A·P (P the patch matrix of `p`) by the direct kernel; false (C untouched) if not taken.
    fn direct_conv_weight_grad(_c: &mut MatMut<'_, Self>, _a: &MatRef<'_, Self>, _p: &ConvPatches<'_, Self>) -> bool {
        false
    }
}
impl DirectScalar for f32 {
    fn direct(c: &mut MatMut<'_, f32>, a: &MatRef<'_, f32>, b: &MatRef<'_, f32>, accumulate: bool) -> bool {
        direct::try_gemm(c, a, b, accumulate)
    }
    fn direct_takes(k: usize, n: usize) -> bool {
        direct::takes(k, n)
    }
    fn transpose_fast(src: &[f32], rows: usize, cols: usize, dst: &mut [f32]) -> bool {
        direct::try_transpose(src, rows, cols, dst)
    }
    fn direct_conv_forward(c: &mut MatMut<'_, f32>, p: &ConvPatches<'_, f32>, b: &MatRef<'_, f32>) -> bool {
        direct::try_conv_forward(c, p, b)
    }
    fn direct_conv_weight_grad(c: &mut MatMut<'_, f32>, a: &MatRef<'_, f32>, p: &ConvPatches<'_, f32>) -> bool {
        direct::try_conv_weight_grad(c, a, p)
    }
}
impl DirectScalar for f64 {}

/// True if products with depth `k` and `n` columns (C and B row-major) go to the `direct`
/// kernel here: scalar type f32, backend `direct`, a CPU with AVX-512 or AVX2+FMA, shapes it takes.
pub fn direct_takes<T: Float>(k: usize, n: usize) -> bool {
    backend() == Backend::Direct && T::direct_takes(k, n)
}

/// C (B·P × n) = P·B for the patch matrix P of `p` (B·P × k·k·C, read in the images, never
/// built) and B (k·k·C × n, row-major: a convolution's Wᵀ copy), if the backend is `direct` and
/// its kernel takes the product, which it then computes with the bits of [`matmul`] on P's
/// table; false (C untouched) otherwise, and the caller builds the table. Never for a product
/// that [`matmul`] would give to its small loops.
pub fn conv_forward<T: Float>(c: MatMut<'_, T>, p: &ConvPatches<'_, T>, b: MatRef<'_, T>) -> bool {
    let mut c = c;
    backend() == Backend::Direct
        && !PATCH_TABLES.load(Ordering::Relaxed)
        && p.fits()
        && c.rows == p.rows()
        && b.rows == p.cols()
        && c.cols == b.cols
        && b.span() <= b.data.len()
        && c.rows.min(c.cols).min(b.rows) > SMALL_DIM
        && T::direct_conv_forward(&mut c, p, &b)
}

/// C (m × k·k·C) = A·P for A (m × B·P: dZᵀ as a transposed view) and the patch matrix P of `p`
/// (a convolution's weight gradient), if the backend is `direct` and its kernel takes the
/// product, with the bits of [`matmul`] on P's table; false (C untouched) otherwise. Never for
/// a product that [`matmul`] would give to its small loops.
pub fn conv_weight_grad<T: Float>(c: MatMut<'_, T>, a: MatRef<'_, T>, p: &ConvPatches<'_, T>) -> bool {
    let mut c = c;
    backend() == Backend::Direct
        && !PATCH_TABLES.load(Ordering::Relaxed)
        && p.fits()
        && a.cols == p.rows()
        && c.rows == a.rows
        && c.cols == p.cols()
        && a.span() <= a.data.len()
        && c.rows.min(c.cols).min(a.cols) > SMALL_DIM
        && T::direct_conv_weight_grad(&mut c, &a, p)
}

/// C (m×n) = A (m×k)·B (k×n), or C += A·B when `accumulate`. Panics on inconsistent shapes or
/// views outside their slices (programming errors: the network builds every view itself).
pub fn matmul<T: Float>(c: MatMut<'_, T>, a: MatRef<'_, T>, b: MatRef<'_, T>, accumulate: bool) {
    matmul_with(backend(), c, a, b, accumulate)
}

/// [`matmul`] with the given backend instead of the process-wide one (tests and comparisons);
/// a backend that is not compiled in panics.
pub fn matmul_with<T: Float>(backend: Backend, c: MatMut<'_, T>, a: MatRef<'_, T>, b: MatRef<'_, T>, accumulate: bool) {
    assert!(
        a.rows == c.rows && b.cols == c.cols && a.cols == b.rows,
        "matmul shapes: ({}×{})·({}×{}) into {}×{}",
        a.rows,
        a.cols,
        b.rows,
        b.cols,
        c.rows,
        c.cols
    );
    assert!(a.span() <= a.data.len() && b.span() <= b.data.len(), "matmul: view outside its slice");
    if c.rows == 0 || c.cols == 0 {
        return;
    }
    if a.cols == 0 {
        if !accumulate {
            fill(c, T::ZERO);
        }
        return;
    }
    if c.rows.min(c.cols).min(a.cols) <= SMALL_DIM {
        // Head-sized products (K, one option's unit, Hopper's 3 actions): plain loops.
        return small_gemm(c, a, b, accumulate);
    }
    match backend {
        Backend::Direct => {
            let mut c = c;
            if !T::direct(&mut c, &a, &b, accumulate) {
                nalgebra_gemm(c, a, b, accumulate)
            }
        }
        Backend::Matrixmultiply => nalgebra_gemm(c, a, b, accumulate),
        #[cfg(feature = "faer")]
        Backend::Faer => faer_gemm(c, a, b, accumulate),
        #[cfg(not(feature = "faer"))]
        Backend::Faer => panic!("this build has no faer backend (cargo feature `faer`)"),
    }
}

/// Products with a dimension up to this use [`small_gemm`] (nalgebra's own limit for calling
/// matrixmultiply is 5 as well).
pub const SMALL_DIM: usize = 5;

/// C = A·B or C += A·B by loops, in the form the strides allow: dot products of contiguous
/// rows of A and columns of B (a head's forward), or row updates C_i += a_il·B_l over contiguous
/// rows of B and C (weight and input gradients of a head); a plain triple loop otherwise.
fn small_gemm<T: Float>(c: MatMut<'_, T>, a: MatRef<'_, T>, b: MatRef<'_, T>, accumulate: bool) {
    pulp::Arch::new().dispatch(SmallGemm { c, a, b, accumulate });
}

struct SmallGemm<'a, T> {
    c: MatMut<'a, T>,
    a: MatRef<'a, T>,
    b: MatRef<'a, T>,
    accumulate: bool,
}

impl<T: Float> pulp::WithSimd for SmallGemm<'_, T> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) {
        let Self { c, a, b, accumulate } = self;
        let (m, n, k) = (c.rows, c.cols, a.cols);
        let set = |dst: &mut T, v: T| *dst = if accumulate { *dst + v } else { v };
        if a.cs == 1 && b.rs == 1 {
            for i in 0..m {
                let ar = &a.data[i * a.rs..i * a.rs + k];
                for j in 0..n {
                    let bc = &b.data[j * b.cs..j * b.cs + k];
                    let v = super::kernels::dot(ar, bc);
                    set(&mut c.data[i * c.rs + j * c.cs], v);
                }
            }
        } else if b.cs == 1 && c.cs == 1 {
            for i in 0..m {
                let cr = &mut c.data[i * c.rs..i * c.rs + n];
                if !accumulate {
                    cr.iter_mut().for_each(|v| *v = T::ZERO);
                }
                for l in 0..k {
                    let x = a.data[i * a.rs + l * a.cs];
                    let br = &b.data[l * b.rs..l * b.rs + n];
                    for (cv, bv) in cr.iter_mut().zip(br) {
                        *cv += x * *bv;
                    }
                }
            }
        } else {
            for i in 0..m {
                for j in 0..n {
                    let mut acc = T::ZERO;
                    for l in 0..k {
                        acc += a.data[i * a.rs + l * a.cs] * b.data[l * b.rs + j * b.cs];
                    }
                    set(&mut c.data[i * c.rs + j * c.cs], acc);
                }
            }
        }
    }
}

fn fill<T: Copy>(c: MatMut<'_, T>, v: T) {
    for i in 0..c.rows {
        for j in 0..c.cols {
            c.data[i * c.rs + j * c.cs] = v;
        }
    }
}

fn nalgebra_gemm<T: Float>(c: MatMut<'_, T>, a: MatRef<'_, T>, b: MatRef<'_, T>, accumulate: bool) {
    let av = MatrixView::<T, Dyn, Dyn, Dyn, Dyn>::from_slice_with_strides_generic(a.data, Dyn(a.rows), Dyn(a.cols), Dyn(a.rs), Dyn(a.cs));
    let bv = MatrixView::<T, Dyn, Dyn, Dyn, Dyn>::from_slice_with_strides_generic(b.data, Dyn(b.rows), Dyn(b.cols), Dyn(b.rs), Dyn(b.cs));
    let mut cv =
        MatrixViewMut::<T, Dyn, Dyn, Dyn, Dyn>::from_slice_with_strides_generic(c.data, Dyn(c.rows), Dyn(c.cols), Dyn(c.rs), Dyn(c.cs));
    let beta = if accumulate { T::ONE } else { T::ZERO };
    cv.gemm(T::ONE, &av, &bv, beta);
}

#[cfg(feature = "faer")]
fn faer_gemm<T: Float>(c: MatMut<'_, T>, a: MatRef<'_, T>, b: MatRef<'_, T>, accumulate: bool) {
    fn view<'a, T>(m: MatRef<'a, T>) -> faer::MatRef<'a, T> {
        if m.cs == 1 {
            faer::MatRef::from_row_major_slice_with_stride(&m.data[..m.span()], m.rows, m.cols, m.rs)
        } else {
            assert_eq!(m.rs, 1, "faer views need one unit stride");
            faer::MatRef::from_column_major_slice_with_stride(&m.data[..m.span()], m.rows, m.cols, m.cs)
        }
    }
    // faer 0.24.4 writes past the end of a row-major destination for some shapes (found by
    // tests/nn_kernels.rs under valgrind), so a row-major C = A·B is computed as the
    // column-major Cᵀ = Bᵀ·Aᵀ.
    let (c, a, b) = if c.cs == 1 && c.rs != 1 {
        (MatMut { data: c.data, rows: c.cols, cols: c.rows, rs: 1, cs: c.rs }, b.t(), a.t())
    } else {
        (c, a, b)
    };
    assert_eq!(c.rs, 1, "faer destinations are column-major here");
    let span = if c.rows == 0 || c.cols == 0 { 0 } else { (c.cols - 1) * c.cs + c.rows };
    let cv = faer::MatMut::from_column_major_slice_with_stride_mut(&mut c.data[..span], c.rows, c.cols, c.cs);
    let accum = if accumulate { faer::Accum::Add } else { faer::Accum::Replace };
    faer::linalg::matmul::matmul(cv, accum, view(a), view(b), T::ONE, faer::Par::Seq);
}
