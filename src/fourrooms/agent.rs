//! Tabular option-critic (OC) and TDEOC with K options (spec section 10; original: the
//! `option_critic` fourrooms script and its TDEOC fork `TDEOC_Tabular.py`).
//!
//! Parameterisation (tables indexed by state s, option o, action a):
//! - Q_Ω(s,o) (`option_value`), Q_U(s,o,a) (`action_value`), intra-option weights θ(s,o,a),
//!   termination weights w(s,o) with β(s,o) = sigmoid(w(s,o)); all start at 0 (so β = 0.5).
//! - π(a|s,o) = softmax(θ(s,o,·)/T_intra); π_Ω(o|s) = softmax(Q_Ω(s,·)/T_Ω), both T = 1e-3, so
//!   π_Ω is greedy with uniform tie-breaking in effect (the original's softmax over Q_Ω, not its
//!   commented-out ε-greedy).
//!
//! Per-step order (the original's, which the spec's "after the possible option switch at s'"
//! describes): act a in s under o → observe s', r → sample termination β(s',o); if it fires,
//! draw o' ~ π_Ω(·|s') (possibly o again), else o' = o → draw a' ~ π(·|s',o') → then
//! [`Self::update_critics`] (Q_Ω first, then Q_U), [`Self::update_intra_option_policy`] at
//! (s', o', a'), [`Self::update_termination`] at (s', o'). On the terminal step the updates are
//! still made (the critics with target r only), as in the original.
//!
//! Decisions made where the spec is silent:
//! - The Q_Ω TD error uses the current table value Q_Ω(s,o); the original cached the value read
//!   one step earlier, which is stale after a self-transition (a wall bump). Harness: fresh value;
//!   `AgentConfig::original_cached_critic_value = true` reproduces the original.
//! - The Q_U target reads Q_Ω(s',·) *after* the Q_Ω update of this step (original order).
//! - Policy gradient: θ(s',o',·) += lr_intra·Q_U(s',o',a')·(e_{a'} − π(·|s',o')), i.e. the
//!   log-softmax gradient without the 1/T factor, as in the original (`IntraOptionGradient`);
//!   with `intra_option_baseline` the critic is Q_U − Q_Ω(s',o').
//! - Terminations (spec section 10): OC w(s',o') −= lr·β(1−β)·(Q_Ω(s',o') − max Q_Ω(s',·));
//!   TDEOC w(s',o') += lr·β(1−β)·(R_bonus(s') − mean R_bonus), where the running mean is over all
//!   steps of the run so far *including* this one (original `sum/samples`, std fixed at 1).
//! - OC does not compute R_bonus at all (it uses none; this also keeps OC's RNG stream free of
//!   pair draws).

use rand::Rng;

use super::bonus::{all_pairs, diversity_bonus};
use super::config::{AgentConfig, Algorithm};
use super::env::NUM_ACTIONS;
use super::error::FourRoomsError;
use super::softmax::{sample_categorical, sigmoid, softmax_into};

/// One transition (s, o, a, r, s', done) for the intra-option critic updates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Transition {
    /// State s the action was taken in.
    pub state: usize,
    /// Option o active in s.
    pub option: usize,
    /// Action a taken in s.
    pub action: usize,
    /// Reward r.
    pub reward: f64,
    /// Next state s'.
    pub next_state: usize,
    /// Option o' active in s' after the possible switch (used only by the cached-value mode).
    pub next_option: usize,
    /// True when s' is terminal (the goal).
    pub done: bool,
}

/// A tabular option-critic learner; `algorithm` selects the termination objective.
#[derive(Debug, Clone)]
pub struct OptionCriticAgent {
    algorithm: Algorithm,
    config: AgentConfig,
    num_states: usize,
    /// Q_Ω(s,o) at `s*K + o`.
    option_value: Vec<f64>,
    /// Q_U(s,o,a) at `(s*K + o)*|A| + a`.
    action_value: Vec<f64>,
    /// θ(s,o,a) at `(s*K + o)*|A| + a`.
    theta: Vec<f64>,
    /// w(s,o) at `s*K + o`.
    termination_weights: Vec<f64>,
    /// Unordered option pairs for R_bonus.
    pairs: Vec<(usize, usize)>,
    bonus_sum: f64,
    bonus_count: u64,
    /// Q_Ω of the current (s, o) as read one step earlier (original cached-value mode only).
    cached_option_value: f64,
}

