//! Drive-cycle operation (docs/model.md, Drive cycles): standstill, overrun with regenerative
//! and friction braking, regeneration through the cavity in reverse flow (p1, p2), the
//! battery, fuel and CO2. On a 65 s slice of UDDS (its seconds
//! 110-175: cruise at 50 km/h, a stop from it, 38 s at rest, a drive-off) on the exact cavity
//! model at the cycle's own 1 s step: standstill and overrun steps make no cavity solve, so
//! the slice costs a few hundred solves and the file stays fast in debug. Whole-cycle
//! figures (map model) are in docs/model.md and `cargo bench --bench vehicle`.
//!
//! All cases run in one lockstep batch, once.

use std::sync::OnceLock;
use tcvt::batch::Solver;
use tcvt::vehicle::launch::run_launches_on;
use tcvt::vehicle::launch::summary::Regeneration;
use tcvt::vehicle::launch::{CavityModel, LaunchCase, LaunchOutcome, Phase};
use tcvt::vehicle::{run_launches, Placement, Profile, Vehicle};

/// The slice of UDDS, [FROM_S, FROM_S + SLICE_S], re-timed to start at 0.
const FROM_S: f64 = 110.0;
const SLICE_S: f64 = 65.0;

fn udds_slice() -> Profile {
    let Profile::Table { times, speeds } = Profile::cycle("udds").unwrap() else {
        panic!("a cycle is a table")
    };
    let (times, speeds): (Vec<f64>, Vec<f64>) = times
        .iter()
        .zip(&speeds)
        .filter(|(t, _)| (FROM_S..=FROM_S + SLICE_S).contains(*t))
        .map(|(t, v)| (t - FROM_S, *v))
        .unzip();
    assert_eq!(times.len(), SLICE_S as usize + 1);
    Profile::Table { times, speeds }
}

fn case(placement: Placement, vehicle: Vehicle) -> LaunchCase {
    LaunchCase {
        vehicle,
        profile: udds_slice(),
        dt: 1.0,
        cavity: CavityModel::Exact,
        ..LaunchCase::paper(placement)
    }
}

/// The cases: none, p3, p4, p2, none with stop-start, p4 with a small battery, p1.
fn outcomes() -> &'static [LaunchOutcome] {
    static OUT: OnceLock<Vec<LaunchOutcome>> = OnceLock::new();
    OUT.get_or_init(|| {
        let v = Vehicle::default();
        let mut stop_start = v.clone();
        stop_start.engine.stop_start = true;
        let mut small = v.clone();
        small.battery.capacity = 2.0e5;
        small.battery.soc_initial = 0.3;
        let cases = vec![
            case(Placement::None, v.clone()),
            case(Placement::P3Driveshaft, v.clone()),
            case(Placement::P4Wheels, v.clone()),
            case(Placement::P2CvtInput, v),
            case(Placement::None, stop_start),
            case(Placement::P4Wheels, small),
            case(Placement::P1Engine, Vehicle::default()),
        ];
        run_launches(&Solver::cpu(), &cases).unwrap()
    })
}

const NONE: usize = 0;
const P3: usize = 1;
const P4: usize = 2;
const P2: usize = 3;
const STOP_START: usize = 4;
const SMALL_BATTERY: usize = 5;
const P1: usize = 6;

/// Eq. 24 and Eq. 28 written out from the vehicle file's constants (not the crate's
/// functions): the wheel power (ℑ + M a) V + 4 I_w a V / r_w² [W] at speed `v`, acceleration
/// `a`.
fn wheel_power_eq24(veh: &Vehicle, v: f64, a: f64) -> f64 {
    let (b, r) = (&veh.body, &veh.road);
    let vr = v + r.wind_speed;
    let grade = r.grade_deg.to_radians();
    let load = 0.5 * r.air_density * b.frontal_area * b.drag_coefficient * vr * vr.abs()
        + (grade.sin() + (r.rolling_fr0 + r.rolling_fr1 * v * v) * grade.cos()) * b.mass * r.gravity;
    (load + b.mass * a) * v + 4.0 * b.wheel_inertia * a * v / (b.tire_radius * b.tire_radius)
}

#[test]
fn every_case_follows_the_trace() {
    for o in outcomes() {
        let s = &o.summary;
        assert_eq!(
            s.steps_behind, 0,
            "{}: {} steps behind, limited runs {:?}",
            s.placement, s.steps_behind, s.limited_runs
        );
        assert!(s.ok(), "{}: {:?}", s.placement, s.status);
        assert_eq!(s.duration_s, SLICE_S);
    }
}

