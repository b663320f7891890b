//! `ridelab simulate` as a user runs it: the CSV and JSON contracts, the plot, the rear road,
//! controllers, and bad input refused with exit code 2, one line naming the option, nothing written.

use crate::common;

use common::*;
use serde_json::Value;

#[test]
fn csv_header_is_time_then_the_named_outputs() {
    let out = ok_stdout(&[
        "simulate",
        "--road",
        "pulse",
        "--duration-s",
        "2",
        "--dt-s",
        "0.01",
        "--outputs",
        "body_accel,pitch_accel,front_travel",
    ]);
    let mut lines = out.lines();
    assert_eq!(
        lines.next(),
        Some("time_s,body_accel,pitch_accel,front_travel")
    );
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 201);
    assert_eq!(rows[0], vec![0.0, 0.0, 0.0, 0.0]);
    assert!((rows[200][0] - 2.0).abs() < 1e-12);
    // The pulse moves the body: a non-trivial response that decays.
    let peak = rows.iter().map(|r| r[1].abs()).fold(0.0, f64::max);
    assert!(peak > 0.5 && rows[200][1].abs() < 0.1 * peak, "peak {peak}");
}

#[test]
fn json_has_time_and_outputs_keys_and_agrees_with_csv() {
    let args = [
        "simulate",
        "--road",
        "sine:amp_m=0.025,freq_hz=1.5",
        "--duration-s",
        "1",
        "--dt-s",
        "0.005",
        "--outputs",
        "body_accel,rear_travel",
    ];
    let csv = ok_stdout(&args);
    let mut json_args = args.to_vec();
    json_args.extend(["--format", "json"]);
    let v: Value = serde_json::from_str(&ok_stdout(&json_args)).unwrap();
    let t = v["time_s"].as_array().unwrap();
    let a = v["outputs"]["body_accel"].as_array().unwrap();
    assert_eq!(t.len(), 201);
    assert_eq!(a.len(), 201);
    assert_eq!(v["units"]["body_accel"], "m/s^2");
    assert_eq!(v["method"], "exact_cubic_hold");
    assert_eq!(v["design"], "coupled");
    let row: Vec<f64> = csv
        .lines()
        .nth(101)
        .unwrap()
        .split(',')
        .map(|x| x.parse().unwrap())
        .collect();
    assert_eq!(row[0], t[100].as_f64().unwrap());
    assert_eq!(row[1], a[100].as_f64().unwrap());
}

#[test]
fn delayed_rear_road_is_the_front_road_wheelbase_over_speed_later() {
    let run = |rear: &str| -> Value {
        serde_json::from_str(&ok_stdout(&[
            "simulate",
            "--road",
            "bump:height_m=0.05,length_m=0.5,speed_m_s=10",
            "--rear-road",
            rear,
            "--duration-s",
            "1",
            "--dt-s",
            "0.002",
            "--outputs",
            "front_tyre_deflection,rear_tyre_deflection,rear_wheel_disp",
            "--format",
            "json",
        ]))
        .unwrap()
    };
    let v = run("delayed");
    // The same run with the rear bump given explicitly at wheelbase/speed = 2.74/10 = 0.274 s
    // must agree sample for sample: a delay off by one sample (2 ms) moves the rear tyre
    // deflection by 20 % of its peak here (measured).
    let w = run("bump:height_m=0.05,length_m=0.5,speed_m_s=10,start_s=0.274");
    for name in [
        "front_tyre_deflection",
        "rear_tyre_deflection",
        "rear_wheel_disp",
    ] {
        let series = |r: &Value| -> Vec<f64> {
            r["outputs"][name]
                .as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_f64().unwrap())
                .collect()
        };
        let (a, b) = (series(&v), series(&w));
        assert_eq!(a.len(), b.len());
        let peak = b.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        assert!(peak > 1e-3, "{name} moves");
        for (k, (x, y)) in a.iter().zip(&b).enumerate() {
            assert!(
                (x - y).abs() <= 1e-9 * peak,
                "{name} sample {k}: delayed {x} vs explicit {y}"
            );
        }
    }
    let e = run_cli(&[
        "simulate",
        "--road",
        "pulse",
        "--rear-road",
        "delayed",
        "--duration-s",
        "1",
    ]);
    assert_eq!(e.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&e.stderr).contains("needs a speed"));
    ok_stdout(&[
        "simulate",
        "--road",
        "pulse",
        "--rear-road",
        "delayed",
        "--speed-m-s",
        "15",
        "--duration-s",
        "0.5",
        "--outputs",
        "body_accel",
    ]);
}

