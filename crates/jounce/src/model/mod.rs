//! Vehicle models as data: the file format ([`spec`]), its validation and assembly into matrices
//! ([`Model`]), models built in code ([`ModelBuilder`]), output channels ([`channels`]), the state-space form ([`state_space`]), static
//! equilibrium ([`statics`]) and the embedded presets ([`presets`]).
//!
//! Nothing here knows what a "quarter car" is: every model is bodies, points and elements.

mod assemble;
pub(crate) mod builder;
pub mod channels;
mod dynamic;
mod joints;
mod kinds;
pub mod laws;
mod nodes;
pub mod presets;
pub mod select;
pub mod spec;
pub mod state_space;
pub mod statics;

use std::sync::OnceLock;

use faer::Mat;
use serde::Serialize;

use crate::linalg::sparse::Csc;

pub(crate) use assemble::sparse_element_matrices;
pub use builder::ModelBuilder;
pub use channels::{Channel, Coeffs, LinearForm, Quantity};
pub use dynamic::DynamicTable;
pub use spec::{Dof, ElementKind, Track, VehicleSpec};

use crate::diagnostic::ModelError;

/// A rigid body after validation, SI units.
#[derive(Debug, Clone, Serialize)]
pub struct Body {
    /// Unique name.
    pub name: String,
    /// Mass, kg.
    pub mass: f64,
    /// Inertia tensor about the CG in vehicle axes, kg·m² (products with the usual minus sign).
    pub inertia: [[f64; 3]; 3],
    /// Centre of gravity, m.
    pub cg: [f64; 3],
    /// Active DOFs, canonical order.
    pub dofs: Vec<Dof>,
    /// Index of this body's first DOF in the full DOF vector (every body's DOFs, before the
    /// joints eliminate some).
    pub first_dof: usize,
    /// For each of `dofs`, its value as a combination of the model's (reduced) DOFs: `(index,
    /// coefficient)` pairs. Without joints each DOF is itself (`[(i, 1.0)]`); a DOF a joint
    /// eliminated follows the DOFs that remain.
    pub dof_map: Vec<Vec<(usize, f64)>>,
    /// Named points (absolute positions, m).
    pub points: Vec<(String, [f64; 3])>,
}

/// A road-input point after validation.
#[derive(Debug, Clone, Serialize)]
pub struct Contact {
    /// Unique name (`road.NAME` in references).
    pub name: String,
    /// Longitudinal position, m.
    pub x: f64,
    /// Lateral position, m.
    pub y: f64,
    /// Wheel track.
    pub track: Track,
}

/// One end of an element.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Endpoint {
    /// Fixed ground.
    Ground,
    /// A point on a body.
    Body {
        /// Body index.
        body: usize,
        /// Absolute position, m.
        position: [f64; 3],
    },
    /// A road contact (prescribed vertical displacement).
    Road {
        /// Contact index.
        contact: usize,
    },
}

/// A force element after validation, with its kinematics and force law.
///
/// Deflection is **compression** along the axis: `δ = axis·(u_from − u_to) = g·q + h·w`, positive
/// when the ends approach; the force `F = law(δ, δ̇)` is positive in compression (pushes the ends
/// apart). `stiffness` and `damping` are the linearisation about the static equilibrium (the law's
/// own rates for a linear element); they build K and C.
#[derive(Debug, Clone, Serialize)]
pub struct Element {
    /// Unique name.
    pub name: String,
    /// Element kind.
    pub kind: ElementKind,
    /// Reference text of the first end, as written.
    pub from_ref: String,
    /// Reference text of the second end, as written.
    pub to_ref: String,
    /// First end.
    pub from: Endpoint,
    /// Second end.
    pub to: Endpoint,
    /// Unit direction of action (for a torsional element the rotation axis; zero for an
    /// anti-roll bar or a coupling, whose deflection is given by `dof_gradient`).
    pub axis: [f64; 3],
    /// Whether the deflection is an angle (rad; stiffness N·m/rad, force N·m): anti-roll bars,
    /// torsional elements, couplings of rotations.
    pub angular: bool,
    /// Inertance, kg (an inerter's force `b·δ̈`; it enters M, not K or C). 0 for the others.
    pub inertance: f64,
    /// Stiffness (tangent at the static equilibrium), N/m (0 for a damper).
    pub stiffness: f64,
    /// Damping (linearised at rest), N·s/m.
    pub damping: f64,
    /// The force law.
    pub law: laws::ElementLaw,
    /// Compression at the static equilibrium, m.
    pub static_deflection: f64,
    /// Force at the static equilibrium, N.
    pub static_force: f64,
    /// `∂δ/∂q`, one entry per DOF.
    pub dof_gradient: Vec<f64>,
    /// `∂δ/∂w`, one entry per road contact.
    pub road_gradient: Vec<f64>,
    /// For a Maxwell element, its series spring and damper (then `stiffness`, `damping` and the
    /// law are zero: it adds nothing to K or C and carries no static force); `None` otherwise.
    pub series: Option<Series>,
    /// For a dynamic-stiffness element without a fit, its table `K*(f)` (then `stiffness` is
    /// the static rate, the table's first-row real part); `None` otherwise.
    pub dynamic: Option<DynamicTable>,
}

