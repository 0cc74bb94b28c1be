//! The powertrain on mounts (seed S2's engine design rules): [`Powertrain::mount`] adds the
//! engine/transmission as a rigid body (vertical and roll DOFs) on two mounts to a model.
//!
//! S2: the mount system's roll resonance is put below the lowest firing frequency (≤ 10 Hz for
//! a four-cylinder engine idling at 20 Hz), so the firing torque is absorbed by the engine's
//! inertia instead of reaching the body; its vertical resonance is put near front wheel hop
//! (12–15 Hz) so the powertrain acts as a vibration absorber against body shake.
//!
//! Layout: two mounts (spring-dampers along z, `NAME_mount_l` and `NAME_mount_r`) at
//! `y = y_cg ± d` under the powertrain's CG, each carrying half the vertical rate `k_z` and
//! damping `c_z`, with `d = √(k_roll/k_z)` so the pair's roll rate is `2·(k_z/2)·d² = k_roll`
//! (its roll damping follows as `c_z·d²`). The host ends are points added to the host body (or
//! to ground). The torque the mounts pass to the host is `(F_l − F_r)·d` with the mount force
//! channels `NAME_mount_l.force` and `NAME_mount_r.force`.
//!
//! ```
//! use jounce::excitation::powertrain::Powertrain;
//! let car = jounce::model::presets::load("full-car-7dof").unwrap().unwrap();
//! let p: Powertrain = "on=body,mass=150kg,ixx=8kg·m²,fz=12Hz,froll=10Hz,zeta=0.1,at=1.0/0/0.1"
//!     .parse()
//!     .unwrap();
//! let m = p.mount(&car).unwrap();
//! assert!(m.body_index("powertrain").is_some());
//! assert_eq!(m.n_dofs(), car.n_dofs() + 2);
//! ```

use std::f64::consts::PI;
use std::str::FromStr;

use toml::Spanned;

use crate::diagnostic::{InvalidInput, ModelError};
use crate::model::spec::Position;
use crate::model::{Dof, Model, ModelBuilder};
use crate::units::{parse_quantity, Dimension, Mass};

/// A powertrain to put on mounts.
#[derive(Debug, Clone, PartialEq)]
pub struct Powertrain {
    /// Name of the new body (default `powertrain`).
    pub name: String,
    /// The body that carries the mounts (`ground` for a rigid support).
    pub on: String,
    /// Powertrain mass, kg.
    pub mass: f64,
    /// Roll inertia about x through its CG, kg·m² (0: no roll DOF, vertical only).
    pub ixx: f64,
    /// CG position, m.
    pub at: [f64; 3],
    /// Total vertical mount rate, N/m.
    pub vertical_rate: f64,
    /// Roll rate of the mount pair, N·m/rad.
    pub roll_rate: f64,
    /// Total vertical mount damping, N·s/m.
    pub vertical_damping: f64,
    /// Take the powertrain's mass out of the host body (the total mass stays the same, so the
    /// mounted car compares with the car whose powertrain is rigidly part of the body).
    pub split: bool,
}

impl Default for Powertrain {
    fn default() -> Self {
        Powertrain {
            name: "powertrain".into(),
            on: "body".into(),
            mass: 150.0,
            ixx: 8.0,
            at: [0.0; 3],
            vertical_rate: 150.0 * (2.0 * PI * 12.0f64).powi(2),
            roll_rate: 8.0 * (2.0 * PI * 10.0f64).powi(2),
            vertical_damping: 2.0 * 0.1 * (150.0 * 150.0 * (2.0 * PI * 12.0f64).powi(2)).sqrt(),
            split: true,
        }
    }
}

const HELP: &str = "powertrain: on=BODY|ground,mass=150kg[,ixx=8kg·m²][,at=X/Y/Z (m)]\
[,kz=N/m | fz=Hz][,kroll=N·m/rad | froll=Hz][,cz=N·s/m | zeta=0.1][,split=yes|no][,name=powertrain]; \
fz and froll are the mount frequencies on a rigid support: kz = m·(2π·fz)², kroll = ixx·(2π·froll)²; \
zeta gives cz = 2·zeta·√(kz·m)";

