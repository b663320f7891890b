//! The modes section of a report: the damping table per design, the side-by-side comparison of
//! designs, mode-shape diagrams and the pole-zero map, as Markdown, HTML and SVG.

use crate::channel::{Input, Output};
use std::fmt::Write;

use crate::analysis::modes::{describe_pitch_centre, DesignModes};
use crate::error::Result;
use crate::lti::{Realised, TransferFunction};
use crate::plot::mode_shape::mode_shapes_svg;
use crate::plot::pole_zero::{pole_zero_svg, PoleZeroSet};
use crate::report::html::escape;

/// The mode kinds in the order the comparison table lists them.
const KIND_ORDER: [&str; 6] = [
    "body_bounce",
    "body_pitch",
    "body",
    "front_wheel_hop",
    "rear_wheel_hop",
    "wheel_hop",
];

/// Rows of the per-design table: kind, f_n Hz, ω_n rad/s, f_d Hz, ζ, pitch centre.
pub fn mode_rows(dm: &DesignModes) -> Vec<[String; 6]> {
    dm.modes
        .iter()
        .map(|m| {
            [
                m.kind.clone(),
                format!("{:.4}", m.natural_freq_hz),
                format!("{:.3}", m.natural_freq_rad_s),
                format!("{:.4}", m.damped_freq_hz),
                format!("{:.4}", m.damping_ratio),
                m.pitch_centre
                    .as_ref()
                    .map_or_else(|| "-".to_string(), describe_pitch_centre),
            ]
        })
        .collect()
}

/// Side by side: one row per mode kind, one column per design, "f_n Hz (ζ)".
pub fn comparison_rows(all: &[DesignModes]) -> Vec<Vec<String>> {
    let mut rows = Vec::new();
    for kind in KIND_ORDER {
        // Rows by the dominant coordinate (like with like across designs); a mode whose phase
        // pattern names it differently says so in its cell.
        if !all
            .iter()
            .any(|d| d.modes.iter().any(|m| m.energy_kind == kind))
        {
            continue;
        }
        let mut row = vec![kind.to_string()];
        for d in all {
            let cells: Vec<String> = d
                .modes
                .iter()
                .filter(|m| m.energy_kind == kind)
                .map(|m| {
                    let named = if m.kind == m.energy_kind {
                        String::new()
                    } else {
                        format!(", {}", m.kind.replace('_', " "))
                    };
                    format!(
                        "{:.3} Hz (ζ {:.3}){named}",
                        m.natural_freq_hz, m.damping_ratio
                    )
                })
                .collect();
            row.push(if cells.is_empty() {
                "-".into()
            } else {
                cells.join("; ")
            });
        }
        rows.push(row);
    }
    rows
}

/// SVG files of the modes section: one mode-shape diagram per design and one pole-zero map.
pub fn modes_svgs(
    realised: &Realised,
    all: &[DesignModes],
    zero_channel: (&str, &str),
) -> Result<Vec<(String, String)>> {
    let model = realised.model;
    let mut out = Vec::new();
    for d in all {
        let title = format!(
            "Mode shapes, {} (real part, dominant coordinate = 1)",
            d.design
        );
        out.push((
            format!("modes_{}.svg", d.design),
            mode_shapes_svg(&title, &d.modes, model.axle_distances_m())?,
        ));
    }
    let mut sets = Vec::new();
    for d in all {
        let sys = realised.system(Some(&d.design))?;
        let tf = TransferFunction::of_channel(sys, Output(zero_channel.1), Input(zero_channel.0))?;
        sets.push(PoleZeroSet {
            label: d.design.clone(),
            poles: d
                .modes
                .iter()
                .flat_map(|m| {
                    [
                        m.eigenvalue,
                        crate::lti::ComplexValue {
                            re: m.eigenvalue.re,
                            im: -m.eigenvalue.im,
                        },
                    ]
                })
                .collect(),
            zeros: tf.zeros,
        });
    }
    let title = format!("Poles and zeros of {} / {}", zero_channel.1, zero_channel.0);
    out.push((
        "pole_zero_map.svg".to_string(),
        pole_zero_svg(&title, &sets)?,
    ));
    Ok(out)
}

/// The modes section in Markdown (tables, pitch centres, the diagrams by file name).
pub fn modes_markdown(all: &[DesignModes], svg_files: &[String]) -> String {
    let mut s = String::from("\n## Modes\n\n");
    let _ = writeln!(
        s,
        "Kinds by kinetic-energy share of each physical coordinate (x_g, φ, x_uf, x_ur weighted by M_g, J, m_uf, m_ur); \
         pitch centre = node of x_g + sφ along the body.\n"
    );
    let _ = write!(s, "| kind |");
    for d in all {
        let _ = write!(s, " {} |", d.design);
    }
    let _ = writeln!(s, "\n|---|{}", "---|".repeat(all.len()));
    for r in comparison_rows(all) {
        let _ = writeln!(s, "| {} |", r.join(" | "));
    }
    for d in all {
        let _ = writeln!(s, "\n### {}\n\n| kind | f_n [Hz] | ω_n [rad/s] | f_d [Hz] | ζ | pitch centre |\n|---|---|---|---|---|---|", d.design);
        for r in mode_rows(d) {
            let _ = writeln!(s, "| {} |", r.join(" | "));
        }
        let und: Vec<String> = d
            .undamped_modes
            .iter()
            .map(|u| format!("{:.4} Hz ({})", u.natural_freq_hz, u.kind))
            .collect();
        let _ = writeln!(s, "\nUndamped: {}.", und.join(", "));
    }
    s.push('\n');
    for f in svg_files {
        let _ = writeln!(s, "![{f}]({f})");
    }
    s
}

/// The modes section in HTML (the diagrams inline).
pub fn modes_html(all: &[DesignModes], svgs: &[(String, String)]) -> String {
    let mut h = String::from("<h2>Modes</h2>\n<p>Kinds by kinetic-energy share of each physical coordinate; pitch centre = node of x_g + sφ along the body.</p>\n<table>\n<tr><th>kind</th>");
    for d in all {
        let _ = write!(h, "<th>{}</th>", escape(&d.design));
    }
    h.push_str("</tr>\n");
    for r in comparison_rows(all) {
        h.push_str("<tr>");
        for c in &r {
            let _ = write!(h, "<td>{}</td>", escape(c));
        }
        h.push_str("</tr>\n");
    }
    h.push_str("</table>\n");
    for d in all {
        let _ = writeln!(h, "<h3>{}</h3>\n<table>\n<tr><th>kind</th><th>f_n [Hz]</th><th>ω_n [rad/s]</th><th>f_d [Hz]</th><th>ζ</th><th>pitch centre</th></tr>", escape(&d.design));
        for r in mode_rows(d) {
            h.push_str("<tr>");
            for c in &r {
                let _ = write!(h, "<td>{}</td>", escape(c));
            }
            h.push_str("</tr>\n");
        }
        h.push_str("</table>\n");
    }
    for (name, svg) in svgs {
        let _ = writeln!(h, "<figure id=\"{}\">\n{}\n</figure>", escape(name), svg);
    }
    h
}
