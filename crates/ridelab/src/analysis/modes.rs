//! Eigen-modes of a design: natural and damped frequencies (Hz and rad/s), damping ratios,
//! mode shapes in physical coordinates, a classification by kinetic energy, and the pitch
//! centre of half-car body modes. Eigenvalues come from faer (via `lti`); tables and plots of
//! modes live in `report` and `plot`.
//!
//! Classification measure: the modal kinetic energy share of each physical coordinate,
//! e_i = m_i |q_i|² / Σ m_j |q_j|² (m_i = M_g, J_φ, m_uf, m_ur or m_s, m_u). A mode belongs
//! to the group (body or wheel) holding most energy, and takes the kind of the coordinate with
//! the most energy in that group (bounce vs pitch, front vs rear wheel). When a group has as
//! many modes as coordinates (the usual case: two body and two wheel modes of a half car), the
//! kinds are assigned as the one-to-one matching with the largest total energy share, so that
//! nearly degenerate, mixed modes (equal front and rear wheels) still get one kind each.

use faer::c64;
use serde::Serialize;

use crate::error::{Error, Result};
use crate::lti::eigen::Eigen;
use crate::lti::{ComplexValue, Realised, StateSpace};
use crate::model::{ModalCoordinate, Model};

/// One coordinate of a mode shape, normalised so the most energetic coordinate is 1 + 0j.
#[derive(Debug, Clone, Serialize)]
pub struct ShapeComponent {
    /// The coordinate (a displacement output).
    pub coordinate: String,
    /// Its unit (m or rad).
    pub unit: String,
    /// |component|.
    pub amplitude: f64,
    /// Its phase against the most energetic coordinate, degrees.
    pub phase_deg: f64,
    /// Real part.
    pub re: f64,
    /// Imaginary part.
    pub im: f64,
    /// Its share of the mode's kinetic energy (the shares sum to 1).
    pub energy_fraction: f64,
}

/// Where a half-car body mode's node (pitch centre) sits along the body.
#[derive(Debug, Clone, Serialize)]
pub struct PitchCentre {
    /// Distance from the centre of mass, positive rearward (x(s) = x_g + s φ).
    pub from_cg_rearward_m: f64,
    /// Distance behind the front axle, m.
    pub from_front_axle_m: f64,
    /// 0 = front axle, 1 = rear axle.
    pub fraction_of_wheelbase: f64,
    /// In words (ahead of the front axle, between the axles, behind the rear axle).
    pub location: &'static str,
}

/// One mode: a conjugate pair of eigenvalues (or a real pole) with its shape.
#[derive(Debug, Clone, Serialize)]
#[non_exhaustive]
pub struct Mode {
    /// |λ| / 2π.
    pub natural_freq_hz: f64,
    /// |λ|.
    pub natural_freq_rad_s: f64,
    /// Im λ / 2π.
    pub damped_freq_hz: f64,
    /// Im λ.
    pub damped_freq_rad_s: f64,
    /// −Re λ / |λ|.
    pub damping_ratio: f64,
    /// −1/Re λ, s; absent for a mode that does not decay (undamped or unstable).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub time_constant_s: Option<f64>,
    /// The eigenvalue with Im ≥ 0 (its conjugate is implied), rad/s.
    pub eigenvalue: ComplexValue,
    /// False for a real (overdamped) pole.
    pub oscillatory: bool,
    /// The name of the motion by its phase pattern: body_bounce (both axles in phase),
    /// body_pitch (in anti-phase), front_end_bounce / rear_end_bounce (the body's node at the
    /// other axle), wheel_hop_in_phase / wheel_hop_anti_phase (both wheels move, by at least
    /// 30 % of each other), front_wheel_hop / rear_wheel_hop (one wheel moves). Other models:
    /// the coordinate holding most energy.
    pub kind: String,
    /// The kind of the coordinate holding most energy (body_bounce, front_wheel_hop, ...),
    /// one per coordinate: what `kind` was before phase patterns named shared modes.
    pub energy_kind: String,
    /// The shape over the modal coordinates.
    pub shape: Vec<ShapeComponent>,
    /// The body's node along the wheelbase (half car, a mode that pitches).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pitch_centre: Option<PitchCentre>,
    /// ‖A v − λ v‖ / (‖A‖ ‖v‖): accuracy evidence for the eigenpair.
    pub eigen_residual: f64,
}

