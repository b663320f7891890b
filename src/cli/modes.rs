//! `ridelab modes`: the damping report with mode kinds, shapes and pitch centres.

use std::fmt::Write;

use serde_json::json;

use super::TableFormat as Format;
use ridelab::analysis::modes::{describe_pitch_centre, modes, undamped_modes, Mode, UndampedMode};
use ridelab::report::data::ensure_no_null;
use ridelab::{Error, Model, Result};

/// Shown at the end of `ridelab modes --help` (each is run by the tests).
pub const EXAMPLES: &str = "Examples:\n  ridelab modes --design ideal_decoupled\n  ridelab modes --model data/thuan_half_car.json --format json";

#[derive(Debug, clap::Args)]
#[command(after_help = EXAMPLES)]
pub struct Args {
    #[command(flatten)]
    model: super::ModelArg,
    /// Design (half car: coupled, dual_damper, ideal_decoupled; quarter car: passive).
    #[arg(long, value_name = "NAME")]
    design: Option<String>,
    /// Output format.
    #[arg(long, value_enum, default_value = "table")]
    format: Format,
}

pub fn run(a: Args) -> Result<()> {
    let model = a.model.load()?;
    let design = a
        .design
        .clone()
        .unwrap_or_else(|| model.design_names()[0].to_string());
    let sys = model.state_space(Some(&design))?;
    let ms = modes(&sys, &model.modal_coordinates(), model.axle_distances_m())?;
    let um = undamped_modes(&model, Some(&design))?;
    match a.format {
        Format::Json => {
            let doc =
                json!({"model": model.name, "design": design, "modes": ms, "undamped_modes": um});
            ensure_no_null(&doc, "$")?;
            say!(
                "{}",
                serde_json::to_string_pretty(&doc).map_err(Error::from)?
            );
        }
        Format::Table => say_raw!("{}", table(&model, &design, &ms, &um)),
    }
    Ok(())
}

/// ControlSystems.jl `dampreport` columns (Hz beside rad/s), plus kind, energy and node.
pub fn table(model: &Model, design: &str, ms: &[Mode], um: &[UndampedMode]) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "modes of '{}', design {design}",
        ridelab::error::printable(&model.name)
    );
    let _ = writeln!(
        s,
        "{:<26} {:>8} {:>10} {:>10} {:>10} {:>10}  {:<20} kinetic energy share",
        "eigenvalue [rad/s]", "damping", "f_n [Hz]", "w_n [rad/s]", "f_d [Hz]", "tau [s]", "kind",
    );
    for m in ms {
        let ev = if m.oscillatory {
            format!("{:.4} ± {:.4}j", m.eigenvalue.re, m.eigenvalue.im)
        } else {
            format!("{:.4} (real)", m.eigenvalue.re)
        };
        let tau = m
            .time_constant_s
            .map_or_else(|| "-".to_string(), |t| format!("{t:.4}"));
        let energy: Vec<String> = m
            .shape
            .iter()
            .map(|c| format!("{} {:.1}%", c.coordinate, 100.0 * c.energy_fraction))
            .collect();
        let _ = writeln!(
            s,
            "{:<26} {:>8.4} {:>10.4} {:>10.4} {:>10.4} {:>10}  {:<20} {}",
            ev,
            m.damping_ratio,
            m.natural_freq_hz,
            m.natural_freq_rad_s,
            m.damped_freq_hz,
            tau,
            m.kind,
            energy.join(", ")
        );
        if let Some(pc) = &m.pitch_centre {
            let _ = writeln!(s, "{:<26} {}", "", describe_pitch_centre(pc));
        }
    }
    let _ = writeln!(s, "undamped (K phi = w^2 M phi):");
    for u in um {
        let _ = writeln!(
            s,
            "  {:>10.4} Hz {:>10.4} rad/s  {}",
            u.natural_freq_hz, u.natural_freq_rad_s, u.kind
        );
    }
    s
}
