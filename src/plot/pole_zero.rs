//! Pole-zero maps: poles as crosses, zeros as circles, in the complex s-plane (rad/s).

use plotters::prelude::*;

use crate::error::{Error, Result};
use crate::lti::ComplexValue;

/// One labelled set of poles and zeros (a design or a channel).
#[derive(Debug, Clone)]
pub struct PoleZeroSet {
    /// The legend's text.
    pub label: String,
    /// Poles, rad/s (drawn as crosses).
    pub poles: Vec<ComplexValue>,
    /// Zeros, rad/s (drawn as circles).
    pub zeros: Vec<ComplexValue>,
}

const COLORS: [RGBColor; 4] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
];

/// The s-plane map of every set as SVG text.
pub fn pole_zero_svg(title: &str, sets: &[PoleZeroSet]) -> Result<String> {
    let fail = |e: &dyn std::fmt::Display| Error::Plot {
        name: title.to_string(),
        message: e.to_string(),
    };
    let pts: Vec<&ComplexValue> = sets
        .iter()
        .flat_map(|s| s.poles.iter().chain(&s.zeros))
        .collect();
    if pts.is_empty() {
        return Err(fail(&"no poles or zeros to draw"));
    }
    if pts.iter().any(|p| !p.re.is_finite() || !p.im.is_finite()) {
        return Err(fail(&"non-finite pole or zero"));
    }
    let re_min = pts.iter().map(|p| p.re).fold(0.0, f64::min);
    let re_max = pts.iter().map(|p| p.re).fold(0.0, f64::max);
    let im_max = pts.iter().map(|p| p.im.abs()).fold(1.0, f64::max);
    let re_span = (re_max - re_min).max(1.0);
    let (x0, x1) = (
        re_min - 0.08 * re_span,
        re_max + 0.08 * re_span + 0.02 * im_max,
    );
    let (y0, y1) = (-1.1 * im_max, 1.1 * im_max);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (760, 560)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| fail(&e))?;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 18))
            .margin(12)
            .margin_right(24)
            .x_label_area_size(42)
            .y_label_area_size(64)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(|e| fail(&e))?;
        chart
            .configure_mesh()
            .x_desc("Re s [rad/s]")
            .y_desc("Im s [rad/s]  (f = Im/2π Hz)")
            .x_label_formatter(&|v| super::line_chart::format_tick(*v))
            .y_label_formatter(&|v| super::line_chart::format_tick(*v))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(|e| fail(&e))?;
        chart
            .draw_series(std::iter::once(PathElement::new(
                vec![(0.0, y0), (0.0, y1)],
                BLACK.mix(0.5),
            )))
            .map_err(|e| fail(&e))?;
        for (i, set) in sets.iter().enumerate() {
            let color = COLORS[i % COLORS.len()];
            let style = ShapeStyle::from(&color).stroke_width(2);
            chart
                .draw_series(set.poles.iter().map(|p| Cross::new((p.re, p.im), 6, style)))
                .map_err(|e| fail(&e))?
                .label(format!("{} poles (x)", set.label))
                .legend(move |(x, y)| Cross::new((x + 8, y), 5, style));
            if !set.zeros.is_empty() {
                chart
                    .draw_series(
                        set.zeros
                            .iter()
                            .map(|z| Circle::new((z.re, z.im), 5, style)),
                    )
                    .map_err(|e| fail(&e))?
                    .label(format!("{} zeros (o)", set.label))
                    .legend(move |(x, y)| Circle::new((x + 8, y), 4, style));
            }
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(160, 160, 160))
            .label_font(("sans-serif", 13))
            .position(SeriesLabelPosition::MiddleRight)
            .draw()
            .map_err(|e| fail(&e))?;
        root.present().map_err(|e| fail(&e))?;
    }
    Ok(svg)
}
