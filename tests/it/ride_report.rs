//! The ride report of any model: its figures for every vehicle (what a model lacks skipped, not
//! drawn empty), its budgets against a second route, and its warnings where a linear result
//! stops holding.

use crate::common;

use common::*;
use ridelab::analysis::random_response::{RoadExcitation, RoadModel};
use ridelab::analysis::ride::{rms, Method};
use ridelab::report::ride_report::{
    lift_off_fraction, render_ride_report, RideReportOptions, RIDE_TOL,
};
use ridelab::road::{RoadClass, RoadSpectrum};
use ridelab::Model;

fn report(path: &str) -> (Vec<(String, Vec<u8>)>, serde_json::Value) {
    let model = Model::from_file(&repo_path(path)).unwrap();
    let files = render_ride_report(&model, &RideReportOptions::default()).unwrap();
    let data = files
        .iter()
        .find(|(n, _)| n == "data.json")
        .map(|(_, b)| serde_json::from_slice(b).unwrap())
        .unwrap();
    (files, data)
}

fn svgs(files: &[(String, Vec<u8>)]) -> Vec<&str> {
    files
        .iter()
        .filter(|(n, _)| n.ends_with(".svg"))
        .map(|(n, _)| n.as_str())
        .collect()
}

#[test]
fn full_car_and_truck_draw_every_kind_of_figure_and_stay_light() {
    for (path, inputs) in [
        ("data/full_car_seat.json", 4),
        ("data/truck_3axle_cab.json", 6),
    ] {
        let (files, _) = report(path);
        let names = svgs(&files);
        assert!(names.len() >= 6, "{path}: {names:?}");
        let tr = names
            .iter()
            .filter(|n| n.starts_with("transmissibility_road_"))
            .count();
        assert_eq!(
            tr, inputs,
            "{path}: one transmissibility figure per road input"
        );
        for want in [
            "psd_comfort.svg",
            "comfort_against_speed.svg",
            "coherence.svg",
            "mode_map.svg",
        ] {
            assert!(names.contains(&want), "{path}: no {want} in {names:?}");
        }
        let page = files
            .iter()
            .find(|(n, _)| n == "index.html")
            .map(|(_, b)| String::from_utf8_lossy(b).into_owned())
            .unwrap();
        for n in &names {
            assert!(
                page.contains(&format!("<figure id=\"{n}\">")),
                "{path}: {n} is not on the page"
            );
        }
        for (n, b) in &files {
            let limit = if n == "index.html" {
                1_000_000
            } else {
                200_000
            };
            if n.ends_with(".svg") || n == "index.html" {
                assert!(b.len() <= limit, "{path}: {n} is {} bytes", b.len());
            }
        }
        // the rotations panel and the roll figure exist because these vehicles roll and pitch
        let tr0 = files
            .iter()
            .find(|(n, _)| n.starts_with("transmissibility_road_"))
            .map(|(_, b)| String::from_utf8_lossy(b).into_owned())
            .unwrap();
        assert!(tr0.lines().any(|l| l.trim() == "rotations"), "{path}");
    }
}

#[test]
fn what_a_model_lacks_is_skipped_not_drawn_empty() {
    let (files, data) = report("data/zhang2016_front_quarter.json");
    let names = svgs(&files);
    assert!(!names.contains(&"coherence.svg"), "one track: {names:?}");
    assert!(data.get("coherence").is_none());
    assert!(
        data.get("coupling").is_none(),
        "a quarter car has no coupling"
    );
    let tr = files
        .iter()
        .find(|(n, _)| n == "transmissibility_road.svg")
        .map(|(_, b)| String::from_utf8_lossy(b).into_owned())
        .unwrap();
    assert!(
        !tr.lines().any(|l| l.trim() == "rotations"),
        "a quarter car has no rotation"
    );
    // a half car: its coupling metrics, the same K_c as the coupling command's
    let (_, data) = report("data/thuan_half_car.json");
    let kc = data["coupling"]["coupling_coefficient_kg_m"]
        .as_f64()
        .unwrap();
    let m = Model::from_file(&repo_path("data/thuan_half_car.json")).unwrap();
    let ridelab::Vehicle::HalfCar(h) = &m.vehicle else {
        panic!("a half car")
    };
    // K_c = (a b M − J)/(a + b), by hand from the file's numbers
    let by_hand = (h.cg_to_front_axle_m * h.cg_to_rear_axle_m * h.body_mass_kg
        - h.pitch_inertia_kg_m2)
        / (h.cg_to_front_axle_m + h.cg_to_rear_axle_m);
    assert!(
        (kc - by_hand).abs() < 1e-9 * by_hand.abs(),
        "{kc} vs {by_hand}"
    );
}

