//! `jounce report`: the ride report of a model ([`jounce::study::report`]) rendered by
//! `jounce-report` into a folder: written into a hidden temporary folder next to it, then
//! renamed into place, so an error leaves no partial report and an existing report is replaced
//! only after success; a folder that is not a previous report (no marker file) is never touched.

use std::path::{Path, PathBuf};
use std::time::Instant;

use clap::Args;
use jounce::study::report::{Progress, ReportRequest};
use jounce::units::{parse_quantity, Dimension};

use crate::io::CliError;
use crate::write;

/// The file that marks a folder as a jounce report (the only kind `--out` replaces).
pub const MARKER: &str = ".jounce-report";
const MARKER_TEXT: &str =
    "This folder is a report written by `jounce report`; a new report at this path replaces it.\n";

#[derive(Args)]
pub struct ReportArgs {
    /// Model file or preset name.
    #[arg(default_value = "full-car-10dof")]
    pub model: String,
    /// Random road spectrum: iso8608:A…H, sayers:…, wong:…, table:FILE.
    #[arg(long, default_value = "iso8608:C")]
    pub road: String,
    /// Speeds, comma-separated; a unit written once at the end applies to every value.
    #[arg(long, default_value = "40,60,80,100,120km/h")]
    pub speeds: String,
    /// Folder of the report (created; a previous report there is replaced after success).
    #[arg(long, default_value = "jounce-report")]
    pub out: PathBuf,
    /// Open index.html in the default browser when done.
    #[arg(long)]
    pub open: bool,
}

/// `40,60,80km/h` → m/s; a value without a unit takes the unit of the last value.
pub fn parse_speeds(text: &str) -> Result<Vec<f64>, CliError> {
    let items: Vec<&str> = text.split(',').map(str::trim).collect();
    let last = items.last().copied().unwrap_or("");
    let unit = last.trim_start_matches(|c: char| c.is_ascii_digit() || ".+-eE".contains(c));
    let fail = |m: String| {
        CliError::new(format!(
            "error: --speeds: {m}\n  = help: e.g. --speeds 40,60,80,100,120km/h"
        ))
    };
    let mut out = Vec::new();
    for it in items {
        if it.is_empty() {
            return Err(fail("an empty value in the list".into()));
        }
        let numeric = it
            .chars()
            .all(|c| c.is_ascii_digit() || ".+-eE".contains(c));
        let text = if numeric && !unit.is_empty() {
            format!("{it}{unit}")
        } else {
            it.to_string()
        };
        let v = parse_quantity(&text, Dimension::Speed).map_err(|e| fail(format!("{e}")))?;
        if !(v.is_finite() && v > 0.0) {
            return Err(fail(format!("`{it}`: every speed must be positive")));
        }
        out.push(v);
    }
    Ok(out)
}

pub fn run(a: &ReportArgs) -> Result<(), CliError> {
    let start = Instant::now();
    let loaded = crate::frf::linearised(&a.model)?;
    let model = &loaded.model;
    let toml = match &loaded.path {
        Some(p) => crate::io::read_text(p)?,
        None => jounce::model::presets::source(&a.model)
            .unwrap_or_default()
            .to_string(),
    };
    let road = crate::road::psd_arg(&a.road)?;
    let speeds = parse_speeds(&a.speeds)?;
    let folder = jounce_io::Folder {
        out: &a.out,
        marker: (MARKER, MARKER_TEXT),
        kind: "report",
    };
    folder
        .check(loaded.path.as_deref())
        .map_err(|e| CliError::new(e.0))?;

    let bar = std::io::IsTerminal::is_terminal(&std::io::stderr()).then(|| {
        let style = indicatif::ProgressStyle::with_template(
            "{spinner} report [{bar:30}] {pos}/{len} {msg}",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar());
        indicatif::ProgressBar::new(7).with_style(style)
    });
    let observe = |p: Progress| {
        if let Some(b) = &bar {
            b.set_length(p.total as u64);
            b.set_position(p.done as u64);
            b.set_message(p.section);
        }
    };
    let mut req = ReportRequest::new(model);
    req.road = road;
    req.road_label = a.road.clone();
    req.speeds = speeds;
    req.progress = Some(&observe);
    let result = req.run();
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    let r = result.map_err(|e| {
        write::fail(
            &e,
            Some(&a.model),
            &[("speeds", "--speeds"), ("road", "--road")],
        )
    })?;
    let files = jounce_report::render(&r, &toml)
        .map_err(|e| CliError::new(format!("error: cannot render the report: {e}")))?;
    folder.write(&files).map_err(|e| CliError::new(e.0))?;
    let skipped: Vec<&str> = [
        ("modes", r.modes.skipped()),
        ("frequency response", r.frf.skipped()),
        ("random road", r.random.skipped()),
        ("comfort", r.comfort.skipped()),
        ("speed sweep", r.sweep.skipped()),
        ("nonlinear", r.nonlinear.skipped()),
    ]
    .iter()
    .filter_map(|(n, s)| s.map(|_| *n))
    .collect();
    let index = a.out.join("index.html");
    println!(
        "{}: report written to {} ({} files, {:.2} s){}",
        r.model,
        index.display(),
        files.len() + 1,
        start.elapsed().as_secs_f64(),
        if skipped.is_empty() {
            String::new()
        } else {
            format!("; not applicable to this model: {}", skipped.join(", "))
        }
    );
    if a.open {
        open(&index);
    }
    Ok(())
}

/// Open a file in the desktop's browser (best effort: a note if it cannot).
fn open(path: &Path) {
    let cmd = if cfg!(target_os = "macos") {
        "open"
    } else {
        "xdg-open"
    };
    if let Err(e) = std::process::Command::new(cmd).arg(path).spawn() {
        eprintln!(
            "note: --open: cannot run {cmd} ({e}); open {} yourself",
            path.display()
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn speed_lists_share_the_last_unit() {
        let v = parse_speeds("36,72km/h").unwrap();
        assert!((v[0] - 10.0).abs() < 1e-12 && (v[1] - 20.0).abs() < 1e-12);
        let v = parse_speeds("10m/s, 90km/h").unwrap();
        assert!((v[1] - 25.0).abs() < 1e-12);
        assert!(parse_speeds("40,,60km/h").is_err());
        assert!(parse_speeds("0,60km/h").is_err());
        assert!(parse_speeds("fast").is_err());
    }
}
