//! The launch time series as a table: one row per step, SI, units in the column metadata.
//! `tcvt accel` writes it alone (`timeseries.parquet`); `tcvt sweep` writes it after its
//! own key columns (`launches/`), both through [`push_step`].

use super::launch::{StepRecord, TimeSeries};
use crate::output::{ColumnSpec, Kind, OutputError, Row, TableWriter};
use std::path::Path;

/// Columns of one step of a launch (in [`push_step`]'s order).
pub const SERIES_COLUMNS: &[ColumnSpec] = &[
    ColumnSpec::new("time", Kind::F64, "s", "time"),
    ColumnSpec::new("speed", Kind::F64, "m/s", "vehicle speed V_Car"),
    ColumnSpec::new("speed_kmh", Kind::F64, "km/h", "vehicle speed V_Car"),
    ColumnSpec::new(
        "trace_speed",
        Kind::F64,
        "m/s",
        "speed the trace asks for (full-load launch: its own speed)",
    ),
    ColumnSpec::new(
        "speed_deficit",
        Kind::F64,
        "m/s",
        "trace speed - achieved speed (0 on the trace)",
    ),
    ColumnSpec::new("accel", Kind::F64, "m/s^2", "vehicle acceleration"),
    ColumnSpec::new("road_load", Kind::F64, "N", "Eq. 24 road load"),
    ColumnSpec::new("omega_2", Kind::F64, "rad/s", "engine crank speed"),
    ColumnSpec::new("omega_3", Kind::F64, "rad/s", "CVT input disk speed"),
    ColumnSpec::new("omega_4", Kind::F64, "rad/s", "CVT output disk speed"),
    ColumnSpec::new("omega_5", Kind::F64, "rad/s", "clutch input speed"),
    ColumnSpec::new("omega_6", Kind::F64, "rad/s", "driveshaft speed"),
    ColumnSpec::new("omega_7", Kind::F64, "rad/s", "differential input speed"),
    ColumnSpec::new("omega_8", Kind::F64, "rad/s", "wheel shaft speed"),
    ColumnSpec::new("omega_9", Kind::F64, "rad/s", "wheel speed"),
    ColumnSpec::new("torque_2", Kind::F64, "N*m", "T_2 into the input reduction"),
    ColumnSpec::new("torque_3", Kind::F64, "N*m", "T_3 into all cavities"),
    ColumnSpec::new("torque_4", Kind::F64, "N*m", "T_4 out of all cavities"),
    ColumnSpec::new("torque_5", Kind::F64, "N*m", "T_5 into the clutch"),
    ColumnSpec::new(
        "torque_6",
        Kind::F64,
        "N*m",
        "T_6 into the driveshaft (with a p3 motor)",
    ),
    ColumnSpec::new("torque_7", Kind::F64, "N*m", "T_7 into the differential"),
    ColumnSpec::new("torque_8", Kind::F64, "N*m", "T_8 wheel shaft (with a p4 motor)"),
    ColumnSpec::new("torque_9", Kind::F64, "N*m", "T_9 at the wheels"),
    ColumnSpec::new("theta", Kind::F64, "rad", "roller tilt"),
    ColumnSpec::new("theta_deg", Kind::F64, "deg", "roller tilt"),
    ColumnSpec::new(
        "ratio",
        Kind::F64,
        "-",
        "cavity ratio with slip (0 where the solve is not ok)",
    ),
    ColumnSpec::new("ratio_ideal", Kind::F64, "-", "cavity ideal ratio Y_E/Y_S"),
    ColumnSpec::new(
        "cr",
        Kind::F64,
        "-",
        "global slip coefficient (0 where the solve is not ok)",
    ),
    ColumnSpec::new(
        "cvt_efficiency",
        Kind::F64,
        "-",
        "cavity efficiency (0 where not ok)",
    ),
    ColumnSpec::new(
        "cavity_torque",
        Kind::F64,
        "N*m",
        "torque into ONE cavity (cam torque)",
    ),
    ColumnSpec::new("clutch_slip", Kind::F64, "-", "1 - omega_6/omega_5"),
    ColumnSpec::new("engine_speed", Kind::F64, "rad/s", "engine speed"),
    ColumnSpec::new("engine_speed_rpm", Kind::F64, "rpm", "engine speed"),
    ColumnSpec::new("engine_torque", Kind::F64, "N*m", "engine brake torque"),
    ColumnSpec::new("engine_power", Kind::F64, "W", "engine power"),
    ColumnSpec::new(
        "engine_full_load_torque",
        Kind::F64,
        "N*m",
        "full-load torque at the engine speed",
    ),
    ColumnSpec::new("motor_speed", Kind::F64, "rad/s", "motor (its shaft) speed"),
    ColumnSpec::new("motor_torque", Kind::F64, "N*m", "motor torque"),
    ColumnSpec::new("motor_power", Kind::F64, "W", "motor mechanical power"),
    ColumnSpec::new(
        "motor_available_torque",
        Kind::F64,
        "N*m",
        "motor torque limit at its speed",
    ),
    ColumnSpec::new(
        "motor_needed_torque",
        Kind::F64,
        "N*m",
        "torque the motor's shaft asks for",
    ),
    ColumnSpec::new("fuel_rate", Kind::F64, "g/s", "engine fuel rate"),
    ColumnSpec::new("brake_torque", Kind::F64, "N*m", "brake torque T_F (Eq. 25)"),
    ColumnSpec::new("wheel_power", Kind::F64, "W", "T_9 omega_9"),
    ColumnSpec::new(
        "wheel_torque_deficit",
        Kind::F64,
        "N*m",
        "wheel torque asked for but not delivered",
    ),
    ColumnSpec::new("loss_input_reduction", Kind::F64, "W", "input reduction loss"),
    ColumnSpec::new("loss_cvt", Kind::F64, "W", "cavities loss"),
    ColumnSpec::new("loss_output_reduction", Kind::F64, "W", "output reduction loss"),
    ColumnSpec::new("loss_clutch", Kind::F64, "W", "clutch loss"),
    ColumnSpec::new("loss_driveshaft", Kind::F64, "W", "driveshaft loss"),
    ColumnSpec::new("loss_differential", Kind::F64, "W", "differential loss"),
    ColumnSpec::new("loss_brake", Kind::F64, "W", "brake loss"),
    ColumnSpec::new(
        "inertia_power_engine",
        Kind::F64,
        "W",
        "power into the engine inertia",
    ),
    ColumnSpec::new(
        "inertia_power_driveshaft",
        Kind::F64,
        "W",
        "power into the driveshaft inertia",
    ),
    ColumnSpec::new("engine_energy", Kind::F64, "J", "cumulative engine energy"),
    ColumnSpec::new("motor_energy", Kind::F64, "J", "cumulative motor energy"),
    ColumnSpec::new("wheel_energy", Kind::F64, "J", "cumulative work at the wheels"),
    ColumnSpec::new("fuel_mass", Kind::F64, "g", "cumulative fuel"),
    ColumnSpec::new("cavity_status", Kind::Str, "", "cavity solve status"),
    ColumnSpec::new(
        "step_status",
        Kind::Str,
        "",
        "ok, engine_overload (engine at full load, behind the trace), engine_overspeed, \
         unmet_demand (ran on what reached the wheels, behind the trace), not_converged",
    ),
    ColumnSpec::new(
        "motor_alone",
        Kind::Bool,
        "",
        "the motor covers all its shaft asks for",
    ),
    ColumnSpec::new(
        "iterations",
        Kind::U32,
        "-",
        "cavity solves (exact model) or map evaluations (map model) in this step",
    ),
];

