//! Realisation: a design's form (`second_order::DesignForm`: M, C, K and the loop the model
//! declares) turned into its state space, the loop closed here. The model layer decides what a
//! design is; nothing here knows kinds of vehicle. The `impl` blocks extend the model types from
//! this layer, so `model` never imports `lti`: data flows model → second-order form → lti.

use crate::error::{Error, Result};
use crate::lti::{close_static_loop, StateSpace};
use crate::model::{HalfCar, HalfCarDesign, Model, QuarterCar};
use crate::second_order::DesignForm;

impl Model {
    /// The state space of a design (`None` = the default design: `passive` or `coupled`):
    /// [`Model::design_form`] realised. Refused when the model's time scales are too far apart
    /// to be resolved (`lti::scaling::check_resolvable`).
    ///
    /// # Errors
    /// [`Error::UnknownDesign`]; the field a vehicle's check refuses; [`Error::BadlyScaled`]
    /// when the time scales cannot be resolved in double precision.
    pub fn state_space(&self, design: Option<&str>) -> Result<StateSpace> {
        let sys = StateSpace::from_design(&self.design_form(design)?)?;
        crate::lti::scaling::check_resolvable(&sys)?;
        Ok(sys)
    }
}

impl HalfCar {
    /// The state space of a design with inputs `road_front`, `road_rear` ([`HalfCar::design_form`]
    /// realised); refused when a field breaks its rule ([`HalfCar::validate`]).
    pub fn state_space(&self, design: HalfCarDesign) -> Result<StateSpace> {
        StateSpace::from_design(&self.design_form(design)?)
    }
}

impl QuarterCar {
    /// The state space `road` → outputs; refused when a field breaks its rule.
    pub fn state_space(&self) -> Result<StateSpace> {
        StateSpace::from_design(&self.design_form()?)
    }
}

impl StateSpace {
    /// A design's state space: its second-order form realised, and its loop (if any) closed.
    pub fn from_design(form: &DesignForm) -> Result<StateSpace> {
        let open = StateSpace::from_mechanical(&form.mechanical)?;
        match &form.feedback {
            Some(f) => close_static_loop(&open, &f.actuators, &f.sensors, &f.gain),
            None => Ok(open),
        }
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
