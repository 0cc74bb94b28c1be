//! Road spectra, synthesis round trips, classification and random response.

use std::f64::consts::PI;

use jounce::frequency::{
    Excitation, FrequencyGrid, FrequencyResponse, Method, RoadSpeed, TrackCoupling,
};
use jounce::model::presets;
use jounce::road::synth::{synthesize, SynthMethod, SynthSpec, TrackModel};
use jounce::road::RoadPsd;
use jounce::spectral::random::{random_response, RandomRoad};
use jounce::spectral::roughness::{classify, octave_means};
use jounce::spectral::welch::{welch, Detrend};

fn spec(length: f64, dx: f64, seed: u64) -> SynthSpec {
    SynthSpec {
        length,
        dx,
        band: (0.011, 2.83),
        seed,
        tracks: TrackModel::Independent,
        method: SynthMethod::InverseFft,
    }
}

#[test]
fn class_c_profile_round_trip() {
    let psd = RoadPsd::iso8608_class('C').unwrap();
    for seed in [7, 8, 9] {
        let p = synthesize(&psd, &spec(2000.0, 0.05, seed)).unwrap();
        assert_eq!(p.x.len(), 40_001);
        // RMS against σ² = Gd(n0)·n0²·(1/n1 − 1/n2) over the synthesis band.
        let sigma2: f64 = 256e-6 * 0.01 * (1.0 / 0.011 - 1.0 / 2.83);
        for z in [&p.left, &p.right] {
            let n = z.len() as f64;
            let mean = z.iter().sum::<f64>() / n;
            let var = z.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n;
            assert!(
                (var.sqrt() / sigma2.sqrt() - 1.0).abs() < 0.05,
                "seed {seed}: rms {}",
                var.sqrt()
            );
            // Welch PSD within ±15 % of the target in every octave band 0.05–2 cycles/m.
            let w = welch(z, 1.0 / 0.05, 4096, Detrend::Linear).unwrap();
            let oct = octave_means(&w, (0.05 / 1.5, 2.0 * 1.5));
            assert!(oct.len() >= 5);
            for (c, mean_psd) in oct {
                // Target: band average of Gd over the same octave (Gd ∝ n⁻²).
                let (lo, hi) = (c / 2f64.sqrt(), c * 2f64.sqrt());
                let target = psd.variance(lo, hi) / (hi - lo);
                let ratio = mean_psd / target;
                assert!(
                    (ratio - 1.0).abs() < 0.15,
                    "seed {seed}, octave {c}: ratio {ratio}"
                );
            }
        }
    }
}

#[test]
fn fft_and_harmonic_synthesis_agree_and_are_reproducible() {
    let psd = RoadPsd::iso8608_class('D').unwrap();
    let mut s = spec(200.0, 0.1, 3);
    s.tracks = TrackModel::Exponential { a: 2.0 };
    let a = synthesize(&psd, &s).unwrap();
    s.method = SynthMethod::Harmonic;
    let b = synthesize(&psd, &s).unwrap();
    let scale = a.left.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    for (x, y) in a
        .left
        .iter()
        .zip(&b.left)
        .chain(a.right.iter().zip(&b.right))
    {
        assert!((x - y).abs() < 1e-9 * scale);
    }
    s.method = SynthMethod::InverseFft;
    let again = synthesize(&psd, &s).unwrap();
    assert_eq!(a.left, again.left);
    s.seed = 4;
    assert_ne!(a.left, synthesize(&psd, &s).unwrap().left);
    s.tracks = TrackModel::Identical;
    let ident = synthesize(&psd, &s).unwrap();
    assert_eq!(ident.left, ident.right);
    // The left track does not depend on the track model.
    s.tracks = TrackModel::Independent;
    assert_eq!(synthesize(&psd, &s).unwrap().left, ident.left);
}

