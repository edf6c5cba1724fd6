//! Design-space figures over `designs.parquet`: a scatter of any two numeric columns,
//! optionally coloured by a third (a text column gives one colour per value, e.g. the
//! placement; a numeric one a colour bar) and with the Pareto front of the two
//! objectives per colour group; and a scatter matrix of chosen inputs against one result.

use super::common::{
    chart, colorbar, e2s, finite_range, legend, legend_height, mesh, padded, series_color, title, ColorScale,
    DrawResult, Figure, Frame, Named, Swatch, LABEL_PX,
};
use super::table::{Table, Values};
use super::PlotError;
use plotters::coord::Shift;
use plotters::prelude::*;

/// Which way an objective is better.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Goal {
    Min,
    Max,
}

impl std::str::FromStr for Goal {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "min" => Ok(Goal::Min),
            "max" => Ok(Goal::Max),
            o => Err(format!("`{o}`: allowed values are min, max")),
        }
    }
}

impl Goal {
    pub fn as_str(self) -> &'static str {
        match self {
            Goal::Min => "min",
            Goal::Max => "max",
        }
    }
    fn key(self, v: f64) -> f64 {
        match self {
            Goal::Min => v,
            Goal::Max => -v,
        }
    }
}

/// Indices of the non-dominated points (no other point is at least as good in both
/// objectives and better in one), in increasing order of x. Equal points stay together.
pub fn pareto_front(points: &[(f64, f64)], gx: Goal, gy: Goal) -> Vec<usize> {
    let mut order: Vec<usize> = (0..points.len())
        .filter(|&i| points[i].0.is_finite() && points[i].1.is_finite())
        .collect();
    let k = |i: usize| (gx.key(points[i].0), gy.key(points[i].1));
    order.sort_by(|&a, &b| {
        let (ka, kb) = (k(a), k(b));
        ka.0.total_cmp(&kb.0).then(ka.1.total_cmp(&kb.1))
    });
    let mut front: Vec<usize> = Vec::new();
    let mut best: Option<(f64, f64)> = None;
    for i in order {
        let (a, b) = k(i);
        match best {
            None => {
                front.push(i);
                best = Some((a, b));
            }
            Some((ba, bb)) => {
                if b < bb {
                    front.push(i);
                    best = Some((a, b));
                } else if a == ba && b == bb {
                    front.push(i);
                }
            }
        }
    }
    front.sort_by(|&a, &b| points[a].0.total_cmp(&points[b].0));
    front
}

/// How points are coloured.
#[derive(Debug, Clone)]
pub enum ColorBy {
    None,
    /// One colour per distinct value of a text (or few-valued) column.
    Category {
        column: String,
        names: Vec<String>,
        /// Per point: index into `names`.
        of: Vec<usize>,
    },
    /// A colour bar over a numeric column.
    Value {
        label: String,
        scale: ColorScale,
        of: Vec<f64>,
    },
}

impl ColorBy {
    fn color(&self, i: usize) -> RGBColor {
        match self {
            ColorBy::None => series_color(0),
            ColorBy::Category { of, .. } => series_color(of[i]),
            ColorBy::Value { scale, of, .. } => scale.color(of[i]),
        }
    }

    fn groups(&self, n: usize) -> Vec<(Option<String>, Vec<usize>)> {
        match self {
            ColorBy::Category { names, of, .. } => names
                .iter()
                .enumerate()
                .map(|(g, name)| (Some(name.clone()), (0..n).filter(|&i| of[i] == g).collect()))
                .collect(),
            _ => vec![(None, (0..n).collect())],
        }
    }

    fn legend_items(&self) -> Vec<(Swatch, String)> {
        match self {
            ColorBy::Category { column, names, .. } => names
                .iter()
                .enumerate()
                .map(|(g, n)| (Swatch::Dot(series_color(g)), format!("{column} = {n}")))
                .collect(),
            _ => Vec::new(),
        }
    }
}

/// Most distinct values a category colouring takes.
pub const MAX_CATEGORIES: usize = 10;

/// Points where every column in `cols` has a value: (row indices).
fn complete_rows(t: &Table, cols: &[&[Option<f64>]], extra: Option<&str>) -> Vec<usize> {
    (0..t.rows)
        .filter(|&i| cols.iter().all(|c| c[i].is_some()))
        .filter(|&i| match extra.and_then(|e| t.column(e)) {
            Some(c) => match &c.values {
                Values::Num(v) => v[i].is_some(),
                Values::Text(v) => v[i].is_some(),
            },
            None => true,
        })
        .collect()
}

