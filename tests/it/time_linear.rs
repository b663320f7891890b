//! Linear time responses against independent routes: the matrix exponential against an
//! eigendecomposition, exact discretisation against itself at other step sizes (piecewise-linear
//! roads), steady-state harmonics against |H(jω)|·X, step responses against the DC gain, and the
//! road signals against their closed forms.

use crate::common;

use faer::c64;
use ridelab::lti::discretize::{discretize, Hold};
use ridelab::lti::{evaluate_at, freqresp};
use ridelab::road::RoadSpectrum;
use ridelab::time::road::{RandomProfile, ISO8608_BAND_CYCLES_PER_M};
use ridelab::time::{simulate_linear, time_grid, RoadSignal};
use ridelab::Model;

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |m, x| m.max(x.abs()))
}

#[test]
fn zoh_and_foh_integrals_match_their_definitions() {
    // Scalar x' = a x + u: Γ0 = (e^{ah} − 1)/a, Γ1 = (e^{ah} − 1 − a h)/(a² h).
    let (a, h) = (-3.0, 0.2);
    let d = discretize(&faer::mat![[a]], &faer::mat![[1.0]], h, Hold::First).unwrap();
    let e = (a * h).exp();
    assert!((d.phi[(0, 0)] - e).abs() < 1e-15);
    assert!((d.gamma0[(0, 0)] - (e - 1.0) / a).abs() < 1e-15);
    assert!((d.gamma1[(0, 0)] - (e - 1.0 - a * h) / (a * a * h)).abs() < 1e-15);
    let z = discretize(&faer::mat![[a]], &faer::mat![[1.0]], h, Hold::Zero).unwrap();
    assert!(z.gamma1[(0, 0)] == 0.0 && (z.gamma0[(0, 0)] - (e - 1.0) / a).abs() < 1e-15);
    assert!(discretize(&faer::mat![[a]], &faer::mat![[1.0]], -1.0, Hold::Zero).is_err());
}

#[test]
fn exact_discretisation_does_not_depend_on_the_step() {
    // Piecewise-linear roads (a jump at 0, a table with corners on the 10 ms grid) are
    // reproduced exactly by the first-order hold, so 10 ms and 2.5 ms steps agree to rounding:
    // 1e-10 of the channel's peak (≈ 400 steps of 1e-13 accumulated error).
    let model = Model::zhang2016();
    let sys = model.state_space(None).unwrap();
    let table = RoadSignal::Table {
        time_s: vec![0.0, 0.1, 0.15, 0.4, 0.8],
        disp_m: vec![0.0, 0.03, 0.03, -0.01, 0.0],
    };
    for road in [
        RoadSignal::Step {
            height_m: 0.05,
            start_s: 0.0,
            rise_s: 0.0,
        },
        RoadSignal::Step {
            height_m: 0.05,
            start_s: 0.3,
            rise_s: 0.0,
        },
        table,
    ] {
        let roads = vec![road.clone(), RoadSignal::Flat];
        let coarse =
            simulate_linear(&sys, &roads, &time_grid(2.0, 0.01).unwrap(), Hold::First).unwrap();
        let fine =
            simulate_linear(&sys, &roads, &time_grid(2.0, 0.0025).unwrap(), Hold::First).unwrap();
        for (c, ch) in coarse.channels.iter().enumerate() {
            let peak = max_abs(&fine.values[c]).max(1e-300);
            for k in 0..coarse.time_s.len() {
                let d = (coarse.values[c][k] - fine.values[c][4 * k]).abs();
                assert!(
                    d <= 1e-10 * peak,
                    "{road:?} {} at {} s: {d:e} of {peak:e}",
                    ch.name,
                    coarse.time_s[k]
                );
            }
        }
    }
}

/// The complex amplitude of the fundamental at `f_hz` over the last `periods` periods.
fn fundamental(time_s: &[f64], y: &[f64], f_hz: f64, samples_per_period: usize) -> c64 {
    let n = samples_per_period * 4;
    let start = y.len() - 1 - n;
    let w = 2.0 * std::f64::consts::PI * f_hz;
    let mut acc = c64::new(0.0, 0.0);
    for k in start..start + n {
        acc += c64::new(0.0, -w * time_s[k]).exp() * y[k];
    }
    acc * (2.0 / n as f64)
}

