//! The fast frequency-response paths (modal, Hessenberg) against the reference path (one dense
//! complex LU per frequency), on every data file, on seeded random systems up to 800 states, on
//! nearly defective systems and with a pole next to the grid.
//!
//! Tolerance: the error of each path is measured relative to the largest |H| of that channel on
//! the grid (a response that passes near zero has no meaningful relative error). Both fast paths
//! are backward stable up to the conditioning of their factorisation. 1e-9 (~10⁷ ε) leaves room
//! for the modal sum's cancellation between two close modes: the worst case measured is 1.5e-10,
//! Thuan's coupled car, whose wheel hops are 0.3 rad/s apart at 68 rad/s. A wrong residue or a
//! mis-pivoted row shows up as O(1).

use faer::prelude::*;
use faer::{c64, Mat};
use ridelab::lti::freqresp::PreparedResponse;
use ridelab::lti::random_system::random_stable;
use ridelab::lti::{
    freqresp, freqresp_with, FrequencyResponse, ResponsePath, ResponsePlan, StateSpace,
};
use ridelab::model::Model;

fn worst_error(got: &FrequencyResponse, want: &FrequencyResponse) -> f64 {
    let (ny, nu) = (want.outputs.len(), want.inputs.len());
    let mut worst: f64 = 0.0;
    for i in 0..ny {
        // A channel more than 10⁴ below its output's largest response (the ideal decoupled rear
        // is exactly zero) is judged against 10⁻⁴ of that response.
        let row_scale = (0..want.freq_hz.len())
            .flat_map(|k| (0..nu).map(move |j| (k, j)))
            .map(|(k, j)| want.at(k, i, j).norm())
            .fold(0.0, f64::max)
            .max(1e-300);
        for j in 0..nu {
            let scale = (0..want.freq_hz.len())
                .map(|k| want.at(k, i, j).norm())
                .fold(0.0, f64::max)
                .max(1e-4 * row_scale);
            for k in 0..want.freq_hz.len() {
                worst = worst.max((got.at(k, i, j) - want.at(k, i, j)).norm() / scale);
            }
        }
    }
    worst
}

fn grid(fmin: f64, fmax: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|k| fmin + (fmax - fmin) * k as f64 / (n - 1).max(1) as f64)
        .collect()
}

fn data_models() -> Vec<(String, Model)> {
    let mut out = Vec::new();
    for entry in std::fs::read_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/data")).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "json") {
            out.push((path.display().to_string(), Model::from_file(&path).unwrap()));
        }
    }
    assert!(out.len() >= 6, "expected the seed data files");
    out
}

#[test]
fn fast_paths_equal_the_reference_on_every_data_file_and_design() {
    let f = grid(0.0, 20.0, 401);
    for (file, model) in data_models() {
        for design in model.design_names() {
            let sys = model.state_space(Some(design)).unwrap();
            let reference = freqresp(&sys, &f).unwrap();
            for path in [
                ResponsePath::Modal,
                ResponsePath::Hessenberg,
                ResponsePath::Auto,
            ] {
                let got = freqresp_with(&sys, &f, path).unwrap();
                let err = worst_error(&got, &reference);
                assert!(err <= 1e-9, "{file} {design} {path:?}: error {err:e}");
                assert!(
                    got.accuracy.max_relative_residual < 1e-12,
                    "{file} {design}"
                );
            }
        }
    }
}

#[test]
fn fast_paths_equal_the_reference_on_seeded_random_systems() {
    // One, two and three inputs: the Hessenberg solve pairs its steps for up to two right-hand
    // sides (every pivoting combination occurs on these) and steps singly for more.
    for (n, inputs, seed, points) in [
        (1, 2, 1, 50),
        (2, 2, 2, 50),
        (3, 2, 3, 50),
        (17, 2, 4, 40),
        (120, 2, 5, 20),
        (9, 1, 6, 40),
        (30, 1, 7, 40),
        (14, 3, 8, 40),
    ] {
        let sys = random_stable(n, inputs, 10, seed);
        let f = grid(0.0, 20.0, points);
        let reference = freqresp(&sys, &f).unwrap();
        for path in [
            ResponsePath::Modal,
            ResponsePath::Hessenberg,
            ResponsePath::Auto,
        ] {
            let err = worst_error(&freqresp_with(&sys, &f, path).unwrap(), &reference);
            assert!(err <= 1e-9, "n = {n} {path:?}: error {err:e}");
        }
    }
}

