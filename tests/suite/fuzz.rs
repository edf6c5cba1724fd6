//! Fuzz: generated design, vehicle and sweep files (valid ones and ones broken on purpose) and
//! generated command lines. Every case must end without a panic; every rejected case must
//! name its field (the field it broke, at its FILE:LINE:COLUMN) or, for a file that is not
//! TOML or not UTF-8, the line and column; every accepted case must hold only finite values
//! inside their admissible ranges; a few small accepted sweeps run end to end and no float
//! column of any table they write holds a NaN.
//!
//! Deterministic: `TCVT_FUZZ_SEED` (default [`DEFAULT_SEED`]) and `TCVT_FUZZ_CASES` (default
//! [`DEFAULT_CASES`] file cases, split over design, vehicle and sweep files; flag and
//! end-to-end cases scale with it). A failure prints the seed, the case and the generated
//! file text. See docs/fuzz.md.

use crate::common;

use arrow::array::AsArray;
use arrow::datatypes::{DataType, Float64Type};
use rand::seq::IndexedRandom;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::Path;
use tcvt::design::{self, Design, Lubricant};
use tcvt::fields::{Field, FieldInfo};
use tcvt::sweep::spec::{self, Angle, Values, LAUNCHES};
use tcvt::sweep::SweepSpec;
use tcvt::vehicle::{self, Placement, Vehicle, DEFAULT_VEHICLE_TOML};

const DEFAULT_SEED: u64 = 0x7c47_f022;
const DEFAULT_CASES: usize = 1200;

type R = ChaCha8Rng;

fn seed() -> u64 {
    std::env::var("TCVT_FUZZ_SEED")
        .ok()
        .map(|s| s.trim().parse().expect("TCVT_FUZZ_SEED: an unsigned integer"))
        .unwrap_or(DEFAULT_SEED)
}

/// The backend of the end-to-end sweeps: `TCVT_FUZZ_BACKEND` (default cpu; gpu on a machine
/// with one checks the f32 path's tables too).
fn backend() -> String {
    std::env::var("TCVT_FUZZ_BACKEND").unwrap_or_else(|_| "cpu".into())
}

fn cases() -> usize {
    std::env::var("TCVT_FUZZ_CASES")
        .ok()
        .map(|s| s.trim().parse().expect("TCVT_FUZZ_CASES: an unsigned integer"))
        .unwrap_or(DEFAULT_CASES)
}

/// The generator of one test: the seed, on its own stream.
fn rng(stream: u64) -> R {
    let s = seed();
    println!(
        "fuzz: TCVT_FUZZ_SEED={s} TCVT_FUZZ_CASES={} (stream {stream})",
        cases()
    );
    let mut r = R::seed_from_u64(s);
    r.set_stream(stream);
    r
}

// ---------------------------------------------------------------------------------------
// Failures: collected per test, reported together with the generated text.

#[derive(Default)]
struct Failures {
    list: Vec<String>,
    total: usize,
}

impl Failures {
    fn add(&mut self, case: usize, what: &str, text: &[u8], problem: String) {
        self.total += 1;
        if self.list.len() < 8 {
            let mut t = String::from_utf8_lossy(text).into_owned();
            if t.len() > 6000 {
                let mut cut = 6000;
                while !t.is_char_boundary(cut) {
                    cut -= 1;
                }
                t.truncate(cut);
                t.push_str("\n… (clipped)");
            }
            self.list.push(format!(
                "case {case} [{what}]: {problem}\n--- generated text ---\n{t}\n--- end ---"
            ));
        }
    }

    fn finish(self, test: &str, ran: usize) {
        println!("fuzz {test}: {ran} cases, {} failures", self.total);
        assert!(
            self.total == 0,
            "fuzz {test}: {} of {ran} cases failed (TCVT_FUZZ_SEED={} TCVT_FUZZ_CASES={}):\n\n{}",
            self.total,
            seed(),
            cases(),
            self.list.join("\n\n")
        );
    }
}

fn panic_text(p: Box<dyn std::any::Any + Send>) -> String {
    p.downcast_ref::<String>()
        .cloned()
        .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
        .unwrap_or_else(|| "(non-text panic)".into())
}

// ---------------------------------------------------------------------------------------
// What a case expects.

/// The oracle of one case.
#[derive(Debug, Clone, Default)]
struct Expect {
    /// The mutation makes the file invalid: acceptance is a failure.
    reject: bool,
    /// A rejection must name every one of these (the field, the file key that led to it).
    all: Vec<String>,
    /// ... and at least one of these (when not empty).
    any: Vec<String>,
    /// ... at this `FILE:LINE:` (the line that was changed).
    line: Option<(String, usize)>,
    /// The case is valid (only valid values were generated): a rejection is a failure.
    accept: bool,
}

impl Expect {
    fn reject(names: &[&str]) -> Self {
        Expect {
            reject: true,
            all: names.iter().map(|s| s.to_string()).collect(),
            ..Default::default()
        }
    }
    fn accept() -> Self {
        Expect {
            accept: true,
            ..Default::default()
        }
    }
    fn either() -> Self {
        Expect::default()
    }
    fn at(mut self, file: &str, line: usize) -> Self {
        self.line = Some((file.to_string(), line));
        self
    }
}

/// `FILE:N:M` somewhere in `msg`.
fn has_location(msg: &str, file: &str) -> bool {
    msg.match_indices(file).any(|(i, _)| {
        let rest = &msg[i + file.len()..];
        let mut parts = rest.splitn(4, ':');
        parts.next() == Some("")
            && parts
                .next()
                .is_some_and(|l| !l.is_empty() && l.bytes().all(|b| b.is_ascii_digit()))
            && parts
                .next()
                .is_some_and(|c| !c.is_empty() && c.bytes().all(|b| b.is_ascii_digit()))
    })
}

/// A backquoted name (`field`) in a message: how every error names a field or key.
fn names_a_field(msg: &str) -> bool {
    let parts: Vec<&str> = msg.split('`').collect();
    parts
        .iter()
        .enumerate()
        .skip(1)
        .step_by(2)
        .any(|(i, name)| i + 1 < parts.len() && !name.is_empty() && !name.contains('\n'))
}

/// Check a rejection's message against the oracle; `file` is the name the case gave its text.
fn judge_error(msg: &str, file: &str, text: &[u8], e: &Expect) -> Result<(), String> {
    if e.accept {
        return Err(format!("a valid file was rejected: {msg}"));
    }
    if !msg.contains(file) {
        return Err(format!("the error does not name the file {file:?}: {msg}"));
    }
    if msg.len() > 6000 {
        return Err(format!(
            "error of {} bytes (echoed input is not clipped?)",
            msg.len()
        ));
    }
    if let Some((f, l)) = &e.line {
        if !msg.contains(&format!("{f}:{l}:")) {
            return Err(format!("the error does not point at {f}:{l}: {msg}"));
        }
    }
    for n in &e.all {
        if !msg.contains(n.as_str()) {
            return Err(format!("the error does not name {n:?}: {msg}"));
        }
    }
    if !e.any.is_empty() && !e.any.iter().any(|n| msg.contains(n.as_str())) {
        return Err(format!("the error names none of {:?}: {msg}", e.any));
    }
    if std::str::from_utf8(text).is_err() {
        if !(msg.contains("byte offset") && has_location(msg, file)) {
            return Err(format!(
                "a UTF-8 error without line, column and byte offset: {msg}"
            ));
        }
    } else if let Err(syntax) = toml::de::DeTable::parse(std::str::from_utf8(text).unwrap()) {
        if !has_location(msg, file) {
            return Err(format!(
                "a TOML syntax error without FILE:LINE:COLUMN: {msg}\n(the syntax error: {syntax})"
            ));
        }
    } else if !names_a_field(msg) {
        return Err(format!("the error names no field: {msg}"));
    }
    Ok(())
}

// ---------------------------------------------------------------------------------------
// Values.

/// The part of a field's range the generator draws valid values from: its bounds, except
/// where a cross-field rule would bite (η∞ < η0 for any preset; engine idle ≥ the
/// full-load curve's first speed, 800 rpm, and below the maximum speed; the battery's
/// soc_min < soc_max and soc_initial within them, around the defaults 0.3, 0.8 and 0.6).
fn safe_range(field: &str, info: &FieldInfo) -> (f64, f64) {
    match field {
        "lubricant.eta0" => (1.5e-3, info.bounds.hi),
        "lubricant.eta_inf" => (info.bounds.lo, 1e-3),
        "battery.soc_min" => (info.bounds.lo, 0.3),
        "battery.soc_max" => (0.8, info.bounds.hi),
        "battery.soc_initial" => (0.3, 0.8),
        "engine.idle_speed_rpm" => (800.0, 3000.0),
        "engine.max_speed_rpm" => (3500.0, info.bounds.hi),
        _ => (info.bounds.lo, info.bounds.hi),
    }
}

/// A valid value of a field, as TOML writes it: often an end of the range (when closed),
/// log-uniform over wide positive ranges.
fn valid_value(rng: &mut R, field: &str, info: &FieldInfo) -> f64 {
    let (lo, hi) = safe_range(field, info);
    let b = info.bounds;
    if info.integer {
        let (l, h) = (lo.ceil() as i64, hi.floor() as i64);
        return rng.random_range(l..=h) as f64;
    }
    let edge = rng.random_range(0..8);
    if edge == 0 && !b.lo_open && lo == b.lo {
        return lo;
    }
    if edge == 1 && !b.hi_open && hi == b.hi {
        return hi;
    }
    let v = if lo > 0.0 && hi / lo > 100.0 {
        (lo.ln() + rng.random::<f64>() * (hi.ln() - lo.ln())).exp()
    } else {
        lo + rng.random::<f64>() * (hi - lo)
    };
    // Never an open end, nor outside after rounding.
    let v = v.clamp(lo, hi);
    if (b.lo_open && v <= b.lo) || (b.hi_open && v >= b.hi) {
        (lo + hi) / 2.0
    } else {
        v
    }
}

/// f64 as a TOML float literal (round-trips exactly).
fn lit(v: f64) -> String {
    if v.is_nan() {
        return "nan".into();
    }
    if v.is_infinite() {
        return if v > 0.0 { "inf".into() } else { "-inf".into() };
    }
    let s = format!("{v:?}");
    if s.contains('.') || s.contains('e') || s.contains("inf") || s.contains("nan") {
        s
    } else {
        format!("{s}.0")
    }
}

/// A value of the field as the file writes it (whole numbers as TOML integers).
fn lit_for(info: &FieldInfo, v: f64) -> String {
    if info.integer && v.fract() == 0.0 && v.abs() < 1e15 {
        format!("{}", v as i64)
    } else {
        lit(v)
    }
}

