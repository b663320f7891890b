//! The command line as a user runs it, through the built binary: the contract commands, their
//! JSON keys, and bad input (exit 2, one-line message naming the thing, no output file).

use crate::common;

use std::process::Command;

use common::run_cli as run;
use common::*;
use serde_json::Value;

fn h_wheelbase() -> f64 {
    zhang().wheelbase_m()
}

fn fails_with(args: &[&str], wants: &[&str]) {
    let out = run(args);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(
        out.status.code(),
        Some(2),
        "{args:?} should exit 2; stderr: {err}"
    );
    assert!(!err.contains("panicked"), "{args:?} panicked: {err}");
    for w in wants {
        assert!(
            err.contains(w),
            "{args:?}: stderr '{err}' should contain '{w}'"
        );
    }
}

#[test]
fn report_writes_every_file_and_nothing_else() {
    let dir = scratch_dir("cli-report");
    let out_dir = dir.join("r");
    let stdout = ok_stdout(&["report", "--out", out_dir.to_str().unwrap()]);
    assert!(stdout.contains("K_c = 113.1971"), "{stdout}");
    let mut names: Vec<String> = std::fs::read_dir(&out_dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    names.sort();
    let want = [
        ".ridelab-report",
        "claims.json",
        "data.json",
        "fig11_semi_decoupled.svg",
        "fig6_forces.svg",
        "fig7a_t_g.svg",
        "fig7b_rms_a_phi.svg",
        "fig7c_t_sf.svg",
        "fig7d_t_sr.svg",
        "fig7e_t_df.svg",
        "fig7f_t_dr.svg",
        "fig8_pulse.svg",
        "fig_equivalent_transmissibility.svg",
        "index.html",
        "indexes.csv",
        "modes.json",
        "modes_coupled.svg",
        "modes_dual_damper.svg",
        "modes_ideal_decoupled.svg",
        "pole_zero_map.svg",
        "psd_body_accel.svg",
        "psd_pitch_accel.svg",
        "ride.json",
        "summary.md",
        "time.json",
    ];
    assert_eq!(names, want, "exactly the report files, no temporaries");
    // The seeds' controlled suspensions go beside it.
    let mut controlled: Vec<String> = std::fs::read_dir(dir.join("controlled_suspensions"))
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    controlled.sort();
    assert_eq!(
        controlled,
        [
            ".ridelab-report",
            "claims.json",
            "data.json",
            "index.html",
            "patil_rig.svg",
            "patil_transmissibility.svg",
            "summary.md",
            "thuan_equivalent_transmissibility.svg",
            "thuan_sine.svg",
            "thuan_step.svg"
        ]
    );
    let data: Value =
        serde_json::from_str(&std::fs::read_to_string(out_dir.join("data.json")).unwrap()).unwrap();
    assert!(
        (data["comparison"]["metrics"]["coupling_coefficient"]
            .as_f64()
            .unwrap()
            - 113.197080)
            .abs()
            < 1e-6
    );
}

#[test]
fn a_quarter_car_gets_a_ride_report_and_no_coupling_study() {
    let dir = scratch_dir("cli-report-q");
    let out_dir = dir.join("r");
    fails_with(
        &[
            "report",
            "--model",
            "data/patil2012_lab_rig.json",
            "--coupling-study",
            "--out",
            out_dir.to_str().unwrap(),
        ],
        &["--coupling-study", "half_car"],
    );
    assert!(!out_dir.exists(), "nothing written on error");
    let stdout = ok_stdout(&[
        "report",
        "--model",
        "data/zhang2016_front_quarter.json",
        "--out",
        out_dir.to_str().unwrap(),
    ]);
    assert!(stdout.contains("wrote"), "{stdout}");
    let md = std::fs::read_to_string(out_dir.join("summary.md")).unwrap();
    for section in [
        "## The car at a glance",
        "## Modes",
        "## Transmissibility",
        "## Ride and comfort on ISO 8608 roads",
        "## Tyre-load and travel budgets",
    ] {
        assert!(md.contains(section), "{section}: {md}");
    }
    assert!(
        !md.contains("## Left and right tracks"),
        "one track: no coherence section"
    );
    // the band and the budget options reach the report; nonsense is refused naming the flag
    ok_stdout(&[
        "report",
        "--model",
        "data/zhang2016_front_quarter.json",
        "--out",
        out_dir.to_str().unwrap(),
        "--fmax-hz",
        "35",
        "--force",
    ]);
    let md = std::fs::read_to_string(out_dir.join("summary.md")).unwrap();
    assert!(md.contains("Peak over 0–35 Hz"), "{md}");
    fails_with(
        &[
            "report",
            "--model",
            "data/zhang2016_front_quarter.json",
            "--out",
            dir.join("x").to_str().unwrap(),
            "--fmax-hz=-1",
        ],
        &["--fmax-hz", "-1"],
    );
    fails_with(&["report", "--fmax-hz", "30"], &["--model"]);
}

#[test]
fn freqresp_json_contract_and_values() {
    let text = ok_stdout(&[
        "freqresp",
        "--design",
        "dual_damper",
        "--inputs",
        "road_front",
        "--outputs",
        "body_accel,rear_travel",
        "--freq-hz",
        "0,1.5,9.3",
        "--path",
        "lu",
    ]);
    let v: Value = serde_json::from_str(&text).unwrap();
    assert_eq!(v["design"], "dual_damper");
    assert_eq!(v["accuracy"]["path"], "lu");
    assert!(
        v["accuracy"]["max_relative_residual"].as_f64().unwrap() < 1e-13,
        "LU residual reported"
    );
    assert_eq!(v["model"], "Zhang et al. 2016, Table 1");
    assert_eq!(v["freq_hz"], serde_json::json!([0.0, 1.5, 9.3]));
    let r = v["responses"].as_array().unwrap();
    assert_eq!(r.len(), 2);
    assert_eq!(
        (
            r[0]["input"].as_str(),
            r[0]["output"].as_str(),
            r[0]["unit"].as_str()
        ),
        (Some("road_front"), Some("body_accel"), Some("m/s^2 per m"))
    );
    assert_eq!(r[1]["unit"], "1");
    // the same numbers as the library
    let h = zhang()
        .state_space(ridelab::HalfCarDesign::DualDamper)
        .unwrap();
    let lib = ridelab::freqresp(
        &h.select(&["road_front"], &["rear_travel"]).unwrap(),
        &[0.0, 1.5, 9.3],
    )
    .unwrap();
    let (re, im) = (
        r[1]["re"].as_array().unwrap(),
        r[1]["im"].as_array().unwrap(),
    );
    for (k, (x, y)) in re.iter().zip(im).enumerate() {
        // the CLI selected two outputs, the library one: same math, other summation order
        let z = num_complex::Complex64::new(x.as_f64().unwrap(), y.as_f64().unwrap());
        assert!((z - lib.at(k, 0, 0)).norm() <= 1e-12 * (1.0 + z.norm()));
    }
}

#[test]
fn freqresp_csv_and_spaced_grids() {
    let dir = scratch_dir("cli-csv");
    let out = dir.join("h.csv");
    ok_stdout(&[
        "freqresp",
        "--model",
        "data/ali2023_quarter_car.json",
        "--outputs",
        "body_accel,tyre_load",
        "--fmin-hz",
        "0.1",
        "--fmax-hz",
        "100",
        "--points",
        "31",
        "--spacing",
        "log",
        "--format",
        "csv",
        "--out",
        out.to_str().unwrap(),
    ]);
    let text = std::fs::read_to_string(&out).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next().unwrap(),
        "freq_hz,body_accel:road:re,body_accel:road:im,tyre_load:road:re,tyre_load:road:im"
    );
    let rows: Vec<&str> = lines.collect();
    assert_eq!(rows.len(), 31);
    assert!(rows[0].starts_with("0.1,") && rows[30].starts_with("100,"));
}

