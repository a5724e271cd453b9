//! Verdicts: every check of every claim judged on the runs of its experiment, task by task, with
//! the numbers it rests on (../shared/spec/claims.md, "How a claim is judged").
//!
//! Decisions:
//! - Runs: those of the check's experiment (the first listed that has runs of the task; sweep
//!   metadata `experiment`) that cover the cut ([`covers`]); runs still going or
//!   stopped early are counted but not used. A group needs [`MIN_RUNS`] runs with a value, else
//!   the check is "not run" on that task (no complete runs) or "undecided" (too few values).
//! - Groups: a run is in a group when its algorithm is the group's and its sweep settings hold
//!   every setting the group names (`tdeoc[num_options=3]`).
//! - Intervals: the report's bootstrap ([`Bootstrap`]: percentile, stratified, X and Y resampled
//!   independently), each on its own stream named by claim, check and task.
//! - A claim's verdict: contradicted if any of its findings is, else not run if any is, else
//!   undecided if any is, else not measured if any is, else holds.
use super::metric::{run_curve, run_metric};
use super::spec::{Check, CheckKind, Claim, ClaimSet, GroupSel, Metric, SpreadStat};
use crate::fourrooms::record::{expand, is_fourrooms_log};
use crate::fourrooms::recovery::peak_gap as curve_peak_gap;
use crate::results::cut::{covers, cut_run};
use crate::results::runs::RunSeries;
use crate::results::scores::StatsOptions;
use crate::results::stats::{iqm, iqr, normalise, std_sample, Bootstrap, Estimate};
use crate::results::view::RunView;
use rand::seq::SliceRandom;
use std::collections::BTreeMap;

/// Label shuffles of a `peak_gap` check's permutation test (claims.md: at least 1,000).
pub const PERMUTATIONS: usize = 2000;
/// The permutation test's level: the gap is beyond chance when p < this.
pub const PERMUTATION_LEVEL: f64 = 0.05;

/// Runs a group needs (with a value of the metric) before a check is judged.
pub const MIN_RUNS: usize = 3;

/// The verdict of a check on one task, or of a claim.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Verdict {
    /// The interval lies on the claimed side.
    Holds,
    /// The interval lies on the other side.
    Contradicted,
    /// The interval straddles the claimed boundary (or too few runs have a value).
    Undecided,
    /// The runs are missing or incomplete at the cut.
    NotRun,
    /// The harness does not compute the statistic yet.
    NotMeasured,
}

impl Verdict {
    /// The verdict's words, as the report and `claims.csv` write it.
    pub fn as_str(self) -> &'static str {
        match self {
            Verdict::Holds => "holds",
            Verdict::Contradicted => "contradicted",
            Verdict::Undecided => "undecided",
            Verdict::NotRun => "not run",
            Verdict::NotMeasured => "not measured",
        }
    }

    /// The verdict of several findings (see the module docs).
    pub fn combine(verdicts: impl IntoIterator<Item = Verdict>) -> Verdict {
        let v: Vec<Verdict> = verdicts.into_iter().collect();
        [Verdict::Contradicted, Verdict::NotRun, Verdict::Undecided, Verdict::NotMeasured]
            .into_iter()
            .find(|k| v.contains(k))
            .unwrap_or(Verdict::Holds)
    }
}

/// The runs of one group that a finding used.
#[derive(Debug, Clone, PartialEq)]
pub struct GroupRuns {
    /// The group as written in the claim.
    pub label: String,
    /// Seeds of the runs used, in seed order.
    pub seeds: Vec<String>,
    /// Runs of the group in the experiment, used or not (still running, or stopped before the cut).
    pub total: usize,
}

/// One check judged on one task (or, for `aggregate`, on all of its tasks).
#[derive(Debug, Clone, PartialEq)]
pub struct Finding {
    /// Number of the check in its claim, from 1.
    pub check: usize,
    /// The task, or the tasks joined with `+` for `aggregate`.
    pub task: String,
    /// The verdict.
    pub verdict: Verdict,
    /// What is estimated, e.g. `P(tdeoc > oc)`, `IQM(tdeoc) − IQM(oc) ≥ 1000`.
    pub statistic: String,
    /// The estimate with its interval (none when not run or not measured).
    pub estimate: Option<Estimate>,
    /// The numbers behind it in words (group IQMs, why it was not run).
    pub detail: String,
    /// The runs used, per group.
    pub groups: Vec<GroupRuns>,
    /// The experiment the runs came from.
    pub experiment: String,
    /// The metric.
    pub metric: Metric,
    /// The cut (global step), if any.
    pub at_step: Option<u64>,
    /// The largest global step of the runs used (the budget they rest on).
    pub budget: u64,
    /// For runs counted in episodes (four-rooms), the episodes of the longest run used; else 0.
    pub budget_episodes: u64,
}

