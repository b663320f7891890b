//! Charts as SVG strings: labelled series (curves or markers) over linear or logarithmic axes,
//! 1-2-5 ticks with one label format per axis, the legend where it covers no data, drawn in
//! sub-pixel coordinates. Every chart of ridelab (line, scatter, pole-zero) renders here.
//!
//! plotters draws in whole backend pixels; we draw at [`SCALE`]× and declare the SVG's size at
//! 1×, so coordinates resolve to 1/[`SCALE`] px and a zoomed curve shows no steps.

use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint};
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::error::{Error, Result};
use crate::plot::axis::{linear_ticks, log_ticks, TickFormat, Ticks};
use crate::plot::figure_data::{figure_data, SeriesStyle};
use crate::plot::legend::{place_inside, Drawn, Rect};
use crate::plot::units::typeset;

/// Backend pixels per displayed pixel.
pub const SCALE: i32 = 10;

/// The colour of every legend frame (tests find legends in an SVG by it).
pub const LEGEND_EDGE: RGBColor = RGBColor(153, 153, 153);

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Mark {
    /// A line through the points (solid, dashed, dotted or long-dashed by position).
    #[default]
    Line,
    /// A filled circle per point.
    Dots,
    /// An open circle per point.
    Circles,
    /// A cross per point.
    Crosses,
}

/// One labelled series. An empty label keeps it out of the legend.
#[derive(Debug, Clone, Default)]
pub struct Series {
    /// The legend's text.
    pub label: String,
    /// (x, y) in data units.
    pub points: Vec<(f64, f64)>,
    /// Line or markers.
    pub mark: Mark,
    /// The colour (r, g, b); by position in the palette when `None`.
    pub color: Option<(u8, u8, u8)>,
    /// The dash pattern's index (0 solid, 1 dashed, 2 dotted, 3 long dash); by position when `None`.
    pub dash: Option<usize>,
}

impl Series {
    /// A curve through (x_k, y_k).
    pub fn xy(label: impl Into<String>, x: &[f64], y: &[f64]) -> Series {
        Series {
            label: label.into(),
            points: x.iter().zip(y).map(|(a, b)| (*a, *b)).collect(),
            ..Series::default()
        }
    }

    /// Markers at (x_k, y_k).
    pub fn marked(label: impl Into<String>, x: &[f64], y: &[f64], mark: Mark) -> Series {
        Series {
            mark,
            ..Series::xy(label, x, y)
        }
    }
}

/// A short text at a data point (e.g. a design's name beside its marker).
#[derive(Debug, Clone)]
pub struct Annotation {
    /// Where, in data units.
    pub at: (f64, f64),
    /// What.
    pub text: String,
}

/// What to draw; [`render_svg`] turns it into SVG text.
#[derive(Debug, Clone, Default)]
pub struct LineChart {
    /// The title.
    pub title: String,
    /// The x axis label, with its unit.
    pub x_label: String,
    /// The y axis label, with its unit.
    pub y_label: String,
    /// The series.
    pub series: Vec<Series>,
    /// A logarithmic x axis.
    pub x_log: bool,
    /// A logarithmic y axis (points with y ≤ 0 are not drawn, as in matplotlib).
    pub y_log: bool,
    /// A line of small text under the title (e.g. the excitation amplitude).
    pub note: Option<String>,
    /// Width and height, px.
    pub size_px: (u32, u32),
    /// Start the y axis at (just below) 0 for non-negative data (transmissibility).
    pub y_from_zero: bool,
    /// The x range shown; the data's when `None`.
    pub x_range: Option<(f64, f64)>,
    /// Texts at data points.
    pub annotations: Vec<Annotation>,
}

/// Where things went on one panel, in displayed px (y down): for tests and for callers that
/// place more on the figure.
#[derive(Debug, Clone)]
pub struct PanelLayout {
    /// The plot area.
    pub plot: Rect,
    /// The legend's frame, if the panel has a legend.
    pub legend: Option<Rect>,
    /// Whether the legend went outside the plot area (no free place inside).
    pub legend_outside: bool,
    /// The series as drawn.
    pub drawn: Drawn,
    /// The x axis' range (data units; the plot area's left and right edges).
    pub x_range: (f64, f64),
    /// The y axis' range (bottom and top edges).
    pub y_range: (f64, f64),
}

/// An SVG document and the layout of its panels.
#[derive(Debug, Clone)]
pub struct Rendered {
    /// The SVG text.
    pub svg: String,
    /// One entry per panel, top to bottom.
    pub panels: Vec<PanelLayout>,
    /// The legend shared by all panels (under the figure title), if any.
    pub legend: Option<Rect>,
}

const PALETTE: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(23, 190, 207),
];

/// Dash and gap lengths (px) per pattern; `None` is solid. Four patterns so that neighbours in a
/// legend differ in grey-scale print as well as in colour.
const DASHES: [Option<(f64, f64)>; 4] =
    [None, Some((8.0, 5.0)), Some((2.0, 3.0)), Some((16.0, 5.0))];

/// The opacity a dashed curve is drawn with to mark its pattern (`DASHES[k]`) until
/// [`display_size`] writes it as `stroke-dasharray`; no drawn element has such an opacity.
const DASH_MARK_ALPHA: [f64; 4] = [0.99990, 0.99991, 0.99992, 0.99993];

const TITLE_PX: f64 = 15.0;
const NOTE_PX: f64 = 12.0;
const TICK_PX: f64 = 12.0;
const LABEL_PX: f64 = 13.0;
const LEGEND_PX: f64 = 12.0;

/// plotters writes an SVG font size as size / 1.24; this undoes it and scales to the backend.
pub(crate) fn font(px: f64) -> f64 {
    px * 1.24 * SCALE as f64
}

pub(crate) fn s(px: f64) -> i32 {
    (px * SCALE as f64).round() as i32
}

/// Renders the chart as a standalone SVG document.
pub fn render_svg(chart: &LineChart) -> Result<String> {
    Ok(render_chart(chart)?.svg)
}

/// Renders the chart and reports where its parts went.
pub fn render_chart(chart: &LineChart) -> Result<Rendered> {
    render_figure("", std::slice::from_ref(chart), chart.size_px)
}

