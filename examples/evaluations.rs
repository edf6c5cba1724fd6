//! Traction evaluations per cavity solve, the Newton search (the CPU default) and the guided
//! one against the bracketed reference search they replaced (`physics::Search::Bracketed`),
//! on the CPU backend (`-- newton`: the Newton search alone):
//! `cargo run --release --example evaluations`. Point sets: the built-in default sweep's map
//! points (its `maps` table), the vehicle cavity maps of its launches, and the paper's three
//! launches on the exact cavity model (dt 0.05 s, as `tcvt accel --cavity exact`). Prints
//! one markdown row per set, with the launches' largest summary change between the searches.

use std::time::Instant;
use tcvt::batch::{coarse_evaluations_per_solve, evaluations_per_solve, solve_cpu, Job, Solver};
use tcvt::physics::{OperatingPoint, Search, SolverConfig};
use tcvt::sweep::default_spec;
use tcvt::sweep::runner::launch_case;
use tcvt::vehicle::launch::{build_maps, run_launches, LaunchCase};
use tcvt::vehicle::Placement;

fn searches() -> Vec<(&'static str, SolverConfig)> {
    let newton_only = std::env::args().any(|a| a == "newton");
    let all = vec![
        (
            "bracketed",
            SolverConfig {
                search: Search::Bracketed,
                ..Default::default()
            },
        ),
        (
            "guided",
            SolverConfig {
                search: Search::Guided,
                ..Default::default()
            },
        ),
        ("newton", SolverConfig::default()),
    ];
    all.into_iter()
        .filter(|(n, _)| !newton_only || *n == "newton")
        .collect()
}

fn main() -> anyhow::Result<()> {
    // `-- points`, `-- maps`, `-- launches`: only those sets (default: all); `-- newton`:
    // only the Newton search.
    let only: Vec<String> = std::env::args().skip(1).filter(|a| a != "newton").collect();
    let want = |s: &str| only.is_empty() || only.iter().any(|o| o == s);
    let spec = default_spec()?;
    let gens: Vec<_> = (0..spec.total).map(|i| spec.design(i)).collect();
    println!("| point set | search | solves | evaluations per solve | on the coarse rule | in full-rule nodes | seconds |");
    println!("|---|---|---|---|---|---|---|");
    // A coarse evaluation in full-rule integrals, by nodes.
    let w = {
        let c = SolverConfig::default();
        c.coarse_rule
            .as_ref()
            .map_or(0.0, |r| r.nodes() as f64 / c.rule.nodes() as f64)
    };

    // 1. The default sweep's map points (one job per reachable design × point; designs that
    //    share a cavity share its points, as the sweep's runner does).
    let mut designs = Vec::new();
    let mut seen = std::collections::HashSet::new();
    let mut jobs = Vec::new();
    for g in &gens {
        if !seen.insert(g.cavity_id) {
            continue;
        }
        designs.push(g.design);
        for p in spec.points(&g.design) {
            if let Some(theta) = p.theta {
                jobs.push(Job {
                    design: (designs.len() - 1) as u32,
                    point: OperatingPoint::aligned(theta, p.input_speed, p.input_torque),
                });
            }
        }
    }
    for (name, cfg) in searches().into_iter().filter(|_| want("points")) {
        let t = Instant::now();
        let rows = solve_cpu(&designs, &jobs, &cfg);
        let s = t.elapsed().as_secs_f64();
        let (e, c) = (evaluations_per_solve(&rows), coarse_evaluations_per_solve(&rows));
        println!(
            "| default sweep, map points | {name} | {} | {e:.2} | {c:.2} | {:.2} | {s:.2} |",
            rows.len(),
            e + w * c
        );
    }

    // 2. The vehicle cavity maps of the default sweep's launches.
    let cases: Vec<LaunchCase> = gens
        .iter()
        .filter_map(|g| launch_case(&spec, &spec.vehicle, g, "paper_25s"))
        .collect();
    for (name, cfg) in searches().into_iter().filter(|_| want("maps")) {
        let solver = Solver::cpu().with_config(cfg);
        let t = Instant::now();
        let maps = build_maps(&solver, &cases)?;
        let s = t.elapsed().as_secs_f64();
        let mut uniq: Vec<&std::sync::Arc<_>> = Vec::new();
        for m in maps.iter().flatten() {
            if !uniq.iter().any(|u| std::sync::Arc::ptr_eq(u, m)) {
                uniq.push(m);
            }
        }
        let solves: u64 = uniq.iter().map(|m| m.solves()).sum();
        let evals: u64 = uniq.iter().map(|m| m.evaluations()).sum();
        let coarse: u64 = uniq.iter().map(|m| m.coarse_evaluations()).sum();
        let (e, c) = (
            evals as f64 / solves.max(1) as f64,
            coarse as f64 / solves.max(1) as f64,
        );
        println!(
            "| default sweep, {} vehicle cavity maps | {name} | {solves} | {e:.2} | {c:.2} | {:.2} | {s:.2} |",
            uniq.len(),
            e + w * c
        );
    }

    // 3. The paper's three launches on the exact model.
    let paper: Vec<LaunchCase> = [Placement::None, Placement::P4Wheels, Placement::P3Driveshaft]
        .into_iter()
        .map(LaunchCase::paper)
        .collect();
    let mut summaries = Vec::new();
    for (name, cfg) in searches().into_iter().filter(|_| want("launches")) {
        let solver = Solver::cpu().with_config(cfg);
        let t = Instant::now();
        let out = run_launches(&solver, &paper)?;
        let s = t.elapsed().as_secs_f64();
        let solves: u64 = out.iter().map(|o| o.summary.cavity_solves).sum();
        let evals: u64 = out.iter().map(|o| o.cavity_evaluations).sum();
        // Warm-started from the previous step: only a case's first solve is cold (its coarse
        // evaluations are not counted by the launch).
        println!(
            "| paper's 3 launches, exact | {name} | {solves} | {:.2} | – | – | {s:.2} |",
            evals as f64 / solves.max(1) as f64
        );
        summaries.push(out);
    }
    let rel = |a: f64, b: f64| {
        if a == b {
            0.0
        } else {
            (a - b).abs() / a.abs().max(b.abs())
        }
    };
    for (a, b) in summaries
        .first()
        .into_iter()
        .flatten()
        .zip(summaries.get(1).into_iter().flatten())
    {
        let (a, b) = (&a.summary, &b.summary);
        println!(
            "launch: fuel rel. change {:.1e}, engine energy {:.1e}, loss energy {:.1e}, \
             steps {} / {}, solves {} / {}, status {:?} / {:?}",
            rel(a.fuel_g, b.fuel_g),
            rel(a.engine_energy_j, b.engine_energy_j),
            rel(a.loss_energy_j, b.loss_energy_j),
            a.steps,
            b.steps,
            a.cavity_solves,
            b.cavity_solves,
            a.status,
            b.status
        );
    }
    Ok(())
}
