//! ISO 2631-1 / ISO 8041 frequency weightings as analog transfer functions.
//!
//! With `p = j2πf` and `ωᵢ = 2πfᵢ`, each weighting is `H = K·Hh·Hl·Ht·Hs`:
//!
//! - band-limiting high pass `Hh = 1/(1 + ω1/(Q1·p) + (ω1/p)²)`, low pass
//!   `Hl = 1/(1 + p/(Q2·ω2) + (p/ω2)²)`, with `Q1 = Q2 = 1/√2` exactly;
//! - acceleration–velocity transition `Ht = (1 + p/ω3)/(1 + p/(Q4·ω4) + (p/ω4)²)`;
//! - upward step `Hs = (1 + p/(Q5·ω5) + (p/ω5)²)/(1 + p/(Q6·ω6) + (p/ω6)²)·(ω5/ω6)²`;
//!
//! a section whose frequencies are infinite is 1 (see `../shared/reference/standards.md` §1).

use std::f64::consts::{PI, SQRT_2};

use faer::c64;
use serde::Serialize;

/// A frequency weighting.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Weighting {
    /// Vertical (z) seat, standing, recumbent — health, comfort, perception.
    Wk,
    /// Horizontal (x, y).
    Wd,
    /// Motion sickness (z).
    Wf,
    /// Seat back (x).
    Wc,
    /// Rotational.
    We,
    /// Head, recumbent.
    Wj,
    /// Rail vertical (BS 6841 / ISO 2631-4).
    Wb,
    /// Buildings (ISO 2631-2).
    Wm,
}

/// Corner frequencies (Hz; `f64::INFINITY` = section absent), quality factors and gain.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Params {
    /// High-pass corner.
    pub f1: f64,
    /// Low-pass corner.
    pub f2: f64,
    /// Transition numerator corner.
    pub f3: f64,
    /// Transition denominator corner.
    pub f4: f64,
    /// Transition Q.
    pub q4: f64,
    /// Step numerator corner.
    pub f5: f64,
    /// Step numerator Q.
    pub q5: f64,
    /// Step denominator corner.
    pub f6: f64,
    /// Step denominator Q.
    pub q6: f64,
    /// Gain.
    pub k: f64,
}

const INF: f64 = f64::INFINITY;

/// The axis an axis or channel name is about: the last part before an optional `.acc`
/// (`seat_driver.z.acc` → `z`, `body.pitch` → `pitch`, `x` → `x`). The one reading of axis names
/// for the weighting, the vector-sum factors and the 1985 boundaries.
pub fn axis_name(axis: &str) -> &str {
    let base = axis.strip_suffix(".acc").unwrap_or(axis);
    base.rsplit('.').next().unwrap_or(base)
}

impl Weighting {
    /// All weightings.
    pub const ALL: [Weighting; 8] = [
        Weighting::Wk,
        Weighting::Wd,
        Weighting::Wf,
        Weighting::Wc,
        Weighting::We,
        Weighting::Wj,
        Weighting::Wb,
        Weighting::Wm,
    ];

