//! The workspace's shape, checked: the library speaks its own parameter names (no command-line
//! flag in a message), reads no environment variable and imports neither the command line nor
//! the studies; the crates' manifests keep the arrows one way.

use std::path::{Path, PathBuf};

use crate::common::repo_path;

/// Every `.rs` file under `dir`.
fn rust_files(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    for entry in std::fs::read_dir(dir).unwrap() {
        let p = entry.unwrap().path();
        if p.is_dir() {
            out.extend(rust_files(&p));
        } else if p.extension().is_some_and(|e| e == "rs") {
            out.push(p);
        }
    }
    out.sort();
    out
}

/// The file's lines that run outside tests: comments and the `#[cfg(test)]` module (written
/// last in a file, as everywhere here) left out.
fn code_lines(path: &Path) -> Vec<(usize, String)> {
    let text = std::fs::read_to_string(path).unwrap();
    text.lines()
        .enumerate()
        .take_while(|(_, l)| l.trim() != "#[cfg(test)]")
        .filter(|(_, l)| !l.trim_start().starts_with("//"))
        .map(|(i, l)| (i + 1, l.to_string()))
        .collect()
}

/// A string literal on the line holds `--` followed by a letter (a flag's spelling).
fn names_a_flag(line: &str) -> bool {
    let mut in_string = false;
    let b = line.as_bytes();
    for i in 0..b.len() {
        match b[i] {
            b'"' if i == 0 || b[i - 1] != b'\\' => in_string = !in_string,
            b'-' if in_string
                && b.get(i + 1) == Some(&b'-')
                && b.get(i + 2).is_some_and(u8::is_ascii_lowercase) =>
            {
                return true
            }
            _ => {}
        }
    }
    false
}

#[test]
fn no_library_message_names_a_command_line_flag() {
    let mut found = Vec::new();
    for file in rust_files(&repo_path("crates/ridelab/src")) {
        for (n, line) in code_lines(&file) {
            if names_a_flag(&line) {
                found.push(format!("{}:{n}: {}", file.display(), line.trim()));
            }
        }
    }
    assert!(
        found.is_empty(),
        "library messages name command-line flags (name the library's parameter, in backticks, \
         and let the CLI map it):\n{}",
        found.join("\n")
    );
}

#[test]
fn the_flag_detector_sees_flags_in_strings_only() {
    assert!(names_a_flag(r#"Error::argument("--dt-s", v, "x")"#));
    assert!(names_a_flag(r#"format!("use rms --method spectral")"#));
    assert!(!names_a_flag(r#"let x = a--b; // --dt-s"#));
    assert!(!names_a_flag(r#"Error::argument("dt_s", v, "x")"#));
}

#[test]
fn the_library_reads_no_environment_and_imports_neither_cli_nor_studies() {
    let mut found = Vec::new();
    for file in rust_files(&repo_path("crates/ridelab/src")) {
        for (n, line) in code_lines(&file) {
            if [
                "std::env::var",
                "env::var(",
                "env::vars(",
                "ridelab_studies",
                "crate::cli",
            ]
            .iter()
            .any(|p| line.contains(p))
            {
                found.push(format!("{}:{n}: {}", file.display(), line.trim()));
            }
        }
    }
    assert!(found.is_empty(), "{}", found.join("\n"));
}

#[test]
fn the_crates_arrows_run_one_way() {
    let deps = |manifest: &str| -> Vec<String> {
        let text = std::fs::read_to_string(repo_path(manifest)).unwrap();
        text.lines()
            .filter(|l| l.contains("{ path = "))
            .map(|l| l.split('=').next().unwrap().trim().to_string())
            .collect()
    };
    assert_eq!(deps("crates/ridelab/Cargo.toml"), Vec::<String>::new());
    assert_eq!(deps("crates/ridelab-studies/Cargo.toml"), ["ridelab"]);
    assert_eq!(deps("python/Cargo.toml"), ["ridelab"]);
    assert_eq!(deps("Cargo.toml"), ["ridelab", "ridelab-studies"]);
}

/// The library's public items, one line each (`module: declaration's first line`), in file
/// order: what a downstream crate can name. Lines inside `#[cfg(test)]` modules and private or
/// `pub(crate)` items are not API. A `pub` item of a private module is listed too (it may be
/// re-exported, as `lti::FrequencyGrid` is): the list errs towards showing a change.
fn public_api() -> String {
    let root = repo_path("crates/ridelab/src");
    let mut out = String::new();
    for file in rust_files(&root) {
        let rel = file.strip_prefix(&root).unwrap().with_extension("");
        let mut module: Vec<String> = rel
            .iter()
            .map(|c| c.to_string_lossy().into_owned())
            .collect();
        if matches!(module.last().map(String::as_str), Some("mod" | "lib")) {
            module.pop();
        }
        let module = if module.is_empty() {
            "ridelab".to_string()
        } else {
            format!("ridelab::{}", module.join("::"))
        };
        for (_, line) in code_lines(&file) {
            let t = line.trim();
            if t.starts_with("pub ") && !t.starts_with("pub(") {
                let decl = t.trim_end_matches('{').trim_end();
                out.push_str(&format!("{module}: {decl}\n"));
            }
        }
    }
    out
}

#[test]
fn the_public_api_is_the_committed_list() {
    let now = public_api();
    let path = repo_path("crates/ridelab/api.txt");
    if std::env::var_os("RIDELAB_BLESS_API").is_some() {
        std::fs::write(&path, &now).unwrap();
    }
    let committed = std::fs::read_to_string(&path).unwrap_or_default();
    if committed != now {
        let added: Vec<&str> = now
            .lines()
            .filter(|l| !committed.lines().any(|c| c == *l))
            .collect();
        let removed: Vec<&str> = committed
            .lines()
            .filter(|l| !now.lines().any(|c| c == *l))
            .collect();
        panic!(
            "the library's public API changed; if that is intended, run \
             `RIDELAB_BLESS_API=1 cargo test -p ridelab-cli --test it architecture` and commit \
             crates/ridelab/api.txt\nadded:\n  {}\nremoved:\n  {}",
            added.join("\n  "),
            removed.join("\n  ")
        );
    }
}
