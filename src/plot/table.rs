//! A sweep's Parquet tables read back by column NAME (never by position, so columns other
//! modules add later are carried and missing ones are tolerated), with each column's unit
//! and description from its Arrow field metadata.
//!
//! Numbers (every integer, float and boolean type) become `Option<f64>`: None where the
//! value is null or not finite (the tables never use NaN as a value, only as "none").

use super::PlotError;
use crate::output::{read_batches, read_key_value_metadata};
use arrow::array::{Array, AsArray};
use arrow::datatypes::{DataType, Float32Type, Float64Type, Int32Type, Int64Type, UInt32Type, UInt64Type};
use arrow::record_batch::RecordBatch;
use std::collections::{BTreeSet, HashSet};
use std::path::{Path, PathBuf};

/// A column's values.
#[derive(Debug, Clone, PartialEq)]
pub enum Values {
    Num(Vec<Option<f64>>),
    Text(Vec<Option<String>>),
}

impl Values {
    fn len(&self) -> usize {
        match self {
            Values::Num(v) => v.len(),
            Values::Text(v) => v.len(),
        }
    }

    fn empty_like(&self) -> Values {
        match self {
            Values::Num(_) => Values::Num(Vec::new()),
            Values::Text(_) => Values::Text(Vec::new()),
        }
    }

    fn push_none(&mut self, n: usize) {
        match self {
            Values::Num(v) => v.extend(std::iter::repeat_n(None, n)),
            Values::Text(v) => v.extend(std::iter::repeat_n(None, n)),
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct Column {
    pub name: String,
    /// From the field metadata: SI unit, "-" dimensionless, "" for labels.
    pub unit: String,
    pub description: String,
    pub values: Values,
}

impl Column {
    pub fn is_numeric(&self) -> bool {
        matches!(self.values, Values::Num(_))
    }

    /// The value of row `i` as display text ("" where missing).
    pub fn display(&self, i: usize) -> String {
        match &self.values {
            Values::Num(v) => v[i].map_or(String::new(), super::common::fmt_value),
            Values::Text(v) => v[i].clone().unwrap_or_default(),
        }
    }
}

/// Rows of one or more Parquet files with the same columns.
#[derive(Debug, Clone, Default)]
pub struct Table {
    /// Where it was read (error messages name it).
    pub file: PathBuf,
    pub columns: Vec<Column>,
    pub rows: usize,
    /// The first file's key-value metadata (sweep text, version, backend, adapter, ...).
    pub metadata: Vec<(String, String)>,
}

fn convert(a: &dyn Array, rows: &[usize]) -> Option<Values> {
    let fin = |v: Option<f64>| v.filter(|x| x.is_finite());
    macro_rules! num {
        ($t:ty) => {{
            let p = a.as_primitive::<$t>();
            Values::Num(
                rows.iter()
                    .map(|&i| fin((!p.is_null(i)).then(|| p.value(i) as f64)))
                    .collect(),
            )
        }};
    }
    Some(match a.data_type() {
        DataType::Float64 => num!(Float64Type),
        DataType::Float32 => num!(Float32Type),
        DataType::UInt32 => num!(UInt32Type),
        DataType::UInt64 => num!(UInt64Type),
        DataType::Int32 => num!(Int32Type),
        DataType::Int64 => num!(Int64Type),
        DataType::Boolean => {
            let b = a.as_boolean();
            Values::Num(
                rows.iter()
                    .map(|&i| (!b.is_null(i)).then(|| b.value(i) as u8 as f64))
                    .collect(),
            )
        }
        DataType::Utf8 => {
            let s = a.as_string::<i32>();
            Values::Text(
                rows.iter()
                    .map(|&i| (!s.is_null(i)).then(|| s.value(i).to_string()))
                    .collect(),
            )
        }
        DataType::LargeUtf8 => {
            let s = a.as_string::<i64>();
            Values::Text(
                rows.iter()
                    .map(|&i| (!s.is_null(i)).then(|| s.value(i).to_string()))
                    .collect(),
            )
        }
        _ => return None,
    })
}

fn text_value(a: &dyn Array, i: usize) -> Option<&str> {
    match a.data_type() {
        DataType::Utf8 => {
            let s = a.as_string::<i32>();
            (!s.is_null(i)).then(|| s.value(i))
        }
        DataType::LargeUtf8 => {
            let s = a.as_string::<i64>();
            (!s.is_null(i)).then(|| s.value(i))
        }
        _ => None,
    }
}

/// Which rows and columns of a file to keep.
#[derive(Debug, Clone, Copy, Default)]
pub struct Select<'a> {
    /// Only these columns (the others are not converted); None: all.
    pub columns: Option<&'a [&'a str]>,
    /// Only rows whose text column `.0` is one of `.1`.
    pub rows_where: Option<(&'a str, &'a HashSet<String>)>,
}

impl Table {
    /// Read one Parquet file.
    pub fn read(path: &Path, sel: Select) -> Result<Table, PlotError> {
        let batches = read_batches(path)?;
        let mut t = Table::from_batches(path, &batches, sel);
        t.metadata = read_key_value_metadata(path)?;
        Ok(t)
    }

