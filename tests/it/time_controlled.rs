//! Controlled suspensions and the integrator against independent routes: linear laws through the
//! Dormand–Prince integrator against the exact linear closed loop, the integrator's convergence
//! order, semi-active dampers that never add energy, the switching rules' truth tables and the MR
//! damper's dissipation over a cycle.

use crate::common;

use ridelab::lti::discretize::Hold;
use ridelab::lti::{close_static_loop, StateSpace};
use ridelab::model::Vehicle;
use ridelab::time::control::{mr_command, ControllerSpec, SemiActive, SemiActiveRule};
use ridelab::time::controlled::ControlledVehicle;
use ridelab::time::mr_damper::BoucWen;
use ridelab::time::ode::{integrate, Method, Switched, Tolerances};
use ridelab::time::{simulate_linear, time_grid, RoadSignal};
use ridelab::Model;

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |m, x| m.max(x.abs()))
}

fn tight(n: usize) -> Tolerances {
    Tolerances {
        rtol: 1e-11,
        atol: vec![1e-14; n],
        fixed_step_s: None,
        max_steps: 10_000_000,
        method: Method::DormandPrince,
    }
}

fn step_road() -> RoadSignal {
    RoadSignal::Step {
        height_m: 0.05,
        start_s: 0.0,
        rise_s: 0.0,
    }
}

/// Every plant output of `got` against the same-named output of `want`, relative to its peak.
fn assert_same_outputs(
    got: &ridelab::time::TimeResponse,
    want: &ridelab::time::TimeResponse,
    rel: f64,
    what: &str,
) {
    assert_eq!(got.time_s.len(), want.time_s.len());
    for (c, ch) in want.channels.iter().enumerate() {
        let g = got.series(&ch.name).unwrap();
        let peak = max_abs(&want.values[c]).max(1e-300);
        for (k, (gk, wk)) in g.iter().zip(&want.values[c]).enumerate() {
            let d = (gk - wk).abs();
            assert!(
                d <= rel * peak,
                "{what}: {} at {} s: {gk} vs {wk} ({d:e} of peak {peak:e})",
                ch.name,
                got.time_s[k],
            );
        }
    }
}

#[test]
fn active_skyhook_through_the_integrator_equals_the_exact_linear_loop() {
    // F = −c_sky x_s' is linear, so the closed loop can also be built as a state space and
    // discretised exactly (the step road is constant after t = 0, so FOH is exact). With
    // rtol 1e-11 the integrator's global error stays below 1e-8 of each output's peak.
    for path in [
        "data/patil2012_lab_rig.json",
        "data/ali2023_quarter_car.json",
    ] {
        let model = Model::from_file(&common::repo_path(path)).unwrap();
        let Vehicle::QuarterCar(q) = &model.vehicle else {
            panic!()
        };
        let c_sky = 600.0;
        let open = StateSpace::from_mechanical(&q.actuated_mechanical()).unwrap();
        let closed = close_static_loop(
            &open,
            &["actuator_force"],
            &["body_vel"],
            &faer::mat![[-c_sky]],
        )
        .unwrap();
        let t = time_grid(1.5, 0.001).unwrap();
        let exact = simulate_linear(&closed, &[step_road()], &t, Hold::First).unwrap();
        let spec = ControllerSpec::ActiveSkyhook {
            c_sky_n_s_per_m: c_sky,
        };
        let cv = ControlledVehicle::new(&model, &spec, vec![step_road()]).unwrap();
        let got = cv.simulate(&t, Some(tight(4))).unwrap();
        assert_same_outputs(&got, &exact, 1e-8, path);
        assert!(got.stats.accepted_steps > 10);
    }
}

#[test]
fn semi_active_with_a_fixed_coefficient_is_the_passive_car() {
    // c_min = c_max = the model's c_s: the controlled damper is the passive one, so the switched
    // half car (damping removed, force inputs added, rule applied) must equal the linear model.
    for path in ["data/zhang2016_table1.json", "data/thuan_half_car.json"] {
        let model = Model::from_file(&common::repo_path(path)).unwrap();
        let Vehicle::HalfCar(h) = &model.vehicle else {
            panic!()
        };
        let c = h.front.damping_n_s_per_m;
        let spec = ControllerSpec::parse(&format!("skyhook:c_min={c},c_max={c}")).unwrap();
        let roads = vec![step_road(), RoadSignal::Flat];
        let t = time_grid(2.0, 0.002).unwrap();
        let exact =
            simulate_linear(&model.state_space(None).unwrap(), &roads, &t, Hold::First).unwrap();
        let got = ControlledVehicle::new(&model, &spec, roads)
            .unwrap()
            .simulate(&t, Some(tight(8)))
            .unwrap();
        assert_same_outputs(&got, &exact, 1e-8, path);
    }
}

