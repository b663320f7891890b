//! The full car (7 DOF: bounce, roll, pitch and four wheels; 8 with a seat), a thin builder
//! over `model::multibody`. Corners use the half car's keys; anti-roll bars act on the
//! difference of left and right suspension travel; the optional seat (seat and driver as one
//! mass) sits on a spring-damper above the body point (x_m, y_m) from the cg.

use serde::{Deserialize, Serialize};

use crate::model::half_car::Corner;
use crate::model::multibody::{
    AntiRollBar, Body, Contact, Dof, End, Multibody, OutputKind, OutputSpec, Rotation, Spring,
    Track,
};

/// The seat and its driver as one mass on a vertical spring-damper.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Seat {
    /// Seat and driver, kg.
    pub mass_kg: f64,
    /// Seat cushion and suspension, N/m.
    pub stiffness_n_per_m: f64,
    /// N s/m.
    pub damping_n_s_per_m: f64,
    /// Where on the body, m forward of the cg.
    pub x_m: f64,
    /// m left of the cg (+ = left).
    pub y_m: f64,
}

/// Physical parameters of a full car, SI units.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FullCar {
    /// Sprung mass, kg.
    pub body_mass_kg: f64,
    /// Roll inertia about the cg, kg m².
    pub roll_inertia_kg_m2: f64,
    /// Pitch inertia about the cg, kg m².
    pub pitch_inertia_kg_m2: f64,
    /// a, m.
    pub cg_to_front_axle_m: f64,
    /// b, m.
    pub cg_to_rear_axle_m: f64,
    /// Front track width, m.
    pub front_track_m: f64,
    /// Rear track width, m.
    pub rear_track_m: f64,
    /// Front-left corner.
    pub front_left: Corner,
    /// Front-right corner.
    pub front_right: Corner,
    /// Rear-left corner.
    pub rear_left: Corner,
    /// Rear-right corner.
    pub rear_right: Corner,
    /// Front anti-roll bar: force k (travel_left − travel_right), N/m (default 0).
    #[serde(default)]
    pub front_anti_roll_bar_n_per_m: f64,
    /// Rear anti-roll bar, N/m (default 0).
    #[serde(default)]
    pub rear_anti_roll_bar_n_per_m: f64,
    /// The seat, when the driver is modelled.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seat: Option<Seat>,
}

/// The corners in input order: (name, left?, front?).
pub const CORNERS: [(&str, bool, bool); 4] = [
    ("front_left", true, true),
    ("front_right", false, true),
    ("rear_left", true, false),
    ("rear_right", false, false),
];

impl FullCar {
    /// The corner named `front_left` etc.
    pub fn corner(&self, name: &str) -> &Corner {
        match name {
            "front_left" => &self.front_left,
            "front_right" => &self.front_right,
            "rear_left" => &self.rear_left,
            _ => &self.rear_right,
        }
    }

    /// Where a corner's suspension meets the body, m from the cg: (x, y).
    pub fn corner_xy_m(&self, name: &str) -> (f64, f64) {
        let (_, left, front) = CORNERS
            .iter()
            .find(|c| c.0 == name)
            .copied()
            .unwrap_or(CORNERS[0]);
        let (x, t) = if front {
            (self.cg_to_front_axle_m, self.front_track_m)
        } else {
            (-self.cg_to_rear_axle_m, self.rear_track_m)
        };
        (x, if left { t / 2.0 } else { -t / 2.0 })
    }

    /// DI for pitch, J_y/(M a b): 1 is the decoupled front and rear of Zhang et al.
    pub fn pitch_dynamic_index(&self) -> f64 {
        self.pitch_inertia_kg_m2
            / (self.body_mass_kg * self.cg_to_front_axle_m * self.cg_to_rear_axle_m)
    }

