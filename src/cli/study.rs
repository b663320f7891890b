//! `ridelab study`: seed 001's 27-design quarter-car study written under `reports/`.

use std::path::PathBuf;

use ridelab::Result;
use ridelab_studies::ali2023::{write_ali2023_study, DEFAULT_STUDY_DIR};

/// Shown at the end of `ridelab study --help` (each is run by the tests).
pub const EXAMPLES: &str = "Examples:\n  ridelab study --out study";

#[derive(Debug, clap::Args)]
#[command(after_help = EXAMPLES)]
pub struct Args {
    /// Output directory.
    #[arg(long, value_name = "DIR", default_value = DEFAULT_STUDY_DIR)]
    out: PathBuf,
    /// Write into an existing directory that ridelab did not create (nothing is deleted).
    #[arg(long)]
    force: bool,
}

pub fn run(a: Args) -> Result<()> {
    let files = write_ali2023_study(&a.out, a.force)?;
    say!(
        "wrote {} files to {}; open {}/index.html",
        files.len(),
        a.out.display(),
        a.out.display()
    );
    Ok(())
}
