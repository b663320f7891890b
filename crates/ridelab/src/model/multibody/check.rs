//! The multibody file's rules: every value in range, every name unique and every reference
//! resolved, each output kind with the fields it needs (and none it ignores), and nothing free:
//! a body motion that no spring or contact resists is a rigid-body mode, refused by name.

use std::collections::HashSet;

use super::assemble::{inertia_tensor, Assembled};
use super::{Axis, End, Multibody, OutputKind, MAX_DOFS};
use crate::error::{Error, Result};
use crate::model::file::{check as check_value, invalid, DAMPING, INERTIA, MASS, STIFFNESS};

/// At most this many inputs (road contacts and actuators) and outputs: the frequency response
/// holds outputs × inputs complex numbers per frequency.
pub const MAX_INPUTS: usize = 64;
/// See [`MAX_INPUTS`].
pub const MAX_OUTPUTS: usize = 4096;

const P: &str = "multibody";

fn parse(file: &str, message: String) -> Error {
    Error::Parse {
        file: file.to_string(),
        message,
    }
}

fn point(file: &str, path: &str, p: &[f64; 3]) -> Result<()> {
    for (k, v) in p.iter().enumerate() {
        if !v.is_finite() || v.abs() > 100.0 {
            return Err(invalid(
                file,
                &format!("{path}[{k}]"),
                v,
                "must be a finite coordinate in m with |x| <= 100",
            ));
        }
    }
    Ok(())
}

fn axis(file: &str, path: &str, a: &Axis) -> Result<()> {
    if let Axis::Direction(n) = a {
        let l = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
        if !(l.is_finite() && l > 1e-9) {
            return Err(invalid(
                file,
                path,
                format!("{n:?}"),
                "must be a nonzero finite direction [x, y, z] (it is normalised)",
            ));
        }
    }
    Ok(())
}

/// The one rule for every name in a multibody file (bodies, elements, outputs and road inputs):
/// letters, digits, '_' and '-', at most [`MAX_NAME_CHARS`]. Names become CSV headers, JSON keys
/// and parts of `output:input` and `body.field=value` keys, whose separators they must not hold.
pub(crate) fn name_rule(file: &str, path: &str, n: &str) -> Result<()> {
    let ok = !n.is_empty()
        && n.chars().count() <= MAX_NAME_CHARS
        && n.chars()
            .all(|c| c.is_alphanumeric() || c == '_' || c == '-');
    if ok {
        return Ok(());
    }
    Err(invalid(
        file,
        path,
        format!("{n:?}"),
        &format!("must be a name of 1 to {MAX_NAME_CHARS} letters, digits, '_' or '-' (no spaces or punctuation: names become CSV columns and parts of 'output:input' and 'name.field=value' keys)"),
    ))
}

/// See [`name_rule`].
pub const MAX_NAME_CHARS: usize = 64;

fn unique<'a>(file: &str, what: &str, names: impl Iterator<Item = &'a str>) -> Result<()> {
    let mut seen = HashSet::new();
    for (i, n) in names.enumerate() {
        name_rule(file, &format!("{P}.{what}[{i}].name"), n)?;
        if !seen.insert(n) {
            return Err(invalid(
                file,
                &format!("{P}.{what}[{i}].name"),
                n,
                &format!("must be unique among the {what}"),
            ));
        }
    }
    Ok(())
}

/// Values, names and references.
pub(super) fn check(mb: &Multibody, file: &str) -> Result<()> {
    if mb.bodies.is_empty() {
        return Err(parse(file, format!("{P}.bodies: needs at least one body")));
    }
    check_names_unique(mb, file)?;
    let cx = Refs { mb, file };
    check_bodies(mb, file)?;
    check_springs(&cx)?;
    check_anti_roll_bars(mb, file)?;
    check_contacts(&cx)?;
    check_tracks(mb, file)?;
    check_actuators(&cx)?;
    check_inputs(mb, file)?;
    check_outputs(mb, file)
}

