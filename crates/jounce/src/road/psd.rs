//! Road roughness spectra.
//!
//! **Conventions** (see `docs/roads.md`): every PSD here is *one-sided* in the *spatial frequency*
//! `n` in **cycles per metre**, `Gd(n)` in m²/(cycle/m) = m³, so that the elevation variance is
//! `σ² = ∫₀^∞ Gd(n) dn`. The angular form (Ω in rad/m) is `Gd(Ω) = Gd(n)/(2π)`. At speed V the
//! temporal PSD is `G(f) = Gd(f/V)/V` in m²/Hz; the road *velocity* and *acceleration* PSDs are
//! `(2πf)²·G(f)` and `(2πf)⁴·G(f)`.

use crate::diagnostic::DataError;
use serde::Serialize;

/// Feet per metre, for the Sayers/Gillespie form (exact: 1 ft = 0.3048 m).
const FT: f64 = 0.3048;

/// ISO 8608 class letters A–H with their Gd(n0) bounds (10⁻⁶ m³): lower, geometric mean, upper.
pub const ISO8608_CLASSES: [(char, f64, f64, f64); 8] = [
    ('A', 0.0, 16.0, 32.0),
    ('B', 32.0, 64.0, 128.0),
    ('C', 128.0, 256.0, 512.0),
    ('D', 512.0, 1024.0, 2048.0),
    ('E', 2048.0, 4096.0, 8192.0),
    ('F', 8192.0, 16384.0, 32768.0),
    ('G', 32768.0, 65536.0, 131072.0),
    ('H', 131072.0, 262144.0, f64::INFINITY),
];

/// ISO 8608 reference spatial frequency n0 = 0.1 cycles/m.
pub const ISO8608_N0: f64 = 0.1;

/// Wong's road surfaces, `Sg(n) = Csp·n^−N` (n in cycles/m): (name, N, Csp).
pub const WONG_SURFACES: [(&str, f64, f64); 6] = [
    ("smooth-runway", 3.8, 4.3e-11),
    ("rough-runway", 2.1, 8.1e-6),
    ("smooth-highway", 2.1, 4.8e-7),
    ("highway-gravel", 2.1, 4.4e-6),
    ("pasture", 1.6, 3.0e-4),
    ("plowed-field", 1.6, 6.5e-4),
];

/// A road elevation spectrum.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "model", rename_all = "snake_case")]
pub enum RoadPsd {
    /// ISO 8608: `Gd(n) = Gd(n0)·(n/n0)^−w`, n0 = 0.1 cycles/m.
    Iso8608 {
        /// Gd(n0), m³.
        gd_n0: f64,
        /// Waviness (2 for the standard classes).
        w: f64,
    },
    /// Sayers' form as in Gillespie (seed S2): `Gz(ν) = G0·[1 + (ν0/ν)²]/(2πν)²` in
    /// ft²/(cycle/ft) with ν in cycles/ft, converted to SI.
    Sayers {
        /// G0 in ft (1.25e-5 rough, 1.25e-6 smooth — the seed's OCR lost the minus signs).
        g0_ft: f64,
        /// ν0 in cycles/ft (0.05 bituminous, 0.02 PCC).
        nu0_per_ft: f64,
    },
    /// Wong: `Sg(n) = Csp·n^−N`, n in cycles/m.
    Wong {
        /// Csp, m²/(cycle/m) at n = 1 cycle/m.
        csp: f64,
        /// Exponent N.
        exponent: f64,
    },
    /// Tabulated `(n, Gd)` pairs, interpolated linearly in log–log, zero outside the table.
    Table {
        /// Spatial frequencies, cycles/m, increasing, positive.
        n: Vec<f64>,
        /// PSD values, m³, positive.
        gd: Vec<f64>,
    },
}

/// Why a PSD description is invalid.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct PsdError(pub String);

impl std::str::FromStr for RoadPsd {
    type Err = PsdError;

    /// [`RoadPsd::parse`].
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        RoadPsd::parse(s)
    }
}

impl RoadPsd {
    /// A tabulated spectrum from text: rows of `n` (cycles/m) and `Gd` (m³) separated by commas
    /// or whitespace; `#` comments, blank lines and one header line before the data are skipped.
    /// Errors carry the 1-based line of the offending row; the table is then validated
    /// ([`RoadPsd::validate`]).
    pub fn from_table_text(text: &str) -> Result<RoadPsd, DataError> {
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        let (mut n, mut gd) = (Vec::new(), Vec::new());
        for (ln, line) in text.lines().enumerate() {
            let l = line.trim();
            if l.is_empty() || l.starts_with('#') {
                continue;
            }
            let f: Vec<&str> = l
                .split(|c: char| c == ',' || c.is_whitespace())
                .filter(|x| !x.is_empty())
                .collect();
            match (
                f.first().map(|x| x.parse::<f64>()),
                f.get(1).map(|x| x.parse::<f64>()),
            ) {
                (Some(Ok(a)), Some(Ok(b))) => {
                    n.push(a);
                    gd.push(b);
                }
                _ if n.is_empty() => {} // header
                _ => {
                    return Err(DataError::at(
                        Some(ln + 1),
                        "expected two numbers (n cycles/m, Gd m³)",
                    ))
                }
            }
        }
        let t = RoadPsd::Table { n, gd };
        t.validate().map_err(|e| DataError::at(None, e.0))?;
        Ok(t)
    }