#[test]
fn controllers_run_from_the_command_line_and_write_a_plot() {
    let dir = scratch_dir("simulate-plot");
    let svg = dir.join("mr.svg");
    let out = ok_stdout(&[
        "simulate",
        "--controller",
        "mr-semi-decoupled",
        "--road",
        "pulse",
        "--duration-s",
        "1",
        "--outputs",
        "body_accel,front_wheel_damper_force,front_mr_voltage",
        "--format",
        "json",
        "--plot",
        svg.to_str().unwrap(),
    ]);
    let v: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["method"], "dormand_prince");
    assert_eq!(v["controller"]["kind"], "mr_semi_decoupled");
    assert!(v["solver_stats"]["accepted_steps"].as_u64().unwrap() > 100);
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.starts_with("<svg") && text.contains("front_mr_voltage"));
    // A quarter car with a semi-active damper.
    let q = ok_stdout(&[
        "simulate",
        "--model",
        "data/patil2012_lab_rig.json",
        "--controller",
        "skyhook-continuous:c_sky=400,c_min=50,c_max=600",
        "--road",
        "sine:amp_m=0.03,freq_hz=3",
        "--duration-s",
        "0.5",
        "--outputs",
        "body_accel,damping_coefficient",
    ]);
    assert!(q.starts_with("time_s,body_accel,damping_coefficient\n"));
}

#[test]
fn bad_input_is_refused_with_exit_2_and_nothing_written() {
    let dir = scratch_dir("simulate-bad");
    let out = dir.join("out.csv");
    let plot = dir.join("p.svg");
    let o = out.to_str().unwrap();
    let p = plot.to_str().unwrap();
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (
            vec!["--road", "pulse", "--duration-s", "-1"],
            "--duration-s = -1",
        ),
        (
            vec!["--road", "pulse", "--duration-s", "0.5", "--dt-s", "1"],
            "must not exceed --duration-s",
        ),
        (
            vec!["--road", "pulse", "--duration-s", "1", "--dt-s", "0"],
            "--dt-s = 0",
        ),
        (
            vec![
                "--road",
                "pulse",
                "--duration-s",
                "1",
                "--controller",
                "fuzzy",
            ],
            "unknown controller 'fuzzy'",
        ),
        (
            vec!["--road", "wobble", "--duration-s", "1"],
            "unknown road kind 'wobble'",
        ),
        (
            vec!["--road", "sine:amp_m=0.01", "--duration-s", "1"],
            "needs freq_hz",
        ),
        (
            vec![
                "--road",
                "pulse",
                "--duration-s",
                "1",
                "--outputs",
                "body_acel",
            ],
            "unknown output 'body_acel'",
        ),
        (
            vec!["--road", "pulse", "--duration-s", "1", "--design", "fancy"],
            "unknown design 'fancy'",
        ),
        (
            vec![
                "--model",
                "data/patil2012_lab_rig.json",
                "--road",
                "pulse",
                "--rear-road",
                "pulse",
                "--duration-s",
                "1",
            ],
            "a quarter car has one wheel",
        ),
        (
            vec!["--road", "pulse", "--duration-s", "1", "--plot", "x.png"],
            "must name a .svg file",
        ),
        (
            vec![
                "--road",
                "pulse",
                "--duration-s",
                "1",
                "--design",
                "coupled",
                "--controller",
                "skyhook",
            ],
            "cannot be used with",
        ),
        (
            vec![
                "--road",
                "pulse",
                "--duration-s",
                "1",
                "--rear-road",
                "delayed",
                "--speed-m-s",
                "-3",
            ],
            "speed",
        ),
        (
            vec![
                "--road",
                "pulse",
                "--duration-s",
                "1",
                "--controller",
                "skyhook:c_min=9000",
            ],
            "must not exceed c_max",
        ),
    ];
    for (args, want) in cases {
        let mut full = vec!["simulate"];
        full.extend(&args);
        full.extend(["--out", o, "--plot", p]);
        // The last --plot wins in clap, so the .png case keeps its own value.
        if args.contains(&"x.png") {
            full.truncate(full.len() - 2);
        }
        let r = run_cli(&full);
        let err = String::from_utf8_lossy(&r.stderr);
        assert_eq!(r.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(want), "{args:?}: {err}");
        assert_eq!(
            err.trim().lines().count(),
            1,
            "{args:?}: one line, got {err}"
        );
        assert!(!err.contains("panicked"));
        assert!(!out.exists() && !plot.exists(), "{args:?} wrote output");
    }
}

