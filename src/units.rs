//! Unit conversions at the edges of the crate: files, command-line flags and tables name
//! some quantities in rpm or km/h; everything inside is SI (rad/s, m/s).
//!
//! One spelling per conversion, so two paths through the code give the same bits for the
//! same input. Angles use the standard library's `f64::to_radians` / `f64::to_degrees`
//! (already one spelling; no wrapper here).

use std::f64::consts::PI;

/// rpm → rad/s: `rpm · π / 30`.
pub fn rpm_to_rad_s(rpm: f64) -> f64 {
    rpm * PI / 30.0
}

/// rad/s → rpm: `ω · 30 / π`.
pub fn rad_s_to_rpm(omega: f64) -> f64 {
    omega * 30.0 / PI
}

/// km/h → m/s: `v / 3.6`.
pub fn kmh_to_m_s(kmh: f64) -> f64 {
    kmh / 3.6
}

/// m/s → km/h: `v · 3.6`.
pub fn m_s_to_kmh(v: f64) -> f64 {
    v * 3.6
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn conversions_invert_each_other() {
        for x in [0.0, 225.0, 900.0, 2000.0, 6500.0] {
            assert!((rad_s_to_rpm(rpm_to_rad_s(x)) - x).abs() <= 1e-12 * x.max(1.0));
            assert!((m_s_to_kmh(kmh_to_m_s(x)) - x).abs() <= 1e-12 * x.max(1.0));
        }
        assert!((rpm_to_rad_s(30.0) - PI).abs() < 1e-15);
        assert_eq!(m_s_to_kmh(10.0), 36.0);
    }
}
