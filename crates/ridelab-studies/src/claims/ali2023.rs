//! The claims ledger of Ali et al. (2023), seed 001.

use super::{Claim, Kind, Verdict};

/// Every result Ali, Faraj and Mohammed (2023) state (Simulation results, Conclusion), against
/// ridelab's 27-design study of the same three parameters (main effects on RMS over an ISO 8608
/// road; the paper's own road is a Signal Builder profile that is not given).
pub fn ali2023(rows: &[crate::ali2023::StudyRow]) -> Vec<Claim> {
    use crate::ali2023::main_effect;
    use Kind::Qualitative;
    let mean =
        |o: usize| rows.iter().map(|r| r.objectives[o]).sum::<f64>() / rows.len().max(1) as f64;
    // relative main effect of parameter p on objective o (0 body accel, 1 tyre deflection)
    let rel = |p: usize, o: usize| main_effect(rows, p, o) / mean(o);
    let show = |p: usize, o: usize, unit: &str, scale: f64| {
        format!(
            "main effect {:+.4} {unit} ({:+.1} % of the mean {:.4})",
            scale * main_effect(rows, p, o),
            100.0 * rel(p, o),
            scale * mean(o)
        )
    };
    let road = "ridelab's road is ISO 8608 class C at 20 m/s (RMS by Lyapunov); the paper's Signal Builder profile (Fig. 3) is not given, and a trend can depend on the input";
    let small = |p: usize, o: usize| rel(p, o).abs() <= 0.10;
    let mut out = Vec::new();
    let mut push = |id: &'static str,
                    claim: &str,
                    source: &str,
                    paper: &str,
                    value: String,
                    holds: bool,
                    why: &str| {
        out.push(Claim {
            id,
            claim: claim.into(),
            source: source.into(),
            kind: Qualitative,
            paper_value: paper.into(),
            ridelab_value: value,
            verdict: Verdict::of(holds),
            explanation: format!("{why}; {road}"),
        });
    };
    push(
        "ali.stiffer_spring_more_tyre_deflection",
        "a stiffer spring (17 → 23 kN/m) increases the tyre deflection",
        "Simulation results, Fig. 5",
        "increases (small)",
        show(0, 1, "mm", 1e3),
        main_effect(rows, 0, 1) > 0.0,
        "ridelab finds the opposite sign, though as small as the paper says (a few per cent)",
    );
    push(
        "ali.stiffer_spring_more_body_acceleration",
        "a stiffer spring increases the sprung-mass acceleration",
        "Simulation results, Fig. 6",
        "increases (small)",
        show(0, 0, "m/s²", 1.0),
        main_effect(rows, 0, 0) > 0.0,
        "the body mode rises with k_s, and the road spectrum passes more acceleration there",
    );
    push(
        "ali.damping_small_on_tyre_deflection",
        "the damping coefficient (1050 → 1450 N s/m) has a small, not significant effect on the tyre deflection",
        "Simulation results, Fig. 7",
        "small, not significant",
        show(1, 1, "mm", 1e3),
        small(1, 1),
        "taken as small within 10 % of the mean",
    );
    push(
        "ali.damping_small_on_body_acceleration",
        "the damping coefficient has a small, not significant effect on the sprung-mass acceleration",
        "Simulation results, Fig. 8",
        "small, not significant",
        show(1, 0, "m/s²", 1.0),
        small(1, 0),
        "taken as small within 10 % of the mean",
    );
    push(
        "ali.heavier_wheel_more_tyre_deflection",
        "a heavier wheel (55 → 95 kg, an in-wheel motor) worsens the tyre deflection",
        "Simulation results, Fig. 9",
        "worse (small)",
        show(2, 1, "mm", 1e3),
        main_effect(rows, 2, 1) > 0.0,
        "the heavier wheel lowers the wheel-hop mode and its damping ratio",
    );
    push(
        "ali.heavier_wheel_better_comfort",
        "a heavier wheel improves the passengers' comfort (lower sprung-mass acceleration)",
        "Simulation results, Fig. 10",
        "better",
        show(2, 0, "m/s²", 1.0),
        main_effect(rows, 2, 0) < 0.0,
        "on this road the body acceleration rises slightly with the wheel mass",
    );
    let (largest, lp, lo) = (0..3)
        .flat_map(|p| (0..2).map(move |o| (p, o)))
        .map(|(p, o)| (rel(p, o).abs(), p, o))
        .fold((0.0, 0, 0), |best, x| if x.0 > best.0 { x } else { best });
    let params = ["spring rate", "damping", "wheel mass"];
    let objectives = ["body acceleration", "tyre deflection"];
    push(
        "ali.all_effects_slight",
        "in general the three variables have only a slight effect on the performance",
        "Conclusion",
        "slight",
        format!(
            "largest main effect {:.1} % of its mean ({} on {})",
            100.0 * largest,
            params[lp],
            objectives[lo]
        ),
        largest <= 0.10,
        "taken as slight when every main effect on body acceleration and tyre deflection is within 10 % of the mean",
    );
    out.push(Claim {
        id: "ali.figures_magnitudes",
        claim: "Figs. 5–10 give the tyre deflection and sprung-mass acceleration over time for each level".into(),
        source: "Figs. 3, 5–10".into(),
        kind: Kind::Quantitative,
        paper_value: "time histories (axis values illegible in the text)".into(),
        ridelab_value: "RMS values per design in study.csv".into(),
        verdict: Verdict::CannotCheck,
        explanation: "the paper gives neither its road profile nor its sprung mass and tyre stiffness, and the figures' values are not legible: ridelab checks the trends the text states, not the curves".into(),
    });
    out
}
