//! Tabular OC/TDEOC updates against hand computations (spec section 10).

use deoc::fourrooms::agent::{OptionCriticAgent, Transition};
use deoc::fourrooms::bonus::{all_pairs, diversity_bonus, pair_cross_entropy};
use deoc::fourrooms::config::{AgentConfig, Algorithm, PairSampling};
use deoc::fourrooms::softmax::{sample_categorical, sigmoid};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

fn close(a: f64, b: f64, tol: f64) {
    assert!((a - b).abs() <= tol, "{a} vs {b}");
}

fn agent(alg: Algorithm, k: usize) -> OptionCriticAgent {
    let config = AgentConfig { num_options: k, ..AgentConfig::default() };
    OptionCriticAgent::new(alg, &config, 3).unwrap()
}

fn transition(state: usize, next_state: usize, reward: f64, done: bool) -> Transition {
    Transition { state, option: 0, action: 3, reward, next_state, next_option: 0, done }
}

#[test]
fn defaults_are_the_spec_values() {
    let c = AgentConfig::default();
    assert_eq!(c.num_options, 4);
    assert_eq!((c.intra_option_temperature, c.pi_omega_temperature), (1e-3, 1e-3));
    assert_eq!((c.lr_critic, c.lr_action_critic, c.lr_intra), (0.5, 0.5, 1e-2));
    assert_eq!((c.lr_term(Algorithm::Oc), c.lr_term(Algorithm::Tdeoc)), (1e-1, 5e-2));
    assert_eq!(c.discount, 0.99);
    let a = agent(Algorithm::Oc, 4);
    close(a.beta(0, 0), 0.5, 1e-15);
    assert!(OptionCriticAgent::new(Algorithm::Oc, &AgentConfig { num_options: 1, ..c.clone() }, 3).is_err());
    assert!(OptionCriticAgent::new(Algorithm::Oc, &AgentConfig { intra_option_temperature: 0.0, ..c }, 3).is_err());
    assert_eq!("TDEOC".parse::<Algorithm>().unwrap(), Algorithm::Tdeoc);
    assert!("ppo".parse::<Algorithm>().is_err());
}

#[test]
fn one_critic_step_matches_hand_computation() {
    // s=0 -> s'=1, β(1,0)=0.5, Q_Ω(1,·)=[0.5, 0.8]: target = 0.99·(0.5·0.5 + 0.5·0.8) = 0.6435.
    let mut a = agent(Algorithm::Oc, 2);
    a.set_option_value(1, 0, 0.5);
    a.set_option_value(1, 1, 0.8);
    a.set_option_value(0, 0, 0.1);
    a.set_action_value(0, 0, 3, 0.2);
    let t = transition(0, 1, 0.0, false);
    close(a.critic_target(&t), 0.6435, 1e-12);
    let (td_omega, td_u) = a.update_critics(&t);
    close(td_omega, 0.5435, 1e-12);
    close(a.option_value(0, 0), 0.1 + 0.5 * 0.5435, 1e-12);
    close(td_u, 0.6435 - 0.2, 1e-12);
    close(a.action_value(0, 0, 3), 0.2 + 0.5 * 0.4435, 1e-12);
    // Untouched entries stay.
    close(a.option_value(1, 0), 0.5, 0.0);
    close(a.action_value(0, 0, 2), 0.0, 0.0);
}

#[test]
fn self_transition_updates_q_u_with_the_updated_q_omega() {
    // s = s' = 0, w(0,0)=1 → β=σ(1); Q_Ω(0,·)=[0.2, 0.6].
    let mut a = agent(Algorithm::Oc, 2);
    a.set_termination_weight(0, 0, 1.0);
    a.set_option_value(0, 0, 0.2);
    a.set_option_value(0, 1, 0.6);
    let b = 1.0 / (1.0 + (-1.0f64).exp());
    let target1 = 0.99 * ((1.0 - b) * 0.2 + b * 0.6);
    let q_omega = 0.2 + 0.5 * (target1 - 0.2);
    let target2 = 0.99 * ((1.0 - b) * q_omega + b * 0.6);
    a.update_critics(&transition(0, 0, 0.0, false));
    close(a.option_value(0, 0), q_omega, 1e-12);
    close(a.action_value(0, 0, 3), 0.5 * target2, 1e-12);
}

#[test]
fn terminal_target_is_the_reward() {
    let mut a = agent(Algorithm::Tdeoc, 2);
    a.set_option_value(1, 0, 5.0);
    a.set_option_value(1, 1, 5.0);
    let t = transition(0, 1, 1.0, true);
    close(a.critic_target(&t), 1.0, 0.0);
    a.update_critics(&t);
    close(a.option_value(0, 0), 0.5, 1e-12);
    close(a.action_value(0, 0, 3), 0.5, 1e-12);
}

