//! The report's figures as data, built from grouped runs; drawing is in `crate::plot` (band,
//! interval and trajectory figures). Every curve of an algorithm has the colour the report's one
//! [`ColourMap`] gives it.

use super::trajectory::trajectory_panels;
use crate::envs::tmaze::{GOALS, GOAL_HALF_WIDTH, STEM_BOX, TMAZE_NAME, WALLS};
use crate::plot::band::{BandCurve, BandFigure, Marker, Panel};
use crate::plot::colours::{ColourMap, DOMINANT_OPTION, EXTRA_COLOURS, OTHER_OPTIONS};
use crate::plot::learning::{learning_figure, mean_std_band, BAND_STD};
use crate::plot::trajectory::TrajectoryFigure;
use crate::results::curves::{grid_samples, mean_curve, option_activity, return_curve, success_curve, MeanCurve, GRID_POINTS};
use crate::results::group::{Group, TaskRuns};
use crate::results::stats::{median, Bootstrap, Estimate};
use crate::results::view::RunView;

/// Grid points of an IQM curve (each point is a bootstrap of its own).
pub const IQM_GRID_POINTS: usize = 100;

/// How curves are drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CurveOptions {
    /// Half-width k of the centred moving average over logged iterations (2k + 1 iterations;
    /// 0: no smoothing). Never averages across a task switch.
    pub smooth: usize,
}

impl CurveOptions {
    /// The note that states the smoothing on a figure.
    pub fn note(&self) -> String {
        if self.smooth == 0 {
            "no smoothing".into()
        } else {
            format!("smoothed: centred moving average over {} logged iterations per run (not across a task switch)", 2 * self.smooth + 1)
        }
    }
}

/// The task-switch marker of a task's runs: at the median switch step, the range in the label
/// when runs switched at different steps.
pub fn switch_markers(task: &TaskRuns) -> Vec<Marker> {
    let steps: Vec<f64> = task.groups.iter().flat_map(|g| g.runs.iter()).filter_map(|r| r.switch).map(|s| s.global_step as f64).collect();
    if steps.is_empty() {
        return Vec::new();
    }
    let (lo, hi) = steps.iter().fold((f64::MAX, f64::MIN), |(a, b), &v| (a.min(v), b.max(v)));
    let label = if lo == hi { "task switch".to_string() } else { format!("task switch ({lo:.0}–{hi:.0})") };
    vec![Marker { x: median(&steps), label }]
}

/// Per group, the mean curve of the runs' (x, y) points.
fn group_means(task: &TaskRuns, points: impl Fn(&RunView) -> Vec<(f64, f64)>, only_options: bool) -> Vec<(String, MeanCurve)> {
    task.groups
        .iter()
        .filter(|g| !only_options || g.uses_options())
        .map(|g| (g.label.clone(), mean_curve(&g.runs.iter().map(&points).filter(|p| !p.is_empty()).collect::<Vec<_>>(), GRID_POINTS)))
        .filter(|(_, c)| !c.steps.is_empty())
        .collect()
}

/// Thesis-style learning curves (mean ± 0.5 std over seeds) of the training returns.
pub fn learning_mean(task: &TaskRuns, colours: &ColourMap, options: CurveOptions) -> BandFigure {
    let curves = group_means(task, |r| return_curve(r, options.smooth), false);
    learning_figure(&task.task, &curves, colours, switch_markers(task), &options.note())
}

/// rliable-style learning curves: IQM over seeds with its 95 % bootstrap band at each step.
pub fn learning_iqm(task: &TaskRuns, colours: &ColourMap, options: CurveOptions, bootstrap: &Bootstrap) -> BandFigure {
    let curves = task
        .groups
        .iter()
        .filter_map(|g| {
            let runs: Vec<Vec<(f64, f64)>> = g.runs.iter().map(|r| return_curve(r, options.smooth)).filter(|p| !p.is_empty()).collect();
            let grid = grid_samples(&runs, IQM_GRID_POINTS);
            let est: Vec<(f64, Estimate)> = grid
                .iter()
                .enumerate()
                .map(|(i, (x, ys))| (*x, bootstrap.iqm(&format!("iqm-curve/{}/{}/{i}", task.task, g.label), ys)))
                .collect();
            (!est.is_empty()).then(|| BandCurve {
                label: format!("{} ({} seed{})", g.label, runs.len(), if runs.len() == 1 { "" } else { "s" }),
                colour: colours.get(&g.label),
                x: est.iter().map(|e| e.0).collect(),
                centre: est.iter().map(|e| e.1.point).collect(),
                lo: est.iter().map(|e| e.1.lo).collect(),
                hi: est.iter().map(|e| e.1.hi).collect(),
            })
        })
        .collect();
    let pct = (bootstrap.confidence * 100.0).round();
    BandFigure {
        title: format!("{}: episode return (IQM over seeds, {pct:.0} % stratified bootstrap CI)", task.task),
        note: format!("{}; {} resamples per point, seed {}", options.note(), bootstrap.resamples, bootstrap.seed),
        panels: vec![Panel {
            x_desc: "global step".into(),
            y_desc: "episode return (IQM)".into(),
            curves,
            markers: switch_markers(task),
            x_is_step: true,
            ..Panel::default()
        }],
    }
}

