//! Line charts as SVG strings: several labelled series over a linear or logarithmic frequency
//! axis, y range taken from the data. Text stays real `<text>` (no fonts needed).

use plotters::prelude::*;

use crate::error::{Error, Result};

/// One labelled curve.
#[derive(Debug, Clone)]
pub struct Series {
    /// The legend's text.
    pub label: String,
    /// (x, y) in data units.
    pub points: Vec<(f64, f64)>,
}

impl Series {
    /// A curve through (x_k, y_k).
    pub fn xy(label: impl Into<String>, x: &[f64], y: &[f64]) -> Series {
        Series {
            label: label.into(),
            points: x.iter().zip(y).map(|(a, b)| (*a, *b)).collect(),
        }
    }
}

/// What to draw; [`render_svg`] turns it into SVG text.
#[derive(Debug, Clone)]
pub struct LineChart {
    /// The title.
    pub title: String,
    /// The x axis label, with its unit.
    pub x_label: String,
    /// The y axis label, with its unit.
    pub y_label: String,
    /// The curves.
    pub series: Vec<Series>,
    /// A logarithmic x axis.
    pub x_log: bool,
    /// A line of small text under the title (e.g. the excitation amplitude).
    pub note: Option<String>,
    /// Width and height, px.
    pub size_px: (u32, u32),
    /// Start the y axis at 0 for non-negative data (transmissibility); false for dB and phase.
    pub y_from_zero: bool,
}

const PALETTE: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(23, 190, 207),
];

/// Renders the chart as a standalone SVG document.
pub fn render_svg(chart: &LineChart) -> Result<String> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, chart.size_px).into_drawing_area();
        root.fill(&WHITE).map_err(|e| plot_error(chart, &e))?;
        draw_chart(&root, chart)?;
        root.present().map_err(|e| plot_error(chart, &e))?;
    }
    Ok(svg)
}

/// Renders several charts stacked vertically in one SVG (e.g. Bode magnitude over phase).
pub fn render_stacked_svg(charts: &[LineChart], size_px: (u32, u32)) -> Result<String> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size_px).into_drawing_area();
        let first = charts.first().ok_or_else(|| Error::Plot {
            name: "stacked".into(),
            message: "no charts".into(),
        })?;
        root.fill(&WHITE).map_err(|e| plot_error(first, &e))?;
        for (area, chart) in root.split_evenly((charts.len(), 1)).iter().zip(charts) {
            draw_chart(area, chart)?;
        }
        root.present().map_err(|e| plot_error(first, &e))?;
    }
    Ok(svg)
}

fn plot_error(chart: &LineChart, e: &dyn std::fmt::Display) -> Error {
    Error::Plot {
        name: chart.title.clone(),
        message: e.to_string(),
    }
}

