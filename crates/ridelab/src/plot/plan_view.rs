//! Plan-view mode diagrams for four-wheel vehicles: the body seen from above (front up, left on
//! the left), a disc at each corner's body point and a square at each wheel, sized by the mode's
//! displacement there and coloured by its sign (red up, blue down). Which corners move, and in
//! phase or not, reads at a glance. Side-view diagrams of half cars are in `plot::mode_shape`.

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::analysis::modes::Mode;
use crate::error::{Error, Result};
use crate::plot::line_chart::{display_size, font, s, SCALE};

/// A corner: its name prefix (`front_left`) and body-point position (x forward, y left), m.
#[derive(Debug, Clone, Copy)]
pub struct PlanCorner {
    /// `front_left` etc.; the wheel coordinate is `<name>_wheel_disp`.
    pub name: &'static str,
    /// m forward of the cg.
    pub x_m: f64,
    /// m left of the cg.
    pub y_m: f64,
}

const UP: RGBColor = RGBColor(214, 39, 40);
const DOWN: RGBColor = RGBColor(31, 119, 180);
const PANEL_W: u32 = 210;
const PANEL_H: u32 = 250;
const PER_ROW: usize = 4;

fn component(m: &Mode, name: &str) -> f64 {
    m.shape
        .iter()
        .find(|c| c.coordinate == name)
        .map_or(0.0, |c| c.re)
}

/// One panel per mode, four to a row. `seat` = (x, y) of the seat, drawn when given.
pub fn plan_view_svg(
    title: &str,
    modes: &[Mode],
    corners: &[PlanCorner; 4],
    seat: Option<(f64, f64)>,
) -> Result<String> {
    let fail = |e: &dyn std::fmt::Display| Error::Plot {
        name: title.to_string(),
        message: e.to_string(),
    };
    if modes.is_empty() {
        return Err(fail(&"no modes to draw"));
    }
    let rows = modes.len().div_ceil(PER_ROW);
    let (w, h) = (PANEL_W * PER_ROW as u32, 40 + PANEL_H * rows as u32 + 24);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (w * SCALE as u32, h * SCALE as u32))
            .into_drawing_area();
        root.fill(&WHITE).map_err(|e| fail(&e))?;
        root.draw(&Text::new(
            title,
            (s(12.0), s(10.0)),
            ("sans-serif", font(15.0)).into_font(),
        ))
        .map_err(|e| fail(&e))?;
        let legend = "disc: body above the wheel, square: wheel; red = up, blue = down, area ∝ |motion|; front at the top, left on the left";
        root.draw(&Text::new(
            legend,
            (s(12.0), s(f64::from(h) - 18.0)),
            ("sans-serif", font(11.0))
                .into_font()
                .color(&RGBColor(80, 80, 80)),
        ))
        .map_err(|e| fail(&e))?;
        let xs: Vec<f64> = corners.iter().map(|c| c.x_m).collect();
        let ys: Vec<f64> = corners.iter().map(|c| c.y_m).collect();
        let (x_max, x_min) = (
            xs.iter().copied().fold(f64::MIN, f64::max),
            xs.iter().copied().fold(f64::MAX, f64::min),
        );
        let y_half = ys.iter().fold(0.0f64, |m, y| m.max(y.abs()));
        // metres to panel px: the longer of length and width fills 150 px
        let scale = 150.0 / (x_max - x_min).max(2.0 * y_half).max(1e-9);
        for (k, m) in modes.iter().enumerate() {
            let (col, row) = ((k % PER_ROW) as f64, (k / PER_ROW) as f64);
            let ox = col * f64::from(PANEL_W) + f64::from(PANEL_W) / 2.0;
            let oy = 40.0 + row * f64::from(PANEL_H) + 40.0 + (x_max * scale);
            // page coordinates: x forward = up, y left = left
            let page = |x: f64, y: f64| (ox - y * scale, oy - x * scale);
            let label = format!("{} · {:.3} Hz", m.kind, m.natural_freq_hz);
            root.draw(&Text::new(
                label,
                (s(ox), s(40.0 + row * f64::from(PANEL_H) + 8.0)),
                ("sans-serif", font(12.0))
                    .into_font()
                    .color(&BLACK)
                    .pos(Pos::new(HPos::Center, VPos::Top)),
            ))
            .map_err(|e| fail(&e))?;
            let outline: Vec<(i32, i32)> = [
                (x_max, y_half),
                (x_max, -y_half),
                (x_min, -y_half),
                (x_min, y_half),
                (x_max, y_half),
            ]
            .iter()
            .map(|&(x, y)| {
                let (px, py) = page(x, y);
                (s(px), s(py))
            })
            .collect();
            root.draw(&PathElement::new(
                outline,
                RGBColor(150, 150, 150).stroke_width(SCALE as u32),
            ))
            .map_err(|e| fail(&e))?;
            let (z, roll, pitch) = (
                component(m, "body_disp"),
                component(m, "roll"),
                component(m, "pitch"),
            );
            let body_at = |x: f64, y: f64| z + y * roll - x * pitch;
            let mut marks: Vec<(f64, f64, f64, bool)> = Vec::new(); // (px, py, motion, is_wheel)
            for c in corners {
                let (px, py) = page(c.x_m, c.y_m);
                marks.push((px, py, body_at(c.x_m, c.y_m), false));
                let side = if c.y_m >= 0.0 { -1.0 } else { 1.0 };
                marks.push((
                    px + side * 26.0,
                    py,
                    component(m, &format!("{}_wheel_disp", c.name)),
                    true,
                ));
            }
            if let Some((x, y)) = seat {
                let (px, py) = page(x, y);
                marks.push((px, py, component(m, "seat_disp"), false));
            }
            let biggest = marks.iter().fold(0.0f64, |a, mk| a.max(mk.2.abs()));
            for (i, &(px, py, v, wheel)) in marks.iter().enumerate() {
                let r = if biggest > 0.0 {
                    14.0 * (v.abs() / biggest).sqrt()
                } else {
                    0.0
                };
                let colour = if v >= 0.0 { UP } else { DOWN };
                let is_seat = seat.is_some() && i == marks.len() - 1;
                if r >= 0.5 {
                    if wheel {
                        root.draw(&Rectangle::new(
                            [(s(px - r), s(py - r)), (s(px + r), s(py + r))],
                            colour.mix(0.8).filled(),
                        ))
                        .map_err(|e| fail(&e))?;
                    } else {
                        root.draw(&Circle::new(
                            (s(px), s(py)),
                            s(r) as u32,
                            colour.mix(if is_seat { 0.45 } else { 0.8 }).filled(),
                        ))
                        .map_err(|e| fail(&e))?;
                    }
                }
                if is_seat {
                    root.draw(&Text::new(
                        "seat",
                        (s(px + 16.0), s(py)),
                        ("sans-serif", font(10.0))
                            .into_font()
                            .color(&BLACK)
                            .pos(Pos::new(HPos::Left, VPos::Center)),
                    ))
                    .map_err(|e| fail(&e))?;
                }
            }
        }
        root.present().map_err(|e| fail(&e))?;
    }
    Ok(display_size(svg, (w, h)))
}
