//! The learner: one struct for PPO, OC (PPOC), DEOC and TDEOC — the algorithms are settings
//! of `TrainConfig` (spec §1), K = 1 is PPO. Each `iterate` is one rollout of T steps (§3)
//! and one update (§5–§7), and returns the iteration's metrics (§11).
use super::config::TrainConfig;
use super::error::ConfigError;
use super::reuse::OptionStore;
use super::rollout::{Collector, CollectorState, Rollout, RolloutError};
use super::evaluate::{evaluate, EvalEpisode};
use super::sample::Sample;
use super::seeding::{eval_seed, stream_rng, RngStream};
use super::update::{update, UpdateError, UpdateStats};
use crate::envs::Env;
use crate::log::messages::{EpisodeRecord, IterationMetrics};
use crate::nn::{Adam, AdamConfig, AdamVariant, NnError, ObsNormalizer, ObsNormalizerConfig, OptionCriticNet};
use rand_chacha::ChaCha8Rng;
use std::time::Instant;

/// Errors of training.
#[derive(Debug, thiserror::Error)]
pub enum TrainError {
    /// The configuration is invalid.
    #[error("invalid configuration: {0}")]
    Config(#[from] ConfigError),
    /// The configuration does not fit the task.
    #[error("the configuration is for task {config} but the environment is {env}")]
    TaskMismatch {
        /// Task in the configuration.
        config: String,
        /// Task of the environment.
        env: String,
    },
    /// Network construction or shapes.
    #[error(transparent)]
    Nn(#[from] NnError),
    /// The rollout failed.
    #[error(transparent)]
    Rollout(#[from] RolloutError),
    /// The update failed.
    #[error(transparent)]
    Update(#[from] UpdateError),
    /// A saved state (checkpoint) does not fit this configuration and task.
    #[error("the saved learner state does not fit: {0}")]
    StateMismatch(String),
    /// The task refused its saved state.
    #[error(transparent)]
    Env(#[from] crate::envs::EnvError),
}

/// Everything of a [`Learner`] that changes during training, saved between iterations: with
/// the same configuration and task, [`Learner::from_state`] continues bit for bit.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LearnerState {
    /// Iterations done.
    pub iteration: u64,
    /// Environment steps done.
    pub global_step: u64,
    /// Wall-clock seconds of training so far (for `wall_time_s`).
    pub wall_time_s: f64,
    /// Network parameters (flat, `OptionCriticNet::params` order).
    pub params: Vec<f64>,
    /// Both Adam groups' moments, step count and learning rates.
    pub adam: Adam,
    /// The observation normaliser.
    pub normalizer: ObsNormalizer,
    /// The per-option reuse stores (spec §7).
    pub stores: Vec<OptionStore<Sample>>,
    /// The minibatch-shuffling stream.
    pub rng_minibatch: ChaCha8Rng,
    /// The rollout's persistent state (RNG streams, option, the task mid-episode).
    pub collector: CollectorState,
}

/// Everything one iteration produced.
#[derive(Debug, Clone)]
pub struct IterationOutput {
    /// Metrics for `/train/iteration`.
    pub metrics: IterationMetrics,
    /// Finished episodes for `/train/episode`.
    pub episodes: Vec<EpisodeRecord>,
    /// Physics warnings that ended an episode: (global step, message).
    pub physics_warnings: Vec<(u64, String)>,
    /// Task switches (transfer tasks): (global step, what changed).
    pub task_switches: Vec<(u64, crate::envs::TaskSwitch)>,
    /// Paths of episodes that ended this iteration, if it was sampled (see
    /// [`Learner::set_trajectory_every`]).
    pub trajectories: Vec<crate::log::TrajectoryRecord>,
}

/// The option-critic learner (PPO when K = 1).
pub struct Learner {
    cfg: TrainConfig,
    net: OptionCriticNet,
    norm: ObsNormalizer,
    adam: Adam,
    stores: Vec<OptionStore<Sample>>,
    collector: Collector,
    rng_minibatch: ChaCha8Rng,
    iteration: u64,
    global_step: u64,
    started: Instant,
    /// Wall-clock seconds of training before this process (resumed runs).
    wall_time_before_s: f64,
    /// Keep episode paths every this many iterations.
    trajectory_every: Option<u64>,
}

impl Learner {
    /// A learner for `cfg` on `env`; validates the configuration first.
    pub fn new(cfg: TrainConfig, env: Box<dyn Env>) -> Result<Learner, TrainError> {
        cfg.validate()?;
        if cfg.task != env.spec().name {
            return Err(TrainError::TaskMismatch { config: cfg.task.clone(), env: env.spec().name.clone() });
        }
        let (obs_dim, act_dim, k) = (env.spec().obs_dim, env.spec().act_dim, cfg.num_options);
        let mut init_rng = stream_rng(cfg.seed, RngStream::Init);
        let mut net = OptionCriticNet::new(obs_dim, act_dim, k, &cfg.hidden_sizes, &mut init_rng)?;
        apply_init_settings(&cfg, &mut net, &mut init_rng);
        let norm = ObsNormalizer::new(
            obs_dim,
            ObsNormalizerConfig { init_count: cfg.obs_norm_init_count, var_floor: cfg.obs_std_floor.powi(2), clip: cfg.obs_clip },
        );
        let adam = Adam::new(
            net.num_params(),
            net.param_groups(cfg.lr, cfg.termination_lr),
            AdamConfig { beta1: cfg.adam_beta1, beta2: cfg.adam_beta2, eps: cfg.adam_eps, variant: AdamVariant::Baselines },
        )?;
        let stores = (0..k).map(|_| OptionStore::with_rule(cfg.reuse_min_samples(), cfg.reuse_rule)).collect();
        let collector = Collector::new(env, k, cfg.seed);
        let rng_minibatch = stream_rng(cfg.seed, RngStream::Minibatch);
        Ok(Learner { cfg, net, norm, adam, stores, collector, rng_minibatch, iteration: 0, global_step: 0, started: Instant::now(), wall_time_before_s: 0.0, trajectory_every: None })
    }

    /// A learner for `cfg` on `env` that continues from `state` (saved by [`Learner::save_state`]
    /// under the same configuration); sizes are checked.
    pub fn from_state(cfg: TrainConfig, env: Box<dyn Env>, state: &LearnerState) -> Result<Learner, TrainError> {
        let mut l = Learner::new(cfg, env)?;
        let mismatch = |what: &str, expected: usize, got: usize| TrainError::StateMismatch(format!("{what}: expected {expected}, the state has {got}"));
        let k = l.cfg.num_options;
        if state.params.len() != l.net.num_params() {
            return Err(mismatch("network parameters", l.net.num_params(), state.params.len()));
        }
        if state.adam.len() != l.net.num_params() || state.adam.groups.len() != l.adam.groups.len() {
            return Err(mismatch("Adam moments", l.net.num_params(), state.adam.len()));
        }
        if state.normalizer.obs_dim() != l.norm.obs_dim() {
            return Err(mismatch("normaliser dimensions", l.norm.obs_dim(), state.normalizer.obs_dim()));
        }
        if state.stores.len() != k {
            return Err(mismatch("reuse stores (one per option)", k, state.stores.len()));
        }
        if state.collector.option >= k {
            return Err(mismatch("active option below K", k, state.collector.option));
        }
        l.net.params_mut().copy_from_slice(&state.params);
        l.adam = state.adam.clone();
        l.norm = state.normalizer.clone();
        l.stores = state.stores.clone();
        l.rng_minibatch = state.rng_minibatch.clone();
        l.collector.restore_state(&state.collector)?;
        l.iteration = state.iteration;
        l.global_step = state.global_step;
        l.wall_time_before_s = state.wall_time_s;
        Ok(l)
    }

    /// The state to save between iterations (see [`LearnerState`]); an error if the task cannot
    /// save its own.
    pub fn save_state(&self) -> Result<LearnerState, TrainError> {
        Ok(LearnerState {
            iteration: self.iteration,
            global_step: self.global_step,
            wall_time_s: self.wall_time_s(),
            params: self.net.params().to_vec(),
            adam: self.adam.clone(),
            normalizer: self.norm.clone(),
            stores: self.stores.clone(),
            rng_minibatch: self.rng_minibatch.clone(),
            collector: self.collector.save_state()?,
        })
    }

    /// Wall-clock seconds of training so far, earlier processes of a resumed run included.
    pub fn wall_time_s(&self) -> f64 {
        self.wall_time_before_s + self.started.elapsed().as_secs_f64()
    }

    /// The configuration.
    pub fn config(&self) -> &TrainConfig {
        &self.cfg
    }
    /// The network (for evaluation and tests).
    pub fn net(&self) -> &OptionCriticNet {
        &self.net
    }
    /// Mutable network access (tests set weights by hand).
    pub fn net_mut(&mut self) -> &mut OptionCriticNet {
        &mut self.net
    }
    /// The observation normaliser.
    pub fn normalizer(&self) -> &ObsNormalizer {
        &self.norm
    }
    /// Environment steps taken so far.
    pub fn global_step(&self) -> u64 {
        self.global_step
    }
    /// Iterations done so far.
    pub fn iteration(&self) -> u64 {
        self.iteration
    }
    /// True when the step budget is used up.
    pub fn done(&self) -> bool {
        self.global_step >= self.cfg.total_steps
    }

    /// Records episode paths and returns those that end in every `every`-th iteration (from
    /// iteration 0); `None` records nothing. Training is unchanged either way.
    pub fn set_trajectory_every(&mut self, every: Option<u64>) {
        self.trajectory_every = every.filter(|&k| k > 0);
        if self.trajectory_every.is_none() {
            self.collector.set_trajectory_recording(None);
        }
    }

    /// Episodes of the deterministic policy (see `evaluate.rs`) on `env`, a separate instance
    /// of the task put in the training env's state first; the training streams, env and weights
    /// are untouched.
    pub fn evaluate(&mut self, env: &mut dyn Env, episodes: usize) -> Result<Vec<EvalEpisode>, TrainError> {
        env.restore_state(&self.collector.env().save_state()?)?;
        let seed = eval_seed(self.cfg.seed, self.iteration);
        Ok(evaluate(&mut self.net, &self.norm, env, episodes, seed)?)
    }

    /// One rollout of T steps and one update.
    pub fn iterate(&mut self) -> Result<IterationOutput, TrainError> {
        if let Some(k) = self.trajectory_every {
            self.collector.set_trajectory_recording(Some(self.iteration % k == 0));
        }
        let t0 = Instant::now();
        let steps = self.cfg.steps_per_iteration;
        let rollout = self.collector.collect(&self.cfg, &mut self.net, &self.norm, steps, self.global_step)?.clone();
        let rollout_s = t0.elapsed().as_secs_f64();
        // Share of the budget used before this iteration (ppo1's timesteps_so_far): the first
        // update runs at the full lr under a linear schedule.
        let progress = self.global_step as f64 / self.cfg.total_steps.max(1) as f64;
        self.global_step += rollout.len() as u64;
        let t1 = Instant::now();
        let stats = update(&self.cfg, &mut self.net, &mut self.norm, &mut self.adam, &mut self.stores, &rollout, &mut self.rng_minibatch, progress)?;
        let update_s = t1.elapsed().as_secs_f64();
        let metrics = self.metrics(&rollout, &stats, rollout_s, update_s);
        self.iteration += 1;
        let episodes = rollout.episodes.iter().map(|&(global_step, ret, length)| EpisodeRecord { global_step, r#return: ret, length, option_steps: None }).collect();
        Ok(IterationOutput { metrics, episodes, physics_warnings: rollout.physics_warnings.clone(), task_switches: rollout.task_switches.clone(), trajectories: rollout.trajectories.clone() })
    }

    fn metrics(&self, r: &Rollout, u: &UpdateStats, rollout_s: f64, update_s: f64) -> IterationMetrics {
        let k = self.cfg.num_options;
        let options = k > 1;
        let n = r.len();
        let mut option_steps = vec![0u64; k];
        for &o in &r.options {
            option_steps[o] += 1;
        }
        let mean = |x: &[f64]| if x.is_empty() { None } else { Some(x.iter().sum::<f64>() / x.len() as f64) };
        let returns: Vec<f64> = r.episodes.iter().map(|e| e.1).collect();
        let lengths: Vec<f64> = r.episodes.iter().map(|e| e.2 as f64).collect();
        // Termination decisions are drawn at every step that is not an episode end.
        let decisions: Vec<usize> = (0..n).filter(|&i| !(r.terminated[i] || r.truncated[i])).collect();
        let terminations = decisions.iter().filter(|&&i| r.switched[i]).count();
        let betas: Vec<f64> = decisions.iter().map(|&i| r.beta_next[i]).collect();
        let log_std = self.net.layout().log_std;
        let ad = self.net.act_dim();
        let log_std_mean = (0..k).map(|o| self.net.params()[log_std.start + o * ad..log_std.start + (o + 1) * ad].iter().sum::<f64>() / ad as f64).collect();
        let bonus_used = options && self.cfg.algorithm.needs_diversity_bonus();
        IterationMetrics {
            iteration: self.iteration,
            global_step: self.global_step,
            wall_time_s: self.wall_time_s(),
            episode_return_mean: mean(&returns),
            episode_length_mean: mean(&lengths),
            episodes: r.episodes.len() as u64,
            option_steps,
            termination_rate: if options && !decisions.is_empty() { Some(terminations as f64 / decisions.len() as f64) } else { None },
            option_switches: r.option_changes,
            mean_option_duration: if options { Some(n as f64 / r.option_segments.max(1) as f64) } else { None },
            diversity_bonus_mean: if bonus_used { mean(&r.bonus) } else { None },
            d_mean: u.d_mean_std.map(|d| d.0),
            d_std: u.d_mean_std.map(|d| d.1),
            beta_mean: if options { mean(&betas) } else { None },
            policy_loss: u.loss.policy_loss,
            value_loss: u.loss.value_loss,
            omega_loss: options.then_some(u.loss.omega_loss),
            termination_loss: options.then_some(u.loss.termination_loss),
            entropy: u.loss.entropy,
            approx_kl: u.loss.approx_kl,
            clip_fraction: u.loss.clip_fraction,
            explained_variance: u.explained_variance,
            log_std_mean,
            env_steps_per_s: n as f64 / rollout_s.max(1e-12),
            update_s,
            rollout_s,
        }
    }
}

/// Applies the configured init gains and log-std (the network is built with the spec's
/// gains; normc with gain g is the gain-1 draw scaled by g, and biases start at 0), and
/// `head_init = original` (spec §9 row 9) with further draws from the init stream.
fn apply_init_settings(cfg: &TrainConfig, net: &mut OptionCriticNet, init_rng: &mut ChaCha8Rng) {
    use crate::nn::option_critic::{GAIN_HIDDEN, GAIN_MEAN};
    let l = net.layout();
    let scale = [
        (l.value_trunk.clone(), cfg.hidden_init_gain / GAIN_HIDDEN),
        (l.policy_trunk.clone(), cfg.hidden_init_gain / GAIN_HIDDEN),
        (l.q_head.clone(), cfg.head_init_gain / GAIN_HIDDEN),
        (l.beta_head.clone(), cfg.head_init_gain / GAIN_HIDDEN),
        (l.pi_omega_head.clone(), cfg.head_init_gain / GAIN_HIDDEN),
        (l.mean_head.clone(), cfg.mean_head_init_gain / GAIN_MEAN),
    ];
    let p = net.params_mut();
    for (range, s) in scale {
        if s != 1.0 {
            p[range].iter_mut().for_each(|w| *w *= s);
        }
    }
    p[l.log_std].iter_mut().for_each(|w| *w = cfg.log_std_init);
    if cfg.head_init == crate::algo::config::SpecOrOriginal::Original {
        crate::nn::init::original_head_init(net, cfg.head_init_gain, cfg.mean_head_init_gain, init_rng);
    }
}

