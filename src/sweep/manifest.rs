//! What marks work as done: a manifest per chunk (`DIR/_chunks/chunk=NNNNNN.json`) and one
//! per finished run or shard (`DIR/_SUCCESS`, `DIR/_SUCCESS-shard-K-of-N`), each written
//! last, atomically, naming its files with their row counts and sizes and the layout hash.
//!
//! A chunk is complete only when its manifest matches the folder's layout (layout hash,
//! chunk index, design range) and every file it names is there with that size and that
//! many rows in its Parquet footer — never because a file exists.

use super::layout::{
    chunk_manifest_path, designs_rel, launches_rel, maps_rel, vehicle_maps_rel, write_atomic, Layout, Shard,
    DESIGNS_FILE,
};
use super::runner::SweepError;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// One file of a manifest.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct FileEntry {
    /// Relative to the sweep folder, `/`-separated.
    pub path: String,
    pub rows: u64,
    pub bytes: u64,
}

impl FileEntry {
    /// Describe `dir/rel` as it is now (size from the file system, rows from the footer).
    pub fn of(dir: &Path, rel: &str) -> Result<FileEntry, String> {
        let p = dir.join(rel);
        let bytes = std::fs::metadata(&p).map_err(|e| format!("{rel}: {e}"))?.len();
        let rows = parquet_rows(&p).map_err(|e| format!("{rel}: {e}"))?;
        Ok(FileEntry {
            path: rel.to_string(),
            rows,
            bytes,
        })
    }

    /// Why `dir/self.path` is not the file this entry describes (None: it is).
    pub fn mismatch(&self, dir: &Path) -> Option<String> {
        match FileEntry::of(dir, &self.path) {
            Err(e) => Some(e),
            Ok(now) if now.bytes != self.bytes => Some(format!(
                "{}: {} bytes, the manifest says {}",
                self.path, now.bytes, self.bytes
            )),
            Ok(now) if now.rows != self.rows => Some(format!(
                "{}: {} rows, the manifest says {}",
                self.path, now.rows, self.rows
            )),
            Ok(_) => None,
        }
    }
}

/// Rows in a Parquet file's footer.
pub fn parquet_rows(path: &Path) -> Result<u64, String> {
    use parquet::file::reader::{FileReader, SerializedFileReader};
    let f = std::fs::File::open(path).map_err(|e| e.to_string())?;
    let r = SerializedFileReader::new(f).map_err(|e| format!("not a readable Parquet file ({e})"))?;
    Ok(r.metadata().file_metadata().num_rows().max(0) as u64)
}

/// `DIR/_chunks/chunk=NNNNNN.json`.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct ChunkManifest {
    pub chunk: u64,
    /// Design indices `first_design .. first_design + designs`.
    pub first_design: u64,
    pub designs: u64,
    pub layout_hash: String,
    /// designs, maps and (when the sweep has launches) launches files, then (launches on
    /// cavity maps) the vehicle_maps file.
    pub files: Vec<FileEntry>,
}

/// The files a chunk must have, relative to the folder.
pub fn chunk_files(c: u64, with_launches: bool, with_vehicle_maps: bool) -> Vec<String> {
    let mut v = vec![designs_rel(c), maps_rel(c)];
    if with_launches {
        v.push(launches_rel(c));
    }
    if with_vehicle_maps {
        v.push(vehicle_maps_rel(c));
    }
    v
}

impl ChunkManifest {
    /// Describe chunk `c`'s files as written and write its manifest (last).
    pub fn write(
        out: &Path,
        c: u64,
        layout: &Layout,
        layout_hash: &str,
        with_launches: bool,
        with_vehicle_maps: bool,
    ) -> Result<ChunkManifest, SweepError> {
        let range = layout.range(c);
        let files = chunk_files(c, with_launches, with_vehicle_maps)
            .iter()
            .map(|rel| FileEntry::of(out, rel))
            .collect::<Result<Vec<_>, _>>()
            .map_err(|message| SweepError::Layout {
                path: out.to_path_buf(),
                message,
            })?;
        let m = ChunkManifest {
            chunk: c,
            first_design: range.start,
            designs: range.end - range.start,
            layout_hash: layout_hash.to_string(),
            files,
        };
        let path = chunk_manifest_path(out, c);
        if let Some(p) = path.parent() {
            std::fs::create_dir_all(p).map_err(|e| SweepError::Io {
                path: p.to_path_buf(),
                source: e,
            })?;
        }
        write_atomic(&path, json(&m).as_bytes())?;
        Ok(m)
    }

    /// Chunk `c` of `out` if it is complete for this layout; Err(why not) otherwise
    /// (Err(None): no manifest at all).
    pub fn check(
        out: &Path,
        c: u64,
        layout: &Layout,
        layout_hash: &str,
        with_launches: bool,
        with_vehicle_maps: bool,
    ) -> Result<ChunkManifest, Option<String>> {
        let path = chunk_manifest_path(out, c);
        let text = match std::fs::read_to_string(&path) {
            Ok(t) => t,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Err(None),
            Err(e) => return Err(Some(format!("{}: {e}", path.display()))),
        };
        let m: ChunkManifest =
            serde_json::from_str(&text).map_err(|e| Some(format!("{}: unreadable ({e})", path.display())))?;
        let range = layout.range(c);
        let why = if m.layout_hash != layout_hash {
            Some(format!(
                "layout hash {} ≠ the folder's {layout_hash}",
                m.layout_hash
            ))
        } else if m.chunk != c || m.first_design != range.start || m.designs != range.end - range.start {
            Some(format!(
                "chunk {} designs {}..{} ≠ the layout's chunk {c} designs {}..{}",
                m.chunk,
                m.first_design,
                m.first_design + m.designs,
                range.start,
                range.end
            ))
        } else if m.files.iter().map(|f| f.path.clone()).collect::<Vec<_>>()
            != chunk_files(c, with_launches, with_vehicle_maps)
        {
            Some("its file list is not this sweep's".into())
        } else if m.files[0].rows != m.designs {
            Some(format!(
                "{} design rows for {} designs",
                m.files[0].rows, m.designs
            ))
        } else {
            m.files.iter().find_map(|f| f.mismatch(out))
        };
        match why {
            None => Ok(m),
            Some(w) => Err(Some(format!("{}: {w}", path.display()))),
        }
    }
}

