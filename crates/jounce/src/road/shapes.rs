//! Deterministic road shapes `z(x)` (metres).
//!
//! Text form (used on the command line): `sine:wavelength=4.5m,amplitude=50mm`,
//! `bump:half-sine,height=0.1m,length=0.5m,at=5m` (also `haversine`, `rectangular`),
//! `step:height=0.1m,at=1m`, `ramp:height=0.1m,length=2m,at=1m`,
//! `pothole:depth=50mm,length=0.6m,at=8m` (haversine dip); several joined by `+` add up.
//! Force pulses are in [`crate::excitation::pulses`].

use std::f64::consts::PI;

use serde::Serialize;

use crate::units::{parse_quantity, Dimension};

/// Profile of a single bump.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum BumpKind {
    /// `h·sin(π·s/L)`, s ∈ [0, L].
    HalfSine,
    /// `h·(1 − cos(2π·s/L))/2`, s ∈ [0, L] (smooth at both ends).
    Haversine,
    /// `h` on [0, L].
    Rectangular,
}

/// A road shape.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Shape {
    /// `A·sin(2π·x/λ)`.
    Sine {
        /// λ, m.
        wavelength: f64,
        /// A, m.
        amplitude: f64,
    },
    /// A bump of height h and length L starting at `at` (a negative height is a dip).
    Bump {
        /// Bump profile.
        kind: BumpKind,
        /// m.
        height: f64,
        /// m.
        length: f64,
        /// Start, m.
        at: f64,
    },
    /// Rise by `height` over `length` starting at `at`, then stay (length 0: a step).
    Ramp {
        /// m.
        height: f64,
        /// m.
        length: f64,
        /// m.
        at: f64,
    },
    /// Linear chirp in spatial frequency: `A·sin(2π(n₀·s + (n₁ − n₀)·s²/(2L)))` for
    /// `0 ≤ s = x − at ≤ L`, zero outside. At constant speed V this is the time chirp from
    /// `V·n₀` to `V·n₁` Hz over `L/V` seconds.
    Chirp {
        /// A, m.
        amplitude: f64,
        /// Start spatial frequency n₀, cycles/m.
        from: f64,
        /// End spatial frequency n₁, cycles/m.
        to: f64,
        /// L, m.
        length: f64,
        /// Start, m.
        at: f64,
    },
    /// Sum of shapes.
    Sum(Vec<Shape>),
}

/// Why a shape or pulse description is invalid.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct ShapeError(pub String);

pub(crate) fn params(args: &str) -> Vec<(String, String)> {
    args.split(',')
        .filter_map(|p| {
            p.split_once('=')
                .map(|(k, v)| (k.trim().to_string(), v.trim().to_string()))
        })
        .collect()
}

pub(crate) fn get(
    text: &str,
    kv: &[(String, String)],
    key: &str,
    dim: Dimension,
    default: Option<f64>,
) -> Result<f64, ShapeError> {
    match kv.iter().find(|(k, _)| k == key) {
        Some((_, v)) => {
            parse_quantity(v, dim).map_err(|e| ShapeError(format!("`{text}`: {key}: {e}")))
        }
        None => default.ok_or_else(|| ShapeError(format!("`{text}` needs {key}=…"))),
    }
}

pub(crate) fn check_keys(
    text: &str,
    kv: &[(String, String)],
    allowed: &[&str],
) -> Result<(), ShapeError> {
    for (i, (k, _)) in kv.iter().enumerate() {
        if kv[..i].iter().any(|(p, _)| p == k) {
            return Err(ShapeError(format!(
                "`{text}`: `{k}` is given more than once; give each parameter once"
            )));
        }
        if !allowed.contains(&k.as_str()) {
            return Err(ShapeError(format!(
                "`{text}`: unknown parameter `{k}`; expected {}",
                allowed.join(", ")
            )));
        }
    }
    Ok(())
}

