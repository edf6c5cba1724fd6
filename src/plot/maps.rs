//! Heat maps of a design's operating map (the `maps` table): over the grid's tilt θ (or
//! target ideal ratio) × input torque, one pair of figures per input speed:
//!
//! - `performance`: efficiency [%], global slip cr [%] and the total loss (the sum of the
//!   `loss_*` columns, in their unit), each with its colour bar over the `ok` points;
//! - `losses`: each `loss_*` column's share of the total loss [%] on one 0–100 % scale.
//!
//! Points whose `status` is not `ok` (gross slip, infeasible geometry, no load, not
//! converged, and any status a later solver adds) are drawn as hatched cells in a colour
//! per status, named with their count in the legend; points whose `warnings` column (where
//! the table has one) is non-zero get a ring.

use super::common::{
    axis_label, chart, colorbar, e2s, legend, legend_height, mesh, title, ColorScale, DrawResult, Figure,
    Frame, Named, Swatch, LABEL_PX,
};
use super::select::{short_id, Chosen};
use super::table::{read_rows_for, Table};
use super::PlotError;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// The loss columns of `maps`, with the words the figures use.
pub const LOSSES: [(&str, &str); 4] = [
    ("loss_slip", "slip"),
    ("loss_side_slip", "side slip"),
    ("loss_spin", "spin"),
    ("loss_bearing", "bearing"),
];

/// The colours of a status region: known statuses first, others from a palette in the
/// order of their names.
pub fn status_swatch(status: &str, others: &[String]) -> Swatch {
    let (fill, line) = match status {
        "gross_slip" => (RGBColor(110, 110, 110), RGBColor(20, 20, 20)),
        "infeasible_geometry" => (RGBColor(196, 196, 196), RGBColor(80, 80, 80)),
        "no_load" => (RGBColor(236, 236, 236), RGBColor(140, 140, 140)),
        "not_converged" => (RGBColor(240, 168, 200), RGBColor(150, 40, 90)),
        other => {
            const PALETTE: [RGBColor; 5] = [
                RGBColor(250, 200, 150),
                RGBColor(160, 205, 240),
                RGBColor(200, 232, 165),
                RGBColor(228, 196, 240),
                RGBColor(245, 225, 140),
            ];
            let k = others.iter().position(|o| o == other).unwrap_or(0);
            (PALETTE[k % PALETTE.len()], RGBColor(70, 70, 70))
        }
    };
    Swatch::Hatched { fill, line }
}

/// One grid cell: the point's status, warnings and each panel's value.
#[derive(Debug, Clone, PartialEq)]
pub struct Cell {
    pub status: String,
    pub warnings: u32,
    pub values: Vec<Option<f64>>,
}

/// One heat panel: its title and the colour bar's label (with the unit).
#[derive(Debug, Clone)]
pub struct HeatPanel {
    pub title: String,
    pub bar_label: String,
    /// Fixed colour range; None: over the panel's ok cells.
    pub range: Option<(f64, f64)>,
}

/// Heat maps over one grid, side by side.
#[derive(Debug, Clone)]
pub struct MapFigure {
    pub title: String,
    pub x_desc: String,
    pub y_desc: String,
    /// Cell centres, increasing.
    pub xs: Vec<f64>,
    pub ys: Vec<f64>,
    /// Row-major: `cells[j * xs.len() + i]` at (xs[i], ys[j]); None: no point there.
    pub cells: Vec<Option<Cell>>,
    pub panels: Vec<HeatPanel>,
    /// Panels per row.
    pub cols: usize,
    pub size: (u32, u32),
}

/// Cell edges around increasing centres: midpoints, the ends half a spacing out.
pub fn edges(c: &[f64]) -> Vec<f64> {
    match c.len() {
        0 => vec![0.0, 1.0],
        1 => {
            let d = if c[0] == 0.0 { 0.5 } else { 0.05 * c[0].abs() };
            vec![c[0] - d, c[0] + d]
        }
        n => {
            let mut e = Vec::with_capacity(n + 1);
            e.push(c[0] - 0.5 * (c[1] - c[0]));
            for k in 1..n {
                e.push(0.5 * (c[k - 1] + c[k]));
            }
            e.push(c[n - 1] + 0.5 * (c[n - 1] - c[n - 2]));
            e
        }
    }
}

