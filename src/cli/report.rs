//! `ridelab report`: the built-in car's coupling study (with the seeds' controlled
//! suspensions) written under `reports/`, or a model file's ride report.

use std::path::PathBuf;

use ridelab::Result;
use ridelab_studies::time_domain::CONTROLLED_REPORT_DIR;
use ridelab_studies::{render_coupling_report, DEFAULT_REPORT_DIR};

/// Shown at the end of `ridelab report --help` (each is run by the tests).
pub const EXAMPLES: &str = "Examples:\n  ridelab report\n  ridelab report --model data/full_car_seat.json\n  ridelab report --model data/truck_3axle_cab.json --fmax-hz 30\n  ridelab report --model data/thuan_half_car.json --out reports/thuan\n  ridelab report --model data/thuan_half_car.json --coupling-study --out reports/thuan_coupling";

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
    /// A model file's ride report: the transmissibility band's upper end, Hz.
    #[arg(long, value_name = "HZ", default_value_t = 20.0)]
    fmax_hz: f64,
    /// A model file's ride report: the suspension travel a 3σ excursion is held against, m.
    #[arg(long, value_name = "M", default_value_t = 0.10)]
    travel_limit_m: f64,
    /// A model file's ride report: the speed of its budgets, PSDs and coherence figure, m/s.
    #[arg(long, value_name = "V", default_value_t = 20.0)]
    speed_m_s: f64,
    /// A half-car model file: write Zhang et al.'s coupling study of it (coupled, dual damper,
    /// ideal decoupled; Fig. 7 style) instead of its ride report.
    #[arg(long)]
    coupling_study: bool,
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
    let builtin = a.model.path.is_none();
    let ride_options_given = a.fmax_hz != 20.0 || a.travel_limit_m != 0.10 || a.speed_m_s != 20.0;
    if builtin && ride_options_given {
        return Err(ridelab::Error::argument(
            "--fmax-hz/--travel-limit-m/--speed-m-s",
            "given without --model",
            "they shape a model file's ride report; the built-in car's report is the paper's reproduction (0–20 Hz): give --model FILE",
        ));
    }
    let half_car = matches!(model.vehicle, ridelab::Vehicle::HalfCar(_));
    if a.coupling_study && !half_car {
        return Err(ridelab::Error::argument(
            "--coupling-study",
            model.kind(),
            "the coupling study compares half-car designs: give a half_car model, or leave it out for the ride report",
        ));
    }
    if !builtin && !a.coupling_study {
        let opts = ridelab::report::ride_report::RideReportOptions {
            fmax_hz: a.fmax_hz,
            travel_limit_m: a.travel_limit_m,
            speed_m_s: a.speed_m_s,
            ..Default::default()
        };
        opts.check()?;
        eprintln!(
            "ridelab: computing modes, transmissibility, ride on {} classes x {} speeds, budgets{} for '{}' ...",
            ridelab::report::ride_report::RIDE_CLASSES.len(),
            ridelab::report::ride_report::COMFORT_SPEEDS_M_S.len(),
            if model.on_two_tracks() {
                " and the left/right coherence"
            } else {
                ""
            },
            ridelab::error::printable(&model.name)
        );
        let files = ridelab::report::write_ride_report(&model, &opts, &out, a.force)?;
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
