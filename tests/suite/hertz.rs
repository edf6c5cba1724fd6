//! Exact Hertz contact against its own curvature relations and the Hamrock-Dowson fits.

use std::f64::consts::PI;
use tcvt::physics::contact::{curvature_residuals, ellipticity_hamrock_dowson, equivalent_modulus, hertz};

#[test]
fn satisfies_hertz_curvature_relations_to_1e10() {
    let e_prime = equivalent_modulus(210e9, 0.3, 210e9, 0.3);
    let mut worst = 0.0f64;
    for i in 0..=190 {
        let alpha_r = 1.0 + i as f64 * 0.1; // R_y/R_x from 1 to 20
        let rx = 0.025;
        let ry = alpha_r * rx;
        for &q in &[100.0, 5e3, 4e4] {
            let h = hertz(q, rx, ry, e_prime);
            let (ex, ey) = curvature_residuals(&h, rx, ry, e_prime);
            worst = worst.max(ex.abs()).max(ey.abs());
            // Load: Q = (2/3) π a b p0.
            let q_back = 2.0 / 3.0 * PI * h.a * h.b * h.p0;
            assert!((q_back - q).abs() < 1e-12 * q);
            assert!(h.k >= 1.0 && h.b >= h.a);
        }
    }
    assert!(worst < 1e-10, "worst curvature residual {worst:e}");
}

#[test]
fn agrees_with_hamrock_dowson_1981_within_1_percent_above_4() {
    let e_prime = equivalent_modulus(210e9, 0.3, 210e9, 0.3);
    for i in 0..=32 {
        let alpha_r = 4.0 + i as f64 * 0.5; // 4 … 20
        let rx = 0.025;
        let ry = alpha_r * rx;
        let q = 8e3;
        let h = hertz(q, rx, ry, e_prime);
        // Hamrock & Dowson 1981: k = 1.0339 α^0.636, E ≈ 1.0003 + 0.5968/α,
        // D_y = 2 (6 k² E W R / (π E'))^(1/3), D_x = 2 (6 E W R / (π k E'))^(1/3),
        // with 1/R = 1/R_x + 1/R_y.
        let k = ellipticity_hamrock_dowson(alpha_r);
        let e = 1.0003 + 0.5968 / alpha_r;
        let rr = 1.0 / (1.0 / rx + 1.0 / ry);
        let b = (6.0 * k * k * e * q * rr / (PI * e_prime)).cbrt();
        let a = (6.0 * e * q * rr / (PI * k * e_prime)).cbrt();
        for (name, got, fit) in [
            ("k", h.k, k),
            ("a", h.a, a),
            ("b", h.b, b),
            ("E", h.e_integral, e),
        ] {
            assert!(
                ((got - fit) / fit).abs() < 0.01,
                "α_r = {alpha_r}: {name} exact {got} vs fit {fit}"
            );
        }
    }
}
