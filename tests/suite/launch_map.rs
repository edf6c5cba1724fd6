//! The cavity map as the vehicle's cavity model, and trace following: the paper's three
//! launches on the map agree with the exact model (CPU) within the tolerances, an
//! underpowered vehicle completes its launch behind the trace and is not `ok`, a vehicle that
//! meets its trace has zero miss, and the books close with a trace miss.

use std::sync::OnceLock;
use tcvt::batch::{Job, Solver};
use tcvt::physics::{OperatingPoint, Status};
use tcvt::vehicle::cavity_map::{CavityMap, MapRequest};
use tcvt::vehicle::launch::{
    run_launches, CavityModel, LaunchCase, LaunchOutcome, LaunchStatus, LaunchSummary, StepStatus,
    TRACE_MISS_DIST_TOL, TRACE_MISS_SPEED_TOL_MPS,
};
use tcvt::vehicle::{Placement, Profile};

const DT: f64 = 0.1;
const PLACEMENTS: [Placement; 3] = [Placement::None, Placement::P4Wheels, Placement::P3Driveshaft];

/// The paper's three cases on the exact model, then on the map, in one batch.
fn paper() -> &'static [LaunchOutcome] {
    static CELL: OnceLock<Vec<LaunchOutcome>> = OnceLock::new();
    CELL.get_or_init(|| {
        let mut cases: Vec<LaunchCase> = Vec::new();
        for cavity in [CavityModel::Exact, CavityModel::Map] {
            cases.extend(PLACEMENTS.into_iter().map(|p| LaunchCase {
                dt: DT,
                cavity,
                ..LaunchCase::paper(p)
            }));
        }
        run_launches(&Solver::cpu(), &cases).expect("the paper's launches run")
    })
}

fn rel(a: f64, b: f64) -> f64 {
    if a == b {
        0.0
    } else {
        (a - b).abs() / a.abs().max(b.abs())
    }
}

