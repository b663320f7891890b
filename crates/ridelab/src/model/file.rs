//! The JSON model file: parsing with field paths in every error, the value rules, and the
//! `assumptions` map that marks values a paper does not give. The format is documented in the
//! README; vehicles themselves live in `model::quarter_car` and `model::half_car`.

use std::collections::BTreeMap;
use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::model::full_car::FullCar;
use crate::model::half_car::{Corner, HalfCar};
use crate::model::multibody::Multibody;
use crate::model::quarter_car::QuarterCar;
use crate::model::{Model, Vehicle};

/// Model files are small; anything bigger than this is refused before it is parsed.
pub const MAX_MODEL_FILE_BYTES: u64 = 1 << 20;

#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct RawModel {
    #[serde(skip_serializing_if = "Option::is_none")]
    name: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    source: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    notes: Option<String>,
    #[serde(
        default,
        skip_serializing_if = "BTreeMap::is_empty",
        deserialize_with = "unique_keys"
    )]
    assumptions: BTreeMap<String, String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    half_car: Option<HalfCar>,
    #[serde(skip_serializing_if = "Option::is_none")]
    quarter_car: Option<QuarterCar>,
    #[serde(skip_serializing_if = "Option::is_none")]
    full_car: Option<FullCar>,
    #[serde(skip_serializing_if = "Option::is_none")]
    multibody: Option<Multibody>,
}

/// A string map that refuses a key given twice (serde's map would keep the last silently; the
/// format says duplicates are errors, as they are in every other object of the file).
fn unique_keys<'de, D>(de: D) -> std::result::Result<BTreeMap<String, String>, D::Error>
where
    D: serde::Deserializer<'de>,
{
    struct Unique;
    impl<'de> serde::de::Visitor<'de> for Unique {
        type Value = BTreeMap<String, String>;
        fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
            f.write_str("an object of notes (field path: text)")
        }
        fn visit_map<A: serde::de::MapAccess<'de>>(
            self,
            mut map: A,
        ) -> std::result::Result<Self::Value, A::Error> {
            let mut out = BTreeMap::new();
            while let Some((k, v)) = map.next_entry::<String, String>()? {
                if out.contains_key(&k) {
                    return Err(serde::de::Error::custom(format!(
                        "duplicate key '{}'",
                        one_line(&k)
                    )));
                }
                out.insert(k, v);
            }
            Ok(out)
        }
    }
    de.deserialize_map(Unique)
}

/// A rule on a numeric field: an inclusive or exclusive lower bound and an upper bound.
pub(crate) struct Rule {
    pub(crate) positive: bool,
    /// The smallest value taken (with `positive`; 0 means any positive value).
    pub(crate) min: f64,
    pub(crate) max: f64,
    pub(crate) what: &'static str,
}

// A mass or inertia far below the rest of the vehicle's is a massless point, which the
// state-space form (M^-1) cannot hold to double precision: 1e-6 kg (1e-6 kg m^2) is the
// lightest taken, with the solvability screen refusing, with its reason, what still cannot be.
pub(crate) const MASS: Rule = Rule {
    positive: true,
    min: 1e-6,
    max: 1e6,
    what: "a mass in kg",
};
pub(crate) const INERTIA: Rule = Rule {
    positive: true,
    min: 1e-6,
    max: 1e7,
    what: "a moment of inertia in kg m^2",
};
pub(crate) const LENGTH: Rule = Rule {
    positive: true,
    min: 0.0,
    max: 100.0,
    what: "a length in m",
};
pub(crate) const STIFFNESS: Rule = Rule {
    positive: true,
    min: 0.0,
    max: 1e12,
    what: "a stiffness in N/m",
};
const ANTI_ROLL: Rule = Rule {
    positive: false,
    min: 0.0,
    max: 1e12,
    what: "an anti-roll bar rate in N/m",
};
/// Multibody values are checked by their own rules; this only keeps them finite.
const ANY_FINITE: Rule = Rule {
    positive: false,
    min: 0.0,
    max: 1e12,
    what: "a value of the multibody model",
};
pub(crate) const DAMPING: Rule = Rule {
    positive: false,
    min: 0.0,
    max: 1e9,
    what: "a damping coefficient in N s/m",
};

