//! Where the GPU's f32 ratio error comes from, on `tcvt validate`'s random points:
//! `cargo run --release --example gpu_ratio_error [-- POINTS SEED]` (defaults 10000, 1).
//! `SEARCH=guided` / `SEARCH=bracketed` set both backends' search (`Search::Guided` /
//! `Search::Bracketed`; else the default); `NORMAL=1` keeps only points below massive slip
//! (cr ≤ 0.1) in the worst list; `NOISE_DELTA=x` judges the conditioning at another f32 noise
//! level (`Tolerances::noise_delta`). Needs a GPU adapter (lavapipe will do).
//!
//! ratio = (1 − s_in)(1 − s_out)·ratio_ideal, so its relative error splits (to first order)
//! into the ratio_ideal's relative error and −Δs/(1 − s) of each slip. Prints the compare
//! report, the worst ratio errors by slip population, the compared (well-conditioned,
//! both-ok) points' worst ratio errors with that split, the GPU traction kernel's error at the
//! worst points' CPU contact states with the slips' torque sensitivity, and the traction
//! evaluations per solve of both backends (and of the CPU's cold guided search), and the
//! kernel alone at every both-ok point's converged CPU contact states: its error in the two
//! balances (over their values: the level `Tolerances::noise_delta` stands for) and |ΔF/F|,
//! |ΔM/M| by rule. The compared list keeps massive-slip points whose ratio the comparison
//! sets aside (it lists only `ill_conditioned`'s); `NORMAL=1` drops them.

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
    // NOISE_DELTA=x: judge the conditioning at another f32 noise level (Tolerances::noise_delta).
    let mut tol = Tolerances::default();
    if let Some(d) = std::env::var("NOISE_DELTA").ok().and_then(|v| v.parse().ok()) {
        tol.noise_delta = d;
    }
    let report = compare(&designs, &jobs, &cpu, &gpu, &cfg, &tol);
    print!("{}", report.summary());
    // Points set aside for the ratio (judged on the CPU alone, Tolerances::noise_delta).
    let ill: std::collections::HashSet<usize> = report
        .ill_conditioned
        .iter()
        .filter(|(_, outs)| outs.contains(&"ratio"))
        .map(|(i, _)| *i)
        .collect();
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
            states.push((d, k.state()));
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
    // The kernel alone at every both-ok point's converged CPU contact states: |dF/F| by rule.
    let mut all = Vec::new();
    for (i, (c, g)) in cpu.iter().zip(&gpu).enumerate() {
        if c.status != Status::Ok || g.status != Status::Ok {
            continue;
        }
        for k in [&c.input, &c.output] {
            all.push((jobs[i].design, k.state()));
        }
    }
    let tin: Vec<tcvt::gpu::layout::TractionIn> = all
        .iter()
        .map(|(d, s)| tcvt::gpu::layout::TractionIn::from_state(*d, s))
        .collect();
    let tg = tcvt::gpu::traction(&solver.ctx.device, &solver.ctx.queue, &table, &tin, &cfg.rule)
        .expect("traction");
    // (count, max |dF/F|, sum of (dF/F)², max |dM/M|) per rule: rest, inside, outside, far.
    let mut by_rule = [(0usize, 0.0f64, 0.0f64, 0.0f64); 4];
    for ((d, st), o) in all.iter().zip(&tg) {
        let t = tcvt::physics::traction::traction(&designs[*d as usize].lubricant, st, &cfg.rule);
        let k = match tcvt::physics::traction::classify(st).0 {
            tcvt::physics::traction::RuleKind::Rest => 0,
            tcvt::physics::traction::RuleKind::Inside => 1,
            tcvt::physics::traction::RuleKind::Outside => 2,
            tcvt::physics::traction::RuleKind::Far => 3,
        };
        let e = if t.fx != 0.0 {
            (o.fx as f64 - t.fx) / t.fx
        } else {
            0.0
        };
        let em = (o.mz as f64 - t.mz) / t.mz.abs().max(1e-30);
        let r = &mut by_rule[k];
        r.0 += 1;
        r.1 = r.1.max(e.abs());
        r.2 += e * e;
        r.3 = r.3.max(em.abs());
    }
    // The same integrals in the two balances the cavity solves (physics::cavity): input
    // Y_E F_x + M_z z_E,X (= T/N_rc), output r_R (F_x cos Φ_S + F_y sin Φ_S) + (h/R) M_z
    // (= the drive); each GPU-minus-CPU error relative to the balance's value: the relative
    // torque change it stands for (Tolerances::noise_delta).
    let mut bal = Vec::new();
    let mut n_state = 0usize;
    for (i, (c, g)) in cpu.iter().zip(&gpu).enumerate() {
        if c.status != Status::Ok || g.status != Status::Ok {
            continue;
        }
        let j = &jobs[i];
        let d = &designs[j.design as usize];
        let att = tcvt::physics::geometry::Attitude {
            theta: j.point.theta,
            alpha: j.point.alpha,
            beta: j.point.beta,
        };
        let geo = tcvt::physics::geometry::cavity_geometry(d, att).expect("geometry of an ok point");
        let h_r = geo.h / d.geometry.cavity_radius;
        let (ce, se) = (geo.input.phi.cos(), geo.input.phi.sin());
        let (cs, ss) = (geo.output.phi.cos(), geo.output.phi.sin());
        let mut e = [0.0f64; 2];
        let lub = &d.lubricant;
        let t_in = tcvt::physics::traction::traction(lub, &all[n_state].1, &cfg.rule);
        let t_out = tcvt::physics::traction::traction(lub, &all[n_state + 1].1, &cfg.rule);
        let (gi, go) = (tg[n_state], tg[n_state + 1]);
        let b_in = |fx: f64, mz: f64| geo.input.height() * fx + mz * geo.input.z.x;
        let drive = |fx: f64, fy: f64, mz: f64| geo.r_r * (fx * ce + fy * se) + h_r * mz;
        let b_out = |fx: f64, fy: f64, mz: f64| geo.r_r * (fx * cs + fy * ss) + h_r * mz;
        let v_in = b_in(t_in.fx, t_in.mz);
        e[0] = (b_in(gi.fx as f64, gi.mz as f64) - v_in) / v_in;
        let v_d = drive(t_in.fx, t_in.fy, t_in.mz);
        let dd = drive(gi.fx as f64, gi.fy as f64, gi.mz as f64) - v_d;
        let v_o = b_out(t_out.fx, t_out.fy, t_out.mz);
        let dout = b_out(go.fx as f64, go.fy as f64, go.mz as f64) - v_o;
        e[1] = (dout - dd) / v_o;
        let kind = |st: &tcvt::physics::traction::ContactState| match tcvt::physics::traction::classify(st).0
        {
            tcvt::physics::traction::RuleKind::Rest => 'r',
            tcvt::physics::traction::RuleKind::Inside => 'i',
            tcvt::physics::traction::RuleKind::Outside => 'o',
            tcvt::physics::traction::RuleKind::Far => 'f',
        };
        let kinds = format!("{}{}", kind(&all[n_state].1), kind(&all[n_state + 1].1));
        bal.push((i, e[0], e[1], c.cr, kinds));
        n_state += 2;
    }
    for (name, pick) in [("input", 1usize), ("output", 2)] {
        let mut v: Vec<(f64, usize, f64, &str)> = bal
            .iter()
            .map(|b| (if pick == 1 { b.1 } else { b.2 }.abs(), b.0, b.3, b.4.as_str()))
            .collect();
        v.sort_by(|a, b| b.0.total_cmp(&a.0));
        let q = |f: f64| v[((v.len() as f64 * f) as usize).min(v.len() - 1)].0;
        println!(
            "{name} balance, GPU traction error / balance value: max {:.2e} (job {}, cr {:.3}), 99.9% {:.2e}, 99% {:.2e}, 90% {:.2e}",
            v[0].0,
            v[0].1,
            v[0].2,
            q(0.001),
            q(0.01),
            q(0.1)
        );
        let top: Vec<String> = v
            .iter()
            .take(8)
            .map(|x| format!("{}({}, cr {:.2}):{:.1e}", x.1, x.3, x.2, x.0))
            .collect();
        println!("  worst: {}", top.join(" "));
    }
    println!("GPU traction kernel alone at the both-ok points' converged CPU states:");
    for (k, name) in ["rest", "inside", "outside", "far"].iter().enumerate() {
        let r = by_rule[k];
        println!(
            "  {name:>7}: {:>6} states, |dF/F| max {:.2e} rms {:.2e}, |dM/M| max {:.2e}",
            r.0,
            r.1,
            (r.2 / r.0.max(1) as f64).sqrt(),
            r.3
        );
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
