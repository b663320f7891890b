//! `ridelab report`: the coupled vs decoupled study written under `reports/`.

use std::path::PathBuf;

use ridelab::Result;
use ridelab_studies::time_domain::CONTROLLED_REPORT_DIR;
use ridelab_studies::{render_coupling_report, DEFAULT_REPORT_DIR};

/// Shown at the end of `ridelab report --help` (each is run by the tests).
pub const EXAMPLES: &str = "Examples:\n  ridelab report\n  ridelab report --model data/thuan_half_car.json --out reports/thuan\n  ridelab report --model data/full_car_seat.json";

#[derive(Debug, clap::Args)]
#[command(after_help = EXAMPLES)]
pub struct Args {
    #[command(flatten)]
    model: super::ModelArg,
    /// Output directory (default: reports/zhang2016 for the built-in car; with --model,
    /// reports/<model file name>, e.g. reports/my_car for my_car.json).
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Where the seeds' controlled suspensions (seed 003 semi-active half car, seed 002 active
    /// rig) are written, only without --model (default: `controlled_suspensions` beside --out,
    /// i.e. reports/controlled_suspensions).
    #[arg(long, value_name = "DIR")]
    controlled_out: Option<PathBuf>,
    /// Write into an existing directory that ridelab did not create (nothing is deleted), or
    /// replace a report of another model.
    #[arg(long)]
    force: bool,
}

pub fn run(a: Args) -> Result<()> {
    let model = a.model.load()?;
    // The built-in car's report is the paper's reproduction, reports/zhang2016; a model file's
    // report gets a directory of its own, named after the file (never the paper's).
    let out = match (&a.out, &a.model.path) {
        (Some(o), _) => o.clone(),
        (None, None) => PathBuf::from(DEFAULT_REPORT_DIR),
        (None, Some(p)) => {
            let stem = p
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .filter(|s| !s.is_empty() && !s.starts_with('.'))
                .ok_or_else(|| {
                    ridelab::Error::argument(
                        "--model",
                        p.display(),
                        "has no file name to name its report directory after: give --out DIR",
                    )
                })?;
            PathBuf::from("reports").join(stem)
        }
    };
    // refused before the minutes of work, not after
    ridelab::report::check_report_dir(&out, &model.name, a.force)?;
    if matches!(model.vehicle, ridelab::Vehicle::FullCar(_)) {
        eprintln!(
            "ridelab: computing modes, corner transmissibility and ride on two tracks at {} classes x {} speeds for '{}' ...",
            ridelab::report::full_car::RIDE_CLASSES.len(),
            ridelab::report::full_car::RIDE_SPEEDS_M_S.len(),
            ridelab::error::printable(&model.name)
        );
        let files = ridelab::report::write_full_car_report(&model, &out, a.force)?;
        say!(
            "wrote {} files to {}; open {}/index.html",
            files.len(),
            out.display(),
            out.display()
        );
        return Ok(());
    }
    if matches!(model.vehicle, ridelab::Vehicle::HalfCar(_)) {
        eprintln!(
            "ridelab: computing 3 designs x 6 indexes, modes, ride on 4 roads x 3 speeds and the time figures for '{}'{} ...",
            ridelab::error::printable(&model.name),
            if a.model.path.is_none() {
                ", and simulating seed 003's semi-active half car and seed 002's active rig"
            } else {
                ""
            }
        );
    }
    // The built-in car's report comes with the seeds' controlled suspensions: both are rendered
    // at once (their serial stretches overlap), then written one after the other.
    let builtin = a.model.path.is_none();
    let (coupling, controlled) = rayon::join(
        || render_coupling_report(&model),
        || builtin.then(ridelab_studies::render_controlled_report),
    );
    let (comparison, files) = coupling?;
    let controlled = controlled.transpose()?;
    let names = ridelab::report::write_rendered(&out, &files, &model.name, a.force)?;
    let written = ridelab_studies::WrittenReport {
        dir: out.clone(),
        files: names,
        comparison,
    };
    let m = &written.comparison.metrics;
    say!(
        "wrote {} files to {} (K_c = {:.4} kg m, dynamic index {:.4}); open {}/index.html",
        written.files.len(),
        written.dir.display(),
        m.coupling_coefficient,
        m.dynamic_index,
        written.dir.display()
    );
    if let Some(controlled) = controlled {
        let controlled_out = a.controlled_out.clone().unwrap_or_else(|| {
            let name = std::path::Path::new(CONTROLLED_REPORT_DIR)
                .file_name()
                .expect("a directory name");
            match out.parent() {
                Some(p) => p.join(name),
                None => PathBuf::from(name),
            }
        });
        if a.controlled_out.is_none() && out != std::path::Path::new(DEFAULT_REPORT_DIR) {
            // Not silently: the second report lands beside --out, not inside it.
            eprintln!(
                "ridelab: the seeds' controlled suspensions go beside --out, to {} (choose with --controlled-out)",
                controlled_out.display()
            );
        }
        let files = ridelab::report::write_rendered(
            &controlled_out,
            &controlled,
            ridelab_studies::CONTROLLED_REPORT_OF,
            a.force,
        )?;
        say!(
            "wrote {} files to {}; open {}/index.html",
            files.len(),
            controlled_out.display(),
            controlled_out.display()
        );
    }
    Ok(())
}