/// A spring `stiffness` in series with a damper `damping` (a Maxwell element), joined at a
/// massless node. Its internal state is the spring's compression `s`: the element's force is
/// `k·s` and `ṡ = δ̇ − (k/c)·s`, so its dynamic stiffness is `k·c·jω/(k + c·jω)`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Series {
    /// Spring rate k, N/m.
    pub stiffness: f64,
    /// Damper rate c, N·s/m.
    pub damping: f64,
}

impl Series {
    /// Dynamic stiffness `k·c·jω/(k + c·jω)` at `omega` rad/s, N/m.
    pub fn dynamic_stiffness(&self, omega: f64) -> faer::c64 {
        let (k, c) = (self.stiffness, self.damping);
        let jw = faer::c64::new(0.0, omega);
        (jw * (k * c)) / (jw * c + k)
    }
}

impl Element {
    /// Compression `δ = g·q + h·w` for DOF values `q` and road values `w` (also the rate, from
    /// velocities `q̇` and road velocities `ẇ`).
    pub fn compression(&self, q: &[f64], w: &[f64]) -> f64 {
        let dq: f64 = self.dof_gradient.iter().zip(q).map(|(g, x)| g * x).sum();
        let dw: f64 = self.road_gradient.iter().zip(w).map(|(h, x)| h * x).sum();
        dq + dw
    }
}

/// K, C and the road-input matrices Kᵤ, Cᵤ of a set of elements with given rates.
#[derive(Debug, Clone)]
pub struct ElementMatrices {
    /// Σ k·g·gᵀ (n×n).
    pub stiffness: Mat<f64>,
    /// Σ c·g·gᵀ (n×n).
    pub damping: Mat<f64>,
    /// −Σ k·g·hᵀ (n×contacts).
    pub road_stiffness: Mat<f64>,
    /// −Σ c·g·hᵀ (n×contacts).
    pub road_damping: Mat<f64>,
}

/// Assemble `(element, k, c)` triples into K, C, Kᵤ, Cᵤ for `n` DOFs and `nc` contacts.
///
/// An element's generalised force is `−g·F` with `F = k·(g·q + h·w) + c·(g·q̇ + h·ẇ)`, so K and C
/// collect `k·g·gᵀ`, `c·g·gᵀ` and the road terms move to the right-hand side as `−k·g·hᵀ`,
/// `−c·g·hᵀ`.
pub fn element_matrices<'a>(
    elements: impl IntoIterator<Item = (&'a Element, f64, f64)>,
    n: usize,
    nc: usize,
) -> ElementMatrices {
    let mut m = ElementMatrices {
        stiffness: Mat::zeros(n, n),
        damping: Mat::zeros(n, n),
        road_stiffness: Mat::zeros(n, nc),
        road_damping: Mat::zeros(n, nc),
    };
    for (e, k, c) in elements {
        let (g, h) = (&e.dof_gradient, &e.road_gradient);
        for i in 0..n {
            if g[i] == 0.0 {
                continue;
            }
            for j in 0..n {
                m.stiffness[(i, j)] += k * g[i] * g[j];
                m.damping[(i, j)] += c * g[i] * g[j];
            }
            for (j, hj) in h.iter().enumerate().take(nc) {
                m.road_stiffness[(i, j)] -= k * g[i] * hj;
                m.road_damping[(i, j)] -= c * g[i] * hj;
            }
        }
    }
    m
}

