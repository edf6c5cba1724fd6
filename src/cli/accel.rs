//! `tcvt accel`: one hybrid launch (paper section 4) with its time series, summary, figures
//! and the change of the summary when the time step is halved.

use anyhow::{bail, Context, Result};
use clap::Args;
use std::path::PathBuf;
use tcvt::batch::{BackendChoice, Solver};
use tcvt::design::Design;
use tcvt::vehicle::cavity_map::write_map;
use tcvt::vehicle::launch::{run_launches, step_halving, CavityModel, LaunchCase, LaunchName};
use tcvt::vehicle::plot::{write_figures, FigureSet, Labeled};
use tcvt::vehicle::series::write_series;
use tcvt::vehicle::{Placement, Profile, Vehicle};

#[derive(Debug, Args)]
pub struct AccelArgs {
    /// Vehicle file (TOML, SI; copy data/vehicle.toml). Default: the paper's Table 2 vehicle,
    /// its motor and the documented default gasoline engine.
    #[arg(long)]
    pub vehicle: Option<PathBuf>,
    /// Cavity design file (TOML, SI). Default: the paper's Table 3.
    #[arg(long)]
    pub design: Option<PathBuf>,
    /// Motor placement(s), comma separated to compare them in one batch and one set of
    /// figures: none, p1_engine (ω_2), p2_cvt_input (ω_3), p3_driveshaft (ω_6, the
    /// paper's case c), p4_wheels (ω_8, the paper's case b).
    #[arg(long, default_value = "none")]
    pub placement: String,
    /// Speed profile: `paper` (0 → 27.8 m/s in 25 s), `full-load` (time to 100 km/h),
    /// `cycle:NAME` (a standard drive cycle: wltc_3b, udds, hwfet, us06; 1 Hz; standstill,
    /// friction brakes, regeneration by the motor (p3/p4 downstream of the CVT, p1/p2
    /// through the cavity in reverse flow), battery state of charge, fuel in L/100 km and
    /// CO2 in g/km in the summary), or `csv:FILE` (columns time_s [s]
    /// and speed_mps [m/s] or speed_kmh [km/h], or FASTSim's cycSecs, cycMps).
    #[arg(long, default_value = "paper")]
    pub profile: String,
    /// Time step [s].
    #[arg(long, default_value_t = 0.05)]
    pub dt: f64,
    /// Constant cam preload [N] added to the design's (the conical disc spring; 0 = design's).
    #[arg(long)]
    pub preload: Option<f64>,
    /// Cavity model of the vehicle: `exact` (a cavity solve for every iteration of every
    /// step; the paper's reproduction) or `map` (the design's cavity map, built once in one
    /// batch solve and interpolated at every step: about 0.2 % on energies, far faster; the
    /// map is written as cavity_map.parquet).
    #[arg(long, value_enum, default_value_t = CavityModel::Exact)]
    pub cavity: CavityModel,
    /// Batch backend for the cavity solves.
    #[arg(long, value_enum, default_value_t = BackendChoice::Auto)]
    pub backend: BackendChoice,
    /// Output folder (time series Parquet, summary JSON, figures PNG and SVG).
    #[arg(short = 'o', long, default_value = "accel_out")]
    pub out: PathBuf,
    /// Print the summary as one JSON object (SI; _kmh, _rpm where named).
    #[arg(long)]
    pub json: bool,
    /// Skip the step-halving rerun at dt/2 (it doubles the run time).
    #[arg(long)]
    pub no_halving: bool,
    /// Skip the figures.
    #[arg(long)]
    pub no_plots: bool,
}

fn parse_profile(s: &str) -> Result<Profile> {
    if let Some(file) = s.strip_prefix("csv:") {
        return Ok(Profile::from_csv(std::path::Path::new(file))?);
    }
    if let Some(name) = s.strip_prefix("cycle:") {
        return Profile::cycle(name).with_context(|| format!("--profile {s:?}"));
    }
    match s.parse::<LaunchName>() {
        Ok(l) => Ok(l.profile()),
        Err(_) => bail!(
            "--profile {s:?}: allowed values are paper, full-load, cycle:NAME ({}), csv:FILE",
            tcvt::vehicle::profile::CYCLES.map(|c| c.0).join(", ")
        ),
    }
}