/// Renders several charts stacked vertically in one SVG (e.g. Bode magnitude over phase).
pub fn render_stacked_svg(
    title: &str,
    charts: &[LineChart],
    size_px: (u32, u32),
) -> Result<String> {
    Ok(render_figure(title, charts, size_px)?.svg)
}

/// Panels stacked vertically under an optional figure title (empty: none).
pub fn render_figure(title: &str, charts: &[LineChart], size_px: (u32, u32)) -> Result<Rendered> {
    let first = charts.first().ok_or_else(|| Error::Plot {
        name: title.into(),
        message: "no charts".into(),
    })?;
    // Panels showing the same series share one legend under the figure title, so that every
    // panel keeps the full width and the x axes line up.
    let keys = |c: &LineChart| -> Vec<(String, Mark)> {
        c.series
            .iter()
            .filter(|s| !s.label.is_empty())
            .map(|s| (typeset(&s.label), s.mark))
            .collect()
    };
    let shared =
        charts.len() > 1 && keys(first).len() > 1 && charts.iter().all(|c| keys(c) == keys(first));
    let title_px = if title.is_empty() { 0.0 } else { 30.0 };
    let row = shared.then(|| legend_row(first, size_px.0 as f64 - 24.0, title_px));
    let band = row.as_ref().map_or(0.0, |r| r.frame.y1 - title_px + 6.0);
    let size_px = (size_px.0, size_px.1 + band.round() as u32);
    let mut svg = String::new();
    let mut panels = Vec::new();
    {
        let backend_size = (size_px.0 * SCALE as u32, size_px.1 * SCALE as u32);
        let root = SVGBackend::with_string(&mut svg, backend_size).into_drawing_area();
        root.fill(&WHITE).map_err(|e| plot_error(first, &e))?;
        let (head, body) = root.split_vertically(s(title_px + band.round()));
        if !title.is_empty() {
            head.draw(&Text::new(
                typeset(title),
                (s(12.0), s(8.0)),
                ("sans-serif", font(16.0), FontStyle::Bold).into_font(),
            ))
            .map_err(|e| plot_error(first, &e))?;
        }
        if let Some(r) = &row {
            let entries = legend_entries(first);
            draw_legend(
                &head,
                (0, 0),
                &typeset_labels(first),
                &entries,
                &r.frame,
                &r.at,
            )
            .map_err(|e| plot_error(first, &e))?;
        }
        // One y label width for all panels: their plot areas line up.
        let mut y_label_px = 0.0f64;
        for c in charts {
            y_label_px = y_label_px.max(y_label_width(&axes(c, &shown(c))?, c.y_log));
        }
        for (area, chart) in body.split_evenly((charts.len(), 1)).iter().zip(charts) {
            panels.push(draw_panel(area, chart, !shared, y_label_px)?);
        }
        root.present().map_err(|e| plot_error(first, &e))?;
    }
    let styles: Vec<Vec<SeriesStyle>> = charts
        .iter()
        .map(|c| {
            c.series
                .iter()
                .enumerate()
                .map(|(i, s)| {
                    let c = color_of(s, i);
                    SeriesStyle {
                        color: format!("#{:02x}{:02x}{:02x}", c.0, c.1, c.2),
                        dash: if s.mark == Mark::Line {
                            dash_of(s, i)
                        } else {
                            None
                        },
                    }
                })
                .collect()
        })
        .collect();
    let mut svg = display_size(svg, size_px);
    // the numbers behind the figure, for the page's script (hover, toggle, zoom)
    if let Some(end) = svg.rfind("</svg>") {
        svg.insert_str(end, &figure_data(size_px, charts, &panels, &styles));
    }
    Ok(Rendered {
        svg,
        panels,
        legend: row.map(|r| r.frame),
    })
}

struct LegendRow {
    frame: Rect,
    at: Vec<(f64, f64)>,
}

/// A legend laid out left to right from (12, top), wrapping at `width`.
fn legend_row(chart: &LineChart, width: f64, top: f64) -> LegendRow {
    let chart = typeset_labels(chart);
    let (x0, y0) = (12.0, top + 2.0);
    let mut at = Vec::new();
    let (mut x, mut y, mut right) = (x0 + PAD_PX, y0 + PAD_PX + 0.5 * ROW_PX, 0.0f64);
    for i in legend_entries(&chart) {
        let w = SAMPLE_PX + 6.0 + text_width(&chart.series[i].label, LEGEND_PX);
        if x + w > x0 + width && !at.is_empty() {
            x = x0 + PAD_PX;
            y += ROW_PX;
        }
        at.push((x, y));
        right = right.max(x + w);
        x += w + 18.0;
    }
    LegendRow {
        frame: Rect {
            x0,
            y0,
            x1: right + PAD_PX,
            y1: y + 0.5 * ROW_PX + PAD_PX,
        },
        at,
    }
}

fn legend_entries(chart: &LineChart) -> Vec<usize> {
    (0..chart.series.len())
        .filter(|&i| !chart.series[i].label.is_empty())
        .collect()
}

/// Declares the SVG's displayed size (the viewBox keeps the backend's) and writes its font
/// sizes with the digits the drawing resolves (plotters writes `119.35483870967742`).
pub(crate) fn display_size(svg: String, (w, h): (u32, u32)) -> String {
    let (bw, bh) = (w * SCALE as u32, h * SCALE as u32);
    let mut svg = tidy_font_sizes(&svg.replacen(
        &format!("<svg width=\"{bw}\" height=\"{bh}\""),
        &format!("<svg width=\"{w}\" height=\"{h}\""),
        1,
    ));
    svg = merge_mesh(&svg);
    for (alpha, dash) in DASH_MARK_ALPHA.iter().zip(DASHES) {
        if let Some((on, off)) = dash {
            let (on, off) = (s(on), s(off));
            svg = svg.replace(
                &format!("opacity=\"{alpha}\""),
                &format!("opacity=\"1\" stroke-dasharray=\"{on},{off}\""),
            );
        }
    }
    svg
}

