//! The `direct` products: C (+)= A·B in f32 with AVX-512 or AVX2+FMA, C and B row-major with
//! a multiple of 16 columns, A with one unit stride (row-major, or a transposed view), any
//! depth. They are the MLP layers' products (the forward x·Wᵀ from a row-major copy of Wᵀ, the
//! weight gradients dZᵀ·X or Xᵀ·dZ, the input gradients dZ·W) and the pixel CNN's (its
//! convolutions over im2col patches, 32–64 output channels and depths up to 17,024 in a weight
//! gradient; its dense 1536 → 512 layer); plus the 16×16-block transpose of the Wᵀ copies.
//!
//! The micro-kernel holds a 6 × 16·NV block of C in registers (NV = 4 vectors of 16 with
//! AVX-512, 2 of 8 with AVX2: 24 or 12 accumulators) and, for each l of a depth block, loads
//! B's row l, broadcasts A[i][l] of its 6 rows and adds their products with FMA. Per depth
//! block of 256, B's rows are copied into strips of 16·NV columns (contiguous: a strip of B
//! read in place, one cache line per row at a stride of n values, thrashes L1's sets), and a
//! transposed A into row-block panels; A's row-major rows are read in place. Unlike
//! matrixmultiply, which also packs A on every call (a 266·B-row im2col table for the first
//! convolution), A is never copied when row-major. If A has at least as many rows as B
//! columns, each row block passes over every strip, else each strip over every row block.
//! `mujoco-train bench kernels` measures both kernels on the CNN's products beside the FMA
//! peak of the core.
//!
//! The convolutions' products can also read their im2col patch matrix where it is, in the
//! images ([`ConvPatches`]): as A of a forward, each row block's rows read in the patches' runs
//! of k·C contiguous values (the table is never built), and as B of a weight gradient, each
//! depth block packed into strips straight from the images. Same values, same sums, same bits.
//!
//! Each element of C is Σ_l A[i][l]·B[l][j] over depth blocks of 256 (l = 0…255, 256…511, …):
//! each block's sum accumulated from zero in the order of l with one FMA per term, then added
//! to C (the first block replaces C unless accumulating). That is exactly what matrixmultiply
//! computes (with FMA where the CPU has it) with its depth block `S_KC` = 256 and its epilogue
//! C ← 1·AB + 1·C, so the two give the same bits (`tests/nn_kernels.rs`, `tests/gemm_direct.rs`,
//! `tests/gemm_direct_pixels.rs` check it) and choosing this backend changes no result.

use pulp::x86::{V3, V4};
use pulp::{Simd, WithSimd};

use super::{ConvPatches, MatMut, MatRef};

/// Columns of a width unit: the kernel takes multiples of 16 (one AVX-512 vector, two AVX2).
const WIDTH_UNIT: usize = 16;

/// matrixmultiply's block depth for f32 (`S_KC`): it sums over k in blocks of this many.
const KC: usize = 256;

/// Widths the kernel takes: a positive multiple of 16 columns (any depth).
fn shape(_k: usize, n: usize) -> bool {
    n >= WIDTH_UNIT && n.is_multiple_of(WIDTH_UNIT)
}

/// True if this CPU runs the kernel: AVX-512, or AVX2 with FMA.
fn cpu_has_kernel() -> bool {
    V4::try_new().is_some() || V3::try_new().is_some()
}

/// True if row-major products of depth `k` with `n` columns go to this kernel on this CPU.
pub(super) fn takes(k: usize, n: usize) -> bool {
    shape(k, n) && cpu_has_kernel()
}

/// Fewest multiply-adds of a product the AVX2 kernel takes: below, its per-call costs lose to
/// matrixmultiply's kernel (`bench train` on Hopper and HalfCheetah, whose 64-unit layers' products
/// are 2^18 or less: their updates were 7–10 % slower with it); the CNN's are 2^20 and more.
const MIN_AVX2_PRODUCT: usize = 1 << 20;

