//! How a sweep folder is laid out: the chunks and shards ([`Layout`], [`Shard`]), the file
//! paths, and `DIR/sweep.json`, which records the layout and a hash of every input that
//! defines a result ([`Inputs`]) so that `--resume` (or a shard joining a shared folder)
//! refuses a change instead of mixing results.
//!
//! ```text
//! DIR/sweep.json                              layout: designs, chunk size, input hashes
//! DIR/maps/chunk=000012/part-0.parquet        map rows of chunk 12
//! DIR/launches/chunk=000012/part-0.parquet    launch time series of chunk 12 (when asked)
//! DIR/vehicle_maps/chunk=000012/part-0.parquet the cavity maps chunk 12's launches ran on
//!                                             (launches on `[vehicle] cavity = "map"`)
//! DIR/designs/chunk=000012/part-0.parquet     design rows of chunk 12
//! DIR/_chunks/chunk=000012.json               chunk 12's manifest: its files and row counts,
//!                                             written last (the completion marker)
//! DIR/designs.parquet                         all design rows (unsharded runs)
//! DIR/_SUCCESS, DIR/_SUCCESS-shard-2-of-8     a finished run / shard: files, rows, layout hash
//! DIR/.tcvt-lock-2-of-8                       held while shard 2/8 writes (see `lock`)
//! ```

use super::runner::SweepError;
use super::spec::{launch_profile, SweepSpec};
use crate::vehicle::Vehicle;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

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
    /// Whether two runs may write one folder at the same time: only different shards of
    /// the same count own disjoint chunks.
    pub fn disjoint(&self, other: &Shard) -> bool {
        self.count == other.count && self.index != other.index
    }
    /// `K-of-N`, as file names spell a shard.
    pub fn file_tag(&self) -> String {
        format!("{}-of-{}", self.index, self.count)
    }
    /// The inverse of [`Shard::file_tag`].
    pub fn from_file_tag(tag: &str) -> Option<Shard> {
        let (k, n) = tag.split_once("-of-")?;
        format!("{k}/{n}").parse().ok()
    }
}

/// Time-series rows a chunk's launches may hold at once: a chunk's launches stay in memory
/// until the chunk is written (about 1 kB a row, so ~200 MB).
pub const LAUNCH_ROWS_PER_CHUNK: f64 = 200_000.0;

/// Chunk size giving about 4096 cavity solves per chunk, and at most
/// [`LAUNCH_ROWS_PER_CHUNK`] launch time steps (`launch_steps` per design: a drive-cycle
/// sweep's chunks are smaller, which bounds its memory; maps are shared within a chunk, so
/// smaller chunks rebuild a cavity's map more often but give the same results).
pub fn default_chunk(points_per_design: usize, launch_steps: f64) -> u64 {
    let by_solves = 4096 / points_per_design.max(1) as u64;
    let by_rows = if launch_steps > 0.0 {
        (LAUNCH_ROWS_PER_CHUNK / launch_steps) as u64
    } else {
        u64::MAX
    };
    by_solves.min(by_rows).clamp(1, 65_536)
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
    out.join(maps_rel(c))
}

/// `DIR/designs/chunk=NNNNNN/part-0.parquet`.
pub fn designs_chunk_path(out: &Path, c: u64) -> PathBuf {
    out.join(designs_rel(c))
}

/// `DIR/launches/chunk=NNNNNN/part-0.parquet`.
pub fn launches_path(out: &Path, c: u64) -> PathBuf {
    out.join(launches_rel(c))
}

/// `DIR/vehicle_maps/chunk=NNNNNN/part-0.parquet`.
pub fn vehicle_maps_path(out: &Path, c: u64) -> PathBuf {
    out.join(vehicle_maps_rel(c))
}

/// Paths relative to the sweep folder, as manifests record them (always `/`).
pub fn maps_rel(c: u64) -> String {
    format!("maps/{}/part-0.parquet", chunk_dir(c))
}
pub fn designs_rel(c: u64) -> String {
    format!("designs/{}/part-0.parquet", chunk_dir(c))
}
pub fn launches_rel(c: u64) -> String {
    format!("launches/{}/part-0.parquet", chunk_dir(c))
}
pub fn vehicle_maps_rel(c: u64) -> String {
    format!("vehicle_maps/{}/part-0.parquet", chunk_dir(c))
}

