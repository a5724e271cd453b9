//! Assembles the page and `summary.md` from the analysis and the figures, section by section.

use std::path::{Path, PathBuf};

use super::analysis::{
    adaptation_table, aggregate_poi_table, aggregate_table, per_run_table, poi_table, return_decimals, score_table, RATIO_DECIMALS,
};
use super::error::ReportError;
use super::figures::{
    beta_figure, eval_curves, learning_iqm, learning_mean, option_activity_figure, success_curves, termination_figure, trajectory_figure,
};
use super::html::{details, key_values, Page, RenderedFigure};
use super::tables::{escape, Table};
use super::ReportOptions;
use crate::claims::ClaimVerdict;
use crate::plot::band::{BandCurve, BandFigure, Panel};
use crate::plot::colours::ColourMap;
use crate::plot::interval::{IntervalFigure, IntervalRow};
use crate::plot::render::{render_files, safe_name, Figure};
use crate::results::group::{label_order, Group, SetAside, TaskRuns};
use crate::results::scores::{normalised_all, score_rows, ScoreRow};
use crate::results::view::RunView;

/// What [`build`] made.
#[derive(Debug, Clone, Default)]
pub struct Built {
    /// The page.
    pub html: String,
    /// The tables as Markdown.
    pub markdown: String,
    /// The rows of `scores.csv`.
    pub scores: Vec<ScoreRow>,
    /// Figure files written.
    pub figure_files: Vec<PathBuf>,
}

/// The page, the Markdown twin of its tables, and the figure files, as they are built.
struct Builder<'o> {
    page: Page,
    md: String,
    files: Vec<PathBuf>,
    fig_dir: &'o Path,
}

impl Builder<'_> {
    /// Renders `fig` to `figures/<stem>.png|svg` and returns it for inlining.
    fn render(&mut self, fig: &impl Figure, stem: &str, caption: &str) -> Result<RenderedFigure, ReportError> {
        let stem = safe_name(stem);
        let (paths, svg) = render_files(fig, self.fig_dir, &stem)?;
        self.files.extend(paths);
        Ok(RenderedFigure { stem, caption: caption.to_string(), svg })
    }
    /// Renders and adds a figure.
    fn figure(&mut self, fig: &impl Figure, stem: &str, caption: &str) -> Result<(), ReportError> {
        let f = self.render(fig, stem, caption)?;
        self.page.figure(&f);
        Ok(())
    }
    /// Adds a table to the page and to the Markdown.
    fn table(&mut self, t: &Table) {
        self.page.raw(&t.html());
        self.md += &t.markdown();
    }
    /// Adds a heading to both.
    fn section(&mut self, id: &str, title: &str) {
        self.page.section(id, title);
        self.md += &format!("## {title}\n\n");
    }
}

