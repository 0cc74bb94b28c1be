//! Frequency responses against closed forms, and the two algorithms against each other.

use std::f64::consts::PI;

use faer::c64;
use jounce::frequency::{
    Excitation, FrequencyGrid, FrequencyResponse, Method, RoadSpeed, TrackCoupling,
};
use jounce::model::presets;
use jounce::Model;
use proptest::prelude::*;

fn preset(name: &str) -> Model {
    presets::load(name).unwrap().unwrap()
}

fn log_grid(from: f64, to: f64, n: usize) -> Vec<f64> {
    FrequencyGrid::Log {
        from,
        to,
        points: n,
    }
    .frequencies()
    .unwrap()
}

#[test]
fn sdof_base_excitation_matches_closed_form() {
    let m = preset("sdof-base");
    let (mass, k, b): (f64, f64, f64) = (250.0, 22206.609902451055, 471.23889803846896);
    let wn = (k / mass).sqrt();
    let zeta = b / (2.0 * (k * mass).sqrt());
    let f = log_grid(0.01, 100.0, 1000);
    let frf = FrequencyResponse::new(&m).unwrap();
    for method in [Method::Modal, Method::Direct] {
        let r = frf
            .response(
                &Excitation::Contact(0),
                &[m.channel("body.z").unwrap()],
                &f,
                method,
            )
            .unwrap();
        let mag = r.magnitude(0);
        let ph = r.phase_deg(0);
        for (i, &fi) in f.iter().enumerate() {
            let w = 2.0 * PI * fi;
            let rr = w / wn;
            let t = ((1.0 + (2.0 * zeta * rr).powi(2))
                / ((1.0 - rr * rr).powi(2) + (2.0 * zeta * rr).powi(2)))
            .sqrt();
            assert!(
                (mag[i] - t).abs() <= 1e-10 * t,
                "{method:?} f={fi}: {} vs {t}",
                mag[i]
            );
            // tan ψ = m b ω³ / (k (k − m ω²) + (b ω)²), response lags by ψ.
            let psi = (mass * b * w.powi(3)).atan2(k * (k - mass * w * w) + (b * w).powi(2));
            assert!(
                (ph[i].to_radians() + psi).abs() < 1e-10,
                "{method:?} f={fi}: phase"
            );
        }
    }
}

/// Gillespie eqs. 5-14 … 5-16 with μ = m/M, C = Cs/M, K1 = Kt/M, K2 = Ks/M.
#[test]
fn quarter_car_matches_gillespie_closed_forms() {
    let m = preset("quarter-car");
    let (ms, mus, ks, kt, cs) = (454.5, 45.45, 22_000.0, 176_000.0, 1897.2717253993956);
    let (mu, c, k1, k2) = (mus / ms, cs / ms, kt / ms, ks / ms);
    let f = log_grid(0.1, 50.0, 400);
    let frf = FrequencyResponse::new(&m).unwrap();
    let z = [m.channel("body.z").unwrap()];
    let road = frf
        .response(&Excitation::Contact(0), &z, &f, Method::Modal)
        .unwrap();
    let wheel = m.body_index("wheel").unwrap();
    let body = m.body_index("body").unwrap();
    let fw = Excitation::force_at(&m, wheel, m.bodies()[wheel].cg, [0.0, 0.0, 1.0]);
    let fb = Excitation::force_at(&m, body, m.bodies()[body].cg, [0.0, 0.0, 1.0]);
    let axle = frf.response(&fw, &z, &f, Method::Modal).unwrap();
    let bodyf = frf.response(&fb, &z, &f, Method::Modal).unwrap();
    for (i, &fi) in f.iter().enumerate() {
        let w = 2.0 * PI * fi;
        let d = c64::new(
            mu * w.powi(4) - (k1 + k2 * mu + k2) * w * w + k1 * k2,
            k1 * c * w - (1.0 + mu) * c * w.powi(3),
        );
        let h14 = c64::new(k1 * k2, k1 * c * w) / d; // Zs / Zr
        let h15 = c64::new(k2, c * w) / d / ms; // Zs / Fw  (eq. gives Zs/(Fw/M))
        let h16 = c64::new(k1 + k2 - mu * w * w, c * w) / d / ms; // Zs / Fb
        for (got, want) in [
            (road.values[0][i], h14),
            (axle.values[0][i], h15),
            (bodyf.values[0][i], h16),
        ] {
            assert!(
                (got - want).norm() <= 1e-9 * want.norm(),
                "f={fi}: {got} vs {want}"
            );
        }
    }
}

fn all_excitations(m: &Model) -> Vec<Excitation> {
    let mut v: Vec<Excitation> = (0..m.contacts().len()).map(Excitation::Contact).collect();
    for tracks in [
        TrackCoupling::InPhase,
        TrackCoupling::AntiPhase,
        TrackCoupling::LeftOnly,
    ] {
        v.push(Excitation::Road {
            speed: RoadSpeed::Fixed(20.0),
            tracks,
        });
    }
    v.push(Excitation::Road {
        speed: RoadSpeed::Wavelength(4.5),
        tracks: TrackCoupling::InPhase,
    });
    v.push(Excitation::force_at(
        m,
        0,
        m.bodies()[0].cg,
        [0.0, 0.0, 1.0],
    ));
    v
}

