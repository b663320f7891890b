//! One time-domain run as a user states it: a model, a linear design or a controller, a front
//! road and what the rear wheel sees. Picks the exact linear route when there is no controller.

use crate::error::{Error, Result};
use crate::lti::discretize::Hold;
use crate::lti::{Realised, StateSpace};
use crate::model::{Model, Vehicle};
use crate::time::control::ControllerSpec;
use crate::time::controlled::ControlledVehicle;
use crate::time::linear::{method_name, simulate_linear, simulate_linear_blocks};
use crate::time::random_road::Coherence;
use crate::time::response::{TimeResponse, TimeSink};
use crate::time::road::RoadSignal;

/// What the rear wheel of a half car sees.
/// What the rear wheel of a half car rolls over.
#[derive(Debug, Clone, PartialEq)]
pub enum RearRoad {
    /// Nothing (Zhang's Figs. 8 and 11 excite the front tyre only).
    Flat,
    /// The front road, wheelbase/speed later (one track).
    Delayed {
        /// The speed (None: the road's own, for a random road).
        speed_m_s: Option<f64>,
    },
    /// A road of its own.
    Signal(RoadSignal),
}

/// The vehicle's road inputs, in the state space's input order (two tracks of a random road
/// with Robson's isotropic coherence: [`road_inputs_with`] chooses).
pub fn road_inputs(model: &Model, front: RoadSignal, rear: RearRoad) -> Result<Vec<RoadSignal>> {
    road_inputs_with(model, front, rear, Coherence::Isotropic)
}

