//! Small-motion assembly: every element's deflection as a row g over the coordinates q (a point
//! P of body b moves by u + θ × (P − G), so along n it moves nᵀu + (r × n)ᵀθ), then
//! K += k gᵀg, C += c gᵀg, contacts add K_i, C_i, actuators add force directions, outputs are
//! rows on q, q', q'', u, u'. Validation comes first (`check`); this file trusts its input.

use faer::Mat;

use super::{Axis, Body, End, Multibody, OutputKind, OutputSpec, Track};
use crate::channel::Channel;
use crate::error::{Error, Result};
use crate::second_order::{MechanicalSystem, OutputDef};

/// Where a road input is sampled: the position of (the first) contact that reads it.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct RoadSite {
    /// The input's name.
    pub input: String,
    /// Longitudinal position, m (x forward): a contact behind another meets the road later.
    pub x_m: f64,
    /// Lateral position of its track, m (y, + = left).
    pub y_m: f64,
    /// `left`, `right` or `centre` (y = 0).
    pub track: &'static str,
}

/// Where a two-track vehicle meets the road: the front-most contact's x and the lateral
/// positions of the left and right tracks (a centre-line contact counts as left; NaN for a side
/// with no contact).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackLayout {
    /// x of the front-most contact, m.
    pub x_front_m: f64,
    /// y of the left track, m.
    pub y_left_m: f64,
    /// y of the right track, m.
    pub y_right_m: f64,
}

impl TrackLayout {
    /// The layout of `sites`.
    pub fn of(sites: &[RoadSite]) -> TrackLayout {
        let (right, left): (Vec<&RoadSite>, Vec<&RoadSite>) =
            sites.iter().partition(|s| s.track == "right");
        TrackLayout {
            x_front_m: sites
                .iter()
                .map(|s| s.x_m)
                .fold(f64::NEG_INFINITY, f64::max),
            y_left_m: left.iter().map(|s| s.y_m).fold(f64::NAN, f64::max),
            y_right_m: right.iter().map(|s| s.y_m).fold(f64::NAN, f64::min),
        }
    }

    /// The distance between the tracks, m (None with one track).
    pub fn track_m(&self) -> Option<f64> {
        let t = self.y_left_m - self.y_right_m;
        t.is_finite().then_some(t)
    }
}

/// The assembled model: the second-order form, which body motion each coordinate is, and where
/// each road input lies.
#[derive(Debug, Clone)]
pub struct Assembled {
    /// M q'' + C q' + K q = K_i u + C_i u' with named coordinates, inputs and outputs.
    pub system: MechanicalSystem,
    /// (body index, DOF) per coordinate.
    pub coordinates: Vec<(usize, super::Dof)>,
    /// One per road input, in input order.
    pub sites: Vec<RoadSite>,
    /// Per actuator: its input's position.
    pub actuator_inputs: Vec<usize>,
}

/// A deflection or motion as a row over q.
type Row = Vec<f64>;

struct Frame<'a> {
    mb: &'a Multibody,
    /// index[body][dof] = coordinate, when the body is free in it.
    index: Vec<[Option<usize>; 6]>,
    n: usize,
}

impl<'a> Frame<'a> {
    fn new(mb: &'a Multibody) -> (Frame<'a>, Vec<(usize, super::Dof)>) {
        let mut coords = Vec::new();
        let index = mb
            .bodies
            .iter()
            .enumerate()
            .map(|(bi, b)| {
                let mut slots = [None; 6];
                for d in super::Dof::ALL {
                    if b.dofs.contains(&d) {
                        slots[d.index()] = Some(coords.len());
                        coords.push((bi, d));
                    }
                }
                slots
            })
            .collect();
        let n = coords.len();
        (Frame { mb, index, n }, coords)
    }

    fn body(&self, name: &str) -> usize {
        self.mb
            .bodies
            .iter()
            .position(|b| b.name == name)
            .expect("checked: bodies exist")
    }

