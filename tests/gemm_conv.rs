//! The `direct` kernel's convolution products that read the im2col patch matrix in the images
//! (`gemm::conv_forward`, `gemm::conv_weight_grad`) give the bits of matmul on im2col's table,
//! with matrixmultiply and with `direct`, on the pixel CNN's three convolutions (depths across
//! the blocks of 256, runs of 24, 128 and 192 values) and on small odd geometries; products the
//! kernel does not take are refused with C untouched; and the whole CNN trunk's forward and
//! backward (features, every gradient) are the same bits with `direct` and matrixmultiply.
//! The backend is process-wide: each test holds `LOCK`.
use std::sync::Mutex;

use deoc::nn::gemm::{self, matmul_with, Backend, ConvPatches, MatMut, MatRef};
use deoc::nn::mlp::WeightsT;
use deoc::nn::{Cnn, CnnCache, CnnSpec, Conv2d, ImageShape};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

static LOCK: Mutex<()> = Mutex::new(());

fn lock() -> std::sync::MutexGuard<'static, ()> {
    LOCK.lock().unwrap_or_else(|e| e.into_inner())
}

fn bits(v: &[f32]) -> Vec<u32> {
    v.iter().map(|x| x.to_bits()).collect()
}

/// (height, width, channels, kernel, stride, filters, batch).
const GEOMETRIES: [(usize, usize, usize, usize, usize, usize, usize); 6] = [
    (60, 80, 3, 8, 4, 32, 3),  // conv 1 of the Atari trunk: runs of 24, depth 192
    (14, 19, 32, 4, 2, 64, 5), // conv 2: runs of 128, depth 512
    (6, 8, 64, 3, 1, 64, 7),   // conv 3: runs of 192, depth 576 (blocks of 256 across runs)
    (60, 80, 3, 8, 4, 32, 1),  // the rollout's single frame
    (9, 11, 16, 3, 2, 16, 4),  // odd sides, stride 2
    (7, 10, 48, 2, 1, 48, 2),  // width units of 16 that are not powers of two
];

#[test]
fn conv_products_from_the_images_equal_matmul_on_the_patch_table() {
    let _guard = lock();
    gemm::set_backend(Backend::Direct).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    for (h, w, ch, k, s, filters, batch) in GEOMETRIES {
        let input = ImageShape { height: h, width: w, channels: ch };
        let conv = Conv2d::new(input, filters, k, s, 0).unwrap();
        let images: Vec<f32> = (0..batch * input.len()).map(|_| rng.gen_range(-1.0f32..1.0)).collect();
        let p = ConvPatches { images: &images, height: h, width: w, channels: ch, kernel: k, stride: s, batch };
        let (rows, depth) = (p.rows(), p.cols());
        assert_eq!((rows, depth), (batch * conv.positions(), conv.patch_len()));
        // The table is im2col's.
        let table = p.to_table();
        let mut im2col = vec![0f32; rows * depth];
        for b in 0..batch {
            let n = conv.positions() * depth;
            conv.im2col(&images[b * input.len()..(b + 1) * input.len()], |v: f32| v, &mut im2col[b * n..(b + 1) * n]);
        }
        assert_eq!(bits(&table), bits(&im2col));
        let x = MatRef::row_major(&table, rows, depth, depth);
        let what = format!("{h}×{w}×{ch} k{k} s{s} → {filters}, batch {batch}");

        // Forward: patches · Wᵀ.
        let wt: Vec<f32> = (0..depth * filters).map(|_| rng.gen_range(-0.3f32..0.3)).collect();
        let wtv = MatRef::row_major(&wt, depth, filters, filters);
        let mut want = vec![0f32; rows * filters];
        matmul_with(Backend::Matrixmultiply, MatMut::row_major(&mut want, rows, filters), x, wtv, false);
        let mut direct_table = vec![0f32; rows * filters];
        matmul_with(Backend::Direct, MatMut::row_major(&mut direct_table, rows, filters), x, wtv, false);
        assert_eq!(bits(&direct_table), bits(&want), "{what}: direct on the table");
        let mut got = vec![f32::NAN; rows * filters];
        let taken = gemm::conv_forward(MatMut::row_major(&mut got, rows, filters), &p, wtv);
        if gemm::direct_takes::<f32>(depth, filters) && rows * depth * filters >= 1 << 20 {
            assert!(taken, "{what}: forward not taken");
        }
        if taken {
            assert_eq!(bits(&got), bits(&want), "{what}: forward");
        } else {
            assert!(got.iter().all(|v| v.is_nan()), "{what}: a refused forward wrote C");
        }

        // Weight gradient: dZᵀ · patches, dZ row-major (B·P × filters).
        let dz: Vec<f32> = (0..rows * filters).map(|_| rng.gen_range(-1.0f32..1.0)).collect();
        let dzt = MatRef::row_major(&dz, rows, filters, filters).t();
        let mut want = vec![0f32; filters * depth];
        matmul_with(Backend::Matrixmultiply, MatMut::row_major(&mut want, filters, depth), dzt, x, false);
        let mut got = vec![f32::NAN; filters * depth];
        let taken = gemm::conv_weight_grad(MatMut::row_major(&mut got, filters, depth), dzt, &p);
        if gemm::direct_takes::<f32>(rows, depth) && rows * depth * filters >= 1 << 20 {
            assert!(taken, "{what}: weight gradient not taken");
        }
        if taken {
            assert_eq!(bits(&got), bits(&want), "{what}: weight gradient");
        } else {
            assert!(got.iter().all(|v| v.is_nan()), "{what}: a refused weight gradient wrote C");
        }
    }
}

