//! The hot-path kernels of the network: the vectorisable tanh (f64 and f32) against `f64::tanh`,
//! the fused bias+tanh forward and tanh+bias-gradient backward, the dot product and the
//! row-major mat-vec and its transposed form, and the strided matrix products of every GEMM
//! backend (when built) against plain loops, `direct` against matrixmultiply bit for bit; the
//! in-place row permutation of the training table.
use deoc::nn::gemm::{self, matmul_with, Backend, MatMut, MatRef};
use deoc::nn::kernels::{bias_tanh, dot, matvec_bias, matvec_t_bias, tanh_backward, tanh_slice, transpose_into};
use deoc::nn::{SampleTable, TableLayout};

/// tanh of one value through the slice kernel.
fn tanh(x: f64) -> f64 {
    let mut v = [x];
    tanh_slice(&mut v);
    v[0]
}
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Distance in units in the last place between two finite doubles of the same sign.
fn ulps(a: f64, b: f64) -> u64 {
    let (a, b) = (a.to_bits() as i64, b.to_bits() as i64);
    (a - b).unsigned_abs()
}

#[test]
fn tanh_matches_libm_to_a_few_ulp() {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let mut worst = (0u64, 0.0);
    let mut xs: Vec<f64> = Vec::new();
    for scale in [1e-300, 1e-12, 1e-6, 1e-3, 0.1, 0.35, 0.5, 1.0, 2.0, 5.0, 10.0, 25.0, 1e3] {
        for _ in 0..20_000 {
            xs.push(rng.gen_range(-1.0..1.0) * scale);
        }
    }
    // Around the reduction boundaries q·ln2/2 and the saturation point.
    for k in 0..60 {
        let c = (k as f64 + 0.5) * std::f64::consts::LN_2 / 2.0;
        for i in -50..=50 {
            xs.push(c + i as f64 * 1e-15);
            xs.push(-(c + i as f64 * 1e-9));
        }
    }
    xs.extend([0.0, 19.0, 19.5, 20.0, 20.5, 700.0, 1e308, f64::MAX, f64::MIN_POSITIVE]);
    let mut ys = xs.clone();
    tanh_slice(&mut ys);
    for (x, y) in xs.iter().zip(&ys) {
        let e = x.tanh();
        assert_eq!(y.to_bits() >> 63, e.to_bits() >> 63, "sign at {x}");
        let u = ulps(*y, e);
        if u > worst.0 {
            worst = (u, *x);
        }
        assert_eq!(y.to_bits(), tanh(*x).to_bits());
    }
    println!("worst tanh error: {} ulp at x = {:e}", worst.0, worst.1);
    assert!(worst.0 <= 4, "worst tanh error {} ulp at x = {:e}", worst.0, worst.1);
}

#[test]
fn tanh_special_values() {
    assert!(tanh(f64::NAN).is_nan());
    assert_eq!(tanh(f64::INFINITY), 1.0);
    assert_eq!(tanh(f64::NEG_INFINITY), -1.0);
    assert_eq!(tanh(0.0).to_bits(), 0.0f64.to_bits());
    assert_eq!(tanh(-0.0).to_bits(), (-0.0f64).to_bits());
    assert_eq!(tanh(30.0), 1.0);
    assert_eq!(tanh(-30.0), -1.0);
}

#[test]
fn dot_and_matvec_match_plain_loops() {
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    for n in [0usize, 1, 3, 4, 5, 11, 64, 67] {
        let a: Vec<f64> = (0..n).map(|_| rng.gen_range(-1.0..1.0)).collect();
        let b: Vec<f64> = (0..n).map(|_| rng.gen_range(-1.0..1.0)).collect();
        let plain: f64 = a.iter().zip(&b).map(|(x, y)| x * y).sum();
        assert!((dot(&a, &b) - plain).abs() < 1e-14, "n = {n}");
    }
    let (out, inp) = (7, 11);
    let w: Vec<f64> = (0..out * inp).map(|_| rng.gen_range(-1.0..1.0)).collect();
    let bias: Vec<f64> = (0..out).map(|_| rng.gen_range(-1.0..1.0)).collect();
    let x: Vec<f64> = (0..inp).map(|_| rng.gen_range(-1.0..1.0)).collect();
    let mut y = vec![0.0; out];
    matvec_bias(&w, &bias, &x, &mut y);
    for j in 0..out {
        let e = bias[j] + (0..inp).map(|i| w[j * inp + i] * x[i]).sum::<f64>();
        assert!((y[j] - e).abs() < 1e-14);
    }
}

