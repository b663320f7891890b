//! ISO 8608 road roughness: the displacement PSD, its classes, its temporal form at a speed, and
//! the left/right coherence of two tracks. Both the frequency-domain analysis (`analysis`, RMS on
//! random roads) and the time domain (`time`, sampled random profiles) read roads from here.
//!
//! Convention: one-sided PSD in the spatial frequency n (cycles/m), G_d(n) = G_d(n0)·(n/n0)^(−w)
//! with n0 = 0.1 cycles/m, in m³ (= m²/(cycles/m)). At speed v the temporal one-sided PSD in Hz
//! is G(f) = G_d(f/v)/v (m²/Hz), so a w = 2 road has a white velocity with one-sided PSD
//! (2π)²·G_d(n0)·n0²·v ((m/s)²/Hz). Class values are the geometric means of ISO 8608's class
//! bands (A = 16e-6 … H = 262144e-6 m³, 4^(k+1)·1e-6), as public implementations tabulate them
//! (not taken from the standard's text); docs/random-roads.md has the conventions.

use serde::Serialize;

use std::f64::consts::TAU;

use crate::error::{Error, Result};

/// Reference spatial frequency, cycles/m.
pub const N0_CYCLES_PER_M: f64 = 0.1;

/// ISO 8608 class letters.
pub const CLASSES: [char; 8] = ['A', 'B', 'C', 'D', 'E', 'F', 'G', 'H'];

/// An ISO 8608 road class, from A (very good) to H (very poor).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum RoadClass {
    /// G_d(n0) = 16e-6 m³.
    A,
    /// 64e-6 m³.
    B,
    /// 256e-6 m³.
    C,
    /// 1024e-6 m³.
    D,
    /// 4096e-6 m³.
    E,
    /// 16384e-6 m³.
    F,
    /// 65536e-6 m³.
    G,
    /// 262144e-6 m³.
    H,
}

impl RoadClass {
    /// Every class, A first.
    pub const ALL: [RoadClass; 8] = [
        RoadClass::A,
        RoadClass::B,
        RoadClass::C,
        RoadClass::D,
        RoadClass::E,
        RoadClass::F,
        RoadClass::G,
        RoadClass::H,
    ];

    /// The class of a letter, either case (the text edge: model files, the CLI, Python).
    ///
    /// # Errors
    /// [`Error::InvalidArgument`] naming `road` when the letter is not A to H.
    pub fn from_letter(c: char) -> Result<RoadClass> {
        let up = c.to_ascii_uppercase();
        CLASSES
            .iter()
            .position(|&x| x == up)
            .map(|k| RoadClass::ALL[k])
            .ok_or_else(|| Error::argument("`road`", up, "must be an ISO 8608 class A to H"))
    }

    /// Its letter, `'A'` to `'H'`.
    pub fn letter(self) -> char {
        CLASSES[self as usize]
    }

    /// G_d(n0) of the class, m³: the geometric mean of its band, 4^(k+2)·1e-6.
    pub fn gd_n0_m3(self) -> f64 {
        4f64.powi(self as i32 + 2) * 1e-6
    }
}

/// A road spectrum: G_d(n0) and waviness w.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RoadSpectrum {
    /// The ISO 8608 class, when the road was given by class.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub class: Option<char>,
    /// G_d(n0), m³.
    pub gd_n0_m3: f64,
    /// w in G_d(n) = G_d(n0) (n/n0)^-w (ISO 8608: 2).
    pub waviness: f64,
    /// The reference spatial frequency n0, cycles/m (ISO 8608: 0.1).
    pub n0_cycles_per_m: f64,
}

impl RoadSpectrum {
    /// An ISO 8608 class (geometric mean of its band), waviness 2; [`RoadSpectrum::with_waviness`]
    /// changes w.
    ///
    /// ```
    /// use ridelab::road::{RoadClass, RoadSpectrum};
    /// let road = RoadSpectrum::iso8608(RoadClass::C);
    /// assert!((road.gd_n0_m3 - 256e-6).abs() < 1e-18);
    /// let wavy = road.with_waviness(2.5)?; // checked: 1 <= w <= 4
    /// # Ok::<(), ridelab::Error>(())
    /// ```
    pub fn iso8608(class: RoadClass) -> RoadSpectrum {
        RoadSpectrum {
            class: Some(class.letter()),
            gd_n0_m3: class.gd_n0_m3(),
            waviness: 2.0,
            n0_cycles_per_m: N0_CYCLES_PER_M,
        }
    }

