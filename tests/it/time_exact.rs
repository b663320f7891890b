//! The exact time routes against independent ones: the block-streamed recurrence against a
//! plain per-step loop, the cubic hold against a closed-form sinusoidal response and its h⁴
//! convergence, the exact stepping of sampled and linear controllers against the Dormand–Prince
//! route, the streamed CLI output against the held response, and a sweep's time metrics against
//! single `simulate` runs.

use std::f64::consts::TAU;

use crate::common::{ok_stdout, scratch_dir};
use ridelab::lti::discretize::{discretize, Hold};
use ridelab::time::control::ControllerSpec;
use ridelab::time::controlled::ControlledVehicle;
use ridelab::time::ode::{Method, Tolerances};
use ridelab::time::scenario::{road_inputs, simulate, RearRoad, Suspension};
use ridelab::time::{simulate_linear, time_grid, RoadSignal};
use ridelab::Model;

fn row_major(m: &faer::Mat<f64>) -> Vec<f64> {
    (0..m.nrows())
        .flat_map(|i| (0..m.ncols()).map(move |j| m[(i, j)]))
        .collect()
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |m, x| m.max(x.abs()))
}

#[test]
fn block_stepping_equals_a_plain_loop_across_block_edges() {
    // The FOH recurrence written out per step (the route before blocks) against the streamed
    // one, over 2.5 blocks of a road with a jump, kinks and a random part: 1e-12 of each
    // output's peak (the two differ only in summation order).
    let model = Model::zhang2016();
    let sys = model.state_space(None).unwrap();
    let front = RoadSignal::parse("iso8608:class=C,speed_m_s=20,seed=4").unwrap();
    let rear = RoadSignal::Step {
        height_m: 0.01,
        start_s: 1.0,
        rise_s: 0.0,
    };
    let mut roads = vec![front, rear];
    for r in &mut roads {
        r.prepare(3.0).unwrap();
    }
    let t = time_grid(2.6, 0.001).unwrap();
    for hold in [Hold::First, Hold::Zero, Hold::Cubic] {
        let got = simulate_linear(&sys, &roads, &t, hold).unwrap();
        let d = discretize(sys.a(), sys.b(), 0.001, hold).unwrap();
        let (n, m) = (sys.n_states(), 2);
        let (phi, g) = (
            row_major(&d.phi),
            [&d.gamma0, &d.gamma1, &d.gamma2, &d.gamma3].map(row_major),
        );
        let (c, dd, e) = (row_major(sys.c()), row_major(sys.d()), row_major(sys.e()));
        let mut x = vec![0.0; n];
        for (k, &tk) in t.iter().enumerate() {
            let u: Vec<(f64, f64)> = roads.iter().map(|r| r.value_rate(tk)).collect();
            for (i, ch) in got.channels.iter().enumerate() {
                let y: f64 = (0..n).map(|s| c[i * n + s] * x[s]).sum::<f64>()
                    + (0..m)
                        .map(|j| dd[i * m + j] * u[j].0 + e[i * m + j] * u[j].1)
                        .sum::<f64>();
                let peak = max_abs(&got.values[i]).max(1e-300);
                assert!(
                    (got.values[i][k] - y).abs() <= 1e-12 * peak,
                    "{hold:?} {} at {k}",
                    ch.name
                );
            }
            let Some(&t1) = t.get(k + 1) else { break };
            let a: Vec<[f64; 4]> = roads
                .iter()
                .zip(&u)
                .map(|(r, u0)| hold.coefficients(0.001, *u0, r.value_rate_before(t1)))
                .collect();
            let mut next = vec![0.0; n];
            for i in 0..n {
                next[i] = (0..n).map(|s| phi[i * n + s] * x[s]).sum::<f64>();
                for (q, gq) in g.iter().enumerate().take(hold.order()) {
                    next[i] += (0..m).map(|j| gq[i * m + j] * a[j][q]).sum::<f64>();
                }
            }
            x = next;
        }
    }
}

