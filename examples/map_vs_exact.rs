//! The cavity map against the exact cavity model, launch by launch (the tables of
//! docs/launch.md): `cargo run --release --example map_vs_exact -- paper [dt]` (the paper's
//! three cases, default dt 0.05 s) or `-- default` (every launch of the built-in default
//! sweep, at its dt). CPU backend. Prints one markdown row per launch: relative differences
//! of the energies and the fuel, absolute differences of the motor speeds [km/h], the
//! differences of cr step by step, both statuses and the times.

use std::time::Instant;
use tcvt::batch::Solver;
use tcvt::physics::Status;
use tcvt::vehicle::launch::{run_launches, CavityModel, LaunchCase, LaunchOutcome};
use tcvt::vehicle::{Placement, Vehicle};

fn rel(a: f64, b: f64) -> f64 {
    if a == b {
        0.0
    } else {
        (a - b).abs() / a.abs().max(b.abs())
    }
}

fn opt_abs(a: Option<f64>, b: Option<f64>) -> String {
    match (a, b) {
        (Some(a), Some(b)) => format!("{:.3}", (a - b).abs()),
        (None, None) => "—".into(),
        _ => "one only".into(),
    }
}

/// Step by step, where both models' cavities are `ok`: the largest relative difference of cr
/// for 0.5 % ≤ cr < 10 %, and the largest absolute one below 0.5 % (where cr passes near zero a
/// relative difference means nothing).
fn cr_diff(a: &LaunchOutcome, b: &LaunchOutcome) -> (f64, f64) {
    let (mut r, mut ab) = (0.0f64, 0.0f64);
    for (x, y) in a.series.steps.iter().zip(&b.series.steps) {
        if x.cavity_status != Status::Ok || y.cavity_status != Status::Ok {
            continue;
        }
        if x.cr.min(y.cr) >= 5e-3 && x.cr.max(y.cr) < 0.1 {
            r = r.max(rel(x.cr, y.cr));
        } else if x.cr.max(y.cr) < 5e-3 {
            ab = ab.max((x.cr - y.cr).abs());
        }
    }
    (r, ab)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let which = args.get(1).map_or("paper", |s| s.as_str());
    let (labels, cases): (Vec<String>, Vec<LaunchCase>) = match which {
        "paper" => {
            let dt: f64 = args.get(2).map_or(Ok(0.05), |s| s.parse())?;
            [Placement::None, Placement::P4Wheels, Placement::P3Driveshaft]
                .into_iter()
                .map(|p| {
                    (
                        p.to_string(),
                        LaunchCase {
                            dt,
                            ..LaunchCase::paper(p)
                        },
                    )
                })
                .unzip()
        }
        "default" => {
            let spec =
                tcvt::sweep::spec::SweepSpec::parse(tcvt::sweep::DEFAULT_SWEEP, "sweeps/default.toml", None)?;
            let vehicle = Vehicle::default();
            let mut out = (Vec::new(), Vec::new());
            for i in 0..spec.total {
                let g = spec.design(i);
                for l in &spec.launches {
                    let c = tcvt::sweep::runner::launch_case(&spec, &vehicle, &g, l).expect("known launch");
                    out.0.push(format!(
                        "R {:.3} m, cone {:.0}°, {}",
                        g.design.geometry.cavity_radius,
                        g.design.geometry.half_cone_angle_deg,
                        g.powertrain.placement
                    ));
                    out.1.push(c);
                }
            }
            out
        }
        other => return Err(format!("unknown set {other:?}: paper [dt] | default").into()),
    };
    let solver = Solver::cpu();
    let with = |m: CavityModel| -> Vec<LaunchCase> {
        cases
            .iter()
            .map(|c| LaunchCase {
                cavity: m,
                ..c.clone()
            })
            .collect()
    };
    let t = Instant::now();
    let exact = run_launches(&solver, &with(CavityModel::Exact))?;
    let t_exact = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let map = run_launches(&solver, &with(CavityModel::Map))?;
    let t_map = t.elapsed().as_secs_f64();
    println!("| launch | motor E | engine E | loss E | fuel | alone Δ km/h | active Δ km/h | cr rel. (0.5-10 %) | cr abs. (< 0.5 %) | status exact / map |");
    println!("|---|---|---|---|---|---|---|---|---|---|");
    let mut worst = [0.0f64; 6];
    for ((label, eo), mo) in labels.iter().zip(&exact).zip(&map) {
        let (e, m) = (&eo.summary, &mo.summary);
        let (cr_rel, cr_abs) = cr_diff(eo, mo);
        let d = [
            rel(e.motor_energy_j, m.motor_energy_j),
            rel(e.engine_energy_j, m.engine_energy_j),
            rel(e.loss_energy_j, m.loss_energy_j),
            rel(e.fuel_g, m.fuel_g),
            cr_rel,
            cr_abs,
        ];
        for (w, x) in worst.iter_mut().zip(d) {
            *w = w.max(x);
        }
        println!(
            "| {label} | {:.1e} | {:.1e} | {:.1e} | {:.1e} | {} | {} | {:.1e} | {:.1e} | {} / {} |",
            d[0],
            d[1],
            d[2],
            d[3],
            opt_abs(e.motor_alone_until_kmh, m.motor_alone_until_kmh),
            opt_abs(e.motor_active_until_kmh, m.motor_active_until_kmh),
            d[4],
            d[5],
            e.status.as_str(),
            m.status.as_str()
        );
    }
    println!(
        "\nlargest: motor {:.1e}, engine {:.1e}, loss {:.1e}, fuel {:.1e}, cr rel. {:.1e}, cr abs. {:.1e}",
        worst[0], worst[1], worst[2], worst[3], worst[4], worst[5]
    );
    let map_solves: u64 = {
        let mut seen: Vec<*const tcvt::vehicle::cavity_map::CavityMap> = Vec::new();
        map.iter()
            .filter_map(|o| o.map.as_ref())
            .filter(|m| {
                let p = std::sync::Arc::as_ptr(m);
                let new = !seen.contains(&p);
                seen.push(p);
                new
            })
            .map(|m| m.solves())
            .sum()
    };
    println!(
        "exact: {t_exact:.1} s, {} solves; map: {t_map:.1} s, {map_solves} solves for {} map(s) ({} threads)",
        exact.iter().map(|o| o.summary.cavity_solves).sum::<u64>(),
        {
            let mut v: Vec<_> = map
                .iter()
                .filter_map(|o| o.map.as_ref().map(std::sync::Arc::as_ptr))
                .collect();
            v.sort();
            v.dedup();
            v.len()
        },
        rayon::current_num_threads()
    );
    Ok(())
}
