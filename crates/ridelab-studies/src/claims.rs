//! The claims ledger: each reproduced paper's own statements held against ridelab's numbers,
//! one entry per statement with the paper's value, ridelab's, a verdict computed from the two
//! (never written by hand) and why they differ or cannot be compared. Written by the report
//! generator as `claims.json` and a "Claims" section; the numbers come from `analysis` and
//! `time`, the rules of each verdict live beside its claim here.

use ridelab::plot::units::significant;
use std::fmt::Write as _;

use serde::Serialize;

use crate::paper_runs::RunSet;
use ridelab::analysis::coupling::DesignComparison;
use ridelab::analysis::modes::DesignModes;

/// Whether a claim is a number or a statement about a trend or a comparison.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Kind {
    /// A number.
    Quantitative,
    /// A trend or a comparison.
    Qualitative,
}

/// What ridelab's numbers say about a claim.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    /// ridelab's numbers support it.
    Agrees,
    /// They do not (the explanation says how far and why).
    Differs,
    /// It is not a thing ridelab computes (hardware, a test rig).
    CannotCheck,
}

impl Verdict {
    /// The verdict as JSON spells it.
    pub fn name(self) -> &'static str {
        match self {
            Verdict::Agrees => "agrees",
            Verdict::Differs => "differs",
            Verdict::CannotCheck => "cannot_check",
        }
    }

    fn of(holds: bool) -> Verdict {
        if holds {
            Verdict::Agrees
        } else {
            Verdict::Differs
        }
    }
}

/// One statement of a paper and what ridelab finds.
#[derive(Debug, Clone, Serialize)]
pub struct Claim {
    /// Stable name, pinned by the tests (`zhang.kc_value`).
    pub id: &'static str,
    /// The claim, in the paper's words or close to them.
    pub claim: String,
    /// Where in the paper.
    pub source: String,
    /// A number or a statement.
    pub kind: Kind,
    /// What the paper says.
    pub paper_value: String,
    /// What ridelab computes.
    pub ridelab_value: String,
    /// Whether they agree.
    pub verdict: Verdict,
    /// Why, and what the difference means.
    pub explanation: String,
}

/// The ledgers of one report directory as `claims.json`: `{"papers": [{"paper", "counts",
/// "claims": [...]}]}` (one entry per paper the directory reproduces).
pub fn claims_json(ledgers: &[(&str, &[Claim])]) -> serde_json::Value {
    let papers: Vec<serde_json::Value> = ledgers
        .iter()
        .map(|(paper, claims)| {
            let count = |v: Verdict| claims.iter().filter(|c| c.verdict == v).count();
            serde_json::json!({
                "paper": paper,
                "counts": {
                    "agrees": count(Verdict::Agrees),
                    "differs": count(Verdict::Differs),
                    "cannot_check": count(Verdict::CannotCheck),
                },
                "claims": claims,
            })
        })
        .collect();
    serde_json::json!({ "papers": papers })
}

/// The "Claims" section of a summary.
pub fn claims_markdown(paper: &str, claims: &[Claim]) -> String {
    let count = |v: Verdict| claims.iter().filter(|c| c.verdict == v).count();
    let mut s = format!(
        "\n## Claims of {paper}, checked\n\n{} agree, {} differ, {} cannot be checked (`claims.json` has each with its explanation).\n\n| verdict | claim | source | paper | ridelab | why |\n|---|---|---|---|---|---|\n",
        count(Verdict::Agrees),
        count(Verdict::Differs),
        count(Verdict::CannotCheck)
    );
    for c in claims {
        let cell = |t: &str| t.replace('|', "\\|").replace('\n', " ");
        let _ = writeln!(
            s,
            "| **{}** | {} | {} | {} | {} | {} |",
            c.verdict.name(),
            cell(&c.claim),
            cell(&c.source),
            cell(&c.paper_value),
            cell(&c.ridelab_value),
            cell(&c.explanation)
        );
    }
    s
}

/// The "Claims" section of an index.html.
pub fn claims_html(paper: &str, claims: &[Claim]) -> String {
    let esc = ridelab::report::html::escape;
    let mut s = format!(
        "<h2>Claims of {}, checked</h2>\n<table class=\"claims\">\n<tr><th>verdict</th><th>claim</th><th>source</th><th>paper</th><th>ridelab</th><th>why</th></tr>\n",
        esc(paper)
    );
    for c in claims {
        let _ = writeln!(
            s,
            "<tr class=\"{v}\"><td><b>{v}</b></td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            esc(&c.claim),
            esc(&c.source),
            esc(&c.paper_value),
            esc(&c.ridelab_value),
            esc(&c.explanation),
            v = c.verdict.name()
        );
    }
    s.push_str("</table>\n");
    s
}