fn bad(key: &str, msg: impl Into<String>) -> InvalidInput {
    InvalidInput::new(format!("powertrain.{key}"), msg).with_help(HELP)
}

fn positive(key: &str, x: f64) -> std::result::Result<f64, InvalidInput> {
    if x.is_finite() && x > 0.0 {
        Ok(x)
    } else {
        Err(bad(key, format!("must be positive, got {x}")))
    }
}

fn non_negative(key: &str, x: f64) -> std::result::Result<f64, InvalidInput> {
    if x.is_finite() && x >= 0.0 {
        Ok(x)
    } else {
        Err(bad(key, format!("must be zero or positive, got {x}")))
    }
}

fn number(key: &str, v: &str) -> std::result::Result<f64, InvalidInput> {
    v.trim()
        .parse::<f64>()
        .ok()
        .filter(|x| x.is_finite())
        .ok_or_else(|| bad(key, format!("`{v}` is not a number")))
}

fn quantity(key: &str, v: &str, dim: Dimension) -> std::result::Result<f64, InvalidInput> {
    parse_quantity(v, dim).map_err(|e| bad(key, format!("`{v}`: {e}")))
}

/// A frequency: `12Hz` or a bare number (Hz).
fn hertz(key: &str, v: &str) -> std::result::Result<f64, InvalidInput> {
    let v = v.trim();
    positive(key, number(key, v.strip_suffix("Hz").unwrap_or(v))?)
}

/// A rotational rate: `1000N·m/rad`, `1000Nm/rad` or a bare number (N·m/rad).
fn roll_rate(key: &str, v: &str) -> std::result::Result<f64, InvalidInput> {
    let v = v.trim();
    for (suffix, f) in [
        ("kN·m/rad", 1e3),
        ("kNm/rad", 1e3),
        ("N·m/rad", 1.0),
        ("Nm/rad", 1.0),
    ] {
        if let Some(n) = v.strip_suffix(suffix) {
            return positive(key, number(key, n)? * f);
        }
    }
    positive(key, number(key, v)?)
}

impl FromStr for Powertrain {
    type Err = InvalidInput;

