//! Modes, zeros and transfer functions against independent checks: closed forms, the quadratic
//! eigenproblem solved separately (nalgebra), eigen-residuals, H(z) = 0 at reported zeros, and
//! the display forms against the state-space response.

use crate::common;
use ridelab::{Input, Output};

use common::*;
use nalgebra::DMatrix;
use num_complex::Complex64 as C;
use ridelab::analysis::modes::{design_modes, modes, undamped_modes};
use ridelab::lti::{evaluate_at, freqresp, transmission_zeros, TransferFunction};
use ridelab::{HalfCarDesign, Model, QuarterCar, Vehicle};

fn quarter(path: &str) -> (Model, QuarterCar) {
    let m = Model::from_file(&repo_path(path)).unwrap();
    let Vehicle::QuarterCar(q) = m.vehicle.clone() else {
        panic!()
    };
    (m, q)
}

/// Roots of a real polynomial (descending coefficients) via nalgebra's companion-matrix Schur.
fn poly_roots(c: &[f64]) -> Vec<C> {
    let n = c.len() - 1;
    let comp = DMatrix::from_fn(n, n, |i, j| {
        if i == 0 {
            -c[j + 1] / c[0]
        } else if i == j + 1 {
            1.0
        } else {
            0.0
        }
    });
    comp.try_schur(1e-15, 10_000)
        .unwrap()
        .complex_eigenvalues()
        .iter()
        .copied()
        .collect()
}

#[test]
fn quarter_car_eigenvalues_solve_the_quadratic_eigenproblem() {
    // det(s²M + sC + K) = (m_s s² + c_s s + k_s)(m_u s² + (c_s + c_t) s + k_s + k_t) − (c_s s + k_s)²,
    // expanded by hand and solved independently; 1e-9 relative.
    for path in [
        "data/ali2023_quarter_car.json",
        "data/patil2012_lab_rig.json",
        "data/zhang2016_front_quarter.json",
    ] {
        let (model, q) = quarter(path);
        let (ms, mu, ks, cs, kt, ct) = (
            q.sprung_mass_kg,
            q.unsprung_mass_kg,
            q.spring_stiffness_n_per_m,
            q.damping_n_s_per_m,
            q.tyre_stiffness_n_per_m,
            q.tyre_damping_n_s_per_m,
        );
        let quartic = [
            ms * mu,
            ms * (cs + ct) + mu * cs,
            ms * (ks + kt) + cs * (cs + ct) + mu * ks - cs * cs,
            cs * (ks + kt) + ks * (cs + ct) - 2.0 * cs * ks,
            ks * (ks + kt) - ks * ks,
        ];
        let roots = poly_roots(&quartic);
        let sys = model.state_space(None).unwrap();
        let ms_ = modes(&sys, &model.modal_coordinates(), None).unwrap();
        assert_eq!(ms_.len(), 2, "{path}: two oscillatory modes");
        for m in &ms_ {
            let lam = C::new(m.eigenvalue.re, m.eigenvalue.im);
            let best = roots
                .iter()
                .map(|r| (r - lam).norm())
                .fold(f64::INFINITY, f64::min);
            assert!(
                best <= 1e-9 * lam.norm(),
                "{path}: eigenvalue {lam} is not a root of det(s²M+sC+K) (closest {best:e})"
            );
            assert!(
                m.eigen_residual < 1e-13,
                "{path}: residual {}",
                m.eigen_residual
            );
            let wn = lam.norm();
            assert!(
                (m.natural_freq_rad_s - wn).abs() < 1e-12 * wn
                    && (m.natural_freq_hz * std::f64::consts::TAU - wn).abs() < 1e-12 * wn
            );
            assert!((m.damping_ratio - (-lam.re / wn)).abs() < 1e-14);
            assert!(
                (m.damped_freq_rad_s - lam.im).abs() < 1e-12 * wn
                    && m.time_constant_s.unwrap() > 0.0
            );
        }
        assert_eq!(
            (ms_[0].kind.as_str(), ms_[1].kind.as_str()),
            ("body", "wheel_hop"),
            "{path}"
        );
    }
}

