//! The sweep's table schemas (units per column) and row writers.
//!
//! - `designs`: one row per design: every input parameter, ids, status and summary metrics
//!   over the design's map points that solved `ok` (NaN when none did).
//! - `maps`: one row per (design, operating point).
//! - `launches`: one row per (design, requested launch, time step): the key columns then
//!   the vehicle module's [`SERIES_COLUMNS`].
//!
//! Launch summary columns of `designs` exist for every launch of [`LAUNCHES`] whether
//! requested or not (one schema for every sweep); `{launch}_status` says which apply and
//! the values are null where they do not (never NaN as a marker).

use super::generate::{id_hex, Generated, PointSpec};
use super::spec::LAUNCHES;
use crate::design::RANGES;
use crate::output::{ColumnSpec, Kind, TableWriter};
use crate::physics::{CavityResult, Status};
use crate::vehicle::launch::{LaunchSummary, StepRecord};
use crate::vehicle::series::{push_step, SERIES_COLUMNS};
use crate::vehicle::VehicleError;
use std::sync::OnceLock;

/// Column name of a design field path: dots become underscores.
pub fn field_column(path: &str) -> String {
    path.replace('.', "_")
}

fn leak(s: String) -> &'static str {
    Box::leak(s.into_boxed_str())
}

/// Columns of `designs` (built once per process).
pub fn design_columns() -> &'static [ColumnSpec] {
    static COLS: OnceLock<Vec<ColumnSpec>> = OnceLock::new();
    COLS.get_or_init(|| {
        let mut c = vec![
            ColumnSpec::new(
                "design_id",
                Kind::Str,
                "",
                "stable hash of every parameter (16 hex digits)",
            ),
            ColumnSpec::new(
                "cavity_id",
                Kind::Str,
                "",
                "stable hash of the cavity parameters only",
            ),
            ColumnSpec::new("design_index", Kind::U64, "-", "index of the design in the sweep"),
        ];
        for r in RANGES {
            let kind = if matches!(r.field, "rollers_per_cavity" | "cavities") {
                Kind::U32
            } else {
                Kind::F64
            };
            c.push(ColumnSpec::new(
                leak(field_column(r.field)),
                kind,
                r.unit,
                leak(format!("design field {}", r.field)),
            ));
        }
        c.extend([
            ColumnSpec::new(
                "geometry_roller_rolling_radius",
                Kind::Str,
                "",
                "Eq. 6 reading: exact (R) or paper (r_R)",
            ),
            ColumnSpec::new(
                "lubricant_preset",
                Kind::Str,
                "",
                "preset the fluid started from (axis or base; custom if none); lubricant_* hold the values used",
            ),
            ColumnSpec::new(
                "placement",
                Kind::Str,
                "",
                "motor placement: none, p1_engine, p2_cvt_input, p3_driveshaft, p4_wheels",
            ),
            ColumnSpec::new("motor_power", Kind::F64, "W", "motor rated power"),
            ColumnSpec::new("motor_max_speed", Kind::F64, "rad/s", "motor maximum speed"),
            ColumnSpec::new(
                "motor_lambda",
                Kind::F64,
                "-",
                "motor field-weakening ratio ω_max/ω_base",
            ),
            ColumnSpec::new(
                "status",
                Kind::Str,
                "",
                "ok (all points ok), partial (some), else the most frequent failure",
            ),
            ColumnSpec::new("points", Kind::U32, "-", "map points solved"),
            ColumnSpec::new("points_ok", Kind::U32, "-", "map points with status ok"),
            ColumnSpec::new(
                "efficiency_best",
                Kind::F64,
                "-",
                "best map efficiency over ok points",
            ),
            ColumnSpec::new(
                "efficiency_mean",
                Kind::F64,
                "-",
                "mean map efficiency over ok points",
            ),
            ColumnSpec::new(
                "cr_min",
                Kind::F64,
                "-",
                "smallest global slip coefficient over ok points",
            ),
            ColumnSpec::new(
                "cr_max",
                Kind::F64,
                "-",
                "largest global slip coefficient over ok points",
            ),
            ColumnSpec::new(
                "ratio_min",
                Kind::F64,
                "-",
                "smallest actual ratio over ok points",
            ),
            ColumnSpec::new("ratio_max", Kind::F64, "-", "largest actual ratio over ok points"),
            ColumnSpec::new(
                "p0_max",
                Kind::F64,
                "Pa",
                "largest Hertz pressure (either contact) over ok points",
            ),
            ColumnSpec::new(
                "film_min",
                Kind::F64,
                "m",
                "thinnest central film (either contact) over ok points",
            ),
        ]);
        for l in LAUNCHES {
            c.push(ColumnSpec::new(
                leak(format!("{l}_status")),
                Kind::Str,
                "",
                leak(format!(
                    "launch {l}: ok (within the trace-miss tolerances: speed 1 m/s, distance \
                     0.1 %), trace_miss (beyond them), engine_overspeed, motor_never_runs / \
                     invalid_case (rejected before running), not_requested; the other {l}_* \
                     columns are null unless the launch ran"
                )),
            ));
            for (name, kind, unit, what) in LAUNCH_METRICS {
                c.push(ColumnSpec::new(
                    leak(format!("{l}_{name}")),
                    *kind,
                    unit,
                    leak(format!("launch {l}: {what}")),
                ));
            }
        }
        c
    })
}