/// `a + b + …` → the parsed parts, or `None` for a single term.
pub(crate) fn parse_sum<T>(
    text: &str,
    parse: fn(&str) -> Result<T, ShapeError>,
) -> Option<Result<Vec<T>, ShapeError>> {
    let parts: Vec<&str> = text.split('+').map(str::trim).collect();
    (parts.len() > 1).then(|| parts.iter().map(|p| parse(p)).collect())
}

/// Phase of a linear chirp from `from` to `to` cycles/m over `length`, at `s` into it (rad).
#[inline]
/// `A·sin θ(s)` and its slope `A·θ'(s)/(2π)·2π cos θ` on `s = s0 + i·ds` with
/// `θ(s) = 2π(n₀ s + κ s²/2)` inside `[lo, hi)`; outside, `direct(s)` (the shape's own value).
fn rotate_quadratic(
    (s0, ds): (f64, f64),
    (n0, kappa): (f64, f64),
    amplitude: f64,
    (lo, hi): (f64, f64),
    z: &mut [f64],
    slope: &mut [f64],
    direct: impl Fn(f64) -> (f64, f64),
) {
    const ANCHOR: usize = 64;
    let two_pi = 2.0 * PI;
    let theta = |s: f64| two_pi * (n0 * s + 0.5 * kappa * s * s);
    // e^{jε}: the constant change of the phase increment.
    let (se, ce) = (two_pi * kappa * ds * ds).sin_cos();
    let (mut pr, mut pi, mut qr, mut qi) = (0.0, 0.0, 0.0, 0.0);
    let mut since = ANCHOR; // samples since the last anchor (ANCHOR: re-anchor now)
    for (i, (zi, si)) in z.iter_mut().zip(slope.iter_mut()).enumerate() {
        let s = s0 + i as f64 * ds;
        if !(lo..hi).contains(&s) {
            (*zi, *si) = direct(s);
            since = ANCHOR;
            continue;
        }
        if since >= ANCHOR {
            let th = theta(s);
            (pi, pr) = th.sin_cos();
            // θ(s + ds) − θ(s), written so it is not a difference of two large phases.
            (qi, qr) = (two_pi * ds * (n0 + kappa * (s + 0.5 * ds))).sin_cos();
            since = 0;
        }
        *zi = amplitude * pi;
        *si = amplitude * two_pi * (n0 + kappa * s) * pr;
        // p ← p·q, q ← q·e^{jε}
        (pr, pi) = (pr * qr - pi * qi, pr * qi + pi * qr);
        (qr, qi) = (qr * ce - qi * se, qr * se + qi * ce);
        since += 1;
    }
}

fn chirp_phase(from: f64, to: f64, length: f64, s: f64) -> f64 {
    2.0 * PI * (from * s + (to - from) * s * s / (2.0 * length))
}

