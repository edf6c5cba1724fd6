//! Sweep files (TOML): a base design and vehicle, the axes to vary, an optional sample and
//! the operating grid of the maps. Everything is checked here, before any work, and every
//! error names the file, line, column, field and the allowed values (spans from
//! `toml::de::DeTable`).
//!
//! ```toml
//! name = "example"
//! base_file = "my_design.toml"      # optional, relative to this file; default Table 3
//! [base]                            # optional partial overrides of the base design
//! geometry.cavity_radius = 0.040
//! lubricant = "table3"              # a preset name ...
//! [vehicle]                         # optional: powertrain parameters carried per design
//! placement = "p3_driveshaft"       # none | p1_engine | p2_cvt_input | p3_driveshaft | p4_wheels
//! motor = { power = 14400.0, max_speed_rpm = 900.0, lambda = 4.0 }
//! cavity = "map"                    # the launches' cavity model: map (default) | exact
//! [axes]                            # product of the discrete axes (last varies fastest)
//! "geometry.cavity_radius" = { linear = [0.035, 0.045], count = 5 }
//! "geometry.half_cone_angle_deg" = [55.0, 60.0, 65.0]
//! "cam.preload" = { log = [10.0, 1000.0], count = 3 }
//! "lubricant.zeta" = { sample = [0.05, 0.1] }   # sampled (needs [sample])
//! lubricant = ["table3", "mineral_oil_100c"]
//! placement = ["none", "p4_wheels"]
//! [sample]
//! method = "lhs"                    # or "sobol"
//! count = 64
//! seed = 1
//! [grid]
//! theta_deg = { linear = [-30.0, 30.0], count = 7 }   # or ratio = [...] (ideal ratio Y_E/Y_S)
//! input_torque = [20.0, 50.0]       # N·m into one cavity
//! input_speed_rpm = [2000.0]        # or input_speed [rad/s]
//! ```

use crate::design::{self, Design, FieldRange, Lubricant, RollerRollingRadius};
use std::ops::Range;
use std::path::{Path, PathBuf};
use toml::de::{DeTable, DeValue};
use toml::Spanned;

/// Designs beyond which a sweep needs an explicit `--limit`.
pub const MAX_DESIGNS_WITHOUT_LIMIT: u64 = 1_000_000;

/// Sobol points supported by the sampler (sobol_burley's sequence length).
pub const MAX_SOBOL_COUNT: u64 = 1 << 16;

#[derive(Debug, thiserror::Error)]
pub enum SpecError {
    #[error("{file}: cannot read: {source}")]
    Io {
        file: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{file}:{line}:{column}: field `{field}`: {message}")]
    At {
        file: String,
        line: usize,
        column: usize,
        field: String,
        message: String,
    },
    #[error("{file}: {message}")]
    Whole { file: String, message: String },
}

/// Where a hybrid's electric motor sits: the vehicle module's placement.
pub use crate::vehicle::Placement;

/// Powertrain parameters carried per design (SI: W, rad/s); the sweep's launches use them
/// with the default vehicle (`data/vehicle.toml`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Powertrain {
    /// Motor rated power P [W].
    pub motor_power: f64,
    /// Motor maximum speed ω_max [rad/s].
    pub motor_max_speed: f64,
    /// Field-weakening ratio λ = ω_max / ω_base [-].
    pub motor_lambda: f64,
    pub placement: Placement,
}

impl Default for Powertrain {
    /// The paper's motor: 14.4 kW, 900 rpm, λ = 4; no motor fitted.
    fn default() -> Self {
        Powertrain {
            motor_power: 14_400.0,
            motor_max_speed: 900.0 * RPM,
            motor_lambda: 4.0,
            placement: Placement::None,
        }
    }
}

/// rad/s per rpm.
pub const RPM: f64 = std::f64::consts::PI / 30.0;

/// Launch profiles a sweep may ask for: `paper_25s` (0 → 27.8 m/s in 25 s) and
/// `full_load_100kmh` (full load from rest to 100 km/h, at most 60 s).
pub const LAUNCHES: &[&str] = &["paper_25s", "full_load_100kmh"];

/// The speed profile of a launch name of [`LAUNCHES`].
pub fn launch_profile(name: &str) -> Option<crate::vehicle::Profile> {
    LAUNCHES
        .contains(&name)
        .then(|| name.parse::<crate::vehicle::launch::LaunchName>().ok())
        .flatten()
        .map(|l| l.profile())
}

/// Default launch time step [s] (`[vehicle] dt`).
pub const DEFAULT_LAUNCH_DT: f64 = 0.1;
const LAUNCH_DT: FieldRange = range("vehicle.dt", "s", 1e-3, 1.0);

const MOTOR_POWER: FieldRange = range("motor.power", "W", 0.0, 1e6);
const MOTOR_MAX_SPEED_RPM: FieldRange = range("motor.max_speed_rpm", "rpm", 1.0, 30_000.0);
const MOTOR_LAMBDA: FieldRange = range("motor.lambda", "-", 1.0, 20.0);
const GRID_THETA_DEG: FieldRange = range("grid.theta_deg", "deg", -80.0, 80.0);
const GRID_RATIO: FieldRange = range("grid.ratio", "-", 1e-3, 1e3);
const GRID_TORQUE: FieldRange = range("grid.input_torque", "N·m", 0.0, 1e5);
const GRID_SPEED: FieldRange = range("grid.input_speed", "rad/s", 1e-3, 1e5);
const GRID_SPEED_RPM: FieldRange = range("grid.input_speed_rpm", "rpm", 1e-2, 1e6);

