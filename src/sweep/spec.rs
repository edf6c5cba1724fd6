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
//! [vehicle]                         # optional: the vehicle of the launches, motor per design
//! file = "my_vehicle.toml"          # optional, relative to this file; default data/vehicle.toml
//! placement = "p3_driveshaft"       # none | p1_engine | p2_cvt_input | p3_driveshaft | p4_wheels
//! motor = { power = 14400.0, max_speed_rpm = 900.0, lambda = 4.0 }  # the vehicle file's names
//! body.mass = 1200.0                # any scalar field of the vehicle file overrides it
//! cavity = "map"                    # the launches' cavity model: map (default) | exact
//! launches = ["paper_25s"]          # paper_25s | full_load_100kmh
//! cycles = ["wltc_3b", "udds"]      # drive cycles (wltc_3b | udds | hwfet | us06), at 1 s steps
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
//!
//! [`SweepSpec::parse`] runs as a pipeline of phases, each reading one part of the document
//! and checking it against the field registries ([`crate::fields`]): syntax and top-level
//! keys, the base design, the vehicle, the axes, the sample, cross-axis rules (η∞ < η0,
//! distinct designs), the grid, the design count.

use crate::design::{self, Design, Lubricant, RollerRollingRadius};
use crate::fields::{self, clip, clip_words, fmt_num, line_col, Bounds, ConfigError, Field, FieldInfo};
use crate::units::{rad_s_to_rpm, rpm_to_rad_s};
use crate::vehicle::{self, motor, Vehicle};
use std::collections::HashMap;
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
    /// The sweep file (or a file it names) cannot be read.
    #[error(transparent)]
    File(#[from] ConfigError),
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

/// Powertrain parameters carried per design (SI: W, rad/s): the motor of the sweep's
/// vehicle, changed by `motor.*` axes, and the placement.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Powertrain {
    /// Motor rated power P [W] (`motor.power`).
    pub motor_power: f64,
    /// Motor maximum speed ω_max [rad/s] (`motor.max_speed_rpm`, converted).
    pub motor_max_speed: f64,
    /// Field-weakening ratio λ = ω_max / ω_base [-] (`motor.lambda`).
    pub motor_lambda: f64,
    pub placement: Placement,
}

/// How a design carries the vehicle registry's motor fields ([`motor::POWER`],
/// [`motor::MAX_SPEED_RPM`], [`motor::LAMBDA`]: same names, units and ranges).
pub const POWERTRAIN: &[Field<Powertrain>] = &[
    Field {
        info: motor::POWER,
        get: |p| p.motor_power,
        set: |p, v| p.motor_power = v,
    },
    Field {
        info: motor::MAX_SPEED_RPM,
        get: |p| rad_s_to_rpm(p.motor_max_speed),
        set: |p, v| p.motor_max_speed = rpm_to_rad_s(v),
    },
    Field {
        info: motor::LAMBDA,
        get: |p| p.motor_lambda,
        set: |p, v| p.motor_lambda = v,
    },
];

impl Powertrain {
    /// No motor parameters yet (zeros) at `placement`.
    fn blank(placement: Placement) -> Self {
        Powertrain {
            motor_power: 0.0,
            motor_max_speed: 0.0,
            motor_lambda: 0.0,
            placement,
        }
    }

    /// The motor of `vehicle` at `placement`.
    pub fn of(vehicle: &Vehicle, placement: Placement) -> Self {
        let mut pt = Powertrain::blank(placement);
        for f in POWERTRAIN {
            let v = vehicle
                .field(f.field)
                .expect("every powertrain field is a vehicle field");
            (f.set)(&mut pt, v);
        }
        pt
    }
}

impl Default for Powertrain {
    /// The default vehicle's motor (the paper's: 14.4 kW, 900 rpm, λ = 4); no motor fitted.
    fn default() -> Self {
        Powertrain::of(&Vehicle::default(), Placement::None)
    }
}

/// Launch profiles a sweep may ask for: `paper_25s` (0 → 27.8 m/s in 25 s) and
/// `full_load_100kmh` (full load from rest to 100 km/h, at most 60 s).
pub const LAUNCHES: &[&str] = &["paper_25s", "full_load_100kmh"];

/// Drive cycles a sweep may ask for (`[vehicle] cycles`): the traces shipped in
/// `data/cycles/` ([`crate::vehicle::profile::CYCLES`]). They run as launches (one
/// `launches` row per step, `{cycle}_*` design columns) at [`CYCLE_DT`].
pub const CYCLES: &[&str] = &["wltc_3b", "udds", "hwfet", "us06"];

/// Time step of a sweep's drive cycles [s]: the traces' own 1 Hz resolution (the trace is
/// piecewise linear between its seconds, so a finer step only refines the quasi-static
/// powertrain between them; `tcvt accel --profile cycle:NAME --dt S` runs any step).
pub const CYCLE_DT: f64 = 1.0;

/// Every launch and cycle name in the order of the designs table's columns.
pub fn runs() -> impl Iterator<Item = &'static str> {
    LAUNCHES.iter().chain(CYCLES).copied()
}

/// Whether `name` is a drive cycle of [`CYCLES`].
pub fn is_cycle(name: &str) -> bool {
    CYCLES.contains(&name)
}

/// The speed profile of a launch name of [`LAUNCHES`] or a cycle of [`CYCLES`].
pub fn launch_profile(name: &str) -> Option<crate::vehicle::Profile> {
    if is_cycle(name) {
        return crate::vehicle::Profile::cycle(name).ok();
    }
    LAUNCHES
        .contains(&name)
        .then(|| name.parse::<crate::vehicle::launch::LaunchName>().ok())
        .flatten()
        .map(|l| l.profile())
}

/// Default launch time step [s] (`[vehicle] dt`).
pub const DEFAULT_LAUNCH_DT: f64 = 0.1;

const fn info(field: &'static str, unit: &'static str, bounds: Bounds, why: &'static str) -> FieldInfo {
    FieldInfo {
        field,
        unit,
        bounds,
        integer: false,
        why,
    }
}

