//! The GPU kernel's root searches against each other on `tcvt validate`'s random points
//! (`batch::validate::random_jobs`): solves/s (one run, the fastest of three rounds each,
//! searches interleaved), traction evaluations per solve, and the largest deviation of the
//! Newton search's outputs from the guided search's.
//! `cargo run --release --example gpu_searches [-- POINTS [SEED [SEARCHES]]]` (default 2000
//! points, seed 1, SEARCHES `bracketed,guided,newton`); `DUMP=1` also prints the jobs and
//! both rows where Newton and guided differ most in efficiency and in ratio.

use tcvt::batch::validate::random_jobs;
use tcvt::batch::{search_figures, GpuSolver};
use tcvt::gpu::GpuContext;
use tcvt::physics::{Search, SolverConfig, Status};

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let n: usize = args.first().map_or(Ok(2000), |a| a.parse())?;
    let seed: u64 = args.get(1).map_or(Ok(1), |a| a.parse())?;
    let searches = args
        .get(2)
        .map_or("bracketed,guided,newton", |s| s.as_str())
        .split(',')
        .map(|s| match s {
            "bracketed" => Ok(Search::Bracketed),
            "guided" => Ok(Search::Guided),
            "newton" => Ok(Search::Newton),
            other => anyhow::bail!("search {other:?}: allowed bracketed, guided, newton"),
        })
        .collect::<anyhow::Result<Vec<Search>>>()?;
    let ctx = GpuContext::new()?;
    let adapter = format!("{} ({})", ctx.summary.name, ctx.summary.backend);
    let solver = GpuSolver::new(ctx)?;
    let (designs, jobs) = random_jobs(n, seed);
    let cfg = SolverConfig::default();
    let figs = search_figures(&solver, &designs, &jobs, &cfg, &searches, 3)?;
    println!("adapter {adapter}; {n} points, seed {seed}");
    for f in &figs {
        println!(
            "{:?}: {:.1} solves/s, {:.3} evaluations per solve ({:.3} per ok solve)",
            f.search, f.solves_per_s, f.evaluations_per_solve, f.evaluations_per_ok_solve
        );
    }
    if !(searches.contains(&Search::Guided) && searches.contains(&Search::Newton)) {
        return Ok(());
    }
    let on = |search| SolverConfig {
        search,
        ..cfg.clone()
    };
    let guided = solver.solve(&designs, &jobs, &on(Search::Guided))?;
    let newton = solver.solve(&designs, &jobs, &on(Search::Newton))?;
    let statuses = guided
        .iter()
        .zip(&newton)
        .filter(|(g, n)| g.status != n.status)
        .count();
    let (mut d_eff, mut d_ratio, mut d_slip) = (0.0f64, 0.0f64, 0.0f64);
    let mut worst = 0;
    let mut worst_ratio = 0;
    for (i, (g, nw)) in guided.iter().zip(&newton).enumerate() {
        if g.status == Status::Ok && nw.status == Status::Ok {
            if (g.efficiency - nw.efficiency).abs() > d_eff {
                worst = i;
            }
            d_eff = d_eff.max((g.efficiency - nw.efficiency).abs());
            if (g.ratio - nw.ratio).abs() / g.ratio.abs() > d_ratio {
                worst_ratio = i;
            }
            d_ratio = d_ratio.max((g.ratio - nw.ratio).abs() / g.ratio.abs());
            d_slip = d_slip.max(
                (g.slip_in - nw.slip_in)
                    .abs()
                    .max((g.slip_out - nw.slip_out).abs()),
            );
        }
    }
    println!(
        "newton vs guided: {statuses} status differences; on both ok: worst |Δefficiency| {d_eff:.2e}, ratio rel {d_ratio:.2e}, |Δslip| {d_slip:.2e}"
    );
    if std::env::var("DUMP").is_ok() {
        for (what, i) in [("efficiency", worst), ("ratio", worst_ratio)] {
            println!(
                "worst {what} at {i}: {:?}\nguided {:#?}\nnewton {:#?}",
                jobs[i], guided[i], newton[i]
            );
        }
    }
    Ok(())
}
