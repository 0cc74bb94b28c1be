//! Modal analysis: undamped natural frequencies and M-orthonormal mode shapes from the generalised
//! symmetric problem `K φ = ω² M φ` (solved in [`crate::linalg::eigen`]), and damped (complex)
//! modes from the eigenvalues of the first-order state matrix. Each damped mode is paired with the
//! undamped mode it resembles most (modal assurance criterion weighted by M), so a table can show
//! both side by side.
//!
//! Corner estimates after Gillespie and the course notes (ride rate, static deflection, wheel hop)
//! are in [`crate::ride::corners`].

use faer::linalg::matmul::matmul;
use faer::linalg::solvers::Solve;
use faer::{c64, Accum, Mat, Par, Side};
use serde::Serialize;

use crate::linalg::eigen::{real_eigen, undamped_with, EigenError, UndampedModes};
use crate::linalg::sparse::Csc;
use crate::model::state_space::StateSpace;
use crate::model::Model;

mod below;
mod inverse;
pub use below::modes_below;

/// Why a modal analysis failed: the eigen solve's error (the state-space form fails the same way).
pub type ModalError = EigenError;

/// How a mode behaves once damping is included.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ModeKind {
    /// A complex-conjugate pair of poles: the mode oscillates.
    Underdamped,
    /// Two real poles: the mode decays without oscillating.
    Overdamped,
    /// Zero natural frequency (only when rigid-body modes are allowed).
    RigidBody,
}

/// One mode of the model.
#[derive(Debug, Clone, Serialize)]
pub struct Mode {
    /// Undamped natural frequency from `K φ = ω² M φ`, Hz.
    pub undamped_hz: f64,
    /// Damped natural frequency `Im λ / 2π` of the paired complex pole, Hz; `None` if overdamped.
    pub damped_hz: Option<f64>,
    /// Damping ratio `−Re λ / |λ|` (overdamped: `−(λ₁+λ₂)/(2√(λ₁λ₂))` ≥ 1); `None` for rigid body.
    pub damping_ratio: Option<f64>,
    /// `|λ|/2π` of the paired pole(s) (`√(λ₁λ₂)/2π` if overdamped), Hz.
    pub pole_hz: Option<f64>,
    /// State-space eigenvalue(s) of this mode as `[re, im]` (rad/s).
    pub poles: Vec<[f64; 2]>,
    /// Behaviour with damping.
    pub kind: ModeKind,
    /// DOF with the largest kinetic-energy fraction.
    pub dominant_dof: String,
    /// Kinetic-energy fraction per DOF of the undamped mode shape (sums to 1).
    pub energy_fractions: Vec<f64>,
    /// Kinetic-energy fraction per DOF of the damped (complex) mode shape (sums to 1).
    pub complex_energy_fractions: Vec<f64>,
    /// Undamped mode shape, scaled so the largest component is 1.
    pub shape: Vec<f64>,
    /// Complex mode shape magnitudes, scaled so the largest is 1.
    pub complex_shape_magnitude: Vec<f64>,
    /// Complex mode shape phases relative to the largest component, degrees.
    pub complex_shape_phase_deg: Vec<f64>,
    /// Modal assurance criterion between the damped and undamped shapes (1 = identical).
    pub mac: Option<f64>,
}

/// All modes of a model, sorted by undamped natural frequency.
#[derive(Debug, Clone, Serialize)]
pub struct ModalResult {
    /// DOF names, the order of every per-DOF vector.
    pub dofs: Vec<String>,
    /// The modes.
    pub modes: Vec<Mode>,
    /// Whether the damping matrix is classical (C = αM + βK-like: `C M⁻¹ K` symmetric). If not, the
    /// damped modes are complex.
    pub proportional_damping: bool,
}

/// A damped root group: a conjugate pair (counted once, Im > 0) or one real root.
struct Root {
    lambda: c64,
    shape: Vec<c64>,
    pair: bool,
}

/// The M-weighted modal assurance criterion of every (undamped mode, damped root) couple, from
/// three matrix products instead of an `O(n²)` sum per couple (which made the pairing `O(n⁴)`):
/// `mac[k][j] = |φₖᵀ M ψⱼ|² / ((ψⱼᴴ M ψⱼ)(φₖᵀ M φₖ))`, M symmetric so that
/// `ψᴴ M ψ = Re ψᵀ M Re ψ + Im ψᵀ M Im ψ`. Returns the MAC matrix (modes × roots) and, per root,
/// `Re ψ̄ᵢ (Mψ)ᵢ` (its kinetic energy per DOF, unnormalised).
struct Projections {
    /// `mac[(k, j)]`, undamped mode k against root j.
    mac: Mat<f64>,
    /// Column j: `Re(ψ̄ᵢ (Mψ)ᵢ)` of root j per DOF.
    energy: Mat<f64>,
}

