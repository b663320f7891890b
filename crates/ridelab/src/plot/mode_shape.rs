//! Mode-shape diagrams. Half car: the body as a bar over the two axles and the wheels below it,
//! each drawn at rest (grey) and displaced by the mode's shape (colour), with the pitch centre
//! marked. Quarter car: body and wheel blocks. Shapes use the real part of the normalised
//! shape, scaled so the largest displacement is a fixed drawing height.

use plotters::prelude::*;

use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::analysis::modes::Mode;
use crate::error::{Error, Result};
use crate::plot::line_chart::{display_size, font, s, SCALE};

const BODY_Y: f64 = 1.0;
const WHEEL_Y: f64 = 0.35;
const SWING: f64 = 0.22;
/// Where the axle names hang from: under the ground line (0.05), which the lowest wheel
/// (WHEEL_Y − SWING, less its radius) stays above.
const LABEL_Y: f64 = 0.02;

/// One panel per mode, side by side. `axles` = (a, b) for a half car, `None` for a quarter car.
pub fn mode_shapes_svg(title: &str, modes: &[Mode], axles: Option<(f64, f64)>) -> Result<String> {
    let fail = |e: &dyn std::fmt::Display| Error::Plot {
        name: title.to_string(),
        message: e.to_string(),
    };
    if modes.is_empty() {
        return Err(fail(&"no modes to draw"));
    }
    let width = 250 * modes.len() as u32;
    let mut svg = String::new();
    {
        let size = (width.max(500) * SCALE as u32, 330 * SCALE as u32);
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        root.fill(&WHITE).map_err(|e| fail(&e))?;
        let (head, body) = root.split_vertically(s(34.0));
        head.draw(&Text::new(
            title,
            (s(12.0), s(8.0)),
            ("sans-serif", font(15.0)).into_font(),
        ))
        .map_err(|e| fail(&e))?;
        for (area, m) in body.split_evenly((1, modes.len())).iter().zip(modes) {
            draw_mode(area, m, axles).map_err(|e| fail(&e))?;
        }
        root.present().map_err(|e| fail(&e))?;
    }
    Ok(display_size(svg, (width.max(500), 330)))
}

fn component(m: &Mode, name: &str) -> f64 {
    m.shape
        .iter()
        .find(|s| s.coordinate == name)
        .map_or(0.0, |s| s.re)
}