    /// The motion of body `bi` along `axis` at point `at` (default its cg), as a row over q.
    fn motion(&self, bi: usize, at: Option<[f64; 3]>, axis: Axis) -> Row {
        let b: &Body = &self.mb.bodies[bi];
        let six = match axis {
            Axis::Direction(n) => {
                let n = unit(n);
                let p = at.unwrap_or(b.cg_m);
                let r = [p[0] - b.cg_m[0], p[1] - b.cg_m[1], p[2] - b.cg_m[2]];
                let rxn = cross(r, n);
                [n[0], n[1], n[2], rxn[0], rxn[1], rxn[2]]
            }
            Axis::Rotation(rot) => {
                let e = rot.unit();
                [0.0, 0.0, 0.0, e[0], e[1], e[2]]
            }
        };
        let mut row = vec![0.0; self.n];
        for (k, v) in six.iter().enumerate() {
            if let Some(i) = self.index[bi][k] {
                row[i] = *v;
            }
        }
        row
    }

    fn end(&self, e: &End, axis: Axis) -> Row {
        match e {
            End::Ground => vec![0.0; self.n],
            End::Body { body, at_m } => self.motion(self.body(body), *at_m, axis),
        }
    }

    /// δ = motion(from) − motion(to).
    fn between(&self, from: &End, to: &End, axis: Axis) -> Row {
        let a = self.end(from, axis);
        let b = self.end(to, axis);
        a.iter().zip(&b).map(|(x, y)| x - y).collect()
    }

    fn spring_row(&self, name: &str) -> Row {
        let s = self
            .mb
            .springs
            .iter()
            .find(|s| s.name == name)
            .expect("checked: springs exist");
        self.between(&s.from, &s.to, s.axis)
    }

    fn contact_row(&self, ci: usize) -> Row {
        let c = &self.mb.contacts[ci];
        self.motion(self.body(&c.body), c.at_m, Axis::z())
    }
}