    /// Rows of record batches (all with the first batch's schema).
    pub fn from_batches(file: &Path, batches: &[RecordBatch], sel: Select) -> Table {
        let mut t = Table {
            file: file.to_path_buf(),
            ..Table::default()
        };
        for b in batches {
            let rows: Vec<usize> = match sel.rows_where {
                None => (0..b.num_rows()).collect(),
                Some((col, ids)) => match b.column_by_name(col) {
                    Some(a) => (0..b.num_rows())
                        .filter(|&i| text_value(a.as_ref(), i).is_some_and(|v| ids.contains(v)))
                        .collect(),
                    None => Vec::new(),
                },
            };
            let mut part = Table {
                file: file.to_path_buf(),
                rows: rows.len(),
                ..Table::default()
            };
            for (f, a) in b.schema().fields().iter().zip(b.columns()) {
                if sel.columns.is_some_and(|keep| !keep.contains(&f.name().as_str())) {
                    continue;
                }
                if let Some(values) = convert(a.as_ref(), &rows) {
                    part.columns.push(Column {
                        name: f.name().clone(),
                        unit: f.metadata().get("unit").cloned().unwrap_or_default(),
                        description: f.metadata().get("description").cloned().unwrap_or_default(),
                        values,
                    });
                }
            }
            t.append(part);
        }
        t
    }

    /// Append the rows of `other`: columns matched by name; a column one side lacks is
    /// null on that side's rows.
    pub fn append(&mut self, other: Table) {
        if self.columns.is_empty() && self.rows == 0 {
            let meta = std::mem::take(&mut self.metadata);
            let file = std::mem::take(&mut self.file);
            *self = other;
            if !meta.is_empty() {
                self.metadata = meta;
            }
            if !file.as_os_str().is_empty() {
                self.file = file;
            }
            return;
        }
        let n0 = self.rows;
        let mut other_cols = other.columns;
        for c in &mut self.columns {
            match other_cols.iter().position(|o| o.name == c.name) {
                Some(k) => {
                    let o = other_cols.remove(k);
                    match (&mut c.values, o.values) {
                        (Values::Num(a), Values::Num(b)) => a.extend(b),
                        (Values::Text(a), Values::Text(b)) => a.extend(b),
                        (v, _) => v.push_none(other.rows),
                    }
                }
                None => c.values.push_none(other.rows),
            }
        }
        for mut o in other_cols {
            let mut v = o.values.empty_like();
            v.push_none(n0);
            match (&mut v, o.values) {
                (Values::Num(a), Values::Num(b)) => a.extend(b),
                (Values::Text(a), Values::Text(b)) => a.extend(b),
                _ => unreachable!("empty_like keeps the kind"),
            }
            o.values = v;
            self.columns.push(o);
        }
        self.rows += other.rows;
        debug_assert!(self.columns.iter().all(|c| c.values.len() == self.rows));
    }

    pub fn column(&self, name: &str) -> Option<&Column> {
        self.columns.iter().find(|c| c.name == name)
    }

    pub fn num(&self, name: &str) -> Option<&[Option<f64>]> {
        match &self.column(name)?.values {
            Values::Num(v) => Some(v),
            Values::Text(_) => None,
        }
    }