fn color_by(t: &Table, column: Option<&str>, rows: &[usize]) -> Result<ColorBy, PlotError> {
    let Some(name) = column else {
        return Ok(ColorBy::None);
    };
    let c = t.require(name)?;
    let distinct_text = |vals: Vec<String>| -> Result<ColorBy, PlotError> {
        let mut names = vals.clone();
        names.sort();
        names.dedup();
        if names.len() > MAX_CATEGORIES {
            return Err(PlotError::BadArgument {
                what: "--color",
                message: format!(
                    "`{name}` holds {} distinct texts; colouring by text takes at most {MAX_CATEGORIES} \
                     (e.g. placement, lubricant_preset)",
                    names.len()
                ),
            });
        }
        let of = vals
            .iter()
            .map(|v| names.iter().position(|n| n == v).unwrap_or(0))
            .collect();
        Ok(ColorBy::Category {
            column: name.to_string(),
            names,
            of,
        })
    };
    match &c.values {
        Values::Text(v) => distinct_text(rows.iter().map(|&i| v[i].clone().unwrap_or_default()).collect()),
        Values::Num(v) => {
            let of: Vec<f64> = rows.iter().map(|&i| v[i].unwrap_or(f64::NAN)).collect();
            Ok(ColorBy::Value {
                label: t.label(name),
                scale: ColorScale::over(of.iter().copied()),
                of,
            })
        }
    }
}

/// A scatter (and Pareto fronts) of one pair of columns.
#[derive(Debug, Clone)]
pub struct ScatterFigure {
    pub title: String,
    pub note: String,
    pub x_desc: String,
    pub y_desc: String,
    pub points: Vec<(f64, f64)>,
    pub color: ColorBy,
    /// Per colour group (or all points): the front's point indices in x order.
    pub fronts: Vec<Vec<usize>>,
    pub goals: Option<(Goal, Goal)>,
    pub size: (u32, u32),
}

/// What a scatter shows.
#[derive(Debug, Clone, Copy)]
pub struct ScatterSpec<'a> {
    pub x: &'a str,
    pub y: &'a str,
    pub color: Option<&'a str>,
    /// Pareto front with these goals for x and y.
    pub pareto: Option<(Goal, Goal)>,
}

pub fn scatter(t: &Table, spec: &ScatterSpec) -> Result<Named<ScatterFigure>, PlotError> {
    let xv = t.require_num(spec.x, "--x")?;
    let yv = t.require_num(spec.y, "--y")?;
    let rows = complete_rows(t, &[xv, yv], spec.color);
    let points: Vec<(f64, f64)> = rows.iter().map(|&i| (xv[i].unwrap(), yv[i].unwrap())).collect();
    let color = color_by(t, spec.color, &rows)?;
    let fronts = match spec.pareto {
        Some((gx, gy)) => color
            .groups(points.len())
            .into_iter()
            .map(|(_, idx)| {
                let sub: Vec<(f64, f64)> = idx.iter().map(|&i| points[i]).collect();
                pareto_front(&sub, gx, gy).into_iter().map(|k| idx[k]).collect()
            })
            .collect(),
        None => Vec::new(),
    };
    let left_out = t.rows - rows.len();
    let mut note = format!("{} designs", rows.len());
    if left_out > 0 {
        note.push_str(&format!(" ({left_out} without a value left out)"));
    }
    let mut title = format!("{} vs {}", spec.y, spec.x);
    let mut stem = format!("designs_{}_vs_{}", spec.y, spec.x);
    if let Some((gx, gy)) = spec.pareto {
        title = format!(
            "Pareto front: {} ({}) vs {} ({})",
            spec.y,
            gy.as_str(),
            spec.x,
            gx.as_str()
        );
        stem = format!("pareto_{}_vs_{}", spec.y, spec.x);
        if let ColorBy::Category { column, .. } = &color {
            title.push_str(&format!(", per {column}"));
        }
    }
    if let Some(c) = spec.color {
        stem.push_str(&format!("_by_{c}"));
    }
    let caption = format!(
        "{title}: {note}{}.",
        if spec.pareto.is_some() {
            "; large ringed points and the line: the designs no other design beats in both"
        } else {
            ""
        }
    );
    Ok(Named {
        stem,
        caption,
        figure: ScatterFigure {
            title,
            note,
            x_desc: t.label(spec.x),
            y_desc: t.label(spec.y),
            points,
            color,
            fronts,
            goals: spec.pareto,
            size: (1100, 760),
        },
    })
}

