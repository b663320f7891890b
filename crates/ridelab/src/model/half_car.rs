//! The half car (4 DOF: bounce x_g, pitch φ, front and rear wheel hop) and the three designs of
//! Zhang et al. 2016: `coupled` (eqs. 2–5), `dual_damper` (eq. 16 with controller eq. 19) and
//! `ideal_decoupled` (eq. 18); docs/model-files.md says how each design is built.
//!
//! Conventions: upward positive, pitch positive nose-down, so the body points above the axles are
//! x_sf = x_g − aφ and x_sr = x_g + bφ; travel = body point − wheel; tyre deflection = wheel − road.

use std::fmt;
use std::str::FromStr;

use faer::Mat;
use serde::{Deserialize, Serialize};

use crate::channel::Channel;
use crate::error::{Error, Result};
use crate::model::multibody::{Body, Contact, Dof, End, Multibody, Spring};
use crate::second_order::{
    actuator_channel, DesignForm, MechanicalSystem, OutputDef, OutputFeedback,
};

/// One axle's suspension and tyre, SI units.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Corner {
    /// Wheel, hub and axle mass on this axle, kg.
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

/// Physical parameters of a half car, SI units.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HalfCar {
    /// Sprung (body) mass M_g, kg.
    pub body_mass_kg: f64,
    /// Body pitch inertia J_φ about the CG, kg m².
    pub pitch_inertia_kg_m2: f64,
    /// a: CG to the front axle, m.
    pub cg_to_front_axle_m: f64,
    /// b: CG to the rear axle, m.
    pub cg_to_rear_axle_m: f64,
    /// The front axle's suspension and tyre.
    pub front: Corner,
    /// The rear axle's suspension and tyre.
    pub rear: Corner,
    /// Gain g of the dual-damper controller F_uf = −F_ur = g φ''; default K_c.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dual_damper_gain_kg_m: Option<f64>,
}

/// The half-car designs compared in the report.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum HalfCarDesign {
    /// The conventional half car, Zhang eqs. (2)–(5).
    Coupled,
    /// Eq. (16) with the unsprung-mass dampers commanded F_uf = g φ'', F_ur = −g φ'' (eq. 19).
    DualDamper,
    /// Eq. (18): two independent quarter cars with sprung masses b/L·M_g and a/L·M_g.
    IdealDecoupled,
}

impl HalfCarDesign {
    /// Every design, in the report's order.
    pub const ALL: [HalfCarDesign; 3] = [
        HalfCarDesign::Coupled,
        HalfCarDesign::DualDamper,
        HalfCarDesign::IdealDecoupled,
    ];

    /// The name the CLI and model files use.
    pub fn name(self) -> &'static str {
        match self {
            HalfCarDesign::Coupled => "coupled",
            HalfCarDesign::DualDamper => "dual_damper",
            HalfCarDesign::IdealDecoupled => "ideal_decoupled",
        }
    }

    /// The label plots and tables print (with Zhang's equation numbers).
    pub fn label(self) -> &'static str {
        match self {
            HalfCarDesign::Coupled => "coupled (eqs. 2-5)",
            HalfCarDesign::DualDamper => "dual damper, g = K_c (eqs. 16, 19)",
            HalfCarDesign::IdealDecoupled => "ideal decoupled (eq. 18)",
        }
    }
}

impl fmt::Display for HalfCarDesign {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for HalfCarDesign {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        HalfCarDesign::ALL
            .into_iter()
            .find(|d| d.name() == s)
            .ok_or_else(|| Error::UnknownDesign {
                name: s.to_string(),
                vehicle: "half car",
                available: HalfCarDesign::ALL.map(|d| d.name()).join(", "),
            })
    }
}

impl HalfCar {
    /// a + b, m.
    pub fn wheelbase_m(&self) -> f64 {
        self.cg_to_front_axle_m + self.cg_to_rear_axle_m
    }

    /// K_c = (a b M_g − J_φ)/(a + b), kg·m: the gain of the coupled damping force F_c = K_c φ''.
    pub fn coupling_coefficient_kg_m(&self) -> f64 {
        let (a, b) = (self.cg_to_front_axle_m, self.cg_to_rear_axle_m);
        (a * b * self.body_mass_kg - self.pitch_inertia_kg_m2) / (a + b)
    }