/// Per-launch summary metrics of `designs` (column suffix, kind, unit, description), in
/// [`push_design_row`]'s order.
const LAUNCH_METRICS: &[(&str, Kind, &str, &str)] = &[
    ("steps", Kind::OptU32, "-", "time steps"),
    ("final_speed_kmh", Kind::OptF64, "km/h", "speed at the last step"),
    (
        "motor_energy_j",
        Kind::OptF64,
        "J",
        "mechanical energy the motor delivered",
    ),
    (
        "motor_alone_until_kmh",
        Kind::OptF64,
        "km/h",
        "speed up to which the motor covers all its shaft asks for (null: never)",
    ),
    (
        "motor_active_until_kmh",
        Kind::OptF64,
        "km/h",
        "highest speed at which the motor gives torque (null: never)",
    ),
    (
        "cr_min",
        Kind::OptF64,
        "-",
        "smallest global slip over steps whose cavity solve is ok",
    ),
    (
        "cr_max",
        Kind::OptF64,
        "-",
        "largest global slip over steps whose cavity solve is ok",
    ),
    (
        "cvt_efficiency_mean",
        Kind::OptF64,
        "-",
        "cavity energy efficiency over ok steps (null: none)",
    ),
    (
        "engine_energy_j",
        Kind::OptF64,
        "J",
        "mechanical energy the engine delivered",
    ),
    ("fuel_g", Kind::OptF64, "g", "fuel burnt"),
    (
        "time_to_100_kmh_s",
        Kind::OptF64,
        "s",
        "time to 100 km/h (null: not reached)",
    ),
    (
        "gross_slip_steps",
        Kind::OptU32,
        "-",
        "steps whose cavity solve is gross_slip",
    ),
    (
        "cavity_not_ok_steps",
        Kind::OptU32,
        "-",
        "steps whose cavity solve is not ok",
    ),
    (
        "engine_overload_steps",
        Kind::OptU32,
        "-",
        "steps the engine could not carry (run at full load, behind the trace)",
    ),
    (
        "unmet_demand_steps",
        Kind::OptU32,
        "-",
        "steps with wheel torque not delivered",
    ),
    (
        "trace_miss_speed_kmh",
        Kind::OptF64,
        "km/h",
        "largest speed deficit against the trace",
    ),
    (
        "trace_miss_distance_fraction",
        Kind::OptF64,
        "-",
        "distance deficit over the trace's distance",
    ),
    ("steps_behind", Kind::OptU32, "-", "steps behind the trace"),
];

/// What a design's row says about one launch of [`LAUNCHES`].
#[derive(Debug, Clone, Copy)]
pub enum LaunchCell<'a> {
    NotRequested,
    /// Rejected before running (e.g. the motor can never run at this placement).
    Rejected(&'static str),
    Ran(&'a LaunchSummary),
}

impl LaunchCell<'_> {
    /// The status of a case that [`crate::vehicle::launch::LaunchCase::validate`] rejected.
    pub fn rejection(e: &VehicleError) -> &'static str {
        match e {
            VehicleError::MotorNeverRuns { .. } => "motor_never_runs",
            _ => "invalid_case",
        }
    }
}

