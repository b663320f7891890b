//! The multibody assembler against routes that share none of its code: M, C, K and the input
//! matrices from energy functions written out here (polarisation of the quadratic forms), the
//! presets against today's hand-written quarter and half car, the symmetric full car against
//! the half car, a free body against the generalised symmetric eigenproblem (nalgebra), the seat
//! against the 1-DOF base-excited closed form, and the file's rules.

use faer::Mat;
use nalgebra::DMatrix;
use num_complex::Complex64 as C;
use ridelab::lti::freqresp;
use ridelab::model::multibody::{Axis, End, Multibody};
use ridelab::second_order::MechanicalSystem;
use ridelab::{FullCar, Model, StateSpace, Vehicle};

use crate::common::{repo_path, run_cli, zhang};

fn model_of(vehicle: Vehicle) -> Model {
    Model {
        name: "test".into(),
        source: None,
        notes: None,
        assumptions: Default::default(),
        vehicle,
    }
}

fn full_car_file(rel: &str) -> FullCar {
    match Model::from_file(&repo_path(rel)).unwrap().vehicle {
        Vehicle::FullCar(f) => f,
        _ => panic!("{rel} is a full car"),
    }
}

/// max |a − b| over max(|b|, 1e-300): the relative difference of two matrices.
fn rel_diff(a: &Mat<f64>, b: &Mat<f64>) -> f64 {
    assert_eq!((a.nrows(), a.ncols()), (b.nrows(), b.ncols()));
    let mut scale = 0.0f64;
    let mut diff = 0.0f64;
    for i in 0..a.nrows() {
        for j in 0..a.ncols() {
            scale = scale.max(b[(i, j)].abs());
            diff = diff.max((a[(i, j)] - b[(i, j)]).abs());
        }
    }
    diff / scale.max(1e-300)
}

/// The Hessian of a quadratic form by polarisation, exact up to rounding:
/// H_ij = f(e_i + e_j) − f(e_i) − f(e_j) for f = ½ xᵀ H x.
fn hessian(n: usize, f: &dyn Fn(&[f64]) -> f64) -> DMatrix<f64> {
    let unit = |i: usize| {
        let mut e = vec![0.0; n];
        e[i] = 1.0;
        e
    };
    DMatrix::from_fn(n, n, |i, j| {
        let mut eij = unit(i);
        eij[j] += 1.0;
        if i == j {
            f(&unit(i)) * 2.0
        } else {
            f(&eij) - f(&unit(i)) - f(&unit(j))
        }
    })
}

fn to_faer(m: &DMatrix<f64>) -> Mat<f64> {
    Mat::from_fn(m.nrows(), m.ncols(), |i, j| m[(i, j)])
}

/// A deliberately lopsided full car: every corner different, both bars, a seat off-centre.
fn lopsided_full_car() -> FullCar {
    let mut f = full_car_file("data/full_car_seat.json");
    let corners = [
        &mut f.front_left,
        &mut f.front_right,
        &mut f.rear_left,
        &mut f.rear_right,
    ];
    for (k, c) in corners.into_iter().enumerate() {
        let s = 1.0 + 0.17 * k as f64;
        c.unsprung_mass_kg *= s;
        c.spring_stiffness_n_per_m *= 1.0 + 0.31 * k as f64;
        c.damping_n_s_per_m *= 2.0 - 0.23 * k as f64;
        c.tyre_stiffness_n_per_m *= 1.0 + 0.07 * k as f64;
        c.tyre_damping_n_s_per_m = 40.0 * k as f64;
    }
    f.front_track_m = 1.52;
    f.rear_track_m = 1.47;
    f.front_anti_roll_bar_n_per_m = 9000.0;
    f.rear_anti_roll_bar_n_per_m = 4000.0;
    f
}

