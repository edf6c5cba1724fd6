//! The chunked sweep runner: designs are cut into chunks of consecutive indices ([`Layout`]);
//! each chunk goes through four phases — generate (designs, their unique cavities and the
//! solver jobs), solve the maps through [`Solver`] (one batch, in slices on the CPU), run
//! its launches in lockstep with ONE [`run_launches`] call, write its Parquet files and then
//! its manifest — so memory is bounded by one chunk (designs × points) whatever the sweep
//! size. The folder layout is described in [`super::layout`].
//!
//! Integrity: the folder is locked per shard ([`super::lock`]); `sweep.json` records a hash of
//! every input that defines a result and a run whose inputs differ is refused, saying what
//! changed; a chunk is complete only when its manifest matches the layout and its files
//! ([`super::manifest`]); every file is written to `NAME.tmp` and renamed when complete, and
//! no temporary survives an error (stale ones of a killed run are removed by the next run).
//! `--resume` skips complete chunks; `--shard K/N` runs the chunks `c` with
//! `c mod N = K − 1` and marks itself done with `_SUCCESS-shard-K-of-N`; a rerun of a
//! finished run or shard is a no-op.

use super::generate::{Generated, PointSpec};
use super::layout::{
    chunk_manifest_path, tmp_of, with_vehicle_maps, Inputs, LayoutFile, DESIGNS_FILE, LAYOUT_FILE,
};
use super::lock::{pid_alive, FolderLock};
use super::manifest::{success_files, success_name, ChunkManifest, Success};
use super::spec::{is_cycle, launch_profile, runs, SpecError, SweepSpec, CYCLE_DT, LAUNCHES};
use super::tables::{
    design_columns, launch_columns, map_columns, push_design_row, push_launch_row, push_map_row, summarise,
    vehicle_maps_columns, LaunchCell, VehicleMapRow,
};
use crate::batch::{BackendKind, BatchError, Job, Solver};
use crate::design::Design;
use crate::output::{balanced_row_group_rows, read_batches, OutputError, TableWriter};
use crate::physics::{CavityResult, OperatingPoint, Status};
use crate::vehicle::cavity_map::CavityMap;
use crate::vehicle::launch::{run_launches, LaunchCase, LaunchOutcome};
use crate::vehicle::motor::{rad_s_to_rpm, Motor};
use crate::vehicle::{Vehicle, VehicleError};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

pub use super::layout::{
    default_chunk, designs_chunk_path, launches_path, maps_path, vehicle_maps_path, Layout, Shard,
};