#[test]
fn steady_state_harmonic_equals_the_frequency_response() {
    // From rest, 20 s is > 25 time constants of the slowest mode (ζω ≈ 1.3 /s), so the
    // transient is below 1e-12. The first-order hold replaces the sine by its chords, whose
    // fundamental is low by ≈ (ω dt)²/12 (3e-6 at 10 Hz, dt = 0.1 ms); tolerance (ω dt)²/6 + 1e-9.
    let dt = 1e-4;
    for path in [
        "data/zhang2016_table1.json",
        "data/ali2023_quarter_car.json",
        "data/thuan_half_car.json",
    ] {
        let model = Model::from_file(&common::repo_path(path)).unwrap();
        let sys = model.state_space(None).unwrap();
        for f_hz in [1.25, 2.5, 10.0] {
            let amp = 0.025;
            let mut roads = vec![RoadSignal::Flat; sys.inputs().len()];
            roads[0] = RoadSignal::Sine {
                amp_m: amp,
                freq_hz: f_hz,
                phase_rad: 0.0,
                start_s: 0.0,
            };
            let time_s = time_grid(20.0, dt).unwrap();
            let r = simulate_linear(&sys, &roads, &time_s, Hold::First).unwrap();
            let h = freqresp(&sys, &[f_hz]).unwrap();
            let w = 2.0 * std::f64::consts::PI * f_hz;
            let tol = (w * dt).powi(2) / 6.0 + 1e-9;
            let per_period = (1.0 / (f_hz * dt)).round() as usize;
            for (i, ch) in sys.outputs().iter().enumerate() {
                // sin(ωt) = Re(−j e^{jωt}): the response phasor is −j·H·X.
                let want = h.at(0, i, 0) * c64::new(0.0, -amp);
                let got = fundamental(&r.time_s, &r.values[i], f_hz, per_period);
                // Outputs with a road feedthrough (wheel acceleration, tyre load) are small
                // differences of D·u and C·x; the hold error scales with the terms, not the net.
                let scale = want.norm() + sys.d()[(i, 0)].abs() * amp;
                assert!(
                    (got - want).norm() <= tol * scale + 1e-15,
                    "{path} {} at {f_hz} Hz: {got} vs {want}",
                    ch.name
                );
            }
        }
    }
}

#[test]
fn step_response_settles_at_the_dc_gain() {
    // After 30 s every mode has decayed by e^{-39}; final values equal H(0)·h exactly.
    for path in ["data/zhang2016_table1.json", "data/patil2012_lab_rig.json"] {
        let model = Model::from_file(&common::repo_path(path)).unwrap();
        let sys = model.state_space(None).unwrap();
        let height = 0.05;
        let mut roads = vec![RoadSignal::Flat; sys.inputs().len()];
        roads[0] = RoadSignal::Step {
            height_m: height,
            start_s: 0.0,
            rise_s: 0.0,
        };
        let r =
            simulate_linear(&sys, &roads, &time_grid(30.0, 0.005).unwrap(), Hold::First).unwrap();
        let dc = evaluate_at(&sys, c64::new(0.0, 0.0)).unwrap();
        for (i, ch) in sys.outputs().iter().enumerate() {
            let last = *r.values[i].last().unwrap();
            let want = dc[(i, 0)].re * height;
            let peak = max_abs(&r.values[i]);
            assert!(
                (last - want).abs() <= 1e-9 * want.abs().max(peak),
                "{path} {}: {last} vs {want}",
                ch.name
            );
        }
        // The body ends at the step height (springs carry no static load change).
        let body = r.series("body_disp").unwrap();
        let want_body = if sys.inputs().len() == 1 {
            height
        } else {
            dc[(0, 0)].re * height
        };
        assert!((body.last().unwrap() - want_body).abs() < 1e-9);
    }
}

#[test]
fn zero_order_hold_is_exact_for_a_held_input() {
    // A step at t = 0 is constant, so ZOH and FOH give the same samples.
    let sys = Model::zhang2016().state_space(None).unwrap();
    let roads = vec![
        RoadSignal::Step {
            height_m: 0.02,
            start_s: 0.0,
            rise_s: 0.0,
        },
        RoadSignal::Flat,
    ];
    let t = time_grid(1.0, 0.004).unwrap();
    let a = simulate_linear(&sys, &roads, &t, Hold::First).unwrap();
    let b = simulate_linear(&sys, &roads, &t, Hold::Zero).unwrap();
    for c in 0..a.channels.len() {
        let peak = max_abs(&a.values[c]).max(1e-300);
        for k in 0..t.len() {
            assert!((a.values[c][k] - b.values[c][k]).abs() <= 1e-12 * peak);
        }
    }
}

