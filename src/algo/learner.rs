//! The learner: one struct for PPO, OC (PPOC), DEOC and TDEOC — the algorithms are settings
//! of `TrainConfig` (spec §1), K = 1 is PPO. Each `iterate` is one rollout of T steps (§3)
//! and one update (§5–§7), and returns the iteration's metrics (§11).
use super::config::TrainConfig;
use super::error::ConfigError;
use super::evaluate::{evaluate, EvalEpisode};
use super::option_stats;
use super::reuse::OptionStore;
use super::rollout::{Collector, CollectorState, Rollout, RolloutError, TrajectoryRecording};
use super::sample::Sample;
use super::seeding::{eval_seed, stream_rng, RngStream};
use super::update::{mean_by_option, update, UpdateBuffers, UpdateError, UpdateStats};
use crate::envs::{ObsShape, Task};
use crate::log::messages::{EpisodeRecord, IterationMetrics};

/// The quantiles of β logged per iteration (`beta_quantiles`).
pub const BETA_QUANTILES: [f64; 3] = [0.1, 0.5, 0.9];
use crate::nn::{
    Adam, AdamConfig, AdamVariant, CnnSpec, Float, NnError, ObsNormalizer, ObsNormalizerConfig, OptionCriticNet, ParamGroup,
    PixelOptionCriticNet, Policy, Precision, TrainNet,
};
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
    /// Network parameters and both Adam groups' moments, at the run's precision.
    pub model: ModelState,
    /// The observation normaliser.
    pub normalizer: ObsNormalizer,
    /// The per-option reuse stores (spec §7).
    pub stores: Vec<OptionStore<Sample>>,
    /// The minibatch-shuffling stream.
    pub rng_minibatch: ChaCha8Rng,
    /// The rollout's persistent state (RNG streams, option, the task mid-episode).
    pub collector: CollectorState,
}

/// Network parameters (flat, `OptionCriticNet::params` order) and the Adam state (moments, step
/// count, learning rates), in the float type of the run: saved bit for bit.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum ModelState {
    /// float32 networks.
    F32 {
        /// Parameters.
        params: Vec<f32>,
        /// Optimiser.
        adam: Adam<f32>,
    },
    /// float64 networks.
    F64 {
        /// Parameters.
        params: Vec<f64>,
        /// Optimiser.
        adam: Adam<f64>,
    },
}

impl ModelState {
    /// The precision of the saved model.
    pub fn precision(&self) -> Precision {
        match self {
            ModelState::F32 { .. } => Precision::F32,
            ModelState::F64 { .. } => Precision::F64,
        }
    }
}

/// The network (vector-observation `OptionCriticNet` or the pixel network), its optimiser and
/// the update's buffers, in one float type.
struct Model<T, N> {
    net: N,
    adam: Adam<T>,
    buffers: UpdateBuffers<T>,
}

fn adam_for<T: Float>(cfg: &TrainConfig, num_params: usize, groups: Vec<ParamGroup>) -> Result<Adam<T>, TrainError> {
    Ok(Adam::new(
        num_params,
        groups,
        AdamConfig { beta1: cfg.adam_beta1, beta2: cfg.adam_beta2, eps: cfg.adam_eps, variant: AdamVariant::Baselines },
    )?)
}

impl<T: Float> Model<T, OptionCriticNet<T>> {
    fn new(cfg: &TrainConfig, obs_dim: usize, act_dim: usize) -> Result<Self, TrainError> {
        let mut init_rng = stream_rng(cfg.seed, RngStream::Init);
        let mut net = OptionCriticNet::<T>::new(obs_dim, act_dim, cfg.num_options, &cfg.hidden_sizes, &mut init_rng)?;
        apply_init_settings(cfg, &mut net, &mut init_rng);
        let adam = adam_for(cfg, net.num_params(), net.param_groups(cfg.lr, cfg.termination_lr))?;
        Ok(Model { net, adam, buffers: UpdateBuffers::default() })
    }
}

