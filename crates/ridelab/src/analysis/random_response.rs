//! Random-road response: RMS of every output under an ISO 8608 road, exactly by one Lyapunov
//! solve for w = 2 (road velocity is white), or by spectral integration for any waviness and
//! for the half car on one track (rear = front delayed by wheelbase/speed). ISO 2631-1 weighted
//! comfort values come from the same solve, with the weighting filters cascaded.
//!
//! Infinite answers are answers: an output whose response to a static road offset is non-zero
//! (absolute displacements, pitch on independent tracks) is not stationary under a rough road,
//! and an output with direct feedthrough of white road velocity (wheel acceleration with tyre
//! damping) has infinite variance. Both are reported as such, with the reason.

use faer::prelude::*;
use faer::{c64, Mat};
use serde::Serialize;

use crate::analysis::comfort::{comfort_label, Weighting, K_PITCH_M_PER_RAD, K_ROLL_M_PER_RAD};
use crate::analysis::quadrature::integrate_log_partial;
use crate::channel::Channel;
use crate::channel::Label;
use crate::error::{Error, Result};
use crate::lti::eigen::Eigen;
use crate::lti::freqresp::PreparedResponse;
use crate::lti::lyapunov::lyapunov;
use crate::lti::scaling::coordinates_for_stiff;
use crate::lti::StateSpace;
use crate::model::multibody::TrackLayout;
use crate::model::RoadSite;
use crate::road::Coherence;
use crate::road::RoadSpectrum;
use crate::second_order::all_finite;

/// How the road excites the wheels.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Tracks {
    /// Every input sees the same road; input k is delayed by `delays_s[k]` (rear = L/v).
    OneTrack,
    /// Every input sees its own road, uncorrelated, same spectrum.
    Independent,
    /// A two-track vehicle (full car, truck): each input on the left or right track of one
    /// road, delayed by its distance behind the front-most contact, the tracks related by a
    /// left/right coherence.
    TwoTracks(TwoTracks),
}

/// The most road inputs a [`TwoTracks`] layout holds (a three-axle truck has six).
pub const MAX_ROAD_SITES: usize = 16;

/// Where each road input of a two-track vehicle lies (a fixed-size layout, so an excitation
/// stays `Copy`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TwoTracks {
    /// Left/right coherence of the road.
    pub coherence: Coherence,
    /// Distance between the tracks, m.
    pub track_m: f64,
    #[serde(skip)]
    n: usize,
    #[serde(skip)]
    behind_m: [f64; MAX_ROAD_SITES],
    #[serde(skip)]
    right: [bool; MAX_ROAD_SITES],
}

impl TwoTracks {
    /// The layout of a model's road inputs (`Model::road_sites`); a contact on the centre line
    /// runs in the left track.
    pub fn from_sites(sites: &[RoadSite], coherence: Coherence) -> Result<TwoTracks> {
        if sites.len() > MAX_ROAD_SITES {
            return Err(Error::argument(
                "road inputs",
                sites.len(),
                format!(
                    "a random-road RMS on two tracks takes at most {MAX_ROAD_SITES} road inputs"
                ),
            ));
        }
        let layout = TrackLayout::of(sites);
        let mut t = TwoTracks {
            coherence,
            track_m: layout.track_m().unwrap_or(0.0).max(0.0),
            n: sites.len(),
            behind_m: [0.0; MAX_ROAD_SITES],
            right: [false; MAX_ROAD_SITES],
        };
        for (k, s) in sites.iter().enumerate() {
            t.behind_m[k] = layout.x_front_m - s.x_m;
            t.right[k] = s.track == "right";
        }
        Ok(t)
    }

    /// Per input: how far behind the front-most contact, m.
    pub fn behind_m(&self) -> &[f64] {
        &self.behind_m[..self.n]
    }

    /// Per input: on the right track.
    pub fn on_right(&self) -> &[bool] {
        &self.right[..self.n]
    }
}

/// A road at a speed, and how it reaches the inputs.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct RoadExcitation {
    /// The road's spectrum.
    pub road: RoadSpectrum,
    /// Vehicle speed, m/s.
    pub speed_m_s: f64,
    /// How the road reaches the inputs.
    pub tracks: Tracks,
    /// Wheelbase for the one-track delay (half car), m.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub wheelbase_m: Option<f64>,
}

/// Which road model a random-road result is computed on: the one every command (`rms`,
/// `sweep`, the report's ride tables, Python) takes unless told otherwise, or every input on
/// its own uncorrelated road.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum RoadModel {
    /// A quarter or half car on one track (the rear reads the front's road wheelbase/speed
    /// later); a full car or multibody model on two tracks related by this left/right
    /// coherence, rear contacts delayed.
    Default(crate::road::Coherence),
    /// Every road input on its own road, uncorrelated.
    Independent,
}

impl Default for RoadModel {
    /// One track, or two tracks on Robson's isotropic surface: what every command takes.
    fn default() -> Self {
        RoadModel::Default(crate::road::Coherence::default())
    }
}

impl RoadExcitation {
    /// The excitation of `model` by `road` at `speed_m_s` under `road_model`: one track with the
    /// rear delayed by wheelbase/speed (quarter and half cars), two tracks related by a coherence
    /// with every contact delayed by its distance behind the front-most (full cars, multibody
    /// models), or every input on its own road ([`RoadModel::Independent`]).
    ///
    /// ```
    /// use ridelab::analysis::random_response::{RoadExcitation, RoadModel, Tracks};
    /// use ridelab::road::{RoadClass, RoadSpectrum};
    /// let model = ridelab::Model::zhang2016();
    /// let road = RoadSpectrum::iso8608(RoadClass::C);
    /// let exc = RoadExcitation::for_model(&model, road, 20.0, RoadModel::default())?;
    /// assert_eq!(exc.tracks, Tracks::OneTrack); // a half car: the rear follows the front
    /// # Ok::<(), ridelab::Error>(())
    /// ```
    ///
    /// # Errors
    /// The contacts' layout when a two-track vehicle's sites cannot be placed on two tracks
    /// (`TwoTracks::from_sites`). The speed is checked where the RMS is computed.
    pub fn for_model(
        model: &crate::model::Model,
        road: RoadSpectrum,
        speed_m_s: f64,
        road_model: RoadModel,
    ) -> Result<RoadExcitation> {
        let two_tracks = model.on_two_tracks();
        let tracks = match road_model {
            RoadModel::Independent => Tracks::Independent,
            RoadModel::Default(c) if two_tracks => {
                Tracks::TwoTracks(TwoTracks::from_sites(&model.road_sites()?, c)?)
            }
            RoadModel::Default(_) => Tracks::OneTrack,
        };
        Ok(RoadExcitation {
            road,
            speed_m_s,
            tracks,
            // the one-track delay's wheelbase; a two-track layout carries its own distances
            wheelbase_m: model
                .axle_distances_m()
                .filter(|_| !two_tracks)
                .map(|(a, b)| a + b),
        })
    }

    /// The road model's name as outputs state it: `one_track`, `independent`,
    /// `two_tracks_none`, `two_tracks_full`, `two_tracks_isotropic`.
    pub fn road_model_name(&self) -> String {
        match self.tracks {
            Tracks::OneTrack => "one_track".into(),
            Tracks::Independent => "independent".into(),
            Tracks::TwoTracks(t) => format!("two_tracks_{}", t.coherence.name()),
        }
    }

    fn delays_s(&self, n_inputs: usize) -> Vec<f64> {
        match (self.tracks, self.wheelbase_m) {
            (Tracks::OneTrack, Some(l)) if n_inputs == 2 => vec![0.0, l / self.speed_m_s],
            (Tracks::TwoTracks(t), _) => t.behind_m().iter().map(|x| x / self.speed_m_s).collect(),
            _ => vec![0.0; n_inputs],
        }
    }
}

/// RMS of one output (`rms` is absent with a `reason` when it is infinite).
#[derive(Debug, Clone, Serialize)]
#[non_exhaustive]
pub struct OutputRms {
    /// The output's name.
    pub output: String,
    /// Its unit.
    pub unit: String,
    /// The RMS, in `unit`; None when the route could not vouch for it (see `reason`).
    pub rms: Option<f64>,
    /// Why there is no RMS.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reason: Option<String>,
    /// Tyre loads: RMS / static load (above 1/3 the tyre may lift off).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rms_fraction_of_static_load: Option<f64>,
}

