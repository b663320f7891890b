//! `summary.md`: what the numbers say about each design's decoupling, written from the numbers
//! (so a changed model changes the conclusions), plus the tables the HTML page repeats.

use crate::report::untrusted::md_text;
use std::fmt::Write;

use crate::analysis::coupling::{DesignComparison, COUPLING_INDEXES};
use crate::model::{HalfCarDesign, Model};
use crate::plot::units::{significant, typeset};

/// Where wheel hop lives, for the rear-travel finding (Hz).
const WHEEL_HOP_BAND_HZ: f64 = 5.0;

/// Below this, a transmissibility is "no motion at all" (it is exactly 0 for `ideal_decoupled`).
const MOTIONLESS: f64 = 1e-12;

/// Findings as sentences, one per design question, derived from the comparison. `paper`: the
/// model is Zhang et al.'s Table 1 car, so sentences may compare with the paper's figures and
/// claims; for any other model they speak of the model alone.
pub fn findings(cmp: &DesignComparison, paper: bool) -> Vec<String> {
    let said = |claim: &str| {
        if paper {
            claim.to_string()
        } else {
            String::new()
        }
    };
    let m = &cmp.metrics;
    let peak = |d: HalfCarDesign, key: &str| {
        cmp.designs
            .iter()
            .find(|x| x.design == d)
            .expect("all designs")
            .curve(key)
            .peak
    };
    let mut out = Vec::new();
    let coupled_state = if (m.dynamic_index - 1.0).abs() < 1e-9 {
        "so front and rear are uncoupled already (DI = 1)"
    } else {
        "so the front and rear of the conventional car are coupled (DI ≠ 1)"
    };
    out.push(format!(
        "Coupling coefficient K_c = {:.4} kg m and dynamic index DI = J/(M a b) = {:.4}, {coupled_state}.",
        m.coupling_coefficient, m.dynamic_index
    ));
    let c_sr = peak(HalfCarDesign::Coupled, "t_sr");
    let i_sr = peak(HalfCarDesign::IdealDecoupled, "t_sr");
    let i_dr = peak(HalfCarDesign::IdealDecoupled, "t_dr");
    out.push(if i_sr.value < MOTIONLESS && i_dr.value < MOTIONLESS {
        format!(
            "`ideal_decoupled` (eq. 18): with only the front tyre excited the rear does not move at all \
             (peak T_sr = {}, T_dr = {}), against peak T_sr = {:.4} at {:.3} Hz for the coupled car.{}",
            significant(i_sr.value, 2),
            significant(i_dr.value, 2),
            c_sr.value,
            c_sr.freq_hz,
            said(" This is what the paper's Figs. 7(d) and 7(f) show.")
        )
    } else {
        format!(
            "`ideal_decoupled` (eq. 18): the rear still moves (peak T_sr = {:.4}); the model is not decoupled.",
            i_sr.value
        )
    });
    let d_sr = peak(HalfCarDesign::DualDamper, "t_sr");
    let d_dr = peak(HalfCarDesign::DualDamper, "t_dr");
    let c_dr = peak(HalfCarDesign::Coupled, "t_dr");
    out.push(if d_sr.value < MOTIONLESS {
        "`dual_damper`: the rear does not move for front excitation; the design decouples the car.".to_string()
    } else {
        format!(
            "`dual_damper` (the full 4-DOF equations with the controller F_uf = -F_ur = g φ'', g = {:.4} kg m): \
             the rear is **not** motionless. Peak T_sr = {:.4} at {:.3} Hz ({:.1} % of the coupled car's) and \
             peak T_dr = {:.4} ({:.1} % of coupled).{}",
            m.dual_damper_gain_kg_m,
            d_sr.value,
            d_sr.freq_hz,
            100.0 * d_sr.value / c_sr.value,
            d_dr.value,
            100.0 * d_dr.value / c_dr.value,
            said(" The paper's claim that this design makes the rear stand still does not hold for its own \
                  equations; its figures match the idealised model (18) instead.")
        )
    });
    // Above the body modes: what reaches the rear around wheel hop (grid values, ≥ 5 Hz).
    let band_max = |d: HalfCarDesign, key: &str| -> (f64, f64) {
        let c = cmp
            .designs
            .iter()
            .find(|x| x.design == d)
            .expect("all designs")
            .curve(key);
        cmp.freq_hz
            .iter()
            .zip(&c.values)
            .filter(|(f, _)| **f >= WHEEL_HOP_BAND_HZ)
            .fold(
                (0.0, 0.0),
                |best, (f, v)| if *v > best.0 { (*v, *f) } else { best },
            )
    };
    let (c_hop, c_hop_f) = band_max(HalfCarDesign::Coupled, "t_dr");
    let (d_hop, d_hop_f) = band_max(HalfCarDesign::DualDamper, "t_dr");
    if c_hop > 0.0 && d_hop > 1.5 * c_hop {
        // compare at the same frequency: the coupled car's own maximum lies elsewhere
        let coupled_at = cmp
            .designs
            .iter()
            .find(|x| x.design == HalfCarDesign::Coupled)
            .map(|x| {
                let c = x.curve("t_dr");
                let k = cmp.freq_hz.iter().position(|&f| f == d_hop_f).unwrap_or(0);
                c.values[k]
            })
            .unwrap_or(f64::NAN);
        out.push(format!(
            "Rear travel around wheel hop (≥ {WHEEL_HOP_BAND_HZ} Hz): the dual damper raises T_dr to {d_hop:.3} at {d_hop_f:.2} Hz, \
             where the coupled car's is {coupled_at:.4} ({:.0}×; the coupled car's own maximum above {WHEEL_HOP_BAND_HZ} Hz is \
             {c_hop:.3} at {c_hop_f:.2} Hz): its rear force F_ur = -g φ'' drives the rear wheel with the front's \
             wheel-hop pitch, so the rear suspension works harder, not less.",
            d_hop / coupled_at
        ));
    }
    let rms: Vec<_> = HalfCarDesign::ALL
        .iter()
        .map(|&d| peak(d, "rms_a_phi"))
        .collect();
    out.push(format!(
        "Pitch: peak RMS a_φ (X = {} cm) is {:.3} rad/s² at {:.2} Hz for the coupled car, {:.3} at {:.2} Hz \
         with the dual dampers ({:+.1} %) and {:.3} at {:.2} Hz for the ideal decoupled model ({:+.1} %){}.",
        cmp.amplitude_m * 100.0,
        rms[0].value,
        rms[0].freq_hz,
        rms[1].value,
        rms[1].freq_hz,
        100.0 * (rms[1].value / rms[0].value - 1.0),
        rms[2].value,
        rms[2].freq_hz,
        100.0 * (rms[2].value / rms[0].value - 1.0),
        match (paper, rms[1].value < rms[0].value) {
            (true, true) => ". The paper's claim of a lower pitch acceleration holds for the peak (at wheel hop)",
            (true, false) => ". The paper's claim of a lower pitch acceleration does not hold",
            (false, true) => ": the dual dampers lower the peak",
            (false, false) => ": the dual dampers do not lower the peak",
        }
    ));
    let tg: Vec<_> = HalfCarDesign::ALL.iter().map(|&d| peak(d, "t_g")).collect();
    let spread = tg.iter().map(|p| p.value).fold(f64::NEG_INFINITY, f64::max)
        / tg.iter().map(|p| p.value).fold(f64::INFINITY, f64::min)
        - 1.0;
    out.push(format!(
        "Body centre: peak T_g is {:.4} / {:.4} / {:.4} (coupled / dual damper / ideal decoupled), a spread of {:.2} %: \
         {}.",
        tg[0].value,
        tg[1].value,
        tg[2].value,
        100.0 * spread,
        match (spread < 0.02, paper) {
            (true, true) => "T_g is essentially unchanged, as the paper says",
            (true, false) => "T_g is essentially unchanged by the decoupling",
            _ => "T_g changes with the design",
        }
    ));
    out
}

