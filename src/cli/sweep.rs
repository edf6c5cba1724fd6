//! `tcvt sweep`: run a design-space sweep into a folder of Parquet tables.

use anyhow::{Context, Result};
use clap::Args;
use std::io::IsTerminal;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};
use tcvt::batch::{BackendChoice, Job, Solver};
use tcvt::fields::fmt_num;
use tcvt::physics::OperatingPoint;
use tcvt::sweep::generate::id_hex;
use tcvt::sweep::layout::shard_from_env;
use tcvt::sweep::runner::default_chunk;
use tcvt::sweep::spec::Target;
use tcvt::sweep::{self, Layout, Progress, Report, RunOptions, Shard, SweepError, SweepSpec};

#[derive(Debug, Args)]
#[command(
    after_help = "Output (DIR): designs.parquet (one row per design: inputs, design_id, status, \
map summaries), maps/chunk=NNNNNN/part-0.parquet (one row per design × operating point), \
designs/chunk=NNNNNN/part-0.parquet (per-chunk design rows), launches/chunk=NNNNNN/part-0.parquet \
(launch time series, when the sweep asks for launches), sweep.json (layout and a hash of every \
input that defines a result: a --resume with a changed input is refused, naming it), \
_chunks/chunk=NNNNNN.json (a chunk's files and row counts, written last: a chunk is complete only \
when they match), _SUCCESS or _SUCCESS-shard-K-of-N (the run or shard finished; a rerun is a no-op). \
Every column carries its SI unit in the Parquet field metadata (key `unit`) and in the file key \
`units`. One writer per shard: a second sweep into the folder is refused while the first runs \
(.tcvt-lock-K-of-N; a lock left by a killed run is taken over). Ctrl-C (or SIGTERM) stops at the \
next solver slice, drops the unfinished chunk and leaves only complete files (exit status 130); \
--resume finishes the sweep. On a cluster: --shard auto in an array job (docs/cluster.md), then \
`tcvt collect OUT DIR...`."
)]
pub struct SweepArgs {
    /// Sweep file (TOML). Without one: the built-in default (the paper's three motor
    /// placements × a small geometry study; under a minute on two CPU cores).
    pub file: Option<PathBuf>,
    /// Output folder (created if missing).
    #[arg(short = 'o', long = "out", value_name = "DIR", required_unless_present_any = ["dry_run", "print_default"])]
    pub out: Option<PathBuf>,
    /// Backend for the cavity solves.
    #[arg(long, value_enum, default_value_t = BackendChoice::Auto)]
    pub backend: BackendChoice,
    /// Run only shard K of N (1-based): chunks c with c mod N = K-1. The union of all N
    /// shards equals the one-machine run. `auto`: K and N from the array job's environment
    /// (Slurm SLURM_ARRAY_TASK_ID/_MIN/_COUNT, Kubernetes JOB_COMPLETION_INDEX with --shards,
    /// AWS Batch AWS_BATCH_JOB_ARRAY_INDEX/_SIZE); stderr says which it used.
    #[arg(long = "shard", value_name = "K/N|auto", default_value = "1/1")]
    pub shard_arg: ShardArg,
    /// The number of shards for `--shard auto` where the scheduler does not export it
    /// (a Kubernetes Indexed Job's completions).
    #[arg(long, value_name = "N")]
    pub shards: Option<u32>,
    /// The shard this run takes (resolved from `--shard`).
    #[arg(skip)]
    pub shard: Shard,
    /// Skip chunks already complete in DIR and finish the rest.
    #[arg(long)]
    pub resume: bool,
    /// Run only the first N designs (needed for sweeps above 1,000,000 designs).
    #[arg(long, value_name = "N")]
    pub limit: Option<u64>,
    /// Print the designs, points, and estimated time and disk, and exit without solving
    /// the sweep (it times a few solves of the first design).
    #[arg(long)]
    pub dry_run: bool,
    /// Designs per chunk (one Parquet file per table per chunk). Default: about 4096
    /// cavity solves per chunk, or the folder's layout when resuming.
    #[arg(long, value_name = "N")]
    pub chunk: Option<u64>,
    /// Print the built-in default sweep file and exit.
    #[arg(long)]
    pub print_default: bool,
    /// No progress and no summary on stderr (errors and warnings still).
    #[arg(short, long)]
    pub quiet: bool,
}

/// `--shard`: `K/N` or `auto`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ShardArg {
    Fixed(Shard),
    Auto,
}

