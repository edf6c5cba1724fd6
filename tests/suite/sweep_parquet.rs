//! A sweep's Parquet output read back with the parquet crate: row counts, column types,
//! units metadata, file metadata, zstd, and values equal to a direct `physics::solve`.

use crate::common;

use arrow::array::{AsArray, RecordBatch};
use arrow::datatypes::{DataType, Float64Type, UInt32Type, UInt64Type};
use common::*;
use parquet::basic::Compression;
use parquet::file::reader::{FileReader, SerializedFileReader};
use std::path::Path;
use tcvt::design::{Design, RANGES};
use tcvt::physics::{solve, OperatingPoint, SolverConfig};
use tcvt::sweep::tables::{design_columns, field_column, map_columns};
use tcvt::sweep::SweepSpec;

const SWEEP: &str = r#"
name = "readback"
[vehicle]
motor = { power = 10000.0, max_speed_rpm = 900.0, lambda = 4.0 }
[axes]
"geometry.cavity_radius" = [0.038, 0.042]
"cam.preload" = { linear = [0.0, 500.0], count = 2 }
lubricant = ["table3", "mineral_oil_100c"]
placement = ["none", "p4_wheels"]
[grid]
theta_deg = [-20.0, 0.0, 20.0, 40.0]   # 40 deg is past the tilt limit: infeasible_geometry
input_torque = [0.0, 30.0]             # 0: no_load
input_speed_rpm = [2000.0]
"#;

fn concat(b: &[RecordBatch]) -> RecordBatch {
    arrow::compute::concat_batches(&b[0].schema(), b).unwrap()
}

fn f64_col<'a>(b: &'a RecordBatch, name: &str) -> &'a [f64] {
    b.column_by_name(name)
        .unwrap()
        .as_primitive::<Float64Type>()
        .values()
}
/// A nullable f64 column (null: no value applies, never NaN).
fn opt_col(b: &RecordBatch, name: &str) -> Vec<Option<f64>> {
    b.column_by_name(name)
        .unwrap()
        .as_primitive::<Float64Type>()
        .iter()
        .collect()
}
fn u32_col<'a>(b: &'a RecordBatch, name: &str) -> &'a [u32] {
    b.column_by_name(name)
        .unwrap()
        .as_primitive::<UInt32Type>()
        .values()
}
fn u64_col<'a>(b: &'a RecordBatch, name: &str) -> &'a [u64] {
    b.column_by_name(name)
        .unwrap()
        .as_primitive::<UInt64Type>()
        .values()
}
fn str_col(b: &RecordBatch, name: &str) -> Vec<String> {
    b.column_by_name(name)
        .unwrap()
        .as_string::<i32>()
        .iter()
        .map(|s| s.unwrap().to_string())
        .collect()
}

fn check_schema_and_metadata<T: tcvt::output::Rows>(path: &Path, cols: &tcvt::output::Table<T>, rows: i64) {
    let batches = read(path);
    let schema = batches[0].schema();
    assert_eq!(schema.fields().len(), cols.len(), "{}", path.display());
    for (f, c) in schema.fields().iter().zip(cols) {
        assert_eq!(f.name(), c.name);
        assert_eq!(f.data_type(), &c.kind.data_type(), "{}", c.name);
        assert_eq!(
            f.metadata().get("unit").map(String::as_str),
            Some(c.unit),
            "{}",
            c.name
        );
    }
    let r = SerializedFileReader::new(std::fs::File::open(path).unwrap()).unwrap();
    let md = r.metadata();
    assert_eq!(md.file_metadata().num_rows(), rows, "{}", path.display());
    for rg in md.row_groups() {
        for c in rg.columns() {
            assert!(
                matches!(c.compression(), Compression::ZSTD(_)),
                "{:?}",
                c.compression()
            );
        }
    }
    let kv: std::collections::HashMap<String, String> = tcvt::output::read_key_value_metadata(path)
        .unwrap()
        .into_iter()
        .collect();
    assert_eq!(kv["sweep_text"], SWEEP);
    assert_eq!(kv["tcvt_version"], env!("CARGO_PKG_VERSION"));
    assert_eq!(kv["backend"], "cpu");
    assert!(kv["adapter"].contains("CPU"), "{}", kv["adapter"]);
    let units: serde_json::Value = serde_json::from_str(&kv["units"]).unwrap();
    for c in cols {
        assert_eq!(units[c.name], c.unit, "{}", c.name);
    }
}

