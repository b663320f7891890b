//! The claims ledger of Patil and Joshi (2012), seed 002.

use super::{change_pct, peak, Claim, Kind, Verdict};

/// Every result Patil and Joshi (2012) state (Sec. IV–VII, Table 2), against ridelab's run of
/// the rig (Table 1 masses, spring and damper; assumed tyre, cam speed and active law).
pub fn patil2012(study: &crate::paper_runs::RigStudy, freq_hz: &[f64]) -> Vec<Claim> {
    use Kind::{Qualitative, Quantitative};
    let rig = &study.runs;
    let mut out = Vec::new();
    out.push(Claim {
        id: "patil.road_amplitude",
        claim: "the cam gives a 0.03 m peak-to-peak stroke, modelled as r(t) = 0.03 sin t".into(),
        source: "Sec. IV, eq. (7)".into(),
        kind: Quantitative,
        paper_value: "0.03 m peak to peak (text); amplitude 0.03 m (eq. 7)".into(),
        ridelab_value: "amplitude 0.03 m (eq. 7), at 3 Hz (the cam speed is not given)".into(),
        verdict: Verdict::Differs,
        explanation: "the two statements differ by a factor 2 (a 0.03 m stroke is an amplitude of 0.015 m); ridelab follows eq. (7), the input of the paper's Simulink model that Table 2's MATLAB columns come from; the rig is linear, so for the cam's stroke every response is exactly half".into(),
    });
    let pk = |run: &str, o: &str| peak(rig, run, o);
    let (dp, da) = (
        pk("passive", "body_disp"),
        pk("active_skyhook", "body_disp"),
    );
    out.push(Claim {
        id: "patil.active_lowers_body_displacement",
        claim: "the active suspension lowers the sprung-mass displacement (Table 2, MATLAB: 1.350e-5 → 0.900e-5, −33 %)".into(),
        source: "Sec. VII, Table 2".into(),
        kind: Qualitative,
        paper_value: "−33 % (MATLAB), −99 % (experiment)".into(),
        ridelab_value: format!(
            "peak body displacement {:.1} mm → {:.1} mm ({:+.1} %) at 3 Hz",
            1e3 * dp,
            1e3 * da,
            change_pct(da, dp)
        ),
        verdict: Verdict::of(da < dp),
        explanation: "the direction agrees; the size depends on the active law, which the paper does not give (ridelab: ideal skyhook, c_sky = 500 N s/m)".into(),
    });
    let (ap, aa) = (
        pk("passive", "body_accel"),
        pk("active_skyhook", "body_accel"),
    );
    out.push(Claim {
        id: "patil.active_lowers_body_acceleration",
        claim: "the active suspension lowers the sprung-mass acceleration (Table 2, MATLAB: 4.9e-5 → 3.2e-6, −93 %)".into(),
        source: "Sec. VII, Table 2".into(),
        kind: Qualitative,
        paper_value: "−93 % (MATLAB), −92 % (experiment)".into(),
        ridelab_value: format!(
            "peak body acceleration {ap:.2} → {aa:.2} m/s² ({:+.1} %)",
            change_pct(aa, ap)
        ),
        verdict: Verdict::of(aa < ap),
        explanation: "the direction agrees; the size depends on the unstated active law".into(),
    });
    out.push(Claim {
        id: "patil.table2_magnitudes",
        claim: "Table 2's values are the responses in m, m/s and m/s² (displacements of 1e-5 m, accelerations of 1e-5 m/s²)".into(),
        source: "Table 2".into(),
        kind: Quantitative,
        paper_value: "sprung displacement 1.350e-5 m, acceleration 4.9e-5 m/s² (passive, MATLAB)".into(),
        ridelab_value: format!("peak body displacement {:.4} m, acceleration {ap:.2} m/s² (passive, 0.03 m road)", dp),
        verdict: Verdict::CannotCheck,
        explanation: "with a 0.03 m road input a 1e-5 m body displacement is three decades too small, and an acceleration of 1e-5 m/s² with a velocity of 1e-4 m/s implies a frequency of 0.1 rad/s; the table's quantities (perhaps FFT-analyser spectral amplitudes) and units are not defined, so its values cannot be compared".into(),
    });
    // near resonance: the exact |H| of the two designs over the grid
    let curve = |label: &str| {
        study
            .exact_body_transmissibility
            .iter()
            .find(|(l, _)| l == label)
            .map(|(_, v)| v.clone())
            .unwrap_or_default()
    };
    let (hp, ha) = (curve("passive"), curve("active_skyhook"));
    let k_res = (0..hp.len())
        .max_by(|&a, &b| hp[a].total_cmp(&hp[b]))
        .unwrap_or(0);
    let (f_res, hp_res, ha_res) = (
        freq_hz.get(k_res).copied().unwrap_or(f64::NAN),
        hp.get(k_res).copied().unwrap_or(f64::NAN),
        ha.get(k_res).copied().unwrap_or(f64::NAN),
    );
    out.push(Claim {
        id: "patil.lower_near_resonance",
        claim: "the active suspension's values are reduced substantially near the region of resonance".into(),
        source: "Sec. VII".into(),
        kind: Qualitative,
        paper_value: "substantially lower near resonance".into(),
        ridelab_value: format!(
            "body displacement transmissibility at the passive peak of the report's 0.5 Hz grid ({f_res:.2} Hz): {hp_res:.3} → {ha_res:.3} ({:+.1} %)",
            change_pct(ha_res, hp_res)
        ),
        verdict: Verdict::of(ha_res < 0.7 * hp_res),
        explanation: "taken as substantial at 30 % or more below the passive peak; exact closed-loop |H| of the linear rig".into(),
    });
    out.push(Claim {
        id: "patil.experiment_matches_simulation",
        claim: "experiment and simulation both show the improvement (Table 2, experimental column)".into(),
        source: "Sec. VII, Figs. 9–14".into(),
        kind: Qualitative,
        paper_value: "measured on the rig".into(),
        ridelab_value: "no measured data".into(),
        verdict: Verdict::CannotCheck,
        explanation: "the rig's measurements are published only as Table 2's unexplained numbers and FFT screenshots; ridelab can only simulate the rig".into(),
    });
    out
}
