//! Cavity steady state: power balance, statuses, and properties over the admissible space.

use proptest::prelude::*;
use tcvt::design::Design;
use tcvt::physics::{solve, OperatingPoint, SolverConfig, Status};

fn op(theta_deg: f64, speed: f64, torque: f64) -> OperatingPoint {
    OperatingPoint {
        theta: theta_deg.to_radians(),
        input_speed: speed,
        input_torque: torque,
        ..Default::default()
    }
}

#[test]
fn power_balance_closes_to_round_off() {
    let d = Design::default();
    let cfg = SolverConfig::default();
    let mut n = 0;
    for &th in &[-33.0, -20.0, -5.0, 0.0, 12.0, 25.0, 33.0] {
        for &t in &[5.0, 40.0, 120.0, 250.0] {
            for &(a, b) in &[(0.0, 0.0), (0.3, -0.2), (-0.5, 0.4)] {
                let mut p = op(th, 350.0, t);
                p.alpha = f64::to_radians(a);
                p.beta = f64::to_radians(b);
                let r = solve(&d, &p, &cfg);
                if r.status != Status::Ok {
                    continue;
                }
                n += 1;
                let closure = r.input_power - r.output_power - r.losses.total();
                assert!(
                    closure.abs() <= 1e-9 * r.input_power,
                    "θ={th} T={t} α={a} β={b}: P_in − P_out − losses = {closure:e} of {}",
                    r.input_power
                );
                // The solved input torque is the requested one.
                assert!((r.input_torque - t).abs() <= 1e-10 * t);
            }
        }
    }
    assert!(n > 60, "only {n} points solved ok");
}

#[test]
fn zero_torque_without_preload_is_no_load() {
    let r = solve(&Design::default(), &op(0.0, 300.0, 0.0), &SolverConfig::default());
    assert_eq!(r.status, Status::NoLoad);
    assert!(r.efficiency == 0.0 && r.ratio_ideal == 1.0);
}

#[test]
fn torque_past_capacity_is_gross_slip_not_nan() {
    // Weak cam (long lead) and a fluid with little traction: the cam load cannot carry it.
    let mut d = Design::default();
    d.cam.lead = 0.5;
    d.lubricant.tau_l0 = 1e6;
    d.lubricant.zeta = 0.005;
    let r = solve(&d, &op(0.0, 300.0, 100.0), &SolverConfig::default());
    assert_eq!(r.status, Status::GrossSlip);
    assert!(!r.efficiency.is_nan() && !r.ratio.is_nan());
}

#[test]
fn infeasible_geometry_is_a_status() {
    let cfg = SolverConfig::default();
    let r = solve(&Design::default(), &op(40.0, 300.0, 50.0), &cfg);
    assert_eq!(r.status, Status::InfeasibleGeometry);
    let mut d = Design::default();
    d.geometry.roller_profile_radius = 0.041;
    assert_eq!(
        solve(&d, &op(0.0, 300.0, 50.0), &cfg).status,
        Status::InfeasibleGeometry
    );
    let mut d = Design::default();
    d.geometry.half_cone_angle_deg = 20.0;
    d.geometry.theta_limit_deg = 60.0;
    // θ + γ − 90° beyond … the rim crosses the wrong disk.
    assert_eq!(
        solve(&d, &op(-50.0, 300.0, 50.0), &cfg).status,
        Status::InfeasibleGeometry
    );
}

#[test]
fn preload_carries_small_torque_with_less_slip() {
    let cfg = SolverConfig::default();
    let base = Design::default();
    let mut pre = base;
    pre.cam.preload = 20e3;
    let a = solve(&base, &op(20.0, 300.0, 10.0), &cfg);
    let b = solve(&pre, &op(20.0, 300.0, 10.0), &cfg);
    assert_eq!((a.status, b.status), (Status::Ok, Status::Ok));
    assert!(b.input.normal_load > 2.0 * a.input.normal_load);
}

#[test]
fn paper_roller_radius_option_changes_the_contact() {
    let cfg = SolverConfig::default();
    let exact = Design::default();
    let mut paper = exact;
    paper.geometry.roller_rolling_radius = tcvt::design::RollerRollingRadius::Paper;
    let a = solve(&exact, &op(10.0, 300.0, 80.0), &cfg);
    let b = solve(&paper, &op(10.0, 300.0, 80.0), &cfg);
    // r_R < R: the paper's reading curves the roller more along rolling → smaller a.
    assert!(b.input.a < a.input.a, "{} vs {}", b.input.a, a.input.a);
}

/// A design drawn from the admissible space (every field within design::RANGES).
fn arb_design() -> impl Strategy<Value = Design> {
    (
        (0.02f64..0.08, 1.3f64..2.2, 45.0f64..75.0, 0.6f64..0.95),
        (100e9f64..300e9, 0.25f64..0.35),
        (1e-3f64..2e-2, 0.7f64..1.0, 5e6f64..4e7, 0.03f64..0.1),
        (0.01f64..0.03, 0.0f64..5e3),
        (1u32..=3, 1u32..=2),
    )
        .prop_map(
            |((r, y0k, gamma, rak), (e, nu), (eta0, z1, tl0, zeta), (lead, pre), (nrc, nc))| {
                let mut d = Design::default();
                d.geometry.cavity_radius = r;
                d.geometry.torus_radius = y0k * r;
                d.geometry.half_cone_angle_deg = gamma;
                d.geometry.roller_profile_radius = rak * r;
                d.material.disk_youngs_modulus = e;
                d.material.roller_youngs_modulus = e;
                d.material.disk_poisson = nu;
                d.material.roller_poisson = nu;
                d.lubricant.eta0 = eta0;
                d.lubricant.z1 = z1;
                d.lubricant.tau_l0 = tl0;
                d.lubricant.zeta = zeta;
                d.cam.lead = lead;
                d.cam.preload = pre;
                d.rollers_per_cavity = nrc;
                d.cavities = nc;
                d
            },
        )
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 96, ..ProptestConfig::default() })]

    #[test]
    fn results_are_physical_over_the_admissible_space(
        d in arb_design(),
        theta_frac in -1.0f64..1.0,
        alpha in -0.5f64..0.5,
        beta in -0.5f64..0.5,
        speed in 20.0f64..700.0,
        torque in 0.0f64..400.0,
    ) {
        d.validate("proptest").unwrap();
        let p = OperatingPoint {
            theta: theta_frac * d.theta_limit(),
            alpha: alpha.to_radians(),
            beta: beta.to_radians(),
            input_speed: speed,
            input_torque: torque,
        };
        let r = solve(&d, &p, &SolverConfig::default());
        for (name, v) in [
            ("ratio", r.ratio), ("ratio_ideal", r.ratio_ideal), ("efficiency", r.efficiency),
            ("cr", r.cr), ("slip_in", r.slip_in), ("slip_out", r.slip_out),
            ("output_torque", r.output_torque), ("p0", r.input.p0), ("film", r.input.film_thickness),
        ] {
            prop_assert!(v.is_finite(), "{} = {} ({:?})", name, v, r.status);
        }
        if r.status == Status::Ok {
            prop_assert!(r.efficiency > 0.0 && r.efficiency <= 1.0, "efficiency {}", r.efficiency);
            prop_assert!(r.ratio < r.ratio_ideal, "driving: ratio {} < ideal {}", r.ratio, r.ratio_ideal);
            prop_assert!(r.cr > 0.0 && r.cr < 1.0);
            let closure = r.input_power - r.output_power - r.losses.total();
            prop_assert!(closure.abs() <= 1e-8 * r.input_power, "closure {:e}", closure);
        }
    }
}