fn scatter_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    x_desc: &str,
    y_desc: &str,
    points: &[(f64, f64)],
    color: &ColorBy,
    fronts: &[Vec<usize>],
) -> DrawResult {
    let (xl, xh) = finite_range(points.iter().map(|p| p.0)).unwrap_or((0.0, 1.0));
    let (yl, yh) = finite_range(points.iter().map(|p| p.1)).unwrap_or((0.0, 1.0));
    let mut ch = chart(area, Frame::default(), padded(xl, xh, 0.05), padded(yl, yh, 0.07))?;
    mesh(&mut ch, Some(x_desc), y_desc, true)?;
    let on_front: std::collections::HashSet<usize> = fronts.iter().flatten().copied().collect();
    let faded = !fronts.is_empty();
    ch.draw_series(
        points
            .iter()
            .enumerate()
            .filter(|(i, _)| !on_front.contains(i))
            .map(|(i, p)| {
                let c = color.color(i);
                Circle::new(*p, 4, c.mix(if faded { 0.35 } else { 0.8 }).filled())
            }),
    )
    .map_err(e2s)?;
    for f in fronts {
        let col = f.first().map_or(BLACK, |&i| color.color(i));
        let line_col = if matches!(color, ColorBy::Value { .. }) {
            BLACK
        } else {
            col
        };
        ch.draw_series(LineSeries::new(
            f.iter().map(|&i| points[i]),
            line_col.stroke_width(2),
        ))
        .map_err(e2s)?;
        ch.draw_series(
            f.iter()
                .map(|&i| Circle::new(points[i], 6, color.color(i).filled())),
        )
        .map_err(e2s)?;
        ch.draw_series(
            f.iter()
                .map(|&i| Circle::new(points[i], 6, BLACK.stroke_width(1))),
        )
        .map_err(e2s)?;
    }
    Ok(())
}

/// Split off a colour bar on the right when colouring by value.
fn with_colorbar<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    color: &ColorBy,
) -> Result<DrawingArea<DB, Shift>, String> {
    if let ColorBy::Value { label, scale, .. } = color {
        let (w, _) = area.dim_in_pixel();
        let (main, bar) = area.split_horizontally(w.saturating_sub(120));
        colorbar(
            &bar,
            scale,
            label,
            Frame::default().top,
            Frame::default().bottom_labels + 4,
        )?;
        Ok(main)
    } else {
        Ok(area.clone())
    }
}

impl Figure for ScatterFigure {
    fn size(&self) -> (u32, u32) {
        self.size
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        root.fill(&WHITE).map_err(e2s)?;
        let rest = title(root, &format!("{} · {}", self.title, self.note))?;
        let mut items = self.color.legend_items();
        if let Some((gx, gy)) = self.goals {
            items.push((
                Swatch::Line(BLACK),
                format!("Pareto front (x {}, y {})", gx.as_str(), gy.as_str()),
            ));
        }
        let lh = legend_height(&rest, &items, self.size.0);
        let (leg, rest) = rest.split_vertically(lh);
        legend(&leg, &items)?;
        let main = with_colorbar(&rest, &self.color)?;
        scatter_panel(
            &main,
            &self.x_desc,
            &self.y_desc,
            &self.points,
            &self.color,
            &self.fronts,
        )
    }
}

/// Chosen inputs (one panel each) against one result, coloured alike.
#[derive(Debug, Clone)]
pub struct MatrixFigure {
    pub title: String,
    pub y_desc: String,
    /// Per panel: x label and points.
    pub panels: Vec<(String, Vec<(f64, f64)>)>,
    pub color: ColorBy,
    pub cols: usize,
    pub size: (u32, u32),
}

impl Figure for MatrixFigure {
    fn size(&self) -> (u32, u32) {
        self.size
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        root.fill(&WHITE).map_err(e2s)?;
        let rest = title(root, &self.title)?;
        let items = self.color.legend_items();
        let lh = legend_height(&rest, &items, self.size.0);
        let (leg, rest) = rest.split_vertically(lh);
        legend(&leg, &items)?;
        let main = with_colorbar(&rest, &self.color)?;
        let cols = self.cols.max(1);
        let rows = self.panels.len().div_ceil(cols).max(1);
        for (area, (x_desc, pts)) in main.split_evenly((rows, cols)).iter().zip(&self.panels) {
            scatter_panel(area, x_desc, &self.y_desc, pts, &self.color, &[])?;
        }
        if self.panels.is_empty() {
            main.draw(&Text::new(
                "no input varies in this sweep".to_string(),
                (40, 40),
                ("sans-serif", LABEL_PX),
            ))
            .map_err(e2s)?;
        }
        Ok(())
    }
}

/// The input columns of `designs`: those before `status` (the sweep's design fields,
/// motor and placement), without the ids.
pub fn input_columns(t: &Table) -> Vec<String> {
    let end = t
        .columns
        .iter()
        .position(|c| c.name == "status")
        .unwrap_or(t.columns.len());
    t.columns[..end]
        .iter()
        .map(|c| c.name.clone())
        .filter(|n| !matches!(n.as_str(), "design_id" | "cavity_id" | "design_index"))
        .collect()
}

