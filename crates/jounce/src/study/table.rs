//! The one result shape every study can produce: a [`Table`] of named, unit-carrying columns with
//! metadata. Front ends write any table with one writer per format (terminal table, CSV, JSON,
//! Parquet, plot) instead of one hand-written writer per command.

use serde::Serialize;

/// How a real column reads best for people (terminal tables, reports). CSV and JSON always carry
/// the full-precision value.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Display {
    /// Shortest representation that round-trips (`{}`).
    #[default]
    Plain,
    /// Fixed number of decimals.
    Fixed(usize),
    /// For quantities that span decades (PSDs, gains): `d + 1` significant digits, as plain
    /// decimals from 0.001 to 999 999 and in scientific notation beyond (`3.2100e-7`), never
    /// `1.0082e0`.
    Sci(usize),
    /// This many significant digits, switching to scientific notation far from 1.
    Significant(usize),
}

impl Display {
    /// Format one value.
    pub fn format(self, v: f64) -> String {
        if !v.is_finite() {
            return format!("{v}");
        }
        match self {
            Display::Plain => format!("{v}"),
            Display::Fixed(d) => format!("{v:.d$}"),
            Display::Sci(d) => Display::Significant(d + 1).format(v),
            Display::Significant(d) => {
                let d = d.max(1);
                if v == 0.0 {
                    return "0".into();
                }
                let e = v.abs().log10().floor() as i32;
                if (-3..6).contains(&e) {
                    let decimals = (d as i32 - 1 - e).max(0) as usize;
                    format!("{v:.decimals$}")
                } else {
                    format!("{v:.*e}", d - 1)
                }
            }
        }
    }
}

/// The values of one column.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum Values {
    /// Real numbers in the column's unit.
    Real(Vec<f64>),
    /// Real numbers that may be absent (written as an empty CSV cell, JSON `null`).
    Optional(Vec<Option<f64>>),
    /// Counts and indices.
    Integer(Vec<i64>),
    /// Labels.
    Text(Vec<String>),
}

impl Values {
    /// Number of rows.
    pub fn len(&self) -> usize {
        match self {
            Values::Real(v) => v.len(),
            Values::Optional(v) => v.len(),
            Values::Integer(v) => v.len(),
            Values::Text(v) => v.len(),
        }
    }

    /// No rows.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// One column: its name (as written in CSV headers, with the unit in it, e.g. `frequency_hz`),
/// its unit on its own (`Hz`, `m/s²`, empty for a dimensionless or text column), a label for
/// people, and the values.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Column {
    /// Machine name (CSV header, JSON key), units in it.
    pub name: String,
    /// Label for people (terminal table header, plot legend).
    pub label: String,
    /// Unit in SI (`""` when dimensionless or text).
    pub unit: String,
    /// How to show a real value.
    #[serde(skip)]
    pub display: Display,
    /// The values.
    pub values: Values,
}

impl Column {
    /// The cell text of row `i` for people (uses [`Column::display`]).
    pub fn cell(&self, i: usize) -> String {
        match &self.values {
            Values::Real(v) => self.display.format(v[i]),
            Values::Optional(v) => v[i].map_or("-".into(), |x| self.display.format(x)),
            Values::Integer(v) => v[i].to_string(),
            Values::Text(v) => v[i].clone(),
        }
    }

    /// The cell text of row `i` for CSV (full precision, empty when absent; see [`csv_real`]).
    pub fn csv_cell(&self, i: usize) -> String {
        let mut s = String::new();
        self.write_csv_cell(i, &mut s);
        s
    }

    /// [`Column::csv_cell`] appended to `out` (a large table's CSV without a string per cell).
    pub fn write_csv_cell(&self, i: usize, out: &mut String) {
        use std::fmt::Write;
        match &self.values {
            Values::Real(v) => write_csv_real(v[i], out),
            Values::Optional(v) => {
                if let Some(x) = v[i] {
                    write_csv_real(x, out)
                }
            }
            Values::Integer(v) => write!(out, "{}", v[i]).expect("a String takes any text"),
            Values::Text(v) => out.push_str(&v[i]),
        }
    }

