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
//! driveshaft, 501 steps of 0.05 s) on the cavity map, and for its first 2 s (41 steps) on the
//! exact model (a cavity solve per step iteration), and the map's own cost per design (its
//! batch solves, one thread) — the same figures as `cargo bench --bench vehicle`.

use anyhow::{Context, Result};
use clap::Args;
use rayon::prelude::*;
use std::time::Instant;
use tcvt::batch::{solve_cpu, solve_cpu_serial, Job, Solver};
use tcvt::design::Design;
use tcvt::gpu::layout::{DesignGpu, TractionIn};
use tcvt::gpu::{GpuContext, Kernel, KernelPipeline, ROOFLINE_TRANSCENDENTALS_PER_ITEM};
use tcvt::physics::traction::{relative_error, traction, traction_reference, ContactState, Traction};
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

/// One-thread launch costs: the paper's case c on the map (501 steps) and its first 2 s on the
/// exact model (41 steps; the exact model is slow).
fn launch_figures() -> Result<(LaunchCost, LaunchCost)> {
    let case = |cavity: CavityModel| LaunchCase {
        cavity,
        ..LaunchCase::paper(Placement::P3Driveshaft)
    };
    let short = LaunchCase {
        profile: Profile::Table {
            times: vec![0.0, 2.0],
            speeds: vec![0.0, 27.8 * 2.0 / 25.0],
        },
        ..case(CavityModel::Exact)
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .context("a one-thread pool")?;
    let solver = Solver::cpu();
    pool.install(|| {
        let map = launch_cost(&solver, &case(CavityModel::Map)).context("the map launch")?;
        let exact = launch_cost(&solver, &short).context("the exact launch")?;
        Ok((map, exact))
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

pub fn run(args: BenchArgs) -> Result<()> {
    let design = Design::default();
    let designs = [design];
    let cfg = SolverConfig::default();
    let rule = &cfg.rule;
    let nodes = rule.nodes();

    // Contact states as the solver meets them.
    let jobs = bench_jobs(64);
    let rows = solve_cpu(&designs, &jobs, &cfg);
    let mut states: Vec<ContactState> = Vec::new();
    for r in rows.iter().filter(|r| r.status == Status::Ok) {
        for c in [&r.input, &r.output] {
            states.push(ContactState {
                a: c.a,
                b: c.b,
                p0: c.p0,
                film: c.film_thickness,
                v_slip: c.v_slip,
                v_side: c.v_side,
                omega_spin: c.omega_spin,
            });
        }
    }
    anyhow::ensure!(!states.is_empty(), "no benchmark state solved ok");
    let lub = &design.lubricant;

    // Accuracy of the default rule against the converged reference (relative to capacity).
    let sample: Vec<&ContactState> = states.iter().step_by((states.len() / 8).max(1)).collect();
    let refs: Vec<_> = sample.par_iter().map(|s| traction_reference(lub, s)).collect();
    let mut integral_rel_error = 0.0f64;
    for (s, r) in sample.iter().zip(&refs) {
        let e = relative_error(lub, &traction(lub, s, rule), r, s);
        integral_rel_error = integral_rel_error.max(e);
    }

    // CPU integrals/s.
    let budget = args.seconds;
    let cpu1_integrals = measure(budget, states.len(), || {
        for s in &states {
            std::hint::black_box(traction(lub, s, rule));
        }
    });
    let cpu_all_integrals = measure(budget, states.len() * 8, || {
        let v: Vec<_> = (0..states.len() * 8)
            .into_par_iter()
            .map(|i| traction(lub, &states[i % states.len()], rule))
            .collect();
        std::hint::black_box(v);
    });
    // CPU solves/s.
    let solve_jobs = bench_jobs(32);
    let cpu1_solves = measure(budget, solve_jobs.len(), || {
        std::hint::black_box(solve_cpu_serial(&designs, &solve_jobs, &cfg));
    });
    let solve_jobs_all = bench_jobs(32 * rayon::current_num_threads());
    let cpu_all_solves = measure(budget, solve_jobs_all.len(), || {
        std::hint::black_box(solve_cpu(&designs, &solve_jobs_all, &cfg));
    });

    // GPU.
    let mut adapter = None;
    let mut gpu_integrals = None;
    let mut gpu_solves = None;
    let mut gpu_integral_rel_error = None;
    let mut roofline_rate = None;
    let mut roofline_fraction = None;
    let mut gpu_note = None;
    match GpuContext::new() {
        Err(e) => gpu_note = Some(format!("no GPU adapter: {e}")),
        Ok(ctx) => {
            adapter = Some(format!(
                "{} ({}, {})",
                ctx.summary.name, ctx.summary.backend, ctx.summary.device_type
            ));
            let (dev, q) = (&ctx.device, &ctx.queue);
            let table = vec![DesignGpu::from_design(&design)];
            let kp = KernelPipeline::new(dev, Kernel::Traction).context("traction kernel")?;
            let n_int = 8192usize;
            let inputs: Vec<TractionIn> = (0..n_int)
                .map(|i| {
                    let s = &states[i % states.len()];
                    TractionIn {
                        design: 0,
                        a: s.a as f32,
                        b: s.b as f32,
                        p0: s.p0 as f32,
                        film: s.film as f32,
                        v_slip: s.v_slip as f32,
                        v_side: s.v_side as f32,
                        omega_spin: s.omega_spin as f32,
                    }
                })
                .collect();
            // Warm-up (also the accuracy sample), then one timed dispatch.
            let out = tcvt::gpu::traction_with(dev, q, &kp, &table, &inputs[..states.len()], rule)?;
            let mut worst = 0.0f64;
            for (k, s) in states.iter().enumerate().step_by((states.len() / 8).max(1)) {
                let idx = sample.iter().position(|x| std::ptr::eq(*x, s));
                if let Some(j) = idx {
                    let r = &refs[j];
                    let g = Traction {
                        fx: out[k].fx as f64,
                        fy: out[k].fy as f64,
                        mz: out[k].mz as f64,
                    };
                    worst = worst.max(relative_error(lub, &g, r, s));
                }
            }
            gpu_integral_rel_error = Some(worst);
            let t = Instant::now();
            std::hint::black_box(tcvt::gpu::traction_with(dev, q, &kp, &table, &inputs, rule)?);
            let gi = rate(n_int, t.elapsed().as_secs_f64());
            gpu_integrals = Some(gi);

            let solver = Solver::gpu(ctx).context("GPU solver")?;
            let gjobs = bench_jobs(2048);
            std::hint::black_box(solver.solve(&designs, &gjobs[..64])?);
            let t = Instant::now();
            std::hint::black_box(solver.solve(&designs, &gjobs)?);
            gpu_solves = Some(rate(gjobs.len(), t.elapsed().as_secs_f64()));

            if let tcvt::batch::Backend::Gpu(g) = solver.backend() {
                let rk = KernelPipeline::new(&g.ctx.device, Kernel::Roofline).context("roofline kernel")?;
                let n = 65536usize;
                tcvt::gpu::roofline(&g.ctx.device, &g.ctx.queue, &rk, 1024)?;
                let t = Instant::now();
                std::hint::black_box(tcvt::gpu::roofline(&g.ctx.device, &g.ctx.queue, &rk, n)?);
                let r = n as f64 * ROOFLINE_TRANSCENDENTALS_PER_ITEM / t.elapsed().as_secs_f64();
                roofline_rate = Some(r);
                roofline_fraction = Some(gi * nodes as f64 * TRANSCENDENTALS_PER_NODE / r);
            }
        }
    }

    let (lmap, lexact) = launch_figures()?;

    let cpu1_i = Some(cpu1_integrals);
    let cpua_i = Some(cpu_all_integrals);
    let cpu1_s = Some(cpu1_solves);
    let cpua_s = Some(cpu_all_solves);
    if args.json {
        let v = serde_json::json!({
            "adapter": adapter,
            "gpu_note": gpu_note,
            "cpu_threads": rayon::current_num_threads(),
            "nodes_per_integral": nodes,
            "rule": format!("{} x {}", rule.n_angle, rule.n_radial),
            "integral_rel_error": integral_rel_error,
            "gpu_integral_rel_error": gpu_integral_rel_error,
            "integral_error_reference": "traction_reference (1024 x 256), physics::traction::relative_error (|ΔF| / capacity, |ΔM| / (capacity · max(a, b))), as the README and the convergence tests",
            "cpu1_integrals_per_s": cpu1_i,
            "cpu_all_integrals_per_s": cpua_i,
            "gpu_integrals_per_s": gpu_integrals,
            "cpu1_solves_per_s": cpu1_s,
            "cpu_all_solves_per_s": cpua_s,
            "gpu_solves_per_s": gpu_solves,
            "gpu_over_cpu_all_integrals": ratio(gpu_integrals, cpua_i),
            "gpu_over_cpu_all_solves": ratio(gpu_solves, cpua_s),
            "cpu_all_over_cpu1_solves": ratio(cpua_s, cpu1_s),
            "roofline_transcendentals_per_node": TRANSCENDENTALS_PER_NODE,
            "roofline_measured_transcendentals_per_s": roofline_rate,
            "roofline_fraction": roofline_fraction,
            "launch_case": "paper case c (p3_driveshaft), dt 0.05 s, CPU 1 thread",
            "launch_map_steps": lmap.steps,
            "launch_map_us_per_step": lmap.us_per_step,
            "launch_exact_steps": lexact.steps,
            "launch_exact_us_per_step": lexact.us_per_step,
            "launch_exact_solves_per_step": lexact.cavity_solves as f64 / lexact.steps.max(1) as f64,
            "map_build_s_per_design": lmap.map_seconds,
            "map_solves_per_design": lmap.map_solves,
        });
        println!("{}", serde_json::to_string_pretty(&v)?);
        return Ok(());
    }
    println!(
        "adapter: {}",
        adapter
            .clone()
            .unwrap_or_else(|| gpu_note.clone().unwrap_or_default())
    );
    println!(
        "rule {} x {} = {nodes} nodes/integral; error vs converged reference (of capacity): cpu {:.2e}, gpu {}",
        rule.n_angle,
        rule.n_radial,
        integral_rel_error,
        fmt(gpu_integral_rel_error)
    );
    println!(
        "{:<22} {:>14} {:>14} {:>14}",
        "",
        "cpu 1 thread",
        format!("cpu {} thr", rayon::current_num_threads()),
        "gpu"
    );
    println!(
        "{:<22} {:>14} {:>14} {:>14}",
        "integrals/s",
        fmt(cpu1_i),
        fmt(cpua_i),
        fmt(gpu_integrals)
    );
    println!(
        "{:<22} {:>14} {:>14} {:>14}",
        "cavity solves/s",
        fmt(cpu1_s),
        fmt(cpua_s),
        fmt(gpu_solves)
    );
    println!(
        "ratios: gpu/cpu_all integrals {}  solves {};  cpu_all/cpu1 solves {}",
        fmt(ratio(gpu_integrals, cpua_i)),
        fmt(ratio(gpu_solves, cpua_s)),
        fmt(ratio(cpua_s, cpu1_s))
    );
    println!(
        "roofline: {} exp/log-class ops per node; measured adapter rate {} /s; traction kernel at {} of it",
        TRANSCENDENTALS_PER_NODE,
        fmt(roofline_rate),
        fmt(roofline_fraction)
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
    Ok(())
}
