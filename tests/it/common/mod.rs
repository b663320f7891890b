//! Shared test helpers: the independent second-order route (nalgebra, written from the paper's
//! equations, sharing no code with the library), tolerant JSON comparison for goldens, and
//! paths to the built binary.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

use nalgebra::{DMatrix, DVector};
use num_complex::Complex64 as C;
use ridelab::{HalfCar, Model, QuarterCar, Vehicle};
use serde_json::Value;

/// A model file's worth of metadata around a half car built in code.
pub fn half_car_model(h: &HalfCar) -> ridelab::Model {
    ridelab::Model {
        name: "test".into(),
        source: None,
        notes: None,
        assumptions: Default::default(),
        vehicle: ridelab::Vehicle::HalfCar(h.clone()),
    }
}

pub fn zhang() -> HalfCar {
    match Model::zhang2016().vehicle {
        Vehicle::HalfCar(h) => h,
        _ => unreachable!(),
    }
}

pub fn with_tyre_damping(mut h: HalfCar, front: f64, rear: f64) -> HalfCar {
    h.front.tyre_damping_n_s_per_m = front;
    h.rear.tyre_damping_n_s_per_m = rear;
    h
}

pub fn repo_path(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)
}

pub fn bin() -> PathBuf {
    PathBuf::from(env!("CARGO_BIN_EXE_ridelab"))
}

/// A fresh empty directory under the target dir (no tempfile crate needed for this).
/// Runs the built binary from the repo root.
pub fn run_cli(args: &[&str]) -> std::process::Output {
    std::process::Command::new(bin())
        .args(args)
        .current_dir(repo_path(""))
        .output()
        .unwrap()
}

