//! Verdicts as text: `claims.csv` (one row per finding), `claims.md` (one row per claim, then
//! every finding) and the short status table of the README.
use super::judge::{estimate_text, ClaimVerdict, Finding, Verdict};
use crate::plot::csv::field;

/// Column header of `claims.csv`.
pub const CLAIMS_HEADER: &str =
    "id,figure,claim_verdict,check,task,verdict,statistic,point,lo,hi,experiment,metric,at_step,budget,runs,seeds,detail";

/// A step count in millions: `4M`, `2.05M`, `153.6k`.
pub fn steps_text(steps: u64) -> String {
    if steps >= 1_000_000 {
        let m = steps as f64 / 1e6;
        let t = format!("{m:.2}");
        format!("{}M", t.trim_end_matches('0').trim_end_matches('.'))
    } else if steps >= 1000 {
        format!("{:.1}k", steps as f64 / 1e3)
    } else {
        steps.to_string()
    }
}

/// The budget a finding rests on: the cut if there is one, else the runs' last step.
fn budget_text(f: &Finding) -> String {
    match f.at_step {
        Some(n) => format!("{} (cut)", steps_text(n)),
        None if f.budget > 0 => steps_text(f.budget),
        None if f.budget_episodes > 0 => format!("{} episodes", f.budget_episodes),
        None => "—".into(),
    }
}

/// `tdeoc 5/5, oc 4/5`: runs used of the group's runs.
fn runs_text(f: &Finding) -> String {
    f.groups.iter().map(|g| format!("{} {}/{}", g.label, g.seeds.len(), g.total)).collect::<Vec<_>>().join(", ")
}

/// Seeds as ranges: `10–14, 20`.
pub fn seeds_text(seeds: &[String]) -> String {
    let nums: Option<Vec<u64>> = seeds.iter().map(|s| s.parse().ok()).collect();
    let Some(mut nums) = nums else { return seeds.join(" ") };
    nums.sort_unstable();
    nums.dedup();
    let mut parts: Vec<String> = Vec::new();
    let mut i = 0;
    while i < nums.len() {
        let mut j = i;
        while j + 1 < nums.len() && nums[j + 1] == nums[j] + 1 {
            j += 1;
        }
        parts.push(if j > i { format!("{}–{}", nums[i], nums[j]) } else { nums[i].to_string() });
        i = j + 1;
    }
    parts.join(", ")
}

/// The seeds of every group of a finding: `tdeoc 10–14; oc 10–14`.
fn group_seeds(f: &Finding) -> String {
    f.groups.iter().map(|g| format!("{} {}", g.label, seeds_text(&g.seeds))).collect::<Vec<_>>().join("; ")
}

/// `claims.csv` text.
pub fn claims_csv(verdicts: &[ClaimVerdict]) -> String {
    let mut s = format!("{CLAIMS_HEADER}\n");
    for v in verdicts {
        for f in &v.findings {
            let (p, lo, hi) = f
                .estimate
                .map_or((String::new(), String::new(), String::new()), |e| (e.point.to_string(), e.lo.to_string(), e.hi.to_string()));
            let row = [
                field(&v.claim.id),
                field(&v.claim.figure),
                v.verdict.as_str().to_string(),
                f.check.to_string(),
                field(&f.task),
                f.verdict.as_str().to_string(),
                field(&f.statistic),
                p,
                lo,
                hi,
                field(&f.experiment),
                f.metric.name().to_string(),
                f.at_step.map_or(String::new(), |n| n.to_string()),
                f.budget.to_string(),
                field(&runs_text(f)),
                field(&group_seeds(f)),
                field(&f.detail),
            ];
            s += &row.join(",");
            s.push('\n');
        }
    }
    s
}

/// One finding in a line: `halfcheetah: P(tdeoc > oc) 0.84 [0.60, 1.00] — holds`.
pub fn finding_line(f: &Finding) -> String {
    let numbers = f.estimate.map_or(String::new(), |e| format!(" {}", estimate_text(&e)));
    let detail = if f.detail.is_empty() { String::new() } else { format!(" ({})", f.detail) };
    format!("{}: {}{numbers} — {}{detail}", f.task, f.statistic, f.verdict.as_str())
}

/// Markdown-safe table cell text.
fn cell(s: &str) -> String {
    s.replace('|', "\\|").replace('\n', " ")
}

/// The runs a claim rests on: the largest group count and the seeds, once per distinct set.
fn claim_runs(v: &ClaimVerdict) -> (String, String) {
    let used: Vec<&Finding> = v.findings.iter().filter(|f| !f.groups.is_empty()).collect();
    if used.is_empty() {
        return ("—".into(), "—".into());
    }
    let mut seeds: Vec<String> = used.iter().flat_map(|f| f.groups.iter().flat_map(|g| g.seeds.iter().cloned())).collect();
    seeds.sort();
    seeds.dedup();
    let mut budgets: Vec<String> = used.iter().map(|f| budget_text(f)).filter(|b| b != "—").collect();
    budgets.sort();
    budgets.dedup();
    let or_dash = |s: String| if s.is_empty() { "—".to_string() } else { s };
    (or_dash(seeds_text(&seeds)), or_dash(budgets.join(", ")))
}

