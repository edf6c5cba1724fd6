//! The full-load launch and a CSV drive cycle, and the step-halving convergence of the
//! paper launch (case b, the one with the sharpest events).

use tcvt::batch::Solver;
use tcvt::vehicle::launch::{step_halving, LaunchCase};
use tcvt::vehicle::{Placement, Profile};

#[test]
fn full_load_launch_reports_time_to_100() {
    let c = LaunchCase {
        profile: Profile::full_load(),
        dt: 0.1,
        ..LaunchCase::paper(Placement::P4Wheels)
    };
    let (o, h) = step_halving(&Solver::cpu(), &[c]).unwrap();
    let s = &o[0].summary;
    eprintln!("full load: {s:#?}\nhalving: {:#?}", h[0]);
    let t = s.time_to_100_kmh_s.expect("reaches 100 km/h");
    assert!(t > 4.0 && t < 25.0, "time to 100 km/h {t} s");
    let dt_change = h[0]
        .metrics
        .iter()
        .find(|m| m.0 == "time_to_100_kmh_s")
        .unwrap()
        .3;
    assert!(dt_change < 0.02, "time to 100 changes by {dt_change} on halving");
}

#[test]
fn csv_cycle_runs() {
    let p = Profile::from_csv_str("time_s,speed_kmh\n0,0\n8,30\n12,30\n16,0\n", "t.csv").unwrap();
    let c = LaunchCase {
        profile: p,
        dt: 0.2,
        ..LaunchCase::paper(Placement::P3Driveshaft)
    };
    let o = tcvt::vehicle::run_launches(&Solver::cpu(), &[c]).unwrap();
    let s = &o[0].summary;
    eprintln!("csv: {s:#?}");
    assert!((s.final_speed_kmh).abs() < 1e-9);
    // Braking at the end: the brakes take the negative demand (Eq. 25).
    assert!(o[0].series.steps.iter().any(|r| r.brake_torque > 0.0));
    assert!(s.energy_residual_j.abs() < 1e-6 * (s.engine_energy_j.abs() + s.motor_energy_j.abs()));
}

#[test]
fn paper_launch_is_step_converged() {
    let c = LaunchCase {
        dt: 0.1,
        ..LaunchCase::paper(Placement::P4Wheels)
    };
    let (_, h) = step_halving(&Solver::cpu(), &[c]).unwrap();
    eprintln!("halving: {:#?}", h[0]);
    for (name, a, b, rel) in &h[0].metrics {
        let tol = if name.starts_with("cr_") { 0.05 } else { 0.01 };
        assert!(*rel < tol, "{name}: {a} at dt, {b} at dt/2 ({rel})");
    }
}

/// A motor upstream of the cavity (p1 on the crank, p2 on the CVT input) sends its torque
/// through the cam, so the cavity never starves: no gross slip, and the books still close.
#[test]
fn upstream_placements_keep_the_cam_loaded() {
    let cases: Vec<LaunchCase> = [Placement::P1Engine, Placement::P2CvtInput]
        .into_iter()
        .map(|p| LaunchCase {
            dt: 0.25,
            ..LaunchCase::paper(p)
        })
        .collect();
    let o = tcvt::vehicle::run_launches(&Solver::cpu(), &cases).unwrap();
    for x in &o {
        let s = &x.summary;
        eprintln!("{}: {s:#?}", s.placement);
        assert_eq!(s.gross_slip_steps, 0, "{}", s.placement);
        assert!(s.motor_energy_j > 0.0);
        // The motor stops when its shaft passes 900 rpm.
        let last_on = x.series.steps.iter().rfind(|r| r.motor_torque > 0.0).unwrap();
        assert!(last_on.motor_speed <= 900.0 * std::f64::consts::PI / 30.0 * (1.0 + 1e-12));
        assert!(s.energy_residual_j.abs() <= 1e-9 * (s.engine_energy_j + s.motor_energy_j));
    }
}