impl<T: Float> Model<T, PixelOptionCriticNet<T>> {
    /// The pixel network: PPO-for-Atari's CNN under the option-critic heads (`nn::pixel_net`).
    fn new_pixels(cfg: &TrainConfig, frame: crate::nn::ImageShape, n_actions: usize) -> Result<Self, TrainError> {
        let mut init_rng = stream_rng(cfg.seed, RngStream::Init);
        let mut net =
            PixelOptionCriticNet::<T>::new(frame, &CnnSpec::atari(), n_actions, cfg.num_options, &cfg.hidden_sizes, &mut init_rng)?;
        apply_init_settings(cfg, net.head_mut(), &mut init_rng);
        let adam = adam_for(cfg, net.num_params(), net.head().param_groups(cfg.lr, cfg.termination_lr))?;
        Ok(Model { net, adam, buffers: UpdateBuffers::default() })
    }
}

impl<T: Float, N: TrainNet<T>> Model<T, N> {
    /// Restores parameters and Adam state after checking their sizes.
    fn restore(&mut self, params: &[T], adam: &Adam<T>) -> Result<(), TrainError> {
        let n = self.net.num_params();
        if params.len() != n {
            return Err(mismatch("network parameters", n, params.len()));
        }
        if adam.len() != n || adam.groups.len() != self.adam.groups.len() {
            return Err(mismatch("Adam moments", n, adam.len()));
        }
        self.net.params_mut().copy_from_slice(params);
        self.adam = adam.clone();
        Ok(())
    }
}

impl<T: Float> Model<T, OptionCriticNet<T>> {
    /// Mean log-std of each option.
    fn log_std_mean(&self) -> Vec<f64> {
        let (k, ad) = (self.net.num_options(), self.net.act_dim());
        let start = self.net.layout().log_std.start;
        (0..k)
            .map(|o| self.net.params()[start + o * ad..start + (o + 1) * ad].iter().map(|v| v.as_f64()).sum::<f64>() / ad as f64)
            .collect()
    }
}

/// The model in the configured precision, on vector observations or pixels.
enum Models {
    F32(Model<f32, OptionCriticNet<f32>>),
    F64(Model<f64, OptionCriticNet<f64>>),
    PixelsF32(Model<f32, PixelOptionCriticNet<f32>>),
    PixelsF64(Model<f64, PixelOptionCriticNet<f64>>),
}

/// Runs `$body` with `$m` bound to the model of either precision and network (the body is
/// compiled four times).
macro_rules! with_model {
    ($models:expr, |$m:ident| $body:expr) => {
        match $models {
            Models::F32($m) => $body,
            Models::F64($m) => $body,
            Models::PixelsF32($m) => $body,
            Models::PixelsF64($m) => $body,
        }
    };
}

fn mismatch(what: &str, expected: usize, got: usize) -> TrainError {
    TrainError::StateMismatch(format!("{what}: expected {expected}, the state has {got}"))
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
    /// Floating-point operations of the update's matrix products (benchmarks: GFLOP/s).
    pub update_flops: f64,
    /// Seconds of the rollout spent inside the task (benchmarks: the learner's own share).
    pub rollout_env_s: f64,
}