#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    #[error(transparent)]
    Spec(#[from] SpecError),
    #[error(transparent)]
    Output(#[from] OutputError),
    #[error(transparent)]
    Batch(#[from] BatchError),
    #[error("launches: {0}")]
    Vehicle(#[from] VehicleError),
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{path}: {message}")]
    Layout { path: PathBuf, message: String },
    #[error("{path}: {message}")]
    Locked { path: PathBuf, message: String },
    #[error("interrupted: {written} chunk(s) written this run; only complete files are left; rerun with --resume to finish")]
    Interrupted { written: u64 },
    #[error("--shard {0}: expected K/N with 1 ≤ K ≤ N (e.g. 2/8), or auto")]
    BadShard(String),
    #[error("--shard auto: {0}")]
    AutoShard(String),
    #[error("--chunk 0: a chunk holds at least one design")]
    BadChunk,
}

#[derive(Debug, Clone)]
pub struct RunOptions {
    pub out: PathBuf,
    pub shard: Shard,
    pub resume: bool,
    /// Run only the first N designs.
    pub limit: Option<u64>,
    /// Designs per chunk; default from the manifest, else [`default_chunk`].
    pub chunk: Option<u64>,
}

/// Jobs per solver call and CPU thread on the CPU backend (a stop request is checked
/// between calls).
pub const CPU_SLICE_JOBS_PER_THREAD: usize = 128;

/// The launch `launch` (a name of [`LAUNCHES`] or a cycle of [`super::spec::CYCLES`], at [`CYCLE_DT`]) of design `g`: the sweep's vehicle
/// (`spec.vehicle`) with the design's motor power, maximum speed and λ, its cavity
/// design, placement, the named profile, the sweep's time step and cavity model. None for an
/// unknown name.
pub fn launch_case(spec: &SweepSpec, vehicle: &Vehicle, g: &Generated, launch: &str) -> Option<LaunchCase> {
    let pt = &g.powertrain;
    let mut vehicle = vehicle.clone();
    vehicle.motor = Motor {
        power: pt.motor_power,
        max_speed_rpm: rad_s_to_rpm(pt.motor_max_speed),
        lambda: pt.motor_lambda,
    };
    Some(LaunchCase {
        vehicle,
        design: g.design,
        placement: pt.placement,
        profile: launch_profile(launch)?,
        dt: if is_cycle(launch) {
            CYCLE_DT
        } else {
            spec.launch_dt
        },
        cavity: spec.launch_cavity,
    })
}

/// Progress after each chunk (written or skipped), and within a chunk after each solver
/// call.
#[derive(Debug, Clone, Copy)]
pub struct Progress {
    pub chunks_done: u64,
    pub chunks_total: u64,
    /// Designs solved by this run so far.
    pub designs_run: u64,
    /// Designs found complete and skipped (`--resume`).
    pub designs_skipped: u64,
    /// Designs this shard owns.
    pub designs_total: u64,
    /// Fraction of the chunk in flight solved so far, in designs (0 between chunks).
    pub designs_in_flight: f64,
    /// Cavity solves (maps and launches) done by this run so far.
    pub solves: u64,
    pub elapsed: Duration,
}

/// What a run reports while it runs.
pub trait Report {
    /// After each chunk and each solver slice.
    fn progress(&mut self, p: &Progress);
    /// Something the user should know (a stale lock taken over, a chunk redone and why).
    fn note(&mut self, message: &str);
}

/// What a run did, with timings for the benchmark.
#[derive(Debug, Clone, Default)]
pub struct RunSummary {
    pub designs_run: u64,
    pub designs_skipped: u64,
    /// Cavity solves asked of the solver (unique cavities × points).
    pub solves: u64,
    /// Map rows written.
    pub map_rows: u64,
    /// Launches run, their cavity solves and time-series rows written.
    pub launches_run: u64,
    pub launch_solves: u64,
    pub launch_rows: u64,
    pub chunks_written: u64,
    pub chunks_skipped: u64,
    /// Whether designs.parquet was assembled (unsharded runs with every chunk complete).
    pub assembled: bool,
    /// The run or shard had finished before (its `_SUCCESS` matched): nothing was done.
    pub already_complete: bool,
    /// The success manifest written or found (`DIR/_SUCCESS`, `DIR/_SUCCESS-shard-K-of-N`).
    pub success_file: PathBuf,
    pub generate: Duration,
    /// Map solves.
    pub solve: Duration,
    /// Launches (their cavity solves and the vehicle model around them).
    pub launch: Duration,
    pub write: Duration,
    pub total: Duration,
}

/// Key-value metadata every file of the run carries.
pub fn file_metadata(
    spec: &SweepSpec,
    solver: &Solver,
    table: &str,
    layout: &Layout,
) -> Vec<(String, String)> {
    vec![
        ("table".into(), table.into()),
        ("sweep_name".into(), spec.name.clone()),
        ("sweep_file".into(), spec.file.clone()),
        ("sweep_text".into(), spec.text.clone()),
        ("sweep_hash".into(), super::layout::hash_text(&spec.text)),
        ("sweep_designs".into(), layout.designs.to_string()),
        ("chunk_designs".into(), layout.chunk.to_string()),
        ("backend".into(), solver.backend_name().into()),
        ("adapter".into(), solver.device_name()),
        (
            "launches".into(),
            if spec.launches.is_empty() {
                "none requested".into()
            } else {
                format!(
                    "{:?}, dt {} s, cavity model {}, {} with each design's motor",
                    spec.launches,
                    spec.launch_dt,
                    spec.launch_cavity,
                    if spec.inputs.iter().any(|f| f.key == "vehicle.file") {
                        "the vehicle of [vehicle] file (sweep_text)"
                    } else {
                        "default vehicle (data/vehicle.toml)"
                    }
                )
            },
        ),
    ]
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> SweepError + '_ {
    move |e| SweepError::Io {
        path: path.to_path_buf(),
        source: e,
    }
}

/// Removes the listed files and their temporaries when dropped, unless disarmed: an error
/// (a full disk, a failed rename) leaves neither a `*.tmp` nor an unmanifested file.
struct Cleanup(Vec<PathBuf>);

impl Cleanup {
    fn disarm(mut self) {
        self.0.clear();
    }
}

impl Drop for Cleanup {
    fn drop(&mut self) {
        for p in &self.0 {
            let _ = std::fs::remove_file(tmp_of(p));
            let _ = std::fs::remove_file(p);
        }
    }
}

/// Whether `dir` holds chunk data (any file under maps/, designs/, launches/, _chunks/, or
/// designs.parquet).
fn has_chunk_data(dir: &Path) -> bool {
    dir.join(DESIGNS_FILE).exists()
        || ["maps", "designs", "launches", "_chunks"]
            .iter()
            .any(|t| std::fs::read_dir(dir.join(t)).is_ok_and(|mut d| d.next().is_some()))
}

/// Check `DIR/sweep.json` against this run, or write it; returns the folder's layout.
fn check_layout(spec: &SweepSpec, opts: &RunOptions, inputs: Inputs) -> Result<LayoutFile, SweepError> {
    let out = &opts.out;
    let path = out.join(LAYOUT_FILE);
    let refuse = |m: String| SweepError::Layout {
        path: path.clone(),
        message: format!(
            "this folder holds another sweep ({m}); use a new folder, or rerun with the folder's inputs \
             (the same sweep and input files, backend, --limit and --chunk)"
        ),
    };
    let continue_as = |was: LayoutFile| {
        let layout = Layout::new(spec, opts.limit, opts.chunk.unwrap_or(was.chunk_designs));
        let now = LayoutFile::new(spec, &layout, inputs.clone());
        match now.mismatch(&was) {
            Some(m) => Err(refuse(m)),
            None => Ok(now),
        }
    };
    if let Some(was) = LayoutFile::read(out)? {
        return continue_as(was);
    }
    if has_chunk_data(out) {
        // Another shard of a shared folder may have laid it out just now.
        if let Some(was) = LayoutFile::read(out)? {
            return continue_as(was);
        }
        return Err(SweepError::Layout {
            path: path.clone(),
            message:
                "missing, but the folder holds chunk files: their layout and inputs are unknown, so none \
                      of them can count as complete; restore sweep.json or use a new folder"
                    .into(),
        });
    }
    let layout = Layout::new(
        spec,
        opts.limit,
        opts.chunk
            .unwrap_or_else(|| default_chunk(spec.grid.points(), spec.launch_steps_per_design())),
    );
    let now = LayoutFile::new(spec, &layout, inputs);
    // Another shard may have written it first: then it must be the same layout.
    let placed = now.create(out)?;
    match now.mismatch(&placed) {
        Some(m) => Err(refuse(m)),
        None => Ok(now),
    }
}

/// Remove what a killed run of this shard left: temporaries of its chunks, manifests and
/// (unsharded) designs.parquet, and layout temporaries of dead processes.
fn remove_stale_tmps(out: &Path, layout: &Layout, shard: Shard) -> Result<(), SweepError> {
    let mut stale: Vec<PathBuf> = Vec::new();
    for c in (0..layout.chunks).filter(|c| shard.owns(*c)) {
        for p in [
            maps_path(out, c),
            launches_path(out, c),
            vehicle_maps_path(out, c),
            designs_chunk_path(out, c),
            chunk_manifest_path(out, c),
        ] {
            stale.push(tmp_of(&p));
        }
    }
    stale.push(tmp_of(&out.join(success_name(shard))));
    if shard.count == 1 {
        stale.push(tmp_of(&out.join(DESIGNS_FILE)));
    }
    for e in std::fs::read_dir(out).map_err(io(out))?.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        let pid = name
            .strip_prefix("sweep.json.")
            .and_then(|r| r.strip_suffix(".tmp"))
            .and_then(|p| p.parse::<u32>().ok());
        if pid.is_some_and(|p| !pid_alive(p)) {
            stale.push(e.path());
        }
    }
    for t in stale {
        if t.exists() {
            std::fs::remove_file(&t).map_err(io(&t))?;
        }
    }
    Ok(())
}

/// Everything a chunk needs that is fixed for the run.
struct Ctx<'a> {
    spec: &'a SweepSpec,
    solver: &'a Solver,
    vehicle: Vehicle,
    out: &'a Path,
    layout: Layout,
    layout_hash: String,
    with_launches: bool,
    with_vehicle_maps: bool,
    maps_meta: Vec<(String, String)>,
    launches_meta: Vec<(String, String)>,
    designs_meta: Vec<(String, String)>,
    stop: &'a AtomicBool,
}

impl Ctx<'_> {
    fn check_stop(&self, sum: &RunSummary) -> Result<(), SweepError> {
        if self.stop.load(Ordering::SeqCst) {
            return Err(SweepError::Interrupted {
                written: sum.chunks_written,
            });
        }
        Ok(())
    }
}

