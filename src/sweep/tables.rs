//! The sweep's tables: one column list per table (name, type, unit, description and the
//! accessor that reads the value from a row), which gives both its schema and its rows.
//!
//! - `designs`: one row per design ([`DesignRow`]): every input parameter, ids, status and
//!   summary metrics over the design's map points that solved `ok` (null when none did).
//! - `maps`: one row per (design, operating point) ([`MapRow`]).
//! - `launches`: one row per (design, requested launch, time step) ([`LaunchRow`]): the key
//!   columns then the vehicle module's [`step_columns`].
//! - `vehicle_maps`: one row per node of each cavity map the launches ran on
//!   ([`VehicleMapRow`]): the cavity, then the map module's [`map_node_columns`].
//!
//! Launch summary columns of `designs` exist for every launch of [`super::spec::LAUNCHES`] and every
//! drive cycle of [`super::spec::CYCLES`] whether requested or not (one schema for every
//! sweep); `{launch}_status` says which apply and the values are null where they do not
//! (never NaN as a marker).

use super::generate::{id_hex, Generated, PointSpec};
use super::spec::runs;
use crate::design::RANGES;
use crate::output::{Column, Rows, Table, TableWriter};
use crate::physics::{CavityResult, Status};
use crate::vehicle::cavity_map::{map_node_columns, MapNodes, NodeRow};
use crate::vehicle::launch::{LaunchSummary, StepRecord};
use crate::vehicle::series::{step_columns, Series};
use crate::vehicle::VehicleError;
use std::borrow::Cow;
use std::sync::OnceLock;

/// Column name of a design field path: dots become underscores.
pub fn field_column(path: &str) -> String {
    path.replace('.', "_")
}

/// Rows of `designs`.
pub struct Designs;

/// What one `designs` row is read from.
pub struct DesignRow<'a> {
    pub design: &'a Generated,
    pub summary: &'a Summary,
    /// One cell per launch and cycle of [`runs`], in its order.
    pub launches: &'a [LaunchCell<'a>],
}

impl Rows for Designs {
    type Row<'r> = DesignRow<'r>;
}

/// Design fields written as u32 (counts); every other field is f64.
fn is_count(field: &str) -> bool {
    matches!(field, "rollers_per_cavity" | "cavities")
}

