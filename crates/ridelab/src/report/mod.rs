//! Reports: the coupled vs decoupled study of Zhang et al. 2016 written as SVG panels, JSON and
//! CSV data, `summary.md` and a self-contained `index.html`. Every file is rendered in memory
//! first and then written atomically, so a failure never leaves a half-written report.

pub mod claims;
pub mod data;
pub mod full_car;
pub mod html;
pub mod modes;
pub mod ride;
pub mod study;
pub mod summary;
pub mod sweep_parts;
pub mod sweep_table;
pub mod time_domain;
pub mod time_table;
pub(crate) mod untrusted;

use std::path::{Path, PathBuf};

use crate::analysis::coupling::{
    compare_designs, DesignComparison, EXCITED_INPUT, ZHANG_AMPLITUDE_M,
};
use crate::analysis::modes::design_modes;
use crate::analysis::ride::ride_study;
use crate::atomic;
use crate::error::{Error, Result};
use crate::lti::FrequencyGrid;
use crate::model::{Model, Vehicle};
use crate::plot::transmissibility::fig7_panels;

/// The report's frequency band and resolution: 0–20 Hz, 0.02 Hz steps (peaks are refined).
pub const REPORT_FMAX_HZ: f64 = 20.0;
/// Points of the report's grid.
pub const REPORT_POINTS: usize = 1001;

/// The default output directory of `ridelab report`.
pub const DEFAULT_REPORT_DIR: &str = "reports/zhang2016";

/// What a report run produced.
#[derive(Debug, Clone)]
pub struct WrittenReport {
    /// Where it was written.
    pub dir: PathBuf,
    /// The files, relative to `dir`.
    pub files: Vec<String>,
    /// The design comparison it shows.
    pub comparison: DesignComparison,
}

/// One report file rendered in memory: (file name, contents).
pub type RenderedFile = (String, Vec<u8>);

