//! Cavity geometry with tilt and misalignment (paper §2.1, Eqs. 1-13, as corrected in docs/model.md).
//!
//! Global frame: origin on the disk axis in the meridian plane of the roller, X along the
//! disk axis (input disk at X < 0, output disk at X > 0), Y radial, Z = X × Y
//! (circumferential). The cavity centre is c = (0, Y0, 0). The roller axis n passes
//! through c; the roller rim (radius r_R) lies in the plane (P − c)·n = −h.
//!
//! Contact frames (one per contact, both right-handed and orthonormal):
//! x = rolling direction = the disk's surface velocity direction (+Z at the input,
//! −Z at the output), z = contact normal towards c, y = z × x.
//! This is the paper's frame at the input (Eq. 15); at the output the paper writes Eq. 16
//! in the roller's rolling direction instead, which is the same vector rotated by Φ_S.

use crate::design::{Design, RollerRollingRadius};
use nalgebra::Vector3;

pub type V3 = Vector3<f64>;

/// Which contact: the input disk (E, "entrada") or the output disk (S, "saída").
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Side {
    Input,
    Output,
}

/// Tilt and misalignment of one roller [rad].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Attitude {
    /// Tilt θ (θ > 0 is reduction: Y_E < Y_S).
    pub theta: f64,
    /// Misalignment α (rotation about the radial axis Y).
    pub alpha: f64,
    /// Misalignment β (rotation about the disk axis X).
    pub beta: f64,
}

/// Geometry of one contact.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactGeometry {
    /// Contact point P (global frame) [m].
    pub point: V3,
    /// P − c [m], |P − c| = R.
    pub d: V3,
    /// Contact frame: rolling direction x, transverse y, normal z towards c.
    pub x: V3,
    pub y: V3,
    pub z: V3,
    /// Φ_i: angle from the disk's rolling direction x to the roller's rolling direction,
    /// measured about z (Eqs. 7-8) [rad].
    pub phi: f64,
    /// Unit surface velocity of the roller at P for ω_R > 0 (n × d / r_R).
    pub roller_dir: V3,
    /// Disk principal radii (Eq. 5): along rolling (convex, > 0) and meridian (concave, −R) [m].
    pub r_dx: f64,
    pub r_dy: f64,
    /// Roller radii projected on the disk directions (Eq. 6) [m].
    pub r_rox: f64,
    pub r_roy: f64,
    /// Equivalent radii 1/R_x = 1/R_Dx + 1/R_Rox, 1/R_y = 1/R_Dy + 1/R_Roy [m].
    pub rx: f64,
    pub ry: f64,
    /// sin δ_i = |X_i| / R (loading cam, Eq. 22).
    pub sin_delta: f64,
}

impl ContactGeometry {
    /// Contact height Y_i (distance from the disk axis) [m].
    pub fn height(&self) -> f64 {
        self.point.y
    }
}

/// Geometry of one roller in its cavity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CavityGeometry {
    pub attitude: Attitude,
    /// h = R cos γ [m].
    pub h: f64,
    /// r_R = sqrt(R² − h²) = R sin γ [m].
    pub r_r: f64,
    /// Roller axis n (unit).
    pub n: V3,
    /// G of Eq. 4 = 1 − n_Z².
    pub g: f64,
    pub input: ContactGeometry,
    pub output: ContactGeometry,
}

impl CavityGeometry {
    /// Ideal transmission ratio RT_Tid = Y_E / Y_S (Eq. 1).
    pub fn ratio_ideal(&self) -> f64 {
        self.input.height() / self.output.height()
    }

    pub fn contact(&self, side: Side) -> &ContactGeometry {
        match side {
            Side::Input => &self.input,
            Side::Output => &self.output,
        }
    }
}

/// Why a geometry does not exist.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum GeometryError {
    #[error("|theta| beyond the design's tilt limit")]
    TiltLimit,
    #[error("the roller rim does not reach the torus meridian (R²G < h²)")]
    RimMissesTorus,
    #[error("a contact lies on the wrong disk or at the disk axis")]
    ContactOffDisk,
    #[error("roller crown radius r_a ≥ R: the contact is not convex-concave")]
    CrownTooFlat,
}

/// Roller axis n = [S_R0]⁻¹ ŷ with [S_R0]⁻¹ = R_Y(α)·R_Z(θ)·R_X(β) (Eq. 10).
pub fn roller_axis(att: Attitude) -> V3 {
    let (sa, ca) = att.alpha.sin_cos();
    let (st, ct) = att.theta.sin_cos();
    let (sb, cb) = att.beta.sin_cos();
    V3::new(-ca * st * cb + sa * sb, ct * cb, sa * st * cb + ca * sb)
}

/// G of Eq. 4 in closed form (equal to 1 − n_Z²; kept to cite the paper).
pub fn g_eq4(att: Attitude) -> f64 {
    let (sa, ca) = att.alpha.sin_cos();
    let st = att.theta.sin();
    let (sb, cb) = att.beta.sin_cos();
    1.0 - ca * ca * sb * sb
        - sa * sa * cb * cb * st * st
        - 0.5 * (2.0 * att.alpha).sin() * (2.0 * att.beta).sin() * st
}