/// Element names are unique within their kind.
fn check_names_unique(mb: &Multibody, file: &str) -> Result<()> {
    unique(file, "bodies", mb.bodies.iter().map(|b| b.name.as_str()))?;
    unique(file, "springs", mb.springs.iter().map(|s| s.name.as_str()))?;
    unique(
        file,
        "anti_roll_bars",
        mb.anti_roll_bars.iter().map(|s| s.name.as_str()),
    )?;
    unique(
        file,
        "contacts",
        mb.contacts.iter().map(|s| s.name.as_str()),
    )?;
    unique(
        file,
        "actuators",
        mb.actuators.iter().map(|s| s.name.as_str()),
    )?;
    unique(file, "outputs", mb.outputs.iter().map(|s| s.name.as_str()))?;
    Ok(())
}

/// What an element refers to: a body by name, an end (ground or a point of a body).
struct Refs<'a> {
    mb: &'a Multibody,
    file: &'a str,
}

impl Refs<'_> {
    fn body_index(&self, path: &str, name: &str) -> Result<usize> {
        let (mb, file) = (self.mb, self.file);
        mb.bodies
            .iter()
            .position(|b| b.name == name)
            .ok_or_else(|| {
                invalid(
                    file,
                    path,
                    name,
                    &format!(
                        "must name a body (bodies: {})",
                        mb.bodies
                            .iter()
                            .map(|b| b.name.as_str())
                            .collect::<Vec<_>>()
                            .join(", ")
                    ),
                )
            })
    }

    fn end(&self, path: &str, e: &End) -> Result<Option<usize>> {
        match e {
            End::Ground => Ok(None),
            End::Body { body, at_m } => {
                let bi = self.body_index(&format!("{path}.body"), body)?;
                if let Some(p) = at_m {
                    point(self.file, &format!("{path}.at_m"), p)?;
                }
                Ok(Some(bi))
            }
        }
    }
}

/// Bodies: a name that is not `ground`, a mass, DOFs listed once, a moment of inertia for every
/// free rotation; at most [`MAX_DOFS`] DOFs in all.
fn check_bodies(mb: &Multibody, file: &str) -> Result<()> {
    let mut n_dofs = 0;
    for (i, b) in mb.bodies.iter().enumerate() {
        let path = format!("{P}.bodies[{i}]");
        if b.name == "ground" {
            return Err(invalid(
                file,
                &format!("{path}.name"),
                "ground",
                "is reserved for the fixed frame",
            ));
        }
        check_value(file, &format!("{path}.mass_kg"), b.mass_kg, &MASS)?;
        point(file, &format!("{path}.cg_m"), &b.cg_m)?;
        if b.dofs.is_empty() {
            return Err(invalid(
                file,
                &format!("{path}.dofs"),
                "[]",
                &format!("body '{}' needs at least one DOF (surge, sway, heave, roll, pitch, yaw); a body that cannot move is ground", b.name),
            ));
        }
        let mut seen = HashSet::new();
        for d in &b.dofs {
            if !seen.insert(*d) {
                return Err(invalid(
                    file,
                    &format!("{path}.dofs"),
                    d.name(),
                    "is listed twice",
                ));
            }
        }
        n_dofs += b.dofs.len();
        if let Some(inr) = &b.inertia_kg_m2 {
            let ipath = format!("{path}.inertia_kg_m2");
            if let Some(t) = inr.tensor {
                if inr.roll.is_some() || inr.pitch.is_some() || inr.yaw.is_some() {
                    return Err(parse(file, format!("{ipath}: give either 'tensor' or the moments 'roll', 'pitch', 'yaw', not both")));
                }
                check_tensor(file, &format!("{ipath}.tensor"), &t)?;
                for (i, row) in t.iter().enumerate() {
                    if row[i] < INERTIA.min {
                        check_value(file, &format!("{ipath}.tensor[{i}][{i}]"), row[i], &INERTIA)?;
                    }
                }
            }
            for (k, v) in [("roll", inr.roll), ("pitch", inr.pitch), ("yaw", inr.yaw)] {
                if let Some(v) = v {
                    check_value(file, &format!("{ipath}.{k}"), v, &INERTIA)?;
                }
            }
        }
        let t = inertia_tensor(b);
        for d in b.dofs.iter().filter(|d| d.is_rotation()) {
            let k = d.index() - 3;
            if t[k][k] <= 0.0 {
                return Err(parse(
                    file,
                    format!("{path}.inertia_kg_m2.{}: missing: body '{}' is free in {} and needs its moment of inertia (kg m^2)", d.name(), b.name, d.name()),
                ));
            }
        }
    }
    if n_dofs > MAX_DOFS {
        return Err(parse(file, format!("{P}.bodies: {n_dofs} DOFs; a model may have at most {MAX_DOFS} (the solvers are dense)")));
    }
    Ok(())
}

