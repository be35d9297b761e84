//! A sweep's table as Parquet: the CSV a sweep writes (and resumes from),
//! column by column under the same names, for the data tools that read
//! Parquet (pandas, polars, DuckDB, Spark). `index` is INT64; each grid
//! axis and metric is a DOUBLE (null for a failed point's metrics);
//! `status` and `reason` are UTF-8 strings (reason null for an ok point).

use std::sync::Arc;

use parquet::basic::{LogicalType, Repetition, Type as Physical};
use parquet::data_type::{ByteArray, ByteArrayType, DoubleType, Int64Type};
use parquet::file::properties::WriterProperties;
use parquet::file::writer::SerializedFileWriter;
use parquet::schema::types::Type;

use crate::sweep::{Sweep, SweepError};

/// One column of the table: its values, `None` for a null.
enum Column {
    Int(Vec<i64>),
    Double(Vec<Option<f64>>),
    Text(Vec<Option<String>>),
}

/// Writes the rows of `csv` (a sweep's file, header first) to `path` as
/// Parquet, in one row group.
pub fn write(sweep: &Sweep, csv: &str, path: &std::path::Path) -> Result<(), SweepError> {
    let fail = |e: String| SweepError::Resume(format!("{}: {e}", path.display()));
    let (axes, metrics) = (sweep.axes.len(), sweep.metrics.len());
    let mut index = Vec::new();
    let mut numbers: Vec<Vec<Option<f64>>> = vec![Vec::new(); axes + metrics];
    let (mut status, mut reason) = (Vec::new(), Vec::new());
    for line in csv.lines().skip(1) {
        // The fixed fields hold no comma; the reason, last, may.
        let fields: Vec<&str> = line.splitn(axes + metrics + 3, ',').collect();
        if fields.len() != axes + metrics + 3 {
            return Err(fail(format!("a row of {} fields: {line:?}", fields.len())));
        }
        let number = |s: &str| -> Result<Option<f64>, SweepError> {
            if s.is_empty() {
                return Ok(None);
            }
            s.parse::<f64>()
                .map(Some)
                .map_err(|_| fail(format!("{s:?} is not a number in {line:?}")))
        };
        index.push(
            fields[0]
                .parse::<i64>()
                .map_err(|_| fail(format!("no index in {line:?}")))?,
        );
        for (k, f) in fields[1..=axes].iter().enumerate() {
            numbers[k].push(number(f)?);
        }
        status.push(Some(fields[axes + 1].to_string()));
        for (k, f) in fields[axes + 2..axes + 2 + metrics].iter().enumerate() {
            numbers[axes + k].push(number(f)?);
        }
        let why = fields[axes + metrics + 2];
        reason.push((!why.is_empty()).then(|| why.trim_matches('"').replace("\"\"", "\"")));
    }
    let mut columns: Vec<(String, Column)> = vec![("index".into(), Column::Int(index))];
    let mut numbers = numbers.into_iter();
    for a in &sweep.axes {
        columns.push((
            a.key.clone(),
            Column::Double(numbers.next().unwrap_or_default()),
        ));
    }
    columns.push(("status".into(), Column::Text(status)));
    for m in &sweep.metrics {
        columns.push((
            m.clone(),
            Column::Double(numbers.next().unwrap_or_default()),
        ));
    }
    columns.push(("reason".into(), Column::Text(reason)));
    write_columns(&columns, path).map_err(|e| fail(e.to_string()))
}

fn write_columns(
    columns: &[(String, Column)],
    path: &std::path::Path,
) -> parquet::errors::Result<()> {
    let fields = columns
        .iter()
        .map(|(name, c)| {
            let t = match c {
                Column::Int(_) => Type::primitive_type_builder(name, Physical::INT64)
                    .with_repetition(Repetition::REQUIRED),
                Column::Double(_) => Type::primitive_type_builder(name, Physical::DOUBLE)
                    .with_repetition(Repetition::OPTIONAL),
                Column::Text(_) => Type::primitive_type_builder(name, Physical::BYTE_ARRAY)
                    .with_repetition(Repetition::OPTIONAL)
                    .with_logical_type(Some(LogicalType::String)),
            };
            t.build().map(Arc::new)
        })
        .collect::<parquet::errors::Result<Vec<_>>>()?;
    let schema = Arc::new(
        Type::group_type_builder("sweep")
            .with_fields(fields)
            .build()?,
    );
    let file = std::fs::File::create(path)?;
    let mut writer =
        SerializedFileWriter::new(file, schema, Arc::new(WriterProperties::builder().build()))?;
    let mut group = writer.next_row_group()?;
    for (_, c) in columns {
        let Some(mut col) = group.next_column()? else {
            break;
        };
        match c {
            Column::Int(v) => {
                col.typed::<Int64Type>().write_batch(v, None, None)?;
            }
            Column::Double(v) => {
                let (values, levels) = present(v, |x| *x);
                col.typed::<DoubleType>()
                    .write_batch(&values, Some(&levels), None)?;
            }
            Column::Text(v) => {
                let (values, levels) = present(v, |s| ByteArray::from(s.as_str()));
                col.typed::<ByteArrayType>()
                    .write_batch(&values, Some(&levels), None)?;
            }
        }
        col.close()?;
    }
    group.close()?;
    writer.close()?;
    Ok(())
}

/// The non-null values and the definition level of every row (1: present).
fn present<T, U>(v: &[Option<T>], f: impl Fn(&T) -> U) -> (Vec<U>, Vec<i16>) {
    let values = v.iter().flatten().map(f).collect();
    let levels = v.iter().map(|x| i16::from(x.is_some())).collect();
    (values, levels)
}
