//! One writer per format for every study result: a [`jounce::study::Table`] as an aligned
//! terminal table or CSV, a whole result as JSON; library errors rendered for the terminal with
//! the CLI's flag names; hand-made terminal tables; a progress bar.

use std::path::Path;

use jounce::study::{Table, Tabular, Values};
use serde::Serialize;

use crate::io::CliError;
use crate::Format;

/// The result as JSON, pretty or on one line, with a trailing newline; `sorted`: object keys in
/// sorted order (serde_json without `preserve_order` sorts a value's keys), else in the fields'
/// order (presets and `sweep-speed` have always been written so).
pub fn json(v: &impl Serialize, pretty: bool, sorted: bool) -> Result<String, CliError> {
    let err = |e: serde_json::Error| CliError::new(format!("error: cannot format JSON: {e}"));
    let s = match (sorted, pretty) {
        (true, _) => return json(&serde_json::to_value(v).map_err(err)?, pretty, false),
        (false, true) => serde_json::to_string_pretty(v),
        (false, false) => serde_json::to_string(v),
    };
    Ok(s.map_err(err)? + "\n")
}

impl crate::Output {
    /// The result to `--out` or standard output (`input`: the model file, never overwritten):
    /// JSON of the whole (`pretty` or on one line), CSV of its main table, or `table` (the text
    /// for people, given the result's tables).
    pub fn write<R: Serialize + Tabular>(
        &self,
        r: &R,
        pretty: bool,
        input: Option<&Path>,
        table: impl FnOnce(&[Table]) -> String,
    ) -> Result<(), CliError> {
        let text = match self.format {
            Format::Json => json(r, pretty, true)?,
            Format::Csv => csv(&r.tables()[0])?,
            Format::Table => table(&r.tables()),
        };
        crate::io::write_output(self.out.as_deref(), &text, input)
    }
}

/// The table's description, a blank line, the table.
pub fn described(t: &Table) -> String {
    format!("{}\n\n{}", t.description, text(t))
}

/// The table as CSV: its column names as the header, full-precision values.
///
/// Cell by cell through one reused buffer (the text of every cell's
/// [`Column::csv_cell`](jounce::study::table::Column::csv_cell), quoted by the `csv` crate):
/// `modes` of a 2,000-DOF model writes 4 million cells, and a `String` per cell plus a vector
/// per row cost more than the formatting.
pub fn csv(t: &Table) -> Result<String, CliError> {
    let err = |e: csv::Error| CliError::new(format!("error: cannot format CSV: {e}"));
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(t.columns.iter().map(|c| c.name.as_str()))
        .map_err(err)?;
    let mut cell = String::new();
    for i in 0..t.n_rows() {
        for c in &t.columns {
            cell.clear();
            c.write_csv_cell(i, &mut cell);
            w.write_field(&cell).map_err(err)?;
        }
        w.write_record(None::<&[u8]>).map_err(err)?;
    }
    let bytes = w
        .into_inner()
        .map_err(|e| CliError::new(format!("error: cannot format CSV: {e}")))?;
    // Every field was a `str`: the bytes are UTF-8.
    String::from_utf8(bytes).map_err(|e| CliError::new(format!("error: cannot format CSV: {e}")))
}

/// The table aligned for people: labels (with units) as the header, text columns left-aligned,
/// numbers right-aligned in each column's display format.
pub fn text(t: &Table) -> String {
    text_with(t, |_, _, cell| cell)
}

/// [`text`] with the cells passed through `cell(column name, row, text)`.
pub fn text_with(t: &Table, cell: impl Fn(&str, usize, String) -> String) -> String {
    let header: Vec<String> = (t.columns.iter())
        .map(|c| {
            let (l, u) = (&c.label, &c.unit);
            let carries_unit = l.ends_with(&format!(" {u}"))
                || l.contains(&format!("({u})"))
                || l.contains(&format!("[{u}]"));
            match u.is_empty() || carries_unit {
                true => l.clone(),
                false => format!("{l} {u}"),
            }
        })
        .collect();
    let hdr: Vec<&str> = header.iter().map(String::as_str).collect();
    let left: Vec<usize> = (0..t.columns.len())
        .filter(|&k| matches!(t.columns[k].values, Values::Text(_)))
        .collect();
    let (cell, mut out) = (&cell, crate::io::Table::new(&hdr, &left));
    let row = |i| t.columns.iter().map(move |c| cell(&c.name, i, c.cell(i)));
    (0..t.n_rows()).for_each(|i| out.row(row(i).collect()));
    out.render()
}

/// A hand-made terminal table: `header` with its cells separated by `|`, the columns in `left`
/// left-aligned.
pub fn table(header: &str, left: &[usize], rows: impl IntoIterator<Item = Vec<String>>) -> String {
    let mut t = crate::io::Table::new(&header.split('|').collect::<Vec<_>>(), left);
    rows.into_iter().for_each(|r| t.row(r));
    t.render()
}

