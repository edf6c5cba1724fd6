//! One registry of configuration fields, and one loader for the TOML files that hold them.
//!
//! Every scalar field of a design file ([`crate::design::RANGES`]) and of a vehicle file
//! ([`crate::vehicle::RANGES`]) is written ONCE, as a [`Field`]: its TOML path, unit,
//! admissible range with the reason for its bounds, and how to read and write it. The same
//! entries check design and vehicle files, name sweep axes and their ranges
//! ([`crate::sweep::spec`]), make the designs table's columns and hash a design's id.
//!
//! Adding a field is one line in its registry (plus the struct field and its default):
//!
//! ```ignore
//! real!(material.max_hertz_pressure, "Pa", Bounds::closed(1e9, 1e10), "why these bounds"),
//! ```
//!
//! The loader ([`load`], [`parse`]) turns TOML into the struct and then checks every field
//! of its registry and the struct's cross-field rules ([`Config::check`]). Every error names
//! FILE:LINE:COLUMN (of the value, when the file has one), the field, the value and the
//! allowed range; numbers print readably ([`fmt_num`]) and echoed text is clipped
//! ([`clip`]).

use serde::de::DeserializeOwned;
use std::fmt;
use std::ops::Range;
use std::path::{Path, PathBuf};
use toml::de::{DeTable, DeValue};
use toml::Spanned;

/// An admissible interval of a field.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bounds {
    /// Inclusive lower bound unless `lo_open`.
    pub lo: f64,
    pub lo_open: bool,
    /// Inclusive upper bound unless `hi_open`.
    pub hi: f64,
    pub hi_open: bool,
}

impl Bounds {
    /// [lo, hi].
    pub const fn closed(lo: f64, hi: f64) -> Self {
        Bounds {
            lo,
            lo_open: false,
            hi,
            hi_open: false,
        }
    }
    /// (lo, hi].
    pub const fn open_lo(lo: f64, hi: f64) -> Self {
        Bounds {
            lo,
            lo_open: true,
            hi,
            hi_open: false,
        }
    }
    /// [lo, hi).
    pub const fn open_hi(lo: f64, hi: f64) -> Self {
        Bounds {
            lo,
            lo_open: false,
            hi,
            hi_open: true,
        }
    }

    /// True for a finite value inside the bounds.
    pub fn contains(&self, v: f64) -> bool {
        if !v.is_finite() {
            return false;
        }
        let lo_ok = if self.lo_open { v > self.lo } else { v >= self.lo };
        let hi_ok = if self.hi_open { v < self.hi } else { v <= self.hi };
        lo_ok && hi_ok
    }
}

/// What a field is: its path, unit, bounds and why the bounds are where they are.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FieldInfo {
    /// TOML path, dotted (`geometry.cavity_radius`).
    pub field: &'static str,
    /// Unit as written in files, tables and messages (SI unless the path names another).
    pub unit: &'static str,
    pub bounds: Bounds,
    /// A whole number (stored as an integer).
    pub integer: bool,
    /// Why the bounds are where they are (the physical justification).
    pub why: &'static str,
}

impl FieldInfo {
    /// True for a finite value inside the bounds.
    pub fn contains(&self, v: f64) -> bool {
        self.bounds.contains(v)
    }

    /// The range as messages print it: `[0, 0.5) -`.
    pub fn describe(&self) -> String {
        let b = &self.bounds;
        format!(
            "{}{}, {}{} {}",
            if b.lo_open { "(" } else { "[" },
            fmt_num(b.lo),
            fmt_num(b.hi),
            if b.hi_open { ")" } else { "]" },
            self.unit
        )
    }
}

/// One registered scalar field of a `T`: what it is ([`FieldInfo`], reachable through
/// `Deref`: `f.field`, `f.unit`) and how to read and write it in SI or the unit it names.
pub struct Field<T: 'static> {
    pub info: FieldInfo,
    pub get: fn(&T) -> f64,
    /// Writes the value; whole-number fields round it.
    pub set: fn(&mut T, f64),
}

impl<T> std::ops::Deref for Field<T> {
    type Target = FieldInfo;
    fn deref(&self) -> &FieldInfo {
        &self.info
    }
}

impl<T> fmt::Debug for Field<T> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "Field({})", self.info.field)
    }
}

