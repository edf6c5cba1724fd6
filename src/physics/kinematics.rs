//! Slip, side-slip and spin of the two contacts (paper Eqs. 14-16).
//!
//! V_rel is the velocity of the driving surface relative to the driven one: at the input
//! the disk drives the roller (Eq. 15), at the output the roller drives the disk (Eq. 16).
//! The spin is the difference of the two bodies' angular velocities projected on the
//! contact normal z (driver minus driven), so that V_rel(x, y) = (V_slip, V_side) + ω_spin·(−y, x)
//! exactly as Eq. 14.
//!
//! The unknowns are written as speed slips, which keeps V_slip free of cancellation:
//! ω_R = (1 − s_in)·ω_E·Y_E / r_R and ω_S = (1 − s_out)·ω_R·r_R / Y_S.

use super::geometry::{CavityGeometry, ContactGeometry};

/// Relative motion at one contact, in its contact frame.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ContactKinematics {
    /// V_slip: relative velocity along rolling [m/s].
    pub v_slip: f64,
    /// V_side-slip: relative velocity across rolling [m/s].
    pub v_side: f64,
    /// ω_spin: relative angular velocity about the contact normal [rad/s].
    pub omega_spin: f64,
    /// Surface speed of the driving body [m/s].
    pub driver_speed: f64,
    /// Mean surface speed V_f of Eq. 20 [m/s].
    pub mean_speed: f64,
}

/// 1 − cos Φ without cancellation.
fn one_minus_cos(phi: f64) -> f64 {
    let s = (0.5 * phi).sin();
    2.0 * s * s
}

/// Roller speed ω_R [rad/s] for input speed ω_E and input slip s_in.
pub fn roller_speed(geo: &CavityGeometry, omega_e: f64, s_in: f64) -> f64 {
    (1.0 - s_in) * omega_e * geo.input.height() / geo.r_r
}

/// Output disk speed ω_S [rad/s] for roller speed ω_R and output slip s_out.
pub fn output_speed(geo: &CavityGeometry, omega_r: f64, s_out: f64) -> f64 {
    (1.0 - s_out) * omega_r * geo.r_r / geo.output.height()
}

/// Eq. 15 (input contact: the disk drives the roller), with Eq. 14's spin
/// ω_spin,E = (Ω_E − Ω_R)·z_E = ω_E z_E,X − ω_R h/R.
pub fn input_contact(geo: &CavityGeometry, cavity_radius: f64, omega_e: f64, s_in: f64) -> ContactKinematics {
    let c: &ContactGeometry = &geo.input;
    let u_disk = c.height() * omega_e;
    let u_roller = (1.0 - s_in) * u_disk;
    let (sp, cp) = c.phi.sin_cos();
    let omega_r = roller_speed(geo, omega_e, s_in);
    ContactKinematics {
        v_slip: u_disk * (s_in * cp + one_minus_cos(c.phi)),
        v_side: -u_roller * sp,
        omega_spin: omega_e * c.z.x - omega_r * geo.h / cavity_radius,
        driver_speed: u_disk,
        mean_speed: 0.5 * (u_disk + u_roller),
    }
}

/// Eq. 16 (output contact: the roller drives the disk), written in the disk's rolling
/// frame: V = r_R ω_R (cos Φ_S, sin Φ_S) − Y_S ω_S (1, 0); spin
/// ω_spin,S = (Ω_R − Ω_S)·z_S = ω_R h/R + ω_S z_S,X (Ω_S = −ω_S X̂).
pub fn output_contact(
    geo: &CavityGeometry,
    cavity_radius: f64,
    omega_r: f64,
    s_out: f64,
) -> ContactKinematics {
    let c: &ContactGeometry = &geo.output;
    let u_roller = geo.r_r * omega_r;
    let u_disk = (1.0 - s_out) * u_roller;
    let (sp, _) = c.phi.sin_cos();
    let omega_s = output_speed(geo, omega_r, s_out);
    ContactKinematics {
        v_slip: u_roller * (s_out - one_minus_cos(c.phi)),
        v_side: u_roller * sp,
        omega_spin: omega_r * geo.h / cavity_radius + omega_s * c.z.x,
        driver_speed: u_roller,
        mean_speed: 0.5 * (u_disk + u_roller),
    }
}

/// The rate d/ds_in of [`input_contact`] (every field, per unit input slip). The kinematics
/// are affine in the slip, so the rate is the difference of the values at s = 1 and s = 0
/// (tests hold the affinity).
pub fn input_contact_rate(geo: &CavityGeometry, cavity_radius: f64, omega_e: f64) -> ContactKinematics {
    difference(
        &input_contact(geo, cavity_radius, omega_e, 1.0),
        &input_contact(geo, cavity_radius, omega_e, 0.0),
    )
}

/// The rate d/ds_out of [`output_contact`] at a fixed roller speed, as [`input_contact_rate`].
pub fn output_contact_rate(geo: &CavityGeometry, cavity_radius: f64, omega_r: f64) -> ContactKinematics {
    difference(
        &output_contact(geo, cavity_radius, omega_r, 1.0),
        &output_contact(geo, cavity_radius, omega_r, 0.0),
    )
}

fn difference(a: &ContactKinematics, b: &ContactKinematics) -> ContactKinematics {
    ContactKinematics {
        v_slip: a.v_slip - b.v_slip,
        v_side: a.v_side - b.v_side,
        omega_spin: a.omega_spin - b.omega_spin,
        driver_speed: a.driver_speed - b.driver_speed,
        mean_speed: a.mean_speed - b.mean_speed,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::design::Design;
    use crate::physics::geometry::{cavity_geometry, Attitude};

    /// The rates are exact only if the kinematics are affine in the slip: every field at any
    /// slip must be its value at 0 plus the slip times the rate.
    #[test]
    fn contact_kinematics_are_affine_in_the_slip() {
        let d = Design::default();
        let r = d.geometry.cavity_radius;
        for theta in [-0.4, 0.0, 0.3] {
            let geo = cavity_geometry(
                &d,
                Attitude {
                    theta,
                    alpha: 0.002,
                    beta: -0.001,
                },
            )
            .unwrap();
            let (omega_e, omega_r) = (300.0, 410.0);
            let cases: [(&dyn Fn(f64) -> ContactKinematics, ContactKinematics); 2] = [
                (
                    &|s| input_contact(&geo, r, omega_e, s),
                    input_contact_rate(&geo, r, omega_e),
                ),
                (
                    &|s| output_contact(&geo, r, omega_r, s),
                    output_contact_rate(&geo, r, omega_r),
                ),
            ];
            for (kin, rate) in cases {
                let k0 = kin(0.0);
                for s in [-0.6, 1e-3, 0.02, 0.7] {
                    let k = kin(s);
                    let pairs = [
                        (k.v_slip, k0.v_slip + s * rate.v_slip, rate.v_slip),
                        (k.v_side, k0.v_side + s * rate.v_side, rate.v_side),
                        (k.omega_spin, k0.omega_spin + s * rate.omega_spin, rate.omega_spin),
                        (k.mean_speed, k0.mean_speed + s * rate.mean_speed, rate.mean_speed),
                    ];
                    for (i, (a, b, scale)) in pairs.into_iter().enumerate() {
                        let tol = 1e-12 * (a.abs() + b.abs() + scale.abs());
                        assert!((a - b).abs() <= tol, "θ {theta} s {s} field {i}: {a} vs {b}");
                    }
                }
            }
        }
    }
}