    /// Lower-case name (`wk`, …).
    pub fn name(self) -> &'static str {
        match self {
            Weighting::Wk => "wk",
            Weighting::Wd => "wd",
            Weighting::Wf => "wf",
            Weighting::Wc => "wc",
            Weighting::We => "we",
            Weighting::Wj => "wj",
            Weighting::Wb => "wb",
            Weighting::Wm => "wm",
        }
    }

    /// Parse `wk`, `Wk`, … .
    pub fn parse(s: &str) -> Option<Weighting> {
        Weighting::ALL
            .into_iter()
            .find(|w| w.name().eq_ignore_ascii_case(s))
    }

    /// The ISO 2631-1 weighting for health and comfort of a seated person by axis (Table 1 and
    /// 4.2 of the standard): Wk for vertical (z), Wd for horizontal (x, y), We for rotations
    /// (roll, pitch, yaw). `axis` is an axis name (`z`, `pitch`) or a channel name whose last
    /// part before an optional `.acc` is one (`seat_driver.z.acc`, `body.pitch`); anything else
    /// is taken as vertical. The one rule every study uses.
    pub fn for_axis(axis: &str) -> Weighting {
        match axis_name(axis) {
            "x" | "y" => Weighting::Wd,
            "roll" | "pitch" | "yaw" => Weighting::We,
            _ => Weighting::Wk,
        }
    }

    /// Parameters as in ISO 8041 (verified set of the shared reference).
    pub fn params(self) -> Params {
        let p = |f1, f2, f3, f4, q4, f5, q5, f6, q6, k| Params {
            f1,
            f2,
            f3,
            f4,
            q4,
            f5,
            q5,
            f6,
            q6,
            k,
        };
        match self {
            Weighting::Wk => p(0.4, 100.0, 12.5, 12.5, 0.63, 2.37, 0.91, 3.35, 0.91, 1.0),
            Weighting::Wd => p(0.4, 100.0, 2.0, 2.0, 0.63, INF, 1.0, INF, 1.0, 1.0),
            Weighting::Wf => p(0.08, 0.63, INF, 0.25, 0.86, 0.0625, 0.80, 0.10, 0.80, 1.0),
            Weighting::Wc => p(0.4, 100.0, 8.0, 8.0, 0.63, INF, 1.0, INF, 1.0, 1.0),
            Weighting::We => p(0.4, 100.0, 1.0, 1.0, 0.63, INF, 1.0, INF, 1.0, 1.0),
            Weighting::Wj => p(0.4, 100.0, INF, INF, 1.0, 3.75, 0.91, 5.32, 0.91, 1.0),
            Weighting::Wb => p(0.4, 100.0, 16.0, 16.0, 0.55, 2.5, 0.90, 4.0, 0.95, 1.024),
            Weighting::Wm => p(0.7943, 100.0, 5.684, 5.684, 0.5, INF, 1.0, INF, 1.0, 1.0),
        }
    }

    /// Complex gain at `f` Hz.
    pub fn response(self, f: f64) -> c64 {
        let pr = self.params();
        let p = c64::new(0.0, 2.0 * PI * f);
        let one = c64::new(1.0, 0.0);
        let w = |fi: f64| 2.0 * PI * fi;
        let q12 = 1.0 / SQRT_2;
        let hh = if pr.f1.is_finite() {
            let w1 = w(pr.f1);
            one / (one + c64::new(w1 / q12, 0.0) / p + c64::new(w1 * w1, 0.0) / (p * p))
        } else {
            one
        };
        let hl = if pr.f2.is_finite() {
            let w2 = w(pr.f2);
            one / (one + p / (q12 * w2) + p * p / (w2 * w2))
        } else {
            one
        };
        let ht = if pr.f4.is_finite() {
            let w4 = w(pr.f4);
            let num = if pr.f3.is_finite() {
                one + p / w(pr.f3)
            } else {
                one
            };
            num / (one + p / (pr.q4 * w4) + p * p / (w4 * w4))
        } else {
            one
        };
        let hs = if pr.f5.is_finite() && pr.f6.is_finite() {
            let (w5, w6) = (w(pr.f5), w(pr.f6));
            (one + p / (pr.q5 * w5) + p * p / (w5 * w5))
                / (one + p / (pr.q6 * w6) + p * p / (w6 * w6))
                * ((w5 / w6) * (w5 / w6))
        } else {
            one
        };
        hh * hl * ht * hs * pr.k
    }

    /// |H(f)|.
    pub fn magnitude(self, f: f64) -> f64 {
        self.response(f).norm()
    }
}

impl std::str::FromStr for Weighting {
    type Err = crate::diagnostic::InvalidInput;

    /// [`Weighting::parse`], or an invalid `weighting` listing the names (it becomes
    /// [`crate::Error::Invalid`] with `?` in a study).
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Weighting::parse(s).ok_or_else(|| {
            crate::diagnostic::InvalidInput::new("weighting", format!("unknown weighting `{s}`"))
                .with_help(format!(
                    "weightings: {}",
                    Weighting::ALL.map(|w| w.name()).join(", ")
                ))
        })
    }
}

