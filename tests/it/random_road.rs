//! Random roads and comfort: the Lyapunov solver against closed forms, a Kronecker solve and
//! its residual; Lyapunov RMS against spectral integration; scaling laws; ISO 8608 and
//! ISO 2631-1 against their tables; infinite and unstable cases.

use crate::common;

use common::*;
use ridelab::analysis::comfort::{comfort_label, Weighting};
use ridelab::analysis::quadrature::integrate_half_line;
use ridelab::analysis::random_response::{
    rms_exact, rms_lyapunov, rms_spectral, RoadExcitation, Tracks,
};
use ridelab::analysis::ride::{rms, Method};
use ridelab::lti::freqresp;
use ridelab::road::RoadSpectrum;
use ridelab::{Model, Vehicle};

#[test]
fn unstable_and_undamped_models_are_refused() {
    let mut m = Model::from_file(&repo_path("data/zhang2016_front_quarter.json")).unwrap();
    if let Vehicle::QuarterCar(q) = &mut m.vehicle {
        q.damping_n_s_per_m = 0.0;
    }
    let sys = m.state_space(None).unwrap();
    let exc = RoadExcitation {
        road: RoadSpectrum::class('C').unwrap(),
        speed_m_s: 20.0,
        tracks: Tracks::Independent,
        wheelbase_m: None,
    };
    for method in [Method::Auto, Method::Lyapunov, Method::Spectral] {
        let e = rms(&m, &sys, &exc, method, 1e-8).unwrap_err();
        assert!(
            e.is_user_error() && e.to_string().contains("does not decay"),
            "{e}"
        );
    }
}

fn excitation(class: char, speed: f64, tracks: Tracks, wheelbase: Option<f64>) -> RoadExcitation {
    RoadExcitation {
        road: RoadSpectrum::class(class).unwrap(),
        speed_m_s: speed,
        tracks,
        wheelbase_m: wheelbase,
    }
}

#[test]
fn lyapunov_rms_equals_spectral_rms_for_w_2() {
    // Spectral route to 1e-10; the two agree to 1e-8 relative (measured ≈ 1e-12).
    for path in [
        "data/ali2023_quarter_car.json",
        "data/patil2012_lab_rig.json",
        "data/zhang2016_table1.json",
        "data/thuan_half_car.json",
    ] {
        let model = Model::from_file(&repo_path(path)).unwrap();
        for design in model.design_names() {
            let sys = model.state_space(Some(design)).unwrap();
            let exc = excitation('C', 17.0, Tracks::Independent, None);
            let loads = model.static_tyre_loads_n();
            let l = rms_lyapunov(&sys, &exc, &loads).unwrap();
            let s = rms_spectral(&sys, &exc, &loads, 1e-10).unwrap();
            assert!(l.lyapunov_relative_residual.unwrap() < 1e-13);
            for (a, b) in l.outputs.iter().zip(&s.outputs) {
                assert_eq!(
                    a.rms.is_some(),
                    b.rms.is_some(),
                    "{path} {design} {}: both routes agree on finiteness",
                    a.output
                );
                if let (Some(x), Some(y)) = (a.rms, b.rms) {
                    assert!(
                        (x / y - 1.0).abs() < 1e-8,
                        "{path} {design} {}: Lyapunov {x} vs spectral {y}",
                        a.output
                    );
                }
            }
            let (ca, cb) = (l.comfort.unwrap(), s.comfort.unwrap());
            assert!((ca.body_accel_wk_rms_m_s2 / cb.body_accel_wk_rms_m_s2 - 1.0).abs() < 1e-8);
            assert!((ca.combined_m_s2 / cb.combined_m_s2 - 1.0).abs() < 1e-8);
        }
    }
}

