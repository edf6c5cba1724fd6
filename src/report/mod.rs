//! `tcvt report DIR`: one self-contained static HTML page about a sweep output folder.
//!
//! No network and no external file: the figures are inline SVG (the same drawings as
//! `tcvt plot`), the style is one `<style>` block and the script a few lines of vanilla JS
//! (click a column head of the top-designs table to sort it; `#sort=COLUMN:asc|desc` in the
//! URL sorts it on load; script errors are caught and written into `#js-errors`).
//!
//! Sections: provenance (the sweep file text, tcvt version, backend and adapter from the
//! Parquet key-value metadata), counts by status (designs, map points, launches),
//! the top designs table, the maps of the best designs, the design-space figures
//! (Pareto fronts, scatter matrix) and the launches of the top designs. docs/plots.md
//! lists which figures appear when.

use crate::output::OutputError;
use crate::plot::common::svg_string;
use crate::plot::designs::{matrix, scatter, varying_numeric_inputs, varying_text_inputs, Goal, ScatterSpec};
use crate::plot::launches::launch_figures;
use crate::plot::maps::map_figures;
use crate::plot::select::{choose, short_id, Chosen, Selection};
use crate::plot::table::{parquet_files, read_designs, Select, Table};
use crate::plot::{AnyFigure, Named, PlotError};
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    #[error(transparent)]
    Plot(#[from] PlotError),
    #[error(transparent)]
    Output(#[from] OutputError),
}

/// What the report shows.
#[derive(Debug, Clone)]
pub struct ReportOptions {
    /// Rows of the top-designs table.
    pub top: usize,
    /// Ranking column of designs.parquet.
    pub by: String,
    /// Smallest first (e.g. fuel) instead of largest first.
    pub ascending: bool,
    /// How many of the top designs get their map figures.
    pub map_designs: usize,
    /// How many of the top designs get their launches drawn.
    pub launch_designs: usize,
}

impl Default for ReportOptions {
    fn default() -> Self {
        ReportOptions {
            top: 10,
            by: "efficiency_best".into(),
            ascending: false,
            map_designs: 2,
            launch_designs: 3,
        }
    }
}

/// A built report.
#[derive(Debug, Clone)]
pub struct Report {
    pub html: String,
    /// `<figure>` elements (each one inline SVG).
    pub figures: usize,
    /// Rows of the top-designs table.
    pub table_rows: usize,
}

pub fn escape(s: &str) -> String {
    let mut o = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => o.push_str("&amp;"),
            '<' => o.push_str("&lt;"),
            '>' => o.push_str("&gt;"),
            '"' => o.push_str("&quot;"),
            '\'' => o.push_str("&#39;"),
            c => o.push(c),
        }
    }
    o
}

