//! Reading models (file or preset), rendering errors for people, writing outputs atomically.

use std::fmt;
use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

use jounce::model::presets;
use jounce::Model;

/// An error for the terminal: already rendered text.
#[derive(Debug)]
pub struct CliError(pub String);

impl fmt::Display for CliError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.0.trim_end())
    }
}

impl CliError {
    pub fn new(msg: impl Into<String>) -> Self {
        CliError(msg.into())
    }
}

/// A model together with where it came from.
pub struct LoadedModel {
    pub model: Model,
    /// Path of the file, if it came from one (never overwritten).
    pub path: Option<PathBuf>,
}

/// For frequency-domain commands: say on stderr that a nonlinear model is analysed through its
/// linearisation about the static equilibrium (stdout formats stay unchanged).
pub fn note_linearised(arg: &str, model: &Model) {
    if model.is_nonlinear() {
        let laws: Vec<String> = model
            .elements()
            .iter()
            .filter(|e| !e.law.is_linear())
            .map(|e| format!("{} ({})", e.name, e.law.describe()))
            .collect();
        eprintln!(
            "{arg}: note: nonlinear elements {}; this analysis uses the linearisation about the static equilibrium (`jounce simulate` evaluates the laws)",
            laws.join(", ")
        );
    }
}

/// Resolve MODEL: an existing file path, else a preset name.
pub fn load_model(arg: &str) -> Result<LoadedModel, CliError> {
    let path = Path::new(arg);
    if path.is_file() {
        let src = fs::read_to_string(path)
            .map_err(|e| CliError::new(format!("{arg}: error: cannot read the model file: {e}")))?;
        let mut model = Model::from_toml(&src).map_err(|e| CliError(e.render(arg, &src)))?;
        if model.name().is_empty() {
            let stem = path
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default();
            model = model.with_name(stem);
        }
        return Ok(LoadedModel {
            model,
            path: Some(path.to_path_buf()),
        });
    }
    if let Some(result) = presets::load(arg) {
        let src = presets::source(arg).unwrap_or_default();
        let model = result.map_err(|e| CliError(e.render(&format!("preset:{arg}"), src)))?;
        return Ok(LoadedModel { model, path: None });
    }
    let hint = if path.exists() {
        format!("{arg}: error: this is not a regular file")
    } else if arg.ends_with(".toml") || arg.contains('/') {
        format!("{arg}: error: no such file")
    } else {
        format!(
            "{arg}: error: no model file or preset of that name\n  = help: presets: {}",
            presets::names().join(", ")
        )
    };
    Err(CliError(hint))
}

/// Write `content` to `out` atomically (temporary file in the same folder, then rename), or to
/// stdout when `out` is `None`. Refuses to overwrite the model file that was read.
pub fn write_output(
    out: Option<&Path>,
    content: &str,
    input: Option<&Path>,
) -> Result<(), CliError> {
    let Some(out) = out else {
        let mut stdout = std::io::stdout().lock();
        return match stdout
            .write_all(content.as_bytes())
            .and_then(|()| stdout.flush())
        {
            Ok(()) => Ok(()),
            // A closed pipe (e.g. `| head`) is not an error worth reporting.
            Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
            Err(e) => Err(CliError::new(format!(
                "error: cannot write to standard output: {e}"
            ))),
        };
    };
    write_atomically(out, input, |tmp| {
        let mut f = fs::File::create(tmp).map_err(|e| e.to_string())?;
        f.write_all(content.as_bytes()).map_err(|e| e.to_string())?;
        f.sync_all().map_err(|e| e.to_string())
    })
}

/// Create `out` atomically ([`jounce_io::write_atomically`]): refuses to overwrite the model
/// file that was read and any file named by another argument of the command line; writes
/// through a symbolic link to its target; removes the temporary file on failure and on
/// SIGINT/SIGTERM/SIGHUP.
pub fn write_atomically(
    out: &Path,
    input: Option<&Path>,
    write: impl FnOnce(&Path) -> Result<(), String>,
) -> Result<(), CliError> {
    let args: Vec<std::ffi::OsString> = std::env::args_os().skip(1).collect();
    jounce_io::write_atomically(out, input, &args, write).map_err(|e| CliError(e.0))?;
    // Every file a command writes is named on standard error, so that standard output stays
    // the result alone (a pipe gets the data, the terminal both).
    eprintln!("wrote {}", out.display());
    Ok(())
}

