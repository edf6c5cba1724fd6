//! `tcvt plot` and the launch figures of `tcvt accel`, checked for what can be checked
//! without looking: the files exist with the right pixel size, the SVG parses, axis and
//! colour-bar labels carry units, the status legend counts what the maps table holds, the
//! Pareto front has the points no other design dominates, no two text labels overlap
//! (the launch figures' "0.0 1000.2000.0" speed axis), and a drive cycle's figures draw the
//! trace, the phases, the cavity status and the engine's seconds.

use crate::common;

use arrow::array::{Array, AsArray};
use arrow::datatypes::Float64Type;
use common::{read, tcvt, write_sweep};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;
use tcvt::physics::Status;
use tcvt::vehicle::launch::Phase;
use tcvt::vehicle::plot::{phase_color, status_color, CONTOUR_COLOR, TRACE_COLOR};

/// Two cam leads × two placements on Table 3 (the long lead clamps less and slips
/// grossly at the larger torques); 2 cavities × 42 points.
const SWEEP: &str = r#"
name = "plot_test"
[axes]
"cam.lead" = [0.017241, 0.045]
placement = ["none", "p4_wheels"]
[grid]
theta_deg = { linear = [-30.0, 30.0], count = 7 }
input_torque = [10.0, 60.0, 150.0]
input_speed_rpm = [1500.0, 3000.0]
"#;

/// The sweep, run once for every test of this file.
fn sweep_dir() -> &'static Path {
    static DIR: OnceLock<(tempfile::TempDir, PathBuf)> = OnceLock::new();
    let (_, out) = DIR.get_or_init(|| {
        let d = tempfile::tempdir().unwrap();
        let file = write_sweep(d.path(), "s.toml", SWEEP);
        let out = d.path().join("out");
        common::sweep_ok(&[
            file.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "--backend",
            "cpu",
        ]);
        (d, out)
    });
    out
}

