//! Flat typed tables and their Parquet form.
//!
//! Every artifact of the pipeline is a long ("tidy") table of a few numeric or string columns, so a
//! small column enum is all we need on top of arrow-rs. Columns are written non-nullable unless
//! they are `Opt*`, so pyarrow/pandas/polars/DuckDB see exactly the documented types. Reading
//! accepts any integer or float width for user files ([`Table::u32s`], [`Table::f64s`]) and says
//! which file and column is wrong when a value does not fit.

use std::borrow::Cow;
use std::fs::File;
use std::path::Path;
use std::sync::Arc;

use anyhow::{anyhow, bail, Context, Result};
use arrow_array::{
    Array, ArrayRef, ArrowPrimitiveType, BooleanArray, Float64Array, Int16Array, Int32Array,
    Int64Array, LargeStringArray, PrimitiveArray, RecordBatch, StringArray, UInt16Array,
    UInt32Array, UInt64Array, UInt8Array,
};
use arrow_schema::{DataType, Field, Schema};
use parquet::arrow::arrow_reader::{
    ArrowReaderMetadata, ArrowReaderOptions, ParquetRecordBatchReaderBuilder,
};
use parquet::arrow::arrow_writer::ArrowWriterOptions;
use parquet::arrow::{ArrowWriter, ProjectionMask};
use parquet::basic::{Compression, ZstdLevel};
use parquet::file::metadata::KeyValue;
use parquet::file::properties::WriterProperties;
use rayon::prelude::*;

/// One column's values.
#[derive(Clone, Debug, PartialEq)]
pub enum Column {
    Bool(Vec<bool>),
    U8(Vec<u8>),
    OptU8(Vec<Option<u8>>),
    U16(Vec<u16>),
    U32(Vec<u32>),
    U64(Vec<u64>),
    I16(Vec<i16>),
    I32(Vec<i32>),
    I64(Vec<i64>),
    F64(Vec<f64>),
    OptF64(Vec<Option<f64>>),
    Str(Vec<String>),
    /// Strings from a few labels, one byte per row: `labels[codes[i]]` (a block column of 10⁸
    /// synapses). Written as an ordinary string column, so readers see strings; never read back
    /// as this variant.
    Labels {
        codes: Vec<u8>,
        labels: Vec<&'static str>,
    },
}

