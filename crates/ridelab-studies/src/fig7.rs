//! Zhang et al. (2016) Fig. 7: its six panels, one SVG each, with every design overlaid.

use ridelab::analysis::coupling::{DesignComparison, COUPLING_INDEXES};
use ridelab::plot::line_chart::{render_svg, LineChart, Series};
use ridelab::plot::transmissibility::Panel;
use ridelab::Result;

/// Renders Fig. 7 (a)–(f) from a comparison; `paper`: titled as the paper's panels (the model is
/// the paper's), else by what they show.
pub fn fig7_panels(cmp: &DesignComparison, paper: bool) -> Result<Vec<Panel>> {
    let letters = ["a", "b", "c", "d", "e", "f"];
    COUPLING_INDEXES
        .iter()
        .zip(letters)
        .map(|(spec, letter)| {
            let series = cmp
                .designs
                .iter()
                .map(|d| Series {
                    label: d.label.to_string(),
                    points: cmp.freq_hz.iter().copied().zip(d.curve(spec.key).values.iter().copied()).collect(),
                    ..Default::default()
                })
                .collect();
            let y_label = if spec.harmonic_rms {
                format!("RMS pitch acceleration [{}]", spec.unit)
            } else {
                "transmissibility [-]".to_string()
            };
            let note = if spec.harmonic_rms {
                format!(
                    "front tyre excited, harmonic amplitude X = {} cm, rear road still; RMS = |H|·X/√2",
                    cmp.amplitude_m * 100.0
                )
            } else {
                "front tyre excited (x_ir = 0); |output / x_if|".to_string()
            };
            let chart = LineChart {
                title: if paper {
                    format!("Fig. 7({letter}) {}", spec.title)
                } else {
                    spec.title.to_string()
                },
                x_label: "frequency [Hz]".to_string(),
                y_label,
                series,
                x_log: false,
                note: Some(note),
                size_px: (760, 460),
                y_from_zero: true,
                ..Default::default()
            };
            Ok(Panel {
                spec: *spec,
                file_stem: format!("fig7{letter}_{}", spec.key),
                svg: render_svg(&chart)?,
            })
        })
        .collect()
}
