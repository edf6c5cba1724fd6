//! Figures of a launch or a drive cycle, as PNG and SVG.
//!
//! A launch (the paper's constant acceleration, any constant-acceleration profile, the
//! full-load launch) gets the engine operating-point incidence map over the full-load curve
//! (the paper's Fig. 5), the motor's speed, torque and power (Fig. 6), the motor's share of
//! the traction energy (Fig. 7), and θ / ratio / cr / efficiency over speed.
//!
//! A speed-time table (a standard drive cycle or a CSV profile: [`FigureSet::for_profile`])
//! gets figures over time instead: the trace and the achieved speed with the trace miss and
//! the phases (`cycle_speed_trace`), the engine's operating points over its brake-specific
//! fuel consumption contours (`cycle_engine_map`), the cavity's state and status
//! (`cycle_cavity_state`), and Fig. 6 (already over time). Figs. 5 and 7 and the cavity over
//! speed are not written for a cycle: the speed axis runs back and forth over a cycle, and
//! `cycle_engine_map` draws Fig. 5's incidence over the fuel map.
//!
//! Axes, tick labels, colour bars and legends come from [`crate::plot::common`], shared
//! with the sweep figures: tick labels are as many as fit and formatted short, legends
//! sit in their own strip instead of over the lines.

use super::engine::{EngineData, OperatingLine};
use super::launch::{Phase, StepRecord, TimeSeries};
use super::profile::Profile;
use crate::physics::Status;
use crate::plot::common::{
    chart, colorbar, e2s, legend, legend_height, mesh, runs, series_color, strip_height, title, write_both,
    ColorScale, DrawResult, Figure, Frame, Guide, LinePanels, Panel, Series, Strip, StripRow, Swatch,
    LABEL_PX,
};
use crate::plot::maps::status_swatch;
use crate::units::{m_s_to_kmh, rad_s_to_rpm, rpm_to_rad_s};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

pub use crate::plot::PlotError;

const W: u32 = 1000;
const H: u32 = 700;
/// Width of the figures over a whole cycle (1,800 s: about 1 px per second).
const CW: u32 = 1400;

/// The trace's colour in `cycle_speed_trace` (light grey, drawn wide under the achieved
/// speeds so both show where the trace is met).
pub const TRACE_COLOR: RGBColor = RGBColor(170, 170, 170);

/// The colours of the phases in the figures' strips.
pub fn phase_color(p: Phase) -> RGBColor {
    match p {
        Phase::Drive => RGBColor(166, 206, 227),
        Phase::Standstill => RGBColor(158, 154, 200),
        Phase::Overrun => RGBColor(253, 174, 97),
        Phase::Regen => RGBColor(102, 194, 165),
    }
}

/// The colour of a cavity status in `cycle_cavity_state`'s strip: ok green, gross slip,
/// infeasible geometry, no load and not converged the fills of the map figures' status
/// regions (`crate::plot::maps::status_swatch`), the validity limits tints of their own.
pub fn status_color(s: Status) -> RGBColor {
    match s {
        Status::Ok => RGBColor(116, 196, 118),
        Status::HertzGeometry => RGBColor(160, 205, 240),
        Status::HertzPressure => RGBColor(228, 196, 240),
        Status::FilmThickness => RGBColor(250, 200, 150),
        Status::ReverseSlip => RGBColor(245, 225, 140),
        other => match status_swatch(other.as_str(), &[]) {
            Swatch::Hatched { fill, .. } => fill,
            _ => RGBColor(200, 200, 200),
        },
    }
}

/// One series to draw, with its legend label.
pub struct Labeled<'a> {
    pub label: &'a str,
    pub series: &'a TimeSeries,
}

/// Which figures a run gets.
#[derive(Debug, Clone, PartialEq)]
pub enum FigureSet {
    /// A launch: Figs. 5, 6, 7 and the cavity over vehicle speed.
    Launch,
    /// A speed-time table (a drive cycle, a CSV profile): the cycle figures over time and
    /// Fig. 6; `name` titles them (e.g. `drive cycle udds`).
    Cycle { name: String },
}

