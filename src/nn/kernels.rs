//! Small numeric kernels of the network hot paths, generic over f32/f64: a branch-free,
//! vectorised tanh (alone, fused with the bias add of a layer's forward, and its derivative fused
//! with the bias gradient of the backward), a row-major mat-vec for the single-observation rollout
//! forward, and sums with fixed partial sums. The loops are compiled once per instruction set by
//! `pulp` (AVX-512, AVX2+FMA, scalar) and picked at run time.
//!
//! `tanh_slice` computes tanh(x) = expm1(2|x|)/(expm1(2|x|)+2) with the sign of x, where expm1
//! uses Cody–Waite reduction by ln 2 and a degree-13 Taylor polynomial on |s| ≤ ln2/2 (Estrin
//! scheme); its error is below 3 ulp (tests/nn_kernels.rs checks it against `f64::tanh`), the
//! same order as reassociating the sums of a layer. NaN propagates, ±∞ gives ±1, −0 gives −0.
//! The f32 tanh is the same formula in f32 (reduction constants for f32, degree-7 Taylor
//! polynomial, saturation at |x| > 9); its error is a few f32 ulp (tests/nn_kernels.rs).
//! The SIMD paths use FMA, the scalar fallback does not: results may differ in the last bits
//! between CPUs with and without AVX2/FMA, never between runs on one machine.

use pulp::{Arch, Simd, WithSimd};

use super::float::Float;

/// ln 2 split for Cody–Waite reduction: high part with trailing zero bits (q·LN2_HI is exact
/// for the |q| ≤ 64 used here) and the low remainder.
const LN2_HI: f64 = 0.693_147_180_369_123_816_490_936_279_296_875;
const LN2_LO: f64 = 1.908_214_929_270_587_7e-10;
/// 1/ln 2.
const INV_LN2: f64 = std::f64::consts::LOG2_E;
/// 1.5·2⁵²: adding it rounds a small non-negative double to an integer held in the low bits.
const ROUND_MAGIC: f64 = 6_755_399_441_055_744.0;
/// |x| above which tanh(x) rounds to ±1 in double precision (the argument is clamped here,
/// which also keeps exp from overflowing).
const TANH_SAT: f64 = 20.0;

/// Taylor coefficients 1/n! for n = 2 to 13: truncation below 2e-17 relative on |s| ≤ ln2/2.
const EXPM1_POLY: [f64; 12] = [
    0.5,
    1.0 / 6.0,
    1.0 / 24.0,
    1.0 / 120.0,
    1.0 / 720.0,
    1.0 / 5_040.0,
    1.0 / 40_320.0,
    1.0 / 362_880.0,
    1.0 / 3_628_800.0,
    1.0 / 39_916_800.0,
    1.0 / 479_001_600.0,
    1.0 / 6_227_020_800.0,
];

/// tanh of one f64, branch-free; `fused` evaluates a·b+c as one rounding (FMA).
#[inline(always)]
pub(crate) fn tanh_f64(x: f64, fused: bool) -> f64 {
    let madd = |a: f64, b: f64, c: f64| if fused { a.mul_add(b, c) } else { a * b + c };
    let a = x.abs();
    // NaN stays NaN (the comparison is false), ±∞ and large |x| clamp to the saturation point.
    let a = if a > TANH_SAT { TANH_SAT } else { a };
    let d = 2.0 * a;
    // q = round(d / ln 2) ∈ [0, 58], as a float and as the integer in the low bits of `t`.
    let t = madd(d, INV_LN2, ROUND_MAGIC);
    let q = t - ROUND_MAGIC;
    let s = madd(-q, LN2_LO, madd(-q, LN2_HI, d));
    // p(s) = Σ_k s^k/(k+2)!, k < 12, by Estrin's scheme (short dependency chains).
    let c = &EXPM1_POLY;
    let s2 = s * s;
    let s4 = s2 * s2;
    let s8 = s4 * s4;
    let a0 = madd(c[1], s, c[0]);
    let a1 = madd(c[3], s, c[2]);
    let a2 = madd(c[5], s, c[4]);
    let a3 = madd(c[7], s, c[6]);
    let a4 = madd(c[9], s, c[8]);
    let a5 = madd(c[11], s, c[10]);
    let b0 = madd(a1, s2, a0);
    let b1 = madd(a3, s2, a2);
    let b2 = madd(a5, s2, a4);
    let p = madd(b2, s8, madd(b1, s4, b0));
    // expm1(s) = s + s²·p(s)
    let em1_s = madd(s2, p, s);
    // 2^q from the exponent bits (q ≥ 0 and small: no overflow, no subnormals).
    let qi = t.to_bits().wrapping_sub(ROUND_MAGIC.to_bits());
    let pow2 = f64::from_bits(qi.wrapping_add(1023) << 52);
    // expm1(d) = 2^q·expm1(s) + (2^q − 1): 2^q − 1 is exact, and the sum cancels little.
    let em1 = madd(pow2, em1_s, pow2 - 1.0);
    let y = em1 / (em1 + 2.0);
    y.copysign(x)
}

