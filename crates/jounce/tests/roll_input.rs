//! The road's roll input (seed S2): the track-width coherence model, its roll spectrum from two
//! synthesized tracks, S2's two ratios and its use in the random response.

use jounce::frequency::{FrequencyGrid, FrequencyResponse};
use jounce::model::presets;
use jounce::road::synth::{synthesize, SynthMethod, SynthSpec, TrackModel};
use jounce::road::RoadPsd;
use jounce::spectral::random::{random_response, RandomRoad};
use jounce::spectral::roughness::octave_means;
use jounce::spectral::welch::{welch, Detrend};

const FT: f64 = 0.3048;

fn width(track: f64) -> TrackModel {
    format!("width:t={track}m").parse().unwrap()
}

/// ∫ f over [a, b] by Simpson's rule on 400 intervals.
fn integral(f: impl Fn(f64) -> f64, a: f64, b: f64) -> f64 {
    let m = 400;
    let h = (b - a) / m as f64;
    let s: f64 = (0..=m)
        .map(|i| {
            let w = if i == 0 || i == m {
                1.0
            } else if i % 2 == 1 {
                4.0
            } else {
                2.0
            };
            w * f(a + i as f64 * h)
        })
        .sum();
    s * h / 3.0
}

#[test]
fn the_roll_to_bounce_ratio_follows_from_the_coherence() {
    // z = (zL + zR)/2, φ = (zL − zR)/T, equal PSDs G and real cross-spectrum γ·G:
    // G_z = G(1 + γ)/2, G_φ = 2G(1 − γ)/T², so G_φ·(T/2)²/G_z = (1 − γ)/(1 + γ).
    let t = width(1.5);
    for n in [0.01, 0.036, 0.1, 0.3, 1.0, 3.0] {
        let g = t.coherence(n);
        let (gz, gphi) = ((1.0 + g) / 2.0, 2.0 * (1.0 - g) / (1.5 * 1.5));
        assert!((gphi * 0.75 * 0.75 / gz - t.roll_ratio(n)).abs() < 1e-12);
        // The model's closed form: u = (n·T/0.25)³, ratio u/(1 + u).
        let u = (n * 1.5 / 0.25f64).powi(3);
        assert!((t.roll_ratio(n) - u / (1.0 + u)).abs() < 1e-12, "n = {n}");
    }
    // Coherence falls monotonically from 1 to 0; the limits are the identical and the
    // independent tracks.
    assert!((t.coherence(0.0) - 1.0).abs() < 1e-15);
    assert!(t.coherence(100.0) < 1e-6);
    let mut last = 1.0;
    for i in 1..200 {
        let g = t.coherence(i as f64 * 0.02);
        assert!(g < last);
        last = g;
    }
    // Only n·T matters: a twice wider track decorrelates at half the wavenumber.
    assert!((width(3.0).coherence(0.2) - t.coherence(0.4)).abs() < 1e-15);
}

#[test]
fn s2_roll_amplitudes_are_reproduced_on_a_typical_track() {
    // S2: at 0.011 cycle/ft (88 ft waves, 1 Hz at 60 mph) the roll amplitude is ≈ 10 % of the
    // vertical input; at ≈ 0.1 cycle/ft (1 Hz at 6 mph) they are essentially equal. Amplitude
    // ratio = √(G_φ·(T/2)²/G_z). Track widths of passenger cars: 1.4…1.6 m.
    for track in [1.4, 1.5, 1.6] {
        let t = width(track);
        let long = t.roll_ratio(0.011 / FT).sqrt();
        let short = t.roll_ratio(0.1 / FT).sqrt();
        // Hand values at T = 1.5 m: n·T = 0.0541 and 0.492, u = 0.01015 and 7.63,
        // amplitude ratios 0.100 and 0.940.
        if track == 1.5 {
            assert!((long - 0.1003).abs() < 5e-4, "{long}");
            assert!((short - 0.9403).abs() < 5e-4, "{short}");
        }
        assert!((0.08..0.12).contains(&long), "T = {track}: {long}");
        assert!(short > 0.9, "T = {track}: {short}");
    }
    // The exponential model exp(−n·a) cannot do both: a = 0.55 m gives 10 % at 0.011 cycle/ft
    // but only ~33 % at 0.1 cycle/ft.
    let e = TrackModel::Exponential { a: 0.55 };
    let long = e.roll_ratio(0.011 / FT).sqrt();
    assert!((long - 0.1).abs() < 0.01, "{long}");
    assert!(e.roll_ratio(0.1 / FT).sqrt() < 0.4);
}

