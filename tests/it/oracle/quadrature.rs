//! Reference RMS of outputs on ISO 8608 random roads (two-track formula with
//! delays and left/right coherence), by adaptive quadrature of the output PSD.
//!
//! Output PSD (one-sided, m²/Hz … ) :
//!   S(f) = G(f)·Σ_{j,k} W_jk(f) H_j H_k* e^{−jω(τ_j − τ_k)}
//! which is the spec's  G·[ρ|Σ_L+Σ_R|² + (1−ρ)(|Σ_L|²+|Σ_R|²)]  with W = 1 on one
//! side and ρ across sides.  The pairs with equal delay ("non-oscillating") are
//! integrated with Gauss–Legendre panels; every group of pairs with one delay
//! difference Δτ ≠ 0 is integrated with a Filon–Legendre rule (the smooth
//! amplitude expanded in Legendre polynomials on each panel, times e^{−i2πΔτ f}
//! integrated exactly through spherical Bessel functions), so long delays and
//! high frequencies never need the oscillation resolved.  Panels are bisected in
//! ln f until every output's error estimate is below the tolerance.  Tails below
//! f_lo and above f_hi are analytic power laws whose exponents come from the
//! structure (static gains H(0), high-frequency expansion H ~ Σ Y_p (jω)^p).

use super::reference::{Reference, C64};

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Coherence {
    /// Every road input is its own independent road (no correlation at all,
    /// not even front/rear on one track).
    Independent,
    /// The same road under both tracks (ρ = 1).
    Full,
    /// Robson's isotropic surface: ρ = 2πnB·K₁(2πnB) between a left and a right
    /// input, B = |y_left − y_right| of the two inputs' lateral positions.
    Isotropic,
    /// Isotropic with one fixed track width B (m) for every left/right pair.
    IsotropicWidth(f64),
    /// ρ = 0 between the tracks, but inputs on one track see the same road
    /// delayed (`--coherence none` in the spec's two-track formula).
    TracksIndependent,
}

#[derive(Clone, Copy, Debug)]
pub struct Road {
    pub gd_n0_m3: f64,
    pub waviness: f64,
    pub speed_m_s: f64,
    pub coherence: Coherence,
}

#[derive(Clone, Debug, PartialEq)]
pub enum RmsRef {
    Finite { value: f64, rel_err_estimate: f64 },
    Infinite(String),
    Zero,
}

#[derive(Clone, Copy, Debug)]
pub struct RmsOptions {
    /// target relative error of the variance
    pub rel_tol: f64,
    /// budget of frequency-response evaluations
    pub max_evals: usize,
}

impl Default for RmsOptions {
    fn default() -> Self {
        RmsOptions {
            rel_tol: 1e-9,
            max_evals: 300_000,
        }
    }
}

pub const N0: f64 = 0.1;

/// One-sided temporal road PSD G(f) = G_d(f/v)/v, G_d(n) = G_d(n0)(n/n0)^(−w).
pub fn road_psd(road: &Road, f: f64) -> f64 {
    let n = f / road.speed_m_s;
    road.gd_n0_m3 * (n / N0).powf(-road.waviness) / road.speed_m_s
}

// ---------------------------------------------------------------------------
// special functions
// ---------------------------------------------------------------------------

/// x·K₁(x) by the trapezoidal rule on x∫₀^∞ cosh t e^{−x cosh t} dt (double-
/// exponentially convergent; full double precision for x > 0).
pub fn x_k1(x: f64) -> f64 {
    if x <= 0.0 {
        return 1.0;
    }
    if x > 740.0 {
        return 0.0;
    }
    let h = 0.05;
    let tmax = (745.0 / x).acosh() + 1.0;
    let nmax = (tmax / h).ceil() as usize;
    let f = |t: f64| {
        let c = t.cosh();
        x * c * (-x * c).exp()
    };
    let mut s = 0.5 * f(0.0);
    for k in 1..=nmax {
        s += f(k as f64 * h);
    }
    s * h
}

pub fn bessel_k1(x: f64) -> f64 {
    x_k1(x) / x
}

/// Isotropic coherence ρ(n) = 2πnB·K₁(2πnB).
pub fn isotropic_coherence(n_cyc_per_m: f64, b: f64) -> f64 {
    x_k1(2.0 * std::f64::consts::PI * n_cyc_per_m * b)
}

const NL: usize = 16;

