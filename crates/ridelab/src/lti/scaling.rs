//! Well-scaled coordinates for second-order realisations: `x = T z` with `z = [Ω η; η']` and
//! `q = Φ η`, Φ the undamped mode shapes (eigenvectors of M⁻¹K) and Ω their frequencies. A
//! vehicle with a 1e12 N/m spring next to 1e4 N/m ones has ‖A‖ ≈ 1e10 in physical coordinates,
//! and a Lyapunov solve there loses every digit of a suspension travel that is the difference of
//! two nearly equal coordinates (RMS body acceleration was 40× too large). In these coordinates
//! each undamped mode is one pair of states, ‖A‖ is the largest frequency rather than its square,
//! and the stiff direction is a coordinate of its own. Used by `analysis::random_response`.

use faer::linalg::solvers::DenseSolveCore;
use faer::Mat;

use crate::error::{Error, Result};
use crate::lti::eigen::Eigen;
use crate::lti::state_space::StateSpace;

/// A similarity `x = T z`, with its inverse.
#[derive(Debug, Clone)]
pub struct Similarity {
    /// T (x = T z).
    pub t: Mat<f64>,
    /// T⁻¹.
    pub t_inv: Mat<f64>,
    /// The undamped frequencies Ω, rad/s.
    pub omega_rad_s: Vec<f64>,
}

impl Similarity {
    /// (ω_max/ω_min)² = the stiffness-over-mass ratio across the model's modes.
    pub fn stiffness_ratio(&self) -> f64 {
        let max = self.omega_rad_s.iter().copied().fold(0.0, f64::max);
        let min = self
            .omega_rad_s
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min);
        (max / min).powi(2)
    }

    /// The same system in `z` coordinates: (T⁻¹AT, T⁻¹B, CT, D, E); channel names unchanged
    /// except the states, which become modal coordinates.
    pub fn apply(&self, sys: &StateSpace) -> StateSpace {
        let mut z = sys.clone();
        z.a = &self.t_inv * &sys.a * &self.t;
        z.b = &self.t_inv * &sys.b;
        z.c = &sys.c * &self.t;
        // the second-order form stays in physical coordinates, where a static cancellation
        // (a deflection between bodies that both follow the road) is exact
        z
    }
}

/// Models whose stiffness-over-mass ratio across modes, (ω_max/ω_min)², is below this keep their
/// physical coordinates: there both are exact, and the physical ones carry the ISO weighting
/// cascade better (the scaled cascade moved a Wk value by 3e-9 on the Thuan car).
pub const SCALING_NEEDED_RATIO: f64 = 1e4;

/// [`second_order_coordinates`] when the model needs them ([`SCALING_NEEDED_RATIO`]).
pub fn coordinates_for_stiff(sys: &StateSpace) -> Option<Similarity> {
    // Cheap first: κ_∞(M⁻¹K) ≥ (ω_max/ω_min)² up to the basis' conditioning, so a model well
    // under the threshold is known not to need the eigendecomposition (a sweep asks per design).
    let h = sys.n_states() / 2;
    if h > 0 && sys.n_states() == 2 * h {
        let x = Mat::<f64>::from_fn(h, h, |i, j| sys.a[(h + i, j)]);
        let inv = x.partial_piv_lu().inverse();
        let kappa = x.norm_max() * inv.norm_max() * (h * h) as f64;
        if kappa.is_finite() && kappa <= SCALING_NEEDED_RATIO {
            return None;
        }
    }
    second_order_coordinates(sys).filter(|s| s.stiffness_ratio() > SCALING_NEEDED_RATIO)
}

