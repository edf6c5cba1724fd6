//! `tcvt validate`: random points across the design space and operating range, solved on
//! the CPU (f64) and the GPU (f32); worst deviation per output and status agreement.
//! Exits non-zero past the tolerances (see `tcvt::batch::validate::Tolerances`).

use anyhow::{bail, Context, Result};
use clap::Args;
use std::time::Instant;
use tcvt::batch::validate::{compare, random_jobs, Tolerances};
use tcvt::batch::{solve_cpu, BackendChoice, Solver};
use tcvt::physics::{Search, SolverConfig};

#[derive(Debug, Args)]
pub struct ValidateArgs {
    /// Number of random (design, operating point) jobs.
    #[arg(long, default_value_t = 2000)]
    pub points: usize,
    /// Seed of the random draw.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Print one JSON object (the full report) instead of the human summary.
    #[arg(long)]
    pub json: bool,
    /// The balances' root search, on both backends: `newton` (`Search::Newton`, the
    /// default, with the slip rate and a coarse first phase; on the GPU that phase is a
    /// batch pass of its own), `guided` (`Search::Guided`, derivative-free) or
    /// `bracketed` (`Search::Bracketed`, the search before issue 9).
    #[arg(long, default_value = "newton", value_parser = ["guided", "bracketed", "newton"])]
    pub search: String,
}

pub fn run(args: ValidateArgs) -> Result<()> {
    if args.points == 0 {
        bail!("--points = 0: allowed range [1, inf)");
    }
    let gpu = Solver::new(BackendChoice::Gpu).context("tcvt validate needs a GPU adapter")?;
    let (designs, jobs) = random_jobs(args.points, args.seed);
    let search = match args.search.as_str() {
        "bracketed" => Search::Bracketed,
        "guided" => Search::Guided,
        _ => Search::Newton,
    };
    let cfg = SolverConfig {
        search,
        ..gpu.config().clone()
    };
    let gpu = gpu.with_config(cfg.clone());
    let t = Instant::now();
    let cpu_rows = solve_cpu(&designs, &jobs, &cfg);
    let cpu_s = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let gpu_rows = gpu.solve(&designs, &jobs)?;
    let gpu_s = t.elapsed().as_secs_f64();
    let report = compare(
        &designs,
        &jobs,
        &cpu_rows,
        &gpu_rows,
        &cfg,
        &Tolerances::default(),
    );
    if args.json {
        let v = serde_json::json!({
            "adapter": gpu.device_name(),
            "seed": args.seed,
            "search": args.search,
            "cpu_seconds": cpu_s,
            "gpu_seconds": gpu_s,
            "report": report,
        });
        println!("{}", serde_json::to_string_pretty(&v)?);
    } else {
        println!("adapter: {}", gpu.device_name());
        println!("seed {}  cpu {:.2} s  gpu {:.2} s", args.seed, cpu_s, gpu_s);
        print!("{}", report.summary());
    }
    if !report.pass {
        bail!("GPU and CPU disagree past the tolerances");
    }
    Ok(())
}
