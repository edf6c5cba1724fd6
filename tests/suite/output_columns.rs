//! Every Parquet column holds what its name says: a hand-built row with a different value
//! in every field is written through each table (time series, launches, maps, designs) and
//! read back, and each column is checked against the record field of the same name, taken
//! from the record's serde form (an oracle independent of the tables' column lists). Two
//! swapped or mis-typed columns fail here. Units are checked for one spelling: the same
//! column name has the same type and unit in every table, torques are N·m, powers W.

use arrow::array::{Array, AsArray, RecordBatch};
use arrow::datatypes::{DataType, Float64Type, UInt32Type, UInt64Type};
use serde_json::{json, Map, Value};
use std::collections::BTreeMap;
use tcvt::output::{read_batches, ColumnSpec, Kind, Rows, Table, TableWriter};
use tcvt::physics::{CavityResult, ContactResult, Losses, Status};
use tcvt::sweep::tables::{
    design_columns, field_column, launch_columns, map_columns, push_design_row, push_launch_row,
    push_map_row, vehicle_maps_columns, LaunchCell, Summary, VehicleMapRow,
};
use tcvt::sweep::{default_spec, id_hex, Generated, Placement, PointSpec};
use tcvt::vehicle::cavity_map::{cavity_map_columns, Line, Node, NodeRow};
use tcvt::vehicle::launch::summary::{CycleResults, Range, Regeneration};
use tcvt::vehicle::launch::{CavityModel, LaunchStatus, Phase, StepRecord, StepStatus, TimeSeries};
use tcvt::vehicle::series::{series_columns, write_series};
use tcvt::vehicle::LaunchSummary;

/// A source of distinct values: 1000.125, 1001.125, ... (never equal to another field, nor
/// to a field converted to km/h, degrees or rpm).
struct Distinct(f64);
impl Distinct {
    fn next(&mut self) -> f64 {
        self.0 += 1.0;
        1000.125 + self.0
    }
    fn count(&mut self) -> usize {
        self.next() as usize
    }
}

/// A time step with every number different.
fn step(d: &mut Distinct) -> StepRecord {
    StepRecord {
        time: d.next(),
        speed: d.next(),
        trace_speed: d.next(),
        accel: d.next(),
        road_load: d.next(),
        omega: std::array::from_fn(|_| d.next()),
        torque: std::array::from_fn(|_| d.next()),
        theta: d.next(),
        ratio: d.next(),
        ratio_ideal: d.next(),
        cr: d.next(),
        cvt_efficiency: d.next(),
        cavity_torque: d.next(),
        clutch_slip: d.next(),
        engine_speed: d.next(),
        engine_torque: d.next(),
        engine_power: d.next(),
        engine_full_load_torque: d.next(),
        motor_speed: d.next(),
        motor_torque: d.next(),
        motor_power: d.next(),
        motor_available_torque: d.next(),
        motor_needed_torque: d.next(),
        fuel_rate: d.next(),
        brake_torque: d.next(),
        wheel_power: d.next(),
        wheel_torque_deficit: d.next(),
        loss_input_reduction: d.next(),
        loss_cvt: d.next(),
        loss_output_reduction: d.next(),
        loss_clutch: d.next(),
        loss_driveshaft: d.next(),
        loss_differential: d.next(),
        loss_brake: d.next(),
        inertia_power_engine: d.next(),
        inertia_power_driveshaft: d.next(),
        engine_energy: d.next(),
        motor_energy: d.next(),
        wheel_energy: d.next(),
        fuel_mass: d.next(),
        phase: Phase::Overrun,
        engine_on: false,
        battery_power: d.next(),
        loss_battery: d.next(),
        regen_power: d.next(),
        soc: d.next(),
        battery_energy: d.next(),
        cavity_status: Status::GrossSlip,
        step_status: StepStatus::UnmetDemand,
        iterations: d.count() as u32,
        motor_alone: true,
    }
}

fn contact(d: &mut Distinct) -> ContactResult {
    ContactResult {
        normal_load: d.next(),
        a: d.next(),
        b: d.next(),
        p0: d.next(),
        film_thickness: d.next(),
        spin_pole_r: d.next(),
        v_slip: d.next(),
        v_side: d.next(),
        omega_spin: d.next(),
        fx: d.next(),
        fy: d.next(),
        mz: d.next(),
        height: d.next(),
        phi: d.next(),
    }
}

