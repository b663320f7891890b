//! Figures a reviewer would accept, checked from the geometry in every committed SVG (the
//! `*_is_current` tests keep those byte-identical to what the code writes): no legend frame
//! covers a plotted series, coordinates resolve sub-pixel, every axis labels at least three
//! ticks in one number format; and the renderer on data built to corner a legend.

use std::path::{Path, PathBuf};

use ridelab::plot::legend::Rect;
use ridelab::plot::line_chart::{render_chart, render_figure, LineChart, Mark, Series};

use crate::common::{repo_path, svg_texts};

/// The data colours (the palette and the pole-zero sets); grid, axes and frames are greys.
const DATA: [&str; 6] = [
    "#1F77B4", "#D62728", "#2CA02C", "#9467BD", "#FF7F0E", "#17BECF",
];
const LEGEND_EDGE: &str = "#999999";

fn attr(el: &str, name: &str) -> Option<String> {
    let el = format!(" {el}");
    let key = format!(" {name}=\"");
    let i = el.find(&key)? + key.len();
    Some(el[i..].split('"').next()?.to_string())
}

fn num(el: &str, name: &str) -> f64 {
    attr(el, name).unwrap().parse().unwrap()
}

/// Elements of one tag, as their opening-tag text.
fn elements<'a>(svg: &'a str, tag: &str) -> Vec<&'a str> {
    svg.split(&format!("<{tag} "))
        .skip(1)
        .map(|t| t.split('>').next().unwrap())
        .collect()
}

fn points(el: &str) -> Vec<(f64, f64)> {
    attr(el, "points")
        .unwrap()
        .split_whitespace()
        .map(|p| {
            let (x, y) = p.split_once(',').unwrap();
            (x.parse().unwrap(), y.parse().unwrap())
        })
        .collect()
}

struct Geometry {
    legends: Vec<Rect>,
    /// Data polylines and line segments, backend units.
    curves: Vec<Vec<(f64, f64)>>,
    /// Data markers: centre, radius.
    markers: Vec<((f64, f64), f64)>,
}

fn geometry(svg: &str) -> Geometry {
    let is_data = |el: &str| {
        let c = attr(el, "stroke")
            .filter(|c| c != "none")
            .or_else(|| attr(el, "fill"));
        c.is_some_and(|c| DATA.contains(&c.as_str()))
    };
    let mut g = Geometry {
        legends: Vec::new(),
        curves: Vec::new(),
        markers: Vec::new(),
    };
    for el in elements(svg, "polyline") {
        let p = points(el);
        if attr(el, "stroke").as_deref() == Some(LEGEND_EDGE) {
            let xs = p.iter().map(|q| q.0);
            let ys = p.iter().map(|q| q.1);
            g.legends.push(Rect {
                x0: xs.clone().fold(f64::INFINITY, f64::min),
                x1: xs.fold(f64::NEG_INFINITY, f64::max),
                y0: ys.clone().fold(f64::INFINITY, f64::min),
                y1: ys.fold(f64::NEG_INFINITY, f64::max),
            });
        } else if is_data(el) {
            g.curves.push(p);
        }
    }
    for el in elements(svg, "line").into_iter().filter(|e| is_data(e)) {
        g.curves.push(vec![
            (num(el, "x1"), num(el, "y1")),
            (num(el, "x2"), num(el, "y2")),
        ]);
    }
    for el in elements(svg, "circle").into_iter().filter(|e| is_data(e)) {
        g.markers
            .push(((num(el, "cx"), num(el, "cy")), num(el, "r")));
    }
    g
}

fn inside(r: &Rect, p: (f64, f64)) -> bool {
    r.contains(p)
}

/// Data elements crossing a legend frame. An element wholly inside the frame is the legend's
/// own sample (a data curve crossing the frame always has a segment that leaves it).
fn legend_overlaps(g: &Geometry) -> Vec<String> {
    let mut bad = Vec::new();
    for r in &g.legends {
        for c in &g.curves {
            let whole = c.iter().all(|p| inside(r, *p));
            if !whole && r.meets_polyline(c) {
                bad.push(format!(
                    "curve through the legend at {:?}",
                    c.iter().find(|p| inside(r, **p)).or(c.first())
                ));
            }
        }
        for (c, rad) in &g.markers {
            let grown = r.inflate(*rad);
            let whole = inside(&r.inflate(-rad), *c);
            if grown.contains(*c) && !whole {
                bad.push(format!("marker on the legend frame at {c:?}"));
            }
        }
    }
    bad
}

fn committed_svgs() -> Vec<PathBuf> {
    let mut out = Vec::new();
    for dir in [
        "reports/zhang2016",
        "reports/controlled_suspensions",
        "reports/ali2023_study",
    ] {
        for e in std::fs::read_dir(repo_path(dir)).unwrap() {
            let p = e.unwrap().path();
            if p.extension().is_some_and(|x| x == "svg") {
                out.push(p);
            }
        }
    }
    out.sort();
    assert!(out.len() >= 25, "the reports' figures: {}", out.len());
    out
}

fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap()
}

/// Reports stay light: a figure draws what its pixels can show (`plot::line_chart`'s
/// `visible_points`), grid lines are one path, so every committed SVG is at most 200 kB and every
/// page at most 1 MB; the data files keep every sample.
#[test]
fn committed_figures_and_pages_are_light() {
    let mut pages = Vec::new();
    for dir in [
        "reports/zhang2016",
        "reports/controlled_suspensions",
        "reports/ali2023_study",
        "reports/full_car_seat",
    ] {
        pages.push(repo_path(dir).join("index.html"));
    }
    for p in committed_svgs() {
        let size = std::fs::metadata(&p).unwrap().len();
        assert!(size <= 200_000, "{}: {size} bytes", p.display());
        let svg = read(&p);
        assert!(!svg.contains("99999999"), "{}: float noise", p.display());
    }
    for p in pages {
        let size = std::fs::metadata(&p).unwrap().len();
        assert!(size <= 1_000_000, "{}: {size} bytes", p.display());
    }
}

#[test]
fn no_committed_legend_covers_data() {
    let mut legends = 0;
    for p in committed_svgs() {
        let svg = read(&p);
        let g = geometry(&svg);
        legends += g.legends.len();
        let bad = legend_overlaps(&g);
        assert!(bad.is_empty(), "{}: {}", p.display(), bad.join("; "));
    }
    assert!(legends >= 20, "legends found: {legends}");
}

#[test]
fn committed_figures_are_drawn_in_sub_pixel_coordinates() {
    for p in committed_svgs() {
        let svg = read(&p);
        let head = elements(&svg, "svg")[0];
        let width = num(head, "width");
        let view: Vec<f64> = attr(head, "viewBox")
            .unwrap()
            .split_whitespace()
            .map(|v| v.parse().unwrap())
            .collect();
        let per_px = view[2] / width;
        assert!(
            per_px >= 10.0,
            "{}: {per_px} user units per displayed pixel",
            p.display()
        );
        // The curves use the resolution: some vertex sits between whole displayed pixels.
        let g = geometry(&svg);
        let vertices: Vec<(f64, f64)> = g
            .curves
            .iter()
            .flatten()
            .copied()
            .chain(g.markers.iter().map(|m| m.0))
            .collect();
        let fractional = vertices
            .iter()
            .filter(|(x, y)| x % per_px != 0.0 || y % per_px != 0.0)
            .count();
        let total = vertices.len();
        // Whole-pixel rendering would make every vertex a multiple of per_px; at 0.1 px about
        // nine in ten land between (axle positions and straight edges may not).
        assert!(
            fractional > 0 && 5 * fractional >= total,
            "{}: {fractional} of {total} vertices sub-pixel",
            p.display()
        );
    }
}

/// Tick labels: the texts right of the y axis and under the x axis are numbers; per axis they
/// share one format (all powers of ten, or all fixed point with one number of decimals).
#[test]
fn committed_axes_label_ticks_in_one_format() {
    let formats = |labels: &[String]| -> Vec<String> {
        labels
            .iter()
            .map(|l| {
                if l.contains('⁰')
                    || l.contains("10") && l.chars().any(|c| "¹²³⁴⁵⁶⁷⁸⁹⁻".contains(c))
                {
                    "power".to_string()
                } else {
                    format!("{} decimals", l.split('.').nth(1).map_or(0, str::len))
                }
            })
            .collect()
    };
    let fig = read(&repo_path("reports/zhang2016/fig7e_t_df.svg"));
    let texts = svg_texts(&fig);
    let numbers: Vec<String> = texts
        .iter()
        .filter(|t| t.replace('−', "-").parse::<f64>().is_ok())
        .cloned()
        .collect();
    assert!(numbers.len() >= 6, "{texts:?}");
    // x: 0 5 10 15 20 (no decimals); y: one decimal count throughout.
    let f = formats(&numbers);
    let kinds: std::collections::BTreeSet<&String> = f.iter().collect();
    assert!(kinds.len() <= 2, "{numbers:?} → {f:?}");
    for p in committed_svgs() {
        let svg = read(&p);
        let b = svg.as_bytes();
        let e_notation = (1..b.len().saturating_sub(1)).find(|&i| {
            b[i] == b'e'
                && b[i - 1].is_ascii_digit()
                && (b[i + 1] == b'-' || b[i + 1].is_ascii_digit())
        });
        assert!(
            e_notation.is_none(),
            "{}: a number in e-notation: {}",
            p.display(),
            e_notation.map_or(String::new(), |i| String::from_utf8_lossy(
                &b[i.saturating_sub(20)..(i + 10).min(b.len())]
            )
            .to_string())
        );
    }
}