impl Column {
    pub fn len(&self) -> usize {
        match self {
            Column::Bool(v) => v.len(),
            Column::U8(v) => v.len(),
            Column::OptU8(v) => v.len(),
            Column::U16(v) => v.len(),
            Column::U32(v) => v.len(),
            Column::U64(v) => v.len(),
            Column::I16(v) => v.len(),
            Column::I32(v) => v.len(),
            Column::I64(v) => v.len(),
            Column::F64(v) => v.len(),
            Column::OptF64(v) => v.len(),
            Column::Str(v) => v.len(),
            Column::Labels { codes, .. } => codes.len(),
        }
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    fn reserve(&mut self, additional: usize) {
        match self {
            Column::Bool(v) => v.reserve(additional),
            Column::U8(v) => v.reserve(additional),
            Column::OptU8(v) => v.reserve(additional),
            Column::U16(v) => v.reserve(additional),
            Column::U32(v) => v.reserve(additional),
            Column::U64(v) => v.reserve(additional),
            Column::I16(v) => v.reserve(additional),
            Column::I32(v) => v.reserve(additional),
            Column::I64(v) => v.reserve(additional),
            Column::F64(v) => v.reserve(additional),
            Column::OptF64(v) => v.reserve(additional),
            Column::Str(v) => v.reserve(additional),
            Column::Labels { codes, .. } => codes.reserve(additional),
        }
    }

    /// Rows `r` of the column as an Arrow array (a copy of just those rows).
    fn to_arrow_range(&self, r: std::ops::Range<usize>) -> (DataType, bool, ArrayRef) {
        match self {
            Column::Bool(v) => (
                DataType::Boolean,
                false,
                Arc::new(BooleanArray::from(v[r.clone()].to_vec())),
            ),
            Column::U8(v) => (
                DataType::UInt8,
                false,
                Arc::new(UInt8Array::from(v[r.clone()].to_vec())),
            ),
            Column::OptU8(v) => (
                DataType::UInt8,
                true,
                Arc::new(UInt8Array::from(v[r.clone()].to_vec())),
            ),
            Column::U16(v) => (
                DataType::UInt16,
                false,
                Arc::new(UInt16Array::from(v[r.clone()].to_vec())),
            ),
            Column::U32(v) => (
                DataType::UInt32,
                false,
                Arc::new(UInt32Array::from(v[r.clone()].to_vec())),
            ),
            Column::U64(v) => (
                DataType::UInt64,
                false,
                Arc::new(UInt64Array::from(v[r.clone()].to_vec())),
            ),
            Column::I16(v) => (
                DataType::Int16,
                false,
                Arc::new(Int16Array::from(v[r.clone()].to_vec())),
            ),
            Column::I32(v) => (
                DataType::Int32,
                false,
                Arc::new(Int32Array::from(v[r.clone()].to_vec())),
            ),
            Column::I64(v) => (
                DataType::Int64,
                false,
                Arc::new(Int64Array::from(v[r.clone()].to_vec())),
            ),
            Column::F64(v) => (
                DataType::Float64,
                false,
                Arc::new(Float64Array::from(v[r.clone()].to_vec())),
            ),
            Column::OptF64(v) => (
                DataType::Float64,
                true,
                Arc::new(Float64Array::from(v[r.clone()].to_vec())),
            ),
            Column::Str(v) => (
                DataType::Utf8,
                false,
                Arc::new(StringArray::from(v[r.clone()].to_vec())),
            ),
            Column::Labels { codes, labels } => (
                DataType::Utf8,
                false,
                Arc::new(StringArray::from_iter_values(
                    codes[r.clone()].iter().map(|&c| labels[c as usize]),
                )),
            ),
        }
    }
}

/// Named columns of equal length.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Table {
    pub columns: Vec<(String, Column)>,
}

impl Table {
    pub fn new() -> Self {
        Table::default()
    }

    /// Adds a column (builder style).
    pub fn with(mut self, name: &str, col: Column) -> Self {
        self.columns.push((name.to_string(), col));
        self
    }

    pub fn n_rows(&self) -> usize {
        self.columns.first().map_or(0, |(_, c)| c.len())
    }

    /// Removes column `name` and returns it (moves a large column out without a copy).
    pub fn take(&mut self, name: &str) -> Option<Column> {
        let i = self.columns.iter().position(|(n, _)| n == name)?;
        Some(self.columns.remove(i).1)
    }

