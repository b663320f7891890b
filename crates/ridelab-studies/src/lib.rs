//! The seed papers, reproduced on the ridelab library: their runs, reports, claims ledgers and
//! figures. Nothing in the library depends on this crate; the command line's `report` and
//! `study` commands and the benchmarks do.
//!
//! - [`zhang2016`]: Zhang et al. (2016), the half-car coupling study (the default report), and
//!   [`fig7`], its transmissibility panels.
//! - [`time_domain`]: the reports' time-domain sections — Zhang's Figs. 6, 8, 11, and the
//!   controlled suspensions of Thuan (seed 003) and Patil (seed 002); [`paper_runs`] are the
//!   runs behind them.
//! - [`ali2023`]: Ali et al.'s quarter-car parameter study.
//! - [`claims`]: each paper's claims ledger (`claims.json`).
//! - [`workloads`]: the standard benchmark workloads (`ridelab bench`, `cargo bench`).
#![deny(missing_docs)]

pub mod ali2023;
pub mod claims;
pub mod fig7;
pub mod paper_runs;
pub mod time_domain;
pub mod workloads;
pub mod zhang2016;

use std::path::Path;

use ridelab::model::Model;
use ridelab::report::{write_rendered, RenderedFile};
use ridelab::Result;

pub use zhang2016::{
    is_zhang_table1, render_coupling_report, write_coupling_report, WrittenReport,
    DEFAULT_REPORT_DIR,
};

/// Renders seed 003's and seed 002's controlled-suspension reproductions (built-in models) and
/// writes them into `dir` as a whole, like [`write_coupling_report`].
pub fn write_controlled_report(dir: &Path, force: bool) -> Result<Vec<String>> {
    write_rendered(
        dir,
        &render_controlled_report()?,
        CONTROLLED_REPORT_OF,
        force,
    )
}

/// What the controlled-suspension report is of (its directory's marker says so).
pub const CONTROLLED_REPORT_OF: &str = "the seed papers' controlled suspensions";

/// Seed 003's and seed 002's controlled-suspension reproductions, in memory.
pub fn render_controlled_report() -> Result<Vec<RenderedFile>> {
    time_domain::render_controlled_report(&Model::thuan(), &Model::patil2012())
}
