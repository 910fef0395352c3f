//! A table of typed columns: a sweep's rows (skinbot-sweep) and what its figures draw
//! (skinbot-plot), written as Parquet (the `parquet` crate's own column writer, no arrow)
//! and CSV, and read back from Parquet (`sweep-merge`); an f64 that is not finite is NULL in
//! Parquet and an empty cell in CSV, and reads back as NaN. Depends on skinbot-files alone
//! of skinbot's crates, whose errors it returns (bad input, or I/O); it writes nothing to
//! stdout or stderr.

#![deny(missing_docs)]

use std::sync::Arc;

use parquet::basic::{Compression, LogicalType, Repetition, Type as Physical};
use parquet::data_type::{BoolType, ByteArray, ByteArrayType, DoubleType, Int64Type};
use parquet::file::metadata::KeyValue;
use parquet::file::properties::WriterProperties;
use parquet::file::reader::{FileReader, SerializedFileReader};
use parquet::file::writer::SerializedFileWriter;
use parquet::record::Field;
use parquet::schema::types::Type;

use skinbot_files::Error;

/// A Parquet writer's error: skinbot's own table failed to encode (a bug, not bad input).
fn encode(e: parquet::errors::ParquetError) -> Error {
    Error::Io(format!("cannot encode the Parquet table: {e}"))
}

/// One column's values.
#[derive(Clone, Debug, PartialEq)]
pub enum Column {
    /// f64 (`DOUBLE`, optional: a value that is not finite is NULL).
    F64(Vec<f64>),
    /// i64 (`INT64`).
    I64(Vec<i64>),
    /// bool (`BOOLEAN`).
    Bool(Vec<bool>),
    /// text (`BYTE_ARRAY`, UTF-8 `STRING`).
    Str(Vec<String>),
}

impl Column {
    fn len(&self) -> usize {
        match self {
            Column::F64(v) => v.len(),
            Column::I64(v) => v.len(),
            Column::Bool(v) => v.len(),
            Column::Str(v) => v.len(),
        }
    }

    fn empty_like(&self) -> Self {
        match self {
            Column::F64(_) => Column::F64(Vec::new()),
            Column::I64(_) => Column::I64(Vec::new()),
            Column::Bool(_) => Column::Bool(Vec::new()),
            Column::Str(_) => Column::Str(Vec::new()),
        }
    }

    /// Appends row `i` of `other` (of the same type).
    fn push_from(&mut self, other: &Column, i: usize) {
        match (self, other) {
            (Column::F64(a), Column::F64(b)) => a.extend(b.get(i)),
            (Column::I64(a), Column::I64(b)) => a.extend(b.get(i)),
            (Column::Bool(a), Column::Bool(b)) => a.extend(b.get(i)),
            (Column::Str(a), Column::Str(b)) => a.extend(b.get(i).cloned()),
            _ => {}
        }
    }

    fn cell(&self, i: usize) -> String {
        match self {
            Column::F64(v) => v.get(i).map_or(String::new(), |x| {
                if x.is_finite() {
                    format!("{x:?}")
                } else {
                    String::new()
                }
            }),
            Column::I64(v) => v.get(i).map_or(String::new(), |x| x.to_string()),
            Column::Bool(v) => v.get(i).map_or(String::new(), |x| x.to_string()),
            Column::Str(v) => v.get(i).map_or(String::new(), |s| csv_text(s)),
        }
    }
}

fn csv_text(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// A table: named, typed columns of equal length.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Table {
    /// Column names.
    pub names: Vec<String>,
    /// Columns.
    pub columns: Vec<Column>,
}

impl Table {
    /// Rows.
    pub fn rows(&self) -> usize {
        self.columns.first().map_or(0, Column::len)
    }

    /// Appends the column `name`.
    pub fn push(&mut self, name: &str, c: Column) {
        self.names.push(name.to_string());
        self.columns.push(c);
    }

