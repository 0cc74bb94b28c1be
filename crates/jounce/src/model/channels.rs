//! Output channels: named linear combinations of DOF displacements, velocities, accelerations and
//! road inputs.
//!
//! Naming (the same everywhere: CLI, TOML, CSV columns):
//! - `<body>.<dof>` displacement (m or rad), `<body>.<dof>.vel`, `<body>.<dof>.acc`;
//! - `<body>.<point>.<x|y|z>` motion of a named point (with `.vel`, `.acc`);
//! - `<element>.deflection` (compression, m), `<element>.rate` (m/s), `<element>.force` (N,
//!   dynamic part, positive in compression); rad, rad/s and N·m for an element whose deflection
//!   is an angle (anti-roll bar, torsional); an inerter's force is `b·δ̈`; a Maxwell element's
//!   is its spring's `k·s`, `s` its internal state (the form's `s` row); a tabulated dynamic
//!   stiffness's is `K*(ω)·δ` (the `t` row, frequency domain only).

use serde::Serialize;

use super::{Body, Element};

/// What a channel measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Quantity {
    /// Displacement or rotation.
    Displacement,
    /// Velocity or angular velocity.
    Velocity,
    /// Acceleration or angular acceleration.
    Acceleration,
    /// Element compression.
    Deflection,
    /// Element compression rate.
    Rate,
    /// Element force.
    Force,
}

/// The coefficients of one row of a [`LinearForm`] on `len` variables (DOFs or contacts),
/// stored sparse: the non-zero entries only, in increasing index. A channel touches the few DOFs
/// of one body or element, so the 12,000 channels of a 2,000-DOF chain hold about 30,000
/// coefficients instead of 5 × 24 million (≈ 1 GB) dense. Reads as the dense vector: indexing
/// (`c[i]`, zero where nothing is stored), [`iter`](Self::iter), [`to_dense`](Self::to_dense);
/// [`nonzeros`](Self::nonzeros) for the work that should follow the sparsity.
#[derive(Debug, Clone, Default)]
pub struct Coeffs {
    len: usize,
    index: Vec<usize>,
    value: Vec<f64>,
}

static ZERO: f64 = 0.0;

impl Coeffs {
    /// All zeros on `len` variables.
    pub fn zeros(len: usize) -> Self {
        Coeffs {
            len,
            index: Vec::new(),
            value: Vec::new(),
        }
    }

    /// From a dense vector (its zeros are not stored).
    pub fn from_dense(v: &[f64]) -> Self {
        Self::from_entries(v.len(), v.iter().copied().enumerate())
    }

    /// From `(index, value)` entries in increasing index (zeros dropped), on `len` variables.
    ///
    /// # Panics
    /// If an index is out of range or the indices do not increase (a bug in the caller).
    pub fn from_entries(len: usize, entries: impl IntoIterator<Item = (usize, f64)>) -> Self {
        let mut c = Coeffs::zeros(len);
        for (i, v) in entries {
            assert!(i < len, "coefficient index {i} out of range {len}");
            assert!(
                c.index.last().is_none_or(|&j| j < i),
                "coefficient indices must increase"
            );
            if v != 0.0 {
                c.index.push(i);
                c.value.push(v);
            }
        }
        c
    }

    /// Number of variables (the dense length).
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether there are no variables.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Number of stored (non-zero) coefficients.
    pub fn nnz(&self) -> usize {
        self.index.len()
    }

    /// The coefficient on variable `i` (zero if none is stored).
    pub fn get(&self, i: usize) -> f64 {
        self[i]
    }

