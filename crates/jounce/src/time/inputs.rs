//! Time-domain inputs: a road driven at a speed (each contact delayed by its position, two
//! tracks) and force inputs (pulses, harmonics) at points of the bodies.

use serde::Serialize;

use crate::excitation::pulses::Pulse;
use crate::model::{Model, Track};
use crate::road::shapes::Shape;

/// Elevation along one wheel track as a function of distance.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Profile {
    /// Level road.
    Flat,
    /// An analytic shape (sine, bumps, ramps, chirp, sums).
    Shape(Shape),
    /// Samples `z[i]` at `x0 + i·dx`, linearly interpolated, level (at the end values) outside.
    Sampled {
        /// Position of the first sample, m.
        x0: f64,
        /// Spacing, m.
        dx: f64,
        /// Elevations, m.
        z: Vec<f64>,
    },
    /// Another profile times a factor (e.g. the right track 0.8× the left).
    Scaled(Box<Profile>, f64),
}

impl Profile {
    /// Shortest feature length (m) and corner positions (m), as [`Shape::features`]; a sampled
    /// profile's feature length is its spacing.
    pub fn features(&self) -> (f64, Vec<f64>) {
        match self {
            Profile::Flat => (f64::INFINITY, vec![]),
            Profile::Shape(s) => s.features(),
            Profile::Sampled { dx, .. } => (*dx, vec![]),
            Profile::Scaled(p, _) => p.features(),
        }
    }

    /// Elevations and slopes at `x0 + i·dx` for `i < z.len()`: [`Self::at`] at each point
    /// (shapes by their uniform-grid sampler, see [`Shape::sample_uniform`]).
    pub fn sample_uniform(&self, x0: f64, dx: f64, z: &mut [f64], slope: &mut [f64]) {
        match self {
            Profile::Shape(s) => s.sample_uniform(x0, dx, z, slope),
            Profile::Scaled(p, k) => {
                p.sample_uniform(x0, dx, z, slope);
                for (a, b) in z.iter_mut().zip(slope.iter_mut()) {
                    *a *= k;
                    *b *= k;
                }
            }
            _ => {
                for (i, (zi, si)) in z.iter_mut().zip(slope.iter_mut()).enumerate() {
                    (*zi, *si) = self.at(x0 + i as f64 * dx);
                }
            }
        }
    }

    /// Elevation (m) and slope (m/m) at distance `x`.
    pub fn at(&self, x: f64) -> (f64, f64) {
        match self {
            Profile::Flat => (0.0, 0.0),
            Profile::Shape(s) => s.elevation_slope(x),
            Profile::Sampled { x0, dx, z } => {
                let u = (x - x0) / dx;
                if z.is_empty() {
                    return (0.0, 0.0);
                }
                if u <= 0.0 {
                    return (z[0], 0.0);
                }
                let i = u.floor() as usize;
                if i + 1 >= z.len() {
                    return (z[z.len() - 1], 0.0);
                }
                let f = u - i as f64;
                let s = (z[i + 1] - z[i]) / dx;
                (z[i] + f * (z[i + 1] - z[i]), s)
            }
            Profile::Scaled(p, k) => {
                let (z, s) = p.at(x);
                (k * z, k * s)
            }
        }
    }
}

/// How fast the vehicle travels.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SpeedProfile {
    /// Constant speed, m/s.
    Constant(f64),
    /// `V(t) = v0 + a·t` (never below zero: the vehicle stops and stays).
    Accelerating {
        /// Initial speed, m/s.
        v0: f64,
        /// Acceleration, m/s².
        accel: f64,
    },
}

impl SpeedProfile {
    /// Distance travelled and speed at time `t`.
    pub fn at(&self, t: f64) -> (f64, f64) {
        match *self {
            SpeedProfile::Constant(v) => (v * t, v),
            SpeedProfile::Accelerating { v0, accel } => {
                let v = v0 + accel * t;
                if v >= 0.0 || accel >= 0.0 {
                    (v0 * t + 0.5 * accel * t * t, v.max(0.0))
                } else {
                    let t_stop = -v0 / accel;
                    (v0 * t_stop + 0.5 * accel * t_stop * t_stop, 0.0)
                }
            }
        }
    }
}

/// A road under the moving vehicle.
///
/// At time `t` the leading contact (largest x) is at road distance `start + s(t)`; a contact
/// `Δ = x_lead − x_c` behind it is at `start + s(t) − Δ`, so it meets every feature `Δ/V` later.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RoadInput {
    /// Left track (also used for centre-line contacts).
    pub left: Profile,
    /// Right track.
    pub right: Profile,
    /// Speed.
    pub speed: SpeedProfile,
    /// Road distance of the leading contact at t = 0, m.
    pub start: f64,
}

