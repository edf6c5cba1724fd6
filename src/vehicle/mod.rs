//! The paper's section 3-4: the vehicle, its powertrain (Eqs. 24-44, Tables 1-2), the induction
//! motor at any placement, the engine and ratio control, speed profiles and the launch.
//!
//! | module | paper |
//! |---|---|
//! | [`road`] | Eq. 24 road load, Eq. 28 wheel balance (four wheels) |
//! | [`driveline`] | Table 1 stages (Eqs. 29-42), brake Eq. 25, clutch Eqs. 26/35-36 |
//! | [`engine`] | Eqs. 43-44, full-load curve, fuel map, optimal operating line |
//! | [`motor`] | section 3-4 induction motor, placements |
//! | [`control`] | ratio control (θ from engine power and speed, with slip) |
//! | [`profile`] | the paper's 25-s launch, full-load launch, CSV speed-time table |
//! | [`launch`] | lockstep batch of launches (step plan, closing, trace following, summaries) |
//! | [`cavity_map`] | a design's cavity map: the vehicle's fast cavity model |
//! | [`series`] | the time series table (Parquet columns with units) |
//! | [`plot`] | figures 5-7 of the paper and the CVT state over speed |
//!
//! The default vehicle is `data/vehicle.toml` (Table 2, Eq. 24 constants, the paper's motor,
//! a documented gasoline engine), embedded in the binary; copy it to make your own.

pub mod battery;
pub mod cavity_map;
pub mod control;
pub mod driveline;
pub mod engine;
pub mod launch;
pub mod motor;
pub mod plot;
pub mod profile;
pub mod road;
pub mod series;

use crate::fields::{self, fmt_num, real, shared, Bounds, Config, ConfigError, Field, Origin};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

pub use launch::{
    run_launches, step_halving, CavityModel, LaunchCase, LaunchName, LaunchOutcome, LaunchSummary, TimeSeries,
};
pub use motor::Placement;
pub use profile::Profile;

/// The default vehicle file's text (Table 2 and friends).
pub const DEFAULT_VEHICLE_TOML: &str = include_str!("../../data/vehicle.toml");

/// Errors of the vehicle layer.
#[derive(Debug, thiserror::Error)]
pub enum VehicleError {
    #[error("{file}: cannot read: {source}")]
    Io {
        file: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// A vehicle file that cannot be read or accepted (the shared loader's error).
    #[error(transparent)]
    Config(#[from] ConfigError),
    #[error(
        "motor at {placement}: its maximum speed {motor_max_rpm} rpm is below the slowest its \
         shaft ever turns ({shaft_min_rpm:.1} rpm, engine idle): the motor could never run"
    )]
    MotorNeverRuns {
        placement: Placement,
        motor_max_rpm: f64,
        shaft_min_rpm: f64,
    },
    #[error("{file}:{line}: {reason}")]
    ProfileCsv {
        file: String,
        line: usize,
        reason: String,
    },
    #[error("profile: {0}")]
    Profile(String),
    #[error("time step dt = {0} s: allowed range (0, 1] s")]
    BadStep(f64),
    #[error("launch case {case}: design: {source}")]
    Design {
        case: usize,
        #[source]
        source: crate::design::DesignError,
    },
    #[error("cavity batch solve: {0}")]
    Batch(#[from] crate::batch::BatchError),
}

/// One vehicle: body, road, driveline, motor and engine.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Vehicle {
    pub body: road::Body,
    pub road: road::Road,
    pub driveline: driveline::Driveline,
    pub motor: motor::Motor,
    pub engine: engine::EngineData,
    /// The traction battery (`[battery]`, optional: every field has a documented default).
    #[serde(default)]
    pub battery: battery::Battery,
}

impl Default for Vehicle {
    /// `data/vehicle.toml`.
    fn default() -> Self {
        Vehicle::from_toml_str(DEFAULT_VEHICLE_TOML, Path::new("data/vehicle.toml (built-in)"))
            .expect("the built-in vehicle file is valid (tested)")
    }
}

