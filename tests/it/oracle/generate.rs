//! Random LEGAL `multibody` vehicles, deterministic from a seed.
//!
//! Every free DOF is held by construction (springs to ground or to bodies that
//! are themselves held, contacts, ...) and checked with an independent rank test
//! of the holding elements' deflection rows (stiffness > 0 only; columns scaled
//! to unit length; σ_min ≥ 1e-6 σ_max).  Families other than `random_undamped`
//! are also checked to have every mode decaying.

use super::reference::{dof_index, normalise, point_coeffs, rot_coeffs, rot_index, Reference};
use serde_json::{json, Value};

#[derive(Clone, Debug)]
pub struct Vehicle {
    pub json: Value,
    pub family: &'static str,
    pub seed: u64,
}

pub const FAMILIES: [&str; 11] = [
    "random",
    "random_light_damping",
    "random_undamped",
    "mirror_car",
    "twin_bodies",
    "decoupled",
    "badly_scaled",
    "full_car_7dof",
    "quarter_car",
    "truck_dual_tyres",
    "actuated_half_car",
];

/// Is every mode of this family expected to decay (frequency responses finite
/// on the jω axis, RMS defined)?
pub fn family_is_damped(family: &str) -> bool {
    family != "random_undamped"
}

// ---------------------------------------------------------------------------
// PRNG (splitmix64)
// ---------------------------------------------------------------------------

#[derive(Clone, Debug)]
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Rng {
        Rng(seed ^ 0x9E37_79B9_7F4A_7C15)
    }
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// uniform in [0, 1)
    pub fn f(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
    pub fn u(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.f()
    }
    pub fn log_u(&mut self, a: f64, b: f64) -> f64 {
        (a.ln() + (b.ln() - a.ln()) * self.f()).exp()
    }
    pub fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n as u64) as usize
    }
    pub fn p(&mut self, p: f64) -> bool {
        self.f() < p
    }
    pub fn unit(&mut self) -> [f64; 3] {
        let z = self.u(-1.0, 1.0);
        let phi = self.u(0.0, 2.0 * std::f64::consts::PI);
        let s = (1.0 - z * z).sqrt();
        [s * phi.cos(), s * phi.sin(), z]
    }
    /// rounded to 4 decimals (readable JSON, exact in the file)
    pub fn r4(&mut self, a: f64, b: f64) -> f64 {
        (self.u(a, b) * 1e4).round() / 1e4
    }
}

// ---------------------------------------------------------------------------
// builder
// ---------------------------------------------------------------------------

#[derive(Clone, Copy)]
enum Att {
    Ground,
    /// body index, point (None = cg)
    Body(usize, Option<[f64; 3]>),
}

#[derive(Clone, Copy)]
enum Ax {
    Default,
    Dir([f64; 3]),
    Rot(usize),
}

struct GBody {
    name: String,
    cg: [f64; 3],
    dofs: Vec<usize>,
    mass: f64,
    /// representative rotational inertia per axis
    irot: [f64; 3],
}

struct GSpring {
    name: String,
    row: Vec<f64>,
    k: f64,
    torsional: bool,
}

struct GContact {
    name: String,
}

struct GInput {
    name: String,
    x: f64,
    left: bool,
}

struct Builder {
    rng: Rng,
    bodies: Vec<GBody>,
    body_json: Vec<Value>,
    springs: Vec<GSpring>,
    spring_json: Vec<Value>,
    bars: Vec<Value>,
    contacts: Vec<GContact>,
    contact_json: Vec<Value>,
    inputs: Vec<GInput>,
    actuators: Vec<Value>,
    outputs: Vec<Value>,
    n_out: usize,
    default_outputs: bool,
    /// ζ range for generated dampers; (0, 0) = undamped
    zeta: (f64, f64),
}

fn v3(p: [f64; 3]) -> Value {
    json!([p[0], p[1], p[2]])
}