impl Shape {
    /// Parse the text form (see the module docs).
    pub fn parse(text: &str) -> Result<Shape, ShapeError> {
        if let Some(parts) = parse_sum(text, Shape::parse) {
            return parts.map(Shape::Sum);
        }
        let (kind, args) = text.split_once(':').unwrap_or((text, ""));
        let len = Dimension::Length;
        let shape = match kind {
            "sine" => {
                let kv = params(args);
                check_keys(text, &kv, &["wavelength", "amplitude"])?;
                Shape::Sine {
                    wavelength: get(text, &kv, "wavelength", len, None)?,
                    amplitude: get(text, &kv, "amplitude", len, None)?,
                }
            }
            "bump" | "pothole" => {
                let (profile, rest) = match args.split_once(',') {
                    Some((p, r)) if !p.contains('=') => (p, r),
                    _ if !args.contains('=') => (args, ""),
                    _ => ("", args),
                };
                let kind_b = match (kind, profile) {
                    ("bump", "half-sine") => BumpKind::HalfSine,
                    (_, "haversine") | ("pothole", "") => BumpKind::Haversine,
                    ("bump", "rectangular") | ("pothole", "rectangular") => BumpKind::Rectangular,
                    ("pothole", "half-sine") => BumpKind::HalfSine,
                    ("bump", "") => {
                        return Err(ShapeError(format!(
                            "`{text}`: give the profile: bump:half-sine, bump:haversine or bump:rectangular"
                        )))
                    }
                    (_, p) => return Err(ShapeError(format!("`{text}`: unknown bump profile `{p}`"))),
                };
                let kv = params(rest);
                let hkey = if kind == "bump" { "height" } else { "depth" };
                check_keys(text, &kv, &[hkey, "length", "at"])?;
                let h = get(text, &kv, hkey, len, None)?;
                Shape::Bump {
                    kind: kind_b,
                    height: if kind == "bump" { h } else { -h },
                    length: get(text, &kv, "length", len, None)?,
                    at: get(text, &kv, "at", len, Some(0.0))?,
                }
            }
            "step" | "ramp" => {
                let kv = params(args);
                let allowed: &[&str] = if kind == "step" { &["height", "at"] } else { &["height", "length", "at"] };
                check_keys(text, &kv, allowed)?;
                Shape::Ramp {
                    height: get(text, &kv, "height", len, None)?,
                    length: if kind == "step" { 0.0 } else { get(text, &kv, "length", len, None)? },
                    at: get(text, &kv, "at", len, Some(0.0))?,
                }
            }
            "chirp" => {
                let kv = params(args);
                check_keys(text, &kv, &["amplitude", "from", "to", "length", "at"])?;
                let from = get(text, &kv, "from", len, None)?;
                let to = get(text, &kv, "to", len, None)?;
                if !(from > 0.0 && to > 0.0) {
                    return Err(ShapeError(format!(
                        "`{text}`: from and to are wavelengths and must be positive"
                    )));
                }
                Shape::Chirp {
                    amplitude: get(text, &kv, "amplitude", len, None)?,
                    from: 1.0 / from,
                    to: 1.0 / to,
                    length: get(text, &kv, "length", len, None)?,
                    at: get(text, &kv, "at", len, Some(0.0))?,
                }
            }
            _ => {
                return Err(ShapeError(format!(
                    "unknown road shape `{text}`; use sine:, bump:, pothole:, step:, ramp:, chirp: (join with +)"
                )))
            }
        };
        shape.validate()?;
        Ok(shape)
    }

    fn validate(&self) -> Result<(), ShapeError> {
        match self {
            Shape::Sine { wavelength, .. } if *wavelength <= 0.0 => {
                Err(ShapeError("the wavelength must be positive".into()))
            }
            Shape::Bump { length, .. } if *length <= 0.0 => {
                Err(ShapeError("a bump needs a positive length".into()))
            }
            Shape::Ramp { length, .. } if *length < 0.0 => {
                Err(ShapeError("a ramp length cannot be negative".into()))
            }
            Shape::Chirp { length, .. } if *length <= 0.0 => {
                Err(ShapeError("a chirp needs a positive length".into()))
            }
            _ => Ok(()),
        }
    }

    /// Elevation at `x`, m.
    pub fn elevation(&self, x: f64) -> f64 {
        match self {
            Shape::Sine {
                wavelength,
                amplitude,
            } => amplitude * (2.0 * PI * x / wavelength).sin(),
            Shape::Bump {
                kind,
                height,
                length,
                at,
            } => {
                let s = x - at;
                if !(0.0..=*length).contains(&s) {
                    return 0.0;
                }
                match kind {
                    BumpKind::HalfSine => height * (PI * s / length).sin(),
                    BumpKind::Haversine => height * 0.5 * (1.0 - (2.0 * PI * s / length).cos()),
                    BumpKind::Rectangular => *height,
                }
            }
            Shape::Ramp { height, length, at } => {
                let s = x - at;
                if s < 0.0 {
                    0.0
                } else if *length == 0.0 || s >= *length {
                    *height
                } else {
                    height * s / length
                }
            }
            Shape::Chirp {
                amplitude,
                from,
                to,
                length,
                at,
            } => {
                let s = x - at;
                if !(0.0..=*length).contains(&s) {
                    return 0.0;
                }
                amplitude * chirp_phase(*from, *to, *length, s).sin()
            }
            Shape::Sum(v) => v.iter().map(|s| s.elevation(x)).sum(),
        }
    }

