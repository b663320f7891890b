//! Model-provided text (names, sources, assumption keys and values) on its way into a report's
//! Markdown and pages: it stays text. Markdown gets it with every mark escaped; the page
//! renderer (`report::html`) also shows any raw HTML as text and drops links whose scheme could
//! run code, so a hostile model file cannot put a script or a `javascript:` link into a page.

/// `s` as literal Markdown text: every ASCII punctuation mark that Markdown reads is
/// backslash-escaped, and line breaks and other control characters become spaces (a name
/// cannot start a new block).
pub fn md_text(s: &str) -> String {
    let mut out = String::with_capacity(s.len() + 8);
    for c in s.chars() {
        match c {
            // '(' and ')' need no escape: a link needs the '[' ... ']' before them
            '\\' | '`' | '*' | '_' | '[' | ']' | '<' | '>' | '!' | '|' | '&' | '#' | '~' => {
                out.push('\\');
                out.push(c);
            }
            c if c.is_control() => out.push(' '),
            c => out.push(c),
        }
    }
    out
}

/// `s` as inline code when it can be one (no backtick, no line break), else as escaped text.
pub fn md_code(s: &str) -> String {
    if s.contains('`') || s.chars().any(char::is_control) {
        md_text(s)
    } else {
        format!("`{s}`")
    }
}

/// Whether a link target is safe to keep in a page: relative (no scheme), a fragment, or
/// http, https or mailto. Browsers ignore ASCII whitespace and control characters inside a
/// scheme (`java\tscript:`), so they are ignored here too.
pub(crate) fn is_safe_link(dest: &str) -> bool {
    let d: String = dest
        .chars()
        .filter(|c| !(c.is_ascii_whitespace() || c.is_control()))
        .collect::<String>()
        .to_ascii_lowercase();
    let scheme_end = d.find(':');
    let path_start = d.find(['/', '?', '#']);
    match scheme_end {
        None => true,
        Some(i) if path_start.is_some_and(|p| p < i) => true,
        Some(i) => matches!(&d[..i], "http" | "https" | "mailto"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn markdown_marks_are_escaped_and_lines_joined() {
        assert_eq!(
            md_text("a <b> [c](d) `e`\nf"),
            "a \\<b\\> \\[c\\](d) \\`e\\` f"
        );
        assert_eq!(md_text("Zhang et al. 2016"), "Zhang et al. 2016");
        assert_eq!(md_code("k_s"), "`k_s`");
        assert_eq!(md_code("a`b"), "a\\`b");
    }

    #[test]
    fn only_harmless_link_schemes_pass() {
        for ok in [
            "fig.svg",
            "#modes",
            "https://doi.org/10.1/x",
            "http://a",
            "mailto:a@b",
            "dir/a:b",
        ] {
            assert!(is_safe_link(ok), "{ok}");
        }
        for bad in [
            "javascript:alert(3)",
            "JavaScript:alert(3)",
            " java\tscript:alert(1)",
            "data:text/html,<script>",
            "vbscript:x",
            "file:///etc/passwd",
        ] {
            assert!(!is_safe_link(bad), "{bad}");
        }
    }
}
