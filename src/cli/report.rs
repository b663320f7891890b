//! `ridelab report`: the coupled vs decoupled study written under `reports/`.

use std::path::PathBuf;

use ridelab::report::{write_coupling_report, DEFAULT_REPORT_DIR};
use ridelab::Result;

#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    model: super::ModelArg,
    /// Output directory.
    #[arg(long, default_value = DEFAULT_REPORT_DIR)]
    out: PathBuf,
    /// Write into an existing directory that ridelab did not create (nothing is deleted).
    #[arg(long)]
    force: bool,
}

pub fn run(a: Args) -> Result<()> {
    let model = a.model.load()?;
    if matches!(model.vehicle, ridelab::Vehicle::HalfCar(_)) {
        eprintln!(
            "ridelab: computing 3 designs x 6 indexes, modes and ride on 4 roads x 3 speeds for '{}' ...",
            model.name
        );
    }
    let written = write_coupling_report(&model, &a.out, a.force)?;
    let m = &written.comparison.metrics;
    println!(
        "wrote {} files to {} (K_c = {:.4} kg m, dynamic index {:.4}); open {}/index.html",
        written.files.len(),
        written.dir.display(),
        m.coupling_coefficient,
        m.dynamic_index,
        written.dir.display()
    );
    Ok(())
}
