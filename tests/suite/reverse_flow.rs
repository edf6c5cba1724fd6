//! Reverse power flow through the cavity (docs/model.md, "Reverse power flow"): a negative
//! input torque means the output disk drives and the input disk is driven. The same balances
//! hold with the slips negative; the cam clamps on |T|; the efficiency is power out over power
//! in in the direction of flow. Checked here: the power balance, the statuses, and the mirror
//! at θ = 0, where the symmetric cavity run backwards is the same cavity run forwards from the
//! other side.

use tcvt::design::Design;
use tcvt::physics::{solve, CavityResult, OperatingPoint, SolverConfig, Status};

/// An aligned point at tilt `theta_deg` [deg].
fn op(theta_deg: f64, speed: f64, torque: f64) -> OperatingPoint {
    OperatingPoint::aligned(theta_deg.to_radians(), speed, torque)
}

#[test]
fn reversed_power_balance_closes_and_every_slip_runs_backwards() {
    let d = Design::default();
    let cfg = SolverConfig::default();
    let mut n = 0;
    for &th in &[-30.0, -12.0, 0.0, 12.0, 30.0] {
        for &t in &[-5.0, -40.0, -120.0] {
            for &(a, b) in &[(0.0, 0.0), (0.3, -0.2)] {
                let mut p = op(th, 350.0, t);
                p.alpha = f64::to_radians(a);
                p.beta = f64::to_radians(b);
                let r = solve(&d, &p, &cfg);
                let at = format!("θ={th} T={t} α={a} β={b}");
                assert!(
                    matches!(r.status, Status::Ok | Status::GrossSlip) || r.status.is_validity_limit(),
                    "{at}: {}",
                    r.status
                );
                if r.status != Status::Ok {
                    continue;
                }
                n += 1;
                // Power flows out of the output disk (P_out < 0) into the input disk (P_in < 0).
                assert!(
                    r.output_power < r.input_power && r.input_power < 0.0,
                    "{at}: {r:?}"
                );
                let closure = r.input_power - r.output_power - r.losses.total();
                assert!(
                    closure.abs() <= 1e-9 * r.output_power.abs(),
                    "{at}: P_in − P_out − losses = {closure:e} of {}",
                    r.output_power
                );
                assert!(
                    (r.input_torque - t).abs() <= 1e-10 * t.abs(),
                    "{at}: {}",
                    r.input_torque
                );
                assert!(
                    (r.efficiency - r.input_power / r.output_power).abs() <= 1e-15,
                    "{at}: efficiency in the direction of flow"
                );
                assert!(
                    r.efficiency > 0.5 && r.efficiency < 1.0,
                    "{at}: η = {}",
                    r.efficiency
                );
                // Each driving surface is the faster one: both slips and cr are negative, the
                // ratio above the ideal one.
                assert!(r.slip_in < 0.0 && r.slip_out < 0.0 && r.cr < 0.0, "{at}: {r:?}");
                assert!(r.ratio > r.ratio_ideal, "{at}");
                for l in [r.losses.slip, r.losses.spin, r.losses.bearing] {
                    assert!(l >= 0.0, "{at}: a loss is negative: {:?}", r.losses);
                }
            }
        }
    }
    assert!(n >= 20, "only {n} reversed points solved ok");
}

#[test]
fn reversed_status_runs_from_ok_to_gross_slip_as_the_torque_grows() {
    // The weak-cam, low-traction design of tests/suite/cavity.rs: gross slip within the torque range.
    let mut d = Design::default();
    d.cam.lead = 0.5;
    d.lubricant.tau_l0 = 1e6;
    d.lubricant.zeta = 0.005;
    let cfg = SolverConfig::default();
    let statuses: Vec<Status> = [-1.0, -10.0, -100.0]
        .iter()
        .map(|&t| solve(&d, &op(0.0, 300.0, t), &cfg).status)
        .collect();
    assert_eq!(statuses[2], Status::GrossSlip, "{statuses:?}");
    let fwd = solve(&d, &op(0.0, 300.0, 100.0), &cfg).status;
    assert_eq!(fwd, Status::GrossSlip, "forward at the same |T|");
    let r = solve(&d, &op(0.0, 300.0, -100.0), &cfg);
    assert!(r.efficiency == 0.0 && !r.cr.is_nan(), "{r:?}");
    // The weakest reversed load still carries: it is the same cam load as forward.
    assert_eq!(statuses[0], solve(&d, &op(0.0, 300.0, 1.0), &cfg).status);
}

