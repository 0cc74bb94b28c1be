//! Pulse responses of the damped Duffing oscillator of seed S3,
//! `ẍ + 2γẋ + Ω²x + εx³ = f(t)` from rest, by RK4 and by the ultraspherical polynomial
//! approximation after the transformation by the linear pulse response
//! (Srirangarajan & Srinivasan; Anderson; Denman & Liu). The derivation is in
//! `docs/nonlinear.md`; in short:
//!
//! 1. `F(t)`: the linear response, `F̈ + 2γḞ + Ω²F = f(t)` from rest. With `x = F + y`,
//!    `ÿ + 2γẏ + Ω²y + ε(y + F)³ = 0`, `y(0) = ẏ(0) = 0`.
//! 2. Over one oscillation `y = A·u`, `u = cos Ψ ∈ [−1, 1]`; the nonlinearity is replaced by
//!    its best linear approximation in `u` in the ultraspherical (Gegenbauer) weight
//!    `(1 − u²)^{λ−1/2}`: `(Au + F)³ ≈ c₀ + c₁u` with
//!    `c₀ = F³ + 3A²F/(2λ + 2)`, `c₁ = 3AF² + 3A³/(2λ + 4)`
//!    (moments `⟨u²⟩ = 1/(2λ+2)`, `⟨u⁴⟩/⟨u²⟩ = 3/(2λ+4)`).
//! 3. The approximate equation `ÿ + 2γẏ + (Ω² + εc₁/A)·y = −εc₀` is linear in `y` at a given
//!    excursion `A = √(y² + ((ẏ + γy)/ω)²)`, `ω = √(Ω² − γ²)`; it is integrated alongside.
//!
//! λ = 0 (Chebyshev weight, uniform in Ψ) gives `⟨u⁴⟩/⟨u²⟩ = 3/4`: the Krylov–Bogoliubov
//! frequency `ω² ≈ Ω² + ¾εA²`; λ = 1/2 (Legendre weight) gives 3/5. The seed labels λ = 1/2
//! "Krylov and Bogoliubov"; with the standard Gegenbauer index used here that is λ = 0.
//!
//! For small ε both equal the first-order perturbation solution `x ≈ F + εx₁`,
//! `ẍ₁ + 2γẋ₁ + Ω²x₁ = −F³` (also computed) to O(ε²).

use std::f64::consts::PI;

use serde::Serialize;

use super::NonlinearError;

/// One part of a pulse (the pulse is their sum); each acts on `[0, duration)`.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "snake_case", tag = "kind")]
pub enum PulsePart {
    /// `F·cos(a·t)`.
    Cosine {
        /// F.
        amplitude: f64,
        /// a, rad/s.
        a: f64,
        /// Duration, s (∞: no end).
        duration: f64,
    },
    /// `F·sin(a·t)`.
    Sine {
        /// F.
        amplitude: f64,
        /// a, rad/s.
        a: f64,
        /// Duration, s.
        duration: f64,
    },
    /// `F·e^{−a·t}`.
    Exponential {
        /// F.
        amplitude: f64,
        /// a, 1/s.
        a: f64,
        /// Duration, s.
        duration: f64,
    },
    /// `F`.
    Step {
        /// F.
        amplitude: f64,
        /// Duration, s.
        duration: f64,
    },
}

impl PulsePart {
    fn value(&self, t: f64) -> f64 {
        let (v, d) = match *self {
            PulsePart::Cosine {
                amplitude,
                a,
                duration,
            } => (amplitude * (a * t).cos(), duration),
            PulsePart::Sine {
                amplitude,
                a,
                duration,
            } => (amplitude * (a * t).sin(), duration),
            PulsePart::Exponential {
                amplitude,
                a,
                duration,
            } => (amplitude * (-a * t).exp(), duration),
            PulsePart::Step {
                amplitude,
                duration,
            } => (amplitude, duration),
        };
        if t >= 0.0 && t < d {
            v
        } else {
            0.0
        }
    }
}

/// A pulse `f(t)`: the sum of its parts.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DuffingPulse {
    /// The parts.
    pub parts: Vec<PulsePart>,
    /// The text it was read from.
    pub text: String,
}

impl DuffingPulse {
    /// `f(t)`.
    pub fn value(&self, t: f64) -> f64 {
        self.parts.iter().map(|p| p.value(t)).sum()
    }