#[test]
fn original_cached_value_mode_uses_the_stale_value_after_a_self_transition() {
    let config = AgentConfig { num_options: 2, original_cached_critic_value: true, ..AgentConfig::default() };
    let mut a = OptionCriticAgent::new(Algorithm::Oc, &config, 3).unwrap();
    a.set_option_value(0, 1, 1.0); // max Q_Ω(0,·) = 1, β(0,0) = 0.5
    a.begin_episode(0, 0);
    let t = Transition { state: 0, option: 0, action: 0, reward: 0.0, next_state: 0, next_option: 0, done: false };
    // Step 1: target 0.99·(0.5·0 + 0.5·1) = 0.495, Q_Ω(0,0) = 0.2475; cache keeps the pre-update 0.
    a.update_critics(&t);
    close(a.option_value(0, 0), 0.2475, 1e-12);
    // Step 2: target 0.99·(0.5·0.2475 + 0.5) = 0.61001..., TD error against the stale 0.
    let target = 0.99 * (0.5 * 0.2475 + 0.5);
    let (td, _) = a.update_critics(&t);
    close(td, target, 1e-12);
    close(a.option_value(0, 0), 0.2475 + 0.5 * target, 1e-12);
}

#[test]
fn policy_gradient_matches_hand_computation() {
    // θ = 0 → π uniform; critic Q_U(s,o,2) = 0.4: Δθ = 0.01·0.4·(e_2 − 0.25).
    let mut a = agent(Algorithm::Oc, 2);
    a.set_action_value(1, 1, 2, 0.4);
    let critic = a.update_intra_option_policy(1, 1, 2);
    close(critic, 0.4, 0.0);
    for (b, want) in [(0, -0.001), (1, -0.001), (2, 0.003), (3, -0.001)] {
        close(a.theta(1, 1, b), want, 1e-15);
    }
    close(a.theta(1, 0, 2), 0.0, 0.0);
    // Temperature 1, θ = [ln 2, 0, 0, 0] → π = [0.4, 0.2, 0.2, 0.2]; baseline: critic = Q_U − Q_Ω.
    let config = AgentConfig { num_options: 2, intra_option_temperature: 1.0, intra_option_baseline: true, ..AgentConfig::default() };
    let mut a = OptionCriticAgent::new(Algorithm::Oc, &config, 3).unwrap();
    a.set_theta(0, 0, 0, 2f64.ln());
    let pi = a.intra_option_policy(0, 0);
    for (p, want) in pi.iter().zip([0.4, 0.2, 0.2, 0.2]) {
        close(*p, want, 1e-12);
    }
    a.set_action_value(0, 0, 0, 0.9);
    a.set_option_value(0, 0, 0.4);
    let critic = a.update_intra_option_policy(0, 0, 0);
    close(critic, 0.5, 1e-12);
    close(a.theta(0, 0, 0), 2f64.ln() + 0.01 * 0.5 * 0.6, 1e-12);
    close(a.theta(0, 0, 1), -0.01 * 0.5 * 0.2, 1e-12);
}

#[test]
fn oc_termination_rises_for_a_worse_option_and_not_for_the_best() {
    let mut a = agent(Algorithm::Oc, 2);
    a.set_option_value(2, 0, 0.3);
    a.set_option_value(2, 1, 0.7);
    // advantage −0.4: w −= 0.1·0.25·(−0.4) → +0.01.
    close(a.update_termination(2, 0, 99.0, 0.0), 0.01, 1e-15);
    close(a.termination_weight(2, 0), 0.01, 1e-15);
    close(a.update_termination(2, 1, 99.0, 0.0), 0.0, 0.0);
    // The step is lr·dβ/dw·(−A): check β(1−β) against a finite difference of the sigmoid.
    let w = 0.7;
    a.set_termination_weight(1, 0, w);
    a.set_option_value(1, 1, 1.0);
    let h = 1e-6;
    let dbeta = (sigmoid(w + h) - sigmoid(w - h)) / (2.0 * h);
    close(a.update_termination(1, 0, 0.0, 0.0), 0.1 * dbeta * 1.0, 1e-9);
}

#[test]
fn tdeoc_termination_follows_the_bonus_above_its_mean() {
    let mut a = agent(Algorithm::Tdeoc, 2);
    close(a.update_termination(0, 0, 0.8, 0.5), 0.05 * 0.25 * 0.3, 1e-15);
    close(a.update_termination(0, 1, 0.2, 0.5), -0.05 * 0.25 * 0.3, 1e-15);
    // Advantage plays no role for TDEOC.
    a.set_option_value(1, 1, 1.0);
    close(a.update_termination(1, 0, 0.5, 0.5), 0.0, 0.0);
    // Running mean includes the newest sample.
    close(a.record_bonus(1.0), 1.0, 0.0);
    close(a.record_bonus(0.0), 0.5, 0.0);
    close(a.record_bonus(2.0), 1.0, 1e-15);
}

