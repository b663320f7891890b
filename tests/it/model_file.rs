//! The model-file contract: every rule broken once gets an error naming the file, the field,
//! the value and the rule; every file in `data/` parses; assumptions are marked.

use crate::common;

use common::*;
use ridelab::{Model, Vehicle};
use serde_json::{json, Value};

fn zhang_json() -> Value {
    serde_json::from_str(ridelab::model::ZHANG2016_JSON).unwrap()
}

fn err_of(text: &str) -> String {
    Model::from_json_str(text, "m.json")
        .unwrap_err()
        .to_string()
}

fn with(mut v: Value, path: &[&str], new: Option<Value>) -> String {
    let (last, parents) = path.split_last().unwrap();
    let mut cur = &mut v;
    for p in parents {
        cur = cur.get_mut(*p).unwrap();
    }
    match new {
        Some(x) => cur[*last] = x,
        None => {
            cur.as_object_mut().unwrap().remove(*last);
        }
    }
    v.to_string()
}

/// (model text, substrings the one-line message must contain)
pub fn bad_cases() -> Vec<(String, Vec<&'static str>)> {
    let z = zhang_json;
    vec![
        (
            with(z(), &["half_car", "body_mass_kg"], Some(json!(-575.0))),
            vec!["m.json", "half_car.body_mass_kg = -575", "must be > 0"],
        ),
        (
            with(z(), &["half_car", "pitch_inertia_kg_m2"], Some(json!(0))),
            vec!["half_car.pitch_inertia_kg_m2 = 0", "must be > 0"],
        ),
        (
            with(
                z(),
                &["half_car", "front", "spring_stiffness_n_per_m"],
                Some(json!(0.0)),
            ),
            vec!["half_car.front.spring_stiffness_n_per_m = 0", "> 0"],
        ),
        (
            with(
                z(),
                &["half_car", "rear", "damping_n_s_per_m"],
                Some(json!(-1.0)),
            ),
            vec!["half_car.rear.damping_n_s_per_m = -1", "must be >= 0"],
        ),
        (
            with(
                z(),
                &["half_car", "rear", "tyre_damping_n_s_per_m"],
                Some(json!(-5)),
            ),
            vec!["half_car.rear.tyre_damping_n_s_per_m = -5", ">= 0"],
        ),
        (
            with(z(), &["half_car", "cg_to_front_axle_m"], Some(json!(1e30))),
            vec![
                "half_car.cg_to_front_axle_m = 1000000000000000000000000000000",
                "<= 1e2",
            ],
        ),
        (
            with(
                z(),
                &["half_car", "front", "unsprung_mass_kg"],
                Some(json!(1e7)),
            ),
            vec!["half_car.front.unsprung_mass_kg", "<= 1e6", "a mass in kg"],
        ),
        (
            with(
                z(),
                &["half_car", "dual_damper_gain_kg_m"],
                Some(json!(1e12)),
            ),
            vec!["half_car.dual_damper_gain_kg_m", "finite gain"],
        ),
        (
            with(z(), &["half_car", "front", "tyre_stiffness_n_per_m"], None),
            vec!["half_car.front", "missing field `tyre_stiffness_n_per_m`"],
        ),
        (
            with(z(), &["half_car", "body_mass_kg"], None),
            vec!["half_car", "missing field `body_mass_kg`"],
        ),
        (
            with(z(), &["half_car", "front", "colour"], Some(json!("red"))),
            vec!["half_car.front", "unknown field `colour`"],
        ),
        (
            with(z(), &["wheels"], Some(json!(4))),
            vec!["unknown field `wheels`"],
        ),
        (
            with(z(), &["half_car", "body_mass_kg"], Some(json!("575"))),
            vec![
                "half_car.body_mass_kg",
                "invalid type: string \"575\", expected f64",
            ],
        ),
        (
            with(z(), &["half_car", "front"], Some(json!([60.0, 16812.0]))),
            vec!["half_car.front = an array", "must be a JSON object"],
        ),
        (
            with(z(), &["half_car"], None),
            vec!["needs a 'half_car' or a 'quarter_car'"],
        ),
        (
            with(z(), &["quarter_car"], Some(json!({"sprung_mass_kg": 1}))),
            vec!["quarter_car", "missing field"],
        ),
        (
            with(
                z(),
                &["assumptions"],
                Some(json!({"half_car.no_such_field": "guess"})),
            ),
            vec![
                "assumptions.half_car.no_such_field",
                "must name a numeric field",
            ],
        ),
        (
            with(z(), &["name"], Some(json!(42))),
            vec!["name", "invalid type: integer `42`, expected a string"],
        ),
        (String::new(), vec!["m.json", "EOF while parsing"]),
        (
            z().to_string()[..120].to_string(),
            vec!["m.json", "EOF while parsing"],
        ),
        (
            "{\"half_car\": {\"body_mass_kg\": 1, \"body_mass_kg\": 2}}".into(),
            vec!["half_car", "duplicate field `body_mass_kg`"],
        ),
        (
            "{\"half_car\": {\"body_mass_kg\": 1e400}}".into(),
            vec!["half_car.body_mass_kg", "number out of range"],
        ),
        (
            "[1, 2]".into(),
            vec!["(the whole file) = an array", "must be a JSON object"],
        ),
        (
            with(z(), &["half_car", "rear"], Some(json!(null))),
            vec!["half_car.rear = null", "must be a JSON object"],
        ),
    ]
}