#[test]
fn fast_paths_equal_the_reference_at_800_states() {
    // The benchmark system itself, at a few frequencies (each reference LU is O(n³)).
    let sys = random_stable(800, 2, 10, 1);
    let f = [0.0, 1.37, 9.8, 20.0];
    let reference = freqresp(&sys, &f).unwrap();
    let hess = freqresp_with(&sys, &f, ResponsePath::Hessenberg).unwrap();
    assert!(worst_error(&hess, &reference) <= 1e-9);
    let modal = freqresp_with(&sys, &f, ResponsePath::Modal).unwrap();
    assert!(worst_error(&modal, &reference) <= 1e-9);
    let kappa = modal.accuracy.eigenvector_condition.unwrap();
    assert!(
        kappa < 1e4,
        "the benchmark system is meant to be well conditioned: κ {kappa}"
    );
    // At 1 000 points the auto rule picks Hessenberg at this size (cheaper than eigenvectors).
    let plan = ResponsePlan::new(&sys, ResponsePath::Auto, 1000).unwrap();
    assert_eq!(plan.path(), ResponsePath::Hessenberg);
}

/// A 6-state system with a 2×2 block that tends to a Jordan block as `delta` → 0, hidden by a
/// fixed similarity so no path sees the structure.
fn nearly_defective(delta: f64) -> StateSpace {
    let base = random_stable(6, 2, 3, 11);
    let mut block = Mat::<f64>::zeros(6, 6);
    block[(0, 0)] = -1.0;
    block[(0, 1)] = 1.0;
    block[(1, 1)] = -1.0 - delta;
    block[(2, 2)] = -0.5;
    block[(2, 3)] = 20.0;
    block[(3, 2)] = -20.0;
    block[(3, 3)] = -0.5;
    block[(4, 4)] = -3.0;
    block[(5, 5)] = -7.0;
    let t = Mat::<f64>::from_fn(6, 6, |i, j| {
        f64::from(u8::from(i == j)) + 0.3 * (((i * 7 + j * 3) % 5) as f64 - 2.0) / 2.0
    });
    StateSpace::new(
        t.partial_piv_lu().solve(&(&block * &t)),
        base.b().clone(),
        base.c().clone(),
        base.d().clone(),
    )
    .unwrap()
}

#[test]
fn nearly_defective_systems_hand_over_to_hessenberg_and_stay_accurate() {
    let f = grid(0.0, 5.0, 101);
    let mut seen_handover = false;
    for delta in [1e-1, 1e-3, 1e-5, 1e-7, 1e-9, 0.0] {
        let sys = nearly_defective(delta);
        let reference = freqresp(&sys, &f).unwrap();
        let hess = freqresp_with(&sys, &f, ResponsePath::Hessenberg).unwrap();
        let hess_err = worst_error(&hess, &reference);
        assert!(hess_err <= 1e-9, "δ {delta}: Hessenberg error {hess_err:e}");
        let plan = ResponsePlan::new(&sys, ResponsePath::Auto, 1_000_000).unwrap();
        match freqresp_with(&sys, &f, ResponsePath::Modal) {
            Ok(modal) => {
                let kappa = modal.accuracy.eigenvector_condition.unwrap();
                let modal_err = worst_error(&modal, &reference);
                // The modal error grows with κ(V): the threshold keeps the auto path off it.
                if kappa <= ridelab::lti::fast_freqresp::MODAL_CONDITION_LIMIT {
                    assert!(
                        modal_err <= 1e-9,
                        "δ {delta}: κ {kappa:e}, error {modal_err:e}"
                    );
                    assert_eq!(plan.path(), ResponsePath::Modal, "δ {delta}: κ {kappa:e}");
                } else {
                    assert_eq!(
                        plan.path(),
                        ResponsePath::Hessenberg,
                        "δ {delta}: κ {kappa:e}"
                    );
                    seen_handover = true;
                }
            }
            Err(_) => {
                assert_eq!(plan.path(), ResponsePath::Hessenberg, "δ {delta}");
                seen_handover = true;
            }
        }
    }
    assert!(seen_handover, "some δ must be past the modal limit");
}

