//! Independent reference assembler for `multibody` models (energy method) and
//! direct second-order frequency-response solves.
//!
//! Written from the model-file specification only.  Generalised coordinates q:
//! every free DOF of every body, bodies in file order, DOFs in the order listed
//! in the body's `dofs` array.  Translations are of the centre of mass, rotations
//! are small angles about +x (roll), +y (pitch), +z (yaw); a body point P moves by
//! u_G + θ × (P − G).
//!
//! T = ½ q'ᵀ M q',  V = ½ Σ k (d·q − e·u)²,  D = ½ Σ c (d·q' − e·u')²,
//! so  M q'' + C q' + K q = K_i u + C_i u' + F_a f.

use nalgebra::{DMatrix, DVector};
use num_complex::Complex;
use serde_json::Value;

pub type C64 = Complex<f64>;

pub const DOF_NAMES: [&str; 6] = ["surge", "sway", "heave", "roll", "pitch", "yaw"];

// ---------------------------------------------------------------------------
// geometry helpers (also used by the generator)
// ---------------------------------------------------------------------------

pub fn dof_index(name: &str) -> Option<usize> {
    DOF_NAMES.iter().position(|d| *d == name)
}

pub fn rot_index(name: &str) -> Option<usize> {
    match name {
        "roll" => Some(0),
        "pitch" => Some(1),
        "yaw" => Some(2),
        _ => None,
    }
}

pub fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

pub fn normalise(v: [f64; 3]) -> Option<[f64; 3]> {
    let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    if !(n > 0.0) || !n.is_finite() {
        return None;
    }
    Some([v[0] / n, v[1] / n, v[2] / n])
}

/// Coefficients, per body DOF (in `dofs` order), of the displacement of point `p`
/// of a body with centre `cg` along unit direction `n`.
pub fn point_coeffs(cg: [f64; 3], dofs: &[usize], p: [f64; 3], n: [f64; 3]) -> Vec<f64> {
    let r = [p[0] - cg[0], p[1] - cg[1], p[2] - cg[2]];
    let rn = cross(r, n); // n·(θ×r) = θ·(r×n)
    dofs.iter()
        .map(|&d| match d {
            0 => n[0],
            1 => n[1],
            2 => n[2],
            3 => rn[0],
            4 => rn[1],
            _ => rn[2],
        })
        .collect()
}

/// Coefficients of the rotation of a body about unit direction `a`.
pub fn rot_coeffs(dofs: &[usize], a: [f64; 3]) -> Vec<f64> {
    dofs.iter()
        .map(|&d| if d >= 3 { a[d - 3] } else { 0.0 })
        .collect()
}

// ---------------------------------------------------------------------------
// double-double arithmetic (for the extended-precision response)
// ---------------------------------------------------------------------------

#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DD {
    pub hi: f64,
    pub lo: f64,
}

#[inline]
fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let bb = s - a;
    (s, (a - (s - bb)) + (b - bb))
}
#[inline]
fn quick_two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    (s, b - (s - a))
}
#[inline]
fn two_prod(a: f64, b: f64) -> (f64, f64) {
    let p = a * b;
    (p, a.mul_add(b, -p))
}

impl DD {
    pub const ZERO: DD = DD { hi: 0.0, lo: 0.0 };
    pub fn new(a: f64) -> DD {
        DD { hi: a, lo: 0.0 }
    }
    #[inline]
    pub fn add(self, o: DD) -> DD {
        let (s, e) = two_sum(self.hi, o.hi);
        let (t, f) = two_sum(self.lo, o.lo);
        let (s, e) = quick_two_sum(s, e + t);
        let (s, e) = quick_two_sum(s, e + f);
        DD { hi: s, lo: e }
    }
    #[inline]
    pub fn neg(self) -> DD {
        DD {
            hi: -self.hi,
            lo: -self.lo,
        }
    }
    #[inline]
    pub fn sub(self, o: DD) -> DD {
        self.add(o.neg())
    }
    #[inline]
    pub fn mul(self, o: DD) -> DD {
        let (p, e) = two_prod(self.hi, o.hi);
        let e = e + (self.hi * o.lo + self.lo * o.hi);
        let (s, e) = quick_two_sum(p, e);
        DD { hi: s, lo: e }
    }
    #[inline]
    pub fn mul_f(self, b: f64) -> DD {
        let (p, e) = two_prod(self.hi, b);
        let (s, e) = quick_two_sum(p, e + self.lo * b);
        DD { hi: s, lo: e }
    }
    pub fn to_f64(self) -> f64 {
        self.hi + self.lo
    }
}

#[derive(Clone, Copy, Debug, Default)]
pub struct CDD {
    pub re: DD,
    pub im: DD,
}

impl CDD {
    pub const ZERO: CDD = CDD {
        re: DD::ZERO,
        im: DD::ZERO,
    };
    pub fn from_c(c: C64) -> CDD {
        CDD {
            re: DD::new(c.re),
            im: DD::new(c.im),
        }
    }
    #[inline]
    pub fn add(self, o: CDD) -> CDD {
        CDD {
            re: self.re.add(o.re),
            im: self.im.add(o.im),
        }
    }
    #[inline]
    pub fn sub(self, o: CDD) -> CDD {
        CDD {
            re: self.re.sub(o.re),
            im: self.im.sub(o.im),
        }
    }
    #[inline]
    pub fn mul(self, o: CDD) -> CDD {
        CDD {
            re: self.re.mul(o.re).sub(self.im.mul(o.im)),
            im: self.re.mul(o.im).add(self.im.mul(o.re)),
        }
    }
    pub fn to_c(self) -> C64 {
        C64::new(self.re.to_f64(), self.im.to_f64())
    }
}

/// 2π in double-double.
const TWO_PI_DD: DD = DD {
    hi: 6.283185307179586,
    lo: 2.4492935982947064e-16,
};

// ---------------------------------------------------------------------------
// model
// ---------------------------------------------------------------------------

#[derive(Clone, Debug)]
pub struct Body {
    pub name: String,
    pub mass: f64,
    pub cg: [f64; 3],
    pub inertia: [[f64; 3]; 3],
    /// DOF indices (0..6: surge, sway, heave, roll, pitch, yaw) in file order.
    pub dofs: Vec<usize>,
    /// Index of this body's first coordinate in q.
    pub offset: usize,
}

#[derive(Clone, Debug)]
pub struct RoadInput {
    pub name: String,
    /// x of the (first) contact on this input (m)
    pub x: f64,
    /// left track (true) or right track (false)
    pub left: bool,
    /// lateral position (m) used for the isotropic track width
    pub y: f64,
    /// contacts on this input
    pub contacts: Vec<String>,
}

