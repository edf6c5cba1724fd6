//! Exact Hertz contact of two elastic bodies (paper §2.3; docs/model.md "Hertz contact").
//!
//! With the curvature ratio α_r = R_y / R_x ≥ 1 (R_x along rolling, the smaller radius),
//! the contact ellipse has semi-axis `a` along rolling and `b ≥ a` across it. Its
//! ellipticity k = b/a solves the classical relation (Johnson, Contact Mechanics, §3.5)
//!
//! ```text
//!   α_r = [k² E(e) − K(e)] / [K(e) − E(e)],   e² = 1 − 1/k²
//! ```
//!
//! and then b³ = 3 Q R_y [K(e) − E(e)] / (π E* e²), a = b/k, p0 = 3Q/(2πab), where
//! E* = E'/2 and E' is Eq. 21's equivalent modulus.

use std::f64::consts::PI;

/// Complete elliptic integrals K(m), E(m) of parameter m = e² by the arithmetic-geometric
/// mean (quadratic convergence; exact to round-off in f64 after ≤ 6 steps for m < 1 − 1e-15).
pub fn elliptic_ke(m: f64) -> (f64, f64) {
    let mut a = 1.0f64;
    let mut b = (1.0 - m).sqrt();
    let mut c2_sum = m; // Σ 2^(n−1) c_n², starting with c0² = m at weight 1/2 (applied below)
    let mut weight = 1.0f64;
    let mut sum = 0.5 * c2_sum;
    for _ in 0..12 {
        let an = 0.5 * (a + b);
        let c = 0.5 * (a - b);
        b = (a * b).sqrt();
        a = an;
        sum += weight * c * c;
        weight *= 2.0;
        c2_sum = c * c;
        if c2_sum < 1e-34 {
            break;
        }
    }
    let k = PI / (2.0 * a);
    (k, k * (1.0 - sum))
}

/// Eq. 21: E_eq = 2 [(1 − ν_A²)/E_A + (1 − ν_B²)/E_B]⁻¹ (Hamrock's E').
pub fn equivalent_modulus(e_a: f64, nu_a: f64, e_b: f64, nu_b: f64) -> f64 {
    2.0 / ((1.0 - nu_a * nu_a) / e_a + (1.0 - nu_b * nu_b) / e_b)
}

/// Residual of the Hertz ellipticity relation for k and curvature ratio α_r ≥ 1:
/// k² E − K − α_r (K − E); also returns K, E.
fn ellipticity_residual(k: f64, alpha_r: f64) -> (f64, f64, f64) {
    let m = 1.0 - 1.0 / (k * k);
    let (kk, ee) = elliptic_ke(m);
    (k * k * ee - kk - alpha_r * (kk - ee), kk, ee)
}

/// Hamrock-Dowson 1981 ellipticity fit k ≈ 1.0339 α_r^0.636 (starting guess, cross-check).
pub fn ellipticity_hamrock_dowson(alpha_r: f64) -> f64 {
    1.0339 * alpha_r.powf(0.636)
}

/// Exact ellipticity k = b/a ≥ 1 for α_r = R_y/R_x ≥ 1 (relative 1e-13).
pub fn ellipticity(alpha_r: f64) -> f64 {
    if alpha_r <= 1.0 + 1e-12 {
        return 1.0;
    }
    // Bracket: the residual is negative at k = 1⁺ (→ (1 − α_r)·0 − …) and positive for
    // large k; safeguarded Newton on ln k with a numerical derivative.
    let mut lo = 1.0f64;
    let mut hi = (2.0 * alpha_r).max(2.0);
    let mut k = ellipticity_hamrock_dowson(alpha_r).clamp(1.0 + 1e-9, hi);
    while ellipticity_residual(hi, alpha_r).0 < 0.0 {
        hi *= 2.0;
    }
    for _ in 0..60 {
        let (f, _, _) = ellipticity_residual(k, alpha_r);
        if f < 0.0 {
            lo = k;
        } else {
            hi = k;
        }
        let dk = 1e-7 * k;
        let (f2, _, _) = ellipticity_residual(k + dk, alpha_r);
        let deriv = (f2 - f) / dk;
        let mut next = k - f / deriv;
        if !(next > lo && next < hi && next.is_finite()) {
            next = 0.5 * (lo + hi);
        }
        if (next - k).abs() <= 1e-15 * k {
            k = next;
            break;
        }
        k = next;
    }
    k
}

