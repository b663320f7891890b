//! Golden files for the report's numbers (regressions, not proof: the proofs are the
//! closed-form and second-route tests). `UPDATE_GOLDEN=1 cargo test --test it golden` refreshes.
//!
//! Tolerances: curve values 1e-9 relative (abs 1e-12, for the exact zeros of the decoupled
//! rear) — far above the ~1e-14 run-to-run noise from SIMD kernel choice, far below any change
//! that matters. Peak frequencies: 2e-7 Hz absolute, twice the golden-section bracket.

use crate::common;

use common::*;
use ridelab::Model;
use ridelab_studies::render_coupling_report;
use serde_json::{json, Value};

fn comparison() -> ridelab::analysis::DesignComparison {
    render_coupling_report(&Model::zhang2016()).unwrap().0
}

#[test]
fn report_curves_at_selected_frequencies() {
    let cmp = comparison();
    let picks: Vec<usize> = [
        0.0, 0.5, 1.0, 1.14, 1.26, 1.5, 2.0, 4.0, 6.3, 8.0, 9.24, 9.34, 12.0, 16.0, 20.0,
    ]
    .iter()
    .map(|f: &f64| {
        cmp.freq_hz
            .iter()
            .position(|x| (x - f).abs() < 1e-9)
            .expect("on the report grid")
    })
    .collect();
    let mut designs = serde_json::Map::new();
    for d in &cmp.designs {
        let mut idx = serde_json::Map::new();
        for c in &d.indexes {
            idx.insert(
                c.key.to_string(),
                json!(picks.iter().map(|&k| c.values[k]).collect::<Vec<_>>()),
            );
        }
        designs.insert(d.design.name().to_string(), Value::Object(idx));
    }
    let got = json!({
        "freq_hz": picks.iter().map(|&k| cmp.freq_hz[k]).collect::<Vec<_>>(),
        "metrics": cmp.metrics,
        "designs": designs,
    });
    check_golden("zhang2016_curves.json", &got, 1e-9, 1e-12);
}

#[test]
fn report_peaks() {
    let cmp = comparison();
    let peaks: Vec<Value> = cmp
        .designs
        .iter()
        .flat_map(|d| d.indexes.iter().map(move |c| json!({"design": d.design, "index": c.key, "value": c.peak.value, "freq_hz": c.peak.freq_hz})))
        .collect();
    check_golden("zhang2016_peaks.json", &json!({"peaks": peaks}), 1e-9, 2e-7);
}
