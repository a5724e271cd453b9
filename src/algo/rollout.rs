//! Rollout with options (spec §3): a ~ π(·|s,o); step; R_bonus(s_{t+1}) (§4); termination
//! drawn with β(s_{t+1}, o); on termination the deliberation cost and o' ~ π_Ω(·|s_{t+1});
//! at an episode end: reset and o ~ π_Ω(·|s_0).
use super::config::TrainConfig;
use super::diversity::{policy_diversity_bonus, DiversityParams};
use super::error::AlgoError;
use super::sample::Obs;
use super::seeding::{env_seed, stream_rng, RngStream};
use crate::envs::{EnvError, EnvState, ObsRef, Task, TaskSwitch};
use crate::log::{EpisodeRecord, TrajectoryRecord};
use crate::mujoco::MjError;
use crate::nn::{ActOutputs, NnError, ObsNormalizer, Policy};
use rand::Rng;
use rand_chacha::ChaCha8Rng;

/// Errors during a rollout.
#[derive(Debug, thiserror::Error)]
pub enum RolloutError {
    /// The task failed (other than a physics warning, which ends the episode).
    #[error("the task failed at global step {step}: {source}")]
    Env {
        /// Global step.
        step: u64,
        /// The task's error.
        #[source]
        source: EnvError,
    },
    /// The network failed (shape errors).
    #[error(transparent)]
    Nn(#[from] NnError),
    /// The diversity bonus failed (shape errors).
    #[error(transparent)]
    Algo(#[from] AlgoError),
    /// The policy's outputs are no longer finite: training diverged.
    #[error("the policy produced a non-finite action at global step {step} (training diverged; try a lower --lr)")]
    Diverged {
        /// Global step.
        step: u64,
    },
}

/// One rollout of T steps (flattened row-major arrays; observations as shared rows: f64
/// vectors, or u8 frames for pixel tasks).
#[derive(Debug, Clone, Default)]
pub struct Rollout {
    /// Raw observations s_t (T rows).
    pub obs: Vec<Obs>,
    /// Raw next observations s_{t+1}, the final observation at episode ends (T rows; within an
    /// episode the same allocation as the next step's s_t, so each state is stored once).
    pub next_obs: Vec<Obs>,
    /// Actions (T × act_dim; one value, the index, for discrete actions).
    pub actions: Vec<f64>,
    /// Active option o_t.
    pub options: Vec<usize>,
    /// Whether the agent touched nothing on the floor at s_{t+1} (`Task::airborne`; `None` for
    /// tasks without a floor).
    pub airborne: Vec<Option<bool>>,
    /// Unscaled task rewards r_t.
    pub rewards: Vec<f64>,
    /// R_bonus(s_{t+1}) (0 unless the algorithm needs it).
    pub bonus: Vec<f64>,
    /// The option terminated at s_{t+1} (β draw fired; never at episode ends).
    pub switched: Vec<bool>,
    /// Episode terminated at s_{t+1} (or a physics warning ended it).
    pub terminated: Vec<bool>,
    /// Episode truncated at s_{t+1} by the time limit (and not terminated).
    pub truncated: Vec<bool>,
    /// Q(s_t, o_t) at rollout time.
    pub q: Vec<f64>,
    /// Q(s_{t+1}, o_{t+1}) at rollout time (o_{t+1} after the termination draw).
    pub next_q: Vec<f64>,
    /// β(s_{t+1}, o_t) (0 for K = 1 and at episode ends).
    pub beta_next: Vec<f64>,
    /// Finished episodes (global step at the end, unscaled return, length), as the log's records.
    pub episodes: Vec<EpisodeRecord>,
    /// Physics warnings that ended an episode: (global step, message).
    pub physics_warnings: Vec<(u64, String)>,
    /// Task switches of transfer tasks, applied at a reset: (global step, what changed).
    pub task_switches: Vec<(u64, TaskSwitch)>,
    /// Option changes (terminations whose new option differs).
    pub option_changes: u64,
    /// Number of option segments that started during the rollout (for the mean duration).
    pub option_segments: u64,
    /// Paths of the episodes that ended in this rollout, if it was a sampled one (see
    /// [`Collector::set_trajectory_recording`]).
    pub trajectories: Vec<TrajectoryRecord>,
    /// Seconds spent inside the task (its steps and resets), for the benchmarks: the rest of
    /// the rollout's time is the learner's own (forwards, sampling, bookkeeping).
    pub env_s: f64,
}

impl Rollout {
    /// Number of steps.
    pub fn len(&self) -> usize {
        self.options.len()
    }
    /// True if empty.
    pub fn is_empty(&self) -> bool {
        self.options.is_empty()
    }
    /// Whether a termination decision was drawn after step `i`: at every step that is not an
    /// episode end.
    pub fn takes_termination_decision(&self, i: usize) -> bool {
        !(self.terminated[i] || self.truncated[i])
    }
    fn clear(&mut self) {
        *self = Rollout {
            obs: std::mem::take(&mut self.obs),
            next_obs: std::mem::take(&mut self.next_obs),
            actions: std::mem::take(&mut self.actions),
            ..Default::default()
        };
        self.obs.clear();
        self.next_obs.clear();
        self.actions.clear();
    }

    /// Raw vector observations s_t as slices (none for pixel tasks).
    pub fn obs_rows(&self) -> impl Iterator<Item = &[f64]> {
        self.obs.iter().filter_map(Obs::vector)
    }
}

/// Draws an index from a discrete distribution (probabilities summing to 1).
pub(crate) fn draw(probs: &[f64], rng: &mut impl Rng) -> usize {
    crate::nn::dist::draw_index(probs.iter().copied(), rng)
}

/// What of a [`Collector`] persists across iterations, for checkpoints: the task's own state
/// (mid-episode) and the collector's [`EpisodeState`]. (Saved with postcard, whose encoding of
/// a nested struct is its fields in order: the bytes are those of the flat struct this was.)
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CollectorState {
    /// The task's state.
    pub env: EnvState,
    /// The collector's own state.
    pub episode: EpisodeState,
}

/// The collector's state that outlives an iteration: the RNG streams, the active option, the
/// current episode's counters and path.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct EpisodeState {
    /// The active option.
    pub option: usize,
    /// Return of the current episode so far.
    pub episode_return: f64,
    /// Length of the current episode so far.
    pub episode_length: u64,
    /// Action sampling stream.
    pub rng_actions: ChaCha8Rng,
    /// Option selection and termination stream.
    pub rng_options: ChaCha8Rng,
    /// Diversity-bonus stream.
    pub rng_bonus: ChaCha8Rng,
    /// The next collect starts with a reset.
    pub needs_reset: bool,
    /// Seed of the first reset, if it has not happened yet.
    pub first_reset_seed: Option<u64>,
    /// The path of the current episode so far, if trajectories are recorded.
    #[serde(default)]
    pub trajectory: Option<TrajectoryRecord>,
    /// A task switch (transfer tasks) has happened.
    #[serde(default)]
    pub task_switched: bool,
}

/// Whether a [`Collector`] records the paths of episodes (`--trajectory-every`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TrajectoryRecording {
    /// No paths.
    Off,
    /// Every episode's path is recorded (so that an episode ending in a later, kept rollout is
    /// whole), none is returned.
    Record,
    /// As `Record`, and the episodes that end during this collect are returned in
    /// `Rollout::trajectories`.
    Keep,
}