fn cavity(d: &mut Distinct) -> CavityResult {
    CavityResult {
        status: Status::NoLoad,
        ratio: d.next(),
        ratio_ideal: d.next(),
        efficiency: d.next(),
        cr: d.next(),
        slip_in: d.next(),
        slip_out: d.next(),
        roller_speed: d.next(),
        output_speed: d.next(),
        input_torque: d.next(),
        output_torque: d.next(),
        input_power: d.next(),
        output_power: d.next(),
        losses: Losses {
            slip: d.next(),
            side_slip: d.next(),
            spin: d.next(),
            bearing: d.next(),
        },
        input: contact(d),
        output: contact(d),
        evaluations: d.count() as u32,
        coarse_evaluations: d.count() as u32,
        warnings: d.count() as u32,
    }
}

/// A design of the default sweep with every design field and motor parameter changed.
fn design(d: &mut Distinct) -> Generated {
    let mut g = default_spec().unwrap().design(3);
    for r in tcvt::design::RANGES {
        let v = if matches!(r.field, "rollers_per_cavity" | "cavities") {
            d.count() as f64
        } else {
            d.next()
        };
        assert!(g.design.set_field(r.field, v), "{}", r.field);
    }
    g.powertrain.motor_power = d.next();
    g.powertrain.motor_max_speed = d.next();
    g.powertrain.motor_lambda = d.next();
    g.powertrain.placement = Placement::P4Wheels;
    g.index = d.count() as u64;
    g.design_id = 0x0123_4567_89ab_cdef;
    g.cavity_id = 0xfedc_ba98_7654_3210;
    g
}

fn launch_summary(d: &mut Distinct) -> LaunchSummary {
    LaunchSummary {
        placement: Placement::P4Wheels,
        profile: "paper",
        cavity_model: CavityModel::Map,
        dt_s: d.next(),
        steps: d.count(),
        duration_s: d.next(),
        final_speed_kmh: d.next(),
        motor_energy_j: d.next(),
        motor_active_until_kmh: Some(d.next()),
        motor_alone_until_kmh: Some(d.next()),
        motor_alone_until_rpm: Some(d.next()),
        cr_min: Some(d.next()),
        cr_max: Some(d.next()),
        cr_motor_alone: None,
        cr_after_motor_alone: None,
        cvt_efficiency_mean: Some(d.next()),
        engine_energy_j: d.next(),
        fuel_g: d.next(),
        time_to_100_kmh_s: Some(d.next()),
        wheel_energy_j: d.next(),
        loss_energy_j: d.next(),
        inertia_energy_j: d.next(),
        energy_residual_j: d.next(),
        gross_slip_steps: d.count(),
        cavity_not_ok_steps: d.count(),
        engine_overload_steps: d.count(),
        engine_overspeed_steps: d.count(),
        unmet_demand_steps: d.count(),
        not_converged_steps: d.count(),
        feasible: false,
        trace_miss_speed_kmh: d.next(),
        trace_miss_distance_fraction: d.next(),
        steps_behind: d.count(),
        limited_runs: Vec::new(),
        status: LaunchStatus::TraceMiss,
        max_engine_power_w: d.next(),
        cavity_solves: d.count() as u64,
        map_solves: d.count() as u64,
        cycle: CycleResults {
            distance_km: d.next(),
            fuel_l_per_100km: Some(d.next()),
            co2_g_per_km: Some(d.next()),
            delta_soc: d.next(),
            soc_initial: d.next(),
            soc_final: d.next(),
            soc_range: Range {
                min: d.next(),
                max: d.next(),
            },
            battery_energy_out_j: d.next(),
            battery_energy_in_j: d.next(),
            battery_loss_j: d.next(),
            regen_energy_j: d.next(),
            brake_energy_j: d.next(),
            regeneration: Regeneration::Motor,
            standstill_time_s: d.next(),
            overrun_time_s: d.next(),
            regen_time_s: d.next(),
            engine_off_time_s: d.next(),
            gross_slip_time_s: d.next(),
            idle_fuel_g: d.next(),
        },
    }
}