/// `[vehicle] dt`.
pub const LAUNCH_DT: FieldInfo = info(
    "vehicle.dt",
    "s",
    Bounds::closed(1e-3, 1.0),
    "a launch of 25 s in 25,000 steps at most; above 1 s the ratio control lags the launch",
);
const GRID_THETA_DEG: FieldInfo = info(
    "grid.theta_deg",
    "deg",
    Bounds::closed(-80.0, 80.0),
    "the tilts every design's θ limit (at most 80°) admits",
);
const GRID_RATIO: FieldInfo = info(
    "grid.ratio",
    "-",
    Bounds::closed(1e-3, 1e3),
    "ideal ratios; a ratio beyond the design's tilt limit is a row with status infeasible_geometry",
);
const GRID_TORQUE: FieldInfo = info(
    "grid.input_torque",
    "N·m",
    Bounds::closed(-1e5, 1e5),
    "up to 100 kN·m into one cavity either way, far past gross slip; negative is reverse power \
     flow (the output disk driving), 0 no load",
);
const GRID_SPEED: FieldInfo = info(
    "grid.input_speed",
    "rad/s",
    Bounds::closed(1e-3, 1e5),
    "input disk speed from creeping to 1e5 rad/s (~950,000 rpm)",
);
const GRID_SPEED_RPM: FieldInfo = info(
    "grid.input_speed_rpm",
    "rpm",
    Bounds::closed(1e-2, 9.5e5),
    "grid.input_speed's range in rpm, rounded inwards (1e6 rpm was past its 1e5 rad/s)",
);

/// What an axis sets.
#[derive(Debug, Clone, Copy)]
pub enum Target {
    /// A numeric design field (an entry of `design::RANGES`).
    Design(&'static Field<Design>),
    /// A motor field of the vehicle registry, carried per design ([`POWERTRAIN`]).
    Motor(&'static Field<Powertrain>),
    /// A named lubricant preset (`Lubricant::PRESETS`), applied before numeric fields.
    Lubricant,
    /// `geometry.roller_rolling_radius`: "exact" or "paper".
    RollerRollingRadius,
    Placement,
}

impl PartialEq for Target {
    fn eq(&self, other: &Self) -> bool {
        match (self, other) {
            (Target::Design(a), Target::Design(b)) => a.field == b.field,
            (Target::Motor(a), Target::Motor(b)) => a.field == b.field,
            _ => std::mem::discriminant(self) == std::mem::discriminant(other),
        }
    }
}

impl Target {
    /// True for parameters that do not change the cavity (powertrain only).
    pub fn is_powertrain(self) -> bool {
        matches!(self, Target::Placement | Target::Motor(_))
    }

    /// The registry entry of a numeric target (None for labels).
    pub fn info(self) -> Option<&'static FieldInfo> {
        match self {
            Target::Design(f) => Some(&f.info),
            Target::Motor(f) => Some(&f.info),
            _ => None,
        }
    }

    /// The numeric value this target has in a design (None for labels), in the field's
    /// unit (rpm for `motor.max_speed_rpm`).
    pub fn value(self, design: &Design, pt: &Powertrain) -> Option<f64> {
        match self {
            Target::Design(f) => Some((f.get)(design)),
            Target::Motor(f) => Some((f.get)(pt)),
            _ => None,
        }
    }

    /// Set a numeric target (in the field's unit; the powertrain stores SI).
    pub fn set_num(self, design: &mut Design, pt: &mut Powertrain, v: f64) {
        match self {
            Target::Design(f) => (f.set)(design, v),
            Target::Motor(f) => (f.set)(pt, v),
            _ => {}
        }
    }

    /// Set a label target (a checked value of [`Target::labels`]).
    pub fn set_label(self, design: &mut Design, pt: &mut Powertrain, s: &str) {
        match self {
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
            Target::Design(_) | Target::Motor(_) => {}
        }
    }

    /// The values a label target takes.
    pub fn labels(self) -> Vec<&'static str> {
        match self {
            Target::Lubricant => Lubricant::PRESETS.to_vec(),
            Target::RollerRollingRadius => vec!["exact", "paper"],
            Target::Placement => Placement::ALL.iter().map(|p| p.as_str()).collect(),
            Target::Design(_) | Target::Motor(_) => vec![],
        }
    }
}

/// Resolve an axis key: a design field, a motor field, or a label.
fn resolve_target(key: &str) -> Option<Target> {
    if let Some(f) = design::range_of(key) {
        return Some(Target::Design(f));
    }
    if let Some(f) = fields::find(POWERTRAIN, key) {
        return Some(Target::Motor(f));
    }
    Some(match key {
        "lubricant" => Target::Lubricant,
        "geometry.roller_rolling_radius" => Target::RollerRollingRadius,
        "placement" => Target::Placement,
        _ => return None,
    })
}

