//! `index.html`: one self-contained page (inline CSS and SVG, no external files): the coupling
//! report's findings, tables and panels, or any report's `summary.md` rendered with its figures
//! inlined ([`page_from_markdown`]).

use std::fmt::Write;

use crate::analysis::coupling::DesignComparison;
use crate::model::Model;
use crate::plot::transmissibility::Panel;
use crate::report::summary::{findings, peak_rows};

/// Escapes text for HTML element content and attribute values.
pub fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            _ => out.push(c),
        }
    }
    out
}

/// The two inline marks the findings use: `code` and **bold**.
fn inline_markdown(s: &str) -> String {
    let mut out = String::new();
    for (i, part) in escape(s).split('`').enumerate() {
        if i % 2 == 1 {
            let _ = write!(out, "<code>{part}</code>");
        } else {
            for (j, p) in part.split("**").enumerate() {
                if j % 2 == 1 {
                    let _ = write!(out, "<strong>{p}</strong>");
                } else {
                    out.push_str(p);
                }
            }
        }
    }
    out
}

const STYLE: &str = "body{font-family:sans-serif;max-width:1600px;margin:2em auto;padding:0 1em;color:#222}\n\
table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #ccc;padding:3px 9px;text-align:right}\n\
th{background:#f3f3f3}td:first-child,th:first-child{text-align:left}\n\
.panels{display:grid;grid-template-columns:repeat(auto-fill,minmax(560px,1fr));gap:12px}figure{margin:0}svg{max-width:100%;height:auto}\n\
code{background:#f3f3f3;padding:0 3px}\n";

fn head(title: &str) -> String {
    format!(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>{}</title>\n<style>\n{STYLE}</style>\n</head>\n<body>\n",
        escape(title)
    )
}

/// A self-contained page from a report's Markdown: its tables as tables, and every image that
/// names one of `files` (an `.svg`) replaced by that SVG inline, so the page needs nothing else.
/// An image naming no file is refused (a page with a hole in it is not written). Raw HTML in
/// the Markdown is shown as text and a link whose scheme could run code (`javascript:`,
/// `data:` ...) is kept as its text only: the Markdown carries model-provided text.
pub fn page_from_markdown(
    title: &str,
    markdown: &str,
    files: &[(String, Vec<u8>)],
) -> crate::error::Result<String> {
    use pulldown_cmark::{html, Event, Options, Parser, Tag, TagEnd};
    let mut events = Vec::new();
    let mut in_image = false;
    let mut in_unsafe_link = false;
    for ev in Parser::new_ext(markdown, Options::ENABLE_TABLES) {
        match ev {
            Event::Html(raw) | Event::InlineHtml(raw) => events.push(Event::Text(raw)),
            Event::Start(Tag::Link { ref dest_url, .. })
                if !crate::report::untrusted::is_safe_link(dest_url) =>
            {
                in_unsafe_link = true;
            }
            Event::End(TagEnd::Link) if in_unsafe_link => in_unsafe_link = false,
            Event::Start(Tag::Image { dest_url, .. }) => {
                let svg = files
                    .iter()
                    .find(|(n, _)| *n == *dest_url)
                    .map(|(_, b)| String::from_utf8_lossy(b).into_owned())
                    .ok_or_else(|| {
                        crate::error::Error::Numerical(format!(
                            "{title}: the page shows {dest_url}, which the report does not write"
                        ))
                    })?;
                events.push(Event::Html(
                    format!("<figure id=\"{}\">\n{svg}\n</figure>\n", escape(&dest_url)).into(),
                ));
                in_image = true;
            }
            Event::End(TagEnd::Image) => in_image = false,
            _ if in_image => {} // the alt text: the figure carries its own title
            ev => events.push(ev),
        }
    }
    let mut body = String::new();
    html::push_html(&mut body, events.into_iter());
    Ok(format!("{}{body}</body>\n</html>\n", head(title)))
}

/// The page; `modes_section` is ready-made HTML from `report::modes`; `paper` when the model is
/// the paper's own car (as in [`summary_markdown`](crate::report::summary::summary_markdown)).
pub fn index_html(
    model: &Model,
    cmp: &DesignComparison,
    panels: &[Panel],
    modes_section: &str,
    paper: bool,
) -> String {
    let m = &cmp.metrics;
    let mut h = String::new();
    let title = format!("ridelab: coupled vs decoupled half car, {}", model.name);
    h.push_str(&head(&title));
    let _ = writeln!(h, "<h1>{}</h1>", escape(&title));
    if let Some(src) = &model.source {
        let _ = writeln!(h, "<p>Source: {}</p>", escape(src));
    }
    let _ = writeln!(
        h,
        "<p>Front tyre excited harmonically, rear road still, {}–{} Hz on {} points.</p>\n<h2>Findings</h2>\n<ul>",
        cmp.freq_hz.first().copied().unwrap_or(0.0),
        cmp.freq_hz.last().copied().unwrap_or(0.0),
        cmp.freq_hz.len()
    );
    for f in findings(cmp, paper) {
        let _ = writeln!(h, "<li>{}</li>", inline_markdown(&f));
    }
    let _ = writeln!(
        h,
        "</ul>\n<h2>Coupling metrics</h2>\n<table>\n<tr><th>quantity</th><th>value</th></tr>"
    );
    for (k, v) in [
        (
            "coupling coefficient K_c",
            format!("{:.4} kg m", m.coupling_coefficient),
        ),
        (
            "dynamic index J/(M_g a b)",
            format!("{:.4}", m.dynamic_index),
        ),
        ("wheelbase", format!("{:.3} m", m.wheelbase_m)),
        (
            "m_sf, m_sr (eq. 18)",
            format!(
                "{:.2} kg, {:.2} kg",
                m.equivalent_sprung_mass_front_kg, m.equivalent_sprung_mass_rear_kg
            ),
        ),
        (
            "dual-damper gain g",
            format!("{:.4} kg m", m.dual_damper_gain_kg_m),
        ),
    ] {
        let _ = writeln!(h, "<tr><td>{}</td><td>{}</td></tr>", escape(k), escape(&v));
    }
    let _ = writeln!(
        h,
        "</table>\n<h2>Peaks over the band</h2>\n<table>\n<tr><th>design</th><th>index</th><th>peak</th><th>unit</th><th>at [Hz]</th></tr>"
    );
    for r in peak_rows(cmp) {
        let _ = write!(h, "<tr>");
        for c in &r {
            let _ = write!(h, "<td>{}</td>", escape(c));
        }
        let _ = writeln!(h, "</tr>");
    }
    let _ = writeln!(
        h,
        "</table>\n<h2>{}</h2>\n<div class=\"panels\">",
        if paper {
            "Fig. 7 panels"
        } else {
            "Transmissibility and pitch panels"
        }
    );
    for p in panels {
        let _ = writeln!(
            h,
            "<figure id=\"{}\">\n{}\n</figure>",
            escape(&p.file_stem),
            p.svg
        );
    }
    let _ = writeln!(h, "</div>\n{modes_section}</body>\n</html>");
    h
}
