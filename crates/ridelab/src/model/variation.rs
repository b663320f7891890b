//! Model variants for design sweeps: set numeric keys of the model file (dotted paths such as
//! `half_car.front.damping_n_s_per_m`, or by name into a multibody list:
//! `multibody.springs.susp_fl.stiffness_n_per_m`) and re-validate with the file's own rules, so a variant is
//! refused exactly as the same values typed into a file would be. The sweep itself lives in
//! `sweep`.

use serde_json::Value;

use crate::error::{Error, Result};
use crate::model::Model;

/// A model file held as a JSON document, ready to be varied.
#[derive(Debug, Clone)]
pub struct ModelTemplate {
    doc: Value,
    keys: Vec<String>,
    label: String,
}

impl ModelTemplate {
    /// The template of `model`; `label` names it in errors.
    pub fn new(model: &Model, label: &str) -> ModelTemplate {
        ModelTemplate {
            doc: model.to_json(),
            keys: model.numeric_keys(),
            label: label.to_string(),
        }
    }

    /// The keys a sweep may vary.
    pub fn keys(&self) -> &[String] {
        &self.keys
    }

    /// Refuses a key that is not a numeric field of this model, listing the ones that are.
    pub fn check_key(&self, key: &str) -> Result<()> {
        if self.keys.iter().any(|k| k == key) {
            Ok(())
        } else {
            Err(Error::InvalidArgument {
                name: "`vary`".into(),
                value: key.to_string(),
                rule: format!(
                    "is not a numeric key of {} (keys: {})",
                    self.label,
                    self.keys.join(", ")
                ),
            })
        }
    }

    /// The value `key` has in the template (the design a search starts from).
    pub fn value(&self, key: &str) -> Result<f64> {
        self.check_key(key)?;
        let mut node = &self.doc;
        for part in key.split('.') {
            node = match node {
                Value::Array(items) => items
                    .iter()
                    .find(|v| v.get("name").and_then(Value::as_str) == Some(part)),
                other => other.get(part),
            }
            .ok_or_else(|| Error::Numerical(format!("model document lacks '{part}'")))?;
        }
        node.as_f64()
            .ok_or_else(|| Error::Numerical(format!("'{key}' is not a number in the model")))
    }

    /// The model with `assignments` applied; errors carry the file's field rules.
    pub fn variant(&self, assignments: &[(&str, f64)]) -> Result<Model> {
        let mut doc = self.doc.clone();
        for &(key, value) in assignments {
            self.check_key(key)?;
            let number = serde_json::Number::from_f64(value)
                .ok_or_else(|| Error::argument(key, value, "must be a finite number"))?;
            let mut node = &mut doc;
            let parts: Vec<&str> = key.split('.').collect();
            for part in &parts[..parts.len() - 1] {
                // a multibody list is entered by the element's name (`springs.susp_fl`)
                node = match node {
                    Value::Array(items) => items
                        .iter_mut()
                        .find(|v| v.get("name").and_then(Value::as_str) == Some(*part)),
                    other => other.get_mut(*part),
                }
                .ok_or_else(|| Error::Numerical(format!("model document lacks '{part}'")))?;
            }
            let obj = node
                .as_object_mut()
                .ok_or_else(|| Error::Numerical(format!("'{key}' is not inside an object")))?;
            obj.insert(parts[parts.len() - 1].to_string(), Value::Number(number));
        }
        Model::from_json_value(doc, &self.label)
    }
}
