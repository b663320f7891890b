//! A vehicle with controlled force elements — semi-active dampers, active actuators, MR dampers —
//! as a switched system for `time::ode`: the linear plant (A, B, C, D, E) with actuator inputs,
//! closed through a nonlinear law. Laws live in `time::control`, the MR model in
//! `time::mr_damper`, linear runs in `time::linear`.

use crate::channel::Channel;
use crate::error::{Error, Result};
use crate::lti::{row_major, StateSpace};
use crate::model::{HalfCarDesign, Model, Vehicle};
use crate::time::control::{mr_command, ControllerSpec, SemiActive};
use crate::time::linear::TIME_BLOCK;
use crate::time::mr_damper::BoucWen;
use crate::time::ode::{integrate, Method, Switched, Tolerances};
use crate::time::response::{Collect, TimeResponse, TimeSink};
use crate::time::road::RoadSignal;

mod exact;
mod mr_kernel;
pub use exact::Schedule;
use mr_kernel::MrKernel;

/// `y = c·x + d·u_road`: a measured signal that the actuator forces do not feed through.
#[derive(Debug, Clone)]
struct Sensor {
    c: Vec<f64>,
    d: Vec<f64>,
}

impl Sensor {
    fn read(&self, x: &[f64], u_road: &[f64]) -> f64 {
        dot(&self.c, x) + dot(&self.d, u_road)
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(p, q)| p * q).sum()
}

/// One controlled element and what it senses.
#[derive(Debug, Clone)]
struct Element {
    /// "front_", "rear_" or "" (quarter car).
    prefix: &'static str,
    body_vel: Sensor,
    wheel_vel: Sensor,
    /// MR dampers only: the wheel displacement (stroke = wheel − road).
    wheel_disp: Option<Sensor>,
    /// The road input the element reacts against (MR dampers in parallel with the tyre).
    road: Option<usize>,
    /// +1 front, −1 rear: the sign of K_c φ'' this element is asked for.
    sign: f64,
}

#[derive(Debug, Clone)]
enum Law {
    SemiActive(SemiActive),
    ActiveSkyhook(f64),
    StateFeedback(Vec<f64>),
    Mr {
        damper: BoucWen,
        gain_kg_m: f64,
        pitch_accel: Sensor,
        period_s: f64,
    },
}

/// The closed loop of a vehicle and a controller, ready to integrate.
#[derive(Debug, Clone)]
pub struct ControlledVehicle {
    plant: StateSpace,
    n_road: usize,
    elements: Vec<Element>,
    law: Law,
    roads: Vec<RoadSignal>,
    a: Vec<f64>,
    b: Vec<f64>,
    /// The MR half car's specialised right-hand side (the same numbers, several times faster).
    mr_kernel: Option<MrKernel>,
    c: Vec<f64>,
    d: Vec<f64>,
    e: Vec<f64>,
    /// The label of the controller, for tables and plots.
    pub label: String,
}

