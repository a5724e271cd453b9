//! The termination objective's per-sample weight (spec §6): the loss is mean(β(s',o)·w) with
//! w a constant for the gradient.
use super::config::TerminationObjective;

/// w for one sample: OC/DEOC w = Q(s',o) − V(s') + dc (minimising lowers β where the option is
/// better than the policy over options); TDEOC w = −D(s') (minimising maximises β·D, thesis
/// Eq. 4.1); 0 at a terminal s' (no termination decision is taken there) and for PPO.
pub fn termination_weight(objective: TerminationObjective, q_next: f64, v_next: f64, d_next: f64, deliberation_cost: f64, terminal: bool) -> f64 {
    if terminal {
        return 0.0;
    }
    match objective {
        TerminationObjective::None => 0.0,
        TerminationObjective::OptionCriticAdvantage => q_next - v_next + deliberation_cost,
        TerminationObjective::Diversity => -d_next,
    }
}