/// Springs (and dampers): two different ends, an axis, a stiffness or a damping, and a free
/// motion to act on.
fn check_springs(cx: &Refs) -> Result<()> {
    let (mb, file) = (cx.mb, cx.file);
    for (i, s) in mb.springs.iter().enumerate() {
        let path = format!("{P}.springs[{i}]");
        let a = cx.end(&format!("{path}.from"), &s.from)?;
        let b = cx.end(&format!("{path}.to"), &s.to)?;
        ends_differ(file, &path, a, b)?;
        axis(file, &format!("{path}.axis"), &s.axis)?;
        check_value(
            file,
            &format!("{path}.stiffness_n_per_m"),
            s.stiffness_n_per_m,
            &NONNEG_STIFFNESS,
        )?;
        check_value(
            file,
            &format!("{path}.damping_n_s_per_m"),
            s.damping_n_s_per_m,
            &DAMPING,
        )?;
        if s.stiffness_n_per_m == 0.0 && s.damping_n_s_per_m == 0.0 {
            return Err(invalid(
                file,
                &format!("{path}.stiffness_n_per_m"),
                0,
                "a spring needs a stiffness or a damping above 0",
            ));
        }
        if mb.spring_row_at(i).iter().all(|v| *v == 0.0) {
            return Err(invalid(
                file,
                &path,
                &s.name,
                "acts on no free motion of its bodies (its axis is held at both ends); free a DOF or change the axis",
            ));
        }
    }
    Ok(())
}

/// Anti-roll bars: two different springs and a stiffness.
fn check_anti_roll_bars(mb: &Multibody, file: &str) -> Result<()> {
    for (i, r) in mb.anti_roll_bars.iter().enumerate() {
        let path = format!("{P}.anti_roll_bars[{i}]");
        for (k, name) in [("left", &r.left), ("right", &r.right)] {
            if !mb.springs.iter().any(|s| &s.name == name) {
                return Err(invalid(
                    file,
                    &format!("{path}.{k}"),
                    name,
                    "must name a spring",
                ));
            }
        }
        if r.left == r.right {
            return Err(invalid(
                file,
                &format!("{path}.right"),
                &r.right,
                "must differ from 'left'",
            ));
        }
        check_value(
            file,
            &format!("{path}.stiffness_n_per_m"),
            r.stiffness_n_per_m,
            &NONNEG_STIFFNESS,
        )?;
    }
    Ok(())
}

