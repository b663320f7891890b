//! Reports: the building blocks every report is made of — SVG panels, JSON and CSV data,
//! `summary.md` and a self-contained `index.html` — and the ride report of any model (`ride_report`). Every file is
//! rendered in memory first and then written atomically, so a failure never leaves a
//! half-written report. The seed papers' reports (Zhang et al.'s coupling study, the controlled
//! suspensions, Ali et al.'s study) and their claims ledgers are in the `ridelab-studies` crate.

pub mod data;
pub mod decoupling;
pub(crate) mod full_car;
pub mod html;
pub mod modes;
pub mod ride;
pub mod ride_report;
pub mod summary;
pub mod sweep_parts;
pub mod sweep_table;
pub mod time_table;
pub mod untrusted;

use std::path::Path;

use crate::atomic;
use crate::error::Result;
use crate::model::Model;

/// The report's frequency band and resolution: 0–20 Hz, 0.02 Hz steps (peaks are refined).
pub const REPORT_FMAX_HZ: f64 = 20.0;
/// Points of the report's grid.
pub const REPORT_POINTS: usize = 1001;

/// One report file rendered in memory: (file name, contents).
pub type RenderedFile = (String, Vec<u8>);

/// The report's files as written: every SVG without the data block its page carries (the page
/// reads values from it on hover; a figure file is for looking at, and stays light).
pub fn strip_figure_data(files: &mut [RenderedFile]) {
    for (name, bytes) in files.iter_mut() {
        if name.ends_with(".svg") {
            let svg = crate::plot::figure_data::without_data(&String::from_utf8_lossy(bytes));
            *bytes = svg.into_bytes();
        }
    }
}

/// Renders the ride report of any model ([`ride_report::render_ride_report`]) and writes it
/// into `dir` as a whole, as [`write_rendered`] does; returns the file names.
pub fn write_ride_report(
    model: &Model,
    opts: &ride_report::RideReportOptions,
    dir: &Path,
    force: bool,
) -> Result<Vec<String>> {
    let files = ride_report::render_ride_report(model, opts)?;
    atomic::write_report_dir(dir, &files, &model.name, force)?;
    Ok(files.into_iter().map(|(n, _)| n).collect())
}

/// Refuses, before any work, an output directory the report could not be written into (see
/// [`atomic::check_report_dir`]): a foreign one, or another model's report, without `force`.
pub fn check_report_dir(dir: &Path, of: &str, force: bool) -> Result<()> {
    atomic::check_report_dir(dir, of, force)
}

/// Writes rendered files into `dir` as a whole ([`atomic::write_report_dir`]), as the report of
/// `of` (a model's name); their names.
pub fn write_rendered(
    dir: &Path,
    files: &[RenderedFile],
    of: &str,
    force: bool,
) -> Result<Vec<String>> {
    atomic::write_report_dir(dir, files, of, force)?;
    Ok(files.iter().map(|(n, _)| n.clone()).collect())
}
