//! Adaptive Gauss–Kronrod (7–15) quadrature of vector-valued integrands over [0, ∞), via
//! f = f_c·t/(1 − t). Used for spectral RMS; the error estimate is QUADPACK's |K15 − G7|.

use crate::error::{Error, Result};

// QUADPACK's published digits, kept as printed (the compiler rounds them to f64).

#[allow(clippy::excessive_precision)]
const XGK: [f64; 8] = [
    0.991455371120812639206854697526329,
    0.949107912342758524526189684047851,
    0.864864423359769072789712788640926,
    0.741531185599394439863864773280788,
    0.586087235467691130294144845693013,
    0.405845151377397166906606412076961,
    0.207784955007898467600689403773245,
    0.0,
];
#[allow(clippy::excessive_precision)]
const WGK: [f64; 8] = [
    0.022935322010529224963732008058970,
    0.063092092629978553290700663189204,
    0.104790010322250183839876322541518,
    0.140653259715525918745189590510238,
    0.169004726639267902826583426598550,
    0.190350578064785409913256402421014,
    0.204432940075298892414161999234649,
    0.209482141084727828012999174891714,
];
/// Gauss weights for the nodes XGK[1], XGK[3], XGK[5], XGK[7].
#[allow(clippy::excessive_precision)]
const WG: [f64; 4] = [
    0.129484966168869693270611432679082,
    0.279705391489276667901467771423780,
    0.381830050505118944950369775488975,
    0.417959183673469387755102040816327,
];

/// Result of an integration: values and estimated absolute errors, per component.
#[derive(Debug, Clone)]
pub struct Quadrature {
    /// The integral of each component.
    pub values: Vec<f64>,
    /// Its estimated absolute error.
    pub abs_errors: Vec<f64>,
    /// Integrand evaluations used.
    pub evaluations: usize,
    /// Per component: its error estimate met the tolerance. Only [`integrate_log_partial`]
    /// returns with a component false; the other routines fail instead.
    pub converged: Vec<bool>,
}

/// ∫_0^∞ g(f) df for a vector integrand evaluated on batches of frequencies
/// (`g(&fs)` returns `[component][k]`), refined until every component's error estimate is
/// ≤ `rel_tol`·|value| (components that integrate to 0 need ≤ 1e-300).
pub fn integrate_half_line<G>(
    g: G,
    n_components: usize,
    f_scale: f64,
    rel_tol: f64,
) -> Result<Quadrature>
where
    G: Fn(&[f64]) -> Result<Vec<Vec<f64>>>,
{
    integrate_from(g, n_components, 0.0, f_scale, rel_tol)
}

/// ∫_lower^∞ g(f) df, as [`integrate_half_line`] with f = lower + f_scale·t/(1 − t). A
/// non-finite integrand value is an error naming the frequency, never a non-finite result.
pub fn integrate_from<G>(
    g: G,
    n_components: usize,
    lower: f64,
    f_scale: f64,
    rel_tol: f64,
) -> Result<Quadrature>
where
    G: Fn(&[f64]) -> Result<Vec<Vec<f64>>>,
{
    let map = |t: f64| {
        (
            lower + f_scale * t / (1.0 - t),
            f_scale / ((1.0 - t) * (1.0 - t)),
        )
    };
    adaptive(g, n_components, map, (0.0, 1.0), rel_tol, false)
}

/// ∫_lower^upper g(f) df in the variable u = ln f (power laws are smooth in it, so a band of
/// many decades costs a few panels per decade). `0 < lower < upper`. When the evaluation
/// budget runs out it returns what it has, the components that met the tolerance marked in
/// [`Quadrature::converged`] (one output whose integrand oscillates over many decades must not
/// cost the others their numbers).
pub fn integrate_log_partial<G>(
    g: G,
    n_components: usize,
    lower: f64,
    upper: f64,
    rel_tol: f64,
) -> Result<Quadrature>
where
    G: Fn(&[f64]) -> Result<Vec<Vec<f64>>>,
{
    let map = |u: f64| {
        let f = u.exp();
        (f, f)
    };
    adaptive(
        g,
        n_components,
        map,
        (lower.ln(), upper.ln()),
        rel_tol,
        true,
    )
}