/// Columns of `designs` (built once per process).
pub fn design_columns() -> &'static Table<Designs> {
    static TABLE: OnceLock<Table<Designs>> = OnceLock::new();
    TABLE.get_or_init(|| {
        let mut c = vec![
            Column::str(
                "design_id",
                "",
                "stable hash of every parameter (16 hex digits)",
                |r: &DesignRow| id_hex(r.design.design_id).into(),
            ),
            Column::str(
                "cavity_id",
                "",
                "stable hash of the cavity parameters only",
                |r: &DesignRow| id_hex(r.design.cavity_id).into(),
            ),
            Column::u64(
                "design_index",
                "-",
                "index of the design in the sweep",
                |r: &DesignRow| r.design.index,
            ),
        ];
        for range in RANGES {
            let field = range.field;
            let value = move |r: &DesignRow| r.design.design.field(field).unwrap_or(f64::NAN);
            let (name, what) = (field_column(field), format!("design field {field}"));
            c.push(if is_count(field) {
                Column::u32(name, range.unit, what, move |r: &DesignRow| value(r) as u32)
            } else {
                Column::f64(name, range.unit, what, value)
            });
        }
        c.extend([
            Column::str(
                "geometry_roller_rolling_radius",
                "",
                "Eq. 6 reading: exact (R) or paper (r_R)",
                |r: &DesignRow| r.design.design.geometry.roller_rolling_radius.as_str().into(),
            ),
            Column::str(
                "lubricant_preset",
                "",
                "preset the fluid started from (axis or base; custom if none); lubricant_* hold the values used",
                |r: &DesignRow| r.design.lubricant_preset.into(),
            ),
            Column::str(
                "placement",
                "",
                "motor placement: none, p1_engine, p2_cvt_input, p3_driveshaft, p4_wheels",
                |r: &DesignRow| r.design.powertrain.placement.as_str().into(),
            ),
            Column::f64("motor_power", "W", "motor rated power", |r: &DesignRow| {
                r.design.powertrain.motor_power
            }),
            Column::f64("motor_max_speed", "rad/s", "motor maximum speed", |r: &DesignRow| {
                r.design.powertrain.motor_max_speed
            }),
            Column::f64(
                "motor_lambda",
                "-",
                "motor field-weakening ratio ω_max/ω_base",
                |r: &DesignRow| r.design.powertrain.motor_lambda,
            ),
            Column::str(
                "status",
                "",
                "ok (all points ok), partial (some), else the most frequent failure",
                |r: &DesignRow| r.summary.status.into(),
            ),
            Column::u32("points", "-", "map points solved", |r: &DesignRow| r.summary.points),
            Column::u32("points_ok", "-", "map points with status ok", |r: &DesignRow| {
                r.summary.points_ok
            }),
            Column::u32(
                "points_ok_warned",
                "-",
                "ok map points carrying soft validity warnings (docs/validity.md)",
                |r: &DesignRow| r.summary.points_ok_warned,
            ),
            Column::u32(
                "warnings",
                "-",
                "union (bitwise or) of the ok map points' warnings bitmasks",
                |r: &DesignRow| r.summary.warnings,
            ),
            Column::opt_f64(
                "efficiency_best",
                "-",
                "best map efficiency over ok points (null when none)",
                |r: &DesignRow| r.summary.value(r.summary.efficiency_best),
            ),
            Column::opt_f64(
                "efficiency_mean",
                "-",
                "mean map efficiency over ok points (null when none)",
                |r: &DesignRow| r.summary.value(r.summary.efficiency_mean),
            ),
            Column::opt_f64(
                "cr_min",
                "-",
                "smallest global slip coefficient over ok points (null when none)",
                |r: &DesignRow| r.summary.value(r.summary.cr_min),
            ),
            Column::opt_f64(
                "cr_max",
                "-",
                "largest global slip coefficient over ok points (null when none)",
                |r: &DesignRow| r.summary.value(r.summary.cr_max),
            ),
            Column::opt_f64(
                "ratio_min",
                "-",
                "smallest actual ratio over ok points (null when none)",
                |r: &DesignRow| r.summary.value(r.summary.ratio_min),
            ),
            Column::opt_f64(
                "ratio_max",
                "-",
                "largest actual ratio over ok points (null when none)",
                |r: &DesignRow| r.summary.value(r.summary.ratio_max),
            ),
            Column::opt_f64(
                "p0_max",
                "Pa",
                "largest Hertz pressure (either contact) over ok points (null when none)",
                |r: &DesignRow| r.summary.value(r.summary.p0_max),
            ),
            Column::opt_f64(
                "film_min",
                "m",
                "thinnest central film (either contact) over ok points (null when none)",
                |r: &DesignRow| r.summary.value(r.summary.film_min),
            ),
        ]);
        for (i, l) in runs().enumerate() {
            c.push(Column::str(
                format!("{l}_status"),
                "",
                format!(
                    "launch {l}: ok (within the trace-miss tolerances: speed 1 m/s, distance \
                     0.1 %), trace_miss (beyond them), engine_overspeed, motor_never_runs / \
                     invalid_case (rejected before running), not_requested; the other {l}_* \
                     columns are null unless the launch ran"
                ),
                move |r: &DesignRow| r.launches[i].status().into(),
            ));
            c.extend(launch_metrics(l, i));
        }
        Table::new(c)
    })
}

