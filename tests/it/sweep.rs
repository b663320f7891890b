//! `ridelab sweep` end to end: a design's row equals what the single-design commands say about
//! the same model file, shards concatenate to the unsharded output, invalid points are refused
//! or skipped as asked, and `ridelab bench` reports its contract keys.

use crate::common;

use serde_json::Value;

use common::{ok_stdout as ok, run_cli as ridelab, scratch_dir};

const VARY: &str = "half_car.front.damping_n_s_per_m=800:1200:3";

#[test]
fn a_sweep_row_equals_the_single_design_commands() {
    let dir = scratch_dir("sweep_single");
    let out = dir.join("s.jsonl");
    ok(&["sweep", "--vary", VARY, "--out", out.to_str().unwrap()]);
    let rows: Vec<Value> = std::fs::read_to_string(&out)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(rows.len(), 3);
    let row = &rows[1];
    assert_eq!(row["half_car.front.damping_n_s_per_m"], 1000.0);

    // The same design as a model file.
    let mut doc: Value =
        serde_json::from_str(include_str!("../../data/zhang2016_table1.json")).unwrap();
    doc["half_car"]["front"]["damping_n_s_per_m"] = 1000.0.into();
    let model = dir.join("variant.json");
    std::fs::write(&model, doc.to_string()).unwrap();
    let m = model.to_str().unwrap();

    let modes: Value =
        serde_json::from_str(&ok(&["modes", "--model", m, "--format", "json"])).unwrap();
    for (i, mode) in modes["modes"].as_array().unwrap().iter().enumerate() {
        let k = i + 1;
        assert_eq!(row[format!("mode{k}_kind")], mode["kind"]);
        let (a, b) = (
            row[format!("mode{k}_freq_hz")].as_f64().unwrap(),
            mode["natural_freq_hz"].as_f64().unwrap(),
        );
        assert!((a - b).abs() <= 1e-12 * b, "mode {k}: {a} vs {b}");
    }
    // The same road model by default in both (one track, the rear delayed), and the same
    // independent tracks when both are asked for them (a sweep's row once took independent
    // tracks while `rms` took one track: 0.9386 against 0.988 m/s² for the same car).
    let independent_out = dir.join("s_independent.jsonl");
    ok(&[
        "sweep",
        "--vary",
        VARY,
        "--independent-tracks",
        "--out",
        independent_out.to_str().unwrap(),
    ]);
    let independent_row: Value = serde_json::from_str(
        std::fs::read_to_string(&independent_out)
            .unwrap()
            .lines()
            .nth(1)
            .unwrap(),
    )
    .unwrap();
    for (row, extra, model_name) in [
        (row, &[][..], "one_track"),
        (
            &independent_row,
            &["--independent-tracks"][..],
            "independent",
        ),
    ] {
        assert_eq!(row["rms_road_model"], model_name);
        let mut args = vec![
            "rms",
            "--model",
            m,
            "--road",
            "C",
            "--speed-m-s",
            "20",
            "--format",
            "json",
        ];
        args.extend_from_slice(extra);
        let rms: Value = serde_json::from_str(&ok(&args)).unwrap();
        let mut compared = 0;
        for o in rms["outputs"].as_array().unwrap() {
            if let Some(v) = o["rms"].as_f64() {
                let got = row[format!("rms_{}", o["output"].as_str().unwrap())]
                    .as_f64()
                    .unwrap();
                // independent tracks: the sweep solves the Lyapunov equation in modal
                // coordinates, the command on the cascade's Schur form: equal to 1e-9
                // (tests/it/random_road.rs); one track: the same spectral route
                assert!(
                    (got - v).abs() <= 1e-9 * v,
                    "{model_name} {}: {got} vs {v}",
                    o["output"]
                );
                compared += 1;
            }
        }
        assert!(compared >= 10, "stationary outputs compared: {compared}");
        let wk = rms["comfort"]["body_accel_wk_rms_m_s2"].as_f64().unwrap();
        assert!((row["comfort_wk_rms_m_s2"].as_f64().unwrap() - wk).abs() <= 1e-9 * wk);
    }

    // Peaks: the largest |H| of `ridelab freqresp` on the same 400-point grid (reference LU path).
    let fr: Value = serde_json::from_str(&ok(&[
        "freqresp",
        "--model",
        m,
        "--inputs",
        "road_front",
        "--outputs",
        "pitch_accel,rear_travel",
        "--fmin-hz",
        "0.1",
        "--fmax-hz",
        "20",
        "--points",
        "400",
        "--path",
        "lu",
    ]))
    .unwrap();
    let freq: Vec<f64> = fr["freq_hz"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    for r in fr["responses"].as_array().unwrap() {
        let mags: Vec<f64> = r["re"]
            .as_array()
            .unwrap()
            .iter()
            .zip(r["im"].as_array().unwrap())
            .map(|(a, b)| a.as_f64().unwrap().hypot(b.as_f64().unwrap()))
            .collect();
        let k = (0..mags.len())
            .max_by(|&i, &j| mags[i].total_cmp(&mags[j]))
            .unwrap();
        let key = format!("peak_{}_per_road_front", r["output"].as_str().unwrap());
        let got = row[&key].as_f64().unwrap();
        assert!(
            (got - mags[k]).abs() <= 1e-9 * mags[k],
            "{key}: {got} vs {}",
            mags[k]
        );
        assert_eq!(row[format!("{key}_freq_hz")].as_f64().unwrap(), freq[k]);
    }
    assert!((row["coupling_coefficient_kg_m"].as_f64().unwrap() - 113.19708).abs() < 1e-4);
}

#[test]
fn shards_concatenate_to_the_unsharded_output() {
    let dir = scratch_dir("sweep_shards");
    for ext in ["csv", "jsonl"] {
        let whole = dir.join(format!("whole.{ext}"));
        let args = [
            "--vary",
            "half_car.rear.spring_stiffness_n_per_m=14000:20000:7",
            "--vary",
            "half_car.rear.damping_n_s_per_m=900:1100:2",
            "--metrics",
            "modes,peaks",
        ];
        let mut a = vec!["sweep"];
        a.extend(args);
        a.extend(["--out", whole.to_str().unwrap()]);
        ok(&a);
        let mut joined = String::new();
        for k in 1..=3 {
            let part = dir.join(format!("part{k}.{ext}"));
            let shard = format!("{k}/3");
            let mut a = vec!["sweep"];
            a.extend(args);
            a.extend(["--shard", shard.as_str(), "--out", part.to_str().unwrap()]);
            ok(&a);
            joined.push_str(&std::fs::read_to_string(&part).unwrap());
        }
        let whole = std::fs::read_to_string(&whole).unwrap();
        assert_eq!(joined, whole, "{ext}");
        let data_lines = whole.lines().count() - usize::from(ext == "csv");
        assert_eq!(data_lines, 14);
    }
}

#[test]
fn invalid_points_are_refused_or_skipped_as_asked() {
    let dir = scratch_dir("sweep_invalid");
    let out = dir.join("s.csv");
    let vary = "half_car.front.damping_n_s_per_m=-1000:2000:4"; // -1000, 0, 1000, 2000
    let refused = ridelab(&[
        "sweep",
        "--vary",
        vary,
        "--metrics",
        "modes",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(refused.status.code(), Some(2));
    let err = String::from_utf8_lossy(&refused.stderr);
    assert!(
        err.contains("design 0") && err.contains("-1000") && err.contains("must be >= 0"),
        "{err}"
    );
    assert!(!out.exists(), "nothing written on refusal");

    let skipped = ridelab(&[
        "sweep",
        "--vary",
        vary,
        "--metrics",
        "modes",
        "--skip-invalid",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(skipped.status.success());
    let err = String::from_utf8_lossy(&skipped.stderr);
    assert!(err.contains("skipped design 0"), "{err}");
    let text = std::fs::read_to_string(&out).unwrap();
    let idx: Vec<&str> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap())
        .collect();
    assert_eq!(idx, ["1", "2", "3"]);

    // Zero front damping is a valid file but has no stationary RMS: skipped with the reason.
    let rms = ridelab(&[
        "sweep",
        "--vary",
        "half_car.front.damping_n_s_per_m=0:1000:2",
        "--vary",
        "half_car.rear.damping_n_s_per_m=0:1000:2",
        "--metrics",
        "rms",
        "--skip-invalid",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(rms.status.success());
    assert!(String::from_utf8_lossy(&rms.stderr).contains("skipped design 0"));
}

#[test]
fn latin_hypercube_runs_repeat_and_bad_arguments_are_named() {
    let dir = scratch_dir("sweep_lhs");
    let (a, b) = (dir.join("a.jsonl"), dir.join("b.jsonl"));
    for p in [&a, &b] {
        ok(&[
            "sweep",
            "--samples",
            "12",
            "--seed",
            "5",
            "--metrics",
            "modes",
            "--vary",
            "half_car.body_mass_kg=500:650",
            "--vary",
            "half_car.pitch_inertia_kg_m2=600:900",
            "--out",
            p.to_str().unwrap(),
        ]);
    }
    assert_eq!(
        std::fs::read_to_string(&a).unwrap(),
        std::fs::read_to_string(&b).unwrap()
    );
    assert_eq!(std::fs::read_to_string(&a).unwrap().lines().count(), 12);

    let out = dir.join("x.csv");
    let o = out.to_str().unwrap();
    for (args, needle) in [
        (
            vec!["--vary", "half_car.nope=1:2:2", "--out", o],
            "half_car.nope",
        ),
        (
            vec!["--vary", "half_car.body_mass_kg=1:2:0", "--out", o],
            "count",
        ),
        (
            vec![
                "--vary",
                "half_car.body_mass_kg=1:2:2",
                "--shard",
                "4/3",
                "--out",
                o,
            ],
            "--shard",
        ),
        (
            vec!["--vary", "half_car.body_mass_kg=1:2:2", "--out", "x.txt"],
            ".csv or .jsonl",
        ),
        (
            vec![
                "--samples",
                "5",
                "--vary",
                "half_car.body_mass_kg=1:2:2",
                "--out",
                o,
            ],
            "KEY=lo:hi",
        ),
        (
            vec![
                "--vary",
                "half_car.body_mass_kg=1:2:2",
                "--metrics",
                "speed",
                "--out",
                o,
            ],
            "--metrics",
        ),
        (
            vec![
                "--samples",
                "0",
                "--vary",
                "half_car.body_mass_kg=1:2",
                "--out",
                o,
            ],
            "--samples",
        ),
        (
            vec![
                "--vary",
                "half_car.body_mass_kg=500:600:2",
                "--speed-m-s",
                "-1",
                "--out",
                o,
            ],
            "speed",
        ),
        (
            vec![
                "--vary",
                "half_car.body_mass_kg=500:600:2",
                "--fmin-hz",
                "30",
                "--out",
                o,
            ],
            "fmax_hz",
        ),
    ] {
        let mut a = vec!["sweep"];
        a.extend(args);
        let r = ridelab(&a);
        assert_eq!(r.status.code(), Some(2), "{a:?}");
        let err = String::from_utf8_lossy(&r.stderr);
        assert!(
            err.contains(needle) && !err.contains("panicked"),
            "{a:?}: {err}"
        );
        assert_eq!(err.trim().lines().count(), 1, "{a:?}: one line: {err}");
    }
    assert!(!out.exists());
}

#[test]
fn bench_refuses_zero_repeats() {
    let r = ridelab(&["bench", "--repeats", "0"]);
    assert_eq!(r.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&r.stderr).contains("--repeats"));
}

#[test]
fn bench_reports_its_contract_keys() {
    let out = ok(&[
        "bench",
        "--only",
        "quartercar",
        "--repeats",
        "1",
        "--format",
        "json",
    ]);
    let v: Value = serde_json::from_str(&out).unwrap();
    let w = &v["workloads"][0];
    assert_eq!(w["name"], "quartercar_freqresp_20000");
    for key in ["median_s", "per_s"] {
        let x = w[key].as_f64().unwrap();
        assert!(x.is_finite() && x > 0.0, "{key} = {x}");
    }
    assert!(
        (w["per_s"].as_f64().unwrap() * w["median_s"].as_f64().unwrap() - 20_000.0).abs() < 1e-6
    );
}