/// Adaptive Gauss–Kronrod over `t ∈ [t0, t1]` of g(map(t).0)·map(t).1.
fn adaptive<G, M>(
    g: G,
    n_components: usize,
    map: M,
    (t0, t1): (f64, f64),
    rel_tol: f64,
    partial: bool,
) -> Result<Quadrature>
where
    G: Fn(&[f64]) -> Result<Vec<Vec<f64>>>,
    M: Fn(f64) -> (f64, f64),
{
    let g = |fs: &[f64]| -> Result<Vec<Vec<f64>>> {
        if let Some(f) = fs.iter().find(|f| !f.is_finite()) {
            return Err(Error::Numerical(format!(
                "spectral integration reached f = {f}: the integrand's tail is too slow for the tolerance"
            )));
        }
        let v = g(fs)?;
        for row in &v {
            if let Some(k) = row.iter().position(|x| !x.is_finite()) {
                return Err(Error::Numerical(format!(
                    "the spectral integrand is not finite at {:.3e} Hz",
                    fs[k]
                )));
            }
        }
        Ok(v)
    };
    // Each panel's 15 Kronrod nodes in t; the panels of one round are evaluated in one batch.
    let nodes = |a: f64, b: f64| -> [f64; 15] {
        let (c, h) = (0.5 * (a + b), 0.5 * (b - a));
        let mut ts = [c; 15];
        for (i, &x) in XGK[..7].iter().enumerate() {
            ts[2 * i] = c - h * x;
            ts[2 * i + 1] = c + h * x;
        }
        ts
    };
    let panels_of = |spans: &[(f64, f64)]| -> Result<Vec<Panel>> {
        let mut fs = Vec::with_capacity(15 * spans.len());
        let mut jac = Vec::with_capacity(15 * spans.len());
        for &(a, b) in spans {
            for t in nodes(a, b) {
                let (f, j) = map(t);
                fs.push(f);
                jac.push(j);
            }
        }
        let vals = g(&fs)?;
        Ok(spans
            .iter()
            .enumerate()
            .map(|(p, &(a, b))| {
                let h = 0.5 * (b - a);
                let mut v = vec![0.0; n_components];
                let mut e = vec![0.0; n_components];
                for (comp, row) in vals.iter().enumerate() {
                    let (row, jac) = (&row[15 * p..15 * p + 15], &jac[15 * p..15 * p + 15]);
                    let (mut k15, mut g7) = (0.0, 0.0);
                    for i in 0..7 {
                        let pair = row[2 * i] * jac[2 * i] + row[2 * i + 1] * jac[2 * i + 1];
                        k15 += WGK[i] * pair;
                        if i % 2 == 1 {
                            g7 += WG[i / 2] * pair;
                        }
                    }
                    k15 += WGK[7] * row[14] * jac[14];
                    g7 += WG[3] * row[14] * jac[14];
                    v[comp] = k15 * h;
                    e[comp] = ((k15 - g7) * h).abs();
                }
                Panel { a, b, v, e }
            })
            .collect())
    };
    // Start from 8 panels; t = 1 (f = ∞) is never evaluated (Kronrod nodes are interior).
    let step = (t1 - t0) / 8.0;
    let start: Vec<(f64, f64)> = (0..8)
        .map(|i| (t0 + i as f64 * step, t0 + (i + 1) as f64 * step))
        .collect();
    let mut panels = panels_of(&start)?;
    let mut evaluations = 8 * 15;
    loop {
        let total: Vec<f64> = (0..n_components)
            .map(|c| panels.iter().map(|p| p.v[c]).sum())
            .collect();
        let error: Vec<f64> = (0..n_components)
            .map(|c| panels.iter().map(|p| p.e[c]).sum())
            .collect();
        let allowed: Vec<f64> = (0..n_components)
            .map(|c| (rel_tol * total[c].abs()).max(1e-300))
            .collect();
        let ratio: Vec<f64> = (0..n_components).map(|c| error[c] / allowed[c]).collect();
        let worst = ratio.iter().copied().fold(0.0, f64::max);
        if worst <= 1.0 || (partial && evaluations > 200_000) {
            return Ok(Quadrature {
                values: total,
                abs_errors: error,
                evaluations,
                converged: ratio.iter().map(|r| *r <= 1.0).collect(),
            });
        }
        if evaluations > 200_000 {
            return Err(Error::Numerical(format!(
                "spectral integration did not reach relative tolerance {rel_tol:e} in {evaluations} evaluations (worst ratio {worst:.2e})"
            )));
        }
        // Split the panels with the largest error relative to their component's tolerance:
        // every panel within 1/8 of the worst score, at most 64 a round (one at a time cost
        // O(panels × outputs) per split, seconds on a model with many outputs that do not settle).
        let scores: Vec<f64> = panels
            .iter()
            .map(|p| {
                (0..n_components)
                    .map(|c| p.e[c] / allowed[c])
                    .fold(0.0, f64::max)
            })
            .collect();
        let top = scores.iter().copied().fold(0.0, f64::max);
        let mut chosen: Vec<usize> = (0..panels.len())
            .filter(|&i| scores[i] >= top / 8.0)
            .collect();
        chosen.sort_by(|&i, &j| scores[j].total_cmp(&scores[i]));
        chosen.truncate(64);
        chosen.sort_unstable_by(|a, b| b.cmp(a));
        let mut spans = Vec::with_capacity(2 * chosen.len());
        for k in chosen {
            let Panel { a, b, .. } = panels.swap_remove(k);
            let m = 0.5 * (a + b);
            spans.push((a, m));
            spans.push((m, b));
        }
        evaluations += 15 * spans.len();
        panels.extend(panels_of(&spans)?);
    }
}

/// One Gauss–Kronrod panel [a, b] of the mapped variable: its K15 values and |K15 − G7| errors.
struct Panel {
    a: f64,
    b: f64,
    v: Vec<f64>,
    e: Vec<f64>,
}