    /// Shortest length over which the shape changes appreciably (m), and the positions of its
    /// corners (where elevation or slope jump). An adaptive integrator must resolve the first and
    /// must not step across the second.
    pub fn features(&self) -> (f64, Vec<f64>) {
        match self {
            Shape::Sine { wavelength, .. } => (wavelength / 10.0, vec![]),
            Shape::Bump { length, at, .. } => (length / 8.0, vec![*at, at + length]),
            Shape::Ramp { length, at, .. } => {
                if *length > 0.0 {
                    (length / 4.0, vec![*at, at + length])
                } else {
                    (f64::INFINITY, vec![*at])
                }
            }
            Shape::Chirp {
                from,
                to,
                length,
                at,
                ..
            } => (1.0 / (10.0 * from.max(*to)), vec![*at, at + length]),
            Shape::Sum(v) => v.iter().fold((f64::INFINITY, vec![]), |(l, mut b), p| {
                let (lp, bp) = p.features();
                b.extend(bp);
                (l.min(lp), b)
            }),
        }
    }

    /// Elevation and slope at `x0 + i·dx` for every `i < z.len()`, into `z` and `slope`: what
    /// [`Self::elevation_slope`] gives at each point, but sines and chirps (whose phase is
    /// quadratic in the sample index) advance by a rotation `e^{jθᵢ₊₁} = e^{jθᵢ}·e^{jδᵢ}`,
    /// `e^{jδᵢ₊₁} = e^{jδᵢ}·e^{jε}`, re-anchored with `sin_cos` every 64 samples: two
    /// `sin_cos` per 64 samples instead of 64, equal to the direct values to the rounding of
    /// the phase itself (a few `|θ|·ε` of the amplitude; tested).
    pub fn sample_uniform(&self, x0: f64, dx: f64, z: &mut [f64], slope: &mut [f64]) {
        let n = z.len().min(slope.len());
        match *self {
            Shape::Sine {
                wavelength,
                amplitude,
            } => rotate_quadratic(
                (x0, dx),
                (1.0 / wavelength, 0.0),
                amplitude,
                (f64::NEG_INFINITY, f64::INFINITY),
                &mut z[..n],
                &mut slope[..n],
                |x| self.elevation_slope(x),
            ),
            Shape::Chirp {
                amplitude,
                from,
                to,
                length,
                at,
            } => rotate_quadratic(
                (x0 - at, dx),
                (from, (to - from) / length),
                amplitude,
                (0.0, length),
                &mut z[..n],
                &mut slope[..n],
                |x| self.elevation_slope(x + at),
            ),
            _ => {
                for (i, (zi, si)) in z.iter_mut().zip(slope.iter_mut()).enumerate() {
                    (*zi, *si) = self.elevation_slope(x0 + i as f64 * dx);
                }
            }
        }
    }

    /// Elevation and slope at `x` together (one `sin_cos` for sines and chirps; the hot path of
    /// time-domain road inputs).
    #[inline]
    pub fn elevation_slope(&self, x: f64) -> (f64, f64) {
        match self {
            Shape::Sine {
                wavelength,
                amplitude,
            } => {
                let k = 2.0 * PI / wavelength;
                let (s, c) = (k * x).sin_cos();
                (amplitude * s, amplitude * k * c)
            }
            Shape::Chirp {
                amplitude,
                from,
                to,
                length,
                at,
            } => {
                let s = x - at;
                if !(0.0..*length).contains(&s) {
                    return (self.elevation(x), 0.0);
                }
                let (sn, cs) = chirp_phase(*from, *to, *length, s).sin_cos();
                let n = from + (to - from) * s / length;
                (amplitude * sn, amplitude * 2.0 * PI * n * cs)
            }
            Shape::Sum(v) => v.iter().fold((0.0, 0.0), |(a, b), p| {
                let (z, d) = p.elevation_slope(x);
                (a + z, b + d)
            }),
            _ => (self.elevation(x), self.slope(x)),
        }
    }