/// What the Zhang et al. (2016) claims are checked against.
pub struct ZhangEvidence<'a> {
    /// The three designs' indexes.
    pub comparison: &'a DesignComparison,
    /// Their modes.
    pub modes: &'a [DesignModes],
    /// Fig. 6's sine runs.
    pub fig6: &'a RunSet,
    /// Fig. 8's pulse runs.
    pub fig8: &'a RunSet,
    /// Fig. 11's runs with the MR design.
    pub fig11: &'a RunSet,
}

fn peak(set: &RunSet, run: &str, output: &str) -> f64 {
    set.extreme(run, output)
        .map_or(f64::NAN, |e| e.max.abs().max(e.min.abs()))
}

fn range(set: &RunSet, run: &str, output: &str) -> (f64, f64) {
    set.extreme(run, output)
        .map_or((f64::NAN, f64::NAN), |e| (e.min, e.max))
}

/// The last time `output` of `run` is above `fraction` of its peak magnitude: when it settles.
fn settling_time_s(set: &RunSet, run: &str, output: &str, fraction: f64) -> f64 {
    let Some((_, r)) = set.runs.iter().find(|(l, _)| l == run) else {
        return f64::NAN;
    };
    let Ok(y) = r.series(output) else {
        return f64::NAN;
    };
    let top = y.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    y.iter()
        .rposition(|v| v.abs() > fraction * top)
        .map_or(0.0, |k| r.time_s[k])
}

fn change_pct(value: f64, base: f64) -> f64 {
    100.0 * (value / base - 1.0)
}