/// `DIR/_chunks/chunk=NNNNNN.json`: the chunk's manifest.
pub fn chunk_manifest_path(out: &Path, c: u64) -> PathBuf {
    out.join("_chunks").join(format!("{}.json", chunk_dir(c)))
}

/// The assembled design table of an unsharded run.
pub const DESIGNS_FILE: &str = "designs.parquet";
/// The layout file.
pub const LAYOUT_FILE: &str = "sweep.json";

/// `NAME.tmp`: where a file is written before it is renamed into place.
pub fn tmp_of(p: &Path) -> PathBuf {
    let mut s = p.as_os_str().to_owned();
    s.push(".tmp");
    PathBuf::from(s)
}

/// Whether the chunks of `spec` have a vehicle_maps file: launches on the cavity map.
pub fn with_vehicle_maps(spec: &SweepSpec) -> bool {
    !spec.launches.is_empty() && spec.launch_cavity == crate::vehicle::launch::CavityModel::Map
}

/// FNV-1a, 64 bit, as 16 hex digits: a change detector, not a cryptographic hash.
pub fn hash_text(text: &str) -> String {
    let mut h: u64 = 0xCBF2_9CE4_8422_2325;
    for b in text.as_bytes() {
        h ^= *b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01B3);
    }
    format!("{h:016x}")
}

/// Every input that defines a sweep's results, each hashed or named, so that a change
/// between a run and its `--resume` (or between two shards of one folder) is refused
/// naming what changed.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Inputs {
    /// Hash of the sweep file's text.
    pub sweep_text: String,
    /// Hash of the resolved base design (the `base_file` contents with `[base]` applied).
    pub base_design: String,
    /// Hash of the vehicle the launches use.
    pub vehicle: String,
    /// Hash of the launch profiles (and drive-cycle tables) the sweep runs, with the
    /// launches' cavity model (`[vehicle] cavity`: map or exact).
    pub profiles: String,
    /// `cpu` or `gpu`.
    pub backend: String,
    /// `f64` (CPU reference) or `f32` (GPU).
    pub precision: String,
    pub tcvt_version: String,
}

impl Inputs {
    /// The inputs of `spec` run by `backend` (a [`crate::batch::Solver::backend_name`])
    /// with the launches' `vehicle`.
    pub fn new(spec: &SweepSpec, vehicle: &Vehicle, backend: &str) -> Inputs {
        let json = |v: serde_json::Result<String>| hash_text(&v.expect("plain data serialises"));
        let mut profiles: Vec<String> = spec
            .launches
            .iter()
            .map(|l| format!("{l}: {:?}", launch_profile(l)))
            .collect();
        if !profiles.is_empty() {
            // The cavity model defines the launches' results (its default may change while the
            // sweep file's text does not).
            profiles.push(format!("cavity: {}", spec.launch_cavity));
        }
        Inputs {
            sweep_text: hash_text(&spec.text),
            base_design: json(serde_json::to_string(&spec.base)),
            vehicle: json(serde_json::to_string(vehicle)),
            profiles: hash_text(&profiles.join("\n")),
            backend: backend.to_string(),
            precision: if backend == "cpu" { "f64" } else { "f32" }.to_string(),
            tcvt_version: env!("CARGO_PKG_VERSION").to_string(),
        }
    }

    /// What differs from `was` (the folder's), in words; empty when nothing does.
    pub fn changes_since(&self, was: &Inputs) -> Vec<String> {
        let mut out = Vec::new();
        let mut hashed = |name: &str, now: &str, then: &str| {
            if now != then {
                out.push(format!("{name} changed"));
            }
        };
        hashed("the sweep file's text", &self.sweep_text, &was.sweep_text);
        hashed(
            "the base design (base_file contents or [base])",
            &self.base_design,
            &was.base_design,
        );
        hashed("the vehicle (its file's contents)", &self.vehicle, &was.vehicle);
        hashed(
            "the launch profiles (profile or cycle files) or the launches' cavity model",
            &self.profiles,
            &was.profiles,
        );
        for (name, now, then) in [
            ("backend", &self.backend, &was.backend),
            ("precision", &self.precision, &was.precision),
            ("tcvt version", &self.tcvt_version, &was.tcvt_version),
        ] {
            if now != then {
                out.push(format!("{name} {then} → {now}"));
            }
        }
        out
    }
}

