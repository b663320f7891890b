//! Round 3 of the hardening (issue 33), end to end: each behaviour a hostile or careless run
//! found, with the run that found it. A sweep keeps one column set whatever its designs do;
//! what the model cannot give is refused before any work, with the true reason; no command
//! exits 1 or panics on a legal model.

use crate::common;

use serde_json::Value;

use common::{ok_stdout as ok, run_cli, scratch_dir};

fn refused(args: &[&str], wants: &[&str]) {
    let o = run_cli(args);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
    assert_eq!(
        err.trim_end().lines().count(),
        1,
        "{args:?}: one line: {err}"
    );
    for w in wants {
        assert!(err.contains(w), "{args:?}: '{w}' missing from {err}");
    }
}

fn write_model(dir: &std::path::Path, name: &str, v: &Value) -> String {
    let p = dir.join(name);
    std::fs::write(&p, v.to_string()).unwrap();
    p.to_str().unwrap().to_string()
}

/// A two-mass multibody car: a body on a strut over a wheel on a tyre, plus `extra` springs.
fn two_mass(extra: Value) -> Value {
    let mut springs = vec![
        serde_json::json!({"name": "strut", "from": {"body": "body"},
        "to": {"body": "wheel"}, "stiffness_n_per_m": 20000, "damping_n_s_per_m": 1500}),
    ];
    springs.extend(extra.as_array().cloned().unwrap_or_default());
    serde_json::json!({"name": "two masses", "multibody": {
        "bodies": [{"name": "body", "mass_kg": 300, "cg_m": [0, 0, 0.5], "dofs": ["heave"]},
                   {"name": "wheel", "mass_kg": 40, "cg_m": [0, 0, 0.3], "dofs": ["heave"]}],
        "springs": springs,
        "contacts": [{"name": "tyre", "body": "wheel", "input": "road", "stiffness_n_per_m": 200000}]}})
}

#[test]
fn a_sweep_whose_designs_change_their_mode_count_keeps_one_column_set() {
    let dir = scratch_dir("round3-ragged");
    let csv = dir.join("s.csv");
    ok(&[
        "sweep",
        "--vary",
        "half_car.front.damping_n_s_per_m=1000:1000000:2",
        "--metrics",
        "modes",
        "--out",
        csv.to_str().unwrap(),
    ]);
    let text = std::fs::read_to_string(&csv).unwrap();
    let widths: Vec<usize> = text.lines().map(|l| l.split(',').count()).collect();
    assert_eq!(widths.len(), 3, "{text}");
    assert!(
        widths.iter().all(|w| *w == widths[0]),
        "ragged rows: {widths:?}\n{text}"
    );
    // the rigid damper's design fills more mode slots than the soft one's
    let filled = |row: &str| row.split(',').filter(|c| !c.is_empty()).count();
    let rows: Vec<&str> = text.lines().collect();
    assert!(filled(rows[2]) > filled(rows[1]), "{text}");
    // JSON lines: the same keys in every row, null where a slot is empty
    let jl = dir.join("s.jsonl");
    ok(&[
        "sweep",
        "--vary",
        "half_car.front.damping_n_s_per_m=1000:1000000:2",
        "--metrics",
        "modes",
        "--out",
        jl.to_str().unwrap(),
    ]);
    let rows: Vec<Value> = std::fs::read_to_string(&jl)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    let keys = |v: &Value| v.as_object().unwrap().keys().cloned().collect::<Vec<_>>();
    assert_eq!(keys(&rows[0]), keys(&rows[1]));
    assert!(rows[0].as_object().unwrap().values().any(Value::is_null));
}

#[test]
fn what_a_sweep_cannot_give_is_refused_before_any_work() {
    let k = "half_car.front.damping_n_s_per_m";
    refused(
        &[
            "sweep",
            "--vary",
            &format!("{k}=800:1200:2"),
            "--vary",
            &format!("{k}=900:1300:2"),
            "--out",
            "/tmp/never.csv",
        ],
        &["--vary", k, "is varied twice"],
    );
    refused(
        &[
            "sweep",
            "--model",
            "data/truck_3axle_cab.json",
            "--vary",
            "multibody.bodies.cab.mass_kg=400:600:2",
            "--metrics",
            "coupling",
            "--out",
            "/tmp/never.csv",
        ],
        &[
            "--metrics = coupling",
            "defined for a half car",
            "multibody",
        ],
    );
    assert!(!std::path::Path::new("/tmp/never.csv").exists());
}

#[test]
fn a_pure_damper_has_undamped_modes() {
    let dir = scratch_dir("round3-damper");
    let m = write_model(
        &dir,
        "damper.json",
        &two_mass(
            serde_json::json!([{"name": "dash", "from": {"body": "body"}, "to": "ground",
            "stiffness_n_per_m": 0, "damping_n_s_per_m": 100}]),
        ),
    );
    let v: Value =
        serde_json::from_str(&ok(&["modes", "--model", &m, "--format", "json"])).unwrap();
    let um = v["undamped_modes"].as_array().unwrap();
    assert_eq!(um.len(), 2, "{v}");
    // K φ = ω² M φ of the two masses, by hand: the dashpot adds no stiffness
    let (m1, m2, k1, k2) = (300.0f64, 40.0, 20000.0, 200000.0);
    let (a, b, c) = (m1 * m2, -(k1 * m2 + (k1 + k2) * m1), k1 * k2);
    let disc = (b * b - 4.0 * a * c).sqrt();
    let mut want: Vec<f64> = [(-b - disc) / (2.0 * a), (-b + disc) / (2.0 * a)]
        .iter()
        .map(|w2| w2.sqrt() / std::f64::consts::TAU)
        .collect();
    want.sort_by(f64::total_cmp);
    for (u, w) in um.iter().zip(&want) {
        let got = u["natural_freq_hz"].as_f64().unwrap();
        assert!((got - w).abs() < 1e-9 * w, "{got} vs {w}");
    }
}