/// The cr range of a summary. (The split at the end of the motor-alone phase is not compared:
/// its last steps, with the motor at its limit, flip between alone and not on round-off.)
fn cr_figures(s: &LaunchSummary) -> [(&'static str, Option<f64>); 2] {
    [("cr_min", s.cr_min), ("cr_max", s.cr_max)]
}

/// Map against exact on one launch within the tolerances: energies 0.2 %, fuel
/// 0.5 %, motor-alone and motor-active speeds 0.2 km/h, cr 3 % relative below 10 % (the
/// summary's range and every step both models solve `ok`, at least `min_compared` of them),
/// the same number of steps and the same launch status. `cr_rel_from`: the lightest cr held
/// to 3 % relative; below it cr is held to 3 % of `cr_rel_from` absolute (the split of the
/// docs' default-sweep table, 0.5 %: there the map's own cr error at a few 1e-4 reaches 3 %
/// relative, docs/model.md "Cavity map"; 0 holds every step relative).
fn assert_map_matches_exact(
    name: &str,
    eo: &LaunchOutcome,
    mo: &LaunchOutcome,
    min_compared: usize,
    cr_rel_from: f64,
) {
    let (e, m) = (&eo.summary, &mo.summary);
    eprintln!("{name}: exact {e:#?}\nmap {m:#?}");
    assert_eq!(e.cavity_model, CavityModel::Exact);
    assert_eq!(m.cavity_model, CavityModel::Map);
    assert_eq!(m.cavity_solves, 0, "{name}: a map launch makes no solver call");
    assert!(m.map_solves > 0);
    for (what, x, y, tol) in [
        ("motor energy", e.motor_energy_j, m.motor_energy_j, 2e-3),
        ("engine energy", e.engine_energy_j, m.engine_energy_j, 2e-3),
        ("loss energy", e.loss_energy_j, m.loss_energy_j, 2e-3),
        ("fuel", e.fuel_g, m.fuel_g, 5e-3),
    ] {
        assert!(
            rel(x, y) <= tol,
            "{name}: {what} exact {x} map {y} ({:.2e})",
            rel(x, y)
        );
    }
    for (what, x, y) in [
        (
            "motor alone until",
            e.motor_alone_until_kmh,
            m.motor_alone_until_kmh,
        ),
        (
            "motor active until",
            e.motor_active_until_kmh,
            m.motor_active_until_kmh,
        ),
    ] {
        assert_eq!(x.is_some(), y.is_some(), "{name}: {what} {x:?} vs {y:?}");
        if let (Some(x), Some(y)) = (x, y) {
            assert!((x - y).abs() <= 0.2, "{name}: {what} exact {x} km/h map {y} km/h");
        }
    }
    // cr below 10 %: the summary's range, and every step both models solve `ok`.
    for ((what, x), (_, y)) in cr_figures(e).into_iter().zip(cr_figures(m)) {
        if let (Some(x), Some(y)) = (x, y) {
            if x.max(y) < cr_rel_from {
                assert!(
                    (x - y).abs() <= 0.03 * cr_rel_from,
                    "{name}: {what} exact {x} map {y}"
                );
            } else if x < 0.1 && y < 0.1 {
                assert!(
                    rel(x, y) <= 0.03,
                    "{name}: {what} exact {x} map {y} ({:.2e})",
                    rel(x, y)
                );
            }
        }
    }
    let mut compared = 0;
    for (a, b) in eo.series.steps.iter().zip(&mo.series.steps) {
        if a.cavity_status == Status::Ok && b.cavity_status == Status::Ok && a.cr < 0.1 && b.cr < 0.1 {
            compared += 1;
            if a.cr.max(b.cr) < cr_rel_from {
                assert!(
                    (a.cr - b.cr).abs() <= 0.03 * cr_rel_from,
                    "{name} at {} s: cr exact {} map {}",
                    a.time,
                    a.cr,
                    b.cr
                );
                continue;
            }
            assert!(
                rel(a.cr, b.cr) <= 0.03,
                "{name} at {} s: cr exact {} map {} ({:.2e})",
                a.time,
                a.cr,
                b.cr,
                rel(a.cr, b.cr)
            );
        }
    }
    assert!(
        compared >= min_compared,
        "{name}: {compared} steps with cr below 10 % on both"
    );
    assert_eq!(e.steps, m.steps, "{name}");
    assert_eq!(e.status, m.status, "{name}");
}

#[test]
fn map_agrees_with_exact_on_the_papers_launches() {
    let o = paper();
    for k in 0..PLACEMENTS.len() {
        let name = o[k].summary.placement.as_str();
        assert_map_matches_exact(name, &o[k], &o[k + PLACEMENTS.len()], 51, 0.0);
    }
}

/// The default sweep's launch cases of the designs whose geometry `pick` accepts.
fn default_sweep_cases(pick: impl Fn(&tcvt::design::Design) -> bool) -> Vec<LaunchCase> {
    let spec = tcvt::sweep::default_spec().unwrap();
    let vehicle = tcvt::vehicle::Vehicle::default();
    (0..spec.total)
        .map(|i| spec.design(i))
        .filter(|g| pick(&g.design))
        .flat_map(|g| {
            spec.launches
                .iter()
                .map(|l| tcvt::sweep::runner::launch_case(&spec, &vehicle, &g, l).unwrap())
                .collect::<Vec<_>>()
        })
        .collect()
}

/// The default sweep's launch cases of its largest cavity (R 0.044 m) with half-cone angle
/// `cone` [deg], one per placement.
fn big_cavity_cases(cone: f64) -> Vec<LaunchCase> {
    let cases = default_sweep_cases(|d| {
        (d.geometry.cavity_radius - 0.044).abs() < 1e-9
            && (d.geometry.half_cone_angle_deg - cone).abs() < 1e-9
    });
    assert_eq!(cases.len(), 3, "R 0.044 m, cone {cone}°: three placements");
    cases
}

/// The map of one of those cases.
fn big_cavity_map(cone: f64, placement: Placement) -> CavityMap {
    let case = big_cavity_cases(cone)
        .into_iter()
        .find(|c| c.placement == placement)
        .unwrap();
    CavityMap::build_all(&Solver::cpu(), &[MapRequest::for_case(&case)])
        .unwrap()
        .remove(0)
}

/// The largest cavity with the 55° cone: at the reduction limit and the next tilt node its
/// contacts slip grossly at every torque up to the Hertz pressure limit, so the map's lines
/// there are never `ok`. The map must answer what the solver does, `gross_slip` below the
/// Hertz limit and the limit from it on (it answered `hertz_pressure` at every torque, which
/// sent the p3 launch's motor-alone steps to the engine's full load and the launch 18 km/h
/// off the exact one, `trace_miss`).
/// A job of design 0 on a map line's tilt and speed at input torque `t`.
fn line_job(line: &tcvt::vehicle::cavity_map::Line, t: f64) -> Job {
    Job {
        design: 0,
        point: OperatingPoint {
            theta: line.theta,
            input_speed: line.input_speed,
            input_torque: t,
            ..Default::default()
        },
    }
}

#[test]
fn map_answers_the_solvers_status_where_a_line_is_never_ok() {
    let solver = Solver::cpu();
    let map = big_cavity_map(55.0, Placement::P3Driveshaft);
    let mut jobs = Vec::new();
    for line in map.lines().iter().filter(|l| l.never.is_some()) {
        let (t_h, _) = line
            .hertz_limit
            .expect("a Hertz limit inside the map at these tilts");
        for k in 0..24 {
            // 1e-3 T_max to 1.5 T_max, off the limit torque itself.
            let t = 1e-3 * map.torque_max() * 1500f64.powf(k as f64 / 23.0);
            if (t / t_h - 1.0).abs() > 1e-3 {
                jobs.push(line_job(line, t));
            }
        }
    }
    let solved = solver.solve(&[*map.design()], &jobs).unwrap();
    let mut seen = [false; 2];
    let hertz = |s: Status| matches!(s, Status::HertzPressure | Status::HertzGeometry);
    for (j, s) in jobs.iter().zip(&solved) {
        let m = map.eval(&j.point);
        let at = format!(
            "θ {:.3}° ω {:.1} rad/s T {:.4} N·m: map {} solver {}",
            j.point.theta.to_degrees(),
            j.point.input_speed,
            j.point.input_torque,
            m.status,
            s.status
        );
        assert_eq!(hertz(m.status), hertz(s.status), "{at}");
        if s.status == Status::GrossSlip {
            assert_eq!(m.status, Status::GrossSlip, "{at}");
        }
        seen[0] |= s.status == Status::GrossSlip;
        seen[1] |= hertz(s.status);
    }
    assert_eq!(seen, [true, true], "both sides of the Hertz limit are checked");
}

/// The largest cavity with the 60° cone: at the reduction limit its contacts carry a band of
/// loads only, between a light-load gross slip (too little clamping) and a heavy-load one (too
/// little traction, below the Hertz limit). The map must answer that band `ok` (it took the
/// line for never `ok`: its boundary search looked for an `ok` run up to T_max), to within a
/// node spacing of each status change (the nodes place the band's upper end half-way
/// between two of them).
#[test]
fn map_carries_a_band_of_loads_below_a_heavy_load_gross_slip() {
    let solver = Solver::cpu();
    let map = big_cavity_map(60.0, Placement::None);
    let n = 48;
    let mut jobs = Vec::new();
    for line in &map.lines()[..6] {
        for k in 0..n {
            let t = 1e-3 * map.torque_max() * 1e3f64.powf(k as f64 / (n - 1) as f64);
            jobs.push(line_job(line, t));
        }
    }
    let solved = solver.solve(&[*map.design()], &jobs).unwrap();
    let (mut ok_checked, mut checked) = (0, 0);
    for (l, line) in map.lines()[..6].iter().enumerate() {
        assert_eq!(line.theta, map.design().theta_limit());
        let (pts, st) = (&jobs[l * n..(l + 1) * n], &solved[l * n..(l + 1) * n]);
        let spacing = (map.torque_max() / line.boundary_torque).ln() / 15.0;
        // ln T of the solver's status changes (half-way between two points).
        let changes: Vec<f64> = (1..n)
            .filter(|&k| st[k].status != st[k - 1].status)
            .map(|k| 0.5 * (pts[k].point.input_torque * pts[k - 1].point.input_torque).ln())
            .collect();
        assert!(
            st.iter().any(|r| r.status == Status::Ok) && st.last().unwrap().status != Status::Ok,
            "line {l}: a band of ok loads below T_max"
        );
        for (j, s) in pts.iter().zip(st) {
            let lt = j.point.input_torque.ln();
            if changes.iter().any(|c| (lt - c).abs() <= spacing) {
                continue;
            }
            let m = map.eval(&j.point);
            assert_eq!(
                m.status, s.status,
                "line {l} (ω {:.1} rad/s) at {:.3} N·m",
                line.input_speed, j.point.input_torque
            );
            checked += 1;
            ok_checked += (s.status == Status::Ok) as usize;
        }
    }
    assert!(
        ok_checked >= 6 && checked > 100,
        "{ok_checked} ok of {checked} checked"
    );
}

/// The same design's three launches, map against exact within the tolerances.
#[test]
fn map_agrees_with_exact_on_the_largest_cavity() {
    let cases = big_cavity_cases(55.0);
    let mut all: Vec<LaunchCase> = Vec::new();
    for cavity in [CavityModel::Exact, CavityModel::Map] {
        all.extend(cases.iter().map(|c| LaunchCase { cavity, ..c.clone() }));
    }
    let o = run_launches(&Solver::cpu(), &all).unwrap();
    let n = cases.len();
    for k in 0..n {
        let name = format!("R 0.044 m, cone 55°, {}", cases[k].placement);
        // Without a motor the cavity slips grossly at the reduction limit from the first
        // step on: the vehicle never gets going on either model (trace_miss on both), no
        // step has a cr to compare.
        let min_compared = if cases[k].placement == Placement::None {
            0
        } else {
            20
        };
        assert_map_matches_exact(&name, &o[k], &o[k + n], min_compared, 5e-3);
    }
}

/// The paper's three cases are `ok` on both cavity models: any hand-over step the
/// powertrain could not carry keeps the vehicle within the trace-miss tolerances, and is
/// flagged in the time series and counted in the summary.
#[test]
fn papers_launches_are_ok_and_their_hand_overs_are_flagged() {
    for o in paper() {
        let s = &o.summary;
        let name = format!("{} on {}", s.placement, s.cavity_model);
        assert_eq!(s.status, LaunchStatus::Ok, "{name}: {s:#?}");
        assert!(s.trace_miss_speed_kmh <= TRACE_MISS_SPEED_TOL_MPS * 3.6, "{name}");
        assert!(s.trace_miss_distance_fraction <= TRACE_MISS_DIST_TOL, "{name}");
        let limited = o
            .series
            .steps
            .iter()
            .filter(|r| r.step_status.is_limited())
            .count();
        assert_eq!(limited, s.engine_overload_steps + s.unmet_demand_steps, "{name}");
        assert_eq!(
            limited,
            s.limited_runs.iter().map(|r| r.steps).sum::<usize>(),
            "{name}"
        );
        // A step behind the trace follows a limited step, or another step behind.
        for w in o.series.steps.windows(2) {
            if w[1].speed_deficit() > 0.0 {
                assert!(
                    w[0].step_status.is_limited() || w[0].speed_deficit() > 0.0,
                    "{name}: behind at {} s without a cause",
                    w[1].time
                );
            }
        }
    }
}

/// An engine with half its full-load torque cannot follow the paper's launch: the vehicle
/// completes it behind the trace, the miss is reported and the launch is not `ok`; every
/// step's books still close.
#[test]
fn underpowered_vehicle_completes_its_launch_behind_the_trace() {
    let mut c = LaunchCase {
        dt: DT,
        cavity: CavityModel::Map,
        ..LaunchCase::paper(Placement::None)
    };
    for t in &mut c.vehicle.engine.full_load_torque {
        *t *= 0.5;
    }
    let o = run_launches(&Solver::cpu(), &[c])
        .expect("runs behind the trace")
        .remove(0);
    let s = &o.summary;
    eprintln!("{s:#?}");
    assert_eq!(s.steps, 251, "the whole 25-s launch");
    assert!(s.engine_overload_steps > 0);
    assert!(s.steps_behind > 0);
    assert!(
        s.trace_miss_speed_kmh > TRACE_MISS_SPEED_TOL_MPS * 3.6
            || s.trace_miss_distance_fraction > TRACE_MISS_DIST_TOL,
        "{s:#?}"
    );
    assert_eq!(s.status, LaunchStatus::TraceMiss);
    assert!(!s.ok());
    assert!(s.final_speed_kmh < 27.8 * 3.6 - 1.0, "ends behind the trace");
    let worst = o
        .series
        .steps
        .iter()
        .map(|r| r.speed_deficit())
        .fold(0.0, f64::max);
    assert!((worst * 3.6 - s.trace_miss_speed_kmh).abs() < 1e-9);
    for r in &o.series.steps {
        assert!(r.speed_deficit() >= 0.0, "never ahead of the trace");
        assert!(r.engine_torque <= r.engine_full_load_torque * (1.0 + 1e-9) + 1e-9);
        let scale = r.power_scale().max(1.0);
        assert!(
            r.power_residual().abs() <= 1e-9 * scale,
            "t = {}: residual {} W",
            r.time,
            r.power_residual()
        );
    }
    assert!(s.energy_residual_j.abs() <= 1e-9 * (s.engine_energy_j.abs() + s.motor_energy_j.abs()));
}

/// A gentle launch the powertrain always meets: no step behind, zero miss, `ok`, and the
/// speed is the trace's at every step.
#[test]
fn a_vehicle_that_meets_its_trace_has_zero_miss() {
    let c = LaunchCase {
        dt: 0.25,
        cavity: CavityModel::Map,
        profile: Profile::ConstantAcceleration {
            final_speed: 15.0,
            duration: 25.0,
        },
        ..LaunchCase::paper(Placement::None)
    };
    let o = run_launches(&Solver::cpu(), std::slice::from_ref(&c))
        .unwrap()
        .remove(0);
    let s = &o.summary;
    assert!(s.feasible, "{s:#?}");
    assert_eq!(s.steps_behind, 0);
    assert_eq!(s.trace_miss_speed_kmh, 0.0);
    assert_eq!(s.trace_miss_distance_fraction, 0.0);
    assert!(s.limited_runs.is_empty());
    assert_eq!(s.status, LaunchStatus::Ok);
    for r in &o.series.steps {
        assert_eq!(r.speed, c.profile.speed_accel(r.time).0);
        assert_eq!(r.step_status, StepStatus::Ok);
    }
}

/// The built-in default sweep runs its launches on the map; its three Table 3 designs (the
/// paper's cases a, b, c) come out `ok`, as the sweep writes them.
#[test]
fn default_sweeps_table3_launches_are_ok_on_the_map() {
    assert_eq!(
        tcvt::sweep::default_spec().unwrap().launch_cavity,
        CavityModel::Map,
        "the sweeps' default"
    );
    let table3 = tcvt::design::Design::default();
    let cases = default_sweep_cases(|d| d.geometry == table3.geometry);
    let placements: Vec<Placement> = cases.iter().map(|c| c.placement).collect();
    assert_eq!(placements.len(), 3, "{placements:?}");
    for p in PLACEMENTS {
        assert!(placements.contains(&p), "{p}");
    }
    for o in run_launches(&Solver::cpu(), &cases).unwrap() {
        let s = &o.summary;
        assert_eq!(s.cavity_model, CavityModel::Map);
        assert_eq!(s.status, LaunchStatus::Ok, "{}: {s:#?}", s.placement);
    }
}