/// Distance in units in the last place between two finite f32 of the same sign.
fn ulps32(a: f32, b: f32) -> u32 {
    (a.to_bits() as i32 - b.to_bits() as i32).unsigned_abs()
}

#[test]
fn f32_tanh_matches_libm_to_a_few_f32_ulp() {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let mut xs: Vec<f32> = Vec::new();
    for scale in [1e-30f32, 1e-6, 1e-3, 0.1, 0.35, 0.5, 1.0, 2.0, 5.0, 8.5, 9.5, 30.0] {
        for _ in 0..20_000 {
            xs.push(rng.gen_range(-1.0f32..1.0) * scale);
        }
    }
    for k in 0..30 {
        let c = (k as f32 + 0.5) * std::f32::consts::LN_2 / 2.0;
        for i in -50..=50 {
            xs.push(c + i as f32 * 1e-6);
        }
    }
    xs.extend([0.0, 8.9, 9.0, 9.1, 100.0, f32::MAX, f32::MIN_POSITIVE]);
    let mut ys = xs.clone();
    tanh_slice(&mut ys);
    let mut worst = (0u32, 0.0f32);
    for (x, y) in xs.iter().zip(&ys) {
        let e = (*x as f64).tanh() as f32;
        assert_eq!(y.to_bits() >> 31, e.to_bits() >> 31, "sign at {x}");
        let u = ulps32(*y, e);
        if u > worst.0 {
            worst = (u, *x);
        }
    }
    println!("worst f32 tanh error: {} ulp at x = {:e}", worst.0, worst.1);
    assert!(worst.0 <= 4, "worst f32 tanh error {} ulp at x = {:e}", worst.0, worst.1);
    let mut special = [f32::NAN, f32::INFINITY, f32::NEG_INFINITY, -0.0];
    tanh_slice(&mut special);
    assert!(special[0].is_nan());
    assert_eq!((special[1], special[2]), (1.0, -1.0));
    assert_eq!(special[3].to_bits(), (-0.0f32).to_bits());
}

#[test]
fn fused_layer_kernels_match_plain_loops() {
    let mut rng = ChaCha8Rng::seed_from_u64(6);
    let (rows, cols) = (7, 13);
    let z: Vec<f64> = (0..rows * cols).map(|_| rng.gen_range(-3.0..3.0)).collect();
    let bias: Vec<f64> = (0..cols).map(|_| rng.gen_range(-1.0..1.0)).collect();
    let mut h = z.clone();
    bias_tanh(&mut h, &bias);
    for i in 0..rows {
        for j in 0..cols {
            let e = (z[i * cols + j] + bias[j]).tanh();
            assert!((h[i * cols + j] - e).abs() < 1e-15, "({i},{j})");
        }
    }
    let dh: Vec<f64> = (0..rows * cols).map(|_| rng.gen_range(-1.0..1.0)).collect();
    let mut d = dh.clone();
    let mut db = vec![f64::NAN; cols];
    tanh_backward(&mut d, &h, &mut db);
    for j in 0..cols {
        let mut sum = 0.0;
        for i in 0..rows {
            let e = dh[i * cols + j] * (1.0 - h[i * cols + j].powi(2));
            assert!((d[i * cols + j] - e).abs() < 1e-15);
            sum += e;
        }
        assert!((db[j] - sum).abs() < 1e-14, "bias gradient {j}");
    }
}

/// C = A·B by the definition, for views with any strides.
fn reference(a: &MatRef<f64>, b: &MatRef<f64>) -> Vec<f64> {
    let mut c = vec![0.0; a.rows * b.cols];
    for i in 0..a.rows {
        for j in 0..b.cols {
            c[i * b.cols + j] = (0..a.cols).map(|l| a.data[i * a.rs + l * a.cs] * b.data[l * b.rs + j * b.cs]).sum();
        }
    }
    c
}