/// ISO 2631-1 weighted values and the comfort label.
#[derive(Debug, Clone, Serialize)]
#[non_exhaustive]
pub struct Comfort {
    /// "iso2631" or "none".
    pub weighting: &'static str,
    /// Wk-weighted RMS body acceleration, m/s².
    pub body_accel_wk_rms_m_s2: f64,
    /// We-weighted RMS pitch acceleration, rad/s² (half car).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pitch_accel_we_rms_rad_s2: Option<f64>,
    /// The pitch factor of the combination, m/rad.
    pub k_pitch_m_per_rad: f64,
    /// Wk-weighted RMS seat acceleration, m/s² (a model with a `seat_accel` output).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub seat_accel_wk_rms_m_s2: Option<f64>,
    /// We-weighted RMS roll acceleration, rad/s² (a model with `roll_accel`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub roll_accel_we_rms_rad_s2: Option<f64>,
    /// The roll factor of the combination, m/rad (with a roll axis).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub k_roll_m_per_rad: Option<f64>,
    /// The axes that enter `combined_m_s2`: (axis, output, weighting, k).
    pub axes: Vec<ComfortAxis>,
    /// a_v = √Σ (k·a_w)² over `axes` (vertical at the seat when there is one, else at the
    /// body centre), m/s².
    pub combined_m_s2: f64,
    /// ISO 2631-1 Annex C's comfort words for a_v.
    pub label: String,
    /// How to read the label.
    pub note: &'static str,
}

/// One axis of the ISO 2631-1 combination.
#[derive(Debug, Clone, Serialize)]
pub struct ComfortAxis {
    /// `z`, `r_x` (roll) or `r_y` (pitch).
    pub axis: &'static str,
    /// The output weighted.
    pub output: &'static str,
    /// `Wk` or `We`.
    pub weighting: &'static str,
    /// Its factor (1 for z, m/rad for rotations).
    pub k: f64,
    /// Its weighted RMS.
    pub weighted_rms: f64,
}

/// Everything an RMS run produces.
#[derive(Debug, Clone, Serialize)]
#[non_exhaustive]
pub struct RmsResult {
    /// The route: "lyapunov" or "spectral".
    pub method: &'static str,
    /// Every output's RMS.
    pub outputs: Vec<OutputRms>,
    /// ISO 2631-1 comfort, when the system has the body outputs it needs.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub comfort: Option<Comfort>,
    /// Lyapunov route: ‖A X + X Aᵀ + Q‖ relative to its terms.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lyapunov_relative_residual: Option<f64>,
    /// Spectral route: the integration's relative tolerance.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub integration_relative_tolerance: Option<f64>,
    /// κ₁(V) when the Lyapunov equation was solved in modal coordinates.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub eigenvector_condition: Option<f64>,
}

impl RmsResult {
    /// The same result for a road whose amplitude is `k` times larger (G_d(n0) × k²): every
    /// RMS scales by k; the comfort label is re-read from the scale.
    pub fn scaled(&self, k: f64) -> RmsResult {
        let mut r = self.clone();
        for o in &mut r.outputs {
            o.rms = o.rms.map(|v| v * k);
            o.rms_fraction_of_static_load = o.rms_fraction_of_static_load.map(|v| v * k);
        }
        if let Some(c) = &mut r.comfort {
            c.body_accel_wk_rms_m_s2 *= k;
            c.pitch_accel_we_rms_rad_s2 = c.pitch_accel_we_rms_rad_s2.map(|v| v * k);
            c.seat_accel_wk_rms_m_s2 = c.seat_accel_wk_rms_m_s2.map(|v| v * k);
            c.roll_accel_we_rms_rad_s2 = c.roll_accel_we_rms_rad_s2.map(|v| v * k);
            c.axes.iter_mut().for_each(|a| a.weighted_rms *= k);
            c.combined_m_s2 *= k;
            c.label = comfort_label(c.combined_m_s2);
        }
        r
    }

    /// The RMS of the output named `output` (None if absent or refused).
    pub fn rms(&self, output: &str) -> Option<f64> {
        self.outputs
            .iter()
            .find(|o| o.output == output)
            .and_then(|o| o.rms)
    }
}

/// The system restricted to its road inputs (unit m), when it also has force inputs
/// (actuators, N or N m): a random road drives the wheels, and an actuator that nothing
/// commands applies no force, so its column must not be integrated against the road's PSD
/// (it was: an actuator's m/N response counted as a road input made RMS values 27× too
/// large). `None` when every input is a road input; an error when none is.
pub(crate) fn road_inputs_only(sys: &StateSpace) -> Result<Option<StateSpace>> {
    let roads: Vec<&str> = sys
        .inputs
        .iter()
        .filter(|c| c.unit == "m")
        .map(|c| &*c.name)
        .collect();
    if roads.len() == sys.inputs.len() {
        return Ok(None);
    }
    if roads.is_empty() {
        return Err(Error::argument(
            "inputs",
            crate::channel::names(&sys.inputs),
            "a random-road RMS needs at least one road displacement input (a contact); \
             these are all force inputs",
        ));
    }
    let outputs: Vec<&str> = sys.outputs.iter().map(|c| &*c.name).collect();
    Ok(Some(sys.select(&roads, &outputs)?))
}

/// The channels that get a comfort weighting: (output, weighting), when the model has them.
pub fn comfort_channels(sys: &StateSpace) -> Vec<(&'static str, Weighting)> {
    [
        ("body_accel", Weighting::Wk),
        ("pitch_accel", Weighting::We),
        ("seat_accel", Weighting::Wk),
        ("roll_accel", Weighting::We),
    ]
    .into_iter()
    .filter(|(o, _)| sys.output_index(o).is_ok())
    .collect()
}

/// The same system driven by road *velocity*: x̃ = x + A⁻¹B u gives x̃' = A x̃ + A⁻¹B u',
/// y = C x̃ + H(0) u + E u'. Returns (A, A⁻¹B, C, E) as a state space and H(0) = D − C A⁻¹ B,
/// the response to a static offset (non-zero = not stationary under a rough road).
pub fn velocity_input(sys: &StateSpace) -> Result<(StateSpace, Mat<f64>)> {
    let a_inv_b = sys.a.partial_piv_lu().solve(&sys.b);
    if !all_finite(&a_inv_b)
        || (&sys.a * &a_inv_b - &sys.b).norm_max() > 1e-9 * (1.0 + sys.b.norm_max())
    {
        return Err(Error::Numerical(
            "A is singular (a pole at 0 Hz): no static equilibrium under a road offset".into(),
        ));
    }
    let dc = &sys.d - &sys.c * &a_inv_b;
    let inputs = sys
        .inputs
        .iter()
        .map(|c| {
            Channel::new(
                format!("{}_rate", c.name),
                format!("{}/s", c.unit),
                format!("rate of {}", c.name),
            )
        })
        .collect();
    let v = StateSpace {
        a: sys.a.clone(),
        b: a_inv_b,
        c: sys.c.clone(),
        d: sys.e.clone(),
        e: Mat::zeros(sys.outputs.len(), sys.inputs.len()),
        states: sys.states.clone(),
        inputs,
        outputs: sys.outputs.clone(),
        second_order: None,
    };
    Ok((v, dc))
}

/// Which outputs respond to a static road offset: |H_i(0)| = |D − C A⁻¹B| against the size of
/// the terms it is the difference of, Σ_k |c_ik||(A⁻¹B)_kj| + |d_ij| (true when it is really
/// non-zero for some input). `c` and `a_inv_b` in the well-scaled coordinates, where the
/// cancellation is honest.
///
/// `tol` is relative: 1e-9, or more for a stiff model, whose assembled K already carries rounding
/// of ε·k_max, i.e. a static response of ε·k_max/k_min where the exact one is 0 (a 1e12 N/m
/// spring beside 1.7e4 N/m ones gave 6e-9 m/m of rear travel for a front offset).
/// A static gain below this fraction of the terms it is made of is an exact zero: the model's
/// matrices carry the rounding of their assembly, 64 ε times the stiffness ratio of the terms
/// (a 1e12 N/m spring's rounding leaves 1e-8 of them in a travel that no static offset
/// reaches), and never less than 1e-9 of them. Only for a system without its second-order
/// form (built from matrices): a model's vehicle is judged by its direct solve's rounding floor
/// ([`static_gain`]), which is sharper where the stiff elements do not carry the load.
fn static_zero(stiffness_ratio: f64) -> f64 {
    (64.0 * f64::EPSILON * stiffness_ratio).max(1e-9)
}