/// y = cq·q + cv·q' + ca·q'' + du·u + eu·u' + df·f
#[derive(Clone, Debug)]
pub struct OutputMap {
    pub name: String,
    pub cq: DVector<f64>,
    pub cv: DVector<f64>,
    pub ca: DVector<f64>,
    pub du: DVector<f64>,
    pub eu: DVector<f64>,
    pub df: DVector<f64>,
    /// true for displacement-type outputs whose static gain may be non-zero
    pub is_default: bool,
}

#[derive(Clone, Debug)]
pub struct ElementRow {
    pub name: String,
    /// "spring", "torsional_spring", "anti_roll_bar", "contact", "actuator"
    pub kind: &'static str,
    pub row: DVector<f64>,
    pub stiffness: f64,
    pub damping: f64,
}

#[derive(Clone, Debug)]
pub struct Reference {
    pub n: usize,
    pub bodies: Vec<Body>,
    pub coord_names: Vec<String>,
    pub m: DMatrix<f64>,
    pub c: DMatrix<f64>,
    pub k: DMatrix<f64>,
    /// n × n_road
    pub ki: DMatrix<f64>,
    pub ci: DMatrix<f64>,
    /// n × n_act
    pub fa: DMatrix<f64>,
    pub road_inputs: Vec<RoadInput>,
    pub actuators: Vec<String>,
    pub outputs: Vec<OutputMap>,
    /// stacked output maps (ny × n, ny × n_road, ny × n_act)
    pub cq: DMatrix<f64>,
    pub cv: DMatrix<f64>,
    pub ca: DMatrix<f64>,
    pub du: DMatrix<f64>,
    pub eu: DMatrix<f64>,
    pub df: DMatrix<f64>,
    /// every spring / bar / contact / actuator deflection row (unweighted)
    pub elements: Vec<ElementRow>,
}

fn err<T>(s: impl Into<String>) -> Result<T, String> {
    Err(s.into())
}

fn get_f64(v: &Value, key: &str, ctx: &str) -> Result<Option<f64>, String> {
    match v.get(key) {
        None | Some(Value::Null) => Ok(None),
        Some(x) => x
            .as_f64()
            .map(Some)
            .ok_or_else(|| format!("{ctx}.{key}: not a number")),
    }
}

fn get_vec3(v: &Value, key: &str, ctx: &str) -> Result<Option<[f64; 3]>, String> {
    match v.get(key) {
        None | Some(Value::Null) => Ok(None),
        Some(Value::Array(a)) if a.len() == 3 => {
            let mut out = [0.0; 3];
            for i in 0..3 {
                out[i] = a[i]
                    .as_f64()
                    .ok_or_else(|| format!("{ctx}.{key}[{i}]: not a number"))?;
            }
            Ok(Some(out))
        }
        Some(_) => err(format!("{ctx}.{key}: expected a 3-vector")),
    }
}

fn get_str<'a>(v: &'a Value, key: &str) -> Option<&'a str> {
    v.get(key).and_then(|x| x.as_str())
}

enum Axis {
    Dir([f64; 3]),
    Rot([f64; 3]),
}

fn parse_axis(v: &Value, ctx: &str) -> Result<Axis, String> {
    match v.get("axis") {
        None | Some(Value::Null) => Ok(Axis::Dir([0.0, 0.0, 1.0])),
        Some(Value::String(s)) => match rot_index(s) {
            Some(i) => {
                let mut a = [0.0; 3];
                a[i] = 1.0;
                Ok(Axis::Rot(a))
            }
            None => err(format!("{ctx}.axis: unknown axis name {s:?}")),
        },
        Some(_) => {
            let a = get_vec3(v, "axis", ctx)?.unwrap();
            normalise(a)
                .map(Axis::Dir)
                .ok_or_else(|| format!("{ctx}.axis: zero vector"))
        }
    }
}