/// One of the model's matrices: held sparse (compressed columns, from each element's non-zero
/// entries), dense on demand. A small model (fewer than [`SPARSE_ASSEMBLY_MIN_DOFS`] DOFs) is
/// assembled dense and holds both from the start; a large one is assembled sparse, and the
/// dense `n × n` copy is only made (once) when a dense consumer asks for it (`Deref` to
/// `Mat<f64>`: the dense modal analysis, the exported matrices). The large-model paths (sparse
/// FRF, Newmark, the rigid-body check) read [`ModelMatrix::sparse`] and never densify.
#[derive(Debug, Clone)]
pub struct ModelMatrix {
    sparse: Csc,
    dense: OnceLock<Mat<f64>>,
}

impl ModelMatrix {
    /// A matrix assembled dense (its sparse form from the non-zero entries).
    pub(crate) fn from_dense(a: Mat<f64>) -> ModelMatrix {
        ModelMatrix {
            sparse: Csc::from_dense(&a),
            dense: OnceLock::from(a),
        }
    }

    /// A matrix assembled sparse (densified on first dense use).
    pub(crate) fn from_sparse(a: Csc) -> ModelMatrix {
        ModelMatrix {
            sparse: a,
            dense: OnceLock::new(),
        }
    }

    /// The sparse form.
    pub fn sparse(&self) -> &Csc {
        &self.sparse
    }

    /// The dense form (made on first use for a large model).
    pub fn dense(&self) -> &Mat<f64> {
        self.dense.get_or_init(|| self.sparse.to_dense())
    }

    /// Whether the dense form exists (a large model's only after a dense consumer asked).
    pub fn is_dense(&self) -> bool {
        self.dense.get().is_some()
    }
}

impl std::ops::Deref for ModelMatrix {
    type Target = Mat<f64>;
    fn deref(&self) -> &Mat<f64> {
        self.dense()
    }
}

impl PartialEq for ModelMatrix {
    fn eq(&self, other: &ModelMatrix) -> bool {
        self.sparse == other.sparse
    }
}

/// Models with at least this many DOFs are assembled sparse (M, K, C and the road-input matrices
/// from each element's non-zero gradient entries, O(non-zeros)); below, dense as the small-model
/// kernels want them.
pub const SPARSE_ASSEMBLY_MIN_DOFS: usize = 64;

/// One degree of freedom of the assembled model.
#[derive(Debug, Clone, Serialize)]
pub struct DofRef {
    /// Body index.
    pub body: usize,
    /// Which motion.
    pub dof: Dof,
    /// `body.dof`, e.g. `wheel_fl.z`.
    pub name: String,
}