impl ControlledVehicle {
    /// The vehicle of `model` under `spec`, driven by one road per road input.
    pub fn new(model: &Model, spec: &ControllerSpec, roads: Vec<RoadSignal>) -> Result<Self> {
        spec.check()?;
        let label = spec.label();
        let (mech, prefixes, actuator_kind) =
            match (spec, &model.vehicle) {
                (ControllerSpec::Passive, _) => return Err(Error::argument(
                    "`controller`",
                    "passive",
                    "is the linear model: simulate it without a controller (exact discretisation)",
                )),
                (ControllerSpec::MrSemiDecoupled { .. }, Vehicle::HalfCar(h)) => (
                    h.mechanical(HalfCarDesign::DualDamper),
                    vec!["front_", "rear_"],
                    "wheel",
                ),
                (_, Vehicle::FullCar(_) | Vehicle::Multibody(_)) => {
                    return Err(Error::argument(
                        "`controller`",
                        spec.label(),
                        "is built for quarter and half cars; a full car or multibody model is simulated without a controller (its actuators are inputs)",
                    ))
                }
                (ControllerSpec::MrSemiDecoupled { .. }, Vehicle::QuarterCar(_)) => {
                    return Err(Error::argument(
                        "`controller`",
                        "mr-semi-decoupled",
                        "needs a half car (it tracks the coupled damping force K_c φ'')",
                    ))
                }
                (_, Vehicle::QuarterCar(q)) => {
                    let mut q = q.clone();
                    if matches!(spec, ControllerSpec::SemiActive(_)) {
                        q.damping_n_s_per_m = 0.0;
                    }
                    (q.actuated_mechanical(), vec![""], "suspension")
                }
                (_, Vehicle::HalfCar(h)) => {
                    let mut h = h.clone();
                    if matches!(spec, ControllerSpec::SemiActive(_)) {
                        h.front.damping_n_s_per_m = 0.0;
                        h.rear.damping_n_s_per_m = 0.0;
                    }
                    (
                        h.actuated_mechanical(),
                        vec!["front_", "rear_"],
                        "suspension",
                    )
                }
            };
        let plant = StateSpace::from_mechanical(&mech)?;
        // the same refusal as every linear design's: the passive car (Model::state_space checks
        // it) and the plant as actuated here (semi-active: without its passive dampers)
        model.state_space(None)?;
        crate::lti::scaling::check_resolvable(&plant)?;
        let n_act = prefixes.len();
        let n_road = plant.inputs.len() - n_act;
        if roads.len() != n_road {
            return Err(Error::Numerical(format!(
                "{} road signals for {n_road} road inputs",
                roads.len()
            )));
        }
        let sensor = |name: &str| -> Result<Sensor> {
            let i = plant.output_index(name)?;
            let feeds_through = (n_road..plant.inputs.len()).any(|j| plant.d[(i, j)] != 0.0)
                || (0..plant.inputs.len()).any(|j| plant.e[(i, j)] != 0.0);
            if feeds_through {
                return Err(Error::Numerical(format!(
                    "sensor '{name}' depends on an actuator force or an input rate: the loop would be algebraic"
                )));
            }
            Ok(Sensor {
                c: (0..plant.n_states()).map(|s| plant.c[(i, s)]).collect(),
                d: (0..n_road).map(|j| plant.d[(i, j)]).collect(),
            })
        };
        let quarter = matches!(model.vehicle, Vehicle::QuarterCar(_));
        let mut elements = Vec::new();
        for (k, p) in prefixes.iter().enumerate() {
            let body = if quarter {
                "body_vel".to_string()
            } else {
                format!("{p}body_vel")
            };
            let wheel = if quarter {
                "wheel_vel".to_string()
            } else {
                format!("{p}wheel_vel")
            };
            let mr = actuator_kind == "wheel";
            elements.push(Element {
                prefix: p,
                body_vel: sensor(&body)?,
                wheel_vel: sensor(&wheel)?,
                wheel_disp: if mr {
                    Some(sensor(&format!("{p}wheel_disp"))?)
                } else {
                    None
                },
                road: mr.then_some(k),
                sign: if k == 0 { 1.0 } else { -1.0 },
            });
        }
        let law = match spec {
            ControllerSpec::Passive => unreachable!("refused above"),
            ControllerSpec::SemiActive(s) => Law::SemiActive(*s),
            ControllerSpec::ActiveSkyhook { c_sky_n_s_per_m } => {
                Law::ActiveSkyhook(*c_sky_n_s_per_m)
            }
            ControllerSpec::StateFeedback { gains } => {
                let want = n_act * plant.n_states();
                if gains.len() != want {
                    return Err(Error::argument(
                        "`controller.k`",
                        gains.len(),
                        format!(
                            "needs {want} gains ({n_act} actuators x {} states: {})",
                            plant.n_states(),
                            crate::channel::names(&plant.states)
                        ),
                    ));
                }
                refuse_unstable_feedback(&plant, n_road, gains)?;
                Law::StateFeedback(gains.clone())
            }
            ControllerSpec::MrSemiDecoupled {
                damper,
                gain_kg_m,
                sample_hz,
            } => {
                let Vehicle::HalfCar(h) = &model.vehicle else {
                    unreachable!("refused above")
                };
                Law::Mr {
                    damper: *damper,
                    gain_kg_m: gain_kg_m.unwrap_or_else(|| h.coupling_coefficient_kg_m()),
                    pitch_accel: sensor("pitch_accel")?,
                    period_s: 1.0 / sample_hz,
                }
            }
        };
        let (a, b) = (row_major(&plant.a), row_major(&plant.b));
        let mr_kernel = match &law {
            Law::Mr { damper, .. } => {
                let sensors: Option<Vec<_>> = elements
                    .iter()
                    .map(|el| {
                        let disp = el.wheel_disp.as_ref()?;
                        Some((
                            (disp.c.as_slice(), disp.d.as_slice()),
                            (el.wheel_vel.c.as_slice(), el.wheel_vel.d.as_slice()),
                            el.road?,
                        ))
                    })
                    .collect();
                sensors.and_then(|s| {
                    MrKernel::new(&a, &b, (plant.n_states(), plant.inputs.len()), &s, *damper)
                })
            }
            _ => None,
        };
        Ok(ControlledVehicle {
            a,
            b,
            mr_kernel,
            c: row_major(&plant.c),
            d: row_major(&plant.d),
            e: row_major(&plant.e),
            plant,
            n_road,
            elements,
            law,
            roads,
            label,
        })
    }