/// `work` with a progress bar on standard error (this `indicatif` template, `len` steps) when
/// `show` and standard error is a terminal; `work` gets the function that sets the position.
pub fn with_progress<T>(
    show: bool,
    len: u64,
    tpl: &str,
    work: impl FnOnce(&dyn Fn(u64)) -> T,
) -> T {
    use indicatif::{ProgressBar, ProgressStyle};
    let style = ProgressStyle::with_template(tpl).unwrap_or_else(|_| ProgressStyle::default_bar());
    let bar = (show && std::io::IsTerminal::is_terminal(&std::io::stderr()))
        .then(|| ProgressBar::new(len).with_style(style));
    let result = work(&|n| bar.iter().for_each(|b| b.set_position(n)));
    bar.iter().for_each(ProgressBar::finish_and_clear);
    result
}

/// A library error for the terminal. `source` names the input (file, preset) of messages
/// without a place of their own (`None`: the message stands alone as `error: …`); `flags` maps
/// request fields to this command's flags (`("outputs", "--output")`; a field mapped to `""` is
/// shown without one); other fields show as `--field` with `_` as `-`.
pub fn fail(e: &jounce::Error, source: Option<&str>, flags: &[(&str, &str)]) -> CliError {
    let flag = |f: &str| {
        flags
            .iter()
            .find(|(k, _)| *k == f)
            .map(|(_, v)| v.to_string())
    };
    error(e, source.unwrap_or(""), &flag)
}

/// [`fail`] with the flags as a function and `""` for no source.
pub fn error(e: &jounce::Error, source: &str, flag: &dyn Fn(&str) -> Option<String>) -> CliError {
    let help = |h: Option<&str>| h.map_or(String::new(), |h| format!("\n  = help: {h}"));
    let flag_of = |f: &str| flag(f).unwrap_or_else(|| format!("--{}", f.replace('_', "-")));
    CliError(match (e, source) {
        (jounce::Error::Invalid { field, message, .. }, _) => match flag_of(field).as_str() {
            "" => format!("error: {message}{}", help(e.help())),
            f => format!("error: {f}: {message}{}", help(e.help())),
        },
        (_, "") => format!("error: {e}{}", help(e.help())),
        (jounce::Error::Data(d), _) => d.render(source).trim_end().to_string(),
        (
            jounce::Error::Context {
                context,
                source: inner,
            },
            _,
        ) => {
            let inner = error(inner, source, flag);
            let text = inner.0.trim_start_matches("error: ");
            format!("{source}: error: {context}: {text}")
        }
        (other, _) => format!("{source}: error: {other}{}", help(other.help())),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use jounce::study::Display;

    #[test]
    fn csv_and_text_of_a_table() {
        let t = Table::new("t", "test")
            .text("name", "name", vec!["a".into(), "bb".into()])
            .real("f_hz", "f", "Hz", Display::Fixed(2), vec![1.0, 12.345]);
        assert_eq!(csv(&t).unwrap(), "name,f_hz\na,1\nbb,12.345\n");
        assert_eq!(
            text(&t),
            "name   f Hz\n----  -----\na      1.00\nbb    12.35\n"
        );
    }

    #[test]
    fn json_keys_are_sorted() {
        #[derive(Serialize)]
        struct S {
            b: u8,
            a: u8,
        }
        assert_eq!(
            json(&S { b: 1, a: 2 }, false, true).unwrap(),
            "{\"a\":2,\"b\":1}\n"
        );
    }

    #[test]
    fn library_errors_with_and_without_a_source_or_flag() {
        let e = jounce::Error::invalid_with_help("settling_band", "must be positive", "use 0.02");
        assert_eq!(
            fail(&e, Some("quarter-car"), &[]).0,
            "error: --settling-band: must be positive\n  = help: use 0.02"
        );
        let e = jounce::Error::invalid("speed", "must be positive");
        assert_eq!(fail(&e, None, &[]).0, "error: --speed: must be positive");
        let e = jounce::Error::invalid("outputs", "no channel `x`");
        assert_eq!(
            fail(&e, None, &[("outputs", "--output")]).0,
            "error: --output: no channel `x`"
        );
        let e = jounce::Error::invalid_with_help("element", "no element `x`", "elements: a, b");
        assert_eq!(
            fail(&e, None, &[("element", "")]).0,
            "error: no element `x`\n  = help: elements: a, b"
        );
        let e = jounce::Error::Data(jounce::DataError::at(Some(3), "`abc` is not a number"));
        assert_eq!(
            fail(&e, Some("p.csv"), &[]).0,
            "p.csv:3: error: `abc` is not a number"
        );
        let e: jounce::Error =
            jounce::road::RoadError::from(jounce::road::psd::PsdError("unknown".into())).into();
        assert_eq!(fail(&e, None, &[]).0, "error: unknown");
        assert_eq!(fail(&e, Some("car"), &[]).0, "car: error: unknown");
    }
}