    pub fn column(&self, name: &str) -> Result<&Column> {
        self.columns
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, c)| c)
            .ok_or_else(|| {
                let have: Vec<&str> = self.columns.iter().map(|(n, _)| n.as_str()).collect();
                anyhow!(
                    "missing column `{name}` (columns present: {})",
                    have.join(", ")
                )
            })
    }

    pub fn has(&self, name: &str) -> bool {
        self.columns.iter().any(|(n, _)| n == name)
    }

    /// Any integer column as u32, failing on negative or too large values.
    pub fn u32s(&self, name: &str) -> Result<Vec<u32>> {
        self.ints(name)?
            .into_iter()
            .enumerate()
            .map(|(row, v)| {
                u32::try_from(v)
                    .map_err(|_| anyhow!("column `{name}` row {row}: {v} is not a valid u32"))
            })
            .collect()
    }

    /// [`Table::u32s`] without a copy when the column already holds u32 (the usual case for ids).
    pub fn u32s_ref(&self, name: &str) -> Result<Cow<'_, [u32]>> {
        match self.column(name)? {
            Column::U32(v) => Ok(Cow::Borrowed(v)),
            _ => self.u32s(name).map(Cow::Owned),
        }
    }

    /// [`Table::finite_f64s`] without a copy when the column already holds f64.
    pub fn finite_f64s_ref(&self, name: &str) -> Result<Cow<'_, [f64]>> {
        match self.column(name)? {
            Column::F64(v) => {
                check_finite(name, v)?;
                Ok(Cow::Borrowed(v))
            }
            _ => self.finite_f64s(name).map(Cow::Owned),
        }
    }

    /// Any integer column as i16, failing on values outside `range` (`what` says what the range is,
    /// for the error). Without the i64 detour of [`Table::ints`] for 16- and 32-bit columns.
    pub fn i16s_in(
        &self,
        name: &str,
        range: std::ops::RangeInclusive<i16>,
        what: &str,
    ) -> Result<Vec<i16>> {
        fn convert<T: Copy + Into<i64> + Send + Sync>(
            name: &str,
            v: &[T],
            range: &std::ops::RangeInclusive<i16>,
            what: &str,
        ) -> Result<Vec<i16>> {
            // In parallel chunks: a million-row edge column is checked and narrowed in ~1 ms.
            const CHUNK: usize = 1 << 16;
            let (lo, hi) = (*range.start() as i64, *range.end() as i64);
            let (min, max) = v
                .par_chunks(CHUNK)
                .map(|c| {
                    c.iter()
                        .fold((lo, hi), |(a, b), &x| (a.min(x.into()), b.max(x.into())))
                })
                .reduce(|| (lo, hi), |(a, b), (c, d)| (a.min(c), b.max(d)));
            if min < lo || max > hi {
                let row = v
                    .iter()
                    .position(|&x| !(lo..=hi).contains(&x.into()))
                    .unwrap_or(0);
                bail!(
                    "column `{name}` row {row}: {} is outside {what} {lo}..={hi}",
                    v[row].into()
                );
            }
            Ok(v.par_iter()
                .with_min_len(CHUNK)
                .map(|&x| x.into() as i16)
                .collect())
        }
        match self.column(name)? {
            Column::I32(v) => convert(name, v, &range, what),
            Column::I16(v) => convert(name, v, &range, what),
            _ => convert(name, &self.ints(name)?, &range, what),
        }
    }

    /// Any integer column as i64.
    pub fn ints(&self, name: &str) -> Result<Vec<i64>> {
        let c = self.column(name)?;
        Ok(match c {
            Column::Bool(v) => v.iter().map(|&b| b as i64).collect(),
            Column::U8(v) => v.iter().map(|&x| x as i64).collect(),
            Column::U16(v) => v.iter().map(|&x| x as i64).collect(),
            Column::U32(v) => v.iter().map(|&x| x as i64).collect(),
            Column::U64(v) => v
                .iter()
                .map(|&x| {
                    i64::try_from(x).map_err(|_| anyhow!("column `{name}`: {x} is too large"))
                })
                .collect::<Result<_>>()?,
            Column::I16(v) => v.iter().map(|&x| x as i64).collect(),
            Column::I32(v) => v.iter().map(|&x| x as i64).collect(),
            Column::I64(v) => v.clone(),
            Column::OptU8(v) => v
                .iter()
                .enumerate()
                .map(|(row, x)| {
                    x.map(|x| x as i64)
                        .ok_or_else(|| anyhow!("column `{name}` row {row} is null"))
                })
                .collect::<Result<_>>()?,
            other => bail!(
                "column `{name}` must hold integers, found {}",
                type_name(other)
            ),
        })
    }

    /// Any numeric column as f64 (NaN allowed: artifacts use it for undefined statistics).
    pub fn f64s(&self, name: &str) -> Result<Vec<f64>> {
        let c = self.column(name)?;
        Ok(match c {
            Column::F64(v) => v.clone(),
            Column::OptF64(v) => v
                .iter()
                .enumerate()
                .map(|(row, x)| x.ok_or_else(|| anyhow!("column `{name}` row {row} is null")))
                .collect::<Result<_>>()?,
            Column::Str(_) | Column::Labels { .. } => {
                bail!("column `{name}` must hold numbers, found strings")
            }
            _ => self.ints(name)?.into_iter().map(|x| x as f64).collect(),
        })
    }

    /// Like [`Table::f64s`], but NaN and infinity are errors (for user input, where they are never
    /// meaningful).
    pub fn finite_f64s(&self, name: &str) -> Result<Vec<f64>> {
        let v = self.f64s(name)?;
        check_finite(name, &v)?;
        Ok(v)
    }

    pub fn strs(&self, name: &str) -> Result<&[String]> {
        match self.column(name)? {
            Column::Str(v) => Ok(v),
            other => bail!(
                "column `{name}` must hold strings, found {}",
                type_name(other)
            ),
        }
    }
}

