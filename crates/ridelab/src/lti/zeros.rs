//! Transmission zeros from the system pencil — never from polynomial roots. For a square
//! selection, P(s) = [[A − sI, B], [C, D + E s]] loses rank exactly at the zeros, so they are
//! the finite generalised eigenvalues of ([[A, B], [C, D]], [[I, 0], [0, −E]]).
//!
//! Telling finite from infinite eigenvalues: a pencil with a Jordan block of size k at infinity
//! returns k huge finite-looking values (~ε^(−1/k)), so a ratio test is not enough. For a
//! single channel the count is known exactly — n − r finite zeros for relative degree r
//! (r = −1 with an input-rate term E, 0 with feedthrough D, else the first non-zero Markov
//! parameter C A^(r−1) B) — and the n − r eigenvalues of smallest modulus are kept. For a
//! square MIMO selection, eigenvalues beyond 1e4·(1 + max |pole|) rad/s count as infinite
//! (spurious eigenvalues of blocks at infinity come out near ε^(−1/k), far beyond that).

use faer::{c64, Mat};

use crate::error::{Error, Result};
use crate::lti::freqresp::evaluate_at;
use crate::lti::state_space::StateSpace;

/// The zeros of a system, or the statement that it is identically zero.
#[derive(Debug, Clone)]
pub struct Zeros {
    /// Where the system pencil loses rank (rad/s).
    pub finite: Vec<c64>,
    /// Pencil eigenvalues that are not finite zeros (at infinity); for a non-square system, of
    /// its square projections (n + min(outputs, inputs) less the finite zeros).
    pub at_infinity: usize,
    /// H(s) ≡ 0: every s is a zero, none is listed.
    pub identically_zero: bool,
}

/// |β| ≤ this · |α| counts as an eigenvalue at infinity.
const INFINITE_EIGENVALUE_RATIO: f64 = 1e-12;

/// The transmission zeros: the s where the system pencil P(s) = [[A − sI, B], [C, D + E s]]
/// drops below its normal rank (as slycot's `ab08nd` and MATLAB's `tzero`). A non-square system
/// is compressed to square twice, by two fixed pseudo-random projections of its outputs (tall)
/// or inputs (wide); a zero is a value both projections share (to 1e-6 relative) at which P
/// itself loses rank (σ_min(P) ≤ 1e-7 σ_max(P)) — the projections add zeros of their own, but
/// not the same ones. A system whose pencil is rank deficient for every s (dependent outputs
/// or inputs) is refused: its zeros need the staircase reduction.
///
/// ```
/// use ridelab::{faer::mat, lti::transmission_zeros, StateSpace};
/// // H(s) = (s + 2) / ((s + 1)(s + 3)) as two first-order modes
/// let sys = StateSpace::new(mat![[-1.0, 0.0], [0.0, -3.0]], mat![[1.0], [1.0]], mat![[0.5, 0.5]], mat![[0.0]])?;
/// let z = transmission_zeros(&sys)?;
/// assert_eq!(z.finite.len(), 1);
/// assert!((z.finite[0].re + 2.0).abs() < 1e-12);
/// # Ok::<(), ridelab::Error>(())
/// ```
pub fn transmission_zeros(sys: &StateSpace) -> Result<Zeros> {
    // Zeros are invariant under similarity; a stiff model's pencil is solved in the well-scaled
    // coordinates (a 1e12 N/m spring put six of body_accel's seven zeros at 0 otherwise).
    let scaled = crate::lti::scaling::coordinates_for_stiff(sys).map(|s| s.apply(sys));
    let sys = scaled.as_ref().unwrap_or(sys);
    let (n, m, p) = (sys.n_states(), sys.inputs.len(), sys.outputs.len());
    if m == 0 || p == 0 {
        return Err(Error::argument(
            "channels",
            format!("{p} outputs x {m} inputs"),
            "transmission zeros need at least one input and one output",
        ));
    }
    if m != p {
        return non_square_zeros(sys);
    }
    if is_identically_zero(sys)? {
        return Ok(Zeros {
            finite: Vec::new(),
            at_infinity: 0,
            identically_zero: true,
        });
    }
    let k = n + m;
    let p0 = Mat::<f64>::from_fn(k, k, |i, j| match (i < n, j < n) {
        (true, true) => sys.a[(i, j)],
        (true, false) => sys.b[(i, j - n)],
        (false, true) => sys.c[(i - n, j)],
        (false, false) => sys.d[(i - n, j - n)],
    });
    let p1 = Mat::<f64>::from_fn(k, k, |i, j| match (i < n, j < n) {
        (true, true) => f64::from(u8::from(i == j)),
        (false, false) => -sys.e[(i - n, j - n)],
        _ => 0.0,
    });
    let gevd = p0
        .generalized_eigen(&p1)
        .map_err(|e| Error::decomposition("the generalised eigenvalues of the system pencil", e))?;
    let (alpha, beta) = (gevd.S_a(), gevd.S_b());
    let mut candidates: Vec<c64> = Vec::new();
    for i in 0..k {
        let (a, b) = (alpha.column_vector()[i], beta.column_vector()[i]);
        if b.norm() > INFINITE_EIGENVALUE_RATIO * a.norm() && b.norm() != 0.0 {
            candidates.push(a / b);
        }
    }
    candidates.sort_by(|x, y| x.norm().total_cmp(&y.norm()));
    let n_finite = if m == 1 {
        n.checked_add_signed(-relative_degree(sys))
            .unwrap_or(0)
            .min(candidates.len())
    } else {
        let biggest_pole = sys.poles()?.iter().map(|p| p.norm()).fold(0.0, f64::max);
        let limit = 1e4 * (1.0 + biggest_pole);
        candidates.iter().filter(|z| z.norm() <= limit).count()
    };
    let mut finite: Vec<c64> = candidates.into_iter().take(n_finite).collect();
    let at_infinity = k - finite.len();
    // Zeros at the origin (accelerations) and real zeros come out with ~1e-11·‖A‖ noise; snap
    // them to the exact values they stand for, so displays read 0 and real numbers.
    let snap = ZERO_SNAP * (1.0 + sys.a.norm_max());
    for z in &mut finite {
        if z.norm() <= snap {
            *z = c64::new(0.0, 0.0);
        } else {
            if z.im.abs() <= ZERO_SNAP * z.norm() {
                z.im = 0.0;
            }
            if z.re.abs() <= ZERO_SNAP * z.norm() {
                z.re = 0.0; // an antiresonance on the imaginary axis
            }
        }
    }
    Ok(Zeros {
        finite,
        at_infinity,
        identically_zero: false,
    })
}