/// Most rows of a column-major A (copied into row-block panels, `MAX_PACKED_A_ROWS` × 256
/// values at most: 8 MiB).
const MAX_PACKED_A_ROWS: usize = 8192;

thread_local! {
    /// The packed depth block of B (strips) and of a column-major A (row-block panels), reused
    /// from call to call on each thread.
    static PACKED: std::cell::RefCell<(Vec<f32>, Vec<f32>, Vec<f32>)> = const { std::cell::RefCell::new((Vec::new(), Vec::new(), Vec::new())) };
}

/// Computes C (+)= A·B and returns true if the views have the shapes this kernel takes and the
/// CPU has AVX-512 or AVX2+FMA; returns false (C untouched) otherwise.
pub(super) fn try_gemm(c: &mut MatMut<'_, f32>, a: &MatRef<'_, f32>, b: &MatRef<'_, f32>, accumulate: bool) -> bool {
    if !(c.cs == 1 && b.cs == 1 && (a.cs == 1 || (a.rs == 1 && a.rows <= MAX_PACKED_A_ROWS)) && shape(a.cols, c.cols)) {
        return false;
    }
    run(c, AIn::Mat(*a), BIn::Mat(*b), accumulate)
}

/// C = P·B for the im2col patch matrix P of `p` (B·P rows × k·k·C columns, never built: each
/// row block reads its patches' runs of k·C contiguous values in the images) and a row-major
/// B; true if taken (the shapes and CPU of [`try_gemm`]), false (C untouched) otherwise. The
/// same sums in the same order as [`try_gemm`] on the patch table, so the same bits.
pub(super) fn try_conv_forward(c: &mut MatMut<'_, f32>, p: &ConvPatches<'_, f32>, b: &MatRef<'_, f32>) -> bool {
    if !(c.cs == 1 && b.cs == 1 && shape(p.cols(), c.cols) && p.fits()) {
        return false;
    }
    run(c, AIn::Conv(*p), BIn::Mat(*b), false)
}

/// C = A·P for A (m × B·P: a transposed view such as dZᵀ, or row-major) and the im2col patch
/// matrix P of `p` (its depth blocks packed straight from the images); true if taken, false (C
/// untouched) otherwise. The same bits as [`try_gemm`] on the patch table.
pub(super) fn try_conv_weight_grad(c: &mut MatMut<'_, f32>, a: &MatRef<'_, f32>, p: &ConvPatches<'_, f32>) -> bool {
    if !(c.cs == 1 && (a.cs == 1 || (a.rs == 1 && a.rows <= MAX_PACKED_A_ROWS)) && shape(p.rows(), c.cols) && p.fits()) {
        return false;
    }
    run(c, AIn::Mat(*a), BIn::Conv(*p), false)
}

/// The product if the CPU has a kernel and (without AVX-512) it is large enough; else false.
fn run(c: &mut MatMut<'_, f32>, a: AIn<'_>, b: BIn<'_>, accumulate: bool) -> bool {
    let (m, k) = a.dims();
    let (v4, v3) = (V4::try_new(), V3::try_new());
    if v4.is_none() && (v3.is_none() || m * k * c.cols < MIN_AVX2_PRODUCT) {
        return false;
    }
    PACKED.with(|packed| {
        let (b_pack, a_pack, row) = &mut *packed.borrow_mut();
        b_pack.resize(KC * c.cols, 0.0);
        if let AIn::Mat(a) = a {
            if a.cs != 1 {
                a_pack.resize(KC * a.rows, 0.0);
            }
        }
        let op = Gemm { c: MatMut { data: &mut *c.data, ..*c }, a, b, accumulate, b_pack, a_pack, row };
        match (v4, v3) {
            // 6 rows × 4 vectors of 16: 24 accumulators and B's row in the 32 registers.
            (Some(simd), _) => Simd::vectorize(simd, Tiles::<4, 6>(op)),
            // 6 rows × 2 vectors of 8: 12 accumulators, B's row and the broadcast in the 16.
            (None, Some(simd)) => Simd::vectorize(simd, Tiles::<2, 6>(op)),
            (None, None) => unreachable!("checked above"),
        }
    });
    true
}