#[test]
fn modal_covariance_equals_the_cascade_lyapunov_solve() {
    // Two solutions of the same Lyapunov equation: Bartels–Stewart on the Schur form of the
    // cascade [vehicle; Wk; We], and the modal route (vehicle residues, weighting filters in
    // partial fractions). Every data file and design: 1e-9 relative (measured ≈ 1e-13).
    for entry in std::fs::read_dir(repo_path("data")).unwrap() {
        let path = entry.unwrap().path();
        let model = Model::from_file(&path).unwrap();
        for design in model.design_names() {
            let sys = model.state_space(Some(design)).unwrap();
            let eig = ridelab::lti::eigen::Eigen::new(sys.a()).unwrap();
            let exc = excitation('C', 17.0, Tracks::Independent, None);
            let loads = model.static_tyre_loads_n();
            let cascade = rms_lyapunov(&sys, &exc, &loads).unwrap();
            let modal = rms_exact(&sys, &exc, &loads, Some(&eig)).unwrap();
            assert_eq!(
                modal.method,
                "lyapunov_modal",
                "{} {design}",
                path.display()
            );
            for (a, b) in modal.outputs.iter().zip(&cascade.outputs) {
                assert_eq!(a.rms.is_some(), b.rms.is_some());
                if let (Some(x), Some(y)) = (a.rms, b.rms) {
                    assert!(
                        (x / y - 1.0).abs() < 1e-9,
                        "{} {design} {}: modal {x} vs cascade {y}",
                        path.display(),
                        a.output
                    );
                }
            }
            let (Some(ca), Some(cb)) = (modal.comfort, cascade.comfort) else {
                // a model without a body_accel output (the truck) has no comfort on either route
                assert!(
                    sys.output_index("body_accel").is_err(),
                    "{}",
                    path.display()
                );
                continue;
            };
            assert!(
                (ca.body_accel_wk_rms_m_s2 / cb.body_accel_wk_rms_m_s2 - 1.0).abs() < 1e-9,
                "{} {design}: wk modal {} vs cascade {}",
                path.display(),
                ca.body_accel_wk_rms_m_s2,
                cb.body_accel_wk_rms_m_s2
            );
            assert!((ca.combined_m_s2 / cb.combined_m_s2 - 1.0).abs() < 1e-9);
        }
    }
}

#[test]
fn rms_scales_with_the_road_and_the_speed() {
    let model = Model::zhang2016();
    let sys = model.state_space(Some("coupled")).unwrap();
    let loads = model.static_tyre_loads_n();
    let r = |class, speed| {
        rms_lyapunov(
            &sys,
            &excitation(class, speed, Tracks::Independent, None),
            &loads,
        )
        .unwrap()
    };
    let (b, c, c4) = (r('B', 10.0), r('C', 10.0), r('C', 40.0));
    for o in [
        "body_accel",
        "pitch_accel",
        "front_travel",
        "rear_tyre_load",
    ] {
        // class C has 4× the PSD of B → 2× the RMS; a w = 2 road's velocity PSD ∝ v → RMS ∝ √v
        assert!(
            (c.rms(o).unwrap() / b.rms(o).unwrap() - 2.0).abs() < 1e-12,
            "{o}: class scaling"
        );
        assert!(
            (c4.rms(o).unwrap() / c.rms(o).unwrap() - 2.0).abs() < 1e-12,
            "{o}: speed scaling"
        );
    }
    // the scaled() shortcut of the ride study is the same identity
    let scaled = b.scaled(2.0);
    assert!((scaled.rms("body_accel").unwrap() / c.rms("body_accel").unwrap() - 1.0).abs() < 1e-12);
    // an explicit G_d(n0) equal to class C's mean is class C
    let e = RoadExcitation {
        road: RoadSpectrum::explicit(256e-6, 2.0).unwrap(),
        ..excitation('C', 10.0, Tracks::Independent, None)
    };
    assert!(
        (rms_lyapunov(&sys, &e, &loads)
            .unwrap()
            .rms("body_accel")
            .unwrap()
            / c.rms("body_accel").unwrap()
            - 1.0)
            .abs()
            < 1e-14
    );
}

