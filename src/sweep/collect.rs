//! `tcvt collect OUT DIR...`: the finished shards of one sweep (each shard's folder, or one
//! shared folder) into one dataset: `OUT/sweep.json`, the hive-partitioned
//! `maps/chunk=N/`, `launches/chunk=N/`, `vehicle_maps/chunk=N/` and `designs/chunk=N/` files, `OUT/designs.parquet`
//! and `OUT/_SUCCESS` — the folder a one-machine run writes.
//!
//! Refused, naming the folder or shard: a folder without `sweep.json` or without a success
//! manifest (its shard has not finished), a shard of another sweep (different layout hash:
//! what changed is said), shards of different counts, a missing shard, a file that no
//! longer matches its manifest.

use super::layout::{chunk_manifest_path, designs_chunk_path, tmp_of, LayoutFile, Shard, LAYOUT_FILE};
use super::lock::FolderLock;
use super::manifest::{success_files, success_name, ChunkManifest, FileEntry, Success};
use super::runner::{assemble_designs, SweepError};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// What [`collect`] did.
#[derive(Debug, Clone, Default)]
pub struct CollectSummary {
    pub shards: u32,
    pub chunks: u64,
    pub designs: u64,
    pub map_rows: u64,
    pub launch_rows: u64,
    pub vehicle_map_rows: u64,
    /// Files hard-linked (same file system) and copied.
    pub linked: u64,
    pub copied: u64,
    /// OUT already held this collection: nothing was done.
    pub already_complete: bool,
}

fn refuse(path: &Path, message: String) -> SweepError {
    SweepError::Layout {
        path: path.to_path_buf(),
        message,
    }
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> SweepError + '_ {
    move |e| SweepError::Io {
        path: path.to_path_buf(),
        source: e,
    }
}

/// A finished shard found in one of the folders.
struct Found {
    dir: PathBuf,
    marker: PathBuf,
    shard: Shard,
    success: Success,
}

/// Link (or, across file systems, copy) `src` to `dst` through `dst.tmp`.
fn place(src: &Path, dst: &Path, sum: &mut CollectSummary) -> Result<(), SweepError> {
    if let Some(p) = dst.parent() {
        std::fs::create_dir_all(p).map_err(io(p))?;
    }
    let tmp = tmp_of(dst);
    let _ = std::fs::remove_file(&tmp);
    let res = match std::fs::hard_link(src, &tmp) {
        Ok(()) => {
            sum.linked += 1;
            Ok(())
        }
        Err(_) => std::fs::copy(src, &tmp)
            .and_then(|_| std::fs::File::open(&tmp)?.sync_all())
            .map(|()| sum.copied += 1),
    }
    .and_then(|()| std::fs::rename(&tmp, dst));
    if res.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    res.map_err(io(dst))
}

/// The metadata the assembled designs.parquet carries: the chunk files' own, less what the
/// table writer adds itself.
fn designs_metadata(first_chunk: &Path) -> Result<Vec<(String, String)>, SweepError> {
    Ok(crate::output::read_key_value_metadata(first_chunk)?
        .into_iter()
        .filter(|(k, _)| k != "units" && k != "tcvt_version")
        .collect())
}

/// Collect the finished shards in `dirs` into `out`; `note` receives what stderr should say.
///
/// Phases: one layout for all folders; their finished shards; one complete set of them;
/// every chunk owned by exactly one; OUT prepared (or found already collected); the chunk
/// files and manifests placed, then designs.parquet, then `_SUCCESS`.
pub fn collect(
    out: &Path,
    dirs: &[PathBuf],
    note: &mut dyn FnMut(String),
) -> Result<CollectSummary, SweepError> {
    if dirs.is_empty() {
        return Err(refuse(
            out,
            "no shard folders given: tcvt collect OUT DIR...".into(),
        ));
    }
    let lf = common_layout(dirs)?;
    let found = finished_shards(dirs, &lf)?;
    let chosen = complete_set(&found, dirs, out)?;
    let layout = lf.layout();
    let chunk_dir = chunk_owners(&chosen, layout.chunks, out)?;
    std::fs::create_dir_all(out).map_err(io(out))?;
    let _lock = FolderLock::acquire(out, Shard::default(), &mut |m| note(m))?;
    let mut sum = CollectSummary {
        shards: chosen.len() as u32,
        chunks: layout.chunks,
        ..Default::default()
    };
    if let Some(s) = Success::read(&out.join(success_name(Shard::default())))? {
        if s.mismatch(out, &lf.layout_hash).is_none() {
            sum.already_complete = true;
            sum.designs = s.rows.designs;
            sum.map_rows = s.rows.maps;
            sum.launch_rows = s.rows.launches;
            sum.vehicle_map_rows = s.rows.vehicle_maps;
            return Ok(sum);
        }
    }
    prepare_out(out, &lf)?;
    // Chunk files and manifests, then designs.parquet, then _SUCCESS.
    let mut manifests = Vec::with_capacity(layout.chunks as usize);
    for (&c, dir) in &chunk_dir {
        let m = ChunkManifest::check(dir, c, &layout, &lf.layout_hash, lf.launches, lf.vehicle_maps)
            .map_err(|why| refuse(dir, why.unwrap_or_else(|| format!("chunk {c} has no manifest"))))?;
        for FileEntry { path, rows, .. } in &m.files {
            place(&dir.join(path), &out.join(path), &mut sum)?;
            if path.starts_with("designs/") {
                sum.designs += rows;
            } else if path.starts_with("maps/") {
                sum.map_rows += rows;
            } else if path.starts_with("vehicle_maps/") {
                sum.vehicle_map_rows += rows;
            } else {
                sum.launch_rows += rows;
            }
        }
        place(
            &chunk_manifest_path(dir, c),
            &chunk_manifest_path(out, c),
            &mut sum,
        )?;
        manifests.push(m);
    }
    let meta = designs_metadata(&designs_chunk_path(out, 0))?;
    assemble_designs(out, &layout, &meta)?;
    Success::write(
        out,
        Shard::default(),
        &lf.sweep_name,
        &lf.layout_hash,
        &manifests,
        true,
    )?;
    Ok(sum)
}

