//! The paper's section 4 on the CPU backend: cases a (no motor), b (p4_wheels), c
//! (p3_driveshaft) and b with a cam preload, run once as one lockstep batch and shared by the
//! tests below. Tolerances are those of docs/model.md, "Numbers we reproduce".

use std::sync::OnceLock;
use tcvt::batch::Solver;
use tcvt::physics::Status;
use tcvt::vehicle::launch::{run_launches, LaunchCase, LaunchOutcome};
use tcvt::vehicle::Placement;

/// Step used by these tests [s] (the step-halving test checks it is converged enough).
const DT: f64 = 0.1;
/// The preload of the preload test [N].
const PRELOAD: f64 = 2000.0;

fn outcomes() -> &'static [LaunchOutcome] {
    static CELL: OnceLock<Vec<LaunchOutcome>> = OnceLock::new();
    CELL.get_or_init(|| {
        let mut cases: Vec<LaunchCase> = [Placement::None, Placement::P4Wheels, Placement::P3Driveshaft]
            .into_iter()
            .map(|p| LaunchCase {
                dt: DT,
                ..LaunchCase::paper(p)
            })
            .collect();
        let mut pre = cases[1].clone();
        pre.design.cam.preload = PRELOAD;
        cases.push(pre);
        let mut pre_c = cases[2].clone();
        pre_c.design.cam.preload = PRELOAD;
        cases.push(pre_c);
        run_launches(&Solver::cpu(), &cases).expect("the paper's launches run")
    })
}

fn rel(got: f64, want: f64) -> f64 {
    (got - want).abs() / want.abs()
}

/// Case b. The paper's chain always has the cavity carrying the driveline's own torque (clutch
/// drag, driveshaft inertia) from the engine. The cavity carries it, through the overdrive at
/// a massive slip without preload and at a small one with a preload, so the paper's 318 rpm /
/// 35 km/h come out either way. Both are checked, and reported.
#[test]
fn case_b_motor_on_the_wheel_shaft() {
    let plain = &outcomes()[1].summary;
    let pre = &outcomes()[3].summary;
    eprintln!("case b: {plain:#?}\ncase b with {PRELOAD} N preload: {pre:#?}");
    let rpm = pre
        .motor_alone_until_rpm
        .expect("the motor carries the car alone at first");
    let kmh = pre.motor_alone_until_kmh.unwrap();
    assert!(rel(rpm, 318.0) < 0.02, "motor alone until {rpm} rpm (paper 318)");
    assert!(rel(kmh, 35.0) < 0.02, "motor alone until {kmh} km/h (paper 35)");
    let rpm_plain = plain.motor_alone_until_rpm.unwrap();
    let kmh_plain = plain.motor_alone_until_kmh.unwrap();
    assert!(
        rel(rpm_plain, 318.0) < 0.02,
        "without preload: {rpm_plain} rpm (paper 318)"
    );
    assert!(
        rel(kmh_plain, 35.0) < 0.02,
        "without preload: {kmh_plain} km/h (paper 35)"
    );
    for s in [plain, pre] {
        assert!(
            rel(s.motor_energy_j, 292.6e3) < 0.02,
            "motor energy {} J (paper 292.6 kJ)",
            s.motor_energy_j
        );
        let active = s.motor_active_until_kmh.unwrap();
        assert!(
            rel(active, 98.4) < 0.01,
            "motor active until {active} km/h (900 rpm at the wheels)"
        );
    }
}

#[test]
fn case_c_motor_on_the_driveshaft() {
    let s = &outcomes()[2].summary;
    eprintln!("case c: {s:#?}");
    let active = s.motor_active_until_kmh.unwrap();
    assert!(
        rel(active, 20.3) < 0.01,
        "motor stops at {active} km/h (paper 20.3)"
    );
    let rpm = s.motor_alone_until_rpm.unwrap();
    assert!(
        rel(rpm, 900.0) < 0.01,
        "motor alone until {rpm} rpm (paper: to 900 rpm)"
    );
    assert!(
        rel(s.motor_energy_j, 22.4e3) < 0.03,
        "motor energy {} J (paper 22.4 kJ)",
        s.motor_energy_j
    );
}

