//! Building a system from one's own matrices: every shape, name and value mistake that once
//! answered silently (or panicked) is an error naming the matrix; a well-formed system answers
//! the closed form.

use ridelab::faer::{mat, Mat};
use ridelab::{c64, freqresp, Error, HalfCarDesign, Model, QuarterCar, StateSpace, Vehicle};
use ridelab::{Input, Output};

fn spring_mass() -> (Mat<f64>, Mat<f64>, Mat<f64>, Mat<f64>) {
    // m x'' + c x' + k x = F with m = 2 kg, c = 3 N s/m, k = 800 N/m
    (
        mat![[0.0, 1.0], [-400.0, -1.5]],
        mat![[0.0], [0.5]],
        mat![[1.0, 0.0]],
        mat![[0.0]],
    )
}

fn refused(result: Result<StateSpace, Error>, names: &str) -> String {
    match result {
        Ok(_) => panic!("answered; expected an error naming {names}"),
        Err(e) => {
            let msg = e.to_string();
            assert!(msg.starts_with(names), "{msg:?} should name {names}");
            msg
        }
    }
}

#[test]
fn a_built_system_answers_the_closed_form() {
    let (a, b, c, d) = spring_mass();
    let sys = StateSpace::new(a, b, c, d)
        .unwrap()
        .with_inputs(["force"])
        .unwrap()
        .with_outputs(["position"])
        .unwrap()
        .with_states(["x", "v"])
        .unwrap();
    let f = [0.0, 1.0, 3.183, 10.0];
    let h = freqresp(&sys, &f).unwrap();
    for (k, &fk) in f.iter().enumerate() {
        let w = 2.0 * std::f64::consts::PI * fk;
        let exact = c64::new(1.0, 0.0) / c64::new(800.0 - 2.0 * w * w, 3.0 * w);
        let got = h.at(k, 0, 0);
        // one LU solve on a 2-state system: 1e-13 relative is 100x its rounding
        assert!(
            (got - exact).norm() <= 1e-13 * exact.norm(),
            "f = {fk}: {got} vs {exact}"
        );
    }
    assert_eq!(
        h.channel(Output("position"), Input("force")).unwrap()[0],
        h.at(0, 0, 0)
    );
    assert_eq!(sys.states()[1].name, "v");
}

#[test]
fn default_names_are_u_y_x() {
    let sys = StateSpace::new(
        Mat::from_fn(3, 3, |i, j| if i == j { -1.0 } else { 0.0 }),
        Mat::zeros(3, 2),
        Mat::zeros(1, 3),
        Mat::zeros(1, 2),
    )
    .unwrap();
    let names = |ch: &[ridelab::Channel]| ch.iter().map(|c| c.name.to_string()).collect::<Vec<_>>();
    assert_eq!(names(sys.inputs()), ["u0", "u1"]);
    assert_eq!(names(sys.outputs()), ["y0"]);
    assert_eq!(names(sys.states()), ["x0", "x1", "x2"]);
}

#[test]
fn shape_mistakes_are_refused_naming_the_matrix() {
    let (a, b, c, d) = spring_mass();
    // B with 3 rows for a 2x2 A (once answered, the extra row ignored)
    refused(
        StateSpace::new(a.clone(), Mat::zeros(3, 1), c.clone(), d.clone()),
        "B = 3x1",
    );
    // B with too few rows (once panicked)
    refused(
        StateSpace::new(a.clone(), Mat::zeros(1, 1), c.clone(), d.clone()),
        "B = 1x1",
    );
    // a 2x2 D on a 1x1 system (once answered)
    refused(
        StateSpace::new(a.clone(), b.clone(), c.clone(), Mat::zeros(2, 2)),
        "D = 2x2",
    );
    // a 0x0 D (once panicked)
    refused(
        StateSpace::new(a.clone(), b.clone(), c.clone(), Mat::zeros(0, 0)),
        "D = 0x0",
    );
    refused(
        StateSpace::new(Mat::zeros(2, 3), b.clone(), c.clone(), d.clone()),
        "A = 2x3",
    );
    refused(
        StateSpace::new(
            Mat::zeros(0, 0),
            Mat::zeros(0, 1),
            Mat::zeros(1, 0),
            d.clone(),
        ),
        "A = 0x0",
    );
    refused(
        StateSpace::new(a.clone(), b.clone(), Mat::zeros(1, 3), d.clone()),
        "C = 1x3",
    );
    refused(
        StateSpace::new(a.clone(), Mat::zeros(2, 0), c.clone(), Mat::zeros(1, 0)),
        "B = 2x0",
    );
    let sys = StateSpace::new(a, b, c, d).unwrap();
    assert!(sys.clone().with_e(Mat::zeros(1, 1)).is_ok());
    match sys.with_e(Mat::zeros(2, 1)) {
        Err(e) => assert!(e.to_string().starts_with("E = 2x1"), "{e}"),
        Ok(_) => panic!("E of the wrong shape answered"),
    }
}