/// The entry of `path` in a registry.
pub fn find<T>(fields: &'static [Field<T>], path: &str) -> Option<&'static Field<T>> {
    fields.iter().find(|f| f.field == path)
}

/// A [`Field`] from its parts (the common body of [`real!`] and [`whole!`]).
macro_rules! field {
    ($path:expr, $unit:literal, $bounds:expr, $why:literal, $integer:expr, $get:expr, $set:expr) => {
        $crate::fields::Field {
            info: $crate::fields::FieldInfo {
                field: $path,
                unit: $unit,
                bounds: $bounds,
                integer: $integer,
                why: $why,
            },
            get: $get,
            set: $set,
        }
    };
}

/// A real field: `real!(geometry.cavity_radius, "m", Bounds::closed(0.005, 0.5), "why")`;
/// the path is the accessor (`x.geometry.cavity_radius`).
macro_rules! real {
    ($($p:ident).+, $unit:literal, $bounds:expr, $why:literal $(,)?) => {
        $crate::fields::field!(stringify!($($p).+), $unit, $bounds, $why, false, |x| x.$($p).+, |x, v| {
            x.$($p).+ = v
        })
    };
}

/// A whole-number (u32) field: `whole!(cavities, "-", Bounds::closed(1.0, 4.0), "why")`.
macro_rules! whole {
    ($($p:ident).+, $unit:literal, $bounds:expr, $why:literal $(,)?) => {
        $crate::fields::field!(stringify!($($p).+), $unit, $bounds, $why, true, |x| x.$($p).+ as f64, |x, v| {
            x.$($p).+ = v.round().max(0.0) as u32
        })
    };
}

/// A real field whose [`FieldInfo`] is defined elsewhere (shared by two structs that carry
/// the same quantity): `shared!(motor::POWER, motor.power)`.
macro_rules! shared {
    ($info:expr, $($p:ident).+ $(,)?) => {
        $crate::fields::Field {
            info: $info,
            get: |x| x.$($p).+,
            set: |x, v| x.$($p).+ = v,
        }
    };
}

pub(crate) use {field, real, shared, whole};

/// A number as messages print it: plain up to 1e6 (and down to 1e-4), else in e-notation
/// (1e308 as `1e308`, not 309 digits).
pub fn fmt_num(v: f64) -> String {
    let a = v.abs();
    if v.is_finite() && a != 0.0 && !(1e-4..=1e6).contains(&a) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

/// Longest user text (key, value) echoed in a message, in characters.
pub const ECHO_MAX: usize = 60;

/// `s` cut to [`ECHO_MAX`] characters (an ellipsis and the full length mark the cut).
pub fn clip(s: &str) -> String {
    match s.char_indices().nth(ECHO_MAX) {
        None => s.to_string(),
        Some((i, _)) => format!("{}… ({} bytes)", &s[..i], s.len()),
    }
}

/// A message with every over-long word clipped (for messages that quote user text).
pub fn clip_words(msg: &str) -> String {
    if msg.split_whitespace().all(|w| w.chars().count() <= ECHO_MAX) {
        return msg.to_string();
    }
    let mut out = String::with_capacity(msg.len().min(4096));
    let mut word = String::new();
    let flush = |out: &mut String, word: &mut String| {
        out.push_str(&clip(word));
        word.clear();
    };
    for c in msg.chars() {
        if c.is_whitespace() {
            flush(&mut out, &mut word);
            out.push(c);
        } else {
            word.push(c);
        }
    }
    flush(&mut out, &mut word);
    out
}

/// Line and column (1-based; the column counts bytes) of byte offset `at` in `text`.
pub fn line_col(text: &str, at: usize) -> (usize, usize) {
    let mut at = at.min(text.len());
    while !text.is_char_boundary(at) {
        at -= 1;
    }
    let before = &text[..at];
    let line = before.matches('\n').count() + 1;
    let column = before.rfind('\n').map_or(at, |i| at - i - 1) + 1;
    (line, column)
}

/// Where in which file: `FILE:LINE:COLUMN`, or `FILE` when no text was parsed.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Location {
    pub file: String,
    pub line_col: Option<(usize, usize)>,
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.line_col {
            Some((l, c)) => write!(f, "{}:{l}:{c}", self.file),
            None => f.write_str(&self.file),
        }
    }
}

