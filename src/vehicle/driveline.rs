//! The powertrain chain of Table 1 (Eqs. 27-44) with docs/model.md's errata, as stages that carry a
//! torque across a speed ratio with an efficiency, and the clutch of Eq. 26 / 36.
//!
//! Shafts are numbered as in Table 1: 2 engine crank, 3 CVT input (after the input reduction),
//! 4 CVT output, 5 clutch input (after the output reduction), 6 clutch output / driveshaft,
//! 7 differential input, 8 wheel shaft (after the differential), 9 wheels (after the brakes).

use serde::{Deserialize, Serialize};

/// Table 2's driveline data. Speed ratios are ω_out / ω_in of each stage.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Driveline {
    /// Differential RT_d = ω_8 / ω_7 [-] (Eq. 31).
    pub differential_ratio: f64,
    /// Differential efficiency ε_d [-] (Eq. 32).
    pub differential_efficiency: f64,
    /// Driveshaft inertia I_T [kg·m²] (Eq. 34).
    pub driveshaft_inertia: f64,
    /// Driveshaft efficiency ε_E [-] (Eq. 34).
    pub driveshaft_efficiency: f64,
    /// Clutch dissipation coefficient C_embE [N·m·s/rad] (Eq. 36).
    pub clutch_dissipation: f64,
    /// Output reduction RT_S = ω_5 / ω_4 [-] (Eq. 37; Table 2 erratum).
    pub output_reduction_ratio: f64,
    /// Output reduction efficiency ε_tS [-] (Eq. 38).
    pub output_reduction_efficiency: f64,
    /// Input reduction RT_E = ω_3 / ω_2 [-] (Eq. 41).
    pub input_reduction_ratio: f64,
    /// Input reduction efficiency ε_tE [-] (Eq. 42).
    pub input_reduction_efficiency: f64,
}

impl Driveline {
    /// RT_adq = RT_E · RT_S (Table 2 erratum): ω_5 = RT_adq · RT_T · ω_2.
    pub fn rt_adq(&self) -> f64 {
        self.input_reduction_ratio * self.output_reduction_ratio
    }
}

/// A lossy fixed-ratio stage, ω_out = ratio · ω_in. Forward power flow (t_in ≥ 0):
/// t_out = ε t_in / ratio (Eqs. 32, 38, 42); reverse flow (the downstream side drives):
/// t_out = t_in / (ε ratio), so the loss t_in ω_in − t_out ω_out is never negative.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stage {
    pub ratio: f64,
    pub efficiency: f64,
}

impl Stage {
    /// Output torque for an input torque.
    pub fn forward(&self, t_in: f64) -> f64 {
        if t_in >= 0.0 {
            self.efficiency * t_in / self.ratio
        } else {
            t_in / (self.efficiency * self.ratio)
        }
    }

    /// Input torque needed for an output torque (the inverse of [`Stage::forward`]).
    pub fn backward(&self, t_out: f64) -> f64 {
        if t_out >= 0.0 {
            t_out * self.ratio / self.efficiency
        } else {
            t_out * self.ratio * self.efficiency
        }
    }
}

/// Eq. 26 with the cavity's actual ratio at its reduction limit: the clutch slips while the
/// driveshaft is slower than the clutch input would be with the engine at idle,
/// ω_6 < RT_adq · ρ_lim · ω_fun. With zero cavity slip ρ_lim is Table 2's RT_Tmin, which is
/// the printed form; with slip it keeps ω_5 consistent with the engine and cavity speeds.
/// Returns the clutch slip Cr_emb = 1 − ω_6 / max(RT_adq ρ_lim ω_fun, ω_6).
pub fn clutch_slip(omega6: f64, rt_adq: f64, rho_lim: f64, omega_idle: f64) -> f64 {
    let w5 = (rt_adq * rho_lim * omega_idle).max(omega6);
    if w5 <= 0.0 {
        0.0
    } else {
        1.0 - omega6 / w5
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stage_loss_is_never_negative_and_inverts() {
        let s = Stage {
            ratio: 0.72434,
            efficiency: 0.97,
        };
        for t in [-50.0, -1.0, 0.0, 1.0, 50.0] {
            let out = s.forward(t);
            assert!((s.backward(out) - t).abs() < 1e-12);
            let w_in = 100.0;
            let loss = t * w_in - out * s.ratio * w_in;
            assert!(loss >= -1e-12, "t {t}: loss {loss}");
        }
    }

    #[test]
    fn rt_adq_is_table2() {
        let d = crate::vehicle::Vehicle::default().driveline;
        assert!((d.rt_adq() - 0.54110).abs() < 1e-4, "{}", d.rt_adq());
    }

    #[test]
    fn clutch_slip_eq26() {
        assert!((clutch_slip(0.0, 0.5411, 0.4328, 83.8) - 1.0).abs() < 1e-15);
        assert_eq!(clutch_slip(100.0, 0.5411, 0.4328, 83.8), 0.0);
        let half = 0.5 * 0.5411 * 0.4328 * 83.8;
        assert!((clutch_slip(half, 0.5411, 0.4328, 83.8) - 0.5).abs() < 1e-12);
    }
}
