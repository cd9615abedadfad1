//! `results.parquet`: the results table of [`results_csv`](crate::shard::results_csv), column
//! for column, for pandas and polars (`pd.read_parquet`, `pl.read_parquet`, no options).
//! Written with the parquet crate's column writers (no arrow): one row group, uncompressed;
//! missing metrics (a failed trial, a metric that does not apply) are nulls.

use crate::run::{CERTIFICATE_COLUMNS, CaseCertificate, CaseResult, METRICS};
use crate::spec::Sweep;
use parquet::data_type::{BoolType, ByteArray, ByteArrayType, DoubleType, Int64Type};
use parquet::file::properties::WriterProperties;
use parquet::file::writer::SerializedFileWriter;
use std::sync::Arc;

/// One row of a case: trial, status, metrics (none for the trial that failed), message.
type Row<'a> = (
    i64,
    &'a str,
    Option<&'a [f64; METRICS.len()]>,
    Option<&'a str>,
);

/// One column's values, with nulls where absent.
pub(crate) enum Column {
    Int(Vec<i64>),
    Double(Vec<Option<f64>>),
    Text(Vec<Option<String>>),
    Bool(Vec<Option<bool>>),
}

/// The results as parquet bytes.
pub fn results_parquet(sweep: &Sweep, cases: &[CaseResult]) -> Result<Vec<u8>, String> {
    let columns = sweep.columns();
    // a swept column is numeric when every value is a number
    let numeric: Vec<bool> = (0..columns.len())
        .map(|i| {
            cases
                .iter()
                .all(|c| c.values[i].as_float().is_some() || c.values[i].as_integer().is_some())
        })
        .collect();
    let mut names: Vec<String> = vec!["case".into()];
    let mut data: Vec<Column> = vec![Column::Int(Vec::new())];
    for (c, &num) in columns.iter().zip(&numeric) {
        names.push(c.clone());
        data.push(if num {
            Column::Double(Vec::new())
        } else {
            Column::Text(Vec::new())
        });
    }
    names.push("trial".into());
    data.push(Column::Int(Vec::new()));
    names.push("status".into());
    data.push(Column::Text(Vec::new()));
    for m in METRICS {
        names.push(m.into());
        data.push(Column::Double(Vec::new()));
    }
    names.push("converged".into());
    data.push(Column::Bool(Vec::new()));
    if sweep.certify {
        for (name, column) in CERTIFICATE_COLUMNS.iter().zip([
            Column::Text(Vec::new()),
            Column::Double(Vec::new()),
            Column::Double(Vec::new()),
            Column::Bool(Vec::new()),
            Column::Double(Vec::new()),
        ]) {
            names.push((*name).into());
            data.push(column);
        }
    }
    names.push("message".into());
    data.push(Column::Text(Vec::new()));
    let finite = |x: f64| x.is_finite().then_some(x);
    for c in cases {
        let mut rows: Vec<Row> = c
            .trials
            .iter()
            .enumerate()
            .map(|(i, r)| (i as i64 + 1, "ok", Some(r), None))
            .collect();
        if c.status != "ok" {
            let trial = if c.status == "invalid" {
                0
            } else {
                c.trials.len() as i64 + 1
            };
            rows.push((trial, c.status.as_str(), None, c.message.as_deref()));
        }
        for (trial, status, metrics, message) in rows {
            let mut col = data.iter_mut();
            let mut next = || col.next().expect("a column per field");
            if let Column::Int(v) = next() {
                v.push(c.id as i64);
            }
            for value in &c.values {
                match next() {
                    Column::Double(v) => v.push(
                        value
                            .as_float()
                            .or_else(|| value.as_integer().map(|i| i as f64)),
                    ),
                    Column::Text(v) => v.push(Some(match value {
                        toml::Value::String(s) => s.clone(),
                        other => other.to_string(),
                    })),
                    _ => unreachable!("swept columns are numbers or text"),
                }
            }
            if let Column::Int(v) = next() {
                v.push(trial);
            }
            if let Column::Text(v) = next() {
                v.push(Some(status.to_string()));
            }
            for k in 0..METRICS.len() {
                if let Column::Double(v) = next() {
                    v.push(metrics.and_then(|m| finite(m[k])));
                }
            }
            if let Column::Bool(v) = next() {
                v.push(c.converged);
            }
            if sweep.certify {
                let cert = c.certificate.as_ref();
                if let Column::Text(v) = next() {
                    v.push(cert.map(|c| c.convergence.clone()));
                }
                if let Column::Double(v) = next() {
                    v.push(cert.and_then(|c| finite(c.spectral_radius)));
                }
                if let Column::Double(v) = next() {
                    v.push(cert.and_then(|c| finite(c.norm)));
                }
                if let Column::Bool(v) = next() {
                    v.push(cert.and_then(CaseCertificate::predicts_convergence));
                }
                if let Column::Double(v) = next() {
                    let simulated = metrics.map(|_| trial as usize);
                    v.push(
                        cert.and_then(|c| simulated.and_then(|t| c.predicted_at(t)))
                            .and_then(finite),
                    );
                }
            }
            if let Column::Text(v) = next() {
                v.push(message.map(str::to_string));
            }
        }
    }
    table_parquet("results", &names, data)
}

