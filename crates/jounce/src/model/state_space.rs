//! First-order form of an assembled model.
//!
//! State `x = [q; q̇]` (2n), input `u = [w; ẇ]` (road displacements, then road velocities, 2·contacts):
//!
//! ```text
//! ẋ = A x + B u,   A = [[0, I], [−M⁻¹K, −M⁻¹C]],   B = [[0, 0], [M⁻¹Kᵤ, M⁻¹Cᵤ]]
//! y = Cᵧ x + Dᵧ u  for any channel (accelerations use q̈ from the equations of motion)
//! ```
//!
//! A model with Maxwell elements (a spring k in series with a damper c, [`super::Series`]) has
//! one more state per element, its spring's compression `s` (the massless series node's
//! motion), after the velocities: `x = [q; q̇; s]` (2n + m). With `g`, `h` the element's
//! deflection gradients (`δ = g·q + h·w`):
//!
//! ```text
//! M q̈ = … − g·k·s,      ṡ = g·q̇ + h·ẇ − (k/c)·s
//! ```

use faer::linalg::solvers::Solve;
use faer::{Mat, Side};

use super::{Channel, Model};
use crate::linalg::eigen::EigenError;

/// `ẋ = A x + B u` with state and input names.
#[derive(Debug, Clone)]
pub struct StateSpace {
    /// State matrix ((2n + m)×(2n + m), m the Maxwell elements).
    pub a: Mat<f64>,
    /// Input matrix ((2n + m)×2·contacts): columns for road displacements then road velocities.
    pub b: Mat<f64>,
    /// `body.dof`, then `body.dof.vel`, then `ELEMENT.spring_compression` per Maxwell element.
    pub state_names: Vec<String>,
    /// `road.NAME` then `road.NAME.vel`.
    pub input_names: Vec<String>,
    minv_k: Mat<f64>,
    minv_c: Mat<f64>,
    minv_ku: Mat<f64>,
    minv_cu: Mat<f64>,
    /// Per Maxwell element, `M⁻¹·g·k` (its spring force's effect on q̈), n×m.
    minv_gk: Mat<f64>,
}

impl StateSpace {
    /// Build from an assembled model (refused for tabulated dynamic-stiffness elements:
    /// [`EigenError::FrequencyDependent`]).
    pub fn from_model(model: &Model) -> Result<StateSpace, EigenError> {
        StateSpace::with_matrices(model, &model.stiffness, &model.damping)
    }

    /// The model's state space with another K and C (e.g. a linearisation with the stops
    /// engaged); M, the road inputs and the names are the model's.
    pub(crate) fn with_matrices(
        model: &Model,
        stiffness: &Mat<f64>,
        damping: &Mat<f64>,
    ) -> Result<StateSpace, EigenError> {
        // A tabulated dynamic stiffness has no state-space form (its rate depends on ω).
        if let Some(names) = model.frequency_dependent() {
            return Err(EigenError::FrequencyDependent(names));
        }
        let n = model.n_dofs();
        let nc = model.contacts.len();
        let llt = model
            .mass
            .llt(Side::Lower)
            .map_err(|_| EigenError::MassNotPositiveDefinite)?;
        // M⁻¹K and M⁻¹C: n × n right-hand sides, O(n³) each; a large model's on all threads
        // (the same two triangular solves as `llt.solve`), a small model's as before.
        let par = crate::par::faer_par(n);
        let solve_big = |b: &Mat<f64>| {
            if matches!(par, faer::Par::Seq) {
                return llt.solve(b);
            }
            use faer::linalg::triangular_solve as tri;
            let mut x = b.clone();
            tri::solve_lower_triangular_in_place(llt.L(), x.as_mut(), par);
            tri::solve_upper_triangular_in_place(llt.L().transpose(), x.as_mut(), par);
            x
        };
        let minv_k = solve_big(stiffness);
        let minv_c = solve_big(damping);
        let minv_ku = llt.solve(model.road_stiffness());
        let minv_cu = llt.solve(model.road_damping());
        let series: Vec<(usize, super::Series)> =
            model.series_elements().map(|(i, s)| (i, *s)).collect();
        let m = series.len();
        let gk = Mat::<f64>::from_fn(n, m, |i, e| {
            let (el, s) = &series[e];
            model.elements[*el].dof_gradient[i] * s.stiffness
        });
        let minv_gk = llt.solve(&gk);
        let mut a = Mat::<f64>::zeros(2 * n + m, 2 * n + m);
        let mut b = Mat::<f64>::zeros(2 * n + m, 2 * nc);
        for (e, (el, s)) in series.iter().enumerate() {
            let el = &model.elements[*el];
            let r = 2 * n + e;
            for i in 0..n {
                a[(n + i, r)] = -minv_gk[(i, e)];
                a[(r, n + i)] = el.dof_gradient[i];
            }
            a[(r, r)] = -s.stiffness / s.damping;
            for j in 0..nc {
                b[(r, nc + j)] = el.road_gradient[j];
            }
        }
        for i in 0..n {
            a[(i, n + i)] = 1.0;
            for j in 0..n {
                a[(n + i, j)] = -minv_k[(i, j)];
                a[(n + i, n + j)] = -minv_c[(i, j)];
            }
            for j in 0..nc {
                b[(n + i, j)] = minv_ku[(i, j)];
                b[(n + i, nc + j)] = minv_cu[(i, j)];
            }
        }
        let mut state_names = model.dof_names();
        state_names.extend(model.dofs.iter().map(|d| format!("{}.vel", d.name)));
        state_names.extend(
            series
                .iter()
                .map(|(el, _)| format!("{}.spring_compression", model.elements[*el].name)),
        );
        let mut input_names: Vec<String> = model
            .contacts
            .iter()
            .map(|c| format!("road.{}", c.name))
            .collect();
        input_names.extend(
            model
                .contacts
                .iter()
                .map(|c| format!("road.{}.vel", c.name)),
        );
        Ok(StateSpace {
            a,
            b,
            state_names,
            input_names,
            minv_k,
            minv_c,
            minv_ku,
            minv_cu,
            minv_gk,
        })
    }

    /// Output row `(Cᵧ, Dᵧ)` of a channel: `y = Cᵧ·x + Dᵧ·u` (`Cᵧ` has 2n + m entries).
    pub fn output_row(&self, channel: &Channel) -> (Vec<f64>, Vec<f64>) {
        let f = &channel.form;
        let n = f.q.len();
        let nc = f.w.len();
        let m = self.minv_gk.ncols();
        let mut c = vec![0.0; 2 * n + m];
        let mut d = vec![0.0; 2 * nc];
        f.q.write_dense(&mut c[..n]);
        f.qd.write_dense(&mut c[n..2 * n]);
        f.w.write_dense(&mut d[..nc]);
        f.wd.write_dense(&mut d[nc..]);
        for (e, a) in f.s.nonzeros() {
            c[2 * n + e] += a;
        }
        // q̈ = −M⁻¹K q − M⁻¹C q̇ + M⁻¹Kᵤ w + M⁻¹Cᵤ ẇ
        for (i, a) in f.qdd.nonzeros() {
            for j in 0..n {
                c[j] -= a * self.minv_k[(i, j)];
                c[n + j] -= a * self.minv_c[(i, j)];
            }
            for e in 0..m {
                c[2 * n + e] -= a * self.minv_gk[(i, e)];
            }
            for j in 0..nc {
                d[j] += a * self.minv_ku[(i, j)];
                d[nc + j] += a * self.minv_cu[(i, j)];
            }
        }
        (c, d)
    }
}