#[test]
fn name_mistakes_are_refused() {
    let (a, b, c, d) = spring_mass();
    let sys = StateSpace::new(a, b, c, d).unwrap();
    // an inputs list shorter than B's columns once dropped inputs silently
    let two_inputs = StateSpace::new(
        mat![[-1.0]],
        mat![[1.0, 2.0]],
        mat![[1.0]],
        mat![[0.0, 0.0]],
    )
    .unwrap();
    refused(two_inputs.with_inputs(["road"]), "inputs = 1 names");
    // an empty states list once answered
    refused(sys.clone().with_states(Vec::<&str>::new()), "states = []");
    refused(sys.clone().with_states(["x"]), "states = 1 names");
    refused(sys.clone().with_states(["x", "x"]), "states[1] = x");
    refused(sys.clone().with_outputs([" "]), "outputs[0]");
    assert!(sys.with_outputs(["y"]).is_ok());
}

#[test]
fn non_finite_entries_are_refused_naming_the_entry() {
    let (mut a, b, c, d) = spring_mass();
    a[(1, 0)] = f64::NAN;
    refused(
        StateSpace::new(a, b.clone(), c.clone(), d.clone()),
        "A[1, 0] = NaN",
    );
    let (a, _, _, _) = spring_mass();
    let mut d2 = d.clone();
    d2[(0, 0)] = f64::INFINITY;
    refused(StateSpace::new(a, b, c, d2), "D[0, 0] = inf");
}

/// A 5-mass chain with Rayleigh damping C = αM + βK: ω_i² are the eigenvalues of M⁻¹K
/// (nalgebra, symmetric form M^-1/2 K M^-1/2) and ζ_i = α/(2ω_i) + βω_i/2 exactly.
#[test]
fn damp_matches_rayleigh_damping_closed_form() {
    let n = 5;
    let masses = [3.0, 1.0, 40.0, 0.5, 7.0];
    let springs = [2e3, 5e4, 1e3, 8e5, 3e2, 6e3]; // ground-m0, m0-m1, ..., m4-ground
    let mut k = Mat::<f64>::zeros(n, n);
    for (s, &ks) in springs.iter().enumerate() {
        let (i, j) = (s.checked_sub(1), (s < n).then_some(s));
        for (p, q) in [(i, i), (j, j)] {
            if let (Some(p), Some(q)) = (p, q) {
                k[(p, q)] += ks;
            }
        }
        if let (Some(i), Some(j)) = (i, j) {
            k[(i, j)] -= ks;
            k[(j, i)] -= ks;
        }
    }
    let (alpha, beta) = (0.8, 2e-4);
    let a = Mat::from_fn(2 * n, 2 * n, |r, c| match (r < n, c < n) {
        (true, true) => 0.0,
        (true, false) => f64::from(u8::from(c - n == r)),
        (false, true) => -k[(r - n, c)] / masses[r - n],
        (false, false) => {
            let (i, j) = (r - n, c - n);
            -(alpha * f64::from(u8::from(i == j)) * masses[i] + beta * k[(i, j)]) / masses[i]
        }
    });
    let sys = StateSpace::new(
        a,
        Mat::from_fn(2 * n, 1, |r, _| f64::from(u8::from(r == n))),
        Mat::from_fn(1, 2 * n, |_, c| f64::from(u8::from(c == 0))),
        Mat::zeros(1, 1),
    )
    .unwrap();
    let sym = nalgebra::DMatrix::from_fn(n, n, |i, j| k[(i, j)] / (masses[i] * masses[j]).sqrt());
    let mut w2: Vec<f64> = sym.symmetric_eigen().eigenvalues.iter().copied().collect();
    w2.sort_by(f64::total_cmp);
    let poles = ridelab::lti::damp(&sys).unwrap();
    let mut underdamped: Vec<_> = poles.iter().filter(|p| p.pole.im > 0.0).collect();
    underdamped.sort_by(|x, y| x.natural_freq_rad_s.total_cmp(&y.natural_freq_rad_s));
    assert_eq!(underdamped.len(), n, "{poles:?}");
    for (p, w2) in underdamped.iter().zip(&w2) {
        let w = w2.sqrt();
        let zeta = alpha / (2.0 * w) + beta * w / 2.0;
        // eigenvalues of a 10-state A whose entries span 6 decades: 1e-9 relative is far above
        // ε·κ and far below any physical difference
        assert!(
            (p.natural_freq_rad_s - w).abs() <= 1e-9 * w,
            "{} vs {w}",
            p.natural_freq_rad_s
        );
        assert!(
            (p.damping_ratio.unwrap() - zeta).abs() <= 1e-9,
            "{:?} vs {zeta}",
            p.damping_ratio
        );
        let tau = 1.0 / (zeta * w);
        assert!((p.time_constant_s.unwrap() - tau).abs() <= 1e-9 * tau);
        assert!((p.natural_freq_hz - w / std::f64::consts::TAU).abs() <= 1e-9 * w);
    }
}