fn projections(
    mass: &Csc,
    m_phi: &Mat<f64>,
    phi: &Mat<f64>,
    roots: &[Root],
    par: Par,
) -> Projections {
    let n = mass.nrows();
    let r = roots.len();
    let re = Mat::<f64>::from_fn(n, r, |i, j| roots[j].shape[i].re);
    let im = Mat::<f64>::from_fn(n, r, |i, j| roots[j].shape[i].im);
    // M is sparse (diagonal without joints): O(nnz · r), not O(n² · r).
    let m_re = mass.mul_dense(re.as_ref());
    let m_im = mass.mul_dense(im.as_ref());
    // φₖᵀ M ψⱼ = (MΦ)ᵀ Ψ (M symmetric): the two dense n × n × r products, on all threads for a
    // large model.
    let mut cross_re = Mat::<f64>::zeros(n, r);
    let mut cross_im = Mat::<f64>::zeros(n, r);
    for (dst, rhs) in [(&mut cross_re, &re), (&mut cross_im, &im)] {
        matmul(
            dst.as_mut(),
            Accum::Replace,
            m_phi.transpose(),
            rhs.as_ref(),
            1.0,
            par,
        );
    }
    let phi_m_phi: Vec<f64> = (0..n)
        .map(|k| (0..n).map(|i| phi[(i, k)] * m_phi[(i, k)]).sum::<f64>())
        .collect();
    let energy = Mat::<f64>::from_fn(n, r, |i, j| {
        re[(i, j)] * m_re[(i, j)] + im[(i, j)] * m_im[(i, j)]
    });
    let psi_m_psi: Vec<f64> = (0..r).map(|j| energy.col(j).iter().sum()).collect();
    let mac = Mat::<f64>::from_fn(n, r, |k, j| {
        let c = c64::new(cross_re[(k, j)], cross_im[(k, j)]);
        c.norm_sqr() / (psi_m_psi[j] * phi_m_phi[k])
    });
    Projections { mac, energy }
}

/// Greedy MAC pairing: candidates (mode k, root j) taken in descending MAC (ties: lower k, then
/// lower j first), complex pairs first (one per mode, two slots), then the real roots fill the
/// remaining slots. Equal to sorting all `n·2n` candidates once, but each root's candidates are
/// ordered lazily (a heap over roots holds each root's best untried mode), so the usual case, a
/// root taken by its best mode, costs `O(n)` per root. Returns the owner of each root and each
/// mode's best MAC.
fn pair_roots(
    mac: &Mat<f64>,
    roots: &[Root],
    rigid: &dyn Fn(usize) -> bool,
) -> (Vec<Option<usize>>, Vec<Option<f64>>) {
    use std::cmp::Ordering;
    use std::collections::BinaryHeap;

    let n = mac.nrows();
    // A candidate in the order of the former global sort: higher MAC first, then lower k, lower j.
    #[derive(PartialEq)]
    struct Cand(f64, usize, usize);
    impl Eq for Cand {}
    impl PartialOrd for Cand {
        fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
            Some(self.cmp(o))
        }
    }
    impl Ord for Cand {
        fn cmp(&self, o: &Self) -> Ordering {
            self.0
                .total_cmp(&o.0)
                .then(o.1.cmp(&self.1))
                .then(o.2.cmp(&self.2))
        }
    }
    // Per root: its candidate modes, best first, sorted a prefix at a time.
    struct Queue {
        modes: Vec<(f64, usize)>,
        sorted: usize,
        next: usize,
    }
    fn by_mac(a: &(f64, usize), b: &(f64, usize)) -> Ordering {
        b.0.total_cmp(&a.0).then(a.1.cmp(&b.1))
    }
    impl Queue {
        fn pop(&mut self) -> Option<(f64, usize)> {
            if self.next == self.sorted && self.sorted < self.modes.len() {
                // Sort the next block (8 at first, then all the rest).
                let rest = &mut self.modes[self.sorted..];
                let take = if self.sorted == 0 {
                    8.min(rest.len())
                } else {
                    rest.len()
                };
                if take < rest.len() {
                    rest.select_nth_unstable_by(take - 1, by_mac);
                }
                rest[..take].sort_unstable_by(by_mac);
                self.sorted += take;
            }
            let c = self.modes.get(self.next).copied();
            self.next += 1;
            c
        }
    }

    let mut slots: Vec<usize> = (0..n).map(|k| if rigid(k) { 0 } else { 2 }).collect();
    let mut owner: Vec<Option<usize>> = vec![None; roots.len()];
    let mut best_mac: Vec<Option<f64>> = vec![None; n];
    for pass_pairs in [true, false] {
        let mut queues: Vec<Option<Queue>> = roots
            .iter()
            .enumerate()
            .map(|(j, r)| {
                (r.pair == pass_pairs).then(|| Queue {
                    modes: (0..n)
                        .filter(|k| !rigid(*k))
                        .map(|k| (mac[(k, j)], k))
                        .collect(),
                    sorted: 0,
                    next: 0,
                })
            })
            .collect();
        let mut heap = BinaryHeap::new();
        for (j, q) in queues.iter_mut().enumerate() {
            if let Some((m, k)) = q.as_mut().and_then(Queue::pop) {
                heap.push(Cand(m, k, j));
            }
        }
        while let Some(Cand(m, k, j)) = heap.pop() {
            let need = if roots[j].pair { 2 } else { 1 };
            if slots[k] >= need {
                owner[j] = Some(k);
                slots[k] -= need;
                best_mac[k] = Some(best_mac[k].map_or(m, |b: f64| b.max(m)));
            } else if let Some((m, k)) = queues[j].as_mut().and_then(Queue::pop) {
                heap.push(Cand(m, k, j));
            }
        }
    }
    (owner, best_mac)
}