#[test]
fn every_rule_broken_once_is_named() {
    for (text, wants) in bad_cases() {
        let msg = err_of(&text);
        assert!(!msg.contains('\n'), "one line: {msg}");
        for w in wants {
            assert!(msg.contains(w), "message '{msg}' should contain '{w}'");
        }
    }
}

#[test]
fn non_utf8_and_oversized_files_are_refused() {
    let dir = scratch_dir("model_file");
    let bad = dir.join("latin1.json");
    std::fs::write(&bad, b"{\"name\": \"caf\xe9\"}").unwrap();
    let msg = Model::from_file(&bad).unwrap_err().to_string();
    assert!(
        msg.contains("latin1.json") && msg.contains("not UTF-8"),
        "{msg}"
    );
    let big = dir.join("big.json");
    std::fs::write(&big, vec![b' '; 2 << 20]).unwrap();
    let msg = Model::from_file(&big).unwrap_err().to_string();
    assert!(
        msg.contains("big.json") && msg.contains("at most 1048576 bytes"),
        "{msg}"
    );
    let msg = Model::from_file(&dir.join("missing.json"))
        .unwrap_err()
        .to_string();
    assert!(msg.contains("missing.json"), "{msg}");
}

#[test]
fn every_data_file_parses_and_marks_its_assumptions() {
    let mut n = 0;
    for entry in std::fs::read_dir(repo_path("data")).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|e| e != "json") {
            continue;
        }
        let m = Model::from_file(&path).unwrap_or_else(|e| panic!("{e}"));
        assert!(
            m.source.as_deref().is_some_and(|s| !s.is_empty()),
            "{}: every data file cites its source",
            path.display()
        );
        // The seeds leave these out; a file that uses them must say it assumed them.
        if let Vehicle::QuarterCar(_) = m.vehicle {
            let text = std::fs::read_to_string(&path).unwrap();
            if text.contains("Ali") {
                for f in [
                    "quarter_car.sprung_mass_kg",
                    "quarter_car.tyre_stiffness_n_per_m",
                    "quarter_car.tyre_damping_n_s_per_m",
                ] {
                    assert!(
                        m.assumptions.contains_key(f),
                        "{}: {f} must be marked as assumed",
                        path.display()
                    );
                }
            }
            if text.contains("Patil") {
                assert!(m
                    .assumptions
                    .contains_key("quarter_car.tyre_stiffness_n_per_m"));
            }
        }
        n += 1;
    }
    assert!(
        n >= 6,
        "data/ ships a file per seed parameter set ({n} found)"
    );
}

#[test]
fn the_builtin_model_is_table_1_and_round_trips() {
    let m = Model::zhang2016();
    let Vehicle::HalfCar(h) = &m.vehicle else {
        panic!()
    };
    assert_eq!(
        (
            h.body_mass_kg,
            h.pitch_inertia_kg_m2,
            h.cg_to_front_axle_m,
            h.cg_to_rear_axle_m
        ),
        (575.0, 769.0, 1.38, 1.36)
    );
    for c in [&h.front, &h.rear] {
        assert_eq!(
            (
                c.unsprung_mass_kg,
                c.spring_stiffness_n_per_m,
                c.damping_n_s_per_m,
                c.tyre_stiffness_n_per_m,
                c.tyre_damping_n_s_per_m
            ),
            (60.0, 16812.0, 1000.0, 190000.0, 0.0)
        );
    }
    let again = Model::from_json_str(&m.to_json().to_string(), "round trip").unwrap();
    assert_eq!(again, m);
    // the tyre damping key is optional and defaults to 0
    let text = with(
        zhang_json(),
        &["half_car", "front", "tyre_damping_n_s_per_m"],
        None,
    );
    let Vehicle::HalfCar(h2) = Model::from_json_str(&text, "x").unwrap().vehicle else {
        panic!()
    };
    assert_eq!(h2.front.tyre_damping_n_s_per_m, 0.0);
}

/// Every field a half-car file may hold can carry an assumption note, the dual-damper gain
/// included (it was refused as "must name a numeric field"); a key given twice is an error, as
/// it is everywhere else in the file.
#[test]
fn assumptions_cover_every_field_and_refuse_duplicates() {
    let mut v = zhang_json();
    v["assumptions"] = json!({"half_car.dual_damper_gain_kg_m": "K_c of eq. (9)"});
    let m = Model::from_json_str(&v.to_string(), "m.json").unwrap();
    assert_eq!(
        m.assumptions["half_car.dual_damper_gain_kg_m"],
        "K_c of eq. (9)"
    );
    v["assumptions"] = json!({"half_car.nope": "x"});
    assert!(err_of(&v.to_string()).contains("assumptions.half_car.nope"));
    v["assumptions"] = json!({});
    let text = v.to_string().replace(
        "\"assumptions\":{}",
        "\"assumptions\":{\"half_car.body_mass_kg\":\"a\",\"half_car.body_mass_kg\":\"b\"}",
    );
    assert!(
        text.contains("\"b\""),
        "the duplicate made it into the text"
    );
    let e = err_of(&text);
    assert!(e.contains("duplicate key 'half_car.body_mass_kg'"), "{e}");
}
