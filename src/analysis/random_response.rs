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

use crate::analysis::comfort::{comfort_label, Weighting, K_PITCH_M_PER_RAD};
use crate::analysis::quadrature::integrate_half_line;
use crate::analysis::road::RoadSpectrum;
use crate::channel::Channel;
use crate::error::{Error, Result};
use crate::lti::eigen::Eigen;
use crate::lti::lyapunov::lyapunov;
use crate::lti::{freqresp, StateSpace};
use crate::model::mechanical::all_finite;

/// How the road excites the wheels.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Tracks {
    /// Every input sees the same road; input k is delayed by `delays_s[k]` (rear = L/v).
    OneTrack,
    /// Every input sees its own road, uncorrelated, same spectrum.
    Independent,
}

/// A road at a speed, and how it reaches the inputs.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct RoadExcitation {
    pub road: RoadSpectrum,
    pub speed_m_s: f64,
    pub tracks: Tracks,
    /// Wheelbase for the one-track delay (half car), m.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub wheelbase_m: Option<f64>,
}

impl RoadExcitation {
    fn delays_s(&self, n_inputs: usize) -> Vec<f64> {
        match (self.tracks, self.wheelbase_m) {
            (Tracks::OneTrack, Some(l)) if n_inputs == 2 => vec![0.0, l / self.speed_m_s],
            _ => vec![0.0; n_inputs],
        }
    }
}

/// RMS of one output (`rms` is absent with a `reason` when it is infinite).
#[derive(Debug, Clone, Serialize)]
pub struct OutputRms {
    pub output: String,
    pub unit: String,
    pub rms: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reason: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rms_fraction_of_static_load: Option<f64>,
}

/// ISO 2631-1 weighted values and the comfort label.
#[derive(Debug, Clone, Serialize)]
pub struct Comfort {
    pub weighting: &'static str,
    /// Wk-weighted RMS body acceleration, m/s².
    pub body_accel_wk_rms_m_s2: f64,
    /// We-weighted RMS pitch acceleration, rad/s² (half car).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pitch_accel_we_rms_rad_s2: Option<f64>,
    pub k_pitch_m_per_rad: f64,
    /// a_v = √(a_wk² + (k_pitch·a_we)²), m/s².
    pub combined_m_s2: f64,
    pub label: String,
    pub note: &'static str,
}

/// Everything an RMS run produces.
#[derive(Debug, Clone, Serialize)]
pub struct RmsResult {
    pub method: &'static str,
    pub outputs: Vec<OutputRms>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub comfort: Option<Comfort>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lyapunov_relative_residual: Option<f64>,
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
            c.combined_m_s2 *= k;
            c.label = comfort_label(c.combined_m_s2);
        }
        r
    }

    pub fn rms(&self, output: &str) -> Option<f64> {
        self.outputs
            .iter()
            .find(|o| o.output == output)
            .and_then(|o| o.rms)
    }
}

/// The channels that get a comfort weighting: (output, weighting), when the model has them.
pub fn comfort_channels(sys: &StateSpace) -> Vec<(&'static str, Weighting)> {
    [
        ("body_accel", Weighting::Wk),
        ("pitch_accel", Weighting::We),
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
    };
    Ok((v, dc))
}

/// Which outputs respond to a static road offset: |H_i(0)| against the size of the terms it is
/// made of, per output (true when it is really non-zero for some input).
fn nonstationary(sys: &StateSpace, dc: &Mat<f64>) -> Vec<bool> {
    let a_inv_b_scale = sys.b.norm_max() / sys.a.norm_max().max(f64::MIN_POSITIVE);
    (0..sys.outputs.len())
        .map(|i| {
            let row: f64 = (0..sys.n_states()).map(|k| sys.c[(i, k)].abs()).sum();
            (0..sys.inputs.len()).any(|j| {
                let size = sys.d[(i, j)].abs() + row * a_inv_b_scale;
                dc[(i, j)].abs() > 1e-9 * size.max(f64::MIN_POSITIVE)
            })
        })
        .collect()
}