#[test]
fn undamped_modes_match_the_closed_form_and_nalgebra() {
    let (model, q) = quarter("data/zhang2016_front_quarter.json");
    let want = quarter_car_undamped_rad_s(&q);
    let got = undamped_modes(&model, None).unwrap();
    for (g, w) in got.iter().zip(want) {
        assert!(
            (g.natural_freq_rad_s / w - 1.0).abs() < 1e-10,
            "{} vs {w}",
            g.natural_freq_rad_s
        );
    }
    // Half car: K φ = ω² M φ as M^(-1/2) K M^(-1/2) (symmetric, nalgebra), K written from eqs. (2)–(5).
    let h = zhang();
    let (a_, b_) = (h.cg_to_front_axle_m, h.cg_to_rear_axle_m);
    let (kf, kr, ktf, ktr) = (
        h.front.spring_stiffness_n_per_m,
        h.rear.spring_stiffness_n_per_m,
        h.front.tyre_stiffness_n_per_m,
        h.rear.tyre_stiffness_n_per_m,
    );
    let k = DMatrix::from_row_slice(
        4,
        4,
        &[
            kf + kr,
            -a_ * kf + b_ * kr,
            -kf,
            -kr,
            -a_ * kf + b_ * kr,
            a_ * a_ * kf + b_ * b_ * kr,
            a_ * kf,
            -b_ * kr,
            -kf,
            a_ * kf,
            kf + ktf,
            0.0,
            -kr,
            -b_ * kr,
            0.0,
            kr + ktr,
        ],
    );
    let m = [
        h.body_mass_kg,
        h.pitch_inertia_kg_m2,
        h.front.unsprung_mass_kg,
        h.rear.unsprung_mass_kg,
    ];
    let ks = DMatrix::from_fn(4, 4, |i, j| k[(i, j)] / (m[i] * m[j]).sqrt());
    let mut w: Vec<f64> = ks
        .symmetric_eigen()
        .eigenvalues
        .iter()
        .map(|l| l.sqrt())
        .collect();
    w.sort_by(f64::total_cmp);
    let got = undamped_modes(&Model::zhang2016(), Some("coupled")).unwrap();
    for (g, w) in got.iter().zip(&w) {
        assert!(
            (g.natural_freq_rad_s / w - 1.0).abs() < 1e-10,
            "half car undamped {} vs nalgebra {w}",
            g.natural_freq_rad_s
        );
    }
}

