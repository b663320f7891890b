//! Golden file for the time-domain reproductions' numbers (max, min, RMS per run and output of
//! Zhang Figs. 6, 8, 11, seed 003 sine and step, seed 002 rig). Regressions, not proof: the proofs
//! are in `time_linear.rs` and `time_controlled.rs`. `UPDATE_GOLDEN=1 cargo test --test it
//! time_golden` refreshes.
//!
//! Tolerance 1e-6 relative (abs 1e-9): exact linear runs repeat to ~1e-13, the integrated runs
//! (rtol 1e-7) repeat exactly on one platform; 1e-6 leaves room for another libm's last bits
//! moving an MR or on–off decision by one sample, and catches any change of model or law.

use crate::common;
use ridelab::{Input, Output};

use common::*;
use ridelab::Model;
use ridelab_studies::paper_runs;
use serde_json::{json, Value};

fn table(set: &paper_runs::RunSet) -> Value {
    json!({
        "key": set.key,
        "extremes": set.extremes.iter().map(|e| json!({
            "run": e.run, "output": e.output, "max": e.max, "min": e.min, "rms": e.rms,
        })).collect::<Vec<_>>(),
    })
}

#[test]
fn time_reproductions_golden() {
    let (zm, tm, pm) = (Model::zhang2016(), Model::thuan(), Model::patil2012());
    let (z, t) = (zm.realise().unwrap(), tm.realise().unwrap());
    let rig = paper_runs::patil(&pm.realise().unwrap(), &[1.0, 3.0])
        .unwrap()
        .runs;
    let got = json!({
        "sets": [
            table(&paper_runs::zhang_fig6(&z).unwrap()),
            table(&paper_runs::zhang_fig8(&z).unwrap()),
            table(&paper_runs::zhang_fig11(&z).unwrap()),
            table(&paper_runs::thuan(&t, false).unwrap()),
            table(&paper_runs::thuan(&t, true).unwrap()),
            table(&rig),
        ]
    });
    check_golden("time_reproductions.json", &got, 1e-6, 1e-9);
}

#[test]
fn fig6_forces_are_the_papers_definitions() {
    // F_sf = F_df + F_c and F_sr = F_dr − F_c sample by sample, F_c = K_c φ''; and after the
    // transient, F_c's amplitude is K_c |φ''/x_if|(j2π·1.5 Hz) · 2.5 cm (to the 2 % the transient
    // has left by 2 s: the slowest mode decays at ζω ≈ 1.3 /s from a start of similar size).
    let z = Model::zhang2016();
    let set = paper_runs::zhang_fig6(&z.realise().unwrap()).unwrap();
    let r = &set.runs[0].1;
    let s = |n: &str| r.series(n).unwrap();
    for k in 0..r.time_s.len() {
        assert!((s("f_sf")[k] - s("f_df")[k] - s("f_c")[k]).abs() < 1e-9);
        assert!((s("f_sr")[k] - s("f_dr")[k] + s("f_c")[k]).abs() < 1e-9);
    }
    let ridelab::Vehicle::HalfCar(h) = &z.vehicle else {
        panic!()
    };
    let sys = z.state_space(None).unwrap();
    let fr = ridelab::lti::freqresp(&sys, &[1.5]).unwrap();
    let want = h.coupling_coefficient_kg_m()
        * fr.channel(Output("pitch_accel"), Input("road_front"))
            .unwrap()[0]
            .norm()
        * 0.025;
    let e = set.extreme("coupled", "f_c").unwrap();
    assert!((e.max - want).abs() < 0.02 * want, "{} vs {want}", e.max);
}