/// The energy method, written from the vehicle's geometry alone: q = (z, roll, pitch, w_fl,
/// w_fr, w_rl, w_rr, s), u = the four road inputs. A body point (x, y) rises by
/// z + y·roll − x·pitch (roll + = right side down, pitch + = nose down).
fn full_car_by_energy(f: &FullCar) -> [DMatrix<f64>; 5] {
    let seat = f.seat.as_ref().unwrap();
    let n = 8;
    let (a, b) = (f.cg_to_front_axle_m, f.cg_to_rear_axle_m);
    let (tf, tr) = (f.front_track_m / 2.0, f.rear_track_m / 2.0);
    let xy = [(a, tf), (a, -tf), (-b, tr), (-b, -tr)];
    let corners = [&f.front_left, &f.front_right, &f.rear_left, &f.rear_right];
    let point = |q: &[f64], x: f64, y: f64| q[0] + y * q[1] - x * q[2];
    let travel = |q: &[f64], i: usize| point(q, xy[i].0, xy[i].1) - q[3 + i];
    // V over (q, u) stacked: 12 variables
    let v = |z: &[f64]| {
        let (q, u) = z.split_at(n);
        let mut e = 0.0;
        for i in 0..4 {
            e += 0.5 * corners[i].spring_stiffness_n_per_m * travel(q, i).powi(2);
            e += 0.5 * corners[i].tyre_stiffness_n_per_m * (q[3 + i] - u[i]).powi(2);
        }
        e += 0.5 * f.front_anti_roll_bar_n_per_m * (travel(q, 0) - travel(q, 1)).powi(2);
        e += 0.5 * f.rear_anti_roll_bar_n_per_m * (travel(q, 2) - travel(q, 3)).powi(2);
        e += 0.5 * seat.stiffness_n_per_m * (q[7] - point(q, seat.x_m, seat.y_m)).powi(2);
        e
    };
    // Rayleigh's dissipation function over (q', u')
    let d = |z: &[f64]| {
        let (q, u) = z.split_at(n);
        let mut e = 0.0;
        for i in 0..4 {
            e += 0.5 * corners[i].damping_n_s_per_m * travel(q, i).powi(2);
            e += 0.5 * corners[i].tyre_damping_n_s_per_m * (q[3 + i] - u[i]).powi(2);
        }
        e += 0.5 * seat.damping_n_s_per_m * (q[7] - point(q, seat.x_m, seat.y_m)).powi(2);
        e
    };
    let t = |q: &[f64]| {
        let mut e = 0.5 * f.body_mass_kg * q[0].powi(2)
            + 0.5 * f.roll_inertia_kg_m2 * q[1].powi(2)
            + 0.5 * f.pitch_inertia_kg_m2 * q[2].powi(2);
        for i in 0..4 {
            e += 0.5 * corners[i].unsprung_mass_kg * q[3 + i].powi(2);
        }
        e + 0.5 * seat.mass_kg * q[7].powi(2)
    };
    let hv = hessian(12, &v);
    let hd = hessian(12, &d);
    let m = hessian(n, &t);
    let k = hv.view((0, 0), (n, n)).into_owned();
    let c = hd.view((0, 0), (n, n)).into_owned();
    // M q'' + C q' + K q = K_i u + C_i u': K_i = −∂²V/∂q∂u
    let ki = -hv.view((0, n), (n, 4)).into_owned();
    let ci = -hd.view((0, n), (n, 4)).into_owned();
    [m, c, k, ki, ci]
}

#[test]
fn the_assembler_gives_the_full_cars_energy_method_matrices() {
    let f = lopsided_full_car();
    let model = model_of(Vehicle::FullCar(f.clone()));
    let sys = model.mechanical().unwrap();
    let [m, c, k, ki, ci] = full_car_by_energy(&f);
    let names = ["M", "C", "K", "K_i", "C_i"];
    let got = [
        &sys.mass,
        &sys.damping,
        &sys.stiffness,
        &sys.input_stiffness,
        &sys.input_damping,
    ];
    for ((name, g), want) in names.iter().zip(got).zip([m, c, k, ki, ci]) {
        let d = rel_diff(g, &to_faer(&want));
        // polarisation is exact up to a few roundings of O(k·x²) sums
        assert!(d < 1e-12, "{name}: relative difference {d:e}");
    }
    // and the check can fail: a sign flip in the roll lever shows
    let mut wrong = f.clone();
    wrong.front_track_m = -wrong.front_track_m;
    let [_, _, k_wrong, _, _] = full_car_by_energy(&wrong);
    assert!(rel_diff(&sys.stiffness, &to_faer(&k_wrong)) > 1e-3);
}

/// Today's (pre-assembler) quarter and half car, written out by hand.
fn hand_quarter_car(q: &ridelab::QuarterCar) -> [Mat<f64>; 5] {
    let (ms, mu) = (q.sprung_mass_kg, q.unsprung_mass_kg);
    let (ks, cs) = (q.spring_stiffness_n_per_m, q.damping_n_s_per_m);
    let (kt, ct) = (q.tyre_stiffness_n_per_m, q.tyre_damping_n_s_per_m);
    [
        faer::mat![[ms, 0.0], [0.0, mu]],
        faer::mat![[cs, -cs], [-cs, cs + ct]],
        faer::mat![[ks, -ks], [-ks, ks + kt]],
        faer::mat![[0.0], [kt]],
        faer::mat![[0.0], [ct]],
    ]
}