/// The peak table: one row per design and index.
pub fn peak_rows(cmp: &DesignComparison) -> Vec<[String; 5]> {
    let mut rows = Vec::new();
    for d in &cmp.designs {
        for spec in COUPLING_INDEXES {
            let p = d.curve(spec.key).peak;
            rows.push([
                d.design.name().to_string(),
                spec.key.to_string(),
                significant(p.value, 5),
                if spec.unit == "1" {
                    "-".to_string()
                } else {
                    typeset(spec.unit)
                },
                // A curve that is zero everywhere has no peak frequency.
                if p.value == 0.0 {
                    "-".to_string()
                } else {
                    format!("{:.3}", p.freq_hz)
                },
            ]);
        }
    }
    rows
}

/// The whole `summary.md`; `paper` when the model is the paper's own car (its findings then
/// speak of the paper's figures).
pub fn summary_markdown(
    model: &Model,
    cmp: &DesignComparison,
    svg_files: &[String],
    paper: bool,
) -> String {
    let m = &cmp.metrics;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# Coupled vs decoupled half car: {}\n",
        md_text(&model.name)
    );
    if let Some(src) = &model.source {
        let _ = writeln!(s, "Source: {}\n", md_text(src));
    }
    let _ = writeln!(
        s,
        "Front tyre excited harmonically over {}–{} Hz ({} grid points; peaks located to {:.0e} Hz), rear road still. \
         Generated by `ridelab report`; the numbers are in `data.json` and `indexes.csv`.\n",
        cmp.freq_hz.first().copied().unwrap_or(0.0),
        cmp.freq_hz.last().copied().unwrap_or(0.0),
        cmp.freq_hz.len(),
        crate::analysis::transmissibility::PEAK_FREQ_TOL_HZ
    );
    let _ = writeln!(s, "## Findings\n");
    if !paper {
        let _ = writeln!(
            s,
            "The coupling study of Zhang et al. (2016) applied to this model: its coupled car, the dual-damper \
             design (their eqs. 16, 19) and the ideal decoupled model (their eq. 18).\n"
        );
    }
    for f in findings(cmp, paper) {
        let _ = writeln!(s, "- {f}");
    }
    let _ = writeln!(s, "\n## Coupling metrics\n");
    let _ = writeln!(s, "| quantity | value |\n|---|---|");
    let _ = writeln!(
        s,
        "| coupling coefficient K_c = (a b M_g − J)/(a + b) | {:.4} kg m |",
        m.coupling_coefficient
    );
    let _ = writeln!(
        s,
        "| dynamic index DI = J/(M_g a b) | {:.4} |",
        m.dynamic_index
    );
    let _ = writeln!(s, "| wheelbase a + b | {:.3} m |", m.wheelbase_m);
    let _ = writeln!(
        s,
        "| equivalent sprung masses m_sf, m_sr (eq. 18) | {:.2} kg, {:.2} kg |",
        m.equivalent_sprung_mass_front_kg, m.equivalent_sprung_mass_rear_kg
    );
    let _ = writeln!(
        s,
        "| dual-damper gain g | {:.4} kg m |",
        m.dual_damper_gain_kg_m
    );
    let _ = writeln!(s, "\n## Peaks over the band\n");
    let _ = writeln!(
        s,
        "| design | index | peak | unit | at [Hz] |\n|---|---|---|---|---|"
    );
    for r in peak_rows(cmp) {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} |",
            r[0], r[1], r[2], r[3], r[4]
        );
    }
    let _ = writeln!(
        s,
        "\nT_g body-centre, T_sf/T_sr front/rear body, T_df/T_dr front/rear suspension travel \
         transmissibilities (output / front road displacement, dimensionless: [-]); RMS a_φ the RMS pitch \
         acceleration under a harmonic front road of amplitude X."
    );
    let _ = writeln!(
        s,
        "\n## Plots{}\n",
        if paper { " (Fig. 7 of the paper)" } else { "" }
    );
    for f in svg_files {
        let _ = writeln!(s, "![{f}]({f})");
    }
    s
}
