//! One list of columns per table: each [`Column`] carries its name, unit, description and
//! the accessor that reads its value from a row, and the accessor's type is the column's
//! Arrow type. The schema, the units metadata and the row push all walk that one list, so
//! a column cannot be pushed out of place or with another type than its schema says.

use arrow::datatypes::{DataType, Field, Schema, SchemaRef};
use std::borrow::Cow;
use std::collections::HashMap;
use std::sync::Arc;

/// A table's row type, for any lifetime: one row is read from a `Row<'r>`, usually a small
/// struct of references to records the caller already holds (so nothing is copied).
///
/// Implemented by a marker type per table (`impl Rows for Maps { type Row<'r> = MapRow<'r>; }`)
/// so a [`Table`] can live in a `static` while its rows borrow.
pub trait Rows: 'static {
    type Row<'r>;
}

/// An accessor returning `V` from any row of `T`.
type Getter<T, V> = Box<dyn for<'r, 's> Fn(&'s <T as Rows>::Row<'r>) -> V + Send + Sync>;
/// An accessor returning a string that may borrow from the row.
type StrGetter<T> = Box<dyn for<'r, 's> Fn(&'s <T as Rows>::Row<'r>) -> Cow<'s, str> + Send + Sync>;

/// How a column reads its value from a row; the variant is the column's [`Kind`].
pub enum Get<T: Rows> {
    F64(Getter<T, f64>),
    U32(Getter<T, u32>),
    U64(Getter<T, u64>),
    I64(Getter<T, i64>),
    Bool(Getter<T, bool>),
    Str(StrGetter<T>),
    OptF64(Getter<T, Option<f64>>),
    OptU32(Getter<T, Option<u32>>),
}

impl<T: Rows> Get<T> {
    /// The column type this accessor produces.
    pub fn kind(&self) -> Kind {
        match self {
            Get::F64(_) => Kind::F64,
            Get::U32(_) => Kind::U32,
            Get::U64(_) => Kind::U64,
            Get::I64(_) => Kind::I64,
            Get::Bool(_) => Kind::Bool,
            Get::Str(_) => Kind::Str,
            Get::OptF64(_) => Kind::OptF64,
            Get::OptU32(_) => Kind::OptU32,
        }
    }
}

/// Column element type.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    F64,
    U32,
    U64,
    I64,
    Bool,
    Str,
    /// Nullable f64: null where a value does not apply (never NaN as a marker).
    OptF64,
    /// Nullable u32.
    OptU32,
}

impl Kind {
    /// Whether the column may hold nulls.
    pub fn nullable(self) -> bool {
        matches!(self, Kind::OptF64 | Kind::OptU32)
    }

    /// The Arrow type of the column.
    pub fn data_type(self) -> DataType {
        match self {
            Kind::F64 | Kind::OptF64 => DataType::Float64,
            Kind::U32 | Kind::OptU32 => DataType::UInt32,
            Kind::U64 => DataType::UInt64,
            Kind::I64 => DataType::Int64,
            Kind::Bool => DataType::Boolean,
            Kind::Str => DataType::Utf8,
        }
    }
}

/// What a column is, without its accessor: what the schema and the units metadata say.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ColumnSpec<'a> {
    pub name: &'a str,
    pub kind: Kind,
    /// Unit as spelled in the module documentation ([`crate::output`]).
    pub unit: &'a str,
    pub description: &'a str,
}

/// One column of a table: what it is and how to read it from a row of `T`.
pub struct Column<T: Rows> {
    name: Cow<'static, str>,
    unit: &'static str,
    description: Cow<'static, str>,
    get: Get<T>,
}

