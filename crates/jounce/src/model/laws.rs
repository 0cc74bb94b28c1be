//! Force laws of elements: linear, cubic (Duffing), tabulated force–deflection and force–velocity
//! curves (monotone or piecewise-linear interpolation, separate bump and rebound branches),
//! two-rate dampers, bump and rebound stops with a gap, preload and unilateral contact (tire
//! lift-off).
//!
//! Sign convention as everywhere in jounce: deflection `δ` is **compression** (positive when the
//! ends approach), rate `v = δ̇`, force positive in compression (pushes the ends apart). The total
//! force is
//!
//! ```text
//! F(δ, v) = preload + spring(δ) + damper(v) + bump_stop(δ) + rebound_stop(δ)
//! F       = max(F, 0)                    if the element lifts off (a tire leaving the road)
//! ```
//!
//! Tables are extrapolated **linearly** beyond their ends, with the slope of the interpolant at the
//! end point (so a monotone table stays monotone).

use serde::{Deserialize, Serialize};

/// How a table is interpolated between its points.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Interpolation {
    /// Monotone piecewise-cubic Hermite (Fritsch–Carlson): smooth, never overshoots the data.
    Monotone,
    /// Straight lines between points (a piecewise-linear / progressive characteristic).
    Linear,
}

/// A tabulated curve `y(x)` with strictly increasing `x`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Curve {
    /// Abscissae, strictly increasing.
    pub x: Vec<f64>,
    /// Ordinates.
    pub y: Vec<f64>,
    /// Slopes at the points (Hermite form; for linear interpolation the chord slopes are used).
    slope: Vec<f64>,
    /// Interpolation between points.
    pub interpolation: Interpolation,
}

impl Curve {
    /// Build a curve; `x` must be strictly increasing and at least two points long (checked by the
    /// caller, which knows where the numbers came from).
    pub fn new(x: Vec<f64>, y: Vec<f64>, interpolation: Interpolation) -> Curve {
        let n = x.len();
        debug_assert!(n >= 2 && y.len() == n);
        let h: Vec<f64> = (0..n - 1).map(|i| x[i + 1] - x[i]).collect();
        let d: Vec<f64> = (0..n - 1).map(|i| (y[i + 1] - y[i]) / h[i]).collect();
        let mut m = vec![0.0; n];
        match interpolation {
            Interpolation::Linear => {}
            Interpolation::Monotone => {
                // Fritsch–Carlson with the weighted harmonic mean (as in PCHIP).
                for i in 1..n - 1 {
                    if d[i - 1] * d[i] > 0.0 {
                        let w1 = 2.0 * h[i] + h[i - 1];
                        let w2 = h[i] + 2.0 * h[i - 1];
                        m[i] = (w1 + w2) / (w1 / d[i - 1] + w2 / d[i]);
                    }
                }
                let end = |h0: f64, h1: f64, d0: f64, d1: f64| {
                    let s = ((2.0 * h0 + h1) * d0 - h0 * d1) / (h0 + h1);
                    if s * d0 <= 0.0 {
                        0.0
                    } else if d0 * d1 <= 0.0 && s.abs() > 3.0 * d0.abs() {
                        3.0 * d0
                    } else {
                        s
                    }
                };
                if n == 2 {
                    m[0] = d[0];
                    m[1] = d[0];
                } else {
                    m[0] = end(h[0], h[1], d[0], d[1]);
                    m[n - 1] = end(h[n - 2], h[n - 3], d[n - 2], d[n - 3]);
                }
            }
        }
        Curve {
            x,
            y,
            slope: m,
            interpolation,
        }
    }

    fn segment(&self, x: f64) -> usize {
        // Index i with x[i] <= x < x[i+1], clamped to the first/last segment.
        let n = self.x.len();
        match self.x[1..n - 1].partition_point(|&xi| xi <= x) {
            i if i >= n - 1 => n - 2,
            i => i,
        }
    }

    fn end_slope(&self, last: bool) -> f64 {
        let n = self.x.len();
        match (self.interpolation, last) {
            (Interpolation::Linear, false) => (self.y[1] - self.y[0]) / (self.x[1] - self.x[0]),
            (Interpolation::Linear, true) => {
                (self.y[n - 1] - self.y[n - 2]) / (self.x[n - 1] - self.x[n - 2])
            }
            (Interpolation::Monotone, false) => self.slope[0],
            (Interpolation::Monotone, true) => self.slope[n - 1],
        }
    }