impl Model {
    /// Reads and validates a model file; errors name the file, the field, the value and the rule.
    ///
    /// ```
    /// use ridelab::Model;
    /// let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../data/zhang2016_table1.json");
    /// let m = Model::from_file(path.as_ref())?;
    /// assert_eq!(m.design_names(), ["coupled", "dual_damper", "ideal_decoupled"]);
    /// let bad = r#"{"quarter_car": {"sprung_mass_kg": -1, "unsprung_mass_kg": 40,
    ///   "spring_stiffness_n_per_m": 2e4, "damping_n_s_per_m": 1500, "tyre_stiffness_n_per_m": 2e5}}"#;
    /// let err = Model::from_json_str(bad, "bad.json").unwrap_err().to_string();
    /// assert!(err.starts_with("bad.json: quarter_car.sprung_mass_kg = -1: must be > 0"));
    /// # Ok::<(), ridelab::Error>(())
    /// ```
    ///
    /// # Errors
    /// [`Error::Io`] when the file cannot be read (or is larger than a model file may be);
    /// [`Error::Parse`] for text that is not UTF-8 JSON of the documented shape;
    /// [`Error::InvalidField`] naming the field, the value and the rule it breaks.
    pub fn from_file(path: &Path) -> Result<Model> {
        let label = path.display().to_string();
        let meta = std::fs::metadata(path).map_err(|e| Error::io(path, e))?;
        if meta.len() > MAX_MODEL_FILE_BYTES {
            return Err(Error::Parse {
                file: label,
                message: format!(
                    "file is {} bytes; a model file may be at most {MAX_MODEL_FILE_BYTES} bytes",
                    meta.len()
                ),
            });
        }
        // The read buffer (its size, or the bound where the size is unknown) is the run's
        // first request: an explicit memory budget counts from here, so the model's parsing
        // and assembly are spent from it too.
        let buffer = if meta.is_file() {
            meta.len()
        } else {
            MAX_MODEL_FILE_BYTES + 1
        };
        crate::budget::check_bytes(&format!("reading the model file {label}"), buffer as usize)?;
        // The metadata size is 0 for /dev/zero, a pipe or /dev/stdin: the read itself is
        // bounded, one byte past the limit, so an endless source is refused, not swallowed.
        let bytes = if meta.is_file() {
            use std::io::Read;
            let mut bytes = Vec::new();
            let file = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
            file.take(MAX_MODEL_FILE_BYTES + 1)
                .read_to_end(&mut bytes)
                .map_err(|e| Error::io(path, e))?;
            bytes
        } else {
            crate::model::stream_read::read_stream(path, MAX_MODEL_FILE_BYTES + 1)?
        };
        if bytes.len() as u64 > MAX_MODEL_FILE_BYTES {
            return Err(Error::Parse {
                file: label,
                message: format!(
                    "more than {MAX_MODEL_FILE_BYTES} bytes (reading stopped there); a model file may be at most {MAX_MODEL_FILE_BYTES} bytes"
                ),
            });
        }
        let text = String::from_utf8(bytes).map_err(|e| Error::Parse {
            file: label.clone(),
            message: format!(
                "not UTF-8 text (invalid byte at offset {})",
                e.utf8_error().valid_up_to()
            ),
        })?;
        Model::from_json_str(&text, &label)
    }

    /// Parses model-file text; `file` is the name used in error messages.
    ///
    /// # Errors
    /// As [`Model::from_file`], without the reading.
    pub fn from_json_str(text: &str, file: &str) -> Result<Model> {
        // a key that holds a raw newline or other control character is quoted in messages, so
        // every message stays one line
        check_nesting(text, file)?;
        let mut de = serde_json::Deserializer::from_str(text);
        let raw: RawModel = serde_path_to_error::deserialize(&mut de).map_err(|e| {
            let path = one_line(&e.path().to_string());
            let inner = e.into_inner();
            let message = one_line(&if path == "." || path.is_empty() {
                inner.to_string()
            } else {
                format!("{path}: {inner}")
            });
            Error::Parse {
                file: file.to_string(),
                message,
            }
        })?;
        // serde stops after the first value; anything but white space after it is an error
        de.end().map_err(|e| Error::Parse {
            file: file.to_string(),
            message: e.to_string(),
        })?;
        Model::from_raw(raw, file)
    }