#[test]
fn bonus_is_the_cross_entropy_over_four_actions() {
    // p = [0.4,0.2,0.2,0.2], q uniform: CE/4 = ln 4 / 4.
    let p = [0.4, 0.2, 0.2, 0.2];
    let q = [0.25; 4];
    close(pair_cross_entropy(&p, &q, 1e-20), 4f64.ln() / 4.0, 1e-12);
    close(pair_cross_entropy(&q, &p, 1e-20), -(0.25 * 0.4f64.ln() + 0.75 * 0.2f64.ln()) / 4.0, 1e-12);
    // A zero probability is clipped at 1e-20: CE(one-hot a0, one-hot a1) = −ln(1e-20)/4 (+3e-20 terms).
    let one_hot = |i: usize| {
        let mut v = [0.0; 4];
        v[i] = 1.0;
        v
    };
    let diff = pair_cross_entropy(&one_hot(0), &one_hot(1), 1e-20);
    close(diff, -(1e-20f64).ln() / 4.0, 1e-12);
    assert!(pair_cross_entropy(&one_hot(0), &one_hot(0), 1e-20) < 1e-17);
}

#[test]
fn bonus_of_an_agent_averages_all_six_pairs_for_four_options() {
    // Options 0,1 pick action 0; options 2,3 pick action 1 (θ = 1, T = 1e-3): 4 of 6 pairs differ.
    let mut a = agent(Algorithm::Tdeoc, 4);
    for (o, act) in [(0, 0), (1, 0), (2, 1), (3, 1)] {
        a.set_theta(0, o, act, 1.0);
    }
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let differ = -(1e-20f64).ln() / 4.0;
    close(a.diversity_bonus(0, &mut rng), 4.0 * differ / 6.0, 1e-9);
    // State 1 untouched: all options uniform → every pair gives ln 4 / 4.
    close(a.diversity_bonus(1, &mut rng), 4f64.ln() / 4.0, 1e-12);
}

#[test]
fn bonus_pair_sampling_for_more_than_six_pairs() {
    // K = 5 (10 pairs): option 4 differs from all others, options 0..3 agree.
    let pairs = all_pairs(5);
    assert_eq!(pairs.len(), 10);
    let mut policies = [[1.0, 0.0, 0.0, 0.0]; 5];
    policies[4] = [0.0, 1.0, 0.0, 0.0];
    let differ = -(1e-20f64).ln() / 4.0;
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let draws = 4000;
    let mut total = 0.0;
    for _ in 0..draws {
        let b = diversity_bonus(&policies, &pairs, 6, PairSampling::WithoutReplacement, 1e-20, &mut rng);
        // 6 distinct pairs contain between 0 and 4 of the 4 "different" pairs.
        let n_diff = (b / differ * 6.0).round();
        assert!((0.0..=4.0).contains(&n_diff));
        close(b, n_diff * differ / 6.0, 1e-9);
        total += b;
    }
    // Expected value = full mean 4/10 of differ (sampling without replacement is unbiased).
    close(total / draws as f64, 0.4 * differ, 0.1);
    // The original's with-replacement estimator averages min(K, 6) = 5 draws.
    let b = diversity_bonus(&policies, &pairs, 6, PairSampling::OriginalWithReplacement, 1e-20, &mut rng);
    let n_diff = (b / differ * 5.0).round();
    close(b, n_diff * differ / 5.0, 1e-9);
}

#[test]
fn pi_omega_is_greedy_with_ties_split_and_sampling_follows_probabilities() {
    let mut a = agent(Algorithm::Oc, 4);
    for (o, q) in [0.1, 0.3, 0.3, 0.2].into_iter().enumerate() {
        a.set_option_value(0, o, q);
    }
    let p = a.pi_omega(0);
    close(p[1], 0.5, 1e-12);
    close(p[2], 0.5, 1e-12);
    assert!(p[0] < 1e-80 && p[3] < 1e-40);
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    let probs = [0.1, 0.0, 0.6, 0.3];
    let mut counts = [0usize; 4];
    for _ in 0..20_000 {
        counts[sample_categorical(&probs, &mut rng)] += 1;
    }
    assert_eq!(counts[1], 0);
    close(counts[2] as f64 / 20_000.0, 0.6, 0.015);
    close(counts[0] as f64 / 20_000.0, 0.1, 0.01);
}

#[test]
fn termination_map_is_option_by_state() {
    let mut a = agent(Algorithm::Oc, 2);
    a.set_termination_weight(2, 1, 2.0);
    let m = a.termination_map();
    assert_eq!((m.len(), m[0].len()), (2, 3));
    close(m[1][2], sigmoid(2.0), 0.0);
    close(m[0][2], 0.5, 0.0);
}
