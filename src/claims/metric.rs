//! The per-run numbers the claims compare ([`Metric`]), each from the report's own definitions
//! (final score, success rate, adaptation) where the report has one.
//!
//! Decisions for the metrics the report does not show:
//! - `dominant_share`: over the last half of the run's iterations (⌈n/2⌉, after the cut), the
//!   most used option's share of the steps; undefined for runs with one option (PPO).
//! - `late_dip`: the iterations split into four quarters (⌊n/4⌋ each, the rest to the last); the
//!   last quarter's episode-weighted mean return minus the best of the first three. Quarters, not
//!   sliding windows: the maximum over many overlapping noisy windows is biased upwards, which
//!   would make every run look as if it dipped.
//! - `auc`: the mean over iterations of the iteration's mean return (each iteration is the same
//!   number of steps, so this is the area under the return-vs-steps curve divided by the steps).
//! - `mean_option_duration`: the mean over iterations of the logged mean option duration.
//! - `stem_enrichment_before` / `_after`: [`RegionCounts::enrichment`] of the TMaze's stem over
//!   the recorded paths of the episodes that started before / after the switch (a compact record
//!   keeps the last 10 of each phase); undefined without paths or without terminations outside.
//! - `turn_share_gap` / `option_specialisation`: from [`OptionProfile`] over the last 10 % of
//!   iterations (after the cut); undefined for runs logged before the per-option action
//!   statistics, with one option acting, and (the gap) for continuous actions.
//! - `airborne_enrichment`: [`RegionCounts::airborne`]'s enrichment (the last half of the
//!   iterations); undefined for runs logged before `airborne_counts`.
//! - `hallway_ratio`, `steps_before_move`, `steps_after_move`: from the four-rooms run
//!   (`fourrooms::record`, whose docs give the windows); undefined for every other run.
//! - `recovery_iterations`: ∞ for a run that never recovered (it counts as slower than any that
//!   did); undefined for a run with nothing to recover (no level before the switch).
use super::spec::Metric;
use crate::envs::tmaze::TMazeRegion;
use crate::fourrooms::record::FourRoomsRun;
use crate::results::localisation::{phase, RegionCounts};
use crate::results::options::OptionProfile;
use crate::results::stats::{episode_weighted_mean, mean};
use crate::results::transfer::run_adaptation;
use crate::results::view::RunView;

/// The value of `metric` for one run; `None` where it is undefined.
pub fn run_metric(r: &RunView, metric: Metric, adapt_window: usize) -> Option<f64> {
    let it = &r.run.iterations;
    match metric {
        Metric::FinalReturn => r.final_return,
        Metric::FinalSuccessRate => r.final_success,
        Metric::PreSwitchReturn => run_adaptation(r, adapt_window).and_then(|a| a.pre),
        Metric::RecoveryIterations => run_adaptation(r, adapt_window)
            .filter(|a| !a.nothing_to_recover() && a.pre.is_some())
            .map(|a| a.recovery.map_or(f64::INFINITY, |k| k as f64)),
        Metric::DominantShare => {
            let last = &it[it.len() - it.len().div_ceil(2)..];
            let k = last.iter().map(|m| m.option_steps.len()).max()?;
            if k < 2 {
                return None;
            }
            let totals: Vec<u64> = (0..k).map(|o| last.iter().map(|m| m.option_steps.get(o).copied().unwrap_or(0)).sum()).collect();
            let all: u64 = totals.iter().sum();
            (all > 0).then(|| *totals.iter().max().unwrap_or(&0) as f64 / all as f64)
        }
        Metric::LateDip => {
            let q = r.returns.len() / 4;
            if q == 0 {
                return None;
            }
            let best_earlier = (0..3).filter_map(|i| episode_weighted_mean(&r.returns[i * q..(i + 1) * q])).reduce(f64::max)?;
            episode_weighted_mean(&r.returns[3 * q..]).map(|last| last - best_earlier)
        }
        Metric::Auc => {
            let v: Vec<f64> = r.returns.iter().filter_map(|(m, _)| m.filter(|m| m.is_finite())).collect();
            (!v.is_empty()).then(|| mean(&v))
        }
        Metric::StemEnrichmentBefore | Metric::StemEnrichmentAfter => {
            let after = metric == Metric::StemEnrichmentAfter;
            RegionCounts::of(phase(&r.trajectories, after), |x, y| TMazeRegion::of(x, y) == TMazeRegion::Stem).enrichment()
        }
        Metric::TurnShareGap => OptionProfile::of(it)?.turn_shares_of_top_two().map(|(high, low)| high - low),
        Metric::OptionSpecialisation => OptionProfile::of(it)?.specialisation().filter(|s| s.is_finite()),
        Metric::AirborneEnrichment => RegionCounts::airborne(it)?.enrichment(),
        Metric::HallwayRatio => FourRoomsRun::of(r.run)?.hallway_ratio(),
        Metric::StepsBeforeMove => FourRoomsRun::of(r.run)?.steps_before_move(),
        Metric::StepsAfterMove => FourRoomsRun::of(r.run)?.steps_after_move(),
        Metric::MeanOptionDuration => {
            let v: Vec<f64> = it.iter().filter_map(|m| m.mean_option_duration.filter(|d| d.is_finite())).collect();
            (!v.is_empty()).then(|| mean(&v))
        }
    }
}

/// The per-episode curve of `metric` for one run, for metrics that have one
/// ([`Metric::has_curve`]); `None` where it is undefined.
pub fn run_curve(r: &RunView, metric: Metric) -> Option<Vec<f64>> {
    match metric {
        Metric::StepsAfterMove => FourRoomsRun::of(r.run)?.recovery_curve(),
        _ => None,
    }
}