    /// Validates an already parsed JSON document (a sweep's variant of a model file) with the
    /// same rules and messages as [`Model::from_json_str`].
    pub fn from_json_value(value: serde_json::Value, file: &str) -> Result<Model> {
        let raw: RawModel = serde_path_to_error::deserialize(value).map_err(|e| {
            let path = one_line(&e.path().to_string());
            Error::Parse {
                file: file.to_string(),
                message: one_line(&format!("{path}: {}", e.into_inner())),
            }
        })?;
        Model::from_raw(raw, file)
    }

    fn from_raw(raw: RawModel, file: &str) -> Result<Model> {
        let given = [
            raw.half_car.is_some(),
            raw.quarter_car.is_some(),
            raw.full_car.is_some(),
            raw.multibody.is_some(),
        ];
        let n_given = given.iter().filter(|g| **g).count();
        if n_given != 1 {
            return Err(Error::Parse {
                file: file.to_string(),
                message: if n_given == 0 {
                    "needs a 'half_car' or a 'quarter_car' object (or 'full_car', 'multibody')"
                        .into()
                } else {
                    let keys = ["half_car", "quarter_car", "full_car", "multibody"];
                    let named: Vec<String> = keys
                        .iter()
                        .zip(given)
                        .filter(|(_, g)| *g)
                        .map(|(k, _)| format!("'{k}'"))
                        .collect();
                    format!(
                        "has both {}; a model file describes one vehicle",
                        named.join(" and ")
                    )
                },
            });
        }
        let vehicle = if let Some(h) = raw.half_car {
            Vehicle::HalfCar(h)
        } else if let Some(q) = raw.quarter_car {
            Vehicle::QuarterCar(q)
        } else if let Some(f) = raw.full_car {
            Vehicle::FullCar(f)
        } else {
            Vehicle::Multibody(raw.multibody.expect("one is given"))
        };
        check_vehicle(&vehicle, file)?;
        let fields = numeric_fields(&vehicle);
        let gain_key =
            matches!(vehicle, Vehicle::HalfCar(_)).then_some("half_car.dual_damper_gain_kg_m");
        for key in raw.assumptions.keys() {
            if !fields.iter().any(|(p, _, _)| p == key) && Some(key.as_str()) != gain_key {
                return Err(invalid(
                    file,
                    &format!("assumptions.{key}"),
                    "(a note)",
                    "must name a numeric field of this model, e.g. 'quarter_car.sprung_mass_kg'",
                ));
            }
        }
        Ok(Model {
            name: raw.name.unwrap_or_else(|| file.to_string()),
            source: raw.source,
            notes: raw.notes,
            assumptions: raw.assumptions,
            vehicle,
        })
    }

    /// Every numeric key of this model's file, as dotted paths (`half_car.front.damping_n_s_per_m`).
    pub fn numeric_keys(&self) -> Vec<String> {
        let mut keys: Vec<String> = numeric_fields(&self.vehicle)
            .into_iter()
            .map(|f| f.0)
            .collect();
        if matches!(self.vehicle, Vehicle::HalfCar(_)) {
            keys.push("half_car.dual_damper_gain_kg_m".into());
        }
        keys
    }

    /// The model as it would be written to a file (canonical key order, defaults filled in).
    pub fn to_json(&self) -> serde_json::Value {
        let (mut half_car, mut quarter_car, mut full_car, mut multibody) = (None, None, None, None);
        match &self.vehicle {
            Vehicle::HalfCar(h) => half_car = Some(h.clone()),
            Vehicle::QuarterCar(q) => quarter_car = Some(q.clone()),
            Vehicle::FullCar(f) => full_car = Some(f.clone()),
            Vehicle::Multibody(m) => multibody = Some(m.clone()),
        }
        let raw = RawModel {
            name: Some(self.name.clone()),
            source: self.source.clone(),
            notes: self.notes.clone(),
            assumptions: self.assumptions.clone(),
            half_car,
            quarter_car,
            full_car,
            multibody,
        };
        serde_json::to_value(raw).expect("a model always serialises")
    }
}