/// One product and its packing buffers.
struct Gemm<'a> {
    c: MatMut<'a, f32>,
    a: AIn<'a>,
    b: BIn<'a>,
    accumulate: bool,
    b_pack: &'a mut [f32],
    a_pack: &'a mut [f32],
    /// One patch row of a [`BIn::Conv`] B.
    row: &'a mut Vec<f32>,
}

/// Where a row block's A is read: rows of the matrix itself (row-major A, from the depth
/// block's first column) or the packed panels of a column-major A (panel of rows `i..i + R`
/// at `i`·kc, element (r, l) at l·R + r).
#[derive(Clone, Copy)]
enum ABlock<'a> {
    Rows {
        data: &'a [f32],
        rs: usize,
    },
    Packed(&'a [f32]),
    /// The patch matrix of convolution inputs, from depth `k0`.
    Patches {
        p: ConvPatches<'a, f32>,
        k0: usize,
    },
}

/// The A of a product: a strided matrix or an im2col patch matrix.
#[derive(Clone, Copy)]
enum AIn<'a> {
    Mat(MatRef<'a, f32>),
    Conv(ConvPatches<'a, f32>),
}

impl AIn<'_> {
    /// Rows and columns.
    fn dims(&self) -> (usize, usize) {
        match self {
            AIn::Mat(a) => (a.rows, a.cols),
            AIn::Conv(p) => (p.rows(), p.cols()),
        }
    }
}

/// The B of a product: a row-major matrix or an im2col patch matrix.
#[derive(Clone, Copy)]
enum BIn<'a> {
    Mat(MatRef<'a, f32>),
    Conv(ConvPatches<'a, f32>),
}

/// The product by tiles of `MR` rows (then 4, 2, 1) × `NV` vectors (one strip of B): for each
/// depth block of [`KC`], B's rows are packed into strips of `NV` vectors (each kc × width,
/// contiguous) and a column-major A into row-block panels; then, if A has at least as many rows
/// as B columns, each row block passes over every strip (A read once, the strips from cache),
/// else each strip over every row block (B read once).
struct Tiles<'a, const NV: usize, const MR: usize>(Gemm<'a>);

impl<const NV: usize, const MR: usize> WithSimd for Tiles<'_, NV, MR> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: Simd>(self, simd: S) {
        let Gemm { c, a, b, accumulate, b_pack, a_pack, row } = self.0;
        let ((m, k), n) = (a.dims(), c.cols);
        let w = c_width::<S, NV>();
        let blocks = row_blocks::<MR>(m);
        for k0 in (0..k).step_by(KC) {
            let kc = KC.min(k - k0);
            let accumulate = accumulate || k0 > 0;
            match b {
                BIn::Mat(b) => pack_b::<S>(&b, k0, kc, w, b_pack),
                BIn::Conv(p) => pack_b_patches::<S>(&p, k0, kc, w, row, b_pack),
            }
            let a_block = match a {
                AIn::Mat(a) if a.cs == 1 => ABlock::Rows { data: &a.data[k0..], rs: a.rs },
                AIn::Mat(a) => {
                    pack_a(&a, k0, kc, &blocks, a_pack);
                    ABlock::Packed(a_pack)
                }
                AIn::Conv(p) => ABlock::Patches { p, k0 },
            };
            let mut c = MatMut { data: &mut *c.data, ..c };
            if m >= n {
                for &(i, rows) in &blocks {
                    for j in (0..n).step_by(w) {
                        tile::<S, NV, MR>(simd, &mut c, a_block, b_pack, kc, i, rows, j, w.min(n - j), accumulate);
                    }
                }
            } else {
                for j in (0..n).step_by(w) {
                    for &(i, rows) in &blocks {
                        tile::<S, NV, MR>(simd, &mut c, a_block, b_pack, kc, i, rows, j, w.min(n - j), accumulate);
                    }
                }
            }
        }
    }
}

