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
    /// Print a design file (the paper's Table 3 by default) to copy and edit.
    Design(cli::design::DesignArgs),
    /// Run a design-space sweep (TOML file, or the built-in default) into Parquet tables.
    Sweep(cli::sweep::SweepArgs),
    /// Simulate a hybrid launch (paper section 4): time series, summary, figures.
    Accel(cli::accel::AccelArgs),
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
        Command::Design(a) => cli::design::run(a),
        Command::Sweep(a) => cli::sweep::run(a),
        Command::Accel(a) => cli::accel::run(a),
    }
}
