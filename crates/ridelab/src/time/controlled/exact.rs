//! Exact stepping of the controlled designs whose closed loop is linear between controller
//! samples: active skyhook and state feedback (linear at all times) and the sampled on–off
//! semi-active rules (skyhook, groundhook, hybrid), whose damping is c_min or c_max over each
//! sample. One discretisation per damping state (cubic hold of the road), cached; then the
//! same recurrence as `time::linear`. Continuous-rule dampers and MR dampers are nonlinear within a
//! sample and stay with the adaptive integrator (`time::ode`).

use faer::Mat;

use super::{ControlledVehicle, Law};
use crate::channel::Channel;
use crate::error::{Error, Result};
use crate::lti::discretize::{discretize, DiscreteStep, Hold};

/// The road over each step: the cubic Hermite interpolant of its value and rate.
const HOLD: Hold = Hold::Cubic;
use crate::time::control::SemiActiveRule;
use crate::time::linear::method_name;
use crate::time::linear::TIME_BLOCK;
use crate::time::ode::Switched;
use crate::time::response::{Collect, SolverStats, TimeResponse, TimeSink};

/// How the exact route steps: a base step, outputs every `out_every` base steps, a controller
/// decision every `decide_every` (0: never, the loop is linear throughout).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Schedule {
    /// The base step, s.
    pub step_s: f64,
    /// Base steps per output sample.
    pub out_every: usize,
    /// Base steps per controller decision (0: none).
    pub decide_every: usize,
}

/// `n` when `ratio` is within 1e-9 of the whole number n ≥ 1.
fn whole(ratio: f64) -> Option<usize> {
    let n = ratio.round();
    (n >= 1.0 && (ratio - n).abs() <= 1e-9 * n && n < 1e12).then_some(n as usize)
}

