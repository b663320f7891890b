//! The quarter car (2 DOF: body x_s, wheel x_u; road x_i), optionally with tyre damping.
//! Equations in `../shared/notes/models.md` §1; file format in `model::file`.

use faer::Mat;
use serde::{Deserialize, Serialize};

use crate::channel::Channel;
use crate::error::Result;
use crate::lti::StateSpace;
use crate::model::mechanical::{actuator_channel, MechanicalSystem, OutputDef};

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

    /// The state space `road` → outputs; refused when a field breaks its rule.
    pub fn state_space(&self) -> Result<StateSpace> {
        self.validate()?;
        StateSpace::from_mechanical(&self.mechanical())
    }

    /// M, C, K and the outputs of the quarter car (unchecked: [`QuarterCar::state_space`]
    /// validates first).
    pub fn mechanical(&self) -> MechanicalSystem {
        let (ms, mu) = (self.sprung_mass_kg, self.unsprung_mass_kg);
        let (ks, cs) = (self.spring_stiffness_n_per_m, self.damping_n_s_per_m);
        let (kt, ct) = (self.tyre_stiffness_n_per_m, self.tyre_damping_n_s_per_m);
        let out = |name: &'static str, unit: &'static str, desc: &'static str| {
            OutputDef::new(Channel::new(name, unit, desc), 2, 1)
        };
        let outputs = vec![
            out("body_disp", "m", "body (sprung mass) displacement x_s").on_disp(&[1.0, 0.0]),
            out("wheel_disp", "m", "wheel (unsprung mass) displacement x_u").on_disp(&[0.0, 1.0]),
            out("body_vel", "m/s", "body velocity x_s'").on_vel(&[1.0, 0.0]),
            out("wheel_vel", "m/s", "wheel velocity x_u'").on_vel(&[0.0, 1.0]),
            out(
                "travel_rate",
                "m/s",
                "suspension travel rate x_s' - x_u' (the damper's velocity)",
            )
            .on_vel(&[1.0, -1.0]),
            out("body_accel", "m/s^2", "body acceleration x_s''").on_accel(&[1.0, 0.0]),
            out("wheel_accel", "m/s^2", "wheel acceleration x_u''").on_accel(&[0.0, 1.0]),
            out("travel", "m", "suspension travel x_s - x_u").on_disp(&[1.0, -1.0]),
            out("tyre_deflection", "m", "tyre deflection x_u - x_i")
                .on_disp(&[0.0, 1.0])
                .on_input(&[-1.0]),
            out(
                "tyre_load",
                "N",
                "dynamic tyre load k_t (x_i - x_u) + c_t (x_i' - x_u'), + = more load",
            )
            .on_disp(&[0.0, -kt])
            .on_vel(&[0.0, -ct])
            .on_input(&[kt])
            .on_input_rate(&[ct]),
        ];
        MechanicalSystem {
            dofs: vec![
                Channel::new("body_disp", "m", "body displacement x_s"),
                Channel::new("wheel_disp", "m", "wheel displacement x_u"),
            ],
            inputs: vec![Channel::new(
                "road",
                "m",
                "road displacement under the tyre x_i",
            )],
            outputs,
            mass: faer::mat![[ms, 0.0], [0.0, mu]],
            damping: faer::mat![[cs, -cs], [-cs, cs + ct]],
            stiffness: faer::mat![[ks, -ks], [-ks, ks + kt]],
            input_stiffness: Mat::from_fn(2, 1, |i, _| if i == 1 { kt } else { 0.0 }),
            input_damping: Mat::from_fn(2, 1, |i, _| if i == 1 { ct } else { 0.0 }),
        }
    }
}
