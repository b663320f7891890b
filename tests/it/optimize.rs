//! `optimize` on problems with a known answer: the quarter car's comfort-optimal damping (closed
//! form, on random quarter cars), an optimum that sits on a constraint (found by bisection on
//! the RMS route), an infeasible problem, Table 1 against a grid over the same box, and the
//! command line's `best.json` reproducing in `rms`.

use crate::common;

use common::*;
use ridelab::analysis::random_response::{RoadExcitation, RoadModel};
use ridelab::analysis::ride::{rms, Method};
use ridelab::model::variation::ModelTemplate;
use ridelab::optimize::{optimize, Bound, Constraint, Problem, Status};
use ridelab::road::{RoadClass, RoadSpectrum};
use ridelab::sweep::{MetricOptions, MetricSet, Sweep};
use ridelab::Model;

const RMS_ONLY: MetricSet = MetricSet {
    modes: false,
    peaks: false,
    rms: true,
    coupling: false,
};

fn quarter_car(ms: f64, mu: f64, ks: f64, c: f64, kt: f64) -> Model {
    Model::from_json_str(
        &format!(
            r#"{{"name": "q", "quarter_car": {{"sprung_mass_kg": {ms}, "unsprung_mass_kg": {mu},
            "spring_stiffness_n_per_m": {ks}, "damping_n_s_per_m": {c}, "tyre_stiffness_n_per_m": {kt}}}}}"#
        ),
        "q.json",
    )
    .unwrap()
}

fn problem(
    model: &Model,
    bounds: Vec<Bound>,
    minimize: &str,
    subject_to: Vec<Constraint>,
) -> Problem {
    Problem {
        sweep: Sweep {
            template: ModelTemplate::new(model, "test model"),
            keys: bounds.iter().map(|b| b.key.clone()).collect(),
            points: vec![],
            design: None,
            options: MetricOptions {
                metrics: RMS_ONLY,
                freq_hz: vec![1.0],
                road: RoadSpectrum::iso8608(RoadClass::C),
                speed_m_s: 20.0,
                road_model: RoadModel::default(),
                time: None,
            },
        },
        bounds,
        minimize: minimize.into(),
        subject_to,
        starts: 2,
        max_evaluations: 300,
        seed: 1,
        tolerance: 1e-4,
    }
}

fn damping(lo: f64, hi: f64) -> Vec<Bound> {
    vec![Bound {
        key: "quarter_car.damping_n_s_per_m".into(),
        lo,
        hi,
    }]
}

/// Under white road velocity (ISO 8608, waviness 2) the body acceleration variance of a quarter
/// car without tyre damping is α c + β / c, least at c* = k_s √((m_s + m_u)/k_t).
#[test]
fn the_quarter_cars_comfort_optimal_damping_is_the_closed_form() {
    let mut rng = 0x5eed_u64;
    let mut next = || {
        rng = rng
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (rng >> 11) as f64 / (1u64 << 53) as f64
    };
    // Table 1's front corner, then random ones: light and heavy, soft and stiff
    let mut cars = vec![(285.4, 60.0, 16812.0, 190000.0)];
    for _ in 0..3 {
        let ms = 50.0 * 40f64.powf(next());
        let mu = ms * (0.05 + 0.25 * next());
        let ks = ms * (2.0 * std::f64::consts::PI * (0.8 + 1.5 * next())).powi(2);
        let kt = ks * (5.0 + 15.0 * next());
        cars.push((ms, mu, ks, kt));
    }
    for (ms, mu, ks, kt) in cars {
        let c_star = ks * ((ms + mu) / kt).sqrt();
        let model = quarter_car(ms, mu, ks, 0.5 * c_star, kt);
        let p = problem(
            &model,
            damping(0.2 * c_star, 5.0 * c_star),
            "rms_body_accel",
            vec![],
        );
        let r = optimize(&p, &|_, _| {}).unwrap();
        assert_eq!(r.status, Status::Confirmed, "{ms} {mu} {ks} {kt}");
        let c = r.best.values[0];
        assert!(
            (c / c_star - 1.0).abs() < 1e-3,
            "m_s {ms}, m_u {mu}, k_s {ks}, k_t {kt}: {c} against c* = {c_star}"
        );
        // the optimum is better than the model's own design (half of c*)
        assert!(r.best.objective.unwrap() < r.start.objective.unwrap());
    }
}