#[test]
fn half_car_modes_are_classified_and_paired() {
    let all = design_modes(&Model::zhang2016().realise().unwrap()).unwrap();
    for d in &all {
        assert_eq!(
            d.modes.len(),
            4,
            "{}: 8 states = 4 conjugate pairs",
            d.design
        );
        for m in &d.modes {
            assert!(m.oscillatory && m.eigenvalue.im > 0.0 && m.eigen_residual < 1e-13);
            let e: f64 = m.shape.iter().map(|s| s.energy_fraction).sum();
            assert!((e - 1.0).abs() < 1e-12, "energy shares sum to 1");
            let dom = m
                .shape
                .iter()
                .max_by(|a, b| (a.energy_fraction).total_cmp(&b.energy_fraction))
                .unwrap();
            assert!(
                (dom.re - 1.0).abs() < 1e-12 && dom.im.abs() < 1e-12,
                "dominant coordinate normalised to 1+0j"
            );
        }
        let kinds: Vec<&str> = d.modes.iter().map(|m| m.energy_kind.as_str()).collect();
        assert!(
            kinds[..2].iter().all(|k| k.starts_with("body")),
            "{}: two lowest are body modes: {kinds:?}",
            d.design
        );
        assert!(
            kinds[2..].iter().all(|k| k.contains("wheel_hop")),
            "{}: two highest are wheel hop: {kinds:?}",
            d.design
        );
        // One mode per dominant coordinate (the phase-pattern names may repeat a pattern).
        let mut sorted: Vec<&str> = d.modes.iter().map(|m| m.energy_kind.as_str()).collect();
        sorted.sort();
        assert_eq!(
            sorted,
            [
                "body_bounce",
                "body_pitch",
                "front_wheel_hop",
                "rear_wheel_hop"
            ],
            "{}: one of each",
            d.design
        );
        assert!(
            d.modes
                .windows(2)
                .all(|w| w[0].natural_freq_hz <= w[1].natural_freq_hz),
            "sorted by natural_freq_hz"
        );
    }
    // ideal_decoupled: each wheel hop lives in its own quarter car
    let ideal = all.iter().find(|d| d.design == "ideal_decoupled").unwrap();
    for (kind, own, other) in [
        ("front_wheel_hop", "front_wheel_disp", "rear_wheel_disp"),
        ("rear_wheel_hop", "rear_wheel_disp", "front_wheel_disp"),
    ] {
        let m = ideal.modes.iter().find(|m| m.kind == kind).unwrap();
        let share = |c: &str| {
            m.shape
                .iter()
                .find(|s| s.coordinate == c)
                .unwrap()
                .energy_fraction
        };
        assert!(
            share(own) > 0.95 && share(other) < 1e-20,
            "{kind}: {} / {}",
            share(own),
            share(other)
        );
    }
}

#[test]
fn pitch_centre_is_the_node_of_the_body() {
    let all = design_modes(&Model::zhang2016().realise().unwrap()).unwrap();
    let h = zhang();
    for d in &all {
        for m in d.modes.iter().filter(|m| m.kind.starts_with("body")) {
            let pc = m
                .pitch_centre
                .as_ref()
                .expect("body modes of a half car have a node");
            let get = |n: &str| {
                m.shape
                    .iter()
                    .find(|s| s.coordinate == n)
                    .map(|s| C::new(s.re, s.im))
                    .unwrap()
            };
            let x = get("body_disp") + get("pitch") * pc.from_cg_rearward_m;
            // least-squares node: the residual displacement is orthogonal to φ
            assert!(
                (x * get("pitch").conj()).re.abs() < 1e-12,
                "{}: node is not a node",
                d.design
            );
            assert!(
                (pc.from_front_axle_m - (h.cg_to_front_axle_m + pc.from_cg_rearward_m)).abs()
                    < 1e-12
            );
        }
    }
    // ideal decoupled: the front body mode pivots about the rear axle and vice versa
    let ideal = all.iter().find(|d| d.design == "ideal_decoupled").unwrap();
    let mut nodes: Vec<f64> = ideal
        .modes
        .iter()
        .filter_map(|m| m.pitch_centre.as_ref())
        .map(|p| p.fraction_of_wheelbase)
        .collect();
    nodes.sort_by(f64::total_cmp);
    assert!(
        nodes[0].abs() < 1e-9 && (nodes[1] - 1.0).abs() < 1e-9,
        "{nodes:?}"
    );
}

