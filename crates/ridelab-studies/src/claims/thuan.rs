//! The claims ledger of Thuan, seed 003.

use ridelab::analysis::modes::DesignModes;

use super::{change_pct, peak, Claim, Kind, Verdict};
use crate::paper_runs::RunSet;

/// Every result the Thuan thesis states (Ch. 3–5, Tables 4–5, the ride criterion), against
/// ridelab's runs of its car (Tables 1–3) on an assumed road with an assumed on–off rule.
pub fn thuan(sine: &RunSet, modes: &[DesignModes]) -> Vec<Claim> {
    use Kind::{Qualitative, Quantitative};
    let pk = |run: &str, o: &str| peak(sine, run, o);
    let red = |o: &str| change_pct(pk("semi_active", o), pk("passive", o));
    let assumed = "ridelab's road (a 5 cm, 1 Hz sine on the front, the rear on the same track) and limits (c = 300–3000 N s/m) are assumptions: the thesis gives neither";
    let mut out = Vec::new();
    out.push(Claim {
        id: "thuan.body_displacement_reduced",
        claim: "the semi-active suspension reduces the body displacement".into(),
        source: "Sec. 3.3, Conclusion 5.1".into(),
        kind: Qualitative,
        paper_value: "reduced".into(),
        ridelab_value: format!("peak body displacement {:+.1} %", red("body_disp")),
        verdict: Verdict::of(red("body_disp") < 0.0),
        explanation: format!("the direction agrees; {assumed}"),
    });
    out.push(Claim {
        id: "thuan.body_displacement_58_97",
        claim: "the vehicle body displacement is 'reduced to 58.97 %'".into(),
        source: "Conclusion 5.1, Table 6".into(),
        kind: Quantitative,
        paper_value: "58.97 % of passive (or −58.97 %: the wording allows both)".into(),
        ridelab_value: format!(
            "{:.1} % of passive ({:+.1} %)",
            100.0 + red("body_disp"),
            red("body_disp")
        ),
        verdict: Verdict::CannotCheck,
        explanation: format!(
            "the size of the reduction depends on the road and the damping limits; {assumed}"
        ),
    });
    let (tf, tr) = (red("front_travel"), red("rear_travel"));
    out.push(Claim {
        id: "thuan.travel_almost_unchanged",
        claim: "the semi-active car keeps almost the same suspension travel as the passive one (−5.89 % front, −13.17 % rear)".into(),
        source: "Conclusion 5.1".into(),
        kind: Quantitative,
        paper_value: "−5.89 % front, −13.17 % rear".into(),
        ridelab_value: format!("peak travel {tf:+.1} % front, {tr:+.1} % rear"),
        verdict: Verdict::of(tf.abs() <= 15.0 && tr.abs() <= 20.0),
        explanation: format!("on ridelab's road the on–off skyhook cuts the travel far more than 'almost the same'; whether travel is kept depends on the road frequency relative to the body modes; {assumed}"),
    });
    let (va, aa) = (red("front_body_vel"), red("front_body_accel"));
    out.push(Claim {
        id: "thuan.velocity_acceleration_improved",
        claim: "the semi-active suspension improves body velocity and acceleration, thus ride comfort".into(),
        source: "Conclusion 5.1".into(),
        kind: Qualitative,
        paper_value: "improved".into(),
        ridelab_value: format!("peak front body velocity {va:+.1} %, acceleration {aa:+.1} %"),
        verdict: Verdict::of(va < 0.0 && aa < 0.0),
        explanation: format!("on the sine; on ridelab's step road the front body acceleration rises instead (see thuan_step); {assumed}"),
    });
    for (id, table, x, v, a) in [
        (
            "thuan.table4_one_sine",
            "Table 4 (front)",
            0.0698,
            0.4697,
            7.108,
        ),
        (
            "thuan.table5_one_sine",
            "Table 5 (rear)",
            0.0886,
            0.6672,
            11.25,
        ),
    ] {
        let (w1, w2): (f64, f64) = (v / x, a / v);
        out.push(Claim {
            id,
            claim: format!("{table}: the passive sprung mass's maxima (displacement {x} m, velocity {v} m/s, acceleration {a} m/s²) are one response that ridelab can reproduce"),
            source: table.into(),
            kind: Quantitative,
            paper_value: format!("{x} m, {v} m/s, {a} m/s²"),
            ridelab_value: format!("velocity/displacement {w1:.2} rad/s, acceleration/velocity {w2:.2} rad/s"),
            verdict: Verdict::CannotCheck,
            explanation: if (w1 / w2 - 1.0).abs() > 0.2 {
                format!("a steady sine gives both ratios equal to its ω; these differ by a factor {:.1}, so the maxima come from several frequencies (a transient or a multi-harmonic road) that the thesis does not give", w2 / w1)
            } else {
                "the ratios agree with one steady sine, but its amplitude and the road are not given".into()
            },
        });
    }
    let body: Vec<(String, f64)> = modes
        .first()
        .map(|d| {
            d.modes
                .iter()
                .filter(|m| m.kind.starts_with("body_"))
                .map(|m| (m.kind.clone(), m.natural_freq_hz))
                .collect()
        })
        .unwrap_or_default();
    let inside = !body.is_empty() && body.iter().all(|(_, f)| (1.0..=1.5).contains(f));
    out.push(Claim {
        id: "thuan.ride_frequency_criterion",
        claim: "a car's oscillation frequency must lie within 1–1.5 Hz (the ride criterion the thesis evaluates against)".into(),
        source: "Sec. 1.4.1".into(),
        kind: Quantitative,
        paper_value: "1–1.5 Hz".into(),
        ridelab_value: body
            .iter()
            .map(|(k, f)| format!("{k} {f:.3} Hz"))
            .collect::<Vec<_>>()
            .join(", "),
        verdict: Verdict::of(inside),
        explanation: "natural frequencies of the body modes of the thesis's own car (Tables 1–3, passive); the pitch mode lies below the band".into(),
    });
    out.push(Claim {
        id: "thuan.controller_rules",
        claim: "the logic controller applies 'the rules given' with sprung-mass and relative velocity as inputs and the damping as output".into(),
        source: "Sec. 3.3".into(),
        kind: Qualitative,
        paper_value: "rules referenced but not listed".into(),
        ridelab_value: "on–off skyhook (c_max when x_s'·(x_s' − x_u') > 0, else c_min), assumed".into(),
        verdict: Verdict::CannotCheck,
        explanation: "the thesis lists the controller's inputs and output but not its rules; ridelab's rule is an assumption, not the thesis's".into(),
    });
    out
}
