//! Diagnostics of inputs: errors in model descriptions ([`ModelError`], with the place in the
//! source text) and in other text inputs ([`DataError`], with the line), each with a hint for the
//! fix. The lowest layer: every module may use it; the crate-level [`crate::Error`] wraps these.

use std::ops::Range;

/// A problem with a model description.
///
/// `span` is a byte range into the TOML text the model was read from (when known); use
/// [`ModelError::render`] to turn it into `file:line:column` with the offending line shown.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{message}")]
pub struct ModelError {
    /// What is wrong, in one sentence.
    pub message: String,
    /// Where in the source text (bytes), if known.
    pub span: Option<Range<usize>>,
    /// How to fix it.
    pub help: Option<String>,
}

impl ModelError {
    /// An error at a place in the source.
    pub fn at(span: Option<Range<usize>>, message: impl Into<String>) -> Self {
        ModelError {
            message: message.into(),
            span,
            help: None,
        }
    }

    /// Add a hint on how to fix the problem.
    pub fn with_help(mut self, help: impl Into<String>) -> Self {
        self.help = Some(help.into());
        self
    }

    /// 1-based line and column (in characters) of the start of the span in `source`.
    pub fn line_col(&self, source: &str) -> Option<(usize, usize)> {
        self.span.as_ref().map(|s| line_col(source, s.start))
    }

    /// Render for people:
    ///
    /// ```text
    /// car.toml:12:8: error: mass must be positive, got -5 kg
    ///    |
    /// 12 | mass = -5
    ///    |        ^^
    ///    = help: ...
    /// ```
    pub fn render(&self, file: &str, source: &str) -> String {
        let mut out = String::new();
        match &self.span {
            Some(span) => {
                let (line, col) = line_col(source, span.start);
                out.push_str(&format!("{file}:{line}:{col}: error: {}\n", self.message));
                let text = source.lines().nth(line - 1).unwrap_or("");
                let width = line.to_string().len();
                let pad = " ".repeat(width);
                let line_start = source[..span.start.min(source.len())]
                    .rfind('\n')
                    .map_or(0, |i| i + 1);
                let line_end = line_start + text.len();
                let end = span.end.min(line_end).max(span.start);
                let carets = source
                    .get(span.start.min(source.len())..end)
                    .map_or(1, |s| s.chars().count())
                    .max(1);
                out.push_str(&format!("{pad} |\n{line} | {text}\n{pad} | "));
                out.push_str(&" ".repeat(col - 1));
                out.push_str(&"^".repeat(carets));
                out.push('\n');
                if let Some(h) = &self.help {
                    out.push_str(&format!("{pad} = help: {h}\n"));
                }
            }
            None => {
                out.push_str(&format!("{file}: error: {}\n", self.message));
                if let Some(h) = &self.help {
                    out.push_str(&format!("  = help: {h}\n"));
                }
            }
        }
        out
    }
}

/// 1-based line and character column of a byte offset.
pub fn line_col(source: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(source.len());
    let before = &source[..offset];
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    let col = before[line_start..].chars().count() + 1;
    (line, col)
}

impl From<toml::de::Error> for ModelError {
    fn from(e: toml::de::Error) -> Self {
        let message = e.message().trim().to_string();
        let help = if message.starts_with("unknown field") {
            Some("check the spelling; the keys this table accepts are listed above".to_string())
        } else if message.starts_with("missing field") {
            Some("add the missing key to this table".to_string())
        } else {
            None
        };
        ModelError {
            message,
            span: e.span(),
            help,
        }
    }
}

/// A problem in a text input other than a model file (a road profile, a recording, a spectrum
/// table): what is wrong, the 1-based line if known, and the fix.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}{message}", line.map(|l| format!("line {l}: ")).unwrap_or_default())]
pub struct DataError {
    /// 1-based line of the offending row, if known.
    pub line: Option<usize>,
    /// What is wrong, in one sentence.
    pub message: String,
    /// How to fix it.
    pub help: Option<String>,
}

impl DataError {
    /// An error at a line (`None`: the whole input).
    pub fn at(line: Option<usize>, message: impl Into<String>) -> Self {
        DataError {
            line,
            message: message.into(),
            help: None,
        }
    }