#[test]
fn classification_recovers_the_class() {
    for class in ['A', 'B', 'C', 'D', 'E'] {
        let psd = RoadPsd::iso8608_class(class).unwrap();
        for seed in [1, 2, 3] {
            let p = synthesize(&psd, &spec(1000.0, 0.05, seed)).unwrap();
            let c = classify(&p.left, 0.05).unwrap();
            assert_eq!(c.class, class, "seed {seed}: gd {}", c.gd_n0);
            let want = match psd {
                RoadPsd::Iso8608 { gd_n0, .. } => gd_n0,
                _ => unreachable!(),
            };
            assert!(
                (c.gd_n0 / want - 1.0).abs() < 0.25,
                "{class}: {} vs {want}",
                c.gd_n0
            );
            assert!((c.w_free - 2.0).abs() < 0.2, "{class}: w {}", c.w_free);
        }
    }
}

#[test]
fn bad_synthesis_requests_are_rejected() {
    let psd = RoadPsd::iso8608_class('C').unwrap();
    assert!(synthesize(&psd, &spec(100.0, 0.5, 1))
        .unwrap_err()
        .0
        .contains("dx"));
    assert!(synthesize(&psd, &spec(-1.0, 0.05, 1)).is_err());
}

/// Seed S0's 1-DOF random example: fn 1.5 Hz, ζ 0.1, 30 km/h, Sg = 100 mm²/(cycle/m) (white).
#[test]
fn s0_single_dof_random_example() {
    let m = presets::load("sdof-base").unwrap().unwrap();
    let frf = FrequencyResponse::new(&m).unwrap();
    let v = 30.0 / 3.6;
    let road = RandomRoad {
        psd: RoadPsd::Wong {
            csp: 100e-6,
            exponent: 0.0,
        },
        speed: v,
        tracks: TrackModel::Identical,
    };
    let chan = [m.channel("body.z").unwrap()];
    let (wn, zeta): (f64, f64) = (2.0 * PI * 1.5, 0.1);
    let h2 = |w: f64| {
        let r = w / wn;
        (1.0 + (2.0 * zeta * r).powi(2)) / ((1.0 - r * r).powi(2) + (2.0 * zeta * r).powi(2))
    };
    // Band 0–20 rad/s on a fine linear grid, both sides by the trapezoidal rule.
    let f = FrequencyGrid::Linear {
        from: 0.0,
        to: 20.0 / (2.0 * PI),
        points: 20_001,
    }
    .frequencies()
    .unwrap();
    let r = random_response(&frf, &road, &chan, &f).unwrap();
    let s_omega = 100e-6 / (2.0 * PI * v); // m²/(rad/s)
                                           // A road PSD has no content at n = 0 (jounce's convention), so the first sample is 0.
    let s_at = |w: f64| if w > 0.0 { h2(w) * s_omega } else { 0.0 };
    let mut closed = 0.0;
    for i in 1..f.len() {
        let (w0, w1) = (2.0 * PI * f[i - 1], 2.0 * PI * f[i]);
        closed += 0.5 * (s_at(w0) + s_at(w1)) * (w1 - w0);
    }
    let var = r.outputs[0].rms.powi(2);
    assert!((var / closed - 1.0).abs() < 1e-9, "{var} vs {closed}");
    assert!((var * 1e6 - 145.79).abs() < 0.05, "{} mm²", var * 1e6);
    // Infinite band: π·ωn·(1 + 4ζ²)·S(ω)/(4ζ).
    let inf = PI * wn * (1.0 + 4.0 * zeta * zeta) * s_omega / (4.0 * zeta);
    let f = FrequencyGrid::Linear {
        from: 0.0,
        to: 2000.0,
        points: 400_001,
    }
    .frequencies()
    .unwrap();
    let r = random_response(&frf, &road, &chan, &f).unwrap();
    assert!((r.outputs[0].rms.powi(2) / inf - 1.0).abs() < 0.005);
}

