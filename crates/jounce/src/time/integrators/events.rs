//! Events: the located changes of branch of the nonlinear laws (lift-off, stop contact, …), the
//! sign tracking of the switching functions between fixed steps, and root location by the
//! Illinois method (on Dormand–Prince's dense output).

use serde::Serialize;

use super::super::system::System;

/// A located change of branch of a nonlinear law (lift-off, stop contact, …).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Event {
    /// Time, s.
    pub time: f64,
    /// Element index in the model.
    pub element: usize,
    /// What happened ("lift-off", "contact", "bump-stop contact", …).
    pub kind: &'static str,
}

/// Sign tracking of switching functions for fixed-step methods: crossings are located by linear
/// interpolation between steps (to within a fraction of the step).
pub(crate) struct SwitchWatch {
    pub(crate) old: Vec<f64>,
    new: Vec<f64>,
}

impl SwitchWatch {
    pub(crate) fn new(sys: &mut System, t: f64, x: &[f64]) -> Self {
        let m = sys.n_switches();
        let mut old = vec![0.0; m];
        if m > 0 {
            sys.switches(t, x, &mut old);
        }
        SwitchWatch {
            old,
            new: vec![0.0; m],
        }
    }

    pub(crate) fn check(
        &mut self,
        sys: &mut System,
        t0: f64,
        t1: f64,
        x1: &[f64],
        events: &mut Vec<Event>,
    ) {
        if self.old.is_empty() {
            return;
        }
        sys.switches(t1, x1, &mut self.new);
        let start = events.len();
        for k in 0..self.old.len() {
            let (a, b) = (self.old[k], self.new[k]);
            if (a < 0.0) != (b < 0.0) {
                let s = a / (a - b);
                let (element, kind) = sys.switch_meaning(k, b >= 0.0);
                events.push(Event {
                    time: t0 + s.clamp(0.0, 1.0) * (t1 - t0),
                    element,
                    kind,
                });
            }
        }
        events[start..].sort_by(|p, q| p.time.total_cmp(&q.time));
        std::mem::swap(&mut self.old, &mut self.new);
    }
}

/// Root of `f` in `(ta, tb]`, where it goes from `fa` to `fb` (opposite signs): the Illinois
/// variant of regula falsi, to a relative width of 4e-15 (at most 100 iterations).
pub(crate) fn illinois(ta: f64, tb: f64, fa: f64, fb: f64, mut f: impl FnMut(f64) -> f64) -> f64 {
    let (mut ta, mut tb, mut fa, mut fb) = (ta, tb, fa, fb);
    let mut side = 0;
    for _ in 0..100 {
        let mut tr = (ta * fb - tb * fa) / (fb - fa);
        if !(tr > ta && tr < tb) {
            tr = 0.5 * (ta + tb);
        }
        let fr = f(tr);
        if (fr < 0.0) == (fa < 0.0) {
            ta = tr;
            fa = fr;
            if side == -1 {
                fb *= 0.5;
            }
            side = -1;
        } else {
            tb = tr;
            fb = fr;
            if side == 1 {
                fa *= 0.5;
            }
            side = 1;
        }
        if tb - ta <= 4e-15 * tb.abs().max(1.0) {
            break;
        }
    }
    tb
}