/// The registry of every scalar vehicle field, by TOML path: unit, admissible range and why
/// (see [`crate::fields`]). The motor's entries are shared with sweep axes
/// ([`motor::POWER`], [`motor::MAX_SPEED_RPM`], [`motor::LAMBDA`]).
pub const RANGES: &[Field<Vehicle>] = &[
    real!(
        body.frontal_area,
        "m²",
        Bounds::closed(0.1, 20.0),
        "from a recumbent bike (~0.3 m²) to a bus or truck front (~10 m²); Table 2: 2.3 m²"
    ),
    real!(
        body.drag_coefficient,
        "-",
        Bounds::closed(0.0, 2.0),
        "C_D of cars 0.2-0.4, trucks ~0.8; 2 is a flat plate; 0 switches drag off"
    ),
    real!(
        body.mass,
        "kg",
        Bounds::closed(50.0, 60000.0),
        "from a light quadricycle to a 60 t truck; Table 2: 1130 kg"
    ),
    real!(
        body.tire_radius,
        "m",
        Bounds::closed(0.1, 1.5),
        "from scooter wheels to earth-mover tyres; Table 2: 0.29 m"
    ),
    real!(
        body.wheel_inertia,
        "kg·m²",
        Bounds::closed(0.0, 100.0),
        "per wheel; car wheels ~0.4-1 kg·m², 100 is a mining-truck wheel"
    ),
    real!(
        road.air_density,
        "kg/m³",
        Bounds::closed(0.0, 3.0),
        "0 (no drag) to over twice sea-level air (1.2258 kg/m³)"
    ),
    real!(
        road.gravity,
        "m/s²",
        Bounds::closed(0.0, 30.0),
        "0 to about three times Earth's 9.81 m/s²"
    ),
    real!(
        road.rolling_fr0,
        "-",
        Bounds::closed(0.0, 0.5),
        "Eq. 24 rolling coefficient: 0.01-0.015 on asphalt, ~0.3 in sand"
    ),
    real!(
        road.rolling_fr1,
        "s²/m²",
        Bounds::closed(0.0, 1e-3),
        "Eq. 24 speed-squared term, 7e-6 s²/m² for the paper's tyres"
    ),
    real!(
        road.wind_speed,
        "m/s",
        Bounds::closed(-50.0, 50.0),
        "headwind positive; 50 m/s is a hurricane"
    ),
    real!(
        road.grade_deg,
        "deg",
        Bounds::closed(-30.0, 30.0),
        "uphill positive; 30° (58 %) is past the steepest public roads"
    ),
    real!(
        driveline.differential_ratio,
        "-",
        Bounds::closed(0.01, 10.0),
        "RT_d = ω_8/ω_7: Table 2's 0.2053, two decades either side"
    ),
    real!(
        driveline.differential_efficiency,
        "-",
        Bounds::closed(0.5, 1.0),
        "a gear stage loses 1-5 %; below 50 % it is a brake"
    ),
    real!(
        driveline.driveshaft_inertia,
        "kg·m²",
        Bounds::closed(0.0, 10.0),
        "Table 2: 0.05 kg·m²; 10 is a truck's shaft and flywheel"
    ),
    real!(
        driveline.driveshaft_efficiency,
        "-",
        Bounds::closed(0.5, 1.0),
        "a shaft loses ~1 %; below 50 % it is a brake"
    ),
    real!(
        driveline.clutch_dissipation,
        "N·m·s/rad",
        Bounds::closed(0.0, 10.0),
        "Eq. 36's C_embE, 0.02 in the paper"
    ),
    real!(
        driveline.output_reduction_ratio,
        "-",
        Bounds::closed(0.01, 100.0),
        "RT_S = ω_5/ω_4: Table 2's 0.72434, wide for studies"
    ),
    real!(
        driveline.output_reduction_efficiency,
        "-",
        Bounds::closed(0.5, 1.0),
        "a gear stage loses 1-5 %; below 50 % it is a brake"
    ),
    real!(
        driveline.input_reduction_ratio,
        "-",
        Bounds::closed(0.01, 100.0),
        "RT_E = ω_3/ω_2: Table 2's 0.74697, wide for studies"
    ),
    real!(
        driveline.input_reduction_efficiency,
        "-",
        Bounds::closed(0.5, 1.0),
        "a gear stage loses 1-5 %; below 50 % it is a brake"
    ),
    shared!(motor::POWER, motor.power),
    shared!(motor::MAX_SPEED_RPM, motor.max_speed_rpm),
    shared!(motor::LAMBDA, motor.lambda),
    real!(
        engine.inertia,
        "kg·m²",
        Bounds::closed(0.0, 10.0),
        "crank and flywheel; Table 2: 0.085 kg·m²"
    ),
    real!(
        engine.idle_speed_rpm,
        "rpm",
        Bounds::closed(100.0, 5000.0),
        "large diesels idle at ~100-600 rpm, racing engines near 5000"
    ),
    real!(
        engine.max_speed_rpm,
        "rpm",
        Bounds::closed(500.0, 20000.0),
        "above idle (cross-field rule); 20,000 rpm is a Formula 1 engine"
    ),
    real!(
        engine.speed_rate_limit_rpm_per_s,
        "rpm/s",
        Bounds::closed(1.0, 1e6),
        "ratio control's largest change of the engine-speed target"
    ),
    real!(
        battery.capacity,
        "J",
        Bounds::closed(1e3, 1e10),
        "1 kJ (a supercapacitor bank) to 10 GJ (a 2.8 MWh truck pack); default 5.4 MJ = 1.5 kWh, a full hybrid's pack"
    ),
    real!(
        battery.charge_efficiency,
        "-",
        Bounds::closed(0.5, 1.0),
        "motor, inverter and cells charging: 0.85-0.97 in hybrids; below 0.5 it is a heater; default 0.95"
    ),
    real!(
        battery.discharge_efficiency,
        "-",
        Bounds::closed(0.5, 1.0),
        "cells, inverter and motor driving: 0.85-0.97 in hybrids; below 0.5 it is a heater; default 0.95"
    ),
    real!(
        battery.soc_min,
        "-",
        Bounds::closed(0.0, 1.0),
        "a fraction of the capacity; hybrids keep 0.2-0.4 in reserve; default 0.3 (below soc_max: cross-field rule)"
    ),
    real!(
        battery.soc_max,
        "-",
        Bounds::closed(0.0, 1.0),
        "a fraction of the capacity; hybrids stop charging at 0.7-0.9; default 0.8"
    ),
    real!(
        battery.soc_initial,
        "-",
        Bounds::closed(0.0, 1.0),
        "state of charge at the start, within [soc_min, soc_max] (cross-field rule); default 0.6"
    ),
];

