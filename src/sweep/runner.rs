//! The chunked sweep runner: designs are cut into chunks of consecutive indices; each chunk
//! is generated, solved through [`Solver`] (its map points in one batch, then all its
//! launches in lockstep with ONE [`run_launches`] call) and written as Parquet files
//!
//! ```text
//! DIR/sweep.json                              layout manifest (sweep hash, designs, chunk size)
//! DIR/maps/chunk=000012/part-0.parquet        map rows of chunk 12
//! DIR/launches/chunk=000012/part-0.parquet    launch time series of chunk 12 (only when the
//!                                             sweep asks for launches)
//! DIR/vehicle_maps/chunk=000012/part-0.parquet the cavity maps chunk 12's launches ran on
//!                                             (launches on `[vehicle] cavity = "map"`)
//! DIR/designs/chunk=000012/part-0.parquet     design rows of chunk 12 (written last: the
//!                                             chunk's completion marker)
//! DIR/designs.parquet                         all design rows, assembled at the end
//! ```
//!
//! Every file is written to `NAME.tmp` and renamed when complete, so a chunk is complete iff
//! all its final files exist. `--resume` skips complete chunks; `--shard K/N` runs the
//! chunks `c` with `c mod N = K − 1`. Memory is bounded by one chunk (designs × points
//! results) whatever the sweep size.

use super::generate::{id_hex, Generated, PointSpec};
use super::spec::{launch_profile, SpecError, SweepSpec, LAUNCHES};
use super::tables::{
    design_columns, launch_columns, push_design_row, push_launch_row, push_map_row, summarise, LaunchCell,
    MAP_COLUMNS,
};
use crate::batch::{BatchError, Job, Solver};
use crate::design::Design;
use crate::output::{read_batches, OutputError, TableWriter};
use crate::physics::{CavityResult, OperatingPoint, Status};
use crate::vehicle::cavity_map::{push_map_rows, CavityMap, MAP_NODE_COLUMNS};
use crate::vehicle::launch::{run_launches, CavityModel, LaunchCase, LaunchOutcome};
use crate::vehicle::motor::{rad_s_to_rpm, Motor};
use crate::vehicle::{Vehicle, VehicleError};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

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
    #[error("interrupted: {written} chunk(s) written this run; only complete files are left; rerun with --resume to finish")]
    Interrupted { written: u64 },
    #[error("--shard {0}: expected K/N with 1 ≤ K ≤ N (e.g. 2/8)")]
    BadShard(String),
    #[error("--chunk 0: a chunk holds at least one design")]
    BadChunk,
}

/// One job of a sharded run: chunks `c` with `c mod count == index − 1`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// 1-based.
    pub index: u32,
    pub count: u32,
}

impl Default for Shard {
    fn default() -> Self {
        Shard { index: 1, count: 1 }
    }
}

