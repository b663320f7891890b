//! `ridelab check`: validate a model file and print what was understood.

use ridelab::Result;

/// Shown at the end of `ridelab check --help` (each is run by the tests).
pub const EXAMPLES: &str = "Examples:\n  ridelab check --model data/zhang2016_table1.json";

#[derive(Debug, clap::Args)]
#[command(after_help = EXAMPLES)]
pub struct Args {
    #[command(flatten)]
    model: super::ModelArg,
}

pub fn run(a: Args) -> Result<()> {
    let model = a.model.load()?;
    say!(
        "ok: '{}' is a valid {} model",
        ridelab::error::printable(&model.name),
        model.kind()
    );
    if let Some(s) = &model.source {
        say!("source: {s}");
    }
    let params = model.to_json();
    let body = params
        .get("half_car")
        .or_else(|| params.get("quarter_car"))
        .cloned()
        .unwrap_or_default();
    say!("parameters (SI):");
    print_fields(&body, "  ")?;
    for (field, why) in &model.assumptions {
        say!("assumed: {field}: {why}");
    }
    for design in model.design_names() {
        let ss = model.state_space(Some(design))?;
        say!("design {design}: {} states", ss.n_states());
        if design == model.design_names()[0] {
            let list = |cs: &[ridelab::Channel]| {
                cs.iter()
                    .map(|c| format!("{} [{}]", c.name, c.unit))
                    .collect::<Vec<_>>()
                    .join(", ")
            };
            say!("  inputs: {}", list(ss.inputs()));
            say!("  outputs: {}", list(ss.outputs()));
        }
    }
    Ok(())
}

fn print_fields(v: &serde_json::Value, indent: &str) -> ridelab::Result<()> {
    if let Some(obj) = v.as_object() {
        for (k, x) in obj {
            if x.is_object() {
                say!("{indent}{k}:");
                print_fields(x, &format!("{indent}  "))?;
            } else {
                say!("{indent}{k} = {x}");
            }
        }
    }
    Ok(())
}
