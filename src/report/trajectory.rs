//! Which recorded episodes the report shows as option trajectories (thesis Fig. 4.13): the last
//! few before and after the task switch, per run; drawing is `crate::plot::trajectory`.

use crate::plot::trajectory::TrajectoryPanel;
use crate::results::topics::Trajectory;

/// Recorded episodes drawn per panel (the last ones of their phase).
pub const EPISODES_PER_PANEL: usize = 3;

/// The panels of a run's trajectories: the last [`EPISODES_PER_PANEL`] before and after the
/// switch (one panel if all episodes are on one side).
pub fn trajectory_panels(trajectories: &[Trajectory]) -> Vec<TrajectoryPanel> {
    let mut panels = Vec::new();
    for (switched, name) in [(false, "before the task switch"), (true, "after the task switch")] {
        let side: Vec<&Trajectory> = trajectories.iter().filter(|t| t.task_switched == switched).collect();
        let last: Vec<Trajectory> = side[side.len().saturating_sub(EPISODES_PER_PANEL)..].iter().map(|t| (*t).clone()).collect();
        if let (Some(a), Some(b)) = (last.first(), last.last()) {
            let its = if a.iteration == b.iteration {
                format!("iteration {}", a.iteration)
            } else {
                format!("iterations {}–{}", a.iteration, b.iteration)
            };
            panels.push(TrajectoryPanel { title: format!("{name}: last {} episodes ({its})", last.len()), episodes: last });
        }
    }
    if panels.len() == 1 && trajectories.iter().all(|t| !t.task_switched) {
        panels[0].title = panels[0].title.replace("before the task switch", "recorded");
    }
    panels
}
