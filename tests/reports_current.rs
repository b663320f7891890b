//! The report committed under `reports/zhang2016/` is what the code produces now. If this
//! fails after a deliberate change, regenerate it with `cargo run --release -- report`.
//! Text files (SVG, HTML, Markdown) must match exactly; JSON and CSV numerically (1e-9
//! relative, 2e-7 absolute: the peak-frequency tolerance of the golden test).

mod common;

use common::*;
use ridelab::report::render_coupling_report;
use ridelab::Model;

#[test]
fn committed_report_is_current() {
    let (_, files) = render_coupling_report(&Model::zhang2016()).unwrap();
    let dir = repo_path("reports/zhang2016");
    let hint = "regenerate with `cargo run --release -- report` and commit";
    for (name, bytes) in &files {
        let path = dir.join(name);
        let committed = std::fs::read_to_string(&path)
            .unwrap_or_else(|e| panic!("{}: {e}; {hint}", path.display()));
        let now = String::from_utf8(bytes.clone()).unwrap();
        if name.ends_with(".json") {
            let bad = json_mismatches(
                &serde_json::from_str(&now).unwrap(),
                &serde_json::from_str(&committed).unwrap(),
                1e-9,
                2e-7,
            );
            assert!(
                bad.is_empty(),
                "{name} is stale ({hint}):\n{}",
                bad[..bad.len().min(10)].join("\n")
            );
        } else if name.ends_with(".csv") {
            let (a, b): (Vec<&str>, Vec<&str>) =
                (now.lines().collect(), committed.lines().collect());
            assert_eq!(a.len(), b.len(), "{name}: row count ({hint})");
            assert_eq!(a[0], b[0], "{name}: header ({hint})");
            for (r, (x, y)) in a.iter().zip(&b).enumerate().skip(1) {
                for (u, v) in x.split(',').zip(y.split(',')) {
                    let (u, v): (f64, f64) = (u.parse().unwrap(), v.parse().unwrap());
                    assert!(
                        (u - v).abs() <= 2e-7f64.max(1e-9 * u.abs().max(v.abs())),
                        "{name} row {r}: {u} vs {v} ({hint})"
                    );
                }
            }
        } else {
            assert!(
                now == committed,
                "{name} differs from the committed file ({hint})"
            );
        }
    }
    let mut on_disk: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    on_disk.retain(|n| n != ridelab::atomic::REPORT_MARKER);
    on_disk.sort();
    let mut made: Vec<String> = files.iter().map(|(n, _)| n.clone()).collect();
    made.sort();
    assert_eq!(
        on_disk, made,
        "reports/zhang2016 holds exactly the report's files"
    );
}
