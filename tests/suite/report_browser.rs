//! `tcvt report` opened in a real browser: headless Chromium renders the page, and the test
//! checks the screenshot is not blank, the DOM after the script ran has the expected number
//! of figures (each an inline SVG) and table rows, the `#sort=` hash sorted the table, and
//! there is no script or console error (caught into `#js-errors` by the page itself, and in
//! Chromium's log).
//!
//! Without Chromium the test skips loudly, and FAILS when `CI=true` or
//! `TCVT_REQUIRE_BROWSER=1` (.ci/run installs Debian's `chromium`). `TCVT_CHROMIUM` names
//! another binary.

use crate::common;

use common::{tcvt, write_sweep};
use std::path::{Path, PathBuf};
use std::process::Command;

/// Two cavity radii × two placements, the paper's launch at a coarse step: 4 designs.
const SWEEP: &str = r#"
name = "report_test"
[vehicle]
motor = { power = 14400.0, max_speed_rpm = 900.0, lambda = 4.0 }
launches = ["paper_25s"]
dt = 0.5
[axes]
"geometry.cavity_radius" = [0.036, 0.044]
placement = ["none", "p4_wheels"]
[grid]
theta_deg = { linear = [-30.0, 30.0], count = 5 }
input_torque = [10.0, 40.0, 120.0]
input_speed_rpm = [1500.0, 3000.0]
"#;
const DESIGNS: usize = 4;
const SPEEDS: usize = 2;

fn required() -> bool {
    std::env::var("CI").is_ok_and(|v| v == "true")
        || std::env::var("TCVT_REQUIRE_BROWSER").is_ok_and(|v| v == "1")
}

fn find_chromium() -> Option<PathBuf> {
    if let Some(p) = std::env::var_os("TCVT_CHROMIUM") {
        return Some(PathBuf::from(p));
    }
    let path = std::env::var_os("PATH")?;
    for dir in std::env::split_paths(&path) {
        for name in ["chromium", "chromium-browser", "google-chrome", "chrome"] {
            let p = dir.join(name);
            if p.is_file() {
                return Some(p);
            }
        }
    }
    None
}

/// Headless Chromium on `url` with `extra` flags; returns (stdout, stderr).
fn chromium(bin: &Path, profile: &Path, url: &str, extra: &[&str]) -> (String, String) {
    let out = Command::new(bin)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-dev-shm-usage",
            "--no-first-run",
            "--disable-extensions",
            "--hide-scrollbars",
            "--enable-logging=stderr",
            "--v=0",
            "--virtual-time-budget=10000",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .args(extra)
        .arg(url)
        .output()
        .unwrap_or_else(|e| panic!("{}: {e}", bin.display()));
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(out.status.success(), "{} failed: {stderr}", bin.display());
    (stdout, stderr)
}

/// Console output and uncaught exceptions Chromium logged (`INFO:CONSOLE(...)] "msg"`,
/// at any level: the page writes nothing to the console when all is well).
fn logged_errors(stderr: &str) -> Vec<&str> {
    stderr
        .lines()
        .filter(|l| l.contains(":CONSOLE") || l.contains("Uncaught"))
        .collect()
}

fn inner_text<'a>(dom: &'a str, open: &str) -> &'a str {
    let start = dom.find(open).map(|i| i + open.len()).unwrap_or(dom.len());
    let rest = &dom[start..];
    let gt = rest.find('>').map(|i| i + 1).unwrap_or(0);
    let rest = &rest[gt..];
    &rest[..rest.find("</").unwrap_or(rest.len())]
}

