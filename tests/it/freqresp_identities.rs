//! Identities every frequency response must satisfy, the faer path against nalgebra on the same
//! matrices, faer's poles against nalgebra's Schur, and refusals (pole on the grid, bad grids).

use crate::common;
use ridelab::{Input, Output};

use common::*;
use nalgebra::DMatrix;
use num_complex::Complex64 as C;
use ridelab::lti::{freqresp, FrequencyGrid, Spacing};
use ridelab::{Error, HalfCarDesign, StateSpace};

fn to_na(m: &faer::Mat<f64>) -> DMatrix<f64> {
    DMatrix::from_fn(m.nrows(), m.ncols(), |i, j| m[(i, j)])
}

fn systems() -> Vec<(String, StateSpace)> {
    let mut v = Vec::new();
    for car in [zhang(), with_tyre_damping(zhang(), 150.0, 150.0)] {
        for d in HalfCarDesign::ALL {
            v.push((
                format!("{d} c_t={}", car.front.tyre_damping_n_s_per_m),
                car.state_space(d).unwrap(),
            ));
        }
    }
    v
}

#[test]
fn conjugate_symmetry() {
    for (name, sys) in systems() {
        let f = [0.3, 1.17, 4.0, 9.26, 19.0];
        let neg: Vec<f64> = f.iter().map(|x| -x).collect();
        let a = freqresp(&sys, &f).unwrap();
        let b = freqresp(&sys, &neg).unwrap();
        for k in 0..f.len() {
            for i in 0..a.outputs.len() {
                for j in 0..a.inputs.len() {
                    let (p, m) = (a.at(k, i, j), b.at(k, i, j));
                    assert!(
                        (p - m.conj()).norm() <= 1e-12 * (1.0 + p.norm()),
                        "{name}: H(-jw) != conj H(jw)"
                    );
                }
            }
        }
    }
}

#[test]
fn acceleration_is_minus_omega_squared_displacement() {
    let pairs = [
        ("body_accel", "body_disp"),
        ("pitch_accel", "pitch"),
        ("front_body_accel", "front_body_disp"),
        ("rear_wheel_accel", "rear_wheel_disp"),
    ];
    for (name, sys) in systems() {
        let f = [0.5, 1.3, 7.0, 9.3, 20.0];
        let fr = freqresp(&sys, &f).unwrap();
        for (acc, disp) in pairs {
            for input in ["road_front", "road_rear"] {
                let ha = fr.channel(Output(acc), Input(input)).unwrap();
                let hd = fr.channel(Output(disp), Input(input)).unwrap();
                for k in 0..f.len() {
                    let w = 2.0 * std::f64::consts::PI * f[k];
                    let want = hd[k] * (-w * w);
                    assert!(
                        (ha[k] - want).norm() <= 1e-10 * want.norm() + 1e-12,
                        "{name}: {acc} vs -w^2 {disp} at {} Hz",
                        f[k]
                    );
                }
            }
        }
    }
}

#[test]
fn faer_lu_matches_nalgebra_lu_on_the_same_matrices() {
    // Same (A, B, C, D, E); an independent LU and matrix product. 1e-11 relative.
    for (name, sys) in systems() {
        let (a, b, c, d, e) = (
            to_na(sys.a()),
            to_na(sys.b()),
            to_na(sys.c()),
            to_na(sys.d()),
            to_na(sys.e()),
        );
        let n = a.nrows();
        let f = [0.0, 0.77, 1.4, 9.27, 15.5];
        let fr = freqresp(&sys, &f).unwrap();
        let want: Vec<DMatrix<C>> = f
            .iter()
            .map(|&fk| {
                let s = C::new(0.0, 2.0 * std::f64::consts::PI * fk);
                let z = DMatrix::<C>::from_fn(
                    n,
                    n,
                    |i, j| if i == j { s } else { C::new(0.0, 0.0) } - a[(i, j)],
                );
                let x = z.lu().solve(&b.map(|x| C::new(x, 0.0))).unwrap();
                c.map(|x| C::new(x, 0.0)) * x + d.map(|x| C::new(x, 0.0)) + e.map(|x| s * x)
            })
            .collect();
        for i in 0..sys.outputs().len() {
            // absolute floor: 1e-12 of the output's largest value (tyre loads are ~1e5 N/m)
            let scale = want
                .iter()
                .flat_map(|h| h.row(i).iter().map(|z| z.norm()).collect::<Vec<_>>())
                .fold(0.0, f64::max);
            for (k, h) in want.iter().enumerate() {
                for j in 0..sys.inputs().len() {
                    let got = fr.at(k, i, j);
                    assert!(
                        (got - h[(i, j)]).norm() <= 1e-11 * h[(i, j)].norm() + 1e-12 * scale,
                        "{name} ({i},{j}) at {} Hz",
                        f[k]
                    );
                }
            }
        }
    }
}