#[test]
fn wheel_energy_is_the_integral_of_the_road_load_equation() {
    let profile = udds_slice();
    for o in outcomes() {
        let veh = Vehicle::default();
        // Trapezoid rule over the steps, at the trace's own speed and acceleration.
        let p: Vec<f64> = o
            .series
            .steps
            .iter()
            .map(|r| {
                let (v, a) = profile.speed_accel(r.time);
                wheel_power_eq24(&veh, v, a)
            })
            .collect();
        let expected: f64 = p.windows(2).map(|w| 0.5 * (w[0] + w[1]) * 1.0).sum();
        let got = o.summary.wheel_energy_j;
        assert!(
            (got - expected).abs() <= 1e-6 * expected.abs(),
            "{}: wheel energy {got} J, Eq. 24 integral {expected} J",
            o.summary.placement
        );
    }
}

#[test]
fn energy_books_close_every_step() {
    for o in outcomes() {
        for r in &o.series.steps {
            let scale = r.power_scale().max(1.0);
            assert!(
                r.power_residual().abs() <= 1e-9 * scale,
                "{} t {}: mechanical residual {} W of {scale} W ({:?})",
                o.summary.placement,
                r.time,
                r.power_residual(),
                r.phase
            );
            assert!(
                r.power_residual_electric().abs() <= 1e-9 * scale,
                "{} t {}: residual with the battery {} W",
                o.summary.placement,
                r.time,
                r.power_residual_electric()
            );
            assert!(r.loss_battery >= 0.0 && r.loss_brake >= 0.0);
        }
        let s = &o.summary;
        assert!(s.energy_residual_j.abs() <= 1e-9 * (s.engine_energy_j.abs() + s.motor_energy_j.abs()));
    }
}

#[test]
fn regeneration_is_at_most_the_braking_energy() {
    let profile = udds_slice();
    let veh = Vehicle::default();
    let d = &veh.driveline;
    // What the wheels and the driveshaft give back while braking, from the trace alone.
    let available: f64 = {
        let p: Vec<f64> = (0..=SLICE_S as usize)
            .map(|k| {
                let (v, a) = profile.speed_accel(k as f64);
                let w6 = v / (veh.body.tire_radius * d.differential_ratio);
                let dw6 = a / (veh.body.tire_radius * d.differential_ratio);
                let pw = wheel_power_eq24(&veh, v, a) + d.driveshaft_inertia * dw6 * w6;
                (-pw).max(0.0)
            })
            .collect();
        p.windows(2).map(|w| 0.5 * (w[0] + w[1])).sum()
    };
    for k in [P3, P4] {
        let c = &outcomes()[k].summary.cycle;
        assert_eq!(c.regeneration, Regeneration::Motor);
        assert!(c.regen_energy_j > 0.0, "{k}: no regeneration");
        assert!(
            c.regen_energy_j <= available,
            "{k}: regenerated {} J of {available} J braking",
            c.regen_energy_j
        );
        // The battery stores less than the motor regenerates.
        assert!(c.battery_energy_in_j < c.regen_energy_j && c.battery_energy_in_j > 0.0);
    }
}

#[test]
fn a_p4_vehicle_regenerates_on_udds_and_its_soc_rises_when_braking() {
    let o = &outcomes()[P4];
    let c = &o.summary.cycle;
    assert!(c.regen_energy_j > 20e3, "p4 regenerated {} J", c.regen_energy_j);
    let s = &o.series.steps;
    let mut rising = 0;
    for w in s.windows(2) {
        if w[1].phase == Phase::Overrun && w[0].phase == Phase::Overrun && w[1].regen_power > 0.0 {
            assert!(
                w[1].soc > w[0].soc,
                "t {}: SOC {} → {}",
                w[1].time,
                w[0].soc,
                w[1].soc
            );
            rising += 1;
        }
    }
    assert!(rising > 3, "{rising} regenerating steps");
    assert!((c.soc_final - s.last().unwrap().soc).abs() == 0.0);
    // ΔSOC is the battery energy over the capacity.
    let cap = Vehicle::default().battery.capacity;
    let e = s.last().unwrap().battery_energy;
    assert!(
        (c.delta_soc + e / cap).abs() <= 1e-12,
        "{} vs {}",
        c.delta_soc,
        -e / cap
    );
}

