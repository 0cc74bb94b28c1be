//! Driveline excitation (seed S2): driveshaft imbalance at wheel speed × final drive and the
//! cross-type (Cardan, Hooke) universal joint.
//!
//! A joint at angle θ driven at input angle φ turns its output at
//! `ω_o/ω_i = cos θ / (1 − sin²θ·sin²φ)` (S2 eq. 5-6), between `cos θ` and `1/cos θ` (eq. 5-7),
//! twice per revolution. With `t = tan(θ/2)` the ratio is exactly
//! `1 − 2t²·cos 2φ + 2t⁴·cos 4φ − …` (the Fourier series of `1/(a + b·cos x)`), so the mean
//! output speed equals the input speed and the second-order speed variation is `2·tan²(θ/2)`
//! of the input speed. Two joints with equal angles whose intermediate-shaft yokes are in phase
//! cancel: the second undoes the first.

use std::f64::consts::PI;

/// Output/input speed ratio of a cross-type joint at angle `theta` (rad), driving-yoke angle
/// `phi` (rad): `cos θ / (1 − sin²θ·sin²φ)`.
pub fn ujoint_ratio(theta: f64, phi: f64) -> f64 {
    let (s, sp) = (theta.sin(), phi.sin());
    theta.cos() / (1.0 - s * s * sp * sp)
}

/// The largest speed ratio over a revolution, `1/cos θ` (at φ = 90° and 270°).
pub fn ujoint_max_ratio(theta: f64) -> f64 {
    1.0 / theta.cos()
}

/// Output-yoke angle of a joint at angle `theta` for driving-yoke angle `phi`:
/// `tan φ_o = cos θ · tan φ` (whose derivative is the ratio of eq. 5-6), continuous in `phi`.
pub fn ujoint_output_angle(theta: f64, phi: f64) -> f64 {
    // atan2 gives the branch of φ's half-turn; add back whole turns.
    let turns = (phi / (2.0 * PI)).floor();
    let base = phi - turns * 2.0 * PI;
    let out = (base.sin() * theta.cos()).atan2(base.cos());
    let out = if out < 0.0 { out + 2.0 * PI } else { out };
    // Keep within half a turn of the input (the output never leads by more than a few degrees).
    let out = if out - base > PI {
        out - 2.0 * PI
    } else if base - out > PI {
        out + 2.0 * PI
    } else {
        out
    };
    out + turns * 2.0 * PI
}

/// Second-order amplitude of the output speed of one joint, as a fraction of the input speed:
/// `2·tan²(θ/2)` (from the exact Fourier series of eq. 5-6).
pub fn second_order_speed_fraction(theta: f64) -> f64 {
    let t = (theta / 2.0).tan();
    2.0 * t * t
}

/// Output/input speed ratio of two joints in series (angles `theta1`, `theta2`) at driving-yoke
/// angle `phi`. `phased`: the yokes of the intermediate shaft lie in one plane (the second
/// joint's driving yoke a quarter turn from the first's in the formula's convention), so that
/// equal angles cancel; otherwise the second joint's driving yoke is in line with the first's
/// and the variations add.
pub fn two_joint_ratio(theta1: f64, theta2: f64, phi: f64, phased: bool) -> f64 {
    let offset = if phased { PI / 2.0 } else { 0.0 };
    let mid = ujoint_output_angle(theta1, phi);
    ujoint_ratio(theta1, phi) * ujoint_ratio(theta2, mid + offset)
}

/// Second-order amplitude (fraction of input speed) of a one- or two-joint driveline, from a
/// 256-point discrete Fourier transform of the exact ratio over one revolution.
pub fn second_order_fraction_of(ratio: impl Fn(f64) -> f64) -> f64 {
    const N: usize = 256;
    let (mut re, mut im) = (0.0, 0.0);
    for i in 0..N {
        let phi = 2.0 * PI * i as f64 / N as f64;
        let r = ratio(phi);
        re += r * (2.0 * phi).cos();
        im += r * (2.0 * phi).sin();
    }
    2.0 * (re * re + im * im).sqrt() / N as f64
}

/// Second-order torque amplitude, N·m, that the speed variation of one joint puts on a driven
/// inertia `inertia` (kg·m²) at shaft speed `omega` (rad/s): `J·d(ω_o)/dt` with
/// `ω_o = ω(1 − 2t²·cos 2ωt)`, i.e. `4·J·ω²·tan²(θ/2)`.
pub fn second_order_torque(inertia: f64, omega: f64, fraction: f64) -> f64 {
    2.0 * inertia * omega * omega * fraction
}

/// Peak of the secondary couple, N·m, on the supports of a joint transmitting `torque` at angle
/// `theta`: `T·tan θ`. Its in-plane component swings at twice shaft speed; jounce takes that
/// swing as `½·T·tan θ` at second order (an approximation, see docs/excitation.md).
pub fn secondary_couple_peak(torque: f64, theta: f64) -> f64 {
    torque * theta.tan()
}

/// Rotating-imbalance force amplitude, N: `m·e·ω²` (`me` in kg·m, `omega` in rad/s).
pub fn imbalance_force(me: f64, omega: f64) -> f64 {
    me * omega * omega
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn output_angle_is_continuous_and_returns_to_the_input_each_quarter() {
        let th = 20f64.to_radians();
        let mut prev = ujoint_output_angle(th, 0.0);
        for i in 1..2000 {
            let phi = i as f64 * 0.01;
            let o = ujoint_output_angle(th, phi);
            assert!(o > prev && o - prev < 0.02, "at {phi}: {prev} → {o}");
            prev = o;
        }
        for k in 0..8 {
            let phi = k as f64 * PI / 2.0;
            assert!((ujoint_output_angle(th, phi) - phi).abs() < 1e-12);
        }
    }
}
