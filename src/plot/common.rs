//! What every figure shares: the embedded font, PNG/SVG rendering of a [`Figure`], readable
//! tick labels, axis labels with units, the viridis colour scale and its colour bar, legends
//! drawn in their own strip (never over the data), and stacked line panels.
//!
//! PNG text is drawn with DejaVu Sans (Bitstream Vera license, `assets/fonts/`), embedded in
//! the binary through plotters' `ab_glyph` backend, so no system font is needed.

use super::PlotError;
use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint, Ranged};
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::ops::Range;
use std::path::{Path, PathBuf};

static FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

/// Make the embedded font the `sans-serif` family (once per process).
pub fn register_font() -> Result<(), PlotError> {
    static ONCE: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    let ok =
        *ONCE.get_or_init(|| plotters::style::register_font("sans-serif", FontStyle::Normal, FONT).is_ok());
    if ok {
        Ok(())
    } else {
        Err(PlotError::Font)
    }
}

/// A drawing step's result; the message becomes [`PlotError::Draw`].
pub type DrawResult = Result<(), String>;

pub fn e2s<E: std::fmt::Display>(e: E) -> String {
    e.to_string()
}

/// A figure: its pixel size and one drawing function for every backend.
pub trait Figure {
    fn size(&self) -> (u32, u32);
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult;
}

/// Render `fig` into a PNG file.
pub fn write_png<F: Figure>(fig: &F, path: &Path) -> Result<(), PlotError> {
    register_font()?;
    let root = BitMapBackend::new(path, fig.size()).into_drawing_area();
    fig.draw(&root)
        .and_then(|_| root.present().map_err(e2s))
        .map_err(|msg| PlotError::Draw {
            file: path.to_path_buf(),
            msg,
        })
}

/// Render `fig` as an SVG document (a string: written to a file or inlined in HTML).
pub fn svg_string<F: Figure>(fig: &F) -> Result<String, PlotError> {
    register_font()?;
    let mut s = String::new();
    {
        let root = SVGBackend::with_string(&mut s, fig.size()).into_drawing_area();
        fig.draw(&root)
            .and_then(|_| root.present().map_err(e2s))
            .map_err(|msg| PlotError::Draw {
                file: PathBuf::from("<svg>"),
                msg,
            })?;
    }
    Ok(s)
}

/// Write `DIR/STEM.png` and `DIR/STEM.svg`; returns both paths.
pub fn write_both<F: Figure>(fig: &F, dir: &Path, stem: &str) -> Result<Vec<PathBuf>, PlotError> {
    let png = dir.join(format!("{stem}.png"));
    let svg = dir.join(format!("{stem}.svg"));
    write_png(fig, &png)?;
    let text = svg_string(fig).map_err(|e| match e {
        PlotError::Draw { msg, .. } => PlotError::Draw {
            file: svg.clone(),
            msg,
        },
        e => e,
    })?;
    std::fs::write(&svg, text).map_err(|source| PlotError::Io {
        path: svg.clone(),
        source,
    })?;
    Ok(vec![png, svg])
}

/// A figure with its file stem and a one-line caption (the report prints it under the SVG).
pub struct Named<F> {
    pub stem: String,
    pub caption: String,
    pub figure: F,
}

// ---------------------------------------------------------------------------------------
// Text sizes, ticks and axis labels.

pub const TITLE_PX: u32 = 20;
pub const LABEL_PX: u32 = 14;
pub const DESC_PX: u32 = 15;
pub const LEGEND_PX: u32 = 14;

/// A tick label: the shortest decimal that shows the value (no "1000.0" or
/// "0.30000000000000004"), scientific notation outside [1e-3, 1e5).
pub fn fmt_tick(v: f64) -> String {
    if !v.is_finite() {
        return String::new();
    }
    let a = v.abs();
    if a < 1e-12 {
        return "0".to_string();
    }
    if !(1e-3..1e5).contains(&a) {
        let s = format!("{v:.3e}");
        let (m, e) = s.split_once('e').unwrap_or((&s, "0"));
        return format!("{}e{e}", trim_zeros(m));
    }
    trim_zeros(&format!("{v:.6}"))
}

/// A table value: integers as they are (below 10^6), else 6 significant digits,
/// scientific outside [1e-3, 1e5).
pub fn fmt_value(v: f64) -> String {
    if !v.is_finite() {
        return String::new();
    }
    if v.fract() == 0.0 && v.abs() < 1e6 {
        return format!("{v}");
    }
    let a = v.abs();
    if !(1e-3..1e5).contains(&a) {
        let s = format!("{v:.5e}");
        let (m, e) = s.split_once('e').unwrap_or((&s, "0"));
        return format!("{}e{e}", trim_zeros(m));
    }
    let decimals = (5 - a.log10().floor() as i32).clamp(0, 8) as usize;
    trim_zeros(&format!("{v:.decimals$}"))
}

fn trim_zeros(s: &str) -> String {
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s.to_string()
    }
}

/// At most this many x tick labels on an axis `px` pixels long (one per ~85 px: labels
/// of up to ~8 characters never touch).
pub fn x_label_count(px: u32) -> usize {
    (px / 85).clamp(2, 10) as usize
}