/// Push one step's values, in [`SERIES_COLUMNS`] order, onto a row (after any key columns
/// the caller pushed first).
pub fn push_step(row: &mut Row<'_>, r: &StepRecord) {
    row.f64(r.time)
        .f64(r.speed)
        .f64(r.speed * 3.6)
        .f64(r.trace_speed)
        .f64(r.speed_deficit())
        .f64(r.accel)
        .f64(r.road_load);
    for v in r.omega {
        row.f64(v);
    }
    for v in r.torque {
        row.f64(v);
    }
    row.f64(r.theta)
        .f64(r.theta.to_degrees())
        .f64(r.ratio)
        .f64(r.ratio_ideal)
        .f64(r.cr)
        .f64(r.cvt_efficiency)
        .f64(r.cavity_torque)
        .f64(r.clutch_slip)
        .f64(r.engine_speed)
        .f64(r.engine_speed * 30.0 / std::f64::consts::PI)
        .f64(r.engine_torque)
        .f64(r.engine_power)
        .f64(r.engine_full_load_torque)
        .f64(r.motor_speed)
        .f64(r.motor_torque)
        .f64(r.motor_power)
        .f64(r.motor_available_torque)
        .f64(r.motor_needed_torque)
        .f64(r.fuel_rate)
        .f64(r.brake_torque)
        .f64(r.wheel_power)
        .f64(r.wheel_torque_deficit)
        .f64(r.loss_input_reduction)
        .f64(r.loss_cvt)
        .f64(r.loss_output_reduction)
        .f64(r.loss_clutch)
        .f64(r.loss_driveshaft)
        .f64(r.loss_differential)
        .f64(r.loss_brake)
        .f64(r.inertia_power_engine)
        .f64(r.inertia_power_driveshaft)
        .f64(r.engine_energy)
        .f64(r.motor_energy)
        .f64(r.wheel_energy)
        .f64(r.fuel_mass)
        .str(r.cavity_status.as_str())
        .str(r.step_status.as_str())
        .bool(r.motor_alone)
        .u32(r.iterations);
}

/// Write a whole time series as a Parquet file (zstd, units metadata, atomic rename).
pub fn write_series(path: &Path, ts: &TimeSeries, meta: &[(String, String)]) -> Result<u64, OutputError> {
    let mut w = TableWriter::create(path, SERIES_COLUMNS, meta)?;
    for r in &ts.steps {
        push_step(&mut w.row(), r);
    }
    w.finish()
}
