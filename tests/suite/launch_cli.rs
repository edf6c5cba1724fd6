//! `tcvt accel` end to end: files, units in the Parquet metadata, the JSON summary's keys.

use std::process::Command;

#[test]
fn accel_writes_series_summary_and_figures() {
    let dir = tempfile::tempdir().unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_tcvt"))
        .args([
            "accel",
            "--placement",
            "p3_driveshaft",
            "--dt",
            "0.25",
            "--backend",
            "cpu",
            "--json",
            "-o",
        ])
        .arg(dir.path())
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("one JSON object");
    for k in [
        "motor_energy_j",
        "motor_active_until_kmh",
        "motor_alone_until_kmh",
        "motor_alone_until_rpm",
        "cr_min",
        "cr_max",
        "cvt_efficiency_mean",
        "engine_energy_j",
        "fuel_g",
        "time_to_100_kmh_s",
        "gross_slip_steps",
        "step_halving",
    ] {
        assert!(v.get(k).is_some(), "missing {k} in {v}");
    }
    assert_eq!(v["placement"], "p3_driveshaft");
    assert!(v["step_halving"]["max_relative_change"].as_f64().is_some());
    for f in [
        "timeseries.parquet",
        "summary.json",
        "fig5_engine_incidence.png",
        "fig5_engine_incidence.svg",
        "fig6_motor.png",
        "fig7_motor_share.svg",
        "fig_cvt_state.png",
    ] {
        let p = dir.path().join(f);
        assert!(p.metadata().map(|m| m.len() > 100).unwrap_or(false), "{f}");
    }
    use parquet::file::reader::{FileReader, SerializedFileReader};
    let r = SerializedFileReader::new(std::fs::File::open(dir.path().join("timeseries.parquet")).unwrap())
        .unwrap();
    let kv = r.metadata().file_metadata().key_value_metadata().unwrap().clone();
    let units = kv
        .iter()
        .find(|k| k.key == "units")
        .unwrap()
        .value
        .clone()
        .unwrap();
    for col in [
        "\"omega_6\":\"rad/s\"",
        "\"torque_8\":\"N·m\"",
        "\"motor_power\":\"W\"",
        "\"fuel_rate\":\"g/s\"",
    ] {
        assert!(units.contains(col), "{col} in {units}");
    }
}

#[test]
fn accel_rejects_unknown_placement_and_profile() {
    for (flag, val, want) in [
        ("--placement", "p7_trunk", "p4_wheels"),
        ("--profile", "fast", "full-load"),
    ] {
        let out = Command::new(env!("CARGO_BIN_EXE_tcvt"))
            .args([
                "accel",
                flag,
                val,
                "--backend",
                "cpu",
                "--no-halving",
                "--no-plots",
                "-o",
            ])
            .arg(std::env::temp_dir().join("tcvt_accel_reject"))
            .output()
            .unwrap();
        assert!(!out.status.success());
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(val) && err.contains(want), "{err}");
    }
}