#[test]
fn contradictory_tracks_are_refused_at_check() {
    let dir = scratch_dir("round3-tracks");
    let mut v = two_mass(serde_json::json!([]));
    let mb = &mut v["multibody"];
    mb["bodies"][1]["dofs"] = serde_json::json!(["heave"]);
    mb["bodies"].as_array_mut().unwrap().push(
        serde_json::json!({"name": "wheel_r", "mass_kg": 40, "cg_m": [0, -0.7, 0.3], "dofs": ["heave"]}),
    );
    mb["springs"]
        .as_array_mut()
        .unwrap()
        .push(serde_json::json!({"name": "strut_r",
        "from": {"body": "body"}, "to": {"body": "wheel_r"}, "stiffness_n_per_m": 20000}));
    mb["contacts"] = serde_json::json!([
        {"name": "tyre_l", "body": "wheel", "at_m": [0, -0.7, 0], "track": "left", "input": "road_l", "stiffness_n_per_m": 200000},
        {"name": "tyre_r", "body": "wheel_r", "at_m": [0, 0.7, 0], "track": "right", "input": "road_r", "stiffness_n_per_m": 200000}]);
    let m = write_model(&dir, "tracks.json", &v);
    refused(
        &["check", "--model", &m],
        &[
            "multibody.contacts[0].track = left",
            "right of contact 'tyre_r'",
        ],
    );
}

#[test]
fn positive_feedback_is_refused_with_the_pole_it_puts_in_the_right_half_plane() {
    refused(
        &[
            "simulate",
            "--model",
            "data/zhang2016_front_quarter.json",
            "--controller",
            "state-feedback:k=-1e6;0;0;0",
            "--road",
            "pulse",
            "--duration-s",
            "1",
        ],
        &["make the loop unstable", "rad/s", "u = -K x"],
    );
    // a stabilising gain still runs
    let out = ok(&[
        "simulate",
        "--model",
        "data/zhang2016_front_quarter.json",
        "--controller",
        "state-feedback:k=0;0;1000;0",
        "--road",
        "pulse",
        "--duration-s",
        "0.2",
    ]);
    assert!(out.starts_with("time_s,"), "{out}");
}

#[test]
fn work_and_counts_are_said_truly_before_the_run() {
    // 100 000 cosines over 60 s of road: about 1e11 terms, refused at once with the remedy
    refused(
        &[
            "simulate",
            "--road",
            "iso8608:class=C,synthesis=cosines,waves=100000",
            "--duration-s",
            "60",
        ],
        &["cosine terms", "synthesis=fft"],
    );
    // the sample cap counts what the grid holds, both ends included
    let o = run_cli(&[
        "simulate",
        "--road",
        "pulse",
        "--duration-s",
        "20",
        "--dt-s",
        "1e-6",
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("gives 20000001 samples") && err.contains("at most 20000000"),
        "{err}"
    );
}

#[test]
fn a_one_input_model_runs_the_exact_route_on_two_tracks() {
    let dir = scratch_dir("round3-lyap");
    let m = write_model(&dir, "one.json", &two_mass(serde_json::json!([])));
    let v: Value = serde_json::from_str(&ok(&[
        "rms",
        "--model",
        &m,
        "--road",
        "C",
        "--speed-m-s",
        "20",
        "--method",
        "lyapunov",
        "--format",
        "json",
    ]))
    .unwrap();
    let s: Value = serde_json::from_str(&ok(&[
        "rms",
        "--model",
        &m,
        "--road",
        "C",
        "--speed-m-s",
        "20",
        "--method",
        "spectral",
        "--format",
        "json",
    ]))
    .unwrap();
    let get = |d: &Value, name: &str| {
        d["outputs"]
            .as_array()
            .unwrap()
            .iter()
            .find(|o| o["output"] == name)
            .unwrap()["rms"]
            .as_f64()
            .unwrap()
    };
    let (a, b) = (get(&v, "body_heave_accel"), get(&s, "body_heave_accel"));
    assert!((a - b).abs() < 1e-6 * b, "lyapunov {a} vs spectral {b}");
}

#[test]
fn a_quasi_static_harmonic_run_settles() {
    // at 1e-6 Hz a block is one period and repeats the last to 3e-16: settled, not a warning
    let v: Value = serde_json::from_str(&ok(&[
        "equivalent",
        "--freq-hz",
        "1e-6",
        "--format",
        "json",
    ]))
    .unwrap();
    assert_eq!(v["warnings"], serde_json::json!([]), "{v}");
    let s = &v["equivalent"]["settling"][0];
    assert_eq!(s["converged"], true, "{s}");
    // the quasi-static ratio is the frequency response's there
    let r = v["equivalent"]["curves"][0]["fundamental"][0]
        .as_f64()
        .unwrap();
    let f: Value = serde_json::from_str(&ok(&[
        "freqresp",
        "--freq-hz",
        "1e-6",
        "--inputs",
        "road_front",
        "--outputs",
        "body_disp",
        "--format",
        "json",
    ]))
    .unwrap();
    let text = f.to_string();
    let re = f["responses"][0]["re"][0].as_f64();
    let im = f["responses"][0]["im"][0].as_f64();
    let h = re
        .zip(im)
        .map_or_else(|| panic!("{text}"), |(a, b)| a.hypot(b));
    assert!((r - h).abs() < 1e-3 * h, "{r} vs |H| = {h}");
}