#[test]
fn damp_marks_undamped_free_and_growing_poles() {
    // an undamped oscillator (ω = 3), a free integrator and a growing real pole (+2)
    let a = mat![
        [0.0, 1.0, 0.0, 0.0],
        [-9.0, 0.0, 0.0, 0.0],
        [0.0, 0.0, 0.0, 0.0],
        [0.0, 0.0, 0.0, 2.0]
    ];
    let sys = StateSpace::new(
        a,
        Mat::from_fn(4, 1, |_, _| 1.0),
        Mat::from_fn(1, 4, |_, _| 1.0),
        Mat::zeros(1, 1),
    )
    .unwrap();
    let poles = ridelab::lti::damp(&sys).unwrap();
    assert_eq!(poles.len(), 4);
    let free = poles[0];
    assert_eq!(free.natural_freq_hz, 0.0);
    assert_eq!(free.damping_ratio, None);
    assert_eq!(free.time_constant_s, None);
    let growing = poles[1];
    assert!((growing.pole.re - 2.0).abs() < 1e-14);
    assert_eq!(growing.damping_ratio, Some(-1.0));
    assert!((growing.time_constant_s.unwrap() + 0.5).abs() < 1e-14);
    for p in &poles[2..] {
        assert!((p.natural_freq_rad_s - 3.0).abs() < 1e-14);
        assert_eq!(p.damping_ratio, Some(0.0), "{p:?}");
        assert_eq!(p.time_constant_s, None);
    }
    assert!(poles[2].pole.im > 0.0, "upper half of a pair first");
    let table = ridelab::lti::DampReport(&poles).to_string();
    assert_eq!(table.lines().count(), 5, "{table}");
}

/// A car built in code is held to the model file's rules (once a negative mass answered).
#[test]
fn models_built_in_code_are_validated() {
    let Vehicle::HalfCar(car) = Model::zhang2016().vehicle else {
        unreachable!("Zhang's car is a half car")
    };
    let mut bad = car.clone();
    bad.rear.unsprung_mass_kg = -40.0;
    let msg = bad
        .state_space(HalfCarDesign::Coupled)
        .unwrap_err()
        .to_string();
    assert!(
        msg.contains("half_car.rear.unsprung_mass_kg = -40") && msg.contains("must be > 0"),
        "{msg}"
    );
    let mut bad = car.clone();
    bad.dual_damper_gain_kg_m = Some(f64::NAN);
    assert!(bad
        .validate()
        .unwrap_err()
        .to_string()
        .contains("dual_damper_gain_kg_m"));
    let quarter = QuarterCar {
        sprung_mass_kg: -300.0,
        unsprung_mass_kg: 40.0,
        spring_stiffness_n_per_m: 20_000.0,
        damping_n_s_per_m: 1_500.0,
        tyre_stiffness_n_per_m: 200_000.0,
        tyre_damping_n_s_per_m: 0.0,
    };
    let msg = quarter.state_space().unwrap_err().to_string();
    assert!(msg.contains("quarter_car.sprung_mass_kg = -300"), "{msg}");
    let model = Model {
        vehicle: Vehicle::QuarterCar(quarter.clone()),
        ..Model::zhang2016()
    };
    assert!(model.state_space(None).is_err());
    let good = QuarterCar {
        sprung_mass_kg: 300.0,
        ..quarter
    };
    assert!(good.state_space().is_ok());
    assert!(car.state_space(HalfCarDesign::DualDamper).is_ok());
}

