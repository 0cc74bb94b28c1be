//! What drives the model in a frequency response: one road contact, the whole road at a speed
//! (each contact delayed by its longitudinal position), or a force at a point.

use std::f64::consts::PI;

use faer::c64;
use serde::Serialize;

use crate::model::channels::point_gradient;
use crate::model::{Model, Track};

/// How the left and right wheel tracks move relative to each other.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum TrackCoupling {
    /// Both tracks identical (pure heave/pitch input).
    InPhase,
    /// Right track = −left track (pure roll input).
    AntiPhase,
    /// Only the left track is rough; the right is flat.
    LeftOnly,
    /// Only the right track is rough.
    RightOnly,
}

impl TrackCoupling {
    /// For people: `in phase`, `in anti-phase`, `left only`, `right only`.
    pub fn describe(self) -> &'static str {
        match self {
            TrackCoupling::InPhase => "in phase",
            TrackCoupling::AntiPhase => "in anti-phase",
            TrackCoupling::LeftOnly => "left only",
            TrackCoupling::RightOnly => "right only",
        }
    }

    /// Amplitude factor of a contact on `track`. A centre-line contact sees the mean of the two
    /// tracks: 1 in phase, 0 in anti-phase, ½ when only one track is rough.
    pub fn weight(self, track: Track) -> f64 {
        match (self, track) {
            (TrackCoupling::InPhase, _) => 1.0,
            (TrackCoupling::AntiPhase, Track::Left) => 1.0,
            (TrackCoupling::AntiPhase, Track::Right) => -1.0,
            (TrackCoupling::AntiPhase, Track::Center) => 0.0,
            (TrackCoupling::LeftOnly, Track::Left) | (TrackCoupling::RightOnly, Track::Right) => {
                1.0
            }
            (TrackCoupling::LeftOnly, Track::Right) | (TrackCoupling::RightOnly, Track::Left) => {
                0.0
            }
            (_, Track::Center) => 0.5,
        }
    }
}

impl std::str::FromStr for TrackCoupling {
    type Err = crate::diagnostic::InvalidInput;

    /// `in-phase`, `anti-phase`, `left` or `right` (the CLI's `--tracks` of the frequency
    /// commands); an error names the field `tracks`.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "in-phase" => Ok(TrackCoupling::InPhase),
            "anti-phase" => Ok(TrackCoupling::AntiPhase),
            "left" => Ok(TrackCoupling::LeftOnly),
            "right" => Ok(TrackCoupling::RightOnly),
            _ => Err(crate::diagnostic::InvalidInput::new(
                "tracks",
                format!("unknown track relation `{s}`"),
            )
            .with_help("in-phase, anti-phase, left or right")),
        }
    }
}

/// How fast the road passes under the vehicle.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum RoadSpeed {
    /// Constant speed, m/s: a contact `Δx` behind the front one sees the road `Δx/V` later.
    Fixed(f64),
    /// A sinusoidal road of this wavelength (m) swept through speed: at frequency f the speed is
    /// `f·λ`, so the delay phase `2π·Δx/λ` is the same at every frequency.
    Wavelength(f64),
}

/// The input of a frequency response.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Excitation {
    /// Unit vertical displacement at one road contact (index), all others still.
    Contact(usize),
    /// Unit road amplitude under every contact, with wheelbase delay.
    Road {
        /// Speed or wavelength.
        speed: RoadSpeed,
        /// Left/right relation.
        tracks: TrackCoupling,
    },
    /// Unit force (N) acting on a point along a direction: its generalised force vector.
    Force {
        /// `∂(point displacement along the direction)/∂q`.
        generalized: Vec<f64>,
    },
}

/// Phase of one input term at angular frequency ω.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Delay {
    Time(f64),
    Phase(f64),
}

/// One input term: a generalised force `(k + jω c)·φ(ω)` with `φ = e^{−jωτ}` (or a fixed phase),
/// and the road displacement it puts under each contact, `feed[j]·φ(ω)` (for channels that read
/// the road directly, like a tyre's deflection). Contact weights are folded into `k`, `c`, `feed`.
#[derive(Debug, Clone)]
pub(crate) struct Term {
    pub k: Vec<f64>,
    pub c: Vec<f64>,
    pub feed: Vec<f64>,
    pub delay: Delay,
}

impl Term {
    #[inline]
    pub fn phasor(&self, omega: f64) -> c64 {
        let theta = match self.delay {
            Delay::Time(t) => omega * t,
            Delay::Phase(p) => p,
        };
        let (s, c) = theta.sin_cos();
        c64::new(c, -s)
    }

