//! Models constructed in code: [`ModelBuilder`] writes the same [`VehicleSpec`] a model file
//! parses to, then validates and assembles it like a file (so the checks and their messages are
//! the same; the errors carry no source position).

use std::collections::BTreeMap;

use toml::Spanned;

use super::laws::Interpolation;
use super::spec::{
    Axis, BodySpec, ContactSpec, ElementSpec, ModelMeta, Position, StopSpec, VehicleSpec,
};
use super::{Dof, ElementKind, Model, Track};
use crate::diagnostic::ModelError;
use crate::units::{Acceleration, Damping, Force, Inertia, InverseArea, Length, Mass, Stiffness};

fn spanned<T>(v: T) -> Spanned<T> {
    Spanned::new(0..0, v)
}

/// A model built in code, SI units throughout (kg, m, N/m, N·s/m, N, kg·m²).
///
/// Items are added in file order; the methods after [`body`](Self::body),
/// [`contact`](Self::contact) or an element ([`spring`](Self::spring), [`damper`](Self::damper),
/// [`spring_damper`](Self::spring_damper), [`tire`](Self::tire)) set options of the body, contact
/// or element added last. References are written as in a file: `BODY`, `BODY.POINT`,
/// `ground[.NAME]`, `road.CONTACT`. [`build`](Self::build) validates and assembles exactly as
/// [`Model::from_toml`] does.
///
/// ```
/// use jounce::model::{Dof, ModelBuilder};
///
/// // The quarter car of the `quarter-car` preset.
/// let m = ModelBuilder::new("quarter")
///     .body("body", 454.5)
///     .dofs([Dof::Z])
///     .cg([0.0, 0.0, 0.6])
///     .body("wheel", 45.45)
///     .dofs([Dof::Z])
///     .cg([0.0, 0.0, 0.3])
///     .contact("patch", 0.0)
///     .tire("tire", "road.patch", "wheel", 176e3)
///     .spring_damper("susp", "wheel", "body", 22e3, 1897.2717253993956)
///     .build()
///     .unwrap();
/// assert_eq!(m.dof_names(), ["body.z", "wheel.z"]);
/// assert_eq!(m.stiffness()[(1, 1)], 22e3 + 176e3);
///
/// // The same validation as a file: a body nothing holds is refused.
/// let err = ModelBuilder::new("loose")
///     .body("body", 10.0)
///     .dofs([Dof::Z])
///     .build()
///     .unwrap_err();
/// assert_eq!(err.message, "body `body` is not connected to anything");
/// ```
#[derive(Debug, Clone)]
pub struct ModelBuilder {
    spec: VehicleSpec,
    /// The first misuse (an option before anything it could apply to), reported by `build`.
    misuse: Option<ModelError>,
}

impl ModelBuilder {
    /// An empty model with a name.
    pub fn new(name: impl Into<String>) -> ModelBuilder {
        ModelBuilder {
            spec: VehicleSpec {
                model: ModelMeta {
                    name: Some(name.into()),
                    ..ModelMeta::default()
                },
                bodies: Vec::new(),
                ground: Default::default(),
                contacts: Vec::new(),
                elements: Vec::new(),
                joints: Vec::new(),
                nodes: Vec::new(),
            },
            misuse: None,
        }
    }

    /// One-line description.
    pub fn description(mut self, text: impl Into<String>) -> Self {
        self.spec.model.description = Some(text.into());
        self
    }

    /// Where the numbers come from.
    pub fn source(mut self, text: impl Into<String>) -> Self {
        self.spec.model.source = Some(text.into());
        self
    }

    /// Acceleration of gravity, m/s² (default 9.80665).
    pub fn gravity(mut self, g: f64) -> Self {
        self.spec.model.gravity = Some(spanned(Acceleration(g)));
        self
    }

    /// Accept DOFs with no stiffness path to ground.
    pub fn allow_rigid_body_modes(mut self, allow: bool) -> Self {
        self.spec.model.allow_rigid_body_modes = allow;
        self
    }

    /// A fixed point `ground.NAME`, m.
    pub fn ground_point(mut self, name: impl Into<String>, position: [f64; 3]) -> Self {
        self.spec
            .ground
            .points
            .insert(spanned(name.into()), spanned(Position(position)));
        self
    }

