//! The full car's own sections of its ride report (`report::ride_report`): the plan-view mode
//! diagram, the bounce/pitch/roll coupling indices and the seat.

use std::fmt::Write;

use serde_json::json;

use crate::analysis::modes::Mode;
use crate::analysis::random_response::RmsResult;
use crate::error::Result;
use crate::model::full_car::{FullCar, CORNERS};
use crate::model::Model;
use crate::plot::plan_view::{plan_view_svg, PlanCorner};

/// Every mode in plan view: the corners' and the seat's motion.
pub(crate) fn plan_view(model: &Model, car: &FullCar, ms: &[Mode]) -> Result<String> {
    let corners: [PlanCorner; 4] = std::array::from_fn(|k| {
        let (x, y) = car.corner_xy_m(CORNERS[k].0);
        PlanCorner {
            name: CORNERS[k].0,
            x_m: x,
            y_m: y,
        }
    });
    let seat = car.seat.as_ref().map(|s| (s.x_m, s.y_m));
    plan_view_svg(&format!("Modes of {}", model.name), ms, &corners, seat)
}

/// The seat as an isolator, and what it does on class C at `speed_m_s` (`r`).
pub(crate) fn seat_section(car: &FullCar, r: &RmsResult, speed_m_s: f64) -> String {
    let Some(s) = &car.seat else {
        return String::new();
    };
    let mut md = String::new();
    let cell = |name: &str| r.rms(name).map_or("–".into(), |v| format!("{v:.4}"));
    let _ = writeln!(
        md,
        "## The seat\n\nSeat and driver {:.0} kg on {:.0} N/m and {:.0} N s/m at ({:.2}, {:.2}) m from the cg: on its own a {:.2} Hz, ζ = {:.2} isolator. Class C road at {speed_m_s} m/s, two isotropic tracks:\n",
        s.mass_kg,
        s.stiffness_n_per_m,
        s.damping_n_s_per_m,
        s.x_m,
        s.y_m,
        (s.stiffness_n_per_m / s.mass_kg).sqrt() / std::f64::consts::TAU,
        s.damping_n_s_per_m / (2.0 * (s.stiffness_n_per_m * s.mass_kg).sqrt()),
    );
    let _ = writeln!(
        md,
        "| seat_accel [m/s²] | floor under the seat [m/s²] | seat_travel [m] | a_v [m/s²] |"
    );
    let _ = writeln!(md, "|---|---|---|---|");
    let _ = writeln!(
        md,
        "| {} | {} | {} | {} |\n",
        cell("seat_accel"),
        cell("seat_base_accel"),
        cell("seat_travel"),
        r.comfort
            .as_ref()
            .map_or("–".into(), |k| format!("{:.3}", k.combined_m_s2))
    );
    md
}

pub(crate) fn coupling_json(car: &FullCar) -> serde_json::Value {
    let (a, b) = (car.cg_to_front_axle_m, car.cg_to_rear_axle_m);
    let t = 0.5 * (car.front_track_m + car.rear_track_m);
    json!({
        "pitch_dynamic_index": car.pitch_dynamic_index(),
        "pitch_inertia_for_decoupling_kg_m2": car.body_mass_kg * a * b,
        "pitch_coupling_coefficient_kg_m": (a * b * car.body_mass_kg - car.pitch_inertia_kg_m2) / (a + b),
        "roll_dynamic_index": car.roll_dynamic_index(),
        "roll_inertia_for_decoupling_kg_m2": car.body_mass_kg * (t / 2.0).powi(2),
        "roll_coupling_coefficient_kg_m": (t * t / 4.0 * car.body_mass_kg - car.roll_inertia_kg_m2) / t,
    })
}

pub(crate) fn coupling_section(car: &FullCar) -> String {
    let (a, b) = (car.cg_to_front_axle_m, car.cg_to_rear_axle_m);
    let t = 0.5 * (car.front_track_m + car.rear_track_m);
    let m = car.body_mass_kg;
    let mut md = String::from("## Bounce, pitch and roll coupling\n\nZhang et al.'s dynamic index, DI = J/(M a b) for pitch, and its roll analogue J_x/(M (t/2)²) with t the mean track: at DI = 1 a force at one axle (one side) does not move the body point over the other, so front and rear (left and right) behave as independent quarter cars. The coupling coefficient K = (M a b − J)/(a + b) (roll: (M t²/4 − J_x)/t) is the gain of the coupled damping force that Zhang's dual-damper design cancels.\n\n| motion | DI [-] | inertia now [kg m²] | inertia for DI = 1 [kg m²] | coupling coefficient [kg m] |\n|---|---|---|---|---|\n");
    let _ = writeln!(
        md,
        "| pitch | {:.4} | {:.1} | {:.1} | {:.2} |",
        car.pitch_dynamic_index(),
        car.pitch_inertia_kg_m2,
        m * a * b,
        (a * b * m - car.pitch_inertia_kg_m2) / (a + b)
    );
    let _ = writeln!(
        md,
        "| roll | {:.4} | {:.1} | {:.1} | {:.2} |\n",
        car.roll_dynamic_index(),
        car.roll_inertia_kg_m2,
        m * t * t / 4.0,
        (t * t / 4.0 * m - car.roll_inertia_kg_m2) / t
    );
    md
}
