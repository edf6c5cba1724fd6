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
    #[error("{file}: {source}")]
    Parse {
        file: PathBuf,
        #[source]
        source: toml::de::Error,
    },
    #[error("{file}: field `{field}` = {value}: allowed range {range}")]
    OutOfRange {
        file: String,
        field: String,
        value: String,
        range: String,
    },
    #[error("{file}: field `{field}`: {reason}")]
    BadTable {
        file: String,
        field: String,
        reason: String,
    },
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
}

impl Default for Vehicle {
    /// `data/vehicle.toml`.
    fn default() -> Self {
        Vehicle::from_toml_str(DEFAULT_VEHICLE_TOML, Path::new("data/vehicle.toml (built-in)"))
            .expect("the built-in vehicle file is valid (tested)")
    }
}

type Range = (&'static str, f64, f64, &'static str);

/// Admissible closed ranges of every scalar vehicle field, by TOML path.
pub const RANGES: &[Range] = &[
    ("body.frontal_area", 0.1, 20.0, "m²"),
    ("body.drag_coefficient", 0.0, 2.0, "-"),
    ("body.mass", 50.0, 60000.0, "kg"),
    ("body.tire_radius", 0.1, 1.5, "m"),
    ("body.wheel_inertia", 0.0, 100.0, "kg·m²"),
    ("road.air_density", 0.0, 3.0, "kg/m³"),
    ("road.gravity", 0.0, 30.0, "m/s²"),
    ("road.rolling_fr0", 0.0, 0.5, "-"),
    ("road.rolling_fr1", 0.0, 1e-3, "s²/m²"),
    ("road.wind_speed", -50.0, 50.0, "m/s"),
    ("road.grade_deg", -30.0, 30.0, "deg"),
    ("driveline.differential_ratio", 0.01, 10.0, "-"),
    ("driveline.differential_efficiency", 0.5, 1.0, "-"),
    ("driveline.driveshaft_inertia", 0.0, 10.0, "kg·m²"),
    ("driveline.driveshaft_efficiency", 0.5, 1.0, "-"),
    ("driveline.clutch_dissipation", 0.0, 10.0, "N·m·s/rad"),
    ("driveline.output_reduction_ratio", 0.01, 100.0, "-"),
    ("driveline.output_reduction_efficiency", 0.5, 1.0, "-"),
    ("driveline.input_reduction_ratio", 0.01, 100.0, "-"),
    ("driveline.input_reduction_efficiency", 0.5, 1.0, "-"),
    ("motor.max_power", 0.0, 1e6, "W"),
    ("motor.max_speed_rpm", 1.0, 50000.0, "rpm"),
    ("motor.speed_ratio", 1.0, 20.0, "-"),
    ("engine.inertia", 0.0, 10.0, "kg·m²"),
    ("engine.idle_speed_rpm", 100.0, 5000.0, "rpm"),
    ("engine.max_speed_rpm", 500.0, 20000.0, "rpm"),
    ("engine.speed_rate_limit_rpm_per_s", 1.0, 1e6, "rpm/s"),
];

impl Vehicle {
    /// Value of a scalar field by TOML path.
    pub fn field(&self, path: &str) -> Option<f64> {
        let (b, r, d, m, e) = (&self.body, &self.road, &self.driveline, &self.motor, &self.engine);
        Some(match path {
            "body.frontal_area" => b.frontal_area,
            "body.drag_coefficient" => b.drag_coefficient,
            "body.mass" => b.mass,
            "body.tire_radius" => b.tire_radius,
            "body.wheel_inertia" => b.wheel_inertia,
            "road.air_density" => r.air_density,
            "road.gravity" => r.gravity,
            "road.rolling_fr0" => r.rolling_fr0,
            "road.rolling_fr1" => r.rolling_fr1,
            "road.wind_speed" => r.wind_speed,
            "road.grade_deg" => r.grade_deg,
            "driveline.differential_ratio" => d.differential_ratio,
            "driveline.differential_efficiency" => d.differential_efficiency,
            "driveline.driveshaft_inertia" => d.driveshaft_inertia,
            "driveline.driveshaft_efficiency" => d.driveshaft_efficiency,
            "driveline.clutch_dissipation" => d.clutch_dissipation,
            "driveline.output_reduction_ratio" => d.output_reduction_ratio,
            "driveline.output_reduction_efficiency" => d.output_reduction_efficiency,
            "driveline.input_reduction_ratio" => d.input_reduction_ratio,
            "driveline.input_reduction_efficiency" => d.input_reduction_efficiency,
            "motor.max_power" => m.max_power,
            "motor.max_speed_rpm" => m.max_speed_rpm,
            "motor.speed_ratio" => m.speed_ratio,
            "engine.inertia" => e.inertia,
            "engine.idle_speed_rpm" => e.idle_speed_rpm,
            "engine.max_speed_rpm" => e.max_speed_rpm,
            "engine.speed_rate_limit_rpm_per_s" => e.speed_rate_limit_rpm_per_s,
            _ => return None,
        })
    }