    /// The same closed loop driven by other roads (one per road input): a harmonic test at
    /// many frequencies reuses the loop instead of rebuilding it.
    pub fn with_roads(&self, roads: Vec<RoadSignal>) -> Result<Self> {
        if roads.len() != self.n_road {
            return Err(Error::Numerical(format!(
                "{} road signals for {} road inputs",
                roads.len(),
                self.n_road
            )));
        }
        Ok(ControlledVehicle {
            roads,
            ..self.clone()
        })
    }

    /// The plant the law closes: road inputs, then one actuator force per element (N, + on
    /// the body), every output of the car and the sensors.
    pub fn plant(&self) -> &StateSpace {
        &self.plant
    }

    fn n_plant(&self) -> usize {
        self.plant.n_states()
    }

    fn n_internal(&self) -> usize {
        match self.law {
            Law::Mr { .. } => 3 * self.elements.len(),
            _ => 0,
        }
    }

    fn road_at(&self, t: f64, u: &mut [f64], rate: &mut [f64]) {
        for (j, r) in self.roads.iter().enumerate() {
            (u[j], rate[j]) = r.value_rate(t);
        }
    }

    /// Actuator forces (in the plant's input sign) and, per element, the extra channels.
    fn forces(
        &self,
        x: &[f64],
        held: &[f64],
        (u, rate): (&[f64], &[f64]),
        force: &mut [f64],
        mut extra: Option<&mut Vec<f64>>,
        mut internal_rate: Option<&mut [f64]>,
    ) {
        let np = self.n_plant();
        let xp = &x[..np];
        // One loop per law, not a match per element: with the match inside the loop the
        // compiler hoisted the hybrid law's products out of it whatever the law, multiplying
        // another variant's bytes, subnormal as often as not (half of an active run's time).
        match &self.law {
            Law::SemiActive(s) => {
                for (k, el) in self.elements.iter().enumerate() {
                    let (vb, vw) = (el.body_vel.read(xp, u), el.wheel_vel.read(xp, u));
                    let c = s.coefficient(vb, vw, held[k] > 0.5);
                    let f = -c * (vb - vw);
                    force[k] = f;
                    if let Some(e) = extra.as_deref_mut() {
                        e.extend([f, c, f * (vb - vw)]);
                    }
                }
            }
            Law::ActiveSkyhook(c_sky) => {
                for (k, el) in self.elements.iter().enumerate() {
                    let vb = el.body_vel.read(xp, u);
                    let f = -c_sky * vb;
                    force[k] = f;
                    if let Some(e) = extra.as_deref_mut() {
                        e.extend([f, f * (vb - el.wheel_vel.read(xp, u))]);
                    }
                }
            }
            Law::StateFeedback(gains) => {
                for (k, el) in self.elements.iter().enumerate() {
                    let row = &gains[k * np..(k + 1) * np];
                    let f = -dot(row, xp);
                    force[k] = f;
                    if let Some(e) = extra.as_deref_mut() {
                        let v_rel = el.body_vel.read(xp, u) - el.wheel_vel.read(xp, u);
                        e.extend([f, f * v_rel]);
                    }
                }
            }
            Law::Mr {
                damper,
                gain_kg_m,
                pitch_accel,
                ..
            } => {
                for (k, el) in self.elements.iter().enumerate() {
                    // the MR law senses the wheel only (the integrator's inner loop: read what is used)
                    let vw = el.wheel_vel.read(xp, u);
                    let j = el.road.expect("MR elements react on a road");
                    let stroke = el
                        .wheel_disp
                        .as_ref()
                        .expect("MR senses the wheel")
                        .read(xp, u)
                        - u[j];
                    let stroke_rate = vw - rate[j];
                    let s = &x[np + 3 * k..np + 3 * k + 3];
                    let state = [s[0], s[1], s[2]];
                    let (d, f_resist) = damper.evaluate(stroke, stroke_rate, &state, held[k]);
                    force[k] = -f_resist;
                    if let Some(r) = internal_rate.as_deref_mut() {
                        r[3 * k..3 * k + 3].copy_from_slice(&d);
                    }
                    if let Some(e) = extra.as_deref_mut() {
                        let desired = el.sign * gain_kg_m * pitch_accel.read(xp, u);
                        e.extend([-f_resist, desired, held[k], s[2], -f_resist * stroke_rate]);
                    }
                }
            }
        }
    }

