//! Measured or synthetic longitudinal profiles: reading them from text, checks and resampling.

use std::borrow::Cow;

use serde::Serialize;

use crate::diagnostic::{shown, DataError};

/// Why a profile cannot be used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct ProfileError(pub String);

/// Check positions are finite and strictly increasing and elevations finite; returns the
/// index of the first offending sample in the message.
pub fn check(x: &[f64], z: &[f64]) -> Result<(), ProfileError> {
    if x.len() != z.len() {
        return Err(ProfileError(
            "positions and elevations differ in length".into(),
        ));
    }
    if x.len() < 8 {
        return Err(ProfileError(format!(
            "a profile needs at least 8 samples, got {}",
            x.len()
        )));
    }
    for i in 0..x.len() {
        if !x[i].is_finite() || !z[i].is_finite() {
            return Err(ProfileError(format!(
                "sample {} is not a finite number",
                i + 1
            )));
        }
        if i > 0 && x[i] <= x[i - 1] {
            return Err(ProfileError(format!(
                "positions must increase: sample {} (x = {}) does not come after x = {}",
                i + 1,
                x[i],
                x[i - 1]
            )));
        }
    }
    Ok(())
}

/// The spacing if `x` is uniform to 0.1 % of the mean spacing, else `None`.
pub fn uniform_spacing(x: &[f64]) -> Option<f64> {
    let n = x.len();
    if n < 2 {
        return None;
    }
    let dx = (x[n - 1] - x[0]) / (n - 1) as f64;
    x.windows(2)
        .all(|w| ((w[1] - w[0]) - dx).abs() <= 1e-3 * dx)
        .then_some(dx)
}

/// Most samples of a profile this library makes (synthesis, shapes, resampling), per track: 20
/// million (1000 km at 5 cm), about 160 MB a track.
pub const MAX_SAMPLES: usize = 20_000_000;

/// Linear interpolation of `(x, z)` onto `x[0], x[0] + dx, …` up to the last position; refused
/// above [`MAX_SAMPLES`] samples.
pub fn resample(x: &[f64], z: &[f64], dx: f64) -> Result<(Vec<f64>, Vec<f64>), ProfileError> {
    check(x, z)?;
    if !(dx.is_finite() && dx > 0.0) {
        return Err(ProfileError("the resampling step must be positive".into()));
    }
    let nf = ((x[x.len() - 1] - x[0]) / dx).floor() + 1.0;
    if nf > MAX_SAMPLES as f64 {
        return Err(ProfileError(format!(
            "resampling {} m every {dx} m gives {nf:.3e} samples, above the limit of {MAX_SAMPLES}: use a step of at least {:.3e} m",
            x[x.len() - 1] - x[0],
            (x[x.len() - 1] - x[0]) / MAX_SAMPLES as f64
        )));
    }
    let n = nf as usize;
    let mut xs = Vec::with_capacity(n);
    let mut zs = Vec::with_capacity(n);
    let mut j = 0;
    for i in 0..n {
        let xi = x[0] + i as f64 * dx;
        while j + 2 < x.len() && x[j + 1] < xi {
            j += 1;
        }
        let t = ((xi - x[j]) / (x[j + 1] - x[j])).clamp(0.0, 1.0);
        xs.push(xi);
        zs.push(z[j] + t * (z[j + 1] - z[j]));
    }
    Ok((xs, zs))
}

/// The moving average of `k` samples (k = 1: unchanged).
pub fn moving_average(z: &[f64], k: usize) -> Vec<f64> {
    if k <= 1 {
        return z.to_vec();
    }
    let mut out = Vec::with_capacity(z.len().saturating_sub(k - 1));
    let mut sum: f64 = z[..k].iter().sum();
    out.push(sum / k as f64);
    for i in k..z.len() {
        sum += z[i] - z[i - k];
        out.push(sum / k as f64);
    }
    out
}

/// A profile read from text ([`ProfileData::parse`]): positions and one or two named tracks,
/// checked ([`check`]) but not yet on a uniform grid.
#[derive(Debug, Clone, PartialEq)]
pub struct ProfileData {
    /// Positions, m, strictly increasing.
    pub x: Vec<f64>,
    /// (label, elevations in m): the header's names, else `z` for one track and `left`, `right`
    /// for two.
    pub tracks: Vec<(String, Vec<f64>)>,
}