    /// Value and derivative at `x`.
    pub fn eval(&self, x: f64) -> (f64, f64) {
        let n = self.x.len();
        if x <= self.x[0] {
            let s = self.end_slope(false);
            return (self.y[0] + s * (x - self.x[0]), s);
        }
        if x >= self.x[n - 1] {
            let s = self.end_slope(true);
            return (self.y[n - 1] + s * (x - self.x[n - 1]), s);
        }
        let i = self.segment(x);
        let h = self.x[i + 1] - self.x[i];
        let t = (x - self.x[i]) / h;
        match self.interpolation {
            Interpolation::Linear => {
                let s = (self.y[i + 1] - self.y[i]) / h;
                (self.y[i] + s * (x - self.x[i]), s)
            }
            Interpolation::Monotone => {
                let (y0, y1, m0, m1) = (self.y[i], self.y[i + 1], self.slope[i], self.slope[i + 1]);
                let t2 = t * t;
                let t3 = t2 * t;
                let h00 = 2.0 * t3 - 3.0 * t2 + 1.0;
                let h10 = t3 - 2.0 * t2 + t;
                let h01 = -2.0 * t3 + 3.0 * t2;
                let h11 = t3 - t2;
                let v = h00 * y0 + h10 * h * m0 + h01 * y1 + h11 * h * m1;
                let d00 = (6.0 * t2 - 6.0 * t) / h;
                let d10 = 3.0 * t2 - 4.0 * t + 1.0;
                let d01 = (-6.0 * t2 + 6.0 * t) / h;
                let d11 = 3.0 * t2 - 2.0 * t;
                (v, d00 * y0 + d10 * m0 + d01 * y1 + d11 * m1)
            }
        }
    }
}

/// The spring part of a law.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SpringLaw {
    /// No spring (a pure damper).
    None,
    /// `k·δ`.
    Linear {
        /// N/m.
        k: f64,
    },
    /// `k·(δ + ε·δ³)` (Duffing; ε > 0 hardening, ε < 0 softening).
    Cubic {
        /// N/m.
        k: f64,
        /// 1/m².
        epsilon: f64,
    },
    /// Tabulated force–deflection (N vs m).
    Table(Curve),
}

/// The damper part of a law.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum DamperLaw {
    /// No damper.
    None,
    /// `c·v`.
    Linear {
        /// N·s/m.
        c: f64,
    },
    /// `c_bump·v` in compression (v > 0), `c_rebound·v` in extension.
    TwoRate {
        /// N·s/m, v > 0.
        bump: f64,
        /// N·s/m, v < 0.
        rebound: f64,
    },
    /// Tabulated force–velocity (N vs m/s).
    Table(Curve),
}

/// A stop: a stiff spring that engages after a gap.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Stop {
    /// Free travel before contact, m (≥ 0).
    pub gap: f64,
    /// Stiffness once in contact, N/m.
    pub stiffness: f64,
}

/// A kink of a law: where it changes branch.
#[derive(Debug, Clone, Copy)]
enum Kink {
    BumpStop(f64),
    ReboundStop(f64),
    LiftOff,
    DamperSwitch,
}

/// The complete force law of an element.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ElementLaw {
    /// Force at zero deflection and rate, N (compression positive).
    pub preload: f64,
    /// Spring part.
    pub spring: SpringLaw,
    /// Damper part.
    pub damper: DamperLaw,
    /// Engages when the compression exceeds the gap.
    pub bump_stop: Option<Stop>,
    /// Engages when the extension exceeds the gap.
    pub rebound_stop: Option<Stop>,
    /// Unilateral: the element can push but not pull (a tire leaving the road).
    pub lift_off: bool,
}

impl ElementLaw {
    /// A linear spring-damper `k·δ + c·v`.
    pub fn linear(k: f64, c: f64) -> ElementLaw {
        ElementLaw {
            preload: 0.0,
            spring: if k != 0.0 {
                SpringLaw::Linear { k }
            } else {
                SpringLaw::None
            },
            damper: if c != 0.0 {
                DamperLaw::Linear { c }
            } else {
                DamperLaw::None
            },
            bump_stop: None,
            rebound_stop: None,
            lift_off: false,
        }
    }

    /// True if the force is affine in (δ, v): linear spring and damper, no stops, no lift-off (a
    /// preload is allowed).
    pub fn is_linear(&self) -> bool {
        matches!(self.spring, SpringLaw::None | SpringLaw::Linear { .. })
            && matches!(self.damper, DamperLaw::None | DamperLaw::Linear { .. })
            && self.bump_stop.is_none()
            && self.rebound_stop.is_none()
            && !self.lift_off
    }

