//! The hot-path kernels of the network: the vectorisable tanh against `f64::tanh`, the dot
//! product and the row-major mat-vec against plain loops.
use deoc::nn::kernels::{dot, matvec_bias, tanh_slice};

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
    for scale in [
        1e-300, 1e-12, 1e-6, 1e-3, 0.1, 0.35, 0.5, 1.0, 2.0, 5.0, 10.0, 25.0, 1e3,
    ] {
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
    xs.extend([
        0.0,
        19.0,
        19.5,
        20.0,
        20.5,
        700.0,
        1e308,
        f64::MAX,
        f64::MIN_POSITIVE,
    ]);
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
    assert!(
        worst.0 <= 4,
        "worst tanh error {} ulp at x = {:e}",
        worst.0,
        worst.1
    );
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

/// Rough timing of the kernel tanh against `f64::tanh` (`--ignored --nocapture`).
#[test]
#[ignore]
fn time_tanh() {
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let orig: Vec<f64> = (0..4096).map(|_| rng.gen_range(-3.0..3.0)).collect();
    let mut xs = orig.clone();
    let time = |f: &mut dyn FnMut(&mut [f64]), xs: &mut Vec<f64>| {
        let mut best = f64::INFINITY;
        for _ in 0..20 {
            let t = std::time::Instant::now();
            for _ in 0..50 {
                xs.copy_from_slice(&orig);
                f(xs);
            }
            best = best.min(t.elapsed().as_secs_f64() / (50.0 * 4096.0));
        }
        best * 1e9
    };
    let fast = time(&mut |x| tanh_slice(x), &mut xs);
    let libm = time(&mut |x| x.iter_mut().for_each(|v| *v = v.tanh()), &mut xs);
    let copy = time(&mut |_| {}, &mut xs);
    println!("ns/elem: kernel tanh {fast:.2}, f64::tanh {libm:.2}, copy only {copy:.2}");
}
