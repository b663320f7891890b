//! ISO 8608 random road profiles in the time domain: a set of spectral lines (amplitude, spatial
//! frequency, seeded phase) synthesised by inverse FFT (the default: exact line spectrum,
//! periodic, O(N log N)) or by the sum of cosines it replaced (kept as the reference), both read
//! through one cubic-Hermite table in space; and a second track with a stated left/right
//! coherence. The `--road` grammar lives in `time::road`, road spectra in `road`.

use std::f64::consts::{PI, TAU};
use std::sync::Arc;

use num_complex::Complex64;
use realfft::RealFftPlanner;

use crate::error::{Error, Result};
use crate::rng::SplitMix64;
pub use crate::road::Coherence;
use crate::road::{check_speed, RoadSpectrum};

/// ISO 8608's spatial band, cycles/m (wavelengths 90 m … 0.35 m).
pub const ISO8608_BAND_CYCLES_PER_M: (f64, f64) = (0.011, 2.83);

/// Node spacing of the FFT profile, m: 1/128 m keeps 2π n_max Δs = 0.139, so the Hermite
/// interpolation errs by ≤ (0.139)⁴/384 ≈ 1e-6 of the shortest wave's amplitude in value and
/// ≈ 1e-4 in slope (and far less for the long waves that carry the variance).
pub const FFT_NODE_SPACING_M: f64 = 1.0 / 128.0;

/// The most cosine terms (waves × profile nodes) a cosine-sum road may cost: about 20 s.
pub const MAX_COSINE_TERMS: f64 = 1e10;

/// The shortest FFT realisation: 2^16 nodes = 512 m, so the 90 m waves repeat over 5 times and
/// the lowest line (k/L at k = 6) sits inside the band. Longer runs double it as needed.
const MIN_FFT_NODES: usize = 1 << 16;

/// How the profile is made from its spectrum.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Synthesis {
    /// Lines at n_k = k/L (L the realisation's length), each with the variance ∫ G_d dn of its
    /// cell [n_k ± 1/2L] within the band, inverse FFT: the profile is periodic in L, its
    /// periodogram is that cell variance at every line, and its variance is ∫ G_d dn exactly.
    Fft,
    /// `waves` lines at the midpoints of equal bands, summed (Cebon 1999 §4); aperiodic.
    Cosines {
        /// How many cosines.
        waves: usize,
    },
}

/// `z(s) = Σ a_i cos(2π n_i s + φ_i)` (s along the road, m) with `a_i = √(2 G_d(n_i) Δn_i)`:
/// one-sided PSD G_d over the ISO band, phases uniform from SplitMix64(seed), amplitudes
/// deterministic. In time at speed v: x(t) = z(v t), x'(t) = v z'(v t).
#[derive(Debug, Clone, PartialEq)]
pub struct RandomProfile {
    /// ISO 8608 class.
    pub class: char,
    /// Its spectrum.
    pub spectrum: RoadSpectrum,
    /// Vehicle speed, m/s.
    pub speed_m_s: f64,
    /// The phases' seed.
    pub seed: u64,
    /// FFT or the sum of cosines.
    pub synthesis: Synthesis,
    amp_m: Vec<f64>,
    n_cycles_per_m: Vec<f64>,
    phase_rad: Vec<f64>,
    /// The second track of a two-track road: its phases are this seed's, spread for coherence.
    pub other_track: Option<(Coherence, f64)>,
    /// FFT synthesis: the realisation's node count (its lines sit at k/L, L = nodes × spacing).
    nodes: usize,
    table: Option<Arc<HermiteTable>>,
}

/// The cubic Hermite interpolant of z and dz/ds given on nodes s_k = k·step (see
/// [`FFT_NODE_SPACING_M`]), stored per interval as its polynomial in x = s/step − k: one
/// 32-byte read and a Horner evaluation per query, where the nodal form needed four scattered
/// reads and three times the arithmetic (this is the MR integrator's inner loop).
#[derive(Debug, Clone, PartialEq)]
struct HermiteTable {
    inv_step: f64,
    /// [c0, c1, c2, c3] of z = c0 + c1 x + c2 x² + c3 x³ on [s_k, s_k+1].
    coef: Vec<[f64; 4]>,
    /// The FFT profile repeats: s is read modulo the table's length.
    periodic: bool,
    /// The node count as a float, and its inverse.
    len: f64,
    inv_len: f64,
}

