//! Classical fixed-step Runge–Kutta 4.

// Numerical kernels over small dense vectors read best with explicit indices.
#![allow(clippy::needless_range_loop)]

use super::super::system::System;
use super::events::SwitchWatch;
use super::{finite, Event, Integrator, SimError, Stats};

/// Classical fixed-step Runge–Kutta 4.
pub struct Rk4 {
    h: f64,
    t: f64,
    t0: f64,
    k: u64,
    x: Vec<f64>,
    ks: [Vec<f64>; 5],
    watch: Option<SwitchWatch>,
    stats: Stats,
}

impl Rk4 {
    /// Step `h` for a state of length `len`.
    pub fn new(h: f64, len: usize) -> Rk4 {
        Rk4 {
            h,
            t: 0.0,
            t0: 0.0,
            k: 0,
            x: vec![0.0; len],
            ks: std::array::from_fn(|_| vec![0.0; len]),
            watch: None,
            stats: Stats::default(),
        }
    }
}

impl Integrator for Rk4 {
    fn name(&self) -> &'static str {
        "rk4"
    }

    fn start(&mut self, sys: &mut System, t0: f64, x0: &[f64]) {
        self.x.copy_from_slice(x0);
        self.t = t0;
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
        while self.t < t_out - 1e-9 * self.h {
            let t1 = (self.t0 + (self.k + 1) as f64 * self.h).min(t_out);
            let h = t1 - self.t;
            let t = self.t;
            super::super::rk4_step(
                &mut |t, x, dx| sys.rhs(t, x, dx),
                t,
                &mut self.x,
                h,
                &mut self.ks,
            );
            if t1 == self.t0 + (self.k + 1) as f64 * self.h {
                self.k += 1;
            }
            self.t = t1;
            self.stats.steps += 1;
            if let Some(w) = &mut self.watch {
                w.check(sys, t, t1, &self.x, events);
            }
        }
        if !finite(&self.x) {
            return Err(SimError::Diverged(self.t));
        }
        x.copy_from_slice(&self.x);
        Ok(())
    }

    fn stats(&self) -> Stats {
        self.stats
    }
}
