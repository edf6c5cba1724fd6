//! The induction motor of the paper's sections 3-4 and where it sits in the chain.

use crate::fields::{Bounds, FieldInfo};
use serde::{Deserialize, Serialize};

pub use crate::units::{rad_s_to_rpm, rpm_to_rad_s};

/// Induction motor: constant torque P/ω_base up to ω_base = ω_max/λ, constant power P up to
/// ω_max, zero above (Fig. 4; Ehsani et al. 2005). The TOML names (`[motor] power`,
/// `max_speed_rpm`, `lambda`) are the same in vehicle files and sweep files, and the
/// designs table's columns `motor_power`, `motor_max_speed`, `motor_lambda` follow them.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Motor {
    /// Maximum (rated) power P [W].
    pub power: f64,
    /// Maximum speed [rpm].
    pub max_speed_rpm: f64,
    /// Field-weakening ratio λ = ω_max / ω_base [-].
    pub lambda: f64,
}

/// `motor.power`: shared by vehicle files (`crate::vehicle::RANGES`) and sweep axes.
pub const POWER: FieldInfo = FieldInfo {
    field: "motor.power",
    unit: "W",
    bounds: Bounds::closed(0.0, 1e6),
    integer: false,
    why: "from no motor to 1 MW, past any road vehicle's traction motor; the paper's: 14.4 kW",
};

/// `motor.max_speed_rpm` (one cap for vehicle and sweep files; sweeps used to stop at 30,000).
pub const MAX_SPEED_RPM: FieldInfo = FieldInfo {
    field: "motor.max_speed_rpm",
    unit: "rpm",
    bounds: Bounds::closed(1.0, 50_000.0),
    integer: false,
    why: "traction motors reach 20,000-30,000 rpm; at 50,000 rpm a 0.1 m rotor's rim runs at 260 m/s, \
          near the burst speed of laminated steel; the paper's: 900 rpm",
};

/// `motor.lambda`.
pub const LAMBDA: FieldInfo = FieldInfo {
    field: "motor.lambda",
    unit: "-",
    bounds: Bounds::closed(1.0, 20.0),
    integer: false,
    why: "ω_max/ω_base: 1 is no field weakening; induction motors reach 4-6, 20 is past any design; the paper's: 4",
};

impl Motor {
    /// ω_max [rad/s].
    pub fn max_speed(&self) -> f64 {
        rpm_to_rad_s(self.max_speed_rpm)
    }

    /// ω_base = ω_max / λ [rad/s].
    pub fn base_speed(&self) -> f64 {
        self.max_speed() / self.lambda
    }

    /// Largest torque [N·m] the motor gives at shaft speed `omega` [rad/s] (≥ 0).
    pub fn available_torque(&self, omega: f64) -> f64 {
        let w = omega.abs();
        let wb = self.base_speed();
        if w <= wb {
            self.power / wb
        } else if w <= self.max_speed() {
            self.power / w
        } else {
            0.0
        }
    }
}

/// Which shaft of Table 1 the motor turns with (names as in docs/model.md, "Motor").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Placement {
    /// No motor: the conventional vehicle (the paper's case a).
    #[default]
    None,
    /// On the engine crank, ω_2.
    P1Engine,
    /// On the CVT input, ω_3.
    P2CvtInput,
    /// On the driveshaft, ω_6 (the paper's case c).
    P3Driveshaft,
    /// On the wheel shaft, ω_8 (the paper's case b).
    P4Wheels,
}

impl Placement {
    pub const ALL: [Placement; 5] = [
        Placement::None,
        Placement::P1Engine,
        Placement::P2CvtInput,
        Placement::P3Driveshaft,
        Placement::P4Wheels,
    ];

    pub fn as_str(self) -> &'static str {
        match self {
            Placement::None => "none",
            Placement::P1Engine => "p1_engine",
            Placement::P2CvtInput => "p2_cvt_input",
            Placement::P3Driveshaft => "p3_driveshaft",
            Placement::P4Wheels => "p4_wheels",
        }
    }

    /// Table 1 shaft number the motor turns with (0 for none).
    pub fn shaft(self) -> u8 {
        match self {
            Placement::None => 0,
            Placement::P1Engine => 2,
            Placement::P2CvtInput => 3,
            Placement::P3Driveshaft => 6,
            Placement::P4Wheels => 8,
        }
    }
}

impl std::fmt::Display for Placement {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

impl std::str::FromStr for Placement {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Placement::ALL
            .into_iter()
            .find(|p| p.as_str() == s)
            .ok_or_else(|| {
                format!(
                    "unknown motor placement {s:?}: allowed values are none, p1_engine (ω_2), \
                     p2_cvt_input (ω_3), p3_driveshaft (ω_6), p4_wheels (ω_8)"
                )
            })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn torque_curve_of_the_paper_motor() {
        let m = Motor {
            power: 14400.0,
            max_speed_rpm: 900.0,
            lambda: 4.0,
        };
        let wb = rpm_to_rad_s(225.0);
        assert!((m.available_torque(0.0) - 14400.0 / wb).abs() < 1e-9);
        assert!((m.available_torque(wb) - 14400.0 / wb).abs() < 1e-9);
        let w = rpm_to_rad_s(600.0);
        assert!((m.available_torque(w) * w - 14400.0).abs() < 1e-9);
        assert_eq!(m.available_torque(rpm_to_rad_s(900.1)), 0.0);
    }

    #[test]
    fn placement_names_round_trip_and_unknown_is_clear() {
        for p in Placement::ALL {
            assert_eq!(p.as_str().parse::<Placement>().unwrap(), p);
        }
        let e = "p5_trunk".parse::<Placement>().unwrap_err();
        assert!(e.contains("p5_trunk") && e.contains("p4_wheels"), "{e}");
    }
}