/// The task's section: curves, tables, option figures, and (transfer tasks) adaptation and
/// trajectories; per-run numbers folded away.
fn task_section(b: &mut Builder, task: &TaskRuns, colours: &ColourMap, options: &ReportOptions) -> Result<(), ReportError> {
    let t = &task.task;
    let stats = &options.stats;
    b.section(&format!("task-{}", safe_name(t)), &format!("{t}{}", if task.transfer { " (transfer)" } else { "" }));
    let seeds: usize = task.groups.iter().map(|g| g.runs.len()).sum();
    b.page.paragraph(&format!(
        "{seeds} runs: {}.",
        task.groups.iter().map(|g| format!("{} × {}", g.label, g.runs.len())).collect::<Vec<_>>().join(", ")
    ));
    b.figure(
        &learning_mean(task, colours, options.curves),
        &format!("learning_{t}"),
        &format!("{t}: training return, mean ± 0.5 std over seeds"),
    )?;
    b.figure(
        &learning_iqm(task, colours, options.curves, &stats.bootstrap),
        &format!("learning_iqm_{t}"),
        &format!("{t}: training return, IQM with 95 % bootstrap band"),
    )?;
    if let Some(f) = eval_curves(task, colours) {
        b.figure(&f, &format!("eval_{t}"), &format!("{t}: evaluation return (deterministic policy)"))?;
    }
    if let Some(f) = success_curves(task, colours, options.curves) {
        b.figure(
            &f,
            &format!("success_{t}"),
            &format!("{t}: success rate of the training episodes (goal reached), mean ± 0.5 std over seeds"),
        )?;
    }
    let d = return_decimals(task);
    if let Some(tb) = score_table(
        task,
        "final",
        format!("{t}: final return (mean return of the episodes in the last 10 % of iterations)"),
        |r| r.final_return,
        d,
        colours,
        stats,
    ) {
        b.table(&tb);
    }
    if let Some(tb) = score_table(
        task,
        "eval-final",
        format!("{t}: final evaluation return (deterministic policy, rounds in the last 10 % of iterations)"),
        |r| r.final_eval_return,
        d,
        colours,
        stats,
    ) {
        b.table(&tb);
    }
    if let Some(tb) = score_table(
        task,
        "success",
        format!("{t}: final success rate (training episodes that reached the goal, last 10 % of iterations)"),
        |r| r.final_success,
        RATIO_DECIMALS,
        colours,
        stats,
    ) {
        b.table(&tb);
    }
    if let Some(tb) = score_table(
        task,
        "eval-success",
        format!("{t}: final evaluation success rate (deterministic policy, rounds in the last 10 % of iterations)"),
        |r| r.final_eval_success,
        RATIO_DECIMALS,
        colours,
        stats,
    ) {
        b.table(&tb);
    }
    if let Some(tb) = poi_table(task, colours, stats) {
        b.table(&tb);
    }
    if task.transfer {
        if let Some(tb) = adaptation_table(task, colours, stats) {
            b.table(&tb);
        }
    }
    if let Some(f) = option_activity_figure(task) {
        b.figure(&f, &format!("options_{t}"), &format!("{t}: option activity (Fig. 4.7/4.8 style)"))?;
    }
    if let Some(f) = termination_figure(task, colours) {
        b.figure(&f, &format!("terminations_{t}"), &format!("{t}: termination rate and mean option duration"))?;
    }
    if let Some(tb) = super::analysis::localisation_table(task, colours, stats) {
        b.table(&tb);
    }
    if let Some(tb) = super::analysis::options_table(task, colours, stats) {
        b.table(&tb);
    }
    if let Some(tb) = super::analysis::airborne_table(task, colours, stats) {
        b.table(&tb);
    }
    if let Some(f) = beta_figure(task) {
        b.figure(&f, &format!("beta_{t}"), &format!("{t}: β over training, per seed"))?;
    }
    let mut heading = false;
    for g in &task.groups {
        let mut figs = Vec::new();
        for r in &g.runs {
            if let Some(f) = trajectory_figure(task, g, r) {
                figs.push(b.render(
                    &f,
                    &format!("trajectories_{t}_{}_s{}", g.label, r.run.seed),
                    &format!("{t}: {} seed {}: option trajectories (Fig. 4.13 style)", g.label, r.run.seed),
                )?);
            }
        }
        if figs.is_empty() {
            continue;
        }
        if !heading {
            b.page.heading("Option trajectories");
            heading = true;
        }
        // The first seed at full width; the other seeds folded away (option indices are
        // arbitrary per run, so seeds are never overlaid).
        b.page.figure(&figs[0]);
        if figs.len() > 1 {
            let mut inner = Page::default();
            inner.figure_grid(&figs[1..]);
            b.page.raw(&details(
                &if figs.len() == 2 {
                    format!("{}: the other seed's trajectories", g.label)
                } else {
                    format!("{}: the other {} seeds' trajectories", g.label, figs.len() - 1)
                },
                &inner.body(),
            ));
        }
    }
    let per_run = per_run_table(task, colours);
    b.page.raw(&details(&format!("{t}: every run's numbers ({} runs)", per_run.rows.len()), &per_run.html()));
    b.md += &per_run.markdown();
    Ok(())
}

