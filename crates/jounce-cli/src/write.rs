//! One writer per format for every study result: a [`jounce::study::Table`] as an aligned
//! terminal table or CSV, a whole result as JSON; and library errors rendered for the terminal
//! with the CLI's flag names.
#![allow(dead_code)] // used by the commands as they move onto the library's studies

use jounce::study::{Table, Values};

use crate::io::{csv_string, CliError};

/// The result as pretty JSON (one trailing newline).
pub fn json(v: &impl serde::Serialize) -> Result<String, CliError> {
    serde_json::to_string_pretty(v)
        .map(|s| s + "\n")
        .map_err(|e| CliError::new(format!("error: cannot format JSON: {e}")))
}

/// The table as CSV: its column names as the header, full-precision values.
pub fn csv(t: &Table) -> Result<String, CliError> {
    let header: Vec<String> = t.columns.iter().map(|c| c.name.clone()).collect();
    let rows: Vec<Vec<String>> = (0..t.n_rows())
        .map(|i| t.columns.iter().map(|c| c.csv_cell(i)).collect())
        .collect();
    csv_string(&header, &rows)
}

/// The table aligned for people: labels (with units) as the header, text columns left-aligned,
/// numbers right-aligned in each column's display format.
pub fn text(t: &Table) -> String {
    let header: Vec<String> = t
        .columns
        .iter()
        .map(|c| {
            let carries_unit = c.label.ends_with(&format!(" {}", c.unit))
                || c.label.contains(&format!("({})", c.unit))
                || c.label.contains(&format!("[{}]", c.unit));
            if c.unit.is_empty() || carries_unit {
                c.label.clone()
            } else {
                format!("{} {}", c.label, c.unit)
            }
        })
        .collect();
    let hdr: Vec<&str> = header.iter().map(String::as_str).collect();
    let left: Vec<usize> = t
        .columns
        .iter()
        .enumerate()
        .filter(|(_, c)| matches!(c.values, Values::Text(_)))
        .map(|(i, _)| i)
        .collect();
    let mut out = crate::io::Table::new(&hdr, &left);
    for i in 0..t.n_rows() {
        out.row(t.columns.iter().map(|c| c.cell(i)).collect());
    }
    out.render()
}

/// A library error for the terminal. `source` names the input (file, preset) for messages
/// without their own place; `flag` maps a request field (`speed`) to the CLI's argument
/// (`--speed`); fields it does not know are shown as `--field` with `_` as `-`.
pub fn error(e: &jounce::Error, source: &str, flag: &dyn Fn(&str) -> Option<String>) -> CliError {
    let flag_of =
        |field: &str| flag(field).unwrap_or_else(|| format!("--{}", field.replace('_', "-")));
    let mut s = match e {
        jounce::Error::Invalid {
            field,
            message,
            help,
        } => {
            let mut s = format!("error: {}: {message}\n", flag_of(field));
            if let Some(h) = help {
                s.push_str(&format!("  = help: {h}\n"));
            }
            s
        }
        jounce::Error::Data(d) => d.render(source),
        jounce::Error::Context {
            context,
            source: inner,
        } => {
            let inner = error(inner, source, flag);
            let text = inner.0.trim_start_matches("error: ");
            format!("{source}: error: {context}: {text}\n")
        }
        other => {
            let mut s = format!("{source}: error: {other}\n");
            if let Some(h) = other.help() {
                s.push_str(&format!("  = help: {h}\n"));
            }
            s
        }
    };
    if s.ends_with('\n') {
        s.pop();
    }
    CliError(s)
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
    fn invalid_fields_get_the_flag_name() {
        let e = jounce::Error::invalid_with_help("settling_band", "must be positive", "use 0.02");
        let r = error(&e, "quarter-car", &|_| None);
        assert_eq!(
            r.0,
            "error: --settling-band: must be positive\n  = help: use 0.02"
        );
    }
}