impl OptionCriticAgent {
    /// A fresh agent (all tables at their initial values) for `num_states` states.
    pub fn new(algorithm: Algorithm, config: &AgentConfig, num_states: usize) -> Result<Self, FourRoomsError> {
        config.validate()?;
        let k = config.num_options;
        Ok(Self {
            algorithm,
            config: config.clone(),
            num_states,
            option_value: vec![0.0; num_states * k],
            action_value: vec![0.0; num_states * k * NUM_ACTIONS],
            theta: vec![0.0; num_states * k * NUM_ACTIONS],
            termination_weights: vec![config.termination_init; num_states * k],
            pairs: all_pairs(k),
            bonus_sum: 0.0,
            bonus_count: 0,
            cached_option_value: 0.0,
        })
    }

    /// The algorithm this agent runs.
    pub fn algorithm(&self) -> Algorithm {
        self.algorithm
    }

    /// Number of options K.
    pub fn num_options(&self) -> usize {
        self.config.num_options
    }

    fn so(&self, s: usize, o: usize) -> usize {
        s * self.config.num_options + o
    }

    fn soa(&self, s: usize, o: usize, a: usize) -> usize {
        self.so(s, o) * NUM_ACTIONS + a
    }

    /// Q_Ω(s,o).
    pub fn option_value(&self, s: usize, o: usize) -> f64 {
        self.option_value[self.so(s, o)]
    }

    /// max_o Q_Ω(s,o).
    pub fn max_option_value(&self, s: usize) -> f64 {
        let k = self.config.num_options;
        self.option_value[s * k..(s + 1) * k].iter().copied().fold(f64::NEG_INFINITY, f64::max)
    }

    /// Q_U(s,o,a).
    pub fn action_value(&self, s: usize, o: usize, a: usize) -> f64 {
        self.action_value[self.soa(s, o, a)]
    }

    /// θ(s,o,a), the intra-option policy weight.
    pub fn theta(&self, s: usize, o: usize, a: usize) -> f64 {
        self.theta[self.soa(s, o, a)]
    }

    /// w(s,o), the termination weight.
    pub fn termination_weight(&self, s: usize, o: usize) -> f64 {
        self.termination_weights[self.so(s, o)]
    }

    /// Sets Q_Ω(s,o) (tests and hand examples).
    pub fn set_option_value(&mut self, s: usize, o: usize, value: f64) {
        let i = self.so(s, o);
        self.option_value[i] = value;
    }

    /// Sets Q_U(s,o,a) (tests and hand examples).
    pub fn set_action_value(&mut self, s: usize, o: usize, a: usize, value: f64) {
        let i = self.soa(s, o, a);
        self.action_value[i] = value;
    }

    /// Sets θ(s,o,a) (tests and hand examples).
    pub fn set_theta(&mut self, s: usize, o: usize, a: usize, value: f64) {
        let i = self.soa(s, o, a);
        self.theta[i] = value;
    }

    /// Sets w(s,o) (tests and hand examples).
    pub fn set_termination_weight(&mut self, s: usize, o: usize, value: f64) {
        let i = self.so(s, o);
        self.termination_weights[i] = value;
    }

    /// β(s,o) = sigmoid(w(s,o)).
    pub fn beta(&self, s: usize, o: usize) -> f64 {
        sigmoid(self.termination_weight(s, o))
    }

    /// β(s,o) for every option and state: `result[o][s]` (the Fig. 4.1 maps).
    pub fn termination_map(&self) -> Vec<Vec<f64>> {
        (0..self.config.num_options).map(|o| (0..self.num_states).map(|s| self.beta(s, o)).collect()).collect()
    }

    /// π(·|s,o) = softmax(θ(s,o,·)/T_intra).
    pub fn intra_option_policy(&self, s: usize, o: usize) -> [f64; NUM_ACTIONS] {
        let start = self.soa(s, o, 0);
        let mut out = [0.0; NUM_ACTIONS];
        softmax_into(&self.theta[start..start + NUM_ACTIONS], self.config.intra_option_temperature, &mut out);
        out
    }

    /// π_Ω(·|s) = softmax(Q_Ω(s,·)/T_Ω).
    pub fn pi_omega(&self, s: usize) -> Vec<f64> {
        let k = self.config.num_options;
        let mut out = vec![0.0; k];
        softmax_into(&self.option_value[s * k..(s + 1) * k], self.config.pi_omega_temperature, &mut out);
        out
    }

    /// Marks the start of an episode in s with option o (caches Q_Ω(s,o) for the original mode).
    pub fn begin_episode(&mut self, s: usize, o: usize) {
        self.cached_option_value = self.option_value(s, o);
    }

    /// Draws an option o ~ π_Ω(·|s).
    pub fn sample_option(&self, s: usize, rng: &mut impl Rng) -> usize {
        sample_categorical(&self.pi_omega(s), rng)
    }

    /// Draws an action a ~ π(·|s,o).
    pub fn sample_action(&self, s: usize, o: usize, rng: &mut impl Rng) -> usize {
        sample_categorical(&self.intra_option_policy(s, o), rng)
    }