/// Runs the binary, asserts success and returns stdout.
pub fn ok_stdout(args: &[&str]) -> String {
    let out = run_cli(args);
    assert!(
        out.status.success(),
        "{args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

pub fn scratch_dir(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Physical displacements of the half car at one frequency: (x_g, φ, x_uf, x_ur, x_if, x_ir).
#[derive(Debug, Clone, Copy)]
pub struct HalfCarPhasors {
    pub xg: C,
    pub phi: C,
    pub xuf: C,
    pub xur: C,
    pub xif: C,
    pub xir: C,
}

/// Zhang eqs. (2)–(5) (+ tyre damping) in the frequency domain, solved directly:
/// residual(Q) = 0 written out term by term, with the dual-damper forces F_uf = g φ'',
/// F_ur = −g φ'' when `dual_gain` is given. The matrix is assembled by evaluating the residual
/// on unit vectors, so no mass/stiffness matrix from the library is involved.
pub fn coupled_direct(
    h: &HalfCar,
    dual_gain: Option<f64>,
    f_hz: f64,
    xif: C,
    xir: C,
) -> HalfCarPhasors {
    let w = 2.0 * std::f64::consts::PI * f_hz;
    let jw = C::new(0.0, w);
    let (a, b) = (h.cg_to_front_axle_m, h.cg_to_rear_axle_m);
    let (fr, rr) = (&h.front, &h.rear);
    let residual = |q: [C; 4], u: [C; 2]| -> [C; 4] {
        let [xg, phi, xuf, xur] = q;
        let [xi_f, xi_r] = u;
        let acc = |x: C| jw * jw * x; // x'' = (jω)² x
        let xsf = xg - phi * a;
        let xsr = xg + phi * b;
        // suspension forces on the body (spring + damper), positive when extended upward pull
        let fsf =
            (xsf - xuf) * fr.spring_stiffness_n_per_m + jw * (xsf - xuf) * fr.damping_n_s_per_m;
        let fsr =
            (xsr - xur) * rr.spring_stiffness_n_per_m + jw * (xsr - xur) * rr.damping_n_s_per_m;
        let ftf = (xuf - xi_f) * fr.tyre_stiffness_n_per_m
            + jw * (xuf - xi_f) * fr.tyre_damping_n_s_per_m;
        let ftr = (xur - xi_r) * rr.tyre_stiffness_n_per_m
            + jw * (xur - xi_r) * rr.tyre_damping_n_s_per_m;
        let g = dual_gain.unwrap_or(0.0);
        [
            acc(xg) * h.body_mass_kg + fsf + fsr,
            acc(phi) * h.pitch_inertia_kg_m2 - fsf * a + fsr * b,
            acc(xuf) * fr.unsprung_mass_kg - fsf + ftf - acc(phi) * g,
            acc(xur) * rr.unsprung_mass_kg - fsr + ftr + acc(phi) * g,
        ]
    };
    let q = solve_linear(
        |q| residual(q, [C::new(0.0, 0.0); 2]),
        residual([C::new(0.0, 0.0); 4], [xif, xir]),
    );
    HalfCarPhasors {
        xg: q[0],
        phi: q[1],
        xuf: q[2],
        xur: q[3],
        xif,
        xir,
    }
}

/// Eq. (18) solved directly: two quarter cars with m_sf = b/L M_g and m_sr = a/L M_g, body
/// centre and pitch reconstructed from the two body points.
pub fn decoupled_direct(h: &HalfCar, f_hz: f64, xif: C, xir: C) -> HalfCarPhasors {
    let (a, b) = (h.cg_to_front_axle_m, h.cg_to_rear_axle_m);
    let l = a + b;
    let qf = QuarterCar {
        sprung_mass_kg: b / l * h.body_mass_kg,
        unsprung_mass_kg: h.front.unsprung_mass_kg,
        spring_stiffness_n_per_m: h.front.spring_stiffness_n_per_m,
        damping_n_s_per_m: h.front.damping_n_s_per_m,
        tyre_stiffness_n_per_m: h.front.tyre_stiffness_n_per_m,
        tyre_damping_n_s_per_m: h.front.tyre_damping_n_s_per_m,
    };
    let qr = QuarterCar {
        sprung_mass_kg: a / l * h.body_mass_kg,
        unsprung_mass_kg: h.rear.unsprung_mass_kg,
        spring_stiffness_n_per_m: h.rear.spring_stiffness_n_per_m,
        damping_n_s_per_m: h.rear.damping_n_s_per_m,
        tyre_stiffness_n_per_m: h.rear.tyre_stiffness_n_per_m,
        tyre_damping_n_s_per_m: h.rear.tyre_damping_n_s_per_m,
    };
    let (xsf, xuf) = quarter_car_closed_form(&qf, f_hz);
    let (xsr, xur) = quarter_car_closed_form(&qr, f_hz);
    let (xsf, xuf, xsr, xur) = (xsf * xif, xuf * xif, xsr * xir, xur * xir);
    HalfCarPhasors {
        xg: (xsf * b + xsr * a) / l,
        phi: (xsr - xsf) / l,
        xuf,
        xur,
        xif,
        xir,
    }
}

/// Closed-form quarter-car receptances (X_s/X_i, X_u/X_i) with Z_s = k_s + jωc_s,
/// Z_t = k_t + jωc_t: X_s/X_i = Z_s Z_t / [(Z_s − ω² m_s)(Z_s + Z_t − ω² m_u) − Z_s²].
pub fn quarter_car_closed_form(q: &QuarterCar, f_hz: f64) -> (C, C) {
    let w = 2.0 * std::f64::consts::PI * f_hz;
    let zs = C::new(q.spring_stiffness_n_per_m, w * q.damping_n_s_per_m);
    let zt = C::new(q.tyre_stiffness_n_per_m, w * q.tyre_damping_n_s_per_m);
    let w2 = w * w;
    let den = (zs - w2 * q.sprung_mass_kg) * (zs + zt - w2 * q.unsprung_mass_kg) - zs * zs;
    let xs = zs * zt / den;
    let xu = (zs - w2 * q.sprung_mass_kg) * zt / den;
    (xs, xu)
}

/// The two undamped natural frequencies (rad/s, ascending) of a quarter car: the ω² roots of
/// m_s m_u ω⁴ − (m_s (k_s + k_t) + m_u k_s) ω² + k_s k_t = 0.
pub fn quarter_car_undamped_rad_s(q: &QuarterCar) -> [f64; 2] {
    let (ms, mu, ks, kt) = (
        q.sprung_mass_kg,
        q.unsprung_mass_kg,
        q.spring_stiffness_n_per_m,
        q.tyre_stiffness_n_per_m,
    );
    let (a, b, c) = (ms * mu, -(ms * (ks + kt) + mu * ks), ks * kt);
    let d = (b * b - 4.0 * a * c).sqrt();
    [((-b - d) / (2.0 * a)).sqrt(), ((-b + d) / (2.0 * a)).sqrt()]
}

/// Solves L(q) = −r0 for a linear map given as a closure, by nalgebra's complex LU.
fn solve_linear(map: impl Fn([C; 4]) -> [C; 4], r0: [C; 4]) -> [C; 4] {
    let mut z = DMatrix::<C>::zeros(4, 4);
    for j in 0..4 {
        let mut e = [C::new(0.0, 0.0); 4];
        e[j] = C::new(1.0, 0.0);
        let col = map(e);
        for i in 0..4 {
            z[(i, j)] = col[i];
        }
    }
    let rhs = DVector::from_iterator(4, r0.iter().map(|v| -v));
    let x = z.lu().solve(&rhs).expect("direct solve is regular");
    [x[0], x[1], x[2], x[3]]
}

/// The named half-car outputs from physical phasors, as the paper defines them.
pub fn half_car_output(h: &HalfCarPhasors, car: &HalfCar, name: &str, f_hz: f64) -> C {
    let jw = C::new(0.0, 2.0 * std::f64::consts::PI * f_hz);
    let (a, b) = (car.cg_to_front_axle_m, car.cg_to_rear_axle_m);
    let xsf = h.xg - h.phi * a;
    let xsr = h.xg + h.phi * b;
    let s2 = jw * jw;
    let (fr, rr) = (&car.front, &car.rear);
    match name {
        "body_disp" => h.xg,
        "pitch" => h.phi,
        "front_body_disp" => xsf,
        "rear_body_disp" => xsr,
        "front_wheel_disp" => h.xuf,
        "rear_wheel_disp" => h.xur,
        "body_vel" => jw * h.xg,
        "pitch_rate" => jw * h.phi,
        "front_body_vel" => jw * xsf,
        "rear_body_vel" => jw * xsr,
        "front_wheel_vel" => jw * h.xuf,
        "rear_wheel_vel" => jw * h.xur,
        "front_travel_rate" => jw * (xsf - h.xuf),
        "rear_travel_rate" => jw * (xsr - h.xur),
        "body_accel" => s2 * h.xg,
        "pitch_accel" => s2 * h.phi,
        "front_body_accel" => s2 * xsf,
        "rear_body_accel" => s2 * xsr,
        "front_wheel_accel" => s2 * h.xuf,
        "rear_wheel_accel" => s2 * h.xur,
        "front_travel" => xsf - h.xuf,
        "rear_travel" => xsr - h.xur,
        "front_tyre_deflection" => h.xuf - h.xif,
        "rear_tyre_deflection" => h.xur - h.xir,
        "front_tyre_load" => {
            (h.xif - h.xuf) * C::new(fr.tyre_stiffness_n_per_m, 0.0)
                + jw * (h.xif - h.xuf) * fr.tyre_damping_n_s_per_m
        }
        "rear_tyre_load" => {
            (h.xir - h.xur) * C::new(rr.tyre_stiffness_n_per_m, 0.0)
                + jw * (h.xir - h.xur) * rr.tyre_damping_n_s_per_m
        }
        other => panic!("the direct route does not know output {other}"),
    }
}

/// Walks two JSON trees; numbers match when |a − b| ≤ max(abs, rel·max(|a|, |b|)).
pub fn json_mismatches(got: &Value, want: &Value, rel: f64, abs: f64) -> Vec<String> {
    let mut out = Vec::new();
    walk(got, want, "$", rel, abs, &mut out);
    out
}

fn walk(got: &Value, want: &Value, path: &str, rel: f64, abs: f64, out: &mut Vec<String>) {
    match (got, want) {
        (Value::Number(g), Value::Number(w)) => {
            let (g, w) = (g.as_f64().unwrap(), w.as_f64().unwrap());
            let d = (g - w).abs();
            if d > abs.max(rel * g.abs().max(w.abs())) {
                out.push(format!("{path}: got {g:e}, want {w:e} (|d| = {d:.2e})"));
            }
        }
        (Value::Array(g), Value::Array(w)) => {
            if g.len() != w.len() {
                out.push(format!("{path}: length {} vs {}", g.len(), w.len()));
                return;
            }
            for (i, (x, y)) in g.iter().zip(w).enumerate() {
                walk(x, y, &format!("{path}[{i}]"), rel, abs, out);
            }
        }
        (Value::Object(g), Value::Object(w)) => {
            for k in g.keys().chain(w.keys()) {
                match (g.get(k), w.get(k)) {
                    (Some(x), Some(y)) => walk(x, y, &format!("{path}.{k}"), rel, abs, out),
                    _ if out
                        .iter()
                        .any(|m| m.ends_with(&format!("{path}.{k}: missing on one side"))) => {}
                    _ => out.push(format!("{path}.{k}: missing on one side")),
                }
            }
        }
        (g, w) if g == w => {}
        (g, w) => out.push(format!("{path}: got {g}, want {w}")),
    }
}

/// Compares `got` with `tests/golden/<name>`; `UPDATE_GOLDEN=1` rewrites it (refused under CI).
pub fn check_golden(name: &str, got: &Value, rel: f64, abs: f64) {
    let path = repo_path(&format!("tests/golden/{name}"));
    if std::env::var_os("UPDATE_GOLDEN").is_some() {
        assert!(
            std::env::var_os("CI").is_none(),
            "UPDATE_GOLDEN is refused under CI"
        );
        std::fs::write(&path, serde_json::to_string_pretty(got).unwrap() + "\n").unwrap();
        return;
    }
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| {
        panic!(
            "{}: {e} (run UPDATE_GOLDEN=1 cargo test to create it)",
            path.display()
        )
    });
    let want: Value = serde_json::from_str(&text).unwrap();
    let bad = json_mismatches(got, &want, rel, abs);
    assert!(
        bad.is_empty(),
        "{} differs from the golden ({} mismatches):\n{}",
        name,
        bad.len(),
        bad[..bad.len().min(20)].join("\n")
    );
}

/// The committed report directory `rel_dir` holds exactly `files`, byte for byte but for numbers
/// that differ by rounding alone (1e-12 relative): the computations are deterministic on one
/// machine, but faer picks its SIMD kernels (AVX2, AVX-512) at run time, and their sums round
/// differently in the last digit. Anything larger is a change. `hint` says how to refresh it.
pub fn assert_report_dir_current(rel_dir: &str, files: &[(String, Vec<u8>)], hint: &str) {
    let dir = repo_path(rel_dir);
    for (name, bytes) in files {
        let path = dir.join(name);
        let committed = std::fs::read_to_string(&path)
            .unwrap_or_else(|e| panic!("{}: {e}; {hint}", path.display()));
        let now = String::from_utf8(bytes.clone()).unwrap();
        if let Some((k, (a, b))) = now
            .lines()
            .zip(committed.lines())
            .enumerate()
            .find(|(_, (a, b))| !same_but_rounding(a, b))
        {
            panic!("{name} differs from the committed file at line {}: now `{a}`, committed `{b}` ({hint})", k + 1);
        }
        assert!(
            now.lines().count() == committed.lines().count()
                && now.ends_with('\n') == committed.ends_with('\n'),
            "{name} differs from the committed file in length ({hint})"
        );
    }
    let mut on_disk: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    on_disk.retain(|n| n != ridelab::atomic::REPORT_MARKER);
    on_disk.sort();
    let mut made: Vec<String> = files.iter().map(|(n, _)| n.clone()).collect();
    made.sort();
    assert_eq!(on_disk, made, "{rel_dir} holds exactly the report's files");
}

/// The contents of every `<text>` element of an SVG, trimmed.
pub fn svg_texts(svg: &str) -> Vec<String> {
    svg.split("<text")
        .skip(1)
        .filter_map(|t| {
            let body = t.split_once('>')?.1;
            Some(body.split("</text>").next()?.trim().to_string())
        })
        .collect()
}

/// Two lines equal but for numbers within 1e-12 of each other (relative).
fn same_but_rounding(a: &str, b: &str) -> bool {
    if a == b {
        return true;
    }
    // split into runs of number characters and the rest; the rest must match exactly
    fn tokens(s: &str) -> Vec<&str> {
        let is_num = |c: char| c.is_ascii_digit() || matches!(c, '.' | 'e' | 'E' | '-' | '+');
        let mut out = Vec::new();
        let mut start = 0;
        let mut in_num = None;
        for (i, c) in s.char_indices() {
            let n = is_num(c);
            if in_num != Some(n) {
                if i > start {
                    out.push(&s[start..i]);
                }
                start = i;
                in_num = Some(n);
            }
        }
        out.push(&s[start..]);
        out
    }
    let (ta, tb) = (tokens(a), tokens(b));
    ta.len() == tb.len()
        && ta.iter().zip(&tb).all(|(x, y)| {
            x == y
                || match (x.parse::<f64>(), y.parse::<f64>()) {
                    (Ok(u), Ok(v)) => (u - v).abs() <= 1e-12 * u.abs().max(v.abs()),
                    _ => false,
                }
        })
}