const fn range(field: &'static str, unit: &'static str, lo: f64, hi: f64) -> FieldRange {
    FieldRange {
        field,
        unit,
        lo,
        lo_open: false,
        hi,
        hi_open: false,
    }
}

/// What an axis sets.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Target {
    /// A numeric design field by its TOML path (see `design::RANGES`).
    Field(&'static str),
    /// A named lubricant preset (`Lubricant::PRESETS`), applied before numeric fields.
    Lubricant,
    /// `geometry.roller_rolling_radius`: "exact" or "paper".
    RollerRollingRadius,
    Placement,
    MotorPower,
    MotorMaxSpeedRpm,
    MotorLambda,
}

impl Target {
    /// True for parameters that do not change the cavity (powertrain only).
    pub fn is_powertrain(self) -> bool {
        matches!(
            self,
            Target::Placement | Target::MotorPower | Target::MotorMaxSpeedRpm | Target::MotorLambda
        )
    }
}

#[derive(Debug, Clone, PartialEq)]
pub enum Values {
    Num(Vec<f64>),
    Label(Vec<String>),
}

impl Values {
    pub fn len(&self) -> usize {
        match self {
            Values::Num(v) => v.len(),
            Values::Label(v) => v.len(),
        }
    }
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// A discrete axis of the product.
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    pub key: String,
    pub target: Target,
    pub values: Values,
}

/// An axis whose values the sampler draws within [lo, hi] (log-uniform if `log`).
#[derive(Debug, Clone, PartialEq)]
pub struct SampledAxis {
    pub key: String,
    pub target: Target,
    pub lo: f64,
    pub hi: f64,
    pub log: bool,
    pub integer: bool,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SampleMethod {
    LatinHypercube,
    Sobol,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SampleSpec {
    pub method: SampleMethod,
    pub count: u64,
    pub seed: u64,
}

/// The tilt axis of the maps: tilt angles, or ideal ratios Y_E/Y_S turned into a tilt per
/// design.
#[derive(Debug, Clone, PartialEq)]
pub enum Angle {
    /// θ [rad].
    Theta(Vec<f64>),
    /// Target ideal ratio Y_E/Y_S [-].
    Ratio(Vec<f64>),
}

/// Operating grid of every design's map: tilt × input torque × input speed (speed fastest).
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    pub angle: Angle,
    /// Torque into one cavity [N·m].
    pub torques: Vec<f64>,
    /// Input disk speed [rad/s].
    pub speeds: Vec<f64>,
}

impl Grid {
    pub fn points(&self) -> usize {
        let a = match &self.angle {
            Angle::Theta(v) | Angle::Ratio(v) => v.len(),
        };
        a * self.torques.len() * self.speeds.len()
    }
}

/// A parsed and checked sweep.
#[derive(Debug, Clone)]
pub struct SweepSpec {
    /// The file as given (or "built-in default").
    pub file: String,
    /// The sweep file's text (goes into every Parquet file's metadata).
    pub text: String,
    pub name: String,
    pub base: Design,
    pub base_powertrain: Powertrain,
    /// Launch profiles asked for (see [`LAUNCHES`]).
    pub launches: Vec<String>,
    /// Launch time step [s].
    pub launch_dt: f64,
    /// The launches' cavity model (`[vehicle] cavity`, default map).
    pub launch_cavity: crate::vehicle::launch::CavityModel,
    /// Discrete axes in iteration order: cavity axes first, powertrain axes last; the last
    /// varies fastest.
    pub axes: Vec<Axis>,
    pub sampled: Vec<SampledAxis>,
    pub sample: Option<SampleSpec>,
    pub grid: Grid,
    /// Product of the discrete axes' lengths.
    pub discrete_count: u64,
    /// Designs in the sweep: discrete_count × sample count.
    pub total: u64,
}

struct Ctx<'a> {
    file: String,
    text: &'a str,
}

fn line_col(text: &str, at: usize) -> (usize, usize) {
    let at = at.min(text.len());
    let before = &text[..at];
    let line = before.matches('\n').count() + 1;
    let column = before.rfind('\n').map_or(at, |i| at - i - 1) + 1;
    (line, column)
}

impl Ctx<'_> {
    fn err(&self, span: Range<usize>, field: &str, message: impl Into<String>) -> SpecError {
        let (line, column) = line_col(self.text, span.start);
        SpecError::At {
            file: self.file.clone(),
            line,
            column,
            field: field.to_string(),
            message: message.into(),
        }
    }
    fn whole(&self, message: impl Into<String>) -> SpecError {
        SpecError::Whole {
            file: self.file.clone(),
            message: message.into(),
        }
    }
}

type SV<'i> = Spanned<DeValue<'i>>;

fn number(v: &DeValue) -> Option<f64> {
    match v {
        DeValue::Integer(i) => {
            let s = i.as_str().replace('_', "");
            let (neg, digits) = match s.strip_prefix('-') {
                Some(d) => (true, d.to_string()),
                None => (false, s.trim_start_matches('+').to_string()),
            };
            let digits = digits
                .trim_start_matches("0x")
                .trim_start_matches("0o")
                .trim_start_matches("0b");
            let m = i64::from_str_radix(digits, i.radix()).ok()? as f64;
            Some(if neg { -m } else { m })
        }
        DeValue::Float(f) => f.as_str().replace('_', "").parse::<f64>().ok(),
        _ => None,
    }
}

fn type_name(v: &DeValue) -> &'static str {
    v.type_str()
}

fn allowed_paths() -> String {
    let mut s: Vec<String> = design::RANGES.iter().map(|r| r.field.to_string()).collect();
    s.extend(
        [
            "lubricant (preset name)",
            "geometry.roller_rolling_radius",
            "placement",
            "motor.power",
            "motor.max_speed_rpm",
            "motor.lambda",
        ]
        .iter()
        .map(|x| x.to_string()),
    );
    s.join(", ")
}