/// The row blocks of `m` rows: (first row, rows) with `MR` rows, then 4, 2 and 1 for the rest.
fn row_blocks<const MR: usize>(m: usize) -> Vec<(usize, usize)> {
    let mut blocks: Vec<(usize, usize)> = (0..m / MR).map(|b| (b * MR, MR)).collect();
    let mut i = m / MR * MR;
    for r in [4, 2, 1] {
        while r < MR && i + r <= m {
            blocks.push((i, r));
            i += r;
        }
    }
    blocks
}

/// B's rows `k0..k0 + kc` into strips of `w` columns (the last one narrower): strip s at
/// s·w·kc, its row l at l·width. B is read row after row (sequentially in memory) and copied
/// vector by vector (a strip's row is 1–4 vectors: a `memcpy` call for each would cost more
/// than the copy).
#[inline(always)]
fn pack_b<S: Simd>(b: &MatRef<'_, f32>, k0: usize, kc: usize, w: usize, out: &mut [f32]) {
    let n = b.cols;
    for l in 0..kc {
        let row = &b.data[(k0 + l) * b.rs..(k0 + l) * b.rs + n];
        strip_row::<S>(row, l, kc, w, out);
    }
}

/// Row `l` (of `kc`) of a B block into its strips of width `w`: the strip of columns
/// `j..j + w` at j·kc, its row l at l·width, copied vector by vector.
#[inline(always)]
fn strip_row<S: Simd>(row: &[f32], l: usize, kc: usize, w: usize, out: &mut [f32]) {
    for j in (0..row.len()).step_by(w) {
        let width = w.min(row.len() - j);
        let at = j * kc + l * width;
        let (src, _) = S::as_simd_f32s(&row[j..j + width]);
        let (dst, _) = S::as_mut_simd_f32s(&mut out[at..at + width]);
        for (d, v) in dst.iter_mut().zip(src) {
            *d = *v;
        }
    }
}

/// Rows `k0..k0 + kc` of the patch matrix of `p` into strips as [`pack_b`] does: each row is
/// the patch's k runs of k·C contiguous image values, gathered into `row` and then copied
/// vector by vector.
#[inline(always)]
fn pack_b_patches<S: Simd>(p: &ConvPatches<'_, f32>, k0: usize, kc: usize, w: usize, row: &mut Vec<f32>, out: &mut [f32]) {
    let (n, run, in_row) = (p.cols(), p.run(), p.in_row());
    row.resize(n, 0.0);
    for l in 0..kc {
        let base = p.base(k0 + l);
        for (ky, dst) in row.chunks_exact_mut(run).enumerate() {
            dst.copy_from_slice(&p.images[base + ky * in_row..base + ky * in_row + run]);
        }
        strip_row::<S>(row, l, kc, w, out);
    }
}

/// A column-major A's columns `k0..k0 + kc` into the panels of [`row_blocks`]: the panel of
/// rows `i..i + R` at i·kc, its element (r, l) at l·R + r. A is read column after column
/// (each is contiguous), its R ≤ 6 values for a panel copied one by one.
#[inline(always)]
fn pack_a(a: &MatRef<'_, f32>, k0: usize, kc: usize, blocks: &[(usize, usize)], out: &mut [f32]) {
    for l in 0..kc {
        let column = &a.data[(k0 + l) * a.cs..(k0 + l) * a.cs + a.rows];
        for &(i, rows) in blocks {
            let at = i * kc + l * rows;
            for (d, v) in out[at..at + rows].iter_mut().zip(&column[i..i + rows]) {
                *d = *v;
            }
        }
    }
}

