//! Rows of an acceleration recording read from CSV-like text, one at a time (memory independent
//! of the length): a header naming the columns, or none (the columns are then the axes);
//! separators comma, semicolon, space or tab (mixed freely); `#` comments and blank lines
//! skipped; every cell a finite number. A header cell `[UNIT]` after a name annotates that
//! column (`time_s,seat.z.acc [m/s²]`, as `jounce simulate --out` writes, has two columns).
//! Records are split by the `csv` crate (quoted header cells allowed), each field further on `;`
//! and whitespace.

use std::collections::VecDeque;
use std::io::Read;

use crate::diagnostic::DataError;

/// A reader that counts the bytes it hands out (progress over the input).
struct Counting<R> {
    inner: R,
    bytes: u64,
}

impl<R: Read> Read for Counting<R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let n = self.inner.read(buf)?;
        self.bytes += n as u64;
        Ok(n)
    }
}

/// The cells of a record: its fields split further on `;` and whitespace, empty ones dropped.
fn cells(rec: &csv::StringRecord) -> impl Iterator<Item = &str> {
    rec.iter().flat_map(|f| {
        f.split(|c: char| c == ';' || c == ',' || c.is_whitespace())
            .filter(|c| !c.is_empty())
    })
}

/// Whether a cell reads as a number written with a decimal comma (`0,0314`, `-1,5`).
fn decimal_comma(cell: &str) -> bool {
    let Some((a, b)) = cell.split_once(',') else {
        return false;
    };
    let digits = |s: &str| !s.is_empty() && s.bytes().all(|c| c.is_ascii_digit());
    digits(a.strip_prefix(['-', '+']).unwrap_or(a)) && digits(b)
}

/// The first number of a record written with a decimal comma, if the record is split by
/// semicolons or whitespace and a cell between them reads as `0,0314` (`0,001;0,0314` would
/// otherwise be read as four columns 0, 1, 0, 314).
fn decimal_comma_cell(rec: &csv::StringRecord) -> Option<String> {
    let line = rec.iter().collect::<Vec<_>>().join(",");
    let tokens: Vec<&str> = line
        .split(|c: char| c == ';' || c.is_whitespace())
        .filter(|c| !c.is_empty())
        .collect();
    (tokens.len() >= 2)
        .then(|| tokens.into_iter().find(|t| decimal_comma(t)))
        .flatten()
        .map(str::to_string)
}

/// A streamed recording: its column names and its rows of numbers.
pub struct RecordingReader<R: Read> {
    rdr: csv::Reader<Counting<R>>,
    rec: csv::StringRecord,
    /// Column names (from the header, or the axes when there is none).
    pub columns: Vec<String>,
    /// Whether the first line was a header.
    pub has_header: bool,
    /// Rows read ahead (the first row of a headerless file, the two that give the sample rate).
    pending: VecDeque<(usize, Vec<f64>)>,
    row: Vec<f64>,
}

fn read_error(e: csv::Error) -> DataError {
    let line = e.position().map(|p| p.line() as usize);
    match e.into_kind() {
        csv::ErrorKind::Io(e) => DataError::at(None, format!("cannot read: {e}")),
        csv::ErrorKind::Utf8 { .. } => {
            DataError::at(line, "cannot read: stream did not contain valid UTF-8")
        }
        other => DataError::at(line, format!("cannot read: {other:?}")),
    }
}

