//! Physical models: the model file, vehicles (quarter car, half car and its designs) and the
//! second-order mechanical form they share. State space and everything downstream live in `lti`.

pub mod file;
pub mod half_car;
pub mod mechanical;
pub mod quarter_car;

use std::collections::BTreeMap;

pub use half_car::{Corner, HalfCar, HalfCarDesign};
pub use mechanical::{MechanicalSystem, OutputDef};
pub use quarter_car::{QuarterCar, QUARTER_CAR_DESIGNS};

use crate::error::{Error, Result};
use crate::lti::StateSpace;

/// The built-in default: Zhang et al. 2016, Table 1 (the same text as `data/zhang2016_table1.json`).
pub const ZHANG2016_JSON: &str = include_str!("../../data/zhang2016_table1.json");

/// A vehicle described by a model file.
#[derive(Debug, Clone, PartialEq)]
pub enum Vehicle {
    QuarterCar(QuarterCar),
    HalfCar(HalfCar),
}

/// A parsed, validated model file.
#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    pub name: String,
    pub source: Option<String>,
    pub notes: Option<String>,
    /// Field path → why the value was assumed (the paper does not give it).
    pub assumptions: BTreeMap<String, String>,
    pub vehicle: Vehicle,
}

impl Model {
    /// Zhang et al. 2016, Table 1: the half car of the coupling study.
    pub fn zhang2016() -> Model {
        Model::from_json_str(ZHANG2016_JSON, "built-in zhang2016_table1.json")
            .expect("the built-in model is valid")
    }

    pub fn kind(&self) -> &'static str {
        match self.vehicle {
            Vehicle::QuarterCar(_) => "quarter car",
            Vehicle::HalfCar(_) => "half car",
        }
    }

    /// The designs this model offers, default first.
    pub fn design_names(&self) -> Vec<&'static str> {
        match self.vehicle {
            Vehicle::QuarterCar(_) => QUARTER_CAR_DESIGNS.to_vec(),
            Vehicle::HalfCar(_) => HalfCarDesign::ALL.iter().map(|d| d.name()).collect(),
        }
    }

    /// The state space of a design (`None` = the default design: `passive` or `coupled`).
    pub fn state_space(&self, design: Option<&str>) -> Result<StateSpace> {
        match &self.vehicle {
            Vehicle::QuarterCar(q) => match design {
                None | Some("passive") => StateSpace::from_mechanical(&q.mechanical()),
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
        }
    }
}