fn check_finite(name: &str, v: &[f64]) -> Result<()> {
    // Vectorised folds over chunks in parallel; the row is looked up only when there is a bad
    // value.
    if !v
        .par_chunks(1 << 16)
        .all(|c| c.iter().fold(true, |ok, x| ok & x.is_finite()))
    {
        let row = v.iter().position(|x| !x.is_finite()).unwrap_or(0);
        bail!(
            "column `{name}` row {row}: {} is not a finite number",
            v[row]
        );
    }
    Ok(())
}

fn type_name(c: &Column) -> &'static str {
    match c {
        Column::Bool(_) => "booleans",
        Column::U8(_) | Column::OptU8(_) | Column::U16(_) | Column::U32(_) | Column::U64(_) => {
            "unsigned integers"
        }
        Column::I16(_) | Column::I32(_) | Column::I64(_) => "integers",
        Column::F64(_) | Column::OptF64(_) => "floats",
        Column::Str(_) | Column::Labels { .. } => "strings",
    }
}

/// Writes `table` to `path` (zstd, one file, key–value metadata attached). Deterministic: the same
/// table and metadata give the same bytes.
pub fn write_parquet(path: &Path, table: &Table, metadata: &[(String, String)]) -> Result<()> {
    let n = table.n_rows();
    for (name, col) in &table.columns {
        if col.len() != n {
            bail!(
                "internal: column `{name}` has {} rows, expected {n}",
                col.len()
            );
        }
    }
    // One row group at a time: the Arrow copy is of one group's rows, not of the whole table.
    // Groups of the writer's own size give the very bytes one batch of all rows would.
    let batch = |r: std::ops::Range<usize>| -> Result<RecordBatch> {
        let mut fields = Vec::new();
        let mut arrays = Vec::new();
        for (name, col) in &table.columns {
            let (dt, nullable, arr) = col.to_arrow_range(r.clone());
            fields.push(Field::new(name, dt, nullable));
            arrays.push(arr);
        }
        Ok(RecordBatch::try_new(Arc::new(Schema::new(fields)), arrays)?)
    };
    let first = batch(0..n.min(ROW_GROUP_ROWS))?;
    let schema = first.schema();
    // Metadata goes into the Parquet key–value list (a Vec: deterministic order). The embedded
    // `ARROW:schema` is skipped: it would carry its own, HashMap-ordered copy of the metadata
    // (different bytes on every run), and pyarrow then shows the key–value list as the schema
    // metadata. The Parquet logical types already give readers the exact Arrow types.
    let kv = metadata
        .iter()
        .map(|(k, v)| KeyValue::new(k.clone(), v.clone()))
        .collect();
    let props = WriterProperties::builder()
        .set_compression(Compression::ZSTD(ZstdLevel::try_new(3)?))
        .set_key_value_metadata(Some(kv))
        .build();
    let options = ArrowWriterOptions::new()
        .with_properties(props)
        .with_skip_arrow_metadata(true);
    let file = File::create(path).with_context(|| format!("cannot create {}", path.display()))?;
    let mut w = ArrowWriter::try_new_with_options(file, schema, options)?;
    w.write(&first)?;
    let mut start = ROW_GROUP_ROWS;
    while start < n {
        let end = (start + ROW_GROUP_ROWS).min(n);
        w.write(&batch(start..end)?)?;
        start = end;
    }
    w.close()?;
    Ok(())
}