/// The aggregate section: normalised IQM table and figure, performance profile, average P(X > Y).
fn aggregate_section(b: &mut Builder, tasks: &[TaskRuns], colours: &ColourMap, options: &ReportOptions) -> Result<(), ReportError> {
    let stats = &options.stats;
    b.section("aggregate", "Across tasks");
    let n = normalised_all(tasks, &stats.baseline);
    if !n.excluded.is_empty() {
        b.page.paragraph("Tasks left out of the normalised aggregate:");
        b.page.list(&n.excluded, true);
    }
    if let Some(tb) = aggregate_table(&n, colours, stats) {
        b.table(&tb);
        let rows = tb
            .rows
            .iter()
            .map(|r| {
                let label = r.cells[0].text.clone();
                let c = &r.cells[3];
                IntervalRow {
                    colour: colours.get(&label),
                    label,
                    point: c.value.unwrap_or(f64::NAN),
                    lo: c.lo.unwrap_or(f64::NAN),
                    hi: c.hi.unwrap_or(f64::NAN),
                }
            })
            .collect();
        let fig = IntervalFigure {
            title: format!("Aggregate IQM of final return / {}'s IQM (95 % CI)", stats.baseline),
            x_desc: "normalised score".into(),
            rows,
            reference: Some(1.0),
            x_range: None,
        };
        b.figure(&fig, "aggregate_iqm", "Aggregate IQM of normalised final returns with stratified bootstrap CIs")?;
        let max = n.labels.iter().flat_map(|(_, t)| t.iter().flatten()).copied().filter(|v| v.is_finite()).fold(1.0, f64::max);
        let taus: Vec<f64> = (0..=100).map(|i| max * 1.05 * i as f64 / 100.0).collect();
        let curves = n
            .labels
            .iter()
            .filter(|(_, t)| t.iter().any(|s| !s.is_empty()))
            .map(|(label, t)| {
                let used: Vec<Vec<f64>> = t.iter().filter(|s| !s.is_empty()).cloned().collect();
                let e = stats.bootstrap.performance_profile(&format!("profile/{label}"), &used, &taus);
                BandCurve {
                    label: label.clone(),
                    colour: colours.get(label),
                    x: taus.clone(),
                    centre: e.iter().map(|e| e.point).collect(),
                    lo: e.iter().map(|e| e.lo).collect(),
                    hi: e.iter().map(|e| e.hi).collect(),
                }
            })
            .collect();
        let profile = BandFigure {
            title: "Performance profile: fraction of runs with normalised final return > τ".into(),
            note: format!(
                "score = final return / {}'s IQM on the same task; runs pooled over tasks; band: 95 % stratified bootstrap CI",
                stats.baseline
            ),
            panels: vec![Panel {
                x_desc: "normalised score τ".into(),
                y_desc: "fraction of runs > τ".into(),
                curves,
                y_range: Some((0.0, 1.02)),
                legend_right: true,
                ..Panel::default()
            }],
        };
        b.figure(&profile, "performance_profile", "Performance profile (score distribution) with 95 % CI bands")?;
    } else {
        b.page.paragraph("No task has a usable baseline, so no normalised aggregate.");
    }
    let labels = label_order(tasks);
    if let Some(tb) = aggregate_poi_table(tasks, &labels, colours, stats) {
        b.table(&tb);
        let rows = tb
            .rows
            .iter()
            .map(|r| {
                let c = &r.cells[2];
                IntervalRow {
                    label: format!("P({} > {})", r.cells[0].text, r.cells[1].text),
                    colour: colours.get(&r.cells[0].text),
                    point: c.value.unwrap_or(f64::NAN),
                    lo: c.lo.unwrap_or(f64::NAN),
                    hi: c.hi.unwrap_or(f64::NAN),
                }
            })
            .collect();
        let fig = IntervalFigure {
            title: "Average probability of improvement (95 % CI)".into(),
            x_desc: "P(X > Y)".into(),
            rows,
            reference: Some(0.5),
            x_range: Some((0.0, 1.0)),
        };
        b.figure(&fig, "probability_of_improvement", "Average probability of improvement over tasks")?;
    }
    Ok(())
}