/// Less damping is more comfortable and more travel: bounding the travel below what c* gives
/// puts the optimum on the bound, at the damping whose travel equals it (by bisection on the
/// exact route).
#[test]
fn an_optimum_on_a_constraint_sits_where_the_constraint_is_met_exactly() {
    let model = quarter_car(285.4, 60.0, 16812.0, 1000.0, 190000.0);
    let travel_at = |c: f64| {
        let m = quarter_car(285.4, 60.0, 16812.0, c, 190000.0);
        let sys = m.state_space(None).unwrap();
        let exc = RoadExcitation::for_model(
            &m,
            RoadSpectrum::iso8608(RoadClass::C),
            20.0,
            RoadModel::default(),
        )
        .unwrap();
        rms(&m, &sys, &exc, Method::Lyapunov, 1e-10)
            .unwrap()
            .rms("travel")
            .unwrap()
    };
    let limit = 0.8 * travel_at(716.8);
    let (mut lo, mut hi) = (716.8, 20000.0);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if travel_at(mid) > limit {
            lo = mid
        } else {
            hi = mid
        }
    }
    let want = 0.5 * (lo + hi);
    let p = problem(
        &model,
        damping(200.0, 5000.0),
        "rms_body_accel",
        vec![Constraint::parse(&format!("rms_travel<={limit}")).unwrap()],
    );
    let r = optimize(&p, &|_, _| {}).unwrap();
    assert_eq!(r.status, Status::Confirmed);
    assert!(r.active[0], "the travel bound is active");
    let c = r.best.values[0];
    assert!((c / want - 1.0).abs() < 1e-3, "{c} against {want}");
    assert!(r.best.constrained[0].unwrap() <= limit * (1.0 + 1e-6));
}

#[test]
fn an_infeasible_problem_says_so_with_the_least_violating_design() {
    let model = quarter_car(285.4, 60.0, 16812.0, 1000.0, 190000.0);
    // travel falls with damping; at 5000 N s/m it is still far above 1 mm
    let p = problem(
        &model,
        damping(200.0, 5000.0),
        "rms_body_accel",
        vec![Constraint::parse("rms_travel<=0.001").unwrap()],
    );
    let r = optimize(&p, &|_, _| {}).unwrap();
    assert_eq!(r.status, Status::Infeasible);
    assert!(!r.best.feasible() && r.best.violation > 0.0);
    // the least violating design is the stiffest damper the box allows
    assert!(r.best.values[0] > 4900.0, "{:?}", r.best.values);
}

#[test]
fn a_metric_the_sweep_has_not_is_refused_with_the_list() {
    let model = quarter_car(285.4, 60.0, 16812.0, 1000.0, 190000.0);
    let p = problem(&model, damping(200.0, 5000.0), "rms_nothing", vec![]);
    let e = optimize(&p, &|_, _| {}).unwrap_err().to_string();
    assert!(
        e.contains("rms_nothing") && e.contains("rms_body_accel"),
        "{e}"
    );
    let p = problem(&model, damping(5000.0, 200.0), "rms_body_accel", vec![]);
    assert!(optimize(&p, &|_, _| {}).is_err(), "an empty box");
}