#[test]
fn a_frequency_response_serialises_with_its_values() {
    let sys = Model::zhang2016().state_space(Some("coupled")).unwrap();
    let f = [0.5, 1.0, 8.0];
    let h = freqresp(&sys, &f).unwrap();
    let v = serde_json::to_value(&h).unwrap();
    let responses = v["responses"].as_array().unwrap();
    assert_eq!(responses.len(), sys.outputs().len() * sys.inputs().len());
    let want = h
        .channel(Output("pitch_accel"), Input("road_rear"))
        .unwrap();
    let got = responses
        .iter()
        .find(|r| r["output"] == "pitch_accel" && r["input"] == "road_rear")
        .unwrap();
    for (k, z) in want.iter().enumerate() {
        assert_eq!(got["re"][k].as_f64().unwrap(), z.re);
        assert_eq!(got["im"][k].as_f64().unwrap(), z.im);
    }
    assert_eq!(got["unit"], "rad/s^2 per m");
    assert_eq!(v["freq_hz"][2], 8.0);
}

fn siso(a: Mat<f64>, b: Mat<f64>, c: Mat<f64>) -> StateSpace {
    StateSpace::new(a, b, c, Mat::zeros(1, 1))
        .unwrap()
        .with_inputs(["u"])
        .unwrap()
        .with_outputs(["y"])
        .unwrap()
}

#[test]
fn bode_phase_starts_on_the_asymptotic_branch() {
    use ridelab::analysis::bode::{bode, bode_with, PhaseBranch};
    let f = [0.01, 0.1, 1.0];
    let io = (Output("y"), Input("u"));
    // 1/s²: −180° throughout, as MATLAB and python-control draw it (the principal value is +180°)
    let double = siso(
        mat![[0.0, 1.0], [0.0, 0.0]],
        mat![[0.0], [1.0]],
        mat![[1.0, 0.0]],
    );
    let b = bode(&double, io.0, io.1, &f).unwrap();
    assert!(
        b.phase_deg.iter().all(|p| (p + 180.0).abs() < 1e-9),
        "{:?}",
        b.phase_deg
    );
    let principal = bode_with(&double, io.0, io.1, &f, PhaseBranch::Principal).unwrap();
    assert!((principal.phase_deg[0] - 180.0).abs() < 1e-9);
    // −1/s: +90°
    let negative = siso(mat![[0.0]], mat![[1.0]], mat![[-1.0]]);
    let b = bode(&negative, io.0, io.1, &f).unwrap();
    assert!((b.phase_deg[0] - 90.0).abs() < 1e-9, "{:?}", b.phase_deg);
    // a lag 1/(s + 1) stays near 0°, and Near(−360) moves it a turn down
    let lag = siso(mat![[-1.0]], mat![[1.0]], mat![[1.0]]);
    let b = bode(&lag, io.0, io.1, &f).unwrap();
    let want = -(2.0 * std::f64::consts::PI * 0.01_f64).atan().to_degrees();
    assert!((b.phase_deg[0] - want).abs() < 1e-9);
    let b = bode_with(&lag, io.0, io.1, &f, PhaseBranch::Near(-360.0)).unwrap();
    assert!((b.phase_deg[0] - want + 360.0).abs() < 1e-9);
}