/// Nominal one-third-octave centre frequencies 0.1 … 400 Hz (ISO 266 preferred numbers).
pub const THIRD_OCTAVE_NOMINAL: [f64; 37] = [
    0.1, 0.125, 0.16, 0.2, 0.25, 0.315, 0.4, 0.5, 0.63, 0.8, 1.0, 1.25, 1.6, 2.0, 2.5, 3.15, 4.0,
    5.0, 6.3, 8.0, 10.0, 12.5, 16.0, 20.0, 25.0, 31.5, 40.0, 50.0, 63.0, 80.0, 100.0, 125.0, 160.0,
    200.0, 250.0, 315.0, 400.0,
];

#[cfg(test)]
mod tests {
    use super::*;

    /// ISO 2631-1 Tables 3 and 4 (×1000) at nominal frequencies, as in the shared reference.
    #[test]
    fn factors_match_iso_2631_tables() {
        let f = [
            0.1, 0.2, 0.5, 1.0, 2.0, 4.0, 6.3, 8.0, 10.0, 16.0, 31.5, 80.0,
        ];
        let table: [(Weighting, [f64; 12]); 5] = [
            (
                Weighting::Wk,
                [
                    31.2, 121.0, 418.0, 482.0, 531.0, 967.0, 1054.0, 1036.0, 988.0, 768.0, 405.0,
                    132.0,
                ],
            ),
            (
                Weighting::Wd,
                [
                    62.4, 243.0, 853.0, 1011.0, 890.0, 512.0, 323.0, 253.0, 202.0, 125.0, 63.2,
                    21.1,
                ],
            ),
            (
                Weighting::Wc,
                [
                    62.4, 243.0, 843.0, 991.0, 1012.0, 1024.0, 974.0, 891.0, 776.0, 512.0, 256.0,
                    84.4,
                ],
            ),
            (
                Weighting::We,
                [
                    62.5, 245.0, 862.0, 880.0, 512.0, 253.0, 160.0, 125.0, 100.0, 62.5, 31.6, 10.5,
                ],
            ),
            (
                Weighting::Wj,
                [
                    31.0, 120.0, 417.0, 484.0, 482.0, 628.0, 946.0, 1017.0, 1030.0, 1018.0, 1001.0,
                    843.0,
                ],
            ),
        ];
        for (w, row) in table {
            for (fi, t) in f.iter().zip(row) {
                let got = 1000.0 * w.magnitude(*fi);
                // The tables give three significant figures; allow half a unit of the last one
                // plus 0.1 % for the table's own rounding of the filter parameters.
                let digit = 10f64.powf(t.log10().floor() - 2.0);
                assert!(
                    (got - t).abs() <= 0.5 * digit + 1e-3 * t,
                    "{} at {fi} Hz: {got:.3} vs table {t}",
                    w.name()
                );
            }
        }
        let wf: [(f64, f64); 7] = [
            (0.02, 24.2),
            (0.05, 157.0),
            (0.1, 695.0),
            (0.16, 1006.0),
            (0.25, 854.0),
            (0.5, 224.0),
            (1.0, 23.5),
        ];
        for (fi, t) in wf {
            let got = 1000.0 * Weighting::Wf.magnitude(fi);
            let digit = 10f64.powf(t.log10().floor() - 2.0);
            assert!(
                (got - t).abs() <= 0.5 * digit + 1e-3 * t,
                "wf at {fi}: {got} vs {t}"
            );
        }
    }

    #[test]
    fn axis_rule_of_iso_2631_1() {
        assert_eq!(Weighting::for_axis("z"), Weighting::Wk);
        assert_eq!(Weighting::for_axis("seat_driver.z.acc"), Weighting::Wk);
        assert_eq!(Weighting::for_axis("x"), Weighting::Wd);
        assert_eq!(Weighting::for_axis("seat.y.acc"), Weighting::Wd);
        assert_eq!(Weighting::for_axis("body.pitch.acc"), Weighting::We);
        assert_eq!(Weighting::for_axis("roll"), Weighting::We);
    }

    #[test]
    fn names_parse_back() {
        for w in Weighting::ALL {
            assert_eq!(w.name().to_uppercase().parse::<Weighting>().unwrap(), w);
        }
        let e = "wz".parse::<Weighting>().unwrap_err();
        assert_eq!(e.to_string(), "weighting: unknown weighting `wz`");
        assert_eq!(
            e.help.as_deref(),
            Some("weightings: wk, wd, wf, wc, we, wj, wb, wm")
        );
    }
}