/// Table 1 (front and rear damping, comfort subject to today's RMS travels): the optimum found
/// is at least as good as every feasible design of a grid over the same box, and the model file
/// it writes gives, in `rms`, the numbers the optimum reported.
#[test]
fn table_1s_optimum_beats_a_grid_and_reproduces_in_rms() {
    let dir = scratch_dir("optimize-cli");
    let best = dir.join("best.json");
    let (front, rear) = (0.011325, 0.014633);
    let out = ok_stdout(&[
        "optimize",
        "--vary",
        "half_car.front.damping_n_s_per_m=500:3000",
        "--vary",
        "half_car.rear.damping_n_s_per_m=500:3000",
        "--minimize",
        "comfort_combined_m_s2",
        "--subject-to",
        &format!("rms_front_travel<={front}"),
        "--subject-to",
        &format!("rms_rear_travel<={rear}"),
        "--format",
        "json",
        "--out",
        best.to_str().unwrap(),
    ]);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["status"], "confirmed", "{v}");
    let f_opt = v["best"]["objective"].as_f64().unwrap();
    let x = v["best"]["values"].as_array().unwrap();
    // a 10 x 10 grid over the same box, by sweep
    let grid = dir.join("grid.csv");
    ok_stdout(&[
        "sweep",
        "--vary",
        "half_car.front.damping_n_s_per_m=500:3000:10",
        "--vary",
        "half_car.rear.damping_n_s_per_m=500:3000:10",
        "--metrics",
        "rms",
        "--out",
        grid.to_str().unwrap(),
    ]);
    let text = std::fs::read_to_string(&grid).unwrap();
    let rows: Vec<Vec<&str>> = text.lines().map(|l| l.split(',').collect()).collect();
    let col = |n: &str| {
        rows[0]
            .iter()
            .position(|h| h.split(' ').next() == Some(n))
            .unwrap()
    };
    let (cf, ft, rt) = (
        col("comfort_combined_m_s2"),
        col("rms_front_travel"),
        col("rms_rear_travel"),
    );
    let mut feasible = 0;
    for r in &rows[1..] {
        let get = |i: usize| r[i].parse::<f64>().unwrap();
        if get(ft) <= front && get(rt) <= rear {
            feasible += 1;
            assert!(
                f_opt <= get(cf) * (1.0 + 1e-9),
                "grid point {r:?} beats {f_opt}"
            );
        }
    }
    assert!(feasible > 0, "the grid has feasible designs to compare");
    // best.json is a model file with the optimum in it, and rms reads the same comfort
    let m = Model::from_file(&best).unwrap();
    let ridelab::Vehicle::HalfCar(h) = &m.vehicle else {
        panic!("a half car")
    };
    assert_eq!(h.front.damping_n_s_per_m, x[0].as_f64().unwrap());
    assert_eq!(h.rear.damping_n_s_per_m, x[1].as_f64().unwrap());
    let rms_out = ok_stdout(&[
        "rms",
        "--model",
        best.to_str().unwrap(),
        "--road",
        "C",
        "--speed-m-s",
        "20",
        "--format",
        "json",
    ]);
    let r: serde_json::Value = serde_json::from_str(&rms_out).unwrap();
    let av = r["comfort"]["combined_m_s2"].as_f64().unwrap();
    assert!(
        (av / f_opt - 1.0).abs() < 1e-12,
        "rms {av} vs optimize {f_opt}"
    );
}