    /// DI = J_φ/(M_g a b); front and rear are uncoupled exactly when DI = 1.
    pub fn dynamic_index(&self) -> f64 {
        self.pitch_inertia_kg_m2
            / (self.body_mass_kg * self.cg_to_front_axle_m * self.cg_to_rear_axle_m)
    }

    /// The gain the dual-damper design uses: the file's override, else K_c.
    pub fn dual_damper_gain(&self) -> f64 {
        self.dual_damper_gain_kg_m
            .unwrap_or_else(|| self.coupling_coefficient_kg_m())
    }

    /// Equivalent sprung masses (m_sf, m_sr) = (b/L·M_g, a/L·M_g) of eq. (18).
    pub fn equivalent_sprung_masses_kg(&self) -> (f64, f64) {
        let l = self.wheelbase_m();
        (
            self.cg_to_rear_axle_m / l * self.body_mass_kg,
            self.cg_to_front_axle_m / l * self.body_mass_kg,
        )
    }

    /// A design's second-order form and its loop, the car validated first ([`HalfCar::validate`]):
    /// `dual_damper` drives the two wheel-force inputs from the pitch acceleration,
    /// F_uf = G φ'' and F_ur = −G φ'' with G = [`HalfCar::dual_damper_gain`] (Zhang eq. 19).
    ///
    /// # Errors
    /// The field [`HalfCar::validate`] refuses.
    pub fn design_form(&self, design: HalfCarDesign) -> Result<DesignForm> {
        self.validate()?;
        let feedback = (design == HalfCarDesign::DualDamper).then(|| {
            let g = self.dual_damper_gain();
            OutputFeedback {
                actuators: vec!["front_wheel_force", "rear_wheel_force"],
                sensors: vec!["pitch_accel"],
                gain: faer::mat![[g], [-g]],
            }
        });
        Ok(DesignForm {
            mechanical: self.mechanical(design),
            feedback,
        })
    }

    /// The second-order model of a design. `dual_damper` is the coupled car plus two wheel-force
    /// inputs (`front_wheel_force`, `rear_wheel_force`); [`HalfCar::design_form`] adds its loop.
    pub fn mechanical(&self, design: HalfCarDesign) -> MechanicalSystem {
        match design {
            HalfCarDesign::Coupled => self.coupled_mechanical(),
            HalfCarDesign::DualDamper => self
                .coupled_mechanical()
                .with_force_input(
                    Channel::new(
                        "front_wheel_force",
                        "N",
                        "force on the front wheel, reacting on the road",
                    ),
                    &[0.0, 0.0, 1.0, 0.0],
                )
                .with_force_input(
                    Channel::new(
                        "rear_wheel_force",
                        "N",
                        "force on the rear wheel, reacting on the road",
                    ),
                    &[0.0, 0.0, 0.0, 1.0],
                ),
            HalfCarDesign::IdealDecoupled => self.decoupled_mechanical(),
        }
    }

    /// The coupled car plus `front_actuator_force` and `rear_actuator_force` inputs between each
    /// axle's body point and wheel (along the travel vectors t_f, t_r).
    pub fn actuated_mechanical(&self) -> MechanicalSystem {
        let (a, b) = (self.cg_to_front_axle_m, self.cg_to_rear_axle_m);
        self.coupled_mechanical()
            .with_force_input(actuator_channel("front_"), &[1.0, -a, -1.0, 0.0])
            .with_force_input(actuator_channel("rear_"), &[1.0, b, 0.0, -1.0])
    }

    /// Every field against the model file's rule (a car built in code is held to the same).
    pub fn validate(&self) -> Result<()> {
        crate::model::file::check_vehicle(
            &crate::model::Vehicle::HalfCar(self.clone()),
            crate::model::file::BUILT_IN_CODE,
        )
    }