    pub fn text(&self, name: &str) -> Option<&[Option<String>]> {
        match &self.column(name)?.values {
            Values::Text(v) => Some(v),
            Values::Num(_) => None,
        }
    }

    /// The column's unit ("" if the column or its unit is missing).
    pub fn unit(&self, name: &str) -> &str {
        self.column(name).map_or("", |c| c.unit.as_str())
    }

    pub fn meta(&self, key: &str) -> Option<&str> {
        self.metadata
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, v)| v.as_str())
    }

    /// The column, or an error listing every column with its unit.
    pub fn require(&self, name: &str) -> Result<&Column, PlotError> {
        self.column(name).ok_or_else(|| PlotError::NoColumn {
            file: self.file.clone(),
            column: name.to_string(),
            available: self.listing(|_| true),
        })
    }

    /// A numeric column, or an error naming what needed it and the numeric columns.
    pub fn require_num(&self, name: &str, wanted: &'static str) -> Result<&[Option<f64>], PlotError> {
        match &self.require(name)?.values {
            Values::Num(v) => Ok(v),
            Values::Text(_) => Err(PlotError::NotNumeric {
                file: self.file.clone(),
                column: name.to_string(),
                wanted,
                available: self.listing(Column::is_numeric),
            }),
        }
    }

    /// "name [unit], ..." of the columns that pass `keep`.
    pub fn listing(&self, keep: impl Fn(&Column) -> bool) -> String {
        self.columns
            .iter()
            .filter(|c| keep(c))
            .map(|c| super::common::axis_label(&c.name, &c.unit))
            .collect::<Vec<_>>()
            .join(", ")
    }

    /// The axis label of a column: "name [unit]" from its metadata.
    pub fn label(&self, name: &str) -> String {
        super::common::axis_label(name, self.unit(name))
    }
}

/// Every `*.parquet` file under `dir` (recursively, sorted; `.tmp` files are not complete
/// and are left out).
pub fn parquet_files(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        let Ok(rd) = std::fs::read_dir(&d) else {
            continue;
        };
        for e in rd.flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|x| x == "parquet") {
                out.push(p);
            }
        }
    }
    out.sort();
    out
}

/// `DIR/designs.parquet`, or (a sharded run that has not assembled it) every file under
/// `DIR/designs/`.
pub fn read_designs(dir: &Path) -> Result<Table, PlotError> {
    let one = dir.join("designs.parquet");
    if one.is_file() {
        return Table::read(&one, Select::default());
    }
    let files = parquet_files(&dir.join("designs"));
    if files.is_empty() {
        return Err(PlotError::NoData {
            dir: dir.to_path_buf(),
            message: "no designs.parquet and no designs/*/*.parquet: not a sweep output folder \
                      (tcvt sweep -o DIR)"
                .into(),
        });
    }
    let mut t = Table::default();
    for f in &files {
        t.append(Table::read(f, Select::default())?);
    }
    t.file = dir.join("designs");
    Ok(t)
}

