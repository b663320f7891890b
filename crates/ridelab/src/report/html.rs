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

const STYLE: &str = "body{font-family:sans-serif;max-width:1600px;margin:2em auto;padding:0 1em;color:#222;line-height:1.4}\n\
table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #ccc;padding:3px 9px;text-align:left;vertical-align:top}\n\
th{background:#f3f3f3}td.n{text-align:right;font-variant-numeric:tabular-nums;white-space:nowrap}\n\
.panels{display:grid;grid-template-columns:repeat(auto-fill,minmax(560px,1fr));gap:12px}figure{margin:1em 0}\n\
svg{max-width:100%;height:auto}body>figure svg{width:100%;max-width:1200px}\n\
nav.toc{background:#f7f7f7;border:1px solid #ddd;padding:.3em 1.2em;display:inline-block}nav.toc ul{margin:.3em 0}\n\
code{background:#f3f3f3;padding:0 3px}\n";

/// The page's one script (hover readouts, series toggles, axis zoom), inlined into every page
/// with a figure that carries its data (`plot::figure_data`). Without it the page is the same
/// static figures.
pub const INTERACTIVE_JS: &str = include_str!("interactive.js");

/// The finishing every page gets: an `id` on each `<h2>` and, on a page with three or more, a
/// table of contents after the title; table cells that hold a number (with or without a unit)
/// marked `class="n"` (right-aligned, tabular figures), every other cell read as text, left.
pub(crate) fn finish_page(page: &str) -> String {
    let page = number_cells(page);
    let mut out = String::with_capacity(page.len() + 2048);
    let mut toc = Vec::new();
    let mut used = std::collections::HashSet::new();
    let mut rest = page.as_str();
    while let Some(at) = rest.find("<h2>") {
        let Some(len) = rest[at..].find("</h2>") else {
            break;
        };
        let inner = &rest[at + 4..at + len];
        let text = strip_tags(inner);
        let base: String = text
            .to_lowercase()
            .chars()
            .map(|c| if c.is_ascii_alphanumeric() { c } else { '-' })
            .collect::<String>()
            .split('-')
            .filter(|p| !p.is_empty())
            .collect::<Vec<_>>()
            .join("-");
        let base = if base.is_empty() {
            "section".to_string()
        } else {
            base
        };
        let mut id = base.clone();
        let mut k = 2;
        while !used.insert(id.clone()) {
            id = format!("{base}-{k}");
            k += 1;
        }
        out.push_str(&rest[..at]);
        let _ = write!(out, "<h2 id=\"{id}\">{inner}</h2>");
        toc.push((id, inner.to_string()));
        rest = &rest[at + len + 5..];
    }
    out.push_str(rest);
    if out.contains("<metadata class=\"ridelab-data\">") {
        if let Some(at) = out.rfind("</body>") {
            out.insert_str(at, &format!("<script>\n{INTERACTIVE_JS}</script>\n"));
        }
    }
    if toc.len() < 3 {
        return out;
    }
    let mut nav = String::from(
        "<nav class=\"toc\" aria-label=\"Contents\">\n<strong>Contents</strong>\n<ul>\n",
    );
    for (id, inner) in &toc {
        let _ = writeln!(nav, "<li><a href=\"#{id}\">{}</a></li>", strip_tags(inner));
    }
    nav.push_str("</ul>\n</nav>\n");
    match out.find("</h1>") {
        Some(at) => {
            let after = at + 5 + out[at + 5..].find('\n').map_or(0, |n| n + 1);
            out.insert_str(after, &nav);
        }
        None => {
            if let Some(at) = out.find("<body>\n") {
                out.insert_str(at + 7, &nav);
            }
        }
    }
    out
}

/// `html` without its tags (the text of a heading; entities stay as they are).
fn strip_tags(html: &str) -> String {
    let mut out = String::with_capacity(html.len());
    let mut in_tag = false;
    for c in html.chars() {
        match c {
            '<' => in_tag = true,
            '>' => in_tag = false,
            c if !in_tag => out.push(c),
            _ => {}
        }
    }
    out
}