impl FigureSet {
    /// The rule: a [`Profile::Table`] (`cycle:NAME`, `csv:FILE`) is a cycle, the
    /// constant-acceleration launches (the paper's among them) and the full-load launch are
    /// launches. `arg` is the profile as the user named it (`cycle:udds`, `csv:dir/t.csv`).
    pub fn for_profile(profile: &Profile, arg: &str) -> FigureSet {
        match profile {
            Profile::Table { .. } => FigureSet::Cycle {
                name: if let Some(c) = arg.strip_prefix("cycle:") {
                    format!("drive cycle {c}")
                } else if let Some(f) = arg.strip_prefix("csv:") {
                    let file = Path::new(f).file_name().map_or(f.into(), |n| n.to_string_lossy());
                    format!("profile {file}")
                } else {
                    format!("profile {arg}")
                },
            },
            Profile::ConstantAcceleration { .. } | Profile::FullLoad { .. } => FigureSet::Launch,
        }
    }
}

/// A labelled quantity of a step, None where it is undefined.
type Getter<'a> = &'a dyn Fn(&StepRecord) -> Option<f64>;

/// Seconds each step stands for: to the next step (the last: as long as the one before).
fn step_seconds(s: &TimeSeries) -> Vec<f64> {
    let st = &s.steps;
    (0..st.len())
        .map(|k| {
            let dt = match (k.checked_sub(1).map(|j| &st[j]), st.get(k + 1)) {
                (_, Some(n)) => n.time - st[k].time,
                (Some(p), None) => st[k].time - p.time,
                (None, None) => 0.0,
            };
            dt.max(0.0)
        })
        .collect()
}

/// What the engine does in a step of a cycle.
#[derive(Debug, Clone, Copy, PartialEq)]
enum EngineUse {
    /// Drives through the clutch: a point on the map.
    Driving,
    /// Runs with the clutch open (standstill, overrun): idling, or spinning down to idle.
    ClutchOpen,
    /// Off (stop-start).
    Off,
    /// Turned by the wheels at fuel cut-off, the clutch closed (a p1/p2 motor regenerating
    /// through the cavity, phase regen): below the map's zero torque, no point.
    Motored,
}

fn engine_use(r: &StepRecord) -> EngineUse {
    if !r.engine_on {
        EngineUse::Off
    } else if r.phase == Phase::Drive {
        EngineUse::Driving
    } else if r.phase == Phase::Regen {
        EngineUse::Motored
    } else {
        EngineUse::ClutchOpen
    }
}

/// The fuel map over a drive cycle: brake-specific fuel consumption contours and the
/// optimal operating line under the incidence.
struct FuelMap {
    name: String,
    contours: Vec<Contour>,
    /// The optimal operating line, (rpm, N·m).
    line: Vec<(f64, f64)>,
}

/// One BSFC level [g/kWh] and its segments ((rpm, N·m) pairs).
struct Contour {
    level: f64,
    segments: Vec<[(f64, f64); 2]>,
}

/// Brake-specific fuel consumption [g/kWh] at `omega` [rad/s], `torque` [N·m]; None where the
/// engine does not run there (below idle, above the full-load curve, no brake power).
pub fn bsfc(e: &EngineData, omega: f64, torque: f64) -> Option<f64> {
    let p = omega * torque;
    let ok = torque > 0.0
        && omega >= e.idle_speed() * (1.0 - 1e-9)
        && omega <= e.max_speed() * (1.0 + 1e-9)
        && torque <= e.full_load_torque_at(omega) * (1.0 + 1e-9);
    (ok && p > 0.0).then(|| e.fuel_rate(omega, torque) / p * 3.6e6)
}

