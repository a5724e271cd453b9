//! The `direct` GEMM backend (the default) learns exactly what matrixmultiply does: two
//! iterations of PPO and TDEOC (K = 2) on HalfCheetah (17 inputs: the first layer's weight
//! gradient goes through dWᵀ) and Humanoid (376 inputs: its forward stays with matrixmultiply),
//! each learner collecting its own rollouts, end with the same parameters bit for bit. Alone in
//! its test binary, because the backend is process-wide.
use deoc::algo::config::{Algo, TrainConfig};
use deoc::algo::reuse::OptionStore;
use deoc::algo::rollout::Collector;
use deoc::algo::seeding::{stream_rng, RngStream};
use deoc::algo::update::{update, UpdateBuffers};
use deoc::envs::{make, EnvOptions};
use deoc::nn::gemm::{self, Backend};
use deoc::nn::{Adam, AdamConfig, ObsNormalizer, ObsNormalizerConfig, OptionCriticNet};

/// Parameters after `iterations` iterations of `algo` on `task` with the given backend.
fn train(task: &str, algo: Algo, backend: Backend, iterations: u64) -> (Vec<f32>, Vec<f32>) {
    gemm::set_backend(backend).unwrap();
    let mut cfg = TrainConfig::for_task(task, algo).unwrap();
    cfg.seed = 4;
    cfg.steps_per_iteration = 1024;
    let mut env = make(task, &EnvOptions::default()).unwrap();
    let (od, ad) = (env.spec().obs_dim(), env.spec().act_dim());
    env.reset(None).unwrap();
    let mut collector = Collector::new(Box::new(env), cfg.num_options, cfg.seed);
    let mut net =
        OptionCriticNet::<f32>::new(od, ad, cfg.num_options, &cfg.hidden_sizes, &mut stream_rng(cfg.seed, RngStream::Init)).unwrap();
    let init = net.params().to_vec();
    let mut adam = Adam::new(net.num_params(), net.param_groups(cfg.lr, cfg.termination_lr), AdamConfig::default()).unwrap();
    let mut norm = ObsNormalizer::new(od, ObsNormalizerConfig::default());
    let mut stores: Vec<OptionStore<_>> = (0..cfg.num_options).map(|_| OptionStore::new(cfg.reuse_min_samples())).collect();
    let (mut rng, mut buffers) = (stream_rng(cfg.seed, RngStream::Minibatch), UpdateBuffers::default());
    for i in 0..iterations {
        let rollout =
            collector.collect(&cfg, &mut net, &norm, cfg.steps_per_iteration, i * cfg.steps_per_iteration as u64).unwrap().clone();
        update(&cfg, &mut net, &mut norm, &mut adam, &mut stores, &rollout, &mut rng, 0.0, &mut buffers).unwrap();
    }
    (init, net.params().to_vec())
}

#[test]
fn direct_backend_learns_the_bits_of_matrixmultiply() {
    for task in ["halfcheetah", "humanoid"] {
        for algo in [Algo::Ppo, Algo::Tdeoc] {
            let (init, direct) = train(task, algo, Backend::Direct, 2);
            let (_, mm) = train(task, algo, Backend::Matrixmultiply, 2);
            let moved = init.iter().zip(&direct).filter(|(a, b)| a != b).count();
            assert!(moved > direct.len() / 2, "{task} {algo:?}: training moved only {moved} of {} parameters", direct.len());
            let differ = direct.iter().zip(&mm).filter(|(a, b)| a.to_bits() != b.to_bits()).count();
            assert_eq!(differ, 0, "{task} {algo:?}: {differ} of {} parameters differ between direct and matrixmultiply", direct.len());
        }
    }
    gemm::set_backend(Backend::Direct).unwrap();
}
