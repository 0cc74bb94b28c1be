//! ISO 2631:1985 time-dependent exposure boundaries (status: **unverified** — the standard is
//! withdrawn and paywalled; the values are the public transcription in the shared reference §3,
//! kept as data that can be corrected), Janeway's criterion (unverified) and absorbed power
//! (Pradko & Lee; verified as used by Project Chrono).

use std::f64::consts::PI;

use faer::c64;
use serde::Serialize;

/// Status printed with every result from this module's boundary tables.
pub const STATUS_1985: &str = "unverified (ISO 2631:1985 public transcription)";

/// Exposure times of the boundaries, in hours, with labels.
pub const EXPOSURES: [(&str, f64); 9] = [
    ("24 h", 24.0),
    ("16 h", 16.0),
    ("8 h", 8.0),
    ("4 h", 4.0),
    ("2.5 h", 2.5),
    ("1 h", 1.0),
    ("25 min", 25.0 / 60.0),
    ("16 min", 16.0 / 60.0),
    ("1 min", 1.0 / 60.0),
];

/// Vertical fatigue-decreased-proficiency plateau a_p (m/s² r.m.s., 4–8 Hz) per exposure.
pub const VERTICAL_AP: [f64; 9] = [0.14, 0.212, 0.315, 0.53, 0.71, 1.18, 1.80, 2.12, 2.80];
/// Horizontal plateau a_p (1–2 Hz) per exposure.
pub const HORIZONTAL_AP: [f64; 9] = [0.10, 0.15, 0.224, 0.355, 0.50, 0.85, 1.25, 1.50, 2.0];

/// Which boundary.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Boundary {
    /// Fatigue-decreased proficiency.
    Fdp,
    /// Exposure limit = 2 × FDP.
    ExposureLimit,
    /// Reduced comfort = FDP / 3.15.
    ReducedComfort,
}

/// Direction of the vibration.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Direction {
    /// z (foot/seat to head).
    Vertical,
    /// x or y.
    Horizontal,
}

/// The boundary (m/s² r.m.s.) at `f` Hz (1–80 Hz) for exposure index `e` of [`EXPOSURES`];
/// `None` outside 1–80 Hz.
pub fn boundary(kind: Boundary, dir: Direction, e: usize, f: f64) -> Option<f64> {
    if !(1.0..=80.0).contains(&f) {
        return None;
    }
    let fdp = match dir {
        Direction::Vertical => {
            let ap = VERTICAL_AP[e];
            if f < 4.0 {
                ap * (4.0 / f).sqrt()
            } else if f <= 8.0 {
                ap
            } else {
                ap * f / 8.0
            }
        }
        Direction::Horizontal => {
            let ap = HORIZONTAL_AP[e];
            if f <= 2.0 {
                ap
            } else {
                ap * f / 2.0
            }
        }
    };
    Some(match kind {
        Boundary::Fdp => fdp,
        Boundary::ExposureLimit => 2.0 * fdp,
        Boundary::ReducedComfort => fdp / 3.15,
    })
}

/// Labels of the exposures whose boundary an r.m.s. acceleration `a` at `f` exceeds.
pub fn exceeded(kind: Boundary, dir: Direction, f: f64, a: f64) -> Vec<&'static str> {
    EXPOSURES
        .iter()
        .enumerate()
        .filter(|(e, _)| boundary(kind, dir, *e, f).is_some_and(|b| a > b))
        .map(|(_, (l, _))| *l)
        .collect()
}

/// Janeway's limit for a sinusoid of displacement amplitude `amp` (m) at `f` Hz: the ratio of the
/// relevant quantity to its limit (> 1 fails). 1–6 Hz: peak jerk A·ω³ ≤ 12.6 m/s³; 6–20 Hz: peak
/// acceleration A·ω² ≤ 0.33 m/s²; 20–60 Hz: peak velocity A·ω ≤ 2.7 mm/s. `None` outside 1–60 Hz.
pub fn janeway_ratio(f: f64, amp: f64) -> Option<f64> {
    let w = 2.0 * PI * f;
    if (1.0..6.0).contains(&f) {
        Some(amp * w.powi(3) / 12.6)
    } else if (6.0..20.0).contains(&f) {
        Some(amp * w * w / 0.33)
    } else if (20.0..=60.0).contains(&f) {
        Some(amp * w / 2.7e-3)
    } else {
        None
    }
}

