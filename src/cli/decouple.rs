//! `ridelab decouple`: what would stop a half car's front road from reaching its rear
//! (`ridelab::decouple`), as a table or JSON.

use ridelab::decouple::{decouple, Leakage};
use ridelab::{Error, Result};

use super::TableFormat as Format;

/// Shown at the end of `ridelab decouple --help` (each is run by the tests).
pub const EXAMPLES: &str = "Examples:\n  ridelab decouple\n  ridelab decouple --model data/thuan_half_car.json --format json";

#[derive(Debug, clap::Args)]
#[command(after_help = EXAMPLES)]
pub struct Args {
    #[command(flatten)]
    model: super::ModelArg,
    /// Output format.
    #[arg(long, value_enum, default_value = "table")]
    format: Format,
}

fn row(what: &str, value: &str, l: &Leakage) -> String {
    format!(
        "{what:<46} {value:>22} {:>14.4e} {:>14.4e}\n",
        l.rear_body_accel_rms_m_s2, l.rear_travel_rms_m
    )
}

pub fn run(a: Args) -> Result<()> {
    let model = a.model.load()?;
    let d = decouple(&model).map_err(|e| match e {
        Error::InvalidArgument { value, rule, .. } => Error::InvalidArgument {
            name: "--model".into(),
            value,
            rule,
        },
        other => other,
    })?;
    let text = match a.format {
        Format::Json => {
            let mut doc = serde_json::to_value(&d).map_err(Error::from)?;
            doc["model"] = serde_json::json!(model.name);
            serde_json::to_string_pretty(&doc).map_err(Error::from)? + "\n"
        }
        Format::Table => {
            let mut s = format!(
                "K_c = {:.2} kg m, DI = {:.4}; rear leakage: RMS under the front road alone, {}\n{:<46} {:>22} {:>14} {:>14}\n",
                d.coupling_coefficient_kg_m,
                d.dynamic_index,
                d.road,
                "change",
                "value",
                "rear acc [m/s²]",
                "rear travel [m]"
            );
            s += &row("none (the coupled car)", "", &d.leakage_now);
            s += &row(
                &format!("{} for DI = 1", d.inertia.key),
                &format!(
                    "{:.2} ({:+.1} %)",
                    d.inertia.for_di_1, d.inertia.change_percent
                ),
                &d.inertia.leakage,
            );
            match &d.centre_of_gravity {
                Some(c) => {
                    s += &row(
                        &format!("{} for DI = 1", c.key),
                        &format!("{:.4} ({:+.1} %)", c.for_di_1, c.change_percent),
                        &c.leakage,
                    )
                }
                None => {
                    s += "centre of gravity: no place on the wheelbase gives DI = 1 (J/M > L²/4)\n"
                }
            }
            let dd = &d.dual_damper;
            s += &row(
                "dual damper, gain now [kg m]",
                &format!("{:.2}", dd.gain_now_kg_m),
                &dd.leakage_now,
            );
            s += &row(
                "dual damper, best gain [kg m]",
                &format!("{:.2}", dd.best_gain_kg_m),
                &dd.leakage_at_best,
            );
            s
        }
    };
    super::write_stdout(format_args!("{text}"))
}