/// A configuration file that cannot be read, parsed or accepted (boxed: errors stay one
/// pointer wide in every `Result` that carries them).
#[derive(Debug, thiserror::Error)]
#[error(transparent)]
pub struct ConfigError(Box<ConfigErrorKind>);

impl ConfigError {
    /// What went wrong, and where.
    pub fn kind(&self) -> &ConfigErrorKind {
        &self.0
    }
}

impl From<ConfigErrorKind> for ConfigError {
    fn from(k: ConfigErrorKind) -> Self {
        ConfigError(Box::new(k))
    }
}

/// The kinds of [`ConfigError`].
#[derive(Debug, thiserror::Error)]
pub enum ConfigErrorKind {
    #[error("{file}: cannot read: {source}")]
    Io {
        file: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{at}: not UTF-8 text: invalid byte at byte offset {offset}")]
    Utf8 { at: Location, offset: usize },
    /// TOML syntax, a wrong type, a missing or unknown key.
    #[error("{at}: {message}")]
    Toml { at: Location, message: String },
    #[error("{at}: field `{field}` = {value}: allowed range {range}")]
    OutOfRange {
        at: Location,
        field: String,
        value: String,
        range: String,
    },
    /// A rule across fields or inside a table field (lengths, order).
    #[error("{at}: field `{field}`: {reason}")]
    Invalid {
        at: Location,
        field: String,
        reason: String,
    },
}

/// Read a text file; invalid UTF-8 is an error at its line, column and byte offset.
pub fn read_text(path: &Path) -> Result<String, ConfigError> {
    let bytes = std::fs::read(path).map_err(|e| ConfigErrorKind::Io {
        file: path.to_path_buf(),
        source: e,
    })?;
    String::from_utf8(bytes).map_err(|e| {
        let offset = e.utf8_error().valid_up_to();
        let valid = std::str::from_utf8(&e.as_bytes()[..offset]).unwrap_or_default();
        ConfigErrorKind::Utf8 {
            at: Location {
                file: path.display().to_string(),
                line_col: Some(line_col(valid, offset)),
            },
            offset,
        }
        .into()
    })
}

/// Where the values being checked came from: a file name and, when they were parsed from
/// text, the parsed document (for the line and column of each field).
#[derive(Clone, Copy)]
pub struct Origin<'a, 'i> {
    file: &'a str,
    doc: Option<(&'a str, &'a DeTable<'i>)>,
}

impl<'a, 'i> Origin<'a, 'i> {
    /// Values that were not parsed from text here (built-in, or built in memory).
    pub fn named(file: &'a str) -> Self {
        Origin { file, doc: None }
    }

    /// Values parsed from `text` (whose document is `doc`).
    pub fn parsed(file: &'a str, text: &'a str, doc: &'a DeTable<'i>) -> Self {
        Origin {
            file,
            doc: Some((text, doc)),
        }
    }

    pub fn file(&self) -> &str {
        self.file
    }

    /// The location of `path`'s value (of the deepest table on the path that the file has,
    /// for a defaulted field), or the bare file name.
    pub fn at(&self, path: &str) -> Location {
        let line_col = self.doc.and_then(|(text, doc)| {
            let mut span: Option<Range<usize>> = None;
            let mut table = doc;
            for seg in path.split('.') {
                let Some(v) = table.get(seg) else { break };
                span = Some(v.span());
                match v.get_ref() {
                    DeValue::Table(t) => table = t,
                    _ => break,
                }
            }
            span.map(|s| line_col(text, s.start))
        });
        Location {
            file: self.file.to_string(),
            line_col,
        }
    }

    /// `info`'s value `v` is outside its bounds.
    pub fn out_of_range(&self, info: &FieldInfo, v: f64) -> ConfigError {
        self.out_of(info.field, v, info.describe())
    }

    /// `field`'s value `v` is outside `range` (a range that depends on other fields).
    pub fn out_of(&self, field: &str, v: f64, range: String) -> ConfigError {
        ConfigErrorKind::OutOfRange {
            at: self.at(field),
            field: field.to_string(),
            value: fmt_num(v),
            range,
        }
        .into()
    }

    /// `field` breaks a rule.
    pub fn invalid(&self, field: &str, reason: impl Into<String>) -> ConfigError {
        ConfigErrorKind::Invalid {
            at: self.at(field),
            field: field.to_string(),
            reason: reason.into(),
        }
        .into()
    }
}

/// A struct read from a TOML configuration file.
pub trait Config: DeserializeOwned + 'static {
    /// The registry of the struct's scalar fields.
    fn fields() -> &'static [Field<Self>];

