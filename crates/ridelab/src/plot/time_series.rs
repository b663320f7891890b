//! Time histories as SVG: one panel per output, every run overlaid in each panel (e.g. coupled
//! vs decoupled under the same pulse). The data comes from `time::TimeResponse`.

use crate::error::{Error, Result};
use crate::plot::line_chart::{render_stacked_svg, LineChart, Series};
use crate::plot::units::{readable, significant};
use crate::time::TimeResponse;

/// Panels for `outputs` (all channels when empty), overlaying the labelled runs, over the whole
/// run, or to `end_s` when given (the title then says how much of the run is shown). One
/// display unit per SI unit across the figure (all displacements in mm, say), so panels read
/// alike. Every sample is passed on; the chart draws what its pixels can show.
pub fn time_series_svg(
    title: &str,
    runs: &[(String, &TimeResponse)],
    outputs: &[String],
    end_s: Option<f64>,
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
    let t_end = runs
        .iter()
        .filter_map(|(_, r)| r.time_s.last().copied())
        .fold(0.0f64, f64::max);
    let shown_s = end_s.map_or(t_end, |e| e.min(t_end));
    let title = if shown_s < t_end {
        format!(
            "{title} (the first {} s of the {} s run)",
            significant(shown_s, 3),
            significant(t_end, 3)
        )
    } else {
        title.to_string()
    };
    // the largest excursion of each SI unit over every panel: one display unit for each
    let mut unit_max: Vec<(String, f64)> = Vec::new();
    for name in &names {
        let unit = first.1.channels[first.1.channel_index(name)?]
            .unit
            .to_string();
        let mut m = 0.0f64;
        for (_, r) in runs {
            m = r.series(name)?.iter().fold(m, |m, v| m.max(v.abs()));
        }
        match unit_max.iter_mut().find(|(u, _)| *u == unit) {
            Some((_, best)) => *best = best.max(m),
            None => unit_max.push((unit, m)),
        }
    }
    let mut charts = Vec::new();
    for name in &names {
        let idx = first.1.channel_index(name)?;
        let unit = first.1.channels[idx].unit.to_string();
        let max_abs = unit_max
            .iter()
            .find(|(u, _)| *u == unit)
            .map_or(0.0, |(_, m)| *m);
        let (factor, shown_unit) = readable(&unit, max_abs);
        let mut series = Vec::new();
        for (label, r) in runs {
            let v = r.series(name)?;
            series.push(Series {
                label: label.clone(),
                points: r
                    .time_s
                    .iter()
                    .zip(v)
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
    render_stacked_svg(&title, &charts, (900, height + 30))
}

/// Where a plot of a transient may end, for a caller that wants the interesting part (pass it
/// as `end_s`): a quarter past the last time any of `names` is still more than 5 % of its
/// largest excursion from its final value, rounded up to a 0.5 s (or 10 % of the run) step; the
/// whole run when it never settles. `names` empty: every channel.
///
/// # Errors
/// [`Error::UnknownChannel`] for a name the runs do not have.
pub fn settled_end_s(runs: &[(String, &TimeResponse)], names: &[String]) -> Result<f64> {
    let all: Vec<String>;
    let names = if names.is_empty() {
        // every channel, as the figure shows them
        all = runs.first().map_or_else(Vec::new, |(_, r)| {
            r.channels.iter().map(|c| c.name.to_string()).collect()
        });
        &all
    } else {
        names
    };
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

#[cfg(test)]
mod tests {
    use super::{settled_end_s, time_series_svg};
    use crate::channel::Channel;
    use crate::time::TimeResponse;

    /// A decaying oscillation in metres (peak 0.3 m) beside a 4 mm one, over 10 s.
    fn run() -> TimeResponse {
        let time_s: Vec<f64> = (0..=10_000).map(|k| k as f64 * 1e-3).collect();
        let big = time_s
            .iter()
            .map(|t| 0.3 * (-3.0 * t).exp() * (9.0 * t).sin())
            .collect();
        let small = time_s
            .iter()
            .map(|t| 0.004 * (-3.0 * t).exp() * (9.0 * t).cos())
            .collect();
        TimeResponse {
            time_s,
            channels: vec![Channel::new("big", "m", ""), Channel::new("small", "m", "")],
            values: vec![big, small],
            method: String::new(),
            stats: Default::default(),
        }
    }

    fn last_tick_s(svg: &str) -> f64 {
        // the largest number written under an x axis
        svg.split("<text")
            .filter_map(|t| {
                t.split('>')
                    .nth(1)?
                    .split('<')
                    .next()?
                    .trim()
                    .parse::<f64>()
                    .ok()
            })
            .fold(0.0, f64::max)
    }

    #[test]
    fn a_plot_shows_the_whole_run_unless_told_and_then_says_where_it_stops() {
        let r = run();
        let runs = [("run".to_string(), &r)];
        let names = ["big".to_string(), "small".to_string()];
        let whole = time_series_svg("t", &runs, &names, None).unwrap();
        assert!(!whole.contains("of the 10 s run"));
        assert!(
            last_tick_s(&whole) >= 10.0,
            "the axis reaches the end of the run"
        );
        let end = settled_end_s(&runs, &names).unwrap();
        assert!(end > 0.5 && end < 5.0, "{end}");
        let part = time_series_svg("t", &runs, &names, Some(end)).unwrap();
        assert!(
            part.contains(&format!("(the first {end} s of the 10 s run)")),
            "title"
        );
        assert!(last_tick_s(&part) < 10.0);
    }

    #[test]
    fn panels_of_one_unit_share_one_display_unit() {
        let r = run();
        let svg = time_series_svg("t", &[("run".into(), &r)], &[], None).unwrap();
        // 0.3 m reads in m, and so does the 4 mm panel beside it (not [mm] in one, [m] in the other)
        assert!(
            svg.contains("big [m]") && svg.contains("small [m]"),
            "units"
        );
        assert!(!svg.contains("[mm]"));
    }
}
