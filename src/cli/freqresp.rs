//! `ridelab freqresp`: complex responses of chosen channels on a grid, JSON or CSV.

use std::path::PathBuf;

use std::fmt::Write as _;

use faer::c64;

use ridelab::channel::ratio_unit;
use ridelab::lti::{freqresp_blocks, ResponseAccuracy, ResponsePath};
use ridelab::{Error, Result};

use super::grid::GridArgs;
use super::DataFormat;

/// Shown at the end of `ridelab freqresp --help` (each is run by the tests).
pub const EXAMPLES: &str = "Examples:\n  ridelab freqresp --outputs body_accel --inputs road_front --fmin-hz 0.5 --fmax-hz 20 --points 200 --format csv\n  ridelab freqresp --model data/ali2023_quarter_car.json --freq-hz 1,1.5,10 --out h.json";

#[derive(Debug, clap::Args)]
#[command(after_help = EXAMPLES)]
#[command(
    mut_arg("fmin_hz", |a| a.help("Lowest frequency of a spaced grid, Hz (with --fmax-hz and --points)")),
    mut_arg("spacing", |a| a.help("Grid spacing [default: linear]"))
)]
pub struct Args {
    #[command(flatten)]
    model: super::ModelArg,
    /// Design (half car: coupled, dual_damper, ideal_decoupled; quarter car: passive).
    #[arg(long, value_name = "NAME")]
    design: Option<String>,
    /// Inputs, comma separated (default: all).
    #[arg(long, value_name = "NAMES", value_delimiter = ',')]
    inputs: Vec<String>,
    /// Outputs, comma separated (default: all).
    #[arg(long, value_name = "NAMES", value_delimiter = ',')]
    outputs: Vec<String>,
    #[command(flatten)]
    grid: GridArgs,
    /// Output format.
    #[arg(long, value_enum, default_value = "json")]
    format: DataFormat,
    /// Computation path: auto (the direct second-order solve of the model's M, C, K, one
    /// DOF-sized LU per frequency; for a system closed by feedback, modal when the
    /// eigenvectors are well conditioned, else Hessenberg), or force one; lu is one complex
    /// LU of jωI − A per frequency.
    #[arg(
        long = "path",
        value_name = "PATH",
        id = "response_path",
        value_enum,
        default_value = "auto"
    )]
    response_path: PathArg,
    /// Write to this file (atomically) instead of stdout.
    #[arg(long, value_name = "FILE")]
    out: Option<PathBuf>,
}

pub fn run(a: Args) -> Result<()> {
    let model = a.model.load()?;
    let full = model.state_space(a.design.as_deref())?;
    let inputs: Vec<String> = if a.inputs.is_empty() {
        full.inputs().iter().map(|c| c.name.to_string()).collect()
    } else {
        a.inputs.clone()
    };
    let outputs: Vec<String> = if a.outputs.is_empty() {
        full.outputs().iter().map(|c| c.name.to_string()).collect()
    } else {
        a.outputs.clone()
    };
    let sys = full.select(&inputs, &outputs)?;
    let grid = a.grid.grid(None)?;
    let design = a
        .design
        .clone()
        .unwrap_or_else(|| model.design_names()[0].to_string());
    let (ny, nu) = (sys.outputs().len(), sys.inputs().len());
    let path: ResponsePath = a.response_path.into();
    let mut out = super::Output::open(a.out.as_ref())?;
    match a.format {
        DataFormat::Csv => {
            // Streams: memory for one block, any number of points.
            let mut head = String::from("freq_hz");
            for o in sys.outputs() {
                for u in sys.inputs() {
                    head.push_str(&format!(",{0}:{1}:re,{0}:{1}:im", o.name, u.name));
                }
            }
            head.push('\n');
            out.put(&head)?;
            // Rows leave in pieces of about TEXT_PIECE bytes: the text held is one piece and
            // one row, whatever the block (the library sizes blocks on that promise).
            const TEXT_PIECE: usize = 1 << 20;
            let mut text = String::new();
            freqresp_blocks(&sys, grid.freq_hz(), path, |freq, values| {
                for (f, row) in freq.iter().zip(values.chunks(ny * nu)) {
                    let _ = write!(text, "{f}");
                    for z in row {
                        let _ = write!(text, ",{},{}", z.re, z.im);
                    }
                    text.push('\n');
                    if text.len() >= TEXT_PIECE {
                        out.put(&text)?;
                        text.clear();
                    }
                }
                out.put(&text)?;
                text.clear();
                Ok(!out.closed())
            })?;
        }
        DataFormat::Json => {
            // The layout is per channel, so the values are held (16 bytes each), the text is not.
            let bytes = 16.0 * (grid.len() * ny * nu) as f64 + 8.0 * grid.len() as f64;
            ridelab::budget::check_memory(
                &format!(
                    "a JSON response of {} points x {} channels",
                    grid.len(),
                    ny * nu
                ),
                bytes,
                "--points",
                grid.len(),
            )
            .map_err(|e| {
                e.or_else_hint(", or use --format csv (it streams any number of points)")
            })?;
            let mut values = Vec::with_capacity(grid.len() * ny * nu);
            let accuracy = freqresp_blocks(&sys, grid.freq_hz(), path, |_, v| {
                values.extend_from_slice(v);
                Ok(true)
            })?;
            write_json(
                &mut out,
                &model.name,
                &design,
                &sys,
                grid.freq_hz(),
                &values,
                &accuracy,
            )?;
        }
    }
    out.finish()
}

