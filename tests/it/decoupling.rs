//! Zhang et al. 2016: K_c, the ideal decoupled design's zero rear response and its halves as
//! standalone quarter cars, and what the dual-damper design actually does.

use crate::common;
use ridelab::{Input, Output};

use common::*;
use ridelab::analysis::compare_designs;
use ridelab::lti::freqresp;
use ridelab::{FrequencyGrid, HalfCarDesign, Model, Vehicle};

#[test]
fn coupling_coefficient_of_table_1() {
    let h = zhang();
    // (1.38·1.36·575 − 769)/2.74, evaluated by hand: 1079.16 − 769 = 310.16; /2.74.
    let kc = h.coupling_coefficient_kg_m();
    assert!((kc - 310.16 / 2.74).abs() < 1e-9, "K_c = {kc}");
    assert!((kc - 113.197).abs() < 1e-3 && format!("{kc:.1}") == "113.2");
    let di = h.dynamic_index();
    assert!((di - 769.0 / (575.0 * 1.38 * 1.36)).abs() < 1e-15 && (di - 0.7126).abs() < 1e-4);
    // K_c = a b M_g (1 − DI)/(a + b), the identity of models.md §3.
    assert!((kc - 1.38 * 1.36 * 575.0 * (1.0 - di) / 2.74).abs() < 1e-9);
}

#[test]
fn ideal_decoupled_rear_is_exactly_zero_for_the_front_road() {
    let sys = zhang().state_space(HalfCarDesign::IdealDecoupled).unwrap();
    let f: Vec<f64> = (0..=200).map(|k| k as f64 * 0.1).collect();
    let fr = freqresp(&sys, &f).unwrap();
    for rear in [
        "rear_body_disp",
        "rear_body_accel",
        "rear_travel",
        "rear_wheel_disp",
        "rear_wheel_accel",
        "rear_tyre_deflection",
        "rear_tyre_load",
    ] {
        let h = fr.channel(Output(rear), Input("road_front")).unwrap();
        assert!(
            h.iter().all(|z| z.re == 0.0 && z.im == 0.0),
            "{rear} / road_front must be exactly 0"
        );
    }
    // and the front does move
    assert!(fr
        .channel(Output("front_body_disp"), Input("road_front"))
        .unwrap()
        .iter()
        .all(|z| z.norm() > 0.0));
}

#[test]
fn each_half_of_ideal_decoupled_is_the_standalone_quarter_car() {
    let h = zhang();
    let sys = h.state_space(HalfCarDesign::IdealDecoupled).unwrap();
    let f: Vec<f64> = (0..=200).map(|k| k as f64 * 0.1).collect();
    let fr = freqresp(&sys, &f).unwrap();
    for (file, input, prefix) in [
        ("data/zhang2016_front_quarter.json", "road_front", "front"),
        ("data/zhang2016_rear_quarter.json", "road_rear", "rear"),
    ] {
        let model = Model::from_file(&repo_path(file)).unwrap();
        let qsys = model.state_space(None).unwrap();
        let qfr = freqresp(&qsys, &f).unwrap();
        for (half_name, q_name) in [
            ("body_disp", "body_disp"),
            ("body_accel", "body_accel"),
            ("travel", "travel"),
            ("wheel_accel", "wheel_accel"),
            ("tyre_deflection", "tyre_deflection"),
        ] {
            let half = fr
                .channel(Output(&format!("{prefix}_{half_name}")), Input(input))
                .unwrap();
            let quarter = qfr.channel(Output(q_name), Input("road")).unwrap();
            for (k, (a, b)) in half.iter().zip(&quarter).enumerate() {
                assert!(
                    (a - b).norm() <= 1e-10 * b.norm() + 1e-14,
                    "{prefix}_{half_name} at {} Hz: {a} vs quarter car {b}",
                    f[k]
                );
            }
        }
    }
    // the data files' sprung masses are the eq. (18) values
    let (msf, msr) = h.equivalent_sprung_masses_kg();
    for (file, m) in [
        ("data/zhang2016_front_quarter.json", msf),
        ("data/zhang2016_rear_quarter.json", msr),
    ] {
        let Vehicle::QuarterCar(q) = Model::from_file(&repo_path(file)).unwrap().vehicle else {
            panic!()
        };
        assert!((q.sprung_mass_kg - m).abs() < 1e-9);
    }
}

