//! `tcvt accel`: one hybrid launch (paper section 4) with its time series, summary, figures
//! and the change of the summary when the time step is halved.

use anyhow::{bail, Context, Result};
use clap::Args;
use std::path::PathBuf;
use tcvt::batch::{BackendChoice, Solver};
use tcvt::design::Design;
use tcvt::output::{ColumnSpec, Kind, TableWriter};
use tcvt::vehicle::launch::{run_launches, step_halving, LaunchCase, TimeSeries};
use tcvt::vehicle::plot::{write_figures, Labeled};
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
    /// Speed profile: `paper` (0 → 27.8 m/s in 25 s), `full-load` (time to 100 km/h), or
    /// `csv:FILE` (columns time_s and speed_mps or speed_kmh).
    #[arg(long, default_value = "paper")]
    pub profile: String,
    /// Time step [s].
    #[arg(long, default_value_t = 0.05)]
    pub dt: f64,
    /// Constant cam preload [N] added to the design's (the conical disc spring; 0 = design's).
    #[arg(long)]
    pub preload: Option<f64>,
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

const COLUMNS: &[ColumnSpec] = &[
    ColumnSpec::new("time", Kind::F64, "s", "time"),
    ColumnSpec::new("speed", Kind::F64, "m/s", "vehicle speed V_Car"),
    ColumnSpec::new("speed_kmh", Kind::F64, "km/h", "vehicle speed V_Car"),
    ColumnSpec::new("accel", Kind::F64, "m/s^2", "vehicle acceleration"),
    ColumnSpec::new("road_load", Kind::F64, "N", "Eq. 24 road load"),
    ColumnSpec::new("omega_2", Kind::F64, "rad/s", "engine crank speed"),
    ColumnSpec::new("omega_3", Kind::F64, "rad/s", "CVT input disk speed"),
    ColumnSpec::new("omega_4", Kind::F64, "rad/s", "CVT output disk speed"),
    ColumnSpec::new("omega_5", Kind::F64, "rad/s", "clutch input speed"),
    ColumnSpec::new("omega_6", Kind::F64, "rad/s", "driveshaft speed"),
    ColumnSpec::new("omega_7", Kind::F64, "rad/s", "differential input speed"),
    ColumnSpec::new("omega_8", Kind::F64, "rad/s", "wheel shaft speed"),
    ColumnSpec::new("omega_9", Kind::F64, "rad/s", "wheel speed"),
    ColumnSpec::new("torque_2", Kind::F64, "N*m", "T_2 into the input reduction"),
    ColumnSpec::new("torque_3", Kind::F64, "N*m", "T_3 into all cavities"),
    ColumnSpec::new("torque_4", Kind::F64, "N*m", "T_4 out of all cavities"),
    ColumnSpec::new("torque_5", Kind::F64, "N*m", "T_5 into the clutch"),
    ColumnSpec::new(
        "torque_6",
        Kind::F64,
        "N*m",
        "T_6 into the driveshaft (with a p3 motor)",
    ),
    ColumnSpec::new("torque_7", Kind::F64, "N*m", "T_7 into the differential"),
    ColumnSpec::new("torque_8", Kind::F64, "N*m", "T_8 wheel shaft (with a p4 motor)"),
    ColumnSpec::new("torque_9", Kind::F64, "N*m", "T_9 at the wheels"),
    ColumnSpec::new("theta", Kind::F64, "rad", "roller tilt"),
    ColumnSpec::new("theta_deg", Kind::F64, "deg", "roller tilt"),
    ColumnSpec::new(
        "ratio",
        Kind::F64,
        "-",
        "cavity ratio with slip (0 where the solve is not ok)",
    ),
    ColumnSpec::new("ratio_ideal", Kind::F64, "-", "cavity ideal ratio Y_E/Y_S"),
    ColumnSpec::new(
        "cr",
        Kind::F64,
        "-",
        "global slip coefficient (0 where the solve is not ok)",
    ),
    ColumnSpec::new(
        "cvt_efficiency",
        Kind::F64,
        "-",
        "cavity efficiency (0 where not ok)",
    ),
    ColumnSpec::new(
        "cavity_torque",
        Kind::F64,
        "N*m",
        "torque into ONE cavity (cam torque)",
    ),
    ColumnSpec::new("clutch_slip", Kind::F64, "-", "1 - omega_6/omega_5"),
    ColumnSpec::new("engine_speed", Kind::F64, "rad/s", "engine speed"),
    ColumnSpec::new("engine_speed_rpm", Kind::F64, "rpm", "engine speed"),
    ColumnSpec::new("engine_torque", Kind::F64, "N*m", "engine brake torque"),
    ColumnSpec::new("engine_power", Kind::F64, "W", "engine power"),
    ColumnSpec::new(
        "engine_full_load_torque",
        Kind::F64,
        "N*m",
        "full-load torque at the engine speed",
    ),
    ColumnSpec::new("motor_speed", Kind::F64, "rad/s", "motor (its shaft) speed"),
    ColumnSpec::new("motor_torque", Kind::F64, "N*m", "motor torque"),
    ColumnSpec::new("motor_power", Kind::F64, "W", "motor mechanical power"),
    ColumnSpec::new(
        "motor_available_torque",
        Kind::F64,
        "N*m",
        "motor torque limit at its speed",
    ),
    ColumnSpec::new(
        "motor_needed_torque",
        Kind::F64,
        "N*m",
        "torque the motor's shaft asks for",
    ),
    ColumnSpec::new("fuel_rate", Kind::F64, "g/s", "engine fuel rate"),
    ColumnSpec::new("brake_torque", Kind::F64, "N*m", "brake torque T_F (Eq. 25)"),
    ColumnSpec::new("wheel_power", Kind::F64, "W", "T_9 omega_9"),
    ColumnSpec::new(
        "wheel_torque_deficit",
        Kind::F64,
        "N*m",
        "wheel torque asked for but not delivered",
    ),
    ColumnSpec::new("loss_input_reduction", Kind::F64, "W", "input reduction loss"),
    ColumnSpec::new("loss_cvt", Kind::F64, "W", "cavities loss"),
    ColumnSpec::new("loss_output_reduction", Kind::F64, "W", "output reduction loss"),
    ColumnSpec::new("loss_clutch", Kind::F64, "W", "clutch loss"),
    ColumnSpec::new("loss_driveshaft", Kind::F64, "W", "driveshaft loss"),
    ColumnSpec::new("loss_differential", Kind::F64, "W", "differential loss"),
    ColumnSpec::new("loss_brake", Kind::F64, "W", "brake loss"),
    ColumnSpec::new(
        "inertia_power_engine",
        Kind::F64,
        "W",
        "power into the engine inertia",
    ),
    ColumnSpec::new(
        "inertia_power_driveshaft",
        Kind::F64,
        "W",
        "power into the driveshaft inertia",
    ),
    ColumnSpec::new("engine_energy", Kind::F64, "J", "cumulative engine energy"),
    ColumnSpec::new("motor_energy", Kind::F64, "J", "cumulative motor energy"),
    ColumnSpec::new("wheel_energy", Kind::F64, "J", "cumulative work at the wheels"),
    ColumnSpec::new("fuel_mass", Kind::F64, "g", "cumulative fuel"),
    ColumnSpec::new("cavity_status", Kind::Str, "", "cavity solve status"),
    ColumnSpec::new(
        "step_status",
        Kind::Str,
        "",
        "ok, engine_overload, engine_overspeed, unmet_demand, not_converged",
    ),
    ColumnSpec::new(
        "motor_alone",
        Kind::Bool,
        "",
        "the motor covers all its shaft asks for",
    ),
    ColumnSpec::new("iterations", Kind::U32, "-", "cavity solves in this step"),
];