/// Contacts (tyres): a body, a point, a track, a road input no actuator uses (shared only at one
/// x), a stiffness and a damping.
fn check_contacts(cx: &Refs) -> Result<()> {
    let (mb, file) = (cx.mb, cx.file);
    let actuator_names: HashSet<&str> = mb.actuators.iter().map(|a| a.name.as_str()).collect();
    for (i, c) in mb.contacts.iter().enumerate() {
        let path = format!("{P}.contacts[{i}]");
        let bi = cx.body_index(&format!("{path}.body"), &c.body)?;
        if let Some(p) = &c.at_m {
            point(file, &format!("{path}.at_m"), p)?;
        }
        if let Some(super::Track::At(y)) = c.track {
            if !(y.is_finite() && y.abs() <= 100.0) {
                return Err(invalid(
                    file,
                    &format!("{path}.track"),
                    y,
                    "must be left, right or a lateral position in m with |y| <= 100",
                ));
            }
        }
        name_rule(file, &format!("{path}.input"), &c.input)?;
        if actuator_names.contains(c.input.as_str()) {
            return Err(invalid(
                file,
                &format!("{path}.input"),
                format!("{:?}", c.input),
                "must be a road input name that no actuator uses",
            ));
        }
        check_value(
            file,
            &format!("{path}.stiffness_n_per_m"),
            c.stiffness_n_per_m,
            &STIFFNESS,
        )?;
        check_value(
            file,
            &format!("{path}.damping_n_s_per_m"),
            c.damping_n_s_per_m,
            &DAMPING,
        )?;
        let x = c.at_m.unwrap_or(mb.bodies[bi].cg_m)[0];
        if let Some(first) = mb.contacts[..i].iter().find(|o| o.input == c.input) {
            let fb = mb
                .bodies
                .iter()
                .find(|b| b.name == first.body)
                .expect("checked");
            let fx = first.at_m.unwrap_or(fb.cg_m)[0];
            if (fx - x).abs() > 1e-9 {
                return Err(invalid(
                    file,
                    &format!("{path}.input"),
                    &c.input,
                    &format!("is shared with contact '{}' at x = {fx} m; contacts that read one road input must be at one x (else the road reaches them at different times)", first.name),
                ));
            }
        }
    }
    Ok(())
}

/// The declared tracks agree with the contacts' lateral positions.
fn check_tracks(mb: &Multibody, file: &str) -> Result<()> {
    // A contact declared on the left track must not lie right of one declared on the right:
    // the track width would be negative, and a coherence over it meaningless.
    let sites: Vec<_> = (0..mb.contacts.len())
        .map(|k| super::assemble::contact_site(mb, k))
        .collect();
    for (i, l) in sites.iter().enumerate().filter(|(_, s)| s.track == "left") {
        if let Some((j, r)) = sites
            .iter()
            .enumerate()
            .find(|(_, r)| r.track == "right" && r.y_m > l.y_m)
        {
            return Err(invalid(
                file,
                &format!("{P}.contacts[{i}].track"),
                "left",
                &format!(
                    "puts contact '{}' (y = {} m) on the left track, right of contact '{}' (y = {} m) on the right track; y is positive to the left: swap the tracks or fix the positions",
                    mb.contacts[i].name, l.y_m, mb.contacts[j].name, r.y_m
                ),
            ));
        }
    }
    Ok(())
}

/// Actuators: two different ends and an axis.
fn check_actuators(cx: &Refs) -> Result<()> {
    let (mb, file) = (cx.mb, cx.file);
    for (i, a) in mb.actuators.iter().enumerate() {
        let path = format!("{P}.actuators[{i}]");
        let x = cx.end(&format!("{path}.from"), &a.from)?;
        let y = cx.end(&format!("{path}.to"), &a.to)?;
        ends_differ(file, &path, x, y)?;
        axis(file, &format!("{path}.axis"), &a.axis)?;
    }
    Ok(())
}

/// At least one input (a contact or an actuator), at most [`MAX_INPUTS`].
fn check_inputs(mb: &Multibody, file: &str) -> Result<()> {
    let n_inputs = mb.input_names().len();
    if n_inputs == 0 {
        return Err(parse(
            file,
            format!("{P}: needs at least one contact or actuator (the model has no input)"),
        ));
    }
    if n_inputs > MAX_INPUTS {
        return Err(parse(
            file,
            format!("{P}: {n_inputs} inputs; at most {MAX_INPUTS}"),
        ));
    }
    Ok(())
}