#[test]
fn a_conventional_vehicle_has_no_electric_energy() {
    let o = &outcomes()[NONE];
    let c = &o.summary.cycle;
    assert_eq!(c.delta_soc, 0.0);
    assert_eq!(c.battery_energy_out_j, 0.0);
    assert_eq!(c.battery_energy_in_j, 0.0);
    assert_eq!(c.regen_energy_j, 0.0);
    assert_eq!(o.summary.motor_energy_j, 0.0);
    assert_eq!(c.regeneration, Regeneration::NoMotor);
    assert!(c.brake_energy_j > 0.0);
    // Fuel, L/100 km and CO2 agree with the documented constants.
    let l = o.summary.fuel_g * 1e-3 / 0.745;
    let l100 = c.fuel_l_per_100km.unwrap();
    assert!((l100 - 100.0 * l / c.distance_km).abs() <= 1e-12 * l100);
    let co2 = c.co2_g_per_km.unwrap();
    assert!((co2 - l * 8887.0 / 3.785411784 / c.distance_km).abs() <= 1e-9 * co2);
    assert!(l100 > 2.0 && l100 < 20.0, "{l100} L/100 km");
}

/// A motor upstream of the CVT regenerates through the cavity (reverse power flow): the
/// clutch closed, the cavity's input torque negative with its efficiency power out over power
/// in along the flow, the engine motored at fuel cut-off; the regenerated energy is less than
/// what the wheels gave up braking, the rest lost in the chain, the engine's friction and the
/// brakes.
#[test]
fn a_motor_upstream_of_the_cvt_regenerates_through_the_cavity() {
    let veh = Vehicle::default();
    for k in [P2, P1] {
        let o = &outcomes()[k];
        let c = &o.summary.cycle;
        assert_eq!(c.regeneration, Regeneration::ThroughCavity);
        let regen: Vec<_> = o
            .series
            .steps
            .iter()
            .filter(|r| r.phase == Phase::Regen)
            .collect();
        // The paper's motor turns up to 900 rpm: on the crank (p1) it regenerates only where
        // the ratio control can hold the engine near idle (the stop's last seconds).
        let least = if k == P1 { 2 } else { 5 };
        assert!(regen.len() >= least, "{k}: {} regeneration steps", regen.len());
        assert!((c.regen_time_s - regen.len() as f64).abs() < 1e-9);
        for r in &regen {
            assert_eq!(r.cavity_status.as_str(), "ok", "{k} t {}", r.time);
            assert!(
                r.cavity_torque < 0.0 && r.torque[1] < 0.0 && r.torque[2] < 0.0,
                "{k} t {}",
                r.time
            );
            assert!(
                r.cvt_efficiency > 0.5 && r.cvt_efficiency < 1.0,
                "{k} t {}",
                r.time
            );
            assert!(
                r.cr < 0.0,
                "{k} t {}: cr {} (the output disk drives)",
                r.time,
                r.cr
            );
            assert!(
                -r.cr <= tcvt::physics::validity::MASSIVE_SLIP,
                "{k} t {}: cr {}: massive slip coasts",
                r.time,
                r.cr
            );
            assert!(r.loss_cvt > 0.0);
            assert!(r.motor_torque < 0.0 && r.regen_power > 0.0);
            assert!(r.motor_torque >= -r.motor_available_torque * (1.0 + 1e-9));
            assert!(
                r.clutch_slip.abs() < 1e-8,
                "{k} t {}: the clutch is closed, slip {}",
                r.time,
                r.clutch_slip
            );
            assert_eq!(r.fuel_rate, 0.0, "{k} t {}: fuel cut-off", r.time);
            assert!(r.engine_speed > 0.0);
            let t_f = veh.engine.motoring_torque(r.engine_speed);
            assert!(
                (r.engine_torque + t_f).abs() <= 1e-9 * t_f,
                "{k} t {}: engine motored",
                r.time
            );
            assert!(r.wheel_torque_deficit.abs() <= 1e-6 * r.torque[7].abs().max(1.0));
        }
        let braking: f64 = o
            .series
            .steps
            .windows(2)
            .map(|w| 0.5 * ((-w[0].wheel_power).max(0.0) + (-w[1].wheel_power).max(0.0)))
            .sum();
        eprintln!(
            "{:?}: {} regen steps, regenerated {:.0} J of {braking:.0} J braking, brakes {:.0} J",
            o.summary.placement,
            regen.len(),
            c.regen_energy_j,
            c.brake_energy_j
        );
        assert!(
            c.regen_energy_j > 0.01 * braking,
            "{k}: regenerated {} of {braking} J",
            c.regen_energy_j
        );
        assert!(
            c.regen_energy_j < braking,
            "{k}: regenerated {} of {braking} J",
            c.regen_energy_j
        );
        assert!(c.battery_energy_in_j > 0.0);
    }
}

