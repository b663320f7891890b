//! Transfer functions of single channels, for display: zero-pole-gain form from the pencil zeros
//! and the poles, and numerator/denominator polynomials in s for low orders. Numbers are never
//! computed from these; `lti::freqresp` works on (A, B, C, D, E).

use crate::channel::{Input, Output};
use faer::c64;
use serde::Serialize;

use crate::channel::ratio_unit;
use crate::error::{Error, Result};
use crate::lti::freqresp::evaluate_at;
use crate::lti::state_space::StateSpace;
use crate::lti::zeros::transmission_zeros;
use crate::lti::ComplexValue;

/// Pole-zero pairs closer than this (relative to |p|) cancel: they are modes the channel cannot
/// see or excite (e.g. the rear modes of `ideal_decoupled` in a front channel).
pub const CANCELLATION_TOL: f64 = 1e-6;

/// Polynomials are printed up to this degree; higher orders show zpk only.
pub const MAX_POLYNOMIAL_DEGREE: usize = 12;

/// H(s) = gain · Π(s − z) / Π(s − p) of one channel.
#[derive(Debug, Clone, Serialize)]
pub struct TransferFunction {
    /// The input's name.
    pub input: String,
    /// The output's name.
    pub output: String,
    /// Output unit per input unit.
    pub unit: String,
    /// H(s) ≡ 0 (no zeros or poles listed).
    pub identically_zero: bool,
    /// The gain of the zero–pole–gain form.
    pub gain: f64,
    /// Finite zeros, rad/s.
    pub zeros: Vec<ComplexValue>,
    /// Poles, rad/s (cancelled ones removed).
    pub poles: Vec<ComplexValue>,
    /// Pole-zero pairs removed as cancelling (uncontrollable or unobservable modes).
    pub cancelled_pairs: usize,
    /// Coefficients in descending powers of s (absent above `MAX_POLYNOMIAL_DEGREE`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub numerator: Option<Vec<f64>>,
    /// Denominator coefficients in descending powers of s (monic).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub denominator: Option<Vec<f64>>,
}

impl TransferFunction {
    /// The transfer-function matrix, `[output][input]`: every channel of `sys` with its own
    /// verdict — a channel whose zeros cannot be resolved well enough is refused with the
    /// reason, the others stand (for display: responses are never evaluated through these).
    pub fn matrix(sys: &StateSpace) -> Vec<Vec<Result<TransferFunction>>> {
        sys.outputs
            .iter()
            .map(|o| {
                sys.inputs
                    .iter()
                    .map(|u| TransferFunction::of_channel(sys, Output(&o.name), Input(&u.name)))
                    .collect()
            })
            .collect()
    }