fn draw_mode<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    m: &Mode,
    axles: Option<(f64, f64)>,
) -> std::result::Result<(), String> {
    let e = |x: DrawingAreaErrorKind<DB::ErrorType>| x.to_string();
    let caption = format!(
        "{} {:.3} Hz, ζ = {:.3}",
        m.kind.replace('_', " "),
        m.natural_freq_hz,
        m.damping_ratio
    );
    let grey = RGBColor(170, 170, 170);
    let body_style = ShapeStyle::from(&RGBColor(31, 119, 180)).stroke_width(s(4.0) as u32);
    let wheel_style = ShapeStyle::from(&RGBColor(214, 39, 40)).stroke_width(s(3.0) as u32);
    match axles {
        Some((a, b)) => {
            let l = a + b;
            let mut chart = ChartBuilder::on(area)
                .caption(caption, ("sans-serif", font(12.0)))
                .margin(s(10.0))
                // below 0: the axle names, under the ground line, where no wheel reaches
                .build_cartesian_2d(-0.15 * l..1.15 * l, LABEL_Y - 0.1..1.45)
                .map_err(e)?;
            // x along the car from the front axle (left) to the rear axle (right)
            let (xg, phi) = (component(m, "body_disp"), component(m, "pitch"));
            let (uf, ur) = (
                component(m, "front_wheel_disp"),
                component(m, "rear_wheel_disp"),
            );
            let body_at = |x: f64| xg + (x - a) * phi; // s = x − a from the CG, rearward
            let peak = [body_at(0.0), body_at(l), uf, ur]
                .iter()
                .fold(0.0f64, |acc, v| acc.max(v.abs()))
                .max(1e-300);
            let k = SWING / peak;
            chart
                .draw_series(std::iter::once(PathElement::new(
                    vec![(-0.1 * l, 0.05), (1.1 * l, 0.05)],
                    grey.stroke_width(s(1.0) as u32),
                )))
                .map_err(e)?;
            chart
                .draw_series(std::iter::once(PathElement::new(
                    vec![(0.0, BODY_Y), (l, BODY_Y)],
                    grey.stroke_width(s(4.0) as u32),
                )))
                .map_err(e)?;
            chart
                .draw_series(std::iter::once(PathElement::new(
                    vec![
                        (0.0, BODY_Y + k * body_at(0.0)),
                        (l, BODY_Y + k * body_at(l)),
                    ],
                    body_style,
                )))
                .map_err(e)?;
            for (x, u) in [(0.0, uf), (l, ur)] {
                chart
                    .draw_series(std::iter::once(Circle::new(
                        (x, WHEEL_Y),
                        s(9.0),
                        grey.stroke_width(s(2.0) as u32),
                    )))
                    .map_err(e)?;
                chart
                    .draw_series(std::iter::once(Circle::new(
                        (x, WHEEL_Y + k * u),
                        s(9.0),
                        wheel_style,
                    )))
                    .map_err(e)?;
                chart
                    .draw_series(std::iter::once(PathElement::new(
                        vec![(x, WHEEL_Y + k * u), (x, BODY_Y + k * body_at(x))],
                        ShapeStyle::from(&BLACK.mix(0.4)).stroke_width(s(1.0) as u32),
                    )))
                    .map_err(e)?;
            }
            // The CG's mark above the body, its label beside (not on) the mark.
            chart
                .draw_series(std::iter::once(Cross::new(
                    (a, BODY_Y + 0.3),
                    s(4.0),
                    ShapeStyle::from(&BLACK.mix(0.6)).stroke_width(s(1.0) as u32),
                )))
                .map_err(e)?;
            let beside = ("sans-serif", font(11.0))
                .into_font()
                .color(&RGBColor(60, 60, 60))
                .pos(Pos::new(HPos::Left, VPos::Center));
            chart
                .draw_series(std::iter::once(Text::new(
                    "CG",
                    (a + 0.04 * l, BODY_Y + 0.3),
                    beside.clone(),
                )))
                .map_err(e)?;
            // Which end is which: the front axle is drawn on the left.
            let under = ("sans-serif", font(11.0))
                .into_font()
                .color(&RGBColor(60, 60, 60))
                .pos(Pos::new(HPos::Center, VPos::Top));
            for (x, end) in [(0.0, "front"), (l, "rear")] {
                chart
                    .draw_series(std::iter::once(Text::new(end, (x, LABEL_Y), under.clone())))
                    .map_err(e)?;
            }
            if let Some(pc) = &m.pitch_centre {
                let x = pc.from_front_axle_m.clamp(-0.12 * l, 1.12 * l);
                let label = if (-0.12 * l..=1.12 * l).contains(&pc.from_front_axle_m) {
                    format!("node {:.2} m", pc.from_front_axle_m)
                } else {
                    format!("node {:.1} m (off-axis)", pc.from_front_axle_m)
                };
                chart
                    .draw_series(std::iter::once(TriangleMarker::new(
                        (x, BODY_Y - 0.06),
                        s(6.0),
                        ShapeStyle::from(&BLACK).filled(),
                    )))
                    .map_err(e)?;
                chart
                    .draw_series(std::iter::once(Text::new(
                        label,
                        (x.clamp(-0.1 * l, 0.6 * l), BODY_Y - 0.2),
                        ("sans-serif", font(11.0)),
                    )))
                    .map_err(e)?;
            }
        }
        None => {
            let mut chart = ChartBuilder::on(area)
                .caption(caption, ("sans-serif", font(12.0)))
                .margin(s(10.0))
                .build_cartesian_2d(0.0..1.0, 0.0..1.45)
                .map_err(e)?;
            let (xs, xu) = (component(m, "body_disp"), component(m, "wheel_disp"));
            let k = SWING / xs.abs().max(xu.abs()).max(1e-300);
            chart
                .draw_series(std::iter::once(PathElement::new(
                    vec![(0.1, 0.05), (0.9, 0.05)],
                    grey.stroke_width(s(1.0) as u32),
                )))
                .map_err(e)?;
            for (y0, v, style, w) in [
                (BODY_Y, xs, body_style, 0.25),
                (WHEEL_Y, xu, wheel_style, 0.15),
            ] {
                chart
                    .draw_series(std::iter::once(Rectangle::new(
                        [(0.5 - w, y0 - 0.06), (0.5 + w, y0 + 0.06)],
                        grey.stroke_width(s(2.0) as u32),
                    )))
                    .map_err(e)?;
                chart
                    .draw_series(std::iter::once(Rectangle::new(
                        [(0.5 - w, y0 - 0.06 + k * v), (0.5 + w, y0 + 0.06 + k * v)],
                        style,
                    )))
                    .map_err(e)?;
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::mode_shapes_svg;
    use crate::Model;

    /// The axle names sit under every wheel, however far a mode moves it down.
    #[test]
    fn no_wheel_is_drawn_over_its_axle_name() {
        let model = Model::zhang2016();
        let sys = model.state_space(None).unwrap();
        let modes = crate::analysis::modes::modes(
            &sys,
            &model.modal_coordinates(),
            model.axle_distances_m(),
        )
        .unwrap();
        let svg = mode_shapes_svg("t", &modes, model.axle_distances_m()).unwrap();
        let num = |el: &str, k: &str| -> f64 {
            let at = el.find(&format!(" {k}=\"")).unwrap() + k.len() + 3;
            el[at..].split('"').next().unwrap().parse().unwrap()
        };
        let lowest_wheel = svg
            .split("<circle")
            .skip(1)
            .map(|c| num(c, "cy") + num(c, "r"))
            .fold(f64::NEG_INFINITY, f64::max);
        let labels: Vec<f64> = svg
            .split("<text")
            .skip(1)
            .filter(|t| {
                t.contains(">\nrear\n<")
                    || t.contains(">\nfront\n<")
                    || t.contains(">rear<")
                    || t.contains(">front<")
            })
            .map(|t| num(t, "y"))
            .collect();
        assert!(!labels.is_empty(), "the axle names are drawn");
        for y in labels {
            assert!(
                y > lowest_wheel,
                "an axle name at y = {y} is above a wheel reaching {lowest_wheel}"
            );
        }
    }
}
