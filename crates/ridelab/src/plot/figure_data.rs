//! The numbers behind a figure, written into its SVG as a `<metadata class="ridelab-data">`
//! element so that a page's script can read values on hover, hide a series and zoom an axis
//! from the data, not from the drawn coordinates. Drawing is `line_chart`'s; the page's script
//! is `report::interactive`.
//!
//! The JSON (version 1), all lengths in displayed px with y down:
//! `{"v":1,"size":[w,h],"panels":[{"plot":[x0,y0,x1,y1],"x":{"label","lo","hi","log"},
//! "y":{…},"series":[{"label","color":"#rrggbb","dash":[on,off]|null,"mark":"line"|"dots"|
//! "circles"|"crosses","x":F32,"y":F32,"of":n}]}]}`, where F32 is a base64 string of
//! little-endian IEEE single-precision values (7 significant digits, 5.3 characters a value,
//! half the weight of decimal text), and a panel whose series all share one abscissa carries it
//! once as the panel's `"xs"` (the series then have no `"x"`): `{"start","step","n"}` for a
//! uniform grid, else F32. Values are the chart's own, in the
//! axis' display unit; a series longer than [`MAX_POINTS`] keeps, per run of consecutive
//! samples, the first, the least, the greatest and the last (every extreme survives), and `of`
//! says how many samples it had. Report pages carry this; the SVG files a report writes do not
//! ([`without_data`]), which keeps them light.

use std::fmt::Write;

use crate::plot::line_chart::{LineChart, Mark, PanelLayout};
use crate::plot::units::typeset;

/// Significant digits of the plot geometry and axis ranges written as decimal text.
pub(crate) const DIGITS: usize = 6;
/// Samples a series keeps in the data at most.
pub(crate) const MAX_POINTS: usize = 600;

/// `v` to [`DIGITS`] significant digits, in the shorter of plain and exponent notation.
pub(crate) fn number(v: f64) -> String {
    if !v.is_finite() {
        return "null".into();
    }
    let r: f64 = format!("{v:.*e}", DIGITS - 1).parse().unwrap_or(v);
    let plain = format!("{r}");
    let exp = format!("{r:e}");
    if exp.len() < plain.len() {
        exp
    } else {
        plain
    }
}

/// A JSON string literal that is also safe as XML text (`<`, `>` and `&` as escapes).
fn string(s: &str) -> String {
    serde_json::to_string(s)
        .unwrap_or_else(|_| "\"\"".into())
        .replace('&', "\\u0026")
        .replace('<', "\\u003c")
        .replace('>', "\\u003e")
}

/// The indexes kept of `y`: all of them up to [`MAX_POINTS`]; else per bucket of consecutive
/// samples the first, least, greatest and last, in order.
pub(crate) fn kept(y: &[f64]) -> Vec<usize> {
    if y.len() <= MAX_POINTS {
        return (0..y.len()).collect();
    }
    let buckets = MAX_POINTS / 4;
    let mut out = Vec::with_capacity(MAX_POINTS);
    for b in 0..buckets {
        let (lo, hi) = (b * y.len() / buckets, (b + 1) * y.len() / buckets);
        if lo >= hi {
            continue;
        }
        let (mut min, mut max) = (lo, lo);
        for k in lo..hi {
            if y[k] < y[min] {
                min = k;
            }
            if y[k] > y[max] {
                max = k;
            }
        }
        let mut four = [lo, min, max, hi - 1];
        four.sort_unstable();
        for k in four {
            if out.last() != Some(&k) {
                out.push(k);
            }
        }
    }
    out
}

