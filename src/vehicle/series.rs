//! The launch time series as a table: one row per step, SI, units in the column metadata.
//! `tcvt accel` writes it alone (`timeseries.parquet`, [`series_columns`]); `tcvt sweep`
//! writes the same columns after its own key columns (`launches/`, [`step_columns`] nested
//! in `crate::sweep::tables::launch_columns`).

use super::launch::{StepRecord, TimeSeries};
use crate::output::{Column, OutputError, Rows, Table, TableWriter};
use crate::units::{m_s_to_kmh, rad_s_to_rpm};
use std::path::Path;
use std::sync::OnceLock;

/// Rows of the time series: one [`StepRecord`] each.
pub struct Series;

impl Rows for Series {
    type Row<'r> = StepRecord;
}

/// This table's columns (`SeriesColumn::num` for the f64 ones, most are).
type SeriesColumn = Column<Series>;

/// The columns of one launch step, each with the accessor that reads it.
pub fn step_columns() -> Vec<Column<Series>> {
    vec![
        SeriesColumn::num("time", "s", "time", |r| r.time),
        SeriesColumn::num("speed", "m/s", "vehicle speed V_Car", |r| r.speed),
        SeriesColumn::num("speed_kmh", "km/h", "vehicle speed V_Car", |r| {
            m_s_to_kmh(r.speed)
        }),
        SeriesColumn::num(
            "trace_speed",
            "m/s",
            "speed the trace asks for (full-load launch: its own speed)",
            |r| r.trace_speed,
        ),
        SeriesColumn::num(
            "speed_deficit",
            "m/s",
            "trace speed - achieved speed (0 on the trace)",
            |r| r.speed_deficit(),
        ),
        SeriesColumn::num("accel", "m/s^2", "vehicle acceleration", |r| r.accel),
        SeriesColumn::num("road_load", "N", "Eq. 24 road load", |r| r.road_load),
        SeriesColumn::num("omega_2", "rad/s", "engine crank speed", |r| r.omega[0]),
        SeriesColumn::num("omega_3", "rad/s", "CVT input disk speed", |r| r.omega[1]),
        SeriesColumn::num("omega_4", "rad/s", "CVT output disk speed", |r| r.omega[2]),
        SeriesColumn::num("omega_5", "rad/s", "clutch input speed", |r| r.omega[3]),
        SeriesColumn::num("omega_6", "rad/s", "driveshaft speed", |r| r.omega[4]),
        SeriesColumn::num("omega_7", "rad/s", "differential input speed", |r| r.omega[5]),
        SeriesColumn::num("omega_8", "rad/s", "wheel shaft speed", |r| r.omega[6]),
        SeriesColumn::num("omega_9", "rad/s", "wheel speed", |r| r.omega[7]),
        SeriesColumn::num("torque_2", "N·m", "T_2 into the input reduction", |r| {
            r.torque[0]
        }),
        SeriesColumn::num("torque_3", "N·m", "T_3 into all cavities", |r| r.torque[1]),
        SeriesColumn::num("torque_4", "N·m", "T_4 out of all cavities", |r| r.torque[2]),
        SeriesColumn::num("torque_5", "N·m", "T_5 into the clutch", |r| r.torque[3]),
        SeriesColumn::num(
            "torque_6",
            "N·m",
            "T_6 into the driveshaft (with a p3 motor)",
            |r| r.torque[4],
        ),
        SeriesColumn::num("torque_7", "N·m", "T_7 into the differential", |r| r.torque[5]),
        SeriesColumn::num("torque_8", "N·m", "T_8 wheel shaft (with a p4 motor)", |r| {
            r.torque[6]
        }),
        SeriesColumn::num("torque_9", "N·m", "T_9 at the wheels", |r| r.torque[7]),
        SeriesColumn::num("theta", "rad", "roller tilt", |r| r.theta),
        SeriesColumn::num("theta_deg", "deg", "roller tilt", |r| r.theta.to_degrees()),
        SeriesColumn::num(
            "ratio",
            "-",
            "cavity ratio with slip (0 where the solve is not ok)",
            |r| r.ratio,
        ),
        SeriesColumn::num("ratio_ideal", "-", "cavity ideal ratio Y_E/Y_S", |r| {
            r.ratio_ideal
        }),
        SeriesColumn::num(
            "cr",
            "-",
            "global slip coefficient (0 where the solve is not ok)",
            |r| r.cr,
        ),
        SeriesColumn::num("cvt_efficiency", "-", "cavity efficiency (0 where not ok)", |r| {
            r.cvt_efficiency
        }),
        SeriesColumn::num(
            "cavity_torque",
            "N·m",
            "torque into ONE cavity (cam torque)",
            |r| r.cavity_torque,
        ),
        SeriesColumn::num("clutch_slip", "-", "1 - omega_6/omega_5", |r| r.clutch_slip),
        SeriesColumn::num("engine_speed", "rad/s", "engine speed", |r| r.engine_speed),
        SeriesColumn::num("engine_speed_rpm", "rpm", "engine speed", |r| {
            rad_s_to_rpm(r.engine_speed)
        }),
        SeriesColumn::num("engine_torque", "N·m", "engine brake torque", |r| {
            r.engine_torque
        }),
        SeriesColumn::num("engine_power", "W", "engine power", |r| r.engine_power),
        SeriesColumn::num(
            "engine_full_load_torque",
            "N·m",
            "full-load torque at the engine speed",
            |r| r.engine_full_load_torque,
        ),
        SeriesColumn::num("motor_speed", "rad/s", "motor (its shaft) speed", |r| {
            r.motor_speed
        }),
        SeriesColumn::num("motor_torque", "N·m", "motor torque", |r| r.motor_torque),
        SeriesColumn::num("motor_power", "W", "motor mechanical power", |r| r.motor_power),
        SeriesColumn::num(
            "motor_available_torque",
            "N·m",
            "motor torque limit at its speed",
            |r| r.motor_available_torque,
        ),
        SeriesColumn::num(
            "motor_needed_torque",
            "N·m",
            "torque the motor's shaft asks for",
            |r| r.motor_needed_torque,
        ),
        SeriesColumn::num("fuel_rate", "g/s", "engine fuel rate", |r| r.fuel_rate),
        SeriesColumn::num("brake_torque", "N·m", "brake torque T_F (Eq. 25)", |r| {
            r.brake_torque
        }),
        SeriesColumn::num("wheel_power", "W", "T_9 omega_9", |r| r.wheel_power),
        SeriesColumn::num(
            "wheel_torque_deficit",
            "N·m",
            "wheel torque asked for but not delivered",
            |r| r.wheel_torque_deficit,
        ),
        SeriesColumn::num("loss_input_reduction", "W", "input reduction loss", |r| {
            r.loss_input_reduction
        }),
        SeriesColumn::num("loss_cvt", "W", "cavities loss", |r| r.loss_cvt),
        SeriesColumn::num("loss_output_reduction", "W", "output reduction loss", |r| {
            r.loss_output_reduction
        }),
        SeriesColumn::num("loss_clutch", "W", "clutch loss", |r| r.loss_clutch),
        SeriesColumn::num("loss_driveshaft", "W", "driveshaft loss", |r| r.loss_driveshaft),
        SeriesColumn::num("loss_differential", "W", "differential loss", |r| {
            r.loss_differential
        }),
        SeriesColumn::num("loss_brake", "W", "friction brake power", |r| r.loss_brake),
        SeriesColumn::num(
            "inertia_power_engine",
            "W",
            "power into the engine inertia",
            |r| r.inertia_power_engine,
        ),
        SeriesColumn::num(
            "inertia_power_driveshaft",
            "W",
            "power into the driveshaft inertia",
            |r| r.inertia_power_driveshaft,
        ),
        SeriesColumn::num("engine_energy", "J", "cumulative engine energy", |r| {
            r.engine_energy
        }),
        SeriesColumn::num("motor_energy", "J", "cumulative motor energy", |r| r.motor_energy),
        SeriesColumn::num("wheel_energy", "J", "cumulative work at the wheels", |r| {
            r.wheel_energy
        }),
        SeriesColumn::num("fuel_mass", "g", "cumulative fuel", |r| r.fuel_mass),
        SeriesColumn::num(
            "battery_power",
            "W",
            "battery internal power, discharge positive (0 without a motor)",
            |r| r.battery_power,
        ),
        SeriesColumn::num(
            "loss_battery",
            "W",
            "battery (motor, inverter, cells) loss: battery_power - motor_power",
            |r| r.loss_battery,
        ),
        SeriesColumn::num(
            "regen_power",
            "W",
            "mechanical power the motor regenerates (brake power: loss_brake)",
            |r| r.regen_power,
        ),
        SeriesColumn::num("soc", "-", "battery state of charge", |r| r.soc),
        SeriesColumn::num(
            "battery_energy",
            "J",
            "cumulative battery internal energy out ((SOC_0 - SOC) x capacity)",
            |r| r.battery_energy,
        ),
        Column::str(
            "phase",
            "",
            "drive, standstill (clutch open, brakes hold, engine idles or is off), overrun \
             (braking demand: clutch open, regeneration downstream of the CVT, friction brakes), \
             regen (braking demand: clutch closed, the cavity in reverse flow, a p1/p2 motor \
             regenerating, the engine motored at fuel cut-off, friction brakes for the rest)",
            |r: &StepRecord| r.phase.as_str().into(),
        ),
        Column::bool(
            "engine_on",
            "",
            "the engine runs (false: off by stop-start)",
            |r: &StepRecord| r.engine_on,
        ),
        Column::str("cavity_status", "", "cavity solve status", |r: &StepRecord| {
            r.cavity_status.as_str().into()
        }),
        Column::str(
            "step_status",
            "",
            "ok, engine_overload (engine at full load, behind the trace), engine_overspeed, \
             unmet_demand (ran on what reached the wheels, behind the trace), not_converged",
            |r: &StepRecord| r.step_status.as_str().into(),
        ),
        Column::bool(
            "motor_alone",
            "",
            "the motor covers all its shaft asks for",
            |r: &StepRecord| r.motor_alone,
        ),
        Column::u32(
            "iterations",
            "-",
            "cavity solves (exact model) or map evaluations (map model) in this step",
            |r: &StepRecord| r.iterations,
        ),
    ]
}

/// The time-series table (built once per process).
pub fn series_columns() -> &'static Table<Series> {
    static TABLE: OnceLock<Table<Series>> = OnceLock::new();
    TABLE.get_or_init(|| Table::new(step_columns()))
}

/// Write a whole time series as a Parquet file (zstd, units metadata, atomic rename).
pub fn write_series(path: &Path, ts: &TimeSeries, meta: &[(String, String)]) -> Result<u64, OutputError> {
    let mut w = TableWriter::create(path, series_columns(), meta)?;
    for r in &ts.steps {
        w.push(r);
    }
    w.finish()
}
