//! Parquet files: a study's rows (the columns of `fvsc_sim::study::to_csv`, typed), with the
//! canonical study specification in the file's key-value metadata under `fvsc.study` — the
//! same layout `fvsc.study.Study.to_parquet` writes; and one run (`fvsc_sim::run_file`), the
//! layout `fvsc.SimulationResult.to_parquet` writes.

use std::sync::Arc;

use fvsc_sim::run_file::{self, RunSummary};
use fvsc_sim::study::{columns, Column, Row, StudySpec};
use fvsc_sim::SimError;
use parquet::basic::{IntType, LogicalType, Repetition, Type as Physical};
use parquet::data_type::{ByteArray, ByteArrayType, DoubleType, Int64Type};
use parquet::file::metadata::KeyValue;
use parquet::file::properties::WriterProperties;
use parquet::file::writer::SerializedFileWriter;
use parquet::schema::types::Type;
use serde_json::Value;

fn field(name: &str, col: &Column) -> parquet::errors::Result<Arc<Type>> {
    let (phys, rep, logical) = match col {
        Column::Int(_) => (Physical::INT64, Repetition::REQUIRED, None),
        Column::Unsigned(_) => (
            Physical::INT64,
            Repetition::REQUIRED,
            Some(LogicalType::Integer(IntType {
                bit_width: 64,
                is_signed: false,
            })),
        ),
        Column::Text(_) => (
            Physical::BYTE_ARRAY,
            Repetition::OPTIONAL,
            Some(LogicalType::String),
        ),
        Column::Real(_) => (Physical::DOUBLE, Repetition::OPTIONAL, None),
        _ => {
            return Err(parquet::errors::ParquetError::General(
                "an unknown column type".into(),
            ))
        }
    };
    Ok(Arc::new(
        Type::primitive_type_builder(name, phys)
            .with_repetition(rep)
            .with_logical_type(logical)
            .build()?,
    ))
}

fn write_inner(
    file: &mut std::fs::File,
    group_name: &str,
    cols: &[(String, Column)],
    meta: Vec<KeyValue>,
) -> parquet::errors::Result<()> {
    let fields = cols
        .iter()
        .map(|(n, c)| field(n, c))
        .collect::<parquet::errors::Result<Vec<_>>>()?;
    let schema = Arc::new(
        Type::group_type_builder(group_name)
            .with_fields(fields)
            .build()?,
    );
    let props = Arc::new(
        WriterProperties::builder()
            .set_key_value_metadata(Some(meta))
            .build(),
    );
    let mut writer = SerializedFileWriter::new(file, schema, props)?;
    let mut group = writer.next_row_group()?;
    let mut it = cols.iter();
    while let Some(mut col) = group.next_column()? {
        let Some((_, data)) = it.next() else { break };
        match data {
            Column::Int(v) => {
                col.typed::<Int64Type>().write_batch(v, None, None)?;
            }
            Column::Unsigned(v) => {
                // The bits of each u64 in the INT64 column (annotated unsigned).
                let bits: Vec<i64> = v.iter().map(|x| *x as i64).collect();
                col.typed::<Int64Type>().write_batch(&bits, None, None)?;
            }
            Column::Text(v) => {
                let def: Vec<i16> = v.iter().map(|x| i16::from(x.is_some())).collect();
                let vals: Vec<ByteArray> = v
                    .iter()
                    .flatten()
                    .map(|s| ByteArray::from(s.as_str()))
                    .collect();
                col.typed::<ByteArrayType>()
                    .write_batch(&vals, Some(&def), None)?;
            }
            Column::Real(v) => {
                let def: Vec<i16> = v.iter().map(|x| i16::from(x.is_some())).collect();
                let vals: Vec<f64> = v.iter().flatten().copied().collect();
                col.typed::<DoubleType>()
                    .write_batch(&vals, Some(&def), None)?;
            }
            _ => {
                return Err(parquet::errors::ParquetError::General(
                    "an unknown column type".into(),
                ))
            }
        }
        col.close()?;
    }
    group.close()?;
    writer.close()?;
    Ok(())
}

fn io_error(path: &std::path::Path, e: parquet::errors::ParquetError) -> SimError {
    SimError::Io {
        path: path.display().to_string(),
        source: std::io::Error::other(e.to_string()),
    }
}

/// Writes `rows` of `spec` to `path`, atomically (`fvsc_sim::output::write_atomic`).
pub fn write(path: &std::path::Path, spec: &StudySpec, rows: &[Row]) -> fvsc_sim::Result<()> {
    let meta = serde_json::to_string(spec).unwrap_or_default();
    let meta = vec![KeyValue::new("fvsc.study".into(), meta)];
    let cols = columns(spec, rows);
    fvsc_sim::output::write_atomic(path, |f| {
        write_inner(f, "study", &cols, meta).map_err(|e| io_error(path, e))
    })
}

/// Writes one run to `path` in the run-file layout of `fvsc_sim::run_file` (the columns of
/// `SimulationResult.to_pandas()`, the summary and the provenance in the metadata), the file
/// `fvsc.read_result` reads and `fvsc.rerun` reruns.
pub fn write_run(
    path: &std::path::Path,
    r: &fvsc_sim::SimResult,
    summary: &RunSummary,
    provenance: &Value,
) -> fvsc_sim::Result<()> {
    let cols: Vec<(String, Column)> = run_file::columns(&r.trace)
        .into_iter()
        .map(|(n, c)| (n, Column::Real(c.into_iter().map(Some).collect())))
        .collect();
    let meta = vec![
        KeyValue::new(run_file::RESULT_KEY.into(), summary.to_json()),
        KeyValue::new(run_file::PROVENANCE_KEY.into(), provenance.to_string()),
    ];
    fvsc_sim::output::write_atomic(path, |f| {
        write_inner(f, "run", &cols, meta).map_err(|e| io_error(path, e))
    })
}