/// A value outside the field's range (as TOML text): below, above, an open end, a NaN or
/// an infinity, a huge number, a fraction for a whole-number field.
fn bad_number(rng: &mut R, info: &FieldInfo) -> String {
    let b = info.bounds;
    let mut c: Vec<String> = vec![
        lit(b.lo - (b.lo.abs() + 1.0) * rng.random_range(0.01..10.0)),
        lit(b.hi + (b.hi.abs() + 1.0) * rng.random_range(0.01..10.0)),
        "nan".into(),
        "-nan".into(),
        "inf".into(),
        "-inf".into(),
        "1e308".into(),
        "-1.7976931348623157e308".into(),
    ];
    if b.lo_open {
        c.push(lit(b.lo));
    }
    if b.hi_open {
        c.push(lit(b.hi));
    }
    if info.integer {
        c.push(lit(b.lo + 0.5));
    }
    c.choose(rng).unwrap().clone()
}

/// Text that no number field accepts: strings, booleans, tables, dates, nested arrays.
const WRONG_TYPES: &[&str] = &[
    "\"0.04\"",
    "'lots'",
    "true",
    "{ x = 1 }",
    "1979-05-27T07:32:00Z",
    "07:32:00",
    "[[1.0]]",
    "\"\"",
];

/// Text that is not a TOML value, or a number TOML cannot hold.
const NOT_VALUES: &[&str] = &[
    "1e400",
    "99999999999999999999",
    "-99999999999999999999",
    "0x",
    "1.",
    ".5",
    "1__0",
    "++1",
    "=",
    "",
    "\"unterminated",
];

// ---------------------------------------------------------------------------------------
// TOML files as lines: `key = value` entries with their section, for design and vehicle files.

#[derive(Debug, Clone)]
struct Entry {
    /// 0-based index of the first line.
    line: usize,
    /// Lines the value spans (a multi-line array).
    lines: usize,
    /// Dotted path (`body.mass`).
    path: String,
    key: String,
}

fn entries(text: &str) -> Vec<Entry> {
    let lines: Vec<&str> = text.lines().collect();
    let mut out = Vec::new();
    let mut section = String::new();
    let mut i = 0;
    while i < lines.len() {
        let l = lines[i].trim();
        if l.starts_with('[') && l.ends_with(']') && !l.contains('=') {
            section = l.trim_matches(|c| c == '[' || c == ']').to_string();
        } else if let Some((k, v)) = l.split_once('=') {
            let key = k.trim().to_string();
            if !key.is_empty() && !key.starts_with('#') {
                let v = v.split('#').next().unwrap().trim();
                let mut span = 1;
                if v.starts_with('[') {
                    let mut depth: i32 = 0;
                    let mut j = i;
                    loop {
                        let seg = if j == i {
                            v
                        } else {
                            lines[j].split('#').next().unwrap()
                        };
                        depth += seg.matches('[').count() as i32 - seg.matches(']').count() as i32;
                        if depth <= 0 || j + 1 >= lines.len() {
                            break;
                        }
                        j += 1;
                    }
                    span = j - i + 1;
                }
                let path = if section.is_empty() {
                    key.clone()
                } else {
                    format!("{section}.{key}")
                };
                out.push(Entry {
                    line: i,
                    lines: span,
                    path,
                    key,
                });
                i += span;
                continue;
            }
        }
        i += 1;
    }
    out
}

/// `text` with entry `e`'s value replaced by `value`.
fn set_value(text: &str, e: &Entry, value: &str) -> String {
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    let first = &lines[e.line];
    let indent = &first[..first.len() - first.trim_start().len()];
    let new = format!("{indent}{} = {value}", e.key);
    lines.splice(e.line..e.line + e.lines, [new]);
    lines.join("\n") + "\n"
}

fn insert_line(text: &str, at: usize, line: &str) -> String {
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    lines.insert(at.min(lines.len()), line.to_string());
    lines.join("\n") + "\n"
}

fn remove_lines(text: &str, at: usize, n: usize) -> String {
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    lines.drain(at..(at + n).min(lines.len()));
    lines.join("\n") + "\n"
}

/// A random char boundary of `text`.
fn boundary(rng: &mut R, text: &str) -> usize {
    let mut at = rng.random_range(0..=text.len());
    while !text.is_char_boundary(at) {
        at -= 1;
    }
    at
}

const GARBAGE: &[&str] = &[
    "=",
    "[",
    "]",
    "[[",
    "\"",
    "'",
    "{",
    "}",
    ",",
    "\n[x]\n",
    "\n=\n",
    "#",
    "\t",
    "\u{0}",
    "\u{7f}",
    "é",
    "\u{feff}",
    "\r",
    "\\",
    "..",
    " = 1",
    "\n\n[geometry]\n",
];

/// The line (1-based) of byte offset `at`.
fn line_of(text: &[u8], at: usize) -> usize {
    text[..at].iter().filter(|b| **b == b'\n').count() + 1
}

// ---------------------------------------------------------------------------------------
// Design and vehicle files.

/// What a file kind knows about itself.
/// A loader's verdict: refused (its message), or accepted (and an invariant the accepted
/// value breaks, if any).
type Outcome = Result<Result<(), String>, String>;

fn outcome<T, E: std::fmt::Display>(r: Result<T, E>, ok: fn(&T) -> Result<(), String>) -> Outcome {
    r.map(|v| ok(&v)).map_err(|e| e.to_string())
}

trait FileKind {
    const NAME: &'static str;
    /// The built-in file, every field at its default.
    fn default_text() -> String;
    /// A valid file with a few fields at random valid values.
    fn valid(rng: &mut R) -> String;
    /// The registry entry of a dotted path.
    fn info(path: &str) -> Option<FieldInfo>;
    fn parse(text: &str, file: &str) -> Outcome;
    fn load(path: &Path) -> Outcome;
    /// Whether serde fills the entry in when absent: the built-in file loads without it.
    fn optional(path: &str) -> bool {
        let text = Self::default_text();
        entries(&text)
            .iter()
            .filter(|e| e.path == path)
            .any(|e| Self::parse(&remove_lines(&text, e.line, e.lines), "o").is_ok())
    }
}

struct DesignFile;
struct VehicleFile;

fn check_fields<T>(fields: &'static [Field<T>], v: &T) -> Result<(), String> {
    for f in fields {
        let x = (f.get)(v);
        if !f.contains(x) {
            return Err(format!("accepted `{}` = {x}, outside {}", f.field, f.describe()));
        }
    }
    Ok(())
}

fn design_ok(d: &Design) -> Result<(), String> {
    check_fields(design::RANGES, d)?;
    if d.lubricant.eta_inf >= d.lubricant.eta0 {
        return Err("accepted η∞ ≥ η0".into());
    }
    Ok(())
}

fn vehicle_ok(v: &Vehicle) -> Result<(), String> {
    check_fields(vehicle::RANGES, v)?;
    let e = &v.engine;
    let tables = [
        &e.full_load_speed_rpm,
        &e.full_load_torque,
        &e.fuel_map_speed_rpm,
        &e.fuel_map_torque,
    ];
    if tables.iter().any(|t| t.iter().any(|x| !x.is_finite()))
        || e.fuel_map_g_per_s.iter().flatten().any(|x| !x.is_finite())
    {
        return Err("accepted a non-finite engine table value".into());
    }
    Ok(())
}

impl FileKind for DesignFile {
    const NAME: &'static str = "design.toml";
    fn default_text() -> String {
        Design::default().to_toml_string()
    }
    fn valid(rng: &mut R) -> String {
        let mut d = Design::default();
        if rng.random_bool(0.3) {
            d.lubricant = Lubricant::preset(Lubricant::PRESETS.choose(rng).unwrap()).unwrap();
        }
        for _ in 0..rng.random_range(0..5) {
            let f = design::RANGES.choose(rng).unwrap();
            (f.set)(&mut d, valid_value(rng, f.field, f));
        }
        if rng.random_bool(0.3) {
            d.geometry.roller_rolling_radius = *[
                design::RollerRollingRadius::Exact,
                design::RollerRollingRadius::Paper,
            ]
            .choose(rng)
            .unwrap();
        }
        d.to_toml_string()
    }
    fn info(path: &str) -> Option<FieldInfo> {
        design::range_of(path).map(|f| f.info)
    }
    fn parse(text: &str, file: &str) -> Outcome {
        outcome(Design::from_toml_str(text, Path::new(file)), design_ok)
    }
    fn load(path: &Path) -> Outcome {
        outcome(Design::load(path), design_ok)
    }
}

impl FileKind for VehicleFile {
    const NAME: &'static str = "vehicle.toml";
    fn default_text() -> String {
        DEFAULT_VEHICLE_TOML.to_string()
    }
    fn valid(rng: &mut R) -> String {
        let mut text = Self::default_text();
        for _ in 0..rng.random_range(0..5) {
            let es = entries(&text);
            let e = es.choose(rng).unwrap().clone();
            if let Some(info) = Self::info(&e.path) {
                let v = valid_value(rng, &e.path, &info);
                text = set_value(&text, &e, &lit_for(&info, v));
            }
        }
        text
    }
    fn info(path: &str) -> Option<FieldInfo> {
        tcvt::fields::find(vehicle::RANGES, path).map(|f| f.info)
    }
    fn parse(text: &str, file: &str) -> Outcome {
        outcome(Vehicle::from_toml_str(text, Path::new(file)), vehicle_ok)
    }
    fn load(path: &Path) -> Outcome {
        outcome(Vehicle::load(path), vehicle_ok)
    }
}

/// A broken (or valid) design or vehicle file: its bytes, what was done, the oracle.
struct FileCase {
    bytes: Vec<u8>,
    what: String,
    expect: Expect,
}