fn hand_half_car(h: &ridelab::HalfCar) -> [Mat<f64>; 5] {
    let (a, b) = (h.cg_to_front_axle_m, h.cg_to_rear_axle_m);
    let (f, r) = (&h.front, &h.rear);
    let tf = [1.0, -a, -1.0, 0.0];
    let tr = [1.0, b, 0.0, -1.0];
    let diag = |i: usize, j: usize, x: f64, y: f64| match (i, j) {
        (2, 2) => x,
        (3, 3) => y,
        _ => 0.0,
    };
    let k = Mat::from_fn(4, 4, |i, j| {
        f.spring_stiffness_n_per_m * tf[i] * tf[j]
            + r.spring_stiffness_n_per_m * tr[i] * tr[j]
            + diag(i, j, f.tyre_stiffness_n_per_m, r.tyre_stiffness_n_per_m)
    });
    let c = Mat::from_fn(4, 4, |i, j| {
        f.damping_n_s_per_m * tf[i] * tf[j]
            + r.damping_n_s_per_m * tr[i] * tr[j]
            + diag(i, j, f.tyre_damping_n_s_per_m, r.tyre_damping_n_s_per_m)
    });
    let masses = [
        h.body_mass_kg,
        h.pitch_inertia_kg_m2,
        f.unsprung_mass_kg,
        r.unsprung_mass_kg,
    ];
    let road = |x: f64, y: f64| {
        Mat::from_fn(4, 2, |i, j| match (i, j) {
            (2, 0) => x,
            (3, 1) => y,
            _ => 0.0,
        })
    };
    [
        Mat::from_fn(4, 4, |i, j| if i == j { masses[i] } else { 0.0 }),
        c,
        k,
        road(f.tyre_stiffness_n_per_m, r.tyre_stiffness_n_per_m),
        road(f.tyre_damping_n_s_per_m, r.tyre_damping_n_s_per_m),
    ]
}

fn with_matrices(sys: &MechanicalSystem, m: [Mat<f64>; 5]) -> MechanicalSystem {
    let [mass, damping, stiffness, input_stiffness, input_damping] = m;
    MechanicalSystem {
        mass,
        damping,
        stiffness,
        input_stiffness,
        input_damping,
        ..sys.clone()
    }
}

fn assert_same_realisation(got: &StateSpace, want: &StateSpace, what: &str) {
    for (name, g, w) in [
        ("A", got.a(), want.a()),
        ("B", got.b(), want.b()),
        ("C", got.c(), want.c()),
        ("D", got.d(), want.d()),
    ] {
        let d = rel_diff(g, w);
        assert!(d <= 1e-12, "{what}: {name} differs by {d:e}");
    }
}

#[test]
fn presets_through_the_assembler_equal_the_hand_written_cars() {
    let mut q = match Model::from_file(&repo_path("data/ali2023_quarter_car.json"))
        .unwrap()
        .vehicle
    {
        Vehicle::QuarterCar(q) => q,
        _ => unreachable!(),
    };
    q.tyre_damping_n_s_per_m = 150.0;
    let assembled = q.mechanical();
    let hand = with_matrices(&assembled, hand_quarter_car(&q));
    assert_same_realisation(
        &StateSpace::from_mechanical(&assembled).unwrap(),
        &StateSpace::from_mechanical(&hand).unwrap(),
        "quarter car",
    );
    // the quarter car's outputs are assembled too: travel, tyre deflection and load rows
    let row = |name: &str| {
        assembled
            .outputs
            .iter()
            .find(|o| o.channel.name == name)
            .unwrap()
    };
    assert_eq!(row("travel").disp, [1.0, -1.0]);
    assert_eq!(row("tyre_deflection").disp, [0.0, 1.0]);
    assert_eq!(row("tyre_deflection").input, [-1.0]);
    let kt = q.tyre_stiffness_n_per_m;
    assert_eq!(row("tyre_load").disp, [0.0, -kt]);
    assert_eq!(row("tyre_load").input_rate, [150.0]);

    let mut h = ridelab::HalfCar {
        cg_to_front_axle_m: 1.1,
        ..zhang()
    };
    h.rear.tyre_damping_n_s_per_m = 90.0;
    h.front.spring_stiffness_n_per_m = 21000.0;
    let assembled = h.mechanical(ridelab::HalfCarDesign::Coupled);
    let hand = with_matrices(&assembled, hand_half_car(&h));
    assert_same_realisation(
        &StateSpace::from_mechanical(&assembled).unwrap(),
        &StateSpace::from_mechanical(&hand).unwrap(),
        "half car",
    );
    // ...and a wrong hand matrix is caught: the pitch lever's sign
    let wrong = ridelab::HalfCar {
        cg_to_front_axle_m: -1.1,
        ..h.clone()
    };
    let bad = with_matrices(&assembled, hand_half_car(&wrong));
    let d = rel_diff(
        StateSpace::from_mechanical(&assembled).unwrap().a(),
        StateSpace::from_mechanical(&bad).unwrap().a(),
    );
    assert!(d > 1e-3);
}

/// The grid of the equivalence checks (0.1–20 Hz, the modes included).
fn grid() -> Vec<f64> {
    (0..200).map(|k| 0.1 + 0.1 * k as f64).collect()
}