/// BSFC contours over idle..max speed × 0..`t_max`: levels at fixed multiples of the
/// map's least BSFC (rounded to 5 g/kWh), traced by marching squares on a 120 × 90 grid.
fn bsfc_contours(e: &EngineData, t_max: f64) -> Vec<Contour> {
    const NXC: usize = 120;
    const NYC: usize = 90;
    let (lo, hi) = (e.idle_speed_rpm, e.max_speed_rpm);
    let rpm = |i: usize| lo + (hi - lo) * i as f64 / NXC as f64;
    let tq = |j: usize| t_max * (j + 1) as f64 / (NYC + 1) as f64;
    let v: Vec<Vec<Option<f64>>> = (0..=NXC)
        .map(|i| (0..=NYC).map(|j| bsfc(e, rpm_to_rad_s(rpm(i)), tq(j))).collect())
        .collect();
    let b_min = v
        .iter()
        .flatten()
        .flatten()
        .cloned()
        .fold(f64::INFINITY, f64::min);
    if !b_min.is_finite() {
        return Vec::new();
    }
    let mut levels: Vec<f64> = [1.03, 1.08, 1.15, 1.25, 1.4, 1.6, 2.0, 3.0]
        .iter()
        .map(|f| (b_min * f / 5.0).round() * 5.0)
        .filter(|l| *l > b_min)
        .collect();
    levels.dedup();
    levels
        .into_iter()
        .map(|level| {
            let mut segments = Vec::new();
            for i in 0..NXC {
                for j in 0..NYC {
                    let c = [(i, j), (i + 1, j), (i + 1, j + 1), (i, j + 1)];
                    let Some(vals) = c.iter().map(|&(a, b)| v[a][b]).collect::<Option<Vec<f64>>>() else {
                        continue;
                    };
                    let pts: Vec<(f64, f64)> = (0..4)
                        .filter_map(|k| {
                            let (a, b) = (k, (k + 1) % 4);
                            if (vals[a] < level) == (vals[b] < level) {
                                return None;
                            }
                            let f = (level - vals[a]) / (vals[b] - vals[a]);
                            let (pa, pb) = ((rpm(c[a].0), tq(c[a].1)), (rpm(c[b].0), tq(c[b].1)));
                            Some((pa.0 + f * (pb.0 - pa.0), pa.1 + f * (pb.1 - pa.1)))
                        })
                        .collect();
                    // Two crossings: one segment; four (a saddle): two, in edge order.
                    for pair in pts.chunks_exact(2) {
                        segments.push([pair[0], pair[1]]);
                    }
                }
            }
            Contour { level, segments }
        })
        .filter(|c| !c.segments.is_empty())
        .collect()
}

/// Fig. 5: time spent per engine speed × torque cell (viridis, square-root scale to show
/// short stays; a colour bar in seconds) over the full-load curve, one panel per series.
/// Over a cycle (`fuel` set): only the steps the engine drives, over the BSFC contours and
/// the optimal operating line; the cells the running engine visits with the clutch open
/// outlined; the seconds driving, with the clutch open and with the engine off named.
struct EngineIncidence<'a> {
    engine: &'a EngineData,
    cases: &'a [Labeled<'a>],
    fuel: Option<FuelMap>,
}

const NX: usize = 40;
const NY: usize = 30;

impl EngineIncidence<'_> {
    /// Largest speed [rpm], lowest and largest torque [N·m] of the axes.
    fn extent(&self) -> (f64, f64, f64) {
        let rpm_max = self.engine.max_speed_rpm * 1.02;
        let t_max = self.engine.full_load_torque.iter().cloned().fold(0.0, f64::max) * 1.15;
        // Over a cycle, engine drag (a negative torque, clutch closed or open) stays on the axes.
        let t_lo = if self.fuel.is_some() {
            let least = self
                .cases
                .iter()
                .flat_map(|c| &c.series.steps)
                .filter(|r| r.engine_on)
                .map(|r| r.engine_torque)
                .fold(0.0, f64::min);
            1.1 * least
        } else {
            0.0
        };
        (rpm_max, t_lo, t_max.max(1.0))
    }

    fn counted(&self, r: &StepRecord) -> bool {
        self.fuel.is_none() || engine_use(r) == EngineUse::Driving
    }

    /// Seconds per cell, row-major (torque rows).
    fn histogram(&self, s: &TimeSeries) -> Vec<f64> {
        let (rpm_max, t_lo, t_max) = self.extent();
        let mut hist = vec![0.0; NX * NY];
        for (r, dt) in s.steps.iter().zip(step_seconds(s)) {
            if !self.counted(r) {
                continue;
            }
            let x = rad_s_to_rpm(r.engine_speed) / rpm_max;
            let y = (r.engine_torque - t_lo) / (t_max - t_lo);
            if (0.0..1.0).contains(&x) && (0.0..1.0).contains(&y) {
                hist[(y * NY as f64) as usize * NX + (x * NX as f64) as usize] += dt;
            }
        }
        hist
    }

    fn legend_items(&self) -> Vec<(Swatch, String)> {
        let mut items = vec![(Swatch::Line(BLACK), "full-load torque".to_string())];
        if self.fuel.is_some() {
            items.push((Swatch::Line(CONTOUR_COLOR), "BSFC contour [g/kWh]".to_string()));
            items.push((Swatch::Line(LINE_COLOR), "optimal operating line".to_string()));
            items.push((
                Swatch::Box(WHITE),
                "engine running, clutch open (standstill, overrun): cells visited".to_string(),
            ));
        }
        items
    }

    /// A cycle panel's caption: seconds driving (on the map), idling declutched, off, and
    /// (where there are any) motored at fuel cut-off.
    fn seconds_caption(c: &Labeled) -> String {
        let mut t = [0.0; 4];
        for (r, dt) in c.series.steps.iter().zip(step_seconds(c.series)) {
            t[engine_use(r) as usize] += dt;
        }
        let motored = if t[3] > 0.0 {
            format!(", motored at fuel cut-off {:.0} s", t[3])
        } else {
            String::new()
        };
        format!(
            "{}: driving {:.0} s, clutch open {:.0} s, engine off {:.0} s{motored}",
            c.label, t[0], t[1], t[2]
        )
    }
}