/// Evaluation returns (deterministic policy) vs training step, mean ± 0.5 std; `None` without
/// evaluation rounds.
pub fn eval_curves(task: &TaskRuns, colours: &ColourMap) -> Option<BandFigure> {
    let curves = group_means(task, |r| r.eval.iter().map(|e| (e.global_step as f64, e.mean_return)).collect(), false);
    if curves.is_empty() {
        return None;
    }
    let mut fig = learning_figure(
        &task.task,
        &curves,
        colours,
        switch_markers(task),
        "each point: the mean return of one evaluation round (deterministic policy, separate environment)",
    );
    fig.title = format!("{}: evaluation return (mean ± {BAND_STD} std over seeds)", task.task);
    fig.panels[0].y_desc = "evaluation return".into();
    Some(fig)
}

/// Goal tasks: the training success rate (episodes that reached the goal), mean ± 0.5 std over
/// seeds; `None` for other tasks.
pub fn success_curves(task: &TaskRuns, colours: &ColourMap, options: CurveOptions) -> Option<BandFigure> {
    let curves = group_means(task, |r| success_curve(r, options.smooth), false);
    if curves.is_empty() {
        return None;
    }
    let mut fig = learning_figure(
        &task.task,
        &curves,
        colours,
        Vec::new(),
        &format!("success: the episode's return is above 0 (the goal was reached); {}", options.note()),
    );
    fig.title = format!("{}: success rate of the training episodes (mean ± {BAND_STD} std over seeds)", task.task);
    fig.panels[0].y_desc = "success rate".into();
    Some(fig)
}

/// Option activity averaged over seeds (thesis Fig. 4.7/4.8): per option learner, steps per
/// iteration of each run's dominant option and of the others, mean ± 0.5 std over seeds.
pub fn option_activity_figure(task: &TaskRuns) -> Option<BandFigure> {
    let panels: Vec<Panel> = task
        .groups
        .iter()
        .filter(|g| g.uses_options())
        .map(|g| {
            let acts: Vec<_> = g.runs.iter().filter_map(|r| option_activity(&r.run.iterations)).collect();
            let side = |dominant: bool| -> Vec<Vec<(f64, f64)>> {
                acts.iter()
                    .map(|a| {
                        a.iteration.iter().copied().zip(if dominant { &a.dominant_steps } else { &a.other_steps }.iter().copied()).collect()
                    })
                    .collect()
            };
            let band = |label: &str, dominant: bool, colour| BandCurve {
                colour,
                ..mean_std_band(label, &mean_curve(&side(dominant), GRID_POINTS), &ColourMap::default())
            };
            Panel {
                title: g.label.clone(),
                x_desc: "iteration".into(),
                y_desc: "steps active in iteration".into(),
                curves: vec![band("dominant option", true, DOMINANT_OPTION), band("other options", false, OTHER_OPTIONS)],
                legend_right: true,
                x_integer: true,
                ..Panel::default()
            }
        })
        .collect();
    (!panels.is_empty()).then(|| BandFigure {
        title: format!("{}: option activity, each run's dominant option vs the rest (mean ± {BAND_STD} std over seeds)", task.task),
        note: "dominant option: the option with the most steps over the whole run, chosen per run".into(),
        panels,
    })
}