fn allowed_axes() -> String {
    let mut s: Vec<&str> = design::RANGES.iter().map(|r| r.field).collect();
    s.extend([
        "lubricant (preset name)",
        "geometry.roller_rolling_radius",
        "placement",
    ]);
    s.extend(POWERTRAIN.iter().map(|f| f.field));
    s.join(", ")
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

/// A file the sweep reads besides itself; its contents define results.
#[derive(Debug, Clone, PartialEq)]
pub struct InputFile {
    /// The sweep key that names it: `base_file` or `vehicle.file`.
    pub key: &'static str,
    /// As resolved (relative to the sweep file's folder).
    pub path: PathBuf,
    pub text: String,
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
    /// The vehicle of the launches (`[vehicle] file` or `data/vehicle.toml`, with the
    /// `[vehicle]` overrides); each design's launch replaces its motor by the design's.
    pub vehicle: Vehicle,
    /// The files named by `base_file` and `[vehicle] file`, with their contents.
    pub inputs: Vec<InputFile>,
    /// Launch profiles asked for (see [`LAUNCHES`]), then the drive cycles (`[vehicle]
    /// cycles`, see [`CYCLES`]): every one runs as a launch.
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

// ---------------------------------------------------------------------------------------
// Reading the document: locations, values, leaves.

struct Ctx<'a> {
    file: String,
    text: &'a str,
}

impl Ctx<'_> {
    /// An error at `span`; echoed keys and values are clipped.
    fn err(&self, span: Range<usize>, field: &str, message: impl Into<String>) -> SpecError {
        let (line, column) = line_col(self.text, span.start);
        SpecError::At {
            file: self.file.clone(),
            line,
            column,
            field: clip(field),
            message: clip_words(&message.into()),
        }
    }
    fn whole(&self, message: impl Into<String>) -> SpecError {
        SpecError::Whole {
            file: self.file.clone(),
            message: clip_words(&message.into()),
        }
    }
    /// `FILE:LINE:COLUMN` of a span, for messages that point at two places.
    fn place(&self, span: &Range<usize>) -> String {
        let (l, c) = line_col(self.text, span.start);
        format!("{}:{l}:{c}", self.file)
    }
    /// `v` as a table, or a wrong-type error naming `field`.
    fn table<'a, 'i>(&self, v: &'a SV<'i>, field: &str) -> Result<&'a DeTable<'i>, SpecError> {
        v.get_ref().as_table().ok_or_else(|| {
            self.err(
                v.span(),
                field,
                format!("wrong type {}: expected a table", type_name(v.get_ref())),
            )
        })
    }
    /// The file a key names, relative to the sweep's folder, read whole.
    fn input(&self, v: &SV, key: &'static str, dir: Option<&Path>) -> Result<InputFile, SpecError> {
        let p = v.get_ref().as_str().ok_or_else(|| {
            self.err(
                v.span(),
                key,
                format!("wrong type {}: expected a file name", type_name(v.get_ref())),
            )
        })?;
        let path = dir.map_or_else(|| PathBuf::from(p), |d| d.join(p));
        let text = fields::read_text(&path).map_err(|e| self.err(v.span(), key, format!("{e}")))?;
        Ok(InputFile { key, path, text })
    }
}

type SV<'i> = Spanned<DeValue<'i>>;

/// A TOML number as f64 (integers within i64, floats).
fn number(v: &DeValue) -> Option<f64> {
    match v {
        DeValue::Integer(_) => integer(v).map(|(neg, m)| if neg { -(m as f64) } else { m as f64 }),
        DeValue::Float(f) => f.as_str().replace('_', "").parse::<f64>().ok(),
        _ => None,
    }
}

/// A TOML integer as (negative, magnitude): any magnitude up to u64::MAX in any radix.
fn integer(v: &DeValue) -> Option<(bool, u64)> {
    let DeValue::Integer(i) = v else { return None };
    let s = i.as_str().replace('_', "");
    let (neg, digits) = match s.strip_prefix('-') {
        Some(d) => (true, d),
        None => (false, s.trim_start_matches('+')),
    };
    let digits = digits
        .trim_start_matches("0x")
        .trim_start_matches("0o")
        .trim_start_matches("0b");
    let m = u64::from_str_radix(digits, i.radix()).ok()?;
    Some((neg && m != 0, m))
}

fn type_name(v: &DeValue) -> &'static str {
    v.type_str()
}

/// A leaf of a table: its dotted key, how the file spelled it, where, and its value.
struct Leaf<'a, 'i> {
    key: String,
    spelling: String,
    span: Range<usize>,
    value: &'a SV<'i>,
}

/// A key segment as TOML writes it: bare when it can be, else quoted.
fn toml_key(seg: &str) -> String {
    let bare = !seg.is_empty()
        && seg
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-');
    if bare {
        seg.to_string()
    } else {
        format!("{seg:?}")
    }
}

/// Walk table `section`, yielding dotted leaf keys; tables that look like range specs are
/// leaves when `stop_at_spec`.
fn leaves<'a, 'i>(t: &'a DeTable<'i>, section: &str, stop_at_spec: bool) -> Vec<Leaf<'a, 'i>> {
    fn walk<'a, 'i>(
        t: &'a DeTable<'i>,
        section: &str,
        path: &mut Vec<String>,
        stop_at_spec: bool,
        out: &mut Vec<Leaf<'a, 'i>>,
    ) {
        for (k, v) in t.iter() {
            path.push(k.get_ref().to_string());
            match v.get_ref() {
                DeValue::Table(inner) if !(stop_at_spec && is_axis_spec_table(inner)) => {
                    walk(inner, section, path, stop_at_spec, out)
                }
                _ => {
                    let segs: Vec<String> = path.iter().map(|s| toml_key(s)).collect();
                    let (last, parents) = segs.split_last().expect("a leaf has a key");
                    let spelling = if parents.is_empty() {
                        format!("{last} in [{section}]")
                    } else {
                        format!("{last} in [{section}.{}]", parents.join("."))
                    };
                    out.push(Leaf {
                        key: path.join("."),
                        spelling,
                        span: k.span(),
                        value: v,
                    });
                }
            }
            path.pop();
        }
    }
    let mut out = Vec::new();
    walk(t, section, &mut Vec::new(), stop_at_spec, &mut out);
    out
}