/// Run (or resume) a sweep into `opts.out`.
pub fn run(
    spec: &SweepSpec,
    solver: &Solver,
    opts: &RunOptions,
    stop: &AtomicBool,
    report: &mut dyn Report,
) -> Result<RunSummary, SweepError> {
    let t0 = Instant::now();
    spec.check_size(opts.limit)?;
    if opts.chunk == Some(0) {
        return Err(SweepError::BadChunk);
    }
    let out = &opts.out;
    let shard = opts.shard;
    std::fs::create_dir_all(out).map_err(io(out))?;
    let _lock = FolderLock::acquire(out, shard, &mut |m| report.note(&m))?;
    let vehicle = spec.vehicle.clone();
    let lf = check_layout(spec, opts, Inputs::new(spec, &vehicle, solver.backend_name()))?;
    let layout = lf.layout();
    let mut sum = RunSummary {
        success_file: out.join(success_name(shard)),
        ..Default::default()
    };
    let (chunks_total, designs_total) = layout.owned(shard);
    // A finished run or shard: nothing to do, whether --resume was given or not.
    if let Some(s) = Success::read(&sum.success_file)? {
        match s.mismatch(out, &lf.layout_hash) {
            None => {
                sum.already_complete = true;
                sum.chunks_skipped = chunks_total;
                sum.designs_skipped = designs_total;
                sum.assembled = shard.count == 1;
                sum.total = t0.elapsed();
                return Ok(sum);
            }
            Some(why) => {
                report.note(&format!(
                    "{} no longer describes the folder ({why}): checking every chunk again",
                    sum.success_file.display()
                ));
                std::fs::remove_file(&sum.success_file).map_err(io(&sum.success_file))?;
            }
        }
    }
    remove_stale_tmps(out, &layout, shard)?;
    let with_launches = !spec.launches.is_empty();
    let with_vehicle_maps = with_vehicle_maps(spec);
    // The chunks this shard owns, lazily (nothing proportional to the designs is held).
    let owned = move || (0..layout.chunks).filter(move |c| shard.owns(*c));
    let complete =
        |c: u64| ChunkManifest::check(out, c, &layout, &lf.layout_hash, with_launches, with_vehicle_maps);
    if !opts.resume {
        if let Some(c) = owned().find(|c| complete(*c).is_ok()) {
            return Err(SweepError::Layout {
                path: out.clone(),
                message: format!(
                    "chunk {c} is already complete here; pass --resume to continue this sweep, or use a new folder"
                ),
            });
        }
    }
    let ctx = Ctx {
        spec,
        solver,
        vehicle,
        out,
        layout,
        layout_hash: lf.layout_hash.clone(),
        with_launches,
        with_vehicle_maps,
        maps_meta: file_metadata(spec, solver, "maps", &layout),
        launches_meta: file_metadata(spec, solver, "launches", &layout),
        designs_meta: file_metadata(spec, solver, "designs", &layout),
        stop,
    };
    let mut progress = Progress {
        chunks_done: 0,
        chunks_total,
        designs_run: 0,
        designs_skipped: 0,
        designs_total,
        designs_in_flight: 0.0,
        solves: 0,
        elapsed: Duration::ZERO,
    };
    // One manifest per owned chunk (files and row counts: small), for the _SUCCESS file.
    let mut manifests: Vec<ChunkManifest> = Vec::with_capacity(chunks_total as usize);
    for c in owned() {
        let range = layout.range(c);
        let n = range.end - range.start;
        ctx.check_stop(&sum)?;
        let done = if opts.resume {
            match complete(c) {
                Ok(m) => Some(m),
                Err(None) => None,
                Err(Some(why)) => {
                    report.note(&format!("chunk {c} is not complete ({why}): running it again"));
                    None
                }
            }
        } else {
            None
        };
        if let Some(m) = done {
            sum.chunks_skipped += 1;
            sum.designs_skipped += n;
            progress.designs_skipped += n;
            manifests.push(m);
        } else {
            let solves_before = progress.solves;
            let m = run_chunk(&ctx, c, &mut sum, &mut |fraction, solves| {
                progress.designs_in_flight = fraction * n as f64;
                progress.solves = solves_before + solves;
                progress.elapsed = t0.elapsed();
                report.progress(&progress);
            })?;
            manifests.push(m);
            progress.designs_in_flight = 0.0;
            progress.solves = sum.solves + sum.launch_solves;
            sum.chunks_written += 1;
            sum.designs_run += n;
            progress.designs_run += n;
        }
        progress.chunks_done += 1;
        progress.elapsed = t0.elapsed();
        report.progress(&progress);
    }
    let tw = Instant::now();
    if shard.count == 1 {
        assemble_designs(out, &layout, &ctx.designs_meta)?;
        sum.assembled = true;
    }
    Success::write(out, shard, &spec.name, &lf.layout_hash, &manifests, sum.assembled)?;
    if shard.count == 1 {
        // The whole folder is one finished dataset now: the shards' markers are superseded.
        for (p, s) in success_files(out)? {
            if s.count > 1 {
                std::fs::remove_file(&p).map_err(io(&p))?;
            }
        }
    }
    sum.write += tw.elapsed();
    sum.total = t0.elapsed();
    Ok(sum)
}

