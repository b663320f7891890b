//! `ridelab channels`: the input, output and state names of a model's design, with units and
//! descriptions — what `--inputs`, `--outputs`, `--input` and `--output` accept.

use serde_json::json;

use super::TableFormat as Format;
use ridelab::{Channel, Error, Result};

/// Shown at the end of `ridelab channels --help` (each is run by the tests).
pub const EXAMPLES: &str = "Examples:\n  ridelab channels\n  ridelab channels --model data/ali2023_quarter_car.json --format json";

#[derive(Debug, clap::Args)]
#[command(after_help = EXAMPLES)]
pub struct Args {
    #[command(flatten)]
    model: super::ModelArg,
    /// Design (half car: coupled, dual_damper, ideal_decoupled; quarter car: passive); default:
    /// the model's first.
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
    let groups = [
        ("inputs", &sys.inputs()),
        ("outputs", &sys.outputs()),
        ("states", &sys.states()),
    ];
    match a.format {
        Format::Json => {
            let mut doc = json!({"model": model.name, "design": design});
            for (kind, list) in groups {
                doc[kind] = json!(list);
            }
            say!(
                "{}",
                serde_json::to_string_pretty(&doc).map_err(Error::from)?
            );
        }
        Format::Table => {
            say!(
                "{} — design {design}",
                ridelab::error::printable(&model.name)
            );
            for (kind, list) in groups {
                say!();
                say!("{kind} ({}):", list.len());
                let width = list.iter().map(|c| c.name.len()).max().unwrap_or(0);
                let unit_width = list
                    .iter()
                    .map(|c| c.unit.chars().count() + 2)
                    .max()
                    .unwrap_or(0);
                for Channel {
                    name,
                    unit,
                    description,
                } in list.iter()
                {
                    let unit = format!("[{unit}]");
                    say!("  {name:<width$}  {unit:<unit_width$}  {description}");
                }
            }
        }
    }
    Ok(())
}