/// Every result Zhang et al. (2016) state in §5 and the conclusions, against ridelab's runs of
/// the same car (Table 1) and excitations.
pub fn zhang2016(e: &ZhangEvidence) -> Vec<Claim> {
    use Kind::{Qualitative, Quantitative};
    let cmp = e.comparison;
    let design = |name: &str| {
        cmp.designs
            .iter()
            .find(|d| d.design.name() == name)
            .expect("every design is compared")
    };
    let pk = |d: &str, key: &str| design(d).curve(key).peak;
    let at_hz = |d: &str, key: &str, f: f64| {
        let k = cmp
            .freq_hz
            .iter()
            .position(|&x| (x - f).abs() < 1e-9)
            .expect("the report grid holds the frequency");
        design(d).curve(key).values[k]
    };
    let mut out = Vec::new();

    let kc = cmp.metrics.coupling_coefficient;
    out.push(Claim {
        id: "zhang.kc_value",
        claim: "the coupling coefficient of the Table 1 car is K_c = 113.2".into(),
        source: "Sec. 5.1, eq. (12) with Table 1".into(),
        kind: Quantitative,
        paper_value: "113.2 kg m".into(),
        ridelab_value: format!("{kc:.4} kg m"),
        verdict: Verdict::of((kc - 113.2).abs() <= 0.05),
        explanation:
            "K_c = (a b M_g − J)/(a + b) with Table 1's values; the paper rounds to four figures"
                .into(),
    });

    let coupled_modes = &e.modes[0].modes;
    let body: Vec<(String, f64)> = coupled_modes
        .iter()
        .filter(|m| m.kind.starts_with("body_"))
        .map(|m| (m.kind.clone(), m.natural_freq_hz))
        .collect();
    let near = body.iter().any(|(_, f)| (f / 1.5 - 1.0).abs() <= 0.05);
    let tg = pk("coupled", "t_g");
    out.push(Claim {
        id: "zhang.sprung_resonance_1_5_hz",
        claim: "1.5 Hz is the half car's sprung-mass resonant frequency (the Fig. 6 excitation)".into(),
        source: "Sec. 5.1".into(),
        kind: Quantitative,
        paper_value: "1.5 Hz".into(),
        ridelab_value: format!(
            "{}; peak T_g at {:.3} Hz",
            body.iter()
                .map(|(k, f)| format!("{k} {f:.3} Hz"))
                .collect::<Vec<_>>()
                .join(", "),
            tg.freq_hz
        ),
        verdict: Verdict::of(near),
        explanation: "no body mode of the Table 1 car lies within 5 % of 1.5 Hz: bounce is lower and pitch is the nearest; 1.5 Hz is between the two body modes, not a resonance".into(),
    });

    let amp = |out_name: &str| peak(e.fig6, "coupled", out_name);
    let (fsf, fsr, fdf, fdr) = (amp("f_sf"), amp("f_sr"), amp("f_df"), amp("f_dr"));
    out.push(Claim {
        id: "zhang.fig6_fsf_much_larger_than_fsr",
        claim: "the front total suspension force F_sf is much larger than the rear F_sr (front tyre excited only)".into(),
        source: "Sec. 5.1, Fig. 6".into(),
        kind: Qualitative,
        paper_value: "F_sf ≫ F_sr".into(),
        ridelab_value: format!("amplitudes F_sf {fsf:.0} N, F_sr {fsr:.0} N"),
        verdict: Verdict::of(fsf > 2.0 * fsr),
        explanation: "steady state of the 2.5 cm, 1.5 Hz sine on the front tyre (taken as more than twice)".into(),
    });
    out.push(Claim {
        id: "zhang.fig6_fsf_larger_than_fdf",
        claim: "F_sf is larger than the front damper force F_df (F_c adds to it)".into(),
        source: "Sec. 5.1, Fig. 6(a)".into(),
        kind: Qualitative,
        paper_value: "F_sf > F_df".into(),
        ridelab_value: format!("amplitudes F_sf {fsf:.0} N, F_df {fdf:.0} N"),
        verdict: Verdict::of(fsf > fdf),
        explanation: "F_sf = F_df + K_c φ''; at 1.5 Hz the two parts are nearly in phase at the front".into(),
    });
    out.push(Claim {
        id: "zhang.fig6_fsr_lower_than_fdr",
        claim: "the rear total suspension force F_sr is lower than the rear damper force F_dr".into(),
        source: "Sec. 5.1, Fig. 6(b)".into(),
        kind: Qualitative,
        paper_value: "F_sr < F_dr".into(),
        ridelab_value: format!("amplitudes F_sr {fsr:.0} N, F_dr {fdr:.0} N"),
        verdict: Verdict::of(fsr < fdr),
        explanation: "F_sr = F_dr − K_c φ'' is lower only if φ'' is in phase with the rear damper force; at 1.5 Hz it is not, so subtracting it raises the amplitude".into(),
    });

    let tsr = pk("coupled", "t_sr");
    let tsf = pk("coupled", "t_sf");
    let di = cmp.metrics.dynamic_index;
    out.push(Claim {
        id: "zhang.coupling_needs_kc",
        claim: "the coupling depends on K_c: with K_c = 0 the front and rear never couple, and a real car has K_c ≠ 0".into(),
        source: "Sec. 2.3 (iii)".into(),
        kind: Qualitative,
        paper_value: "K_c ≠ 0 couples; K_c = 0 would not".into(),
        ridelab_value: format!(
            "Table 1 car: K_c = {kc:.1} kg m (DI = {di:.4}), rear peak T_sr {:.3} under front excitation",
            tsr.value
        ),
        verdict: Verdict::of(kc.abs() > 1e-6 && tsr.value > 0.05),
        explanation: "K_c = 0 is DI = J/(M a b) = 1; ridelab's test accuracy::the_naturally_decoupled_car_is_decoupled_on_the_modal_path shows such a car's rear stays still to 1e-10 of the front under front excitation, and the Table 1 car (DI ≠ 1) couples".into(),
    });
    out.push(Claim {
        id: "zhang.coupled_rear_vibrates",
        claim: "with only the front tyre excited, the rear of the conventional (coupled) car still vibrates, by coupling".into(),
        source: "Sec. 5.1 and 5.2, Figs. 6(b), 7(d)".into(),
        kind: Qualitative,
        paper_value: "slight rear vibration".into(),
        ridelab_value: format!(
            "peak T_sr {:.3} at {:.3} Hz ({:.0} % of the front's T_sf {:.3})",
            tsr.value,
            tsr.freq_hz,
            100.0 * tsr.value / tsf.value,
            tsf.value
        ),
        verdict: Verdict::of(tsr.value > 0.05),
        explanation: "the rear moves although its road is still; 'slight' understates it: the rear body follows the front road with a transmissibility near 0.9 at the body modes".into(),
    });

    let phi_c = pk("coupled", "rms_a_phi");
    let phi_d = pk("dual_damper", "rms_a_phi");
    out.push(Claim {
        id: "zhang.pitch_lower_at_wheel_hop",
        claim: "the decoupled car's RMS pitch acceleration is much lower than the coupled car's".into(),
        source: "Sec. 5.2, Fig. 7(b) (at its peak)".into(),
        kind: Qualitative,
        paper_value: "much lower".into(),
        ridelab_value: format!(
            "peak RMS a_φ {:.3} rad/s² (dual damper, {:.2} Hz) vs {:.3} (coupled, {:.2} Hz): {:+.1} %",
            phi_d.value,
            phi_d.freq_hz,
            phi_c.value,
            phi_c.freq_hz,
            change_pct(phi_d.value, phi_c.value)
        ),
        verdict: Verdict::of(phi_d.value < 0.9 * phi_c.value),
        explanation: "holds at the peak, which is at wheel hop (≈ 9.2 Hz); see the next entry for the body modes".into(),
    });
    let (p15c, p15d) = (
        at_hz("coupled", "rms_a_phi", 1.5),
        at_hz("dual_damper", "rms_a_phi", 1.5),
    );
    out.push(Claim {
        id: "zhang.pitch_lower_at_1_5_hz",
        claim: "the decoupled car's RMS pitch acceleration is lower than the coupled car's at the body modes too (Fig. 7(b) shows it lower over the band)".into(),
        source: "Sec. 5.2, Fig. 7(b)".into(),
        kind: Qualitative,
        paper_value: "lower".into(),
        ridelab_value: format!(
            "at 1.5 Hz: {p15d:.4} rad/s² (dual damper) vs {p15c:.4} (coupled): {:+.1} %",
            change_pct(p15d, p15c)
        ),
        verdict: Verdict::of(p15d < p15c),
        explanation: "the dual damper lowers pitch acceleration only around wheel hop; at the body modes it is slightly higher".into(),
    });

    let ideal_tsr = pk("ideal_decoupled", "t_sr").value;
    let ideal_tdr = pk("ideal_decoupled", "t_dr").value;
    out.push(Claim {
        id: "zhang.decoupled_rear_still_ideal_model",
        claim: "the rear quarter car of the decoupled half car does not move (no rear excitation)".into(),
        source: "Sec. 5.2, Figs. 7(d), 7(f), model (18)".into(),
        kind: Qualitative,
        paper_value: "T_sr = T_dr = 0".into(),
        ridelab_value: format!(
            "idealised model (18): peak T_sr {}, T_dr {}",
            significant(ideal_tsr, 2),
            significant(ideal_tdr, 2)
        ),
        verdict: Verdict::of(ideal_tsr <= 1e-9 && ideal_tdr <= 1e-9),
        explanation: "holds for the idealised equations (18), which are two independent quarter cars by construction".into(),
    });
    let dual_tsr = pk("dual_damper", "t_sr").value;
    out.push(Claim {
        id: "zhang.decoupled_rear_still_dual_damper",
        claim: "the dual-damper car (eqs. 16 with the controller 19) makes the rear stand still".into(),
        source: "Sec. 4–5.2, Figs. 7(d), 7(f)".into(),
        kind: Qualitative,
        paper_value: "T_sr = T_dr = 0".into(),
        ridelab_value: format!(
            "peak T_sr {dual_tsr:.3} ({:.1} % of the coupled car's {:.3})",
            100.0 * dual_tsr / tsr.value,
            tsr.value
        ),
        verdict: Verdict::of(dual_tsr <= 0.05 * tsr.value),
        explanation: "the wheel forces F_uf = −F_ur = K_c φ'' act between the wheels and the road side, not on the body, so the body equations keep their coupling; the paper's figures match model (18), not its own eqs. (16)+(19)".into(),
    });

    let tgs: Vec<f64> = ["coupled", "dual_damper", "ideal_decoupled"]
        .iter()
        .map(|d| pk(d, "t_g").value)
        .collect();
    let (lo, hi) = tgs
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(a, b), &v| (a.min(v), b.max(v)));
    let spread = 100.0 * (hi / lo - 1.0);
    out.push(Claim {
        id: "zhang.tg_unchanged",
        claim: "the body-centre transmissibility T_g does not change with the decoupling".into(),
        source: "Sec. 5.2, Fig. 7(a)".into(),
        kind: Qualitative,
        paper_value: "unchanged".into(),
        ridelab_value: format!(
            "peak T_g {:.4} / {:.4} / {:.4} (coupled / dual damper / ideal), spread {spread:.2} %",
            tgs[0], tgs[1], tgs[2]
        ),
        verdict: Verdict::of(spread <= 2.0),
        explanation: "taken as unchanged when the peaks agree within 2 %".into(),
    });

    let front = |d: &str| {
        (
            change_pct(pk(d, "t_sf").value, tsf.value),
            change_pct(pk(d, "t_df").value, pk("coupled", "t_df").value),
        )
    };
    let (sf_d, df_d) = front("dual_damper");
    let (sf_i, df_i) = front("ideal_decoupled");
    let slight = [sf_d, df_d, sf_i, df_i].iter().all(|v| v.abs() <= 10.0);
    out.push(Claim {
        id: "zhang.front_changes_slight",
        claim: "only slight variations of the front T_sf and T_df occur with the decoupling".into(),
        source: "Sec. 5.2, Figs. 7(c), 7(e)".into(),
        kind: Qualitative,
        paper_value: "slight".into(),
        ridelab_value: format!(
            "peak changes against coupled: dual damper T_sf {sf_d:+.1} %, T_df {df_d:+.1} %; ideal T_sf {sf_i:+.1} %, T_df {df_i:+.1} %"
        ),
        verdict: Verdict::of(slight),
        explanation: "taken as slight within ±10 % of the coupled peaks; the ideal model moves the front body peak most, since its front quarter car has the equivalent sprung mass m_sf alone".into(),
    });

    let (ag_c, ag_d) = (
        peak(e.fig8, "coupled", "body_accel"),
        peak(e.fig8, "dual_damper", "body_accel"),
    );
    out.push(Claim {
        id: "zhang.fig8_body_accel_same",
        claim: "under the rounded pulse, the body-centre acceleration a_g remains the same".into(),
        source: "Sec. 5.3, Fig. 8(a)".into(),
        kind: Qualitative,
        paper_value: "unchanged".into(),
        ridelab_value: format!(
            "peak |a_g| {ag_d:.3} m/s² (dual damper) vs {ag_c:.3} (coupled): {:+.1} %",
            change_pct(ag_d, ag_c)
        ),
        verdict: Verdict::of(change_pct(ag_d, ag_c).abs() <= 5.0),
        explanation: "taken as the same within 5 % of the peak".into(),
    });
    let (ph_c, ph_d, ph_i) = (
        peak(e.fig8, "coupled", "pitch_accel"),
        peak(e.fig8, "dual_damper", "pitch_accel"),
        peak(e.fig8, "ideal_decoupled", "pitch_accel"),
    );
    out.push(Claim {
        id: "zhang.fig8_pitch_lower",
        claim: "under the rounded pulse, the decoupled car's pitch acceleration is obviously lower".into(),
        source: "Sec. 5.3, Fig. 8(b)".into(),
        kind: Qualitative,
        paper_value: "obviously lower".into(),
        ridelab_value: format!(
            "peak |a_φ| {ph_d:.3} rad/s² (dual damper, {:+.1} %), {ph_i:.3} (ideal model, {:+.1} %) vs {ph_c:.3} (coupled)",
            change_pct(ph_d, ph_c),
            change_pct(ph_i, ph_c)
        ),
        verdict: Verdict::of(ph_d < 0.9 * ph_c),
        explanation: "judged on the dual-damper car, the design the paper proposes, with 'obviously lower' taken as 10 % or more below the coupled peak; the idealised model (18), which the paper's figures match, lowers it much more".into(),
    });
    let (dr_c, dr_d, dr_i) = (
        peak(e.fig8, "coupled", "rear_travel"),
        peak(e.fig8, "dual_damper", "rear_travel"),
        peak(e.fig8, "ideal_decoupled", "rear_travel"),
    );
    out.push(Claim {
        id: "zhang.fig8_rear_zero",
        claim: "under the rounded pulse, the decoupled car's rear acceleration a_sr and travel x_dr are zero".into(),
        source: "Sec. 5.3, Figs. 8(d), 8(f)".into(),
        kind: Qualitative,
        paper_value: "zero".into(),
        ridelab_value: format!(
            "peak |x_dr| {:.2} mm (dual damper), {} mm (ideal), {:.2} mm (coupled)",
            1e3 * dr_d,
            significant(1e3 * dr_i, 2),
            1e3 * dr_c
        ),
        verdict: Verdict::of(dr_d <= 0.05 * dr_c),
        explanation: "zero for the idealised model (18) only; the dual-damper car, as in Fig. 7, keeps most of the rear motion".into(),
    });
    let (lo8, hi8) = range(e.fig8, "coupled", "body_accel");
    out.push(Claim {
        id: "zhang.fig8_body_accel_axis",
        claim: "Fig. 8(a)'s axis spans the body-centre acceleration of the pulse: −1.2 to 1.8 m/s²"
            .into(),
        source: "Fig. 8(a) axis".into(),
        kind: Quantitative,
        paper_value: "within [−1.2, 1.8] m/s²".into(),
        ridelab_value: format!("a_g from {lo8:.3} to {hi8:.3} m/s² (coupled)"),
        verdict: Verdict::of(lo8 >= -1.2 * 1.05 && (0.6..=1.8 * 1.05).contains(&hi8)),
        explanation:
            "the curve fits the paper's axis (5 % margin) and fills more than a third of it".into(),
    });

    let mr = "semi_decoupled_mr";
    let (a11c, a11m) = (
        peak(e.fig11, "coupled", "body_accel"),
        peak(e.fig11, mr, "body_accel"),
    );
    let (p11c, p11m) = (
        peak(e.fig11, "coupled", "pitch_accel"),
        peak(e.fig11, mr, "pitch_accel"),
    );
    out.push(Claim {
        id: "zhang.fig11_semi_reduces_body",
        claim: "the semi-decoupled (MR damper) car reduces a_g and a_φ significantly".into(),
        source: "Sec. 5.4, Figs. 11(a), 11(b) (a hardware-in-the-loop experiment)".into(),
        kind: Qualitative,
        paper_value: "significantly lower".into(),
        ridelab_value: format!(
            "simulated: peak |a_g| {:+.1} %, |a_φ| {:+.1} % against coupled",
            change_pct(a11m, a11c),
            change_pct(p11m, p11c)
        ),
        verdict: Verdict::of(a11m < 0.9 * a11c && p11m < 0.9 * p11c),
        explanation: "ridelab simulates the experiment's setting with an assumed MR damper (Spencer 1997 parameters, clipped-optimal command); the paper's front damper was real hardware".into(),
    });
    let (t_c, t_m) = (
        settling_time_s(e.fig11, "coupled", "body_accel", 0.02),
        settling_time_s(e.fig11, mr, "body_accel", 0.02),
    );
    out.push(Claim {
        id: "zhang.fig11_settling_delayed",
        claim: "the semi-decoupled car's settling is delayed by about 0.3 s (regulating the MR current)".into(),
        source: "Sec. 5.4, Figs. 11(a), 11(c)".into(),
        kind: Quantitative,
        paper_value: "≈ +0.3 s".into(),
        ridelab_value: format!(
            "simulated: a_g within 2 % of its peak after {t_m:.2} s vs {t_c:.2} s (coupled): {:+.2} s",
            t_m - t_c
        ),
        verdict: Verdict::of((t_m - t_c - 0.3).abs() <= 0.1),
        explanation: "the delay comes from the real damper's current regulation in the hardware-in-the-loop rig, which the simulated damper (instant command) does not have".into(),
    });
    let (r11c, r11m, r11i) = (
        peak(e.fig11, "coupled", "rear_body_accel"),
        peak(e.fig11, mr, "rear_body_accel"),
        peak(e.fig11, "ideal_decoupled", "rear_body_accel"),
    );
    out.push(Claim {
        id: "zhang.fig11_rear_weakened",
        claim: "the semi-decoupled car's rear vibration is significantly weakened against the coupled car, though not as well as full decoupling".into(),
        source: "Sec. 5.4, Figs. 11(d), 11(f)".into(),
        kind: Qualitative,
        paper_value: "weaker than coupled, stronger than decoupled".into(),
        ridelab_value: format!(
            "simulated peak |a_sr| {r11m:.3} m/s² vs {r11c:.3} (coupled), {} (ideal)",
            significant(r11i, 2)
        ),
        verdict: Verdict::of(r11m < 0.9 * r11c && r11m > r11i),
        explanation: "ordering checked on the simulated run; 'significantly' taken as 10 % or more below coupled".into(),
    });
    out.push(Claim {
        id: "zhang.fig11_hil_is_measured",
        claim: "Fig. 11's curves are measured on a hardware-in-the-loop rig with a real front MR damper".into(),
        source: "Sec. 5.4, Figs. 9–11".into(),
        kind: Qualitative,
        paper_value: "measured curves".into(),
        ridelab_value: "a simulation of the experiment's setting (no measured data)".into(),
        verdict: Verdict::CannotCheck,
        explanation: "the measured signals are not published, and the damper's parameters are not given; ridelab's Fig. 11 is labelled a simulation of the setting, not a reproduction".into(),
    });
    out
}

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