/// True for a cell that reads as a number: its first word is one (`1.174`, `−8.9 %`, `2.5e-6`,
/// `+22 %`), and at most three words follow (a unit, a qualifier).
fn is_number_cell(text: &str) -> bool {
    let t = text.trim().replace('\u{2212}', "-");
    let mut words = t.split_whitespace();
    let Some(first) = words.next() else {
        return false;
    };
    let first = first.trim_end_matches(['%', ',']);
    let first = first.strip_prefix('+').unwrap_or(first);
    first.parse::<f64>().is_ok_and(f64::is_finite) && words.count() <= 3
}

/// Every plain `<td>` whose text is a number gets `class="n"`.
fn number_cells(page: &str) -> String {
    let mut out = String::with_capacity(page.len() + 1024);
    let mut rest = page;
    while let Some(at) = rest.find("<td>") {
        out.push_str(&rest[..at]);
        let cell_end = rest[at..].find("</td>").map_or(rest.len(), |e| at + e);
        let text = strip_tags(&rest[at + 4..cell_end]);
        out.push_str(if is_number_cell(&text) {
            "<td class=\"n\">"
        } else {
            "<td>"
        });
        rest = &rest[at + 4..];
    }
    out.push_str(rest);
    out
}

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
    Ok(finish_page(&format!(
        "{}{body}</body>\n</html>\n",
        head(title)
    )))
}

/// A Markdown fragment (a section with tables) as HTML, raw HTML in it shown as text: for the
/// hand-built pages' sections that are written as Markdown for `summary.md`.
pub fn fragment_from_markdown(markdown: &str) -> String {
    use pulldown_cmark::{html, Event, Options, Parser};
    let events = Parser::new_ext(markdown, Options::ENABLE_TABLES).map(|ev| match ev {
        Event::Html(raw) | Event::InlineHtml(raw) => Event::Text(raw),
        ev => ev,
    });
    let mut out = String::new();
    html::push_html(&mut out, events);
    out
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
    finish_page(&h)
}

#[cfg(test)]
mod tests {
    use super::{finish_page, is_number_cell};

    #[test]
    fn numbers_are_right_aligned_and_text_is_not() {
        for n in [
            "1.174",
            "−8.9 %",
            "+22 %",
            "2.5e-6 m",
            "113.2 kg m",
            "0",
            "-3",
        ] {
            assert!(is_number_cell(n), "{n}");
        }
        for t in [
            "coupled",
            "the stiffer spring gives more tyre deflection than the softer one",
            "",
            "n/a",
            "1.2 Hz below the 1.5 Hz the paper gives",
        ] {
            assert!(!is_number_cell(t), "{t}");
        }
        let page = finish_page("<table><tr><td>design</td><td>1.5 Hz</td><td><code>x</code> is long text here too</td></tr></table>");
        assert!(
            page.contains("<td>design</td><td class=\"n\">1.5 Hz</td><td><code>x</code>"),
            "{page}"
        );
    }

    #[test]
    fn three_sections_get_a_table_of_contents_whose_links_land() {
        let page = finish_page("<body>\n<h1>T</h1>\n<h2>Findings</h2>\n<p>a</p>\n<h2>Peaks <code>&amp;</code> more</h2>\n<h2>Findings</h2>\n</body>");
        for id in ["findings", "peaks-amp-more", "findings-2"] {
            assert!(page.contains(&format!("<h2 id=\"{id}\">")), "{id}: {page}");
        }
        let links: Vec<&str> = page
            .split("href=\"#")
            .skip(1)
            .map(|s| s.split('"').next().unwrap())
            .collect();
        assert_eq!(links.len(), 3, "{page}");
        for l in &links {
            assert!(
                page.contains(&format!("<h2 id=\"{l}\">")),
                "{l} has no target: {page}"
            );
        }
        assert!(page.find("<nav").unwrap() > page.find("</h1>").unwrap());
        let two = finish_page("<h1>T</h1>\n<h2>A</h2>\n<h2>B</h2>\n");
        assert!(!two.contains("<nav"), "two sections need no contents");
    }
}