/// H(0) of a system with its second-order form, by K Q = K_i U, and per entry the rounding
/// floor below which it could as well be 0 (`DirectSolver::rounding_floor`: the data's own
/// rounding carried through the adjoint); `None` for a system built from matrices.
fn static_gain(sys: &StateSpace) -> Result<Option<(Mat<c64>, Mat<f64>)>> {
    let Some(form) = &sys.second_order else {
        return Ok(None);
    };
    let mut solver = form.solver();
    let zero = c64::new(0.0, 0.0);
    solver.solve_at(zero)?;
    let h = solver.last().0.clone();
    let finite = (0..h.ncols()).all(|j| (0..h.nrows()).all(|i| h[(i, j)].re.is_finite()));
    let floor = solver.rounding_floor(zero);
    Ok(finite.then_some((h, floor)))
}

/// Outputs that no road input reaches (every channel below the data's rounding floor at 40
/// frequencies over the modes' band and 0 Hz, by the direct second-order solve) have an RMS of
/// exactly 0: the routes' own rounding (a Lyapunov solve mixes every state) is not a response.
/// A system without its second-order form keeps the routes' values.
fn zero_where_unreached(sys: &StateSpace, r: &mut RmsResult) -> Result<()> {
    let road_only = road_inputs_only(sys)?;
    let sys = road_only.as_ref().unwrap_or(sys);
    let Some(form) = &sys.second_order else {
        return Ok(());
    };
    let poles = sys.poles()?;
    let mags: Vec<f64> = poles
        .iter()
        .map(|p| p.norm())
        .filter(|m| *m > 0.0)
        .collect();
    let lo = mags.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = mags.iter().copied().fold(0.0, f64::max);
    if !(lo.is_finite() && hi > 0.0) {
        return Ok(());
    }
    let mut solver = form.solver();
    let mut unreached = vec![true; sys.outputs.len()];
    let points = 40;
    for k in 0..=points {
        let s = if k == points {
            c64::new(0.0, 0.0)
        } else {
            c64::new(
                0.0,
                0.1 * lo * (100.0 * hi / lo).powf(k as f64 / (points - 1) as f64),
            )
        };
        solver.solve_at(s)?;
        let floor = solver.rounding_floor(s);
        let h = solver.last().0;
        for (i, u) in unreached.iter_mut().enumerate() {
            *u = *u && (0..h.ncols()).all(|j| h[(i, j)].norm() <= floor[(i, j)]);
        }
        if !unreached.iter().any(|u| *u) {
            return Ok(());
        }
    }
    let names: Vec<&str> = (0..sys.outputs.len())
        .filter(|&i| unreached[i])
        .map(|i| &*sys.outputs[i].name)
        .collect();
    for o in r
        .outputs
        .iter_mut()
        .filter(|o| names.contains(&o.output.as_str()))
    {
        o.rms = Some(0.0);
        o.reason = None;
        if o.rms_fraction_of_static_load.is_some() {
            o.rms_fraction_of_static_load = Some(0.0);
        }
    }
    Ok(())
}

/// Per output: whether the road's static offset reaches it under `exc` (the inputs' static
/// responses combined as the tracks combine them at 0 Hz: a roll that the two tracks' equal
/// offsets cancel is not reached); `None` without a second-order form.
fn static_offset_reaches(
    sys: &StateSpace,
    exc: &RoadExcitation,
    f_lo: f64,
) -> Result<Option<Vec<bool>>> {
    let Some((h, floor)) = static_gain(sys)? else {
        return Ok(None);
    };
    let (ny, nu) = (h.nrows(), h.ncols());
    let values: Vec<c64> = (0..ny)
        .flat_map(|i| (0..nu).map(move |j| (i, j)))
        .map(|(i, j)| h[(i, j)])
        .collect();
    // at 0 Hz: the phasors are 1 and the coherence its long-wave limit, 1 for an isotropic
    // road (evaluated, ρ(n) rounds to 1 − ε and would leave a roll ε of a static response)
    let at_zero = match exc.tracks {
        Tracks::TwoTracks(t) if t.coherence == crate::road::Coherence::Isotropic => {
            RoadExcitation {
                tracks: Tracks::TwoTracks(TwoTracks {
                    coherence: crate::road::Coherence::Full,
                    ..t
                }),
                ..*exc
            }
        }
        _ => *exc,
    };
    let p = transfer_power_of(&values, ny, &at_zero, &vec![0.0; nu], &[1e-9 * f_lo])?;
    Ok(Some(
        (0..ny)
            .map(|i| {
                // the floors add in amplitude where the inputs add coherently
                let floor: f64 = (0..nu).map(|j| floor[(i, j)]).sum();
                p[i][0] > floor * floor
            })
            .collect(),
    ))
}

fn nonstationary(
    c: &Mat<f64>,
    a_inv_b: &Mat<f64>,
    d: &Mat<f64>,
    tol: f64,
) -> (Mat<f64>, Vec<bool>) {
    let dc = d - c * a_inv_b;
    // The size is the row's largest over the inputs: a channel whose terms are all tiny (the
    // rear wheel for a front offset) is 0, not "relatively" non-zero.
    let flags = (0..c.nrows())
        .map(|i| {
            let size = (0..a_inv_b.ncols())
                .map(|j| {
                    d[(i, j)].abs()
                        + (0..c.ncols())
                            .map(|k| (c[(i, k)] * a_inv_b[(k, j)]).abs())
                            .sum::<f64>()
                })
                .fold(0.0, f64::max);
            (0..a_inv_b.ncols()).any(|j| dc[(i, j)].abs() > tol * size.max(f64::MIN_POSITIVE))
        })
        .collect();
    (dc, flags)
}

/// The relative accuracy promised for a Lyapunov-route variance; an output whose first-order
/// error estimate exceeds it is `null` with the reason (and `rms --method auto` integrates the
/// spectrum instead).
pub const LYAPUNOV_TOLERANCE: f64 = 1e-6;

/// First-order forward-error estimate of a variance `c X cᵀ` from a Lyapunov solve: the
/// solve's relative error ε·‖A‖_F/sep (sep ≥ 2 min|Re λ| estimated by it) times the
/// cancellation in the contraction, Σ|c_a||X_ab||c_b| / |c X cᵀ|.
fn variance_error_estimate(abs_sum: f64, var: f64, solve_condition: f64) -> f64 {
    if abs_sum == 0.0 {
        return 0.0;
    }
    16.0 * f64::EPSILON * solve_condition * abs_sum / var.abs().max(f64::MIN_POSITIVE)
}

/// ‖A‖_F / (2 min|Re λ|): the conditioning of the Lyapunov operator, by its eigenvalues.
fn lyapunov_condition(a: &Mat<f64>, lambda: &[c64]) -> f64 {
    let sep = lambda
        .iter()
        .map(|l| 2.0 * l.re.abs())
        .fold(f64::INFINITY, f64::min);
    a.norm_l2() / sep.max(f64::MIN_POSITIVE)
}

/// Exact RMS for a w = 2 road on independent tracks (or a single input): one Lyapunov solve on
/// the velocity-input realisation with the comfort filters cascaded.
pub fn rms_lyapunov(
    sys: &StateSpace,
    exc: &RoadExcitation,
    static_loads: &[(Label, f64)],
) -> Result<RmsResult> {
    rms_exact(sys, exc, static_loads, None)
}

/// [`rms_lyapunov`], solving the Lyapunov equation in modal coordinates when `eig` (of `sys.a`,
/// e.g. shared by a sweep) is well conditioned and no vehicle pole sits on a weighting-filter
/// pole; otherwise by Bartels–Stewart on the cascade. Both give the same covariance (tested to
/// 1e-9 on every data file), the modal one in O(n²) once Λ and V are known.
pub fn rms_exact(
    sys: &StateSpace,
    exc: &RoadExcitation,
    static_loads: &[(Label, f64)],
    eig: Option<&Eigen>,
) -> Result<RmsResult> {
    let mut r = rms_exact_of(sys, exc, static_loads, eig)?;
    zero_where_unreached(sys, &mut r)?;
    Ok(r)
}