#[test]
fn coupling_json_keys() {
    let v: Value = serde_json::from_str(&ok_stdout(&["coupling", "--format", "json"])).unwrap();
    assert!((v["coupling_coefficient"].as_f64().unwrap() - 113.19708029).abs() < 1e-6);
    assert!((v["dynamic_index"].as_f64().unwrap() - 0.71259127).abs() < 1e-6);
    let leak = v["rear_leakage"].as_array().unwrap();
    assert_eq!(leak.len(), 3);
    assert_eq!(leak[2]["design"], "ideal_decoupled");
    assert_eq!(
        leak[2]["peak_rear_body_transmissibility"]["value"].as_f64(),
        Some(0.0)
    );
    let table = ok_stdout(&["coupling"]);
    assert!(table.contains("113.197080") && table.contains("dual_damper"));
}

#[test]
fn check_prints_what_it_understood() {
    let text = ok_stdout(&["check", "--model", "data/ali2023_quarter_car.json"]);
    for w in [
        "valid quarter car",
        "sprung_mass_kg = 250.0",
        "assumed: quarter_car.tyre_damping_n_s_per_m",
        "outputs: body_disp [m]",
    ] {
        assert!(text.contains(w), "{text}");
    }
    let text = ok_stdout(&["check"]);
    assert!(text.contains("design dual_damper: 8 states") && text.contains("road_front [m]"));
    // what an engineer reads first: the modes, the static loads, a half car's K_c and DI, each
    // the number the library computes
    let model = ridelab::Model::zhang2016();
    let ridelab::Vehicle::HalfCar(h) = &model.vehicle else {
        unreachable!()
    };
    let sys = model.state_space(None).unwrap();
    let modes =
        ridelab::analysis::modes::modes(&sys, &model.modal_coordinates(), model.axle_distances_m())
            .unwrap();
    let sig = ridelab::plot::units::significant;
    let bounce = modes.iter().find(|m| m.kind == "body_bounce").unwrap();
    for w in [
        format!("mode body_bounce: {} Hz", sig(bounce.natural_freq_hz, 4)),
        format!("K_c = {} kg m", sig(h.coupling_coefficient_kg_m(), 5)),
        format!("DI = {}", sig(h.dynamic_index(), 4)),
        "static tyre loads: front_tyre_load".to_string(),
    ] {
        assert!(text.contains(&w), "{w}: {text}");
    }
    assert!(text.contains("K_c = 113.2 kg m"), "Zhang's K_c");
    let full = ok_stdout(&["check", "--model", "data/full_car_seat.json"]);
    assert!(
        full.contains("mode body_roll:") && full.contains("rear_right_tyre_load"),
        "{full}"
    );
    assert!(!full.contains("K_c"), "K_c is a half car's");
}

