//! The traction quadrature's accuracy against the contact ellipse's elongation b/a (or a/b):
//! 300 random contact states with the spin pole at 0.5 ≤ |P| < 1.05, the default rule and the
//! angularly refined one (`Rule::with_elongation_refinement`) against the 1024 × 256 rule of
//! the other family (`Rule::without_band`), errors relative to the traction capacity; then
//! the elongations the admissible design space meets (`tcvt validate`'s draw, 2,000 points).
//!
//!     cargo run --release --example elongation_scan

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use tcvt::batch::validate::random_jobs;
use tcvt::batch::{solve_cpu, solve_cpu_serial};
use tcvt::design::Lubricant;
use tcvt::physics::traction::{
    classify, relative_error, traction, with_pole_at, ContactState, RayFan, Rule, RuleKind,
};
use tcvt::physics::{SolverConfig, Status};

fn main() {
    let lub = Lubricant::table3();
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let rule = Rule::default();
    let refined = Rule::default().with_elongation_refinement();
    let reference = Rule::without_band(1024, 256);
    // (elongation, default error, refined error, band rule)
    let mut rows = vec![];
    for _ in 0..300 {
        let base = ContactState {
            a: rng.random_range(0.3e-3..1.5e-3),
            b: rng.random_range(0.5e-3..6.0e-3),
            p0: rng.random_range(0.5e9..3.0e9),
            film: 10f64.powf(rng.random_range(-7.0..-5.8)),
            v_slip: 0.0,
            v_side: 0.0,
            omega_spin: rng.random_range(10.0..300.0),
        };
        let s = with_pole_at(
            &base,
            rng.random_range(0.5..1.05),
            rng.random_range(-std::f64::consts::PI..std::f64::consts::PI),
        );
        let (kind, up, vp) = classify(&s);
        if kind == RuleKind::Far {
            continue;
        }
        let band = RayFan::new(&lub, &s, &rule, up, vp, kind == RuleKind::Inside).band;
        let r = traction(&lub, &s, &reference);
        let e = relative_error(&lub, &traction(&lub, &s, &rule), &r, &s);
        let er = relative_error(&lub, &traction(&lub, &s, &refined), &r, &s);
        rows.push((s.a.max(s.b) / s.a.min(s.b), e, er, band));
    }
    println!("| elongation | states | on the band rule | default rule: worst, over 1e-5 | refined: worst, over 1e-5 |");
    println!("|---|---|---|---|---|");
    for (lo, hi) in [(1.0, 4.0), (4.0, 6.0), (6.0, 8.0), (8.0, 12.0), (12.0, 20.0)] {
        let b: Vec<_> = rows.iter().filter(|r| r.0 >= lo && r.0 < hi).collect();
        let worst = |k: usize| {
            b.iter()
                .map(|r| if k == 1 { r.1 } else { r.2 })
                .fold(0.0, f64::max)
        };
        let over = |k: usize| {
            b.iter()
                .filter(|r| (if k == 1 { r.1 } else { r.2 }) > 1e-5)
                .count()
        };
        println!(
            "| {lo}-{hi} | {} | {} | {:.1e}, {} | {:.1e}, {} |",
            b.len(),
            b.iter().filter(|r| r.3).count(),
            worst(1),
            over(1),
            worst(2),
            over(2)
        );
    }
    let (designs, jobs) = random_jobs(2000, 1);
    let solved = solve_cpu(&designs, &jobs, &SolverConfig::default());
    // What the refinement costs over that draw, one thread, the two back to back.
    let time = |cfg: &SolverConfig| {
        let t = std::time::Instant::now();
        std::hint::black_box(solve_cpu_serial(&designs, &jobs, cfg));
        t.elapsed().as_secs_f64()
    };
    let plain = time(&SolverConfig::default());
    let fine = time(&SolverConfig {
        rule: Rule::default().with_elongation_refinement(),
        ..SolverConfig::default()
    });
    println!(
        "solving the draw (one thread): default rule {plain:.2} s, refined {fine:.2} s ({:.2}x)",
        fine / plain
    );
    let mut el: Vec<f64> = solved
        .iter()
        .filter(|r| r.status == Status::Ok)
        .flat_map(|r| [&r.input, &r.output])
        .map(|c| c.a.max(c.b) / c.a.min(c.b))
        .collect();
    el.sort_by(|a, b| a.total_cmp(b));
    let q = |f: f64| el[((el.len() - 1) as f64 * f) as usize];
    println!(
        "design space ({} ok contacts of tcvt validate's draw): elongation median {:.2}, p90 {:.2}, max {:.2}; ≥ 4: {:.1} %, ≥ 8: {:.1} %",
        el.len(),
        q(0.5),
        q(0.9),
        q(1.0),
        100.0 * el.iter().filter(|&&x| x >= 4.0).count() as f64 / el.len() as f64,
        100.0 * el.iter().filter(|&&x| x >= 8.0).count() as f64 / el.len() as f64
    );
}