    /// The column named `name`.
    pub fn column(&self, name: &str) -> Option<&Column> {
        self.names
            .iter()
            .position(|n| n == name)
            .and_then(|i| self.columns.get(i))
    }

    /// The f64 column `name`.
    pub fn f64s(&self, name: &str) -> &[f64] {
        match self.column(name) {
            Some(Column::F64(v)) => v,
            _ => &[],
        }
    }

    /// The tables' rows one after the other (same columns), sorted by `case` then by row
    /// order within a case.
    pub fn concat_sorted(parts: &[Table]) -> Result<Table, Error> {
        let first = parts
            .first()
            .ok_or_else(|| Error::Input("no parts".into()))?;
        for p in parts {
            if p.names != first.names
                || p.columns
                    .iter()
                    .zip(&first.columns)
                    .any(|(a, b)| std::mem::discriminant(a) != std::mem::discriminant(b))
            {
                return Err(Error::Input(
                    "the parts have different columns (not the same sweep)".into(),
                ));
            }
        }
        let ci = first
            .names
            .iter()
            .position(|n| n == "case")
            .ok_or_else(|| Error::Input("no case column".into()))?;
        let mut order: Vec<(i64, usize, usize)> = Vec::new();
        for (pi, p) in parts.iter().enumerate() {
            if let Some(Column::I64(cases)) = p.columns.get(ci) {
                order.extend(cases.iter().enumerate().map(|(r, c)| (*c, pi, r)));
            }
        }
        order.sort();
        let mut out = Table {
            names: first.names.clone(),
            columns: first.columns.iter().map(Column::empty_like).collect(),
        };
        for (_, pi, r) in order {
            for (c, col) in out.columns.iter_mut().enumerate() {
                if let Some(src) = parts.get(pi).and_then(|p| p.columns.get(c)) {
                    col.push_from(src, r);
                }
            }
        }
        Ok(out)
    }

    /// The table as CSV (a header line, then one line per row).
    pub fn to_csv(&self) -> String {
        let mut out = self
            .names
            .iter()
            .map(|n| csv_text(n))
            .collect::<Vec<_>>()
            .join(",");
        out.push('\n');
        for r in 0..self.rows() {
            let cells: Vec<String> = self.columns.iter().map(|c| c.cell(r)).collect();
            out.push_str(&cells.join(","));
            out.push('\n');
        }
        out
    }

    /// The table as a Parquet file (one row group, Snappy), with `metadata` as the file's
    /// key-value metadata.
    pub fn to_parquet(&self, metadata: &[(&str, String)]) -> Result<Vec<u8>, Error> {
        let mut fields = Vec::new();
        for (name, col) in self.names.iter().zip(&self.columns) {
            let (physical, logical, repetition) = match col {
                // a value that is not finite (a case that did not run) is NULL
                Column::F64(_) => (Physical::DOUBLE, None, Repetition::OPTIONAL),
                Column::I64(_) => (Physical::INT64, None, Repetition::REQUIRED),
                Column::Bool(_) => (Physical::BOOLEAN, None, Repetition::REQUIRED),
                Column::Str(_) => (
                    Physical::BYTE_ARRAY,
                    Some(LogicalType::String),
                    Repetition::REQUIRED,
                ),
            };
            let t = Type::primitive_type_builder(name, physical)
                .with_repetition(repetition)
                .with_logical_type(logical)
                .build()
                .map_err(encode)?;
            fields.push(Arc::new(t));
        }
        let schema = Type::group_type_builder("sweep")
            .with_fields(fields)
            .build()
            .map_err(encode)?;
        let props = WriterProperties::builder()
            .set_compression(Compression::SNAPPY)
            .set_created_by(format!("skinbot {}", env!("CARGO_PKG_VERSION")))
            .set_key_value_metadata(Some(
                metadata
                    .iter()
                    .map(|(k, v)| KeyValue::new(k.to_string(), v.clone()))
                    .collect(),
            ))
            .build();
        let mut buf = Vec::new();
        let mut w = SerializedFileWriter::new(&mut buf, Arc::new(schema), Arc::new(props))
            .map_err(encode)?;
        let mut rg = w.next_row_group().map_err(encode)?;
        for col in &self.columns {
            let mut cw = rg
                .next_column()
                .map_err(encode)?
                .ok_or_else(|| Error::Io("the Parquet writer ran out of columns".into()))?;
            match col {
                Column::F64(v) => {
                    let present: Vec<f64> = v.iter().copied().filter(|x| x.is_finite()).collect();
                    let levels: Vec<i16> = v.iter().map(|x| i16::from(x.is_finite())).collect();
                    cw.typed::<DoubleType>()
                        .write_batch(&present, Some(&levels), None)
                        .map_err(encode)?;
                }
                Column::I64(v) => {
                    cw.typed::<Int64Type>()
                        .write_batch(v, None, None)
                        .map_err(encode)?;
                }
                Column::Bool(v) => {
                    cw.typed::<BoolType>()
                        .write_batch(v, None, None)
                        .map_err(encode)?;
                }
                Column::Str(v) => {
                    let b: Vec<ByteArray> = v.iter().map(|s| ByteArray::from(s.as_str())).collect();
                    cw.typed::<ByteArrayType>()
                        .write_batch(&b, None, None)
                        .map_err(encode)?;
                }
            }
            cw.close().map_err(encode)?;
        }
        rg.close().map_err(encode)?;
        w.close().map_err(encode)?;
        Ok(buf)
    }