/// Files under `dir` (recursively) whose name satisfies `want`, sorted.
fn find_files(dir: &Path, want: &dyn Fn(&str) -> bool, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else { return };
    let mut paths: Vec<PathBuf> = entries.filter_map(|e| e.ok().map(|e| e.path())).collect();
    paths.sort();
    for p in paths {
        if p.is_dir() {
            find_files(&p, want, out);
        } else if p.file_name().and_then(|n| n.to_str()).is_some_and(want) {
            out.push(p);
        }
    }
}

/// `target` relative to the folder `base` (both made absolute first), e.g. `../fourrooms/x.png`.
pub fn relative_path(target: &Path, base: &Path) -> PathBuf {
    let abs = |p: &Path| std::fs::canonicalize(p).unwrap_or_else(|_| p.to_path_buf());
    let (t, b) = (abs(target), abs(base));
    let (tc, bc): (Vec<_>, Vec<_>) = (t.components().collect(), b.components().collect());
    let common = tc.iter().zip(&bc).take_while(|(a, b)| a == b).count();
    let mut rel = PathBuf::new();
    for _ in common..bc.len() {
        rel.push("..");
    }
    for c in &tc[common..] {
        rel.push(c);
    }
    rel
}

/// One run's details: identity, file, config, provenance and other metadata records.
fn run_details(t: &TaskRuns, g: &Group, r: &RunView) -> String {
    let run = r.run;
    let mut inner = key_values([
        ("file", run.path.display().to_string()),
        ("task", t.task.clone()),
        ("algorithm", run.algo.clone()),
        ("seed", run.seed.clone()),
        ("settings", g.overrides.clone()),
        ("experiment", run.experiment.clone().unwrap_or_else(|| "—".into())),
        ("log", if run.truncated { "truncated: readable prefix used".into() } else { "complete".into() }),
        ("iterations", run.iterations.len().to_string()),
        ("steps", run.iterations.last().map_or(0, |m| m.global_step).to_string()),
    ]);
    inner += "<h4>config</h4>\n";
    inner += &key_values(run.config.iter().map(|(k, v)| (k.as_str(), v.to_string())));
    if let Some(p) = &run.provenance {
        inner += "<h4>provenance</h4>\n";
        inner += &key_values(p.to_metadata().into_iter().collect::<Vec<_>>().iter().map(|(k, v)| (k.as_str(), v.clone())));
    }
    for (name, m) in run.metadata.iter().filter(|(n, _)| !["config", "provenance"].contains(&n.as_str())) {
        inner += &format!("<h4>{}</h4>\n", escape(name));
        inner += &key_values(m.iter().map(|(k, v)| (k.as_str(), v.clone())));
    }
    let flag = if run.truncated { " (truncated)" } else { "" };
    details(&format!("{} — {} {} seed {}{flag}", run.name, t.task, g.label, run.seed), &inner)
}