/// Tables longer than this are not built for the cosine synthesis (the direct sum is used
/// beyond): 128 MB of coefficients, 64 MB more while they are built.
const MAX_COSINE_TABLE_NODES: usize = 4_000_000;

impl RandomProfile {
    /// The reference synthesis: `waves` cosines at band midpoints (class `class`, w = 2).
    pub fn new(class: char, speed_m_s: f64, seed: u64, waves: usize) -> Result<Self> {
        Self::with_synthesis(
            RoadSpectrum::class(class)?,
            speed_m_s,
            seed,
            Synthesis::Cosines { waves },
        )
    }

    /// A profile of `spectrum` (any class and waviness) made by `synthesis`. The FFT profile's
    /// lines are drawn for 512 m; [`RandomProfile::tabulate`] realises the table, as long as the
    /// run needs (until then the profile is evaluated as the direct sum of its lines).
    pub fn with_synthesis(
        spectrum: RoadSpectrum,
        speed_m_s: f64,
        seed: u64,
        synthesis: Synthesis,
    ) -> Result<Self> {
        check_speed(speed_m_s)?;
        let mut p = RandomProfile {
            class: spectrum.class.unwrap_or('-'),
            spectrum,
            speed_m_s,
            seed,
            synthesis,
            amp_m: vec![],
            n_cycles_per_m: vec![],
            phase_rad: vec![],
            other_track: None,
            nodes: 0,
            table: None,
        };
        match synthesis {
            Synthesis::Cosines { waves } => {
                if !(16..=100_000).contains(&waves) {
                    return Err(Error::argument(
                        "waves",
                        waves,
                        "must be between 16 and 100000",
                    ));
                }
                let (n_lo, n_hi) = ISO8608_BAND_CYCLES_PER_M;
                let dn = (n_hi - n_lo) / waves as f64;
                let mut rng = SplitMix64::new(seed);
                for i in 0..waves {
                    let n = n_lo + (i as f64 + 0.5) * dn;
                    p.push_line(n, dn, TAU * rng.uniform());
                }
            }
            Synthesis::Fft => p.draw_fft_lines(MIN_FFT_NODES),
        }
        Ok(p)
    }

    fn push_line(&mut self, n: f64, dn: f64, phase: f64) {
        self.amp_m
            .push((2.0 * self.spectrum.spatial_psd(n) * dn).sqrt());
        self.n_cycles_per_m.push(n);
        self.phase_rad.push(phase);
    }

    /// The FFT profile's lines for `nodes` nodes: one at every k/L in the band, phases drawn
    /// in order of k.
    fn draw_fft_lines(&mut self, nodes: usize) {
        let length_m = nodes as f64 * FFT_NODE_SPACING_M;
        let dn = 1.0 / length_m;
        let (n_lo, n_hi) = ISO8608_BAND_CYCLES_PER_M;
        self.amp_m.clear();
        self.n_cycles_per_m.clear();
        self.phase_rad.clear();
        let mut rng = SplitMix64::new(self.seed);
        // Each line carries the variance of its cell [n − Δn/2, n + Δn/2] within the band
        // (the edge cells are partial), so Σ a²/2 is ∫ G_d dn over the band exactly; a line per
        // sampled G_d(n_k)Δn would miss up to a fifth of it at the 90 m end of a 512 m road.
        let k_lo = (n_lo * length_m - 0.5).ceil().max(1.0) as usize;
        let k_hi = (n_hi * length_m + 0.5).floor() as usize;
        // the top bin (Nyquist) must stay real: the band ends far below it anyway
        for k in k_lo..=k_hi.min(nodes / 2 - 1) {
            let n = k as f64 * dn;
            let (a, b) = ((n - 0.5 * dn).max(n_lo), (n + 0.5 * dn).min(n_hi));
            if b <= a {
                continue;
            }
            let var = self.spectrum.band_variance_m2(a, b);
            self.amp_m.push((2.0 * var).sqrt());
            self.n_cycles_per_m.push(n);
            self.phase_rad.push(TAU * rng.uniform());
        }
        self.nodes = nodes;
        self.spread_phases();
    }