fn norm(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

impl Builder {
    fn new(seed: u64, zeta: (f64, f64)) -> Builder {
        Builder {
            rng: Rng::new(seed),
            bodies: vec![],
            body_json: vec![],
            springs: vec![],
            spring_json: vec![],
            bars: vec![],
            contacts: vec![],
            contact_json: vec![],
            inputs: vec![],
            actuators: vec![],
            outputs: vec![],
            n_out: 0,
            default_outputs: true,
            zeta,
        }
    }

    fn ndof(&self) -> usize {
        self.bodies.iter().map(|b| b.dofs.len()).sum()
    }

    fn offset(&self, bi: usize) -> usize {
        self.bodies[..bi].iter().map(|b| b.dofs.len()).sum()
    }

    /// Adds a body. `inertia`: None (no rotation), Some(moments) or a tensor.
    fn body(
        &mut self,
        name: &str,
        mass: f64,
        cg: [f64; 3],
        dofs: &[&str],
        inertia: Option<Value>,
        irot: [f64; 3],
    ) -> usize {
        let di: Vec<usize> = dofs.iter().map(|d| dof_index(d).unwrap()).collect();
        let mut j = json!({"name": name, "mass_kg": mass, "cg_m": v3(cg), "dofs": dofs});
        if let Some(i) = inertia {
            j["inertia_kg_m2"] = i;
        }
        self.body_json.push(j);
        self.bodies.push(GBody {
            name: name.to_string(),
            cg,
            dofs: di,
            mass,
            irot,
        });
        self.bodies.len() - 1
    }

    /// Random inertia for a body of mass m whose free rotations are `rots`.
    fn random_inertia(
        &mut self,
        m: f64,
        rots: &[usize],
        allow_tensor: bool,
    ) -> (Option<Value>, [f64; 3]) {
        if rots.is_empty() {
            return (None, [0.0; 3]);
        }
        let rg = [
            self.rng.log_u(0.1, 1.2),
            self.rng.log_u(0.1, 1.2),
            self.rng.log_u(0.1, 1.2),
        ];
        let lam = [m * rg[0] * rg[0], m * rg[1] * rg[1], m * rg[2] * rg[2]];
        if allow_tensor && self.rng.p(0.4) {
            // R diag(λ) Rᵀ with a random rotation (from a random unit quaternion)
            let (a, b, c, d) = loop {
                let q = [
                    self.rng.u(-1.0, 1.0),
                    self.rng.u(-1.0, 1.0),
                    self.rng.u(-1.0, 1.0),
                    self.rng.u(-1.0, 1.0),
                ];
                let n = norm(&q);
                if n > 0.1 && n < 1.0 {
                    break (q[0] / n, q[1] / n, q[2] / n, q[3] / n);
                }
            };
            let r = [
                [
                    a * a + b * b - c * c - d * d,
                    2.0 * (b * c - a * d),
                    2.0 * (b * d + a * c),
                ],
                [
                    2.0 * (b * c + a * d),
                    a * a - b * b + c * c - d * d,
                    2.0 * (c * d - a * b),
                ],
                [
                    2.0 * (b * d - a * c),
                    2.0 * (c * d + a * b),
                    a * a - b * b - c * c + d * d,
                ],
            ];
            let mut t = [[0.0; 3]; 3];
            for i in 0..3 {
                for j in 0..3 {
                    for k in 0..3 {
                        t[i][j] += r[i][k] * lam[k] * r[j][k];
                    }
                }
            }
            for i in 0..3 {
                for j in 0..i {
                    t[i][j] = t[j][i];
                }
            }
            let irot = [t[0][0], t[1][1], t[2][2]];
            (
                Some(
                    json!({"tensor": [[t[0][0], t[0][1], t[0][2]], [t[1][0], t[1][1], t[1][2]], [t[2][0], t[2][1], t[2][2]]]}),
                ),
                irot,
            )
        } else {
            let mut o = serde_json::Map::new();
            let all = self.rng.p(0.4);
            for (i, key) in ["roll", "pitch", "yaw"].iter().enumerate() {
                if all || rots.contains(&i) {
                    o.insert(key.to_string(), json!((lam[i] * 1e6).round() / 1e6));
                }
            }
            let irot = [
                (lam[0] * 1e6).round() / 1e6,
                (lam[1] * 1e6).round() / 1e6,
                (lam[2] * 1e6).round() / 1e6,
            ];
            (Some(Value::Object(o)), irot)
        }
    }

    fn att_coeffs(&self, a: Att, ax: Ax) -> Vec<f64> {
        let n = self.ndof();
        let mut row = vec![0.0; n];
        if let Att::Body(bi, p) = a {
            let b = &self.bodies[bi];
            let c = match ax {
                Ax::Default => point_coeffs(b.cg, &b.dofs, p.unwrap_or(b.cg), [0.0, 0.0, 1.0]),
                Ax::Dir(d) => point_coeffs(b.cg, &b.dofs, p.unwrap_or(b.cg), normalise(d).unwrap()),
                Ax::Rot(r) => {
                    let mut e = [0.0; 3];
                    e[r] = 1.0;
                    rot_coeffs(&b.dofs, e)
                }
            };
            let off = self.offset(bi);
            for (j, v) in c.into_iter().enumerate() {
                row[off + j] = v;
            }
        }
        row
    }

    fn el_row(&self, from: Att, to: Att, ax: Ax) -> Vec<f64> {
        let a = self.att_coeffs(from, ax);
        let b = self.att_coeffs(to, ax);
        a.iter().zip(b.iter()).map(|(x, y)| x - y).collect()
    }

    fn att_json(&self, a: Att) -> Value {
        match a {
            Att::Ground => json!("ground"),
            Att::Body(bi, None) => json!({"body": self.bodies[bi].name}),
            Att::Body(bi, Some(p)) => json!({"body": self.bodies[bi].name, "at_m": v3(p)}),
        }
    }

    fn ax_json(ax: Ax) -> Option<Value> {
        match ax {
            Ax::Default => None,
            Ax::Dir(d) => Some(v3(d)),
            Ax::Rot(r) => Some(Value::from(["roll", "pitch", "yaw"][r])),
        }
    }

    /// Effective mass seen by a spring (for choosing its damping).
    fn eff_mass(&self, from: Att, ax: Ax) -> f64 {
        match from {
            Att::Ground => 1.0,
            Att::Body(bi, _) => match ax {
                Ax::Rot(r) => self.bodies[bi].irot[r].max(1e-6),
                _ => self.bodies[bi].mass,
            },
        }
    }

    fn damping_for(&mut self, k: f64, m: f64) -> f64 {
        if self.zeta.1 == 0.0 {
            return 0.0;
        }
        let z = self.rng.log_u(self.zeta.0, self.zeta.1);
        let c = 2.0 * z * (k * m).sqrt();
        let c = c.clamp(1e-2, 1e4);
        (c * 1e6).round() / 1e6
    }

    /// Adds a spring if it acts on some free motion; returns its index.
    fn spring(&mut self, name: &str, from: Att, to: Att, ax: Ax, k: f64, c: f64) -> Option<usize> {
        let row = self.el_row(from, to, ax);
        if norm(&row) < 1e-3 {
            return None;
        }
        let mut j = json!({"name": name, "from": self.att_json(from), "to": self.att_json(to),
                           "stiffness_n_per_m": k, "damping_n_s_per_m": c});
        if let Some(a) = Self::ax_json(ax) {
            j["axis"] = a;
        }
        self.spring_json.push(j);
        self.springs.push(GSpring {
            name: name.to_string(),
            row,
            k,
            torsional: matches!(ax, Ax::Rot(_)),
        });
        Some(self.springs.len() - 1)
    }

    /// Spring with damping from the builder's ζ range.
    fn dspring(&mut self, name: &str, from: Att, to: Att, ax: Ax, k: f64) -> Option<usize> {
        let m = self.eff_mass(from, ax);
        let c = self.damping_for(k, m);
        self.spring(name, from, to, ax, k, c)
    }

    fn bar(&mut self, name: &str, l: usize, r: usize, k: f64) -> bool {
        let d: Vec<f64> = self.springs[l]
            .row
            .iter()
            .zip(self.springs[r].row.iter())
            .map(|(a, b)| a - b)
            .collect();
        if norm(&d) < 1e-3 || l == r {
            return false;
        }
        self.bars.push(json!({"name": name, "left": self.springs[l].name, "right": self.springs[r].name, "stiffness_n_per_m": k}));
        true
    }

    /// track: 0 = omitted (from y), 1 = "left"/"right", 2 = numeric lateral position
    fn contact(
        &mut self,
        name: &str,
        bi: usize,
        p: Option<[f64; 3]>,
        input: &str,
        track: u8,
        k: f64,
        c: f64,
    ) -> bool {
        let b = &self.bodies[bi];
        let pt = p.unwrap_or(b.cg);
        let co = point_coeffs(b.cg, &b.dofs, pt, [0.0, 0.0, 1.0]);
        if norm(&co) < 1e-3 {
            return false;
        }
        let left = pt[1] >= 0.0;
        if track == 0 && pt[1].abs() < 1e-3 {
            return false;
        }
        if let Some(inp) = self.inputs.iter().find(|i| i.name == input) {
            if (inp.x - pt[0]).abs() > 0.0 || inp.left != left {
                return false;
            }
        } else {
            self.inputs.push(GInput {
                name: input.to_string(),
                x: pt[0],
                left,
            });
        }
        let mut j = json!({"name": name, "body": b.name, "input": input, "stiffness_n_per_m": k, "damping_n_s_per_m": c});
        if let Some(p) = p {
            j["at_m"] = v3(p);
        }
        match track {
            1 => j["track"] = json!(if left { "left" } else { "right" }),
            2 => j["track"] = json!(pt[1]),
            _ => {}
        }
        self.contact_json.push(j);
        self.contacts.push(GContact {
            name: name.to_string(),
        });
        true
    }

    fn actuator(&mut self, name: &str, from: Att, to: Att, ax: Ax) -> bool {
        let row = self.el_row(from, to, ax);
        if norm(&row) < 1e-3 {
            return false;
        }
        let mut j = json!({"name": name, "from": self.att_json(from), "to": self.att_json(to)});
        if let Some(a) = Self::ax_json(ax) {
            j["axis"] = a;
        }
        self.actuators.push(j);
        true
    }

    fn out_name(&mut self, suffix: &str) -> String {
        let n = format!("o{}_{}", self.n_out, suffix);
        self.n_out += 1;
        n
    }

    fn out_point(&mut self, kind: &str, bi: usize, p: Option<[f64; 3]>, ax: Ax) -> bool {
        let b = &self.bodies[bi];
        let d = match ax {
            Ax::Default => [0.0, 0.0, 1.0],
            Ax::Dir(d) => normalise(d).unwrap(),
            Ax::Rot(_) => return false,
        };
        let co = point_coeffs(b.cg, &b.dofs, p.unwrap_or(b.cg), d);
        if norm(&co) < 1e-3 {
            return false;
        }
        let suffix = match kind {
            "displacement" => "disp",
            "velocity" => "vel",
            _ => "acc",
        };
        let name = self.out_name(suffix);
        let mut j = json!({"name": name, "kind": kind, "body": self.bodies[bi].name});
        if let Some(p) = p {
            j["at_m"] = v3(p);
        }
        if let Some(a) = Self::ax_json(ax) {
            j["axis"] = a;
        }
        self.outputs.push(j);
        true
    }

    fn out_angle(&mut self, kind: &str, bi: usize, rot: usize) -> bool {
        if !self.bodies[bi].dofs.contains(&(rot + 3)) {
            return false;
        }
        let suffix = match kind {
            "angle" => "ang",
            "angular_velocity" => "angvel",
            _ => "angacc",
        };
        let name = self.out_name(suffix);
        let axis = ["roll", "pitch", "yaw"][rot];
        self.outputs
            .push(json!({"name": name, "kind": kind, "body": self.bodies[bi].name, "axis": axis}));
        true
    }

    fn out_spring(&mut self, kind: &str, si: usize) {
        let suffix = match kind {
            "deflection" => "defl",
            "deflection_rate" => "rate",
            _ => "force",
        };
        let name = self.out_name(suffix);
        self.outputs
            .push(json!({"name": name, "kind": kind, "spring": self.springs[si].name}));
    }

    fn out_contact(&mut self, kind: &str, ci: usize) {
        let suffix = match kind {
            "deflection" => "tdefl",
            "deflection_rate" => "trate",
            _ => "load",
        };
        let name = self.out_name(suffix);
        self.outputs
            .push(json!({"name": name, "kind": kind, "contact": self.contacts[ci].name}));
    }

    /// A few random explicit outputs of every kind.
    fn random_outputs(&mut self, count: usize) {
        let mut tries = 0;
        let mut made = 0;
        while made < count && tries < 200 {
            tries += 1;
            let kind_i = self.rng.below(12);
            let nb = self.bodies.len();
            let ok = match kind_i {
                0..=2 => {
                    let kind = ["displacement", "velocity", "acceleration"][kind_i];
                    let bi = self.rng.below(nb);
                    let cg = self.bodies[bi].cg;
                    let p = if self.rng.p(0.6) {
                        Some([
                            self.rng.r4(cg[0] - 1.0, cg[0] + 1.0),
                            self.rng.r4(cg[1] - 1.0, cg[1] + 1.0),
                            self.rng.r4(cg[2] - 0.5, cg[2] + 0.5),
                        ])
                    } else {
                        None
                    };
                    let ax = match self.rng.below(3) {
                        0 => Ax::Default,
                        1 => Ax::Dir(self.rng.unit()),
                        _ => {
                            let mut e = [0.0; 3];
                            e[self.rng.below(3)] = 1.0;
                            Ax::Dir(e)
                        }
                    };
                    self.out_point(kind, bi, p, ax)
                }
                3..=5 => {
                    let kind = ["angle", "angular_velocity", "angular_acceleration"][kind_i - 3];
                    let bi = self.rng.below(nb);
                    let rot = self.rng.below(3);
                    self.out_angle(kind, bi, rot)
                }
                6..=8 => {
                    if self.springs.is_empty() {
                        false
                    } else {
                        let si = self.rng.below(self.springs.len());
                        self.out_spring(["deflection", "deflection_rate", "force"][kind_i - 6], si);
                        true
                    }
                }
                _ => {
                    if self.contacts.is_empty() {
                        false
                    } else {
                        let ci = self.rng.below(self.contacts.len());
                        self.out_contact(
                            ["deflection", "deflection_rate", "force"][kind_i - 9],
                            ci,
                        );
                        true
                    }
                }
            };
            if ok {
                made += 1;
            }
        }
    }

    fn finish(self) -> Value {
        let mut mb = serde_json::Map::new();
        mb.insert("bodies".into(), Value::Array(self.body_json));
        if !self.spring_json.is_empty() {
            mb.insert("springs".into(), Value::Array(self.spring_json));
        }
        if !self.bars.is_empty() {
            mb.insert("anti_roll_bars".into(), Value::Array(self.bars));
        }
        if !self.contact_json.is_empty() {
            mb.insert("contacts".into(), Value::Array(self.contact_json));
        }
        if !self.actuators.is_empty() {
            mb.insert("actuators".into(), Value::Array(self.actuators));
        }
        if !self.outputs.is_empty() {
            mb.insert("outputs".into(), Value::Array(self.outputs));
        }
        if !self.default_outputs {
            mb.insert("default_outputs".into(), json!(false));
        }
        json!({ "multibody": Value::Object(mb) })
    }
}

// ---------------------------------------------------------------------------
// families
// ---------------------------------------------------------------------------

fn random_family(seed: u64, zeta: (f64, f64)) -> Value {
    let mut g = Builder::new(seed, zeta);
    let nb = 1 + g.rng.below(6);
    for i in 0..nb {
        let mass = (g.rng.log_u(0.1, 5000.0) * 1e6).round() / 1e6;
        let cg = [g.rng.r4(-2.0, 2.0), g.rng.r4(-1.0, 1.0), g.rng.r4(0.2, 1.5)];
        let mut dofs: Vec<&str> = ["surge", "sway", "heave", "roll", "pitch", "yaw"]
            .iter()
            .cloned()
            .filter(|_| g.rng.p(0.5))
            .collect();
        if dofs.is_empty() {
            dofs.push(["surge", "sway", "heave", "roll", "pitch", "yaw"][g.rng.below(6)]);
        }
        if g.rng.p(0.3) {
            // a shuffled file order
            for a in (1..dofs.len()).rev() {
                let b = g.rng.below(a + 1);
                dofs.swap(a, b);
            }
        }
        let rots: Vec<usize> = dofs.iter().filter_map(|d| rot_index(d)).collect();
        let (inertia, irot) = g.random_inertia(mass, &rots, true);
        let name = if i == 0 {
            "chassis".to_string()
        } else {
            format!("b{i}")
        };
        g.body(&name, mass, cg, &dofs, inertia, irot);
    }
    // holding springs
    let mut ns = 0;
    for bi in 0..nb {
        let anchor = if bi > 0 && g.rng.p(0.5) {
            Some(g.rng.below(bi))
        } else {
            None
        };
        let dofs = g.bodies[bi].dofs.clone();
        let cg = g.bodies[bi].cg;
        for d in dofs {
            let k = g.rng.log_u(1e2, 1e8);
            let (p, ax) = if d < 3 {
                let mut e = [0.0; 3];
                e[d] = 1.0;
                let ax = if g.rng.p(0.5) {
                    let u = g.rng.unit();
                    Ax::Dir(
                        normalise([e[0] + 0.3 * u[0], e[1] + 0.3 * u[1], e[2] + 0.3 * u[2]])
                            .unwrap(),
                    )
                } else {
                    Ax::Dir(e)
                };
                let p = if g.rng.p(0.5) {
                    Some([
                        g.rng.r4(cg[0] - 0.5, cg[0] + 0.5),
                        g.rng.r4(cg[1] - 0.5, cg[1] + 0.5),
                        g.rng.r4(cg[2] - 0.3, cg[2] + 0.3),
                    ])
                } else {
                    None
                };
                (p, ax)
            } else if g.rng.p(0.6) {
                (None, Ax::Rot(d - 3))
            } else {
                let off = g.rng.u(0.3, 1.0) * if g.rng.p(0.5) { 1.0 } else { -1.0 };
                match d {
                    3 => (
                        Some([cg[0], (cg[1] + off * 1e4).round() / 1e4, cg[2]]),
                        Ax::Dir([0.0, 0.0, 1.0]),
                    ),
                    4 => (
                        Some([((cg[0] + off) * 1e4).round() / 1e4, cg[1], cg[2]]),
                        Ax::Dir([0.0, 0.0, 1.0]),
                    ),
                    _ => (
                        Some([((cg[0] + off) * 1e4).round() / 1e4, cg[1], cg[2]]),
                        Ax::Dir([0.0, 1.0, 0.0]),
                    ),
                }
            };
            let from = Att::Body(bi, p);
            let to = match anchor {
                None => Att::Ground,
                Some(a) => Att::Body(a, Some(p.unwrap_or(cg))),
            };
            let name = format!("h{ns}");
            if g.dspring(&name, from, to, ax, k).is_some() {
                ns += 1;
            }
        }
    }
    // extra springs (inclined, torsional, pure dampers)
    for e in 0..g.rng.below(5) {
        let bi = g.rng.below(nb);
        let other = g.rng.below(nb + 1);
        let to_att = |g: &mut Builder, o: usize| -> Att {
            if o >= nb || o == bi {
                Att::Ground
            } else {
                let c = g.bodies[o].cg;
                Att::Body(
                    o,
                    Some([
                        g.rng.r4(c[0] - 0.5, c[0] + 0.5),
                        g.rng.r4(c[1] - 0.5, c[1] + 0.5),
                        g.rng.r4(c[2] - 0.3, c[2] + 0.3),
                    ]),
                )
            }
        };
        let to = to_att(&mut g, other);
        let cg = g.bodies[bi].cg;
        let p = Some([
            g.rng.r4(cg[0] - 0.8, cg[0] + 0.8),
            g.rng.r4(cg[1] - 0.8, cg[1] + 0.8),
            g.rng.r4(cg[2] - 0.4, cg[2] + 0.4),
        ]);
        let ax = match g.rng.below(10) {
            0..=6 => Ax::Dir(g.rng.unit()),
            7 | 8 => {
                let mut v = [0.0; 3];
                v[g.rng.below(3)] = 1.0;
                Ax::Dir(v)
            }
            _ => Ax::Rot(g.rng.below(3)),
        };
        let k = if g.rng.p(0.1) {
            0.0
        } else {
            g.rng.log_u(1e2, 1e8)
        };
        let c = if zeta.1 == 0.0 {
            0.0
        } else if k == 0.0 {
            g.rng.log_u(1.0, 1e4)
        } else if g.rng.p(0.3) {
            0.0
        } else {
            g.rng.log_u(1.0, 1e4)
        };
        let c = if zeta.1 < 0.01 && k > 0.0 { 0.0 } else { c };
        let c = if zeta.1 < 0.01 && k == 0.0 {
            1e-3 * c
        } else {
            c
        };
        g.spring(&format!("s{e}"), Att::Body(bi, p), to, ax, k, c);
    }
    // anti-roll bars
    if g.springs.len() >= 2 && g.rng.p(0.35) {
        let cand: Vec<usize> = (0..g.springs.len())
            .filter(|&i| g.springs[i].k > 0.0 && !g.springs[i].torsional)
            .collect();
        if cand.len() >= 2 {
            let l = cand[g.rng.below(cand.len())];
            let r = cand[g.rng.below(cand.len())];
            let k = g.rng.log_u(1e2, 1e6);
            g.bar("arb0", l, r, k);
        }
    }
    // contacts
    let nc = 1 + g.rng.below(4);
    let mut made = 0;
    let mut tries = 0;
    while made < nc && tries < 50 {
        tries += 1;
        let bi = g.rng.below(nb);
        let cg = g.bodies[bi].cg;
        let share = !g.inputs.is_empty() && g.rng.p(0.2);
        let (x, yside, input) = if share {
            let ii = g.rng.below(g.inputs.len());
            (
                g.inputs[ii].x,
                if g.inputs[ii].left { 1.0 } else { -1.0 },
                g.inputs[ii].name.clone(),
            )
        } else {
            (
                g.rng.r4(cg[0] - 1.0, cg[0] + 1.0),
                if g.rng.p(0.5) { 1.0 } else { -1.0 },
                format!("road_{}", g.inputs.len()),
            )
        };
        let y = yside * g.rng.r4(0.05, 1.2);
        let z = if g.rng.p(0.6) {
            0.0
        } else {
            g.rng.r4(0.0, cg[2])
        };
        let track = match g.rng.below(10) {
            0..=6 => 1,
            7 => 2,
            _ => 0,
        };
        let k = g.rng.log_u(1e3, 1e7);
        let c = if zeta.1 == 0.0 || g.rng.p(0.5) {
            0.0
        } else {
            g.rng.log_u(10.0, 1e4)
        };
        let name = format!("tyre{}", g.contacts.len());
        if g.contact(&name, bi, Some([x, y, z]), &input, track, k, c) {
            made += 1;
        }
    }
    // actuators
    if g.rng.p(0.35) {
        for a in 0..1 + g.rng.below(2) {
            let bi = g.rng.below(nb);
            let cg = g.bodies[bi].cg;
            let p = Some([
                g.rng.r4(cg[0] - 0.5, cg[0] + 0.5),
                g.rng.r4(cg[1] - 0.5, cg[1] + 0.5),
                g.rng.r4(cg[2] - 0.5, cg[2] + 0.5),
            ]);
            let to = if nb > 1 && g.rng.p(0.4) {
                let o = (bi + 1 + g.rng.below(nb - 1)) % nb;
                Att::Body(o, None)
            } else {
                Att::Ground
            };
            let ax = match g.rng.below(10) {
                0..=2 => Ax::Default,
                3..=7 => Ax::Dir(g.rng.unit()),
                _ => Ax::Rot(g.rng.below(3)),
            };
            g.actuator(&format!("act{a}"), Att::Body(bi, p), to, ax);
        }
    }
    if g.inputs.is_empty() && g.actuators.is_empty() {
        // guarantee an input
        let b = &g.bodies[0];
        let co = point_coeffs(b.cg, &b.dofs, b.cg, [0.0, 0.0, 1.0]);
        if norm(&co) > 0.0 {
            let cg = b.cg;
            g.contact("tyre_x", 0, Some([cg[0], 0.5, 0.0]), "road_x", 1, 1e5, 0.0);
        } else {
            let d = g.bodies[0].dofs[0];
            let ax = if d < 3 {
                let mut e = [0.0; 3];
                e[d] = 1.0;
                Ax::Dir(e)
            } else {
                Ax::Rot(d - 3)
            };
            g.actuator("act_x", Att::Body(0, None), Att::Ground, ax);
        }
    }
    let n_out = 3 + g.rng.below(6);
    g.random_outputs(n_out);
    g.default_outputs = !g.rng.p(0.1);
    g.finish()
}

struct Corner {
    x: f64,
    y: f64,
    mu: f64,
    ks: f64,
    cs: f64,
    kt: f64,
    ct: f64,
}

/// Body + four heave-only wheels.  `corners` in order fl, fr, rl, rr.
fn car(
    g: &mut Builder,
    body_dofs: &[&str],
    inertia: Value,
    irot: [f64; 3],
    ms: f64,
    corners: &[Corner; 4],
    susp_axes: [Ax; 4],
    arb: (f64, f64),
) {
    let zc = 0.55;
    let body = g.body("body", ms, [0.0, 0.0, zc], body_dofs, Some(inertia), irot);
    let tags = ["fl", "fr", "rl", "rr"];
    for (i, c) in corners.iter().enumerate() {
        g.body(
            &format!("wheel_{}", tags[i]),
            c.mu,
            [c.x, c.y, 0.3],
            &["heave"],
            None,
            [0.0; 3],
        );
    }
    for (i, c) in corners.iter().enumerate() {
        let w = body + 1 + i;
        g.spring(
            &format!("susp_{}", tags[i]),
            Att::Body(body, Some([c.x, c.y, 0.45])),
            Att::Body(w, None),
            susp_axes[i],
            c.ks,
            c.cs,
        );
    }
    if arb.0 > 0.0 {
        g.bar("arb_front", 0, 1, arb.0);
    }
    if arb.1 > 0.0 {
        g.bar("arb_rear", 2, 3, arb.1);
    }
    for (i, c) in corners.iter().enumerate() {
        let w = body + 1 + i;
        g.contact(
            &format!("tyre_{}", tags[i]),
            w,
            Some([c.x, c.y, 0.0]),
            &format!("road_{}", tags[i]),
            1,
            c.kt,
            c.ct,
        );
    }
}

fn mirror_car(seed: u64) -> Value {
    let mut g = Builder::new(seed, (0.1, 0.5));
    let ms = g.rng.r4(800.0, 2500.0);
    let (ixx, iyy, izz) = (
        g.rng.r4(300.0, 800.0),
        g.rng.r4(1000.0, 3000.0),
        g.rng.r4(1200.0, 3500.0),
    );
    let inertia = if g.rng.p(0.5) {
        json!({"roll": ixx, "pitch": iyy, "yaw": izz})
    } else {
        let ixz = g.rng.r4(-80.0, 80.0);
        json!({"tensor": [[ixx, 0.0, ixz], [0.0, iyy, 0.0], [ixz, 0.0, izz]]})
    };
    let a = g.rng.r4(1.0, 1.6);
    let b = g.rng.r4(1.2, 1.8);
    let (tf, tr) = (g.rng.r4(0.65, 0.85), g.rng.r4(0.65, 0.85));
    let (muf, mur) = (g.rng.r4(25.0, 80.0), g.rng.r4(25.0, 80.0));
    let (ksf, ksr) = (g.rng.log_u(1.2e4, 4e4), g.rng.log_u(1.2e4, 4e4));
    let (csf, csr) = (g.rng.r4(800.0, 3000.0), g.rng.r4(800.0, 3000.0));
    let kt = g.rng.log_u(1.5e5, 3e5);
    let ct = if g.rng.p(0.5) {
        0.0
    } else {
        g.rng.r4(50.0, 500.0)
    };
    let corners = [
        Corner {
            x: a,
            y: tf,
            mu: muf,
            ks: ksf,
            cs: csf,
            kt,
            ct,
        },
        Corner {
            x: a,
            y: -tf,
            mu: muf,
            ks: ksf,
            cs: csf,
            kt,
            ct,
        },
        Corner {
            x: -b,
            y: tr,
            mu: mur,
            ks: ksr,
            cs: csr,
            kt,
            ct,
        },
        Corner {
            x: -b,
            y: -tr,
            mu: mur,
            ks: ksr,
            cs: csr,
            kt,
            ct,
        },
    ];
    let axes = if g.rng.p(0.4) {
        let (nx, ny) = (g.rng.r4(-0.2, 0.2), g.rng.r4(0.0, 0.3));
        [
            Ax::Dir([nx, -ny, 1.0]),
            Ax::Dir([nx, ny, 1.0]),
            Ax::Dir([nx, -ny, 1.0]),
            Ax::Dir([nx, ny, 1.0]),
        ]
    } else {
        [Ax::Default; 4]
    };
    let arb = (
        if g.rng.p(0.6) {
            g.rng.r4(3e3, 2e4)
        } else {
            0.0
        },
        if g.rng.p(0.4) {
            g.rng.r4(3e3, 2e4)
        } else {
            0.0
        },
    );
    let yaw = g.rng.p(0.3);
    let dofs: Vec<&str> = if yaw {
        vec!["heave", "roll", "pitch", "yaw"]
    } else {
        vec!["heave", "roll", "pitch"]
    };
    car(
        &mut g,
        &dofs,
        inertia,
        [ixx, iyy, izz],
        ms,
        &corners,
        axes,
        arb,
    );
    if yaw {
        let k = g.rng.log_u(1e4, 1e6);
        g.dspring("yaw_mount", Att::Body(0, None), Att::Ground, Ax::Rot(2), k);
    }
    if g.rng.p(0.4) {
        let xs = g.rng.r4(-0.5, 0.5);
        let tmp_r807 = g.rng.r4(60.0, 110.0);
        let seat = g.body(
            "seat",
            tmp_r807,
            [xs, 0.0, 0.95],
            &["heave"],
            None,
            [0.0; 3],
        );
        let ks = g.rng.r4(2e4, 5e4);
        g.dspring(
            "seat_susp",
            Att::Body(seat, None),
            Att::Body(0, Some([xs, 0.0, 0.6])),
            Ax::Default,
            ks,
        );
        g.out_point("acceleration", seat, None, Ax::Default);
    }
    g.out_point("acceleration", 0, Some([0.2, 0.0, 0.7]), Ax::Default);
    g.out_angle("angle", 0, 0);
    g.out_angle("angular_acceleration", 0, 0);
    g.out_spring("deflection", 0);
    g.out_contact("force", 1);
    let extra = g.rng.below(3);
    g.random_outputs(extra);
    g.finish()
}

fn full_car(seed: u64) -> Value {
    let mut g = Builder::new(seed, (0.1, 0.5));
    let ms = g.rng.r4(700.0, 2000.0);
    let (ixx, iyy) = (g.rng.r4(250.0, 700.0), g.rng.r4(900.0, 2800.0));
    let a = g.rng.r4(1.0, 1.6);
    let b = g.rng.r4(1.2, 1.8);
    let sym = g.rng.p(0.5);
    let mut corners: Vec<Corner> = Vec::new();
    for i in 0..4 {
        let x = if i < 2 { a } else { -b };
        let y = if i % 2 == 0 { 0.75 } else { -0.75 };
        if sym && i % 2 == 1 {
            let p = &corners[i - 1];
            corners.push(Corner {
                x,
                y,
                mu: p.mu,
                ks: p.ks,
                cs: p.cs,
                kt: p.kt,
                ct: p.ct,
            });
        } else {
            let ct = if g.rng.p(0.5) {
                0.0
            } else {
                g.rng.r4(50.0, 500.0)
            };
            corners.push(Corner {
                x,
                y,
                mu: g.rng.r4(25.0, 80.0),
                ks: g.rng.r4(1.2e4, 4e4),
                cs: g.rng.r4(800.0, 3000.0),
                kt: g.rng.r4(1.5e5, 3e5),
                ct,
            });
        }
    }
    let corners: [Corner; 4] = corners.try_into().ok().unwrap();
    let arb = (
        if g.rng.p(0.5) {
            g.rng.r4(3e3, 2e4)
        } else {
            0.0
        },
        if g.rng.p(0.3) {
            g.rng.r4(3e3, 2e4)
        } else {
            0.0
        },
    );
    car(
        &mut g,
        &["heave", "roll", "pitch"],
        json!({"roll": ixx, "pitch": iyy}),
        [ixx, iyy, 0.0],
        ms,
        &corners,
        [Ax::Default; 4],
        arb,
    );
    g.out_point("acceleration", 0, None, Ax::Default);
    g.out_angle("angular_acceleration", 0, 1);
    g.out_spring("deflection", 2);
    g.out_contact("force", 0);
    let extra = g.rng.below(3);
    g.random_outputs(extra);
    g.finish()
}

fn quarter_car(seed: u64) -> Value {
    let mut g = Builder::new(seed, (0.1, 0.5));
    let y = if g.rng.p(0.5) { 0.75 } else { -0.75 };
    let ms = g.rng.r4(200.0, 500.0);
    let mu = g.rng.r4(25.0, 70.0);
    g.body("body", ms, [0.0, y, 0.6], &["heave"], None, [0.0; 3]);
    g.body("wheel", mu, [0.0, y, 0.3], &["heave"], None, [0.0; 3]);
    let ks = g.rng.r4(1.2e4, 4e4);
    let cs = g.rng.r4(800.0, 3000.0);
    g.spring(
        "suspension",
        Att::Body(0, None),
        Att::Body(1, None),
        Ax::Default,
        ks,
        cs,
    );
    let kt = g.rng.r4(1.5e5, 3e5);
    let ct = if g.rng.p(0.5) {
        0.0
    } else {
        g.rng.r4(50.0, 500.0)
    };
    let track = if g.rng.p(0.5) { 1 } else { 0 };
    g.contact("tyre", 1, Some([0.0, y, 0.0]), "road", track, kt, ct);
    if g.rng.p(0.4) {
        g.actuator("act", Att::Body(0, None), Att::Body(1, None), Ax::Default);
    }
    g.out_point("acceleration", 0, None, Ax::Default);
    g.out_spring("deflection", 0);
    g.out_contact("force", 0);
    g.finish()
}

fn actuated_half_car(seed: u64) -> Value {
    let mut g = Builder::new(seed, (0.1, 0.5));
    let ms = g.rng.r4(400.0, 1200.0);
    let ip = g.rng.r4(500.0, 2000.0);
    let a = g.rng.r4(1.0, 1.6);
    let b = g.rng.r4(1.2, 1.8);
    g.body(
        "body",
        ms,
        [0.0, 0.0, 0.6],
        &["heave", "pitch"],
        Some(json!({"pitch": ip})),
        [0.0, ip, 0.0],
    );
    let tmp_r883 = g.rng.r4(25.0, 70.0);
    g.body(
        "front_wheel",
        tmp_r883,
        [a, 0.0, 0.3],
        &["heave"],
        None,
        [0.0; 3],
    );
    let tmp_r884 = g.rng.r4(25.0, 70.0);
    g.body(
        "rear_wheel",
        tmp_r884,
        [-b, 0.0, 0.3],
        &["heave"],
        None,
        [0.0; 3],
    );
    for (i, x) in [(1usize, a), (2, -b)] {
        let ks = g.rng.r4(1.2e4, 4e4);
        let cs = g.rng.r4(800.0, 3000.0);
        g.spring(
            if i == 1 { "front_susp" } else { "rear_susp" },
            Att::Body(0, Some([x, 0.0, 0.45])),
            Att::Body(i, None),
            Ax::Default,
            ks,
            cs,
        );
    }
    let ct = if g.rng.p(0.5) {
        0.0
    } else {
        g.rng.r4(50.0, 500.0)
    };
    let kt = g.rng.r4(1.5e5, 3e5);
    g.contact(
        "front_tyre",
        1,
        Some([a, 0.0, 0.0]),
        "road_front",
        1,
        kt,
        ct,
    );
    g.contact("rear_tyre", 2, Some([-b, 0.0, 0.0]), "road_rear", 1, kt, ct);
    g.actuator(
        "act_front",
        Att::Body(0, Some([a, 0.0, 0.45])),
        Att::Body(1, None),
        Ax::Default,
    );
    g.actuator(
        "act_rear",
        Att::Body(0, Some([-b, 0.0, 0.45])),
        Att::Body(2, None),
        Ax::Default,
    );
    if g.rng.p(0.5) {
        g.actuator("act_pitch", Att::Body(0, None), Att::Ground, Ax::Rot(1));
    }
    g.out_point("acceleration", 0, None, Ax::Default);
    g.out_angle("angular_acceleration", 0, 1);
    g.out_spring("deflection", 0);
    g.out_contact("force", 1);
    g.finish()
}

fn twin_bodies(seed: u64) -> Value {
    let mut g = Builder::new(seed, (0.1, 0.5));
    let mp = g.rng.r4(200.0, 2000.0);
    let (ixx, iyy) = (g.rng.r4(100.0, 600.0), g.rng.r4(300.0, 2000.0));
    let p = g.body(
        "parent",
        mp,
        [0.0, 0.0, 0.6],
        &["heave", "roll", "pitch"],
        Some(json!({"roll": ixx, "pitch": iyy})),
        [ixx, iyy, 0.0],
    );
    let kt = g.rng.log_u(5e4, 5e5);
    let ct = g.rng.r4(100.0, 2000.0);
    for (i, (x, y)) in [(1.2, 0.8), (1.2, -0.8), (-1.3, 0.8), (-1.3, -0.8)]
        .iter()
        .enumerate()
    {
        g.contact(
            &format!("tyre{i}"),
            p,
            Some([*x, *y, 0.0]),
            &format!("road_{i}"),
            1,
            kt,
            ct,
        );
    }
    let mt = g.rng.r4(5.0, 100.0);
    let with_pitch = g.rng.p(0.5);
    let it = mt * g.rng.r4(0.02, 0.2);
    let dofs: Vec<&str> = if with_pitch {
        vec!["heave", "pitch"]
    } else {
        vec!["heave"]
    };
    let inert = if with_pitch {
        Some(json!({"pitch": it}))
    } else {
        None
    };
    let x0 = g.rng.r4(-0.8, 0.8);
    let y0 = g.rng.r4(0.3, 0.7);
    let ta = g.body(
        "twin_a",
        mt,
        [x0, y0, 1.0],
        &dofs,
        inert.clone(),
        [0.0, it, 0.0],
    );
    let tb = g.body("twin_b", mt, [x0, -y0, 1.0], &dofs, inert, [0.0, it, 0.0]);
    let k = g.rng.log_u(1e3, 1e6);
    let c = g.damping_for(k, mt);
    let kr = g.rng.log_u(1e2, 1e5);
    let cr = g.damping_for(kr, it);
    let to_ground = g.rng.p(0.5);
    for (t, name, y) in [(ta, "twin_a", y0), (tb, "twin_b", -y0)] {
        let to = if to_ground {
            Att::Ground
        } else {
            Att::Body(p, Some([x0, y, 0.7]))
        };
        g.spring(
            &format!("{name}_mount"),
            Att::Body(t, None),
            to,
            Ax::Default,
            k,
            c,
        );
        if with_pitch {
            let to = if to_ground {
                Att::Ground
            } else {
                Att::Body(p, None)
            };
            g.spring(
                &format!("{name}_pitch_mount"),
                Att::Body(t, None),
                to,
                Ax::Rot(1),
                kr,
                cr,
            );
        }
    }
    g.out_point("acceleration", ta, None, Ax::Default);
    g.out_point("acceleration", tb, None, Ax::Default);
    g.out_point("displacement", p, Some([0.3, 0.2, 0.9]), Ax::Default);
    let extra = g.rng.below(3);
    g.random_outputs(extra);
    g.finish()
}

fn decoupled(seed: u64) -> Value {
    let mut g = Builder::new(seed, (0.1, 0.5));
    let ms = g.rng.r4(300.0, 2000.0);
    let (ixx, iyy, izz) = (
        g.rng.r4(100.0, 600.0),
        g.rng.r4(300.0, 2000.0),
        g.rng.r4(300.0, 2500.0),
    );
    let mut dofs = vec!["surge", "heave", "roll", "pitch", "yaw"];
    for a in (1..dofs.len()).rev() {
        let b = g.rng.below(a + 1);
        dofs.swap(a, b);
    }
    let c = g.body(
        "chassis",
        ms,
        [0.1, 0.0, 0.6],
        &dofs,
        Some(json!({"roll": ixx, "pitch": iyy, "yaw": izz})),
        [ixx, iyy, izz],
    );
    let tags = ["fl", "fr", "rl", "rr"];
    let pos = [(1.2, 0.75), (1.2, -0.75), (-1.4, 0.8), (-1.4, -0.8)];
    for (i, (x, y)) in pos.iter().enumerate() {
        let tmp_r959 = g.rng.r4(20.0, 60.0);
        g.body(
            &format!("wheel_{}", tags[i]),
            tmp_r959,
            [*x, *y, 0.3],
            &["heave"],
            None,
            [0.0; 3],
        );
    }
    for (i, (x, y)) in pos.iter().enumerate() {
        let k = g.rng.r4(1.2e4, 4e4);
        g.dspring(
            &format!("susp_{}", tags[i]),
            Att::Body(c, Some([*x, *y, 0.5])),
            Att::Body(1 + i, None),
            Ax::Default,
            k,
        );
        let kt = g.rng.r4(1.5e5, 3e5);
        let ct = if g.rng.p(0.5) {
            0.0
        } else {
            g.rng.r4(50.0, 500.0)
        };
        g.contact(
            &format!("tyre_{}", tags[i]),
            1 + i,
            Some([*x, *y, 0.0]),
            &format!("road_{}", tags[i]),
            1,
            kt,
            ct,
        );
    }
    // yaw and surge: held only by elements no road input reaches
    let ky = g.rng.log_u(1e3, 1e6);
    g.dspring(
        "yaw_holder",
        Att::Body(c, None),
        Att::Ground,
        Ax::Rot(2),
        ky,
    );
    let kx = g.rng.log_u(1e3, 1e6);
    g.dspring(
        "surge_holder",
        Att::Body(c, None),
        Att::Ground,
        Ax::Dir([1.0, 0.0, 0.0]),
        kx,
    );
    // an isolated body held only to ground
    let mi = g.rng.log_u(0.5, 200.0);
    let idofs: Vec<&str> = if g.rng.p(0.5) {
        vec!["heave", "roll"]
    } else {
        vec!["sway", "yaw", "heave"]
    };
    let rots: Vec<usize> = idofs.iter().filter_map(|d| rot_index(d)).collect();
    let (inertia, irot) = g.random_inertia(mi, &rots, false);
    let cg = [g.rng.r4(-1.0, 1.0), g.rng.r4(-0.5, 0.5), g.rng.r4(0.8, 1.4)];
    let iso = g.body("iso", mi, cg, &idofs, inertia, irot);
    for d in idofs.iter() {
        let di = dof_index(d).unwrap();
        let k = g.rng.log_u(1e2, 1e6);
        let ax = if di < 3 {
            let mut e = [0.0; 3];
            e[di] = 1.0;
            Ax::Dir(e)
        } else {
            Ax::Rot(di - 3)
        };
        g.dspring(
            &format!("iso_{d}_holder"),
            Att::Body(iso, None),
            Att::Ground,
            ax,
            k,
        );
    }
    g.out_angle("angle", c, 2);
    g.out_point("velocity", c, None, Ax::Dir([1.0, 0.0, 0.0]));
    g.out_point("acceleration", iso, None, Ax::Default);
    g.out_point("acceleration", c, Some([0.5, 0.3, 0.9]), Ax::Default);
    let extra = g.rng.below(3);
    g.random_outputs(extra);
    g.finish()
}

fn badly_scaled(seed: u64) -> Value {
    let mut g = Builder::new(seed, (0.05, 0.3));
    let ms = g.rng.r4(2000.0, 5000.0);
    let roll = g.rng.p(0.5);
    let (ixx, iyy) = (ms * g.rng.r4(0.2, 0.6), ms * g.rng.r4(1.0, 3.0));
    let dofs: Vec<&str> = if roll {
        vec!["heave", "roll", "pitch"]
    } else {
        vec!["heave", "pitch"]
    };
    let b = g.body(
        "body",
        ms,
        [0.0, 0.0, 1.0],
        &dofs,
        Some(json!({"roll": ixx, "pitch": iyy})),
        [ixx, iyy, 0.0],
    );
    let nw = if roll { 4 } else { 2 + g.rng.below(2) };
    let pos = [(2.0, 0.9), (-2.0, -0.9), (2.0, -0.9), (-2.0, 0.9)];
    for i in 0..nw {
        let (x, y) = pos[i];
        let tmp_r1012 = g.rng.r4(0.1, 0.5);
        let w = g.body(
            &format!("w{i}"),
            tmp_r1012,
            [x, y, 0.3],
            &["heave"],
            None,
            [0.0; 3],
        );
        let ks = g.rng.log_u(1e2, 1e3);
        let cs = g.rng.r4(10.0, 100.0);
        g.spring(
            &format!("soft{i}"),
            Att::Body(b, Some([x, y, 0.8])),
            Att::Body(w, None),
            Ax::Default,
            ks,
            cs,
        );
        let kt = g.rng.log_u(1e7, 1e8);
        let ct = if g.rng.p(0.5) {
            0.0
        } else {
            g.rng.r4(1.0, 10.0)
        };
        g.contact(
            &format!("tyre{i}"),
            w,
            Some([x, y, 0.0]),
            &format!("road_{i}"),
            1,
            kt,
            ct,
        );
    }
    let probe = g.body("probe", 0.1, [0.5, 0.2, 1.5], &["heave"], None, [0.0; 3]);
    let kp = g.rng.log_u(1e7, 1e8);
    let cp = g.rng.r4(1.0, 10.0);
    g.spring(
        "stiff_mount",
        Att::Body(probe, None),
        Att::Body(b, Some([0.5, 0.2, 1.2])),
        Ax::Default,
        kp,
        cp,
    );
    g.out_point("acceleration", b, None, Ax::Default);
    g.out_point("acceleration", probe, None, Ax::Default);
    g.out_spring("force", 0);
    g.out_contact("force", 0);
    g.finish()
}

fn truck(seed: u64) -> Value {
    let mut g = Builder::new(seed, (0.1, 0.5));
    let mc = g.rng.r4(5000.0, 12000.0);
    let ch = g.body(
        "chassis",
        mc,
        [0.0, 0.0, 1.1],
        &["heave", "roll", "pitch"],
        Some(json!({"roll": mc * 0.7, "pitch": mc * 6.0, "yaw": mc * 6.5})),
        [mc * 0.7, mc * 6.0, 0.0],
    );
    let xs = g.rng.r4(2.8, 3.6);
    let xd = -g.rng.r4(1.2, 2.2);
    let tmp_r1037 = g.rng.r4(500.0, 900.0);
    let sa = g.body(
        "steer_axle",
        tmp_r1037,
        [xs, 0.0, 0.5],
        &["heave", "roll"],
        Some(json!({"roll": 350.0})),
        [350.0, 0.0, 0.0],
    );
    let tmp_r1038 = g.rng.r4(900.0, 1400.0);
    let da = g.body(
        "drive_axle",
        tmp_r1038,
        [xd, 0.0, 0.5],
        &["heave", "roll"],
        Some(json!({"roll": 600.0})),
        [600.0, 0.0, 0.0],
    );
    for (ax, x, k, tag) in [(sa, xs, 3e5, "steer"), (da, xd, 4.5e5, "drive")] {
        for (side, y) in [("left", 0.9), ("right", -0.9)] {
            let c = g.rng.r4(1e4, 2.5e4);
            g.spring(
                &format!("{tag}_{side}_spring"),
                Att::Body(ch, Some([x, y, 0.9])),
                Att::Body(ax, Some([x, y, 0.5])),
                Ax::Default,
                k,
                c,
            );
        }
    }
    let tmp_r1045 = g.rng.r4(2e4, 8e4);
    g.bar("steer_arb", 0, 1, tmp_r1045);
    let kt = g.rng.r4(7e5, 1e6);
    let ct = if g.rng.p(0.5) {
        0.0
    } else {
        g.rng.r4(100.0, 500.0)
    };
    g.contact(
        "steer_left_tyre",
        sa,
        Some([xs, 1.0, 0.0]),
        "road_steer_left",
        1,
        kt,
        ct,
    );
    g.contact(
        "steer_right_tyre",
        sa,
        Some([xs, -1.0, 0.0]),
        "road_steer_right",
        1,
        kt,
        ct,
    );
    // dual tyres: two contacts on one input at one x
    for (side, s) in [("left", 1.0), ("right", -1.0)] {
        for (pos, y) in [("inner", 0.85), ("outer", 1.15)] {
            let track = if g.rng.p(0.7) { 1 } else { 0 };
            g.contact(
                &format!("drive_{side}_{pos}_tyre"),
                da,
                Some([xd, s * y, 0.0]),
                &format!("road_drive_{side}"),
                track,
                kt,
                ct,
            );
        }
    }
    g.out_point("acceleration", ch, Some([xs + 0.5, 0.5, 1.6]), Ax::Default);
    g.out_angle("angular_acceleration", ch, 0);
    g.out_contact("force", 3);
    g.out_spring("deflection", 2);
    g.finish()
}

// ---------------------------------------------------------------------------
// legality
// ---------------------------------------------------------------------------

/// Independent legality checks; Err(reason) if the model must be regenerated.
pub fn check_legal(v: &Value, need_decay: bool) -> Result<(), String> {
    let r = Reference::from_json(v)?;
    if r.n > 36 {
        return Err(format!("{} DOFs", r.n));
    }
    let ni = r.n_inputs();
    if ni == 0 || ni > 8 {
        return Err(format!("{ni} inputs"));
    }
    // free rigid-body mode: holding rows (stiffness > 0), columns scaled to unit length
    let rows: Vec<&nalgebra::DVector<f64>> = r
        .elements
        .iter()
        .filter(|e| e.kind != "actuator" && e.stiffness > 0.0)
        .map(|e| &e.row)
        .collect();
    if rows.len() < r.n {
        return Err("fewer holding elements than DOFs".into());
    }
    let mut a = nalgebra::DMatrix::<f64>::zeros(rows.len(), r.n);
    for (i, row) in rows.iter().enumerate() {
        a.set_row(i, &row.transpose());
    }
    for j in 0..r.n {
        let cn = a.column(j).norm();
        if cn == 0.0 {
            return Err(format!("coordinate {} not held", r.coord_names[j]));
        }
        a.column_mut(j).scale_mut(1.0 / cn);
    }
    let sv = a.svd(false, false).singular_values;
    let smax = sv.iter().cloned().fold(0.0, f64::max);
    let smin = sv.iter().cloned().fold(f64::INFINITY, f64::min);
    if !(smin >= 1e-6 * smax) {
        return Err(format!("free rigid-body mode: σmin/σmax = {}", smin / smax));
    }
    // every element acts on some free motion (relative to its geometry)
    for e in &r.elements {
        if e.row.amax() < 1e-6 {
            return Err(format!("{} acts on (almost) no free motion", e.name));
        }
    }
    if need_decay {
        for p in r.poles() {
            if !(p.re < -1e-7 * p.norm()) {
                return Err(format!("mode does not decay: {p}"));
            }
        }
    }
    Ok(())
}

pub fn generate(seed: u64) -> Vehicle {
    let mut pick = Rng::new(seed.wrapping_mul(0xD1B5_4A32_D192_ED03) ^ 0x5851_F42D_4C95_7F2D);
    let r = pick.below(100);
    let family: &'static str = match r {
        0..=29 => "random",
        30..=34 => "random_light_damping",
        35..=37 => "random_undamped",
        38..=49 => "mirror_car",
        50..=57 => "twin_bodies",
        58..=65 => "decoupled",
        66..=73 => "badly_scaled",
        74..=81 => "full_car_7dof",
        82..=87 => "quarter_car",
        88..=93 => "truck_dual_tyres",
        _ => "actuated_half_car",
    };
    for attempt in 0..200u64 {
        let s = pick.next_u64() ^ attempt;
        let json = match family {
            "random" => random_family(s, (0.05, 0.6)),
            "random_light_damping" => random_family(s, (1e-4, 1e-3)),
            "random_undamped" => random_family(s, (0.0, 0.0)),
            "mirror_car" => mirror_car(s),
            "twin_bodies" => twin_bodies(s),
            "decoupled" => decoupled(s),
            "badly_scaled" => badly_scaled(s),
            "full_car_7dof" => full_car(s),
            "quarter_car" => quarter_car(s),
            "truck_dual_tyres" => truck(s),
            _ => actuated_half_car(s),
        };
        let mut json = json;
        json["name"] = json!(format!("oracle {family} seed {seed}"));
        if check_legal(&json, family_is_damped(family)).is_ok() {
            return Vehicle { json, family, seed };
        }
    }
    panic!("generate({seed}): no legal {family} model in 200 attempts");
}

/// Like `generate`, but only from the given families (tries successive seeds).
pub fn generate_from(seed: u64, families: &[&str]) -> Vehicle {
    let mut s = seed;
    loop {
        let v = generate(s);
        if families.contains(&v.family) {
            return v;
        }
        s = s.wrapping_add(0x9E37_79B9);
    }
}

pub fn vehicle_strategy() -> impl proptest::strategy::Strategy<Value = Vehicle> {
    use proptest::strategy::Strategy;
    proptest::num::u64::ANY.prop_map(generate)
}