/// The colour of the BSFC contours and their labels in `cycle_engine_map`.
pub const CONTOUR_COLOR: RGBColor = RGBColor(60, 60, 60);
const LINE_COLOR: RGBColor = RGBColor(214, 39, 40);

impl Figure for EngineIncidence<'_> {
    fn size(&self) -> (u32, u32) {
        let each = if self.fuel.is_some() { 640 } else { 560 };
        (W.max(each * self.cases.len() as u32 + 120), H)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        root.fill(&WHITE).map_err(e2s)?;
        let head = match &self.fuel {
            None => "Engine operating points: time spent per speed × torque cell (Fig. 5)".to_string(),
            Some(f) => format!(
                "Engine operating points over its fuel map, {}: time driving per speed × torque cell",
                f.name
            ),
        };
        let rest = title(root, &head)?;
        let items = self.legend_items();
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
        let (rpm_max, t_lo, t_max) = self.extent();
        let (dx, dy) = (rpm_max / NX as f64, (t_max - t_lo) / NY as f64);
        for ((panel, c), hist) in body
            .split_evenly((1, self.cases.len().max(1)))
            .iter()
            .zip(self.cases)
            .zip(&hists)
        {
            let caption = match self.fuel {
                None => c.label.to_string(),
                Some(_) => Self::seconds_caption(c),
            };
            panel
                .draw(&Text::new(caption, (80, 6), ("sans-serif", 16)))
                .map_err(e2s)?;
            let mut ch = chart(panel, frame, 0.0..rpm_max, t_lo..t_max)?;
            mesh(&mut ch, Some("engine speed [rpm]"), "engine torque [N·m]", true)?;
            let cells: Vec<[(f64, f64); 2]> = hist
                .iter()
                .enumerate()
                .filter(|(_, t)| **t > 0.0)
                .map(|(k, _)| {
                    let (i, j) = ((k % NX) as f64, (k / NX) as f64);
                    [(i * dx, t_lo + j * dy), ((i + 1.0) * dx, t_lo + (j + 1.0) * dy)]
                })
                .collect();
            ch.draw_series(
                hist.iter()
                    .filter(|t| **t > 0.0)
                    .zip(&cells)
                    .map(|(t, cell)| Rectangle::new(*cell, scale.color(*t).filled())),
            )
            .map_err(e2s)?;
            if let Some(fuel) = &self.fuel {
                draw_fuel_map(&mut ch, panel, fuel, &cells)?;
                // The engine running with the clutch open: an outlined cell per cell it visits.
                let mut idle: Vec<(i64, i64)> = c
                    .series
                    .steps
                    .iter()
                    .filter(|r| engine_use(r) == EngineUse::ClutchOpen)
                    .map(|r| {
                        (
                            (rad_s_to_rpm(r.engine_speed) / dx).floor() as i64,
                            ((r.engine_torque - t_lo) / dy).floor() as i64,
                        )
                    })
                    .collect();
                idle.sort_unstable();
                idle.dedup();
                ch.draw_series(idle.iter().map(|&(i, j)| {
                    let (x, y) = (i as f64 * dx, t_lo + j as f64 * dy);
                    Rectangle::new([(x, y), (x + dx, y + dy)], BLACK.stroke_width(2))
                }))
                .map_err(e2s)?;
            }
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

/// The BSFC contours, their labels (white boxes where no occupied cell, other label or the
/// plot's edge is) and the operating line on a panel of [`EngineIncidence`].
fn draw_fuel_map<DB: DrawingBackend>(
    ch: &mut crate::plot::common::Chart<DB>,
    panel: &DrawingArea<DB, Shift>,
    fuel: &FuelMap,
    cells: &[[(f64, f64); 2]],
) -> DrawResult {
    let style = CONTOUR_COLOR.mix(0.55).stroke_width(1);
    for c in &fuel.contours {
        ch.draw_series(c.segments.iter().map(|s| PathElement::new(s.to_vec(), style)))
            .map_err(e2s)?;
    }
    ch.draw_series(LineSeries::new(
        fuel.line.iter().copied(),
        LINE_COLOR.stroke_width(2),
    ))
    .map_err(e2s)?;
    // Labels, in pixels of the panel.
    let (bx, by) = panel.get_base_pixel();
    let px = |p: &(f64, f64)| {
        let (x, y) = ch.backend_coord(p);
        (x - bx, y - by)
    };
    let occupied: Vec<(i32, i32, i32, i32)> = cells
        .iter()
        .map(|[a, b]| {
            let (pa, pb) = (px(a), px(b));
            (pa.0.min(pb.0), pa.0.max(pb.0), pa.1.min(pb.1), pa.1.max(pb.1))
        })
        .collect();
    let (xr, yr) = (ch.x_range(), ch.y_range());
    let (plot_x0, plot_y1) = px(&(xr.start, yr.start));
    let (plot_x1, plot_y0) = px(&(xr.end, yr.end));
    let overlaps =
        |a: &(i32, i32, i32, i32), b: &(i32, i32, i32, i32)| a.0 < b.1 && b.0 < a.1 && a.2 < b.3 && b.2 < a.3;
    let mut placed: Vec<(i32, i32, i32, i32)> = Vec::new();
    let font = LABEL_PX - 2;
    for c in &fuel.contours {
        let text = format!("{:.0}", c.level);
        let w = (0.62 * font as f64 * text.len() as f64).ceil() as i32 + 6;
        let h = font as i32 + 4;
        let mut mids: Vec<(i32, i32)> = c
            .segments
            .iter()
            .map(|[a, b]| px(&(0.5 * (a.0 + b.0), 0.5 * (a.1 + b.1))))
            .collect();
        // Rightmost first: the contours fan out towards high speed.
        mids.sort_by_key(|m| (-m.0, m.1));
        let spot = mids
            .into_iter()
            .map(|(x, y)| (x - w / 2, x + w / 2, y - h / 2, y + h / 2))
            .find(|b| {
                b.0 > plot_x0 + 4
                    && b.1 < plot_x1 - 4
                    && b.2 > plot_y0 + 4
                    && b.3 < plot_y1 - 4
                    && !placed
                        .iter()
                        .chain(&occupied)
                        .any(|o| overlaps(b, &(o.0 - 3, o.1 + 3, o.2 - 3, o.3 + 3)))
            });
        if let Some(b) = spot {
            panel
                .draw(&Rectangle::new([(b.0, b.2), (b.1, b.3)], WHITE.filled()))
                .map_err(e2s)?;
            panel
                .draw(&Text::new(
                    text,
                    (b.0 + 3, b.2 + 2),
                    ("sans-serif", font).into_font().color(&CONTOUR_COLOR),
                ))
                .map_err(e2s)?;
            placed.push(b);
        }
    }
    Ok(())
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
                ..Panel::default()
            })
            .collect(),
        // Each panel tall enough for its rotated y label (~200 px).
        size: (W, H.max(120 + 200 * ys.len() as u32)),
        ..LinePanels::default()
    }
}

