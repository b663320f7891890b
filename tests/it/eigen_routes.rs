//! The two eigendecomposition routes held to each other: nalgebra's real Schur form with a
//! back-substitution for the eigenvectors (vehicle-sized matrices, what sweeps use) and faer's
//! solver (large matrices), on every data file and design, on seeded random systems and on a
//! nearly defective one.
//!
//! Tolerances: eigenvalues agree to 1e-10 of the largest |λ| (each route is backward stable, so
//! simple, well-separated eigenvalues differ by rounding, ~1e-14 measured); unit eigenvectors
//! agree up to a phase, |v_aᴴ v_b| ≥ 1 − 1e-8; both residuals are below 1e-12; the κ₁(V)
//! estimates agree within a factor of 2 (the same estimator on the same V up to column phases).

use faer::prelude::*;
use faer::{c64, Mat};
use ridelab::lti::eigen::{Eigen, EigenRoute, MODAL_CONDITION_LIMIT, SMALL_N};
use ridelab::lti::random_system::random_stable;
use ridelab::model::Model;

fn data_matrices() -> Vec<(String, Mat<f64>)> {
    let mut out = Vec::new();
    for entry in std::fs::read_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/data")).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "json") {
            let model = Model::from_file(&path).unwrap();
            for design in model.design_names() {
                let a = model.state_space(Some(design)).unwrap().a().clone();
                out.push((format!("{} {design}", path.display()), a));
            }
        }
    }
    assert!(
        out.len() >= 8,
        "expected the seed data files and their designs"
    );
    out
}

fn compare(name: &str, a: &Mat<f64>) {
    let quick = Eigen::with_route(a, EigenRoute::SchurBackSubstitution).unwrap();
    let faer = Eigen::with_route(a, EigenRoute::Faer).unwrap();
    let n = a.nrows();
    assert_eq!(quick.lambda.len(), n);
    let scale = faer.lambda.iter().map(|l| l.norm()).fold(0.0, f64::max);
    for (j, l) in quick.lambda.iter().enumerate() {
        let (k, dist) = faer
            .lambda
            .iter()
            .enumerate()
            .map(|(k, m)| (k, (l - m).norm()))
            .min_by(|x, y| x.1.total_cmp(&y.1))
            .unwrap();
        assert!(dist <= 1e-10 * scale, "{name}: λ {l} off by {dist:e}");
        let dot: c64 = (0..n)
            .map(|i| quick.v[(i, j)].conj() * faer.v[(i, k)])
            .sum();
        assert!(
            dot.norm() >= 1.0 - 1e-8,
            "{name}: eigenvector of {l} differs (|vᴴw| = {})",
            dot.norm()
        );
    }
    assert!(
        quick.residual < 1e-12,
        "{name}: residual {:e}",
        quick.residual
    );
    assert!(
        faer.residual < 1e-12,
        "{name}: faer residual {:e}",
        faer.residual
    );
    let ratio = quick.condition / faer.condition;
    assert!(
        (0.5..=2.0).contains(&ratio),
        "{name}: κ {:e} vs {:e}",
        quick.condition,
        faer.condition
    );
}

#[test]
fn schur_route_equals_faer_on_every_data_file_and_design() {
    for (name, a) in data_matrices() {
        compare(&name, &a);
    }
}

#[test]
fn schur_route_equals_faer_on_seeded_random_systems() {
    for n in [1, 2, 3, 5, 8, 13, SMALL_N] {
        for seed in 0..4 {
            let a = random_stable(n, 1, 1, 100 + seed).a().clone();
            // A random similarity so T is not already block diagonal.
            let t = Mat::<f64>::from_fn(n, n, |i, j| {
                f64::from(u8::from(i == j))
                    + 0.2 * (((i * 5 + j * 11 + seed as usize) % 7) as f64 - 3.0) / 3.0
            });
            let a = t.partial_piv_lu().solve(&(&a * &t));
            compare(&format!("random n = {n} seed {seed}"), &a);
        }
    }
}

/// A hidden Jordan block: both routes must report an ill-conditioned basis, so no modal route
/// is taken on it.
#[test]
fn both_routes_flag_a_defective_matrix() {
    let mut a = Mat::<f64>::zeros(4, 4);
    a[(0, 0)] = -1.0;
    a[(0, 1)] = 1.0;
    a[(1, 1)] = -1.0;
    a[(2, 2)] = -0.5;
    a[(2, 3)] = 20.0;
    a[(3, 2)] = -20.0;
    a[(3, 3)] = -0.5;
    let t = Mat::<f64>::from_fn(4, 4, |i, j| {
        f64::from(u8::from(i == j)) + 0.3 * (((i * 7 + j * 3) % 5) as f64 - 2.0) / 2.0
    });
    let a = t.partial_piv_lu().solve(&(&a * &t));
    // A route may refuse the matrix (an error is an honest answer), but at least one answers
    // and every answer flags the basis.
    let mut answered = 0;
    for route in [EigenRoute::SchurBackSubstitution, EigenRoute::Faer] {
        match Eigen::with_route(&a, route) {
            Ok(e) => {
                answered += 1;
                assert!(
                    e.condition > MODAL_CONDITION_LIMIT,
                    "{route:?}: κ {:e}",
                    e.condition
                );
            }
            Err(e) => assert!(matches!(e, ridelab::Error::Numerical(_)), "{route:?}: {e}"),
        }
    }
    assert!(answered >= 1, "no route answered");
    // and the automatic choice still returns a usable decomposition for the pole list
    let e = Eigen::new(&a).unwrap();
    assert!(!e.is_well_conditioned());
}
