//! The traction battery behind the motor: usable capacity, charge and discharge efficiencies,
//! state-of-charge window and initial state of charge (`[battery]` in the vehicle file; every
//! field defaults, so vehicle files written before the battery existed still load).
//!
//! Sign: the battery's internal power P_b is positive when it discharges. The motor's
//! mechanical power P_m (motor on the shaft, positive when it drives) maps to
//! P_b = P_m / η_dis (P_m ≥ 0) or P_b = P_m η_ch (P_m < 0, regeneration), so the battery's
//! loss P_b − P_m is never negative. (The paper's motor has no efficiency map of its own: the
//! two efficiencies stand for motor, inverter and cells together.)
//!
//! The state of charge integrates by the trapezoid rule like every other energy,
//! SOC_n = SOC_{n−1} − ½ (P_{b,n−1} + P_{b,n}) dt / C, and [`BatteryState::limits`] caps each
//! step's power so that SOC stays inside [soc_min, soc_max] exactly (see its doc).

use serde::{Deserialize, Serialize};

/// `[battery]` of the vehicle file.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Battery {
    /// Capacity C [J] (the whole 0-1 SOC range).
    pub capacity: f64,
    /// Charging efficiency η_ch [-] (mechanical at the motor shaft → stored).
    pub charge_efficiency: f64,
    /// Discharging efficiency η_dis [-] (stored → mechanical at the motor shaft).
    pub discharge_efficiency: f64,
    /// Lowest state of charge the motor may discharge to [-].
    pub soc_min: f64,
    /// Highest state of charge regeneration may charge to [-].
    pub soc_max: f64,
    /// State of charge at the start of a launch or cycle [-].
    pub soc_initial: f64,
}

impl Default for Battery {
    /// A 1.5 kWh hybrid pack (5.4 MJ; the size of a full hybrid's NiMH or Li-ion pack), 95 %
    /// each way, used between 30 % and 80 %, starting at 60 %.
    fn default() -> Self {
        Battery {
            capacity: 5.4e6,
            charge_efficiency: 0.95,
            discharge_efficiency: 0.95,
            soc_min: 0.3,
            soc_max: 0.8,
            soc_initial: 0.6,
        }
    }
}

impl Battery {
    /// Internal battery power [W] (discharge positive) for a motor mechanical power [W].
    pub fn internal_power(&self, motor_power: f64) -> f64 {
        if motor_power >= 0.0 {
            motor_power / self.discharge_efficiency
        } else {
            motor_power * self.charge_efficiency
        }
    }
}

/// The battery's state between steps of one launch.
///
/// Besides SOC it keeps s̃ = SOC − ½ P_b dt / C of the last step: the state of charge the
/// trapezoid rule would reach if the next step's power were zero. Capping a step's power so
/// that s̃ stays in [soc_min, soc_max] keeps SOC itself there as well (a discharging step ends
/// with SOC = s̃ + ½ P_b dt / C ≥ s̃ ≥ soc_min and at most the previous s̃ minus its energy, so
/// ≤ soc_max; charging mirrors it), so the limits hold exactly, not to within a step.
#[derive(Debug, Clone, Copy)]
pub struct BatteryState {
    pub soc: f64,
    /// s̃ (see the type's doc).
    tail: f64,
    /// Internal power of the last step [W].
    power: f64,
    /// Whether a step has been taken (the first step carries half the trapezoid's weight).
    started: bool,
}

/// What the battery allows the motor in one step: its largest mechanical power driving and
/// regenerating [W] (≥ 0).
#[derive(Debug, Clone, Copy)]
pub struct PowerLimits {
    pub assist: f64,
    pub regen: f64,
}

impl PowerLimits {
    /// No battery limit (a vehicle without a motor never asks).
    pub const NONE: PowerLimits = PowerLimits {
        assist: f64::INFINITY,
        regen: f64::INFINITY,
    };
}

impl BatteryState {
    pub fn start(b: &Battery) -> BatteryState {
        BatteryState {
            soc: b.soc_initial,
            tail: b.soc_initial,
            power: 0.0,
            started: false,
        }
    }

    /// The weight of this step's power in its own SOC update: ½ for the first step (the
    /// trapezoid's end point), 1 afterwards (its half now and its half in the next step).
    fn weight(&self) -> f64 {
        if self.started {
            1.0
        } else {
            0.5
        }
    }

    /// The motor's mechanical power limits for the next step of length `dt` [s].
    pub fn limits(&self, b: &Battery, dt: f64) -> PowerLimits {
        let e = b.capacity / (self.weight() * dt);
        PowerLimits {
            assist: ((self.tail - b.soc_min) * e).max(0.0) * b.discharge_efficiency,
            regen: ((b.soc_max - self.tail) * e).max(0.0) / b.charge_efficiency,
        }
    }

    /// Take a step of internal power `p_b` [W] over `dt` [s]; returns the new SOC.
    pub fn advance(&mut self, b: &Battery, p_b: f64, dt: f64) -> f64 {
        let k = dt / b.capacity;
        if self.started {
            self.soc -= 0.5 * (self.power + p_b) * k;
            self.tail -= p_b * k;
        } else {
            self.tail -= 0.5 * p_b * k;
        }
        self.power = p_b;
        self.started = true;
        self.soc
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn soc_stays_inside_its_window_under_any_power_sequence() {
        let b = Battery {
            capacity: 2.0e5,
            ..Battery::default()
        };
        let dt = 1.0;
        for drive in [true, false] {
            let mut s = BatteryState::start(&b);
            let mut hit = false;
            for n in 0..400 {
                let lim = s.limits(&b, dt);
                // Ask for 20 kW one way (with a wobble), capped as the launch caps it.
                let want = 20e3 * (1.0 + 0.5 * ((n as f64) * 0.7).sin());
                let p_m = if drive {
                    want.min(lim.assist)
                } else {
                    -want.min(lim.regen)
                };
                let soc = s.advance(&b, b.internal_power(p_m), dt);
                assert!(
                    soc >= b.soc_min - 1e-12 && soc <= b.soc_max + 1e-12,
                    "step {n}: soc {soc}"
                );
                hit |= (soc - if drive { b.soc_min } else { b.soc_max }).abs() < 1e-3;
            }
            assert!(hit, "the limit was reached (drive {drive})");
        }
    }

    #[test]
    fn loss_is_never_negative() {
        let b = Battery::default();
        for p in [-1e4, -1.0, 0.0, 1.0, 1e4] {
            assert!(b.internal_power(p) - p >= 0.0, "{p}");
        }
    }
}