/// x'' = −ω² x − 2ζω x' (no held values), for the convergence study.
struct Oscillator;
impl Switched for Oscillator {
    fn dim(&self) -> usize {
        2
    }
    fn n_held(&self) -> usize {
        0
    }
    fn decide(&self, _: f64, _: &[f64], _: &mut [f64]) {}
    fn rhs(&self, _: f64, x: &[f64], _: &[f64], dx: &mut [f64]) {
        let (w, z) = (2.0 * std::f64::consts::PI, 0.1);
        dx[0] = x[1];
        dx[1] = -w * w * x[0] - 2.0 * z * w * x[1];
    }
}

fn oscillator_error(step: f64) -> f64 {
    let (w, z): (f64, f64) = (2.0 * std::f64::consts::PI, 0.1);
    let wd = w * (1.0 - z * z).sqrt();
    let exact = |t: f64| (-z * w * t).exp() * ((wd * t).cos() + z * w / wd * (wd * t).sin());
    let tol = Tolerances {
        rtol: 0.0,
        atol: vec![1.0; 2],
        fixed_step_s: Some(step),
        max_steps: 1_000_000,
        method: Method::DormandPrince,
    };
    let times: Vec<f64> = (0..=20).map(|k| k as f64 * 0.1).collect();
    let mut err: f64 = 0.0;
    integrate(&Oscillator, &[1.0, 0.0], &times, &[], &tol, |_, t, x, _| {
        err = err.max((x[0] - exact(t)).abs());
        true
    })
    .unwrap();
    err
}

#[test]
fn dormand_prince_converges_at_fifth_order() {
    // Fixed steps on an exact solution: halving h divides the error by ≈ 2⁵ (the dense output is
    // 4th order, so the steps land on the output times here: h divides 0.1).
    let steps = [0.02, 0.01, 0.005];
    let errs: Vec<f64> = steps.iter().map(|&h| oscillator_error(h)).collect();
    for w in errs.windows(2) {
        let order = (w[0] / w[1]).log2();
        assert!(
            (4.6..5.6).contains(&order),
            "observed order {order} from {errs:?}"
        );
    }
    assert!(errs[2] < 1e-9, "{errs:?}");
}

#[test]
fn adaptive_steps_meet_the_tolerance() {
    // With error control the global error tracks rtol: 1e-8 → error ≲ 1e-7 over two seconds.
    let (w, z): (f64, f64) = (2.0 * std::f64::consts::PI, 0.1);
    let wd = w * (1.0 - z * z).sqrt();
    let exact = |t: f64| (-z * w * t).exp() * ((wd * t).cos() + z * w / wd * (wd * t).sin());
    let times: Vec<f64> = (0..=200).map(|k| k as f64 * 0.01).collect();
    let mut err: f64 = 0.0;
    let tol = Tolerances {
        rtol: 1e-8,
        atol: vec![1e-10; 2],
        fixed_step_s: None,
        max_steps: 100_000,
        method: Method::DormandPrince,
    };
    let stats = integrate(&Oscillator, &[1.0, 0.0], &times, &[], &tol, |_, t, x, _| {
        err = err.max((x[0] - exact(t)).abs());
        true
    })
    .unwrap();
    assert!(err < 1e-7, "error {err:e}");
    assert!(stats.accepted_steps < 2000, "{stats:?}");
}