/// Rollout state that persists across iterations (the current episode).
pub struct Collector {
    env: Box<dyn Task>,
    obs_norm_buf: Vec<f64>,
    out: ActOutputs,
    next_out: ActOutputs,
    /// π(·|s',o) of every option (categorical policies' diversity bonus).
    probs: Vec<f64>,
    action: Vec<f64>,
    /// What persists across iterations (saved in checkpoints).
    episode: EpisodeState,
    buffer: Rollout,
    /// Whether episode paths are recorded, and kept when they end in this rollout.
    recording: TrajectoryRecording,
}

impl Collector {
    /// A collector on `env`, with its RNG streams derived from the root seed.
    pub fn new(env: Box<dyn Task>, num_options: usize, root_seed: u64) -> Collector {
        let dist = env.spec().actions;
        let obs_dim = match env.spec().obs {
            crate::envs::ObsShape::Vector(d) => d,
            crate::envs::ObsShape::Pixels(_) => 0,
        };
        Collector {
            env,
            episode: EpisodeState {
                option: 0,
                episode_return: 0.0,
                episode_length: 0,
                rng_actions: stream_rng(root_seed, RngStream::Actions),
                rng_options: stream_rng(root_seed, RngStream::Options),
                rng_bonus: stream_rng(root_seed, RngStream::Bonus),
                needs_reset: true,
                first_reset_seed: Some(env_seed(root_seed)),
                trajectory: None,
                task_switched: false,
            },
            obs_norm_buf: vec![0.0; obs_dim],
            out: ActOutputs::with_dist(num_options, dist),
            next_out: ActOutputs::with_dist(num_options, dist),
            probs: Vec::new(),
            action: vec![0.0; dist.action_width()],
            buffer: Rollout::default(),
            recording: TrajectoryRecording::Off,
        }
    }

