//! The model's validity limits (docs/validity.md, physics::validity): the issue's cases are
//! no longer `ok`, the status is monotone in torque, the paper's own operating range breaks
//! no hard limit, the CLI and the sweep tables carry the warnings, and the GPU backend gives
//! the CPU's statuses and warnings on points that break each limit.
//!
//! The GPU test prints a loud SKIPPED line without an adapter, and fails instead when
//! TCVT_REQUIRE_GPU=1 (CI, with lavapipe).

use crate::common;

use common::gpu::context_or_skip as gpu_context;
use common::{paper_launches, read, sweep_ok, tcvt, write_sweep};
use std::collections::BTreeMap;
use tcvt::batch::validate::random_jobs;
use tcvt::batch::GpuSolver;
use tcvt::batch::{solve_cpu, Job, Solver};
use tcvt::design::Design;
use tcvt::physics::validity::{composite_roughness, warning, HERTZ_GEOMETRY_HARD};
use tcvt::physics::{solve, CavityResult, OperatingPoint, SolverConfig, Status};
use tcvt::sweep::SweepSpec;
use tcvt::vehicle::launch::run_launches;

const HARD: [Status; 4] = [
    Status::HertzGeometry,
    Status::HertzPressure,
    Status::FilmThickness,
    Status::ReverseSlip,
];

fn op(theta_deg: f64, input_speed: f64, input_torque: f64) -> OperatingPoint {
    OperatingPoint::aligned(theta_deg.to_radians(), input_speed, input_torque)
}

fn run(d: &Design, p: &OperatingPoint) -> CavityResult {
    solve(d, p, &SolverConfig::default())
}

fn leak(s: String) -> &'static str {
    Box::leak(s.into_boxed_str())
}

fn p0_max(r: &CavityResult) -> f64 {
    r.input.p0.max(r.output.p0)
}

fn b_max(r: &CavityResult) -> f64 {
    r.input.b.max(r.output.b)
}

fn film_min(r: &CavityResult) -> f64 {
    r.input.film_thickness.min(r.output.film_thickness)
}

/// The issue's cases (Table 3, 300 rad/s unless said), each with the limit it breaks and
/// the quantity that breaks it.
#[test]
fn the_issues_cases_are_no_longer_ok() {
    let d = Design::default();
    let p_max = d.material.max_hertz_pressure;
    let r_roller = d.geometry.cavity_radius * d.gamma().sin();
    // p0 passes 4 GPa at about 126 N·m at ±33°, 218 at 20°, 413 at 0°.
    for (theta, below, above) in [
        (33.0, 100.0, 130.0),
        (-33.0, 100.0, 130.0),
        (20.0, 200.0, 225.0),
        (0.0, 400.0, 425.0),
    ] {
        let r = run(&d, &op(theta, 300.0, below));
        assert_eq!(r.status, Status::Ok, "θ {theta}, {below} N·m");
        assert!(p0_max(&r) <= p_max);
        let r = run(&d, &op(theta, 300.0, above));
        assert_eq!(r.status, Status::HertzPressure, "θ {theta}, {above} N·m");
        assert!(p0_max(&r) > p_max, "θ {theta}: p0 {}", p0_max(&r));
    }
    // 1e7 N·m: p0 over 100 GPa and an ellipse wider than the roller (also the issue's
    // negative-cr case at θ = 33°).
    for theta in [33.0, -33.0] {
        let r = run(&d, &op(theta, 300.0, 1e7));
        assert_eq!(r.status, Status::HertzGeometry, "θ {theta}");
        assert!(b_max(&r) > r_roller && p0_max(&r) > 1e11, "{r:?}");
    }
    // b > 0.25 r_R from 650 N·m at θ = −33°.
    let r = run(&d, &op(-33.0, 300.0, 650.0));
    assert!(b_max(&r) > 0.25 * r_roller);
    assert_eq!(r.status, Status::HertzPressure);
    // A film of a fraction of a nanometre at 0.001 rad/s; a film thinner than the roughness
    // at 10 rad/s.
    let r = run(&d, &op(0.0, 0.001, 50.0));
    assert_eq!(r.status, Status::FilmThickness);
    assert!(film_min(&r) < d.lubricant.min_film_thickness);
    // At 10 rad/s the film is thinner than the roughness: still a result of the model, with
    // its boundary-film warning.
    let r = run(&d, &op(0.0, 10.0, 50.0));
    assert_eq!(r.status, Status::Ok);
    let h = film_min(&r);
    assert!(
        h >= d.lubricant.min_film_thickness && h < composite_roughness(&d),
        "{h}"
    );
    assert_eq!(
        r.warnings & (warning::BOUNDARY_FILM | warning::MIXED_FILM),
        warning::BOUNDARY_FILM
    );
    // A roller profile radius of 1e-9 m (p0 = 3e14 Pa) is outside Hertz's half-space.
    let mut tiny = d;
    tiny.geometry.roller_profile_radius = 1e-9;
    let r = run(&tiny, &op(0.0, 300.0, 50.0));
    assert_eq!(r.status, Status::HertzGeometry);
    assert!(b_max(&r) > HERTZ_GEOMETRY_HARD * 1e-9);
}