    /// x' = f(t, x, held) for any law and plant (the MR half car also has [`MrKernel`]).
    fn general_rhs(&self, t: f64, x: &[f64], held: &[f64], dx: &mut [f64]) {
        let nu = self.plant.inputs.len();
        let mut u = [0.0; 8];
        let mut rate = [0.0; 8];
        let (u, rate) = (&mut u[..nu], &mut rate[..nu]);
        self.road_at(t, &mut u[..self.n_road], &mut rate[..self.n_road]);
        let np = self.n_plant();
        let (dx_plant, dx_internal) = dx.split_at_mut(np);
        let (road_u, forces) = u.split_at_mut(self.n_road);
        self.forces(
            x,
            held,
            (road_u, &rate[..self.n_road]),
            forces,
            None,
            Some(dx_internal),
        );
        for (i, dxi) in dx_plant.iter_mut().enumerate() {
            *dxi = dot(&self.a[i * np..(i + 1) * np], &x[..np])
                + dot(&self.b[i * nu..(i + 1) * nu], u);
        }
    }

    /// The extra channels each element adds to the plant's outputs.
    fn extra_channels(&self) -> Vec<Channel> {
        let mut out = Vec::new();
        for el in &self.elements {
            let p = el.prefix;
            let ch = |name: &str, unit: &'static str, desc: &'static str| {
                Channel::new(format!("{p}{name}"), unit, desc)
            };
            match self.law {
                Law::SemiActive(_) => out.extend([
                    ch(
                        "damper_force",
                        "N",
                        "semi-active damper force on the body, + = up",
                    ),
                    ch("damping_coefficient", "N s/m", "damping coefficient in use"),
                    ch(
                        "damper_power",
                        "W",
                        "force x travel rate (<= 0: dissipating)",
                    ),
                ]),
                Law::ActiveSkyhook(_) | Law::StateFeedback(_) => out.extend([
                    ch("actuator_force", "N", "actuator force on the body, + = up"),
                    ch(
                        "actuator_power",
                        "W",
                        "force x travel rate (> 0: the actuator adds energy)",
                    ),
                ]),
                Law::Mr { .. } => out.extend([
                    ch(
                        "wheel_damper_force",
                        "N",
                        "MR damper force on the wheel, + = up",
                    ),
                    ch(
                        "wheel_damper_desired_force",
                        "N",
                        "force asked for: +-K_c pitch_accel (eq. 19)",
                    ),
                    ch(
                        "mr_command",
                        "V",
                        "voltage commanded at the last controller sample",
                    ),
                    ch("mr_voltage", "V", "MR damper voltage after the driver lag"),
                    ch(
                        "wheel_damper_power",
                        "W",
                        "force x (wheel - road) rate (<= 0: dissipating)",
                    ),
                ]),
            }
        }
        out
    }

