//! The modified Bouc–Wen model of a magnetorheological damper (Spencer, Dyke, Sain & Carlson
//! 1997, "Phenomenological model of a magnetorheological damper", J. Eng. Mech. 123(3) 230–238),
//! with its published parameter set, and Dyke's clipped-optimal command rule. Where the damper
//! sits and what it is asked to do lives in `time::controlled`.

use serde::Serialize;

/// Parameters in SI units (Spencer et al. give them in N, cm, V: e.g. c0a = 21.0 N s/cm is
/// 2100 N s/m here). The accumulator preload k1·x0 is left out: it is balanced by the static
/// equilibrium our displacements are measured from.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BoucWen {
    /// Viscous damping above the accumulator at 0 V, N s/m (c0 = c0a + c0b u).
    pub c0a: f64,
    /// Its growth with voltage, N s/(m V).
    pub c0b: f64,
    /// Stiffness in parallel with c0, N/m.
    pub k0: f64,
    /// The low-velocity damping at 0 V, N s/m (c1 = c1a + c1b u).
    pub c1a: f64,
    /// Its growth with voltage, N s/(m V).
    pub c1b: f64,
    /// The accumulator stiffness, N/m.
    pub k1: f64,
    /// The hysteretic gain at 0 V, N/m (α = α_a + α_b u).
    pub alpha_a: f64,
    /// Its growth with voltage, N/(m V).
    pub alpha_b: f64,
    /// Bouc–Wen γ, 1/m².
    pub gamma: f64,
    /// Bouc–Wen β, 1/m².
    pub beta: f64,
    /// Bouc–Wen A (dimensionless).
    pub a: f64,
    /// Bouc–Wen exponent n.
    pub n: f64,
    /// First-order lag of the current driver, 1/s: u' = −η (u − v).
    pub eta: f64,
    /// Largest command voltage, V.
    pub v_max: f64,
}

impl BoucWen {
    /// Spencer et al. 1997, Table 1 (the values every later MR-damper paper starts from).
    pub const SPENCER_1997: BoucWen = BoucWen {
        c0a: 2100.0,
        c0b: 350.0,
        k0: 4690.0,
        c1a: 28_300.0,
        c1b: 295.0,
        k1: 500.0,
        alpha_a: 14_000.0,
        alpha_b: 69_500.0,
        gamma: 3.63e6,
        beta: 3.63e6,
        a: 301.0,
        n: 2.0,
        eta: 190.0,
        v_max: 2.25,
    };

    /// The damper's internal state rates and its force for stroke x (m), stroke rate xd (m/s)
    /// and internal state `[y, z, u]` (m, m, V). The force is Spencer's F: the force that
    /// resists the stroke, so the damper pushes on the moving end with −F.
    #[inline(always)]
    pub fn evaluate(&self, x: f64, xd: f64, state: &[f64; 3], command_v: f64) -> ([f64; 3], f64) {
        self.rates(&self.point(x, xd, state), x, state, command_v)
    }

    /// [`BoucWen::evaluate`] and [`BoucWen::internal_diagonal`] at the same arguments from one
    /// evaluation of the damper's state (the W-method asks for both at each step's end).
    #[inline(always)]
    pub fn evaluate_with_diagonal(
        &self,
        x: f64,
        xd: f64,
        state: &[f64; 3],
        command_v: f64,
    ) -> ([f64; 3], f64, [f64; 3]) {
        let p = self.point(x, xd, state);
        let (rates, force) = self.rates(&p, x, state, command_v);
        (rates, force, self.diagonal(&p, state[1]))
    }

    #[inline(always)]
    fn rates(&self, p: &Point, x: f64, state: &[f64; 3], command_v: f64) -> ([f64; 3], f64) {
        let (z, u) = (state[1], state[2]);
        let zd = -self.gamma * p.rel.abs() * z * p.zn1 - self.beta * p.rel * p.zn + self.a * p.rel;
        let ud = -self.eta * (u - command_v);
        let force = p.c1 * p.yd + self.k1 * x;
        ([p.yd, zd, ud], force)
    }

    /// What [`BoucWen::evaluate`] and [`BoucWen::internal_diagonal`] both start from.
    #[inline(always)]
    fn point(&self, x: f64, xd: f64, state: &[f64; 3]) -> Point {
        let [y, z, u] = *state;
        let alpha = self.alpha_a + self.alpha_b * u;
        let c0 = self.c0a + self.c0b * u;
        let c1 = self.c1a + self.c1b * u;
        let yd = (alpha * z + c0 * xd + self.k0 * (x - y)) / (c0 + c1);
        let za = z.abs();
        // n = 2 is the published value; powi keeps that case exact and fast.
        let (zn1, zn) = if self.n == 2.0 {
            (za, za * za)
        } else {
            (za.powf(self.n - 1.0), za.powf(self.n))
        };
        Point {
            alpha,
            c0,
            c1,
            yd,
            rel: xd - yd,
            za,
            zn1,
            zn,
        }
    }

    /// The diagonal of the internal state's Jacobian, [∂ẏ/∂y, ∂ż/∂z, ∂u̇/∂u], at the same
    /// arguments as [`BoucWen::evaluate`]: ∂ż/∂z holds the stiffness (≈ −2(γ+β)|ẋ − ẏ||z| once z
    /// saturates, 10⁴ s⁻¹ and more on a rough road), including z's pull on ẏ.
    pub fn internal_diagonal(&self, x: f64, xd: f64, state: &[f64; 3]) -> [f64; 3] {
        self.diagonal(&self.point(x, xd, state), state[1])
    }

    #[inline(always)]
    fn diagonal(&self, p: &Point, z: f64) -> [f64; 3] {
        let Point {
            alpha,
            c0,
            c1,
            rel,
            za,
            zn1,
            zn,
            ..
        } = *p;
        // d|z|^(n−1)/d|z|
        let dzn1 = if self.n == 2.0 {
            1.0
        } else {
            (self.n - 1.0) * za.powf(self.n - 2.0)
        };
        // ż = −γ|r| z|z|^(n−1) − β r |z|^n + A r, r = ẋ − ẏ(z)
        let dzd_dz_direct = -self.gamma * rel.abs() * (zn1 + za * dzn1)
            - self.beta * rel * self.n * zn1 * z.signum();
        let dzd_drel = -self.gamma * rel.signum() * z * zn1 - self.beta * zn + self.a;
        let drel_dz = -alpha / (c0 + c1);
        [
            -self.k0 / (c0 + c1),
            dzd_dz_direct + dzd_drel * drel_dz,
            -self.eta,
        ]
    }

    /// Dyke's clipped-optimal rule: full voltage when the damper should push harder in the
    /// direction it already pushes, none otherwise (which also gives 0 V whenever the desired
    /// force would have to add energy). Forces in Spencer's resisting sign.
    pub fn clipped_optimal(&self, desired: f64, measured: f64) -> f64 {
        if (desired - measured) * measured > 0.0 {
            self.v_max
        } else {
            0.0
        }
    }
}

/// The damping, the internal rate ẏ and the powers of |z| at one state.
#[derive(Clone, Copy)]
struct Point {
    alpha: f64,
    c0: f64,
    c1: f64,
    yd: f64,
    rel: f64,
    za: f64,
    zn1: f64,
    zn: f64,
}