/// An assembled linear model: `M q̈ + C q̇ + K q = Kᵤ w + Cᵤ ẇ`, where `q` are the DOFs and `w` the
/// vertical road displacements at the contacts.
///
/// Built from a file ([`Model::from_toml`]), a preset ([`presets::load`]), a parsed description
/// ([`Model::from_spec`]) or in code ([`ModelBuilder`]); the fields are read through accessors, so
/// the matrices always belong to the elements they were assembled from. To change a parameter,
/// re-assemble ([`Model::with_param`], or edit a clone of [`Model::spec`]).
#[derive(Debug, Clone)]
pub struct Model {
    /// Name from `[model]` (or the preset name).
    pub(crate) name: String,
    /// One-line description.
    pub(crate) description: String,
    /// Citation for the numbers.
    pub(crate) source: Option<String>,
    /// Gravity, m/s².
    pub(crate) gravity: f64,
    /// Whether rigid-body modes were allowed.
    pub(crate) allow_rigid_body_modes: bool,
    /// Bodies in file order.
    pub(crate) bodies: Vec<Body>,
    /// Road contacts in file order.
    pub(crate) contacts: Vec<Contact>,
    /// Elements in file order.
    pub(crate) elements: Vec<Element>,
    /// The DOF vector `q`.
    pub(crate) dofs: Vec<DofRef>,
    /// DOFs eliminated by joints (`body.dof`), with the joint that eliminated each.
    pub(crate) eliminated: Vec<(String, String)>,
    /// What assembly found questionable but not wrong (conditioning, static deflections).
    pub(crate) warnings: Vec<String>,
    /// Mass matrix M (n×n), symmetric positive definite.
    pub(crate) mass: ModelMatrix,
    /// Damping matrix C (n×n), symmetric.
    pub(crate) damping: ModelMatrix,
    /// Stiffness matrix K (n×n), symmetric.
    pub(crate) stiffness: ModelMatrix,
    /// Road displacement input matrix Kᵤ (n×contacts).
    pub(crate) road_stiffness: ModelMatrix,
    /// Road velocity input matrix Cᵤ (n×contacts).
    pub(crate) road_damping: ModelMatrix,
    /// Every output channel.
    pub(crate) channels: Vec<Channel>,
    /// Static equilibrium under gravity, or why there is none (e.g. rigid-body modes, or a spring
    /// too soft to carry its load); without one the linearisation is about the file's geometry.
    pub(crate) equilibrium: Result<statics::StaticState, statics::NoEquilibrium>,
    /// The parsed description this model was assembled from (parameter edits re-assemble it).
    pub(crate) spec: std::sync::Arc<VehicleSpec>,
}

impl Model {
    /// Parse, validate and assemble a model file.
    pub fn from_toml(source: &str) -> Result<Model, ModelError> {
        let spec = VehicleSpec::from_toml(source)?;
        Model::from_spec(&spec)
    }

    /// Every problem of a model file at once (not just the first), each with its place: the
    /// bodies, contacts, elements and joints are validated one by one, an element that refers
    /// to a body with a problem is skipped (one mistake, one message), and the whole-model
    /// checks run when the parts are sound. A TOML syntax or type error stops the parse: it is
    /// then the only problem. Empty when [`Model::from_toml`] succeeds.
    ///
    /// ```
    /// let src = "[[body]]\nname = \"a\"\nmass = -1\ndofs = [\"z\"]\n\n[[body]]\nname = \"b\"\nmass = 2\ndofs = [\"z\"]\n\n[[element]]\nname = \"s\"\ntype = \"spring\"\nfrom = \"ground\"\nto = \"b\"\nstiffness = -5\n";
    /// let all = jounce::Model::problems(src);
    /// assert_eq!(all.len(), 2);
    /// assert!(all[0].message.contains("mass of body `a`"));
    /// assert!(all[1].message.contains("stiffness of element `s`"));
    /// ```
    pub fn problems(source: &str) -> Vec<ModelError> {
        match VehicleSpec::from_toml(source) {
            Err(e) => vec![e],
            Ok(spec) => assemble::problems(&spec),
        }
    }

    /// Validate and assemble a parsed model.
    pub fn from_spec(spec: &VehicleSpec) -> Result<Model, ModelError> {
        assemble::assemble(spec)
    }

    /// The same model under another name (the name labels results; nothing else changes).
    pub fn with_name(mut self, name: impl Into<String>) -> Model {
        let name = name.into();
        std::sync::Arc::make_mut(&mut self.spec).model.name = Some(name.clone());
        self.name = name;
        self
    }

    /// Name from `[model]` (or the preset name, or the file stem in the CLI).
    pub fn name(&self) -> &str {
        &self.name
    }

    /// One-line description.
    pub fn description(&self) -> &str {
        &self.description
    }

    /// Citation for the numbers.
    pub fn source(&self) -> Option<&str> {
        self.source.as_deref()
    }

    /// Gravity, m/s².
    pub fn gravity(&self) -> f64 {
        self.gravity
    }

    /// Whether rigid-body modes (DOFs with no stiffness path to ground) were allowed.
    pub fn allow_rigid_body_modes(&self) -> bool {
        self.allow_rigid_body_modes
    }