#[test]
fn a_symmetric_full_car_under_equal_roads_is_the_half_car() {
    let full = Model::from_file(&repo_path("data/full_car.json")).unwrap();
    let half = Model::zhang2016();
    let fs = full.state_space(None).unwrap();
    let hs = half.state_space(Some("coupled")).unwrap();
    let (ff, hf) = (
        freqresp(&fs, &grid()).unwrap(),
        freqresp(&hs, &grid()).unwrap(),
    );
    let pairs = [
        ("body_accel", "body_accel"),
        ("pitch_accel", "pitch_accel"),
        ("front_left_travel", "front_travel"),
        ("rear_right_travel", "rear_travel"),
        ("front_left_body_accel", "front_body_accel"),
        ("rear_left_tyre_load", "rear_tyre_load"),
    ];
    let fi = |n: &str| fs.input_index(n).unwrap();
    for (fo, ho) in pairs {
        let (i, j) = (fs.output_index(fo).unwrap(), hs.output_index(ho).unwrap());
        for (axle, h_in) in [("front", 0), ("rear", 1)] {
            let (l, r) = (
                fi(&format!("road_{axle}_left")),
                fi(&format!("road_{axle}_right")),
            );
            for k in 0..grid().len() {
                let got = ff.at(k, i, l) + ff.at(k, i, r);
                let want = hf.at(k, j, h_in);
                let err = (got - want).norm() / want.norm().max(1e-12);
                // two realisations of the same equations, solved per frequency: rounding only
                assert!(
                    err < 1e-9,
                    "{fo} from the {axle} axle at {} Hz: {got} vs {want}",
                    grid()[k]
                );
                // antisymmetric roads: bounce and pitch see nothing
                if fo == "body_accel" || fo == "pitch_accel" {
                    let anti = (ff.at(k, i, l) - ff.at(k, i, r)).norm();
                    // rounding of two solves, against the symmetric response
                    assert!(
                        anti <= 1e-10 * got.norm(),
                        "{fo} under antisymmetric roads: {anti:e} against {}",
                        got.norm()
                    );
                }
            }
        }
    }
    // the antisymmetric check can fail: roll does respond
    let roll = fs.output_index("roll_accel").unwrap();
    let (l, r) = (fi("road_front_left"), fi("road_front_right"));
    assert!((ff.at(12, roll, l) - ff.at(12, roll, r)).norm() > 1e-3);
}

#[test]
fn a_free_body_on_springs_has_the_generalised_eigenproblems_modes() {
    // one body free in all six motions, a full inertia tensor, springs to ground along
    // different axes at different points; an actuator is the input
    let text = r#"{"multibody": {
      "bodies": [{"name": "block", "mass_kg": 40, "cg_m": [0.1, -0.2, 0.3],
        "inertia_kg_m2": {"tensor": [[3.0, -0.2, 0.1], [-0.2, 4.0, 0.3], [0.1, 0.3, 5.0]]},
        "dofs": ["surge", "sway", "heave", "roll", "pitch", "yaw"]}],
      "springs": [
        {"name": "s1", "from": {"body": "block", "at_m": [0.6, 0.4, 0.0]}, "to": "ground", "axis": [0, 0, 1], "stiffness_n_per_m": 2.0e4},
        {"name": "s2", "from": {"body": "block", "at_m": [-0.5, 0.4, 0.1]}, "to": "ground", "axis": [0, 0, 1], "stiffness_n_per_m": 3.0e4},
        {"name": "s3", "from": {"body": "block", "at_m": [0.0, -0.6, 0.2]}, "to": "ground", "axis": [0, 0.3, 1], "stiffness_n_per_m": 2.5e4},
        {"name": "s4", "from": {"body": "block", "at_m": [0.3, 0.0, 0.5]}, "to": "ground", "axis": [1, 0, 0], "stiffness_n_per_m": 1.0e4},
        {"name": "s5", "from": {"body": "block", "at_m": [-0.3, 0.2, 0.5]}, "to": "ground", "axis": [0, 1, 0], "stiffness_n_per_m": 1.5e4},
        {"name": "s6", "from": {"body": "block", "at_m": [0.4, -0.3, 0.4]}, "to": "ground", "axis": [0, 1, 0.2], "stiffness_n_per_m": 1.2e4},
        {"name": "twist", "from": {"body": "block"}, "to": "ground", "axis": "yaw", "stiffness_n_per_m": 800}],
      "actuators": [{"name": "shaker", "from": {"body": "block"}, "to": "ground"}]}}"#;
    let model = Model::from_json_str(text, "block.json").unwrap();
    let mech = model.mechanical().unwrap();
    let n = mech.n_dofs();
    let m = DMatrix::from_fn(n, n, |i, j| mech.mass[(i, j)]);
    let k = DMatrix::from_fn(n, n, |i, j| mech.stiffness[(i, j)]);
    // K v = ω² M v as L⁻¹ K L⁻ᵀ with M = L Lᵀ (nalgebra's Cholesky and symmetric eigensolver)
    let l = m.clone().cholesky().unwrap().l();
    let li = l.clone().try_inverse().unwrap();
    let s = &li * &k * li.transpose();
    let mut want: Vec<f64> = s
        .symmetric_eigen()
        .eigenvalues
        .iter()
        .map(|x| x.sqrt())
        .collect();
    want.sort_by(f64::total_cmp);
    let mut got: Vec<f64> = model
        .state_space(None)
        .unwrap()
        .poles()
        .unwrap()
        .iter()
        .filter(|p| p.im > 0.0)
        .map(|p| p.im)
        .collect();
    got.sort_by(f64::total_cmp);
    assert_eq!(got.len(), 6);
    for (g, w) in got.iter().zip(&want) {
        assert!((g - w).abs() < 1e-9 * w, "ω {g} vs {w}");
    }
    // the spring's pull at the point moved along its own axis changes nothing; moved across it,
    // K changes (so the comparison can fail)
    let moved = |at: &str| {
        let t = text.replace("[0.6, 0.4, 0.0]", at);
        Model::from_json_str(&t, "moved.json")
            .unwrap()
            .mechanical()
            .unwrap()
    };
    assert!(rel_diff(&moved("[0.6, 0.4, 0.75]").stiffness, &mech.stiffness) < 1e-12);
    assert!(rel_diff(&moved("[0.6, 0.9, 0.0]").stiffness, &mech.stiffness) > 1e-3);
    // a rigid offset of both ends of a body-to-body spring along its axis: the same K
    let mb = |offset: f64| {
        let mut f = full_car_file("data/full_car.json").multibody();
        let s = f
            .springs
            .iter_mut()
            .find(|s| s.name == "front_left_suspension")
            .unwrap();
        if let End::Body { at_m: Some(p), .. } = &mut s.from {
            p[2] += offset;
        }
        assert_eq!(s.axis, Axis::z());
        model_of(Vehicle::Multibody(f)).mechanical().unwrap()
    };
    assert!(rel_diff(&mb(0.4).stiffness, &mb(0.0).stiffness) < 1e-12);
}