#[test]
fn known_zeros_of_the_quarter_car() {
    // travel = m_s s² Z_t / den → double zero at 0 and one at −k_t/c_t;
    // tyre deflection: double zero at 0 and the roots of m_s m_u s² + (m_s+m_u)(c_s s + k_s).
    let (model, q) = quarter("data/ali2023_quarter_car.json");
    let sys = model.state_space(None).unwrap();
    let z = |out: &str| {
        let mut v: Vec<C> = TransferFunction::of_channel(&sys, Output(out), Input("road"))
            .unwrap()
            .zeros
            .iter()
            .map(|z| C::new(z.re, z.im))
            .collect();
        v.sort_by(|a, b| (a.norm(), a.im).partial_cmp(&(b.norm(), b.im)).unwrap());
        v
    };
    let travel = z("travel");
    assert_eq!(travel.len(), 3);
    assert!(travel[0] == C::new(0.0, 0.0) && travel[1] == C::new(0.0, 0.0));
    let want = -q.tyre_stiffness_n_per_m / q.tyre_damping_n_s_per_m;
    assert!(
        (travel[2] - want).norm() < 1e-9 * want.abs(),
        "{} vs {want}",
        travel[2]
    );
    let defl = z("tyre_deflection");
    let (ms, mu) = (q.sprung_mass_kg, q.unsprung_mass_kg);
    let roots = poly_roots(&[
        ms * mu,
        (ms + mu) * q.damping_n_s_per_m,
        (ms + mu) * q.spring_stiffness_n_per_m,
    ]);
    assert_eq!(defl.len(), 4);
    for r in roots {
        assert!(
            defl.iter().any(|d| (d - r).norm() < 1e-9 * r.norm()),
            "tyre-deflection zero {r} missing from {defl:?}"
        );
    }
}

#[test]
fn the_response_vanishes_at_every_reported_zero() {
    // |H(z)| ≤ 1e-7 · |H| at a nearby generic point: a zero that is not a zero would give O(1).
    let model = Model::zhang2016();
    for design in HalfCarDesign::ALL.map(|d| d.name()) {
        let sys = model.state_space(Some(design)).unwrap();
        for (i, o) in [
            ("road_front", "body_disp"),
            ("road_front", "pitch_accel"),
            ("road_rear", "front_travel"),
            ("road_front", "front_tyre_deflection"),
        ] {
            let one = sys.select(&[i], &[o]).unwrap();
            let zs = transmission_zeros(&one).unwrap();
            let tf = TransferFunction::of_channel(&sys, Output(o), Input(i)).unwrap();
            assert_eq!(zs.identically_zero, tf.identically_zero);
            // every pencil zero is either a zero of H or a cancelled pole (a mode H cannot see)
            assert_eq!(
                zs.finite.len(),
                tf.zeros.len() + tf.cancelled_pairs,
                "{design} {o}/{i}"
            );
            for z in tf.zeros.iter().map(|z| C::new(z.re, z.im)) {
                let scale = evaluate_at(&one, z + C::new(0.5, 0.5) * (1.0 + z.norm() * 0.1))
                    .unwrap()[(0, 0)]
                    .norm();
                let at = evaluate_at(&one, z).unwrap()[(0, 0)].norm();
                assert!(
                    at <= 1e-6 * scale,
                    "{design} {o}/{i}: |H({z})| = {at:e} vs {scale:e} nearby"
                );
            }
        }
    }
}

#[test]
fn transfer_function_display_forms_reproduce_the_state_space_response() {
    let cases = [
        (
            "data/zhang2016_table1.json",
            "coupled",
            "road_front",
            "pitch_accel",
        ),
        (
            "data/zhang2016_table1.json",
            "dual_damper",
            "road_front",
            "rear_body_disp",
        ),
        (
            "data/zhang2016_table1.json",
            "ideal_decoupled",
            "road_front",
            "body_accel",
        ),
        (
            "data/ali2023_quarter_car.json",
            "passive",
            "road",
            "wheel_accel",
        ),
        (
            "data/ali2023_quarter_car.json",
            "passive",
            "road",
            "tyre_load",
        ),
    ];
    let f: Vec<f64> = (0..=80).map(|k| 0.05 + k as f64 * 0.25).collect();
    for (path, design, i, o) in cases {
        let model = Model::from_file(&repo_path(path)).unwrap();
        let sys = model.state_space(Some(design)).unwrap();
        let tf = TransferFunction::of_channel(&sys, Output(o), Input(i)).unwrap();
        let fr = freqresp(&sys.select(&[i], &[o]).unwrap(), &f).unwrap();
        for (k, &fk) in f.iter().enumerate() {
            let s = C::new(0.0, std::f64::consts::TAU * fk);
            let h = fr.at(k, 0, 0);
            let zpk = tf.eval_zpk(s);
            let poly = tf.eval_polynomials(s).unwrap();
            // zpk: 1e-8 (zeros carry ~1e-10 relative error each); polynomials of degree ≤ 8: 1e-6
            assert!(
                (zpk - h).norm() <= 1e-8 * h.norm() + 1e-12,
                "{design} {o}/{i} zpk at {fk} Hz: {zpk} vs {h}"
            );
            assert!(
                (poly - h).norm() <= 1e-6 * h.norm() + 1e-12,
                "{design} {o}/{i} polynomials at {fk} Hz: {poly} vs {h}"
            );
        }
    }
    // the identically zero channel says so
    let sys = Model::zhang2016()
        .state_space(Some("ideal_decoupled"))
        .unwrap();
    assert!(
        TransferFunction::of_channel(&sys, Output("rear_travel"), Input("road_front"))
            .unwrap()
            .identically_zero
    );
}