    /// Bodies in file order.
    pub fn bodies(&self) -> &[Body] {
        &self.bodies
    }

    /// The bodies' names, comma-separated (for the help of a message naming a missing body).
    pub fn body_names(&self) -> String {
        self.bodies()
            .iter()
            .map(|b| b.name.as_str())
            .collect::<Vec<_>>()
            .join(", ")
    }

    /// Road contacts in file order.
    pub fn contacts(&self) -> &[Contact] {
        &self.contacts
    }

    /// Elements in file order, with their linearisation about the static equilibrium.
    pub fn elements(&self) -> &[Element] {
        &self.elements
    }

    /// The DOF vector `q` (after the joints eliminated theirs: see [`Model::eliminated_dofs`]).
    pub fn dofs(&self) -> &[DofRef] {
        &self.dofs
    }

    /// What assembly found questionable but not wrong, one sentence each: an ill-conditioned
    /// stiffness (with the ratio and the elements), masses over a wide range (the bodies),
    /// implausible static deflections (the DOF and its value). Front ends show them (`check`).
    pub fn warnings(&self) -> &[String] {
        &self.warnings
    }

    /// The DOFs the joints eliminated, `(body.dof, joint)`: each follows the remaining DOFs
    /// (its channel `body.dof` still exists, as a combination of them).
    pub fn eliminated_dofs(&self) -> &[(String, String)] {
        &self.eliminated
    }

    /// Mass matrix M (n×n), symmetric positive definite.
    pub fn mass(&self) -> &Mat<f64> {
        &self.mass
    }

    /// Damping matrix C (n×n), symmetric.
    pub fn damping(&self) -> &Mat<f64> {
        &self.damping
    }

    /// Stiffness matrix K (n×n), symmetric.
    pub fn stiffness(&self) -> &Mat<f64> {
        &self.stiffness
    }

    /// Road displacement input matrix Kᵤ (n×contacts).
    pub fn road_stiffness(&self) -> &Mat<f64> {
        &self.road_stiffness
    }

    /// Road velocity input matrix Cᵤ (n×contacts).
    pub fn road_damping(&self) -> &Mat<f64> {
        &self.road_damping
    }

    /// Whether M is positive definite: a Cholesky, sparse (a diagonal's signs) for a model
    /// assembled sparse, dense otherwise.
    pub fn mass_is_positive_definite(&self) -> bool {
        if self.mass.is_dense() {
            return self.mass.llt(faer::Side::Lower).is_ok();
        }
        let m = self.mass_sparse();
        if m.is_diagonal() {
            return m.diagonal().iter().all(|&x| x > 0.0 && x.is_finite());
        }
        let lower: Vec<_> = m.iter().filter(|&(i, j, _)| i >= j).collect();
        crate::linalg::sparse::SparseLlt::new(m.nrows(), &lower).is_some()
    }

    /// Mass matrix M, sparse (compressed columns).
    pub fn mass_sparse(&self) -> &Csc {
        self.mass.sparse()
    }

    /// Damping matrix C, sparse.
    pub fn damping_sparse(&self) -> &Csc {
        self.damping.sparse()
    }

    /// Stiffness matrix K, sparse.
    pub fn stiffness_sparse(&self) -> &Csc {
        self.stiffness.sparse()
    }

    /// Road displacement input matrix Kᵤ, sparse.
    pub fn road_stiffness_sparse(&self) -> &Csc {
        self.road_stiffness.sparse()
    }

    /// Road velocity input matrix Cᵤ, sparse.
    pub fn road_damping_sparse(&self) -> &Csc {
        self.road_damping.sparse()
    }

    /// Every output channel.
    pub fn channels(&self) -> &[Channel] {
        &self.channels
    }

    /// Static equilibrium under gravity, if there is one (with none, K and C are the
    /// linearisation about the file's geometry; [`Model::require_equilibrium`] says why).
    pub fn equilibrium(&self) -> Option<&statics::StaticState> {
        self.equilibrium.as_ref().ok()
    }