/// One generated design or vehicle file named `file` in errors.
fn file_case<K: FileKind>(rng: &mut R, file: &str) -> FileCase {
    let text = K::valid(rng);
    let es = entries(&text);
    let e = es.choose(rng).unwrap().clone();
    let line = e.line + 1;
    let info = K::info(&e.path);
    let array = text.lines().nth(e.line).unwrap().contains('[') && info.is_none();
    let case = |t: String, what: String, expect: Expect| FileCase {
        bytes: t.into_bytes(),
        what,
        expect,
    };
    match rng.random_range(0..20) {
        0 | 1 => case(text, "valid".into(), Expect::accept()),
        2..=4 if info.is_some() => {
            let info = info.unwrap();
            let bad = bad_number(rng, &info);
            case(
                set_value(&text, &e, &bad),
                format!("{} = {bad} (out of range)", e.path),
                Expect::reject(&[&e.path]).at(file, line),
            )
        }
        5 | 6 => {
            let bad = *WRONG_TYPES.choose(rng).unwrap();
            case(
                set_value(&text, &e, bad),
                format!("{} = {bad} (wrong type)", e.path),
                Expect::reject(&[&e.path]).at(file, line),
            )
        }
        7 => {
            let bad = *NOT_VALUES.choose(rng).unwrap();
            case(
                set_value(&text, &e, bad),
                format!("{} = {bad} (not a value)", e.path),
                Expect::reject(&[]).at(file, line),
            )
        }
        8 => {
            let expect = if K::optional(&e.path) {
                Expect::accept()
            } else {
                Expect::reject(&[&e.key])
            };
            case(
                remove_lines(&text, e.line, e.lines),
                format!("{} removed", e.path),
                expect,
            )
        }
        9 => {
            let long = rng.random_bool(0.2);
            let key = if long {
                format!("k{}", "x".repeat(rng.random_range(100..100_000)))
            } else {
                format!("{}_{}", e.key, ["x", "typo", "2"].choose(rng).unwrap())
            };
            let shown: String = key.chars().take(40).collect();
            case(
                insert_line(&text, e.line + e.lines, &format!("{key} = 1.0")),
                format!("unknown key {shown}… after {}", e.path),
                Expect::reject(&[&shown]).at(file, line + e.lines),
            )
        }
        10 => {
            let l = text.lines().nth(e.line).unwrap().to_string();
            case(
                insert_line(&text, e.line + e.lines, &l),
                format!("{} given twice", e.path),
                Expect::reject(&[]),
            )
        }
        11 => {
            let headers: Vec<(usize, String)> = text
                .lines()
                .enumerate()
                .filter(|(_, l)| l.starts_with('[') && l.ends_with(']'))
                .map(|(i, l)| (i, l.to_string()))
                .collect();
            let (i, h) = headers.choose(rng).unwrap().clone();
            let name = h.trim_matches(|c| c == '[' || c == ']').to_string();
            if rng.random_bool(0.5) {
                let t = text + "\n" + &h + "\n";
                case(t, format!("section {h} twice"), Expect::reject(&[]))
            } else {
                let new = format!("{name}s");
                let t = remove_lines(&text, i, 1);
                let t = insert_line(&t, i, &format!("[{new}]"));
                case(
                    t,
                    format!("section {h} renamed [{new}]"),
                    Expect::reject(&[&new]).at(file, i + 1),
                )
            }
        }
        12 => {
            let at = boundary(rng, &text);
            case(
                text[..at].to_string(),
                format!("truncated at byte {at}"),
                Expect::either(),
            )
        }
        13 => {
            let at = boundary(rng, &text);
            let g = *GARBAGE.choose(rng).unwrap();
            let t = format!("{}{g}{}", &text[..at], &text[at..]);
            case(t, format!("{g:?} inserted at byte {at}"), Expect::either())
        }
        14 => {
            let at = boundary(rng, &text);
            let junk: &[u8] = [
                &b"\xff"[..],
                b"\xc3\x28",
                b"\xe2\x82",
                b"\xf0\x28\x8c\xbc",
                b"\x80",
            ]
            .choose(rng)
            .unwrap();
            let mut b = text.as_bytes()[..at].to_vec();
            b.extend_from_slice(junk);
            b.extend_from_slice(&text.as_bytes()[at..]);
            let l = line_of(&b, at);
            FileCase {
                bytes: b,
                what: format!("bytes {junk:?} (not UTF-8) at byte {at}"),
                expect: Expect::reject(&["byte offset"]).at(file, l),
            }
        }
        15 if array => {
            // An engine table: empty, one value, a NaN, a negative, unsorted, short, ragged.
            let cur = text.lines().nth(e.line).unwrap();
            let vals: Vec<String> = cur
                .split_once('[')
                .map(|(_, v)| {
                    v.trim_end_matches(']')
                        .split(',')
                        .map(|s| s.trim().to_string())
                        .collect()
                })
                .unwrap_or_default();
            let pick = rng.random_range(0..7);
            let new = match (pick, e.lines > 1) {
                (_, true) => ["[]", "[[]]", "[[0.1, 0.2]]", "[[nan]]", "[[-1.0, 0.5]]"]
                    .choose(rng)
                    .unwrap()
                    .to_string(),
                (0, _) => "[]".into(),
                (1, _) => format!("[{}]", vals[0]),
                (2, _) => format!("[{}, nan]", vals.join(", ")),
                (3, _) => format!("[-5.0, {}]", vals[1..].join(", ")),
                (4, _) => format!("[{}]", vals.iter().rev().cloned().collect::<Vec<_>>().join(", ")),
                (5, _) => format!("[{}]", vals[..vals.len() - 1].join(", ")),
                _ => format!("[{}, inf]", vals[..vals.len() - 1].join(", ")),
            };
            case(
                set_value(&text, &e, &new),
                format!("{} = {new}", e.path),
                Expect {
                    any: vec![e.path.clone(), "engine.".into()],
                    // Torques need not increase: reversed, the curve is still valid.
                    reject: !(pick == 4 && e.path == "engine.full_load_torque"),
                    ..Default::default()
                },
            )
        }
        16 => {
            // Windows line ends: still the same file.
            case(
                text.replace('\n', "\r\n"),
                "CRLF line ends".into(),
                Expect::accept(),
            )
        }
        17 if K::NAME == "vehicle.toml" => {
            let t = text.replace("power = ", "max_power = ");
            case(
                t,
                "renamed key motor.max_power".into(),
                Expect::reject(&["motor.max_power", "motor.power"]),
            )
        }
        17 | 18 if e.path == "geometry.roller_rolling_radius" || rng.random_bool(0.3) => {
            let rrr = entries(&text)
                .into_iter()
                .find(|x| x.path == "geometry.roller_rolling_radius");
            match rrr {
                Some(r) => {
                    let bad = *["\"banana\"", "\"Exact\"", "3", "\"\""].choose(rng).unwrap();
                    case(
                        set_value(&text, &r, bad),
                        format!("roller_rolling_radius = {bad}"),
                        Expect::reject(&["roller_rolling_radius"]).at(file, r.line + 1),
                    )
                }
                None => case(String::new(), "empty file".into(), Expect::reject(&[])),
            }
        }
        _ => {
            // Two mutations of values at once: the error names one of them.
            let e2 = es.choose(rng).unwrap().clone();
            let t = set_value(&text, &e, WRONG_TYPES.choose(rng).unwrap());
            let es2 = entries(&t);
            let e2 = es2.iter().find(|x| x.path == e2.path).unwrap_or(&es2[0]).clone();
            let t = set_value(&t, &e2, "nan");
            case(
                t,
                format!("{} wrong type and {} = nan", e.path, e2.path),
                Expect {
                    any: vec![e.path.clone(), e2.path.clone()],
                    ..Expect::reject(&[])
                },
            )
        }
    }
}

/// Judge one parse outcome.
fn judge(out: std::thread::Result<Outcome>, file: &str, c: &FileCase) -> Result<bool, String> {
    match out {
        Err(p) => Err(format!("PANIC: {}", panic_text(p))),
        Ok(Ok(Err(broken))) => Err(format!("accepted with an invariant broken: {broken}")),
        Ok(Ok(Ok(()))) if c.expect.reject => Err("accepted, but the file is invalid".into()),
        Ok(Ok(Ok(()))) => Ok(true),
        Ok(Err(msg)) => judge_error(&msg, file, &c.bytes, &c.expect).map(|()| false),
    }
}

fn run_file_cases<K: FileKind>(stream: u64, n: usize) {
    let mut rng = rng(stream);
    let dir = tempfile::tempdir().unwrap();
    let mut fails = Failures::default();
    let (mut accepted, mut rejected) = (0, 0);
    for i in 0..n {
        let name = format!("fuzz/{}", K::NAME);
        let mut c = file_case::<K>(&mut rng, &name);
        // Mostly in memory; non-UTF-8 bytes (and a tenth of the rest) through a file.
        let text = std::str::from_utf8(&c.bytes)
            .ok()
            .filter(|_| rng.random_bool(0.9));
        let (out, file) = match text {
            Some(t) => (catch_unwind(AssertUnwindSafe(|| K::parse(t, &name))), name),
            None => {
                let p = dir.path().join(K::NAME);
                std::fs::write(&p, &c.bytes).unwrap();
                let f = p.display().to_string();
                if let Some((_, l)) = c.expect.line.take() {
                    c.expect.line = Some((f.clone(), l));
                }
                (catch_unwind(AssertUnwindSafe(|| K::load(&p))), f)
            }
        };
        match judge(out, &file, &c) {
            Ok(true) => accepted += 1,
            Ok(false) => rejected += 1,
            Err(p) => fails.add(i, &c.what, &c.bytes, p),
        }
    }
    println!("fuzz {}: {accepted} accepted, {rejected} rejected", K::NAME);
    fails.finish(K::NAME, n);
}

#[test]
fn design_files() {
    run_file_cases::<DesignFile>(1, cases() * 3 / 10);
}

#[test]
fn vehicle_files() {
    run_file_cases::<VehicleFile>(2, cases() / 4);
}

// ---------------------------------------------------------------------------------------
// Sweep files: generated line by line, each line knowing the field it sets.

#[derive(Debug, Clone)]
enum Val {
    Scalar(String),
    List(Vec<String>),
    Range {
        kind: &'static str,
        lo: String,
        hi: String,
        count: Option<String>,
    },
}

impl Val {
    fn render(&self) -> String {
        match self {
            Val::Scalar(s) => s.clone(),
            Val::List(v) => format!("[{}]", v.join(", ")),
            Val::Range { kind, lo, hi, count } => match count {
                Some(c) => format!("{{ {kind} = [{lo}, {hi}], count = {c} }}"),
                None => format!("{{ {kind} = [{lo}, {hi}] }}"),
            },
        }
    }
}

/// One line of a sweep file.
#[derive(Debug, Clone)]
struct SLine {
    /// The key as written (a header line: the whole line).
    key: String,
    val: Option<Val>,
    /// The section the line is in ("" before the first header).
    section: String,
    /// The field as errors name it (`geometry.cavity_radius`, `grid.theta_deg`, ...).
    field: Option<String>,
    info: Option<FieldInfo>,
    /// An axis: its values must be distinct.
    axis: bool,
    /// A label field: the values it takes.
    labels: Option<Vec<&'static str>>,
}

impl SLine {
    fn header(name: &str) -> Self {
        SLine {
            key: format!("[{name}]"),
            val: None,
            section: name.to_string(),
            field: None,
            info: None,
            axis: false,
            labels: None,
        }
    }
    fn is_header(&self) -> bool {
        self.val.is_none() && self.key.starts_with('[')
    }
    fn render(&self) -> String {
        match &self.val {
            None => self.key.clone(),
            Some(v) => format!("{} = {}", self.key, v.render()),
        }
    }
}

/// A generated sweep: its lines and the files it names.
#[derive(Debug, Clone, Default)]
struct Sweep {
    lines: Vec<SLine>,
    base: Option<Vec<u8>>,
    vehicle: Option<Vec<u8>>,
}

impl Sweep {
    fn text(&self) -> String {
        self.lines.iter().map(|l| l.render() + "\n").collect()
    }
    fn push(&mut self, section: &str, key: &str, val: Val, field: &str) -> &mut SLine {
        self.lines.push(SLine {
            key: key.to_string(),
            val: Some(val),
            section: section.to_string(),
            field: Some(field.to_string()),
            info: None,
            axis: false,
            labels: None,
        });
        self.lines.last_mut().unwrap()
    }
    fn has_header(&self, name: &str) -> bool {
        self.lines.iter().any(|l| l.is_header() && l.section == name)
    }
}