/// Resolve an axis key to its target and (for numeric targets) its admissible range.
fn resolve_target(key: &str) -> Option<(Target, Option<FieldRange>)> {
    if let Some(r) = design::range_of(key) {
        return Some((Target::Field(r.field), Some(*r)));
    }
    Some(match key {
        "lubricant" => (Target::Lubricant, None),
        "geometry.roller_rolling_radius" => (Target::RollerRollingRadius, None),
        "placement" => (Target::Placement, None),
        "motor.power" => (Target::MotorPower, Some(MOTOR_POWER)),
        "motor.max_speed_rpm" => (Target::MotorMaxSpeedRpm, Some(MOTOR_MAX_SPEED_RPM)),
        "motor.lambda" => (Target::MotorLambda, Some(MOTOR_LAMBDA)),
        _ => return None,
    })
}

fn is_integer_field(key: &str) -> bool {
    matches!(key, "rollers_per_cavity" | "cavities")
}

fn label_allowed(target: Target) -> Vec<&'static str> {
    match target {
        Target::Lubricant => Lubricant::PRESETS.to_vec(),
        Target::RollerRollingRadius => vec!["exact", "paper"],
        Target::Placement => Placement::ALL.iter().map(|p| p.as_str()).collect(),
        _ => vec![],
    }
}

/// A numeric value spec: discrete values, or a sampled range.
enum NumSpec {
    Discrete(Vec<f64>),
    Sampled { lo: f64, hi: f64, log: bool },
}

const SPEC_KEYS: &[&str] = &["linear", "log", "count", "sample", "sample_log"];

fn is_axis_spec_table(t: &DeTable) -> bool {
    t.keys().any(|k| SPEC_KEYS.contains(&k.get_ref().as_ref()))
}

fn check_value(
    ctx: &Ctx,
    span: Range<usize>,
    key: &str,
    v: f64,
    range: &FieldRange,
    integer: bool,
) -> Result<(), SpecError> {
    if !range.contains(v) {
        return Err(ctx.err(
            span,
            key,
            format!("value {v} is outside the admissible range {}", range.describe()),
        ));
    }
    if integer && v.fract() != 0.0 {
        return Err(ctx.err(
            span,
            key,
            format!("value {v} must be a whole number in {}", range.describe()),
        ));
    }
    Ok(())
}

fn pair(ctx: &Ctx, key: &str, v: &SV, what: &str) -> Result<(f64, f64), SpecError> {
    let arr = v.get_ref().as_array().ok_or_else(|| {
        ctx.err(
            v.span(),
            key,
            format!(
                "`{what}` must be an array [lo, hi], found {}",
                type_name(v.get_ref())
            ),
        )
    })?;
    if arr.len() != 2 {
        return Err(ctx.err(
            v.span(),
            key,
            format!(
                "`{what}` must be [lo, hi] (2 numbers), found {} values",
                arr.len()
            ),
        ));
    }
    let mut out = [0.0; 2];
    for (o, x) in out.iter_mut().zip(arr.iter()) {
        *o = number(x.get_ref()).ok_or_else(|| {
            ctx.err(
                x.span(),
                key,
                format!(
                    "`{what}` bounds must be numbers, found {}",
                    type_name(x.get_ref())
                ),
            )
        })?;
    }
    Ok((out[0], out[1]))
}