/// Sorted distinct finite values (equal within 1e-9 of the spread).
pub fn distinct(values: impl IntoIterator<Item = f64>) -> Vec<f64> {
    let mut v: Vec<f64> = values.into_iter().filter(|x| x.is_finite()).collect();
    v.sort_by(f64::total_cmp);
    let tol = 1e-9
        * v.last()
            .map_or(0.0, |l| l.abs())
            .max(v.first().map_or(0.0, |f| f.abs()))
            .max(1e-300);
    v.dedup_by(|a, b| (*a - *b).abs() <= tol);
    v
}

fn nearest(c: &[f64], x: f64) -> usize {
    match c.binary_search_by(|p| p.total_cmp(&x)) {
        Ok(i) => i,
        Err(i) => {
            if i == 0 {
                0
            } else if i >= c.len() {
                c.len() - 1
            } else if (x - c[i - 1]).abs() <= (c[i] - x).abs() {
                i - 1
            } else {
                i
            }
        }
    }
}

impl MapFigure {
    /// Statuses other than `ok` present, sorted, with their counts.
    pub fn status_counts(&self) -> Vec<(String, usize)> {
        let mut m = std::collections::BTreeMap::<String, usize>::new();
        for c in self.cells.iter().flatten() {
            if c.status != "ok" {
                *m.entry(c.status.clone()).or_default() += 1;
            }
        }
        m.into_iter().collect()
    }

    /// The legend: one entry per non-ok status, and warnings where any.
    pub fn legend_items(&self) -> Vec<(Swatch, String)> {
        let counts = self.status_counts();
        let total = self.cells.iter().flatten().count();
        let others: Vec<String> = counts.iter().map(|(s, _)| s.clone()).collect();
        let mut items: Vec<(Swatch, String)> = counts
            .iter()
            .map(|(s, n)| (status_swatch(s, &others), format!("{s} ({n} of {total} points)")))
            .collect();
        let warned = self.cells.iter().flatten().filter(|c| c.warnings != 0).count();
        if warned > 0 {
            items.push((
                Swatch::Ring(BLACK),
                format!("warnings ≠ 0 ({warned} of {total} points)"),
            ));
        }
        if items.is_empty() {
            items.push((
                Swatch::Hatched {
                    fill: WHITE,
                    line: WHITE,
                },
                format!("all {total} points ok"),
            ));
        }
        items
    }