pub fn run(args: AccelArgs) -> Result<()> {
    let vehicle = match &args.vehicle {
        Some(p) => Vehicle::load(p)?,
        None => Vehicle::default(),
    };
    let mut design = match &args.design {
        Some(p) => Design::load(p)?,
        None => Design::default(),
    };
    // The same bounds as a sweep's `[vehicle] dt` (a step below 1 ms makes a launch run
    // for hours; one above 1 s skips the dynamics).
    let dt_range = tcvt::sweep::spec::LAUNCH_DT;
    if !dt_range.contains(args.dt) {
        bail!("--dt = {:?}: allowed range {}", args.dt, dt_range.describe());
    }
    if let Some(f) = args.preload {
        if !(f.is_finite() && (0.0..=1e6).contains(&f)) {
            bail!("--preload = {f}: allowed range [0, 1e6] N");
        }
        design.cam.preload = f;
    }
    let placements: Vec<Placement> = args
        .placement
        .split(',')
        .map(|s| s.trim().parse::<Placement>().map_err(anyhow::Error::msg))
        .collect::<Result<_>>()?;
    let profile = parse_profile(&args.profile)?;
    let cases: Vec<LaunchCase> = placements
        .iter()
        .map(|&placement| LaunchCase {
            vehicle: vehicle.clone(),
            design,
            placement,
            profile: profile.clone(),
            dt: args.dt,
            cavity: args.cavity,
        })
        .collect();
    let solver = Solver::new(args.backend)?;
    // All placements (and their dt/2 reruns) advance in one lockstep batch.
    let (outcomes, halvings) = if args.no_halving {
        (run_launches(&solver, &cases)?, None)
    } else {
        let (o, h) = step_halving(&solver, &cases)?;
        (o, Some(h))
    };
    std::fs::create_dir_all(&args.out).with_context(|| format!("creating {}", args.out.display()))?;
    let several = cases.len() > 1;
    let mut files = Vec::new();
    let mut summaries = Vec::new();
    for (k, (case, outcome)) in cases.iter().zip(&outcomes).enumerate() {
        let meta = vec![
            ("placement".to_string(), case.placement.to_string()),
            ("profile".to_string(), args.profile.clone()),
            ("dt_s".to_string(), args.dt.to_string()),
            ("cavity_model".to_string(), args.cavity.to_string()),
            ("backend".to_string(), solver.backend_name().to_string()),
            ("device".to_string(), solver.device_name()),
            ("design_toml".to_string(), design.to_toml_string()),
        ];
        let name = if several {
            format!("timeseries_{}.parquet", case.placement)
        } else {
            "timeseries.parquet".to_string()
        };
        let pq = args.out.join(name);
        write_series(&pq, &outcome.series, &meta).with_context(|| format!("writing {}", pq.display()))?;
        files.push(pq);
        let mut summary = serde_json::to_value(&outcome.summary)?;
        summary["backend"] = serde_json::Value::String(solver.backend_name().to_string());
        summary["step_halving"] = match &halvings {
            Some(h) => serde_json::to_value(&h[k])?,
            None => serde_json::Value::Null,
        };
        summaries.push(summary);
    }
    let summary = if several {
        serde_json::json!({ "cases": summaries })
    } else {
        summaries.remove(0)
    };
    // The map the vehicles ran on (one per design and powertrain range; here the one design).
    if let Some(map) = outcomes.iter().find_map(|o| o.map.as_ref()) {
        let pq = args.out.join("cavity_map.parquet");
        let meta = vec![
            ("backend".to_string(), solver.backend_name().to_string()),
            ("device".to_string(), solver.device_name()),
            ("map_solves".to_string(), map.solves().to_string()),
            ("design_toml".to_string(), design.to_toml_string()),
        ];
        write_map(&pq, map, &meta).with_context(|| format!("writing {}", pq.display()))?;
        files.push(pq);
    }
    let sj = args.out.join("summary.json");
    std::fs::write(&sj, serde_json::to_string_pretty(&summary)?)
        .with_context(|| format!("writing {}", sj.display()))?;
    files.push(sj);
    if !args.no_plots {
        let labels: Vec<String> = cases.iter().map(|c| c.placement.to_string()).collect();
        let labeled: Vec<Labeled> = labels
            .iter()
            .zip(&outcomes)
            .map(|(label, o)| Labeled {
                label,
                series: &o.series,
            })
            .collect();
        let set = FigureSet::for_profile(&profile, &args.profile);
        files.extend(write_figures(&args.out, &vehicle.engine, &set, &labeled)?);
    }
    if args.json {
        println!("{}", serde_json::to_string(&summary)?);
        return Ok(());
    }
    for (k, outcome) in outcomes.iter().enumerate() {
        print_summary(&outcome.summary, halvings.as_ref().map(|h| &h[k]));
        println!();
    }
    for f in files {
        println!("wrote                   {}", f.display());
    }
    Ok(())
}