    /// The static equilibrium, or why there is none (the Newton solve's reason, recorded when
    /// the model was assembled).
    ///
    /// ```
    /// use jounce::model::ModelBuilder;
    /// // A softening cubic spring, F = k·(δ − 50·δ³), peaks at 2/3·k·√(1/150) ≈ 1.09 kN: it
    /// // cannot carry 454.5 kg.
    /// let m = ModelBuilder::new("sagging")
    ///     .body("body", 454.5)
    ///     .dofs([jounce::model::Dof::Z])
    ///     .spring("spring", "ground", "body", 20e3)
    ///     .cubic(-50.0)
    ///     .build()
    ///     .unwrap();
    /// let why = m.require_equilibrium().unwrap_err();
    /// assert!(why.to_string().starts_with("the model has no static equilibrium"));
    /// ```
    pub fn require_equilibrium(&self) -> Result<&statics::StaticState, statics::NoEquilibrium> {
        self.equilibrium.as_ref().map_err(Clone::clone)
    }

    /// The Maxwell elements `(element index, series spring and damper)`, in file order: each
    /// adds one first-order state to the state space ([`state_space::StateSpace`]).
    pub fn series_elements(&self) -> impl Iterator<Item = (usize, &Series)> + '_ {
        self.elements
            .iter()
            .enumerate()
            .filter_map(|(i, e)| e.series.as_ref().map(|s| (i, s)))
    }

    /// Number of internal first-order states (one per Maxwell element); 0 for a purely
    /// second-order model.
    pub fn n_internal_states(&self) -> usize {
        self.series_elements().count()
    }

    /// The names of the Maxwell elements, for messages of the paths that need a purely
    /// second-order model (`None` when there is none).
    pub fn second_order_only(&self) -> Option<String> {
        let names: Vec<&str> = self
            .series_elements()
            .map(|(i, _)| self.elements[i].name.as_str())
            .collect();
        (!names.is_empty()).then(|| names.join(", "))
    }

    /// The tabulated dynamic-stiffness elements (comma-separated names), for the messages of
    /// the analyses that need a stiffness independent of frequency (modes, the modal frequency
    /// response, the time domain); `None` when there is none.
    pub fn frequency_dependent(&self) -> Option<String> {
        let names: Vec<&str> = self
            .elements
            .iter()
            .filter(|e| e.dynamic.is_some())
            .map(|e| e.name.as_str())
            .collect();
        (!names.is_empty()).then(|| names.join(", "))
    }

    /// Number of DOFs.
    pub fn n_dofs(&self) -> usize {
        self.dofs.len()
    }

    /// DOF names in order.
    pub fn dof_names(&self) -> Vec<String> {
        self.dofs.iter().map(|d| d.name.clone()).collect()
    }

    /// Index of a body by name.
    pub fn body_index(&self, name: &str) -> Option<usize> {
        self.bodies.iter().position(|b| b.name == name)
    }

    /// Index of a DOF by name (`body.dof`).
    pub fn dof_index(&self, name: &str) -> Option<usize> {
        self.dofs.iter().position(|d| d.name == name)
    }

    /// A channel by name.
    pub fn channel(&self, name: &str) -> Option<&Channel> {
        self.channels.iter().find(|c| c.name == name)
    }

    /// True if some element has a nonlinear law; M, C and K are then the linearisation about
    /// the static equilibrium.
    pub fn is_nonlinear(&self) -> bool {
        self.elements.iter().any(|e| !e.law.is_linear())
    }

    /// Index of an element by name.
    pub fn element_index(&self, name: &str) -> Option<usize> {
        self.elements.iter().position(|e| e.name == name)
    }

    /// The parsed description this model was assembled from: edit a clone and assemble it
    /// again with [`Model::from_spec`] (or use [`Model::with_param`]).
    pub fn spec(&self) -> &VehicleSpec {
        &self.spec
    }
}

/// Dense matrix as rows, for serialisation.
pub fn mat_rows(m: &Mat<f64>) -> Vec<Vec<f64>> {
    (0..m.nrows())
        .map(|i| (0..m.ncols()).map(|j| m[(i, j)]).collect())
        .collect()
}
