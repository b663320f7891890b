//! The reported wrong answers on random multibody vehicles (`tests/cases/any_vehicle/`, found
//! by an independent oracle), each as the user ran it: right now, or refused for a true reason.
//! The expected values are the independent reference's (a direct second-order solve settled by
//! 40-digit arithmetic, adaptive quadrature), not ridelab's own output.

use serde_json::Value;

use crate::common::{repo_path, run_cli};

fn case(name: &str) -> String {
    repo_path(&format!("tests/cases/any_vehicle/{name}.json"))
        .to_str()
        .unwrap()
        .to_string()
}

fn ok_json(args: &[&str]) -> Value {
    let out = run_cli(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

/// One response value of `freqresp --format json`.
fn response(doc: &Value, output: &str, input: &str, k: usize) -> (f64, f64) {
    let r = doc["responses"]
        .as_array()
        .unwrap()
        .iter()
        .find(|r| r["output"] == output && r["input"] == input)
        .unwrap_or_else(|| panic!("{output}/{input} missing"));
    (r["re"][k].as_f64().unwrap(), r["im"][k].as_f64().unwrap())
}

fn rms_of(doc: &Value, output: &str) -> Option<f64> {
    doc["outputs"]
        .as_array()
        .unwrap()
        .iter()
        .find(|o| o["output"] == output)
        .unwrap_or_else(|| panic!("{output} missing"))["rms"]
        .as_f64()
}

#[test]
fn the_default_path_is_right_where_hessenberg_was_wrong() {
    // a D-term cancellation at 0.1 Hz on a stiff, heavily damped model: auto took Hessenberg
    // and gave 6.518e-8 with a clean residual; the true value is 2.7466e-7
    let m = case("fr_hessenberg_wrong");
    let doc = ok_json(&[
        "freqresp",
        "--model",
        &m,
        "--freq-hz",
        "0.1",
        "--outputs",
        "tyre0_deflection",
        "--inputs",
        "road_0",
    ]);
    let (re, _) = response(&doc, "tyre0_deflection", "road_0", 0);
    assert!((re / 2.7466e-7 - 1.0).abs() < 1e-4, "{re}");
    assert_eq!(doc["accuracy"]["path"], "second_order");
}

#[test]
fn an_acceleration_at_low_frequency_is_not_rounding_noise() {
    // the state-space route gave −1.22e-10 at all three frequencies (a constant absolute
    // error); the truth is −9.0e-21, −9.0e-17, −9.0e-13 (it scales as ω²)
    let m = case("rms_false_infinite");
    let doc = ok_json(&[
        "freqresp",
        "--model",
        &m,
        "--freq-hz",
        "1e-5,1e-4,1e-3",
        "--outputs",
        "b1_roll_accel",
        "--inputs",
        "road_0",
    ]);
    for (k, want) in [-9.0e-21, -9.0e-17, -9.0e-13].iter().enumerate() {
        let (re, _) = response(&doc, "b1_roll_accel", "road_0", k);
        assert!((re / want - 1.0).abs() < 0.01, "{k}: {re} vs {want}");
    }
    // and no velocity or acceleration is called infinite for a static offset
    let doc = ok_json(&[
        "rms",
        "--model",
        &m,
        "--road",
        "C",
        "--speed-m-s",
        "20",
        "--format",
        "json",
    ]);
    for o in doc["outputs"].as_array().unwrap() {
        let name = o["output"].as_str().unwrap();
        let why = o["reason"].as_str().unwrap_or("");
        if name.ends_with("_vel") || name.ends_with("_accel") {
            assert!(!why.contains("at 0 Hz"), "{name}: {why}");
        }
    }
}

#[test]
fn rms_does_not_drive_actuators_with_the_road() {
    // an actuator's m/N column integrated against the road's PSD made these 25–27× too large
    let m = case("rms_wrong");
    let doc = ok_json(&[
        "rms",
        "--model",
        &m,
        "--road",
        "C",
        "--speed-m-s",
        "20",
        "--independent-tracks",
        "--format",
        "json",
    ]);
    let got = rms_of(&doc, "s3_deflection").unwrap();
    assert!((got / 8.729e-8 - 1.0).abs() < 1e-3, "{got}");
}

#[test]
fn an_exactly_cancelled_output_is_zero_not_infinite() {
    // a mirror-symmetric car under full coherence: roll and the bars' forces are exactly 0
    let m = case("rms_tail_error_full_coherence");
    let doc = ok_json(&[
        "rms",
        "--model",
        &m,
        "--road",
        "C",
        "--speed-m-s",
        "20",
        "--coherence",
        "full",
        "--format",
        "json",
    ]);
    for o in [
        "chassis_roll",
        "chassis_roll_vel",
        "arb_f_force",
        "arb_r_force",
    ] {
        assert_eq!(rms_of(&doc, o), Some(0.0), "{o}");
    }
}

#[test]
fn rms_json_says_why_there_is_no_comfort_value() {
    let m = case("rms_json_exit1_no_body_accel");
    let doc = ok_json(&[
        "rms",
        "--model",
        &m,
        "--road",
        "C",
        "--speed-m-s",
        "20",
        "--format",
        "json",
    ]);
    assert!(doc["comfort"].is_null());
    assert!(doc["comfort_reason"]
        .as_str()
        .unwrap()
        .contains("body_accel"));
    let doc = ok_json(&[
        "rms",
        "--road",
        "C",
        "--speed-m-s",
        "20",
        "--weighting",
        "none",
        "--format",
        "json",
    ]);
    assert!(doc["comfort"].is_null());
    assert!(doc["comfort_reason"]
        .as_str()
        .unwrap()
        .contains("weighting"));
}

#[test]
fn a_decoupled_output_does_not_end_the_rms_command() {
    let m = case("rms_exit1_integrand");
    for tracks in [
        &["--coherence", "isotropic"][..],
        &["--coherence", "none"],
        &["--independent-tracks"],
    ] {
        let mut args = vec![
            "rms",
            "--model",
            &m,
            "--road",
            "C",
            "--speed-m-s",
            "20",
            "--format",
            "json",
        ];
        args.extend_from_slice(tracks);
        ok_json(&args);
    }
}

#[test]
fn modes_do_not_need_the_default_outputs() {
    let m = case("modes_default_outputs_false");
    let doc = ok_json(&["modes", "--model", &m, "--format", "json"]);
    assert!(doc["modes"].as_array().unwrap().len() >= 5);
    // the same frequencies as the shipped truck with its default outputs
    let truck = ok_json(&[
        "modes",
        "--model",
        repo_path("data/truck_3axle_cab.json").to_str().unwrap(),
        "--format",
        "json",
    ]);
    let f = |d: &Value| -> Vec<f64> {
        d["modes"]
            .as_array()
            .unwrap()
            .iter()
            .map(|m| m["natural_freq_hz"].as_f64().unwrap())
            .collect()
    };
    let (a, b) = (f(&doc), f(&truck));
    if a.len() == b.len() {
        for (x, y) in a.iter().zip(&b) {
            assert!((x - y).abs() <= 1e-9 * y, "{x} vs {y}");
        }
    }
}

#[test]
fn simulate_runs_a_model_with_an_actuator() {
    let m = case("sim_actuator_exit1");
    let out = run_cli(&[
        "simulate",
        "--model",
        &m,
        "--road",
        "sine:amp_m=0.01,freq_hz=2",
        "--duration-s",
        "0.5",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(String::from_utf8_lossy(&out.stdout).lines().count() > 10);
}

#[test]
fn a_delayed_road_is_the_explicitly_shifted_road() {
    // 23 m/s puts the rear's onset between samples: its kink must be stepped to, as the same
    // road given explicitly with start_s is (that route was exact to 2.2e-10 of peak)
    let m = case("sim_delayed_kink_fullcar_mb_tyre_damping");
    let model = ridelab::Model::from_file(std::path::Path::new(&m)).unwrap();
    let sites = model.road_sites().unwrap();
    let front = sites
        .iter()
        .map(|s| s.x_m)
        .fold(f64::NEG_INFINITY, f64::max);
    let rear = sites.iter().map(|s| s.x_m).fold(f64::INFINITY, f64::min);
    let delay = (front - rear) / 23.0;
    let run = |rear_road: &str| -> Vec<Vec<f64>> {
        let out = run_cli(&[
            "simulate",
            "--model",
            &m,
            "--road",
            "sine:amp_m=0.01,freq_hz=2.0",
            "--rear-road",
            rear_road,
            "--speed-m-s",
            "23",
            "--duration-s",
            "1.5",
        ]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        String::from_utf8_lossy(&out.stdout)
            .lines()
            .skip(1)
            .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
            .collect()
    };
    let delayed = run("delayed");
    let explicit = run(&format!("sine:amp_m=0.01,freq_hz=2.0,start_s={delay}"));
    assert_eq!(delayed.len(), explicit.len());
    let ncol = delayed[0].len();
    for c in 1..ncol {
        let peak = explicit
            .iter()
            .map(|r| r[c].abs())
            .fold(0.0, f64::max)
            .max(1e-300);
        let worst = delayed
            .iter()
            .zip(&explicit)
            .map(|(a, b)| (a[c] - b[c]).abs())
            .fold(0.0, f64::max);
        assert!(
            worst <= 1e-8 * peak,
            "column {c}: {worst:e} of peak {peak:e}"
        );
    }
}

#[test]
fn tf_does_not_call_a_live_channel_identically_zero() {
    let m = case("tf_identically_zero_wrong");
    let out = run_cli(&[
        "tf", "--model", &m, "--output", "b4_surge", "--input", "road_0", "--format", "json",
    ]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(!text.contains("\"identically_zero\": true"), "{text}");
    // either a form or a refusal that says why (exit 2), never exit 1
    assert!(
        matches!(out.status.code(), Some(0) | Some(2)),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn tf_refuses_a_gain_it_cannot_resolve_instead_of_failing() {
    let m = case("tf_gain_not_real");
    for output in ["chassis_heave", "chassis_roll_accel", "chassis_pitch"] {
        let out = run_cli(&[
            "tf", "--model", &m, "--output", output, "--input", "road_0", "--format", "json",
        ]);
        assert!(
            matches!(out.status.code(), Some(0) | Some(2)),
            "{output}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
}

/// The RMS of `output` under `rms --road C --speed-m-s 20` with `extra` track options, and its
/// reason.
fn rms_with(model: &str, extra: &[&str], output: &str) -> (Option<f64>, String) {
    let m = case(model);
    let mut args = vec![
        "rms",
        "--model",
        &m,
        "--road",
        "C",
        "--speed-m-s",
        "20",
        "--format",
        "json",
    ];
    args.extend_from_slice(extra);
    let doc = ok_json(&args);
    let o = doc["outputs"]
        .as_array()
        .unwrap()
        .iter()
        .find(|o| o["output"] == output)
        .unwrap_or_else(|| panic!("{output} missing"))
        .clone();
    (
        o["rms"].as_f64(),
        o["reason"].as_str().unwrap_or_default().to_string(),
    )
}

#[test]
fn a_static_warp_of_a_badly_scaled_car_makes_its_tyre_deflections_infinite() {
    // Oracle seed 2: four contacts on a body with a 1e8 N/m mount beside 1e2 N/m springs. One
    // corner's static offset warps the car, 5.9e-6 m of tyre deflection per m (both the
    // reference and ridelab's direct solve give it to 1e-15): on independent roads the
    // deflection is not stationary. The old threshold (64 ε × the stiffness ratio, about 1e-3
    // of the terms here) read it as 0 and printed 1.5e-3 m.
    for out in ["tyre0_deflection", "tyre1_deflection", "tyre3_force"] {
        let (rms, reason) = rms_with(
            "oracle_warp_static_response",
            &["--independent-tracks"],
            out,
        );
        assert_eq!(rms, None, "{out}");
        assert!(
            reason.starts_with("infinite: responds to a static road offset"),
            "{out}: {reason}"
        );
    }
    // the mount's own static deflection, 2.2e-18 m per m, is below what the data resolve (the
    // rounding of K alone moves it by 2e-16): its dynamic RMS is the answer
    let (rms, _) = rms_with(
        "oracle_warp_static_response",
        &["--independent-tracks"],
        "stiff_mount_deflection",
    );
    let rms = rms.expect("finite");
    assert!((rms - 1.5029e-8).abs() < 1e-4 * rms, "{rms}");
}

#[test]
fn tyre_damping_terms_that_the_tracks_cancel_leave_a_finite_roll_acceleration() {
    // Oracle seed 3, a truck with dual tyres and tyre damping: each tyre's damping feeds a
    // road velocity straight into the axle's roll acceleration (|H|² ~ f² at high frequency),
    // but under one road on both tracks the left and right terms cancel. The reference's
    // values (adaptive quadrature to 3e-10); before, both were infinite.
    for (out, want) in [
        ("steer_axle_roll_accel", 0.083_008_081_052_647_05),
        ("drive_axle_roll_accel", 0.329_552_554_405_950_2),
    ] {
        let (rms, reason) = rms_with(
            "oracle_truck_roll_feedthrough",
            &["--coherence", "full"],
            out,
        );
        let rms = rms.unwrap_or_else(|| panic!("{out}: {reason}"));
        assert!((rms - want).abs() <= 1e-6 * want, "{out}: {rms} vs {want}");
        // on independent tracks nothing cancels: infinite
        let (rms, reason) = rms_with(
            "oracle_truck_roll_feedthrough",
            &["--coherence", "none"],
            out,
        );
        assert_eq!(rms, None, "{out}");
        assert!(reason.contains("at high frequency"), "{out}: {reason}");
    }
}

#[test]
fn an_output_no_input_reaches_has_an_rms_of_exactly_zero() {
    // Oracle seed 30: a body whose pitch and yaw no contact reaches. The Lyapunov route mixes
    // every state and left 1e-16 rad (and 4.5e-14 N m in a holder) as if it were a response.
    for track in [
        &["--independent-tracks"][..],
        &["--coherence", "none"],
        &["--coherence", "full"],
    ] {
        for out in [
            "b1_pitch",
            "b1_yaw",
            "h5_deflection",
            "h5_force",
            "h6_force",
        ] {
            let (rms, reason) = rms_with("oracle_unreached_outputs", track, out);
            assert_eq!(rms, Some(0.0), "{out} {track:?}: {reason}");
        }
    }
}

#[test]
fn a_forced_hessenberg_path_that_leaks_is_refused_with_where_and_how_much() {
    // Oracle soak seed 1000008: forced, the Hessenberg path put 2e-9 to 9e-9 rad per m into a
    // pitch that no road input reaches (1e-3 of the largest pitch response, ten times its
    // 1e-4 promise). It is now checked against the second-order solve before it answers.
    let m = case("oracle_hessenberg_leak");
    let args = [
        "freqresp",
        "--model",
        &m,
        "--path",
        "hessenberg",
        "--freq-hz",
        "0.92081",
    ];
    let out = run_cli(&args);
    assert_eq!(out.status.code(), Some(2), "{args:?}");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("against the second-order solve") && err.contains("chassis_pitch"),
        "{err}"
    );
    assert_eq!(err.lines().count(), 1, "{err}");
    // the default path answers it: the pitch is exactly 0
    let doc = ok_json(&["freqresp", "--model", &m, "--freq-hz", "0.92081"]);
    assert_eq!(response(&doc, "chassis_pitch", "road_0", 0), (0.0, 0.0));
}