    /// DI for roll, J_x/(M (t/2)²) with t the mean track: 1 decouples the left and right
    /// sides the way DI = 1 decouples front and rear.
    pub fn roll_dynamic_index(&self) -> f64 {
        let t = 0.5 * (self.front_track_m + self.rear_track_m);
        self.roll_inertia_kg_m2 / (self.body_mass_kg * (t / 2.0).powi(2))
    }

    /// The full car as bodies, springs, bars and tyres, with the named outputs.
    pub fn multibody(&self) -> Multibody {
        use OutputKind as K;
        let mut bodies = vec![Body::new(
            "body",
            self.body_mass_kg,
            [0.0; 3],
            [
                Some(self.roll_inertia_kg_m2),
                Some(self.pitch_inertia_kg_m2),
                None,
            ],
            &[Dof::Heave, Dof::Roll, Dof::Pitch],
        )];
        let mut springs = Vec::new();
        let mut contacts = Vec::new();
        let mut outputs = vec![
            OutputSpec::point(
                "body_disp",
                K::Displacement,
                "body",
                None,
                "body centre bounce",
            ),
            OutputSpec::angle(
                "roll",
                K::Angle,
                "body",
                Rotation::Roll,
                "roll angle, + = right side down",
            ),
            OutputSpec::angle(
                "pitch",
                K::Angle,
                "body",
                Rotation::Pitch,
                "pitch angle, + = nose down",
            ),
            OutputSpec::point(
                "body_vel",
                K::Velocity,
                "body",
                None,
                "body centre velocity",
            ),
            OutputSpec::angle(
                "roll_rate",
                K::AngularVelocity,
                "body",
                Rotation::Roll,
                "roll rate",
            ),
            OutputSpec::angle(
                "pitch_rate",
                K::AngularVelocity,
                "body",
                Rotation::Pitch,
                "pitch rate",
            ),
            OutputSpec::point(
                "body_accel",
                K::Acceleration,
                "body",
                None,
                "body centre acceleration",
            ),
            OutputSpec::angle(
                "roll_accel",
                K::AngularAcceleration,
                "body",
                Rotation::Roll,
                "roll acceleration",
            ),
            OutputSpec::angle(
                "pitch_accel",
                K::AngularAcceleration,
                "body",
                Rotation::Pitch,
                "pitch acceleration",
            ),
        ];
        for (name, left, _) in CORNERS {
            let c = self.corner(name);
            let (x, y) = self.corner_xy_m(name);
            let wheel = format!("{name}_wheel");
            let susp = format!("{name}_suspension");
            let tyre = format!("{name}_tyre");
            bodies.push(Body::new(
                &wheel,
                c.unsprung_mass_kg,
                [x, y, 0.0],
                [None; 3],
                &[Dof::Heave],
            ));
            springs.push(Spring::vertical(
                &susp,
                "body",
                Some([x, y, 0.0]),
                End::body(&wheel),
                c.spring_stiffness_n_per_m,
                c.damping_n_s_per_m,
            ));
            contacts.push(Contact::tyre(
                &tyre,
                &wheel,
                &format!("road_{name}"),
                Some(if left { Track::Left } else { Track::Right }),
                c.tyre_stiffness_n_per_m,
                c.tyre_damping_n_s_per_m,
            ));
            let at = Some([x, y, 0.0]);
            let n = |s: &str| format!("{name}_{s}");
            let corner = name.replace('_', "-");
            outputs.extend([
                OutputSpec::point(
                    &n("body_disp"),
                    K::Displacement,
                    "body",
                    at,
                    &format!("body above the {corner} wheel"),
                ),
                OutputSpec::point(
                    &n("body_vel"),
                    K::Velocity,
                    "body",
                    at,
                    &format!("velocity of the body above the {corner} wheel"),
                ),
                OutputSpec::point(
                    &n("body_accel"),
                    K::Acceleration,
                    "body",
                    at,
                    &format!("acceleration of the body above the {corner} wheel"),
                ),
                OutputSpec::point(
                    &n("wheel_disp"),
                    K::Displacement,
                    &wheel,
                    None,
                    &format!("{corner} wheel displacement"),
                ),
                OutputSpec::point(
                    &n("wheel_vel"),
                    K::Velocity,
                    &wheel,
                    None,
                    &format!("{corner} wheel velocity"),
                ),
                OutputSpec::point(
                    &n("wheel_accel"),
                    K::Acceleration,
                    &wheel,
                    None,
                    &format!("{corner} wheel acceleration"),
                ),
                OutputSpec::of_spring(
                    &n("travel"),
                    K::Deflection,
                    &susp,
                    &format!("{corner} suspension travel, body point minus wheel"),
                ),
                OutputSpec::of_spring(
                    &n("travel_rate"),
                    K::DeflectionRate,
                    &susp,
                    &format!("{corner} travel rate (the damper's velocity)"),
                ),
                OutputSpec::of_contact(
                    &n("tyre_deflection"),
                    K::Deflection,
                    &tyre,
                    &format!("{corner} tyre deflection, wheel minus road"),
                ),
                OutputSpec::of_contact(
                    &n("tyre_load"),
                    K::Force,
                    &tyre,
                    &format!("{corner} dynamic tyre load, + = more load"),
                ),
            ]);
        }
        let mut anti_roll_bars = Vec::new();
        for (axle, k) in [
            ("front", self.front_anti_roll_bar_n_per_m),
            ("rear", self.rear_anti_roll_bar_n_per_m),
        ] {
            if k > 0.0 {
                anti_roll_bars.push(AntiRollBar {
                    name: format!("{axle}_anti_roll_bar"),
                    left: format!("{axle}_left_suspension"),
                    right: format!("{axle}_right_suspension"),
                    stiffness_n_per_m: k,
                });
            }
        }
        if let Some(s) = &self.seat {
            bodies.push(Body::new(
                "seat",
                s.mass_kg,
                [s.x_m, s.y_m, 0.0],
                [None; 3],
                &[Dof::Heave],
            ));
            springs.push(Spring::vertical(
                "seat_suspension",
                "seat",
                None,
                End::Body {
                    body: "body".into(),
                    at_m: Some([s.x_m, s.y_m, 0.0]),
                },
                s.stiffness_n_per_m,
                s.damping_n_s_per_m,
            ));
            let at = Some([s.x_m, s.y_m, 0.0]);
            outputs.extend([
                OutputSpec::point(
                    "seat_disp",
                    K::Displacement,
                    "seat",
                    None,
                    "seat (driver) displacement",
                ),
                OutputSpec::point("seat_vel", K::Velocity, "seat", None, "seat velocity"),
                OutputSpec::point(
                    "seat_accel",
                    K::Acceleration,
                    "seat",
                    None,
                    "seat (driver) vertical acceleration",
                ),
                OutputSpec::of_spring(
                    "seat_travel",
                    K::Deflection,
                    "seat_suspension",
                    "seat travel, seat minus the body point under it",
                ),
                OutputSpec::point(
                    "seat_base_accel",
                    K::Acceleration,
                    "body",
                    at,
                    "acceleration of the body point under the seat",
                ),
            ]);
        }
        Multibody {
            bodies,
            springs,
            anti_roll_bars,
            contacts,
            actuators: vec![],
            outputs,
            default_outputs: false,
        }
    }

    /// The coordinate names of the state space (outputs of the same names read them).
    pub fn dof_names(&self) -> Vec<(&'static str, &'static str)> {
        let mut v = vec![
            ("body_disp", "body centre bounce"),
            ("roll", "body roll, + = right side down"),
            ("pitch", "body pitch, + = nose down"),
            ("front_left_wheel_disp", "front-left wheel"),
            ("front_right_wheel_disp", "front-right wheel"),
            ("rear_left_wheel_disp", "rear-left wheel"),
            ("rear_right_wheel_disp", "rear-right wheel"),
        ];
        if self.seat.is_some() {
            v.push(("seat_disp", "seat (driver)"));
        }
        v
    }
}
