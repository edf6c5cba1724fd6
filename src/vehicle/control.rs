//! Ratio control (docs/model.md): the engine speed comes from the engine's power on its optimal
//! operating line, and the tilt θ is solved so that the cavity's ACTUAL ratio (with slip)
//! meets the ratio that speed asks for, clamped to the design's tilt limits.
//!
//! The launch iterates: with the slip cr of the latest cavity solve, the ideal ratio needed is
//! ρ_target / (1 − cr), and θ follows from the geometry alone (Eq. 1 with Eqs. 2-3), which is
//! monotone in θ (θ > 0 reduction). The next solve updates cr; a few rounds converge because
//! cr changes little with θ.

use crate::design::Design;
use crate::physics::geometry::{contact_heights, Attitude};

/// Ideal cavity ratio Y_E / Y_S (Eq. 1) at tilt `theta` [rad], α = β = 0; None where the
/// geometry does not exist.
pub fn ideal_ratio(design: &Design, theta: f64) -> Option<f64> {
    let (ye, ys) = contact_heights(
        design,
        Attitude {
            theta,
            alpha: 0.0,
            beta: 0.0,
        },
    )?;
    if ye > 0.0 && ys > 0.0 {
        Some(ye / ys)
    } else {
        None
    }
}

/// The design's ideal ratio limits (ρ_min at +θ_lim, ρ_max at −θ_lim): Table 2's 0.4328 and
/// 2.3103 for Table 3.
pub fn ratio_limits(design: &Design) -> Option<(f64, f64)> {
    let t = design.theta_limit();
    Some((ideal_ratio(design, t)?, ideal_ratio(design, -t)?))
}

/// Tilt θ [rad] whose ideal ratio is `rho`, clamped to ±θ_lim; returns (θ, clamped).
pub fn theta_for_ideal_ratio(design: &Design, rho: f64) -> (f64, bool) {
    let lim = design.theta_limit();
    let (rmin, rmax) = match ratio_limits(design) {
        Some(r) => r,
        None => return (lim, true),
    };
    if rho.is_nan() || rho <= rmin {
        return (lim, true);
    }
    if rho >= rmax {
        return (-lim, true);
    }
    // Ratio decreases with θ: bisection to round-off (60 halvings of 2 θ_lim).
    let (mut lo, mut hi) = (-lim, lim);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        match ideal_ratio(design, mid) {
            Some(r) if r > rho => lo = mid,
            Some(_) => hi = mid,
            None => break,
        }
    }
    (0.5 * (lo + hi), false)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn limits_are_table2_and_inversion_round_trips() {
        let d = Design::default();
        let (lo, hi) = ratio_limits(&d).unwrap();
        assert!(
            (lo - 0.4328).abs() < 1e-3 && (hi - 2.3103).abs() < 1e-3,
            "{lo} {hi}"
        );
        for rho in [0.5, 0.8, 1.0, 1.7, 2.2] {
            let (th, c) = theta_for_ideal_ratio(&d, rho);
            assert!(!c);
            assert!((ideal_ratio(&d, th).unwrap() - rho).abs() < 1e-12);
        }
        assert_eq!(theta_for_ideal_ratio(&d, 0.1), (d.theta_limit(), true));
        assert_eq!(theta_for_ideal_ratio(&d, 5.0), (-d.theta_limit(), true));
    }
}