#[test]
fn the_seat_transmits_as_a_base_excited_single_dof() {
    let f = full_car_file("data/full_car_seat.json");
    let seat = f.seat.clone().unwrap();
    let model = model_of(Vehicle::FullCar(f));
    let sys = model.state_space(None).unwrap();
    let fr = freqresp(&sys, &grid()).unwrap();
    let (top, base) = (
        sys.output_index("seat_accel").unwrap(),
        sys.output_index("seat_base_accel").unwrap(),
    );
    let (m, k, c) = (seat.mass_kg, seat.stiffness_n_per_m, seat.damping_n_s_per_m);
    for (kk, &f_hz) in grid().iter().enumerate() {
        let w = std::f64::consts::TAU * f_hz;
        let t = C::new(k, c * w) / C::new(k - m * w * w, c * w);
        for input in 0..4 {
            let ratio = fr.at(kk, top, input) / fr.at(kk, base, input);
            // a quotient of two responses: a few ulps of each, amplified near the base's zeros
            assert!(
                (ratio - t).norm() < 1e-8 * t.norm(),
                "{f_hz} Hz, input {input}: {ratio} vs {t}"
            );
        }
    }
    // and the held-body seat is the 1-DOF closed form itself (a seat on a contact)
    let text = format!(
        r#"{{"multibody": {{"bodies": [{{"name": "seat", "mass_kg": {m}, "dofs": ["heave"]}}],
        "contacts": [{{"name": "cushion", "body": "seat", "input": "floor", "stiffness_n_per_m": {k}, "damping_n_s_per_m": {c}}}]}}}}"#
    );
    let one = Model::from_json_str(&text, "seat.json")
        .unwrap()
        .state_space(None)
        .unwrap();
    let h = freqresp(&one, &grid()).unwrap();
    let disp = one.output_index("seat_heave").unwrap();
    for (kk, &f_hz) in grid().iter().enumerate() {
        let w = std::f64::consts::TAU * f_hz;
        let t = C::new(k, c * w) / C::new(k - m * w * w, c * w);
        assert!((h.at(kk, disp, 0) - t).norm() < 1e-12 * t.norm().max(1.0));
    }
}