const STYLE: &str = r#"
body { font-family: "DejaVu Sans", Verdana, sans-serif; margin: 24px auto; max-width: 1400px; color: #1a1a1a; padding: 0 16px; }
h1 { font-size: 26px; margin-bottom: 4px; }
h2 { font-size: 20px; border-bottom: 1px solid #ccc; padding-bottom: 4px; margin-top: 36px; }
table { border-collapse: collapse; font-size: 13px; margin: 8px 0; }
th, td { border: 1px solid #d0d0d0; padding: 3px 8px; text-align: left; vertical-align: top; }
th { background: #f0f0f0; }
td.num { text-align: right; font-variant-numeric: tabular-nums; }
table.sortable th { cursor: pointer; user-select: none; }
table.sortable th[aria-sort="ascending"]::after { content: " \25B2"; }
table.sortable th[aria-sort="descending"]::after { content: " \25BC"; }
pre { background: #f7f7f7; border: 1px solid #ddd; padding: 8px; overflow: auto; font-size: 12px; max-height: 480px; }
figure.fig { margin: 18px 0; }
figure.fig svg { width: 100%; height: auto; border: 1px solid #e4e4e4; }
figcaption { font-size: 13px; color: #444; margin-top: 4px; }
.counts { display: flex; flex-wrap: wrap; gap: 24px; }
#js-errors:empty { display: none; }
#js-errors { color: #a00; }
"#;

/// Catches script errors (and console.error) into `#js-errors`, before anything else runs.
const ERROR_CATCHER: &str = r#"
window.__tcvtErrors = [];
function __tcvtReport(msg) {
  window.__tcvtErrors.push(String(msg));
  var el = document.getElementById("js-errors");
  if (el) { el.textContent = window.__tcvtErrors.join("\n"); }
}
window.addEventListener("error", function (e) { __tcvtReport("error: " + e.message); });
window.addEventListener("unhandledrejection", function (e) { __tcvtReport("unhandled rejection: " + e.reason); });
(function () {
  var orig = console.error;
  console.error = function () { __tcvtReport("console.error: " + Array.prototype.join.call(arguments, " ")); orig.apply(console, arguments); };
})();
"#;

/// Sortable tables: click a head; `#sort=COLUMN:asc|desc` sorts on load.
const SORT_JS: &str = r#"
(function () {
  function key(cell, numeric) {
    var v = cell.getAttribute("data-v");
    if (v === null) { v = cell.textContent; }
    if (numeric) { var x = parseFloat(v); return isNaN(x) ? null : x; }
    return v === "" ? null : v;
  }
  function sortBy(table, col, dir) {
    var head = table.tHead.rows[0].cells;
    var numeric = head[col].getAttribute("data-type") === "num";
    var body = table.tBodies[0];
    var rows = Array.prototype.slice.call(body.rows);
    rows.sort(function (a, b) {
      var x = key(a.cells[col], numeric), y = key(b.cells[col], numeric);
      if (x === null && y === null) { return 0; }
      if (x === null) { return 1; }
      if (y === null) { return -1; }
      var c = numeric ? x - y : String(x).localeCompare(String(y));
      return dir === "asc" ? c : -c;
    });
    rows.forEach(function (r) { body.appendChild(r); });
    for (var i = 0; i < head.length; i++) { head[i].removeAttribute("aria-sort"); }
    head[col].setAttribute("aria-sort", dir === "asc" ? "ascending" : "descending");
  }
  var tables = document.querySelectorAll("table.sortable");
  Array.prototype.forEach.call(tables, function (table) {
    var head = table.tHead.rows[0].cells;
    Array.prototype.forEach.call(head, function (th, col) {
      th.addEventListener("click", function () {
        sortBy(table, col, th.getAttribute("aria-sort") === "ascending" ? "desc" : "asc");
      });
    });
  });
  var m = /sort=([^:&]+):(asc|desc)/.exec(decodeURIComponent(window.location.hash));
  if (m) {
    Array.prototype.forEach.call(tables, function (table) {
      var head = table.tHead.rows[0].cells;
      for (var i = 0; i < head.length; i++) {
        if (head[i].getAttribute("data-col") === m[1]) { sortBy(table, i, m[2]); }
      }
    });
  }
  document.body.setAttribute("data-ready", "1");
})();
"#;

/// Count of each text value of a column (nulls as "null").
fn counts(values: &[Option<String>]) -> BTreeMap<String, usize> {
    let mut m = BTreeMap::new();
    for v in values {
        *m.entry(v.clone().unwrap_or_else(|| "null".into())).or_insert(0) += 1;
    }
    m
}

fn counts_table(out: &mut String, title: &str, m: &BTreeMap<String, usize>, extra: &[(String, usize)]) {
    let total: usize = m.values().sum();
    let _ = write!(
        out,
        "<table class=\"counts-table\"><thead><tr><th>{}</th><th>count</th><th>share</th></tr></thead><tbody>",
        escape(title)
    );
    for (k, n) in m
        .iter()
        .map(|(k, n)| (k.clone(), *n))
        .chain(extra.iter().cloned())
    {
        let share = if total > 0 {
            100.0 * n as f64 / total as f64
        } else {
            0.0
        };
        let _ = write!(
            out,
            "<tr><td>{}</td><td class=\"num\">{n}</td><td class=\"num\">{share:.1} %</td></tr>",
            escape(&k)
        );
    }
    let _ = write!(out, "</tbody></table>");
}

/// Statuses (and warnings) of every map point, reading only those columns.
fn map_counts(dir: &Path) -> Result<(BTreeMap<String, usize>, Option<usize>), PlotError> {
    let mut m = BTreeMap::new();
    let mut warned: Option<usize> = None;
    let cols = ["status", "warnings"];
    for f in parquet_files(&dir.join("maps")) {
        let t = Table::read(
            &f,
            Select {
                columns: Some(&cols),
                rows_where: None,
            },
        )?;
        if let Some(s) = t.text("status") {
            for (k, n) in counts(s) {
                *m.entry(k).or_insert(0) += n;
            }
        }
        if let Some(w) = t.num("warnings") {
            *warned.get_or_insert(0) += w.iter().filter(|x| x.is_some_and(|x| x != 0.0)).count();
        }
    }
    Ok((m, warned))
}

/// Launch names whose `{L}_status` column says some design ran it.
fn launches_run(designs: &Table) -> Vec<String> {
    designs
        .columns
        .iter()
        .filter_map(|c| {
            let l = c.name.strip_suffix("_status")?;
            let v = designs.text(&c.name)?;
            v.iter()
                .flatten()
                .any(|s| s != "not_requested")
                .then(|| l.to_string())
        })
        .collect()
}

/// Columns of the top-designs table: ids, the varying inputs, then the results.
fn table_columns(designs: &Table, launches: &[String], by: &str) -> Vec<String> {
    let mut cols = vec!["design_id".to_string()];
    cols.extend(varying_text_inputs(designs));
    cols.extend(varying_numeric_inputs(designs));
    for c in [
        "status",
        "points_ok",
        "points",
        "efficiency_best",
        "efficiency_mean",
        "cr_min",
        "cr_max",
        "ratio_min",
        "ratio_max",
        "p0_max",
        "film_min",
    ] {
        cols.push(c.to_string());
    }
    for l in launches {
        for m in [
            "status",
            "motor_energy_j",
            "fuel_g",
            "time_to_100_kmh_s",
            "cvt_efficiency_mean",
        ] {
            cols.push(format!("{l}_{m}"));
        }
    }
    if !cols.iter().any(|c| c == by) {
        cols.push(by.to_string());
    }
    let mut seen = std::collections::HashSet::new();
    cols.into_iter()
        .filter(|c| designs.column(c).is_some() && seen.insert(c.clone()))
        .collect()
}

fn top_table(out: &mut String, designs: &Table, chosen: &[Chosen], cols: &[String]) {
    let _ = write!(out, "<table id=\"top-designs\" class=\"sortable\"><thead><tr><th data-col=\"rank\" data-type=\"num\">rank</th>");
    for c in cols {
        let col = designs.column(c).expect("table_columns keeps existing columns");
        let _ = write!(
            out,
            "<th data-col=\"{}\" data-type=\"{}\" title=\"{}\">{}</th>",
            escape(c),
            if col.is_numeric() { "num" } else { "text" },
            escape(&col.description),
            escape(&designs.label(c))
        );
    }
    let _ = write!(out, "</tr></thead><tbody>");
    for ch in chosen {
        let _ = write!(out, "<tr><td class=\"num\" data-v=\"{0}\">{0}</td>", ch.rank);
        for c in cols {
            let col = designs.column(c).expect("kept");
            let text = col.display(ch.row);
            if col.is_numeric() {
                let raw = designs
                    .num(c)
                    .and_then(|v| v[ch.row])
                    .map_or(String::new(), |v| v.to_string());
                let _ = write!(
                    out,
                    "<td class=\"num\" data-v=\"{}\">{}</td>",
                    escape(&raw),
                    escape(&text)
                );
            } else {
                let _ = write!(out, "<td>{}</td>", escape(&text));
            }
        }
        let _ = write!(out, "</tr>");
    }
    let _ = write!(out, "</tbody></table>");
}

fn figure_html(out: &mut String, f: &Named<AnyFigure>) -> Result<(), PlotError> {
    let svg = svg_string(&f.figure)?;
    let _ = writeln!(
        out,
        "<figure class=\"fig\" id=\"fig-{}\">{}<figcaption>{}</figcaption></figure>",
        escape(&f.stem),
        svg,
        escape(&f.caption)
    );
    Ok(())
}

/// The design-space figures the report shows (see docs/plots.md).
pub fn design_space_figures(
    designs: &Table,
    by: &str,
    launches: &[String],
) -> Result<Vec<Named<AnyFigure>>, PlotError> {
    let text = varying_text_inputs(designs);
    let color = text
        .iter()
        .find(|c| c.as_str() == "placement")
        .or(text.first())
        .map(|s| s.as_str());
    let mut out = Vec::new();
    let result = if designs.num(by).is_some() {
        by
    } else {
        "efficiency_best"
    };
    if designs.num("geometry_cavity_radius").is_some() && designs.num(result).is_some() {
        out.push(
            scatter(
                designs,
                &ScatterSpec {
                    x: "geometry_cavity_radius",
                    y: result,
                    color,
                    pareto: Some((Goal::Min, Goal::Max)),
                },
            )?
            .map(AnyFigure::Scatter),
        );
    }
    for l in launches {
        let (x, y) = (format!("{l}_fuel_g"), format!("{l}_motor_energy_j"));
        if designs.num(&x).is_some() && designs.num(&y).is_some() {
            out.push(
                scatter(
                    designs,
                    &ScatterSpec {
                        x: &x,
                        y: &y,
                        color,
                        pareto: Some((Goal::Min, Goal::Min)),
                    },
                )?
                .map(AnyFigure::Scatter),
            );
        }
    }
    let inputs = varying_numeric_inputs(designs);
    if !inputs.is_empty() && designs.num(result).is_some() {
        out.push(matrix(designs, &inputs, result, color)?.map(AnyFigure::Matrix));
    }
    Ok(out)
}

/// Build the report of the sweep output folder `dir`.
pub fn build(dir: &Path, opts: &ReportOptions) -> Result<Report, ReportError> {
    let designs = read_designs(dir)?;
    let top = choose(
        &designs,
        dir,
        &Selection::Best {
            n: opts.top.max(1),
            by: opts.by.clone(),
            ascending: opts.ascending,
        },
    )?;
    let launches = launches_run(&designs);
    let meta = |k: &str| designs.meta(k).unwrap_or("—").to_string();
    let name = meta("sweep_name");
    let mut h = String::new();
    let _ = writeln!(
        h,
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\
         <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\
         <title>tcvt report: {}</title><script>{ERROR_CATCHER}</script><style>{STYLE}</style></head><body>",
        escape(&name)
    );
    let _ = writeln!(
        h,
        "<h1>Sweep <code>{}</code></h1><p>{} designs, {} ranked by <code>{}</code> ({}). \
         Generated by tcvt {} from <code>{}</code>.</p>",
        escape(&name),
        designs.rows,
        top.len(),
        escape(&opts.by),
        if opts.ascending {
            "smallest first"
        } else {
            "largest first"
        },
        env!("CARGO_PKG_VERSION"),
        escape(&dir.display().to_string())
    );
    // Provenance.
    let _ = write!(
        h,
        "<section id=\"provenance\"><h2>Provenance</h2><table class=\"kv\"><tbody>"
    );
    for (label, key) in [
        ("sweep name", "sweep_name"),
        ("sweep file", "sweep_file"),
        ("sweep hash", "sweep_hash"),
        ("tcvt version (sweep)", "tcvt_version"),
        ("backend", "backend"),
        ("adapter", "adapter"),
        ("designs in the sweep", "sweep_designs"),
        ("designs per chunk", "chunk_designs"),
        ("launches", "launches"),
    ] {
        let _ = write!(
            h,
            "<tr><th>{}</th><td id=\"prov-{}\">{}</td></tr>",
            escape(label),
            escape(key),
            escape(&meta(key))
        );
    }
    let _ = writeln!(
        h,
        "</tbody></table><details open><summary>Sweep file text</summary><pre id=\"sweep-text\">{}</pre></details></section>",
        escape(designs.meta("sweep_text").unwrap_or("(not recorded)"))
    );
    // Counts by status.
    let _ = write!(
        h,
        "<section id=\"status\"><h2>Counts by status</h2><div class=\"counts\">"
    );
    if let Some(s) = designs.text("status") {
        counts_table(&mut h, "design status", &counts(s), &[]);
    }
    let (mc, warned) = map_counts(dir)?;
    let extra: Vec<(String, usize)> = warned
        .map(|n| ("warnings ≠ 0 (any status)".to_string(), n))
        .into_iter()
        .collect();
    counts_table(&mut h, "map point status", &mc, &extra);
    for l in &launches {
        if let Some(s) = designs.text(&format!("{l}_status")) {
            counts_table(&mut h, &format!("launch {l} status"), &counts(s), &[]);
        }
    }
    let _ = writeln!(h, "</div></section>");
    // Top designs.
    let cols = table_columns(&designs, &launches, &opts.by);
    let _ = write!(
        h,
        "<section id=\"top\"><h2>Top {} designs by <code>{}</code></h2>\
         <p>Click a column head to sort. Units in brackets; descriptions on hover.</p>",
        top.len(),
        escape(&opts.by)
    );
    top_table(&mut h, &designs, &top, &cols);
    let _ = writeln!(h, "</section>");
    let mut figures = 0;
    // Maps.
    let map_chosen: Vec<Chosen> = top.iter().take(opts.map_designs).cloned().collect();
    let maps = map_figures(dir, &designs, &map_chosen)?;
    let _ = write!(
        h,
        "<section id=\"figures-maps\"><h2>Maps of the best {} designs</h2><p>{}</p>",
        map_chosen.len(),
        escape(
            &map_chosen
                .iter()
                .map(|c| format!("{} = design {}", short_id(&c.id), c.id))
                .collect::<Vec<_>>()
                .join("; ")
        )
    );
    for f in maps {
        figure_html(&mut h, &f.map(AnyFigure::Map))?;
        figures += 1;
    }
    let _ = writeln!(h, "</section>");
    // Design space.
    let _ = write!(h, "<section id=\"figures-designs\"><h2>Design space</h2>");
    for f in design_space_figures(&designs, &opts.by, &launches)? {
        figure_html(&mut h, &f)?;
        figures += 1;
    }
    let _ = writeln!(h, "</section>");
    // Launches.
    let launch_chosen: Vec<Chosen> = top.iter().take(opts.launch_designs).cloned().collect();
    let lf = launch_figures(dir, &designs, &launch_chosen)?;
    if !lf.is_empty() {
        let _ = write!(
            h,
            "<section id=\"figures-launches\"><h2>Launches of the top {} designs</h2>",
            launch_chosen.len()
        );
        for f in lf {
            figure_html(&mut h, &f.map(AnyFigure::Lines))?;
            figures += 1;
        }
        let _ = writeln!(h, "</section>");
    }
    let _ = writeln!(
        h,
        "<pre id=\"js-errors\"></pre><script>{SORT_JS}</script></body></html>"
    );
    Ok(Report {
        html: h,
        figures,
        table_rows: top.len(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn escapes_markup() {
        assert_eq!(escape("a<b & \"c\"'"), "a&lt;b &amp; &quot;c&quot;&#39;");
    }

    #[test]
    fn counts_null_separately() {
        let c = counts(&[Some("ok".into()), None, Some("ok".into())]);
        assert_eq!(c.get("ok"), Some(&2));
        assert_eq!(c.get("null"), Some(&1));
    }
}