/// How each modal coordinate reads the state: its output's row of C, or, where the model has
/// no such output (a multibody file with `"default_outputs": false`), the state of that name
/// (the DOFs are the first states of a realised mechanical system). The modes are the model's,
/// whichever outputs were asked for.
fn coordinate_rows(sys: &StateSpace, coords: &[ModalCoordinate]) -> Result<Vec<Vec<f64>>> {
    let n = sys.n_states();
    coords
        .iter()
        .map(|c| {
            if let Ok(r) = sys.output_index(&c.output) {
                return Ok((0..n).map(|j| sys.c[(r, j)]).collect());
            }
            match sys.states.iter().position(|s| s.name == c.output) {
                Some(k) => Ok((0..n).map(|j| f64::from(u8::from(j == k))).collect()),
                None => sys.output_index(&c.output).map(|_| Vec::new()),
            }
        })
        .collect()
}

/// The unit of a modal coordinate (an output's, else the state's of that name).
fn coordinate_unit(sys: &StateSpace, name: &str) -> String {
    sys.outputs
        .iter()
        .chain(&sys.states)
        .find(|c| c.name == name)
        .map_or_else(String::new, |c| c.unit.to_string())
}

/// The modes of a state space, sorted by natural frequency (ties: by kind).
pub fn modes(
    sys: &StateSpace,
    coords: &[ModalCoordinate],
    axles: Option<(f64, f64)>,
) -> Result<Vec<Mode>> {
    modes_of(sys, &Eigen::of_system(sys)?, coords, axles)
}