/// The option-critic learner (PPO when K = 1).
pub struct Learner {
    cfg: TrainConfig,
    model: Models,
    norm: ObsNormalizer,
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
    /// A learner for `cfg` on `env` (any [`Task`]: a physics task from `envs::make`, or a pixel
    /// task); validates the configuration first. The network follows the task: the MLP
    /// option-critic network on vectors, the CNN one with categorical policies on pixels.
    pub fn new<E: Task + 'static>(cfg: TrainConfig, env: E) -> Result<Learner, TrainError> {
        cfg.validate()?;
        if cfg.task != env.spec().name {
            return Err(TrainError::TaskMismatch { config: cfg.task.clone(), env: env.spec().name.clone() });
        }
        let k = cfg.num_options;
        let (model, obs_dim) = match (env.spec().obs, env.spec().actions) {
            (ObsShape::Vector(obs_dim), crate::nn::ActionDist::Gaussian { act_dim }) => (
                match cfg.precision {
                    Precision::F32 => Models::F32(Model::new(&cfg, obs_dim, act_dim)?),
                    Precision::F64 => Models::F64(Model::new(&cfg, obs_dim, act_dim)?),
                },
                obs_dim,
            ),
            (ObsShape::Pixels(frame), crate::nn::ActionDist::Categorical { n_actions }) => (
                match cfg.precision {
                    Precision::F32 => Models::PixelsF32(Model::new_pixels(&cfg, frame, n_actions)?),
                    Precision::F64 => Models::PixelsF64(Model::new_pixels(&cfg, frame, n_actions)?),
                },
                0,
            ),
            (obs, dist) => return Err(TrainError::StateMismatch(format!("no network for observations {obs:?} with actions {dist:?}"))),
        };
        let env: Box<dyn Task> = Box::new(env);
        let norm = ObsNormalizer::new(
            obs_dim,
            ObsNormalizerConfig { init_count: cfg.obs_norm_init_count, var_floor: cfg.obs_std_floor.powi(2), clip: cfg.obs_clip },
        );
        let stores = (0..k).map(|_| OptionStore::with_rule(cfg.reuse_min_samples(), cfg.reuse_rule)).collect();
        let collector = Collector::new(env, k, cfg.seed);
        let rng_minibatch = stream_rng(cfg.seed, RngStream::Minibatch);
        Ok(Learner {
            cfg,
            model,
            norm,
            stores,
            collector,
            rng_minibatch,
            iteration: 0,
            global_step: 0,
            started: Instant::now(),
            wall_time_before_s: 0.0,
            trajectory_every: None,
        })
    }

    /// A learner for `cfg` on `env` that continues from `state` (saved by [`Learner::save_state`]
    /// under the same configuration); sizes are checked.
    pub fn from_state<E: Task + 'static>(cfg: TrainConfig, env: E, state: &LearnerState) -> Result<Learner, TrainError> {
        let mut l = Learner::new(cfg, env)?;
        let k = l.cfg.num_options;
        match (&mut l.model, &state.model) {
            (Models::F32(m), ModelState::F32 { params, adam }) => m.restore(params, adam)?,
            (Models::F64(m), ModelState::F64 { params, adam }) => m.restore(params, adam)?,
            (Models::PixelsF32(m), ModelState::F32 { params, adam }) => m.restore(params, adam)?,
            (Models::PixelsF64(m), ModelState::F64 { params, adam }) => m.restore(params, adam)?,
            (_, saved) => {
                return Err(TrainError::StateMismatch(format!(
                    "precision: the configuration has {}, the state {}",
                    l.cfg.precision,
                    saved.precision()
                )))
            }
        }
        if state.normalizer.obs_dim() != l.norm.obs_dim() {
            return Err(mismatch("normaliser dimensions", l.norm.obs_dim(), state.normalizer.obs_dim()));
        }
        if state.stores.len() != k {
            return Err(mismatch("reuse stores (one per option)", k, state.stores.len()));
        }
        if state.collector.episode.option >= k {
            return Err(mismatch("active option below K", k, state.collector.episode.option));
        }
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
            model: match &self.model {
                Models::F32(m) => ModelState::F32 { params: m.net.params().to_vec(), adam: m.adam.clone() },
                Models::F64(m) => ModelState::F64 { params: m.net.params().to_vec(), adam: m.adam.clone() },
                Models::PixelsF32(m) => ModelState::F32 { params: m.net.params().to_vec(), adam: m.adam.clone() },
                Models::PixelsF64(m) => ModelState::F64 { params: m.net.params().to_vec(), adam: m.adam.clone() },
            },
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
    /// The network's acting side (evaluation, videos), whatever its precision.
    pub fn net(&self) -> &dyn Policy {
        with_model!(&self.model, |m| &m.net as &dyn Policy)
    }
    /// The network's acting side, mutable (`act_outputs` keeps scratch buffers).
    pub fn net_mut(&mut self) -> &mut dyn Policy {
        with_model!(&mut self.model, |m| &mut m.net as &mut dyn Policy)
    }
    /// The float type of the networks and the optimiser.
    pub fn precision(&self) -> Precision {
        match self.model {
            Models::F32(_) | Models::PixelsF32(_) => Precision::F32,
            Models::F64(_) | Models::PixelsF64(_) => Precision::F64,
        }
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
            self.collector.set_trajectory_recording(TrajectoryRecording::Off);
        }
    }

    /// Episodes of the deterministic policy (see `evaluate.rs`) on `env`, a separate instance
    /// of the task put in the training env's state first; the training streams, env and weights
    /// are untouched.
    pub fn evaluate(&mut self, env: &mut dyn Task, episodes: usize) -> Result<Vec<EvalEpisode>, TrainError> {
        env.restore_state(&self.collector.env().save_state()?)?;
        let seed = eval_seed(self.cfg.seed, self.iteration);
        let norm = &self.norm;
        Ok(with_model!(&mut self.model, |m| evaluate(&mut m.net, norm, env, episodes, seed))?)
    }

    /// One rollout of T steps and one update.
    pub fn iterate(&mut self) -> Result<IterationOutput, TrainError> {
        if let Some(k) = self.trajectory_every {
            let keep = self.iteration.is_multiple_of(k);
            self.collector.set_trajectory_recording(if keep { TrajectoryRecording::Keep } else { TrajectoryRecording::Record });
        }
        let t0 = Instant::now();
        let steps = self.cfg.steps_per_iteration;
        let Learner { cfg, model, norm, stores, collector, rng_minibatch, global_step, .. } = self;
        // The rollout stays in the collector's buffer (no copy); the update reads it there.
        let rollout = with_model!(&mut *model, |m| collector.collect(cfg, &mut m.net, norm, steps, *global_step))?;
        let rollout_s = t0.elapsed().as_secs_f64();
        // Share of the budget used before this iteration (ppo1's timesteps_so_far): the first
        // update runs at the full lr under a linear schedule.
        let progress = *global_step as f64 / cfg.total_steps.max(1) as f64;
        *global_step += rollout.len() as u64;
        let t1 = Instant::now();
        let stats = with_model!(&mut *model, |m| update(
            cfg,
            &mut m.net,
            norm,
            &mut m.adam,
            stores,
            rollout,
            rng_minibatch,
            progress,
            &mut m.buffers
        ))?;
        let update_s = t1.elapsed().as_secs_f64();
        let log_std_mean = match &*model {
            Models::F32(m) => m.log_std_mean(),
            Models::F64(m) => m.log_std_mean(),
            // Categorical policies have no log-std.
            Models::PixelsF32(_) | Models::PixelsF64(_) => Vec::new(),
        };
        let wall_time_s = self.wall_time_s();
        let rollout = self.collector.last_rollout();
        let metrics = Self::metrics(
            &self.cfg,
            self.iteration,
            self.global_step,
            wall_time_s,
            log_std_mean,
            rollout,
            self.collector.env().spec().actions,
            &stats,
            rollout_s,
            update_s,
        );
        self.iteration += 1;
        let episodes = rollout.episodes.clone();
        Ok(IterationOutput {
            metrics,
            episodes,
            physics_warnings: rollout.physics_warnings.clone(),
            task_switches: rollout.task_switches.clone(),
            trajectories: rollout.trajectories.clone(),
            update_flops: stats.flops,
            rollout_env_s: rollout.env_s,
        })
    }

    #[allow(clippy::too_many_arguments)]
    fn metrics(
        cfg: &TrainConfig,
        iteration: u64,
        global_step: u64,
        wall_time_s: f64,
        log_std_mean: Vec<f64>,
        r: &Rollout,
        action_dist: crate::nn::ActionDist,
        u: &UpdateStats,
        rollout_s: f64,
        update_s: f64,
    ) -> IterationMetrics {
        let k = cfg.num_options;
        let options = k > 1;
        let n = r.len();
        let option_steps = option_stats::steps_by_option(r, k);
        let mean = |x: &[f64]| if x.is_empty() { None } else { Some(x.iter().sum::<f64>() / x.len() as f64) };
        let returns: Vec<f64> = r.episodes.iter().map(|e| e.r#return).collect();
        let lengths: Vec<f64> = r.episodes.iter().map(|e| e.length as f64).collect();
        // Termination decisions are drawn at every step that is not an episode end.
        let decisions: Vec<usize> = (0..n).filter(|&i| r.takes_termination_decision(i)).collect();
        let terminations = decisions.iter().filter(|&&i| r.switched[i]).count();
        let betas: Vec<f64> = decisions.iter().map(|&i| r.beta_next[i]).collect();
        let mut sorted = betas.clone();
        sorted.sort_by(f64::total_cmp);
        let beta_quantiles = if options && !sorted.is_empty() {
            BETA_QUANTILES.iter().map(|&q| crate::results::stats::quantile_sorted(&sorted, q)).collect()
        } else {
            Vec::new()
        };
        let bonus_used = options && cfg.algorithm.needs_diversity_bonus();
        let actions = option_stats::action_stats_by_option(r, k, action_dist);
        IterationMetrics {
            iteration,
            global_step,
            wall_time_s,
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
            beta_quantiles,
            beta_mean_by_option: if options {
                mean_by_option(k, decisions.iter().map(|&i| (r.options[i], r.beta_next[i])))
            } else {
                Vec::new()
            },
            beta_d_correlation: u.beta_d_correlation,
            d_mean_by_option: u.d_mean_by_option.clone(),
            option_duration_quantiles: if options { option_stats::duration_quantiles(r) } else { Vec::new() },
            action_mean_by_option: actions.mean,
            action_std_by_option: actions.std,
            action_share_by_option: actions.share,
            airborne_counts: option_stats::airborne_counts(r, k),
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
fn apply_init_settings<T: Float>(cfg: &TrainConfig, net: &mut OptionCriticNet<T>, init_rng: &mut ChaCha8Rng) {
    use crate::nn::option_critic::{GAIN_HIDDEN, GAIN_MEAN};
    let l = net.layout();
    let scale = [
        (l.value_trunk.clone(), cfg.hidden_init_gain / GAIN_HIDDEN),
        (l.policy_trunk.clone(), cfg.hidden_init_gain / GAIN_HIDDEN),
        (l.q_head.clone(), cfg.head_init_gain / GAIN_HIDDEN),
        (l.beta_head.clone(), cfg.head_init_gain / GAIN_HIDDEN),
        (l.pi_omega_head.clone(), cfg.head_init_gain / GAIN_HIDDEN),
        (l.action_head.clone(), cfg.mean_head_init_gain / GAIN_MEAN),
    ];
    let p = net.params_mut();
    for (range, s) in scale {
        if s != 1.0 {
            p[range].iter_mut().for_each(|w| *w = T::of_f64(w.as_f64() * s));
        }
    }
    p[l.log_std].iter_mut().for_each(|w| *w = T::of_f64(cfg.log_std_init));
    if cfg.head_init == crate::algo::config::SpecOrOriginal::Original {
        crate::nn::init::original_head_init(net, cfg.head_init_gain, cfg.mean_head_init_gain, init_rng);
    }
}
