//! A run with the numbers derived from its log: per-iteration returns, final scores, evaluation
//! rounds, success rates, the task switch and the recorded trajectories.

use super::eval::{eval_rounds, final_eval_score, final_eval_success, EvalRound};
use super::runs::{iteration_returns, RunSeries};
use super::stats::final_score;
use super::success::{is_goal_task, iteration_success};
use super::topics::{decode_topic, EvalEpisode, Trajectory, EVAL_TOPIC, TRAJECTORY_TOPIC};
use crate::log::messages::EventKind;

/// The task switch of a transfer run (first `task_switch` event).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SwitchPoint {
    /// Iteration in which the switch happened.
    pub iteration: u64,
    /// Global step of the switch.
    pub global_step: u64,
}

/// A run with what the report derives from it.
#[derive(Debug, Clone)]
pub struct RunView<'a> {
    /// The run.
    pub run: &'a RunSeries,
    /// (mean return, episodes finished) per iteration.
    pub returns: Vec<(Option<f64>, u64)>,
    /// Final score ([`final_score`]).
    pub final_return: Option<f64>,
    /// Goal tasks: (success rate, episodes finished) of the training episodes per iteration.
    pub success: Option<Vec<(Option<f64>, u64)>>,
    /// Goal tasks: success rate of the training episodes in the final window ([`final_score`]).
    pub final_success: Option<f64>,
    /// Goal tasks: success rate of the evaluation episodes of the final window's rounds.
    pub final_eval_success: Option<f64>,
    /// Evaluation rounds in order.
    pub eval: Vec<EvalRound>,
    /// Mean evaluation return of the rounds in the final window (else of the last round).
    pub final_eval_return: Option<f64>,
    /// The task switch, for transfer runs.
    pub switch: Option<SwitchPoint>,
    /// Recorded trajectories (consistent ones only).
    pub trajectories: Vec<Trajectory>,
}

impl<'a> RunView<'a> {
    /// Derives the report's numbers from `run`; unreadable messages go to `warnings`.
    pub fn new(run: &'a RunSeries, warnings: &mut Vec<String>) -> RunView<'a> {
        let returns = iteration_returns(run);
        let eval = eval_rounds(&decode_topic::<EvalEpisode>(run, EVAL_TOPIC, warnings));
        let all: Vec<Trajectory> = decode_topic(run, TRAJECTORY_TOPIC, warnings);
        let n_all = all.len();
        let trajectories: Vec<Trajectory> = all.into_iter().filter(Trajectory::is_consistent).collect();
        if trajectories.len() < n_all {
            warnings.push(format!(
                "{}: {} {TRAJECTORY_TOPIC} messages have arrays of mismatched lengths and were skipped",
                run.path.display(),
                n_all - trajectories.len()
            ));
        }
        let switch = run
            .events
            .iter()
            .find(|e| e.is(EventKind::TaskSwitch))
            .map(|e| SwitchPoint { iteration: e.iteration, global_step: e.global_step });
        let goal = is_goal_task(&run.task);
        let success = goal.then(|| iteration_success(run));
        RunView {
            final_return: final_score(&returns),
            final_success: success.as_deref().and_then(final_score),
            final_eval_success: if goal { final_eval_success(&eval, returns.len()) } else { None },
            success,
            final_eval_return: final_eval_score(&eval, returns.len()),
            returns,
            eval,
            switch,
            trajectories,
            run,
        }
    }
}
