//! "What would decouple this car?": for a half car, the smallest changes that stop the front
//! road from reaching the rear body — the pitch inertia or the centre of gravity that gives
//! DI = 1 (closed forms), and the gain of Zhang's dual-damper controller that leaves the least
//! of it — each with the rear leakage it leaves, measured as the RMS of the rear body's
//! acceleration and travel under the front road alone (ISO 8608 class C at 20 m/s: white road
//! velocity, the exact Lyapunov route). Coupling metrics themselves are `analysis::coupling`.

use serde::Serialize;

use crate::analysis::random_response::{rms_lyapunov, RoadExcitation, Tracks};
use crate::error::{Error, Result};
use crate::model::{HalfCar, HalfCarDesign, Model, Vehicle};
use crate::road::{RoadClass, RoadSpectrum};

/// The front road's reach into the rear: RMS of the rear body's vertical acceleration and of
/// the rear travel with the front road as the only input.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Leakage {
    /// RMS of `rear_body_accel`, m/s².
    pub rear_body_accel_rms_m_s2: f64,
    /// RMS of `rear_travel`, m.
    pub rear_travel_rms_m: f64,
}

/// The pitch inertia or the centre of gravity that gives DI = 1.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Change {
    /// What changes, as a model key.
    pub key: String,
    /// Its value now.
    pub now: f64,
    /// Its value for DI = 1.
    pub for_di_1: f64,
    /// The change, % of now.
    pub change_percent: f64,
    /// The leakage of the coupled car with it (zero up to rounding: DI = 1 decouples exactly).
    pub leakage: Leakage,
}

/// Zhang's dual damper (eq. 19): its gain now, the gain that leaves the least leakage, both
/// leakages.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DualDamper {
    /// The gain the model's dual-damper design uses, kg m.
    pub gain_now_kg_m: f64,
    /// Its leakage.
    pub leakage_now: Leakage,
    /// The gain (within ±10 |K_c|, and at least ±1000 kg m) with the least rear-body
    /// acceleration RMS, kg m.
    pub best_gain_kg_m: f64,
    /// Its leakage.
    pub leakage_at_best: Leakage,
}

/// The answer for one half car.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Decoupling {
    /// DI = J/(M a b) now.
    pub dynamic_index: f64,
    /// K_c = (M a b − J)/(a + b) now, kg m.
    pub coupling_coefficient_kg_m: f64,
    /// The coupled car's leakage now.
    pub leakage_now: Leakage,
    /// The pitch inertia for DI = 1: J = M a b.
    pub inertia: Change,
    /// The centre of gravity for DI = 1 with the wheelbase kept (a b = J/M), the root nearer
    /// today's; `None` when J/M > L²/4 (no place on the wheelbase gives it).
    pub centre_of_gravity: Option<Change>,
    /// The dual-damper controller's best gain.
    pub dual_damper: DualDamper,
    /// The road the leakage is measured on.
    pub road: &'static str,
}

/// The road of every leakage.
const ROAD: &str = "ISO 8608 class C at 20 m/s under the front wheel, the rear road still";

fn leakage(model: &Model, design: HalfCarDesign) -> Result<Leakage> {
    let sys = model.state_space(Some(design.name()))?;
    let front = sys.select(&["road_front"], &["rear_body_accel", "rear_travel"])?;
    let exc = RoadExcitation {
        road: RoadSpectrum::iso8608(RoadClass::C),
        speed_m_s: 20.0,
        tracks: Tracks::Independent,
        wheelbase_m: None,
    };
    let r = rms_lyapunov(&front, &exc, &[])?;
    let get = |o: &str| {
        r.rms(o).ok_or_else(|| {
            Error::Numerical(format!(
                "the {o} RMS under the front road has no value: {}",
                r.outputs
                    .iter()
                    .find(|x| x.output == o)
                    .and_then(|x| x.reason.clone())
                    .unwrap_or_default()
            ))
        })
    };
    Ok(Leakage {
        rear_body_accel_rms_m_s2: get("rear_body_accel")?,
        rear_travel_rms_m: get("rear_travel")?,
    })
}

fn with(model: &Model, edit: impl Fn(&mut HalfCar)) -> Model {
    let mut m = model.clone();
    if let Vehicle::HalfCar(h) = &mut m.vehicle {
        edit(h);
    }
    m
}