    /// A rigid body of `mass` kg (give its DOFs with [`dofs`](Self::dofs)).
    pub fn body(mut self, name: impl Into<String>, mass: f64) -> Self {
        self.spec.bodies.push(BodySpec {
            name: spanned(name.into()),
            description: None,
            mass: Some(spanned(Mass(mass))),
            weight: None,
            ixx: None,
            iyy: None,
            izz: None,
            ixy: None,
            ixz: None,
            iyz: None,
            cg: None,
            dofs: spanned(Vec::new()),
            points: BTreeMap::new(),
        });
        self
    }

    fn last_body(&mut self, what: &str) -> Option<&mut BodySpec> {
        if self.spec.bodies.is_empty() {
            self.misuse(what, "body", "`.body(name, mass)`");
        }
        self.spec.bodies.last_mut()
    }

    fn misuse(&mut self, what: &str, item: &str, call: &str) {
        if self.misuse.is_none() {
            self.misuse = Some(
                ModelError::at(None, format!("`.{what}` has no {item} to apply to"))
                    .with_help(format!("call {call} before `.{what}`")),
            );
        }
    }

    /// The last body's degrees of freedom (any of x, y, z, roll, pitch, yaw).
    pub fn dofs(mut self, dofs: impl IntoIterator<Item = Dof>) -> Self {
        if let Some(b) = self.last_body("dofs") {
            b.dofs = spanned(dofs.into_iter().map(spanned).collect());
        }
        self
    }

    /// The last body's centre of gravity, m (default the origin).
    pub fn cg(mut self, cg: [f64; 3]) -> Self {
        if let Some(b) = self.last_body("cg") {
            b.cg = Some(spanned(Position(cg)));
        }
        self
    }

    /// The last body's moment of inertia about x through the CG, kg·m² (needed for roll).
    pub fn ixx(mut self, value: f64) -> Self {
        if let Some(b) = self.last_body("ixx") {
            b.ixx = Some(spanned(Inertia(value)));
        }
        self
    }

    /// The last body's moment of inertia about y through the CG, kg·m² (needed for pitch).
    pub fn iyy(mut self, value: f64) -> Self {
        if let Some(b) = self.last_body("iyy") {
            b.iyy = Some(spanned(Inertia(value)));
        }
        self
    }

    /// The last body's moment of inertia about z through the CG, kg·m² (needed for yaw).
    pub fn izz(mut self, value: f64) -> Self {
        if let Some(b) = self.last_body("izz") {
            b.izz = Some(spanned(Inertia(value)));
        }
        self
    }

    /// The last body's products of inertia `Ixy, Ixz, Iyz` (∫ x·y dm, …), kg·m².
    pub fn products_of_inertia(mut self, ixy: f64, ixz: f64, iyz: f64) -> Self {
        if let Some(b) = self.last_body("products_of_inertia") {
            b.ixy = Some(spanned(Inertia(ixy)));
            b.ixz = Some(spanned(Inertia(ixz)));
            b.iyz = Some(spanned(Inertia(iyz)));
        }
        self
    }

    /// A named point `BODY.NAME` on the last body (absolute position, m).
    pub fn point(mut self, name: impl Into<String>, position: [f64; 3]) -> Self {
        if let Some(b) = self.last_body("point") {
            b.points
                .insert(spanned(name.into()), spanned(Position(position)));
        }
        self
    }

    /// A road contact `road.NAME` at longitudinal position `x`, m (on the centreline unless
    /// [`lateral`](Self::lateral) moves it).
    pub fn contact(mut self, name: impl Into<String>, x: f64) -> Self {
        self.spec.contacts.push(ContactSpec {
            name: spanned(name.into()),
            x: spanned(Length(x)),
            y: Length(0.0),
            track: None,
            description: None,
        });
        self
    }

    fn last_contact(&mut self, what: &str) -> Option<&mut ContactSpec> {
        if self.spec.contacts.is_empty() {
            self.misuse(what, "contact", "`.contact(name, x)`");
        }
        self.spec.contacts.last_mut()
    }

    /// The last contact's lateral position `y`, m (positive to the left; sets its track).
    pub fn lateral(mut self, y: f64) -> Self {
        if let Some(c) = self.last_contact("lateral") {
            c.y = Length(y);
        }
        self
    }

    /// The last contact's wheel track (default from the sign of `y`).
    pub fn track(mut self, track: Track) -> Self {
        if let Some(c) = self.last_contact("track") {
            c.track = Some(track);
        }
        self
    }