#[test]
fn semi_active_dampers_never_add_energy() {
    // F = −c v_rel with c ∈ [c_min, c_max]: the power F·v_rel is ≤ 0 at every sample, for every
    // rule, on a sine, a step and a random road. On–off rules only ever use c_min or c_max.
    let model = Model::zhang2016();
    let specs = [
        "skyhook",
        "skyhook-continuous:c_sky=3000",
        "groundhook",
        "groundhook-continuous:c_gnd=2000",
        "hybrid:alpha=0.3",
        "hybrid:alpha=0.7,rule=on-off",
        "skyhook-continuous:sample_hz=0",
    ];
    let roads = [
        "sine:amp_m=0.025,freq_hz=1.5",
        "step:height_m=0.05",
        "iso8608:class=C,speed_m_s=20,seed=2,waves=400",
    ];
    for spec in specs {
        let c = ControllerSpec::parse(spec).unwrap();
        let ControllerSpec::SemiActive(sa) = &c else {
            panic!()
        };
        for road in roads {
            let front = RoadSignal::parse(road).unwrap();
            let cv = ControlledVehicle::new(&model, &c, vec![front, RoadSignal::Flat]).unwrap();
            let r = cv.simulate(&time_grid(3.0, 0.002).unwrap(), None).unwrap();
            for p in ["front_", "rear_"] {
                let power = r.series(&format!("{p}damper_power")).unwrap();
                let coeff = r.series(&format!("{p}damping_coefficient")).unwrap();
                let force = r.series(&format!("{p}damper_force")).unwrap();
                let scale = max_abs(force) * 1.0;
                assert!(
                    power.iter().all(|&w| w <= 1e-12 * scale),
                    "{spec} on {road}: {p} power {}",
                    power.iter().cloned().fold(f64::MIN, f64::max)
                );
                assert!(coeff
                    .iter()
                    .all(|&c| c >= sa.c_min_n_s_per_m && c <= sa.c_max_n_s_per_m));
                if sa.rule == SemiActiveRule::OnOff {
                    assert!(coeff
                        .iter()
                        .all(|&c| c == sa.c_min_n_s_per_m || c == sa.c_max_n_s_per_m));
                }
                // It does switch: both ends are used on these roads.
                assert!(
                    coeff.contains(&sa.c_min_n_s_per_m),
                    "{spec} on {road}: never c_min"
                );
            }
        }
    }
}

#[test]
fn ideal_switching_stops_at_located_crossings() {
    // sample_hz = 0: decisions change only at guard crossings, located on the dense output. On
    // a sine the on–off skyhook switches a few times per cycle per corner; every switch is an
    // event, and the power stays ≤ 0 through them.
    let model = Model::zhang2016();
    let spec = ControllerSpec::parse("skyhook:sample_hz=0").unwrap();
    let road = RoadSignal::parse("sine:amp_m=0.025,freq_hz=1.5").unwrap();
    let cv = ControlledVehicle::new(&model, &spec, vec![road, RoadSignal::Flat]).unwrap();
    let r = cv.simulate(&time_grid(3.0, 0.002).unwrap(), None).unwrap();
    assert!(
        (10..2000).contains(&r.stats.switching_events),
        "{:?}",
        r.stats
    );
    assert_eq!(r.stats.controller_samples, 0);
    let power = r.series("front_damper_power").unwrap();
    assert!(power.iter().all(|&w| w <= 0.0));
}

#[test]
fn skyhook_rules_truth_table() {
    let sky = SemiActive {
        rule: SemiActiveRule::OnOff,
        alpha: 1.0,
        c_sky_n_s_per_m: 2000.0,
        c_gnd_n_s_per_m: 0.0,
        c_min_n_s_per_m: 300.0,
        c_max_n_s_per_m: 3000.0,
        sample_hz: 0.0,
    };
    // (v_body, v_wheel) → dissipative? The classic rule: v_s (v_s − v_u) > 0 → c_max.
    for (vb, vw, on) in [
        (1.0, 0.0, true),
        (1.0, 2.0, false),
        (-1.0, 0.0, true),
        (-1.0, -3.0, false),
        (0.5, 0.2, true),
    ] {
        let d = sky.guard(vb, vw) < 0.0;
        assert_eq!(d, on, "({vb}, {vw})");
        assert_eq!(sky.coefficient(vb, vw, d), if on { 3000.0 } else { 300.0 });
    }
    // Continuous skyhook: c = c_sky v_s / v_rel, clipped.
    let cont = SemiActive {
        rule: SemiActiveRule::Continuous,
        ..sky
    };
    assert_eq!(cont.coefficient(1.0, 0.0, true), 2000.0);
    assert_eq!(cont.coefficient(1.0, 0.9, true), 3000.0); // 20 000 clipped
    assert_eq!(cont.coefficient(0.1, -1.0, true), 300.0); // 182 clipped up
    assert_eq!(cont.coefficient(1.0, 1.0, true), 3000.0); // v_rel = 0
                                                          // Groundhook: the wheel's velocity decides: v_u (v_s − v_u) < 0 → c_max.
    let gnd = SemiActive {
        alpha: 0.0,
        c_gnd_n_s_per_m: 2000.0,
        ..sky
    };
    assert!(gnd.guard(0.0, 1.0) < 0.0 && gnd.guard(2.0, 1.0) > 0.0);
    // MR command: zero whenever the desired wheel force would add energy.
    let mr = BoucWen::SPENCER_1997;
    assert_eq!(mr_command(&mr, 100.0, 10.0, 0.5), 0.0); // desired pushes along the stroke
    assert_eq!(mr_command(&mr, -100.0, -10.0, 0.5), mr.v_max); // needs more resisting force
    assert_eq!(mr_command(&mr, -100.0, -300.0, 0.5), 0.0); // already beyond the desired force
}

