//! No silent wrong number: adversarial but legal models (DI = 1 with identical corners,
//! symmetric and asymmetric; with and without tyre damping; stiff springs over 8 decades;
//! tiny masses and huge dampers; waviness 1.5–3.5; a frequency next to an undamped pole), each
//! answered on *every* path within a stated tolerance of an independent route, or refused.
//!
//! Independent routes: the direct second-order solve (`common::coupled_direct`, the equations of
//! motion written out term by term, one 4×4 complex LU), the spectral integral against the
//! Lyapunov solve, and a brute-force log-grid quadrature of the output PSD.

use crate::common;
use ridelab::{Input, Output};

use common::*;
use num_complex::Complex64 as C;
use ridelab::analysis::random_response::{
    output_psd, rms_exact, rms_lyapunov, rms_spectral, RoadExcitation, Tracks,
};
use ridelab::lti::eigen::Eigen;
use ridelab::lti::fast_freqresp::{freqresp_with, ResponsePath};
use ridelab::lti::modal::ModalForm;
use ridelab::road::RoadSpectrum;
use ridelab::{Error, HalfCar, HalfCarDesign, Model, StateSpace, Vehicle};

use common::half_car_model as model_of;

/// Dynamic index 1 with identical corners: every mode is double.
fn di1(a: f64, b: f64) -> HalfCar {
    let mut h = zhang();
    h.cg_to_front_axle_m = a;
    h.cg_to_rear_axle_m = b;
    h.pitch_inertia_kg_m2 = h.body_mass_kg * a * b;
    h
}

/// The family the tests run every path on, with the tolerance each is held to and why.
fn family() -> Vec<(&'static str, HalfCar, f64)> {
    // Well-scaled models: every path's rounding is ≈ κ·ε ≤ 1e-12; 1e-9 leaves margin.
    let mut v = vec![
        ("di1 symmetric", di1(1.37, 1.37), 1e-9),
        ("di1 asymmetric", di1(1.1, 1.64), 1e-9),
        (
            "di1 with tyre damping",
            with_tyre_damping(di1(1.37, 1.37), 150.0, 150.0),
            1e-9,
        ),
        ("table 1", zhang(), 1e-9),
    ];
    // Stiff springs: the direct solve itself carries ε·k_max/k_min (1e-16·1e12/1e4 ≈ 1e-8 at
    // the top), so the tolerance is 1e-6 for 1e10 and 1e12.
    for (k, tol) in [(1e8, 1e-8), (1e10, 1e-6), (1e12, 1e-6)] {
        let mut h = zhang();
        h.front.spring_stiffness_n_per_m = k;
        v.push(("stiff front spring", h, tol));
    }
    v
}