/// f32 constants of the same reduction: ln 2 split (q·LN2_HI_F32 exact for q ≤ 26), 1.5·2²³.
const LN2_HI_F32: f32 = 0.693_145_75;
const LN2_LO_F32: f32 = 1.428_606_8e-6;
const ROUND_MAGIC_F32: f32 = 12_582_912.0;
/// |x| above which tanh(x) rounds to ±1 in single precision.
const TANH_SAT_F32: f32 = 9.0;
/// Taylor coefficients 1/n! for n = 2 to 7: truncation below 2e-8 relative on |s| ≤ ln2/2.
const EXPM1_POLY_F32: [f32; 6] = [0.5, 1.0 / 6.0, 1.0 / 24.0, 1.0 / 120.0, 1.0 / 720.0, 1.0 / 5_040.0];

/// tanh of one f32, the formula of [`tanh_f64`] with f32 constants.
#[inline(always)]
pub(crate) fn tanh_f32(x: f32, fused: bool) -> f32 {
    let madd = |a: f32, b: f32, c: f32| if fused { a.mul_add(b, c) } else { a * b + c };
    let a = x.abs();
    let a = if a > TANH_SAT_F32 { TANH_SAT_F32 } else { a };
    let d = 2.0 * a;
    let t = madd(d, std::f32::consts::LOG2_E, ROUND_MAGIC_F32);
    let q = t - ROUND_MAGIC_F32;
    let s = madd(-q, LN2_LO_F32, madd(-q, LN2_HI_F32, d));
    let c = &EXPM1_POLY_F32;
    let s2 = s * s;
    let s4 = s2 * s2;
    let a0 = madd(c[1], s, c[0]);
    let a1 = madd(c[3], s, c[2]);
    let a2 = madd(c[5], s, c[4]);
    let p = madd(a2, s4, madd(a1, s2, a0));
    let em1_s = madd(s2, p, s);
    let qi = t.to_bits().wrapping_sub(ROUND_MAGIC_F32.to_bits());
    let pow2 = f32::from_bits(qi.wrapping_add(127) << 23);
    let em1 = madd(pow2, em1_s, pow2 - 1.0);
    let y = em1 / (em1 + 2.0);
    y.copysign(x)
}

/// tanh of every element in place, vectorised with the best instruction set of the CPU
/// (with FMA where the CPU has it, which changes results in the last bits only).
pub fn tanh_slice<T: Float>(xs: &mut [T]) {
    Arch::new().dispatch(TanhOp(xs));
}

/// The loop of [`tanh_slice`], compiled once per instruction set by `pulp`.
struct TanhOp<'a, T>(&'a mut [T]);

impl<T: Float> WithSimd for TanhOp<'_, T> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: Simd>(self, _simd: S) {
        // Every SIMD level pulp dispatches to (x86-64-v3/v4, NEON, …) has FMA; scalar may not.
        let fused = !S::IS_SCALAR;
        for x in self.0.iter_mut() {
            *x = x.tanh_kernel(fused);
        }
    }
}