    /// Real values (absent ones as NaN), for plots; `None` for text columns.
    pub fn reals(&self) -> Option<Vec<f64>> {
        match &self.values {
            Values::Real(v) => Some(v.clone()),
            Values::Optional(v) => Some(v.iter().map(|x| x.unwrap_or(f64::NAN)).collect()),
            Values::Integer(v) => Some(v.iter().map(|&x| x as f64).collect()),
            Values::Text(_) => None,
        }
    }
}

/// One metadata value of a table (model name, method, inputs, notes).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum Meta {
    /// A label.
    Text(String),
    /// A number in SI units.
    Real(f64),
    /// A flag.
    Flag(bool),
}

/// How a table would be plotted: which column is x, which are y, and the axis scales.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlotHint {
    /// The column on the x axis.
    pub x: String,
    /// The columns on the y axis (one curve each).
    pub y: Vec<String>,
    /// Logarithmic x axis.
    pub log_x: bool,
    /// Logarithmic y axis.
    pub log_y: bool,
}

/// A table of named, unit-carrying columns plus metadata: the result shape of every study.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Table {
    /// Short machine name (`modes`, `frf`, `statistics`); file stem when a front end writes
    /// several tables.
    pub name: String,
    /// One sentence for people: what was computed, with which method and inputs.
    pub description: String,
    /// The columns, all of the same length.
    pub columns: Vec<Column>,
    /// Metadata: model, method, inputs, notes (in insertion order).
    pub meta: Vec<(String, Meta)>,
    /// How to plot it, when a plot makes sense.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub plot: Option<PlotHint>,
}

impl Table {
    /// An empty table.
    pub fn new(name: impl Into<String>, description: impl Into<String>) -> Self {
        Table {
            name: name.into(),
            description: description.into(),
            columns: Vec::new(),
            meta: Vec::new(),
            plot: None,
        }
    }

    fn push(
        mut self,
        name: &str,
        label: &str,
        unit: &str,
        display: Display,
        values: Values,
    ) -> Self {
        debug_assert!(
            self.columns.is_empty() || self.columns[0].values.len() == values.len(),
            "column `{name}` has {} rows, the table {}",
            values.len(),
            self.n_rows()
        );
        self.columns.push(Column {
            name: name.into(),
            label: label.into(),
            unit: unit.into(),
            display,
            values,
        });
        self
    }

    /// Add a real column.
    pub fn real(self, name: &str, label: &str, unit: &str, display: Display, v: Vec<f64>) -> Self {
        self.push(name, label, unit, display, Values::Real(v))
    }

    /// Add a real column whose values may be absent.
    pub fn optional(
        self,
        name: &str,
        label: &str,
        unit: &str,
        display: Display,
        v: Vec<Option<f64>>,
    ) -> Self {
        self.push(name, label, unit, display, Values::Optional(v))
    }

    /// Add an integer column.
    pub fn integer(self, name: &str, label: &str, v: Vec<i64>) -> Self {
        self.push(name, label, "", Display::Plain, Values::Integer(v))
    }

    /// Add a text column.
    pub fn text(self, name: &str, label: &str, v: Vec<String>) -> Self {
        self.push(name, label, "", Display::Plain, Values::Text(v))
    }

    /// Add a metadata entry.
    pub fn with_meta(mut self, key: &str, value: Meta) -> Self {
        self.meta.push((key.into(), value));
        self
    }

    /// Say how to plot it.
    pub fn with_plot(mut self, plot: PlotHint) -> Self {
        self.plot = Some(plot);
        self
    }

    /// Number of rows.
    pub fn n_rows(&self) -> usize {
        self.columns.first().map_or(0, |c| c.values.len())
    }

