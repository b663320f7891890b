//! Named signals: the inputs, outputs and states that every layer (model, lti, analysis, report)
//! refers to by name rather than by index.

use std::borrow::Cow;

use serde::Serialize;

/// Text that is usually a literal: borrowed for free when it is, owned when it was built.
/// Models realised thousands of times in a sweep clone their channels without allocating.
pub type Label = Cow<'static, str>;

/// A named signal with its SI unit, e.g. `body_accel` in `m/s^2`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Channel {
    pub name: Label,
    pub unit: Label,
    pub description: Label,
}

impl Channel {
    pub fn new(
        name: impl Into<Label>,
        unit: impl Into<Label>,
        description: impl Into<Label>,
    ) -> Self {
        Channel {
            name: name.into(),
            unit: unit.into(),
            description: description.into(),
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
        .map(|c| c.name.as_ref())
        .collect::<Vec<_>>()
        .join(", ")
}
