//! `ridelab freqresp`: complex responses of chosen channels on a grid, JSON or CSV.

use std::path::PathBuf;

use clap::ValueEnum;
use serde_json::json;

use ridelab::channel::ratio_unit;
use ridelab::lti::{freqresp, FrequencyGrid, Spacing};
use ridelab::report::data::ensure_no_null;
use ridelab::{Error, Result};

use super::DataFormat;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Model file (JSON); default: the built-in Zhang et al. 2016 half car.
    #[arg(long)]
    model: Option<PathBuf>,
    /// Design (half car: coupled, dual_damper, ideal_decoupled; quarter car: passive).
    #[arg(long)]
    design: Option<String>,
    /// Inputs, comma separated (default: all).
    #[arg(long, value_delimiter = ',')]
    inputs: Vec<String>,
    /// Outputs, comma separated (default: all).
    #[arg(long, value_delimiter = ',')]
    outputs: Vec<String>,
    /// Explicit frequencies in Hz, comma separated.
    #[arg(long = "freq-hz", value_delimiter = ',', conflicts_with_all = ["fmin_hz", "fmax_hz", "points"])]
    freq_hz: Vec<f64>,
    /// Lowest frequency of a spaced grid, Hz.
    #[arg(long = "fmin-hz")]
    fmin_hz: Option<f64>,
    /// Highest frequency of a spaced grid, Hz.
    #[arg(long = "fmax-hz")]
    fmax_hz: Option<f64>,
    /// Number of grid points.
    #[arg(long)]
    points: Option<usize>,
    /// Grid spacing.
    #[arg(long, value_enum, default_value = "linear")]
    spacing: SpacingArg,
    #[arg(long, value_enum, default_value = "json")]
    format: DataFormat,
    /// Write to this file (atomically) instead of stdout.
    #[arg(long)]
    out: Option<PathBuf>,
}

#[derive(Debug, Clone, Copy, ValueEnum)]
enum SpacingArg {
    Linear,
    Log,
}

pub fn run(a: Args) -> Result<()> {
    let model = super::load_model(a.model.as_deref())?;
    let full = model.state_space(a.design.as_deref())?;
    let inputs: Vec<String> = if a.inputs.is_empty() {
        full.inputs.iter().map(|c| c.name.clone()).collect()
    } else {
        a.inputs.clone()
    };
    let outputs: Vec<String> = if a.outputs.is_empty() {
        full.outputs.iter().map(|c| c.name.clone()).collect()
    } else {
        a.outputs.clone()
    };
    let sys = full.select(&inputs, &outputs)?;
    let grid = grid(&a)?;
    let fr = freqresp(&sys, grid.freq_hz())?;
    let design = a
        .design
        .clone()
        .unwrap_or_else(|| model.design_names()[0].to_string());

    let text = match a.format {
        DataFormat::Json => {
            let mut responses = Vec::new();
            for (i, o) in fr.outputs.iter().enumerate() {
                for (j, u) in fr.inputs.iter().enumerate() {
                    let h: Vec<_> = (0..fr.freq_hz.len()).map(|k| fr.at(k, i, j)).collect();
                    responses.push(json!({
                        "input": u.name, "output": o.name, "unit": ratio_unit(o, u),
                        "re": h.iter().map(|z| z.re).collect::<Vec<_>>(),
                        "im": h.iter().map(|z| z.im).collect::<Vec<_>>(),
                    }));
                }
            }
            let doc = json!({"model": model.name, "design": design, "freq_hz": fr.freq_hz, "responses": responses});
            ensure_no_null(&doc, "$")?;
            serde_json::to_string_pretty(&doc).map_err(|e| Error::Numerical(e.to_string()))? + "\n"
        }
        DataFormat::Csv => {
            let mut s = String::from("freq_hz");
            for o in &fr.outputs {
                for u in &fr.inputs {
                    s.push_str(&format!(",{0}:{1}:re,{0}:{1}:im", o.name, u.name));
                }
            }
            s.push('\n');
            for (k, f) in fr.freq_hz.iter().enumerate() {
                s.push_str(&f.to_string());
                for i in 0..fr.outputs.len() {
                    for j in 0..fr.inputs.len() {
                        let z = fr.at(k, i, j);
                        s.push_str(&format!(",{},{}", z.re, z.im));
                    }
                }
                s.push('\n');
            }
            s
        }
    };
    super::emit(a.out.as_ref(), &text)
}

fn grid(a: &Args) -> Result<FrequencyGrid> {
    if !a.freq_hz.is_empty() {
        return FrequencyGrid::list(a.freq_hz.clone());
    }
    let missing = |name: &str| Error::InvalidArgument {
        name: name.to_string(),
        value: "(missing)".to_string(),
        rule: "give --freq-hz f1,f2,... or all of --fmin-hz, --fmax-hz and --points".to_string(),
    };
    let fmin = a.fmin_hz.ok_or_else(|| missing("--fmin-hz"))?;
    let fmax = a.fmax_hz.ok_or_else(|| missing("--fmax-hz"))?;
    let points = a.points.ok_or_else(|| missing("--points"))?;
    let spacing = match a.spacing {
        SpacingArg::Linear => Spacing::Linear,
        SpacingArg::Log => Spacing::Log,
    };
    FrequencyGrid::spaced(fmin, fmax, points, spacing)
}