    /// The ISO 8608 class of a letter (either case), as [`RoadSpectrum::iso8608`].
    ///
    /// # Errors
    /// [`Error::InvalidArgument`] naming `road` when the letter is not A to H.
    pub fn class(c: char) -> Result<RoadSpectrum> {
        RoadClass::from_letter(c).map(RoadSpectrum::iso8608)
    }

    /// An explicit G_d(n0) in m³ and waviness w (validated: 0 < G_d(n0) ≤ 1, 1 ≤ w ≤ 4).
    pub fn explicit(gd_n0_m3: f64, waviness: f64) -> Result<RoadSpectrum> {
        if !(gd_n0_m3.is_finite() && gd_n0_m3 > 0.0 && gd_n0_m3 <= 1.0) {
            return Err(Error::argument(
                "`gd_n0`",
                gd_n0_m3,
                "must be a PSD value in m^3 with 0 < G_d(n0) <= 1 (class H is 2.6e-1)",
            ));
        }
        RoadSpectrum {
            class: None,
            gd_n0_m3,
            waviness: 2.0,
            n0_cycles_per_m: N0_CYCLES_PER_M,
        }
        .with_waviness(waviness)
    }

    /// The same road with waviness w (1 ≤ w ≤ 4).
    ///
    /// # Errors
    /// [`Error::InvalidArgument`] naming `waviness` outside 1 ≤ w ≤ 4.
    pub fn with_waviness(mut self, w: f64) -> Result<RoadSpectrum> {
        if !(w.is_finite() && (1.0..=4.0).contains(&w)) {
            return Err(Error::argument(
                "`waviness`",
                w,
                "must be between 1 and 4 (ISO 8608 roads: about 1.5 to 3.5)",
            ));
        }
        self.waviness = w;
        Ok(self)
    }

    /// G_d(n), m³, one-sided.
    pub fn spatial_psd(&self, n_cycles_per_m: f64) -> f64 {
        self.gd_n0_m3 * (n_cycles_per_m / self.n0_cycles_per_m).powf(-self.waviness)
    }

    /// ∫ G_d dn over [a, b] cycles/m, m² (closed form of the power law): the variance a band
    /// of the road holds.
    pub fn band_variance_m2(&self, a: f64, b: f64) -> f64 {
        let (w, n0) = (self.waviness, self.n0_cycles_per_m);
        if (w - 1.0).abs() < 1e-12 {
            self.gd_n0_m3 * n0 * (b / a).ln()
        } else {
            self.gd_n0_m3 * n0.powf(w) * (b.powf(1.0 - w) - a.powf(1.0 - w)) / (1.0 - w)
        }
    }

    /// G(f) = G_d(f/v)/v, m²/Hz, one-sided, at speed v.
    pub fn temporal_psd(&self, f_hz: f64, speed_m_s: f64) -> f64 {
        self.spatial_psd(f_hz / speed_m_s) / speed_m_s
    }

    /// One-sided PSD of the road velocity for w = 2, (m/s)²/Hz: (2π n0)²·G_d(n0)·v.
    pub fn white_velocity_psd(&self, speed_m_s: f64) -> f64 {
        (std::f64::consts::TAU * self.n0_cycles_per_m).powi(2) * self.gd_n0_m3 * speed_m_s
    }
}

/// The slowest speed a random-road RMS is computed at. Below it the one-track delay
/// wheelbase/v is longer than a minute, its interference fringes in the spectrum are finer
/// than any quadrature resolves, and at v ≈ 1e-300 the road PSD itself underflows (an infinite
/// RMS came out as 0): the RMS of a parked car on a rough road is not a ride question.
pub const MIN_RMS_SPEED_M_S: f64 = 0.5;

