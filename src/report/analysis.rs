//! The report's tables, built from the per-run scores of `crate::results`: final scores,
//! evaluation scores, P(X > Y) per task and across tasks, the PPO-normalised aggregate, and the
//! adaptation to a task switch.

use super::tables::{decimals_for, fmt_num, Cell, Table};
use crate::plot::colours::ColourMap;
use crate::results::group::{ordered_pairs, Group, TaskRuns};
use crate::results::scores::{
    Normalised, StatsOptions, FINAL_EVAL_RETURN, FINAL_EVAL_SUCCESS, FINAL_RETURN, FINAL_SUCCESS, POST_SWITCH, PRE_SWITCH, RECOVERY,
};
use crate::results::stats::{aggregate_iqm, mean, median};
use crate::results::success::is_goal_task;
use crate::results::transfer::{run_adaptation, Adaptation};
use crate::results::view::RunView;

/// Decimals of the returns of a task's tables ([`decimals_for`] of its final scores).
pub fn return_decimals(task: &TaskRuns) -> usize {
    decimals_for(&task.groups.iter().flat_map(|g| g.final_scores()).collect::<Vec<_>>())
}
/// Decimals of probabilities, success rates and normalised scores.
pub const RATIO_DECIMALS: usize = 2;

/// The label cell of a group.
fn label_cell(g: &Group, colours: &ColourMap) -> Cell {
    Cell::label(g.label.clone(), colours.css(&g.label))
}

/// Row attributes identifying a group.
fn group_attrs<'a>(g: &'a Group) -> [(&'static str, &'a str); 2] {
    [("algo", g.algo.as_str()), ("settings", g.overrides.as_str())]
}

/// Mean, median, IQM [CI] table of one score per run (`score`, shown with `d` decimals), `kind`
/// e.g. `final`, `eval-final`, `success`.
pub fn score_table(
    task: &TaskRuns,
    kind: &str,
    caption: String,
    score: impl Fn(&RunView) -> Option<f64>,
    d: usize,
    colours: &ColourMap,
    opt: &StatsOptions,
) -> Option<Table> {
    let pct = (opt.bootstrap.confidence * 100.0).round();
    let iqm_title = format!("IQM [{pct:.0} % CI]");
    let mut t = Table::new(
        kind,
        Some(&task.task),
        caption,
        &[("algo", "algorithm"), ("runs", "runs"), ("mean", "mean"), ("median", "median"), ("iqm", &iqm_title)],
    );
    for g in &task.groups {
        let s: Vec<f64> = g.runs.iter().filter_map(&score).collect();
        if s.is_empty() {
            continue;
        }
        let e = opt.bootstrap.iqm(&format!("{kind}/{}/{}", task.task, g.label), &s);
        t.push(
            &group_attrs(g),
            vec![
                label_cell(g, colours),
                Cell::num(Some(s.len() as f64), 0),
                Cell::num(Some(mean(&s)), d),
                Cell::num(Some(median(&s)), d),
                Cell::estimate(e.point, e.lo, e.hi, d),
            ],
        );
    }
    (!t.rows.is_empty()).then_some(t)
}

/// Per-run table: seed, iterations, steps, final score, final evaluation score, log state.
pub fn per_run_table(task: &TaskRuns, colours: &ColourMap) -> Table {
    let d = return_decimals(task);
    let goal = is_goal_task(&task.task);
    let mut columns = vec![
        ("algo", "algorithm"),
        ("seed", "seed"),
        ("iterations", "iterations"),
        ("steps", "steps"),
        (FINAL_RETURN, "final return"),
        (FINAL_EVAL_RETURN, "final eval return"),
    ];
    if goal {
        columns.extend([(FINAL_SUCCESS, "final success"), (FINAL_EVAL_SUCCESS, "final eval success")]);
    }
    columns.push(("log", "log"));
    let mut t = Table::new("per-run", Some(&task.task), format!("{}: every run", task.task), &columns);
    for g in &task.groups {
        for r in &g.runs {
            let steps = r.run.iterations.last().map_or(0, |m| m.global_step);
            let log = if r.run.truncated { "truncated (prefix used)" } else { "complete" };
            let [a, s] = group_attrs(g);
            let mut cells = vec![
                label_cell(g, colours),
                Cell::text(r.run.seed.clone()),
                Cell::num(Some(r.returns.len() as f64), 0),
                Cell::num(Some(steps as f64), 0),
                Cell::num(r.final_return, d),
                Cell::num(r.final_eval_return, d),
            ];
            if goal {
                cells.extend([Cell::num(r.final_success, RATIO_DECIMALS), Cell::num(r.final_eval_success, RATIO_DECIMALS)]);
            }
            cells.push(Cell::text(log));
            t.push(&[a, s, ("seed", r.run.seed.as_str())], cells);
        }
    }
    t
}

