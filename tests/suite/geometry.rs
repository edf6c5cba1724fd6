//! Cavity geometry (Eqs. 1-13 as corrected in docs/model.md).

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use tcvt::design::Design;
use tcvt::physics::geometry::{cavity_geometry, Attitude, CavityGeometry, V3};

fn geo(theta_deg: f64, alpha_deg: f64, beta_deg: f64) -> CavityGeometry {
    cavity_geometry(
        &Design::default(),
        Attitude {
            theta: theta_deg.to_radians(),
            alpha: alpha_deg.to_radians(),
            beta: beta_deg.to_radians(),
        },
    )
    .expect("feasible")
}

#[test]
fn aligned_roller_reduces_to_cosine_form() {
    let d = Design::default();
    let (r, y0, gamma) = (d.geometry.cavity_radius, d.geometry.torus_radius, d.gamma());
    // h = R cos γ = 20 mm for Table 3, r_R = R sin γ.
    let g0 = geo(0.0, 0.0, 0.0);
    assert!((g0.h - 0.020).abs() < 1e-15);
    assert!((g0.r_r - r * gamma.sin()).abs() < 1e-15);
    for k in -30..=30 {
        let th = (k as f64).to_radians();
        let g = geo(k as f64, 0.0, 0.0);
        let ye = y0 - r * (th - gamma).cos();
        let ys = y0 - r * (th + gamma).cos();
        assert!(
            (g.input.height() - ye).abs() < 1e-15,
            "θ={k}: {} vs {ye}",
            g.input.height()
        );
        assert!((g.output.height() - ys).abs() < 1e-15, "θ={k}");
        assert!(
            g.input.phi.abs() < 1e-15 && g.output.phi.abs() < 1e-15,
            "Φ = 0 at α=β=0"
        );
        if k > 0 {
            assert!(g.input.height() < g.output.height(), "θ > 0 is reduction");
        }
    }
}

#[test]
fn table2_ratio_limits_at_33_52_degrees() {
    let lo = geo(33.52, 0.0, 0.0).ratio_ideal();
    let hi = geo(-33.52, 0.0, 0.0).ratio_ideal();
    assert!((lo - 0.4328).abs() < 1e-3, "RT_min = {lo}");
    assert!((hi - 2.3103).abs() < 1e-3, "RT_max = {hi}");
}

#[test]
fn ratio_is_reciprocal_under_tilt_reversal() {
    for k in 0..=33 {
        let t = k as f64;
        let p = geo(t, 0.0, 0.0).ratio_ideal() * geo(-t, 0.0, 0.0).ratio_ideal();
        assert!((p - 1.0).abs() < 1e-14, "θ = {t}: RT(θ)RT(−θ) = {p}");
    }
}

fn assert_frame(x: V3, y: V3, z: V3, what: &str) {
    for (n, v) in [("x", x), ("y", y), ("z", z)] {
        assert!((v.norm() - 1.0).abs() < 1e-13, "{what}: |{n}| = {}", v.norm());
    }
    assert!(
        x.dot(&y).abs() < 1e-13 && y.dot(&z).abs() < 1e-13 && z.dot(&x).abs() < 1e-13,
        "{what}: not orthogonal"
    );
    assert!((x.cross(&y) - z).norm() < 1e-13, "{what}: not right-handed");
}

fn random_attitude(rng: &mut ChaCha8Rng) -> Attitude {
    Attitude {
        theta: rng.random_range(-33.0f64..33.0).to_radians(),
        alpha: rng.random_range(-2.0f64..2.0).to_radians(),
        beta: rng.random_range(-2.0f64..2.0).to_radians(),
    }
}

#[test]
fn contact_frames_are_orthonormal_right_handed_and_point_to_c() {
    let d = Design::default();
    let c = V3::new(0.0, d.geometry.torus_radius, 0.0);
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    for _ in 0..500 {
        let g = cavity_geometry(&d, random_attitude(&mut rng)).unwrap();
        for cg in [&g.input, &g.output] {
            assert_frame(cg.x, cg.y, cg.z, "contact frame");
            let to_c = (c - cg.point).normalize();
            assert!((cg.z - to_c).norm() < 1e-13, "normal points to c");
        }
    }
}