/// Two square projections agree on a zero to this, relative to max(1, |z|).
const PROJECTION_MATCH: f64 = 1e-6;
/// P(z) counts as rank deficient when σ_min ≤ this · σ_max.
const RANK_DROP: f64 = 1e-7;

fn non_square_zeros(sys: &StateSpace) -> Result<Zeros> {
    let (n, m, p) = (sys.n_states(), sys.inputs.len(), sys.outputs.len());
    let q = m.min(p);
    // normal rank at a generic point: full (n + q) or the system is refused
    let generic = c64::new(0.37, 1.3) * (1.0 + sys.a.norm_max());
    let s = pencil(sys, generic).singular_values().map_err(svd_failed)?;
    if s[n + q - 1] <= RANK_DROP * s[0] {
        return Err(Error::Refused(format!(
            "the {p}x{m} system's pencil is rank deficient at every s (its outputs or inputs are              linearly dependent): select independent channels for its zeros"
        )));
    }
    let project = |seed: u64| -> Result<StateSpace> {
        let mut rng = crate::rng::SplitMix64::new(seed);
        let mut sq = sys.clone();
        sq.second_order = None;
        if p > m {
            let w = Mat::<f64>::from_fn(m, p, |_, _| 2.0 * rng.uniform() - 1.0);
            sq.c = &w * &sys.c;
            sq.d = &w * &sys.d;
            sq.e = &w * &sys.e;
            sq.outputs = sys.inputs.clone();
        } else {
            let v = Mat::<f64>::from_fn(m, p, |_, _| 2.0 * rng.uniform() - 1.0);
            sq.b = &sys.b * &v;
            sq.d = &sys.d * &v;
            sq.e = &sys.e * &v;
            sq.inputs = sys.outputs.clone();
        }
        Ok(sq)
    };
    let z1 = transmission_zeros(&project(0x5eed_0001)?)?;
    let z2 = transmission_zeros(&project(0x5eed_0002)?)?;
    if z1.identically_zero && z2.identically_zero && is_identically_zero(sys)? {
        return Ok(Zeros {
            finite: Vec::new(),
            at_infinity: 0,
            identically_zero: true,
        });
    }
    let mut finite = Vec::new();
    for z in &z1.finite {
        let shared = z2
            .finite
            .iter()
            .any(|y| (z - y).norm() <= PROJECTION_MATCH * z.norm().max(1.0));
        if !shared {
            continue;
        }
        let s = pencil(sys, *z).singular_values().map_err(svd_failed)?;
        if s[n + q - 1] <= RANK_DROP * s[0] {
            finite.push(*z);
        }
    }
    Ok(Zeros {
        at_infinity: (n + q).saturating_sub(finite.len()),
        finite,
        identically_zero: false,
    })
}