/// θ = 33°, 300 rad/s: the issue saw ok, gross_slip, gross_slip, ok at 6, 8, 57, 60 kN·m.
/// The Hertz limits are known before the slip solve and replace any status, so once the
/// torque breaks one the point never comes back to `ok` or `gross_slip`.
#[test]
fn status_is_monotone_in_torque_at_33_deg() {
    let d = Design::default();
    let rank = |s: Status| match s {
        Status::Ok => 0,
        Status::HertzPressure => 1,
        Status::HertzGeometry => 2,
        other => panic!("unexpected status {other}"),
    };
    let torques = [
        10.0, 50.0, 100.0, 126.0, 200.0, 650.0, 1e3, 3e3, 6e3, 8e3, 2e4, 57e3, 60e3, 1e5, 1e7,
    ];
    let statuses: Vec<Status> = torques
        .iter()
        .map(|t| run(&d, &op(33.0, 300.0, *t)).status)
        .collect();
    let ranks: Vec<i32> = statuses.iter().map(|s| rank(*s)).collect();
    assert!(ranks.windows(2).all(|w| w[0] <= w[1]), "{statuses:?}");
    for (t, s) in torques.iter().zip(&statuses) {
        if *t >= 6e3 {
            assert_eq!(*s, Status::HertzGeometry, "{t} N·m");
        }
    }
}

/// Every operating point of the paper's design in the paper's sweep, the default sweep
/// and the paper's three launches: no hard limit. Prints the soft warnings it has.
#[test]
fn the_papers_operating_range_breaks_no_hard_limit() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("sweeps");
    let mut counts: BTreeMap<String, BTreeMap<&str, usize>> = BTreeMap::new();
    // `boundary`: a launch step already checked as a gross-slip boundary step (below).
    let mut tally = |what: &str, r: &CavityResult, boundary: bool| {
        let c = counts.entry(what.to_string()).or_default();
        *c.entry(r.status.as_str()).or_default() += 1;
        if r.status == Status::Ok {
            for n in warning::names(r.warnings) {
                *c.entry(leak(format!("w:{n}"))).or_default() += 1;
            }
        }
        assert!(
            boundary || !HARD.contains(&r.status),
            "{what}: {} at {r:?}",
            r.status
        );
    };
    for file in ["paper.toml", "default.toml"] {
        let spec = SweepSpec::load(&root.join(file)).unwrap();
        let mut designs = Vec::new();
        let mut jobs = Vec::new();
        for i in 0..spec.total {
            let d = spec.design(i).design;
            for p in spec.points(&d) {
                jobs.push(Job {
                    design: designs.len() as u32,
                    point: op(p.theta.unwrap().to_degrees(), p.input_speed, p.input_torque),
                });
            }
            designs.push(d);
        }
        for r in solve_cpu(&designs, &jobs, &SolverConfig::default()) {
            tally(file, &r, false);
        }
    }
    let cases = paper_launches(0.25);
    let mut boundary_steps = Vec::new();
    for (case, out) in cases.iter().zip(run_launches(&Solver::cpu(), &cases).unwrap()) {
        for s in &out.series.steps {
            let r = run(
                &case.design,
                &op(s.theta.to_degrees(), s.omega[1], s.cavity_torque),
            );
            if HARD.contains(&s.cavity_status) {
                // Trace following (docs/model.md) asks a cavity without preload, in the
                // motor-alone phase, for the driveline's drag; the first step whose torque
                // lies just above the gross-slip threshold finds the roller almost stopped
                // (cr > 0.9) and the output contact's film below the minimum. Such a step
                // books the cavity as carrying nothing (T_3 = T_4 = 0), as for gross slip:
                // no result outside the model is used (docs/validity.md).
                assert!(
                    s.cavity_status == Status::FilmThickness && s.cr > 0.9,
                    "launch step {s:?}"
                );
                assert!(
                    s.torque[1] == 0.0 && s.torque[2] == 0.0,
                    "a hard-limit step must carry no cavity torque: {s:?}"
                );
                boundary_steps.push((case.placement.as_str(), s.time, s.cr));
            }
            assert_eq!(
                r.status, s.cavity_status,
                "a re-solve reproduces the step at {} s",
                s.time
            );
            let boundary = HARD.contains(&s.cavity_status);
            tally(&format!("launch {}", case.placement.as_str()), &r, boundary);
        }
    }
    for (what, c) in &counts {
        eprintln!("{what}: {c:?}");
    }
    // One such step per motor-alone transition at most (case c at dt 0.25 s: 3.75 s).
    eprintln!("gross-slip boundary steps (placement, t [s], cr): {boundary_steps:?}");
    assert!(boundary_steps.len() <= 2, "{boundary_steps:?}");
}