    /// Read `KIND:key=value,…` parts joined by `+`: `cosine:a=2,duration=1.5`,
    /// `sine:a=…,duration=…`, `exp:a=…[,duration=…]`, `step[:amplitude=…]`; every part takes
    /// `amplitude` (default 1) and `duration` (default: no end; s).
    pub fn parse(text: &str) -> Result<DuffingPulse, NonlinearError> {
        let mut parts = Vec::new();
        for item in text.split('+') {
            let item = item.trim();
            let (kind, args) = item.split_once(':').unwrap_or((item, ""));
            let mut amplitude = 1.0;
            let mut a = None;
            let mut duration = f64::INFINITY;
            for kv in args.split(',').filter(|s| !s.trim().is_empty()) {
                let (k, v) = kv.split_once('=').ok_or_else(|| {
                    NonlinearError::new(
                        format!("pulse `{item}`: `{kv}` is not KEY=VALUE"),
                        "e.g. cosine:a=2,duration=1.5",
                    )
                })?;
                let value: f64 = v.trim().trim_end_matches('s').parse().map_err(|_| {
                    NonlinearError::new(
                        format!("pulse `{item}`: `{v}` is not a number"),
                        "values are plain numbers (a in rad/s or 1/s, duration in s)",
                    )
                })?;
                if !value.is_finite() {
                    return Err(NonlinearError::new(
                        format!("pulse `{item}`: `{k}` must be finite"),
                        "",
                    ));
                }
                match k.trim() {
                    "amplitude" | "f" => amplitude = value,
                    "a" => a = Some(value),
                    "duration" if value > 0.0 => duration = value,
                    "duration" => {
                        return Err(NonlinearError::new(
                            format!("pulse `{item}`: the duration must be positive"),
                            "",
                        ))
                    }
                    other => {
                        return Err(NonlinearError::new(
                            format!("pulse `{item}`: unknown key `{other}`"),
                            "keys: a, amplitude, duration",
                        ))
                    }
                }
            }
            let need_a = || {
                a.ok_or_else(|| {
                    NonlinearError::new(
                        format!("pulse `{item}` needs a=…"),
                        "e.g. cosine:a=2,duration=1.5",
                    )
                })
            };
            parts.push(match kind.trim() {
                "cosine" | "cos" => PulsePart::Cosine {
                    amplitude,
                    a: need_a()?,
                    duration,
                },
                "sine" | "sin" => PulsePart::Sine {
                    amplitude,
                    a: need_a()?,
                    duration,
                },
                "exp" | "exponential" => PulsePart::Exponential {
                    amplitude,
                    a: need_a()?,
                    duration,
                },
                "step" => PulsePart::Step {
                    amplitude,
                    duration,
                },
                other => {
                    return Err(NonlinearError::new(
                        format!("unknown pulse `{other}`"),
                        "use cosine:, sine:, exp:, step (join with +)",
                    ))
                }
            });
        }
        Ok(DuffingPulse {
            parts,
            text: text.to_string(),
        })
    }
}

/// The oscillator `ẍ + 2γẋ + Ω²x + εx³ = f(t)`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Oscillator {
    /// γ, 1/s (≥ 0, below Ω).
    pub gamma: f64,
    /// Ω, rad/s (> 0).
    pub omega: f64,
    /// ε, 1/(m²·s²).
    pub epsilon: f64,
}

/// The responses on a uniform time grid.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PulseResponses {
    /// Time, s.
    pub time: Vec<f64>,
    /// The force `f(t)`.
    pub force: Vec<f64>,
    /// RK4 solution of the Duffing equation.
    pub rk4: Vec<f64>,
    /// The linear pulse response F(t).
    pub linear: Vec<f64>,
    /// First-order perturbation solution `F + εx₁`.
    pub perturbation: Vec<f64>,
    /// The ultraspherical approximation per λ (same order as `lambdas`).
    pub approximate: Vec<Vec<f64>>,
    /// λ values.
    pub lambdas: Vec<f64>,
}