/// A profile on a uniform grid: what the profile studies work on.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct UniformProfile {
    /// Positions, m (`x[0] + i·dx`).
    pub x: Vec<f64>,
    /// (label, elevations in m) per track.
    pub tracks: Vec<(String, Vec<f64>)>,
    /// Spacing, m.
    pub dx: f64,
}

impl UniformProfile {
    /// Length covered, m (last position minus first).
    pub fn length(&self) -> f64 {
        self.x[self.x.len() - 1] - self.x[0]
    }
}

/// The column separator of a profile text: `;` if a line has one, else `,` (unless the commas
/// sit inside whitespace-separated numbers: decimal commas), else runs of whitespace.
fn separator(text: &str) -> u8 {
    let lines = text
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty() && !l.starts_with('#'))
        .take(5);
    let mut sep = b' ';
    for l in lines {
        if l.contains(';') {
            return b';';
        }
        let decimal_commas = l.split_whitespace().count() >= 2
            && l.split_whitespace().all(|t| decimal_comma(t).is_some());
        if l.contains(',') && !decimal_commas {
            sep = b',';
        }
    }
    sep
}

/// `Some(value)` if the field reads as a number written with a decimal comma (`0,0314`).
fn decimal_comma(field: &str) -> Option<f64> {
    let (a, b) = field.split_once(',')?;
    let digits = |s: &str| !s.is_empty() && s.bytes().all(|c| c.is_ascii_digit());
    let int = a.strip_prefix(['-', '+']).unwrap_or(a);
    (digits(int) && digits(b))
        .then(|| format!("{a}.{b}").parse().ok())
        .flatten()
}