/// Rows per Parquet row group: the writer's default, so writing a table one group at a time gives
/// the bytes a single batch would.
const ROW_GROUP_ROWS: usize = parquet::file::properties::DEFAULT_MAX_ROW_GROUP_ROW_COUNT;

/// Reads a whole Parquet file into a [`Table`], plus its key–value metadata. The columns are
/// decoded in parallel (one reader per column on the current rayon pool); the result does not
/// depend on the thread count.
pub fn read_parquet(path: &Path) -> Result<(Table, Vec<(String, String)>)> {
    read_inner(path).with_context(|| format!("cannot read Parquet file {}", path.display()))
}

/// Rows per decoded batch: large enough that per-batch overhead vanishes, small enough that a
/// batch stays in cache while it is copied into the column.
const READ_BATCH_ROWS: usize = 1 << 16;

/// Reads only the columns `names` (in that order) of a Parquet file: what a stage needs of a large
/// artifact, without decoding the rest.
pub fn read_parquet_columns(path: &Path, names: &[&str]) -> Result<Table> {
    read_selected(path, Some(names))
        .map(|(t, _)| t)
        .with_context(|| format!("cannot read Parquet file {}", path.display()))
}

fn read_inner(path: &Path) -> Result<(Table, Vec<(String, String)>)> {
    read_selected(path, None)
}

fn read_selected(path: &Path, names: Option<&[&str]>) -> Result<(Table, Vec<(String, String)>)> {
    let file = File::open(path)?;
    let meta = ArrowReaderMetadata::load(&file, ArrowReaderOptions::default())?;
    let file_meta = meta.metadata().file_metadata();
    let metadata = file_meta
        .key_value_metadata()
        .map(|kv| {
            kv.iter()
                .map(|k| (k.key.clone(), k.value.clone().unwrap_or_default()))
                .collect()
        })
        .unwrap_or_default();
    let n_rows = usize::try_from(file_meta.num_rows()).unwrap_or(0);
    let schema = meta.schema().clone();
    let indices: Vec<usize> = match names {
        None => (0..schema.fields().len()).collect(),
        Some(names) => names
            .iter()
            .map(|n| {
                schema.index_of(n).map_err(|_| {
                    anyhow!(
                        "no column `{n}` (the file has {})",
                        schema
                            .fields()
                            .iter()
                            .map(|f| f.name().as_str())
                            .collect::<Vec<_>>()
                            .join(", ")
                    )
                })
            })
            .collect::<Result<_>>()?,
    };
    let columns = indices
        .into_par_iter()
        .map(|i| {
            let field = schema.field(i);
            let mut col = empty_column(field)?;
            col.reserve(n_rows);
            // Own handle per column: readers seek independently.
            let reader =
                ParquetRecordBatchReaderBuilder::new_with_metadata(File::open(path)?, meta.clone())
                    .with_projection(ProjectionMask::roots(meta.parquet_schema(), [i]))
                    .with_batch_size(READ_BATCH_ROWS)
                    .build()?;
            for batch in reader {
                append(&mut col, batch?.column(0).as_ref())
                    .with_context(|| format!("column `{}`", field.name()))?;
            }
            Ok((field.name().clone(), col))
        })
        .collect::<Result<Vec<_>>>()?;
    Ok((Table { columns }, metadata))
}