/// Integrate from rest to `duration` with RK4 step `dt` (the output step).
pub fn pulse_responses(
    osc: &Oscillator,
    pulse: &DuffingPulse,
    lambdas: &[f64],
    duration: f64,
    dt: f64,
) -> Result<PulseResponses, NonlinearError> {
    if !(osc.omega > osc.gamma && osc.gamma >= 0.0) {
        return Err(NonlinearError::new(
            "the ultraspherical approximation needs an underdamped oscillator (0 ≤ γ < Ω)",
            "use a smaller gamma or a larger omega",
        ));
    }
    if let Some(l) = lambdas.iter().find(|l| !(**l > -0.5 && l.is_finite())) {
        return Err(NonlinearError::new(
            format!("λ = {l}: the ultraspherical index must exceed −1/2"),
            "e.g. 0 (Chebyshev, Krylov–Bogoliubov) or 0.5 (Legendre)",
        ));
    }
    let steps = (duration / dt).round() as usize;
    let nl = lambdas.len();
    // State: [x, ẋ] (RK4 Duffing), [F, Ḟ], [x₁, ẋ₁], then [y, ẏ] per λ.
    let size = 6 + 2 * nl;
    let (g, w2, eps) = (osc.gamma, osc.omega * osc.omega, osc.epsilon);
    let wd = (w2 - g * g).sqrt();
    let rhs = |t: f64, s: &[f64], d: &mut [f64]| {
        let f = pulse.value(t);
        d[0] = s[1];
        d[1] = f - 2.0 * g * s[1] - w2 * s[0] - eps * s[0].powi(3);
        d[2] = s[3];
        d[3] = f - 2.0 * g * s[3] - w2 * s[2];
        let lin = s[2];
        d[4] = s[5];
        d[5] = -lin.powi(3) - 2.0 * g * s[5] - w2 * s[4];
        for (k, lam) in lambdas.iter().enumerate() {
            let (y, yd) = (s[6 + 2 * k], s[7 + 2 * k]);
            let a2 = y * y + ((yd + g * y) / wd).powi(2);
            // c₁/A and c₀ of the ultraspherical linear approximation of (y + F)³.
            let k1 = 3.0 * lin * lin + 3.0 * a2 / (2.0 * lam + 4.0);
            let c0 = lin.powi(3) + 3.0 * a2 * lin / (2.0 * lam + 2.0);
            d[6 + 2 * k] = yd;
            d[7 + 2 * k] = -2.0 * g * yd - (w2 + eps * k1) * y - eps * c0;
        }
    };
    let mut s = vec![0.0; size];
    let mut k: [Vec<f64>; 5] = std::array::from_fn(|_| vec![0.0; size]);
    let mut out = PulseResponses {
        time: Vec::with_capacity(steps + 1),
        force: Vec::with_capacity(steps + 1),
        rk4: Vec::with_capacity(steps + 1),
        linear: Vec::with_capacity(steps + 1),
        perturbation: Vec::with_capacity(steps + 1),
        approximate: vec![Vec::with_capacity(steps + 1); nl],
        lambdas: lambdas.to_vec(),
    };
    let push = |t: f64, s: &[f64], out: &mut PulseResponses| {
        out.time.push(t);
        out.force.push(pulse.value(t));
        out.rk4.push(s[0]);
        out.linear.push(s[2]);
        out.perturbation.push(s[2] + eps * s[4]);
        for j in 0..nl {
            out.approximate[j].push(s[2] + s[6 + 2 * j]);
        }
    };
    push(0.0, &s, &mut out);
    let mut f = rhs;
    for i in 0..steps {
        let t = i as f64 * dt;
        crate::time::rk4_step(&mut f, t, &mut s, dt, &mut k);
        push((i + 1) as f64 * dt, &s, &mut out);
    }
    if s.iter().any(|v| !v.is_finite()) {
        return Err(NonlinearError::new(
            "the pulse response diverged",
            "use a smaller dt, a smaller pulse or a smaller epsilon",
        ));
    }
    let _ = PI;
    Ok(out)
}

