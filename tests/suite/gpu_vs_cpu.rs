//! The f32 GPU path against the f64 CPU reference, kernel by kernel and for the full solve.
//!
//! Without an adapter these tests print a loud SKIPPED line and return, unless
//! TCVT_REQUIRE_GPU=1 (CI, with lavapipe installed), where they fail (tests/suite/common/gpu.rs).
//! On failure each test writes both backends' outputs to `test-output/` (git-ignored).

use crate::common;

use common::gpu::context_or_skip as context;
use std::fmt::Debug;
use std::path::PathBuf;
use tcvt::batch::solve_cpu;
use tcvt::batch::validate::{compare, random_jobs, Tolerances};
use tcvt::batch::GpuSolver;
use tcvt::design::Design;
use tcvt::gpu::layout::{DesignGpu, HertzIn, JobGpu, LubricantIn, TractionIn};
use tcvt::physics::contact::{equivalent_modulus, hertz};
use tcvt::physics::geometry::{cavity_geometry, Attitude};
use tcvt::physics::lubricant::{film_thickness, limiting_shear_stress, ln_viscosity, shear_stress};
use tcvt::physics::traction::{classify, relative_error, traction, ContactState, RuleKind, Traction};
use tcvt::physics::{solve, OperatingPoint, Search, SolverConfig, Status};

/// Write both outputs for inspection and return the path.
fn dump(name: &str, cpu: &impl Debug, gpu: &impl Debug) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("test-output");
    let _ = std::fs::create_dir_all(&dir);
    let path = dir.join(format!("{name}.txt"));
    let _ = std::fs::write(&path, format!("CPU (f64):\n{cpu:#?}\n\nGPU (f32):\n{gpu:#?}\n"));
    path
}

fn rel(cpu: f64, gpu: f64, floor: f64) -> f64 {
    (gpu - cpu).abs() / cpu.abs().max(floor)
}

/// Track the worst relative deviation of named fields.
struct Worst {
    what: String,
    value: f64,
    index: usize,
}

impl Worst {
    fn new() -> Worst {
        Worst {
            what: String::new(),
            value: 0.0,
            index: 0,
        }
    }
    fn add(&mut self, what: &str, index: usize, v: f64) {
        let v = if v.is_nan() { f64::INFINITY } else { v };
        if v > self.value {
            self.value = v;
            self.what = what.to_string();
            self.index = index;
        }
    }
}

#[test]
fn geometry_kernel_matches_cpu() {
    let Some(ctx) = context("geometry_kernel_matches_cpu") else {
        return;
    };
    let (designs, jobs) = random_jobs(4000, 11);
    let table: Vec<DesignGpu> = designs.iter().map(DesignGpu::from_design).collect();
    let gjobs: Vec<JobGpu> = jobs.iter().map(|j| JobGpu::new(j.design, &j.point)).collect();
    let gpu = tcvt::gpu::geometry(&ctx.device, &ctx.queue, &table, &gjobs).expect("geometry kernel");
    let mut cpu = Vec::new();
    let mut worst = Worst::new();
    let mut status_mismatch = Vec::new();
    for (i, (j, g)) in jobs.iter().zip(&gpu).enumerate() {
        let d = &designs[j.design as usize];
        let att = Attitude {
            theta: j.point.theta,
            alpha: j.point.alpha,
            beta: j.point.beta,
        };
        let c = cavity_geometry(d, att);
        match &c {
            Ok(c) => {
                if g.status != 0 {
                    status_mismatch.push(i);
                } else {
                    worst.add("ratio_ideal", i, rel(c.ratio_ideal(), g.ratio_ideal as f64, 0.0));
                    for (name, cc, gc) in [("input", &c.input, &g.input), ("output", &c.output, &g.output)] {
                        worst.add(
                            &format!("{name}.height"),
                            i,
                            rel(cc.height(), gc.height as f64, 0.0),
                        );
                        worst.add(&format!("{name}.zx"), i, rel(cc.z.x, gc.zx as f64, 1.0));
                        worst.add(&format!("{name}.phi"), i, rel(cc.phi, gc.phi as f64, 1.0));
                        worst.add(&format!("{name}.rx"), i, rel(cc.rx, gc.rx as f64, 0.0));
                        worst.add(&format!("{name}.ry"), i, rel(cc.ry, gc.ry as f64, 0.0));
                        worst.add(
                            &format!("{name}.sin_delta"),
                            i,
                            rel(cc.sin_delta, gc.sin_delta as f64, 0.0),
                        );
                    }
                }
            }
            Err(_) => {
                // At the tilt limit f32 rounding may flip the status: allow only there.
                let lim = d.theta_limit();
                if g.status == 0 && (j.point.theta.abs() - lim).abs() > 1e-6 * lim {
                    status_mismatch.push(i);
                }
            }
        }
        cpu.push(c);
    }
    if worst.value > 2e-5 || !status_mismatch.is_empty() {
        let p = dump("geometry", &cpu, &gpu);
        panic!(
            "geometry: worst {} rel {:e} at job {}; status mismatches {:?}; outputs in {}",
            worst.what,
            worst.value,
            worst.index,
            &status_mismatch[..status_mismatch.len().min(10)],
            p.display()
        );
    }
    eprintln!(
        "geometry: worst {} rel {:e} at job {}",
        worst.what, worst.value, worst.index
    );
}

