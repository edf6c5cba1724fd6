//! The launch time series of chosen designs (the `launches` table), one figure per launch
//! name: speed, tilt, slip, cavity efficiency, motor and engine power over time, one line
//! per design. Columns are read by name; a panel whose column the table lacks is left out.

use super::common::{axis_label, series_color, LinePanels, Named, Panel, Series};
use super::select::Chosen;
use super::table::{read_rows_for, Table};
use super::PlotError;
use std::path::Path;

/// Points of one line: (time, value where defined).
type Line = Vec<(f64, Option<f64>)>;

/// Panels: column, words, and whether the value only means something where the step's
/// cavity solve is `ok` (the table holds 0 elsewhere).
pub const LAUNCH_PANELS: &[(&str, &str, bool)] = &[
    ("speed_kmh", "vehicle speed", false),
    ("theta_deg", "roller tilt θ", false),
    ("cr", "global slip cr", true),
    ("cvt_efficiency", "cavity efficiency", true),
    ("motor_power", "motor power", false),
    ("engine_power", "engine power", false),
];

/// How a unit is shown: W and J in kilo, dimensionless fractions in percent.
pub fn display_unit(unit: &str) -> (f64, String) {
    match unit {
        "W" => (1e-3, "kW".into()),
        "J" => (1e-3, "kJ".into()),
        "-" => (100.0, "%".into()),
        u => (1.0, u.to_string()),
    }
}

/// Launch figures of the chosen designs; none when the sweep ran no launch. `designs` is
/// the designs table of `dir`.
pub fn launch_figures(
    dir: &Path,
    designs: &Table,
    chosen: &[Chosen],
) -> Result<Vec<Named<LinePanels>>, PlotError> {
    if !dir.join("launches").is_dir() || chosen.is_empty() {
        return Ok(Vec::new());
    }
    let keys: Vec<(String, Option<u64>)> = chosen.iter().map(|c| (c.id.clone(), c.index)).collect();
    let chunk = designs.meta("chunk_designs").and_then(|s| s.parse().ok());
    let mut cols: Vec<&str> = vec!["design_id", "launch", "time", "cavity_status"];
    cols.extend(LAUNCH_PANELS.iter().map(|p| p.0));
    let t = read_rows_for(dir, "launches", &keys, chunk, Some(&cols))?;
    if t.rows == 0 {
        return Ok(Vec::new());
    }
    let ids = t.text("design_id").unwrap_or(&[]);
    let launch = t.text("launch").unwrap_or(&[]);
    let time = t.require_num("time", "the launch figures")?;
    let status = t.text("cavity_status");
    let mut names: Vec<String> = launch.iter().flatten().cloned().collect();
    names.sort();
    names.dedup();
    let panels: Vec<(&str, &str, bool)> = LAUNCH_PANELS
        .iter()
        .copied()
        .filter(|(c, _, _)| t.num(c).is_some())
        .collect();
    let mut out = Vec::new();
    for name in &names {
        let mut series = Vec::new();
        // Per panel, per design: the line's points.
        let mut lines: Vec<Vec<Line>> = vec![Vec::new(); panels.len()];
        for (k, c) in chosen.iter().enumerate() {
            let mut rows: Vec<usize> = (0..t.rows)
                .filter(|&i| ids[i].as_deref() == Some(c.id.as_str()) && launch[i].as_deref() == Some(name))
                .collect();
            if rows.is_empty() {
                continue;
            }
            rows.sort_by(|&a, &b| time[a].unwrap_or(0.0).total_cmp(&time[b].unwrap_or(0.0)));
            series.push(Series {
                label: c.label(),
                color: series_color(k),
            });
            for (p, (col, _, ok_only)) in panels.iter().enumerate() {
                let v = t.num(col).unwrap_or(&[]);
                let (f, _) = display_unit(t.unit(col));
                lines[p].push(
                    rows.iter()
                        .filter_map(|&i| {
                            let ok = !ok_only || status.is_none_or(|s| s[i].as_deref() == Some("ok"));
                            Some((time[i]?, if ok { v[i].map(|x| x * f) } else { None }))
                        })
                        .collect(),
                );
            }
        }
        if series.is_empty() {
            continue;
        }
        let n = panels.len() as u32;
        out.push(Named {
            stem: format!("launch_{name}"),
            caption: format!(
                "Launch {name} of the top {} designs over time (slip and cavity efficiency only where \
                 the step's cavity solve is ok).",
                series.len()
            ),
            figure: LinePanels {
                title: format!("Launch {name}: the chosen designs"),
                x_desc: axis_label("time", t.unit("time")),
                series,
                panels: panels
                    .iter()
                    .zip(lines)
                    .map(|((col, words, _), lines)| Panel {
                        y_desc: axis_label(words, &display_unit(t.unit(col)).1),
                        lines,
                        ..Panel::default()
                    })
                    .collect(),
                size: (1100, 150 + 170 * n),
                ..LinePanels::default()
            },
        });
    }
    Ok(out)
}