fn kmh(r: &StepRecord) -> f64 {
    m_s_to_kmh(r.speed)
}

fn time(r: &StepRecord) -> f64 {
    r.time
}

/// A strip with one row per case of a step quantity's colour over time.
fn strip(title: &str, cases: &[Labeled], color: &dyn Fn(&StepRecord) -> RGBColor) -> Strip {
    Strip {
        title: title.to_string(),
        rows: cases
            .iter()
            .map(|c| {
                let steps: Vec<(f64, RGBColor)> = c.series.steps.iter().map(|r| (r.time, color(r))).collect();
                StripRow {
                    label: c.label.to_string(),
                    runs: runs(&steps),
                }
            })
            .collect(),
    }
}

fn phase_strip(cases: &[Labeled]) -> Strip {
    strip("phase", cases, &|r| phase_color(r.phase))
}

fn phase_legend() -> Vec<(Swatch, String)> {
    Phase::ALL
        .iter()
        .map(|p| (Swatch::Box(phase_color(*p)), format!("phase {}", p.as_str())))
        .collect()
}

/// Height of a cycle figure of `panels` line panels and strips of `rows` rows each.
fn cycle_height(panel_px: u32, panels: u32, strips: &[usize]) -> u32 {
    // Title, a legend of up to three rows, the x labels.
    34 + 80 + 50 + panel_px * panels + strips.iter().map(|&n| strip_height(n)).sum::<u32>()
}

