//! The cavity map against the exact cavity model, launch by launch (the tables of
//! docs/launch.md): `cargo run --release --example map_vs_exact -- paper [dt]` (the paper's
//! three cases, default dt 0.05 s) or `-- default` (every launch of the built-in default
//! sweep, at its dt). CPU backend. Prints one markdown row per launch: relative differences
//! of the energies and the fuel, absolute differences of the motor speeds [km/h], the
//! largest relative difference of the cr figures below 10 %, both statuses and the times.

use std::time::Instant;
use tcvt::batch::Solver;
use tcvt::vehicle::launch::{run_launches, CavityModel, LaunchCase, LaunchSummary};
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

/// Largest relative difference of the cr figures both runs have below 10 %.
fn cr_diff(a: &LaunchSummary, b: &LaunchSummary) -> f64 {
    let figs = |s: &LaunchSummary| {
        let r = |x: Option<tcvt::vehicle::launch::Range>| [x.map(|r| r.min), x.map(|r| r.max)];
        let mut v = vec![s.cr_min, s.cr_max];
        v.extend(r(s.cr_motor_alone));
        v.extend(r(s.cr_after_motor_alone));
        v
    };
    figs(a)
        .into_iter()
        .zip(figs(b))
        .filter_map(|(x, y)| match (x, y) {
            (Some(x), Some(y)) if x < 0.1 && y < 0.1 => Some(rel(x, y)),
            _ => None,
        })
        .fold(0.0, f64::max)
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
    println!("| launch | motor E | engine E | loss E | fuel | alone Δ km/h | active Δ km/h | cr (< 10 %) | status exact / map |");
    println!("|---|---|---|---|---|---|---|---|---|");
    let mut worst = [0.0f64; 5];
    for ((label, e), m) in labels.iter().zip(&exact).zip(&map) {
        let (e, m) = (&e.summary, &m.summary);
        let d = [
            rel(e.motor_energy_j, m.motor_energy_j),
            rel(e.engine_energy_j, m.engine_energy_j),
            rel(e.loss_energy_j, m.loss_energy_j),
            rel(e.fuel_g, m.fuel_g),
            cr_diff(e, m),
        ];
        if std::env::var("CR").is_ok() {
            eprintln!(
                "{label}: exact cr {:?} {:?} {:?} {:?}",
                e.cr_min, e.cr_max, e.cr_motor_alone, e.cr_after_motor_alone
            );
            eprintln!(
                "{label}: map   cr {:?} {:?} {:?} {:?}",
                m.cr_min, m.cr_max, m.cr_motor_alone, m.cr_after_motor_alone
            );
        }
        for (w, x) in worst.iter_mut().zip(d) {
            *w = w.max(x);
        }
        println!(
            "| {label} | {:.1e} | {:.1e} | {:.1e} | {:.1e} | {} | {} | {:.1e} | {} / {} |",
            d[0],
            d[1],
            d[2],
            d[3],
            opt_abs(e.motor_alone_until_kmh, m.motor_alone_until_kmh),
            opt_abs(e.motor_active_until_kmh, m.motor_active_until_kmh),
            d[4],
            e.status.as_str(),
            m.status.as_str()
        );
    }
    println!(
        "\nlargest: motor {:.1e}, engine {:.1e}, loss {:.1e}, fuel {:.1e}, cr {:.1e}",
        worst[0], worst[1], worst[2], worst[3], worst[4]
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