    /// The other track's phases: φ + δ per line, δ uniform on [−Δ, Δ] with sin Δ/Δ = ρ(n).
    fn spread_phases(&mut self) {
        let Some((coherence, track_m)) = self.other_track else {
            return;
        };
        let mut rng = SplitMix64::new(self.seed ^ 0x5EED_0F7E_AC00_0001);
        for (n, p) in self.n_cycles_per_m.iter().zip(self.phase_rad.iter_mut()) {
            let half_width = spread_for_coherence(coherence.at(*n, track_m));
            *p += half_width * (2.0 * rng.uniform() - 1.0);
        }
    }

    /// The FFT realisation on `nodes` nodes (a power of two): its lines, then value and slope
    /// by two inverse real FFTs.
    fn realise_fft(&mut self, nodes: usize) -> Result<()> {
        crate::budget::check_memory(
            &format!(
                "an FFT road profile of {:.1} km ({nodes} nodes)",
                nodes as f64 * FFT_NODE_SPACING_M / 1e3
            ),
            // at the peak, per node: the two half spectra (16 B), value and slope (16 B), the
            // Hermite table (32 B), the FFT's twiddles and scratch (about 16 B), and slack
            // for the allocator: 82 B measured at 2^20 nodes
            96.0 * nodes as f64,
            "`duration_s` (or the road's speed_m_s)",
            format!("{nodes} nodes"),
        )?;
        if nodes != self.nodes {
            self.draw_fft_lines(nodes);
        }
        self.fft_from_lines(nodes)
    }

    /// The realisation's period, m (FFT synthesis; `None` for the aperiodic sum of cosines).
    pub fn period_m(&self) -> Option<f64> {
        match self.synthesis {
            Synthesis::Fft => Some(self.nodes as f64 * FFT_NODE_SPACING_M),
            Synthesis::Cosines { .. } => None,
        }
    }

    /// Prepares the profile for [0, t_end]: the FFT realisation is lengthened (doubling) until
    /// it covers v·t_end, so no stretch of road comes round twice in one run; the cosine sum is
    /// tabulated. Runs whose distance lies within the same power of two see the same road.
    pub fn tabulate(&mut self, t_end: f64) -> Result<()> {
        let distance_m = self.speed_m_s * t_end.max(0.0);
        match self.synthesis {
            Synthesis::Fft => {
                let want = (distance_m / FFT_NODE_SPACING_M).ceil() as usize;
                let nodes = want.next_power_of_two().max(MIN_FFT_NODES);
                if nodes > self.nodes || self.table.is_none() {
                    self.realise_fft(nodes.max(self.nodes))?;
                }
            }
            Synthesis::Cosines { .. } => self.tabulate_cosines(distance_m)?,
        }
        Ok(())
    }

    fn tabulate_cosines(&mut self, distance_m: f64) -> Result<()> {
        let n_max = self.n_cycles_per_m.iter().fold(0.0f64, |m, n| m.max(*n));
        if !(distance_m > 0.0 && n_max > 0.0) {
            return Ok(());
        }
        let step_m = 0.1 / (TAU * n_max);
        let nodes = (distance_m / step_m).ceil() + 2.0;
        // the work, said up front: every wave at every node (≈ 2 ns each); past the table's
        // size, the direct sum costs more still
        crate::budget::check_count(
            "cosine terms (waves x profile nodes, about 2 ns each)",
            self.amp_m.len() as f64 * nodes,
            MAX_COSINE_TERMS,
            "road waves",
            format!("{} over {:.0} m", self.amp_m.len(), distance_m),
        )
        .map_err(|e| {
            e.or_else_hint(" (or use synthesis=fft, which costs the same for any number of waves)")
        })?;
        let nodes = nodes as usize;
        if nodes > MAX_COSINE_TABLE_NODES {
            return Ok(());
        }
        let mut value = vec![0.0; nodes];
        let mut slope = vec![0.0; nodes];
        // Phasor recurrence z_{k+1} = z_k e^{iωh}, re-anchored exactly every 1024 nodes so the
        // rounding drift stays ~1e-13.
        for ((a, n), p) in self
            .amp_m
            .iter()
            .zip(&self.n_cycles_per_m)
            .zip(&self.phase_rad)
        {
            let w = TAU * n;
            let (rs, rc) = (w * step_m).sin_cos();
            let (mut zr, mut zi) = (0.0, 0.0);
            for k in 0..nodes {
                if k % 1024 == 0 {
                    (zi, zr) = (w * (k as f64 * step_m) + p).sin_cos();
                }
                value[k] += a * zr;
                slope[k] -= a * w * zi;
                (zr, zi) = (zr * rc - zi * rs, zr * rs + zi * rc);
            }
        }
        self.table = Some(Arc::new(HermiteTable::new(step_m, &value, &slope, false)));
        Ok(())
    }