/// [`modes`] from an eigendecomposition of `sys.a` already at hand (a sweep shares one).
pub fn modes_of(
    sys: &StateSpace,
    eig: &Eigen,
    coords: &[ModalCoordinate],
    axles: Option<(f64, f64)>,
) -> Result<Vec<Mode>> {
    let n = sys.n_states();
    let lambdas = &eig.lambda;
    let u = &eig.v;
    let rows = coordinate_rows(sys, coords)?;
    let a_norm = frobenius(&sys.a);

    let mut out = Vec::new();
    let resolution = sys.eigenvalue_resolution();
    for (k, &lam) in lambdas.iter().enumerate() {
        // a real part below the eigenvalues' own accuracy is an undamped mode
        let lam = if lam.re.abs() <= resolution {
            c64::new(0.0, lam.im)
        } else {
            lam
        };
        if lam.im < 0.0 {
            continue; // the conjugate of a pair already taken
        }
        let v: Vec<c64> = (0..n).map(|i| u[(i, k)]).collect();
        let residual = {
            let av_minus: f64 = (0..n)
                .map(|i| {
                    let av: c64 = (0..n).map(|j| v[j] * sys.a[(i, j)]).sum();
                    (av - lam * v[i]).norm_sqr()
                })
                .sum::<f64>()
                .sqrt();
            let vn = v.iter().map(|z| z.norm_sqr()).sum::<f64>().sqrt();
            av_minus / (a_norm * vn).max(f64::MIN_POSITIVE)
        };
        let q: Vec<c64> = rows
            .iter()
            .map(|r| (0..n).map(|j| v[j] * r[j]).sum())
            .collect();
        let energy: Vec<f64> = q
            .iter()
            .zip(coords)
            .map(|(z, c)| c.inertia * z.norm_sqr())
            .collect();
        let total: f64 = energy.iter().sum();
        if total <= 0.0 {
            return Err(Error::Numerical(format!(
                "mode at {lam} rad/s does not move any physical coordinate"
            )));
        }
        let dom = argmax(&energy);
        let scale = q[dom];
        let shape: Vec<ShapeComponent> = q
            .iter()
            .zip(coords)
            .zip(&energy)
            .map(|((z, c), e)| {
                let zn = shape_value(z / scale);
                ShapeComponent {
                    coordinate: c.output.to_string(),
                    unit: coordinate_unit(sys, &c.output),
                    amplitude: zn.norm(),
                    phase_deg: zn.arg().to_degrees(),
                    re: zn.re,
                    im: zn.im,
                    energy_fraction: e / total,
                }
            })
            .collect();
        let kind = classify(coords, &energy);
        let wn = lam.norm();
        let pitch_centre = match axles {
            Some((a, b))
                if coords
                    .iter()
                    .find(|c| c.kind == kind)
                    .is_some_and(|c| c.group == "body") =>
            {
                pitch_centre(&shape, a, b)
            }
            _ => None,
        };
        out.push(Mode {
            natural_freq_hz: wn / std::f64::consts::TAU,
            natural_freq_rad_s: wn,
            damped_freq_hz: lam.im / std::f64::consts::TAU,
            damped_freq_rad_s: lam.im,
            damping_ratio: if wn > 0.0 { -lam.re / wn } else { 0.0 },
            time_constant_s: (lam.re < 0.0).then(|| -1.0 / lam.re),
            eigenvalue: lam.into(),
            oscillatory: lam.im > 0.0,
            kind: kind.to_string(),
            energy_kind: String::new(),
            shape,
            pitch_centre,
            eigen_residual: residual,
        });
    }
    assign_kinds_one_to_one(&mut out, coords);
    for m in &mut out {
        m.energy_kind = m.kind.clone();
    }
    if let Some((a, b)) = axles {
        name_by_phase_pattern(&mut out, a, b);
    }
    name_four_wheel_patterns(&mut out);
    out.sort_by(|x, y| {
        x.natural_freq_hz
            .total_cmp(&y.natural_freq_hz)
            .then(x.kind.cmp(&y.kind))
    });
    let energy: Vec<Vec<f64>> = out
        .iter()
        .map(|m| m.shape.iter().map(|c| c.energy_fraction).collect())
        .collect();
    let re: Vec<Vec<f64>> = out
        .iter()
        .map(|m| m.shape.iter().map(|c| c.re).collect())
        .collect();
    let mut kinds: Vec<String> = out.iter().map(|m| m.kind.clone()).collect();
    separate_shared_names(&mut kinds, &energy, &re, coords);
    for (m, k) in out.iter_mut().zip(kinds) {
        m.kind = k;
    }
    Ok(out)
}

/// Multibody models (coordinates `<body>_<dof>`): modes that would share a name are told apart by
/// the motion they share between bodies — the two most energetic coordinates, one DOF on two
/// bodies with ≥ 20 % of the energy each, give `<body>_<body>_<dof>_in_phase` or
/// `_anti_phase` (a tandem's two axle roll modes), as does any mode whose second body holds
/// ≥ 70 % of the first's energy in the same DOF; a name still shared gets `_2`, `_3`, ... in
/// frequency order. `kinds`, `energy` (fractions) and `re` (real shape) are per mode, in
/// frequency order.
fn separate_shared_names(
    kinds: &mut [String],
    energy: &[Vec<f64>],
    re: &[Vec<f64>],
    coords: &[ModalCoordinate],
) {
    let dof = |c: &ModalCoordinate| -> Option<String> {
        c.kind
            .strip_prefix(c.group.as_ref())
            .and_then(|r| r.strip_prefix('_'))
            .map(str::to_string)
    };
    if coords.is_empty() || coords.iter().any(|c| dof(c).is_none()) {
        return; // the presets name their modes by their own rules
    }
    let shared = |kinds: &[String], k: usize| kinds.iter().filter(|x| **x == kinds[k]).count() > 1;
    let original: Vec<String> = kinds.to_vec();
    for k in 0..kinds.len() {
        let mut order: Vec<usize> = (0..coords.len()).collect();
        order.sort_by(|&i, &j| energy[k][j].total_cmp(&energy[k][i]));
        let (i, j) = (order[0], order[1.min(order.len() - 1)]);
        let same_dof =
            i != j && coords[i].group != coords[j].group && dof(&coords[i]) == dof(&coords[j]);
        // a name two modes would share, or a motion two bodies share about equally
        let split =
            shared(&original, k) && energy[k][j] >= 0.2 || energy[k][j] >= 0.7 * energy[k][i];
        if same_dof && split {
            let (first, second) = if i < j { (i, j) } else { (j, i) };
            let phase = if re[k][i] * re[k][j] >= 0.0 {
                "in_phase"
            } else {
                "anti_phase"
            };
            kinds[k] = format!(
                "{}_{}_{}_{phase}",
                coords[first].group,
                coords[second].group,
                dof(&coords[i]).unwrap_or_default()
            );
        }
    }
    let named: Vec<String> = kinds.to_vec();
    for k in 0..kinds.len() {
        let n = named[..k].iter().filter(|x| **x == named[k]).count();
        if n > 0 {
            kinds[k] = format!("{}_{}", named[k], n + 1);
        }
    }
}