/// A force `F(t)·direction` at a point of a body, as a generalised force vector.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ForceInput {
    /// Label for outputs (`force:BODY.POINT:z`).
    pub label: String,
    /// Generalised force per unit force, one entry per DOF.
    pub generalized: Vec<f64>,
    /// Time history of the force, N.
    pub pulse: Pulse,
}

/// All external inputs of a simulation.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Inputs {
    /// Road (None: the contacts stay at zero).
    pub road: Option<RoadInput>,
    /// Force inputs.
    pub forces: Vec<ForceInput>,
}

impl Inputs {
    /// A road shape under both tracks (the right track scaled by `right_scale`) at a constant
    /// speed, leading contact at the shape's origin at t = 0; no forces.
    pub fn shape_road(shape: Shape, right_scale: f64, speed: f64) -> Inputs {
        let left = Profile::Shape(shape);
        let right = if right_scale == 1.0 {
            left.clone()
        } else {
            Profile::Scaled(Box::new(left.clone()), right_scale)
        };
        Inputs {
            road: Some(RoadInput {
                left,
                right,
                speed: SpeedProfile::Constant(speed),
                start: 0.0,
            }),
            forces: vec![],
        }
    }

    /// The chirp of benchmarks W2/W3: `f0 → f1` Hz over `duration` s at speed `v`, as the
    /// equivalent spatial chirp (wavelengths v/f0 → v/f1 over v·duration).
    pub fn chirp_road(
        amplitude: f64,
        f0: f64,
        f1: f64,
        duration: f64,
        v: f64,
        right_scale: f64,
    ) -> Inputs {
        Inputs::shape_road(
            Shape::Chirp {
                amplitude,
                from: f0 / v,
                to: f1 / v,
                length: v * duration,
                at: 0.0,
            },
            right_scale,
            v,
        )
    }
}

/// Inputs resolved for one model. Contacts that see the same base profile at the same lag (left
/// and right wheels of an axle over a scaled copy of one track) share one evaluation.
#[derive(Debug, Clone)]
pub(crate) struct BoundInputs {
    /// Distinct (base profile, lag).
    sources: Vec<(Profile, f64)>,
    /// Per contact: (source index, scale).
    contacts: Vec<(usize, f64)>,
    values: Vec<(f64, f64)>,
    road: Option<RoadInput>,
    pub(crate) forces: Vec<ForceInput>,
}

fn unscaled(p: &Profile) -> (Profile, f64) {
    match p {
        Profile::Scaled(inner, k) => {
            let (b, k2) = unscaled(inner);
            (b, k * k2)
        }
        other => (other.clone(), 1.0),
    }
}

impl BoundInputs {
    pub(crate) fn new(model: &Model, inputs: &Inputs) -> BoundInputs {
        let lead = model
            .contacts
            .iter()
            .map(|c| c.x)
            .fold(f64::NEG_INFINITY, f64::max);
        let mut sources: Vec<(Profile, f64)> = Vec::new();
        let mut contacts = Vec::new();
        if let Some(r) = &inputs.road {
            for c in &model.contacts {
                let p = match c.track {
                    Track::Right => &r.right,
                    _ => &r.left,
                };
                let (base, k) = unscaled(p);
                let lag = lead - c.x;
                let i = match sources.iter().position(|(b, l)| *b == base && *l == lag) {
                    Some(i) => i,
                    None => {
                        sources.push((base, lag));
                        sources.len() - 1
                    }
                };
                contacts.push((i, k));
            }
        }
        BoundInputs {
            values: vec![(0.0, 0.0); sources.len()],
            sources,
            contacts,
            road: inputs.road.clone(),
            forces: inputs.forces.clone(),
        }
    }

    /// Road displacement and velocity at every contact.
    #[inline]
    pub(crate) fn road(&mut self, t: f64, w: &mut [f64], wd: &mut [f64]) {
        let Some(r) = &self.road else {
            w.fill(0.0);
            wd.fill(0.0);
            return;
        };
        let (s, v) = r.speed.at(t);
        for (val, (p, lag)) in self.values.iter_mut().zip(&self.sources) {
            *val = p.at(r.start + s - lag);
        }
        for (j, &(i, k)) in self.contacts.iter().enumerate() {
            let (z, slope) = self.values[i];
            w[j] = k * z;
            wd[j] = k * slope * v;
        }
    }