const SWEEP_FILE: &str = "fuzz/sweep.toml";

/// The bounds of a grid key, read from the error a value of 1e300 gets (the grid's ranges
/// are not public; reading them keeps this test in step when they change).
fn grid_info(key: &'static str) -> FieldInfo {
    let e = SweepSpec::parse(&format!("[grid]\n{key} = [1e300]\n"), "p.toml", None)
        .unwrap_err()
        .to_string();
    let r = e
        .split("admissible range ")
        .nth(1)
        .unwrap_or_else(|| panic!("{key}: no range in {e}"));
    let (lo_open, rest) = (r.starts_with('('), &r[1..]);
    let (lo, rest) = rest.split_once(", ").unwrap();
    let close = rest.find([']', ')']).unwrap();
    let hi = &rest[..close];
    FieldInfo {
        field: key,
        unit: "",
        bounds: tcvt::fields::Bounds {
            lo: lo.parse().unwrap(),
            lo_open,
            hi: hi.parse().unwrap(),
            hi_open: rest[close..].starts_with(')'),
        },
        integer: false,
        why: "",
    }
}

/// `n` distinct valid values of a field as TOML text.
fn distinct_values(rng: &mut R, field: &str, info: &FieldInfo, n: usize) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    let mut tries = 0;
    while out.len() < n && tries < 50 {
        tries += 1;
        let v = lit_for(info, valid_value(rng, field, info));
        let x: f64 = v.parse().unwrap();
        if !out.iter().any(|o| o.parse::<f64>().unwrap() == x) {
            out.push(v);
        }
    }
    out
}

/// A numeric spec of a field: a list, a linear or log range, or (on an axis) a sampled
/// range; small when `small`.
fn num_val(rng: &mut R, field: &str, info: &FieldInfo, axis: bool, small: bool) -> (Val, bool) {
    let max = if small { 3 } else { 5 };
    let form = if info.integer { 0 } else { rng.random_range(0..5) };
    let (lo, hi) = {
        let mut v = distinct_values(rng, field, info, 2);
        v.sort_by(|a, b| a.parse::<f64>().unwrap().total_cmp(&b.parse::<f64>().unwrap()));
        (v[0].clone(), v.last().unwrap().clone())
    };
    let positive = lo.parse::<f64>().unwrap() > 0.0;
    match form {
        1 | 2 if lo != hi => {
            let kind = if form == 2 && positive { "log" } else { "linear" };
            let c = rng.random_range(1..=max);
            (
                Val::Range {
                    kind,
                    lo,
                    hi,
                    count: Some(c.to_string()),
                },
                false,
            )
        }
        3 if axis && lo != hi => {
            let kind = if positive && rng.random_bool(0.5) {
                "sample_log"
            } else {
                "sample"
            };
            (
                Val::Range {
                    kind,
                    lo,
                    hi,
                    count: None,
                },
                true,
            )
        }
        _ => {
            let n = rng.random_range(1..=max);
            (Val::List(distinct_values(rng, field, info, n)), false)
        }
    }
}

fn label_list(rng: &mut R, labels: &[&'static str]) -> Vec<String> {
    let n = rng.random_range(1..=labels.len().min(3));
    let mut v: Vec<&str> = labels.to_vec();
    // A random subset, in random order.
    for i in (1..v.len()).rev() {
        v.swap(i, rng.random_range(0..=i));
    }
    v[..n].iter().map(|s| format!("\"{s}\"")).collect()
}

fn placements() -> Vec<&'static str> {
    Placement::ALL.iter().map(|p| p.as_str()).collect()
}

/// A valid sweep; `small` keeps it quick to run (few designs and points, coarse launches).
fn gen_sweep(rng: &mut R, small: bool) -> Sweep {
    let mut s = Sweep::default();
    s.push("", "name", Val::Scalar("\"fuzz\"".into()), "name");
    if rng.random_bool(0.2) {
        s.push(
            "",
            "description",
            Val::Scalar("\"generated\"".into()),
            "description",
        );
    }
    if rng.random_bool(0.25) {
        s.base = Some(DesignFile::valid(rng).into_bytes());
        s.push("", "base_file", Val::Scalar("\"base.toml\"".into()), "base_file");
    }
    if rng.random_bool(0.35) {
        s.lines.push(SLine::header("base"));
        let mut used: Vec<&str> = Vec::new();
        for _ in 0..rng.random_range(1..=3) {
            if rng.random_bool(0.2) && !used.iter().any(|u| u.starts_with("lubricant")) {
                used.push("lubricant");
                let l = s.push(
                    "base",
                    "lubricant",
                    Val::Scalar(format!("\"{}\"", Lubricant::PRESETS.choose(rng).unwrap())),
                    "base.lubricant",
                );
                l.labels = Some(Lubricant::PRESETS.to_vec());
                continue;
            }
            let f = design::RANGES.choose(rng).unwrap();
            // `lubricant = "preset"` and `lubricant.eta0 = …` cannot share a TOML table.
            let lub = |k: &str| k.starts_with("lubricant");
            if used.contains(&f.field) || (lub(f.field) && used.contains(&"lubricant")) {
                continue;
            }
            used.push(f.field);
            let v = lit_for(f, valid_value(rng, f.field, f));
            let l = s.push("base", f.field, Val::Scalar(v), &format!("base.{}", f.field));
            l.info = Some(f.info);
        }
    }
    if rng.random_bool(0.45) {
        s.lines.push(SLine::header("vehicle"));
        if rng.random_bool(0.3) {
            s.vehicle = Some(VehicleFile::valid(rng).into_bytes());
            s.push(
                "vehicle",
                "file",
                Val::Scalar("\"veh.toml\"".into()),
                "vehicle.file",
            );
        }
        if rng.random_bool(0.5) {
            let p = *placements().choose(rng).unwrap();
            let l = s.push(
                "vehicle",
                "placement",
                Val::Scalar(format!("\"{p}\"")),
                "vehicle.placement",
            );
            l.labels = Some(placements());
        }
        if rng.random_bool(if small { 0.3 } else { 0.4 }) {
            let n = if small { 1 } else { rng.random_range(0..=2) };
            let v = label_list(rng, LAUNCHES);
            s.push(
                "vehicle",
                "launches",
                Val::List(v[..n.min(v.len())].to_vec()),
                "vehicle.launches",
            );
        }
        if small || rng.random_bool(0.4) {
            let dt = if small {
                rng.random_range(0.25..=1.0)
            } else {
                valid_value(rng, "vehicle.dt", &spec::LAUNCH_DT)
            };
            let l = s.push("vehicle", "dt", Val::Scalar(lit(dt)), "vehicle.dt");
            l.info = Some(spec::LAUNCH_DT);
        }
        let mut used: Vec<&str> = Vec::new();
        for _ in 0..rng.random_range(0..=2) {
            let f = vehicle::RANGES.choose(rng).unwrap();
            // An inline `motor = { … }` cannot be extended by `motor.x = …`.
            let motor = |k: &str| k.starts_with("motor.");
            if used.contains(&f.field) || (motor(f.field) && used.iter().any(|u| motor(u))) {
                continue;
            }
            used.push(f.field);
            let v = lit_for(f, valid_value(rng, f.field, f));
            let field = format!("vehicle.{}", f.field);
            let l = match f.field.split_once('.') {
                // The motor as an inline table, as the default sweep writes it.
                Some(("motor", k)) if rng.random_bool(0.5) => {
                    let l = s.push(
                        "vehicle",
                        "motor",
                        Val::Scalar(format!("{{ {k} = {v} }}")),
                        &field,
                    );
                    l.info = None;
                    continue;
                }
                _ => s.push("vehicle", f.field, Val::Scalar(v), &field),
            };
            l.info = Some(f.info);
        }
    }
    // Axes.
    let mut quoted: Vec<SLine> = Vec::new();
    let mut nested: Vec<(String, SLine)> = Vec::new();
    let mut sampled = 0;
    let mut continuous_sampled = false;
    if rng.random_bool(0.85) {
        let mut used: Vec<String> = Vec::new();
        for _ in 0..rng.random_range(0..=3) {
            let pick = rng.random_range(0..10);
            let (key, info, labels): (String, Option<FieldInfo>, Option<Vec<&'static str>>) = match pick {
                0 => ("lubricant".into(), None, Some(Lubricant::PRESETS.to_vec())),
                1 => ("placement".into(), None, Some(placements())),
                2 => (
                    "geometry.roller_rolling_radius".into(),
                    None,
                    Some(vec!["exact", "paper"]),
                ),
                3 => {
                    let f = spec::POWERTRAIN.choose(rng).unwrap();
                    (f.field.into(), Some(f.info), None)
                }
                _ => {
                    let f = design::RANGES.choose(rng).unwrap();
                    (f.field.into(), Some(f.info), None)
                }
            };
            let lub = |k: &str| k.starts_with("lubricant");
            if used.contains(&key) || (lub(&key) && used.iter().any(|u| lub(u))) {
                continue;
            }
            used.push(key.clone());
            let mut line = SLine {
                key: String::new(),
                val: None,
                section: "axes".into(),
                field: Some(key.clone()),
                info,
                axis: true,
                labels: labels.clone(),
            };
            match (info, labels) {
                (Some(info), _) => {
                    let (v, is_sampled) = num_val(rng, &key, &info, true, small);
                    if is_sampled {
                        sampled += 1;
                        continuous_sampled |= !info.integer;
                    }
                    line.val = Some(v);
                }
                (None, Some(l)) => line.val = Some(Val::List(label_list(rng, &l))),
                _ => unreachable!(),
            }
            match key.split_once('.') {
                Some((table, leaf)) if rng.random_bool(0.25) => {
                    line.key = leaf.to_string();
                    line.section = format!("axes.{table}");
                    nested.push((table.to_string(), line));
                }
                _ => {
                    line.key = format!("{key:?}");
                    quoted.push(line);
                }
            }
        }
        s.lines.push(SLine::header("axes"));
        s.lines.extend(quoted);
        nested.sort_by(|a, b| a.0.cmp(&b.0));
        let mut last = String::new();
        for (table, line) in nested {
            if table != last {
                s.lines.push(SLine::header(&format!("axes.{table}")));
                last = table;
            }
            s.lines.push(line);
        }
    }
    assert!(
        sampled == 0 || continuous_sampled,
        "integer axes are never sampled here"
    );
    if sampled > 0 {
        s.lines.push(SLine::header("sample"));
        let sobol = rng.random_bool(0.5);
        if sobol || rng.random_bool(0.5) {
            let m = if sobol { "\"sobol\"" } else { "\"lhs\"" };
            s.push("sample", "method", Val::Scalar(m.into()), "sample.method");
        }
        let count = if small {
            rng.random_range(1..=4)
        } else {
            rng.random_range(1..=if sobol { 65536 } else { 1_000_000 })
        };
        s.push("sample", "count", Val::Scalar(count.to_string()), "sample.count");
        if rng.random_bool(0.6) {
            let seed = *[0, 1, rng.random::<u64>() >> 1, u64::MAX].choose(rng).unwrap();
            s.push("sample", "seed", Val::Scalar(seed.to_string()), "sample.seed");
        }
    }
    if rng.random_bool(0.8) {
        s.lines.push(SLine::header("grid"));
        let angle = if rng.random_bool(0.75) {
            "theta_deg"
        } else {
            "ratio"
        };
        let speed = if rng.random_bool(0.5) {
            "input_speed_rpm"
        } else {
            "input_speed"
        };
        for key in [angle, "input_torque", speed] {
            if rng.random_bool(0.25) {
                continue;
            }
            let info = grid_info(key);
            let field = format!("grid.{key}");
            let (v, _) = num_val(rng, &field, &info, false, small);
            let l = s.push("grid", key, v, &field);
            l.info = Some(info);
        }
    }
    s
}

