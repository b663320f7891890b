//! Time histories as SVG: one panel per output, every run overlaid in each panel (e.g. coupled
//! vs decoupled under the same pulse). The data comes from `time::TimeResponse`.

use crate::error::{Error, Result};
use crate::plot::line_chart::{render_stacked_svg, LineChart, Series};
use crate::plot::units::readable;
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
    let t_end = first.1.time_s.last().copied().unwrap_or(0.0);
    let shown_s = shown_until(runs, &names)?.min(t_end);
    let mut charts = Vec::new();
    for name in &names {
        let idx = first.1.channel_index(name)?;
        let unit = &first.1.channels[idx].unit;
        let mut max_abs = 0.0f64;
        for (_, r) in runs {
            max_abs = r.series(name)?.iter().fold(max_abs, |m, v| m.max(v.abs()));
        }
        let (factor, shown_unit) = readable(unit, max_abs);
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
                    .filter(|(t, _)| **t <= shown_s * (1.0 + 1e-12))
                    .map(|(t, y)| (*t, factor * *y))
                    .collect(),
                ..Default::default()
            });
        }
        charts.push(LineChart {
            title: name.clone(),
            x_label: "time [s]".into(),
            y_label: format!("{name} [{shown_unit}]"),
            series,
            size_px: (900, 260),
            ..Default::default()
        });
    }
    let height = 260 * charts.len() as u32;
    render_stacked_svg(title, &charts, (900, height + 30))
}

/// Where the plot may end: a quarter past the last time any shown signal is still more than 5 %
/// of its largest excursion from its final value, rounded up to a 0.5 s (or 10 % of the run)
/// step; the whole run when it never settles.
fn shown_until(runs: &[(String, &TimeResponse)], names: &[String]) -> Result<f64> {
    let mut settle = 0.0f64;
    let mut t_end = 0.0f64;
    for (_, r) in runs {
        t_end = t_end.max(r.time_s.last().copied().unwrap_or(0.0));
        for name in names {
            let v = r.series(name)?;
            let Some(&last) = v.last() else { continue };
            let peak = v.iter().fold(0.0f64, |m, y| m.max((y - last).abs()));
            if let Some(k) = v.iter().rposition(|y| (y - last).abs() > 0.05 * peak) {
                settle = settle.max(r.time_s[k]);
            }
        }
    }
    let step = if t_end > 5.0 { 0.1 * t_end } else { 0.5 };
    let until = (1.25 * settle / step).ceil() * step;
    Ok(if until > 0.0 && until < 0.9 * t_end {
        until
    } else {
        t_end
    })
}
