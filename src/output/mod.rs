//! Parquet tables with units: a fixed schema per table, reused column builders, one record
//! batch (row group) per chunk, and key-value metadata carrying the sweep text, version and
//! backend.
//!
//! Each table is ONE list of [`Column`]s ([`columns`]): name, unit, description and the
//! accessor that reads the value from a row, whose return type is the column's type. The
//! Arrow schema, the units metadata and [`TableWriter::push`] all walk that list, so the
//! schema and the values cannot drift apart.
//!
//! Units live in two places so every reader finds them: each Arrow field's metadata
//! (`unit`, `description`; pyarrow and polars read these) and a file-level key `units`
//! holding a JSON object column → unit (DuckDB's `parquet_kv_metadata` reads that).
//!
//! Unit spelling, the same in every table: SI symbols, a product with a middle dot `·`
//! (`N·m`, `Pa·s`), a quotient with `/` (`rad/s`, `g/s`), a power with `^` (`m/s^2`,
//! `N·m/N^e`); `-` for a dimensionless number, the empty string for labels, statuses and
//! flags. Display units beside SI where a column's name says so: `km/h`, `rpm`, `deg`, `g`.
//!
//! Files are written to `NAME.tmp` and renamed when complete, so an interrupted run leaves
//! only complete files behind.

pub mod columns;

pub use columns::{Column, ColumnSpec, Get, Kind, Rows, Table};

use arrow::array::{
    ArrayBuilder, ArrayRef, BooleanBuilder, Float64Builder, Int64Builder, StringBuilder, UInt32Builder,
    UInt64Builder,
};
use arrow::datatypes::{DataType, SchemaRef};
use arrow::record_batch::RecordBatch;
use parquet::arrow::ArrowWriter;
use parquet::basic::{Compression, ZstdLevel};
use parquet::file::properties::WriterProperties;
use parquet::schema::types::ColumnPath;
use std::fs::File;
use std::path::{Path, PathBuf};

#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{path}: parquet: {source}")]
    Parquet {
        path: PathBuf,
        #[source]
        source: parquet::errors::ParquetError,
    },
    #[error("{path}: arrow: {source}")]
    Arrow {
        path: PathBuf,
        #[source]
        source: arrow::error::ArrowError,
    },
}

/// The reused Arrow builder of one column (one per [`Kind`]'s Arrow type).
#[derive(Debug)]
enum Builder {
    F64(Float64Builder),
    U32(UInt32Builder),
    U64(UInt64Builder),
    I64(Int64Builder),
    Bool(BooleanBuilder),
    Str(StringBuilder),
}

impl Builder {
    fn new(kind: Kind) -> Builder {
        match kind {
            Kind::F64 | Kind::OptF64 => Builder::F64(Float64Builder::new()),
            Kind::U32 | Kind::OptU32 => Builder::U32(UInt32Builder::new()),
            Kind::U64 => Builder::U64(UInt64Builder::new()),
            Kind::I64 => Builder::I64(Int64Builder::new()),
            Kind::Bool => Builder::Bool(BooleanBuilder::new()),
            Kind::Str => Builder::Str(StringBuilder::new()),
        }
    }

    /// Append the value `get` reads from `row`.
    fn push<T: Rows>(&mut self, get: &Get<T>, row: &T::Row<'_>) {
        match (get, self) {
            (Get::F64(f), Builder::F64(b)) => b.append_value(f(row)),
            (Get::OptF64(f), Builder::F64(b)) => b.append_option(f(row)),
            (Get::U32(f), Builder::U32(b)) => b.append_value(f(row)),
            (Get::OptU32(f), Builder::U32(b)) => b.append_option(f(row)),
            (Get::U64(f), Builder::U64(b)) => b.append_value(f(row)),
            (Get::I64(f), Builder::I64(b)) => b.append_value(f(row)),
            (Get::Bool(f), Builder::Bool(b)) => b.append_value(f(row)),
            (Get::Str(f), Builder::Str(b)) => b.append_value(f(row)),
            (get, b) => unreachable!("{:?} column with a {b:?} builder: built from it", get.kind()),
        }
    }

    fn len(&self) -> usize {
        match self {
            Builder::F64(b) => b.len(),
            Builder::U32(b) => b.len(),
            Builder::U64(b) => b.len(),
            Builder::I64(b) => b.len(),
            Builder::Bool(b) => b.len(),
            Builder::Str(b) => b.len(),
        }
    }