/// `DIR/sweep.json`: the layout of a sweep folder.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct LayoutFile {
    pub tcvt_version: String,
    pub sweep_name: String,
    /// Hash of the sweep text (kept for readers of older folders; `inputs` has it too).
    pub sweep_hash: String,
    pub designs: u64,
    pub chunk_designs: u64,
    pub chunks: u64,
    pub points_per_design: u64,
    /// Whether the sweep runs launches (chunks then have a launches file).
    pub launches: bool,
    /// Whether the launches run on cavity maps (chunks then have a vehicle_maps file).
    #[serde(default)]
    pub vehicle_maps: bool,
    pub inputs: Inputs,
    /// Hash of `inputs`, `designs` and `chunk_designs`: equal iff two folders (shards)
    /// hold parts of the same results.
    pub layout_hash: String,
}

impl LayoutFile {
    pub fn new(spec: &SweepSpec, layout: &Layout, inputs: Inputs) -> LayoutFile {
        let layout_hash = hash_text(&format!(
            "{}\ndesigns {}\nchunk {}",
            serde_json::to_string(&inputs).expect("plain data serialises"),
            layout.designs,
            layout.chunk
        ));
        LayoutFile {
            tcvt_version: env!("CARGO_PKG_VERSION").to_string(),
            sweep_name: spec.name.clone(),
            sweep_hash: inputs.sweep_text.clone(),
            designs: layout.designs,
            chunk_designs: layout.chunk,
            chunks: layout.chunks,
            points_per_design: spec.grid.points() as u64,
            launches: !spec.launches.is_empty(),
            vehicle_maps: with_vehicle_maps(spec),
            inputs,
            layout_hash,
        }
    }

    pub fn layout(&self) -> Layout {
        Layout {
            designs: self.designs,
            chunk: self.chunk_designs,
            chunks: self.chunks,
        }
    }

    pub fn to_json(&self) -> String {
        format!(
            "{:#}\n",
            serde_json::to_value(self).expect("plain data serialises")
        )
    }

    /// Read `DIR/sweep.json`; None when it does not exist.
    pub fn read(dir: &Path) -> Result<Option<LayoutFile>, SweepError> {
        let path = dir.join(LAYOUT_FILE);
        let text = match std::fs::read_to_string(&path) {
            Ok(t) => t,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
            Err(e) => return Err(SweepError::Io { path, source: e }),
        };
        serde_json::from_str(&text)
            .map(Some)
            .map_err(|e| SweepError::Layout {
                path,
                message: format!(
                    "unreadable layout ({e}); it was written by another tcvt version or damaged: \
                 use a new folder"
                ),
            })
    }

    /// Why a run with layout `self` may not continue a folder laid out as `was`.
    pub fn mismatch(&self, was: &LayoutFile) -> Option<String> {
        let mut what = self.inputs.changes_since(&was.inputs);
        if self.designs != was.designs {
            what.push(format!(
                "designs {} → {} (--limit or the axes)",
                was.designs, self.designs
            ));
        }
        if self.chunk_designs != was.chunk_designs {
            what.push(format!("--chunk {} → {}", was.chunk_designs, self.chunk_designs));
        }
        if what.is_empty() && self.layout_hash != was.layout_hash {
            what.push("the layout hash".into());
        }
        (!what.is_empty()).then(|| what.join("; "))
    }

    /// Write `DIR/sweep.json` unless it exists (atomic: a tmp file hard-linked into place,
    /// so shards that start together agree on one). Returns the file now in place.
    pub fn create(&self, dir: &Path) -> Result<LayoutFile, SweepError> {
        let path = dir.join(LAYOUT_FILE);
        // Unique tmp name: shards of an array job may start together.
        let tmp = dir.join(format!("{LAYOUT_FILE}.{}.tmp", std::process::id()));
        let res = (|| {
            write_synced(&tmp, self.to_json().as_bytes())?;
            match std::fs::hard_link(&tmp, &path) {
                Ok(()) => Ok(()),
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => Ok(()),
                // A file system without hard links: rename (last writer wins; the shards'
                // layouts are then compared after the fact).
                Err(_) => std::fs::rename(&tmp, &path),
            }
        })();
        let _ = std::fs::remove_file(&tmp);
        res.map_err(|e| SweepError::Io {
            path: path.clone(),
            source: e,
        })?;
        LayoutFile::read(dir)?.ok_or_else(|| SweepError::Layout {
            path,
            message: "vanished right after it was written".into(),
        })
    }
}

