//! The state-space route against an independent direct solve of the paper's second-order
//! equations, (−ω²M + jωC + K) Q = (K_i + jωC_i) U, for every design, every output and both
//! inputs, with and without tyre damping.
//!
//! Tolerance: |H_ss − H_direct| ≤ 1e-9·|H_direct| + 1e-12·peak, where peak is the output's
//! largest magnitude on the grid over both inputs. Both routes are backward stable on 4–8 unknowns with
//! condition numbers ≲ 1e4, so 1e-9 relative leaves four orders of margin; the absolute floor
//! only matters where a response is (exactly or nearly) zero, e.g. the decoupled rear.

use crate::common;

use common::*;
use num_complex::Complex64 as C;
use ridelab::lti::freqresp;
use ridelab::{HalfCar, HalfCarDesign};

fn grid() -> Vec<f64> {
    // 0 Hz, both body modes, both wheel hops, and beyond the band.
    let mut f: Vec<f64> = (0..=160).map(|k| k as f64 * 0.125).collect();
    f.extend([1.1352, 1.174, 1.396, 9.252, 9.28, 35.0, 120.0]);
    f
}

fn check_design(car: &HalfCar, design: HalfCarDesign) {
    let sys = car.state_space(design).unwrap();
    let f = grid();
    let fr = freqresp(&sys, &f).unwrap();
    let unit = |j: usize, k: usize| {
        if k == j {
            C::new(1.0, 0.0)
        } else {
            C::new(0.0, 0.0)
        }
    };
    // direct[j][k]: physical phasors for a unit input j at frequency k
    let direct: Vec<Vec<_>> = (0..fr.inputs.len())
        .map(|j| {
            f.iter()
                .map(|&fk| match design {
                    HalfCarDesign::Coupled => coupled_direct(car, None, fk, unit(j, 0), unit(j, 1)),
                    HalfCarDesign::DualDamper => coupled_direct(
                        car,
                        Some(car.dual_damper_gain()),
                        fk,
                        unit(j, 0),
                        unit(j, 1),
                    ),
                    HalfCarDesign::IdealDecoupled => {
                        decoupled_direct(car, fk, unit(j, 0), unit(j, 1))
                    }
                })
                .collect()
        })
        .collect();
    let mut worst: f64 = 0.0;
    for (i, output) in fr.outputs.iter().enumerate() {
        let want: Vec<Vec<C>> = direct
            .iter()
            .map(|d| {
                f.iter()
                    .zip(d)
                    .map(|(&fk, p)| half_car_output(p, car, &output.name, fk))
                    .collect()
            })
            .collect();
        // The output's scale over both inputs: the floor for responses that are ~0.
        let peak = want.iter().flatten().map(|z| z.norm()).fold(0.0, f64::max);
        for (j, input) in fr.inputs.iter().enumerate() {
            for (k, w) in want[j].iter().enumerate() {
                let got = fr.at(k, i, j);
                let err = (got - w).norm();
                let tol = 1e-9 * w.norm() + 1e-12 * peak;
                assert!(
                    err <= tol,
                    "{design} {}/{} at {} Hz: state space {got}, direct {w}, |d| = {err:e} > {tol:e}",
                    output.name,
                    input.name,
                    f[k]
                );
                if w.norm() > 1e-3 * peak {
                    worst = worst.max(err / w.norm());
                }
            }
        }
    }
    eprintln!("{design}: worst relative error where |H| > 1e-3 peak: {worst:.2e}");
    assert!(worst < 1e-9);
}

#[test]
fn every_design_matches_the_direct_solve_without_tyre_damping() {
    for d in HalfCarDesign::ALL {
        check_design(&zhang(), d);
    }
}

#[test]
fn every_design_matches_the_direct_solve_with_tyre_damping() {
    // Unequal front/rear tyre damping exercises the input-rate terms (D shift and E).
    let car = with_tyre_damping(zhang(), 180.0, 95.0);
    for d in HalfCarDesign::ALL {
        check_design(&car, d);
    }
}

#[test]
fn an_asymmetric_car_matches_too() {
    let mut car = zhang();
    car.rear.spring_stiffness_n_per_m = 21_000.0;
    car.rear.damping_n_s_per_m = 1_400.0;
    car.rear.unsprung_mass_kg = 48.0;
    car.dual_damper_gain_kg_m = Some(-40.0);
    let car = with_tyre_damping(car, 60.0, 0.0);
    for d in HalfCarDesign::ALL {
        check_design(&car, d);
    }
}

#[test]
fn tyre_damping_makes_wheel_acceleration_improper_not_wrong() {
    let car = with_tyre_damping(zhang(), 180.0, 0.0);
    let sys = car.state_space(HalfCarDesign::Coupled).unwrap();
    assert!(
        !sys.is_proper(),
        "with tyre damping, wheel accel / road has an input-rate term"
    );
    let clean = zhang().state_space(HalfCarDesign::Coupled).unwrap();
    assert!(
        clean.is_proper(),
        "without tyre damping the model is proper"
    );
    // At high frequency |wheel accel / road| → c_t ω / m_u (the tyre damper drives the wheel).
    let f = 2000.0;
    let h = freqresp(
        &sys.select(&["road_front"], &["front_wheel_accel"]).unwrap(),
        &[f],
    )
    .unwrap()
    .at(0, 0, 0);
    let asymptote = 180.0 * 2.0 * std::f64::consts::PI * f / 60.0;
    assert!(
        (h.norm() / asymptote - 1.0).abs() < 0.01,
        "|H| = {}, asymptote {asymptote}",
        h.norm()
    );
}