/// Within each group, re-assigns kinds by the best one-to-one matching of modes to coordinates
/// (total energy share), when the group has exactly as many modes as coordinates (≤ 6).
fn assign_kinds_one_to_one(modes: &mut [Mode], coords: &[ModalCoordinate]) {
    let groups: Vec<&str> = coords
        .iter()
        .map(|c| c.group.as_ref())
        .fold(Vec::new(), |mut g, x| {
            if !g.contains(&x) {
                g.push(x);
            }
            g
        });
    for g in groups {
        let kinds: Vec<usize> = (0..coords.len())
            .filter(|&i| coords[i].group == g)
            .collect();
        let members: Vec<usize> = (0..modes.len())
            .filter(|&m| kinds.iter().any(|&i| coords[i].kind == modes[m].kind))
            .collect();
        if members.len() != kinds.len() || kinds.len() > 6 {
            continue;
        }
        let share = |m: usize, i: usize| modes[m].shape[i].energy_fraction;
        let mut best: Option<(f64, Vec<usize>)> = None;
        for perm in permutations(kinds.len()) {
            let total: f64 = perm
                .iter()
                .enumerate()
                .map(|(j, &p)| share(members[j], kinds[p]))
                .sum();
            if best.as_ref().is_none_or(|(b, _)| total > *b) {
                best = Some((total, perm));
            }
        }
        if let Some((_, perm)) = best {
            for (j, &p) in perm.iter().enumerate() {
                modes[members[j]].kind = coords[kinds[p]].kind.to_string();
            }
        }
    }
}

/// Half car: names body and wheel modes by how the two ends move (see [`Mode::kind`]). Where
/// two modes of a group would get one name, both keep their energy names.
fn name_by_phase_pattern(modes: &mut [Mode], a: f64, b: f64) {
    let get = |m: &Mode, name: &str| {
        m.shape
            .iter()
            .find(|s| s.coordinate == name)
            .map(|s| c64::new(s.re, s.im))
    };
    let names: Vec<Option<&'static str>> = modes
        .iter()
        .map(|m| {
            let pattern =
                |p: c64, q: c64, both: [&'static str; 2], one: [&'static str; 2], tol: f64| {
                    let (np, nq) = (p.norm(), q.norm());
                    let big = np.max(nq);
                    if big == 0.0 {
                        None
                    } else if np.min(nq) < tol * big {
                        Some(if np > nq { one[0] } else { one[1] })
                    } else if (p * q.conj()).re > 0.0 {
                        Some(both[0])
                    } else {
                        Some(both[1])
                    }
                };
            if m.kind.starts_with("body") {
                let (xg, phi) = (get(m, "body_disp")?, get(m, "pitch")?);
                // x(s) = x_g + s φ, s rearward from the CG: the front axle at −a, the rear at b.
                pattern(
                    xg - phi * a,
                    xg + phi * b,
                    ["body_bounce", "body_pitch"],
                    ["front_end_bounce", "rear_end_bounce"],
                    0.1,
                )
            } else if m.kind.ends_with("wheel_hop") {
                pattern(
                    get(m, "front_wheel_disp")?,
                    get(m, "rear_wheel_disp")?,
                    ["wheel_hop_in_phase", "wheel_hop_anti_phase"],
                    ["front_wheel_hop", "rear_wheel_hop"],
                    0.3,
                )
            } else {
                None
            }
        })
        .collect();
    for (i, m) in modes.iter_mut().enumerate() {
        let Some(name) = names[i] else { continue };
        let same_group = |j: usize| names[j].is_some_and(|n| n == name) && j != i;
        if !(0..names.len()).any(same_group) {
            m.kind = name.to_string();
        }
    }
}

