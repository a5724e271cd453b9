//! The Claims section at the top of the page: every claim of the thesis with its verdict, the
//! numbers it rests on, the seeds and budget, and a link to the task's section.
use super::tables::escape;
use crate::claims::judge::{ClaimVerdict, Finding};
use crate::claims::output::{finding_line, missing_experiments, run_command, verdict_counts};
use crate::claims::Verdict;
use crate::plot::render::safe_name;

/// CSS class of a verdict's cell.
fn class(v: Verdict) -> &'static str {
    match v {
        Verdict::Holds => "v-holds",
        Verdict::Contradicted => "v-contradicted",
        Verdict::Undecided => "v-undecided",
        Verdict::NotRun => "v-notrun",
        Verdict::NotMeasured => "v-notmeasured",
    }
}

/// A finding as a list item, its task linked to the task's section when the page has one.
fn finding_item(f: &Finding, tasks_on_page: &[String]) -> String {
    let line = escape(&finding_line(f));
    let link = tasks_on_page.contains(&f.task).then(|| format!(" <a href=\"#task-{}\">figures</a>", escape(&safe_name(&f.task))));
    format!("<li class=\"{}\">{line}{}</li>", class(f.verdict), link.unwrap_or_default())
}

/// The section's HTML (without its heading).
pub fn claims_html(verdicts: &[ClaimVerdict], tasks_on_page: &[String]) -> String {
    let mut s = format!("<p class=\"note\">Every claim of the thesis (<code>experiments/claims.toml</code>), judged on these runs: {}. A check holds when its 95 % bootstrap interval lies on the claimed side, is contradicted when it lies on the other side, and is undecided when it straddles; runs not complete at a claim's cut are not used. Every number is also in <code>claims.csv</code>.</p>\n", escape(&verdict_counts(verdicts)));
    s += "<table class=\"report claims\">\n<thead><tr><th>id</th><th>fig.</th><th>claim</th><th>verdict</th><th>rests on</th></tr></thead>\n<tbody>\n";
    for v in verdicts {
        let items: String = v.findings.iter().map(|f| finding_item(f, tasks_on_page)).collect();
        s += &format!(
            "<tr data-claim=\"{id}\"><td class=\"t\">{id}</td><td class=\"t\">{fig}</td><td class=\"t\">{text}</td><td class=\"t {c}\">{verdict}</td><td class=\"t\"><ul class=\"findings\">{items}</ul></td></tr>\n",
            id = escape(&v.claim.id),
            fig = escape(&v.claim.figure),
            text = escape(&v.claim.text),
            c = class(v.verdict),
            verdict = v.verdict.as_str()
        );
    }
    s += "</tbody>\n</table>\n";
    let missing = missing_experiments(verdicts);
    if !missing.is_empty() {
        s += "<p class=\"note\">Claims not run, and the command that runs them:</p>\n<ul>\n";
        for (e, ids) in missing {
            s += &format!("<li>{} ({}): <code>{}</code></li>\n", escape(&e), escape(&ids.join(", ")), escape(&run_command(&e)));
        }
        s += "</ul>\n";
    }
    s
}
