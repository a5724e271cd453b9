//! Tables of the report as data, rendered both as HTML (every number also in a `data-value`
//! attribute at full precision, so a test can compare it with `scores.csv`) and as Markdown.

/// Escapes text for HTML content and attribute values.
pub fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

/// One table cell: its text, and the numbers behind it.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Cell {
    /// Displayed text.
    pub text: String,
    /// The number shown (full precision).
    pub value: Option<f64>,
    /// Lower end of the interval shown, if any.
    pub lo: Option<f64>,
    /// Upper end of the interval shown, if any.
    pub hi: Option<f64>,
    /// CSS colour of a swatch before the text (algorithm colour).
    pub swatch: Option<String>,
}

/// Decimals that show returns of this size to about four significant digits: 0 for |v| ≥ 1000,
/// 1 for ≥ 100, 2 for ≥ 10, else 3 (sparse tasks such as TMaze have returns in [0, 1]).
pub fn decimals_for(values: &[f64]) -> usize {
    let m = values.iter().filter(|v| v.is_finite()).fold(0.0f64, |m, v| m.max(v.abs()));
    match m {
        m if m >= 1000.0 => 0,
        m if m >= 100.0 => 1,
        m if m >= 10.0 => 2,
        _ => 3,
    }
}

/// "—" for a missing or non-finite number, else `v` with `decimals` decimals.
pub fn fmt_num(v: Option<f64>, decimals: usize) -> String {
    match v.filter(|v| v.is_finite()) {
        Some(v) => format!("{v:.decimals$}"),
        None => "—".to_string(),
    }
}

impl Cell {
    /// A text cell.
    pub fn text(s: impl Into<String>) -> Cell {
        Cell { text: s.into(), ..Cell::default() }
    }
    /// A label cell with a colour swatch.
    pub fn label(s: impl Into<String>, css: String) -> Cell {
        Cell { text: s.into(), swatch: Some(css), ..Cell::default() }
    }
    /// A number cell ("—" when missing).
    pub fn num(v: Option<f64>, decimals: usize) -> Cell {
        Cell { text: fmt_num(v, decimals), value: v.filter(|v| v.is_finite()), ..Cell::default() }
    }
    /// "point [lo, hi]".
    pub fn estimate(point: f64, lo: f64, hi: f64, decimals: usize) -> Cell {
        let f = |v: f64| fmt_num(Some(v), decimals);
        let text = if point.is_finite() { format!("{} [{}, {}]", f(point), f(lo), f(hi)) } else { "—".into() };
        let keep = |v: f64| Some(v).filter(|v| v.is_finite());
        Cell { text, value: keep(point), lo: keep(lo), hi: keep(hi), swatch: None }
    }
}

/// A column: key (the `data-col` attribute) and heading.
#[derive(Debug, Clone, PartialEq)]
pub struct Column {
    /// Machine name, e.g. `iqm`.
    pub key: String,
    /// Heading shown.
    pub title: String,
}

/// One row: identifying attributes (`data-*` on the `<tr>`) and cells.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Row {
    /// (name, value) pairs written as `data-<name>="value"`.
    pub attrs: Vec<(String, String)>,
    /// Cells, one per column.
    pub cells: Vec<Cell>,
}

/// A table with a kind (`data-kind`), an optional task, a caption and a note below it.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Table {
    /// What the table holds, e.g. `final`, `per-run`, `poi`, `aggregate`, `adaptation`.
    pub kind: String,
    /// The task it is about (`data-task`), if one.
    pub task: Option<String>,
    /// Caption.
    pub caption: String,
    /// Columns.
    pub columns: Vec<Column>,
    /// Rows.
    pub rows: Vec<Row>,
    /// Text under the table (definitions).
    pub note: String,
}

impl Table {
    /// A table with the given columns as (key, title) pairs.
    pub fn new(kind: &str, task: Option<&str>, caption: String, columns: &[(&str, &str)]) -> Table {
        let columns = columns.iter().map(|(k, t)| Column { key: k.to_string(), title: t.to_string() }).collect();
        Table { kind: kind.into(), task: task.map(str::to_string), caption, columns, ..Table::default() }
    }

    /// Appends a row.
    pub fn push(&mut self, attrs: &[(&str, &str)], cells: Vec<Cell>) {
        self.rows.push(Row { attrs: attrs.iter().map(|(k, v)| (k.to_string(), v.to_string())).collect(), cells });
    }

    /// The table as HTML.
    pub fn html(&self) -> String {
        let mut s = format!("<table class=\"report\" data-kind=\"{}\"", escape(&self.kind));
        if let Some(t) = &self.task {
            s += &format!(" data-task=\"{}\"", escape(t));
        }
        s += &format!(">\n<caption>{}</caption>\n<thead><tr>", escape(&self.caption));
        for c in &self.columns {
            s += &format!("<th data-col=\"{}\">{}</th>", escape(&c.key), escape(&c.title));
        }
        s += "</tr></thead>\n<tbody>\n";
        for r in &self.rows {
            s += "<tr";
            for (k, v) in &r.attrs {
                s += &format!(" data-{}=\"{}\"", escape(k), escape(v));
            }
            s += ">";
            for (c, col) in r.cells.iter().zip(&self.columns) {
                s += &format!("<td data-col=\"{}\"{}", escape(&col.key), if c.value.is_none() { " class=\"t\"" } else { "" });
                for (name, v) in [("value", c.value), ("lo", c.lo), ("hi", c.hi)] {
                    if let Some(v) = v {
                        s += &format!(" data-{name}=\"{v}\"");
                    }
                }
                s += ">";
                if let Some(css) = &c.swatch {
                    s += &format!("<span class=\"swatch\" style=\"background:{}\"></span>", escape(css));
                }
                s += &escape(&c.text);
                s += "</td>";
            }
            s += "</tr>\n";
        }
        s += "</tbody>\n</table>\n";
        if !self.note.is_empty() {
            s += &format!("<p class=\"note\">{}</p>\n", escape(&self.note));
        }
        s
    }

    /// The table as Markdown (caption in bold above it, note in italics below).
    pub fn markdown(&self) -> String {
        let cell = |t: &str| t.replace('|', "\\|");
        let mut s = format!(
            "**{}**\n\n| {} |\n|{}\n",
            cell(&self.caption),
            self.columns.iter().map(|c| cell(&c.title)).collect::<Vec<_>>().join(" | "),
            "---|".repeat(self.columns.len())
        );
        for r in &self.rows {
            s += &format!("| {} |\n", r.cells.iter().map(|c| cell(&c.text)).collect::<Vec<_>>().join(" | "));
        }
        if !self.note.is_empty() {
            s += &format!("\n_{}_\n", self.note);
        }
        s + "\n"
    }
}