#[test]
fn refused_shapes_leave_c_untouched() {
    let _guard = lock();
    gemm::set_backend(Backend::Direct).unwrap();
    // 3·3·5 = 45 patch values: no multiple of 16 for the weight gradient's columns.
    let images = vec![0.5f32; 2 * 9 * 11 * 5];
    let p = ConvPatches { images: &images, height: 9, width: 11, channels: 5, kernel: 3, stride: 2, batch: 2 };
    let (rows, depth) = (p.rows(), p.cols());
    let dz = vec![1f32; rows * 16];
    let mut c = vec![f32::NAN; 16 * depth];
    assert!(!gemm::conv_weight_grad(MatMut::row_major(&mut c, 16, depth), MatRef::row_major(&dz, rows, 16, 16).t(), &p));
    assert!(c.iter().all(|v| v.is_nan()));
    // Images too short for the batch.
    let short = ConvPatches { images: &images[..images.len() - 1], ..p };
    let wt = vec![1f32; depth * 16];
    let mut c = vec![f32::NAN; rows * 16];
    assert!(!gemm::conv_forward(MatMut::row_major(&mut c, rows, 16), &short, MatRef::row_major(&wt, depth, 16, 16)));
    assert!(c.iter().all(|v| v.is_nan()));
    // Another backend: never taken.
    gemm::set_backend(Backend::Matrixmultiply).unwrap();
    let mut c = vec![f32::NAN; rows * 16];
    assert!(!gemm::conv_forward(MatMut::row_major(&mut c, rows, 16), &p, MatRef::row_major(&wt, depth, 16, 16)));
    gemm::set_backend(Backend::Direct).unwrap();
}

/// Features and trunk gradient of one forward and backward of the Atari trunk on `frames`.
fn trunk(backend: Backend, cnn: &Cnn, params: &[f32], frames: &[Vec<u8>], d_features: &[f32]) -> (Vec<u32>, Vec<u32>) {
    gemm::set_backend(backend).unwrap();
    let mut wt = WeightsT::default();
    let weights_t = cnn.forward_takes_weights_t::<f32>().then(|| wt.refresh(params, cnn.conv_layers()));
    let mut cache = CnnCache::default();
    cnn.forward_frames_with(params, weights_t, None, frames, &mut cache).unwrap();
    let features = bits(cnn.features(&cache));
    let mut grad = vec![0f32; params.len()];
    cnn.backward(params, &mut cache, d_features, &mut grad).unwrap();
    gemm::set_backend(Backend::Direct).unwrap();
    (features, bits(&grad))
}

#[test]
fn atari_trunk_is_the_same_bits_with_direct_and_matrixmultiply() {
    let _guard = lock();
    let frame = ImageShape { height: 60, width: 80, channels: 3 };
    let cnn = Cnn::new(frame, &CnnSpec::atari(), 0).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let mut p64 = vec![0f64; cnn.num_params()];
    cnn.init(&mut p64, &mut rng);
    // Non-zero biases, so that the ReLUs cut somewhere.
    for c in &cnn.convs {
        p64[c.linear.bias_range()].iter_mut().for_each(|b| *b = rng.gen_range(-0.05..0.05));
    }
    let params: Vec<f32> = p64.iter().map(|v| *v as f32).collect();
    // 64 and 32 (the minibatches), 8 (an epoch's last), 1 (the rollout).
    for batch in [64, 32, 8, 1] {
        let frames: Vec<Vec<u8>> = (0..batch).map(|_| (0..frame.len()).map(|_| rng.gen()).collect()).collect();
        let d: Vec<f32> = (0..batch * cnn.out_dim()).map(|_| rng.gen_range(-1.0f32..1.0)).collect();
        let direct = trunk(Backend::Direct, &cnn, &params, &frames, &d);
        let mm = trunk(Backend::Matrixmultiply, &cnn, &params, &frames, &d);
        assert_eq!(direct.0, mm.0, "batch {batch}: features");
        assert_eq!(direct.1, mm.1, "batch {batch}: gradient");
        assert!(direct.1.iter().any(|b| *b != 0), "batch {batch}: a gradient at all");
    }
}