    /// Short description for tables ("linear", "cubic + lift-off", …).
    pub fn describe(&self) -> String {
        let mut parts: Vec<&str> = Vec::new();
        match self.spring {
            SpringLaw::Cubic { .. } => parts.push("cubic spring"),
            SpringLaw::Table(_) => parts.push("tabulated spring"),
            _ => {}
        }
        match self.damper {
            DamperLaw::TwoRate { .. } => parts.push("two-rate damper"),
            DamperLaw::Table(_) => parts.push("tabulated damper"),
            _ => {}
        }
        if self.bump_stop.is_some() {
            parts.push("bump stop");
        }
        if self.rebound_stop.is_some() {
            parts.push("rebound stop");
        }
        if self.lift_off {
            parts.push("lift-off");
        }
        if self.preload != 0.0 {
            parts.push("preload");
        }
        if parts.is_empty() {
            "linear".into()
        } else {
            parts.join(" + ")
        }
    }

    /// Force before the lift-off clamp, and its partial derivatives (∂F/∂δ, ∂F/∂v).
    pub fn raw(&self, d: f64, v: f64) -> (f64, f64, f64) {
        let (mut f, mut kd) = match &self.spring {
            SpringLaw::None => (0.0, 0.0),
            SpringLaw::Linear { k } => (k * d, *k),
            SpringLaw::Cubic { k, epsilon } => (
                k * (d + epsilon * d * d * d),
                k * (1.0 + 3.0 * epsilon * d * d),
            ),
            SpringLaw::Table(c) => c.eval(d),
        };
        let (fc, cv) = match &self.damper {
            DamperLaw::None => (0.0, 0.0),
            DamperLaw::Linear { c } => (c * v, *c),
            DamperLaw::TwoRate { bump, rebound } => {
                let c = if v >= 0.0 { *bump } else { *rebound };
                (c * v, c)
            }
            DamperLaw::Table(c) => c.eval(v),
        };
        f += fc + self.preload;
        if let Some(s) = self.bump_stop {
            if d > s.gap {
                f += s.stiffness * (d - s.gap);
                kd += s.stiffness;
            }
        }
        if let Some(s) = self.rebound_stop {
            if d < -s.gap {
                f += s.stiffness * (d + s.gap);
                kd += s.stiffness;
            }
        }
        (f, kd, cv)
    }

    /// Total force, N.
    #[inline]
    pub fn force(&self, d: f64, v: f64) -> f64 {
        let f = self.raw(d, v).0;
        if self.lift_off && f < 0.0 {
            0.0
        } else {
            f
        }
    }

    /// Force and its tangent (∂F/∂δ, ∂F/∂v) at (δ, v). A lifted-off element has zero tangent; at
    /// exactly zero force the engaged branch is used.
    pub fn tangent(&self, d: f64, v: f64) -> (f64, f64, f64) {
        let (f, k, c) = self.raw(d, v);
        if self.lift_off && f < 0.0 {
            (0.0, 0.0, 0.0)
        } else {
            (f, k, c)
        }
    }

    /// Stiffness and damping of the linearisation about compression `d` at rest: the tangent
    /// stiffness, and the damping slope at zero velocity (the mean of the two rates for a
    /// two-rate damper, whose slope jumps there). A lifted-off element contributes nothing.
    pub fn linearized(&self, d: f64) -> (f64, f64) {
        let (f, k, _) = self.raw(d, 0.0);
        if self.lift_off && f < 0.0 {
            return (0.0, 0.0);
        }
        let c = match &self.damper {
            DamperLaw::None => 0.0,
            DamperLaw::Linear { c } => *c,
            DamperLaw::TwoRate { bump, rebound } => 0.5 * (bump + rebound),
            DamperLaw::Table(curve) => curve.eval(0.0).1,
        };
        (k, c)
    }