/// Lines of the sweep that carry a value (optionally: only those matching `f`).
fn value_lines(s: &Sweep, f: impl Fn(&SLine) -> bool) -> Vec<usize> {
    (0..s.lines.len())
        .filter(|&i| s.lines[i].val.is_some() && f(&s.lines[i]))
        .collect()
}

/// Where a new line of `section` goes (after its last line), or None without the section.
fn end_of(s: &Sweep, section: &str) -> Option<usize> {
    if section.is_empty() {
        return Some(
            s.lines
                .iter()
                .position(|l| l.is_header())
                .unwrap_or(s.lines.len()),
        );
    }
    let i = s
        .lines
        .iter()
        .position(|l| l.is_header() && l.section == section)?;
    let mut j = i + 1;
    while j < s.lines.len() && !s.lines[j].is_header() {
        j += 1;
    }
    Some(j)
}

fn raw(section: &str, text: &str) -> SLine {
    SLine {
        key: text.to_string(),
        val: None,
        section: section.to_string(),
        field: None,
        info: None,
        axis: false,
        labels: None,
    }
}

/// A sweep case: the sweep, what was done to it, the oracle.
struct SweepCase {
    sweep: Sweep,
    /// The sweep's bytes when they are not its lines (truncated, not UTF-8, ...).
    bytes: Option<Vec<u8>>,
    what: String,
    expect: Expect,
}

fn sweep_case(rng: &mut R) -> SweepCase {
    let mut s = gen_sweep(rng, false);
    let mut what = String::from("valid");
    let mut expect = Expect::accept();
    let mut bytes = None;
    let pick = rng.random_range(0..24);
    match pick {
        0..=3 => {}
        // A value outside its range, or of the wrong type, in a numeric line.
        4..=7 => {
            let ls = value_lines(&s, |l| l.info.is_some());
            if let Some(&i) = ls.choose(rng) {
                let info = s.lines[i].info.unwrap();
                let field = s.lines[i].field.clone().unwrap();
                let wrong = rng.random_bool(0.3);
                let bad = if wrong {
                    WRONG_TYPES.choose(rng).unwrap().to_string()
                } else {
                    bad_number(rng, &info)
                };
                let v = s.lines[i].val.as_mut().unwrap();
                match v {
                    Val::Scalar(x) => *x = bad.clone(),
                    Val::List(xs) if wrong && rng.random_bool(0.5) => *v = Val::Scalar(bad.clone()),
                    Val::List(xs) => {
                        let k = rng.random_range(0..xs.len());
                        xs[k] = bad.clone();
                    }
                    Val::Range { lo, hi, .. } => {
                        if wrong && rng.random_bool(0.5) {
                            *v = Val::Scalar(bad.clone());
                        } else if rng.random_bool(0.5) {
                            *lo = bad.clone();
                        } else {
                            *hi = bad.clone();
                        }
                    }
                }
                what = format!("{field}: {bad}");
                expect = refuse(field, i);
            }
        }
        // An empty list, a repeated value on an axis, a broken count.
        8 | 9 => {
            let ls = value_lines(&s, |l| l.axis || l.section == "grid");
            if let Some(&i) = ls.choose(rng) {
                let field = s.lines[i].field.clone().unwrap();
                let axis = s.lines[i].axis;
                let v = s.lines[i].val.as_mut().unwrap();
                let done = match v {
                    Val::List(xs) if axis && rng.random_bool(0.5) => {
                        let d = xs[0].clone();
                        xs.push(d);
                        "a value repeated"
                    }
                    Val::Range { count: Some(c), .. } => {
                        *c = ["0", "-1", "2.5", "\"3\"", "20000000", "[2]"]
                            .choose(rng)
                            .unwrap()
                            .to_string();
                        "a bad count"
                    }
                    Val::Range { kind, lo, hi, .. } if rng.random_bool(0.5) => {
                        *hi = lo.clone();
                        if !kind.starts_with("sample") {
                            *v = Val::Range {
                                kind,
                                lo: lo.clone(),
                                hi: lo.clone(),
                                count: Some("3".into()),
                            };
                        }
                        "an empty range"
                    }
                    _ => {
                        *v = Val::List(Vec::new());
                        "an empty list"
                    }
                };
                what = format!("{field}: {done}");
                expect = refuse(field, i);
            }
        }
        // A label that is not one, or a list where one value goes.
        10 => {
            let ls = value_lines(&s, |l| l.labels.is_some());
            if let Some(&i) = ls.choose(rng) {
                let field = s.lines[i].field.clone().unwrap();
                let bad = ["\"olive_oil\"", "3", "[]", "\"\"", "\"p9_roof\"", "[\"a\", 1]"]
                    .choose(rng)
                    .unwrap()
                    .to_string();
                let v = s.lines[i].val.as_mut().unwrap();
                let bad = match v {
                    Val::Scalar(x) if rng.random_bool(0.3) => {
                        let two = format!("[{x}, {x}]");
                        *x = two.clone();
                        two
                    }
                    Val::List(xs) if rng.random_bool(0.3) => {
                        xs.push(xs[0].clone());
                        "a repeated label".into()
                    }
                    _ => {
                        *v = Val::Scalar(bad.clone());
                        bad
                    }
                };
                what = format!("{field}: {bad}");
                expect = refuse(field, i);
            }
        }
        // An unknown key in a section that the file has.
        11 => {
            let long = "k".repeat(rng.random_range(100..50_000));
            let opts: Vec<(&str, String, String)> = vec![
                ("", "nmae = \"x\"".into(), "nmae".into()),
                ("", format!("{long} = 1"), long[..40].into()),
                (
                    "axes",
                    "\"geometry.cavity_radiu\" = [0.04]".into(),
                    "geometry.cavity_radiu".into(),
                ),
                ("axes", format!("\"{long}\" = [1.0]"), long[..40].into()),
                ("grid", "theta = [0.0]".into(), "grid.theta".into()),
                ("vehicle", "mass = 1000.0".into(), "vehicle.mass".into()),
                (
                    "vehicle",
                    "motor.max_power = 1000.0".into(),
                    "motor.max_power".into(),
                ),
                (
                    "base",
                    "geometry.cavity_radus = 0.04".into(),
                    "base.geometry.cavity_radus".into(),
                ),
                ("sample", "seeds = 1".into(), "sample.seeds".into()),
            ];
            let (sec, line, name) = opts.choose(rng).unwrap().clone();
            if let Some(j) = end_of(&s, sec) {
                s.lines.insert(j, raw(sec, &line));
                what = format!("unknown key {} in [{sec}]", clip40(&line));
                expect = refuse(name, j);
            }
        }
        // An axis given twice: quoted and under [axes.TABLE] (D8).
        12 => {
            let ls = value_lines(&s, |l| {
                l.axis && l.section == "axes" && l.field.as_ref().unwrap().contains('.')
            });
            if let Some(&i) = ls.choose(rng) {
                let field = s.lines[i].field.clone().unwrap();
                let (table, leaf) = field.split_once('.').unwrap();
                if !s.has_header(&format!("axes.{table}")) {
                    let v = s.lines[i].val.clone().unwrap().render();
                    s.lines.push(SLine::header(&format!("axes.{table}")));
                    s.lines
                        .push(raw(&format!("axes.{table}"), &format!("{leaf} = {v}")));
                    what = format!("axis {field} twice");
                    expect = Expect::reject(&[&field]);
                }
            }
        }
        // A file the sweep names: missing, or broken.
        13 | 14 => {
            let key = if s.base.is_some() && (s.vehicle.is_none() || rng.random_bool(0.5)) {
                "base_file"
            } else if s.vehicle.is_some() {
                "vehicle.file"
            } else {
                ""
            };
            if key.is_empty() {
                s.lines.insert(1, raw("", "base_file = \"missing.toml\""));
                what = "base_file names a missing file".into();
                expect = Expect {
                    all: vec!["base_file".into(), "missing.toml".into()],
                    ..refuse("base_file", 1)
                };
            } else {
                let inner = if key == "base_file" {
                    file_case::<DesignFile>(rng, "base.toml")
                } else {
                    file_case::<VehicleFile>(rng, "veh.toml")
                };
                let mut e = inner.expect.clone();
                e.line = None;
                if e.reject || !e.accept {
                    e.all.push(key.into());
                }
                *(if key == "base_file" {
                    &mut s.base
                } else {
                    &mut s.vehicle
                }) = Some(inner.bytes);
                what = format!("{key}: {}", inner.what);
                expect = e;
            }
        }
        // [sample] and sampled axes out of step, and bad sample keys.
        15 => {
            let sampled: Vec<String> = s
                .lines
                .iter()
                .filter(|l| matches!(&l.val, Some(Val::Range { count: None, .. })) && l.axis)
                .map(|l| l.field.clone().unwrap())
                .collect();
            if let Some(h) = s
                .lines
                .iter()
                .position(|l| l.is_header() && l.section == "sample")
            {
                if rng.random_bool(0.5) {
                    s.lines.retain(|l| l.section != "sample");
                    what = "sampled axes without [sample]".into();
                    expect = Expect {
                        reject: true,
                        any: sampled,
                        ..Default::default()
                    };
                } else {
                    let (k, v) = [
                        ("count", "0"),
                        ("count", "-3"),
                        ("count", "1.5"),
                        ("count", "\"many\""),
                        ("method", "\"halton\""),
                        ("method", "3"),
                        ("seed", "-1"),
                        ("seed", "18446744073709551616"),
                        ("seed", "0.5"),
                    ]
                    .choose(rng)
                    .copied()
                    .unwrap();
                    s.lines.retain(|l| !(l.section == "sample" && l.key == k));
                    s.lines.insert(h + 1, raw("sample", &format!("{k} = {v}")));
                    what = format!("sample.{k} = {v}");
                    expect = refuse(format!("sample.{k}"), h + 1);
                }
            } else {
                s.lines.push(SLine::header("sample"));
                s.lines.push(raw("sample", "count = 3"));
                what = "[sample] without a sampled axis".into();
                expect = Expect::reject(&["sample"]);
            }
        }
        // Grid keys that exclude each other; a sampled grid.
        16 => {
            if let Some(j) = end_of(&s, "grid") {
                let (line, names): (&str, &[&str]) = *[
                    (
                        "theta_deg = [0.0]\nratio = [1.0]",
                        &["grid.ratio", "grid.theta_deg"][..],
                    ),
                    (
                        "input_speed = [300.0]\ninput_speed_rpm = [2000.0]",
                        &["grid.input_speed"][..],
                    ),
                    (
                        "input_torque = { sample = [1.0, 2.0] }",
                        &["grid.input_torque"][..],
                    ),
                ]
                .choose(rng)
                .unwrap();
                for l in line.lines().rev() {
                    let k = l.split(" = ").next().unwrap();
                    s.lines.retain(|x| !(x.section == "grid" && x.key == k));
                    let j = j.min(end_of(&s, "grid").unwrap());
                    s.lines.insert(j, raw("grid", l));
                }
                what = format!("grid: {line}");
                expect = Expect {
                    reject: true,
                    any: names.iter().map(|s| s.to_string()).collect(),
                    ..Default::default()
                };
            }
        }
        // η∞ ≥ η0 somewhere in the sweep.
        17 => {
            let has_eta = s
                .lines
                .iter()
                .any(|l| l.field.as_deref().is_some_and(|f| f.contains("eta")));
            if let (false, Some(j)) = (has_eta, end_of(&s, "axes")) {
                s.lines
                    .insert(j, raw("axes", "\"lubricant.eta_inf\" = [1e-5, 0.5]"));
                s.lines
                    .insert(j, raw("axes", "\"lubricant.eta0\" = [0.002, 1.0]"));
                what = "η∞ above η0 on an axis".into();
                expect = Expect::reject(&["lubricant.eta_inf"]);
            }
        }
        // More designs than 2^64.
        18 => {
            if let Some(j) = end_of(&s, "axes") {
                let used: Vec<String> = s.lines.iter().filter_map(|l| l.field.clone()).collect();
                let free = design::RANGES
                    .iter()
                    .filter(|f| !f.integer && !used.iter().any(|u| u.contains(f.field)));
                for f in free.take(7) {
                    let (lo, hi) = safe_range(f.field, f);
                    let mid = |t: f64| lit(lo + (hi - lo) * t);
                    let line = format!(
                        "{:?} = {{ linear = [{}, {}], count = 1000 }}",
                        f.field,
                        mid(0.1),
                        mid(0.9)
                    );
                    s.lines.insert(j, raw("axes", &line));
                }
                what = "7 axes of 1000 values".into();
                expect = Expect::reject(&["axes"]);
            }
        }
        // Wrong types at the top and for whole sections.
        19 => {
            let (line, name) = *[
                ("name = 3", "name"),
                ("description = [\"a\"]", "description"),
                ("axes = 1", "axes"),
                ("grid = \"x\"", "grid"),
                ("vehicle = []", "vehicle"),
                ("base = true", "base"),
                ("base_file = 3", "base_file"),
            ]
            .choose(rng)
            .unwrap();
            let k = line.split(" = ").next().unwrap();
            if !s.has_header(k) {
                s.lines.retain(|l| !(l.section.is_empty() && l.key == k));
                s.lines.insert(0, raw("", line));
                what = line.into();
                expect = refuse(name, 0);
            }
        }
        // Bytes: truncated, garbage, not UTF-8; a line dropped or doubled.
        _ => {
            let text = s.text();
            match pick {
                20 => {
                    let at = boundary(rng, &text);
                    bytes = Some(text.as_bytes()[..at].to_vec());
                    what = format!("truncated at byte {at}");
                }
                21 => {
                    let at = boundary(rng, &text);
                    let g = *GARBAGE.choose(rng).unwrap();
                    bytes = Some(format!("{}{g}{}", &text[..at], &text[at..]).into_bytes());
                    what = format!("{g:?} inserted at byte {at}");
                }
                22 => {
                    let at = boundary(rng, &text);
                    let mut b = text.as_bytes()[..at].to_vec();
                    b.extend_from_slice(b"\xff\xfe");
                    b.extend_from_slice(&text.as_bytes()[at..]);
                    let l = line_of(&b, at);
                    bytes = Some(b);
                    what = format!("not UTF-8 at byte {at}");
                    expect = Expect::reject(&["byte offset"]).at(SWEEP_FILE, l);
                    return SweepCase {
                        sweep: s,
                        bytes,
                        what,
                        expect,
                    };
                }
                _ => {
                    let i = rng.random_range(0..s.lines.len());
                    if rng.random_bool(0.5) {
                        what = format!("line {} dropped: {}", i + 1, clip40(&s.lines[i].render()));
                        s.lines.remove(i);
                    } else {
                        what = format!("line {} doubled: {}", i + 1, clip40(&s.lines[i].render()));
                        let l = s.lines[i].clone();
                        s.lines.insert(i, l);
                    }
                }
            }
            expect = Expect::either();
        }
    }
    SweepCase {
        sweep: s,
        bytes,
        what,
        expect,
    }
}