/// The one row of a written table as column → JSON value (null for an Arrow null).
fn row_values(batches: &[RecordBatch]) -> BTreeMap<String, Value> {
    assert_eq!(batches.iter().map(RecordBatch::num_rows).sum::<usize>(), 1);
    let b = &batches[0];
    let schema = b.schema();
    let mut out = BTreeMap::new();
    for (f, col) in schema.fields().iter().zip(b.columns()) {
        let v = if col.is_null(0) {
            Value::Null
        } else {
            match f.data_type() {
                DataType::Float64 => json!(col.as_primitive::<Float64Type>().value(0)),
                DataType::UInt32 => json!(col.as_primitive::<UInt32Type>().value(0)),
                DataType::UInt64 => json!(col.as_primitive::<UInt64Type>().value(0)),
                DataType::Boolean => json!(col.as_boolean().value(0)),
                DataType::Utf8 => json!(col.as_string::<i32>().value(0)),
                t => panic!("{}: unexpected type {t}", f.name()),
            }
        };
        assert!(out.insert(f.name().clone(), v).is_none(), "{} twice", f.name());
    }
    out
}

/// Write one row through `table` and read it back.
fn write_one<T: Rows>(table: &Table<T>, push: impl FnOnce(&mut TableWriter<T>)) -> BTreeMap<String, Value> {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("t.parquet");
    let mut w = TableWriter::create(&path, table, &[]).unwrap();
    push(&mut w);
    assert_eq!(w.finish().unwrap(), 1);
    row_values(&read_batches(&path).unwrap())
}

fn object(v: impl serde::Serialize) -> Map<String, Value> {
    match serde_json::to_value(v).unwrap() {
        Value::Object(m) => m,
        v => panic!("not a struct: {v}"),
    }
}

/// Every column has exactly its expected value, and every expectation is a column.
fn assert_row(table: &str, got: &BTreeMap<String, Value>, want: &BTreeMap<String, Value>) {
    for (name, v) in got {
        let w = want
            .get(name)
            .unwrap_or_else(|| panic!("{table}: column `{name}` has no expected value"));
        assert_eq!(v, w, "{table}: column `{name}`");
    }
    for name in want.keys() {
        assert!(got.contains_key(name), "{table}: no column `{name}`");
    }
    // The test data tells every column apart: no two numeric columns hold the same value.
    let mut seen: BTreeMap<String, &str> = BTreeMap::new();
    for (name, v) in got.iter().filter(|(_, v)| v.is_number()) {
        if let Some(other) = seen.insert(v.to_string(), name) {
            panic!(
                "{table}: `{other}` and `{name}` hold the same value {v}: the test cannot tell them apart"
            );
        }
    }
}

/// What each time-series column must hold: the `StepRecord` field of its name (arrays as
/// `omega_2..9`, `torque_2..9`, Table 1's shaft numbers) and the named conversions.
fn expected_step(r: &StepRecord) -> BTreeMap<String, Value> {
    let mut want = BTreeMap::new();
    for (k, v) in object(r) {
        match v {
            Value::Array(a) => {
                for (i, x) in a.into_iter().enumerate() {
                    want.insert(format!("{k}_{}", i + 2), x);
                }
            }
            v => {
                want.insert(k, v);
            }
        }
    }
    want.insert("speed_kmh".into(), json!(r.speed * 3.6));
    want.insert("speed_deficit".into(), json!(r.speed_deficit()));
    want.insert("theta_deg".into(), json!(r.theta.to_degrees()));
    want.insert(
        "engine_speed_rpm".into(),
        json!(r.engine_speed * 30.0 / std::f64::consts::PI),
    );
    want
}

#[test]
fn series_columns_hold_their_step_field() {
    let r = step(&mut Distinct(0.0));
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("timeseries.parquet");
    let ts = TimeSeries { steps: vec![r] };
    assert_eq!(write_series(&path, &ts, &[]).unwrap(), 1);
    let got = row_values(&read_batches(&path).unwrap());
    assert_row("timeseries", &got, &expected_step(&r));
}