const NONNEG_STIFFNESS: crate::model::file::Rule = crate::model::file::Rule {
    positive: false,
    min: 0.0,
    max: 1e12,
    what: "a stiffness in N/m (N m/rad when torsional)",
};

fn ends_differ(file: &str, path: &str, a: Option<usize>, b: Option<usize>) -> Result<()> {
    match (a, b) {
        (None, None) => Err(invalid(
            file,
            &format!("{path}.to"),
            "ground",
            "both ends are ground; one must be a body",
        )),
        (Some(x), Some(y)) if x == y => Err(invalid(
            file,
            &format!("{path}.to"),
            "(the same body)",
            "must be another body or ground: an element within one rigid body does nothing",
        )),
        _ => Ok(()),
    }
}

fn check_tensor(file: &str, path: &str, t: &[[f64; 3]; 3]) -> Result<()> {
    let scale = (0..3).map(|i| t[i][i].abs()).fold(0.0, f64::max);
    for (i, row) in t.iter().enumerate() {
        for (j, &tij) in row.iter().enumerate() {
            if !tij.is_finite() || tij.abs() > 1e7 {
                return Err(invalid(
                    file,
                    &format!("{path}[{i}][{j}]"),
                    t[i][j],
                    "must be finite with |I| <= 1e7 kg m^2",
                ));
            }
            if (t[i][j] - t[j][i]).abs() > 1e-12 * scale {
                return Err(invalid(
                    file,
                    &format!("{path}[{i}][{j}]"),
                    t[i][j],
                    &format!(
                        "must equal [{j}][{i}] = {} (the tensor is symmetric)",
                        t[j][i]
                    ),
                ));
            }
        }
    }
    // Sylvester: leading minors positive.
    let m1 = t[0][0];
    let m2 = t[0][0] * t[1][1] - t[0][1] * t[1][0];
    let m3 = t[0][0] * (t[1][1] * t[2][2] - t[1][2] * t[2][1])
        - t[0][1] * (t[1][0] * t[2][2] - t[1][2] * t[2][0])
        + t[0][2] * (t[1][0] * t[2][1] - t[1][1] * t[2][0]);
    if !(m1 > 0.0 && m2 > 0.0 && m3 > 0.0) {
        return Err(invalid(
            file,
            path,
            format!("{t:?}"),
            "must be positive definite (every rotation has kinetic energy)",
        ));
    }
    Ok(())
}