/// A tanh layer's activation in one pass: every row of `z` (rows of `bias.len()` values, the
/// pre-activations without bias) becomes tanh(z + bias).
pub fn bias_tanh<T: Float>(z: &mut [T], bias: &[T]) {
    Arch::new().dispatch(BiasTanh { z, bias });
}

struct BiasTanh<'a, T> {
    z: &'a mut [T],
    bias: &'a [T],
}

impl<T: Float> WithSimd for BiasTanh<'_, T> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: Simd>(self, _simd: S) {
        let fused = !S::IS_SCALAR;
        let n = self.bias.len().max(1);
        for row in self.z.chunks_exact_mut(n) {
            for (x, b) in row.iter_mut().zip(self.bias) {
                *x = (*x + *b).tanh_kernel(fused);
            }
        }
    }
}

/// A tanh layer's backward in one pass: `d` (rows of `h`'s width, dL/dh) becomes dL/dz =
/// dL/dh ⊙ (1 − h²), and `db` (one value per column) is overwritten with the column sums of
/// dL/dz, the bias gradient (rows added in order).
pub fn tanh_backward<T: Float>(d: &mut [T], h: &[T], db: &mut [T]) {
    Arch::new().dispatch(TanhBackward { d, h, db });
}

struct TanhBackward<'a, T> {
    d: &'a mut [T],
    h: &'a [T],
    db: &'a mut [T],
}

impl<T: Float> WithSimd for TanhBackward<'_, T> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: Simd>(self, _simd: S) {
        let n = self.db.len().max(1);
        self.db.iter_mut().for_each(|v| *v = T::ZERO);
        for (drow, hrow) in self.d.chunks_exact_mut(n).zip(self.h.chunks_exact(n)) {
            for ((dv, hv), g) in drow.iter_mut().zip(hrow).zip(self.db.iter_mut()) {
                *dv *= T::ONE - *hv * *hv;
                *g += *dv;
            }
        }
    }
}

/// `db` (one value per column) = the column sums of `d` (rows of `db.len()` values, in order).
pub fn column_sums<T: Float>(d: &[T], db: &mut [T]) {
    let n = db.len().max(1);
    db.iter_mut().for_each(|v| *v = T::ZERO);
    for row in d.chunks_exact(n) {
        for (g, v) in db.iter_mut().zip(row) {
            *g += *v;
        }
    }
}

/// Dot product with four interleaved partial sums (so it vectorises); the tail is added last.
#[inline(always)]
pub fn dot<T: Float>(a: &[T], b: &[T]) -> T {
    dot_impl(a, b, false)
}

/// [`dot`], with a·b+c in one rounding when `fused`.
#[inline(always)]
fn dot_impl<T: Float>(a: &[T], b: &[T], fused: bool) -> T {
    let madd = |a: T, b: T, c: T| if fused { a.fma(b, c) } else { a * b + c };
    let n = a.len().min(b.len());
    let (a, b) = (&a[..n], &b[..n]);
    let mut acc = [T::ZERO; 4];
    let mut ca = a.chunks_exact(4);
    let mut cb = b.chunks_exact(4);
    for (x, y) in (&mut ca).zip(&mut cb) {
        acc[0] = madd(x[0], y[0], acc[0]);
        acc[1] = madd(x[1], y[1], acc[1]);
        acc[2] = madd(x[2], y[2], acc[2]);
        acc[3] = madd(x[3], y[3], acc[3]);
    }
    let mut tail = T::ZERO;
    for (x, y) in ca.remainder().iter().zip(cb.remainder()) {
        tail = madd(*x, *y, tail);
    }
    (acc[0] + acc[2]) + (acc[1] + acc[3]) + tail
}

/// Sum with four interleaved partial sums (so it vectorises); the tail is added last.
#[inline(always)]
pub fn sum<T: Float>(a: &[T]) -> T {
    let mut acc = [T::ZERO; 4];
    let mut ca = a.chunks_exact(4);
    for x in &mut ca {
        acc[0] += x[0];
        acc[1] += x[1];
        acc[2] += x[2];
        acc[3] += x[3];
    }
    let tail: T = ca.remainder().iter().copied().sum();
    (acc[0] + acc[2]) + (acc[1] + acc[3]) + tail
}

