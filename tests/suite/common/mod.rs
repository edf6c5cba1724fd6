//! Helpers shared by the sweep tests: build and run `tcvt sweep` commands, read a sweep
//! folder back with the parquet crate, and compare tables exactly (f64 by bits, so NaN = NaN).
#![allow(dead_code)]

pub mod gpu;

use arrow::array::{Array, AsArray};
use arrow::datatypes::{DataType, Float64Type, UInt32Type, UInt64Type};
use arrow::record_batch::RecordBatch;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// 60 designs of 12 points each: with `--chunk 1` ([`sweep_cmd`]) 60 chunks, so a kill (or a
/// second writer) after the third chunk lands with most of the sweep still to run.
pub const SIXTY_CHUNKS: &str = r#"
name = "resume"
[axes]
"geometry.cavity_radius" = { linear = [0.036, 0.044], count = 6 }
"cam.preload" = { linear = [0.0, 900.0], count = 10 }
[grid]
theta_deg = [-25.0, 0.0, 25.0]
input_torque = [10.0, 60.0]
input_speed_rpm = [1500.0, 3000.0]
"#;

pub fn tcvt() -> Command {
    Command::new(env!("CARGO_BIN_EXE_tcvt"))
}

/// `tcvt sweep FILE -o OUT --backend cpu EXTRA...`: the command every sweep test builds
/// (spawn it, or run it with [`run_ok`] / [`run_err`]).
pub fn cpu_sweep(file: &Path, out: &Path, extra: &[&str]) -> Command {
    let mut c = tcvt();
    c.arg("sweep")
        .arg(file)
        .arg("-o")
        .arg(out)
        .args(["--backend", "cpu"])
        .args(extra);
    c
}

/// `tcvt sweep FILE -o OUT --backend cpu --chunk 1`: the one-design-per-chunk run the
/// interruption tests kill and resume.
pub fn sweep_cmd(file: &Path, out: &Path) -> Command {
    cpu_sweep(file, out, &["--chunk", "1"])
}

/// Run `c` and insist that it succeeds.
pub fn run_ok(mut c: Command) -> Output {
    let out = c.output().unwrap();
    assert!(
        out.status.success(),
        "{c:?} failed ({}): {}\n{}",
        out.status,
        String::from_utf8_lossy(&out.stderr),
        String::from_utf8_lossy(&out.stdout)
    );
    out
}

/// Run `c`, insist that it fails with status 1 (an error, not a panic or a signal) and
/// return its stderr.
pub fn run_err(mut c: Command) -> String {
    let out = c.output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(out.status.code(), Some(1), "{c:?}: {}\n{err}", out.status);
    assert!(!err.contains("panicked"), "{err}");
    err
}

/// [`cpu_sweep`] run to success.
pub fn cpu_sweep_ok(file: &Path, out: &Path, extra: &[&str]) -> Output {
    run_ok(cpu_sweep(file, out, extra))
}

/// [`cpu_sweep`] run to failure: its stderr.
pub fn cpu_sweep_err(file: &Path, out: &Path, extra: &[&str]) -> String {
    run_err(cpu_sweep(file, out, extra))
}