/// Exact RMS for a w = 2 road on independent tracks (or a single input): one Lyapunov solve on
/// the velocity-input realisation with the comfort filters cascaded.
pub fn rms_lyapunov(
    sys: &StateSpace,
    exc: &RoadExcitation,
    static_loads: &[(&str, f64)],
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
    static_loads: &[(&str, f64)],
    eig: Option<&Eigen>,
) -> Result<RmsResult> {
    if exc.road.waviness != 2.0 {
        return Err(Error::argument(
            "--waviness",
            exc.road.waviness,
            "the exact (Lyapunov) route needs w = 2; use the spectral route",
        ));
    }
    if exc.tracks == Tracks::OneTrack && sys.inputs.len() > 1 {
        return Err(Error::argument(
            "tracks",
            "one track",
            "the front/rear delay is not rational: use the spectral route or independent tracks",
        ));
    }
    let (v, dc) = velocity_input(sys)?;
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
    let offset_responds = nonstationary(sys, &dc);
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
        .and_then(|e| modal_variances(&v, e, &weights, q, &finite).map(|vars| (vars, e.condition)));
    let (vars, weighted_vars, method, lyapunov_relative_residual, eigenvector_condition) =
        match modal {
            Some(((vars, wvars), kappa)) => (vars, wvars, "lyapunov_modal", None, Some(kappa)),
            None => {
                let (vars, wvars, residual) = cascade_variances(&v, &weights, q)?;
                (vars, wvars, "lyapunov", Some(residual), None)
            }
        };
    let mut outputs = Vec::new();
    for ((i, ch), reason) in v.outputs.iter().enumerate().zip(reasons) {
        let rms = if reason.is_none() {
            Some(vars[i].max(0.0).sqrt())
        } else {
            None
        };
        outputs.push(output_rms(ch, rms, reason, static_loads));
    }
    let weighted: Vec<f64> = weighted_vars.iter().map(|x| x.max(0.0).sqrt()).collect();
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
fn cascade_variances(
    v: &StateSpace,
    weights: &[(&'static str, Weighting)],
    q: f64,
) -> Result<(Vec<f64>, Vec<f64>, f64)> {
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
    let var = |row: usize| -> f64 {
        let cr = Mat::from_fn(1, n + nf, |_, j| c[(row, j)]);
        (&cr * &sol.x * cr.transpose())[(0, 0)].max(0.0)
    };
    let vars = (0..ny).map(var).collect();
    let weighted = (0..filters.len()).map(|k| var(ny + k)).collect();
    Ok((vars, weighted, sol.relative_residual))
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
fn modal_sum(kernel: &[c64], residues: &[Vec<c64>], q: f64) -> f64 {
    let mut total = 0.0;
    for c in residues {
        let mut g = kernel.iter();
        for (a, &ca) in c.iter().enumerate() {
            let gaa = g.next().copied().unwrap_or_default();
            total += ca.norm_sqr() * gaa.re;
            // the (a, b) and (b, a) terms are conjugate: each pair counts twice its real part
            let mut acc = c64::new(0.0, 0.0);
            for (&cb, &gab) in c[a + 1..].iter().zip(g.by_ref()) {
                acc += cb.conj() * gab;
            }
            total += 2.0 * (ca * acc).re;
        }
    }
    q * total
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
) -> Option<(Vec<f64>, Vec<f64>)> {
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
    let vars: Vec<f64> = (0..ny)
        .map(|i| {
            if wanted[i] {
                modal_sum(&kernel, &residues(i), q)
            } else {
                0.0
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
    if !vars.iter().chain(&weighted).all(|x: &f64| x.is_finite()) {
        return None;
    }
    Some((vars, weighted))
}

fn output_rms(
    ch: &Channel,
    rms: Option<f64>,
    reason: Option<String>,
    static_loads: &[(&str, f64)],
) -> OutputRms {
    let fraction = static_loads
        .iter()
        .find(|(o, _)| *o == ch.name)
        .and_then(|(_, l)| rms.map(|r| r / l));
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
    let pitch = get("pitch_accel");
    let combined = (body * body + pitch.map_or(0.0, |p| (K_PITCH_M_PER_RAD * p).powi(2))).sqrt();
    Some(Comfort {
        weighting: "iso2631",
        body_accel_wk_rms_m_s2: body,
        pitch_accel_we_rms_rad_s2: pitch,
        k_pitch_m_per_rad: K_PITCH_M_PER_RAD,
        combined_m_s2: combined,
        label: comfort_label(combined),
        note: "ISO 2631-1 Wk (vertical, body centre) and We (pitch); k_pitch and the comfort scale are from secondary sources, unverified against the standard",
    })
}

/// |Σ_j H_ij e^(−jωτ_j)|² (one track) or Σ_j |H_ij|² (independent) for every output, at each f.
fn transfer_power(
    sys: &StateSpace,
    exc: &RoadExcitation,
    freq_hz: &[f64],
) -> Result<Vec<Vec<f64>>> {
    let fr = freqresp(sys, freq_hz)?;
    let delays = exc.delays_s(sys.inputs.len());
    let (ny, nu) = (sys.outputs.len(), sys.inputs.len());
    let mut out = vec![vec![0.0; freq_hz.len()]; ny];
    for (k, &f) in freq_hz.iter().enumerate() {
        let w = std::f64::consts::TAU * f;
        for (i, row) in out.iter_mut().enumerate() {
            row[k] = match exc.tracks {
                Tracks::OneTrack => (0..nu)
                    .map(|j| fr.at(k, i, j) * c64::from_polar(1.0, -w * delays[j]))
                    .sum::<c64>()
                    .norm_sqr(),
                Tracks::Independent => (0..nu).map(|j| fr.at(k, i, j).norm_sqr()).sum(),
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
    let t = transfer_power(sys, exc, freq_hz)?;
    Ok(t.into_iter()
        .map(|row| {
            row.iter()
                .zip(freq_hz)
                .map(|(p, &f)| p * exc.road.temporal_psd(f, exc.speed_m_s))
                .collect()
        })
        .collect())
}

/// RMS by adaptive integration of the output PSDs over 0 < f < ∞ to `rel_tol`, any waviness,
/// one track or independent tracks. Divergent integrals are detected from the asymptotic slopes
/// of |H|² at 0 and ∞ against the road's f^(−w) and reported as infinite.
pub fn rms_spectral(
    sys: &StateSpace,
    exc: &RoadExcitation,
    static_loads: &[(&str, f64)],
    rel_tol: f64,
) -> Result<RmsResult> {
    let w = exc.road.waviness;
    let poles = sys.poles()?;
    let f_lo = poles.iter().map(|p| p.norm()).fold(f64::INFINITY, f64::min) / std::f64::consts::TAU;
    let f_hi = poles.iter().map(|p| p.norm()).fold(0.0, f64::max) / std::f64::consts::TAU;
    // slope of the transfer power near 0 (≈ 2m for a zero of order m at the origin)
    let (fa, fb) = (1e-4 * f_lo, 2e-4 * f_lo);
    let near0 = transfer_power(sys, exc, &[fa, fb])?;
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
    let mut finite = Vec::new();
    let mut reasons = Vec::new();
    for (i, p) in near0.iter().enumerate() {
        let (p0, p1) = (p[0], p[1]);
        let slope0 = if p0 > 0.0 && p1 > 0.0 {
            (p1 / p0).log2().round()
        } else {
            8.0
        };
        let slope_inf = if (0..sys.inputs.len()).any(|j| sys.e[(i, j)] != 0.0) {
            2.0
        } else if (0..sys.inputs.len()).any(|j| sys.d[(i, j)] != 0.0) {
            0.0
        } else {
            -2.0
        };
        let reason = if slope0 - w <= -1.0 {
            Some(format!("infinite: |H|² ~ f^{slope0} at 0 Hz against the road's f^-{w}: not stationary under this road"))
        } else if slope_inf - w >= -1.0 {
            Some(format!(
                "infinite: |H|² ~ f^{slope_inf} at high frequency against the road's f^-{w}"
            ))
        } else {
            None
        };
        if reason.is_none() {
            finite.push(i);
        }
        reasons.push(reason);
    }
    let filter_index: Vec<usize> = weights
        .iter()
        .map(|(o, _)| sys.output_index(o))
        .collect::<Result<_>>()?;
    let n_comp = finite.len() + filters.len();
    let integrand = |fs: &[f64]| -> Result<Vec<Vec<f64>>> {
        let t = transfer_power(sys, exc, fs)?;
        let g: Vec<f64> = fs
            .iter()
            .map(|&f| exc.road.temporal_psd(f, exc.speed_m_s))
            .collect();
        let mut out: Vec<Vec<f64>> = finite
            .iter()
            .map(|&i| t[i].iter().zip(&g).map(|(a, b)| a * b).collect())
            .collect();
        for (f, &src) in filters.iter().zip(&filter_index) {
            let wf = freqresp(f, fs)?;
            out.push(
                (0..fs.len())
                    .map(|k| t[src][k] * g[k] * wf.at(k, 0, 0).norm_sqr())
                    .collect(),
            );
        }
        Ok(out)
    };
    let q = integrate_half_line(integrand, n_comp, (f_lo * f_hi).sqrt(), rel_tol)?;
    let mut outputs = Vec::new();
    let mut it = finite.iter().zip(&q.values);
    let mut next = it.next();
    for (i, ch) in sys.outputs.iter().enumerate() {
        let rms = match next {
            Some((&fi, v)) if fi == i => {
                next = it.next();
                Some(v.max(0.0).sqrt())
            }
            _ => None,
        };
        outputs.push(output_rms(ch, rms, reasons[i].clone(), static_loads));
    }
    let weighted: Vec<f64> = q.values[finite.len()..]
        .iter()
        .map(|v| v.max(0.0).sqrt())
        .collect();
    Ok(RmsResult {
        method: "spectral",
        outputs,
        comfort: comfort(&weights, &weighted),
        lyapunov_relative_residual: None,
        integration_relative_tolerance: Some(rel_tol),
        eigenvector_condition: None,
    })
}