#[test]
fn tables_read_back_with_units_and_equal_a_direct_solve() {
    let dir = tempfile::tempdir().unwrap();
    let file = write_sweep(dir.path(), "readback.toml", SWEEP);
    let out = dir.path().join("out");
    sweep_ok(&[
        file.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--backend",
        "cpu",
        "--chunk",
        "5",
    ]);
    let spec = SweepSpec::load(&file).unwrap();
    assert_eq!(spec.total, 16);
    let points = spec.grid.points();
    assert_eq!(points, 8);

    // designs.parquet: one row per design, every column typed and with its unit.
    let designs_path = out.join("designs.parquet");
    check_schema_and_metadata(&designs_path, design_columns(), 16);
    let designs = concat(&read(&designs_path));
    assert_eq!(designs.num_rows(), 16);
    // Chunks of 5 designs: 4 map files, 5 + 5 + 5 + 1 designs.
    let mut map_batches = Vec::new();
    for c in 0..4 {
        let p = out.join(format!("maps/chunk={c:06}/part-0.parquet"));
        let rows = if c < 3 { 5 * points } else { points } as i64;
        check_schema_and_metadata(&p, map_columns(), rows);
        map_batches.extend(read(&p));
    }
    assert!(!out.join("maps/chunk=000004").exists());
    let maps = concat(&map_batches);
    assert_eq!(maps.num_rows(), 16 * points);

    // Designs: ids and parameters equal the generator's.
    let ids = str_col(&designs, "design_id");
    let idx = u64_col(&designs, "design_index");
    let placement = str_col(&designs, "placement");
    let lub = str_col(&designs, "lubricant_preset");
    for i in 0..16 {
        let g = spec.design(i as u64);
        assert_eq!(idx[i], i as u64);
        assert_eq!(ids[i], tcvt::sweep::id_hex(g.design_id));
        assert_eq!(placement[i], g.powertrain.placement.as_str());
        assert_eq!(lub[i], g.lubricant_preset);
        assert_eq!(
            tcvt::design::Lubricant::preset(&lub[i]),
            Some(g.design.lubricant),
            "no lubricant.* axis here: the fluid is the preset"
        );
        assert_eq!(f64_col(&designs, "motor_power")[i], 10000.0);
    }
    assert!(lub.contains(&"mineral_oil_100c".to_string()) && lub.contains(&"table3".to_string()));
    let mut unique = ids.clone();
    unique.sort();
    unique.dedup();
    assert_eq!(unique.len(), 16, "design ids are unique");

    // Rebuild each design from its row alone and compare sampled map rows with a direct
    // CPU solve, bit for bit.
    let rebuild = |row: usize| -> Design {
        let mut d = Design::default();
        for r in RANGES {
            let col = field_column(r.field);
            let v = match designs.column_by_name(&col).unwrap().data_type() {
                DataType::UInt32 => u32_col(&designs, &col)[row] as f64,
                _ => f64_col(&designs, &col)[row],
            };
            d.set_field(r.field, v);
        }
        d.geometry.roller_rolling_radius = str_col(&designs, "geometry_roller_rolling_radius")[row]
            .parse()
            .unwrap();
        d
    };
    let map_idx = u64_col(&maps, "design_index");
    let status = str_col(&maps, "status");
    let cfg = SolverConfig::default();
    let mut seen = std::collections::HashSet::new();
    for row in (0..maps.num_rows()).step_by(3) {
        let di = map_idx[row] as usize;
        let d = rebuild(di);
        assert_eq!(d, spec.design(di as u64).design, "row {di} rebuilds the design");
        let op = OperatingPoint {
            theta: opt_col(&maps, "theta")[row].unwrap_or(f64::NAN),
            alpha: 0.0,
            beta: 0.0,
            input_speed: f64_col(&maps, "input_speed")[row],
            input_torque: f64_col(&maps, "input_torque")[row],
        };
        let r = solve(&d, &op, &cfg);
        assert_eq!(status[row], r.status.as_str(), "row {row}");
        seen.insert(r.status.as_str());
        for (col, v) in [
            ("ratio", r.ratio),
            ("ratio_ideal", r.ratio_ideal),
            ("efficiency", r.efficiency),
            ("cr", r.cr),
            ("slip_in", r.slip_in),
            ("slip_out", r.slip_out),
            ("loss_spin", r.losses.spin),
            ("loss_bearing", r.losses.bearing),
            ("p0_in", r.input.p0),
            ("film_out", r.output.film_thickness),
        ] {
            assert_eq!(
                f64_col(&maps, col)[row].to_bits(),
                v.to_bits(),
                "row {row} column {col}"
            );
        }
    }
    assert!(
        seen.contains("ok") && seen.contains("infeasible_geometry") && seen.contains("no_load"),
        "{seen:?}"
    );

    // Summaries agree with the map rows.
    let d_status = str_col(&designs, "status");
    let best = opt_col(&designs, "efficiency_best");
    for (i, st) in d_status.iter().enumerate() {
        let rows: Vec<usize> = (0..maps.num_rows()).filter(|r| map_idx[*r] == i as u64).collect();
        let effs: Vec<f64> = rows
            .iter()
            .filter(|r| status[**r] == "ok")
            .map(|r| f64_col(&maps, "efficiency")[*r])
            .collect();
        assert_eq!(rows.len(), points);
        assert_eq!(u32_col(&designs, "points_ok")[i] as usize, effs.len());
        assert_eq!(
            st,
            if effs.len() == points {
                "ok"
            } else if effs.is_empty() {
                st
            } else {
                "partial"
            }
        );
        if effs.is_empty() {
            assert_eq!(best[i], None, "no ok point: null, never NaN");
        } else {
            assert_eq!(
                best[i],
                Some(effs.iter().cloned().fold(f64::NEG_INFINITY, f64::max))
            );
        }
    }
}

