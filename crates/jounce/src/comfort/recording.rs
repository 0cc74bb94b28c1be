//! Rows of an acceleration recording read from CSV-like text, one at a time (memory independent
//! of the length): a header naming the columns, or none (the columns are then the axes);
//! separators comma, semicolon, space or tab (mixed freely); `#` comments and blank lines
//! skipped; every cell a finite number. A header cell `[UNIT]` after a name annotates that
//! column (`time_s,seat.z.acc [m/s²]`, as `jounce simulate --out` writes, has two columns).
//! Records are split by the `csv` crate (quoted header cells allowed), each field further on `;`
//! and whitespace.
//!
//! Plain numeric lines (only digits, `.`, `e`, signs and commas, as many cells as columns) take a
//! fast path: the reader splits its own buffer at line ends and parses large chunks of lines in
//! two halves in parallel (feature `parallel`), by `comfort/fast_csv.rs` (AVX2 where the CPU has
//! it; every number correctly rounded, the same bits as `str::parse`). Any other line — a
//! header, quotes, semicolons, spaces, comments, a bad number — goes through the
//! `csv` crate as before, with the same diagnostics and line numbers.

use std::collections::VecDeque;
use std::io::Read;

use super::fast_csv::{fast_lines, fast_row};
use crate::diagnostic::{shown, DataError};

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
    rec.iter().flat_map(cells_of)
}

/// The cells of one field of a record (split on `;` and whitespace, empty ones dropped).
fn cells_of(field: &str) -> impl Iterator<Item = &str> {
    field
        .split(|c: char| c == ';' || c == ',' || c.is_whitespace())
        .filter(|c| !c.is_empty())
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

#[cfg(feature = "parallel")]
use rayon::join;

/// Both closures, one after the other (without the `parallel` feature).
#[cfg(not(feature = "parallel"))]
fn join<A, B>(a: impl FnOnce() -> A, b: impl FnOnce() -> B) -> (A, B) {
    (a(), b())
}

/// The bytes the fast path reads at a time (and about the largest block of rows it returns):
/// small enough that a block's rows, values and filter lanes stay in the caches (4 MiB took
/// about 30 % more CPU and 2.7 times the page faults on the benchmark file).
const CHUNK: usize = 1 << 20;

/// Rows of numbers, row after row (`width` values each), and the line of each row.
#[derive(Debug, Clone, Default)]
pub struct RowBlock {
    /// Values per row.
    pub width: usize,
    /// The rows' values, row-major.
    pub values: Vec<f64>,
    /// The 1-based line of each row.
    pub lines: Vec<usize>,
}

impl RowBlock {
    /// Number of rows.
    pub fn len(&self) -> usize {
        self.lines.len()
    }

    /// Whether there is no row.
    pub fn is_empty(&self) -> bool {
        self.lines.is_empty()
    }

    /// Row `i`.
    pub fn row(&self, i: usize) -> &[f64] {
        &self.values[i * self.width..(i + 1) * self.width]
    }

    fn clear(&mut self) {
        self.values.clear();
        self.lines.clear();
    }
}

/// A streamed recording: its column names and its rows of numbers.
///
/// Read from a [`Read`] ([`RecordingReader::new`]: a buffer of about 1 MiB refilled as rows are
/// taken) or from the whole text in memory ([`RecordingReader::from_bytes`]: no copy, for a
/// front end that maps the file; the reader never looks before [`RecordingReader::bytes_read`]
/// again, so the front end may release those pages).
pub struct RecordingReader<'a, R: Read> {
    src: Counting<R>,
    /// The whole input when it was given as bytes: `buf` is then unused (empty).
    bytes: Option<&'a [u8]>,
    /// Bytes read and not yet consumed: `buf[pos..end]` (the buffer past `end` is spare room,
    /// zeroed once when it grows: refilling it costs no clearing); with `bytes`, `bytes[pos..end]`.
    buf: Vec<u8>,
    pos: usize,
    end: usize,
    eof: bool,
    /// Lines consumed so far.
    line: usize,
    rec: csv::StringRecord,
    /// Records of the `csv` crate not yet handed out, with their lines.
    recs: VecDeque<(usize, csv::StringRecord)>,
    /// Column names (from the header, or the axes when there is none).
    pub columns: Vec<String>,
    /// Whether the first line was a header.
    pub has_header: bool,
    /// Rows read ahead (the first row of a headerless file, the two that give the sample rate).
    pending: VecDeque<(usize, Vec<f64>)>,
    row: Vec<f64>,
    /// The second half of a fast chunk while the first is parsed into the output block.
    half: RowBlock,
}

