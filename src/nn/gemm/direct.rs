//! The `direct` products: C (+)= A·B in f32 on AVX-512 without packing, for the shapes of the
//! 64-unit MLP layers (the forward x·Wᵀ from a row-major copy of Wᵀ, the weight gradients dZᵀ·X
//! or Xᵀ·dZ, the input gradients dZ·W): C and B row-major with n = 16, 32, 48 or 64 columns, A
//! with one unit stride (row- or column-major), k ≤ 256; and the 16×16-block transpose that
//! makes those copies.
//!
//! matrixmultiply copies ("packs") A and B into panels on every call; at 32–64 rows that copy
//! is a sixth of the update (`scripts/profile-update`). Here a micro-kernel holds a 4×n block of
//! C in registers (up to 16 vectors of 16 f32) and, for l = 0 … k−1, loads B's row l where it is,
//! broadcasts A[i][l] of its 4 rows and adds their products with FMA.
//!
//! Each element of C is Σ_l A[i][l]·B[l][j] accumulated from zero in the order l = 0, 1, … with
//! one FMA per term, then added to C's old value when accumulating: exactly what
//! matrixmultiply's AVX-512 kernel computes for k ≤ its block depth of 256 (its epilogue is
//! C ← 1·AB + 1·C), so the two give the same bits (`tests/nn_kernels.rs` checks it) and
//! choosing this backend changes no result.

use pulp::x86::V4;
use pulp::{Simd, WithSimd};

use super::{MatMut, MatRef};

/// Rows of C in a micro-kernel's block.
const MR: usize = 4;

/// Lanes of an AVX-512 f32 vector.
const LANES: usize = 16;

/// matrixmultiply's block depth for f32 (`S_KC`): beyond it, it splits the sum over k.
const MAX_K: usize = 256;

/// Depth and width the kernel takes: n = 16, 32, 48 or 64, k ≤ 256.
fn shape(k: usize, n: usize) -> bool {
    n.is_multiple_of(LANES) && (LANES..=4 * LANES).contains(&n) && k <= MAX_K
}

/// True if row-major products of depth `k` with `n` columns go to this kernel on this CPU.
pub(super) fn takes(k: usize, n: usize) -> bool {
    shape(k, n) && V4::try_new().is_some()
}

/// Computes C (+)= A·B and returns true if the views have the shapes this kernel takes and the
/// CPU has AVX-512; returns false (C untouched) otherwise.
pub(super) fn try_gemm(c: &mut MatMut<'_, f32>, a: &MatRef<'_, f32>, b: &MatRef<'_, f32>, accumulate: bool) -> bool {
    let n = c.cols;
    if !(c.cs == 1 && b.cs == 1 && (a.cs == 1 || a.rs == 1) && shape(a.cols, n)) {
        return false;
    }
    let Some(simd) = V4::try_new() else { return false };
    let op = Direct { c: MatMut { data: &mut *c.data, ..*c }, a: *a, b: *b, accumulate };
    match n / LANES {
        1 => Simd::vectorize(simd, Block::<1>(op)),
        2 => Simd::vectorize(simd, Block::<2>(op)),
        3 => Simd::vectorize(simd, Block::<3>(op)),
        _ => Simd::vectorize(simd, Block::<4>(op)),
    }
    true
}

struct Direct<'a> {
    c: MatMut<'a, f32>,
    a: MatRef<'a, f32>,
    b: MatRef<'a, f32>,
    accumulate: bool,
}

/// The product with `NV` vectors per row of C.
struct Block<'a, const NV: usize>(Direct<'a>);

impl<const NV: usize> WithSimd for Block<'_, NV> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: Simd>(self, simd: S) {
        let Direct { c, a, b, accumulate } = self.0;
        let (m, k) = (a.rows, a.cols);
        let mut i = 0;
        while i + MR <= m {
            rows::<S, NV, MR>(simd, &mut *c.data, c.rs, &a, &b, i, k, accumulate);
            i += MR;
        }
        while i < m {
            rows::<S, NV, 1>(simd, &mut *c.data, c.rs, &a, &b, i, k, accumulate);
            i += 1;
        }
    }
}