    /// The stored `(index, value)` entries, in increasing index.
    pub fn nonzeros(&self) -> impl Iterator<Item = (usize, f64)> + '_ {
        self.index.iter().copied().zip(self.value.iter().copied())
    }

    /// Every coefficient in order, zeros included (as the dense vector's `iter`).
    pub fn iter(&self) -> DenseIter<'_> {
        DenseIter {
            c: self,
            next: 0,
            k: 0,
        }
    }

    /// The dense vector.
    pub fn to_dense(&self) -> Vec<f64> {
        let mut v = vec![0.0; self.len];
        self.write_dense(&mut v);
        v
    }

    /// Write the coefficients over `out` (length [`len`](Self::len)): zeros where none is stored.
    pub fn write_dense(&self, out: &mut [f64]) {
        out.fill(0.0);
        for (i, v) in self.nonzeros() {
            out[i] = v;
        }
    }

    /// `Σ cᵢ·xᵢ` over the stored entries.
    pub fn dot(&self, x: &[f64]) -> f64 {
        self.nonzeros().map(|(i, v)| v * x[i]).sum()
    }

    /// Whether every coefficient is zero.
    pub fn is_zero(&self) -> bool {
        self.index.is_empty()
    }

    /// Apply `f` to every stored coefficient (zeros stay zero: `f(0) = 0` is assumed).
    pub fn map_values(&mut self, f: impl Fn(f64) -> f64) {
        self.value.iter_mut().for_each(|v| *v = f(*v));
    }
}

impl std::ops::Index<usize> for Coeffs {
    type Output = f64;
    fn index(&self, i: usize) -> &f64 {
        assert!(
            i < self.len,
            "coefficient index {i} out of range {}",
            self.len
        );
        match self.index.binary_search(&i) {
            Ok(k) => &self.value[k],
            Err(_) => &ZERO,
        }
    }
}

/// Dense iteration over [`Coeffs`] (zeros included), by reference like a slice's.
pub struct DenseIter<'a> {
    c: &'a Coeffs,
    next: usize,
    k: usize,
}

impl<'a> Iterator for DenseIter<'a> {
    type Item = &'a f64;
    fn next(&mut self) -> Option<&'a f64> {
        if self.next >= self.c.len {
            return None;
        }
        let i = self.next;
        self.next += 1;
        if self.c.index.get(self.k) == Some(&i) {
            self.k += 1;
            Some(&self.c.value[self.k - 1])
        } else {
            Some(&ZERO)
        }
    }
    fn size_hint(&self) -> (usize, Option<usize>) {
        let r = self.c.len - self.next;
        (r, Some(r))
    }
}

impl ExactSizeIterator for DenseIter<'_> {}

impl<'a> IntoIterator for &'a Coeffs {
    type Item = &'a f64;
    type IntoIter = DenseIter<'a>;
    fn into_iter(self) -> DenseIter<'a> {
        self.iter()
    }
}

impl From<Vec<f64>> for Coeffs {
    fn from(v: Vec<f64>) -> Self {
        Coeffs::from_dense(&v)
    }
}

impl From<&[f64]> for Coeffs {
    fn from(v: &[f64]) -> Self {
        Coeffs::from_dense(v)
    }
}

impl PartialEq for Coeffs {
    fn eq(&self, other: &Self) -> bool {
        self.len == other.len && self.index == other.index && self.value == other.value
    }
}

impl PartialEq<Vec<f64>> for Coeffs {
    fn eq(&self, other: &Vec<f64>) -> bool {
        self.len == other.len() && self.iter().zip(other).all(|(a, b)| a == b)
    }
}

impl Serialize for Coeffs {
    /// As the dense list (what the exports have always written).
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(self.iter())
    }
}

/// `y = q·Q + qd·Q̇ + qdd·Q̈ + w·W + wd·Ẇ + s·S`: coefficients on DOFs (q, qd, qdd), road
/// contacts (w, wd) and the internal states `S` of the Maxwell elements (s), each stored sparse
/// ([`Coeffs`]).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LinearForm {
    /// On DOF displacements.
    pub q: Coeffs,
    /// On DOF velocities.
    pub qd: Coeffs,
    /// On DOF accelerations.
    pub qdd: Coeffs,
    /// On road displacements.
    pub w: Coeffs,
    /// On road velocities.
    pub wd: Coeffs,
    /// On the Maxwell elements' internal states (their springs' compressions, in
    /// [`Model::series_elements`](super::Model::series_elements) order): a Maxwell element's
    /// force `k·s`. Empty (length 0) on every other channel and in models without them.
    pub s: Coeffs,
    /// On the tabulated dynamic-stiffness elements' forces `K*(ω)·δ` (in the order of the
    /// model's elements that have a table): a frequency-domain quantity only, read by the direct
    /// frequency response (the other paths refuse such models). Empty elsewhere.
    pub t: Coeffs,
}

