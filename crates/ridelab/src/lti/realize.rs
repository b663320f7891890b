//! Realisation: every vehicle's second-order form (`second_order`) turned into its state space,
//! designs with feedback closed here (Zhang's dual damper is static output feedback from
//! `pitch_accel`). The `impl` blocks extend the model types from this layer, so `model` never
//! imports `lti`: data flows model → second-order form → lti.

use crate::error::{Error, Result};
use crate::lti::{close_static_loop, StateSpace};
use crate::model::{HalfCar, HalfCarDesign, Model, QuarterCar, Vehicle, QUARTER_CAR_DESIGNS};

impl Model {
    /// The state space of a design (`None` = the default design: `passive` or `coupled`).
    /// Refused when the model's time scales are too far apart to be resolved
    /// (`lti::scaling::check_resolvable`).
    pub fn state_space(&self, design: Option<&str>) -> Result<StateSpace> {
        let sys = self.unchecked_state_space(design)?;
        crate::lti::scaling::check_resolvable(&sys)?;
        Ok(sys)
    }

    fn unchecked_state_space(&self, design: Option<&str>) -> Result<StateSpace> {
        match &self.vehicle {
            Vehicle::QuarterCar(q) => match design {
                None | Some("passive") => q.state_space(),
                Some(other) => Err(Error::UnknownDesign {
                    name: other.to_string(),
                    vehicle: "quarter car",
                    available: QUARTER_CAR_DESIGNS.join(", "),
                }),
            },
            Vehicle::HalfCar(h) => {
                let d = match design {
                    None => HalfCarDesign::Coupled,
                    Some(name) => name.parse()?,
                };
                h.state_space(d)
            }
            Vehicle::FullCar(_) | Vehicle::Multibody(_) => match design {
                None | Some("passive") => StateSpace::from_mechanical(&self.mechanical()?),
                Some(other) => Err(Error::UnknownDesign {
                    name: other.to_string(),
                    vehicle: self.kind(),
                    available: "passive".into(),
                }),
            },
        }
    }
}

impl HalfCar {
    /// The state space of a design with inputs `road_front`, `road_rear`; refused when a field
    /// breaks its rule ([`HalfCar::validate`]).
    pub fn state_space(&self, design: HalfCarDesign) -> Result<StateSpace> {
        self.validate()?;
        let open = StateSpace::from_mechanical(&self.mechanical(design))?;
        match design {
            HalfCarDesign::DualDamper => {
                let g = self.dual_damper_gain();
                close_static_loop(
                    &open,
                    &["front_wheel_force", "rear_wheel_force"],
                    &["pitch_accel"],
                    &faer::mat![[g], [-g]],
                )
            }
            _ => Ok(open),
        }
    }
}

impl QuarterCar {
    /// The state space `road` → outputs; refused when a field breaks its rule.
    pub fn state_space(&self) -> Result<StateSpace> {
        self.validate()?;
        StateSpace::from_mechanical(&self.mechanical())
    }
}

/// A model with every design realised once, default design first: the analyses of one report
/// share these systems instead of each rebuilding them.
#[derive(Debug, Clone)]
pub struct Realised<'m> {
    /// The model the systems come from.
    pub model: &'m Model,
    systems: Vec<(&'static str, StateSpace)>,
}

impl Model {
    /// Every design's state space ([`Model::state_space`], same refusals), built once.
    pub fn realise(&self) -> Result<Realised<'_>> {
        let systems = self
            .design_names()
            .into_iter()
            .map(|d| Ok((d, self.state_space(Some(d))?)))
            .collect::<Result<_>>()?;
        Ok(Realised {
            model: self,
            systems,
        })
    }
}

impl Realised<'_> {
    /// The system of a design (`None` = the default design), or the error
    /// [`Model::state_space`] gives for a name the model does not have.
    pub fn system(&self, design: Option<&str>) -> Result<&StateSpace> {
        let found = match design {
            None => self.systems.first(),
            Some(name) => self.systems.iter().find(|(d, _)| *d == name),
        };
        found.map(|(_, s)| s).ok_or_else(|| Error::UnknownDesign {
            name: design.unwrap_or_default().to_string(),
            vehicle: self.model.kind(),
            available: self.model.design_names().join(", "),
        })
    }

    /// (design name, system) in the model's order, default first.
    pub fn designs(&self) -> impl Iterator<Item = (&'static str, &StateSpace)> + '_ {
        self.systems.iter().map(|(d, s)| (*d, s))
    }
}