    fn element(
        mut self,
        kind: ElementKind,
        name: String,
        from: String,
        to: String,
        stiffness: Option<f64>,
        damping: Option<f64>,
    ) -> Self {
        self.spec.elements.push(ElementSpec {
            name: spanned(name),
            kind: spanned(kind),
            from: Some(spanned(from)),
            to: Some(spanned(to)),
            body: None,
            left: None,
            right: None,
            terms: None,
            inertance: None,
            axis: None,
            stiffness: stiffness.map(|k| spanned(Stiffness(k).into())),
            damping: damping.map(|c| spanned(Damping(c).into())),
            rebound_damping: None,
            preload: None,
            cubic: None,
            spring_table: None,
            damper_table: None,
            interpolation: None,
            bump_stop: None,
            rebound_stop: None,
            lift_off: false,
            dynamic_table: None,
            fit: None,
            description: None,
        });
        self
    }

    /// A linear spring of `stiffness` N/m from `from` to `to`.
    pub fn spring(
        self,
        name: impl Into<String>,
        from: impl Into<String>,
        to: impl Into<String>,
        stiffness: f64,
    ) -> Self {
        let (name, from, to) = (name.into(), from.into(), to.into());
        self.element(ElementKind::Spring, name, from, to, Some(stiffness), None)
    }

    /// A viscous damper of `damping` N·s/m.
    pub fn damper(
        self,
        name: impl Into<String>,
        from: impl Into<String>,
        to: impl Into<String>,
        damping: f64,
    ) -> Self {
        let (name, from, to) = (name.into(), from.into(), to.into());
        self.element(ElementKind::Damper, name, from, to, None, Some(damping))
    }

    /// A spring and damper in parallel.
    pub fn spring_damper(
        self,
        name: impl Into<String>,
        from: impl Into<String>,
        to: impl Into<String>,
        stiffness: f64,
        damping: f64,
    ) -> Self {
        let (name, from, to) = (name.into(), from.into(), to.into());
        let kind = ElementKind::SpringDamper;
        self.element(kind, name, from, to, Some(stiffness), Some(damping))
    }

    /// A tyre of `stiffness` N/m (one end on `road.CONTACT` or ground; add
    /// [`damping`](Self::damping) or [`lift_off`](Self::lift_off) if wanted).
    pub fn tire(
        self,
        name: impl Into<String>,
        from: impl Into<String>,
        to: impl Into<String>,
        stiffness: f64,
    ) -> Self {
        let (name, from, to) = (name.into(), from.into(), to.into());
        self.element(ElementKind::Tire, name, from, to, Some(stiffness), None)
    }

    fn last_element(&mut self, what: &str) -> Option<&mut ElementSpec> {
        if self.spec.elements.is_empty() {
            self.misuse(
                what,
                "element",
                "`.spring`, `.damper`, `.spring_damper` or `.tire`",
            );
        }
        self.spec.elements.last_mut()
    }

    /// The last element's viscous damping, N·s/m (the bump rate if a rebound rate is given).
    pub fn damping(mut self, c: f64) -> Self {
        if let Some(e) = self.last_element("damping") {
            e.damping = Some(spanned(Damping(c).into()));
        }
        self
    }

    /// The last element's rebound damping, N·s/m (a two-rate damper).
    pub fn rebound_damping(mut self, c: f64) -> Self {
        if let Some(e) = self.last_element("rebound_damping") {
            e.rebound_damping = Some(spanned(Damping(c)));
        }
        self
    }

    /// The last element's direction of action (normalised; default z).
    pub fn axis(mut self, axis: [f64; 3]) -> Self {
        if let Some(e) = self.last_element("axis") {
            e.axis = Some(spanned(Axis(axis)));
        }
        self
    }

    /// The last element's force at zero deflection, N (compression positive).
    pub fn preload(mut self, force: f64) -> Self {
        if let Some(e) = self.last_element("preload") {
            e.preload = Some(spanned(Force(force)));
        }
        self
    }

    /// The last element's cubic coefficient ε, 1/m²: `F = k·(δ + ε·δ³)` (negative softens).
    pub fn cubic(mut self, epsilon: f64) -> Self {
        if let Some(e) = self.last_element("cubic") {
            e.cubic = Some(spanned(InverseArea(epsilon)));
        }
        self
    }

    /// The last element's force–deflection table `[(δ m, F N), …]` across zero; replaces its
    /// stiffness.
    pub fn spring_table(mut self, points: &[(f64, f64)]) -> Self {
        if let Some(e) = self.last_element("spring_table") {
            e.stiffness = None;
            e.spring_table = Some(spanned(table(points)));
        }
        self
    }

