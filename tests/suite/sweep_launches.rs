//! Launches inside a sweep: the `launches/` time series (row counts = Σ steps, units), the
//! per-launch summary columns of `designs` (null where they do not apply), equality with a
//! direct `run_launches` of the same case, and kill + `--resume` with launches on.

use crate::common;

use arrow::array::{Array, AsArray, RecordBatch};
use arrow::datatypes::{Float64Type, UInt32Type};
use common::*;
use std::path::Path;
use std::process::Stdio;
use std::time::{Duration, Instant};
use tcvt::batch::Solver;
use tcvt::sweep::runner::launch_case;
use tcvt::sweep::spec::LAUNCHES;
use tcvt::sweep::tables::launch_columns;
use tcvt::sweep::SweepSpec;
use tcvt::vehicle::launch::run_launches;
use tcvt::vehicle::Vehicle;

// A 700-rpm motor: on the wheels it runs; on the crank (idle 800 rpm) it never could, so
// that design's launches are rejected before running. dt = 1 s keeps the launches short.
const SWEEP: &str = r#"
name = "launches"
[vehicle]
motor = { power = 14400.0, max_speed_rpm = 700.0, lambda = 4.0 }
launches = ["paper_25s", "full_load_100kmh"]
dt = 1.0
[axes]
placement = ["none", "p4_wheels", "p1_engine"]
[grid]
theta_deg = [0.0]
input_torque = [30.0]
input_speed_rpm = [2000.0]
"#;

fn run(file: &Path, out: &Path, chunk: &str) {
    cpu_sweep_ok(file, out, &["--chunk", chunk]);
}

fn concat(b: &[RecordBatch]) -> RecordBatch {
    arrow::compute::concat_batches(&b[0].schema(), b).unwrap()
}

fn strs(b: &RecordBatch, name: &str) -> Vec<String> {
    let c = b.column_by_name(name).unwrap_or_else(|| panic!("{name}"));
    c.as_string::<i32>()
        .iter()
        .map(|s| s.unwrap().to_string())
        .collect()
}

fn opt_f64(b: &RecordBatch, name: &str, row: usize) -> Option<f64> {
    let c = b.column_by_name(name).unwrap_or_else(|| panic!("{name}"));
    let a = c.as_primitive::<Float64Type>();
    (!a.is_null(row)).then(|| a.value(row))
}

fn opt_u32(b: &RecordBatch, name: &str, row: usize) -> Option<u32> {
    let c = b.column_by_name(name).unwrap_or_else(|| panic!("{name}"));
    let a = c.as_primitive::<UInt32Type>();
    (!a.is_null(row)).then(|| a.value(row))
}

fn bits(v: Option<f64>) -> Option<u64> {
    v.map(f64::to_bits)
}