/// Termination rate and mean option duration per iteration, mean ± 0.5 std over seeds, per
/// option learner.
pub fn termination_figure(task: &TaskRuns, colours: &ColourMap) -> Option<BandFigure> {
    let panel = |y_desc: &str, get: fn(&crate::log::IterationMetrics) -> Option<f64>| Panel {
        title: y_desc.to_string(),
        x_desc: "iteration".into(),
        y_desc: y_desc.into(),
        curves: group_means(
            task,
            |r| r.run.iterations.iter().filter_map(|m| get(m).filter(|v| v.is_finite()).map(|v| (m.iteration as f64, v))).collect(),
            true,
        )
        .iter()
        .map(|(l, c)| mean_std_band(l, c, colours))
        .collect(),
        markers: Vec::new(),
        x_integer: true,
        ..Panel::default()
    };
    let panels = vec![panel("termination rate", |m| m.termination_rate), panel("mean option duration (steps)", |m| m.mean_option_duration)];
    panels.iter().any(|p| !p.curves.is_empty()).then(|| BandFigure {
        title: format!("{}: option terminations (mean ± {BAND_STD} std over seeds)", task.task),
        note: "termination rate: fraction of steps at which the active option terminated; duration: mean steps an option stayed active"
            .into(),
        panels,
    })
}

/// Seeds up to which each run of the β figure also gets its 10–90 % band (more would hide the lines).
pub const BETA_BANDS_UP_TO: usize = 6;

/// β over training per seed (issue 18): per option learner, one line per run, its mean β over the
/// iteration's termination decisions in blocks of iterations (at most [`GRID_POINTS`] per run),
/// with the band between β's 10 and 90 % quantiles when the log has them and the group has at
/// most [`BETA_BANDS_UP_TO`] runs; `None` when no run has β.
pub fn beta_figure(task: &TaskRuns) -> Option<BandFigure> {
    let panels: Vec<Panel> = task
        .groups
        .iter()
        .filter(|g| g.uses_options())
        .map(|g| {
            let bands = g.runs.len() <= BETA_BANDS_UP_TO;
            let curves = g
                .runs
                .iter()
                .enumerate()
                .filter_map(|(i, r)| {
                    let its: Vec<_> = r.run.iterations.iter().filter(|m| m.beta_mean.is_some_and(f64::is_finite)).collect();
                    if its.is_empty() {
                        return None;
                    }
                    let block = its.len().div_ceil(GRID_POINTS);
                    let mut c = BandCurve {
                        label: format!("seed {}", r.run.seed),
                        colour: EXTRA_COLOURS[i % EXTRA_COLOURS.len()],
                        x: Vec::new(),
                        centre: Vec::new(),
                        lo: Vec::new(),
                        hi: Vec::new(),
                    };
                    for b in its.chunks(block) {
                        let n = b.len() as f64;
                        let centre = b.iter().filter_map(|m| m.beta_mean).sum::<f64>() / n;
                        let q = |j: usize| {
                            if bands && b.iter().all(|m| m.beta_quantiles.len() == 3) {
                                b.iter().map(|m| m.beta_quantiles[j]).sum::<f64>() / n
                            } else {
                                centre
                            }
                        };
                        c.x.push(b.iter().map(|m| m.iteration as f64).sum::<f64>() / n);
                        c.centre.push(centre);
                        c.lo.push(q(0));
                        c.hi.push(q(2));
                    }
                    Some(c)
                })
                .collect();
            Panel {
                title: g.label.clone(),
                x_desc: "iteration".into(),
                y_desc: "β of the active option".into(),
                curves,
                y_range: Some((0.0, 1.0)),
                legend_right: true,
                x_integer: true,
                ..Panel::default()
            }
        })
        .filter(|p| !p.curves.is_empty())
        .collect();
    (!panels.is_empty()).then(|| BandFigure {
        title: format!("{}: β over training, per seed", task.task),
        note: format!("line: mean β of the active option over each iteration's decisions; band (up to {BETA_BANDS_UP_TO} seeds): its 10–90 % quantiles"),
        panels,
    })
}

/// The option-trajectory figure of one run (thesis Fig. 4.13); `None` without trajectories.
pub fn trajectory_figure(task: &TaskRuns, group: &Group, run: &RunView) -> Option<TrajectoryFigure> {
    let panels = trajectory_panels(&run.trajectories);
    let tmaze = task.task == TMAZE_NAME;
    let goals = if tmaze { GOALS.iter().map(|g| (*g, GOAL_HALF_WIDTH)).collect() } else { Vec::new() };
    let walls = if tmaze { WALLS.to_vec() } else { Vec::new() };
    let regions = if tmaze { vec![("stem".to_string(), STEM_BOX.0, STEM_BOX.1)] } else { Vec::new() };
    (!panels.is_empty()).then(|| TrajectoryFigure {
        title: format!("{}: {} seed {}: paths coloured by the acting option, × = termination", task.task, group.label, run.run.seed),
        panels,
        goals,
        walls,
        regions,
    })
}