impl LinearForm {
    /// All zeros for `n` DOFs and `nc` contacts.
    pub fn zeros(n: usize, nc: usize) -> Self {
        LinearForm {
            q: Coeffs::zeros(n),
            qd: Coeffs::zeros(n),
            qdd: Coeffs::zeros(n),
            w: Coeffs::zeros(nc),
            wd: Coeffs::zeros(nc),
            s: Coeffs::zeros(0),
            t: Coeffs::zeros(0),
        }
    }

    /// Whether the form reads an internal state (a Maxwell element's force).
    pub fn has_internal(&self) -> bool {
        !self.s.is_zero()
    }

    /// Whether the form reads a tabulated dynamic stiffness's force `K*(ω)·δ`.
    pub fn reads_table(&self) -> bool {
        !self.t.is_zero()
    }

    /// Number of stored coefficients over the five rows (the memory the form takes).
    pub fn nnz(&self) -> usize {
        self.q.nnz()
            + self.qd.nnz()
            + self.qdd.nnz()
            + self.w.nnz()
            + self.wd.nnz()
            + self.s.nnz()
            + self.t.nnz()
    }
}

/// A named output.
#[derive(Debug, Clone, Serialize)]
pub struct Channel {
    /// Name, e.g. `body.z.acc`.
    pub name: String,
    /// SI unit of the value.
    pub unit: &'static str,
    /// What it measures.
    pub quantity: Quantity,
    /// How it is computed from the model state.
    #[serde(skip)]
    pub form: LinearForm,
}

fn motion_units(rotation: bool) -> [&'static str; 3] {
    if rotation {
        ["rad", "rad/s", "rad/s²"]
    } else {
        ["m", "m/s", "m/s²"]
    }
}

/// Push displacement, velocity and acceleration channels for a DOF-gradient `g`.
fn push_motion(out: &mut Vec<Channel>, base: &str, g: Coeffs, nc: usize, rotation: bool) {
    let units = motion_units(rotation);
    let n = g.len();
    let mut d = LinearForm::zeros(n, nc);
    d.q = g.clone();
    let mut v = LinearForm::zeros(n, nc);
    v.qd = g.clone();
    let mut a = LinearForm::zeros(n, nc);
    a.qdd = g;
    out.push(Channel {
        name: base.to_string(),
        unit: units[0],
        quantity: Quantity::Displacement,
        form: d,
    });
    out.push(Channel {
        name: format!("{base}.vel"),
        unit: units[1],
        quantity: Quantity::Velocity,
        form: v,
    });
    out.push(Channel {
        name: format!("{base}.acc"),
        unit: units[2],
        quantity: Quantity::Acceleration,
        form: a,
    });
}

/// `Σᵢ (jᵢ, tᵢ)` summed into sorted sparse coefficients on `n` DOFs (a joint can map two DOFs of
/// a body onto the same master DOF).
fn collect_sparse(n: usize, mut entries: Vec<(usize, f64)>) -> Coeffs {
    entries.sort_by_key(|e| e.0);
    let mut merged: Vec<(usize, f64)> = Vec::with_capacity(entries.len());
    for (j, t) in entries {
        match merged.last_mut() {
            Some(last) if last.0 == j => last.1 += t,
            _ => merged.push((j, t)),
        }
    }
    Coeffs::from_entries(n, merged)
}

/// Gradient of the displacement of a point on a body along a unit direction, w.r.t. all DOFs.
///
/// Small rotations: `u = t + θ × r`, so `e·u = e·t + θ·(r × e)`.
pub fn point_gradient(body: &Body, position: [f64; 3], dir: [f64; 3], n: usize) -> Vec<f64> {
    point_gradient_sparse(body, position, dir, n).to_dense()
}