    /// The channel `output / input` of `sys`.
    pub fn of_channel(
        sys: &StateSpace,
        Output(output): Output,
        Input(input): Input,
    ) -> Result<TransferFunction> {
        let one = sys.select(&[input], &[output])?;
        let unit = ratio_unit(&one.outputs[0], &one.inputs[0]);
        let mut poles = one.poles()?;
        let z = transmission_zeros(&one)?;
        if z.identically_zero {
            return Ok(TransferFunction {
                input: input.into(),
                output: output.into(),
                unit,
                identically_zero: true,
                gain: 0.0,
                zeros: vec![],
                poles: vec![],
                cancelled_pairs: 0,
                numerator: Some(vec![0.0]),
                denominator: Some(vec![1.0]),
            });
        }
        let mut zeros = z.finite;
        let mut cancelled = 0;
        zeros.retain(|zz| {
            if let Some(k) = poles
                .iter()
                .position(|p| (p - zz).norm() <= CANCELLATION_TOL * p.norm().max(1.0))
            {
                poles.remove(k);
                cancelled += 1;
                false
            } else {
                true
            }
        });
        let sort = |v: &mut Vec<c64>| {
            v.sort_by(|a, b| {
                (a.norm(), a.im)
                    .partial_cmp(&(b.norm(), b.im))
                    .expect("finite")
            })
        };
        sort(&mut poles);
        sort(&mut zeros);
        // Gain from one evaluation away from every pole and zero, at the scale of the median
        // pole: far beyond the largest one, H ~ s^-r is swamped by the rounding of C B (a
        // 1e-9 s zero of a stiff model put s0 at 2e9 rad/s and the gain off by 100 %).
        let mut sizes: Vec<f64> = poles.iter().chain(&zeros).map(|v| v.norm()).collect();
        sizes.sort_by(f64::total_cmp);
        let median = sizes
            .get(sizes.len() / 2)
            .copied()
            .unwrap_or(1.0)
            .max(1e-300);
        let clearance = |s: c64| {
            poles
                .iter()
                .chain(&zeros)
                .map(|v| (s - v).norm() / s.norm())
                .fold(f64::INFINITY, f64::min)
        };
        let s0 = [1.0, 2.0, 0.5, 4.0, 0.25, 8.0]
            .iter()
            .map(|r| c64::new(0.3 * r * median, 1.9 * r * median))
            .max_by(|a, b| clearance(*a).total_cmp(&clearance(*b)))
            .expect("candidates");
        let h0 = evaluate_at(&one, s0)?[(0, 0)];
        let ratio: c64 = poles.iter().map(|p| s0 - p).product::<c64>()
            / zeros.iter().map(|zz| s0 - zz).product::<c64>();
        let k = h0 * ratio;
        if !(k.re.is_finite() && k.im.is_finite()) || k.im.abs() > 1e-6 * k.norm() {
            // The response is exact (freqresp); what fails is its factorisation: the zeros or
            // the products of many distant roots are not resolved in double precision.
            return Err(Error::Refused(format!(
                "the zero-pole-gain form of {output}/{input} cannot be resolved in double \
                 precision: with its {} zeros and {} poles the gain comes out as {k}, which is \
                 not real (the zeros are not known accurately enough); its frequency \
                 response is exact: use freqresp or bode for this channel",
                zeros.len(),
                poles.len()
            )));
        }
        let (numerator, denominator) = if poles.len() <= MAX_POLYNOMIAL_DEGREE {
            (Some(expand(&zeros, k.re)), Some(expand(&poles, 1.0)))
        } else {
            (None, None)
        };
        Ok(TransferFunction {
            input: input.into(),
            output: output.into(),
            unit,
            identically_zero: false,
            gain: k.re,
            zeros: zeros.into_iter().map(Into::into).collect(),
            poles: poles.into_iter().map(Into::into).collect(),
            cancelled_pairs: cancelled,
            numerator,
            denominator,
        })
    }

    /// H(s) from the zero-pole-gain form (for checks and display only).
    pub fn eval_zpk(&self, s: c64) -> c64 {
        let num: c64 = self
            .zeros
            .iter()
            .map(|z| s - c64::new(z.re, z.im))
            .product();
        let den: c64 = self
            .poles
            .iter()
            .map(|p| s - c64::new(p.re, p.im))
            .product();
        num * self.gain / den
    }

    /// H(s) from the polynomials, if present (Horner; for checks of the display form only).
    pub fn eval_polynomials(&self, s: c64) -> Option<c64> {
        let horner = |c: &[f64]| c.iter().fold(c64::new(0.0, 0.0), |acc, &x| acc * s + x);
        Some(horner(self.numerator.as_ref()?) / horner(self.denominator.as_ref()?))
    }
}

/// Coefficients (descending powers) of k · Π(s − r); conjugate roots make them real.
fn expand(roots: &[c64], k: f64) -> Vec<f64> {
    let mut c = vec![c64::new(1.0, 0.0)];
    for r in roots {
        let mut next = vec![c64::new(0.0, 0.0); c.len() + 1];
        for (i, ci) in c.iter().enumerate() {
            next[i] += ci;
            next[i + 1] -= ci * r;
        }
        c = next;
    }
    c.into_iter().map(|x| x.re * k + 0.0).collect() // + 0.0 turns −0 into 0
}