#[test]
fn two_track_spectra_are_consistent() {
    let m = presets::load("full-car-7dof").unwrap().unwrap();
    let frf = FrequencyResponse::new(&m).unwrap();
    let v = 20.0;
    let psd = RoadPsd::iso8608_class('C').unwrap();
    let chans: Vec<_> = [
        "body.z.acc",
        "body.roll.acc",
        "susp_fl.deflection",
        "tire_rr.force",
    ]
    .iter()
    .map(|c| m.channel(c).unwrap())
    .collect();
    let f = FrequencyGrid::Log {
        from: 0.2,
        to: 40.0,
        points: 300,
    }
    .frequencies()
    .unwrap();
    let run = |tracks| {
        random_response(
            &frf,
            &RandomRoad {
                psd: psd.clone(),
                speed: v,
                tracks,
            },
            &chans,
            &f,
        )
        .unwrap()
    };
    let ident = run(TrackModel::Identical);
    let indep = run(TrackModel::Independent);
    let frf_psd = |o: usize, tracks| {
        let exc = Excitation::Road {
            speed: RoadSpeed::Fixed(v),
            tracks,
        };
        let h = frf.response(&exc, &[chans[o]], &f, Method::Auto).unwrap();
        h.values[0]
            .iter()
            .zip(&f)
            .map(|(z, fi)| z.norm_sqr() * psd.temporal(*fi, v))
            .collect::<Vec<_>>()
    };
    for o in 0..chans.len() {
        let (a, s) = (
            frf_psd(o, TrackCoupling::AntiPhase),
            frf_psd(o, TrackCoupling::InPhase),
        );
        for i in 0..f.len() {
            // Identical tracks = in-phase FRF; independent = mean of in-phase and anti-phase.
            let scale = s[i].max(a[i]).max(1e-300);
            assert!((ident.outputs[o].psd[i] - s[i]).abs() <= 1e-9 * scale);
            assert!((indep.outputs[o].psd[i] - 0.5 * (s[i] + a[i])).abs() <= 1e-9 * scale);
        }
    }
    // A symmetric car on identical tracks does not roll.
    assert!(
        ident.outputs[1].rms < 1e-6 * indep.outputs[1].rms,
        "{} vs {}",
        ident.outputs[1].rms,
        indep.outputs[1].rms
    );
}

mod iri {
    use std::f64::consts::PI;

    use jounce::frequency::{Excitation, FrequencyResponse, Method};
    use jounce::model::presets;
    use jounce::ride::iri::{iri, IRI_SPEED};

    #[test]
    fn flat_and_constant_slope_profiles_have_zero_iri() {
        let flat = vec![583.137; 4000];
        assert!(iri(&flat, 0.25, None).unwrap().iri_m_per_km.abs() < 1e-9);
        let ramp: Vec<f64> = (0..4000).map(|i| 12.0 + 0.03 * i as f64 * 0.25).collect();
        let r = iri(&ramp, 0.25, Some(100.0)).unwrap();
        assert!(r.iri_m_per_km.abs() < 1e-9, "{}", r.iri_m_per_km);
        assert_eq!(r.segments.len(), 10);
    }

    /// On z = A·sin(2πx/λ) the steady suspension rate is a sinusoid of amplitude
    /// |H_rate(f)|·A·MA, f = V/λ, with H_rate the FRF of the golden car's suspension rate to the
    /// road and MA the gain of the k-sample moving average, |sin(πk·dx/λ)/(k·sin(π·dx/λ))|;
    /// the mean of |sinusoid| is 2/π of its amplitude.
    #[test]
    fn sinusoidal_profiles_match_the_frequency_response() {
        let m = presets::load("golden-car").unwrap().unwrap();
        let frf = FrequencyResponse::new(&m).unwrap();
        let rate = m.channel("susp.rate").unwrap();
        let dx = 0.01;
        for (lambda, a) in [(1.3, 0.002), (5.0, 0.005), (20.0, 0.01)] {
            let n = (3000.0 / dx) as usize;
            let z: Vec<f64> = (0..n)
                .map(|i| a * (2.0 * PI * i as f64 * dx / lambda).sin())
                .collect();
            let r = iri(&z, dx, Some(500.0)).unwrap();
            let f = IRI_SPEED / lambda;
            let h = frf
                .response(&Excitation::Contact(0), &[rate], &[f], Method::Direct)
                .unwrap()
                .values[0][0]
                .norm();
            let k = 25.0;
            let ma = ((PI * k * dx / lambda).sin() / (k * (PI * dx / lambda).sin())).abs();
            let expect = 1000.0 * (2.0 / PI) * h * a * ma / IRI_SPEED;
            // The start-up transient dies out within the first segment; compare the last one.
            let last = r.segments.last().unwrap().2;
            assert!(
                (last / expect - 1.0).abs() < 2e-3,
                "λ = {lambda}: {last} vs {expect}"
            );
        }
    }
}

