//! The quarter car (2 DOF: body x_s, wheel x_u; road x_i), optionally with tyre damping.
//! The classic 2-DOF quarter car; file format in `model::file`.

use serde::{Deserialize, Serialize};

use crate::error::Result;
use crate::model::multibody::{Body, Contact, Dof, End, Multibody, OutputKind, OutputSpec, Spring};
use crate::second_order::{actuator_channel, DesignForm, MechanicalSystem};

/// Physical parameters of a quarter car, SI units.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct QuarterCar {
    /// Body mass on this corner, kg.
    pub sprung_mass_kg: f64,
    /// Wheel, hub and axle mass, kg.
    pub unsprung_mass_kg: f64,
    /// Suspension spring, N/m.
    pub spring_stiffness_n_per_m: f64,
    /// Suspension damper, N s/m (0 allowed).
    pub damping_n_s_per_m: f64,
    /// Tyre vertical stiffness, N/m.
    pub tyre_stiffness_n_per_m: f64,
    /// Tyre damping, N s/m (default 0).
    #[serde(default)]
    pub tyre_damping_n_s_per_m: f64,
}

/// Designs a quarter car offers (the passive suspension; controlled ones come with their issues).
pub const QUARTER_CAR_DESIGNS: &[&str] = &["passive"];

impl QuarterCar {
    /// [`QuarterCar::mechanical`] plus an `actuator_force` input between body and wheel.
    pub fn actuated_mechanical(&self) -> MechanicalSystem {
        self.mechanical()
            .with_force_input(actuator_channel(""), &[1.0, -1.0])
    }

    /// `M q'' + C q' + K q = K_i u + C_i u'` with q = (x_s, x_u), u = (x_i).
    /// Every field against the model file's rule (a car built in code is held to the same).
    pub fn validate(&self) -> Result<()> {
        crate::model::file::check_vehicle(
            &crate::model::Vehicle::QuarterCar(self.clone()),
            crate::model::file::BUILT_IN_CODE,
        )
    }

    /// The quarter car as bodies, a spring and a tyre: `body` (heave) on `suspension` over
    /// `wheel` (heave) on `tyre`, input `road`.
    pub fn multibody(&self) -> Multibody {
        use OutputKind as K;
        let o = |name, kind, body, desc| OutputSpec::point(name, kind, body, None, desc);
        let outputs = vec![
            o(
                "body_disp",
                K::Displacement,
                "body",
                "body (sprung mass) displacement x_s",
            ),
            o(
                "wheel_disp",
                K::Displacement,
                "wheel",
                "wheel (unsprung mass) displacement x_u",
            ),
            o("body_vel", K::Velocity, "body", "body velocity x_s'"),
            o("wheel_vel", K::Velocity, "wheel", "wheel velocity x_u'"),
            OutputSpec::of_spring(
                "travel_rate",
                K::DeflectionRate,
                "suspension",
                "suspension travel rate x_s' - x_u' (the damper's velocity)",
            ),
            o(
                "body_accel",
                K::Acceleration,
                "body",
                "body acceleration x_s''",
            ),
            o(
                "wheel_accel",
                K::Acceleration,
                "wheel",
                "wheel acceleration x_u''",
            ),
            OutputSpec::of_spring(
                "travel",
                K::Deflection,
                "suspension",
                "suspension travel x_s - x_u",
            ),
            OutputSpec::of_contact(
                "tyre_deflection",
                K::Deflection,
                "tyre",
                "tyre deflection x_u - x_i",
            ),
            OutputSpec::of_contact(
                "tyre_load",
                K::Force,
                "tyre",
                "dynamic tyre load k_t (x_i - x_u) + c_t (x_i' - x_u'), + = more load",
            ),
        ];
        Multibody {
            bodies: vec![
                Body::new(
                    "body",
                    self.sprung_mass_kg,
                    [0.0; 3],
                    [None; 3],
                    &[Dof::Heave],
                ),
                Body::new(
                    "wheel",
                    self.unsprung_mass_kg,
                    [0.0; 3],
                    [None; 3],
                    &[Dof::Heave],
                ),
            ],
            springs: vec![Spring::vertical(
                "suspension",
                "body",
                None,
                End::body("wheel"),
                self.spring_stiffness_n_per_m,
                self.damping_n_s_per_m,
            )],
            anti_roll_bars: vec![],
            contacts: vec![Contact::tyre(
                "tyre",
                "wheel",
                "road",
                None,
                self.tyre_stiffness_n_per_m,
                self.tyre_damping_n_s_per_m,
            )],
            actuators: vec![],
            outputs,
            default_outputs: false,
        }
    }

    /// The (one, passive) design's second-order form, the car validated first.
    ///
    /// # Errors
    /// The field the quarter car's check refuses.
    pub fn design_form(&self) -> Result<DesignForm> {
        self.validate()?;
        Ok(DesignForm {
            mechanical: self.mechanical(),
            feedback: None,
        })
    }

    /// M, C, K and the outputs of the quarter car, assembled from [`QuarterCar::multibody`]
    /// (unchecked: [`QuarterCar::state_space`] validates first).
    pub fn mechanical(&self) -> MechanicalSystem {
        let mut sys = self
            .multibody()
            .assemble_trusted()
            .with_dof_names(&[
                ("body_disp", "body displacement x_s"),
                ("wheel_disp", "wheel displacement x_u"),
            ])
            .system;
        sys.inputs[0].description = "road displacement under the tyre x_i".into();
        sys
    }
}
