//! Parquet recordings for `jounce comfort FILE.parquet` (behind the `parquet` cargo feature):
//! the axes' columns (DOUBLE or FLOAT, required or optional without nulls), and the sample rate
//! from `--fs` or a `time_s`/`t_s`/`time` column, fed to the library's
//! [`RecordingStream`](jounce::study::comfort::RecordingStream) one row group at a time (memory grows with the row group, not the file).

use std::path::Path;

use jounce::study::comfort::{RecordingComfort, RecordingRequest};

use crate::io::CliError;

/// Evaluate the Parquet recording at `path`; `fail` turns a library error into the command's.
#[cfg(feature = "parquet")]
pub fn evaluate(
    path: &Path,
    req: &RecordingRequest,
    fail: &dyn Fn(jounce::Error) -> CliError,
) -> Result<RecordingComfort, CliError> {
    use jounce::study::comfort::{rate_from_time, time_column, RecordingStream, UniformTime};
    use parquet::basic::Type as Physical;
    use parquet::column::reader::ColumnReader;
    use parquet::file::reader::{FileReader, SerializedFileReader};

    let name = path.display().to_string();
    let err = |m: String| CliError::new(format!("{name}: error: {m}"));
    let file = std::fs::File::open(path).map_err(|e| err(format!("cannot open: {e}")))?;
    let reader =
        SerializedFileReader::new(file).map_err(|e| err(format!("not a Parquet file: {e}")))?;
    let schema = reader.metadata().file_metadata().schema_descr_ptr();
    let names: Vec<String> = (0..schema.num_columns())
        .map(|i| schema.column(i).path().string())
        .collect();
    let find = |c: &str| names.iter().position(|n| n == c);
    let mut wanted = Vec::new();
    for ax in &req.axes {
        wanted.push(find(ax).ok_or_else(|| {
            err(format!(
                "no column `{ax}` for axis {ax}\n  = help: columns: {}",
                names.join(", ")
            ))
        })?);
    }
    let time_col = time_column(&names);
    let time_needed = req.fs.is_none();
    if time_needed && time_col.is_none() {
        return Err(err(
            "no sample rate\n  = help: give --fs HZ or a `time_s` column".into(),
        ));
    }
    let mut cols: Vec<usize> = wanted.clone();
    if let (true, Some(tc)) = (time_needed, time_col) {
        cols.push(tc);
    }
    for &c in &cols {
        let d = schema.column(c);
        if !matches!(d.physical_type(), Physical::DOUBLE | Physical::FLOAT) || d.max_rep_level() > 0
        {
            return Err(err(format!(
                "column `{}` is {:?}: only DOUBLE or FLOAT columns are read",
                names[c],
                d.physical_type()
            )));
        }
    }
    let mut data: Vec<Vec<f64>> = vec![Vec::new(); cols.len()];
    let mut stream: Option<RecordingStream> = req
        .fs
        .map(|fs| RecordingStream::new(req, fs))
        .transpose()
        .map_err(fail)?;
    let mut row0 = 0usize;
    let mut uniform: Option<UniformTime> = None;
    let mut def = Vec::<i16>::new();
    for g in 0..reader.num_row_groups() {
        let rg = reader
            .get_row_group(g)
            .map_err(|e| err(format!("row group {g}: {e}")))?;
        let rows = rg.metadata().num_rows() as usize;
        for (k, &c) in cols.iter().enumerate() {
            let out = &mut data[k];
            out.clear();
            let nullable = schema.column(c).max_def_level() > 0;
            let cr = rg
                .get_column_reader(c)
                .map_err(|e| err(format!("column `{}`: {e}", names[c])))?;
            let bad = |e: parquet::errors::ParquetError| err(format!("column `{}`: {e}", names[c]));
            let mut levels = 0;
            match cr {
                ColumnReader::DoubleColumnReader(mut r) => {
                    while levels < rows {
                        def.clear();
                        let (recs, _, lv) = r
                            .read_records(rows - levels, nullable.then_some(&mut def), None, out)
                            .map_err(bad)?;
                        if recs == 0 {
                            break;
                        }
                        levels += lv.max(recs);
                    }
                }
                ColumnReader::FloatColumnReader(mut r) => {
                    let mut f = Vec::<f32>::new();
                    while levels < rows {
                        def.clear();
                        let (recs, _, lv) = r
                            .read_records(rows - levels, nullable.then_some(&mut def), None, &mut f)
                            .map_err(bad)?;
                        if recs == 0 {
                            break;
                        }
                        levels += lv.max(recs);
                    }
                    out.extend(f.iter().map(|&v| f64::from(v)));
                }
                _ => unreachable!("checked above"),
            }
            if out.len() != rows {
                return Err(err(format!(
                    "column `{}` has {} values in row group {g} of {rows} rows: missing (null) samples are not allowed",
                    names[c],
                    out.len()
                )));
            }
            if let Some(i) = out.iter().position(|v| !v.is_finite()) {
                return Err(err(format!(
                    "row {}: `{}` in column `{}` is not a finite number",
                    row0 + i + 1,
                    out[i],
                    names[c]
                )));
            }
        }
        if time_needed {
            let t = &data[cols.len() - 1];
            if stream.is_none() {
                if t.len() < 2 {
                    return Err(err("fewer than two samples in the first row group".into()));
                }
                let fs = rate_from_time(t[0], t[1])
                    .ok_or_else(|| err("row 2: time does not increase".into()))?;
                stream = Some(RecordingStream::new(req, fs).map_err(fail)?);
            }
            let check = uniform
                .get_or_insert_with(|| UniformTime::new(stream.as_ref().map_or(1.0, |s| s.fs())));
            for (i, &ti) in t.iter().enumerate() {
                check.next(ti).map_err(|m| {
                    err(format!(
                        "row {}: {m}\n  = help: resample the recording or give --fs to ignore the time column",
                        row0 + i + 1
                    ))
                })?;
            }
        }
        let Some(s) = stream.as_mut() else {
            continue;
        };
        let axes: Vec<&[f64]> = data[..wanted.len()].iter().map(|v| v.as_slice()).collect();
        s.push(&axes).map_err(fail)?;
        row0 += rows;
    }
    let stream = stream.ok_or_else(|| err("the recording has no data rows".into()))?;
    stream.finish().map_err(fail)
}

/// Without the feature: a clear error naming the fix.
#[cfg(not(feature = "parquet"))]
pub fn evaluate(
    path: &Path,
    _req: &RecordingRequest,
    _fail: &dyn Fn(jounce::Error) -> CliError,
) -> Result<RecordingComfort, CliError> {
    Err(CliError::new(format!(
        "{}: error: this build of jounce reads no Parquet recordings\n  = help: rebuild with `cargo build --release --features parquet`, or convert the file to CSV",
        path.display()
    )))
}