/// The command line with every value that looks like a negative number (`--speed -20m/s`,
/// `--range -0.1..0.1`) joined to its option (`--speed=-20m/s`), so that clap hands it to the
/// command, whose checks then say what is wrong with it (clap would read `-2…` as a flag and
/// suggest `-- -2`, which does not work for an option's value).
pub fn negative_values(
    cmd: &clap::Command,
    args: impl IntoIterator<Item = std::ffi::OsString>,
) -> Vec<std::ffi::OsString> {
    let args: Vec<std::ffi::OsString> = args.into_iter().collect();
    let mut out: Vec<std::ffi::OsString> = Vec::with_capacity(args.len());
    let mut sub = cmd;
    let mut i = 0;
    while i < args.len() {
        let a = args[i].to_string_lossy().into_owned();
        if let Some(s) = sub.find_subcommand(&a) {
            sub = s;
        }
        let next = args.get(i + 1).map(|n| n.to_string_lossy().into_owned());
        let negative = next.as_deref().is_some_and(|n| {
            let mut c = n.chars();
            c.next() == Some('-') && c.next().is_some_and(|d| d.is_ascii_digit() || d == '.')
        });
        let takes_value = a.strip_prefix("--").is_some_and(|long| {
            !long.contains('=')
                && sub
                    .get_arguments()
                    .any(|arg| arg.get_long() == Some(long) && arg.get_action().takes_values())
        });
        if negative && takes_value {
            out.push(format!("{a}={}", next.unwrap_or_default()).into());
            i += 2;
            continue;
        }
        out.push(args[i].clone());
        i += 1;
    }
    out
}

/// A plain text table with right-aligned numeric columns.
pub struct Table {
    header: Vec<String>,
    rows: Vec<Vec<String>>,
    left: Vec<bool>,
}

impl Table {
    pub fn new(header: &[&str], left_aligned: &[usize]) -> Self {
        Table {
            header: header.iter().map(|s| s.to_string()).collect(),
            rows: Vec::new(),
            left: (0..header.len())
                .map(|i| left_aligned.contains(&i))
                .collect(),
        }
    }

    pub fn row(&mut self, cells: Vec<String>) {
        self.rows.push(cells);
    }

    pub fn render(&self) -> String {
        let ncol = self.header.len();
        let mut width = vec![0; ncol];
        for r in std::iter::once(&self.header).chain(&self.rows) {
            for (i, c) in r.iter().enumerate().take(ncol) {
                width[i] = width[i].max(c.chars().count());
            }
        }
        let mut out = String::new();
        let line = |r: &Vec<String>, out: &mut String| {
            let cells: Vec<String> = (0..ncol)
                .map(|i| {
                    let c = r.get(i).map_or("", |s| s.as_str());
                    let pad = width[i] - c.chars().count();
                    if self.left[i] {
                        format!("{c}{}", " ".repeat(pad))
                    } else {
                        format!("{}{c}", " ".repeat(pad))
                    }
                })
                .collect();
            out.push_str(cells.join("  ").trim_end());
            out.push('\n');
        };
        line(&self.header, &mut out);
        let rule: Vec<String> = width.iter().map(|w| "-".repeat(*w)).collect();
        out.push_str(&rule.join("  "));
        out.push('\n');
        for r in &self.rows {
            line(r, &mut out);
        }
        out
    }
}

/// The text of an input file, with the CLI's message if it cannot be read (a file that is not
/// UTF-8 is located: line and column of the first invalid byte).
pub fn read_text(path: &Path) -> Result<String, CliError> {
    let bytes = fs::read(path)
        .map_err(|e| CliError::new(format!("{}: error: cannot read: {e}", path.display())))?;
    String::from_utf8(bytes).map_err(|e| {
        let good = &e.as_bytes()[..e.utf8_error().valid_up_to()];
        let line = good.iter().filter(|&&b| b == b'\n').count() + 1;
        let col = good.len() - good.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1) + 1;
        CliError::new(format!(
            "{}:{line}:{col}: error: the file is not UTF-8 text (invalid byte 0x{:02x})\n  = help: save it as UTF-8 (or plain ASCII)",
            path.display(),
            e.as_bytes()[good.len()]
        ))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn negative_looking_values_are_joined_to_their_option() {
        let cmd = clap::Command::new("j").subcommand(
            clap::Command::new("sim")
                .arg(clap::Arg::new("speed").long("speed"))
                .arg(
                    clap::Arg::new("quiet")
                        .long("quiet")
                        .action(clap::ArgAction::SetTrue),
                ),
        );
        let args = |v: &[&str]| -> Vec<std::ffi::OsString> { v.iter().map(|s| s.into()).collect() };
        assert_eq!(
            negative_values(&cmd, args(&["j", "sim", "--speed", "-20m/s", "--quiet"])),
            args(&["j", "sim", "--speed=-20m/s", "--quiet"])
        );
        // A flag without a value and a non-numeric value are left alone.
        assert_eq!(
            negative_values(&cmd, args(&["j", "sim", "--quiet", "-2", "--speed", "-x"])),
            args(&["j", "sim", "--quiet", "-2", "--speed", "-x"])
        );
    }
}