/// Gradient of a body's rotation about a unit direction, w.r.t. all DOFs: `e·θ`.
pub fn rotation_gradient(body: &Body, dir: [f64; 3], n: usize) -> Vec<f64> {
    body_gradient(body, [0.0, 0.0, 0.0, dir[0], dir[1], dir[2]], n)
}

/// `Σ per_dof[d]·q_d` over the body's DOFs, each through its `dof_map` (joints).
fn body_gradient(body: &Body, per_dof: [f64; 6], n: usize) -> Vec<f64> {
    body_gradient_sparse(body, per_dof, n).to_dense()
}

/// [`body_gradient`] as sparse coefficients (the few DOFs the body's motion maps to).
fn body_gradient_sparse(body: &Body, per_dof: [f64; 6], n: usize) -> Coeffs {
    let mut entries = Vec::new();
    for (k, dof) in body.dofs.iter().enumerate() {
        let c = per_dof[dof.index()];
        if c == 0.0 {
            continue;
        }
        for &(j, t) in &body.dof_map[k] {
            entries.push((j, c * t));
        }
    }
    collect_sparse(n, entries)
}

/// [`point_gradient`] as sparse coefficients.
fn point_gradient_sparse(body: &Body, position: [f64; 3], dir: [f64; 3], n: usize) -> Coeffs {
    let r = [
        position[0] - body.cg[0],
        position[1] - body.cg[1],
        position[2] - body.cg[2],
    ];
    let rxe = [
        r[1] * dir[2] - r[2] * dir[1],
        r[2] * dir[0] - r[0] * dir[2],
        r[0] * dir[1] - r[1] * dir[0],
    ];
    body_gradient_sparse(body, [dir[0], dir[1], dir[2], rxe[0], rxe[1], rxe[2]], n)
}

/// Every channel of a model, in a stable order: DOFs, points, elements. Each form holds only the
/// coefficients its body or element touches (O(1) per channel, O(N) for the model).
pub fn build_channels(bodies: &[Body], elements: &[Element], n: usize, nc: usize) -> Vec<Channel> {
    let mut out = Vec::new();
    for body in bodies {
        for (k, dof) in body.dofs.iter().enumerate() {
            let g = collect_sparse(n, body.dof_map[k].clone());
            push_motion(
                &mut out,
                &format!("{}.{}", body.name, dof),
                g,
                nc,
                dof.is_rotation(),
            );
        }
    }
    const DIRS: [(&str, [f64; 3]); 3] = [
        ("x", [1.0, 0.0, 0.0]),
        ("y", [0.0, 1.0, 0.0]),
        ("z", [0.0, 0.0, 1.0]),
    ];
    for body in bodies {
        for (pname, pos) in &body.points {
            for (dname, dir) in DIRS {
                let g = point_gradient_sparse(body, *pos, dir, n);
                if !g.is_zero() {
                    push_motion(
                        &mut out,
                        &format!("{}.{}.{}", body.name, pname, dname),
                        g,
                        nc,
                        false,
                    );
                }
            }
        }
    }
    let n_series = elements.iter().filter(|e| e.series.is_some()).count();
    let mut series_rank = 0;
    let n_table = elements.iter().filter(|e| e.dynamic.is_some()).count();
    let mut table_rank = 0;
    for e in elements {
        let g = Coeffs::from_dense(&e.dof_gradient);
        let h = Coeffs::from_dense(&e.road_gradient);
        let scaled = |c: &Coeffs, s: f64| {
            Coeffs::from_entries(c.len(), c.nonzeros().map(|(i, v)| (i, s * v)))
        };
        let d = LinearForm {
            q: g.clone(),
            w: h.clone(),
            ..LinearForm::zeros(n, nc)
        };
        let r = LinearForm {
            qd: g.clone(),
            wd: h.clone(),
            ..LinearForm::zeros(n, nc)
        };
        let f = match &e.series {
            // A Maxwell element's force is its spring's, k·s (s its internal state).
            Some(sr) => {
                series_rank += 1;
                LinearForm {
                    s: Coeffs::from_entries(n_series, [(series_rank - 1, sr.stiffness)]),
                    ..LinearForm::zeros(n, nc)
                }
            }
            None => LinearForm {
                q: scaled(&g, e.stiffness),
                qd: scaled(&g, e.damping),
                qdd: scaled(&g, e.inertance),
                w: scaled(&h, e.stiffness),
                wd: scaled(&h, e.damping),
                s: Coeffs::zeros(0),
                t: Coeffs::zeros(0),
            },
        };
        let (du, ru, fu) = if e.angular {
            ("rad", "rad/s", "N·m")
        } else {
            ("m", "m/s", "N")
        };
        out.push(Channel {
            name: format!("{}.deflection", e.name),
            unit: du,
            quantity: Quantity::Deflection,
            form: d,
        });
        out.push(Channel {
            name: format!("{}.rate", e.name),
            unit: ru,
            quantity: Quantity::Rate,
            form: r,
        });
        let f = if e.dynamic.is_some() {
            // A tabulated dynamic stiffness's force K*(ω)·δ: the `t` row.
            table_rank += 1;
            LinearForm {
                t: Coeffs::from_entries(n_table, [(table_rank - 1, 1.0)]),
                ..LinearForm::zeros(n, nc)
            }
        } else {
            f
        };
        out.push(Channel {
            name: format!("{}.force", e.name),
            unit: fu,
            quantity: Quantity::Force,
            form: f,
        });
    }
    out
}