/// Every path of every design against the direct solve, per output, relative to that output's
/// largest value over both inputs and the grid.
#[test]
fn every_path_matches_the_direct_solve_on_adversarial_models() {
    let f: Vec<f64> = vec![
        0.05, 0.5, 1.0, 1.1506, 1.17, 1.4, 2.0, 5.0, 9.1789, 9.3, 12.0, 20.0, 80.0,
    ];
    for (name, h, tol) in family() {
        for d in HalfCarDesign::ALL {
            let sys = model_of(&h).state_space(Some(d.name())).unwrap();
            // every output the model has: the direct route panics on one it does not know
            let outputs: Vec<String> = sys.outputs().iter().map(|c| c.name.to_string()).collect();
            let want: Vec<Vec<[C; 2]>> = f
                .iter()
                .map(|&fk| {
                    let one = C::new(1.0, 0.0);
                    let zero = C::new(0.0, 0.0);
                    let run = |xf: C, xr: C| match d {
                        HalfCarDesign::Coupled => coupled_direct(&h, None, fk, xf, xr),
                        HalfCarDesign::DualDamper => {
                            coupled_direct(&h, Some(h.dual_damper_gain()), fk, xf, xr)
                        }
                        HalfCarDesign::IdealDecoupled => decoupled_direct(&h, fk, xf, xr),
                    };
                    let (pf, pr) = (run(one, zero), run(zero, one));
                    outputs
                        .iter()
                        .map(|o| {
                            [
                                half_car_output(&pf, &h, o, fk),
                                half_car_output(&pr, &h, o, fk),
                            ]
                        })
                        .collect()
                })
                .collect();
            let modal_ok = ModalForm::new(&sys).is_ok();
            for path in [
                ResponsePath::Auto,
                ResponsePath::Modal,
                ResponsePath::Hessenberg,
                ResponsePath::Lu,
            ] {
                let fr = match freqresp_with(&sys, &f, path) {
                    Ok(fr) => fr,
                    // the modal path may refuse; it must never answer wrongly
                    Err(e) if path == ResponsePath::Modal && !modal_ok => {
                        assert!(e.to_string().contains("not accurate"), "{e}");
                        continue;
                    }
                    Err(e) => panic!("{name} {d} {path:?}: {e}"),
                };
                for (oi, o) in outputs.iter().enumerate() {
                    let i = sys.output_index(o).unwrap();
                    let scale = want
                        .iter()
                        .flat_map(|row| row[oi].iter().map(|z| z.norm()))
                        .fold(0.0, f64::max);
                    for (k, fk) in f.iter().enumerate() {
                        for (j, inp) in ["road_front", "road_rear"].iter().enumerate() {
                            let jj = sys.input_index(inp).unwrap();
                            let got = fr.at(k, i, jj);
                            let e = (got - want[k][oi][j]).norm();
                            assert!(
                                e <= tol * scale,
                                "{name} {d} {path:?} {o}/{inp} at {fk} Hz: {got} vs {} (error {e:.2e} > {tol:e} × {scale:.3e})",
                                want[k][oi][j]
                            );
                        }
                    }
                }
            }
        }
    }
}

/// The DI = 1 car takes the modal path (its vectors repaired, not rejected) and the rear body
/// does not move for a front input: exact 0, not 1.3e-2 as before the repair.
#[test]
fn the_naturally_decoupled_car_is_decoupled_on_the_modal_path() {
    let h = di1(1.37, 1.37);
    let sys = model_of(&h).state_space(Some("coupled")).unwrap();
    let eig = Eigen::new(sys.a()).unwrap();
    assert!(eig.residual < 1e-14, "repaired residual {:e}", eig.residual);
    assert!(eig.is_well_conditioned());
    let f: Vec<f64> = (0..40).map(|k| 0.5 + 0.5 * k as f64).collect();
    let fr = freqresp_with(&sys, &f, ResponsePath::Modal).unwrap();
    let rear = fr
        .channel(Output("rear_body_disp"), Input("road_front"))
        .unwrap();
    let front = fr
        .channel(Output("front_body_disp"), Input("road_front"))
        .unwrap();
    let peak = front.iter().map(|z| z.norm()).fold(0.0, f64::max);
    let leak = rear.iter().map(|z| z.norm()).fold(0.0, f64::max);
    assert!(leak <= 1e-10 * peak, "rear leakage {leak:e} of {peak:e}");
    // modes: two double pairs, each a front and a rear corner mode of the wheels
    let ms = ridelab::analysis::modes::modes(
        &sys,
        &model_of(&h).modal_coordinates(),
        model_of(&h).axle_distances_m(),
    )
    .unwrap();
    assert!(ms.iter().all(|m| m.eigen_residual < 1e-12));
    let kinds: Vec<&str> = ms.iter().map(|m| m.kind.as_str()).collect();
    assert!(kinds.contains(&"front_wheel_hop") && kinds.contains(&"rear_wheel_hop"));
}

fn excitation(tracks: Tracks) -> RoadExcitation {
    RoadExcitation {
        road: RoadSpectrum::class('C').unwrap(),
        speed_m_s: 20.0,
        tracks,
        wheelbase_m: None,
    }
}