#[test]
fn grids_in_rad_s_keep_their_values_and_evaluate_in_hz() {
    use ridelab::lti::{FrequencyGrid, FrequencyUnit, Spacing};
    let (a, b, c, d) = spring_mass();
    let sys = StateSpace::new(a, b, c, d).unwrap();
    let w = FrequencyGrid::spaced_rad_s(1.0, 100.0, 7, Spacing::Log).unwrap();
    assert_eq!(w.unit(), FrequencyUnit::RadPerS);
    let values = w.freq_rad_s();
    assert_eq!((values[0], values[6]), (1.0, 100.0));
    assert_eq!(w.values(), values.as_slice());
    let h = freqresp(&sys, w.freq_hz()).unwrap();
    for (k, &wk) in values.iter().enumerate() {
        let exact = c64::new(1.0, 0.0) / c64::new(800.0 - 2.0 * wk * wk, 3.0 * wk);
        assert!((h.at(k, 0, 0) - exact).norm() <= 1e-13 * exact.norm());
    }
    let hz = FrequencyGrid::linear(0.0, 2.0, 3).unwrap();
    assert_eq!(hz.unit(), FrequencyUnit::Hz);
    assert!((hz.freq_rad_s()[1] - std::f64::consts::TAU).abs() < 1e-15);
    let err = FrequencyGrid::list_rad_s(vec![1.0, -3.0])
        .unwrap_err()
        .to_string();
    assert!(err.contains("w_rad_s") && err.contains("rad/s"), "{err}");
}

#[test]
fn a_negative_double_integrator_starts_at_zero_degrees() {
    use ridelab::analysis::bode::bode;
    let neg = siso(
        mat![[0.0, 1.0], [0.0, 0.0]],
        mat![[0.0], [1.0]],
        mat![[-1.0, 0.0]],
    );
    let b = bode(&neg, Output("y"), Input("u"), &[0.1, 1.0]).unwrap();
    assert!(
        b.phase_deg.iter().all(|p| p.abs() < 1e-9),
        "{:?}",
        b.phase_deg
    );
}

/// σ(H) against nalgebra's complex SVD of the same H (a second SVD), and σ₁ ≥ every |H_ij|.
#[test]
fn singular_values_match_a_second_svd() {
    let sys = Model::zhang2016().state_space(Some("dual_damper")).unwrap();
    let f = [0.0, 0.7, 1.3, 9.5, 20.0];
    let s = ridelab::lti::sigma(&sys, &f).unwrap();
    let h = freqresp(&sys, &f).unwrap();
    let (ny, nu) = (sys.outputs().len(), sys.inputs().len());
    for k in 0..f.len() {
        let m = nalgebra::DMatrix::from_fn(ny, nu, |i, j| {
            let z = h.at(k, i, j);
            nalgebra::Complex::new(z.re, z.im)
        });
        let mut want: Vec<f64> = m.singular_values().iter().copied().collect();
        want.sort_by(|a, b| b.total_cmp(a));
        assert_eq!(s.values[k].len(), nu.min(ny));
        for (got, want) in s.values[k].iter().zip(&want) {
            // two backward-stable SVDs of the same matrix agree to ε·σ₁ times a small factor
            assert!(
                (got - want).abs() <= 1e-12 * want.max(s.values[k][0]),
                "{got} vs {want}"
            );
        }
        let largest_entry = (0..ny)
            .flat_map(|i| (0..nu).map(move |j| (i, j)))
            .map(|(i, j)| h.at(k, i, j).norm())
            .fold(0.0, f64::max);
        assert!(s.values[k][0] >= largest_entry * (1.0 - 1e-12));
    }
}