/// One Spencer damper driven with a harmonic stroke at a fixed voltage.
struct Stroked {
    damper: BoucWen,
    amp_m: f64,
    w: f64,
    volts: f64,
}
impl Switched for Stroked {
    fn dim(&self) -> usize {
        4 // y, z, u, and the work done on the damper ∫F ẋ dt
    }
    fn n_held(&self) -> usize {
        0
    }
    fn decide(&self, _: f64, _: &[f64], _: &mut [f64]) {}
    fn rhs(&self, t: f64, s: &[f64], _: &[f64], dx: &mut [f64]) {
        let (x, xd) = (
            self.amp_m * (self.w * t).sin(),
            self.amp_m * self.w * (self.w * t).cos(),
        );
        let (d, f) = self.damper.evaluate(x, xd, &[s[0], s[1], s[2]], self.volts);
        dx[..3].copy_from_slice(&d);
        dx[3] = f * xd;
    }
}

#[test]
fn mr_damper_dissipates_over_a_cycle_and_more_with_field() {
    // Over one steady cycle the work done on the damper ∮F dx is positive (it absorbs energy),
    // and grows with voltage (the field stiffens the Bouc–Wen element): Spencer's Fig. 5 shape.
    let mut work = Vec::new();
    for volts in [0.0, 1.0, 2.25] {
        let sys = Stroked {
            damper: BoucWen::SPENCER_1997,
            amp_m: 0.01,
            w: 2.0 * std::f64::consts::PI * 2.5,
            volts,
        };
        let times = [0.0, 1.6, 2.0]; // two cycles to settle the voltage lag, then one cycle
        let mut w_at = [0.0; 3];
        integrate(&sys, &[0.0; 4], &times, &[], &tight(4), |k, _, s, _| {
            w_at[k] = s[3];
            true
        })
        .unwrap();
        let cycle = w_at[2] - w_at[1];
        assert!(cycle > 0.0, "{volts} V: {cycle} J");
        work.push(cycle);
    }
    assert!(work[0] < work[1] && work[1] < work[2], "{work:?}");
}

#[test]
fn semi_decoupled_mr_run_is_steady_and_dissipative() {
    // Zhang §5.4 on Table 1 under the rounded pulse: the run ends at rest, the voltage stays in
    // [0, V_max], the command is 0 V wherever the desired force would add energy, and the MR
    // dampers absorb net energy (the Bouc–Wen element may return a little within a cycle).
    let model = Model::zhang2016();
    let spec = ControllerSpec::parse("mr-semi-decoupled").unwrap();
    let cv = ControlledVehicle::new(
        &model,
        &spec,
        vec![RoadSignal::parse("pulse").unwrap(), RoadSignal::Flat],
    )
    .unwrap();
    let r = cv.simulate(&time_grid(4.0, 0.001).unwrap(), None).unwrap();
    for p in ["front_", "rear_"] {
        let v = r.series(&format!("{p}mr_voltage")).unwrap();
        assert!(v.iter().all(|&u| (-1e-12..=2.25 + 1e-12).contains(&u)));
        let power = r.series(&format!("{p}wheel_damper_power")).unwrap();
        let net: f64 = power.iter().sum::<f64>() * 0.001;
        assert!(net < 0.0, "{p}: net {net} J");
    }
    let accel = r.series("body_accel").unwrap();
    assert!(accel.last().unwrap().abs() < 1e-3 * max_abs(accel));
    assert!(r.stats.controller_samples >= 3999, "{:?}", r.stats);
}