/// Result of a Hertz solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hertz {
    /// Semi-axis along rolling [m].
    pub a: f64,
    /// Semi-axis across rolling [m].
    pub b: f64,
    /// Maximum pressure [Pa].
    pub p0: f64,
    /// Ellipticity k = b/a ≥ 1.
    pub k: f64,
    /// Complete elliptic integrals at e² = 1 − 1/k².
    pub k_integral: f64,
    pub e_integral: f64,
}

/// Exact Hertz contact for normal load `q` [N], equivalent radii `rx` ≤ `ry` [m] and
/// E' [Pa] (Eq. 21). `q` must be > 0.
pub fn hertz(q: f64, rx: f64, ry: f64, e_prime: f64) -> Hertz {
    let e_star = 0.5 * e_prime;
    let alpha_r = ry / rx;
    let k = ellipticity(alpha_r.max(1.0));
    let m = 1.0 - 1.0 / (k * k);
    let (kk, ee) = elliptic_ke(m);
    // (K − E)/e² → π/4 as e → 0: use the series there to avoid 0/0.
    let ratio = if m < 1e-6 {
        PI / 4.0 * (1.0 + 3.0 * m / 8.0)
    } else {
        (kk - ee) / m
    };
    let b = (3.0 * q * ry * ratio / (PI * e_star)).cbrt();
    let a = b / k;
    let p0 = 3.0 * q / (2.0 * PI * a * b);
    Hertz {
        a,
        b,
        p0,
        k,
        k_integral: kk,
        e_integral: ee,
    }
}

/// The two Hertz curvature relations, as residuals relative to the curvatures
/// (Johnson eq. 3.36 with our axes): 1/(2R_y) = p0 a (K − E)/(E* e² b²),
/// 1/(2R_x) = p0 a (k² E − K)/(E* e² b²). Used by the tests.
pub fn curvature_residuals(h: &Hertz, rx: f64, ry: f64, e_prime: f64) -> (f64, f64) {
    let e_star = 0.5 * e_prime;
    let m = 1.0 - 1.0 / (h.k * h.k);
    if m < 1e-6 {
        // Circular: p0 = 2 E* a / (π R) with R = rx = ry.
        let want = 1.0 / (2.0 * rx);
        let got = PI * h.p0 / (4.0 * e_star * h.a);
        return ((got - want) / want, (got - want) / want);
    }
    let f = h.p0 * h.a / (e_star * m * h.b * h.b);
    let got_y = f * (h.k_integral - h.e_integral);
    let got_x = f * (h.k * h.k * h.e_integral - h.k_integral);
    let want_y = 1.0 / (2.0 * ry);
    let want_x = 1.0 / (2.0 * rx);
    ((got_x - want_x) / want_x, (got_y - want_y) / want_y)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn elliptic_integrals_known_values() {
        // K(0.5), E(0.5) (Abramowitz & Stegun table 17.1).
        let (k, e) = elliptic_ke(0.5);
        assert!((k - 1.854_074_677_301_372).abs() < 1e-14, "{k}");
        assert!((e - 1.350_643_881_047_675).abs() < 1e-14, "{e}");
        let (k0, e0) = elliptic_ke(0.0);
        assert!((k0 - PI / 2.0).abs() < 1e-15 && (e0 - PI / 2.0).abs() < 1e-15);
    }
}