    /// The half car as bodies, springs and tyres: `body` (heave, pitch) on `front_suspension`
    /// at x = a and `rear_suspension` at x = −b over `front_wheel` and `rear_wheel` (heave) on
    /// `front_tyre` and `rear_tyre`, inputs `road_front`, `road_rear`; default outputs on.
    pub fn multibody(&self) -> Multibody {
        let (a, b) = (self.cg_to_front_axle_m, self.cg_to_rear_axle_m);
        let (f, r) = (&self.front, &self.rear);
        let heave = [Dof::Heave];
        Multibody {
            bodies: vec![
                Body::new(
                    "body",
                    self.body_mass_kg,
                    [0.0; 3],
                    [None, Some(self.pitch_inertia_kg_m2), None],
                    &[Dof::Heave, Dof::Pitch],
                ),
                Body::new(
                    "front_wheel",
                    f.unsprung_mass_kg,
                    [a, 0.0, 0.0],
                    [None; 3],
                    &heave,
                ),
                Body::new(
                    "rear_wheel",
                    r.unsprung_mass_kg,
                    [-b, 0.0, 0.0],
                    [None; 3],
                    &heave,
                ),
            ],
            springs: vec![
                Spring::vertical(
                    "front_suspension",
                    "body",
                    Some([a, 0.0, 0.0]),
                    End::body("front_wheel"),
                    f.spring_stiffness_n_per_m,
                    f.damping_n_s_per_m,
                ),
                Spring::vertical(
                    "rear_suspension",
                    "body",
                    Some([-b, 0.0, 0.0]),
                    End::body("rear_wheel"),
                    r.spring_stiffness_n_per_m,
                    r.damping_n_s_per_m,
                ),
            ],
            anti_roll_bars: vec![],
            contacts: vec![
                Contact::tyre(
                    "front_tyre",
                    "front_wheel",
                    "road_front",
                    None,
                    f.tyre_stiffness_n_per_m,
                    f.tyre_damping_n_s_per_m,
                ),
                Contact::tyre(
                    "rear_tyre",
                    "rear_wheel",
                    "road_rear",
                    None,
                    r.tyre_stiffness_n_per_m,
                    r.tyre_damping_n_s_per_m,
                ),
            ],
            actuators: vec![],
            outputs: vec![],
            default_outputs: true,
        }
    }

    /// Eqs. (2)–(5): M, C, K, K_i, C_i assembled from [`HalfCar::multibody`], with the named
    /// outputs of [`HalfCar::outputs`] (the same for every design).
    fn coupled_mechanical(&self) -> MechanicalSystem {
        let mut mb = self.multibody();
        mb.default_outputs = false;
        let mut sys = mb
            .assemble_trusted()
            .with_dof_names(&[
                ("body_disp", "body centre bounce x_g"),
                ("pitch", "body pitch φ, + = nose down"),
                ("front_wheel_disp", "front wheel x_uf"),
                ("rear_wheel_disp", "rear wheel x_ur"),
            ])
            .system;
        sys.inputs = road_inputs();
        sys.outputs = self.outputs(&IDENTITY);
        sys
    }