    /// The kinks of this law, in a fixed order (stops, lift-off, two-rate damper).
    fn kinks(&self) -> impl Iterator<Item = Kink> + '_ {
        [
            self.bump_stop.map(|s| Kink::BumpStop(s.gap)),
            self.rebound_stop.map(|s| Kink::ReboundStop(s.gap)),
            self.lift_off.then_some(Kink::LiftOff),
            matches!(self.damper, DamperLaw::TwoRate { .. }).then_some(Kink::DamperSwitch),
        ]
        .into_iter()
        .flatten()
    }

    /// Number of switching functions (places where the law has a kink): stops, lift-off, two-rate
    /// damper. Used by event location.
    pub fn n_switches(&self) -> usize {
        self.kinks().count()
    }

    /// Write the switching functions at (δ, v) into `out` (length [`Self::n_switches`]); each
    /// changes sign where the law changes branch. Their meaning is [`Self::switch_kind`].
    pub fn switches(&self, d: f64, v: f64, out: &mut [f64]) {
        for (o, k) in out.iter_mut().zip(self.kinks()) {
            *o = match k {
                Kink::BumpStop(gap) => d - gap,
                Kink::ReboundStop(gap) => -d - gap,
                Kink::LiftOff => self.raw(d, v).0,
                Kink::DamperSwitch => v,
            };
        }
    }

    /// What switching function `i` means: (name when it becomes positive, name when it becomes
    /// negative).
    pub fn switch_kind(&self, i: usize) -> (&'static str, &'static str) {
        match self.kinks().nth(i) {
            Some(Kink::BumpStop(_)) => ("bump-stop contact", "bump-stop release"),
            Some(Kink::ReboundStop(_)) => ("rebound-stop contact", "rebound-stop release"),
            Some(Kink::LiftOff) => ("contact", "lift-off"),
            Some(Kink::DamperSwitch) => ("damper to bump", "damper to rebound"),
            None => ("?", "?"),
        }
    }

    /// The largest stiffness the law can reach within `range` of compression (for stability
    /// limits of explicit integrators): spring tangent sampled over the range plus engaged stops.
    pub fn max_stiffness(&self, range: (f64, f64)) -> f64 {
        let mut k: f64 = 0.0;
        for i in 0..=64 {
            let d = range.0 + (range.1 - range.0) * i as f64 / 64.0;
            k = k.max(self.raw(d, 0.0).1.abs());
        }
        k
    }

    /// The largest damping rate (∂F/∂v) of the law over `|v| ≤ vmax`.
    pub fn max_damping(&self, vmax: f64) -> f64 {
        let mut c: f64 = 0.0;
        for i in 0..=64 {
            let v = -vmax + 2.0 * vmax * i as f64 / 64.0;
            c = c.max(self.raw(0.0, v).2.abs());
        }
        c
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn monotone_table_reproduces_a_line_and_stays_monotone() {
        let c = Curve::new(
            vec![-1.0, 0.0, 1.0, 3.0],
            vec![-2.0, 0.0, 2.0, 6.0],
            Interpolation::Monotone,
        );
        for x in [-2.0, -0.5, 0.3, 2.2, 4.0] {
            let (v, s) = c.eval(x);
            assert!(
                (v - 2.0 * x).abs() < 1e-12 && (s - 2.0).abs() < 1e-12,
                "{x}"
            );
        }
        // Steep progressive data: never overshoots between points.
        let c = Curve::new(
            vec![0.0, 1.0, 2.0, 3.0],
            vec![0.0, 0.1, 0.2, 10.0],
            Interpolation::Monotone,
        );
        let mut last = -1.0;
        for i in 0..=300 {
            let (v, s) = c.eval(i as f64 * 0.01);
            assert!(v >= last && s >= 0.0);
            last = v;
        }
        assert!(c.eval(1.5).0 <= 0.2);
    }

    #[test]
    fn linear_table_and_extrapolation() {
        let c = Curve::new(
            vec![0.0, 1.0, 2.0],
            vec![0.0, 1.0, 3.0],
            Interpolation::Linear,
        );
        assert_eq!(c.eval(0.5), (0.5, 1.0));
        assert_eq!(c.eval(1.5), (2.0, 2.0));
        assert_eq!(c.eval(3.0), (5.0, 2.0));
        assert_eq!(c.eval(-1.0), (-1.0, 1.0));
    }

    #[test]
    fn law_pieces_add_up() {
        let mut law = ElementLaw::linear(1000.0, 10.0);
        law.preload = 50.0;
        law.bump_stop = Some(Stop {
            gap: 0.02,
            stiffness: 1e5,
        });
        law.lift_off = true;
        assert_eq!(law.force(0.01, 1.0), 50.0 + 10.0 + 10.0);
        assert!((law.force(0.03, 0.0) - (50.0 + 30.0 + 1e5 * 0.01)).abs() < 1e-9);
        assert_eq!(law.force(-0.1, 0.0), 0.0);
        let (f, k, c) = law.tangent(-0.1, 0.0);
        assert_eq!((f, k, c), (0.0, 0.0, 0.0));
        let cubic = ElementLaw {
            spring: SpringLaw::Cubic {
                k: 100.0,
                epsilon: 50.0,
            },
            ..ElementLaw::linear(0.0, 0.0)
        };
        let (f, k, _) = cubic.tangent(0.1, 0.0);
        assert!((f - 100.0 * (0.1 + 0.05)).abs() < 1e-12);
        assert!((k - 100.0 * (1.0 + 1.5)).abs() < 1e-12);
    }
}
