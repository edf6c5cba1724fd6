//! Figures of a launch, as PNG and SVG: the engine operating-point incidence map over the
//! full-load curve (the paper's Fig. 5), the motor's speed, torque and power (Fig. 6), the
//! motor's share of the traction energy (Fig. 7), and θ / ratio / cr / efficiency over speed.
//!
//! PNG text is drawn with DejaVu Sans (Bitstream Vera license, `assets/fonts/`), embedded in
//! the binary through plotters' `ab_glyph` backend, so no system font is needed.

use super::engine::EngineData;
use super::launch::TimeSeries;
use super::motor::rad_s_to_rpm;
use crate::physics::Status;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

/// A labelled quantity of a step (None: not plotted there).
type Curve<'a> = (&'a str, &'a dyn Fn(&super::launch::StepRecord) -> Option<f64>);

static FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    #[error("{file}: drawing failed: {msg}")]
    Draw { file: PathBuf, msg: String },
    #[error("the embedded font could not be loaded")]
    Font,
}

fn register_font() -> Result<(), PlotError> {
    static ONCE: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    let ok =
        *ONCE.get_or_init(|| plotters::style::register_font("sans-serif", FontStyle::Normal, FONT).is_ok());
    if ok {
        Ok(())
    } else {
        Err(PlotError::Font)
    }
}

const W: u32 = 1000;
const H: u32 = 700;

/// One series to draw, with its legend label.
pub struct Labeled<'a> {
    pub label: &'a str,
    pub series: &'a TimeSeries,
}

const COLORS: [RGBColor; 5] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
];

type DrawResult = Result<(), String>;

fn both(
    dir: &Path,
    stem: &str,
    f: impl Fn(&DrawingArea<BitMapBackend, Shift>) -> DrawResult + Copy,
    g: impl Fn(&DrawingArea<SVGBackend, Shift>) -> DrawResult,
) -> Result<Vec<PathBuf>, PlotError> {
    register_font()?;
    let png = dir.join(format!("{stem}.png"));
    let svg = dir.join(format!("{stem}.svg"));
    {
        let root = BitMapBackend::new(&png, (W, H)).into_drawing_area();
        f(&root)
            .and_then(|_| root.present().map_err(|e| e.to_string()))
            .map_err(|msg| PlotError::Draw {
                file: png.clone(),
                msg,
            })?;
    }
    {
        let root = SVGBackend::new(&svg, (W, H)).into_drawing_area();
        g(&root)
            .and_then(|_| root.present().map_err(|e| e.to_string()))
            .map_err(|msg| PlotError::Draw {
                file: svg.clone(),
                msg,
            })?;
    }
    Ok(vec![png, svg])
}

macro_rules! both {
    ($dir:expr, $stem:expr, $body:expr) => {
        both($dir, $stem, |r| $body(r), |r| $body(r))
    };
}

fn e2s<E: std::fmt::Display>(e: E) -> String {
    e.to_string()
}

/// Fig. 5: engine operating-point incidence (time spent per speed-torque cell, blue low → red
/// high) over the full-load curve, one panel per series.
fn engine_map<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    engine: &EngineData,
    cases: &[Labeled],
) -> DrawResult {
    root.fill(&WHITE).map_err(e2s)?;
    let panels = root.split_evenly((1, cases.len().max(1)));
    let rpm_max = engine.max_speed_rpm * 1.02;
    let t_max = engine.full_load_torque.iter().cloned().fold(0.0, f64::max) * 1.15;
    let (nx, ny) = (40usize, 30usize);
    for (panel, c) in panels.iter().zip(cases) {
        let mut ch = ChartBuilder::on(panel)
            .caption(format!("Engine incidence: {}", c.label), ("sans-serif", 20))
            .margin(10)
            .margin_right(30)
            .x_label_area_size(45)
            .y_label_area_size(60)
            .build_cartesian_2d(0.0..rpm_max, 0.0..t_max)
            .map_err(e2s)?;
        ch.configure_mesh()
            .x_desc("engine speed [rpm]")
            .y_desc("engine torque [N·m]")
            .label_style(("sans-serif", 14))
            .draw()
            .map_err(e2s)?;
        let mut hist = vec![0usize; nx * ny];
        for r in &c.series.steps {
            let x = rad_s_to_rpm(r.engine_speed) / rpm_max;
            let y = r.engine_torque / t_max;
            if (0.0..1.0).contains(&x) && (0.0..1.0).contains(&y) {
                hist[(y * ny as f64) as usize * nx + (x * nx as f64) as usize] += 1;
            }
        }
        let peak = hist.iter().copied().max().unwrap_or(1).max(1) as f64;
        let (dx, dy) = (rpm_max / nx as f64, t_max / ny as f64);
        ch.draw_series(hist.iter().enumerate().filter(|(_, n)| **n > 0).map(|(k, n)| {
            let (i, j) = (k % nx, k / nx);
            let f = (*n as f64 / peak).sqrt();
            let col = if f < 0.5 {
                RGBColor(0, (255.0 * 2.0 * f) as u8, (255.0 * (1.0 - 2.0 * f)) as u8)
            } else {
                RGBColor(
                    (255.0 * (2.0 * f - 1.0)) as u8,
                    (255.0 * (2.0 - 2.0 * f)) as u8,
                    0,
                )
            };
            Rectangle::new(
                [
                    (i as f64 * dx, j as f64 * dy),
                    ((i + 1) as f64 * dx, (j + 1) as f64 * dy),
                ],
                col.filled(),
            )
        }))
        .map_err(e2s)?;
        ch.draw_series(LineSeries::new(
            engine
                .full_load_speed_rpm
                .iter()
                .copied()
                .zip(engine.full_load_torque.iter().copied()),
            BLACK.stroke_width(2),
        ))
        .map_err(e2s)?
        .label("full-load torque")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK.stroke_width(2)));
        ch.configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .label_font(("sans-serif", 14))
            .position(SeriesLabelPosition::LowerRight)
            .draw()
            .map_err(e2s)?;
    }
    Ok(())
}