    fn decoupled_mechanical(&self) -> MechanicalSystem {
        let (a, b) = (self.cg_to_front_axle_m, self.cg_to_rear_axle_m);
        let l = a + b;
        let (f, r) = (&self.front, &self.rear);
        let (msf, msr) = self.equivalent_sprung_masses_kg();
        // q = (x_sf, x_sr, x_uf, x_ur): corner c ∈ {0: front, 1: rear} couples q[c] and q[2 + c].
        let corner_matrix = |spring: [f64; 2], tyre: [f64; 2]| {
            Mat::from_fn(4, 4, |i, j| {
                let (ci, cj) = (i % 2, j % 2);
                if ci != cj {
                    return 0.0;
                }
                let s = spring[ci];
                match (i < 2, j < 2) {
                    (true, true) => s,
                    (false, false) => s + tyre[ci],
                    _ => -s,
                }
            })
        };
        // Physical coordinates (x_g, φ, x_uf, x_ur) in terms of q.
        let to_physical = [
            [b / l, a / l, 0.0, 0.0],
            [-1.0 / l, 1.0 / l, 0.0, 0.0],
            [0.0, 0.0, 1.0, 0.0],
            [0.0, 0.0, 0.0, 1.0],
        ];
        let masses = [msf, msr, f.unsprung_mass_kg, r.unsprung_mass_kg];
        MechanicalSystem {
            dofs: vec![
                Channel::new("front_body_disp", "m", "front quarter-car body x_sf"),
                Channel::new("rear_body_disp", "m", "rear quarter-car body x_sr"),
                Channel::new("front_wheel_disp", "m", "front wheel x_uf"),
                Channel::new("rear_wheel_disp", "m", "rear wheel x_ur"),
            ],
            inputs: road_inputs(),
            outputs: self.outputs(&to_physical),
            mass: Mat::from_fn(4, 4, |i, j| if i == j { masses[i] } else { 0.0 }),
            damping: corner_matrix(
                [f.damping_n_s_per_m, r.damping_n_s_per_m],
                [f.tyre_damping_n_s_per_m, r.tyre_damping_n_s_per_m],
            ),
            stiffness: corner_matrix(
                [f.spring_stiffness_n_per_m, r.spring_stiffness_n_per_m],
                [f.tyre_stiffness_n_per_m, r.tyre_stiffness_n_per_m],
            ),
            input_stiffness: road_matrix(f.tyre_stiffness_n_per_m, r.tyre_stiffness_n_per_m),
            input_damping: road_matrix(f.tyre_damping_n_s_per_m, r.tyre_damping_n_s_per_m),
        }
    }