/// `_SUCCESS` (an unsharded run) or `_SUCCESS-shard-K-of-N`.
pub fn success_name(shard: Shard) -> String {
    if shard.count == 1 {
        "_SUCCESS".into()
    } else {
        format!("_SUCCESS-shard-{}", shard.file_tag())
    }
}

/// The shard a success file name marks, or None for other names.
pub fn success_shard(name: &str) -> Option<Shard> {
    if name == "_SUCCESS" {
        return Some(Shard::default());
    }
    Shard::from_file_tag(name.strip_prefix("_SUCCESS-shard-")?)
}

/// Rows per table of a finished run or shard.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Rows {
    pub designs: u64,
    pub maps: u64,
    pub launches: u64,
    /// Rows of `vehicle_maps` (launches on cavity maps).
    #[serde(default)]
    pub vehicle_maps: u64,
}

/// A finished run or shard: written after its last chunk (and designs.parquet).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Success {
    pub layout_hash: String,
    pub sweep_name: String,
    /// `K/N`.
    pub shard: String,
    /// Chunks of this shard, ascending.
    pub chunks: Vec<u64>,
    pub rows: Rows,
    /// Every file of the shard: chunk manifests' files, then designs.parquet (unsharded).
    pub files: Vec<FileEntry>,
}

fn json<T: Serialize>(v: &T) -> String {
    format!("{:#}\n", serde_json::to_value(v).expect("plain data serialises"))
}

impl Success {
    /// Build from the chunk manifests (and designs.parquet when `assembled`) and write it.
    pub fn write(
        out: &Path,
        shard: Shard,
        sweep_name: &str,
        layout_hash: &str,
        manifests: &[ChunkManifest],
        assembled: bool,
    ) -> Result<Success, SweepError> {
        let mut rows = Rows::default();
        let mut files = Vec::new();
        for m in manifests {
            for f in &m.files {
                let table = if f.path.starts_with("designs/") {
                    &mut rows.designs
                } else if f.path.starts_with("maps/") {
                    &mut rows.maps
                } else if f.path.starts_with("vehicle_maps/") {
                    &mut rows.vehicle_maps
                } else {
                    &mut rows.launches
                };
                *table += f.rows;
                files.push(f.clone());
            }
        }
        if assembled {
            files.push(
                FileEntry::of(out, DESIGNS_FILE).map_err(|message| SweepError::Layout {
                    path: out.to_path_buf(),
                    message,
                })?,
            );
        }
        let s = Success {
            layout_hash: layout_hash.to_string(),
            sweep_name: sweep_name.to_string(),
            shard: shard.to_string(),
            chunks: manifests.iter().map(|m| m.chunk).collect(),
            rows,
            files,
        };
        write_atomic(&out.join(success_name(shard)), json(&s).as_bytes())?;
        Ok(s)
    }

    /// Read `path`; None when it does not exist.
    pub fn read(path: &Path) -> Result<Option<Success>, SweepError> {
        let text = match std::fs::read_to_string(path) {
            Ok(t) => t,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
            Err(e) => {
                return Err(SweepError::Io {
                    path: path.to_path_buf(),
                    source: e,
                })
            }
        };
        serde_json::from_str(&text)
            .map(Some)
            .map_err(|e| SweepError::Layout {
                path: path.to_path_buf(),
                message: format!("unreadable success manifest ({e})"),
            })
    }

    /// Why the folder `dir` no longer holds what this manifest lists (None: it does).
    pub fn mismatch(&self, dir: &Path, layout_hash: &str) -> Option<String> {
        if self.layout_hash != layout_hash {
            return Some(format!(
                "layout hash {} ≠ the folder's {layout_hash}",
                self.layout_hash
            ));
        }
        if let Some(c) = self
            .chunks
            .iter()
            .find(|c| !chunk_manifest_path(dir, **c).is_file())
        {
            return Some(format!("the manifest of chunk {c} is missing"));
        }
        self.files.iter().find_map(|f| f.mismatch(dir))
    }

    pub fn shard(&self) -> Option<Shard> {
        self.shard.parse().ok()
    }
}

/// Every success manifest in `dir`: (file path, shard it marks).
pub fn success_files(dir: &Path) -> Result<Vec<(PathBuf, Shard)>, SweepError> {
    let mut v = Vec::new();
    let entries = std::fs::read_dir(dir).map_err(|e| SweepError::Io {
        path: dir.to_path_buf(),
        source: e,
    })?;
    for e in entries.flatten() {
        if let Some(s) = success_shard(&e.file_name().to_string_lossy()) {
            v.push((e.path(), s));
        }
    }
    v.sort_by_key(|(_, s)| (s.count, s.index));
    Ok(v)
}