#[test]
fn matmul_on_strided_views_matches_loops_for_every_backend_and_shape() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let backends: Vec<Backend> = Backend::ALL.into_iter().filter(|b| b.available()).collect();
    // The shapes of the network: heads (1, 2, 3 columns), B = 32/64 rows, odd widths.
    for &(m, k, n) in &[
        (32, 64, 1),
        (1, 32, 64),
        (32, 1, 64),
        (32, 64, 2),
        (2, 32, 64),
        (9, 7, 3),
        (32, 17, 64),
        (64, 64, 64),
        (64, 32, 376),
        (33, 376, 64),
        (6, 64, 64),
    ] {
        // A: rows inside a wider table (row stride k + 5) or transposed storage; B: Wᵀ-style.
        for (a_t, b_t) in [(false, false), (true, false), (false, true), (true, true)] {
            let a_store: Vec<f64> = (0..(m + 5) * (k + 5)).map(|_| rng.gen_range(-1.0..1.0)).collect();
            let b_store: Vec<f64> = (0..(k + 3) * (n + 3)).map(|_| rng.gen_range(-1.0..1.0)).collect();
            let a = if a_t { MatRef::row_major(&a_store, k, m, m + 5).t() } else { MatRef::row_major(&a_store, m, k, k + 5) };
            let b = if b_t { MatRef::row_major(&b_store, n, k, k + 3).t() } else { MatRef::row_major(&b_store, k, n, n + 3) };
            let expect = reference(&a, &b);
            for &backend in &backends {
                let mut c = vec![0.5; m * n];
                matmul_with(backend, MatMut::row_major(&mut c, m, n), a, b, false);
                let mut acc = vec![0.5; m * n];
                matmul_with(backend, MatMut::row_major(&mut acc, m, n), a, b, true);
                for i in 0..m * n {
                    assert!((c[i] - expect[i]).abs() < 1e-12, "{backend:?} {m}x{k}x{n} {a_t} {b_t}: {} vs {}", c[i], expect[i]);
                    assert!((acc[i] - expect[i] - 0.5).abs() < 1e-12, "{backend:?} accumulate");
                }
            }
        }
    }
    if !Backend::Faer.available() {
        assert!(gemm::set_backend(Backend::Faer).unwrap_err().to_string().contains("--features faer"));
    }
}

/// y = W·x + b from Wᵀ gives the bits of the row-wise mat-vec, for head and trunk widths (16-output
/// blocks and the rest), inputs with and without a tail of the four partial sums, f32 and f64.
#[test]
fn transposed_matvec_gives_the_bits_of_the_row_wise_one() {
    fn check<T: deoc::nn::Float>(rng: &mut ChaCha8Rng) {
        for &(out, inp) in &[(1, 11), (3, 64), (12, 64), (16, 17), (17, 3), (64, 11), (64, 17), (64, 64), (70, 376), (64, 0)] {
            let w: Vec<T> = (0..out * inp).map(|_| T::of_f64(rng.gen_range(-1.0..1.0))).collect();
            let wt: Vec<T> = (0..inp * out).map(|t| w[(t % out) * inp + t / out]).collect();
            let bias: Vec<T> = (0..out).map(|_| T::of_f64(rng.gen_range(-1.0..1.0))).collect();
            let x: Vec<T> = (0..inp).map(|_| T::of_f64(rng.gen_range(-2.0..2.0))).collect();
            let (mut y, mut yt) = (vec![T::ZERO; out], vec![T::ONE; out]);
            matvec_bias(&w, &bias, &x, &mut y);
            matvec_t_bias(&wt, &bias, &x, &mut yt);
            for j in 0..out {
                assert_eq!(y[j].as_f64().to_bits(), yt[j].as_f64().to_bits(), "{out}x{inp} output {j}: {} vs {}", y[j], yt[j]);
                let plain = bias[j].as_f64() + (0..inp).map(|i| w[j * inp + i].as_f64() * x[i].as_f64()).sum::<f64>();
                assert!((y[j].as_f64() - plain).abs() < 1e-4 * (1.0 + inp as f64), "{out}x{inp}: {} vs {plain}", y[j]);
            }
        }
    }
    let mut rng = ChaCha8Rng::seed_from_u64(12);
    check::<f32>(&mut rng);
    check::<f64>(&mut rng);
}