/// At most this many y tick labels on an axis `px` pixels tall.
pub fn y_label_count(px: u32) -> usize {
    (px / 40).clamp(2, 10) as usize
}

/// "name [unit]"; the unit is left out when empty (labels), "-" stays ("[-]": dimensionless).
pub fn axis_label(name: &str, unit: &str) -> String {
    if unit.is_empty() {
        name.to_string()
    } else {
        format!("{name} [{unit}]")
    }
}

/// A range covering `lo..hi` with `frac` of padding on both sides; a width for a single
/// value; 0..1 when nothing is finite.
pub fn padded(lo: f64, hi: f64, frac: f64) -> Range<f64> {
    if !(lo.is_finite() && hi.is_finite()) {
        return 0.0..1.0;
    }
    let (lo, hi) = if lo <= hi { (lo, hi) } else { (hi, lo) };
    let w = hi - lo;
    if w <= 1e-12 * lo.abs().max(hi.abs()).max(1e-300) {
        let d = if lo == 0.0 { 1.0 } else { 0.05 * lo.abs() };
        return (lo - d)..(hi + d);
    }
    (lo - frac * w)..(hi + frac * w)
}

/// Finite minimum and maximum of `values`, None when there is none.
pub fn finite_range(values: impl IntoIterator<Item = f64>) -> Option<(f64, f64)> {
    values
        .into_iter()
        .filter(|v| v.is_finite())
        .fold(None, |acc, v| match acc {
            None => Some((v, v)),
            Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
        })
}

/// Tick values for `lo..hi`: multiples of 1, 2, 2.5 or 5 × 10^k, the finest step that gives
/// at most `max_n` of them (plotters' own choice can leave a single label, e.g. 0.04 alone
/// on 0.0356..0.0444).
pub fn nice_ticks(lo: f64, hi: f64, max_n: usize) -> Vec<f64> {
    if !(lo.is_finite() && hi.is_finite()) || hi <= lo || max_n == 0 {
        return Vec::new();
    }
    let span = hi - lo;
    let mut k = (span / max_n as f64).log10().floor() as i32 - 1;
    loop {
        for m in [1.0, 2.0, 2.5, 5.0] {
            let step = m * 10f64.powi(k);
            let first = (lo / step - 1e-9).ceil() as i64;
            let last = (hi / step + 1e-9).floor() as i64;
            if last < first || (last - first + 1) as usize <= max_n {
                return (first..=last).map(|i| i as f64 * step).collect();
            }
        }
        k += 1;
    }
}

/// An f64 axis whose ticks come from [`nice_ticks`] (light grid lines too).
#[derive(Clone)]
pub struct Axis {
    inner: RangedCoordf64,
    lo: f64,
    hi: f64,
}

pub fn axis(r: Range<f64>) -> Axis {
    Axis {
        lo: r.start,
        hi: r.end,
        inner: r.into(),
    }
}

impl Ranged for Axis {
    type FormatOption = DefaultFormatting;
    type ValueType = f64;

    fn map(&self, v: &f64, limit: (i32, i32)) -> i32 {
        self.inner.map(v, limit)
    }

    fn key_points<Hint: KeyPointHint>(&self, hint: Hint) -> Vec<f64> {
        nice_ticks(self.lo, self.hi, hint.max_num_points())
    }

    fn range(&self) -> Range<f64> {
        self.lo..self.hi
    }
}

pub type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<Axis, Axis>>;

/// Margins and label areas of a chart, in pixels.
#[derive(Debug, Clone, Copy)]
pub struct Frame {
    pub top: u32,
    pub right: u32,
    pub left_labels: u32,
    pub bottom_labels: u32,
}

impl Default for Frame {
    fn default() -> Self {
        Frame {
            top: 10,
            right: 20,
            left_labels: 75,
            bottom_labels: 50,
        }
    }
}

/// A chart on `area` with the frame's margins and label areas.
pub fn chart<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    frame: Frame,
    x: Range<f64>,
    y: Range<f64>,
) -> Result<Chart<'a, DB>, String> {
    ChartBuilder::on(area)
        .margin_top(frame.top)
        .margin_right(frame.right)
        .margin_left(6)
        .margin_bottom(4)
        .x_label_area_size(frame.bottom_labels)
        .y_label_area_size(frame.left_labels)
        .build_cartesian_2d(axis(x), axis(y))
        .map_err(e2s)
}