fn empty_column(f: &Field) -> Result<Column> {
    let nullable = f.is_nullable();
    Ok(match f.data_type() {
        DataType::Boolean => Column::Bool(vec![]),
        DataType::UInt8 if nullable => Column::OptU8(vec![]),
        DataType::UInt8 => Column::U8(vec![]),
        DataType::UInt16 => Column::U16(vec![]),
        DataType::UInt32 => Column::U32(vec![]),
        DataType::UInt64 => Column::U64(vec![]),
        DataType::Int8 | DataType::Int16 => Column::I16(vec![]),
        DataType::Int32 => Column::I32(vec![]),
        DataType::Int64 => Column::I64(vec![]),
        DataType::Float64 | DataType::Float32 if nullable => Column::OptF64(vec![]),
        DataType::Float64 | DataType::Float32 => Column::F64(vec![]),
        DataType::Utf8 | DataType::LargeUtf8 => Column::Str(vec![]),
        other => bail!("column `{}` has unsupported type {other}", f.name()),
    })
}

fn downcast<T: 'static>(arr: &dyn Array) -> Result<&T> {
    arr.as_any()
        .downcast_ref::<T>()
        .ok_or_else(|| anyhow!("unexpected array type {}", arr.data_type()))
}

/// Fails on the first null of a column that allows none (row numbers count from the file's start).
fn no_nulls(arr: &dyn Array, rows_before: usize) -> Result<()> {
    if arr.null_count() > 0 {
        let i = (0..arr.len()).find(|&i| arr.is_null(i)).unwrap_or(0);
        bail!(
            "row {} is null, which this column does not allow",
            rows_before + i
        );
    }
    Ok(())
}

/// Appends a primitive array's values, converted by `conv`.
fn extend_primitive<P: ArrowPrimitiveType, T>(
    out: &mut Vec<T>,
    arr: &dyn Array,
    conv: impl Fn(P::Native) -> T,
) -> Result<()> {
    no_nulls(arr, out.len())?;
    let a = downcast::<PrimitiveArray<P>>(arr)?;
    out.extend(a.values().iter().map(|&x| conv(x)));
    Ok(())
}

fn extend_optional<P: ArrowPrimitiveType, T>(
    out: &mut Vec<Option<T>>,
    arr: &dyn Array,
    conv: impl Fn(P::Native) -> T,
) -> Result<()> {
    let a = downcast::<PrimitiveArray<P>>(arr)?;
    out.extend(a.iter().map(|x| x.map(&conv)));
    Ok(())
}