/// The map model's reverse branch carries the regeneration steps as the exact solves do.
#[test]
fn regeneration_on_the_map_matches_the_exact_model() {
    let exact = &outcomes()[P2];
    let map = run_launches(
        &Solver::cpu(),
        &[LaunchCase {
            cavity: CavityModel::Map,
            ..case(Placement::P2CvtInput, Vehicle::default())
        }],
    )
    .unwrap()
    .remove(0);
    assert!(map.map.as_ref().is_some_and(|m| m.has_reverse()));
    let (a, b) = (&exact.summary, &map.summary);
    assert_eq!(a.cycle.regen_time_s, b.cycle.regen_time_s);
    let rel = |x: f64, y: f64| (x - y).abs() / y.abs().max(1e-300);
    assert!(
        rel(b.cycle.regen_energy_j, a.cycle.regen_energy_j) < 1e-3,
        "regen {} vs {}",
        b.cycle.regen_energy_j,
        a.cycle.regen_energy_j
    );
    assert!(
        rel(b.fuel_g, a.fuel_g) < 1e-3,
        "fuel {} vs {}",
        b.fuel_g,
        a.fuel_g
    );
    assert!((b.cycle.delta_soc - a.cycle.delta_soc).abs() < 1e-3 * a.cycle.delta_soc.abs().max(1e-3));
    // Map cases run on their own, in parallel, beside the exact cases' lockstep: the same
    // numbers as alone, bit for bit.
    let map_case = LaunchCase {
        cavity: CavityModel::Map,
        ..case(Placement::P2CvtInput, Vehicle::default())
    };
    let cases = [
        map_case.clone(),
        case(Placement::P2CvtInput, Vehicle::default()),
        map_case,
    ];
    let maps = vec![map.map.clone(), None, map.map.clone()];
    let together = run_launches_on(&Solver::cpu(), &cases, maps).unwrap();
    let json = |o: &LaunchOutcome| serde_json::to_string(&o.summary).unwrap();
    assert_eq!(json(&together[0]), json(&map));
    assert_eq!(json(&together[2]), json(&map));
    assert_eq!(json(&together[1]), json(exact));
    for (x, y) in together[0].series.steps.iter().zip(&map.series.steps) {
        assert_eq!(x.power_residual().to_bits(), y.power_residual().to_bits());
        assert_eq!(x.speed.to_bits(), y.speed.to_bits());
    }
}

#[test]
fn standstill_idles_on_the_fuel_map_and_stop_start_burns_less() {
    let idle = &outcomes()[NONE];
    let ss = &outcomes()[STOP_START];
    let veh = Vehicle::default();
    let idle_rate = veh.engine.fuel_rate(veh.engine.idle_speed(), 0.0);
    assert!(idle_rate > 0.0);
    // Steady standstill: the engine at idle speed burning the map's idle fuel; the cavity not
    // asked; the open clutch carries nothing.
    let steady: Vec<_> = idle
        .series
        .steps
        .windows(2)
        .filter(|w| w[0].phase == Phase::Standstill && w[1].phase == Phase::Standstill)
        .map(|w| w[1])
        .collect();
    assert!(steady.len() > 30, "{} standstill steps", steady.len());
    for r in &steady {
        assert_eq!(r.engine_speed, veh.engine.idle_speed());
        assert_eq!(r.fuel_rate, idle_rate);
        assert_eq!(r.cavity_status.as_str(), "no_load");
        assert_eq!(r.iterations, 0);
        assert_eq!(r.torque[4], 0.0);
    }
    let b = &ss.summary.cycle;
    assert!(b.engine_off_time_s > 30.0, "engine off {} s", b.engine_off_time_s);
    assert!(
        ss.summary.fuel_g < idle.summary.fuel_g,
        "stop-start {} g, idling {} g",
        ss.summary.fuel_g,
        idle.summary.fuel_g
    );
    // The saving is about the idle fuel of the stops.
    let saved = idle.summary.fuel_g - ss.summary.fuel_g;
    let stops = b.engine_off_time_s * idle_rate;
    assert!(
        (saved - stops).abs() <= 0.15 * stops,
        "saved {saved} g, idle fuel of the stops {stops} g"
    );
}