    /// The response from rest on `time_s`: every plant output plus the element channels. With no
    /// tolerances, by exact stepping where the closed loop is linear between controller samples
    /// and the road's kinks fall on samples ([`ControlledVehicle::exact_schedule_for`]), else by
    /// the adaptive integrator; with
    /// tolerances, by the integrator.
    pub fn simulate(&self, time_s: &[f64], tol: Option<Tolerances>) -> Result<TimeResponse> {
        if tol.is_none() && time_s.len() >= 2 && self.exact_schedule_for(time_s).is_ok() {
            return self.simulate_exact(time_s);
        }
        self.simulate_integrated(time_s, tol)
    }

    /// Plant outputs, then element channels, at (t, x) with `held`: `u` and `rate` are scratch of
    /// the plant's input count; `wanted` (per plant output) skips the ones not read.
    fn outputs_at(
        &self,
        t: f64,
        x: &[f64],
        held: &[f64],
        (u, rate): (&mut [f64], &mut [f64]),
        row: &mut Vec<f64>,
        wanted: Option<&[bool]>,
    ) {
        let (ns, nu, nr) = (self.n_plant(), self.plant.inputs.len(), self.n_road);
        self.road_at(t, &mut u[..nr], &mut rate[..nr]);
        // the element channels first (forces computes them), rotated behind the plant outputs
        row.clear();
        let (road_u, forces) = u.split_at_mut(nr);
        self.forces(x, held, (road_u, &rate[..nr]), forces, Some(row), None);
        let n_extra = row.len();
        for i in 0..self.plant.outputs.len() {
            // a plant output nobody reads is left at 0 (a run of 8 of 52 outputs is 6x cheaper)
            if wanted.is_some_and(|w| !w[i]) {
                row.push(0.0);
                continue;
            }
            row.push(
                dot(&self.c[i * ns..(i + 1) * ns], &x[..ns])
                    + dot(&self.d[i * nu..(i + 1) * nu], u)
                    + dot(&self.e[i * nu..(i + 1) * nu], rate),
            );
        }
        row.rotate_left(n_extra);
    }

    /// Whether the loop names stiff states of its own (the MR damper's Bouc–Wen state), which
    /// the Rosenbrock-W scheme integrates linearly implicitly.
    pub fn names_stiff_states(&self) -> bool {
        self.mr_kernel.is_some()
    }

    /// The default tolerances at `rtol` with the Rosenbrock-W scheme where the loop names stiff
    /// states ([`ControlledVehicle::names_stiff_states`]), else `None` (Dormand–Prince at the
    /// default rtol serves).
    pub fn stiff_tolerances(&self, rtol: f64) -> Option<Tolerances> {
        self.names_stiff_states().then(|| Tolerances {
            rtol,
            method: Method::RosenbrockW,
            ..default_tolerances(self.dim())
        })
    }

