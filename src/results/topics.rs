//! The channels read back beyond `/train/iteration` — evaluation episodes and option
//! trajectories, decoded from `RunSeries::other_topics` with the writer's own structs. Messages
//! that do not decode are counted and reported, never fatal.

use serde::de::DeserializeOwned;

use super::runs::RunSeries;

/// Topic of evaluation episodes (deterministic policy, separate environment).
pub use crate::log::messages::EVAL_EPISODE_TOPIC as EVAL_TOPIC;
/// Topic of recorded training episodes with positions and options.
pub use crate::log::messages::TRAJECTORY_TOPIC;
/// Topic the four-rooms experiment logs its runs on (such logs are linked, not analysed).
pub const FOURROOMS_TOPIC: &str = "/fourrooms/run";

/// One evaluation episode (the writer's struct).
pub use crate::log::EvalEpisodeRecord as EvalEpisode;
/// One recorded training episode (the writer's struct).
pub use crate::log::TrajectoryRecord as Trajectory;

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
