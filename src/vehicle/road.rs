//! Longitudinal road load, Eq. 24 (Gillespie 1992; Jazar 2008), and the wheel balance Eq. 28.

use serde::{Deserialize, Serialize};

/// Body data of Table 2 [SI].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Body {
    /// Frontal area A_fCar [m²].
    pub frontal_area: f64,
    /// Aerodynamic drag coefficient C_D [-].
    pub drag_coefficient: f64,
    /// Vehicle total mass M_Car [kg].
    pub mass: f64,
    /// Tire effective radius r_w [m].
    pub tire_radius: f64,
    /// Equivalent inertia of ONE wheel I_w [kg·m²] (Eq. 28 counts four).
    pub wheel_inertia: f64,
}

/// Road and air (Eq. 24's constants and inputs).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Road {
    /// Air density ρ [kg/m³].
    pub air_density: f64,
    /// Gravitational acceleration g [m/s²].
    pub gravity: f64,
    /// Rolling resistance fr_0 [-].
    pub rolling_fr0: f64,
    /// Rolling resistance fr_1 [s²/m²].
    pub rolling_fr1: f64,
    /// Wind speed V_ven [m/s], headwind positive.
    pub wind_speed: f64,
    /// Grade δ_pi [deg], uphill positive.
    pub grade_deg: f64,
}

/// Eq. 24: the force opposing the motion ℑ [N] at vehicle speed `v` [m/s]:
/// ½ρ A C_D (V + V_ven)|V + V_ven| + (sin δ + (fr0 + fr1 V²) cos δ) M g.
/// (The aerodynamic term keeps its sign for a tailwind faster than the car.)
pub fn road_load(body: &Body, road: &Road, v: f64) -> f64 {
    let va = v + road.wind_speed;
    let aero = 0.5 * road.air_density * body.frontal_area * body.drag_coefficient * va * va.abs();
    let d = road.grade_deg.to_radians();
    let rolling = (road.rolling_fr0 + road.rolling_fr1 * v * v) * d.cos();
    aero + (d.sin() + rolling) * body.mass * road.gravity
}

/// Eq. 28 (docs/model.md erratum, four wheels) solved for the wheel torque T_9 [N·m] that gives the
/// acceleration `a` [m/s²] at speed `v`: T_9 = r_w (ℑ + M a) + 4 I_w ω̇_9, ω̇_9 = a / r_w.
pub fn wheel_torque(body: &Body, road: &Road, v: f64, a: f64) -> f64 {
    body.tire_radius * (road_load(body, road, v) + body.mass * a)
        + 4.0 * body.wheel_inertia * a / body.tire_radius
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table2() -> (Body, Road) {
        let v = crate::vehicle::Vehicle::default();
        (v.body, v.road)
    }

    #[test]
    fn eq24_at_100_kmh() {
        let (b, r) = table2();
        let v = 27.8;
        let aero = 0.5 * 1.2258 * 2.3 * 0.33 * v * v;
        let roll = (0.015 + 7e-6 * v * v) * 1130.0 * 9.81;
        assert!((road_load(&b, &r, v) - aero - roll).abs() < 1e-9);
    }

    #[test]
    fn wind_and_grade_enter() {
        let (b, mut r) = table2();
        let base = road_load(&b, &r, 10.0);
        r.wind_speed = 5.0;
        assert!(road_load(&b, &r, 10.0) > base);
        r.wind_speed = 0.0;
        r.grade_deg = 2.0;
        let g = road_load(&b, &r, 10.0);
        assert!((g - base - 1130.0 * 9.81 * 2f64.to_radians().sin()).abs() < 5.0);
    }
}
