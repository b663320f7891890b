//! The claims ledger of Zhang et al. (2016).

use ridelab::analysis::coupling::DesignComparison;
use ridelab::analysis::modes::DesignModes;
use ridelab::plot::units::significant;

use super::{change_pct, peak, range, settling_time_s, Claim, Kind, Verdict};
use crate::paper_runs::RunSet;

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

/// Every result Zhang et al. (2016) state in §5 and the conclusions, against ridelab's runs of
/// the same car (Table 1) and excitations.
pub fn zhang2016(e: &ZhangEvidence) -> Vec<Claim> {
    let mut out = Vec::new();
    coupling_and_resonance(e, &mut out);
    fig6_forces(e, &mut out);
    fig7_indexes(e, &mut out);
    fig8_fig11_runs(e, &mut out);
    out
}

/// The design of that name in the comparison.
fn design<'c>(
    cmp: &'c DesignComparison,
    name: &str,
) -> &'c ridelab::analysis::coupling::DesignIndexes {
    cmp.designs
        .iter()
        .find(|d| d.design.name() == name)
        .expect("every design is compared")
}

/// A design's index at exactly `f` Hz of the report grid.
fn at_hz_of(cmp: &DesignComparison, d: &str, key: &str, f: f64) -> f64 {
    let k = cmp
        .freq_hz
        .iter()
        .position(|&x| (x - f).abs() < 1e-9)
        .expect("the report grid holds the frequency");
    design(cmp, d).curve(key).values[k]
}

/// K_c and where the body resonates (§5, the coupling coefficient and the 1.5 Hz statement).
fn coupling_and_resonance(e: &ZhangEvidence, out: &mut Vec<Claim>) {
    use Kind::Quantitative;
    let cmp = e.comparison;
    let pk = |d: &str, key: &str| design(cmp, d).curve(key).peak;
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
}

/// Fig. 6: the suspension forces under the 1.5 Hz sine.
fn fig6_forces(e: &ZhangEvidence, out: &mut Vec<Claim>) {
    use Kind::Qualitative;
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
}

/// Fig. 7 and its discussion: the transmissibility and pitch indexes of the three designs.
fn fig7_indexes(e: &ZhangEvidence, out: &mut Vec<Claim>) {
    use Kind::Qualitative;
    let cmp = e.comparison;
    let pk = |d: &str, key: &str| design(cmp, d).curve(key).peak;
    let at_hz = |d: &str, key: &str, f: f64| at_hz_of(cmp, d, key, f);
    let kc = cmp.metrics.coupling_coefficient;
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
}

/// Figs. 8 and 11: the pulse runs and the MR run.
fn fig8_fig11_runs(e: &ZhangEvidence, out: &mut Vec<Claim>) {
    use Kind::{Qualitative, Quantitative};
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
}
