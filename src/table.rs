//! Flat typed tables and their Parquet form.
//!
//! Every artifact of the pipeline is a long ("tidy") table of a few numeric or string columns, so a
//! small column enum is all we need on top of arrow-rs. Columns are written non-nullable unless
//! they are `Opt*`, so pyarrow/pandas/polars/DuckDB see exactly the documented types. Reading
//! accepts any integer or float width for user files ([`Table::u32s`], [`Table::f64s`]) and says
//! which file and column is wrong when a value does not fit.

use std::fs::File;
use std::path::Path;
use std::sync::Arc;

use anyhow::{anyhow, bail, Context, Result};
use arrow_array::{
    Array, ArrayRef, BooleanArray, Float32Array, Float64Array, Int16Array, Int32Array, Int64Array,
    Int8Array, LargeStringArray, RecordBatch, StringArray, UInt16Array, UInt32Array, UInt64Array,
    UInt8Array,
};
use arrow_schema::{DataType, Field, Schema};
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
use parquet::arrow::arrow_writer::ArrowWriterOptions;
use parquet::arrow::ArrowWriter;
use parquet::basic::{Compression, ZstdLevel};
use parquet::file::metadata::KeyValue;
use parquet::file::properties::WriterProperties;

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
        }
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    fn to_arrow(&self) -> (DataType, bool, ArrayRef) {
        match self {
            Column::Bool(v) => (
                DataType::Boolean,
                false,
                Arc::new(BooleanArray::from(v.clone())),
            ),
            Column::U8(v) => (
                DataType::UInt8,
                false,
                Arc::new(UInt8Array::from(v.clone())),
            ),
            Column::OptU8(v) => (DataType::UInt8, true, Arc::new(UInt8Array::from(v.clone()))),
            Column::U16(v) => (
                DataType::UInt16,
                false,
                Arc::new(UInt16Array::from(v.clone())),
            ),
            Column::U32(v) => (
                DataType::UInt32,
                false,
                Arc::new(UInt32Array::from(v.clone())),
            ),
            Column::U64(v) => (
                DataType::UInt64,
                false,
                Arc::new(UInt64Array::from(v.clone())),
            ),
            Column::I16(v) => (
                DataType::Int16,
                false,
                Arc::new(Int16Array::from(v.clone())),
            ),
            Column::I32(v) => (
                DataType::Int32,
                false,
                Arc::new(Int32Array::from(v.clone())),
            ),
            Column::I64(v) => (
                DataType::Int64,
                false,
                Arc::new(Int64Array::from(v.clone())),
            ),
            Column::F64(v) => (
                DataType::Float64,
                false,
                Arc::new(Float64Array::from(v.clone())),
            ),
            Column::OptF64(v) => (
                DataType::Float64,
                true,
                Arc::new(Float64Array::from(v.clone())),
            ),
            Column::Str(v) => (
                DataType::Utf8,
                false,
                Arc::new(StringArray::from(v.clone())),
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
            Column::Str(_) => bail!("column `{name}` must hold numbers, found strings"),
            _ => self.ints(name)?.into_iter().map(|x| x as f64).collect(),
        })
    }

    /// Like [`Table::f64s`], but NaN and infinity are errors (for user input, where they are never
    /// meaningful).
    pub fn finite_f64s(&self, name: &str) -> Result<Vec<f64>> {
        let v = self.f64s(name)?;
        if let Some(row) = v.iter().position(|x| !x.is_finite()) {
            bail!(
                "column `{name}` row {row}: {} is not a finite number",
                v[row]
            );
        }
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

fn type_name(c: &Column) -> &'static str {
    match c {
        Column::Bool(_) => "booleans",
        Column::U8(_) | Column::OptU8(_) | Column::U16(_) | Column::U32(_) | Column::U64(_) => {
            "unsigned integers"
        }
        Column::I16(_) | Column::I32(_) | Column::I64(_) => "integers",
        Column::F64(_) | Column::OptF64(_) => "floats",
        Column::Str(_) => "strings",
    }
}

/// Writes `table` to `path` (zstd, one file, key–value metadata attached). Deterministic: the same
/// table and metadata give the same bytes.
pub fn write_parquet(path: &Path, table: &Table, metadata: &[(String, String)]) -> Result<()> {
    let n = table.n_rows();
    let mut fields = Vec::new();
    let mut arrays = Vec::new();
    for (name, col) in &table.columns {
        if col.len() != n {
            bail!(
                "internal: column `{name}` has {} rows, expected {n}",
                col.len()
            );
        }
        let (dt, nullable, arr) = col.to_arrow();
        fields.push(Field::new(name, dt, nullable));
        arrays.push(arr);
    }
    let schema = Arc::new(Schema::new(fields));
    let batch = RecordBatch::try_new(schema.clone(), arrays)?;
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
    w.write(&batch)?;
    w.close()?;
    Ok(())
}