impl ProfileData {
    /// Read a profile: rows of `x` (m) and one or two elevations (m), separated by commas,
    /// semicolons or whitespace; an optional header line naming the columns; `#` comments and
    /// blank lines skipped; a UTF-8 byte-order mark and CR or CRLF line endings accepted. With
    /// more than three columns the first three are used. Errors name the 1-based line: a row
    /// with fewer fields than the first, more fields than the header, a field that is not a
    /// number, numbers written with a decimal comma (refused: `0,001;0,0314` is ambiguous in a
    /// comma-separated file). The positions and elevations are then checked ([`check`]).
    pub fn parse(text: &str) -> Result<ProfileData, DataError> {
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        let mut text: Cow<str> = if text.contains('\r') {
            text.replace("\r\n", "\n").replace('\r', "\n").into()
        } else {
            text.into()
        };
        let sep = separator(&text);
        if sep == b' ' && text.contains('\t') {
            text = text.replace('\t', " ").into();
        }
        let mut reader = csv::ReaderBuilder::new()
            .has_headers(false)
            .flexible(true)
            .delimiter(sep)
            .comment(Some(b'#'))
            .trim(csv::Trim::All)
            .from_reader(text.as_bytes());
        let mut header: Option<Vec<String>> = None;
        let mut cols: Vec<Vec<f64>> = Vec::new();
        for record in reader.records() {
            let record = record.map_err(|e| {
                let line = e.position().map(|p| p.line() as usize);
                DataError::at(line, format!("cannot read the row: {e}"))
            })?;
            let line = record.position().map(|p| p.line() as usize);
            if record.iter().any(|f| f.contains('\n')) {
                return Err(DataError::open_quote(line));
            }
            if record.get(0).is_some_and(|f| f.starts_with('\u{feff}')) {
                return Err(DataError::inner_byte_order_mark(line));
            }
            // Between commas or semicolons an empty field before the last is a missing value:
            // reading on would shift the columns after it (runs of spaces are one separator).
            let empty = (0..record.len().saturating_sub(1)).find(|&k| record[k].is_empty());
            if let (Some(k), false) = (empty, sep == b' ') {
                return Err(DataError::at(
                    line,
                    format!("field {} is empty: a missing value", k + 1),
                )
                .with_help("write every value; an empty field between separators would shift the columns after it"));
            }
            let fields: Vec<&str> = record.iter().filter(|f| !f.is_empty()).collect();
            if fields.is_empty() || fields[0].starts_with('#') {
                continue;
            }
            if sep != b',' {
                if let Some(f) = fields.iter().find(|f| decimal_comma(f).is_some()) {
                    return Err(DataError::at(
                        line,
                        format!("`{f}` is written with a decimal comma"),
                    )
                    .with_help(format!(
                        "write numbers with a decimal point ({}); separate columns with commas, semicolons or spaces",
                        f.replace(',', ".")
                    )));
                }
            }
            let nums: Result<Vec<f64>, _> = fields.iter().map(|f| f.parse::<f64>()).collect();
            let Ok(v) = nums else {
                if cols.is_empty() && header.is_none() {
                    header = Some(fields.iter().map(|s| s.to_string()).collect());
                    continue;
                }
                let bad = fields.iter().find(|f| f.parse::<f64>().is_err());
                return Err(DataError::at(
                    line,
                    format!("`{}` is not a number", shown(bad.unwrap_or(&""))),
                ));
            };
            if let Some(h) = header.as_ref().filter(|h| v.len() > h.len()) {
                return Err(DataError::at(
                    line,
                    format!(
                        "{} fields, but the header names {} columns",
                        v.len(),
                        h.len()
                    ),
                ));
            }
            if cols.is_empty() {
                if v.len() < 2 {
                    return Err(DataError::at(line, format!(
                        "a profile needs two columns (x, z) or three (x, z_left, z_right), found {}",
                        v.len()
                    )));
                }
                cols = vec![Vec::new(); v.len().min(3)];
            }
            if v.len() < cols.len() {
                return Err(DataError::at(
                    line,
                    format!("expected {} columns, found {}", cols.len(), v.len()),
                ));
            }
            for (c, x) in cols.iter_mut().zip(v) {
                c.push(x);
            }
        }
        if cols.is_empty() {
            return Err(DataError::at(None, "the file has no data rows"));
        }
        let x = cols.remove(0);
        let labels: Vec<String> = match (&header, cols.len()) {
            (Some(h), _) if h.len() > cols.len() => h[1..=cols.len()].to_vec(),
            (_, 1) => vec!["z".into()],
            _ => vec!["left".into(), "right".into()],
        };
        for c in &cols {
            check(&x, c).map_err(|e| DataError::at(None, e.0))?;
        }
        Ok(ProfileData {
            x,
            tracks: labels.into_iter().zip(cols).collect(),
        })
    }

    /// [`ProfileData::parse`] of everything a reader yields (it must be UTF-8).
    pub fn from_reader(mut reader: impl std::io::Read) -> Result<ProfileData, DataError> {
        let mut text = String::new();
        reader
            .read_to_string(&mut text)
            .map_err(|e| DataError::at(None, format!("cannot read: {e}")))?;
        ProfileData::parse(&text)
    }

    /// The spacing if the positions are uniform ([`uniform_spacing`]).
    pub fn spacing(&self) -> Option<f64> {
        uniform_spacing(&self.x)
    }