/// Columns of `launches`: keys, then the time series of [`SERIES_COLUMNS`].
pub fn launch_columns() -> &'static [ColumnSpec] {
    static COLS: OnceLock<Vec<ColumnSpec>> = OnceLock::new();
    COLS.get_or_init(|| {
        let mut c = vec![
            ColumnSpec::new("design_id", Kind::Str, "", "design (see designs.parquet)"),
            ColumnSpec::new("design_index", Kind::U64, "-", "index of the design in the sweep"),
            ColumnSpec::new(
                "placement",
                Kind::Str,
                "",
                "motor placement: none, p1_engine, p2_cvt_input, p3_driveshaft, p4_wheels",
            ),
            ColumnSpec::new(
                "launch",
                Kind::Str,
                "",
                "launch name: paper_25s, full_load_100kmh",
            ),
        ];
        c.extend_from_slice(SERIES_COLUMNS);
        c
    })
}

/// Append one launch step row.
pub fn push_launch_row(w: &mut TableWriter, g: &Generated, launch: &str, r: &StepRecord) {
    let mut row = w.row();
    row.str(&id_hex(g.design_id))
        .u64(g.index)
        .str(g.powertrain.placement.as_str())
        .str(launch);
    push_step(&mut row, r);
}

/// Columns of `maps`.
pub const MAP_COLUMNS: &[ColumnSpec] = &[
    ColumnSpec::new("design_id", Kind::Str, "", "design (see designs.parquet)"),
    ColumnSpec::new("design_index", Kind::U64, "-", "index of the design in the sweep"),
    ColumnSpec::new(
        "point_index",
        Kind::U32,
        "-",
        "index of the point in the design's grid",
    ),
    ColumnSpec::new(
        "theta",
        Kind::F64,
        "rad",
        "roller tilt θ (> 0 reduction); NaN if the ratio target is unreachable",
    ),
    ColumnSpec::new("theta_deg", Kind::F64, "deg", "roller tilt θ in degrees"),
    ColumnSpec::new(
        "ratio_target",
        Kind::F64,
        "-",
        "grid's target ideal ratio (ratio grids), NaN for θ grids",
    ),
    ColumnSpec::new("ratio_ideal", Kind::F64, "-", "Y_E/Y_S (Eq. 1)"),
    ColumnSpec::new("input_torque", Kind::F64, "N·m", "torque into one cavity"),
    ColumnSpec::new("input_speed", Kind::F64, "rad/s", "input disk speed"),
    ColumnSpec::new(
        "status",
        Kind::Str,
        "",
        "ok, infeasible_geometry, gross_slip, no_load, not_converged",
    ),
    ColumnSpec::new("ratio", Kind::F64, "-", "ω_out/ω_in"),
    ColumnSpec::new("efficiency", Kind::F64, "-", "T_out ω_out / (T_in ω_in)"),
    ColumnSpec::new(
        "cr",
        Kind::F64,
        "-",
        "global slip coefficient 1 − ratio/ratio_ideal",
    ),
    ColumnSpec::new("slip_in", Kind::F64, "-", "input contact speed slip"),
    ColumnSpec::new("slip_out", Kind::F64, "-", "output contact speed slip"),
    ColumnSpec::new("roller_speed", Kind::F64, "rad/s", "roller spin speed ω_R"),
    ColumnSpec::new("output_speed", Kind::F64, "rad/s", "output disk speed ω_S"),
    ColumnSpec::new(
        "output_torque",
        Kind::F64,
        "N·m",
        "torque delivered by the output disk (one cavity)",
    ),
    ColumnSpec::new("input_power", Kind::F64, "W", "input power (one cavity)"),
    ColumnSpec::new("output_power", Kind::F64, "W", "output power (one cavity)"),
    ColumnSpec::new("loss_slip", Kind::F64, "W", "slip loss (one cavity)"),
    ColumnSpec::new("loss_side_slip", Kind::F64, "W", "side-slip loss (one cavity)"),
    ColumnSpec::new("loss_spin", Kind::F64, "W", "spin loss (one cavity)"),
    ColumnSpec::new("loss_bearing", Kind::F64, "W", "roller bearing loss (one cavity)"),
    ColumnSpec::new("normal_load_in", Kind::F64, "N", "input contact normal load"),
    ColumnSpec::new("normal_load_out", Kind::F64, "N", "output contact normal load"),
    ColumnSpec::new("p0_in", Kind::F64, "Pa", "input contact maximum Hertz pressure"),
    ColumnSpec::new("p0_out", Kind::F64, "Pa", "output contact maximum Hertz pressure"),
    ColumnSpec::new("film_in", Kind::F64, "m", "input contact central film thickness"),
    ColumnSpec::new(
        "film_out",
        Kind::F64,
        "m",
        "output contact central film thickness",
    ),
    ColumnSpec::new(
        "spin_pole_r_in",
        Kind::F64,
        "-",
        "input contact normalised spin-pole radius",
    ),
    ColumnSpec::new(
        "spin_pole_r_out",
        Kind::F64,
        "-",
        "output contact normalised spin-pole radius",
    ),
    ColumnSpec::new(
        "evaluations",
        Kind::U32,
        "-",
        "traction-integral evaluations of the solve",
    ),
];