impl std::str::FromStr for Shard {
    type Err = SweepError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let bad = || SweepError::BadShard(s.to_string());
        let (k, n) = s.split_once('/').ok_or_else(bad)?;
        let index: u32 = k.trim().parse().map_err(|_| bad())?;
        let count: u32 = n.trim().parse().map_err(|_| bad())?;
        if index == 0 || count == 0 || index > count {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl Shard {
    pub fn owns(&self, chunk: u64) -> bool {
        chunk % self.count as u64 == (self.index - 1) as u64
    }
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

/// Chunk size giving about 4096 cavity solves per chunk.
pub fn default_chunk(points_per_design: usize) -> u64 {
    (4096 / points_per_design.max(1) as u64).clamp(1, 65_536)
}

/// How a sweep is cut into chunks.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Layout {
    pub designs: u64,
    pub chunk: u64,
    pub chunks: u64,
}

impl Layout {
    pub fn new(spec: &SweepSpec, limit: Option<u64>, chunk: u64) -> Layout {
        let designs = limit.map_or(spec.total, |l| l.min(spec.total));
        Layout {
            designs,
            chunk,
            chunks: designs.div_ceil(chunk),
        }
    }
    pub fn range(&self, c: u64) -> std::ops::Range<u64> {
        let lo = c * self.chunk;
        lo..(lo + self.chunk).min(self.designs)
    }
    /// Chunks and designs a shard owns.
    pub fn owned(&self, shard: Shard) -> (u64, u64) {
        let mut chunks = 0;
        let mut designs = 0;
        for c in (0..self.chunks).filter(|c| shard.owns(*c)) {
            chunks += 1;
            designs += self.range(c).end - self.range(c).start;
        }
        (chunks, designs)
    }
}

fn chunk_dir(c: u64) -> String {
    format!("chunk={c:06}")
}

/// `DIR/maps/chunk=NNNNNN/part-0.parquet`.
pub fn maps_path(out: &Path, c: u64) -> PathBuf {
    out.join("maps").join(chunk_dir(c)).join("part-0.parquet")
}

/// `DIR/vehicle_maps/chunk=NNNNNN/part-0.parquet`.
pub fn vehicle_maps_path(out: &Path, c: u64) -> PathBuf {
    out.join("vehicle_maps").join(chunk_dir(c)).join("part-0.parquet")
}

/// `DIR/designs/chunk=NNNNNN/part-0.parquet`.
pub fn designs_chunk_path(out: &Path, c: u64) -> PathBuf {
    out.join("designs").join(chunk_dir(c)).join("part-0.parquet")
}

/// `DIR/launches/chunk=NNNNNN/part-0.parquet`.
pub fn launches_path(out: &Path, c: u64) -> PathBuf {
    out.join("launches").join(chunk_dir(c)).join("part-0.parquet")
}

fn is_complete(out: &Path, c: u64, launches: bool) -> bool {
    designs_chunk_path(out, c).is_file()
        && maps_path(out, c).is_file()
        && (!launches || launches_path(out, c).is_file())
}

/// The launch `launch` (a name of [`LAUNCHES`]) of design `g`: the default vehicle
/// (`data/vehicle.toml`) with the design's motor power, maximum speed and λ, its cavity
/// design, placement, the named profile and the sweep's time step. None for an unknown name.
pub fn launch_case(spec: &SweepSpec, vehicle: &Vehicle, g: &Generated, launch: &str) -> Option<LaunchCase> {
    let pt = &g.powertrain;
    let mut vehicle = vehicle.clone();
    vehicle.motor = Motor {
        max_power: pt.motor_power,
        max_speed_rpm: rad_s_to_rpm(pt.motor_max_speed),
        speed_ratio: pt.motor_lambda,
    };
    Some(LaunchCase {
        vehicle,
        design: g.design,
        placement: pt.placement,
        profile: launch_profile(launch)?,
        dt: spec.launch_dt,
        cavity: spec.launch_cavity,
    })
}

fn tmp_of(p: &Path) -> PathBuf {
    let mut s = p.as_os_str().to_owned();
    s.push(".tmp");
    PathBuf::from(s)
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
    pub elapsed: Duration,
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
    pub generate: Duration,
    /// Map solves.
    pub solve: Duration,
    /// Launches (their cavity solves and the vehicle model around them).
    pub launch: Duration,
    pub write: Duration,
    pub total: Duration,
}

fn hash_text(text: &str) -> String {
    let mut h: u64 = 0xCBF2_9CE4_8422_2325;
    for b in text.as_bytes() {
        h ^= *b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01B3);
    }
    format!("{h:016x}")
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
        ("sweep_hash".into(), hash_text(&spec.text)),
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
                    "{:?}, dt {} s, cavity model {}, default vehicle (data/vehicle.toml) with each design's motor",
                    spec.launches, spec.launch_dt, spec.launch_cavity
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

/// Check or write `DIR/sweep.json`; returns the chunk size to use.
fn manifest(spec: &SweepSpec, opts: &RunOptions) -> Result<Layout, SweepError> {
    let path = opts.out.join("sweep.json");
    let hash = hash_text(&spec.text);
    let ppd = spec.grid.points();
    if path.is_file() {
        let text = std::fs::read_to_string(&path).map_err(io(&path))?;
        let v: serde_json::Value = serde_json::from_str(&text).map_err(|e| SweepError::Layout {
            path: path.clone(),
            message: format!("unreadable manifest: {e}"),
        })?;
        let chunk = opts
            .chunk
            .or_else(|| v["chunk_designs"].as_u64())
            .unwrap_or_else(|| default_chunk(ppd));
        let layout = Layout::new(spec, opts.limit, chunk);
        let mismatch = |what: &str, have: String, want: String| SweepError::Layout {
            path: path.clone(),
            message: format!(
                "this folder holds another sweep layout ({what}: folder has {have}, this run {want}); \
                 use a new folder, or the same sweep file, --limit and --chunk"
            ),
        };
        if v["sweep_hash"].as_str() != Some(hash.as_str()) {
            return Err(mismatch("sweep file text", v["sweep_hash"].to_string(), hash));
        }
        if v["designs"].as_u64() != Some(layout.designs) {
            return Err(mismatch(
                "designs",
                v["designs"].to_string(),
                layout.designs.to_string(),
            ));
        }
        if v["chunk_designs"].as_u64() != Some(layout.chunk) {
            return Err(mismatch(
                "--chunk",
                v["chunk_designs"].to_string(),
                layout.chunk.to_string(),
            ));
        }
        return Ok(layout);
    }
    let chunk = opts.chunk.unwrap_or_else(|| default_chunk(ppd));
    let layout = Layout::new(spec, opts.limit, chunk);
    std::fs::create_dir_all(&opts.out).map_err(io(&opts.out))?;
    let body = serde_json::json!({
        "tcvt_version": env!("CARGO_PKG_VERSION"),
        "sweep_name": spec.name,
        "sweep_hash": hash,
        "designs": layout.designs,
        "chunk_designs": layout.chunk,
        "chunks": layout.chunks,
        "points_per_design": ppd,
    });
    // Unique tmp name: shards of an array job may start together.
    let tmp = opts.out.join(format!("sweep.json.{}.tmp", std::process::id()));
    std::fs::write(&tmp, format!("{body:#}\n")).map_err(io(&tmp))?;
    std::fs::rename(&tmp, &path).map_err(io(&path))?;
    Ok(layout)
}

/// Run (or resume) a sweep into `opts.out`.
pub fn run(
    spec: &SweepSpec,
    solver: &Solver,
    opts: &RunOptions,
    stop: &AtomicBool,
    on_progress: &mut dyn FnMut(&Progress),
) -> Result<RunSummary, SweepError> {
    let t0 = Instant::now();
    spec.check_size(opts.limit)?;
    if opts.chunk == Some(0) {
        return Err(SweepError::BadChunk);
    }
    let layout = manifest(spec, opts)?;
    let out = &opts.out;
    // The chunks this shard owns, lazily (nothing proportional to the sweep is held).
    let shard = opts.shard;
    let owned = move || (0..layout.chunks).filter(move |c| shard.owns(*c));
    let with_launches = !spec.launches.is_empty();
    if !opts.resume {
        if let Some(c) = owned().find(|c| is_complete(out, *c, with_launches)) {
            return Err(SweepError::Layout {
                path: out.clone(),
                message: format!(
                    "chunk {c} is already complete here; pass --resume to continue this sweep, or use a new folder"
                ),
            });
        }
    }
    // Leftovers of a killed run: unfinished temporaries of the chunks this shard owns.
    for c in owned() {
        for p in [
            maps_path(out, c),
            launches_path(out, c),
            vehicle_maps_path(out, c),
            designs_chunk_path(out, c),
        ] {
            let t = tmp_of(&p);
            if t.exists() {
                std::fs::remove_file(&t).map_err(io(&t))?;
            }
        }
    }
    let (chunks_total, designs_total) = layout.owned(opts.shard);
    let maps_meta = file_metadata(spec, solver, "maps", &layout);
    let designs_meta = file_metadata(spec, solver, "designs", &layout);
    let launches_meta = file_metadata(spec, solver, "launches", &layout);
    let vehicle = Vehicle::default();
    let mut sum = RunSummary::default();
    let mut progress = Progress {
        chunks_done: 0,
        chunks_total,
        designs_run: 0,
        designs_skipped: 0,
        designs_total,
        designs_in_flight: 0.0,
        elapsed: Duration::ZERO,
    };
    for c in owned() {
        let range = layout.range(c);
        let n = range.end - range.start;
        if stop.load(Ordering::SeqCst) {
            return Err(SweepError::Interrupted {
                written: sum.chunks_written,
            });
        }
        if opts.resume && is_complete(out, c, with_launches) {
            sum.chunks_skipped += 1;
            sum.designs_skipped += n;
            progress.designs_skipped += n;
        } else {
            run_chunk(
                spec,
                solver,
                &vehicle,
                out,
                c,
                range,
                [&maps_meta, &launches_meta, &designs_meta],
                stop,
                &mut sum,
                &mut |fraction| {
                    progress.designs_in_flight = fraction * n as f64;
                    progress.elapsed = t0.elapsed();
                    on_progress(&progress);
                },
            )?;
            progress.designs_in_flight = 0.0;
            sum.chunks_written += 1;
            sum.designs_run += n;
            progress.designs_run += n;
        }
        progress.chunks_done += 1;
        progress.elapsed = t0.elapsed();
        on_progress(&progress);
    }
    if opts.shard.count == 1 && (0..layout.chunks).all(|c| is_complete(out, c, with_launches)) {
        let tw = Instant::now();
        assemble_designs(out, &layout, &designs_meta)?;
        sum.write += tw.elapsed();
        sum.assembled = true;
    }
    sum.total = t0.elapsed();
    Ok(sum)
}

#[allow(clippy::too_many_arguments)]
fn run_chunk(
    spec: &SweepSpec,
    solver: &Solver,
    vehicle: &Vehicle,
    out: &Path,
    c: u64,
    range: std::ops::Range<u64>,
    [maps_meta, launches_meta, designs_meta]: [&[(String, String)]; 3],
    stop: &AtomicBool,
    sum: &mut RunSummary,
    on_slice: &mut dyn FnMut(f64),
) -> Result<(), SweepError> {
    let tg = Instant::now();
    let gens: Vec<Generated> = range.map(|i| spec.design(i)).collect();
    // Designs that share a cavity (powertrain-only differences) share its map solves.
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
    // result slot of (cavity, point): index into the solver's results, or None (unreachable θ).
    let mut slot: Vec<Vec<Option<usize>>> = Vec::with_capacity(points.len());
    for (k, pts) in points.iter().enumerate() {
        slot.push(
            pts.iter()
                .map(|p| {
                    p.theta.map(|theta| {
                        jobs.push(Job {
                            design: k as u32,
                            point: OperatingPoint {
                                theta,
                                alpha: 0.0,
                                beta: 0.0,
                                input_speed: p.input_speed,
                                input_torque: p.input_torque,
                            },
                        });
                        jobs.len() - 1
                    })
                })
                .collect(),
        );
    }
    sum.generate += tg.elapsed();
    let ts = Instant::now();
    // The CPU path takes the chunk in slices so that Ctrl-C is honoured within a second or
    // so; a GPU backend gets the whole chunk in one batch.
    let slice = if solver.backend_name() == "cpu" {
        CPU_SLICE_JOBS_PER_THREAD * rayon::current_num_threads()
    } else {
        jobs.len().max(1)
    };
    let mut results: Vec<CavityResult> = Vec::with_capacity(jobs.len());
    for part in jobs.chunks(slice) {
        if stop.load(Ordering::SeqCst) {
            return Err(SweepError::Interrupted {
                written: sum.chunks_written,
            });
        }
        results.extend(solver.solve(&cavities, part)?);
        if results.len() < jobs.len() {
            on_slice(results.len() as f64 / jobs.len() as f64);
        }
    }
    sum.solve += ts.elapsed();
    sum.solves += jobs.len() as u64;
    if stop.load(Ordering::SeqCst) {
        return Err(SweepError::Interrupted {
            written: sum.chunks_written,
        });
    }
    // Launches: one case per (design, requested launch), all in ONE lockstep batch. A case
    // the vehicle model rejects (e.g. a motor that could never run at its placement) is
    // reported in its design row and not run.
    let tl = Instant::now();
    let mut cells: Vec<Result<usize, &'static str>> = Vec::with_capacity(gens.len() * spec.launches.len());
    let mut cases: Vec<LaunchCase> = Vec::new();
    for g in &gens {
        for l in &spec.launches {
            let case = launch_case(spec, vehicle, g, l).ok_or_else(|| SpecError::Whole {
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
    let outcomes: Vec<LaunchOutcome> = if cases.is_empty() {
        Vec::new()
    } else {
        run_launches(solver, &cases)?
    };
    drop(cases);
    sum.launch += tl.elapsed();
    sum.launches_run += outcomes.len() as u64;
    sum.launch_solves += outcomes.iter().map(|o| o.summary.cavity_solves).sum::<u64>();
    if stop.load(Ordering::SeqCst) {
        return Err(SweepError::Interrupted {
            written: sum.chunks_written,
        });
    }
    let unreachable = CavityResult {
        status: Status::InfeasibleGeometry,
        ..Default::default()
    };
    let tw = Instant::now();
    let nl = spec.launches.len();
    if nl > 0 {
        let mut launches = TableWriter::create(&launches_path(out, c), launch_columns(), launches_meta)?;
        for (gi, g) in gens.iter().enumerate() {
            for (li, l) in spec.launches.iter().enumerate() {
                if let Ok(j) = cells[gi * nl + li] {
                    for r in &outcomes[j].series.steps {
                        push_launch_row(&mut launches, g, l, r);
                    }
                }
            }
        }
        sum.launch_rows += launches.rows();
        launches.finish()?;
        if spec.launch_cavity == CavityModel::Map {
            write_vehicle_maps(
                &vehicle_maps_path(out, c),
                &gens,
                &cells,
                nl,
                &outcomes,
                launches_meta,
            )?;
        }
    }
    let mut maps = TableWriter::create(&maps_path(out, c), MAP_COLUMNS, maps_meta)?;
    let mut designs = TableWriter::create(&designs_chunk_path(out, c), design_columns(), designs_meta)?;
    for (gi, (g, &k)) in gens.iter().zip(&gen_cavity).enumerate() {
        let k = k as usize;
        let res = |p: usize| slot[k][p].map_or(&unreachable, |j| &results[j]);
        for (p, ps) in points[k].iter().enumerate() {
            push_map_row(&mut maps, g, p as u32, ps, res(p));
        }
        let s = summarise((0..points[k].len()).map(res));
        let lcells: Vec<LaunchCell> = LAUNCHES
            .iter()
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
    // Launches and maps first, then the designs file: its presence marks the chunk complete.
    maps.finish()?;
    designs.finish()?;
    sum.write += tw.elapsed();
    Ok(())
}

/// The chunk's vehicle maps, each once (maps are shared by the launches on the same cavity and
/// powertrain range), keyed by the cavity and the map's torque range.
fn write_vehicle_maps(
    path: &Path,
    gens: &[Generated],
    cells: &[Result<usize, &'static str>],
    nl: usize,
    outcomes: &[LaunchOutcome],
    meta: &[(String, String)],
) -> Result<(), SweepError> {
    let meta: Vec<(String, String)> = meta
        .iter()
        .map(|(k, v)| match k.as_str() {
            "table" => (k.clone(), "vehicle_maps".to_string()),
            _ => (k.clone(), v.clone()),
        })
        .collect();
    let mut w = TableWriter::create(path, vehicle_maps_columns(), &meta)?;
    let mut seen: Vec<&std::sync::Arc<CavityMap>> = Vec::new();
    for (gi, g) in gens.iter().enumerate() {
        for cell in &cells[gi * nl..(gi + 1) * nl] {
            let Some(map) = cell.ok().and_then(|j| outcomes[j].map.as_ref()) else {
                continue;
            };
            if seen.iter().any(|m| std::sync::Arc::ptr_eq(m, map)) {
                continue;
            }
            seen.push(map);
            let (id, t_max) = (id_hex(g.cavity_id), map.torque_max());
            push_map_rows(&mut w, map, &|row| {
                row.str(&id).f64(t_max);
            });
        }
    }
    w.finish()?;
    Ok(())
}

/// Columns of `vehicle_maps`: the cavity and the map's torque range, then the map's nodes.
fn vehicle_maps_columns() -> &'static [crate::output::ColumnSpec] {
    static COLS: std::sync::OnceLock<Vec<crate::output::ColumnSpec>> = std::sync::OnceLock::new();
    COLS.get_or_init(|| {
        let mut c = vec![
            crate::output::ColumnSpec::new(
                "cavity_id",
                crate::output::Kind::Str,
                "",
                "cavity (see designs.parquet)",
            ),
            crate::output::ColumnSpec::new(
                "map_torque_max",
                crate::output::Kind::F64,
                "N*m",
                "the map's largest torque into one cavity (a p1/p2 motor widens it)",
            ),
        ];
        c.extend_from_slice(MAP_NODE_COLUMNS);
        c
    })
}

/// Concatenate the per-chunk design rows into `DIR/designs.parquet`, one chunk in memory
/// at a time.
fn assemble_designs(out: &Path, layout: &Layout, meta: &[(String, String)]) -> Result<u64, SweepError> {
    let mut w = TableWriter::create(&out.join("designs.parquet"), design_columns(), meta)?;
    for c in 0..layout.chunks {
        for b in read_batches(&designs_chunk_path(out, c))? {
            w.write_batch(&b)?;
        }
    }
    Ok(w.finish()?)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shard_parses_and_partitions() {
        let s: Shard = "2/3".parse().unwrap();
        assert_eq!((s.index, s.count), (2, 3));
        assert!("0/3".parse::<Shard>().is_err());
        assert!("4/3".parse::<Shard>().is_err());
        assert!("x".parse::<Shard>().is_err());
        for c in 0..30u64 {
            let owners = (1..=3).filter(|k| Shard { index: *k, count: 3 }.owns(c)).count();
            assert_eq!(owners, 1);
        }
    }
}