/// Refuse a key given twice in two spellings (`"a.b" = …` and `[section.a] b = …`).
fn refuse_twice(ctx: &Ctx, section: &str, leaves: &[Leaf]) -> Result<(), SpecError> {
    let mut seen: HashMap<&str, &Leaf> = HashMap::new();
    for l in leaves {
        if let Some(first) = seen.insert(&l.key, l) {
            return Err(ctx.err(
                l.span.clone(),
                &format!("{section}.{}", l.key),
                format!(
                    "given twice: as {} at {} and as {} at {}; give it once",
                    clip(&first.spelling),
                    ctx.place(&first.span),
                    clip(&l.spelling),
                    ctx.place(&l.span)
                ),
            ));
        }
    }
    Ok(())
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

fn check_value(ctx: &Ctx, span: Range<usize>, key: &str, v: f64, info: &FieldInfo) -> Result<(), SpecError> {
    if !info.contains(v) {
        return Err(ctx.err(
            span,
            key,
            format!(
                "value {} is outside the admissible range {}",
                fmt_num(v),
                info.describe()
            ),
        ));
    }
    if info.integer && v.fract() != 0.0 {
        return Err(ctx.err(
            span,
            key,
            format!(
                "value {} must be a whole number in {}",
                fmt_num(v),
                info.describe()
            ),
        ));
    }
    Ok(())
}

/// One number in `info`'s range (a base or vehicle value).
fn scalar(ctx: &Ctx, key: &str, v: &SV, info: &FieldInfo) -> Result<f64, SpecError> {
    let n = number(v.get_ref()).ok_or_else(|| {
        ctx.err(
            v.span(),
            key,
            format!(
                "wrong type {}: expected a number in {}",
                type_name(v.get_ref()),
                info.describe()
            ),
        )
    })?;
    check_value(ctx, v.span(), key, n, info)?;
    Ok(n)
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

/// The first value of `vals` that repeats an earlier one: (first index, repeat index).
fn first_repeat<T, K: std::hash::Hash + Eq>(vals: &[T], key: impl Fn(&T) -> K) -> Option<(usize, usize)> {
    let mut seen = HashMap::with_capacity(vals.len());
    for (i, v) in vals.iter().enumerate() {
        if let Some(j) = seen.insert(key(v), i) {
            return Some((j, i));
        }
    }
    None
}

/// Whether a long generated list repeats a value (sorting: no hash table of 10^7 entries).
fn has_repeat(vals: &[f64]) -> bool {
    let mut v = vals.to_vec();
    v.sort_by(f64::total_cmp);
    v.windows(2).any(|w| w[0] == w[1])
}

/// Numbers equal as values (0.0 = -0.0) hash alike.
fn num_key(v: &f64) -> u64 {
    if *v == 0.0 {
        0
    } else {
        v.to_bits()
    }
}

fn repeated(value: &str, (i, j): (usize, usize)) -> String {
    format!(
        "value {value} is listed twice (values {} and {}): designs would repeat, and design_id must be \
         unique in a sweep; give each value once",
        i + 1,
        j + 1
    )
}

/// Where a numeric value spec stands: on a sweep axis (may be sampled, values must be
/// distinct) or in the grid.
#[derive(Clone, Copy, PartialEq)]
enum Role {
    Axis,
    Grid,
}

fn parse_num(ctx: &Ctx, key: &str, v: &SV, info: &FieldInfo, role: Role) -> Result<NumSpec, SpecError> {
    match v.get_ref() {
        DeValue::Array(arr) => parse_list(ctx, key, v, arr, info, role).map(NumSpec::Discrete),
        DeValue::Table(t) => parse_range(ctx, key, v, t, info, role),
        other => Err(ctx.err(
            v.span(),
            key,
            format!(
                "wrong type {}: expected {}, within {}",
                type_name(other),
                num_forms(role),
                info.describe()
            ),
        )),
    }
}

fn num_forms(role: Role) -> &'static str {
    match role {
        Role::Axis => {
            "a list of numbers, { linear = [lo, hi], count = n }, { log = [lo, hi], count = n }, \
             { sample = [lo, hi] } or { sample_log = [lo, hi] }"
        }
        Role::Grid => "a list of numbers, { linear = [lo, hi], count = n } or { log = [lo, hi], count = n }",
    }
}

fn parse_list(
    ctx: &Ctx,
    key: &str,
    v: &SV,
    arr: &toml::de::DeArray,
    info: &FieldInfo,
    role: Role,
) -> Result<Vec<f64>, SpecError> {
    if arr.is_empty() {
        return Err(ctx.err(
            v.span(),
            key,
            format!("empty list: give at least one value in {}", info.describe()),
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
                    info.describe(),
                    type_name(x.get_ref())
                ),
            )
        })?;
        check_value(ctx, x.span(), key, n, info)?;
        out.push(n);
    }
    if role == Role::Axis {
        if let Some((i, j)) = first_repeat(&out, num_key) {
            let span = arr.get(j).expect("index of a value").span();
            return Err(ctx.err(span, key, repeated(&fmt_num(out[j]), (i, j))));
        }
    }
    Ok(out)
}

fn parse_range(
    ctx: &Ctx,
    key: &str,
    v: &SV,
    t: &DeTable,
    info: &FieldInfo,
    role: Role,
) -> Result<NumSpec, SpecError> {
    let forms = num_forms(role);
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
    let plain = FieldInfo {
        integer: false,
        ..*info
    };
    check_value(ctx, spec.span(), key, lo, &plain)?;
    check_value(ctx, spec.span(), key, hi, &plain)?;
    let log = kind == "log" || kind == "sample_log";
    if log && (lo <= 0.0 || hi <= 0.0) {
        return Err(ctx.err(spec.span(), key, "log ranges need lo > 0 and hi > 0"));
    }
    if kind.starts_with("sample") {
        if role != Role::Axis {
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
                format!("empty range [{}, {}]: need lo < hi", fmt_num(lo), fmt_num(hi)),
            ));
        }
        return Ok(NumSpec::Sampled { lo, hi, log });
    }
    let n = range_count(ctx, key, v, t, spec, kind, (lo, hi))?;
    let vals = spaced(lo, hi, n, log, info.integer);
    if info.integer {
        for x in &vals {
            check_value(ctx, spec.span(), key, *x, info)?;
        }
    }
    if role == Role::Axis && has_repeat(&vals) {
        return Err(ctx.err(
            spec.span(),
            key,
            format!(
                "count = {n} repeats {} in [{}, {}]; list the values instead",
                if info.integer {
                    "whole numbers"
                } else {
                    "values (steps below the float resolution)"
                },
                fmt_num(lo),
                fmt_num(hi)
            ),
        ));
    }
    Ok(NumSpec::Discrete(vals))
}