/// The summary columns of launch `l`, the `i`-th of [`runs`]: `{l}_{metric}`, null
/// unless the launch ran.
fn launch_metrics(l: &str, i: usize) -> Vec<Column<Designs>> {
    // Saturating count.
    let count = |name: &str, what: &str, get: fn(&LaunchSummary) -> usize| {
        Column::opt_u32(
            format!("{l}_{name}"),
            "-",
            format!("launch {l}: {what}"),
            move |r: &DesignRow| r.launches[i].ran().map(|s| get(s).min(u32::MAX as usize) as u32),
        )
    };
    let value = |name: &str, unit: &'static str, what: &str, get: fn(&LaunchSummary) -> Option<f64>| {
        Column::opt_f64(
            format!("{l}_{name}"),
            unit,
            format!("launch {l}: {what}"),
            move |r: &DesignRow| r.launches[i].ran().and_then(get),
        )
    };
    vec![
        count("steps", "time steps", |s| s.steps),
        value("final_speed_kmh", "km/h", "speed at the last step", |s| {
            Some(s.final_speed_kmh)
        }),
        value(
            "motor_energy_j",
            "J",
            "mechanical energy the motor delivered",
            |s| Some(s.motor_energy_j),
        ),
        value(
            "motor_alone_until_kmh",
            "km/h",
            "speed up to which the motor covers all its shaft asks for (null: never)",
            |s| s.motor_alone_until_kmh,
        ),
        value(
            "motor_active_until_kmh",
            "km/h",
            "highest speed at which the motor gives torque (null: never)",
            |s| s.motor_active_until_kmh,
        ),
        value(
            "cr_min",
            "-",
            "smallest global slip over steps whose cavity solve is ok",
            |s| s.cr_min,
        ),
        value(
            "cr_max",
            "-",
            "largest global slip over steps whose cavity solve is ok",
            |s| s.cr_max,
        ),
        value(
            "cvt_efficiency_mean",
            "-",
            "cavity energy efficiency over ok steps, powers along each step's flow (null: none)",
            |s| s.cvt_efficiency_mean,
        ),
        value(
            "engine_energy_j",
            "J",
            "mechanical energy the engine delivered",
            |s| Some(s.engine_energy_j),
        ),
        value("fuel_g", "g", "fuel burnt", |s| Some(s.fuel_g)),
        value(
            "time_to_100_kmh_s",
            "s",
            "time to 100 km/h (null: not reached)",
            |s| s.time_to_100_kmh_s,
        ),
        count(
            "gross_slip_steps",
            "steps whose cavity solve is gross_slip",
            |s| s.gross_slip_steps,
        ),
        count("cavity_not_ok_steps", "steps whose cavity solve is not ok", |s| {
            s.cavity_not_ok_steps
        }),
        count(
            "engine_overload_steps",
            "steps the engine could not carry (run at full load, behind the trace)",
            |s| s.engine_overload_steps,
        ),
        count(
            "unmet_demand_steps",
            "steps with wheel torque not delivered",
            |s| s.unmet_demand_steps,
        ),
        value(
            "trace_miss_speed_kmh",
            "km/h",
            "largest speed deficit against the trace",
            |s| Some(s.trace_miss_speed_kmh),
        ),
        value(
            "trace_miss_distance_fraction",
            "-",
            "distance deficit over the trace's distance",
            |s| Some(s.trace_miss_distance_fraction),
        ),
        count("steps_behind", "steps behind the trace", |s| s.steps_behind),
        value("distance_km", "km", "distance driven", |s| {
            Some(s.cycle.distance_km)
        }),
        value(
            "fuel_l_per_100km",
            "L/100km",
            "fuel per distance at 0.745 kg/L gasoline (null: no distance)",
            |s| s.cycle.fuel_l_per_100km,
        ),
        value(
            "co2_g_per_km",
            "g/km",
            "CO2 per distance at the EPA's 8,887 g per US gallon (null: no distance)",
            |s| s.cycle.co2_g_per_km,
        ),
        value(
            "delta_soc",
            "-",
            "change of the battery's state of charge (reported next to the fuel, never converted)",
            |s| Some(s.cycle.delta_soc),
        ),
        value(
            "battery_energy_out_j",
            "J",
            "battery internal energy discharged",
            |s| Some(s.cycle.battery_energy_out_j),
        ),
        value(
            "battery_energy_in_j",
            "J",
            "battery internal energy stored by regeneration",
            |s| Some(s.cycle.battery_energy_in_j),
        ),
        value(
            "regen_energy_j",
            "J",
            "mechanical energy the motor regenerated at its shaft (p1/p2: through the cavity)",
            |s| Some(s.cycle.regen_energy_j),
        ),
        value(
            "brake_energy_j",
            "J",
            "energy the friction brakes dissipated",
            |s| Some(s.cycle.brake_energy_j),
        ),
        value(
            "gross_slip_time_s",
            "s",
            "time the cavity was in gross (mass) slip",
            |s| Some(s.cycle.gross_slip_time_s),
        ),
    ]
}

