//! `tcvt bench`: cavity solves per second and traction integrals per second on the CPU
//! (one thread, all threads; f64) and the GPU (f32), side by side with their ratios, plus
//! the traction rule's accuracy and a roofline estimate for the adapter.
//!
//! Roofline: the traction integrand costs, per node, `TRANSCENDENTALS_PER_NODE`
//! exp/log-class operations (shear_stress: pow = log2 + exp2, log|V|, log(τ_L H),
//! exp(ln x), the exp inside expm1; the edge map: sinh, cosh; one sqrt not counted). The
//! adapter's rate of such operations is *measured* with the `roofline` kernel (independent
//! exp2/log2 chains); the GPU traction kernel's nodes/s × that count over the measured rate
//! is its fraction of the transcendental-bound roofline.
//!
//! Launches: µs per vehicle step on one thread for the paper's case c (motor on the
//! driveshaft, 501 steps of 0.05 s) on the cavity map and on the exact model (a cavity solve
//! per step iteration), and the map's own cost per design (its batch solves, one thread) —
//! the same figures as `cargo bench --bench vehicle`; and a whole WLTC class 3b on a ready map.

use anyhow::{Context, Result};
use clap::Args;
use rayon::prelude::*;
use std::time::Instant;
use tcvt::batch::{solve_cpu, solve_cpu_serial, Job, Solver};
use tcvt::design::{Design, Lubricant};
use tcvt::gpu::layout::{DesignGpu, TractionIn};
use tcvt::gpu::{GpuContext, Kernel, KernelPipeline, ROOFLINE_TRANSCENDENTALS_PER_ITEM};
use tcvt::physics::traction::{
    relative_error, traction, traction_reference, traction_scalar, ContactState, Rule, Traction,
};
use tcvt::physics::traction_simd;
use tcvt::physics::{OperatingPoint, SolverConfig, Status};
use tcvt::vehicle::launch::{launch_cost, CavityModel, LaunchCase, LaunchCost};
use tcvt::vehicle::{Placement, Profile};

/// exp/log-class operations per traction node (see the module doc).
pub const TRANSCENDENTALS_PER_NODE: f64 = 8.0;

#[derive(Debug, Args)]
pub struct BenchArgs {
    /// Print one JSON object instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Seconds to spend per CPU measurement (the default run stays well under 30 s).
    #[arg(long, default_value_t = 1.0)]
    pub seconds: f64,
}

/// Realistic operating points of the paper's design: tilt, torque and speed spread over
/// the ratio range, all solved `ok` on the CPU.
fn bench_jobs(n: usize) -> Vec<Job> {
    (0..n)
        .map(|i| {
            let f = i as f64 / n.max(1) as f64;
            Job {
                design: 0,
                point: OperatingPoint {
                    theta: (-0.5 + f) * 0.9,
                    alpha: 0.0005 * ((i % 7) as f64 - 3.0) / 3.0,
                    beta: 0.0005 * ((i % 5) as f64 - 2.0) / 2.0,
                    input_speed: 100.0 + 400.0 * ((i * 37) % 101) as f64 / 100.0,
                    input_torque: 20.0 + 100.0 * ((i * 53) % 103) as f64 / 102.0,
                },
            }
        })
        .collect()
}

