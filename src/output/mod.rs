//! Parquet tables with units: a fixed schema per table, reused column buffers, one record
//! batch per chunk, and key-value metadata carrying the sweep text, version and backend.
//!
//! Units live in two places so every reader finds them: each Arrow field's metadata
//! (`unit`, `description`; pyarrow and polars read these) and a file-level key `units`
//! holding a JSON object column → unit (DuckDB's `parquet_kv_metadata` reads that).
//!
//! Files are written to `NAME.tmp` and renamed when complete, so an interrupted run leaves
//! only complete files behind.

use arrow::array::{ArrayRef, BooleanArray, Float64Array, Int64Array, StringArray, UInt32Array, UInt64Array};
use arrow::datatypes::{DataType, Field, Schema, SchemaRef};
use arrow::record_batch::RecordBatch;
use parquet::arrow::ArrowWriter;
use parquet::basic::{Compression, ZstdLevel};
use parquet::file::properties::WriterProperties;
use std::collections::HashMap;
use std::fs::File;
use std::path::{Path, PathBuf};
use std::sync::Arc;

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
    #[error("column `{column}` has {got} rows, expected {want}")]
    RaggedColumns { column: String, got: usize, want: usize },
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
}

/// One column of a table's fixed schema.
#[derive(Debug, Clone)]
pub struct ColumnSpec {
    pub name: &'static str,
    pub kind: Kind,
    /// SI unit, or "-" for dimensionless, "" for labels.
    pub unit: &'static str,
    pub description: &'static str,
}

impl ColumnSpec {
    pub const fn new(name: &'static str, kind: Kind, unit: &'static str, description: &'static str) -> Self {
        ColumnSpec {
            name,
            kind,
            unit,
            description,
        }
    }
}

/// Build the Arrow schema with unit metadata on each field.
pub fn schema(columns: &[ColumnSpec]) -> SchemaRef {
    let fields: Vec<Field> = columns
        .iter()
        .map(|c| {
            let dt = match c.kind {
                Kind::F64 | Kind::OptF64 => DataType::Float64,
                Kind::U32 | Kind::OptU32 => DataType::UInt32,
                Kind::U64 => DataType::UInt64,
                Kind::I64 => DataType::Int64,
                Kind::Bool => DataType::Boolean,
                Kind::Str => DataType::Utf8,
            };
            let mut md = HashMap::new();
            md.insert("unit".to_string(), c.unit.to_string());
            md.insert("description".to_string(), c.description.to_string());
            Field::new(c.name, dt, c.kind.nullable()).with_metadata(md)
        })
        .collect();
    Arc::new(Schema::new(fields))
}

/// Reusable column buffers for one table; `push_*` by column index, `flush` per chunk.
#[derive(Debug)]
pub enum Buffer {
    F64(Vec<f64>),
    U32(Vec<u32>),
    U64(Vec<u64>),
    I64(Vec<i64>),
    Bool(Vec<bool>),
    Str(Vec<String>),
    OptF64(Vec<Option<f64>>),
    OptU32(Vec<Option<u32>>),
}

impl Buffer {
    fn new(kind: Kind) -> Buffer {
        match kind {
            Kind::F64 => Buffer::F64(Vec::new()),
            Kind::U32 => Buffer::U32(Vec::new()),
            Kind::U64 => Buffer::U64(Vec::new()),
            Kind::I64 => Buffer::I64(Vec::new()),
            Kind::Bool => Buffer::Bool(Vec::new()),
            Kind::Str => Buffer::Str(Vec::new()),
            Kind::OptF64 => Buffer::OptF64(Vec::new()),
            Kind::OptU32 => Buffer::OptU32(Vec::new()),
        }
    }

    fn len(&self) -> usize {
        match self {
            Buffer::F64(v) => v.len(),
            Buffer::U32(v) => v.len(),
            Buffer::U64(v) => v.len(),
            Buffer::I64(v) => v.len(),
            Buffer::Bool(v) => v.len(),
            Buffer::Str(v) => v.len(),
            Buffer::OptF64(v) => v.len(),
            Buffer::OptU32(v) => v.len(),
        }
    }

    /// Move the contents into an Arrow array, leaving the buffer empty (capacity kept
    /// where Arrow allows).
    fn take(&mut self) -> ArrayRef {
        match self {
            Buffer::F64(v) => Arc::new(Float64Array::from(std::mem::take(v))),
            Buffer::U32(v) => Arc::new(UInt32Array::from(std::mem::take(v))),
            Buffer::U64(v) => Arc::new(UInt64Array::from(std::mem::take(v))),
            Buffer::I64(v) => Arc::new(Int64Array::from(std::mem::take(v))),
            Buffer::Bool(v) => Arc::new(BooleanArray::from(std::mem::take(v))),
            Buffer::Str(v) => {
                let a = Arc::new(StringArray::from_iter_values(v.iter()));
                v.clear();
                a
            }
            Buffer::OptF64(v) => Arc::new(Float64Array::from(std::mem::take(v))),
            Buffer::OptU32(v) => Arc::new(UInt32Array::from(std::mem::take(v))),
        }
    }
}