/// The budgets' k_t·RMS(δ)/static against the exact (Lyapunov) route of the same RMS, and the
/// lift-off fraction against the Gaussian tail; the warnings fire exactly where the ratio
/// passes 1/3.
#[test]
fn budgets_agree_with_the_exact_route_and_warn_where_the_wheel_leaves_the_road() {
    let path = "data/zhang2016_front_quarter.json";
    let (_, data) = report(path);
    let model = Model::from_file(&repo_path(path)).unwrap();
    let ridelab::Vehicle::QuarterCar(q) = &model.vehicle else {
        panic!("a quarter car")
    };
    let sys = model.state_space(None).unwrap();
    let exc = RoadExcitation::for_model(
        &model,
        RoadSpectrum::iso8608(RoadClass::C),
        20.0,
        RoadModel::default(),
    )
    .unwrap();
    let exact = rms(&model, &sys, &exc, Method::Lyapunov, 1e-10).unwrap();
    let delta = exact.rms("tyre_deflection").unwrap();
    let stat = (q.sprung_mass_kg + q.unsprung_mass_kg) * 9.80665;
    let tyre = &data["budgets"]["tyres"][0];
    assert_eq!(tyre["output"], "tyre_load");
    let per = tyre["per_class"].as_array().unwrap();
    for (k, c) in per.iter().enumerate() {
        // class k's amplitude is 2^(k−2) times class C's
        let want = q.tyre_stiffness_n_per_m * delta * 2f64.powi(k as i32 - 2) / stat;
        let got = c["elastic_load_rms_fraction_of_static"].as_f64().unwrap();
        assert!(
            (got - want).abs() <= 10.0 * RIDE_TOL * want,
            "class {}: {got} vs {want}",
            c["class"]
        );
        let lift = c["lift_off_fraction"].as_f64().unwrap();
        assert!((lift - lift_off_fraction(got)).abs() <= 1e-15);
    }
    let warnings: Vec<&str> = data["budgets"]["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .map(|w| w.as_str().unwrap())
        .collect();
    let first_over = per
        .iter()
        .find(|c| c["elastic_load_rms_fraction_of_static"].as_f64().unwrap() > 1.0 / 3.0)
        .map(|c| c["class"].as_str().unwrap().to_string());
    match first_over {
        Some(c) => {
            assert_eq!(warnings.len(), 1, "{warnings:?}");
            assert!(
                warnings[0].starts_with(&format!("from class {c} at 20 m/s")),
                "{warnings:?}"
            );
        }
        None => assert!(warnings.is_empty(), "{warnings:?}"),
    }
    // the Gaussian tail itself: P(z < −3) and P(z < −1)
    assert!((lift_off_fraction(1.0 / 3.0) - 0.001_349_898).abs() < 1e-9);
    assert!((lift_off_fraction(1.0) - 0.158_655_254).abs() < 1e-9);
}

#[test]
fn nonsense_options_are_refused_naming_the_field() {
    let model = Model::zhang2016();
    for (opts, field) in [
        (
            RideReportOptions {
                fmax_hz: 0.0,
                ..RideReportOptions::default()
            },
            "fmax_hz",
        ),
        (
            RideReportOptions {
                travel_limit_m: f64::NAN,
                ..RideReportOptions::default()
            },
            "travel_limit_m",
        ),
        (
            RideReportOptions {
                points: 3,
                ..RideReportOptions::default()
            },
            "points",
        ),
    ] {
        let e = render_ride_report(&model, &opts).unwrap_err().to_string();
        assert!(e.contains(field), "{field}: {e}");
    }
}