#[test]
fn two_tracks_with_full_coherence_give_the_half_cars_ride() {
    use ridelab::analysis::random_response::{rms_spectral, RoadExcitation, Tracks, TwoTracks};
    use ridelab::road::{Coherence, RoadSpectrum};
    let full = Model::from_file(&repo_path("data/full_car.json")).unwrap();
    let half = Model::zhang2016();
    let road = RoadSpectrum::class('C').unwrap();
    let speed = 20.0;
    let fs = full.state_space(None).unwrap();
    let hs = half.state_space(Some("coupled")).unwrap();
    let two = |coherence| RoadExcitation {
        road,
        speed_m_s: speed,
        tracks: Tracks::TwoTracks(
            TwoTracks::from_sites(&full.road_sites().unwrap(), coherence).unwrap(),
        ),
        wheelbase_m: None,
    };
    let one = RoadExcitation {
        road,
        speed_m_s: speed,
        tracks: Tracks::OneTrack,
        wheelbase_m: Some(2.74),
    };
    let rf = rms_spectral(&fs, &two(Coherence::Full), &[], 1e-10).unwrap();
    let rh = rms_spectral(&hs, &one, &[], 1e-10).unwrap();
    for (fo, ho) in [
        ("body_accel", "body_accel"),
        ("pitch_accel", "pitch_accel"),
        ("front_left_travel", "front_travel"),
        ("rear_left_tyre_load", "rear_tyre_load"),
    ] {
        let (a, b) = (rf.rms(fo).unwrap(), rh.rms(ho).unwrap());
        // two quadratures at 1e-10 of the same integrand
        assert!((a - b).abs() < 1e-7 * b, "{fo}: {a} vs {b}");
    }
    // full coherence has no roll; the isotropic road rolls the car and bounces it less
    assert_eq!(rf.rms("roll_accel"), Some(0.0));
    let ri = rms_spectral(&fs, &two(Coherence::Isotropic), &[], 1e-8).unwrap();
    assert!(ri.rms("roll_accel").unwrap() > 0.05);
    assert!(ri.rms("body_accel").unwrap() < rf.rms("body_accel").unwrap());
}

#[test]
fn multibody_files_are_checked_field_by_field() {
    let base = r#"{"multibody": {"bodies": [{"name": "m", "mass_kg": 10, "dofs": ["heave"]}],
        "contacts": [{"name": "c", "body": "m", "input": "u", "stiffness_n_per_m": 1000}]}}"#;
    assert!(Model::from_json_str(base, "ok.json").is_ok());
    let cases = [
        (
            r#""mass_kg": 10"#,
            r#""mass_kg": -1"#,
            "multibody.bodies[0].mass_kg = -1: must be > 0",
        ),
        (
            r#""dofs": ["heave"]"#,
            r#""dofs": []"#,
            "needs at least one DOF",
        ),
        (
            r#""dofs": ["heave"]"#,
            r#""dofs": ["heave", "roll"]"#,
            "needs its moment of inertia",
        ),
        (
            r#""dofs": ["heave"]"#,
            r#""dofs": ["heave", "bounce"]"#,
            "unknown variant `bounce`",
        ),
        (
            r#""body": "m""#,
            r#""body": "n""#,
            "multibody.contacts[0].body = n: must name a body",
        ),
        (
            r#""input": "u""#,
            r#""input": "u", "colour": 1"#,
            "unknown field `colour`",
        ),
        (
            r#""stiffness_n_per_m": 1000"#,
            r#""stiffness_n_per_m": 0"#,
            "stiffness_n_per_m = 0: must be > 0",
        ),
    ];
    for (from, to, want) in cases {
        let text = base.replacen(from, to, 1);
        let err = Model::from_json_str(&text, "bad.json")
            .unwrap_err()
            .to_string();
        assert!(err.contains(want), "{to}: '{want}' missing from: {err}");
    }
    // a free rigid-body mode is named: the block can roll on its one centred contact
    let free = base.replace(
        r#""dofs": ["heave"]"#,
        r#""inertia_kg_m2": {"roll": 2}, "dofs": ["heave", "roll"]"#,
    );
    let err = Model::from_json_str(&free, "free.json")
        .unwrap_err()
        .to_string();
    assert!(err.contains("body 'm' is free in roll"), "{err}");
    // the issue's own example holds its chassis by one corner only: refused, by name
    let out = run_cli(&[
        "modes",
        "--model",
        repo_path("tests/bad_inputs/models/multibody_one_corner.json")
            .to_str()
            .unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("body 'chassis' is free in"), "{stderr}");
}

#[test]
fn a_sweep_varies_a_multibody_spring_by_name() {
    let mb: Multibody = full_car_file("data/full_car.json").multibody();
    let model = model_of(Vehicle::Multibody(mb));
    let t = ridelab::model::variation::ModelTemplate::new(&model, "fc.json");
    let key = "multibody.springs.front_left_suspension.stiffness_n_per_m";
    assert!(t.keys().iter().any(|k| k == key), "{:?}", t.keys());
    let v = t.variant(&[(key, 30000.0)]).unwrap();
    let k0 = model.mechanical().unwrap().stiffness;
    let k1 = v.mechanical().unwrap().stiffness;
    // the heave entry grows by exactly the change of that one spring
    assert!((k1[(0, 0)] - k0[(0, 0)] - (30000.0 - 16812.0)).abs() < 1e-9);
    assert!(t
        .variant(&[("multibody.springs.nope.stiffness_n_per_m", 1.0)])
        .is_err());
}