#[test]
fn hertz_kernel_matches_cpu() {
    let Some(ctx) = context("hertz_kernel_matches_cpu") else {
        return;
    };
    let e_prime = equivalent_modulus(210e9, 0.3, 200e9, 0.29);
    let mut inputs = Vec::new();
    let mut cpu = Vec::new();
    for i in 0..=400 {
        let alpha_r = 1.0 + i as f64 * 0.05; // 1 … 21
        for &q in &[50.0, 3e3, 4e4] {
            let rx = 0.01 + 0.00005 * i as f64;
            let ry = alpha_r * rx;
            inputs.push(HertzIn {
                q: q as f32,
                rx: rx as f32,
                ry: ry as f32,
                e_prime: e_prime as f32,
            });
            cpu.push(hertz(q, rx, ry, e_prime));
        }
    }
    let gpu = tcvt::gpu::hertz(&ctx.device, &ctx.queue, &inputs).expect("hertz kernel");
    let mut worst = Worst::new();
    for (i, (c, g)) in cpu.iter().zip(&gpu).enumerate() {
        worst.add("a", i, rel(c.a, g.a as f64, 0.0));
        worst.add("b", i, rel(c.b, g.b as f64, 0.0));
        worst.add("p0", i, rel(c.p0, g.p0 as f64, 0.0));
        worst.add("k", i, rel(c.k, g.k as f64, 0.0));
    }
    if worst.value > 1e-5 {
        let p = dump("hertz", &cpu, &gpu);
        panic!(
            "hertz: worst {} rel {:e} at {}; outputs in {}",
            worst.what,
            worst.value,
            worst.index,
            p.display()
        );
    }
    eprintln!(
        "hertz: worst {} rel {:e} at {}",
        worst.what, worst.value, worst.index
    );
}