/// Every entry of the transfer-function matrix evaluated (as zeros, poles and gain) at j2πf is
/// the frequency response there.
#[test]
fn the_transfer_function_matrix_is_every_channel() {
    let sys = Model::zhang2016().state_space(Some("coupled")).unwrap();
    let tfs = ridelab::lti::TransferFunction::matrix(&sys);
    let mut refused = Vec::new();
    assert_eq!(tfs.len(), sys.outputs().len());
    let f = [0.3, 1.1, 7.0];
    let h = freqresp(&sys, &f).unwrap();
    for (i, row) in tfs.iter().enumerate() {
        assert_eq!(row.len(), sys.inputs().len());
        for (j, tf) in row.iter().enumerate() {
            let tf = match tf {
                Ok(tf) => tf,
                Err(e) => {
                    let name = format!("{}/{}", sys.outputs()[i].name, sys.inputs()[j].name);
                    assert!(e.to_string().contains(&name), "{e}");
                    refused.push(name);
                    continue;
                }
            };
            assert_eq!(tf.output, sys.outputs()[i].name);
            assert_eq!(tf.input, sys.inputs()[j].name);
            for (k, &fk) in f.iter().enumerate() {
                let want = h.at(k, i, j);
                let got = tf.eval_zpk(c64::new(0.0, std::f64::consts::TAU * fk));
                // zeros and poles from eigen-solves: 1e-8 relative is what their conditioning
                // allows on this car, far from any sign or index error
                assert!(
                    (got - want).norm() <= 1e-8 * want.norm().max(1e-300),
                    "{}/{} at {fk} Hz: {got} vs {want}",
                    tf.output,
                    tf.input
                );
            }
        }
    }
    // one cross channel of the coupled car (rear road to front wheel acceleration) has zeros
    // too ill-conditioned for a real gain (imaginary part 5e-6 of it) and is refused; every
    // other channel stands
    assert_eq!(refused, ["front_wheel_accel/road_rear"]);
}

/// Two outputs of 1/(s+1), 1/(s+3), 1/(s+5) modes whose numerators 4(s+2)(s+3) and
/// −2(s+1)(s+2) share only s = −2: the tall system's one transmission zero; its dual (wide)
/// has the same; unrelated outputs have none; a pencil rank deficient everywhere is refused.
#[test]
fn non_square_systems_have_the_shared_zeros() {
    use ridelab::lti::transmission_zeros;
    let a = mat![[-1.0, 0.0, 0.0], [0.0, -3.0, 0.0], [0.0, 0.0, -5.0]];
    let b = mat![[1.0], [1.0], [1.0]];
    let c = mat![[1.0, 0.0, 3.0], [0.0, 1.0, -3.0]];
    let tall = StateSpace::new(a.clone(), b.clone(), c.clone(), Mat::zeros(2, 1)).unwrap();
    let z = transmission_zeros(&tall).unwrap();
    assert!(!z.identically_zero);
    assert_eq!(z.finite.len(), 1, "{:?}", z.finite);
    // a well-conditioned zero of a 3-state pencil: 1e-9 is far above ε·κ
    assert!(
        (z.finite[0] - c64::new(-2.0, 0.0)).norm() < 1e-9,
        "{:?}",
        z.finite
    );
    let wide = StateSpace::new(
        a.transpose().to_owned(),
        c.transpose().to_owned(),
        b.transpose().to_owned(),
        Mat::zeros(1, 2),
    )
    .unwrap();
    let zw = transmission_zeros(&wide).unwrap();
    assert_eq!(zw.finite.len(), 1);
    assert!((zw.finite[0] - c64::new(-2.0, 0.0)).norm() < 1e-9);
    // numerators 4(s+2)(s+3) and (s+1)(s+5): no common root, every mode observable: no zeros
    let c_free = mat![[1.0, 0.0, 3.0], [0.0, 1.0, 0.0]];
    let free = StateSpace::new(a.clone(), b.clone(), c_free, Mat::zeros(2, 1)).unwrap();
    assert!(transmission_zeros(&free).unwrap().finite.is_empty());
    // the same output twice changes nothing (the pencil's column rank is what drops)
    let c_dup = mat![[1.0, 0.0, 3.0], [2.0, 0.0, 6.0], [0.0, 1.0, -3.0]];
    let dup = StateSpace::new(a.clone(), b.clone(), c_dup.clone(), Mat::zeros(3, 1)).unwrap();
    let zd = transmission_zeros(&dup).unwrap();
    assert_eq!(zd.finite.len(), 1);
    assert!((zd.finite[0] - c64::new(-2.0, 0.0)).norm() < 1e-9);
    // the same input twice: the pencil is rank deficient for every s
    let b_dup = mat![[1.0, 1.0], [1.0, 1.0], [1.0, 1.0]];
    let dup = StateSpace::new(a, b_dup, c_dup, Mat::zeros(3, 2)).unwrap();
    let err = transmission_zeros(&dup).unwrap_err().to_string();
    assert!(err.contains("rank deficient"), "{err}");
}