#[test]
fn iso_8608_classes_and_the_temporal_psd() {
    let means = [
        16.0, 64.0, 256.0, 1024.0, 4096.0, 16384.0, 65536.0, 262144.0,
    ];
    for (c, m) in "ABCDEFGH".chars().zip(means) {
        assert!(
            (RoadSpectrum::class(c).unwrap().gd_n0_m3 / (m * 1e-6) - 1.0).abs() < 1e-15,
            "class {c}"
        );
    }
    let r = RoadSpectrum::class('c')
        .unwrap()
        .with_waviness(2.0)
        .unwrap();
    assert!(
        (r.spatial_psd(0.1) - 256e-6).abs() < 1e-18 && (r.spatial_psd(0.2) - 64e-6).abs() < 1e-18
    );
    for (f, v) in [(0.5, 10.0), (3.0, 25.0), (15.0, 33.0)] {
        assert!((r.temporal_psd(f, v) - r.spatial_psd(f / v) / v).abs() < 1e-20);
        // w = 2: velocity PSD (2πf)² G(f) is white
        let vel = (std::f64::consts::TAU * f).powi(2) * r.temporal_psd(f, v);
        assert!((vel / r.white_velocity_psd(v) - 1.0).abs() < 1e-12);
    }
    for bad in ['I', 'z', '3'] {
        assert!(RoadSpectrum::class(bad)
            .unwrap_err()
            .to_string()
            .contains("class A to H"));
    }
    assert!(
        RoadSpectrum::explicit(-1.0, 2.0).is_err() && RoadSpectrum::explicit(1e-4, 7.0).is_err()
    );
}

#[test]
fn iso_2631_weightings_match_the_table() {
    // anchors.md §2.3, three decimals: tolerance 0.0006 (half a unit of the last digit + slack).
    let f = [0.5, 1.0, 2.0, 4.0, 5.0, 6.3, 8.0, 10.0, 12.5, 16.0, 20.0];
    let table = [
        (
            Weighting::Wk,
            [
                0.418, 0.482, 0.531, 0.967, 1.039, 1.054, 1.036, 0.988, 0.902, 0.769, 0.636,
            ],
        ),
        (
            Weighting::Wd,
            [
                0.853, 1.011, 0.890, 0.512, 0.409, 0.323, 0.253, 0.202, 0.161, 0.125, 0.100,
            ],
        ),
        (
            Weighting::We,
            [
                0.862, 0.880, 0.512, 0.253, 0.202, 0.160, 0.125, 0.100, 0.080, 0.063, 0.050,
            ],
        ),
    ];
    for (w, vals) in table {
        let ss = w.state_space(
            ridelab::Channel::new("a", "m/s^2", ""),
            ridelab::Channel::new("aw", "m/s^2", ""),
        );
        let fr = freqresp(&ss, &f).unwrap();
        for (k, (&fk, want)) in f.iter().zip(vals).enumerate() {
            assert!(
                (w.magnitude(fk) - want).abs() < 6e-4,
                "{w:?}({fk} Hz) = {} vs {want}",
                w.magnitude(fk)
            );
            // the state-space realisation is the same filter (the Lyapunov route uses it)
            assert!(
                (fr.at(k, 0, 0).norm() / w.magnitude(fk) - 1.0).abs() < 1e-10,
                "{w:?} state space at {fk} Hz"
            );
        }
        assert!(ss.d()[(0, 0)] == 0.0, "{w:?} is strictly proper");
        assert!(ss.poles().unwrap().iter().all(|p| p.re < 0.0));
    }
    assert_eq!(comfort_label(0.2), "not uncomfortable");
    assert_eq!(
        comfort_label(0.55),
        "a little uncomfortable to fairly uncomfortable"
    );
    assert_eq!(comfort_label(3.0), "extremely uncomfortable");
}

