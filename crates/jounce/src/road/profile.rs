//! Measured or synthetic longitudinal profiles: checks, resampling, moving average.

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

/// Linear interpolation of `(x, z)` onto `x[0], x[0] + dx, …` up to the last position.
pub fn resample(x: &[f64], z: &[f64], dx: f64) -> Result<(Vec<f64>, Vec<f64>), ProfileError> {
    check(x, z)?;
    if dx.is_nan() || dx <= 0.0 {
        return Err(ProfileError("the resampling step must be positive".into()));
    }
    let n = ((x[x.len() - 1] - x[0]) / dx).floor() as usize + 1;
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

#[cfg(test)]
mod tests {
    use super::*;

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
