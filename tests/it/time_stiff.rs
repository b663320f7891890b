//! The Rosenbrock-W scheme (ROS34PW2) against independent routes: its convergence order on an
//! exact solution, stability on a stiff problem where Dormand–Prince diverges, the MR damper's
//! Jacobian diagonal against finite differences, and MR runs and harmonic tests against the
//! Dormand–Prince route.

use ridelab::time::control::ControllerSpec;
use ridelab::time::controlled::{default_tolerances, ControlledVehicle};
use ridelab::time::equivalent::{equivalent_transmissibility, HarmonicTest};
use ridelab::time::mr_damper::BoucWen;
use ridelab::time::ode::{integrate, Method, Switched, Tolerances};
use ridelab::time::scenario::Suspension;
use ridelab::time::{time_grid, RoadSignal};
use ridelab::Model;

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |m, x| m.max(x.abs()))
}

fn fixed(n: usize, method: Method, step: f64) -> Tolerances {
    Tolerances {
        rtol: 0.0,
        atol: vec![1.0; n],
        fixed_step_s: Some(step),
        max_steps: 10_000_000,
        method,
    }
}

/// x'' = −ω² x − 2ζω x', and, beside it, the stiff Prothero–Robinson state
/// s' = λ (s − cos t) − sin t (exact s = cos t) whose λ the system names as its stiff diagonal.
struct Pair {
    lambda: f64,
    name_stiff: bool,
}

impl Switched for Pair {
    fn dim(&self) -> usize {
        3
    }
    fn n_held(&self) -> usize {
        0
    }
    fn decide(&self, _: f64, _: &[f64], _: &mut [f64]) {}
    fn rhs(&self, t: f64, x: &[f64], _: &[f64], dx: &mut [f64]) {
        let (w, z) = (2.0 * std::f64::consts::PI, 0.1);
        dx[0] = x[1];
        dx[1] = -w * w * x[0] - 2.0 * z * w * x[1];
        dx[2] = self.lambda * (x[2] - t.cos()) - t.sin();
    }
    fn stiff_diagonal(&self, _: f64, _: &[f64], _: &[f64], d: &mut [f64]) -> bool {
        d.copy_from_slice(&[0.0, 0.0, self.lambda]);
        self.name_stiff
    }
}

/// The largest error of the oscillator and of the stiff state over 2 s, fixed steps.
fn pair_errors(sys: &Pair, method: Method, step: f64) -> ridelab::Result<(f64, f64)> {
    let (w, z): (f64, f64) = (2.0 * std::f64::consts::PI, 0.1);
    let wd = w * (1.0 - z * z).sqrt();
    let exact = |t: f64| (-z * w * t).exp() * ((wd * t).cos() + z * w / wd * (wd * t).sin());
    let times: Vec<f64> = (0..=20).map(|k| k as f64 * 0.1).collect();
    let (mut e_osc, mut e_stiff) = (0.0f64, 0.0f64);
    integrate(
        sys,
        &[1.0, 0.0, 1.0],
        &times,
        &[],
        &fixed(3, method, step),
        |_, t, x, _| {
            e_osc = e_osc.max((x[0] - exact(t)).abs());
            e_stiff = e_stiff.max((x[2] - t.cos()).abs());
            true
        },
    )?;
    Ok((e_osc, e_stiff))
}

#[test]
fn rosenbrock_w_converges_at_third_order() {
    // The oscillator has no stiff diagonal, so the W-method steps it explicitly: halving h must
    // divide its error by ≈ 2³ (the steps land on the output times: h divides 0.1). A wrong
    // coefficient in the tableau drops the order to 2 or less.
    let sys = Pair {
        lambda: -1.0,
        name_stiff: true,
    };
    let steps = [0.02, 0.01, 0.005];
    let errs: Vec<f64> = steps
        .iter()
        .map(|&h| pair_errors(&sys, Method::RosenbrockW, h).unwrap().0)
        .collect();
    for w in errs.windows(2) {
        let order = (w[0] / w[1]).log2();
        assert!(
            (2.7..3.5).contains(&order),
            "observed order {order} from {errs:?}"
        );
    }
    assert!(errs[2] < 1e-5, "{errs:?}");
}

#[test]
fn rosenbrock_w_is_stable_where_dormand_prince_diverges() {
    // λ = −1e6 at h = 0.01 (hλ = −1e4): far outside any explicit scheme's stability region.
    // Linearly implicit in the named state, the W-method stays on s = cos t; unnamed (the
    // diagonal withheld) it is explicit and diverges like Dormand–Prince.
    let stiff = Pair {
        lambda: -1e6,
        name_stiff: true,
    };
    let (e_osc, e_stiff) = pair_errors(&stiff, Method::RosenbrockW, 0.01).unwrap();
    assert!(e_stiff < 1e-7, "stiff state error {e_stiff:e}");
    assert!(e_osc < 1e-4, "oscillator error {e_osc:e}");
    assert!(pair_errors(&stiff, Method::DormandPrince, 0.01).is_err());
    let unnamed = Pair {
        lambda: -1e6,
        name_stiff: false,
    };
    assert!(pair_errors(&unnamed, Method::RosenbrockW, 0.01).is_err());
}