    /// The adaptive route (see `time::ode`; Dormand–Prince unless `tol` says otherwise),
    /// whatever the law.
    pub fn simulate_integrated(
        &self,
        time_s: &[f64],
        tol: Option<Tolerances>,
    ) -> Result<TimeResponse> {
        self.simulate_integrated_outputs::<&str>(time_s, tol, &[])
    }

    /// [`ControlledVehicle::simulate_integrated`] keeping only the named channels (empty: all),
    /// in that order; the others are neither computed nor stored.
    pub fn simulate_integrated_outputs<S: AsRef<str>>(
        &self,
        time_s: &[f64],
        tol: Option<Tolerances>,
        keep: &[S],
    ) -> Result<TimeResponse> {
        let mut collect = Collect::new();
        self.simulate_integrated_into(time_s, tol, keep, &mut collect)?;
        Ok(collect.into_response())
    }

    /// The adaptive route streamed: the named channels (empty: all) go to `sink` in blocks of
    /// [`TIME_BLOCK`] samples as they are computed; a sink that returns false ends the run there.
    pub fn simulate_integrated_into<S: AsRef<str>>(
        &self,
        time_s: &[f64],
        tol: Option<Tolerances>,
        keep: &[S],
        sink: &mut dyn TimeSink,
    ) -> Result<()> {
        let n = self.dim();
        let tol = tol.unwrap_or_else(|| default_tolerances(n));
        let t_end = *time_s
            .last()
            .ok_or_else(|| Error::Numerical("empty time grid".into()))?;
        let mut breaks: Vec<f64> = self
            .roads
            .iter()
            .flat_map(|r| r.breakpoints(t_end))
            .collect();
        breaks.sort_by(f64::total_cmp);
        let extra = self.extra_channels();
        let mut all = self.plant.outputs.clone();
        all.extend(extra.iter().cloned());
        let idx: Vec<usize> = if keep.is_empty() {
            (0..all.len()).collect()
        } else {
            keep.iter()
                .map(|k| {
                    all.iter()
                        .position(|c| c.name == k.as_ref())
                        .ok_or_else(|| {
                            Error::argument(
                                "`outputs`",
                                k.as_ref(),
                                format!(
                                    "is not an output of this run (there are: {})",
                                    crate::channel::names(&all)
                                ),
                            )
                        })
                })
                .collect::<Result<_>>()?
        };
        // plant outputs nobody reads are not computed (the element channels always are)
        let n_plant_out = self.plant.outputs.len();
        let wanted: Vec<bool> = (0..n_plant_out).map(|i| idx.contains(&i)).collect();
        let channels: Vec<Channel> = idx.iter().map(|&i| all[i].clone()).collect();
        if sink.holds_values() {
            crate::budget::check_time_response(time_s.len(), channels.len())?;
        }
        if let Some(period) = self.sample_period_s() {
            crate::budget::check_count(
                "controller samples (duration x sample_hz)",
                (t_end - time_s[0]) / period,
                crate::budget::MAX_CONTROLLER_SAMPLES,
                "`controller.sample_hz`",
                1.0 / period,
            )?;
        }
        sink.start(&channels, "dormand_prince")?;
        let ny = channels.len();
        let nu = self.plant.inputs.len();
        let mut u = vec![0.0; nu];
        let mut rate = vec![0.0; nu];
        let mut row = Vec::with_capacity(all.len());
        let mut block = Vec::with_capacity(TIME_BLOCK * ny);
        let mut block_start = 0;
        // the sink's verdict or error, carried out of the integrator's callback
        let mut outcome: Result<bool> = Ok(true);
        let stats = integrate(
            self,
            &vec![0.0; n],
            time_s,
            &breaks,
            &tol,
            |k, t, x, held| {
                self.outputs_at(t, x, held, (&mut u, &mut rate), &mut row, Some(&wanted));
                for (c, &i) in idx.iter().enumerate() {
                    if !row[i].is_finite() {
                        outcome = Err(Error::Numerical(format!(
                            "output '{}' is not finite at t = {t} s (the run diverged)",
                            channels[c].name
                        )));
                        return false;
                    }
                    block.push(row[i]);
                }
                if block.len() == TIME_BLOCK * ny || k + 1 == time_s.len() {
                    outcome = sink.block(&time_s[block_start..=k], &block);
                    block.clear();
                    block_start = k + 1;
                    return matches!(outcome, Ok(true));
                }
                true
            },
        )?;
        outcome?;
        sink.finish(stats)
    }
}