#[test]
fn the_full_car_report_is_symmetric_where_the_car_is() {
    // data/full_car.json is left/right symmetric: mirrored corners must see mirrored peaks
    let model = Model::from_file(&repo_path("data/full_car.json")).unwrap();
    let files = ridelab::report::ride_report::render_ride_report(
        &model,
        &ridelab::report::ride_report::RideReportOptions::default(),
    )
    .unwrap();
    let data: serde_json::Value =
        serde_json::from_slice(&files.iter().find(|(n, _)| n == "data.json").unwrap().1).unwrap();
    let peaks = data["transmissibility_peaks"].as_array().unwrap();
    let corners = ["front_left", "front_right", "rear_left", "rear_right"];
    // the body point above corner `row` for a road input under corner `col`
    let p = |row: usize, col: usize| {
        let out = format!("{}_body_disp", corners[row]);
        let r = peaks.iter().find(|r| r["output"] == out.as_str()).unwrap();
        let inp = format!("road_{}", corners[col]);
        r["peaks"]
            .as_array()
            .unwrap()
            .iter()
            .find(|c| c["input"] == inp.as_str())
            .unwrap()["peak"]
            .as_f64()
            .unwrap()
    };
    // rows and columns: fl, fr, rl, rr; mirror swaps fl<->fr and rl<->rr
    let mirror = [1, 0, 3, 2];
    for r in 0..4 {
        for c in 0..4 {
            let (a, b) = (p(r, c), p(mirror[r], mirror[c]));
            // the same peak found on the same grid: only rounding of the two responses
            assert!((a - b).abs() < 1e-9 * a, "[{r}][{c}] {a} vs mirrored {b}");
        }
    }
    // the diagonal is larger than what crosses the car, and a flipped index would show it
    assert!(p(0, 0) > p(0, 1) && p(0, 0) > p(0, 3));
    // the pitch index is the half car's: each side is Table 1's car
    let di = data["coupling"]["pitch_dynamic_index"].as_f64().unwrap();
    assert!((di - zhang().dynamic_index()).abs() < 1e-12);
    // every mode is drawn in the plan view and named in the summary
    let plan = String::from_utf8(
        files
            .iter()
            .find(|(n, _)| n == "modes_plan.svg")
            .unwrap()
            .1
            .clone(),
    )
    .unwrap();
    let summary = String::from_utf8(
        files
            .iter()
            .find(|(n, _)| n == "summary.md")
            .unwrap()
            .1
            .clone(),
    )
    .unwrap();
    for m in data["modes"].as_array().unwrap() {
        let kind = m["kind"].as_str().unwrap();
        assert!(plan.contains(kind) && summary.contains(kind), "{kind}");
    }
    assert_eq!(data["modes"].as_array().unwrap().len(), 7);
}

#[test]
fn comfort_on_a_full_car_combines_the_seat_and_rotations_by_both_routes() {
    use ridelab::analysis::random_response::{rms_lyapunov, rms_spectral, RoadExcitation, Tracks};
    use ridelab::road::RoadSpectrum;
    let model = Model::from_file(&repo_path("data/full_car_seat.json")).unwrap();
    let sys = model.state_space(None).unwrap();
    // four independent roads: the one excitation both the Lyapunov and the spectral route take
    let exc = RoadExcitation {
        road: RoadSpectrum::class('C').unwrap(),
        speed_m_s: 20.0,
        tracks: Tracks::Independent,
        wheelbase_m: None,
    };
    let l = rms_lyapunov(&sys, &exc, &[]).unwrap().comfort.unwrap();
    let s = rms_spectral(&sys, &exc, &[], 1e-10)
        .unwrap()
        .comfort
        .unwrap();
    let axes: Vec<&str> = l.axes.iter().map(|a| a.output).collect();
    assert_eq!(axes, ["seat_accel", "roll_accel", "pitch_accel"]);
    for (a, b) in l.axes.iter().zip(&s.axes) {
        // Lyapunov is exact; the quadrature's 1e-10 leaves ~1e-9 after the square root
        assert!(
            (a.weighted_rms - b.weighted_rms).abs() < 1e-7 * a.weighted_rms,
            "{}: {} vs {}",
            a.output,
            a.weighted_rms,
            b.weighted_rms
        );
    }
    let combined = l
        .axes
        .iter()
        .map(|a| (a.k * a.weighted_rms).powi(2))
        .sum::<f64>()
        .sqrt();
    assert!((combined - l.combined_m_s2).abs() < 1e-12 * combined);
    assert_eq!(l.seat_accel_wk_rms_m_s2, Some(l.axes[0].weighted_rms));
}