/// Spherical Bessel functions j_0..j_15 at x ≥ 0.
pub fn sph_bessel(x: f64) -> [f64; NL] {
    let mut out = [0.0; NL];
    if x == 0.0 {
        out[0] = 1.0;
        return out;
    }
    if x <= 1.0 {
        // power series
        let mut pref = 1.0; // x^l/(2l+1)!!
        for l in 0..NL {
            if l > 0 {
                pref *= x / (2 * l + 1) as f64;
            }
            let mut term = 1.0;
            let mut sum = 1.0;
            for m in 1..40 {
                term *= -(x * x / 2.0) / (m as f64 * (2 * l + 2 * m + 1) as f64);
                sum += term;
                if term.abs() < 1e-18 * sum.abs() {
                    break;
                }
            }
            out[l] = pref * sum;
        }
        return out;
    }
    let (s, c) = x.sin_cos();
    let j0 = s / x;
    let j1 = s / (x * x) - c / x;
    if x > (NL + 2) as f64 {
        out[0] = j0;
        out[1] = j1;
        for l in 1..NL - 1 {
            out[l + 1] = (2 * l + 1) as f64 / x * out[l] - out[l - 1];
        }
        return out;
    }
    // Miller's backward recurrence, normalised by Σ(2l+1)j_l² = 1
    let start = NL + 40 + x as usize;
    let mut jp1 = 0.0f64; // j_{l+1}
    let mut jl = 1e-30f64; // j_l
    let mut norm = 0.0f64;
    let mut tmp = [0.0; NL];
    let mut l = start;
    loop {
        norm += (2 * l + 1) as f64 * jl * jl;
        if l < NL {
            tmp[l] = jl;
        }
        if l == 0 {
            break;
        }
        let jm1 = (2 * l + 1) as f64 / x * jl - jp1;
        jp1 = jl;
        jl = jm1;
        l -= 1;
        if jl.abs() > 1e150 {
            jl *= 1e-150;
            jp1 *= 1e-150;
            norm *= 1e-300;
            for t in tmp.iter_mut() {
                *t *= 1e-150;
            }
        }
    }
    let mut scale = 1.0 / norm.sqrt();
    // sign from the better-conditioned of j0, j1
    let refv = if j0.abs() > j1.abs() {
        (j0, tmp[0])
    } else {
        (j1, tmp[1])
    };
    if (refv.0 < 0.0) != (refv.1 * scale < 0.0) {
        scale = -scale;
    }
    for l in 0..NL {
        out[l] = tmp[l] * scale;
    }
    out
}

struct Gl {
    x: [f64; NL],
    w: [f64; NL],
    /// p[l][i] = P_l(x_i)
    p: [[f64; NL]; NL],
}

fn legendre_all(x: f64) -> [f64; NL + 1] {
    let mut p = [0.0; NL + 1];
    p[0] = 1.0;
    p[1] = x;
    for l in 1..NL {
        p[l + 1] = ((2 * l + 1) as f64 * x * p[l] - l as f64 * p[l - 1]) / (l + 1) as f64;
    }
    p
}

fn gl16() -> Gl {
    let n = NL;
    let mut x = [0.0; NL];
    let mut w = [0.0; NL];
    for i in 0..n {
        let mut z = (std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
        for _ in 0..100 {
            let p = legendre_all(z);
            let pn = p[n];
            let pn1 = p[n - 1];
            let dp = n as f64 * (z * pn - pn1) / (z * z - 1.0);
            let dz = pn / dp;
            z -= dz;
            if dz.abs() < 1e-17 {
                break;
            }
        }
        let p = legendre_all(z);
        let dp = n as f64 * (z * p[n] - p[n - 1]) / (z * z - 1.0);
        x[i] = z;
        w[i] = 2.0 / ((1.0 - z * z) * dp * dp);
    }
    let mut p = [[0.0; NL]; NL];
    for i in 0..n {
        let pl = legendre_all(x[i]);
        for l in 0..NL {
            p[l][i] = pl[l];
        }
    }
    Gl { x, w, p }
}

// ---------------------------------------------------------------------------
// the integrand
// ---------------------------------------------------------------------------

struct Setup<'a> {
    r: &'a Reference,
    road: Road,
    rows: Vec<usize>,
    nr: usize,
    /// groups of inputs sharing one x (one delay)
    xgroups: Vec<Vec<usize>>,
    /// groups of pairs (j, k) with τ_j − τ_k = dtau > 0 and non-zero weight
    groups: Vec<(f64, Vec<(usize, usize)>)>,
    left: Vec<bool>,
    y: Vec<f64>,
    tau: Vec<f64>,
}

/// 1 − x·K₁(x), accurate also for small x (series, no cancellation).
pub fn one_minus_x_k1(x: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    if x >= 1.0 {
        return 1.0 - x_k1(x);
    }
    const EULER: f64 = 0.5772156649015329;
    let q = x * x / 4.0;
    // I1(x) = Σ (x/2)^{2k+1}/(k!(k+1)!)
    let mut i1 = 0.0;
    let mut s2 = 0.0;
    let mut term = x / 2.0; // (x/2)^{2k+1}/(k!(k+1)!)
    let mut t2 = 1.0; // q^k/(k!(k+1)!)
    let mut hk = 0.0; // harmonic number H_k
    for k in 0..40 {
        if k > 0 {
            term *= q / (k as f64 * (k + 1) as f64);
            t2 *= q / (k as f64 * (k + 1) as f64);
            hk += 1.0 / k as f64;
        }
        i1 += term;
        // ψ(k+1) + ψ(k+2) = −2γ + 2H_k + 1/(k+1)
        s2 += (-2.0 * EULER + 2.0 * hk + 1.0 / (k + 1) as f64) * t2;
        if term < 1e-18 * i1 && k > 2 {
            break;
        }
    }
    -x * (x / 2.0).ln() * i1 + q * s2
}

