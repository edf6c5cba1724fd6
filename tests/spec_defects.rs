//! Sweep-file defects found by a hostile user (issue 11: D8, D9 and the smaller items):
//! each is refused with a message naming the file, line, field and the reason, or accepted
//! where it was wrongly refused.

mod common;

use common::*;
use tcvt::design::Design;
use tcvt::sweep::SweepSpec;

fn err(text: &str) -> String {
    SweepSpec::parse(text, "bad.toml", None)
        .map(|_| ())
        .unwrap_err()
        .to_string()
}

fn assert_has(msg: &str, parts: &[&str]) {
    for p in parts {
        assert!(msg.contains(p), "missing {p:?} in: {msg}");
    }
}

#[test]
fn d8_an_axis_in_two_spellings_is_refused_naming_both() {
    let m = err("[axes]\n\"geometry.cavity_radius\" = [0.04]\n[axes.geometry]\ncavity_radius = [0.05]\n");
    assert_has(
        &m,
        &[
            "geometry.cavity_radius",
            "given twice",
            "\"geometry.cavity_radius\" in [axes] at bad.toml:2:1",
            "cavity_radius in [axes.geometry] at bad.toml:4:1",
        ],
    );
    // The same in [base] and [vehicle]: one value would silently win.
    let m = err("[base]\n\"cam.lead\" = 0.02\ncam.lead = 0.03\n");
    assert_has(
        &m,
        &["base.cam.lead", "given twice", "bad.toml:2:1", "bad.toml:3:5"],
    );
    let m = err("[vehicle]\n\"motor.power\" = 1.0\nmotor = { power = 2.0 }\n");
    assert_has(
        &m,
        &[
            "vehicle.motor.power",
            "given twice",
            "bad.toml:2:1",
            "bad.toml:3:",
        ],
    );
}

#[test]
fn d9_repeated_axis_values_are_refused_naming_the_axis_and_value() {
    let m = err("[axes]\n\"geometry.cavity_radius\" = [0.04, 0.040]\n");
    assert_has(
        &m,
        &[
            "bad.toml:2:",
            "geometry.cavity_radius",
            "value 0.04 is listed twice",
            "design_id",
        ],
    );
    let m = err("[axes]\nplacement = [\"none\", \"p4_wheels\", \"none\"]\n");
    assert_has(
        &m,
        &[
            "bad.toml:2:",
            "placement",
            "\"none\" is listed twice",
            "values 1 and 3",
        ],
    );
    let m = err("[axes]\nlubricant = [\"table3\", \"table3\"]\n");
    assert_has(&m, &["lubricant", "\"table3\" is listed twice"]);
    // A range whose steps fall below the float resolution.
    let m = err("[axes]\n\"cam.lead\" = { linear = [0.02, 0.020000000000000004], count = 5 }\n");
    assert_has(&m, &["bad.toml:2:", "cam.lead", "repeats values"]);
    // Presets that differ only in fields the axes set.
    let m = err(
        "[axes]\nlubricant = [\"table3\", \"thin_fluid_120c\"]\n\"lubricant.eta0\" = [0.004]\n\
         \"lubricant.tau_l0\" = [2e7]\n\"lubricant.zeta\" = [0.08]\n",
    );
    assert_has(
        &m,
        &[
            "bad.toml:",
            "lubricant",
            "\"table3\" and \"thin_fluid_120c\"",
            "differ only",
        ],
    );
    // Whole-number fields alone under a sampler repeat their rounded draws.
    let m = err("[axes]\nrollers_per_cavity = { sample = [1, 4] }\n[sample]\ncount = 8\n");
    assert_has(&m, &["rollers_per_cavity", "whole-number", "design_id"]);
    // The grid is not an axis: its values index points, not designs.
    SweepSpec::parse("[grid]\ninput_torque = [10.0, 10.0]\n", "ok.toml", None).unwrap();
}

#[test]
fn d9_design_ids_are_unique_in_the_shipped_sweeps() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("sweeps");
    for name in ["default", "paper", "lubricants", "placement", "preload"] {
        let s = SweepSpec::load(&dir.join(format!("{name}.toml"))).unwrap();
        let mut ids: Vec<u64> = (0..s.total).map(|i| s.design(i).design_id).collect();
        ids.sort();
        ids.dedup();
        assert_eq!(ids.len() as u64, s.total, "{name}: repeated design_id");
    }
}