/// Number of distinct values of a column (nulls left out).
pub fn distinct_count(t: &Table, name: &str) -> usize {
    match t.column(name).map(|c| &c.values) {
        Some(Values::Num(v)) => {
            let mut x: Vec<u64> = v.iter().flatten().map(|f| f.to_bits()).collect();
            x.sort_unstable();
            x.dedup();
            x.len()
        }
        Some(Values::Text(v)) => v
            .iter()
            .flatten()
            .collect::<std::collections::BTreeSet<_>>()
            .len(),
        None => 0,
    }
}

/// Numeric inputs that take more than one value in this sweep (the swept axes).
pub fn varying_numeric_inputs(t: &Table) -> Vec<String> {
    input_columns(t)
        .into_iter()
        .filter(|n| t.num(n).is_some() && distinct_count(t, n) > 1)
        .collect()
}

/// Text inputs that take 2..=MAX_CATEGORIES values (e.g. placement): colourings.
pub fn varying_text_inputs(t: &Table) -> Vec<String> {
    input_columns(t)
        .into_iter()
        .filter(|n| t.text(n).is_some() && (2..=MAX_CATEGORIES).contains(&distinct_count(t, n)))
        .collect()
}

/// Scatter matrix: each of `inputs` against `result`, coloured by `color`.
pub fn matrix(
    t: &Table,
    inputs: &[String],
    result: &str,
    color: Option<&str>,
) -> Result<Named<MatrixFigure>, PlotError> {
    let yv = t.require_num(result, "--result")?;
    let mut cols: Vec<&[Option<f64>]> = vec![yv];
    for n in inputs {
        cols.push(t.require_num(n, "--inputs")?);
    }
    let rows = complete_rows(t, &cols, color);
    let color_by = color_by(t, color, &rows)?;
    let panels: Vec<(String, Vec<(f64, f64)>)> = inputs
        .iter()
        .zip(&cols[1..])
        .map(|(n, xv)| {
            (
                t.label(n),
                rows.iter().map(|&i| (xv[i].unwrap(), yv[i].unwrap())).collect(),
            )
        })
        .collect();
    let ncols = inputs.len().clamp(1, 3);
    let nrows = inputs.len().div_ceil(3).max(1) as u32;
    let extra = if matches!(color_by, ColorBy::Value { .. }) {
        120
    } else {
        0
    };
    let title = format!("{result} against the swept inputs ({} designs)", rows.len());
    let mut stem = format!("matrix_{result}");
    if let Some(c) = color {
        stem.push_str(&format!("_by_{c}"));
    }
    Ok(Named {
        stem,
        caption: format!(
            "Scatter matrix: {result} against {}.",
            if inputs.is_empty() {
                "no input (none varies)".to_string()
            } else {
                inputs.join(", ")
            }
        ),
        figure: MatrixFigure {
            title,
            y_desc: t.label(result),
            panels,
            color: color_by,
            cols: ncols,
            size: (ncols as u32 * 520 + extra, nrows * 420 + 90),
        },
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn dominated(p: (f64, f64), q: (f64, f64), gx: Goal, gy: Goal) -> bool {
        let (px, py, qx, qy) = (gx.key(p.0), gy.key(p.1), gx.key(q.0), gy.key(q.1));
        qx <= px && qy <= py && (qx < px || qy < py)
    }

    #[test]
    fn front_of_a_small_set() {
        let pts = [(1.0, 1.0), (2.0, 3.0), (3.0, 2.0), (0.5, 0.2), (2.0, 3.0)];
        // x small and y large are better.
        assert_eq!(pareto_front(&pts, Goal::Min, Goal::Max), vec![3, 0, 1, 4]);
        assert_eq!(pareto_front(&pts, Goal::Max, Goal::Max), vec![1, 4, 2]);
        assert_eq!(pareto_front(&pts, Goal::Min, Goal::Min), vec![3]);
        assert!(pareto_front(&[], Goal::Min, Goal::Min).is_empty());
    }

    proptest! {
        /// The front is exactly the set of points no other point dominates.
        #[test]
        fn front_equals_brute_force(
            pts in proptest::collection::vec((0u8..8, 0u8..8), 0..40),
            gx in prop_oneof![Just(Goal::Min), Just(Goal::Max)],
            gy in prop_oneof![Just(Goal::Min), Just(Goal::Max)],
        ) {
            let pts: Vec<(f64, f64)> = pts.into_iter().map(|(a, b)| (a as f64, b as f64)).collect();
            let mut got = pareto_front(&pts, gx, gy);
            got.sort_unstable();
            let want: Vec<usize> = (0..pts.len())
                .filter(|&i| !pts.iter().any(|&q| dominated(pts[i], q, gx, gy)))
                .collect();
            prop_assert_eq!(got, want);
        }
    }
}