/// Axes, tick labels (as many as fit, see [`x_label_count`]) and, with `grid`, grid lines;
/// `x_desc` None leaves the x tick labels out too (stacked panels sharing one x axis).
pub fn mesh<DB: DrawingBackend>(
    ch: &mut Chart<DB>,
    x_desc: Option<&str>,
    y_desc: &str,
    grid: bool,
) -> DrawResult {
    let (w, h) = ch.plotting_area().dim_in_pixel();
    let f = |v: &f64| fmt_tick(*v);
    let none = |_: &f64| String::new();
    let mut m = ch.configure_mesh();
    m.x_labels(x_label_count(w))
        .y_labels(y_label_count(h))
        .y_label_formatter(&f)
        .label_style(("sans-serif", LABEL_PX))
        .axis_desc_style(("sans-serif", DESC_PX))
        .light_line_style(RGBColor(235, 235, 235))
        .bold_line_style(RGBColor(205, 205, 205))
        .y_desc(y_desc);
    if !grid {
        m.disable_mesh();
    }
    match x_desc {
        Some(d) => {
            m.x_label_formatter(&f).x_desc(d);
        }
        None => {
            m.x_label_formatter(&none);
        }
    }
    m.draw().map_err(e2s)
}

/// A title line at the top of `root`; returns the area below it.
pub fn title<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    text: &str,
) -> Result<DrawingArea<DB, Shift>, String> {
    let (top, rest) = root.split_vertically(TITLE_PX + 14);
    top.draw(&Text::new(text.to_string(), (12, 7), ("sans-serif", TITLE_PX)))
        .map_err(e2s)?;
    Ok(rest)
}

// ---------------------------------------------------------------------------------------
// Colours.

/// Series colours (matplotlib's tab10 order).
pub const COLORS: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(23, 190, 207),
];

pub fn series_color(k: usize) -> RGBColor {
    COLORS[k % COLORS.len()]
}

/// Viridis at 11 evenly spaced stops (perceptually uniform, readable in grey).
const VIRIDIS: [(u8, u8, u8); 11] = [
    (68, 1, 84),
    (72, 36, 117),
    (65, 68, 135),
    (53, 95, 141),
    (42, 120, 142),
    (33, 145, 140),
    (34, 168, 132),
    (68, 191, 112),
    (122, 209, 81),
    (189, 223, 38),
    (253, 231, 37),
];

/// Viridis colour at `t` in [0, 1] (clamped).
pub fn viridis(t: f64) -> RGBColor {
    let t = if t.is_finite() { t.clamp(0.0, 1.0) } else { 0.0 };
    let x = t * (VIRIDIS.len() - 1) as f64;
    let i = (x.floor() as usize).min(VIRIDIS.len() - 2);
    let f = x - i as f64;
    let (a, b) = (VIRIDIS[i], VIRIDIS[i + 1]);
    let mix = |p: u8, q: u8| (p as f64 + f * (q as f64 - p as f64)).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// Values to colours: linear (or square-root, to show small counts) between lo and hi.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ColorScale {
    pub lo: f64,
    pub hi: f64,
    pub sqrt: bool,
}

impl ColorScale {
    /// Over the finite values (0..1 if none; a width around a single value).
    pub fn over(values: impl IntoIterator<Item = f64>) -> ColorScale {
        let r = match finite_range(values) {
            Some((lo, hi)) if hi > lo => lo..hi,
            Some((lo, hi)) => padded(lo, hi, 0.0),
            None => 0.0..1.0,
        };
        ColorScale {
            lo: r.start,
            hi: r.end,
            sqrt: false,
        }
    }

    /// Position of `v` on the scale, in [0, 1].
    pub fn frac(&self, v: f64) -> f64 {
        let f = ((v - self.lo) / (self.hi - self.lo)).clamp(0.0, 1.0);
        if self.sqrt {
            f.sqrt()
        } else {
            f
        }
    }

    pub fn color(&self, v: f64) -> RGBColor {
        viridis(self.frac(v))
    }
}

/// A vertical colour bar filling `area` (about 100 px wide), its ticks and `label` (with
/// the unit) on the right. `top`/`bottom` align it with the neighbouring chart's plot area.
pub fn colorbar<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    scale: &ColorScale,
    label: &str,
    top: u32,
    bottom: u32,
) -> DrawResult {
    let (w, _) = area.dim_in_pixel();
    let bar = 18u32.min(w / 3);
    let mut ch = ChartBuilder::on(area)
        .margin_top(top)
        .margin_bottom(bottom)
        .margin_left(4)
        .set_label_area_size(LabelAreaPosition::Right, w.saturating_sub(bar + 4))
        .build_cartesian_2d(0.0..1.0, axis(scale.lo..scale.hi))
        .map_err(e2s)?;
    let (_, h) = ch.plotting_area().dim_in_pixel();
    let n = 128;
    let dv = (scale.hi - scale.lo) / n as f64;
    // Strips overlap by half a strip: no seams where a viewer antialiases.
    ch.draw_series((0..n).map(|k| {
        let v0 = scale.lo + k as f64 * dv;
        let v1 = if k + 1 < n { v0 + 1.5 * dv } else { v0 + dv };
        Rectangle::new([(0.0, v0), (1.0, v1)], scale.color(v0 + 0.5 * dv).filled())
    }))
    .map_err(e2s)?;
    let f = |v: &f64| fmt_tick(*v);
    ch.configure_mesh()
        .disable_x_mesh()
        .disable_y_mesh()
        .x_labels(0)
        .y_labels(y_label_count(h))
        .y_label_formatter(&f)
        .label_style(("sans-serif", LABEL_PX))
        .draw()
        .map_err(e2s)?;
    ch.plotting_area()
        .draw(&Rectangle::new(
            [(0.0, scale.lo), (1.0, scale.hi)],
            BLACK.stroke_width(1),
        ))
        .map_err(e2s)?;
    // The label, reading upwards along the right edge (plotters would put a right-hand
    // axis description past the area's edge).
    let style = TextStyle::from(("sans-serif", DESC_PX).into_font())
        .transform(FontTransform::Rotate270)
        .pos(Pos::new(HPos::Center, VPos::Top));
    let y = top as i32 + h as i32 / 2;
    area.draw_text(label, &style, (w as i32 - DESC_PX as i32 - 6, y))
        .map_err(e2s)
}