#[test]
fn mr_internal_diagonal_is_the_derivative_of_its_rates() {
    // Central differences of `evaluate`'s rates in y, z and u, at strokes, rates and states of
    // both signs, saturated and not, at 0 and full voltage: the diagonal the W-method uses.
    let mr = BoucWen::SPENCER_1997;
    let z_max = (mr.a / (mr.gamma + mr.beta)).sqrt();
    for k in 0..60 {
        let s = |j: usize| ((k * 7 + j * 13) as f64 * 0.731).sin();
        let x = 0.02 * s(0);
        let xd = 0.3 * s(1);
        let state = [0.01 * s(2), 1.2 * z_max * s(3), 2.25 * (0.5 + 0.5 * s(4))];
        let d = mr.internal_diagonal(x, xd, &state);
        for (i, di) in d.iter().enumerate() {
            let h = 1e-6 * state[i].abs().max(if i == 1 { z_max } else { 1e-3 });
            let (mut up, mut dn) = (state, state);
            up[i] += h;
            dn[i] -= h;
            let fd =
                (mr.evaluate(x, xd, &up, 1.0).0[i] - mr.evaluate(x, xd, &dn, 1.0).0[i]) / (2.0 * h);
            // central differences: error O(h²·f''') plus rounding of rates up to ~1e3
            assert!(
                (di - fd).abs() <= 1e-5 * fd.abs().max(1.0),
                "state {i} at {x}, {xd}, {state:?}: {di} vs {fd}"
            );
        }
        assert!(d[1] <= 1e-9, "∂ż/∂z = {} > 0 at {state:?}", d[1]);
    }
}

fn mr_car(freq_hz: f64) -> ControlledVehicle {
    let road = RoadSignal::parse(&format!("sine:amp_m=0.025,freq_hz={freq_hz}")).unwrap();
    ControlledVehicle::new(
        &Model::zhang2016(),
        &ControllerSpec::parse("mr-semi-decoupled").unwrap(),
        vec![road, RoadSignal::Flat],
    )
    .unwrap()
}

#[test]
fn mr_run_by_rosenbrock_w_is_the_dormand_prince_run() {
    // 1.5 s at 3 Hz from rest: every output of the W-method at rtol 1e-10 against
    // Dormand–Prince at 1e-11, within 1e-6 of each output's peak (both schemes' errors track
    // their rtol; the margin covers the clipped-optimal command's sensitivity near its switch).
    let cv = mr_car(3.0);
    let t = time_grid(1.5, 0.001).unwrap();
    let n = cv.dim();
    let dp = cv
        .simulate_integrated(
            &t,
            Some(Tolerances {
                rtol: 1e-11,
                atol: vec![1e-14; n],
                ..default_tolerances(n)
            }),
        )
        .unwrap();
    let w = cv
        .simulate_integrated(&t, cv.stiff_tolerances(1e-10))
        .unwrap();
    assert_eq!(w.stats.method, "rosenbrock-w-ros34pw2");
    assert_eq!(dp.stats.method, "dormand-prince-5(4)");
    for (c, ch) in dp.channels.iter().enumerate() {
        let peak = max_abs(&dp.values[c]).max(1e-300);
        let got = w.series(&ch.name).unwrap();
        let worst = got
            .iter()
            .zip(&dp.values[c])
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(
            worst <= 1e-6 * peak,
            "{}: {worst:e} of peak {peak:e}",
            ch.name
        );
    }
}

#[test]
fn the_mr_diagonal_lifts_the_stability_limit() {
    // Dormand–Prince is held at the Bouc–Wen state's stability limit whatever its rtol; the
    // W-method at the harmonic tests' rtol 1e-4 needs under 40 % of its right-hand sides
    // (measured 34 % over 2 s at 6 Hz). With
    // the diagonal withheld or of the wrong sign (clamped to explicit) the W-method would be
    // held at a limit too and need more than Dormand–Prince.
    let cv = mr_car(6.0);
    let t = time_grid(2.0, 0.001).unwrap();
    let dp = cv.simulate_integrated(&t, None).unwrap().stats;
    let w = cv
        .simulate_integrated(&t, cv.stiff_tolerances(1e-4))
        .unwrap()
        .stats;
    assert!(
        5 * w.rhs_evaluations < 2 * dp.rhs_evaluations,
        "W {w:?} vs DP {dp:?}"
    );
}