fn rms_exact_of(
    sys: &StateSpace,
    exc: &RoadExcitation,
    static_loads: &[(Label, f64)],
    eig: Option<&Eigen>,
) -> Result<RmsResult> {
    let road_only = road_inputs_only(sys)?;
    let sys = road_only.as_ref().unwrap_or(sys);
    // the modal eigen-decomposition is of A, which the selection keeps
    if exc.road.waviness != 2.0 {
        return Err(Error::argument(
            "`waviness`",
            exc.road.waviness,
            "the exact (Lyapunov) route needs w = 2; use the spectral route",
        ));
    }
    // one road input has no other to be correlated with: two tracks are then one road
    if matches!(exc.tracks, Tracks::TwoTracks(_)) && sys.inputs.len() > 1 {
        return Err(Error::argument(
            "tracks",
            "two tracks",
            "inputs on two correlated tracks (a left/right coherence, rear contacts delayed) have no finite-dimensional form for the exact (Lyapunov) route: use the spectral route, or independent roads under every contact",
        ));
    }
    if exc.tracks == Tracks::OneTrack && sys.inputs.len() > 1 {
        return Err(Error::argument(
            "tracks",
            "one track",
            "the front/rear delay is not rational: use the spectral route or independent tracks",
        ));
    }
    // Solve in the undamped-modal, frequency-scaled coordinates when the realisation allows it
    // (`lti::scaling`): the same variances, without the cancellation of stiff models. A⁻¹B is
    // taken there too (cond(A) drops from ≈ ω_max² to ≈ ω_max/ω_min).
    let scaled = coordinates_for_stiff(sys);
    let (v, _) = match &scaled {
        Some(s) => velocity_input(&s.apply(sys))?,
        None => velocity_input(sys)?,
    };
    let own_eig;
    // The modal route when the caller shares an eigendecomposition (a sweep); in the scaled
    // coordinates it must be of the scaled A.
    let eig = match (&scaled, eig) {
        (None, e) => e,
        (Some(_), None) => None,
        (Some(_), Some(_)) => {
            own_eig = Eigen::new(&v.a).ok();
            own_eig.as_ref()
        }
    };
    let weights = comfort_channels(sys);
    // Cascade: states [x; filter states], outputs [vehicle outputs; weighted outputs].
    for (o, _) in &weights {
        let src = v.output_index(o)?;
        if (0..v.inputs.len()).any(|j| v.d[(src, j)] != 0.0) {
            return Err(Error::Numerical(format!(
                "{o} has white-noise feedthrough; it cannot drive a comfort filter"
            )));
        }
    }
    // one-sided velocity PSD W1 (Hz) ↔ intensity W1/2 of E[w(t) w(τ)] = q δ(t − τ)
    let q = 0.5 * exc.road.white_velocity_psd(exc.speed_m_s);
    let nu = v.inputs.len();
    let dc_tol = static_zero(scaled.as_ref().map_or(1.0, |s| s.stiffness_ratio()));
    let (_dc, offset_responds) = nonstationary(&v.c, &v.b, &sys.d, dc_tol);
    // where the model's M, C, K are at hand, the static response is decided from K Q = K_i U
    // (refined in double-double), not from D − C A⁻¹ B, whose rounding passed for a response
    let offset_responds = match static_gain(sys)? {
        Some((h, floor)) => (0..h.nrows())
            .map(|i| (0..h.ncols()).any(|j| h[(i, j)].norm() > floor[(i, j)]))
            .collect(),
        None => offset_responds,
    };
    let reasons: Vec<Option<String>> = (0..v.outputs.len())
        .map(|i| {
            if offset_responds[i] {
                Some("infinite: responds to a static road offset, so it is not stationary under a rough road".to_string())
            } else if (0..nu).any(|j| v.d[(i, j)] != 0.0) {
                Some("infinite: direct feedthrough of white road velocity (tyre damping)".to_string())
            } else {
                None
            }
        })
        .collect();
    // The modal route skips the outputs whose RMS is infinite anyway.
    let finite: Vec<bool> = reasons.iter().map(Option::is_none).collect();
    let modal = eig
        .filter(|e| e.is_well_conditioned())
        .and_then(|e| modal_variances(&v, e, &weights, q, &finite).map(|vars| (vars, e)));
    let (vars, weighted_vars, method, lyapunov_relative_residual, eigenvector_condition) =
        match modal {
            Some(((vars, wvars), e)) => {
                // modal rounding is amplified by κ(V)² on top of the operator's conditioning
                let cond = lyapunov_condition(&v.a, &e.lambda) + e.condition * e.condition;
                let est = |(var, abs): (f64, f64)| (var, variance_error_estimate(abs, var, cond));
                (
                    vars.into_iter().map(est).collect::<Vec<_>>(),
                    wvars.into_iter().map(est).collect::<Vec<_>>(),
                    "lyapunov_modal",
                    None,
                    Some(e.condition),
                )
            }
            None => {
                let (vars, wvars, residual, cond) = cascade_variances(&v, &weights, q)?;
                let est = |(var, abs): (f64, f64)| (var, variance_error_estimate(abs, var, cond));
                (
                    vars.into_iter().map(est).collect(),
                    wvars.into_iter().map(est).collect(),
                    "lyapunov",
                    Some(residual),
                    None,
                )
            }
        };
    let inaccurate = |est: f64| {
        format!(
            "not computed: the Lyapunov route's error estimate {est:.1e} exceeds {LYAPUNOV_TOLERANCE:.0e} (the model's time scales are too far apart for double precision; use the spectral route (`method = spectral`), or make the stiffest/lightest element less extreme)"
        )
    };
    let mut outputs = Vec::new();
    for ((i, ch), reason) in v.outputs.iter().enumerate().zip(reasons) {
        let (var, est) = vars[i];
        let (rms, reason) = match reason {
            Some(r) => (None, Some(r)),
            None if est > LYAPUNOV_TOLERANCE => (None, Some(inaccurate(est))),
            None => (Some(var.max(0.0).sqrt()), None),
        };
        outputs.push(output_rms(ch, rms, reason, static_loads));
    }
    if let Some(&(_, est)) = weighted_vars
        .iter()
        .find(|(_, est)| *est > LYAPUNOV_TOLERANCE)
    {
        return Err(Error::Numerical(inaccurate(est)));
    }
    let weighted: Vec<f64> = weighted_vars.iter().map(|x| x.0.max(0.0).sqrt()).collect();
    Ok(RmsResult {
        method,
        outputs,
        comfort: comfort(&weights, &weighted),
        lyapunov_relative_residual,
        eigenvector_condition,
        integration_relative_tolerance: None,
    })
}

/// Output and weighted-output variances by one Lyapunov solve on the cascade
/// [vehicle; weighting filters], with the solve's relative residual.
/// A variance with Σ|c_a||X_ab||c_b|, the size of the terms it was summed from (for the error
/// estimate).
type Estimated = (f64, f64);

