//! `ridelab freqresp`: complex responses of chosen channels on a grid, JSON or CSV.

use std::path::PathBuf;

use serde_json::json;

use ridelab::channel::ratio_unit;
use ridelab::lti::{freqresp_with, ResponsePath};
use ridelab::report::data::ensure_no_null;
use ridelab::{Error, Result};

use super::grid::GridArgs;
use super::DataFormat;

#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    model: super::ModelArg,
    /// Design (half car: coupled, dual_damper, ideal_decoupled; quarter car: passive).
    #[arg(long)]
    design: Option<String>,
    /// Inputs, comma separated (default: all).
    #[arg(long, value_delimiter = ',')]
    inputs: Vec<String>,
    /// Outputs, comma separated (default: all).
    #[arg(long, value_delimiter = ',')]
    outputs: Vec<String>,
    #[command(flatten)]
    grid: GridArgs,
    /// Output format.
    #[arg(long, value_enum, default_value = "json")]
    format: DataFormat,
    /// Computation path: auto (modal when the eigenvectors are well conditioned, else
    /// Hessenberg), or force one; lu is the reference (one complex LU per frequency).
    #[arg(
        long = "path",
        id = "response_path",
        value_enum,
        default_value = "auto"
    )]
    response_path: PathArg,
    /// Write to this file (atomically) instead of stdout.
    #[arg(long)]
    out: Option<PathBuf>,
}

pub fn run(a: Args) -> Result<()> {
    let model = a.model.load()?;
    let full = model.state_space(a.design.as_deref())?;
    let inputs: Vec<String> = if a.inputs.is_empty() {
        full.inputs.iter().map(|c| c.name.to_string()).collect()
    } else {
        a.inputs.clone()
    };
    let outputs: Vec<String> = if a.outputs.is_empty() {
        full.outputs.iter().map(|c| c.name.to_string()).collect()
    } else {
        a.outputs.clone()
    };
    let sys = full.select(&inputs, &outputs)?;
    let grid = a.grid.grid(None)?;
    let fr = freqresp_with(&sys, grid.freq_hz(), a.response_path.into())?;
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
            let doc = json!({"model": model.name, "design": design, "freq_hz": fr.freq_hz, "responses": responses,
                "accuracy": fr.accuracy});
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

#[derive(Debug, Clone, Copy, clap::ValueEnum)]
pub enum PathArg {
    Auto,
    Modal,
    Hessenberg,
    Lu,
}

impl From<PathArg> for ResponsePath {
    fn from(p: PathArg) -> Self {
        match p {
            PathArg::Auto => ResponsePath::Auto,
            PathArg::Modal => ResponsePath::Modal,
            PathArg::Hessenberg => ResponsePath::Hessenberg,
            PathArg::Lu => ResponsePath::Lu,
        }
    }
}