/// Builds the page, the Markdown and the scores.
#[allow(clippy::too_many_arguments)]
pub fn build(
    dir: &Path,
    tasks: &[TaskRuns],
    aside: &SetAside,
    warnings: &[String],
    options: &ReportOptions,
    verdicts: Option<&[ClaimVerdict]>,
    fig_dir: &Path,
    progress: &mut dyn FnMut(&str),
) -> Result<Built, ReportError> {
    let colours = ColourMap::new(tasks.iter().flat_map(|t| t.groups.iter()).map(|g| g.label.as_str()));
    let mut b = Builder { page: Page::default(), md: String::new(), files: Vec::new(), fig_dir };
    let s = &options.stats;
    let boot = &s.bootstrap;
    let intro = format!(
        "<p class=\"note\">Runs under <code>{}</code>. Final score of a run: the mean return of the episodes that finished in its last 10 % of iterations. IQM: mean of the middle 50 % of runs (scipy <code>trim_mean(0.25)</code>: ⌊n/4⌋ runs dropped at each end). Intervals: {:.0} % percentile intervals of a stratified bootstrap (runs resampled within each task), {} resamples, ChaCha8 seed {} (one stream per estimate). Curves: {}.</p>\n",
        escape(&dir.display().to_string()), boot.confidence * 100.0, boot.resamples, boot.seed, escape(&options.curves.note())
    );
    let intro = crate::sweep::exec::descriptions(dir)
        .iter()
        .map(|(name, text)| format!("<p class=\"description\">{}: {}</p>\n", escape(name), escape(text)))
        .collect::<String>()
        + &intro;
    b.md += &format!("# Report: {}\n\nFinal score: mean return of the episodes in the last 10 % of iterations. IQM: scipy trim_mean(0.25). Intervals: {:.0} % stratified bootstrap, {} resamples, seed {}.\n\n", dir.display(), boot.confidence * 100.0, boot.resamples, boot.seed);
    if !warnings.is_empty() {
        b.section("warnings", "Problems in the inputs");
        b.page.list(warnings, true);
        for w in warnings {
            b.md += &format!("- {w}\n");
        }
        b.md += "\n";
    }
    if let Some(v) = verdicts {
        b.section("claims", "Claims");
        let names: Vec<String> = tasks.iter().map(|t| t.task.clone()).collect();
        b.page.raw(&super::claims::claims_html(v, &names));
        b.md += &crate::claims::output::status_table(v);
        b.md += "\n";
    }
    for task in tasks.iter().filter(|t| !t.transfer) {
        progress(&format!("task {}", task.task));
        task_section(&mut b, task, &colours, options)?;
    }
    progress("aggregate across tasks");
    aggregate_section(&mut b, tasks, &colours, options)?;
    for task in tasks.iter().filter(|t| t.transfer) {
        progress(&format!("transfer task {}", task.task));
        task_section(&mut b, task, &colours, options)?;
    }
    let mut fourrooms = Vec::new();
    find_files(dir, &|n| n.starts_with("fig4_") && (n.ends_with(".png") || n.ends_with(".svg")), &mut fourrooms);
    if !fourrooms.is_empty() || !aside.fourrooms.is_empty() {
        b.section("fourrooms", "Four-rooms (tabular)");
        let out_dir = fig_dir.parent().unwrap_or(fig_dir);
        let links: String = fourrooms
            .iter()
            .map(|p| {
                let rel = relative_path(p, out_dir);
                let href: String = rel.components().map(|c| c.as_os_str().to_string_lossy().into_owned()).collect::<Vec<_>>().join("/");
                format!("<li><a href=\"{}\">{}</a></li>\n", escape(&href), escape(&p.strip_prefix(dir).unwrap_or(p).display().to_string()))
            })
            .collect();
        b.page.raw(&format!("<p class=\"note\">The four-rooms experiment (thesis Fig. 4.1, 4.2) writes its own figures; they are linked here.</p>\n<ul>\n{links}</ul>\n"));
        if !aside.fourrooms.is_empty() {
            b.page.list(&aside.fourrooms.iter().map(|p| format!("log: {}", p.display())).collect::<Vec<_>>(), false);
        }
    }
    b.section("runs", "Runs: config and provenance");
    let mut all = String::new();
    for t in tasks {
        for g in &t.groups {
            for r in &g.runs {
                all += &run_details(t, g, r);
            }
        }
    }
    b.page.raw(&all);
    let html = b.page.finish(&format!("Report: {}", dir.display()), &intro);
    Ok(Built { html, markdown: b.md, scores: score_rows(tasks, s), figure_files: b.files })
}