/// Kinetic-energy fractions of a mode shape `phi` (reduced DOFs) of a model with joints.
///
/// With joints the reduced mass matrix `TᵀMT` is not diagonal, and `φᵢ(Mφ)ᵢ` can be negative or
/// above 1 (a semitrailer's hitch DOFs showed −40 % and 140 %). Here each body's energy is taken
/// in its own, full coordinates — `m·u²` per translation, `θ_r·(Iθ)_r` per rotation, `u`, `θ`
/// the body's motion from the reduced shape — and a DOF a joint eliminated gives its energy to
/// the remaining DOFs it follows, in proportion to `|coefficient·φⱼ|`. Normalised by the total,
/// the fractions sum to 1 and each is within 0…1 (for bodies without products of inertia).
fn joint_energy_fractions(model: &Model, phi: &[f64]) -> Vec<f64> {
    let n = phi.len();
    let mut e = vec![0.0; n];
    for b in &model.bodies {
        let motion: Vec<f64> = b
            .dof_map
            .iter()
            .map(|row| row.iter().map(|&(j, c)| c * phi[j]).sum())
            .collect();
        for (k, dof) in b.dofs.iter().enumerate() {
            let ek = if dof.is_rotation() {
                let r = dof.index() - 3;
                let iv: f64 = b
                    .dofs
                    .iter()
                    .enumerate()
                    .filter(|(_, d)| d.is_rotation())
                    .map(|(l, d)| b.inertia[r][d.index() - 3] * motion[l])
                    .sum();
                motion[k] * iv
            } else {
                b.mass * motion[k] * motion[k]
            };
            let row = &b.dof_map[k];
            let weights: Vec<f64> = row.iter().map(|&(j, c)| (c * phi[j]).abs()).collect();
            let total: f64 = weights.iter().sum();
            if total > 0.0 {
                for (&(j, _), w) in row.iter().zip(&weights) {
                    e[j] += ek * w / total;
                }
            }
        }
    }
    let sum: f64 = e.iter().sum();
    if sum > 0.0 {
        e.iter_mut().for_each(|x| *x /= sum);
    }
    e
}

/// A damped root in a real eigen-decomposition's list of eigenvalues (LAPACK's packing, as
/// [`real_eigen`] and [`crate::linalg::eigen::real_eigenvalues`] give it): a complex pair is
/// counted once, by its Im > 0 member; rigid-body poles are left out.
struct Pole {
    /// The eigenvalue (its imaginary part set to 0 when it is real to 1e-9 of its modulus).
    lambda: c64,
    /// Whether it is one of a complex-conjugate pair.
    pair: bool,
    /// Its index in the list.
    index: usize,
    /// The first index of its block: `index` for a real eigenvalue, `index` or `index − 1`
    /// for a member of a pair (whose vectors are columns `block`, `block + 1`).
    block: usize,
    /// Whether its eigenvalue is stored as a 2 × 2 block (a complex pair in the Schur form).
    in_pair_block: bool,
}

/// The damped roots of a list of eigenvalues `re[i] + i·im[i]` (see [`Pole`]), in its order.
fn poles(re: &[f64], im: &[f64]) -> Vec<Pole> {
    let dim = re.len();
    let scale = (0..dim)
        .map(|i| c64::new(re[i], im[i]).norm())
        .fold(0.0, f64::max)
        .max(1e-300);
    let mut out = Vec::new();
    // 2n roots, and one more per Maxwell element (its internal state; usually a real root that
    // no undamped mode claims).
    let mut i = 0;
    while i < dim {
        // A complex pair occupies i and i + 1 (faer's packing); a real root one index.
        let width = if im[i] != 0.0 && i + 1 < dim { 2 } else { 1 };
        for k in i..i + width {
            // The pair's second member is the first's conjugate (as `Mat::eigen` builds it).
            let l = match k == i {
                true => c64::new(re[i], im[i]),
                false => c64::new(re[i], -im[i]),
            };
            if l.norm() <= 1e-9 * scale {
                continue; // rigid-body poles
            }
            let is_real = l.im.abs() <= 1e-9 * l.norm();
            if !is_real && l.im < 0.0 {
                continue; // the conjugate of a pair already counted
            }
            out.push(Pole {
                lambda: if is_real { c64::new(l.re, 0.0) } else { l },
                pair: !is_real,
                index: k,
                block: i,
                in_pair_block: width == 2,
            });
        }
        i += width;
    }
    out
}

/// The damped roots of a real eigen-decomposition ([`real_eigen`]), each with the first `n`
/// components (the displacements) of its vector, in the order of the eigenvalues: what
/// `Mat::eigen`'s complex `λ`, `U` gave, without expanding `U`.
fn roots_from_real_evd(n: usize, re: &[f64], im: &[f64], u: faer::MatRef<'_, f64>) -> Vec<Root> {
    poles(re, im)
        .into_iter()
        .map(|p| {
            let i = p.block;
            let shape: Vec<c64> = if !p.in_pair_block {
                (0..n).map(|r| c64::new(u[(r, i)], 0.0)).collect()
            } else {
                // U[:, i] + i·U[:, i + 1] belongs to λᵢ, its conjugate to λᵢ₊₁.
                let sign = if p.index == i { 1.0 } else { -1.0 };
                (0..n)
                    .map(|r| c64::new(u[(r, i)], sign * u[(r, i + 1)]))
                    .collect()
            };
            Root {
                lambda: p.lambda,
                shape,
                pair: p.pair,
            }
        })
        .collect()
}

