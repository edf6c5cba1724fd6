//! Figures of a launch, as PNG and SVG: the engine operating-point incidence map over the
//! full-load curve (the paper's Fig. 5), the motor's speed, torque and power (Fig. 6), the
//! motor's share of the traction energy (Fig. 7), and θ / ratio / cr / efficiency over speed.
//!
//! Axes, tick labels, colour bars and legends come from [`crate::plot::common`], shared
//! with the sweep figures: tick labels are as many as fit and formatted short, legends
//! sit in their own strip instead of over the lines.

use super::engine::EngineData;
use super::launch::{StepRecord, TimeSeries};
use super::motor::rad_s_to_rpm;
use crate::physics::Status;
use crate::plot::common::{
    chart, colorbar, e2s, legend, legend_height, mesh, series_color, title, write_both, ColorScale,
    DrawResult, Figure, Frame, LinePanels, Panel, Series, Swatch,
};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

pub use crate::plot::PlotError;

const W: u32 = 1000;
const H: u32 = 700;

/// One series to draw, with its legend label.
pub struct Labeled<'a> {
    pub label: &'a str,
    pub series: &'a TimeSeries,
}

/// A labelled quantity of a step, None where it is undefined.
type Getter<'a> = &'a dyn Fn(&StepRecord) -> Option<f64>;

/// Fig. 5: time spent per engine speed × torque cell (viridis, square-root scale to show
/// short stays; a colour bar in seconds) over the full-load curve, one panel per series.
struct EngineIncidence<'a> {
    engine: &'a EngineData,
    cases: &'a [Labeled<'a>],
}

const NX: usize = 40;
const NY: usize = 30;

impl EngineIncidence<'_> {
    fn extent(&self) -> (f64, f64) {
        let rpm_max = self.engine.max_speed_rpm * 1.02;
        let t_max = self.engine.full_load_torque.iter().cloned().fold(0.0, f64::max) * 1.15;
        (rpm_max, t_max.max(1.0))
    }

    /// Seconds per cell, row-major (torque rows).
    fn histogram(&self, s: &TimeSeries) -> Vec<f64> {
        let (rpm_max, t_max) = self.extent();
        let mut hist = vec![0.0; NX * NY];
        for (k, r) in s.steps.iter().enumerate() {
            let dt = match (k.checked_sub(1).and_then(|j| s.steps.get(j)), s.steps.get(k + 1)) {
                (_, Some(n)) => n.time - r.time,
                (Some(p), None) => r.time - p.time,
                (None, None) => 0.0,
            };
            let x = rad_s_to_rpm(r.engine_speed) / rpm_max;
            let y = r.engine_torque / t_max;
            if (0.0..1.0).contains(&x) && (0.0..1.0).contains(&y) {
                hist[(y * NY as f64) as usize * NX + (x * NX as f64) as usize] += dt.max(0.0);
            }
        }
        hist
    }
}

impl Figure for EngineIncidence<'_> {
    fn size(&self) -> (u32, u32) {
        (W.max(560 * self.cases.len() as u32 + 120), H)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        root.fill(&WHITE).map_err(e2s)?;
        let rest = title(
            root,
            "Engine operating points: time spent per speed × torque cell (Fig. 5)",
        )?;
        let items = vec![(Swatch::Line(BLACK), "full-load torque".to_string())];
        let lh = legend_height(&rest, &items, self.size().0);
        let (leg, rest) = rest.split_vertically(lh);
        legend(&leg, &items)?;
        let hists: Vec<Vec<f64>> = self.cases.iter().map(|c| self.histogram(c.series)).collect();
        let peak = hists.iter().flatten().cloned().fold(0.0, f64::max);
        let scale = ColorScale {
            lo: 0.0,
            hi: if peak > 0.0 { peak } else { 1.0 },
            sqrt: true,
        };
        let (w, _) = rest.dim_in_pixel();
        let (body, bar) = rest.split_horizontally(w.saturating_sub(120));
        let frame = Frame {
            top: 30,
            ..Frame::default()
        };
        colorbar(
            &bar,
            &scale,
            "time in cell [s]",
            frame.top,
            frame.bottom_labels + 4,
        )?;
        let (rpm_max, t_max) = self.extent();
        let (dx, dy) = (rpm_max / NX as f64, t_max / NY as f64);
        for ((panel, c), hist) in body
            .split_evenly((1, self.cases.len().max(1)))
            .iter()
            .zip(self.cases)
            .zip(&hists)
        {
            panel
                .draw(&Text::new(c.label.to_string(), (80, 6), ("sans-serif", 16)))
                .map_err(e2s)?;
            let mut ch = chart(panel, frame, 0.0..rpm_max, 0.0..t_max)?;
            mesh(&mut ch, Some("engine speed [rpm]"), "engine torque [N·m]", true)?;
            ch.draw_series(hist.iter().enumerate().filter(|(_, t)| **t > 0.0).map(|(k, t)| {
                let (i, j) = (k % NX, k / NX);
                Rectangle::new(
                    [
                        (i as f64 * dx, j as f64 * dy),
                        ((i + 1) as f64 * dx, (j + 1) as f64 * dy),
                    ],
                    scale.color(*t).filled(),
                )
            }))
            .map_err(e2s)?;
            ch.draw_series(LineSeries::new(
                self.engine
                    .full_load_speed_rpm
                    .iter()
                    .copied()
                    .zip(self.engine.full_load_torque.iter().copied()),
                BLACK.stroke_width(2),
            ))
            .map_err(e2s)?;
        }
        Ok(())
    }
}