/// What a design's row says about one launch or cycle of [`runs`].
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

    /// The `{launch}_status` value.
    pub fn status(&self) -> &'static str {
        match self {
            LaunchCell::NotRequested => "not_requested",
            LaunchCell::Rejected(why) => why,
            LaunchCell::Ran(l) => l.status.as_str(),
        }
    }

    /// The summary, where the launch ran.
    pub fn ran(&self) -> Option<&LaunchSummary> {
        match self {
            LaunchCell::Ran(l) => Some(l),
            _ => None,
        }
    }
}

/// Rows of `launches`.
pub struct Launches;

/// What one `launches` row is read from.
pub struct LaunchRow<'a> {
    pub design: &'a Generated,
    pub launch: &'a str,
    pub step: &'a StepRecord,
}

impl Rows for Launches {
    type Row<'r> = LaunchRow<'r>;
}

/// Columns of `launches`: keys, then the time series of [`step_columns`].
pub fn launch_columns() -> &'static Table<Launches> {
    static TABLE: OnceLock<Table<Launches>> = OnceLock::new();
    TABLE.get_or_init(|| {
        let mut c = vec![
            Column::str(
                "design_id",
                "",
                "design (see designs.parquet)",
                |r: &LaunchRow| id_hex(r.design.design_id).into(),
            ),
            Column::u64(
                "design_index",
                "-",
                "index of the design in the sweep",
                |r: &LaunchRow| r.design.index,
            ),
            Column::str(
                "placement",
                "",
                "motor placement: none, p1_engine, p2_cvt_input, p3_driveshaft, p4_wheels",
                |r: &LaunchRow| r.design.powertrain.placement.as_str().into(),
            ),
            Column::str(
                "launch",
                "",
                "launch name: paper_25s, full_load_100kmh, or a drive cycle: wltc_3b, udds, hwfet, us06",
                |r: &LaunchRow| Cow::Borrowed(r.launch),
            ),
        ];
        c.extend(
            step_columns()
                .into_iter()
                .map(|s: Column<Series>| s.nest(|r: &LaunchRow| r.step)),
        );
        Table::new(c)
    })
}

/// Append one launch step row.
pub fn push_launch_row(w: &mut TableWriter<Launches>, g: &Generated, launch: &str, r: &StepRecord) {
    w.push(&LaunchRow {
        design: g,
        launch,
        step: r,
    });
}

/// Rows of `vehicle_maps`: the cavity maps a chunk's launches ran on (`[vehicle] cavity =
/// "map"`), one row per node.
pub struct VehicleMaps;

/// What one `vehicle_maps` row is read from.
pub struct VehicleMapRow<'a> {
    pub cavity_id: u64,
    /// The map's largest torque into one cavity [N·m].
    pub torque_max: f64,
    pub node: NodeRow<'a>,
}

impl Rows for VehicleMaps {
    type Row<'r> = VehicleMapRow<'r>;
}

/// Columns of `vehicle_maps`: the cavity and the map's torque range, then the map's nodes
/// ([`map_node_columns`]).
pub fn vehicle_maps_columns() -> &'static Table<VehicleMaps> {
    static TABLE: OnceLock<Table<VehicleMaps>> = OnceLock::new();
    TABLE.get_or_init(|| {
        let mut c = vec![
            Column::str(
                "cavity_id",
                "",
                "cavity (see designs.parquet)",
                |r: &VehicleMapRow| id_hex(r.cavity_id).into(),
            ),
            Column::f64(
                "map_torque_max",
                "N·m",
                "the map's largest torque into one cavity (a p1/p2 motor widens it)",
                |r: &VehicleMapRow| r.torque_max,
            ),
        ];
        c.extend(
            map_node_columns()
                .into_iter()
                .map(|n: Column<MapNodes>| n.nest(|r: &VehicleMapRow| &r.node)),
        );
        Table::new(c)
    })
}

