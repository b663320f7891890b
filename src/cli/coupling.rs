//! `ridelab coupling`: K_c, dynamic index and how far front excitation reaches the rear.

use serde_json::json;

use super::TableFormat as Format;
use ridelab::analysis::compare_designs;
use ridelab::analysis::coupling::COUPLING_AMPLITUDE_M;
use ridelab::report::data::ensure_no_null;
use ridelab::report::{REPORT_FMAX_HZ, REPORT_POINTS};
use ridelab::{Error, FrequencyGrid, Result, Vehicle};

/// Shown at the end of `ridelab coupling --help` (each is run by the tests).
pub const EXAMPLES: &str = "Examples:\n  ridelab coupling\n  ridelab coupling --model data/thuan_half_car.json --format json";

#[derive(Debug, clap::Args)]
#[command(after_help = EXAMPLES)]
pub struct Args {
    #[command(flatten)]
    model: super::ModelArg,
    /// Output format.
    #[arg(long, value_enum, default_value = "table")]
    format: Format,
}

pub fn run(a: Args) -> Result<()> {
    let model = a.model.load()?;
    let Vehicle::HalfCar(_) = &model.vehicle else {
        return Err(Error::InvalidArgument {
            name: "--model".into(),
            value: model.name.clone(),
            rule: format!(
                "coupling metrics need a half car (this model is a {}; a full car's pitch and roll indices are in its report)",
                model.kind()
            ),
        });
    };
    let grid = FrequencyGrid::linear(0.0, REPORT_FMAX_HZ, REPORT_POINTS)?;
    let cmp = compare_designs(&model.realise()?, &grid, COUPLING_AMPLITUDE_M)?;
    let m = &cmp.metrics;
    match a.format {
        Format::Json => {
            let doc = json!({
                "model": model.name,
                "coupling_coefficient": m.coupling_coefficient,
                "coupling_coefficient_unit": m.coupling_coefficient_unit,
                "dynamic_index": m.dynamic_index,
                "wheelbase_m": m.wheelbase_m,
                "equivalent_sprung_mass_front_kg": m.equivalent_sprung_mass_front_kg,
                "equivalent_sprung_mass_rear_kg": m.equivalent_sprung_mass_rear_kg,
                "dual_damper_gain_kg_m": m.dual_damper_gain_kg_m,
                "band_hz": [0.0, REPORT_FMAX_HZ],
                "excited_input": cmp.excited_input,
                "rear_leakage": cmp.rear_leakage,
            });
            ensure_no_null(&doc, "$")?;
            say!(
                "{}",
                serde_json::to_string_pretty(&doc).map_err(Error::from)?
            );
        }
        Format::Table => {
            say!("model: {}", ridelab::error::printable(&model.name));
            say!(
                "coupling coefficient K_c = (a b M_g - J)/(a + b) = {:.6} kg m",
                m.coupling_coefficient
            );
            say!("dynamic index J/(M_g a b) = {:.6}", m.dynamic_index);
            say!("rear response to the front road over 0-{REPORT_FMAX_HZ} Hz:");
            say!(
                "{:<18} {:>14} {:>10} {:>14} {:>10} {:>12}",
                "design",
                "peak T_sr",
                "at [Hz]",
                "peak T_dr",
                "at [Hz]",
                "T_sr/coupled"
            );
            for r in &cmp.rear_leakage {
                say!(
                    "{:<18} {:>14.6} {:>10.4} {:>14.6} {:>10.4} {:>12.4}",
                    r.design.name(),
                    r.peak_rear_body_transmissibility.value,
                    r.peak_rear_body_transmissibility.freq_hz,
                    r.peak_rear_travel_transmissibility.value,
                    r.peak_rear_travel_transmissibility.freq_hz,
                    r.rear_body_relative_to_coupled
                );
            }
        }
    }
    Ok(())
}
