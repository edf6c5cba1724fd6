//! `tcvt plot`: figures (PNG and SVG) of a sweep output folder. See docs/plots.md.

use anyhow::{bail, Result};
use clap::{Args, Subcommand};
use std::path::{Path, PathBuf};
use tcvt::plot::designs::{matrix, scatter, varying_numeric_inputs, varying_text_inputs, Goal, ScatterSpec};
use tcvt::plot::launches::launch_figures;
use tcvt::plot::maps::map_figures;
use tcvt::plot::table::{read_designs, Table};
use tcvt::plot::{choose, write_all, Chosen, Selection};

const PLOT_HELP: &str = "\
Figures of a sweep output folder (tcvt sweep -o DIR), as PNG and SVG, written to DIR/plots/
unless -o says otherwise.

  tcvt plot maps DIR --best 3 --by efficiency_best     heat maps of the 3 best designs
  tcvt plot maps DIR --design-id 1f0c3a...             heat maps of named designs
  tcvt plot designs DIR --x geometry_cavity_radius --y efficiency_best --color placement --pareto
  tcvt plot designs DIR --x paper_25s_fuel_g --y paper_25s_motor_energy_j --pareto --y-goal min
  tcvt plot matrix DIR --result efficiency_best        the swept inputs against a result
  tcvt plot launches DIR --best 3                      launch time series of the 3 best designs
  tcvt plot columns DIR                                the columns of designs.parquet with units

Every axis label and colour bar carries its column's unit, read from the Parquet column
metadata (`unit`); dimensionless fractions (efficiency, cr) are shown in %, W and J in kW
and kJ where named so. `tcvt plot columns DIR` lists what --x, --y, --color, --by,
--result and --inputs can name, with units and descriptions.";

#[derive(Debug, Args)]
#[command(after_help = PLOT_HELP)]
pub struct PlotArgs {
    #[command(subcommand)]
    pub what: PlotCommand,
}

#[derive(Debug, Subcommand)]
pub enum PlotCommand {
    /// Heat maps of efficiency [%], global slip cr [%], total loss [W] and the loss split [%]
    /// over θ (or target ratio) × input torque, one pair per input speed; points whose
    /// status is not ok are hatched and named in the legend, warnings ringed.
    Maps(ChosenArgs),
    /// Scatter of two numeric columns of designs.parquet, optionally coloured by a third
    /// and with the Pareto front (per colour group) of the two objectives.
    Designs(DesignsArgs),
    /// Scatter matrix: chosen inputs (default: every swept numeric input) against one result.
    Matrix(MatrixArgs),
    /// Launch time series (speed, θ, cr, cavity efficiency, motor and engine power) of
    /// chosen designs, one figure per launch.
    Launches(ChosenArgs),
    /// List the columns of designs.parquet with their units and descriptions.
    Columns(ColumnsArgs),
}

/// Which designs to draw.
#[derive(Debug, Args)]
pub struct Pick {
    /// Designs by design_id (16 hex digits; comma separated or repeated). Overrides --best.
    #[arg(long = "design-id", value_delimiter = ',')]
    pub design_id: Vec<String>,
    /// The N best designs by --by.
    #[arg(long, default_value_t = 1)]
    pub best: usize,
    /// Numeric column of designs.parquet that ranks the designs (largest first).
    #[arg(long, default_value = "efficiency_best")]
    pub by: String,
    /// Rank smallest first (e.g. --by paper_25s_fuel_g).
    #[arg(long)]
    pub ascending: bool,
}

impl Pick {
    fn selection(&self) -> Result<Selection> {
        if !self.design_id.is_empty() {
            return Ok(Selection::Ids(self.design_id.clone()));
        }
        if self.best == 0 {
            bail!("--best 0: allowed range 1 and up");
        }
        Ok(Selection::Best {
            n: self.best,
            by: self.by.clone(),
            ascending: self.ascending,
        })
    }

    fn choose(&self, dir: &Path, designs: &Table) -> Result<Vec<Chosen>> {
        Ok(choose(designs, dir, &self.selection()?)?)
    }
}

/// A folder and the designs to draw from it.
#[derive(Debug, Args)]
pub struct ChosenArgs {
    /// Sweep output folder (holds designs.parquet and maps/ or launches/).
    pub dir: PathBuf,
    #[command(flatten)]
    pub pick: Pick,
    /// Output folder for the PNG and SVG files [default: DIR/plots].
    #[arg(short = 'o', long)]
    pub out: Option<PathBuf>,
}