    /// Slope `dz/dx` at `x` (one-sided at the corners of bumps and ramps: the value just after;
    /// a step has slope 0 and a jump).
    pub fn slope(&self, x: f64) -> f64 {
        match self {
            Shape::Sine { .. } | Shape::Chirp { .. } => self.elevation_slope(x).1,
            Shape::Bump {
                kind,
                height,
                length,
                at,
            } => {
                let s = x - at;
                if !(0.0..*length).contains(&s) {
                    return 0.0;
                }
                match kind {
                    BumpKind::HalfSine => height * PI / length * (PI * s / length).cos(),
                    BumpKind::Haversine => height * PI / length * (2.0 * PI * s / length).sin(),
                    BumpKind::Rectangular => 0.0,
                }
            }
            Shape::Ramp { height, length, at } => {
                let s = x - at;
                if *length > 0.0 && (0.0..*length).contains(&s) {
                    height / length
                } else {
                    0.0
                }
            }
            Shape::Sum(v) => v.iter().map(|s| s.slope(x)).sum(),
        }
    }

    /// Sample on `x = 0, dx, …, length`.
    pub fn sample(&self, length: f64, dx: f64) -> (Vec<f64>, Vec<f64>) {
        let n = (length / dx).round() as usize + 1;
        let x: Vec<f64> = (0..n).map(|i| i as f64 * dx).collect();
        let z = x.iter().map(|&xi| self.elevation(xi)).collect();
        (x, z)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The rotation sampler equals direct evaluation: over W2's 2000 m chirp at 0.02 m
    /// (100,001 samples, phases up to 3,000 rad), across a chirp's start and end, and on a sine.
    #[test]
    fn uniform_sampler_equals_direct_evaluation() {
        let chirp = Shape::Chirp {
            amplitude: 0.01,
            from: 0.5 / 20.0,
            to: 10.0 / 20.0,
            length: 2000.0,
            at: 0.0,
        };
        let short = Shape::Chirp {
            amplitude: 0.02,
            from: 0.1,
            to: 2.0,
            length: 30.0,
            at: 5.0,
        };
        let sine = Shape::Sine {
            wavelength: 4.5,
            amplitude: 0.05,
        };
        for (shape, x0, dx, n) in [
            (&chirp, -1.3, 0.02, 100_001),
            (&short, 0.0, 0.0137, 4000),
            (&sine, 12.3, 0.01, 50_000),
        ] {
            let (mut z, mut sl) = (vec![0.0; n], vec![0.0; n]);
            shape.sample_uniform(x0, dx, &mut z, &mut sl);
            let (mut zmax, mut smax) = (0.0f64, 0.0f64);
            for i in 0..n {
                let (a, b) = shape.elevation_slope(x0 + i as f64 * dx);
                zmax = zmax.max((z[i] - a).abs());
                smax = smax.max((sl[i] - b).abs());
            }
            // The direct value itself is uncertain by |θ|·ε at phase θ (sin of a 3,000 rad
            // argument): allow four times that, plus 1e-13.
            let (amp, top_slope, theta) = match shape {
                Shape::Chirp {
                    amplitude,
                    from,
                    to,
                    length,
                    ..
                } => (
                    *amplitude,
                    amplitude * 2.0 * PI * to,
                    chirp_phase(*from, *to, *length, *length),
                ),
                Shape::Sine {
                    amplitude,
                    wavelength,
                } => (
                    *amplitude,
                    amplitude * 2.0 * PI / wavelength,
                    2.0 * PI * (x0 + n as f64 * dx) / wavelength,
                ),
                _ => unreachable!(),
            };
            let rel = 1e-13 + 4.0 * theta * f64::EPSILON;
            assert!(zmax <= rel * amp, "{shape:?}: elevation off by {zmax:e}");
            assert!(smax <= rel * top_slope, "{shape:?}: slope off by {smax:e}");
        }
    }

    fn integral(f: impl Fn(f64) -> f64, a: f64, b: f64) -> f64 {
        let n = 200_000;
        let h = (b - a) / n as f64;
        (0..n).map(|i| f(a + (i as f64 + 0.5) * h) * h).sum()
    }

    #[test]
    fn bump_areas_and_values() {
        let h = 0.1;
        let l = 0.5;
        let hs = Shape::parse("bump:half-sine,height=10cm,length=0.5m,at=2m").unwrap();
        assert!((hs.elevation(2.25) - h).abs() < 1e-15);
        assert_eq!(hs.elevation(1.99), 0.0);
        assert!((integral(|x| hs.elevation(x), 0.0, 5.0) - 2.0 * h * l / PI).abs() < 1e-9);
        let hv = Shape::parse("bump:haversine,height=10cm,length=0.5m,at=2m").unwrap();
        assert!((integral(|x| hv.elevation(x), 0.0, 5.0) - h * l / 2.0).abs() < 1e-9);
        let pot = Shape::parse("pothole:depth=50mm,length=0.6m,at=8m").unwrap();
        assert!((pot.elevation(8.3) + 0.05).abs() < 1e-15);
        let r = Shape::parse("ramp:height=0.1m,length=2m,at=1m").unwrap();
        assert!((r.elevation(2.0) - 0.05).abs() < 1e-15 && (r.elevation(9.0) - 0.1).abs() < 1e-15);
        let st = Shape::parse("step:height=0.1m,at=1m").unwrap();
        assert_eq!((st.elevation(0.999), st.elevation(1.0)), (0.0, 0.1));
        let s = Shape::parse("sine:wavelength=4.5m,amplitude=50mm").unwrap();
        assert!((s.elevation(4.5 / 4.0) - 0.05).abs() < 1e-15);
        let sum =
            Shape::parse("step:height=0.1m,at=1m + sine:wavelength=4.5m,amplitude=50mm").unwrap();
        assert!((sum.elevation(3.0) - (0.1 + s.elevation(3.0))).abs() < 1e-15);
    }

    #[test]
    fn slopes_are_the_derivative_of_the_elevation() {
        let shapes = [
            "sine:wavelength=4.5m,amplitude=50mm",
            "bump:half-sine,height=10cm,length=0.5m,at=2m",
            "bump:haversine,height=10cm,length=0.5m,at=2m",
            "ramp:height=0.1m,length=2m,at=1m",
            "chirp:amplitude=10mm,from=40m,to=2m,length=200m,at=1m",
            "sine:wavelength=3m,amplitude=1cm + chirp:amplitude=1cm,from=10m,to=1m,length=50m",
        ];
        for text in shapes {
            let sh = Shape::parse(text).unwrap();
            let (_, corners) = sh.features();
            for i in 0..4000 {
                let x = i as f64 * 0.013 + 0.001;
                if corners.iter().any(|c| (x - c).abs() < 1e-3) {
                    continue;
                }
                let h = 1e-6;
                let fd = (sh.elevation(x + h) - sh.elevation(x - h)) / (2.0 * h);
                let (z, d) = sh.elevation_slope(x);
                assert!((z - sh.elevation(x)).abs() < 1e-15, "{text} at {x}");
                assert!((d - sh.slope(x)).abs() < 1e-15, "{text} at {x}");
                assert!(
                    (d - fd).abs() < 1e-6 * (1.0 + fd.abs()),
                    "{text} at {x}: {d} vs {fd}"
                );
            }
        }
    }

    #[test]
    fn bad_descriptions() {
        assert!(Shape::parse("bump:height=1m,length=1m")
            .unwrap_err()
            .0
            .contains("profile"));
        assert!(Shape::parse("sine:wavelength=0m,amplitude=1mm").is_err());
        assert!(Shape::parse("sine:wavelength=4m,amp=1mm")
            .unwrap_err()
            .0
            .contains("unknown parameter"));
        assert!(Shape::parse("wall").is_err());
    }
}
