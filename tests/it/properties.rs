//! Property tests over random physically valid quarter and half cars (proptest, fixed ChaCha
//! seed so CI runs the same cases every time): finite responses, conjugate symmetry, DC gains,
//! invariance of natural frequencies under a common scaling of masses and stiffnesses, and the
//! exact zero of the ideal-decoupled rear.

use num_complex::Complex64 as C;
use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
use ridelab::analysis::modes::modes;
use ridelab::lti::freqresp;
use ridelab::model::Corner;
use ridelab::{HalfCar, HalfCarDesign, Model, QuarterCar, Vehicle};
use ridelab::{Input, Output};

fn runner(seed: u8) -> TestRunner {
    TestRunner::new_with_rng(
        Config {
            cases: 48,
            failure_persistence: None,
            ..Config::default()
        },
        TestRng::from_seed(RngAlgorithm::ChaCha, &[seed; 32]),
    )
}

fn corner() -> impl Strategy<Value = Corner> {
    (
        10.0..150.0f64,
        5e3..6e4f64,
        0.0..4e3f64,
        5e4..6e5f64,
        prop_oneof![Just(0.0), 0.0..500.0f64],
    )
        .prop_map(|(m, k, c, kt, ct)| Corner {
            unsprung_mass_kg: m,
            spring_stiffness_n_per_m: k,
            damping_n_s_per_m: c,
            tyre_stiffness_n_per_m: kt,
            tyre_damping_n_s_per_m: ct,
        })
}

fn half_car() -> impl Strategy<Value = HalfCar> {
    (
        200.0..2000.0f64,
        0.5..1.5f64,
        0.6..2.0f64,
        0.6..2.0f64,
        corner(),
        corner(),
        prop_oneof![Just(None), (-300.0..300.0f64).prop_map(Some)],
    )
        .prop_map(|(m, r2, a, b, front, rear, g)| HalfCar {
            body_mass_kg: m,
            pitch_inertia_kg_m2: m * a * b * r2, // dynamic index 0.5–1.5
            cg_to_front_axle_m: a,
            cg_to_rear_axle_m: b,
            front,
            rear,
            dual_damper_gain_kg_m: g,
        })
}

fn quarter_car() -> impl Strategy<Value = QuarterCar> {
    (50.0..800.0f64, corner()).prop_map(|(ms, c)| QuarterCar {
        sprung_mass_kg: ms,
        unsprung_mass_kg: c.unsprung_mass_kg,
        spring_stiffness_n_per_m: c.spring_stiffness_n_per_m,
        damping_n_s_per_m: c.damping_n_s_per_m + 50.0,
        tyre_stiffness_n_per_m: c.tyre_stiffness_n_per_m,
        tyre_damping_n_s_per_m: c.tyre_damping_n_s_per_m,
    })
}

const FREQS: [f64; 5] = [0.4, 1.2, 3.3, 9.7, 18.0];

