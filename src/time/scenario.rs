//! One time-domain run as a user states it: a model, a linear design or a controller, a front
//! road and what the rear wheel sees. Picks the exact linear route when there is no controller.

use crate::error::{Error, Result};
use crate::lti::discretize::Hold;
use crate::model::{Model, Vehicle};
use crate::time::control::ControllerSpec;
use crate::time::controlled::ControlledVehicle;
use crate::time::linear::simulate_linear;
use crate::time::response::TimeResponse;
use crate::time::road::RoadSignal;

/// What the rear wheel of a half car sees.
#[derive(Debug, Clone, PartialEq)]
pub enum RearRoad {
    /// Nothing (Zhang's Figs. 8 and 11 excite the front tyre only).
    Flat,
    /// The front road, wheelbase/speed later (one track).
    Delayed {
        speed_m_s: Option<f64>,
    },
    Signal(RoadSignal),
}

/// The vehicle's road inputs, in the state space's input order.
pub fn road_inputs(model: &Model, front: RoadSignal, rear: RearRoad) -> Result<Vec<RoadSignal>> {
    match &model.vehicle {
        Vehicle::QuarterCar(_) => match rear {
            RearRoad::Flat => Ok(vec![front]),
            _ => Err(Error::argument(
                "--rear-road",
                "given",
                "a quarter car has one wheel: drive it with --road only",
            )),
        },
        Vehicle::HalfCar(h) => {
            let rear = match rear {
                RearRoad::Flat => RoadSignal::Flat,
                RearRoad::Signal(s) => s,
                RearRoad::Delayed { speed_m_s } => {
                    let speed = speed_m_s.or_else(|| front.speed_m_s()).ok_or_else(|| {
                        Error::argument(
                            "--rear-road",
                            "delayed",
                            "needs a speed: the front road has none (give --speed-m-s)",
                        )
                    })?;
                    RoadSignal::Delayed {
                        road: Box::new(front.clone()),
                        delay_s: h.wheelbase_m() / speed,
                    }
                }
            };
            Ok(vec![front, rear])
        }
    }
}

/// How the vehicle is built for the run.
#[derive(Debug, Clone, PartialEq)]
pub enum Suspension {
    /// A linear design of the model (`None` = its default), simulated exactly.
    Design(Option<String>),
    /// A controller acting on the model's passive car, integrated with error control.
    Controller(ControllerSpec),
}

/// Runs the scenario on `time_s` (uniform, from 0).
pub fn simulate(
    model: &Model,
    suspension: &Suspension,
    mut roads: Vec<RoadSignal>,
    time_s: &[f64],
) -> Result<TimeResponse> {
    if let Some(&t_end) = time_s.last() {
        prepare_roads(&mut roads, t_end);
    }
    match suspension {
        Suspension::Design(d) => {
            let sys = model.state_space(d.as_deref())?;
            simulate_linear(&sys, &roads, time_s, Hold::First)
        }
        Suspension::Controller(ControllerSpec::Passive) => {
            simulate(model, &Suspension::Design(None), roads, time_s)
        }
        Suspension::Controller(spec) => {
            ControlledVehicle::new(model, spec, roads)?.simulate(time_s, None)
        }
    }
}

/// Prepares every road for [0, t_end]; a rear road that is the front road delayed shares the
/// front's table instead of building its own.
fn prepare_roads(roads: &mut [RoadSignal], t_end: f64) {
    let originals: Vec<RoadSignal> = roads.to_vec();
    for r in roads.iter_mut() {
        if !matches!(r, RoadSignal::Delayed { .. }) {
            r.prepare(t_end);
        }
    }
    let prepared: Vec<RoadSignal> = roads.to_vec();
    for r in roads.iter_mut() {
        if let RoadSignal::Delayed { road, .. } = r {
            match originals.iter().position(|o| o == road.as_ref()) {
                Some(i) => **road = prepared[i].clone(),
                None => road.prepare(t_end),
            }
        }
    }
}