/// A row under construction: values pushed in schema order.
pub struct Row<'a> {
    buffers: &'a mut [Buffer],
    next: usize,
}

impl Row<'_> {
    fn slot(&mut self) -> &mut Buffer {
        let b = &mut self.buffers[self.next];
        self.next += 1;
        b
    }
    pub fn f64(&mut self, v: f64) -> &mut Self {
        match self.slot() {
            Buffer::F64(b) => b.push(v),
            other => panic!("column type mismatch: pushed f64 into {other:?}"),
        }
        self
    }
    pub fn u32(&mut self, v: u32) -> &mut Self {
        match self.slot() {
            Buffer::U32(b) => b.push(v),
            other => panic!("column type mismatch: pushed u32 into {other:?}"),
        }
        self
    }
    pub fn u64(&mut self, v: u64) -> &mut Self {
        match self.slot() {
            Buffer::U64(b) => b.push(v),
            other => panic!("column type mismatch: pushed u64 into {other:?}"),
        }
        self
    }
    pub fn i64(&mut self, v: i64) -> &mut Self {
        match self.slot() {
            Buffer::I64(b) => b.push(v),
            other => panic!("column type mismatch: pushed i64 into {other:?}"),
        }
        self
    }
    pub fn bool(&mut self, v: bool) -> &mut Self {
        match self.slot() {
            Buffer::Bool(b) => b.push(v),
            other => panic!("column type mismatch: pushed bool into {other:?}"),
        }
        self
    }
    /// A nullable f64 column's value (None: null).
    pub fn opt_f64(&mut self, v: Option<f64>) -> &mut Self {
        match self.slot() {
            Buffer::OptF64(b) => b.push(v),
            other => panic!("column type mismatch: pushed Option<f64> into {other:?}"),
        }
        self
    }
    /// A nullable u32 column's value (None: null).
    pub fn opt_u32(&mut self, v: Option<u32>) -> &mut Self {
        match self.slot() {
            Buffer::OptU32(b) => b.push(v),
            other => panic!("column type mismatch: pushed Option<u32> into {other:?}"),
        }
        self
    }
    pub fn str(&mut self, v: &str) -> &mut Self {
        match self.slot() {
            Buffer::Str(b) => b.push(v.to_string()),
            other => panic!("column type mismatch: pushed str into {other:?}"),
        }
        self
    }
}

/// A Parquet file being written: schema fixed at creation, zstd, one row group per
/// flushed chunk, atomically renamed into place by [`TableWriter::finish`].
pub struct TableWriter {
    path: PathBuf,
    tmp: PathBuf,
    schema: SchemaRef,
    buffers: Vec<Buffer>,
    writer: Option<ArrowWriter<File>>,
    rows: u64,
}