    /// The geometric-mean ISO 8608 spectrum of a class letter (w = 2).
    pub fn iso8608_class(class: char) -> Option<RoadPsd> {
        let c = class.to_ascii_uppercase();
        ISO8608_CLASSES
            .iter()
            .find(|x| x.0 == c)
            .map(|x| RoadPsd::Iso8608 {
                gd_n0: x.2 * 1e-6,
                w: 2.0,
            })
    }

    /// Parse `iso8608:C`, `iso8608:gd=256e-6,w=2`, `sayers:g0=1.25e-5,nu0=0.05`,
    /// `wong:smooth-highway` or `wong:csp=4.8e-7,n=2.1`.
    pub fn parse(text: &str) -> Result<RoadPsd, PsdError> {
        let (kind, args) = text.split_once(':').unwrap_or((text, ""));
        let keys: Vec<&str> = args
            .split(',')
            .filter_map(|p| p.split_once('=').map(|(k, _)| k.trim()))
            .collect();
        if let Some(k) = keys
            .iter()
            .enumerate()
            .find_map(|(i, k)| keys[..i].contains(k).then_some(k))
        {
            return Err(PsdError(format!(
                "`{text}`: `{k}` is given more than once; give each parameter once"
            )));
        }
        let kv = |key: &str| -> Option<Result<f64, PsdError>> {
            args.split(',').find_map(|p| {
                let (k, v) = p.split_once('=')?;
                (k.trim() == key).then(|| {
                    v.trim()
                        .parse::<f64>()
                        .map_err(|_| PsdError(format!("`{v}` is not a number in `{text}`")))
                })
            })
        };
        let need =
            |key: &str| kv(key).unwrap_or_else(|| Err(PsdError(format!("`{text}` needs {key}=…"))));
        let psd = match kind {
            "iso8608" if args.len() == 1 => RoadPsd::iso8608_class(args.chars().next().unwrap_or(' '))
                .ok_or_else(|| PsdError(format!("unknown ISO 8608 class `{args}`; classes A–H")))?,
            "iso8608" => RoadPsd::Iso8608 {
                gd_n0: need("gd")?,
                w: kv("w").unwrap_or(Ok(2.0))?,
            },
            "sayers" => RoadPsd::Sayers {
                g0_ft: need("g0")?,
                nu0_per_ft: kv("nu0").unwrap_or(Ok(0.05))?,
            },
            "wong" => match WONG_SURFACES.iter().find(|s| s.0 == args) {
                Some(&(_, n, csp)) => RoadPsd::Wong { csp, exponent: n },
                None => RoadPsd::Wong {
                    csp: need("csp").map_err(|_| {
                        PsdError(format!(
                            "`{text}`: give a surface ({}) or csp=…,n=…",
                            WONG_SURFACES.map(|s| s.0).join(", ")
                        ))
                    })?,
                    exponent: need("n")?,
                },
            },
            _ => {
                return Err(PsdError(format!(
                    "unknown road spectrum `{text}`; use iso8608:C, iso8608:gd=…,w=…, sayers:g0=…,nu0=…, or wong:SURFACE"
                )))
            }
        };
        psd.validate()?;
        Ok(psd)
    }