/// Standard base64 (RFC 4648, padded) of `bytes`.
fn base64(bytes: &[u8]) -> String {
    const ABC: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for c in bytes.chunks(3) {
        let n = (u32::from(c[0]) << 16)
            | (u32::from(*c.get(1).unwrap_or(&0)) << 8)
            | u32::from(*c.get(2).unwrap_or(&0));
        for k in 0..4 {
            if k <= c.len() {
                out.push(ABC[(n >> (18 - 6 * k) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

/// `values` as a JSON string of base64 little-endian f32.
fn f32s(values: impl Iterator<Item = f64>) -> String {
    let bytes: Vec<u8> = values.flat_map(|v| (v as f32).to_le_bytes()).collect();
    format!("\"{}\"", base64(&bytes))
}

/// A shared abscissa: `{"start","step","n"}` when it is a uniform grid (to single precision),
/// else its values.
fn abscissa(xs: &[f64]) -> String {
    if let [first, .., last] = xs {
        let step = (last - first) / (xs.len() - 1) as f64;
        let span = (last - first).abs();
        let uniform = span > 0.0
            && xs
                .iter()
                .enumerate()
                .all(|(k, x)| (x - (first + step * k as f64)).abs() <= 1e-7 * span);
        if uniform {
            return format!(
                "{{\"start\":{},\"step\":{},\"n\":{}}}",
                exact(*first),
                exact(step),
                xs.len()
            );
        }
    }
    f32s(xs.iter().copied())
}

/// `v` with every digit (Rust's shortest round-trip form).
fn exact(v: f64) -> String {
    if v.is_finite() {
        format!("{v:e}")
    } else {
        "null".into()
    }
}

/// The `<metadata>` element of `svg`, if any, removed (the SVG files a report writes).
pub(crate) fn without_data(svg: &str) -> String {
    const OPEN: &str = "<metadata class=\"ridelab-data\">";
    match (svg.find(OPEN), svg.find("</metadata>\n")) {
        (Some(a), Some(b)) if b > a => format!("{}{}", &svg[..a], &svg[b + 12..]),
        _ => svg.to_string(),
    }
}

fn axis(label: &str, (lo, hi): (f64, f64), log: bool) -> String {
    format!(
        "{{\"label\":{},\"lo\":{},\"hi\":{},\"log\":{log}}}",
        string(label),
        number(lo),
        number(hi)
    )
}

/// The `<metadata>` element for a figure of `charts` drawn as `panels` at `size_px`.
pub(crate) fn figure_data(
    size_px: (u32, u32),
    charts: &[LineChart],
    panels: &[PanelLayout],
    styles: &[Vec<SeriesStyle>],
) -> String {
    let mut j = format!(
        "{{\"v\":1,\"size\":[{},{}],\"panels\":[",
        size_px.0, size_px.1
    );
    for (p, ((chart, layout), styles)) in charts.iter().zip(panels).zip(styles).enumerate() {
        if p > 0 {
            j.push(',');
        }
        let r = &layout.plot;
        let _ = write!(
            j,
            "{{\"plot\":[{},{},{},{}],\"x\":{},\"y\":{}",
            number(r.x0),
            number(r.y0),
            number(r.x1),
            number(r.y1),
            // the labels as the figure draws them (`m/s²`, not `m/s^2`)
            axis(&typeset(&chart.x_label), layout.x_range, chart.x_log),
            axis(&typeset(&chart.y_label), layout.y_range, chart.y_log),
        );
        // one abscissa for the panel when every series has the same (a frequency grid, a run)
        let keeps: Vec<Vec<usize>> = chart
            .series
            .iter()
            .map(|s| kept(&s.points.iter().map(|q| q.1).collect::<Vec<_>>()))
            .collect();
        let shared = chart.series.len() > 1
            && chart.series.iter().zip(&keeps).all(|(s, k)| {
                k.len() == keeps[0].len()
                    && k.iter()
                        .zip(&keeps[0])
                        .all(|(&a, &b)| s.points[a].0 == chart.series[0].points[b].0)
            });
        if shared {
            let xs: Vec<f64> = keeps[0]
                .iter()
                .map(|&k| chart.series[0].points[k].0)
                .collect();
            let _ = write!(j, ",\"xs\":{}", abscissa(&xs));
        }
        j.push_str(",\"series\":[");
        for (i, ((s, st), keep)) in chart.series.iter().zip(styles).zip(&keeps).enumerate() {
            if i > 0 {
                j.push(',');
            }
            let mark = match s.mark {
                Mark::Line => "line",
                Mark::Dots => "dots",
                Mark::Circles => "circles",
                Mark::Crosses => "crosses",
            };
            let dash = st.dash.map_or("null".into(), |(a, b)| {
                format!("[{},{}]", number(a), number(b))
            });
            let x = if shared {
                String::new()
            } else {
                format!(",\"x\":{}", f32s(keep.iter().map(|&k| s.points[k].0)))
            };
            let _ = write!(
                j,
                "{{\"label\":{},\"color\":\"{}\",\"dash\":{dash},\"mark\":\"{mark}\"{x},\"y\":{},\"of\":{}}}",
                string(&typeset(&s.label)),
                st.color,
                f32s(keep.iter().map(|&k| s.points[k].1)),
                s.points.len()
            );
        }
        j.push_str("]}");
    }
    j.push_str("]}");
    format!("<metadata class=\"ridelab-data\">{j}</metadata>\n")
}

/// How a series was drawn, as the page's script redraws it.
#[derive(Debug, Clone)]
pub(crate) struct SeriesStyle {
    /// `#rrggbb`.
    pub(crate) color: String,
    /// (on, off) px, `None` solid.
    pub(crate) dash: Option<(f64, f64)>,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_keep_six_digits_and_no_noise() {
        assert_eq!(number(119.99999999999999), "120");
        assert_eq!(number(0.0012345678), "0.00123457");
        assert_eq!(number(1.234567e-12), "1.23457e-12");
        assert_eq!(number(-3.0), "-3");
        assert_eq!(number(f64::NAN), "null");
        for v in [1.0e-300, 3.3e7, -0.1, 12345.678] {
            let back: f64 = number(v).parse().unwrap();
            assert!(((back - v) / v).abs() <= 5e-6, "{v} -> {back}");
        }
    }

    #[test]
    fn long_series_keep_every_extreme_in_order() {
        let y: Vec<f64> = (0..10_000)
            .map(|k| (k as f64 * 0.01).sin() + if k == 4321 { 5.0 } else { 0.0 })
            .collect();
        let k = kept(&y);
        assert!(k.len() <= MAX_POINTS, "{}", k.len());
        assert!(k.windows(2).all(|w| w[0] < w[1]));
        assert!(k.contains(&4321) && k.contains(&0) && k.contains(&9999));
        // every bucket's minimum is kept: the kept data's min equals the data's
        let min = y.iter().copied().fold(f64::INFINITY, f64::min);
        assert!(k.iter().any(|&i| y[i] == min));
        assert_eq!(kept(&y[..100]).len(), 100);
    }

    #[test]
    fn base64_is_rfc_4648() {
        assert_eq!(base64(b""), "");
        assert_eq!(base64(b"f"), "Zg==");
        assert_eq!(base64(b"fo"), "Zm8=");
        assert_eq!(base64(b"foo"), "Zm9v");
        assert_eq!(base64(b"foobar"), "Zm9vYmFy");
        assert_eq!(f32s([1.0f64].into_iter()), "\"AACAPw==\"");
    }

    /// base64 → f32s, written apart from the encoder (a lookup by position in the alphabet).
    fn decode(b64: &str) -> Vec<f32> {
        const ABC: &str = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
        let mut bits: Vec<u8> = Vec::new();
        let mut acc = 0u32;
        let mut n = 0;
        for c in b64.chars().filter(|c| *c != '=') {
            acc = (acc << 6) | ABC.find(c).unwrap() as u32;
            n += 6;
            if n >= 8 {
                n -= 8;
                bits.push((acc >> n) as u8);
                acc &= (1 << n) - 1;
            }
        }
        bits.chunks(4)
            .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
            .collect()
    }

    #[test]
    fn a_rendered_figure_carries_its_numbers_and_where_they_are_drawn() {
        use crate::plot::line_chart::{render_chart, Series};
        let x: Vec<f64> = (0..50).map(|k| 0.4 * k as f64).collect();
        let y: Vec<f64> = x.iter().map(|v| (v * 0.7).sin() * 1e-3).collect();
        let z: Vec<f64> = x.iter().map(|v| v.cos()).collect();
        let chart = LineChart {
            title: "t".into(),
            x_label: "frequency [Hz]".into(),
            y_label: "a [m/s^2]".into(),
            series: vec![Series::xy("a", &x, &y), Series::xy("b", &x, &z)],
            size_px: (600, 400),
            ..Default::default()
        };
        let r = render_chart(&chart).unwrap();
        let open = "<metadata class=\"ridelab-data\">";
        let a = r.svg.find(open).unwrap() + open.len();
        let b = r.svg.find("</metadata>").unwrap();
        let j: serde_json::Value = serde_json::from_str(&r.svg[a..b]).unwrap();
        let p = &j["panels"][0];
        assert_eq!(p["y"]["label"], "a [m/s²]", "the label as drawn");
        let plot: Vec<f64> = p["plot"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        let l = &r.panels[0].plot;
        assert_eq!(plot, vec![l.x0, l.y0, l.x1, l.y1]);
        // a uniform grid shared by both series: start, step, n
        assert_eq!(p["xs"]["n"], 50);
        assert!((p["xs"]["step"].as_f64().unwrap() - 0.4).abs() < 1e-12);
        for (k, want) in [(0, &y), (1, &z)] {
            let got = decode(p["series"][k]["y"].as_str().unwrap());
            assert_eq!(got.len(), want.len());
            for (g, w) in got.iter().zip(want.iter()) {
                assert_eq!(*g, *w as f32);
            }
        }
        // the files a report writes do not carry it
        assert!(!without_data(&r.svg).contains("ridelab-data"));
        assert!(
            without_data(&r.svg).ends_with("</svg>\n") || without_data(&r.svg).ends_with("</svg>")
        );
    }

    #[test]
    fn labels_cannot_close_the_element() {
        let s = string("a</metadata><script>alert(1)</script>&");
        assert!(
            !s.contains('<') && !s.contains('>') && !s.contains('&'),
            "{s}"
        );
        let back: String = serde_json::from_str(&s).unwrap();
        assert_eq!(back, "a</metadata><script>alert(1)</script>&");
    }
}
