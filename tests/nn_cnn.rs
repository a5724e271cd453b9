//! The CNN trunk (im2col + GEMM): a convolution against the direct sum, the Atari trunk's
//! shapes on 80×60 frames, the backward pass against central finite differences in f64, and
//! the f32 forward against the f64 one.
#![allow(clippy::needless_range_loop)]

use deoc::nn::{Cnn, CnnCache, CnnSpec, Conv2d, ConvSpec, ImageShape};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn frames(shape: ImageShape, n: usize, seed: u64) -> Vec<Vec<u8>> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..n).map(|_| (0..shape.len()).map(|_| rng.gen()).collect()).collect()
}

#[test]
fn convolution_equals_the_direct_sum() {
    let input = ImageShape { height: 9, width: 11, channels: 3 };
    let conv = Conv2d::new(input, 4, 3, 2, 0).unwrap();
    assert_eq!((conv.output.height, conv.output.width), (4, 5));
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let params: Vec<f64> = (0..conv.range().end).map(|_| rng.gen_range(-1.0..1.0)).collect();
    let image: Vec<f64> = (0..input.len()).map(|_| rng.gen_range(-1.0..1.0)).collect();
    let mut patches = vec![0.0; conv.positions() * conv.patch_len()];
    conv.im2col(&image, |v| v, &mut patches);
    let mut out = vec![0.0; conv.positions() * 4];
    conv.forward_relu(&params, None, &patches, 1, &mut out);
    let w = &params[conv.linear.weight_range()];
    let bias = &params[conv.linear.bias_range()];
    for oy in 0..4 {
        for ox in 0..5 {
            for f in 0..4 {
                let mut z = bias[f];
                for ky in 0..3 {
                    for kx in 0..3 {
                        for c in 0..3 {
                            let x = image[((oy * 2 + ky) * 11 + ox * 2 + kx) * 3 + c];
                            z += w[f * 27 + (ky * 3 + kx) * 3 + c] * x;
                        }
                    }
                }
                let got = out[(oy * 5 + ox) * 4 + f];
                assert!((got - z.max(0.0)).abs() < 1e-12, "({oy},{ox},{f}): {got} vs {}", z.max(0.0));
            }
        }
    }
}

#[test]
fn atari_trunk_shapes_on_80_by_60_frames() {
    let input = ImageShape { height: 60, width: 80, channels: 3 };
    let cnn = Cnn::new(input, &CnnSpec::atari(), 0).unwrap();
    let out: Vec<(usize, usize, usize)> = cnn.convs.iter().map(|c| (c.output.height, c.output.width, c.output.channels)).collect();
    assert_eq!(out, vec![(14, 19, 32), (6, 8, 64), (4, 6, 64)]);
    assert_eq!(cnn.dense.in_dim, 1536);
    assert_eq!(cnn.out_dim(), 512);
    assert_eq!(cnn.num_params(), (192 * 32 + 32) + (512 * 64 + 64) + (576 * 64 + 64) + (1536 * 512 + 512));
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    let mut p = vec![0.0; cnn.num_params()];
    cnn.init(&mut p, &mut rng);
    let params: Vec<f32> = p.iter().map(|v| *v as f32).collect();
    let mut cache = CnnCache::default();
    let f = frames(input, 3, 3);
    cnn.forward_frames(&params, &f, &mut cache).unwrap();
    let feats = cnn.features(&cache);
    assert_eq!(feats.len(), 3 * 512);
    assert!(feats.iter().all(|v| v.is_finite() && *v >= 0.0));
    assert!(feats.iter().any(|v| *v > 0.0));
    // A frame of the wrong size is an error, not a panic.
    assert!(cnn.forward_frames(&params, &[vec![0u8; 10]], &mut cache).is_err());
}

fn small() -> (Cnn, ImageShape) {
    let input = ImageShape { height: 13, width: 11, channels: 3 };
    let spec =
        CnnSpec { convs: vec![ConvSpec { filters: 4, kernel: 3, stride: 2 }, ConvSpec { filters: 5, kernel: 2, stride: 1 }], dense: 6 };
    (Cnn::new(input, &spec, 0).unwrap(), input)
}

/// L = Σ c ⊙ features for fixed random weights c.
fn loss(cnn: &Cnn, params: &[f64], f: &[Vec<u8>], c: &[f64]) -> f64 {
    let mut cache = CnnCache::default();
    cnn.forward_frames(params, f, &mut cache).unwrap();
    cnn.features(&cache).iter().zip(c).map(|(a, b)| a * b).sum()
}

#[test]
fn backward_matches_finite_differences_in_f64() {
    let (cnn, input) = small();
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let mut params = vec![0.0; cnn.num_params()];
    cnn.init(&mut params, &mut rng);
    // Positive biases keep most units active (every layer's gradient is exercised).
    for l in &cnn.convs {
        params[l.linear.bias_range()].iter_mut().for_each(|b| *b = rng.gen_range(0.0..0.3));
    }
    params[cnn.dense.bias_range()].iter_mut().for_each(|b| *b = rng.gen_range(0.0..0.3));
    let f = frames(input, 3, 5);
    let c: Vec<f64> = (0..3 * cnn.out_dim()).map(|_| rng.gen_range(-1.0..1.0)).collect();
    let mut cache = CnnCache::default();
    cnn.forward_frames(&params, &f, &mut cache).unwrap();
    let mut grad = vec![f64::NAN; cnn.num_params()];
    cnn.backward(&params, &mut cache, &c, &mut grad).unwrap();
    let h = 1e-6;
    let mut checked = 0;
    for i in 0..params.len() {
        let p0 = params[i];
        params[i] = p0 + h;
        let lp = loss(&cnn, &params, &f, &c);
        params[i] = p0 - h;
        let lm = loss(&cnn, &params, &f, &c);
        params[i] = p0;
        let fd = (lp - lm) / (2.0 * h);
        assert!((grad[i] - fd).abs() <= 1e-6 + 1e-5 * fd.abs().max(grad[i].abs()), "param {i}: analytic {} vs fd {fd}", grad[i]);
        checked += usize::from(grad[i].abs() > 1e-3);
    }
    // Every layer has parameters with a real gradient.
    for r in cnn.convs.iter().map(|c| c.range()).chain([cnn.dense.range()]) {
        assert!(r.clone().any(|i| grad[i].abs() > 1e-3), "layer {r:?} has no gradient");
    }
    assert!(checked > params.len() / 2, "only {checked} of {} gradients non-trivial", params.len());
}

#[test]
fn f32_forward_matches_f64() {
    let (cnn, input) = small();
    let mut rng = ChaCha8Rng::seed_from_u64(6);
    let mut p = vec![0.0; cnn.num_params()];
    cnn.init(&mut p, &mut rng);
    let p32: Vec<f32> = p.iter().map(|v| *v as f32).collect();
    let p64: Vec<f64> = p32.iter().map(|v| f64::from(*v)).collect();
    let f = frames(input, 4, 7);
    let (mut c32, mut c64) = (CnnCache::default(), CnnCache::default());
    cnn.forward_frames(&p32, &f, &mut c32).unwrap();
    cnn.forward_frames(&p64, &f, &mut c64).unwrap();
    for (a, b) in cnn.features(&c32).iter().zip(cnn.features(&c64)) {
        assert!((f64::from(*a) - b).abs() < 1e-5 * (1.0 + b.abs()), "{a} vs {b}");
    }
}