    /// Reads a Parquet file written by [`Table::to_parquet`]: its table and its key-value
    /// metadata.
    pub fn from_parquet(
        file: std::fs::File,
        shown: &str,
    ) -> Result<(Table, Vec<(String, String)>), Error> {
        let reader = SerializedFileReader::new(file)
            .map_err(|e| Error::Input(format!("{shown}: not a Parquet file: {e}")))?;
        let meta = reader.metadata().file_metadata();
        let kv: Vec<(String, String)> = meta
            .key_value_metadata()
            .map(|l| {
                l.iter()
                    .map(|k| (k.key.clone(), k.value.clone().unwrap_or_default()))
                    .collect()
            })
            .unwrap_or_default();
        let schema = meta.schema_descr();
        let mut table = Table::default();
        for c in schema.columns() {
            table.names.push(c.name().to_string());
            table.columns.push(match c.physical_type() {
                Physical::DOUBLE => Column::F64(Vec::new()),
                Physical::INT64 => Column::I64(Vec::new()),
                Physical::BOOLEAN => Column::Bool(Vec::new()),
                Physical::BYTE_ARRAY => Column::Str(Vec::new()),
                other => {
                    return Err(Error::Input(format!(
                        "{shown}: column {} of type {other}: not a skinbot sweep table",
                        c.name()
                    )))
                }
            });
        }
        let rows = reader
            .get_row_iter(None)
            .map_err(|e| Error::Input(format!("{shown}: the rows cannot be read: {e}")))?;
        for row in rows {
            let row =
                row.map_err(|e| Error::Input(format!("{shown}: a row cannot be read: {e}")))?;
            for (i, (_, field)) in row.get_column_iter().enumerate() {
                let col = table.columns.get_mut(i).ok_or_else(|| {
                    Error::Input(format!("{shown}: a row longer than the schema"))
                })?;
                match (col, field) {
                    (Column::F64(v), Field::Double(x)) => v.push(*x),
                    (Column::F64(v), Field::Null) => v.push(f64::NAN),
                    (Column::I64(v), Field::Long(x)) => v.push(*x),
                    (Column::Bool(v), Field::Bool(x)) => v.push(*x),
                    (Column::Str(v), Field::Str(x)) => v.push(x.clone()),
                    (_, f) => {
                        return Err(Error::Input(format!(
                            "{shown}: column {i}: unexpected value {f}"
                        )))
                    }
                }
            }
        }
        Ok((table, kv))
    }
}

#[cfg(test)]
mod tests;