/// Phase 1: every folder has a `sweep.json`, and all describe one sweep.
fn common_layout(dirs: &[PathBuf]) -> Result<LayoutFile, SweepError> {
    let mut layout: Option<(&PathBuf, LayoutFile)> = None;
    for d in dirs {
        let lf = LayoutFile::read(d)?.ok_or_else(|| {
            refuse(
                &d.join(LAYOUT_FILE),
                "missing: not a tcvt sweep folder (or its shard never started)".into(),
            )
        })?;
        match &layout {
            None => layout = Some((d, lf)),
            Some((d0, l0)) => {
                if let Some(what) = lf.mismatch(l0) {
                    return Err(refuse(
                        d,
                        format!(
                            "belongs to another sweep than {} (layout hash {} vs {}: {what})",
                            d0.display(),
                            lf.layout_hash,
                            l0.layout_hash
                        ),
                    ));
                }
            }
        }
    }
    Ok(layout.expect("dirs is not empty").1)
}

/// Phase 2: the finished shards in the folders, each still matching its folder.
fn finished_shards(dirs: &[PathBuf], lf: &LayoutFile) -> Result<Vec<Found>, SweepError> {
    let mut found: Vec<Found> = Vec::new();
    for d in dirs {
        let markers = success_files(d)?;
        if markers.is_empty() {
            return Err(refuse(
                d,
                "no _SUCCESS manifest: its shard has not finished (rerun it with the same command and --resume)"
                    .into(),
            ));
        }
        for (marker, shard) in markers {
            let success = Success::read(&marker)?.expect("listed just now");
            if success.layout_hash != lf.layout_hash {
                return Err(refuse(
                    &marker,
                    format!(
                        "shard {shard} of another sweep (layout hash {} vs {}): it is not part of this collection",
                        success.layout_hash, lf.layout_hash
                    ),
                ));
            }
            if let Some(why) = success.mismatch(d, &lf.layout_hash) {
                return Err(refuse(&marker, format!("no longer matches its folder: {why}")));
            }
            found.push(Found {
                dir: d.clone(),
                marker,
                shard,
                success,
            });
        }
    }
    Ok(found)
}

/// Phase 3: one complete set of shards: a whole run, or 1..N of one count N.
fn complete_set<'f>(found: &'f [Found], dirs: &[PathBuf], out: &Path) -> Result<Vec<&'f Found>, SweepError> {
    if let Some(whole) = found.iter().find(|f| f.shard.count == 1) {
        return Ok(vec![whole]);
    }
    let n = found[0].shard.count;
    if let Some(f) = found.iter().find(|f| f.shard.count != n) {
        return Err(refuse(
            &f.marker,
            format!(
                "shard {} does not fit shard {} ({}): one sweep is split one way",
                f.shard,
                found[0].shard,
                found[0].marker.display()
            ),
        ));
    }
    let mut by_index: BTreeMap<u32, &Found> = BTreeMap::new();
    for f in found {
        by_index.entry(f.shard.index).or_insert(f);
    }
    let missing: Vec<String> = (1..=n)
        .filter(|k| !by_index.contains_key(k))
        .map(|k| format!("{k}/{n} ({})", success_name(Shard { index: k, count: n })))
        .collect();
    if !missing.is_empty() {
        let given: Vec<String> = dirs.iter().map(|d| d.display().to_string()).collect();
        return Err(refuse(
            out,
            format!(
                "shard {} missing: not found in {} (it has not finished, or its folder was not given)",
                missing.join(", "),
                given.join(", ")
            ),
        ));
    }
    Ok(by_index.into_values().collect())
}

/// Phase 4: the folder of every chunk, each chunk claimed by exactly one shard.
fn chunk_owners<'f>(
    chosen: &[&'f Found],
    chunks: u64,
    out: &Path,
) -> Result<BTreeMap<u64, &'f Path>, SweepError> {
    let mut chunk_dir: BTreeMap<u64, &Path> = BTreeMap::new();
    for f in chosen {
        for &c in &f.success.chunks {
            if chunk_dir.insert(c, &f.dir).is_some() {
                return Err(refuse(&f.marker, format!("chunk {c} is claimed by two shards")));
            }
        }
    }
    if let Some(c) = (0..chunks).find(|c| !chunk_dir.contains_key(c)) {
        return Err(refuse(out, format!("chunk {c} is in none of the shards")));
    }
    Ok(chunk_dir)
}

/// Phase 5: OUT is new, empty, or this very collection already (then its layout stays).
fn prepare_out(out: &Path, lf: &LayoutFile) -> Result<(), SweepError> {
    match LayoutFile::read(out)? {
        Some(o) if o.layout_hash == lf.layout_hash => Ok(()),
        Some(o) => Err(refuse(
            &out.join(LAYOUT_FILE),
            format!(
                "OUT holds another sweep (layout hash {}): collect into a new folder",
                o.layout_hash
            ),
        )),
        None => {
            let stray = std::fs::read_dir(out)
                .map_err(io(out))?
                .flatten()
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .find(|n| !n.starts_with(".tcvt-lock-"));
            if let Some(n) = stray {
                return Err(refuse(
                    out,
                    format!("not empty ({n}): collect into a new or empty folder"),
                ));
            }
            lf.create(out)?;
            Ok(())
        }
    }
}