/// The `direct` kernel gives matrixmultiply's bits on every f32 shape it takes (row blocks of
/// 8, 6, 4 and the rest, 1–4 vectors of columns and column blocks past 64, depths within one of
/// matrixmultiply's blocks of 256 and across several, A row-major in a wider table or a
/// transposed view, C replaced or accumulated), and the shapes it does not take (odd widths,
/// f64) go to matrixmultiply unchanged. The CNN's shapes are among them: 266 positions × 192
/// (conv 1), depth 512 and 576 (convs 2, 3), the dense layer's 1536 × 512.
#[test]
fn direct_gemm_gives_the_bits_of_matrixmultiply() {
    let mut rng = ChaCha8Rng::seed_from_u64(21);
    let shapes = [
        (32, 17, 64),
        (32, 64, 64),
        (64, 32, 64),
        (64, 64, 64),
        (7, 64, 64),
        (6, 9, 16),
        (13, 11, 32),
        (9, 256, 48),
        (64, 257, 64),
        (32, 64, 17),
        (33, 376, 64),
        (1, 64, 64),
        (27, 513, 80),
        (13, 1100, 192),
        (266, 192, 32),
        (9, 64, 576),
        (32, 1536, 512),
        (35, 770, 1536),
    ];
    for &(m, k, n) in &shapes {
        for a_t in [false, true] {
            let a_store: Vec<f32> = (0..(m + 5) * (k + 5)).map(|_| rng.gen_range(-1.0..1.0)).collect();
            let b_store: Vec<f32> = (0..k * (n + 3)).map(|_| rng.gen_range(-1.0..1.0)).collect();
            let a = if a_t { MatRef::row_major(&a_store, k, m, m + 5).t() } else { MatRef::row_major(&a_store, m, k, k + 5) };
            let b = MatRef::row_major(&b_store, k, n, n + 3);
            for accumulate in [false, true] {
                let start: Vec<f32> = (0..m * n).map(|_| rng.gen_range(-1.0..1.0)).collect();
                let (mut direct, mut mm) = (start.clone(), start.clone());
                matmul_with(Backend::Direct, MatMut::row_major(&mut direct, m, n), a, b, accumulate);
                matmul_with(Backend::Matrixmultiply, MatMut::row_major(&mut mm, m, n), a, b, accumulate);
                for i in 0..m * n {
                    assert_eq!(
                        direct[i].to_bits(),
                        mm[i].to_bits(),
                        "{m}x{k}x{n} a_t={a_t} accumulate={accumulate} element {i}: {} vs {}",
                        direct[i],
                        mm[i]
                    );
                }
                // And both are the plain product: Σ_l A·B in f64 within f32 rounding.
                let (r, c) = (m / 2, n - 1);
                let exact: f64 = (0..k).map(|l| a.data[r * a.rs + l * a.cs] as f64 * b.data[l * b.rs + c * b.cs] as f64).sum::<f64>()
                    + if accumulate { start[r * n + c] as f64 } else { 0.0 };
                assert!((direct[r * n + c] as f64 - exact).abs() < 1e-5 * k as f64, "{m}x{k}x{n}: {} vs {exact}", direct[r * n + c]);
            }
        }
    }
}

/// The transpose (16×16 register blocks where the CPU has them, loops for the rest) moves every
/// element to its place, for f32 and f64, square, tall, wide and ragged shapes.
#[test]
fn transpose_moves_every_element_to_its_place() {
    fn check<T: deoc::nn::Float>() {
        for &(rows, cols) in &[(64, 64), (64, 17), (17, 64), (11, 64), (64, 11), (32, 48), (48, 32), (16, 16), (1, 1), (0, 5), (70, 376)] {
            let src: Vec<T> = (0..rows * cols).map(|i| T::of_f64(i as f64)).collect();
            let mut dst = vec![T::of_f64(-1.0); rows * cols];
            transpose_into(&src, rows, cols, &mut dst);
            for r in 0..rows {
                for c in 0..cols {
                    assert_eq!(dst[c * rows + r], src[r * cols + c], "{rows}x{cols} at ({r}, {c})");
                }
            }
        }
    }
    check::<f32>();
    check::<f64>();
}

#[test]
fn table_rows_are_permuted_in_place() {
    let layout = TableLayout { obs_dim: 2, act_dim: 1 };
    let mut t = SampleTable::<f32>::new(layout);
    t.resize(6);
    for i in 0..6 {
        t.row_mut(i).iter_mut().enumerate().for_each(|(j, v)| *v = (10 * i + j) as f32);
    }
    let perm = [3, 0, 5, 4, 1, 2];
    t.permute_rows(&perm, &mut Vec::new(), &mut Vec::new()).unwrap();
    for (i, &p) in perm.iter().enumerate() {
        assert_eq!(t.get(i, 0), (10 * p) as f32);
        assert_eq!(t.get(i, layout.width() - 1), (10 * p + layout.width() - 1) as f32);
    }
    // the block view of rows 2..4, columns of s_{t+1}
    let v = t.block(2..4, layout.next_obs(), 2);
    assert_eq!((v.rows, v.cols, v.rs, v.data[0], v.data[v.rs + 1]), (2, 2, layout.width(), 52.0, 43.0));
    assert!(t.permute_rows(&[0, 0, 1, 2, 3, 4], &mut Vec::new(), &mut Vec::new()).is_err(), "not a permutation");
    assert!(t.permute_rows(&[0, 1], &mut Vec::new(), &mut Vec::new()).is_err(), "wrong length");
}