fn unit(n: [f64; 3]) -> [f64; 3] {
    let l = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
    [n[0] / l, n[1] / l, n[2] / l]
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn add_outer(m: &mut Mat<f64>, k: f64, g: &[f64]) {
    if k == 0.0 {
        return;
    }
    for (i, gi) in g.iter().enumerate().filter(|(_, v)| **v != 0.0) {
        for (j, gj) in g.iter().enumerate().filter(|(_, v)| **v != 0.0) {
            m[(i, j)] += k * gi * gj;
        }
    }
}

fn scaled(g: &[f64], s: f64) -> Vec<f64> {
    g.iter().map(|v| v * s).collect()
}

impl Multibody {
    /// The road inputs in order of first use by a contact, then the actuators' inputs.
    pub fn input_names(&self) -> Vec<String> {
        let mut names: Vec<String> = Vec::new();
        for c in &self.contacts {
            if !names.contains(&c.input) {
                names.push(c.input.clone());
            }
        }
        names.extend(self.actuators.iter().map(|a| a.name.clone()));
        names
    }

    /// Assembly without validation (`check` has run).
    pub(super) fn assemble_unchecked(&self, file: &str) -> Result<Assembled> {
        let (fr, coordinates) = Frame::new(self);
        let n = fr.n;
        if n == 0 {
            return Err(Error::Parse {
                file: file.to_string(),
                message: "multibody: no body has a DOF".into(),
            });
        }
        let inputs = self.input_names();
        let p = inputs.len();
        let n_road = p - self.actuators.len();

        let mut mass = Mat::<f64>::zeros(n, n);
        for (bi, b) in self.bodies.iter().enumerate() {
            let tensor = inertia_tensor(b);
            for d in &b.dofs {
                let i = fr.index[bi][d.index()].expect("listed");
                if !d.is_rotation() {
                    mass[(i, i)] = b.mass_kg;
                    continue;
                }
                for e in b.dofs.iter().filter(|e| e.is_rotation()) {
                    let j = fr.index[bi][e.index()].expect("listed");
                    mass[(i, j)] = tensor[d.index() - 3][e.index() - 3];
                }
            }
        }

        let mut stiffness = Mat::<f64>::zeros(n, n);
        let mut damping = Mat::<f64>::zeros(n, n);
        let mut ki = Mat::<f64>::zeros(n, p);
        let mut ci = Mat::<f64>::zeros(n, p);
        for s in &self.springs {
            let g = fr.between(&s.from, &s.to, s.axis);
            add_outer(&mut stiffness, s.stiffness_n_per_m, &g);
            add_outer(&mut damping, s.damping_n_s_per_m, &g);
        }
        for r in &self.anti_roll_bars {
            let g = arb_row(&fr, &r.left, &r.right);
            add_outer(&mut stiffness, r.stiffness_n_per_m, &g);
        }
        let mut sites: Vec<Option<RoadSite>> = vec![None; n_road];
        for (k, c) in self.contacts.iter().enumerate() {
            let g = fr.contact_row(k);
            add_outer(&mut stiffness, c.stiffness_n_per_m, &g);
            add_outer(&mut damping, c.damping_n_s_per_m, &g);
            let w = inputs.iter().position(|x| *x == c.input).expect("listed");
            for i in 0..n {
                ki[(i, w)] += c.stiffness_n_per_m * g[i];
                ci[(i, w)] += c.damping_n_s_per_m * g[i];
            }
            if sites[w].is_none() {
                sites[w] = Some(contact_site(self, k));
            }
        }
        let mut actuator_inputs = Vec::new();
        for (k, a) in self.actuators.iter().enumerate() {
            let g = fr.between(&a.from, &a.to, a.axis);
            let col = n_road + k;
            for i in 0..n {
                ki[(i, col)] += g[i];
            }
            actuator_inputs.push(col);
        }

        let dofs: Vec<Channel> = coordinates
            .iter()
            .map(|&(bi, d)| {
                let b = &self.bodies[bi];
                Channel::new(
                    format!("{}_{}", b.name, d.name()),
                    if d.is_rotation() { "rad" } else { "m" },
                    format!("{} of {}", d.name(), b.name),
                )
            })
            .collect();
        let input_channels: Vec<Channel> = inputs
            .iter()
            .enumerate()
            .map(|(k, name)| {
                if k < n_road {
                    Channel::new(
                        name.clone(),
                        "m",
                        format!("road displacement under the contacts that read {name}"),
                    )
                } else {
                    let a = &self.actuators[k - n_road];
                    let torque = matches!(a.axis, Axis::Rotation(_));
                    Channel::new(
                        name.clone(),
                        if torque { "N m" } else { "N" },
                        format!("actuator {name}, + pushes its 'from' end along +axis"),
                    )
                }
            })
            .collect();

        let mut outputs = Vec::new();
        if self.default_outputs {
            outputs.extend(self.default_output_defs(&fr, &dofs, &inputs));
        }
        for o in &self.outputs {
            outputs.push(self.output_def(&fr, o, &inputs));
        }
        let system = MechanicalSystem {
            dofs,
            inputs: input_channels,
            outputs,
            mass,
            damping,
            stiffness,
            input_stiffness: ki,
            input_damping: ci,
        };
        Ok(Assembled {
            system,
            coordinates,
            sites: sites
                .into_iter()
                .map(|s| s.expect("every road input has a contact"))
                .collect(),
            actuator_inputs,
        })
    }

    fn default_output_defs(
        &self,
        fr: &Frame,
        dofs: &[Channel],
        inputs: &[String],
    ) -> Vec<OutputDef> {
        let (n, p) = (fr.n, inputs.len());
        let mut v = Vec::new();
        for (i, q) in dofs.iter().enumerate() {
            let mut e = vec![0.0; n];
            e[i] = 1.0;
            let u = q.unit.to_string();
            let mk = |suffix: &str, unit: String, what: &str| {
                OutputDef::new(
                    Channel::new(
                        format!("{}{suffix}", q.name),
                        unit,
                        format!("{what}{}", q.description),
                    ),
                    n,
                    p,
                )
            };
            v.push(mk("", u.clone(), "").on_disp(&e));
            v.push(mk("_vel", format!("{u}/s"), "rate of ").on_vel(&e));
            v.push(mk("_accel", format!("{u}/s^2"), "acceleration of ").on_accel(&e));
        }
        for s in &self.springs {
            let o = |kind| OutputSpec {
                name: String::new(),
                kind,
                body: None,
                at_m: None,
                axis: None,
                spring: Some(s.name.clone()),
                contact: None,
                description: None,
            };
            for (suffix, kind) in [
                ("deflection", OutputKind::Deflection),
                ("deflection_rate", OutputKind::DeflectionRate),
                ("force", OutputKind::Force),
            ] {
                let mut spec = o(kind);
                spec.name = format!("{}_{suffix}", s.name);
                v.push(self.output_def(fr, &spec, inputs));
            }
        }
        for r in &self.anti_roll_bars {
            let g = arb_row(fr, &r.left, &r.right);
            v.push(
                OutputDef::new(
                    Channel::new(
                        format!("{}_force", r.name),
                        "N",
                        format!("anti-roll bar force k (δ_{} − δ_{})", r.left, r.right),
                    ),
                    n,
                    p,
                )
                .on_disp(&scaled(&g, r.stiffness_n_per_m)),
            );
        }
        for c in &self.contacts {
            for (suffix, kind) in [
                ("deflection", OutputKind::Deflection),
                ("force", OutputKind::Force),
            ] {
                let spec = OutputSpec {
                    name: format!("{}_{suffix}", c.name),
                    kind,
                    body: None,
                    at_m: None,
                    axis: None,
                    spring: None,
                    contact: Some(c.name.clone()),
                    description: None,
                };
                v.push(self.output_def(fr, &spec, inputs));
            }
        }
        v
    }

    fn output_def(&self, fr: &Frame, o: &OutputSpec, inputs: &[String]) -> OutputDef {
        let (n, p) = (fr.n, inputs.len());
        let channel = |unit: &str, default: String| {
            Channel::new(
                o.name.clone(),
                unit.to_string(),
                o.description.clone().unwrap_or(default),
            )
        };
        use OutputKind as K;
        match o.kind {
            K::Displacement
            | K::Velocity
            | K::Acceleration
            | K::Angle
            | K::AngularVelocity
            | K::AngularAcceleration => {
                let body = o.body.as_deref().expect("checked");
                let bi = fr.body(body);
                let axis = o.axis.unwrap_or(Axis::z());
                let g = fr.motion(bi, o.at_m, axis);
                let (unit, what) = match o.kind {
                    K::Displacement => ("m", "displacement"),
                    K::Velocity => ("m/s", "velocity"),
                    K::Acceleration => ("m/s^2", "acceleration"),
                    K::Angle => ("rad", "angle"),
                    K::AngularVelocity => ("rad/s", "angular velocity"),
                    _ => ("rad/s^2", "angular acceleration"),
                };
                let def = OutputDef::new(channel(unit, format!("{what} of {body}")), n, p);
                match o.kind {
                    K::Displacement | K::Angle => def.on_disp(&g),
                    K::Velocity | K::AngularVelocity => def.on_vel(&g),
                    _ => def.on_accel(&g),
                }
            }
            K::Deflection | K::DeflectionRate | K::Force => {
                if let Some(s) = &o.spring {
                    let spring = self.springs.iter().find(|x| &x.name == s).expect("checked");
                    let g = fr.spring_row(s);
                    let torsional = matches!(spring.axis, Axis::Rotation(_));
                    let (lin, ang) = match o.kind {
                        K::Deflection => ("m", "rad"),
                        K::DeflectionRate => ("m/s", "rad/s"),
                        _ => ("N", "N m"),
                    };
                    let unit = if torsional { ang } else { lin };
                    let def = OutputDef::new(
                        channel(unit, format!("{:?} of spring {s}", o.kind).to_lowercase()),
                        n,
                        p,
                    );
                    match o.kind {
                        K::Deflection => def.on_disp(&g),
                        K::DeflectionRate => def.on_vel(&g),
                        _ => def
                            .on_disp(&scaled(&g, spring.stiffness_n_per_m))
                            .on_vel(&scaled(&g, spring.damping_n_s_per_m)),
                    }
                } else {
                    let name = o.contact.as_deref().expect("checked");
                    let k = self
                        .contacts
                        .iter()
                        .position(|x| x.name == name)
                        .expect("checked");
                    let c = &self.contacts[k];
                    let g = fr.contact_row(k);
                    let w = inputs.iter().position(|x| *x == c.input).expect("listed");
                    let mut e = vec![0.0; p];
                    e[w] = 1.0;
                    let minus_e = scaled(&e, -1.0);
                    match o.kind {
                        K::Deflection => OutputDef::new(
                            channel(
                                "m",
                                format!("deflection of {name}: point minus road, + = unloaded"),
                            ),
                            n,
                            p,
                        )
                        .on_disp(&g)
                        .on_input(&minus_e),
                        K::DeflectionRate => OutputDef::new(
                            channel("m/s", format!("deflection rate of {name}")),
                            n,
                            p,
                        )
                        .on_vel(&g)
                        .on_input_rate(&minus_e),
                        _ => {
                            let (kt, ct) = (c.stiffness_n_per_m, c.damping_n_s_per_m);
                            OutputDef::new(
                                channel("N", format!("dynamic load of {name}, + = more load")),
                                n,
                                p,
                            )
                            .on_disp(&scaled(&g, -kt))
                            .on_vel(&scaled(&g, -ct))
                            .on_input(&scaled(&e, kt))
                            .on_input_rate(&scaled(&e, ct))
                        }
                    }
                }
            }
        }
    }
}

fn arb_row(fr: &Frame, left: &str, right: &str) -> Row {
    let l = fr.spring_row(left);
    let r = fr.spring_row(right);
    l.iter().zip(&r).map(|(a, b)| a - b).collect()
}

/// The inertia tensor at the cg (principal moments on the diagonal when given that way; a
/// missing moment is 0, which `check` refuses for a listed rotation).
pub(super) fn inertia_tensor(b: &Body) -> [[f64; 3]; 3] {
    match &b.inertia_kg_m2 {
        None => [[0.0; 3]; 3],
        Some(i) => match i.tensor {
            Some(t) => t,
            None => {
                let d = [i.roll, i.pitch, i.yaw].map(|x| x.unwrap_or(0.0));
                [[d[0], 0.0, 0.0], [0.0, d[1], 0.0], [0.0, 0.0, d[2]]]
            }
        },
    }
}

pub(super) fn contact_site(mb: &Multibody, k: usize) -> RoadSite {
    let c = &mb.contacts[k];
    let b = mb
        .bodies
        .iter()
        .find(|b| b.name == c.body)
        .expect("checked");
    let p = c.at_m.unwrap_or(b.cg_m);
    let (y, track) = match c.track {
        Some(Track::Left) => (p[1], "left"),
        Some(Track::Right) => (p[1], "right"),
        Some(Track::At(y)) => (y, side(y)),
        None => (p[1], side(p[1])),
    };
    RoadSite {
        input: c.input.clone(),
        x_m: p[0],
        y_m: y,
        track,
    }
}

fn side(y: f64) -> &'static str {
    if y > 0.0 {
        "left"
    } else if y < 0.0 {
        "right"
    } else {
        "centre"
    }
}

