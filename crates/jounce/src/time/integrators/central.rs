//! Explicit central difference (leapfrog) for second-order systems.

// Numerical kernels over small dense vectors read best with explicit indices.
#![allow(clippy::needless_range_loop)]

use super::super::system::System;
use super::events::SwitchWatch;
use super::{finite, Event, Integrator, SimError, Stats};

/// Explicit central difference (leapfrog): `v½ ← v½ + h·a(q, v)`, `q ← q + h·v½`, with the
/// velocity in the damping forces estimated as `v½ + h/2·a_prev` (second order overall).
pub struct CentralDifference {
    h: f64,
    t0: f64,
    k: u64,
    n: usize,
    q: Vec<f64>,
    vh: Vec<f64>,
    a_prev: Vec<f64>,
    a: Vec<f64>,
    v: Vec<f64>,
    xbuf: Vec<f64>,
    watch: Option<SwitchWatch>,
    stats: Stats,
}

impl CentralDifference {
    /// Step `h` for `n` DOFs.
    pub fn new(h: f64, n: usize) -> Self {
        CentralDifference {
            h,
            t0: 0.0,
            k: 0,
            n,
            q: vec![0.0; n],
            vh: vec![0.0; n],
            a_prev: vec![0.0; n],
            a: vec![0.0; n],
            v: vec![0.0; n],
            xbuf: vec![0.0; 2 * n],
            watch: None,
            stats: Stats::default(),
        }
    }

    fn state(&mut self, sys: &mut System, t: f64) {
        // Velocity at the current time: v½ + h/2·a(q, v) with a from the current estimate.
        let n = self.n;
        for i in 0..n {
            self.v[i] = self.vh[i] + 0.5 * self.h * self.a_prev[i];
        }
        sys.accel(t, &self.q, &self.v, &mut self.a);
        for i in 0..n {
            self.xbuf[i] = self.q[i];
            self.xbuf[n + i] = self.vh[i] + 0.5 * self.h * self.a[i];
        }
    }
}

impl Integrator for CentralDifference {
    fn name(&self) -> &'static str {
        "central"
    }

    fn start(&mut self, sys: &mut System, t0: f64, x0: &[f64]) {
        let n = self.n;
        self.q.copy_from_slice(&x0[..n]);
        self.v.copy_from_slice(&x0[n..]);
        sys.accel(t0, &self.q, &self.v, &mut self.a);
        for i in 0..n {
            self.vh[i] = self.v[i] - 0.5 * self.h * self.a[i];
            self.a_prev[i] = self.a[i];
        }
        self.t0 = t0;
        self.k = 0;
        self.watch = Some(SwitchWatch::new(sys, t0, x0));
    }

    fn advance_to(
        &mut self,
        sys: &mut System,
        t_out: f64,
        x: &mut [f64],
        events: &mut Vec<Event>,
    ) -> Result<(), SimError> {
        let (n, h) = (self.n, self.h);
        let k_out = ((t_out - self.t0) / h).round() as u64;
        if ((t_out - self.t0) / h - k_out as f64).abs() > 1e-6 {
            return Err(SimError::Invalid(format!(
                "central difference needs output times on its step grid (t = {t_out} s, dt = {h} s); make the output interval a multiple of the step"
            )));
        }
        while self.k < k_out {
            let t = self.t0 + self.k as f64 * h;
            for i in 0..n {
                self.v[i] = self.vh[i] + 0.5 * h * self.a_prev[i];
            }
            sys.accel(t, &self.q, &self.v, &mut self.a);
            for i in 0..n {
                self.vh[i] += h * self.a[i];
                self.q[i] += h * self.vh[i];
                self.a_prev[i] = self.a[i];
            }
            self.k += 1;
            self.stats.steps += 1;
            if let Some(w) = self.watch.as_mut().filter(|w| !w.old.is_empty()) {
                for i in 0..n {
                    self.xbuf[i] = self.q[i];
                    self.xbuf[n + i] = self.vh[i];
                }
                w.check(sys, t, self.t0 + self.k as f64 * h, &self.xbuf, events);
            }
        }
        let t = self.t0 + self.k as f64 * h;
        self.state(sys, t);
        if !finite(&self.xbuf) {
            return Err(SimError::Diverged(t));
        }
        x.copy_from_slice(&self.xbuf);
        Ok(())
    }

    fn stats(&self) -> Stats {
        self.stats
    }
}