/// Spectral RMS (integration over 1 mHz–100 kHz) against the exact Lyapunov variance for every
/// preset on an ISO 8608 class C road, identical and independent tracks, with wheelbase delay.
#[test]
fn spectral_rms_equals_lyapunov_rms_on_every_preset() {
    use jounce::spectral::covariance::white_velocity_variance;
    let f = FrequencyGrid::Log {
        from: 1e-3,
        to: 1e5,
        points: 40_000,
    }
    .frequencies()
    .unwrap();
    for name in presets::names() {
        let m = presets::load(name).unwrap().unwrap();
        let frf = FrequencyResponse::new(&m).unwrap();
        // Per DOF the acceleration, or, where a damper to the road passes the white road velocity
        // straight into it (infinite variance), the velocity; plus every element rate that is
        // finite. Which ones are finite is decided by the Lyapunov side and checked by the other.
        let probe = RandomRoad {
            psd: RoadPsd::iso8608_class('C').unwrap(),
            speed: 20.0,
            tracks: TrackModel::Identical,
        };
        let finite =
            |c: &str| white_velocity_variance(&m, &probe, &[m.channel(c).unwrap()]).is_ok();
        let mut names: Vec<String> = Vec::new();
        for d in m.dof_names() {
            let pick = [format!("{d}.acc"), format!("{d}.vel")]
                .into_iter()
                .find(|c| finite(c));
            names.push(pick.unwrap_or_else(|| panic!("{name}: {d} has no finite channel")));
        }
        for e in m.elements() {
            let c = format!("{}.rate", e.name);
            if finite(&c) {
                names.push(c);
            }
        }
        let chans: Vec<_> = names.iter().map(|c| m.channel(c).unwrap()).collect();
        for (tracks, speed) in [
            (TrackModel::Identical, 80.0 / 3.6),
            (TrackModel::Independent, 15.0),
        ] {
            let road = RandomRoad {
                psd: RoadPsd::iso8608_class('C').unwrap(),
                speed,
                tracks,
            };
            let spectral = random_response(&frf, &road, &chans, &f).unwrap();
            let exact = white_velocity_variance(&m, &road, &chans).unwrap();
            for (o, ch) in chans.iter().enumerate() {
                let (rs, re) = (spectral.outputs[o].rms, exact[o].max(0.0).sqrt());
                // Channels that vanish by symmetry (roll on identical tracks) compare at the
                // scale of the largest RMS of the same unit.
                let floor = chans
                    .iter()
                    .zip(&exact)
                    .filter(|(c, _)| c.unit == ch.unit)
                    .map(|(_, v)| v.max(0.0).sqrt())
                    .fold(0.0, f64::max);
                if re > 1e-6 * floor {
                    assert!(
                        (rs - re).abs() <= 5e-3 * re,
                        "{name} {tracks:?} {}: spectral {rs} vs Lyapunov {re}",
                        ch.name
                    );
                } else {
                    // Zero by symmetry: both methods give round-off only.
                    assert!(rs < 1e-5 * floor && re < 1e-5 * floor, "{name} {}", ch.name);
                }
            }
        }
    }
}

#[test]
fn lyapunov_refuses_infinite_variance_and_coloured_roads() {
    use jounce::spectral::covariance::{white_velocity_variance, CovarianceError};
    let m = presets::load("quarter-car").unwrap().unwrap();
    let c = RoadPsd::iso8608_class('C').unwrap();
    let road = RandomRoad {
        psd: c.clone(),
        speed: 20.0,
        tracks: TrackModel::Identical,
    };
    let e = white_velocity_variance(&m, &road, &[m.channel("body.z").unwrap()]).unwrap_err();
    assert!(matches!(e, CovarianceError::Infinite(_)));
    let e = white_velocity_variance(&m, &road, &[m.channel("tire.rate").unwrap()]).unwrap_err();
    assert!(matches!(e, CovarianceError::Infinite(_)));
    let wong = RandomRoad {
        psd: RoadPsd::parse("wong:smooth-highway").unwrap(),
        speed: 20.0,
        tracks: TrackModel::Identical,
    };
    assert_eq!(
        white_velocity_variance(&m, &wong, &[m.channel("body.z.acc").unwrap()]).unwrap_err(),
        CovarianceError::NotWhiteVelocity
    );
}