    /// Check the parameters are physical.
    pub fn validate(&self) -> Result<(), PsdError> {
        let pos = |x: f64, what: &str| {
            if x > 0.0 && x.is_finite() {
                Ok(())
            } else {
                Err(PsdError(format!("{what} must be positive, got {x}")))
            }
        };
        match self {
            RoadPsd::Iso8608 { gd_n0, w } => {
                pos(*gd_n0, "Gd(n0)")?;
                pos(*w, "waviness w")
            }
            RoadPsd::Sayers { g0_ft, nu0_per_ft } => {
                pos(*g0_ft, "G0")?;
                if *g0_ft > 1e-2 {
                    return Err(PsdError(format!(
                        "G0 = {g0_ft} ft is far too large: Gillespie's values are 1.25e-5 (rough) and 1.25e-6 (smooth); the OCR text drops the minus sign of the exponent"
                    )));
                }
                if *nu0_per_ft < 0.0 {
                    return Err(PsdError("nu0 must not be negative".into()));
                }
                Ok(())
            }
            RoadPsd::Wong { csp, exponent } => {
                pos(*csp, "Csp")?;
                if !(*exponent >= 0.0 && exponent.is_finite()) {
                    return Err(PsdError(format!("N must be 0 or more, got {exponent}")));
                }
                Ok(())
            }
            RoadPsd::Table { n, gd } => {
                if n.len() < 2 || n.len() != gd.len() {
                    return Err(PsdError(
                        "a PSD table needs at least two (n, Gd) rows".into(),
                    ));
                }
                if n.windows(2).any(|w| w[1] <= w[0]) || n[0] <= 0.0 {
                    return Err(PsdError(
                        "PSD table frequencies must be positive and increasing".into(),
                    ));
                }
                if gd.iter().any(|g| !(*g > 0.0 && g.is_finite())) {
                    return Err(PsdError("PSD table values must be positive".into()));
                }
                Ok(())
            }
        }
    }

    /// One-sided spatial PSD `Gd(n)`, m³, at `n` cycles/m (0 at n ≤ 0).
    pub fn spatial(&self, n: f64) -> f64 {
        if n <= 0.0 {
            return 0.0;
        }
        match self {
            RoadPsd::Iso8608 { gd_n0, w } => gd_n0 * (n / ISO8608_N0).powf(-w),
            RoadPsd::Sayers { g0_ft, nu0_per_ft } => {
                // ν in cycles/ft = n·FT; G(ν) in ft²/(cycle/ft) = ft³; Gd(n) = G(ν)·FT³... per
                // (cycle/m): Gd(n) dn = G(ν) dν with dν = FT·dn → Gd(n) = G(ν)·FT·FT² = G·FT³.
                let nu = n * FT;
                let g = g0_ft * (1.0 + (nu0_per_ft / nu).powi(2))
                    / (2.0 * std::f64::consts::PI * nu).powi(2);
                g * FT.powi(3)
            }
            RoadPsd::Wong { csp, exponent } => csp * n.powf(-exponent),
            RoadPsd::Table { n: ns, gd } => {
                if n < ns[0] || n > ns[ns.len() - 1] {
                    return 0.0;
                }
                let i = ns.partition_point(|x| *x <= n).clamp(1, ns.len() - 1);
                let (x0, x1) = (ns[i - 1].ln(), ns[i].ln());
                let (y0, y1) = (gd[i - 1].ln(), gd[i].ln());
                let t = if x1 > x0 {
                    (n.ln() - x0) / (x1 - x0)
                } else {
                    0.0
                };
                (y0 + t * (y1 - y0)).exp()
            }
        }
    }

    /// Temporal elevation PSD at speed `v` (m/s): `G(f) = Gd(f/v)/v`, m²/Hz.
    pub fn temporal(&self, f: f64, v: f64) -> f64 {
        self.spatial(f / v) / v
    }

    /// Temporal road *velocity* PSD at speed `v`: `(2πf)²·G(f)`, (m/s)²/Hz.
    pub fn velocity(&self, f: f64, v: f64) -> f64 {
        (2.0 * std::f64::consts::PI * f).powi(2) * self.temporal(f, v)
    }

    /// Temporal road *acceleration* PSD at speed `v`: `(2πf)⁴·G(f)`, (m/s²)²/Hz.
    pub fn acceleration(&self, f: f64, v: f64) -> f64 {
        (2.0 * std::f64::consts::PI * f).powi(4) * self.temporal(f, v)
    }

    /// Elevation variance over `[n1, n2]` cycles/m: closed form for power laws, else numerical.
    pub fn variance(&self, n1: f64, n2: f64) -> f64 {
        match self {
            RoadPsd::Iso8608 { gd_n0, w } if (*w - 1.0).abs() > 1e-12 => {
                // ∫ Gd(n0) (n/n0)^−w dn = Gd(n0) n0^w (n^{1−w})/(1−w)
                gd_n0 * ISO8608_N0.powf(*w) * (n2.powf(1.0 - w) - n1.powf(1.0 - w)) / (1.0 - w)
            }
            _ => {
                // Log-spaced Simpson on ln n: ∫ G(n) n d(ln n).
                let m = 4000;
                let (a, b) = (n1.ln(), n2.ln());
                let h = (b - a) / m as f64;
                let g = |x: f64| {
                    let n = x.exp();
                    self.spatial(n) * n
                };
                let mut s = g(a) + g(b);
                for i in 1..m {
                    s += g(a + i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 };
                }
                s * h / 3.0
            }
        }
    }
}