#[test]
fn point_json_lists_the_warnings_by_name() {
    let d = Design::default();
    let args = |torque: &str| {
        let out = tcvt()
            .args(["point", "--theta-deg", "33", "--input-speed", "104.72"])
            .args(["--input-torque", torque, "--json"])
            .output()
            .unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        serde_json::from_slice::<serde_json::Value>(&out.stdout).unwrap()
    };
    let v = args("80");
    assert_eq!(v["status"], "ok");
    let names: Vec<&str> = v["warnings"]
        .as_array()
        .expect("warnings is a list")
        .iter()
        .map(|n| n.as_str().unwrap())
        .collect();
    let r = run(&d, &op(33.0, 104.72, 80.0));
    assert_eq!(names, warning::names(r.warnings));
    assert!(
        names.contains(&"mixed_film") && names.contains(&"hertz_pressure"),
        "{names:?}"
    );
    assert_eq!(args("200")["status"], "hertz_pressure");
}

/// `maps.warnings` is each row's mask, `designs.points_ok_warned` and `designs.warnings`
/// summarise the ok rows.
#[test]
fn sweep_tables_carry_the_warnings() {
    use arrow::array::AsArray;
    use arrow::datatypes::{Float64Type, UInt32Type};
    let dir = tempfile::tempdir().unwrap();
    let file = write_sweep(
        dir.path(),
        "limits.toml",
        "name = \"limits\"\n[axes]\n\"geometry.cavity_radius\" = [0.036, 0.040]\n[grid]\n\
         theta_deg = [-33.0, 0.0, 33.0]\ninput_torque = [20.0, 80.0, 200.0]\ninput_speed_rpm = [1000.0]\n",
    );
    let out = dir.path().join("out");
    sweep_ok(&[
        file.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--backend",
        "cpu",
    ]);
    let spec = SweepSpec::load(&file).unwrap();
    let maps = read(&out.join("maps/chunk=000000/part-0.parquet"));
    let designs = read(&out.join("designs.parquet"));
    let mut per_design: BTreeMap<u64, (u32, u32)> = BTreeMap::new();
    let mut statuses = Vec::new();
    for b in &maps {
        let col = |n: &str| b.column_by_name(n).unwrap_or_else(|| panic!("maps has no {n}"));
        let f = |n: &str| col(n).as_primitive::<Float64Type>().values().to_vec();
        let (theta, speed, torque) = (f("theta"), f("input_speed"), f("input_torque"));
        let warnings = col("warnings").as_primitive::<UInt32Type>().values().to_vec();
        let index = col("design_index")
            .as_primitive::<arrow::datatypes::UInt64Type>()
            .values()
            .to_vec();
        let status = col("status")
            .as_string::<i32>()
            .iter()
            .map(|s| s.unwrap().to_string())
            .collect::<Vec<_>>();
        for i in 0..b.num_rows() {
            let d = spec.design(index[i]).design;
            let p = OperatingPoint {
                theta: theta[i],
                alpha: 0.0,
                beta: 0.0,
                input_speed: speed[i],
                input_torque: torque[i],
            };
            let r = run(&d, &p);
            assert_eq!(
                (status[i].as_str(), warnings[i]),
                (r.status.as_str(), r.warnings),
                "row {i}"
            );
            if r.status == Status::Ok {
                let e = per_design.entry(index[i]).or_default();
                e.0 += u32::from(r.warnings != 0);
                e.1 |= r.warnings;
            }
            statuses.push(r.status);
        }
    }
    assert!(statuses.contains(&Status::HertzPressure) && statuses.contains(&Status::Ok));
    let mut rows = 0;
    for b in &designs {
        let u = |n: &str| {
            b.column_by_name(n)
                .unwrap()
                .as_primitive::<UInt32Type>()
                .values()
                .to_vec()
        };
        let index = b
            .column_by_name("design_index")
            .unwrap()
            .as_primitive::<arrow::datatypes::UInt64Type>()
            .values()
            .to_vec();
        let (warned, union) = (u("points_ok_warned"), u("warnings"));
        for i in 0..b.num_rows() {
            let want = per_design.get(&index[i]).copied().unwrap_or_default();
            assert_eq!((warned[i], union[i]), want, "design {}", index[i]);
            assert!(warned[i] > 0, "every design here has warned ok points");
            rows += 1;
        }
    }
    assert_eq!(rows, 2);
}