#[test]
fn equivalent_of_a_linear_design_is_its_frequency_response() {
    // The harmonic test on a linear design must give |H| (transient left after 6 s: < 3e-4).
    let out = ok_stdout(&[
        "equivalent",
        "--design",
        "coupled",
        "--outputs",
        "body_disp,rear_travel",
        "--freq-hz",
        "1,4,9.3",
        "--settle-s",
        "6",
        "--format",
        "json",
    ]);
    let v: Value = serde_json::from_str(&out).unwrap();
    for (k, curve) in v["equivalent"]["curves"]
        .as_array()
        .unwrap()
        .iter()
        .enumerate()
    {
        let lin = v["linear_magnitude"][k]["values"].as_array().unwrap();
        for (i, f) in curve["fundamental"].as_array().unwrap().iter().enumerate() {
            let (got, want) = (f.as_f64().unwrap(), lin[i].as_f64().unwrap());
            assert!(
                (got - want).abs() <= 2e-3 * want,
                "{}: {got} vs {want}",
                curve["output"]
            );
        }
    }
    let csv = ok_stdout(&[
        "equivalent",
        "--controller",
        "skyhook",
        "--points",
        "3",
        "--format",
        "csv",
    ]);
    assert!(csv.starts_with(
        "freq_hz,body_disp_fundamental,body_disp_peak,body_disp_rms,body_disp_linear,settle_s,measured_s,converged,transient_estimate\n"
    ));
    assert_eq!(csv.lines().count(), 4);
    // every row says how it settled: a converged skyhook run, its estimate within 1e-3
    for row in csv.lines().skip(1) {
        let cells: Vec<&str> = row.split(',').collect();
        assert_eq!(cells.len(), 9, "{row}");
        let settle: f64 = cells[5].parse().unwrap();
        assert!(settle > 0.0, "{row}");
        let estimate: f64 = cells[8].parse().unwrap();
        assert!(
            cells[7] == "true" && estimate <= 1e-3 || cells[7] == "false",
            "{row}"
        );
    }
    for (args, want) in [
        (vec!["equivalent", "--amp-m", "0"], "--amp-m = 0"),
        (vec!["equivalent", "--freq-hz", "0,1"], "frequencies > 0"),
        (
            vec!["equivalent", "--outputs", "nope"],
            "unknown output 'nope'",
        ),
        (
            vec!["equivalent", "--input", "road_middle"],
            "unknown input 'road_middle'",
        ),
    ] {
        let r = run_cli(&args);
        let err = String::from_utf8_lossy(&r.stderr);
        assert_eq!(r.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(want), "{args:?}: {err}");
    }
}