/// Lyapunov (cascade and modal, as `rms` and `sweep` use them) against the spectral integral,
/// on stiff springs up to 1e12 N/m: before the scaled coordinates, body_accel was 40× off at
/// 1e12 with a clean residual. Every output that one route calls finite the other must too.
#[test]
fn lyapunov_rms_is_right_on_stiff_springs() {
    for k in [1e9, 1e10, 1e12] {
        let mut h = zhang();
        h.front.spring_stiffness_n_per_m = k;
        let m = model_of(&h);
        let sys = m.state_space(Some("coupled")).unwrap();
        let exc = excitation(Tracks::Independent);
        let eig = Eigen::new(sys.a()).unwrap();
        let cascade = rms_lyapunov(&sys, &exc, &[]).unwrap();
        let modal = rms_exact(&sys, &exc, &[], Some(&eig)).unwrap();
        let spectral = rms_spectral(&sys, &exc, &[], 1e-10).unwrap();
        for ((c, md), s) in cascade
            .outputs
            .iter()
            .zip(&modal.outputs)
            .zip(&spectral.outputs)
        {
            assert_eq!(
                c.rms.is_some(),
                s.rms.is_some(),
                "{k:e} {}: {:?} / {:?}",
                c.output,
                c.reason,
                s.reason
            );
            assert_eq!(md.rms.is_some(), s.rms.is_some(), "{k:e} {}", c.output);
            if let (Some(x), Some(y), Some(z)) = (c.rms, md.rms, s.rms) {
                // spectral to 1e-10, Lyapunov estimated ≤ 1e-6; measured ≤ 1e-8 at 1e12
                for (route, v) in [("cascade", x), ("modal", y)] {
                    assert!(
                        (v / z - 1.0).abs() < 1e-6,
                        "{k:e} {} {route}: {v} vs spectral {z}",
                        c.output
                    );
                }
            }
        }
        // the outputs that are stationary: accelerations, travel, tyre deflection and load
        for o in [
            "body_accel",
            "front_travel",
            "rear_travel",
            "front_tyre_load",
            "front_wheel_accel",
        ] {
            assert!(cascade.rms(o).is_some(), "{k:e}: {o} is finite");
        }
    }
}

/// Tiny masses next to dampers: every solver gave wrong body modes, zero eigenvalues or false
/// pole refusals. Now the model is refused, as a user error naming the reason and the remedy.
#[test]
fn unresolvable_models_are_refused_with_the_reason() {
    let mut tiny_wheel = zhang();
    tiny_wheel.front.unsprung_mass_kg = 1e-12;
    let mut tiny_body = zhang();
    tiny_body.body_mass_kg = 1e-12;
    let mut tiny_j = zhang();
    tiny_j.pitch_inertia_kg_m2 = 1e-12;
    tiny_j.front.damping_n_s_per_m = 1e9;
    // below 1e-6 kg (kg m^2) the element rule refuses first; at 1e-6 the solvability screen
    let mut light_wheel = zhang();
    light_wheel.front.unsprung_mass_kg = 1e-6;
    for h in [tiny_wheel, tiny_body, tiny_j, light_wheel] {
        for d in ["coupled", "dual_damper", "ideal_decoupled"] {
            match model_of(&h).state_space(Some(d)) {
                Err(e @ Error::InvalidField { .. }) => {
                    assert!(e.is_user_error());
                    assert!(e.to_string().contains("must be >= 1e-6"), "{e}");
                    assert!(
                        h.front.unsprung_mass_kg < 1e-6
                            || h.body_mass_kg < 1e-6
                            || h.pitch_inertia_kg_m2 < 1e-6,
                        "{e}"
                    );
                }
                Err(e @ Error::BadlyScaled(_)) => {
                    assert!(e.is_user_error());
                    let msg = e.to_string();
                    assert!(
                        msg.contains("double precision")
                            && msg.contains("make the smallest mass larger"),
                        "{msg}"
                    );
                }
                // the decoupled design drops the body's pitch inertia: it may be fine
                Ok(_) if d == "ideal_decoupled" && h.pitch_inertia_kg_m2 < 1.0 => {}
                other => panic!("{d}: expected a refusal, got {:?}", other.map(|_| ())),
            }
        }
    }
    // a light wheel that double precision can resolve is still answered (and checked above)
    let mut light = zhang();
    light.front.unsprung_mass_kg = 0.05;
    assert!(model_of(&light).state_space(Some("coupled")).is_ok());
}

