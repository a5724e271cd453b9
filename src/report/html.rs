//! The page: one self-contained HTML file (inline CSS and SVG, no script, no network), built
//! section by section.

use super::tables::escape;

/// A rendered figure: its SVG text and the files it was also written to.
#[derive(Debug, Clone, PartialEq)]
pub struct RenderedFigure {
    /// File stem under `figures/`, also the element id (`fig-<stem>`).
    pub stem: String,
    /// Caption.
    pub caption: String,
    /// The SVG document.
    pub svg: String,
}

/// Styles of the page (readable on a laptop screen; figures scale to the column width).
const CSS: &str = "
body { font-family: 'DejaVu Sans', sans-serif; margin: 0; color: #222; background: #fafafa; }
main { max-width: 1120px; margin: 0 auto; padding: 12px 24px 48px; background: #fff; }
h1 { font-size: 1.6em; } h2 { border-bottom: 2px solid #ddd; padding-bottom: 4px; margin-top: 2em; }
h3 { margin-top: 1.4em; }
nav ul { columns: 3; }
figure { margin: 16px 0; border: 1px solid #e4e4e4; padding: 6px; }
figure svg { width: 100%; height: auto; display: block; }
figcaption { font-size: 0.9em; color: #555; margin-top: 4px; }
table.report { border-collapse: collapse; margin: 12px 0; font-size: 0.92em; }
table.report caption { text-align: left; font-weight: bold; padding: 4px 0; }
table.report th, table.report td { border: 1px solid #ccc; padding: 3px 8px; text-align: right; }
table.report th:first-child, table.report td:first-child, table.report td.t { text-align: left; }
table.report tbody tr:nth-child(even) { background: #f4f6f8; }
.swatch { display: inline-block; width: 0.9em; height: 0.9em; margin-right: 6px; vertical-align: -0.1em; border-radius: 2px; }
.note { font-size: 0.88em; color: #555; max-width: 60em; }
.warnings li { color: #8a4b00; }
details { margin: 6px 0; } summary { cursor: pointer; }
dl.kv { display: grid; grid-template-columns: max-content auto; gap: 2px 12px; font-size: 0.88em; }
dl.kv dt { font-weight: bold; } dl.kv dd { margin: 0; font-family: monospace; word-break: break-all; }
.grid2 { display: grid; grid-template-columns: 1fr 1fr; gap: 8px; }
table.claims td { vertical-align: top; } ul.findings { margin: 0; padding-left: 1.1em; font-size: 0.92em; }
.v-holds { background: #dcefd9; } .v-contradicted { background: #f6d6d3; } .v-undecided { background: #fbf0c9; }
.v-notrun { background: #ececec; color: #555; } .v-notmeasured { background: #e3ecf6; color: #555; }
";

/// The page being built.
#[derive(Debug, Clone, Default)]
pub struct Page {
    body: String,
    toc: Vec<(String, String)>,
}

/// The SVG without an XML prolog, ready to inline.
fn inline_svg(svg: &str) -> &str {
    svg.find("<svg").map_or(svg, |i| &svg[i..])
}

impl Page {
    /// Adds a section heading (listed in the table of contents).
    pub fn section(&mut self, id: &str, title: &str) {
        self.toc.push((id.to_string(), title.to_string()));
        self.body += &format!("<h2 id=\"{}\">{}</h2>\n", escape(id), escape(title));
    }
    /// Adds a sub-heading.
    pub fn heading(&mut self, title: &str) {
        self.body += &format!("<h3>{}</h3>\n", escape(title));
    }
    /// Adds a paragraph of plain text.
    pub fn paragraph(&mut self, text: &str) {
        self.body += &format!("<p class=\"note\">{}</p>\n", escape(text));
    }
    /// Adds HTML as is (already escaped by the caller).
    pub fn raw(&mut self, html: &str) {
        self.body += html;
    }
    /// Adds a list of plain-text items (class `warnings` when `warn`).
    pub fn list(&mut self, items: &[String], warn: bool) {
        self.body += if warn { "<ul class=\"warnings\">\n" } else { "<ul>\n" };
        for i in items {
            self.body += &format!("<li>{}</li>\n", escape(i));
        }
        self.body += "</ul>\n";
    }
    /// Adds a figure: inline SVG, caption, links to its files.
    pub fn figure(&mut self, f: &RenderedFigure) {
        self.body += &figure_html(f);
    }
    /// Adds figures two per row (small multiples).
    pub fn figure_grid(&mut self, figs: &[RenderedFigure]) {
        self.body += "<div class=\"grid2\">\n";
        for f in figs {
            self.body += &figure_html(f);
        }
        self.body += "</div>\n";
    }
    /// The body built so far (for nesting a block inside [`details`]).
    pub fn body(&self) -> String {
        self.body.clone()
    }
    /// The whole document.
    pub fn finish(&self, title: &str, intro: &str) -> String {
        let toc: String = self.toc.iter().map(|(id, t)| format!("<li><a href=\"#{}\">{}</a></li>\n", escape(id), escape(t))).collect();
        format!(
            "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n<title>{t}</title>\n<style>{CSS}</style>\n</head>\n<body>\n<main>\n<h1>{t}</h1>\n{intro}<nav><ul>\n{toc}</ul></nav>\n{body}</main>\n</body>\n</html>\n",
            t = escape(title),
            body = self.body
        )
    }
}

/// One `<figure>` element.
fn figure_html(f: &RenderedFigure) -> String {
    format!(
        "<figure id=\"fig-{s}\" data-figure=\"{s}\">\n{svg}\n<figcaption>{c} · <a href=\"figures/{s}.svg\">SVG</a> · <a href=\"figures/{s}.png\">PNG</a></figcaption>\n</figure>\n",
        s = escape(&f.stem),
        svg = inline_svg(&f.svg),
        c = escape(&f.caption)
    )
}

/// A `<details>` block with a summary line and HTML content.
pub fn details(summary: &str, inner: &str) -> String {
    format!("<details>\n<summary>{}</summary>\n{inner}</details>\n", escape(summary))
}

/// A key/value list (`<dl class="kv">`).
pub fn key_values<'a>(pairs: impl IntoIterator<Item = (&'a str, String)>) -> String {
    let items: String = pairs.into_iter().map(|(k, v)| format!("<dt>{}</dt><dd>{}</dd>\n", escape(k), escape(&v))).collect();
    format!("<dl class=\"kv\">\n{items}</dl>\n")
}
