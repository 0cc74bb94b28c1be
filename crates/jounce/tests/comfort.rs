//! Seeds S1/S4: driver and passenger on the 4.5 m / 50 mm sinusoidal road against the ISO 2631:1985
//! boundaries.

use std::f64::consts::PI;

use jounce::comfort::iso2631_1985::{boundary, exceeded, Boundary, Direction};
use jounce::frequency::sweep::sinusoidal_road;
use jounce::frequency::{FrequencyResponse, TrackCoupling};
use jounce::model::presets;

#[test]
fn seat_accelerations_on_the_sinusoidal_road() {
    let m = presets::load("full-car-10dof").unwrap().unwrap();
    let frf = FrequencyResponse::new(&m).unwrap();
    let chans: Vec<_> = [
        "seat_driver.z",
        "seat_driver.z.acc",
        "seat_passenger.z",
        "seat_passenger.z.acc",
    ]
    .iter()
    .map(|c| m.channel(c).unwrap())
    .collect();
    let speeds: Vec<f64> = (1..=200).map(|v| v as f64 / 3.6).collect();
    let r = sinusoidal_road(&frf, 4.5, 0.05, &speeds, TrackCoupling::InPhase, &chans).unwrap();
    for (disp, acc) in [(0, 1), (2, 3)] {
        for i in 0..speeds.len() {
            // Steady sinusoid: RMS acceleration = (2πf)²·amplitude/√2 (second derivation).
            let w = 2.0 * PI * r.frequency_hz[i];
            let from_disp = w * w * r.outputs[disp].amplitude[i] / 2f64.sqrt();
            assert!((r.outputs[acc].rms[i] / from_disp - 1.0).abs() < 1e-9);
        }
    }
    // At 34 km/h (2.1 Hz, the driver-seat resonance) the driver's RMS exceeds even the 1-minute
    // fatigue-decreased-proficiency boundary, 2.8·√(4/2.1) m/s².
    let i34 = 33;
    let (f, a) = (r.frequency_hz[i34], r.outputs[1].rms[i34]);
    let one_min = boundary(Boundary::Fdp, Direction::Vertical, 8, f).unwrap();
    assert!((one_min - 2.8 * (4.0 / f).sqrt()).abs() < 1e-12);
    assert!(a > one_min, "{a} vs {one_min}");
    assert_eq!(exceeded(Boundary::Fdp, Direction::Vertical, f, a).len(), 9);
    // At 5 km/h (0.31 Hz) the boundaries (1–80 Hz) do not apply.
    assert!(exceeded(
        Boundary::Fdp,
        Direction::Vertical,
        r.frequency_hz[4],
        r.outputs[1].rms[4]
    )
    .is_empty());
}