/// One lightly damped mode at `f0` Hz with decay rate `sigma` plus a well-damped one.
fn resonator(f0: f64, sigma: f64) -> StateSpace {
    let w0 = 2.0 * std::f64::consts::PI * f0;
    let mut a = Mat::<f64>::zeros(4, 4);
    a[(0, 0)] = -sigma;
    a[(0, 1)] = w0;
    a[(1, 0)] = -w0;
    a[(1, 1)] = -sigma;
    a[(2, 2)] = -2.0;
    a[(2, 3)] = 5.0;
    a[(3, 2)] = -5.0;
    a[(3, 3)] = -2.0;
    StateSpace::new(
        a,
        Mat::from_fn(4, 1, |i, _| f64::from(u8::from(i % 2 == 0))),
        Mat::from_fn(2, 4, |i, j| f64::from(u8::from((i + j) % 2 == 0))),
        Mat::zeros(2, 1),
    )
    .unwrap()
}

#[test]
fn a_pole_next_to_the_grid_is_resolved_and_a_pole_on_it_is_refused() {
    let f = [4.0, 5.0 - 1e-6, 5.0, 5.0 + 1e-6, 6.0];
    // 1e-6 rad/s from the axis: |H| ~ 1e6 at 5 Hz, still a regular point for every path.
    let sys = resonator(5.0, 1e-6);
    let reference = freqresp(&sys, &f).unwrap();
    assert!(reference.at(2, 0, 0).norm() > 1e5);
    // Here the problem itself is ill-conditioned: cond(jωI − A) ≈ 31 / 1e-6 ≈ 3e7, so every
    // backward-stable route, the reference included, is only good to ~3e7 ε ≈ 3e-9 relative.
    // (The modal path's version of the same: the eigenvalue's rounding ε|λ| over the 1e-6
    // rad/s distance.) 2e-8 allows both sides that much.
    for (path, tol) in [
        (ResponsePath::Modal, 2e-8),
        (ResponsePath::Hessenberg, 2e-8),
        (ResponsePath::Auto, 2e-8),
    ] {
        let err = worst_error(&freqresp_with(&sys, &f, path).unwrap(), &reference);
        assert!(err <= tol, "{path:?}: error {err:e}");
    }
    let undamped = resonator(5.0, 0.0);
    for path in [
        ResponsePath::Lu,
        ResponsePath::Modal,
        ResponsePath::Hessenberg,
        ResponsePath::Auto,
    ] {
        let err = freqresp_with(&undamped, &[5.0], path)
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("5 Hz") || err.contains("pole"),
            "{path:?}: {err}"
        );
    }
}

#[test]
fn conjugate_symmetry_and_dc_gain_hold_on_the_fast_paths() {
    // Identities that need no reference: H(−jω) = conj H(jω) and H(0) = D − C A⁻¹ B.
    let sys = random_stable(9, 2, 3, 31);
    let minus_a_inv_b = sys.a().partial_piv_lu().solve(&sys.b());
    for path in [ResponsePath::Modal, ResponsePath::Hessenberg] {
        let fr = freqresp_with(&sys, &[-3.3, 0.0, 3.3], path).unwrap();
        for i in 0..3 {
            for j in 0..2 {
                let (neg, pos) = (fr.at(0, i, j), fr.at(2, i, j));
                assert!((neg - pos.conj()).norm() <= 1e-12 * (1.0 + pos.norm()));
                let dc: f64 = -(0..9)
                    .map(|k| sys.c()[(i, k)] * minus_a_inv_b[(k, j)])
                    .sum::<f64>();
                let got = fr.at(1, i, j);
                assert!((got - c64::new(dc, 0.0)).norm() <= 1e-12 * (1.0 + dc.abs()));
            }
        }
    }
}

