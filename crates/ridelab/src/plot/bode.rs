//! Bode plots: magnitude (dB) over unwrapped phase (degrees), one SVG, log or linear Hz axis.

use crate::analysis::bode::BodeData;
use crate::error::Result;
use crate::plot::line_chart::{render_stacked_svg, LineChart, Series};

/// How far below its largest value the magnitude panel reaches, dB (10⁻⁸ of the peak).
pub const MAX_DEPTH_DB: f64 = 160.0;

/// One or more channels (or designs) on shared magnitude and phase panels.
pub fn bode_svg(curves: &[(String, &BodeData)], log_axis: bool) -> Result<String> {
    let first = curves.first().map(|c| c.1);
    let title = first.map_or_else(String::new, |b| format!("{} / {}", b.output, b.input));
    let unit = first.map_or_else(String::new, |b| b.unit.clone());
    // The magnitude axis spans what can be read: a value more than MAX_DEPTH_DB below the
    // largest (an acceleration at 0 Hz, exactly 0 in theory, is 1e-15 in double precision:
    // -300 dB) would flatten every curve into a line; such points are left out and the panel
    // says so. The data (JSON, CSV) keep them.
    let top_db = curves
        .iter()
        .flat_map(|(_, b)| b.magnitude_db.iter().copied())
        .fold(f64::NEG_INFINITY, f64::max);
    let floor_db = top_db - MAX_DEPTH_DB;
    let mut hidden = 0usize;
    let series = |f: fn(&BodeData) -> &Vec<f64>, hide: bool, hidden: &mut usize| -> Vec<Series> {
        curves
            .iter()
            .map(|(label, b)| Series {
                label: label.clone(),
                points: b
                    .freq_hz
                    .iter()
                    .copied()
                    .zip(f(b).iter().copied())
                    .zip(&b.magnitude_db)
                    .filter(|(_, db)| {
                        let keep = !hide || **db >= floor_db;
                        *hidden += usize::from(!keep);
                        keep
                    })
                    .map(|(p, _)| p)
                    .collect(),
                ..Default::default()
            })
            .collect()
    };
    let mag_series = series(|b| &b.magnitude_db, true, &mut hidden);
    let phase_series = series(|b| &b.phase_deg, false, &mut 0);
    let y_label = if matches!(unit.as_str(), "" | "1" | "-") {
        "|H| [dB]".to_string()
    } else {
        format!("|H| [dB re 1 {unit}]")
    };
    let mag = LineChart {
        title: "magnitude".into(),
        x_label: "frequency [Hz]".into(),
        y_label,
        series: mag_series,
        x_log: log_axis,
        note: (hidden > 0).then(|| {
            format!(
                "{hidden} points more than {MAX_DEPTH_DB:.0} dB below the peak are not drawn (they are in the data)"
            )
        }),
        size_px: (760, 380),
        y_from_zero: false,
        ..Default::default()
    };
    let phase = LineChart {
        title: "phase".into(),
        x_label: "frequency [Hz]".into(),
        y_label: "phase [deg]".into(),
        series: phase_series,
        x_log: log_axis,
        note: None,
        size_px: (760, 380),
        y_from_zero: false,
        ..Default::default()
    };
    render_stacked_svg(&format!("Bode diagram {title}"), &[mag, phase], (760, 790))
}

#[cfg(test)]
mod tests {
    use super::bode_svg;
    use crate::analysis::bode::BodeData;

    #[test]
    fn a_zero_at_0_hz_does_not_set_the_axis_and_a_ratio_reads_in_plain_db() {
        // an acceleration's 0 Hz value, 1e-15 in double precision where the truth is 0
        let f: Vec<f64> = (0..=40).map(|k| k as f64 * 0.5).collect();
        let mag: Vec<f64> = f
            .iter()
            .map(|&x| if x == 0.0 { 1e-15 } else { x / (1.0 + x * x) })
            .collect();
        let data = BodeData {
            input: "road_front".into(),
            output: "body_accel".into(),
            unit: "1".into(),
            freq_hz: f.clone(),
            magnitude_db: mag.iter().map(|m| 20.0 * m.log10()).collect(),
            magnitude: mag,
            phase_deg: vec![0.0; f.len()],
            omitted_freq_hz: vec![],
            omitted_reason: None,
        };
        let svg = bode_svg(&[("coupled".into(), &data)], false).unwrap();
        let lowest = svg
            .split("<text")
            .filter_map(|t| {
                let v = t
                    .split('>')
                    .nth(1)?
                    .split('<')
                    .next()?
                    .trim()
                    .replace('\u{2212}', "-");
                v.parse::<f64>().ok()
            })
            .fold(f64::INFINITY, f64::min);
        assert!(lowest > -200.0, "the magnitude axis reaches {lowest}");
        assert!(svg.contains("1 points more than 160 dB below the peak are not drawn"));
        assert!(
            svg.contains("|H| [dB]") && !svg.contains("dB re 1 1"),
            "a ratio"
        );
    }
}