    /// Check every field; `origin` names the file.
    pub fn validate(&self, origin: &str) -> Result<(), VehicleError> {
        for &(field, lo, hi, unit) in RANGES {
            let v = self.field(field).unwrap_or(f64::NAN);
            if !(v.is_finite() && v >= lo && v <= hi) {
                return Err(VehicleError::OutOfRange {
                    file: origin.into(),
                    field: field.into(),
                    value: format!("{v}"),
                    range: format!("[{lo}, {hi}] {unit}"),
                });
            }
        }
        let e = &self.engine;
        if e.max_speed_rpm <= e.idle_speed_rpm {
            return Err(VehicleError::OutOfRange {
                file: origin.into(),
                field: "engine.max_speed_rpm".into(),
                value: format!("{}", e.max_speed_rpm),
                range: format!("(engine.idle_speed_rpm = {}, 20000] rpm", e.idle_speed_rpm),
            });
        }
        let bad = |field: &str, reason: String| VehicleError::BadTable {
            file: origin.into(),
            field: field.into(),
            reason,
        };
        check_axis(&e.full_load_speed_rpm).map_err(|r| bad("engine.full_load_speed_rpm", r))?;
        if e.full_load_torque.len() != e.full_load_speed_rpm.len() {
            return Err(bad(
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
            return Err(bad(
                "engine.full_load_torque",
                format!("value {t}: allowed range (0, 1e5) N·m"),
            ));
        }
        if e.full_load_speed_rpm[0] > e.idle_speed_rpm {
            return Err(bad(
                "engine.full_load_speed_rpm",
                format!(
                    "starts at {} rpm, above engine.idle_speed_rpm = {} rpm: the curve must cover idle",
                    e.full_load_speed_rpm[0], e.idle_speed_rpm
                ),
            ));
        }
        check_axis(&e.fuel_map_speed_rpm).map_err(|r| bad("engine.fuel_map_speed_rpm", r))?;
        check_axis(&e.fuel_map_torque).map_err(|r| bad("engine.fuel_map_torque", r))?;
        if e.fuel_map_g_per_s.len() != e.fuel_map_speed_rpm.len() {
            return Err(bad(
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
                return Err(bad(
                    "engine.fuel_map_g_per_s",
                    format!(
                        "row {i} has {} values for {} torques",
                        row.len(),
                        e.fuel_map_torque.len()
                    ),
                ));
            }
            if let Some(v) = row.iter().find(|v| !(v.is_finite() && **v >= 0.0)) {
                return Err(bad(
                    "engine.fuel_map_g_per_s",
                    format!("row {i}: value {v}: allowed range [0, inf) g/s"),
                ));
            }
        }
        Ok(())
    }

    /// Parse and validate from TOML text.
    pub fn from_toml_str(text: &str, origin: &Path) -> Result<Vehicle, VehicleError> {
        let v: Vehicle = toml::from_str(text).map_err(|e| VehicleError::Parse {
            file: origin.to_path_buf(),
            source: e,
        })?;
        v.validate(&origin.display().to_string())?;
        Ok(v)
    }

    /// Load and validate a vehicle file.
    pub fn load(path: &Path) -> Result<Vehicle, VehicleError> {
        let text = std::fs::read_to_string(path).map_err(|e| VehicleError::Io {
            file: path.to_path_buf(),
            source: e,
        })?;
        Self::from_toml_str(&text, path)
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