#[test]
fn launch_tables_count_steps_carry_units_and_equal_a_direct_run() {
    let dir = tempfile::tempdir().unwrap();
    let file = write_sweep(dir.path(), "launches.toml", SWEEP);
    let out = dir.path().join("out");
    run(&file, &out, "2");
    let spec = SweepSpec::load(&file).unwrap();
    assert_eq!(spec.total, 3);

    let designs = concat(&read(&out.join("designs.parquet")));
    assert_eq!(designs.num_rows(), 3);
    let placement = strs(&designs, "placement");
    assert_eq!(placement, ["none", "p4_wheels", "p1_engine"]);
    for l in LAUNCHES {
        let st = strs(&designs, &format!("{l}_status"));
        assert!(
            st[..2].iter().all(|s| s == "ok" || s == "trace_miss"),
            "{l}: {st:?}"
        );
        assert_eq!(st[2], "motor_never_runs", "{l}");
        // Not applicable: null, never NaN.
        for m in ["motor_energy_j", "fuel_g", "cr_min", "time_to_100_kmh_s"] {
            assert_eq!(opt_f64(&designs, &format!("{l}_{m}"), 2), None, "{l}_{m}");
        }
        assert_eq!(opt_u32(&designs, &format!("{l}_steps"), 2), None);
        let schema = designs.schema();
        let f = schema.field_with_name(&format!("{l}_motor_energy_j")).unwrap();
        assert!(f.is_nullable());
        assert_eq!(f.metadata()["unit"], "J");
        assert_eq!(
            schema
                .field_with_name(&format!("{l}_time_to_100_kmh_s"))
                .unwrap()
                .metadata()["unit"],
            "s"
        );
    }

    // launches/: both chunk files exist (chunk 1 has only rejected launches: no rows),
    // schema and units as launch_columns(), rows = Σ steps.
    let mut batches = Vec::new();
    for c in 0..2 {
        let p = out.join(format!("launches/chunk={c:06}/part-0.parquet"));
        assert!(p.is_file(), "{}", p.display());
        let kv: std::collections::HashMap<String, String> = tcvt::output::read_key_value_metadata(&p)
            .unwrap()
            .into_iter()
            .collect();
        assert_eq!(kv["table"], "launches");
        let units: serde_json::Value = serde_json::from_str(&kv["units"]).unwrap();
        for col in launch_columns() {
            assert_eq!(units[col.name], col.unit, "{}", col.name);
        }
        assert!(kv["launches"].contains("dt 1 s"), "{}", kv["launches"]);
        batches.extend(read(&p));
    }
    let launches = concat(&batches);
    let schema = launches.schema();
    assert_eq!(schema.fields().len(), launch_columns().len());
    for (f, c) in schema.fields().iter().zip(launch_columns()) {
        assert_eq!(f.name(), c.name);
        assert_eq!(
            f.metadata().get("unit").map(String::as_str),
            Some(c.unit),
            "{}",
            c.name
        );
    }
    for (name, unit) in [
        ("speed", "m/s"),
        ("motor_power", "W"),
        ("fuel_mass", "g"),
        ("time", "s"),
    ] {
        assert_eq!(schema.field_with_name(name).unwrap().metadata()["unit"], unit);
    }
    let ids = strs(&launches, "design_id");
    let lname = strs(&launches, "launch");
    let d_ids = strs(&designs, "design_id");
    let mut total = 0usize;
    for (i, id) in d_ids.iter().enumerate() {
        for l in LAUNCHES {
            let steps = opt_u32(&designs, &format!("{l}_steps"), i).unwrap_or(0) as usize;
            let rows = (0..launches.num_rows())
                .filter(|r| &ids[*r] == id && lname[*r] == *l)
                .count();
            assert_eq!(rows, steps, "design {i} {l}");
            total += steps;
        }
    }
    assert!(total > 0);
    assert_eq!(launches.num_rows(), total);

    // Design 1 (p4_wheels): its summary and series equal a direct run of the same case.
    let vehicle = Vehicle::default();
    let g = spec.design(1);
    for l in LAUNCHES {
        let case = launch_case(&spec, &vehicle, &g, l).unwrap();
        let o = run_launches(&Solver::cpu(), &[case]).unwrap().remove(0);
        let s = &o.summary;
        let col = |m: &str| opt_f64(&designs, &format!("{l}_{m}"), 1);
        assert_eq!(opt_u32(&designs, &format!("{l}_steps"), 1), Some(s.steps as u32));
        assert_eq!(bits(col("motor_energy_j")), bits(Some(s.motor_energy_j)), "{l}");
        assert_eq!(bits(col("engine_energy_j")), bits(Some(s.engine_energy_j)), "{l}");
        assert_eq!(bits(col("fuel_g")), bits(Some(s.fuel_g)), "{l}");
        assert_eq!(bits(col("final_speed_kmh")), bits(Some(s.final_speed_kmh)), "{l}");
        assert_eq!(
            bits(col("motor_alone_until_kmh")),
            bits(s.motor_alone_until_kmh),
            "{l}"
        );
        assert_eq!(
            bits(col("motor_active_until_kmh")),
            bits(s.motor_active_until_kmh),
            "{l}"
        );
        assert_eq!(bits(col("cr_min")), bits(s.cr_min), "{l}");
        assert_eq!(bits(col("cr_max")), bits(s.cr_max), "{l}");
        assert_eq!(
            bits(col("cvt_efficiency_mean")),
            bits(s.cvt_efficiency_mean),
            "{l}"
        );
        assert_eq!(bits(col("time_to_100_kmh_s")), bits(s.time_to_100_kmh_s), "{l}");
        assert_eq!(
            opt_u32(&designs, &format!("{l}_gross_slip_steps"), 1),
            Some(s.gross_slip_steps as u32)
        );
        assert_eq!(strs(&designs, &format!("{l}_status"))[1], s.status.as_str());
        let rows: Vec<usize> = (0..launches.num_rows())
            .filter(|r| ids[*r] == d_ids[1] && lname[*r] == *l)
            .collect();
        assert_eq!(rows.len(), o.series.steps.len());
        for (r, st) in rows.iter().zip(&o.series.steps) {
            for (name, v) in [
                ("time", st.time),
                ("speed", st.speed),
                ("motor_torque", st.motor_torque),
                ("engine_power", st.engine_power),
                ("cr", st.cr),
                ("fuel_mass", st.fuel_mass),
            ] {
                assert_eq!(
                    opt_f64(&launches, name, *r).map(f64::to_bits),
                    Some(v.to_bits()),
                    "{l} {name}"
                );
            }
            assert_eq!(strs(&launches, "placement")[*r], "p4_wheels");
        }
    }
}

#[test]
fn killed_then_resumed_with_launches_equals_a_clean_run() {
    let dir = tempfile::tempdir().unwrap();
    let file = write_sweep(dir.path(), "launches.toml", SWEEP);
    let clean = dir.path().join("clean");
    run(&file, &clean, "1");

    let killed = dir.path().join("killed");
    let mut child = sweep_cmd(&file, &killed)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let deadline = Instant::now() + Duration::from_secs(300);
    while !killed.join("designs/chunk=000000/part-0.parquet").exists() && child.try_wait().unwrap().is_none()
    {
        assert!(Instant::now() < deadline, "the sweep never wrote chunk 0");
        std::thread::sleep(Duration::from_millis(2));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    // A chunk's designs file (its completion marker) implies its maps and launches files.
    for c in 0..3 {
        let chunk = format!("chunk={c:06}/part-0.parquet");
        if killed.join("designs").join(&chunk).exists() {
            assert!(killed.join("maps").join(&chunk).exists(), "{chunk}");
            assert!(killed.join("launches").join(&chunk).exists(), "{chunk}");
        }
    }
    cpu_sweep_ok(&file, &killed, &["--resume"]);
    assert!(tmp_files(&killed).is_empty(), "{:?}", tmp_files(&killed));
    assert_same_folder(&clean, &killed);
}