#[test]
fn mr_harmonic_tests_by_both_schemes_agree() {
    // The report's MR harmonic test (W at rtol 1e-4) against the Dormand–Prince route (rtol
    // 1e-7) at a body, a middle and a wheel-hop-range frequency: every ratio within 1e-5 of its
    // output's largest (measured 8e-7 over the report's 21 frequencies; the settling tolerance
    // is 1e-3), and both settle in the same number of blocks.
    let model = Model::zhang2016();
    let susp = Suspension::Controller(ControllerSpec::parse("mr-semi-decoupled").unwrap());
    let outputs = ["body_disp", "rear_body_disp", "front_travel"];
    let f = [1.25, 6.0, 12.5];
    let run = |stiff_scheme: bool| {
        let test = HarmonicTest {
            stiff_scheme,
            ..HarmonicTest::default()
        };
        equivalent_transmissibility(&model, &susp, &outputs, &f, &test).unwrap()
    };
    let (w, dp) = (run(true), run(false));
    let solver = w.solver.as_ref().unwrap();
    assert_eq!(solver.method, "rosenbrock-w-ros34pw2");
    assert_eq!(solver.rtol, 1e-4);
    assert_eq!(dp.solver.as_ref().unwrap().method, "dormand-prince-5(4)");
    for (cw, cd) in w.curves.iter().zip(&dp.curves) {
        for (a, b) in [
            (&cw.fundamental, &cd.fundamental),
            (&cw.peak, &cd.peak),
            (&cw.rms, &cd.rms),
        ] {
            let scale = max_abs(b);
            for (k, (x, y)) in a.iter().zip(b).enumerate() {
                assert!(
                    (x - y).abs() <= 1e-5 * scale,
                    "{} at {} Hz: {x} vs {y}",
                    cw.output,
                    f[k]
                );
            }
        }
    }
    for (a, b) in w.settling.iter().zip(&dp.settling) {
        assert_eq!(a.settle_s, b.settle_s);
    }
}

#[test]
fn the_shared_rhs_and_diagonal_equal_the_separate_ones() {
    // The W-method takes the next step's diagonal from the evaluation of f at the step's end
    // (`rhs_and_diagonal`): it must be the very diagonal and f that the separate calls give,
    // bit for bit, at states of both signs, saturated and not, and either command.
    let car = mr_car(3.0);
    let n = car.dim();
    let z_max = {
        let mr = BoucWen::SPENCER_1997;
        (mr.a / (mr.gamma + mr.beta)).sqrt()
    };
    for k in 0..40 {
        let s = |j: usize| ((k * 11 + j * 5) as f64 * 0.917).sin();
        let x: Vec<f64> = (0..n)
            .map(|i| match i.checked_sub(8).map(|j| j % 3) {
                None => 0.03 * s(i),
                Some(0) => 0.01 * s(i),
                Some(1) => 1.2 * z_max * s(i),
                _ => 2.25 * (0.5 + 0.5 * s(i)),
            })
            .collect();
        let held = [2.25 * f64::from(k % 2 == 0), 2.25 * f64::from(k % 3 == 0)];
        let t = 0.013 * k as f64;
        let (mut f, mut d) = (vec![0.0; n], vec![0.0; n]);
        car.rhs(t, &x, &held, &mut f);
        assert!(car.stiff_diagonal(t, &x, &held, &mut d));
        let (mut f2, mut d2) = (vec![f64::NAN; n], vec![f64::NAN; n]);
        assert!(car.rhs_and_diagonal(t, &x, &held, &mut f2, &mut d2));
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&f2), bits(&f), "f at sample {k}");
        assert_eq!(bits(&d2), bits(&d), "diagonal at sample {k}");
        assert!(d.iter().any(|v| *v < -1.0), "a stiff entry at sample {k}");
    }
}

#[test]
fn the_avx2_build_of_the_step_loop_gives_the_portable_bits() {
    // `integrate` runs an AVX2 build of the step loop where the CPU has it; without FMA it must
    // do the same operations in the same order as the portable build: the same bits, for both
    // schemes, on the MR car (where the sampled decisions would amplify any difference).
    let car = mr_car(6.0);
    let n = car.dim();
    let times = time_grid(0.6, 0.001).unwrap();
    for tol in [
        default_tolerances(n),
        car.stiff_tolerances(1e-4)
            .expect("the MR car names stiff states"),
    ] {
        let run = |portable: bool| {
            let mut out = Vec::new();
            let sample = |_: usize, _: f64, x: &[f64], held: &[f64]| {
                out.extend(x.iter().chain(held).map(|v| v.to_bits()));
                true
            };
            let x0 = vec![0.0; n];
            let stats = if portable {
                ridelab::time::ode::integrate_portable(&car, &x0, &times, &[], &tol, sample)
            } else {
                integrate(&car, &x0, &times, &[], &tol, sample)
            }
            .unwrap();
            (out, stats)
        };
        let (a, sa) = run(false);
        let (b, sb) = run(true);
        assert!(sa.accepted_steps > 500, "{sa:?}");
        assert_eq!(sa, sb, "{:?}", tol.method);
        assert!(a == b, "{:?}: the two builds differ", tol.method);
    }
}
