//! The ride section of a report: RMS and comfort of every design on ISO 8608 roads A–D at
//! several speeds, and output PSD plots.

use std::fmt::Write;

use crate::analysis::ride::RideStudy;
use crate::error::Result;
use crate::plot::line_chart::{render_svg, LineChart, Series};
use crate::report::html::escape;

const HEADER: [&str; 9] = [
    "design",
    "road",
    "speed [m/s]",
    "a_wk body [m/s²]",
    "a_we pitch [rad/s²]",
    "a_v [m/s²]",
    "comfort (ISO 2631-1)",
    "front travel rms [mm]",
    "front tyre load rms [% static]",
];

/// The study's rows as table cells (design, class, speed, RMS values, comfort).
pub fn ride_rows(study: &RideStudy) -> Vec<[String; 9]> {
    study
        .rows
        .iter()
        .map(|r| {
            let c = r.result.comfort.as_ref();
            let mm = |o: &str| {
                r.result
                    .rms(o)
                    .map_or("inf".to_string(), |v| format!("{:.2}", 1e3 * v))
            };
            let load = r
                .result
                .outputs
                .iter()
                .find(|o| o.output == "front_tyre_load" || o.output == "tyre_load")
                .and_then(|o| o.rms_fraction_of_static_load)
                .map_or("inf".to_string(), |f| format!("{:.1}", 100.0 * f));
            [
                r.design.clone(),
                r.road_class.to_string(),
                format!("{}", r.speed_m_s),
                c.map_or("-".into(), |c| format!("{:.3}", c.body_accel_wk_rms_m_s2)),
                c.and_then(|c| c.pitch_accel_we_rms_rad_s2)
                    .map_or("-".into(), |p| format!("{p:.3}")),
                c.map_or("-".into(), |c| format!("{:.3}", c.combined_m_s2)),
                c.map_or("-".into(), |c| c.label.clone()),
                mm(if r.result.rms("front_travel").is_some() {
                    "front_travel"
                } else {
                    "travel"
                }),
                load,
            ]
        })
        .collect()
}

/// `psd_<output>.svg` for each PSD curve set.
pub fn ride_svgs(study: &RideStudy) -> Result<Vec<(String, String)>> {
    study
        .psd
        .iter()
        .map(|p| {
            let chart = LineChart {
                title: format!(
                    "PSD of {} on ISO 8608 class {} at {} m/s (one track)",
                    p.output, p.road_class, p.speed_m_s
                ),
                x_label: "frequency [Hz]".into(),
                y_label: format!("PSD [{}]", p.unit),
                series: p
                    .designs
                    .iter()
                    .map(|(d, v)| Series::xy(d.clone(), &p.freq_hz, v))
                    .collect(),
                x_log: true,
                y_log: true,
                note: Some(
                    "one-sided; rear wheel sees the front road delayed by wheelbase/speed".into(),
                ),
                size_px: (760, 460),
                ..Default::default()
            };
            Ok((format!("psd_{}.svg", p.output), render_svg(&chart)?))
        })
        .collect()
}

/// One sentence per design on class C at 20 m/s, relative to the first (coupled) design.
pub fn ride_findings(study: &RideStudy) -> Vec<String> {
    let pick: Vec<_> = study
        .rows
        .iter()
        .filter(|r| r.road_class == 'C' && r.speed_m_s == 20.0)
        .collect();
    let Some(base) = pick.first() else {
        return Vec::new();
    };
    let get = |r: &crate::analysis::ride::RideRow| {
        let c = r.result.comfort.as_ref();
        (
            c.map_or(f64::NAN, |c| c.combined_m_s2),
            c.and_then(|c| c.pitch_accel_we_rms_rad_s2)
                .unwrap_or(f64::NAN),
            r.result.rms("rear_travel").unwrap_or(f64::NAN),
        )
    };
    let (a0, p0, t0) = get(base);
    pick.iter()
        .map(|r| {
            let (a, p, t) = get(r);
            if std::ptr::eq(*r, *base) {
                format!(
                    "Class C at 20 m/s, one track: `{}` has a_v = {a:.3} m/s² ({}), We-weighted pitch {p:.3} rad/s², rear travel {:.1} mm RMS.",
                    r.design,
                    r.result.comfort.as_ref().map_or("-", |c| c.label.as_str()),
                    1e3 * t
                )
            } else {
                format!(
                    "`{}`: a_v {:+.1} %, weighted pitch {:+.1} %, rear travel {:+.1} % against `{}`.",
                    r.design,
                    100.0 * (a / a0 - 1.0),
                    100.0 * (p / p0 - 1.0),
                    100.0 * (t / t0 - 1.0),
                    base.design
                )
            }
        })
        .collect()
}

/// The ride section in Markdown.
pub fn ride_markdown(study: &RideStudy, svg_files: &[String]) -> String {
    let mut s = String::from("\n## Ride on ISO 8608 roads\n\n");
    let _ = writeln!(
        s,
        "One track (rear = front delayed by wheelbase/speed), w = 2, class geometric means; RMS by adaptive spectral \
         integration (relative tolerance {:.0e}). Comfort: ISO 2631-1 Wk at the body centre and We on pitch, \
         a_v = √(a_wk² + (0.4 m/rad · a_we)²); the factor and the comfort scale are from secondary sources, unverified.\n",
        crate::analysis::ride::STUDY_TOLERANCE
    );
    for f in ride_findings(study) {
        let _ = writeln!(s, "- {f}");
    }
    s.push('\n');
    let _ = writeln!(
        s,
        "| {} |\n|{}",
        HEADER.join(" | "),
        "---|".repeat(HEADER.len())
    );
    for r in ride_rows(study) {
        let _ = writeln!(s, "| {} |", r.join(" | "));
    }
    s.push('\n');
    for f in svg_files {
        let _ = writeln!(s, "![{f}]({f})");
    }
    s
}

/// The ride section in HTML.
pub fn ride_html(study: &RideStudy, svgs: &[(String, String)]) -> String {
    let mut h = String::from("<h2>Ride on ISO 8608 roads</h2>\n<p>One track (rear = front delayed by wheelbase/speed), w = 2; comfort by ISO 2631-1 (Wk body, We pitch; factors and scale unverified).</p>\n<table>\n<tr>");
    for c in HEADER {
        let _ = write!(h, "<th>{}</th>", escape(c));
    }
    h.push_str("</tr>\n");
    let findings: String = ride_findings(study)
        .iter()
        .map(|f| format!("<li>{}</li>", escape(f).replace('`', "")))
        .collect();
    h = h.replacen("<table>", &format!("<ul>{findings}</ul>\n<table>"), 1);
    for r in ride_rows(study) {
        h.push_str("<tr>");
        for c in &r {
            let _ = write!(h, "<td>{}</td>", escape(c));
        }
        h.push_str("</tr>\n");
    }
    h.push_str("</table>\n<div class=\"panels\">\n");
    for (name, svg) in svgs {
        let _ = writeln!(h, "<figure id=\"{}\">\n{}\n</figure>", escape(name), svg);
    }
    h.push_str("</div>\n");
    h
}