/// The grid lines and tick marks (plotters writes one element each, a third of a figure's
/// bytes) as one `<path>` per run of identically styled marks; what is drawn does not change.
fn merge_mesh(svg: &str) -> String {
    // (the element's text before its coordinates, where its coordinates start)
    let mesh = |line: &str| -> Option<(usize, [f64; 4])> {
        let grey = ["#F2F2F2", "#DEDEDE", "#3C3C3C"]
            .iter()
            .any(|c| line.contains(&format!("stroke=\"{c}\"")));
        if !grey || !line.ends_with("/>") {
            return None;
        }
        let num = |key: &str| -> Option<f64> {
            let at = line.find(&format!(" {key}=\""))? + key.len() + 3;
            line[at..].split('"').next()?.parse().ok()
        };
        if line.starts_with("<line ") {
            let at = line.find(" x1=\"")?;
            Some((at, [num("x1")?, num("y1")?, num("x2")?, num("y2")?]))
        } else if line.starts_with("<polyline ") {
            let at = line.find(" points=\"")?;
            let pts: Vec<f64> = line[at + 9..]
                .trim_end_matches("/>")
                .trim_end_matches([' ', '"'])
                .split([' ', ','])
                .filter(|t| !t.is_empty())
                .map(str::parse)
                .collect::<std::result::Result<_, _>>()
                .ok()?;
            (pts.len() == 4).then(|| (at, [pts[0], pts[1], pts[2], pts[3]]))
        } else {
            None
        }
    };
    let mut out = String::with_capacity(svg.len());
    let mut run: Option<(String, String)> = None; // (style attributes, path data)
    let flush = |run: &mut Option<(String, String)>, out: &mut String| {
        if let Some((style, d)) = run.take() {
            out.push_str(&format!("<path fill=\"none\"{style} d=\"{d}\"/>\n"));
        }
    };
    for line in svg.lines() {
        match mesh(line) {
            Some((at, [x1, y1, x2, y2])) => {
                let tag_end = line.find(' ').unwrap_or(0);
                let style = line[tag_end..at].replace(" fill=\"none\"", "");
                let seg = if x1 == x2 {
                    format!("M{x1} {y1}V{y2}")
                } else if y1 == y2 {
                    format!("M{x1} {y1}H{x2}")
                } else {
                    format!("M{x1} {y1}L{x2} {y2}")
                };
                match &mut run {
                    Some((s, d)) if *s == style => d.push_str(&seg),
                    _ => {
                        flush(&mut run, &mut out);
                        run = Some((style, seg));
                    }
                }
            }
            None => {
                flush(&mut run, &mut out);
                out.push_str(line);
                out.push('\n');
            }
        }
    }
    flush(&mut run, &mut out);
    if !svg.ends_with('\n') {
        out.pop();
    }
    out
}

/// Every `font-size="X"` rounded to 0.1 backend px (0.01 px displayed), trailing zeros dropped.
fn tidy_font_sizes(svg: &str) -> String {
    const KEY: &str = "font-size=\"";
    let mut out = String::with_capacity(svg.len());
    let mut rest = svg;
    while let Some(at) = rest.find(KEY) {
        let start = at + KEY.len();
        out.push_str(&rest[..start]);
        let end = rest[start..].find('"').map_or(rest.len(), |e| start + e);
        let value = &rest[start..end];
        match value.parse::<f64>() {
            Ok(v) if v.is_finite() => {
                let r = format!("{:.1}", (v * 10.0).round() / 10.0);
                out.push_str(r.strip_suffix(".0").unwrap_or(&r));
            }
            _ => out.push_str(value),
        }
        rest = &rest[end..];
    }
    out.push_str(rest);
    out
}

/// The points of a curve a display can show. `to_px` maps a point to backend pixels
/// ([`SCALE`] per displayed pixel). Two passes:
///
/// 1. one displayed pixel column at a time: of each run of consecutive points in one column,
///    the first, the lowest, the highest and the last, in their order;
/// 2. a point within [`THIN_PX`] (backend px) of the straight line between its kept neighbours
///    is dropped, unless it is a local extreme (a peak, a trough, the corner of a jump) — those
///    stay exactly where they were, as do both ends.
///
/// A curve of a million samples draws as a few points per pixel and a smooth one as far fewer;
/// nothing a reader could see moves by more than a tenth of a pixel. The data files keep every
/// sample.
pub(crate) fn visible_points(
    points: &[(f64, f64)],
    to_px: impl Fn(&(f64, f64)) -> (f64, f64),
) -> Vec<(f64, f64)> {
    let px: Vec<(f64, f64)> = points.iter().map(&to_px).collect();
    let column = |k: usize| (px[k].0 / f64::from(SCALE)).floor();
    // 1: per column
    let mut kept: Vec<usize> = Vec::with_capacity(points.len().min(8192));
    let mut k = 0;
    while k < points.len() {
        let mut end = k + 1;
        while end < points.len() && column(end) == column(k) {
            end += 1;
        }
        if end - k <= 4 {
            kept.extend(k..end);
        } else {
            let pick = |better: fn(f64, f64) -> bool| {
                (k..end).fold(
                    k,
                    |best, i| if better(px[i].1, px[best].1) { i } else { best },
                )
            };
            let mut four = [k, pick(|a, b| a < b), pick(|a, b| a > b), end - 1];
            four.sort_unstable();
            for i in four {
                if kept.last() != Some(&i) {
                    kept.push(i);
                }
            }
        }
        k = end;
    }
    // 2: straight stretches
    let n = kept.len();
    if n <= 2 {
        return kept.iter().map(|&i| points[i]).collect();
    }
    let at = |j: usize| px[kept[j]];
    let extreme = |j: usize| {
        let (a, b, c) = (at(j - 1).1, at(j).1, at(j + 1).1);
        (b - a) * (c - b) <= 0.0 && (b != a || b != c)
    };
    let off_line = |a: (f64, f64), b: (f64, f64), p: (f64, f64)| {
        let (dx, dy) = (b.0 - a.0, b.1 - a.1);
        let len = dx.hypot(dy);
        if len == 0.0 {
            (p.0 - a.0).hypot(p.1 - a.1)
        } else {
            ((p.0 - a.0) * dy - (p.1 - a.1) * dx).abs() / len
        }
    };
    let mut out = vec![points[kept[0]]];
    let mut anchor = 0;
    for j in 1..n - 1 {
        let straight = !extreme(j)
            && j - anchor < 512
            && (anchor + 1..=j).all(|m| off_line(at(anchor), at(j + 1), at(m)) <= THIN_PX);
        if !straight {
            out.push(points[kept[j]]);
            anchor = j;
        }
    }
    out.push(points[kept[n - 1]]);
    out
}