#[test]
fn cubic_hold_is_exact_to_h4_on_a_sine_and_foh_to_h2() {
    // x' = −a x + b u, u = sin ωt from rest: x(t) = b/(a²+ω²)·(a sin ωt − ω cos ωt + ω e^{−at}).
    let (a, b, w) = (3.0, 2.0, TAU * 4.0);
    let sys = ridelab::lti::StateSpace::new(
        faer::mat![[-a]],
        faer::mat![[b]],
        faer::mat![[1.0]],
        faer::mat![[0.0]],
    )
    .unwrap()
    .with_inputs(["u"])
    .unwrap()
    .with_outputs(["y"])
    .unwrap();
    let road = RoadSignal::Sine {
        amp_m: 1.0,
        freq_hz: 4.0,
        phase_rad: 0.0,
        start_s: 0.0,
    };
    let exact =
        |t: f64| b / (a * a + w * w) * (a * (w * t).sin() - w * (w * t).cos() + w * (-a * t).exp());
    let err = |hold: Hold, dt: f64| {
        let t = time_grid(2.0, dt).unwrap();
        let r = simulate_linear(&sys, std::slice::from_ref(&road), &t, hold).unwrap();
        t.iter()
            .zip(&r.values[0])
            .map(|(t, y)| (y - exact(*t)).abs())
            .fold(0.0, f64::max)
    };
    let peak = b / (a * a + w * w).sqrt();
    // ωh = 0.025: cubic within (ωh)⁴/384·peak ≈ 1e-9·peak; FOH's (ωh)²/8 ≈ 8e-5
    assert!(
        err(Hold::Cubic, 0.001) < 2e-9 * peak,
        "{}",
        err(Hold::Cubic, 0.001)
    );
    assert!(err(Hold::First, 0.001) > 1e-5 * peak);
    // orders: halving h divides the error by ~16 (cubic) and ~4 (FOH)
    let r_cubic = err(Hold::Cubic, 0.004) / err(Hold::Cubic, 0.002);
    let r_foh = err(Hold::First, 0.004) / err(Hold::First, 0.002);
    assert!((12.0..20.0).contains(&r_cubic), "cubic ratio {r_cubic}");
    assert!((3.0..5.0).contains(&r_foh), "foh ratio {r_foh}");
}

fn dp(n: usize) -> Tolerances {
    Tolerances {
        rtol: 1e-11,
        atol: vec![1e-14; n],
        fixed_step_s: None,
        max_steps: 20_000_000,
        method: Method::DormandPrince,
    }
}

#[test]
fn sampled_and_linear_controllers_stepped_exactly_agree_with_the_integrator() {
    // Two sines (1.5 and 2.3 Hz): the cubic hold errs by (ωh)⁴/384 ≈ 2e-13 of the road, the
    // integrator at rtol 1e-11 by about 1e-10 of the response: 1e-8 of each channel's peak
    // leaves room, and a decision moved by one sample would miss it by orders of magnitude.
    // Then Zhang's pulse, whose exponential has (k h)⁴/384 = 2.5e-9 (k = γω₀ = 31 rad/s):
    // 1e-7 of peak.
    let model = Model::zhang2016();
    let sines = vec![
        RoadSignal::parse("sine:amp_m=0.025,freq_hz=1.5").unwrap(),
        RoadSignal::parse("sine:amp_m=0.02,freq_hz=2.3,phase_deg=40").unwrap(),
    ];
    let pulse = vec![
        RoadSignal::parse("sine:amp_m=0.025,freq_hz=1.5").unwrap(),
        RoadSignal::parse("pulse:start_s=0.3").unwrap(),
    ];
    let t = time_grid(3.0, 0.001).unwrap();
    for (spec, roads, rel) in [
        ("skyhook", &sines, 1e-8),
        ("groundhook:c_min=200,c_max=2500", &sines, 1e-8),
        ("hybrid:rule=on-off,alpha=0.3", &sines, 1e-8),
        ("skyhook:sample_hz=500", &sines, 1e-8),
        ("active-skyhook:c_sky=1800", &sines, 1e-8),
        ("skyhook", &pulse, 1e-7),
    ] {
        let spec_parsed = ControllerSpec::parse(spec).unwrap();
        let cv = ControlledVehicle::new(&model, &spec_parsed, roads.clone()).unwrap();
        let dt = 0.001;
        assert!(cv.exact_schedule(dt).is_ok(), "{spec}");
        let exact = cv.simulate_exact(&t).unwrap();
        let auto = cv.simulate(&t, None).unwrap();
        assert_eq!(auto.method, "exact_cubic_hold");
        let integrated = cv
            .simulate_integrated(&t, Some(dp(cv.plant().n_states())))
            .unwrap();
        assert_eq!(integrated.method, "dormand_prince");
        assert_eq!(
            exact.stats.controller_samples, integrated.stats.controller_samples,
            "{spec}"
        );
        let mut switched = false;
        for (c, ch) in exact.channels.iter().enumerate() {
            let peak = max_abs(&integrated.values[c]).max(1e-300);
            let worst = exact.values[c]
                .iter()
                .zip(&integrated.values[c])
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            assert!(
                worst <= rel * peak,
                "{spec} {}: {worst:e} of {peak:e}",
                ch.name
            );
            if ch.name.ends_with("damping_coefficient") {
                let v = &exact.values[c];
                switched |= v.iter().any(|x| *x != v[0]);
            }
        }
        if !spec.starts_with("active") {
            assert!(
                switched,
                "{spec}: the damper never switched, the test tests nothing"
            );
        }
    }
    // the nonlinear ones keep the integrator, and say why
    for spec in [
        "skyhook-continuous",
        "skyhook:sample_hz=0",
        "mr-semi-decoupled",
        "skyhook:sample_hz=300",
    ] {
        let cv =
            ControlledVehicle::new(&model, &ControllerSpec::parse(spec).unwrap(), pulse.clone())
                .unwrap();
        assert!(cv.exact_schedule(0.001).is_err(), "{spec}");
        assert!(cv
            .simulate_exact(&t)
            .unwrap_err()
            .to_string()
            .contains("no exact route"));
    }
}