fn read_error(e: csv::Error, first_line: usize) -> DataError {
    let line = e.position().map(|p| first_line + p.line() as usize - 1);
    match e.into_kind() {
        csv::ErrorKind::Io(e) => DataError::at(None, format!("cannot read: {e}")),
        csv::ErrorKind::Utf8 { .. } => {
            DataError::at(line, "cannot read: stream did not contain valid UTF-8")
        }
        other => DataError::at(line, format!("cannot read: {other:?}")),
    }
}

/// The buffered input: `bytes` when the reader was given them, else its own buffer.
#[inline]
fn view<'s>(bytes: Option<&'s [u8]>, buf: &'s [u8]) -> &'s [u8] {
    bytes.unwrap_or(buf)
}

impl<'a> RecordingReader<'a, std::io::Empty> {
    /// [`RecordingReader::new`] of the whole text in memory, read in place (no copy into a
    /// buffer): a front end that maps a file hands its bytes here.
    pub fn from_bytes(text: &'a [u8], axes: &[String]) -> Result<Self, DataError> {
        Self::start(std::io::empty(), Some(text), axes)
    }
}

impl<'a, R: Read> RecordingReader<'a, R> {
    /// Start reading: the first line that is not blank or a comment is the header if any of its
    /// cells is not a number, else the first row (the columns are then `axes`).
    pub fn new(reader: R, axes: &[String]) -> Result<Self, DataError> {
        Self::start(reader, None, axes)
    }