/// y = W·x + b for W out×in stored row-major in `w` (out·in values) and b in `b` (out values).
/// Each output is b_j + [`dot`](W_j, x), with FMA where the CPU has it.
pub fn matvec_bias<T: Float>(w: &[T], b: &[T], x: &[T], y: &mut [T]) {
    assert!(w.len() == x.len() * y.len() && b.len() == y.len(), "matvec_bias shapes");
    Arch::new().dispatch(MatVec { w, b, x, y });
}

/// `dst` (cols×rows, row-major) = the transpose of `src` (rows×cols, row-major).
pub fn transpose_into<T: Float>(src: &[T], rows: usize, cols: usize, dst: &mut [T]) {
    assert!(src.len() == rows * cols && dst.len() == rows * cols, "transpose_into shapes");
    if T::transpose_fast(src, rows, cols, dst) {
        return;
    }
    // Eight source rows at a time: each destination row gets 8 consecutive values per pass.
    let mut r = 0;
    while r + 8 <= rows {
        let block = &src[r * cols..(r + 8) * cols];
        for (c, d) in dst.chunks_exact_mut(rows).enumerate() {
            for t in 0..8 {
                d[r + t] = block[t * cols + c];
            }
        }
        r += 8;
    }
    for r in r..rows {
        for c in 0..cols {
            dst[c * rows + r] = src[r * cols + c];
        }
    }
}

/// y = W·x + b like [`matvec_bias`], from Wᵀ (in×out, row-major: input i's weights to every
/// output in a row of `wt`): the same four partial sums per output in the same order, so the
/// same bits, but vectorised across 16 outputs at a time instead of along each short row.
pub fn matvec_t_bias<T: Float>(wt: &[T], b: &[T], x: &[T], y: &mut [T]) {
    assert!(wt.len() == x.len() * y.len() && b.len() == y.len(), "matvec_t_bias shapes");
    Arch::new().dispatch(MatVecT { wt, b: Some(b), x, y, fma: true });
}

/// y = W·x from Wᵀ (in×out, row-major), each output the bits of [`dot`](W_j, x) (its four
/// partial sums, a·b + c in two roundings): what the GEMM's small-product loops compute for one
/// row of a batch, vectorised across 16 outputs at a time.
pub fn matvec_t<T: Float>(wt: &[T], x: &[T], y: &mut [T]) {
    assert!(wt.len() == x.len() * y.len(), "matvec_t shapes");
    Arch::new().dispatch(MatVecT { wt, b: None, x, y, fma: false });
}

/// The loop of [`matvec_t_bias`], compiled once per instruction set by `pulp`.
struct MatVecT<'a, T> {
    wt: &'a [T],
    b: Option<&'a [T]>,
    x: &'a [T],
    y: &'a mut [T],
    /// FMA where the CPU has it ([`matvec_bias`]'s bits), or never ([`dot`]'s).
    fma: bool,
}

/// Outputs of one block of [`MatVecT`].
const MATVEC_T_BLOCK: usize = 16;