impl<'a> Setup<'a> {
    /// (ρ, 1 − ρ) between inputs j, k on opposite sides.
    fn rho(&self, j: usize, k: usize, f: f64) -> (f64, f64) {
        let b = match self.road.coherence {
            Coherence::IsotropicWidth(b) => b,
            _ => (self.y[j] - self.y[k]).abs(),
        };
        let x = 2.0 * std::f64::consts::PI * f / self.road.speed_m_s * b;
        let om = one_minus_x_k1(x);
        (1.0 - om, om)
    }

    /// Weight of the pair (j, k), j ≠ k.
    fn weight(&self, j: usize, k: usize, f: f64) -> f64 {
        let same_side = self.left[j] == self.left[k];
        match self.road.coherence {
            Coherence::Independent => 0.0,
            Coherence::Full => 1.0,
            Coherence::TracksIndependent => {
                if same_side {
                    1.0
                } else {
                    0.0
                }
            }
            _ => {
                if same_side {
                    1.0
                } else {
                    self.rho(j, k, f).0
                }
            }
        }
    }

    /// Σ_{j,k ∈ set} W_jk v_j v_k*, evaluated without cancellation between the
    /// coherent and incoherent parts (the spec's bracket for a set of inputs).
    fn bracket(&self, set: &[usize], v: &[C64], f: f64) -> f64 {
        let mut sl = C64::new(0.0, 0.0);
        let mut sr = C64::new(0.0, 0.0);
        let mut inc = 0.0;
        for &j in set {
            inc += v[j].norm_sqr();
            if self.left[j] {
                sl += v[j];
            } else {
                sr += v[j];
            }
        }
        match self.road.coherence {
            Coherence::Independent => inc,
            Coherence::Full => (sl + sr).norm_sqr(),
            Coherence::TracksIndependent => sl.norm_sqr() + sr.norm_sqr(),
            _ => {
                let mut cross_rho = 0.0;
                let mut cross_om = 0.0;
                let mut rsum = 0.0;
                let mut np = 0.0;
                for &j in set {
                    if !self.left[j] {
                        continue;
                    }
                    for &k in set {
                        if self.left[k] {
                            continue;
                        }
                        let (rho, om) = self.rho(j, k, f);
                        let c = 2.0 * (v[j] * v[k].conj()).re;
                        cross_rho += rho * c;
                        cross_om += om * c;
                        rsum += rho;
                        np += 1.0;
                    }
                }
                if np > 0.0 && rsum / np >= 0.5 {
                    (sl + sr).norm_sqr() - cross_om
                } else {
                    sl.norm_sqr() + sr.norm_sqr() + cross_rho
                }
            }
        }
    }

    /// Whole PSD per output, evaluated directly (delays as phases) — for
    /// panels where the phases vary slowly, the tails and the probes.
    fn direct(&self, f: f64, h: &nalgebra::DMatrix<C64>) -> Vec<f64> {
        let g = road_psd(&self.road, f);
        let w = 2.0 * std::f64::consts::PI * f;
        let ph: Vec<C64> = self
            .tau
            .iter()
            .map(|t| C64::from_polar(1.0, -w * t))
            .collect();
        let all: Vec<usize> = (0..self.nr).collect();
        (0..self.rows.len())
            .map(|o| {
                let t: Vec<C64> = (0..self.nr).map(|j| h[(o, j)] * ph[j]).collect();
                g * self.bracket(&all, &t, f)
            })
            .collect()
    }

    /// Split form: equal-delay part per output, and oscillating amplitudes A_og
    /// (group g contributes 2 Re(A_og e^{−i2πΔτ_g f})).
    fn split(&self, f: f64, h: &nalgebra::DMatrix<C64>) -> (Vec<f64>, Vec<C64>) {
        let g = road_psd(&self.road, f);
        let ny = self.rows.len();
        let ng = self.groups.len();
        let mut non = vec![0.0; ny];
        let mut osc = vec![C64::new(0.0, 0.0); ny * ng];
        let wgrp: Vec<Vec<f64>> = self
            .groups
            .iter()
            .map(|(_, ps)| ps.iter().map(|&(j, k)| self.weight(j, k, f)).collect())
            .collect();
        for o in 0..ny {
            let v: Vec<C64> = (0..self.nr).map(|j| h[(o, j)]).collect();
            let mut s = 0.0;
            for xg in &self.xgroups {
                s += self.bracket(xg, &v, f);
            }
            non[o] = g * s;
            for (gi, (_, ps)) in self.groups.iter().enumerate() {
                let mut a = C64::new(0.0, 0.0);
                for (p, &(j, k)) in ps.iter().enumerate() {
                    a += v[j] * v[k].conj() * wgrp[gi][p];
                }
                osc[o * ng + gi] = a * g;
            }
        }
        (non, osc)
    }
}