#[test]
fn bad_arguments_exit_2_and_write_nothing() {
    let dir = scratch_dir("cli-bad");
    let out = dir.join("never.json");
    let o = out.to_str().unwrap();
    fails_with(
        &[
            "freqresp",
            "--fmin-hz",
            "5",
            "--fmax-hz",
            "1",
            "--points",
            "10",
            "--out",
            o,
        ],
        &["fmax_hz = 1", "must be greater than fmin_hz = 5"],
    );
    fails_with(
        &[
            "freqresp",
            "--fmin-hz",
            "0",
            "--fmax-hz",
            "10",
            "--points",
            "10",
            "--spacing",
            "log",
            "--out",
            o,
        ],
        &["fmin_hz = 0", "logarithmic"],
    );
    fails_with(
        &["freqresp", "--fmin-hz", "0", "--fmax-hz", "10", "--out", o],
        &["--points", "missing"],
    );
    fails_with(
        &["freqresp", "--freq-hz", "1,-2", "--out", o],
        &["freq_hz[1] = -2", ">= 0 Hz"],
    );
    fails_with(
        &[
            "freqresp",
            "--freq-hz",
            "1",
            "--outputs",
            "body_acel",
            "--out",
            o,
        ],
        &["unknown output 'body_acel'", "body_accel"],
    );
    fails_with(
        &["freqresp", "--freq-hz", "1", "--inputs", "road", "--out", o],
        &["unknown input 'road'", "road_front"],
    );
    fails_with(
        &[
            "freqresp",
            "--freq-hz",
            "1",
            "--design",
            "decoupled",
            "--out",
            o,
        ],
        &["unknown design 'decoupled'", "ideal_decoupled"],
    );
    fails_with(
        &["freqresp", "--freq-hz", "abc", "--out", o],
        &["invalid value 'abc'"],
    );
    fails_with(&["freqresp", "--points", "-3", "--out", o], &["'-3'"]);
    fails_with(
        &[
            "freqresp",
            "--freq-hz",
            "1",
            "--model",
            "data/nope.json",
            "--out",
            o,
        ],
        &["data/nope.json"],
    );
    fails_with(
        &["coupling", "--model", "data/patil2012_lab_rig.json"],
        &["need a half car"],
    );
    fails_with(&["report", "--frobnicate"], &["--frobnicate"]);
    assert!(
        std::fs::read_dir(&dir).unwrap().next().is_none(),
        "no output or temporary file left behind"
    );
}

#[test]
fn bad_model_files_exit_2_with_the_field() {
    let dir = scratch_dir("cli-bad-model");
    let path = dir.join("neg.json");
    let text = ridelab::model::ZHANG2016_JSON
        .replace("\"body_mass_kg\": 575.0", "\"body_mass_kg\": -575.0");
    std::fs::write(&path, text).unwrap();
    let p = path.to_str().unwrap();
    fails_with(
        &["check", "--model", p],
        &["neg.json", "half_car.body_mass_kg = -575", "must be > 0"],
    );
    fails_with(
        &[
            "report",
            "--model",
            p,
            "--out",
            dir.join("r").to_str().unwrap(),
        ],
        &["half_car.body_mass_kg"],
    );
    assert!(!dir.join("r").exists());
}

