//! `tcvt point`: one cavity operating point, solved on the CPU reference path.

use super::print_stdout;
use anyhow::{bail, Context, Result};
use clap::Args;
use std::fmt::Write;
use std::path::PathBuf;
use tcvt::design::{Design, RollerRollingRadius};
use tcvt::physics::validity::warning;
use tcvt::physics::{solve, OperatingPoint, SolverConfig};

#[derive(Debug, Args)]
pub struct PointArgs {
    /// Roller tilt θ [deg]; θ > 0 is reduction (ratio < 1).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub theta_deg: f64,
    /// Input disk speed ω_E [rad/s].
    #[arg(long, default_value_t = 300.0)]
    pub input_speed: f64,
    /// Torque into ONE cavity [N·m] (the loading cam sees |T|); negative: reverse power flow,
    /// the output disk driving the input one.
    #[arg(long, default_value_t = 50.0, allow_negative_numbers = true)]
    pub input_torque: f64,
    /// Roller misalignment α (about the radial axis) [deg].
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub alpha_deg: f64,
    /// Roller misalignment β (about the disk axis) [deg].
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub beta_deg: f64,
    /// Design file (TOML, SI units; see `tcvt design` for the template). Default: paper Table 3.
    #[arg(long)]
    pub design: Option<PathBuf>,
    /// Eq. 6 roller rolling-direction radius: `exact` (R, Meusnier) or `paper` (r_R).
    #[arg(long)]
    pub roller_rolling_radius: Option<RollerRollingRadius>,
    /// Print one JSON object (SI units) instead of the human summary; `warnings` is the list
    /// of soft validity warnings (docs/validity.md).
    #[arg(long)]
    pub json: bool,
}

/// Load `--design` (or the built-in Table 3) and apply `--roller-rolling-radius`.
pub fn load_design(path: &Option<PathBuf>, rrr: Option<RollerRollingRadius>) -> Result<Design> {
    let mut d = match path {
        Some(p) => Design::load(p)?,
        None => Design::default(),
    };
    if let Some(r) = rrr {
        d.geometry.roller_rolling_radius = r;
    }
    Ok(d)
}

fn check(name: &str, v: f64, ok: bool, range: &str) -> Result<()> {
    if !v.is_finite() || !ok {
        bail!("--{name} = {v}: allowed range {range}");
    }
    Ok(())
}

pub fn run(args: PointArgs) -> Result<()> {
    let design = load_design(&args.design, args.roller_rolling_radius).context("loading the design")?;
    check(
        "input-speed",
        args.input_speed,
        args.input_speed > 0.0,
        "(0, inf) rad/s",
    )?;
    check(
        "input-torque",
        args.input_torque,
        args.input_torque.is_finite(),
        "(-inf, inf) N·m (negative: reverse power flow, the output disk driving)",
    )?;
    check(
        "theta-deg",
        args.theta_deg,
        args.theta_deg.abs() < 90.0,
        "(-90, 90) deg",
    )?;
    check(
        "alpha-deg",
        args.alpha_deg,
        args.alpha_deg.abs() < 10.0,
        "(-10, 10) deg",
    )?;
    check(
        "beta-deg",
        args.beta_deg,
        args.beta_deg.abs() < 10.0,
        "(-10, 10) deg",
    )?;
    let op = OperatingPoint {
        theta: args.theta_deg.to_radians(),
        alpha: args.alpha_deg.to_radians(),
        beta: args.beta_deg.to_radians(),
        input_speed: args.input_speed,
        input_torque: args.input_torque,
    };
    let r = solve(&design, &op, &SolverConfig::default());
    if args.json {
        return print_stdout(&format!("{}\n", serde_json::to_string_pretty(&r)?));
    }
    let mut s = String::new();
    writeln!(s, "status            {}", r.status)?;
    let warnings = warning::names(r.warnings);
    writeln!(
        s,
        "warnings          {}",
        if warnings.is_empty() {
            "none".to_string()
        } else {
            warnings.join(", ")
        }
    )?;
    writeln!(
        s,
        "ratio             {:.6}  (ideal {:.6})",
        r.ratio, r.ratio_ideal
    )?;
    writeln!(s, "efficiency        {:.6}", r.efficiency)?;
    writeln!(s, "cr                {:.6e}", r.cr)?;
    writeln!(s, "slip in / out     {:.6e} / {:.6e}", r.slip_in, r.slip_out)?;
    writeln!(s, "roller speed      {:.4} rad/s", r.roller_speed)?;
    writeln!(s, "output speed      {:.4} rad/s", r.output_speed)?;
    writeln!(s, "output torque     {:.4} N·m", r.output_torque)?;
    writeln!(
        s,
        "losses [W]        slip {:.4}  side-slip {:.4}  spin {:.4}  bearing {:.4}",
        r.losses.slip, r.losses.side_slip, r.losses.spin, r.losses.bearing
    )?;
    for (name, c) in [("input", &r.input), ("output", &r.output)] {
        writeln!(
            s,
            "{name:<7} contact    Q {:.1} N  a {:.4} mm  b {:.4} mm  p0 {:.4} GPa  H {:.4} µm  pole r {:.4}",
            c.normal_load,
            c.a * 1e3,
            c.b * 1e3,
            c.p0 * 1e-9,
            c.film_thickness * 1e6,
            c.spin_pole_r
        )?;
    }
    print_stdout(&s)
}