/// Phase 1 of a chunk: its designs, their unique cavities (designs that differ only in
/// powertrain parameters share a cavity's map solves) and one solver job per reachable
/// (cavity, point).
struct ChunkPlan {
    gens: Vec<Generated>,
    /// Cavity of each design (index into `cavities`).
    gen_cavity: Vec<u32>,
    cavities: Vec<Design>,
    /// Points of each cavity.
    points: Vec<Vec<PointSpec>>,
    /// Result slot of (cavity, point): index into the jobs, or None (unreachable θ).
    slot: Vec<Vec<Option<usize>>>,
    jobs: Vec<Job>,
}

fn plan_chunk(spec: &SweepSpec, range: std::ops::Range<u64>) -> ChunkPlan {
    let gens: Vec<Generated> = range.map(|i| spec.design(i)).collect();
    let mut cavity_of: HashMap<u64, u32> = HashMap::new();
    let mut cavities: Vec<Design> = Vec::new();
    let mut points: Vec<Vec<PointSpec>> = Vec::new();
    let gen_cavity: Vec<u32> = gens
        .iter()
        .map(|g| {
            *cavity_of.entry(g.cavity_id).or_insert_with(|| {
                cavities.push(g.design);
                points.push(spec.points(&g.design));
                (cavities.len() - 1) as u32
            })
        })
        .collect();
    let mut jobs = Vec::new();
    let slot = points
        .iter()
        .enumerate()
        .map(|(k, pts)| {
            pts.iter()
                .map(|p| {
                    p.theta.map(|theta| {
                        jobs.push(Job {
                            design: k as u32,
                            point: OperatingPoint::aligned(theta, p.input_speed, p.input_torque),
                        });
                        jobs.len() - 1
                    })
                })
                .collect()
        })
        .collect();
    ChunkPlan {
        gens,
        gen_cavity,
        cavities,
        points,
        slot,
        jobs,
    }
}

