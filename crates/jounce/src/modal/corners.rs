//! Per-corner ride estimates of Gillespie (ch. 5) and the course notes (S0).
//!
//! A *corner* is found from the model's topology, not from names: each `tire` element, the body it
//! carries (the unsprung mass), and the springs joining that body to other bodies (the suspension).
//! With `W` the static load the suspension carries (from the static equilibrium under gravity):
//!
//! - ride rate `RR = ks·kt/(ks + kt)` (springs in series, eq. 5-8);
//! - sprung natural frequency `fn = √(RR·g/W)/2π` (eq. 5-9b), the same as `√(g/Δ)/2π` with the
//!   static deflection `Δ = W/RR`;
//! - suspension-only estimate `√(ks·g/W)/2π` (rigid tyre, Δ = W/ks);
//! - wheel-hop estimate `√((ks + kt)/mus)/2π` (body held still);
//! - the exact two natural frequencies of the 2-DOF quarter car with `ms = W/g`, from
//!   `ω⁴·ms·mus − ω²·(ms·ks + ms·kt + mus·ks) + ks·kt = 0`.

use serde::Serialize;

use crate::model::statics::static_state;
use crate::model::{Dof, ElementKind, Endpoint, Model};

/// Estimates for one corner.
#[derive(Debug, Clone, Serialize)]
pub struct CornerEstimate {
    /// The tyre element.
    pub tire: String,
    /// The unsprung body.
    pub wheel: String,
    /// Suspension spring elements.
    pub suspension: Vec<String>,
    /// Suspension stiffness ks (sum of the springs), N/m.
    pub suspension_rate_n_per_m: f64,
    /// Tyre stiffness kt, N/m.
    pub tire_rate_n_per_m: f64,
    /// Ride rate, N/m.
    pub ride_rate_n_per_m: f64,
    /// Static load carried by the suspension (sprung weight on this corner), N.
    pub sprung_load_n: f64,
    /// Static tyre load, N.
    pub tire_load_n: f64,
    /// Unsprung mass, kg.
    pub unsprung_mass_kg: f64,
    /// Static deflection of suspension and tyre in series, W/RR, m.
    pub static_deflection_m: f64,
    /// Sprung (ride) natural frequency from the ride rate, Hz.
    pub ride_hz: f64,
    /// Sprung natural frequency with a rigid tyre, Hz.
    pub suspension_only_hz: f64,
    /// Wheel-hop natural frequency estimate, Hz.
    pub wheel_hop_hz: f64,
    /// Exact undamped frequencies of the equivalent 2-DOF quarter car, Hz.
    pub quarter_car_hz: [f64; 2],
}

/// Roots (Hz) of `ω⁴·ms·mus − ω²·(ms·ks + ms·kt + mus·ks) + ks·kt = 0`, ascending.
pub fn quarter_car_frequencies(ms: f64, mus: f64, ks: f64, kt: f64) -> [f64; 2] {
    let a = ms * mus;
    let b = ms * ks + ms * kt + mus * ks;
    let c = ks * kt;
    let disc = (b * b - 4.0 * a * c).sqrt();
    // Numerically stable pair: the larger root directly, the smaller from the product c/a.
    let big = (b + disc) / (2.0 * a);
    let small = c / (a * big);
    let tau = 2.0 * std::f64::consts::PI;
    [small.sqrt() / tau, big.sqrt() / tau]
}

/// Corner estimates for every tyre of the model whose wheel hangs on a suspension.
pub fn corner_estimates(model: &Model) -> Vec<CornerEstimate> {
    let Ok(statics) = static_state(model) else {
        return Vec::new();
    };
    let g = model.gravity;
    let tau = 2.0 * std::f64::consts::PI;
    let body_of = |p: &Endpoint| match p {
        Endpoint::Body { body, .. } => Some(*body),
        _ => None,
    };
    let mut out = Vec::new();
    for (ti, tire) in model.elements.iter().enumerate() {
        if tire.kind != ElementKind::Tire {
            continue;
        }
        let Some(wheel) = body_of(&tire.from).or(body_of(&tire.to)) else {
            continue;
        };
        let wb = &model.bodies[wheel];
        if !wb.dofs.contains(&Dof::Z) {
            continue;
        }
        let mut ks = 0.0;
        let mut load = 0.0;
        let mut names = Vec::new();
        for (ei, e) in model.elements.iter().enumerate() {
            if ei == ti || e.stiffness == 0.0 {
                continue;
            }
            let (a, b) = (body_of(&e.from), body_of(&e.to));
            let joins = matches!((a, b), (Some(x), Some(y)) if (x == wheel) != (y == wheel));
            if joins {
                ks += e.stiffness * e.axis[2] * e.axis[2];
                load += statics.element_force[ei] * e.axis[2];
                names.push(e.name.clone());
            }
        }
        if ks == 0.0 || load <= 0.0 {
            continue;
        }
        let kt = tire.stiffness;
        let rr = ks * kt / (ks + kt);
        let ms = load / g;
        let mus = wb.mass;
        out.push(CornerEstimate {
            tire: tire.name.clone(),
            wheel: wb.name.clone(),
            suspension: names,
            suspension_rate_n_per_m: ks,
            tire_rate_n_per_m: kt,
            ride_rate_n_per_m: rr,
            sprung_load_n: load,
            tire_load_n: statics.element_force[ti],
            unsprung_mass_kg: mus,
            static_deflection_m: load / rr,
            ride_hz: (rr * g / load).sqrt() / tau,
            suspension_only_hz: (ks * g / load).sqrt() / tau,
            wheel_hop_hz: ((ks + kt) / mus).sqrt() / tau,
            quarter_car_hz: quarter_car_frequencies(ms, mus, ks, kt),
        });
    }
    out
}