impl<R: Read> RecordingReader<R> {
    /// Start reading: the first line that is not blank or a comment is the header if any of its
    /// cells is not a number, else the first row (the columns are then `axes`).
    pub fn new(reader: R, axes: &[String]) -> Result<Self, DataError> {
        let rdr = csv::ReaderBuilder::new()
            .has_headers(false)
            .flexible(true)
            .comment(Some(b'#'))
            .buffer_capacity(1 << 16)
            .from_reader(Counting {
                inner: reader,
                bytes: 0,
            });
        let mut r = RecordingReader {
            rdr,
            rec: csv::StringRecord::new(),
            columns: Vec::new(),
            has_header: false,
            pending: VecDeque::new(),
            row: Vec::new(),
        };
        let line = r
            .next_record()?
            .ok_or_else(|| DataError::at(None, "the recording is empty"))?;
        r.has_header = cells(&r.rec).any(|c| c.parse::<f64>().is_err());
        if r.has_header {
            // A `[unit]` after a name (`seat.z.acc [m/s²]`, as `jounce simulate --out` writes
            // it) annotates that column; it is not a column of its own.
            r.columns = cells(&r.rec)
                .map(|c| c.trim_matches('"'))
                .filter(|c| !(c.starts_with('[') && c.ends_with(']')))
                .map(str::to_string)
                .collect();
        } else {
            r.columns = axes.to_vec();
            r.parse(line)?;
            let row = std::mem::take(&mut r.row);
            r.pending.push_back((line, row));
        }
        Ok(r)
    }

    /// Bytes taken from the input so far.
    pub fn bytes_read(&self) -> u64 {
        self.rdr.get_ref().bytes
    }

    /// The next record that is not blank or a comment, and its 1-based line.
    fn next_record(&mut self) -> Result<Option<usize>, DataError> {
        loop {
            if !self.rdr.read_record(&mut self.rec).map_err(read_error)? {
                return Ok(None);
            }
            match cells(&self.rec).next() {
                None => continue,
                Some(c) if c.starts_with('#') => continue,
                Some(_) => {}
            }
            return Ok(Some(self.rec.position().map_or(0, |p| p.line() as usize)));
        }
    }

    /// Parse the current record into `self.row`.
    fn parse(&mut self, line: usize) -> Result<(), DataError> {
        self.row.clear();
        if let Some(c) = decimal_comma_cell(&self.rec) {
            return Err(DataError::at(
                Some(line),
                format!("`{c}` is written with a decimal comma"),
            )
            .with_help(format!(
                "write numbers with a decimal point ({}); separate columns with commas, semicolons or spaces",
                c.replace(',', ".")
            )));
        }
        let mut bad: Option<(usize, String)> = None;
        for (i, c) in cells(&self.rec).enumerate() {
            match c.parse::<f64>() {
                Ok(v) if v.is_finite() => self.row.push(v),
                _ => {
                    self.row.push(f64::NAN);
                    if bad.is_none() {
                        bad = Some((i, c.to_string()));
                    }
                }
            }
        }
        if self.row.len() < self.columns.len() {
            return Err(DataError::at(
                Some(line),
                format!(
                    "expected {} columns, found {}",
                    self.columns.len(),
                    self.row.len()
                ),
            ));
        }
        if self.row.len() > self.columns.len() {
            let names = if self.has_header {
                "the header names"
            } else {
                "the axes name"
            };
            return Err(DataError::at(
                Some(line),
                format!(
                    "{} fields, but {names} {} columns",
                    self.row.len(),
                    self.columns.len()
                ),
            )
            .with_help(if self.has_header {
                "name every column in the header, or remove the extra fields"
            } else {
                "add a header line naming the columns, or give one axis per column"
            }));
        }
        if let Some((i, c)) = bad {
            return Err(DataError::at(
                Some(line),
                format!(
                    "`{c}` in column `{}` is not a finite number",
                    self.columns.get(i).map_or("?", |s| s.as_str())
                ),
            ));
        }
        Ok(())
    }

    /// Read rows ahead until `n` are pending (fewer at the end of the input); the pending rows.
    pub fn read_ahead(&mut self, n: usize) -> Result<&VecDeque<(usize, Vec<f64>)>, DataError> {
        while self.pending.len() < n {
            let Some(line) = self.next_record()? else {
                break;
            };
            self.parse(line)?;
            self.pending.push_back((line, self.row.clone()));
        }
        Ok(&self.pending)
    }