fn fk_of(k: usize, f: &[f64]) -> f64 {
    f[k]
}

#[test]
fn prepared_responses_equal_a_plain_lu_per_frequency_and_the_fast_path() {
    // `PreparedResponse` (what the RMS quadrature and the peak searches call thousands of
    // times) runs faer's in-place LU and solve on reused buffers: the kernels `partial_piv_lu`
    // runs, so the bits must be the same as one plain LU per frequency. Reports rely on that:
    // a channel a design cuts off (the ideal decoupled rear) stays exactly 0. Its Hessenberg
    // variant is held to the reference by the same 1e-9 of the row's largest |H| as above.
    let f = grid(0.0, 20.0, 201);
    for (file, model) in data_models() {
        for design in model.design_names() {
            let sys = model.state_space(Some(design)).unwrap();
            let prepared = PreparedResponse::state_space_lu(&sys).unwrap();
            // the direct second-order route (the default wherever a model file gives M, C, K)
            let direct = PreparedResponse::new(&sys).unwrap().values(&f).unwrap();
            let s = prepared.system();
            let (n, ny, nu) = (s.n_states(), s.outputs().len(), s.inputs().len());
            let exact = prepared.values(&f).unwrap();
            let fast = PreparedResponse::hessenberg(&sys)
                .unwrap()
                .values(&f)
                .unwrap();
            let b = Mat::<c64>::from_fn(n, nu, |i, j| c64::new(s.b()[(i, j)], 0.0));
            let c = Mat::<c64>::from_fn(ny, n, |i, j| c64::new(s.c()[(i, j)], 0.0));
            for (k, &fk) in f.iter().enumerate() {
                let w = c64::new(0.0, std::f64::consts::TAU * fk);
                let z = Mat::<c64>::from_fn(n, n, |i, j| {
                    (if i == j { w } else { c64::new(0.0, 0.0) }) - c64::new(s.a()[(i, j)], 0.0)
                });
                let h = &c * z.partial_piv_lu().solve(&b);
                for i in 0..ny {
                    for j in 0..nu {
                        let want = h[(i, j)] + s.d()[(i, j)] + w * s.e()[(i, j)];
                        let got = exact[(k * ny + i) * nu + j];
                        assert_eq!(
                            (got.re.to_bits(), got.im.to_bits()),
                            (want.re.to_bits(), want.im.to_bits()),
                            "{file} {design} at {fk} Hz, ({i}, {j})"
                        );
                    }
                }
            }
            for i in 0..ny {
                let scale = (0..f.len() * nu)
                    .map(|kj| exact[(kj / nu * ny + i) * nu + kj % nu].norm())
                    .fold(0.0, f64::max)
                    .max(1e-300);
                for kj in 0..f.len() * nu {
                    let at = (kj / nu * ny + i) * nu + kj % nu;
                    let err = (fast[at] - exact[at]).norm() / scale;
                    assert!(err <= 1e-9, "{file} {design} output {i}: {err:e}");
                    let err = (direct[at] - exact[at]).norm() / scale;
                    assert!(err <= 1e-9, "{file} {design} output {i} direct: {err:e}");
                    if exact[at].norm() == 0.0 && fk_of(kj / nu, &f) > 0.0 {
                        assert_eq!(
                            direct[at].norm(),
                            0.0,
                            "{file} {design} output {i}: a cut-off channel"
                        );
                    }
                }
            }
        }
    }
    let undamped = resonator(5.0, 0.0);
    for prepared in [
        PreparedResponse::new(&undamped).unwrap(),
        PreparedResponse::hessenberg(&undamped).unwrap(),
    ] {
        let err = prepared.values(&[4.0, 5.0]).unwrap_err().to_string();
        assert!(err.contains("5 Hz") || err.contains("pole"), "{err}");
    }
}