#[test]
fn lubricant_kernel_matches_cpu() {
    let Some(ctx) = context("lubricant_kernel_matches_cpu") else {
        return;
    };
    let (designs, _) = random_jobs(40, 5);
    let table: Vec<DesignGpu> = designs.iter().map(DesignGpu::from_design).collect();
    let e_prime = |d: &Design| {
        let m = &d.material;
        equivalent_modulus(
            m.disk_youngs_modulus,
            m.disk_poisson,
            m.roller_youngs_modulus,
            m.roller_poisson,
        )
    };
    let mut inputs = Vec::new();
    let mut cpu = Vec::new();
    let mut n = 0usize;
    for (di, d) in designs.iter().enumerate() {
        for ip in 0..30 {
            let p = ip as f64 * 1e8; // 0 … 2.9 GPa
            for &v in &[1e-9, 1e-6, 1e-4, 1e-2, 1.0] {
                n += 1;
                let h = 1e-8 * (1.0 + (n % 50) as f64);
                let vf = 2.0 + (n % 37) as f64;
                let rx = 0.005 + 1e-4 * (n % 100) as f64;
                let q = 100.0 + 97.0 * (n % 200) as f64;
                let k = 1.0 + 0.05 * (n % 120) as f64;
                let l = &d.lubricant;
                inputs.push(LubricantIn {
                    design: di as u32,
                    p: p as f32,
                    v: v as f32,
                    h: h as f32,
                    vf: vf as f32,
                    rx: rx as f32,
                    q: q as f32,
                    k: k as f32,
                });
                cpu.push((
                    ln_viscosity(l, p),
                    limiting_shear_stress(l, p),
                    shear_stress(l, p, v, h),
                    film_thickness(l, vf, rx, q, e_prime(d), k),
                ));
            }
        }
    }
    let gpu = tcvt::gpu::lubricant(&ctx.device, &ctx.queue, &table, &inputs).expect("lubricant kernel");
    let mut worst = Worst::new();
    for (i, (c, g)) in cpu.iter().zip(&gpu).enumerate() {
        worst.add(
            "ln_viscosity (abs)",
            i,
            (c.0 - g.ln_viscosity as f64).abs() / 10.0,
        );
        worst.add(
            "limiting_shear_stress",
            i,
            rel(c.1, g.limiting_shear_stress as f64, 0.0),
        );
        worst.add("shear_stress", i, rel(c.2, g.shear_stress as f64, 1e-30));
        worst.add("film_thickness", i, rel(c.3, g.film_thickness as f64, 0.0));
        assert!(g.viscosity.is_finite(), "viscosity overflowed at {i}");
    }
    if worst.value > 2e-5 {
        let p = dump("lubricant", &cpu, &gpu);
        panic!(
            "lubricant: worst {} {:e} at {}; outputs in {}",
            worst.what,
            worst.value,
            worst.index,
            p.display()
        );
    }
    eprintln!(
        "lubricant: worst {} {:e} at {}",
        worst.what, worst.value, worst.index
    );
}

/// Contact states as the solver meets them: the converged contacts of CPU solves, plus
/// the same states at other slips (bracket walk) so all three rules are exercised.
fn traction_states(designs: &[Design], n: usize) -> Vec<(u32, ContactState)> {
    let (ds, jobs) = random_jobs(n, 21);
    assert_eq!(ds.len(), designs.len());
    let cfg = SolverConfig::default();
    let mut out = Vec::new();
    for j in &jobs {
        let r = solve(&designs[j.design as usize], &j.point, &cfg);
        if r.status != Status::Ok {
            continue;
        }
        for c in [&r.input, &r.output] {
            for &f in &[1.0, 0.0, 5.0, 40.0, -3.0] {
                out.push((
                    j.design,
                    ContactState {
                        v_slip: c.v_slip * f + if f == 0.0 { 1e-3 } else { 0.0 },
                        ..c.state()
                    },
                ));
            }
        }
    }
    out
}

#[test]
fn traction_kernel_matches_cpu() {
    let Some(ctx) = context("traction_kernel_matches_cpu") else {
        return;
    };
    let (designs, _) = random_jobs(300, 21);
    let states = traction_states(&designs, 300);
    let table: Vec<DesignGpu> = designs.iter().map(DesignGpu::from_design).collect();
    let cfg = SolverConfig::default();
    let inputs: Vec<TractionIn> = states
        .iter()
        .map(|(d, s)| TractionIn::from_state(*d, s))
        .collect();
    let gpu =
        tcvt::gpu::traction(&ctx.device, &ctx.queue, &table, &inputs, &cfg.rule).expect("traction kernel");
    let mut worst = Worst::new();
    let mut cpu = Vec::new();
    let mut kinds = [0usize; 4];
    for (i, ((d, s), g)) in states.iter().zip(&gpu).enumerate() {
        let t = traction(&designs[*d as usize].lubricant, s, &cfg.rule);
        let kind = classify(s).0;
        kinds[match kind {
            RuleKind::Rest => 0,
            RuleKind::Inside => 1,
            RuleKind::Outside => 2,
            RuleKind::Far => 3,
        }] += 1;
        // The metric of the convergence tests, the README and `tcvt bench`:
        // |ΔF| / capacity and |ΔM| / (capacity · max(a, b)), the worse of the two.
        let gt = Traction {
            fx: g.fx as f64,
            fy: g.fy as f64,
            mz: g.mz as f64,
        };
        worst.add(
            "relative_error",
            i,
            relative_error(&designs[*d as usize].lubricant, &gt, &t, s),
        );
        cpu.push((kind, t));
    }
    assert!(kinds[1] > 0 && kinds[2] > 0 && kinds[3] > 0, "rule mix {kinds:?}");
    // The draw's elongated contacts take the refined rays on both backends (Rule::for_contact).
    let refined = states
        .iter()
        .filter(|(_, s)| s.a.max(s.b) / s.a.min(s.b) >= 4.0)
        .count();
    assert!(refined > 10, "{refined} elongated contacts in the draw");
    if worst.value > 2e-5 {
        let p = dump("traction", &cpu, &gpu);
        panic!(
            "traction: worst {} {:e} (of the capacity) at {}; rules {:?}; outputs in {}",
            worst.what,
            worst.value,
            worst.index,
            kinds,
            p.display()
        );
    }
    eprintln!(
        "traction: {} integrals, rules (rest, inside, outside, far) {:?}, worst {} {:e} at {}",
        states.len(),
        kinds,
        worst.what,
        worst.value,
        worst.index
    );
}