struct Panel {
    a: f64,
    b: f64,
    val: Vec<f64>,
    err: Vec<f64>,
}

/// Panels whose every delay group turns by at most this phase over the half-width
/// are integrated directly (Gauss–Legendre on the whole PSD).
const KAPPA_DIRECT: f64 = 4.0;

fn legendre_coef(gl: &Gl, vals: &[f64; NL], l: usize) -> f64 {
    let mut acc = 0.0;
    for i in 0..NL {
        acc += gl.w[i] * vals[i] * gl.p[l][i];
    }
    acc * (2 * l + 1) as f64 / 2.0
}

fn eval_panel(s: &Setup, gl: &Gl, a: f64, b: f64) -> Result<Panel, String> {
    let c = 0.5 * (a + b);
    let h = 0.5 * (b - a);
    let ny = s.rows.len();
    let ng = s.groups.len();
    let kmax = s
        .groups
        .iter()
        .map(|(dt, _)| 2.0 * std::f64::consts::PI * dt * h)
        .fold(0.0, f64::max);
    let mut val = vec![0.0; ny];
    let mut err = vec![0.0; ny];
    if kmax <= KAPPA_DIRECT {
        let mut tot = vec![[0.0f64; NL]; ny];
        for i in 0..NL {
            let f = c + h * gl.x[i];
            let hm = s.r.response_rows(f, &s.rows)?;
            let d = s.direct(f, &hm);
            for o in 0..ny {
                tot[o][i] = d[o];
            }
        }
        for o in 0..ny {
            let q: f64 = (0..NL).map(|i| gl.w[i] * tot[o][i]).sum();
            val[o] = h * q;
            err[o] = 2.0
                * h
                * (legendre_coef(gl, &tot[o], NL - 2).abs()
                    + legendre_coef(gl, &tot[o], NL - 1).abs());
        }
        return Ok(Panel { a, b, val, err });
    }
    let mut non = vec![[0.0f64; NL]; ny];
    let mut osc = vec![[C64::new(0.0, 0.0); NL]; ny * ng];
    for i in 0..NL {
        let f = c + h * gl.x[i];
        let hm = s.r.response_rows(f, &s.rows)?;
        let (nv, ov) = s.split(f, &hm);
        for o in 0..ny {
            non[o][i] = nv[o];
            for g in 0..ng {
                osc[o * ng + g][i] = ov[o * ng + g];
            }
        }
    }
    let jls: Vec<[f64; NL]> = s
        .groups
        .iter()
        .map(|(dt, _)| sph_bessel(2.0 * std::f64::consts::PI * dt * h))
        .collect();
    let phases: Vec<C64> = s
        .groups
        .iter()
        .map(|(dt, _)| C64::from_polar(1.0, -2.0 * std::f64::consts::PI * dt * c))
        .collect();
    for o in 0..ny {
        let q: f64 = (0..NL).map(|i| gl.w[i] * non[o][i]).sum();
        val[o] = h * q;
        err[o] = 2.0
            * h
            * (legendre_coef(gl, &non[o], NL - 2).abs() + legendre_coef(gl, &non[o], NL - 1).abs());
        for g in 0..ng {
            // Filon–Legendre: A ≈ Σ a_l P_l, ∫_{-1}^{1} P_l(x) e^{−iκx} dx = 2(−i)^l j_l(κ)
            let vals = &osc[o * ng + g];
            let mut integral = C64::new(0.0, 0.0);
            let mut tail = 0.0;
            let kappa = 2.0 * std::f64::consts::PI * s.groups[g].0 * h;
            let mut mi = C64::new(1.0, 0.0);
            for l in 0..NL {
                let mut al = C64::new(0.0, 0.0);
                for i in 0..NL {
                    al += vals[i] * (gl.w[i] * gl.p[l][i]);
                }
                al *= (2 * l + 1) as f64 / 2.0;
                integral += al * mi * (2.0 * jls[g][l]);
                if l >= NL - 2 {
                    tail += al.norm();
                }
                mi *= C64::new(0.0, -1.0);
            }
            integral = integral * phases[g] * h;
            val[o] += 2.0 * integral.re;
            err[o] += 2.0 * 2.0 * h * tail * (1.0f64).min(1.0 / kappa.max(1e-300));
        }
    }
    Ok(Panel { a, b, val, err })
}

// ---------------------------------------------------------------------------
// driver
// ---------------------------------------------------------------------------

