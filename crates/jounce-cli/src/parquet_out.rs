//! Time series to Parquet (behind the `parquet` cargo feature): one REQUIRED DOUBLE column per
//! channel, `time_s` first, Snappy-compressed, one row group. Written atomically like every
//! other output.

use std::path::Path;

use crate::io::CliError;

/// Write `columns` (name, values; all the same length) to `out`.
#[cfg(feature = "parquet")]
pub fn write(
    out: &Path,
    columns: &[(String, &[f64])],
    input: Option<&Path>,
) -> Result<(), CliError> {
    use std::sync::Arc;

    use parquet::basic::{Compression, Repetition, Type as Physical};
    use parquet::data_type::DoubleType;
    use parquet::file::properties::WriterProperties;
    use parquet::file::writer::SerializedFileWriter;
    use parquet::schema::types::Type;

    crate::io::write_atomically(out, input, |tmp| {
        let fields = columns
            .iter()
            .map(|(name, _)| {
                Type::primitive_type_builder(name, Physical::DOUBLE)
                    .with_repetition(Repetition::REQUIRED)
                    .build()
                    .map(Arc::new)
            })
            .collect::<Result<Vec<_>, _>>()
            .map_err(|e| e.to_string())?;
        let schema = Type::group_type_builder("simulation")
            .with_fields(fields)
            .build()
            .map_err(|e| e.to_string())?;
        let props = WriterProperties::builder()
            .set_compression(Compression::SNAPPY)
            .build();
        let file = std::fs::File::create(tmp).map_err(|e| e.to_string())?;
        let mut writer = SerializedFileWriter::new(file, Arc::new(schema), Arc::new(props))
            .map_err(|e| e.to_string())?;
        let mut group = writer.next_row_group().map_err(|e| e.to_string())?;
        let mut k = 0;
        while let Some(mut col) = group.next_column().map_err(|e| e.to_string())? {
            col.typed::<DoubleType>()
                .write_batch(columns[k].1, None, None)
                .map_err(|e| e.to_string())?;
            col.close().map_err(|e| e.to_string())?;
            k += 1;
        }
        group.close().map_err(|e| e.to_string())?;
        writer.close().map_err(|e| e.to_string())?;
        Ok(())
    })
}

/// Without the feature: a clear error naming the fix.
#[cfg(not(feature = "parquet"))]
pub fn write(
    out: &Path,
    _columns: &[(String, &[f64])],
    _input: Option<&Path>,
) -> Result<(), CliError> {
    Err(CliError::new(format!(
        "{}: error: this build of jounce has no Parquet support\n  = help: rebuild with `cargo build --release --features parquet`, or write CSV (--out FILE.csv)",
        out.display()
    )))
}