/// ∫ PSD by brute force: Simpson on a log grid from 1e-7 to 1e8 of the pole range.
fn brute_force_rms(sys: &StateSpace, exc: &RoadExcitation, output: usize) -> f64 {
    let poles = sys.poles().unwrap();
    let lo = poles.iter().map(|p| p.norm()).fold(f64::INFINITY, f64::min) / std::f64::consts::TAU;
    let hi = poles.iter().map(|p| p.norm()).fold(0.0, f64::max) / std::f64::consts::TAU;
    let (a, b) = ((1e-7 * lo).ln(), (1e8 * hi).ln());
    let n = 60_000; // even
    let h = (b - a) / n as f64;
    let x: Vec<f64> = (0..=n).map(|k| (a + h * k as f64).exp()).collect();
    let psd = output_psd(sys, exc, &x).unwrap();
    let mut sum = 0.0;
    for k in 0..=n {
        let wgt = if k == 0 || k == n {
            1.0
        } else if k % 2 == 1 {
            4.0
        } else {
            2.0
        };
        sum += wgt * psd[output][k] * x[k]; // df = f d(ln f)
    }
    (sum * h / 3.0).sqrt()
}

/// Waviness 1.5–3.5: the spectral route is finite where the integral is (inf before for
/// w ≥ 2.5 at tight tolerance), infinite with a reason where it diverges, and agrees with a
/// brute-force quadrature (1e-4: the brute force drops the pieces below 1e-7 f_lo and above
/// 1e8 f_hi, at most (1e-7)^0.5 ≈ 3e-4 of the total for the slowest-converging w = 2.9 and
/// (1e-8)^0.25 for the tyre load at w = 1.5, hence 2e-3 there).
#[test]
fn spectral_rms_over_waviness() {
    let sys = zhang().state_space(HalfCarDesign::Coupled).unwrap();
    for w in [1.5, 2.0, 2.5, 2.75, 2.9, 3.5] {
        let mut exc = excitation(Tracks::OneTrack);
        exc.road = exc.road.with_waviness(w).unwrap();
        exc.wheelbase_m = Some(2.74);
        for tol in [1e-4, 1e-8, 1e-10] {
            let r = rms_spectral(&sys, &exc, &[], tol).unwrap();
            for o in &r.outputs {
                match (o.rms, &o.reason) {
                    (Some(v), None) => assert!(v.is_finite() && v > 0.0, "w {w} {}: {v}", o.output),
                    (None, Some(reason)) => assert!(reason.starts_with("infinite"), "{reason}"),
                    other => panic!("w {w} {}: {other:?}", o.output),
                }
            }
            if tol == 1e-8 {
                let body_vel = r.rms("body_vel");
                assert_eq!(
                    body_vel.is_some(),
                    w < 3.0,
                    "w {w}: body velocity is finite iff w < 3"
                );
                for name in ["body_accel", "front_travel", "front_tyre_load"] {
                    let i = sys.output_index(name).unwrap();
                    let brute = brute_force_rms(&sys, &exc, i);
                    let got = r.rms(name).unwrap();
                    let allow = if (2.0..2.9).contains(&w) { 1e-4 } else { 2e-3 };
                    assert!(
                        (got / brute - 1.0).abs() < allow,
                        "w {w} {name}: {got} vs {brute}"
                    );
                }
            }
        }
    }
}

/// One pole rule for every path: within 1e-12 (1 + ‖A‖max) rad/s of an eigenvalue is refused,
/// just outside it is answered, and the paths agree there.
#[test]
fn every_path_applies_the_same_pole_rule() {
    let mut h = zhang();
    for c in [&mut h.front, &mut h.rear] {
        c.damping_n_s_per_m = 0.0;
    }
    let sys = h.state_space(HalfCarDesign::Coupled).unwrap();
    let pole = sys
        .poles()
        .unwrap()
        .into_iter()
        .filter(|p| p.im > 0.0)
        .fold(f64::INFINITY, |m, p| m.min(p.im));
    let tol = ridelab::lti::freqresp::pole_tolerance(&sys);
    let on = (pole + 0.1 * tol) / std::f64::consts::TAU;
    let off = (pole + 1e3 * tol) / std::f64::consts::TAU;
    for path in [
        ResponsePath::Lu,
        ResponsePath::Hessenberg,
        ResponsePath::Modal,
        ResponsePath::Auto,
    ] {
        match freqresp_with(&sys, &[1.0, on], path) {
            Err(Error::PoleOnGrid { freq_hz, .. }) => assert_eq!(freq_hz, on),
            other => panic!(
                "{path:?}: expected a pole refusal, got {:?}",
                other.map(|_| ())
            ),
        }
    }
    let reference = freqresp_with(&sys, &[off], ResponsePath::Lu).unwrap();
    let i = sys.output_index("body_accel").unwrap();
    let want = reference.at(0, i, 0);
    for path in [
        ResponsePath::Hessenberg,
        ResponsePath::Modal,
        ResponsePath::Auto,
    ] {
        let got = freqresp_with(&sys, &[off], path).unwrap().at(0, i, 0);
        // 1e3·tol from a pole |H| is ≈ 1e9 times its usual size; both are accurate to ≈ 1e-4
        assert!(
            (got - want).norm() <= 1e-3 * want.norm(),
            "{path:?}: {got} vs {want}"
        );
    }
}