impl Config for Vehicle {
    fn fields() -> &'static [Field<Vehicle>] {
        RANGES
    }

    /// The motor's names before one vocabulary served vehicle and sweep files.
    fn renamed() -> &'static [(&'static str, &'static str)] {
        &[
            ("motor.max_power", "motor.power"),
            ("motor.speed_ratio", "motor.lambda"),
        ]
    }

    /// Idle below the maximum speed, and the engine's tables (axes increasing, lengths
    /// matching, values in range).
    fn check(&self, at: &Origin) -> Result<(), ConfigError> {
        let e = &self.engine;
        if e.max_speed_rpm <= e.idle_speed_rpm {
            return Err(at.out_of(
                "engine.max_speed_rpm",
                e.max_speed_rpm,
                format!(
                    "(engine.idle_speed_rpm = {}, 20000] rpm",
                    fmt_num(e.idle_speed_rpm)
                ),
            ));
        }
        let b = &self.battery;
        if b.soc_max <= b.soc_min {
            return Err(at.out_of(
                "battery.soc_max",
                b.soc_max,
                format!("(battery.soc_min = {}, 1]", fmt_num(b.soc_min)),
            ));
        }
        if b.soc_initial < b.soc_min || b.soc_initial > b.soc_max {
            return Err(at.out_of(
                "battery.soc_initial",
                b.soc_initial,
                format!(
                    "[battery.soc_min = {}, battery.soc_max = {}]",
                    fmt_num(b.soc_min),
                    fmt_num(b.soc_max)
                ),
            ));
        }
        let axis = |field: &str, xs: &[f64]| check_axis(xs).map_err(|r| at.invalid(field, r));
        axis("engine.full_load_speed_rpm", &e.full_load_speed_rpm)?;
        if e.full_load_torque.len() != e.full_load_speed_rpm.len() {
            return Err(at.invalid(
                "engine.full_load_torque",
                format!(
                    "{} values for {} speeds",
                    e.full_load_torque.len(),
                    e.full_load_speed_rpm.len()
                ),
            ));
        }
        if let Some(t) = e
            .full_load_torque
            .iter()
            .find(|t| !(t.is_finite() && **t > 0.0 && **t < 1e5))
        {
            return Err(at.invalid(
                "engine.full_load_torque",
                format!("value {}: allowed range (0, 1e5) N·m", fmt_num(*t)),
            ));
        }
        if e.full_load_speed_rpm[0] > e.idle_speed_rpm {
            return Err(at.invalid(
                "engine.full_load_speed_rpm",
                format!(
                    "starts at {} rpm, above engine.idle_speed_rpm = {} rpm: the curve must cover idle",
                    fmt_num(e.full_load_speed_rpm[0]),
                    fmt_num(e.idle_speed_rpm)
                ),
            ));
        }
        axis("engine.fuel_map_speed_rpm", &e.fuel_map_speed_rpm)?;
        axis("engine.fuel_map_torque", &e.fuel_map_torque)?;
        if e.fuel_map_g_per_s.len() != e.fuel_map_speed_rpm.len() {
            return Err(at.invalid(
                "engine.fuel_map_g_per_s",
                format!(
                    "{} rows for {} speeds",
                    e.fuel_map_g_per_s.len(),
                    e.fuel_map_speed_rpm.len()
                ),
            ));
        }
        for (i, row) in e.fuel_map_g_per_s.iter().enumerate() {
            if row.len() != e.fuel_map_torque.len() {
                return Err(at.invalid(
                    "engine.fuel_map_g_per_s",
                    format!(
                        "row {i} has {} values for {} torques",
                        row.len(),
                        e.fuel_map_torque.len()
                    ),
                ));
            }
            if let Some(v) = row.iter().find(|v| !(v.is_finite() && **v >= 0.0)) {
                return Err(at.invalid(
                    "engine.fuel_map_g_per_s",
                    format!("row {i}: value {}: allowed range [0, inf) g/s", fmt_num(*v)),
                ));
            }
        }
        Ok(())
    }
}