/// The four-wheel patterns of a full car's wheel modes, as signs on (fl, fr, rl, rr): they are
/// orthogonal, so their energy fractions add to 1.
const WHEEL_PATTERNS: [(&str, [f64; 4]); 4] = [
    ("wheel_hop_bounce", [1.0, 1.0, 1.0, 1.0]),
    ("wheel_hop_pitch", [1.0, 1.0, -1.0, -1.0]),
    ("wheel_hop_roll", [1.0, -1.0, 1.0, -1.0]),
    ("wheel_hop_warp", [1.0, -1.0, -1.0, 1.0]),
];

/// Full car: names a wheel mode by where its wheel motion is — one wheel (≥ 90 % of the
/// wheels' |shape|²: `front_left_wheel_hop`), one axle (`front_axle_hop` in phase,
/// `front_axle_tramp` anti-phase), else the four-wheel pattern holding ≥ 80 %
/// (`wheel_hop_bounce|pitch|roll|warp`). A mode with no clear pattern, or a name two modes
/// would share, keeps its energy name.
fn name_four_wheel_patterns(modes: &mut [Mode]) {
    let names: Vec<Option<String>> = modes
        .iter()
        .map(|m| {
            if !m.kind.ends_with("wheel_hop") {
                return None;
            }
            let w: Vec<c64> = FOUR_WHEELS
                .iter()
                .map(|n| {
                    m.shape
                        .iter()
                        .find(|s| s.coordinate == *n)
                        .map(|s| c64::new(s.re, s.im))
                })
                .collect::<Option<_>>()?;
            four_wheel_name(&w)
        })
        .collect();
    let mut kinds: Vec<&mut String> = modes.iter_mut().map(|m| &mut m.kind).collect();
    rename_unshared(&mut kinds, &names);
}

/// Gives each kind its pattern name, where it has one that no other mode would share.
fn rename_unshared(kinds: &mut [&mut String], names: &[Option<String>]) {
    for (i, kind) in kinds.iter_mut().enumerate() {
        let Some(name) = &names[i] else { continue };
        let shared = (0..names.len()).any(|j| j != i && names[j].as_ref() == Some(name));
        if !shared {
            **kind = name.clone();
        }
    }
}

const FOUR_WHEELS: [&str; 4] = [
    "front_left_wheel_disp",
    "front_right_wheel_disp",
    "rear_left_wheel_disp",
    "rear_right_wheel_disp",
];