/// The JSON document, written as it is formatted: `{model, design, freq_hz, responses:
/// [{input, output, unit, re, im}], accuracy}` (values row-major `[frequency][output][input]`).
fn write_json(
    out: &mut super::Output,
    model: &str,
    design: &str,
    sys: &ridelab::StateSpace,
    freq_hz: &[f64],
    values: &[c64],
    accuracy: &ResponseAccuracy,
) -> Result<()> {
    let (ny, nu) = (sys.outputs().len(), sys.inputs().len());
    let mut text = format!(
        "{{\n  \"model\": {},\n  \"design\": {},\n  \"freq_hz\": ",
        js(model),
        js(design)
    );
    numbers(out, &mut text, freq_hz.iter().copied(), "  ")?;
    text.push_str(",\n  \"responses\": [");
    for i in 0..ny {
        for j in 0..nu {
            let (o, u) = (&sys.outputs()[i], &sys.inputs()[j]);
            text.push_str(if i + j == 0 { "\n" } else { ",\n" });
            let _ = write!(
                text,
                "    {{\n      \"input\": {},\n      \"output\": {},\n      \"unit\": {},\n      \"re\": ",
                js(&u.name),
                js(&o.name),
                js(&ratio_unit(o, u))
            );
            let at = move |k: usize| values[(k * ny + i) * nu + j];
            numbers(
                out,
                &mut text,
                (0..freq_hz.len()).map(|k| at(k).re),
                "      ",
            )?;
            text.push_str(",\n      \"im\": ");
            numbers(
                out,
                &mut text,
                (0..freq_hz.len()).map(|k| at(k).im),
                "      ",
            )?;
            text.push_str("\n    }");
            if out.closed() {
                return Ok(());
            }
        }
    }
    let _ = write!(text, "\n  ],\n  \"accuracy\": {}\n}}\n", js(accuracy));
    out.put(&text)
}

/// A JSON array of finite numbers (serde_json's formatting), flushed to `out` as it grows.
fn numbers(
    out: &mut super::Output,
    text: &mut String,
    xs: impl Iterator<Item = f64>,
    indent: &str,
) -> Result<()> {
    text.push('[');
    let mut first = true;
    for x in xs {
        if !x.is_finite() {
            return Err(Error::Numerical(format!("non-finite response value {x}")));
        }
        text.push_str(if first { "\n  " } else { ",\n  " });
        text.push_str(indent);
        first = false;
        let _ = write!(text, "{}", serde_json::Number::from_f64(x).expect("finite"));
        if text.len() > 1 << 16 {
            out.put(text)?;
            text.clear();
        }
    }
    if !first {
        text.push('\n');
        text.push_str(indent);
    }
    text.push(']');
    Ok(())
}

/// A small value of the document (a string, the accuracy block) as serde_json writes it.
fn js<T: serde::Serialize + ?Sized>(v: &T) -> String {
    serde_json::to_string(v).unwrap_or_else(|_| "null".into())
}

#[derive(Debug, Clone, Copy, clap::ValueEnum)]
pub enum PathArg {
    Auto,
    Modal,
    Hessenberg,
    Lu,
    SecondOrder,
}

impl From<PathArg> for ResponsePath {
    fn from(p: PathArg) -> Self {
        match p {
            PathArg::Auto => ResponsePath::Auto,
            PathArg::Modal => ResponsePath::Modal,
            PathArg::Hessenberg => ResponsePath::Hessenberg,
            PathArg::Lu => ResponsePath::Lu,
            PathArg::SecondOrder => ResponsePath::SecondOrder,
        }
    }
}