    /// (x(t), x'(t)): the table where it covers t, else the direct sum.
    #[inline(always)]
    pub fn value_rate(&self, t: f64) -> (f64, f64) {
        let s = self.speed_m_s * t;
        if let Some(tab) = &self.table {
            if let Some((z, dz)) = tab.read(s) {
                return (z, self.speed_m_s * dz);
            }
        }
        self.direct_value_rate(t)
    }

    /// The sum of the profile's cosines itself (what the table interpolates).
    pub fn direct_value_rate(&self, t: f64) -> (f64, f64) {
        let s = self.speed_m_s * t;
        let mut x = 0.0;
        let mut v = 0.0;
        for ((a, n), p) in self
            .amp_m
            .iter()
            .zip(&self.n_cycles_per_m)
            .zip(&self.phase_rad)
        {
            let w = TAU * n;
            let (sn, c) = (w * s + p).sin_cos();
            x += a * c;
            v -= a * w * sn;
        }
        (x, self.speed_m_s * v)
    }

    /// Σ a_i²/2: the profile's variance, m² (∫ G_d dn over the band: exactly for the FFT
    /// synthesis, by the midpoint rule for the cosines).
    pub fn variance_m2(&self) -> f64 {
        self.amp_m.iter().map(|a| a * a / 2.0).sum()
    }

    /// The spectral lines: (spatial frequency cycles/m, amplitude m, phase rad).
    pub fn lines(&self) -> impl Iterator<Item = (f64, f64, f64)> + '_ {
        self.n_cycles_per_m
            .iter()
            .zip(&self.amp_m)
            .zip(&self.phase_rad)
            .map(|((n, a), p)| (*n, *a, *p))
    }

    /// The number of cosines (lines in the band).
    pub fn waves(&self) -> usize {
        self.amp_m.len()
    }

    /// The other track of the same road, `track_m` to the side, with left/right `coherence`:
    /// the same amplitudes and, per line, the phase φ + δ with δ uniform on [−Δ, Δ] and
    /// sin Δ/Δ = ρ(n), so E[cos δ] = ρ — the expected cross-spectrum is ρ·G_d while each track's
    /// own spectrum stays exact. The seed of the second track's draws is derived from this one's.
    pub fn other_track(&self, coherence: Coherence, track_m: f64) -> Result<RandomProfile> {
        if !(track_m.is_finite() && track_m > 0.0 && track_m <= 10.0) {
            return Err(Error::argument(
                "track_m",
                track_m,
                "must be a track width in m with 0 < b <= 10",
            ));
        }
        if matches!(coherence, Coherence::Isotropic) && self.spectrum.waviness != 2.0 {
            return Err(Error::argument(
                "`coherence`",
                "isotropic",
                format!(
                    "is Robson's isotropic surface for waviness 2 (this road has w = {})",
                    self.spectrum.waviness
                ),
            ));
        }
        if self.other_track.is_some() {
            return Err(Error::argument(
                "track",
                "right",
                "is already the other track of a road",
            ));
        }
        let mut other = self.clone();
        other.other_track = Some((coherence, track_m));
        other.spread_phases();
        other.table = None;
        if self.synthesis == Synthesis::Fft && self.table.is_some() {
            other.fft_from_lines(self.nodes)?;
        }
        Ok(other)
    }

    /// The FFT table of the lines as they are, on `nodes` nodes (every line at some k/L).
    fn fft_from_lines(&mut self, nodes: usize) -> Result<()> {
        let length_m = nodes as f64 * FFT_NODE_SPACING_M;
        let half = nodes / 2 + 1;
        let mut value_spec = vec![Complex64::new(0.0, 0.0); half];
        let mut slope_spec = vec![Complex64::new(0.0, 0.0); half];
        for (n, a, phi) in self.lines() {
            let k = (n * length_m).round() as usize;
            // irfft sums X_k e^{+2πi kj/N} over both halves: X_k = a/2 e^{iφ} gives a cos(·+φ).
            let z = Complex64::from_polar(0.5 * a, phi);
            value_spec[k] = z;
            slope_spec[k] = z * Complex64::new(0.0, TAU * n);
        }
        let ifft = RealFftPlanner::<f64>::new().plan_fft_inverse(nodes);
        let mut value = vec![0.0; nodes];
        let mut slope = vec![0.0; nodes];
        let fail = |e: realfft::FftError| Error::Numerical(format!("road FFT: {e}"));
        ifft.process(&mut value_spec, &mut value).map_err(fail)?;
        ifft.process(&mut slope_spec, &mut slope).map_err(fail)?;
        self.table = Some(Arc::new(HermiteTable::new(
            FFT_NODE_SPACING_M,
            &value,
            &slope,
            true,
        )));
        Ok(())
    }
}