#[test]
fn launch_columns_hold_their_keys_and_step_fields() {
    let mut d = Distinct(0.0);
    let g = design(&mut d);
    let r = step(&mut d);
    let got = write_one(launch_columns(), |w| push_launch_row(w, &g, "paper_25s", &r));
    let mut want = expected_step(&r);
    want.insert("design_id".into(), json!(id_hex(g.design_id)));
    want.insert("design_index".into(), json!(g.index));
    want.insert("placement".into(), json!("p4_wheels"));
    want.insert("launch".into(), json!("paper_25s"));
    assert_row("launches", &got, &want);
}

#[test]
fn vehicle_maps_columns_hold_their_line_and_node_field() {
    let mut d = Distinct(0.0);
    let line = Line {
        theta: d.next() / 2000.0,
        ratio_ideal: d.next(),
        input_speed: d.next(),
        boundary_torque: d.next(),
        below: Status::GrossSlip,
        never: None,
        hertz_limit: Some((d.next(), Status::HertzPressure)),
    };
    let node = Node {
        input_torque: d.next(),
        status: Status::Ok,
        cr: d.next(),
        efficiency: d.next(),
        ratio: d.next(),
        output_torque: d.next(),
    };
    let (ratio_node, speed_node, load_node) = (d.count() as u32, d.count() as u32, d.count() as u32);
    let row = VehicleMapRow {
        cavity_id: 0xfedc_ba98_7654_3210,
        torque_max: d.next(),
        node: NodeRow {
            ratio_node,
            speed_node,
            load_node,
            line: &line,
            node: &node,
        },
    };
    let got = write_one(vehicle_maps_columns(), |w| w.push(&row));
    let want: BTreeMap<String, Value> = [
        ("cavity_id", json!(id_hex(row.cavity_id))),
        ("map_torque_max", json!(row.torque_max)),
        ("ratio_node", json!(ratio_node)),
        ("speed_node", json!(speed_node)),
        ("load_node", json!(load_node)),
        ("theta", json!(line.theta)),
        ("theta_deg", json!(line.theta.to_degrees())),
        ("ratio_ideal", json!(line.ratio_ideal)),
        ("input_speed", json!(line.input_speed)),
        ("boundary_torque", json!(line.boundary_torque)),
        ("hertz_limit_torque", json!(line.hertz_limit.unwrap().0)),
        ("below_status", json!("gross_slip")),
        ("input_torque", json!(node.input_torque)),
        ("status", json!("ok")),
        ("cr", json!(node.cr)),
        ("efficiency", json!(node.efficiency)),
        ("ratio", json!(node.ratio)),
        ("output_torque", json!(node.output_torque)),
    ]
    .into_iter()
    .map(|(k, v)| (k.to_string(), v))
    .collect();
    assert_row("vehicle_maps", &got, &want);
}

/// A maps-table row with a distinct value in every field: design, point, result.
fn map_row() -> (Generated, PointSpec, CavityResult) {
    let mut d = Distinct(0.0);
    let g = design(&mut d);
    let p = PointSpec {
        theta: Some(d.next() / 2000.0),
        ratio_target: d.next(),
        input_torque: d.next(),
        input_speed: d.next(),
    };
    let r = cavity(&mut d);
    (g, p, r)
}

#[test]
fn map_columns_hold_their_point_and_result_field() {
    let (g, p, r) = map_row();
    let got = write_one(map_columns(), |w| push_map_row(w, &g, 17, &p, &r));

    let warnings = r.warnings;
    let res = object(r);
    let mut want: BTreeMap<String, Value> = res
        .iter()
        .filter(|(_, v)| !v.is_object())
        .map(|(k, v)| (k.clone(), v.clone()))
        .collect();
    for (k, v) in &res["losses"].as_object().unwrap().clone() {
        want.insert(format!("loss_{k}"), v.clone());
    }
    for (side, suffix) in [("input", "in"), ("output", "out")] {
        let c = res[side].as_object().unwrap();
        for (col, field) in [
            ("normal_load", "normal_load"),
            ("p0", "p0"),
            ("film", "film_thickness"),
            ("spin_pole_r", "spin_pole_r"),
        ] {
            want.insert(format!("{col}_{suffix}"), c[field].clone());
        }
    }
    // JSON names the warnings; Parquet holds their bitmask.
    want.insert("warnings".into(), json!(warnings));
    // The point's own values (the result's input_torque is what the contacts carried).
    let theta = p.theta.unwrap();
    for (k, v) in [
        ("design_id", json!(id_hex(g.design_id))),
        ("design_index", json!(g.index)),
        ("point_index", json!(17)),
        ("theta", json!(theta)),
        ("theta_deg", json!(theta.to_degrees())),
        ("ratio_target", json!(p.ratio_target)),
        ("input_torque", json!(p.input_torque)),
        ("input_speed", json!(p.input_speed)),
    ] {
        want.insert(k.into(), v);
    }
    assert_row("maps", &got, &want);

    // An unreachable ratio target has no θ: null (never NaN), not a value from elsewhere.
    let q = PointSpec { theta: None, ..p };
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("m.parquet");
    let mut w = TableWriter::create(&path, map_columns(), &[]).unwrap();
    push_map_row(&mut w, &g, 0, &q, &r);
    w.finish().unwrap();
    let b = &read_batches(&path).unwrap()[0];
    for c in ["theta", "theta_deg"] {
        assert!(b.column_by_name(c).unwrap().is_null(0), "{c}");
    }
}