impl std::str::FromStr for ShardArg {
    type Err = SweepError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        if s.trim() == "auto" {
            Ok(ShardArg::Auto)
        } else {
            s.parse().map(ShardArg::Fixed)
        }
    }
}

/// Resolve `--shard` (and `--shards`) into the shard this run takes, saying on stderr where
/// `auto` found it.
fn resolve_shard(args: &SweepArgs) -> Result<Shard> {
    match args.shard_arg {
        ShardArg::Fixed(s) => {
            if let Some(n) = args.shards {
                anyhow::bail!("--shards {n}: only with --shard auto (--shard {s} names its count)");
            }
            Ok(s)
        }
        ShardArg::Auto => {
            let a = shard_from_env(&|k| std::env::var(k).ok(), args.shards)?;
            if !args.quiet {
                note!("tcvt sweep: --shard auto: shard {} from {}", a.shard, a.from);
            }
            Ok(a.shard)
        }
    }
}

static STOP: AtomicBool = AtomicBool::new(false);

extern "C" fn on_signal(_: libc::c_int) {
    // A second Ctrl-C exits at once (the .tmp files of the chunk in flight remain; a
    // --resume removes them). async-signal-safe: an atomic swap and _exit only.
    if STOP.swap(true, Ordering::SeqCst) {
        unsafe { libc::_exit(130) };
    }
}

fn install_signal_handlers() {
    let handler = on_signal as extern "C" fn(libc::c_int) as libc::sighandler_t;
    // SAFETY: the handler only touches an atomic and calls _exit.
    unsafe {
        libc::signal(libc::SIGINT, handler);
        libc::signal(libc::SIGTERM, handler);
    }
}

fn fmt_duration(s: f64) -> String {
    if !s.is_finite() {
        "?".into()
    } else if s < 120.0 {
        format!("{s:.0} s")
    } else if s < 7200.0 {
        format!("{:.1} min", s / 60.0)
    } else {
        format!("{:.1} h", s / 3600.0)
    }
}

fn fmt_bytes(b: f64) -> String {
    if b < 1e6 {
        format!("{:.0} kB", b / 1e3)
    } else if b < 1e9 {
        format!("{:.1} MB", b / 1e6)
    } else {
        format!("{:.2} GB", b / 1e9)
    }
}

/// Compressed sizes per row measured on sweeps/geometry.toml (zstd level 3): 132 B per map
/// row; 121 B per design row in designs/ plus 96 B in the assembled designs.parquet.
const MAP_ROW_BYTES: f64 = 135.0;
const DESIGN_ROW_BYTES: f64 = 220.0;
/// Compressed size of one launch time-series row (measured on the default sweep).
const LAUNCH_ROW_BYTES: f64 = 210.0;
/// Cavity solves per launch time step (the ratio/torque iteration, docs/launch.md: 4-6).
const LAUNCH_ITERATIONS: f64 = 5.0;

/// How often a progress line goes to stderr when it is not a terminal (a log file).
const LOG_LINE_EVERY: Duration = Duration::from_secs(10);
/// How often the terminal's progress bar is redrawn at most.
const BAR_REDRAW_EVERY: Duration = Duration::from_millis(100);

fn load_spec(args: &SweepArgs) -> Result<SweepSpec> {
    Ok(match &args.file {
        Some(p) => SweepSpec::load(p)?,
        None => sweep::default_spec()?,
    })
}

/// How progress is shown.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Mode {
    /// stderr is a terminal: one bar redrawn in place.
    Bar,
    /// stderr is a file or pipe (a batch job's log): a plain line every [`LOG_LINE_EVERY`].
    Lines,
    /// `--quiet`.
    Quiet,
}

/// Progress on stderr: a live bar with designs/s, cavity solves/s and ETA on a terminal,
/// periodic plain lines otherwise, nothing with `--quiet`. Notes (a stale lock taken over,
/// a chunk redone) are shown in every mode.
struct Reporter {
    mode: Mode,
    last: Option<Instant>,
    /// A bar is on the current line (clear it before a note).
    bar_shown: bool,
}

impl Reporter {
    fn new(quiet: bool) -> Reporter {
        Reporter {
            mode: if quiet {
                Mode::Quiet
            } else if std::io::stderr().is_terminal() {
                Mode::Bar
            } else {
                Mode::Lines
            },
            last: None,
            bar_shown: false,
        }
    }

