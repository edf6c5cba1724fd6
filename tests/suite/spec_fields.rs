//! One field registry for design files, vehicle files and sweep axes; one loader for design
//! and vehicle files (FILE:LINE:COLUMN, field, value, allowed range); `[vehicle] file` in
//! sweeps.

use std::path::Path;
use tcvt::design::{self, Design};
use tcvt::fields::ConfigErrorKind;
use tcvt::sweep::spec::POWERTRAIN;
use tcvt::sweep::SweepSpec;
use tcvt::vehicle::{self, Vehicle, DEFAULT_VEHICLE_TOML};

fn assert_has(msg: &str, parts: &[&str]) {
    for p in parts {
        assert!(msg.contains(p), "missing {p:?} in: {msg}");
    }
}

#[test]
fn every_registered_field_is_unique_justified_settable_and_admits_its_default() {
    let d = Design::default();
    let mut paths: Vec<&str> = design::RANGES.iter().map(|f| f.field).collect();
    for f in design::RANGES {
        assert!(!f.why.trim().is_empty(), "{}: no justification", f.field);
        assert!(!f.unit.is_empty(), "{}: no unit", f.field);
        assert!(
            f.contains((f.get)(&d)),
            "{}: Table 3's value is outside {}",
            f.field,
            f.describe()
        );
        let mut e = d;
        (f.set)(&mut e, 3.0);
        assert_eq!((f.get)(&e), 3.0, "{}", f.field);
        assert_eq!(e.field(f.field), Some(3.0), "{}", f.field);
    }
    let v = Vehicle::default();
    for f in vehicle::RANGES {
        assert!(!f.why.trim().is_empty(), "{}: no justification", f.field);
        assert!(
            f.contains((f.get)(&v)),
            "{}: the default is outside {}",
            f.field,
            f.describe()
        );
        let mut w = v.clone();
        (f.set)(&mut w, 3.0);
        assert_eq!(w.field(f.field), Some(3.0), "{}", f.field);
        paths.push(f.field);
    }
    let n = paths.len();
    paths.sort();
    paths.dedup();
    assert_eq!(paths.len(), n, "a path is registered twice");
}

#[test]
fn sweep_motor_axes_are_the_vehicle_files_motor_fields() {
    let vehicle_motor: Vec<_> = vehicle::RANGES
        .iter()
        .filter(|f| f.field.starts_with("motor."))
        .map(|f| f.info)
        .collect();
    let carried: Vec<_> = POWERTRAIN.iter().map(|f| f.info).collect();
    assert_eq!(
        vehicle_motor, carried,
        "every motor field has one definition and a per-design carrier"
    );
    // One speed cap for both files.
    let cap = tcvt::vehicle::motor::MAX_SPEED_RPM.bounds.hi;
    let text = format!("[axes]\n\"motor.max_speed_rpm\" = [{}]\n", cap + 1.0);
    let e = SweepSpec::parse(&text, "s.toml", None).unwrap_err().to_string();
    assert_has(&e, &["s.toml:2:", "motor.max_speed_rpm", "[1, 50000] rpm"]);
    let v = DEFAULT_VEHICLE_TOML.replace(
        "max_speed_rpm = 900.0 ",
        &format!("max_speed_rpm = {} ", cap + 1.0),
    );
    let e = Vehicle::from_toml_str(&v, Path::new("v.toml"))
        .unwrap_err()
        .to_string();
    assert_has(&e, &["v.toml:", "motor.max_speed_rpm", "[1, 50000] rpm"]);
    SweepSpec::parse(
        &format!("[axes]\n\"motor.max_speed_rpm\" = [{cap}]\n"),
        "s.toml",
        None,
    )
    .unwrap();
}