pub fn rms_reference(r: &Reference, road: &Road, outputs: &[String]) -> Vec<RmsRef> {
    rms_reference_opts(r, road, outputs, &RmsOptions::default())
}

pub fn rms_reference_opts(
    r: &Reference,
    road: &Road,
    outputs: &[String],
    opts: &RmsOptions,
) -> Vec<RmsRef> {
    let rows: Vec<usize> = outputs
        .iter()
        .map(|o| {
            r.output_index(o)
                .unwrap_or_else(|| panic!("rms_reference: no output {o:?}"))
        })
        .collect();
    let ny = rows.len();
    let nr = r.n_road();
    if nr == 0 {
        return vec![RmsRef::Zero; ny];
    }
    let w = road.waviness;
    let v = road.speed_m_s;
    assert!(
        v > 0.0 && road.gd_n0_m3 > 0.0,
        "speed and G_d(n0) must be > 0"
    );

    // ---- poles: every mode must decay
    let poles = r.poles();
    let mut pmin = f64::INFINITY;
    let mut pmax: f64 = 0.0;
    for p in &poles {
        let a = p.norm();
        if !(p.re < -1e-10 * a) {
            return vec![RmsRef::Infinite(format!("a mode does not decay (pole {p})")); ny];
        }
        pmin = pmin.min(a);
        pmax = pmax.max(a);
    }
    let fmin = pmin / (2.0 * std::f64::consts::PI);
    let fmax = pmax / (2.0 * std::f64::consts::PI);

    // ---- geometry
    let xs: Vec<f64> = r.road_inputs.iter().map(|ri| ri.x).collect();
    let left: Vec<bool> = r.road_inputs.iter().map(|ri| ri.left).collect();
    let ys: Vec<f64> = r.road_inputs.iter().map(|ri| ri.y).collect();
    let xfront = xs.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    let tau: Vec<f64> = xs.iter().map(|x| (xfront - x) / v).collect();
    let same_x =
        |j: usize, k: usize| (xs[j] - xs[k]).abs() <= 1e-12 * (1.0 + xs[j].abs().max(xs[k].abs()));
    let pair_active = |j: usize, k: usize| -> bool {
        match road.coherence {
            Coherence::Independent => false,
            Coherence::TracksIndependent => left[j] == left[k],
            _ => true,
        }
    };
    let mut xgroups: Vec<Vec<usize>> = Vec::new();
    for j in 0..nr {
        match xgroups.iter_mut().find(|g| same_x(g[0], j)) {
            Some(g) => g.push(j),
            None => xgroups.push(vec![j]),
        }
    }
    let mut groups: Vec<(f64, Vec<(usize, usize)>)> = Vec::new();
    for j in 0..nr {
        for k in j + 1..nr {
            if !pair_active(j, k) {
                continue;
            }
            if same_x(j, k) {
                continue;
            } else {
                // orient so that τ_a > τ_b
                let (a, b) = if tau[j] > tau[k] { (j, k) } else { (k, j) };
                let dt = tau[a] - tau[b];
                match groups
                    .iter_mut()
                    .find(|(d, _)| (d - dt).abs() <= 1e-12 * dt)
                {
                    Some(g) => g.1.push((a, b)),
                    None => groups.push((dt, vec![(a, b)])),
                }
            }
        }
    }
    let max_dt = groups.iter().map(|g| g.0).fold(0.0, f64::max);
    let min_dt = groups.iter().map(|g| g.0).fold(f64::INFINITY, f64::min);
    let iso = matches!(
        road.coherence,
        Coherence::Isotropic | Coherence::IsotropicWidth(_)
    );
    let mut bmax: f64 = 0.0;
    let mut bmin = f64::INFINITY;
    if iso {
        for j in 0..nr {
            for k in j + 1..nr {
                if left[j] != left[k] {
                    let b = match road.coherence {
                        Coherence::IsotropicWidth(b) => b,
                        _ => (ys[j] - ys[k]).abs(),
                    };
                    if b > 0.0 {
                        bmax = bmax.max(b);
                        bmin = bmin.min(b);
                    }
                }
            }
        }
    }
    let setup = Setup {
        r,
        road: *road,
        rows: rows.clone(),
        nr,
        xgroups,
        groups,
        left: left.clone(),
        y: ys.clone(),
        tau: tau.clone(),
    };

    let mut result: Vec<Option<RmsRef>> = vec![None; ny];

    // ---- zero by structure / exact coherent cancellation (40 probes over the modes)
    {
        let nprobe = 40;
        let lo = (fmin / 10.0).ln();
        let hi = (fmax * 10.0).ln();
        let mut structural = vec![true; ny];
        let mut cancel = vec![true; ny];
        for i in 0..nprobe {
            let f = (lo + (hi - lo) * (i as f64 + 0.5) / nprobe as f64).exp();
            let (h, sc) = match r.response_rows_with_scale(f, &rows) {
                Ok(x) => x,
                Err(_) => continue,
            };
            let tot = setup.direct(f, &h);
            let g = road_psd(road, f);
            for o in 0..ny {
                let mut inc = 0.0;
                for j in 0..nr {
                    if h[(o, j)].norm() > 1e-13 * sc[(o, j)] {
                        structural[o] = false;
                    }
                    inc += h[(o, j)].norm_sqr();
                }
                if !(tot[o].abs() <= 1e-20 * g * inc) || inc == 0.0 {
                    if inc > 0.0 {
                        cancel[o] = false;
                    }
                }
            }
        }
        for o in 0..ny {
            if structural[o] || cancel[o] {
                result[o] = Some(RmsRef::Zero);
            }
        }
    }

    // ---- low-frequency structure: static gains
    let mut static_nonzero = vec![false; ny];
    {
        let (h0, sc0) = match r.response_rows_with_scale(0.0, &rows) {
            Ok(x) => x,
            Err(e) => return vec![RmsRef::Infinite(format!("K singular: {e}")); ny],
        };
        let h0e = r.static_gain().expect("K singular");
        // groups of inputs that are fully coherent at f → 0
        let mut grp: Vec<Vec<usize>> = Vec::new();
        match road.coherence {
            Coherence::Independent => grp = (0..nr).map(|j| vec![j]).collect(),
            Coherence::TracksIndependent => {
                for side in [true, false] {
                    let g: Vec<usize> = (0..nr).filter(|&j| left[j] == side).collect();
                    if !g.is_empty() {
                        grp.push(g);
                    }
                }
            }
            _ => grp.push((0..nr).collect()),
        }
        for o in 0..ny {
            let _ = &h0;
            for g in &grp {
                let s: f64 = g.iter().map(|&j| h0e[(rows[o], j)]).sum();
                let b: f64 = g.iter().map(|&j| sc0[(o, j)]).sum();
                if s.abs() > 1e-9 * b {
                    static_nonzero[o] = true;
                }
            }
            if result[o].is_none() && static_nonzero[o] && w >= 1.0 {
                result[o] = Some(RmsRef::Infinite(format!(
                    "responds to a static offset (H(0) ≠ 0 on a road with w = {w} ≥ 1)"
                )));
            }
        }
    }

    // ---- high-frequency structure
    let mut a_struct: Vec<Option<f64>> = vec![None; ny];
    {
        let coeffs = r.high_freq_coeffs();
        // groups of inputs coherent at f → ∞ (isotropic ρ → 0)
        let mut grp: Vec<Vec<usize>> = Vec::new();
        for j in 0..nr {
            let found = grp.iter_mut().find(|g| {
                let k = g[0];
                match road.coherence {
                    Coherence::Independent => false,
                    Coherence::Full => same_x(j, k),
                    _ => same_x(j, k) && left[j] == left[k],
                }
            });
            match found {
                Some(g) => g.push(j),
                None => grp.push(vec![j]),
            }
        }
        for o in 0..ny {
            for (pi, (y, b)) in coeffs.iter().enumerate() {
                let p = 1 - pi as i32;
                let nonzero = grp.iter().any(|g| {
                    let s: f64 = g.iter().map(|&j| y[(rows[o], j)]).sum();
                    let bb: f64 = g.iter().map(|&j| b[(rows[o], j)]).sum();
                    s.abs() > 1e-10 * bb
                });
                if nonzero {
                    a_struct[o] = Some(2.0 * p as f64 - w);
                    break;
                }
            }
            if let Some(a) = a_struct[o] {
                if result[o].is_none() && a >= -1.0 {
                    result[o] = Some(RmsRef::Infinite(format!(
                        "|H|²·G decays only as f^{a} at high frequency (direct feedthrough): infinite variance"
                    )));
                }
            }
        }
    }

    let active: Vec<usize> = (0..ny).filter(|&o| result[o].is_none()).collect();
    if active.is_empty() {
        return result.into_iter().map(|x| x.unwrap()).collect();
    }
    // restrict the integrand to the outputs still open
    let sub = Setup {
        r,
        road: *road,
        rows: active.iter().map(|&o| rows[o]).collect(),
        nr,
        xgroups: setup.xgroups.clone(),
        groups: setup.groups.clone(),
        left: left.clone(),
        y: ys.clone(),
        tau: tau.clone(),
    };
    let na = active.len();

    // ---- range
    let mut f_lo = 1e-7 * fmin;
    if max_dt > 0.0 {
        f_lo = f_lo.min(1e-4 / max_dt);
    }
    if iso && bmax > 0.0 {
        f_lo = f_lo.min(1e-4 * v / (2.0 * std::f64::consts::PI * bmax));
    }
    let mut f_hi = 1e6 * fmax;
    if iso && bmin.is_finite() {
        f_hi = f_hi.max(1e4 * v / (2.0 * std::f64::consts::PI * bmin));
    }
    let _ = min_dt;

    // ---- breakpoints
    let mut bp = Vec::new();
    let mut f = f_lo;
    while f < f_hi {
        bp.push(f);
        f *= 2.0;
    }
    bp.push(f_hi);
    for p in &poles {
        if p.im < 0.0 {
            continue;
        }
        let fp = p.norm() / (2.0 * std::f64::consts::PI);
        let z = -p.re / p.norm();
        bp.push(fp);
        if p.im > 0.0 && z < 0.5 {
            for k in [1.0, 3.0] {
                bp.push(fp * (1.0 + k * z));
                bp.push(fp * (1.0 - k * z));
            }
        }
    }
    bp.retain(|&x| x >= f_lo && x <= f_hi);
    bp.sort_by(|a, b| a.partial_cmp(b).unwrap());
    let mut pts: Vec<f64> = Vec::new();
    for x in bp {
        if pts.last().map_or(true, |&l| x > l * (1.0 + 1e-9)) {
            pts.push(x);
        }
    }
    let gl = gl16();
    let mut panels: Vec<Panel> = Vec::new();
    let mut evals = 0usize;
    for win in pts.windows(2) {
        match eval_panel(&sub, &gl, win[0], win[1]) {
            Ok(p) => panels.push(p),
            Err(e) => return vec![RmsRef::Infinite(format!("frequency response failed: {e}")); ny],
        }
        evals += NL;
    }

    // ---- tails
    struct Tails {
        lo: Vec<f64>,
        lo_err: Vec<f64>,
        hi: Vec<f64>,
        hi_err: Vec<f64>,
        infinite: Vec<Option<String>>,
    }
    let tails = {
        let mut t = Tails {
            lo: vec![0.0; na],
            lo_err: vec![0.0; na],
            hi: vec![0.0; na],
            hi_err: vec![0.0; na],
            infinite: vec![None; na],
        };
        let evd = |f: f64| sub.r.response_rows(f, &sub.rows).map(|h| sub.direct(f, &h));
        let evs = |f: f64| sub.r.response_rows(f, &sub.rows).map(|h| sub.split(f, &h));
        let s1 = evd(f_lo).expect("eval");
        let s2 = evd(f_lo / 2.0).expect("eval");
        let s3 = evd(f_lo / 4.0).expect("eval");
        let (n1, o1) = evs(f_hi).expect("eval");
        let (n2, _) = evs(f_hi / 2.0).expect("eval");
        evals += 5;
        let snap = |p: f64, cands: &[f64]| -> f64 {
            let mut best = p;
            let mut bd = 0.1;
            for &c in cands {
                if (c - p).abs() < bd {
                    bd = (c - p).abs();
                    best = c;
                }
            }
            best
        };
        for (ai, &o) in active.iter().enumerate() {
            // low end: S ≈ f^a (α + β ln f) (the log term comes from the
            // isotropic coherence, 1 − ρ ~ x² ln x)
            if s1[ai] > 0.0 && s2[ai] > 0.0 {
                let pnum = (s1[ai] / s2[ai]).ln() / 2f64.ln();
                let a = if static_nonzero[o] {
                    -w
                } else {
                    snap(pnum, &[2.0 - w, 4.0 - w, 6.0 - w])
                };
                if a <= -1.0 + 1e-9 {
                    t.infinite[ai] = Some(format!("|H|²·G ~ f^{a} as f → 0: infinite variance"));
                } else {
                    let (l1, l2) = (f_lo.ln(), (f_lo / 2.0).ln());
                    let (y1, y2) = (s1[ai] / f_lo.powf(a), s2[ai] / (f_lo / 2.0).powf(a));
                    let beta = (y1 - y2) / (l1 - l2);
                    let alpha = y1 - beta * l1;
                    let tail =
                        f_lo.powf(a + 1.0) / (a + 1.0) * (alpha + beta * l1 - beta / (a + 1.0));
                    let pred = (f_lo / 4.0).powf(a) * (alpha + beta * (f_lo / 4.0).ln());
                    if tail.is_finite() && pred.is_finite() {
                        t.lo[ai] = tail;
                        // model error from the third point, but never more than a
                        // crude bound of the whole tail (noise-level data)
                        let crude = tail.abs() + s1[ai].abs() * f_lo / (a + 1.0);
                        let model = if s3[ai] > 0.0 {
                            tail.abs() * (pred - s3[ai]).abs() / s3[ai]
                        } else {
                            crude
                        };
                        t.lo_err[ai] = model.min(crude) + 1e-12 * tail.abs();
                    } else {
                        // noise-level data: bound the tail instead
                        t.lo[ai] = 0.0;
                        t.lo_err[ai] = s1[ai].abs() * f_lo;
                    }
                }
            }
            // high end (non-oscillating part)
            if n1[ai] > 0.0 && n2[ai] > 0.0 {
                let pnum = (n1[ai] / n2[ai]).ln() / 2f64.ln();
                let a = match a_struct[o] {
                    Some(a) if (a - pnum).abs() < 0.05 => a,
                    _ => pnum,
                };
                if a >= -1.0 {
                    t.infinite[ai] = Some(format!("|H|²·G ~ f^{a} as f → ∞: infinite variance"));
                } else {
                    t.hi[ai] = n1[ai] * f_hi / (-a - 1.0);
                    t.hi_err[ai] = t.hi[ai].abs() * ((pnum - a).abs() / (-a - 1.0) + 1e-12);
                }
                // oscillating groups: leading integration-by-parts term
                let ng = sub.groups.len();
                for (gi, (dt, _)) in sub.groups.iter().enumerate() {
                    let beta = 2.0 * std::f64::consts::PI * dt;
                    let amp = o1[ai * ng + gi];
                    let ph = C64::from_polar(1.0, -beta * f_hi);
                    let term = amp * ph / C64::new(0.0, beta);
                    t.hi[ai] += 2.0 * term.re;
                    t.hi_err[ai] += 2.0 * amp.norm() * (a.abs() + 1.0) / (f_hi * beta * beta);
                }
            }
        }
        t
    };
    for (ai, &o) in active.iter().enumerate() {
        if let Some(msg) = &tails.infinite[ai] {
            result[o] = Some(RmsRef::Infinite(msg.clone()));
        }
    }

    // ---- adaptive refinement
    let tol = opts.rel_tol;
    let mut stuck_err = vec![0.0; na];
    loop {
        let mut vsum = vec![0.0; na];
        let mut esum = vec![0.0; na];
        for p in &panels {
            for i in 0..na {
                vsum[i] += p.val[i];
                esum[i] += p.err[i];
            }
        }
        for i in 0..na {
            vsum[i] += tails.lo[i] + tails.hi[i];
            esum[i] += tails.lo_err[i] + tails.hi_err[i] + stuck_err[i];
        }
        // refinement only reduces the panels' error: if the tails' error alone
        // exceeds the budget, refine the panels to a tenth of it and stop there
        let viol: Vec<usize> = (0..na)
            .filter(|&i| {
                let tail_err = tails.lo_err[i] + tails.hi_err[i] + stuck_err[i];
                let budget = (tol * vsum[i].abs() - tail_err).max(0.1 * tol * vsum[i].abs());
                result[active[i]].is_none() && esum[i] - tail_err > budget
            })
            .collect();
        let top_score = panels
            .iter()
            .map(|p| {
                viol.iter()
                    .map(|&i| p.err[i] / (tol * vsum[i].abs()).max(1e-300))
                    .fold(0.0, f64::max)
            })
            .fold(0.0, f64::max);
        if viol.is_empty() || evals >= opts.max_evals || !(top_score > 0.0) {
            for (i, &o) in active.iter().enumerate() {
                if result[o].is_some() {
                    continue;
                }
                let var = vsum[i];
                if var > 0.0 {
                    result[o] = Some(RmsRef::Finite {
                        value: var.sqrt(),
                        rel_err_estimate: 0.5 * esum[i] / var,
                    });
                } else {
                    result[o] = Some(RmsRef::Finite {
                        value: 0.0,
                        rel_err_estimate: f64::INFINITY,
                    });
                }
            }
            break;
        }
        let mut scored: Vec<(f64, usize)> = panels
            .iter()
            .enumerate()
            .map(|(pi, p)| {
                let s = viol
                    .iter()
                    .map(|&i| p.err[i] / (tol * vsum[i].abs()).max(1e-300))
                    .fold(0.0, f64::max);
                (s, pi)
            })
            .collect();
        scored.sort_by(|a, b| b.0.partial_cmp(&a.0).unwrap());
        let top = scored[0].0;
        let mut chosen: Vec<usize> = scored
            .iter()
            .take_while(|(s, _)| *s >= 0.1 * top)
            .take(64)
            .map(|x| x.1)
            .collect();
        chosen.sort_unstable_by(|a, b| b.cmp(a));
        let mut newp = Vec::new();
        for pi in chosen {
            let p = panels.swap_remove(pi);
            let m = (p.a * p.b).sqrt();
            if !(m > p.a && m < p.b) {
                // cannot split further: keep it, its error moves to the budget
                let mut p = p;
                for i in 0..na {
                    stuck_err[i] += p.err[i];
                    p.err[i] = 0.0;
                }
                newp.push(p);
                continue;
            }
            for (a, b) in [(p.a, m), (m, p.b)] {
                match eval_panel(&sub, &gl, a, b) {
                    Ok(q) => newp.push(q),
                    Err(e) => {
                        return vec![
                            RmsRef::Infinite(format!("frequency response failed: {e}"));
                            ny
                        ]
                    }
                }
                evals += NL;
            }
        }
        panels.extend(newp);
    }
    result.into_iter().map(|x| x.unwrap()).collect()
}