/// Several stacked panels of y(x) for every series.
fn panels<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    x_desc: &str,
    x: &dyn Fn(&super::launch::StepRecord) -> f64,
    ys: &[Curve],
    cases: &[Labeled],
) -> DrawResult {
    root.fill(&WHITE).map_err(e2s)?;
    let (top, rest) = root.split_vertically(30);
    top.draw(&Text::new(title.to_string(), (10, 5), ("sans-serif", 20)))
        .map_err(e2s)?;
    let areas = rest.split_evenly((ys.len(), 1));
    let x_max = cases
        .iter()
        .flat_map(|c| c.series.steps.iter().map(x))
        .fold(1e-9, f64::max);
    for (k, (area, (desc, y))) in areas.iter().zip(ys).enumerate() {
        let vals: Vec<f64> = cases
            .iter()
            .flat_map(|c| c.series.steps.iter().filter_map(y))
            .collect();
        let lo = vals.iter().cloned().fold(f64::INFINITY, f64::min).min(0.0);
        let mut hi = vals.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        if !hi.is_finite() || hi <= lo {
            hi = lo + 1.0;
        }
        let pad = 0.05 * (hi - lo);
        let mut ch = ChartBuilder::on(area)
            .margin(6)
            .margin_right(30)
            .x_label_area_size(if k + 1 == ys.len() { 40 } else { 20 })
            .y_label_area_size(70)
            .build_cartesian_2d(0.0..x_max, (lo - if lo < 0.0 { pad } else { 0.0 })..(hi + pad))
            .map_err(e2s)?;
        let mut mesh = ch.configure_mesh();
        mesh.y_desc(*desc).label_style(("sans-serif", 13)).y_labels(5);
        if k + 1 == ys.len() {
            mesh.x_desc(x_desc);
        }
        mesh.draw().map_err(e2s)?;
        for (ci, c) in cases.iter().enumerate() {
            let col = COLORS[ci % COLORS.len()];
            // Break the line where the quantity is undefined.
            let mut seg: Vec<(f64, f64)> = Vec::new();
            let mut segs = Vec::new();
            for r in &c.series.steps {
                match y(r) {
                    Some(v) => seg.push((x(r), v)),
                    None => {
                        if !seg.is_empty() {
                            segs.push(std::mem::take(&mut seg));
                        }
                    }
                }
            }
            if !seg.is_empty() {
                segs.push(seg);
            }
            for (si, s) in segs.into_iter().enumerate() {
                let drawn = ch
                    .draw_series(LineSeries::new(s, col.stroke_width(2)))
                    .map_err(e2s)?;
                if si == 0 && k == 0 {
                    let label = c.label.to_string();
                    drawn.label(label).legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 20, y)], col.stroke_width(2))
                    });
                }
            }
        }
        if k == 0 {
            ch.configure_series_labels()
                .background_style(WHITE.mix(0.8))
                .border_style(BLACK)
                .label_font(("sans-serif", 13))
                .position(SeriesLabelPosition::UpperRight)
                .draw()
                .map_err(e2s)?;
        }
    }
    Ok(())
}

fn kmh(r: &super::launch::StepRecord) -> f64 {
    r.speed * 3.6
}

/// Write every figure into `dir`; returns the files written.
pub fn write_figures(dir: &Path, engine: &EngineData, cases: &[Labeled]) -> Result<Vec<PathBuf>, PlotError> {
    let mut files = Vec::new();
    files.extend(both!(dir, "fig5_engine_incidence", |r| engine_map(
        r, engine, cases
    ))?);
    let motor: [Curve; 3] = [
        ("motor speed [rpm]", &|r| Some(rad_s_to_rpm(r.motor_speed))),
        ("motor torque [N·m]", &|r| Some(r.motor_torque)),
        ("motor power [kW]", &|r| Some(r.motor_power * 1e-3)),
    ];
    files.extend(both!(dir, "fig6_motor", |r| panels(
        r,
        "Electric motor over the launch (Fig. 6)",
        "time [s]",
        &|s| s.time,
        &motor,
        cases
    ))?);
    let share: [Curve; 2] = [
        ("motor share of traction energy [%]", &|r| {
            let tot = r.motor_energy + r.engine_energy;
            (tot > 0.0).then(|| 100.0 * r.motor_energy / tot)
        }),
        ("cumulative energy, motor [kJ]", &|r| Some(r.motor_energy * 1e-3)),
    ];
    files.extend(both!(dir, "fig7_motor_share", |r| panels(
        r,
        "Motor share of the traction energy, motor / (motor + engine), cumulative (Fig. 7)",
        "vehicle speed [km/h]",
        &kmh,
        &share,
        cases
    ))?);
    let ok = |r: &super::launch::StepRecord| r.cavity_status == Status::Ok;
    let cvt: [Curve; 4] = [
        ("tilt θ [deg]", &|r| Some(r.theta.to_degrees())),
        ("cavity ratio ω_out/ω_in [-]", &|r| ok(r).then_some(r.ratio)),
        ("global slip cr [%]", &|r| ok(r).then_some(100.0 * r.cr)),
        ("cavity efficiency [%]", &|r| {
            ok(r).then_some(100.0 * r.cvt_efficiency)
        }),
    ];
    files.extend(both!(dir, "fig_cvt_state", |r| panels(
        r,
        "Cavity over the launch (gaps: steps whose cavity solve is not ok)",
        "vehicle speed [km/h]",
        &kmh,
        &cvt,
        cases
    ))?);
    Ok(files)
}