/// `cycle_speed_trace`: the trace (wide, grey) and each case's achieved speed, the trace
/// miss (trace − achieved) and the phases over time.
fn speed_trace(name: &str, cases: &[Labeled]) -> LinePanels {
    let trace = |c: &Labeled| -> Vec<(f64, Option<f64>)> {
        c.series
            .steps
            .iter()
            .map(|r| (r.time, Some(m_s_to_kmh(r.trace_speed))))
            .collect()
    };
    let speed: [(&str, Getter); 2] = [
        ("vehicle speed [km/h]", &|r| Some(kmh(r))),
        ("trace − achieved [km/h]", &|r| {
            Some(m_s_to_kmh(r.speed_deficit()))
        }),
    ];
    let mut fig = panels(
        &format!("{name}: trace and achieved speed, the trace miss and the phases"),
        "time [s]",
        &time,
        &speed,
        cases,
    );
    if let Some(c) = cases.first() {
        fig.panels[0].guides.push(Guide {
            color: TRACE_COLOR,
            width: 6,
            points: trace(c),
        });
    }
    fig.legend_extra = std::iter::once((Swatch::Line(TRACE_COLOR), "trace".to_string()))
        .chain(phase_legend())
        .collect();
    fig.strips = vec![phase_strip(cases)];
    fig.size = (CW, cycle_height(260, 2, &[cases.len()]));
    fig
}

/// `cycle_cavity_state`: θ, ratio, cr and efficiency over time (lines break where the
/// cavity is not ok), the cavity status and the phases in strips.
fn cavity_state(name: &str, cases: &[Labeled], cvt: &[(&str, Getter)]) -> LinePanels {
    let mut fig = panels(
        &format!("Cavity over the {name} (lines break where the cavity is not ok: its status in the strip)"),
        "time [s]",
        &time,
        cvt,
        cases,
    );
    let present: Vec<Status> = Status::ALL
        .iter()
        .copied()
        .filter(|s| {
            cases
                .iter()
                .any(|c| c.series.steps.iter().any(|r| r.cavity_status == *s))
        })
        .collect();
    fig.legend_extra = present
        .iter()
        .map(|s| (Swatch::Box(status_color(*s)), format!("cavity {}", s.as_str())))
        .chain(phase_legend())
        .collect();
    fig.strips = vec![
        strip("cavity status", cases, &|r| status_color(r.cavity_status)),
        phase_strip(cases),
    ];
    fig.size = (
        CW,
        cycle_height(190, cvt.len() as u32, &[cases.len(), cases.len()]),
    );
    fig
}