    /// The last element's force–velocity table `[(δ̇ m/s, F N), …]` across zero; replaces its
    /// damping.
    pub fn damper_table(mut self, points: &[(f64, f64)]) -> Self {
        if let Some(e) = self.last_element("damper_table") {
            e.damping = None;
            e.damper_table = Some(spanned(table(points)));
        }
        self
    }

    /// The interpolation of the last element's tables (default monotone).
    pub fn interpolation(mut self, interpolation: Interpolation) -> Self {
        if let Some(e) = self.last_element("interpolation") {
            e.interpolation = Some(spanned(interpolation));
        }
        self
    }

    /// A stop on the last element: `stiffness` N/m once the compression exceeds `gap` m.
    pub fn bump_stop(mut self, gap: f64, stiffness: f64) -> Self {
        if let Some(e) = self.last_element("bump_stop") {
            e.bump_stop = Some(spanned(stop(gap, stiffness)));
        }
        self
    }

    /// A stop on the last element: `stiffness` N/m once the extension exceeds `gap` m.
    pub fn rebound_stop(mut self, gap: f64, stiffness: f64) -> Self {
        if let Some(e) = self.last_element("rebound_stop") {
            e.rebound_stop = Some(spanned(stop(gap, stiffness)));
        }
        self
    }

    /// The last element pushes but never pulls (a tyre lifting off the road).
    pub fn lift_off(mut self) -> Self {
        if let Some(e) = self.last_element("lift_off") {
            e.lift_off = true;
        }
        self
    }

    /// The description as built (what a model file would parse to).
    pub fn spec(self) -> Result<VehicleSpec, ModelError> {
        match self.misuse {
            Some(e) => Err(e),
            None => Ok(self.spec),
        }
    }

    /// Validate and assemble, as [`Model::from_spec`] does for a file.
    pub fn build(self) -> Result<Model, ModelError> {
        let spec = self.spec()?;
        Model::from_spec(&spec).map_err(|mut e| {
            // Spans point into source text, and there is none.
            e.span = None;
            e
        })
    }
}

fn table(points: &[(f64, f64)]) -> toml::Value {
    toml::Value::Array(
        points
            .iter()
            .map(|&(x, f)| toml::Value::Array(vec![toml::Value::Float(x), toml::Value::Float(f)]))
            .collect(),
    )
}

fn stop(gap: f64, stiffness: f64) -> StopSpec {
    StopSpec {
        gap: Length(gap),
        stiffness: Stiffness(stiffness),
    }
}

/// A chain of `n` bodies in series on one tyre (W6's model family): masses, stiffnesses and
/// dampings varied in a fixed pattern so that the damping is not proportional; `c` scales the
/// dampings (N·s/m). For the library's own tests of large sparse models.
#[cfg(test)]
pub(crate) fn test_chain(n: usize, c: f64) -> super::Model {
    chain_of(
        &format!("chain-{n}"),
        n,
        |i| 50.0 * (1.0 + 0.1 * ((i * 7) % 11) as f64 / 11.0),
        |b| b.tire("tire", "road.patch", "b0", 2e5),
        |i| {
            let k = 1e5 * (1.0 + 0.1 * ((i * 5) % 13) as f64 / 13.0);
            (k, c * (1.0 + 0.5 * ((i * 3) % 7) as f64 / 7.0))
        },
    )
}

/// A chain of `n` one-DOF (z) bodies `b0` … of masses `mass(i)`, `b0` joined to the contact
/// `patch` by `ground`, body `i` to body `i − 1` by a spring–damper of `link(i)` = (k, c).
#[cfg(test)]
pub(crate) fn chain_of(
    name: &str,
    n: usize,
    mass: impl Fn(usize) -> f64,
    ground: impl FnOnce(ModelBuilder) -> ModelBuilder,
    link: impl Fn(usize) -> (f64, f64),
) -> super::Model {
    use super::Dof;
    let mut b = ModelBuilder::new(name);
    for i in 0..n {
        b = b
            .body(format!("b{i}"), mass(i))
            .dofs([Dof::Z])
            .cg([0.0, 0.0, 0.3 + 0.01 * i as f64]);
    }
    b = ground(b.contact("patch", 0.0));
    for i in 1..n {
        let (k, c) = link(i);
        b = b.spring_damper(
            format!("s{i}"),
            format!("b{}", i - 1),
            format!("b{i}"),
            k,
            c,
        );
    }
    b.build().expect("the test chain is a valid model")
}