#[test]
fn huge_numbers_print_readably() {
    let m = err("[axes]\n\"cam.preload\" = [1e308]\n");
    assert_has(
        &m,
        &[
            "bad.toml:2:",
            "cam.preload",
            "value 1e308 is outside",
            "[0, 1000000] N",
        ],
    );
    assert!(!m.contains("000000000000"), "{m}");
    let m = err("[axes]\n\"material.disk_youngs_modulus\" = [1e20]\n");
    assert_has(&m, &["1e20", "[1e9, 1e12] Pa"]);
}

#[test]
fn invalid_utf8_names_line_column_and_byte_offset() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("latin1.toml");
    std::fs::write(&p, b"name = \"x\"\n# caf\xe9\n").unwrap();
    let m = SweepSpec::load(&p).unwrap_err().to_string();
    assert_has(&m, &["latin1.toml:2:6", "not UTF-8", "byte offset 16"]);
    let d = dir.path().join("d.toml");
    std::fs::write(&d, b"[geometry]\ncavity_radius = 0.04 # \xff\n").unwrap();
    let m = Design::load(&d).unwrap_err().to_string();
    assert_has(&m, &["d.toml:2:24", "byte offset 34"]);
    // A base file that is not UTF-8, through the sweep.
    let s = write_sweep(dir.path(), "s.toml", "base_file = \"d.toml\"\n");
    let m = SweepSpec::load(&s).unwrap_err().to_string();
    assert_has(&m, &["s.toml:1:13", "base_file", "d.toml:2:24"]);
}

#[test]
fn long_keys_and_values_are_clipped_in_messages() {
    let key = "k".repeat(1 << 20);
    for text in [
        format!("\n{key} = 1\n"),
        format!("[axes]\n\"{key}\" = [1.0]\n"),
        format!("[axes]\nplacement = [\"{key}\"]\n"),
        format!("[grid]\n{key} = [1.0]\n"),
        format!("[vehicle]\n{key} = 1.0\n"),
    ] {
        let m = err(&text);
        assert!(m.len() < 2500, "{} bytes echoed: {}", m.len(), &m[..200]);
        assert_has(&m, &["bad.toml:2:", "kkkk…"]);
    }
    let m = err(&format!("[vehicle]\n{key} = 1.0\n"));
    assert_has(&m, &["(1048584 bytes)"]);
    let text = Design::default()
        .to_toml_string()
        .replace("cavities = 2", &format!("cavities = 2\n{key} = 3"));
    let m = Design::from_toml_str(&text, std::path::Path::new("d.toml"))
        .unwrap_err()
        .to_string();
    assert!(m.len() < 2500, "{} bytes echoed", m.len());
    assert_has(&m, &["d.toml:", "unknown field", "kkkk…"]);
}

#[test]
fn the_largest_u64_seed_is_accepted() {
    let text = "[axes]\n\"lubricant.zeta\" = { sample = [0.05, 0.1] }\n[sample]\ncount = 4\nseed = 18446744073709551615\n";
    let s = SweepSpec::parse(text, "s.toml", None).unwrap();
    assert_eq!(s.sample.unwrap().seed, u64::MAX);
    let z: Vec<f64> = (0..4).map(|i| s.design(i).design.lubricant.zeta).collect();
    assert!(z.iter().all(|v| (0.05..=0.1).contains(v)), "{z:?}");
    let m = err("[axes]\n\"lubricant.zeta\" = { sample = [0.05, 0.1] }\n[sample]\ncount = 4\nseed = -1\n");
    assert_has(&m, &["bad.toml:5:", "sample.seed", "18446744073709551615"]);
    let m = err("[axes]\n\"lubricant.zeta\" = { sample = [0.05, 0.1] }\n[sample]\ncount = 0\n");
    assert_has(&m, &["bad.toml:4:", "sample.count", "[1, "]);
}

#[test]
fn limit_zero_is_refused_before_any_work() {
    let s = tcvt::sweep::default_spec().unwrap();
    let m = s.check_size(Some(0)).unwrap_err().to_string();
    assert_has(&m, &["--limit 0", "N ≥ 1"]);
    s.check_size(Some(1)).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let r = tcvt()
        .args([
            "sweep",
            "-o",
            out.to_str().unwrap(),
            "--backend",
            "cpu",
            "--limit",
            "0",
        ])
        .output()
        .unwrap();
    assert!(!r.status.success());
    assert_has(&String::from_utf8_lossy(&r.stderr), &["--limit 0", "N ≥ 1"]);
    assert!(!out.exists(), "nothing written");
}