/// Rows of `maps`.
pub struct Maps;

/// What one `maps` row is read from.
pub struct MapRow<'a> {
    pub design: &'a Generated,
    pub point_index: u32,
    pub point: &'a PointSpec,
    pub result: &'a CavityResult,
}

impl Rows for Maps {
    type Row<'r> = MapRow<'r>;
}

/// This table's columns (`MapColumn::num` for the f64 ones, most are).
type MapColumn = Column<Maps>;

/// Columns of `maps` (built once per process).
pub fn map_columns() -> &'static Table<Maps> {
    static TABLE: OnceLock<Table<Maps>> = OnceLock::new();
    TABLE.get_or_init(|| {
        Table::new(vec![
            Column::str("design_id", "", "design (see designs.parquet)", |r: &MapRow| {
                id_hex(r.design.design_id).into()
            }),
            Column::u64(
                "design_index",
                "-",
                "index of the design in the sweep",
                |r: &MapRow| r.design.index,
            ),
            Column::u32(
                "point_index",
                "-",
                "index of the point in the design's grid",
                |r: &MapRow| r.point_index,
            ),
            Column::opt_f64(
                "theta",
                "rad",
                "roller tilt θ (> 0 reduction); null if the ratio target is unreachable",
                |r: &MapRow| r.point.theta,
            ),
            Column::opt_f64("theta_deg", "deg", "roller tilt θ in degrees", |r: &MapRow| {
                r.point.theta.map(f64::to_degrees)
            }),
            Column::opt_f64(
                "ratio_target",
                "-",
                "grid's target ideal ratio (ratio grids), null for θ grids",
                |r: &MapRow| Some(r.point.ratio_target).filter(|t| !t.is_nan()),
            ),
            MapColumn::num("ratio_ideal", "-", "Y_E/Y_S (Eq. 1)", |r| r.result.ratio_ideal),
            MapColumn::num("input_torque", "N·m", "torque into one cavity", |r| {
                r.point.input_torque
            }),
            MapColumn::num("input_speed", "rad/s", "input disk speed", |r| {
                r.point.input_speed
            }),
            Column::str("status", "", Status::legend(), |r: &MapRow| {
                r.result.status.as_str().into()
            }),
            Column::u32(
                "warnings",
                "-",
                format!(
                    "soft validity warnings bitmask: {} (docs/validity.md)",
                    crate::physics::validity::warning::legend()
                ),
                |r: &MapRow| r.result.warnings,
            ),
            MapColumn::num("ratio", "-", "ω_out/ω_in", |r| r.result.ratio),
            MapColumn::num("efficiency", "-", "T_out ω_out / (T_in ω_in)", |r| {
                r.result.efficiency
            }),
            MapColumn::num(
                "cr",
                "-",
                "global slip coefficient 1 − ratio/ratio_ideal",
                |r| r.result.cr,
            ),
            MapColumn::num("slip_in", "-", "input contact speed slip", |r| r.result.slip_in),
            MapColumn::num("slip_out", "-", "output contact speed slip", |r| {
                r.result.slip_out
            }),
            MapColumn::num("roller_speed", "rad/s", "roller spin speed ω_R", |r| {
                r.result.roller_speed
            }),
            MapColumn::num("output_speed", "rad/s", "output disk speed ω_S", |r| {
                r.result.output_speed
            }),
            MapColumn::num(
                "output_torque",
                "N·m",
                "torque delivered by the output disk (one cavity)",
                |r| r.result.output_torque,
            ),
            MapColumn::num("input_power", "W", "input power (one cavity)", |r| {
                r.result.input_power
            }),
            MapColumn::num("output_power", "W", "output power (one cavity)", |r| {
                r.result.output_power
            }),
            MapColumn::num("loss_slip", "W", "slip loss (one cavity)", |r| {
                r.result.losses.slip
            }),
            MapColumn::num("loss_side_slip", "W", "side-slip loss (one cavity)", |r| {
                r.result.losses.side_slip
            }),
            MapColumn::num("loss_spin", "W", "spin loss (one cavity)", |r| {
                r.result.losses.spin
            }),
            MapColumn::num("loss_bearing", "W", "roller bearing loss (one cavity)", |r| {
                r.result.losses.bearing
            }),
            MapColumn::num("normal_load_in", "N", "input contact normal load", |r| {
                r.result.input.normal_load
            }),
            MapColumn::num("normal_load_out", "N", "output contact normal load", |r| {
                r.result.output.normal_load
            }),
            MapColumn::num("p0_in", "Pa", "input contact maximum Hertz pressure", |r| {
                r.result.input.p0
            }),
            MapColumn::num("p0_out", "Pa", "output contact maximum Hertz pressure", |r| {
                r.result.output.p0
            }),
            MapColumn::num("film_in", "m", "input contact central film thickness", |r| {
                r.result.input.film_thickness
            }),
            MapColumn::num("film_out", "m", "output contact central film thickness", |r| {
                r.result.output.film_thickness
            }),
            MapColumn::num(
                "spin_pole_r_in",
                "-",
                "input contact normalised spin-pole radius",
                |r| r.result.input.spin_pole_r,
            ),
            MapColumn::num(
                "spin_pole_r_out",
                "-",
                "output contact normalised spin-pole radius",
                |r| r.result.output.spin_pole_r,
            ),
            Column::u32(
                "evaluations",
                "-",
                "traction-integral evaluations of the solve on the solver's rule",
                |r: &MapRow| r.result.evaluations,
            ),
            Column::u32(
                "coarse_evaluations",
                "-",
                "traction-integral evaluations of the solve on the coarse rule (the Newton search's first phase, 384 nodes)",
                |r: &MapRow| r.result.coarse_evaluations,
            ),
        ])
    })
}

