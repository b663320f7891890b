//! The claims ledger: every verdict of the Zhang et al. (2016) ledger is pinned here, so a change
//! in the code that flips one is noticed (and its explanation re-read). The numbers behind the
//! verdicts are checked by their own tests (decoupling, modes, time responses).

use std::collections::BTreeMap;

use ridelab::Model;
use ridelab_studies::render_coupling_report;
use serde_json::Value;

/// `id -> verdict` of one paper's ledger in a claims.json document.
fn verdicts(doc: &Value, paper: usize) -> BTreeMap<String, String> {
    doc["papers"][paper]["claims"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| {
            (
                c["id"].as_str().unwrap().to_string(),
                c["verdict"].as_str().unwrap().to_string(),
            )
        })
        .collect()
}

fn pinned(pairs: &[(&str, &str)]) -> BTreeMap<String, String> {
    pairs
        .iter()
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect()
}

fn ledger(model: &Model) -> Option<Value> {
    let (_, files) = render_coupling_report(model).unwrap();
    files
        .iter()
        .find(|(n, _)| n == "claims.json")
        .map(|(_, b)| serde_json::from_slice(b).unwrap())
}

#[test]
fn every_zhang_verdict_is_pinned() {
    let doc = ledger(&Model::zhang2016()).expect("the paper's car carries its ledger");
    let got = verdicts(&doc, 0);
    let want = pinned(&[
        ("zhang.kc_value", "agrees"),
        ("zhang.sprung_resonance_1_5_hz", "differs"),
        ("zhang.fig6_fsf_much_larger_than_fsr", "agrees"),
        ("zhang.fig6_fsf_larger_than_fdf", "agrees"),
        ("zhang.fig6_fsr_lower_than_fdr", "differs"),
        ("zhang.coupled_rear_vibrates", "agrees"),
        ("zhang.coupling_needs_kc", "agrees"),
        ("zhang.pitch_lower_at_wheel_hop", "agrees"),
        ("zhang.pitch_lower_at_1_5_hz", "differs"),
        ("zhang.decoupled_rear_still_ideal_model", "agrees"),
        ("zhang.decoupled_rear_still_dual_damper", "differs"),
        ("zhang.tg_unchanged", "agrees"),
        ("zhang.front_changes_slight", "differs"),
        ("zhang.fig8_body_accel_same", "agrees"),
        ("zhang.fig8_pitch_lower", "differs"),
        ("zhang.fig8_rear_zero", "differs"),
        ("zhang.fig8_body_accel_axis", "agrees"),
        ("zhang.fig11_semi_reduces_body", "agrees"),
        ("zhang.fig11_settling_delayed", "differs"),
        ("zhang.fig11_rear_weakened", "agrees"),
        ("zhang.fig11_hil_is_measured", "cannot_check"),
    ]);
    assert_eq!(
        got, want,
        "a verdict changed: re-read its claim and explanation"
    );
    let counts = &doc["papers"][0]["counts"];
    assert_eq!(counts["agrees"], 12);
    assert_eq!(counts["differs"], 8);
    assert_eq!(counts["cannot_check"], 1);
    for c in doc["papers"][0]["claims"].as_array().unwrap() {
        for key in [
            "claim",
            "source",
            "paper_value",
            "ridelab_value",
            "explanation",
        ] {
            let text = c[key].as_str().unwrap();
            assert!(!text.trim().is_empty(), "{}: empty {key}", c["id"]);
            assert!(
                !text.contains("NaN") && !text.contains("inf"),
                "{}: {key} = {text}",
                c["id"]
            );
        }
        assert!(
            ["quantitative", "qualitative"].contains(&c["kind"].as_str().unwrap()),
            "{c}"
        );
    }
}

/// Patil and Joshi (2012): every verdict pinned, from the controlled-suspension report.
#[test]
fn every_thuan_and_patil_verdict_is_pinned() {
    let files = ridelab_studies::time_domain::render_controlled_report(
        &Model::thuan(),
        &Model::patil2012(),
    )
    .unwrap();
    let doc: Value = files
        .iter()
        .find(|(n, _)| n == "claims.json")
        .map(|(_, b)| serde_json::from_slice(b).unwrap())
        .expect("the controlled report carries Thuan's and Patil's ledgers");
    assert_eq!(
        doc["papers"][0]["paper"],
        "Le Minh Thuan (specialised project, semi-active half car)"
    );
    let got = verdicts(&doc, 1);
    let want = pinned(&[
        ("patil.road_amplitude", "differs"),
        ("patil.active_lowers_body_displacement", "agrees"),
        ("patil.active_lowers_body_acceleration", "agrees"),
        ("patil.table2_magnitudes", "cannot_check"),
        ("patil.lower_near_resonance", "agrees"),
        ("patil.experiment_matches_simulation", "cannot_check"),
    ]);
    assert_eq!(
        got, want,
        "a verdict changed: re-read its claim and explanation"
    );
    let thuan = pinned(&[
        ("thuan.body_displacement_reduced", "agrees"),
        ("thuan.body_displacement_58_97", "cannot_check"),
        ("thuan.travel_almost_unchanged", "differs"),
        ("thuan.velocity_acceleration_improved", "agrees"),
        ("thuan.table4_one_sine", "cannot_check"),
        ("thuan.table5_one_sine", "cannot_check"),
        ("thuan.ride_frequency_criterion", "differs"),
        ("thuan.controller_rules", "cannot_check"),
    ]);
    assert_eq!(verdicts(&doc, 0), thuan, "a Thuan verdict changed");
}

/// Ali, Faraj and Mohammed (2023): every verdict pinned, from the 27-design study.
#[test]
fn every_ali_verdict_is_pinned() {
    let model = ridelab_studies::ali2023::ali2023_model().unwrap();
    let files = ridelab_studies::ali2023::render_ali2023_study(&model).unwrap();
    let doc: Value = files
        .iter()
        .find(|(n, _)| n == "claims.json")
        .map(|(_, b)| serde_json::from_slice(b).unwrap())
        .expect("the study carries Ali's ledger");
    let got = verdicts(&doc, 0);
    let want = pinned(&[
        ("ali.stiffer_spring_more_tyre_deflection", "differs"),
        ("ali.stiffer_spring_more_body_acceleration", "agrees"),
        ("ali.damping_small_on_tyre_deflection", "agrees"),
        ("ali.damping_small_on_body_acceleration", "agrees"),
        ("ali.heavier_wheel_more_tyre_deflection", "agrees"),
        ("ali.heavier_wheel_better_comfort", "differs"),
        ("ali.all_effects_slight", "differs"),
        ("ali.figures_magnitudes", "cannot_check"),
    ]);
    assert_eq!(
        got, want,
        "a verdict changed: re-read its claim and explanation"
    );
}

/// The ledger holds the paper's statements about the paper's car: another half car's report
/// has none (its numbers would be held against claims about a different vehicle).
#[test]
fn only_the_papers_car_carries_the_ledger() {
    assert!(ledger(&Model::thuan()).is_none());
}

/// The paper's authors, as its first page gives them (they were cited as "Zhang, Zhu, Liu, Li").
#[test]
fn the_paper_is_cited_with_its_authors() {
    let m = Model::zhang2016();
    let source = m.source.unwrap();
    assert!(
        source.starts_with("H. Zhang, N. Zhang, F. Min, S. Rakheja, C.-Y. Su, E. Wang (2016)"),
        "{source}"
    );
}