// ---------------------------------------------------------------------------------------
// Legends: their own strip, swatch + text per entry, wrapped to the width.

/// What a legend entry shows before its text.
#[derive(Debug, Clone, Copy)]
pub enum Swatch {
    Line(RGBColor),
    Dot(RGBColor),
    /// A filled box with a diagonal hatch line (status regions of the maps).
    Hatched {
        fill: RGBColor,
        line: RGBColor,
    },
    /// A ring (points with warnings).
    Ring(RGBColor),
    /// A filled box with a thin black outline (the runs of a [`Strip`]).
    Box(RGBColor),
}

/// Height a legend of `items` needs at `width` pixels.
pub fn legend_height<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    items: &[(Swatch, String)],
    width: u32,
) -> u32 {
    legend_layout(area, items, width).1
}

fn legend_layout<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    items: &[(Swatch, String)],
    width: u32,
) -> (Vec<(i32, i32)>, u32) {
    let style = ("sans-serif", LEGEND_PX).into_text_style(area);
    let row_h = LEGEND_PX as i32 + 10;
    let (mut x, mut y) = (12i32, 4i32);
    let mut pos = Vec::with_capacity(items.len());
    for (_, text) in items {
        let tw = area
            .estimate_text_size(text, &style)
            .map(|(w, _)| w)
            .unwrap_or(100) as i32;
        let item_w = 30 + tw + 24;
        if x > 12 && x + item_w > width as i32 - 8 {
            x = 12;
            y += row_h;
        }
        pos.push((x, y));
        x += item_w;
    }
    let h = if items.is_empty() {
        0
    } else {
        (y + row_h + 4) as u32
    };
    (pos, h)
}

/// Draw a legend in `area` (its own strip, above or below the charts).
pub fn legend<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, items: &[(Swatch, String)]) -> DrawResult {
    let (w, _) = area.dim_in_pixel();
    let (pos, _) = legend_layout(area, items, w);
    let mid = (LEGEND_PX as i32 + 2) / 2;
    for ((swatch, text), (x, y)) in items.iter().zip(pos) {
        let cy = y + mid;
        match *swatch {
            Swatch::Line(c) => area
                .draw(&PathElement::new(vec![(x, cy), (x + 24, cy)], c.stroke_width(3)))
                .map_err(e2s)?,
            Swatch::Dot(c) => area
                .draw(&Circle::new((x + 12, cy), 5, c.filled()))
                .map_err(e2s)?,
            Swatch::Hatched { fill, line } => {
                area.draw(&Rectangle::new([(x, cy - 8), (x + 24, cy + 8)], fill.filled()))
                    .map_err(e2s)?;
                area.draw(&PathElement::new(
                    vec![(x, cy + 8), (x + 24, cy - 8)],
                    line.stroke_width(1),
                ))
                .map_err(e2s)?;
                area.draw(&Rectangle::new(
                    [(x, cy - 8), (x + 24, cy + 8)],
                    BLACK.stroke_width(1),
                ))
                .map_err(e2s)?;
            }
            Swatch::Ring(c) => area
                .draw(&Circle::new((x + 12, cy), 5, c.stroke_width(2)))
                .map_err(e2s)?,
            Swatch::Box(c) => {
                area.draw(&Rectangle::new([(x, cy - 7), (x + 24, cy + 7)], c.filled()))
                    .map_err(e2s)?;
                area.draw(&Rectangle::new(
                    [(x, cy - 7), (x + 24, cy + 7)],
                    BLACK.stroke_width(1),
                ))
                .map_err(e2s)?;
            }
        }
        area.draw(&Text::new(
            text.clone(),
            (x + 30, y + 1),
            ("sans-serif", LEGEND_PX),
        ))
        .map_err(e2s)?;
    }
    Ok(())
}

// ---------------------------------------------------------------------------------------
// Stacked line panels sharing one x axis (launch time series).

/// One series: its legend label, colour and points (None where the value is undefined:
/// the line breaks there).
pub struct Series {
    pub label: String,
    pub color: RGBColor,
}

/// One panel: its y label (with the unit) and, per series, its points.
#[derive(Default)]
pub struct Panel {
    pub y_desc: String,
    pub lines: Vec<Vec<(f64, Option<f64>)>>,
    /// Lines drawn under the series in their own style (e.g. the speed a drive cycle asks
    /// for under the speeds achieved); named in [`LinePanels::legend_extra`].
    pub guides: Vec<Guide>,
}

