//! The semi-decoupled MR half car's right-hand side in fixed-size arrays (8 plant states, 2 roads,
//! 2 dampers): the Bouc–Wen state holds Dormand–Prince at its stability limit, ~10 steps per
//! millisecond, so this function is nearly all of an MR run. It computes exactly what the
//! general `ControlledVehicle::rhs` does (tested against it); the rest of the loop is in
//! `time::controlled`.

use crate::time::mr_damper::BoucWen;
use crate::time::road::RoadSignal;

const NP: usize = 8;

/// One damper's sensors: stroke = c_disp·x + d_disp·u − u_road, stroke rate likewise.
#[derive(Debug, Clone)]
struct Damper {
    c_disp: [f64; NP],
    d_disp: [f64; 2],
    c_vel: [f64; NP],
    d_vel: [f64; 2],
    road: usize,
    /// The plant's column for this damper's force.
    b_force: [f64; NP],
}

/// The MR half car's x' = f(t, x, held).
#[derive(Debug, Clone)]
pub(super) struct MrKernel {
    /// A by columns.
    a: [[f64; NP]; NP],
    /// The road inputs' columns of B.
    b_road: [[f64; NP]; 2],
    dampers: [Damper; 2],
    model: BoucWen,
}

impl MrKernel {
    /// From the general loop's pieces: A and B row-major (`np` = 8 states, `nu` = 2 roads + 2
    /// forces), each damper's (wheel displacement, wheel velocity) sensors as (c, d) rows and
    /// its road input. `None` for any other shape (the general path serves it).
    #[allow(clippy::type_complexity)]
    pub(super) fn new(
        a: &[f64],
        b: &[f64],
        (np, nu): (usize, usize),
        sensors: &[((&[f64], &[f64]), (&[f64], &[f64]), usize)],
        model: BoucWen,
    ) -> Option<MrKernel> {
        if np != NP || nu != 4 || sensors.len() != 2 {
            return None;
        }
        let damper = |k: usize| -> Option<Damper> {
            let ((cd, dd), (cv, dv), road) = sensors[k];
            if cd.len() != NP || cv.len() != NP || dd.len() != 2 || dv.len() != 2 || road > 1 {
                return None;
            }
            Some(Damper {
                c_disp: cd.try_into().ok()?,
                d_disp: dd.try_into().ok()?,
                c_vel: cv.try_into().ok()?,
                d_vel: dv.try_into().ok()?,
                road,
                b_force: std::array::from_fn(|i| b[i * nu + 2 + k]),
            })
        };
        Some(MrKernel {
            a: std::array::from_fn(|j| std::array::from_fn(|i| a[i * np + j])),
            b_road: std::array::from_fn(|j| std::array::from_fn(|i| b[i * nu + j])),
            dampers: [damper(0)?, damper(1)?],
            model,
        })
    }

    /// x' into `dx` (8 plant rates, then y', z', u' of each damper).
    #[inline(always)]
    pub(super) fn rhs(
        &self,
        roads: &[RoadSignal],
        t: f64,
        x: &[f64],
        held: &[f64],
        dx: &mut [f64],
    ) {
        self.rhs_and_diagonal(roads, t, x, held, dx, None);
    }

    /// [`MrKernel::rhs`], and the stiff diagonal ([`MrKernel::stiff_diagonal`]) into `diag` if
    /// given, from one reading of the roads and the dampers.
    #[inline(always)]
    pub(super) fn rhs_and_diagonal(
        &self,
        roads: &[RoadSignal],
        t: f64,
        x: &[f64],
        held: &[f64],
        dx: &mut [f64],
        mut diag: Option<&mut [f64]>,
    ) {
        let (mut u, mut rate) = ([0.0; 2], [0.0; 2]);
        for (j, r) in roads.iter().take(2).enumerate() {
            (u[j], rate[j]) = r.value_rate(t);
        }
        let xp: [f64; NP] = std::array::from_fn(|i| x[i]);
        let dot = |c: &[f64; NP], d: &[f64; 2]| {
            let mut s = [0.0; 4];
            for i in 0..NP / 4 {
                for l in 0..4 {
                    s[l] += c[4 * i + l] * xp[4 * i + l];
                }
            }
            (s[0] + s[2]) + (s[1] + s[3]) + d[0] * u[0] + d[1] * u[1]
        };
        let mut acc = [0.0; NP];
        for (col, xj) in self.a.iter().zip(&xp) {
            for (a, c) in acc.iter_mut().zip(col) {
                *a += c * xj;
            }
        }
        for (col, uj) in self.b_road.iter().zip(&u) {
            for (a, c) in acc.iter_mut().zip(col) {
                *a += c * uj;
            }
        }
        for (k, d) in self.dampers.iter().enumerate() {
            let stroke = dot(&d.c_disp, &d.d_disp) - u[d.road];
            let stroke_rate = dot(&d.c_vel, &d.d_vel) - rate[d.road];
            let s = NP + 3 * k;
            let state = [x[s], x[s + 1], x[s + 2]];
            let (rates, f_resist) = match diag.as_deref_mut() {
                None => self.model.evaluate(stroke, stroke_rate, &state, held[k]),
                Some(d) => {
                    let (rates, f_resist, dd) =
                        self.model
                            .evaluate_with_diagonal(stroke, stroke_rate, &state, held[k]);
                    d[s..s + 3].copy_from_slice(&dd);
                    (rates, f_resist)
                }
            };
            dx[s..s + 3].copy_from_slice(&rates);
            for (a, c) in acc.iter_mut().zip(&d.b_force) {
                *a -= c * f_resist;
            }
        }
        dx[..NP].copy_from_slice(&acc);
        if let Some(d) = diag {
            d[..NP].fill(0.0);
        }
    }

    /// The dampers' internal-state Jacobian diagonal (0 for the plant), for the Rosenbrock-W
    /// scheme.
    pub(super) fn stiff_diagonal(&self, roads: &[RoadSignal], t: f64, x: &[f64], d: &mut [f64]) {
        let (mut u, mut rate) = ([0.0; 2], [0.0; 2]);
        for (j, r) in roads.iter().take(2).enumerate() {
            (u[j], rate[j]) = r.value_rate(t);
        }
        let xp: [f64; NP] = std::array::from_fn(|i| x[i]);
        let dot = |c: &[f64; NP], e: &[f64; 2]| {
            c.iter().zip(&xp).map(|(a, b)| a * b).sum::<f64>() + e[0] * u[0] + e[1] * u[1]
        };
        d[..NP].fill(0.0);
        for (k, dm) in self.dampers.iter().enumerate() {
            let stroke = dot(&dm.c_disp, &dm.d_disp) - u[dm.road];
            let stroke_rate = dot(&dm.c_vel, &dm.d_vel) - rate[dm.road];
            let s = NP + 3 * k;
            let diag =
                self.model
                    .internal_diagonal(stroke, stroke_rate, &[x[s], x[s + 1], x[s + 2]]);
            d[s..s + 3].copy_from_slice(&diag);
        }
    }
}