/// Absorbed-power transfer function (vertical): `H(s) = 14.5·s·(s + 44)/((s + 63)(s² + 24s + 750))`
/// from seat acceleration in ft/s² to the power signal; `P = mean(y²)` in W.
pub fn absorbed_power_tf(f: f64) -> c64 {
    let s = c64::new(0.0, 2.0 * PI * f);
    s * (s + 44.0) * 14.5 / ((s + 63.0) * (s * s + s * 24.0 + 750.0))
}

/// Absorbed power (W) of a sinusoidal vertical acceleration of amplitude `a` m/s² at `f` Hz.
pub fn absorbed_power_sine(f: f64, a: f64) -> f64 {
    let a_ft = a / 0.3048;
    absorbed_power_tf(f).norm_sqr() * a_ft * a_ft / 2.0
}

/// Absorbed power (W) from a one-sided acceleration PSD `(f, S)` in (m/s²)²/Hz (trapezoidal rule).
pub fn absorbed_power_psd(f: &[f64], s: &[f64]) -> f64 {
    let y: Vec<f64> = f
        .iter()
        .zip(s)
        .map(|(fi, si)| absorbed_power_tf(*fi).norm_sqr() * si / (0.3048 * 0.3048))
        .collect();
    (1..f.len())
        .map(|i| 0.5 * (y[i] + y[i - 1]) * (f[i] - f[i - 1]))
        .sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn boundary_shapes() {
        // 8 h vertical FDP: 0.315 plateau, ×√(4/f) below 4 Hz, ×f/8 above 8 Hz.
        let e8 = 2;
        assert_eq!(
            boundary(Boundary::Fdp, Direction::Vertical, e8, 6.0),
            Some(0.315)
        );
        assert!(
            (boundary(Boundary::Fdp, Direction::Vertical, e8, 1.0).unwrap() - 0.63).abs() < 1e-12
        );
        assert!(
            (boundary(Boundary::Fdp, Direction::Vertical, e8, 16.0).unwrap() - 0.63).abs() < 1e-12
        );
        assert!(
            (boundary(Boundary::ExposureLimit, Direction::Vertical, 0, 5.0).unwrap() - 0.28).abs()
                < 1e-12
        );
        assert!(
            (boundary(Boundary::ReducedComfort, Direction::Horizontal, 8, 1.5).unwrap()
                - 2.0 / 3.15)
                .abs()
                < 1e-12
        );
        assert_eq!(boundary(Boundary::Fdp, Direction::Vertical, 0, 0.5), None);
        // Longer exposure, lower boundary; a given level exceeds the long ones first.
        assert_eq!(
            exceeded(Boundary::Fdp, Direction::Vertical, 5.0, 0.3),
            vec!["24 h", "16 h"]
        );
    }

    #[test]
    fn janeway_and_absorbed_power() {
        // At 3 Hz the jerk limit 12.6 m/s³ is reached at A = 12.6/(2π·3)³.
        let a = 12.6 / (2.0 * PI * 3.0).powi(3);
        assert!((janeway_ratio(3.0, a).unwrap() - 1.0).abs() < 1e-12);
        assert!(
            (janeway_ratio(10.0, 0.33 / (2.0 * PI * 10.0).powi(2)).unwrap() - 1.0).abs() < 1e-12
        );
        assert_eq!(janeway_ratio(0.5, 1.0), None);
        // H(s) at s → 0 vanishes, at high frequency → 14.5/s.
        assert!(absorbed_power_tf(1e-6).norm() < 1e-6);
        let f = 1e4;
        let h = absorbed_power_tf(f).norm();
        assert!((h * 2.0 * PI * f / 14.5 - 1.0).abs() < 2e-2);
        // Sine and PSD forms agree: a narrow PSD line carrying a²/2.
        let (f0, amp) = (4.0, 1.0);
        let df = 1e-4;
        let p = absorbed_power_psd(&[f0 - df, f0, f0 + df], &[0.0, amp * amp / 2.0 / df, 0.0]);
        assert!((p / absorbed_power_sine(f0, amp) - 1.0).abs() < 1e-6);
    }
}