#[test]
fn controllers_are_refused_where_they_do_not_apply() {
    let q = Model::from_file(&common::repo_path("data/patil2012_lab_rig.json")).unwrap();
    let e = ControlledVehicle::new(
        &q,
        &ControllerSpec::parse("mr-semi-decoupled").unwrap(),
        vec![RoadSignal::Flat],
    )
    .unwrap_err();
    assert!(e.to_string().contains("needs a half car"), "{e}");
    let e = ControlledVehicle::new(
        &q,
        &ControllerSpec::parse("state-feedback:k=1;2").unwrap(),
        vec![RoadSignal::Flat],
    )
    .unwrap_err();
    assert!(e.to_string().contains("needs 4 gains"), "{e}");
    for (spec, want) in [
        ("skyhook:c_min=5000,c_max=3000", "must not exceed c_max"),
        ("hybrid:alpha=1.5", "must lie in [0, 1]"),
        ("lqr", "unknown controller 'lqr'"),
        ("skyhook:c_sky=1", "unknown key 'c_sky'"),
        ("active-skyhook", "needs c_sky"),
        ("state-feedback:k=1;x", "is not a finite number"),
    ] {
        let e = ControllerSpec::parse(spec).unwrap_err().to_string();
        assert!(e.contains(want), "{spec}: {e}");
    }
}

#[test]
fn state_feedback_equals_the_exact_linear_loop() {
    // F = −K x on the rig: a general linear law through the integrator vs exact discretisation.
    let model = Model::from_file(&common::repo_path("data/patil2012_lab_rig.json")).unwrap();
    let Vehicle::QuarterCar(q) = &model.vehicle else {
        panic!()
    };
    let k = [800.0, -300.0, 150.0, 20.0];
    let open = StateSpace::from_mechanical(&q.actuated_mechanical()).unwrap();
    // Close F = −K x through outputs equal to the states (x_s, x_u, x_s', x_u' here: c_t = 0).
    let closed = close_static_loop(
        &open,
        &["actuator_force"],
        &["body_disp", "wheel_disp", "body_vel", "wheel_vel"],
        &faer::mat![[-k[0], -k[1], -k[2], -k[3]]],
    )
    .unwrap();
    let t = time_grid(1.0, 0.001).unwrap();
    let exact = simulate_linear(&closed, &[step_road()], &t, Hold::First).unwrap();
    let spec = ControllerSpec::parse("state-feedback:k=800;-300;150;20").unwrap();
    let got = ControlledVehicle::new(&model, &spec, vec![step_road()])
        .unwrap()
        .simulate(&t, Some(tight(4)))
        .unwrap();
    assert_same_outputs(&got, &exact, 1e-8, "state feedback");
}

