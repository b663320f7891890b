//! Pole-zero maps: poles as crosses, zeros as circles, in the complex s-plane (rad/s).

use crate::error::{Error, Result};
use crate::lti::ComplexValue;
use crate::plot::line_chart::{render_svg, LineChart, Mark, Series};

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

/// The s-plane map of every set as SVG text.
pub fn pole_zero_svg(title: &str, sets: &[PoleZeroSet]) -> Result<String> {
    let pts: Vec<&ComplexValue> = sets
        .iter()
        .flat_map(|s| s.poles.iter().chain(&s.zeros))
        .collect();
    if pts.is_empty() {
        return Err(Error::Plot {
            name: title.to_string(),
            message: "no poles or zeros to draw".into(),
        });
    }
    let im_max = pts.iter().map(|p| p.im.abs()).fold(1.0, f64::max);
    // The imaginary axis stays inside the frame, with room right of it for poles near it.
    let re_min = pts.iter().map(|p| p.re).fold(0.0, f64::min);
    let re_max = pts.iter().map(|p| p.re).fold(0.0, f64::max);
    let pad = 0.06 * (re_max - re_min).max(1.0);
    let xy =
        |v: &[ComplexValue]| -> (Vec<f64>, Vec<f64>) { v.iter().map(|p| (p.re, p.im)).unzip() };
    // The imaginary axis, unlabelled: the stability boundary every pole sits left of.
    let mut series = vec![Series {
        color: Some((120, 120, 120)),
        dash: Some(0),
        ..Series::xy("", &[0.0, 0.0], &[-1.05 * im_max, 1.05 * im_max])
    }];
    for (i, set) in sets.iter().enumerate() {
        let color = PALETTE[i % PALETTE.len()];
        let (x, y) = xy(&set.poles);
        series.push(Series {
            color: Some(color),
            ..Series::marked(format!("{} poles (×)", set.label), &x, &y, Mark::Crosses)
        });
        if !set.zeros.is_empty() {
            let (x, y) = xy(&set.zeros);
            series.push(Series {
                color: Some(color),
                ..Series::marked(format!("{} zeros (○)", set.label), &x, &y, Mark::Circles)
            });
        }
    }
    render_svg(&LineChart {
        title: title.to_string(),
        x_label: "Re s [rad/s]".into(),
        y_label: "Im s [rad/s]  (f = Im/2π Hz)".into(),
        series,
        size_px: (760, 560),
        x_range: Some((re_min - pad, re_max + pad)),
        ..LineChart::default()
    })
}

const PALETTE: [(u8, u8, u8); 4] = [
    (31, 119, 180),
    (214, 39, 40),
    (44, 160, 44),
    (148, 103, 189),
];