#[test]
fn roll_spectrum_of_two_synthesized_tracks_equals_the_formula() {
    let psd = RoadPsd::iso8608_class('C').unwrap();
    let track = 1.5;
    let model = width(track);
    let dx = 0.05;
    for seed in [3, 4] {
        let p = synthesize(
            &psd,
            &SynthSpec {
                length: 4000.0,
                dx,
                band: (0.011, 2.83),
                seed,
                tracks: model,
                method: SynthMethod::InverseFft,
            },
        )
        .unwrap();
        let roll: Vec<f64> = p
            .left
            .iter()
            .zip(&p.right)
            .map(|(l, r)| (l - r) / track)
            .collect();
        let bounce: Vec<f64> = p
            .left
            .iter()
            .zip(&p.right)
            .map(|(l, r)| 0.5 * (l + r))
            .collect();
        let wr = welch(&roll, 1.0 / dx, 4096, Detrend::Linear).unwrap();
        let wb = welch(&bounce, 1.0 / dx, 4096, Detrend::Linear).unwrap();
        let (or, ob) = (
            octave_means(&wr, (0.05 / 1.5, 2.0 * 1.5)),
            octave_means(&wb, (0.05 / 1.5, 2.0 * 1.5)),
        );
        assert!(or.len() >= 5);
        for ((c, roll_psd), (_, bounce_psd)) in or.iter().zip(&ob) {
            let (lo, hi) = (c / 2f64.sqrt(), c * 2f64.sqrt());
            let g_phi = integral(
                |n| 2.0 * psd.spatial(n) * (1.0 - model.coherence(n)) / (track * track),
                lo,
                hi,
            ) / (hi - lo);
            let g_z = integral(
                |n| 0.5 * psd.spatial(n) * (1.0 + model.coherence(n)),
                lo,
                hi,
            ) / (hi - lo);
            let (rr, rb) = (roll_psd / g_phi, bounce_psd / g_z);
            // ~38 Hann segments averaged over an octave: the estimate is within ±15 %.
            assert!(
                (rr - 1.0).abs() < 0.15,
                "seed {seed}, octave {c}: roll {rr}"
            );
            assert!(
                (rb - 1.0).abs() < 0.15,
                "seed {seed}, octave {c}: bounce {rb}"
            );
        }
    }
}

#[test]
fn random_response_uses_the_width_coherence() {
    // The output PSD |a|² + |b|² + 2γ·Re(a·b*) is (1 − γ)·(independent) + γ·(identical).
    let m = presets::load("full-car-7dof").unwrap().unwrap();
    let frf = FrequencyResponse::new(&m).unwrap();
    let v = 15.0;
    let psd = RoadPsd::iso8608_class('C').unwrap();
    let chans: Vec<_> = ["body.z.acc", "body.roll.acc", "susp_fl.deflection"]
        .iter()
        .map(|c| m.channel(c).unwrap())
        .collect();
    let f = FrequencyGrid::Log {
        from: 0.2,
        to: 30.0,
        points: 120,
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
    let model = width(1.5);
    let (w, ident, indep) = (
        run(model),
        run(TrackModel::Identical),
        run(TrackModel::Independent),
    );
    for o in 0..chans.len() {
        for (i, fi) in f.iter().enumerate() {
            let g = model.coherence(fi / v);
            let want = (1.0 - g) * indep.outputs[o].psd[i] + g * ident.outputs[o].psd[i];
            let scale = indep.outputs[o].psd[i].max(ident.outputs[o].psd[i]);
            assert!(
                (w.outputs[o].psd[i] - want).abs() <= 1e-9 * scale,
                "{o} at {fi} Hz"
            );
        }
    }
    // The symmetric car rolls less than on independent tracks but does roll.
    let r = w.outputs[1].rms / indep.outputs[1].rms;
    assert!(r > 0.05 && r < 0.999, "{r}");
}

#[test]
fn width_track_spec_errors_name_the_key() {
    for (spec, needle) in [
        ("width:", "t= is required"),
        ("width:t=0m", "width.t"),
        ("width:t=1.5kg", "width.t"),
        ("width:t=1.5m,half=-1", "width.half"),
        ("width:t=1.5m,power=x", "width.power"),
        ("width:t=1.5m,q=1", "unknown key `q`"),
        ("width:1.5m", "KEY=VALUE"),
    ] {
        let e = spec.parse::<TrackModel>().unwrap_err().to_string();
        assert!(e.contains(needle), "{spec}: {e}");
    }
    let t = "width:t=60in,half=0.3,power=2"
        .parse::<TrackModel>()
        .unwrap();
    match t {
        TrackModel::Width { track, half, power } => {
            assert!((track - 1.524).abs() < 1e-12 && half == 0.3 && power == 2.0)
        }
        _ => panic!("{t:?}"),
    }
    assert_eq!(t.to_string().parse::<TrackModel>(), Ok(t));
}