/// The command that would make a claim's missing runs.
pub fn run_command(experiment: &str) -> String {
    if experiment == crate::fourrooms::record::EXPERIMENT {
        return format!(
            "mujoco-train fourrooms --runs 300 --out runs/{experiment} && mujoco-train results add runs/{experiment} results/{experiment}"
        );
    }
    format!("mujoco-train sweep run experiments/{experiment}.toml && mujoco-train results add runs/{experiment} results/{experiment}")
}

/// Counts of each verdict: `3 hold, 1 contradicted, …`.
pub fn verdict_counts(verdicts: &[ClaimVerdict]) -> String {
    let kinds = [Verdict::Holds, Verdict::Contradicted, Verdict::Undecided, Verdict::NotRun, Verdict::NotMeasured];
    kinds.iter().map(|k| format!("{} {}", verdicts.iter().filter(|v| v.verdict == *k).count(), k.as_str())).collect::<Vec<_>>().join(", ")
}

/// The experiments of claims that are not run, with the command for each.
pub fn missing_experiments(verdicts: &[ClaimVerdict]) -> Vec<(String, Vec<String>)> {
    let mut out: Vec<(String, Vec<String>)> = Vec::new();
    for v in verdicts {
        for f in v.findings.iter().filter(|f| f.verdict == Verdict::NotRun) {
            match out.iter_mut().find(|(e, _)| *e == f.experiment) {
                Some((_, ids)) if ids.contains(&v.claim.id) => {}
                Some((_, ids)) => ids.push(v.claim.id.clone()),
                None => out.push((f.experiment.clone(), vec![v.claim.id.clone()])),
            }
        }
    }
    out
}

/// The short table (id, claim, verdict, seeds, budget): the README's reproduction status.
pub fn status_table(verdicts: &[ClaimVerdict]) -> String {
    let mut s = String::from("| id | fig. | claim | verdict | seeds | budget |\n|---|---|---|---|---|---|\n");
    for v in verdicts {
        let (seeds, budget) = claim_runs(v);
        s += &format!(
            "| {} | {} | {} | **{}** | {} | {} |\n",
            cell(&v.claim.id),
            cell(&v.claim.figure),
            cell(&v.claim.text),
            v.verdict.as_str(),
            cell(&seeds),
            cell(&budget)
        );
    }
    s
}

/// The line that opens the status table's block in a Markdown file (the README).
pub const STATUS_BEGIN: &str = "<!-- reproduction-status:begin (mujoco-train results status --readme README.md) -->";
/// The line that closes it.
pub const STATUS_END: &str = "<!-- reproduction-status:end -->";

/// The status block: the counts, the source of the runs, the table.
pub fn status_block(verdicts: &[ClaimVerdict], source: &str) -> String {
    format!("Judged from the compact records in `{source}`: {}.\n\n{}", verdict_counts(verdicts), status_table(verdicts))
}

/// `text` with everything between [`STATUS_BEGIN`] and [`STATUS_END`] replaced by `block`, or
/// `None` when the markers are missing (or out of order).
pub fn replace_status_block(text: &str, block: &str) -> Option<String> {
    let begin = text.find(STATUS_BEGIN)? + STATUS_BEGIN.len();
    let end = begin + text[begin..].find(STATUS_END)?;
    Some(format!("{}\n{}\n{}", &text[..begin], block.trim_end(), &text[end..]))
}

/// `claims.md`: the counts, the status table with what each verdict rests on, and the commands
/// for the claims not run.
pub fn claims_md(verdicts: &[ClaimVerdict], source: &str) -> String {
    let mut s = format!(
        "# Claims\n\nJudged from {source}: {}. Each check's interval is a 95 % bootstrap CI over runs (`claims.csv` has every number).\n\n",
        verdict_counts(verdicts)
    );
    s += "| id | fig. | claim | verdict | rests on | seeds | budget |\n|---|---|---|---|---|---|---|\n";
    for v in verdicts {
        let (seeds, budget) = claim_runs(v);
        let rests: Vec<String> = v.findings.iter().map(finding_line).collect();
        s += &format!(
            "| {} | {} | {} | **{}** | {} | {} | {} |\n",
            cell(&v.claim.id),
            cell(&v.claim.figure),
            cell(&v.claim.text),
            v.verdict.as_str(),
            cell(&rests.join("; ")),
            cell(&seeds),
            cell(&budget)
        );
    }
    let missing = missing_experiments(verdicts);
    if !missing.is_empty() {
        s += "\n## Not run\n\n";
        for (e, ids) in missing {
            s += &format!("- {} ({}): `{}`\n", e, ids.join(", "), run_command(&e));
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_status_block_replaces_only_what_lies_between_its_markers() {
        let text = format!("# T\n\nbefore\n{STATUS_BEGIN}\nold table\nold line\n{STATUS_END}\nafter\n");
        let new = replace_status_block(&text, "| new |\n").unwrap();
        assert_eq!(new, format!("# T\n\nbefore\n{STATUS_BEGIN}\n| new |\n{STATUS_END}\nafter\n"));
        assert_eq!(replace_status_block(&new, "| new |\n").unwrap(), new, "idempotent");
        assert!(replace_status_block("no markers", "x").is_none());
        assert!(replace_status_block(&format!("{STATUS_END}\n{STATUS_BEGIN}\n"), "x").is_none(), "out of order");
    }
}