fn assert_modal_equals_direct(m: &Model, freqs: &[f64]) {
    let frf = FrequencyResponse::new(m).unwrap();
    let chans: Vec<_> = m.channels().iter().collect();
    for exc in all_excitations(m) {
        let a = frf.response(&exc, &chans, freqs, Method::Modal).unwrap();
        let b = frf.response(&exc, &chans, freqs, Method::Direct).unwrap();
        // Relative to the largest response among channels of the same unit, so a channel that is
        // zero by symmetry (roll under an in-phase road) is compared at the right scale.
        let peak = |o: usize| b.values[o].iter().map(|z| z.norm()).fold(0.0, f64::max);
        for o in 0..chans.len() {
            let scale = (0..chans.len())
                .filter(|p| chans[*p].unit == chans[o].unit)
                .map(peak)
                .fold(0.0, f64::max);
            for (x, y) in a.values[o].iter().zip(&b.values[o]) {
                assert!(
                    (x - y).norm() <= 1e-9 * scale.max(1e-300),
                    "{}: {} {exc:?}: {x} vs {y}",
                    m.name(),
                    chans[o].name
                );
            }
        }
    }
}

#[test]
fn modal_superposition_equals_direct_solve_on_every_preset() {
    let f = log_grid(0.05, 60.0, 300);
    for name in presets::names() {
        assert_modal_equals_direct(&preset(name), &f);
    }
}

#[test]
fn sprung_displacement_follows_the_road_at_low_frequency() {
    for name in presets::names() {
        let m = preset(name);
        let frf = FrequencyResponse::new(&m).unwrap();
        let exc = Excitation::Road {
            speed: RoadSpeed::Fixed(20.0),
            tracks: TrackCoupling::InPhase,
        };
        // The sprung body is the first body of every preset.
        let sprung = format!("{}.z", m.bodies()[0].name);
        let chans = [m.channel(&sprung).unwrap()];
        let r = frf.response(&exc, &chans, &[1e-5], Method::Auto).unwrap();
        assert!(
            (r.magnitude(0)[0] - 1.0).abs() < 1e-6,
            "{name}: {}",
            r.magnitude(0)[0]
        );
    }
}

#[test]
fn reciprocity_of_point_forces() {
    let m = preset("full-car-10dof");
    let frf = FrequencyResponse::new(&m).unwrap();
    let body = m.body_index("body").unwrap();
    let seat = m.body_index("seat_driver").unwrap();
    let p_fl = m.bodies()[body]
        .points
        .iter()
        .find(|p| p.0 == "rr")
        .unwrap()
        .1;
    let f = log_grid(0.2, 30.0, 50);
    // Force at body.rr, response at seat_driver.z  vs  force at seat_driver, response at body.rr.z.
    let a = frf
        .response(
            &Excitation::force_at(&m, body, p_fl, [0.0, 0.0, 1.0]),
            &[m.channel("seat_driver.z").unwrap()],
            &f,
            Method::Modal,
        )
        .unwrap();
    let b = frf
        .response(
            &Excitation::force_at(&m, seat, m.bodies()[seat].cg, [0.0, 0.0, 1.0]),
            &[m.channel("body.rr.z").unwrap()],
            &f,
            Method::Modal,
        )
        .unwrap();
    for (x, y) in a.values[0].iter().zip(&b.values[0]) {
        assert!((x - y).norm() <= 1e-9 * y.norm());
    }
}

#[test]
fn results_do_not_depend_on_thread_count() {
    let m = preset("full-car-10dof");
    let frf = FrequencyResponse::new(&m).unwrap();
    let chans: Vec<_> = m.channels().iter().take(40).collect();
    let f = log_grid(0.1, 30.0, 5000);
    let exc = Excitation::Road {
        speed: RoadSpeed::Fixed(15.0),
        tracks: TrackCoupling::InPhase,
    };
    let many = frf.response(&exc, &chans, &f, Method::Modal).unwrap();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let one = pool.install(|| frf.response(&exc, &chans, &f, Method::Modal).unwrap());
    assert_eq!(many.values, one.values);
}

#[test]
fn bad_frequencies_are_rejected() {
    let m = preset("quarter-car");
    let frf = FrequencyResponse::new(&m).unwrap();
    let c = [m.channel("body.z").unwrap()];
    assert!(frf
        .response(&Excitation::Contact(0), &c, &[f64::NAN], Method::Auto)
        .is_err());
    assert!(frf
        .response(&Excitation::Contact(0), &c, &[-1.0], Method::Auto)
        .is_err());
    assert!(FrequencyGrid::Log {
        from: 0.0,
        to: 1.0,
        points: 3
    }
    .frequencies()
    .is_err());
}