/// Full modal analysis of an assembled model. The dense decompositions (`K φ = ω² M φ`, the
/// state matrix's eigenvalues) of a large model run on all threads, a small model's on the
/// calling thread (`par::faer_par`).
pub fn modes(model: &Model) -> Result<ModalResult, ModalError> {
    modes_with(model, crate::par::faer_par, Shapes::Auto)
}

/// Where the damped roots' shapes come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Shapes {
    /// Inverse iteration on the sparse pencil where it applies (`inverse.rs`), else the full
    /// decomposition.
    Auto,
    /// The eigenvectors of the full decomposition of the state matrix (the tests' reference).
    #[cfg_attr(not(test), allow(dead_code))]
    Full,
}

/// [`modes`] with the parallelism of each dense step chosen by `par` from its dimension (the
/// tests run the parallel and the sequential decompositions of one model) and the source of
/// the shapes (the tests compare both).
pub(crate) fn modes_with(
    model: &Model,
    par: impl Fn(usize) -> Par,
    shapes: Shapes,
) -> Result<ModalResult, ModalError> {
    if let Some(names) = model.frequency_dependent() {
        return Err(ModalError::FrequencyDependent(names));
    }
    let n = model.n_dofs();
    let und = undamped_with(&model.mass, &model.stiffness, par(n))?;
    let ss = StateSpace::from_model(model).map_err(|_| ModalError::MassNotPositiveDefinite)?;
    let dim = ss.a.nrows();
    // A large sparse model: the eigenvalues alone, the shapes from its sparse pencil
    // (`inverse.rs`); otherwise, or when one of that method's checks fails, the full
    // decomposition.
    let inverse = match shapes {
        Shapes::Auto => inverse::roots(model, ss.a.as_ref(), par(dim))?,
        Shapes::Full => None,
    };
    let roots = match inverse {
        Some(roots) => roots,
        None => {
            let evd = real_eigen(ss.a.as_ref(), par(dim))?;
            drop(ss);
            roots_from_real_evd(n, &evd.re, &evd.im, evd.u.as_ref())
        }
    };
    let modes = finish(model, &und, roots, &vec![true; n], None, par(n)).expect("not strict");
    let proportional_damping = is_classically_damped(model);
    Ok(ModalResult {
        dofs: model.dof_names(),
        modes,
        proportional_damping,
    })
}

