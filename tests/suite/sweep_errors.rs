//! Bad sweep files fail before any work, naming the file, line, field and allowed values.

use crate::common;

use common::*;
use tcvt::design::Design;
use tcvt::sweep::SweepSpec;

/// Parse `text` as `bad.toml` and return the error message.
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
fn unknown_field_names_line_and_allowed_fields() {
    let m = err("name = \"x\"\n[axes]\n\"geometry.cavity_radiu\" = [0.04]\n");
    assert_has(
        &m,
        &[
            "bad.toml:3:",
            "geometry.cavity_radiu",
            "allowed",
            "geometry.cavity_radius",
            "cam.preload",
        ],
    );
    let m = err("[axes.geometry]\ncavity_radius = [0.04]\ntorus_radiuss = [0.06]\n");
    assert_has(
        &m,
        &["bad.toml:3:", "geometry.torus_radiuss", "geometry.torus_radius"],
    );
    let m = err("nmae = \"x\"\n");
    assert_has(&m, &["bad.toml:1:", "nmae", "allowed keys", "axes"]);
    let m = err("[grid]\ntheta = [0.0]\n");
    assert_has(&m, &["bad.toml:2:", "grid.theta", "theta_deg", "ratio"]);
    let m = err("[base]\ngeometry.cavity_radus = 0.04\n");
    assert_has(
        &m,
        &[
            "bad.toml:2:",
            "base.geometry.cavity_radus",
            "geometry.cavity_radius",
        ],
    );
}

#[test]
fn wrong_type_names_the_expected_forms() {
    let m = err("[axes]\n\"cam.preload\" = \"lots\"\n");
    assert_has(
        &m,
        &[
            "bad.toml:2:",
            "cam.preload",
            "wrong type",
            "linear",
            "[0, 1000000] N",
        ],
    );
    let m = err("[axes]\n\"cam.preload\" = [1.0, \"two\"]\n");
    assert_has(&m, &["bad.toml:2:", "cam.preload", "expected a number"]);
    let m = err("[axes]\n\"cam.preload\" = { linear = [0.0, 10.0], count = 2.5 }\n");
    assert_has(&m, &["bad.toml:2:", "count", "integer"]);
    let m = err("[axes]\nplacement = [\"p9_roof\"]\n");
    assert_has(
        &m,
        &[
            "bad.toml:2:",
            "placement",
            "\"p4_wheels\"",
            "\"p3_driveshaft\"",
            "\"none\"",
        ],
    );
    let m = err("[axes]\nlubricant = [\"table3\", \"olive_oil\"]\n");
    assert_has(
        &m,
        &["bad.toml:2:", "lubricant", "olive_oil", "\"mineral_oil_100c\""],
    );
    let m = err("[axes]\nrollers_per_cavity = [2.5]\n");
    assert_has(
        &m,
        &["bad.toml:2:", "rollers_per_cavity", "whole number", "[1, 4]"],
    );
}

#[test]
fn empty_ranges_are_refused() {
    let m = err("[axes]\n\"cam.lead\" = []\n");
    assert_has(&m, &["bad.toml:2:", "cam.lead", "empty", "[0.0001, 1] m"]);
    let m = err("[axes]\n\"cam.lead\" = { linear = [0.01, 0.02], count = 0 }\n");
    assert_has(&m, &["bad.toml:2:", "cam.lead", "empty range"]);
    let m = err("[axes]\n\"cam.lead\" = { linear = [0.02, 0.02], count = 3 }\n");
    assert_has(&m, &["bad.toml:2:", "cam.lead", "empty range"]);
    let m = err("[axes]\n\"cam.lead\" = { sample = [0.02, 0.02] }\n[sample]\ncount = 4\n");
    assert_has(&m, &["bad.toml:2:", "cam.lead", "empty range"]);
    let m = err("[axes]\nlubricant = []\n");
    assert_has(&m, &["bad.toml:2:", "lubricant", "empty", "\"table3\""]);
}

