//! The network's kernels on their own (`mujoco-train bench kernels`): the products of the pixel
//! CNN's update, each one's shape at a minibatch of 64 frames with its GFLOP/s with
//! matrixmultiply (packing) and with the `direct` kernel, in alternating rounds of one run on
//! one thread, beside the FMA peak of this core (independent register-only FMA chains); and the
//! vectorised tanh of the MLP trunks against `f64::tanh`. Rows marked ‡ compare each
//! convolution's products on im2col's table (im2col included) with the products that read the
//! patches in the images. Together with `bench pixels` it says
//! how far the update is from the floor of its arithmetic.

use std::time::Instant;

use pulp::{Simd, WithSimd};

use crate::nn::gemm::{conv_forward, conv_weight_grad, matmul_with, Backend, ConvPatches, MatMut, MatRef};
use crate::nn::kernels::tanh_slice;
use crate::nn::{CnnSpec, ImageShape};

/// This thread's time on the CPU (`/proc/thread-self/schedstat`, ns), or wall time where the
/// file is missing: kernels timed by it are not slowed by other processes taking turns on the
/// core (a shared machine's load still shares the caches and memory). The kernel updates it at
/// scheduler ticks of a few ms: time rounds of 100 ms or more (`--reps 40`).
struct CpuClock(Option<u64>, Instant);

/// Nanoseconds this thread has run, if the kernel says.
fn thread_cpu_ns() -> Option<u64> {
    std::fs::read_to_string("/proc/thread-self/schedstat").ok()?.split_whitespace().next()?.parse().ok()
}

impl CpuClock {
    fn now() -> Self {
        Self(thread_cpu_ns(), Instant::now())
    }

    /// Seconds since `now`.
    fn elapsed_s(&self) -> f64 {
        match (self.0, thread_cpu_ns()) {
            (Some(a), Some(b)) => b.saturating_sub(a) as f64 * 1e-9,
            _ => self.1.elapsed().as_secs_f64(),
        }
    }
}

/// One product of the CNN's update: C (m×n) = A (m×k)·B (k×n).
#[derive(Debug, Clone, serde::Serialize)]
pub struct GemmRow {
    /// What it computes (layer, pass).
    pub what: String,
    /// Rows of C.
    pub m: usize,
    /// Depth.
    pub k: usize,
    /// Columns of C.
    pub n: usize,
    /// A is a transposed (column-major) view, as dZᵀ in a weight gradient.
    pub a_transposed: bool,
    /// Best GFLOP/s with matrixmultiply.
    pub matrixmultiply_gflops: f64,
    /// Best GFLOP/s with `direct`.
    pub direct_gflops: f64,
}

/// The products of one minibatch of `batch` frames of 80×60 through PPO-for-Atari's CNN:
/// forwards (convolutions over im2col patches from Wᵀ, the dense layer as (W·xᵀ)ᵀ), weight
/// gradients (dZᵀ·X) and input gradients (dZ·W), as `nn::cnn` runs them.
pub fn cnn_products(batch: usize) -> Vec<(String, usize, usize, usize, bool)> {
    let frame = ImageShape { height: 60, width: 80, channels: 3 };
    let cnn = crate::nn::Cnn::new(frame, &CnnSpec::atari(), 0).expect("the Atari CNN fits 80×60 frames");
    let mut out = Vec::new();
    for (l, c) in cnn.convs.iter().enumerate() {
        let (rows, k, co) = (batch * c.positions(), c.patch_len(), c.output.channels);
        out.push((format!("conv {} forward", l + 1), rows, k, co, false));
        out.push((format!("conv {} weight gradient", l + 1), co, rows, k, true));
        if l > 0 {
            out.push((format!("conv {} input gradient", l + 1), rows, co, k, false));
        }
    }
    let (i, o) = (cnn.dense.in_dim, cnn.dense.out_dim);
    out.push(("dense forward (W·xᵀ)".into(), o, i, batch, false));
    out.push(("dense weight gradient".into(), o, batch, i, true));
    out.push(("dense input gradient".into(), batch, o, i, false));
    out
}