/// Rows `i..i + R` of C: R×NV accumulators, one pass over l.
#[inline(always)]
#[allow(clippy::too_many_arguments, clippy::needless_range_loop)]
fn rows<S: Simd, const NV: usize, const R: usize>(simd: S, c: &mut [f32], rsc: usize, a: &MatRef<'_, f32>, b: &MatRef<'_, f32>, i: usize, k: usize, accumulate: bool) {
    let n = NV * LANES;
    let zero = simd.splat_f32s(0.0);
    let mut acc = [[zero; NV]; R];
    if a.cs == 1 {
        // A row-major: each of the R rows is a contiguous slice of k values.
        let ar: [&[f32]; R] = core::array::from_fn(|r| &a.data[(i + r) * a.rs..(i + r) * a.rs + k]);
        for l in 0..k {
            let br = b_row::<S, NV>(b, l, n);
            for r in 0..R {
                let av = simd.splat_f32s(ar[r][l]);
                for q in 0..NV {
                    acc[r][q] = simd.mul_add_e_f32s(av, br[q], acc[r][q]);
                }
            }
        }
    } else {
        // A column-major (a transposed view): A[i..i+R][l] is contiguous for each l.
        for l in 0..k {
            let br = b_row::<S, NV>(b, l, n);
            let ac = &a.data[l * a.cs + i..l * a.cs + i + R];
            for r in 0..R {
                let av = simd.splat_f32s(ac[r]);
                for q in 0..NV {
                    acc[r][q] = simd.mul_add_e_f32s(av, br[q], acc[r][q]);
                }
            }
        }
    }
    for (r, acc_r) in acc.iter().enumerate() {
        let row = &mut c[(i + r) * rsc..(i + r) * rsc + n];
        let (cv, _) = S::as_mut_simd_f32s(row);
        for (dst, v) in cv.iter_mut().zip(acc_r) {
            *dst = if accumulate { simd.add_f32s(*v, *dst) } else { *v };
        }
    }
}

/// B's row l as NV vectors.
#[inline(always)]
fn b_row<S: Simd, const NV: usize>(b: &MatRef<'_, f32>, l: usize, n: usize) -> [S::f32s; NV] {
    let (v, _) = S::as_simd_f32s(&b.data[l * b.rs..l * b.rs + n]);
    core::array::from_fn(|q| v[q])
}

/// `dst` (cols×rows) = the transpose of `src` (rows×cols), both row-major, in 16×16 blocks
/// transposed in registers (the rest element by element); false without AVX-512.
pub(super) fn try_transpose(src: &[f32], rows: usize, cols: usize, dst: &mut [f32]) -> bool {
    let Some(simd) = V4::try_new() else { return false };
    simd.vectorize(|| transpose(simd, src, rows, cols, dst));
    true
}

#[inline(always)]
fn transpose(simd: V4, src: &[f32], rows: usize, cols: usize, dst: &mut [f32]) {
    use core::arch::x86_64::__m512;
    let x = simd.avx512f;
    let (r16, c16) = (rows / LANES * LANES, cols / LANES * LANES);
    for r0 in (0..r16).step_by(LANES) {
        for c0 in (0..c16).step_by(LANES) {
            let load = |i: usize| -> __m512 {
                let row: [f32; LANES] = src[(r0 + i) * cols + c0..(r0 + i) * cols + c0 + LANES].try_into().unwrap_or([0.0; LANES]);
                pulp::cast(row)
            };
            let r: [__m512; LANES] = core::array::from_fn(load);
            // 2×2 blocks of single floats, then of pairs, then of 4-float lanes (twice).
            let t: [__m512; LANES] = core::array::from_fn(|i| {
                let (a, b) = (r[i / 2 * 2], r[i / 2 * 2 + 1]);
                if i % 2 == 0 { x._mm512_unpacklo_ps(a, b) } else { x._mm512_unpackhi_ps(a, b) }
            });
            let pd = |v: __m512| x._mm512_castps_pd(v);
            let u: [__m512; LANES] = core::array::from_fn(|i| {
                let base = i / 4 * 4;
                let (a, b) = (t[base + (i % 4) / 2], t[base + (i % 4) / 2 + 2]);
                x._mm512_castpd_ps(if i % 2 == 0 { x._mm512_unpacklo_pd(pd(a), pd(b)) } else { x._mm512_unpackhi_pd(pd(a), pd(b)) })
            });
            let v: [__m512; LANES] = core::array::from_fn(|i| {
                let base = i / 8 * 8;
                let (a, b) = (u[base + i % 4], u[base + i % 4 + 4]);
                if (i % 8) < 4 { x._mm512_shuffle_f32x4::<0x88>(a, b) } else { x._mm512_shuffle_f32x4::<0xdd>(a, b) }
            });
            let w: [__m512; LANES] = core::array::from_fn(|i| {
                let (a, b) = (v[i % 8], v[i % 8 + 8]);
                if i < 8 { x._mm512_shuffle_f32x4::<0x88>(a, b) } else { x._mm512_shuffle_f32x4::<0xdd>(a, b) }
            });
            for (i, wi) in w.iter().enumerate() {
                let out: [f32; LANES] = pulp::cast(*wi);
                dst[(c0 + i) * rows + r0..(c0 + i) * rows + r0 + LANES].copy_from_slice(&out);
            }
        }
    }
    // The columns past the last block of 16 (every row), then the rows past it.
    for r in 0..rows {
        for c in c16..cols {
            dst[c * rows + r] = src[r * cols + c];
        }
    }
    for r in r16..rows {
        for c in 0..c16 {
            dst[c * rows + r] = src[r * cols + c];
        }
    }
}
