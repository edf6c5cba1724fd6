//! Bad sweep files fail before any work, naming the file, line, field and allowed values.

mod common;

use common::*;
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
    let m = err("[grid]\ninput_torque = [-5.0]\n");
    assert_has(&m, &["bad.toml:2:", "grid.input_torque", "[0, 100000] N·m"]);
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