impl Multibody {
    /// Every element that holds the bodies (spring, anti-roll bar, contact) as (its field path,
    /// its unweighted deflection row): K = Σ k gᵀg, so K is singular exactly when these rows do
    /// not span the coordinates, whatever the stiffness values.
    pub(super) fn holding_rows(&self) -> Vec<(String, Row)> {
        let (fr, _) = Frame::new(self);
        let mut v = Vec::new();
        for (i, s) in self.springs.iter().enumerate() {
            if s.stiffness_n_per_m > 0.0 {
                v.push((format!("springs[{i}]"), fr.between(&s.from, &s.to, s.axis)));
            }
        }
        for (i, r) in self.anti_roll_bars.iter().enumerate() {
            if r.stiffness_n_per_m > 0.0 {
                v.push((
                    format!("anti_roll_bars[{i}]"),
                    arb_row(&fr, &r.left, &r.right),
                ));
            }
        }
        for (i, _) in self.contacts.iter().enumerate() {
            v.push((format!("contacts[{i}]"), fr.contact_row(i)));
        }
        v
    }

    /// The row of spring `i` (all zeros: it acts on no free motion).
    pub(super) fn spring_row_at(&self, i: usize) -> Vec<f64> {
        let (fr, _) = Frame::new(self);
        let s = &self.springs[i];
        fr.between(&s.from, &s.to, s.axis)
    }
}
