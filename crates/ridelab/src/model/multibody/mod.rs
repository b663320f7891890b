//! Any vehicle as lumped parameters: rigid bodies, springs, anti-roll bars, road contacts,
//! actuators and sensors (the `multibody` model file), assembled by small-motion theory into the
//! second-order form M, C, K, K_i, C_i (`assemble`). Value rules live in `check`, the JSON shapes
//! that are "a string or an object" in `shape`; presets built on this are `model::full_car`,
//! `model::half_car` and `model::quarter_car`. Theory: `multibody.md` in the repository notes.

mod assemble;
mod check;
mod shape;

use serde::{Deserialize, Serialize};

pub use assemble::{Assembled, RoadSite, TrackLayout};
pub use shape::{Axis, End, Rotation, Track};

/// The six small motions of a rigid body about its centre of gravity (ISO 8855: x forward,
/// y left, z up; roll about +x = right side down, pitch about +y = nose down, yaw about +z).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Dof {
    /// Translation along x, m.
    Surge,
    /// Translation along y, m.
    Sway,
    /// Translation along z, m.
    Heave,
    /// Rotation about x, rad.
    Roll,
    /// Rotation about y, rad.
    Pitch,
    /// Rotation about z, rad.
    Yaw,
}

impl Dof {
    /// All six, in the order of a body's motion vector [u_x, u_y, u_z, θ_x, θ_y, θ_z].
    pub const ALL: [Dof; 6] = [
        Dof::Surge,
        Dof::Sway,
        Dof::Heave,
        Dof::Roll,
        Dof::Pitch,
        Dof::Yaw,
    ];

    /// Its place in the body's motion vector.
    pub fn index(self) -> usize {
        self as usize
    }

    /// The name used in files and output names (`heave`).
    pub fn name(self) -> &'static str {
        ["surge", "sway", "heave", "roll", "pitch", "yaw"][self.index()]
    }

    /// True for roll, pitch and yaw.
    pub fn is_rotation(self) -> bool {
        self.index() >= 3
    }
}

/// A lumped-parameter vehicle: the `multibody` object of a model file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Multibody {
    /// Rigid bodies with the motions they are free to make.
    pub bodies: Vec<Body>,
    /// Linear springs and dampers between two points (or about an axis, torsional).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub springs: Vec<Spring>,
    /// Springs on the difference of two springs' deflections (force k (δ_left − δ_right)).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub anti_roll_bars: Vec<AntiRollBar>,
    /// Spring-dampers between a body point and the road under it.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub contacts: Vec<Contact>,
    /// Force (or moment) inputs between two points.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub actuators: Vec<Actuator>,
    /// Named outputs, after the default ones.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub outputs: Vec<OutputSpec>,
    /// Whether every DOF, spring and contact gets its default outputs (default true).
    #[serde(default = "yes", skip_serializing_if = "is_true")]
    pub default_outputs: bool,
}

fn yes() -> bool {
    true
}

fn is_true(b: &bool) -> bool {
    *b
}

/// A rigid body.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Body {
    /// Its name (unique; output names start with it).
    pub name: String,
    /// Mass, kg.
    pub mass_kg: f64,
    /// Centre of gravity, m (x forward, y left, z up; default the origin).
    #[serde(default)]
    pub cg_m: [f64; 3],
    /// Moments (and products) of inertia about the cg; needed for each rotation in `dofs`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub inertia_kg_m2: Option<Inertia>,
    /// The motions it is free to make; the others are held.
    pub dofs: Vec<Dof>,
}

/// Inertia about the cg: principal moments about x, y, z, or the whole tensor.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Inertia {
    /// I_xx, kg m².
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub roll: Option<f64>,
    /// I_yy, kg m².
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pitch: Option<f64>,
    /// I_zz, kg m².
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub yaw: Option<f64>,
    /// The tensor as it enters T = ½ ωᵀ I ω (off-diagonals are minus the products of inertia).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tensor: Option<[[f64; 3]; 3]>,
}

/// A linear spring and damper acting along `axis` between two points, or torsional about a
/// body axis (`"axis": "roll"`: N m/rad and N m s/rad).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Spring {
    /// Its name.
    pub name: String,
    /// The first end; deflection δ = nᵀ(u_from − u_to), + = `from` moved along +axis.
    pub from: End,
    /// The second end, or `"ground"`.
    pub to: End,
    /// Unit direction (default z, `[0, 0, 1]`) or a rotation axis name.
    #[serde(default = "Axis::z")]
    pub axis: Axis,
    /// N/m (N m/rad when torsional).
    pub stiffness_n_per_m: f64,
    /// N s/m (N m s/rad when torsional); default 0.
    #[serde(default)]
    pub damping_n_s_per_m: f64,
}

