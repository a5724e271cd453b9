//! The rollout collector (algorithms.md §3, §5) on its own: a scripted environment (observations,
//! rewards and episode ends fixed in advance) and a network whose weights are set by hand so that
//! β and π_Ω are scripted by the observation:
//! - obs = [flag, signal]; both trunks' hidden units are tanh(flag) and tanh(signal);
//! - β(s,·) = sigmoid(100·tanh(flag)): flag +3 → β = 1 (terminate), −3 → β ≈ 7e-44 (continue),
//!   0 → β = ½;
//! - π_Ω(s) = softmax(±100·tanh(flag)): flag +3 → option 0, −3 → option 1, 0 → (½, ½);
//! - Q(s,·) = (10, 20) everywhere (biases only), so V = 15 where π_Ω = (½, ½).
//!
//! Covered: the next-option bootstrap Q(s', o'), the truncation bootstrap (1 − β)·Q(s',o) + β·V(s'),
//! option switches (including re-drawing the same option) and the deliberation cost they carry,
//! R_bonus computed at s', the option carried over between iterations, and an episode that ends
//! exactly at an iteration boundary.
use deoc::algo::config::{Algo, TrainConfig};
use deoc::algo::diversity::diversity_bonus;
use deoc::algo::reward::augmented_reward;
use deoc::algo::rollout::{Collector, Rollout};
use deoc::algo::seeding::{env_seed, stream_rng, RngStream};
use deoc::envs::{EnvError, EnvState, ObsRef, ObsShape, StepOutcome, Task, TaskKind, TaskSpec};
use deoc::nn::{ActOutputs, ObsNormalizer, ObsNormalizerConfig, OptionCriticNet};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::sync::{Arc, Mutex};

const SEED: u64 = 21;
const SWITCH: f64 = 3.0;
const STAY: f64 = -3.0;
const EVEN: f64 = 0.0;

/// How a scripted episode ends after its last observation.
#[derive(Clone, Copy, PartialEq, Debug)]
enum End {
    Terminated,
    Truncated,
    /// Terminated and at the time limit in the same step (Gymnasium may report both).
    Both,
    /// The script has no end (the test stops before).
    Open,
}

/// One episode: `obs[0]` is the reset observation, `obs[t]` the observation after step t; step
/// t's reward is 100·episode + t.
#[derive(Clone)]
struct Episode {
    obs: Vec<[f64; 2]>,
    end: End,
}

#[derive(Default)]
struct Calls {
    resets: Vec<Option<u64>>,
    actions: Vec<Vec<f64>>,
}

/// The scripted env as the collector's task.
fn boxed(env: ScriptedEnv) -> Box<dyn Task> {
    Box::new(env)
}

struct ScriptedEnv {
    spec: TaskSpec,
    episodes: Vec<Episode>,
    episode: Option<usize>,
    t: usize,
    obs: Vec<f64>,
    calls: Arc<Mutex<Calls>>,
}

impl ScriptedEnv {
    fn new(episodes: Vec<Episode>) -> (ScriptedEnv, Arc<Mutex<Calls>>) {
        let calls = Arc::new(Mutex::new(Calls::default()));
        let spec = TaskSpec {
            name: "scripted".into(),
            kind: TaskKind::Locomotion,
            obs: ObsShape::Vector(2),
            actions: deoc::nn::ActionDist::Gaussian { act_dim: 2 },
            action_low: vec![-1.0; 2],
            action_high: vec![1.0; 2],
            max_episode_steps: 1000,
            dt: Some(1.0),
        };
        (ScriptedEnv { spec, episodes, episode: None, t: 0, obs: vec![0.0; 2], calls: calls.clone() }, calls)
    }
}