#[test]
fn dual_damper_does_not_stop_the_rear_but_cuts_pitch() {
    // The paper claims a motionless rear; the 4-DOF equations with eq. (19) say otherwise.
    let grid = FrequencyGrid::linear(0.0, 20.0, 401).unwrap();
    let model = common::half_car_model(&zhang());
    let cmp = compare_designs(&model.realise().unwrap(), &grid, 0.025).unwrap();
    let peak = |d: usize, key: &str| cmp.designs[d].curve(key).peak.value;
    assert_eq!(cmp.designs[1].design, HalfCarDesign::DualDamper);
    let ratio = peak(1, "t_sr") / peak(0, "t_sr");
    assert!(
        ratio > 0.5,
        "dual damper rear body peak is {ratio} of coupled: not decoupled"
    );
    assert_eq!(peak(2, "t_sr"), 0.0);
    assert!(
        peak(1, "rms_a_phi") < 0.8 * peak(0, "rms_a_phi"),
        "dual dampers lower peak pitch acceleration"
    );
    // T_g barely changes between designs (the paper's Fig. 7(a) claim holds).
    for d in 1..3 {
        assert!((peak(d, "t_g") / peak(0, "t_g") - 1.0).abs() < 0.01);
    }
}

#[test]
fn dual_damper_with_zero_gain_is_the_coupled_car() {
    let mut h = zhang();
    h.dual_damper_gain_kg_m = Some(0.0);
    let f = [0.0, 1.2, 9.3, 17.0];
    let a = freqresp(&h.state_space(HalfCarDesign::DualDamper).unwrap(), &f).unwrap();
    let b = freqresp(&h.state_space(HalfCarDesign::Coupled).unwrap(), &f).unwrap();
    for k in 0..f.len() {
        for i in 0..a.outputs.len() {
            for j in 0..2 {
                assert!(
                    (a.at(k, i, j) - b.at(k, i, j)).norm() <= 1e-12 * (1.0 + b.at(k, i, j).norm())
                );
            }
        }
    }
}

#[test]
fn zero_coupling_coefficient_decouples_the_coupled_car() {
    // With DI = 1 (J = M a b) and no dual dampers, the 4-DOF car *is* two quarter cars.
    let mut h = zhang();
    h.pitch_inertia_kg_m2 = h.body_mass_kg * h.cg_to_front_axle_m * h.cg_to_rear_axle_m;
    assert!(h.coupling_coefficient_kg_m().abs() < 1e-12);
    let f: Vec<f64> = (0..=100).map(|k| k as f64 * 0.2).collect();
    let fr = freqresp(&h.state_space(HalfCarDesign::Coupled).unwrap(), &f).unwrap();
    let rear = fr
        .channel(Output("rear_body_disp"), Input("road_front"))
        .unwrap();
    let front = fr
        .channel(Output("front_body_disp"), Input("road_front"))
        .unwrap();
    let peak_front = front.iter().map(|z| z.norm()).fold(0.0, f64::max);
    assert!(
        rear.iter().all(|z| z.norm() < 1e-9 * peak_front),
        "rear moves although DI = 1"
    );
}

#[test]
fn dual_damper_drives_the_rear_wheel_at_wheel_hop() {
    // Above 5 Hz the rear force −g φ'' feeds the front's wheel-hop pitch into the rear wheel:
    // rear travel transmissibility ~15× the coupled car's. Checked on the direct route too.
    let h = zhang();
    let f: Vec<f64> = (250..=1000).map(|k| k as f64 * 0.02).collect();
    let peak = |d: HalfCarDesign| {
        let sys = h.state_space(d).unwrap();
        ridelab::analysis::magnitude(&sys, Output("rear_travel"), Input("road_front"), &f)
            .unwrap()
            .into_iter()
            .fold(0.0, f64::max)
    };
    let (c, d) = (
        peak(HalfCarDesign::Coupled),
        peak(HalfCarDesign::DualDamper),
    );
    assert!(
        d > 10.0 * c,
        "dual damper rear travel at wheel hop {d} vs coupled {c}"
    );
    let one = num_complex::Complex64::new(1.0, 0.0);
    let zero = num_complex::Complex64::new(0.0, 0.0);
    let p = common::coupled_direct(&h, Some(h.dual_damper_gain()), 9.22, one, zero);
    let direct = common::half_car_output(&p, &h, "rear_travel", 9.22).norm();
    assert!(
        (direct - 0.481).abs() < 0.005,
        "direct route at 9.22 Hz: {direct}"
    );
}