#[test]
fn bode_data_is_the_frequency_response_in_db_and_unwrapped_degrees() {
    let sys = Model::zhang2016().state_space(Some("coupled")).unwrap();
    let f: Vec<f64> = (0..200).map(|k| 0.1 * 1.03f64.powi(k)).collect();
    let b = ridelab::analysis::bode::bode(&sys, Output("pitch_accel"), Input("road_front"), &f)
        .unwrap();
    let fr = freqresp(&sys.select(&["road_front"], &["pitch_accel"]).unwrap(), &f).unwrap();
    for k in 0..f.len() {
        let h = fr.at(k, 0, 0);
        assert!((b.magnitude[k] - h.norm()).abs() <= 1e-14 * h.norm());
        assert!((b.magnitude_db[k] - 20.0 * h.norm().log10()).abs() < 1e-12);
        let wrapped = (b.phase_deg[k] - h.arg().to_degrees()) / 360.0;
        assert!(
            (wrapped - wrapped.round()).abs() < 1e-12,
            "phase differs by a multiple of 360°"
        );
        if k > 0 {
            assert!(
                (b.phase_deg[k] - b.phase_deg[k - 1]).abs() < 180.0,
                "unwrapped"
            );
        }
    }
    // 8 poles, 7 zeros (two at 0): phase falls by about 270° over the band from its 0° start
    assert!(b.phase_deg.last().unwrap() < &-200.0);
    let zero_channel = Model::zhang2016()
        .state_space(Some("ideal_decoupled"))
        .unwrap();
    let err = ridelab::analysis::bode::bode(
        &zero_channel,
        Output("rear_travel"),
        Input("road_front"),
        &f,
    )
    .unwrap_err()
    .to_string();
    assert!(err.contains("exactly 0") && err.contains("0.1 Hz"), "{err}");
}