/// Append one map row.
pub fn push_map_row(w: &mut TableWriter, g: &Generated, point_index: u32, p: &PointSpec, r: &CavityResult) {
    let theta = p.theta.unwrap_or(f64::NAN);
    let mut row = w.row();
    row.str(&id_hex(g.design_id))
        .u64(g.index)
        .u32(point_index)
        .f64(theta)
        .f64(theta.to_degrees())
        .f64(p.ratio_target)
        .f64(r.ratio_ideal)
        .f64(p.input_torque)
        .f64(p.input_speed)
        .str(r.status.as_str())
        .f64(r.ratio)
        .f64(r.efficiency)
        .f64(r.cr)
        .f64(r.slip_in)
        .f64(r.slip_out)
        .f64(r.roller_speed)
        .f64(r.output_speed)
        .f64(r.output_torque)
        .f64(r.input_power)
        .f64(r.output_power)
        .f64(r.losses.slip)
        .f64(r.losses.side_slip)
        .f64(r.losses.spin)
        .f64(r.losses.bearing)
        .f64(r.input.normal_load)
        .f64(r.output.normal_load)
        .f64(r.input.p0)
        .f64(r.output.p0)
        .f64(r.input.film_thickness)
        .f64(r.output.film_thickness)
        .f64(r.input.spin_pole_r)
        .f64(r.output.spin_pole_r)
        .u32(r.evaluations);
}

/// Summary of one design's map.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Summary {
    pub status: &'static str,
    pub points: u32,
    pub points_ok: u32,
    pub efficiency_best: f64,
    pub efficiency_mean: f64,
    pub cr_min: f64,
    pub cr_max: f64,
    pub ratio_min: f64,
    pub ratio_max: f64,
    pub p0_max: f64,
    pub film_min: f64,
}

/// Summarise a design's map results.
pub fn summarise<'a>(results: impl IntoIterator<Item = &'a CavityResult>) -> Summary {
    let mut counts = [0u32; Status::ALL.len()];
    let (mut n, mut nok) = (0u32, 0u32);
    let mut s = Summary {
        status: "ok",
        points: 0,
        points_ok: 0,
        efficiency_best: f64::NEG_INFINITY,
        efficiency_mean: 0.0,
        cr_min: f64::INFINITY,
        cr_max: f64::NEG_INFINITY,
        ratio_min: f64::INFINITY,
        ratio_max: f64::NEG_INFINITY,
        p0_max: f64::NEG_INFINITY,
        film_min: f64::INFINITY,
    };
    for r in results {
        n += 1;
        counts[r.status as usize] += 1;
        if r.status != Status::Ok {
            continue;
        }
        nok += 1;
        s.efficiency_best = s.efficiency_best.max(r.efficiency);
        s.efficiency_mean += r.efficiency;
        s.cr_min = s.cr_min.min(r.cr);
        s.cr_max = s.cr_max.max(r.cr);
        s.ratio_min = s.ratio_min.min(r.ratio);
        s.ratio_max = s.ratio_max.max(r.ratio);
        s.p0_max = s.p0_max.max(r.input.p0).max(r.output.p0);
        s.film_min = s
            .film_min
            .min(r.input.film_thickness)
            .min(r.output.film_thickness);
    }
    s.points = n;
    s.points_ok = nok;
    if nok == 0 {
        let nan = f64::NAN;
        s.efficiency_best = nan;
        s.efficiency_mean = nan;
        s.cr_min = nan;
        s.cr_max = nan;
        s.ratio_min = nan;
        s.ratio_max = nan;
        s.p0_max = nan;
        s.film_min = nan;
    } else {
        s.efficiency_mean /= nok as f64;
    }
    s.status = if n > 0 && nok == n {
        "ok"
    } else if nok > 0 {
        "partial"
    } else {
        // Most frequent failure (ties: the lower status code).
        let mut best = Status::NotConverged;
        let mut best_n = 0;
        for st in Status::ALL.iter().skip(1) {
            if counts[*st as usize] > best_n {
                best = *st;
                best_n = counts[*st as usize];
            }
        }
        if n == 0 {
            "no_load"
        } else {
            best.as_str()
        }
    };
    s
}