/// Reads a whole Parquet file into a [`Table`], plus its key–value metadata.
pub fn read_parquet(path: &Path) -> Result<(Table, Vec<(String, String)>)> {
    read_inner(path).with_context(|| format!("cannot read Parquet file {}", path.display()))
}

fn read_inner(path: &Path) -> Result<(Table, Vec<(String, String)>)> {
    let file = File::open(path)?;
    let builder = ParquetRecordBatchReaderBuilder::try_new(file)?;
    let metadata = builder
        .metadata()
        .file_metadata()
        .key_value_metadata()
        .map(|kv| {
            kv.iter()
                .map(|k| (k.key.clone(), k.value.clone().unwrap_or_default()))
                .collect()
        })
        .unwrap_or_default();
    let schema = builder.schema().clone();
    let mut columns: Vec<(String, Column)> = schema
        .fields()
        .iter()
        .map(|f| Ok((f.name().clone(), empty_column(f)?)))
        .collect::<Result<_>>()?;
    for batch in builder.build()? {
        let batch = batch?;
        for (i, (name, col)) in columns.iter_mut().enumerate() {
            append(col, batch.column(i).as_ref()).with_context(|| format!("column `{name}`"))?;
        }
    }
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

macro_rules! push_values {
    ($arr:expr, $ty:ty, $out:expr, $conv:expr) => {{
        let a = $arr
            .as_any()
            .downcast_ref::<$ty>()
            .ok_or_else(|| anyhow!("unexpected array type"))?;
        for i in 0..a.len() {
            if a.is_null(i) {
                bail!(
                    "row {} is null, which this column does not allow",
                    $out.len()
                );
            }
            $out.push($conv(a.value(i)));
        }
    }};
}

fn append(col: &mut Column, arr: &dyn Array) -> Result<()> {
    match col {
        Column::Bool(v) => push_values!(arr, BooleanArray, v, |x| x),
        Column::U8(v) => push_values!(arr, UInt8Array, v, |x| x),
        Column::OptU8(v) => {
            let a = arr
                .as_any()
                .downcast_ref::<UInt8Array>()
                .ok_or_else(|| anyhow!("unexpected array type"))?;
            v.extend((0..a.len()).map(|i| (!a.is_null(i)).then(|| a.value(i))));
        }
        Column::U16(v) => push_values!(arr, UInt16Array, v, |x| x),
        Column::U32(v) => push_values!(arr, UInt32Array, v, |x| x),
        Column::U64(v) => push_values!(arr, UInt64Array, v, |x| x),
        Column::I16(v) => match arr.data_type() {
            DataType::Int8 => push_values!(arr, Int8Array, v, |x: i8| x as i16),
            _ => push_values!(arr, Int16Array, v, |x| x),
        },
        Column::I32(v) => push_values!(arr, Int32Array, v, |x| x),
        Column::I64(v) => push_values!(arr, Int64Array, v, |x| x),
        Column::F64(v) => match arr.data_type() {
            DataType::Float32 => push_values!(arr, Float32Array, v, |x: f32| x as f64),
            _ => push_values!(arr, Float64Array, v, |x| x),
        },
        Column::OptF64(v) => match arr.data_type() {
            DataType::Float32 => {
                let a = arr
                    .as_any()
                    .downcast_ref::<Float32Array>()
                    .ok_or_else(|| anyhow!("unexpected array type"))?;
                v.extend((0..a.len()).map(|i| (!a.is_null(i)).then(|| a.value(i) as f64)));
            }
            _ => {
                let a = arr
                    .as_any()
                    .downcast_ref::<Float64Array>()
                    .ok_or_else(|| anyhow!("unexpected array type"))?;
                v.extend((0..a.len()).map(|i| (!a.is_null(i)).then(|| a.value(i))));
            }
        },
        Column::Str(v) => match arr.data_type() {
            DataType::LargeUtf8 => push_values!(arr, LargeStringArray, v, |x: &str| x.to_string()),
            _ => push_values!(arr, StringArray, v, |x: &str| x.to_string()),
        },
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
