//! Zhang et al. (2016), the coupling study: the half-car report (`ridelab report`, the
//! built-in default) — Fig. 7's transmissibility panels, the modes, the ride study, Figs. 6, 8
//! and 11 in time and, for the paper's own car, the claims ledger. Any half car gets the same
//! study; the paper's figures are only compared against on Table 1's car.

use std::path::{Path, PathBuf};

use ridelab::analysis::coupling::{
    compare_designs, DesignComparison, COUPLING_AMPLITUDE_M, EXCITED_INPUT,
};
use ridelab::analysis::modes::design_modes;
use ridelab::analysis::ride::ride_study;
use ridelab::lti::FrequencyGrid;
use ridelab::model::{Model, Vehicle};
use ridelab::report::{
    data, html, modes, ride, summary, write_rendered, RenderedFile, REPORT_FMAX_HZ, REPORT_POINTS,
};
use ridelab::{Error, Result};

use crate::fig7::fig7_panels;
use crate::{claims, time_domain};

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
    let cmp = compare_designs(&realised, &grid, COUPLING_AMPLITUDE_M)?;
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
    let ride_doc = serde_json::to_value(&study).map_err(Error::from)?;
    data::ensure_no_null(&ride_doc, "$")?;
    files.push((
        "ride.json".into(),
        (serde_json::to_string_pretty(&ride_doc).map_err(Error::from)? + "\n").into_bytes(),
    ));
    let doc = data::comparison_json(model, &cmp)?;
    let json = serde_json::to_string_pretty(&doc).map_err(Error::from)? + "\n";
    files.push(("data.json".into(), json.into_bytes()));
    let modes_doc = serde_json::json!({"model": model.name, "designs": all_modes});
    data::ensure_no_null(&modes_doc, "$")?;
    let modes_json = serde_json::to_string_pretty(&modes_doc).map_err(Error::from)? + "\n";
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
                (serde_json::to_string_pretty(&doc).map_err(Error::from)? + "\n").into_bytes(),
            ));
            (
                claims::claims_markdown(paper, &ledger),
                claims::claims_html(paper, &ledger),
            )
        }
        _ => (String::new(), String::new()),
    };
    let paper = is_zhang_table1(model);
    // what would decouple it: the answer beside the question the study asks
    let decoupling =
        ridelab::report::decoupling::decoupling_markdown(&ridelab::decouple::decouple(model)?);
    let summary = summary::summary_markdown(model, &cmp, &svg_names, paper)
        + &decoupling
        + &claims_md
        + &modes::modes_markdown(&all_modes, &mode_svg_names)
        + &ride::ride_markdown(&study, &ride_svg_names)
        + &time.markdown;
    files.push(("summary.md".into(), summary.into_bytes()));
    let modes_html = html::fragment_from_markdown(&decoupling)
        + &claims_html
        + &modes::modes_html(&all_modes, &mode_svgs)
        + &ride::ride_html(&study, &ride_svgs)
        + &time.html;
    files.push((
        "index.html".into(),
        html::index_html(model, &cmp, &panels, &modes_html, paper).into_bytes(),
    ));
    ridelab::report::strip_figure_data(&mut files);
    Ok((cmp, files))
}

/// True for the car of Zhang et al. (2016) Table 1 (the built-in model, or a file equal to it).
pub fn is_zhang_table1(model: &Model) -> bool {
    model.to_json().get("half_car") == Model::zhang2016().to_json().get("half_car")
}

/// Renders the report in memory and writes it into `dir` as a whole (created if missing).
/// See [`ridelab::report::write_rendered`] for what happens to an existing directory (`force`).
pub fn write_coupling_report(model: &Model, dir: &Path, force: bool) -> Result<WrittenReport> {
    let (comparison, files) = render_coupling_report(model)?;
    write_rendered(dir, &files, &model.name, force)?;
    Ok(WrittenReport {
        dir: dir.to_path_buf(),
        files: files.into_iter().map(|(n, _)| n).collect(),
        comparison,
    })
}