    /// Draws whether option o terminates in s (probability β(s,o)).
    pub fn sample_termination(&self, s: usize, o: usize, rng: &mut impl Rng) -> bool {
        rng.gen::<f64>() < self.beta(s, o)
    }

    /// R_bonus(s): mean over option pairs of CE(π(·|s,o_i), π(·|s,o_j)) / |A| (see `bonus`).
    pub fn diversity_bonus(&self, s: usize, rng: &mut impl Rng) -> f64 {
        let policies: Vec<[f64; NUM_ACTIONS]> = (0..self.config.num_options).map(|o| self.intra_option_policy(s, o)).collect();
        diversity_bonus(&policies, &self.pairs, self.config.bonus_pairs, self.config.bonus_pair_sampling, self.config.bonus_prob_clip, rng)
    }

    /// Adds a bonus sample to the run's running mean and returns the new mean.
    pub fn record_bonus(&mut self, bonus: f64) -> f64 {
        self.bonus_sum += bonus;
        self.bonus_count += 1;
        self.bonus_mean()
    }

    /// Running mean of R_bonus over the run (0 before any sample).
    pub fn bonus_mean(&self) -> f64 {
        if self.bonus_count == 0 {
            0.0
        } else {
            self.bonus_sum / self.bonus_count as f64
        }
    }

    /// The intra-option Q-learning target r + γ[(1−β(s',o))·Q_Ω(s',o) + β(s',o)·max Q_Ω(s',·)]
    /// (just r when done), with the current tables.
    pub fn critic_target(&self, t: &Transition) -> f64 {
        if t.done {
            return t.reward;
        }
        let beta = self.beta(t.next_state, t.option);
        let continuation = (1.0 - beta) * self.option_value(t.next_state, t.option) + beta * self.max_option_value(t.next_state);
        t.reward + self.config.discount * continuation
    }

    /// Intra-option Q-learning of Q_Ω(s,o) and then Q_U(s,o,a) (spec section 10); returns the
    /// two TD errors (Q_Ω, Q_U). The Q_U target is recomputed after the Q_Ω step (original order).
    pub fn update_critics(&mut self, t: &Transition) -> (f64, f64) {
        let target = self.critic_target(t);
        let i = self.so(t.state, t.option);
        let before = self.option_value[i];
        let current = if self.config.original_cached_critic_value { self.cached_option_value } else { before };
        let td_omega = target - current;
        self.option_value[i] += self.config.lr_critic * td_omega;
        if !t.done {
            // The original read Q_Ω(s',·) before this step's update and kept Q_Ω(s',o').
            let read_before =
                if self.so(t.next_state, t.next_option) == i { before } else { self.option_value(t.next_state, t.next_option) };
            self.cached_option_value = read_before;
        }

        let target_u = self.critic_target(t);
        let j = self.soa(t.state, t.option, t.action);
        let td_u = target_u - self.action_value[j];
        self.action_value[j] += self.config.lr_action_critic * td_u;
        (td_omega, td_u)
    }

    /// Intra-option policy gradient at (s, o, a) with Q_U as the critic:
    /// θ(s,o,·) += lr_intra·critic·(e_a − π(·|s,o)); returns the critic value used.
    pub fn update_intra_option_policy(&mut self, s: usize, o: usize, a: usize) -> f64 {
        let mut critic = self.action_value(s, o, a);
        if self.config.intra_option_baseline {
            critic -= self.option_value(s, o);
        }
        let pmf = self.intra_option_policy(s, o);
        let start = self.soa(s, o, 0);
        let lr = self.config.lr_intra;
        for (b, p) in pmf.iter().enumerate() {
            self.theta[start + b] -= lr * critic * p;
        }
        self.theta[start + a] += lr * critic;
        critic
    }

    /// The termination step at (s', o'). OC: w −= lr·β(1−β)·(Q_Ω(s',o') − max Q_Ω(s',·)).
    /// TDEOC: w += lr·β(1−β)·(bonus − bonus_mean) with `bonus = R_bonus(s')` and `bonus_mean`
    /// its running mean. Returns the applied change of w(s',o').
    pub fn update_termination(&mut self, s: usize, o: usize, bonus: f64, bonus_mean: f64) -> f64 {
        let beta = self.beta(s, o);
        let magnitude = beta * (1.0 - beta);
        let delta = match self.algorithm {
            Algorithm::Oc => {
                let advantage = self.option_value(s, o) - self.max_option_value(s);
                -self.config.lr_term_oc * magnitude * advantage
            }
            Algorithm::Tdeoc => self.config.lr_term_tdeoc * magnitude * (bonus - bonus_mean),
        };
        let i = self.so(s, o);
        self.termination_weights[i] += delta;
        delta
    }
}