/// A line of a panel that is not one of the figure's series.
pub struct Guide {
    pub color: RGBColor,
    pub width: u32,
    pub points: Vec<(f64, Option<f64>)>,
}

/// A band under the line panels on the same x axis: one row per series, each row a run
/// of coloured spans (x from, x to, colour), e.g. a drive cycle's phases or the cavity's
/// status over time. `title` is written over the band, each row's label left of it.
pub struct Strip {
    pub title: String,
    pub rows: Vec<StripRow>,
}

pub struct StripRow {
    pub label: String,
    pub runs: Vec<(f64, f64, RGBColor)>,
}

/// Panels stacked vertically over one x axis, the legend in a strip under the title
/// (the series, then `legend_extra`), and any [`Strip`]s under the panels.
#[derive(Default)]
pub struct LinePanels {
    pub title: String,
    pub x_desc: String,
    pub series: Vec<Series>,
    pub panels: Vec<Panel>,
    pub size: (u32, u32),
    pub legend_extra: Vec<(Swatch, String)>,
    pub strips: Vec<Strip>,
}

/// Pixel height of a strip of `rows` rows: its title line, the rows, a margin.
pub fn strip_height(rows: usize) -> u32 {
    LABEL_PX + 10 + STRIP_ROW_PX * rows.max(1) as u32 + 6
}

const STRIP_ROW_PX: u32 = 18;

impl Figure for LinePanels {
    fn size(&self) -> (u32, u32) {
        self.size
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        root.fill(&WHITE).map_err(e2s)?;
        let rest = title(root, &self.title)?;
        let items: Vec<(Swatch, String)> = self
            .series
            .iter()
            .map(|s| (Swatch::Line(s.color), s.label.clone()))
            .chain(self.legend_extra.iter().cloned())
            .collect();
        let lh = legend_height(&rest, &items, self.size.0);
        let (leg, rest) = rest.split_vertically(lh);
        legend(&leg, &items)?;
        let x_all = self.panels.iter().flat_map(|p| {
            p.lines
                .iter()
                .flatten()
                .chain(p.guides.iter().flat_map(|g| &g.points))
                .map(|(x, _)| *x)
        });
        let (x0, x1) = finite_range(x_all).unwrap_or((0.0, 1.0));
        let x_range = if x1 > x0 { x0..x1 } else { padded(x0, x1, 0.0) };
        // Row labels of the strips sit in the left label area: make it wide enough.
        let label_style = ("sans-serif", LABEL_PX).into_text_style(root);
        let row_label_w = self
            .strips
            .iter()
            .flat_map(|s| &s.rows)
            .map(|r| {
                let est = root
                    .estimate_text_size(&r.label, &label_style)
                    .map_or(0, |(w, _)| w);
                est.max((0.6 * LABEL_PX as f64 * r.label.chars().count() as f64) as u32) + 14
            })
            .max()
            .unwrap_or(0);
        let left = 80u32.max(row_label_w);
        // The last panel (or strip) carries the x labels: give it their height on top of an
        // equal share; strips get their own fixed height.
        let xl = 50u32;
        let strips_h: u32 = self.strips.iter().map(|s| strip_height(s.rows.len())).sum();
        let n = self.panels.len().max(1) as u32;
        let (_, h) = rest.dim_in_pixel();
        let each = h.saturating_sub(xl + strips_h) / n;
        let mut area = rest;
        let blocks = self.panels.len() + self.strips.len();
        for (k, p) in self.panels.iter().enumerate() {
            let last = k + 1 == blocks;
            let this = if last {
                area.clone()
            } else {
                let (this, below) = area.split_vertically(each);
                area = below;
                this
            };
            let vals = p
                .lines
                .iter()
                .flatten()
                .chain(p.guides.iter().flat_map(|g| &g.points))
                .filter_map(|(_, y)| *y);
            let (lo, hi) = finite_range(vals).unwrap_or((0.0, 1.0));
            let (lo, hi) = (lo.min(0.0), hi.max(0.0));
            let y = padded(lo, hi, 0.05);
            let y = if lo >= 0.0 { 0.0..y.end } else { y };
            let frame = Frame {
                top: 6,
                right: 24,
                left_labels: left,
                bottom_labels: if last { xl } else { 8 },
            };
            let mut ch = chart(&this, frame, x_range.clone(), y)?;
            mesh(&mut ch, last.then_some(self.x_desc.as_str()), &p.y_desc, true)?;
            let px = ch.plotting_area().dim_in_pixel().0 as usize;
            let mut draw = |pts: &[(f64, Option<f64>)], style: ShapeStyle| -> DrawResult {
                for seg in segments(pts) {
                    let seg = decimate(&seg, &x_range, px.max(1));
                    for run in stroke_runs(&seg, |p| ch.backend_coord(p)) {
                        ch.draw_series(LineSeries::new(run, style)).map_err(e2s)?;
                    }
                }
                Ok(())
            };
            for g in &p.guides {
                draw(&g.points, g.color.stroke_width(g.width))?;
            }
            for (si, pts) in p.lines.iter().enumerate() {
                let color = self.series.get(si).map_or(BLACK, |s| s.color);
                draw(pts, color.stroke_width(2))?;
            }
        }
        for (k, s) in self.strips.iter().enumerate() {
            let last = self.panels.len() + k + 1 == blocks;
            let this = if last {
                area.clone()
            } else {
                let (this, below) = area.split_vertically(strip_height(s.rows.len()));
                area = below;
                this
            };
            draw_strip(
                &this,
                s,
                x_range.clone(),
                left,
                if last { xl } else { 6 },
                last.then_some(self.x_desc.as_str()),
            )?;
        }
        Ok(())
    }
}