/// Draws one chart into a drawing area. Series alternate solid, dashed and thin so that curves
/// lying on top of each other stay distinguishable.
pub fn draw_chart<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    chart: &LineChart,
) -> Result<()> {
    let fail = |e: &dyn std::fmt::Display| plot_error(chart, e);
    let all: Vec<(f64, f64)> = chart
        .series
        .iter()
        .flat_map(|s| s.points.iter().copied())
        .collect();
    if all.is_empty() {
        return Err(fail(&"no points to draw"));
    }
    if let Some((x, y)) = all.iter().find(|(x, y)| !x.is_finite() || !y.is_finite()) {
        return Err(fail(&format!("non-finite point ({x}, {y})")));
    }
    let (x0, x1) = bounds(all.iter().map(|p| p.0));
    let (ymin, ymax) = bounds(all.iter().map(|p| p.1));
    let (y0, y1) = if chart.y_from_zero {
        padded(ymin, ymax)
    } else {
        padded_free(ymin, ymax)
    };
    if chart.x_log && x0 <= 0.0 {
        return Err(fail(&"a logarithmic axis needs x > 0"));
    }
    let (title_area, plot_area) = area.split_vertically(if chart.note.is_some() { 56 } else { 36 });
    title_area
        .draw(&Text::new(
            chart.title.as_str(),
            (12, 8),
            ("sans-serif", 18).into_font(),
        ))
        .map_err(|e| fail(&e))?;
    if let Some(note) = &chart.note {
        title_area
            .draw(&Text::new(
                note.as_str(),
                (12, 32),
                ("sans-serif", 13).into_font().color(&RGBColor(90, 90, 90)),
            ))
            .map_err(|e| fail(&e))?;
    }
    let mut builder = ChartBuilder::on(&plot_area);
    builder
        .margin(12)
        .margin_right(24)
        .x_label_area_size(42)
        .y_label_area_size(64);
    macro_rules! draw {
        ($ctx:expr) => {{
            let mut ctx = $ctx;
            ctx.configure_mesh()
                .x_desc(chart.x_label.as_str())
                .y_desc(chart.y_label.as_str())
                .x_label_formatter(&|v| format_tick(*v))
                .y_label_formatter(&|v| format_tick(*v))
                .light_line_style(RGBColor(235, 235, 235))
                .draw()
                .map_err(|e| fail(&e))?;
            for (i, s) in chart.series.iter().enumerate() {
                let color = PALETTE[i % PALETTE.len()];
                let style = ShapeStyle::from(&color).stroke_width(if i % 3 == 2 { 1 } else { 2 });
                let pts = s.points.clone();
                let anno = if i % 3 == 1 {
                    ctx.draw_series(DashedLineSeries::new(pts, 8, 5, style))
                } else {
                    ctx.draw_series(LineSeries::new(pts, style))
                }
                .map_err(|e| fail(&e))?;
                anno.label(s.label.as_str())
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 22, y)], style));
            }
            if chart.series.len() > 1 || !chart.series[0].label.is_empty() {
                ctx.configure_series_labels()
                    .background_style(WHITE.mix(0.85))
                    .border_style(RGBColor(160, 160, 160))
                    .label_font(("sans-serif", 13))
                    .position(SeriesLabelPosition::UpperRight)
                    .draw()
                    .map_err(|e| fail(&e))?;
            }
        }};
    }
    if chart.x_log {
        draw!(builder
            .build_cartesian_2d((x0..x1).log_scale(), y0..y1)
            .map_err(|e| fail(&e))?);
    } else {
        draw!(builder
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(|e| fail(&e))?);
    }
    Ok(())
}

fn bounds(values: impl Iterator<Item = f64>) -> (f64, f64) {
    values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
        (lo.min(v), hi.max(v))
    })
}

/// The y range: from 0 for non-negative data (transmissibility), 8 % headroom, never empty.
fn padded(lo: f64, hi: f64) -> (f64, f64) {
    let lo = if lo >= 0.0 { 0.0 } else { lo };
    let span = hi - lo;
    if span <= 0.0 || !span.is_finite() {
        return (lo - 1.0, lo + 1.0);
    }
    (
        if lo < 0.0 { lo - 0.08 * span } else { lo },
        hi + 0.08 * span,
    )
}

/// The y range for data of any sign: 6 % headroom both ways.
fn padded_free(lo: f64, hi: f64) -> (f64, f64) {
    let span = hi - lo;
    if span <= 0.0 || !span.is_finite() {
        return (lo - 1.0, hi + 1.0);
    }
    (lo - 0.06 * span, hi + 0.06 * span)
}

pub(crate) fn format_tick(v: f64) -> String {
    let a = v.abs();
    // Tick positions computed as 0 come out as ±1e-16-ish residues; print them as the 0 they are.
    if v.abs() < 1e-15 {
        "0".to_string()
    } else if !(1e-3..1e5).contains(&a) {
        format!("{v:.1e}")
    } else {
        let s = format!("{v:.4}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        s.to_string()
    }
}