/// P(X > Y) for every pair of groups on one task, with bootstrap CIs.
pub fn poi_table(task: &TaskRuns, colours: &ColourMap, opt: &StatsOptions) -> Option<Table> {
    let pct = (opt.bootstrap.confidence * 100.0).round();
    let title = format!("P(X > Y) [{pct:.0} % CI]");
    let mut t = Table::new(
        "poi",
        Some(&task.task),
        format!("{}: probability of improvement", task.task),
        &[("x", "X"), ("y", "Y"), ("poi", &title), ("runs", "runs X / Y")],
    );
    for (x, y) in ordered_pairs(task.groups.len()) {
        let (gx, gy) = (&task.groups[x], &task.groups[y]);
        let (sx, sy) = (gx.final_scores(), gy.final_scores());
        if sx.is_empty() || sy.is_empty() {
            continue;
        }
        let e = opt.bootstrap.probability_of_improvement(
            &format!("poi/{}/{}/{}", task.task, gx.label, gy.label),
            std::slice::from_ref(&sx),
            std::slice::from_ref(&sy),
        );
        t.push(
            &[("x", &gx.label), ("y", &gy.label)],
            vec![
                label_cell(gx, colours),
                label_cell(gy, colours),
                Cell::estimate(e.point, e.lo, e.hi, RATIO_DECIMALS),
                Cell::text(format!("{} / {}", sx.len(), sy.len())),
            ],
        );
    }
    t.note = "P(X > Y): the probability that a run of X has a higher final return than a run of Y (Mann–Whitney U / (n·m), ties ½); runs of X and Y resampled independently".into();
    (!t.rows.is_empty()).then_some(t)
}

/// The aggregate table: per label, the IQM (and mean) of the normalised scores pooled over tasks,
/// with stratified bootstrap CIs (runs resampled within each task).
pub fn aggregate_table(n: &Normalised, colours: &ColourMap, opt: &StatsOptions) -> Option<Table> {
    let pct = (opt.bootstrap.confidence * 100.0).round();
    let (iqm_t, mean_t) = (format!("IQM [{pct:.0} % CI]"), format!("mean [{pct:.0} % CI]"));
    let mut t = Table::new(
        "aggregate",
        None,
        format!("Across tasks: final return / {}'s IQM on the same task", opt.baseline),
        &[("algo", "algorithm"), ("tasks", "tasks"), ("runs", "runs"), ("iqm", &iqm_t), ("mean", &mean_t)],
    );
    for (label, tasks) in &n.labels {
        let used: Vec<Vec<f64>> = tasks.iter().filter(|s| !s.is_empty()).cloned().collect();
        if used.is_empty() {
            continue;
        }
        let iqm = opt.bootstrap.stratified(&format!("aggregate-iqm/{label}"), &used, aggregate_iqm);
        let mean_e = opt.bootstrap.stratified(&format!("aggregate-mean/{label}"), &used, |t| mean(&t.concat()));
        let runs: usize = used.iter().map(Vec::len).sum();
        t.push(
            &[("label", label)],
            vec![
                Cell::label(label.clone(), colours.css(label)),
                Cell::num(Some(used.len() as f64), 0),
                Cell::num(Some(runs as f64), 0),
                Cell::estimate(iqm.point, iqm.lo, iqm.hi, RATIO_DECIMALS),
                Cell::estimate(mean_e.point, mean_e.lo, mean_e.hi, RATIO_DECIMALS),
            ],
        );
    }
    t.note = format!("Each run's final return divided by the IQM of {}'s final returns on the same task; IQM and mean over all runs of all tasks used ({}); stratified bootstrap, runs resampled within each task.", opt.baseline, n.tasks.join(", "));
    (!t.rows.is_empty()).then_some(t)
}