    /// The named outputs, written in physical coordinates p = (x_g, φ, x_uf, x_ur) and mapped
    /// to the design's q through `to_physical` (p = T q).
    fn outputs(&self, to_physical: &[[f64; 4]; 4]) -> Vec<OutputDef> {
        let (a, b) = (self.cg_to_front_axle_m, self.cg_to_rear_axle_m);
        let (ktf, ktr) = (
            self.front.tyre_stiffness_n_per_m,
            self.rear.tyre_stiffness_n_per_m,
        );
        let (ctf, ctr) = (
            self.front.tyre_damping_n_s_per_m,
            self.rear.tyre_damping_n_s_per_m,
        );
        // Coefficients that cancel analytically (x_sr = x_g + bφ has no x_sf term in the
        // decoupled design) leave 1-ulp residues; snap them to the exact zero they are.
        let q = |p: [f64; 4]| -> [f64; 4] {
            let row: [f64; 4] =
                std::array::from_fn(|j| (0..4).map(|i| p[i] * to_physical[i][j]).sum());
            let scale = row.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            row.map(|v| {
                if v.abs() <= 8.0 * f64::EPSILON * scale {
                    0.0
                } else {
                    v
                }
            })
        };
        let out = |name: &'static str, unit: &'static str, desc: &'static str| {
            OutputDef::new(Channel::new(name, unit, desc), 4, 2)
        };
        let g = [1.0, 0.0, 0.0, 0.0];
        let phi = [0.0, 1.0, 0.0, 0.0];
        let sf = [1.0, -a, 0.0, 0.0];
        let sr = [1.0, b, 0.0, 0.0];
        let uf = [0.0, 0.0, 1.0, 0.0];
        let ur = [0.0, 0.0, 0.0, 1.0];
        let df = [1.0, -a, -1.0, 0.0];
        let dr = [1.0, b, 0.0, -1.0];
        let scaled = |p: [f64; 4], s: f64| p.map(|v| v * s);
        vec![
            out("body_disp", "m", "body centre displacement x_g").on_disp(&q(g)),
            out("pitch", "rad", "pitch angle φ, + = nose down").on_disp(&q(phi)),
            out(
                "front_body_disp",
                "m",
                "body above the front axle x_sf = x_g - aφ",
            )
            .on_disp(&q(sf)),
            out(
                "rear_body_disp",
                "m",
                "body above the rear axle x_sr = x_g + bφ",
            )
            .on_disp(&q(sr)),
            out("front_wheel_disp", "m", "front wheel displacement x_uf").on_disp(&q(uf)),
            out("rear_wheel_disp", "m", "rear wheel displacement x_ur").on_disp(&q(ur)),
            out("body_vel", "m/s", "body centre velocity x_g'").on_vel(&q(g)),
            out("pitch_rate", "rad/s", "pitch rate φ'").on_vel(&q(phi)),
            out(
                "front_body_vel",
                "m/s",
                "velocity of the body above the front axle",
            )
            .on_vel(&q(sf)),
            out(
                "rear_body_vel",
                "m/s",
                "velocity of the body above the rear axle",
            )
            .on_vel(&q(sr)),
            out("front_wheel_vel", "m/s", "front wheel velocity x_uf'").on_vel(&q(uf)),
            out("rear_wheel_vel", "m/s", "rear wheel velocity x_ur'").on_vel(&q(ur)),
            out(
                "front_travel_rate",
                "m/s",
                "front suspension travel rate x_sf' - x_uf' (the damper's velocity)",
            )
            .on_vel(&q(df)),
            out(
                "rear_travel_rate",
                "m/s",
                "rear suspension travel rate x_sr' - x_ur' (the damper's velocity)",
            )
            .on_vel(&q(dr)),
            out("body_accel", "m/s^2", "body centre acceleration x_g''").on_accel(&q(g)),
            out("pitch_accel", "rad/s^2", "pitch acceleration φ''").on_accel(&q(phi)),
            out(
                "front_body_accel",
                "m/s^2",
                "acceleration of the body above the front axle",
            )
            .on_accel(&q(sf)),
            out(
                "rear_body_accel",
                "m/s^2",
                "acceleration of the body above the rear axle",
            )
            .on_accel(&q(sr)),
            out("front_wheel_accel", "m/s^2", "front wheel acceleration").on_accel(&q(uf)),
            out("rear_wheel_accel", "m/s^2", "rear wheel acceleration").on_accel(&q(ur)),
            out("front_travel", "m", "front suspension travel x_sf - x_uf").on_disp(&q(df)),
            out("rear_travel", "m", "rear suspension travel x_sr - x_ur").on_disp(&q(dr)),
            out(
                "front_tyre_deflection",
                "m",
                "front tyre deflection x_uf - x_if",
            )
            .on_disp(&q(uf))
            .on_input(&[-1.0, 0.0]),
            out(
                "rear_tyre_deflection",
                "m",
                "rear tyre deflection x_ur - x_ir",
            )
            .on_disp(&q(ur))
            .on_input(&[0.0, -1.0]),
            out(
                "front_tyre_load",
                "N",
                "front dynamic tyre load k_t (x_if - x_uf) + c_t (x_if' - x_uf')",
            )
            .on_disp(&q(scaled(uf, -ktf)))
            .on_vel(&q(scaled(uf, -ctf)))
            .on_input(&[ktf, 0.0])
            .on_input_rate(&[ctf, 0.0]),
            out(
                "rear_tyre_load",
                "N",
                "rear dynamic tyre load k_t (x_ir - x_ur) + c_t (x_ir' - x_ur')",
            )
            .on_disp(&q(scaled(ur, -ktr)))
            .on_vel(&q(scaled(ur, -ctr)))
            .on_input(&[0.0, ktr])
            .on_input_rate(&[0.0, ctr]),
        ]
    }
}

const IDENTITY: [[f64; 4]; 4] = [
    [1.0, 0.0, 0.0, 0.0],
    [0.0, 1.0, 0.0, 0.0],
    [0.0, 0.0, 1.0, 0.0],
    [0.0, 0.0, 0.0, 1.0],
];

fn road_matrix(front: f64, rear: f64) -> Mat<f64> {
    Mat::from_fn(4, 2, |i, j| match (i, j) {
        (2, 0) => front,
        (3, 1) => rear,
        _ => 0.0,
    })
}

fn road_inputs() -> Vec<Channel> {
    vec![
        Channel::new(
            "road_front",
            "m",
            "road displacement under the front tyre x_if",
        ),
        Channel::new(
            "road_rear",
            "m",
            "road displacement under the rear tyre x_ir",
        ),
    ]
}