/// One [`Strip`] on `area`: its title over the band, one row per entry (label on the left,
/// outlined), x tick labels and `x_desc` when it is the last block.
fn draw_strip<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    strip: &Strip,
    x: Range<f64>,
    left: u32,
    bottom: u32,
    x_desc: Option<&str>,
) -> DrawResult {
    let rows = strip.rows.len().max(1);
    let top = LABEL_PX + 10;
    let frame = Frame {
        top,
        right: 24,
        left_labels: left,
        bottom_labels: bottom,
    };
    let mut ch = chart(area, frame, x.clone(), 0.0..rows as f64)?;
    let (w, _) = ch.plotting_area().dim_in_pixel();
    let f = |v: &f64| fmt_tick(*v);
    let none = |_: &f64| String::new();
    let mut m = ch.configure_mesh();
    m.disable_mesh()
        .y_labels(0)
        .x_labels(x_label_count(w))
        .label_style(("sans-serif", LABEL_PX))
        .axis_desc_style(("sans-serif", DESC_PX));
    match x_desc {
        Some(d) => {
            m.x_label_formatter(&f).x_desc(d);
        }
        None => {
            m.x_label_formatter(&none);
        }
    }
    m.draw().map_err(e2s)?;
    // Row k from the top: y in [rows − k − 1, rows − k].
    for (k, row) in strip.rows.iter().enumerate() {
        let (y0, y1) = ((rows - k - 1) as f64, (rows - k) as f64);
        ch.draw_series(
            row.runs
                .iter()
                .map(|&(a, b, c)| Rectangle::new([(a, y0 + 0.08), (b, y1 - 0.08)], c.filled())),
        )
        .map_err(e2s)?;
        ch.draw_series(std::iter::once(Rectangle::new(
            [(x.start, y0 + 0.08), (x.end, y1 - 0.08)],
            RGBColor(90, 90, 90).stroke_width(1),
        )))
        .map_err(e2s)?;
        let (px, py) = ch.backend_coord(&(x.start, 0.5 * (y0 + y1)));
        let (bx, by) = area.get_base_pixel();
        let style =
            TextStyle::from(("sans-serif", LABEL_PX).into_font()).pos(Pos::new(HPos::Right, VPos::Center));
        area.draw_text(&row.label, &style, (px - bx - 8, py - by))
            .map_err(e2s)?;
    }
    let (px, _) = ch.backend_coord(&(x.start, rows as f64));
    let (bx, _) = area.get_base_pixel();
    area.draw(&Text::new(
        strip.title.clone(),
        (px - bx, 4),
        ("sans-serif", LABEL_PX),
    ))
    .map_err(e2s)
}

/// The spans of equal values of a step series: step k covers [x_k, x_{k+1}) (the last
/// step as long as the one before it), neighbours with the same value merged.
pub fn runs<T: PartialEq + Copy>(steps: &[(f64, T)]) -> Vec<(f64, f64, T)> {
    let mut out: Vec<(f64, f64, T)> = Vec::new();
    for (k, &(x, v)) in steps.iter().enumerate() {
        let end = match (steps.get(k + 1), k.checked_sub(1).map(|j| steps[j].0)) {
            (Some(n), _) => n.0,
            (None, Some(p)) => x + (x - p),
            (None, None) => x,
        };
        match out.last_mut() {
            Some(last) if last.2 == v && last.1 == x => last.1 = end,
            _ => out.push((x, end, v)),
        }
    }
    out
}

/// A line cut into runs a wide stroke draws cleanly: points on the pixel of the point
/// before are dropped (plotters' polygoniser turns a zero-length segment into a spike to the
/// canvas corner) and the line is cut where it turns back by more than 90° (the inner
/// corner of a wide stroke would reach far past the line); runs share their end points, so
/// the line stays unbroken. `px` maps a point to its pixel.
pub fn stroke_runs(seg: &[(f64, f64)], px: impl Fn(&(f64, f64)) -> (i32, i32)) -> Vec<Vec<(f64, f64)>> {
    let mut out = Vec::new();
    let mut run: Vec<(f64, f64)> = Vec::new();
    let mut pix: Vec<(i32, i32)> = Vec::new();
    for p in seg {
        let q = px(p);
        if pix.last() == Some(&q) {
            continue;
        }
        if let [.., a, b] = pix[..] {
            let (u, v) = ((b.0 - a.0, b.1 - a.1), (q.0 - b.0, q.1 - b.1));
            if (u.0 as i64 * v.0 as i64 + u.1 as i64 * v.1 as i64) < 0 {
                let last = *run.last().unwrap_or(p);
                out.push(std::mem::replace(&mut run, vec![last]));
                pix = vec![b];
            }
        }
        run.push(*p);
        pix.push(q);
    }
    if !run.is_empty() {
        out.push(run);
    }
    out
}