#[test]
fn bounds_outside_the_admissible_space_are_refused() {
    let m = err("[axes]\n\n\"geometry.half_cone_angle_deg\" = [60.0, 10.0]\n");
    assert_has(
        &m,
        &[
            "bad.toml:3:",
            "geometry.half_cone_angle_deg",
            "10",
            "[20, 85] deg",
        ],
    );
    let m = err("[axes]\n\"material.disk_poisson\" = { linear = [0.2, 0.5], count = 4 }\n");
    assert_has(&m, &["bad.toml:2:", "material.disk_poisson", "[0, 0.5)"]);
    let m = err("[axes]\n\"lubricant.eta0\" = { log = [-1.0, 1.0], count = 3 }\n");
    assert_has(&m, &["bad.toml:2:", "lubricant.eta0", "outside"]);
    let m = err("[axes]\n\"lubricant.eta_inf\" = [1e-3, 5e-3]\n");
    assert_has(&m, &["bad.toml", "lubricant.eta_inf", "η∞ < η0"]);
    let m = err("[grid]\ninput_torque = [-2e5]\n");
    assert_has(&m, &["bad.toml:2:", "grid.input_torque", "[-100000, 100000] N·m"]);
    let m = err("[vehicle]\nmotor = { power = -1.0 }\n");
    assert_has(&m, &["bad.toml:2:", "vehicle.motor.power", "[0, 1000000] W"]);
    let m = err("[vehicle]\ndt = 2.0\n");
    assert_has(&m, &["bad.toml:2:", "vehicle.dt", "outside", "s"]);
    let m = err("[vehicle]\nlaunches = [\"paper_25s\", \"paper_25s\"]\n");
    assert_has(&m, &["bad.toml:2:", "vehicle.launches", "twice"]);
    let m = err("[axes]\n\"lubricant.zeta\" = { sample = [0.05, 0.1] }\n[sample]\nmethod = \"sobol\"\ncount = 100000\n");
    assert_has(&m, &["bad.toml:5:", "sample.count", "65536", "lhs"]);
    let m = err("[axes]\n\"lubricant.zeta\" = { sample = [0.05, 0.1] }\n");
    assert_has(&m, &["bad.toml", "lubricant.zeta", "[sample]"]);
    let m = err("[axes\n");
    assert_has(&m, &["bad.toml:1:", "TOML syntax"]);
}

#[test]
fn a_million_fold_product_needs_limit_and_fails_before_any_work() {
    let dir = tempfile::tempdir().unwrap();
    let text = "[axes]\n\"geometry.cavity_radius\" = { linear = [0.03, 0.05], count = 1000 }\n\
                \"cam.preload\" = { linear = [0.0, 1000.0], count = 1001 }\n";
    let file = write_sweep(dir.path(), "huge.toml", text);
    let out = dir.path().join("out");
    let r = tcvt()
        .args([
            "sweep",
            file.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "--backend",
            "cpu",
        ])
        .output()
        .unwrap();
    assert!(!r.status.success());
    let msg = String::from_utf8_lossy(&r.stderr);
    assert_has(
        &msg,
        &[
            "huge.toml",
            "1001000 designs",
            "--limit",
            "geometry.cavity_radius (1000)",
            "axes",
        ],
    );
    assert!(!out.exists(), "nothing written before the check");

    // With --limit the same file is fine (dry run: no work).
    let r = tcvt()
        .args([
            "sweep",
            file.to_str().unwrap(),
            "--dry-run",
            "--limit",
            "10",
            "--backend",
            "cpu",
        ])
        .output()
        .unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    assert!(String::from_utf8_lossy(&r.stdout).contains("first 10 run (--limit)"));

    // A bad file through the binary: file, line and field on stderr, nothing written.
    let bad = write_sweep(dir.path(), "typo.toml", "[axes]\n\"cam.prelod\" = [1.0]\n");
    let r = tcvt()
        .args([
            "sweep",
            bad.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "--backend",
            "cpu",
        ])
        .output()
        .unwrap();
    assert!(!r.status.success());
    assert_has(
        &String::from_utf8_lossy(&r.stderr),
        &["typo.toml:2:", "cam.prelod", "cam.preload"],
    );
    assert!(!out.exists());
}

#[test]
fn shipped_sweeps_parse_and_the_geometry_study_has_ten_thousand_designs() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("sweeps");
    let mut names = Vec::new();
    for e in std::fs::read_dir(&dir).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "toml") {
            let s = SweepSpec::load(&p).unwrap_or_else(|e| panic!("{e}"));
            s.check_size(None).unwrap();
            names.push((p.file_stem().unwrap().to_string_lossy().to_string(), s.total));
        }
    }
    names.sort();
    let get = |n: &str| names.iter().find(|(k, _)| k == n).map(|(_, t)| *t);
    for n in [
        "paper",
        "geometry",
        "lubricants",
        "placement",
        "preload",
        "default",
    ] {
        assert!(get(n).is_some(), "sweeps/{n}.toml missing: {names:?}");
    }
    assert!(get("geometry").unwrap() >= 10_000);
    assert_eq!(get("paper"), Some(3));
    // The embedded default is the shipped file.
    assert_eq!(
        tcvt::sweep::DEFAULT_SWEEP,
        std::fs::read_to_string(dir.join("default.toml")).unwrap()
    );
}

// Defects a hostile user found in sweep files (issue 11: D8, D9 and the smaller items).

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