/// An anti-roll bar: a spring on the difference of two springs' deflections.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AntiRollBar {
    /// Its name.
    pub name: String,
    /// The left spring's name.
    pub left: String,
    /// The right spring's name.
    pub right: String,
    /// k in force = k (δ_left − δ_right), N/m.
    pub stiffness_n_per_m: f64,
}

/// A tyre (or any road contact): a spring-damper along z between a body point and the road
/// displacement input `input` under it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Contact {
    /// Its name.
    pub name: String,
    /// The body it holds.
    pub body: String,
    /// Where, m (default the body's cg).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub at_m: Option<[f64; 3]>,
    /// The road displacement input (m); contacts may share one.
    pub input: String,
    /// Which track of the road: `left`, `right` or a lateral position in m (default: the
    /// point's y, left when y > 0, right when y < 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub track: Option<Track>,
    /// N/m.
    pub stiffness_n_per_m: f64,
    /// N s/m, default 0.
    #[serde(default)]
    pub damping_n_s_per_m: f64,
}

/// A force input between two points along an axis (a moment about a rotation axis); the
/// input is named after it, in N (N m). + pushes `from` along +axis and `to` the other way.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Actuator {
    /// Its name, which is also the input's name.
    pub name: String,
    /// The end it pushes along +axis.
    pub from: End,
    /// The end it reacts on, or `"ground"`.
    pub to: End,
    /// Unit direction (default z) or a rotation axis name.
    #[serde(default = "Axis::z")]
    pub axis: Axis,
}

/// What an output measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum OutputKind {
    /// A body point's displacement along an axis, m.
    Displacement,
    /// Its velocity, m/s.
    Velocity,
    /// Its acceleration, m/s².
    Acceleration,
    /// A body's rotation about roll, pitch or yaw, rad.
    Angle,
    /// Its rate, rad/s.
    AngularVelocity,
    /// Its acceleration, rad/s².
    AngularAcceleration,
    /// A spring's or contact's deflection, m.
    Deflection,
    /// Its rate, m/s.
    DeflectionRate,
    /// A spring's force (+ = extended, tension) or a contact's load (+ = more load), N.
    Force,
}

/// A named output of a multibody model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputSpec {
    /// Its name (unique among all outputs, the default ones included).
    pub name: String,
    /// What it measures.
    pub kind: OutputKind,
    /// The body (point and angle kinds).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub body: Option<String>,
    /// The point, m (point kinds; default the body's cg).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub at_m: Option<[f64; 3]>,
    /// The direction (point kinds, default z) or rotation (angle kinds).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub axis: Option<Axis>,
    /// The spring (deflection and force kinds).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub spring: Option<String>,
    /// The contact (deflection and force kinds).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub contact: Option<String>,
    /// One line saying what it is (default: from the kind).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
}

/// The most DOFs a model may have: every solver is dense, so a 1 MB file of bodies must not
/// become a matrix of gigabytes.
pub const MAX_DOFS: usize = 120;

impl Multibody {
    /// Every value and reference checked; errors name `file`, the field path, the value and the
    /// rule, and a free rigid-body mode names the body and DOF.
    pub fn validate(&self, file: &str) -> crate::error::Result<()> {
        self.assemble(file).map(|_| ())
    }

    /// Validates, then assembles the second-order form.
    pub fn assemble(&self, file: &str) -> crate::error::Result<Assembled> {
        check::check(self, file)?;
        let a = self.assemble_unchecked(file)?;
        check::check_held(self, &a, file)?;
        Ok(a)
    }

    /// Assembles a model built in code whose values are trusted (a preset assembles its own
    /// validated fields; the rules were checked on the preset's keys).
    pub(crate) fn assemble_trusted(&self) -> Assembled {
        self.assemble_unchecked(crate::model::file::BUILT_IN_CODE)
            .expect("a preset has at least one DOF")
    }