/// Contact heights Y_E, Y_S (Eqs. 2-3 with the corrected root sqrt(R²·G − h²)).
pub fn contact_heights(design: &Design, att: Attitude) -> Option<(f64, f64)> {
    let r = design.geometry.cavity_radius;
    let y0 = design.geometry.torus_radius;
    let h = r * design.gamma().cos();
    let (sa, ca) = att.alpha.sin_cos();
    let (st, ct) = att.theta.sin_cos();
    let (sb, cb) = att.beta.sin_cos();
    let g = g_eq4(att);
    let disc = r * r * g - h * h;
    if disc < 0.0 {
        return None;
    }
    let root = disc.sqrt();
    let m = ca * st * cb - sa * sb;
    let ye = y0 - (h * cb * ct + m * root) / g;
    let ys = y0 - (h * cb * ct - m * root) / g;
    Some((ye, ys))
}

/// Full geometry of one roller: contact points, frames, Φ and principal radii.
pub fn cavity_geometry(design: &Design, att: Attitude) -> Result<CavityGeometry, GeometryError> {
    let gm = &design.geometry;
    if att.theta.abs() > design.theta_limit() * (1.0 + 1e-12) {
        return Err(GeometryError::TiltLimit);
    }
    let r = gm.cavity_radius;
    let y0 = gm.torus_radius;
    let gamma = design.gamma();
    let h = r * gamma.cos();
    let r_r = r * gamma.sin();
    if gm.roller_profile_radius >= r {
        return Err(GeometryError::CrownTooFlat);
    }
    let n = roller_axis(att);
    let g = n.x * n.x + n.y * n.y;
    let disc = r * r * g - h * h;
    if disc < 0.0 || g <= 0.0 {
        return Err(GeometryError::RimMissesTorus);
    }
    let root = disc.sqrt();
    // d = (−h n_p + σ root n_p⊥) / G with n_p⊥ = (−n_y, n_x): σ = +1 input, −1 output.
    let d_of = |sigma: f64| V3::new(-h * n.x - sigma * root * n.y, -h * n.y + sigma * root * n.x, 0.0) / g;
    let c = V3::new(0.0, y0, 0.0);
    let rolling_roller_radius = match gm.roller_rolling_radius {
        RollerRollingRadius::Exact => r,
        RollerRollingRadius::Paper => r_r,
    };
    let make = |side: Side| -> Result<ContactGeometry, GeometryError> {
        let (sigma, x_dir) = match side {
            Side::Input => (1.0, V3::new(0.0, 0.0, 1.0)),
            Side::Output => (-1.0, V3::new(0.0, 0.0, -1.0)),
        };
        let d = d_of(sigma);
        let point = c + d;
        // Input contact must be on the input disk (X < 0), output on the output disk, and
        // off the disk axis. Above the cavity centre (Y > Y0) the disk is concave along
        // rolling too (R_Dx < 0 in Eq. 5), which is fine while 1/R_x stays positive.
        let on_disk = match side {
            Side::Input => point.x < 0.0,
            Side::Output => point.x > 0.0,
        };
        if !on_disk || point.y <= 0.0 {
            return Err(GeometryError::ContactOffDisk);
        }
        let z = -d / r;
        let x = x_dir;
        let y = z.cross(&x);
        let roller_dir = n.cross(&d) / r_r;
        let phi = roller_dir.dot(&y).atan2(roller_dir.dot(&x));
        let (sp, cp) = phi.sin_cos();
        let (c2, s2) = (cp * cp, sp * sp);
        // Eq. 5: disk radii in the disk frame.
        let r_dx = r * point.y / (y0 - point.y);
        let r_dy = -r;
        // Eq. 6: roller radii as the paper's weighted average over Φ.
        let ra = gm.roller_profile_radius;
        let r_rox = c2 * rolling_roller_radius + s2 * ra;
        let r_roy = s2 * rolling_roller_radius + c2 * ra;
        let inv_rx = (y0 - point.y) / (r * point.y) + 1.0 / r_rox;
        if inv_rx <= 0.0 {
            return Err(GeometryError::CrownTooFlat);
        }
        let rx = 1.0 / inv_rx;
        let inv_ry = 1.0 / r_dy + 1.0 / r_roy;
        if inv_ry <= 0.0 {
            return Err(GeometryError::CrownTooFlat);
        }
        let ry = 1.0 / inv_ry;
        Ok(ContactGeometry {
            point,
            d,
            x,
            y,
            z,
            phi,
            roller_dir,
            r_dx,
            r_dy,
            r_rox,
            r_roy,
            rx,
            ry,
            sin_delta: point.x.abs() / r,
        })
    };
    Ok(CavityGeometry {
        attitude: att,
        h,
        r_r,
        n,
        g,
        input: make(Side::Input)?,
        output: make(Side::Output)?,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eq4_equals_one_minus_nz_squared() {
        for &(t, a, b) in &[(0.3, 0.02, -0.01), (-0.5, -0.03, 0.04), (0.0, 0.1, 0.1)] {
            let att = Attitude {
                theta: t,
                alpha: a,
                beta: b,
            };
            let n = roller_axis(att);
            assert!((g_eq4(att) - (1.0 - n.z * n.z)).abs() < 1e-14);
            assert!((n.norm() - 1.0).abs() < 1e-14);
        }
    }

    #[test]
    fn heights_match_eq2_3() {
        let d = Design::default();
        let att = Attitude {
            theta: 0.2,
            alpha: 0.01,
            beta: -0.02,
        };
        let g = cavity_geometry(&d, att).unwrap();
        let (ye, ys) = contact_heights(&d, att).unwrap();
        assert!((g.input.height() - ye).abs() < 1e-14);
        assert!((g.output.height() - ys).abs() < 1e-14);
    }
}
