//! Speed profiles: the paper's constant-acceleration launch, a full-load launch, and a
//! speed-time table read from CSV, among them the standard drive cycles of `data/cycles/`
//! (embedded in the binary: [`Profile::cycle`]).

use super::VehicleError;
use crate::units::kmh_to_m_s;
use std::path::Path;

/// 100 km/h [m/s].
pub const KMH_100: f64 = kmh_to_m_s(100.0);

/// The standard drive cycles shipped in `data/cycles/` (1 Hz speed traces from NREL FASTSim,
/// Apache-2.0; see that folder's README, NOTICE and licence), embedded in the binary so a
/// `cycle:NAME` profile needs no file: (name, file, CSV text).
pub const CYCLES: [(&str, &str, &str); 4] = [
    (
        "wltc_3b",
        "data/cycles/wltc_3b.csv",
        include_str!("../../data/cycles/wltc_3b.csv"),
    ),
    (
        "udds",
        "data/cycles/udds.csv",
        include_str!("../../data/cycles/udds.csv"),
    ),
    (
        "hwfet",
        "data/cycles/hwfet.csv",
        include_str!("../../data/cycles/hwfet.csv"),
    ),
    (
        "us06",
        "data/cycles/us06.csv",
        include_str!("../../data/cycles/us06.csv"),
    ),
];

/// How the vehicle speed is set over time.
#[derive(Debug, Clone, PartialEq)]
pub enum Profile {
    /// Constant acceleration from rest to `final_speed` [m/s] in `duration` [s]; the paper's
    /// launch is 0 → 27.8 m/s in 25 s ([`Profile::paper`]).
    ConstantAcceleration { final_speed: f64, duration: f64 },
    /// Engine at full load on its maximum-power speed and the motor at its available torque,
    /// from rest until `target_speed` [m/s] (or `max_duration` [s]); reports the time to it.
    FullLoad { target_speed: f64, max_duration: f64 },
    /// Piecewise-linear speed [m/s] over time [s] (strictly increasing times from 0).
    Table { times: Vec<f64>, speeds: Vec<f64> },
}

impl Profile {
    /// The paper's launch: 0 → 27.8 m/s in 25 s.
    pub fn paper() -> Profile {
        Profile::ConstantAcceleration {
            final_speed: 27.8,
            duration: 25.0,
        }
    }

    /// Full-load launch to 100 km/h, at most 60 s.
    pub fn full_load() -> Profile {
        Profile::FullLoad {
            target_speed: KMH_100,
            max_duration: 60.0,
        }
    }

    /// A standard drive cycle by name (`wltc_3b`, `udds`, `hwfet`, `us06`: [`CYCLES`]) as a
    /// speed-time table.
    pub fn cycle(name: &str) -> Result<Profile, VehicleError> {
        let (_, file, text) = CYCLES.iter().find(|(n, _, _)| *n == name).ok_or_else(|| {
            let names: Vec<&str> = CYCLES.iter().map(|(n, _, _)| *n).collect();
            VehicleError::Profile(format!(
                "no drive cycle `{name}`: allowed names are {}",
                names.join(", ")
            ))
        })?;
        Self::from_csv_str(text, file)
    }

    /// Distance [m] of a prescribed profile: the trapezoidal integral of its speed (exact for
    /// a table's piecewise-linear speed); `None` for the full-load launch.
    pub fn distance(&self) -> Option<f64> {
        match self {
            Profile::ConstantAcceleration {
                final_speed,
                duration,
            } => Some(0.5 * final_speed * duration),
            Profile::FullLoad { .. } => None,
            Profile::Table { times, speeds } => Some(
                times
                    .windows(2)
                    .zip(speeds.windows(2))
                    .map(|(t, v)| 0.5 * (v[0] + v[1]) * (t[1] - t[0]))
                    .sum(),
            ),
        }
    }

