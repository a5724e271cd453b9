//! The pixel option-critic network (CNN under the option-critic heads): the whole loss's
//! gradient, CNN included, against central finite differences in f64 (stop-gradients of
//! spec §2: π_Ω and β do not reach the trunks); batched outputs equal single ones; the CNN's
//! parameters are in the main Adam group.
#![allow(clippy::needless_range_loop)]

use std::sync::Arc;

use deoc::nn::{
    ActOutputs, CnnSpec, ConvSpec, ImageShape, LossCoefs, LossTerms, MinibatchRows, PixelOptionCriticNet, Policy, SampleTable,
    TerminationWeights,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const FRAME: ImageShape = ImageShape { height: 13, width: 11, channels: 3 };
const N_ACTIONS: usize = 4;

fn spec() -> CnnSpec {
    CnnSpec { convs: vec![ConvSpec { filters: 3, kernel: 3, stride: 2 }, ConvSpec { filters: 4, kernel: 2, stride: 1 }], dense: 6 }
}

fn net(k: usize, seed: u64) -> PixelOptionCriticNet<f64> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut n = PixelOptionCriticNet::<f64>::new(FRAME, &spec(), N_ACTIONS, k, &[5, 4], &mut rng).unwrap();
    let cnn = n.cnn_range();
    for (i, p) in n.params_mut().iter_mut().enumerate() {
        // Perturb the head; keep the CNN near its init but with positive biases (active ReLUs).
        if cnn.contains(&i) {
            *p += 0.02 + 0.05 * rng.gen::<f64>();
        } else {
            *p += 0.3 * (rng.gen::<f64>() - 0.5);
        }
    }
    n
}

fn frame(rng: &mut ChaCha8Rng) -> Arc<[u8]> {
    (0..FRAME.len()).map(|_| rng.gen::<u8>()).collect::<Vec<u8>>().into()
}

/// A pixel table of 6 rows for option `o`, with PPO ratios away from the clip edges.
fn table(n: &mut PixelOptionCriticNet<f64>, o: usize, seed: u64) -> SampleTable<f64> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let layout = n.table_layout();
    let mut t = SampleTable::new_pixels(layout);
    let rows = 6;
    t.resize(rows);
    let ratios = [1.0, 1.1, 0.9, 1.5, 0.5, 1.05];
    let mut out = ActOutputs::with_dist(n.num_options(), n.action_dist());
    for i in 0..rows {
        let (s, s1) = (frame(&mut rng), frame(&mut rng));
        n.act_outputs_pixels(&s, &mut out).unwrap();
        let mut a = [0.0];
        out.sample_action(o, &mut rng, &mut a);
        t.set(i, layout.action(), a[0]);
        t.set(i, layout.old_log_prob(), out.log_prob(o, &a) - f64::ln(ratios[i]));
        t.set(i, layout.advantage(), if i % 2 == 0 { 1.0 } else { -0.7 } * (0.5 + rng.gen::<f64>()));
        t.set(i, layout.ret(), rng.gen::<f64>() - 0.5);
        t.set(i, layout.termination_weight(), rng.gen::<f64>() - 0.5);
        t.set_frames(i, s, s1);
    }
    t
}

fn coefs(terms: LossTerms) -> LossCoefs {
    LossCoefs { clip_eps: 0.2, ent_coef: 0.1, vf_coef: 0.7, omega_ent_coef: 0.1, terms }
}

fn loss(n: &mut PixelOptionCriticNet<f64>, t: &SampleTable<f64>, o: usize, c: &LossCoefs) -> f64 {
    let mb = MinibatchRows { option: o, table: t, rows: 0..t.rows(), termination: TerminationWeights::Column };
    n.minibatch_loss(&mb, c, None).unwrap().total
}