/// Measures every product of [`cnn_products`] with both backends, best of `rounds` (each round
/// runs both, alternating, `reps` calls each).
pub fn run(batch: usize, rounds: usize, reps: usize) -> Vec<GemmRow> {
    let mut rows = Vec::new();
    for (what, m, k, n, a_transposed) in cnn_products(batch) {
        let a: Vec<f32> = (0..m * k).map(|i| ((i * 7 % 13) as f32) * 0.1 - 0.6).collect();
        let b: Vec<f32> = (0..k * n).map(|i| ((i * 5 % 11) as f32) * 0.1 - 0.5).collect();
        let mut c = vec![0f32; m * n];
        let av = if a_transposed { MatRef::row_major(&a, k, m, m).t() } else { MatRef::row_major(&a, m, k, k) };
        let bv = MatRef::row_major(&b, k, n, n);
        let mut best = [f64::MAX; 2];
        for _ in 0..rounds.max(1) {
            for (slot, backend) in [Backend::Matrixmultiply, Backend::Direct].into_iter().enumerate() {
                let t = CpuClock::now();
                for _ in 0..reps.max(1) {
                    matmul_with(backend, MatMut::row_major(&mut c, m, n), av, bv, false);
                }
                best[slot] = best[slot].min(t.elapsed_s() / reps.max(1) as f64);
            }
        }
        let flop = 2.0 * (m * k * n) as f64;
        rows.push(GemmRow {
            what,
            m,
            k,
            n,
            a_transposed,
            matrixmultiply_gflops: flop / best[0] / 1e9,
            direct_gflops: flop / best[1] / 1e9,
        });
    }
    rows
}

/// The convolutions' products that read the patches in the images, against im2col's table:
/// per convolution its forward and its weight gradient at a minibatch of `batch` frames, the
/// "matrixmultiply" column holding im2col (into a table) plus the `direct` product on it (the
/// path before), the "direct" column the product reading the patches in the images; best of
/// `rounds` (alternating, `reps` calls each). Needs the `direct` backend (the default).
pub fn run_patches(batch: usize, rounds: usize, reps: usize) -> Vec<GemmRow> {
    let frame = ImageShape { height: 60, width: 80, channels: 3 };
    let cnn = crate::nn::Cnn::new(frame, &CnnSpec::atari(), 0).expect("the Atari CNN fits 80×60 frames");
    let mut rows = Vec::new();
    for (l, conv) in cnn.convs.iter().enumerate() {
        let i = conv.input;
        let images: Vec<f32> = (0..batch * i.len()).map(|v| ((v * 7 % 13) as f32) * 0.05).collect();
        let p = ConvPatches {
            images: &images,
            height: i.height,
            width: i.width,
            channels: i.channels,
            kernel: conv.kernel,
            stride: conv.stride,
            batch,
        };
        let (m, k, co) = (p.rows(), p.cols(), conv.output.channels);
        let wt: Vec<f32> = (0..k * co).map(|v| ((v * 5 % 11) as f32) * 0.1 - 0.5).collect();
        let dz: Vec<f32> = (0..m * co).map(|v| ((v * 3 % 7) as f32) * 0.1 - 0.3).collect();
        let (mut table, mut c, mut g) = (vec![0f32; m * k], vec![0f32; m * co], vec![0f32; co * k]);
        let im2col = |table: &mut [f32]| {
            for b in 0..batch {
                let n = conv.positions() * k;
                conv.im2col(&images[b * i.len()..(b + 1) * i.len()], |v: f32| v, &mut table[b * n..(b + 1) * n]);
            }
        };
        let wtv = MatRef::row_major(&wt, k, co, co);
        let dzt = MatRef::row_major(&dz, m, co, co).t();
        let mut best = [f64::MAX; 4];
        for _ in 0..rounds.max(1) {
            let mut time = |slot: usize, f: &mut dyn FnMut()| {
                let t = CpuClock::now();
                for _ in 0..reps.max(1) {
                    f();
                }
                best[slot] = best[slot].min(t.elapsed_s() / reps.max(1) as f64);
            };
            time(0, &mut || {
                im2col(&mut table);
                matmul_with(Backend::Direct, MatMut::row_major(&mut c, m, co), MatRef::row_major(&table, m, k, k), wtv, false);
            });
            time(1, &mut || {
                conv_forward(MatMut::row_major(&mut c, m, co), &p, wtv);
            });
            time(2, &mut || {
                im2col(&mut table);
                matmul_with(Backend::Direct, MatMut::row_major(&mut g, co, k), dzt, MatRef::row_major(&table, m, k, k), false);
            });
            time(3, &mut || {
                conv_weight_grad(MatMut::row_major(&mut g, co, k), dzt, &p);
            });
        }
        let flop = 2.0 * (m * k * co) as f64 / 1e9;
        let row = |what: String, m, k, n, a_transposed, before: f64, after: f64| GemmRow {
            what,
            m,
            k,
            n,
            a_transposed,
            matrixmultiply_gflops: flop / before,
            direct_gflops: flop / after,
        };
        rows.push(row(format!("conv {} forward ‡", l + 1), m, k, co, false, best[0], best[1]));
        rows.push(row(format!("conv {} weight gradient ‡", l + 1), co, m, k, true, best[2], best[3]));
    }
    rows
}