/// The sweep must be refused, naming `field` at line `i` (0-based) of the sweep file.
fn refuse(field: impl Into<String>, i: usize) -> Expect {
    Expect {
        reject: true,
        all: vec![field.into()],
        ..Expect::either().at(SWEEP_FILE, i + 1)
    }
}

fn clip40(s: &str) -> String {
    s.chars().take(40).collect()
}

/// An accepted sweep holds only finite values inside their ranges, distinct axis values,
/// and the design count its axes make.
fn sweep_ok(s: &SweepSpec) -> Result<(), String> {
    design_ok(&s.base)?;
    vehicle_ok(&s.vehicle)?;
    if !spec::LAUNCH_DT.contains(s.launch_dt) {
        return Err(format!("accepted dt = {}", s.launch_dt));
    }
    let mut discrete: u64 = 1;
    for a in &s.axes {
        discrete *= a.values.len() as u64;
        match &a.values {
            Values::Num(v) => {
                let info = a.target.info().unwrap();
                if let Some(x) = v.iter().find(|x| !info.contains(**x)) {
                    return Err(format!("accepted axis {} value {x}", a.key));
                }
                let mut w = v.clone();
                w.sort_by(f64::total_cmp);
                if w.windows(2).any(|p| p[0] == p[1]) {
                    return Err(format!("accepted a repeated value on axis {}", a.key));
                }
            }
            Values::Label(v) => {
                let allowed = a.target.labels();
                if let Some(x) = v.iter().find(|x| !allowed.contains(&x.as_str())) {
                    return Err(format!("accepted axis {} label {x}", a.key));
                }
                let mut w = v.clone();
                w.sort();
                w.dedup();
                if w.len() != v.len() {
                    return Err(format!("accepted a repeated label on axis {}", a.key));
                }
            }
        }
        if a.values.is_empty() {
            return Err(format!("accepted an empty axis {}", a.key));
        }
    }
    for a in &s.sampled {
        let info = a.target.info().unwrap();
        if !(info.contains(a.lo) && info.contains(a.hi) && a.lo < a.hi) {
            return Err(format!("accepted sampled axis {} [{}, {}]", a.key, a.lo, a.hi));
        }
    }
    let g = &s.grid;
    let angles = match &g.angle {
        Angle::Theta(v) | Angle::Ratio(v) => v,
    };
    for (name, v) in [("angle", angles), ("torque", &g.torques), ("speed", &g.speeds)] {
        if v.is_empty() || v.iter().any(|x| !x.is_finite()) {
            return Err(format!("accepted grid {name} {v:?}"));
        }
    }
    // Torques run both ways (negative: reverse power flow), within the field's ±100 kN·m.
    if g.speeds.iter().any(|x| *x <= 0.0) || g.torques.iter().any(|x| x.abs() > 1e5) {
        return Err("accepted a grid speed ≤ 0 or |torque| > 1e5 N·m".into());
    }
    let pt = &s.base_powertrain;
    if ![pt.motor_power, pt.motor_max_speed, pt.motor_lambda]
        .iter()
        .all(|x| x.is_finite())
    {
        return Err("accepted a non-finite motor".into());
    }
    if discrete != s.discrete_count || s.total != discrete * s.sample.map_or(1, |x| x.count) {
        return Err(format!(
            "design count {} (discrete {}) for axes of product {discrete}",
            s.total, s.discrete_count
        ));
    }
    Ok(())
}

/// Write the files a sweep names into `dir` (and remove those it does not name).
fn write_inputs(dir: &Path, s: &Sweep) {
    for (name, b) in [("base.toml", &s.base), ("veh.toml", &s.vehicle)] {
        let p = dir.join(name);
        match b {
            Some(b) => std::fs::write(&p, b).unwrap(),
            None => {
                let _ = std::fs::remove_file(&p);
            }
        }
    }
}

#[test]
fn sweep_files() {
    let mut rng = rng(3);
    let n = cases() * 45 / 100;
    let dir = tempfile::tempdir().unwrap();
    let mut fails = Failures::default();
    let (mut accepted, mut rejected) = (0, 0);
    for i in 0..n {
        let mut c = sweep_case(&mut rng);
        write_inputs(dir.path(), &c.sweep);
        let bytes = c.bytes.clone().unwrap_or_else(|| c.sweep.text().into_bytes());
        let in_memory = std::str::from_utf8(&bytes).ok().filter(|_| rng.random_bool(0.9));
        let (out, file) = match in_memory {
            Some(t) => (
                catch_unwind(AssertUnwindSafe(|| {
                    SweepSpec::parse(t, SWEEP_FILE, Some(dir.path()))
                })),
                SWEEP_FILE.to_string(),
            ),
            None => {
                let p = dir.path().join("sweep.toml");
                std::fs::write(&p, &bytes).unwrap();
                let f = p.display().to_string();
                if let Some((_, l)) = c.expect.line.take() {
                    c.expect.line = Some((f.clone(), l));
                }
                (catch_unwind(AssertUnwindSafe(|| SweepSpec::load(&p))), f)
            }
        };
        let verdict = match out {
            Err(p) => Err(format!("PANIC: {}", panic_text(p))),
            Ok(Ok(spec)) => match sweep_ok(&spec) {
                Err(b) => Err(format!("accepted with an invariant broken: {b}")),
                Ok(()) if c.expect.reject => Err("accepted, but the sweep is invalid".into()),
                Ok(()) => Ok(true),
            },
            Ok(Err(e)) => judge_error(&e.to_string(), &file, &bytes, &c.expect).map(|()| false),
        };
        match verdict {
            Ok(true) => accepted += 1,
            Ok(false) => rejected += 1,
            Err(p) => {
                let mut shown = bytes.clone();
                for (name, b) in [("base.toml", &c.sweep.base), ("veh.toml", &c.sweep.vehicle)] {
                    if let Some(b) = b {
                        shown.extend_from_slice(format!("\n--- {name} ---\n").as_bytes());
                        shown.extend_from_slice(b);
                    }
                }
                fails.add(i, &c.what, &shown, p)
            }
        }
    }
    println!("fuzz sweep: {accepted} accepted, {rejected} rejected");
    fails.finish("sweep", n);
}