    /// `on=BODY,mass=150kg[,ixx=8kg·m²][,at=X/Y/Z][,kz=|fz=][,kroll=|froll=][,cz=|zeta=]
    /// [,split=yes|no][,name=]` (an optional leading `powertrain:` is accepted). Defaults: the
    /// vertical mount at 12 Hz, roll at 10 Hz, ζ = 0.1, split = yes.
    fn from_str(s: &str) -> std::result::Result<Powertrain, InvalidInput> {
        let body = s.trim();
        let body = body.strip_prefix("powertrain:").unwrap_or(body);
        let mut pairs: Vec<(&str, &str)> = Vec::new();
        for part in body.split(',').filter(|p| !p.trim().is_empty()) {
            let (k, v) = part
                .split_once('=')
                .ok_or_else(|| bad("spec", format!("`{part}` is not KEY=VALUE")))?;
            let k = k.trim();
            if pairs.iter().any(|(p, _)| *p == k) {
                return Err(bad(k, "given twice"));
            }
            const KEYS: [&str; 12] = [
                "on", "mass", "ixx", "at", "kz", "fz", "kroll", "froll", "cz", "zeta", "split",
                "name",
            ];
            if !KEYS.contains(&k) {
                return Err(bad(k, format!("no key `{k}`")));
            }
            pairs.push((k, v.trim()));
        }
        let get = |k: &str| pairs.iter().find(|(p, _)| *p == k).map(|(_, v)| *v);
        let both = |a: &str, b: &str| -> std::result::Result<(), InvalidInput> {
            if get(a).is_some() && get(b).is_some() {
                Err(bad(a, format!("give `{a}=` or `{b}=`, not both")))
            } else {
                Ok(())
            }
        };
        both("kz", "fz")?;
        both("kroll", "froll")?;
        both("cz", "zeta")?;
        let d = Powertrain::default();
        let on = get("on")
            .ok_or_else(|| bad("on", "needs `on=` (the body that carries the mounts)"))?
            .to_string();
        let mass = positive(
            "mass",
            quantity(
                "mass",
                get("mass").ok_or_else(|| bad("mass", "needs `mass=`"))?,
                Dimension::Mass,
            )?,
        )?;
        let ixx = match get("ixx") {
            Some(v) => non_negative("ixx", quantity("ixx", v, Dimension::Inertia)?)?,
            None => d.ixx,
        };
        let at = match get("at") {
            Some(v) => {
                let xs: Vec<&str> = v.split('/').collect();
                if xs.len() != 3 {
                    return Err(bad("at", format!("`{v}`: write X/Y/Z, e.g. 1.0/0/0.2")));
                }
                let mut p = [0.0; 3];
                for (pi, x) in p.iter_mut().zip(xs) {
                    *pi = quantity("at", x, Dimension::Length)?;
                }
                p
            }
            None => d.at,
        };
        let vertical_rate = match (get("kz"), get("fz")) {
            (Some(v), _) => positive("kz", quantity("kz", v, Dimension::Stiffness)?)?,
            (None, Some(f)) => mass * (2.0 * PI * hertz("fz", f)?).powi(2),
            (None, None) => mass * (2.0 * PI * 12.0f64).powi(2),
        };
        let roll_rate = match (get("kroll"), get("froll")) {
            (Some(v), _) => self::roll_rate("kroll", v)?,
            (None, Some(f)) => ixx * (2.0 * PI * hertz("froll", f)?).powi(2),
            (None, None) => ixx * (2.0 * PI * 10.0f64).powi(2),
        };
        if ixx > 0.0 && roll_rate <= 0.0 {
            return Err(bad(
                "kroll",
                "a powertrain with roll inertia needs a roll rate",
            ));
        }
        let vertical_damping = match (get("cz"), get("zeta")) {
            (Some(v), _) => non_negative("cz", quantity("cz", v, Dimension::Damping)?)?,
            (None, Some(z)) => {
                2.0 * non_negative("zeta", number("zeta", z)?)? * (vertical_rate * mass).sqrt()
            }
            (None, None) => 2.0 * 0.1 * (vertical_rate * mass).sqrt(),
        };
        let split = match get("split") {
            None | Some("yes") | Some("true") => true,
            Some("no") | Some("false") => false,
            Some(v) => return Err(bad("split", format!("`{v}`: use yes or no"))),
        };
        Ok(Powertrain {
            name: get("name").unwrap_or("powertrain").to_string(),
            on,
            mass,
            ixx,
            at,
            vertical_rate,
            roll_rate,
            vertical_damping,
            split,
        })
    }
}

impl Powertrain {
    /// Half the spacing of the two mounts, m: `√(k_roll/k_z)` (0 without roll).
    pub fn lever(&self) -> f64 {
        if self.ixx > 0.0 {
            (self.roll_rate / self.vertical_rate).sqrt()
        } else {
            0.0
        }
    }

    /// Names of the two mount elements (left at `+d`, right at `−d`).
    pub fn mount_names(&self) -> [String; 2] {
        [
            format!("{}_mount_l", self.name),
            format!("{}_mount_r", self.name),
        ]
    }