/// rtol 1e-7; atol 1e-10 in every state's unit (m, rad, m/s; V for the MR driver) — far below
/// the millimetre and 0.01 m/s² resolution anyone reads off these runs.
pub fn default_tolerances(n: usize) -> Tolerances {
    Tolerances {
        rtol: 1e-7,
        atol: vec![1e-10; n],
        fixed_step_s: None,
        max_steps: 20_000_000,
        method: Method::DormandPrince,
    }
}

impl Switched for ControlledVehicle {
    fn dim(&self) -> usize {
        self.n_plant() + self.n_internal()
    }

    fn n_held(&self) -> usize {
        self.elements.len()
    }

    fn decide(&self, t: f64, x: &[f64], held: &mut [f64]) {
        let nu = self.plant.inputs.len();
        let (mut u, mut rate) = ([0.0; 8], [0.0; 8]);
        let (u, rate) = (&mut u[..nu], &mut rate[..nu]);
        self.road_at(t, &mut u[..self.n_road], &mut rate[..self.n_road]);
        let np = self.n_plant();
        match &self.law {
            Law::SemiActive(s) => {
                for (k, el) in self.elements.iter().enumerate() {
                    let vb = el.body_vel.read(&x[..np], &u[..self.n_road]);
                    let vw = el.wheel_vel.read(&x[..np], &u[..self.n_road]);
                    held[k] = f64::from(u8::from(s.guard(vb, vw) < 0.0));
                }
            }
            Law::Mr {
                damper,
                gain_kg_m,
                pitch_accel,
                ..
            } => {
                let (road_u, forces) = u.split_at_mut(self.n_road);
                self.forces(x, held, (road_u, &rate[..self.n_road]), forces, None, None);
                let accel = pitch_accel.read(&x[..np], road_u);
                for (k, el) in self.elements.iter().enumerate() {
                    let j = el.road.expect("MR elements react on a road");
                    let stroke_rate = el.wheel_vel.read(&x[..np], road_u) - rate[j];
                    let desired_on_wheel = el.sign * gain_kg_m * accel;
                    held[k] = mr_command(damper, desired_on_wheel, forces[k], stroke_rate);
                }
            }
            Law::ActiveSkyhook(_) | Law::StateFeedback(_) => held.fill(0.0),
        }
    }

    #[inline(always)]
    fn rhs(&self, t: f64, x: &[f64], held: &[f64], dx: &mut [f64]) {
        match &self.mr_kernel {
            Some(k) => k.rhs(&self.roads, t, x, held, dx),
            None => self.general_rhs(t, x, held, dx),
        }
    }

    fn n_guards(&self) -> usize {
        match self.law {
            Law::SemiActive(s) if s.sample_hz == 0.0 => self.elements.len(),
            _ => 0,
        }
    }

    fn guards(&self, t: f64, x: &[f64], _held: &[f64], g: &mut [f64]) {
        if let Law::SemiActive(s) = &self.law {
            let nu = self.plant.inputs.len();
            let mut u = [0.0; 8];
            let mut rate = [0.0; 8];
            self.road_at(t, &mut u[..self.n_road], &mut rate[..self.n_road]);
            let np = self.n_plant();
            for (k, el) in self.elements.iter().enumerate() {
                let vb = el.body_vel.read(&x[..np], &u[..nu.min(self.n_road)]);
                let vw = el.wheel_vel.read(&x[..np], &u[..nu.min(self.n_road)]);
                g[k] = s.guard(vb, vw);
            }
        }
    }

