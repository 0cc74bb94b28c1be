//! Engine excitation (seed S2): the firing frequency and the torque pulsation at its harmonics.
//!
//! A four-stroke engine fires every cylinder once per two revolutions, so the firing frequency
//! is `cylinders · rpm/60 / (strokes/2)`: a four-cylinder four-stroke at idle (600 rpm) fires at
//! 20 Hz, S2's worst case for mount isolation.

/// Firing frequency, Hz: `cylinders · (rpm/60) · 2/strokes`.
pub fn firing_hz(cylinders: u32, strokes: u32, rpm: f64) -> f64 {
    cylinders as f64 * rpm / 60.0 * 2.0 / strokes as f64
}

/// Engine speed, rpm, at which the firing frequency is `hz` (the inverse of [`firing_hz`]).
pub fn rpm_for_firing(cylinders: u32, strokes: u32, hz: f64) -> f64 {
    hz * 60.0 * strokes as f64 / (2.0 * cylinders as f64)
}

/// Amplitude of firing harmonic `k` (1 = the firing frequency) when the first is `first` and
/// each next one is `decay` times the one before.
pub fn harmonic_amplitude(first: f64, decay: f64, k: u32) -> f64 {
    first * decay.powi(k as i32 - 1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn firing_frequency_of_s2s_idling_four_cylinder() {
        // 4 cylinders, 4 strokes, 600 rpm: 10 rev/s, 2 firings per rev = 20 Hz.
        assert_eq!(firing_hz(4, 4, 600.0), 20.0);
        // A two-stroke single fires once per revolution.
        assert_eq!(firing_hz(1, 2, 3000.0), 50.0);
        assert_eq!(rpm_for_firing(4, 4, 20.0), 600.0);
        assert!((harmonic_amplitude(50.0, 0.5, 3) - 12.5).abs() < 1e-12);
    }
}
