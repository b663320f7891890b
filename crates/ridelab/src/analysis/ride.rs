//! The ride study of a half car's designs: RMS and comfort on ISO 8608 roads A–D at several
//! speeds (one track, rear delayed by wheelbase/speed), and output PSDs for plots.

use faer::c64;
use serde::Serialize;

use crate::analysis::random_response::{
    output_psd, rms_lyapunov, rms_spectral, RmsResult, RoadExcitation, Tracks,
};
use crate::error::Result;
use crate::lti::{Realised, StateSpace};
use crate::model::Model;
use crate::road::{RoadClass, RoadSpectrum};
use crate::Error;

/// Relative tolerance of the spectral integrations of a study.
pub const STUDY_TOLERANCE: f64 = 1e-7;

/// How a run picks its route.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum Method {
    /// Lyapunov when it is exact (w = 2, no front/rear correlation), spectral otherwise.
    Auto,
    /// The exact Lyapunov covariance (w = 2 only).
    Lyapunov,
    /// Adaptive integration of the output PSD (any waviness, correlated tracks).
    Spectral,
}

/// The spectral integration's relative tolerances that mean something: 1e-12 (near double
/// precision's limit for an integral) to 1e-2.
pub fn check_rel_tol(rel_tol: f64) -> Result<()> {
    if !(rel_tol.is_finite() && (1e-12..=1e-2).contains(&rel_tol)) {
        return Err(Error::argument(
            "tolerance",
            rel_tol,
            "must be a relative tolerance between 1e-12 and 1e-2",
        ));
    }
    Ok(())
}

/// RMS of one design under one excitation, by the chosen route.
///
/// ```
/// use ridelab::analysis::random_response::{RoadExcitation, RoadModel};
/// use ridelab::analysis::ride::{rms, Method};
/// use ridelab::road::{RoadClass, RoadSpectrum};
/// use ridelab::Model;
/// let model = Model::zhang2016();
/// let sys = model.state_space(Some("coupled"))?;
/// let road = RoadSpectrum::iso8608(RoadClass::C);
/// let exc = RoadExcitation::for_model(&model, road, 20.0, RoadModel::Independent)?;
/// let r = rms(&model, &sys, &exc, Method::Auto, 1e-8)?;
/// let a = r.rms("body_accel").unwrap();
/// assert!(a > 0.1 && a < 10.0, "{a} m/s²");
/// # Ok::<(), ridelab::Error>(())
/// ```
///
/// # Errors
/// [`Error::InvalidArgument`] for a speed outside 0.5–150 m/s, a tolerance outside
/// 1e-12–1e-2, a one-track excitation of a two-track vehicle, or a model with a mode that does
/// not decay (an undamped or unstable mode has no stationary random-road RMS). An output that
/// is infinite, or that the route cannot vouch for, is `None` with a reason, not an error.
pub fn rms(
    model: &Model,
    sys: &StateSpace,
    exc: &RoadExcitation,
    method: Method,
    rel_tol: f64,
) -> Result<RmsResult> {
    // the library's own checks: a caller that is not the CLI (Python, Rust) gets them too
    crate::road::check_rms_speed(exc.speed_m_s)?;
    check_rel_tol(rel_tol)?;
    require_decaying(model, sys, &sys.poles()?)?;
    if exc.tracks == Tracks::OneTrack && model.on_two_tracks() {
        // one track has no place for left and right wheels: all four would see one road at once
        return Err(Error::argument(
            "tracks",
            "one track",
            "a full car or multibody model runs on two tracks: use Tracks::TwoTracks (a left/right coherence) or independent roads",
        ));
    }
    let loads = model.static_tyre_loads_n();
    let correlated = (exc.tracks == Tracks::OneTrack && sys.inputs.len() > 1)
        || matches!(exc.tracks, Tracks::TwoTracks(_));
    let lyap = match method {
        Method::Auto => exc.road.waviness == 2.0 && !correlated,
        Method::Lyapunov => true,
        Method::Spectral => false,
    };
    if !lyap {
        return rms_spectral(sys, exc, &loads, rel_tol);
    }
    let exact = rms_lyapunov(sys, exc, &loads);
    // Auto takes the safe route when the Lyapunov route cannot vouch for an output (its
    // forward-error estimate is over tolerance: a stiff or heavily damped model).
    let unsure = |r: &RmsResult| {
        r.outputs.iter().any(|o| {
            o.reason
                .as_deref()
                .is_some_and(|x| x.starts_with("not computed"))
        })
    };
    match exact {
        Ok(r) if method == Method::Auto && unsure(&r) => rms_spectral(sys, exc, &loads, rel_tol),
        // a failed step of the exact route (its eigen- or Schur decomposition included) hands
        // over to the spectral route, which needs neither
        Err(Error::Numerical(_) | Error::Decomposition { .. }) if method == Method::Auto => {
            rms_spectral(sys, exc, &loads, rel_tol)
        }
        other => other,
    }
}

