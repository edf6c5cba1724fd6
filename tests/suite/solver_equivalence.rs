//! The warm-startable cavity solver (`physics::solve`, `solve_from`; docs/model.md "Cavity
//! steady state") against the bracketed Anderson-Björck solver it replaced
//! (`cavity::solve_bracketed`, kept as the reference), on random points across the admissible
//! space (`batch::validate::random_jobs`, the draw `tcvt validate` uses): the same statuses,
//! and the same outputs to 1e-10 relative. Warm starts (a neighbour's solution as the first
//! guess, map lines chained along torque) must give the cold answer to the same tolerance.
//!
//! What is compared, on every point whatever its status (the solver's numbers are kept past
//! the validity limits, and are zero on both sides where a solve stops early):
//! ratio, efficiency, input and output torque (relative to the larger magnitude), and the
//! slips s_in, s_out and cr, relative to max(|s|, SLIP_FLOOR): the balances are solved to a
//! residual of `rtol` = 1e-11 of the load, so a slip is defined to about 1e-11 of itself only
//! while the load grows in proportion to it; near zero slip (a light load on a preloaded cam)
//! the absolute floor stands in.

use rayon::prelude::*;
use tcvt::batch::validate::random_jobs;
use tcvt::batch::{evaluations_per_solve, solve_cpu_chains, Job};
use tcvt::design::Design;
use tcvt::physics::cavity::solve_bracketed;
use tcvt::physics::{solve, solve_from, CavityResult, OperatingPoint, Search, SlipGuess, SolverConfig};

/// Random points per check (the issue asks for ≥ 2,000).
const POINTS: usize = 2000;
/// Relative tolerance on every compared output.
const RTOL: f64 = 1e-10;
/// Absolute floor of the slips' scale (see the module doc).
const SLIP_FLOOR: f64 = 1e-6;

/// The settings the comparisons run at: the default ones with the balances solved to 1e-13
/// of their load instead of 1e-11. At the default 1e-11 two solutions that both meet the
/// tolerance differ by up to ~3e-9 where a balance is nearly flat (close to gross slip: a
/// slip change moves the load little), which says nothing about the search; at 1e-13 both
/// sit on the same root to far under 1e-10.
fn cfg() -> SolverConfig {
    SolverConfig {
        rtol: 1e-13,
        ..Default::default()
    }
}

/// A point set's cost per solve in integrals on the solver's rule: its evaluations plus
/// those on the coarse rule weighted by the two rules' nodes.
fn cost(results: &[CavityResult]) -> f64 {
    let c = cfg();
    let w = c
        .coarse_rule
        .as_ref()
        .map_or(0.0, |r| r.nodes() as f64 / c.rule.nodes() as f64);
    evaluations_per_solve(results) + w * tcvt::batch::coarse_evaluations_per_solve(results)
}

fn rel(a: f64, b: f64, floor: f64) -> f64 {
    let d = (a - b).abs();
    if d == 0.0 {
        0.0
    } else {
        d / a.abs().max(b.abs()).max(floor)
    }
}