/// The name of a wheel mode with wheel motions `w` (fl, fr, rl, rr), by the rules of
/// [`name_four_wheel_patterns`].
fn four_wheel_name(w: &[c64]) -> Option<String> {
    let e: Vec<f64> = w.iter().map(|z| z.norm_sqr()).collect();
    let total: f64 = e.iter().sum();
    if total == 0.0 {
        return None;
    }
    if let Some(k) = (0..4).find(|&k| e[k] >= 0.9 * total) {
        return Some(FOUR_WHEELS[k].replace("_disp", "_hop"));
    }
    for (axle, i, j) in [("front", 0, 1), ("rear", 2, 3)] {
        if e[i] + e[j] >= 0.9 * total {
            let in_phase = (w[i] * w[j].conj()).re > 0.0;
            return Some(format!(
                "{axle}_axle_{}",
                if in_phase { "hop" } else { "tramp" }
            ));
        }
    }
    WHEEL_PATTERNS.iter().find_map(|(name, sign)| {
        let p: c64 = w.iter().zip(sign).map(|(z, s)| z * *s).sum();
        (p.norm_sqr() / (4.0 * total) >= 0.8).then(|| name.to_string())
    })
}

/// [`name_four_wheel_patterns`] for undamped modes (real shapes over `coords`).
fn name_undamped_four_wheel_patterns(modes: &mut [UndampedMode], coords: &[ModalCoordinate]) {
    let Some(at): Option<Vec<usize>> = FOUR_WHEELS
        .iter()
        .map(|n| coords.iter().position(|c| c.output == *n))
        .collect()
    else {
        return;
    };
    let names: Vec<Option<String>> = modes
        .iter()
        .map(|m| {
            if !m.kind.ends_with("wheel_hop") {
                return None;
            }
            let w: Vec<c64> = at.iter().map(|&i| c64::new(m.shape[i], 0.0)).collect();
            four_wheel_name(&w)
        })
        .collect();
    let mut kinds: Vec<&mut String> = modes.iter_mut().map(|m| &mut m.kind).collect();
    rename_unshared(&mut kinds, &names);
}

fn permutations(n: usize) -> Vec<Vec<usize>> {
    if n == 0 {
        return vec![Vec::new()];
    }
    let mut out = Vec::new();
    for p in permutations(n - 1) {
        for pos in 0..=p.len() {
            let mut q = p.clone();
            q.insert(pos, n - 1);
            out.push(q);
        }
    }
    out
}

/// The damped and undamped modes of one design.
#[derive(Debug, Clone, Serialize)]
#[non_exhaustive]
pub struct DesignModes {
    /// The design's name.
    pub design: String,
    /// Its damped modes, by natural frequency.
    pub modes: Vec<Mode>,
    /// The modes of the same car without damping.
    pub undamped_modes: Vec<UndampedMode>,
}

/// Modes of every design a model offers, default design first.
pub fn design_modes(realised: &Realised) -> Result<Vec<DesignModes>> {
    let model = realised.model;
    realised
        .designs()
        .map(|(d, sys)| {
            Ok(DesignModes {
                design: d.to_string(),
                modes: modes(sys, &model.modal_coordinates(), model.axle_distances_m())?,
                undamped_modes: undamped_modes(model, Some(d))?,
            })
        })
        .collect()
}

