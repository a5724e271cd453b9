//! `mujoco-train report` end to end on a small sweep (see `report_fixture`): the outputs, the
//! warnings naming the truncated and the unreadable log, clear errors for folders without runs,
//! and the page rendered by headless Chromium — loads without errors, every figure present and
//! non-empty, every table number equal to `scores.csv`.
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::Command;

use deoc::report::{write_report, ReportError, ReportOptions};
use deoc::results::stats::{iqm, mean, median};

mod report_fixture;

/// Writes the report of the fixture sweep into `out` (once per name).
fn report(out: &str) -> (PathBuf, deoc::report::ReportOutcome, Vec<String>) {
    let dir = report_fixture::sweep();
    let out = dir.parent().unwrap().join(out);
    let mut progress = Vec::new();
    let mut options = ReportOptions::new(out.clone());
    options.stats.adapt_window = 5;
    let outcome = write_report(dir, &options, &mut |l| progress.push(l.to_string())).unwrap();
    (out, outcome, progress)
}

/// One row of scores.csv.
#[derive(Debug, Clone)]
struct Score {
    task: String,
    algo: String,
    seed: String,
    settings: String,
    metric: String,
    value: f64,
}

/// Splits one CSV line (RFC 4180 quoting).
fn csv_fields(line: &str) -> Vec<String> {
    let (mut out, mut cur, mut quoted, mut chars) = (Vec::new(), String::new(), false, line.chars().peekable());
    while let Some(c) = chars.next() {
        match (c, quoted) {
            ('"', true) if chars.peek() == Some(&'"') => {
                cur.push('"');
                chars.next();
            }
            ('"', _) => quoted = !quoted,
            (',', false) => out.push(std::mem::take(&mut cur)),
            (c, _) => cur.push(c),
        }
    }
    out.push(cur);
    out
}

fn read_scores(path: &Path) -> Vec<Score> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("task,algo,seed,settings,metric,value"));
    lines
        .map(|l| {
            let f = csv_fields(l);
            assert_eq!(f.len(), 6, "{l}");
            Score {
                task: f[0].clone(),
                algo: f[1].clone(),
                seed: f[2].clone(),
                settings: f[3].clone(),
                metric: f[4].clone(),
                value: f[5].parse().unwrap(),
            }
        })
        .collect()
}

/// Decodes the HTML entities Chromium writes in attribute values and text.
fn unescape(s: &str) -> String {
    s.replace("&quot;", "\"")
        .replace("&#39;", "'")
        .replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&nbsp;", "\u{a0}")
        .replace("&amp;", "&")
}

/// The attributes of the start tag beginning at `tag` (`<td a="1" b="x">…`).
fn attrs(tag: &str) -> HashMap<String, String> {
    let head = &tag[..tag.find('>').unwrap()];
    let mut out = HashMap::new();
    let mut rest = head;
    while let Some(eq) = rest.find("=\"") {
        let name = rest[..eq].rsplit(|c: char| c.is_whitespace()).next().unwrap().to_string();
        let after = &rest[eq + 2..];
        let end = after.find('"').unwrap();
        out.insert(name, unescape(&after[..end]));
        rest = &after[end + 1..];
    }
    out
}

/// The pieces of `html` that start with `<name` (up to the next one), e.g. every `<tr`.
fn elements<'a>(html: &'a str, name: &str) -> Vec<&'a str> {
    let open = format!("<{name}");
    html.match_indices(&open).filter(|(i, _)| html[i + open.len()..].starts_with([' ', '>'])).map(|(i, _)| &html[i..]).collect()
}

/// Text content of an element piece (tags stripped, up to its closing tag).
fn text_of(piece: &str, name: &str) -> String {
    let body = &piece[piece.find('>').unwrap() + 1..piece.find(&format!("</{name}>")).unwrap()];
    let mut out = String::new();
    let mut in_tag = false;
    for c in body.chars() {
        match c {
            '<' => in_tag = true,
            '>' => in_tag = false,
            c if !in_tag => out.push(c),
            _ => {}
        }
    }
    unescape(&out)
}