/// The outputs compared, each with the deviation of `b` from `a`.
fn deviations(a: &CavityResult, b: &CavityResult) -> [(&'static str, f64); 7] {
    [
        ("ratio", rel(a.ratio, b.ratio, 0.0)),
        ("efficiency", rel(a.efficiency, b.efficiency, 0.0)),
        ("input_torque", rel(a.input_torque, b.input_torque, 0.0)),
        ("output_torque", rel(a.output_torque, b.output_torque, 0.0)),
        ("slip_in", rel(a.slip_in, b.slip_in, SLIP_FLOOR)),
        ("slip_out", rel(a.slip_out, b.slip_out, SLIP_FLOOR)),
        ("cr", rel(a.cr, b.cr, SLIP_FLOOR)),
    ]
}

/// Compare two result sets point by point; panics naming the first points that differ.
fn assert_same(what: &str, jobs: &[Job], reference: &[CavityResult], other: &[CavityResult]) {
    let mut worst = [("", 0.0f64); 7];
    let mut failures = Vec::new();
    for (i, (a, b)) in reference.iter().zip(other).enumerate() {
        if a.status != b.status {
            failures.push(format!(
                "point {i} {:?}: status {} vs {}",
                jobs[i].point, a.status, b.status
            ));
            continue;
        }
        for (k, (name, d)) in deviations(a, b).into_iter().enumerate() {
            worst[k].0 = name;
            worst[k].1 = worst[k].1.max(d);
            if d.is_nan() || d > RTOL {
                failures.push(format!(
                    "point {i} {:?} ({}): {name} off by {d:.2e} (s_in {:.3e}, s_out {:.3e})",
                    jobs[i].point, a.status, a.slip_in, a.slip_out
                ));
            }
        }
    }
    let summary: Vec<String> = worst.iter().map(|(n, d)| format!("{n} {d:.1e}")).collect();
    eprintln!("{what}: worst deviations {}", summary.join(", "));
    assert!(
        failures.is_empty(),
        "{what}: {} of {} points differ (worst: {}):\n{}",
        failures.len(),
        reference.len(),
        summary.join(", "),
        failures.iter().take(20).cloned().collect::<Vec<_>>().join("\n")
    );
}

fn solve_all(
    designs: &[Design],
    jobs: &[Job],
    f: impl Fn(&Design, &OperatingPoint) -> CavityResult + Sync,
) -> Vec<CavityResult> {
    jobs.par_iter()
        .map(|j| f(&designs[j.design as usize], &j.point))
        .collect()
}

#[test]
fn new_solver_matches_the_bracketed_one() {
    // The guided search (derivative-free, the one the GPU mirrors) run cold, against the
    // bracketed one.
    let cfg = SolverConfig {
        search: Search::Guided,
        ..cfg()
    };
    let (designs, jobs) = random_jobs(POINTS, 0x5eed_0009);
    let old = solve_all(&designs, &jobs, |d, p| solve_bracketed(d, p, &cfg));
    let new = solve_all(&designs, &jobs, |d, p| solve(d, p, &cfg));
    let (e_old, e_new) = (evaluations_per_solve(&old), evaluations_per_solve(&new));
    eprintln!("evaluations per solve: bracketed {e_old:.2}, new (cold) {e_new:.2}");
    assert_same("cold against bracketed", &jobs, &old, &new);
    // Every status of the draw is exercised (the comparison is not all one kind).
    let ok = new
        .iter()
        .filter(|r| r.status == tcvt::physics::Status::Ok)
        .count();
    let gross = new
        .iter()
        .filter(|r| r.status == tcvt::physics::Status::GrossSlip)
        .count();
    assert!(ok > POINTS / 2 && gross > 10, "{ok} ok, {gross} gross_slip");
    assert!(
        e_new < e_old,
        "the new solver takes {e_new:.2} evaluations, the old {e_old:.2}"
    );
}

#[test]
fn newton_search_matches_the_bracketed_one() {
    // The Newton search (the CPU default, with the balances' slip rate) run cold, against
    // the bracketed one; then against the guided one in evaluations on the same points.
    let cfg = SolverConfig {
        search: Search::Newton,
        ..cfg()
    };
    let (designs, jobs) = random_jobs(POINTS, 0x5eed_0039);
    let old = solve_all(&designs, &jobs, |d, p| solve_bracketed(d, p, &cfg));
    let new = solve_all(&designs, &jobs, |d, p| solve(d, p, &cfg));
    assert_same("newton (cold) against bracketed", &jobs, &old, &new);
    let guided_cfg = SolverConfig {
        search: Search::Guided,
        ..cfg.clone()
    };
    let guided = solve_all(&designs, &jobs, |d, p| solve(d, p, &guided_cfg));
    let (e_old, e_guided, e_new) = (
        evaluations_per_solve(&old),
        evaluations_per_solve(&guided),
        evaluations_per_solve(&new),
    );
    let coarse = tcvt::batch::coarse_evaluations_per_solve(&new);
    eprintln!(
        "evaluations per solve: bracketed {e_old:.2}, guided {e_guided:.2}, newton {e_new:.2} \
         and {coarse:.2} on the coarse rule"
    );
    // The cold search starts from its coarse phase (so the comparison covers it).
    assert!(coarse > 1.0, "{coarse:.2} coarse evaluations per solve");
    assert!(
        cost(&new) < 0.9 * e_guided,
        "the newton search costs {:.2} integrals per solve ({e_new:.2} evaluations), the guided one {e_guided:.2}",
        cost(&new)
    );
}

#[test]
fn warm_starts_match_cold_solves() {
    let cfg = cfg();
    let (designs, jobs) = random_jobs(POINTS, 0x5eed_0019);
    let cold = solve_all(&designs, &jobs, |d, p| solve(d, p, &cfg));
    // A neighbour's solution as the guess: the same point at 1.25× the torque and a tilt
    // 0.01 rad away (a map node; the launch iteration's neighbours are closer), slopes
    // included; and the same neighbour's slips alone.
    let neighbour = |p: &OperatingPoint| OperatingPoint {
        input_torque: p.input_torque * 1.25,
        theta: p.theta + 0.01,
        ..*p
    };
    let guesses: Vec<Option<SlipGuess>> = jobs
        .par_iter()
        .map(|j| solve_from(&designs[j.design as usize], &neighbour(&j.point), &cfg, None).1)
        .collect();
    assert!(guesses.iter().filter(|g| g.is_some()).count() > POINTS / 2);
    let warm: Vec<CavityResult> = jobs
        .par_iter()
        .zip(&guesses)
        .map(|(j, g)| solve_from(&designs[j.design as usize], &j.point, &cfg, g.as_ref()).0)
        .collect();
    assert_same("warm (neighbour with slopes) against cold", &jobs, &cold, &warm);
    // The variants on the first quarter of the points (the debug run stays short).
    let (jobs, cold, guesses) = (&jobs[..POINTS / 4], &cold[..POINTS / 4], &guesses[..POINTS / 4]);
    let slips_only: Vec<CavityResult> = jobs
        .par_iter()
        .zip(guesses)
        .map(|(j, g)| {
            let g = g.map(|g| SlipGuess::slips(g.slip_in, g.slip_out));
            solve_from(&designs[j.design as usize], &j.point, &cfg, g.as_ref()).0
        })
        .collect();
    assert_same("warm (neighbour's slips) against cold", jobs, cold, &slips_only);
    // A wild guess (far off, wrong sign) still finds the same root.
    let wild = SlipGuess::slips(-0.7, 0.9);
    let far: Vec<CavityResult> = jobs
        .par_iter()
        .map(|j| solve_from(&designs[j.design as usize], &j.point, &cfg, Some(&wild)).0)
        .collect();
    assert_same("warm (wild guess) against cold", jobs, cold, &far);
    // The neighbour taken as near (as a launch's previous step is): no coarse phase.
    let near: Vec<CavityResult> = jobs
        .par_iter()
        .zip(guesses)
        .map(|(j, g)| {
            let g = g.map(|g| SlipGuess { near: true, ..g });
            solve_from(&designs[j.design as usize], &j.point, &cfg, g.as_ref()).0
        })
        .collect();
    assert_same("warm (neighbour taken as near) against cold", jobs, cold, &near);
    eprintln!(
        "integrals per solve (coarse ones by nodes): cold {:.2}, from the neighbour {:.2}, \
         its slips alone {:.2}, wild {:.2}, near {:.2}",
        cost(cold),
        cost(&warm),
        cost(&slips_only),
        cost(&far),
        cost(&near)
    );
    assert!(cost(&warm[..POINTS / 4]) < cost(cold));
}

/// Failed on 6 of 2,000 points (ratio up to 5.6e-5 off) before the traction quadrature's weak
/// band was closed: a balance there had several roots within the quadrature's error and the
/// chain landed on another one.
#[test]
fn chained_map_lines_match_cold_solves() {
    // Lines of 16 torques log-spaced over [1, 400] N·m at random designs, tilts and speeds:
    // the shape of a cavity map's torque axis.
    let cfg = cfg();
    let (designs, seeds) = random_jobs(POINTS / 16, 0x5eed_0029);
    let jobs: Vec<Job> = seeds
        .iter()
        .flat_map(|j| {
            (0..16).map(move |k| Job {
                point: OperatingPoint {
                    input_torque: 400f64.powf(k as f64 / 15.0),
                    ..j.point
                },
                ..*j
            })
        })
        .collect();
    assert!(jobs.len() >= POINTS - 16);
    let cold = solve_all(&designs, &jobs, |d, p| solve(d, p, &cfg));
    let chained = solve_cpu_chains(&designs, &jobs, 16, &cfg);
    assert_same("chained lines against cold", &jobs, &cold, &chained);
    eprintln!(
        "integrals per solve (coarse ones by nodes): cold {:.2}, chained {:.2}",
        cost(&cold),
        cost(&chained)
    );
    assert!(cost(&chained) < cost(&cold));
}

/// A balance with a jump (seed 2026 job 1923 of `tcvt validate`'s draw on the plain rule: the
/// input contact's traction jumps by 1.8e-3 of the load at s_in = 7.72675156e-3, |P| = 0.75,
/// where the core tangent's width crosses the band rule's threshold) has no root, only the jump: the searches close the bracket on
/// it to 1e-15 and call it converged, as the GPU does. Regula falsi stalled at one end of that
/// bracket until the Newton search bisected whenever two evaluations had not halved it; before,
/// it ran out of iterations (`not_converged`), and the 10,000-point GPU comparison disagreed.
#[test]
fn a_jump_in_a_balance_is_closed_on_by_bisection() {
    let (designs, jobs) = random_jobs(10_000, 2026);
    let j = &jobs[1923];
    let d = &designs[j.design as usize];
    // On the plain 64-ray rule: the refined default resolves this elongated contact (8.4)
    // and has no jump there.
    let rule = tcvt::physics::traction::Rule::new(64, 24);
    for search in [Search::Newton, Search::Guided] {
        let cfg = SolverConfig {
            search,
            rule: rule.clone(),
            ..Default::default()
        };
        let r = solve(d, &j.point, &cfg);
        assert_eq!(
            r.status,
            tcvt::physics::Status::Ok,
            "{search:?}: {} evaluations",
            r.evaluations
        );
        assert!(
            (r.slip_in - 7.7267515657e-3).abs() < 1e-12,
            "{search:?}: s_in {:e}",
            r.slip_in
        );
    }
}
