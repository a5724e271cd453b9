//! float32 and float64 training agree on the first iterations: the same init (f32 = the f64
//! draw rounded), the same rollouts (collected by the f64 learner) and the same minibatch
//! shuffles go through the update in each precision for three iterations of PPO and TDEOC on
//! Hopper. Tolerances: the parameter changes differ by < 1e-4 (relative L2 norm; measured ≈ 1e-5),
//! the loss terms by < 1e-4 of their scale and approx-KL by < 5e-4 (measured ≤ 5e-5); clip
//! fractions are equal. In f64 the gradient checks hold (nn_gradcheck).
use deoc::algo::config::{Algo, TrainConfig};
use deoc::algo::rollout::Collector;
use deoc::algo::seeding::{stream_rng, RngStream};
use deoc::algo::update::{update, UpdateBuffers};
use deoc::envs::{make, EnvOptions};
use deoc::nn::{Adam, AdamConfig, Float, ObsNormalizer, ObsNormalizerConfig, OptionCriticNet};

/// One precision's learner parts.
struct Parts<T> {
    net: OptionCriticNet<T>,
    adam: Adam<T>,
    norm: ObsNormalizer,
    stores: Vec<deoc::algo::reuse::OptionStore<deoc::algo::sample::Sample>>,
    rng: rand_chacha::ChaCha8Rng,
    buffers: UpdateBuffers<T>,
}

fn parts<T: Float>(cfg: &TrainConfig, obs_dim: usize, act_dim: usize) -> Parts<T> {
    let net = OptionCriticNet::<T>::new(obs_dim, act_dim, cfg.num_options, &cfg.hidden_sizes, &mut stream_rng(cfg.seed, RngStream::Init))
        .unwrap();
    let adam = Adam::new(net.num_params(), net.param_groups(cfg.lr, cfg.termination_lr), AdamConfig::default()).unwrap();
    let norm = ObsNormalizer::new(obs_dim, ObsNormalizerConfig::default());
    let stores = (0..cfg.num_options).map(|_| deoc::algo::reuse::OptionStore::new(cfg.reuse_min_samples())).collect();
    Parts { net, adam, norm, stores, rng: stream_rng(cfg.seed, RngStream::Minibatch), buffers: UpdateBuffers::default() }
}

fn rel(a: f64, b: f64, scale: f64) -> f64 {
    (a - b).abs() / scale.max(1e-12)
}

#[test]
fn f32_and_f64_updates_agree_on_the_first_iterations() {
    for algo in [Algo::Ppo, Algo::Tdeoc] {
        let mut cfg = TrainConfig::for_task("hopper", algo).unwrap();
        cfg.seed = 3;
        let mut env = make("hopper", &EnvOptions::default()).unwrap();
        let (od, ad) = (env.spec().obs_dim(), env.spec().act_dim());
        env.reset(None).unwrap();
        let mut collector = Collector::new(Box::new(env), cfg.num_options, cfg.seed);
        let mut p64 = parts::<f64>(&cfg, od, ad);
        let mut p32 = parts::<f32>(&cfg, od, ad);
        let init: Vec<f64> = p64.net.params().to_vec();
        for (a, b) in init.iter().zip(p32.net.params()) {
            assert_eq!(*b, *a as f32, "f32 init is the f64 draw rounded");
        }
        for iteration in 0..3 {
            let rollout = collector.collect(&cfg, &mut p64.net, &p64.norm, cfg.steps_per_iteration, iteration * 2048).unwrap().clone();
            let s64 =
                update(&cfg, &mut p64.net, &mut p64.norm, &mut p64.adam, &mut p64.stores, &rollout, &mut p64.rng, 0.0, &mut p64.buffers)
                    .unwrap();
            let s32 =
                update(&cfg, &mut p32.net, &mut p32.norm, &mut p32.adam, &mut p32.stores, &rollout, &mut p32.rng, 0.0, &mut p32.buffers)
                    .unwrap();
            assert_eq!(s64.minibatches, s32.minibatches);
            assert_eq!(s64.trained, s32.trained);
            let (a, b) = (&s64.loss, &s32.loss);
            let scale = a.value_loss.abs().max(1e-3);
            for (what, x, y, s, tol) in [
                ("value loss", a.value_loss, b.value_loss, scale, 1e-4),
                ("policy loss", a.policy_loss, b.policy_loss, a.policy_loss.abs().max(0.01), 1e-4),
                ("entropy", a.entropy, b.entropy, a.entropy.abs(), 1e-4),
                ("approx kl", a.approx_kl, b.approx_kl, a.approx_kl.abs().max(1e-3), 5e-4),
                ("clip fraction", a.clip_fraction, b.clip_fraction, 1.0, 1e-12),
                ("termination loss", a.termination_loss, b.termination_loss, a.termination_loss.abs().max(0.01), 1e-4),
            ] {
                let r = rel(x, y, s);
                eprintln!("{algo} iteration {iteration}: {what} f64 {x:.6e} f32 {y:.6e} (relative {r:.1e})");
                assert!(r < tol, "{algo} iteration {iteration}: {what} f64 {x} vs f32 {y}");
            }
            // The parameter changes since init agree to 1e-4 (relative L2 norm).
            let (mut diff, mut norm) = (0.0, 0.0);
            for ((p, q), i) in p64.net.params().iter().zip(p32.net.params()).zip(&init) {
                diff += (p - *q as f64).powi(2);
                norm += (p - i).powi(2);
            }
            let r = (diff / norm).sqrt();
            eprintln!("{algo} iteration {iteration}: |Δθ32 − Δθ64| / |Δθ64| = {r:.2e}");
            assert!(r < 1e-4, "{algo} iteration {iteration}: parameter changes differ by {r}");
            assert!(norm > 0.0);
        }
    }
}
