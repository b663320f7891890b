//! Bode plots: magnitude (dB) over unwrapped phase (degrees), one SVG, log or linear Hz axis.

use crate::analysis::bode::BodeData;
use crate::error::Result;
use crate::plot::line_chart::{render_stacked_svg, LineChart, Series};

/// One or more channels (or designs) on shared magnitude and phase panels.
pub fn bode_svg(curves: &[(String, &BodeData)], log_axis: bool) -> Result<String> {
    let first = curves.first().map(|c| c.1);
    let title = first.map_or_else(String::new, |b| format!("{} / {}", b.output, b.input));
    let unit = first.map_or_else(String::new, |b| b.unit.clone());
    let series = |f: fn(&BodeData) -> &Vec<f64>| -> Vec<Series> {
        curves
            .iter()
            .map(|(label, b)| Series {
                label: label.clone(),
                points: b
                    .freq_hz
                    .iter()
                    .copied()
                    .zip(f(b).iter().copied())
                    .collect(),
                ..Default::default()
            })
            .collect()
    };
    let mag = LineChart {
        title: "magnitude".into(),
        x_label: "frequency [Hz]".into(),
        y_label: format!("|H| [dB re 1 {unit}]"),
        series: series(|b| &b.magnitude_db),
        x_log: log_axis,
        note: None,
        size_px: (760, 380),
        y_from_zero: false,
        ..Default::default()
    };
    let phase = LineChart {
        title: "phase".into(),
        x_label: "frequency [Hz]".into(),
        y_label: "phase [deg]".into(),
        series: series(|b| &b.phase_deg),
        x_log: log_axis,
        note: None,
        size_px: (760, 380),
        y_from_zero: false,
        ..Default::default()
    };
    render_stacked_svg(&format!("Bode diagram {title}"), &[mag, phase], (760, 790))
}