/// A claim with its verdict and findings.
#[derive(Debug, Clone, PartialEq)]
pub struct ClaimVerdict {
    /// The claim.
    pub claim: Claim,
    /// Its verdict.
    pub verdict: Verdict,
    /// Every check on every task.
    pub findings: Vec<Finding>,
}

/// Whether `run` belongs to the group `sel`.
fn in_group(run: &RunSeries, sel: &GroupSel) -> bool {
    if run.algo != sel.algo {
        return false;
    }
    if sel.settings.is_empty() {
        return true;
    }
    let Ok(serde_json::Value::Object(o)) = serde_json::from_str::<serde_json::Value>(&run.overrides) else { return false };
    sel.settings.iter().all(|(k, v)| {
        o.get(k).is_some_and(|have| match have {
            serde_json::Value::String(s) => s == v,
            other => {
                let text = other.to_string();
                text == *v || other.as_f64().zip(v.parse::<f64>().ok()).is_some_and(|(a, b)| a == b)
            }
        })
    })
}

/// The values of a group's runs on one task, with what they rest on.
#[derive(Debug, Clone)]
struct Sample {
    values: Vec<f64>,
    /// Per run with a value, its curve (metrics with one, [`Metric::has_curve`]).
    curves: Vec<Vec<f64>>,
    runs: GroupRuns,
    budget: u64,
    /// Episodes of the longest run used, for runs that count episodes rather than steps
    /// (four-rooms); 0 otherwise.
    budget_episodes: u64,
    complete: usize,
}

/// Everything a check needs from the runs of one experiment and task.
struct Pool<'a> {
    runs: Vec<&'a RunSeries>,
    experiment: String,
}