    /// Trajectory recording from the next collect on (see [`TrajectoryRecording`]).
    pub fn set_trajectory_recording(&mut self, recording: TrajectoryRecording) {
        if recording == TrajectoryRecording::Off {
            self.episode.trajectory = None;
        }
        self.recording = recording;
    }

    /// The task.
    pub fn env(&self) -> &dyn Task {
        self.env.as_ref()
    }

    /// The rollout of the last [`Collector::collect`].
    pub fn last_rollout(&self) -> &Rollout {
        &self.buffer
    }

    /// The state to save between iterations (see [`CollectorState`]).
    pub fn save_state(&self) -> Result<CollectorState, EnvError> {
        Ok(CollectorState { env: self.env.save_state()?, episode: self.episode.clone() })
    }

    /// Continues from a saved state (the network outputs are recomputed at the next collect).
    pub fn restore_state(&mut self, s: &CollectorState) -> Result<(), EnvError> {
        self.env.restore_state(&s.env)?;
        self.episode = s.episode.clone();
        Ok(())
    }

    /// The network's outputs at `obs`: a normalised vector observation, or a frame as it is
    /// (the pixel network scales it itself).
    pub(crate) fn policy_outputs(
        net: &mut dyn Policy,
        norm: &ObsNormalizer,
        obs: ObsRef<'_>,
        buf: &mut [f64],
        out: &mut ActOutputs,
    ) -> Result<(), NnError> {
        match obs {
            ObsRef::Vector(v) => {
                norm.normalize_into(v, buf)?;
                net.act_outputs(buf, out)
            }
            ObsRef::Pixels(frame) => net.act_outputs_pixels(frame, out),
        }
    }

    fn reset_episode(&mut self, net: &mut dyn Policy, norm: &ObsNormalizer, step: u64) -> Result<(), RolloutError> {
        let seed = self.episode.first_reset_seed.take();
        let t = std::time::Instant::now();
        self.env.reset(seed).map(|_| ()).map_err(|source| RolloutError::Env { step, source })?;
        self.buffer.env_s += t.elapsed().as_secs_f64();
        if let Some(switch) = self.env.take_task_switch() {
            self.buffer.task_switches.push((step, switch));
            self.episode.task_switched = true;
        }
        if self.recording != TrajectoryRecording::Off {
            self.episode.trajectory = Some(TrajectoryRecord::start(self.env.agent_position(), self.episode.task_switched));
        }
        Self::policy_outputs(net, norm, self.env.observation(), &mut self.obs_norm_buf, &mut self.out)?;
        self.episode.option = draw(&self.out.pi_omega, &mut self.episode.rng_options);
        self.episode.episode_return = 0.0;
        self.episode.episode_length = 0;
        self.episode.needs_reset = false;
        Ok(())
    }

    /// Collects `steps` transitions with the current network and normaliser.
    pub fn collect(
        &mut self,
        cfg: &TrainConfig,
        net: &mut dyn Policy,
        norm: &ObsNormalizer,
        steps: usize,
        global_step: u64,
    ) -> Result<&Rollout, RolloutError> {
        let k = net.num_options();
        let bonus_params: DiversityParams = cfg.diversity_params();
        let needs_bonus = cfg.algorithm.needs_diversity_bonus() && k > 1;
        self.buffer.clear();
        let mut step = global_step;
        if self.episode.needs_reset {
            self.reset_episode(net, norm, step)?;
        } else {
            // The weights and the normaliser changed in the last update.
            Self::policy_outputs(net, norm, self.env.observation(), &mut self.obs_norm_buf, &mut self.out)?;
        }
        self.buffer.option_segments = 1;
        let mut state = Obs::copy_of(self.env.observation());
        for _ in 0..steps {
            let o = self.episode.option;
            self.out.sample_action(o, &mut self.episode.rng_actions, &mut self.action);
            if self.action.iter().any(|a| !a.is_finite()) {
                return Err(RolloutError::Diverged { step });
            }
            let b = &mut self.buffer;
            b.obs.push(state.clone());
            b.actions.extend_from_slice(&self.action);
            b.options.push(o);
            b.q.push(self.out.q[o]);
            step += 1;
            let (reward, terminated, truncated) = self.act(step)?;
            let next = Obs::copy_of(self.env.observation());
            self.buffer.next_obs.push(next.clone());
            self.buffer.airborne.push(self.env.airborne());
            self.buffer.rewards.push(reward);
            self.episode.episode_return += reward;
            self.episode.episode_length += 1;
            Self::policy_outputs(net, norm, self.env.observation(), &mut self.obs_norm_buf, &mut self.next_out)?;
            let bonus = if needs_bonus {
                policy_diversity_bonus(&self.next_out, cfg.diversity, &bonus_params, &mut self.episode.rng_bonus, &mut self.probs)?
            } else {
                0.0
            };
            self.buffer.bonus.push(bonus);
            let episode_end = terminated || truncated;
            let (switched, next_option) = self.draw_termination(k, o, episode_end);
            let b = &mut self.buffer;
            b.switched.push(switched);
            b.terminated.push(terminated);
            b.truncated.push(truncated);
            self.record_path(o, switched, episode_end, step);
            let next_q = self.bootstrap_value(k, o, next_option, truncated);
            let b = &mut self.buffer;
            b.next_q.push(next_q);
            if switched {
                b.option_segments += 1;
                if next_option != o {
                    b.option_changes += 1;
                }
            }
            if episode_end {
                self.end_episode(net, norm, step, steps)?;
                state = Obs::copy_of(self.env.observation());
            } else {
                self.episode.option = next_option;
                std::mem::swap(&mut self.out, &mut self.next_out);
                state = next;
            }
        }
        Ok(&self.buffer)
    }