/// P(X > Y) averaged over the tasks both labels ran, for every pair, with CIs.
pub fn aggregate_poi_table(tasks: &[TaskRuns], labels: &[String], colours: &ColourMap, opt: &StatsOptions) -> Option<Table> {
    let pct = (opt.bootstrap.confidence * 100.0).round();
    let title = format!("average P(X > Y) [{pct:.0} % CI]");
    let mut t = Table::new(
        "aggregate-poi",
        None,
        "Across tasks: probability of improvement (mean over tasks)".into(),
        &[("x", "X"), ("y", "Y"), ("poi", &title), ("tasks", "tasks")],
    );
    for (x, y) in ordered_pairs(labels.len()) {
        let (lx, ly) = (&labels[x], &labels[y]);
        let (mut xs, mut ys) = (Vec::new(), Vec::new());
        for task in tasks {
            let find = |l: &str| task.groups.iter().find(|g| g.label == l).map(Group::final_scores).filter(|s| !s.is_empty());
            if let (Some(a), Some(b)) = (find(lx), find(ly)) {
                xs.push(a);
                ys.push(b);
            }
        }
        if xs.is_empty() {
            continue;
        }
        let e = opt.bootstrap.probability_of_improvement(&format!("aggregate-poi/{lx}/{ly}"), &xs, &ys);
        t.push(
            &[("x", lx), ("y", ly)],
            vec![
                Cell::label(lx.clone(), colours.css(lx)),
                Cell::label(ly.clone(), colours.css(ly)),
                Cell::estimate(e.point, e.lo, e.hi, RATIO_DECIMALS),
                Cell::num(Some(xs.len() as f64), 0),
            ],
        );
    }
    t.note =
        "Mean over the tasks both ran of P(X > Y) on the task's final returns; runs resampled within each task, X and Y independently."
            .into();
    (!t.rows.is_empty()).then_some(t)
}