/// GFLOP/s of f32 FMAs on this core with the widest vectors it has: 12 independent chains in
/// registers (no memory traffic), best of `rounds` — the ceiling of any f32 product here.
pub fn fma_peak_gflops(rounds: usize) -> f64 {
    pulp::Arch::new().dispatch(FmaPeak { rounds: rounds.max(1) })
}

struct FmaPeak {
    rounds: usize,
}

impl WithSimd for FmaPeak {
    type Output = f64;

    #[inline(always)]
    fn with_simd<S: Simd>(self, simd: S) -> f64 {
        const CHAINS: usize = 12;
        const STEPS: usize = 20_000_000;
        let lanes = core::mem::size_of::<S::f32s>() / 4;
        let (a, b) = (simd.splat_f32s(1.000_000_1), simd.splat_f32s(0.999_999_9));
        let mut best = f64::MAX;
        let mut sink = 0.0f32;
        for _ in 0..self.rounds {
            let mut acc = [simd.splat_f32s(0.0); CHAINS];
            let t = CpuClock::now();
            for _ in 0..STEPS {
                for v in acc.iter_mut() {
                    *v = simd.mul_add_e_f32s(a, *v, b);
                }
            }
            best = best.min(t.elapsed_s());
            sink += acc.iter().map(|v| simd.reduce_sum_f32s(*v)).sum::<f32>();
        }
        std::hint::black_box(sink);
        2.0 * (STEPS * CHAINS * lanes) as f64 / best / 1e9
    }
}

/// The note under a table with [`run_patches`] rows.
pub const PATCHES_NOTE: &str = "\n‡ the convolution's im2col patches read in the images: the matrixmultiply column is im2col into a table plus the `direct` product on it (the path before), the direct column the `direct` product reading the patches in the images (the same bits); the GFLOP/s count the product's FLOPs only.\n";

/// Formats the rows and the peak as a Markdown table.
pub fn table(batch: usize, rows: &[GemmRow], peak: f64) -> String {
    let mut s = format!(
        "products of the pixel CNN's update (minibatch of {batch} frames), f32, one thread, timed by its CPU time; FMA peak of this core {peak:.1} GFLOP/s\n\n| product | m × k × n | A | matrixmultiply GFLOP/s | direct GFLOP/s | direct ÷ matrixmultiply | direct ÷ peak |\n|---|---|---|---|---|---|---|\n"
    );
    for r in rows {
        s += &format!(
            "| {} | {} × {} × {} | {} | {:.1} | {:.1} | {:.2} | {:.2} |\n",
            r.what,
            r.m,
            r.k,
            r.n,
            if r.a_transposed { "transposed view" } else { "row-major" },
            r.matrixmultiply_gflops,
            r.direct_gflops,
            r.direct_gflops / r.matrixmultiply_gflops,
            r.direct_gflops / peak
        );
    }
    s
}

/// Nanoseconds per element of tanh over 4,096 values in [−3, 3] (each pass restores them
/// first): the kernel's `tanh_slice`, `f64::tanh`, and the restoring copy alone; best of `rounds`.
pub fn tanh_ns(rounds: usize) -> [f64; 3] {
    let orig: Vec<f64> = (0..4096).map(|i| (i as f64 / 4095.0) * 6.0 - 3.0).collect();
    let mut xs = orig.clone();
    let mut time = |f: &dyn Fn(&mut [f64])| {
        let mut best = f64::INFINITY;
        for _ in 0..rounds.max(1) {
            let t = CpuClock::now();
            for _ in 0..50 {
                xs.copy_from_slice(&orig);
                f(&mut xs);
            }
            best = best.min(t.elapsed_s() / (50.0 * 4096.0));
        }
        std::hint::black_box(&xs);
        best * 1e9
    };
    [time(&|x| tanh_slice(x)), time(&|x| x.iter_mut().for_each(|v| *v = v.tanh())), time(&|_| {})]
}

/// The tanh timings as one line.
pub fn tanh_line(ns: [f64; 3]) -> String {
    format!(
        "\ntanh of f64, ns per element: kernel {:.2}, f64::tanh {:.2} ({:.1}× the kernel), the copy alone {:.2}\n",
        ns[0],
        ns[1],
        ns[1] / ns[0],
        ns[2]
    )
}