#[derive(Debug, Args)]
pub struct DesignsArgs {
    /// Sweep output folder (holds designs.parquet).
    pub dir: PathBuf,
    /// Numeric column for the x axis (e.g. geometry_cavity_radius [m]).
    #[arg(long)]
    pub x: String,
    /// Numeric column for the y axis (e.g. efficiency_best [-]).
    #[arg(long)]
    pub y: String,
    /// Colour by this column: a text column (≤ 10 values, e.g. placement) gives one colour
    /// and one Pareto front per value, a numeric one a colour bar.
    #[arg(long)]
    pub color: Option<String>,
    /// Draw the Pareto front of x and y (goals from --x-goal and --y-goal).
    #[arg(long)]
    pub pareto: bool,
    /// Whether smaller or larger x is better on the Pareto front.
    #[arg(long, default_value = "min", value_parser = ["min", "max"])]
    pub x_goal: String,
    /// Whether smaller or larger y is better on the Pareto front.
    #[arg(long, default_value = "max", value_parser = ["min", "max"])]
    pub y_goal: String,
    /// Output folder for the PNG and SVG files [default: DIR/plots].
    #[arg(short = 'o', long)]
    pub out: Option<PathBuf>,
}

#[derive(Debug, Args)]
pub struct MatrixArgs {
    /// Sweep output folder (holds designs.parquet).
    pub dir: PathBuf,
    /// The result on every panel's y axis.
    #[arg(long, default_value = "efficiency_best")]
    pub result: String,
    /// Inputs, one panel each (comma separated) [default: every numeric input that varies].
    #[arg(long, value_delimiter = ',')]
    pub inputs: Vec<String>,
    /// Colour by this column [default: the first text input that varies, e.g. placement].
    #[arg(long)]
    pub color: Option<String>,
    /// Output folder for the PNG and SVG files [default: DIR/plots].
    #[arg(short = 'o', long)]
    pub out: Option<PathBuf>,
}

#[derive(Debug, Args)]
pub struct ColumnsArgs {
    /// Sweep output folder (holds designs.parquet).
    pub dir: PathBuf,
}

fn out_dir(dir: &Path, out: &Option<PathBuf>) -> PathBuf {
    out.clone().unwrap_or_else(|| dir.join("plots"))
}

fn report(files: &[PathBuf]) {
    for f in files {
        println!("wrote {}", f.display());
    }
}

fn goal(s: &str) -> Goal {
    s.parse().unwrap_or(Goal::Min)
}

pub fn run(args: PlotArgs) -> Result<()> {
    match args.what {
        PlotCommand::Maps(a) => {
            let designs = read_designs(&a.dir)?;
            let chosen = a.pick.choose(&a.dir, &designs)?;
            let figs = map_figures(&a.dir, &designs, &chosen)?;
            report(&write_all(&out_dir(&a.dir, &a.out), &figs)?);
        }
        PlotCommand::Designs(a) => {
            let designs = read_designs(&a.dir)?;
            let fig = scatter(
                &designs,
                &ScatterSpec {
                    x: &a.x,
                    y: &a.y,
                    color: a.color.as_deref(),
                    pareto: a.pareto.then(|| (goal(&a.x_goal), goal(&a.y_goal))),
                },
            )?;
            report(&write_all(&out_dir(&a.dir, &a.out), &[fig])?);
        }
        PlotCommand::Matrix(a) => {
            let designs = read_designs(&a.dir)?;
            let inputs = if a.inputs.is_empty() {
                varying_numeric_inputs(&designs)
            } else {
                a.inputs.clone()
            };
            if inputs.is_empty() {
                bail!(
                    "{}: no numeric input varies in this sweep; name columns with --inputs",
                    a.dir.display()
                );
            }
            let color = a
                .color
                .clone()
                .or_else(|| varying_text_inputs(&designs).into_iter().next());
            let fig = matrix(&designs, &inputs, &a.result, color.as_deref())?;
            report(&write_all(&out_dir(&a.dir, &a.out), &[fig])?);
        }
        PlotCommand::Launches(a) => {
            let designs = read_designs(&a.dir)?;
            let chosen = a.pick.choose(&a.dir, &designs)?;
            let figs = launch_figures(&a.dir, &designs, &chosen)?;
            if figs.is_empty() {
                bail!(
                    "{}: no launch rows for the chosen designs (the sweep asks for none, or they were rejected before running)",
                    a.dir.display()
                );
            }
            report(&write_all(&out_dir(&a.dir, &a.out), &figs)?);
        }
        PlotCommand::Columns(a) => {
            let designs = read_designs(&a.dir)?;
            for c in &designs.columns {
                println!(
                    "{:<36} {:<6} {:<8} {}",
                    c.name,
                    if c.is_numeric() { "number" } else { "text" },
                    if c.unit.is_empty() { "" } else { c.unit.as_str() },
                    c.description
                );
            }
        }
    }
    Ok(())
}
