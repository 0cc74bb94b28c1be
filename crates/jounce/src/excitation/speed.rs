//! Vehicle speed → rotation speeds: the wheel from the rolling radius, the driveshaft through the
//! final drive, the engine through the gear. Every on-board source is driven by one of these.

use std::f64::consts::PI;

/// Rolling radius used when a source gives none, m (a passenger-car tyre: 100 km/h turns the
/// wheel at 14.7 Hz, inside S2's "10–15 Hz at highway speed").
pub const DEFAULT_ROLLING_RADIUS: f64 = 0.30;

/// Wheel rotation frequency, Hz, at vehicle speed `speed_mps` for rolling radius `radius_m`:
/// `V / (2π·r)`.
pub fn wheel_hz(speed_mps: f64, radius_m: f64) -> f64 {
    speed_mps / (2.0 * PI * radius_m)
}

/// Driveshaft rotation frequency, Hz: wheel speed × the numerical ratio of the final drive.
pub fn shaft_hz(speed_mps: f64, radius_m: f64, final_drive: f64) -> f64 {
    wheel_hz(speed_mps, radius_m) * final_drive
}

/// Engine speed, rpm, at vehicle speed through the final drive and the gear ratio.
pub fn engine_rpm(speed_mps: f64, radius_m: f64, final_drive: f64, gear: f64) -> f64 {
    shaft_hz(speed_mps, radius_m, final_drive) * gear * 60.0
}

/// Vehicle speed, m/s, at which the engine turns at `rpm` (the inverse of [`engine_rpm`]).
pub fn road_speed(rpm: f64, radius_m: f64, final_drive: f64, gear: f64) -> f64 {
    rpm / 60.0 / (gear * final_drive) * 2.0 * PI * radius_m
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rotation_speeds_follow_the_rolling_radius_and_ratios() {
        // 100 km/h on a 0.3 m radius: 27.78 / (2π·0.3) = 14.74 Hz.
        let v = 100.0 / 3.6;
        assert!((wheel_hz(v, 0.3) - 14.736).abs() < 1e-3);
        assert!((shaft_hz(v, 0.3, 3.55) - 3.55 * 14.736).abs() < 1e-2);
        let rpm = engine_rpm(v, 0.3, 3.55, 1.0);
        assert!((road_speed(rpm, 0.3, 3.55, 1.0) - v).abs() < 1e-9);
    }
}