#[test]
fn a_road_kink_between_samples_is_stepped_to_by_the_linear_route() {
    // A jump at 0.5004 s and a bump from 0.3337 s, on a 1 ms grid: the step is split at each
    // kink, so the run equals the same run on grids that step onto them (the jump on a 0.2 ms
    // grid exactly; the bump, smooth between its kinks, on a 1/16 ms grid to its cubic-hold
    // error (ωh)⁴/384 ≈ 1e-8 at ω = 2π·6.4 Hz). Without the split the jump is spread over a
    // step (measured: 2e-8 of the body displacement's peak, failing the 1e-11 here).
    let model = Model::zhang2016();
    let sys = model.state_space(None).unwrap();
    let jump = RoadSignal::Step {
        height_m: 0.02,
        start_s: 0.5004,
        rise_s: 0.0,
    };
    let bump =
        RoadSignal::parse("bump:height_m=0.03,length_m=1.7,speed_m_s=11,start_s=0.3337").unwrap();
    for (road, fine_dt, rel) in [(jump, 0.0002, 1e-11), (bump, 0.0000625, 1e-7)] {
        let roads = [road.clone(), RoadSignal::Flat];
        let coarse =
            simulate_linear(&sys, &roads, &time_grid(1.5, 0.001).unwrap(), Hold::Cubic).unwrap();
        let fine =
            simulate_linear(&sys, &roads, &time_grid(1.5, fine_dt).unwrap(), Hold::Cubic).unwrap();
        let every = (0.001 / fine_dt).round() as usize;
        for (c, ch) in coarse.channels.iter().enumerate() {
            let peak = max_abs(&fine.values[c]).max(1e-300);
            for k in 0..coarse.time_s.len() {
                let d = (coarse.values[c][k] - fine.values[c][every * k]).abs();
                assert!(d <= rel * peak, "{} at {k}: {d:e} of {peak:e}", ch.name);
            }
        }
    }
}

#[test]
fn a_road_kink_between_samples_sends_a_controller_to_the_integrator() {
    // a jump at 0.5004 s would be smeared over a step by any hold; the integrator stops there
    let model = Model::zhang2016();
    let spec = ControllerSpec::parse("skyhook").unwrap();
    let t = time_grid(1.0, 0.001).unwrap();
    for (start, method) in [(0.5, "exact_cubic_hold"), (0.5004, "dormand_prince")] {
        let road = RoadSignal::Step {
            height_m: 0.02,
            start_s: start,
            rise_s: 0.0,
        };
        let cv = ControlledVehicle::new(&model, &spec, vec![road, RoadSignal::Flat]).unwrap();
        assert_eq!(cv.exact_schedule_for(&t).is_ok(), start == 0.5);
        assert_eq!(cv.simulate(&t, None).unwrap().method, method);
    }
}

#[test]
fn output_faster_than_the_controller_steps_at_the_controller_rate() {
    // dt = 0.25 ms with a 1 kHz controller: decisions every 4 steps; the same run at dt = 1 ms
    // is the same trajectory sampled 4 times less often.
    let model = Model::zhang2016();
    let roads = road_inputs(
        &model,
        RoadSignal::parse("sine:amp_m=0.02,freq_hz=2").unwrap(),
        RearRoad::Flat,
    )
    .unwrap();
    let spec = Suspension::Controller(ControllerSpec::parse("skyhook").unwrap());
    let fine = simulate(
        &model,
        &spec,
        roads.clone(),
        &time_grid(1.0, 0.00025).unwrap(),
    )
    .unwrap();
    let coarse = simulate(&model, &spec, roads, &time_grid(1.0, 0.001).unwrap()).unwrap();
    let i = coarse.channel_index("body_accel").unwrap();
    let peak = max_abs(&coarse.values[i]);
    for k in 0..coarse.time_s.len() {
        assert!(
            (coarse.values[i][k] - fine.values[i][4 * k]).abs() <= 1e-9 * peak,
            "{k}"
        );
    }
}