/// How far (backend px, a tenth of a displayed pixel) a dropped point may lie from the line drawn
/// in its place.
pub(crate) const THIN_PX: f64 = 1.0;

fn plot_error(chart: &LineChart, e: &dyn std::fmt::Display) -> Error {
    Error::Plot {
        name: chart.title.clone(),
        message: e.to_string(),
    }
}

/// The points each series draws: inside the x range, y > 0 on a log y axis.
fn shown(chart: &LineChart) -> Vec<Vec<(f64, f64)>> {
    chart
        .series
        .iter()
        .map(|s| {
            s.points
                .iter()
                .copied()
                .filter(|(x, y)| {
                    chart.x_range.is_none_or(|(lo, hi)| *x >= lo && *x <= hi)
                        && (!chart.y_log || *y > 0.0)
                        && (!chart.x_log || *x > 0.0)
                })
                .collect()
        })
        .collect()
}

struct Axes {
    x: (f64, f64),
    y: (f64, f64),
    x_ticks: Ticks,
    y_ticks: Ticks,
}

fn axes(chart: &LineChart, pts: &[Vec<(f64, f64)>]) -> Result<Axes> {
    let fail = |m: &str| plot_error(chart, &m);
    let all: Vec<(f64, f64)> = pts
        .iter()
        .flatten()
        .copied()
        .chain(chart.annotations.iter().map(|a| a.at))
        .collect();
    if all.is_empty() {
        return Err(fail("no points to draw"));
    }
    if let Some((x, y)) = all.iter().find(|(x, y)| !x.is_finite() || !y.is_finite()) {
        return Err(fail(&format!("non-finite point ({x}, {y})")));
    }
    let x = match chart.x_range {
        Some(r) => r,
        None => bounds(all.iter().map(|p| p.0)),
    };
    let x = if x.1 > x.0 {
        x
    } else if chart.x_log {
        (x.0 / 2.0, x.0 * 2.0)
    } else {
        (x.0 - 1.0, x.0 + 1.0)
    };
    // a marker at the data's first or last x would be cut in half by the plot's edge
    let markers = chart.series.iter().any(|s| s.mark != Mark::Line);
    let x = match (markers && chart.x_range.is_none(), chart.x_log) {
        (false, _) => x,
        (true, true) => {
            let pad = (x.1 / x.0).powf(0.04);
            (x.0 / pad, x.1 * pad)
        }
        (true, false) => (x.0 - 0.04 * (x.1 - x.0), x.1 + 0.04 * (x.1 - x.0)),
    };
    let (ymin, ymax) = bounds(all.iter().map(|p| p.1));
    let y = if chart.y_log {
        let (lo, hi) = if ymax > ymin {
            (ymin, ymax)
        } else {
            (ymin / 2.0, ymin * 2.0)
        };
        let pad = (hi / lo).powf(0.05);
        (lo / pad, hi * pad)
    } else if chart.y_from_zero {
        padded(ymin, ymax)
    } else {
        padded_free(ymin, ymax)
    };
    let ticks = |(lo, hi): (f64, f64), log: bool, n: usize| {
        if log {
            log_ticks(lo, hi)
        } else {
            linear_ticks(lo, hi, n)
        }
    };
    let (w, h) = chart.size_px;
    Ok(Axes {
        x,
        y,
        x_ticks: ticks(x, chart.x_log, (w as usize / 110).clamp(3, 10)),
        y_ticks: ticks(y, chart.y_log, (h as usize / 70).clamp(3, 8)),
    })
}

/// Draws one chart into a drawing area (of a backend at [`SCALE`]).
pub fn draw_chart<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    chart: &LineChart,
) -> Result<PanelLayout> {
    draw_panel(area, chart, true, 0.0)
}

fn typeset_labels(chart: &LineChart) -> LineChart {
    LineChart {
        series: chart
            .series
            .iter()
            .map(|s| Series {
                label: typeset(&s.label),
                ..s.clone()
            })
            .collect(),
        ..chart.clone()
    }
}

fn format_for(log: bool, ticks: &[f64]) -> TickFormat {
    if log {
        TickFormat::for_log_ticks(ticks)
    } else {
        TickFormat::for_ticks(ticks)
    }
}

