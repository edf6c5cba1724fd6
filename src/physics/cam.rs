//! Loading cam (Eq. 22, with docs/model.md's reading) and power-roller bearing loss (Eq. 23).

use super::geometry::CavityGeometry;
use crate::design::Design;
use std::f64::consts::PI;

/// Axial cam force F_a = 2π |T| / L_c + preload [N], for the torque `t` [N·m] of one cavity.
/// The cam is bidirectional (ramps both ways, docs/model.md): a reversed torque (power flowing
/// from the output disk back to the input) clamps the cavity as hard as the same forward one.
pub fn axial_force(design: &Design, t: f64) -> f64 {
    2.0 * PI * t.abs() / design.cam.lead + design.cam.preload
}

/// Eq. 22: normal contact loads Q_E, Q_S [N] = F_a / (N_rc sin δ_i) with sin δ_i = |X_i|/R
/// (axial equilibrium of each disk, so Q_E ≠ Q_S when θ ≠ 0).
pub fn normal_loads(design: &Design, geo: &CavityGeometry, t: f64) -> (f64, f64) {
    let fa = axial_force(design, t);
    let nrc = design.rollers_per_cavity as f64;
    (
        fa / (nrc * geo.input.sin_delta),
        fa / (nrc * geo.output.sin_delta),
    )
}

/// Eq. 23: bearing loss torque per roller T_BL = c [(Q_E + Q_S) cos γ]^e [N·m], Q in N,
/// acting on the roller's spin axis against its rotation.
pub fn bearing_loss_torque(design: &Design, q_e: f64, q_s: f64) -> f64 {
    let load = (q_e + q_s) * design.gamma().cos();
    if load <= 0.0 {
        return 0.0;
    }
    design.bearing.coefficient * load.powf(design.bearing.exponent)
}