    /// Every numeric field as (dotted path under `multibody`, value), bodies and springs by name
    /// (`bodies.chassis.mass_kg`, `springs.susp_fl.stiffness_n_per_m`): the keys a sweep varies.
    pub fn numeric_keys(&self) -> Vec<(String, f64)> {
        let mut v = Vec::new();
        for b in &self.bodies {
            v.push((format!("bodies.{}.mass_kg", b.name), b.mass_kg));
            if let Some(i) = &b.inertia_kg_m2 {
                for (k, x) in [("roll", i.roll), ("pitch", i.pitch), ("yaw", i.yaw)] {
                    if let Some(x) = x {
                        v.push((format!("bodies.{}.inertia_kg_m2.{k}", b.name), x));
                    }
                }
            }
        }
        for s in &self.springs {
            v.push((
                format!("springs.{}.stiffness_n_per_m", s.name),
                s.stiffness_n_per_m,
            ));
            v.push((
                format!("springs.{}.damping_n_s_per_m", s.name),
                s.damping_n_s_per_m,
            ));
        }
        for r in &self.anti_roll_bars {
            v.push((
                format!("anti_roll_bars.{}.stiffness_n_per_m", r.name),
                r.stiffness_n_per_m,
            ));
        }
        for c in &self.contacts {
            v.push((
                format!("contacts.{}.stiffness_n_per_m", c.name),
                c.stiffness_n_per_m,
            ));
            v.push((
                format!("contacts.{}.damping_n_s_per_m", c.name),
                c.damping_n_s_per_m,
            ));
        }
        v
    }

    /// Sets a numeric field named as in [`Multibody::numeric_keys`]; false when no such key.
    pub fn set_numeric(&mut self, key: &str, value: f64) -> bool {
        let parts: Vec<&str> = key.split('.').collect();
        match parts.as_slice() {
            ["bodies", name, "mass_kg"] => {
                if let Some(b) = self.bodies.iter_mut().find(|b| b.name == *name) {
                    b.mass_kg = value;
                    return true;
                }
            }
            ["bodies", name, "inertia_kg_m2", axis] => {
                if let Some(b) = self.bodies.iter_mut().find(|b| b.name == *name) {
                    let i = b.inertia_kg_m2.get_or_insert_with(Inertia::default);
                    let slot = match *axis {
                        "roll" => &mut i.roll,
                        "pitch" => &mut i.pitch,
                        "yaw" => &mut i.yaw,
                        _ => return false,
                    };
                    *slot = Some(value);
                    return true;
                }
            }
            ["springs", name, field] => {
                if let Some(s) = self.springs.iter_mut().find(|s| s.name == *name) {
                    match *field {
                        "stiffness_n_per_m" => s.stiffness_n_per_m = value,
                        "damping_n_s_per_m" => s.damping_n_s_per_m = value,
                        _ => return false,
                    }
                    return true;
                }
            }
            ["anti_roll_bars", name, "stiffness_n_per_m"] => {
                if let Some(r) = self.anti_roll_bars.iter_mut().find(|r| r.name == *name) {
                    r.stiffness_n_per_m = value;
                    return true;
                }
            }
            ["contacts", name, field] => {
                if let Some(c) = self.contacts.iter_mut().find(|c| c.name == *name) {
                    match *field {
                        "stiffness_n_per_m" => c.stiffness_n_per_m = value,
                        "damping_n_s_per_m" => c.damping_n_s_per_m = value,
                        _ => return false,
                    }
                    return true;
                }
            }
            _ => {}
        }
        false
    }

    /// The same vehicle with every damper removed (springs, contacts).
    pub fn without_damping(&self) -> Multibody {
        let mut m = self.clone();
        m.springs.iter_mut().for_each(|s| s.damping_n_s_per_m = 0.0);
        m.contacts
            .iter_mut()
            .for_each(|c| c.damping_n_s_per_m = 0.0);
        m
    }
}

/// Constructors for presets written in code.
impl OutputSpec {
    fn base(name: &str, kind: OutputKind, description: &str) -> OutputSpec {
        OutputSpec {
            name: name.to_string(),
            kind,
            body: None,
            at_m: None,
            axis: None,
            spring: None,
            contact: None,
            description: (!description.is_empty()).then(|| description.to_string()),
        }
    }

    /// A body point's motion along z (`kind` displacement, velocity or acceleration).
    pub fn point(
        name: &str,
        kind: OutputKind,
        body: &str,
        at_m: Option<[f64; 3]>,
        description: &str,
    ) -> OutputSpec {
        OutputSpec {
            body: Some(body.to_string()),
            at_m,
            ..OutputSpec::base(name, kind, description)
        }
    }

    /// A body's rotation (`kind` angle, angular_velocity or angular_acceleration).
    pub fn angle(
        name: &str,
        kind: OutputKind,
        body: &str,
        about: Rotation,
        description: &str,
    ) -> OutputSpec {
        OutputSpec {
            body: Some(body.to_string()),
            axis: Some(Axis::Rotation(about)),
            ..OutputSpec::base(name, kind, description)
        }
    }

    /// A spring's deflection, rate or force.
    pub fn of_spring(name: &str, kind: OutputKind, spring: &str, description: &str) -> OutputSpec {
        OutputSpec {
            spring: Some(spring.to_string()),
            ..OutputSpec::base(name, kind, description)
        }
    }