fn check_outputs(mb: &Multibody, file: &str) -> Result<()> {
    use OutputKind as K;
    if !mb.default_outputs && mb.outputs.is_empty() {
        return Err(invalid(
            file,
            &format!("{P}.default_outputs"),
            "false",
            "leaves the model without outputs (there are no 'outputs'): list the outputs you want, or set it to true",
        ));
    }
    let defaults: HashSet<String> = if mb.default_outputs {
        default_names_unique(mb, file)?;
        default_names(mb).into_iter().map(|(n, ..)| n).collect()
    } else {
        HashSet::new()
    };
    for (i, o) in mb.outputs.iter().enumerate() {
        let path = format!("{P}.outputs[{i}]");
        if defaults.contains(&o.name) {
            return Err(invalid(file, &format!("{path}.name"), &o.name, "is already a default output; choose another name (or set default_outputs to false)"));
        }
        let point_kind = matches!(o.kind, K::Displacement | K::Velocity | K::Acceleration);
        let angle_kind = matches!(
            o.kind,
            K::Angle | K::AngularVelocity | K::AngularAcceleration
        );
        let given = [
            ("body", o.body.is_some()),
            ("at_m", o.at_m.is_some()),
            ("axis", o.axis.is_some()),
            ("spring", o.spring.is_some()),
            ("contact", o.contact.is_some()),
        ];
        let allowed: &[&str] = if point_kind {
            &["body", "at_m", "axis"]
        } else if angle_kind {
            &["body", "axis"]
        } else {
            &["spring", "contact"]
        };
        let kind_name = serde_json::to_value(o.kind)
            .ok()
            .and_then(|v| v.as_str().map(String::from))
            .unwrap_or_default();
        for (k, is) in given {
            if is && !allowed.contains(&k) {
                return Err(parse(
                    file,
                    format!(
                        "{path}.{k}: not used by an output of kind '{kind_name}' (it takes {})",
                        allowed.join(", ")
                    ),
                ));
            }
        }
        if point_kind || angle_kind {
            let Some(body) = &o.body else {
                return Err(parse(
                    file,
                    format!("{path}: kind '{kind_name}' needs 'body'"),
                ));
            };
            let Some(bi) = mb.bodies.iter().position(|b| &b.name == body) else {
                return Err(invalid(
                    file,
                    &format!("{path}.body"),
                    body,
                    "must name a body",
                ));
            };
            if let Some(p) = &o.at_m {
                point(file, &format!("{path}.at_m"), p)?;
            }
            match (angle_kind, o.axis) {
                (true, Some(Axis::Rotation(r))) => {
                    let d = super::Dof::ALL[3 + r.unit().iter().position(|v| *v == 1.0).unwrap_or(0)];
                    if !mb.bodies[bi].dofs.contains(&d) {
                        return Err(invalid(file, &format!("{path}.axis"), r.name(), &format!("body '{body}' is held in {}: the output would be 0", r.name())));
                    }
                }
                (true, _) => return Err(parse(file, format!("{path}.axis: kind '{kind_name}' needs \"roll\", \"pitch\" or \"yaw\""))),
                (false, Some(a @ Axis::Direction(_))) => axis(file, &format!("{path}.axis"), &a)?,
                (false, Some(Axis::Rotation(_))) => return Err(parse(file, format!("{path}.axis: kind '{kind_name}' needs a direction [x, y, z] (use kind 'angle' for a rotation)"))),
                (false, None) => {}
            }
        } else {
            match (&o.spring, &o.contact) {
                (Some(s), None) => {
                    if !mb.springs.iter().any(|x| &x.name == s) {
                        return Err(invalid(
                            file,
                            &format!("{path}.spring"),
                            s,
                            "must name a spring",
                        ));
                    }
                }
                (None, Some(c)) => {
                    if !mb.contacts.iter().any(|x| &x.name == c) {
                        return Err(invalid(
                            file,
                            &format!("{path}.contact"),
                            c,
                            "must name a contact",
                        ));
                    }
                }
                _ => {
                    return Err(parse(
                        file,
                        format!(
                            "{path}: kind '{kind_name}' needs exactly one of 'spring' or 'contact'"
                        ),
                    ))
                }
            }
        }
    }
    let n = defaults.len() + mb.outputs.len();
    if n > MAX_OUTPUTS {
        return Err(parse(
            file,
            format!("{P}: {n} outputs; at most {MAX_OUTPUTS}"),
        ));
    }
    Ok(())
}