#[test]
fn a_pole_on_the_grid_exits_2_naming_the_frequency() {
    let dir = scratch_dir("cli-pole");
    let path = dir.join("undamped.json");
    std::fs::write(&path, r#"{"name": "undamped", "quarter_car": {"sprung_mass_kg": 1, "unsprung_mass_kg": 1, "spring_stiffness_n_per_m": 1, "damping_n_s_per_m": 0, "tyre_stiffness_n_per_m": 2}}"#).unwrap();
    // ω² roots of ω⁴ − 4ω² + 2 = 0: ω² = 2 − √2 → f = ω/2π
    let f = (2.0f64 - 2.0f64.sqrt()).sqrt() / (2.0 * std::f64::consts::PI);
    let out = run(&[
        "freqresp",
        "--model",
        path.to_str().unwrap(),
        "--freq-hz",
        &format!("{f}"),
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    if out.status.success() {
        // f printed with 17 digits may miss the computed pole by more than the tolerance;
        // then the answer must at least be finite and large.
        let v: Value = serde_json::from_slice(&out.stdout).unwrap();
        assert!(v["responses"][0]["re"][0].as_f64().unwrap().abs() > 1e6);
    } else {
        assert_eq!(out.status.code(), Some(2));
        assert!(
            err.contains("lies on a pole") && err.contains("Hz"),
            "{err}"
        );
    }
}

#[test]
fn readme_library_example_is_the_compiled_example() {
    let readme = std::fs::read_to_string(repo_path("README.md")).unwrap();
    let example = std::fs::read_to_string(repo_path("examples/library.rs")).unwrap();
    let start = readme.find("```rust\n").unwrap() + 8;
    let snippet = &readme[start..start + readme[start..].find("```").unwrap()];
    assert!(
        example.ends_with(snippet),
        "README snippet and examples/library.rs differ"
    );
}

/// The library example runs from any working directory (its data file is found from the
/// crate, not the current directory). `cargo test` builds the examples beside the test binary.
#[test]
fn library_example_runs_from_any_directory() {
    let exe = std::env::current_exe().unwrap();
    let example = exe
        .parent()
        .and_then(|deps| deps.parent())
        .map(|profile| profile.join("examples").join("library"))
        .unwrap();
    assert!(
        example.exists(),
        "{} (cargo test builds it)",
        example.display()
    );
    let out = std::process::Command::new(&example)
        .current_dir(std::env::temp_dir())
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        text.starts_with("K_c = 113.2 kg m, |T_sr(1.3 Hz)| = "),
        "{text}"
    );
}

#[test]
fn modes_json_contract() {
    let v: Value = serde_json::from_str(&ok_stdout(&["modes", "--format", "json"])).unwrap();
    let modes = v["modes"].as_array().unwrap();
    assert_eq!(modes.len(), 4);
    for key in [
        "natural_freq_hz",
        "natural_freq_rad_s",
        "damped_freq_hz",
        "damping_ratio",
        "eigenvalue",
        "kind",
        "shape",
    ] {
        assert!(modes.iter().all(|m| !m[key].is_null()), "modes[].{key}");
    }
    assert!(modes[0]["eigenvalue"]["re"].is_f64() && modes[0]["eigenvalue"]["im"].is_f64());
    // the values, not just their types: each eigenvalue is a root of det(λ²M + λC + K) for
    // the Table 1 car, evaluated here from the physical parameters (relative 1e-9)
    let h = zhang();
    let (a, b) = (h.cg_to_front_axle_m, h.cg_to_rear_axle_m);
    for m in modes {
        let l = num_complex::Complex64::new(
            m["eigenvalue"]["re"].as_f64().unwrap(),
            m["eigenvalue"]["im"].as_f64().unwrap(),
        );
        let (kf, kr, cf, cr) = (
            h.front.spring_stiffness_n_per_m,
            h.rear.spring_stiffness_n_per_m,
            h.front.damping_n_s_per_m,
            h.rear.damping_n_s_per_m,
        );
        let (tf, tr) = ([1.0, -a, -1.0, 0.0], [1.0, b, 0.0, -1.0]);
        let mass = [
            h.body_mass_kg,
            h.pitch_inertia_kg_m2,
            h.front.unsprung_mass_kg,
            h.rear.unsprung_mass_kg,
        ];
        let dyn_stiff = nalgebra::DMatrix::from_fn(4, 4, |i, j| {
            let s = (kf + l * cf) * tf[i] * tf[j] + (kr + l * cr) * tr[i] * tr[j];
            let tyre = match (i, j) {
                (2, 2) => h.front.tyre_stiffness_n_per_m,
                (3, 3) => h.rear.tyre_stiffness_n_per_m,
                _ => 0.0,
            };
            let inertia = if i == j { l * l * mass[i] } else { 0.0.into() };
            s + tyre + inertia
        });
        let sv = dyn_stiff.singular_values();
        let (smin, smax) = (sv.min(), sv.max());
        assert!(
            smin <= 1e-9 * smax,
            "λ = {l} is not a root: σ_min/σ_max = {:e}",
            smin / smax
        );
    }
    let f: Vec<f64> = modes
        .iter()
        .map(|m| m["natural_freq_hz"].as_f64().unwrap())
        .collect();
    assert!(
        f.windows(2).all(|w| w[0] <= w[1]),
        "sorted by natural_freq_hz"
    );
    assert_eq!(modes[1]["kind"], "body_pitch");
    assert!(v["undamped_modes"].as_array().unwrap().len() == 4);
    let table = ok_stdout(&["modes", "--design", "ideal_decoupled"]);
    for w in [
        "f_n [Hz]",
        "w_n [rad/s]",
        "front_wheel_hop",
        "pitch centre",
        "undamped",
    ] {
        assert!(table.contains(w), "{table}");
    }
    let q = ok_stdout(&["modes", "--model", "data/patil2012_lab_rig.json"]);
    assert!(q.contains("wheel_hop") && q.contains("body"));
    fails_with(
        &["modes", "--design", "passive"],
        &["unknown design 'passive'"],
    );
}

#[test]
fn tf_text_and_json() {
    let text = ok_stdout(&[
        "tf",
        "--model",
        "data/ali2023_quarter_car.json",
        "--input",
        "road",
        "--output",
        "travel",
    ]);
    assert!(
        text.contains("zeros (3)") && text.contains("poles (4)") && text.contains("-1333.333333"),
        "{text}"
    );
    assert!(text.contains("numerator:") && text.contains("denominator:"));
    let v: Value = serde_json::from_str(&ok_stdout(&[
        "tf",
        "--input",
        "road_front",
        "--output",
        "pitch_accel",
        "--format",
        "json",
    ]))
    .unwrap();
    assert_eq!(v["poles"].as_array().unwrap().len(), 8);
    assert_eq!(v["zeros"].as_array().unwrap().len(), 7);
    assert!(v["gain"].as_f64().unwrap() < 0.0);
    let zero = ok_stdout(&[
        "tf",
        "--design",
        "ideal_decoupled",
        "--input",
        "road_front",
        "--output",
        "rear_travel",
    ]);
    assert!(zero.contains("identically zero"));
    fails_with(
        &["tf", "--input", "road_front", "--output", "nope"],
        &["unknown output 'nope'"],
    );
    fails_with(&["tf", "--input", "road_front"], &["--output"]);
}

#[test]
fn bode_writes_svg_and_data() {
    let dir = scratch_dir("cli-bode");
    let svg = dir.join("b.svg");
    let data = dir.join("b.json");
    ok_stdout(&[
        "bode",
        "--design",
        "all",
        "--input",
        "road_front",
        "--output",
        "body_accel",
        "--out",
        svg.to_str().unwrap(),
        "--data",
        data.to_str().unwrap(),
    ]);
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(
        text.starts_with("<svg")
            && text.contains("Bode diagram body_accel / road_front")
            && text.contains("phase [deg]")
    );
    let v: Value = serde_json::from_str(&std::fs::read_to_string(&data).unwrap()).unwrap();
    assert_eq!(v["bode"].as_array().unwrap().len(), 3);
    assert_eq!(
        v["bode"][0]["data"]["freq_hz"].as_array().unwrap().len(),
        400
    );
    let lin = dir.join("lin.svg");
    ok_stdout(&[
        "bode",
        "--input",
        "road_front",
        "--output",
        "body_accel",
        "--fmin-hz",
        "0",
        "--fmax-hz",
        "20",
        "--points",
        "50",
        "--spacing",
        "linear",
        "--axis",
        "linear",
        "--out",
        lin.to_str().unwrap(),
    ]);
    let never = dir.join("never.svg");
    fails_with(
        &[
            "bode",
            "--input",
            "road_front",
            "--output",
            "body_accel",
            "--fmin-hz",
            "0",
            "--spacing",
            "linear",
            "--axis",
            "log",
            "--out",
            never.to_str().unwrap(),
        ],
        &["logarithmic axis"],
    );
    fails_with(
        &[
            "bode",
            "--design",
            "ideal_decoupled",
            "--input",
            "road_front",
            "--output",
            "rear_travel",
            "--out",
            never.to_str().unwrap(),
        ],
        &["exactly 0"],
    );
    assert!(!never.exists());
}

#[test]
fn rms_json_contract_and_errors() {
    let v: Value = serde_json::from_str(&ok_stdout(&[
        "rms",
        "--road",
        "C",
        "--speed-m-s",
        "20",
        "--format",
        "json",
    ]))
    .unwrap();
    assert_eq!(v["speed_m_s"].as_f64(), Some(20.0));
    assert_eq!(v["road"]["class"], "C");
    assert_eq!(v["road"]["gd_n0_m3"].as_f64(), Some(256e-6));
    assert_eq!(
        (v["tracks"].as_str(), v["method"].as_str()),
        (Some("one_track"), Some("spectral"))
    );
    let outs = v["outputs"].as_array().unwrap();
    let h = zhang()
        .state_space(ridelab::HalfCarDesign::Coupled)
        .unwrap();
    assert_eq!(outs.len(), h.outputs().len(), "one entry per named output");
    for o in outs {
        assert!(o["output"].is_string() && o["unit"].is_string());
        assert!(
            o["rms"].is_f64()
                || o["reason"]
                    .as_str()
                    .is_some_and(|r| r.starts_with("infinite")),
            "{o}"
        );
    }
    let body = outs.iter().find(|o| o["output"] == "body_accel").unwrap();
    assert_eq!(body["unit"], "m/s^2");
    // the values, not just their types: the CLI prints what the library's spectral route
    // computes for the same road (independently checked against Lyapunov and quadrature)
    let exc = ridelab::analysis::random_response::RoadExcitation {
        road: ridelab::road::RoadSpectrum::class('C').unwrap(),
        speed_m_s: 20.0,
        tracks: ridelab::analysis::random_response::Tracks::OneTrack,
        wheelbase_m: Some(h_wheelbase()),
    };
    let lib = ridelab::analysis::random_response::rms_spectral(&h, &exc, &[], 1e-8).unwrap();
    for o in outs {
        let name = o["output"].as_str().unwrap();
        match (o["rms"].as_f64(), lib.rms(name)) {
            (Some(x), Some(y)) => assert!((x / y - 1.0).abs() < 1e-12, "{name}: {x} vs {y}"),
            (None, None) => {}
            other => panic!("{name}: CLI and library disagree on finiteness {other:?}"),
        }
    }
    assert!(outs
        .iter()
        .find(|o| o["output"] == "front_tyre_load")
        .unwrap()["rms_fraction_of_static_load"]
        .is_f64());
    assert!(v["comfort"]["label"].is_string() && v["comfort"]["combined_m_s2"].is_f64());
    let lyap: Value = serde_json::from_str(&ok_stdout(&[
        "rms",
        "--road",
        "C",
        "--speed-m-s",
        "20",
        "--independent-tracks",
        "--format",
        "json",
    ]))
    .unwrap();
    assert_eq!(lyap["method"], "lyapunov");
    assert!(
        lyap["accuracy"]["lyapunov_relative_residual"]
            .as_f64()
            .unwrap()
            < 1e-12
    );
    let table = ok_stdout(&[
        "rms",
        "--model",
        "data/ali2023_quarter_car.json",
        "--gd-n0",
        "1e-4",
        "--waviness",
        "2.5",
        "--speed-m-s",
        "15",
    ]);
    assert!(
        table.contains("method spectral")
            && table.contains("ISO 2631-1")
            && table.contains("tyre_deflection"),
        "{table}"
    );
    fails_with(
        &["rms", "--road", "Z", "--speed-m-s", "20"],
        &["--road = Z", "class A to H"],
    );
    fails_with(
        &["rms", "--road", "C", "--speed-m-s=-3"],
        &["--speed-m-s = -3", "0 < v"],
    );
    fails_with(
        &["rms", "--road", "C", "--speed-m-s", "20", "--waviness", "7"],
        &["--waviness = 7"],
    );
    fails_with(
        &["rms", "--gd-n0=-1e-4", "--speed-m-s", "20"],
        &["--gd-n0 = -0.0001"],
    );
    fails_with(&["rms", "--speed-m-s", "20"], &["--road"]);
    fails_with(
        &["rms", "--road", "C", "--gd-n0", "1e-4", "--speed-m-s", "20"],
        &["cannot be used with"],
    );
    fails_with(
        &[
            "rms",
            "--road",
            "C",
            "--speed-m-s",
            "20",
            "--method",
            "lyapunov",
        ],
        &["not rational"],
    );
    fails_with(
        &[
            "rms",
            "--road",
            "C",
            "--speed-m-s",
            "20",
            "--tolerance",
            "0",
        ],
        &["--tolerance"],
    );
    let dir = scratch_dir("cli-rms");
    let undamped = dir.join("u.json");
    std::fs::write(&undamped, r#"{"quarter_car": {"sprung_mass_kg": 250, "unsprung_mass_kg": 40, "spring_stiffness_n_per_m": 16000, "damping_n_s_per_m": 0, "tyre_stiffness_n_per_m": 160000}}"#).unwrap();
    fails_with(
        &[
            "rms",
            "--model",
            undamped.to_str().unwrap(),
            "--road",
            "C",
            "--speed-m-s",
            "20",
        ],
        &["does not decay", "add damping"],
    );
}

/// Every file of a directory with its bytes, sorted by name.
fn contents(dir: &std::path::Path) -> Vec<(String, Vec<u8>)> {
    names_in(dir)
        .into_iter()
        .map(|n| (n.clone(), std::fs::read(dir.join(n)).unwrap()))
        .collect()
}

fn names_in(dir: &std::path::Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    v.sort();
    v
}

#[test]
fn report_refuses_a_foreign_directory_unless_forced_and_deletes_nothing() {
    let dir = scratch_dir("cli-foreign");
    let theirs = dir.join("theirs");
    std::fs::create_dir(&theirs).unwrap();
    std::fs::write(theirs.join("thesis.tex"), "mine").unwrap();
    fails_with(
        &["report", "--out", theirs.to_str().unwrap()],
        &["was not written by ridelab report", "--force"],
    );
    assert_eq!(
        names_in(&theirs),
        ["thesis.tex"],
        "nothing written on refusal"
    );
    ok_stdout(&["report", "--out", theirs.to_str().unwrap(), "--force"]);
    assert!(
        theirs.join("index.html").exists()
            && std::fs::read_to_string(theirs.join("thesis.tex")).unwrap() == "mine"
    );
    // a file a user drops into a ridelab directory survives the next run
    let ours = dir.join("ours");
    ok_stdout(&["report", "--out", ours.to_str().unwrap()]);
    std::fs::write(ours.join("notes.txt"), "keep").unwrap();
    ok_stdout(&["report", "--out", ours.to_str().unwrap()]);
    assert_eq!(
        std::fs::read_to_string(ours.join("notes.txt")).unwrap(),
        "keep"
    );
    assert_eq!(
        names_in(&dir),
        ["controlled_suspensions", "ours", "theirs"],
        "no temporary or old directories left (the seeds' controlled report sits beside)"
    );
}

#[test]
fn an_interrupted_report_leaves_the_previous_one_intact() {
    let dir = scratch_dir("cli-kill");
    let out = dir.join("r");
    ok_stdout(&["report", "--out", out.to_str().unwrap()]);
    let before = contents(&out);
    // a different model, written slowly (test hook: pause after each file), killed half way
    let mut child = Command::new(bin())
        .args([
            "report",
            "--model",
            "data/thuan_half_car.json",
            "--out",
            out.to_str().unwrap(),
            "--force",
        ])
        .env("RIDELAB_TEST_WRITE_DELAY_MS", "400")
        .current_dir(repo_path(""))
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let tmp = dir.join(format!(".r.tmp-{}", child.id()));
    let t0 = std::time::Instant::now();
    while !(tmp.exists() && std::fs::read_dir(&tmp).map(|d| d.count()).unwrap_or(0) >= 3) {
        assert!(
            t0.elapsed().as_secs() < 120,
            "the slow run never started writing"
        );
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let after = contents(&out);
    assert!(before == after, "the previous report is untouched");
    // the next run cleans up the dead run's temporary directory and succeeds
    ok_stdout(&[
        "report",
        "--model",
        "data/thuan_half_car.json",
        "--out",
        out.to_str().unwrap(),
        "--force",
    ]);
    assert_eq!(
        names_in(&dir),
        ["controlled_suspensions", "r"],
        "no partial files left (the seeds' controlled report sits beside)"
    );
    assert!(std::fs::read_to_string(out.join("summary.md"))
        .unwrap()
        .contains("Thuan"));
}

/// Every command that prints: a closed pipe ends quietly (exit 0, no panic), a full device is
/// an error (exit ≠ 0, one line, no panic). Before, 12 commands panicked with exit 101.
#[test]
fn stdout_closed_or_full_never_panics() {
    let cases: [&[&str]; 9] = [
        &["modes"],
        &["modes", "--format", "json"],
        &["check"],
        &["coupling"],
        &["tf", "--input", "road_front", "--output", "pitch"],
        &[
            "tf",
            "--input",
            "road_front",
            "--output",
            "pitch",
            "--format",
            "json",
        ],
        &["rms", "--road", "C", "--speed-m-s", "20"],
        &[
            "rms",
            "--road",
            "C",
            "--speed-m-s",
            "20",
            "--format",
            "json",
        ],
        &[
            "freqresp",
            "--points",
            "2000",
            "--fmin-hz",
            "0.1",
            "--fmax-hz",
            "20",
        ],
    ];
    for args in cases {
        // closed pipe: the reading end is dropped before the command writes
        let mut child = Command::new(bin())
            .args(args)
            .current_dir(repo_path(""))
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        drop(child.stdout.take());
        let out = child.wait_with_output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(0), "{args:?} | closed: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        // a full device
        if let Ok(full) = std::fs::OpenOptions::new().write(true).open("/dev/full") {
            let out = Command::new(bin())
                .args(args)
                .current_dir(repo_path(""))
                .stdout(full)
                .output()
                .unwrap();
            let err = String::from_utf8_lossy(&out.stderr);
            assert!(
                matches!(out.status.code(), Some(c) if c != 0 && c != 101),
                "{args:?} > /dev/full: {err}"
            );
            assert!(
                err.contains("No space left") && err.lines().count() == 1,
                "{args:?}: {err}"
            );
        }
    }
}

/// Endless inputs are refused at the size limit, not read forever (/dev/zero grew ~300 MB/s).
#[test]
fn an_endless_model_file_is_refused_at_the_limit() {
    for source in ["/dev/zero", "/dev/urandom"] {
        if !std::path::Path::new(source).exists() {
            continue;
        }
        let mut child = Command::new(bin())
            .args(["check", "--model", source])
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        let t0 = std::time::Instant::now();
        let status = loop {
            if let Some(s) = child.try_wait().unwrap() {
                break s;
            }
            if t0.elapsed().as_secs() > 30 {
                child.kill().unwrap();
                panic!("{source}: still reading after 30 s");
            }
            std::thread::sleep(std::time::Duration::from_millis(20));
        };
        let mut err = String::new();
        std::io::Read::read_to_string(&mut child.stderr.take().unwrap(), &mut err).unwrap();
        assert_eq!(status.code(), Some(2), "{source}: {err}");
        assert!(err.contains("more than 1048576 bytes"), "{source}: {err}");
    }
}

/// `--out` onto a symlink writes the link's target (the link stays a link); onto a FIFO it
/// writes into the pipe (the FIFO stays a FIFO). Before, both were replaced by a regular file
/// (so was a device node: `--out /dev/null` as root replaced /dev/null).
#[test]
fn out_onto_a_symlink_or_a_fifo_keeps_what_it_is() {
    use std::os::unix::fs::FileTypeExt;
    let dir = scratch_dir("cli-out-kinds");
    let target = dir.join("target.json");
    let link = dir.join("link.json");
    std::fs::write(&target, "old").unwrap();
    std::os::unix::fs::symlink(&target, &link).unwrap();
    let args = [
        "freqresp",
        "--points",
        "3",
        "--fmin-hz",
        "1",
        "--fmax-hz",
        "2",
        "--out",
    ];
    let mut with = args.to_vec();
    with.push(link.to_str().unwrap());
    ok_stdout(&with);
    assert!(std::fs::symlink_metadata(&link)
        .unwrap()
        .file_type()
        .is_symlink());
    let v: Value = serde_json::from_str(&std::fs::read_to_string(&target).unwrap()).unwrap();
    assert_eq!(v["freq_hz"].as_array().unwrap().len(), 3);
    let fifo = dir.join("pipe");
    if Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .is_ok_and(|s| s.success())
    {
        let reader = {
            let fifo = fifo.clone();
            std::thread::spawn(move || std::fs::read_to_string(fifo).unwrap())
        };
        let mut with = args.to_vec();
        with.push(fifo.to_str().unwrap());
        ok_stdout(&with);
        let text = reader.join().unwrap();
        assert!(text.contains("\"freq_hz\""), "{text}");
        assert!(std::fs::metadata(&fifo).unwrap().file_type().is_fifo());
    }
}

/// A full disk during `report`: exit 2 naming the file, and nothing left behind (the
/// half-written `.zhang2016.tmp-PID/` kept the disk full). Needs a small tmpfs, so root; the
/// test says when it cannot run.
#[test]
fn a_full_disk_during_report_leaves_nothing_behind() {
    let dir = scratch_dir("cli-full-disk");
    let mounted = Command::new("mount")
        .args([
            "-t",
            "tmpfs",
            "-o",
            "size=200k",
            "tmpfs",
            dir.to_str().unwrap(),
        ])
        .stderr(std::process::Stdio::null())
        .status()
        .is_ok_and(|s| s.success());
    if !mounted {
        eprintln!("skipped: cannot mount a small tmpfs here (not root)");
        return;
    }
    let out = run(&["report", "--out", dir.join("zhang2016").to_str().unwrap()]);
    let left: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    let _ = Command::new("umount").arg(&dir).status();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("No space left on device"), "{err}");
    assert!(left.is_empty(), "left behind: {left:?}");
}

/// Every option of every subcommand says what it is for in `--help` (`--format`,
/// `tf --design`, `rms --design`, `bode --input/--output` had no description), and defaults
/// print readably (`1e-8`, not `0.00000001`).
#[test]
fn every_option_has_a_description() {
    let subcommands = subcommands();
    assert!(subcommands.len() >= 10, "{subcommands:?}");
    for c in &subcommands {
        let help = ok_stdout(&[c.as_str(), "-h"]);
        let lines: Vec<&str> = help.lines().collect();
        for (i, line) in lines.iter().enumerate() {
            if !line.trim_start().starts_with('-') {
                continue;
            }
            // "  -x, --name <VALUE>  Description", or clap's long layout with the description
            // on the next, deeper-indented line
            let same_line = line
                .trim_start()
                .split("  ")
                .filter(|s| !s.trim().is_empty())
                .count()
                >= 2;
            let next_line = lines.get(i + 1).is_some_and(|n| {
                n.starts_with("          ")
                    && !n.trim().is_empty()
                    && !n.trim_start().starts_with('-')
            });
            assert!(
                same_line || next_line,
                "ridelab {c}: option without a description: {line}"
            );
        }
        assert!(
            !help.contains("0.00000001"),
            "ridelab {c}: unreadable default"
        );
    }
}

fn subcommands() -> Vec<String> {
    ok_stdout(&["--help"])
        .lines()
        .skip_while(|l| !l.starts_with("Commands:"))
        .skip(1)
        .take_while(|l| l.starts_with("  "))
        .filter_map(|l| l.split_whitespace().next().map(String::from))
        .filter(|c| c != "help")
        .collect()
}

/// A newcomer reads `--help`: metavars are words (`<FILE>`, `<HZ>`, not `<response_path>`), and
/// every subcommand ends with examples — each of which runs as printed (from a directory
/// with the repository's `data/`), so an example cannot rot.
#[test]
fn every_subcommand_shows_examples_that_run() {
    let dir = scratch_dir("cli-examples");
    let cmds = subcommands();
    assert!(cmds.contains(&"channels".to_string()), "{cmds:?}");
    for c in &cmds {
        let help = ok_stdout(&[c.as_str(), "--help"]);
        for line in help.lines().filter(|l| l.trim_start().starts_with("--")) {
            let Some(open) = line.find('<') else { continue };
            let name = &line[open + 1..open + line[open..].find('>').unwrap()];
            assert!(
                name.chars()
                    .all(|ch| ch.is_ascii_uppercase() || ch.is_ascii_digit() || "=/:".contains(ch)),
                "ridelab {c}: metavar <{name}> is not a word: {line}"
            );
        }
        let examples: Vec<&str> = help
            .lines()
            .skip_while(|l| *l != "Examples:")
            .skip(1)
            .filter_map(|l| l.trim().strip_prefix("ridelab "))
            .collect();
        assert!(!examples.is_empty(), "ridelab {c}: no examples in --help");
        for ex in examples {
            if c == "bench" {
                continue; // a timing run, minutes in a debug build; `cargo bench` covers it
            }
            let args: Vec<String> = ex
                .split_whitespace()
                // as a shell reads them: a quoted word ('a<=b') loses its quotes
                .map(|a| {
                    a.trim_matches('\'')
                        .replace("data/", &repo_path("data/").to_string_lossy())
                })
                .collect();
            let out = Command::new(bin())
                .args(&args)
                .current_dir(&dir)
                .output()
                .unwrap();
            assert!(
                out.status.success(),
                "example 'ridelab {ex}' failed: {}",
                String::from_utf8_lossy(&out.stderr)
            );
        }
    }
}

/// Errors point to the help of the subcommand that was run, and a wrong channel name to
/// `ridelab channels`, which lists them.
#[test]
fn errors_point_to_the_subcommands_help() {
    let out = run_cli(&["freqresp", "--points", "x"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.trim_end().ends_with("(see 'ridelab freqresp --help')"),
        "{err}"
    );
    let out = run_cli(&["rms", "--road", "C", "--speed-m-s", "0.1"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.trim_end().ends_with("(see 'ridelab rms --help')"),
        "{err}"
    );
    let out = run_cli(&["freqresp", "--freq-hz", "1", "--outputs", "nope"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("see 'ridelab channels'"), "{err}");
    // and `ridelab channels` lists exactly what the model has
    let listed = ok_stdout(&["channels", "--format", "json"]);
    let v: serde_json::Value = serde_json::from_str(&listed).unwrap();
    let sys = ridelab::Model::zhang2016().state_space(None).unwrap();
    let names = |k: &str| -> Vec<String> {
        v[k].as_array()
            .unwrap()
            .iter()
            .map(|c| c["name"].as_str().unwrap().to_string())
            .collect()
    };
    let want = |cs: &[ridelab::Channel]| -> Vec<String> {
        cs.iter().map(|c| c.name.to_string()).collect()
    };
    assert_eq!(names("inputs"), want(sys.inputs()));
    assert_eq!(names("outputs"), want(sys.outputs()));
    assert_eq!(names("states"), want(sys.states()));
    assert_eq!(v["outputs"][14]["unit"], "m/s^2");
}

/// A newcomer's `report --model my_half_car.json` from a checkout's root writes
/// `reports/my_half_car/`, never into the paper's `reports/zhang2016/`; pointed there with
/// --out it is refused (the directory holds another model's report) and only --force replaces it.
#[test]
fn a_model_files_report_never_replaces_another_models_report() {
    let dir = scratch_dir("cli-report-of");
    let paper = dir.join("reports/zhang2016");
    std::fs::create_dir_all(&paper).unwrap();
    for e in std::fs::read_dir(repo_path("reports/zhang2016")).unwrap() {
        let e = e.unwrap();
        std::fs::copy(e.path(), paper.join(e.file_name())).unwrap();
    }
    let before = contents(&paper);
    std::fs::copy(
        repo_path("data/thuan_half_car.json"),
        dir.join("my_half_car.json"),
    )
    .unwrap();
    let run = |args: &[&str]| {
        Command::new(bin())
            .args(args)
            .current_dir(&dir)
            .output()
            .unwrap()
    };
    let o = run(&["report", "--model", "my_half_car.json"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(dir.join("reports/my_half_car/index.html").exists());
    assert!(
        contents(&paper) == before,
        "the paper's report is untouched"
    );
    let o = run(&[
        "report",
        "--model",
        "my_half_car.json",
        "--out",
        "reports/zhang2016",
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("holds the report of") && err.contains("--force"),
        "{err}"
    );
    assert!(contents(&paper) == before, "nothing replaced on refusal");
    let o = run(&[
        "report",
        "--model",
        "my_half_car.json",
        "--out",
        "reports/zhang2016",
        "--force",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(contents(&paper) != before, "--force replaces it");
}
