//! Coupled vs decoupled half cars: the evaluation indexes of Zhang et al. 2016 §5.2 for each
//! design (front tyre excited, rear road still), the coupling coefficient and dynamic index, and
//! how much of the front excitation reaches the rear. Plots and reports consume these results.

use crate::channel::{Input, Output};
use serde::Serialize;

use crate::analysis::transmissibility::{harmonic_rms, magnitude, refined_peak, Peak};
use crate::error::{Error, Result};
use crate::lti::{FrequencyGrid, Realised};
use crate::model::{HalfCar, HalfCarDesign, Vehicle};

/// One coupling index (a panel of Zhang's Fig. 7): which output, how it is scaled, what it is called.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct IndexSpec {
    /// Key in data files, e.g. `t_g`.
    pub key: &'static str,
    /// The output channel it is computed from, per unit `road_front`.
    pub output: &'static str,
    /// The title plots and tables print.
    pub title: &'static str,
    /// Its unit per metre of road.
    pub unit: &'static str,
    /// True for RMS a_φ: |H|·X/√2 instead of |H|.
    pub harmonic_rms: bool,
}

/// The six evaluation indexes of a half car's coupling, as Zhang et al. (2016, §5.2 and their
/// Fig. 7 (a)–(f)) define them; every half-car coupling analysis uses them. Acceleration
/// transmissibility |x''_out / x''_if| equals the displacement ratio |X_out / X_if| (both sides
/// carry the factor −ω²), so it is computed from displacements, which keeps it defined at 0 Hz.
pub const COUPLING_INDEXES: [IndexSpec; 6] = [
    IndexSpec {
        key: "t_g",
        output: "body_disp",
        title: "Body-centre acceleration transmissibility T_g",
        unit: "1",
        harmonic_rms: false,
    },
    IndexSpec {
        key: "rms_a_phi",
        output: "pitch_accel",
        title: "RMS pitch acceleration a_phi",
        unit: "rad/s^2",
        harmonic_rms: true,
    },
    IndexSpec {
        key: "t_sf",
        output: "front_body_disp",
        title: "Front sprung-mass acceleration transmissibility T_sf",
        unit: "1",
        harmonic_rms: false,
    },
    IndexSpec {
        key: "t_sr",
        output: "rear_body_disp",
        title: "Rear sprung-mass acceleration transmissibility T_sr",
        unit: "1",
        harmonic_rms: false,
    },
    IndexSpec {
        key: "t_df",
        output: "front_travel",
        title: "Front travel transmissibility T_df",
        unit: "1",
        harmonic_rms: false,
    },
    IndexSpec {
        key: "t_dr",
        output: "rear_travel",
        title: "Rear travel transmissibility T_dr",
        unit: "1",
        harmonic_rms: false,
    },
];

/// The excited input of the study: the front tyre only (x_ir = 0).
pub const EXCITED_INPUT: &str = "road_front";

/// The harmonic road amplitude the RMS a_φ index is stated at, m: 2.5 cm, as in Zhang §5.1.
pub const COUPLING_AMPLITUDE_M: f64 = 0.025;

/// One index of one design over the grid, with its peak.
#[derive(Debug, Clone, Serialize)]
pub struct IndexCurve {
    /// The index's key (`t_g`, ...).
    pub key: &'static str,
    /// Its value at every grid frequency.
    pub values: Vec<f64>,
    /// Its refined peak.
    pub peak: Peak,
}

/// All six indexes of one design.
#[derive(Debug, Clone, Serialize)]
pub struct DesignIndexes {
    /// The design.
    pub design: HalfCarDesign,
    /// Its label.
    pub label: &'static str,
    /// The six indexes.
    pub indexes: Vec<IndexCurve>,
}

impl DesignIndexes {
    /// The index with key `key` (every design has all six).
    pub fn curve(&self, key: &str) -> &IndexCurve {
        self.indexes
            .iter()
            .find(|c| c.key == key)
            .expect("every design carries every index")
    }
}

/// The scalar coupling metrics of a half car.
#[derive(Debug, Clone, Serialize)]
#[non_exhaustive]
pub struct CouplingMetrics {
    /// K_c = (a b M_g − J_φ)/(a + b), kg m.
    pub coupling_coefficient: f64,
    /// "kg m".
    pub coupling_coefficient_unit: &'static str,
    /// DI = J_φ/(M_g a b); 1 means front and rear are uncoupled.
    pub dynamic_index: f64,
    /// a + b, m.
    pub wheelbase_m: f64,
    /// b/L · M_g: the front corner's share of the body, kg.
    pub equivalent_sprung_mass_front_kg: f64,
    /// a/L · M_g: the rear corner's share, kg.
    pub equivalent_sprung_mass_rear_kg: f64,
    /// The dual-damper gain g in use, kg m.
    pub dual_damper_gain_kg_m: f64,
}

