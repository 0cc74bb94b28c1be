//! Size limits every request is checked against before any work is done, so that an absurd
//! number (`--points 1e8`, `--dt 1e-9`, `--fs 1e20`) is refused with the numbers and the fix
//! instead of exhausting memory or running for days; and the check that a result holds only
//! finite numbers before it is returned.

use crate::error::{Error, Result};

/// Most points of a frequency grid, a speed sweep or an element curve.
pub const MAX_POINTS: usize = 1_000_000;
/// Most samples of a synthesised, shaped or resampled road profile (per track).
pub const MAX_SAMPLES: usize = crate::road::profile::MAX_SAMPLES;
/// Most time steps of a simulation.
pub const MAX_STEPS: f64 = 5e7;
/// Most bytes a study may allocate for one buffer family (spectra, windows).
pub const MAX_BYTES: f64 = 2.0 * (1u64 << 30) as f64;

/// Refuse `n` (a count, possibly not an integer or not finite) above `limit`, naming `field`,
/// what is counted and how to get under the limit.
pub fn count(field: &str, what: &str, n: f64, limit: f64, help: &str) -> Result<()> {
    if n.is_nan() || n > limit {
        return Err(Error::invalid_with_help(
            field,
            format!("{what}: {n:.3e}, above the limit of {limit:.0e}"),
            help,
        ));
    }
    Ok(())
}

/// Refuse a value that is not finite or not above zero.
pub fn positive(field: &str, v: f64) -> Result<()> {
    if !(v.is_finite() && v > 0.0) {
        return Err(Error::invalid(
            field,
            format!("must be positive (a finite number above zero), got {v}"),
        ));
    }
    Ok(())
}

/// Refuse a value that is not finite or below zero.
pub fn non_negative(field: &str, v: f64) -> Result<()> {
    if !(v.is_finite() && v >= 0.0) {
        return Err(Error::invalid(
            field,
            format!("must not be negative (and must be finite), got {v}"),
        ));
    }
    Ok(())
}

/// Refuse a value that is not finite.
pub fn finite(field: &str, v: f64) -> Result<()> {
    if !v.is_finite() {
        return Err(Error::invalid(
            field,
            format!("must be a finite number, got {v}"),
        ));
    }
    Ok(())
}

/// An error if any of `values` is not finite: `what` names the result, `cause` the likely
/// reason (a result with NaN or ±∞ is never returned as numbers).
pub fn finite_result<'a>(
    what: &str,
    values: impl IntoIterator<Item = &'a f64>,
    cause: &str,
) -> Result<()> {
    if let Some(v) = values.into_iter().find(|v| !v.is_finite()) {
        return Err(Error::Unreliable {
            message: format!("{what} is not finite ({v})"),
            help: cause.into(),
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_and_values() {
        assert!(count("points", "grid points", 1e6, 1e6, "").is_ok());
        let e = count("points", "grid points", 1e8, 1e6, "use fewer").unwrap_err();
        assert!(e.to_string().contains("1.000e8"), "{e}");
        assert_eq!(e.help(), Some("use fewer"));
        assert!(count("points", "n", f64::NAN, 1e6, "").is_err());
        assert!(positive("fs", 0.0).is_err());
        assert!(positive("fs", f64::INFINITY).is_err());
        assert!(positive("fs", 1.0).is_ok());
        assert!(non_negative("skip", -1.0).is_err());
        assert!(non_negative("skip", f64::NAN).is_err());
        assert!(non_negative("skip", 0.0).is_ok());
        assert!(finite("x", f64::NEG_INFINITY).is_err());
        assert!(finite_result("H", &[1.0, f64::NAN], "why").is_err());
        assert!(finite_result("H", &[1.0, -2.0], "why").is_ok());
    }
}
