//! Trade-off scatter plots as SVG: one point per design, a highlighted subset (e.g. a Pareto
//! front) drawn larger, labelled and joined in x order. Line charts live in `plot::line_chart`.

use crate::error::{Error, Result};
use crate::plot::line_chart::{render_svg, Annotation, LineChart, Mark, Series};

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
    let (x, y): (Vec<f64>, Vec<f64>) = s
        .points
        .iter()
        .enumerate()
        .filter(|(i, _)| !s.highlighted.contains(i))
        .map(|(_, p)| (p.0, p.1))
        .unzip();
    let mut front: Vec<&(f64, f64, String)> = s.highlighted.iter().map(|&i| &s.points[i]).collect();
    front.sort_by(|a, b| a.0.total_cmp(&b.0));
    let (fx, fy): (Vec<f64>, Vec<f64>) = front.iter().map(|p| (p.0, p.1)).unzip();
    let grey = Some((150, 150, 150));
    let red = Some((214, 39, 40));
    let mut series = vec![Series {
        color: grey,
        ..Series::marked("other designs", &x, &y, Mark::Dots)
    }];
    if !front.is_empty() {
        series.push(Series {
            color: Some((235, 156, 156)),
            dash: Some(0),
            ..Series::xy("", &fx, &fy)
        });
        series.push(Series {
            color: red,
            ..Series::marked(s.highlighted_label.as_str(), &fx, &fy, Mark::Dots)
        });
    }
    let chart = LineChart {
        title: s.title.clone(),
        note: s.note.clone(),
        x_label: s.x_label.clone(),
        y_label: s.y_label.clone(),
        series,
        size_px: s.size_px,
        annotations: front
            .iter()
            .map(|p| Annotation {
                at: (p.0, p.1),
                text: format!("  {}", p.2),
            })
            .collect(),
        ..LineChart::default()
    };
    if s.points.is_empty() {
        return Err(Error::Plot {
            name: s.title.clone(),
            message: "no points to draw".into(),
        });
    }
    render_svg(&chart)
}