#[test]
fn road_signals_match_their_closed_forms() {
    // Zhang eq. (20): peak V_m at τ = 2/(γω₀).
    let pulse = RoadSignal::parse("pulse").unwrap();
    let t_peak = 2.0 / (3.0 * 10.4);
    assert!((pulse.value(t_peak) - 0.02).abs() < 1e-15);
    assert!(pulse.rate(t_peak).abs() < 1e-12);
    assert!(pulse.value(-0.1) == 0.0 && pulse.value(10.0) < 1e-10);
    // Rates against central differences (error ~ h² x''' ≈ 1e-9 relative at h = 1e-6).
    let specs = [
        "pulse",
        "sine:amp_m=0.025,freq_hz=1.5,phase_deg=30",
        "step:height_m=0.05,start_s=0.1,rise_s=0.05",
        "bump:height_m=0.08,length_m=0.5,speed_m_s=5,start_s=0.2",
        "pothole:depth_m=0.04,length_m=0.6,speed_m_s=10",
        "iso8608:class=D,speed_m_s=15,seed=7,waves=300",
    ];
    for spec in specs {
        let r = RoadSignal::parse(spec).unwrap();
        let scale = (0..2000)
            .map(|k| r.rate(k as f64 * 1e-3).abs())
            .fold(0.0, f64::max);
        for k in 1..400 {
            let t = 0.00537 * k as f64;
            if r.breakpoints(3.0).iter().any(|b| (b - t).abs() < 1e-5) {
                continue;
            }
            let h = 1e-6;
            let fd = (r.value(t + h) - r.value(t - h)) / (2.0 * h);
            assert!(
                (fd - r.rate(t)).abs() <= 1e-6 * scale,
                "{spec} at {t}: {fd} vs {}",
                r.rate(t)
            );
        }
    }
    // A bump rises to its height halfway across; a pothole goes down.
    let bump = RoadSignal::parse("bump:height_m=0.08,length_m=0.5,speed_m_s=5").unwrap();
    assert!((bump.value(0.05) - 0.08).abs() < 1e-15);
    let hole = RoadSignal::parse("pothole:depth_m=0.04,length_m=0.6,speed_m_s=10").unwrap();
    assert!((hole.value(0.03) + 0.04).abs() < 1e-15);
    // The delayed copy is the same road later.
    let d = RoadSignal::Delayed {
        road: Box::new(pulse.clone()),
        delay_s: 0.25,
    };
    assert_eq!(d.value(0.25 + t_peak), pulse.value(t_peak));
}

#[test]
fn iso8608_profile_has_the_class_variance_and_repeats() {
    // Σ a_i²/2 over the band is the midpoint rule for ∫ G_d(n) dn = G_d(n0) n0² (1/n_lo − 1/n_hi)
    // (w = 2); with 20 000 waves the midpoint error is < 1e-4 relative.
    let p = RandomProfile::new('C', 20.0, 3, 20_000).unwrap();
    let g = RoadSpectrum::class('C').unwrap();
    let (lo, hi) = ISO8608_BAND_CYCLES_PER_M;
    let want = g.spatial_psd(0.1) * 0.01 * (1.0 / lo - 1.0 / hi);
    assert!(
        (p.variance_m2() - want).abs() <= 1e-4 * want,
        "{} vs {want}",
        p.variance_m2()
    );
    let a = RoadSignal::parse("iso8608:class=C,speed_m_s=20,seed=3").unwrap();
    let b = RoadSignal::parse("iso8608:class=C,speed_m_s=20,seed=3").unwrap();
    let c = RoadSignal::parse("iso8608:class=C,speed_m_s=20,seed=4").unwrap();
    assert_eq!(a.value(1.234), b.value(1.234));
    assert_ne!(a.value(1.234), c.value(1.234));
    // The sample variance over a long run is close to the theoretical one (statistical: 600 s
    // at 20 m/s is ~130 of the longest wavelengths, so ±25 % is > 3 σ).
    let var: f64 = (0..60_000)
        .map(|k| a.value(k as f64 * 0.01).powi(2))
        .sum::<f64>()
        / 60_000.0;
    assert!(
        (var / want - 1.0).abs() < 0.25,
        "sample variance {var} vs {want}"
    );
}