/// The modes `k` with `keep[k]`, sorted by undamped frequency, from the undamped modes and the
/// damped roots: pairing by MAC, greedily (complex pairs first, one per mode, then the real
/// roots fill the remaining two slots of each mode without a pair; with all 2n roots the counts
/// always fit). `strict` (a flag per root): `None` if a kept (non-rigid) mode is left without
/// its roots or is paired with a flagged root.
fn finish(
    model: &Model,
    und: &UndampedModes,
    roots: Vec<Root>,
    keep: &[bool],
    strict: Option<&[bool]>,
    par: Par,
) -> Option<Vec<Mode>> {
    let n = model.n_dofs();
    let wmax = und.omega2.iter().cloned().fold(0.0, f64::max);
    // Assembly refuses a mechanism unless rigid-body modes are allowed (judged on the rounding
    // level of K, issue 19), so only then can a mode be rigid: a stiff model (a 1e16 N/m hitch)
    // has a ω² spread beyond 1e10 and no rigid-body mode.
    let rigid = |k: usize| {
        model.allow_rigid_body_modes && und.omega2[k] <= 1e-10 * wmax.max(f64::MIN_POSITIVE)
    };
    let m_phi = model.mass_sparse().mul_dense(und.shapes.as_ref());
    let proj = projections(model.mass_sparse(), &m_phi, &und.shapes, &roots, par);
    let (owner, best_mac) = pair_roots(&proj.mac, &roots, &rigid);
    let mut owned: Vec<Vec<usize>> = vec![Vec::new(); n];
    for (j, o) in owner.iter().enumerate() {
        if let Some(k) = o {
            owned[*k].push(j);
        }
    }

    let two_pi = 2.0 * std::f64::consts::PI;
    let mut out = Vec::new();
    for k in (0..n).filter(|k| keep[*k]) {
        let phi = und.shapes.col(k);
        // Kinetic-energy fraction per DOF: φᵢ (Mφ)ᵢ (they sum to 1, Φ M-orthonormal); with
        // joints, from the bodies' own motions (see `joint_energy_fractions`).
        let energy: Vec<f64> = if model.eliminated.is_empty() {
            (0..n).map(|i| phi[i] * m_phi[(i, k)]).collect()
        } else {
            let phi: Vec<f64> = phi.iter().copied().collect();
            joint_energy_fractions(model, &phi)
        };
        let dominant = energy
            .iter()
            .enumerate()
            .max_by(|a, b| a.1.total_cmp(b.1))
            .map_or(0, |x| x.0);
        let big = phi
            .iter()
            .fold(0.0f64, |a, b| if b.abs() > a.abs() { *b } else { a });
        let shape: Vec<f64> = phi
            .iter()
            .map(|x| if big != 0.0 { x / big } else { 0.0 })
            .collect();
        let mine = &owned[k];
        let complete = mine.iter().any(|j| roots[*j].pair) || mine.len() == 2;
        if let Some(flagged) = strict {
            if !rigid(k) && (!complete || mine.iter().any(|j| flagged[*j])) {
                return None;
            }
        }
        let (kind, damped_hz, zeta, pole_hz, poles, cshape) = if rigid(k) {
            (ModeKind::RigidBody, None, None, None, vec![], None)
        } else if let Some(&j) = mine.iter().find(|j| roots[**j].pair) {
            let l = roots[j].lambda;
            (
                ModeKind::Underdamped,
                Some(l.im / two_pi),
                // `+ 0.0` turns −0 (undamped mode) into 0.
                Some(-l.re / l.norm() + 0.0),
                Some(l.norm() / two_pi),
                vec![[l.re, l.im], [l.re, -l.im]],
                Some(j),
            )
        } else if mine.len() == 2 {
            let (a, b) = (roots[mine[0]].lambda.re, roots[mine[1]].lambda.re);
            let wn = (a * b).abs().sqrt();
            // Shape of the slower root (it dominates the response).
            let slow = if a.abs() < b.abs() { mine[0] } else { mine[1] };
            (
                ModeKind::Overdamped,
                None,
                Some(-(a + b) / (2.0 * wn)),
                Some(wn / two_pi),
                vec![[a, 0.0], [b, 0.0]],
                Some(slow),
            )
        } else if let Some(&j) = mine.first() {
            // A single real root (degenerate pairing); report it as critically/over-damped.
            let a = roots[j].lambda.re;
            (
                ModeKind::Overdamped,
                None,
                Some(1.0),
                Some(a.abs() / two_pi),
                vec![[a, 0.0]],
                Some(j),
            )
        } else {
            (ModeKind::Overdamped, None, None, None, vec![], None)
        };
        let (cenergy, cmag, cphase) = match cshape {
            Some(j) => complex_shape_summary(&roots[j].shape, proj.energy.col(j)),
            None => (
                energy.clone(),
                shape.iter().map(|x| x.abs()).collect(),
                shape
                    .iter()
                    .map(|x| if *x < 0.0 { 180.0 } else { 0.0 })
                    .collect(),
            ),
        };
        out.push(Mode {
            undamped_hz: und.frequency_hz(k),
            damped_hz,
            damping_ratio: zeta,
            pole_hz,
            poles,
            kind,
            dominant_dof: model.dofs[dominant].name.clone(),
            energy_fractions: energy,
            complex_energy_fractions: cenergy,
            shape,
            complex_shape_magnitude: cmag,
            complex_shape_phase_deg: cphase,
            mac: best_mac[k],
        });
    }
    out.sort_by(|a, b| a.undamped_hz.total_cmp(&b.undamped_hz));
    Some(out)
}

/// Energy fractions, magnitudes and phases of a complex shape; `energy[i] = Re(ψ̄ᵢ (Mψ)ᵢ)`.
fn complex_shape_summary(
    psi: &[c64],
    energy: faer::ColRef<'_, f64>,
) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let n = psi.len();
    let mut e: Vec<f64> = energy.iter().copied().collect();
    let total: f64 = e.iter().sum();
    if total > 0.0 {
        for x in &mut e {
            *x /= total;
        }
    }
    // |ψᵢ| once each (a `hypot`; the comparisons of `max_by` took two per element).
    let norms: Vec<f64> = psi.iter().map(|p| p.norm()).collect();
    let imax = (0..n)
        .max_by(|a, b| norms[*a].total_cmp(&norms[*b]))
        .unwrap_or(0);
    let (reference, ref_norm) = (psi[imax], norms[imax]);
    let mag: Vec<f64> = norms.iter().map(|p| p / ref_norm).collect();
    let phase: Vec<f64> = psi
        .iter()
        .zip(&norms)
        .map(|(p, &norm)| {
            if norm <= 1e-12 * ref_norm {
                0.0
            } else {
                let r = p / reference;
                r.im.atan2(r.re).to_degrees()
            }
        })
        .collect();
    (e, mag, phase)
}