/// What would decouple `model` (a half car).
///
/// # Errors
/// A model that is not a half car, or one whose leakage has no finite RMS (a mode that does
/// not decay).
pub fn decouple(model: &Model) -> Result<Decoupling> {
    let Vehicle::HalfCar(h) = &model.vehicle else {
        return Err(Error::argument(
            "model",
            model.kind(),
            "decoupling front from rear is answered for a half car",
        ));
    };
    let (m, a, b, j) = (
        h.body_mass_kg,
        h.cg_to_front_axle_m,
        h.cg_to_rear_axle_m,
        h.pitch_inertia_kg_m2,
    );
    let l = a + b;
    let coupled = HalfCarDesign::Coupled;
    let j1 = m * a * b;
    let inertia = Change {
        key: "half_car.pitch_inertia_kg_m2".into(),
        now: j,
        for_di_1: j1,
        change_percent: 100.0 * (j1 / j - 1.0),
        leakage: leakage(&with(model, |h| h.pitch_inertia_kg_m2 = j1), coupled)?,
    };
    // a b = J/M with a + b = L: a = L/2 ± √(L²/4 − J/M)
    let disc = l * l / 4.0 - j / m;
    let centre_of_gravity = if disc >= 0.0 {
        let roots = [l / 2.0 - disc.sqrt(), l / 2.0 + disc.sqrt()];
        let a1 = if (roots[0] - a).abs() <= (roots[1] - a).abs() {
            roots[0]
        } else {
            roots[1]
        };
        let moved = with(model, |h| {
            h.cg_to_front_axle_m = a1;
            h.cg_to_rear_axle_m = l - a1;
        });
        Some(Change {
            key: "half_car.cg_to_front_axle_m".into(),
            now: a,
            for_di_1: a1,
            change_percent: 100.0 * (a1 / a - 1.0),
            leakage: leakage(&moved, coupled)?,
        })
    } else {
        None
    };
    let dual = HalfCarDesign::DualDamper;
    let gain_now = h.dual_damper_gain();
    let leakage_at = |g: f64| leakage(&with(model, |h| h.dual_damper_gain_kg_m = Some(g)), dual);
    // the leakage against the gain: a grid over the bracket, then golden sections around the
    // grid's best (the curve need not be unimodal over the whole bracket)
    let span = (10.0 * h.coupling_coefficient_kg_m().abs()).max(1000.0);
    let n = 200;
    let grid: Vec<f64> = (0..=n)
        .map(|k| -span + 2.0 * span * k as f64 / n as f64)
        .collect();
    let mut best = (gain_now, leakage_at(gain_now)?);
    for &g in &grid {
        // a gain whose closed loop does not decay has no stationary leakage: not a candidate
        if let Ok(lk) = leakage_at(g) {
            if lk.rear_body_accel_rms_m_s2 < best.1.rear_body_accel_rms_m_s2 {
                best = (g, lk);
            }
        }
    }
    let step = 2.0 * span / n as f64;
    let (mut lo, mut hi) = (best.0 - step, best.0 + step);
    let phi = 0.5 * (5f64.sqrt() - 1.0);
    let f = |g: f64| leakage_at(g).map_or(f64::INFINITY, |l| l.rear_body_accel_rms_m_s2);
    // one new evaluation a step: the interior point kept is the other's golden partner
    let (mut x1, mut x2) = (hi - phi * (hi - lo), lo + phi * (hi - lo));
    let (mut f1, mut f2) = (f(x1), f(x2));
    for _ in 0..60 {
        if f1 < f2 {
            hi = x2;
            (x2, f2) = (x1, f1);
            x1 = hi - phi * (hi - lo);
            f1 = f(x1);
        } else {
            lo = x1;
            (x1, f1) = (x2, f2);
            x2 = lo + phi * (hi - lo);
            f2 = f(x2);
        }
    }
    let g_star = 0.5 * (lo + hi);
    if let Ok(lk) = leakage_at(g_star) {
        if lk.rear_body_accel_rms_m_s2 < best.1.rear_body_accel_rms_m_s2 {
            best = (g_star, lk);
        }
    }
    Ok(Decoupling {
        dynamic_index: h.dynamic_index(),
        coupling_coefficient_kg_m: h.coupling_coefficient_kg_m(),
        leakage_now: leakage(model, coupled)?,
        inertia,
        centre_of_gravity,
        dual_damper: DualDamper {
            gain_now_kg_m: gain_now,
            leakage_now: leakage_at(gain_now)?,
            best_gain_kg_m: best.0,
            leakage_at_best: best.1,
        },
        road: ROAD,
    })
}
