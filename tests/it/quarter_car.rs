//! The quarter car against its closed-form transmissibility, and the DC gains.
//!
//! Tolerance 1e-10 relative (plus 1e-12 of the largest acceleration gain as an absolute floor
//! near zeros): the closed form and the 4-state LU are both accurate to ~1e-14 here.

use crate::common;
use ridelab::{Input, Output};

use common::*;
use ridelab::lti::freqresp;
use ridelab::{Model, QuarterCar, Vehicle};

fn quarter(path: &str) -> QuarterCar {
    match Model::from_file(&repo_path(path)).unwrap().vehicle {
        Vehicle::QuarterCar(q) => q,
        _ => panic!("{path} is a quarter car"),
    }
}

fn check_closed_form(q: &QuarterCar) {
    let sys = ridelab::StateSpace::from_mechanical(&q.mechanical()).unwrap();
    let f: Vec<f64> = (0..=400).map(|k| k as f64 * 0.05).collect();
    let fr = freqresp(&sys, &f).unwrap();
    // Absolute floor: 1e-12 of the channel's peak, for points where the response is ~0
    // (accelerations at 0 Hz come out as C x + D cancelling to ~1e-13).
    let accel_peak = f
        .iter()
        .map(|&fk| {
            (2.0 * std::f64::consts::PI * fk).powi(2) * quarter_car_closed_form(q, fk).0.norm()
        })
        .fold(1.0, f64::max);
    for (k, &fk) in f.iter().enumerate() {
        let (xs, xu) = quarter_car_closed_form(q, fk);
        let w = 2.0 * std::f64::consts::PI * fk;
        let jw = num_complex::Complex64::new(0.0, w);
        // Every output the model has, by name, against the closed form: an output without
        // a closed form here fails the test (so a new output cannot go unchecked).
        let zt =
            num_complex::Complex64::new(q.tyre_stiffness_n_per_m, w * q.tyre_damping_n_s_per_m);
        let cases: Vec<(String, num_complex::Complex64, num_complex::Complex64)> = fr
            .outputs
            .iter()
            .enumerate()
            .map(|(i, ch)| {
                let want = match ch.name.as_ref() {
                    "body_disp" => xs,
                    "wheel_disp" => xu,
                    "body_vel" => jw * xs,
                    "wheel_vel" => jw * xu,
                    "travel_rate" => jw * (xs - xu),
                    "body_accel" => -w * w * xs,
                    "wheel_accel" => -w * w * xu,
                    "travel" => xs - xu,
                    "tyre_deflection" => xu - 1.0,
                    // dynamic tyre load: positive when the tyre presses harder on the road
                    "tyre_load" => zt * (1.0 - xu),
                    other => panic!("no closed form for quarter-car output {other}"),
                };
                (ch.name.to_string(), fr.at(k, i, 0), want)
            })
            .collect();
        for (name, got, want) in cases {
            let err = (got - want).norm();
            // the tyre load is k_t times a displacement: its floor scales with k_t
            let floor = if name == "tyre_load" {
                1e-12 * accel_peak * q.tyre_stiffness_n_per_m
            } else {
                1e-12 * accel_peak
            };
            assert!(
                err <= 1e-10 * want.norm() + floor,
                "{name} at {fk} Hz: {got} vs closed form {want}"
            );
        }
    }
}

#[test]
fn every_quarter_car_in_data_matches_the_closed_form() {
    for p in [
        "data/ali2023_quarter_car.json",
        "data/patil2012_lab_rig.json",
        "data/zhang2016_front_quarter.json",
        "data/zhang2016_rear_quarter.json",
    ] {
        check_closed_form(&quarter(p));
    }
}

#[test]
fn dc_gains_are_exact() {
    for p in [
        "data/ali2023_quarter_car.json",
        "data/zhang2016_front_quarter.json",
    ] {
        let q = quarter(p);
        let sys = ridelab::StateSpace::from_mechanical(&q.mechanical()).unwrap();
        let fr = freqresp(&sys, &[0.0]).unwrap();
        let get = |n: &str| fr.channel(Output(n), Input("road")).unwrap()[0];
        assert!(
            (get("body_disp") - 1.0).norm() < 1e-12,
            "body follows the road statically"
        );
        assert!((get("wheel_disp") - 1.0).norm() < 1e-12);
        assert!(get("travel").norm() < 1e-12 && get("tyre_deflection").norm() < 1e-12);
        assert!(get("body_accel").norm() < 1e-9 && get("tyre_load").norm() < 1e-6);
    }
}

#[test]
fn undamped_frequencies_match_the_two_dof_closed_form() {
    // With c_s = c_t = 0 the poles are ±jω with ω² roots of
    // m_s m_u ω⁴ − (m_s (k_s + k_t) + m_u k_s) ω² + k_s k_t = 0.
    let mut q = quarter("data/zhang2016_front_quarter.json");
    q.damping_n_s_per_m = 0.0;
    let want = quarter_car_undamped_rad_s(&q);
    let sys = ridelab::StateSpace::from_mechanical(&q.mechanical()).unwrap();
    let mut got: Vec<f64> = sys
        .poles()
        .unwrap()
        .iter()
        .filter(|p| p.im > 0.0)
        .map(|p| p.im)
        .collect();
    got.sort_by(f64::total_cmp);
    assert_eq!(got.len(), 2);
    for (g, w) in got.iter().zip(want) {
        assert!(
            (g / w - 1.0).abs() < 1e-10,
            "undamped frequency {g} vs closed form {w}"
        );
    }
    for p in sys.poles().unwrap() {
        assert!(
            p.re.abs() < 1e-9 * p.norm(),
            "undamped poles lie on the imaginary axis: {p}"
        );
    }
}
