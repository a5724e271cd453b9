//! Learning smoke tests of the option learners, like PPO's in train_run.rs: OC and TDEOC on
//! Hopper for 12 iterations of the default 2048 steps (seed 10, the spec's settings). A random
//! policy falls at once (return ~15); both learners clearly improve, use both options, and
//! TDEOC computes its diversity bonus and D.
use deoc::algo::config::{Algo, TrainConfig};
use deoc::algo::learner::Learner;
use deoc::envs::{make, EnvOptions};

fn learns_to_hop(algo: Algo) {
    let mut cfg = TrainConfig::for_task("hopper", algo).unwrap();
    cfg.total_steps = 12 * 2048;
    let mut learner = Learner::new(cfg, make("hopper", &EnvOptions::default()).unwrap()).unwrap();
    let mut returns = Vec::new();
    let mut option_steps = [0u64; 2];
    while !learner.done() {
        let m = learner.iterate().unwrap().metrics;
        returns.push(m.episode_return_mean.unwrap());
        option_steps[0] += m.option_steps[0];
        option_steps[1] += m.option_steps[1];
        assert!(m.termination_rate.is_some_and(|r| (0.0..=1.0).contains(&r)) && m.beta_mean.is_some());
        if algo == Algo::Tdeoc {
            assert!(m.diversity_bonus_mean.is_some_and(|b| b > 0.0) && m.d_std.is_some(), "TDEOC computes R_bonus and D");
        } else {
            assert!(m.diversity_bonus_mean.is_none() && m.d_mean.is_none());
        }
    }
    let first = returns[0];
    let last = (returns[returns.len() - 1] + returns[returns.len() - 2]) / 2.0;
    eprintln!("{algo} hopper returns per iteration: {returns:.1?}; option steps {option_steps:?}");
    assert!(first < 60.0, "a random policy falls at once: {first}");
    assert!(last > 2.5 * first && last > 120.0, "{algo}: no clear improvement: {first} -> {last}");
    let share = option_steps[0].min(option_steps[1]) as f64 / (option_steps[0] + option_steps[1]) as f64;
    assert!(share > 0.05, "{algo}: both options are used (minor option's share {share:.3})");
}

#[test]
fn oc_learns_to_hop_on_a_small_budget() {
    learns_to_hop(Algo::Oc);
}

#[test]
fn tdeoc_learns_to_hop_on_a_small_budget() {
    learns_to_hop(Algo::Tdeoc);
}