/// The rows of `DIR/TABLE/**` (maps or launches) whose `design_id` is one of `ids`.
///
/// Sweeps write design `i` into `TABLE/chunk=⌊i / chunk_designs⌋/part-0.parquet`: those
/// files are read first, and every file of the table only when they do not hold all the
/// designs (another layout, e.g. collected shards).
pub fn read_rows_for(
    dir: &Path,
    table: &str,
    designs: &[(String, Option<u64>)],
    chunk_designs: Option<u64>,
    columns: Option<&[&str]>,
) -> Result<Table, PlotError> {
    let ids: HashSet<String> = designs.iter().map(|(id, _)| id.clone()).collect();
    let sel = Select {
        columns,
        rows_where: Some(("design_id", &ids)),
    };
    let root = dir.join(table);
    let read_all = |files: &[PathBuf]| -> Result<Table, PlotError> {
        let mut t = Table::default();
        for f in files {
            t.append(Table::read(f, sel)?);
        }
        t.file = root.clone();
        Ok(t)
    };
    if let Some(cd) = chunk_designs.filter(|c| *c > 0) {
        let guessed: BTreeSet<PathBuf> = designs
            .iter()
            .filter_map(|(_, i)| *i)
            .map(|i| root.join(format!("chunk={:06}", i / cd)).join("part-0.parquet"))
            .collect();
        if designs.iter().all(|(_, i)| i.is_some()) && guessed.iter().all(|p| p.is_file()) {
            let files: Vec<PathBuf> = guessed.into_iter().collect();
            let t = read_all(&files)?;
            let found: HashSet<&str> = t
                .text("design_id")
                .map(|v| v.iter().flatten().map(|s| s.as_str()).collect())
                .unwrap_or_default();
            if ids.iter().all(|id| found.contains(id.as_str())) {
                return Ok(t);
            }
        }
    }
    read_all(&parquet_files(&root))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::output::columns::{Column as Out, Rows, Table as Columns};
    use crate::output::TableWriter;

    /// A test table's rows: (design id, length, count).
    struct Test;
    impl Rows for Test {
        type Row<'r> = (&'r str, f64, Option<u32>);
    }

    #[test]
    fn reads_by_name_with_units_nulls_and_a_row_filter() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("t.parquet");
        let cols = Columns::<Test>::new(vec![
            Out::str("design_id", "", "id", |r: &(&str, f64, Option<u32>)| r.0.into()),
            Out::f64("x", "m", "length", |r: &(&str, f64, Option<u32>)| r.1),
            Out::opt_u32("n", "-", "count", |r: &(&str, f64, Option<u32>)| r.2),
        ]);
        let mut w = TableWriter::create(&p, &cols, &[("backend".into(), "cpu".into())]).unwrap();
        w.push(&("a", 1.5, Some(3)));
        w.push(&("b", f64::NAN, None));
        w.push(&("a", 2.5, Some(4)));
        w.finish().unwrap();
        let t = Table::read(&p, Select::default()).unwrap();
        assert_eq!(t.rows, 3);
        assert_eq!(t.unit("x"), "m");
        assert_eq!(t.num("x").unwrap(), &[Some(1.5), None, Some(2.5)]);
        assert_eq!(t.num("n").unwrap(), &[Some(3.0), None, Some(4.0)]);
        assert_eq!(t.meta("backend"), Some("cpu"));
        assert_eq!(t.label("x"), "x [m]");
        let x = t.column("x").unwrap();
        assert_eq!((x.display(0), x.display(1)), ("1.5".to_string(), String::new()));
        let ids: HashSet<String> = ["a".to_string()].into();
        let only_x = ["design_id", "x"];
        let f = Table::read(
            &p,
            Select {
                columns: Some(&only_x),
                rows_where: Some(("design_id", &ids)),
            },
        )
        .unwrap();
        assert_eq!(f.rows, 2);
        assert!(f.column("n").is_none());
        assert_eq!(f.num("x").unwrap(), &[Some(1.5), Some(2.5)]);
        let e = t.require_num("design_id", "an axis").unwrap_err().to_string();
        assert!(e.contains("x [m]") && e.contains("holds text"), "{e}");
        let e = t.require("nope").unwrap_err().to_string();
        assert!(e.contains("no column `nope`") && e.contains("n [-]"), "{e}");
    }

    #[test]
    fn append_matches_columns_by_name() {
        let mk = |cols: Vec<(&str, Values)>, rows| Table {
            columns: cols
                .into_iter()
                .map(|(n, v)| Column {
                    name: n.into(),
                    unit: String::new(),
                    description: String::new(),
                    values: v,
                })
                .collect(),
            rows,
            ..Table::default()
        };
        let mut a = mk(vec![("x", Values::Num(vec![Some(1.0)]))], 1);
        a.append(mk(
            vec![
                ("y", Values::Text(vec![Some("q".into()), None])),
                ("x", Values::Num(vec![Some(2.0), Some(3.0)])),
            ],
            2,
        ));
        assert_eq!(a.rows, 3);
        assert_eq!(a.num("x").unwrap(), &[Some(1.0), Some(2.0), Some(3.0)]);
        assert_eq!(a.text("y").unwrap(), &[None, Some("q".into()), None]);
    }
}