    fn draw_panel<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        k: usize,
        others: &[String],
    ) -> DrawResult {
        let p = &self.panels[k];
        let (w, _) = area.dim_in_pixel();
        area.draw(&Text::new(p.title.clone(), (80, 4), ("sans-serif", LABEL_PX + 2)))
            .map_err(e2s)?;
        let bar_w = 118u32.min(w / 3);
        let (main, bar) = area.split_horizontally(w - bar_w);
        let frame = Frame {
            top: 28,
            right: 8,
            left_labels: 70,
            bottom_labels: 50,
        };
        let ex = edges(&self.xs);
        let ey = edges(&self.ys);
        let (x0, x1) = (ex[0], ex[ex.len() - 1]);
        let (y0, y1) = (ey[0], ey[ey.len() - 1]);
        let mut ch = chart(&main, frame, x0..x1, y0..y1)?;
        let ok_values = self
            .cells
            .iter()
            .flatten()
            .filter(|c| c.status == "ok")
            .filter_map(|c| c.values.get(k).copied().flatten());
        let scale = match p.range {
            Some((lo, hi)) => ColorScale { lo, hi, sqrt: false },
            None => ColorScale::over(ok_values),
        };
        let nx = self.xs.len();
        let ny = self.ys.len();
        // Inner cell edges overlap by about a pixel: no seams where a viewer antialiases.
        let (pw, ph) = ch.plotting_area().dim_in_pixel();
        let ox = (x1 - x0) / pw.max(1) as f64;
        let oy = (y1 - y0) / ph.max(1) as f64;
        let mut rects = Vec::new();
        let mut hatches = Vec::new();
        let mut rings = Vec::new();
        for (n, cell) in self.cells.iter().enumerate() {
            let Some(c) = cell else { continue };
            let (i, j) = (n % nx, n / nx);
            let r = [(ex[i], ey[j]), (ex[i + 1], ey[j + 1])];
            let fill = [
                r[0],
                (
                    if i + 1 < nx { ex[i + 1] + ox } else { ex[i + 1] },
                    if j + 1 < ny { ey[j + 1] + oy } else { ey[j + 1] },
                ),
            ];
            if c.status == "ok" {
                let col = match c.values.get(k).copied().flatten() {
                    Some(v) => scale.color(v),
                    None => WHITE,
                };
                rects.push(Rectangle::new(fill, col.filled()));
            } else if let Swatch::Hatched { fill: tint, line } = status_swatch(&c.status, others) {
                rects.push(Rectangle::new(fill, tint.filled()));
                hatches.push(PathElement::new(vec![r[0], r[1]], line.stroke_width(1)));
            }
            if c.warnings != 0 {
                rings.push((self.xs[i], self.ys[j]));
            }
        }
        ch.draw_series(rects).map_err(e2s)?;
        ch.draw_series(hatches).map_err(e2s)?;
        let cell_px = (pw as usize / nx.max(1)).min(ph as usize / ny.max(1));
        let radius = (cell_px as i32 / 4).clamp(2, 6);
        ch.draw_series(
            rings
                .into_iter()
                .map(|(x, y)| Circle::new((x, y), radius, BLACK.stroke_width(2))),
        )
        .map_err(e2s)?;
        mesh(&mut ch, Some(&self.x_desc), &self.y_desc, false)?;
        colorbar(&bar, &scale, &p.bar_label, frame.top, frame.bottom_labels + 4)
    }
}

impl Figure for MapFigure {
    fn size(&self) -> (u32, u32) {
        self.size
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        root.fill(&WHITE).map_err(e2s)?;
        let rest = title(root, &self.title)?;
        let items = self.legend_items();
        let lh = legend_height(&rest, &items, self.size.0);
        let (_, h) = rest.dim_in_pixel();
        let (body, leg) = rest.split_vertically(h.saturating_sub(lh));
        legend(&leg, &items)?;
        let others: Vec<String> = self.status_counts().into_iter().map(|(s, _)| s).collect();
        let cols = self.cols.max(1);
        let rows = self.panels.len().div_ceil(cols);
        for (k, area) in body
            .split_evenly((rows, cols))
            .iter()
            .enumerate()
            .take(self.panels.len())
        {
            self.draw_panel(area, k, &others)?;
        }
        Ok(())
    }
}

/// Map columns the figures read (others are not loaded).
pub const MAP_READ: &[&str] = &[
    "design_id",
    "theta_deg",
    "ratio_target",
    "input_torque",
    "input_speed",
    "status",
    "warnings",
    "efficiency",
    "cr",
    "loss_slip",
    "loss_side_slip",
    "loss_spin",
    "loss_bearing",
];

/// "12.5 rpm"-style speed text of an angular speed in rad/s.
fn rpm_text(w: f64) -> String {
    let rpm = crate::units::rad_s_to_rpm(w);
    if (rpm - rpm.round()).abs() < 0.05 {
        format!("{:.0}", rpm.round())
    } else {
        format!("{rpm:.1}")
    }
}

/// The label of a value that is dimensionless in the table and shown in percent.
fn percent_label(t: &Table, column: &str, words: &str) -> (String, f64) {
    match t.unit(column) {
        "-" | "" => (axis_label(words, "%"), 100.0),
        u => (axis_label(words, u), 1.0),
    }
}