fn parse_num(
    ctx: &Ctx,
    key: &str,
    v: &SV,
    range: &FieldRange,
    integer: bool,
    allow_sample: bool,
) -> Result<NumSpec, SpecError> {
    let forms = if allow_sample {
        "a list of numbers, { linear = [lo, hi], count = n }, { log = [lo, hi], count = n }, \
         { sample = [lo, hi] } or { sample_log = [lo, hi] }"
    } else {
        "a list of numbers, { linear = [lo, hi], count = n } or { log = [lo, hi], count = n }"
    };
    match v.get_ref() {
        DeValue::Array(arr) => {
            if arr.is_empty() {
                return Err(ctx.err(
                    v.span(),
                    key,
                    format!("empty list: give at least one value in {}", range.describe()),
                ));
            }
            let mut out = Vec::with_capacity(arr.len());
            for x in arr.iter() {
                let n = number(x.get_ref()).ok_or_else(|| {
                    ctx.err(
                        x.span(),
                        key,
                        format!(
                            "expected a number in {}, found {}",
                            range.describe(),
                            type_name(x.get_ref())
                        ),
                    )
                })?;
                check_value(ctx, x.span(), key, n, range, integer)?;
                out.push(n);
            }
            Ok(NumSpec::Discrete(out))
        }
        DeValue::Table(t) => {
            for (k, _) in t.iter() {
                if !SPEC_KEYS.contains(&k.get_ref().as_ref()) {
                    return Err(ctx.err(
                        k.span(),
                        key,
                        format!(
                            "unknown key `{}` in a range: allowed keys are {}",
                            k.get_ref(),
                            SPEC_KEYS.join(", ")
                        ),
                    ));
                }
            }
            let kinds: Vec<&str> = ["linear", "log", "sample", "sample_log"]
                .into_iter()
                .filter(|k| t.get(*k).is_some())
                .collect();
            if kinds.len() != 1 {
                return Err(ctx.err(
                    v.span(),
                    key,
                    format!("a range needs exactly one of linear, log, sample, sample_log; expected {forms}"),
                ));
            }
            let kind = kinds[0];
            let spec = t.get(kind).expect("checked above");
            let (lo, hi) = pair(ctx, key, spec, kind)?;
            check_value(ctx, spec.span(), key, lo, range, false)?;
            check_value(ctx, spec.span(), key, hi, range, false)?;
            let log = kind == "log" || kind == "sample_log";
            if log && (lo <= 0.0 || hi <= 0.0) {
                return Err(ctx.err(spec.span(), key, "log ranges need lo > 0 and hi > 0"));
            }
            if kind.starts_with("sample") {
                if !allow_sample {
                    return Err(ctx.err(v.span(), key, format!("not sampled here; expected {forms}")));
                }
                if t.get("count").is_some() {
                    return Err(ctx.err(
                        v.span(),
                        key,
                        "sampled ranges take no `count`: the count is [sample].count",
                    ));
                }
                if lo >= hi {
                    return Err(ctx.err(
                        spec.span(),
                        key,
                        format!("empty range [{lo}, {hi}]: need lo < hi"),
                    ));
                }
                return Ok(NumSpec::Sampled { lo, hi, log });
            }
            let c = t
                .get("count")
                .ok_or_else(|| ctx.err(v.span(), key, format!("`{kind}` needs `count = n` (n ≥ 1)")))?;
            let count = match c.get_ref() {
                DeValue::Integer(_) => number(c.get_ref()).unwrap_or(-1.0),
                other => {
                    return Err(ctx.err(
                        c.span(),
                        key,
                        format!("`count` must be an integer ≥ 1, found {}", type_name(other)),
                    ))
                }
            };
            if count < 1.0 {
                return Err(ctx.err(
                    c.span(),
                    key,
                    format!("empty range: count = {count}, need count ≥ 1"),
                ));
            }
            if count > 1.0 && lo == hi {
                return Err(ctx.err(
                    spec.span(),
                    key,
                    format!("empty range [{lo}, {hi}] with count = {count}: need lo ≠ hi"),
                ));
            }
            if count > 1e7 {
                return Err(ctx.err(c.span(), key, "count above 10,000,000 values on one axis"));
            }
            let n = count as usize;
            let vals: Vec<f64> = (0..n)
                .map(|i| {
                    let f = if n == 1 { 0.0 } else { i as f64 / (n - 1) as f64 };
                    let x = if log {
                        (lo.ln() + f * (hi.ln() - lo.ln())).exp()
                    } else {
                        lo + f * (hi - lo)
                    };
                    // End points exactly as written (exp/ln round-off).
                    if i == 0 {
                        lo
                    } else if i + 1 == n {
                        hi
                    } else if integer {
                        x.round()
                    } else {
                        x
                    }
                })
                .collect();
            if integer {
                for x in &vals {
                    check_value(ctx, spec.span(), key, *x, range, true)?;
                }
                let mut d = vals.clone();
                d.dedup();
                if d.len() != vals.len() {
                    return Err(ctx.err(
                        spec.span(),
                        key,
                        format!("count = {n} repeats whole numbers in [{lo}, {hi}]; list the values instead"),
                    ));
                }
            }
            Ok(NumSpec::Discrete(vals))
        }
        other => Err(ctx.err(
            v.span(),
            key,
            format!(
                "wrong type {}: expected {forms}, within {}",
                type_name(other),
                range.describe()
            ),
        )),
    }
}

