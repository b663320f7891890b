//! Trade-off scatter plots as SVG: one point per design, a highlighted subset (e.g. a Pareto
//! front) drawn larger, labelled and joined in x order. Line charts live in `plot::line_chart`.

use plotters::prelude::*;

use crate::error::{Error, Result};
use crate::plot::line_chart::format_tick;

/// What to draw; [`render_scatter_svg`] turns it into SVG text.
#[derive(Debug, Clone)]
pub struct Scatter {
    /// The title.
    pub title: String,
    /// A line of small text under the title.
    pub note: Option<String>,
    /// The x axis label, with its unit.
    pub x_label: String,
    /// The y axis label, with its unit.
    pub y_label: String,
    /// (x, y, label) per point.
    pub points: Vec<(f64, f64, String)>,
    /// Indices into `points` to highlight.
    pub highlighted: Vec<usize>,
    /// The legend's text for the highlighted points.
    pub highlighted_label: String,
    /// Width and height, px.
    pub size_px: (u32, u32),
}

/// The scatter plot as SVG text.
pub fn render_scatter_svg(s: &Scatter) -> Result<String> {
    let fail = |e: &dyn std::fmt::Display| Error::Plot {
        name: s.title.clone(),
        message: e.to_string(),
    };
    if s.points.is_empty() {
        return Err(fail(&"no points to draw"));
    }
    if let Some(p) = s
        .points
        .iter()
        .find(|p| !p.0.is_finite() || !p.1.is_finite())
    {
        return Err(fail(&format!("non-finite point ({}, {})", p.0, p.1)));
    }
    let range = |v: Vec<f64>| {
        let (lo, hi) = v.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |a, &x| {
            (a.0.min(x), a.1.max(x))
        });
        let pad = if hi > lo {
            0.08 * (hi - lo)
        } else {
            0.5 * lo.abs().max(1e-12)
        };
        (lo - pad)..(hi + pad)
    };
    let xr = range(s.points.iter().map(|p| p.0).collect());
    let yr = range(s.points.iter().map(|p| p.1).collect());
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, s.size_px).into_drawing_area();
        root.fill(&WHITE).map_err(|e| fail(&e))?;
        let (title_area, plot_area) = root.split_vertically(if s.note.is_some() { 56 } else { 36 });
        title_area
            .draw(&Text::new(
                s.title.as_str(),
                (12, 8),
                ("sans-serif", 18).into_font(),
            ))
            .map_err(|e| fail(&e))?;
        if let Some(note) = &s.note {
            title_area
                .draw(&Text::new(
                    note.as_str(),
                    (12, 32),
                    ("sans-serif", 13).into_font().color(&RGBColor(90, 90, 90)),
                ))
                .map_err(|e| fail(&e))?;
        }
        let mut ctx = ChartBuilder::on(&plot_area)
            .margin(12)
            .margin_right(24)
            .x_label_area_size(42)
            .y_label_area_size(72)
            .build_cartesian_2d(xr, yr)
            .map_err(|e| fail(&e))?;
        ctx.configure_mesh()
            .x_desc(s.x_label.as_str())
            .y_desc(s.y_label.as_str())
            .x_label_formatter(&|v| format_tick(*v))
            .y_label_formatter(&|v| format_tick(*v))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(|e| fail(&e))?;
        let grey = RGBColor(150, 150, 150);
        let red = RGBColor(214, 39, 40);
        ctx.draw_series(
            s.points
                .iter()
                .enumerate()
                .filter(|(i, _)| !s.highlighted.contains(i))
                .map(|(_, p)| Circle::new((p.0, p.1), 4, grey.filled())),
        )
        .map_err(|e| fail(&e))?
        .label("other designs")
        .legend(move |(x, y)| Circle::new((x + 10, y), 4, grey.filled()));
        let mut front: Vec<&(f64, f64, String)> =
            s.highlighted.iter().map(|&i| &s.points[i]).collect();
        front.sort_by(|a, b| a.0.total_cmp(&b.0));
        ctx.draw_series(LineSeries::new(
            front.iter().map(|p| (p.0, p.1)),
            ShapeStyle::from(&red.mix(0.5)).stroke_width(1),
        ))
        .map_err(|e| fail(&e))?;
        ctx.draw_series(
            front
                .iter()
                .map(|p| Circle::new((p.0, p.1), 6, red.filled())),
        )
        .map_err(|e| fail(&e))?
        .label(s.highlighted_label.as_str())
        .legend(move |(x, y)| Circle::new((x + 10, y), 6, red.filled()));
        ctx.draw_series(front.iter().map(|p| {
            Text::new(
                p.2.clone(),
                (p.0, p.1),
                ("sans-serif", 11).into_font().color(&RGBColor(60, 60, 60)),
            )
        }))
        .map_err(|e| fail(&e))?;
        ctx.configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(160, 160, 160))
            .label_font(("sans-serif", 13))
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .map_err(|e| fail(&e))?;
        root.present().map_err(|e| fail(&e))?;
    }
    Ok(svg)
}