/// The y label area: tick mark, gap, the widest tick label, gap, the rotated axis label.
fn y_label_width(ax: &Axes, log: bool) -> f64 {
    let f = format_for(log, &ax.y_ticks.major);
    5.0 + 6.0
        + 6.0
        + 2.0 * LABEL_PX
        + ax.y_ticks
            .major
            .iter()
            .map(|v| text_width(&f.format(*v), TICK_PX))
            .fold(0.0, f64::max)
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    chart: &LineChart,
    own_legend: bool,
    min_y_label_px: f64,
) -> Result<PanelLayout> {
    let typeset_chart = LineChart {
        title: typeset(&chart.title),
        x_label: typeset(&chart.x_label),
        y_label: typeset(&chart.y_label),
        note: chart.note.as_deref().map(typeset),
        ..typeset_labels(chart)
    };
    let chart = &typeset_chart;
    let fail = |e: &dyn std::fmt::Display| plot_error(chart, e);
    let pts = shown(chart);
    let ax = axes(chart, &pts)?;
    let head = if chart.note.is_some() { 50.0 } else { 30.0 };
    let (title_area, plot_area) = area.split_vertically(s(head));
    title_area
        .draw(&Text::new(
            chart.title.as_str(),
            (s(12.0), s(6.0)),
            ("sans-serif", font(TITLE_PX)).into_font(),
        ))
        .map_err(|e| fail(&e))?;
    if let Some(note) = &chart.note {
        title_area
            .draw(&Text::new(
                note.as_str(),
                (s(12.0), s(27.0)),
                ("sans-serif", font(NOTE_PX))
                    .into_font()
                    .color(&RGBColor(90, 90, 90)),
            ))
            .map_err(|e| fail(&e))?;
    }
    let entries = legend_entries(chart);
    let legend_size = if own_legend {
        legend_size(chart, &entries)
    } else {
        None
    };
    let x_format = format_for(chart.x_log, &ax.x_ticks.major);
    let y_format = format_for(chart.y_log, &ax.y_ticks.major);
    let y_label_px = y_label_width(&ax, chart.y_log).max(min_y_label_px);
    let base = area.get_base_pixel();
    let to_px = |p: (i32, i32)| (p.0 as f64 / SCALE as f64, p.1 as f64 / SCALE as f64);
    macro_rules! draw {
        ($xspec:expr, $yspec:expr) => {{
            let build = |extra_right: f64| {
                ChartBuilder::on(&plot_area)
                    .margin_top(s(6.0))
                    .margin_left(s(8.0))
                    .margin_bottom(s(4.0))
                    .margin_right(s(20.0 + extra_right))
                    .x_label_area_size(s(40.0))
                    .y_label_area_size(s(y_label_px))
                    .build_cartesian_2d($xspec, $yspec)
                    .map_err(|e| fail(&e))
            };
            let mut ctx = build(0.0)?;
            let measure = |ctx: &ChartContext<DB, _>| -> (Rect, Drawn) {
                let (xr, yr) = ctx.plotting_area().get_pixel_range();
                let plot = Rect {
                    x0: xr.start as f64 / SCALE as f64,
                    y0: yr.start as f64 / SCALE as f64,
                    x1: xr.end as f64 / SCALE as f64,
                    y1: yr.end as f64 / SCALE as f64,
                };
                let mut drawn = Drawn::default();
                for (s, p) in chart.series.iter().zip(&pts) {
                    let px: Vec<(f64, f64)> =
                        p.iter().map(|q| to_px(ctx.backend_coord(q))).collect();
                    match s.mark {
                        Mark::Line => drawn.curves.push(px),
                        _ => drawn.markers.extend(px.into_iter().map(|c| (c, 5.0))),
                    }
                }
                for a in &chart.annotations {
                    let (x, y) = to_px(ctx.backend_coord(&a.at));
                    let w = text_width(&a.text, 11.0);
                    drawn.curves.push(vec![
                        (x, y - 6.0),
                        (x + w, y - 6.0),
                        (x + w, y + 6.0),
                        (x, y + 6.0),
                        (x, y - 6.0),
                    ]);
                }
                (plot, drawn)
            };
            let (mut plot, mut drawn) = measure(&ctx);
            let mut legend = None;
            let mut outside = false;
            if let Some(size) = legend_size {
                legend = place_inside(&plot, size, &drawn, 8.0);
                if legend.is_none() {
                    ctx = build(size.0 + 12.0)?;
                    (plot, drawn) = measure(&ctx);
                    outside = true;
                    legend = Some(Rect {
                        x0: plot.x1 + 12.0,
                        y0: plot.y0,
                        x1: plot.x1 + 12.0 + size.0,
                        y1: plot.y0 + size.1,
                    });
                }
            }
            ctx.configure_mesh()
                .x_desc(chart.x_label.as_str())
                .y_desc(chart.y_label.as_str())
                .x_label_formatter(&|v| x_format.format(*v))
                .y_label_formatter(&|v| y_format.format(*v))
                .label_style(("sans-serif", font(TICK_PX)))
                .axis_desc_style(("sans-serif", font(LABEL_PX)))
                .set_all_tick_mark_size(s(5.0))
                .bold_line_style(
                    ShapeStyle::from(&RGBColor(222, 222, 222)).stroke_width(s(1.0) as u32),
                )
                .light_line_style(
                    ShapeStyle::from(&RGBColor(242, 242, 242)).stroke_width(s(1.0) as u32),
                )
                .axis_style(ShapeStyle::from(&RGBColor(60, 60, 60)).stroke_width(s(1.0) as u32))
                .draw()
                .map_err(|e| fail(&e))?;
            for (i, (series, p)) in chart.series.iter().zip(&pts).enumerate() {
                let style = series_style(series, i);
                match series.mark {
                    Mark::Line => match dash_of(series, i) {
                        None => {
                            let p = visible_points(p, |q| {
                                let (x, y) = ctx.backend_coord(q);
                                (f64::from(x), f64::from(y))
                            });
                            ctx.draw_series(LineSeries::new(p, style))
                                .map_err(|e| fail(&e))?;
                        }
                        Some(_) => {
                            // one polyline with a dash pattern, not a polyline per dash
                            // (plotters' dashed series): `display_size` turns the marker
                            // opacity into the SVG's stroke-dasharray
                            let p = visible_points(p, |q| {
                                let (x, y) = ctx.backend_coord(q);
                                (f64::from(x), f64::from(y))
                            });
                            let c = style.color;
                            let k = series.dash.unwrap_or(i) % DASHES.len();
                            let marked = ShapeStyle {
                                color: RGBAColor(c.0, c.1, c.2, DASH_MARK_ALPHA[k]),
                                ..style
                            };
                            ctx.draw_series(LineSeries::new(p, marked))
                                .map_err(|e| fail(&e))?;
                        }
                    },
                    Mark::Dots => {
                        ctx.draw_series(p.iter().map(|q| Circle::new(*q, s(4.0), style.filled())))
                            .map_err(|e| fail(&e))?;
                    }
                    Mark::Circles => {
                        ctx.draw_series(p.iter().map(|q| Circle::new(*q, s(4.5), style)))
                            .map_err(|e| fail(&e))?;
                    }
                    Mark::Crosses => {
                        ctx.draw_series(p.iter().map(|q| Cross::new(*q, s(4.5), style)))
                            .map_err(|e| fail(&e))?;
                    }
                }
            }
            for a in &chart.annotations {
                ctx.draw_series(std::iter::once(Text::new(
                    a.text.clone(),
                    a.at,
                    ("sans-serif", font(11.0))
                        .into_font()
                        .color(&RGBColor(60, 60, 60))
                        .into_text_style(area)
                        .pos(Pos::new(HPos::Left, VPos::Center)),
                )))
                .map_err(|e| fail(&e))?;
            }
            if let Some(frame) = legend {
                let at: Vec<(f64, f64)> = (0..entries.len())
                    .map(|row| {
                        (
                            frame.x0 + PAD_PX,
                            frame.y0 + PAD_PX + ROW_PX * (row as f64 + 0.5),
                        )
                    })
                    .collect();
                draw_legend(area, base, chart, &entries, &frame, &at).map_err(|e| fail(&e))?;
            }
            Ok(PanelLayout {
                plot,
                legend,
                legend_outside: outside,
                drawn,
                x_range: ax.x,
                y_range: ax.y,
            })
        }};
    }
    let (x0, x1) = ax.x;
    let (y0, y1) = ax.y;
    let xk = (ax.x_ticks.major.clone(), ax.x_ticks.minor.clone());
    let yk = (ax.y_ticks.major.clone(), ax.y_ticks.minor.clone());
    let tick = |lo: f64, hi: f64, t: &(Vec<f64>, Vec<f64>)| Ticked {
        lo,
        hi,
        major: t.0.clone(),
        minor: t.1.clone(),
    };
    match (chart.x_log, chart.y_log) {
        (false, false) => draw!(tick(x0, x1, &xk).linear(), tick(y0, y1, &yk).linear()),
        (true, false) => draw!(tick(x0, x1, &xk).log(), tick(y0, y1, &yk).linear()),
        (false, true) => draw!(tick(x0, x1, &xk).linear(), tick(y0, y1, &yk).log()),
        (true, true) => draw!(tick(x0, x1, &xk).log(), tick(y0, y1, &yk).log()),
    }
}

