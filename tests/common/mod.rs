//! Helpers shared by the sweep tests: run the `tcvt` binary, read a sweep folder back with
//! the parquet crate, and compare tables exactly (f64 by bits, so NaN = NaN).
#![allow(dead_code)]

pub mod gpu;

use arrow::array::{Array, AsArray};
use arrow::datatypes::{DataType, Float64Type, UInt32Type, UInt64Type};
use arrow::record_batch::RecordBatch;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

pub fn tcvt() -> Command {
    Command::new(env!("CARGO_BIN_EXE_tcvt"))
}

/// Write `text` as `name` in `dir`, returning its path.
/// `tcvt sweep FILE -o OUT --backend cpu --chunk 1`: the one-design-per-chunk run the
/// interruption tests kill and resume.
pub fn sweep_cmd(file: &Path, out: &Path) -> Command {
    let mut c = tcvt();
    c.args([
        "sweep",
        file.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--backend",
        "cpu",
        "--chunk",
        "1",
    ]);
    c
}

pub fn write_sweep(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// Run `tcvt sweep ARGS` and insist that it succeeds.
pub fn sweep_ok(args: &[&str]) -> Output {
    let out = tcvt().arg("sweep").args(args).output().unwrap();
    assert!(
        out.status.success(),
        "tcvt sweep {args:?} failed: {}\n{}",
        String::from_utf8_lossy(&out.stderr),
        String::from_utf8_lossy(&out.stdout)
    );
    out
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

/// Every Parquet file under `dir` (relative path → table and key-value metadata), and
/// every other file name (to catch leftovers such as *.tmp).
/// Parquet files of a folder: relative path → (table, file key-value metadata).
pub type Files = BTreeMap<String, (Table, Vec<(String, String)>)>;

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