#[test]
fn bad_optimize_arguments_exit_2_naming_the_flag() {
    for (args, want) in [
        (
            vec![
                "--vary",
                "half_car.front.damping_n_s_per_m=3000:500",
                "--minimize",
                "rms_body_accel",
            ],
            "LO < HI",
        ),
        (
            vec![
                "--vary",
                "half_car.nope=1:2",
                "--minimize",
                "rms_body_accel",
            ],
            "half_car.nope",
        ),
        (
            vec![
                "--vary",
                "half_car.front.damping_n_s_per_m=500:3000",
                "--minimize",
                "rms_body_accel",
                "--subject-to",
                "rms_front_travel<0.01",
            ],
            "METRIC<=VALUE",
        ),
        (
            vec![
                "--vary",
                "half_car.front.damping_n_s_per_m=500:3000",
                "--minimize",
                "rms_body_accel",
                "--out",
                "best.txt",
            ],
            ".json",
        ),
    ] {
        let mut full = vec!["optimize"];
        full.extend(args.iter());
        let o = run_cli(&full);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{full:?}: {err}");
        assert!(err.contains(want), "{full:?}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    }
}

/// The quarter car's comfort–travel trade-off over its damping is the branch c ≥ c* (below c*
/// both get worse): every point of the front lies on it, the front is monotone, and no design
/// of a dense scan beats a front point in both metrics.
#[test]
fn the_pareto_front_of_comfort_and_travel_is_the_branch_above_the_optimum() {
    use ridelab::optimize::pareto;
    let model = quarter_car(285.4, 60.0, 16812.0, 1000.0, 190000.0);
    let p = problem(&model, damping(200.0, 5000.0), "rms_body_accel", vec![]);
    let front = pareto(&p, "rms_travel", 6, &|_, _| {}).unwrap();
    assert_eq!(front.units, ["m/s^2".to_string(), "m".to_string()]);
    let c_star = 16812.0 * ((285.4f64 + 60.0) / 190000.0).sqrt();
    assert!(front.points.len() >= 5, "{:?}", front.points);
    for w in front.points.windows(2) {
        assert!(w[0].objectives[0] < w[1].objectives[0]);
        assert!(w[0].objectives[1] > w[1].objectives[1]);
    }
    for q in &front.points {
        assert!(q.values[0] >= c_star * (1.0 - 1e-3), "{q:?}");
    }
    // a scan by the exact route, apart from the optimiser
    let metric = |c: f64| {
        let m = quarter_car(285.4, 60.0, 16812.0, c, 190000.0);
        let sys = m.state_space(None).unwrap();
        let exc = RoadExcitation::for_model(
            &m,
            RoadSpectrum::iso8608(RoadClass::C),
            20.0,
            RoadModel::default(),
        )
        .unwrap();
        let r = rms(&m, &sys, &exc, Method::Lyapunov, 1e-10).unwrap();
        (r.rms("body_accel").unwrap(), r.rms("travel").unwrap())
    };
    for k in 0..=60 {
        let c = 200.0 + 4800.0 * k as f64 / 60.0;
        let (a, t) = metric(c);
        for q in &front.points {
            let beats = a < q.objectives[0] * (1.0 - 1e-6) && t < q.objectives[1] * (1.0 - 1e-6);
            assert!(!beats, "c = {c} ({a}, {t}) beats the front point {q:?}");
        }
    }
}

#[test]
fn a_pareto_front_takes_two_metrics_and_draws_them() {
    let dir = scratch_dir("optimize-pareto");
    let plot = dir.join("front.svg");
    let args = [
        "optimize",
        "--model",
        "data/zhang2016_front_quarter.json",
        "--vary",
        "quarter_car.damping_n_s_per_m=200:5000",
    ];
    let mut ok: Vec<&str> = args.to_vec();
    ok.extend([
        "--pareto",
        "rms_body_accel,rms_travel",
        "--points",
        "4",
        "--format",
        "json",
        "--plot",
        plot.to_str().unwrap(),
    ]);
    let v: serde_json::Value = serde_json::from_str(&ok_stdout(&ok)).unwrap();
    assert!(v["points"].as_array().unwrap().len() >= 3, "{v}");
    let svg = std::fs::read_to_string(&plot).unwrap();
    assert!(svg.contains("rms_travel [m]"), "the axis says its unit");
    for (extra, want) in [
        (
            vec!["--pareto", "rms_body_accel,rms_travel,rms_tyre_load"],
            "two metrics",
        ),
        (
            vec![
                "--pareto",
                "rms_body_accel,rms_travel",
                "--minimize",
                "rms_travel",
            ],
            "--minimize",
        ),
        (
            vec!["--minimize", "rms_travel", "--plot", "x.svg"],
            "--pareto",
        ),
    ] {
        let mut a: Vec<&str> = args.to_vec();
        a.extend(extra.iter());
        let o = run_cli(&a);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{a:?}: {err}");
        assert!(err.contains(want), "{a:?}: {err}");
    }
}