/// Stacked panels of y(x) for every series, the legend above them.
fn panels(
    title: &str,
    x_desc: &str,
    x: &dyn Fn(&StepRecord) -> f64,
    ys: &[(&str, Getter)],
    cases: &[Labeled],
) -> LinePanels {
    LinePanels {
        title: title.to_string(),
        x_desc: x_desc.to_string(),
        series: cases
            .iter()
            .enumerate()
            .map(|(k, c)| Series {
                label: c.label.to_string(),
                color: series_color(k),
            })
            .collect(),
        panels: ys
            .iter()
            .map(|(desc, y)| Panel {
                y_desc: desc.to_string(),
                lines: cases
                    .iter()
                    .map(|c| c.series.steps.iter().map(|r| (x(r), y(r))).collect())
                    .collect(),
            })
            .collect(),
        // Each panel tall enough for its rotated y label (~200 px).
        size: (W, H.max(120 + 200 * ys.len() as u32)),
    }
}

fn kmh(r: &StepRecord) -> f64 {
    r.speed * 3.6
}

/// Write every figure into `dir`; returns the files written.
pub fn write_figures(dir: &Path, engine: &EngineData, cases: &[Labeled]) -> Result<Vec<PathBuf>, PlotError> {
    let mut files = Vec::new();
    files.extend(write_both(
        &EngineIncidence { engine, cases },
        dir,
        "fig5_engine_incidence",
    )?);
    let motor: [(&str, Getter); 3] = [
        ("motor speed [rpm]", &|r| Some(rad_s_to_rpm(r.motor_speed))),
        ("motor torque [N·m]", &|r| Some(r.motor_torque)),
        ("motor power [kW]", &|r| Some(r.motor_power * 1e-3)),
    ];
    files.extend(write_both(
        &panels(
            "Electric motor over the launch (Fig. 6)",
            "time [s]",
            &|s| s.time,
            &motor,
            cases,
        ),
        dir,
        "fig6_motor",
    )?);
    let share: [(&str, Getter); 2] = [
        ("motor share of traction energy [%]", &|r| {
            let tot = r.motor_energy + r.engine_energy;
            (tot > 0.0).then(|| 100.0 * r.motor_energy / tot)
        }),
        ("cumulative energy, motor [kJ]", &|r| Some(r.motor_energy * 1e-3)),
    ];
    files.extend(write_both(
        &panels(
            "Motor share of the traction energy, motor / (motor + engine), cumulative (Fig. 7)",
            "vehicle speed [km/h]",
            &kmh,
            &share,
            cases,
        ),
        dir,
        "fig7_motor_share",
    )?);
    let ok = |r: &StepRecord| r.cavity_status == Status::Ok;
    let cvt: [(&str, Getter); 4] = [
        ("tilt θ [deg]", &|r| Some(r.theta.to_degrees())),
        ("cavity ratio ω_out/ω_in [-]", &|r| ok(r).then_some(r.ratio)),
        ("global slip cr [%]", &|r| ok(r).then_some(100.0 * r.cr)),
        ("cavity efficiency [%]", &|r| {
            ok(r).then_some(100.0 * r.cvt_efficiency)
        }),
    ];
    files.extend(write_both(
        &panels(
            "Cavity over the launch (gaps: steps whose cavity solve is not ok)",
            "vehicle speed [km/h]",
            &kmh,
            &cvt,
            cases,
        ),
        dir,
        "fig_cvt_state",
    )?);
    Ok(files)
}