#[test]
fn design_columns_hold_their_field_summary_and_launch_value() {
    let mut d = Distinct(0.0);
    let g = design(&mut d);
    let s = Summary {
        status: "partial",
        points: d.count() as u32,
        points_ok: d.count() as u32,
        points_ok_warned: d.count() as u32,
        warnings: d.count() as u32,
        efficiency_best: d.next(),
        efficiency_mean: d.next(),
        cr_min: d.next(),
        cr_max: d.next(),
        ratio_min: d.next(),
        ratio_max: d.next(),
        p0_max: d.next(),
        film_min: d.next(),
    };
    let ran = launch_summary(&mut d);
    let launches = tcvt::sweep::spec::LAUNCHES;
    assert_eq!(launches.len(), 2, "one launch ran, the other is rejected");
    let cycles = tcvt::sweep::spec::CYCLES;
    let mut cells = vec![LaunchCell::Ran(&ran), LaunchCell::Rejected("motor_never_runs")];
    cells.extend(cycles.iter().map(|_| LaunchCell::NotRequested));
    let got = write_one(design_columns(), |w| push_design_row(w, &g, &s, &cells));

    let mut want = BTreeMap::new();
    for r in tcvt::design::RANGES {
        let v = g.design.field(r.field).unwrap();
        let v = if matches!(r.field, "rollers_per_cavity" | "cavities") {
            json!(v as u32)
        } else {
            json!(v)
        };
        want.insert(field_column(r.field), v);
    }
    for (k, v) in [
        ("design_id", json!(id_hex(g.design_id))),
        ("cavity_id", json!(id_hex(g.cavity_id))),
        ("design_index", json!(g.index)),
        (
            "geometry_roller_rolling_radius",
            json!(g.design.geometry.roller_rolling_radius.as_str()),
        ),
        ("lubricant_preset", json!(g.lubricant_preset)),
        ("placement", json!("p4_wheels")),
        ("motor_power", json!(g.powertrain.motor_power)),
        ("motor_max_speed", json!(g.powertrain.motor_max_speed)),
        ("motor_lambda", json!(g.powertrain.motor_lambda)),
        ("status", json!(s.status)),
        ("points", json!(s.points)),
        ("points_ok", json!(s.points_ok)),
        ("points_ok_warned", json!(s.points_ok_warned)),
        ("warnings", json!(s.warnings)),
        ("efficiency_best", json!(s.efficiency_best)),
        ("efficiency_mean", json!(s.efficiency_mean)),
        ("cr_min", json!(s.cr_min)),
        ("cr_max", json!(s.cr_max)),
        ("ratio_min", json!(s.ratio_min)),
        ("ratio_max", json!(s.ratio_max)),
        ("p0_max", json!(s.p0_max)),
        ("film_min", json!(s.film_min)),
    ] {
        want.insert(k.into(), v);
    }
    // Launch columns `{l}_{summary field}`: the ran launch's value, null for the rejected.
    let summary = object(&ran);
    let (l_ran, l_rejected) = (launches[0], launches[1]);
    want.insert(format!("{l_ran}_status"), json!("trace_miss"));
    want.insert(format!("{l_rejected}_status"), json!("motor_never_runs"));
    for c in cycles {
        want.insert(format!("{c}_status"), json!("not_requested"));
    }
    for name in got.keys() {
        if let Some(field) = name.strip_prefix(&format!("{l_ran}_")) {
            if field != "status" {
                let v = summary
                    .get(field)
                    .unwrap_or_else(|| panic!("`{name}`: LaunchSummary has no field `{field}`"));
                want.insert(name.clone(), v.clone());
            }
        }
        for l in std::iter::once(&l_rejected).chain(cycles) {
            if let Some(field) = name.strip_prefix(&format!("{l}_")) {
                if field != "status" {
                    want.insert(name.clone(), Value::Null);
                }
            }
        }
    }
    assert_row("designs", &got, &want);
}

