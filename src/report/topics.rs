//! Read-side structs of the channels the report uses beyond `/train/iteration`: evaluation
//! episodes and option trajectories (JSON in `RunSeries::other_topics`; the training side writes
//! the same field names). Messages that do not match are counted and reported, never fatal.

use serde::de::DeserializeOwned;
use serde::Deserialize;

use crate::plot::runs::RunSeries;

/// Topic of evaluation episodes (deterministic policy, separate environment).
pub const EVAL_TOPIC: &str = "/eval/episode";
/// Topic of recorded training episodes with positions and options.
pub const TRAJECTORY_TOPIC: &str = "/train/trajectory";
/// Topic the four-rooms experiment logs its runs on (such logs are linked, not analysed).
pub const FOURROOMS_TOPIC: &str = "/fourrooms/run";

/// One evaluation episode.
#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct EvalEpisode {
    /// Index of the training iteration after which the evaluation ran (as `/train/iteration`'s).
    pub iteration: u64,
    /// Environment steps of training done then.
    pub global_step: u64,
    /// Index of the episode within its evaluation round.
    pub episode: u64,
    /// Unscaled return (`null` for a non-finite one).
    #[serde(rename = "return")]
    pub episode_return: Option<f64>,
    /// Episode length in steps.
    pub length: u64,
}

/// One recorded training episode: positions s_0..s_n and the option acting at each step.
#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct Trajectory {
    /// Iteration in which the episode ran.
    pub iteration: u64,
    /// Global step at the episode's end.
    pub global_step: u64,
    /// x of the agent at s_0..s_n (TMaze: the ball).
    pub x: Vec<f64>,
    /// y of the agent at s_0..s_n.
    pub y: Vec<f64>,
    /// Option that acted at step t (length n).
    pub option: Vec<u64>,
    /// Whether the option terminated at s_{t+1} (length n).
    pub terminated: Vec<bool>,
    /// The task switch had already happened.
    pub task_switched: bool,
}

impl Trajectory {
    /// Whether the array lengths agree (n + 1 positions, n options and terminations).
    pub fn is_consistent(&self) -> bool {
        let n = self.option.len();
        self.x.len() == n + 1 && self.y.len() == n + 1 && self.terminated.len() == n
    }
}

/// The messages of `topic` in `run` that decode as `T`; every one that does not is described in
/// `warnings` (file, topic, how many, the first error).
pub fn decode_topic<T: DeserializeOwned>(run: &RunSeries, topic: &str, warnings: &mut Vec<String>) -> Vec<T> {
    let Some(messages) = run.other_topics.get(topic) else { return Vec::new() };
    let mut out = Vec::with_capacity(messages.len());
    let mut first_error = None;
    for m in messages {
        match T::deserialize(&m.json) {
            Ok(v) => out.push(v),
            Err(e) => {
                first_error.get_or_insert(e.to_string());
            }
        }
    }
    if let Some(e) = first_error {
        warnings.push(format!(
            "{}: {} of {} {topic} messages could not be read and were skipped (first: {e})",
            run.path.display(),
            messages.len() - out.len(),
            messages.len()
        ));
    }
    out
}