/// Write `bytes` to `path` and fsync it.
pub fn write_synced(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    use std::io::Write;
    let mut f = std::fs::File::create(path)?;
    f.write_all(bytes)?;
    f.sync_all()
}

/// Write `bytes` to `path` atomically: `path.tmp`, fsync, rename; the tmp is removed on
/// any error.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), SweepError> {
    let tmp = tmp_of(path);
    let res = write_synced(&tmp, bytes).and_then(|()| std::fs::rename(&tmp, path));
    if res.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    res.map_err(|e| SweepError::Io {
        path: path.to_path_buf(),
        source: e,
    })
}

/// Where `--shard auto` found its shard.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct AutoShard {
    pub shard: Shard,
    /// The variables read, as `NAME=value` (for the message on stderr).
    pub from: String,
}

/// `--shard auto`: the shard from a scheduler's array-job variables, read through `var`
/// (`std::env::var` in the CLI). In order of precedence:
///
/// - Slurm job arrays: `SLURM_ARRAY_TASK_ID`, `SLURM_ARRAY_TASK_COUNT`, `SLURM_ARRAY_TASK_MIN`
///   (and `SLURM_ARRAY_TASK_STEP` for `--array=0-30:3`); shard = (ID − MIN) / STEP + 1 of COUNT.
/// - Kubernetes Indexed Jobs: `JOB_COMPLETION_INDEX` (0-based) with `--shards N`
///   (`spec.completions`; Kubernetes does not export it).
/// - AWS Batch array jobs: `AWS_BATCH_JOB_ARRAY_INDEX` (0-based) with
///   `AWS_BATCH_JOB_ARRAY_SIZE`, or `--shards N` where the size is not exported.
///
/// `shards` (`--shards N`) must agree with a count the scheduler gives.
pub fn shard_from_env(
    var: &dyn Fn(&str) -> Option<String>,
    shards: Option<u32>,
) -> Result<AutoShard, SweepError> {
    let bad = |m: String| SweepError::AutoShard(m);
    let num = |name: &str| -> Result<Option<u64>, SweepError> {
        match var(name) {
            None => Ok(None),
            Some(v) => v
                .trim()
                .parse::<u64>()
                .map(Some)
                .map_err(|_| bad(format!("{name}={v:?} is not a non-negative integer"))),
        }
    };
    let count_of = |name: &str, given: Option<u64>| -> Result<u64, SweepError> {
        match (given, shards) {
            (Some(n), Some(s)) if n != s as u64 => Err(bad(format!(
                "{name}={n} but --shards {s}: give one count (or make them agree)"
            ))),
            (Some(n), _) => Ok(n),
            (None, Some(s)) => Ok(s as u64),
            (None, None) => Err(bad(format!(
                "{name} is not set: pass --shards N (the number of array tasks)"
            ))),
        }
    };
    let make = |index0: u64, count: u64, from: String| -> Result<AutoShard, SweepError> {
        if count == 0 || count > u32::MAX as u64 || index0 >= count {
            return Err(bad(format!(
                "{from}: shard index {index0} (0-based) is not below the count {count}"
            )));
        }
        Ok(AutoShard {
            shard: Shard {
                index: index0 as u32 + 1,
                count: count as u32,
            },
            from,
        })
    };
    if let Some(id) = num("SLURM_ARRAY_TASK_ID")? {
        let min = num("SLURM_ARRAY_TASK_MIN")?.unwrap_or(0);
        let step = num("SLURM_ARRAY_TASK_STEP")?.unwrap_or(1).max(1);
        let count = count_of("SLURM_ARRAY_TASK_COUNT", num("SLURM_ARRAY_TASK_COUNT")?)?;
        if id < min || !(id - min).is_multiple_of(step) {
            return Err(bad(format!(
                "SLURM_ARRAY_TASK_ID={id} is not MIN + k·STEP (SLURM_ARRAY_TASK_MIN={min}, SLURM_ARRAY_TASK_STEP={step})"
            )));
        }
        return make(
            (id - min) / step,
            count,
            format!(
                "Slurm: SLURM_ARRAY_TASK_ID={id}, SLURM_ARRAY_TASK_MIN={min}, SLURM_ARRAY_TASK_STEP={step}, count {count}"
            ),
        );
    }
    if let Some(i) = num("JOB_COMPLETION_INDEX")? {
        let count = count_of("the Kubernetes job's completions", None)?;
        return make(
            i,
            count,
            format!("Kubernetes Indexed Job: JOB_COMPLETION_INDEX={i}, --shards {count}"),
        );
    }
    if let Some(i) = num("AWS_BATCH_JOB_ARRAY_INDEX")? {
        let count = count_of("AWS_BATCH_JOB_ARRAY_SIZE", num("AWS_BATCH_JOB_ARRAY_SIZE")?)?;
        return make(
            i,
            count,
            format!("AWS Batch: AWS_BATCH_JOB_ARRAY_INDEX={i}, count {count}"),
        );
    }
    Err(bad(
        "none of SLURM_ARRAY_TASK_ID (Slurm), JOB_COMPLETION_INDEX (Kubernetes Indexed Job) or \
         AWS_BATCH_JOB_ARRAY_INDEX (AWS Batch) is set: give --shard K/N"
            .into(),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashMap;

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
        assert_eq!(Shard::from_file_tag(&s.file_tag()), Some(s));
        assert!(s.disjoint(&Shard { index: 1, count: 3 }));
        assert!(!s.disjoint(&Shard { index: 2, count: 3 }));
        assert!(!s.disjoint(&Shard::default()));
    }

    fn env(pairs: &[(&str, &str)]) -> impl Fn(&str) -> Option<String> {
        let m: HashMap<String, String> = pairs
            .iter()
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .collect();
        move |k| m.get(k).cloned()
    }

    #[test]
    fn auto_shard_reads_each_scheduler() {
        let s = |pairs: &[(&str, &str)], n: Option<u32>| {
            shard_from_env(&env(pairs), n).map(|a| a.shard.to_string())
        };
        let slurm = [
            ("SLURM_ARRAY_TASK_ID", "12"),
            ("SLURM_ARRAY_TASK_MIN", "10"),
            ("SLURM_ARRAY_TASK_COUNT", "4"),
        ];
        assert_eq!(s(&slurm, None).unwrap(), "3/4");
        assert_eq!(s(&slurm, Some(4)).unwrap(), "3/4");
        assert!(s(&slurm, Some(5)).is_err());
        let stepped = [
            ("SLURM_ARRAY_TASK_ID", "6"),
            ("SLURM_ARRAY_TASK_MIN", "0"),
            ("SLURM_ARRAY_TASK_STEP", "3"),
            ("SLURM_ARRAY_TASK_COUNT", "4"),
        ];
        assert_eq!(s(&stepped, None).unwrap(), "3/4");
        assert!(s(
            &[("SLURM_ARRAY_TASK_ID", "4"), ("SLURM_ARRAY_TASK_COUNT", "4")],
            None
        )
        .is_err());
        assert_eq!(s(&[("JOB_COMPLETION_INDEX", "0")], Some(5)).unwrap(), "1/5");
        let e = s(&[("JOB_COMPLETION_INDEX", "0")], None).unwrap_err().to_string();
        assert!(e.contains("--shards"), "{e}");
        assert_eq!(
            s(
                &[
                    ("AWS_BATCH_JOB_ARRAY_INDEX", "7"),
                    ("AWS_BATCH_JOB_ARRAY_SIZE", "8")
                ],
                None
            )
            .unwrap(),
            "8/8"
        );
        assert_eq!(s(&[("AWS_BATCH_JOB_ARRAY_INDEX", "1")], Some(2)).unwrap(), "2/2");
        let e = s(&[], None).unwrap_err().to_string();
        assert!(
            e.contains("SLURM_ARRAY_TASK_ID") && e.contains("JOB_COMPLETION_INDEX"),
            "{e}"
        );
        let e = s(&[("JOB_COMPLETION_INDEX", "x")], Some(2))
            .unwrap_err()
            .to_string();
        assert!(e.contains("JOB_COMPLETION_INDEX=\"x\""), "{e}");
    }
}
