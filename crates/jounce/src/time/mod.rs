//! Time-domain simulation: the equations of motion with nonlinear element laws ([`system`]),
//! road and force inputs ([`inputs`]), integrators behind one trait ([`integrators`]: exact
//! discretisation, RK4, Dormand–Prince 5(4) with events, central difference) and the driver
//! with outputs and statistics ([`simulate`]).

pub mod inputs;
pub mod integrators;
pub mod modal_exact;
pub mod simulate;
pub mod system;

use faer::Mat;

use crate::linalg::expm;
use crate::model::state_space::StateSpace;

/// How the input varies within a step.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Hold {
    /// Constant over the step (the value at its start).
    Zero,
    /// Linear between the values at the step's ends.
    First,
}

/// `x⁺ = Φ·x + Γ₀·u₀ + Γ₁·(u₁ − u₀)`: exact for inputs constant (ZOH, Γ₁ = 0) or linear (FOH)
/// over the step, from one matrix exponential of the augmented matrix
/// `[[A, B, 0], [0, 0, I], [0, 0, 0]]·dt`.
#[derive(Debug, Clone)]
pub struct Discretization {
    /// State transition e^{A·dt}.
    pub phi: Mat<f64>,
    /// `∫₀^dt e^{Aσ} dσ · B`.
    pub gamma0: Mat<f64>,
    /// `(1/dt)∫₀^dt e^{A(dt−τ)}·τ dτ · B` (zero for a zero-order hold).
    pub gamma1: Mat<f64>,
    /// Step, s.
    pub dt: f64,
}

impl Discretization {
    /// Discretise `ẋ = A x + B u` with step `dt`.
    pub fn new(a: &Mat<f64>, b: &Mat<f64>, dt: f64, hold: Hold) -> Self {
        let (n, m) = (a.nrows(), b.ncols());
        let size = n + 2 * m;
        let mut big = Mat::<f64>::zeros(size, size);
        for i in 0..n {
            for j in 0..n {
                big[(i, j)] = a[(i, j)] * dt;
            }
            for j in 0..m {
                big[(i, n + j)] = b[(i, j)] * dt;
            }
        }
        for j in 0..m {
            big[(n + j, n + m + j)] = dt;
        }
        let e = expm(&big);
        let phi = Mat::from_fn(n, n, |i, j| e[(i, j)]);
        let gamma0 = Mat::from_fn(n, m, |i, j| e[(i, n + j)]);
        let gamma1 = match hold {
            Hold::First => Mat::from_fn(n, m, |i, j| e[(i, n + m + j)] / dt),
            Hold::Zero => Mat::zeros(n, m),
        };
        Discretization {
            phi,
            gamma0,
            gamma1,
            dt,
        }
    }

    /// Discretise a model's state space (inputs: road displacements then road velocities).
    pub fn from_state_space(ss: &StateSpace, dt: f64, hold: Hold) -> Self {
        Discretization::new(&ss.a, &ss.b, dt, hold)
    }

    /// One step: `out = Φ·x + Γ₀·u0 + Γ₁·(u1 − u0)`.
    pub fn step(&self, x: &[f64], u0: &[f64], u1: &[f64], out: &mut [f64]) {
        let (n, m) = (self.phi.nrows(), self.gamma0.ncols());
        for (i, o) in out.iter_mut().enumerate().take(n) {
            let mut s = 0.0;
            for (j, xj) in x.iter().enumerate() {
                s += self.phi[(i, j)] * xj;
            }
            for j in 0..m {
                s += self.gamma0[(i, j)] * u0[j] + self.gamma1[(i, j)] * (u1[j] - u0[j]);
            }
            *o = s;
        }
    }
}

/// One classical Runge–Kutta 4 step of `ẋ = f(t, x)` (fourth order, fixed step). `k` is scratch
/// space of five vectors the length of `x`; no allocation.
pub fn rk4_step(
    f: &mut impl FnMut(f64, &[f64], &mut [f64]),
    t: f64,
    x: &mut [f64],
    dt: f64,
    k: &mut [Vec<f64>; 5],
) {
    let n = x.len();
    let [k1, k2, k3, k4, tmp] = k;
    f(t, x, k1);
    for i in 0..n {
        tmp[i] = x[i] + 0.5 * dt * k1[i];
    }
    f(t + 0.5 * dt, tmp, k2);
    for i in 0..n {
        tmp[i] = x[i] + 0.5 * dt * k2[i];
    }
    f(t + 0.5 * dt, tmp, k3);
    for i in 0..n {
        tmp[i] = x[i] + dt * k3[i];
    }
    f(t + dt, tmp, k4);
    for i in 0..n {
        x[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Damped free vibration x'' + 2ζω x' + ω² x = 0 from x = 1, v = 0.
    fn exact(t: f64, w: f64, z: f64) -> f64 {
        let wd = w * (1.0 - z * z).sqrt();
        (-z * w * t).exp() * ((wd * t).cos() + z * w / wd * (wd * t).sin())
    }

    #[test]
    fn exact_discretisation_matches_the_closed_form() {
        let (w, z) = (2.0 * std::f64::consts::PI * 1.5, 0.1);
        let a = Mat::<f64>::from_fn(2, 2, |i, j| match (i, j) {
            (0, 1) => 1.0,
            (1, 0) => -w * w,
            (1, 1) => -2.0 * z * w,
            _ => 0.0,
        });
        let b = Mat::<f64>::zeros(2, 1);
        let d = Discretization::new(&a, &b, 0.01, Hold::First);
        let mut x = vec![1.0, 0.0];
        let mut y = vec![0.0; 2];
        for k in 1..=1000 {
            d.step(&x, &[0.0], &[0.0], &mut y);
            std::mem::swap(&mut x, &mut y);
            assert!((x[0] - exact(k as f64 * 0.01, w, z)).abs() < 1e-12);
        }
    }

    #[test]
    fn first_order_hold_is_exact_for_a_ramp_input() {
        // x' = −x + u with u = t: x(t) = t − 1 + e^{−t} from x(0) = 0.
        let a = Mat::<f64>::from_fn(1, 1, |_, _| -1.0);
        let b = Mat::<f64>::from_fn(1, 1, |_, _| 1.0);
        let dt = 0.5;
        let d = Discretization::new(&a, &b, dt, Hold::First);
        let (mut x, mut y) = (vec![0.0], vec![0.0]);
        for k in 0..10 {
            let (t0, t1) = (k as f64 * dt, (k + 1) as f64 * dt);
            d.step(&x, &[t0], &[t1], &mut y);
            std::mem::swap(&mut x, &mut y);
            assert!((x[0] - (t1 - 1.0 + (-t1).exp())).abs() < 1e-13);
        }
    }

    #[test]
    fn rk4_converges_at_fourth_order() {
        let (w, z) = (2.0 * std::f64::consts::PI, 0.05);
        let err = |dt: f64| {
            let mut f = |_t: f64, x: &[f64], dx: &mut [f64]| {
                dx[0] = x[1];
                dx[1] = -w * w * x[0] - 2.0 * z * w * x[1];
            };
            let n = (2.0 / dt).round() as usize;
            let mut x = vec![1.0, 0.0];
            let mut k: [Vec<f64>; 5] = std::array::from_fn(|_| vec![0.0; 2]);
            for i in 0..n {
                rk4_step(&mut f, i as f64 * dt, &mut x, dt, &mut k);
            }
            (x[0] - exact(2.0, w, z)).abs()
        };
        let (e1, e2) = (err(0.01), err(0.005));
        let slope = (e1 / e2).log2();
        assert!((slope - 4.0).abs() < 0.3, "slope {slope}");
    }
}