    /// The profile on a uniform grid: resampled onto `resample` (m) when given (linear
    /// interpolation, [`resample`]), else as read if its positions are evenly spaced; an error
    /// ([`DataError`], with the fix) if they are not.
    pub fn uniform(self, resample_dx: Option<f64>) -> Result<UniformProfile, DataError> {
        match (self.spacing(), resample_dx) {
            (_, Some(dx)) => {
                let mut xs = Vec::new();
                let mut tracks = Vec::new();
                for (label, z) in self.tracks {
                    let (a, b) = resample(&self.x, &z, dx)
                        .map_err(|e| DataError::at(None, e.to_string()))?;
                    xs = a;
                    tracks.push((label, b));
                }
                Ok(UniformProfile { x: xs, tracks, dx })
            }
            (Some(dx), None) => Ok(UniformProfile {
                x: self.x,
                tracks: self.tracks,
                dx,
            }),
            (None, None) => Err(DataError::at(None, "the positions are not evenly spaced")
                .with_help(
                    "give a resampling step (e.g. 0.25 m) to interpolate onto a uniform grid",
                )),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn line_of(text: &str) -> (Option<usize>, String) {
        let e = ProfileData::parse(text).unwrap_err();
        (e.line, e.message)
    }

    /// Ten evenly spaced rows `x, z = x²` written with separator `sep`.
    fn rows(sep: &str) -> String {
        (0..10)
            .map(|i| format!("{}{sep}{}\n", i as f64 * 0.5, (i * i) as f64))
            .collect()
    }

    /// A quote left open and a byte-order mark inside the file are refused on their line, and
    /// a bad cell's invisible characters are written out in the message (the same rules as a
    /// recording's, `comfort::recording`).
    #[test]
    fn open_quotes_inner_marks_and_control_bytes_are_refused_on_their_line() {
        let e = ProfileData::parse("x,z\n0,0\n0.5,\"0.1\n1,0.2\n1.5,0.3\n").unwrap_err();
        assert_eq!(e, DataError::open_quote(Some(3)));
        let e = ProfileData::parse("x,z\n0,0\n\u{feff}0.5,0.1\n1,0.2\n").unwrap_err();
        assert_eq!(e, DataError::inner_byte_order_mark(Some(3)));
        let (line, message) = line_of("x,z\n0,0\n0.5,0\u{0}1\n");
        assert_eq!(line, Some(3));
        assert_eq!(message, "`0\\u{0}1` is not a number");
        // Quoted cells closed on their line are fine.
        let p = ProfileData::parse(&format!("\"x\",\"z\"\n\"0\",0\n{}", &rows(",")[4..]));
        assert_eq!(p.unwrap().x.len(), 10);
    }

    /// An empty field between commas or semicolons is refused on its line (it would shift the
    /// columns after it); a trailing separator and runs of spaces are not empty fields.
    #[test]
    fn empty_fields_are_refused() {
        for (text, line) in [
            ("x,z\n0,0\n1,,0.01\n", 3),
            ("x;left;right\n0;;0.01;0.02\n", 2),
            ("0,0\n,\n2,0\n", 2),
        ] {
            let e = ProfileData::parse(text).unwrap_err();
            assert_eq!(e.line, Some(line), "{text:?}: {e}");
            assert!(e.message.contains("empty"), "{text:?}: {e}");
        }
        let rows = |f: &dyn Fn(usize) -> String| (0..8).map(f).collect::<String>();
        let p =
            ProfileData::parse(&format!("x,z,\n{}", rows(&|i| format!("{i},0.01,\n")))).unwrap();
        assert_eq!(p.x, (0..8).map(|i| i as f64).collect::<Vec<_>>());
        let p = ProfileData::parse(&rows(&|i| format!("{i}    0.01\n"))).unwrap();
        assert_eq!(p.tracks[0].1, vec![0.01; 8]);
    }

    #[test]
    fn separators_headers_and_comments() {
        let want: Vec<f64> = (0..10).map(|i| (i * i) as f64).collect();
        for sep in [",", ";", " ", "\t", "  \t ", ", "] {
            let p =
                ProfileData::parse(&format!("# a profile\n\nx{sep}height\n{}", rows(sep))).unwrap();
            assert_eq!(p.tracks.len(), 1, "{sep:?}");
            assert_eq!(p.tracks[0].0, "height");
            assert_eq!(p.tracks[0].1, want, "{sep:?}");
            assert_eq!(p.spacing(), Some(0.5));
        }
        let p = ProfileData::parse(&rows(",")).unwrap();
        assert_eq!(p.tracks[0].0, "z");
        let three: String = (0..10).map(|i| format!("{i} 1 2\n")).collect();
        let p = ProfileData::parse(&three).unwrap();
        let labels: Vec<&str> = p.tracks.iter().map(|t| t.0.as_str()).collect();
        assert_eq!(labels, ["left", "right"]);
    }

    #[test]
    fn a_byte_order_mark_does_not_make_a_header() {
        let p = ProfileData::parse(&format!("\u{feff}{}", rows(","))).unwrap();
        assert_eq!(p.x.len(), 10);
        assert_eq!(p.x[0], 0.0);
        let p = ProfileData::parse(&format!("\u{feff}x,z\n{}", rows(","))).unwrap();
        assert_eq!(p.x.len(), 10);
    }

    #[test]
    fn cr_and_crlf_line_endings() {
        let unix = ProfileData::parse(&rows(",")).unwrap();
        for eol in ["\r", "\r\n"] {
            let text = format!("x,z\n{}", rows(",")).replace('\n', eol);
            assert_eq!(ProfileData::parse(&text).unwrap(), {
                let mut u = unix.clone();
                u.tracks[0].0 = "z".into();
                u
            });
            // Line numbers count CR-only lines too.
            let bad = text.replacen("1.5,9", "1.5,abc", 1);
            assert_eq!(line_of(&bad), (Some(5), "`abc` is not a number".into()));
        }
    }

    #[test]
    fn errors_name_the_line() {
        let mut text = format!("# comment\nx,z\n{}", rows(","));
        assert_eq!(
            line_of(&text.replacen("0.5,1\n", "0.5,1,7\n", 1)),
            (Some(4), "3 fields, but the header names 2 columns".into())
        );
        assert_eq!(
            line_of(&text.replacen("0.5,1\n", "0.5\n", 1)),
            (Some(4), "expected 2 columns, found 1".into())
        );
        text.push_str("x,y\n");
        assert_eq!(line_of(&text), (Some(13), "`x` is not a number".into()));
        assert_eq!(line_of("# only\n\n").1, "the file has no data rows");
        assert!(line_of("0\n1\n").1.contains("two columns"));
    }

    #[test]
    fn decimal_commas_are_refused_with_the_fix() {
        for text in [
            "0,001;0,0314\n0,002;0,0315\n",
            "0,001 0,0314\n",
            "x z\n0,5\t1,25\n",
        ] {
            let e = ProfileData::parse(text).unwrap_err();
            assert!(e.message.contains("decimal comma"), "{text:?}: {e}");
            assert!(
                e.help.as_deref().unwrap().contains("decimal point"),
                "{e:?}"
            );
        }
        let e = ProfileData::parse("x;z\n0;1\n0,25;1\n").unwrap_err();
        assert_eq!(e.line, Some(3));
        assert!(e.help.unwrap().contains("(0.25)"));
    }

    #[test]
    fn uniform_or_resampled() {
        let x: Vec<f64> = (0..20).map(|i| (i as f64).powf(1.2)).collect();
        let text: String = x.iter().map(|v| format!("{v} {}\n", 3.0 * v)).collect();
        let p = ProfileData::parse(&text).unwrap();
        assert!(p.spacing().is_none());
        let e = p.clone().uniform(None).unwrap_err();
        assert!(e.to_string().contains("not evenly spaced"), "{e}");
        let u = p.uniform(Some(0.5)).unwrap();
        assert_eq!(u.dx, 0.5);
        let (rx, rz) = resample(&x, &x.iter().map(|v| 3.0 * v).collect::<Vec<_>>(), 0.5).unwrap();
        assert_eq!(u.x, rx);
        assert_eq!(u.tracks[0].1, rz);
    }

    #[test]
    fn resampling_a_line_is_exact() {
        let x: Vec<f64> = (0..50).map(|i| (i as f64).powf(1.1)).collect();
        let z: Vec<f64> = x.iter().map(|v| 2.0 + 0.5 * v).collect();
        let (xs, zs) = resample(&x, &z, 0.3).unwrap();
        for (a, b) in xs.iter().zip(&zs) {
            assert!((b - (2.0 + 0.5 * a)).abs() < 1e-12);
        }
        assert!(uniform_spacing(&x).is_none());
        assert_eq!(uniform_spacing(&xs).map(|d| (d * 10.0).round()), Some(3.0));
    }

    #[test]
    fn bad_profiles() {
        let x = [0.0, 1.0, 2.0, 2.0, 4.0, 5.0, 6.0, 7.0];
        let z = [0.0; 8];
        assert!(check(&x, &z).unwrap_err().0.contains("sample 4"));
        let mut z2 = z;
        z2[5] = f64::NAN;
        assert!(check(&[0., 1., 2., 3., 4., 5., 6., 7.], &z2)
            .unwrap_err()
            .0
            .contains("sample 6"));
    }
}