    /// `model` with the powertrain added on its mounts (see the module documentation).
    pub fn mount(&self, model: &Model) -> Result<Model, InvalidInput> {
        let check = |field: &str, x: f64, zero_ok: bool| -> Result<(), InvalidInput> {
            if x.is_finite() && (x > 0.0 || (zero_ok && x == 0.0)) {
                Ok(())
            } else {
                Err(InvalidInput::new(
                    format!("powertrain.{field}"),
                    format!("must be {}, got {x}", if zero_ok { "≥ 0" } else { "> 0" }),
                )
                .with_help(HELP))
            }
        };
        check("mass", self.mass, false)?;
        check("ixx", self.ixx, true)?;
        check("vertical_rate", self.vertical_rate, false)?;
        check("vertical_damping", self.vertical_damping, true)?;
        if self.ixx > 0.0 {
            check("roll_rate", self.roll_rate, false)?;
        }
        if self.at.iter().any(|x| !x.is_finite()) {
            return Err(InvalidInput::new(
                "powertrain.at",
                "the position must be finite",
            ));
        }
        if model.body_index(&self.name).is_some() {
            return Err(InvalidInput::new(
                "powertrain.name",
                format!(
                    "model `{}` already has a body `{}`",
                    model.name(),
                    self.name
                ),
            )
            .with_help("choose another name with name="));
        }
        let mut spec = model.spec().clone();
        let d = self.lever();
        let [a, b, c] = self.at;
        let points = [("l", [a, b + d, c]), ("r", [a, b - d, c])];
        // Host attachment points.
        let host_ref = |side: &str| format!("{}.{}_{side}", self.on, self.name);
        if self.on == "ground" {
            for (side, p) in points {
                spec.ground.points.insert(
                    Spanned::new(0..0, format!("{}_{side}", self.name)),
                    Spanned::new(0..0, Position(p)),
                );
            }
        } else {
            let host = spec
                .bodies
                .iter_mut()
                .find(|h| *h.name.get_ref() == self.on)
                .ok_or_else(|| {
                    InvalidInput::new(
                        "powertrain.on",
                        format!("model `{}` has no body `{}`", model.name(), self.on),
                    )
                    .with_help(format!("bodies: {}, or ground", model.body_names()))
                })?;
            if self.split {
                let m = host.mass.as_ref().map(|m| m.get_ref().0).ok_or_else(|| {
                    InvalidInput::new(
                        "powertrain.split",
                        format!("body `{}` is given by weight, not mass", self.on),
                    )
                    .with_help("give the host's mass, or split=no")
                })?;
                if m <= self.mass {
                    return Err(InvalidInput::new(
                        "powertrain.mass",
                        format!(
                            "{} kg is not less than body `{}`'s {m} kg it is taken from",
                            self.mass, self.on
                        ),
                    )
                    .with_help("a lighter powertrain, or split=no"));
                }
                host.mass = Some(Spanned::new(0..0, Mass(m - self.mass)));
            }
            for (side, p) in points {
                host.points.insert(
                    Spanned::new(0..0, format!("{}_{side}", self.name)),
                    Spanned::new(0..0, Position(p)),
                );
            }
        }
        let [ml, mr] = self.mount_names();
        let dofs: Vec<Dof> = if self.ixx > 0.0 {
            vec![Dof::Z, Dof::Roll]
        } else {
            vec![Dof::Z]
        };
        let mut extra = ModelBuilder::new("powertrain")
            .body(self.name.clone(), self.mass)
            .dofs(dofs)
            .cg(self.at);
        if self.ixx > 0.0 {
            extra = extra.ixx(self.ixx);
        }
        let extra = extra
            .point("l", points[0].1)
            .point("r", points[1].1)
            .spring_damper(
                ml,
                host_ref("l"),
                format!("{}.l", self.name),
                self.vertical_rate / 2.0,
                self.vertical_damping / 2.0,
            )
            .spring_damper(
                mr,
                host_ref("r"),
                format!("{}.r", self.name),
                self.vertical_rate / 2.0,
                self.vertical_damping / 2.0,
            )
            .spec()
            .map_err(invalid_model)?;
        spec.bodies.extend(extra.bodies);
        spec.elements.extend(extra.elements);
        Model::from_spec(&spec).map_err(invalid_model)
    }
}

/// A model the mounting made invalid, as an input error of the powertrain.
fn invalid_model(e: ModelError) -> InvalidInput {
    let i = InvalidInput::new(
        "powertrain",
        format!(
            "the model with the powertrain mounted is invalid: {}",
            e.message
        ),
    );
    match e.help {
        Some(h) => i.with_help(h),
        None => i,
    }
}