    /// The values pushed so far as an Arrow array; the builder starts over empty.
    fn finish(&mut self) -> ArrayRef {
        match self {
            Builder::F64(b) => ArrayBuilder::finish(b),
            Builder::U32(b) => ArrayBuilder::finish(b),
            Builder::U64(b) => ArrayBuilder::finish(b),
            Builder::I64(b) => ArrayBuilder::finish(b),
            Builder::Bool(b) => ArrayBuilder::finish(b),
            Builder::Str(b) => ArrayBuilder::finish(b),
        }
    }
}

/// Most rows in one row group. The row group in progress is held in memory until it closes,
/// as plain values (a page closes at 1 MB, which 8,192 f64s never reach): ~14 MB at 8,192
/// rows of the 216-column designs table. See [`balanced_row_group_rows`].
pub const MAX_ROW_GROUP_ROWS: usize = 8192;

/// Row-group rows that keep a table of `total_rows` rows cheapest to write: the writer holds
/// the row group in progress (8 B per f64 value) and every closed row group's metadata until
/// the footer (~420 B per column chunk: ~90 kB per row group of the designs table). Per
/// column that is 8 R + 420 N / R, least at R = √(52 N); rounded up to a multiple of 1,024 and
/// held to [1,024, [`MAX_ROW_GROUP_ROWS`]]. For the 10,000-design geometry study that is
/// 1,024 rows (2.6 MB of the two, against 15 MB at 8,192: its peak RSS fell from 24.4 to
/// ~20 MB); from 1.3 M rows on, 8,192.
pub fn balanced_row_group_rows(total_rows: u64) -> usize {
    let r = ((52.0 * total_rows as f64).sqrt().ceil() as usize).min(MAX_ROW_GROUP_ROWS);
    r.next_multiple_of(1024).max(1024)
}

/// A Parquet file being written: schema fixed by its [`Table`] at creation, zstd, one row
/// group per flushed chunk, atomically renamed into place by [`TableWriter::finish`].
pub struct TableWriter<'t, T: Rows> {
    path: PathBuf,
    tmp: PathBuf,
    table: &'t Table<T>,
    builders: Vec<Builder>,
    writer: Option<ArrowWriter<File>>,
    rows: u64,
}

/// File-level key-value metadata: `units` (JSON), plus whatever the caller adds
/// (sweep text, tcvt version, backend, adapter).
pub fn file_metadata<T: Rows>(
    table: &Table<T>,
    extra: &[(String, String)],
) -> Vec<parquet::file::metadata::KeyValue> {
    let units: serde_json::Map<String, serde_json::Value> = table
        .iter()
        .map(|c| (c.name.to_string(), serde_json::Value::String(c.unit.to_string())))
        .collect();
    let mut kv = vec![
        parquet::file::metadata::KeyValue::new(
            "units".to_string(),
            serde_json::Value::Object(units).to_string(),
        ),
        parquet::file::metadata::KeyValue::new(
            "tcvt_version".to_string(),
            env!("CARGO_PKG_VERSION").to_string(),
        ),
    ];
    for (k, v) in extra {
        kv.push(parquet::file::metadata::KeyValue::new(k.clone(), v.clone()));
    }
    kv
}

impl<'t, T: Rows> TableWriter<'t, T> {
    /// Create `path` (written as `path.tmp` until [`finish`](Self::finish)). Parent folders
    /// are created. Row groups hold at most [`MAX_ROW_GROUP_ROWS`] rows.
    pub fn create(
        path: &Path,
        table: &'t Table<T>,
        metadata: &[(String, String)],
    ) -> Result<Self, OutputError> {
        Self::create_with_row_groups(path, table, metadata, MAX_ROW_GROUP_ROWS)
    }