#[test]
fn equivalent_transmissibility_of_a_linear_run_is_the_frequency_response() {
    // A passive car through the harmonic test, and the same car as a "semi-active" damper with
    // c_min = c_max (integrated, switched code path): fundamental, peak and RMS ratios all equal
    // |H(jω)| once the transient has gone. Measured settling: every run must say it settled,
    // and its estimate of the transient left must bound the true error (twice the estimate, on
    // the output's largest ratio; the peak of 200 samples per period also reads up to
    // 1 − cos(π/200) ≈ 1.2e-4 low). Fixed settling (6 s, the slowest mode at ζω ≈ 1.3 /s leaves
    // e^{-8} ≈ 3e-4 of its start): 2e-3 relative.
    use ridelab::time::equivalent::{equivalent_transmissibility, HarmonicTest, Settle};
    use ridelab::time::scenario::Suspension;
    let model = Model::zhang2016();
    let f = [0.8, 1.2, 3.0, 9.3];
    let sys = model.state_space(None).unwrap();
    let h = ridelab::lti::freqresp(&sys, &f).unwrap();
    let c = 1000.0;
    let settles = [
        Settle::Converged {
            tolerance: 1e-3,
            max_s: 40.0,
        },
        Settle::Converged {
            tolerance: 1e-5,
            max_s: 40.0,
        },
        Settle::Fixed { settle_s: 6.0 },
    ];
    for settle in settles {
        let test = HarmonicTest {
            settle,
            integrate: true,
            ..HarmonicTest::default()
        };
        for susp in [
            Suspension::Design(None),
            Suspension::Controller(
                ControllerSpec::parse(&format!("skyhook:c_min={c},c_max={c}")).unwrap(),
            ),
        ] {
            let eq = equivalent_transmissibility(
                &model,
                &susp,
                &["body_disp", "rear_body_disp"],
                &f,
                &test,
            )
            .unwrap();
            for curve in &eq.curves {
                let i = sys.output_index(&curve.output).unwrap();
                for (k, &fk) in f.iter().enumerate() {
                    let want = h.at(k, i, 0).norm();
                    let s = &eq.settling[k];
                    let allowed = |sampling: f64| match settle {
                        Settle::Converged { tolerance, .. } => {
                            assert_eq!(s.converged, Some(true), "{susp:?} at {fk} Hz: {s:?}");
                            let e = s.transient_estimate.unwrap();
                            assert!(e <= tolerance, "{e} > {tolerance}");
                            let scale = curve.fundamental[k].max(curve.peak[k]);
                            2.0 * e * scale + sampling * want + 1e-9
                        }
                        Settle::Fixed { .. } => 2e-3 * want + 1e-9,
                    };
                    for (what, got, sampling) in [
                        ("fundamental", curve.fundamental[k], 1e-7),
                        ("peak", curve.peak[k], 1.3e-4),
                        ("rms", curve.rms[k], 1e-7),
                    ] {
                        let err = (got - want).abs();
                        assert!(
                            err <= allowed(sampling),
                            "{settle:?} {susp:?} {} {what} at {fk} Hz: {got} vs {want} ({s:?})",
                            curve.output
                        );
                    }
                }
            }
        }
    }
}

/// A run that cannot finish inside its step budget is refused once a twentieth of the budget
/// is spent, from the rate so far, not when the budget runs out: fixed 1 ms steps over 1000 s
/// need 1e6 steps, the budget is 1e4, and the refusal comes at step 500 with the projection.
#[test]
fn a_run_past_its_step_budget_is_refused_early_by_projection() {
    let tol = Tolerances {
        rtol: 0.0,
        atol: vec![1.0; 2],
        fixed_step_s: Some(1e-3),
        max_steps: 10_000,
        method: Method::DormandPrince,
    };
    let err = integrate(
        &Oscillator,
        &[1.0, 0.0],
        &[0.0, 1000.0],
        &[],
        &tol,
        |_, _, _, _| true,
    )
    .unwrap_err()
    .to_string();
    assert!(
        err.contains("took 500 steps for the first 0.5") && err.contains("about 1.0e6"),
        "{err}"
    );
    // a run inside the budget is not refused by its projection
    let ok = integrate(
        &Oscillator,
        &[1.0, 0.0],
        &[0.0, 9.0],
        &[],
        &tol,
        |_, _, _, _| true,
    );
    assert!(ok.is_ok(), "{ok:?}");
}