impl Vehicle {
    /// Value of a scalar field by TOML path.
    pub fn field(&self, path: &str) -> Option<f64> {
        fields::find(RANGES, path).map(|f| (f.get)(self))
    }

    /// Check every field; `origin` names the file.
    pub fn validate(&self, origin: &str) -> Result<(), VehicleError> {
        Ok(fields::validate(self, &Origin::named(origin))?)
    }

    /// Parse and validate from TOML text.
    pub fn from_toml_str(text: &str, origin: &Path) -> Result<Vehicle, VehicleError> {
        Ok(fields::parse(text, &origin.display().to_string())?)
    }

    /// Load and validate a vehicle file.
    pub fn load(path: &Path) -> Result<Vehicle, VehicleError> {
        Ok(fields::load(path)?)
    }
}

fn check_axis(xs: &[f64]) -> Result<(), String> {
    if xs.len() < 2 {
        return Err(format!("{} values: at least 2 needed", xs.len()));
    }
    if xs.iter().any(|x| !x.is_finite() || *x < 0.0) {
        return Err("values must be finite and ≥ 0".into());
    }
    if xs.windows(2).any(|w| w[1] <= w[0]) {
        return Err("values must increase strictly".into());
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_vehicle_is_table2() {
        let v = Vehicle::default();
        assert_eq!(v.body.mass, 1130.0);
        assert_eq!(v.driveline.output_reduction_ratio, 0.72434);
        assert_eq!(v.motor.max_speed_rpm, 900.0);
    }

    #[test]
    fn out_of_range_names_file_field_value_range() {
        let text = DEFAULT_VEHICLE_TOML.replace("mass = 1130.0", "mass = -3.0");
        let e = Vehicle::from_toml_str(&text, Path::new("my.toml"))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("my.toml") && e.contains("body.mass") && e.contains("-3") && e.contains("[50"),
            "{e}"
        );
    }

    #[test]
    fn ragged_fuel_map_is_rejected() {
        let text = DEFAULT_VEHICLE_TOML.replacen("[0.0653, ", "[", 1);
        let e = Vehicle::from_toml_str(&text, Path::new("f.toml"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("fuel_map_g_per_s") && e.contains("row 0"), "{e}");
    }

    #[test]
    fn unknown_field_is_rejected() {
        let text = DEFAULT_VEHICLE_TOML.replace("mass = 1130.0", "mass = 1130.0\nmas = 3.0");
        let e = Vehicle::from_toml_str(&text, Path::new("t.toml"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("mas"), "{e}");
    }
}