fn all_tables() -> Vec<(&'static str, Vec<ColumnSpec<'static>>)> {
    vec![
        ("timeseries", series_columns().iter().collect()),
        ("launches", launch_columns().iter().collect()),
        ("maps", map_columns().iter().collect()),
        ("designs", design_columns().iter().collect()),
        ("vehicle_maps", vehicle_maps_columns().iter().collect()),
        ("cavity_map", cavity_map_columns().iter().collect()),
    ]
}

#[test]
fn units_are_spelled_one_way() {
    let mut by_name: BTreeMap<&str, (&str, DataType, &str)> = BTreeMap::new();
    for (table, cols) in all_tables() {
        for c in cols {
            assert!(
                !c.unit.contains(['*', ' ', '²', '³', '.']),
                "{table}.{}: unit {:?}: products take `·`, powers `^`",
                c.name,
                c.unit
            );
            if c.name.contains("torque") {
                assert_eq!(c.unit, "N·m", "{table}.{}", c.name);
            }
            if c.name.ends_with("_power")
                || c.name.starts_with("loss_")
                || c.name.starts_with("inertia_power")
            {
                assert_eq!(c.unit, "W", "{table}.{}", c.name);
            }
            if c.name.ends_with("energy") || c.name.ends_with("energy_j") {
                assert_eq!(c.unit, "J", "{table}.{}", c.name);
            }
            if c.name.ends_with("_kmh") {
                assert_eq!(c.unit, "km/h", "{table}.{}", c.name);
            }
            if matches!(c.kind, Kind::Str | Kind::Bool) {
                assert_eq!(c.unit, "", "{table}.{}: labels and flags have no unit", c.name);
            }
            assert!(!c.description.is_empty(), "{table}.{}", c.name);
            // The same column name means the same quantity in every table (of one type;
            // it may be null in one table only: maps.theta where a ratio is unreachable).
            let t = c.kind.data_type();
            if let Some((t0, k0, u0)) = by_name.insert(c.name, (table, t.clone(), c.unit)) {
                assert_eq!((k0, u0), (t, c.unit), "{}: {t0} vs {table}", c.name);
            }
        }
    }
}

/// Dictionary encoding only on the columns whose values repeat (strings, booleans): a
/// dictionary encoder reserves a hash table per column up front, which on the f64 columns
/// never pays and held 15 MB of the geometry study's peak (README, "Peak memory").
#[test]
fn only_string_and_boolean_columns_are_dictionary_encoded() {
    use parquet::file::reader::{FileReader, SerializedFileReader};
    let (g, p, r) = map_row();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("t.parquet");
    let mut w = TableWriter::create(&path, map_columns(), &[]).unwrap();
    push_map_row(&mut w, &g, 17, &p, &r);
    w.finish().unwrap();
    let schema = read_batches(&path).unwrap()[0].schema();
    let reader = SerializedFileReader::new(std::fs::File::open(&path).unwrap()).unwrap();
    let rg = reader.metadata().row_group(0);
    let mut kinds = (0, 0);
    for (i, f) in schema.fields().iter().enumerate() {
        let dict = rg.column(i).dictionary_page_offset().is_some();
        let repeats = matches!(f.data_type(), DataType::Utf8 | DataType::Boolean);
        assert_eq!(dict, repeats, "{}: {} dictionary", f.name(), f.data_type());
        if repeats {
            kinds.0 += 1
        } else {
            kinds.1 += 1
        }
    }
    assert!(kinds.0 > 0 && kinds.1 > 0, "both kinds present: {kinds:?}");
}