/// A table as parquet bytes: `names[i]` the name of column `data[i]`; `file` names it in
/// errors.
pub(crate) fn table_parquet(
    file: &str,
    names: &[String],
    data: Vec<Column>,
) -> Result<Vec<u8>, String> {
    // the schema, built field by field (the paths' dots and brackets are no parser's names)
    use parquet::basic::{ConvertedType, Repetition, Type as Physical};
    use parquet::schema::types::Type;
    let fail = |e: parquet::errors::ParquetError| format!("{file}.parquet: {e}");
    let schema_fields = names
        .iter()
        .zip(&data)
        .map(|(n, d)| {
            let (physical, repetition) = match d {
                Column::Int(_) => (Physical::INT64, Repetition::REQUIRED),
                Column::Double(_) => (Physical::DOUBLE, Repetition::OPTIONAL),
                Column::Text(_) => (Physical::BYTE_ARRAY, Repetition::OPTIONAL),
                Column::Bool(_) => (Physical::BOOLEAN, Repetition::OPTIONAL),
            };
            let mut b = Type::primitive_type_builder(n, physical).with_repetition(repetition);
            if matches!(d, Column::Text(_)) {
                b = b.with_converted_type(ConvertedType::UTF8);
            }
            b.build().map(Arc::new)
        })
        .collect::<Result<Vec<_>, _>>()
        .map_err(fail)?;
    let schema = Type::group_type_builder(file)
        .with_fields(schema_fields)
        .build()
        .map_err(fail)?;
    let props = WriterProperties::builder()
        .set_created_by("taskilc".into())
        .build();
    let mut out = Vec::new();
    {
        let mut writer =
            SerializedFileWriter::new(&mut out, Arc::new(schema), Arc::new(props)).map_err(fail)?;
        let mut group = writer.next_row_group().map_err(fail)?;
        let mut columns = data.into_iter();
        while let Some(mut col) = group.next_column().map_err(fail)? {
            let d = columns.next().expect("a column per field");
            let levels =
                |present: Vec<bool>| present.into_iter().map(i16::from).collect::<Vec<_>>();
            match d {
                Column::Int(v) => {
                    col.typed::<Int64Type>()
                        .write_batch(&v, None, None)
                        .map_err(fail)?;
                }
                Column::Double(v) => {
                    let def = levels(v.iter().map(Option::is_some).collect());
                    let vals: Vec<f64> = v.into_iter().flatten().collect();
                    col.typed::<DoubleType>()
                        .write_batch(&vals, Some(&def), None)
                        .map_err(fail)?;
                }
                Column::Text(v) => {
                    let def = levels(v.iter().map(Option::is_some).collect());
                    let vals: Vec<ByteArray> = v
                        .into_iter()
                        .flatten()
                        .map(|s| ByteArray::from(s.into_bytes()))
                        .collect();
                    col.typed::<ByteArrayType>()
                        .write_batch(&vals, Some(&def), None)
                        .map_err(fail)?;
                }
                Column::Bool(v) => {
                    let def = levels(v.iter().map(Option::is_some).collect());
                    let vals: Vec<bool> = v.into_iter().flatten().collect();
                    col.typed::<BoolType>()
                        .write_batch(&vals, Some(&def), None)
                        .map_err(fail)?;
                }
            }
            col.close().map_err(fail)?;
        }
        group.close().map_err(fail)?;
        writer.close().map_err(fail)?;
    }
    Ok(out)
}