/// The forward slip that mirrors a reversed one: the driving body's speed over the driven
/// one's is 1/(1 − s) either way, so s' = −s / (1 − s).
fn mirror_slip(s: f64) -> f64 {
    -s / (1.0 - s)
}

#[test]
fn at_zero_tilt_a_reversed_cavity_mirrors_a_forward_one() {
    // At θ = 0 (α = β = 0) the input and output contacts are mirror images, so running the
    // cavity backwards is running it forwards with the disks' roles swapped: input speed ω_S,
    // input torque −T_out, the cam clamping with the same force (the preload makes up the
    // difference of the cam torques).
    let cfg = SolverConfig::default();
    let mut worst = (0.0f64, String::new());
    for &t in &[-20.0, -60.0, -150.0] {
        for &w in &[150.0, 420.0] {
            let mut d = Design::default();
            d.cam.preload = 5000.0;
            let rev = solve(&d, &op(0.0, w, t), &cfg);
            assert_eq!(rev.status, Status::Ok, "T={t} ω={w}");
            let t_fwd = -rev.output_torque;
            let mut df = d;
            df.cam.preload =
                d.cam.preload - 2.0 * std::f64::consts::PI * (t_fwd.abs() - t.abs()) / d.cam.lead;
            assert!(df.cam.preload > 0.0);
            let fwd = solve(&df, &op(0.0, rev.output_speed, t_fwd), &cfg);
            assert_eq!(fwd.status, Status::Ok, "T={t} ω={w}");
            let checks: [(&str, f64, f64, f64); 7] = [
                ("output torque", fwd.output_torque, -rev.input_torque, t.abs()),
                ("output speed", fwd.output_speed, w, w),
                ("efficiency", fwd.efficiency, rev.efficiency, 1.0),
                ("slip_in", fwd.slip_in, mirror_slip(rev.slip_out), 1.0),
                ("slip_out", fwd.slip_out, mirror_slip(rev.slip_in), 1.0),
                (
                    "losses",
                    fwd.losses.total(),
                    rev.losses.total(),
                    rev.output_power.abs(),
                ),
                (
                    "roller speed",
                    fwd.roller_speed,
                    rev.roller_speed,
                    rev.roller_speed,
                ),
            ];
            for (what, a, b, scale) in checks {
                let e = (a - b).abs() / scale;
                if e > worst.0 {
                    worst = (e, format!("{what} at T={t} ω={w}: forward {a} vs reversed {b}"));
                }
            }
        }
    }
    // The pole moves to the mirrored side of the ellipse and the rule follows it, so the two
    // agree to the solver's termination (measured 8.4e-13 of the scale), not merely to the
    // traction rule's own error.
    assert!(worst.0 <= 1e-9, "worst {:e}: {}", worst.0, worst.1);
    eprintln!("mirror: worst {:e}: {}", worst.0, worst.1);
}

#[test]
fn a_tiny_reversed_torque_is_neither_nan_nor_silently_forward() {
    let r: CavityResult = solve(
        &Design::default(),
        &op(10.0, 300.0, -1e-9),
        &SolverConfig::default(),
    );
    assert!(!r.efficiency.is_nan() && !r.cr.is_nan());
    if r.status == Status::Ok {
        assert!(r.input_torque < 0.0 && r.output_torque < 0.0);
    }
}