/// Every numeric field of `vehicle` against its rule, errors naming `file` (or where the model
/// came from) and the field: the one check for model files and models built in code.
pub(crate) fn check_vehicle(vehicle: &Vehicle, file: &str) -> Result<()> {
    if let Vehicle::Multibody(m) = vehicle {
        m.validate(file)?;
    }
    for (path, value, rule) in &numeric_fields(vehicle) {
        check(file, path, *value, rule)?;
    }
    if let Vehicle::FullCar(f) = vehicle {
        if let Some(seat) = &f.seat {
            for (k, v) in [("x_m", seat.x_m), ("y_m", seat.y_m)] {
                if !(v.is_finite() && v.abs() <= 100.0) {
                    return Err(invalid(
                        file,
                        &format!("full_car.seat.{k}"),
                        v,
                        "must be a finite position in m from the cg with |x| <= 100",
                    ));
                }
            }
        }
        f.multibody().validate(file)?;
    }
    if let Vehicle::HalfCar(h) = vehicle {
        if let Some(g) = h.dual_damper_gain_kg_m {
            if !g.is_finite() || g.abs() > 1e9 {
                return Err(invalid(
                    file,
                    "half_car.dual_damper_gain_kg_m",
                    g,
                    "must be a finite gain with |g| <= 1e9 kg m",
                ));
            }
        }
    }
    Ok(())
}

/// The `file` of an error about a model that was built in code rather than read.
pub(crate) const BUILT_IN_CODE: &str = "model built in code";

/// serde accepts a JSON array for a struct (fields by position); the format does not, so
/// every place that holds a group of named fields must be an object.
fn check_nesting(text: &str, file: &str) -> Result<()> {
    let Ok(v) = serde_json::from_str::<serde_json::Value>(text) else {
        return Ok(()); // syntax errors are reported by the typed parse, with their position
    };
    let objects = [
        "",
        "half_car",
        "half_car.front",
        "half_car.rear",
        "quarter_car",
        "full_car",
        "full_car.front_left",
        "full_car.front_right",
        "full_car.rear_left",
        "full_car.rear_right",
        "full_car.seat",
        "multibody",
        "assumptions",
    ];
    for path in objects {
        let mut cur = Some(&v);
        for key in path.split('.').filter(|k| !k.is_empty()) {
            cur = cur.and_then(|c| c.get(key));
        }
        if let Some(x) = cur {
            if !x.is_object() {
                let shown = if path.is_empty() {
                    "(the whole file)"
                } else {
                    path
                };
                let kind = match x {
                    serde_json::Value::Array(_) => "an array",
                    serde_json::Value::String(_) => "a string",
                    serde_json::Value::Number(_) => "a number",
                    serde_json::Value::Bool(_) => "a boolean",
                    serde_json::Value::Null => "null",
                    serde_json::Value::Object(_) => unreachable!(),
                };
                return Err(invalid(
                    file,
                    shown,
                    kind,
                    "must be a JSON object of named fields",
                ));
            }
        }
    }
    Ok(())
}