/// A run of points thinned for an axis `px` pixels wide: unchanged up to 4 points per
/// pixel, else per pixel column its first, lowest, highest and last point in x order, so
/// the drawn line looks the same (a 1,800 s cycle at 0.05 s has 36,000 steps per series).
pub fn decimate(seg: &[(f64, f64)], x: &Range<f64>, px: usize) -> Vec<(f64, f64)> {
    if seg.len() <= 4 * px || x.end <= x.start {
        return seg.to_vec();
    }
    let col = |v: f64| (((v - x.start) / (x.end - x.start)) * px as f64).floor() as i64;
    let mut out = Vec::with_capacity(4 * px + 4);
    let mut i = 0;
    while i < seg.len() {
        let c = col(seg[i].0);
        let mut j = i;
        let (mut lo, mut hi) = (i, i);
        while j < seg.len() && col(seg[j].0) == c {
            if seg[j].1 < seg[lo].1 {
                lo = j;
            }
            if seg[j].1 > seg[hi].1 {
                hi = j;
            }
            j += 1;
        }
        let mut keep = [i, lo, hi, j - 1];
        keep.sort_unstable();
        let mut prev = usize::MAX;
        for k in keep {
            if k != prev {
                out.push(seg[k]);
                prev = k;
            }
        }
        i = j;
    }
    out
}