/// Write `text` as `name` in `dir`, returning its path.
pub fn write_sweep(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// Run `tcvt sweep ARGS` and insist that it succeeds.
pub fn sweep_ok(args: &[&str]) -> Output {
    let mut c = tcvt();
    c.arg("sweep").args(args);
    run_ok(c)
}

/// Rows of a Parquet file.
pub fn rows(path: &Path) -> usize {
    read(path).iter().map(|b| b.num_rows()).sum()
}

pub fn read(path: &Path) -> Vec<RecordBatch> {
    tcvt::output::read_batches(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// One column as comparable strings (f64 by bit pattern).
pub fn column_strings(a: &dyn Array) -> Vec<String> {
    match a.data_type() {
        DataType::Float64 => a
            .as_primitive::<Float64Type>()
            .iter()
            .map(|v| v.map_or("<null>".to_string(), |v| format!("{:016x}", v.to_bits())))
            .collect(),
        DataType::UInt32 => a
            .as_primitive::<UInt32Type>()
            .iter()
            .map(|v| v.map_or("<null>".to_string(), |v| v.to_string()))
            .collect(),
        DataType::UInt64 => a
            .as_primitive::<UInt64Type>()
            .values()
            .iter()
            .map(|v| v.to_string())
            .collect(),
        DataType::Utf8 => a
            .as_string::<i32>()
            .iter()
            .map(|v| v.unwrap_or("<null>").to_string())
            .collect(),
        DataType::Boolean => a.as_boolean().iter().map(|v| format!("{v:?}")).collect(),
        other => panic!("unexpected column type {other}"),
    }
}

/// A whole table as rows of strings, with its column names.
#[derive(Debug, PartialEq, Eq)]
pub struct Table {
    pub columns: Vec<String>,
    pub rows: Vec<Vec<String>>,
}

pub fn table(batches: &[RecordBatch]) -> Table {
    // A file without rows (e.g. a chunk whose launches were all rejected) has no batches.
    let Some(schema) = batches.first().map(|b| b.schema()) else {
        return Table {
            columns: Vec::new(),
            rows: Vec::new(),
        };
    };
    let columns: Vec<String> = schema.fields().iter().map(|f| f.name().clone()).collect();
    let mut rows = Vec::new();
    for b in batches {
        let cols: Vec<Vec<String>> = b.columns().iter().map(|c| column_strings(c.as_ref())).collect();
        for i in 0..b.num_rows() {
            rows.push(cols.iter().map(|c| c[i].clone()).collect());
        }
    }
    Table { columns, rows }
}

/// Parquet files of a folder: relative path → (table, file key-value metadata).
pub type Files = BTreeMap<String, (Table, Vec<(String, String)>)>;

/// Every Parquet file under `dir` (relative path → table and key-value metadata), and
/// every other file name (to catch leftovers such as *.tmp).
pub fn folder(dir: &Path) -> (Files, Vec<String>) {
    let mut tables = BTreeMap::new();
    let mut others = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
                continue;
            }
            let rel = p.strip_prefix(dir).unwrap().display().to_string();
            if rel.ends_with(".parquet") {
                let kv = tcvt::output::read_key_value_metadata(&p).unwrap();
                tables.insert(rel, (table(&read(&p)), kv));
            } else {
                others.push(rel);
            }
        }
    }
    others.sort();
    (tables, others)
}

/// Assert two sweep folders hold the same tables (same files, rows, values, metadata).
pub fn assert_same_folder(a: &Path, b: &Path) {
    let (ta, oa) = folder(a);
    let (tb, ob) = folder(b);
    assert_eq!(oa, ob, "non-Parquet files differ");
    assert_eq!(
        ta.keys().collect::<Vec<_>>(),
        tb.keys().collect::<Vec<_>>(),
        "different Parquet files"
    );
    for (k, (t, kv)) in &ta {
        let (u, kv2) = &tb[k];
        assert_eq!(t, u, "{k}: tables differ");
        assert_eq!(kv, kv2, "{k}: file metadata differs");
    }
}

/// Leftover temporaries anywhere under `dir`.
pub fn tmp_files(dir: &Path) -> Vec<String> {
    folder(dir)
        .1
        .into_iter()
        .filter(|f| f.ends_with(".tmp"))
        .collect()
}

/// The paper's three launches (cases a, b, c) at time step `dt` [s].
pub fn paper_launches(dt: f64) -> Vec<tcvt::vehicle::launch::LaunchCase> {
    use tcvt::vehicle::{launch::LaunchCase, Placement};
    [Placement::None, Placement::P4Wheels, Placement::P3Driveshaft]
        .into_iter()
        .map(|p| LaunchCase {
            dt,
            ..LaunchCase::paper(p)
        })
        .collect()
}