fn numeric_fields(vehicle: &Vehicle) -> Vec<(String, f64, &'static Rule)> {
    let mut v: Vec<(String, f64, &'static Rule)> = Vec::new();
    let mut push = |p: &str, x: f64, r: &'static Rule| v.push((p.to_string(), x, r));
    match vehicle {
        Vehicle::QuarterCar(q) => {
            push("quarter_car.sprung_mass_kg", q.sprung_mass_kg, &MASS);
            push("quarter_car.unsprung_mass_kg", q.unsprung_mass_kg, &MASS);
            push(
                "quarter_car.spring_stiffness_n_per_m",
                q.spring_stiffness_n_per_m,
                &STIFFNESS,
            );
            push(
                "quarter_car.damping_n_s_per_m",
                q.damping_n_s_per_m,
                &DAMPING,
            );
            push(
                "quarter_car.tyre_stiffness_n_per_m",
                q.tyre_stiffness_n_per_m,
                &STIFFNESS,
            );
            push(
                "quarter_car.tyre_damping_n_s_per_m",
                q.tyre_damping_n_s_per_m,
                &DAMPING,
            );
        }
        Vehicle::HalfCar(h) => {
            push("half_car.body_mass_kg", h.body_mass_kg, &MASS);
            push(
                "half_car.pitch_inertia_kg_m2",
                h.pitch_inertia_kg_m2,
                &INERTIA,
            );
            push("half_car.cg_to_front_axle_m", h.cg_to_front_axle_m, &LENGTH);
            push("half_car.cg_to_rear_axle_m", h.cg_to_rear_axle_m, &LENGTH);
            for (axle, c) in [("front", &h.front), ("rear", &h.rear)] {
                corner_fields(&mut push, &format!("half_car.{axle}"), c);
            }
        }
        Vehicle::FullCar(f) => {
            push("full_car.body_mass_kg", f.body_mass_kg, &MASS);
            push(
                "full_car.roll_inertia_kg_m2",
                f.roll_inertia_kg_m2,
                &INERTIA,
            );
            push(
                "full_car.pitch_inertia_kg_m2",
                f.pitch_inertia_kg_m2,
                &INERTIA,
            );
            push("full_car.cg_to_front_axle_m", f.cg_to_front_axle_m, &LENGTH);
            push("full_car.cg_to_rear_axle_m", f.cg_to_rear_axle_m, &LENGTH);
            push("full_car.front_track_m", f.front_track_m, &LENGTH);
            push("full_car.rear_track_m", f.rear_track_m, &LENGTH);
            for (name, _, _) in crate::model::full_car::CORNERS {
                corner_fields(&mut push, &format!("full_car.{name}"), f.corner(name));
            }
            push(
                "full_car.front_anti_roll_bar_n_per_m",
                f.front_anti_roll_bar_n_per_m,
                &ANTI_ROLL,
            );
            push(
                "full_car.rear_anti_roll_bar_n_per_m",
                f.rear_anti_roll_bar_n_per_m,
                &ANTI_ROLL,
            );
            if let Some(s) = &f.seat {
                push("full_car.seat.mass_kg", s.mass_kg, &MASS);
                push(
                    "full_car.seat.stiffness_n_per_m",
                    s.stiffness_n_per_m,
                    &STIFFNESS,
                );
                push(
                    "full_car.seat.damping_n_s_per_m",
                    s.damping_n_s_per_m,
                    &DAMPING,
                );
            }
        }
        Vehicle::Multibody(m) => {
            // the multibody rules (signs, references, free modes) are in model::multibody;
            // here only the keys a sweep may vary, checked against a finite range
            for (k, v) in m.numeric_keys() {
                push(&format!("multibody.{k}"), v, &ANY_FINITE);
            }
        }
    }
    v
}

fn corner_fields(push: &mut impl FnMut(&str, f64, &'static Rule), prefix: &str, c: &Corner) {
    let p = |k: &str| format!("{prefix}.{k}");
    push(&p("unsprung_mass_kg"), c.unsprung_mass_kg, &MASS);
    push(
        &p("spring_stiffness_n_per_m"),
        c.spring_stiffness_n_per_m,
        &STIFFNESS,
    );
    push(&p("damping_n_s_per_m"), c.damping_n_s_per_m, &DAMPING);
    push(
        &p("tyre_stiffness_n_per_m"),
        c.tyre_stiffness_n_per_m,
        &STIFFNESS,
    );
    push(
        &p("tyre_damping_n_s_per_m"),
        c.tyre_damping_n_s_per_m,
        &DAMPING,
    );
}

pub(crate) fn check(file: &str, path: &str, value: f64, rule: &Rule) -> Result<()> {
    let bound = if rule.positive { "> 0" } else { ">= 0" };
    let below = if rule.positive {
        value <= 0.0
    } else {
        value < 0.0
    };
    if rule.positive && rule.min > 0.0 && value.is_finite() && value > 0.0 && value < rule.min {
        return Err(invalid(
            file,
            path,
            value,
            &format!(
                "must be >= {:e} ({}; a lighter element is a massless point, which ridelab does not yet model)",
                rule.min, rule.what
            ),
        ));
    }
    if !value.is_finite() || below || value > rule.max {
        return Err(invalid(
            file,
            path,
            value,
            &format!("must be {bound} and <= {:e} ({})", rule.max, rule.what),
        ));
    }
    Ok(())
}

pub(crate) fn invalid(file: &str, field: &str, value: impl std::fmt::Display, rule: &str) -> Error {
    Error::InvalidField {
        file: file.to_string(),
        field: field.to_string(),
        value: value.to_string(),
        rule: rule.to_string(),
    }
}

/// `s` with control characters escaped (`\n`, `\u{0}`), so a message stays on one line.
fn one_line(s: &str) -> String {
    if s.chars().any(char::is_control) {
        s.chars()
            .flat_map(|c| {
                if c.is_control() {
                    c.escape_debug().collect::<Vec<_>>()
                } else {
                    vec![c]
                }
            })
            .collect()
    } else {
        s.to_string()
    }
}