/// The f32 GPU path gives the CPU's status and warnings on points that break each hard
/// limit (reverse_slip has no natural point outside the Hertz limits, see docs/validity.md)
/// and on ok points with each soft warning.
#[test]
fn gpu_statuses_and_warnings_equal_the_cpus_on_every_limit() {
    let Some(ctx) = gpu_context("gpu_statuses_and_warnings_equal_the_cpus_on_every_limit") else {
        return;
    };
    let table3 = Design::default();
    let mut tiny = table3;
    tiny.geometry.roller_profile_radius = 1e-9;
    let mut smooth = table3;
    smooth.material.disk_roughness = 0.0;
    smooth.material.roller_roughness = 0.0;
    let mut designs = vec![table3, tiny, smooth];
    let mut jobs: Vec<Job> = [
        (0, op(33.0, 300.0, 50.0)),
        (0, op(33.0, 300.0, 130.0)),
        (0, op(-33.0, 300.0, 650.0)),
        (0, op(0.0, 300.0, 425.0)),
        (0, op(33.0, 300.0, 8e3)),
        (0, op(33.0, 300.0, 1e7)),
        (1, op(0.0, 300.0, 50.0)),
        (0, op(0.0, 0.001, 50.0)),
        (2, op(0.0, 0.001, 50.0)),
        (2, op(0.0, 10.0, 50.0)),
        (0, op(0.0, 10.0, 50.0)),
        (0, op(33.0, 104.72, 80.0)),
        (0, op(-33.0, 104.72, 80.0)),
        (0, op(33.0, 300.0, 6e3)),
    ]
    .into_iter()
    .map(|(design, point)| Job { design, point })
    .collect();
    // From the random draw of tests/gpu_vs_cpu: an ok point whose output contact slides
    // backwards (negative_slip) and ok points with massive slip.
    let (rd, rj) = random_jobs(4000, 7);
    for (k, scale) in [(650usize, 10.0), (13, 1.0), (24, 10.0)] {
        let mut j = rj[k];
        j.point.input_torque *= scale;
        designs.push(rd[j.design as usize]);
        j.design = designs.len() as u32 - 1;
        jobs.push(j);
    }
    let cfg = SolverConfig::default();
    let cpu = solve_cpu(&designs, &jobs, &cfg);
    let gpu = GpuSolver::new(ctx).unwrap().solve(&designs, &jobs, &cfg).unwrap();
    let (mut seen_status, mut seen_warnings) = (Vec::new(), 0u32);
    for (i, (c, g)) in cpu.iter().zip(&gpu).enumerate() {
        eprintln!(
            "job {i}: cpu {} {:?}, gpu {} {:?}",
            c.status,
            warning::names(c.warnings),
            g.status,
            warning::names(g.warnings)
        );
        assert_eq!(
            (c.status, c.warnings),
            (g.status, g.warnings),
            "job {i}: {:?}",
            jobs[i]
        );
        // The Hertz data of every row with contact loads, a gross slip's included.
        let rel = |a: f64, b: f64| (a - b).abs() / a.abs().max(1e-300);
        assert!(
            rel(c.input.p0, g.input.p0) < 1e-5 && rel(c.output.b, g.output.b) < 1e-5,
            "job {i}"
        );
        seen_status.push(c.status);
        seen_warnings |= c.warnings;
    }
    for s in [
        Status::Ok,
        Status::HertzGeometry,
        Status::HertzPressure,
        Status::FilmThickness,
    ] {
        assert!(seen_status.contains(&s), "no job gives {s}: {seen_status:?}");
    }
    for (bit, name) in warning::ALL {
        assert_ne!(seen_warnings & bit, 0, "no job carries {name}");
    }
}