impl ControlledVehicle {
    /// The exact route's schedule for outputs every `dt_s`, or why there is none.
    pub fn exact_schedule(&self, dt_s: f64) -> std::result::Result<Schedule, &'static str> {
        match &self.law {
            Law::ActiveSkyhook(_) | Law::StateFeedback(_) => Ok(Schedule {
                step_s: dt_s,
                out_every: 1,
                decide_every: 0,
            }),
            Law::SemiActive(s) if s.rule == SemiActiveRule::Continuous => {
                Err("a continuous-rule damper's coefficient follows the velocities within a sample")
            }
            Law::SemiActive(s) if s.sample_hz == 0.0 => {
                Err("unsampled switching happens at located guard crossings")
            }
            Law::SemiActive(s) => {
                let period = 1.0 / s.sample_hz;
                if let Some(n) = whole(period / dt_s) {
                    Ok(Schedule {
                        step_s: dt_s,
                        out_every: 1,
                        decide_every: n,
                    })
                } else if let Some(n) = whole(dt_s / period) {
                    Ok(Schedule {
                        step_s: period,
                        out_every: n,
                        decide_every: 1,
                    })
                } else {
                    Err("the controller period and the output step are not whole multiples of one another")
                }
            }
            Law::Mr { .. } => Err("the MR damper (Bouc-Wen) is nonlinear"),
        }
    }

    /// The exact route's schedule for this grid: [`ControlledVehicle::exact_schedule`], and
    /// every kink or jump of the roads on a base step (between steps the hold would smear it;
    /// the integrator stops there instead).
    pub fn exact_schedule_for(
        &self,
        time_s: &[f64],
    ) -> std::result::Result<Schedule, &'static str> {
        let dt = crate::time::linear::uniform_step(time_s)
            .map_err(|_| "the time grid is not uniform")?;
        let plan = self.exact_schedule(dt)?;
        let t_end = *time_s.last().unwrap_or(&0.0);
        let off_grid = self
            .roads
            .iter()
            .flat_map(|r| r.breakpoints(t_end))
            .any(|b| {
                let k = (b / plan.step_s).round();
                (b - k * plan.step_s).abs() > 1e-9 * plan.step_s.max(b)
            });
        if off_grid {
            return Err("a kink or jump of the road falls between samples");
        }
        Ok(plan)
    }

    /// The closed loop's (A, B_road) when the controlled elements hold `held`:
    /// f = K x + L u_road, so A + B_act K and B_road + B_act L.
    fn closed_loop(&self, held: &[f64]) -> (Mat<f64>, Mat<f64>) {
        let np = self.n_plant();
        let nr = self.n_road;
        let mut k = Mat::<f64>::zeros(self.elements.len(), np);
        let mut l = Mat::<f64>::zeros(self.elements.len(), nr);
        for (e, el) in self.elements.iter().enumerate() {
            // f = −g_x·x − g_u·u for the law's (g_x, g_u)
            let (gx, gu): (Vec<f64>, Vec<f64>) = match &self.law {
                Law::SemiActive(s) => {
                    let c = s.coefficient(0.0, 0.0, held[e] > 0.5);
                    (
                        el.body_vel
                            .c
                            .iter()
                            .zip(&el.wheel_vel.c)
                            .map(|(b, w)| c * (b - w))
                            .collect(),
                        el.body_vel
                            .d
                            .iter()
                            .zip(&el.wheel_vel.d)
                            .map(|(b, w)| c * (b - w))
                            .collect(),
                    )
                }
                Law::ActiveSkyhook(c) => (
                    el.body_vel.c.iter().map(|b| c * b).collect(),
                    el.body_vel.d.iter().map(|b| c * b).collect(),
                ),
                Law::StateFeedback(gains) => (gains[e * np..(e + 1) * np].to_vec(), vec![0.0; nr]),
                Law::Mr { .. } => unreachable!("no exact schedule"),
            };
            for s in 0..np {
                k[(e, s)] = -gx[s];
            }
            for j in 0..nr {
                l[(e, j)] = -gu[j];
            }
        }
        let b_road = Mat::from_fn(np, nr, |i, j| self.plant.b[(i, j)]);
        let b_act = Mat::from_fn(np, self.elements.len(), |i, j| self.plant.b[(i, nr + j)]);
        (&self.plant.a + &b_act * &k, b_road + &b_act * &l)
    }

    /// The run on `time_s` (uniform, from 0) by exact stepping; refused (with the reason) when
    /// the closed loop is not linear between samples.
    pub fn simulate_exact(&self, time_s: &[f64]) -> Result<TimeResponse> {
        let mut all = Collect::new();
        self.simulate_exact_into(time_s, &[], &mut all)?;
        Ok(all.into_response())
    }

    /// Every channel of the run (plant outputs, then the elements').
    pub fn channels(&self) -> Vec<Channel> {
        let mut channels = self.plant.outputs.clone();
        channels.extend(self.extra_channels());
        channels
    }

    /// [`ControlledVehicle::simulate_exact`] streamed: the named `outputs` (empty: all) go to
    /// `sink` in blocks as they are computed.
    pub fn simulate_exact_into(
        &self,
        time_s: &[f64],
        outputs: &[String],
        sink: &mut dyn TimeSink,
    ) -> Result<()> {
        let plan = self.exact_schedule_for(time_s).map_err(|why| {
            Error::Refused(format!(
                "no exact route for '{}': {why}; use the integrator",
                self.label
            ))
        })?;
        let (np, nr, nu) = (self.n_plant(), self.n_road, self.plant.inputs.len());
        let all = self.channels();
        let pick: Vec<usize> = if outputs.is_empty() {
            (0..all.len()).collect()
        } else {
            outputs
                .iter()
                .map(|o| {
                    all.iter()
                        .position(|c| c.name == o.as_str())
                        .ok_or_else(|| Error::UnknownChannel {
                            kind: "output",
                            name: o.clone(),
                            available: crate::channel::names(&all),
                        })
                })
                .collect::<Result<_>>()?
        };
        let channels: Vec<Channel> = pick.iter().map(|&i| all[i].clone()).collect();
        let mut wanted = vec![false; self.plant.outputs.len()];
        for &i in &pick {
            if i < wanted.len() {
                wanted[i] = true;
            }
        }
        if sink.holds_values() {
            crate::budget::check_time_response(time_s.len(), channels.len())?;
        }
        let base_steps = (time_s.len() - 1) * plan.out_every;
        if let Some(samples) = base_steps.checked_div(plan.decide_every) {
            crate::budget::check_count(
                "controller samples (duration x sample_hz)",
                samples as f64,
                crate::budget::MAX_CONTROLLER_SAMPLES,
                "`controller.sample_hz`",
                1.0 / (plan.step_s * plan.decide_every as f64),
            )?;
        }
        let n_held = self.n_held();
        // one discretisation per damping state (2^elements of them at most), made when first met
        let mut cache: Vec<Option<DiscreteStep>> = (0..1usize << n_held).map(|_| None).collect();
        let key = |held: &[f64]| -> usize {
            held.iter()
                .enumerate()
                .map(|(i, h)| usize::from(*h > 0.5) << i)
                .sum()
        };

        sink.start(&channels, method_name(HOLD))?;
        let mut block = Vec::with_capacity(TIME_BLOCK * channels.len());
        let mut block_start = 0;
        let mut stats = SolverStats::default();
        let mut x = vec![0.0; np];
        let mut next = vec![0.0; np];
        let mut held = vec![0.0; n_held];
        let mut u = vec![0.0; nu];
        let mut rate = vec![0.0; nu];
        let mut coeffs = vec![[0.0; 4]; nr];
        let mut row = Vec::with_capacity(channels.len());
        self.decide(0.0, &x, &mut held);
        for j in 0..=base_steps {
            let t = j as f64 * plan.step_s;
            if j % plan.out_every == 0 {
                let k = j / plan.out_every;
                self.outputs_at(
                    time_s[k],
                    &x,
                    &held,
                    (&mut u, &mut rate),
                    &mut row,
                    Some(&wanted),
                );
                for &i in &pick {
                    if !row[i].is_finite() {
                        return Err(Error::Numerical(format!(
                            "output '{}' is not finite at t = {} s (the run diverged)",
                            all[i].name, time_s[k]
                        )));
                    }
                    block.push(row[i]);
                }
                if k + 1 - block_start == TIME_BLOCK || k + 1 == time_s.len() {
                    if !sink.block(&time_s[block_start..=k], &block)? {
                        return Ok(());
                    }
                    block.clear();
                    block_start = k + 1;
                }
            }
            if j == base_steps {
                break;
            }
            if plan.decide_every > 0 && j > 0 && j % plan.decide_every == 0 {
                self.decide(t, &x, &mut held);
            }
            let kh = key(&held);
            if cache[kh].is_none() {
                let (a, b) = self.closed_loop(&held);
                cache[kh] = Some(DiscreteStep::new(&discretize(&a, &b, plan.step_s, HOLD)?));
            }
            let step = cache[kh].as_ref().expect("made above");
            let t_next = (j + 1) as f64 * plan.step_s;
            for (r, road) in self.roads.iter().enumerate() {
                coeffs[r] = HOLD.coefficients(
                    plan.step_s,
                    road.value_rate(t),
                    road.value_rate_before(t_next),
                );
            }
            step.advance(&x, &coeffs, &mut next);
            std::mem::swap(&mut x, &mut next);
            stats.accepted_steps += 1;
        }
        // as the integrator counts them: every sample time in (0, t_end]
        stats.controller_samples = base_steps.checked_div(plan.decide_every).unwrap_or(0);
        sink.finish(stats)
    }
}