#[test]
fn full_solve_matches_cpu_on_10k_points() {
    let Some(ctx) = context("full_solve_matches_cpu_on_10k_points") else {
        return;
    };
    // The default rule: with a coarse rule the edge-graded quadrature's own error is large
    // and its f32/f64 node placements differ, which swamps the comparison (measured: 32 x 12
    // gives efficiency deviations of 2.5e-3). The 10,000 CPU reference solves dominate the
    // runtime (about 75 s on 2 shared cores, the GPU part about 50 s on lavapipe).
    let cfg = SolverConfig::default();
    let solver = GpuSolver::new(ctx).expect("GPU solver");
    let (designs, jobs) = random_jobs(10_000, 2026);
    let cpu = solve_cpu(&designs, &jobs, &cfg);
    let gpu = solver.solve(&designs, &jobs, &cfg).expect("GPU solve");
    let report = compare(&designs, &jobs, &cpu, &gpu, &cfg, &Tolerances::default());
    eprintln!("{}", report.summary());
    fail_with_worst_rows("full_solve", &report, &jobs, &cpu, &gpu);
    // Issue 9: statuses equal on all 10,000 points (no boundary allowance used), and the
    // ratio with a 0.5x margin over its points judged well-conditioned on the CPU alone
    // (measured 0.25x on this seed; docs/gpu.md, "Validation").
    assert_eq!(
        report.status_agree,
        report.points,
        "status disagreements: {:?}",
        &report.disagreements[..report.disagreements.len().min(10)]
    );
    let ratio = report
        .worst
        .iter()
        .find(|w| w.output == "ratio")
        .expect("ratio compared");
    let over = ratio.max_over_tolerance.expect("the ratio is gated");
    assert!(
        over <= 0.5,
        "ratio: worst {over:.3}x its tolerance at job {:?} (cpu {:e}, gpu {:e}): no 0.5x margin",
        ratio.worst_index,
        ratio.cpu_at_worst,
        ratio.gpu_at_worst
    );
}