/// The tile of `rows` rows from `i` and `width` columns from `j` (the strip at j·kc of the
/// packed B), by the micro-kernel of its sizes.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn tile<S: Simd, const NV: usize, const MR: usize>(
    simd: S,
    c: &mut MatMut<'_, f32>,
    a: ABlock<'_>,
    b_pack: &[f32],
    kc: usize,
    i: usize,
    rows: usize,
    j: usize,
    width: usize,
    accumulate: bool,
) {
    let unit = c_width::<S, 1>();
    let strip = &b_pack[j * kc..(j + width) * kc];
    macro_rules! by_rows {
        ($nv:tt) => {
            match rows {
                r if r == MR => micro::<S, $nv, MR>(simd, c, a, strip, kc, i, j, accumulate),
                4 => micro::<S, $nv, 4>(simd, c, a, strip, kc, i, j, accumulate),
                2 => micro::<S, $nv, 2>(simd, c, a, strip, kc, i, j, accumulate),
                _ => micro::<S, $nv, 1>(simd, c, a, strip, kc, i, j, accumulate),
            }
        };
    }
    if width == c_width::<S, NV>() {
        by_rows!(NV)
    } else {
        // The last strip of an AVX-512 product whose width is not a multiple of 64.
        match width / unit {
            1 => by_rows!(1),
            2 => by_rows!(2),
            _ => by_rows!(3),
        }
    }
}

/// The R × `NV` vectors tile of C at rows `i..`, columns `j..`: R·NV accumulators over the
/// depth block's l, from A's row block and B's packed strip (row l at l·width). Each kind of A
/// has its own accumulating loop (one function each, so that the accumulators stay in registers).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn micro<S: Simd, const NV: usize, const R: usize>(
    simd: S,
    c: &mut MatMut<'_, f32>,
    a: ABlock<'_>,
    strip: &[f32],
    kc: usize,
    i: usize,
    j: usize,
    accumulate: bool,
) {
    let n = c_width::<S, NV>();
    let strip = &strip[..kc * n];
    let acc = match a {
        ABlock::Rows { data, rs } => {
            // Each of the R rows is a contiguous slice of kc values.
            let ar: [&[f32]; R] = core::array::from_fn(|r| &data[(i + r) * rs..(i + r) * rs + kc]);
            fma_rows::<S, NV, R>(simd, [[simd.splat_f32s(0.0); NV]; R], ar, strip, n)
        }
        ABlock::Packed(panels) => fma_panel::<S, NV, R>(simd, &panels[i * kc..i * kc + R * kc], strip, kc, n),
        ABlock::Patches { p, k0 } => fma_patches::<S, NV, R>(simd, &p, k0, strip, kc, i, n),
    };
    for (r, acc_r) in acc.iter().enumerate() {
        let at = (i + r) * c.rs + j;
        let (cv, _) = S::as_mut_simd_f32s(&mut c.data[at..at + n]);
        for (dst, v) in cv.iter_mut().zip(acc_r) {
            *dst = if accumulate { simd.add_f32s(*v, *dst) } else { *v };
        }
    }
}

/// `acc` plus the products of the R rows `ar` (each `len` values, one per l) with B's rows
/// (`strip`, row l at l·n), in the order of l.
#[inline(always)]
#[allow(clippy::needless_range_loop)]
fn fma_rows<S: Simd, const NV: usize, const R: usize>(
    simd: S,
    mut acc: [[S::f32s; NV]; R],
    ar: [&[f32]; R],
    strip: &[f32],
    n: usize,
) -> [[S::f32s; NV]; R] {
    let len = ar[0].len();
    // Every row `len` long, as the compiler sees it (no bounds check in the loop).
    let ar: [&[f32]; R] = core::array::from_fn(|r| &ar[r][..len]);
    let strip = &strip[..len * n];
    for l in 0..len {
        let br = b_row::<S, NV>(strip, l * n, n);
        for r in 0..R {
            let av = simd.splat_f32s(ar[r][l]);
            for q in 0..NV {
                acc[r][q] = simd.mul_add_e_f32s(av, br[q], acc[r][q]);
            }
        }
    }
    acc
}