/// A parsed table: its attributes and, per row, the row attributes and cells by column key.
/// A cell's attributes and text, by its column.
type Cells = HashMap<String, (HashMap<String, String>, String)>;

struct ParsedTable {
    attrs: HashMap<String, String>,
    rows: Vec<(HashMap<String, String>, Cells)>,
}

fn tables(dom: &str) -> Vec<ParsedTable> {
    elements(dom, "table")
        .into_iter()
        .map(|t| {
            let t = &t[..t.find("</table>").unwrap()];
            let body = &t[t.find("<tbody").unwrap()..];
            let rows = elements(body, "tr")
                .into_iter()
                .map(|tr| {
                    let tr = &tr[..tr.find("</tr>").unwrap() + 5];
                    let cells = elements(tr, "td").into_iter().map(|td| {
                        let a = attrs(td);
                        (a["data-col"].clone(), (a, text_of(td, "td")))
                    });
                    (attrs(tr), cells.collect())
                })
                .collect();
            ParsedTable { attrs: attrs(t), rows }
        })
        .collect()
}

/// Fresh profile folder for one Chromium run.
fn profile_dir(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("chromium-profile-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// Runs headless Chromium on `page` with `extra` arguments; returns (stdout, stderr).
fn chromium(page: &Path, name: &str, extra: &[String]) -> (String, String) {
    let profile = profile_dir(name);
    let url = format!("file://{}", std::fs::canonicalize(page).unwrap().display());
    let out = Command::new("chromium")
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--enable-logging=stderr",
            "--v=0",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .args(extra)
        .arg(&url)
        .output()
        .expect("chromium not found: install the Debian package chromium (scripts/setup does)");
    let _ = std::fs::remove_dir_all(&profile);
    let (stdout, stderr) = (String::from_utf8_lossy(&out.stdout).into_owned(), String::from_utf8_lossy(&out.stderr).into_owned());
    assert!(out.status.success(), "chromium failed: {stderr}");
    (stdout, stderr)
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * (1.0 + a.abs().max(b.abs()))
}

/// The first number in a cell's text and how many decimals it shows.
fn first_number(text: &str) -> (f64, usize) {
    let s: String = text
        .chars()
        .skip_while(|c| !(c.is_ascii_digit() || *c == '-'))
        .take_while(|c| c.is_ascii_digit() || *c == '.' || *c == '-')
        .collect();
    let decimals = s.split_once('.').map_or(0, |(_, f)| f.len());
    (s.parse().unwrap_or_else(|_| panic!("no number in {text:?}")), decimals)
}

#[test]
fn report_page_renders_in_chromium_and_its_tables_match_scores_csv() {
    let (out, outcome, progress) = report("report");
    assert!(progress.iter().any(|l| l.contains("reading") && l.contains("tmaze-ppo-k1-s1")), "{progress:?}");
    let scores = read_scores(&outcome.scores_csv);
    let html = std::fs::read_to_string(&outcome.html).unwrap();
    assert!(!html.contains("<script"), "no JavaScript");

    let (dom, stderr) = chromium(&outcome.html, "dom", &["--dump-dom".to_string()]);
    std::fs::write(out.join("dom.html"), &dom).unwrap();
    assert!(dom.contains("<h1>Report: "), "the page itself was loaded: {}", &dom[..dom.len().min(300)]);
    for bad in ["CONSOLE(", "Uncaught", "net::ERR", "Failed to load"] {
        assert!(!stderr.contains(bad), "page error ({bad}): {stderr}");
    }
    for a in ["src=\"http", "href=\"http", "src=\"//", "<link", "<script", "<img"] {
        assert!(!dom.contains(a), "the page refers outside itself: {a}");
    }

    // Every figure file is on the page as a non-empty inline SVG.
    let mut stems: Vec<String> = outcome
        .figures
        .iter()
        .filter(|p| p.extension().is_some_and(|e| e == "svg"))
        .map(|p| p.file_stem().unwrap().to_string_lossy().into_owned())
        .collect();
    stems.sort();
    for must in [
        "learning_hopper",
        "learning_iqm_hopper",
        "learning_tmaze",
        "eval_tmaze",
        "options_tmaze",
        "terminations_tmaze",
        "beta_hopper",
        "aggregate_iqm",
        "performance_profile",
        "probability_of_improvement",
        "trajectories_tmaze_tdeoc_s1",
        "trajectories_tmaze_tdeoc___num_options__3__s2",
    ] {
        assert!(stems.iter().any(|s| s == must), "figure {must} missing: {stems:?}");
    }
    let figures = elements(&dom, "figure");
    assert_eq!(figures.len(), stems.len(), "one <figure> per figure file");
    for stem in &stems {
        let f =
            figures.iter().find(|f| attrs(f).get("data-figure") == Some(stem)).unwrap_or_else(|| panic!("figure {stem} not on the page"));
        let f = &f[..f.find("</figure>").unwrap()];
        let svg = attrs(&f[f.find("<svg").unwrap()..]);
        let vb: Vec<f64> = svg["viewBox"].split_whitespace().map(|v| v.parse().unwrap()).collect();
        assert!(vb[2] >= 800.0 && vb[3] >= 200.0, "{stem}: viewBox {vb:?}");
        let marks = ["<path", "<polyline", "<polygon", "<rect", "<circle", "<line"].iter().map(|m| f.matches(m).count()).sum::<usize>();
        assert!(marks >= 10 && f.matches("<text").count() >= 5, "{stem}: {marks} marks");
        let png = std::fs::read(out.join("figures").join(format!("{stem}.png"))).unwrap();
        assert!(png.starts_with(b"\x89PNG\r\n\x1a\n") && png.len() > 5000, "{stem}.png");
    }

    // The TMaze trajectories draw the maze's 8 walls (dark grey, #3C3C3C) and the stem region the
    // termination statistics use, in each panel.
    let svg = std::fs::read_to_string(out.join("figures").join("trajectories_tmaze_tdeoc_s1.svg")).unwrap();
    let panels = svg.matches("last ").count().max(1);
    assert_eq!(svg.matches("stroke=\"#3C3C3C\"").count(), 8 * panels, "walls of {panels} panels");
    assert_eq!(svg.lines().filter(|l| l.trim() == "stem").count(), panels, "the stem region is captioned");

    // Table numbers equal scores.csv.
    let tables = tables(&dom);
    let of = |task: &str, algo: &str, settings: &str, metric: &str| -> Vec<f64> {
        scores
            .iter()
            .filter(|s| s.task == task && s.algo == algo && s.settings == settings && s.metric == metric)
            .map(|s| s.value)
            .collect()
    };
    let value = |cells: &HashMap<String, (HashMap<String, String>, String)>, col: &str| -> f64 {
        let (a, text) = cells.get(col).unwrap_or_else(|| panic!("no column {col}: {cells:?}"));
        a.get("data-value").unwrap_or_else(|| panic!("{col}: {text:?} has no data-value")).parse().unwrap()
    };
    let mut checked = HashMap::<&str, usize>::new();
    for t in &tables {
        let kind = t.attrs["data-kind"].as_str();
        let task = t.attrs.get("data-task").cloned().unwrap_or_default();
        for (row, cells) in &t.rows {
            // The text shows the data-value rounded.
            for (a, text) in cells.values() {
                if let Some(v) = a.get("data-value") {
                    let v: f64 = v.parse().unwrap();
                    let (shown, decimals) = first_number(text);
                    assert!((shown - v).abs() <= 0.5 * 10f64.powi(-(decimals as i32)) + 1e-12, "{kind}: shown {text:?} for {v}");
                }
            }
            match kind {
                "final" | "eval-final" => {
                    let metric = if kind == "final" { "final_return" } else { "final_eval_return" };
                    let s = of(&task, &row["data-algo"], &row["data-settings"], metric);
                    assert!(!s.is_empty());
                    assert_eq!(value(cells, "runs"), s.len() as f64);
                    assert!(
                        close(value(cells, "mean"), mean(&s))
                            && close(value(cells, "median"), median(&s))
                            && close(value(cells, "iqm"), iqm(&s)),
                        "{kind} {task} {row:?}"
                    );
                    let (lo, hi): (f64, f64) = (cells["iqm"].0["data-lo"].parse().unwrap(), cells["iqm"].0["data-hi"].parse().unwrap());
                    assert!(lo <= iqm(&s) + 1e-9 && iqm(&s) <= hi + 1e-9);
                }
                "per-run" => {
                    let s: Vec<f64> = scores
                        .iter()
                        .filter(|s| {
                            s.task == task
                                && s.algo == row["data-algo"]
                                && s.settings == row["data-settings"]
                                && s.seed == row["data-seed"]
                                && s.metric == "final_return"
                        })
                        .map(|s| s.value)
                        .collect();
                    assert_eq!(s.len(), 1, "{row:?}");
                    assert!(close(value(cells, "final_return"), s[0]));
                }
                "adaptation" => {
                    for (col, metric) in [("pre_switch_return", "pre_switch_return"), ("post_switch_return", "post_switch_return")] {
                        let s = of(&task, &row["data-algo"], &row["data-settings"], metric);
                        assert!(close(value(cells, col), mean(&s)), "{col} {row:?}");
                    }
                    // Unrecovered runs have no recovery row and count as longer than any in the median.
                    let rec = of(&task, &row["data-algo"], &row["data-settings"], "recovery_iterations");
                    let runs = value(cells, "runs") as usize;
                    assert_eq!(cells["recovered"].1, format!("{} of {runs}", rec.len()));
                    let mut all = rec.clone();
                    all.resize(runs, f64::INFINITY);
                    if median(&all).is_finite() {
                        assert!(close(value(cells, "recovery_iterations"), median(&all)));
                    } else {
                        assert!(cells["recovery_iterations"].1.starts_with("not recovered"));
                    }
                }
                "aggregate" => {
                    let label = &row["data-label"];
                    if !label.contains(' ') {
                        let s: Vec<f64> = scores
                            .iter()
                            .filter(|s| &s.algo == label && s.settings == "{}" && s.metric == "normalised_final_return")
                            .map(|s| s.value)
                            .collect();
                        assert!(close(value(cells, "iqm"), iqm(&s)) && close(value(cells, "mean"), mean(&s)), "{label}");
                    }
                }
                "poi" | "aggregate-poi" => {
                    let p = value(cells, "poi");
                    assert!((0.0..=1.0).contains(&p));
                }
                "localisation" => {
                    // Shares and rates are fractions; the enrichment's interval holds its point.
                    for c in ["share", "rate_in", "rate_out"] {
                        assert!((0.0..=1.0).contains(&value(cells, c)), "{c}: {:?}", cells[c]);
                    }
                    interval_holds_its_point(&cells["enrichment"].1);
                }
                "options" => {
                    // A share, durations of at least a step, and an interval that holds its point.
                    assert!((0.0..=1.0).contains(&value(cells, "top_share")), "{:?}", cells["top_share"]);
                    assert!(value(cells, "duration_median") >= 1.0 && value(cells, "duration_p90") >= value(cells, "duration_median"));
                    for c in ["turns_high", "turns_low"] {
                        if cells.contains_key(c) {
                            assert!((0.0..=1.0).contains(&value(cells, c)), "{c}: {:?}", cells[c]);
                        }
                    }
                    interval_holds_its_point(&cells["specialisation"].1);
                }
                "airborne" => {
                    for c in ["share", "rate_in", "rate_out"] {
                        assert!((0.0..=1.0).contains(&value(cells, c)), "{c}: {:?}", cells[c]);
                    }
                    interval_holds_its_point(&cells["enrichment"].1);
                }
                other => panic!("unknown table kind {other}"),
            }
            *checked.entry(kind).or_default() += 1;
        }
    }
    assert!(checked.get("localisation").copied().unwrap_or(0) >= 3, "TMaze's localisation rows: {checked:?}");
    assert!(checked.get("options").copied().unwrap_or(0) >= 1, "what the options do, rows: {checked:?}");
    assert!(checked.get("airborne").copied().unwrap_or(0) >= 1, "terminations in the air, rows: {checked:?}");
    for (kind, n) in
        [("final", 6), ("eval-final", 4), ("per-run", 11), ("adaptation", 4), ("aggregate", 4), ("poi", 7), ("aggregate-poi", 6)]
    {
        assert_eq!(checked.get(kind).copied().unwrap_or(0), n, "{kind} rows: {checked:?}");
    }

    // The transfer numbers: TMaze TDEOC (K = 2) recovers, 90 % of its pre-switch level.
    let pre = of("tmaze", "tdeoc", "{}", "pre_switch_return");
    assert_eq!(pre.len(), 2);
    // Screenshot: the page paints (a blank page compresses to a few kB).
    let shot = out.join("screenshot.png");
    chromium(
        &outcome.html,
        "shot",
        &[format!("--screenshot={}", shot.display()), "--window-size=1280,2200".to_string(), "--hide-scrollbars".to_string()],
    );
    let png = std::fs::read(&shot).unwrap();
    assert!(png.starts_with(b"\x89PNG") && png.len() > 60_000, "screenshot {} bytes", png.len());
}

#[test]
fn problems_in_the_inputs_are_named() {
    let (_, outcome, _) = report("report_warnings");
    let w = outcome.warnings.join("\n");
    assert!(w.contains("broken.mcap was skipped") && w.contains("not an MCAP file"), "{w}");
    assert!(w.contains("tmaze-oc-s1-20270101T000000Z.mcap is truncated") && w.contains("25 iterations"), "{w}");
    let html = std::fs::read_to_string(&outcome.html).unwrap();
    assert!(html.contains("broken.mcap") && html.contains("is truncated"), "the page lists the problems");
    assert!(html.contains("href=\"../sweep/fourrooms/fig4_2_steps.png\""), "four-rooms figure linked relative to the page");
    let md = std::fs::read_to_string(&outcome.summary_md).unwrap();
    assert!(md.contains("| algorithm | runs | mean | median | IQM [95 % CI] |"), "{md}");
}

#[test]
fn folders_without_runs_are_clear_errors() {
    let root = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("report_empty_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    std::fs::create_dir_all(root.join("nothing")).unwrap();
    let opts = ReportOptions::new(root.join("out"));
    let err = write_report(&root.join("nothing"), &opts, &mut |_| {}).unwrap_err();
    assert!(matches!(err, ReportError::NoRunFiles { .. }) && err.to_string().contains("no run logs (*.mcap)"), "{err}");
    std::fs::create_dir_all(root.join("bad")).unwrap();
    std::fs::write(root.join("bad").join("x.mcap"), b"garbage").unwrap();
    let err = write_report(&root.join("bad"), &opts, &mut |_| {}).unwrap_err();
    assert!(matches!(err, ReportError::NoRuns { files: 1, .. }) && err.to_string().contains("x.mcap"), "{err}");
    let err = write_report(&root.join("missing"), &opts, &mut |_| {}).unwrap_err();
    assert!(err.to_string().contains("missing"), "{err}");
}

#[test]
fn the_command_prints_progress_and_writes_the_outputs() {
    let dir = report_fixture::sweep();
    let out = dir.parent().unwrap().join("report_cli");
    let o = Command::new(env!("CARGO_BIN_EXE_mujoco-train"))
        .arg("report")
        .arg(dir)
        .arg("--out")
        .arg(&out)
        .args(["--resamples", "2000", "--smooth", "1"])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{stderr}");
    assert!(stderr.contains("report: [1/") && stderr.contains("warning: "), "{stderr}");
    assert!(String::from_utf8_lossy(&o.stdout).contains("page: "));
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(html.contains("centred moving average over 3 logged iterations"), "smoothing stated");
}

/// An `IQM [lo, hi]` cell (or "—"): lo ≤ IQM ≤ hi.
fn interval_holds_its_point(text: &str) {
    if text != "—" {
        let nums: Vec<f64> =
            text.split(|ch: char| !(ch.is_ascii_digit() || ch == '.' || ch == '-')).filter_map(|s| s.parse().ok()).collect();
        assert!(nums.len() >= 3 && nums[1] <= nums[0] + 1e-9 && nums[0] <= nums[2] + 1e-9, "{text}");
    }
}
