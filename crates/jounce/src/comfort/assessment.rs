//! Health and comfort assessment of ISO 2631-1 results (values from the shared reference §2;
//! thresholds marked there as unverified are reported as such).

use serde::Serialize;

/// Daily exposure `A(8) = a·√(T/8 h)`, m/s², with `T` in hours.
pub fn a8(a: f64, hours: f64) -> f64 {
    a * (hours / 8.0).sqrt()
}

/// Directive 2002/44/EC whole-body status.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum DirectiveStatus {
    /// Below the action value (A(8) 0.5 m/s², VDV 9.1 m/s^1.75).
    BelowAction,
    /// At or above the action value, below the limit.
    AboveAction,
    /// At or above the limit value (A(8) 1.15 m/s², VDV 21 m/s^1.75).
    AboveLimit,
}

impl DirectiveStatus {
    /// The name as serialised (`below-action`, `above-action`, `above-limit`).
    pub fn label(self) -> &'static str {
        match self {
            DirectiveStatus::BelowAction => "below-action",
            DirectiveStatus::AboveAction => "above-action",
            DirectiveStatus::AboveLimit => "above-limit",
        }
    }
}

/// Status of a daily exposure A(8) (m/s²) under Directive 2002/44/EC.
pub fn directive_a8(a8: f64) -> DirectiveStatus {
    if a8 >= 1.15 {
        DirectiveStatus::AboveLimit
    } else if a8 >= 0.5 {
        DirectiveStatus::AboveAction
    } else {
        DirectiveStatus::BelowAction
    }
}

/// Status of a daily VDV (m/s^1.75) under Directive 2002/44/EC.
pub fn directive_vdv(vdv: f64) -> DirectiveStatus {
    if vdv >= 21.0 {
        DirectiveStatus::AboveLimit
    } else if vdv >= 9.1 {
        DirectiveStatus::AboveAction
    } else {
        DirectiveStatus::BelowAction
    }
}

/// Where a value lies relative to the health guidance caution zone.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Zone {
    /// Below: health effects not clearly documented.
    Below,
    /// In the caution zone.
    Caution,
    /// Above: health risks likely.
    Above,
}

impl Zone {
    /// The name as serialised (`below`, `caution`, `above`).
    pub fn label(self) -> &'static str {
        match self {
            Zone::Below => "below",
            Zone::Caution => "caution",
            Zone::Above => "above",
        }
    }
}

/// The caution-zone bounds (m/s²) for an exposure of `hours`, anchored at 8 h to
/// `(lower, upper)` (0.43, 0.86 in most sources; 0.45, 0.90 in others — unverified), by
/// ISO 2631-1 Annex B eq. B.1 (`a·T^½` constant) or B.2 (`a·T^¼` constant).
pub fn caution_zone(hours: f64, eq_b2: bool, anchor: (f64, f64)) -> (f64, f64) {
    let f = if eq_b2 {
        (8.0 / hours).powf(0.25)
    } else {
        (8.0 / hours).sqrt()
    };
    (anchor.0 * f, anchor.1 * f)
}

/// Classify `a_w` for `hours` of exposure against the zone of [`caution_zone`].
pub fn zone(a_w: f64, hours: f64, eq_b2: bool, anchor: (f64, f64)) -> Zone {
    let (lo, hi) = caution_zone(hours, eq_b2, anchor);
    if a_w < lo {
        Zone::Below
    } else if a_w <= hi {
        Zone::Caution
    } else {
        Zone::Above
    }
}

/// VDV caution zone 8.5–17 m/s^1.75.
pub fn zone_vdv(vdv: f64) -> Zone {
    if vdv < 8.5 {
        Zone::Below
    } else if vdv <= 17.0 {
        Zone::Caution
    } else {
        Zone::Above
    }
}

/// Likely reactions in public transport (ISO 2631-1 Annex C; the bands overlap on purpose).
pub fn comfort_reactions(a_v: f64) -> Vec<&'static str> {
    const BANDS: [(f64, f64, &str); 6] = [
        (0.0, 0.315, "not uncomfortable"),
        (0.315, 0.63, "a little uncomfortable"),
        (0.5, 1.0, "fairly uncomfortable"),
        (0.8, 1.6, "uncomfortable"),
        (1.25, 2.5, "very uncomfortable"),
        (2.0, f64::INFINITY, "extremely uncomfortable"),
    ];
    BANDS
        .iter()
        .filter(|(lo, hi, _)| a_v >= *lo && a_v < *hi)
        .map(|b| b.2)
        .collect()
}

/// Motion sickness dose value `MSDV = a_w·√T` (Wf-weighted RMS, T in s), m/s^1.5, and the
/// percentage who may vomit ≈ MSDV/3 (unverified).
pub fn msdv(a_w_f: f64, seconds: f64) -> (f64, f64) {
    let m = a_w_f * seconds.sqrt();
    (m, m / 3.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exposure_and_directive() {
        assert!((a8(1.0, 2.0) - 0.5).abs() < 1e-15);
        assert_eq!(directive_a8(0.49), DirectiveStatus::BelowAction);
        assert_eq!(directive_a8(0.5), DirectiveStatus::AboveAction);
        assert_eq!(directive_a8(1.2), DirectiveStatus::AboveLimit);
        assert_eq!(directive_vdv(10.0), DirectiveStatus::AboveAction);
        for s in [
            DirectiveStatus::BelowAction,
            DirectiveStatus::AboveAction,
            DirectiveStatus::AboveLimit,
        ] {
            assert_eq!(serde_json::to_value(s).unwrap(), s.label());
        }
        for z in [Zone::Below, Zone::Caution, Zone::Above] {
            assert_eq!(serde_json::to_value(z).unwrap(), z.label());
        }
    }

    #[test]
    fn caution_zones() {
        let (lo, hi) = caution_zone(8.0, false, (0.43, 0.86));
        assert_eq!((lo, hi), (0.43, 0.86));
        // B.1: a·√T constant → at 2 h the bounds double.
        let (lo2, hi2) = caution_zone(2.0, false, (0.43, 0.86));
        assert!((lo2 - 0.86).abs() < 1e-12 && (hi2 - 1.72).abs() < 1e-12);
        // B.2: a·T^¼ constant → at 0.5 h ×2.
        let (lo3, _) = caution_zone(0.5, true, (0.43, 0.86));
        assert!((lo3 - 0.86).abs() < 1e-12);
        assert_eq!(zone(0.6, 8.0, false, (0.43, 0.86)), Zone::Caution);
        assert_eq!(zone(0.9, 8.0, false, (0.45, 0.90)), Zone::Caution);
        assert_eq!(zone_vdv(20.0), Zone::Above);
    }

    #[test]
    fn reactions_overlap() {
        assert_eq!(comfort_reactions(0.2), vec!["not uncomfortable"]);
        assert_eq!(
            comfort_reactions(0.55),
            vec!["a little uncomfortable", "fairly uncomfortable"]
        );
        assert_eq!(comfort_reactions(3.0), vec!["extremely uncomfortable"]);
        let (m, pct) = msdv(0.5, 3600.0);
        assert!((m - 30.0).abs() < 1e-12 && (pct - 10.0).abs() < 1e-12);
    }
}