/// An axis range with our own ticks (plotters' key-point wrapper loses the f64 formatter).
struct Ticked {
    lo: f64,
    hi: f64,
    major: Vec<f64>,
    minor: Vec<f64>,
}

impl Ticked {
    fn linear(self) -> TickedCoord<plotters::coord::types::RangedCoordf64> {
        TickedCoord {
            inner: (self.lo..self.hi).into(),
            major: self.major,
            minor: self.minor,
        }
    }

    fn log(self) -> TickedCoord<LogCoord<f64>> {
        TickedCoord {
            inner: (self.lo..self.hi).log_scale().into(),
            major: self.major,
            minor: self.minor,
        }
    }
}

struct TickedCoord<R> {
    inner: R,
    major: Vec<f64>,
    minor: Vec<f64>,
}

impl<R: Ranged<ValueType = f64>> Ranged for TickedCoord<R> {
    type ValueType = f64;
    type FormatOption = DefaultFormatting;

    fn range(&self) -> std::ops::Range<f64> {
        self.inner.range()
    }

    fn map(&self, value: &f64, limit: (i32, i32)) -> i32 {
        self.inner.map(value, limit)
    }

    fn key_points<Hint: KeyPointHint>(&self, hint: Hint) -> Vec<f64> {
        if hint.weight().allow_light_points() {
            self.minor.clone()
        } else {
            self.major.clone()
        }
    }

    fn axis_pixel_range(&self, limit: (i32, i32)) -> std::ops::Range<i32> {
        self.inner.axis_pixel_range(limit)
    }
}

fn color_of(series: &Series, i: usize) -> RGBColor {
    series
        .color
        .map_or(PALETTE[i % PALETTE.len()], |(r, g, b)| RGBColor(r, g, b))
}

fn dash_of(series: &Series, i: usize) -> Option<(f64, f64)> {
    DASHES[series.dash.unwrap_or(i) % DASHES.len()]
}

fn series_style(series: &Series, i: usize) -> ShapeStyle {
    let width = if series.mark == Mark::Line && dash_of(series, i) == Some((2.0, 3.0)) {
        2.5
    } else {
        2.0
    };
    ShapeStyle::from(&color_of(series, i)).stroke_width(s(width) as u32)
}

/// A width of `text` at `px`: sans-serif (DejaVu, Liberation, Helvetica) averages 0.50–0.54 em a glyph.
fn text_width(text: &str, px: f64) -> f64 {
    0.54 * px * text.chars().count() as f64
}

const SAMPLE_PX: f64 = 26.0;
const ROW_PX: f64 = 18.0;
const PAD_PX: f64 = 6.0;

fn legend_size(chart: &LineChart, entries: &[usize]) -> Option<(f64, f64)> {
    if entries.is_empty() || (entries.len() == 1 && chart.series.len() == 1) {
        return None;
    }
    let text = entries
        .iter()
        .map(|&i| text_width(&chart.series[i].label, LEGEND_PX))
        .fold(0.0, f64::max);
    Some((
        2.0 * PAD_PX + SAMPLE_PX + 6.0 + text,
        2.0 * PAD_PX + ROW_PX * entries.len() as f64,
    ))
}

/// The legend in `frame` (displayed px, absolute), each entry's sample drawn as its series is.
fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    base: (i32, i32),
    chart: &LineChart,
    entries: &[usize],
    frame: &Rect,
    sample_at: &[(f64, f64)],
) -> std::result::Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let at = |x: f64, y: f64| (s(x) - base.0, s(y) - base.1);
    area.draw(&Rectangle::new(
        [at(frame.x0, frame.y0), at(frame.x1, frame.y1)],
        WHITE.filled(),
    ))?;
    // The frame as a closed path: plotters writes no stroke width for a rectangle's outline.
    area.draw(&PathElement::new(
        vec![
            at(frame.x0, frame.y0),
            at(frame.x1, frame.y0),
            at(frame.x1, frame.y1),
            at(frame.x0, frame.y1),
            at(frame.x0, frame.y0),
        ],
        ShapeStyle::from(&LEGEND_EDGE).stroke_width(s(1.0) as u32),
    ))?;
    for (&i, &(xa, y)) in entries.iter().zip(sample_at) {
        let series = &chart.series[i];
        let style = series_style(series, i);
        let xb = xa + SAMPLE_PX;
        let mid = at(0.5 * (xa + xb), y);
        match series.mark {
            Mark::Line => match dash_of(series, i) {
                None => area.draw(&PathElement::new(vec![at(xa, y), at(xb, y)], style))?,
                Some((on, off)) => area.draw(&DashedPathElement::new(
                    vec![at(xa, y), at(xb, y)],
                    s(on),
                    s(off),
                    style,
                ))?,
            },
            Mark::Dots => area.draw(&Circle::new(mid, s(4.0), style.filled()))?,
            Mark::Circles => area.draw(&Circle::new(mid, s(4.5), style))?,
            Mark::Crosses => area.draw(&Cross::new(mid, s(4.5), style))?,
        }
        area.draw(&Text::new(
            series.label.clone(),
            at(xb + 6.0, y),
            ("sans-serif", font(LEGEND_PX))
                .into_font()
                .into_text_style(area)
                .pos(Pos::new(HPos::Left, VPos::Center)),
        ))?;
    }
    Ok(())
}