#[test]
fn design_file_errors_name_file_line_column_field_value_and_range() {
    let text = Design::default()
        .to_toml_string()
        .replace("disk_poisson = 0.3", "disk_poisson = 0.6");
    let line = text.lines().position(|l| l.contains("disk_poisson")).unwrap() + 1;
    let e = Design::from_toml_str(&text, Path::new("bad.toml")).unwrap_err();
    assert!(matches!(e.kind(), ConfigErrorKind::OutOfRange { .. }), "{e}");
    assert_has(
        &e.to_string(),
        &[
            &format!("bad.toml:{line}:16: "),
            "field `material.disk_poisson` = 0.6",
            "allowed range [0, 0.5) -",
        ],
    );
    // A wrong type and a TOML syntax error, at their line.
    let text = Design::default()
        .to_toml_string()
        .replace("cavities = 2", "cavities = \"two\"");
    let line = text.lines().position(|l| l.starts_with("cavities")).unwrap() + 1;
    let e = Design::from_toml_str(&text, Path::new("t.toml"))
        .unwrap_err()
        .to_string();
    assert_has(&e, &[&format!("t.toml:{line}:"), "u32"]);
    let e = Design::from_toml_str("[geometry\n", Path::new("s.toml"))
        .unwrap_err()
        .to_string();
    assert_has(&e, &["s.toml:1:"]);
    // A cross-field rule points at the field.
    let mut d = Design::default();
    d.lubricant.eta_inf = 0.005;
    let text = d.to_toml_string();
    let e = Design::from_toml_str(&text, Path::new("x.toml"))
        .unwrap_err()
        .to_string();
    assert_has(&e, &["x.toml:", "lubricant.eta_inf", "eta0 = 0.00325"]);
}

#[test]
fn a_needle_roller_crown_is_refused_everywhere() {
    // 1e-9 m was accepted and gave p0 = 3e14 Pa "ok"; r_a ≥ 1 mm now (justified in the registry).
    let mut d = Design::default();
    d.geometry.roller_profile_radius = 1e-9;
    let text = d.to_toml_string();
    let e = Design::from_toml_str(&text, Path::new("d.toml"))
        .unwrap_err()
        .to_string();
    assert_has(
        &e,
        &[
            "d.toml:",
            "geometry.roller_profile_radius",
            "1e-9",
            "[0.001, 1] m",
        ],
    );
    let e = SweepSpec::parse(
        "[axes]\n\"geometry.roller_profile_radius\" = [1e-9]\n",
        "s.toml",
        None,
    )
    .unwrap_err()
    .to_string();
    assert_has(
        &e,
        &["s.toml:2:", "geometry.roller_profile_radius", "[0.001, 1] m"],
    );
    assert!(d.validate("built-in").is_err());
}

#[test]
fn vehicle_files_use_the_sweep_motor_names_and_old_names_get_a_hint() {
    let v = Vehicle::default();
    assert_eq!(
        (v.motor.power, v.motor.max_speed_rpm, v.motor.lambda),
        (14400.0, 900.0, 4.0)
    );
    let old = DEFAULT_VEHICLE_TOML.replace("power = 14400.0", "max_power = 14400.0");
    let line = old.lines().position(|l| l.starts_with("max_power")).unwrap() + 1;
    let e = Vehicle::from_toml_str(&old, Path::new("old.toml"))
        .unwrap_err()
        .to_string();
    assert_has(
        &e,
        &[
            &format!("old.toml:{line}:"),
            "motor.max_power",
            "renamed",
            "motor.power",
        ],
    );
    let e = SweepSpec::parse("[vehicle]\nmotor = { speed_ratio = 4.0 }\n", "s.toml", None)
        .unwrap_err()
        .to_string();
    assert_has(
        &e,
        &["s.toml:2:", "vehicle.motor.speed_ratio", "renamed `motor.lambda`"],
    );
}