#[test]
fn a_plot_reaches_the_end_of_the_run_unless_told_where_to_stop() {
    let dir = scratch_dir("simulate-plot-end");
    let plot = |name: &str, extra: &[&str]| {
        let svg = dir.join(name);
        let mut args = vec![
            "simulate",
            "--road",
            "bump:height_m=0.05,length_m=0.5,speed_m_s=10",
            "--duration-s",
            "3",
            "--outputs",
            "body_disp,front_travel",
            "--out",
        ];
        let csv = dir.join(format!("{name}.csv"));
        args.push(csv.to_str().unwrap());
        args.extend(["--plot", svg.to_str().unwrap()]);
        args.extend(extra);
        ok_stdout(&args);
        std::fs::read_to_string(&svg).unwrap()
    };
    let whole = plot("whole.svg", &[]);
    assert!(!whole.contains("s run)"), "the whole run needs no note");
    let settled = plot("settled.svg", &["--plot-until-s", "settled"]);
    assert!(
        settled.contains("of the 3 s run)"),
        "the title says where the axis stops"
    );
    let at = plot("at.svg", &["--plot-until-s", "1.2"]);
    assert!(at.contains("(the first 1.2 s of the 3 s run)"));
    for bad in ["0", "-1", "soon", "NaN"] {
        let out = run_cli(&[
            "simulate",
            "--road",
            "pulse",
            "--duration-s",
            "1",
            "--plot",
            dir.join("bad.svg").to_str().unwrap(),
            &format!("--plot-until-s={bad}"),
        ]);
        assert_eq!(out.status.code(), Some(2), "{bad}");
        assert!(
            String::from_utf8_lossy(&out.stderr).contains("--plot-until-s"),
            "{bad}"
        );
        assert!(!dir.join("bad.svg").exists());
    }
}

/// A linear tyre pulls on the road; where its total load would go below zero, the run says so
/// (stderr for every format, and a `lift_off` list in JSON) instead of passing the numbers off
/// as the car's.
#[test]
fn a_linear_run_says_where_a_wheel_would_leave_the_road() {
    let tall = "bump:height_m=0.15,length_m=0.3,speed_m_s=15,start_s=0.5";
    let run = |road: &str, format: &str| {
        let out = run_cli(&[
            "simulate",
            "--road",
            road,
            "--duration-s",
            "3",
            "--format",
            format,
        ]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        (
            String::from_utf8(out.stdout).unwrap(),
            String::from_utf8_lossy(&out.stderr).into_owned(),
        )
    };
    let (json, err) = run(tall, "json");
    let v: Value = serde_json::from_str(&json).unwrap();
    let lifted = v["lift_off"].as_array().unwrap();
    let front = lifted
        .iter()
        .find(|l| l["output"] == "front_tyre_load")
        .expect("the front wheel lifts");
    // the same instant from the data: the first sample whose total load is below zero
    let t: Vec<f64> = v["time_s"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    let load: Vec<f64> = v["outputs"]["front_tyre_load"]
        .as_array()
        .expect("front_tyre_load is an output")
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    let k = load
        .iter()
        .position(|x| *x < -front["static_load_n"].as_f64().unwrap())
        .unwrap();
    assert_eq!(front["first_time_s"].as_f64().unwrap(), t[k]);
    assert!(
        err.contains("warning: front_tyre_load") && err.contains("would leave the road"),
        "{err}"
    );
    let (_, err) = run(tall, "csv");
    assert!(
        err.contains("would leave the road"),
        "csv runs warn too: {err}"
    );
    let (json, err) = run(
        "bump:height_m=0.005,length_m=0.5,speed_m_s=10,start_s=0.5",
        "json",
    );
    let v: Value = serde_json::from_str(&json).unwrap();
    assert_eq!(v["lift_off"], serde_json::json!([]));
    assert!(!err.contains("warning"), "{err}");
}