// ---------------------------------------------------------------------------------------
// Tables: no NaN in any float column of any Parquet file a run writes.

/// Every Parquet file under `dir`, and the float columns among them that hold a NaN.
fn nan_columns(dir: &Path) -> (usize, Vec<String>) {
    let mut files = 0;
    let mut bad = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        let Ok(rd) = std::fs::read_dir(&d) else { continue };
        for e in rd {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
                continue;
            }
            if p.extension().is_none_or(|x| x != "parquet") {
                continue;
            }
            files += 1;
            for b in common::read(&p) {
                for (f, c) in b.schema().fields().iter().zip(b.columns()) {
                    // Every float column is f64 (output::columns::Kind has no f32).
                    assert!(!matches!(c.data_type(), DataType::Float32 | DataType::Float16));
                    let nan =
                        |a: &arrow::array::Float64Array| a.iter().flatten().filter(|x| x.is_nan()).count();
                    let n = c.as_primitive_opt::<Float64Type>().map_or(0, nan);
                    if n > 0 {
                        bad.push(format!("{}: column {} has {n} NaN", p.display(), f.name()));
                    }
                }
            }
        }
    }
    (files, bad)
}

#[test]
fn accepted_sweeps_run_without_nan() {
    let mut rng = rng(4);
    let n = (cases() / 60).max(5);
    let dir = tempfile::tempdir().unwrap();
    let mut fails = Failures::default();
    let (mut ran, mut tables, mut tries) = (0, 0, 0);
    while ran < n && tries < 50 * n {
        tries += 1;
        let s = gen_sweep(&mut rng, true);
        let case = dir.path().join(format!("case{tries}"));
        std::fs::create_dir_all(&case).unwrap();
        write_inputs(&case, &s);
        let text = s.text();
        let file = case.join("sweep.toml");
        std::fs::write(&file, &text).unwrap();
        let spec = match SweepSpec::load(&file) {
            Ok(spec) => spec,
            Err(e) => {
                fails.add(
                    tries,
                    "valid small sweep",
                    text.as_bytes(),
                    format!("rejected: {e}"),
                );
                continue;
            }
        };
        if spec.grid.points() > 27 {
            continue;
        }
        ran += 1;
        let out = case.join("out");
        let limit = rng.random_range(1..=3).to_string();
        let mut extra = vec!["--limit", &limit, "--quiet"];
        if rng.random_bool(0.3) {
            extra.extend(["--chunk", "1"]);
        }
        let o = common::tcvt()
            .arg("sweep")
            .arg(&file)
            .arg("-o")
            .arg(&out)
            .args(["--backend", &backend()])
            .args(&extra)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        if !o.status.success() || err.contains("panicked") {
            fails.add(
                tries,
                "tcvt sweep",
                text.as_bytes(),
                format!("{}: {err}", o.status),
            );
            continue;
        }
        let (files, nan) = nan_columns(&out);
        tables += files;
        if files == 0 {
            fails.add(
                tries,
                "tcvt sweep",
                text.as_bytes(),
                "no Parquet table written".into(),
            );
        }
        if !nan.is_empty() {
            fails.add(tries, "tcvt sweep", text.as_bytes(), nan.join("\n"));
        }
    }
    println!(
        "fuzz end-to-end: {ran} sweeps run on {}, {tables} Parquet files read back",
        backend()
    );
    assert!(
        ran >= n,
        "only {ran} of {n} small sweeps generated in {tries} tries"
    );
    fails.finish("end-to-end sweeps", ran);
}

// ---------------------------------------------------------------------------------------
// Flags: generated command lines of the binary.

/// One flag of a generated command line: good values and bad ones.
struct Flag {
    name: &'static str,
    good: fn(&mut R) -> String,
    bad: &'static [&'static str],
}

fn uni(rng: &mut R, lo: f64, hi: f64) -> String {
    format!("{}", rng.random_range(lo..hi))
}

const POINT_FLAGS: &[Flag] = &[
    Flag {
        name: "--theta-deg",
        good: |r| uni(r, -60.0, 60.0),
        bad: &["90", "-90", "nan", "inf", "abc", "", "1e999", "-1e308", "0x10"],
    },
    Flag {
        name: "--input-speed",
        good: |r| format!("{}", 10f64.powf(r.random_range(-1.0..4.0))),
        bad: &["0", "-1", "nan", "inf", "x", "1e999", "-0"],
    },
    Flag {
        name: "--input-torque",
        good: |r| uni(r, 0.0, 500.0),
        bad: &["-1", "nan", "-inf", "1,5", "inf"],
    },
    Flag {
        name: "--alpha-deg",
        good: |r| uni(r, -1.0, 1.0),
        bad: &["10", "-10", "nan", "x"],
    },
    Flag {
        name: "--beta-deg",
        good: |r| uni(r, -1.0, 1.0),
        bad: &["10", "-10.5", "NaN", ""],
    },
    Flag {
        name: "--roller-rolling-radius",
        good: |r| ["exact", "paper"].choose(r).unwrap().to_string(),
        bad: &["Exact", "", "banana"],
    },
];

const SWEEP_FLAGS: &[Flag] = &[
    Flag {
        name: "--backend",
        good: |_| "cpu".into(),
        bad: &["gpu2", "CPU", ""],
    },
    Flag {
        name: "--limit",
        good: |r| r.random_range(1..=4).to_string(),
        bad: &["0", "-1", "abc", "1.5", "18446744073709551616"],
    },
    Flag {
        name: "--chunk",
        good: |r| r.random_range(1..=4).to_string(),
        bad: &["0", "-2", "x"],
    },
    Flag {
        name: "--shard",
        good: |r| ["1/1", "1/2", "2/2", " 1/1"].choose(r).unwrap().to_string(),
        bad: &["0/1", "3/2", "1/0", "a/b", "1", "2/1", "1/4294967296"],
    },
    Flag {
        name: "--shards",
        good: |_| String::new(),
        bad: &["2", "0", "x"],
    },
];

const ACCEL_FLAGS: &[Flag] = &[
    Flag {
        name: "--dt",
        good: |_| "0.5".into(),
        bad: &["0", "-0.1", "1e-300", "nan", "2", "x", "inf"],
    },
    Flag {
        name: "--preload",
        good: |r| uni(r, 0.0, 1000.0),
        bad: &["-1", "nan", "1e7", "inf"],
    },
    Flag {
        name: "--placement",
        good: |r| {
            ["none", "p4_wheels", "p3_driveshaft"]
                .choose(r)
                .unwrap()
                .to_string()
        },
        bad: &["p9", "none,", "", "NONE"],
    },
    Flag {
        name: "--profile",
        good: |_| "paper".into(),
        bad: &["csv:/nonexistent/fuzz.csv", "fast", ""],
    },
];

/// A command line from `flags`: each flag absent, good or bad; `must_bad` forces one bad.
fn flag_args(rng: &mut R, flags: &[Flag], must_bad: bool) -> (Vec<String>, Vec<String>) {
    let mut args = Vec::new();
    let mut bad = Vec::new();
    let forced = must_bad.then(|| rng.random_range(0..flags.len()));
    for (i, f) in flags.iter().enumerate() {
        let roll = rng.random_range(0..10);
        let is_bad = forced == Some(i) || (forced.is_none() && roll == 0);
        if is_bad {
            let v = *f.bad.choose(rng).unwrap();
            args.push(format!("{}={v}", f.name));
            bad.push(f.name.to_string());
            bad.push(f.name.trim_start_matches('-').to_string());
            // A value that names a file is named as the file.
            let v = v.strip_prefix("csv:").unwrap_or(v);
            if !v.is_empty() {
                bad.push(v.to_string());
            }
        } else if roll < 5 {
            let v = (f.good)(rng);
            if !v.is_empty() {
                args.push(format!("{}={v}", f.name));
            }
        }
    }
    (args, bad)
}

/// `FLAG=FILE` for a generated design file (valid or broken) written to `path`; a file the
/// loader refuses is a bad input, named by its path. Returns the file's text.
fn design_arg(rng: &mut R, path: &Path, flag: &str, args: &mut Vec<String>, bad: &mut Vec<String>) -> String {
    let c = file_case::<DesignFile>(rng, "x");
    std::fs::write(path, &c.bytes).unwrap();
    args.push(format!("{flag}={}", path.display()));
    if Design::load(path).is_err() {
        bad.push(path.display().to_string());
    }
    String::from_utf8_lossy(&c.bytes).into_owned()
}

/// A tiny sweep for the flag cases: one design, three points.
const TINY_SWEEP: &str = "name = \"tiny\"\n[grid]\ntheta_deg = [-20.0, 0.0, 20.0]\n";