/// Refuses a model with a mode that does not decay (real part within the eigenvalues' own
/// accuracy of zero, or positive): a stationary RMS needs asymptotic stability.
pub fn require_decaying(model: &Model, sys: &StateSpace, poles: &[c64]) -> Result<()> {
    let resolution = sys.eigenvalue_resolution();
    if let Some(p) = poles.iter().find(|p| p.re >= -resolution) {
        return Err(Error::InvalidArgument {
            name: "model".into(),
            value: model.name.clone(),
            rule: format!(
                "has a mode that does not decay (eigenvalue {} {:+}j rad/s, {:.4} Hz): a stationary \
                 RMS needs an asymptotically stable model (add damping)",
                p.re,
                p.im,
                p.norm() / std::f64::consts::TAU
            ),
        });
    }
    Ok(())
}

/// One row of the study table.
#[derive(Debug, Clone, Serialize)]
pub struct RideRow {
    /// The design.
    pub design: String,
    /// ISO 8608 class.
    pub road_class: char,
    /// Speed, m/s.
    pub speed_m_s: f64,
    /// The RMS of every output and the comfort values.
    pub result: RmsResult,
}

/// PSD curves of one output for every design (class C, 20 m/s, one track).
#[derive(Debug, Clone, Serialize)]
pub struct PsdCurves {
    /// The output.
    pub output: String,
    /// The PSD's unit (the output's unit squared per Hz).
    pub unit: String,
    /// ISO 8608 class.
    pub road_class: char,
    /// Speed, m/s.
    pub speed_m_s: f64,
    /// The grid, Hz.
    pub freq_hz: Vec<f64>,
    /// (design, one-sided PSD on the grid) for every design.
    pub designs: Vec<(String, Vec<f64>)>,
}

/// The ride study of a model: RMS and comfort over roads A–D and three speeds, and PSDs.
#[derive(Debug, Clone, Serialize)]
#[non_exhaustive]
pub struct RideStudy {
    /// How the road reaches the wheels.
    pub tracks: Tracks,
    /// The speeds, m/s.
    pub speeds_m_s: Vec<f64>,
    /// One row per design, class and speed.
    pub rows: Vec<RideRow>,
    /// PSDs of the comfort outputs (class C, 20 m/s).
    pub psd: Vec<PsdCurves>,
}

/// The road classes of the ride study.
pub const STUDY_CLASSES: [char; 4] = ['A', 'B', 'C', 'D'];
/// Its speeds, m/s.
pub const STUDY_SPEEDS_M_S: [f64; 3] = [10.0, 20.0, 30.0];

/// Every design on roads A–D at 10, 20, 30 m/s. RMS is linear in √G_d(n0), so each (design,
/// speed) is integrated once, on class A, and scaled to the other classes (a tested identity).
pub fn ride_study(realised: &Realised, wheelbase_m: Option<f64>) -> Result<RideStudy> {
    let model = realised.model;
    let mut rows = Vec::new();
    let base = RoadSpectrum::iso8608(RoadClass::A);
    for (design, sys) in realised.designs() {
        for &speed in &STUDY_SPEEDS_M_S {
            let exc = RoadExcitation {
                road: base,
                speed_m_s: speed,
                tracks: Tracks::OneTrack,
                wheelbase_m,
            };
            let r = rms(model, sys, &exc, Method::Auto, STUDY_TOLERANCE)?;
            for c in STUDY_CLASSES {
                let road = RoadSpectrum::class(c)?;
                let k = (road.gd_n0_m3 / base.gd_n0_m3).sqrt();
                rows.push(RideRow {
                    design: design.to_string(),
                    road_class: c,
                    speed_m_s: speed,
                    result: r.scaled(k),
                });
            }
        }
    }
    let freq_hz: Vec<f64> = (1..=400).map(|k| k as f64 * 0.05).collect();
    let mut psd = Vec::new();
    for output in ["body_accel", "pitch_accel"] {
        let road = RoadSpectrum::iso8608(RoadClass::C);
        let exc = RoadExcitation {
            road,
            speed_m_s: 20.0,
            tracks: Tracks::OneTrack,
            wheelbase_m,
        };
        let mut designs = Vec::new();
        let mut unit = String::new();
        for (design, full) in realised.designs() {
            let inputs: Vec<String> = full.inputs.iter().map(|c| c.name.to_string()).collect();
            let sys = full.select(&inputs, &[output.to_string()])?;
            unit = format!("({})^2/Hz", sys.outputs[0].unit);
            designs.push((
                design.to_string(),
                output_psd(&sys, &exc, &freq_hz)?.remove(0),
            ));
        }
        psd.push(PsdCurves {
            output: output.to_string(),
            unit,
            road_class: 'C',
            speed_m_s: 20.0,
            freq_hz: freq_hz.clone(),
            designs,
        });
    }
    Ok(RideStudy {
        tracks: Tracks::OneTrack,
        speeds_m_s: STUDY_SPEEDS_M_S.to_vec(),
        rows,
        psd,
    })
}
