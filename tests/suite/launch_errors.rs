//! Bad input gives a clear error or a status, never a panic.

use tcvt::batch::Solver;
use tcvt::vehicle::launch::{run_launches, LaunchCase, StepStatus};
use tcvt::vehicle::{Placement, Profile, VehicleError};

#[test]
fn unknown_placement_names_the_allowed_ones() {
    let e = "p9_roof".parse::<Placement>().unwrap_err();
    assert!(
        e.contains("p9_roof") && e.contains("p3_driveshaft") && e.contains("none"),
        "{e}"
    );
}

#[test]
fn motor_whose_shaft_never_turns_slowly_enough_is_an_error() {
    let mut c = LaunchCase::paper(Placement::P1Engine);
    c.vehicle.engine.idle_speed_rpm = 1000.0; // the crank never turns below 1000 rpm
    c.vehicle.motor.max_speed_rpm = 900.0;
    let e = run_launches(&Solver::cpu(), &[c]).unwrap_err();
    assert!(matches!(e, VehicleError::MotorNeverRuns { .. }), "{e}");
    let msg = e.to_string();
    assert!(
        msg.contains("p1_engine") && msg.contains("900") && msg.contains("1000"),
        "{msg}"
    );
}

#[test]
fn bad_step_is_an_error() {
    let c = LaunchCase {
        dt: -1.0,
        ..LaunchCase::paper(Placement::None)
    };
    let e = run_launches(&Solver::cpu(), &[c]).unwrap_err().to_string();
    assert!(e.contains("dt") && e.contains("-1"), "{e}");
}

#[test]
fn profile_too_hard_for_the_engine_is_a_status() {
    // 0 → 100 km/h in 3 s: far beyond the default 80 kW engine.
    let c = LaunchCase {
        profile: Profile::ConstantAcceleration {
            final_speed: 27.8,
            duration: 3.0,
        },
        dt: 0.25,
        ..LaunchCase::paper(Placement::None)
    };
    let o = run_launches(&Solver::cpu(), &[c]).expect("runs, reporting the overload");
    let s = &o[0].summary;
    assert!(!s.feasible);
    assert!(s.engine_overload_steps > 0, "{s:?}");
    assert!(o[0]
        .series
        .steps
        .iter()
        .any(|r| r.step_status == StepStatus::EngineOverload));
}

#[test]
fn csv_profile_errors_name_file_and_line() {
    let e = Profile::from_csv_str("time_s,speed_kmh\n0,0\n5,-3\n", "cycle.csv")
        .unwrap_err()
        .to_string();
    assert!(e.contains("cycle.csv") && e.contains("-0.83"), "{e}");
}