fn append(col: &mut Column, arr: &dyn Array) -> Result<()> {
    use arrow_array::types::*;
    match col {
        Column::Labels { .. } => bail!("internal: a labels column is never read back"),
        Column::Bool(v) => {
            no_nulls(arr, v.len())?;
            v.extend(downcast::<BooleanArray>(arr)?.values().iter());
        }
        Column::U8(v) => extend_primitive::<UInt8Type, _>(v, arr, |x| x)?,
        Column::OptU8(v) => extend_optional::<UInt8Type, _>(v, arr, |x| x)?,
        Column::U16(v) => extend_primitive::<UInt16Type, _>(v, arr, |x| x)?,
        Column::U32(v) => extend_primitive::<UInt32Type, _>(v, arr, |x| x)?,
        Column::U64(v) => extend_primitive::<UInt64Type, _>(v, arr, |x| x)?,
        Column::I16(v) => match arr.data_type() {
            DataType::Int8 => extend_primitive::<Int8Type, _>(v, arr, |x| x as i16)?,
            _ => extend_primitive::<Int16Type, _>(v, arr, |x| x)?,
        },
        Column::I32(v) => extend_primitive::<Int32Type, _>(v, arr, |x| x)?,
        Column::I64(v) => extend_primitive::<Int64Type, _>(v, arr, |x| x)?,
        Column::F64(v) => match arr.data_type() {
            DataType::Float32 => extend_primitive::<Float32Type, _>(v, arr, |x| x as f64)?,
            _ => extend_primitive::<Float64Type, _>(v, arr, |x| x)?,
        },
        Column::OptF64(v) => match arr.data_type() {
            DataType::Float32 => extend_optional::<Float32Type, _>(v, arr, |x| x as f64)?,
            _ => extend_optional::<Float64Type, _>(v, arr, |x| x)?,
        },
        Column::Str(v) => {
            no_nulls(arr, v.len())?;
            match arr.data_type() {
                DataType::LargeUtf8 => v.extend(
                    downcast::<LargeStringArray>(arr)?
                        .iter()
                        .map(|x| x.unwrap_or_default().to_string()),
                ),
                _ => v.extend(
                    downcast::<StringArray>(arr)?
                        .iter()
                        .map(|x| x.unwrap_or_default().to_string()),
                ),
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trips_every_column_type_and_metadata() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("t.parquet");
        let t = Table::new()
            .with("b", Column::Bool(vec![true, false]))
            .with("d", Column::OptU8(vec![Some(3), None]))
            .with("id", Column::U32(vec![7, 9]))
            .with("w", Column::I16(vec![-48, 12]))
            .with("x", Column::F64(vec![0.1, -2.5]))
            .with("s", Column::Str(vec!["EE".into(), "II".into()]));
        let meta = vec![("aniso.stage".to_string(), "test".to_string())];
        write_parquet(&p, &t, &meta).unwrap();
        let (back, m) = read_parquet(&p).unwrap();
        assert_eq!(back, t);
        assert!(m.contains(&meta[0]));
        let bytes1 = std::fs::read(&p).unwrap();
        write_parquet(&p, &t, &meta).unwrap();
        assert_eq!(
            bytes1,
            std::fs::read(&p).unwrap(),
            "same table must give the same bytes"
        );
    }

    /// Writes one nullable UInt32 column as pyarrow would (nullable by default).
    fn write_nullable_u32(path: &Path, values: Vec<Option<u32>>) {
        let schema = Arc::new(Schema::new(vec![Field::new("id", DataType::UInt32, true)]));
        let batch = RecordBatch::try_new(schema.clone(), vec![Arc::new(UInt32Array::from(values))])
            .unwrap();
        let mut w = ArrowWriter::try_new(File::create(path).unwrap(), schema, None).unwrap();
        w.write(&batch).unwrap();
        w.close().unwrap();
    }

    #[test]
    fn reads_many_batches_and_names_the_first_null_row() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("big.parquet");
        let n = 3 * READ_BATCH_ROWS + 17;
        let t = Table::new()
            .with("id", Column::U32((0..n as u32).collect()))
            .with(
                "x",
                Column::OptF64((0..n).map(|i| (i % 7 != 0).then_some(i as f64)).collect()),
            )
            .with(
                "w",
                Column::I16((0..n).map(|i| (i % 500) as i16 - 250).collect()),
            );
        write_parquet(&p, &t, &[]).unwrap();
        let (back, _) = read_parquet(&p).unwrap();
        assert_eq!(back, t);
        assert!(matches!(back.u32s_ref("id").unwrap(), Cow::Borrowed(_)));
        let e = back
            .i16s_in("w", -200..=255, "the range")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("`w` row 0: -250 is outside the range -200..=255"),
            "{e}"
        );

        let mut ids: Vec<Option<u32>> = (0..n as u32).map(Some).collect();
        write_nullable_u32(&p, ids.clone());
        assert_eq!(read_parquet(&p).unwrap().0.u32s("id").unwrap().len(), n);
        ids[2 * READ_BATCH_ROWS + 5] = None;
        write_nullable_u32(&p, ids);
        let e = format!("{:#}", read_parquet(&p).unwrap_err());
        assert!(
            e.contains(&format!("row {} is null", 2 * READ_BATCH_ROWS + 5)) && e.contains("`id`"),
            "{e}"
        );
    }

    #[test]
    fn conversions_name_the_column() {
        let t = Table::new().with("n", Column::I64(vec![1, -1]));
        let e = t.u32s("n").unwrap_err().to_string();
        assert!(e.contains("`n`") && e.contains("row 1"), "{e}");
        assert!(t
            .u32s("missing")
            .unwrap_err()
            .to_string()
            .contains("missing column `missing`"));
    }
}