    /// Shortest time scale of the inputs (s) and the times of their corners within
    /// `[0, duration]`, sorted. Roads at a varying speed contribute their time scale at the
    /// slowest speed reached and no corners.
    pub(crate) fn time_features(&self, duration: f64) -> (f64, Vec<f64>) {
        let mut scale = f64::INFINITY;
        let mut times = Vec::new();
        if let Some(r) = &self.road {
            let (v_end, v0) = (r.speed.at(duration).1, r.speed.at(0.0).1);
            let vmax = v_end.max(v0);
            for (p, lag) in &self.sources {
                let (len, corners) = p.features();
                if vmax > 0.0 {
                    scale = scale.min(len / vmax);
                }
                if let SpeedProfile::Constant(v) = r.speed {
                    if v > 0.0 {
                        times.extend(corners.iter().map(|x| (x - r.start + lag) / v));
                    }
                }
            }
        }
        for f in &self.forces {
            let (ts, corners) = f.pulse.features();
            scale = scale.min(ts);
            times.extend(corners);
        }
        times.retain(|t| *t > 0.0 && *t < duration);
        times.sort_by(f64::total_cmp);
        times.dedup_by(|a, b| (*a - *b).abs() <= 1e-12 * b.abs().max(1.0));
        (scale, times)
    }

    /// Number of distinct road sources.
    pub(crate) fn n_sources(&self) -> usize {
        self.sources.len()
    }

    /// Per contact: (source index, scale).
    pub(crate) fn contact_sources(&self) -> &[(usize, f64)] {
        &self.contacts
    }

    /// Elevation and vertical velocity of every distinct source at `t` (sources with
    /// `skip[k]` set are left alone).
    #[inline]
    pub(crate) fn sources_at(&mut self, t: f64, z: &mut [f64], zd: &mut [f64], skip: &[bool]) {
        let Some(r) = &self.road else {
            return;
        };
        let (s, v) = r.speed.at(t);
        for (k, (p, lag)) in self.sources.iter().enumerate() {
            if skip.get(k).copied().unwrap_or(false) {
                continue;
            }
            let (e, slope) = p.at(r.start + s - lag);
            z[k] = e;
            zd[k] = slope * v;
        }
    }

    /// Source `k` at `t0 + i·dt` for `i < z.len()` (elevation, vertical velocity), as
    /// [`Self::sources_at`] gives it at each time; at constant speed by the profile's
    /// uniform-grid sampler.
    pub(crate) fn source_uniform(&self, k: usize, t0: f64, dt: f64, z: &mut [f64], zd: &mut [f64]) {
        let Some(r) = &self.road else {
            z.fill(0.0);
            zd.fill(0.0);
            return;
        };
        let (p, lag) = &self.sources[k];
        match r.speed {
            SpeedProfile::Constant(v) => {
                p.sample_uniform(r.start + v * t0 - lag, v * dt, z, zd);
                for d in zd.iter_mut() {
                    *d *= v;
                }
            }
            _ => {
                for (i, (zi, di)) in z.iter_mut().zip(zd.iter_mut()).enumerate() {
                    let (s, v) = r.speed.at(t0 + i as f64 * dt);
                    let (e, slope) = p.at(r.start + s - lag);
                    *zi = e;
                    *di = slope * v;
                }
            }
        }
    }

    /// For a fixed time step `dt` at constant speed: sources that see the same profile as an
    /// earlier source a whole number of steps later, as `(source, donor, steps)`. Their values
    /// can be taken from the donor's history instead of being evaluated again.
    pub(crate) fn delayed_copies(&self, dt: f64) -> Vec<(usize, usize, usize)> {
        let Some(RoadInput {
            speed: SpeedProfile::Constant(v),
            ..
        }) = &self.road
        else {
            return Vec::new();
        };
        if *v <= 0.0 {
            return Vec::new();
        }
        let mut out = Vec::new();
        for k in 0..self.sources.len() {
            let donor = (0..k).find(|&j| {
                self.sources[j].0 == self.sources[k].0
                    && !out.iter().any(|&(s, _, _)| s == j)
                    && self.sources[k].1 > self.sources[j].1
            });
            if let Some(j) = donor {
                let steps = (self.sources[k].1 - self.sources[j].1) / (v * dt);
                let l = steps.round();
                if l >= 1.0 && (steps - l).abs() < 1e-9 * l && l < 1e7 {
                    out.push((k, j, l as usize));
                }
            }
        }
        out
    }

    /// Force amplitudes at `t`.
    #[inline]
    pub(crate) fn force_values(&self, t: f64, out: &mut [f64]) {
        for (o, f) in out.iter_mut().zip(&self.forces) {
            *o = f.pulse.force(t);
        }
    }
}
