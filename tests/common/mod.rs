//! Shared fixtures for the nn tests: a seeded small network with perturbed parameters and a
//! minibatch whose PPO ratios are controlled (some samples clip-active).
#![allow(dead_code)]

use deoc::nn::{ActOutputs, Minibatch, OptionCriticNet};
use nalgebra::DMatrix;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;

pub const OBS_DIM: usize = 5;
pub const ACT_DIM: usize = 3;
pub const HIDDEN: [usize; 2] = [7, 6];
pub const B: usize = 9;

/// Ratios ρ_i and advantage signs: (1.5, +) and (0.5, −) are clip-active (zero gradient).
pub const RATIOS: [f64; B] = [1.0, 1.1, 0.9, 1.5, 0.5, 1.5, 0.5, 1.05, 0.7];
pub const ADV_SIGN: [f64; B] = [1.0, -1.0, 1.0, 1.0, -1.0, -1.0, 1.0, 1.0, 1.0];
/// Indices where the clip is active for the fixture above.
pub const CLIP_ACTIVE: [usize; 2] = [3, 4];

pub fn normal(rng: &mut ChaCha8Rng) -> f64 {
    rng.sample(StandardNormal)
}

/// Network with K options, all parameters perturbed by N(0, 0.3²) so every gradient is non-trivial.
pub fn net(k: usize, seed: u64) -> OptionCriticNet {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut net = OptionCriticNet::new(OBS_DIM, ACT_DIM, k, &HIDDEN, &mut rng).unwrap();
    for p in net.params_mut() {
        *p += 0.3 * normal(&mut rng);
    }
    net
}

/// A minibatch of option `option` with ratios `ratios` and advantage signs `signs`.
pub fn minibatch(net: &mut OptionCriticNet, option: usize, seed: u64, ratios: &[f64], signs: &[f64]) -> Minibatch {
    let b = ratios.len();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let obs = DMatrix::from_fn(b, OBS_DIM, |_, _| normal(&mut rng));
    let next_obs = DMatrix::from_fn(b, OBS_DIM, |_, _| normal(&mut rng));
    let mut actions = DMatrix::zeros(b, ACT_DIM);
    let mut old_log_prob = vec![0.0; b];
    let mut out = ActOutputs::new(net.num_options(), ACT_DIM);
    let mut a = vec![0.0; ACT_DIM];
    for i in 0..b {
        let row: Vec<f64> = obs.row(i).iter().cloned().collect();
        net.act_outputs(&row, &mut out).unwrap();
        out.sample_action(option, &mut rng, &mut a);
        for d in 0..ACT_DIM {
            actions[(i, d)] = a[d];
        }
        old_log_prob[i] = net.log_prob(&out, option, &a) - ratios[i].ln();
    }
    let advantages = signs.iter().map(|s| s * (0.5 + rng.gen::<f64>())).collect();
    let returns = (0..b).map(|_| normal(&mut rng)).collect();
    let termination_weight = (0..b).map(|_| normal(&mut rng)).collect();
    Minibatch { option, obs, actions, old_log_prob, advantages, returns, next_obs, termination_weight }
}