/// Undamped natural modes: the modes of the same design with every damper removed.
/// Returns (frequency Hz, kind, real shape normalised as in [`modes`]) per mode.
pub fn undamped_modes(model: &Model, design: Option<&str>) -> Result<Vec<UndampedMode>> {
    let sys = match &model.vehicle {
        // A multibody model realises straight from M, C, K with states (q, q'): the undamped
        // system is its A with the −M⁻¹C block cleared. Taking the dampers out of the file
        // instead would leave a pure damper (stiffness 0) as an element with nothing in it.
        crate::model::Vehicle::Multibody(_) => {
            let mut sys = model.state_space(design)?;
            let n = sys.n_states() / 2;
            for i in n..2 * n {
                for j in n..2 * n {
                    sys.a[(i, j)] = 0.0;
                }
            }
            sys
        }
        _ => model.without_damping().state_space(design)?,
    };
    let coords = model.modal_coordinates();
    let evd = sys
        .a
        .eigen()
        .map_err(|e| Error::decomposition("the eigendecomposition of A", e))?;
    let rows = coordinate_rows(&sys, &coords)?;
    let n = sys.n_states();
    let mut out: Vec<UndampedMode> = Vec::new();
    for (k, lam) in evd.S().column_vector().iter().enumerate() {
        if lam.im <= 0.0 {
            continue;
        }
        let q: Vec<c64> = rows
            .iter()
            .map(|r| (0..n).map(|j| evd.U()[(j, k)] * r[j]).sum())
            .collect();
        let energy: Vec<f64> = q
            .iter()
            .zip(&coords)
            .map(|(z, c)| c.inertia * z.norm_sqr())
            .collect();
        let scale = q[argmax(&energy)];
        out.push(UndampedMode {
            natural_freq_hz: lam.norm() / std::f64::consts::TAU,
            natural_freq_rad_s: lam.norm(),
            kind: classify(&coords, &energy).to_string(),
            shape: q.iter().map(|z| (z / scale).re).collect(),
        });
    }
    out.sort_by(|x, y| x.natural_freq_hz.total_cmp(&y.natural_freq_hz));
    let energy: Vec<Vec<f64>> = out
        .iter()
        .map(|m| {
            let e: Vec<f64> = m
                .shape
                .iter()
                .zip(&coords)
                .map(|(v, c)| c.inertia * v * v)
                .collect();
            let total: f64 = e.iter().sum::<f64>().max(f64::MIN_POSITIVE);
            e.iter().map(|v| v / total).collect()
        })
        .collect();
    let re: Vec<Vec<f64>> = out.iter().map(|m| m.shape.clone()).collect();
    let mut kinds: Vec<String> = out.iter().map(|m| m.kind.clone()).collect();
    separate_shared_names(&mut kinds, &energy, &re, &coords);
    for (m, k) in out.iter_mut().zip(kinds) {
        m.kind = k;
    }
    name_undamped_four_wheel_patterns(&mut out, &coords);
    Ok(out)
}

/// A mode of the undamped system (K φ = ω² M φ); its shape is real.
#[derive(Debug, Clone, Serialize)]
pub struct UndampedMode {
    /// ω / 2π.
    pub natural_freq_hz: f64,
    /// ω.
    pub natural_freq_rad_s: f64,
    /// The name of the motion.
    pub kind: String,
    /// In the order of [`Model::modal_coordinates`].
    pub shape: Vec<f64>,
}

fn classify<'a>(coords: &'a [ModalCoordinate], energy: &[f64]) -> &'a str {
    // The group holding most energy (any group names a caller uses, not only body and
    // wheel; a tie keeps the first group listed, the body), then its most energetic
    // coordinate (a tie keeps the last listed, as before).
    let group_energy = |g: &str| -> f64 {
        coords
            .iter()
            .zip(energy)
            .filter(|(c, _)| c.group == g)
            .map(|(_, e)| e)
            .sum()
    };
    let mut group: Option<&str> = None;
    for c in coords {
        if group.is_none_or(|g| group_energy(&c.group) > group_energy(g)) {
            group = Some(c.group.as_ref());
        }
    }
    let Some(group) = group else {
        return "mode"; // no coordinates to name it by
    };
    coords
        .iter()
        .zip(energy)
        .filter(|(c, _)| c.group == group)
        .fold(
            None::<(&ModalCoordinate, f64)>,
            |best, (c, &e)| match best {
                Some((_, b)) if b > e => best,
                _ => Some((c, e)),
            },
        )
        .map_or("mode", |(c, _)| c.kind.as_ref())
}