/// File-level key-value metadata: `units` (JSON), plus whatever the caller adds
/// (sweep text, tcvt version, backend, adapter).
pub fn file_metadata(
    columns: &[ColumnSpec],
    extra: &[(String, String)],
) -> Vec<parquet::file::metadata::KeyValue> {
    let units: serde_json::Map<String, serde_json::Value> = columns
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

impl TableWriter {
    /// Create `path` (written as `path.tmp` until [`finish`](Self::finish)). Parent folders
    /// are created.
    pub fn create(
        path: &Path,
        columns: &[ColumnSpec],
        metadata: &[(String, String)],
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
        let schema = schema(columns);
        let props = WriterProperties::builder()
            .set_compression(Compression::ZSTD(
                ZstdLevel::try_new(3).expect("valid zstd level"),
            ))
            .set_key_value_metadata(Some(file_metadata(columns, metadata)))
            .build();
        let writer =
            ArrowWriter::try_new(file, schema.clone(), Some(props)).map_err(|e| OutputError::Parquet {
                path: tmp.clone(),
                source: e,
            })?;
        Ok(TableWriter {
            path: path.to_path_buf(),
            tmp,
            buffers: columns.iter().map(|c| Buffer::new(c.kind)).collect(),
            schema,
            writer: Some(writer),
            rows: 0,
        })
    }

    /// Start a row; push every column's value in schema order.
    pub fn row(&mut self) -> Row<'_> {
        Row {
            buffers: &mut self.buffers,
            next: 0,
        }
    }

    /// Rows buffered and not yet flushed.
    pub fn pending(&self) -> usize {
        self.buffers.first().map_or(0, |b| b.len())
    }

    /// Rows written so far (flushed and pending).
    pub fn rows(&self) -> u64 {
        self.rows + self.pending() as u64
    }

    /// Write the buffered rows as one record batch / row group.
    pub fn flush(&mut self) -> Result<(), OutputError> {
        let n = self.pending();
        if n == 0 {
            return Ok(());
        }
        for (b, f) in self.buffers.iter().zip(self.schema.fields()) {
            if b.len() != n {
                return Err(OutputError::RaggedColumns {
                    column: f.name().clone(),
                    got: b.len(),
                    want: n,
                });
            }
        }
        let arrays: Vec<ArrayRef> = self.buffers.iter_mut().map(|b| b.take()).collect();
        let batch = RecordBatch::try_new(self.schema.clone(), arrays).map_err(|e| OutputError::Arrow {
            path: self.tmp.clone(),
            source: e,
        })?;
        let w = self.writer.as_mut().expect("writer open until finish");
        w.write(&batch).map_err(|e| OutputError::Parquet {
            path: self.tmp.clone(),
            source: e,
        })?;
        w.flush().map_err(|e| OutputError::Parquet {
            path: self.tmp.clone(),
            source: e,
        })?;
        self.rows += n as u64;
        Ok(())
    }

    /// Write a ready record batch as one row group (after any pending rows). Its schema
    /// must be this table's (same columns, same order, same types).
    pub fn write_batch(&mut self, batch: &RecordBatch) -> Result<(), OutputError> {
        self.flush()?;
        let batch = RecordBatch::try_new(self.schema.clone(), batch.columns().to_vec()).map_err(|e| {
            OutputError::Arrow {
                path: self.tmp.clone(),
                source: e,
            }
        })?;
        let w = self.writer.as_mut().expect("writer open until finish");
        w.write(&batch).map_err(|e| OutputError::Parquet {
            path: self.tmp.clone(),
            source: e,
        })?;
        w.flush().map_err(|e| OutputError::Parquet {
            path: self.tmp.clone(),
            source: e,
        })?;
        self.rows += batch.num_rows() as u64;
        Ok(())
    }

    /// Flush, close, fsync and rename into place. Returns the rows written.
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

impl Drop for TableWriter {
    /// An unfinished table (error, panic, Ctrl-C unwinding) leaves no partial file behind.
    fn drop(&mut self) {
        if self.writer.is_some() {
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

/// Read a whole Parquet file back as record batches (one per row group, ≤ `batch_rows`
/// rows each). Meant for one chunk file at a time: memory is the file's decoded size.
pub fn read_batches(path: &Path) -> Result<Vec<RecordBatch>, OutputError> {
    let file = File::open(path).map_err(|e| OutputError::Io {
        path: path.to_path_buf(),
        source: e,
    })?;
    let reader = parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder::try_new(file)
        .map_err(|e| OutputError::Parquet {
            path: path.to_path_buf(),
            source: e,
        })?
        .with_batch_size(1 << 16)
        .build()
        .map_err(|e| OutputError::Parquet {
            path: path.to_path_buf(),
            source: e,
        })?;
    reader
        .map(|b| {
            b.map_err(|e| OutputError::Arrow {
                path: path.to_path_buf(),
                source: e,
            })
        })
        .collect()
}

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
    use parquet::file::reader::{FileReader, SerializedFileReader};

    const COLS: &[ColumnSpec] = &[
        ColumnSpec::new("theta", Kind::F64, "rad", "tilt"),
        ColumnSpec::new("status", Kind::Str, "", "solve status"),
        ColumnSpec::new("n", Kind::U32, "-", "count"),
    ];

    #[test]
    fn writes_units_and_renames_atomically() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("t.parquet");
        let mut w = TableWriter::create(&path, COLS, &[("backend".into(), "cpu".into())]).unwrap();
        for i in 0..10 {
            w.row().f64(i as f64 * 0.1).str("ok").u32(i);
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
    }

    #[test]
    fn nullable_columns_write_nulls() {
        use arrow::array::{Array, AsArray};
        use arrow::datatypes::{Float64Type, UInt32Type};
        const NCOLS: &[ColumnSpec] = &[
            ColumnSpec::new("x", Kind::OptF64, "J", "energy"),
            ColumnSpec::new("n", Kind::OptU32, "-", "count"),
        ];
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("n.parquet");
        let mut w = TableWriter::create(&path, NCOLS, &[]).unwrap();
        w.row().opt_f64(Some(1.5)).opt_u32(None);
        w.row().opt_f64(None).opt_u32(Some(7));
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
    fn dropped_writer_leaves_nothing() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("t.parquet");
        {
            let mut w = TableWriter::create(&path, COLS, &[]).unwrap();
            w.row().f64(1.0).str("ok").u32(1);
        }
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
    }
}