impl Task for ScriptedEnv {
    fn spec(&self) -> &TaskSpec {
        &self.spec
    }
    fn reset(&mut self, seed: Option<u64>) -> Result<ObsRef<'_>, EnvError> {
        self.calls.lock().unwrap().resets.push(seed);
        let e = self.episode.map_or(0, |e| e + 1);
        assert!(e < self.episodes.len(), "the script has no episode {e}");
        self.episode = Some(e);
        self.t = 0;
        self.obs.copy_from_slice(&self.episodes[e].obs[0]);
        Ok(ObsRef::Vector(&self.obs))
    }
    fn step(&mut self, action: &[f64]) -> Result<StepOutcome, EnvError> {
        self.calls.lock().unwrap().actions.push(action.to_vec());
        let e = self.episode.expect("reset before step");
        let ep = &self.episodes[e];
        self.t += 1;
        assert!(self.t < ep.obs.len(), "episode {e} has only {} steps", ep.obs.len() - 1);
        self.obs.copy_from_slice(&ep.obs[self.t]);
        let last = self.t == ep.obs.len() - 1;
        let (terminated, truncated) = match (last, ep.end) {
            (true, End::Terminated) => (true, false),
            (true, End::Truncated) => (false, true),
            (true, End::Both) => (true, true),
            _ => (false, false),
        };
        Ok(StepOutcome { reward: 100.0 * e as f64 + self.t as f64, terminated, truncated, terms: Vec::new() })
    }
    fn observation(&self) -> ObsRef<'_> {
        ObsRef::Vector(&self.obs)
    }
    fn agent_position(&self) -> [f64; 2] {
        [0.0; 2]
    }
    fn save_state(&self) -> Result<EnvState, EnvError> {
        Err(EnvError::NoSavedState { task: self.spec.name.clone() })
    }
    fn restore_state(&mut self, _: &EnvState) -> Result<(), EnvError> {
        Err(EnvError::NoSavedState { task: self.spec.name.clone() })
    }
}

fn flags(f: &[f64]) -> Vec<[f64; 2]> {
    f.iter().enumerate().map(|(t, &x)| [x, 0.1 * t as f64]).collect()
}

/// The scripted network (see the module doc); `q` = the Q biases, `omega_sign` = +1 normally
/// (flag +3 → option 0) or −1 (flag +3 → option 1).
fn scripted_net(q: [f64; 2], omega_sign: f64) -> OptionCriticNet {
    let mut net = OptionCriticNet::new(2, 2, 2, &[2], &mut ChaCha8Rng::seed_from_u64(0)).unwrap();
    set_scripted(&mut net, q, omega_sign);
    net
}

fn set_scripted(net: &mut OptionCriticNet, q: [f64; 2], omega_sign: f64) {
    let l = net.layout();
    let p = net.params_mut();
    p.iter_mut().for_each(|w| *w = 0.0);
    for trunk in [l.value_trunk.start, l.policy_trunk.start] {
        // Hidden unit 0 reads the flag, unit 1 the signal (W is out-unit-major, 2 × 2).
        p[trunk] = 1.0;
        p[trunk + 3] = 1.0;
    }
    // β head: both options' logit = 100·h0.
    p[l.beta_head.start] = 100.0;
    p[l.beta_head.start + 2] = 100.0;
    // π_Ω head: logits ±100·h0.
    p[l.pi_omega_head.start] = 100.0 * omega_sign;
    p[l.pi_omega_head.start + 2] = -100.0 * omega_sign;
    // Q head: biases only.
    p[l.q_head.start + 4] = q[0];
    p[l.q_head.start + 5] = q[1];
    // Mean head (4 units: option-major, 2 actions): option 0 = (3·h1, 0), option 1 = (0, 3·h1);
    // log-std −30 (std 1e-13): the bonus's fresh draws are the means up to 1e-13.
    p[l.action_head.start + 1] = 3.0;
    p[l.action_head.start + 3 * 2 + 1] = 3.0;
    p[l.log_std].iter_mut().for_each(|v| *v = -30.0);
}

fn identity_normaliser() -> ObsNormalizer {
    let n = ObsNormalizer::new(2, ObsNormalizerConfig { init_count: 1e-2, var_floor: 1e-2, clip: 5.0 });
    assert_eq!((n.mean(), n.std()), (&[0.0, 0.0][..], &[1.0, 1.0][..]), "a fresh normaliser is the identity");
    n
}

fn config(algo: Algo) -> TrainConfig {
    let mut c = TrainConfig::for_task("hopper", algo).unwrap();
    c.deliberation_cost = 0.5;
    c
}

fn collect(c: &mut Collector, cfg: &TrainConfig, net: &mut OptionCriticNet, steps: usize, global_step: u64) -> Rollout {
    c.collect(cfg, net, &identity_normaliser(), steps, global_step).unwrap().clone()
}