#[test]
fn half_car_responses_are_finite_symmetric_and_have_the_right_dc_gains() {
    runner(1)
        .run(&half_car(), |h| {
            for d in HalfCarDesign::ALL {
                let sys = h.state_space(d).expect("a valid car builds");
                let pos = freqresp(&sys, &FREQS).expect("no pole on the axis for a damped car");
                let neg = freqresp(&sys, &FREQS.map(|f| -f)).unwrap();
                for k in 0..FREQS.len() {
                    for i in 0..sys.outputs().len() {
                        for j in 0..2 {
                            let (p, n) = (pos.at(k, i, j), neg.at(k, i, j));
                            prop_assert!(p.re.is_finite() && p.im.is_finite());
                            prop_assert!(
                                (p - n.conj()).norm() <= 1e-10 * (1.0 + p.norm()),
                                "{d}: H(-jw) = conj H(jw)"
                            );
                        }
                    }
                }
                // DC: both roads up by 1 lifts the whole car by 1, with no deflection, pitch or load
                let dc = freqresp(&sys, &[0.0]).unwrap();
                let both = |o: &str| {
                    dc.channel(Output(o), Input("road_front")).unwrap()[0]
                        + dc.channel(Output(o), Input("road_rear")).unwrap()[0]
                };
                prop_assert!(
                    (both("body_disp") - 1.0).norm() < 1e-9,
                    "{d}: body follows the road"
                );
                for o in [
                    "pitch",
                    "front_travel",
                    "rear_tyre_deflection",
                    "front_tyre_load",
                ] {
                    prop_assert!(
                        both(o).norm() < 1e-6 * (1.0 + h.front.tyre_stiffness_n_per_m),
                        "{d}: {o} at DC"
                    );
                }
                if d == HalfCarDesign::IdealDecoupled {
                    let rear = freqresp(
                        &sys.select(&["road_front"], &["rear_body_accel", "rear_travel"])
                            .unwrap(),
                        &FREQS,
                    )
                    .unwrap();
                    for k in 0..FREQS.len() {
                        prop_assert!(
                            rear.at(k, 0, 0) == C::new(0.0, 0.0)
                                && rear.at(k, 1, 0) == C::new(0.0, 0.0)
                        );
                    }
                }
            }
            Ok(())
        })
        .unwrap();
}

#[test]
fn front_road_dc_gain_of_the_coupled_car_is_the_lever_rule() {
    runner(2)
        .run(&half_car(), |h| {
            let sys = h.state_space(HalfCarDesign::Coupled).unwrap();
            let dc = freqresp(&sys, &[0.0]).unwrap();
            let l = h.wheelbase_m();
            prop_assert!(
                (dc.channel(Output("body_disp"), Input("road_front"))
                    .unwrap()[0]
                    - h.cg_to_rear_axle_m / l)
                    .norm()
                    < 1e-9
            );
            prop_assert!(
                (dc.channel(Output("front_body_disp"), Input("road_front"))
                    .unwrap()[0]
                    - 1.0)
                    .norm()
                    < 1e-9
            );
            prop_assert!(
                (dc.channel(Output("pitch"), Input("road_front")).unwrap()[0] + 1.0 / l).norm()
                    < 1e-9
            );
            Ok(())
        })
        .unwrap();
}

#[test]
fn scaling_masses_and_stiffnesses_together_keeps_natural_frequencies() {
    // k/m unchanged; damping scaled too so that ζ is unchanged as well.
    runner(3)
        .run(&(quarter_car(), 0.01..100.0f64), |(q, s)| {
            let scaled = QuarterCar {
                sprung_mass_kg: q.sprung_mass_kg * s,
                unsprung_mass_kg: q.unsprung_mass_kg * s,
                spring_stiffness_n_per_m: q.spring_stiffness_n_per_m * s,
                damping_n_s_per_m: q.damping_n_s_per_m * s,
                tyre_stiffness_n_per_m: q.tyre_stiffness_n_per_m * s,
                tyre_damping_n_s_per_m: q.tyre_damping_n_s_per_m * s,
            };
            let f = |q: &QuarterCar| {
                let m = Model {
                    name: "p".into(),
                    source: None,
                    notes: None,
                    assumptions: Default::default(),
                    vehicle: Vehicle::QuarterCar(q.clone()),
                };
                let sys = m.state_space(None).unwrap();
                modes(&sys, &m.modal_coordinates(), None)
                    .unwrap()
                    .iter()
                    .map(|m| (m.natural_freq_hz, m.damping_ratio))
                    .collect::<Vec<_>>()
            };
            let (a, b) = (f(&q), f(&scaled));
            prop_assert_eq!(a.len(), b.len());
            for (x, y) in a.iter().zip(&b) {
                prop_assert!((x.0 / y.0 - 1.0).abs() < 1e-9 && (x.1 - y.1).abs() < 1e-9);
            }
            Ok(())
        })
        .unwrap();
}