impl<T: Float> WithSimd for MatVecT<'_, T> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: Simd>(self, _simd: S) {
        let fused = self.fma && !S::IS_SCALAR;
        let madd = |a: T, b: T, c: T| if fused { a.fma(b, c) } else { a * b + c };
        let Self { wt, b, x, y, .. } = self;
        let with_bias = |j: usize, s: T| b.map_or(s, |b| b[j] + s);
        let (n, out) = (x.len(), y.len());
        let full = n / 4 * 4;
        let mut j = 0;
        while j + MATVEC_T_BLOCK <= out {
            const W: usize = MATVEC_T_BLOCK;
            // Partial sum r of output j + q takes inputs i ≡ r (mod 4), as `dot_impl` does.
            let (mut a0, mut a1, mut a2, mut a3, mut tail) = ([T::ZERO; W], [T::ZERO; W], [T::ZERO; W], [T::ZERO; W], [T::ZERO; W]);
            let block = |rows: &[T], r: usize| -> [T; W] { rows[r * out + j..r * out + j + W].try_into().unwrap_or([T::ZERO; W]) };
            for (rows, xs) in wt[..full * out].chunks_exact(4 * out).zip(x.chunks_exact(4)) {
                let (w0, w1, w2, w3) = (block(rows, 0), block(rows, 1), block(rows, 2), block(rows, 3));
                for q in 0..W {
                    a0[q] = madd(w0[q], xs[0], a0[q]);
                    a1[q] = madd(w1[q], xs[1], a1[q]);
                    a2[q] = madd(w2[q], xs[2], a2[q]);
                    a3[q] = madd(w3[q], xs[3], a3[q]);
                }
            }
            for (row, &xi) in wt[full * out..].chunks_exact(out).zip(&x[full..]) {
                let w = block(row, 0);
                for q in 0..W {
                    tail[q] = madd(w[q], xi, tail[q]);
                }
            }
            for q in 0..W {
                y[j + q] = with_bias(j + q, (a0[q] + a2[q]) + (a1[q] + a3[q]) + tail[q]);
            }
            j += W;
        }
        // The last outputs one at a time, in the same order.
        for j in j..out {
            let mut acc = [T::ZERO; 4];
            let mut i = 0;
            while i < full {
                for (r, a) in acc.iter_mut().enumerate() {
                    *a = madd(wt[(i + r) * out + j], x[i + r], *a);
                }
                i += 4;
            }
            let mut tail = T::ZERO;
            for (i, &xi) in x.iter().enumerate().skip(full) {
                tail = madd(wt[i * out + j], xi, tail);
            }
            y[j] = with_bias(j, (acc[0] + acc[2]) + (acc[1] + acc[3]) + tail);
        }
    }
}

/// The loop of [`matvec_bias`]: four rows at a time (four independent sum chains of four
/// partial sums each), compiled once per instruction set by `pulp`.
struct MatVec<'a, T> {
    w: &'a [T],
    b: &'a [T],
    x: &'a [T],
    y: &'a mut [T],
}

impl<T: Float> WithSimd for MatVec<'_, T> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: Simd>(self, _simd: S) {
        let fused = !S::IS_SCALAR;
        let madd = |a: T, b: T, c: T| if fused { a.fma(b, c) } else { a * b + c };
        let Self { w, b, x, y } = self;
        let n = x.len();
        if n == 0 {
            y.copy_from_slice(b);
            return;
        }
        let mut rows = w.chunks_exact(n);
        let mut yb = y.chunks_exact_mut(4);
        let mut bb = b.chunks_exact(4);
        let full = n / 4 * 4;
        for (y4, b4) in (&mut yb).zip(&mut bb) {
            let r = [rows.next(), rows.next(), rows.next(), rows.next()];
            let [Some(r0), Some(r1), Some(r2), Some(r3)] = r else { unreachable!() };
            let rs = [r0, r1, r2, r3];
            // Same partial sums as `dot_impl`, for four rows at once.
            let mut acc = [[T::ZERO; 4]; 4];
            let mut i = 0;
            while i < full {
                for (a, r) in acc.iter_mut().zip(&rs) {
                    a[0] = madd(r[i], x[i], a[0]);
                    a[1] = madd(r[i + 1], x[i + 1], a[1]);
                    a[2] = madd(r[i + 2], x[i + 2], a[2]);
                    a[3] = madd(r[i + 3], x[i + 3], a[3]);
                }
                i += 4;
            }
            for ((yj, bj), (a, r)) in y4.iter_mut().zip(b4).zip(acc.iter().zip(&rs)) {
                let mut tail = T::ZERO;
                for k in full..n {
                    tail = madd(r[k], x[k], tail);
                }
                *yj = *bj + ((a[0] + a[2]) + (a[1] + a[3]) + tail);
            }
        }
        for ((yj, bj), r) in yb.into_remainder().iter_mut().zip(bb.remainder()).zip(rows) {
            *yj = *bj + dot_impl(r, x, fused);
        }
    }
}