#[test]
fn case_a_is_feasible_and_reports_its_slip() {
    let s = &outcomes()[0].summary;
    eprintln!("case a: {s:#?}");
    assert!(s.feasible, "the default engine covers the paper's launch");
    assert_eq!(s.motor_energy_j, 0.0);
    assert!(s.time_to_100_kmh_s.is_some());
    let (lo, hi) = (s.cr_min.unwrap(), s.cr_max.unwrap());
    assert!(lo > 0.0 && hi < 0.2, "case a cr {lo}..{hi}");
}

/// While the motor carries the car alone, the cavity sees only the clutch drag (Eq. 36) on its
/// cam: its slip is massive (or it cannot carry even that: gross slip). Once the engine
/// carries a real share, the slip falls to about a percent.
#[test]
fn mass_slip_while_the_motor_carries_the_car() {
    for (k, name) in [(1, "b"), (2, "c")] {
        let o = &outcomes()[k];
        let until = o.summary.motor_alone_until_kmh.unwrap() / 3.6;
        // Well inside the motor-alone phase (near its end the engine already carries a share).
        let alone: Vec<_> = o
            .series
            .steps
            .iter()
            .filter(|r| r.motor_alone && r.speed > 0.5 && r.speed < 0.9 * until)
            .collect();
        assert!(!alone.is_empty());
        for r in &alone {
            assert!(
                r.cavity_status == Status::GrossSlip || r.cr > 0.1,
                "case {name} at {:.2} m/s: cr {} status {}",
                r.speed,
                r.cr,
                r.cavity_status
            );
        }
        // Well after the motor stops carrying the car alone and the engine's share has grown.
        let late: Vec<_> = o
            .series
            .steps
            .iter()
            .filter(|r| r.speed > until.max(10.0) + 5.0)
            .collect();
        assert!(!late.is_empty());
        let worst = late.iter().map(|r| r.cr).fold(0.0, f64::max);
        eprintln!("case {name}: cr after the motor-alone phase ≤ {worst}");
        assert!(late.iter().all(|r| r.cavity_status == Status::Ok), "case {name}");
        assert!(worst < 0.05, "case {name}: cr {worst} late in the launch");
    }
}

#[test]
fn preload_removes_most_of_the_mass_slip() {
    for (plain, pre) in [(1, 3), (2, 4)] {
        let (a, b) = (&outcomes()[plain], &outcomes()[pre]);
        let bad = |o: &LaunchOutcome| {
            o.series
                .steps
                .iter()
                .filter(|r| r.motor_alone && r.speed > 0.5)
                .filter(|r| {
                    // Heavy slip: gross slip, or a solved cavity (ok, or no_load: preload losses
                    // larger than the tiny input) slipping more than 10 %.
                    r.cavity_status == Status::GrossSlip
                        || (matches!(r.cavity_status, Status::Ok | Status::NoLoad) && r.cr > 0.1)
                })
                .count()
        };
        let n_alone = a
            .series
            .steps
            .iter()
            .filter(|r| r.motor_alone && r.speed > 0.5)
            .count();
        eprintln!(
            "placement {}: heavy-slip steps while the motor is alone: {} of {n_alone} without preload, {} with {PRELOAD} N; cr with preload {:?}",
            a.summary.placement,
            bad(a),
            bad(b),
            b.summary.cr_motor_alone
        );
        assert!(
            bad(b) * 5 <= bad(a),
            "preload leaves {} of {} heavy-slip steps",
            bad(b),
            bad(a)
        );
    }
}

/// Work at the wheels = engine + motor − every loss − inertia energy, per step to round-off,
/// and no loss is negative.
#[test]
fn energy_bookkeeping_closes() {
    for o in outcomes() {
        for r in &o.series.steps {
            let scale = r.power_scale().max(1.0);
            assert!(
                r.power_residual().abs() <= 1e-9 * scale,
                "{} t = {}: residual {} W of {scale} W",
                o.summary.placement,
                r.time,
                r.power_residual()
            );
            for (name, l) in [
                ("input reduction", r.loss_input_reduction),
                ("cvt", r.loss_cvt),
                ("output reduction", r.loss_output_reduction),
                ("clutch", r.loss_clutch),
                ("driveshaft", r.loss_driveshaft),
                ("differential", r.loss_differential),
                ("brake", r.loss_brake),
            ] {
                assert!(l >= -1e-9 * scale, "{name} loss {l} W at t = {}", r.time);
            }
        }
        let s = &o.summary;
        let total = s.engine_energy_j.abs() + s.motor_energy_j.abs();
        assert!(s.energy_residual_j.abs() <= 1e-9 * total, "{s:?}");
    }
}