fn chain_model(params: &[(f64, f64, f64)]) -> Model {
    let mut s = String::new();
    for (i, (m, _, _)) in params.iter().enumerate() {
        s += &format!("[[body]]\nname = \"b{i}\"\nmass = {m}\ndofs = [\"z\"]\n\n");
    }
    s += "[[contact]]\nname = \"c\"\nx = 0\n\n";
    for (i, (_, k, c)) in params.iter().enumerate() {
        let from = if i == 0 {
            "road.c".to_string()
        } else {
            format!("b{}", i - 1)
        };
        s += &format!(
            "[[element]]\nname = \"e{i}\"\ntype = \"spring-damper\"\nfrom = \"{from}\"\nto = \"b{i}\"\nstiffness = {k}\ndamping = {c}\n\n"
        );
    }
    Model::from_toml(&s).unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(32))]
    #[test]
    fn modal_equals_direct_on_random_chains(
        params in prop::collection::vec((1.0..500.0f64, 1e3..3e5f64, 0.0..4000.0f64), 1..6)
    ) {
        let m = chain_model(&params);
        assert_modal_equals_direct(&m, &log_grid(0.05, 80.0, 120));
    }
}

#[test]
fn named_ride_gains_of_the_quarter_car_match_closed_forms() {
    use jounce::ride::gains::{resolve, RideGain};
    let m = preset("quarter-car");
    let (ms, mus, ks, kt, cs) = (454.5, 45.45, 22_000.0, 176_000.0, 1897.2717253993956);
    let (mu, c, k1, k2) = (mus / ms, cs / ms, kt / ms, ks / ms);
    let frf = FrequencyResponse::new(&m).unwrap();
    let f = log_grid(0.2, 40.0, 120);
    let get = |g: RideGain| {
        let r = resolve(&m, g).unwrap();
        assert_eq!(r.len(), 1);
        let rg = &r[0];
        frf.response(&rg.excitation, &[&rg.channel], &f, Method::Auto)
            .unwrap()
            .values[0]
            .clone()
    };
    let iso = get(RideGain::Isolation);
    let iso_acc = get(RideGain::IsolationAcc);
    let travel = get(RideGain::Travel);
    let tire = get(RideGain::TireDeflection);
    let load = get(RideGain::TireLoad);
    let w_static = (ms + mus) * m.gravity();
    for (i, &fi) in f.iter().enumerate() {
        let w = 2.0 * PI * fi;
        let d = c64::new(
            mu * w.powi(4) - (k1 + k2 * mu + k2) * w * w + k1 * k2,
            k1 * c * w - (1.0 + mu) * c * w.powi(3),
        );
        let zs = c64::new(k1 * k2, k1 * c * w) / d;
        // Sprung equation: Zu = Zs (Ks + jωC − Mω²)/(Ks + jωC).
        let zu = zs * c64::new(ks - ms * w * w, w * cs) / c64::new(ks, w * cs);
        let want = [
            (iso[i], zs),
            (iso_acc[i], zs * (-w * w)),
            (travel[i], zu - zs),
            (tire[i], c64::new(1.0, 0.0) - zu),
            (load[i], (c64::new(1.0, 0.0) - zu) * (kt / w_static)),
        ];
        for (k, (got, exp)) in want.iter().enumerate() {
            assert!(
                (got - exp).norm() <= 1e-9 * exp.norm(),
                "gain {k} at {fi} Hz: {got} vs {exp}"
            );
        }
    }
}

#[test]
fn sinusoidal_sweep_amplitudes_at_low_speed_follow_the_road() {
    use jounce::frequency::sweep::sinusoidal_road;
    let m = preset("full-car-10dof");
    let frf = FrequencyResponse::new(&m).unwrap();
    let chans: Vec<_> = ["wheel_fl.z", "wheel_rr.z", "body.z", "body.pitch"]
        .iter()
        .map(|c| m.channel(c).unwrap())
        .collect();
    // 0.01 m/s on a 4.5 m wave: 2.2 mHz, quasi-static.
    let r = sinusoidal_road(&frf, 4.5, 0.05, &[0.01], TrackCoupling::InPhase, &chans).unwrap();
    let amp = |o: usize| r.outputs[o].amplitude[0];
    assert!((amp(0) - 0.05).abs() < 1e-6 && (amp(1) - 0.05).abs() < 1e-6);
    // Quasi-static: every spring is undeflected, so the body's front points (x = 1.2 m) follow
    // the road under the front wheels and its rear points (x = −1.4 m) the road under the rear
    // wheels, which lags by the phase 2π·2.6/4.5. Heave at the CG interpolates between them,
    // pitch is their difference over the wheelbase (positive pitch lowers the nose).
    let phase = 2.0 * PI * 2.6 / 4.5;
    let rear = c64::new(phase.cos(), -phase.sin());
    let z = (1.4 * c64::new(1.0, 0.0) + 1.2 * rear) / 2.6;
    let theta = (rear - c64::new(1.0, 0.0)) / 2.6;
    assert!(
        (amp(2) - 0.05 * z.norm()).abs() < 1e-6,
        "{} vs {}",
        amp(2),
        0.05 * z.norm()
    );
    assert!((amp(3) - 0.05 * theta.norm()).abs() < 1e-6);
}