#[test]
fn a_full_car_runs_end_to_end_from_the_command_line() {
    use ridelab::time::scenario::{road_inputs_with, RearRoad};
    use ridelab::time::RoadSignal;
    let dir = crate::common::scratch_dir("full_car_report");
    let out = dir.join("fc");
    let model_path = repo_path("data/full_car_seat.json");
    let model_arg = model_path.to_str().unwrap();
    let r = run_cli(&[
        "report",
        "--model",
        model_arg,
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    for f in [
        "index.html",
        "summary.md",
        "modes_plan.svg",
        "data.json",
        "transmissibility_road_front_left.svg",
        "transmissibility_road_rear_right.svg",
        "psd_comfort.svg",
        "comfort_against_speed.svg",
        "coherence.svg",
    ] {
        assert!(out.join(f).is_file(), "{f}");
    }
    // rms on two tracks: full coherence has no roll, no coherence does
    let rms_args = |coh: &'static str| -> Vec<&str> {
        vec![
            "rms",
            "--model",
            model_arg,
            "--road",
            "C",
            "--speed-m-s",
            "20",
            "--coherence",
            coh,
        ]
    };
    let rms = |coh: &'static str| {
        let mut args = rms_args(coh);
        args.extend(["--format", "json"]);
        let r = run_cli(&args);
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
        let v: serde_json::Value = serde_json::from_slice(&r.stdout).unwrap();
        let roll = v["outputs"]
            .as_array()
            .unwrap()
            .iter()
            .find(|o| o["output"] == "roll_accel")
            .unwrap()["rms"]
            .as_f64()
            .unwrap();
        (roll, v["comfort"]["axes"].as_array().unwrap().len())
    };
    let (full, axes) = rms("full");
    let (none, _) = rms("none");
    assert_eq!(axes, 3, "seat z, roll and pitch enter a_v");
    // the seat and the front bar make the car a little asymmetric: some roll even on one road
    assert!(full < 0.2 * none, "full {full} vs none {none}");
    let bad = run_cli(&rms_args("partial"));
    assert_eq!(bad.status.code(), Some(2));
    // every contact gets its road: rear ones its track's road (a + b)/v later, the right
    // track of a random road its other track
    let model = Model::from_file(&model_path).unwrap();
    let road = RoadSignal::parse("iso8608:class=C,speed_m_s=20,seed=3").unwrap();
    let roads = road_inputs_with(
        &model,
        road.clone(),
        RearRoad::Delayed { speed_m_s: None },
        ridelab::road::Coherence::Isotropic,
    )
    .unwrap();
    assert_eq!(roads.len(), 4);
    assert_eq!(roads[0], road);
    assert!(matches!(&roads[1], RoadSignal::Random(_)) && roads[1] != road);
    match (&roads[2], &roads[3]) {
        (
            RoadSignal::Delayed {
                road: l,
                delay_s: dl,
            },
            RoadSignal::Delayed {
                road: r,
                delay_s: dr,
            },
        ) => {
            assert!((dl - 2.74 / 20.0).abs() < 1e-12 && (dr - dl).abs() < 1e-15);
            assert_eq!(**l, roads[0]);
            assert_eq!(**r, roads[1]);
        }
        other => panic!("rear roads: {other:?}"),
    }
}

#[test]
fn multibody_modes_have_distinct_names_and_shared_motions_say_their_phase() {
    // The truck's tandem axles roll together and against each other at nearly one frequency:
    // both modes are "drive axle roll" by energy; their names must tell them apart by phase.
    let model = Model::from_file(&repo_path("data/truck_3axle_cab.json")).unwrap();
    let all = ridelab::analysis::modes::design_modes(&model.realise().unwrap()).unwrap();
    let d = &all[0];
    let names: Vec<&str> = d.modes.iter().map(|m| m.kind.as_str()).collect();
    let undamped: Vec<&str> = d.undamped_modes.iter().map(|m| m.kind.as_str()).collect();
    for list in [&names, &undamped] {
        let mut sorted = list.to_vec();
        sorted.sort();
        sorted.dedup();
        assert_eq!(sorted.len(), list.len(), "repeated mode names: {list:?}");
    }
    for (suffix, same_sign) in [("_roll_in_phase", true), ("_roll_anti_phase", false)] {
        let name = format!("drive_axle_1_drive_axle_2{suffix}");
        let m = d
            .modes
            .iter()
            .find(|m| m.kind == name)
            .unwrap_or_else(|| panic!("no mode named {name}: {names:?}"));
        let part = |c: &str| m.shape.iter().find(|s| s.coordinate == c).unwrap();
        let (a, b) = (part("drive_axle_1_roll"), part("drive_axle_2_roll"));
        assert!(a.energy_fraction > 0.3 && b.energy_fraction > 0.3, "{name}");
        assert_eq!(a.re * b.re > 0.0, same_sign, "{name}: {} vs {}", a.re, b.re);
        assert!(
            undamped.contains(&name.as_str()),
            "undamped list lacks {name}"
        );
    }
}