/// Split points into runs of defined values.
pub fn segments(points: &[(f64, Option<f64>)]) -> Vec<Vec<(f64, f64)>> {
    let mut out = Vec::new();
    let mut seg = Vec::new();
    for (x, y) in points {
        match y {
            Some(v) if v.is_finite() && x.is_finite() => seg.push((*x, *v)),
            _ => {
                if !seg.is_empty() {
                    out.push(std::mem::take(&mut seg));
                }
            }
        }
    }
    if !seg.is_empty() {
        out.push(seg);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_short_decimals() {
        assert_eq!(fmt_tick(1000.0), "1000");
        assert_eq!(fmt_tick(2000.0), "2000");
        assert_eq!(fmt_tick(0.0), "0");
        assert_eq!(fmt_tick(0.1 + 0.2), "0.3");
        assert_eq!(fmt_tick(-2.5), "-2.5");
        assert_eq!(fmt_tick(0.036), "0.036");
        assert_eq!(fmt_tick(1.5e9), "1.5e9");
        assert_eq!(fmt_tick(2.0e-7), "2e-7");
        assert_eq!(fmt_tick(99999.0), "99999");
        assert_eq!(fmt_tick(f64::NAN), "");
    }

    #[test]
    fn table_values_keep_six_significant_digits() {
        assert_eq!(fmt_value(3_282_221_880.5), "3.28222e9");
        assert_eq!(fmt_value(0.956_776_543), "0.956777");
        assert_eq!(fmt_value(12.0), "12");
        assert_eq!(fmt_value(1234.56789), "1234.57");
        assert_eq!(fmt_value(2.5e-7), "2.5e-7");
        assert_eq!(fmt_value(f64::NAN), "");
    }

    #[test]
    fn nice_ticks_fill_the_axis() {
        assert_eq!(nice_ticks(0.0, 10.0, 6), vec![0.0, 2.0, 4.0, 6.0, 8.0, 10.0]);
        // plotters alone gives only 0.04 here.
        let t = nice_ticks(0.0356, 0.0444, 4);
        assert!(t.len() >= 2 && t.len() <= 4, "{t:?}");
        assert_eq!(
            t.iter().map(|v| fmt_tick(*v)).collect::<Vec<_>>(),
            ["0.0375", "0.04", "0.0425"]
        );
        let t = nice_ticks(0.0, 6120.0, 4);
        assert_eq!(t, vec![0.0, 2000.0, 4000.0, 6000.0]);
        assert!(nice_ticks(1.0, 1.0, 5).is_empty());
        for (lo, hi, n) in [
            (-33.0, 33.0, 5),
            (0.9567, 0.9579, 8),
            (1e-7, 9e-7, 3),
            (3.0, 1e5, 10),
        ] {
            let t = nice_ticks(lo, hi, n);
            assert!(t.len() <= n && t.len() >= 2, "{lo}..{hi} ({n}): {t:?}");
            assert!(t.iter().all(|v| *v >= lo - 1e-12 && *v <= hi + 1e-12));
        }
    }

    #[test]
    fn label_counts_leave_room_per_label() {
        // Every label has at least 85 px on an x axis, 40 px on a y axis.
        for px in [100u32, 300, 333, 900, 2000] {
            let n = x_label_count(px) as u32;
            assert!(n >= 2 && (n <= 2 || px / n >= 85), "{px} px: {n}");
            let m = y_label_count(px) as u32;
            assert!(m >= 2 && (m <= 2 || px / m >= 40), "{px} px: {m}");
        }
    }

    #[test]
    fn viridis_ends_and_monotone_lightness() {
        assert_eq!(viridis(0.0), RGBColor(68, 1, 84));
        assert_eq!(viridis(1.0), RGBColor(253, 231, 37));
        assert_eq!(viridis(-1.0), viridis(0.0));
        assert_eq!(viridis(f64::NAN), viridis(0.0));
        let lum = |c: RGBColor| 0.299 * c.0 as f64 + 0.587 * c.1 as f64 + 0.114 * c.2 as f64;
        let mut prev = -1.0;
        for k in 0..=100 {
            let l = lum(viridis(k as f64 / 100.0));
            assert!(l >= prev - 0.5, "lightness drops at {k}");
            prev = l;
        }
    }

    #[test]
    fn color_scale_handles_flat_and_empty() {
        let s = ColorScale::over([2.0, 2.0]);
        assert!(s.hi > s.lo);
        assert!((s.frac(2.0) - 0.5).abs() < 1e-12);
        let e = ColorScale::over([f64::NAN]);
        assert_eq!((e.lo, e.hi), (0.0, 1.0));
        let q = ColorScale {
            lo: 0.0,
            hi: 4.0,
            sqrt: true,
        };
        assert_eq!(q.frac(1.0), 0.5);
    }

    #[test]
    fn segments_break_at_undefined_values() {
        let pts = [
            (0.0, Some(1.0)),
            (1.0, None),
            (2.0, Some(2.0)),
            (3.0, Some(f64::NAN)),
            (4.0, Some(3.0)),
            (5.0, Some(4.0)),
        ];
        let s = segments(&pts);
        assert_eq!(
            s,
            vec![vec![(0.0, 1.0)], vec![(2.0, 2.0)], vec![(4.0, 3.0), (5.0, 4.0)]]
        );
    }

    #[test]
    fn runs_merge_equal_neighbours_and_cover_every_step() {
        let steps = [(0.0, 'a'), (1.0, 'a'), (2.0, 'b'), (3.0, 'a'), (4.0, 'a')];
        assert_eq!(
            runs(&steps),
            vec![(0.0, 2.0, 'a'), (2.0, 3.0, 'b'), (3.0, 5.0, 'a')]
        );
        assert_eq!(runs(&[(7.0, 1)]), vec![(7.0, 7.0, 1)]);
        assert!(runs::<u8>(&[]).is_empty());
    }

    #[test]
    fn decimate_keeps_each_columns_extremes_in_order() {
        let seg: Vec<(f64, f64)> = (0..10_000)
            .map(|k| {
                let x = k as f64 * 1e-3;
                (x, (37.0 * x).sin() + if k == 5_003 { 9.0 } else { 0.0 })
            })
            .collect();
        let d = decimate(&seg, &(0.0..10.0), 100);
        assert!(d.len() <= 400 && d.len() >= 200, "{}", d.len());
        assert_eq!(d.first(), seg.first());
        assert_eq!(d.last(), seg.last());
        assert!(d.contains(&seg[5_003]), "the spike is kept");
        assert!(d.windows(2).all(|w| w[0].0 < w[1].0));
        let (lo, hi) = finite_range(d.iter().map(|p| p.1)).unwrap();
        let (lo0, hi0) = finite_range(seg.iter().map(|p| p.1)).unwrap();
        assert_eq!((lo, hi), (lo0, hi0));
        // Short runs are left alone.
        assert_eq!(decimate(&seg[..300], &(0.0..10.0), 100), seg[..300].to_vec());
    }

    #[test]
    fn stroke_runs_drop_repeated_pixels_and_cut_at_reversals() {
        let px = |p: &(f64, f64)| (p.0.round() as i32, p.1.round() as i32);
        // Up, a point on the same pixel, back down: two runs sharing the turning point.
        let seg = [(0.0, 0.0), (1.0, 10.0), (1.2, 10.1), (2.0, 0.0), (3.0, 0.0)];
        let r = stroke_runs(&seg, px);
        assert_eq!(
            r,
            vec![
                vec![(0.0, 0.0), (1.0, 10.0)],
                vec![(1.0, 10.0), (2.0, 0.0), (3.0, 0.0)]
            ]
        );
        // A gentle line is one run.
        let line: Vec<(f64, f64)> = (0..50).map(|k| (k as f64, (k as f64 * 0.1).sin())).collect();
        assert_eq!(
            stroke_runs(&line, |p| ((10.0 * p.0) as i32, (10.0 * p.1) as i32)).len(),
            1
        );
    }

    #[test]
    fn padded_ranges() {
        assert_eq!(padded(0.0, 10.0, 0.1), -1.0..11.0);
        assert_eq!(padded(f64::NAN, 1.0, 0.1), 0.0..1.0);
        let r = padded(5.0, 5.0, 0.1);
        assert!(r.start < 5.0 && r.end > 5.0);
        assert_eq!(padded(0.0, 0.0, 0.1), -1.0..1.0);
    }
}