    fn stiff_diagonal(&self, t: f64, x: &[f64], _held: &[f64], d: &mut [f64]) -> bool {
        match &self.mr_kernel {
            Some(k) => {
                k.stiff_diagonal(&self.roads, t, x, d);
                true
            }
            None => false,
        }
    }

    #[inline(always)]
    fn rhs_and_diagonal(
        &self,
        t: f64,
        x: &[f64],
        held: &[f64],
        dx: &mut [f64],
        d: &mut [f64],
    ) -> bool {
        match &self.mr_kernel {
            Some(k) => {
                k.rhs_and_diagonal(&self.roads, t, x, held, dx, Some(d));
                true
            }
            None => {
                self.general_rhs(t, x, held, dx);
                false
            }
        }
    }

    fn sample_period_s(&self) -> Option<f64> {
        match self.law {
            Law::Mr { period_s, .. } => Some(period_s),
            Law::SemiActive(s) if s.sample_hz > 0.0 => Some(1.0 / s.sample_hz),
            _ => None,
        }
    }
}

/// Refuses gains that make the loop unstable: A − B_a K with a pole in the right half plane
/// grows without bound (to 1e113 and past in a second), which is not a ride to report. Judged
/// on the continuous loop; the 1 kHz hold of a stable loop is close to it at suspension
/// frequencies.
fn refuse_unstable_feedback(plant: &StateSpace, n_road: usize, gains: &[f64]) -> Result<()> {
    let n = plant.n_states();
    let n_act = gains.len() / n.max(1);
    let a_cl = faer::Mat::from_fn(n, n, |i, j| {
        plant.a[(i, j)]
            - (0..n_act)
                .map(|k| plant.b[(i, n_road + k)] * gains[k * n + j])
                .sum::<f64>()
    });
    let poles = a_cl
        .eigenvalues()
        .map_err(|e| Error::decomposition("the eigenvalues of the closed loop", e))?;
    let scale = poles.iter().map(|p| p.norm()).fold(1.0, f64::max);
    if let Some(p) = poles
        .iter()
        .filter(|p| p.re > 1e-9 * scale)
        .max_by(|a, b| a.re.total_cmp(&b.re))
    {
        return Err(Error::argument(
            "`controller.k`",
            "(the gains)",
            format!(
                "make the loop unstable: the closed loop has a pole at {:.4} {:+.4}j rad/s, which grows e-fold every {:.3e} s; the actuator force is u = -K x: check the gains and their signs",
                p.re,
                p.im,
                1.0 / p.re
            ),
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_mr_kernel_is_the_general_right_hand_side() {
        let model = Model::zhang2016();
        let spec = ControllerSpec::parse("mr-semi-decoupled").unwrap();
        let road = RoadSignal::parse("sine:amp_m=0.02,freq_hz=3").unwrap();
        let cv = ControlledVehicle::new(&model, &spec, vec![road.clone(), road]).unwrap();
        let kernel = cv.mr_kernel.as_ref().expect("the half car gets the kernel");
        let n = cv.dim();
        // states of ride size, both signs, both command voltages
        for k in 0..50 {
            let x: Vec<f64> = (0..n)
                .map(|i| 0.01 * ((k * 7 + i * 13) as f64 * 0.731).sin())
                .collect();
            let held = [2.25 * (k % 2) as f64, 2.25 * ((k / 2) % 2) as f64];
            let t = 0.037 * k as f64;
            let (mut fast, mut general) = (vec![0.0; n], vec![0.0; n]);
            kernel.rhs(&cv.roads, t, &x, &held, &mut fast);
            cv.general_rhs(t, &x, &held, &mut general);
            let scale = general.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            for (i, (a, b)) in fast.iter().zip(&general).enumerate() {
                // the same sums in another order: rounding only
                assert!((a - b).abs() <= 1e-13 * scale, "state {i}: {a} vs {b}");
            }
        }
    }
}