/// The least-squares node of x(s) = x_g + s φ along the body, if the mode pitches at all.
fn pitch_centre(shape: &[ShapeComponent], a: f64, b: f64) -> Option<PitchCentre> {
    let get = |name: &str| {
        shape
            .iter()
            .find(|s| s.coordinate == name)
            .map(|s| c64::new(s.re, s.im))
    };
    let (xg, phi) = (get("body_disp")?, get("pitch")?);
    if phi.norm() <= 1e-9 * xg.norm() {
        return None; // pure bounce: the node is at infinity
    }
    let s = -(xg * phi.conj()).re / phi.norm_sqr();
    let from_front = a + s;
    let l = a + b;
    // Within 0.1 % of the wheelbase a node is at the axle (2.7400000001 m is not "behind" it).
    let at_axle = 1e-3 * l;
    let location = if from_front.abs() <= at_axle {
        "at the front axle"
    } else if (from_front - l).abs() <= at_axle {
        "at the rear axle"
    } else if from_front < 0.0 {
        "ahead of the front axle"
    } else if from_front > l {
        "behind the rear axle"
    } else {
        "within the wheelbase"
    };
    Some(PitchCentre {
        from_cg_rearward_m: s,
        from_front_axle_m: from_front,
        fraction_of_wheelbase: from_front / l,
        location,
    })
}

/// "pitch centre 1.405 m behind the front axle (51.3 % of the wheelbase)" and the like.
pub fn describe_pitch_centre(pc: &PitchCentre) -> String {
    let d = pc.from_front_axle_m;
    if pc.location.starts_with("at the") {
        format!(
            "pitch centre {} ({d:.3} m behind the front axle)",
            pc.location
        )
    } else if d < 0.0 {
        format!(
            "pitch centre {:.3} m ahead of the front axle (outside the wheelbase)",
            -d
        )
    } else {
        format!(
            "pitch centre {d:.3} m behind the front axle ({:.1} % of the wheelbase, {})",
            100.0 * pc.fraction_of_wheelbase,
            pc.location
        )
    }
}

/// The first index within 1e-9 (relative) of the largest value: a symmetric car's equal
/// shares tie, and which of them rounding makes larger must not choose a mode's
/// normalisation (its sign) or its name.
fn argmax(v: &[f64]) -> usize {
    let top = v.iter().fold(f64::NEG_INFINITY, |m, x| m.max(*x));
    v.iter()
        .position(|x| *x >= top - 1e-9 * top.abs())
        .unwrap_or(0)
}

fn frobenius(m: &faer::Mat<f64>) -> f64 {
    (0..m.ncols())
        .flat_map(|j| (0..m.nrows()).map(move |i| (i, j)))
        .map(|(i, j)| m[(i, j)] * m[(i, j)])
        .sum::<f64>()
        .sqrt()
}

/// A shape component relative to the dominant one, with the rounding noise of the eigenvector
/// removed: below 1e-9 of the dominant component a coordinate does not move (its phase would be
/// noise), and an imaginary part below 1e-10 of the value is zero (so a component in antiphase
/// is reported at +180°, never at ±180° by the sign of a rounding error).
fn shape_value(z: c64) -> c64 {
    let r = z.norm();
    if r < 1e-9 {
        c64::new(0.0, 0.0)
    } else if z.im.abs() <= 1e-10 * r {
        c64::new(z.re, 0.0)
    } else {
        z
    }
}

#[cfg(test)]
mod classify_tests {
    use super::*;

    fn coord(group: &'static str, kind: &'static str) -> ModalCoordinate {
        ModalCoordinate {
            output: "x".into(),
            inertia: 1.0,
            group: group.into(),
            kind: kind.into(),
        }
    }

    #[test]
    fn any_group_names_a_mode_and_none_does_not_panic() {
        // a group the half car does not have (a seat) used to panic ("every group has a
        // coordinate") when neither body nor wheel held energy
        let coords = [coord("seat", "seat_bounce"), coord("cab", "cab_roll")];
        assert_eq!(classify(&coords, &[0.2, 0.8]), "cab_roll");
        assert_eq!(classify(&coords, &[0.9, 0.1]), "seat_bounce");
        assert_eq!(classify(&[], &[]), "mode");
        let car = [
            coord("body", "body_bounce"),
            coord("body", "body_pitch"),
            coord("wheel", "front_wheel_hop"),
        ];
        assert_eq!(classify(&car, &[0.3, 0.4, 0.3]), "body_pitch");
        assert_eq!(classify(&car, &[0.1, 0.1, 0.8]), "front_wheel_hop");
    }
}