/// Caughey–O'Kelly condition for classical normal modes: `C M⁻¹ K = K M⁻¹ C`.
pub fn is_classically_damped(model: &Model) -> bool {
    // Maxwell elements' internal states damp outside C: never proportional.
    if model.n_internal_states() > 0 {
        return false;
    }
    let n = model.n_dofs();
    let mass = model.mass_sparse();
    let (minv_k, minv_c) = if mass.is_diagonal() {
        let d = mass.diagonal();
        if !d.iter().all(|&m| m > 0.0 && m.is_finite()) {
            return false;
        }
        let scaled = |a: &Mat<f64>| Mat::<f64>::from_fn(n, n, |i, j| a[(i, j)] / d[i]);
        (scaled(model.stiffness()), scaled(model.damping()))
    } else {
        let Ok(llt) = model.mass.llt(Side::Lower) else {
            return false;
        };
        (llt.solve(model.stiffness()), llt.solve(model.damping()))
    };
    // C and K are sparse (banded): O(nnz · n) products instead of two dense O(n³) ones.
    let a = model.damping_sparse().mul_dense(minv_k.as_ref());
    let b = model.stiffness_sparse().mul_dense(minv_c.as_ref());
    let mut diff = 0.0f64;
    let mut size = 0.0f64;
    for i in 0..n {
        for j in 0..n {
            diff = diff.max((a[(i, j)] - b[(i, j)]).abs());
            size = size.max(a[(i, j)].abs()).max(b[(i, j)].abs());
        }
    }
    diff <= 1e-9 * size.max(f64::MIN_POSITIVE)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linalg::eigen::undamped;

    /// The former pairing, kept as the reference: the MAC of every couple summed directly
    /// (`O(n²)` each) and all `n·2n` candidates sorted once.
    fn reference_pairing(model: &Model) -> (Vec<Option<usize>>, Vec<Option<f64>>, Vec<Root>) {
        let n = model.n_dofs();
        let und = undamped(&model.mass, &model.stiffness).unwrap();
        let wmax = und.omega2.iter().cloned().fold(0.0, f64::max);
        let rigid = |k: usize| und.omega2[k] <= 1e-10 * wmax.max(f64::MIN_POSITIVE);
        let ss = StateSpace::from_model(model).unwrap();
        let evd = ss.a.eigen().unwrap();
        let s = evd.S().column_vector();
        let u = evd.U();
        let scale = s.iter().map(|l| l.norm()).fold(0.0, f64::max).max(1e-300);
        let mut roots = Vec::new();
        for i in 0..2 * n {
            let l = s[i];
            if l.norm() <= 1e-9 * scale {
                continue;
            }
            let is_real = l.im.abs() <= 1e-9 * l.norm();
            if !is_real && l.im < 0.0 {
                continue;
            }
            roots.push(Root {
                lambda: if is_real { c64::new(l.re, 0.0) } else { l },
                shape: (0..n).map(|r| u[(r, i)]).collect(),
                pair: !is_real,
            });
        }
        let mac = |phi: &[f64], psi: &[c64]| {
            let mass = &model.mass;
            let (mut cross, mut pp, mut ff) = (c64::new(0.0, 0.0), 0.0, 0.0);
            for i in 0..n {
                let mut mpsi = c64::new(0.0, 0.0);
                let mut mphi = 0.0;
                for j in 0..n {
                    mpsi += psi[j] * mass[(i, j)];
                    mphi += mass[(i, j)] * phi[j];
                }
                cross += mpsi * phi[i];
                pp += (psi[i].conj() * mpsi).re;
                ff += phi[i] * mphi;
            }
            cross.norm_sqr() / (pp * ff)
        };
        let mut cand = Vec::new();
        for k in (0..n).filter(|k| !rigid(*k)) {
            let phi: Vec<f64> = und.shapes.col(k).iter().copied().collect();
            for (j, r) in roots.iter().enumerate() {
                cand.push((mac(&phi, &r.shape), k, j));
            }
        }
        cand.sort_by(|a, b| b.0.total_cmp(&a.0));
        let mut slots: Vec<usize> = (0..n).map(|k| if rigid(k) { 0 } else { 2 }).collect();
        let mut owner = vec![None; roots.len()];
        let mut best: Vec<Option<f64>> = vec![None; n];
        for pass in [true, false] {
            for &(m, k, j) in &cand {
                if roots[j].pair != pass || owner[j].is_some() {
                    continue;
                }
                let need = if roots[j].pair { 2 } else { 1 };
                if slots[k] >= need {
                    owner[j] = Some(k);
                    slots[k] -= need;
                    best[k] = Some(best[k].map_or(m, |b: f64| b.max(m)));
                }
            }
        }
        (owner, best, roots)
    }

    /// The matrix-product MAC and the lazy greedy pairing give the reference's owners and best
    /// MACs on every preset and on chains from light to heavy (overdamped) damping.
    #[test]
    fn pairing_equals_the_direct_sum_and_full_sort() {
        use crate::model::builder::test_chain;
        let mut models: Vec<Model> = crate::model::presets::names()
            .iter()
            .map(|n| crate::model::presets::load(n).unwrap().unwrap())
            .collect();
        models.extend([
            test_chain(30, 300.0),
            test_chain(25, 2e4),
            test_chain(20, 3e5),
        ]);
        for model in &models {
            let (owner, best, roots) = reference_pairing(model);
            let n = model.n_dofs();
            let und = undamped(&model.mass, &model.stiffness).unwrap();
            let wmax = und.omega2.iter().cloned().fold(0.0, f64::max);
            let rigid = |k: usize| und.omega2[k] <= 1e-10 * wmax.max(f64::MIN_POSITIVE);
            let m_phi = model.mass_sparse().mul_dense(und.shapes.as_ref());
            let proj = projections(model.mass_sparse(), &m_phi, &und.shapes, &roots, Par::Seq);
            let (o2, b2) = pair_roots(&proj.mac, &roots, &rigid);
            assert_eq!(o2, owner, "{}", model.name());
            for k in 0..n {
                match (best[k], b2[k]) {
                    (Some(a), Some(b)) => assert!((a - b).abs() <= 1e-12, "{}", model.name()),
                    (a, b) => assert_eq!(a, b, "{}", model.name()),
                }
            }
        }
        // The heavy chain has overdamped modes: the real-root pass is exercised.
        let heavy = modes(&test_chain(20, 3e5)).unwrap();
        assert!(heavy.modes.iter().any(|m| m.kind == ModeKind::Overdamped));
    }

    /// A uniform chain on the ground: N bodies of mass m, N springs k (the first to the road),
    /// every damper c = β·k, so C = βK (proportional). Its modes are known in closed form
    /// (fixed–free chain): ωⱼ = 2√(k/m)·sin((2j − 1)π / (2(2N + 1))), ζⱼ = βωⱼ/2, damped
    /// frequency ωⱼ√(1 − ζⱼ²).
    #[cfg(feature = "parallel")]
    fn uniform_chain(n: usize, m: f64, k: f64, beta: f64) -> Model {
        crate::model::builder::chain_of(
            &format!("uniform-chain-{n}"),
            n,
            |_| m,
            |b| b.spring_damper("s0", "road.patch", "b0", k, beta * k),
            |_| (k, beta * k),
        )
    }

    /// Above the parallel threshold (state matrix 2·800 = 1,600 = `FAER_PARALLEL_MIN_DIM`: the
    /// dispatch of `modes` itself), the modes equal the closed form of a proportionally damped
    /// uniform chain: undamped frequencies to 1e-10 relative, each pole to 1e-10 of the largest
    /// |λ| (what a backward-stable eigen-solver guarantees), damping ratios to 1e-10 relative
    /// where ζ ≥ 0.01 and below to what that pole accuracy allows (ζ = −Re λ/|λ|: 1e-10·|λ|max/|λ|).
    /// (~3 s in release; ignored in unoptimised builds, where faer takes minutes for it.)
    #[cfg(feature = "parallel")]
    #[cfg_attr(
        debug_assertions,
        ignore = "minutes without optimisation; run with --release"
    )]
    #[test]
    fn parallel_modes_equal_the_closed_form_of_a_uniform_chain() {
        let (n, m, k) = (800usize, 50.0f64, 1e5f64);
        let w_max = 2.0 * (k / m).sqrt();
        // ζ = 0.1 at the top of the spectrum, 1e-4 at its bottom.
        let beta = 0.2 / w_max;
        let model = uniform_chain(n, m, k, beta);
        assert!(2 * n >= crate::par::FAER_PARALLEL_MIN_DIM);
        let two_pi = 2.0 * std::f64::consts::PI;
        let exact: Vec<f64> = (1..=n)
            .map(|j| {
                let x = (2 * j - 1) as f64 * std::f64::consts::PI / (2.0 * (2 * n + 1) as f64);
                w_max * x.sin()
            })
            .collect();
        let r = modes(&model).unwrap();
        assert!(r.proportional_damping);
        assert_eq!(r.modes.len(), n);
        for (mode, &w) in r.modes.iter().zip(&exact) {
            let zeta = beta * w / 2.0;
            let (wd, sigma) = (w * (1.0 - zeta * zeta).sqrt(), -zeta * w);
            assert!(
                (mode.undamped_hz * two_pi - w).abs() <= 1e-10 * w,
                "undamped {} against {}",
                mode.undamped_hz * two_pi,
                w
            );
            assert_eq!(mode.kind, ModeKind::Underdamped);
            let p = mode.poles[0];
            let err = (p[0] - sigma).hypot(p[1] - wd);
            assert!(err <= 1e-10 * w_max, "pole {p:?} against {sigma} ± {wd}i");
            let z = mode.damping_ratio.unwrap();
            let tol = match zeta >= 1e-2 {
                true => 1e-10 * zeta,
                false => 1e-10 * w_max / w,
            };
            assert!((z - zeta).abs() <= tol, "ζ {z} against {zeta}");
            // The shapes are real (proportional damping): the complex shape is the undamped
            // one (MAC 1; its magnitudes to the eigenvector accuracy of the close upper
            // modes, ε‖A‖/gap ≈ 1e-8 here).
            assert!(mode.mac.unwrap() > 1.0 - 1e-10, "MAC {:?}", mode.mac);
            for (a, b) in mode.complex_shape_magnitude.iter().zip(&mode.shape) {
                assert!((a - b.abs()).abs() <= 1e-6, "|ψ| {a} against |φ| {b}");
            }
        }
    }

    /// The parallel and the sequential decompositions (every step forced, whatever the
    /// threshold) of a non-proportionally damped chain give the same modes: frequencies and
    /// damping ratios to 1e-10 relative (ζ: of max(ζ, 1e-2), see above), shapes (normalised to
    /// their largest component) to 1e-8, the same kinds and dominant DOFs.
    #[cfg(feature = "parallel")]
    #[test]
    fn parallel_and_sequential_modes_agree() {
        use crate::model::builder::test_chain;
        let model = test_chain(300, 300.0);
        for shapes in [Shapes::Auto, Shapes::Full] {
            let par = modes_with(&model, |_| Par::rayon(2), shapes).unwrap();
            let seq = modes_with(&model, |_| Par::Seq, shapes).unwrap();
            assert!(!seq.proportional_damping);
            assert_eq!(par.modes.len(), seq.modes.len());
            assert_same_modes(&par.modes, &seq.modes, 1e-10, 1e-8, &format!("{shapes:?}"));
        }
    }

    /// `a` and `b` (zipped) are the same modes: kinds and dominant DOFs equal; undamped and
    /// damped frequencies to `value` relative, ζ to `value` of max(ζ, 1e-2); shapes, their
    /// magnitudes, energy fractions and MAC to `shape` absolute (all normalised to 1), and the
    /// phase of every component of magnitude above 1e-3 to `10 · shape / magnitude` rad.
    pub(super) fn assert_same_modes(a: &[Mode], b: &[Mode], value: f64, shape: f64, ctx: &str) {
        let rel = |x: f64, y: f64| (x - y).abs() <= value * y.abs();
        for (a, b) in a.iter().zip(b) {
            let ctx = format!("{ctx}, mode at {} Hz", b.undamped_hz);
            assert_eq!(a.kind, b.kind, "{ctx}");
            assert_eq!(a.dominant_dof, b.dominant_dof, "{ctx}");
            assert!(rel(a.undamped_hz, b.undamped_hz), "{ctx}");
            assert_eq!(a.damped_hz.is_some(), b.damped_hz.is_some(), "{ctx}");
            if let (Some(x), Some(y)) = (a.damped_hz, b.damped_hz) {
                assert!(rel(x, y), "{ctx}: damped {x} vs {y}");
            }
            if let (Some(x), Some(y)) = (a.damping_ratio, b.damping_ratio) {
                assert!((x - y).abs() <= value * y.max(1e-2), "{ctx}: ζ {x} vs {y}");
            }
            if let (Some(x), Some(y)) = (a.mac, b.mac) {
                assert!((x - y).abs() <= shape, "{ctx}: MAC {x} vs {y}");
            }
            let close = |x: &[f64], y: &[f64], what: &str| {
                assert_eq!(x.len(), y.len());
                for (i, (p, q)) in x.iter().zip(y).enumerate() {
                    assert!(
                        (p - q).abs() <= shape,
                        "{ctx}: {what} of DOF {i}: {p} vs {q}"
                    );
                }
            };
            close(&a.shape, &b.shape, "shape");
            close(&a.energy_fractions, &b.energy_fractions, "energy");
            close(
                &a.complex_energy_fractions,
                &b.complex_energy_fractions,
                "complex energy",
            );
            let (ma, mb) = (&a.complex_shape_magnitude, &b.complex_shape_magnitude);
            close(ma, mb, "|ψ|");
            for i in (0..mb.len()).filter(|&i| mb[i] > 1e-3) {
                let (pa, pb) = (a.complex_shape_phase_deg[i], b.complex_shape_phase_deg[i]);
                let d = ((pa - pb + 540.0).rem_euclid(360.0) - 180.0).to_radians();
                assert!(
                    d.abs() * mb[i] <= 10.0 * shape,
                    "{ctx}: phase of DOF {i}: {pa} vs {pb}"
                );
            }
        }
    }

    /// On large sparse chains (light and heavy, non-proportional damping: every root complex
    /// or real, and complex shapes), the roots from the eigenvalues alone and inverse iteration
    /// on the sparse pencil give the modes of the full decomposition's eigenvectors (an
    /// independent method): frequencies and ζ to 1e-9, shapes, energies and MAC to 1e-7.
    #[test]
    fn inverse_iteration_gives_the_full_decompositions_modes() {
        use crate::model::builder::test_chain;
        for (n, c) in [(120, 300.0), (90, 3000.0), (70, 30000.0)] {
            let model = test_chain(n, c);
            let ss = StateSpace::from_model(&model).unwrap();
            let roots = inverse::roots(&model, ss.a.as_ref(), Par::Seq).unwrap();
            assert!(
                roots.is_some(),
                "chain {n}, c {c}: the inverse-iteration path applies"
            );
            let auto = modes_with(&model, crate::par::faer_par, Shapes::Auto).unwrap();
            let full = modes_with(&model, crate::par::faer_par, Shapes::Full).unwrap();
            assert_eq!(auto.modes.len(), full.modes.len());
            assert_same_modes(
                &auto.modes,
                &full.modes,
                1e-9,
                1e-7,
                &format!("chain {n}, c {c}"),
            );
        }
    }
    /// Small models never reach rayon from faer: below the threshold (and always without the
    /// `parallel` feature) the parallelism is sequential, and faer's global default (read by
    /// every faer call without a `Par`) is `Par::Seq` once a model is assembled.
    #[test]
    fn small_problems_stay_sequential() {
        let _ = crate::model::builder::test_chain(10, 300.0);
        assert!(matches!(faer::get_global_parallelism(), Par::Seq));
        for dim in [1, 20, 40, crate::par::FAER_PARALLEL_MIN_DIM - 1] {
            assert!(matches!(crate::par::faer_par(dim), Par::Seq));
        }
        #[cfg(feature = "parallel")]
        if crate::par::current_num_threads() > 1 {
            let big = crate::par::faer_par(crate::par::FAER_PARALLEL_MIN_DIM);
            assert!(matches!(big, Par::Rayon(_)));
        }
        #[cfg(not(feature = "parallel"))]
        assert!(matches!(
            crate::par::faer_par(crate::par::FAER_PARALLEL_MIN_DIM),
            Par::Seq
        ));
    }
}