/// Phase 2: the map solves. The CPU path takes the jobs in slices so that Ctrl-C is
/// honoured within a second or so; a GPU backend gets the whole chunk in one batch.
fn solve_maps(
    ctx: &Ctx,
    plan: &ChunkPlan,
    sum: &RunSummary,
    on_slice: &mut dyn FnMut(f64, u64),
) -> Result<Vec<CavityResult>, SweepError> {
    let jobs = &plan.jobs;
    let slice = if ctx.solver.kind_for(jobs.len()) == BackendKind::Cpu {
        CPU_SLICE_JOBS_PER_THREAD * rayon::current_num_threads()
    } else {
        jobs.len().max(1)
    };
    let mut results: Vec<CavityResult> = Vec::with_capacity(jobs.len());
    for part in jobs.chunks(slice) {
        ctx.check_stop(sum)?;
        results.extend(ctx.solver.solve(&plan.cavities, part)?);
        if results.len() < jobs.len() {
            on_slice(results.len() as f64 / jobs.len() as f64, results.len() as u64);
        }
    }
    Ok(results)
}

/// Phase 3: one launch case per (design, requested launch), all in ONE lockstep batch. A
/// case the vehicle model rejects (e.g. a motor that could never run at its placement) is
/// reported in its design row and not run.
struct ChunkLaunches {
    /// Per (design, requested launch): index into `outcomes`, or the rejection.
    cells: Vec<Result<usize, &'static str>>,
    outcomes: Vec<LaunchOutcome>,
}

