//! `termination_adam = original` (spec §9 row 3): the original code's one Adam stepped twice per
//! minibatch, the termination loss alone at `termination_lr` and then the rest at `lr`. Its
//! signature, against the spec's separate group: twice the Adam steps, and β weights that move
//! even at `termination_lr = 0`, pushed by the shared moments of the main step.
use deoc::algo::config::{Algo, SpecOrOriginal, TrainConfig};
use deoc::algo::reuse::OptionStore;
use deoc::algo::rollout::Collector;
use deoc::algo::seeding::{stream_rng, RngStream};
use deoc::algo::update::{update, UpdateBuffers};
use deoc::envs::{make, EnvOptions};
use deoc::nn::{Adam, AdamConfig, ObsNormalizer, ObsNormalizerConfig, OptionCriticNet};

/// (β head before, β head after, Adam steps, minibatches) of one Hopper iteration.
fn one_iteration(algo: Algo, termination_adam: SpecOrOriginal, termination_lr: f64) -> (Vec<f32>, Vec<f32>, u64, usize) {
    let mut cfg = TrainConfig::for_task("hopper", algo).unwrap();
    cfg.seed = 6;
    cfg.steps_per_iteration = 512;
    cfg.epochs = 2;
    cfg.termination_adam = termination_adam;
    cfg.termination_lr = termination_lr;
    cfg.validate().unwrap();
    let mut env = make("hopper", &EnvOptions::default()).unwrap();
    let (od, ad) = (env.spec().obs_dim(), env.spec().act_dim());
    env.reset(None).unwrap();
    let mut collector = Collector::new(Box::new(env), cfg.num_options, cfg.seed);
    let mut net =
        OptionCriticNet::<f32>::new(od, ad, cfg.num_options, &cfg.hidden_sizes, &mut stream_rng(cfg.seed, RngStream::Init)).unwrap();
    let beta = net.layout().beta_head;
    let before = net.params()[beta.clone()].to_vec();
    let mut adam = Adam::new(net.num_params(), net.param_groups(cfg.lr, cfg.termination_lr), AdamConfig::default()).unwrap();
    let mut norm = ObsNormalizer::new(od, ObsNormalizerConfig::default());
    let mut stores: Vec<OptionStore<_>> = (0..cfg.num_options).map(|_| OptionStore::new(cfg.reuse_min_samples())).collect();
    let (mut rng, mut buffers) = (stream_rng(cfg.seed, RngStream::Minibatch), UpdateBuffers::default());
    let rollout = collector.collect(&cfg, &mut net, &norm, cfg.steps_per_iteration, 0).unwrap().clone();
    let stats = update(&cfg, &mut net, &mut norm, &mut adam, &mut stores, &rollout, &mut rng, 0.0, &mut buffers).unwrap();
    (before, net.params()[beta].to_vec(), adam.steps(), stats.minibatches)
}

#[test]
fn two_adam_steps_per_minibatch_and_momentum_moves_beta_at_a_zero_termination_lr() {
    for algo in [Algo::Oc, Algo::Tdeoc] {
        let (before, after, steps, minibatches) = one_iteration(algo, SpecOrOriginal::Spec, 0.0);
        assert!(minibatches > 0);
        assert_eq!(steps, minibatches as u64, "{algo}: one step per minibatch");
        assert_eq!(before, after, "{algo}: the β group at lr 0 does not move");
        let (before, after, steps, minibatches) = one_iteration(algo, SpecOrOriginal::Original, 0.0);
        assert_eq!(steps, 2 * minibatches as u64, "{algo}: two steps per minibatch");
        let moved = before.iter().zip(&after).filter(|(a, b)| a != b).count();
        assert!(moved > after.len() / 2, "{algo}: the main step's momentum moves β: {moved} of {}", after.len());
        // With its own lr the termination step moves β further still, and differently.
        let (_, stepped, _, _) = one_iteration(algo, SpecOrOriginal::Original, 5e-7);
        assert_ne!(stepped, after, "{algo}");
    }
    // PPO has no termination step to make.
    let mut cfg = TrainConfig::for_task("hopper", Algo::Ppo).unwrap();
    cfg.termination_adam = SpecOrOriginal::Original;
    assert!(cfg.validate().unwrap_err().to_string().contains("termination_adam = spec"));
}