    /// [`create`](Self::create), with row groups of at most `row_group_rows` rows (for a
    /// table concatenated from many batches, [`balanced_row_group_rows`] of its size).
    pub fn create_with_row_groups(
        path: &Path,
        table: &'t Table<T>,
        metadata: &[(String, String)],
        row_group_rows: usize,
    ) -> Result<Self, OutputError> {
        if let Some(parent) = path.parent() {
            std::fs::create_dir_all(parent).map_err(|e| OutputError::Io {
                path: parent.to_path_buf(),
                source: e,
            })?;
        }
        let mut tmp = path.as_os_str().to_owned();
        tmp.push(".tmp");
        let tmp = PathBuf::from(tmp);
        let file = File::create(&tmp).map_err(|e| OutputError::Io {
            path: tmp.clone(),
            source: e,
        })?;
        // Dictionary encoding only where values repeat (strings, booleans: status,
        // warnings, names): on the f64 columns it never pays, and each column's dictionary
        // encoder reserves a hash table up front (15 MB over the 216 columns of
        // designs.parquet, three quarters of the geometry study's heap peak).
        let mut props = WriterProperties::builder()
            .set_compression(Compression::ZSTD(
                ZstdLevel::try_new(3).expect("valid zstd level"),
            ))
            .set_key_value_metadata(Some(file_metadata(table, metadata)))
            .set_max_row_group_row_count(Some(row_group_rows))
            .set_dictionary_enabled(false);
        for f in table.schema().fields() {
            if matches!(
                f.data_type(),
                DataType::Utf8 | DataType::LargeUtf8 | DataType::Boolean
            ) {
                props = props.set_column_dictionary_enabled(ColumnPath::from(f.name().as_str()), true);
            }
        }
        let props = props.build();
        let writer =
            ArrowWriter::try_new(file, table.schema(), Some(props)).map_err(|e| OutputError::Parquet {
                path: tmp.clone(),
                source: e,
            })?;
        Ok(TableWriter {
            path: path.to_path_buf(),
            tmp,
            builders: table.iter().map(|c| Builder::new(c.kind)).collect(),
            table,
            writer: Some(writer),
            rows: 0,
        })
    }

    /// Append one row: every column's accessor reads its value from `row`.
    pub fn push(&mut self, row: &T::Row<'_>) {
        for (c, b) in self.table.columns().iter().zip(&mut self.builders) {
            b.push(c.get(), row);
        }
    }

    /// Rows buffered and not yet flushed.
    pub fn pending(&self) -> usize {
        self.builders.first().map_or(0, Builder::len)
    }

    /// Rows written so far (flushed and pending).
    pub fn rows(&self) -> u64 {
        self.rows + self.pending() as u64
    }

    fn schema(&self) -> SchemaRef {
        self.table.schema()
    }

    /// Bytes the row group in progress holds in memory (encoded pages and open page buffers).
    pub fn in_progress_bytes(&self) -> usize {
        self.writer.as_ref().map_or(0, ArrowWriter::in_progress_size)
    }

    /// Write the buffered rows as one record batch / row group.
    pub fn flush(&mut self) -> Result<(), OutputError> {
        let n = self.pending();
        if n == 0 {
            return Ok(());
        }
        let arrays: Vec<ArrayRef> = self.builders.iter_mut().map(Builder::finish).collect();
        let batch = RecordBatch::try_new(self.schema(), arrays).map_err(|e| OutputError::Arrow {
            path: self.tmp.clone(),
            source: e,
        })?;
        self.write(&batch)
    }

    /// Write a ready record batch as one row group (after any pending rows). Its schema
    /// must be this table's (same columns, same order, same types).
    pub fn write_batch(&mut self, batch: &RecordBatch) -> Result<(), OutputError> {
        let batch = self.rebind(batch)?;
        self.write(&batch)
    }

    /// Append a record batch of this table's schema to the row group in progress (closed at
    /// the writer's row-group rows or by [`TableWriter::finish`]), not as its own row group:
    /// for concatenating many small batches (the writer keeps every row group's metadata,
    /// ~90 kB for 216 columns, until the footer; one row group per 8-design chunk grew the
    /// peak RSS with the chunk count).
    pub fn append_batch(&mut self, batch: &RecordBatch) -> Result<(), OutputError> {
        let batch = self.rebind(batch)?;
        self.append(&batch)
    }

    /// Flush the pending rows, then `batch`'s columns under this table's schema (with its
    /// field metadata).
    fn rebind(&mut self, batch: &RecordBatch) -> Result<RecordBatch, OutputError> {
        self.flush()?;
        RecordBatch::try_new(self.schema(), batch.columns().to_vec()).map_err(|e| OutputError::Arrow {
            path: self.tmp.clone(),
            source: e,
        })
    }

    /// Add a record batch to the row group in progress.
    fn append(&mut self, batch: &RecordBatch) -> Result<(), OutputError> {
        let w = self.writer.as_mut().expect("writer open until finish");
        w.write(batch).map_err(|e| OutputError::Parquet {
            path: self.tmp.clone(),
            source: e,
        })?;
        self.rows += batch.num_rows() as u64;
        Ok(())
    }