/// Append one designs row; `launches` holds one cell per entry of [`LAUNCHES`].
pub fn push_design_row(w: &mut TableWriter, g: &Generated, s: &Summary, launches: &[LaunchCell]) {
    debug_assert_eq!(launches.len(), LAUNCHES.len());
    let d = &g.design;
    let pt = &g.powertrain;
    let mut row = w.row();
    row.str(&id_hex(g.design_id))
        .str(&id_hex(g.cavity_id))
        .u64(g.index);
    for r in RANGES {
        let v = d.field(r.field).unwrap_or(f64::NAN);
        if matches!(r.field, "rollers_per_cavity" | "cavities") {
            row.u32(v as u32);
        } else {
            row.f64(v);
        }
    }
    row.str(d.geometry.roller_rolling_radius.as_str())
        .str(g.lubricant_preset)
        .str(pt.placement.as_str())
        .f64(pt.motor_power)
        .f64(pt.motor_max_speed)
        .f64(pt.motor_lambda)
        .str(s.status)
        .u32(s.points)
        .u32(s.points_ok)
        .f64(s.efficiency_best)
        .f64(s.efficiency_mean)
        .f64(s.cr_min)
        .f64(s.cr_max)
        .f64(s.ratio_min)
        .f64(s.ratio_max)
        .f64(s.p0_max)
        .f64(s.film_min);
    for cell in launches {
        let l = match cell {
            LaunchCell::Ran(l) => Some(*l),
            _ => None,
        };
        row.str(match cell {
            LaunchCell::NotRequested => "not_requested",
            LaunchCell::Rejected(why) => why,
            LaunchCell::Ran(l) => l.status.as_str(),
        });
        let n = |f: fn(&LaunchSummary) -> usize| l.map(|l| f(l).min(u32::MAX as usize) as u32);
        let x = |f: fn(&LaunchSummary) -> Option<f64>| l.and_then(f);
        row.opt_u32(n(|l| l.steps))
            .opt_f64(x(|l| Some(l.final_speed_kmh)))
            .opt_f64(x(|l| Some(l.motor_energy_j)))
            .opt_f64(x(|l| l.motor_alone_until_kmh))
            .opt_f64(x(|l| l.motor_active_until_kmh))
            .opt_f64(x(|l| l.cr_min))
            .opt_f64(x(|l| l.cr_max))
            .opt_f64(x(|l| l.cvt_efficiency_mean))
            .opt_f64(x(|l| Some(l.engine_energy_j)))
            .opt_f64(x(|l| Some(l.fuel_g)))
            .opt_f64(x(|l| l.time_to_100_kmh_s))
            .opt_u32(n(|l| l.gross_slip_steps))
            .opt_u32(n(|l| l.cavity_not_ok_steps))
            .opt_u32(n(|l| l.engine_overload_steps))
            .opt_u32(n(|l| l.unmet_demand_steps))
            .opt_f64(x(|l| Some(l.trace_miss_speed_kmh)))
            .opt_f64(x(|l| Some(l.trace_miss_distance_fraction)))
            .opt_u32(n(|l| l.steps_behind));
    }
}