#[test]
fn flags() {
    let mut rng = rng(5);
    let n = (cases() / 15).max(20);
    let dir = tempfile::tempdir().unwrap();
    let tiny = dir.path().join("tiny.toml");
    std::fs::write(&tiny, TINY_SWEEP).unwrap();
    let mut fails = Failures::default();
    let mut exits = [0usize; 3];
    for i in 0..n {
        let mut args: Vec<String> = Vec::new();
        let mut bad: Vec<String> = Vec::new();
        let mut out = None;
        let mut json = false;
        let mut shown = String::new();
        match rng.random_range(0..20) {
            0..=7 => {
                args.push("point".into());
                let (a, b) = flag_args(&mut rng, POINT_FLAGS, false);
                args.extend(a);
                bad.extend(b);
                if rng.random_bool(0.2) {
                    shown = design_arg(
                        &mut rng,
                        &dir.path().join(format!("d{i}.toml")),
                        "--design",
                        &mut args,
                        &mut bad,
                    );
                }
                if bad.is_empty() {
                    args.push("--json".into());
                    json = true;
                }
            }
            8..=13 => {
                let o = dir.path().join(format!("out{i}"));
                args.extend([
                    "sweep".into(),
                    tiny.display().to_string(),
                    "-o".into(),
                    o.display().to_string(),
                ]);
                let (a, b) = flag_args(&mut rng, SWEEP_FLAGS, false);
                if !a.iter().any(|x| x.starts_with("--backend")) {
                    args.push("--backend=cpu".into());
                }
                args.extend(a);
                bad.extend(b);
                if rng.random_bool(0.3) {
                    args.push("--dry-run".into());
                }
                args.push("--quiet".into());
                out = Some(o);
            }
            14 | 15 => {
                args.push("design".into());
                if rng.random_bool(0.5) {
                    let l = if rng.random_bool(0.7) {
                        Lubricant::PRESETS.choose(&mut rng).unwrap()
                    } else {
                        bad.extend(["--lubricant".into(), "olive".into()]);
                        "olive"
                    };
                    args.push(format!("--lubricant={l}"));
                }
                if rng.random_bool(0.5) {
                    shown = design_arg(
                        &mut rng,
                        &dir.path().join(format!("d{i}.toml")),
                        "--from",
                        &mut args,
                        &mut bad,
                    );
                }
            }
            16..=18 => {
                let o = dir.path().join(format!("accel{i}"));
                args.extend([
                    "accel".into(),
                    "--no-halving".into(),
                    "--no-plots".into(),
                    "--backend=cpu".into(),
                ]);
                args.push(format!("--out={}", o.display()));
                if rng.random_bool(0.3) {
                    // A broken vehicle file is the bad input.
                    let c = loop {
                        let c = file_case::<VehicleFile>(&mut rng, "x");
                        if c.expect.reject {
                            break c;
                        }
                    };
                    let p = dir.path().join(format!("v{i}.toml"));
                    std::fs::write(&p, &c.bytes).unwrap();
                    args.push(format!("--vehicle={}", p.display()));
                    bad.push(p.display().to_string());
                    shown = String::from_utf8_lossy(&c.bytes).into_owned();
                    let (a, b) = flag_args(&mut rng, ACCEL_FLAGS, false);
                    args.extend(a);
                    bad.extend(b);
                } else {
                    let (a, b) = flag_args(&mut rng, ACCEL_FLAGS, true);
                    args.extend(a);
                    bad.extend(b);
                }
            }
            _ => {
                // Unknown flags and subcommands, missing values.
                let a: &[&str] = [
                    &["point", "--thetadeg", "3"][..],
                    &["sweep", "--frobnicate"],
                    &["frobnicate"],
                    &["point", "--theta-deg"],
                    &["sweep", "--limit"],
                    &["accel", "--dt"],
                    &[],
                    &["collect"],
                    &["point", "--json", "--json"],
                ]
                .choose(&mut rng)
                .unwrap();
                args.extend(a.iter().map(|s| s.to_string()));
                bad.extend(["Usage".into(), "usage".into(), "--help".into()]);
            }
        }
        let o = common::tcvt().args(&args).output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr).into_owned();
        let code = o.status.code();
        let what = format!("tcvt {}", args.join(" "));
        let problem = if err.contains("panicked") || !matches!(code, Some(0..=2)) {
            Some(format!("{}: {err}", o.status))
        } else if !bad.is_empty() && code == Some(0) {
            Some(format!("accepted, but {:?} is bad", bad.first()))
        } else if !bad.is_empty() && !bad.iter().any(|b| err.contains(b.as_str())) {
            Some(format!("the error names none of {bad:?}: {err}"))
        } else if bad.is_empty() && code != Some(0) {
            Some(format!("valid flags refused ({}): {err}", o.status))
        } else {
            None
        };
        if let Some(c) = code.filter(|c| (0..=2).contains(c)) {
            exits[c as usize] += 1;
        }
        if let Some(p) = problem {
            fails.add(i, &what, shown.as_bytes(), p);
            continue;
        }
        if json {
            let v: serde_json::Value = match serde_json::from_slice(&o.stdout) {
                Ok(v) => v,
                Err(e) => {
                    fails.add(i, &what, &o.stdout, format!("stdout is not JSON: {e}"));
                    continue;
                }
            };
            let text = v.to_string();
            if text.contains("null") {
                fails.add(i, &what, text.as_bytes(), "a null (NaN) in the JSON".into());
            }
        }
        if let Some(o) = out {
            let (_, nan) = nan_columns(&o);
            if !nan.is_empty() {
                fails.add(i, &what, b"", nan.join("\n"));
            }
        }
    }
    println!(
        "fuzz flags: exit 0: {}, 1: {}, 2: {}",
        exits[0], exits[1], exits[2]
    );
    fails.finish("flags", n);
}

// ---------------------------------------------------------------------------------------
// Speed-profile CSV files (`tcvt accel --profile csv:FILE`).

/// A CSV case: its bytes, what was done, whether it must be refused, and the line and
/// column name a refusal must give.
struct CsvCase {
    bytes: Vec<u8>,
    what: String,
    reject: bool,
    at: Option<(usize, &'static str)>,
}

fn csv_case(rng: &mut R) -> CsvCase {
    let kmh = rng.random_bool(0.5);
    let speed: &'static str = if kmh { "speed_kmh" } else { "speed_mps" };
    let extra = rng.random_bool(0.2);
    let header = match (rng.random_bool(0.7), extra) {
        (true, false) => format!("time_s,{speed}"),
        (false, false) => format!("{speed}, time_s"),
        (_, true) => format!("time_s,grade,{speed}"),
    };
    let mut lines: Vec<String> = Vec::new();
    if rng.random_bool(0.3) {
        lines.push("# generated drive cycle".into());
    }
    lines.push(header.clone());
    let ti = header.split(',').position(|c| c.trim() == "time_s").unwrap();
    let n = rng.random_range(2..20);
    let mut t = 0.0f64;
    let mut rows = Vec::new();
    for i in 0..n {
        if i > 0 {
            t += rng.random_range(0.1..5.0);
        }
        let v = rng.random_range(0.0..40.0) * if kmh { 3.6 } else { 1.0 };
        let mut f = vec![String::new(); if extra { 3 } else { 2 }];
        f[ti] = format!("{t}");
        let vi = if extra { 2 } else { 1 - ti };
        f[vi] = format!("{v}");
        if extra {
            f[1] = "0".into();
        }
        rows.push((lines.len(), vi));
        lines.push(f.join(","));
        if rng.random_bool(0.05) {
            lines.push(String::new());
        }
    }
    let render = |l: &[String]| l.join("\n") + "\n";
    let valid = |what: &str, l: &[String]| CsvCase {
        bytes: render(l).into_bytes(),
        what: what.into(),
        reject: false,
        at: None,
    };
    let (row, vi) = *rows.choose(rng).unwrap();
    let set = |l: &mut Vec<String>, col: usize, v: &str| {
        let mut f: Vec<String> = l[row].split(',').map(String::from).collect();
        f[col] = v.into();
        l[row] = f.join(",");
    };
    match rng.random_range(0..10) {
        0 | 1 => valid("valid", &lines),
        2 | 3 => {
            let big = if kmh { "600" } else { "150" };
            let bad = *["nan", "-1", "inf", "1e400", "abc", "", big, "-0.5"]
                .choose(rng)
                .unwrap();
            set(&mut lines, vi, bad);
            CsvCase {
                bytes: render(&lines).into_bytes(),
                what: format!("{speed} = {bad:?} at line {}", row + 1),
                reject: true,
                at: Some((row + 1, speed)),
            }
        }
        4 => {
            let first = rows[0].0 == row;
            let bad = if first {
                *["1", "nan", "x", "-1"].choose(rng).unwrap()
            } else {
                *["0", "nan", "x", "-1", "inf"].choose(rng).unwrap()
            };
            set(&mut lines, ti, bad);
            CsvCase {
                bytes: render(&lines).into_bytes(),
                what: format!("time_s = {bad:?} at line {}", row + 1),
                reject: true,
                at: Some((row + 1, "time_s")),
            }
        }
        5 => {
            lines[row] = lines[row].split(',').next().unwrap().to_string();
            let col = if ti == 0 { speed } else { "time_s" };
            CsvCase {
                bytes: render(&lines).into_bytes(),
                what: format!("a field missing at line {}", row + 1),
                reject: true,
                at: Some((row + 1, col)),
            }
        }
        6 => {
            let h = lines.iter().position(|l| *l == header).unwrap();
            let (bad, col): (String, &'static str) = match rng.random_range(0..4) {
                0 => (header.replace("time_s", "time"), "time_s"),
                1 => (
                    format!("{header},speed_{}", if kmh { "mps" } else { "kmh" }),
                    "speed_",
                ),
                2 => (format!("{header},time_s"), "time_s"),
                _ => (header.replace(speed, "speed"), "speed_"),
            };
            lines[h] = bad.clone();
            CsvCase {
                bytes: render(&lines).into_bytes(),
                what: format!("header {bad:?}"),
                reject: true,
                at: Some((h + 1, col)),
            }
        }
        7 => {
            let keep = rows[0].0 + 1;
            lines.truncate(keep);
            CsvCase {
                bytes: render(&lines).into_bytes(),
                what: "one row".into(),
                reject: true,
                at: Some((keep, "rows")),
            }
        }
        8 => {
            let text = render(&lines);
            let at = boundary(rng, &text);
            CsvCase {
                bytes: text.as_bytes()[..at].to_vec(),
                what: format!("truncated at byte {at}"),
                reject: false,
                at: None,
            }
        }
        _ => {
            let text = render(&lines);
            let at = boundary(rng, &text);
            let mut b = text.as_bytes()[..at].to_vec();
            b.extend_from_slice(b"\xff");
            b.extend_from_slice(&text.as_bytes()[at..]);
            let l = line_of(&b, at);
            CsvCase {
                bytes: b,
                what: format!("not UTF-8 at byte {at} (line {l})"),
                reject: true,
                at: Some((l, "byte offset")),
            }
        }
    }
}

#[test]
fn profile_csv_files() {
    let mut rng = rng(6);
    let n = (cases() / 10).max(20);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("cycle.csv");
    let file = path.display().to_string();
    let mut fails = Failures::default();
    let (mut accepted, mut rejected) = (0, 0);
    for i in 0..n {
        let c = csv_case(&mut rng);
        std::fs::write(&path, &c.bytes).unwrap();
        let out = catch_unwind(AssertUnwindSafe(|| tcvt::vehicle::Profile::from_csv(&path)));
        let problem = match out {
            Err(p) => Some(format!("PANIC: {}", panic_text(p))),
            Ok(Ok(p)) => {
                let (times, speeds) = match &p {
                    tcvt::vehicle::Profile::Table { times, speeds } => (times, speeds),
                    other => panic!("a CSV gave {other:?}"),
                };
                accepted += 1;
                if c.reject {
                    Some("accepted, but the file is invalid".into())
                } else if times.iter().chain(speeds).any(|x| !x.is_finite()) || p.validate().is_err() {
                    Some(format!("accepted a table that does not validate: {p:?}"))
                } else {
                    None
                }
            }
            Ok(Err(e)) => {
                rejected += 1;
                let msg = e.to_string();
                match c.at {
                    _ if !msg.contains(&file) => Some(format!("the error does not name the file: {msg}")),
                    Some((l, what)) if !(msg.contains(&format!("{file}:{l}")) && msg.contains(what)) => {
                        Some(format!("the error does not name line {l} and {what:?}: {msg}"))
                    }
                    None if !msg.contains(&format!("{file}:")) => {
                        Some(format!("the error names no line: {msg}"))
                    }
                    _ => None,
                }
            }
        };
        if let Some(p) = problem {
            fails.add(i, &c.what, &c.bytes, p);
        }
    }
    println!("fuzz csv: {accepted} accepted, {rejected} rejected");
    fails.finish("profile csv", n);
}