/// The library refuses a harmonic test it cannot run, naming its own field (a Rust or Python
/// caller never set a flag), before any run starts; the command line says the same with its
/// flags.
#[test]
fn a_harmonic_test_that_cannot_run_is_refused_by_the_library_naming_its_field() {
    use ridelab::time::equivalent::{equivalent_transmissibility, HarmonicTest, Settle};
    use ridelab::time::scenario::Suspension;
    let model = Model::zhang2016();
    let ok = HarmonicTest::default();
    assert!(ok.check().is_ok());
    let cases = [
        (
            HarmonicTest { amp_m: -0.01, ..ok },
            "`amp_m` = -0.01: must be a positive",
        ),
        (
            HarmonicTest {
                amp_m: f64::NAN,
                ..ok
            },
            "`amp_m` = NaN",
        ),
        (
            HarmonicTest {
                settle: Settle::Fixed { settle_s: -1.0 },
                ..ok
            },
            "`settle.settle_s` = -1",
        ),
        (
            HarmonicTest {
                settle: Settle::Converged {
                    tolerance: 1.5,
                    max_s: 10.0,
                },
                ..ok
            },
            "`settle.tolerance` = 1.5: must be a relative tolerance in (0, 1)",
        ),
        (
            HarmonicTest {
                settle: Settle::Converged {
                    tolerance: 1e-3,
                    max_s: 0.0,
                },
                ..ok
            },
            "`settle.max_s` = 0",
        ),
        (HarmonicTest { periods: 0, ..ok }, "`periods` = 0"),
        (
            HarmonicTest {
                samples_per_period: 2,
                ..ok
            },
            "`samples_per_period` = 2",
        ),
    ];
    for (test, want) in cases {
        let e = equivalent_transmissibility(
            &model,
            &Suspension::Design(None),
            &["body_disp"],
            &[1.0],
            &test,
        )
        .unwrap_err();
        assert!(
            e.is_user_error() && e.to_string().starts_with(want),
            "{want}: {e}"
        );
        assert!(!e.to_string().contains("--"), "{e}");
    }
    for (args, want) in [
        (
            vec!["--amp-m", "-1"],
            "--amp-m = -1: must be a positive number of metres",
        ),
        (
            vec!["--settle-s", "-1"],
            "--settle-s = -1: must be zero or a positive",
        ),
        (
            vec!["--tolerance", "2"],
            "--tolerance = 2: must be a relative tolerance",
        ),
        (
            vec!["--max-settle-s", "0"],
            "--max-settle-s = 0: must be a positive number of seconds",
        ),
    ] {
        let mut all = vec!["equivalent", "--controller", "skyhook", "--freq-hz", "1"];
        all.extend(&args);
        let out = common::run_cli(&all);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(want), "{args:?}: {err}");
    }
}

/// A law built in Rust is the law the text names, and one that cannot run is refused by the
/// vehicle whichever way it was built.
#[test]
fn typed_controller_laws_equal_their_parsed_spelling_and_are_checked_alike() {
    use ridelab::time::control::{SemiActive, SemiActiveRule};
    let pairs: [(ControllerSpec, &str); 6] = [
        (SemiActive::skyhook().into(), "skyhook"),
        (
            SemiActive::skyhook_continuous().c_sky(2000.0).into(),
            "skyhook-continuous:c_sky=2000",
        ),
        (
            SemiActive::groundhook().c_max(2800.0).into(),
            "groundhook:c_max=2800",
        ),
        (
            SemiActive::groundhook_continuous().c_gnd(1500.0).into(),
            "groundhook-continuous:c_gnd=1500",
        ),
        (
            SemiActive::hybrid(0.3, SemiActiveRule::OnOff)
                .sample_hz(0.0)
                .into(),
            "hybrid:alpha=0.3,rule=on-off,sample_hz=0",
        ),
        (
            SemiActive::skyhook().c_min(100.0).c_max(4000.0).into(),
            "skyhook:c_min=100,c_max=4000",
        ),
    ];
    for (typed, text) in pairs {
        assert_eq!(typed, ControllerSpec::parse(text).unwrap(), "{text}");
        assert!(typed.check().is_ok(), "{text}");
    }
    let model = Model::thuan();
    let n = model.state_space(None).unwrap().inputs().len();
    for (law, want) in [
        (
            ControllerSpec::from(SemiActive::skyhook().c_min(5000.0)),
            "`controller.c_min` = 5000: must not exceed c_max = 3000",
        ),
        (
            SemiActive::hybrid(1.5, SemiActiveRule::Continuous).into(),
            "`controller.alpha` = 1.5: must lie in [0, 1]",
        ),
        (
            SemiActive::skyhook().sample_hz(f64::NAN).into(),
            "`controller.sample_hz` = NaN",
        ),
        (
            ControllerSpec::ActiveSkyhook {
                c_sky_n_s_per_m: -1.0,
            },
            "`controller.c_sky` = -1",
        ),
        (
            ControllerSpec::StateFeedback {
                gains: vec![1.0, f64::INFINITY],
            },
            "`controller.k` = inf",
        ),
    ] {
        let e = ControlledVehicle::new(&model, &law, vec![RoadSignal::Flat; n]).unwrap_err();
        assert!(
            e.is_user_error() && e.to_string().starts_with(want),
            "{want}: {e}"
        );
    }
}
