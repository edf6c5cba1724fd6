// serde_json::json! of `tcvt bench --json` (one flat object of ~40 fields) needs more than 128.
#![recursion_limit = "256"]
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
                  or column names its unit (_deg, _rpm, _kmh).\n\n\
                  Exit status: 0 on success, and also when the reader of stdout goes away \
                  (`tcvt point | head -1` ends quietly, as ripgrep does); 1 on an error, a full \
                  disk included (`tcvt point > /dev/full`); 2 on a usage error; 130 when a sweep \
                  is interrupted (Ctrl-C, SIGTERM)."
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
    /// Unite the finished shards of one sweep into one dataset (designs.parquet, maps/, launches/).
    Collect(cli::collect::CollectArgs),
    /// Simulate a hybrid launch (paper section 4): time series, summary, figures.
    Accel(cli::accel::AccelArgs),
    /// Figures (PNG, SVG) of a sweep folder: maps, Pareto fronts, scatter matrix, launches.
    Plot(cli::plot::PlotArgs),
    /// One self-contained HTML report of a sweep folder (inline SVG, sortable table).
    Report(cli::report::ReportArgs),
}

/// A safety net for `println!` in verbs that do not write through `cli::print_stdout`:
/// std panics when stdout fails. A closed reader (EPIPE) ends the command quietly with 0, any
/// other failure (ENOSPC) with a message and 1, as `print_stdout` would; other panics keep
/// the default report.
fn install_stdout_panic_net() {
    let default = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        let msg = info
            .payload()
            .downcast_ref::<String>()
            .map(String::as_str)
            .or_else(|| info.payload().downcast_ref::<&str>().copied())
            .unwrap_or("");
        if let Some(why) = msg.strip_prefix("failed printing to stdout: ") {
            if why.contains("Broken pipe") {
                std::process::exit(0);
            }
            cli::note_line(format_args!("tcvt: error: writing to stdout: {why}"));
            std::process::exit(1);
        }
        default(info)
    }));
}

fn main() -> std::process::ExitCode {
    install_stdout_panic_net();
    let cli = Cli::parse();
    match run(cli) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) if e.downcast_ref::<cli::StdoutClosed>().is_some() => std::process::ExitCode::SUCCESS,
        Err(e) => {
            // One readable chain of causes, whatever RUST_BACKTRACE says; never a panic
            // when stderr is gone.
            cli::note_line(format_args!("tcvt: error: {e:#}"));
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
        Command::Collect(a) => cli::collect::run(a),
        Command::Accel(a) => cli::accel::run(a),
        Command::Plot(a) => cli::plot::run(a),
        Command::Report(a) => cli::report::run(a),
    }
}