    /// Add a hint on how to fix the problem.
    pub fn with_help(mut self, help: impl Into<String>) -> Self {
        self.help = Some(help.into());
        self
    }

    /// A quote left open at the end of the line `line`: a numeric table has no field over
    /// several lines, and reading on would take the lines after it into one field.
    pub fn open_quote(line: Option<usize>) -> Self {
        DataError::at(line, "a quote `\"` opened on this line is not closed on it").with_help(
            "close the quote on the same line, or remove it: numbers and column names need no quotes",
        )
    }

    /// A byte-order mark at the start of the line `line`, inside the text (the one at its
    /// start is skipped).
    pub fn inner_byte_order_mark(line: Option<usize>) -> Self {
        DataError::at(
            line,
            "a byte-order mark (U+FEFF) starts this line, inside the file",
        )
        .with_help(
            "remove it: it is written at the start of a file, so two files were probably joined \
             here (remove the second one's header line too)",
        )
    }

    /// Render for people: `file:line: error: message` and the hint on its own line.
    pub fn render(&self, file: &str) -> String {
        let mut out = match self.line {
            Some(l) => format!("{file}:{l}: error: {}\n", self.message),
            None => format!("{file}: error: {}\n", self.message),
        };
        if let Some(h) = &self.help {
            out.push_str(&format!("  = help: {h}\n"));
        }
        out
    }
}

/// `text` with its invisible characters written out (`\u{0}` for a NUL, `\u{feff}` for a
/// byte-order mark, zero-width spaces), so that an error message quoting a cell shows what is in
/// the file without writing control bytes to the terminal.
pub fn shown(text: &str) -> String {
    text.chars()
        .map(
            |c| match c.is_control() || matches!(c, '\u{200b}'..='\u{200f}' | '\u{feff}') {
                true => c.escape_unicode().to_string(),
                false => c.to_string(),
            },
        )
        .collect()
}

/// A bad value of a named request field, from a layer below the studies (channel and point
/// lookup): the crate-level [`crate::Error`] turns it into `Error::Invalid` with the same parts.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{field}: {message}")]
pub struct InvalidInput {
    /// The request field (snake_case).
    pub field: String,
    /// What is wrong with it.
    pub message: String,
    /// How to fix it.
    pub help: Option<String>,
}

impl InvalidInput {
    /// A bad value of `field`.
    pub fn new(field: impl Into<String>, message: impl Into<String>) -> Self {
        InvalidInput {
            field: field.into(),
            message: message.into(),
            help: None,
        }
    }

    /// Add the fix.
    pub fn with_help(mut self, help: impl Into<String>) -> Self {
        self.help = Some(help.into());
        self
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_and_column_are_one_based_and_count_characters() {
        let src = "a = 1\nbé = \"x\"\n";
        assert_eq!(line_col(src, 0), (1, 1));
        let off = src.find('=').unwrap();
        assert_eq!(line_col(src, off), (1, 3));
        let off = src.rfind('=').unwrap();
        assert_eq!(line_col(src, off), (2, 4));
    }

    #[test]
    fn render_points_at_the_value() {
        let src = "[x]\nmass = -5\n";
        let start = src.find("-5").unwrap();
        let e = ModelError::at(Some(start..start + 2), "mass must be positive").with_help("fix it");
        let r = e.render("car.toml", src);
        assert!(
            r.starts_with("car.toml:2:8: error: mass must be positive\n"),
            "{r}"
        );
        assert!(r.contains("2 | mass = -5\n  |        ^^\n"), "{r}");
        assert!(r.contains("= help: fix it"), "{r}");
    }

    /// A span that starts past the visible line (at the `\r` of a CRLF ending, which
    /// `str::lines` strips) renders one caret instead of panicking (found by `jounce-fuzz model`).
    #[test]
    fn render_of_a_span_at_a_line_ending() {
        let src = "a = 1\r\nb = 2\r\n";
        let at = src.find('\r').unwrap();
        let e = ModelError::at(Some(at..at + 2), "here");
        let r = e.render("f.toml", src);
        assert!(r.starts_with("f.toml:1:6: error: here\n"), "{r}");
        assert!(r.contains("1 | a = 1\n  |      ^\n"), "{r}");
    }
}