/// All report files, rendered in memory, with the comparison they show.
pub fn render_coupling_report(model: &Model) -> Result<(DesignComparison, Vec<RenderedFile>)> {
    let Vehicle::HalfCar(h) = &model.vehicle else {
        return Err(Error::argument(
            "model",
            &model.name,
            format!(
                "the coupling report needs a half car (this model is a {}; a full car gets the full-car report, other vehicles their numbers from modes, freqresp, rms and simulate)",
                model.kind()
            ),
        ));
    };
    // every design realised once: the comparison, the modes, the ride study and the time runs share them
    let realised = model.realise()?;
    let grid = FrequencyGrid::linear(0.0, REPORT_FMAX_HZ, REPORT_POINTS)?;
    let cmp = compare_designs(&realised, &grid, ZHANG_AMPLITUDE_M)?;
    let panels = fig7_panels(&cmp, is_zhang_table1(model))?;
    let mut files: Vec<RenderedFile> = Vec::new();
    let svg_names: Vec<String> = panels
        .iter()
        .map(|p| format!("{}.svg", p.file_stem))
        .collect();
    for (p, name) in panels.iter().zip(&svg_names) {
        files.push((name.clone(), p.svg.clone().into_bytes()));
    }
    let all_modes = design_modes(&realised)?;
    let mode_svgs = modes::modes_svgs(&realised, &all_modes, (EXCITED_INPUT, "body_disp"))?;
    for (name, svg) in &mode_svgs {
        files.push((name.clone(), svg.clone().into_bytes()));
    }
    let mode_svg_names: Vec<String> = mode_svgs.iter().map(|(n, _)| n.clone()).collect();
    let study = ride_study(&realised, Some(h.wheelbase_m()))?;
    let ride_svgs = ride::ride_svgs(&study)?;
    for (name, svg) in &ride_svgs {
        files.push((name.clone(), svg.clone().into_bytes()));
    }
    let ride_svg_names: Vec<String> = ride_svgs.iter().map(|(n, _)| n.clone()).collect();
    let ride_doc = serde_json::to_value(&study).map_err(|e| Error::Numerical(e.to_string()))?;
    data::ensure_no_null(&ride_doc, "$")?;
    files.push((
        "ride.json".into(),
        (serde_json::to_string_pretty(&ride_doc).map_err(|e| Error::Numerical(e.to_string()))?
            + "\n")
            .into_bytes(),
    ));
    let doc = data::comparison_json(model, &cmp)?;
    let json =
        serde_json::to_string_pretty(&doc).map_err(|e| Error::Numerical(e.to_string()))? + "\n";
    files.push(("data.json".into(), json.into_bytes()));
    let modes_doc = serde_json::json!({"model": model.name, "designs": all_modes});
    data::ensure_no_null(&modes_doc, "$")?;
    let modes_json = serde_json::to_string_pretty(&modes_doc)
        .map_err(|e| Error::Numerical(e.to_string()))?
        + "\n";
    files.push(("modes.json".into(), modes_json.into_bytes()));
    files.push((
        "indexes.csv".into(),
        data::comparison_csv(&cmp).into_bytes(),
    ));
    let time = time_domain::zhang_section(&realised, &cmp)?;
    files.extend(time.files.iter().cloned());
    // the ledger holds the paper's statements, so only for the paper's own car
    let (claims_md, claims_html) = match (is_zhang_table1(model), time.runsets.as_slice()) {
        (true, [fig6, fig8, fig11]) => {
            let paper = "Zhang et al. (2016)";
            let ledger = claims::zhang2016(&claims::ZhangEvidence {
                comparison: &cmp,
                modes: &all_modes,
                fig6,
                fig8,
                fig11,
            });
            let doc = claims::claims_json(&[(paper, &ledger)]);
            data::ensure_no_null(&doc, "$")?;
            files.push((
                "claims.json".into(),
                (serde_json::to_string_pretty(&doc)
                    .map_err(|e| Error::Numerical(e.to_string()))?
                    + "\n")
                    .into_bytes(),
            ));
            (
                claims::claims_markdown(paper, &ledger),
                claims::claims_html(paper, &ledger),
            )
        }
        _ => (String::new(), String::new()),
    };
    let summary = summary::summary_markdown(model, &cmp, &svg_names)
        + &claims_md
        + &modes::modes_markdown(&all_modes, &mode_svg_names)
        + &ride::ride_markdown(&study, &ride_svg_names)
        + &time.markdown;
    files.push(("summary.md".into(), summary.into_bytes()));
    let modes_html = claims_html
        + &modes::modes_html(&all_modes, &mode_svgs)
        + &ride::ride_html(&study, &ride_svgs)
        + &time.html;
    files.push((
        "index.html".into(),
        html::index_html(model, &cmp, &panels, &modes_html).into_bytes(),
    ));
    Ok((cmp, files))
}

/// True for the car of Zhang et al. (2016) Table 1 (the built-in model, or a file equal to it).
pub fn is_zhang_table1(model: &Model) -> bool {
    model.to_json().get("half_car") == Model::zhang2016().to_json().get("half_car")
}

/// Renders the report in memory and writes it into `dir` as a whole (created if missing).
/// See [`atomic::write_report_dir`] for what happens to an existing directory (`force`).
pub fn write_coupling_report(model: &Model, dir: &Path, force: bool) -> Result<WrittenReport> {
    let (comparison, files) = render_coupling_report(model)?;
    atomic::write_report_dir(dir, &files, &model.name, force)?;
    Ok(WrittenReport {
        dir: dir.to_path_buf(),
        files: files.into_iter().map(|(n, _)| n).collect(),
        comparison,
    })
}

/// Renders the full-car report ([`full_car::render_full_car_report`]) and writes it into `dir`
/// as a whole, like [`write_coupling_report`]; returns the file names.
pub fn write_full_car_report(model: &Model, dir: &Path, force: bool) -> Result<Vec<String>> {
    let files = full_car::render_full_car_report(model)?;
    atomic::write_report_dir(dir, &files, &model.name, force)?;
    Ok(files.into_iter().map(|(n, _)| n).collect())
}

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