impl Reference {
    /// Accepts either a whole model file (with a `multibody` key) or the
    /// `multibody` object itself.
    pub fn from_json(v: &Value) -> Result<Reference, String> {
        let mb = v.get("multibody").unwrap_or(v);
        let arr = |key: &str| -> Vec<Value> {
            mb.get(key)
                .and_then(|x| x.as_array())
                .cloned()
                .unwrap_or_default()
        };

        let mut names = std::collections::HashSet::new();
        let mut claim = |n: &str| -> Result<(), String> {
            if !names.insert(n.to_string()) {
                return err(format!("duplicate name {n:?}"));
            }
            Ok(())
        };

        // ---- bodies
        let mut bodies: Vec<Body> = Vec::new();
        let mut offset = 0;
        for (i, b) in arr("bodies").iter().enumerate() {
            let ctx = format!("bodies[{i}]");
            let name = get_str(b, "name")
                .ok_or_else(|| format!("{ctx}.name missing"))?
                .to_string();
            claim(&name)?;
            let mass =
                get_f64(b, "mass_kg", &ctx)?.ok_or_else(|| format!("{ctx}.mass_kg missing"))?;
            if !(mass > 0.0) {
                return err(format!("{ctx}.mass_kg must be > 0"));
            }
            let cg = get_vec3(b, "cg_m", &ctx)?.unwrap_or([0.0; 3]);
            let mut dofs = Vec::new();
            for d in b
                .get("dofs")
                .and_then(|x| x.as_array())
                .ok_or_else(|| format!("{ctx}.dofs missing"))?
            {
                let s = d
                    .as_str()
                    .ok_or_else(|| format!("{ctx}.dofs: not a string"))?;
                let di = dof_index(s).ok_or_else(|| format!("{ctx}.dofs: unknown dof {s:?}"))?;
                if dofs.contains(&di) {
                    return err(format!("{ctx}.dofs: duplicate {s}"));
                }
                dofs.push(di);
            }
            if dofs.is_empty() {
                return err(format!("{ctx}: body with no DOF"));
            }
            let mut inertia = [[f64::NAN; 3]; 3];
            let mut have = [false; 3];
            if let Some(iv) = b.get("inertia_kg_m2") {
                if let Some(t) = iv.get("tensor") {
                    let rows = t
                        .as_array()
                        .ok_or_else(|| format!("{ctx}.inertia tensor"))?;
                    if rows.len() != 3 {
                        return err(format!("{ctx}.inertia tensor must be 3x3"));
                    }
                    for r in 0..3 {
                        let row = rows[r]
                            .as_array()
                            .ok_or_else(|| format!("{ctx}.inertia tensor"))?;
                        if row.len() != 3 {
                            return err(format!("{ctx}.inertia tensor must be 3x3"));
                        }
                        for c in 0..3 {
                            inertia[r][c] = row[c]
                                .as_f64()
                                .ok_or_else(|| format!("{ctx}.inertia tensor"))?;
                        }
                    }
                    have = [true; 3];
                } else {
                    for (j, key) in ["roll", "pitch", "yaw"].iter().enumerate() {
                        if let Some(x) = get_f64(iv, key, &ctx)? {
                            inertia[j][j] = x;
                            have[j] = true;
                        }
                    }
                    for r in 0..3 {
                        for c in 0..3 {
                            if r != c {
                                inertia[r][c] = 0.0;
                            }
                        }
                    }
                }
            }
            for &d in &dofs {
                if d >= 3 && !have[d - 3] {
                    return err(format!("{ctx}: rotation {} without inertia", DOF_NAMES[d]));
                }
            }
            let nd = dofs.len();
            bodies.push(Body {
                name,
                mass,
                cg,
                inertia,
                dofs,
                offset,
            });
            offset += nd;
        }
        let n = offset;
        if n == 0 {
            return err("no bodies");
        }
        let body_idx = |name: &str| bodies.iter().position(|b| b.name == name);
        let coord_names: Vec<String> = bodies
            .iter()
            .flat_map(|b| {
                b.dofs
                    .iter()
                    .map(move |&d| format!("{}_{}", b.name, DOF_NAMES[d]))
            })
            .collect();

        // full-length rows
        let point_row = |bi: usize, p: [f64; 3], nvec: [f64; 3]| -> DVector<f64> {
            let b = &bodies[bi];
            let mut r = DVector::zeros(n);
            for (j, c) in point_coeffs(b.cg, &b.dofs, p, nvec).into_iter().enumerate() {
                r[b.offset + j] = c;
            }
            r
        };
        let rot_row = |bi: usize, a: [f64; 3]| -> DVector<f64> {
            let b = &bodies[bi];
            let mut r = DVector::zeros(n);
            for (j, c) in rot_coeffs(&b.dofs, a).into_iter().enumerate() {
                r[b.offset + j] = c;
            }
            r
        };
        // attachment: None = ground, Some((body, point))
        let attach = |v: Option<&Value>, ctx: &str| -> Result<Option<(usize, [f64; 3])>, String> {
            match v {
                None => Ok(None),
                Some(Value::String(s)) if s == "ground" => Ok(None),
                Some(Value::Null) => Ok(None),
                Some(o @ Value::Object(_)) => {
                    let bn = get_str(o, "body").ok_or_else(|| format!("{ctx}.body missing"))?;
                    if bn == "ground" {
                        return Ok(None);
                    }
                    let bi = body_idx(bn).ok_or_else(|| format!("{ctx}.body: no body {bn:?}"))?;
                    let p = get_vec3(o, "at_m", ctx)?.unwrap_or(bodies[bi].cg);
                    Ok(Some((bi, p)))
                }
                Some(_) => err(format!("{ctx}: expected \"ground\" or {{\"body\":..}}")),
            }
        };
        let two_point_row = |from: Option<(usize, [f64; 3])>,
                             to: Option<(usize, [f64; 3])>,
                             axis: &Axis|
         -> DVector<f64> {
            let mut r = DVector::zeros(n);
            for (sign, a) in [(1.0, from), (-1.0, to)] {
                if let Some((bi, p)) = a {
                    let rr = match axis {
                        Axis::Dir(nv) => point_row(bi, p, *nv),
                        Axis::Rot(av) => rot_row(bi, *av),
                    };
                    r += rr * sign;
                }
            }
            r
        };

        // ---- mass matrix
        let mut m = DMatrix::zeros(n, n);
        for b in &bodies {
            for (i, &di) in b.dofs.iter().enumerate() {
                for (j, &dj) in b.dofs.iter().enumerate() {
                    let v = if di < 3 || dj < 3 {
                        if di == dj {
                            b.mass
                        } else {
                            0.0
                        }
                    } else {
                        b.inertia[di - 3][dj - 3]
                    };
                    m[(b.offset + i, b.offset + j)] = v;
                }
            }
        }
        for b in &bodies {
            // symmetric & positive definite on the free rotations
            let rot: Vec<usize> = b.dofs.iter().filter(|&&d| d >= 3).map(|d| d - 3).collect();
            for &a in &rot {
                for &c in &rot {
                    if (b.inertia[a][c] - b.inertia[c][a]).abs()
                        > 1e-9 * (b.inertia[a][a].abs() + b.inertia[c][c].abs())
                    {
                        return err(format!("body {}: inertia tensor not symmetric", b.name));
                    }
                }
            }
        }
        if m.clone().cholesky().is_none() {
            return err("mass matrix not positive definite");
        }

        let mut k = DMatrix::zeros(n, n);
        let mut c = DMatrix::zeros(n, n);
        let mut elements: Vec<ElementRow> = Vec::new();

        // ---- springs
        struct SpringInfo {
            name: String,
            row: DVector<f64>,
            k: f64,
            c: f64,
        }
        let mut springs: Vec<SpringInfo> = Vec::new();
        for (i, s) in arr("springs").iter().enumerate() {
            let ctx = format!("springs[{i}]");
            let name = get_str(s, "name")
                .ok_or_else(|| format!("{ctx}.name missing"))?
                .to_string();
            claim(&name)?;
            let from = attach(s.get("from"), &format!("{ctx}.from"))?;
            let to = attach(s.get("to"), &format!("{ctx}.to"))?;
            if let (Some(a), Some(b)) = (from, to) {
                if a.0 == b.0 {
                    return err(format!("{ctx}: spring between a body and itself"));
                }
            }
            let axis = parse_axis(s, &ctx)?;
            let ks = get_f64(s, "stiffness_n_per_m", &ctx)?.unwrap_or(0.0);
            let cs = get_f64(s, "damping_n_s_per_m", &ctx)?.unwrap_or(0.0);
            let row = two_point_row(from, to, &axis);
            if row.amax() == 0.0 {
                return err(format!("{ctx}: spring acts on no free motion"));
            }
            k += &row * row.transpose() * ks;
            c += &row * row.transpose() * cs;
            elements.push(ElementRow {
                name: name.clone(),
                kind: if matches!(axis, Axis::Rot(_)) {
                    "torsional_spring"
                } else {
                    "spring"
                },
                row: row.clone(),
                stiffness: ks,
                damping: cs,
            });
            springs.push(SpringInfo {
                name,
                row,
                k: ks,
                c: cs,
            });
        }
        let spring_idx = |name: &str| springs.iter().position(|s| s.name == name);

        // ---- anti-roll bars
        struct BarInfo {
            name: String,
            row: DVector<f64>,
            k: f64,
        }
        let mut bars: Vec<BarInfo> = Vec::new();
        for (i, a) in arr("anti_roll_bars").iter().enumerate() {
            let ctx = format!("anti_roll_bars[{i}]");
            let name = get_str(a, "name")
                .ok_or_else(|| format!("{ctx}.name missing"))?
                .to_string();
            claim(&name)?;
            let l = get_str(a, "left").ok_or_else(|| format!("{ctx}.left missing"))?;
            let r = get_str(a, "right").ok_or_else(|| format!("{ctx}.right missing"))?;
            let li = spring_idx(l).ok_or_else(|| format!("{ctx}.left: no spring {l:?}"))?;
            let ri = spring_idx(r).ok_or_else(|| format!("{ctx}.right: no spring {r:?}"))?;
            let kb = get_f64(a, "stiffness_n_per_m", &ctx)?.unwrap_or(0.0);
            let row = &springs[li].row - &springs[ri].row;
            k += &row * row.transpose() * kb;
            elements.push(ElementRow {
                name: name.clone(),
                kind: "anti_roll_bar",
                row: row.clone(),
                stiffness: kb,
                damping: 0.0,
            });
            bars.push(BarInfo { name, row, k: kb });
        }

        // ---- contacts
        struct ContactInfo {
            name: String,
            row: DVector<f64>,
            input: usize,
            k: f64,
            c: f64,
        }
        let mut road_inputs: Vec<RoadInput> = Vec::new();
        let mut contacts: Vec<ContactInfo> = Vec::new();
        for (i, ct) in arr("contacts").iter().enumerate() {
            let ctx = format!("contacts[{i}]");
            let name = get_str(ct, "name")
                .ok_or_else(|| format!("{ctx}.name missing"))?
                .to_string();
            claim(&name)?;
            let bn = get_str(ct, "body").ok_or_else(|| format!("{ctx}.body missing"))?;
            let bi = body_idx(bn).ok_or_else(|| format!("{ctx}.body: no body {bn:?}"))?;
            let p = get_vec3(ct, "at_m", &ctx)?.unwrap_or(bodies[bi].cg);
            let input = get_str(ct, "input")
                .ok_or_else(|| format!("{ctx}.input missing"))?
                .to_string();
            let (left, y) = match ct.get("track") {
                None | Some(Value::Null) => (p[1] >= 0.0, p[1]),
                Some(Value::String(s)) if s == "left" => (true, p[1]),
                Some(Value::String(s)) if s == "right" => (false, p[1]),
                Some(Value::Number(x)) => {
                    let y = x.as_f64().unwrap();
                    (y >= 0.0, y)
                }
                Some(_) => return err(format!("{ctx}.track: expected left, right or a number")),
            };
            let kc = get_f64(ct, "stiffness_n_per_m", &ctx)?.unwrap_or(0.0);
            let cc = get_f64(ct, "damping_n_s_per_m", &ctx)?.unwrap_or(0.0);
            let row = point_row(bi, p, [0.0, 0.0, 1.0]);
            if row.amax() == 0.0 {
                return err(format!("{ctx}: contact acts on no free motion"));
            }
            let ii = match road_inputs.iter().position(|r| r.name == input) {
                Some(ii) => {
                    if (road_inputs[ii].x - p[0]).abs() > 1e-9 {
                        return err(format!(
                            "{ctx}: contacts share input {input:?} at different x"
                        ));
                    }
                    road_inputs[ii].contacts.push(name.clone());
                    ii
                }
                None => {
                    road_inputs.push(RoadInput {
                        name: input.clone(),
                        x: p[0],
                        left,
                        y,
                        contacts: vec![name.clone()],
                    });
                    road_inputs.len() - 1
                }
            };
            k += &row * row.transpose() * kc;
            c += &row * row.transpose() * cc;
            elements.push(ElementRow {
                name: name.clone(),
                kind: "contact",
                row: row.clone(),
                stiffness: kc,
                damping: cc,
            });
            contacts.push(ContactInfo {
                name,
                row,
                input: ii,
                k: kc,
                c: cc,
            });
        }
        for r in &road_inputs {
            claim(&r.name)?;
        }
        let nr = road_inputs.len();
        let mut ki = DMatrix::zeros(n, nr);
        let mut ci = DMatrix::zeros(n, nr);
        for ct in &contacts {
            for a in 0..n {
                ki[(a, ct.input)] += ct.k * ct.row[a];
                ci[(a, ct.input)] += ct.c * ct.row[a];
            }
        }

        // ---- actuators
        let mut actuators = Vec::new();
        let mut fa_cols: Vec<DVector<f64>> = Vec::new();
        for (i, a) in arr("actuators").iter().enumerate() {
            let ctx = format!("actuators[{i}]");
            let name = get_str(a, "name")
                .ok_or_else(|| format!("{ctx}.name missing"))?
                .to_string();
            claim(&name)?;
            let from = attach(a.get("from"), &format!("{ctx}.from"))?;
            let to = attach(a.get("to"), &format!("{ctx}.to"))?;
            let axis = parse_axis(a, &ctx)?;
            let row = two_point_row(from, to, &axis);
            if row.amax() == 0.0 {
                return err(format!("{ctx}: actuator acts on no free motion"));
            }
            elements.push(ElementRow {
                name: name.clone(),
                kind: "actuator",
                row: row.clone(),
                stiffness: 0.0,
                damping: 0.0,
            });
            actuators.push(name);
            fa_cols.push(row);
        }
        let na = actuators.len();
        let mut fa = DMatrix::zeros(n, na);
        for (j, col) in fa_cols.iter().enumerate() {
            fa.set_column(j, col);
        }

        // ---- outputs
        let zero_n = DVector::<f64>::zeros(n);
        let zero_r = DVector::<f64>::zeros(nr);
        let zero_a = DVector::<f64>::zeros(na);
        let mk = |name: String,
                  cq: DVector<f64>,
                  cv: DVector<f64>,
                  ca: DVector<f64>,
                  du: DVector<f64>,
                  eu: DVector<f64>,
                  is_default: bool| OutputMap {
            name,
            cq,
            cv,
            ca,
            du,
            eu,
            df: zero_a.clone(),
            is_default,
        };
        let mut outputs: Vec<OutputMap> = Vec::new();
        for (i, o) in arr("outputs").iter().enumerate() {
            let ctx = format!("outputs[{i}]");
            let name = get_str(o, "name")
                .ok_or_else(|| format!("{ctx}.name missing"))?
                .to_string();
            claim(&name)?;
            let kind = get_str(o, "kind").ok_or_else(|| format!("{ctx}.kind missing"))?;
            let order = match kind {
                "displacement" | "angle" | "deflection" => 0,
                "velocity" | "angular_velocity" | "deflection_rate" => 1,
                "acceleration" | "angular_acceleration" => 2,
                "force" => 3,
                _ => return err(format!("{ctx}.kind: unknown {kind:?}")),
            };
            let place =
                |row: DVector<f64>, order: usize| -> (DVector<f64>, DVector<f64>, DVector<f64>) {
                    match order {
                        0 => (row, zero_n.clone(), zero_n.clone()),
                        1 => (zero_n.clone(), row, zero_n.clone()),
                        _ => (zero_n.clone(), zero_n.clone(), row),
                    }
                };
            match kind {
                "displacement"
                | "velocity"
                | "acceleration"
                | "angle"
                | "angular_velocity"
                | "angular_acceleration" => {
                    let bn = get_str(o, "body").ok_or_else(|| format!("{ctx}.body missing"))?;
                    let bi = body_idx(bn).ok_or_else(|| format!("{ctx}.body: no body {bn:?}"))?;
                    let row = if kind.starts_with("angle") || kind.starts_with("angular") {
                        let a = match o.get("axis") {
                            Some(Value::String(s)) => {
                                let ri =
                                    rot_index(s).ok_or_else(|| format!("{ctx}.axis: {s:?}"))?;
                                let mut a = [0.0; 3];
                                a[ri] = 1.0;
                                a
                            }
                            Some(Value::Array(_)) => normalise(get_vec3(o, "axis", &ctx)?.unwrap())
                                .ok_or_else(|| format!("{ctx}.axis: zero"))?,
                            _ => {
                                return err(format!(
                                    "{ctx}.axis: a rotation output needs roll/pitch/yaw"
                                ))
                            }
                        };
                        rot_row(bi, a)
                    } else {
                        let p = get_vec3(o, "at_m", &ctx)?.unwrap_or(bodies[bi].cg);
                        let nv = match parse_axis(o, &ctx)? {
                            Axis::Dir(d) => d,
                            Axis::Rot(_) => {
                                return err(format!("{ctx}.axis: point output needs a direction"))
                            }
                        };
                        point_row(bi, p, nv)
                    };
                    let (cq, cv, ca) = place(row, order);
                    outputs.push(mk(name, cq, cv, ca, zero_r.clone(), zero_r.clone(), false));
                }
                "deflection" | "deflection_rate" | "force" => {
                    if let Some(sn) = get_str(o, "spring") {
                        if let Some(si) = spring_idx(sn) {
                            let s = &springs[si];
                            let (cq, cv) = match order {
                                0 => (s.row.clone(), zero_n.clone()),
                                1 => (zero_n.clone(), s.row.clone()),
                                _ => (&s.row * s.k, &s.row * s.c),
                            };
                            outputs.push(mk(
                                name,
                                cq,
                                cv,
                                zero_n.clone(),
                                zero_r.clone(),
                                zero_r.clone(),
                                false,
                            ));
                        } else if let Some(b) = bars.iter().find(|b| b.name == sn) {
                            let (cq, cv) = match order {
                                0 => (b.row.clone(), zero_n.clone()),
                                1 => (zero_n.clone(), b.row.clone()),
                                _ => (&b.row * b.k, zero_n.clone()),
                            };
                            outputs.push(mk(
                                name,
                                cq,
                                cv,
                                zero_n.clone(),
                                zero_r.clone(),
                                zero_r.clone(),
                                false,
                            ));
                        } else {
                            return err(format!("{ctx}.spring: no spring {sn:?}"));
                        }
                    } else if let Some(cn) = get_str(o, "contact") {
                        let ct = contacts
                            .iter()
                            .find(|c| c.name == cn)
                            .ok_or_else(|| format!("{ctx}.contact: no contact {cn:?}"))?;
                        let mut e = zero_r.clone();
                        e[ct.input] = 1.0;
                        let (cq, cv, du, eu) = match order {
                            0 => (ct.row.clone(), zero_n.clone(), -&e, zero_r.clone()),
                            1 => (zero_n.clone(), ct.row.clone(), zero_r.clone(), -&e),
                            _ => (&ct.row * (-ct.k), &ct.row * (-ct.c), &e * ct.k, &e * ct.c),
                        };
                        outputs.push(mk(name, cq, cv, zero_n.clone(), du, eu, false));
                    } else {
                        return err(format!("{ctx}: needs spring or contact"));
                    }
                }
                _ => unreachable!(),
            }
        }

        let default_outputs = mb
            .get("default_outputs")
            .and_then(|x| x.as_bool())
            .unwrap_or(true);
        if default_outputs {
            let mut defs: Vec<OutputMap> = Vec::new();
            for b in &bodies {
                for (j, &d) in b.dofs.iter().enumerate() {
                    let mut row = zero_n.clone();
                    row[b.offset + j] = 1.0;
                    let base = format!("{}_{}", b.name, DOF_NAMES[d]);
                    defs.push(mk(
                        base.clone(),
                        row.clone(),
                        zero_n.clone(),
                        zero_n.clone(),
                        zero_r.clone(),
                        zero_r.clone(),
                        true,
                    ));
                    defs.push(mk(
                        format!("{base}_vel"),
                        zero_n.clone(),
                        row.clone(),
                        zero_n.clone(),
                        zero_r.clone(),
                        zero_r.clone(),
                        true,
                    ));
                    defs.push(mk(
                        format!("{base}_accel"),
                        zero_n.clone(),
                        zero_n.clone(),
                        row.clone(),
                        zero_r.clone(),
                        zero_r.clone(),
                        true,
                    ));
                }
            }
            for s in &springs {
                defs.push(mk(
                    format!("{}_deflection", s.name),
                    s.row.clone(),
                    zero_n.clone(),
                    zero_n.clone(),
                    zero_r.clone(),
                    zero_r.clone(),
                    true,
                ));
                defs.push(mk(
                    format!("{}_deflection_rate", s.name),
                    zero_n.clone(),
                    s.row.clone(),
                    zero_n.clone(),
                    zero_r.clone(),
                    zero_r.clone(),
                    true,
                ));
                defs.push(mk(
                    format!("{}_force", s.name),
                    &s.row * s.k,
                    &s.row * s.c,
                    zero_n.clone(),
                    zero_r.clone(),
                    zero_r.clone(),
                    true,
                ));
            }
            for b in &bars {
                defs.push(mk(
                    format!("{}_force", b.name),
                    &b.row * b.k,
                    zero_n.clone(),
                    zero_n.clone(),
                    zero_r.clone(),
                    zero_r.clone(),
                    true,
                ));
            }
            for ct in &contacts {
                let mut e = zero_r.clone();
                e[ct.input] = 1.0;
                defs.push(mk(
                    format!("{}_deflection", ct.name),
                    ct.row.clone(),
                    zero_n.clone(),
                    zero_n.clone(),
                    -&e,
                    zero_r.clone(),
                    true,
                ));
                defs.push(mk(
                    format!("{}_force", ct.name),
                    &ct.row * (-ct.k),
                    &ct.row * (-ct.c),
                    zero_n.clone(),
                    &e * ct.k,
                    &e * ct.c,
                    true,
                ));
            }
            for d in defs {
                claim(&d.name)?;
                outputs.push(d);
            }
        }

        let ny = outputs.len();
        let mut cq = DMatrix::zeros(ny, n);
        let mut cv = DMatrix::zeros(ny, n);
        let mut ca = DMatrix::zeros(ny, n);
        let mut du = DMatrix::zeros(ny, nr);
        let mut eu = DMatrix::zeros(ny, nr);
        let df = DMatrix::zeros(ny, na);
        for (i, o) in outputs.iter().enumerate() {
            cq.set_row(i, &o.cq.transpose());
            cv.set_row(i, &o.cv.transpose());
            ca.set_row(i, &o.ca.transpose());
            du.set_row(i, &o.du.transpose());
            eu.set_row(i, &o.eu.transpose());
        }

        Ok(Reference {
            n,
            bodies,
            coord_names,
            m,
            c,
            k,
            ki,
            ci,
            fa,
            road_inputs,
            actuators,
            outputs,
            cq,
            cv,
            ca,
            du,
            eu,
            df,
            elements,
        })
    }

