//! Natural frequency, damping ratio and time constant of every pole of any system — the table
//! of MATLAB's `damp` and ControlSystems.jl's `dampreport`. Named vehicle modes (bounce, pitch,
//! wheel hop, with shapes) live in `analysis::modes`.

use std::fmt;

use serde::Serialize;

use crate::error::Result;
use crate::lti::{ComplexValue, StateSpace};

/// One pole λ of A.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Damping {
    /// λ, rad/s.
    pub pole: ComplexValue,
    /// |λ| / 2π.
    pub natural_freq_hz: f64,
    /// |λ|.
    pub natural_freq_rad_s: f64,
    /// −Re λ / |λ|: 1 for a real decaying pole, 0 for an undamped one, < 0 for a growing one;
    /// `None` for a pole at the origin (a free rigid-body motion), which has no ratio.
    pub damping_ratio: Option<f64>,
    /// −1 / Re λ, s: the time to decay by e (negative: to grow by e); `None` when Re λ is
    /// within the eigenvalue resolution of 0 (undamped or at the origin).
    pub time_constant_s: Option<f64>,
}

/// Every pole of `sys`, sorted by natural frequency (a conjugate pair: upper half first). A real
/// part within [`StateSpace::eigenvalue_resolution`] of 0 is taken as 0: the eigenvalues are
/// not known more closely than that, and a sign there would be noise.
///
/// ```
/// use ridelab::{faer::mat, lti::damp, StateSpace};
/// // ω_n = 10 rad/s, ζ = 0.1
/// let sys = StateSpace::new(mat![[0.0, 1.0], [-100.0, -2.0]], mat![[0.0], [1.0]], mat![[1.0, 0.0]], mat![[0.0]])?;
/// let poles = damp(&sys)?;
/// assert!((poles[0].natural_freq_rad_s - 10.0).abs() < 1e-12);
/// assert!((poles[0].damping_ratio.unwrap() - 0.1).abs() < 1e-12);
/// assert!((poles[0].time_constant_s.unwrap() - 1.0).abs() < 1e-12);
/// # Ok::<(), ridelab::Error>(())
/// ```
pub fn damp(sys: &StateSpace) -> Result<Vec<Damping>> {
    let resolution = sys.eigenvalue_resolution();
    let mut out: Vec<Damping> = sys
        .poles()?
        .into_iter()
        .map(|lam| {
            let re = if lam.re.abs() <= resolution {
                0.0
            } else {
                lam.re
            };
            let im = if lam.im.abs() <= resolution {
                0.0
            } else {
                lam.im
            };
            let w = re.hypot(im);
            Damping {
                pole: ComplexValue { re, im },
                natural_freq_hz: w / std::f64::consts::TAU,
                natural_freq_rad_s: w,
                damping_ratio: (w > 0.0).then(|| -re / w),
                time_constant_s: (re != 0.0).then(|| -1.0 / re),
            }
        })
        .collect();
    out.sort_by(|x, y| {
        x.natural_freq_rad_s
            .total_cmp(&y.natural_freq_rad_s)
            .then(y.pole.im.total_cmp(&x.pole.im))
    });
    Ok(out)
}

/// The poles as a table (what `damp` prints in MATLAB).
pub struct DampReport<'a>(pub &'a [Damping]);

impl fmt::Display for DampReport<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "{:>26}  {:>12}  {:>12}  {:>9}  {:>12}",
            "pole (rad/s)", "f_n (Hz)", "w_n (rad/s)", "zeta", "tau (s)"
        )?;
        for d in self.0 {
            let pole = format!("{:.4e} {:+.4e}j", d.pole.re, d.pole.im);
            let zeta = d
                .damping_ratio
                .map_or("-".to_string(), |z| format!("{z:.4}"));
            let tau = d
                .time_constant_s
                .map_or("inf".to_string(), |t| format!("{t:.4e}"));
            writeln!(
                f,
                "{pole:>26}  {:>12.5}  {:>12.5}  {zeta:>9}  {tau:>12}",
                d.natural_freq_hz, d.natural_freq_rad_s
            )?;
        }
        Ok(())
    }
}