/// One-thread launch costs of the paper's case c (501 steps of 0.05 s) on both cavity
/// models: the whole launch, so the exact model's figure covers the hand-over and the
/// engine-alone phase as the map's does.
fn launch_figures() -> Result<(LaunchCost, LaunchCost, LaunchCost)> {
    let case = |cavity: CavityModel| LaunchCase {
        cavity,
        ..LaunchCase::paper(Placement::P3Driveshaft)
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .context("a one-thread pool")?;
    let solver = Solver::cpu();
    pool.install(|| {
        let map = launch_cost(&solver, &case(CavityModel::Map)).context("the map launch")?;
        let exact = launch_cost(&solver, &case(CavityModel::Exact)).context("the exact launch")?;
        // A whole WLTC class 3b (1,801 steps of 1 s) at p4_wheels on its (ready) map.
        let wltc = LaunchCase {
            profile: Profile::cycle("wltc_3b")?,
            dt: 1.0,
            cavity: CavityModel::Map,
            ..LaunchCase::paper(Placement::P4Wheels)
        };
        let wltc = launch_cost(&solver, &wltc).context("the WLTC run")?;
        Ok((map, exact, wltc))
    })
}

fn rate(count: usize, seconds: f64) -> f64 {
    count as f64 / seconds.max(1e-12)
}

/// Repeat `f` (doing `per_call` items) until `budget` seconds passed; items/s.
fn measure(budget: f64, per_call: usize, mut f: impl FnMut()) -> f64 {
    let t = Instant::now();
    let mut calls = 0usize;
    loop {
        f();
        calls += 1;
        let e = t.elapsed().as_secs_f64();
        if e >= budget {
            return rate(calls * per_call, e);
        }
    }
}

fn ratio(a: Option<f64>, b: Option<f64>) -> Option<f64> {
    match (a, b) {
        (Some(a), Some(b)) if b > 0.0 => Some(a / b),
        _ => None,
    }
}

fn fmt(v: Option<f64>) -> String {
    v.map_or("-".into(), |v| format!("{v:.4e}"))
}

/// What the CPU figures are measured on: contact states as the solver meets them, a sample
/// of them and its converged references (the accuracy check of both backends).
struct States {
    states: Vec<ContactState>,
    /// Indices into `states` of the accuracy sample.
    sample: Vec<usize>,
    /// `traction_reference` of each sample state.
    refs: Vec<Traction>,
}

impl States {
    fn solve(designs: &[Design], cfg: &SolverConfig) -> Result<States> {
        let rows = solve_cpu(designs, &bench_jobs(64), cfg);
        let mut states: Vec<ContactState> = Vec::new();
        for r in rows.iter().filter(|r| r.status == Status::Ok) {
            for c in [&r.input, &r.output] {
                states.push(c.state());
            }
        }
        anyhow::ensure!(!states.is_empty(), "no benchmark state solved ok");
        let lub = &designs[0].lubricant;
        let sample: Vec<usize> = (0..states.len()).step_by((states.len() / 8).max(1)).collect();
        let refs = sample
            .par_iter()
            .map(|&i| traction_reference(lub, &states[i]))
            .collect();
        Ok(States { states, sample, refs })
    }

    /// Worst `relative_error` over the sample of `integral(state index)`.
    fn worst_error(&self, lub: &Lubricant, integral: impl Fn(usize) -> Traction) -> f64 {
        self.sample
            .iter()
            .zip(&self.refs)
            .map(|(&i, r)| relative_error(lub, &integral(i), r, &self.states[i]))
            .fold(0.0, f64::max)
    }
}

/// The CPU path (f64): accuracy of the default rule, integrals/s, traction nodes/s (the
/// dispatched SIMD path and the scalar reference, one thread) and solves/s.
struct CpuFigures {
    /// Mean nodes an integral evaluates on the bench's states (SIMD path).
    nodes_evaluated: f64,
    integral_rel_error: f64,
    traction_path: &'static str,
    nodes_1: f64,
    nodes_all: f64,
    scalar_nodes_1: f64,
    /// The integrand alone on `traction_simd::peer_nodes` (numpy_peer.py's work), one thread.
    integrand_1: f64,
    integrals_1: f64,
    integrals_all: f64,
    solves_1: f64,
    solves_all: f64,
    /// Mean traction evaluations per cavity solve over the solve benchmark's points, and
    /// those on the coarse rule (`SolverConfig::coarse_rule`).
    evaluations_per_solve: f64,
    coarse_evaluations_per_solve: f64,
    /// Integrals/s with the slip rate (`traction_rate`, the Newton search's evaluation), one
    /// thread, on the same states.
    rate_integrals_1: f64,
    /// Solves/s and evaluations per solve of the derivative-free guided search on the same
    /// points, one thread, for the in-run ratio.
    guided_solves_1: f64,
    guided_evaluations_per_solve: f64,
}

fn cpu_figures(designs: &[Design], cfg: &SolverConfig, st: &States, budget: f64) -> CpuFigures {
    let lub = &designs[0].lubricant;
    let rule = &cfg.rule;
    let states = &st.states;
    let integral_rel_error = st.worst_error(lub, |i| traction(lub, &states[i], rule));
    let integrals_1 = measure(budget, states.len(), || {
        for s in states {
            std::hint::black_box(traction(lub, s, rule));
        }
    });
    // The nodes an integral actually evaluates on these states (the rule's nominal count
    // times its panels, band nodes and refined rays), on the SIMD path.
    let before = traction_simd::nodes_on_this_thread();
    for s in states {
        std::hint::black_box(traction(lub, s, rule));
    }
    let nodes_evaluated = (traction_simd::nodes_on_this_thread() - before) as f64 / states.len() as f64;
    let integrals_all = measure(budget, states.len() * 8, || {
        let v: Vec<_> = (0..states.len() * 8)
            .into_par_iter()
            .map(|i| traction(lub, &states[i % states.len()], rule))
            .collect();
        std::hint::black_box(v);
    });
    // `traction` runs the dispatched SIMD path, so its integrals/s are the path's nodes/s
    // over the rule's nodes; the scalar reference is timed the same way.
    let level = traction_simd::dispatch_level();
    let n = rule.nodes() as f64;
    let (nodes_1, nodes_all) = (integrals_1 * n, integrals_all * n);
    let scalar_nodes_1 = n * measure(budget, states.len(), || {
        for s in states {
            std::hint::black_box(traction_scalar(lub, s, rule));
        }
    });
    let (pp, pv, pw) = traction_simd::peer_nodes();
    let film = tcvt::physics::traction::ContactState::example().film;
    let integrand_1 = measure(budget, pp.len(), || {
        std::hint::black_box(traction_simd::integrand_sum(lub, film, &pp, &pv, &pw));
    });
    let slip_rate = tcvt::physics::traction::StateRate {
        v_slip: 1.0,
        v_side: 0.3,
        omega_spin: 20.0,
        ln_film: -0.3,
    };
    let rate_integrals_1 = measure(budget, states.len(), || {
        for s in states {
            std::hint::black_box(tcvt::physics::traction::traction_rate(lub, s, &slip_rate, rule));
        }
    });
    let solve_jobs = bench_jobs(32);
    let guided = SolverConfig {
        search: tcvt::physics::Search::Guided,
        ..cfg.clone()
    };
    let guided_solves_1 = measure(budget, solve_jobs.len(), || {
        std::hint::black_box(solve_cpu_serial(designs, &solve_jobs, &guided));
    });
    let guided_evaluations_per_solve = tcvt::batch::mean_evaluations(designs, &solve_jobs, &guided);
    let solves_1 = measure(budget, solve_jobs.len(), || {
        std::hint::black_box(solve_cpu_serial(designs, &solve_jobs, cfg));
    });
    let solve_jobs_all = bench_jobs(32 * rayon::current_num_threads());
    let solves_all = measure(budget, solve_jobs_all.len(), || {
        std::hint::black_box(solve_cpu(designs, &solve_jobs_all, cfg));
    });
    let rows = solve_cpu(designs, &solve_jobs, cfg);
    let evaluations_per_solve = tcvt::batch::evaluations_per_solve(&rows);
    let coarse_evaluations_per_solve = tcvt::batch::coarse_evaluations_per_solve(&rows);
    CpuFigures {
        nodes_evaluated,
        evaluations_per_solve,
        coarse_evaluations_per_solve,
        rate_integrals_1,
        guided_solves_1,
        guided_evaluations_per_solve,
        integral_rel_error,
        traction_path: level.map_or("scalar", traction_simd::Level::name),
        nodes_1,
        nodes_all,
        scalar_nodes_1,
        integrand_1,
        integrals_1,
        integrals_all,
        solves_1,
        solves_all,
    }
}

/// The GPU path (f32), all `None` without an adapter (`note` says why).
#[derive(Default)]
struct GpuFigures {
    adapter: Option<String>,
    note: Option<String>,
    integral_rel_error: Option<f64>,
    integrals: Option<f64>,
    solves: Option<f64>,
    /// Mean traction evaluations per solve over the GPU's timed points, and the CPU's over
    /// the same points (f32 tolerances are met sooner).
    evaluations_per_solve: Option<f64>,
    coarse_evaluations_per_solve: Option<f64>,
    cpu_evaluations_same_points: Option<f64>,
    /// The GPU's Newton search (the default) against its guided one, interleaved on the
    /// same points (`batch::search_figures`): solves/s of each, evaluations per guided solve.
    newton_solves: Option<f64>,
    guided_solves: Option<f64>,
    guided_evaluations_per_solve: Option<f64>,
    roofline_rate: Option<f64>,
    roofline_fraction: Option<f64>,
}

/// Cavity solves the GPU figure times (one batch).
const GPU_SOLVE_POINTS: usize = 2048;

fn gpu_figures(designs: &[Design], cfg: &SolverConfig, st: &States) -> Result<GpuFigures> {
    let ctx = match GpuContext::new() {
        Err(e) => {
            return Ok(GpuFigures {
                note: Some(format!("no GPU adapter: {e}")),
                ..Default::default()
            })
        }
        Ok(ctx) => ctx,
    };
    let mut g = GpuFigures {
        adapter: Some(format!(
            "{} ({}, {})",
            ctx.summary.name, ctx.summary.backend, ctx.summary.device_type
        )),
        ..Default::default()
    };
    let rule = &cfg.rule;
    let (dev, q) = (&ctx.device, &ctx.queue);
    let table: Vec<DesignGpu> = designs.iter().map(DesignGpu::from_design).collect();
    let kp = KernelPipeline::new(dev, Kernel::Traction).context("traction kernel")?;
    let n_int = 8192usize;
    let states = &st.states;
    let inputs: Vec<TractionIn> = (0..n_int)
        .map(|i| TractionIn::from_state(0, &states[i % states.len()]))
        .collect();
    // Warm-up (also the accuracy sample), then one timed dispatch.
    let out = tcvt::gpu::traction_with(dev, q, &kp, &table, &inputs[..states.len()], rule)?;
    g.integral_rel_error = Some(st.worst_error(&designs[0].lubricant, |i| Traction {
        fx: out[i].fx as f64,
        fy: out[i].fy as f64,
        mz: out[i].mz as f64,
    }));
    let t = Instant::now();
    std::hint::black_box(tcvt::gpu::traction_with(dev, q, &kp, &table, &inputs, rule)?);
    let integrals = rate(n_int, t.elapsed().as_secs_f64());
    g.integrals = Some(integrals);

    let solver = Solver::gpu(ctx).context("GPU solver")?;
    let gjobs = bench_jobs(GPU_SOLVE_POINTS);
    std::hint::black_box(solver.solve(designs, &gjobs[..64])?);
    let t = Instant::now();
    let rows = std::hint::black_box(solver.solve(designs, &gjobs)?);
    g.solves = Some(rate(gjobs.len(), t.elapsed().as_secs_f64()));
    g.evaluations_per_solve = Some(tcvt::batch::evaluations_per_solve(&rows));
    g.coarse_evaluations_per_solve = Some(tcvt::batch::coarse_evaluations_per_solve(&rows));
    g.cpu_evaluations_same_points = Some(tcvt::batch::mean_evaluations(designs, &gjobs, cfg));
    if let tcvt::batch::Backend::Gpu(gs) = solver.backend() {
        use tcvt::physics::Search;
        let figs =
            tcvt::batch::search_figures(gs, designs, &gjobs, cfg, &[Search::Newton, Search::Guided], 2)?;
        g.newton_solves = Some(figs[0].solves_per_s);
        g.guided_solves = Some(figs[1].solves_per_s);
        g.guided_evaluations_per_solve = Some(figs[1].evaluations_per_solve);

        let (dev, q) = (&gs.ctx.device, &gs.ctx.queue);
        let rk = KernelPipeline::new(dev, Kernel::Roofline).context("roofline kernel")?;
        let n = 65536usize;
        tcvt::gpu::roofline(dev, q, &rk, 1024)?;
        let t = Instant::now();
        std::hint::black_box(tcvt::gpu::roofline(dev, q, &rk, n)?);
        let r = n as f64 * ROOFLINE_TRANSCENDENTALS_PER_ITEM / t.elapsed().as_secs_f64();
        g.roofline_rate = Some(r);
        g.roofline_fraction = Some(integrals * rule.nodes() as f64 * TRANSCENDENTALS_PER_NODE / r);
    }
    Ok(g)
}

/// Everything `tcvt bench` measured, in one run.
struct Report {
    rule: Rule,
    cpu: CpuFigures,
    gpu: GpuFigures,
    launch_map: LaunchCost,
    launch_exact: LaunchCost,
    wltc: LaunchCost,
}

impl Report {
    fn measure(args: &BenchArgs) -> Result<Report> {
        let designs = [Design::default()];
        let cfg = SolverConfig::default();
        let states = States::solve(&designs, &cfg)?;
        let cpu = cpu_figures(&designs, &cfg, &states, args.seconds);
        let gpu = gpu_figures(&designs, &cfg, &states)?;
        let (launch_map, launch_exact, wltc) = launch_figures()?;
        Ok(Report {
            rule: cfg.rule,
            cpu,
            gpu,
            launch_map,
            launch_exact,
            wltc,
        })
    }

    fn json(&self) -> serde_json::Value {
        let (c, g, rule) = (&self.cpu, &self.gpu, &self.rule);
        let (lmap, lexact) = (&self.launch_map, &self.launch_exact);
        serde_json::json!({
            "adapter": g.adapter,
            "gpu_note": g.note,
            "cpu_threads": rayon::current_num_threads(),
            "nodes_per_integral": rule.nodes(),
            "rule": format!("{} x {}", rule.n_angle, rule.n_radial),
            "integral_rel_error": c.integral_rel_error,
            "gpu_integral_rel_error": g.integral_rel_error,
            "integral_error_reference": "traction_reference (1024 x 256), physics::traction::relative_error (|ΔF| / capacity, |ΔM| / (capacity · max(a, b))), as the README and the convergence tests",
            "traction_path": c.traction_path,
            "cpu1_nodes_per_s": c.nodes_1,
            "cpu_all_nodes_per_s": c.nodes_all,
            "cpu1_scalar_nodes_per_s": c.scalar_nodes_1,
            "cpu1_integrand_per_s": c.integrand_1,
            "simd_over_scalar_nodes": c.nodes_1 / c.scalar_nodes_1.max(1e-300),
            "cpu1_integrals_per_s": c.integrals_1,
            "cpu_all_integrals_per_s": c.integrals_all,
            "gpu_integrals_per_s": g.integrals,
            "cpu1_solves_per_s": c.solves_1,
            "cpu_all_solves_per_s": c.solves_all,
            "gpu_solves_per_s": g.solves,
            "gpu_evaluations_per_solve": g.evaluations_per_solve,
            "gpu_coarse_evaluations_per_solve": g.coarse_evaluations_per_solve,
            "gpu_guided_solves_per_s": g.guided_solves,
            "gpu_guided_evaluations_per_solve": g.guided_evaluations_per_solve,
            "gpu_newton_over_guided_solves": ratio(g.newton_solves, g.guided_solves),
            "cpu_evaluations_per_solve_on_gpu_points": g.cpu_evaluations_same_points,
            "evaluations_per_solve": c.evaluations_per_solve,
            "nodes_evaluated_per_integral": c.nodes_evaluated,
            "cpu1_nodes_evaluated_per_s": c.integrals_1 * c.nodes_evaluated,
            "coarse_evaluations_per_solve": c.coarse_evaluations_per_solve,
            "cpu1_rate_integrals_per_s": c.rate_integrals_1,
            "cpu1_guided_solves_per_s": c.guided_solves_1,
            "guided_evaluations_per_solve": c.guided_evaluations_per_solve,
            "cpu1_newton_over_guided_solves": c.solves_1 / c.guided_solves_1,
            "launch_exact_evaluations_per_solve": lexact.cavity_evaluations as f64 / lexact.cavity_solves.max(1) as f64,
            "gpu_over_cpu_all_integrals": ratio(g.integrals, Some(c.integrals_all)),
            "gpu_over_cpu_all_solves": ratio(g.solves, Some(c.solves_all)),
            "cpu_all_over_cpu1_solves": ratio(Some(c.solves_all), Some(c.solves_1)),
            "roofline_transcendentals_per_node": TRANSCENDENTALS_PER_NODE,
            "roofline_measured_transcendentals_per_s": g.roofline_rate,
            "roofline_fraction": g.roofline_fraction,
            "launch_case": "paper case c (p3_driveshaft), dt 0.05 s, CPU 1 thread",
            "launch_map_steps": lmap.steps,
            "launch_map_us_per_step": lmap.us_per_step,
            "launch_exact_steps": lexact.steps,
            "launch_exact_us_per_step": lexact.us_per_step,
            "launch_exact_solves_per_step": lexact.cavity_solves as f64 / lexact.steps.max(1) as f64,
            "map_build_s_per_design": lmap.map_seconds,
            "map_solves_per_design": lmap.map_solves,
            "wltc_case": "WLTC class 3b, p4_wheels, dt 1 s, on a ready map, CPU 1 thread",
            "wltc_steps": self.wltc.steps,
            "wltc_step_seconds": self.wltc.step_seconds,
            "wltc_us_per_step": self.wltc.us_per_step,
        })
    }

    fn print_table(&self) {
        let (c, g, rule) = (&self.cpu, &self.gpu, &self.rule);
        let (lmap, lexact) = (&self.launch_map, &self.launch_exact);
        let (cpu1_i, cpua_i) = (Some(c.integrals_1), Some(c.integrals_all));
        let (cpu1_s, cpua_s) = (Some(c.solves_1), Some(c.solves_all));
        println!(
            "adapter: {}",
            g.adapter
                .clone()
                .unwrap_or_else(|| g.note.clone().unwrap_or_default())
        );
        println!(
            "rule {} x {} = {} nodes/integral; error vs converged reference (of capacity): cpu {:.2e}, gpu {}",
            rule.n_angle,
            rule.n_radial,
            rule.nodes(),
            c.integral_rel_error,
            fmt(g.integral_rel_error)
        );
        let row =
            |what: &str, a: String, b: String, c: String| println!("{what:<22} {a:>14} {b:>14} {c:>14}");
        row(
            "",
            "cpu 1 thread".into(),
            format!("cpu {} thr", rayon::current_num_threads()),
            "gpu".into(),
        );
        row("integrals/s", fmt(cpu1_i), fmt(cpua_i), fmt(g.integrals));
        row(
            &format!("nodes/s ({})", c.traction_path),
            fmt(Some(c.nodes_1)),
            fmt(Some(c.nodes_all)),
            "-".into(),
        );
        row(
            "integrand alone/s",
            fmt(Some(c.integrand_1)),
            "-".into(),
            "-".into(),
        );
        row(
            &format!("nodes evaluated/s ({:.0})", c.nodes_evaluated),
            fmt(Some(c.integrals_1 * c.nodes_evaluated)),
            fmt(Some(c.integrals_all * c.nodes_evaluated)),
            "-".into(),
        );
        row(
            "nodes/s (scalar)",
            fmt(Some(c.scalar_nodes_1)),
            "-".into(),
            "-".into(),
        );
        row("cavity solves/s", fmt(cpu1_s), fmt(cpua_s), fmt(g.solves));
        println!(
            "newton search (the cpu default): {:.2} evaluations per solve and {:.2} on the coarse rule, integrals with the slip rate {} /s \
             ({:.2}x plain); guided (derivative-free): {:.2} evaluations, {} solves/s; newton/guided solves {:.2}",
            c.evaluations_per_solve,
            c.coarse_evaluations_per_solve,
            fmt(Some(c.rate_integrals_1)),
            c.rate_integrals_1 / c.integrals_1,
            c.guided_evaluations_per_solve,
            fmt(Some(c.guided_solves_1)),
            c.solves_1 / c.guided_solves_1
        );
        println!(
            "traction evaluations per solve: cpu {:.2} (its 32 timed points); on the gpu's {} points gpu {} cpu {}",
            c.evaluations_per_solve,
            GPU_SOLVE_POINTS,
            fmt(g.evaluations_per_solve),
            fmt(g.cpu_evaluations_same_points)
        );
        println!(
            "gpu searches on {} points, interleaved: newton (the default, with its coarse pass) {} solves/s, guided {} solves/s \
             ({} evaluations per solve); newton/guided solves {}",
            GPU_SOLVE_POINTS,
            fmt(g.newton_solves),
            fmt(g.guided_solves),
            fmt(g.guided_evaluations_per_solve),
            fmt(ratio(g.newton_solves, g.guided_solves))
        );
        println!(
            "ratios: gpu/cpu_all integrals {}  solves {};  cpu_all/cpu1 solves {}",
            fmt(ratio(g.integrals, cpua_i)),
            fmt(ratio(g.solves, cpua_s)),
            fmt(ratio(cpua_s, cpu1_s))
        );
        println!(
            "roofline: {} exp/log-class ops per node; measured adapter rate {} /s; traction kernel at {} of it",
            TRANSCENDENTALS_PER_NODE,
            fmt(g.roofline_rate),
            fmt(g.roofline_fraction)
        );
        println!(
            "launch (paper case c, dt 0.05 s, cpu 1 thread): map {:.1} µs/step ({} steps), exact {:.0} µs/step \
             ({} steps, {:.1} solves/step); map per design {:.2} s ({} solves)",
            lmap.us_per_step,
            lmap.steps,
            lexact.us_per_step,
            lexact.steps,
            lexact.cavity_solves as f64 / lexact.steps.max(1) as f64,
            lmap.map_seconds,
            lmap.map_solves
        );
        println!(
            "WLTC class 3b (p4_wheels, dt 1 s, ready map, cpu 1 thread): {:.1} ms ({} steps, {:.1} µs/step)",
            1e3 * self.wltc.step_seconds,
            self.wltc.steps,
            self.wltc.us_per_step
        );
    }
}

/// Measure, then print the table or (`--json`) one JSON object.
pub fn run(args: BenchArgs) -> Result<()> {
    let report = Report::measure(&args)?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report.json())?);
    } else {
        report.print_table();
    }
    Ok(())
}
