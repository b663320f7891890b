//! Named signals: the inputs, outputs and states that every layer (model, lti, analysis, report)
//! refers to by name rather than by index.

use serde::Serialize;

/// A named signal with its SI unit, e.g. `body_accel` in `m/s^2`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Channel {
    pub name: String,
    pub unit: String,
    pub description: String,
}

impl Channel {
    pub fn new(name: &str, unit: &str, description: &str) -> Self {
        Channel {
            name: name.to_string(),
            unit: unit.to_string(),
            description: description.to_string(),
        }
    }
}

/// The unit of a response `output / input`, e.g. `m/s^2 per m`; `1` when the units agree.
pub fn ratio_unit(output: &Channel, input: &Channel) -> String {
    if output.unit == input.unit {
        "1".to_string()
    } else {
        format!("{} per {}", output.unit, input.unit)
    }
}

/// Comma-separated names, for error messages that list what is available.
pub fn names(channels: &[Channel]) -> String {
    channels
        .iter()
        .map(|c| c.name.as_str())
        .collect::<Vec<_>>()
        .join(", ")
}