/// The names of the default outputs, as the assembler writes them, each with the field path
/// and a description of the element it comes from.
fn default_names(mb: &Multibody) -> Vec<(String, String, String, String)> {
    let mut v = Vec::new();
    for (i, b) in mb.bodies.iter().enumerate() {
        for d in super::Dof::ALL.iter().filter(|d| b.dofs.contains(d)) {
            let q = format!("{}_{}", b.name, d.name());
            let from = (
                format!("{P}.bodies[{i}].name"),
                format!("body '{}' ({})", b.name, d.name()),
            );
            for n in [format!("{q}_vel"), format!("{q}_accel"), q] {
                v.push((n, from.0.clone(), b.name.clone(), from.1.clone()));
            }
        }
    }
    for (i, s) in mb.springs.iter().enumerate() {
        for suffix in ["deflection", "deflection_rate", "force"] {
            v.push((
                format!("{}_{suffix}", s.name),
                format!("{P}.springs[{i}].name"),
                s.name.clone(),
                format!("spring '{}'", s.name),
            ));
        }
    }
    for (i, r) in mb.anti_roll_bars.iter().enumerate() {
        v.push((
            format!("{}_force", r.name),
            format!("{P}.anti_roll_bars[{i}].name"),
            r.name.clone(),
            format!("anti-roll bar '{}'", r.name),
        ));
    }
    for (i, c) in mb.contacts.iter().enumerate() {
        for suffix in ["deflection", "force"] {
            v.push((
                format!("{}_{suffix}", c.name),
                format!("{P}.contacts[{i}].name"),
                c.name.clone(),
                format!("contact '{}'", c.name),
            ));
        }
    }
    v
}

/// Refuses two default outputs of one name (a contact named like a spring both give
/// `NAME_deflection`), naming both elements.
fn default_names_unique(mb: &Multibody, file: &str) -> Result<()> {
    let mut seen: std::collections::HashMap<String, String> = std::collections::HashMap::new();
    for (name, path, element, from) in default_names(mb) {
        if let Some(first) = seen.get(&name) {
            return Err(invalid(
                file,
                &path,
                &element,
                &format!("gives {from} the default output '{name}', which {first} already has; rename one of them (output names must be unique)"),
            ));
        }
        seen.insert(name, from);
    }
    Ok(())
}

/// Refuses a free rigid-body mode: the holding elements' rows must span every coordinate.
/// Rows and columns are scaled to unit length first (metres against radians, stiff against
/// soft do not matter: only the geometry decides), then the smallest singular value must stay
/// above 1e-9 of the largest; the message names the motion that moves most in the free mode.
pub(super) fn check_held(mb: &Multibody, a: &Assembled, file: &str) -> Result<()> {
    let rows = mb.holding_rows();
    let n = a.coordinates.len();
    let name = |j: usize| {
        let (bi, d) = a.coordinates[j];
        (mb.bodies[bi].name.clone(), d.name(), bi)
    };
    let mut g = nalgebra::DMatrix::<f64>::zeros(rows.len().max(n), n);
    for (r, (_, row)) in rows.iter().enumerate() {
        let norm = row.iter().map(|v| v * v).sum::<f64>().sqrt();
        if norm > 0.0 {
            for j in 0..n {
                g[(r, j)] = row[j] / norm;
            }
        }
    }
    for j in 0..n {
        let norm = g.column(j).norm();
        if norm == 0.0 {
            let (body, dof, bi) = name(j);
            return Err(free(file, &body, dof, bi));
        }
        g.column_mut(j).unscale_mut(norm);
    }
    let svd = g.svd(false, true);
    let v_t = svd.v_t.expect("asked for");
    let (imin, smin) =
        svd.singular_values
            .iter()
            .enumerate()
            .fold(
                (0, f64::INFINITY),
                |m, (i, s)| if *s < m.1 { (i, *s) } else { m },
            );
    let smax = svd.singular_values.max();
    if smin <= 1e-9 * smax {
        let row = v_t.row(imin);
        let j = (0..n).fold(0, |m, j| if row[j].abs() > row[m].abs() { j } else { m });
        let (body, dof, bi) = name(j);
        return Err(free(file, &body, dof, bi));
    }
    Ok(())
}

fn free(file: &str, body: &str, dof: &str, bi: usize) -> Error {
    invalid(
        file,
        &format!("{P}.bodies[{bi}].dofs"),
        dof,
        &format!("body '{body}' is free in {dof}: no spring, anti-roll bar or contact resists it (a rigid-body mode); add one that does, or hold {dof} by removing it from the body's dofs"),
    )
}