    fn start(reader: R, bytes: Option<&'a [u8]>, axes: &[String]) -> Result<Self, DataError> {
        let mut r = RecordingReader {
            src: Counting {
                inner: reader,
                bytes: 0,
            },
            bytes,
            buf: Vec::new(),
            pos: 0,
            end: bytes.map_or(0, <[u8]>::len),
            eof: bytes.is_some(),
            line: 0,
            rec: csv::StringRecord::new(),
            recs: VecDeque::new(),
            columns: Vec::new(),
            has_header: false,
            pending: VecDeque::new(),
            row: Vec::new(),
            half: RowBlock::default(),
        };
        // A UTF-8 byte-order mark before the first line is not part of it.
        r.fill(3)?;
        if view(r.bytes, &r.buf)[..r.end].starts_with(b"\xEF\xBB\xBF") {
            r.pos = 3;
        }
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

    /// Bytes taken from the input so far (of text given as bytes: the bytes consumed, before
    /// which the reader does not look again).
    pub fn bytes_read(&self) -> u64 {
        match self.bytes {
            Some(_) => self.pos as u64,
            None => self.src.bytes,
        }
    }

    /// Read until at least `want` unconsumed bytes are buffered or the input ends.
    fn fill(&mut self, want: usize) -> Result<(), DataError> {
        if self.end - self.pos >= want || self.eof {
            return Ok(());
        }
        if self.pos > 0 {
            self.buf.copy_within(self.pos..self.end, 0);
            self.end -= self.pos;
            self.pos = 0;
        }
        // Read straight into the buffer's spare room (no copy through a staging array).
        if self.buf.len() < want {
            self.buf.resize(want, 0);
        }
        while self.end < want && !self.eof {
            match self.src.read(&mut self.buf[self.end..]) {
                Ok(0) => self.eof = true,
                Ok(n) => self.end += n,
                Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
                Err(e) => return Err(DataError::at(None, format!("cannot read: {e}"))),
            }
        }
        Ok(())
    }

    /// The end (exclusive, after its `\n`) of the line that starts at `from`, both relative to
    /// the unconsumed bytes `buf[pos..]` (reading more as needed); the end of the input for a
    /// last line without `\n`; `None` at the end.
    fn line_end(&mut self, from: usize) -> Result<Option<usize>, DataError> {
        let mut searched = from;
        loop {
            let rest = &view(self.bytes, &self.buf)[self.pos..self.end];
            if let Some(k) = rest[searched..].iter().position(|&c| c == b'\n') {
                return Ok(Some(searched + k + 1));
            }
            searched = rest.len();
            if self.eof {
                return Ok((rest.len() > from).then_some(rest.len()));
            }
            self.fill(rest.len() + (1 << 16))?;
        }
    }

    /// The next records through the `csv` crate: a line (a byte-order mark at its start or a
    /// quote left open on it is an error); `false` at the end of the input.
    fn next_group(&mut self) -> Result<bool, DataError> {
        let Some(end) = self.line_end(0)? else {
            return Ok(false);
        };
        let first_line = self.line + 1;
        let text = &view(self.bytes, &self.buf)[self.pos..self.pos + end];
        // The start's mark was skipped (`start`): one here is inside the file.
        if text.starts_with(b"\xEF\xBB\xBF") {
            return Err(DataError::inner_byte_order_mark(Some(first_line)));
        }
        if text.iter().filter(|&&c| c == b'"').count() % 2 == 1 {
            return Err(DataError::open_quote(Some(first_line)));
        }
        self.line += text.iter().filter(|&&c| c == b'\n').count();
        let mut rdr = csv::ReaderBuilder::new()
            .has_headers(false)
            .flexible(true)
            .comment(Some(b'#'))
            .from_reader(text);
        let mut rec = csv::StringRecord::new();
        while rdr
            .read_record(&mut rec)
            .map_err(|e| read_error(e, first_line))?
        {
            let line = first_line + rec.position().map_or(1, |p| p.line() as usize) - 1;
            self.recs.push_back((line, rec.clone()));
        }
        self.pos += end;
        Ok(true)
    }

    /// The next record that is not blank or a comment, and its 1-based line.
    fn next_record(&mut self) -> Result<Option<usize>, DataError> {
        loop {
            let Some((line, rec)) = self.recs.pop_front() else {
                if !self.next_group()? {
                    return Ok(None);
                }
                continue;
            };
            self.rec = rec;
            match cells(&self.rec).next() {
                // A blank line; a line of commas only is a row of missing values (`parse`).
                None if self.rec.len() <= 1 && !self.rec.iter().any(|f| f.contains(';')) => {
                    continue
                }
                None => {}
                Some(c) if c.starts_with('#') => continue,
                Some(_) => {}
            }
            return Ok(Some(line));
        }
    }

    /// The next row by the fast path if the next line takes it (into `self.row`).
    fn next_fast_row(&mut self) -> Result<Option<usize>, DataError> {
        if !self.recs.is_empty() {
            return Ok(None);
        }
        let Some(end) = self.line_end(0)? else {
            return Ok(None);
        };
        let l = &view(self.bytes, &self.buf)[self.pos..self.pos + end];
        let l = l.strip_suffix(b"\n").unwrap_or(l);
        self.row.clear();
        if !fast_row(l, self.columns.len(), &mut self.row) {
            return Ok(None);
        }
        self.pos += end;
        self.line += 1;
        Ok(Some(self.line))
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
        // An empty field before the last one (`0.1,,0.3`, `,0.2,0.3`, `0.1;;0.3`) is a missing
        // value: reading on would shift every column after it. (A trailing separator shifts
        // nothing.)
        let fields: Vec<&str> = self.rec.iter().flat_map(|f| f.split(';')).collect();
        if let Some(k) = (0..fields.len().saturating_sub(1)).find(|&k| fields[k].trim().is_empty())
        {
            let column: usize = fields[..k].iter().map(|f| cells_of(f).count()).sum();
            return Err(DataError::at(
                Some(line),
                format!(
                    "field {} is empty: no value for column `{}`",
                    k + 1,
                    self.columns.get(column).map_or("?", |s| s.as_str())
                ),
            )
            .with_help(
                "write every value; an empty field between separators would shift the columns after it",
            ));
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
                    "`{}` in column `{}` is not a finite number",
                    shown(&c),
                    shown(self.columns.get(i).map_or("?", |s| s.as_str()))
                ),
            ));
        }
        Ok(())
    }

    /// Read rows ahead until `n` are pending (fewer at the end of the input); the pending rows.
    pub fn read_ahead(&mut self, n: usize) -> Result<&VecDeque<(usize, Vec<f64>)>, DataError> {
        while self.pending.len() < n {
            let Some((line, row)) = self.next_row_unbuffered()? else {
                break;
            };
            let row = row.to_vec();
            self.pending.push_back((line, row));
        }
        Ok(&self.pending)
    }

    /// The next row of numbers and its 1-based line, or `None` at the end.
    pub fn next_row(&mut self) -> Result<Option<(usize, &[f64])>, DataError> {
        if let Some((line, row)) = self.pending.pop_front() {
            self.row = row;
            return Ok(Some((line, &self.row)));
        }
        self.next_row_unbuffered()
    }

    fn next_row_unbuffered(&mut self) -> Result<Option<(usize, &[f64])>, DataError> {
        if let Some(line) = self.next_fast_row()? {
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

    /// The next rows, as many as the next chunk of input holds (about 1 MiB of text), into
    /// `out` (cleared first); `out` is empty at the end of the input. Rows already read ahead
    /// come first.
    pub fn next_block(&mut self, out: &mut RowBlock) -> Result<(), DataError> {
        out.clear();
        let width = self.columns.len();
        out.width = width;
        while let Some((line, row)) = self.pending.pop_front() {
            out.values.extend_from_slice(&row);
            out.lines.push(line);
        }
        if self.recs.is_empty() && self.fast_chunk(out)? {
            return Ok(());
        }
        // Line by line: the fast path where it applies, the `csv` crate elsewhere.
        while out.len() < (1 << 16) {
            let Some((line, row)) = self.next_row_unbuffered()? else {
                break;
            };
            out.values.extend_from_slice(row);
            out.lines.push(line);
        }
        Ok(())
    }

    /// The whole lines of the next chunk by the fast path, in two halves in parallel; `false`
    /// (nothing consumed) if a line does not take it.
    fn fast_chunk(&mut self, out: &mut RowBlock) -> Result<bool, DataError> {
        self.fill(CHUNK)?;
        let avail = &view(self.bytes, &self.buf)[self.pos..self.end];
        // At most one chunk (text given as bytes holds the whole rest); its last line may end
        // without `\n` only at the end of the input.
        let rest = &avail[..avail.len().min(CHUNK)];
        let at_end = self.eof && rest.len() == avail.len();
        let len = match rest.iter().rposition(|&c| c == b'\n') {
            Some(k) if !at_end => k + 1,
            _ if at_end => rest.len(),
            _ => return Ok(false),
        };
        if len == 0 {
            return Ok(false);
        }
        let text = &rest[..len];
        let mid = text[len / 2..]
            .iter()
            .position(|&c| c == b'\n')
            .map_or(len, |k| len / 2 + k + 1);
        let (a, b) = text.split_at(mid);
        let width = self.columns.len();
        // The first half straight into `out`, the second into a side block numbered from 0 (every
        // line of a fast chunk is a row, so its first line follows the first half's rows).
        let (rows, values) = (out.len(), out.values.len());
        let h1 = &mut self.half;
        h1.clear();
        let first = self.line + 1;
        let (ok0, ok1) = join(
            || fast_lines(a, first, width, out),
            || fast_lines(b, 0, width, h1),
        );
        if !(ok0 && ok1) {
            out.lines.truncate(rows);
            out.values.truncate(values);
            return Ok(false);
        }
        let offset = first + (out.len() - rows);
        out.values.extend_from_slice(&h1.values);
        out.lines.extend(h1.lines.iter().map(|l| l + offset));
        self.line += out.len() - rows;
        self.pos += len;
        Ok(true)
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

    /// A quote left open, a byte-order mark inside the file and invisible characters in a
    /// cell: each an error on its own line, the characters written out in the message.
    #[test]
    fn open_quotes_inner_marks_and_control_bytes_are_refused_on_their_line() {
        let e = rows(
            "x,y,z\n0.1,0.2,0.3\n0.1,\"0.2,0.3\n0.1,0.2,0.3\n0.1,0.2,0.3\n",
            &["z"],
        );
        let e = e.unwrap_err();
        assert_eq!(e.line, Some(3));
        assert!(e.message.contains("quote"), "{}", e.message);
        // A closed quote is fine (a quoted header, a quoted value).
        let (_, r) = rows("\"x\",y\n\"0.5\",1\n", &["z"]).unwrap();
        assert_eq!(r, vec![(2, vec![0.5, 1.0])]);
        let e = rows("x,y\n1,2\n\u{feff}3,4\n5,6\n", &["z"]).unwrap_err();
        assert_eq!(e.line, Some(3));
        assert!(e.message.contains("byte-order mark"), "{}", e.message);
        for (cell, written) in [
            ("0\u{0}2", "0\\u{0}2"),
            ("1\u{7}", "1\\u{7}"),
            ("2\u{feff}", "2\\u{feff}"),
        ] {
            let e = rows(&format!("x,y\n1,2\n3,{cell}\n"), &["z"]).unwrap_err();
            assert_eq!(e.line, Some(3));
            assert_eq!(
                e.message,
                format!("`{written}` in column `y` is not a finite number")
            );
            assert!(!e.to_string().chars().any(|c| c.is_control()));
        }
    }

    /// Chunks of plain lines (fast path, in parallel halves) and the `csv` path agree row for
    /// row and line for line, with comments, CRLF, a BOM and a quoted header among them; an
    /// error deep in a long file names its line.
    #[test]
    fn fast_chunks_keep_rows_and_lines() {
        let n = 300_000;
        let mut plain = String::from("\u{feff}\"time_s\",z\r\n# note\n");
        let mut odd = String::from("time_s;z\n# note\n");
        for i in 0..n {
            plain += &format!("{},{}\r\n", i as f64 / 1e3, (i as f64 * 0.37).sin());
            odd += &format!("{} {}\n", i as f64 / 1e3, (i as f64 * 0.37).sin());
            if i == 200_000 {
                plain += "\n";
                odd += "\n";
            }
        }
        let read = |text: &str| {
            let mut r = RecordingReader::new(text.as_bytes(), &["z".to_string()]).unwrap();
            let mut b = RowBlock::default();
            let (mut vals, mut lines, mut blocks) = (Vec::new(), Vec::new(), 0);
            loop {
                r.next_block(&mut b).unwrap();
                if b.is_empty() {
                    break;
                }
                blocks += 1;
                vals.extend_from_slice(&b.values);
                lines.extend_from_slice(&b.lines);
            }
            assert_eq!(r.columns, ["time_s", "z"]);
            (vals, lines, blocks)
        };
        let (v1, l1, _) = read(&plain);
        let (v2, l2, _) = read(&odd);
        assert_eq!(l1.len(), n);
        assert_eq!(l1[0], 3);
        assert_eq!(l1[200_001], 200_005, "the blank line is counted");
        assert_eq!(l1, l2);
        assert_eq!(v1, v2);
        let bad = plain.replacen("250.5,", "250.5x,", 1);
        let mut r = RecordingReader::new(bad.as_bytes(), &["z".to_string()]).unwrap();
        let mut b = RowBlock::default();
        let e = loop {
            match r.next_block(&mut b) {
                Err(e) => break e,
                Ok(()) => assert!(!b.is_empty(), "no error"),
            }
        };
        assert_eq!(e.line, Some(250_500 + 4), "{e}");
        assert!(e.message.contains("`250.5x`"), "{e}");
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

    /// An empty field before the last (a missing value) is refused on its line, naming the
    /// column it leaves without a value; a trailing separator, and spaces around separators, are
    /// not empty fields.
    #[test]
    fn empty_fields_are_refused() {
        for (text, line, column) in [
            ("t,z\n0,1\n0.001,,2\n", 3, "z"),
            ("t,z\n,1\n", 2, "t"),
            ("x,y,z\n0.1,0.2,0.3\n0.1, ,0.3\n", 3, "y"),
            ("t;z\n0;1\n0.5;;1\n", 3, "z"),
            ("t,z\n0,1\n,\n", 3, "t"),
        ] {
            let e = rows(text, &["z"]).unwrap_err();
            assert_eq!(e.line, Some(line), "{text:?}: {e}");
            assert!(
                e.message.contains(&format!("column `{column}`")),
                "{text:?}: {e}"
            );
            assert!(e.help.unwrap().contains("shift"), "{text:?}");
        }
        let (_, r) = rows("t,z,\n0,1,\n0.5 , 2\n", &["z"]).unwrap();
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