/// Each variance with its term size, and the solve with its residual and the operator's
/// condition ‖A‖/sep.
fn cascade_variances(
    v: &StateSpace,
    weights: &[(&'static str, Weighting)],
    q: f64,
) -> Result<(Vec<Estimated>, Vec<Estimated>, f64, f64)> {
    let filters: Vec<StateSpace> = weights
        .iter()
        .map(|(o, w)| {
            w.state_space(
                Channel::new(o.to_string(), "-", ""),
                Channel::new(format!("{o}_{}", w.name()), "-", ""),
            )
        })
        .collect();
    let n = v.n_states();
    let nf: usize = filters.iter().map(StateSpace::n_states).sum();
    let (ny, nu) = (v.outputs.len(), v.inputs.len());
    let mut a = Mat::<f64>::zeros(n + nf, n + nf);
    let mut b = Mat::<f64>::zeros(n + nf, nu);
    let mut c = Mat::<f64>::zeros(ny + filters.len(), n + nf);
    for i in 0..n {
        for j in 0..n {
            a[(i, j)] = v.a[(i, j)];
        }
        for j in 0..nu {
            b[(i, j)] = v.b[(i, j)];
        }
    }
    for i in 0..ny {
        for j in 0..n {
            c[(i, j)] = v.c[(i, j)];
        }
    }
    let mut off = n;
    for (k, ((o, _), f)) in weights.iter().zip(&filters).enumerate() {
        let src = v.output_index(o)?;
        let m = f.n_states();
        for i in 0..m {
            for j in 0..m {
                a[(off + i, off + j)] = f.a[(i, j)];
            }
            for j in 0..n {
                a[(off + i, j)] = f.b[(i, 0)] * v.c[(src, j)];
            }
            c[(ny + k, off + i)] = f.c[(0, i)];
        }
        for j in 0..n {
            c[(ny + k, j)] = f.d[(0, 0)] * v.c[(src, j)];
        }
        off += m;
    }
    let qb = &b * b.transpose() * faer::Scale(q);
    let sol = lyapunov(&a, &qb)?;
    let var = |row: usize| -> (f64, f64) {
        let cr = Mat::from_fn(1, n + nf, |_, j| c[(row, j)]);
        let value = (&cr * &sol.x * cr.transpose())[(0, 0)].max(0.0);
        let mut abs = 0.0;
        for i in 0..n + nf {
            for j in 0..n + nf {
                abs += (c[(row, i)] * sol.x[(i, j)] * c[(row, j)]).abs();
            }
        }
        (value, abs)
    };
    let vars = (0..ny).map(var).collect();
    let weighted = (0..filters.len()).map(|k| var(ny + k)).collect();
    Ok((
        vars,
        weighted,
        sol.relative_residual,
        lyapunov_condition(&a, &sol.eigenvalues),
    ))
}

/// Residues and poles of a weighting filter, W(s) = d + Σ ρ_m / (s − μ_m), from its own
/// eigendecomposition (once per weighting per process).
struct FilterModal {
    poles: Vec<c64>,
    residues: Vec<c64>,
    d: f64,
}

fn filter_modal(w: Weighting) -> Option<&'static FilterModal> {
    use std::sync::OnceLock;
    static CACHE: [OnceLock<Option<FilterModal>>; 3] =
        [OnceLock::new(), OnceLock::new(), OnceLock::new()];
    let slot = match w {
        Weighting::Wk => 0,
        Weighting::Wd => 1,
        Weighting::We => 2,
    };
    CACHE[slot]
        .get_or_init(|| {
            let f = w.state_space(Channel::new("in", "-", ""), Channel::new("out", "-", ""));
            let e = Eigen::new(&f.a).ok().filter(Eigen::is_well_conditioned)?;
            let (wb, cv) = (e.solve(&f.b), e.times_v(&f.c));
            Some(FilterModal {
                residues: (0..e.lambda.len())
                    .map(|k| cv[(0, k)] * wb[(k, 0)])
                    .collect(),
                poles: e.lambda,
                d: f.d[(0, 0)],
            })
        })
        .as_ref()
}

/// The kernel of the modal Lyapunov solution, `g_ab = −1/(p_a + conj p_b)` (upper triangle,
/// row-major), computed once per pole set and shared by every output.
fn modal_kernel(poles: &[c64]) -> Vec<c64> {
    let mut g = Vec::with_capacity(poles.len() * (poles.len() + 1) / 2);
    for (a, &pa) in poles.iter().enumerate() {
        for &pb in &poles[a..] {
            g.push(-(pa + pb.conj()).inv());
        }
    }
    g
}

/// σ² = q Σ_j Σ_a Σ_b c_aj conj(c_bj) g_ab for H_j(s) = Σ_a c_aj/(s − p_a): the Lyapunov
/// solution in modal coordinates, contracted with the output row.
/// Returns (σ², Σ|terms|), the second for the error estimate (moduli in the l1 sense,
/// |re| + |im|: within √2 of the true ones, and no `hypot` in an O(n²) loop per output).
fn modal_sum(kernel: &[c64], residues: &[Vec<c64>], q: f64) -> (f64, f64) {
    let l1 = |z: c64| z.re.abs() + z.im.abs();
    let mut total = 0.0;
    let mut abs = 0.0;
    for c in residues {
        let mut g = kernel.iter();
        for (a, &ca) in c.iter().enumerate() {
            let gaa = g.next().copied().unwrap_or_default();
            total += ca.norm_sqr() * gaa.re;
            abs += ca.norm_sqr() * l1(gaa);
            // the (a, b) and (b, a) terms are conjugate: each pair counts twice its real part
            let mut acc = c64::new(0.0, 0.0);
            let mut acc_abs = 0.0;
            for (&cb, &gab) in c[a + 1..].iter().zip(g.by_ref()) {
                acc += cb.conj() * gab;
                acc_abs += l1(cb) * l1(gab);
            }
            total += 2.0 * (ca * acc).re;
            abs += 2.0 * l1(ca) * acc_abs;
        }
    }
    (q * total, q * abs)
}

/// Output and weighted-output variances from the vehicle's eigendecomposition: the vehicle's
/// residues, and for a weighted output W·H the partial fractions W(λ_k) r_k / (s − λ_k) +
/// ρ_m H(μ_m) / (s − μ_m). None when a filter is not available in modal form or one of its
/// poles comes within 1e-6 (relative) of a vehicle pole (the fractions would cancel).
fn modal_variances(
    v: &StateSpace,
    eig: &Eigen,
    weights: &[(&'static str, Weighting)],
    q: f64,
    wanted: &[bool],
) -> Option<(Vec<Estimated>, Vec<Estimated>)> {
    let (ny, nu) = (v.outputs.len(), v.inputs.len());
    let wb = eig.solve(&v.b);
    let cv = eig.times_v(&v.c);
    let n = eig.lambda.len();
    let residues = |i: usize| -> Vec<Vec<c64>> {
        (0..nu)
            .map(|j| (0..n).map(|k| cv[(i, k)] * wb[(k, j)]).collect())
            .collect()
    };
    let kernel = modal_kernel(&eig.lambda);
    // 0 for the outputs not wanted: never read.
    let vars: Vec<(f64, f64)> = (0..ny)
        .map(|i| {
            if wanted[i] {
                modal_sum(&kernel, &residues(i), q)
            } else {
                (0.0, 0.0)
            }
        })
        .collect();
    let mut weighted = Vec::new();
    for (o, w) in weights {
        let f = filter_modal(*w)?;
        // |λ − μ| ≤ 1e-6 · √(2(|λ|² + |μ|²)) (≈ 1e-6 (|λ| + |μ|)), squared: no square roots.
        let close = eig.lambda.iter().any(|l| {
            f.poles
                .iter()
                .any(|m| (l - m).norm_sqr() <= 2e-12 * (l.norm_sqr() + m.norm_sqr()))
        });
        if close {
            return None;
        }
        let r = residues(v.output_index(o).ok()?);
        let w_at = |s: c64| -> c64 {
            f.d + f
                .poles
                .iter()
                .zip(&f.residues)
                .map(|(m, rho)| rho / (s - m))
                .sum::<c64>()
        };
        let poles: Vec<c64> = eig.lambda.iter().chain(&f.poles).copied().collect();
        let combined: Vec<Vec<c64>> = r
            .iter()
            .map(|rj| {
                let h_at =
                    |s: c64| -> c64 { eig.lambda.iter().zip(rj).map(|(l, rk)| rk / (s - l)).sum() };
                let own = eig.lambda.iter().zip(rj).map(|(&l, rk)| rk * w_at(l));
                let filt = f
                    .poles
                    .iter()
                    .zip(&f.residues)
                    .map(|(&m, rho)| rho * h_at(m));
                own.chain(filt).collect()
            })
            .collect();
        weighted.push(modal_sum(&modal_kernel(&poles), &combined, q));
    }
    if !vars
        .iter()
        .chain(&weighted)
        .all(|x| x.0.is_finite() && x.1.is_finite())
    {
        return None;
    }
    Some((vars, weighted))
}

fn output_rms(
    ch: &Channel,
    rms: Option<f64>,
    reason: Option<String>,
    static_loads: &[(Label, f64)],
) -> OutputRms {
    let fraction = static_loads
        .iter()
        .find(|(o, _)| *o == ch.name)
        .filter(|(_, l)| *l > 0.0)
        .and_then(|(_, l)| rms.map(|r| r / l))
        .filter(|f| f.is_finite());
    OutputRms {
        output: ch.name.to_string(),
        unit: ch.unit.to_string(),
        rms,
        reason,
        rms_fraction_of_static_load: fraction,
    }
}

fn comfort(weights: &[(&str, Weighting)], values: &[f64]) -> Option<Comfort> {
    let get = |name: &str| {
        weights
            .iter()
            .position(|(o, _)| *o == name)
            .map(|k| values[k])
    };
    let body = get("body_accel")?;
    let seat = get("seat_accel");
    let pitch = get("pitch_accel");
    let roll = get("roll_accel");
    let axis = |axis, output, weighting, k, weighted_rms| ComfortAxis {
        axis,
        output,
        weighting,
        k,
        weighted_rms,
    };
    let mut axes = vec![match seat {
        Some(s) => axis("z", "seat_accel", "Wk", 1.0, s),
        None => axis("z", "body_accel", "Wk", 1.0, body),
    }];
    if let Some(r) = roll {
        axes.push(axis("r_x", "roll_accel", "We", K_ROLL_M_PER_RAD, r));
    }
    if let Some(p) = pitch {
        axes.push(axis("r_y", "pitch_accel", "We", K_PITCH_M_PER_RAD, p));
    }
    let combined = axes
        .iter()
        .map(|a| (a.k * a.weighted_rms).powi(2))
        .sum::<f64>()
        .sqrt();
    Some(Comfort {
        weighting: "iso2631",
        body_accel_wk_rms_m_s2: body,
        pitch_accel_we_rms_rad_s2: pitch,
        k_pitch_m_per_rad: K_PITCH_M_PER_RAD,
        seat_accel_wk_rms_m_s2: seat,
        roll_accel_we_rms_rad_s2: roll,
        k_roll_m_per_rad: roll.map(|_| K_ROLL_M_PER_RAD),
        axes,
        combined_m_s2: combined,
        label: comfort_label(combined),
        note: if seat.is_some() {
            "ISO 2631-1 Wk (vertical, at the seat) and We (the body's roll and pitch, taken as the seat's); the k factors and the comfort scale are from secondary sources, unverified against the standard"
        } else if roll.is_some() {
            "ISO 2631-1 Wk (vertical, body centre) and We (roll and pitch); the k factors and the comfort scale are from secondary sources, unverified against the standard"
        } else {
            "ISO 2631-1 Wk (vertical, body centre) and We (pitch); k_pitch and the comfort scale are from secondary sources, unverified against the standard"
        },
    })
}

/// |Σ_j H_ij e^(−jωτ_j)|² (one track) or Σ_j |H_ij|² (independent) for every output, at each f.
fn transfer_power(
    resp: &PreparedResponse,
    exc: &RoadExcitation,
    freq_hz: &[f64],
) -> Result<Vec<Vec<f64>>> {
    let sys = resp.system();
    let values = resp.values(freq_hz)?;
    let delays = exc.delays_s(sys.inputs.len());
    transfer_power_of(&values, sys.outputs.len(), exc, &delays, freq_hz)
}

/// The transfer power averaged over the delays' interference: inputs that meet the road at
/// different times are taken as incoherent with each other, inputs at the same delay (the left
/// and right wheels of one axle, contacts sharing an input) keep their coherence. Far above
/// the modes this is what the oscillating power averages to, a clean power law for the tail.
fn transfer_power_averaged(
    resp: &PreparedResponse,
    exc: &RoadExcitation,
    freq_hz: &[f64],
) -> Result<Vec<Vec<f64>>> {
    let sys = resp.system();
    let values = resp.values(freq_hz)?;
    let delays = exc.delays_s(sys.inputs.len());
    averaged_power_of(&values, sys.outputs.len(), exc, &delays, freq_hz)
}

/// [`transfer_power_of`] with the interference of different delays averaged out.
fn averaged_power_of(
    values: &[c64],
    ny: usize,
    exc: &RoadExcitation,
    delays: &[f64],
    freq_hz: &[f64],
) -> Result<Vec<Vec<f64>>> {
    let nu = delays.len();
    let mut groups: Vec<f64> = Vec::new();
    for &d in delays {
        if !groups.iter().any(|&g| same_delay(g, d)) {
            groups.push(d);
        }
    }
    let mut total = vec![vec![0.0; freq_hz.len()]; ny];
    let mut part = vec![c64::new(0.0, 0.0); values.len()];
    for &g in &groups {
        for (k, v) in values.iter().enumerate() {
            let j = k % nu;
            part[k] = if same_delay(delays[j], g) {
                *v
            } else {
                c64::new(0.0, 0.0)
            };
        }
        let zero = vec![0.0; nu];
        let p = transfer_power_of(&part, ny, exc, &zero, freq_hz)?;
        for (t, q) in total.iter_mut().zip(&p) {
            for (a, b) in t.iter_mut().zip(q) {
                *a += b;
            }
        }
    }
    Ok(total)
}

fn same_delay(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * a.abs().max(b.abs())
}

/// Per output: whether a feedthrough (`D` or `E`) reaches it under `exc` far above the modes,
/// at `f_hz`: inputs at the same delay add as the tracks' coherence says, inputs at different
/// delays add in power (their interference averages out), and a sum that cancels to the
/// entries' rounding does not reach.
fn feedthrough_reaches(m: &Mat<f64>, exc: &RoadExcitation, f_hz: f64) -> Result<Vec<bool>> {
    let (ny, nu) = (m.nrows(), m.ncols());
    let values: Vec<c64> = (0..ny)
        .flat_map(|i| (0..nu).map(move |j| c64::new(m[(i, j)], 0.0)))
        .collect();
    let power = averaged_power_of(&values, ny, exc, &exc.delays_s(nu), &[f_hz])?;
    Ok((0..ny)
        .map(|i| {
            let each: f64 = (0..nu).map(|j| m[(i, j)].powi(2)).sum();
            each > 0.0 && power[i][0] > 1e-20 * each
        })
        .collect())
}

/// The transfer power of responses `values` (row-major `[frequency][output][input]`) with the
/// inputs delayed by `delays` s.
fn transfer_power_of(
    values: &[c64],
    ny: usize,
    exc: &RoadExcitation,
    delays: &[f64],
    freq_hz: &[f64],
) -> Result<Vec<Vec<f64>>> {
    let nu = delays.len();
    let at = |k: usize, i: usize, j: usize| values[(k * ny + i) * nu + j];
    let mut out = vec![vec![0.0; freq_hz.len()]; ny];
    let mut phasor = vec![c64::new(1.0, 0.0); nu];
    for (k, &f) in freq_hz.iter().enumerate() {
        let w = std::f64::consts::TAU * f;
        // the delays' phasors are the same for every output
        for (p, &tau) in phasor.iter_mut().zip(delays) {
            *p = c64::from_polar(1.0, -w * tau);
        }
        for (i, row) in out.iter_mut().enumerate() {
            row[k] = match exc.tracks {
                Tracks::OneTrack => (0..nu)
                    .map(|j| at(k, i, j) * phasor[j])
                    .sum::<c64>()
                    .norm_sqr(),
                Tracks::Independent => (0..nu).map(|j| at(k, i, j).norm_sqr()).sum(),
                Tracks::TwoTracks(t) => {
                    // |Σ_L|² + |Σ_R|² + 2ρ Re(Σ_L conj Σ_R), Σ_side = Σ H_ij e^(−jωτ_j), written
                    let (mut left, mut right) = (c64::new(0.0, 0.0), c64::new(0.0, 0.0));
                    for (j, &on_right) in t.on_right().iter().enumerate().take(nu) {
                        let h = at(k, i, j) * phasor[j];
                        if on_right {
                            right += h;
                        } else {
                            left += h;
                        }
                    }
                    // as ρ|Σ_L + Σ_R|² + (1 − ρ)(|Σ_L|² + |Σ_R|²): no cancellation when ρ = 1
                    let rho = t.coherence.at(f / exc.speed_m_s, t.track_m);
                    rho * (left + right).norm_sqr()
                        + (1.0 - rho) * (left.norm_sqr() + right.norm_sqr())
                }
            };
        }
    }
    Ok(out)
}

/// Output PSDs (one-sided, unit²/Hz) on a grid: S_i(f) = G(f)·transfer power.
pub fn output_psd(
    sys: &StateSpace,
    exc: &RoadExcitation,
    freq_hz: &[f64],
) -> Result<Vec<Vec<f64>>> {
    let t = transfer_power(&PreparedResponse::new(sys)?, exc, freq_hz)?;
    Ok(t.into_iter()
        .map(|row| {
            row.iter()
                .zip(freq_hz)
                .map(|(p, &f)| p * exc.road.temporal_psd(f, exc.speed_m_s))
                .collect()
        })
        .collect())
}

/// A tail's error as the reason of one output (the message without the error kind's prefix).
fn tail_message(e: &Error) -> String {
    match e {
        Error::Numerical(m) => m.clone(),
        other => other.to_string(),
    }
}

/// The nodes (relative to the tail's edge) at which both spectral tails are sampled.
const TAIL_NODES: [f64; 3] = [1.0 / 3.0, 2.0 / 3.0, 1.0];

/// Monomial coefficients [c0, c1, c2] of the quadratic through (x_k, y_k), by Newton's divided
/// differences.
fn quadratic_through(x: &[f64; 3], y: [f64; 3]) -> [f64; 3] {
    let d1 = (y[1] - y[0]) / (x[1] - x[0]);
    let d2 = ((y[2] - y[1]) / (x[2] - x[1]) - d1) / (x[2] - x[0]);
    [
        y[0] - d1 * x[0] + d2 * x[0] * x[1],
        d1 - d2 * (x[0] + x[1]),
        d2,
    ]
}

/// ∫_0^f0 P(f) df for P sampled at f0/3, 2f0/3, f0 (`p3`), with P(f) = f^p g(f), p the
/// exponent measured from the samples and snapped to the lattice 2k − w of |H|²·G(f), and g
/// the quadratic through the three samples. An exponent ≤ −1 means a divergent integral,
/// which the caller has already reported as infinite; here it is an error.
fn low_frequency_tail(f0: f64, p3: &[f64], w: f64) -> Result<f64> {
    let (a, b, c) = (p3[0], p3[1], p3[2]);
    if a == 0.0 && b == 0.0 && c == 0.0 {
        return Ok(0.0);
    }
    if !(a > 0.0 && b > 0.0 && c > 0.0) {
        return Err(Error::Numerical(
            "the low-frequency end of the spectral integrand is not a power law".into(),
        ));
    }
    let p = ((b / a).log2() + w).round() - w;
    if p <= -1.0 {
        return Err(Error::Numerical(format!(
            "the spectral integrand grows like f^{p} at 0 Hz: the RMS is infinite"
        )));
    }
    // g at x = f/f0 ∈ {1/3, 2/3, 1}; fit g = g0 + g1 x + g2 x² and integrate x^p g(x) on [0, 1]
    let [g0, g1, g2] = quadratic_through(
        &TAIL_NODES,
        [a / TAIL_NODES[0].powf(p), b / TAIL_NODES[1].powf(p), c],
    );
    // ∫_0^f0 f^p g(f/f0) df, with P(f0) = c so that g's units carry f0^-p
    Ok(f0 * (g0 / (p + 1.0) + g1 / (p + 2.0) + g2 / (p + 3.0)))
}

/// ∫_F1^∞ P(f) df for P sampled at 3F1, 1.5F1, F1 (`p3`): with x = F1/f ∈ (0, 1],
/// P(F1/x) = P(F1)·x^(−q)·r(x), q measured and snapped to the lattice 2k − w, r the quadratic
/// through the samples, and ∫ = F1·P(F1)·∫_0^1 x^(−q−2) r(x) dx.
fn high_frequency_tail(f1: f64, p3: &[f64], w: f64) -> Result<f64> {
    let (a, b, c) = (p3[0], p3[1], p3[2]);
    if a == 0.0 && b == 0.0 && c == 0.0 {
        return Ok(0.0);
    }
    if !(a > 0.0 && b > 0.0 && c > 0.0) {
        return Err(Error::Numerical(
            "the high-frequency end of the spectral integrand is not a power law".into(),
        ));
    }
    // P(3F1)/P(1.5F1) = 2^q (1 + O(f_hi/F1)), and P(1.5F1)/P(F1) = 1.5^q: both must say the
    // same q, or the samples are rounding noise rather than a power law
    let q = ((a / b).log2() + w).round() - w;
    let q_near = ((b / c).ln() / 1.5f64.ln() + w).round() - w;
    if q != q_near {
        return Err(Error::Numerical(format!(
            "the high-frequency end of the spectral integrand is not a power law (f^{q} against f^{q_near})"
        )));
    }
    if q >= -1.0 {
        return Err(Error::Numerical(format!(
            "the spectral integrand decays like f^{q} at high frequency: the RMS is infinite"
        )));
    }
    let [r0, r1, r2] = quadratic_through(
        &TAIL_NODES,
        [
            a / c * TAIL_NODES[0].powf(q),
            b / c * TAIL_NODES[1].powf(q),
            1.0,
        ],
    );
    let e = -q - 2.0; // ∫_0^1 x^(e+k) dx = 1/(e+k+1)
    Ok(f1 * c * (r0 / (e + 1.0) + r1 / (e + 2.0) + r2 / (e + 3.0)))
}

/// RMS by adaptive integration of the output PSDs over 0 < f < ∞ to `rel_tol`, any waviness,
/// one track or independent tracks. Divergent integrals are detected from the asymptotic slopes
/// of |H|² at 0 and ∞ against the road's f^(−w) and reported as infinite.
pub fn rms_spectral(
    sys: &StateSpace,
    exc: &RoadExcitation,
    static_loads: &[(Label, f64)],
    rel_tol: f64,
) -> Result<RmsResult> {
    let mut r = rms_spectral_of(sys, exc, static_loads, rel_tol)?;
    zero_where_unreached(sys, &mut r)?;
    Ok(r)
}

fn rms_spectral_of(
    sys: &StateSpace,
    exc: &RoadExcitation,
    static_loads: &[(Label, f64)],
    rel_tol: f64,
) -> Result<RmsResult> {
    let road_only = road_inputs_only(sys)?;
    let sys = road_only.as_ref().unwrap_or(sys);
    // H is the same in any coordinates; the well-scaled ones evaluate it more accurately.
    let similarity = coordinates_for_stiff(sys);
    let scaled = similarity.map(|s| s.apply(sys));
    let sys = scaled.as_ref().unwrap_or(sys);
    let w = exc.road.waviness;
    let poles = sys.poles()?;
    let f_lo = poles.iter().map(|p| p.norm()).fold(f64::INFINITY, f64::min) / std::f64::consts::TAU;
    let f_hi = poles.iter().map(|p| p.norm()).fold(0.0, f64::max) / std::f64::consts::TAU;
    // slope of the transfer power near 0: 2m for a zero of order m at the origin, so the
    // measured ratio is snapped to an even exponent (1e-3 f_lo is low enough for the O(f/f_lo)
    // correction and high enough that H is not rounding noise on a stiff model)
    let (fa, fb) = (1e-3 * f_lo, 2e-3 * f_lo);
    // The slopes and the cancellation probes judge exact zeros: the reference path keeps them.
    // The integrand, thousands of frequencies of outputs that do not cancel, takes the fast one.
    let exact = PreparedResponse::new(sys)?;
    let near0 = transfer_power(&exact, exc, &[fa, fb])?;
    let weights = comfort_channels(sys);
    let filters: Vec<StateSpace> = weights
        .iter()
        .map(|(o, wt)| {
            wt.state_space(
                Channel::new(o.to_string(), "-", ""),
                Channel::new(format!("{o}_{}", wt.name()), "-", ""),
            )
        })
        .collect();
    let filter_responses: Vec<PreparedResponse> = filters
        .iter()
        .map(PreparedResponse::hessenberg)
        .collect::<Result<_>>()?;
    // A stiff model's integrand keeps the Hessenberg path in its scaled coordinates, whose
    // error is smooth in frequency (the direct solve's varies from point to point there and
    // kept the quadrature from converging); every other model takes the direct solve.
    let resp = if scaled.is_some() {
        PreparedResponse::hessenberg(sys)?
    } else {
        PreparedResponse::fast(sys)?
    };
    // An output the inputs cancel in exactly (roll of a symmetric car on one road under both
    // tracks) is rounding noise that no relative tolerance can integrate: where its coherent
    // power is below 1e-20 of the incoherent one (1e-10 in amplitude; H itself is good to about
    // 1e-12 relative, so an exact cancellation leaves 1e-24) at 40 frequencies over the
    // modes' band, its RMS is 0 within that bound.
    let cancelled: Vec<bool> = if sys.inputs.len() > 1 && exc.tracks != Tracks::Independent {
        let probe: Vec<f64> = (0..40)
            .map(|k| 0.1 * f_lo * (100.0 * f_hi / f_lo).powf(k as f64 / 39.0))
            .collect();
        let coh = transfer_power(&exact, exc, &probe)?;
        let inc = transfer_power(
            &exact,
            &RoadExcitation {
                tracks: Tracks::Independent,
                ..*exc
            },
            &probe,
        )?;
        coh.iter()
            .zip(&inc)
            .map(|(c, i)| {
                i.iter().any(|&x| x > 0.0) && c.iter().zip(i).all(|(&a, &b)| a <= 1e-20 * b)
            })
            .collect()
    } else {
        vec![false; sys.outputs.len()]
    };
    let mut finite = Vec::new();
    let mut reasons = Vec::new();
    // the static response from the structure (K Q = K_i U): a measured slope near 0 Hz judges
    // only how fast a response without one vanishes
    let reaches = static_offset_reaches(sys, exc, f_lo)?;
    // the feedthroughs as the road combines them far above the modes (a roll acceleration's
    // tyre-damping terms cancel between two tracks that are one road)
    let f_far = 1e6 * f_hi.max(f_lo);
    let rate_through = feedthrough_reaches(&sys.e, exc, f_far)?;
    let through = feedthrough_reaches(&sys.d, exc, f_far)?;
    for (i, p) in near0.iter().enumerate() {
        let (p0, p1) = (p[0], p[1]);
        let measured = if p0 > 0.0 && p1 > 0.0 {
            2.0 * (0.5 * (p1 / p0).log2()).round()
        } else {
            8.0
        };
        let slope0 = match &reaches {
            Some(r) if r[i] => 0.0,
            Some(_) => measured.max(2.0),
            None => measured,
        };
        let slope_inf = if rate_through[i] {
            2.0
        } else if through[i] {
            0.0
        } else {
            -2.0
        };
        // an output the inputs cancel in is 0, whatever its rounding noise's slope says
        let reason = if cancelled[i] {
            None
        } else if slope0 - w <= -1.0 {
            Some(format!("infinite: |H|² ~ f^{slope0} at 0 Hz against the road's f^-{w}: not stationary under this road"))
        } else if slope_inf - w >= -1.0 {
            Some(format!(
                "infinite: |H|² ~ f^{slope_inf} at high frequency against the road's f^-{w}"
            ))
        } else {
            None
        };
        if reason.is_none() && !cancelled[i] {
            finite.push(i);
        }
        reasons.push(reason);
    }
    let filter_index: Vec<usize> = weights
        .iter()
        .map(|(o, _)| sys.output_index(o))
        .collect::<Result<_>>()?;
    let n_comp = finite.len() + filters.len();
    // every component's integrand from the outputs' transfer power `t` on `fs`
    let integrand_of = |t: &[Vec<f64>], fs: &[f64]| -> Result<Vec<Vec<f64>>> {
        let g: Vec<f64> = fs
            .iter()
            .map(|&f| exc.road.temporal_psd(f, exc.speed_m_s))
            .collect();
        let mut out: Vec<Vec<f64>> = finite
            .iter()
            .map(|&i| t[i].iter().zip(&g).map(|(a, b)| a * b).collect())
            .collect();
        for (f, &src) in filter_responses.iter().zip(&filter_index) {
            if cancelled[src] {
                // weighted rounding noise is still noise: exactly 0, as its source
                out.push(vec![0.0; fs.len()]);
                continue;
            }
            let wf = f.values(fs)?;
            out.push(
                (0..fs.len())
                    .map(|k| t[src][k] * g[k] * wf[k].norm_sqr())
                    .collect(),
            );
        }
        Ok(out)
    };
    let integrand = |fs: &[f64]| integrand_of(&transfer_power(&resp, exc, fs)?, fs);
    // Below f0 every integrand is c·f^p·(1 + O(f/f_lo)): integrated analytically from a
    // quadratic fit of P(f)/f^p at f0/3, 2f0/3, f0 (relative error ≈ (f0/f_lo)³ = 1e-9 of that
    // piece), so no panel ever evaluates G(f) ~ f^-w where it overflows or |H|² where it
    // underflows (that gave inf for w ≥ 2.5).
    // Likewise above F1 = 1e3 f_hi, where P(f) = c·f^q·(1 + O(f_hi/f)) with q < −1 for every
    // finite component; the band between is integrated in ln f.
    let f0 = 1e-3 * f_lo;
    let f1 = 1e3 * f_hi;
    // the low tail's samples judge a power law far below the modes, where a state-space
    // path's rounding floor would pass for a static response: the reference route takes them
    let low_hz = [f0 / 3.0, 2.0 * f0 / 3.0, f0];
    let low = integrand_of(&transfer_power(&exact, exc, &low_hz)?, &low_hz)?;
    // Far above the modes |Σ H_j e^(−jωτ_j)|² oscillates in f; its average over an oscillation
    // keeps only the inputs at one delay coherent (the cross terms cancel to O(1/(τ F1)) of
    // the tail), a clean power law: the high tail is taken from that.
    let high_hz = [3.0 * f1, 1.5 * f1, f1];
    let high = integrand_of(&transfer_power_averaged(&resp, exc, &high_hz)?, &high_hz)?;
    let mut q = integrate_log_partial(integrand, n_comp, f0, f1, rel_tol)?;
    // a tail that says the integral diverges makes that output infinite, not the command fail
    let mut tail_reason: Vec<Option<String>> = vec![None; n_comp];
    for (k, (((v, lo), hi), ok)) in q
        .values
        .iter_mut()
        .zip(&low)
        .zip(&high)
        .zip(&q.converged)
        .enumerate()
    {
        if !ok {
            continue; // reported as not computed below
        }
        let middle = *v;
        // A tail that is rounding noise (an output decaying like f^-8 reaches ε·‖D‖ long
        // before F1, and noise has no power law) is negligible if bounded by F1·P(F1) and
        // f0·P(f0) ≪ the tolerance; otherwise it must be a power law.
        let negligible = |bound: f64| bound <= 0.1 * rel_tol * middle.abs();
        let low_tail = match low_frequency_tail(f0, lo, w) {
            Ok(t) => t,
            Err(_) if negligible(f0 * lo[2]) => 0.0,
            Err(e) if k < finite.len() => {
                tail_reason[k] = Some(format!("infinite: {}", tail_message(&e)));
                0.0
            }
            Err(e) => return Err(e),
        };
        let high_tail = match high_frequency_tail(f1, hi, w) {
            Ok(t) => t,
            // Samples that are not a power law are rounding noise of a steeply decaying
            // integrand (P(F1) ≈ 1e-27 against a variance of 1e-4 was seen), or the front/rear
            // interference of one track (|H_f + H_r e^(−jωτ)|² oscillates): with a decay of at
            // least f^-2 beyond F1 (every finite component's), the rest is at most
            // F1·max P, which must be below a tenth of the tolerance, else an error.
            Err(_) if negligible(f1 * hi.iter().copied().fold(0.0, f64::max)) => 0.0,
            Err(e) if k < finite.len() => {
                tail_reason[k] = Some(format!("not computed: {}", tail_message(&e)));
                0.0
            }
            Err(e) => return Err(e),
        };
        *v = middle + low_tail + high_tail;
    }
    let mut outputs = Vec::new();
    let mut it = finite.iter().zip(&q.values);
    let mut next = it.next();
    // An output whose integrand did not settle: the front/rear and left/right interference
    // oscillates every 1/τ Hz up to the fastest mode, which a stiff contact puts decades above
    // the ride band.
    let delays: Vec<f64> = exc.delays_s(sys.inputs.len());
    let unresolved = |i: usize| {
        let period = delays
            .iter()
            .copied()
            .filter(|d| *d > 0.0)
            .fold(f64::INFINITY, f64::min);
        format!(
            "not computed: the integrand of {} did not settle to relative tolerance {rel_tol:e} over {:.3e}–{:.3e} Hz{} (the fastest mode is at {f_hi:.3e} Hz: a very stiff contact or spring); every wheel on its own road (`independent_tracks`), a looser `tolerance` or a softer element gives it",
            sys.outputs[i].name,
            f0,
            f1,
            if period.is_finite() {
                format!(", where the road inputs' interference oscillates every {:.3} Hz", 1.0 / period)
            } else {
                String::new()
            }
        )
    };
    let mut unconverged = vec![false; sys.outputs.len()];
    let mut by_tail: Vec<Option<String>> = vec![None; sys.outputs.len()];
    for (k, &i) in finite.iter().enumerate() {
        unconverged[i] = !q.converged[k];
        by_tail[i] = tail_reason[k].take();
    }
    for (i, ch) in sys.outputs.iter().enumerate() {
        if unconverged[i] {
            next = it.next();
            outputs.push(output_rms(ch, None, Some(unresolved(i)), static_loads));
            continue;
        }
        if let Some(why) = by_tail[i].take() {
            next = it.next();
            outputs.push(output_rms(ch, None, Some(why), static_loads));
            continue;
        }
        let rms = match next {
            Some((&fi, v)) if fi == i => {
                next = it.next();
                Some(v.max(0.0).sqrt())
            }
            _ if cancelled[i] && reasons[i].is_none() => Some(0.0),
            _ => None,
        };
        outputs.push(output_rms(ch, rms, reasons[i].clone(), static_loads));
    }
    let weighted: Vec<f64> = q.values[finite.len()..]
        .iter()
        .map(|v| v.max(0.0).sqrt())
        .collect();
    if q.converged[finite.len()..].iter().any(|c| !c) {
        return Err(Error::Refused(format!(
            "the comfort-weighted accelerations did not integrate to relative tolerance {rel_tol:e} (the fastest mode is at {f_hi:.3e} Hz: a very stiff contact or spring); every wheel on its own road (`independent_tracks`) or a softer element gives them"
        )));
    }
    Ok(RmsResult {
        method: "spectral",
        outputs,
        comfort: comfort(&weights, &weighted),
        lyapunov_relative_residual: None,
        integration_relative_tolerance: Some(rel_tol),
        eigenvector_condition: None,
    })
}