    /// A contact's deflection, rate or load.
    pub fn of_contact(
        name: &str,
        kind: OutputKind,
        contact: &str,
        description: &str,
    ) -> OutputSpec {
        OutputSpec {
            contact: Some(contact.to_string()),
            ..OutputSpec::base(name, kind, description)
        }
    }
}

impl Body {
    /// A body with principal moments (roll, pitch, yaw) where given.
    pub fn new(
        name: &str,
        mass_kg: f64,
        cg_m: [f64; 3],
        moments: [Option<f64>; 3],
        dofs: &[Dof],
    ) -> Body {
        let inertia = moments.iter().any(Option::is_some).then(|| Inertia {
            roll: moments[0],
            pitch: moments[1],
            yaw: moments[2],
            tensor: None,
        });
        Body {
            name: name.to_string(),
            mass_kg,
            cg_m,
            inertia_kg_m2: inertia,
            dofs: dofs.to_vec(),
        }
    }
}

impl Spring {
    /// A vertical spring-damper from a point of `from` to (the cg of) `to`.
    pub fn vertical(
        name: &str,
        from: &str,
        at_m: Option<[f64; 3]>,
        to: End,
        k: f64,
        c: f64,
    ) -> Spring {
        Spring {
            name: name.to_string(),
            from: End::Body {
                body: from.to_string(),
                at_m,
            },
            to,
            axis: Axis::z(),
            stiffness_n_per_m: k,
            damping_n_s_per_m: c,
        }
    }
}

impl Contact {
    /// A vertical tyre under the cg of `body`.
    pub fn tyre(
        name: &str,
        body: &str,
        input: &str,
        track: Option<Track>,
        k: f64,
        c: f64,
    ) -> Contact {
        Contact {
            name: name.to_string(),
            body: body.to_string(),
            at_m: None,
            input: input.to_string(),
            track,
            stiffness_n_per_m: k,
            damping_n_s_per_m: c,
        }
    }
}

impl End {
    /// The cg of a body.
    pub fn body(name: &str) -> End {
        End::Body {
            body: name.to_string(),
            at_m: None,
        }
    }
}

impl Assembled {
    /// Renames the coordinates (presets keep the names their state spaces always had).
    pub fn with_dof_names(mut self, names: &[(&'static str, &'static str)]) -> Assembled {
        for (q, (name, description)) in self.system.dofs.iter_mut().zip(names) {
            q.name = (*name).into();
            q.description = (*description).into();
        }
        self
    }
}

impl Multibody {
    /// One modal coordinate per DOF, read by its default output `<body>_<dof>`, grouped by body.
    pub fn modal_coordinates(&self) -> Vec<crate::model::ModalCoordinate> {
        let mut v = Vec::new();
        for b in &self.bodies {
            let t = assemble::inertia_tensor(b);
            for d in Dof::ALL.iter().filter(|d| b.dofs.contains(d)) {
                let inertia = if d.is_rotation() {
                    t[d.index() - 3][d.index() - 3]
                } else {
                    b.mass_kg
                };
                let name = format!("{}_{}", b.name, d.name());
                v.push(crate::model::ModalCoordinate {
                    output: name.clone().into(),
                    inertia,
                    group: b.name.clone().into(),
                    kind: name.into(),
                });
            }
        }
        v
    }

    /// The static load of each contact under gravity `g` (m/s², acting along −z), N, + =
    /// compressed: K q = f with f the bodies' weights on their heave coordinates (a weight acts at
    /// the cg, so it has no moment about it). Contacts of a body held in heave carry nothing of it
    /// (ground takes it).
    pub fn static_contact_loads_n(&self, g: f64) -> Vec<(String, f64)> {
        let a = self.assemble_trusted();
        let n = a.coordinates.len();
        let k = &a.system.stiffness;
        let kn = nalgebra::DMatrix::from_fn(n, n, |i, j| k[(i, j)]);
        let f = nalgebra::DVector::from_fn(n, |i, _| {
            let (bi, d) = a.coordinates[i];
            if d == Dof::Heave {
                -self.bodies[bi].mass_kg * g
            } else {
                0.0
            }
        });
        let q = kn
            .lu()
            .solve(&f)
            .unwrap_or_else(|| nalgebra::DVector::zeros(n));
        let rows = self.holding_rows();
        self.contacts
            .iter()
            .enumerate()
            .map(|(i, c)| {
                let row = &rows
                    .iter()
                    .find(|(p, _)| *p == format!("contacts[{i}]"))
                    .expect("every contact holds")
                    .1;
                let delta: f64 = row.iter().zip(q.iter()).map(|(r, x)| r * x).sum();
                (c.name.clone(), -c.stiffness_n_per_m * delta)
            })
            .collect()
    }
}