/// The adaptation table of a transfer task.
pub fn adaptation_table(task: &TaskRuns, colours: &ColourMap, opt: &StatsOptions) -> Option<Table> {
    let d = return_decimals(task);
    let n = opt.adapt_window;
    let mut t = Table::new(
        "adaptation",
        Some(&task.task),
        format!("{}: adaptation to the task switch (N = {n} iterations)", task.task),
        &[
            ("algo", "algorithm"),
            ("runs", "runs"),
            (PRE_SWITCH, "mean return, N before"),
            (POST_SWITCH, "mean return, N after"),
            (RECOVERY, "iterations to 90 % (median)"),
            ("recovered", "recovered"),
            ("per_seed", "per seed: before → after, recovery"),
        ],
    );
    for g in &task.groups {
        let a: Vec<(&str, Adaptation)> = g.runs.iter().filter_map(|r| run_adaptation(r, n).map(|a| (r.run.seed.as_str(), a))).collect();
        if a.is_empty() {
            continue;
        }
        let pre: Vec<f64> = a.iter().filter_map(|x| x.1.pre).collect();
        let post: Vec<f64> = a.iter().filter_map(|x| x.1.post).collect();
        // Unrecovered runs count as +∞ in the median (censored at the end of the run); runs with
        // nothing to recover (before-level 0) are left out of the median and the count.
        let rec: Vec<f64> =
            a.iter().filter(|x| !x.1.nothing_to_recover()).map(|x| x.1.recovery.map_or(f64::INFINITY, |k| k as f64)).collect();
        let recovered = rec.iter().filter(|v| v.is_finite()).count();
        let vacuous = a.len() - rec.len();
        let med = median(&rec);
        let fmt = |v: Option<f64>| fmt_num(v, d);
        let recovery_text = |x: &Adaptation| match x.recovery {
            Some(k) => k.to_string(),
            None if x.nothing_to_recover() => "nothing to recover".to_string(),
            None => "—".to_string(),
        };
        let per_seed =
            a.iter().map(|(s, x)| format!("s{s}: {} → {}, {}", fmt(x.pre), fmt(x.post), recovery_text(x))).collect::<Vec<_>>().join("; ");
        let med_cell = if rec.is_empty() {
            Cell::text("—".to_string())
        } else if med.is_finite() {
            Cell::num(Some(med), 1)
        } else {
            Cell::text(format!("not recovered (> {} logged)", a.iter().map(|x| x.1.after).min().unwrap_or(0)))
        };
        let count = if vacuous > 0 {
            format!("{recovered} of {} ({vacuous} with nothing to recover)", rec.len())
        } else {
            format!("{recovered} of {}", rec.len())
        };
        t.push(
            &group_attrs(g),
            vec![
                label_cell(g, colours),
                Cell::num(Some(a.len() as f64), 0),
                Cell::num((!pre.is_empty()).then(|| mean(&pre)), d),
                Cell::num((!post.is_empty()).then(|| mean(&post)), d),
                med_cell,
                Cell::text(count),
                Cell::text(per_seed),
            ],
        );
    }
    t.note = format!("Before: mean return over the {n} iterations before the switch; after: over the {n} iterations from the switch on (episode-weighted, mean over seeds). Recovery: iterations from the switch until the mean over {n} iterations is back at 90 % of the run's before-level (before − 0.1·|before|); the median counts unrecovered runs as longer than any; a run whose before-level is 0 (nothing learned before the switch) has nothing to recover and is left out of both.");
    (!t.rows.is_empty()).then_some(t)
}

/// TMaze: where the options terminate (issue 18 §1; thesis Fig. 4.13): per option learner, phase
/// (before and after the switch) and region, the region's share of the termination decisions in
/// the recorded paths, the termination rate inside and outside, and the enrichment (rate inside /
/// rate outside; `crate::results::localisation`) as an IQM over runs with a 95 % bootstrap CI.
/// `None` for other tasks and when no run has paths.
pub fn localisation_table(task: &TaskRuns, colours: &ColourMap, opt: &StatsOptions) -> Option<Table> {
    use crate::envs::tmaze::{TMazeRegion, TMAZE_NAME};
    use crate::results::localisation::{phase, RegionCounts};
    if task.task != TMAZE_NAME {
        return None;
    }
    let mut t = Table::new(
        "localisation",
        Some(&task.task),
        format!("{}: where the options terminate", task.task),
        &[
            ("algo", "algorithm"),
            ("phase", "phase"),
            ("region", "region"),
            ("runs", "runs"),
            ("share", "share of decisions"),
            ("rate_in", "termination rate inside"),
            ("rate_out", "outside"),
            ("enrichment", "enrichment IQM [95 % CI]"),
            ("per_seed", "per seed"),
        ],
    );
    for g in task.groups.iter().filter(|g| g.uses_options()) {
        for (after, phase_name) in [(false, "before the switch"), (true, "after the switch")] {
            for region in TMazeRegion::ALL {
                let counts: Vec<(&str, RegionCounts)> = g
                    .runs
                    .iter()
                    .map(|r| (r.run.seed.as_str(), RegionCounts::of(phase(&r.trajectories, after), |x, y| TMazeRegion::of(x, y) == region)))
                    .filter(|(_, c)| c.decisions_in + c.decisions_out > 0)
                    .collect();
                if counts.is_empty() {
                    continue;
                }
                let key = format!("localisation/{}/{}/{phase_name}/{}", task.task, g.label, region.name());
                let mut row = vec![label_cell(g, colours), Cell::text(phase_name), Cell::text(region.name())];
                row.extend(region_cells(&counts, opt, &key));
                t.push(&group_attrs(g), row);
            }
        }
    }
    t.note = "From the recorded episode paths (a compact record keeps the last 10 before and after the switch): every step but an episode's last is a termination decision at the state it reaches. Stem: the vertical hallway below the bar (|x| ≤ 0.1, y < 0.2); junction: |x| ≤ 0.1, y ≥ 0.2; arms: |x| > 0.1. Enrichment = termination rate inside the region / rate outside: 1 when terminations are spread evenly over the visited states, above 1 when they concentrate in the region; share and rates are means over runs.".into();
    (!t.rows.is_empty()).then_some(t)
}

