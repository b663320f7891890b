//! ISO 2631-1 frequency weightings as state-space filters, and the comfort scale.
//!
//! Each weighting is the product of the standard's band-limiting high- and low-pass, the
//! acceleration–velocity transition and (Wk) the upward step, realised section by section as
//! second-order state-space blocks (never as one high-order polynomial). Parameters from
//! the public MATLAB implementation janiex/SimulinkMatlab `ISO2631.m`, checked
//! numerically (Wk(6.3 Hz) = 1.054 matches ISO 8041-1 Annex B). The multiplying
//! factors and the comfort scale are from secondary sources and memory, UNVERIFIED
//! against the standard's text.

use faer::Mat;
use serde::Serialize;

use crate::channel::Channel;
use crate::lti::StateSpace;

/// One of the weightings of ISO 2631-1.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[non_exhaustive]
pub enum Weighting {
    /// Vertical (z) acceleration, seated.
    Wk,
    /// Horizontal (x, y) acceleration.
    Wd,
    /// Rotational acceleration (roll, pitch, yaw).
    We,
}

struct Params {
    f1: f64,
    f2: f64,
    f3: f64,
    f4: f64,
    q4: f64,
    step: Option<(f64, f64, f64, f64)>, // f5, q5, f6, q6
}

impl Weighting {
    fn params(self) -> Params {
        match self {
            Weighting::Wk => Params {
                f1: 0.4,
                f2: 100.0,
                f3: 12.5,
                f4: 12.5,
                q4: 0.63,
                step: Some((2.37, 0.91, 3.35, 0.91)),
            },
            Weighting::Wd => Params {
                f1: 0.4,
                f2: 100.0,
                f3: 2.0,
                f4: 2.0,
                q4: 0.63,
                step: None,
            },
            Weighting::We => Params {
                f1: 0.4,
                f2: 100.0,
                f3: 1.0,
                f4: 1.0,
                q4: 0.63,
                step: None,
            },
        }
    }

    /// The weighting's ISO 2631-1 name.
    pub fn name(self) -> &'static str {
        match self {
            Weighting::Wk => "Wk",
            Weighting::Wd => "Wd",
            Weighting::We => "We",
        }
    }

    /// Second-order sections (num, den) in descending powers of s, their product = W(s).
    pub fn sections(self) -> Vec<([f64; 3], [f64; 3])> {
        let p = self.params();
        let w = |f: f64| std::f64::consts::TAU * f;
        let (w1, w2, w3, w4) = (w(p.f1), w(p.f2), w(p.f3), w(p.f4));
        let r2 = std::f64::consts::SQRT_2;
        let mut s = vec![
            ([1.0, 0.0, 0.0], [1.0, r2 * w1, w1 * w1]), // high-pass: 1/(1 + √2 ω1/s + (ω1/s)²)
            ([0.0, 0.0, w2 * w2], [1.0, r2 * w2, w2 * w2]), // low-pass
            ([0.0, w4 * w4 / w3, w4 * w4], [1.0, w4 / p.q4, w4 * w4]), // a–v transition (1 + s/ω3)/(…)
        ];
        if let Some((f5, q5, f6, q6)) = p.step {
            let (w5, w6) = (w(f5), w(f6));
            s.push(([1.0, w5 / q5, w5 * w5], [1.0, w6 / q6, w6 * w6])); // upward step, unity at DC·(ω5/ω6)²·(ω6/ω5)²
        }
        s
    }

    /// |W(j2πf)| from the sections (used by tests and plots, not by the RMS).
    pub fn magnitude(self, f_hz: f64) -> f64 {
        let s = faer::c64::new(0.0, std::f64::consts::TAU * f_hz);
        self.sections()
            .iter()
            .map(|(n, d)| {
                ((s * s * n[0] + s * n[1] + n[2]) / (s * s * d[0] + s * d[1] + d[2])).norm()
            })
            .product()
    }

    /// The weighting as a SISO state space (cascade of controllable-form sections).
    pub fn state_space(self, input: Channel, output: Channel) -> StateSpace {
        let sections = self.sections();
        let n = 2 * sections.len();
        // x_k' = A_k x_k + b_k u_k,  y_k = c_k x_k + d_k u_k,  u_{k+1} = y_k
        let mut a = Mat::<f64>::zeros(n, n);
        let mut b = Mat::<f64>::zeros(n, 1);
        // (row vector, feedthrough) of the running output in terms of (states so far, input)
        let mut c_prev = vec![0.0; n];
        let mut d_prev = 1.0;
        for (k, (num, den)) in sections.iter().enumerate() {
            let i = 2 * k;
            let (a1, a0) = (den[1] / den[0], den[2] / den[0]);
            let (n2, n1, n0) = (num[0] / den[0], num[1] / den[0], num[2] / den[0]);
            // companion form: z1' = z2, z2' = −a0 z1 − a1 z2 + u; y = (n0 − a0 n2) z1 + (n1 − a1 n2) z2 + n2 u
            a[(i, i + 1)] = 1.0;
            a[(i + 1, i)] = -a0;
            a[(i + 1, i + 1)] = -a1;
            // this section's input is the previous output: u_k = c_prev·x + d_prev·u
            for (j, cj) in c_prev.iter().enumerate() {
                a[(i + 1, j)] += cj;
            }
            b[(i + 1, 0)] = d_prev;
            let mut c_new: Vec<f64> = c_prev.iter().map(|v| v * n2).collect();
            c_new[i] += n0 - a0 * n2;
            c_new[i + 1] += n1 - a1 * n2;
            c_prev = c_new;
            d_prev *= n2;
        }
        let states = (0..n)
            .map(|j| {
                Channel::new(
                    format!("{}_{j}", self.name()),
                    "-",
                    "weighting filter state",
                )
            })
            .collect();
        StateSpace {
            a,
            b,
            c: Mat::from_fn(1, n, |_, j| c_prev[j]),
            d: Mat::from_fn(1, 1, |_, _| d_prev),
            e: Mat::zeros(1, 1),
            states,
            inputs: vec![input],
            second_order: None,
            outputs: vec![output],
        }
    }
}

/// ISO 2631-1 multiplying factor k for pitch (rotation about y) at the seat surface, m/rad.
/// From memory and secondary code (anchors.md §2.3), UNVERIFIED against the standard.
pub const K_PITCH_M_PER_RAD: f64 = 0.40;
/// ISO 2631-1's factor for roll (r_x) on a seat surface, m/rad (the same secondary sources).
pub const K_ROLL_M_PER_RAD: f64 = 0.63;

/// The comfort scale of ISO 2631-1 Annex C (public transport), overlapping bands on purpose.
/// Band edges from a secondary source (anchors.md §2.4), UNVERIFIED against the standard.
pub const COMFORT_SCALE: [(f64, f64, &str); 6] = [
    (0.0, 0.315, "not uncomfortable"),
    (0.315, 0.63, "a little uncomfortable"),
    (0.5, 1.0, "fairly uncomfortable"),
    (0.8, 1.6, "uncomfortable"),
    (1.25, 2.5, "very uncomfortable"),
    (2.0, f64::INFINITY, "extremely uncomfortable"),
];

/// The label(s) of an overall weighted RMS a_w (m/s²): every band it falls in, joined.
pub fn comfort_label(a_w: f64) -> String {
    let labels: Vec<&str> = COMFORT_SCALE
        .iter()
        .filter(|(lo, hi, _)| a_w >= *lo && a_w < *hi)
        .map(|b| b.2)
        .collect();
    labels.join(" to ")
}