#[test]
fn streamed_csv_equals_the_held_response() {
    // CLI CSV (streamed) against JSON (held) for a linear design and an exact controller, over
    // several blocks: the same numbers, each printed in shortest round-trip form.
    for extra in [vec![], vec!["--controller", "skyhook"]] {
        let mut args = vec![
            "simulate",
            "--road",
            "iso8608:class=D,seed=2",
            "--rear-road",
            "delayed",
            "--duration-s",
            "3",
            "--outputs",
            "body_accel,front_tyre_load,rear_travel",
        ];
        args.extend(extra.iter());
        let csv = ok_stdout(&args);
        let mut j = args.clone();
        j.extend(["--format", "json"]);
        let v: serde_json::Value = serde_json::from_str(&ok_stdout(&j)).unwrap();
        let lines: Vec<&str> = csv.lines().collect();
        assert_eq!(lines[0], "time_s,body_accel,front_tyre_load,rear_travel");
        assert_eq!(lines.len(), 3002);
        for (k, line) in lines[1..].iter().enumerate() {
            let cells: Vec<f64> = line.split(',').map(|c| c.parse().unwrap()).collect();
            let tj = v["time_s"][k].as_f64().unwrap();
            assert!((cells[0] - tj).abs() <= 2.0 * f64::EPSILON * tj);
            for (i, name) in ["body_accel", "front_tyre_load", "rear_travel"]
                .iter()
                .enumerate()
            {
                // serde_json's default parser is not correctly rounded (1 ulp); Rust's is
                let j = v["outputs"][name][k].as_f64().unwrap();
                assert!(
                    (cells[i + 1] - j).abs() <= 2.0 * f64::EPSILON * j.abs(),
                    "{name} {k}"
                );
            }
        }
    }
}

#[test]
fn sweep_time_metrics_equal_single_simulate_runs() {
    // Three skyhook tunings swept on a seeded road, against `simulate` with each c_max: the RMS
    // and peak over t ≥ settle from the CSV (same samples, so 1e-12 relative).
    let dir = scratch_dir("sweep-time");
    let out = dir.join("s.csv");
    let road = "iso8608:class=C,speed_m_s=20,seed=5";
    ok_stdout(&[
        "sweep",
        "--vary",
        "controller.c_max=1500:3500:3",
        "--metrics",
        "time",
        "--controller",
        "skyhook:c_min=250",
        "--time-road",
        road,
        "--settle-s",
        "0.5",
        "--duration-s",
        "2",
        "--time-outputs",
        "body_accel,front_travel",
        "--out",
        out.to_str().unwrap(),
    ]);
    let text = std::fs::read_to_string(&out).unwrap();
    let rows: Vec<Vec<String>> = text
        .lines()
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect();
    let head = &rows[0];
    let col = |name: &str| head.iter().position(|h| h.starts_with(name)).unwrap();
    assert_eq!(rows.len(), 4);
    for row in &rows[1..] {
        let c_max: f64 = row[col("controller.c_max")].parse().unwrap();
        let csv = ok_stdout(&[
            "simulate",
            "--road",
            road,
            "--rear-road",
            "delayed",
            "--duration-s",
            "2.5",
            "--controller",
            &format!("skyhook:c_min=250,c_max={c_max}"),
            "--outputs",
            "body_accel,front_travel",
        ]);
        let samples: Vec<Vec<f64>> = csv
            .lines()
            .skip(1)
            .map(|l| l.split(',').map(|c| c.parse().unwrap()).collect())
            .filter(|r: &Vec<f64>| r[0] >= 0.5 - 1e-9)
            .collect();
        for (i, name) in ["body_accel", "front_travel"].iter().enumerate() {
            let rms = (samples.iter().map(|r| r[i + 1] * r[i + 1]).sum::<f64>()
                / samples.len() as f64)
                .sqrt();
            let peak = samples.iter().map(|r| r[i + 1].abs()).fold(0.0, f64::max);
            let got_rms: f64 = row[col(&format!("time_rms_{name}"))].parse().unwrap();
            let got_peak: f64 = row[col(&format!("time_peak_{name}"))].parse().unwrap();
            assert!(
                (got_rms / rms - 1.0).abs() < 1e-12,
                "{name} rms {got_rms} vs {rms}"
            );
            assert!((got_peak / peak - 1.0).abs() < 1e-12, "{name} peak");
        }
    }
    // distinct tunings give distinct numbers (the key reached the controller)
    assert_ne!(
        rows[1][col("time_rms_body_accel")],
        rows[3][col("time_rms_body_accel")]
    );
}