#[test]
fn guided_and_bracketed_searches_match_cpu() {
    let Some(ctx) = context("guided_and_bracketed_searches_match_cpu") else {
        return;
    };
    // Two of the kernel's balance searches (gpu::GpuSearch), each against the CPU on the same
    // search: the cold guided one (`Search::Guided`) and the bracketed one
    // (`Search::Bracketed`, the search before issue 9), on the same points: both within the full solve's
    // tolerances, and the guided search with at most 0.8 of the bracketed one's traction
    // evaluations per solve (measured on tcvt validate's 10,000 points: 9.2 against 14.5).
    // The old kernel ran the bracketed search whatever the configuration said, so its two
    // counts were equal.
    let solver = GpuSolver::new(ctx).expect("GPU solver");
    let (designs, jobs) = random_jobs(2_000, 2028);
    let guided = SolverConfig {
        search: Search::Guided,
        ..Default::default()
    };
    let bracketed = SolverConfig {
        search: Search::Bracketed,
        ..Default::default()
    };
    let mut per_solve = Vec::new();
    for (name, cfg) in [("guided", &guided), ("bracketed", &bracketed)] {
        let cpu = solve_cpu(&designs, &jobs, cfg);
        let gpu = solver.solve(&designs, &jobs, cfg).expect("GPU solve");
        let report = compare(&designs, &jobs, &cpu, &gpu, cfg, &Tolerances::default());
        eprintln!("{name}: {}", report.summary());
        fail_with_worst_rows(&format!("search_{name}"), &report, &jobs, &cpu, &gpu);
        let ok: Vec<_> = gpu.iter().filter(|r| r.status == Status::Ok).copied().collect();
        assert!(ok.len() > jobs.len() / 2, "{name}: only {} points ok", ok.len());
        per_solve.push(tcvt::batch::evaluations_per_solve(&ok));
    }
    let (g, b) = (per_solve[0], per_solve[1]);
    eprintln!("GPU evaluations per ok solve: guided {g:.2}, bracketed {b:.2}");
    assert!(
        g <= 0.8 * b,
        "guided search: {g:.2} evaluations per solve, bracketed {b:.2} (want ≤ 0.8×)"
    );
}

#[test]
fn newton_search_matches_guided_in_fewer_evaluations() {
    let Some(ctx) = context("newton_search_matches_guided_in_fewer_evaluations") else {
        return;
    };
    // The kernel's Newton search (`GpuSearch::Newton`, the step pass with the traction's
    // slip-derivative; what `Search::Newton`, the default, runs on the GPU) against its guided
    // search on the same points: statuses equal, the outputs within the full solve's f32
    // tolerances of the guided rows (conditioning judged on the CPU, as against the CPU), and
    // fewer traction evaluations per ok solve, node-weighted (measured on these points: 4.39
    // full-rule ones and the coarse pass's, against 10.53; 8.05 on the full rule alone
    // before the coarse pass).
    let newton = SolverConfig::default();
    assert_eq!(
        tcvt::gpu::GpuSearch::of(newton.search),
        tcvt::gpu::GpuSearch::Newton
    );
    let guided = SolverConfig {
        search: Search::Guided,
        ..Default::default()
    };
    let solver = GpuSolver::new(ctx).expect("GPU solver");
    let (designs, jobs) = random_jobs(2_000, 2029);
    let g = solver.solve(&designs, &jobs, &guided).expect("GPU guided solve");
    let n = solver.solve(&designs, &jobs, &newton).expect("GPU Newton solve");
    let report = compare(&designs, &jobs, &g, &n, &newton, &Tolerances::default());
    eprintln!("newton vs guided (GPU): {}", report.summary());
    fail_with_worst_rows("newton_vs_guided", &report, &jobs, &g, &n);
    assert_eq!(
        report.status_agree,
        report.points,
        "status disagreements: {:?}",
        &report.disagreements[..report.disagreements.len().min(10)]
    );
    let ok = |rows: &[tcvt::CavityResult]| -> Vec<tcvt::CavityResult> {
        rows.iter().filter(|r| r.status == Status::Ok).copied().collect()
    };
    let (eg, en) = (
        tcvt::batch::evaluations_per_solve(&ok(&g)),
        tcvt::batch::evaluations_per_solve(&ok(&n)),
    );
    assert!(ok(&n).len() > jobs.len() / 2, "only {} points ok", ok(&n).len());
    // The coarse first phase ran (GpuSolver::solve's coarse pass; the guided search has none)
    // and, counting a coarse integral by its nodes, the whole cost stays below guided's.
    let coarse = tcvt::batch::coarse_evaluations_per_solve(&ok(&n));
    assert_eq!(tcvt::batch::coarse_evaluations_per_solve(&ok(&g)), 0.0);
    let quarter = newton
        .coarse_rule
        .as_ref()
        .expect("the default has a coarse rule")
        .nodes() as f64
        / newton.rule.nodes() as f64;
    eprintln!(
        "GPU evaluations per ok solve: newton {en:.2} + {coarse:.2} on the coarse rule \
         ({:.2} node-weighted), guided {eg:.2}",
        en + quarter * coarse
    );
    assert!(
        coarse > 1.0,
        "the coarse pass did not run: {coarse:.2} per ok solve"
    );
    assert!(
        en + quarter * coarse <= 0.85 * eg,
        "newton search: {en:.2} + {coarse:.2} coarse evaluations per ok solve, guided {eg:.2} \
         (want ≤ 0.85× node-weighted)"
    );
}