#[test]
fn faer_poles_match_nalgebra_schur() {
    for (name, sys) in systems() {
        let mut ours = sys.poles().unwrap();
        let schur = to_na(sys.a())
            .try_schur(1e-14, 10_000)
            .expect("nalgebra Schur converges");
        let mut theirs: Vec<C> = schur.complex_eigenvalues().iter().copied().collect();
        let key = |z: &C| (z.im.abs(), z.im, z.re);
        let cmp = |x: &C, y: &C| key(x).partial_cmp(&key(y)).unwrap();
        ours.sort_by(cmp);
        theirs.sort_by(cmp);
        for (p, q) in ours.iter().zip(&theirs) {
            assert!(
                (p - q).norm() <= 1e-10 * q.norm(),
                "{name}: pole {p} vs nalgebra {q}"
            );
        }
        assert!(
            ours.iter().all(|p| p.re < 0.0),
            "{name}: passive car is stable"
        );
    }
}

#[test]
fn a_pole_on_the_grid_is_refused_with_its_frequency() {
    let mut q = ridelab::QuarterCar {
        sprung_mass_kg: 250.0,
        unsprung_mass_kg: 40.0,
        spring_stiffness_n_per_m: 16000.0,
        damping_n_s_per_m: 0.0,
        tyre_stiffness_n_per_m: 160000.0,
        tyre_damping_n_s_per_m: 0.0,
    };
    let sys = StateSpace::from_mechanical(&q.mechanical()).unwrap();
    let pole = sys
        .poles()
        .unwrap()
        .into_iter()
        .find(|p| p.im > 0.0)
        .unwrap();
    let f_pole = pole.im / (2.0 * std::f64::consts::PI);
    match freqresp(&sys, &[1.0, f_pole]) {
        Err(Error::PoleOnGrid { freq_hz, .. }) => assert_eq!(freq_hz, f_pole),
        other => panic!("expected PoleOnGrid, got {other:?}"),
    }
    let msg = freqresp(&sys, &[f_pole]).unwrap_err().to_string();
    assert!(
        msg.contains(&format!("{f_pole}")) && msg.contains("pole"),
        "{msg}"
    );
    // Near but not on the pole: answered, large and finite.
    let h = freqresp(&sys, &[f_pole * (1.0 + 1e-6)]).unwrap();
    assert!(h.at(0, 0, 0).norm().is_finite() && h.at(0, 0, 0).norm() > 1e3);
    q.damping_n_s_per_m = 1.0;
    let damped = StateSpace::from_mechanical(&q.mechanical()).unwrap();
    assert!(
        freqresp(&damped, &[f_pole]).is_ok(),
        "damped: no pole on the axis"
    );
}

#[test]
fn grids() {
    let g = FrequencyGrid::linear(0.0, 20.0, 5).unwrap();
    assert_eq!(g.freq_hz(), &[0.0, 5.0, 10.0, 15.0, 20.0]);
    let l = FrequencyGrid::log(0.1, 100.0, 4).unwrap();
    for (got, want) in l.freq_hz().iter().zip([0.1, 1.0, 10.0, 100.0]) {
        assert!((got / want - 1.0).abs() < 1e-14);
    }
    let cases: Vec<(Result<FrequencyGrid, Error>, &str)> = vec![
        (
            FrequencyGrid::linear(5.0, 1.0, 10),
            "fmax_hz = 1: must be greater than fmin_hz = 5",
        ),
        (
            FrequencyGrid::linear(1.0, 1.0, 10),
            "must be greater than fmin_hz",
        ),
        (
            FrequencyGrid::linear(-1.0, 1.0, 10),
            "fmin_hz = -1: must be >= 0 Hz",
        ),
        (
            FrequencyGrid::linear(0.0, f64::INFINITY, 10),
            "fmax_hz = inf: must be a finite number",
        ),
        (
            FrequencyGrid::linear(0.0, 1.0, 1),
            "points = 1: must be between 2",
        ),
        (
            FrequencyGrid::spaced(0.0, 1.0, 10, Spacing::Log),
            "must be > 0 for a logarithmic grid",
        ),
        (FrequencyGrid::list(vec![]), "needs at least one frequency"),
        (
            FrequencyGrid::list(vec![1.0, f64::NAN]),
            "freq_hz[1] = NaN: must be a finite number",
        ),
    ];
    for (r, want) in cases {
        let msg = r.unwrap_err().to_string();
        assert!(msg.contains(want), "'{msg}' should contain '{want}'");
    }
}
