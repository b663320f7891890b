//! `ridelab bode`: magnitude and phase of one channel as an SVG (and optionally the data).

use ridelab::{Input, Output};
use std::path::PathBuf;

use clap::ValueEnum;

use ridelab::analysis::bode::bode;
use ridelab::lti::Spacing;
use ridelab::plot::bode::bode_svg;
use ridelab::report::data::ensure_no_null;
use ridelab::{atomic, Error, Result};

use super::grid::GridArgs;

/// Shown at the end of `ridelab bode --help` (each is run by the tests).
pub const EXAMPLES: &str = "Examples:\n  ridelab bode --input road_front --output pitch_accel --design all --out bode.svg --data bode.json";

#[derive(Debug, clap::Args)]
#[command(after_help = EXAMPLES)]
#[command(
    mut_arg("fmin_hz", |a| a.help("Lowest frequency of a spaced grid, Hz [default: 0.1]")),
    mut_arg("fmax_hz", |a| a.help("Highest frequency of a spaced grid, Hz [default: 20]")),
    mut_arg("points", |a| a.help("Number of grid points [default: 400]")),
    mut_arg("spacing", |a| a.help("Grid spacing [default: log]"))
)]
pub struct Args {
    #[command(flatten)]
    model: super::ModelArg,
    /// Design; `all` overlays every design of the model.
    #[arg(long, value_name = "NAME")]
    design: Option<String>,
    /// Input channel, e.g. road_front.
    #[arg(long, value_name = "NAME")]
    input: String,
    /// Output channel, e.g. pitch_accel.
    #[arg(long, value_name = "NAME")]
    output: String,
    /// Grid (default 0.1–20 Hz, 400 log-spaced points).
    #[command(flatten)]
    grid: GridArgs,
    /// Frequency axis of the plot.
    #[arg(long, value_enum, default_value = "log")]
    axis: Axis,
    /// The SVG file to write.
    #[arg(long, value_name = "FILE")]
    out: PathBuf,
    /// Also write the Bode data as JSON here.
    #[arg(long, value_name = "FILE")]
    data: Option<PathBuf>,
}

#[derive(Debug, Clone, Copy, ValueEnum)]
enum Axis {
    Log,
    Linear,
}

pub fn run(a: Args) -> Result<()> {
    super::require_extension(&a.out, "--out", "svg")?;
    let model = a.model.load()?;
    let grid = a.grid.grid(Some((0.1, 20.0, 400, Spacing::Log)))?;
    let designs: Vec<String> = match a.design.as_deref() {
        Some("all") => model.design_names().iter().map(|s| s.to_string()).collect(),
        Some(d) => vec![d.to_string()],
        None => vec![model.design_names()[0].to_string()],
    };
    let mut data = Vec::new();
    for d in &designs {
        let sys = model.state_space(Some(d))?;
        data.push((
            d.clone(),
            bode(&sys, Output(&a.output), Input(&a.input), grid.freq_hz())?,
        ));
    }
    let log_axis = matches!(a.axis, Axis::Log);
    if log_axis && grid.freq_hz().iter().any(|&f| f <= 0.0) {
        return Err(Error::InvalidArgument {
            name: "--axis".into(),
            value: "log".into(),
            rule:
                "a logarithmic axis needs every frequency > 0 (use --axis linear or --fmin-hz > 0)"
                    .into(),
        });
    }
    let curves: Vec<(String, &_)> = data.iter().map(|(d, b)| (d.clone(), b)).collect();
    let svg = bode_svg(&curves, log_axis)?;
    let mut files: Vec<(&std::path::Path, Vec<u8>)> = vec![(a.out.as_path(), svg.into_bytes())];
    if let Some(p) = &a.data {
        let v = serde_json::json!({"model": model.name, "bode": data.iter().map(|(d, b)| serde_json::json!({"design": d, "data": b})).collect::<Vec<_>>()});
        ensure_no_null(&v, "$")?;
        let text = serde_json::to_string_pretty(&v).map_err(Error::from)? + "\n";
        files.push((p.as_path(), text.into_bytes()));
    }
    // one run's outputs are all written or none
    let staged: Vec<(&std::path::Path, &[u8])> =
        files.iter().map(|(p, b)| (*p, b.as_slice())).collect();
    atomic::write_all(&staged)?;
    say!("wrote {}", a.out.display());
    Ok(())
}