    pub fn n_road(&self) -> usize {
        self.road_inputs.len()
    }
    pub fn n_inputs(&self) -> usize {
        self.road_inputs.len() + self.actuators.len()
    }

    /// Road inputs in order of first appearance among contacts, then actuators.
    pub fn input_names(&self) -> Vec<String> {
        self.road_inputs
            .iter()
            .map(|r| r.name.clone())
            .chain(self.actuators.iter().cloned())
            .collect()
    }

    /// Explicit outputs in file order, then the default outputs.
    pub fn output_names(&self) -> Vec<String> {
        self.outputs.iter().map(|o| o.name.clone()).collect()
    }

    pub fn output_index(&self, name: &str) -> Option<usize> {
        self.outputs.iter().position(|o| o.name == name)
    }
    pub fn input_index(&self, name: &str) -> Option<usize> {
        self.input_names().iter().position(|o| o == name)
    }

    /// (M, C, K) in the coordinate order of `coord_names`.
    pub fn matrices(&self) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
        (self.m.clone(), self.c.clone(), self.k.clone())
    }

    /// Input matrix of all inputs at zero frequency / velocity parts:
    /// generalised force = bk·[u; f] + bc·[u'; 0]
    pub fn input_matrices(&self) -> (DMatrix<f64>, DMatrix<f64>) {
        let n = self.n;
        let nr = self.n_road();
        let ni = self.n_inputs();
        let mut bk = DMatrix::zeros(n, ni);
        let mut bc = DMatrix::zeros(n, ni);
        bk.view_mut((0, 0), (n, nr)).copy_from(&self.ki);
        bk.view_mut((0, nr), (n, ni - nr)).copy_from(&self.fa);
        bc.view_mut((0, 0), (n, nr)).copy_from(&self.ci);
        (bk, bc)
    }

    // ------------------------------------------------------------------
    // frequency response
    // ------------------------------------------------------------------

    /// A(jω) = K − ω²M + jωC in double (rounded) and double-double.
    fn dyn_matrix(&self, freq_hz: f64) -> (DMatrix<C64>, Vec<CDD>) {
        let n = self.n;
        let w = TWO_PI_DD.mul_f(freq_hz);
        let w2 = w.mul(w);
        let mut a = DMatrix::zeros(n, n);
        let mut add = vec![CDD::ZERO; n * n];
        for j in 0..n {
            for i in 0..n {
                let re = DD::new(self.k[(i, j)]).sub(w2.mul_f(self.m[(i, j)]));
                let im = w.mul_f(self.c[(i, j)]);
                let z = CDD { re, im };
                add[i + j * n] = z;
                a[(i, j)] = z.to_c();
            }
        }
        (a, add)
    }

    /// Right-hand sides (n × n_inputs) in double-double.
    fn rhs(&self, freq_hz: f64) -> Vec<CDD> {
        let n = self.n;
        let nr = self.n_road();
        let ni = self.n_inputs();
        let w = TWO_PI_DD.mul_f(freq_hz);
        let mut b = vec![CDD::ZERO; n * ni];
        for j in 0..ni {
            for i in 0..n {
                b[i + j * n] = if j < nr {
                    CDD {
                        re: DD::new(self.ki[(i, j)]),
                        im: w.mul_f(self.ci[(i, j)]),
                    }
                } else {
                    CDD {
                        re: DD::new(self.fa[(i, j - nr)]),
                        im: DD::ZERO,
                    }
                };
            }
        }
        b
    }

    /// Solve A Q = B; `iters` steps of refinement with double-double residuals.
    /// Returns Q as (hi, lo) parts and the last correction's max-norm per column.
    fn solve_q(
        &self,
        freq_hz: f64,
        iters: usize,
    ) -> Result<(DMatrix<C64>, DMatrix<C64>, Vec<f64>), String> {
        let n = self.n;
        let ni = self.n_inputs();
        let (a, add) = self.dyn_matrix(freq_hz);
        let b = self.rhs(freq_hz);
        let lu = a.lu();
        let mut bm = DMatrix::<C64>::zeros(n, ni);
        for j in 0..ni {
            for i in 0..n {
                bm[(i, j)] = b[i + j * n].to_c();
            }
        }
        // pivot check
        let u = lu.u();
        let mut umax: f64 = 0.0;
        let mut umin = f64::INFINITY;
        for i in 0..n {
            let v = u[(i, i)].norm();
            umax = umax.max(v);
            umin = umin.min(v);
        }
        if !(umin > 1e-300) || umin < 1e-17 * umax {
            return err(format!("dynamic matrix singular at {freq_hz} Hz (pole)"));
        }
        let mut hi = lu
            .solve(&bm)
            .ok_or_else(|| format!("singular at {freq_hz} Hz"))?;
        let mut lo = DMatrix::<C64>::zeros(n, ni);
        let mut last_corr = vec![0.0; ni];
        for _ in 0..iters {
            // r = b − A(hi + lo) in double-double
            let mut r = DMatrix::<C64>::zeros(n, ni);
            for j in 0..ni {
                for i in 0..n {
                    let mut acc = b[i + j * n];
                    for k in 0..n {
                        let aik = add[i + k * n];
                        let xk = CDD {
                            re: DD {
                                hi: hi[(k, j)].re,
                                lo: 0.0,
                            }
                            .add(DD::new(lo[(k, j)].re)),
                            im: DD {
                                hi: hi[(k, j)].im,
                                lo: 0.0,
                            }
                            .add(DD::new(lo[(k, j)].im)),
                        };
                        acc = acc.sub(aik.mul(xk));
                    }
                    r[(i, j)] = acc.to_c();
                }
            }
            let d = lu.solve(&r).ok_or("singular")?;
            for j in 0..ni {
                let mut m: f64 = 0.0;
                for i in 0..n {
                    m = m.max(d[(i, j)].norm());
                    // (hi + lo) += d, renormalised
                    let re = DD {
                        hi: hi[(i, j)].re,
                        lo: lo[(i, j)].re,
                    }
                    .add(DD::new(d[(i, j)].re));
                    let im = DD {
                        hi: hi[(i, j)].im,
                        lo: lo[(i, j)].im,
                    }
                    .add(DD::new(d[(i, j)].im));
                    hi[(i, j)] = C64::new(re.hi, im.hi);
                    lo[(i, j)] = C64::new(re.lo, im.lo);
                }
                last_corr[j] = m;
            }
        }
        Ok((hi, lo, last_corr))
    }

    /// Outputs from Q (double-double Q = hi + lo): H = (Cq + jωCv − ω²Ca) Q + [Du + jωEu, Df].
    fn outputs_from_q(
        &self,
        freq_hz: f64,
        hi: &DMatrix<C64>,
        lo: &DMatrix<C64>,
        rows: &[usize],
        extended: bool,
    ) -> DMatrix<C64> {
        let n = self.n;
        let nr = self.n_road();
        let ni = self.n_inputs();
        let w = TWO_PI_DD.mul_f(freq_hz);
        let w2 = w.mul(w);
        let mut h = DMatrix::<C64>::zeros(rows.len(), ni);
        if !extended {
            let wf = w.to_f64();
            let w2f = w2.to_f64();
            let q = hi + lo;
            for (ii, &o) in rows.iter().enumerate() {
                let mut row = DMatrix::<C64>::zeros(1, n);
                for k in 0..n {
                    row[(0, k)] = C64::new(
                        self.cq[(o, k)] - w2f * self.ca[(o, k)],
                        wf * self.cv[(o, k)],
                    );
                }
                let hr = &row * &q;
                for j in 0..ni {
                    let mut v = hr[(0, j)];
                    if j < nr {
                        v += C64::new(self.du[(o, j)], wf * self.eu[(o, j)]);
                    } else {
                        v += C64::new(self.df[(o, j - nr)], 0.0);
                    }
                    h[(ii, j)] = v;
                }
            }
            return h;
        }
        for (ii, &o) in rows.iter().enumerate() {
            let coef: Vec<CDD> = (0..n)
                .map(|k| CDD {
                    re: DD::new(self.cq[(o, k)]).sub(w2.mul_f(self.ca[(o, k)])),
                    im: w.mul_f(self.cv[(o, k)]),
                })
                .collect();
            for j in 0..ni {
                let mut acc = if j < nr {
                    CDD {
                        re: DD::new(self.du[(o, j)]),
                        im: w.mul_f(self.eu[(o, j)]),
                    }
                } else {
                    CDD {
                        re: DD::new(self.df[(o, j - nr)]),
                        im: DD::ZERO,
                    }
                };
                for k in 0..n {
                    let x = CDD {
                        re: DD::new(hi[(k, j)].re).add(DD::new(lo[(k, j)].re)),
                        im: DD::new(hi[(k, j)].im).add(DD::new(lo[(k, j)].im)),
                    };
                    acc = acc.add(coef[k].mul(x));
                }
                h[(ii, j)] = acc.to_c();
            }
        }
        h
    }

    /// H(j2πf), outputs × inputs (road inputs then actuators), by the direct
    /// second-order solve with one step of iterative refinement (residual in
    /// double-double).
    pub fn response(&self, freq_hz: f64) -> Result<DMatrix<C64>, String> {
        let rows: Vec<usize> = (0..self.outputs.len()).collect();
        self.response_rows(freq_hz, &rows)
    }

    /// As `response`, only the given output rows.
    pub fn response_rows(&self, freq_hz: f64, rows: &[usize]) -> Result<DMatrix<C64>, String> {
        let (hi, lo, _) = self.solve_q(freq_hz, 1)?;
        // outputs summed in double-double from the refined (hi + lo) Q, so that
        // differences of nearly equal motions (deflections at low frequency)
        // keep their accuracy
        Ok(self.outputs_from_q(freq_hz, &hi, &lo, rows, true))
    }

    /// Q (n × inputs) and H rows, plus a per-entry magnitude scale of the terms
    /// summed into H (used to decide "zero by structure").
    pub fn response_rows_with_scale(
        &self,
        freq_hz: f64,
        rows: &[usize],
    ) -> Result<(DMatrix<C64>, DMatrix<f64>), String> {
        let (hi, lo, _) = self.solve_q(freq_hz, 1)?;
        let h = self.outputs_from_q(freq_hz, &hi, &lo, rows, true);
        let n = self.n;
        let nr = self.n_road();
        let ni = self.n_inputs();
        let w = 2.0 * std::f64::consts::PI * freq_hz;
        let mut s = DMatrix::<f64>::zeros(rows.len(), ni);
        for j in 0..ni {
            let qmax = (0..n).map(|k| hi[(k, j)].norm()).fold(0.0, f64::max);
            for (ii, &o) in rows.iter().enumerate() {
                let mut acc = 0.0;
                for k in 0..n {
                    acc += (self.cq[(o, k)].abs()
                        + w * self.cv[(o, k)].abs()
                        + w * w * self.ca[(o, k)].abs())
                        * qmax;
                }
                if j < nr {
                    acc += self.du[(o, j)].abs() + w * self.eu[(o, j)].abs();
                }
                s[(ii, j)] = acc;
            }
        }
        Ok((h, s))
    }

    /// H computed with Q refined to double-double accuracy (3 refinement steps,
    /// residuals and the dynamic matrix in double-double) and the outputs summed
    /// in double-double: accurate to ~cond·1e-32 (then rounded to f64).
    pub fn response_extended(&self, freq_hz: f64) -> Result<DMatrix<C64>, String> {
        let rows: Vec<usize> = (0..self.outputs.len()).collect();
        let (hi, lo, _) = self.solve_q(freq_hz, 3)?;
        Ok(self.outputs_from_q(freq_hz, &hi, &lo, &rows, true))
    }

    /// Element-wise estimate of the absolute error of `response(f)`:
    /// |response − response_extended| + 4ε|H|.
    pub fn response_error_bounds(&self, freq_hz: f64) -> Result<DMatrix<f64>, String> {
        let h = self.response(freq_hz)?;
        let he = self.response_extended(freq_hz)?;
        Ok(DMatrix::from_fn(h.nrows(), h.ncols(), |i, j| {
            (h[(i, j)] - he[(i, j)]).norm() + 4.0 * f64::EPSILON * he[(i, j)].norm()
        }))
    }

    /// Largest absolute error estimate over all entries of `response(f)` (same
    /// units as H; compare with `max |H|` for a relative figure).  Returns +inf at
    /// a pole.
    pub fn response_error_bound(&self, freq_hz: f64) -> f64 {
        match self.response_error_bounds(freq_hz) {
            Ok(b) => b.iter().cloned().fold(0.0, f64::max),
            Err(_) => f64::INFINITY,
        }
    }

    /// H(0): K Q = K_i U (road) / F_a (actuators); outputs Cq Q + Du.
    /// None if K is singular.
    pub fn static_gain(&self) -> Option<DMatrix<f64>> {
        let h = self.response_extended(0.0).ok()?;
        Some(h.map(|z| z.re))
    }

    /// Per static-gain entry (outputs × road inputs), how far the model's own rounding can move
    /// it: a relative ε in every entry of K, K_i and the output rows, carried to H(0) by
    /// W = C_q K⁻¹, 8ε (|W| (|K| |Q| + |K_i|) + |C_q| |Q| + |D_u|). A static gain below it is
    /// the data's rounding: it may be 0 or not, and either reading is an honest answer.
    pub fn static_gain_floor(&self) -> Option<DMatrix<f64>> {
        let q = self.k.clone().lu().solve(&self.ki)?;
        let wt = self.k.transpose().lu().solve(&self.cq.transpose())?;
        let abs = |m: &DMatrix<f64>| m.map(f64::abs);
        let carried = abs(&wt).transpose() * (abs(&self.k) * abs(&q) + abs(&self.ki));
        let direct = abs(&self.cq) * abs(&q) + abs(&self.du);
        Some((carried + direct) * (8.0 * f64::EPSILON))
    }

    /// Undamped natural frequencies (Hz), ascending: K v = ω² M v.
    pub fn undamped_frequencies_hz(&self) -> Vec<f64> {
        let l = self.m.clone().cholesky().expect("M positive definite").l();
        // S = L⁻¹ K L⁻ᵀ
        let x = l.solve_lower_triangular(&self.k).unwrap();
        let s = l.solve_lower_triangular(&x.transpose()).unwrap();
        let s = (&s + s.transpose()) * 0.5;
        let e = s.symmetric_eigen();
        let mut f: Vec<f64> = e
            .eigenvalues
            .iter()
            .map(|&lam| lam.max(0.0).sqrt() / (2.0 * std::f64::consts::PI))
            .collect();
        f.sort_by(|a, b| a.partial_cmp(b).unwrap());
        f
    }

    /// Roots of det(s²M + sC + K) (rad/s), through the symmetric-scaled companion
    /// form [[0, I], [−L⁻¹KL⁻ᵀ, −L⁻¹CL⁻ᵀ]] (M = LLᵀ), balanced, real Schur.
    pub fn poles(&self) -> Vec<C64> {
        let n = self.n;
        let l = self.m.clone().cholesky().expect("M positive definite").l();
        let sym = |a: &DMatrix<f64>| {
            let x = l.solve_lower_triangular(a).unwrap();
            let s = l.solve_lower_triangular(&x.transpose()).unwrap();
            (&s + s.transpose()) * 0.5
        };
        let ks = sym(&self.k);
        let cs = sym(&self.c);
        let mut a = DMatrix::<f64>::zeros(2 * n, 2 * n);
        for i in 0..n {
            a[(i, n + i)] = 1.0;
            for j in 0..n {
                a[(n + i, j)] = -ks[(i, j)];
                a[(n + i, n + j)] = -cs[(i, j)];
            }
        }
        balance(&mut a);
        let norm = a.norm().max(1e-300);
        match nalgebra::linalg::Schur::try_new(a.clone(), f64::EPSILON, 1_000_000) {
            Some(s) => s.complex_eigenvalues().iter().cloned().collect(),
            None => {
                // fall back: tiny shift to break a stagnating iteration
                let shifted = &a + DMatrix::<f64>::identity(2 * n, 2 * n) * (1e-3 * norm);
                let s = nalgebra::linalg::Schur::try_new(shifted, f64::EPSILON, 1_000_000)
                    .expect("Schur failed");
                s.complex_eigenvalues()
                    .iter()
                    .map(|z| z - 1e-3 * norm)
                    .collect()
            }
        }
    }

    /// High-frequency expansion H(s) = Σ_p Y_p s^p (road columns only), for
    /// p = 1, 0, −1, −2 (index 0..4), each with an element-wise magnitude bound
    /// of the terms summed (to decide "zero by structure").
    pub fn high_freq_coeffs(&self) -> Vec<(DMatrix<f64>, DMatrix<f64>)> {
        let n = self.n;
        let chol = self.m.clone().cholesky().expect("M positive definite");
        let minv = chol.inverse();
        let am = |x: &DMatrix<f64>| x.map(|v| v.abs());
        let (c, k) = (&self.c, &self.k);
        // P_k, k = 2..5 (and bounds)
        let p2 = minv.clone();
        let p3 = -(&minv * c * &minv);
        let p4 = -(&minv * (c * &p3 + k * &p2));
        let p5 = -(&minv * (c * &p4 + k * &p3));
        let ami = am(&minv);
        let b2 = ami.clone();
        let b3 = &ami * am(c) * &ami;
        let b4 = &ami * (am(c) * &b3 + am(k) * &b2);
        let b5 = &ami * (am(c) * &b4 + am(k) * &b3);
        let (ki, ci) = (&self.ki, &self.ci);
        let (aki, aci) = (am(ki), am(ci));
        let r1 = &p2 * ci;
        let r2 = &p2 * ki + &p3 * ci;
        let r3 = &p3 * ki + &p4 * ci;
        let r4 = &p4 * ki + &p5 * ci;
        let s1 = &b2 * &aci;
        let s2 = &b2 * &aki + &b3 * &aci;
        let s3 = &b3 * &aki + &b4 * &aci;
        let s4 = &b4 * &aki + &b5 * &aci;
        let (cq, cv, ca) = (&self.cq, &self.cv, &self.ca);
        let (acq, acv, aca) = (am(cq), am(cv), am(ca));
        let _ = n;
        vec![
            (ca * &r1 + &self.eu, &aca * &s1 + am(&self.eu)),
            (
                cv * &r1 + ca * &r2 + &self.du,
                &acv * &s1 + &aca * &s2 + am(&self.du),
            ),
            (
                cq * &r1 + cv * &r2 + ca * &r3,
                &acq * &s1 + &acv * &s2 + &aca * &s3,
            ),
            (
                cq * &r2 + cv * &r3 + ca * &r4,
                &acq * &s2 + &acv * &s3 + &aca * &s4,
            ),
        ]
    }
}

/// Parlett–Reinsch diagonal balancing (powers of 2), in place.
fn balance(a: &mut DMatrix<f64>) {
    let n = a.nrows();
    let radix = 2.0f64;
    loop {
        let mut done = true;
        for i in 0..n {
            let mut c = 0.0;
            let mut r = 0.0;
            for j in 0..n {
                if j != i {
                    c += a[(j, i)].abs();
                    r += a[(i, j)].abs();
                }
            }
            if c == 0.0 || r == 0.0 {
                continue;
            }
            let s = c + r;
            let mut f = 1.0;
            let mut cc = c;
            let g0 = r / radix;
            while cc < g0 {
                f *= radix;
                cc *= radix * radix;
            }
            let g1 = r * radix;
            while cc > g1 {
                f /= radix;
                cc /= radix * radix;
            }
            if (c * f + r / f) < 0.95 * s {
                done = false;
                for j in 0..n {
                    a[(i, j)] /= f;
                }
                for j in 0..n {
                    a[(j, i)] *= f;
                }
            }
        }
        if done {
            break;
        }
    }
}
