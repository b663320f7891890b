//! Model-provided text stays text: hostile model files (`tests/cases/hostile/`, whose name,
//! source and assumptions carry `<script>`, event handlers, `javascript:` links, Markdown images
//! and terminal escapes) give report pages made only of the elements ridelab writes, with no
//! event-handler attribute and no link of an unsafe scheme; messages that echo such text stay on
//! one line without control characters. The same pages in a real browser: `.ci/browser_check.py`.

use crate::common;

use std::process::Command;

use common::*;

/// Every element a report page may hold (the page's own and the SVG figures').
const ALLOWED: &[&str] = &[
    "html", "head", "meta", "title", "style", "body", "h1", "h2", "h3", "h4", "p", "ul", "ol",
    "li", "table", "thead", "tbody", "tr", "th", "td", "code", "strong", "em", "b", "div",
    "figure", "pre", "svg", "g", "path", "text", "tspan", "line", "rect", "polyline", "polygon",
    "circle", "defs", "clipPath", "a", "nav", "metadata",
];

/// `html` without ridelab's own page script (the one `<script>` a page may hold: exactly
/// `report::html::INTERACTIVE_JS`); any other script stays in and is a problem.
fn without_own_script(html: &str) -> String {
    let own = format!(
        "<script>\n{}</script>\n",
        ridelab::report::html::INTERACTIVE_JS
    );
    html.replacen(&own, "", 1)
}

fn tags(html: &str) -> Vec<String> {
    html.match_indices('<')
        .filter_map(|(i, _)| {
            let name: String = html[i + 1..]
                .chars()
                .take_while(|c| c.is_ascii_alphanumeric())
                .collect();
            (!name.is_empty()).then_some(name)
        })
        .collect()
}

/// Problems with a page: foreign elements, event handlers, unsafe links.
fn page_problems(html: &str) -> Vec<String> {
    let page = without_own_script(html);
    let html = page.as_str();
    let mut bad = Vec::new();
    for t in tags(html) {
        if !ALLOWED.contains(&t.as_str()) {
            bad.push(format!("element <{t}>"));
        }
    }
    // inside tags only: an attribute named on... (text may say "onerror=" harmlessly)
    let mut rest = html;
    while let Some(i) = rest.find('<') {
        let end = rest[i..].find('>').map_or(rest.len(), |e| i + e);
        let tag = rest[i..end].to_ascii_lowercase();
        for (j, _) in tag.match_indices(" on") {
            let attr: String = tag[j + 1..]
                .chars()
                .take_while(|c| c.is_ascii_alphanumeric())
                .collect();
            if tag[j + 1 + attr.len()..].trim_start().starts_with('=') {
                bad.push(format!("attribute {attr} in {tag}"));
            }
        }
        for (j, _) in tag.match_indices("href=") {
            let v = tag[j + 5..].trim_start_matches(['"', '\'']);
            if !(v.starts_with('#') || v.starts_with("http")) {
                bad.push(format!("link {tag}"));
            }
        }
        rest = &rest[end.min(rest.len())..];
        if rest.is_empty() {
            break;
        }
        rest = &rest[1..];
    }
    bad
}

#[test]
fn the_page_check_finds_what_it_looks_for() {
    assert!(page_problems("<p>a &lt;script&gt; onerror=x</p>").is_empty());
    assert_eq!(page_problems("<p><script>x</script></p>").len(), 1);
    assert_eq!(
        page_problems("<p><img src=x onerror=alert(1)></p>").len(),
        2
    );
    assert_eq!(
        page_problems("<a href=\"javascript:alert(3)\">c</a>").len(),
        1
    );
}

#[test]
fn hostile_model_text_stays_text_in_every_report_page() {
    let dir = scratch_dir("untrusted-report");
    for (model, extra, files) in [
        ("tests/cases/hostile/full_car_xss.json", None, 4),
        ("tests/cases/hostile/half_car_xss.json", None, 8),
        // the coupling study of a half car has pages and panels of its own
        (
            "tests/cases/hostile/half_car_xss.json",
            Some("--coupling-study"),
            18,
        ),
    ] {
        let out = dir.join(format!(
            "{}{}",
            model.rsplit('/').next().unwrap(),
            extra.unwrap_or("")
        ));
        let o = Command::new(bin())
            .args(["report", "--model", model, "--out", out.to_str().unwrap()])
            .args(extra)
            .current_dir(repo_path(""))
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(o.status.success(), "{model}: {err}");
        assert!(
            !err.contains('\u{1b}') && !o.stdout.contains(&0x1b),
            "{model}: a terminal escape reached the terminal: {err}"
        );
        let mut seen = 0;
        for e in std::fs::read_dir(&out).unwrap() {
            let p = e.unwrap().path();
            let ext = p.extension().map(|e| e.to_string_lossy().into_owned());
            let text = std::fs::read_to_string(&p).unwrap_or_default();
            match ext.as_deref() {
                Some("html") | Some("svg") => {
                    let bad = page_problems(&text);
                    assert!(bad.is_empty(), "{}: {bad:?}", p.display());
                    seen += 1;
                }
                Some("md") => {
                    // Markdown viewers render raw HTML: none may come from the model
                    for t in ["<script", "<img", "<iframe", "](javascript:", "<a "] {
                        for (i, _) in text.match_indices(t) {
                            assert!(text[..i].ends_with('\\'), "{}: {t} unescaped", p.display());
                        }
                    }
                    seen += 1;
                }
                _ => {}
            }
        }
        assert!(seen >= files, "{model}: {seen} pages checked");
        let index = std::fs::read_to_string(out.join("index.html")).unwrap();
        assert!(
            index.contains("&lt;script&gt;alert(&quot;xss&quot;)&lt;/script&gt;"),
            "{model}: the name is shown, as text"
        );
    }
}

#[test]
fn echoed_names_stay_on_one_line_without_control_characters() {
    for args in [
        vec!["freqresp", "--freq-hz", "1", "--output", "a\nb\u{1b}[2J"],
        vec!["check", "--model", "no\nsuch\u{1b}[31m.json"],
    ] {
        let o = Command::new(bin())
            .args(&args)
            .current_dir(repo_path(""))
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
        assert!(
            !err.chars().any(|c| c.is_control() && c != '\n'),
            "{args:?}: {err:?}"
        );
    }
}