/// The ISO 8608 class whose Gd(n0) band contains `gd_n0` (m³).
pub fn iso8608_class_of(gd_n0: f64) -> char {
    let micro = gd_n0 * 1e6;
    ISO8608_CLASSES
        .iter()
        .find(|c| micro < c.3)
        .map_or('H', |c| c.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn iso_class_c_rms_matches_the_closed_form() {
        let c = RoadPsd::iso8608_class('C').unwrap();
        // σ² = Gd(n0)·n0²·(1/n1 − 1/n2); class C over 0.011–2.83 cycles/m: 15.2 mm.
        let s2 = c.variance(0.011, 2.83);
        let closed = 256e-6 * 0.01 * (1.0 / 0.011 - 1.0 / 2.83);
        assert!((s2 - closed).abs() < 1e-12 * closed);
        assert!((s2.sqrt() * 1e3 - 15.2).abs() < 0.05);
        assert_eq!(c.spatial(0.1), 256e-6);
        assert!((c.spatial(1.0) - 2.56e-6).abs() < 1e-18);
    }

    #[test]
    fn temporal_conversion_and_white_velocity() {
        let c = RoadPsd::iso8608_class('B').unwrap();
        let v = 20.0;
        // w = 2: velocity PSD (2πf)²·G(f) is white, (2π)²·Gd(n0)·n0²·v.
        let white = (2.0 * std::f64::consts::PI).powi(2) * 64e-6 * 0.01 * v;
        for f in [0.5, 3.0, 17.0] {
            let sv = c.velocity(f, v);
            assert!((sv - white).abs() < 1e-12 * white);
            // Acceleration PSD rises as f²: (2πf)²·white.
            let sa = c.acceleration(f, v);
            assert!((sa - (2.0 * std::f64::consts::PI * f).powi(2) * white).abs() < 1e-12 * sa);
        }
        // ∫ G(f) df over [n1 v, n2 v] equals the spatial variance over [n1, n2].
        let (n1, n2) = (0.05, 2.0);
        let mut s = 0.0;
        let m = 200_000;
        let h = (n2 - n1) * v / m as f64;
        for i in 0..m {
            let f = n1 * v + (i as f64 + 0.5) * h;
            s += c.temporal(f, v) * h;
        }
        assert!((s / c.variance(n1, n2) - 1.0).abs() < 1e-6);
    }

    #[test]
    fn classes_and_parsing() {
        assert_eq!(iso8608_class_of(256e-6), 'C');
        assert_eq!(iso8608_class_of(127e-6), 'B');
        assert_eq!(iso8608_class_of(10e-6), 'A');
        assert_eq!(iso8608_class_of(1.0), 'H');
        assert_eq!(
            RoadPsd::parse("iso8608:d").unwrap(),
            RoadPsd::iso8608_class('D').unwrap()
        );
        assert_eq!(
            RoadPsd::parse("iso8608:gd=1e-4,w=2.5").unwrap(),
            RoadPsd::Iso8608 {
                gd_n0: 1e-4,
                w: 2.5
            }
        );
        assert!(RoadPsd::parse("iso8608:Z").is_err());
        assert!(RoadPsd::parse("sayers:g0=1.25e5")
            .unwrap_err()
            .0
            .contains("minus sign"));
        assert!(matches!(
            RoadPsd::parse("wong:smooth-highway").unwrap(),
            RoadPsd::Wong { .. }
        ));
        assert!(RoadPsd::parse("cobblestones").is_err());
    }

    #[test]
    fn sayers_conversion_preserves_variance() {
        // Variance over the same band in ft and in m must agree: ∫ G(ν) dν [ft²] = ∫ Gd(n) dn [m²]/FT².
        let p = RoadPsd::Sayers {
            g0_ft: 1.25e-5,
            nu0_per_ft: 0.05,
        };
        let (n1, n2) = (0.05, 2.0); // cycles/m
        let var_m2 = p.variance(n1, n2);
        let (nu1, nu2) = (n1 * FT, n2 * FT);
        let m = 200_000;
        let h = (nu2 - nu1) / m as f64;
        let mut var_ft2 = 0.0;
        for i in 0..m {
            let nu = nu1 + (i as f64 + 0.5) * h;
            var_ft2 += 1.25e-5 * (1.0 + (0.05 / nu).powi(2))
                / (2.0 * std::f64::consts::PI * nu).powi(2)
                * h;
        }
        assert!((var_m2 / (var_ft2 * FT * FT) - 1.0).abs() < 1e-6);
    }

    #[test]
    fn table_interpolates_in_log_log() {
        let t = RoadPsd::Table {
            n: vec![0.1, 1.0],
            gd: vec![1e-4, 1e-6],
        };
        t.validate().unwrap();
        assert!((t.spatial(0.316_227_766_016_837_94) - 1e-5).abs() < 1e-15);
        assert_eq!(t.spatial(2.0), 0.0);
    }
}