    /// The column of that name.
    pub fn column(&self, name: &str) -> Option<&Column> {
        self.columns.iter().find(|c| c.name == name)
    }

    /// The metadata value of that key.
    pub fn meta(&self, key: &str) -> Option<&Meta> {
        self.meta.iter().find(|(k, _)| k == key).map(|(_, v)| v)
    }
}

/// A study result that can be shown as tables (every result also serialises as a whole to JSON).
pub trait Tabular {
    /// The result as one or more tables (the first is the main one: what `--format csv` writes).
    fn tables(&self) -> Vec<Table>;
}

/// A real number for CSV: the shortest text that reads back as the same `f64` (nothing is lost),
/// in plain decimals for magnitudes 1e-4 … 1e15 and in scientific notation outside them, so a PSD
/// of 1.34e-8 is written `1.3416597634266836e-8`, not `0.000000013416597634266836`.
pub fn csv_real(x: f64) -> String {
    let mut s = String::new();
    write_csv_real(x, &mut s);
    s
}

/// [`csv_real`] appended to `out`.
pub fn write_csv_real(x: f64, out: &mut String) {
    use std::fmt::Write;
    let a = x.abs();
    let r = if a == 0.0 || !x.is_finite() || (1e-4..1e15).contains(&a) {
        write!(out, "{x}")
    } else {
        write!(out, "{x:e}")
    };
    r.expect("a String takes any text");
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_reals_read_back_exactly_and_stay_short() {
        for x in [
            1.3416597634266836e-8,
            -2.5e-300,
            6.02214076e23,
            0.1 + 0.2,
            1e-4,
            9.999999999999999e-5,
            1e15,
            123.456,
            -0.0,
            f64::MIN_POSITIVE,
            f64::MAX,
        ] {
            let s = csv_real(x);
            assert_eq!(s.parse::<f64>().unwrap().to_bits(), x.to_bits(), "{s}");
            assert!(s.len() <= 24, "{s}");
        }
        assert_eq!(csv_real(1.3416597634266836e-8), "1.3416597634266836e-8");
        assert_eq!(csv_real(2.5e-5), "2.5e-5");
        assert_eq!(csv_real(0.00025), "0.00025");
        assert_eq!(csv_real(2e20), "2e20");
        assert_eq!(csv_real(f64::NAN), "NaN");
    }

    #[test]
    fn significant_digits_read_well() {
        assert_eq!(Display::Significant(4).format(1.00823), "1.008");
        assert_eq!(Display::Significant(3).format(1234.6), "1235");
        assert_eq!(Display::Significant(3).format(0.012345), "0.0123");
        assert_eq!(Display::Significant(3).format(1.5e-7), "1.50e-7");
        assert_eq!(Display::Significant(3).format(0.0), "0");
        assert_eq!(Display::Fixed(2).format(f64::NAN), "NaN");
        // Quantities spanning decades: decimals near 1, scientific far from it, never `e0`.
        assert_eq!(Display::Sci(4).format(1.0082), "1.0082");
        assert_eq!(Display::Sci(3).format(3.21e-7), "3.210e-7");
        assert_eq!(Display::Sci(3).format(0.0125), "0.01250");
        assert_eq!(Display::Sci(2).format(2.5e7), "2.50e7");
    }

    #[test]
    fn cells_and_absent_values() {
        let t = Table::new("t", "test")
            .real("f_hz", "f", "Hz", Display::Fixed(1), vec![1.0, 2.26])
            .optional("z", "ζ", "", Display::Fixed(2), vec![Some(0.5), None]);
        assert_eq!(t.n_rows(), 2);
        assert_eq!(t.columns[0].cell(1), "2.3");
        assert_eq!(t.columns[0].csv_cell(1), "2.26");
        assert_eq!(t.columns[1].cell(1), "-");
        assert_eq!(t.columns[1].csv_cell(1), "");
        assert!(t.column("f_hz").unwrap().reals().unwrap()[1] == 2.26);
    }
}