/// What the options do (issue 18 §1; thesis Fig. 4.14): per option learner, over each run's
/// last 10 % of iterations (`crate::results::options`), the most-used option's share of the
/// steps, how differently the two most-used options act (IQM over runs with a 95 % bootstrap CI),
/// the option durations, and on discrete tasks each of the two options' share of turn actions.
/// `None` when no run logged the per-option action statistics.
pub fn options_table(task: &TaskRuns, colours: &ColourMap, opt: &StatsOptions) -> Option<Table> {
    use crate::results::options::OptionProfile;
    let profiles: Vec<(&Group, Vec<(&str, OptionProfile)>)> = task
        .groups
        .iter()
        .filter(|g| g.uses_options())
        .map(|g| (g, g.runs.iter().filter_map(|r| Some((r.run.seed.as_str(), OptionProfile::of(&r.run.iterations)?))).collect::<Vec<_>>()))
        .filter(|(_, p)| !p.is_empty())
        .collect();
    let discrete = profiles.iter().any(|(_, p)| p.iter().any(|(_, p)| p.discrete));
    let mut columns = vec![
        ("algo", "algorithm"),
        ("runs", "runs"),
        ("top_share", "most-used option's share"),
        ("specialisation", if discrete { "action TV distance IQM [95 % CI]" } else { "largest |Δμ|/σ IQM [95 % CI]" }),
        ("duration_median", "median duration"),
        ("duration_p90", "90 % duration"),
    ];
    if discrete {
        columns.extend([("turns_high", "turn share, more-turning option"), ("turns_low", "less-turning option")]);
    }
    columns.push(("per_seed", "per seed"));
    let mut t = Table::new("options", Some(&task.task), format!("{}: what the options do", task.task), &columns);
    for (g, runs) in &profiles {
        let avg = |f: &dyn Fn(&OptionProfile) -> Option<f64>| {
            let v: Vec<f64> = runs.iter().filter_map(|(_, p)| f(p)).filter(|x| x.is_finite()).collect();
            (!v.is_empty()).then(|| mean(&v))
        };
        let values: Vec<f64> = runs.iter().filter_map(|(_, p)| p.specialisation()).filter(|x| x.is_finite()).collect();
        let specialisation = if values.is_empty() {
            Cell::text("—")
        } else {
            let e = opt.bootstrap.iqm(&format!("options/{}/{}", task.task, g.label), &values);
            Cell::estimate(e.point, e.lo, e.hi, 2)
        };
        let mut row = vec![
            label_cell(g, colours),
            Cell::num(Some(runs.len() as f64), 0),
            Cell::num(avg(&|p| p.step_share.iter().copied().max_by(f64::total_cmp)), 2),
            specialisation,
            Cell::num(avg(&|p| p.duration_median), 1),
            Cell::num(avg(&|p| p.duration_p90), 1),
        ];
        if discrete {
            row.push(Cell::num(avg(&|p| p.turn_shares_of_top_two().map(|t| t.0)), 2));
            row.push(Cell::num(avg(&|p| p.turn_shares_of_top_two().map(|t| t.1)), 2));
        }
        row.push(Cell::text(runs.iter().map(|(s, p)| format!("s{s}: {}", fmt_num(p.specialisation(), 2))).collect::<Vec<_>>().join("; ")));
        t.push(&group_attrs(g), row);
    }
    t.note = format!(
        "Over each run's last {:.0} % of iterations, weighted by each option's steps (`src/results/options.rs`). Specialisation compares the two most-used options: {}. Durations: option segment lengths (to a termination or an episode's end), the iterations' median and 90 % quantile averaged.{}",
        crate::results::options::LAST_SHARE * 100.0,
        if discrete { "the total variation distance of their action distributions (0: they act alike, 1: no action in common)" } else { "the largest standardised difference of their mean actions over the actuators, |μ_a − μ_b| / √((σ_a² + σ_b²)/2) (0: alike)" },
        if discrete { " Turn share: the share of turn-left and turn-right among an option's steps (thesis Fig. 4.14: one option scans, the other approaches)." } else { "" }
    );
    (!t.rows.is_empty()).then_some(t)
}