#[test]
fn a_sweep_names_its_vehicle_file_relative_to_itself() {
    let dir = tempfile::tempdir().unwrap();
    let sub = dir.path().join("cars");
    std::fs::create_dir(&sub).unwrap();
    let vtext = DEFAULT_VEHICLE_TOML
        .replace("mass = 1130.0", "mass = 1500.0")
        .replace("power = 14400.0", "power = 20000.0");
    std::fs::write(sub.join("heavy.toml"), &vtext).unwrap();
    let sweep = dir.path().join("s.toml");
    std::fs::write(
        &sweep,
        "[vehicle]\nfile = \"cars/heavy.toml\"\nlaunches = [\"paper_25s\"]\n[axes]\nplacement = [\"none\", \"p4_wheels\"]\n",
    )
    .unwrap();
    let s = SweepSpec::load(&sweep).unwrap();
    assert_eq!(s.vehicle.body.mass, 1500.0);
    assert_eq!(
        s.base_powertrain.motor_power, 20000.0,
        "the base motor is the file's"
    );
    assert_eq!(s.inputs.len(), 1);
    assert_eq!(
        (s.inputs[0].key, s.inputs[0].text.as_str()),
        ("vehicle.file", vtext.as_str())
    );
    let case = tcvt::sweep::runner::launch_case(&s, &s.vehicle, &s.design(1), "paper_25s").unwrap();
    assert_eq!(case.vehicle.body.mass, 1500.0);
    assert_eq!(case.vehicle.motor.power, 20000.0);

    // Overrides of the file's fields, in its own names.
    std::fs::write(
        &sweep,
        "[vehicle]\nfile = \"cars/heavy.toml\"\nbody.mass = 1200.0\nmotor = { power = 10000.0, max_speed_rpm = 1200.0 }\n",
    )
    .unwrap();
    let s = SweepSpec::load(&sweep).unwrap();
    assert_eq!(s.vehicle.body.mass, 1200.0);
    assert_eq!(s.vehicle.motor.power, 10000.0);
    assert_eq!(s.base_powertrain.motor_power, 10000.0);
    assert_eq!(
        s.base_powertrain.motor_max_speed,
        tcvt::units::rpm_to_rad_s(1200.0)
    );

    // Without a file: the default vehicle, no input files.
    let s = SweepSpec::parse("[vehicle]\nlaunches = [\"paper_25s\"]\n", "d.toml", None).unwrap();
    assert_eq!(s.vehicle, Vehicle::default());
    assert!(s.inputs.is_empty());
}

#[test]
fn a_bad_vehicle_file_names_both_files() {
    let dir = tempfile::tempdir().unwrap();
    let vtext = DEFAULT_VEHICLE_TOML.replace("mass = 1130.0", "mass = -3.0");
    let line = vtext.lines().position(|l| l.starts_with("mass")).unwrap() + 1;
    std::fs::write(dir.path().join("v.toml"), &vtext).unwrap();
    let sweep = dir.path().join("s.toml");
    std::fs::write(&sweep, "name = \"x\"\n[vehicle]\nfile = \"v.toml\"\n").unwrap();
    let e = SweepSpec::load(&sweep).unwrap_err().to_string();
    assert_has(
        &e,
        &[
            "s.toml:3:8: field `vehicle.file`",
            &format!("v.toml:{line}:"),
            "body.mass",
            "-3",
            "[50, 60000] kg",
        ],
    );
    std::fs::write(&sweep, "[vehicle]\nfile = \"missing.toml\"\n").unwrap();
    let e = SweepSpec::load(&sweep).unwrap_err().to_string();
    assert_has(&e, &["s.toml:2:", "vehicle.file", "missing.toml", "cannot read"]);
    std::fs::write(&sweep, "[vehicle]\nbody.mass = 1.0\n").unwrap();
    let e = SweepSpec::load(&sweep).unwrap_err().to_string();
    assert_has(&e, &["s.toml:2:", "vehicle.body.mass", "[50, 60000] kg"]);
    std::fs::write(&sweep, "[vehicle]\nbody.mas = 1.0\n").unwrap();
    let e = SweepSpec::load(&sweep).unwrap_err().to_string();
    assert_has(&e, &["s.toml:2:", "vehicle.body.mas", "file, placement"]);
}