    /// Short name for outputs.
    pub fn name(&self) -> &'static str {
        match self {
            Profile::ConstantAcceleration { .. } => "constant_acceleration",
            Profile::FullLoad { .. } => "full_load",
            Profile::Table { .. } => "table",
        }
    }

    /// Whether the prescribed speed ever falls (a trace that brakes: a drive cycle, a CSV
    /// table with decelerations).
    pub fn brakes(&self) -> bool {
        match self {
            Profile::Table { speeds, .. } => speeds.windows(2).any(|v| v[1] < v[0]),
            _ => false,
        }
    }

    /// Whether the speed is prescribed (false: the full-load launch computes it).
    pub fn is_prescribed(&self) -> bool {
        !matches!(self, Profile::FullLoad { .. })
    }

    /// End time [s] of a prescribed profile, or the full-load launch's time cap.
    pub fn duration(&self) -> f64 {
        match self {
            Profile::ConstantAcceleration { duration, .. } => *duration,
            Profile::FullLoad { max_duration, .. } => *max_duration,
            Profile::Table { times, .. } => times.last().copied().unwrap_or(0.0),
        }
    }

    /// Prescribed speed [m/s] and acceleration [m/s²] at time `t` (the acceleration of the
    /// segment that ends at or after `t`, so a step starting at a knot uses the next segment).
    pub fn speed_accel(&self, t: f64) -> (f64, f64) {
        match self {
            Profile::ConstantAcceleration {
                final_speed,
                duration,
            } => {
                let a = final_speed / duration;
                if t < *duration {
                    (a * t, a)
                } else {
                    (*final_speed, 0.0)
                }
            }
            Profile::FullLoad { .. } => (0.0, 0.0),
            Profile::Table { times, speeds } => {
                let n = times.len();
                if t >= times[n - 1] {
                    return (speeds[n - 1], 0.0);
                }
                let i = times.partition_point(|&x| x <= t).clamp(1, n - 1);
                let a = (speeds[i] - speeds[i - 1]) / (times[i] - times[i - 1]);
                (speeds[i - 1] + a * (t - times[i - 1]), a)
            }
        }
    }

    /// Check the parameters.
    pub fn validate(&self) -> Result<(), VehicleError> {
        let bad = |s: String| Err(VehicleError::Profile(s));
        match self {
            Profile::ConstantAcceleration {
                final_speed,
                duration,
            } => {
                if !(final_speed.is_finite() && *final_speed > 0.0 && *final_speed < 150.0) {
                    return bad(format!(
                        "final speed {final_speed} m/s: allowed range (0, 150) m/s"
                    ));
                }
                if !(duration.is_finite() && *duration > 0.0 && *duration <= 3600.0) {
                    return bad(format!("duration {duration} s: allowed range (0, 3600] s"));
                }
            }
            Profile::FullLoad {
                target_speed,
                max_duration,
            } => {
                if !(target_speed.is_finite() && *target_speed > 0.0 && *target_speed < 150.0) {
                    return bad(format!(
                        "target speed {target_speed} m/s: allowed range (0, 150) m/s"
                    ));
                }
                if !(max_duration.is_finite() && *max_duration > 0.0 && *max_duration <= 600.0) {
                    return bad(format!(
                        "maximum duration {max_duration} s: allowed range (0, 600] s"
                    ));
                }
            }
            Profile::Table { times, speeds } => {
                if times.len() < 2 || times.len() != speeds.len() {
                    return bad(format!(
                        "table needs ≥ 2 rows of equal length ({} times, {} speeds)",
                        times.len(),
                        speeds.len()
                    ));
                }
                if times[0] != 0.0 {
                    return bad(format!("table must start at time 0 s (starts at {} s)", times[0]));
                }
                if times.windows(2).any(|w| w[1].is_nan() || w[1] <= w[0])
                    || times.iter().any(|t| !t.is_finite())
                {
                    return bad("table times must increase strictly".into());
                }
                if let Some(v) = speeds
                    .iter()
                    .find(|v| !(v.is_finite() && **v >= 0.0 && **v < 150.0))
                {
                    return bad(format!("table speed {v} m/s: allowed range [0, 150) m/s"));
                }
            }
        }
        Ok(())
    }

    /// Read a speed-time table: CSV with a header naming `time_s` and one of `speed_mps`,
    /// `speed_kmh` (comma separated; `#` lines are comments). FASTSim's cycle columns are
    /// read as well: `cycSecs` for `time_s`, `cycMps` for `speed_mps`; a `cycGrade` column
    /// must be 0 (road grade is not modelled) and `cycRoadType` is ignored.
    /// Bytes that are not UTF-8 are an error at their line, column and byte offset.
    pub fn from_csv(path: &Path) -> Result<Profile, VehicleError> {
        let text = crate::fields::read_text(path)?;
        Self::from_csv_str(&text, &path.display().to_string())
    }

    /// [`Profile::from_csv`] on text; `origin` names the file in errors, with the line
    /// (numbered from 1) of the header or row at fault.
    pub fn from_csv_str(text: &str, origin: &str) -> Result<Profile, VehicleError> {
        let err = |line: usize, reason: String| VehicleError::ProfileCsv {
            file: origin.to_string(),
            line,
            reason,
        };
        let mut lines = text
            .lines()
            .enumerate()
            .map(|(i, l)| (i + 1, l.trim()))
            .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'));
        let (hline, header) = lines.next().ok_or_else(|| err(1, "empty file".into()))?;
        let cols: Vec<&str> = header.split(',').map(|s| s.trim()).collect();
        let only = |name: &str| -> Result<Option<usize>, VehicleError> {
            let mut at = cols
                .iter()
                .enumerate()
                .filter(|(_, c)| **c == name)
                .map(|(i, _)| i);
            let first = at.next();
            if at.next().is_some() {
                return Err(err(hline, format!("header {header:?} names `{name}` twice")));
            }
            Ok(first)
        };
        let either = |a: &str, b: &str| -> Result<Option<usize>, VehicleError> {
            match (only(a)?, only(b)?) {
                (Some(_), Some(_)) => Err(err(
                    hline,
                    format!("header {header:?} names both `{a}` and `{b}`"),
                )),
                (x, y) => Ok(x.or(y)),
            }
        };
        let ti = either("time_s", "cycSecs")?.ok_or_else(|| {
            err(
                hline,
                format!("header {header:?} has no `time_s` (or `cycSecs`) column"),
            )
        })?;
        let grade = only("cycGrade")?;
        let (vi, to_si, allowed) = match (either("speed_mps", "cycMps")?, only("speed_kmh")?) {
            (Some(i), None) => (i, (|v| v) as fn(f64) -> f64, "[0, 150) m/s"),
            (None, Some(i)) => (i, kmh_to_m_s as fn(f64) -> f64, "[0, 540) km/h"),
            (Some(_), Some(_)) => {
                return Err(err(
                    hline,
                    format!("header {header:?} has both `speed_mps` and `speed_kmh`: give one speed column"),
                ))
            }
            (None, None) => {
                return Err(err(
                    hline,
                    format!("header {header:?} has no `speed_mps` or `speed_kmh` column"),
                ))
            }
        };
        let (mut times, mut speeds) = (Vec::new(), Vec::new());
        let mut last_line = hline;
        for (ln, l) in lines {
            let f: Vec<&str> = l.split(',').map(|s| s.trim()).collect();
            let get = |i: usize, name: &str| -> Result<f64, VehicleError> {
                let s = f
                    .get(i)
                    .ok_or_else(|| err(ln, format!("missing `{name}` field")))?;
                s.parse::<f64>()
                    .map_err(|_| err(ln, format!("`{name}` = {s:?} is not a number")))
            };
            let t = get(ti, cols[ti])?;
            let given = get(vi, cols[vi])?;
            if f.len() != cols.len() {
                return Err(err(
                    ln,
                    format!(
                        "{} fields where the header has {} (a gap in the row?)",
                        f.len(),
                        cols.len()
                    ),
                ));
            }
            if let Some(g) = grade {
                let grade = get(g, "cycGrade")?;
                if grade != 0.0 {
                    return Err(err(
                        ln,
                        format!("`cycGrade` = {grade}: road grade is not modelled (allowed: 0)"),
                    ));
                }
            }
            let v = to_si(given);
            match times.last() {
                None if t != 0.0 => {
                    return Err(err(
                        ln,
                        format!("`{}` = {t}: the table must start at 0 s", cols[ti]),
                    ))
                }
                Some(&prev) if !(t.is_finite() && t > prev) => {
                    return Err(err(
                        ln,
                        format!(
                            "`{}` = {t}: times must increase strictly (previous row {prev} s)",
                            cols[ti]
                        ),
                    ))
                }
                _ => {}
            }
            if !(v.is_finite() && (0.0..150.0).contains(&v)) {
                return Err(err(
                    ln,
                    format!("`{}` = {given} ({v} m/s): allowed range {allowed}", cols[vi]),
                ));
            }
            times.push(t);
            speeds.push(v);
            last_line = ln;
        }
        let p = Profile::Table { times, speeds };
        // What a row cannot show (too few rows) is reported at the last line read.
        p.validate().map_err(|e| err(last_line, e.to_string()))?;
        Ok(p)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_profile() {
        let p = Profile::paper();
        let (v, a) = p.speed_accel(12.5);
        assert!((v - 13.9).abs() < 1e-12 && (a - 1.112).abs() < 1e-12);
    }

    #[test]
    fn csv_table_reads_and_rejects() {
        let p = Profile::from_csv_str("# cycle\ntime_s,speed_kmh\n0,0\n10,36\n20,36\n", "c.csv").unwrap();
        let (v, a) = p.speed_accel(5.0);
        assert!((v - 5.0).abs() < 1e-12 && (a - 1.0).abs() < 1e-12);
        let e = Profile::from_csv_str("time_s,speed_mps\n0,0\n1,x\n", "c.csv")
            .unwrap_err()
            .to_string();
        assert!(e.contains("c.csv:3") && e.contains("speed_mps"), "{e}");
        let e = Profile::from_csv_str("t,v\n0,0\n", "c.csv")
            .unwrap_err()
            .to_string();
        assert!(e.contains("time_s"), "{e}");
    }

    #[test]
    fn csv_errors_name_lines_from_one_and_refuse_two_speed_columns() {
        let cases = [
            ("time_s,speed_mps,speed_kmh\n0,0,0\n1,1,3.6\n", "c.csv:1:", "both"),
            ("time_s,speed_mps\n0,0\n", "c.csv:2:", "≥ 2 rows"),
            (
                "# c\n\ntime_s,speed_mps\n0,0\n5,1\n5,2\n",
                "c.csv:6:",
                "increase strictly",
            ),
            ("time_s,speed_mps\n1,0\n5,1\n", "c.csv:2:", "start at 0"),
            ("time_s,speed_kmh\n0,0\n5,600\n", "c.csv:3:", "[0, 540) km/h"),
            ("time_s,time_s,speed_mps\n0,0,0\n", "c.csv:1:", "twice"),
            ("", "c.csv:1:", "empty"),
        ];
        for (text, at, why) in cases {
            let e = Profile::from_csv_str(text, "c.csv").unwrap_err().to_string();
            assert!(e.contains(at) && e.contains(why), "{text:?}: {e}");
            assert!(!e.contains(":0:"), "{e}");
        }
    }
}
