//! The universal joint's secondary couple from the statics of the cross, against the formula
//! jounce uses (`driveline::secondary_couple_peak`, `½·T·tan θ` at second order).
//!
//! Statics: input shaft along x0 = (1, 0, 0), output along x1 = (cos θ, sin θ, 0); the input
//! yoke's pins along e1 = (0, cos φ, sin φ), the output yoke's along e2 ⊥ x1, e1. The massless
//! cross takes from each yoke a moment with no component along that yoke's pins, and the two
//! balance, so both lie along n = e1 × e2. The input moment's axial part is the input torque T;
//! the rest, perpendicular to the input shaft, is the secondary couple on the input supports.

use std::f64::consts::PI;

use jounce::excitation::driveline::{secondary_couple_peak, ujoint_ratio};
use jounce::excitation::Operating;
use jounce::excitation::Source;
use jounce::model::presets;

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// (secondary couple on the input supports, output torque) for input torque `t`.
fn statics(t: f64, theta: f64, phi: f64) -> ([f64; 3], f64) {
    let x0 = [1.0, 0.0, 0.0];
    let x1 = [theta.cos(), theta.sin(), 0.0];
    let e1 = [0.0, phi.cos(), phi.sin()];
    let e2 = cross(x1, e1);
    let n = cross(e1, e2);
    let lambda = t / dot(n, x0);
    let m: Vec<f64> = n.iter().map(|v| lambda * v).collect();
    let couple = [m[0] - t * x0[0], m[1] - t * x0[1], m[2] - t * x0[2]];
    (couple, lambda * dot(n, x1) / dot(x1, x1).sqrt())
}

#[test]
fn secondary_couple_from_the_statics_of_the_cross_equals_the_formula() {
    let t = 200.0;
    for deg in [4.0, 8.0, 15.0, 30.0] {
        let theta = f64::to_radians(deg);
        let n = 256;
        let (mut peak, mut y2, mut z2, mut ymean) = (0.0f64, (0.0, 0.0), (0.0, 0.0), 0.0);
        for k in 0..n {
            let phi = 2.0 * PI * k as f64 / n as f64;
            let (c, t_out) = statics(t, theta, phi);
            // No axial part left: the couple is perpendicular to the input shaft.
            assert!(c[0].abs() < 1e-9 * t);
            peak = peak.max((c[1] * c[1] + c[2] * c[2]).sqrt());
            // Power passes: T_out·ω_out = T·ω_in, with the ratio of eq. 5-6 (its φ counted
            // from the other yoke arm, a quarter turn on).
            let ratio = ujoint_ratio(theta, phi + PI / 2.0);
            assert!((t_out * ratio / t - 1.0).abs() < 1e-12, "{deg}° at {phi}");
            let (cs, sn) = ((2.0 * phi).cos(), (2.0 * phi).sin());
            y2 = (y2.0 + c[1] * cs, y2.1 + c[1] * sn);
            z2 = (z2.0 + c[2] * cs, z2.1 + c[2] * sn);
            ymean += c[1];
        }
        let amp = |(a, b): (f64, f64)| 2.0 * (a * a + b * b).sqrt() / n as f64;
        let want_peak = secondary_couple_peak(t, theta);
        assert!(
            (peak - want_peak).abs() < 1e-9 * want_peak,
            "{deg}°: {peak}"
        );
        // Second order: ½·T·tan θ about the in-plane axis (y) and the normal (z); the in-plane
        // component also has a mean of ½·T·tan θ.
        for (what, a) in [("y", amp(y2)), ("z", amp(z2))] {
            assert!(
                (a - 0.5 * want_peak).abs() < 1e-9 * want_peak,
                "{deg}° {what}: {a}"
            );
        }
        assert!((ymean / n as f64 - 0.5 * want_peak).abs() < 1e-9 * want_peak);
    }
}

#[test]
fn the_ujoint_source_puts_half_the_peak_couple_at_second_order() {
    // With no driven inertia, the only load is the secondary couple: ½·T·tan 8° on the body.
    let m = presets::load("full-car-7dof").unwrap().unwrap();
    let s: Source = "ujoint:angle=8deg,ratio=3.55,inertia=0,torque=300N·m,on=body,axis=y"
        .parse()
        .unwrap();
    let h = s
        .harmonics(
            &m,
            Operating {
                speed_mps: 20.0,
                progress: 0.0,
            },
        )
        .unwrap();
    let couple = h[0]
        .loads
        .iter()
        .find(|l| l.what.contains("secondary"))
        .unwrap();
    let want = 0.5 * 300.0 * f64::to_radians(8.0).tan();
    assert!((couple.amplitude.norm() - want).abs() < 1e-12 * want);
    // At twice the shaft speed: 2 × 3.55 × the wheel frequency.
    let fw = 20.0 / (2.0 * PI * 0.3);
    assert!((h[0].frequency_hz - 2.0 * 3.55 * fw).abs() < 1e-9);
}