#[test]
fn whole_gradient_matches_finite_differences_cnn_included() {
    let h = 1e-6;
    for k in [1usize, 2] {
        let o = k - 1;
        let mut n = net(k, 3 + k as u64);
        let t = table(&mut n, o, 30 + k as u64);
        let head = n.head().layout();
        let stopped = [head.pi_omega_head.clone(), head.beta_head.clone()];
        for (terms, label) in
            [(LossTerms { policy: true, value: true, omega: false, termination: false }, "policy + value"), (LossTerms::ALL, "all terms")]
        {
            let c = coefs(terms);
            let mut g = vec![f64::NAN; n.num_params()];
            let mb = MinibatchRows { option: o, table: &t, rows: 0..t.rows(), termination: TerminationWeights::Column };
            n.minibatch_loss(&mb, &c, Some(&mut g)).unwrap();
            let mut cnn_moved = 0;
            for i in 0..n.num_params() {
                let in_stopped_heads = stopped.iter().any(|r| r.contains(&i));
                // With all terms, compare only the π_Ω and β heads (elsewhere the FD sees the
                // stopped dependence); with policy + value, everything (π_Ω and β exactly 0).
                if label == "all terms" && !in_stopped_heads {
                    continue;
                }
                let p0 = n.params()[i];
                n.params_mut()[i] = p0 + h;
                let lp = loss(&mut n, &t, o, &c);
                n.params_mut()[i] = p0 - h;
                let lm = loss(&mut n, &t, o, &c);
                n.params_mut()[i] = p0;
                let fd = (lp - lm) / (2.0 * h);
                if label != "all terms" && in_stopped_heads {
                    assert_eq!(g[i], 0.0, "{label} K={k}: stopped head param {i} moved");
                    continue;
                }
                assert!(
                    (g[i] - fd).abs() <= 1e-6 + 1e-4 * fd.abs().max(g[i].abs()),
                    "{label} K={k}: param {i} (CNN {:?}): analytic {} vs fd {fd}",
                    n.cnn_range(),
                    g[i]
                );
                if n.cnn_range().contains(&i) && g[i].abs() > 1e-4 {
                    cnn_moved += 1;
                }
            }
            if label != "all terms" {
                assert!(cnn_moved > n.cnn_range().len() / 3, "K={k}: the CNN barely receives gradient ({cnn_moved} params)");
            }
        }
    }
}

#[test]
fn batched_outputs_equal_single_ones_and_groups_cover_the_cnn() {
    let mut n = PixelOptionCriticNet::<f32>::new(
        ImageShape { height: 60, width: 80, channels: 3 },
        &CnnSpec::atari(),
        N_ACTIONS,
        2,
        &[64, 64],
        &mut ChaCha8Rng::seed_from_u64(1),
    )
    .unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    let frames: Vec<Vec<u8>> = (0..3).map(|_| (0..80 * 60 * 3).map(|_| rng.gen::<u8>()).collect()).collect();
    let mut batch = vec![ActOutputs::with_dist(2, n.action_dist()); 3];
    n.act_outputs_batch(&frames, &mut batch).unwrap();
    for (f, b) in frames.iter().zip(&batch) {
        let mut one = ActOutputs::with_dist(2, n.action_dist());
        n.act_outputs_pixels(f, &mut one).unwrap();
        assert_eq!(&one, b);
        assert_eq!(one.log_pi.len(), 2 * N_ACTIONS);
    }
    // A vector observation is refused; so is a frame of the wrong size.
    let mut out = ActOutputs::with_dist(2, n.action_dist());
    assert!(n.act_outputs(&[0.0; 4], &mut out).is_err());
    assert!(n.act_outputs_pixels(&[0u8; 7], &mut out).is_err());
    let groups = n.head().param_groups(1e-4, 5e-5);
    let main: usize = groups[0].ranges.iter().map(|r| r.len()).sum();
    let beta: usize = groups[1].ranges.iter().map(|r| r.len()).sum();
    assert_eq!(main + beta, n.num_params());
    assert!(groups[0].ranges.iter().any(|r| r.end == n.num_params() && r.start <= n.cnn_range().start));
}