/// The static tyre loads against force and moment balance of the whole car (not against the
/// code's own equivalent masses): F_f + F_r = (M + m_uf + m_ur) g, and about the body's centre
/// of mass (F_f − m_uf g)·a = (F_r − m_ur g)·b.
#[test]
fn static_tyre_loads_balance_forces_and_moments() {
    let mut h = zhang();
    h.cg_to_front_axle_m = 1.1;
    h.cg_to_rear_axle_m = 1.7;
    h.front.unsprung_mass_kg = 45.0;
    h.rear.unsprung_mass_kg = 70.0;
    let loads = model_of(&h).static_tyre_loads_n();
    let get = |n: &str| loads.iter().find(|(o, _)| *o == n).unwrap().1;
    let (ff, fr) = (get("front_tyre_load"), get("rear_tyre_load"));
    let g = 9.80665;
    let total = (h.body_mass_kg + h.front.unsprung_mass_kg + h.rear.unsprung_mass_kg) * g;
    assert!(
        (ff + fr - total).abs() < 1e-9 * total,
        "{ff} + {fr} vs {total}"
    );
    let (mf, mr) = (
        (ff - h.front.unsprung_mass_kg * g) * h.cg_to_front_axle_m,
        (fr - h.rear.unsprung_mass_kg * g) * h.cg_to_rear_axle_m,
    );
    assert!((mf - mr).abs() < 1e-9 * mf.abs(), "moments {mf} vs {mr}");
    assert!(ff > fr, "the axle nearer the centre of mass carries more");
}

/// The delayed rear road against the same road shifted explicitly: by linearity, the one-track
/// run equals the front-only run plus a rear-only run whose bump starts wheelbase/speed later.
/// Evaluating the delayed road one sample late moves the sum by ≈ dt·rate (a 1e-2 relative
/// change here); the exact routes agree to rounding.
#[test]
fn the_delayed_rear_road_is_the_front_road_shifted_by_wheelbase_over_speed() {
    use ridelab::time::road::RoadSignal;
    use ridelab::time::scenario::{road_inputs, simulate, RearRoad, Suspension};
    let model = Model::zhang2016();
    let speed = 10.0;
    let bump = |start_s: f64| RoadSignal::Bump {
        height_m: 0.05,
        length_m: 0.5,
        speed_m_s: speed,
        start_s,
    };
    let dt = 0.0015;
    let time_s: Vec<f64> = (0..800).map(|k| k as f64 * dt).collect();
    let design = Suspension::Design(None);
    let one_track = road_inputs(
        &model,
        bump(0.1),
        RearRoad::Delayed {
            speed_m_s: Some(speed),
        },
    )
    .unwrap();
    let both = simulate(&model, &design, one_track, &time_s).unwrap();
    let tau = match &model.vehicle {
        Vehicle::HalfCar(h) => h.wheelbase_m() / speed,
        _ => unreachable!(),
    };
    let front = simulate(&model, &design, vec![bump(0.1), RoadSignal::Flat], &time_s).unwrap();
    let rear = simulate(
        &model,
        &design,
        vec![RoadSignal::Flat, bump(0.1 + tau)],
        &time_s,
    )
    .unwrap();
    for (i, ch) in both.channels.iter().enumerate() {
        let peak = both.values[i].iter().fold(0.0f64, |m, x| m.max(x.abs()));
        for (k, t) in time_s.iter().enumerate() {
            let sum = front.values[i][k] + rear.values[i][k];
            assert!(
                (both.values[i][k] - sum).abs() <= 1e-9 * peak,
                "{} at {} s: {} vs {}",
                ch.name,
                t,
                both.values[i][k],
                sum
            );
        }
    }
}