/// The tile's sums from a packed panel of a column-major A (element (r, l) at l·R + r).
#[inline(always)]
#[allow(clippy::needless_range_loop)]
fn fma_panel<S: Simd, const NV: usize, const R: usize>(simd: S, panel: &[f32], strip: &[f32], kc: usize, n: usize) -> [[S::f32s; NV]; R] {
    let mut acc = [[simd.splat_f32s(0.0); NV]; R];
    for l in 0..kc {
        let br = b_row::<S, NV>(strip, l * n, n);
        let ac = &panel[l * R..l * R + R];
        for r in 0..R {
            let av = simd.splat_f32s(ac[r]);
            for q in 0..NV {
                acc[r][q] = simd.mul_add_e_f32s(av, br[q], acc[r][q]);
            }
        }
    }
    acc
}

/// The tile's sums from the patch matrix of `p` (rows `i..i + R`, depth `k0..k0 + kc`): the
/// depth block cut where a patch's run of contiguous image values ends, each piece by [`fma_rows`].
#[inline(always)]
fn fma_patches<S: Simd, const NV: usize, const R: usize>(
    simd: S,
    p: &ConvPatches<'_, f32>,
    k0: usize,
    strip: &[f32],
    kc: usize,
    i: usize,
    n: usize,
) -> [[S::f32s; NV]; R] {
    let (run, in_row) = (p.run(), p.in_row());
    let base: [usize; R] = core::array::from_fn(|r| p.base(i + r));
    let mut acc = [[simd.splat_f32s(0.0); NV]; R];
    let mut l = 0;
    while l < kc {
        let (ky, t) = ((k0 + l) / run, (k0 + l) % run);
        let len = (run - t).min(kc - l);
        let off = ky * in_row + t;
        let ar: [&[f32]; R] = core::array::from_fn(|r| &p.images[base[r] + off..base[r] + off + len]);
        acc = fma_rows::<S, NV, R>(simd, acc, ar, &strip[l * n..(l + len) * n], n);
        l += len;
    }
    acc
}

/// Columns of C that `NV` vectors of `S` hold.
#[inline(always)]
fn c_width<S: Simd, const NV: usize>() -> usize {
    NV * core::mem::size_of::<S::f32s>() / core::mem::size_of::<f32>()
}

/// The `NV` vectors of B's row that starts at `at` of `b` (its first `n` values).
#[inline(always)]
fn b_row<S: Simd, const NV: usize>(b: &[f32], at: usize, n: usize) -> [S::f32s; NV] {
    let (v, _) = S::as_simd_f32s(&b[at..at + n]);
    let mut out = [v[0]; NV];
    out.copy_from_slice(&v[..NV]);
    out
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
    /// Lanes of an AVX-512 f32 vector.
    const LANES: usize = 16;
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
                if i % 2 == 0 {
                    x._mm512_unpacklo_ps(a, b)
                } else {
                    x._mm512_unpackhi_ps(a, b)
                }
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
                if (i % 8) < 4 {
                    x._mm512_shuffle_f32x4::<0x88>(a, b)
                } else {
                    x._mm512_shuffle_f32x4::<0xdd>(a, b)
                }
            });
            let w: [__m512; LANES] = core::array::from_fn(|i| {
                let (a, b) = (v[i % 8], v[i % 8 + 8]);
                if i < 8 {
                    x._mm512_shuffle_f32x4::<0x88>(a, b)
                } else {
                    x._mm512_shuffle_f32x4::<0xdd>(a, b)
                }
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