#[test]
fn spec_errors_name_the_key_and_the_rule() {
    let cases = [
        ("wobble", "unknown road kind 'wobble'"),
        ("sine:amp_m=0.01", "needs freq_hz"),
        ("sine:amp_m=0.01,freq_hz=-2", "must be a positive"),
        (
            "sine:amp_m=0.01,freq_hz=2,colour=red",
            "unknown key 'colour'",
        ),
        ("step:height_m=abc", "is not a number"),
        ("iso8608:class=Q", "must be one of A-H"),
        ("pulse:vm_m=0.02,vm_m=0.03", "given twice"),
        ("bump:height_m=0.05,length_m=0.5", "needs speed_m_s"),
        ("sine:amp_m", "is not key=value"),
    ];
    for (spec, want) in cases {
        let e = RoadSignal::parse(spec).unwrap_err().to_string();
        assert!(e.contains(want), "{spec}: {e}");
    }
}

#[test]
fn tabulated_random_profile_equals_the_sum_of_cosines() {
    // The Hermite table (ω_max·h = 0.1) against the direct sum at off-node times: the bound is
    // (ω_max h)⁴/384 ≈ 3e-7 of the shortest wave, so 1e-6 of the profile's σ (and 1e-5 of the
    // rate's σ, one power of ω_max h looser) has margin.
    let mut p = RandomProfile::new('C', 20.0, 5, 500).unwrap();
    let direct = p.clone();
    p.tabulate(10.0).unwrap();
    let sigma = p.variance_m2().sqrt();
    let mut sigma_rate = 0.0;
    let mut worst: (f64, f64) = (0.0, 0.0);
    for k in 0..20_000 {
        let t = 0.000_498_7 * k as f64;
        let (x, v) = RoadSignal::Random(p.clone()).value_rate(t);
        let (xd, vd) = direct.direct_value_rate(t);
        sigma_rate += vd * vd / 20_000.0;
        worst = (worst.0.max((x - xd).abs()), worst.1.max((v - vd).abs()));
    }
    let sigma_rate = f64::sqrt(sigma_rate);
    assert!(
        worst.0 <= 1e-6 * sigma,
        "value: {:e} of σ {sigma:e}",
        worst.0
    );
    assert!(
        worst.1 <= 1e-5 * sigma_rate,
        "rate: {:e} of σ {sigma_rate:e}",
        worst.1
    );
    // Beyond the table the direct sum takes over.
    let (x, _) = RoadSignal::Random(p.clone()).value_rate(12.0);
    assert_eq!(x, direct.direct_value_rate(12.0).0);
}

#[test]
fn a_run_on_a_random_road_uses_the_table_and_agrees_with_the_direct_sum() {
    // scenario::simulate tabulates the road (and shares it with the delayed rear); the exact
    // linear route (same cubic hold) on untabulated roads must agree to 1e-7 of each output's
    // peak (the table's Hermite error is ~3e-7 of the shortest wave, far less of the response).
    use ridelab::time::scenario::{road_inputs, simulate, RearRoad, Suspension};
    let model = Model::zhang2016();
    let front = RoadSignal::parse("iso8608:class=C,speed_m_s=20,seed=2,waves=300").unwrap();
    let roads = road_inputs(&model, front, RearRoad::Delayed { speed_m_s: None }).unwrap();
    let t = time_grid(3.0, 0.002).unwrap();
    let fast = simulate(&model, &Suspension::Design(None), roads.clone(), &t).unwrap();
    let slow = simulate_linear(&model.state_space(None).unwrap(), &roads, &t, Hold::Cubic).unwrap();
    for (c, ch) in slow.channels.iter().enumerate() {
        let peak = max_abs(&slow.values[c]).max(1e-300);
        for k in 0..t.len() {
            assert!(
                (fast.values[c][k] - slow.values[c][k]).abs() <= 1e-7 * peak,
                "{}",
                ch.name
            );
        }
    }
}