    /// Keys an older file may still use, as (old TOML path, new TOML path).
    fn renamed() -> &'static [(&'static str, &'static str)] {
        &[]
    }

    /// Rules beyond each field's own range (cross-field rules, tables).
    fn check(&self, _at: &Origin) -> Result<(), ConfigError> {
        Ok(())
    }
}

/// Check every registered field of `value` and its cross-field rules.
pub fn validate<T: Config>(value: &T, at: &Origin) -> Result<(), ConfigError> {
    for f in T::fields() {
        let v = (f.get)(value);
        if !f.contains(v) {
            return Err(at.out_of_range(f, v));
        }
    }
    value.check(at)
}

fn toml_error(file: &str, text: &str, e: &toml::de::Error) -> ConfigError {
    ConfigErrorKind::Toml {
        at: Location {
            file: file.to_string(),
            line_col: e.span().map(|s| line_col(text, s.start)),
        },
        message: clip_words(e.message().trim_end()),
    }
    .into()
}

/// The span of `path` in a parsed document, if the file has it.
fn span_of<'a, 'i>(doc: &'a DeTable<'i>, path: &str) -> Option<&'a Spanned<DeValue<'i>>> {
    let mut segs = path.split('.').peekable();
    let mut table = doc;
    loop {
        let v = table.get(segs.next()?)?;
        if segs.peek().is_none() {
            return Some(v);
        }
        table = v.get_ref().as_table()?;
    }
}

/// Parse and check a `T` from TOML text; `file` names it in errors.
pub fn parse<T: Config>(text: &str, file: &str) -> Result<T, ConfigError> {
    let doc = DeTable::parse(text).map_err(|e| toml_error(file, text, &e))?;
    let at = Origin::parsed(file, text, doc.get_ref());
    for (old, new) in T::renamed() {
        if let Some(v) = span_of(doc.get_ref(), old) {
            let (line, column) = line_col(text, v.span().start);
            return Err(ConfigErrorKind::Invalid {
                at: Location {
                    file: file.to_string(),
                    line_col: Some((line, column)),
                },
                field: old.to_string(),
                reason: format!("renamed: write `{new}` (one name in vehicle and sweep files)"),
            }
            .into());
        }
    }
    let value: T = toml::from_str(text).map_err(|e| toml_error(file, text, &e))?;
    validate(&value, &at)?;
    Ok(value)
}

/// Read, parse and check a `T` from a TOML file.
pub fn load<T: Config>(path: &Path) -> Result<T, ConfigError> {
    let text = read_text(path)?;
    parse(&text, &path.display().to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_print_readably() {
        assert_eq!(fmt_num(1e308), "1e308");
        assert_eq!(fmt_num(1e6), "1000000");
        assert_eq!(fmt_num(2.1e11), "2.1e11");
        assert_eq!(fmt_num(1e-4), "0.0001");
        assert_eq!(fmt_num(1e-9), "1e-9");
        assert_eq!(fmt_num(-3.0), "-3");
        assert_eq!(fmt_num(0.0), "0");
        assert_eq!(fmt_num(f64::NAN), "NaN");
    }

    #[test]
    fn long_text_is_clipped() {
        let k = "k".repeat(1 << 20);
        let c = clip(&k);
        assert!(c.len() < 100 && c.contains("1048576 bytes"), "{c}");
        let m = clip_words(&format!("unknown field `{k}`, expected one of `a`"));
        assert!(m.len() < 150 && m.ends_with("expected one of `a`"), "{m}");
        assert_eq!(clip("short"), "short");
    }

    #[test]
    fn line_col_counts_from_one() {
        assert_eq!(line_col("ab\ncd", 0), (1, 1));
        assert_eq!(line_col("ab\ncd", 4), (2, 2));
        assert_eq!(line_col("é", 1), (1, 1));
    }

    #[test]
    fn bounds_describe_their_openness() {
        let i = FieldInfo {
            field: "x",
            unit: "m",
            bounds: Bounds::open_lo(0.0, 1e7),
            integer: false,
            why: "",
        };
        assert_eq!(i.describe(), "(0, 1e7] m");
        assert!(!i.contains(0.0) && i.contains(1e7) && !i.contains(f64::NAN));
    }
}