#[test]
fn soc_stays_in_its_window_and_assist_stops_at_the_minimum() {
    let o = &outcomes()[SMALL_BATTERY];
    let b = Vehicle::default().battery;
    let mut cut = 0;
    for r in &o.series.steps {
        assert!(
            r.soc >= b.soc_min - 1e-12 && r.soc <= b.soc_max + 1e-12,
            "t {}: SOC {}",
            r.time,
            r.soc
        );
        if r.phase == Phase::Drive && r.soc <= b.soc_min + 1e-9 && r.motor_needed_torque > 0.0 {
            assert!(
                r.motor_torque < r.motor_needed_torque,
                "t {}: assist not cut",
                r.time
            );
            cut += 1;
        }
    }
    assert!(cut > 0, "the small battery never reached its minimum");
    let c = &o.summary.cycle;
    assert!(c.soc_range.min >= b.soc_min - 1e-12);
}

#[test]
fn a_sweep_runs_the_cycles_it_names_and_refuses_unknown_ones() {
    use tcvt::sweep::SweepSpec;
    let ok = "[vehicle]\nlaunches = [\"paper_25s\"]\ncycles = [\"wltc_3b\", \"udds\"]\n";
    let spec = SweepSpec::parse(ok, "c.toml", None).unwrap();
    assert_eq!(spec.launches, ["paper_25s", "wltc_3b", "udds"]);
    let g = spec.design(0);
    let case = tcvt::sweep::runner::launch_case(&spec, &spec.vehicle, &g, "udds").unwrap();
    assert_eq!(case.dt, tcvt::sweep::spec::CYCLE_DT);
    assert_eq!(case.profile, Profile::cycle("udds").unwrap());
    for (text, want) in [
        ("[vehicle]\ncycles = [\"nedc\"]\n", "unknown cycle"),
        ("[vehicle]\ncycles = [\"udds\", \"udds\"]\n", "twice"),
        ("[vehicle]\ncycles = [\"paper_25s\"]\n", "unknown cycle"),
    ] {
        let e = SweepSpec::parse(text, "c.toml", None).unwrap_err().to_string();
        assert!(
            e.contains("c.toml:2:")
                && e.contains("vehicle.cycles")
                && e.contains(want)
                && (want == "twice" || e.contains("wltc_3b, udds, hwfet, us06")),
            "{e}"
        );
    }
}

/// A trace step rerun at full load whose downstream motor at its available torque would carry
/// the car past the trace holds the motor back: to what puts the car exactly on the trace, or
/// to nothing where the engine alone already passes it (the first 60 s of WLTC at 0.05 s on the
/// map: a hand-over at 54 s where the engine at full load alone outruns the trace).
#[test]
fn a_full_load_rerun_holds_a_downstream_motor_to_the_trace() {
    let Profile::Table { times, speeds } = Profile::cycle("wltc_3b").unwrap() else {
        panic!("a cycle is a table")
    };
    let n = times.iter().take_while(|&&t| t <= 60.0).count();
    let profile = Profile::Table {
        times: times[..n].to_vec(),
        speeds: speeds[..n].to_vec(),
    };
    let cases: Vec<LaunchCase> = [Placement::P3Driveshaft, Placement::P4Wheels]
        .into_iter()
        .map(|p| LaunchCase {
            profile: profile.clone(),
            dt: 0.05,
            cavity: CavityModel::Map,
            ..LaunchCase::paper(p)
        })
        .collect();
    for o in run_launches(&Solver::cpu(), &cases).unwrap() {
        let s = &o.series.steps;
        let mut held = 0;
        for k in 0..s.len() - 1 {
            let r = &s[k];
            if r.step_status.as_str() == "engine_overload"
                && r.motor_torque < r.motor_available_torque * (1.0 - 1e-9)
            {
                held += 1;
                assert!(
                    r.motor_torque == 0.0 || s[k + 1].speed_deficit().abs() < 1e-9,
                    "{} t {}: motor {} N·m, next step {} m/s off the trace",
                    o.summary.placement,
                    r.time,
                    r.motor_torque,
                    s[k + 1].speed_deficit()
                );
            }
        }
        assert!(
            held >= 1,
            "{}: no full-load step held its motor",
            o.summary.placement
        );
    }
}