fn parse_labels(ctx: &Ctx, key: &str, target: Target, v: &SV) -> Result<Vec<String>, SpecError> {
    let allowed = label_allowed(target);
    let list = || {
        allowed
            .iter()
            .map(|a| format!("\"{a}\""))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let one = |x: &SV| -> Result<String, SpecError> {
        let s = x.get_ref().as_str().ok_or_else(|| {
            ctx.err(
                x.span(),
                key,
                format!(
                    "wrong type {}: expected a string, one of {}",
                    type_name(x.get_ref()),
                    list()
                ),
            )
        })?;
        if !allowed.contains(&s) {
            return Err(ctx.err(
                x.span(),
                key,
                format!("unknown value \"{s}\": allowed values are {}", list()),
            ));
        }
        Ok(s.to_string())
    };
    match v.get_ref() {
        DeValue::Array(arr) => {
            if arr.is_empty() {
                return Err(ctx.err(
                    v.span(),
                    key,
                    format!("empty list: allowed values are {}", list()),
                ));
            }
            arr.iter().map(one).collect()
        }
        DeValue::String(_) => Ok(vec![one(v)?]),
        other => Err(ctx.err(
            v.span(),
            key,
            format!(
                "wrong type {}: expected a list of strings from {}",
                type_name(other),
                list()
            ),
        )),
    }
}

/// Walk a table, yielding dotted leaf keys; tables that look like range specs are leaves.
fn flatten<'a, 'i>(
    t: &'a DeTable<'i>,
    prefix: &str,
    out: &mut Vec<(String, Range<usize>, &'a SV<'i>)>,
    stop_at_spec: bool,
) {
    for (k, v) in t.iter() {
        let key = if prefix.is_empty() {
            k.get_ref().to_string()
        } else {
            format!("{prefix}.{}", k.get_ref())
        };
        match v.get_ref() {
            DeValue::Table(inner) if !(stop_at_spec && is_axis_spec_table(inner)) => {
                flatten(inner, &key, out, stop_at_spec)
            }
            _ => out.push((key, k.span(), v)),
        }
    }
}

fn apply_label(design: &mut Design, pt: &mut Powertrain, target: Target, s: &str) {
    match target {
        Target::Lubricant => {
            if let Some(l) = Lubricant::preset(s) {
                design.lubricant = l;
            }
        }
        Target::RollerRollingRadius => {
            if let Ok(r) = s.parse::<RollerRollingRadius>() {
                design.geometry.roller_rolling_radius = r;
            }
        }
        Target::Placement => {
            if let Ok(p) = s.parse::<Placement>() {
                pt.placement = p;
            }
        }
        _ => {}
    }
}

/// Set a numeric target on a design / powertrain (SI conversion of `max_speed_rpm`).
pub fn apply_num(design: &mut Design, pt: &mut Powertrain, target: Target, v: f64) {
    match target {
        Target::Field(path) => {
            design.set_field(path, v);
        }
        Target::MotorPower => pt.motor_power = v,
        Target::MotorMaxSpeedRpm => pt.motor_max_speed = v * RPM,
        Target::MotorLambda => pt.motor_lambda = v,
        _ => {}
    }
}

/// Set a label target on a design / powertrain.
pub fn apply_str(design: &mut Design, pt: &mut Powertrain, target: Target, s: &str) {
    apply_label(design, pt, target, s)
}

const TOP_KEYS: &[&str] = &[
    "name",
    "description",
    "base_file",
    "base",
    "vehicle",
    "axes",
    "sample",
    "grid",
];

impl SweepSpec {
    /// Load and check a sweep file.
    pub fn load(path: &Path) -> Result<SweepSpec, SpecError> {
        let text = std::fs::read_to_string(path).map_err(|e| SpecError::Io {
            file: path.to_path_buf(),
            source: e,
        })?;
        Self::parse(&text, &path.display().to_string(), path.parent())
    }

    /// Parse and check sweep text; `file` names it in errors, `dir` resolves `base_file`.
    pub fn parse(text: &str, file: &str, dir: Option<&Path>) -> Result<SweepSpec, SpecError> {
        let ctx = Ctx {
            file: file.to_string(),
            text,
        };
        let doc = DeTable::parse(text).map_err(|e| {
            let span = e.span().unwrap_or(0..0);
            let msg = e.message().to_string();
            ctx.err(span, "(syntax)", format!("TOML syntax error: {msg}"))
        })?;
        let doc = doc.get_ref();
        for (k, _) in doc.iter() {
            if !TOP_KEYS.contains(&k.get_ref().as_ref()) {
                return Err(ctx.err(
                    k.span(),
                    k.get_ref(),
                    format!("unknown top-level key: allowed keys are {}", TOP_KEYS.join(", ")),
                ));
            }
        }
        let get_str = |k: &str| -> Result<Option<String>, SpecError> {
            match doc.get(k) {
                None => Ok(None),
                Some(v) => v.get_ref().as_str().map(|s| Some(s.to_string())).ok_or_else(|| {
                    ctx.err(
                        v.span(),
                        k,
                        format!("wrong type {}: expected a string", type_name(v.get_ref())),
                    )
                }),
            }
        };
        let name = get_str("name")?.unwrap_or_else(|| "sweep".to_string());
        let _ = get_str("description")?;

        // Base design.
        let mut base = match get_str("base_file")? {
            Some(p) => {
                let v = doc.get("base_file").expect("present");
                let full = dir.map_or_else(|| PathBuf::from(&p), |d| d.join(&p));
                Design::load(&full).map_err(|e| ctx.err(v.span(), "base_file", format!("{e}")))?
            }
            None => Design::default(),
        };
        let mut base_pt = Powertrain::default();
        if let Some(b) = doc.get("base") {
            let t = b.get_ref().as_table().ok_or_else(|| {
                ctx.err(
                    b.span(),
                    "base",
                    format!("wrong type {}: expected a table", type_name(b.get_ref())),
                )
            })?;
            let mut leaves = Vec::new();
            flatten(t, "", &mut leaves, false);
            // Presets first, then fields.
            leaves.sort_by_key(|(k, _, _)| k != "lubricant");
            for (key, kspan, v) in leaves {
                let field = format!("base.{key}");
                match resolve_target(&key) {
                    Some((t @ (Target::Lubricant | Target::RollerRollingRadius), _)) => {
                        let s = parse_labels(&ctx, &field, t, v)?;
                        if s.len() != 1 {
                            return Err(ctx.err(v.span(), &field, "the base takes one value, not a list"));
                        }
                        apply_label(&mut base, &mut base_pt, t, &s[0]);
                    }
                    Some((Target::Field(path), Some(r))) => {
                        let n = number(v.get_ref()).ok_or_else(|| {
                            ctx.err(
                                v.span(),
                                &field,
                                format!(
                                    "wrong type {}: expected a number in {}",
                                    type_name(v.get_ref()),
                                    r.describe()
                                ),
                            )
                        })?;
                        check_value(&ctx, v.span(), &field, n, &r, is_integer_field(path))?;
                        base.set_field(path, n);
                    }
                    _ => {
                        let allowed: Vec<&str> = design::RANGES.iter().map(|r| r.field).collect();
                        return Err(ctx.err(
                            kspan,
                            &field,
                            format!(
                                "unknown design field: allowed are {}, lubricant, geometry.roller_rolling_radius",
                                allowed.join(", ")
                            ),
                        ));
                    }
                }
            }
        }
        base.validate(file)
            .map_err(|e| ctx.whole(format!("base design: {e}")))?;

        // Vehicle.
        let mut launches = Vec::new();
        let mut launch_dt = DEFAULT_LAUNCH_DT;
        let mut launch_cavity = crate::vehicle::launch::CavityModel::Map;
        if let Some(vv) = doc.get("vehicle") {
            let t = vv.get_ref().as_table().ok_or_else(|| {
                ctx.err(
                    vv.span(),
                    "vehicle",
                    format!("wrong type {}: expected a table", type_name(vv.get_ref())),
                )
            })?;
            let mut leaves = Vec::new();
            flatten(t, "", &mut leaves, false);
            for (key, kspan, v) in leaves {
                let field = format!("vehicle.{key}");
                match key.as_str() {
                    "placement" => {
                        let s = parse_labels(&ctx, &field, Target::Placement, v)?;
                        if s.len() != 1 {
                            return Err(ctx.err(v.span(), &field, "the base vehicle takes one placement; vary it under [axes]"));
                        }
                        apply_label(&mut base, &mut base_pt, Target::Placement, &s[0]);
                    }
                    "launches" => {
                        let arr = v.get_ref().as_array().ok_or_else(|| {
                            ctx.err(v.span(), &field, format!("wrong type {}: expected a list of strings from {}", type_name(v.get_ref()), LAUNCHES.join(", ")))
                        })?;
                        for x in arr.iter() {
                            match x.get_ref().as_str() {
                                Some(s) if launches.iter().any(|l| l == s) => {
                                    return Err(ctx.err(x.span(), &field, format!("launch {s:?} is listed twice")))
                                }
                                Some(s) if LAUNCHES.contains(&s) => launches.push(s.to_string()),
                                _ => {
                                    return Err(ctx.err(
                                        x.span(),
                                        &field,
                                        format!("unknown launch: allowed values are {}", LAUNCHES.join(", ")),
                                    ))
                                }
                            }
                        }
                    }
                    "dt" => {
                        let n = number(v.get_ref()).ok_or_else(|| {
                            ctx.err(v.span(), &field, format!("wrong type {}: expected a number in {}", type_name(v.get_ref()), LAUNCH_DT.describe()))
                        })?;
                        check_value(&ctx, v.span(), &field, n, &LAUNCH_DT, false)?;
                        launch_dt = n;
                    }
                    "cavity" => {
                        launch_cavity = match v.get_ref().as_str() {
                            Some("map") => crate::vehicle::launch::CavityModel::Map,
                            Some("exact") => crate::vehicle::launch::CavityModel::Exact,
                            _ => {
                                return Err(ctx.err(
                                    v.span(),
                                    &field,
                                    "allowed values are \"map\" (the design's cavity map, default) and \"exact\" (a cavity solve per step iteration)",
                                ))
                            }
                        };
                    }
                    "motor.power" | "motor.max_speed_rpm" | "motor.lambda" => {
                        let (target, r) = resolve_target(&key).expect("motor keys resolve");
                        let r = r.expect("motor keys have ranges");
                        let n = number(v.get_ref()).ok_or_else(|| {
                            ctx.err(v.span(), &field, format!("wrong type {}: expected a number in {}", type_name(v.get_ref()), r.describe()))
                        })?;
                        check_value(&ctx, v.span(), &field, n, &r, false)?;
                        apply_num(&mut base, &mut base_pt, target, n);
                    }
                    _ => {
                        return Err(ctx.err(
                            kspan,
                            &field,
                            "unknown vehicle key: allowed are placement, launches, dt [s], cavity (map | exact), motor.power [W], motor.max_speed_rpm [rpm], motor.lambda [-]",
                        ))
                    }
                }
            }
        }

        // Axes.
        let mut axes = Vec::new();
        let mut sampled = Vec::new();
        if let Some(a) = doc.get("axes") {
            let t = a.get_ref().as_table().ok_or_else(|| {
                ctx.err(
                    a.span(),
                    "axes",
                    format!("wrong type {}: expected a table", type_name(a.get_ref())),
                )
            })?;
            let mut leaves = Vec::new();
            flatten(t, "", &mut leaves, true);
            for (key, kspan, v) in leaves {
                let (target, r) = resolve_target(&key).ok_or_else(|| {
                    ctx.err(
                        kspan.clone(),
                        &key,
                        format!("unknown field: allowed are {}", allowed_paths()),
                    )
                })?;
                match r {
                    None => {
                        let labels = parse_labels(&ctx, &key, target, v)?;
                        axes.push(Axis {
                            key,
                            target,
                            values: Values::Label(labels),
                        });
                    }
                    Some(r) => {
                        let integer = is_integer_field(&key);
                        match parse_num(&ctx, &key, v, &r, integer, true)? {
                            NumSpec::Discrete(vals) => axes.push(Axis {
                                key,
                                target,
                                values: Values::Num(vals),
                            }),
                            NumSpec::Sampled { lo, hi, log } => sampled.push(SampledAxis {
                                key,
                                target,
                                lo,
                                hi,
                                log,
                                integer,
                            }),
                        }
                    }
                }
            }
        }
        // Presets before fields, cavity before powertrain (powertrain fastest), stable.
        axes.sort_by_key(|a| (a.target.is_powertrain(), a.target != Target::Lubricant));

        // Sample.
        let sample = match doc.get("sample") {
            None => None,
            Some(s) => {
                let t = s.get_ref().as_table().ok_or_else(|| {
                    ctx.err(
                        s.span(),
                        "sample",
                        format!("wrong type {}: expected a table", type_name(s.get_ref())),
                    )
                })?;
                for (k, _) in t.iter() {
                    if !["method", "count", "seed"].contains(&k.get_ref().as_ref()) {
                        return Err(ctx.err(
                            k.span(),
                            &format!("sample.{}", k.get_ref()),
                            "unknown key: allowed are method, count, seed",
                        ));
                    }
                }
                let method = match t.get("method") {
                    None => SampleMethod::LatinHypercube,
                    Some(m) => match m.get_ref().as_str() {
                        Some("lhs") => SampleMethod::LatinHypercube,
                        Some("sobol") => SampleMethod::Sobol,
                        _ => {
                            return Err(ctx.err(
                                m.span(),
                                "sample.method",
                                "allowed values are \"lhs\", \"sobol\"",
                            ))
                        }
                    },
                };
                let int = |k: &str, lo: f64| -> Result<Option<u64>, SpecError> {
                    match t.get(k) {
                        None => Ok(None),
                        Some(v) => match (v.get_ref(), number(v.get_ref())) {
                            (DeValue::Integer(_), Some(n)) if n >= lo => Ok(Some(n as u64)),
                            _ => Err(ctx.err(
                                v.span(),
                                &format!("sample.{k}"),
                                format!("expected an integer ≥ {lo}"),
                            )),
                        },
                    }
                };
                let count = int("count", 1.0)?.ok_or_else(|| {
                    ctx.err(
                        s.span(),
                        "sample.count",
                        "missing: how many samples (integer ≥ 1)",
                    )
                })?;
                if method == SampleMethod::Sobol && count > MAX_SOBOL_COUNT {
                    let v = t.get("count").expect("present");
                    return Err(ctx.err(
                        v.span(),
                        "sample.count",
                        format!(
                            "Sobol supports at most {MAX_SOBOL_COUNT} points; use method = \"lhs\" for more"
                        ),
                    ));
                }
                let seed = int("seed", 0.0)?.unwrap_or(0);
                Some(SampleSpec { method, count, seed })
            }
        };
        if !sampled.is_empty() && sample.is_none() {
            return Err(ctx.whole(format!(
                "axis `{}` is sampled but the file has no [sample] table (method, count, seed)",
                sampled[0].key
            )));
        }
        if sampled.is_empty() && sample.is_some() {
            return Err(ctx.whole(
                "[sample] given but no axis is sampled ({ sample = [lo, hi] } or { sample_log = [lo, hi] })",
            ));
        }
        if sampled.len() > sobol_burley::NUM_DIMENSIONS as usize {
            return Err(ctx.whole("too many sampled axes"));
        }

        // Cross-field rule: η∞ < η0 over every combination.
        Self::check_viscosities(&ctx, &base, &axes, &sampled)?;

        // Grid.
        let grid = Self::parse_grid(&ctx, doc)?;

        let mut discrete_count: u64 = 1;
        for a in &axes {
            discrete_count = discrete_count
                .checked_mul(a.values.len() as u64)
                .ok_or_else(|| ctx.whole("the product of the axes overflows 2^64 designs"))?;
        }
        let total = discrete_count
            .checked_mul(sample.map_or(1, |s| s.count))
            .ok_or_else(|| ctx.whole("the product of the axes overflows 2^64 designs"))?;
        Ok(SweepSpec {
            file: file.to_string(),
            text: text.to_string(),
            name,
            base,
            base_powertrain: base_pt,
            launches,
            launch_dt,
            launch_cavity,
            axes,
            sampled,
            sample,
            grid,
            discrete_count,
            total,
        })
    }

    fn check_viscosities(
        ctx: &Ctx,
        base: &Design,
        axes: &[Axis],
        sampled: &[SampledAxis],
    ) -> Result<(), SpecError> {
        let mut eta0 = vec![base.lubricant.eta0];
        let mut eta_inf = vec![base.lubricant.eta_inf];
        for a in axes {
            match (&a.target, &a.values) {
                (Target::Field("lubricant.eta0"), Values::Num(v)) => eta0 = v.clone(),
                (Target::Field("lubricant.eta_inf"), Values::Num(v)) => eta_inf = v.clone(),
                (Target::Lubricant, Values::Label(names)) => {
                    let ls: Vec<Lubricant> = names.iter().filter_map(|n| Lubricant::preset(n)).collect();
                    if !axes.iter().any(|b| b.target == Target::Field("lubricant.eta0")) {
                        eta0 = ls.iter().map(|l| l.eta0).collect();
                    }
                    if !axes
                        .iter()
                        .any(|b| b.target == Target::Field("lubricant.eta_inf"))
                    {
                        eta_inf = ls.iter().map(|l| l.eta_inf).collect();
                    }
                }
                _ => {}
            }
        }
        for s in sampled {
            match s.target {
                Target::Field("lubricant.eta0") => eta0 = vec![s.lo, s.hi],
                Target::Field("lubricant.eta_inf") => eta_inf = vec![s.lo, s.hi],
                _ => {}
            }
        }
        let lo0 = eta0.iter().cloned().fold(f64::INFINITY, f64::min);
        let hi_inf = eta_inf.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        if hi_inf >= lo0 {
            return Err(ctx.whole(format!(
                "field `lubricant.eta_inf`: some combination has η∞ = {hi_inf} Pa·s ≥ η0 = {lo0} Pa·s; allowed: η∞ < η0"
            )));
        }
        Ok(())
    }

    fn parse_grid(ctx: &Ctx, doc: &DeTable) -> Result<Grid, SpecError> {
        let default = Grid {
            angle: Angle::Theta(
                [-30.0f64, -15.0, 0.0, 15.0, 30.0]
                    .iter()
                    .map(|d| d.to_radians())
                    .collect(),
            ),
            torques: vec![50.0],
            speeds: vec![2000.0 * RPM],
        };
        let Some(g) = doc.get("grid") else {
            return Ok(default);
        };
        let t = g.get_ref().as_table().ok_or_else(|| {
            ctx.err(
                g.span(),
                "grid",
                format!("wrong type {}: expected a table", type_name(g.get_ref())),
            )
        })?;
        const GRID_KEYS: &[&str] = &[
            "theta_deg",
            "ratio",
            "input_torque",
            "input_speed",
            "input_speed_rpm",
        ];
        for (k, _) in t.iter() {
            if !GRID_KEYS.contains(&k.get_ref().as_ref()) {
                return Err(ctx.err(
                    k.span(),
                    &format!("grid.{}", k.get_ref()),
                    format!("unknown grid key: allowed are {}", GRID_KEYS.join(", ")),
                ));
            }
        }
        let num = |k: &str, r: &FieldRange| -> Result<Option<Vec<f64>>, SpecError> {
            match t.get(k) {
                None => Ok(None),
                Some(v) => match parse_num(ctx, &format!("grid.{k}"), v, r, false, false)? {
                    NumSpec::Discrete(v) => Ok(Some(v)),
                    NumSpec::Sampled { .. } => unreachable!("sampling refused for grids"),
                },
            }
        };
        let theta = num("theta_deg", &GRID_THETA_DEG)?;
        let ratio = num("ratio", &GRID_RATIO)?;
        let angle = match (theta, ratio) {
            (Some(_), Some(_)) => {
                let v = t.get("ratio").expect("present");
                return Err(ctx.err(
                    v.span(),
                    "grid.ratio",
                    "give either grid.theta_deg or grid.ratio, not both",
                ));
            }
            (Some(th), None) => Angle::Theta(th.iter().map(|d| d.to_radians()).collect()),
            (None, Some(r)) => Angle::Ratio(r),
            (None, None) => default.angle,
        };
        let torques = num("input_torque", &GRID_TORQUE)?.unwrap_or(default.torques);
        let speeds = match (
            num("input_speed", &GRID_SPEED)?,
            num("input_speed_rpm", &GRID_SPEED_RPM)?,
        ) {
            (Some(_), Some(_)) => {
                let v = t.get("input_speed").expect("present");
                return Err(ctx.err(
                    v.span(),
                    "grid.input_speed",
                    "give either input_speed [rad/s] or input_speed_rpm, not both",
                ));
            }
            (Some(s), None) => s,
            (None, Some(r)) => r.iter().map(|x| x * RPM).collect(),
            (None, None) => default.speeds,
        };
        Ok(Grid {
            angle,
            torques,
            speeds,
        })
    }

    /// Refuse sweeps that are too large to run without an explicit `--limit`.
    pub fn check_size(&self, limit: Option<u64>) -> Result<(), SpecError> {
        if limit.is_none() && self.total > MAX_DESIGNS_WITHOUT_LIMIT {
            let dims: Vec<String> = self
                .axes
                .iter()
                .map(|a| format!("{} ({})", a.key, a.values.len()))
                .chain(self.sample.map(|s| format!("[sample] ({})", s.count)))
                .collect();
            return Err(SpecError::Whole {
                file: self.file.clone(),
                message: format!(
                    "field `axes`: the sweep has {} designs (product of {}), more than {} without --limit; \
                     pass --limit N to run the first N, or shrink the axes",
                    self.total,
                    dims.join(" × "),
                    MAX_DESIGNS_WITHOUT_LIMIT
                ),
            });
        }
        Ok(())
    }

    /// A label for every value, used by `--dry-run`.
    pub fn describe_axes(&self) -> Vec<String> {
        let mut out: Vec<String> = self
            .axes
            .iter()
            .map(|a| match &a.values {
                Values::Num(v) => format!("{} : {} values {:?}", a.key, v.len(), v),
                Values::Label(v) => format!("{} : {} values {:?}", a.key, v.len(), v),
            })
            .collect();
        for s in &self.sampled {
            out.push(format!(
                "{} : sampled {} in [{}, {}]",
                s.key,
                if s.log { "log-uniform" } else { "uniform" },
                s.lo,
                s.hi
            ));
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_col_counts_from_one() {
        assert_eq!(line_col("ab\ncd", 0), (1, 1));
        assert_eq!(line_col("ab\ncd", 4), (2, 2));
    }

    #[test]
    fn nested_axes_base_file_and_overrides() {
        let dir = tempfile::tempdir().unwrap();
        let mut d = Design::default();
        d.cam.lead = 0.02;
        std::fs::write(dir.path().join("d.toml"), d.to_toml_string()).unwrap();
        let text = "base_file = \"d.toml\"\n[base]\nlubricant = \"mineral_oil_100c\"\ncam.preload = 100.0\n\
                    [vehicle]\nplacement = \"p4_wheels\"\nmotor.power = 20000.0\n\
                    [axes.geometry]\ncavity_radius = { linear = [0.036, 0.044], count = 3 }\n\
                    half_cone_angle_deg = [55.0, 60.0]\n[axes]\n\"motor.lambda\" = [2.0, 4.0]\n";
        let s = SweepSpec::parse(text, "n.toml", Some(dir.path())).unwrap();
        assert_eq!(s.total, 12);
        assert_eq!(s.base.cam.lead, 0.02);
        assert_eq!(s.base.cam.preload, 100.0);
        assert_eq!(Some(s.base.lubricant), Lubricant::preset("mineral_oil_100c"));
        assert_eq!(s.base_powertrain.placement, Placement::P4Wheels);
        assert_eq!(s.base_powertrain.motor_power, 20000.0);
        // Powertrain axes vary fastest.
        assert_eq!(s.axes.last().unwrap().key, "motor.lambda");
        let g = s.design(1);
        assert_eq!(g.powertrain.motor_lambda, 4.0);
        assert_eq!(g.design.geometry.cavity_radius, 0.036);
        assert_eq!(g.lubricant_preset, "mineral_oil_100c");
        assert_eq!(s.design(11).design.geometry.cavity_radius, 0.044);
    }

    #[test]
    fn minimal_sweep_is_one_design() {
        let s = SweepSpec::parse("name = \"x\"\n", "x.toml", None).unwrap();
        assert_eq!(s.total, 1);
        assert_eq!(s.grid.points(), 5);
    }
}