#[test]
fn search_figures_time_each_search_on_its_own_rows() {
    let Some(ctx) = context("search_figures_time_each_search_on_its_own_rows") else {
        return;
    };
    // `batch::search_figures` (the GPU searches' figures for `tcvt bench`): one figure per
    // search asked, in order, each one's evaluation counts those of a plain solve of the same
    // batch on that search (the kernel is deterministic), a finite positive rate.
    let solver = GpuSolver::new(ctx).expect("GPU solver");
    let (designs, jobs) = random_jobs(256, 2030);
    let cfg = SolverConfig::default();
    let searches = [Search::Newton, Search::Guided];
    let figs = tcvt::batch::search_figures(&solver, &designs, &jobs, &cfg, &searches, 1).expect("figures");
    assert_eq!(figs.iter().map(|f| f.search).collect::<Vec<_>>(), searches);
    for f in &figs {
        let rows = solver
            .solve(
                &designs,
                &jobs,
                &SolverConfig {
                    search: f.search,
                    ..cfg.clone()
                },
            )
            .expect("GPU solve");
        assert_eq!(
            f.evaluations_per_solve,
            tcvt::batch::evaluations_per_solve(&rows),
            "{f:?}"
        );
        assert!(f.solves_per_s.is_finite() && f.solves_per_s > 0.0, "{f:?}");
    }
    assert!(
        figs[0].evaluations_per_ok_solve < figs[1].evaluations_per_ok_solve,
        "{figs:?}"
    );
}

#[test]
fn reversed_solve_matches_cpu() {
    let Some(ctx) = context("reversed_solve_matches_cpu") else {
        return;
    };
    // The random points of the 10k test with the torque reversed (the output disk driving):
    // the same tolerances, statuses equal up to the same boundary allowance.
    let cfg = SolverConfig::default();
    let solver = GpuSolver::new(ctx).expect("GPU solver");
    let (designs, mut jobs) = random_jobs(2_000, 2027);
    for j in &mut jobs {
        j.point.input_torque = -j.point.input_torque;
    }
    let cpu = solve_cpu(&designs, &jobs, &cfg);
    let gpu = solver.solve(&designs, &jobs, &cfg).expect("GPU solve");
    let ok = cpu.iter().filter(|r| r.status == Status::Ok).count();
    assert!(ok > jobs.len() / 2, "only {ok} reversed points ok on the CPU");
    assert!(
        cpu.iter()
            .filter(|r| r.status == Status::Ok)
            .all(|r| r.input_torque < 0.0),
        "a reversed point came back forward"
    );
    let report = compare(&designs, &jobs, &cpu, &gpu, &cfg, &Tolerances::default());
    eprintln!("reversed: {ok} ok; {}", report.summary());
    fail_with_worst_rows("reversed_solve", &report, &jobs, &cpu, &gpu);
}

/// Panic with the report's failures when it did not pass, after dumping the worst rows and
/// the first status disagreements of both backends to `test-output/NAME.txt`.
fn fail_with_worst_rows(
    name: &str,
    report: &tcvt::batch::validate::Report,
    jobs: &[tcvt::batch::Job],
    cpu: &[tcvt::CavityResult],
    gpu: &[tcvt::CavityResult],
) {
    if report.pass {
        return;
    }
    let idx: Vec<usize> = report
        .worst
        .iter()
        .filter_map(|w| w.worst_index)
        .chain(report.disagreements.iter().map(|d| d.index).take(20))
        .collect();
    let pick = |rows: &[tcvt::CavityResult]| -> Vec<(usize, OperatingPoint, tcvt::CavityResult)> {
        idx.iter().map(|&i| (i, jobs[i].point, rows[i])).collect()
    };
    let p = dump(name, &pick(cpu), &pick(gpu));
    panic!("{name}: {:?}; worst rows in {}", report.failures, p.display());
}