fn bounds(values: impl Iterator<Item = f64>) -> (f64, f64) {
    values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
        (lo.min(v), hi.max(v))
    })
}

/// The y range for non-negative data: from just below 0 (a curve at 0 stays visible above the
/// axis), 8 % headroom, never empty.
fn padded(lo: f64, hi: f64) -> (f64, f64) {
    let lo = lo.min(0.0);
    let span = hi - lo;
    if span <= 0.0 || !span.is_finite() {
        return (lo - 0.05, lo + 1.0);
    }
    (lo - 0.03 * span, hi + 0.08 * span)
}

/// The y range for data of any sign: 6 % headroom both ways.
fn padded_free(lo: f64, hi: f64) -> (f64, f64) {
    let span = hi - lo;
    if span <= 0.0 || !span.is_finite() {
        let d = if lo.abs() > 0.0 { 0.1 * lo.abs() } else { 1.0 };
        return (lo - d, hi + d);
    }
    (lo - 0.06 * span, hi + 0.06 * span)
}

#[cfg(test)]
mod tests {
    use super::{tidy_font_sizes, visible_points, SCALE, THIN_PX};

    /// A seeded curve with spikes, a jump and flat stretches, sampled far finer than columns.
    fn curve(n: usize, seed: u64) -> Vec<(f64, f64)> {
        let mut r = crate::rng::SplitMix64::new(seed);
        (0..n)
            .map(|k| {
                let t = k as f64 / n as f64;
                let spike = if r.uniform() < 0.002 {
                    50.0 * (r.uniform() - 0.5)
                } else {
                    0.0
                };
                let jump = if t > 0.5 { 3.0 } else { 0.0 };
                let flat = if (0.2..0.3).contains(&t) {
                    0.0
                } else {
                    (40.0 * t).sin()
                };
                (t, flat + jump + spike + 0.01 * r.uniform())
            })
            .collect()
    }

    /// Backend pixels of a `width_px` wide, 300 px high plot (y down, as an SVG's).
    fn to_px(width_px: f64) -> impl Fn(&(f64, f64)) -> (f64, f64) {
        move |q| {
            let s = f64::from(SCALE);
            (
                (q.0 * width_px * s).round(),
                ((30.0 - q.1) * 10.0 * s).round(),
            )
        }
    }

    fn distance_to_polyline(p: (f64, f64), line: &[(f64, f64)]) -> f64 {
        line.windows(2)
            .map(|w| {
                let (a, b) = (w[0], w[1]);
                let (dx, dy) = (b.0 - a.0, b.1 - a.1);
                let l2 = dx * dx + dy * dy;
                let t = if l2 == 0.0 {
                    0.0
                } else {
                    (((p.0 - a.0) * dx + (p.1 - a.1) * dy) / l2).clamp(0.0, 1.0)
                };
                (p.0 - a.0 - t * dx).hypot(p.1 - a.1 - t * dy)
            })
            .fold(f64::INFINITY, f64::min)
    }

    #[test]
    fn what_is_drawn_lies_within_a_pixel_of_every_sample_and_keeps_every_peak() {
        for (n, width, seed) in [(30_000, 900.0, 1), (5_000, 700.0, 2), (1_000, 2_000.0, 3)] {
            let p = curve(n, seed);
            let px = to_px(width);
            let kept = visible_points(&p, &px);
            assert!(
                kept.len() <= 4 * (width as usize + 1),
                "{} points",
                kept.len()
            );
            assert!(n < 30_000 || kept.len() < n / 8, "{n} -> {}", kept.len());
            // a subsequence of the original, in order, ends included
            let mut at = 0;
            for q in &kept {
                at += p[at..]
                    .iter()
                    .position(|x| x == q)
                    .expect("kept points are original points");
            }
            assert_eq!((kept.first(), kept.last()), (p.first(), p.last()));
            let drawn: Vec<(f64, f64)> = kept.iter().map(&px).collect();
            // every sample within one displayed pixel of the drawn line (a column's samples
            // are spanned by its first, lowest, highest and last)
            for q in &p {
                let d = distance_to_polyline(px(q), &drawn);
                assert!(
                    d <= f64::from(SCALE),
                    "a sample {d} backend px off the line"
                );
            }
            // every column's highest and lowest sample is drawn to a tenth of a pixel
            let column = |q: &(f64, f64)| (px(q).0 / f64::from(SCALE)).floor() as i64;
            for c in 0..=width as i64 {
                let ys: Vec<f64> = p
                    .iter()
                    .filter(|q| column(q) == c)
                    .map(|q| px(q).1)
                    .collect();
                if ys.is_empty() {
                    continue;
                }
                for y in [
                    ys.iter().copied().fold(f64::INFINITY, f64::min),
                    ys.iter().copied().fold(f64::NEG_INFINITY, f64::max),
                ] {
                    let near = drawn.iter().any(|d| {
                        (d.1 - y).abs() <= THIN_PX
                            && (d.0 / f64::from(SCALE)).floor() as i64 >= c - 1
                            && (d.0 / f64::from(SCALE)).floor() as i64 <= c + 1
                    }) || p
                        .iter()
                        .filter(|q| column(q) == c && px(q).1 == y)
                        .any(|q| distance_to_polyline(px(q), &drawn) <= THIN_PX);
                    assert!(near, "column {c}: extreme {y} not drawn");
                }
            }
        }
    }