#[test]
fn built_in_default_runs_and_dry_run_counts() {
    let dir = tempfile::tempdir().unwrap();
    let dry = sweep_ok(&["--dry-run", "--backend", "cpu"]);
    let text = String::from_utf8_lossy(&dry.stdout);
    assert!(text.contains("designs      27 in the sweep"), "{text}");
    assert!(text.contains("points       30 per design"), "{text}");
    assert!(text.contains("time") && text.contains("disk"), "{text}");
    assert!(!Path::new("sweep.json").exists());

    let out = dir.path().join("default");
    sweep_ok(&["-o", out.to_str().unwrap(), "--backend", "cpu"]);
    let designs = concat(&read(&out.join("designs.parquet")));
    assert_eq!(designs.num_rows(), 27);
    let placements = str_col(&designs, "placement");
    for p in ["none", "p4_wheels", "p3_driveshaft"] {
        assert_eq!(placements.iter().filter(|x| *x == p).count(), 9, "{p}");
    }
    assert!(str_col(&designs, "status").iter().any(|s| s == "ok"));
    // The paper's launch ran for every design; the full-load one was not asked for.
    let paper = str_col(&designs, "paper_25s_status");
    assert!(paper.iter().all(|s| s == "ok" || s == "trace_miss"), "{paper:?}");
    assert!(str_col(&designs, "full_load_100kmh_status")
        .iter()
        .all(|s| s == "not_requested"));
    let steps = u32_col(&designs, "paper_25s_steps");
    let launches = concat(&read(&out.join("launches/chunk=000000/part-0.parquet")));
    assert_eq!(
        launches.num_rows(),
        steps.iter().map(|s| *s as usize).sum::<usize>()
    );
    assert!(steps.iter().all(|s| *s == 101), "25 s at dt 0.25 s: {steps:?}");
}
