//! `decouple` on random half cars: the DI = 1 inertia and centre of gravity against their
//! closed forms and against the frequency response (the rear must not move), and the dual
//! damper's best gain against a scan computed by the spectral route.

use crate::common;

use common::*;
use ridelab::analysis::random_response::{rms_spectral, RoadExcitation, Tracks};
use ridelab::decouple::decouple;
use ridelab::road::{RoadClass, RoadSpectrum};
use ridelab::{Model, Vehicle};

fn half_cars() -> Vec<Model> {
    let mut rng = 0xdec0_u64;
    let mut next = || {
        rng = rng
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (rng >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut out = vec![Model::zhang2016()];
    for _ in 0..4 {
        let mut m = Model::zhang2016();
        if let Vehicle::HalfCar(h) = &mut m.vehicle {
            h.body_mass_kg = 200.0 * 10f64.powf(next());
            let l = 1.5 + 2.5 * next();
            h.cg_to_front_axle_m = l * (0.3 + 0.4 * next());
            h.cg_to_rear_axle_m = l - h.cg_to_front_axle_m;
            let ab = h.cg_to_front_axle_m * h.cg_to_rear_axle_m;
            h.pitch_inertia_kg_m2 = h.body_mass_kg * ab * (0.5 + next());
            for c in [&mut h.front, &mut h.rear] {
                c.spring_stiffness_n_per_m = h.body_mass_kg * 40.0 * (0.5 + next());
                c.damping_n_s_per_m = h.body_mass_kg * 3.0 * (0.5 + next());
                c.unsprung_mass_kg = h.body_mass_kg * (0.05 + 0.1 * next());
                c.tyre_stiffness_n_per_m = c.spring_stiffness_n_per_m * (5.0 + 10.0 * next());
            }
        }
        out.push(m);
    }
    out
}

fn with_inertia(model: &Model, j: f64) -> Model {
    let mut m = model.clone();
    if let Vehicle::HalfCar(h) = &mut m.vehicle {
        h.pitch_inertia_kg_m2 = j;
    }
    m
}

/// |H| of the rear body from the front road, against the front body's, at probe frequencies.
fn rear_over_front(model: &Model) -> f64 {
    let sys = model.state_space(Some("coupled")).unwrap();
    let f = [0.3, 1.0, 1.5, 4.0, 9.0, 14.0];
    let h = ridelab::lti::freqresp(&sys, &f).unwrap();
    let j = sys.input_index("road_front").unwrap();
    let (r, fr) = (
        sys.output_index("rear_body_accel").unwrap(),
        sys.output_index("front_body_accel").unwrap(),
    );
    let rear = (0..f.len())
        .map(|k| h.at(k, r, j).norm())
        .fold(0.0, f64::max);
    let front = (0..f.len())
        .map(|k| h.at(k, fr, j).norm())
        .fold(0.0, f64::max);
    rear / front
}

#[test]
fn the_di_1_inertia_and_centre_of_gravity_stop_the_front_road_at_the_front() {
    for model in half_cars() {
        let Vehicle::HalfCar(h) = &model.vehicle else {
            unreachable!()
        };
        let d = decouple(&model).unwrap();
        let (m, a, b, j) = (
            h.body_mass_kg,
            h.cg_to_front_axle_m,
            h.cg_to_rear_axle_m,
            h.pitch_inertia_kg_m2,
        );
        assert!((d.inertia.for_di_1 / (m * a * b) - 1.0).abs() < 1e-14);
        assert!((d.dynamic_index - j / (m * a * b)).abs() < 1e-14);
        let changed = with_inertia(&model, d.inertia.for_di_1);
        assert!(
            rear_over_front(&changed) < 1e-10,
            "{}",
            rear_over_front(&changed)
        );
        assert!(rear_over_front(&model) > 1e-3, "today's car leaks");
        assert!(
            d.inertia.leakage.rear_body_accel_rms_m_s2
                <= 1e-9 * d.leakage_now.rear_body_accel_rms_m_s2
        );
        if let Some(c) = &d.centre_of_gravity {
            let a1 = c.for_di_1;
            let b1 = a + b - a1;
            // a b = J/M with the wheelbase kept
            assert!((a1 * b1 * m / j - 1.0).abs() < 1e-12, "{a1} {b1}");
            let mut moved = model.clone();
            if let Vehicle::HalfCar(h) = &mut moved.vehicle {
                h.cg_to_front_axle_m = a1;
                h.cg_to_rear_axle_m = b1;
            }
            assert!(rear_over_front(&moved) < 1e-10);
            assert!(
                c.leakage.rear_body_accel_rms_m_s2 <= 1e-9 * d.leakage_now.rear_body_accel_rms_m_s2
            );
        } else {
            assert!(j / m > (a + b) * (a + b) / 4.0);
        }
    }
}

/// The leakage by the spectral route (adaptive quadrature of the PSD), apart from the exact
/// route `decouple` takes.
fn spectral_leakage(model: &Model, gain: f64) -> f64 {
    let mut m = model.clone();
    if let Vehicle::HalfCar(h) = &mut m.vehicle {
        h.dual_damper_gain_kg_m = Some(gain);
    }
    let sys = m
        .state_space(Some("dual_damper"))
        .unwrap()
        .select(&["road_front"], &["rear_body_accel"])
        .unwrap();
    let exc = RoadExcitation {
        road: RoadSpectrum::iso8608(RoadClass::C),
        speed_m_s: 20.0,
        tracks: Tracks::Independent,
        wheelbase_m: None,
    };
    rms_spectral(&sys, &exc, &[], 1e-9)
        .unwrap()
        .rms("rear_body_accel")
        .unwrap()
}

#[test]
fn the_dual_dampers_best_gain_beats_a_scan_by_another_route() {
    for model in half_cars().into_iter().take(3) {
        let d = decouple(&model).unwrap();
        let dd = &d.dual_damper;
        let at_best = spectral_leakage(&model, dd.best_gain_kg_m);
        assert!(
            (at_best / dd.leakage_at_best.rear_body_accel_rms_m_s2 - 1.0).abs() < 1e-6,
            "{at_best} vs {}",
            dd.leakage_at_best.rear_body_accel_rms_m_s2
        );
        assert!(
            dd.leakage_at_best.rear_body_accel_rms_m_s2 <= dd.leakage_now.rear_body_accel_rms_m_s2
        );
        let kc = d.coupling_coefficient_kg_m.abs();
        let span = (10.0 * kc).max(1000.0);
        for k in 0..=20 {
            let g = -span + 2.0 * span * k as f64 / 20.0;
            let mut m = model.clone();
            if let Vehicle::HalfCar(h) = &mut m.vehicle {
                h.dual_damper_gain_kg_m = Some(g);
            }
            // a gain whose closed loop does not decay is no candidate
            if m.state_space(Some("dual_damper"))
                .and_then(|s| s.poles())
                .map(|p| p.iter().any(|l| l.re >= 0.0))
                .unwrap_or(true)
            {
                continue;
            }
            let l = spectral_leakage(&model, g);
            assert!(
                at_best <= l * (1.0 + 1e-6),
                "gain {g}: {l} beats the best {at_best}"
            );
        }
    }
}

#[test]
fn decouple_answers_a_half_car_only() {
    let out = run_cli(&["decouple", "--model", "data/full_car_seat.json"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("--model") && err.contains("half car"), "{err}");
    let json = ok_stdout(&["decouple", "--format", "json"]);
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert!((v["inertia"]["for_di_1"].as_f64().unwrap() - 575.0 * 1.38 * 1.36).abs() < 1e-9);
}