    #[test]
    fn a_spike_is_drawn_exactly() {
        let mut p: Vec<(f64, f64)> = (0..10_000).map(|k| (k as f64 / 10_000.0, 0.0)).collect();
        p[4321].1 = 7.5;
        p[8000].1 = -3.0;
        let kept = visible_points(&p, to_px(800.0));
        assert!(kept.contains(&p[4321]) && kept.contains(&p[8000]));
        assert!(
            kept.len() < 20,
            "a flat line with two spikes: {} points",
            kept.len()
        );
    }

    #[test]
    fn a_straight_line_is_two_points_and_short_curves_keep_their_corners() {
        let line: Vec<(f64, f64)> = (0..1000)
            .map(|k| (k as f64 / 1000.0, k as f64 / 100.0))
            .collect();
        // one straight stretch is judged at most 512 points at a time (the cost stays linear)
        let kept = visible_points(&line, to_px(600.0));
        assert!(kept.len() <= 3 && kept[0] == line[0] && kept[kept.len() - 1] == line[999]);
        let zigzag: Vec<(f64, f64)> = (0..50).map(|k| (k as f64 / 50.0, (k % 2) as f64)).collect();
        assert_eq!(visible_points(&zigzag, to_px(600.0)), zigzag);
        assert!(visible_points(&[], to_px(600.0)).is_empty());
    }

    #[test]
    fn a_dashed_curve_is_one_polyline_with_its_dash_pattern() {
        let x: Vec<f64> = (0..2000).map(|k| k as f64 * 0.01).collect();
        let y: Vec<f64> = x.iter().map(|t| t.sin()).collect();
        let chart = super::LineChart {
            series: vec![
                super::Series::xy("solid", &x, &y),
                super::Series::xy("dashed", &x, &y.iter().map(|v| 0.5 * v).collect::<Vec<_>>()),
            ],
            size_px: (600, 300),
            ..Default::default()
        };
        let svg = super::render_svg(&chart).unwrap();
        let dashed: Vec<&str> = svg
            .split("<polyline")
            .filter(|p| p.contains("stroke-dasharray"))
            .collect();
        assert_eq!(dashed.len(), 1, "one polyline for the dashed series");
        assert!(
            dashed[0].contains("stroke-dasharray=\"80,50\"") && dashed[0].contains("opacity=\"1\"")
        );
        assert!(!svg.contains("0.9999"), "no marker opacity is left");
    }

    #[test]
    fn grid_lines_and_ticks_merge_into_paths_with_the_same_geometry() {
        let svg = concat!(
            "<svg>\n",
            "<line opacity=\"1\" stroke=\"#F2F2F2\" stroke-width=\"10\" x1=\"969\" y1=\"2839\" x2=\"969\" y2=\"1040\"/>\n",
            "<line opacity=\"1\" stroke=\"#F2F2F2\" stroke-width=\"10\" x1=\"100\" y1=\"50\" x2=\"900\" y2=\"50\"/>\n",
            "<line opacity=\"1\" stroke=\"#DEDEDE\" stroke-width=\"10\" x1=\"1\" y1=\"2\" x2=\"3\" y2=\"4\"/>\n",
            "<polyline fill=\"none\" opacity=\"1\" stroke=\"#3C3C3C\" stroke-width=\"10\" points=\"5587,5440 5587,5490 \"/>\n",
            "<polyline fill=\"none\" opacity=\"1\" stroke=\"#1F77B4\" stroke-width=\"20\" points=\"1,1 2,2 \"/>\n",
            "</svg>"
        );
        assert_eq!(
            super::merge_mesh(svg),
            concat!(
                "<svg>\n",
                "<path fill=\"none\" opacity=\"1\" stroke=\"#F2F2F2\" stroke-width=\"10\" d=\"M969 2839V1040M100 50H900\"/>\n",
                "<path fill=\"none\" opacity=\"1\" stroke=\"#DEDEDE\" stroke-width=\"10\" d=\"M1 2L3 4\"/>\n",
                "<path fill=\"none\" opacity=\"1\" stroke=\"#3C3C3C\" stroke-width=\"10\" d=\"M5587 5440V5490\"/>\n",
                "<polyline fill=\"none\" opacity=\"1\" stroke=\"#1F77B4\" stroke-width=\"20\" points=\"1,1 2,2 \"/>\n",
                "</svg>"
            )
        );
    }

    #[test]
    fn markers_at_the_ends_of_the_data_are_drawn_whole() {
        use super::{render_chart, LineChart, Mark, Series};
        let x = [0.5, 0.9, 1.3, 2.0];
        let y = [3.0, 1.0, 2.5, 0.2];
        let chart = LineChart {
            series: vec![Series::marked("designs", &x, &y, Mark::Circles)],
            size_px: (500, 300),
            ..Default::default()
        };
        let r = render_chart(&chart).unwrap();
        let plot = &r.panels[0].plot;
        let circles: Vec<(f64, f64, f64)> = r
            .svg
            .split("<circle")
            .skip(1)
            .map(|c| {
                let num = |k: &str| -> f64 {
                    let at = c.find(&format!(" {k}=\"")).unwrap() + k.len() + 3;
                    c[at..].split('"').next().unwrap().parse::<f64>().unwrap() / f64::from(SCALE)
                };
                (num("cx"), num("cy"), num("r"))
            })
            .collect();
        assert_eq!(circles.len(), 4);
        for (cx, cy, rad) in circles {
            assert!(
                cx - rad >= plot.x0
                    && cx + rad <= plot.x1
                    && cy - rad >= plot.y0
                    && cy + rad <= plot.y1,
                "a marker at ({cx}, {cy}) crosses the plot's edge {plot:?}"
            );
        }
    }

    #[test]
    fn font_sizes_lose_their_float_noise_and_nothing_else() {
        let svg = r#"<text font-size="119.35483870967742" x="3">a</text><text font-size="110">b</text><text font-size="99.96">c</text>"#;
        assert_eq!(
            tidy_font_sizes(svg),
            r#"<text font-size="119.4" x="3">a</text><text font-size="110">b</text><text font-size="100">c</text>"#
        );
    }
}
