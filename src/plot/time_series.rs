//! Time histories as SVG: one panel per output, every run overlaid in each panel (e.g. coupled
//! vs decoupled under the same pulse). The data comes from `time::TimeResponse`.

use crate::error::{Error, Result};
use crate::plot::line_chart::{render_stacked_svg, LineChart, Series};
use crate::time::TimeResponse;

/// Panels for `outputs` (all channels when empty), overlaying the labelled runs.
pub fn time_series_svg(
    title: &str,
    runs: &[(String, &TimeResponse)],
    outputs: &[String],
) -> Result<String> {
    let first = runs.first().ok_or_else(|| Error::Plot {
        name: title.into(),
        message: "no runs to draw".into(),
    })?;
    let names: Vec<String> = if outputs.is_empty() {
        first
            .1
            .channels
            .iter()
            .map(|c| c.name.to_string())
            .collect()
    } else {
        outputs.to_vec()
    };
    let mut charts = Vec::new();
    for (i, name) in names.iter().enumerate() {
        let idx = first.1.channel_index(name)?;
        let unit = &first.1.channels[idx].unit;
        let mut series = Vec::new();
        for (label, r) in runs {
            let v = r.series(name)?;
            // Beyond ~4000 points per curve an SVG only gets heavier, not sharper.
            let stride = (r.time_s.len() / 4000).max(1);
            series.push(Series {
                label: label.clone(),
                points: r
                    .time_s
                    .iter()
                    .zip(v)
                    .step_by(stride)
                    .map(|(t, y)| (*t, *y))
                    .collect(),
            });
        }
        charts.push(LineChart {
            title: if i == 0 {
                format!("{title} — {name}")
            } else {
                name.clone()
            },
            x_label: "time [s]".into(),
            y_label: format!("{name} [{unit}]"),
            series,
            x_log: false,
            note: None,
            size_px: (900, 260),
            y_from_zero: false,
        });
    }
    let height = 260 * charts.len() as u32;
    render_stacked_svg(&charts, (900, height))
}