fn print_summary(s: &tcvt::vehicle::LaunchSummary, halving: Option<&tcvt::vehicle::launch::StepHalving>) {
    let opt = |v: Option<f64>, unit: &str| v.map_or("—".to_string(), |v| format!("{v:.3} {unit}"));
    println!("placement               {}", s.placement);
    println!(
        "profile                 {} (dt {} s, {} steps)",
        s.profile, s.dt_s, s.steps
    );
    println!(
        "final speed             {:.2} km/h after {:.2} s",
        s.final_speed_kmh, s.duration_s
    );
    println!("time to 100 km/h        {}", opt(s.time_to_100_kmh_s, "s"));
    println!("motor energy            {:.1} kJ", s.motor_energy_j * 1e-3);
    println!(
        "motor active until      {}",
        opt(s.motor_active_until_kmh, "km/h")
    );
    println!(
        "motor alone until       {} ({})",
        opt(s.motor_alone_until_kmh, "km/h"),
        opt(s.motor_alone_until_rpm, "rpm")
    );
    println!(
        "engine energy           {:.1} kJ, fuel {:.2} g",
        s.engine_energy_j * 1e-3,
        s.fuel_g
    );
    println!(
        "cr (ok steps)           {} .. {}",
        opt(s.cr_min, ""),
        opt(s.cr_max, "")
    );
    println!("cavity efficiency       {}", opt(s.cvt_efficiency_mean, ""));
    println!(
        "steps not ok            gross_slip {}, other cavity {}, overload {}, overspeed {}, unmet {}, not converged {}",
        s.gross_slip_steps,
        s.cavity_not_ok_steps - s.gross_slip_steps,
        s.engine_overload_steps,
        s.engine_overspeed_steps,
        s.unmet_demand_steps,
        s.not_converged_steps
    );
    println!(
        "trace miss              {:.3} km/h, distance {:.2e}, {} steps behind: {}",
        s.trace_miss_speed_kmh,
        s.trace_miss_distance_fraction,
        s.steps_behind,
        s.status.as_str()
    );
    for run in &s.limited_runs {
        println!(
            "  limited               {:.2}-{:.2} s ({:.2}-{:.2} km/h): {} step(s), {}",
            run.from_s,
            run.to_s,
            run.from_kmh,
            run.to_kmh,
            run.steps,
            run.limit.as_str()
        );
    }
    println!(
        "cavity model            {} ({} solves in the launch, {} for its map)",
        s.cavity_model, s.cavity_solves, s.map_solves
    );
    println!("energy balance residual {:.3e} J", s.energy_residual_j);
    let c = &s.cycle;
    println!(
        "fuel economy            {} L/100 km, CO2 {} g/km over {:.3} km (gasoline {} kg/L, EPA {} g CO2/US gal)",
        opt(c.fuel_l_per_100km, "").trim_end(),
        opt(c.co2_g_per_km, "").trim_end(),
        c.distance_km,
        tcvt::vehicle::launch::summary::GASOLINE_DENSITY_KG_PER_L,
        tcvt::vehicle::launch::summary::CO2_G_PER_US_GALLON
    );
    println!(
        "battery                 ΔSOC {:+.4} ({:.4} → {:.4}, range {:.4}..{:.4}), out {:.1} kJ, stored {:.1} kJ, loss {:.1} kJ",
        c.delta_soc,
        c.soc_initial,
        c.soc_final,
        c.soc_range.min,
        c.soc_range.max,
        c.battery_energy_out_j * 1e-3,
        c.battery_energy_in_j * 1e-3,
        c.battery_loss_j * 1e-3
    );
    println!(
        "braking                 regenerated {:.1} kJ at the motor, friction brakes {:.1} kJ (regeneration: {})",
        c.regen_energy_j * 1e-3,
        c.brake_energy_j * 1e-3,
        c.regeneration.as_str()
    );
    println!(
        "phases                  standstill {:.1} s, overrun {:.1} s, regen through the cavity {:.1} s, engine off {:.1} s, gross slip {:.1} s, idle fuel {:.2} g",
        c.standstill_time_s, c.overrun_time_s, c.regen_time_s, c.engine_off_time_s, c.gross_slip_time_s, c.idle_fuel_g
    );
    if let Some(h) = halving {
        println!(
            "step halving            dt {} → {} s: largest relative change {:.2e}",
            h.dt_s, h.dt_half_s, h.max_relative_change
        );
    }
}