/// Tasks with a floor: where the options terminate, in the air or on the ground (issue 18 §1;
/// thesis Fig. 4.15): per option learner, over each run's last half of iterations
/// (`RegionCounts::airborne`), the share of decisions in the air, the termination rates in the
/// air and on the ground, and the enrichment (IQM over runs, 95 % bootstrap CI). `None` when no
/// run logged `airborne_counts`.
pub fn airborne_table(task: &TaskRuns, colours: &ColourMap, opt: &StatsOptions) -> Option<Table> {
    use crate::results::localisation::RegionCounts;
    let mut t = Table::new(
        "airborne",
        Some(&task.task),
        format!("{}: terminations in the air and on the ground", task.task),
        &[
            ("algo", "algorithm"),
            ("runs", "runs"),
            ("share", "share of decisions in the air"),
            ("rate_in", "termination rate in the air"),
            ("rate_out", "on the ground"),
            ("enrichment", "enrichment IQM [95 % CI]"),
            ("per_seed", "per seed"),
        ],
    );
    for g in task.groups.iter().filter(|g| g.uses_options()) {
        let counts: Vec<(&str, RegionCounts)> =
            g.runs.iter().filter_map(|r| Some((r.run.seed.as_str(), RegionCounts::airborne(&r.run.iterations)?))).collect();
        if counts.is_empty() {
            continue;
        }
        let mut row = vec![label_cell(g, colours)];
        row.extend(region_cells(&counts, opt, &format!("airborne/{}/{}", task.task, g.label)));
        t.push(&group_attrs(g), row);
    }
    t.note = "Counted by the learner at every termination decision of the last half of each run's iterations (`airborne_counts`): in the air = no geom touches the floor (the contacts of the step's last physics substep). Enrichment = termination rate in the air / rate on the ground: 1 when terminations ignore contact, above 1 when they concentrate in the air; the share in the air is the base rate.".into();
    (!t.rows.is_empty()).then_some(t)
}

/// The cells of a region's row over a group's runs (seed, counts): runs, the region's share of
/// the decisions, the termination rates inside and outside (means over runs), the enrichment
/// (IQM over runs with a 95 % bootstrap CI, its resampling stream named by `key`), per seed.
fn region_cells(counts: &[(&str, crate::results::localisation::RegionCounts)], opt: &StatsOptions, key: &str) -> Vec<Cell> {
    use crate::results::localisation::RegionCounts;
    let avg = |f: fn(&RegionCounts) -> Option<f64>| {
        let v: Vec<f64> = counts.iter().filter_map(|(_, c)| f(c)).collect();
        (!v.is_empty()).then(|| mean(&v))
    };
    let values: Vec<f64> = counts.iter().filter_map(|(_, c)| c.enrichment()).collect();
    let enrichment = if values.is_empty() {
        Cell::text("—")
    } else {
        let e = opt.bootstrap.iqm(key, &values);
        Cell::estimate(e.point, e.lo, e.hi, 2)
    };
    let per_seed = counts.iter().map(|(s, c)| format!("s{s}: {}", fmt_num(c.enrichment(), 2))).collect::<Vec<_>>().join("; ");
    vec![
        Cell::num(Some(counts.len() as f64), 0),
        Cell::num(avg(RegionCounts::base_rate), 2),
        Cell::num(avg(RegionCounts::rate_in), 3),
        Cell::num(avg(RegionCounts::rate_out), 3),
        enrichment,
        Cell::text(per_seed),
    ]
}