#[test]
fn sweep_time_options_are_checked_before_any_work() {
    let dir = scratch_dir("sweep-time-bad");
    let out = dir.join("s.csv");
    let o = out.to_str().unwrap();
    for (args, want) in [
        (
            vec!["--vary", "controller.c_max=1:2:2", "--metrics", "time"],
            "needs --metrics time and --controller",
        ),
        (
            vec![
                "--vary",
                "controller.c_max=1:2:2",
                "--controller",
                "skyhook",
            ],
            "needs --metrics time",
        ),
        (
            vec![
                "--vary",
                "controller.wobble=1:2:2",
                "--metrics",
                "time",
                "--controller",
                "skyhook",
            ],
            "unknown key 'wobble'",
        ),
        (
            vec![
                "--vary",
                "half_car.front.damping_n_s_per_m=900:1000:2",
                "--metrics",
                "time",
                "--time-outputs",
                "nope",
            ],
            "nope",
        ),
        (
            vec![
                "--vary",
                "half_car.front.damping_n_s_per_m=900:1000:2",
                "--metrics",
                "time",
                "--time-road",
                "pulse",
            ],
            "no speed for the rear wheel",
        ),
        (
            vec![
                "--vary",
                "half_car.front.damping_n_s_per_m=900:1000:2",
                "--controller",
                "skyhook",
            ],
            "add --metrics time",
        ),
    ] {
        let mut full = vec!["sweep"];
        full.extend(args.iter());
        full.extend(["--out", o]);
        let r = crate::common::run_cli(&full);
        let err = String::from_utf8_lossy(&r.stderr);
        assert_eq!(r.status.code(), Some(2), "{full:?}: {err}");
        assert!(err.contains(want), "{full:?}: {err}");
        assert!(!out.exists());
    }
}

/// A sweep's time row says where a measured wheel would leave the road, at the instant the
/// run's own data say (the first sample whose total tyre load is below zero), and says nothing
/// on a road that keeps every wheel down.
#[test]
fn sweep_time_rows_flag_a_wheel_leaving_the_road() {
    let dir = scratch_dir("sweep-lift-off");
    for (road, lifts) in [
        (
            "bump:height_m=0.15,length_m=0.3,speed_m_s=15,start_s=0.5",
            true,
        ),
        (
            "bump:height_m=0.005,length_m=0.5,speed_m_s=10,start_s=0.5",
            false,
        ),
    ] {
        let out = dir.join(format!("s{lifts}.csv"));
        ok_stdout(&[
            "sweep",
            "--vary",
            "half_car.body_mass_kg=575:600:2",
            "--metrics",
            "time",
            "--time-road",
            road,
            "--time-rear-road",
            "flat",
            "--settle-s",
            "0",
            "--duration-s",
            "3",
            "--time-outputs",
            "front_tyre_load,rear_tyre_load",
            "--out",
            out.to_str().unwrap(),
        ]);
        let text = std::fs::read_to_string(&out).unwrap();
        let rows: Vec<Vec<String>> = text
            .lines()
            .map(|l| l.split(',').map(str::to_string).collect())
            .collect();
        let col = |name: &str| rows[0].iter().position(|h| h.starts_with(name)).unwrap();
        let count: usize = rows[1][col("time_lift_off_tyres")].parse().unwrap();
        let first = &rows[1][col("time_first_lift_off_s")];
        // the same run by simulate: its JSON says which wheel lifts and when
        let json = ok_stdout(&[
            "simulate",
            "--road",
            road,
            "--rear-road",
            "flat",
            "--duration-s",
            "3",
            "--outputs",
            "front_tyre_load,rear_tyre_load",
            "--format",
            "json",
        ]);
        let v: serde_json::Value = serde_json::from_str(&json).unwrap();
        let lifted = v["lift_off"].as_array().unwrap();
        assert_eq!(count, lifted.len(), "{road}");
        assert_eq!(lifts, count > 0, "{road}");
        if lifts {
            let t = lifted
                .iter()
                .map(|l| l["first_time_s"].as_f64().unwrap())
                .fold(f64::INFINITY, f64::min);
            assert_eq!(first.parse::<f64>().unwrap(), t, "{road}");
        } else {
            assert!(first.is_empty(), "{road}: {first}");
        }
    }
}