fn run_chunk_launches(ctx: &Ctx, gens: &[Generated]) -> Result<ChunkLaunches, SweepError> {
    let spec = ctx.spec;
    let mut cells = Vec::with_capacity(gens.len() * spec.launches.len());
    let mut cases: Vec<LaunchCase> = Vec::new();
    for g in gens {
        for l in &spec.launches {
            let case = launch_case(spec, &ctx.vehicle, g, l).ok_or_else(|| SpecError::Whole {
                file: spec.file.clone(),
                message: format!("unknown launch {l:?}: allowed values are {}", LAUNCHES.join(", ")),
            })?;
            cells.push(match case.validate(cases.len()) {
                Ok(()) => {
                    cases.push(case);
                    Ok(cases.len() - 1)
                }
                Err(e) => Err(LaunchCell::rejection(&e)),
            });
        }
    }
    let outcomes = if cases.is_empty() {
        Vec::new()
    } else {
        run_launches(ctx.solver, &cases)?
    };
    Ok(ChunkLaunches { cells, outcomes })
}

/// Phase 4: the chunk's files — launches and maps, then designs, then the manifest (the
/// completion marker). On any error none of them is left behind.
fn write_chunk(
    ctx: &Ctx,
    c: u64,
    plan: &ChunkPlan,
    results: &[CavityResult],
    launches: &ChunkLaunches,
    sum: &mut RunSummary,
) -> Result<ChunkManifest, SweepError> {
    let out = ctx.out;
    let spec = ctx.spec;
    let cleanup = Cleanup(vec![
        launches_path(out, c),
        vehicle_maps_path(out, c),
        maps_path(out, c),
        designs_chunk_path(out, c),
        chunk_manifest_path(out, c),
    ]);
    let unreachable = CavityResult {
        status: Status::InfeasibleGeometry,
        ..Default::default()
    };
    let nl = spec.launches.len();
    let ChunkLaunches { cells, outcomes } = launches;
    if nl > 0 {
        let mut w = TableWriter::create(&launches_path(out, c), launch_columns(), &ctx.launches_meta)?;
        for (gi, g) in plan.gens.iter().enumerate() {
            for (li, l) in spec.launches.iter().enumerate() {
                if let Ok(j) = cells[gi * nl + li] {
                    for r in &outcomes[j].series.steps {
                        push_launch_row(&mut w, g, l, r);
                    }
                }
            }
        }
        sum.launch_rows += w.rows();
        w.finish()?;
    }
    if ctx.with_vehicle_maps {
        write_vehicle_maps(ctx, &vehicle_maps_path(out, c), &plan.gens, launches)?;
    }
    let mut maps = TableWriter::create(&maps_path(out, c), map_columns(), &ctx.maps_meta)?;
    let mut designs = TableWriter::create(&designs_chunk_path(out, c), design_columns(), &ctx.designs_meta)?;
    for (gi, (g, &k)) in plan.gens.iter().zip(&plan.gen_cavity).enumerate() {
        let k = k as usize;
        let res = |p: usize| plan.slot[k][p].map_or(&unreachable, |j| &results[j]);
        for (p, ps) in plan.points[k].iter().enumerate() {
            push_map_row(&mut maps, g, p as u32, ps, res(p));
        }
        let s = summarise((0..plan.points[k].len()).map(res));
        let lcells: Vec<LaunchCell> = runs()
            .map(|name| match spec.launches.iter().position(|l| l == name) {
                None => LaunchCell::NotRequested,
                Some(li) => match cells[gi * nl + li] {
                    Ok(j) => LaunchCell::Ran(&outcomes[j].summary),
                    Err(why) => LaunchCell::Rejected(why),
                },
            })
            .collect();
        push_design_row(&mut designs, g, &s, &lcells);
    }
    sum.map_rows += maps.rows();
    maps.finish()?;
    designs.finish()?;
    let m = ChunkManifest::write(
        out,
        c,
        &ctx.layout,
        &ctx.layout_hash,
        ctx.with_launches,
        ctx.with_vehicle_maps,
    )?;
    cleanup.disarm();
    Ok(m)
}