fn write_series(path: &std::path::Path, ts: &TimeSeries, meta: &[(String, String)]) -> Result<u64> {
    let mut w = TableWriter::create(path, COLUMNS, meta)?;
    for r in &ts.steps {
        let mut row = w.row();
        row.f64(r.time)
            .f64(r.speed)
            .f64(r.speed * 3.6)
            .f64(r.accel)
            .f64(r.road_load);
        for v in r.omega {
            row.f64(v);
        }
        for v in r.torque {
            row.f64(v);
        }
        row.f64(r.theta)
            .f64(r.theta.to_degrees())
            .f64(r.ratio)
            .f64(r.ratio_ideal)
            .f64(r.cr)
            .f64(r.cvt_efficiency)
            .f64(r.cavity_torque)
            .f64(r.clutch_slip)
            .f64(r.engine_speed)
            .f64(r.engine_speed * 30.0 / std::f64::consts::PI)
            .f64(r.engine_torque)
            .f64(r.engine_power)
            .f64(r.engine_full_load_torque)
            .f64(r.motor_speed)
            .f64(r.motor_torque)
            .f64(r.motor_power)
            .f64(r.motor_available_torque)
            .f64(r.motor_needed_torque)
            .f64(r.fuel_rate)
            .f64(r.brake_torque)
            .f64(r.wheel_power)
            .f64(r.wheel_torque_deficit)
            .f64(r.loss_input_reduction)
            .f64(r.loss_cvt)
            .f64(r.loss_output_reduction)
            .f64(r.loss_clutch)
            .f64(r.loss_driveshaft)
            .f64(r.loss_differential)
            .f64(r.loss_brake)
            .f64(r.inertia_power_engine)
            .f64(r.inertia_power_driveshaft)
            .f64(r.engine_energy)
            .f64(r.motor_energy)
            .f64(r.wheel_energy)
            .f64(r.fuel_mass)
            .str(r.cavity_status.as_str())
            .str(r.step_status.as_str())
            .bool(r.motor_alone)
            .u32(r.iterations);
    }
    Ok(w.finish()?)
}

fn parse_profile(s: &str) -> Result<Profile> {
    Ok(match s {
        "paper" => Profile::paper(),
        "full-load" | "full_load" => Profile::full_load(),
        other => match other.strip_prefix("csv:") {
            Some(file) => Profile::from_csv(std::path::Path::new(file))?,
            None => bail!("--profile {other:?}: allowed values are paper, full-load, csv:FILE"),
        },
    })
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
        files.extend(write_figures(&args.out, &vehicle.engine, &labeled)?);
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
    println!("energy balance residual {:.3e} J", s.energy_residual_j);
    if let Some(h) = halving {
        println!(
            "step halving            dt {} → {} s: largest relative change {:.2e}",
            h.dt_s, h.dt_half_s, h.max_relative_change
        );
    }
}