/// Sweep rows on the DI = 1 car: the rear body's peak response to the front road is 0 (it was
/// 0.644 m/s² per m), and a front/rear symmetric car has equal front and rear RMS (they
/// differed). Tolerances: 1e-9 of the front peak; 1e-9 relative between the RMS values.
#[test]
fn a_sweep_row_of_the_naturally_decoupled_car_is_decoupled_and_symmetric() {
    use ridelab::sweep::{evaluate_design, Cell, MetricOptions, MetricSet};
    let model = model_of(&di1(1.37, 1.37));
    let opts = MetricOptions {
        metrics: MetricSet::ALL,
        freq_hz: (0..400).map(|k| 0.05 * (k + 1) as f64).collect(),
        road: RoadSpectrum::class('C').unwrap(),
        speed_m_s: 20.0,
        road_model: ridelab::analysis::random_response::RoadModel::Independent,
        time: None,
    };
    let row = evaluate_design(&model, Some("coupled"), &opts).unwrap();
    let num = |name: &str| match row.iter().find(|c| c.name == name).map(|c| &c.value) {
        Some(Cell::Num(v)) => *v,
        other => panic!("{name}: {other:?}"),
    };
    let front = num("peak_front_body_accel_per_road_front");
    let rear = num("peak_rear_body_accel_per_road_front");
    assert!(rear <= 1e-9 * front, "rear {rear} vs front {front}");
    for (f, r) in [
        ("rms_front_body_accel", "rms_rear_body_accel"),
        ("rms_front_travel", "rms_rear_travel"),
        ("rms_front_tyre_load", "rms_rear_tyre_load"),
    ] {
        let (a, b) = (num(f), num(r));
        assert!((a / b - 1.0).abs() < 1e-9, "{f} {a} vs {r} {b}");
    }
}

/// The refusals reach the command line as user errors: exit 2, one line, nothing on stdout.
#[test]
fn the_command_line_refuses_an_unresolvable_model_with_exit_2() {
    let dir = scratch_dir("accuracy-tiny");
    // a 1e-6 kg wheel beside a damper (the lightest mass a file may give: the screen refuses
    // it with its reason); a body of 5e-324 kg (the mass matrix cannot even be inverted: it
    // was an internal error, exit 1), now refused by the file's mass rule
    for (name, key, value, want) in [
        (
            "tiny.json",
            ["front", "unsprung_mass_kg"],
            1e-6,
            "cannot be solved accurately",
        ),
        (
            "denormal.json",
            ["body_mass_kg", ""],
            5e-324,
            "half_car.body_mass_kg = 5e-324: must be >= 1e-6",
        ),
    ] {
        let path = dir.join(name);
        let mut v: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(repo_path("data/zhang2016_table1.json")).unwrap(),
        )
        .unwrap();
        if key[1].is_empty() {
            v["half_car"][key[0]] = serde_json::json!(value);
        } else {
            v["half_car"][key[0]][key[1]] = serde_json::json!(value);
        }
        std::fs::write(&path, v.to_string()).unwrap();
        for cmd in [
            vec!["modes"],
            vec![
                "freqresp",
                "--fmin-hz",
                "0.5",
                "--fmax-hz",
                "20",
                "--points",
                "5",
            ],
            vec!["rms", "--road", "C", "--speed-m-s", "20"],
        ] {
            let mut args = cmd.clone();
            args.extend(["--model", path.to_str().unwrap()]);
            let out = run_cli(&args);
            assert_eq!(out.status.code(), Some(2), "{name} {cmd:?}");
            let err = String::from_utf8_lossy(&out.stderr);
            assert!(err.contains(want) && err.lines().count() == 1, "{err}");
            assert!(out.stdout.is_empty());
        }
    }
}