/// Write the figures of `set` into `dir`; returns the files written.
pub fn write_figures(
    dir: &Path,
    engine: &EngineData,
    set: &FigureSet,
    cases: &[Labeled],
) -> Result<Vec<PathBuf>, PlotError> {
    let mut files = Vec::new();
    let cycle = match set {
        FigureSet::Launch => None,
        FigureSet::Cycle { name } => Some(name.as_str()),
    };
    let ok = |r: &StepRecord| r.cavity_status == Status::Ok;
    let cvt: [(&str, Getter); 4] = [
        ("tilt θ [deg]", &|r| Some(r.theta.to_degrees())),
        ("cavity ratio ω_out/ω_in [-]", &|r| ok(r).then_some(r.ratio)),
        ("global slip cr [%]", &|r| ok(r).then_some(100.0 * r.cr)),
        ("cavity efficiency [%]", &|r| {
            ok(r).then_some(100.0 * r.cvt_efficiency)
        }),
    ];
    if let Some(name) = cycle {
        files.extend(write_both(&speed_trace(name, cases), dir, "cycle_speed_trace")?);
        let t_max = EngineIncidence {
            engine,
            cases,
            fuel: None,
        }
        .extent()
        .2;
        let line = OperatingLine::new(engine)
            .points()
            .filter(|(_, w)| *w > 0.0)
            .map(|(p, w)| (rad_s_to_rpm(w), p / w))
            .collect();
        let fuel = FuelMap {
            name: name.to_string(),
            contours: bsfc_contours(engine, t_max),
            line,
        };
        files.extend(write_both(
            &EngineIncidence {
                engine,
                cases,
                fuel: Some(fuel),
            },
            dir,
            "cycle_engine_map",
        )?);
        files.extend(write_both(
            &cavity_state(name, cases, &cvt),
            dir,
            "cycle_cavity_state",
        )?);
    } else {
        files.extend(write_both(
            &EngineIncidence {
                engine,
                cases,
                fuel: None,
            },
            dir,
            "fig5_engine_incidence",
        )?);
    }
    let motor: [(&str, Getter); 3] = [
        ("motor speed [rpm]", &|r| Some(rad_s_to_rpm(r.motor_speed))),
        ("motor torque [N·m]", &|r| Some(r.motor_torque)),
        ("motor power [kW]", &|r| Some(r.motor_power * 1e-3)),
    ];
    let motor_title = match cycle {
        None => "Electric motor over the launch (Fig. 6)".to_string(),
        Some(name) => format!("Electric motor over the {name} (negative torque and power: regeneration)"),
    };
    let mut fig6 = panels(&motor_title, "time [s]", &time, &motor, cases);
    if cycle.is_some() {
        fig6.size.0 = CW;
    }
    files.extend(write_both(&fig6, dir, "fig6_motor")?);
    if cycle.is_some() {
        return Ok(files);
    }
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vehicle::Vehicle;

    #[test]
    fn tables_get_the_cycle_figures_and_launches_the_launch_figures() {
        let table = Profile::from_csv_str("time_s,speed_kmh\n0,0\n5,20\n", "t.csv").unwrap();
        assert_eq!(
            FigureSet::for_profile(&table, "csv:some/dir/t.csv"),
            FigureSet::Cycle {
                name: "profile t.csv".into()
            }
        );
        let udds = Profile::cycle("udds").unwrap();
        assert_eq!(
            FigureSet::for_profile(&udds, "cycle:udds"),
            FigureSet::Cycle {
                name: "drive cycle udds".into()
            }
        );
        assert_eq!(
            FigureSet::for_profile(&Profile::paper(), "paper"),
            FigureSet::Launch
        );
        assert_eq!(
            FigureSet::for_profile(&Profile::full_load(), "full-load"),
            FigureSet::Launch
        );
    }

    #[test]
    fn bsfc_contours_lie_on_their_level_inside_the_engines_range() {
        let e = Vehicle::default().engine;
        let w = rpm_to_rad_s(3000.0);
        let b = bsfc(&e, w, 100.0).unwrap();
        assert!((b - e.fuel_rate(w, 100.0) / (w * 100.0) * 3.6e6).abs() < 1e-9);
        assert!(bsfc(&e, w, 0.0).is_none());
        assert!(bsfc(&e, w, e.full_load_torque_at(w) + 1.0).is_none());
        assert!(bsfc(&e, rpm_to_rad_s(e.idle_speed_rpm - 50.0), 50.0).is_none());
        let t_max = 1.15 * e.full_load_torque.iter().cloned().fold(0.0, f64::max);
        let c = bsfc_contours(&e, t_max);
        assert!(c.len() >= 5, "{} levels", c.len());
        assert!(c.windows(2).all(|p| p[0].level < p[1].level));
        for k in &c {
            for p in k.segments.iter().flatten() {
                let b = bsfc(&e, rpm_to_rad_s(p.0), p.1).expect("on the map");
                // Linear interpolation along a grid edge of 45 rpm × 2 N·m.
                assert!(
                    (b / k.level - 1.0).abs() < 0.02,
                    "{} g/kWh at {p:?} on {}",
                    b,
                    k.level
                );
            }
        }
    }
}