impl<'a> Pool<'a> {
    /// The runs of the first of `experiments` that has runs of `task`.
    fn find(all: &[&'a RunSeries], experiments: &[String], task: &str) -> Option<Pool<'a>> {
        experiments.iter().find_map(|e| {
            let runs: Vec<&RunSeries> =
                all.iter().copied().filter(|r| r.experiment.as_deref() == Some(e.as_str()) && r.task == task).collect();
            (!runs.is_empty()).then(|| Pool { runs, experiment: e.clone() })
        })
    }

    /// The metric's values of a group's runs that cover the cut, read up to it.
    fn sample(&self, sel: &GroupSel, metric: Metric, at_step: Option<u64>, opt: &StatsOptions) -> Sample {
        let members: Vec<&RunSeries> = self.runs.iter().copied().filter(|r| in_group(r, sel)).collect();
        let mut complete: Vec<RunSeries> =
            members.iter().filter(|r| covers(r, at_step)).map(|r| at_step.map_or_else(|| (*r).clone(), |n| cut_run(r, n))).collect();
        complete.sort_by_key(|r| (r.seed.parse::<u64>().unwrap_or(u64::MAX), r.seed.clone()));
        let mut warnings = Vec::new();
        let (mut values, mut curves, mut seeds, mut budget, mut budget_episodes) = (Vec::new(), Vec::new(), Vec::new(), 0, 0);
        for run in &complete {
            let view = RunView::new(run, &mut warnings);
            let curve = if metric.has_curve() { run_curve(&view, metric) } else { Some(Vec::new()) };
            if let (Some(v), Some(c)) = (run_metric(&view, metric, opt.adapt_window).filter(|v| !v.is_nan()), curve) {
                values.push(v);
                curves.push(c);
                seeds.push(run.seed.clone());
                budget = budget.max(run.iterations.last().map_or(0, |m| m.global_step));
                if run.iterations.is_empty() {
                    budget_episodes = budget_episodes.max(run.episodes.len() as u64);
                }
            }
        }
        Sample {
            values,
            curves,
            runs: GroupRuns { label: sel.label(), seeds, total: members.len() },
            budget,
            budget_episodes,
            complete: complete.len(),
        }
    }
}

/// A number for the page: rounded to what matters at its size.
fn num(v: f64) -> String {
    if v.is_infinite() {
        return if v > 0.0 { "∞".into() } else { "−∞".into() };
    }
    let a = v.abs();
    if a >= 100.0 {
        format!("{v:.0}")
    } else if a >= 10.0 {
        format!("{v:.1}")
    } else {
        format!("{v:.2}")
    }
}

/// Runs listed one by one in a finding's detail, at most; more are summarised.
pub const LISTED_RUNS: usize = 12;

/// `per run: 1.2, 3.4` for a few runs, else `per run: median 1.2, range [0.9, 3.4] over 300 runs`.
fn per_run_text(values: &[f64]) -> String {
    if values.len() <= LISTED_RUNS {
        return format!("per run: {}", values.iter().map(|v| num(*v)).collect::<Vec<_>>().join(", "));
    }
    let lo = values.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    format!("per run: median {}, range [{}, {}] over {} runs", num(crate::results::stats::median(values)), num(lo), num(hi), values.len())
}

/// `point [lo, hi]`.
pub fn estimate_text(e: &Estimate) -> String {
    format!("{} [{}, {}]", num(e.point), num(e.lo), num(e.hi))
}

/// Verdict of an interval against a boundary: holds when all of it is on the claimed side.
fn side(e: &Estimate, holds: impl Fn(f64) -> bool, against: impl Fn(f64) -> bool) -> Verdict {
    if e.lo.is_nan() || e.hi.is_nan() {
        Verdict::Undecided
    } else if holds(e.lo) && holds(e.hi) {
        Verdict::Holds
    } else if against(e.lo) && against(e.hi) {
        Verdict::Contradicted
    } else {
        Verdict::Undecided
    }
}

/// A finding before its verdict: the samples it rests on.
struct Judged {
    verdict: Verdict,
    statistic: String,
    estimate: Option<Estimate>,
    detail: String,
}

/// Why samples cannot be judged, if they cannot: "not run" or "undecided" (too few values).
fn lacking(samples: &[&Sample], experiment: &str, task: &str, at_step: Option<u64>) -> Option<(Verdict, String)> {
    let cut = at_step.map_or(String::new(), |n| format!(" at step {n}"));
    for s in samples {
        if s.complete < MIN_RUNS {
            let what = if s.runs.total == 0 {
                format!("no {} runs", s.runs.label)
            } else {
                format!("{} of {} {} runs complete{cut}", s.complete, s.runs.total, s.runs.label)
            };
            return Some((Verdict::NotRun, format!("{what} on {task} in {experiment}; needs {MIN_RUNS}")));
        }
        if s.values.len() < MIN_RUNS {
            return Some((Verdict::Undecided, format!("only {} of {} {} runs have a value", s.values.len(), s.complete, s.runs.label)));
        }
    }
    None
}

/// P(X > Y) with its verdict (`claimed` > 0.5 side).
fn greater(b: &Bootstrap, key: &str, x: &Sample, y: &Sample, sign: &str) -> Judged {
    let e = b.probability_of_improvement(key, std::slice::from_ref(&x.values), std::slice::from_ref(&y.values));
    Judged {
        verdict: side(&e, |v| v > 0.5, |v| v < 0.5),
        statistic: format!("P({} {sign} {})", x.runs.label, y.runs.label),
        estimate: Some(e),
        detail: format!("IQM {} {} vs {} {}", x.runs.label, num(iqm(&x.values)), y.runs.label, num(iqm(&y.values))),
    }
}

/// The peak gap of two groups' curves with its bootstrap interval (runs resampled,
/// [`Bootstrap::two_sample_indices`]) and its permutation p-value: the share of [`PERMUTATIONS`] label shuffles
/// (plus the observed labelling) whose peak is at least the observed one.
fn peak_gap(b: &Bootstrap, key: &str, x: &Sample, y: &Sample, at_least: f64) -> Judged {
    let curves: Vec<&[f64]> = x.curves.iter().chain(&y.curves).map(Vec::as_slice).collect();
    let (nx, ny) = (x.curves.len(), y.curves.len());
    let peak_of = |xi: &[usize], yi: &[usize]| curve_peak_gap(xi.iter().map(|&i| curves[i]), yi.iter().map(|&i| curves[i])).1;
    let (episode, gap) = curve_peak_gap(x.curves.iter().map(Vec::as_slice), y.curves.iter().map(Vec::as_slice));
    let e = b.two_sample_indices(key, gap, nx, ny, peak_of);
    let mut rng = b.rng(&format!("{key}/permutation"));
    let mut labels: Vec<usize> = (0..nx + ny).collect();
    let mut as_large = 0usize;
    for _ in 0..PERMUTATIONS {
        labels.shuffle(&mut rng);
        if peak_of(&labels[..nx], &labels[nx..]) >= e.point {
            as_large += 1;
        }
    }
    let p = (as_large + 1) as f64 / (PERMUTATIONS + 1) as f64;
    let verdict = if e.hi < at_least {
        Verdict::Contradicted
    } else if e.lo >= at_least && p < PERMUTATION_LEVEL {
        Verdict::Holds
    } else {
        Verdict::Undecided
    };
    let len = x.curves.first().map_or(0, Vec::len);
    Judged {
        verdict,
        statistic: format!(
            "peak over {len} episodes of mean({}) − mean({}) ≥ {}, permutation p < {PERMUTATION_LEVEL}",
            x.runs.label,
            y.runs.label,
            num(at_least)
        ),
        estimate: Some(e),
        detail: format!(
            "peak at episode {} of {len}; permutation p = {p:.4} ({PERMUTATIONS} label shuffles); mean steps over the 100 episodes from the move: {} {} vs {} {}",
            episode + 1,
            x.runs.label,
            num(crate::results::stats::mean(&x.values)),
            y.runs.label,
            num(crate::results::stats::mean(&y.values))
        ),
    }
}

/// Judges one check on one task's samples.
fn judge_pair(kind: &CheckKind, b: &Bootstrap, key: &str, s: &BTreeMap<String, Sample>) -> Judged {
    let g = |sel: &GroupSel| &s[&sel.label()];
    match kind {
        CheckKind::Greater { x, y } => greater(b, key, g(x), g(y), ">"),
        CheckKind::Less { x, y } => {
            let j = greater(b, key, g(y), g(x), ">");
            Judged { statistic: format!("P({} < {})", x.label(), y.label()), ..j }
        }
        CheckKind::Gap { x, y, at_least } => {
            let (sx, sy) = (g(x), g(y));
            let e = b.two_sample(key, std::slice::from_ref(&sx.values), std::slice::from_ref(&sy.values), |a, c| iqm(&a[0]) - iqm(&c[0]));
            Judged {
                verdict: side(&e, |v| v >= *at_least, |v| v < *at_least),
                statistic: format!("IQM({}) − IQM({}) ≥ {}", x.label(), y.label(), num(*at_least)),
                estimate: Some(e),
                detail: format!("IQM {} {} vs {} {}", x.label(), num(iqm(&sx.values)), y.label(), num(iqm(&sy.values))),
            }
        }
        CheckKind::AtLeast { group, value } | CheckKind::AtMost { group, value } => {
            let at_least = matches!(kind, CheckKind::AtLeast { .. });
            let e = b.iqm(key, &g(group).values);
            let verdict = if at_least { side(&e, |v| v >= *value, |v| v < *value) } else { side(&e, |v| v <= *value, |v| v > *value) };
            Judged {
                verdict,
                statistic: format!("IQM({}) {} {}", group.label(), if at_least { "≥" } else { "≤" }, num(*value)),
                estimate: Some(e),
                detail: per_run_text(&g(group).values),
            }
        }
        CheckKind::Spread { x, y, stat } => {
            let f = match stat {
                SpreadStat::Iqr => iqr,
                SpreadStat::Std => std_sample,
            };
            let name = match stat {
                SpreadStat::Iqr => "IQR",
                SpreadStat::Std => "std",
            };
            let (sx, sy) = (g(x), g(y));
            let e = b.two_sample(key, std::slice::from_ref(&sx.values), std::slice::from_ref(&sy.values), |a, c| f(&a[0]) / f(&c[0]));
            Judged {
                verdict: side(&e, |v| v < 1.0, |v| v > 1.0),
                statistic: format!("{name}({}) / {name}({}) < 1", x.label(), y.label()),
                estimate: Some(e),
                detail: format!("{name} {} {} vs {} {}", x.label(), num(f(&sx.values)), y.label(), num(f(&sy.values))),
            }
        }
        CheckKind::Same(groups) => {
            let mut parts = Vec::new();
            let mut verdict = Verdict::Holds;
            for (i, a) in groups.iter().enumerate() {
                for c in &groups[i + 1..] {
                    let j = greater(b, &format!("{key}/{}/{}", a.label(), c.label()), g(a), g(c), ">");
                    let e = j.estimate.expect("greater always estimates");
                    let differs = e.lo > 0.5 || e.hi < 0.5;
                    if differs {
                        verdict = Verdict::Contradicted;
                    }
                    parts.push(format!("{} {}", j.statistic, estimate_text(&e)));
                }
            }
            Judged {
                verdict,
                statistic: format!("no pair of {} differs", groups.iter().map(GroupSel::label).collect::<Vec<_>>().join(", ")),
                estimate: None,
                detail: parts.join("; "),
            }
        }
        CheckKind::PeakGap { x, y, at_least } => peak_gap(b, key, g(x), g(y), *at_least),
        CheckKind::Ordering(_) | CheckKind::Aggregate { .. } | CheckKind::NotMeasured(_) => unreachable!("judged by judge_check"),
    }
}

/// The groups a check reads.
fn groups_of(kind: &CheckKind) -> Vec<GroupSel> {
    match kind {
        CheckKind::Greater { x, y }
        | CheckKind::Less { x, y }
        | CheckKind::Gap { x, y, .. }
        | CheckKind::Spread { x, y, .. }
        | CheckKind::PeakGap { x, y, .. }
        | CheckKind::Aggregate { x, y } => vec![x.clone(), y.clone()],
        CheckKind::AtLeast { group, .. } | CheckKind::AtMost { group, .. } => vec![group.clone()],
        CheckKind::Ordering(g) | CheckKind::Same(g) => g.clone(),
        CheckKind::NotMeasured(_) => Vec::new(),
    }
}

/// The findings of one check of a claim.
fn judge_check(claim: &Claim, n: usize, check: &Check, runs: &[&RunSeries], opt: &StatsOptions) -> Vec<Finding> {
    let finding = |task: &str, j: Judged, samples: &[&Sample], experiment: &str| Finding {
        check: n,
        task: task.to_string(),
        verdict: j.verdict,
        statistic: j.statistic,
        estimate: j.estimate,
        detail: j.detail,
        groups: samples.iter().map(|s| s.runs.clone()).collect(),
        experiment: experiment.to_string(),
        metric: check.metric,
        at_step: check.at_step,
        budget: samples.iter().map(|s| s.budget).max().unwrap_or(0),
        budget_episodes: samples.iter().map(|s| s.budget_episodes).max().unwrap_or(0),
    };
    let not_run = |task: &str, why: String, experiment: &str| Finding {
        check: n,
        task: task.to_string(),
        verdict: Verdict::NotRun,
        statistic: String::new(),
        estimate: None,
        detail: why,
        groups: Vec::new(),
        experiment: experiment.to_string(),
        metric: check.metric,
        at_step: check.at_step,
        budget: 0,
        budget_episodes: 0,
    };
    if let CheckKind::NotMeasured(reason) = &check.kind {
        return check
            .tasks
            .iter()
            .map(|t| Finding { verdict: Verdict::NotMeasured, detail: reason.clone(), ..not_run(t, String::new(), &check.experiments[0]) })
            .collect();
    }
    let groups = groups_of(&check.kind);
    // Samples per task, from the first experiment that has runs of it.
    let mut per_task: Vec<(String, String, BTreeMap<String, Sample>)> = Vec::new();
    let mut missing = Vec::new();
    for task in &check.tasks {
        match Pool::find(runs, &check.experiments, task) {
            None => missing.push(not_run(task, format!("no runs of {task} in {}", check.experiments.join(" or ")), &check.experiments[0])),
            Some(pool) => {
                let samples = groups.iter().map(|g| (g.label(), pool.sample(g, check.metric, check.at_step, opt))).collect();
                per_task.push((task.clone(), pool.experiment, samples));
            }
        }
    }
    let key = |task: &str| format!("claim/{}/{n}/{task}", claim.id);
    let b = &opt.bootstrap;
    if let CheckKind::Aggregate { x, y } = &check.kind {
        if !missing.is_empty() {
            return missing;
        }
        let names: Vec<String> = per_task.iter().map(|t| t.0.clone()).collect();
        let tasks = names.join("+");
        let experiment = per_task.first().map_or_else(String::new, |t| t.1.clone());
        let baseline = GroupSel { algo: opt.baseline.clone(), settings: BTreeMap::new() };
        let (mut xs, mut ys) = (Vec::new(), Vec::new());
        let mut used: Vec<Sample> = Vec::new();
        for (task, exp, samples) in &per_task {
            let pool = Pool::find(runs, std::slice::from_ref(exp), task).expect("found above");
            let base = pool.sample(&baseline, check.metric, check.at_step, opt);
            let (sx, sy) = (&samples[&x.label()], &samples[&y.label()]);
            if let Some((v, why)) = lacking(&[sx, sy, &base], exp, task, check.at_step) {
                return vec![Finding { verdict: v, detail: why, ..not_run(&tasks, String::new(), exp) }];
            }
            match (normalise(&sx.values, &base.values), normalise(&sy.values, &base.values)) {
                (Some(a), Some(c)) => {
                    xs.push(a);
                    ys.push(c);
                }
                _ => {
                    return vec![Finding {
                        verdict: Verdict::Undecided,
                        detail: format!("{task}: {}'s IQM is not positive, so scores cannot be normalised by it", opt.baseline),
                        ..not_run(&tasks, String::new(), exp)
                    }]
                }
            }
            used.extend([sx.clone(), sy.clone()]);
        }
        let stat = |a: &[Vec<f64>], c: &[Vec<f64>]| iqm(&a.concat()) - iqm(&c.concat());
        let e = b.two_sample(&key(&tasks), &xs, &ys, stat);
        let j = Judged {
            verdict: side(&e, |v| v > 0.0, |v| v < 0.0),
            statistic: format!("IQM of {}-normalised scores, {} − {} > 0", opt.baseline, x.label(), y.label()),
            estimate: Some(e),
            detail: format!(
                "aggregate IQM {} {} vs {} {} over {}",
                x.label(),
                num(iqm(&xs.concat())),
                y.label(),
                num(iqm(&ys.concat())),
                names.join(", ")
            ),
        };
        let refs: Vec<&Sample> = used.iter().collect();
        return vec![finding(&tasks, j, &refs, &experiment)];
    }
    let mut out = missing;
    for (task, experiment, samples) in &per_task {
        let pairs: Vec<(CheckKind, String)> = match &check.kind {
            CheckKind::Ordering(order) => order
                .windows(2)
                .map(|w| {
                    (CheckKind::Greater { x: w[0].clone(), y: w[1].clone() }, format!("{}/{}>{}", key(task), w[0].label(), w[1].label()))
                })
                .collect(),
            other => vec![(other.clone(), key(task))],
        };
        for (kind, k) in pairs {
            let used: Vec<&Sample> = groups_of(&kind).iter().map(|g| &samples[&g.label()]).collect();
            let j = match lacking(&used, experiment, task, check.at_step) {
                Some((verdict, detail)) => Judged { verdict, statistic: String::new(), estimate: None, detail },
                None => judge_pair(&kind, b, &k, samples),
            };
            out.push(finding(task, j, &used, experiment));
        }
    }
    out
}

/// Judges every claim of `set` on `runs` (every run read from a folder, of any experiment; a
/// four-rooms experiment's log counts as its runs, `fourrooms::record::expand`).
pub fn judge_all(set: &ClaimSet, runs: &[RunSeries], opt: &StatsOptions) -> Vec<ClaimVerdict> {
    let expanded: Vec<RunSeries> = runs.iter().filter(|r| is_fourrooms_log(r)).flat_map(expand).collect();
    let runs: Vec<&RunSeries> = runs.iter().filter(|r| !is_fourrooms_log(r)).chain(&expanded).collect();
    let runs = runs.as_slice();
    set.claims
        .iter()
        .map(|claim| {
            let findings: Vec<Finding> =
                claim.checks.iter().enumerate().flat_map(|(i, c)| judge_check(claim, i + 1, c, runs, opt)).collect();
            ClaimVerdict { verdict: Verdict::combine(findings.iter().map(|f| f.verdict)), claim: claim.clone(), findings }
        })
        .collect()
}
