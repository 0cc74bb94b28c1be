//! Time-domain pieces against the frequency domain: the steady state of an exact (first-order
//! hold) simulation under a sinusoidal road equals the FRF amplitude on every preset.

use std::f64::consts::PI;

use jounce::frequency::{Excitation, FrequencyResponse, Method, RoadSpeed, TrackCoupling};
use jounce::model::presets;
use jounce::model::state_space::StateSpace;
use jounce::time::{Discretization, Hold};

#[test]
fn steady_state_under_a_sine_road_equals_the_frf_on_every_preset() {
    let (f, amp, v, dt, duration) = (1.7, 0.01, 15.0, 1e-3, 40.0);
    let w = 2.0 * PI * f;
    for name in presets::names() {
        let m = presets::load(name).unwrap().unwrap();
        let ss = StateSpace::from_model(&m).unwrap();
        let disc = Discretization::from_state_space(&ss, dt, Hold::First);
        let nc = m.contacts.len();
        let front = m
            .contacts
            .iter()
            .map(|c| c.x)
            .fold(f64::NEG_INFINITY, f64::max);
        let tau: Vec<f64> = m.contacts.iter().map(|c| (front - c.x) / v).collect();
        let road = |t: f64| -> Vec<f64> {
            let mut u = vec![0.0; 2 * nc];
            for j in 0..nc {
                u[j] = amp * (w * (t - tau[j])).sin();
                u[nc + j] = amp * w * (w * (t - tau[j])).cos();
            }
            u
        };
        let n = m.n_dofs();
        let steps = (duration / dt) as usize;
        let last = (2.0 / f / dt) as usize; // two periods
        let mut x = vec![0.0; 2 * n];
        let mut y = vec![0.0; 2 * n];
        let mut peak = vec![0.0f64; n];
        let mut u0 = road(0.0);
        for k in 0..steps {
            let u1 = road((k + 1) as f64 * dt);
            disc.step(&x, &u0, &u1, &mut y);
            std::mem::swap(&mut x, &mut y);
            u0 = u1;
            if k >= steps - last {
                for i in 0..n {
                    peak[i] = peak[i].max(x[i].abs());
                }
            }
        }
        let frf = FrequencyResponse::new(&m).unwrap();
        let chans: Vec<_> = m
            .dof_names()
            .iter()
            .map(|d| m.channel(d).unwrap())
            .collect();
        let exc = Excitation::Road {
            speed: RoadSpeed::Fixed(v),
            tracks: TrackCoupling::InPhase,
        };
        let h = frf.response(&exc, &chans, &[f], Method::Auto).unwrap();
        let scale = (0..n).map(|i| h.values[i][0].norm()).fold(0.0, f64::max);
        for i in 0..n {
            let want = h.values[i][0].norm() * amp;
            if want < 1e-6 * scale * amp {
                assert!(
                    peak[i] < 1e-6 * scale * amp,
                    "{name} {}: {}",
                    chans[i].name,
                    peak[i]
                );
                continue;
            }
            assert!(
                (peak[i] / want - 1.0).abs() < 1e-3,
                "{name} {}: time {} vs FRF {want}",
                chans[i].name,
                peak[i]
            );
        }
    }
}
