//! Where the GPU's f32 ratio error comes from, on `tcvt validate`'s random points:
//! `cargo run --release --example gpu_ratio_error [-- POINTS SEED]` (defaults 10000, 1).
//! `SEARCH=guided` / `SEARCH=bracketed` set both backends' search (`Search::Guided` /
//! `Search::Bracketed`; else the default); `NORMAL=1` keeps only points below massive slip
//! (cr ≤ 0.1) in the worst list. Needs a GPU adapter (lavapipe will do).
//!
//! ratio = (1 − s_in)(1 − s_out)·ratio_ideal, so its relative error splits (to first order)
//! into the ratio_ideal's relative error and −Δs/(1 − s) of each slip. Prints the compare
//! report, the worst ratio errors by slip population, the compared (well-conditioned,
//! both-ok) points' worst ratio errors with that split, the GPU traction kernel's error at the
//! worst points' CPU contact states with the slips' torque sensitivity, and the traction
//! evaluations per solve of both backends (and of the CPU's cold guided search).

use tcvt::batch::validate::{compare, random_jobs, Tolerances};
use tcvt::batch::{evaluations_per_solve, solve_cpu, GpuSolver};
use tcvt::gpu::GpuContext;
use tcvt::physics::{SolverConfig, Status};

/// (job, ratio error, ratio_ideal term, −Δs_in/(1 − s_in), −Δs_out/(1 − s_out), s_in, s_out, cr)
type Row = (usize, f64, f64, f64, f64, f64, f64, f64);

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let n: usize = args.get(1).and_then(|a| a.parse().ok()).unwrap_or(10_000);
    let seed: u64 = args.get(2).and_then(|a| a.parse().ok()).unwrap_or(1);
    // SEARCH=guided: both backends on the cold guided search (Search::Guided);
    // SEARCH=bracketed: Search::Bracketed; else the default configuration.
    let cfg = SolverConfig {
        search: match std::env::var("SEARCH").as_deref() {
            Ok("guided") => tcvt::physics::Search::Guided,
            Ok("bracketed") => tcvt::physics::Search::Bracketed,
            _ => tcvt::physics::Search::default(),
        },
        ..Default::default()
    };
    let (designs, jobs) = random_jobs(n, seed);
    let ctx = GpuContext::new().expect("GPU adapter");
    let solver = GpuSolver::new(ctx).expect("GPU solver");
    let t = std::time::Instant::now();
    let gpu = solver.solve(&designs, &jobs, &cfg).expect("GPU solve");
    let gpu_s = t.elapsed().as_secs_f64();
    let t = std::time::Instant::now();
    let cpu = solve_cpu(&designs, &jobs, &cfg);
    let cpu_s = t.elapsed().as_secs_f64();
    let tol = Tolerances::default();
    let report = compare(&designs, &jobs, &cpu, &gpu, &cfg, &tol);
    print!("{}", report.summary());
    let ill: std::collections::HashSet<usize> = report.ill_conditioned.iter().map(|(i, _)| *i).collect();
    let mut rows: Vec<Row> = Vec::new();
    for (i, (c, g)) in cpu.iter().zip(&gpu).enumerate() {
        if c.status != Status::Ok || g.status != Status::Ok || ill.contains(&i) {
            continue;
        }
        let total = (g.ratio - c.ratio) / c.ratio;
        let ideal = (g.ratio_ideal - c.ratio_ideal) / c.ratio_ideal;
        let s_in = -(g.slip_in - c.slip_in) / (1.0 - c.slip_in);
        let s_out = -(g.slip_out - c.slip_out) / (1.0 - c.slip_out);
        rows.push((i, total, ideal, s_in, s_out, c.slip_in, c.slip_out, c.cr));
    }
    // Every both-ok point by its CPU total slip (ill-conditioned ones included).
    let mut by_slip = [(0usize, 0.0f64, 0usize); 2];
    for (c, g) in cpu.iter().zip(&gpu) {
        if c.status != Status::Ok || g.status != Status::Ok {
            continue;
        }
        let e = ((g.ratio - c.ratio) / c.ratio).abs();
        let k = usize::from(c.cr > tcvt::batch::validate::MASSIVE_SLIP);
        by_slip[k].0 += 1;
        by_slip[k].1 = by_slip[k].1.max(e);
        by_slip[k].2 += usize::from(e > 0.5 * tol.ratio_rel);
    }
    for (k, name) in ["cr <= 0.1", "cr > 0.1"].iter().enumerate() {
        println!(
            "both ok, {name}: {} points, worst ratio error {:.3e} ({:.3}x tol), {} past 0.5x",
            by_slip[k].0,
            by_slip[k].1,
            by_slip[k].1 / tol.ratio_rel,
            by_slip[k].2
        );
    }
    let normal_worst = rows
        .iter()
        .filter(|r| r.7 <= tcvt::batch::validate::MASSIVE_SLIP)
        .map(|r| r.1.abs())
        .fold(0.0f64, f64::max);
    println!("compared (well-conditioned), cr <= 0.1: worst ratio error {normal_worst:.3e}");
    rows.sort_by(|a, b| b.1.abs().total_cmp(&a.1.abs()));
    println!(
        "compared {} points; worst ratio errors (relative), split:",
        rows.len()
    );
    println!(
        "{:>6} {:>10} {:>10} {:>10} {:>10} {:>10} {:>10} {:>10}",
        "job", "ratio", "ideal", "-ds_in", "-ds_out", "s_in", "s_out", "cr"
    );
    for r in rows.iter().take(15) {
        println!(
            "{:>6} {:>10.2e} {:>10.2e} {:>10.2e} {:>10.2e} {:>10.3e} {:>10.3e} {:>10.3e}",
            r.0, r.1, r.2, r.3, r.4, r.5, r.6, r.7
        );
    }
    // The GPU traction kernel on the CPU's own contact states at the CPU's roots: is the
    // slip error the f32 integral's error times the balance's sensitivity?
    let normal_only = std::env::var("NORMAL").is_ok();
    if normal_only {
        rows.retain(|r| r.7 <= tcvt::batch::validate::MASSIVE_SLIP);
        for r in rows.iter().take(8) {
            println!(
                "normal {:>6} {:>10.2e} {:>10.2e} {:>10.2e} {:>10.2e} {:>10.3e} {:>10.3e} {:>10.3e}",
                r.0, r.1, r.2, r.3, r.4, r.5, r.6, r.7
            );
        }
    }
    let top: Vec<usize> = rows.iter().take(15).map(|r| r.0).collect();
    let mut states = Vec::new();
    for &i in &top {
        let c = &cpu[i];
        let d = jobs[i].design;
        for k in [&c.input, &c.output] {
            states.push((
                d,
                tcvt::physics::traction::ContactState {
                    a: k.a,
                    b: k.b,
                    p0: k.p0,
                    film: k.film_thickness,
                    v_slip: k.v_slip,
                    v_side: k.v_side,
                    omega_spin: k.omega_spin,
                },
            ));
        }
    }
    let table: Vec<tcvt::gpu::layout::DesignGpu> = designs
        .iter()
        .map(tcvt::gpu::layout::DesignGpu::from_design)
        .collect();
    let tin: Vec<tcvt::gpu::layout::TractionIn> = states
        .iter()
        .map(|(d, s)| tcvt::gpu::layout::TractionIn::from_state(*d, s))
        .collect();
    let tg = tcvt::gpu::traction(&solver.ctx.device, &solver.ctx.queue, &table, &tin, &cfg.rule)
        .expect("traction");
    println!("GPU traction at the CPU's states: dFx/Fx, dMz/Mz per contact; ds/dlnT (CPU) x dFx/Fx vs the GPU's ds");
    for (n, &i) in top.iter().enumerate() {
        let c = &cpu[i];
        let g = &gpu[i];
        let lub = &designs[jobs[i].design as usize].lubricant;
        let mut line = format!("{i:>6}");
        for m in 0..2 {
            let st = &states[2 * n + m].1;
            let t = tcvt::physics::traction::traction(lub, st, &cfg.rule);
            let o = tg[2 * n + m];
            let kind = match tcvt::physics::traction::classify(st).0 {
                tcvt::physics::traction::RuleKind::Rest => "rest",
                tcvt::physics::traction::RuleKind::Inside => "in",
                tcvt::physics::traction::RuleKind::Outside => "out",
                tcvt::physics::traction::RuleKind::Far => "far",
            };
            line += &format!(
                "  {kind:>3} dF/F {:>9.2e} dM/M {:>9.2e}",
                (o.fx as f64 - t.fx) / t.fx,
                (o.mz as f64 - t.mz) / t.mz.abs().max(1e-30)
            );
        }
        let mut op = jobs[i].point;
        op.input_torque *= 1.0 + 1e-4;
        let p = tcvt::physics::solve(&designs[jobs[i].design as usize], &op, &cfg);
        let dsi = (p.slip_in - c.slip_in) / 1e-4;
        let dso = (p.slip_out - c.slip_out) / 1e-4;
        line += &format!(
            "  ds_in/dlnT {:>9.2e} ds_out/dlnT {:>9.2e}  gpu ds_in {:>9.2e} ds_out {:>9.2e}",
            dsi,
            dso,
            g.slip_in - c.slip_in,
            g.slip_out - c.slip_out
        );
        println!("{line}");
    }
    let max = |f: fn(&Row) -> f64| rows.iter().map(f).fold(0.0f64, |m, v| m.max(v.abs()));
    println!(
        "largest |term|: ratio {:.2e}  ideal {:.2e}  ds_in {:.2e}  ds_out {:.2e}",
        max(|r| r.1),
        max(|r| r.2),
        max(|r| r.3),
        max(|r| r.4)
    );
    let ok = |rs: &[tcvt::CavityResult]| -> Vec<tcvt::CavityResult> {
        rs.iter().copied().filter(|r| r.status == Status::Ok).collect()
    };
    let always = SolverConfig {
        search: tcvt::physics::Search::Guided,
        ..Default::default()
    };
    let cpu_guided = solve_cpu(&designs, &jobs, &always);
    println!(
        "cpu cold guided (Guided): evaluations per solve {:.3} (ok {:.3})",
        evaluations_per_solve(&cpu_guided),
        evaluations_per_solve(&ok(&cpu_guided))
    );
    println!(
        "evaluations per solve: gpu {:.3} (ok {:.3}), cpu {:.3} (ok {:.3}); gpu {:.1} s, cpu {:.1} s",
        evaluations_per_solve(&gpu),
        evaluations_per_solve(&ok(&gpu)),
        evaluations_per_solve(&cpu),
        evaluations_per_solve(&ok(&cpu)),
        gpu_s,
        cpu_s
    );
}
