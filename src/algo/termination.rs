//! The termination objective's per-sample weight (spec §6): the loss is mean(β(s',o)·w) with
//! w a constant for the gradient.
//!
//! What drives TDEOC's β (issue 18 §2). With β = σ(z), z = θ·h(s′) + b_o, and w = −D, the gradient
//! of the loss on option o's bias over its n_o samples is
//! −(1/n_o) Σ β_i(1−β_i)·D_i = −[mean_o(g)·mean_o(D) + cov_o(g, D)], g = β(1−β).
//! Only the covariance term can make β *spread* (higher where D is high). D is standardised over
//! the whole batch (spec §5), not over each option's steps, so mean_o(D) is not 0: an option that
//! acts where the options disagree most sees mean_o(D) > 0 and its β is pushed up at every state.
//! Adam makes this a full-speed push: with a gradient of steady sign its step is ≈ lr whatever the
//! gradient's size, so β does not slow down as g → 0 near 1 (plain SGD would). On Hopper (lr_β =
//! 2/3 × 1e-4, 10 epochs of n_o/32 ≈ 32 minibatches) the bias can move ≈ 0.02 per iteration, a
//! logit swing of 5 (β 0.08 → 0.92) in ≈ 250 iterations. Measured (`scripts/beta-drive` on
//! `experiments/beta-drive.toml`, logged `d_mean_by_option`, `beta_mean_by_option`): one option's
//! mean D sits at +1 to +4 standard deviations for hundreds of iterations, its β goes to 1.00
//! (it terminates at once whenever chosen) and the other's to 0; over seeds 90–92 the option with
//! the higher mean D had the higher β in 90 % of Hopper's 1,467 iterations and 74 % of TMaze's
//! 1,638. `d_scope = option` standardises D per option, which removes the first term: 48 % and
//! 52 % (chance), β per option within 0.2–0.7 on Hopper, options still about 2 steps long.
use super::config::TerminationObjective;

/// w for one sample: OC/DEOC w = Q(s',o) − V(s') + dc (minimising lowers β where the option is
/// better than the policy over options); TDEOC w = dc − D(s') (minimising maximises β·(D − dc),
/// thesis Eq. 4.1 with dc = 0: a cost raises the diversity an option must gain before it ends,
/// as dc does for OC, Harb et al. 2018); 0 at a terminal s' (no termination decision is taken
/// there) and for PPO.
pub fn termination_weight(
    objective: TerminationObjective,
    q_next: f64,
    v_next: f64,
    d_next: f64,
    deliberation_cost: f64,
    terminal: bool,
) -> f64 {
    if terminal {
        return 0.0;
    }
    match objective {
        TerminationObjective::None => 0.0,
        TerminationObjective::OptionCriticAdvantage => q_next - v_next + deliberation_cost,
        // dc = 0 (the default) gives exactly −D, zero's sign included.
        TerminationObjective::Diversity if deliberation_cost == 0.0 => -d_next,
        TerminationObjective::Diversity => deliberation_cost - d_next,
    }
}
