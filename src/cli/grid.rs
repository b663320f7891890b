//! The frequency-grid options shared by `freqresp` and `bode`.

use clap::ValueEnum;

use ridelab::lti::{FrequencyGrid, Spacing};
use ridelab::{Error, Result};

#[derive(Debug, Clone, clap::Args)]
pub struct GridArgs {
    /// Explicit frequencies in Hz, comma separated.
    #[arg(long = "freq-hz", value_name = "HZ", value_delimiter = ',', allow_negative_numbers = true, conflicts_with_all = ["fmin_hz", "fmax_hz", "points"])]
    pub freq_hz: Vec<f64>,
    /// Lowest frequency of a spaced grid, Hz.
    #[arg(long = "fmin-hz", value_name = "HZ", allow_negative_numbers = true)]
    pub fmin_hz: Option<f64>,
    /// Highest frequency of a spaced grid, Hz.
    #[arg(long = "fmax-hz", value_name = "HZ", allow_negative_numbers = true)]
    pub fmax_hz: Option<f64>,
    /// Number of grid points.
    #[arg(long, value_name = "N")]
    pub points: Option<usize>,
    /// Grid spacing.
    #[arg(long, value_enum)]
    pub spacing: Option<SpacingArg>,
}

#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum SpacingArg {
    Linear,
    Log,
}

impl GridArgs {
    /// The grid; `defaults` = (fmin, fmax, points, spacing) fills what is missing, or, if
    /// `None`, a missing value is an error.
    pub fn grid(&self, defaults: Option<(f64, f64, usize, Spacing)>) -> Result<FrequencyGrid> {
        if !self.freq_hz.is_empty() {
            return FrequencyGrid::list(self.freq_hz.clone());
        }
        let missing = |name: &str| Error::InvalidArgument {
            name: name.to_string(),
            value: "(missing)".to_string(),
            rule: "give --freq-hz f1,f2,... or all of --fmin-hz, --fmax-hz and --points"
                .to_string(),
        };
        let pick =
            |v: Option<f64>, d: Option<f64>, name: &str| v.or(d).ok_or_else(|| missing(name));
        let fmin = pick(self.fmin_hz, defaults.map(|d| d.0), "--fmin-hz")?;
        let fmax = pick(self.fmax_hz, defaults.map(|d| d.1), "--fmax-hz")?;
        let points = self
            .points
            .or(defaults.map(|d| d.2))
            .ok_or_else(|| missing("--points"))?;
        let spacing = match self.spacing {
            Some(SpacingArg::Linear) => Spacing::Linear,
            Some(SpacingArg::Log) => Spacing::Log,
            None => defaults.map_or(Spacing::Linear, |d| d.3),
        };
        FrequencyGrid::spaced(fmin, fmax, points, spacing)
    }
}
