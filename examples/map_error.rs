//! The cavity map's interpolation error against the solver, at points between its nodes
//! (docs/model.md quotes it): `cargo run --release --example map_error -- [points] [preload_N]`.
//! Table 3 and the default vehicle (case a's map); points uniform in the ideal-ratio and
//! log-speed axes and log-uniform in torque from the boundary to T_max.

use tcvt::batch::Solver;
use tcvt::physics::{solve, OperatingPoint, SolverConfig, Status};
use tcvt::vehicle::cavity_map::{CavityMap, MapRequest};
use tcvt::vehicle::launch::LaunchCase;
use tcvt::vehicle::Placement;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let n: usize = args.get(1).map_or(Ok(2000), |s| s.parse())?;
    let mut case = LaunchCase::paper(Placement::None);
    if let Some(p) = args.get(2) {
        case.design.cam.preload = p.parse()?;
    }
    let req = MapRequest::for_case(&case);
    let t0 = std::time::Instant::now();
    let map = CavityMap::build_all(&Solver::cpu(), &[req])?.remove(0);
    eprintln!(
        "map: {} solves in {:.1} s",
        map.solves(),
        t0.elapsed().as_secs_f64()
    );
    let cfg = SolverConfig::default();
    let d = case.design;
    // A low-discrepancy sequence (Halton 2, 3, 5).
    let halton = |i: usize, b: usize| {
        let (mut f, mut r, mut k) = (1.0, 0.0, i);
        while k > 0 {
            f /= b as f64;
            r += f * (k % b) as f64;
            k /= b;
        }
        r
    };
    let (lo, hi) = tcvt::vehicle::control::ratio_limits(&d).unwrap();
    // (label, cr from, cr to, cr errors, efficiency errors)
    type Band<'a> = (&'a str, f64, f64, Vec<f64>, Vec<f64>);
    let mut bands: Vec<Band> = vec![
        ("cr < 1 %", 0.0, 0.01, vec![], vec![]),
        ("1 % ≤ cr < 3 %", 0.01, 0.03, vec![], vec![]),
        ("3 % ≤ cr < 10 %", 0.03, 0.1, vec![], vec![]),
        ("cr ≥ 10 %", 0.1, 2.0, vec![], vec![]),
    ];
    let (mut status_diff, mut both_ok) = (0, 0);
    for i in 1..=n {
        let rho = (lo.ln() + (hi.ln() - lo.ln()) * halton(i, 2)).exp();
        let (theta, _) = map.theta_for_ideal_ratio(rho);
        let w = (req.speed_min.ln() + (req.speed_max.ln() - req.speed_min.ln()) * halton(i, 3)).exp();
        let t = (0.5f64.ln() + (req.torque_max.ln() - 0.5f64.ln()) * halton(i, 5)).exp();
        let op = OperatingPoint {
            theta,
            input_speed: w,
            input_torque: t,
            ..Default::default()
        };
        let (a, b) = (solve(&d, &op, &cfg), map.eval(&op));
        if a.status != b.status {
            status_diff += 1;
            continue;
        }
        if a.status != Status::Ok {
            continue;
        }
        both_ok += 1;
        if std::env::var("DUMP").is_ok() {
            println!(
                "DUMP theta {:.3} w {:.1} t {:.2} cr {:.5} {:.5} eff {:.5} {:.5}",
                theta.to_degrees(),
                w,
                t,
                a.cr,
                b.cr,
                a.efficiency,
                b.efficiency
            );
        }
        let band = bands.iter_mut().find(|x| a.cr >= x.1 && a.cr < x.2).unwrap();
        band.3.push((b.cr - a.cr).abs() / a.cr);
        band.4.push((b.efficiency - a.efficiency).abs());
    }
    println!("{n} points: {both_ok} ok on both, {status_diff} with another status (at the boundary)");
    println!("| band | points | cr rel. error p50 / p99 / max | efficiency abs. error p50 / p99 / max |");
    println!("|---|---|---|---|");
    for (name, _, _, cr, eff) in &mut bands {
        if cr.is_empty() {
            continue;
        }
        let q = |v: &mut Vec<f64>, p: f64| {
            v.sort_by(|a, b| a.total_cmp(b));
            v[((v.len() - 1) as f64 * p) as usize]
        };
        println!(
            "| {name} | {} | {:.1e} / {:.1e} / {:.1e} | {:.1e} / {:.1e} / {:.1e} |",
            cr.len(),
            q(cr, 0.5),
            q(cr, 0.99),
            q(cr, 1.0),
            q(eff, 0.5),
            q(eff, 0.99),
            q(eff, 1.0)
        );
    }
    Ok(())
}