/// Checks the speed of a random-road RMS (m/s): [`check_speed`] and at least
/// [`MIN_RMS_SPEED_M_S`].
pub fn check_rms_speed(speed_m_s: f64) -> Result<()> {
    check_speed(speed_m_s)?;
    if speed_m_s < MIN_RMS_SPEED_M_S {
        return Err(Error::argument(
            "`speed_m_s`",
            format!("{speed_m_s:e}"),
            "a random-road RMS needs 0.5 <= v <= 150 m/s (below 0.5 m/s the rear-wheel delay and the road spectrum are outside what the spectral route resolves)",
        ));
    }
    Ok(())
}

/// Checks a vehicle speed argument (m/s).
pub fn check_speed(speed_m_s: f64) -> Result<()> {
    if !(speed_m_s.is_finite() && speed_m_s > 0.0 && speed_m_s <= 150.0) {
        return Err(Error::argument(
            "`speed_m_s`",
            speed_m_s,
            "must be a speed in m/s with 0 < v <= 150",
        ));
    }
    Ok(())
}

/// Left/right coherence of two parallel tracks: the ratio ρ(n) of their cross-spectrum to
/// either track's spectrum. The default is Robson's isotropic surface, as every command takes it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Coherence {
    /// ρ = 0: two independent roads.
    None,
    /// ρ = 1: the same road under both tracks (a half car's assumption).
    Full,
    /// Robson's isotropic surface (Robson 1979; Cebon 1999 §4.3): for waviness 2,
    /// ρ(n) = 2π n b · K₁(2π n b), b the track width — 1 for long waves, 0 for short.
    #[default]
    Isotropic,
}

impl Coherence {
    /// `none`, `full` or `isotropic`.
    pub fn parse(text: &str) -> Result<Coherence> {
        match text {
            "none" => Ok(Coherence::None),
            "full" => Ok(Coherence::Full),
            "isotropic" => Ok(Coherence::Isotropic),
            other => Err(Error::argument(
                "`coherence`",
                other,
                "must be none, full or isotropic (Robson's isotropic surface)",
            )),
        }
    }

    /// `none`, `full` or `isotropic`, as [`Coherence::parse`] reads it.
    pub fn name(self) -> &'static str {
        match self {
            Coherence::None => "none",
            Coherence::Full => "full",
            Coherence::Isotropic => "isotropic",
        }
    }

    /// ρ at spatial frequency `n` (cycles/m) for tracks `track_m` apart.
    pub fn at(self, n_cycles_per_m: f64, track_m: f64) -> f64 {
        match self {
            Coherence::None => 0.0,
            Coherence::Full => 1.0,
            Coherence::Isotropic => {
                let x = TAU * n_cycles_per_m * track_m;
                if x < 1e-300 {
                    1.0
                } else {
                    (x * pxfm::f_k1(x)).clamp(0.0, 1.0)
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn classes_are_the_geometric_means_of_their_bands() {
        // ISO 8608's class k (A = 0) spans 4^(k+1.5)..4^(k+2.5) 1e-6 m³; its geometric mean is 4^(k+2)
        for (k, class) in RoadClass::ALL.into_iter().enumerate() {
            let (lo, hi) = (
                4f64.powf(k as f64 + 1.5) * 1e-6,
                4f64.powf(k as f64 + 2.5) * 1e-6,
            );
            let g = RoadSpectrum::iso8608(class).gd_n0_m3;
            assert!(((lo * hi).sqrt() - g).abs() <= 1e-15 * g, "{class:?}");
            assert_eq!(
                RoadClass::from_letter(class.letter().to_ascii_lowercase()).unwrap(),
                class
            );
            assert_eq!(
                RoadSpectrum::class(class.letter()).unwrap(),
                RoadSpectrum::iso8608(class)
            );
        }
        assert!(RoadClass::from_letter('I').is_err());
        assert_eq!(
            RoadClass::C.gd_n0_m3(),
            RoadSpectrum::iso8608(RoadClass::C).gd_n0_m3
        );
    }
}