/// The chunk's vehicle maps, each once (maps are shared by the launches on the same cavity and
/// powertrain range), keyed by the cavity and the map's torque range.
fn write_vehicle_maps(
    ctx: &Ctx,
    path: &Path,
    gens: &[Generated],
    launches: &ChunkLaunches,
) -> Result<(), SweepError> {
    let meta: Vec<(String, String)> = ctx
        .launches_meta
        .iter()
        .map(|(k, v)| match k.as_str() {
            "table" => (k.clone(), "vehicle_maps".to_string()),
            _ => (k.clone(), v.clone()),
        })
        .collect();
    let nl = ctx.spec.launches.len();
    let mut w = TableWriter::create(path, vehicle_maps_columns(), &meta)?;
    let mut seen: Vec<&Arc<CavityMap>> = Vec::new();
    for (gi, g) in gens.iter().enumerate() {
        for cell in &launches.cells[gi * nl..(gi + 1) * nl] {
            let Some(map) = cell.ok().and_then(|j| launches.outcomes[j].map.as_ref()) else {
                continue;
            };
            if seen.iter().any(|m| Arc::ptr_eq(m, map)) {
                continue;
            }
            seen.push(map);
            for node in map.node_rows() {
                w.push(&VehicleMapRow {
                    cavity_id: g.cavity_id,
                    torque_max: map.torque_max(),
                    node,
                });
            }
        }
    }
    w.finish()?;
    Ok(())
}

/// One chunk through the four phases; `on_slice(fraction of the chunk, solves so far)`.
fn run_chunk(
    ctx: &Ctx,
    c: u64,
    sum: &mut RunSummary,
    on_slice: &mut dyn FnMut(f64, u64),
) -> Result<ChunkManifest, SweepError> {
    let tg = Instant::now();
    let mut plan = plan_chunk(ctx.spec, ctx.layout.range(c));
    sum.generate += tg.elapsed();

    let ts = Instant::now();
    let results = solve_maps(ctx, &plan, sum, on_slice)?;
    sum.solve += ts.elapsed();
    sum.solves += plan.jobs.len() as u64;
    plan.jobs = Vec::new();
    ctx.check_stop(sum)?;

    let tl = Instant::now();
    let launches = run_chunk_launches(ctx, &plan.gens)?;
    sum.launch += tl.elapsed();
    sum.launches_run += launches.outcomes.len() as u64;
    sum.launch_solves += launches
        .outcomes
        .iter()
        .map(|o| o.summary.cavity_solves)
        .sum::<u64>();
    ctx.check_stop(sum)?;

    let tw = Instant::now();
    let m = write_chunk(ctx, c, &plan, &results, &launches, sum)?;
    sum.write += tw.elapsed();
    Ok(m)
}

/// Concatenate the per-chunk design rows into `DIR/designs.parquet`, one chunk in memory
/// at a time. On error no designs.parquet (or its tmp) is left.
pub(crate) fn assemble_designs(
    out: &Path,
    layout: &Layout,
    meta: &[(String, String)],
) -> Result<u64, SweepError> {
    let path = out.join(DESIGNS_FILE);
    let cleanup = Cleanup(vec![path.clone()]);
    let rows = balanced_row_group_rows(layout.designs);
    let mut w = TableWriter::create_with_row_groups(&path, design_columns(), meta, rows)?;
    for c in 0..layout.chunks {
        for b in read_batches(&designs_chunk_path(out, c))? {
            w.append_batch(&b)?;
        }
    }
    let rows = w.finish()?;
    cleanup.disarm();
    Ok(rows)
}