    /// Same phase at every frequency?
    pub fn constant_phase(&self) -> Option<c64> {
        match self.delay {
            Delay::Phase(p) => Some(c64::new(p.cos(), -p.sin())),
            Delay::Time(0.0) => Some(c64::new(1.0, 0.0)),
            Delay::Time(_) => None,
        }
    }

    fn same_delay(&self, other: &Term) -> bool {
        match (self.delay, other.delay) {
            (Delay::Time(a), Delay::Time(b)) | (Delay::Phase(a), Delay::Phase(b)) => a == b,
            _ => false,
        }
    }
}

/// Merge terms that share a delay (e.g. the two front wheels): fewer terms, same result.
fn merge(terms: Vec<Term>) -> Vec<Term> {
    let mut out: Vec<Term> = Vec::new();
    for t in terms {
        match out.iter_mut().find(|m| m.same_delay(&t)) {
            Some(m) => {
                for (a, b) in m.k.iter_mut().zip(&t.k) {
                    *a += b;
                }
                for (a, b) in m.c.iter_mut().zip(&t.c) {
                    *a += b;
                }
                for (a, b) in m.feed.iter_mut().zip(&t.feed) {
                    *a += b;
                }
            }
            None => out.push(t),
        }
    }
    out
}

impl Excitation {
    /// Unit force along `direction` (normalised) at `position` on body `body`.
    pub fn force_at(model: &Model, body: usize, position: [f64; 3], direction: [f64; 3]) -> Self {
        let len = direction.iter().map(|x| x * x).sum::<f64>().sqrt();
        let dir = direction.map(|x| x / len);
        Excitation::Force {
            generalized: point_gradient(&model.bodies[body], position, dir, model.n_dofs()),
        }
    }

    /// Unit of the input, for FRF units ("m" for road displacement, "N" for force).
    pub fn unit(&self) -> &'static str {
        match self {
            Excitation::Force { .. } => "N",
            _ => "m",
        }
    }

    pub(crate) fn terms(&self, model: &Model) -> Vec<Term> {
        let n = model.n_dofs();
        let nc = model.contacts.len();
        let road_term = |j: usize, weight: f64, delay: Delay| {
            let mut feed = vec![0.0; nc];
            feed[j] = weight;
            // Column j of Kᵤ and Cᵤ from the sparse matrices (a large model's are not dense).
            let column = |a: &crate::linalg::sparse::Csc| {
                let mut v = vec![0.0; n];
                for (i, x) in a.col(j) {
                    v[i] = weight * x;
                }
                v
            };
            Term {
                k: column(model.road_stiffness_sparse()),
                c: column(model.road_damping_sparse()),
                feed,
                delay,
            }
        };
        let terms = match self {
            Excitation::Contact(j) => vec![road_term(*j, 1.0, Delay::Time(0.0))],
            Excitation::Road { speed, tracks } => {
                let front = model
                    .contacts
                    .iter()
                    .map(|c| c.x)
                    .fold(f64::NEG_INFINITY, f64::max);
                model
                    .contacts
                    .iter()
                    .enumerate()
                    .filter(|(_, c)| tracks.weight(c.track) != 0.0)
                    .map(|(j, c)| {
                        let dx = front - c.x;
                        let delay = match speed {
                            RoadSpeed::Fixed(v) => Delay::Time(dx / v),
                            RoadSpeed::Wavelength(l) => Delay::Phase(2.0 * PI * dx / l),
                        };
                        road_term(j, tracks.weight(c.track), delay)
                    })
                    .collect()
            }
            Excitation::Force { generalized } => vec![Term {
                k: generalized.clone(),
                c: vec![0.0; n],
                feed: vec![0.0; nc],
                delay: Delay::Time(0.0),
            }],
        };
        merge(terms)
    }
}

#[cfg(test)]
mod tests {
    use super::TrackCoupling;

    #[test]
    fn track_coupling_parses_the_cli_words_and_names_the_field() {
        assert_eq!("in-phase".parse(), Ok(TrackCoupling::InPhase));
        assert_eq!("anti-phase".parse(), Ok(TrackCoupling::AntiPhase));
        assert_eq!("left".parse(), Ok(TrackCoupling::LeftOnly));
        assert_eq!("right".parse(), Ok(TrackCoupling::RightOnly));
        let e = "sideways".parse::<TrackCoupling>().unwrap_err();
        assert_eq!(e.field, "tracks");
        assert!(e.message.contains("`sideways`"));
    }
}
