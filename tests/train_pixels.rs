//! The learner on pixels (the same learner, rollout, update, checkpoint and log as on
//! locomotion): a tiny OneRoom run stopped and resumed is bit-identical to the uninterrupted one
//! (PPO and TDEOC), with the reuse store's frames saved as u8; the same seed gives the same run
//! and another seed another; the presets of Tables A.5/A.6; and a learning smoke test: a CNN
//! option learner must learn which action a frame's colour pays for.
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

use deoc::algo::config::{Algo, LrSchedule, TrainConfig};
use deoc::algo::learner::Learner;
use deoc::algo::sample::Obs;
use deoc::checkpoint;
use deoc::envs::{make, EnvError, EnvOptions, EnvState, ObsRef, ObsShape, StepOutcome, Task, TaskKind, TaskSpec};
use deoc::log::{read_run, IterationMetrics, StopReason, StopSource};
use deoc::nn::{ActionDist, ImageShape};
use deoc::train::{run_request, Resume, RunRequest};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn tmp(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("train_pixels_{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn tiny(algo: Algo, iterations: u64) -> TrainConfig {
    let mut c = TrainConfig::for_task("oneroom", algo).unwrap();
    c.seed = 11;
    c.steps_per_iteration = 200;
    c.total_steps = iterations * 200;
    c.epochs = 1;
    c.reuse_min_samples_few_options = 40;
    c
}

struct StopAfter(u64, AtomicU64);

impl StopSource for StopAfter {
    fn stop_reason(&self) -> Option<StopReason> {
        (self.1.fetch_add(1, Ordering::SeqCst) >= self.0).then_some(StopReason::Terminate)
    }
}

fn without_timing(m: &[IterationMetrics]) -> Vec<IterationMetrics> {
    m.iter().map(|m| IterationMetrics { wall_time_s: 0.0, env_steps_per_s: 0.0, update_s: 0.0, rollout_s: 0.0, ..m.clone() }).collect()
}

#[test]
fn presets_follow_tables_a5_and_a6() {
    for task in ["oneroom", "miniworld-tmaze", "sidewalk"] {
        let oc = TrainConfig::for_task(task, Algo::Oc).unwrap();
        let tdeoc = TrainConfig::for_task(task, Algo::Tdeoc).unwrap();
        for c in [&oc, &tdeoc] {
            assert_eq!(
                (c.epochs, c.ent_coef, c.lr_schedule, c.bonus_scale, c.tau, c.steps_per_iteration),
                (4, 0.1, LrSchedule::Linear, 0.01, 0.0, 2048)
            );
            assert_eq!((c.clip_eps, c.gamma, c.gae_lambda, c.reward_scale, c.num_options), (0.2, 0.99, 0.95, 1.0, 2));
        }
        assert_eq!((oc.lr, tdeoc.lr), (3e-4, 1e-4));
        assert_eq!(tdeoc.termination_lr, 1e-4 * 2.0 / 3.0);
        assert_eq!(oc.total_steps, if task == "oneroom" { 500_000 } else { 2_000_000 });
    }
    let ppo = TrainConfig::for_task("oneroom", Algo::Ppo).unwrap();
    assert_eq!((ppo.num_options, ppo.minibatch_size, ppo.epochs), (1, 64, 4));
}

#[test]
fn tiny_oneroom_run_resumes_bit_identically() {
    for algo in [Algo::Ppo, Algo::Tdeoc] {
        let cfg = tiny(algo, 4);
        let options = EnvOptions::default();
        let reference_dir = tmp(&format!("ref_{algo}"));
        let reference = run_request(&RunRequest::new(cfg.clone(), options.clone(), &reference_dir), &AtomicBool::new(false)).unwrap();
        let reference = read_run(&reference.log).unwrap();
        let dir = tmp(&format!("stop_{algo}"));
        let mut req = RunRequest::new(cfg.clone(), options.clone(), &dir);
        req.checkpoint_every = 100;
        let first = run_request(&req, &StopAfter(2, AtomicU64::new(0))).unwrap();
        assert!(first.interrupted && first.iterations == 2);
        // The checkpoint keeps the reuse store's frames as u8 (80 × 60 × 3 bytes each).
        let saved = checkpoint::load_latest(&dir, &first.run_stem).unwrap().checkpoint.learner;
        assert!(matches!(saved.collector.env, EnvState::MiniWorld(_)));
        for s in saved.stores.iter().flat_map(|s| s.samples()) {
            match (&s.obs, &s.next_obs) {
                (Obs::Pixels(a), Obs::Pixels(b)) => assert_eq!((a.len(), b.len()), (14_400, 14_400)),
                other => panic!("a pixel sample holds {other:?}"),
            }
        }
        req.resume = Resume::Required;
        let second = run_request(&req, &AtomicBool::new(false)).unwrap();
        assert_eq!(second.resumed_from, Some(2));
        let joined = read_run(&first.log).unwrap();
        assert_eq!(without_timing(&reference.iterations), without_timing(&joined.iterations), "{algo}: metrics differ after resume");
        assert_eq!(reference.episodes, joined.episodes, "{algo}: episodes differ after resume");
        assert_eq!(reference.metadata["task"]["n_actions"], "4");
    }
}

#[test]
fn same_seed_same_run_other_seed_other_run() {
    let run = |seed: u64| {
        let mut cfg = tiny(Algo::Tdeoc, 2);
        cfg.seed = seed;
        let mut l = Learner::new(cfg, make("oneroom", &EnvOptions::default()).unwrap()).unwrap();
        let m: Vec<IterationMetrics> = (0..2).map(|_| l.iterate().unwrap().metrics).collect();
        (without_timing(&m), l.save_state().unwrap().model)
    };
    let (a, pa) = run(5);
    let (b, pb) = run(5);
    assert_eq!(a, b);
    assert_eq!(pa, pb);
    let (c, pc) = run(6);
    assert_ne!(pa, pc);
    assert_ne!(a, c);
}

/// A one-step pixel task: the frame is red or blue (one draw), action 0 pays 1 on red, action 1
/// on blue, every other answer 0. A learner that reads the frame scores ≈ 1; one that does not, ≤ 0.5.
struct ColourBandit {
    spec: TaskSpec,
    frame: Vec<u8>,
    red: bool,
    rng: ChaCha8Rng,
}

const BANDIT_FRAME: ImageShape = ImageShape { height: 36, width: 40, channels: 3 };

impl ColourBandit {
    fn new() -> ColourBandit {
        let spec = TaskSpec {
            name: "colour-bandit".into(),
            kind: TaskKind::Pixel,
            obs: ObsShape::Pixels(BANDIT_FRAME),
            actions: ActionDist::Categorical { n_actions: 4 },
            action_low: Vec::new(),
            action_high: Vec::new(),
            max_episode_steps: 1,
            dt: None,
        };
        ColourBandit { spec, frame: vec![0; BANDIT_FRAME.len()], red: false, rng: ChaCha8Rng::seed_from_u64(0) }
    }

    fn draw(&mut self) {
        self.red = self.rng.gen();
        let px: [u8; 3] = if self.red { [200, 30, 30] } else { [30, 30, 200] };
        for (i, v) in self.frame.iter_mut().enumerate() {
            *v = px[i % 3];
        }
    }
}

impl Task for ColourBandit {
    fn spec(&self) -> &TaskSpec {
        &self.spec
    }
    fn reset(&mut self, seed: Option<u64>) -> Result<ObsRef<'_>, EnvError> {
        if let Some(s) = seed {
            self.rng = ChaCha8Rng::seed_from_u64(s);
        }
        self.draw();
        Ok(ObsRef::Pixels(&self.frame))
    }
    fn step(&mut self, action: &[f64]) -> Result<StepOutcome, EnvError> {
        let right = if self.red { 0.0 } else { 1.0 };
        let reward = if action[0] == right { 1.0 } else { 0.0 };
        self.draw();
        Ok(StepOutcome { reward, terminated: true, truncated: false, terms: Vec::new() })
    }
    fn observation(&self) -> ObsRef<'_> {
        ObsRef::Pixels(&self.frame)
    }
    fn agent_position(&self) -> [f64; 2] {
        [0.0, 0.0]
    }
    fn save_state(&self) -> Result<EnvState, EnvError> {
        Err(EnvError::NoSavedState { task: "colour-bandit".into() })
    }
    fn restore_state(&mut self, _: &EnvState) -> Result<(), EnvError> {
        Err(EnvError::NoSavedState { task: "colour-bandit".into() })
    }
}

#[test]
fn cnn_option_learner_learns_which_action_a_colour_pays() {
    let mut cfg = TrainConfig::for_task("oneroom", Algo::Tdeoc).unwrap();
    cfg.task = "colour-bandit".into();
    cfg.seed = 3;
    cfg.steps_per_iteration = 256;
    cfg.total_steps = 12 * 256;
    cfg.lr = 1e-3;
    cfg.termination_lr = 1e-3 * 2.0 / 3.0;
    cfg.ent_coef = 0.01;
    cfg.reuse_min_samples_few_options = 64;
    let env = ColourBandit::new();
    let mut l = Learner::new(cfg, env).unwrap();
    let mut rewards = Vec::new();
    while !l.done() {
        rewards.push(l.iterate().unwrap().metrics.episode_return_mean.unwrap());
    }
    eprintln!("colour bandit: mean reward per iteration {rewards:?}");
    let first = rewards[0];
    let last = (rewards[rewards.len() - 2] + rewards[rewards.len() - 1]) / 2.0;
    assert!(first < 0.45, "an untrained policy is near chance (0.25): {rewards:?}");
    assert!(last > 0.8, "the learner did not learn to read the frame: {rewards:?}");
}