    /// End the bar's line (before other output).
    fn end_bar(&mut self) {
        if self.bar_shown {
            super::note_raw("\n");
            self.bar_shown = false;
        }
    }
}

/// `chunk 3/10  designs 40/100 (20 resumed)  12.5 designs/s  1500 solves/s  ETA 5 s`.
fn progress_line(p: &Progress) -> String {
    let secs = p.elapsed.as_secs_f64().max(1e-9);
    let run = p.designs_run as f64 + p.designs_in_flight;
    let rate = run / secs;
    let left = (p.designs_total - p.designs_skipped) as f64 - run;
    let done = p.chunks_done == p.chunks_total;
    let eta = if done {
        "done".into()
    } else if rate > 0.0 {
        fmt_duration(left.max(0.0) / rate)
    } else {
        "?".into()
    };
    format!(
        "chunk {}/{}  designs {:.0}/{}{}  {:.1} designs/s  {:.0} solves/s  ETA {eta}",
        p.chunks_done,
        p.chunks_total,
        run + p.designs_skipped as f64,
        p.designs_total,
        if p.designs_skipped > 0 {
            format!(" ({} resumed)", p.designs_skipped)
        } else {
            String::new()
        },
        rate,
        p.solves as f64 / secs,
    )
}

impl Report for Reporter {
    fn progress(&mut self, p: &Progress) {
        let done = p.chunks_done == p.chunks_total;
        let due = |every: Duration, last: Option<Instant>| last.is_none_or(|t| t.elapsed() >= every);
        match self.mode {
            Mode::Quiet => {}
            Mode::Bar => {
                if !(done || due(BAR_REDRAW_EVERY, self.last)) {
                    return;
                }
                let width = 24usize;
                let filled = (width as u64 * p.chunks_done / p.chunks_total.max(1)) as usize;
                super::note_raw(&format!(
                    "\r\x1b[2K[{}{}] {}",
                    "#".repeat(filled),
                    " ".repeat(width - filled),
                    progress_line(p)
                ));
                self.bar_shown = true;
                self.last = Some(Instant::now());
                if done {
                    self.end_bar();
                }
            }
            Mode::Lines => {
                if done || due(LOG_LINE_EVERY, self.last) {
                    note!("tcvt sweep: {}", progress_line(p));
                    self.last = Some(Instant::now());
                }
            }
        }
    }

    fn note(&mut self, message: &str) {
        if self.bar_shown {
            super::note_raw("\r\x1b[2K");
            self.bar_shown = false;
        }
        note!("tcvt sweep: {message}");
    }
}

pub fn run(mut args: SweepArgs) -> Result<()> {
    if args.print_default {
        return super::print_stdout(sweep::DEFAULT_SWEEP);
    }
    args.shard = resolve_shard(&args)?;
    let spec = load_spec(&args)?;
    spec.check_size(args.limit)?;
    if args.chunk == Some(0) {
        return Err(SweepError::BadChunk.into());
    }
    let solver = Solver::new(args.backend).context("choosing the backend")?;
    if args.dry_run {
        return dry_run(&spec, &solver, &args);
    }
    let out = args.out.clone().context("-o DIR is required")?;
    install_signal_handlers();
    let opts = RunOptions {
        out: out.clone(),
        shard: args.shard,
        resume: args.resume,
        limit: args.limit,
        chunk: args.chunk,
    };
    let mut reporter = Reporter::new(args.quiet);
    if !args.quiet {
        note!(
            "tcvt sweep: {} ({}): {} designs × {} points{}, backend {} ({}), shard {}, into {}",
            spec.name,
            spec.file,
            opts.limit.map_or(spec.total, |l| l.min(spec.total)),
            spec.grid.points(),
            if spec.launches.is_empty() {
                String::new()
            } else {
                format!(
                    " × launches {:?} (dt {} s, drive cycles {} s)",
                    spec.launches,
                    spec.launch_dt,
                    sweep::spec::CYCLE_DT
                )
            },
            solver.backend_name(),
            solver.device_name(),
            opts.shard,
            out.display()
        );
    }
    let res = sweep::run(&spec, &solver, &opts, &STOP, &mut reporter);
    reporter.end_bar();
    let sum = match res {
        Ok(s) => s,
        Err(e @ SweepError::Interrupted { .. }) => {
            note!("tcvt sweep: {e}");
            std::process::exit(130);
        }
        Err(e) => return Err(e.into()),
    };
    if args.quiet {
        return Ok(());
    }
    if sum.already_complete {
        note!(
            "tcvt sweep: shard {} is already complete in {} ({}): nothing to do",
            opts.shard,
            out.display(),
            sum.success_file.display()
        );
        return Ok(());
    }
    let total = sum.total.as_secs_f64().max(1e-9);
    note!(
        "tcvt sweep: {} designs solved ({} skipped as complete), {} cavity solves, {} map rows in {:.2} s: \
         {:.1} designs/s, {:.0} cavity solves/s; map solve {:.2} s, launches {:.2} s ({} launches, {} cavity solves, \
         {} time-series rows), Parquet writing {:.3} s ({:.1}% of the run), generating {:.3} s",
        sum.designs_run,
        sum.designs_skipped,
        sum.solves + sum.launch_solves,
        sum.map_rows,
        total,
        sum.designs_run as f64 / total,
        (sum.solves + sum.launch_solves) as f64 / total,
        sum.solve.as_secs_f64(),
        sum.launch.as_secs_f64(),
        sum.launches_run,
        sum.launch_solves,
        sum.launch_rows,
        sum.write.as_secs_f64(),
        100.0 * sum.write.as_secs_f64() / total,
        sum.generate.as_secs_f64(),
    );
    if sum.assembled {
        note!("tcvt sweep: wrote {}", out.join("designs.parquet").display());
    } else {
        note!(
            "tcvt sweep: shard {} done ({}); once every shard has finished, `tcvt collect OUT DIR...` unites \
             them into one dataset (or, in one shared folder, a final unsharded `tcvt sweep FILE -o {} --resume` \
             assembles designs.parquet there)",
            opts.shard,
            sum.success_file.display(),
            out.display()
        );
    }
    Ok(())
}

