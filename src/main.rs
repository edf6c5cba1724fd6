//! The `tcvt` command line. SI units everywhere unless a flag names its unit
//! (`--theta-deg`, `--speed-kmh`).

mod cli;

use clap::{Parser, Subcommand};

#[derive(Debug, Parser)]
#[command(
    name = "tcvt",
    version,
    about = "GPU-accelerated design-space explorer for hybrid powertrains with a half-toroidal CVT",
    long_about = "GPU-accelerated design-space explorer for hybrid powertrains with a half-toroidal CVT.\n\
                  All quantities are SI (m, N, Pa, Pa·s, rad, rad/s, N·m, W, J, s) unless the flag \
                  or column names its unit (_deg, _rpm, _kmh)."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Solve one cavity operating point (CPU reference, f64).
    Point(cli::point::PointArgs),
    /// List the GPU adapters wgpu sees and which one `--backend auto` picks.
    Info(cli::info::InfoArgs),
    /// Solve random points on the CPU (f64) and the GPU (f32) and compare them.
    Validate(cli::validate::ValidateArgs),
    /// Cavity solves/s and traction integrals/s: CPU 1 thread, CPU all threads, GPU.
    Bench(cli::bench::BenchArgs),
    /// Print a design file (the paper's Table 3 by default) to copy and edit.
    Design(cli::design::DesignArgs),
    /// Run a design-space sweep (TOML file, or the built-in default) into Parquet tables.
    Sweep(cli::sweep::SweepArgs),
    /// Simulate a hybrid launch (paper section 4): time series, summary, figures.
    Accel(cli::accel::AccelArgs),
    /// Figures (PNG, SVG) of a sweep folder: maps, Pareto fronts, scatter matrix, launches.
    Plot(cli::plot::PlotArgs),
    /// One self-contained HTML report of a sweep folder (inline SVG, sortable table).
    Report(cli::report::ReportArgs),
}

fn main() -> std::process::ExitCode {
    let cli = Cli::parse();
    match run(cli) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            // One readable chain of causes, whatever RUST_BACKTRACE says.
            eprintln!("tcvt: error: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}

fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Point(a) => cli::point::run(a),
        Command::Info(a) => cli::info::run(a),
        Command::Validate(a) => cli::validate::run(a),
        Command::Bench(a) => cli::bench::run(a),
        Command::Design(a) => cli::design::run(a),
        Command::Sweep(a) => cli::sweep::run(a),
        Command::Accel(a) => cli::accel::run(a),
        Command::Plot(a) => cli::plot::run(a),
        Command::Report(a) => cli::report::run(a),
    }
}