#[test]
fn modes_golden_for_every_data_file() {
    // Regression only (the checks above are the proof). 1e-6 relative: eigenvectors are less
    // well conditioned than eigenvalues, and the truck's nearly repeated tandem modes move their
    // shapes' phases by ~2e-7 between faer's AVX2 and AVX-512 kernels.
    let mut dir: Vec<_> = std::fs::read_dir(repo_path("data"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    dir.sort();
    let mut doc = serde_json::Map::new();
    for p in dir {
        let m = Model::from_file(&p).unwrap();
        let v = serde_json::to_value(design_modes(&m.realise().unwrap()).unwrap()).unwrap();
        doc.insert(p.file_name().unwrap().to_string_lossy().into_owned(), v);
    }
    let mut v = serde_json::Value::Object(doc);
    strip(&mut v, "eigen_residual"); // round-off, not a result
    check_golden("modes.json", &v, 1e-6, 1e-9);
}

fn strip(v: &mut serde_json::Value, key: &str) {
    match v {
        serde_json::Value::Object(o) => {
            o.remove(key);
            o.values_mut().for_each(|x| strip(x, key));
        }
        serde_json::Value::Array(a) => a.iter_mut().for_each(|x| strip(x, key)),
        _ => {}
    }
}

#[test]
fn square_mimo_transmission_zeros_make_h_singular() {
    // 2×2 selection: det H(z) = 0 at every finite transmission zero (relative to nearby |det H|).
    let model = Model::zhang2016();
    for design in ["coupled", "dual_damper"] {
        let sys = model.state_space(Some(design)).unwrap();
        let two = sys
            .select(
                &["road_front", "road_rear"],
                &["front_travel", "rear_travel"],
            )
            .unwrap();
        let zs = transmission_zeros(&two).unwrap();
        assert!(
            !zs.identically_zero && !zs.finite.is_empty(),
            "{design}: has finite zeros"
        );
        let det = |h: faer::Mat<C>| h[(0, 0)] * h[(1, 1)] - h[(0, 1)] * h[(1, 0)];
        let poles = sys.poles().unwrap();
        for z in &zs.finite {
            if poles
                .iter()
                .any(|p| (p - z).norm() < 1e-6 * p.norm().max(1.0))
            {
                continue; // a cancelled mode: H is not defined there
            }
            let near =
                det(evaluate_at(&two, z + C::new(0.5, 0.5) * (1.0 + 0.1 * z.norm())).unwrap())
                    .norm();
            let at = det(evaluate_at(&two, *z).unwrap()).norm();
            assert!(
                at <= 1e-6 * near,
                "{design}: |det H({z})| = {at:e} vs {near:e} nearby"
            );
        }
    }
    // a non-square selection (two accelerations from one road): both vanish at every zero,
    // and the accelerations' double zero at the origin is among them
    let sys = model.state_space(None).unwrap();
    let tall = sys
        .select(&["road_front"], &["body_accel", "pitch_accel"])
        .unwrap();
    let zs = transmission_zeros(&tall).unwrap();
    assert!(
        zs.finite.iter().filter(|z| z.norm() == 0.0).count() >= 1,
        "{:?}",
        zs.finite
    );
    let largest = |h: faer::Mat<C>| h[(0, 0)].norm().max(h[(1, 0)].norm());
    for z in &zs.finite {
        let near =
            largest(evaluate_at(&tall, z + C::new(0.5, 0.5) * (1.0 + 0.1 * z.norm())).unwrap());
        let at = largest(evaluate_at(&tall, *z).unwrap());
        assert!(at <= 1e-6 * near, "|H({z})| = {at:e} vs {near:e} nearby");
    }
}

/// Shared modes are named by how the two ends move, checked against the shapes themselves:
/// the wheels' signs for wheel hop, the body's motion at each axle for body modes.
#[test]
fn shared_modes_are_named_by_their_phase_pattern() {
    let all = design_modes(&Model::zhang2016().realise().unwrap()).unwrap();
    let h = match &Model::zhang2016().vehicle {
        Vehicle::HalfCar(h) => h.clone(),
        _ => unreachable!(),
    };
    let (a, b) = (h.cg_to_front_axle_m, h.cg_to_rear_axle_m);
    let get = |m: &ridelab::analysis::modes::Mode, c: &str| {
        m.shape.iter().find(|s| s.coordinate == c).unwrap().re
    };
    let mut seen = 0;
    for d in &all {
        for m in &d.modes {
            let (front, rear) = if m.kind.contains("wheel_hop") {
                (get(m, "front_wheel_disp"), get(m, "rear_wheel_disp"))
            } else {
                let (xg, phi) = (get(m, "body_disp"), get(m, "pitch"));
                (xg - a * phi, xg + b * phi)
            };
            let small = front.abs().min(rear.abs()) / front.abs().max(rear.abs());
            match m.kind.as_str() {
                "wheel_hop_in_phase" | "body_bounce" => {
                    assert!(
                        front * rear > 0.0,
                        "{} {}: {front} {rear}",
                        d.design,
                        m.kind
                    )
                }
                "wheel_hop_anti_phase" | "body_pitch" => {
                    assert!(
                        front * rear < 0.0,
                        "{} {}: {front} {rear}",
                        d.design,
                        m.kind
                    )
                }
                "front_end_bounce" | "front_wheel_hop" => {
                    assert!(
                        front.abs() > rear.abs() && small < 0.3,
                        "{} {}",
                        d.design,
                        m.kind
                    )
                }
                "rear_end_bounce" | "rear_wheel_hop" => {
                    assert!(
                        rear.abs() > front.abs() && small < 0.3,
                        "{} {}",
                        d.design,
                        m.kind
                    )
                }
                k => panic!("unexpected kind {k}"),
            }
            seen += 1;
        }
    }
    assert_eq!(seen, 12);
    let kinds = |name: &str| -> Vec<String> {
        let d = all.iter().find(|d| d.design == name).unwrap();
        let mut k: Vec<String> = d.modes.iter().map(|m| m.kind.clone()).collect();
        k.sort();
        k
    };
    // The coupled car's wheels share their energy (51/46 %): in and anti-phase, not front/rear.
    assert!(kinds("coupled").contains(&"wheel_hop_anti_phase".to_string()));
    // The ideal decoupled car's body modes are its two corners (nodes at the axles).
    assert_eq!(
        kinds("ideal_decoupled"),
        [
            "front_end_bounce",
            "front_wheel_hop",
            "rear_end_bounce",
            "rear_wheel_hop"
        ]
    );
}

#[test]
fn full_car_undamped_wheel_modes_are_named_by_their_pattern() {
    // The symmetric full car's four wheel modes share their energy equally between wheels, so
    // naming by the largest share was a tie that rounding broke (two modes got one name, and
    // which depended on the CPU's SIMD width). Each must carry the pattern its shape shows:
    // signs on (fl, fr, rl, rr) of bounce ++++, pitch ++--, roll +-+-, warp +--+, up to an
    // overall sign, with the four wheels within 10 % of each other in size.
    let model = Model::from_file(&repo_path("data/full_car.json")).unwrap();
    let coords = model.modal_coordinates();
    let wheel = |name: &str| {
        coords
            .iter()
            .position(|c| c.output == format!("{name}_wheel_disp"))
            .unwrap()
    };
    let at = [
        wheel("front_left"),
        wheel("front_right"),
        wheel("rear_left"),
        wheel("rear_right"),
    ];
    let modes = undamped_modes(&model, None).unwrap();
    let mut kinds: Vec<&str> = modes.iter().map(|m| m.kind.as_str()).collect();
    kinds.sort();
    let n = kinds.len();
    kinds.dedup();
    assert_eq!(kinds.len(), n, "undamped mode names are unique: {kinds:?}");
    let patterns = [
        ("wheel_hop_bounce", [1.0, 1.0, 1.0, 1.0]),
        ("wheel_hop_pitch", [1.0, 1.0, -1.0, -1.0]),
        ("wheel_hop_roll", [1.0, -1.0, 1.0, -1.0]),
        ("wheel_hop_warp", [1.0, -1.0, -1.0, 1.0]),
    ];
    let mut named = 0;
    for m in &modes {
        let Some((_, sign)) = patterns.iter().find(|(p, _)| *p == m.kind) else {
            continue;
        };
        named += 1;
        let w: Vec<f64> = at.iter().map(|&i| m.shape[i]).collect();
        let flip = (w[0] * sign[0]).signum();
        let big = w.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        for (v, s) in w.iter().zip(sign) {
            assert!(
                v * s * flip > 0.9 * big,
                "{} at {:.3} Hz: wheels {w:?}",
                m.kind,
                m.natural_freq_hz
            );
        }
    }
    assert_eq!(named, 4, "all four wheel patterns named: {kinds:?}");
}