fn dry_run(spec: &SweepSpec, solver: &Solver, args: &SweepArgs) -> Result<()> {
    let plan = DryRunPlan::new(spec, args);
    print_plan(spec, &plan, args);
    let timing = time_first_design(spec, solver)?;
    print_estimate(spec, solver, &plan, &timing);
    print_first_designs(spec, &plan);
    Ok(())
}

/// What a dry run counts: the layout, and the work this shard owns.
struct DryRunPlan {
    layout: Layout,
    /// Points per design.
    ppd: usize,
    own_chunks: u64,
    own_designs: u64,
    /// Map solves: designs differing only in powertrain parameters share their cavity's.
    solves: u64,
    /// Time steps of one design's launches (all requested profiles).
    launch_steps: f64,
}

impl DryRunPlan {
    fn new(spec: &SweepSpec, args: &SweepArgs) -> Self {
        let ppd = spec.grid.points();
        let launch_steps = spec.launch_steps_per_design();
        let chunk = args.chunk.unwrap_or_else(|| default_chunk(ppd, launch_steps));
        let layout = Layout::new(spec, args.limit, chunk);
        let (own_chunks, own_designs) = layout.owned(args.shard);
        let pt_factor: u64 = spec
            .axes
            .iter()
            .filter(|a| a.target.is_powertrain())
            .map(|a| a.values.len() as u64)
            .product::<u64>()
            .max(1);
        DryRunPlan {
            solves: own_designs.div_ceil(pt_factor) * ppd as u64,
            layout,
            ppd,
            own_chunks,
            own_designs,
            launch_steps,
        }
    }

    /// ~LAUNCH_ITERATIONS cavity solves per time step and launch (docs/launch.md).
    fn launch_solves(&self) -> f64 {
        self.own_designs as f64 * self.launch_steps * LAUNCH_ITERATIONS
    }
}

fn print_plan(spec: &SweepSpec, plan: &DryRunPlan, args: &SweepArgs) {
    let layout = &plan.layout;
    println!("sweep        {} ({})", spec.name, spec.file);
    println!(
        "designs      {} in the sweep{}",
        spec.total,
        if layout.designs < spec.total {
            format!(", first {} run (--limit)", layout.designs)
        } else {
            String::new()
        }
    );
    for a in spec.describe_axes() {
        println!("  axis       {a}");
    }
    if let Some(s) = spec.sample {
        println!("  sample     {:?}, {} points, seed {}", s.method, s.count, s.seed);
    }
    println!(
        "points       {} per design ({} tilt × {} torque × {} speed)",
        plan.ppd,
        plan.ppd / (spec.grid.torques.len() * spec.grid.speeds.len()).max(1),
        spec.grid.torques.len(),
        spec.grid.speeds.len()
    );
    println!(
        "chunks       {} of {} designs; shard {} runs {} chunks, {} designs",
        layout.chunks, layout.chunk, args.shard, plan.own_chunks, plan.own_designs
    );
}