#[cfg(test)]
mod tests {
    use super::Coeffs;

    /// The sparse storage reads as the dense vector it came from.
    #[test]
    fn coeffs_read_as_their_dense_vector() {
        let dense = vec![0.0, 1.5, 0.0, 0.0, -2.0, 0.0];
        let c = Coeffs::from_dense(&dense);
        assert_eq!(c.nnz(), 2);
        assert_eq!(c.len(), 6);
        assert_eq!(c.to_dense(), dense);
        assert_eq!(c.iter().copied().collect::<Vec<_>>(), dense);
        assert!((0..6).all(|i| c[i] == dense[i]));
        assert_eq!(c.dot(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0]), 3.0 - 10.0);
        assert_eq!(c, dense);
        assert_eq!(
            serde_json::to_string(&c).unwrap(),
            "[0.0,1.5,0.0,0.0,-2.0,0.0]"
        );
    }

    /// The channel forms of a chain take O(N) memory (400 DOFs here, to keep the unoptimised
    /// test build quick; the bound is per body and element): 3 body channels × 1 coefficient
    /// per body, and an element's deflection, rate and force hold at most its two DOFs (and the
    /// tire's contact) per row: at most 2 + 2 + 6 = 10 per spring (12 with a road term). The
    /// dense forms held 5 × 2,000 per channel (≈ 1.2·10⁸ for the model).
    #[test]
    fn channel_forms_of_a_large_chain_are_linear_in_n() {
        let n = 400;
        let m = crate::model::builder::test_chain(n, 300.0);
        let stored: usize = m.channels.iter().map(|c| c.form.nnz()).sum();
        let bodies = 3 * n; // z, z.vel, z.acc: one coefficient each
        let elements = 10 * (n - 1) + 12; // the springs, the tire (one DOF + its contact)
        assert_eq!(m.channels.len(), 3 * n + 3 * n);
        assert!(stored <= bodies + elements, "{stored} stored");
        // And they are the right coefficients: s10's force is k·(z9 − z10)·… on its two DOFs.
        let f = &m.channel("s10.force").unwrap().form;
        let e = &m.elements[m.element_index("s10").unwrap()];
        assert_eq!(f.q.nnz(), 2);
        assert_eq!(f.q[9], e.stiffness * e.dof_gradient[9]);
        assert_eq!(f.qd[10], e.damping * e.dof_gradient[10]);
        assert_eq!(e.dof_gradient[9].abs(), 1.0);
    }
}