/// `count` of a linear or log range (≥ 1, ≤ 1e7, > 1 only for lo ≠ hi).
fn range_count(
    ctx: &Ctx,
    key: &str,
    v: &SV,
    t: &DeTable,
    spec: &SV,
    kind: &str,
    (lo, hi): (f64, f64),
) -> Result<usize, SpecError> {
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
            format!("empty range: count = {}, need count ≥ 1", fmt_num(count)),
        ));
    }
    if count > 1.0 && lo == hi {
        return Err(ctx.err(
            spec.span(),
            key,
            format!(
                "empty range [{}, {}] with count = {}: need lo ≠ hi",
                fmt_num(lo),
                fmt_num(hi),
                fmt_num(count)
            ),
        ));
    }
    if count > 1e7 {
        return Err(ctx.err(c.span(), key, "count above 10,000,000 values on one axis"));
    }
    Ok(count as usize)
}

/// `n` values from `lo` to `hi`, evenly (or log-evenly) spaced; the end points exactly as
/// written, inner points rounded for whole-number fields.
fn spaced(lo: f64, hi: f64, n: usize, log: bool, integer: bool) -> Vec<f64> {
    (0..n)
        .map(|i| {
            let f = if n == 1 { 0.0 } else { i as f64 / (n - 1) as f64 };
            let x = if log {
                (lo.ln() + f * (hi.ln() - lo.ln())).exp()
            } else {
                lo + f * (hi - lo)
            };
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
        .collect()
}

fn parse_labels(ctx: &Ctx, key: &str, target: Target, v: &SV) -> Result<Vec<String>, SpecError> {
    let allowed = target.labels();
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
                format!("unknown value \"{}\": allowed values are {}", clip(s), list()),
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
            let out = arr.iter().map(one).collect::<Result<Vec<_>, _>>()?;
            if let Some((i, j)) = first_repeat(&out, |s| s.clone()) {
                let span = arr.get(j).expect("index of a value").span();
                return Err(ctx.err(span, key, repeated(&format!("\"{}\"", out[j]), (i, j))));
            }
            Ok(out)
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

// ---------------------------------------------------------------------------------------
// The phases of `SweepSpec::parse`, in order.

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

/// Phase 1: TOML syntax and the top-level keys; the sweep's name.
fn parse_document<'i>(ctx: &Ctx<'i>) -> Result<(Spanned<DeTable<'i>>, String), SpecError> {
    let doc = DeTable::parse(ctx.text).map_err(|e| {
        let span = e.span().unwrap_or(0..0);
        ctx.err(span, "(syntax)", format!("TOML syntax error: {}", e.message()))
    })?;
    let t = doc.get_ref();
    for (k, _) in t.iter() {
        if !TOP_KEYS.contains(&k.get_ref().as_ref()) {
            return Err(ctx.err(
                k.span(),
                k.get_ref(),
                format!("unknown top-level key: allowed keys are {}", TOP_KEYS.join(", ")),
            ));
        }
    }
    let get_str = |k: &str| -> Result<Option<String>, SpecError> {
        match t.get(k) {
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
    get_str("description")?;
    Ok((doc, name))
}

/// Phase 2: the base design (`base_file`, then `[base]` overrides: presets first).
fn parse_base(
    ctx: &Ctx,
    doc: &DeTable,
    dir: Option<&Path>,
) -> Result<(Design, Option<InputFile>), SpecError> {
    let (mut base, input) = match doc.get("base_file") {
        Some(v) => {
            let input = ctx.input(v, "base_file", dir)?;
            let d = Design::from_toml_str(&input.text, &input.path)
                .map_err(|e| ctx.err(v.span(), "base_file", format!("{e}")))?;
            (d, Some(input))
        }
        None => (Design::default(), None),
    };
    if let Some(b) = doc.get("base") {
        let mut ls = leaves(ctx.table(b, "base")?, "base", false);
        refuse_twice(ctx, "base", &ls)?;
        ls.sort_by_key(|l| l.key != "lubricant");
        let mut pt = Powertrain::blank(Placement::None);
        for l in ls {
            let field = format!("base.{}", l.key);
            match resolve_target(&l.key) {
                Some(t @ (Target::Lubricant | Target::RollerRollingRadius)) => {
                    let s = parse_labels(ctx, &field, t, l.value)?;
                    if s.len() != 1 {
                        return Err(ctx.err(l.value.span(), &field, "the base takes one value, not a list"));
                    }
                    t.set_label(&mut base, &mut pt, &s[0]);
                }
                Some(Target::Design(f)) => {
                    let n = scalar(ctx, &field, l.value, f)?;
                    (f.set)(&mut base, n);
                }
                _ => {
                    let allowed: Vec<&str> = design::RANGES.iter().map(|r| r.field).collect();
                    return Err(ctx.err(
                        l.span,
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
    base.validate(&ctx.file)
        .map_err(|e| ctx.whole(format!("base design: {e}")))?;
    Ok((base, input))
}

/// What `[vehicle]` gives.
struct VehiclePart {
    vehicle: Vehicle,
    powertrain: Powertrain,
    launches: Vec<String>,
    dt: f64,
    cavity: crate::vehicle::launch::CavityModel,
    input: Option<InputFile>,
}

const VEHICLE_KEYS: &str =
    "file, placement, launches, cycles, dt [s], cavity (map | exact), motor.power [W], motor.max_speed_rpm [rpm], \
                            motor.lambda [-], or any scalar field of the vehicle file (body.mass, ...)";

/// Phase 3: the vehicle (`file`, then overrides of its fields), placement and launches.
fn parse_vehicle(ctx: &Ctx, doc: &DeTable, dir: Option<&Path>) -> Result<VehiclePart, SpecError> {
    let t = match doc.get("vehicle") {
        Some(vv) => Some(ctx.table(vv, "vehicle")?),
        None => None,
    };
    let (mut vehicle, input) = match t.and_then(|t| t.get("file")) {
        Some(v) => {
            let input = ctx.input(v, "vehicle.file", dir)?;
            let veh = Vehicle::from_toml_str(&input.text, &input.path)
                .map_err(|e| ctx.err(v.span(), "vehicle.file", format!("{e}")))?;
            (veh, Some(input))
        }
        None => (Vehicle::default(), None),
    };
    let ls = t.map_or_else(Vec::new, |t| leaves(t, "vehicle", false));
    refuse_twice(ctx, "vehicle", &ls)?;
    let (mut placement, mut launches, mut dt) = (Placement::None, Vec::new(), DEFAULT_LAUNCH_DT);
    let mut cycles = Vec::new();
    let mut cavity = crate::vehicle::launch::CavityModel::Map;
    let mut overridden = false;
    for l in ls {
        let field = format!("vehicle.{}", l.key);
        match l.key.as_str() {
            "file" => {}
            "placement" => {
                let s = parse_labels(ctx, &field, Target::Placement, l.value)?;
                if s.len() != 1 {
                    return Err(ctx.err(
                        l.value.span(),
                        &field,
                        "the base vehicle takes one placement; vary it under [axes]",
                    ));
                }
                placement = s[0].parse().expect("a checked placement");
            }
            "launches" => launches = parse_launches(ctx, &field, l.value, LAUNCHES, "launch")?,
            "cycles" => cycles = parse_launches(ctx, &field, l.value, CYCLES, "cycle")?,
            "dt" => dt = scalar(ctx, &field, l.value, &LAUNCH_DT)?,
            "cavity" => {
                cavity =
                    match l.value.get_ref().as_str() {
                        Some("map") => crate::vehicle::launch::CavityModel::Map,
                        Some("exact") => crate::vehicle::launch::CavityModel::Exact,
                        _ => return Err(ctx.err(
                            l.value.span(),
                            &field,
                            "allowed values are \"map\" (the design's cavity map, default) and \"exact\" \
                             (a cavity solve per step iteration)",
                        )),
                    }
            }
            key => match fields::find(vehicle::RANGES, key) {
                Some(f) => {
                    let n = scalar(ctx, &field, l.value, f)?;
                    (f.set)(&mut vehicle, n);
                    overridden = true;
                }
                None => {
                    let hint = <Vehicle as fields::Config>::renamed()
                        .iter()
                        .find(|(old, _)| *old == key)
                        .map_or(String::new(), |(_, new)| format!("renamed `{new}`; "));
                    return Err(ctx.err(
                        l.span,
                        &field,
                        format!("unknown vehicle key: {hint}allowed are {VEHICLE_KEYS}"),
                    ));
                }
            },
        }
    }
    if overridden {
        vehicle
            .validate(&ctx.file)
            .map_err(|e| ctx.whole(format!("vehicle with the [vehicle] overrides: {e}")))?;
    }
    launches.extend(cycles);
    Ok(VehiclePart {
        powertrain: Powertrain::of(&vehicle, placement),
        vehicle,
        launches,
        dt,
        cavity,
        input,
    })
}

/// A list of distinct names from `allowed` (`[vehicle] launches`, `[vehicle] cycles`).
fn parse_launches(
    ctx: &Ctx,
    field: &str,
    v: &SV,
    allowed: &[&str],
    what: &str,
) -> Result<Vec<String>, SpecError> {
    let arr = v.get_ref().as_array().ok_or_else(|| {
        ctx.err(
            v.span(),
            field,
            format!(
                "wrong type {}: expected a list of strings from {}",
                type_name(v.get_ref()),
                allowed.join(", ")
            ),
        )
    })?;
    let mut launches: Vec<String> = Vec::new();
    for x in arr.iter() {
        match x.get_ref().as_str() {
            Some(s) if launches.iter().any(|l| l == s) => {
                return Err(ctx.err(x.span(), field, format!("{what} {s:?} is listed twice")))
            }
            Some(s) if allowed.contains(&s) => launches.push(s.to_string()),
            _ => {
                return Err(ctx.err(
                    x.span(),
                    field,
                    format!("unknown {what}: allowed values are {}", allowed.join(", ")),
                ))
            }
        }
    }
    Ok(launches)
}

/// What `[axes]` gives, with where each axis was written.
struct AxesPart {
    axes: Vec<Axis>,
    sampled: Vec<SampledAxis>,
    spans: HashMap<String, Range<usize>>,
}

/// Phase 4: the axes, discrete and sampled; each key once, each value once.
fn parse_axes(ctx: &Ctx, doc: &DeTable) -> Result<AxesPart, SpecError> {
    let mut part = AxesPart {
        axes: Vec::new(),
        sampled: Vec::new(),
        spans: HashMap::new(),
    };
    let Some(a) = doc.get("axes") else {
        return Ok(part);
    };
    let ls = leaves(ctx.table(a, "axes")?, "axes", true);
    refuse_twice(ctx, "axes", &ls)?;
    for l in ls {
        let key = l.key;
        let target = resolve_target(&key).ok_or_else(|| {
            ctx.err(
                l.span.clone(),
                &key,
                format!("unknown field: allowed are {}", allowed_axes()),
            )
        })?;
        part.spans.insert(key.clone(), l.span);
        match target.info() {
            None => {
                let labels = parse_labels(ctx, &key, target, l.value)?;
                part.axes.push(Axis {
                    key,
                    target,
                    values: Values::Label(labels),
                });
            }
            Some(info) => match parse_num(ctx, &key, l.value, info, Role::Axis)? {
                NumSpec::Discrete(vals) => part.axes.push(Axis {
                    key,
                    target,
                    values: Values::Num(vals),
                }),
                NumSpec::Sampled { lo, hi, log } => part.sampled.push(SampledAxis {
                    key,
                    target,
                    lo,
                    hi,
                    log,
                    integer: info.integer,
                }),
            },
        }
    }
    // Presets before fields, cavity before powertrain (powertrain fastest), stable.
    part.axes
        .sort_by_key(|a| (a.target.is_powertrain(), a.target != Target::Lubricant));
    Ok(part)
}

/// Phase 5: `[sample]` (method, count, seed), and whether the axes need it.
fn parse_sample(ctx: &Ctx, doc: &DeTable, sampled: &[SampledAxis]) -> Result<Option<SampleSpec>, SpecError> {
    let sample = match doc.get("sample") {
        None => None,
        Some(s) => Some(sample_table(ctx, s)?),
    };
    if !sampled.is_empty() && sample.is_none() {
        return Err(ctx.whole(format!(
            "axis `{}` is sampled but the file has no [sample] table (method, count, seed)",
            sampled[0].key
        )));
    }
    if let (true, Some(s)) = (sampled.is_empty(), doc.get("sample")) {
        return Err(ctx.err(
            s.span(),
            "sample",
            "[sample] given but no axis is sampled ({ sample = [lo, hi] } or { sample_log = [lo, hi] })",
        ));
    }
    if sampled.len() > sobol_burley::NUM_DIMENSIONS as usize {
        return Err(ctx.whole("too many sampled axes"));
    }
    if !sampled.is_empty() && sampled.iter().all(|s| s.integer) {
        return Err(ctx.whole(format!(
            "field `{}`: every sampled axis is a whole-number field, so rounded draws repeat designs \
             (design_id must be unique in a sweep); list its values as a discrete axis instead",
            sampled[0].key
        )));
    }
    Ok(sample)
}

fn sample_table(ctx: &Ctx, s: &SV) -> Result<SampleSpec, SpecError> {
    let t = ctx.table(s, "sample")?;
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
            _ => return Err(ctx.err(m.span(), "sample.method", "allowed values are \"lhs\", \"sobol\"")),
        },
    };
    let int = |k: &str, lo: u64| -> Result<Option<u64>, SpecError> {
        match t.get(k) {
            None => Ok(None),
            Some(v) => match integer(v.get_ref()) {
                Some((false, n)) if n >= lo => Ok(Some(n)),
                _ => Err(ctx.err(
                    v.span(),
                    &format!("sample.{k}"),
                    format!("expected an integer in [{lo}, {}]", u64::MAX),
                )),
            },
        }
    };
    let count = int("count", 1)?.ok_or_else(|| {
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
            format!("Sobol supports at most {MAX_SOBOL_COUNT} points; use method = \"lhs\" for more"),
        ));
    }
    let seed = int("seed", 0)?.unwrap_or(0);
    Ok(SampleSpec { method, count, seed })
}

/// Phase 6a: η∞ < η0 over every combination of the axes.
fn check_viscosities(
    ctx: &Ctx,
    base: &Design,
    axes: &[Axis],
    sampled: &[SampledAxis],
) -> Result<(), SpecError> {
    let is = |t: Target, path: &str| matches!(t, Target::Design(f) if f.field == path);
    let has_axis = |path: &str| axes.iter().any(|b| is(b.target, path));
    let mut eta0 = vec![base.lubricant.eta0];
    let mut eta_inf = vec![base.lubricant.eta_inf];
    for a in axes {
        match (&a.target, &a.values) {
            (t, Values::Num(v)) if is(*t, "lubricant.eta0") => eta0 = v.clone(),
            (t, Values::Num(v)) if is(*t, "lubricant.eta_inf") => eta_inf = v.clone(),
            (Target::Lubricant, Values::Label(names)) => {
                let ls: Vec<Lubricant> = names.iter().filter_map(|n| Lubricant::preset(n)).collect();
                if !has_axis("lubricant.eta0") {
                    eta0 = ls.iter().map(|l| l.eta0).collect();
                }
                if !has_axis("lubricant.eta_inf") {
                    eta_inf = ls.iter().map(|l| l.eta_inf).collect();
                }
            }
            _ => {}
        }
    }
    for s in sampled {
        if is(s.target, "lubricant.eta0") {
            eta0 = vec![s.lo, s.hi];
        } else if is(s.target, "lubricant.eta_inf") {
            eta_inf = vec![s.lo, s.hi];
        }
    }
    let lo0 = eta0.iter().cloned().fold(f64::INFINITY, f64::min);
    let hi_inf = eta_inf.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    if hi_inf >= lo0 {
        return Err(ctx.whole(format!(
            "field `lubricant.eta_inf`: some combination has η∞ = {} Pa·s ≥ η0 = {} Pa·s; allowed: η∞ < η0",
            fmt_num(hi_inf),
            fmt_num(lo0)
        )));
    }
    Ok(())
}

/// Phase 6b: lubricant presets that differ only in fields the `lubricant.*` axes set give
/// the same designs twice (design_id must be unique in a sweep).
fn check_presets_distinct(ctx: &Ctx, part: &AxesPart) -> Result<(), SpecError> {
    let Some(axis) = part.axes.iter().find(|a| a.target == Target::Lubricant) else {
        return Ok(());
    };
    let Values::Label(names) = &axis.values else {
        return Ok(());
    };
    let set: Vec<&'static Field<Design>> = part
        .axes
        .iter()
        .map(|a| a.target)
        .chain(part.sampled.iter().map(|s| s.target))
        .filter_map(|t| match t {
            Target::Design(f) if f.field.starts_with("lubricant.") => Some(f),
            _ => None,
        })
        .collect();
    let masked: Vec<Vec<u64>> = names
        .iter()
        .map(|n| {
            let mut d = Design {
                lubricant: Lubricant::preset(n).expect("a checked preset"),
                ..Design::default()
            };
            for f in &set {
                (f.set)(&mut d, 0.0);
            }
            let l = d.lubricant;
            [l.eta0, l.eta_inf, l.cp, l.z1, l.tau_l0, l.zeta]
                .map(f64::to_bits)
                .to_vec()
        })
        .collect();
    if let Some((i, j)) = first_repeat(&masked, |m| m.clone()) {
        let fields: Vec<&str> = set.iter().map(|f| f.field).collect();
        return Err(ctx.err(
            part.spans["lubricant"].clone(),
            "lubricant",
            format!(
                "presets \"{}\" and \"{}\" differ only in fields the axes set ({}): designs would repeat, \
                 and design_id must be unique in a sweep",
                names[i],
                names[j],
                fields.join(", ")
            ),
        ));
    }
    Ok(())
}

/// Phase 7: the operating grid of every design's map.
fn parse_grid(ctx: &Ctx, doc: &DeTable) -> Result<Grid, SpecError> {
    let default = Grid {
        angle: Angle::Theta(
            [-30.0f64, -15.0, 0.0, 15.0, 30.0]
                .iter()
                .map(|d| d.to_radians())
                .collect(),
        ),
        torques: vec![50.0],
        speeds: vec![rpm_to_rad_s(2000.0)],
    };
    let Some(g) = doc.get("grid") else {
        return Ok(default);
    };
    let t = ctx.table(g, "grid")?;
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
    let num = |k: &str, r: &FieldInfo| -> Result<Option<Vec<f64>>, SpecError> {
        match t.get(k) {
            None => Ok(None),
            Some(v) => match parse_num(ctx, &format!("grid.{k}"), v, r, Role::Grid)? {
                NumSpec::Discrete(v) => Ok(Some(v)),
                NumSpec::Sampled { .. } => unreachable!("sampling refused for grids"),
            },
        }
    };
    let one_of = |a: &str, b: &str, message: &str| -> Result<(), SpecError> {
        match (t.get(a), t.get(b)) {
            (Some(_), Some(v)) => Err(ctx.err(v.span(), &format!("grid.{b}"), message)),
            _ => Ok(()),
        }
    };
    one_of(
        "theta_deg",
        "ratio",
        "give either grid.theta_deg or grid.ratio, not both",
    )?;
    let angle = match (num("theta_deg", &GRID_THETA_DEG)?, num("ratio", &GRID_RATIO)?) {
        (Some(th), _) => Angle::Theta(th.iter().map(|d| d.to_radians()).collect()),
        (None, Some(r)) => Angle::Ratio(r),
        (None, None) => default.angle,
    };
    let torques = num("input_torque", &GRID_TORQUE)?.unwrap_or(default.torques);
    one_of(
        "input_speed_rpm",
        "input_speed",
        "give either input_speed [rad/s] or input_speed_rpm, not both",
    )?;
    let speeds = match (
        num("input_speed", &GRID_SPEED)?,
        num("input_speed_rpm", &GRID_SPEED_RPM)?,
    ) {
        (Some(s), _) => s,
        (None, Some(r)) => r.into_iter().map(rpm_to_rad_s).collect(),
        (None, None) => default.speeds,
    };
    Ok(Grid {
        angle,
        torques,
        speeds,
    })
}

/// Phase 8: the number of designs (product of the discrete axes × the sample count).
fn count_designs(ctx: &Ctx, axes: &[Axis], sample: Option<SampleSpec>) -> Result<(u64, u64), SpecError> {
    let overflow = || ctx.whole("field `axes`: the product of the axes overflows 2^64 designs");
    let mut discrete: u64 = 1;
    for a in axes {
        discrete = discrete.checked_mul(a.values.len() as u64).ok_or_else(overflow)?;
    }
    let total = discrete
        .checked_mul(sample.map_or(1, |s| s.count))
        .ok_or_else(overflow)?;
    Ok((discrete, total))
}

/// Duration assumed for `full_load_100kmh` in estimates [s] (the paper's car: ≈ 8-12 s; it
/// stops at 100 km/h).
pub const FULL_LOAD_ESTIMATE_S: f64 = 12.0;

impl SweepSpec {
    /// Time steps of one design's launches, all requested profiles (drive cycles at their
    /// traces' own [`CYCLE_DT`]; the full-load launch taken as [`FULL_LOAD_ESTIMATE_S`]).
    pub fn launch_steps_per_design(&self) -> f64 {
        self.launches
            .iter()
            .map(|l| {
                let secs = if l == "full_load_100kmh" {
                    FULL_LOAD_ESTIMATE_S
                } else {
                    launch_profile(l).map_or(0.0, |p| p.duration())
                };
                let dt = if is_cycle(l) { CYCLE_DT } else { self.launch_dt };
                (secs / dt).floor() + 1.0
            })
            .sum()
    }

    /// Load and check a sweep file.
    pub fn load(path: &Path) -> Result<SweepSpec, SpecError> {
        let text = fields::read_text(path)?;
        Self::parse(&text, &path.display().to_string(), path.parent())
    }

    /// Parse and check sweep text; `file` names it in errors, `dir` resolves `base_file`
    /// and `[vehicle] file`.
    pub fn parse(text: &str, file: &str, dir: Option<&Path>) -> Result<SweepSpec, SpecError> {
        let ctx = Ctx {
            file: file.to_string(),
            text,
        };
        let (doc, name) = parse_document(&ctx)?;
        let doc = doc.get_ref();
        let (base, base_input) = parse_base(&ctx, doc, dir)?;
        let vehicle = parse_vehicle(&ctx, doc, dir)?;
        let axes = parse_axes(&ctx, doc)?;
        let sample = parse_sample(&ctx, doc, &axes.sampled)?;
        check_viscosities(&ctx, &base, &axes.axes, &axes.sampled)?;
        check_presets_distinct(&ctx, &axes)?;
        let grid = parse_grid(&ctx, doc)?;
        let (discrete_count, total) = count_designs(&ctx, &axes.axes, sample)?;
        Ok(SweepSpec {
            file: file.to_string(),
            text: text.to_string(),
            name,
            base,
            base_powertrain: vehicle.powertrain,
            vehicle: vehicle.vehicle,
            inputs: base_input.into_iter().chain(vehicle.input).collect(),
            launches: vehicle.launches,
            launch_dt: vehicle.dt,
            launch_cavity: vehicle.cavity,
            axes: axes.axes,
            sampled: axes.sampled,
            sample,
            grid,
            discrete_count,
            total,
        })
    }

    /// Refuse `--limit 0`, and sweeps too large to run without an explicit `--limit`.
    pub fn check_size(&self, limit: Option<u64>) -> Result<(), SpecError> {
        if limit == Some(0) {
            return Err(SpecError::Whole {
                file: self.file.clone(),
                message: "--limit 0 runs no design: allowed --limit N with N ≥ 1 (or no --limit)".into(),
            });
        }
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