/// P(s) = [[A − sI, B], [C, D + E s]], (n + p) x (n + m).
fn pencil(sys: &StateSpace, s: c64) -> Mat<c64> {
    let n = sys.n_states();
    let (m, p) = (sys.inputs.len(), sys.outputs.len());
    Mat::from_fn(n + p, n + m, |i, j| match (i < n, j < n) {
        (true, true) => c64::new(sys.a[(i, j)], 0.0) - if i == j { s } else { c64::new(0.0, 0.0) },
        (true, false) => c64::new(sys.b[(i, j - n)], 0.0),
        (false, true) => c64::new(sys.c[(i - n, j)], 0.0),
        (false, false) => c64::new(sys.d[(i - n, j - n)], 0.0) + s * sys.e[(i - n, j - n)],
    })
}

fn svd_failed(e: faer::linalg::svd::SvdError) -> Error {
    Error::decomposition("the SVD of the system pencil", e)
}

/// Relative size below which a zero is the origin (× (1 + ‖A‖_max)) or a zero's real or
/// imaginary part is nil (× |z|). Tests check H ≈ 0 at every reported zero.
pub const ZERO_SNAP: f64 = 1e-8;

/// Relative degree of a SISO channel: −1 with an input-rate term, 0 with feedthrough, else the
/// first k with C A^(k−1) B ≠ 0 (relative to ‖C‖ ‖A^(k−1) B‖). Call only when H ≢ 0.
fn relative_degree(sys: &StateSpace) -> isize {
    let scale = |m: &Mat<f64>| m.norm_max().max(f64::MIN_POSITIVE);
    if sys.e[(0, 0)] != 0.0 {
        return -1;
    }
    if sys.d[(0, 0)].abs() > 1e-13 * scale(&sys.c) * scale(&sys.b) {
        return 0;
    }
    let n = sys.n_states();
    let cn = (0..n).map(|j| sys.c[(0, j)].powi(2)).sum::<f64>().sqrt();
    let mut v = sys.b.clone(); // A^(k−1) B
    for k in 1..=n {
        // relative to ‖C‖ ‖A^(k−1) B‖: a structural zero cancels to round-off of that size
        let markov: f64 = (0..n).map(|j| sys.c[(0, j)] * v[(j, 0)]).sum();
        let vn = (0..n).map(|j| v[(j, 0)].powi(2)).sum::<f64>().sqrt();
        if markov.abs() > 1e-10 * cn * vn {
            return k as isize;
        }
        v = &sys.a * &v;
    }
    n as isize
}

/// True when H vanishes (to 1e-13 of the system's scale) at three generic points.
pub fn is_identically_zero(sys: &StateSpace) -> Result<bool> {
    if let Some(form) = &sys.second_order {
        // The model's own band, by the route freqresp takes: three points off the axis at the
        // slowest, a middle and the fastest pole's magnitude. Far above the modes (where the
        // state-space probes below sit for a stiff model) H ~ s^-r is small for any channel;
        // here an entry is zero only if it is far below the terms it is made of.
        let mut mags: Vec<f64> = sys.poles()?.iter().map(|p| p.norm()).collect();
        mags.sort_by(f64::total_cmp);
        let pick = |q: f64| mags.get(((mags.len() - 1) as f64 * q) as usize).copied();
        let mut solver = form.solver();
        for (q, dir) in [
            (0.0, c64::new(0.37, 1.3)),
            (0.5, c64::new(-0.21, 2.9)),
            (1.0, c64::new(0.6, 1.1)),
        ] {
            let r = pick(q).unwrap_or(1.0).max(1e-6);
            solver.solve_at(dir * r)?;
            let (h, terms) = solver.last();
            for j in 0..h.ncols() {
                for i in 0..h.nrows() {
                    if h[(i, j)].norm() > 1e-10 * terms[(i, j)] && terms[(i, j)] > 0.0 {
                        return Ok(false);
                    }
                }
            }
        }
        return Ok(true);
    }
    let scale = 1.0 + sys.a.norm_max();
    let probes = [
        c64::new(0.37, 1.3),
        c64::new(-0.21, 2.9),
        c64::new(1.7, -0.6),
    ]
    .map(|z| z * scale);
    let size = |m: &Mat<f64>| m.norm_max();
    let gain_scale = (size(&sys.b) * size(&sys.c) / scale + size(&sys.d) + size(&sys.e) * scale)
        .max(f64::MIN_POSITIVE);
    for s in probes {
        let h = evaluate_at(sys, s)?;
        let hmax = (0..h.ncols())
            .flat_map(|j| (0..h.nrows()).map(move |i| (i, j)))
            .map(|(i, j)| h[(i, j)].norm())
            .fold(0.0, f64::max);
        if hmax > 1e-13 * gain_scale {
            return Ok(false);
        }
    }
    Ok(true)
}