    /// The next row of numbers and its 1-based line, or `None` at the end.
    pub fn next_row(&mut self) -> Result<Option<(usize, &[f64])>, DataError> {
        if let Some((line, row)) = self.pending.pop_front() {
            self.row = row;
            return Ok(Some((line, &self.row)));
        }
        match self.next_record()? {
            None => Ok(None),
            Some(line) => {
                self.parse(line)?;
                Ok(Some((line, &self.row)))
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    type Rows = (Vec<String>, Vec<(usize, Vec<f64>)>);

    fn rows(text: &str, axes: &[&str]) -> Result<Rows, DataError> {
        let axes: Vec<String> = axes.iter().map(|s| s.to_string()).collect();
        let mut r = RecordingReader::new(text.as_bytes(), &axes)?;
        let mut out = Vec::new();
        while let Some((l, row)) = r.next_row()? {
            out.push((l, row.to_vec()));
        }
        Ok((r.columns.clone(), out))
    }

    #[test]
    fn separators_comments_and_header() {
        let (cols, r) = rows(
            "# a comment\n\n\"time_s\";x  y\n0, 1 ,2\n  # indented comment\n0.5\t3;4\r\n",
            &["z"],
        )
        .unwrap();
        assert_eq!(cols, ["time_s", "x", "y"]);
        assert_eq!(r, vec![(4, vec![0.0, 1.0, 2.0]), (6, vec![0.5, 3.0, 4.0])]);
        // A unit in brackets after a name annotates that column (the CSV `jounce simulate`
        // writes): two columns, not three.
        let (cols, r) = rows("time_s,seat.z.acc [m/s²]\n0,1\n", &["z"]).unwrap();
        assert_eq!(cols, ["time_s", "seat.z.acc"]);
        assert_eq!(r, vec![(2, vec![0.0, 1.0])]);
        let (cols, r) = rows("1 2\n3 4\n", &["x", "z"]).unwrap();
        assert_eq!(cols, ["x", "z"]);
        assert_eq!(r, vec![(1, vec![1.0, 2.0]), (2, vec![3.0, 4.0])]);
    }

    #[test]
    fn bad_rows_name_the_line_and_column() {
        let e = rows("t,z\n0,1\n1,abc\n", &["z"]).unwrap_err();
        assert_eq!(
            e.to_string(),
            "line 3: `abc` in column `z` is not a finite number"
        );
        let e = rows("t,z\n0,1\n1\n", &["z"]).unwrap_err();
        assert_eq!(e.to_string(), "line 3: expected 2 columns, found 1");
        let e = rows("t,z\n0,inf\n", &["z"]).unwrap_err();
        assert!(e.to_string().contains("`inf`"));
        assert_eq!(
            rows("# only\n\n", &["z"]).unwrap_err().to_string(),
            "the recording is empty"
        );
    }

    #[test]
    fn decimal_commas_are_refused_with_the_fix() {
        for text in [
            "time_s;z\n0,001;0,0314\n",
            "t z\n0,001 0,0314\n",
            "0,001\t-1,5\n",
        ] {
            let e = rows(text, &["x", "z"]).unwrap_err();
            assert!(e.message.contains("decimal comma"), "{text:?}: {e}");
            assert!(e.help.unwrap().contains("decimal point"), "{text:?}");
        }
        // Commas as separators (with spaces around them) are still columns.
        let (_, r) = rows("t, z\n0, 1\n0.5 ,2\n", &["z"]).unwrap();
        assert_eq!(r, vec![(2, vec![0.0, 1.0]), (3, vec![0.5, 2.0])]);
    }

    #[test]
    fn rows_longer_than_the_header_are_refused() {
        let e = rows("t,z\n0,1\n1,2,3\n", &["z"]).unwrap_err();
        assert_eq!(e.line, Some(3));
        assert!(
            e.message.contains("3 fields, but the header names 2"),
            "{e}"
        );
        let e = rows("1 2 3\n", &["z"]).unwrap_err();
        assert!(e.message.contains("the axes name 1"), "{e}");
        // As many fields as columns: read.
        let (_, r) = rows("t,z\n0,1\n", &["z"]).unwrap();
        assert_eq!(r, vec![(2, vec![0.0, 1.0])]);
    }
}
