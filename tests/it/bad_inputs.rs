//! The bad-input corpus (`tests/bad_inputs/`): every rule of the model format broken once and
//! every CLI option given a wrong value. Each must exit 2 with a message that names the file,
//! the field or option, the value and the rule — and must not panic or write anything.

use crate::common;

use std::process::Command;

use common::*;
use serde_json::Value;

fn run(args: &[String]) -> (Option<i32>, String) {
    let out = Command::new(bin())
        .args(args)
        .current_dir(repo_path(""))
        .output()
        .unwrap();
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn every_bad_model_file_is_refused_with_a_one_line_message() {
    let cases: Vec<Value> = serde_json::from_str(
        &std::fs::read_to_string(repo_path("tests/bad_inputs/models.json")).unwrap(),
    )
    .unwrap();
    let files = std::fs::read_dir(repo_path("tests/bad_inputs/models"))
        .unwrap()
        .count();
    assert_eq!(
        cases.len(),
        files,
        "every corpus file has a case and every case a file"
    );
    for case in &cases {
        let file = format!("tests/bad_inputs/models/{}", case["file"].as_str().unwrap());
        for cmd in [
            vec!["check"],
            vec!["freqresp", "--freq-hz", "1"],
            vec!["modes"],
            vec!["simulate", "--road", "pulse", "--duration-s", "0.1"],
        ] {
            let mut args: Vec<String> = cmd.iter().map(|s| s.to_string()).collect();
            args.extend(["--model".to_string(), file.clone()]);
            let (code, err) = run(&args);
            assert_eq!(code, Some(2), "{args:?}: exit code; stderr: {err}");
            assert!(!err.contains("panicked"), "{args:?} panicked: {err}");
            assert_eq!(
                err.trim_end().lines().count(),
                1,
                "{args:?}: one line: {err}"
            );
            assert!(
                err.starts_with("ridelab: error: ") && err.contains(&file),
                "{args:?}: names the file: {err}"
            );
            for w in case["expect"].as_array().unwrap() {
                assert!(
                    err.contains(w.as_str().unwrap()),
                    "{file}: '{}' missing from: {err}",
                    w.as_str().unwrap()
                );
            }
        }
    }
}

#[test]
fn every_bad_cli_argument_set_is_refused() {
    let cases: Vec<Value> = serde_json::from_str(
        &std::fs::read_to_string(repo_path("tests/bad_inputs/cli_args.json")).unwrap(),
    )
    .unwrap();
    let dir = scratch_dir("bad-cli");
    for case in &cases {
        let args: Vec<String> = case["args"]
            .as_array()
            .unwrap()
            .iter()
            .map(|a| {
                a.as_str()
                    .unwrap()
                    .replace("never", dir.join("never").to_str().unwrap())
            })
            .collect();
        let (code, err) = run(&args);
        assert_eq!(code, Some(2), "{args:?}: exit code; stderr: {err}");
        assert!(!err.contains("panicked"), "{args:?} panicked: {err}");
        // progress lines ("ridelab: computing ...") aside, the answer is one line
        let lines: Vec<&str> = err
            .lines()
            .filter(|l| !l.starts_with("ridelab: computing"))
            .collect();
        assert_eq!(lines.len(), 1, "{args:?}: one line: {err}");
        assert!(lines[0].starts_with("ridelab: "), "{args:?}: {err}");
        for w in case["expect"].as_array().unwrap() {
            assert!(
                err.contains(w.as_str().unwrap()),
                "{args:?}: '{}' missing from: {err}",
                w.as_str().unwrap()
            );
        }
    }
    assert!(
        std::fs::read_dir(&dir).unwrap().next().is_none(),
        "nothing written"
    );
}

#[test]
fn a_50_megabyte_file_is_refused_before_parsing() {
    let dir = scratch_dir("bad-big");
    let big = dir.join("big.json");
    let mut text = String::from("{\"name\": \"");
    text.push_str(&"x".repeat(50 << 20));
    text.push_str("\"}");
    std::fs::write(&big, text).unwrap();
    let (code, err) = run(&[
        "check".into(),
        "--model".into(),
        big.to_str().unwrap().into(),
    ]);
    assert_eq!(code, Some(2));
    assert!(
        err.contains("big.json") && err.contains("at most 1048576 bytes"),
        "{err}"
    );
}