#[test]
fn report_renders_in_headless_chromium() {
    let Some(bin) = find_chromium() else {
        if required() {
            panic!(
                "no chromium on PATH (nor TCVT_CHROMIUM) while CI=true or TCVT_REQUIRE_BROWSER=1: \
                 install it (apt-get install -y chromium)"
            );
        }
        // Straight to the process's stderr: the harness would swallow eprintln! of a passing test.
        use std::io::Write as _;
        let _ = writeln!(
            std::io::stderr(),
            "SKIPPED report_renders_in_headless_chromium: no chromium on PATH \
             (apt-get install -y chromium, or set TCVT_CHROMIUM); CI=true makes this a failure"
        );
        return;
    };
    let tmp = tempfile::tempdir().unwrap();
    let file = write_sweep(tmp.path(), "s.toml", SWEEP);
    let dir = tmp.path().join("out");
    common::sweep_ok(&[
        file.to_str().unwrap(),
        "-o",
        dir.to_str().unwrap(),
        "--backend",
        "cpu",
    ]);
    let html = tmp.path().join("report.html");
    let out = tcvt()
        .args(["report", dir.to_str().unwrap(), "-o", html.to_str().unwrap()])
        .args(["--top", "10", "--maps", "1", "--launches", "2"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = std::fs::read_to_string(&html).unwrap();
    // Self-contained: nothing loaded from anywhere.
    for bad in ["http://", "https://", "src=\"", "<link"] {
        let hits: Vec<_> = text
            .match_indices(bad)
            .filter(|(i, _)| !text[..*i].ends_with("xmlns=\""))
            .collect();
        assert!(
            hits.is_empty(),
            "the report refers outside itself: {bad} ×{}",
            hits.len()
        );
    }
    // Maps: 1 design × speeds × (performance, losses); design space: Pareto of efficiency vs
    // cavity radius, Pareto of motor energy vs fuel for the one launch, the scatter matrix;
    // the launch figure.
    let figures = SPEEDS * 2 + 3 + 1;
    let rows = DESIGNS.min(10);
    let url = format!("file://{}#sort=efficiency_best:asc", html.display());
    let profile = tmp.path().join("profile");
    let (dom, log) = chromium(&bin, &profile, &url, &["--dump-dom"]);
    assert!(
        dom.contains("data-ready=\"1\""),
        "the page's script did not finish:\n{log}"
    );
    let errors = inner_text(&dom, "<pre id=\"js-errors\"");
    assert!(
        errors.trim().is_empty(),
        "script errors caught by the page: {errors}"
    );
    let logged = logged_errors(&log);
    assert!(logged.is_empty(), "Chromium logged errors: {logged:#?}");
    let figs: Vec<&str> = dom.split("<figure").skip(1).collect();
    assert_eq!(figs.len(), figures, "figures in the DOM");
    for f in &figs {
        let body = &f[..f.find("</figure>").expect("closed figure")];
        assert!(body.contains("<svg"), "a figure without its SVG");
        assert!(body.contains("<figcaption>"), "a figure without its caption");
    }
    let table = &dom[dom.find("id=\"top-designs\"").expect("the top designs table")..];
    let tbody = &table[table.find("<tbody>").unwrap()..table.find("</tbody>").unwrap()];
    assert_eq!(tbody.matches("<tr").count(), rows, "top designs rows");
    // The hash sorted efficiency_best ascending: read that column's data-v in DOM order.
    let head = &table[..table.find("</thead>").unwrap()];
    let col = head
        .split("<th ")
        .skip(1)
        .position(|th| th.contains("data-col=\"efficiency_best\""))
        .expect("an efficiency_best column");
    let values: Vec<f64> = tbody
        .split("<tr")
        .skip(1)
        .map(|tr| {
            let td = tr.split("<td").nth(col + 1).unwrap();
            let v = &td[td.find("data-v=\"").unwrap() + 8..];
            v[..v.find('"').unwrap()].parse().unwrap()
        })
        .collect();
    assert!(
        values.windows(2).all(|w| w[0] <= w[1]),
        "not sorted ascending: {values:?}"
    );
    assert!(dom.contains("aria-sort=\"ascending\""));
    // Provenance from the Parquet metadata.
    assert!(inner_text(&dom, "id=\"prov-backend\"").contains("cpu"));
    assert!(dom.contains("report_test") && dom.contains("input_speed_rpm"));
    // The screenshot is not blank: many colours, a fair share of drawn pixels.
    let shot = tmp.path().join("shot.png");
    let (_, log) = chromium(
        &bin,
        &profile,
        &url,
        &[
            &format!("--screenshot={}", shot.display()),
            "--window-size=1400,5000",
        ],
    );
    assert!(logged_errors(&log).is_empty(), "{log}");
    let dec = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(&shot).unwrap()));
    let mut r = dec.read_info().unwrap();
    let mut buf = vec![0; r.output_buffer_size()];
    let info = r.next_frame(&mut buf).unwrap();
    assert_eq!((info.width, info.height), (1400, 5000));
    let ch = info.color_type.samples();
    let px = &buf[..info.buffer_size()];
    let n = (info.width * info.height) as usize;
    let drawn = px
        .chunks(ch)
        .filter(|p| p.iter().take(3).any(|&v| v < 245))
        .count();
    let colours: std::collections::HashSet<&[u8]> = px.chunks(ch).map(|p| &p[..3]).collect();
    assert!(
        drawn as f64 > 0.03 * n as f64,
        "screenshot nearly blank: {drawn} of {n} pixels drawn"
    );
    assert!(
        colours.len() > 200,
        "screenshot has only {} colours",
        colours.len()
    );
}
