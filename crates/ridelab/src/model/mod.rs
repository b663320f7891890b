//! Physical models: the model file, vehicles (quarter car, half car and its designs) and the
//! second-order mechanical form they share. State space and everything downstream live in `lti`.

pub mod file;
pub mod full_car;
pub mod half_car;
pub mod multibody;
pub mod quarter_car;
mod stream_read;
pub mod variation;

use std::collections::BTreeMap;

pub use full_car::{FullCar, Seat};
pub use half_car::{Corner, HalfCar, HalfCarDesign};
pub use multibody::{Multibody, RoadSite};
pub use quarter_car::{QuarterCar, QUARTER_CAR_DESIGNS};

use crate::channel::Label;
use crate::error::{Error, Result};
use crate::second_order::{DesignForm, MechanicalSystem};

/// The built-in default: Zhang et al. 2016, Table 1 (the same text as `data/zhang2016_table1.json`).
pub const ZHANG2016_JSON: &str = include_str!("../../../../data/zhang2016_table1.json");

/// A physical coordinate in which mode shapes are reported: an output name of the state space
/// (a displacement), the inertia that weighs its kinetic energy (kg, or kg m² for pitch), and
/// the mode kind it stands for when it carries the most energy of its group.
#[derive(Debug, Clone, PartialEq)]
pub struct ModalCoordinate {
    /// The displacement output that reads the coordinate.
    pub output: Label,
    /// The inertia weighing its kinetic energy (kg or kg m²).
    pub inertia: f64,
    /// Its group ("body", "wheel", "seat", or a multibody body's name).
    pub group: Label,
    /// The mode kind it names (e.g. "body_bounce").
    pub kind: Label,
}

/// A vehicle described by a model file.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum Vehicle {
    /// A 2-DOF quarter car.
    QuarterCar(QuarterCar),
    /// A 4-DOF half car (bounce, pitch, two wheels).
    HalfCar(HalfCar),
    /// A 7-DOF full car (bounce, roll, pitch, four wheels), 8 with a seat.
    FullCar(FullCar),
    /// Any vehicle as bodies, springs and contacts.
    Multibody(Multibody),
}

/// A parsed, validated model file.
#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    /// The model's name (the file's `name`, or the file name).
    pub name: String,
    /// Where the numbers come from (a paper, a table).
    pub source: Option<String>,
    /// Free text.
    pub notes: Option<String>,
    /// Field path → why the value was assumed (the paper does not give it).
    pub assumptions: BTreeMap<String, String>,
    /// The vehicle and its parameters.
    pub vehicle: Vehicle,
}

/// Seed 003's half car (`data/thuan_half_car.json`) and seed 002's rig (`data/patil2012_lab_rig.json`).
pub const THUAN_JSON: &str = include_str!("../../../../data/thuan_half_car.json");
/// Seed 002's rig as JSON text.
pub const PATIL2012_JSON: &str = include_str!("../../../../data/patil2012_lab_rig.json");

impl Model {
    /// Seed 003's passive half car (Thuan, Tables 1–3).
    pub fn thuan() -> Model {
        Model::from_json_str(THUAN_JSON, "built-in thuan_half_car.json")
            .expect("the built-in model is valid")
    }

    /// Seed 002's laboratory quarter-car rig (Patil & Joshi 2012).
    pub fn patil2012() -> Model {
        Model::from_json_str(PATIL2012_JSON, "built-in patil2012_lab_rig.json")
            .expect("the built-in model is valid")
    }

    /// Zhang et al. 2016, Table 1: the half car of the coupling study.
    pub fn zhang2016() -> Model {
        Model::from_json_str(ZHANG2016_JSON, "built-in zhang2016_table1.json")
            .expect("the built-in model is valid")
    }

