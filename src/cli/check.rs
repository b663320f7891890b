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
    derived(&model)?;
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

/// What an engineer checks first: the modes of the default design, the static tyre loads, and a
/// half car's coupling coefficient and dynamic index.
fn derived(model: &ridelab::Model) -> Result<()> {
    use ridelab::plot::units::significant;
    let sys = model.state_space(None)?;
    say!("derived ({} design):", model.design_names()[0]);
    // the model is valid whatever its modes; one that cannot be computed is said, not fatal
    match ridelab::analysis::modes::modes(
        &sys,
        &model.modal_coordinates(),
        model.axle_distances_m(),
    ) {
        Ok(modes) => {
            for m in modes.iter().filter(|m| m.oscillatory) {
                say!(
                    "  mode {}: {} Hz, damping ratio {}",
                    m.kind,
                    significant(m.natural_freq_hz, 4),
                    significant(m.damping_ratio, 3)
                );
            }
        }
        Err(e) => say!(
            "  modes: not computed: {}",
            super::flags::as_flags(&e.to_string())
        ),
    }
    let loads = model.static_tyre_loads_n();
    if !loads.is_empty() {
        let list: Vec<String> = loads
            .iter()
            .map(|(name, n)| format!("{name} {} N", significant(*n, 4)))
            .collect();
        say!("  static tyre loads: {}", list.join(", "));
    }
    if let ridelab::Vehicle::HalfCar(h) = &model.vehicle {
        say!(
            "  coupling coefficient K_c = {} kg m, dynamic index DI = {} (front and rear uncoupled at DI = 1)",
            significant(h.coupling_coefficient_kg_m(), 5),
            significant(h.dynamic_index(), 4)
        );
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