#[test]
fn switches_next_option_bootstrap_and_deliberation_cost() {
    // s0 … s6: stay, stay, switch, switch, stay, stay, stay (one open episode).
    let (env, calls) = ScriptedEnv::new(vec![Episode { obs: flags(&[STAY, STAY, SWITCH, SWITCH, STAY, STAY, STAY]), end: End::Open }]);
    let cfg = config(Algo::Oc);
    let mut net = scripted_net([10.0, 20.0], 1.0);
    let mut c = Collector::new(boxed(env), 2, SEED);
    let r = collect(&mut c, &cfg, &mut net, 6, 0);
    // o0 ~ π_Ω(s0) = option 1; at s2 β fires and π_Ω picks option 0; at s3 β fires again and
    // re-draws option 0 (a termination without a change of option).
    assert_eq!(r.options, vec![1, 1, 0, 0, 0, 0]);
    assert_eq!(r.switched, vec![false, true, true, false, false, false]);
    assert_eq!((r.option_changes, r.option_segments), (1, 3));
    assert_eq!(r.beta_next[1..3], [1.0, 1.0]);
    assert!(r.beta_next.iter().enumerate().filter(|(t, _)| ![1, 2].contains(t)).all(|(_, &b)| b < 1e-40), "{:?}", r.beta_next);
    // Bootstrap values: Q(s_t, o_t) and Q(s_{t+1}, o_{t+1}) with o_{t+1} AFTER the switch (SARSA
    // over options): at t = 1 it is Q(s2, 0) = 10, not Q(s2, o_1) = 20.
    assert_eq!(r.q, vec![20.0, 20.0, 10.0, 10.0, 10.0, 10.0]);
    assert_eq!(r.next_q, vec![20.0, 10.0, 10.0, 10.0, 10.0, 10.0]);
    assert_eq!(r.rewards, vec![1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
    assert!(r.terminated.iter().chain(&r.truncated).all(|&f| !f) && r.episodes.is_empty());
    // The reward that enters learning: reward_scale·r − dc at each termination (also the
    // re-draw of the same option), τ = 0 for OC.
    let learn: Vec<f64> =
        (0..6).map(|t| augmented_reward(r.rewards[t], cfg.reward_scale, cfg.deliberation_cost, r.switched[t], r.bonus[t], 0.0)).collect();
    assert_eq!(learn, vec![0.1, 0.1 * 2.0 - 0.5, 0.1 * 3.0 - 0.5, 0.1 * 4.0, 0.1 * 5.0, 0.1 * 6.0]);
    // Observations and actions: s_t and s_{t+1} as the env gave them, one action per step.
    assert_eq!(r.obs.iter().map(|o| o.vector().unwrap()[0]).collect::<Vec<_>>(), vec![STAY, STAY, SWITCH, SWITCH, STAY, STAY]);
    assert_eq!(r.next_obs.iter().map(|o| o.vector().unwrap()[0]).collect::<Vec<_>>(), vec![STAY, SWITCH, SWITCH, STAY, STAY, STAY]);
    let calls = calls.lock().unwrap();
    assert_eq!(calls.resets, vec![Some(env_seed(SEED))], "one reset, seeded from the root seed");
    assert_eq!(calls.actions.len(), 6);
    assert_eq!(calls.actions.concat(), r.actions);
}

#[test]
fn truncation_bootstraps_the_expected_continuation_and_draws_no_termination() {
    let (env, calls) = ScriptedEnv::new(vec![
        // Truncated at step 3 in a state where β = ½ and π_Ω = (½, ½).
        Episode { obs: vec![[STAY, 0.0], [STAY, 0.1], [STAY, 0.2], [EVEN, 0.3]], end: End::Truncated },
        // Terminated and truncated together at step 2.
        Episode { obs: vec![[SWITCH, 0.0], [STAY, 0.1], [EVEN, 0.2]], end: End::Both },
        Episode { obs: vec![[STAY, 0.5], [STAY, 0.6]], end: End::Open },
    ]);
    let mut net = scripted_net([10.0, 20.0], 1.0);
    let mut c = Collector::new(boxed(env), 2, SEED);
    let r = collect(&mut c, &config(Algo::Oc), &mut net, 6, 100);
    assert_eq!(r.options, vec![1, 1, 1, 0, 0, 1], "option 1 in episode 1; π_Ω(s0) = 0 in episode 2; 1 in episode 3");
    // Step 3: truncated (not terminated), no termination drawn although β(s3) = ½, and the
    // bootstrap is (1 − β)·Q(s3, 1) + β·V(s3) = ½·20 + ½·(½·10 + ½·20) = 17.5.
    assert_eq!((r.truncated[2], r.terminated[2], r.switched[2], r.beta_next[2]), (true, false, false, 0.0));
    assert!((r.next_q[2] - 17.5).abs() < 1e-12, "{}", r.next_q[2]);
    // The final observation is kept as s_{t+1}; the next step starts from the reset observation.
    assert_eq!(r.next_obs[2].vector().unwrap(), &[EVEN, 0.3]);
    assert_eq!(r.obs[3].vector().unwrap(), &[SWITCH, 0.0]);
    // Step 5: terminated and truncated together counts as terminated; no termination drawn.
    assert_eq!((r.terminated[4], r.truncated[4], r.switched[4], r.beta_next[4]), (true, false, false, 0.0));
    assert_eq!(r.next_q[4], 10.0, "Q(s', o) — multiplied by 1 − terminated = 0 in GAE");
    // Episodes: (global step at the end, return, length).
    assert_eq!(ends(&r.episodes), vec![(103, 1.0 + 2.0 + 3.0, 3), (105, 101.0 + 102.0, 2)]);
    assert_eq!(r.option_segments, 3, "one per episode start in the rollout");
    assert_eq!(calls.lock().unwrap().resets, vec![Some(env_seed(SEED)), None, None], "only the first reset is seeded");
}

/// R_bonus(s') of every step, recomputed from the recorded s' with a replica of the bonus stream.
fn replica_bonus(net: &mut OptionCriticNet, cfg: &TrainConfig, states: &[deoc::algo::sample::Obs]) -> Vec<f64> {
    let mut rng = stream_rng(SEED, RngStream::Bonus);
    let mut out = ActOutputs::new(2, 2);
    states
        .iter()
        .map(|s| {
            net.act_outputs(s.vector().unwrap(), &mut out).unwrap();
            diversity_bonus(&out.mean, &out.log_std, 2, 2, cfg.diversity, &cfg.diversity_params(), &mut rng).unwrap()
        })
        .collect()
}

#[test]
fn the_bonus_is_computed_at_the_next_state() {
    // The signal (obs[1]) changes every step, so R_bonus(s_t) ≠ R_bonus(s_{t+1}).
    let obs: Vec<[f64; 2]> = (0..9).map(|t| [STAY, 0.3 * t as f64 - 1.0]).collect();
    let episodes = vec![Episode { obs: obs[..5].to_vec(), end: End::Terminated }, Episode { obs: obs[4..].to_vec(), end: End::Open }];
    let cfg = config(Algo::Tdeoc);
    let mut net = scripted_net([10.0, 20.0], 1.0);
    let (env, _) = ScriptedEnv::new(episodes.clone());
    let r = collect(&mut Collector::new(boxed(env), 2, SEED), &cfg, &mut net, 7, 0);
    assert_eq!(r.bonus, replica_bonus(&mut net, &cfg, &r.next_obs), "R_bonus(s_{{t+1}}), including the final state of the first episode");
    let at_s = replica_bonus(&mut net, &cfg, &r.obs);
    assert!(r.bonus.iter().zip(&at_s).all(|(a, b)| (a - b).abs() > 1e-6), "differs from R_bonus(s_t): {:?} vs {at_s:?}", r.bonus);
    // By hand at s' with signal 0.2 (step 4): means (3·tanh 0.2, 0) and (0, 3·tanh 0.2), so
    // p = softmax(x, 0), q = softmax(0, x), CE = −Σ p log q / 2, R = 2 × CE × 0.1.
    let x = 3.0 * 0.2f64.tanh();
    let p0 = 1.0 / (1.0 + (-x).exp());
    let ce = -(p0 * (1.0 - p0).ln() + (1.0 - p0) * p0.ln()) / 2.0;
    assert!((r.bonus[3] - 2.0 * ce * 0.1).abs() < 1e-9, "{} vs {}", r.bonus[3], 2.0 * ce * 0.1);
    // OC does not compute the bonus.
    let (env, _) = ScriptedEnv::new(episodes);
    let r = collect(&mut Collector::new(boxed(env), 2, SEED), &config(Algo::Oc), &mut net, 7, 0);
    assert!(r.bonus.iter().all(|&b| b == 0.0));
}

#[test]
fn the_option_carries_over_to_the_next_iteration() {
    // s3 makes the option terminate on the last step of the first iteration.
    let (env, calls) = ScriptedEnv::new(vec![
        Episode { obs: flags(&[STAY, STAY, STAY, SWITCH, STAY, STAY, STAY]), end: End::Terminated },
        Episode { obs: flags(&[STAY, STAY]), end: End::Open },
    ]);
    let cfg = config(Algo::Oc);
    let mut net = scripted_net([10.0, 20.0], 1.0);
    let mut c = Collector::new(boxed(env), 2, SEED);
    let first = collect(&mut c, &cfg, &mut net, 3, 0);
    assert_eq!((first.options.clone(), first.switched.clone()), (vec![1, 1, 1], vec![false, false, true]));
    assert_eq!(first.next_q[2], 10.0, "o' = 0 after the switch at s3");
    // The update changes the weights: π_Ω now prefers option 1 at s3, Q = (30, 40).
    set_scripted(&mut net, [30.0, 40.0], -1.0);
    let second = collect(&mut c, &cfg, &mut net, 2, 3);
    assert_eq!(second.options, vec![0, 0], "the option drawn at s3 in the last iteration continues; π_Ω is not asked again");
    assert_eq!(second.q[0], 30.0, "Q(s3, 0) with the NEW weights");
    assert_eq!(second.obs[0], first.next_obs[2], "the episode continues from s3");
    assert_eq!((second.option_segments, second.option_changes), (1, 0));
    assert!(second.episodes.is_empty());
    let third = collect(&mut c, &cfg, &mut net, 1, 5);
    assert_eq!(ends(&third.episodes), vec![(6, 1.0 + 2.0 + 3.0 + 4.0 + 5.0 + 6.0, 6)], "return and length span the three iterations");
    assert_eq!(calls.lock().unwrap().resets.len(), 2, "the first reset, and the one after the episode ended");
}

#[test]
fn an_episode_ending_at_the_iteration_boundary() {
    let (env, calls) = ScriptedEnv::new(vec![
        Episode { obs: flags(&[STAY, STAY, STAY, STAY]), end: End::Terminated },
        Episode { obs: flags(&[SWITCH, STAY, STAY]), end: End::Open },
    ]);
    let cfg = config(Algo::Oc);
    let mut net = scripted_net([10.0, 20.0], 1.0);
    let mut c = Collector::new(boxed(env), 2, SEED);
    let first = collect(&mut c, &cfg, &mut net, 3, 0);
    assert_eq!(first.terminated, vec![false, false, true]);
    assert_eq!(ends(&first.episodes), vec![(3, 6.0, 3)]);
    assert_eq!(first.option_segments, 1, "the next episode's segment belongs to the next rollout");
    assert_eq!(calls.lock().unwrap().resets.len(), 2, "reset at the end of the episode, inside the first iteration");
    // The new episode's option was drawn at that reset from π_Ω(s0') = option 0, with the
    // weights of the first iteration (as the original's generator, which resets before yielding).
    set_scripted(&mut net, [30.0, 40.0], -1.0);
    let second = collect(&mut c, &cfg, &mut net, 2, 3);
    assert_eq!(second.options, vec![0, 0]);
    assert_eq!(second.obs[0].vector().unwrap(), &[SWITCH, 0.0], "starts from the new episode's reset observation");
    assert_eq!(second.q[0], 30.0, "re-evaluated with the new weights");
    assert_eq!((second.option_segments, second.episodes.len()), (1, 0));
    assert_eq!(calls.lock().unwrap().resets.len(), 2, "no second reset at the start of the next iteration");
    assert_eq!(second.rewards, vec![101.0, 102.0], "episode 2's rewards, its return counted from 0");
}

/// (global step, return, length) of each finished episode.
fn ends(episodes: &[deoc::log::EpisodeRecord]) -> Vec<(u64, f64, u64)> {
    episodes.iter().map(|e| (e.global_step, e.r#return, e.length)).collect()
}