/// Largest |approximate − RK4| over the largest |RK4|, per λ.
pub fn relative_differences(r: &PulseResponses) -> Vec<f64> {
    let peak = r
        .rk4
        .iter()
        .fold(0.0f64, |m, v| m.max(v.abs()))
        .max(f64::MIN_POSITIVE);
    r.approximate
        .iter()
        .map(|a| {
            a.iter()
                .zip(&r.rk4)
                .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
                / peak
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn for_small_epsilon_the_approximation_is_the_perturbation_solution() {
        let pulse = DuffingPulse::parse("cosine:a=2,duration=1.5,amplitude=1").unwrap();
        let diff = |eps: f64| {
            let osc = Oscillator {
                gamma: 0.1,
                omega: 1.0,
                epsilon: eps,
            };
            let r = pulse_responses(&osc, &pulse, &[0.0, 0.5], 20.0, 1e-3).unwrap();
            let peak = r.linear.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            // Distance of each λ's approximation, and of RK4, from the perturbation solution.
            let d = |v: &[f64]| {
                v.iter()
                    .zip(&r.perturbation)
                    .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()))
                    / peak
            };
            (d(&r.approximate[0]), d(&r.approximate[1]), d(&r.rk4))
        };
        let (a1, b1, c1) = diff(0.02);
        let (a2, b2, c2) = diff(0.01);
        // O(ε²): halving ε divides the distance by about 4 (for both λ, and for RK4 itself).
        for (x, y) in [(a1, a2), (b1, b2), (c1, c2)] {
            assert!(x < 1e-3, "{x}");
            let ratio = x / y;
            assert!((ratio - 4.0).abs() < 0.5, "ratio {ratio}");
        }
    }

    /// Seed S3's pulse set (unit amplitude; 1.5 s pulses, 5 s for the step and exponential
    /// families), γ = 0.1, Ω = 1, 20 s from rest.
    const S3_PULSES: [(&str, &str); 8] = [
        ("cosine", "cosine:a=2,duration=1.5"),
        ("sine", "sine:a=2,duration=1.5"),
        ("exponential", "exp:a=0.5,duration=5"),
        ("step", "step:duration=5"),
        ("step + sine", "step:duration=5+sine:a=2,duration=5"),
        ("step + cosine", "step:duration=5+cosine:a=2,duration=5"),
        (
            "exponential + sine",
            "exp:a=0.5,duration=5+sine:a=2,duration=5",
        ),
        (
            "exponential + cosine",
            "exp:a=0.5,duration=5+cosine:a=2,duration=5",
        ),
    ];

    /// max |approximation − RK4| / max |RK4| per λ (0, ½) for one pulse at one ε.
    fn pulse_difference(text: &str, eps: f64) -> Vec<f64> {
        let osc = Oscillator {
            gamma: 0.1,
            omega: 1.0,
            epsilon: eps,
        };
        let pulse = DuffingPulse::parse(text).unwrap();
        let r = pulse_responses(&osc, &pulse, &[0.0, 0.5], 20.0, 1e-3).unwrap();
        relative_differences(&r)
    }

    /// Seed S3: the ultraspherical approximation departs from RK4 more as ε grows. For every
    /// pulse of the set and both λ the difference grows strictly from ε = 0.1 to 0.6, and at
    /// ε = 0.01 it is below 10⁻⁴ of the peak (the small-ε agreement). Prints the table of
    /// docs/nonlinear.md (`cargo test -p jounce --release pulse_set -- --nocapture`).
    #[test]
    fn pulse_set_difference_grows_with_epsilon() {
        let eps = [0.1, 0.2, 0.3, 0.45, 0.6];
        println!("| pulse | λ | ε = 0.01 | ε = 0.1 | 0.2 | 0.3 | 0.45 | 0.6 |");
        println!("|---|---|---|---|---|---|---|---|");
        for (name, text) in S3_PULSES {
            let small = pulse_difference(text, 0.01);
            let rows: Vec<Vec<f64>> = eps.iter().map(|e| pulse_difference(text, *e)).collect();
            for (l, lam) in ["0", "1/2"].iter().enumerate() {
                let col: Vec<f64> = rows.iter().map(|r| r[l]).collect();
                println!(
                    "| {name} | {lam} | {:.1e} | {} |",
                    small[l],
                    col.iter()
                        .map(|v| format!("{v:.1e}"))
                        .collect::<Vec<_>>()
                        .join(" | ")
                );
                assert!(
                    small[l] < 1e-4,
                    "{name} λ={lam}: ε = 0.01 gives {}",
                    small[l]
                );
                for w in col.windows(2) {
                    assert!(w[1] > w[0], "{name} λ={lam}: not growing with ε: {col:?}");
                }
            }
        }
    }

    #[test]
    fn pulses_parse_and_refuse_bad_text() {
        let p = DuffingPulse::parse("step:amplitude=2+sine:a=3,duration=1").unwrap();
        assert_eq!(p.parts.len(), 2);
        assert_eq!(p.value(0.5), 2.0 + (1.5f64).sin());
        assert_eq!(p.value(1.5), 2.0);
        assert!(DuffingPulse::parse("cosine:duration=1").is_err());
        assert!(DuffingPulse::parse("wave:a=1").is_err());
        assert!(DuffingPulse::parse("cosine:a=x").is_err());
    }
}