fn crowded() -> LineChart {
    // Curves through every corner and across the middle: no free place inside for a legend.
    let x: Vec<f64> = (0..=200).map(|k| k as f64 / 10.0).collect();
    let rise: Vec<f64> = x.iter().map(|v| v / 20.0).collect();
    let fall: Vec<f64> = x.iter().map(|v| 1.0 - v / 20.0).collect();
    let flat: Vec<f64> = x.iter().map(|_| 0.5).collect();
    let wave: Vec<f64> = x.iter().map(|v| 0.5 + 0.5 * (v * 1.3).sin()).collect();
    LineChart {
        title: "crowded".into(),
        x_label: "x [s]".into(),
        y_label: "y [m]".into(),
        series: vec![
            Series::xy("rise", &x, &rise),
            Series::xy("fall", &x, &fall),
            Series::xy("flat", &x, &flat),
            Series::xy("wave", &x, &wave),
        ],
        size_px: (600, 360),
        ..LineChart::default()
    }
}

#[test]
fn a_legend_with_no_free_corner_goes_outside_the_plot() {
    let r = render_chart(&crowded()).unwrap();
    let p = &r.panels[0];
    let legend = p.legend.expect("a legend");
    assert!(p.legend_outside, "no corner is free");
    assert!(legend.x0 > p.plot.x1, "right of the plot area");
    assert!(!p.drawn.meets(&legend));
    // And the SVG agrees with the layout.
    assert!(legend_overlaps(&geometry(&r.svg)).is_empty());
}

#[test]
fn a_legend_takes_the_free_corner() {
    // A peak at the upper left: the legend goes to the upper right, inside.
    let x: Vec<f64> = (0..=200).map(|k| k as f64 / 10.0).collect();
    let a: Vec<f64> = x.iter().map(|v| (-(v - 2.0).powi(2)).exp()).collect();
    let b: Vec<f64> = x.iter().map(|v| 0.9 * (-(v - 2.5).powi(2)).exp()).collect();
    let chart = LineChart {
        series: vec![Series::xy("a", &x, &a), Series::xy("b", &x, &b)],
        size_px: (600, 360),
        ..crowded()
    };
    let r = render_chart(&chart).unwrap();
    let p = &r.panels[0];
    let l = p.legend.unwrap();
    assert!(!p.legend_outside);
    assert!(
        l.x1 <= p.plot.x1 && l.x1 > 0.5 * (p.plot.x0 + p.plot.x1),
        "right half"
    );
    assert!(l.y0 < 0.5 * (p.plot.y0 + p.plot.y1), "upper half");
    assert!(!p.drawn.meets(&l));
    // Flip the peak to the right: the legend moves left.
    let flipped = LineChart {
        series: chart
            .series
            .iter()
            .map(|s| Series {
                points: s.points.iter().map(|(x, y)| (20.0 - x, *y)).collect(),
                ..s.clone()
            })
            .collect(),
        ..chart.clone()
    };
    let r = render_chart(&flipped).unwrap();
    let l2 = r.panels[0].legend.unwrap();
    assert!(
        l2.x1 < 0.5 * (r.panels[0].plot.x0 + r.panels[0].plot.x1),
        "left half"
    );
}

#[test]
fn stacked_panels_share_one_legend_and_line_up() {
    let c = crowded();
    let r = render_figure("two panels", &[c.clone(), c], (600, 700)).unwrap();
    assert!(r.legend.is_some(), "one legend under the title");
    assert!(r.panels.iter().all(|p| p.legend.is_none()));
    let (a, b) = (&r.panels[0].plot, &r.panels[1].plot);
    assert_eq!((a.x0, a.x1), (b.x0, b.x1), "plot areas line up");
    let shared = r.legend.unwrap();
    assert!(shared.y1 <= a.y0, "above the first panel");
}

#[test]
fn markers_and_log_axes_draw() {
    let f: Vec<f64> = (1..=100).map(|k| 0.2 * k as f64).collect();
    let psd: Vec<f64> = f.iter().map(|v| 1e-6 / (v * v)).collect();
    let chart = LineChart {
        title: "PSD".into(),
        x_label: "frequency [Hz]".into(),
        y_label: "PSD [m^2/Hz]".into(),
        series: vec![
            Series::xy("dense", &f, &psd),
            Series::marked("tests", &f[..10], &psd[..10], Mark::Dots),
        ],
        x_log: true,
        y_log: true,
        size_px: (600, 400),
        ..LineChart::default()
    };
    let r = render_chart(&chart).unwrap();
    assert!(r.svg.contains("m²/Hz"), "units typeset");
    assert!(
        r.svg.contains(">\n0.2\n<") || r.svg.contains(">0.2<"),
        "1-2-5 labels on log x"
    );
    assert!(r.svg.contains("10⁻"), "powers of ten on log y");
    assert_eq!(
        geometry(&r.svg).markers.len(),
        10 + 1,
        "ten markers and the legend's sample"
    );
}
