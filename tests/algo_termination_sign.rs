//! The sign of each termination update: one Adam step on the termination loss with the
//! learner's weights raises β where D > 0 (TDEOC) and lowers β for an option better than
//! V (OC), and the reverse for the opposite sign.
use deoc::algo::config::TerminationObjective;
use deoc::algo::termination::termination_weight;
use deoc::nn::{Adam, AdamConfig, LossCoefs, LossTerms};

mod common;

/// β(s'_i, o) for every next observation of the minibatch.
fn betas(net: &mut deoc::nn::OptionCriticNet, mb: &deoc::nn::Minibatch) -> Vec<f64> {
    let out = net.batch_outputs(&mb.next_obs).unwrap();
    (0..mb.next_obs.nrows()).map(|i| out.beta[(i, mb.option)]).collect()
}

/// One termination-only Adam step with per-sample weights from `weight(q_o, v, i)`; returns
/// β before and after.
fn step(option: usize, weight: &dyn Fn(f64, f64, usize) -> f64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let mut net = common::net(2, 11);
    let mut mb = common::minibatch(&mut net, option, 12, &common::RATIOS, &common::ADV_SIGN);
    let next = net.batch_outputs(&mb.next_obs).unwrap();
    let v = next.value();
    mb.termination_weight = (0..mb.next_obs.nrows()).map(|i| weight(next.q[(i, option)], v[i], i)).collect();
    let before = betas(&mut net, &mb);
    let coefs = LossCoefs { terms: LossTerms { termination: true, ..LossTerms::NONE }, ..Default::default() };
    let mut grad = vec![0.0; net.num_params()];
    net.loss_and_grad(&mb, &coefs, &mut grad).unwrap();
    let mut adam = Adam::new(net.num_params(), net.param_groups(0.0, 1e-3), AdamConfig::default()).unwrap();
    adam.step(net.params_mut(), &grad).unwrap();
    (before, betas(&mut net, &mb), mb.termination_weight)
}

fn mean(x: &[f64]) -> f64 {
    x.iter().sum::<f64>() / x.len() as f64
}

#[test]
fn tdeoc_raises_beta_where_d_is_positive() {
    for d in [1.0, -1.0] {
        let (before, after, w) = step(0, &|q, v, _| termination_weight(TerminationObjective::Diversity, q, v, d, 0.0, false));
        assert!(w.iter().all(|&x| x == -d));
        let change = mean(&after) - mean(&before);
        assert!(change * d > 0.0, "D = {d}: mean β changed by {change}");
    }
}

/// Σ_i w_i·(β_i after − β_i before): a first Adam step on mean(β·w) makes it negative.
fn weighted_change(before: &[f64], after: &[f64], w: &[f64]) -> f64 {
    w.iter().zip(before.iter().zip(after)).map(|(w, (b, a))| w * (a - b)).sum()
}

#[test]
fn oc_lowers_beta_for_an_option_better_than_v() {
    let better = termination_weight(TerminationObjective::OptionCriticAdvantage, 2.0, 1.0, 0.0, 0.0, false);
    assert_eq!(better, 1.0, "an option better than V gets a positive weight");
    for option in [0, 1] {
        // The network's own Q(s',o) − V(s'), mixed signs.
        let (before, after, w) =
            step(option, &|q, v, _| termination_weight(TerminationObjective::OptionCriticAdvantage, q, v, 0.0, 0.0, false));
        assert!(weighted_change(&before, &after, &w) < 0.0, "option {option}");
        // Every sample's option better than V (dc shifts all advantages up): mean β goes down.
        let (before, after, w) =
            step(option, &|q, v, _| termination_weight(TerminationObjective::OptionCriticAdvantage, q, v, 0.0, 10.0, false));
        assert!(w.iter().all(|&x| x > 0.0));
        assert!(mean(&after) < mean(&before), "option {option}: β lowered for a better option");
        // Every sample's option worse than V: mean β goes up.
        let (before, after, w) =
            step(option, &|q, v, _| termination_weight(TerminationObjective::OptionCriticAdvantage, q, v, 0.0, -10.0, false));
        assert!(w.iter().all(|&x| x < 0.0));
        assert!(mean(&after) > mean(&before), "option {option}: β raised for a worse option");
    }
}

#[test]
fn a_deliberation_cost_makes_tdeoc_end_options_only_where_d_exceeds_it() {
    assert_eq!(termination_weight(TerminationObjective::Diversity, 1.0, 0.0, 0.3, 0.5, false), 0.2);
    assert_eq!(termination_weight(TerminationObjective::Diversity, 1.0, 0.0, 0.7, 0.5, false), 0.5 - 0.7);
    // D = 0.3 < dc = 0.5: although D is positive, β goes down.
    let (before, after, w) = step(0, &|q, v, _| termination_weight(TerminationObjective::Diversity, q, v, 0.3, 0.5, false));
    assert!(w.iter().all(|&x| (x - 0.2).abs() < 1e-15));
    assert!(mean(&after) < mean(&before));
}

#[test]
fn no_termination_decision_at_terminal_states_or_for_ppo() {
    assert_eq!(termination_weight(TerminationObjective::Diversity, 1.0, 0.0, 5.0, 0.0, true), 0.0);
    assert_eq!(termination_weight(TerminationObjective::OptionCriticAdvantage, 1.0, 0.0, 0.0, 0.0, true), 0.0);
    assert_eq!(termination_weight(TerminationObjective::None, 1.0, 0.0, 5.0, 0.0, false), 0.0);
    assert_eq!(termination_weight(TerminationObjective::OptionCriticAdvantage, 0.5, 2.0, 0.0, 0.25, false), -1.25);
}