fn run_ok(args: &[&str]) -> String {
    let out = tcvt().args(args).output().unwrap();
    assert!(
        out.status.success(),
        "tcvt {args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

fn run_err(args: &[&str]) -> String {
    let out = tcvt().args(args).output().unwrap();
    assert!(!out.status.success(), "tcvt {args:?} should fail");
    String::from_utf8(out.stderr).unwrap()
}

/// A text element of an SVG: position, size, anchor, rotation and content.
#[derive(Debug, Clone)]
struct SvgText {
    x: f64,
    y: f64,
    size: f64,
    anchor: String,
    dy: String,
    /// Degrees of `transform="rotate(A, x, y)"` (0: horizontal).
    rotation: i32,
    text: String,
    fill: String,
}

/// (stroke, stroke-width, points) of a polyline.
type Polyline = (String, String, Vec<(f64, f64)>);

struct Svg {
    width: f64,
    height: f64,
    texts: Vec<SvgText>,
    /// (r, fill, stroke) of every circle.
    circles: Vec<(String, String, String)>,
    /// Every polyline.
    polylines: Vec<Polyline>,
    /// Fill of every rectangle.
    rect_fills: Vec<String>,
}

fn parse_svg(path: &Path) -> Svg {
    let src = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let doc = roxmltree::Document::parse(&src).unwrap_or_else(|e| panic!("{}: not XML: {e}", path.display()));
    let root = doc.root_element();
    assert_eq!(root.tag_name().name(), "svg", "{}", path.display());
    let num = |n: roxmltree::Node, a: &str| n.attribute(a).and_then(|v| v.parse::<f64>().ok()).unwrap_or(0.0);
    let texts = doc
        .descendants()
        .filter(|n| n.has_tag_name("text"))
        .map(|n| SvgText {
            x: num(n, "x"),
            y: num(n, "y"),
            size: num(n, "font-size"),
            anchor: n.attribute("text-anchor").unwrap_or("start").to_string(),
            dy: n.attribute("dy").unwrap_or("").to_string(),
            rotation: n
                .attribute("transform")
                .and_then(|t| t.strip_prefix("rotate("))
                .and_then(|t| t.split(',').next())
                .map_or(0, |a| a.trim().parse().unwrap()),
            text: n.text().unwrap_or("").trim().to_string(),
            fill: n.attribute("fill").unwrap_or("").to_string(),
        })
        .collect();
    let circles = doc
        .descendants()
        .filter(|n| n.has_tag_name("circle"))
        .map(|n| {
            let a = |k| n.attribute(k).unwrap_or("").to_string();
            (a("r"), a("fill"), a("stroke"))
        })
        .collect();
    let polylines = doc
        .descendants()
        .filter(|n| n.has_tag_name("polyline"))
        .map(|n| {
            let pts = n
                .attribute("points")
                .unwrap_or("")
                .split_whitespace()
                .filter_map(|p| p.split_once(','))
                .map(|(x, y)| (x.parse().unwrap(), y.parse().unwrap()))
                .collect();
            let a = |k| n.attribute(k).unwrap_or("").to_string();
            (a("stroke"), a("stroke-width"), pts)
        })
        .collect();
    let rect_fills = doc
        .descendants()
        .filter(|n| n.has_tag_name("rect"))
        .map(|n| n.attribute("fill").unwrap_or("").to_string())
        .collect();
    Svg {
        width: num(root, "width"),
        height: num(root, "height"),
        texts,
        circles,
        polylines,
        rect_fills,
    }
}

impl Svg {
    fn has(&self, s: &str) -> bool {
        self.texts.iter().any(|t| t.text == s)
    }
    fn has_prefix(&self, s: &str) -> Option<&str> {
        self.texts
            .iter()
            .find(|t| t.text.starts_with(s))
            .map(|t| t.text.as_str())
    }
}

/// Estimated box (x0, x1, y0, y1) of a text: DejaVu Sans averages about 0.6 em per
/// character; rotated texts (axis and colour-bar labels) run vertically.
fn text_box(t: &SvgText) -> (f64, f64, f64, f64) {
    let len = 0.6 * t.size * t.text.chars().count() as f64;
    // Along the text: where it starts relative to the anchor point.
    let along = match t.anchor.as_str() {
        "middle" => -len / 2.0,
        "end" => -len,
        _ => 0.0,
    };
    // Across: where the glyphs' top lies relative to the anchor point.
    let across = match t.dy.as_str() {
        "0.76em" => 0.0,
        "0.5ex" => -t.size / 2.0,
        _ => -t.size,
    };
    // SVG rotate(a) maps the text's own (along u, down v) to (u cos a − v sin a, u sin a + v cos a).
    match t.rotation {
        // Reading upwards: along is −y, down is +x.
        270 => (
            t.x + across,
            t.x + across + t.size,
            t.y - along - len,
            t.y - along,
        ),
        // Reading downwards: along is +y, down is −x.
        90 => (
            t.x - across - t.size,
            t.x - across,
            t.y + along,
            t.y + along + len,
        ),
        _ => (
            t.x + along,
            t.x + along + len,
            t.y + across,
            t.y + across + t.size,
        ),
    }
}

/// No two labels of the figure overlap and none runs off the canvas (1 px of slack).
fn assert_no_overlap(svg: &Svg, file: &Path) {
    let texts: Vec<&SvgText> = svg.texts.iter().filter(|t| !t.text.is_empty()).collect();
    for (i, a) in texts.iter().enumerate() {
        let (ax0, ax1, ay0, ay1) = text_box(a);
        assert!(
            ax0 >= -1.0 && ax1 <= svg.width + 1.0 && ay0 >= -1.0 && ay1 <= svg.height + 1.0,
            "{}: label off the {}×{} canvas: {a:?} at {:?}",
            file.display(),
            svg.width,
            svg.height,
            (ax0, ax1, ay0, ay1)
        );
        for b in &texts[i + 1..] {
            let (bx0, bx1, by0, by1) = text_box(b);
            let overlap = ax0 < bx1 - 1.0 && bx0 < ax1 - 1.0 && ay0 < by1 - 1.0 && by0 < ay1 - 1.0;
            assert!(!overlap, "{}: labels overlap: {a:?} and {b:?}", file.display());
        }
    }
}

/// Decode a PNG: its size and the share of pixels that are not white.
fn png_info(path: &Path) -> (u32, u32, f64) {
    let dec = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    let mut r = dec.read_info().unwrap();
    let mut buf = vec![0; r.output_buffer_size()];
    let info = r.next_frame(&mut buf).unwrap();
    let ch = info.color_type.samples();
    let px = &buf[..info.buffer_size()];
    let n = (info.width * info.height) as usize;
    let non_white = px
        .chunks(ch)
        .filter(|p| p.iter().take(3).any(|&v| v < 250))
        .count();
    (info.width, info.height, non_white as f64 / n as f64)
}

fn assert_png(path: &Path, size: (u32, u32)) {
    let (w, h, ink) = png_info(path);
    assert_eq!((w, h), size, "{}", path.display());
    assert!(
        ink > 0.05,
        "{}: only {:.1} % of the pixels are drawn",
        path.display(),
        100.0 * ink
    );
}

fn text_col(b: &arrow::record_batch::RecordBatch, name: &str) -> arrow::array::StringArray {
    b.column_by_name(name).unwrap().as_string::<i32>().clone()
}

fn f64_col(b: &arrow::record_batch::RecordBatch, name: &str) -> arrow::array::Float64Array {
    b.column_by_name(name)
        .unwrap()
        .as_primitive::<Float64Type>()
        .clone()
}

/// Map rows of one design: (speed [rad/s], status) → count.
fn map_status_counts(dir: &Path, id: &str) -> BTreeMap<(u64, String), usize> {
    let mut m = BTreeMap::new();
    for e in std::fs::read_dir(dir.join("maps")).unwrap() {
        for b in read(&e.unwrap().path().join("part-0.parquet")) {
            let (ids, st, sp) = (
                text_col(&b, "design_id"),
                text_col(&b, "status"),
                f64_col(&b, "input_speed"),
            );
            for i in (0..b.num_rows()).filter(|&i| ids.value(i) == id) {
                *m.entry((sp.value(i).to_bits(), st.value(i).to_string()))
                    .or_insert(0) += 1;
            }
        }
    }
    m
}

/// designs.parquet: (design_id, placement, cam_lead, efficiency_best) per row.
fn designs(dir: &Path) -> Vec<(String, String, f64, Option<f64>)> {
    let mut out = Vec::new();
    for b in read(&dir.join("designs.parquet")) {
        let (id, pl) = (text_col(&b, "design_id"), text_col(&b, "placement"));
        let (lead, eff) = (f64_col(&b, "cam_lead"), f64_col(&b, "efficiency_best"));
        for i in 0..b.num_rows() {
            let e = (!eff.is_null(i) && eff.value(i).is_finite()).then(|| eff.value(i));
            out.push((id.value(i).to_string(), pl.value(i).to_string(), lead.value(i), e));
        }
    }
    out
}

#[test]
fn maps_have_units_colour_bars_and_the_status_regions_counted() {
    let dir = sweep_dir();
    let plots = dir.join("maps_plots");
    // The longest cam lead: the design with gross slip in its map.
    let stdout = run_ok(&[
        "plot",
        "maps",
        dir.to_str().unwrap(),
        "--best",
        "1",
        "--by",
        "cam_lead",
        "-o",
        plots.to_str().unwrap(),
    ]);
    let d = designs(dir);
    let (id, ..) = d.iter().find(|r| r.2 == 0.045).unwrap();
    let counts = map_status_counts(dir, id);
    let speeds: std::collections::BTreeSet<u64> = counts.keys().map(|k| k.0).collect();
    assert_eq!(speeds.len(), 2);
    assert!(
        counts.keys().any(|k| k.1 == "gross_slip"),
        "the test sweep should give gross slip: {counts:?}"
    );
    let written: Vec<&str> = stdout.lines().filter_map(|l| l.strip_prefix("wrote ")).collect();
    assert_eq!(
        written.len(),
        2 * 2 * 2,
        "2 speeds × 2 figures × PNG+SVG: {stdout}"
    );
    for (k, rpm) in [(0usize, "1500"), (1, "3000")] {
        let w = f64::from_bits(*speeds.iter().nth(k).unwrap());
        assert!((w * 30.0 / std::f64::consts::PI - rpm.parse::<f64>().unwrap()).abs() < 1e-6);
        let stem = format!("map_{}_{rpm}rpm", &id[..8]);
        for (kind, size, bars) in [
            (
                "performance",
                (1650, 560),
                &["efficiency [%]", "global slip cr [%]", "total loss [W]"][..],
            ),
            ("losses", (1300, 980), &["share of total loss [%]"][..]),
        ] {
            let png = plots.join(format!("{stem}_{kind}.png"));
            let svgp = plots.join(format!("{stem}_{kind}.svg"));
            assert_png(&png, size);
            let svg = parse_svg(&svgp);
            assert_eq!((svg.width, svg.height), (size.0 as f64, size.1 as f64));
            for label in bars
                .iter()
                .chain(&["roller tilt θ [deg]", "input torque, one cavity [N·m]"])
            {
                assert!(svg.has(label), "{}: no label {label:?}", svgp.display());
            }
            // Every non-ok status of this design at this speed is in the legend with its count.
            let total: usize = counts
                .iter()
                .filter(|(k, _)| k.0 == w.to_bits())
                .map(|(_, n)| n)
                .sum();
            for ((s, status), n) in &counts {
                if *s == w.to_bits() && status != "ok" {
                    let want = format!("{status} ({n} of {total} points)");
                    assert!(svg.has(&want), "{}: legend lacks {want:?}", svgp.display());
                }
            }
            assert_no_overlap(&svg, &svgp);
        }
    }
    // A named design gives the same files.
    let again = dir.join("maps_by_id");
    run_ok(&[
        "plot",
        "maps",
        dir.to_str().unwrap(),
        "--design-id",
        id,
        "-o",
        again.to_str().unwrap(),
    ]);
    assert!(again
        .join(format!("map_{}_1500rpm_losses.svg", &id[..8]))
        .is_file());
    let e = run_err(&[
        "plot",
        "maps",
        dir.to_str().unwrap(),
        "--design-id",
        "0123456789abcdef",
    ]);
    assert!(e.contains("no design with design_id `0123456789abcdef`"), "{e}");
    let e = run_err(&["plot", "maps", dir.to_str().unwrap(), "--by", "placement"]);
    assert!(
        e.contains("`placement` holds text") && e.contains("cam_lead [m]"),
        "{e}"
    );
}

#[test]
fn pareto_front_per_placement_holds_exactly_the_non_dominated_designs() {
    let dir = sweep_dir();
    let plots = dir.join("design_plots");
    run_ok(&[
        "plot",
        "designs",
        dir.to_str().unwrap(),
        "--x",
        "cam_lead",
        "--y",
        "efficiency_best",
        "--color",
        "placement",
        "--pareto",
        "--x-goal",
        "max",
        "-o",
        plots.to_str().unwrap(),
    ]);
    let stem = "pareto_efficiency_best_vs_cam_lead_by_placement";
    assert_png(&plots.join(format!("{stem}.png")), (1100, 760));
    let p = plots.join(format!("{stem}.svg"));
    let svg = parse_svg(&p);
    for label in [
        "cam_lead [m]",
        "efficiency_best [-]",
        "placement = none",
        "placement = p4_wheels",
        "Pareto front (x max, y max)",
    ] {
        assert!(svg.has(label), "{}: no label {label:?}", p.display());
    }
    // Brute force: per placement, the designs no other design beats in both.
    let d: Vec<_> = designs(dir).into_iter().filter(|r| r.3.is_some()).collect();
    let mut front = 0;
    for (i, a) in d.iter().enumerate() {
        let beaten = d
            .iter()
            .enumerate()
            .any(|(j, b)| j != i && b.1 == a.1 && b.2 >= a.2 && b.3 >= a.3 && (b.2 > a.2 || b.3 > a.3));
        if !beaten {
            front += 1;
        }
    }
    let rings = svg
        .circles
        .iter()
        .filter(|(r, fill, stroke)| r == "6" && fill == "none" && stroke == "#000000")
        .count();
    assert_eq!(rings, front, "front points drawn vs brute force");
    assert_no_overlap(&svg, &p);
    // Plain scatter coloured by a number: a colour bar with the unit.
    run_ok(&[
        "plot",
        "designs",
        dir.to_str().unwrap(),
        "--x",
        "cam_lead",
        "--y",
        "cr_max",
        "--color",
        "p0_max",
        "-o",
        plots.to_str().unwrap(),
    ]);
    let svg = parse_svg(&plots.join("designs_cr_max_vs_cam_lead_by_p0_max.svg"));
    assert!(svg.has("p0_max [Pa]") && svg.has("cr_max [-]"));
    // The scatter matrix of the swept inputs.
    run_ok(&[
        "plot",
        "matrix",
        dir.to_str().unwrap(),
        "-o",
        plots.to_str().unwrap(),
    ]);
    let svg = parse_svg(&plots.join("matrix_efficiency_best_by_placement.svg"));
    assert!(svg.has("cam_lead [m]") && svg.has("efficiency_best [-]"));
    assert!(svg
        .has_prefix("efficiency_best against the swept inputs")
        .is_some());
    // Unknown or text columns are named with the choices and their units.
    let e = run_err(&[
        "plot",
        "designs",
        dir.to_str().unwrap(),
        "--x",
        "nope",
        "--y",
        "cr_max",
    ]);
    assert!(
        e.contains("no column `nope`") && e.contains("efficiency_best [-]"),
        "{e}"
    );
    let cols = run_ok(&["plot", "columns", dir.to_str().unwrap()]);
    let line = cols
        .lines()
        .find(|l| l.starts_with("geometry_cavity_radius "))
        .unwrap();
    assert!(line.contains("number") && line.contains(" m "), "{line}");
}

#[test]
fn launch_figures_have_short_ticks_no_overlap_and_a_colour_bar() {
    let out = tempfile::tempdir().unwrap();
    run_ok(&[
        "accel",
        "--placement",
        "none,p4_wheels,p3_driveshaft",
        "--dt",
        "0.25",
        "--no-halving",
        "--backend",
        "cpu",
        "-o",
        out.path().to_str().unwrap(),
    ]);
    for stem in [
        "fig5_engine_incidence",
        "fig6_motor",
        "fig7_motor_share",
        "fig_cvt_state",
    ] {
        let p = out.path().join(format!("{stem}.svg"));
        let svg = parse_figure_svg(&p);
        for placement in ["none", "p4_wheels", "p3_driveshaft"] {
            assert!(svg.has(placement), "{}: no legend entry {placement}", p.display());
        }
        let (w, h) = (svg.width as u32, svg.height as u32);
        assert_png(&out.path().join(format!("{stem}.png")), (w, h));
    }
    let fig5 = parse_svg(&out.path().join("fig5_engine_incidence.svg"));
    for label in [
        "time in cell [s]",
        "engine speed [rpm]",
        "engine torque [N·m]",
        "full-load torque",
    ] {
        assert!(fig5.has(label), "fig5: no {label:?}");
    }
}

/// A short speed profile that holds every phase of a cycle: 2 s at rest, a drive-off the
/// engine and motor cannot follow (0 → 80 km/h in 4 s: a trace miss), a cruise, a stop
/// (overrun) and 4 s at rest; in debug on the exact cavity model at 0.5 s steps.
const CYCLE_CSV: &str = "time_s,speed_kmh\n0,0\n2,0\n6,80\n12,80\n18,0\n22,0\n";

/// A figure's SVG, parsed, with its labels not overlapping and its tick labels short
/// decimals ("1000", never "1000.0").
fn parse_figure_svg(p: &std::path::Path) -> Svg {
    let svg = parse_svg(p);
    assert_no_overlap(&svg, p);
    for t in &svg.texts {
        let s = t.text.as_str();
        assert!(
            !(s.ends_with(".0") && s[..s.len() - 2].parse::<f64>().is_ok()),
            "{}: tick label {s:?}",
            p.display()
        );
    }
    svg
}

fn hex(c: plotters::style::RGBColor) -> String {
    format!("#{:02X}{:02X}{:02X}", c.0, c.1, c.2)
}

/// The seconds of an engine-map panel's caption, "LABEL: driving A s, clutch open B s,
/// engine off C s".
fn caption_seconds(svg: &Svg, label: &str) -> [f64; 3] {
    let c = svg
        .has_prefix(&format!("{label}: driving "))
        .unwrap_or_else(|| panic!("no caption for {label}"));
    let nums: Vec<f64> = c[label.len() + 1..]
        .split(|ch: char| !(ch.is_ascii_digit() || ch == '.'))
        .filter_map(|w| w.parse().ok())
        .collect();
    assert_eq!(nums.len(), 3, "{c}");
    [nums[0], nums[1], nums[2]]
}

#[test]
fn cycle_figures_draw_the_trace_the_phases_the_status_and_the_engine_seconds() {
    let out = tempfile::tempdir().unwrap();
    let csv = out.path().join("c.csv");
    std::fs::write(&csv, CYCLE_CSV).unwrap();
    let profile = format!("csv:{}", csv.display());
    let stdout = run_ok(&[
        "accel",
        "--profile",
        &profile,
        "--placement",
        "none,p4_wheels",
        "--dt",
        "0.5",
        "--no-halving",
        "--backend",
        "cpu",
        "--json",
        "-o",
        out.path().to_str().unwrap(),
    ]);
    let summary: serde_json::Value = serde_json::from_str(stdout.trim()).unwrap();
    let cases = summary["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 2);
    let stems = [
        "cycle_speed_trace",
        "cycle_engine_map",
        "cycle_cavity_state",
        "fig6_motor",
    ];
    for stem in stems {
        let p = out.path().join(format!("{stem}.svg"));
        let svg = parse_figure_svg(&p);
        for placement in ["none", "p4_wheels"] {
            assert!(
                svg.texts.iter().any(|t| t.text.starts_with(placement)),
                "{}: no entry for {placement}",
                p.display()
            );
        }
        assert_png(
            &out.path().join(format!("{stem}.png")),
            (svg.width as u32, svg.height as u32),
        );
    }
    // The launch figures over speed are not written for a cycle (docs/plots.md).
    for stem in ["fig5_engine_incidence", "fig7_motor_share", "fig_cvt_state"] {
        assert!(!out.path().join(format!("{stem}.svg")).exists(), "{stem} written");
    }

    // Trace vs achieved: the trace is a wide grey line across the whole time axis, under
    // one line per case; the trace miss has its panel; every phase is in the strip.
    let p = out.path().join("cycle_speed_trace.svg");
    let svg = parse_svg(&p);
    for label in [
        "trace",
        "vehicle speed [km/h]",
        "trace − achieved [km/h]",
        "time [s]",
        "phase",
        "phase drive",
        "phase standstill",
        "phase overrun",
    ] {
        assert!(svg.has(label), "{}: no label {label:?}", p.display());
    }
    assert!(svg
        .has_prefix("profile c.csv: trace and achieved speed")
        .is_some());
    let trace: Vec<(f64, f64)> = svg
        .polylines
        .iter()
        .filter(|(stroke, w, _)| *stroke == hex(TRACE_COLOR) && w == "6")
        .flat_map(|(_, _, pts)| pts.iter().copied())
        .collect();
    let (x0, x1) = trace
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
            (a.min(p.0), b.max(p.0))
        });
    assert!(
        trace.len() > 20 && x1 - x0 > 0.8 * svg.width,
        "{}: the trace line spans {x0}..{x1} px with {} points",
        p.display(),
        trace.len()
    );
    for phase in Phase::ALL {
        assert!(
            svg.rect_fills.contains(&hex(phase_color(phase))),
            "{}: no {} span in the phase strip",
            p.display(),
            phase.as_str()
        );
    }
    // The drive-off misses the trace, so the deficit panel has a line above zero: the
    // summary says so too.
    for c in cases {
        assert!(c["trace_miss_speed_kmh"].as_f64().unwrap() > 1.0, "{c}");
    }

    // The engine map: contours, the operating line, and per case the seconds driving,
    // clutch open and off adding up to the profile's 22 s.
    let p = out.path().join("cycle_engine_map.svg");
    let svg = parse_svg(&p);
    for label in [
        "engine speed [rpm]",
        "engine torque [N·m]",
        "time in cell [s]",
        "full-load torque",
        "BSFC contour [g/kWh]",
        "optimal operating line",
    ] {
        assert!(svg.has(label), "{}: no label {label:?}", p.display());
    }
    let levels: Vec<f64> = svg
        .texts
        .iter()
        .filter(|t| t.fill == hex(CONTOUR_COLOR))
        .filter_map(|t| t.text.parse::<f64>().ok())
        .collect();
    assert!(
        levels.len() >= 3 && levels.iter().all(|l| (200.0..2000.0).contains(l)),
        "{}: BSFC contour labels {levels:?}",
        p.display()
    );
    for label in ["none", "p4_wheels"] {
        let [drive, open, off] = caption_seconds(&svg, label);
        assert!(
            (drive + open + off - 22.0).abs() < 1.5,
            "{label}: {drive} + {open} + {off} s"
        );
        // Standstill and the stop: the clutch is open for at least the 6 s at rest.
        assert!(
            open >= 6.0 && drive >= 10.0 && off == 0.0,
            "{label}: {drive}, {open}, {off}"
        );
    }

    // The cavity over time: its four quantities, the status and phase strips.
    let p = out.path().join("cycle_cavity_state.svg");
    let svg = parse_svg(&p);
    for label in [
        "tilt θ [deg]",
        "cavity ratio ω_out/ω_in [-]",
        "global slip cr [%]",
        "cavity efficiency [%]",
        "cavity status",
        "phase",
        "cavity ok",
        "cavity no_load",
    ] {
        assert!(svg.has(label), "{}: no label {label:?}", p.display());
    }
    for status in [Status::Ok, Status::NoLoad] {
        assert!(
            svg.rect_fills.contains(&hex(status_color(status))),
            "{}: no {} span in the status strip",
            p.display(),
            status.as_str()
        );
    }
}