/// [`road_inputs`] with the left/right `coherence` of a random road on a two-track vehicle.
///
/// A full car or multibody model: the front-most contacts of each track read `front` (the
/// right track of a random road is its other track, [`RandomProfile::other_track`](crate::time::random_road::RandomProfile::other_track)); a contact
/// x metres behind reads its track's road x/v later (`RearRoad::Delayed`), a road of its own
/// or nothing, as `rear` says. A deterministic road (sine, bump) is the same on both tracks.
/// Actuator inputs (force, after the roads) are held at zero: the passive car with its
/// actuators idle.
pub fn road_inputs_with(
    model: &Model,
    front: RoadSignal,
    rear: RearRoad,
    coherence: Coherence,
) -> Result<Vec<RoadSignal>> {
    match &model.vehicle {
        Vehicle::QuarterCar(_) => match rear {
            RearRoad::Flat => Ok(vec![front]),
            _ => Err(Error::argument(
                "`rear_road`",
                "given",
                "a quarter car has one wheel: drive it with `road` only",
            )),
        },
        Vehicle::HalfCar(h) => {
            let rear = match rear {
                RearRoad::Flat => RoadSignal::Flat,
                RearRoad::Signal(s) => s,
                RearRoad::Delayed { speed_m_s } => {
                    let speed = speed_m_s.or_else(|| front.speed_m_s()).ok_or_else(|| {
                        Error::argument(
                            "`rear_road`",
                            "delayed",
                            "needs a speed: the front road has none (give `speed_m_s`)",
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
        Vehicle::FullCar(_) | Vehicle::Multibody(_) => {
            let sites = model.road_sites()?;
            let layout = crate::model::multibody::TrackLayout::of(&sites);
            let right_track = match &front {
                RoadSignal::Random(p) => match layout.track_m() {
                    Some(t) => RoadSignal::Random(p.other_track(coherence, t)?),
                    None => front.clone(),
                },
                other => other.clone(),
            };
            let speed = match &rear {
                RearRoad::Delayed { speed_m_s } => {
                    Some(speed_m_s.or_else(|| front.speed_m_s()).ok_or_else(|| {
                        Error::argument(
                            "`rear_road`",
                            "delayed",
                            "needs a speed: the front road has none (give `speed_m_s`)",
                        )
                    })?)
                }
                _ => None,
            };
            sites
                .iter()
                .map(|site| {
                    let track = if site.track == "right" {
                        &right_track
                    } else {
                        &front
                    };
                    let behind_m = layout.x_front_m - site.x_m;
                    if behind_m <= 1e-9 {
                        return Ok(track.clone());
                    }
                    Ok(match (&rear, speed) {
                        (RearRoad::Flat, _) => RoadSignal::Flat,
                        (RearRoad::Signal(s), _) => s.clone(),
                        (RearRoad::Delayed { .. }, Some(v)) => RoadSignal::Delayed {
                            road: Box::new(track.clone()),
                            delay_s: behind_m / v,
                        },
                        (RearRoad::Delayed { .. }, None) => unreachable!("speed found above"),
                    })
                })
                .collect::<Result<Vec<RoadSignal>>>()
                .map(|mut roads| {
                    // an actuator nothing commands applies no force: its input is held at 0
                    let forces = model.assembled().map_or(0, |a| a.actuator_inputs.len());
                    roads.extend(std::iter::repeat_n(RoadSignal::Flat, forces));
                    roads
                })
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
    match suspension {
        Suspension::Design(d) => simulate_system(&model.state_space(d.as_deref())?, roads, time_s),
        Suspension::Controller(ControllerSpec::Passive) => {
            simulate(model, &Suspension::Design(None), roads, time_s)
        }
        Suspension::Controller(spec) => {
            if let Some(&t_end) = time_s.last() {
                prepare_roads(&mut roads, t_end)?;
            }
            ControlledVehicle::new(model, spec, roads)?.simulate(time_s, None)
        }
    }
}

/// [`simulate`] with the model's designs realised already (the runs of a report share them).
pub fn simulate_realised(
    realised: &Realised,
    suspension: &Suspension,
    roads: Vec<RoadSignal>,
    time_s: &[f64],
) -> Result<TimeResponse> {
    match suspension {
        Suspension::Design(d) => simulate_system(realised.system(d.as_deref())?, roads, time_s),
        Suspension::Controller(ControllerSpec::Passive) => {
            simulate_system(realised.system(None)?, roads, time_s)
        }
        Suspension::Controller(_) => simulate(realised.model, suspension, roads, time_s),
    }
}

/// A linear system driven by `roads` on `time_s`, stepped exactly (cubic hold of the roads).
pub fn simulate_system(
    sys: &StateSpace,
    mut roads: Vec<RoadSignal>,
    time_s: &[f64],
) -> Result<TimeResponse> {
    if let Some(&t_end) = time_s.last() {
        prepare_roads(&mut roads, t_end)?;
    }
    simulate_linear(sys, &roads, time_s, Hold::Cubic)
}

/// Runs the scenario on `time_s` and hands the named `outputs` (empty: all) to `sink` as they
/// are computed, block by block, in memory for one block (a linear design and an exact
/// controlled run compute only those outputs).
pub fn simulate_into(
    model: &Model,
    suspension: &Suspension,
    mut roads: Vec<RoadSignal>,
    time_s: &[f64],
    outputs: &[String],
    sink: &mut dyn TimeSink,
) -> Result<()> {
    let design = match suspension {
        Suspension::Design(d) => Some(d.as_deref()),
        Suspension::Controller(ControllerSpec::Passive) => Some(None),
        Suspension::Controller(_) => None,
    };
    if let Some(&t_end) = time_s.last() {
        prepare_roads(&mut roads, t_end)?;
    }
    let Some(design) = design else {
        let Suspension::Controller(spec) = suspension else {
            unreachable!("a design is Some above")
        };
        // one closed loop, built once: exact when it can be, else the integrator
        let cv = ControlledVehicle::new(model, spec, roads)?;
        if cv.exact_schedule_for(time_s).is_ok() {
            return cv.simulate_exact_into(time_s, outputs, sink);
        }
        return cv.simulate_integrated_into(time_s, None, outputs, sink);
    };
    simulate_system_into(&model.state_space(design)?, &roads, time_s, outputs, sink)
}

/// A linear system driven by prepared `roads`, stepped exactly, with the named `outputs` (empty:
/// all) handed to `sink` block by block; only those outputs are computed.
pub fn simulate_system_into(
    full: &StateSpace,
    roads: &[RoadSignal],
    time_s: &[f64],
    outputs: &[String],
    sink: &mut dyn TimeSink,
) -> Result<()> {
    let selected;
    let sys = if outputs.is_empty() {
        full
    } else {
        let inputs: Vec<String> = full.inputs.iter().map(|c| c.name.to_string()).collect();
        selected = full.select(&inputs, outputs)?;
        &selected
    };
    if sink.holds_values() {
        crate::budget::check_time_response(time_s.len(), sys.outputs.len())?;
    }
    sink.start(&sys.outputs, method_name(Hold::Cubic))?;
    simulate_linear_blocks(sys, roads, time_s, Hold::Cubic, |samples, values| {
        sink.block(&time_s[samples], values)
    })?;
    sink.finish(Default::default())
}

/// Prepares every road for [0, t_end]; a rear road that is the front road delayed shares the
/// front's table instead of building its own.
fn prepare_roads(roads: &mut [RoadSignal], t_end: f64) -> Result<()> {
    let originals: Vec<RoadSignal> = roads.to_vec();
    for r in roads.iter_mut() {
        if !matches!(r, RoadSignal::Delayed { .. }) {
            r.prepare(t_end)?;
        }
    }
    let prepared: Vec<RoadSignal> = roads.to_vec();
    for r in roads.iter_mut() {
        if let RoadSignal::Delayed { road, .. } = r {
            match originals.iter().position(|o| o == road.as_ref()) {
                Some(i) => **road = prepared[i].clone(),
                None => road.prepare(t_end)?,
            }
        }
    }
    Ok(())
}