impl CouplingMetrics {
    /// The metrics of `h`.
    pub fn of(h: &HalfCar) -> CouplingMetrics {
        let (msf, msr) = h.equivalent_sprung_masses_kg();
        CouplingMetrics {
            coupling_coefficient: h.coupling_coefficient_kg_m(),
            coupling_coefficient_unit: "kg m",
            dynamic_index: h.dynamic_index(),
            wheelbase_m: h.wheelbase_m(),
            equivalent_sprung_mass_front_kg: msf,
            equivalent_sprung_mass_rear_kg: msr,
            dual_damper_gain_kg_m: h.dual_damper_gain(),
        }
    }
}

/// How far the front excitation reaches the rear, per design.
#[derive(Debug, Clone, Serialize)]
pub struct RearLeakage {
    /// The design.
    pub design: HalfCarDesign,
    /// Peak of T_sr = |X_sr / X_if| over the band.
    pub peak_rear_body_transmissibility: Peak,
    /// Peak of T_dr = |(X_sr − X_ur) / X_if|.
    pub peak_rear_travel_transmissibility: Peak,
    /// Peak T_sr relative to the coupled car's (1 = no better, 0 = decoupled).
    pub rear_body_relative_to_coupled: f64,
}

/// Everything the report shows: the three designs' indexes on one grid plus the metrics.
#[derive(Debug, Clone, Serialize)]
#[non_exhaustive]
pub struct DesignComparison {
    /// The road input excited (the front tyre).
    pub excited_input: &'static str,
    /// The harmonic amplitude for RMS a_φ, m.
    pub amplitude_m: f64,
    /// The grid, Hz.
    pub freq_hz: Vec<f64>,
    /// K_c, DI and the equivalent masses.
    pub metrics: CouplingMetrics,
    /// Every design's indexes.
    pub designs: Vec<DesignIndexes>,
    /// How much of the front excitation reaches the rear, per design.
    pub rear_leakage: Vec<RearLeakage>,
}

/// Computes the six indexes of every design on `grid` (which must be increasing) under
/// harmonic excitation of the front tyre with amplitude `amplitude_m` (for RMS a_φ).
pub fn compare_designs(
    realised: &Realised,
    grid: &FrequencyGrid,
    amplitude_m: f64,
) -> Result<DesignComparison> {
    let model = realised.model;
    let Vehicle::HalfCar(h) = &model.vehicle else {
        return Err(Error::argument(
            "model",
            &model.name,
            format!(
                "the coupled vs decoupled comparison needs a half car (this model is a {})",
                model.kind()
            ),
        ));
    };
    let f = grid.freq_hz();
    let mut designs = Vec::new();
    for design in HalfCarDesign::ALL {
        let sys = realised.system(Some(design.name()))?;
        let mut indexes = Vec::new();
        for spec in COUPLING_INDEXES {
            let mag = magnitude(sys, Output(spec.output), Input(EXCITED_INPUT), f)?;
            let mut peak = refined_peak(sys, Output(spec.output), Input(EXCITED_INPUT), f)?;
            let values = if spec.harmonic_rms {
                peak.value = harmonic_rms(&[peak.value], amplitude_m)[0];
                harmonic_rms(&mag, amplitude_m)
            } else {
                mag
            };
            indexes.push(IndexCurve {
                key: spec.key,
                values,
                peak,
            });
        }
        designs.push(DesignIndexes {
            design,
            label: design.label(),
            indexes,
        });
    }
    let coupled_peak = designs[0].curve("t_sr").peak.value;
    let rear_leakage = designs
        .iter()
        .map(|d| {
            let t_sr = d.curve("t_sr").peak;
            RearLeakage {
                design: d.design,
                peak_rear_body_transmissibility: t_sr,
                peak_rear_travel_transmissibility: d.curve("t_dr").peak,
                rear_body_relative_to_coupled: t_sr.value / coupled_peak,
            }
        })
        .collect();
    Ok(DesignComparison {
        excited_input: EXCITED_INPUT,
        amplitude_m,
        freq_hz: f.to_vec(),
        metrics: CouplingMetrics::of(h),
        designs,
        rear_leakage,
    })
}