/// `T` for a realisation `A = [[0, I], [X, Y]]` (the shape `StateSpace::from_mechanical` and
/// static output feedback produce) whose `−X` has real positive eigenvalues with a basis of
/// condition ≤ 1e8; `None` otherwise (then the physical coordinates are used as they are).
pub fn second_order_coordinates(sys: &StateSpace) -> Option<Similarity> {
    let n = sys.n_states();
    if n == 0 || !n.is_multiple_of(2) {
        return None;
    }
    let h = n / 2;
    let a = &sys.a;
    let structured = (0..h).all(|i| {
        (0..h).all(|j| a[(i, j)] == 0.0 && a[(i, h + j)] == if i == j { 1.0 } else { 0.0 })
    });
    if !structured {
        return None;
    }
    let minus_x = Mat::<f64>::from_fn(h, h, |i, j| -a[(h + i, j)]);
    let eig = Eigen::new(&minus_x).ok()?;
    if eig.condition.is_nan() || eig.condition > 1e8 {
        return None;
    }
    let scale = minus_x.norm_max();
    let mut omega = Vec::with_capacity(h);
    for l in &eig.lambda {
        if l.im.abs() > 1e-9 * l.norm() || l.re.is_nan() || l.re <= 1e-300 * scale.max(1.0) {
            return None;
        }
        omega.push(l.re.sqrt());
    }
    // Real eigenvectors: each column of a real eigenvalue's vector is a complex multiple of a
    // real one; rotate it real by its largest entry's phase.
    let phi = Mat::<f64>::from_fn(h, h, |i, j| {
        let (k, _) = (0..h).fold((0, -1.0), |best, r| {
            let m = eig.v[(r, j)].norm();
            if m > best.1 {
                (r, m)
            } else {
                best
            }
        });
        let p = eig.v[(k, j)];
        (eig.v[(i, j)] * p.conj() / p.norm()).re
    });
    let phi_inv = phi.partial_piv_lu().inverse();
    if !phi_inv.norm_max().is_finite() {
        return None;
    }
    let mut t = Mat::<f64>::zeros(n, n);
    let mut t_inv = Mat::<f64>::zeros(n, n);
    for i in 0..h {
        for j in 0..h {
            t[(i, j)] = phi[(i, j)] / omega[j];
            t[(h + i, h + j)] = phi[(i, j)];
            t_inv[(i, j)] = omega[i] * phi_inv[(i, j)];
            t_inv[(h + i, h + j)] = phi_inv[(i, j)];
        }
    }
    Some(Similarity {
        t,
        t_inv,
        omega_rad_s: omega,
    })
}

/// The largest κ(A) in the scaled coordinates that double precision resolves to the accuracy
/// promised for the slowest mode: eigenvalues are known to ≈ 64 ε ‖A‖, and the slowest is at
/// least σ_min(A) = ‖A‖/κ, so κ ≤ 1e-6 / (64 ε) keeps every eigenvalue to 1e-6 relative.
pub const RESOLVABLE_CONDITION: f64 = 1e-6 / (64.0 * f64::EPSILON);

/// Refuses a model whose fastest and slowest modes are too far apart for double precision (a
/// 1e-12 kg wheel with a 1000 N s/m damper has a 1e15 rad/s pole beside 7 rad/s body modes, and
/// every solver gave wrong body modes, zero eigenvalues or refusals naming false poles). The
/// check is on the well-scaled coordinates, so a stiff spring that is merely stiff passes.
pub fn check_resolvable(sys: &StateSpace) -> Result<()> {
    // If the physical coordinates already resolve it, nothing more to ask (cheap: one LU).
    let phys_inv = sys.a.partial_piv_lu().inverse();
    if sys.a.norm_l2() * phys_inv.norm_l2() <= RESOLVABLE_CONDITION {
        return Ok(());
    }
    let Some(s) = second_order_coordinates(sys) else {
        return Ok(());
    };
    let az = &s.t_inv * &sys.a * &s.t;
    let inv = az.partial_piv_lu().inverse();
    let (fast, inv_norm) = (az.norm_l2(), inv.norm_l2());
    if !inv_norm.is_finite() || !fast.is_finite() {
        return Ok(()); // singular A: the stability and pole checks say what is wrong
    }
    let kappa = fast * inv_norm;
    if kappa <= RESOLVABLE_CONDITION {
        return Ok(());
    }
    Err(Error::BadlyScaled(format!(
        "its dynamics span {:.1e} to {:.1e} rad/s (smallest singular value to norm of the scaled state matrix, ratio {kappa:.1e}; at most {RESOLVABLE_CONDITION:.0e} can be resolved in double precision to 1e-6 on the slowest mode); a very small mass next to a stiff spring or a large damper does this: make the smallest mass larger, or the stiffest spring or largest damper smaller",
        1.0 / inv_norm,
        fast
    )))
}