    /// One record batch as one row group.
    fn write(&mut self, batch: &RecordBatch) -> Result<(), OutputError> {
        self.append(batch)?;
        let w = self.writer.as_mut().expect("writer open until finish");
        w.flush().map_err(|e| OutputError::Parquet {
            path: self.tmp.clone(),
            source: e,
        })
    }

    /// Flush, close, fsync and rename into place. Returns the rows written.
    ///
    /// (Row groups hold at most the writer's row-group rows.)
    pub fn finish(mut self) -> Result<u64, OutputError> {
        self.flush()?;
        let w = self.writer.take().expect("writer open until finish");
        let file = w.into_inner().map_err(|e| OutputError::Parquet {
            path: self.tmp.clone(),
            source: e,
        })?;
        file.sync_all().map_err(|e| OutputError::Io {
            path: self.tmp.clone(),
            source: e,
        })?;
        drop(file);
        std::fs::rename(&self.tmp, &self.path).map_err(|e| OutputError::Io {
            path: self.path.clone(),
            source: e,
        })?;
        Ok(self.rows)
    }
}

impl<T: Rows> Drop for TableWriter<'_, T> {
    /// An unfinished table (error, panic, Ctrl-C unwinding) leaves no partial file behind.
    fn drop(&mut self) {
        if self.writer.is_some() {
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

/// Read a whole Parquet file back as record batches (one per row group, ≤ 65,536 rows
/// each). Meant for one chunk file at a time: memory is the file's decoded size.
///
/// The columns are read in groups of [`READ_COLUMN_GROUP`] and the batches joined again: a
/// reader keeps one zstd decompression context (~96 kB) per column it has open, so reading
/// the 216 columns of a designs chunk at once held 20 MB of them (half of the 10,000-design
/// geometry study's peak RSS, at the designs.parquet assembly).
pub fn read_batches(path: &Path) -> Result<Vec<RecordBatch>, OutputError> {
    let parquet_err = |e| OutputError::Parquet {
        path: path.to_path_buf(),
        source: e,
    };
    let arrow_err = |e| OutputError::Arrow {
        path: path.to_path_buf(),
        source: e,
    };
    use parquet::arrow::arrow_reader::{ArrowReaderMetadata, ParquetRecordBatchReaderBuilder};
    let io_err = |e| OutputError::Io {
        path: path.to_path_buf(),
        source: e,
    };
    let file = File::open(path).map_err(io_err)?;
    // The footer is parsed once; each column group's reader shares it.
    let meta = ArrowReaderMetadata::load(&file, Default::default()).map_err(parquet_err)?;
    let schema = meta.schema().clone();
    let n_cols = schema.fields().len();
    // Each group's batches, in order; every group splits the rows alike (same row groups,
    // same batch size).
    let mut groups: Vec<Vec<RecordBatch>> = Vec::new();
    for start in (0..n_cols.max(1)).step_by(READ_COLUMN_GROUP) {
        let builder = ParquetRecordBatchReaderBuilder::new_with_metadata(
            file.try_clone().map_err(io_err)?,
            meta.clone(),
        );
        let cols = start..(start + READ_COLUMN_GROUP).min(n_cols);
        let mask = parquet::arrow::ProjectionMask::roots(builder.parquet_schema(), cols);
        let reader = builder
            .with_projection(mask)
            .with_batch_size(1 << 16)
            .build()
            .map_err(parquet_err)?;
        groups.push(reader.collect::<Result<Vec<_>, _>>().map_err(arrow_err)?);
    }
    let n_batches = groups[0].len();
    if groups.iter().any(|g| g.len() != n_batches) {
        return Err(OutputError::Io {
            path: path.to_path_buf(),
            source: std::io::Error::other("column groups read back in different batch counts"),
        });
    }
    (0..n_batches)
        .map(|i| {
            let columns: Vec<ArrayRef> = groups
                .iter()
                .flat_map(|g| g[i].columns().iter().cloned())
                .collect();
            RecordBatch::try_new(schema.clone(), columns).map_err(arrow_err)
        })
        .collect()
}

/// Columns [`read_batches`] opens at a time.
pub const READ_COLUMN_GROUP: usize = 24;

/// The file-level key-value metadata of a Parquet file.
pub fn read_key_value_metadata(path: &Path) -> Result<Vec<(String, String)>, OutputError> {
    use parquet::file::reader::{FileReader, SerializedFileReader};
    let file = File::open(path).map_err(|e| OutputError::Io {
        path: path.to_path_buf(),
        source: e,
    })?;
    let r = SerializedFileReader::new(file).map_err(|e| OutputError::Parquet {
        path: path.to_path_buf(),
        source: e,
    })?;
    Ok(r.metadata()
        .file_metadata()
        .key_value_metadata()
        .map(|kv| {
            kv.iter()
                .map(|k| (k.key.clone(), k.value.clone().unwrap_or_default()))
                .collect()
        })
        .unwrap_or_default())
}

#[cfg(test)]
mod tests {
    use super::*;
    use arrow::array::{Array, AsArray};
    use arrow::datatypes::{Float64Type, UInt32Type};
    use parquet::file::reader::{FileReader, SerializedFileReader};
    use std::sync::LazyLock;

    /// A test row: (θ, status, n).
    struct Test;
    impl Rows for Test {
        type Row<'r> = (f64, &'r str, u32);
    }

    fn test_columns() -> Vec<Column<Test>> {
        vec![
            Column::f64("theta", "rad", "tilt", |r: &(f64, &str, u32)| r.0),
            Column::str("status", "", "solve status", |r: &(f64, &str, u32)| r.1.into()),
            Column::u32("n", "-", "count", |r: &(f64, &str, u32)| r.2),
        ]
    }

    static COLS: LazyLock<Table<Test>> = LazyLock::new(|| Table::new(test_columns()));

    #[test]
    fn writes_units_and_renames_atomically() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("t.parquet");
        let mut w = TableWriter::create(&path, &COLS, &[("backend".into(), "cpu".into())]).unwrap();
        for i in 0..10 {
            w.push(&(i as f64 * 0.1, "ok", i));
            if i == 4 {
                w.flush().unwrap();
            }
        }
        assert!(!path.exists(), "only the .tmp exists until finish");
        assert_eq!(w.finish().unwrap(), 10);
        let r = SerializedFileReader::new(File::open(&path).unwrap()).unwrap();
        let md = r.metadata();
        assert_eq!(md.file_metadata().num_rows(), 10);
        assert_eq!(md.num_row_groups(), 2);
        let kv = md.file_metadata().key_value_metadata().unwrap();
        let units = kv
            .iter()
            .find(|k| k.key == "units")
            .unwrap()
            .value
            .clone()
            .unwrap();
        assert!(units.contains("\"theta\":\"rad\""), "{units}");
        assert!(kv.iter().any(|k| k.key == "backend"));
        let b = &read_batches(&path).unwrap()[0];
        assert_eq!(b.column(0).as_primitive::<Float64Type>().value(5), 5.0 * 0.1);
        assert_eq!(b.column(1).as_string::<i32>().value(9), "ok");
        assert_eq!(b.column(2).as_primitive::<UInt32Type>().value(9), 9);
    }

    #[test]
    fn nullable_columns_write_nulls() {
        struct N;
        impl Rows for N {
            type Row<'r> = (Option<f64>, Option<u32>);
        }
        let ncols = Table::<N>::new(vec![
            Column::opt_f64("x", "J", "energy", |r: &(Option<f64>, Option<u32>)| r.0),
            Column::opt_u32("n", "-", "count", |r: &(Option<f64>, Option<u32>)| r.1),
        ]);
        assert_eq!(
            ncols.iter().map(|c| c.kind).collect::<Vec<_>>(),
            [Kind::OptF64, Kind::OptU32],
            "the accessor's type is the column's"
        );
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("n.parquet");
        let mut w = TableWriter::create(&path, &ncols, &[]).unwrap();
        w.push(&(Some(1.5), None));
        w.push(&(None, Some(7)));
        assert_eq!(w.finish().unwrap(), 2);
        let b = &read_batches(&path).unwrap()[0];
        assert!(b.schema().field(0).is_nullable() && b.schema().field(1).is_nullable());
        let x = b.column(0).as_primitive::<Float64Type>();
        let n = b.column(1).as_primitive::<UInt32Type>();
        assert_eq!((x.is_null(0), x.value(0), x.is_null(1)), (false, 1.5, true));
        assert_eq!((n.is_null(0), n.is_null(1), n.value(1)), (true, false, 7));
        assert_eq!(b.schema().field(0).metadata()["unit"], "J");
    }

    #[test]
    fn nested_columns_read_their_part_of_the_row() {
        struct Outer;
        impl Rows for Outer {
            type Row<'r> = (&'r str, (f64, &'r str, u32));
        }
        let mut cols = vec![Column::<Outer>::str("key", "", "key", |r: &(&str, _)| r.0.into())];
        cols.extend(
            test_columns()
                .into_iter()
                .map(|c| c.nest(|r: &(&str, (f64, &str, u32))| &r.1)),
        );
        let t = Table::new(cols);
        assert_eq!(
            t.iter().map(|c| (c.name, c.kind, c.unit)).collect::<Vec<_>>(),
            [
                ("key", Kind::Str, ""),
                ("theta", Kind::F64, "rad"),
                ("status", Kind::Str, ""),
                ("n", Kind::U32, "-")
            ]
        );
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("o.parquet");
        let mut w = TableWriter::create(&path, &t, &[]).unwrap();
        w.push(&("a", (2.5, "gross_slip", 3)));
        w.finish().unwrap();
        let b = &read_batches(&path).unwrap()[0];
        assert_eq!(b.column(0).as_string::<i32>().value(0), "a");
        assert_eq!(b.column(1).as_primitive::<Float64Type>().value(0), 2.5);
        assert_eq!(b.column(2).as_string::<i32>().value(0), "gross_slip");
        assert_eq!(b.column(3).as_primitive::<UInt32Type>().value(0), 3);
    }

    #[test]
    #[should_panic(expected = "column `n` appears twice")]
    fn duplicate_column_names_are_refused() {
        Table::<Test>::new(vec![
            Column::u32("n", "-", "count", |r: &(f64, &str, u32)| r.2),
            Column::f64("n", "-", "again", |r: &(f64, &str, u32)| r.0),
        ]);
    }

    #[test]
    fn balanced_row_groups_follow_the_square_root_rule() {
        assert_eq!(balanced_row_group_rows(0), 1024);
        assert_eq!(balanced_row_group_rows(10_000), 1024);
        // √(52 · 100,000) = 2,280 → 3,072.
        assert_eq!(balanced_row_group_rows(100_000), 3072);
        assert_eq!(balanced_row_group_rows(1_000_000), 8192);
        assert_eq!(balanced_row_group_rows(u64::MAX / 64), MAX_ROW_GROUP_ROWS);
    }

    /// Concatenating many small batches (the designs.parquet assembly) holds at most one
    /// row group of plain values in memory, closing row groups at the rows asked for.
    #[test]
    fn appended_batches_close_row_groups_at_the_rows_asked_for() {
        struct Wide;
        impl Rows for Wide {
            type Row<'r> = f64;
        }
        const COLUMNS: usize = 64;
        const ROWS: usize = 1024;
        let t = Table::<Wide>::new(
            (0..COLUMNS)
                .map(|i| Column::f64(format!("c{i}"), "-", "test", move |r: &f64| r * i as f64))
                .collect(),
        );
        let dir = tempfile::tempdir().unwrap();
        let src_path = dir.path().join("src.parquet");
        let mut src = TableWriter::create(&src_path, &t, &[]).unwrap();
        for i in 0..100 {
            src.push(&(i as f64));
        }
        src.finish().unwrap();
        let batch = read_batches(&src_path).unwrap().remove(0);
        let path = dir.path().join("w.parquet");
        let mut w = TableWriter::create_with_row_groups(&path, &t, &[], ROWS).unwrap();
        let mut peak = 0;
        for _ in 0..50 {
            w.append_batch(&batch).unwrap();
            peak = peak.max(w.in_progress_bytes());
        }
        assert_eq!(w.finish().unwrap(), 5000);
        let one_group = COLUMNS * 8 * ROWS;
        assert!(
            peak <= one_group + one_group / 4,
            "in-progress row group {peak} B, one {ROWS}-row group's plain values {one_group} B"
        );
        let r = SerializedFileReader::new(File::open(&path).unwrap()).unwrap();
        let groups: Vec<i64> = r.metadata().row_groups().iter().map(|g| g.num_rows()).collect();
        assert_eq!(groups, [1024, 1024, 1024, 1024, 904]);
    }

    #[test]
    fn dropped_writer_leaves_nothing() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("t.parquet");
        {
            let mut w = TableWriter::create(&path, &COLS, &[]).unwrap();
            w.push(&(1.0, "ok", 1));
        }
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
    }
}