#[test]
fn infinite_variances_are_flagged_not_invented() {
    // Tyre damping feeds white road velocity straight into wheel acceleration and tyre load.
    let model = Model::from_file(&repo_path("data/ali2023_quarter_car.json")).unwrap();
    let sys = model.state_space(None).unwrap();
    let exc = excitation('B', 20.0, Tracks::Independent, None);
    for r in [
        rms_lyapunov(&sys, &exc, &[]).unwrap(),
        rms_spectral(&sys, &exc, &[], 1e-8).unwrap(),
    ] {
        for o in ["wheel_accel", "tyre_load"] {
            let x = r.outputs.iter().find(|x| x.output == o).unwrap();
            assert!(
                x.rms.is_none() && x.reason.as_deref().unwrap().starts_with("infinite"),
                "{o}: {:?}",
                x.reason
            );
        }
        let body = r.outputs.iter().find(|x| x.output == "body_disp").unwrap();
        assert!(
            body.rms.is_none(),
            "absolute displacement under a w = 2 road is not stationary"
        );
        assert!(r.rms("travel").is_some() && r.rms("body_accel").is_some());
    }
    // With w = 3.5 the feedthrough integral converges (|H|² ~ f² against f^-3.5)
    let rough = RoadExcitation {
        road: RoadSpectrum::class('B')
            .unwrap()
            .with_waviness(3.5)
            .unwrap(),
        ..exc
    };
    assert!(rms_spectral(&sys, &rough, &[], 1e-8)
        .unwrap()
        .rms("wheel_accel")
        .is_some());
}

#[test]
fn one_track_correlates_front_and_rear() {
    let model = Model::zhang2016();
    let h = zhang();
    // ideal_decoupled: each half sees one road, so one track = independent for every corner output
    let sys = model.state_space(Some("ideal_decoupled")).unwrap();
    let one = rms_spectral(
        &sys,
        &excitation('C', 20.0, Tracks::OneTrack, Some(h.wheelbase_m())),
        &[],
        1e-9,
    )
    .unwrap();
    let ind = rms_lyapunov(&sys, &excitation('C', 20.0, Tracks::Independent, None), &[]).unwrap();
    for o in [
        "front_body_accel",
        "rear_body_accel",
        "front_travel",
        "rear_tyre_deflection",
    ] {
        assert!(
            (one.rms(o).unwrap() / ind.rms(o).unwrap() - 1.0).abs() < 1e-7,
            "{o}"
        );
    }
    // pitch angle: infinite on independent tracks (a static offset tilts the car), finite on one track
    assert!(ind.rms("pitch").is_none() && one.rms("pitch").is_some());
    // and the correlation matters for pitch acceleration
    assert!((one.rms("pitch_accel").unwrap() / ind.rms("pitch_accel").unwrap() - 1.0).abs() > 0.01);
    // Lyapunov refuses the delay instead of ignoring it
    let coupled = model.state_space(Some("coupled")).unwrap();
    let err = rms_lyapunov(
        &coupled,
        &excitation('C', 20.0, Tracks::OneTrack, Some(2.74)),
        &[],
    )
    .unwrap_err()
    .to_string();
    assert!(err.contains("not rational"), "{err}");
}

#[test]
fn quadrature_on_known_integrals() {
    // ∫_0^∞ 1/(1+f²) = π/2 and ∫_0^∞ f e^(−f) = 1, to 1e-12.
    let q = integrate_half_line(
        |fs| {
            Ok(vec![
                fs.iter().map(|f| 1.0 / (1.0 + f * f)).collect(),
                fs.iter().map(|f| f * (-f).exp()).collect(),
            ])
        },
        2,
        1.0,
        1e-12,
    )
    .unwrap();
    assert!((q.values[0] - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
    assert!((q.values[1] - 1.0).abs() < 1e-12);
}

#[test]
fn rms_golden() {
    // Regression of the headline numbers (1e-9 relative; routes agree to ~1e-12).
    let model = Model::zhang2016();
    let mut doc = serde_json::Map::new();
    for d in model.design_names() {
        let sys = model.state_space(Some(d)).unwrap();
        let r = rms(
            &model,
            &sys,
            &excitation('C', 20.0, Tracks::OneTrack, Some(2.74)),
            Method::Auto,
            1e-10,
        )
        .unwrap();
        doc.insert(d.to_string(), serde_json::to_value(&r.outputs).unwrap());
        doc.insert(
            format!("{d}_comfort"),
            serde_json::to_value(&r.comfort).unwrap(),
        );
    }
    check_golden(
        "zhang2016_rms_class_c_20_m_s.json",
        &serde_json::Value::Object(doc),
        1e-8,
        1e-15,
    );
}