/// The map figures of the chosen designs: for each design and input speed, the
/// `performance` and `losses` figures. `designs` is the designs table of `dir`.
pub fn map_figures(
    dir: &Path,
    designs: &Table,
    chosen: &[Chosen],
) -> Result<Vec<Named<MapFigure>>, PlotError> {
    let keys: Vec<(String, Option<u64>)> = chosen.iter().map(|c| (c.id.clone(), c.index)).collect();
    let chunk = designs.meta("chunk_designs").and_then(|s| s.parse().ok());
    let maps = read_rows_for(dir, "maps", &keys, chunk, Some(MAP_READ))?;
    let mut out = Vec::new();
    for c in chosen {
        out.extend(design_maps(dir, &maps, c)?);
    }
    Ok(out)
}

fn design_maps(dir: &Path, maps: &Table, c: &Chosen) -> Result<Vec<Named<MapFigure>>, PlotError> {
    let ids = maps.text("design_id").unwrap_or(&[]);
    let rows: Vec<usize> = (0..maps.rows)
        .filter(|&i| ids[i].as_deref() == Some(c.id.as_str()))
        .collect();
    if rows.is_empty() {
        return Err(PlotError::NoData {
            dir: dir.to_path_buf(),
            message: format!("maps/: no rows for design {}", c.id),
        });
    }
    let speed = maps.require_num("input_speed", "the maps")?;
    let torque = maps.require_num("input_torque", "the maps")?;
    let status = maps.text("status").unwrap_or(&[]);
    let warnings = maps.num("warnings");
    // Ratio grids have a target ratio; θ grids have NaN (None) there.
    let ratio_target = maps.num("ratio_target");
    let by_ratio = ratio_target.is_some_and(|r| rows.iter().any(|&i| r[i].is_some()));
    let (xcol, xwords) = if by_ratio {
        ("ratio_target", "target ideal ratio Y_E/Y_S")
    } else {
        ("theta_deg", "roller tilt θ")
    };
    let xv = maps.require_num(xcol, "the maps' x axis")?;
    let x_desc = axis_label(xwords, maps.unit(xcol));
    let y_desc = axis_label("input torque, one cavity", maps.unit("input_torque"));
    let (eff_label, eff_k) = percent_label(maps, "efficiency", "efficiency");
    let (cr_label, cr_k) = percent_label(maps, "cr", "global slip cr");
    let losses: Vec<(&str, &str)> = LOSSES
        .iter()
        .copied()
        .filter(|(n, _)| maps.num(n).is_some())
        .collect();
    let loss_unit = losses.first().map_or("W", |(n, _)| maps.unit(n)).to_string();
    let speeds = distinct(rows.iter().filter_map(|&i| speed[i]));
    let mut out = Vec::new();
    let head = c.label();
    for &w in &speeds {
        let here: Vec<usize> = rows
            .iter()
            .copied()
            .filter(|&i| speed[i].is_some_and(|s| (s - w).abs() <= 1e-9 * w.abs().max(1.0)))
            .collect();
        let xs = distinct(here.iter().filter_map(|&i| xv[i]));
        let ys = distinct(here.iter().filter_map(|&i| torque[i]));
        let grid = |value: &dyn Fn(usize) -> Vec<Option<f64>>| {
            let mut cells = vec![None; xs.len() * ys.len()];
            for &i in &here {
                let (Some(x), Some(y)) = (xv[i], torque[i]) else {
                    continue;
                };
                let n = nearest(&ys, y) * xs.len() + nearest(&xs, x);
                cells[n] = Some(Cell {
                    status: status
                        .get(i)
                        .cloned()
                        .flatten()
                        .unwrap_or_else(|| "unknown".into()),
                    warnings: warnings.and_then(|v| v[i]).map_or(0, |x| x as u32),
                    values: value(i),
                });
            }
            cells
        };
        let total = |i: usize| -> Option<f64> {
            if losses.is_empty() {
                return None;
            }
            losses.iter().map(|(n, _)| maps.num(n).and_then(|v| v[i])).sum()
        };
        let eff = maps.num("efficiency");
        let cr = maps.num("cr");
        let perf_cells = grid(&|i| {
            vec![
                eff.and_then(|v| v[i]).map(|x| x * eff_k),
                cr.and_then(|v| v[i]).map(|x| x * cr_k),
                total(i),
            ]
        });
        let speed_text = format!(
            "input speed {} rpm ({} {})",
            rpm_text(w),
            super::common::fmt_tick((w * 100.0).round() / 100.0),
            maps.unit("input_speed")
        );
        let stem = format!("map_{}_{}rpm", short_id(&c.id), rpm_text(w).replace('.', "_"));
        out.push(Named {
            stem: format!("{stem}_performance"),
            caption: format!(
                "Design {}: efficiency, global slip cr and total loss over {} × input torque at {}; \
                 hatched cells: points whose status is not ok.",
                c.id, xwords, speed_text
            ),
            figure: MapFigure {
                title: format!("{head} · {speed_text}"),
                x_desc: x_desc.clone(),
                y_desc: y_desc.clone(),
                xs: xs.clone(),
                ys: ys.clone(),
                cells: perf_cells,
                panels: vec![
                    HeatPanel {
                        title: "efficiency".into(),
                        bar_label: eff_label.clone(),
                        range: None,
                    },
                    HeatPanel {
                        title: "global slip cr = 1 − ratio/ratio_ideal".into(),
                        bar_label: cr_label.clone(),
                        range: None,
                    },
                    HeatPanel {
                        title: "total loss (one cavity)".into(),
                        bar_label: axis_label("total loss", &loss_unit),
                        range: None,
                    },
                ],
                cols: 3,
                size: (1650, 560),
            },
        });
        if !losses.is_empty() {
            let share_cells = grid(&|i| {
                let t = total(i).filter(|t| *t > 0.0);
                losses
                    .iter()
                    .map(|(n, _)| Some(100.0 * maps.num(n)?[i]? / t?))
                    .collect()
            });
            out.push(Named {
                stem: format!("{stem}_losses"),
                caption: format!(
                    "Design {}: share of each loss in the total loss over {} × input torque at {}.",
                    c.id, xwords, speed_text
                ),
                figure: MapFigure {
                    title: format!("{head} · loss split · {speed_text}"),
                    x_desc: x_desc.clone(),
                    y_desc: y_desc.clone(),
                    xs: xs.clone(),
                    ys: ys.clone(),
                    cells: share_cells,
                    panels: losses
                        .iter()
                        .map(|(n, words)| HeatPanel {
                            title: format!("{words} loss ({n}) / total loss"),
                            bar_label: axis_label("share of total loss", "%"),
                            range: Some((0.0, 100.0)),
                        })
                        .collect(),
                    cols: 2,
                    size: (1300, 980),
                },
            });
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn edges_around_centres() {
        assert_eq!(edges(&[0.0, 1.0, 3.0]), vec![-0.5, 0.5, 2.0, 4.0]);
        assert_eq!(edges(&[2.0]), vec![1.9, 2.1]);
        assert_eq!(edges(&[]), vec![0.0, 1.0]);
    }

    #[test]
    fn distinct_values_merge_rounding_noise() {
        assert_eq!(
            distinct([3.0, 1.0, 1.0 + 1e-13, f64::NAN, 2.0]),
            vec![1.0, 2.0, 3.0]
        );
        assert_eq!(nearest(&[1.0, 2.0, 3.0], 2.4), 1);
        assert_eq!(nearest(&[1.0, 2.0, 3.0], 9.0), 2);
    }

    #[test]
    fn legend_names_every_non_ok_status_and_warnings() {
        let cell = |s: &str, w| {
            Some(Cell {
                status: s.into(),
                warnings: w,
                values: vec![Some(1.0)],
            })
        };
        let f = MapFigure {
            title: String::new(),
            x_desc: String::new(),
            y_desc: String::new(),
            xs: vec![0.0, 1.0],
            ys: vec![0.0, 1.0],
            cells: vec![
                cell("ok", 0),
                cell("gross_slip", 0),
                cell("out_of_validity", 1),
                None,
            ],
            panels: vec![],
            cols: 1,
            size: (100, 100),
        };
        let names: Vec<String> = f.legend_items().into_iter().map(|(_, t)| t).collect();
        assert_eq!(
            names,
            [
                "gross_slip (1 of 3 points)",
                "out_of_validity (1 of 3 points)",
                "warnings ≠ 0 (1 of 3 points)"
            ]
        );
    }
}