    /// The task's step with the sampled action, timed: (reward, terminated, truncated). A
    /// physics warning (after which MuJoCo has reset the state itself) ends the episode; it is
    /// recorded as an event and treated as terminal: there is no meaningful state to bootstrap
    /// from.
    fn act(&mut self, step: u64) -> Result<(f64, bool, bool), RolloutError> {
        let t = std::time::Instant::now();
        let acted = self.env.step(&self.action);
        self.buffer.env_s += t.elapsed().as_secs_f64();
        match acted {
            Ok(s) => Ok((s.reward, s.terminated, s.truncated && !s.terminated)),
            Err(EnvError::Mujoco(e @ MjError::PhysicsWarning { .. })) => {
                self.buffer.physics_warnings.push((step, e.to_string()));
                Ok((0.0, true, false))
            }
            Err(source) => Err(RolloutError::Env { step, source }),
        }
    }

    /// Termination of option `o` at s_{t+1} (spec §3 / §9 item 2), and the next option drawn
    /// from π_Ω if it terminates: (switched, next option). Not drawn at an episode end.
    fn draw_termination(&mut self, k: usize, o: usize, episode_end: bool) -> (bool, usize) {
        if k > 1 && !episode_end {
            let beta = self.next_out.beta[o];
            self.buffer.beta_next.push(beta);
            if self.episode.rng_options.gen::<f64>() < beta {
                (true, draw(&self.next_out.pi_omega, &mut self.episode.rng_options))
            } else {
                (false, o)
            }
        } else {
            self.buffer.beta_next.push(0.0);
            (false, o)
        }
    }

    /// The step on the current episode's path, if recorded; a path that ends here is kept in
    /// the rollout when the rollout keeps paths.
    fn record_path(&mut self, o: usize, switched: bool, episode_end: bool, step: u64) {
        let Some(t) = self.episode.trajectory.as_mut() else { return };
        t.push(o, self.env.agent_position(), switched);
        if episode_end {
            let mut done = self.episode.trajectory.take().expect("recording");
            if self.recording == TrajectoryRecording::Keep {
                // The iteration is filled in by the training loop, which knows it.
                done.global_step = step;
                self.buffer.trajectories.push(done);
            }
        }
    }

    /// Bootstrap value Q(s_{t+1}, o_{t+1}) (SARSA over options, §5). At a truncation no
    /// termination is drawn: the expected continuation (1 − β)·Q(s',o) + β·V(s') at the final
    /// observation (for K = 1, β = 0: Q(s')).
    fn bootstrap_value(&self, k: usize, o: usize, next_option: usize, truncated: bool) -> f64 {
        if truncated && k > 1 {
            let beta = self.next_out.beta[o];
            (1.0 - beta) * self.next_out.q[o] + beta * self.next_out.value()
        } else {
            self.next_out.q[next_option]
        }
    }

    /// The episode that ended at `step`: its record, then a reset (and a new option segment,
    /// unless the rollout of `steps` ends here).
    fn end_episode(&mut self, net: &mut dyn Policy, norm: &ObsNormalizer, step: u64, steps: usize) -> Result<(), RolloutError> {
        self.buffer.episodes.push(EpisodeRecord {
            global_step: step,
            r#return: self.episode.episode_return,
            length: self.episode.episode_length,
            option_steps: None,
        });
        self.episode.needs_reset = true;
        self.reset_episode(net, norm, step)?;
        if self.buffer.len() < steps {
            self.buffer.option_segments += 1;
        }
        Ok(())
    }
}
