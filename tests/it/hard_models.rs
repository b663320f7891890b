//! Physically legal but numerically hard models are answered, not crashed: a very stiff tyre,
//! very light wheels, a huge mass ratio, repeated modes (DI = 1 with equal corners), an undamped
//! car. Each is checked against the direct second-order solve with a tolerance scaled by the
//! model's conditioning (stated per case).

use crate::common;
use ridelab::{Input, Output};

use common::*;
use num_complex::Complex64 as C;
use ridelab::analysis::modes::modes;
use ridelab::analysis::random_response::{rms_lyapunov, RoadExcitation, Tracks};
use ridelab::lti::freqresp;
use ridelab::road::RoadSpectrum;
use ridelab::{Error, HalfCar, HalfCarDesign};

use common::half_car_model as model_of;

/// freqresp vs direct solve for every design; returns the worst relative error where |H| > 1e-6 peak.
fn check(h: &HalfCar, tol: f64) -> f64 {
    let f: Vec<f64> = [0.0, 0.3, 1.1, 1.4, 5.0, 9.3, 20.0, 80.0, 400.0].to_vec();
    let mut worst: f64 = 0.0;
    for d in HalfCarDesign::ALL {
        let sys = h.state_space(d).unwrap();
        let fr = freqresp(&sys, &f).unwrap();
        let one = C::new(1.0, 0.0);
        let zero = C::new(0.0, 0.0);
        for (k, &fk) in f.iter().enumerate() {
            let p = match d {
                HalfCarDesign::Coupled => coupled_direct(h, None, fk, one, zero),
                HalfCarDesign::DualDamper => {
                    coupled_direct(h, Some(h.dual_damper_gain()), fk, one, zero)
                }
                HalfCarDesign::IdealDecoupled => decoupled_direct(h, fk, one, zero),
            };
            for o in [
                "body_disp",
                "pitch",
                "front_travel",
                "rear_travel",
                "front_tyre_deflection",
                "body_accel",
            ] {
                let want = half_car_output(&p, h, o, fk);
                let got = fr.channel(Output(o), Input("road_front")).unwrap()[k];
                assert!(got.re.is_finite() && got.im.is_finite());
                if want.norm() > 1e-12 {
                    let e = (got - want).norm() / want.norm();
                    assert!(
                        e < tol,
                        "{d} {o} at {fk} Hz: {got} vs {want} (rel {e:e} > {tol:e})"
                    );
                    worst = worst.max(e);
                }
            }
        }
        let m = model_of(h);
        let ms = modes(&sys, &m.modal_coordinates(), m.axle_distances_m()).unwrap();
        assert!(
            ms.iter()
                .all(|m| m.natural_freq_hz.is_finite() && m.eigen_residual < 1e-10),
            "{d}: modes answered ({:e})",
            ms.iter().map(|m| m.eigen_residual).fold(0.0, f64::max)
        );
    }
    worst
}

#[test]
fn very_stiff_tyres() {
    // k_t = 1e9 N/m: wheel hop near 650 Hz, A spans 1e7/1; tolerance 1e-6 (cond(A) ~ 1e7 · ε ~ 1e-9 plus margin).
    let mut h = zhang();
    h.front.tyre_stiffness_n_per_m = 1e9;
    h.rear.tyre_stiffness_n_per_m = 1e9;
    let worst = check(&h, 1e-6);
    eprintln!("stiff tyres: worst relative error {worst:e}");
}

#[test]
fn very_light_wheels_and_a_huge_mass_ratio() {
    // 0.05 kg wheels under a 575 kg body: mass ratio 1e4; tolerance 1e-6.
    let mut h = zhang();
    h.front.unsprung_mass_kg = 0.05;
    h.rear.unsprung_mass_kg = 0.05;
    check(&h, 1e-6);
    // and a 50 t body on 60 kg wheels
    let mut h = zhang();
    h.body_mass_kg = 5e4;
    h.pitch_inertia_kg_m2 = 5e4 * 1.2;
    check(&h, 1e-6);
}

#[test]
fn repeated_modes_are_answered() {
    // DI = 1 and equal corners: front and rear quarter cars are identical, every mode is double.
    let mut h = zhang();
    h.cg_to_rear_axle_m = h.cg_to_front_axle_m;
    h.pitch_inertia_kg_m2 = h.body_mass_kg * h.cg_to_front_axle_m * h.cg_to_rear_axle_m;
    check(&h, 1e-8);
    let m = model_of(&h);
    let sys = m.state_space(Some("coupled")).unwrap();
    let ms = modes(&sys, &m.modal_coordinates(), m.axle_distances_m()).unwrap();
    assert_eq!(ms.len(), 4);
    assert!(
        (ms[0].natural_freq_hz - ms[1].natural_freq_hz).abs() < 1e-9 * ms[0].natural_freq_hz,
        "a double body mode"
    );
    let exc = RoadExcitation {
        road: RoadSpectrum::class('B').unwrap(),
        speed_m_s: 20.0,
        tracks: Tracks::Independent,
        wheelbase_m: None,
    };
    assert!(rms_lyapunov(&sys, &exc, &[])
        .unwrap()
        .rms("body_accel")
        .unwrap()
        .is_finite());
}

#[test]
fn an_undamped_car_is_answered_off_its_poles_and_refused_on_them() {
    let mut h = zhang();
    for c in [&mut h.front, &mut h.rear] {
        c.damping_n_s_per_m = 0.0;
    }
    let sys = h.state_space(HalfCarDesign::Coupled).unwrap();
    let poles = sys.poles().unwrap();
    assert!(
        poles.iter().all(|p| p.re.abs() < 1e-9 * p.norm()),
        "undamped: poles on the imaginary axis"
    );
    let f_pole = poles.iter().find(|p| p.im > 0.0).unwrap().im / std::f64::consts::TAU;
    match freqresp(&sys, &[0.5, f_pole]) {
        Err(Error::PoleOnGrid { freq_hz, .. }) => assert_eq!(freq_hz, f_pole),
        other => panic!("expected a refusal naming {f_pole} Hz, got {other:?}"),
    }
    check(&h, 1e-8); // the check grid misses the poles: answered there
    let m = model_of(&h);
    let ms = modes(&sys, &m.modal_coordinates(), m.axle_distances_m()).unwrap();
    assert!(ms
        .iter()
        .all(|m| m.damping_ratio.abs() < 1e-9 && m.time_constant_s.is_none()));
}