impl HermiteTable {
    /// The interpolant of `value` and `slope` (dz/ds) on nodes `step_m` apart; a periodic
    /// table's last interval runs back to node 0, an aperiodic one ends at its last node.
    fn new(step_m: f64, value: &[f64], slope: &[f64], periodic: bool) -> Self {
        let n = value.len();
        let intervals = if periodic { n } else { n.saturating_sub(1) };
        let coef = (0..intervals)
            .map(|k| {
                let k1 = (k + 1) % n;
                let (y0, y1) = (value[k], value[k1]);
                let (d0, d1) = (slope[k] * step_m, slope[k1] * step_m);
                [
                    y0,
                    d0,
                    3.0 * (y1 - y0) - 2.0 * d0 - d1,
                    2.0 * (y0 - y1) + d0 + d1,
                ]
            })
            .collect();
        HermiteTable {
            inv_step: 1.0 / step_m,
            coef,
            periodic,
            len: n as f64,
            inv_len: 1.0 / n as f64,
        }
    }

    #[inline(always)]
    fn read(&self, s: f64) -> Option<(f64, f64)> {
        let n = self.len;
        let mut u = s * self.inv_step;
        if self.periodic && !(u >= 0.0 && u < n) {
            // u mod len by truncating casts (floor and fmod are libm calls on a baseline x86-64
            // target); a product, not a quotient, and the two corrections below fix any
            // rounding of it either way
            let mut q = (u * self.inv_len) as i64 as f64;
            if q * n > u {
                q -= 1.0;
            }
            u -= q * n;
            if u >= n {
                u -= n;
            }
        }
        if u.is_nan() || u < 0.0 {
            return None;
        }
        let k = u as usize;
        let [c0, c1, c2, c3] = *self.coef.get(k)?;
        let x = u - k as f64;
        let z = c0 + x * (c1 + x * (c2 + x * c3));
        let dz = (c1 + x * (2.0 * c2 + x * (3.0 * c3))) * self.inv_step;
        Some((z, dz))
    }
}

/// Δ ∈ [0, π] with sin Δ/Δ = ρ (the half-width of the phase spread that gives coherence ρ).
fn spread_for_coherence(rho: f64) -> f64 {
    if rho >= 1.0 {
        return 0.0;
    }
    if rho <= 0.0 {
        return PI;
    }
    // sinc is decreasing on [0, π]: bisection to full precision.
    let (mut lo, mut hi) = (0.0f64, PI);
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if mid.sin() / mid > rho {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}