/// Zeros and gain of a stiff model: the zero-pole-gain form must reproduce the response (it
/// put six of seven zeros at 0 before the pencil was solved in scaled coordinates), and the
/// suspension's own zero −k/c appears. At 1e12 N/m (a zero at −1e9 rad/s beside modes at
/// 7 rad/s) a channel may instead be refused (its gain comes out complex): never wrong.
#[test]
fn transfer_functions_of_stiff_models_reproduce_the_response() {
    use ridelab::lti::TransferFunction;
    for k in [1e8, 1e10, 1e12] {
        let mut h = zhang();
        h.front.spring_stiffness_n_per_m = k;
        let sys = model_of(&h).state_space(Some("coupled")).unwrap();
        for out in ["body_accel", "front_travel", "pitch"] {
            let tf = match TransferFunction::of_channel(&sys, Output(out), Input("road_front")) {
                Ok(tf) => tf,
                Err(e) if k > 1e11 => {
                    assert!(e.to_string().contains("not real"), "{e}");
                    continue;
                }
                Err(e) => panic!("{k:e} {out}: {e}"),
            };
            // zpk products over 7–8 factors spanning 1e0–1e9 rad/s: 1e-6 (1e-5 at 1e12 N/m)
            let tol = if k > 1e11 { 1e-5 } else { 1e-6 };
            let f = [0.3, 1.2, 5.0, 9.2, 30.0];
            let fr = freqresp_with(&sys, &f, ResponsePath::Lu).unwrap();
            let want = fr.channel(Output(out), Input("road_front")).unwrap();
            for (fk, w) in f.iter().zip(&want) {
                let s = C::new(0.0, std::f64::consts::TAU * fk);
                let got = tf.eval_zpk(s);
                assert!(
                    (got - w).norm() <= tol * w.norm(),
                    "{k:e} {out} at {fk} Hz: zpk {got} vs {w}"
                );
            }
        }
        let tf =
            TransferFunction::of_channel(&sys, Output("body_accel"), Input("road_front")).unwrap();
        let own = -k / h.front.damping_n_s_per_m;
        assert!(
            tf.zeros
                .iter()
                .any(|z| (z.re / own - 1.0).abs() < 1e-6 && z.im.abs() < 1e-6 * own.abs()),
            "{k:e}: the zero −k/c = {own:e} ({:?})",
            tf.zeros
        );
    }
}

/// 1e12 N/m tyres on one track: the front/rear interference oscillates every 7.3 Hz up to the
/// 25 kHz wheel hop, and the outputs whose integrand keeps its size out there cannot reach
/// 1e-8 in the evaluation budget. They are `None` with the reason and the way out; the rest are
/// computed, and equal the same integral at a tolerance every output reaches (1e-5).
#[test]
fn outputs_a_stiff_tyre_leaves_unresolved_are_named_and_the_rest_computed() {
    let mut h = zhang();
    h.front.tyre_stiffness_n_per_m = 1e12;
    h.rear.tyre_stiffness_n_per_m = 1e12;
    let sys = model_of(&h).state_space(Some("coupled")).unwrap();
    let exc = RoadExcitation {
        wheelbase_m: Some(h.wheelbase_m()),
        ..excitation(Tracks::OneTrack)
    };
    let tight = rms_spectral(&sys, &exc, &[], 1e-8).unwrap();
    let loose = rms_spectral(&sys, &exc, &[], 1e-5).unwrap();
    let (mut computed, mut refused) = (0, 0);
    for (t, l) in tight.outputs.iter().zip(&loose.outputs) {
        assert_eq!(t.output, l.output);
        match (t.rms, t.reason.as_deref()) {
            (Some(a), _) => {
                computed += 1;
                let b = l.rms.unwrap();
                // 1e-5 is the looser integral's own tolerance; 10x for the two estimates
                assert!((a - b).abs() <= 1e-4 * b, "{}: {a} vs {b}", t.output);
            }
            (None, Some(r)) if r.starts_with("not computed") => {
                refused += 1;
                assert!(
                    r.contains(&t.output) && r.contains("`independent_tracks`"),
                    "{r}"
                );
                assert!(l.rms.is_some(), "{} is computed at 1e-5", t.output);
            }
            (None, Some(r)) => assert!(r.starts_with("infinite"), "{r}"),
            (None, None) => panic!("{}: no number and no reason", t.output),
        }
    }
    assert!(
        computed >= 10 && refused >= 1,
        "{computed} computed, {refused} refused"
    );
    assert!(tight.rms("pitch").is_some() && tight.comfort.is_some());
}