/// Append one map row.
pub fn push_map_row(
    w: &mut TableWriter<Maps>,
    g: &Generated,
    point_index: u32,
    p: &PointSpec,
    r: &CavityResult,
) {
    w.push(&MapRow {
        design: g,
        point_index,
        point: p,
        result: r,
    });
}

/// Summary of one design's map.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Summary {
    pub status: &'static str,
    pub points: u32,
    pub points_ok: u32,
    pub points_ok_warned: u32,
    pub warnings: u32,
    pub efficiency_best: f64,
    pub efficiency_mean: f64,
    pub cr_min: f64,
    pub cr_max: f64,
    pub ratio_min: f64,
    pub ratio_max: f64,
    pub p0_max: f64,
    pub film_min: f64,
}

impl Summary {
    /// A metric over the ok points as its column holds it: null when no point solved ok
    /// (the struct holds NaN there; a table never does).
    pub fn value(&self, metric: f64) -> Option<f64> {
        (self.points_ok > 0).then_some(metric)
    }
}

/// Summarise a design's map results.
pub fn summarise<'a>(results: impl IntoIterator<Item = &'a CavityResult>) -> Summary {
    let mut counts = [0u32; Status::ALL.len()];
    let (mut n, mut nok) = (0u32, 0u32);
    let mut s = Summary {
        status: "ok",
        points: 0,
        points_ok: 0,
        points_ok_warned: 0,
        warnings: 0,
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
        s.points_ok_warned += u32::from(r.warnings != 0);
        s.warnings |= r.warnings;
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

/// Append one designs row; `launches` holds one cell per entry of [`runs`].
pub fn push_design_row(w: &mut TableWriter<Designs>, g: &Generated, s: &Summary, launches: &[LaunchCell]) {
    debug_assert_eq!(launches.len(), runs().count());
    w.push(&DesignRow {
        design: g,
        summary: s,
        launches,
    });
}
