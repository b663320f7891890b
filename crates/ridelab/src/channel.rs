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
    /// The name a channel is selected by (`body_accel`).
    pub name: Label,
    /// SI unit (`m/s^2`; `-` for a dimensionless or unnamed channel).
    pub unit: Label,
    /// One line saying what it is.
    pub description: Label,
}

impl Channel {
    /// A channel from its name, unit and description.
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

/// An output selected by name. Every function that takes a channel pair takes the output first,
/// then the input (`H[output][input]`, as python-control indexes), and the two types keep a
/// swapped pair from compiling:
///
/// ```
/// use ridelab::{Input, Model, Output};
/// let sys = Model::zhang2016().state_space(Some("coupled"))?;
/// let peak = ridelab::analysis::refined_peak(&sys, Output("rear_body_disp"), Input("road_front"), &[0.5, 1.0, 2.0])?;
/// assert!(peak.value > 0.0 && (0.5..=2.0).contains(&peak.freq_hz));
/// # Ok::<(), ridelab::Error>(())
/// ```
///
/// A swapped pair is a type error:
///
/// ```compile_fail
/// use ridelab::{Input, Model, Output};
/// let sys = Model::zhang2016().state_space(Some("coupled")).unwrap();
/// let _ = ridelab::analysis::magnitude(&sys, Input("road_front"), Output("rear_body_disp"), &[1.0]);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Output<'a>(pub &'a str);

/// An input selected by name; see [`Output`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Input<'a>(pub &'a str);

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