/// A timing of the chosen backend on the first design.
struct Timing {
    /// Seconds per cavity solve.
    per_solve: f64,
    /// Points timed.
    points: usize,
}

/// A few solves of the first design through the chosen backend, after one untimed warm-up
/// (thread pool start, caches).
fn time_first_design(spec: &SweepSpec, solver: &Solver) -> Result<Timing> {
    let first = spec.design(0);
    let jobs: Vec<Job> = spec
        .points(&first.design)
        .iter()
        .filter_map(|p| p.theta.map(|t| (t, p)))
        .take(4 * rayon::current_num_threads())
        .map(|(theta, p)| Job {
            design: 0,
            point: OperatingPoint::aligned(theta, p.input_speed, p.input_torque),
        })
        .collect();
    solver.solve(&[first.design], &jobs[..jobs.len().min(1)])?;
    let t = Instant::now();
    solver.solve(&[first.design], &jobs)?;
    Ok(Timing {
        per_solve: t.elapsed().as_secs_f64() / jobs.len().max(1) as f64,
        points: jobs.len(),
    })
}

fn print_estimate(spec: &SweepSpec, solver: &Solver, plan: &DryRunPlan, timing: &Timing) {
    println!(
        "cavity solves {} (≈ {:.2} ms each on {}, timed on {} points of the first design)",
        plan.solves,
        timing.per_solve * 1e3,
        solver.device_name(),
        timing.points
    );
    let launch_solves = plan.launch_solves();
    if !spec.launches.is_empty() {
        println!(
            "launches     {:?} at dt {} s (drive cycles at {} s): {} launches, ≈ {:.0} time steps and ≈ {:.0} cavity solves ({} per step)",
            spec.launches,
            spec.launch_dt,
            sweep::spec::CYCLE_DT,
            plan.own_designs * spec.launches.len() as u64,
            plan.own_designs as f64 * plan.launch_steps,
            launch_solves,
            LAUNCH_ITERATIONS
        );
    }
    println!(
        "time         ≈ {}",
        fmt_duration((plan.solves as f64 + launch_solves) * timing.per_solve)
    );
    println!(
        "disk         ≈ {} (≈ {} B per map row, {} B per design row, {} B per launch step row, zstd)",
        fmt_bytes(
            plan.own_designs as f64
                * (plan.ppd as f64 * MAP_ROW_BYTES + DESIGN_ROW_BYTES + plan.launch_steps * LAUNCH_ROW_BYTES)
        ),
        MAP_ROW_BYTES,
        DESIGN_ROW_BYTES,
        LAUNCH_ROW_BYTES
    );
}

/// A number to 7 significant digits, printed readably (`900`, not `899.9999999999999`).
fn short_num(v: f64) -> String {
    fmt_num(format!("{v:.6e}").parse().unwrap_or(v))
}

/// The first designs of the run (at most 10): index, id and every axis's value.
fn print_first_designs(spec: &SweepSpec, plan: &DryRunPlan) {
    let designs = plan.layout.designs;
    let show = designs.min(10);
    println!("first {show} designs:");
    for i in 0..show {
        let g = spec.design(i);
        let label = |t: Target| match t {
            Target::Lubricant => g.lubricant_preset.to_string(),
            Target::Placement => g.powertrain.placement.as_str().to_string(),
            Target::RollerRollingRadius => g.design.geometry.roller_rolling_radius.as_str().to_string(),
            Target::Design(_) | Target::Motor(_) => {
                let info = t.info().expect("numeric targets have a field");
                let v = short_num(t.value(&g.design, &g.powertrain).unwrap_or(f64::NAN));
                match info.unit {
                    "-" => v,
                    unit => format!("{v} {unit}"),
                }
            }
        };
        let parts: Vec<String> = spec
            .axes
            .iter()
            .map(|a| (&a.key, a.target))
            .chain(spec.sampled.iter().map(|s| (&s.key, s.target)))
            .map(|(key, t)| format!("{key}={}", label(t)))
            .collect();
        println!("  {i:>6}  {}  {}", id_hex(g.design_id), parts.join("  "));
    }
    if designs > show {
        println!("  ... {} more", designs - show);
    }
}