/// `Column::f64(name, unit, description, accessor)` and one such constructor per kind. The
/// closure's row parameter needs its type written out (`|r: &MapRow| r.result.ratio`):
/// Rust does not infer it through [`Rows::Row`].
macro_rules! constructors {
    ($($(#[$doc:meta])* $fn:ident => $variant:ident($v:ty);)*) => {$(
        $(#[$doc])*
        pub fn $fn(
            name: impl Into<Cow<'static, str>>,
            unit: &'static str,
            description: impl Into<Cow<'static, str>>,
            get: impl for<'r, 's> Fn(&'s T::Row<'r>) -> $v + Send + Sync + 'static,
        ) -> Self {
            Column::new(name, unit, description, Get::$variant(Box::new(get)))
        }
    )*};
}

impl<T: Rows> Column<T> {
    /// A column from its parts; the constructors below name the kind instead.
    pub fn new(
        name: impl Into<Cow<'static, str>>,
        unit: &'static str,
        description: impl Into<Cow<'static, str>>,
        get: Get<T>,
    ) -> Self {
        Column {
            name: name.into(),
            unit,
            description: description.into(),
            get,
        }
    }

    constructors! {
        /// An f64 column.
        f64 => F64(f64);
        /// A u32 column.
        u32 => U32(u32);
        /// A u64 column.
        u64 => U64(u64);
        /// An i64 column.
        i64 => I64(i64);
        /// A boolean column.
        bool => Bool(bool);
        /// A nullable f64 column (None: null).
        opt_f64 => OptF64(Option<f64>);
        /// A nullable u32 column (None: null).
        opt_u32 => OptU32(Option<u32>);
    }

    /// An f64 column read by a plain function: the row type comes from `T`, so a closure
    /// needs no annotation (`Column::<Series>::num("time", "s", "time", |r| r.time)`; tables
    /// name their `Column<T>` with a type alias).
    pub fn num(
        name: &'static str,
        unit: &'static str,
        description: &'static str,
        get: for<'r, 's> fn(&'s T::Row<'r>) -> f64,
    ) -> Self {
        Column::f64(name, unit, description, get)
    }

    /// A string column; the accessor may borrow from the row (`Cow::Borrowed`, or
    /// `.into()` on a `&str`) or build the string (`Cow::Owned`).
    pub fn str(
        name: impl Into<Cow<'static, str>>,
        unit: &'static str,
        description: impl Into<Cow<'static, str>>,
        get: impl for<'r, 's> Fn(&'s T::Row<'r>) -> Cow<'s, str> + Send + Sync + 'static,
    ) -> Self {
        Column::new(name, unit, description, Get::Str(Box::new(get)))
    }

    pub fn name(&self) -> &str {
        &self.name
    }

    pub fn unit(&self) -> &'static str {
        self.unit
    }

    pub fn description(&self) -> &str {
        &self.description
    }

    pub fn kind(&self) -> Kind {
        self.get.kind()
    }

    pub fn get(&self) -> &Get<T> {
        &self.get
    }

    pub fn spec(&self) -> ColumnSpec<'_> {
        ColumnSpec {
            name: &self.name,
            kind: self.kind(),
            unit: self.unit,
            description: &self.description,
        }
    }

    /// The same column read from a larger row `U` that holds a `T` row: `part` finds it
    /// (e.g. the time-series columns of a launch step inside a sweep row with key columns).
    pub fn nest<U: Rows>(self, part: for<'r, 's> fn(&'s U::Row<'r>) -> &'s T::Row<'s>) -> Column<U> {
        let get = match self.get {
            Get::F64(f) => Get::F64(Box::new(move |u| f(part(u)))),
            Get::U32(f) => Get::U32(Box::new(move |u| f(part(u)))),
            Get::U64(f) => Get::U64(Box::new(move |u| f(part(u)))),
            Get::I64(f) => Get::I64(Box::new(move |u| f(part(u)))),
            Get::Bool(f) => Get::Bool(Box::new(move |u| f(part(u)))),
            Get::Str(f) => Get::Str(Box::new(move |u| f(part(u)))),
            Get::OptF64(f) => Get::OptF64(Box::new(move |u| f(part(u)))),
            Get::OptU32(f) => Get::OptU32(Box::new(move |u| f(part(u)))),
        };
        Column {
            name: self.name,
            unit: self.unit,
            description: self.description,
            get,
        }
    }
}

/// A table's fixed schema: its columns in order, and the Arrow schema built from them once
/// (a `unit` and a `description` in every field's metadata).
pub struct Table<T: Rows> {
    columns: Vec<Column<T>>,
    schema: SchemaRef,
}

impl<T: Rows> Table<T> {
    /// # Panics
    /// If two columns share a name (a programming error in a table's column list).
    pub fn new(columns: Vec<Column<T>>) -> Self {
        let mut seen = std::collections::HashSet::new();
        for c in &columns {
            assert!(seen.insert(c.name()), "column `{}` appears twice", c.name());
        }
        let fields: Vec<Field> = columns
            .iter()
            .map(|c| {
                let md = HashMap::from([
                    ("unit".to_string(), c.unit.to_string()),
                    ("description".to_string(), c.description.to_string()),
                ]);
                Field::new(c.name(), c.kind().data_type(), c.kind().nullable()).with_metadata(md)
            })
            .collect();
        Table {
            columns,
            schema: Arc::new(Schema::new(fields)),
        }
    }

    pub fn schema(&self) -> SchemaRef {
        self.schema.clone()
    }

    pub fn columns(&self) -> &[Column<T>] {
        &self.columns
    }

    pub fn len(&self) -> usize {
        self.columns.len()
    }

    pub fn is_empty(&self) -> bool {
        self.columns.is_empty()
    }

    /// The columns' specs in schema order.
    pub fn iter(&self) -> impl ExactSizeIterator<Item = ColumnSpec<'_>> + '_ {
        self.columns.iter().map(Column::spec)
    }

    /// The column named `name`.
    pub fn column(&self, name: &str) -> Option<&Column<T>> {
        self.columns.iter().find(|c| c.name() == name)
    }
}

impl<'t, T: Rows> IntoIterator for &'t Table<T> {
    type Item = ColumnSpec<'t>;
    type IntoIter = std::iter::Map<std::slice::Iter<'t, Column<T>>, fn(&'t Column<T>) -> ColumnSpec<'t>>;

    fn into_iter(self) -> Self::IntoIter {
        self.columns.iter().map(Column::spec)
    }
}