/// Rotate `p` about the axis through `o` along unit `k` by `angle` (Rodrigues).
fn rotate(p: V3, o: V3, k: V3, angle: f64) -> V3 {
    let v = p - o;
    let (s, c) = angle.sin_cos();
    o + v * c + k.cross(&v) * s + k * (k.dot(&v) * (1.0 - c))
}

#[test]
fn brute_force_contact_points_and_surface_velocities() {
    let d = Design::default();
    let r = d.geometry.cavity_radius;
    let c = V3::new(0.0, d.geometry.torus_radius, 0.0);
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    for _ in 0..200 {
        let att = random_attitude(&mut rng);
        let g = cavity_geometry(&d, att).unwrap();
        // Roller axis by composing the three rotations of Eq. 10 on ŷ, independently.
        let ey = V3::new(0.0, 1.0, 0.0);
        let n = rotate(
            rotate(
                rotate(ey, V3::zeros(), V3::x(), att.beta),
                V3::zeros(),
                V3::z(),
                att.theta,
            ),
            V3::zeros(),
            V3::y(),
            att.alpha,
        );
        assert!((n - g.n).norm() < 1e-13);
        // The rim: centre c − h n, radius r_R, in the plane ⊥ n. Find its crossings of the
        // meridian plane Z = 0 by bisection on the rim angle.
        let e1 = n.cross(&V3::z()).normalize();
        let e2 = n.cross(&e1);
        let centre = c - n * g.h;
        let rim = |t: f64| centre + (e1 * t.cos() + e2 * t.sin()) * g.r_r;
        let mut crossings = Vec::new();
        let steps = 720;
        for i in 0..steps {
            let (mut a, mut b) = (
                i as f64 / steps as f64 * std::f64::consts::TAU,
                (i + 1) as f64 / steps as f64 * std::f64::consts::TAU,
            );
            if rim(a).z.signum() == rim(b).z.signum() {
                continue;
            }
            for _ in 0..200 {
                let m = 0.5 * (a + b);
                if rim(m).z.signum() == rim(a).z.signum() {
                    a = m;
                } else {
                    b = m;
                }
            }
            crossings.push(rim(0.5 * (a + b)));
        }
        assert_eq!(crossings.len(), 2, "the rim crosses the meridian plane twice");
        for p in &crossings {
            assert!(((p - c).norm() - r).abs() < 1e-12);
        }
        let pe = crossings.iter().find(|p| p.x < 0.0).unwrap();
        let ps = crossings.iter().find(|p| p.x > 0.0).unwrap();
        assert!((pe - g.input.point).norm() < 1e-11, "{pe} vs {}", g.input.point);
        assert!((ps - g.output.point).norm() < 1e-11, "{ps} vs {}", g.output.point);
        // Surface velocities by finite rotation of the material point.
        let eps = 1e-7;
        for cg in [&g.input, &g.output] {
            let v_roller = (rotate(cg.point, c, n, eps) - rotate(cg.point, c, n, -eps)) / (2.0 * eps);
            assert!((v_roller - cg.roller_dir * g.r_r).norm() < 1e-9);
            assert!(
                v_roller.dot(&cg.z).abs() < 1e-9,
                "roller velocity in the tangent plane"
            );
            let v_disk = (rotate(cg.point, V3::zeros(), V3::x(), eps)
                - rotate(cg.point, V3::zeros(), V3::x(), -eps))
                / (2.0 * eps);
            // Input disk turns +X, output −X; x is each disk's velocity direction.
            let sign = if cg.point.x < 0.0 { 1.0 } else { -1.0 };
            assert!((v_disk * sign - cg.x * cg.height()).norm() < 1e-9);
            // Φ is the angle from the disk's to the roller's rolling direction about z.
            let (s, co) = cg.phi.sin_cos();
            assert!((cg.roller_dir - (cg.x * co + cg.y * s)).norm() < 1e-12);
        }
    }
}

#[test]
fn infeasible_geometry_is_reported() {
    let d = Design::default();
    let past = Attitude {
        theta: 40f64.to_radians(),
        ..Default::default()
    };
    assert!(cavity_geometry(&d, past).is_err());
    let mut flat = Design::default();
    flat.geometry.roller_profile_radius = flat.geometry.cavity_radius;
    assert!(cavity_geometry(&flat, Attitude::default()).is_err());
}