    /// "quarter car" or "half car".
    pub fn kind(&self) -> &'static str {
        match self.vehicle {
            Vehicle::QuarterCar(_) => "quarter car",
            Vehicle::HalfCar(_) => "half car",
            Vehicle::FullCar(_) => "full car",
            Vehicle::Multibody(_) => "multibody vehicle",
        }
    }

    /// True when the road inputs lie on two tracks, left and right (a full car, any multibody
    /// model); a quarter or half car runs on one track, its rear reading the front's road later.
    pub fn on_two_tracks(&self) -> bool {
        matches!(self.vehicle, Vehicle::FullCar(_) | Vehicle::Multibody(_))
    }

    /// The designs this model offers, default first.
    pub fn design_names(&self) -> Vec<&'static str> {
        match self.vehicle {
            Vehicle::QuarterCar(_) => QUARTER_CAR_DESIGNS.to_vec(),
            Vehicle::HalfCar(_) => HalfCarDesign::ALL.iter().map(|d| d.name()).collect(),
            Vehicle::FullCar(_) | Vehicle::Multibody(_) => vec!["passive"],
        }
    }

    /// The physical coordinates of mode shapes: (x_g, φ, x_uf, x_ur) or (x_s, x_u).
    pub fn modal_coordinates(&self) -> Vec<ModalCoordinate> {
        let c = |output: &'static str, inertia, group: &'static str, kind: &'static str| {
            ModalCoordinate {
                output: output.into(),
                inertia,
                group: group.into(),
                kind: kind.into(),
            }
        };
        match &self.vehicle {
            Vehicle::QuarterCar(q) => vec![
                c("body_disp", q.sprung_mass_kg, "body", "body"),
                c("wheel_disp", q.unsprung_mass_kg, "wheel", "wheel_hop"),
            ],
            Vehicle::HalfCar(h) => vec![
                c("body_disp", h.body_mass_kg, "body", "body_bounce"),
                c("pitch", h.pitch_inertia_kg_m2, "body", "body_pitch"),
                c(
                    "front_wheel_disp",
                    h.front.unsprung_mass_kg,
                    "wheel",
                    "front_wheel_hop",
                ),
                c(
                    "rear_wheel_disp",
                    h.rear.unsprung_mass_kg,
                    "wheel",
                    "rear_wheel_hop",
                ),
            ],
            Vehicle::FullCar(f) => {
                let mut v = vec![
                    c("body_disp", f.body_mass_kg, "body", "body_bounce"),
                    c("roll", f.roll_inertia_kg_m2, "body", "body_roll"),
                    c("pitch", f.pitch_inertia_kg_m2, "body", "body_pitch"),
                ];
                for (name, _, _) in full_car::CORNERS {
                    v.push(ModalCoordinate {
                        output: format!("{name}_wheel_disp").into(),
                        inertia: f.corner(name).unsprung_mass_kg,
                        group: "wheel".into(),
                        kind: format!("{name}_wheel_hop").into(),
                    });
                }
                if let Some(s) = &f.seat {
                    v.push(c("seat_disp", s.mass_kg, "seat", "seat"));
                }
                v
            }
            Vehicle::Multibody(m) => m.modal_coordinates(),
        }
    }

    /// The same model with every damper (suspension and tyre) removed: its modes are the
    /// undamped modes, the solutions of K φ = ω² M φ (with the design's feedback, if any).
    pub fn without_damping(&self) -> Model {
        let mut m = self.clone();
        match &mut m.vehicle {
            Vehicle::QuarterCar(q) => {
                q.damping_n_s_per_m = 0.0;
                q.tyre_damping_n_s_per_m = 0.0;
            }
            Vehicle::HalfCar(h) => {
                for c in [&mut h.front, &mut h.rear] {
                    c.damping_n_s_per_m = 0.0;
                    c.tyre_damping_n_s_per_m = 0.0;
                }
            }
            Vehicle::FullCar(f) => {
                for c in [
                    &mut f.front_left,
                    &mut f.front_right,
                    &mut f.rear_left,
                    &mut f.rear_right,
                ] {
                    c.damping_n_s_per_m = 0.0;
                    c.tyre_damping_n_s_per_m = 0.0;
                }
                if let Some(s) = &mut f.seat {
                    s.damping_n_s_per_m = 0.0;
                }
            }
            Vehicle::Multibody(mb) => *mb = mb.without_damping(),
        }
        m
    }

    /// Static tyre load per `*tyre_load` output, N (g = 9.80665 m/s²): the body's weight
    /// shared by the axles in proportion to the CG position, plus the wheel's own weight.
    pub fn static_tyre_loads_n(&self) -> Vec<(Label, f64)> {
        const G: f64 = 9.80665;
        match &self.vehicle {
            Vehicle::QuarterCar(q) => {
                vec![(
                    "tyre_load".into(),
                    (q.sprung_mass_kg + q.unsprung_mass_kg) * G,
                )]
            }
            Vehicle::HalfCar(h) => {
                let (msf, msr) = h.equivalent_sprung_masses_kg();
                vec![
                    (
                        "front_tyre_load".into(),
                        (msf + h.front.unsprung_mass_kg) * G,
                    ),
                    ("rear_tyre_load".into(), (msr + h.rear.unsprung_mass_kg) * G),
                ]
            }
            Vehicle::FullCar(f) => f
                .multibody()
                .static_contact_loads_n(G)
                .into_iter()
                .map(|(tyre, n)| (tyre.replace("_tyre", "_tyre_load").into(), n))
                .collect(),
            Vehicle::Multibody(m) => m
                .static_contact_loads_n(G)
                .into_iter()
                .map(|(c, n)| (format!("{c}_force").into(), n))
                .collect(),
        }
    }

    /// (a, b): CG to front and rear axle, for half cars (pitch-centre positions).
    pub fn axle_distances_m(&self) -> Option<(f64, f64)> {
        match &self.vehicle {
            Vehicle::HalfCar(h) => Some((h.cg_to_front_axle_m, h.cg_to_rear_axle_m)),
            _ => None,
        }
    }

    /// A design's second-order form and the loop that closes it (`None` = the default design:
    /// `passive`, or `coupled` for a half car), the model validated first: what
    /// `Model::state_space` realises.
    ///
    /// # Errors
    /// [`Error::UnknownDesign`] for a name the vehicle does not offer; the field a vehicle's
    /// check refuses.
    pub fn design_form(&self, design: Option<&str>) -> Result<DesignForm> {
        match &self.vehicle {
            Vehicle::QuarterCar(q) => match design {
                None | Some("passive") => q.design_form(),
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
                h.design_form(d)
            }
            Vehicle::FullCar(_) | Vehicle::Multibody(_) => match design {
                None | Some("passive") => Ok(DesignForm {
                    mechanical: self.mechanical()?,
                    feedback: None,
                }),
                Some(other) => Err(Error::UnknownDesign {
                    name: other.to_string(),
                    vehicle: self.kind(),
                    available: "passive".into(),
                }),
            },
        }
    }

    /// The second-order form of a full car or multibody model (validated first).
    pub fn mechanical(&self) -> Result<MechanicalSystem> {
        file::check_vehicle(&self.vehicle, file::BUILT_IN_CODE)?;
        Ok(self.assembled()?.system)
    }

    /// The assembled multibody form (quarter and half cars as their multibody builders give).
    pub fn assembled(&self) -> Result<multibody::Assembled> {
        Ok(match &self.vehicle {
            Vehicle::QuarterCar(q) => q.multibody().assemble_trusted(),
            Vehicle::HalfCar(h) => h.multibody().assemble_trusted(),
            Vehicle::FullCar(f) => f
                .multibody()
                .assemble_trusted()
                .with_dof_names(&f.dof_names()),
            Vehicle::Multibody(m) => m.assemble_trusted(),
        })
    }

    /// Where each road input is sampled (x forward, y left of the cg), in input order. Quarter
    /// and half cars run on one track through the centre.
    pub fn road_sites(&self) -> Result<Vec<RoadSite>> {
        Ok(self.assembled()?.sites)
    }
}
