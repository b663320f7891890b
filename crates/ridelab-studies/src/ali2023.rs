//! Seed 001's parameter study (Ali, Faraj, Mohammed 2023) as a built-in report: the 27-design
//! sweep of spring rate × damping × unsprung mass on its quarter car, the effect of each parameter
//! on the body-acceleration and tyre-deflection transmissibility, main effects on the random-road
//! RMS, and the comfort / road-holding / travel trade-off with the Pareto front marked. The sweep
//! itself lives in `sweep`; this module only renders it.

use ridelab::channel::{Input, Output};
use ridelab::report::untrusted::{md_code, md_text};
use std::fmt::Write as _;
use std::path::Path;

use ridelab::analysis::transmissibility::magnitude;
use ridelab::atomic;
use ridelab::error::{Error, Result};
use ridelab::lti::FrequencyGrid;
use ridelab::model::variation::ModelTemplate;
use ridelab::model::Model;
use ridelab::plot::line_chart::{render_stacked_svg, LineChart, Series};
use ridelab::plot::scatter::{render_scatter_svg, Scatter};
use ridelab::report::sweep_table::sweep_csv;
use ridelab::report::RenderedFile;
use ridelab::road::RoadSpectrum;
use ridelab::sweep::{
    grid_points, pareto_front, Cell, MetricOptions, MetricSet, Outcome, Sweep, Variation,
};

/// The default output directory of `ridelab study`.
pub const DEFAULT_STUDY_DIR: &str = "reports/ali2023_study";

/// The study's three parameters and their levels (the paper's values).
pub const ALI2023_LEVELS: [(&str, &str, [f64; 3]); 3] = [
    (
        "quarter_car.spring_stiffness_n_per_m",
        "spring rate k_s, N/m",
        [17_000.0, 20_000.0, 23_000.0],
    ),
    (
        "quarter_car.damping_n_s_per_m",
        "damping c_s, N s/m",
        [1_050.0, 1_250.0, 1_450.0],
    ),
    (
        "quarter_car.unsprung_mass_kg",
        "unsprung mass m_u, kg",
        [55.0, 75.0, 95.0],
    ),
];

/// The road of the RMS metrics.
pub const STUDY_ROAD_CLASS: char = 'C';
/// The speed of the RMS metrics, m/s.
pub const STUDY_SPEED_M_S: f64 = 20.0;

/// The model the study varies: `data/ali2023_quarter_car.json`.
pub fn ali2023_model() -> Result<Model> {
    Model::from_json_str(
        include_str!("../../../data/ali2023_quarter_car.json"),
        "data/ali2023_quarter_car.json",
    )
}

/// The 27-design sweep (the first parameter varies slowest).
pub fn ali2023_sweep(model: &Model) -> Result<Sweep> {
    let vars: Vec<Variation> = ALI2023_LEVELS
        .iter()
        .map(|(key, _, v)| Variation::Grid {
            key: key.to_string(),
            start: v[0],
            stop: v[2],
            count: 3,
        })
        .collect();
    Ok(Sweep {
        template: ModelTemplate::new(model, "data/ali2023_quarter_car.json"),
        keys: vars.iter().map(|v| v.key().to_string()).collect(),
        points: grid_points(&vars)?,
        design: None,
        options: MetricOptions {
            metrics: MetricSet {
                modes: true,
                peaks: true,
                rms: true,
                coupling: false,
            },
            freq_hz: FrequencyGrid::linear(0.1, 20.0, 400)?.freq_hz().to_vec(),
            road: RoadSpectrum::class(STUDY_ROAD_CLASS)?,
            speed_m_s: STUDY_SPEED_M_S,
            road_model: ridelab::analysis::random_response::RoadModel::Default(
                ridelab::road::Coherence::Isotropic,
            ),
            time: None,
        },
    })
}

/// One design's metric by column name.
fn metric(row: &[ridelab::sweep::Column], name: &str) -> Result<f64> {
    row.iter()
        .find(|c| c.name == name)
        .and_then(|c| match c.value {
            Cell::Num(v) => Some(v),
            _ => None,
        })
        .ok_or_else(|| Error::Numerical(format!("study: no metric '{name}'")))
}

/// The objectives of the trade-off (all minimised): comfort, road holding, travel.
pub const OBJECTIVES: [&str; 3] = ["rms_body_accel", "rms_tyre_deflection", "rms_travel"];

/// Per design: its parameter values and the three objectives.
#[derive(Debug, Clone)]
pub struct StudyRow {
    /// The design's parameter values.
    pub values: Vec<f64>,
    /// Its three objectives (lower is better).
    pub objectives: [f64; 3],
}

/// Runs the sweep and returns the rows, the Pareto front (indices) and the CSV text.
pub fn run_ali2023(model: &Model) -> Result<(Vec<StudyRow>, Vec<usize>, String)> {
    let sweep = ali2023_sweep(model)?;
    let outcomes = sweep.run(0..sweep.points.len(), &|| {});
    let mut rows = Vec::new();
    for o in &outcomes {
        match o {
            Outcome::Done { values, row, .. } => rows.push(StudyRow {
                values: values.clone(),
                objectives: [
                    metric(row, OBJECTIVES[0])?,
                    metric(row, OBJECTIVES[1])?,
                    metric(row, OBJECTIVES[2])?,
                ],
            }),
            Outcome::Invalid { index, reason, .. } => {
                return Err(Error::Numerical(format!("study design {index}: {reason}")))
            }
        }
    }
    let front = pareto_front(
        &rows
            .iter()
            .map(|r| r.objectives.to_vec())
            .collect::<Vec<_>>(),
    );
    let csv = sweep_csv(&sweep.keys, &outcomes, true);
    Ok((rows, front, csv))
}

fn short_label(v: &[f64]) -> String {
    format!("{:.0}/{:.0}/{:.0}", v[0] / 1000.0, v[1], v[2])
}

/// How the study's paper is cited in its claims ledger.
const ALI_PAPER: &str = "Ali, Faraj and Mohammed (2023)";

/// Every study file rendered in memory.
pub fn render_ali2023_study(model: &Model) -> Result<Vec<RenderedFile>> {
    let (rows, front, csv) = run_ali2023(model)?;
    let mut files: Vec<RenderedFile> = vec![("study.csv".into(), csv.into_bytes())];
    let ledger = crate::claims::ali2023(&rows);
    let doc = crate::claims::claims_json(&[(ALI_PAPER, &ledger)]);
    files.push((
        "claims.json".into(),
        (serde_json::to_string_pretty(&doc).map_err(Error::from)? + "\n").into_bytes(),
    ));
    let template = ModelTemplate::new(model, "data/ali2023_quarter_car.json");
    let grid = FrequencyGrid::linear(0.1, 20.0, 400)?;
    let mid: Vec<f64> = ALI2023_LEVELS.iter().map(|l| l.2[1]).collect();

    // Effect of each parameter: its three levels, the others at their middle level.
    for (p, (key, label, levels)) in ALI2023_LEVELS.iter().enumerate() {
        let mut body = Vec::new();
        let mut tyre = Vec::new();
        for &level in levels {
            let assignments: Vec<(&str, f64)> = ALI2023_LEVELS
                .iter()
                .enumerate()
                .map(|(q, l)| (l.0, if q == p { level } else { mid[q] }))
                .collect();
            let sys = template.variant(&assignments)?.state_space(None)?;
            let name = format!("{label} = {level}");
            let b = magnitude(&sys, Output("body_accel"), Input("road"), grid.freq_hz())?;
            let t = magnitude(
                &sys,
                Output("tyre_deflection"),
                Input("road"),
                grid.freq_hz(),
            )?;
            let zip = |v: Vec<f64>| grid.freq_hz().iter().copied().zip(v).collect::<Vec<_>>();
            body.push(Series {
                label: name.clone(),
                points: zip(b),
                ..Default::default()
            });
            tyre.push(Series {
                label: name,
                points: zip(t),
                ..Default::default()
            });
        }
        let chart = |title: String, y: &str, series: Vec<Series>| LineChart {
            title,
            x_label: "frequency [Hz]".into(),
            y_label: y.into(),
            series,
            x_log: false,
            note: Some(
                "others at their middle level; m_s, k_t, c_t assumed (see the model file)".into(),
            ),
            size_px: (820, 380),
            y_from_zero: true,
            ..Default::default()
        };
        let svg = render_stacked_svg(
            &format!("Effect of {label}"),
            &[
                chart(
                    "body acceleration / road".into(),
                    "|a_s / x_r| [1/s^2]",
                    body,
                ),
                chart(
                    "tyre deflection / road".into(),
                    "|(x_u − x_r) / x_r| [-]",
                    tyre,
                ),
            ],
            (820, 790),
        )?;
        let short = key.rsplit('.').next().unwrap_or(key);
        files.push((format!("effect_{short}.svg"), svg.into_bytes()));
    }

    let scatter = Scatter {
        title: "Comfort vs road holding (27 designs, ISO 8608 class C, 20 m/s)".into(),
        note: Some("red: Pareto front over body acceleration, tyre deflection and travel RMS; labels k_s(kN/m)/c_s/m_u".into()),
        x_label: "RMS body acceleration [m/s^2]".into(),
        y_label: "RMS tyre deflection [mm]".into(),
        points: rows
            .iter()
            .map(|r| (r.objectives[0], 1e3 * r.objectives[1], short_label(&r.values)))
            .collect(),
        highlighted: front.clone(),
        highlighted_label: "Pareto front".into(),
        size_px: (820, 560),
    };
    files.push((
        "tradeoff.svg".into(),
        render_scatter_svg(&scatter)?.into_bytes(),
    ));
    let mut md = summary(model, &rows, &front);
    md.push_str("\n## Figures\n\n");
    for (name, _) in files.iter().filter(|(n, _)| n.ends_with(".svg")) {
        md.push_str(&format!("![{name}]({name})\n"));
    }
    md.push('\n');
    md.push_str(&crate::claims::claims_markdown(ALI_PAPER, &ledger));
    let page = ridelab::report::html::page_from_markdown(
        &format!("ridelab: quarter-car parameter study, {}", model.name),
        &md,
        &files,
    )?;
    files.push(("index.html".into(), page.into_bytes()));
    files.push(("summary.md".into(), md.into_bytes()));
    ridelab::report::strip_figure_data(&mut files);
    Ok(files)
}

/// Main effect of parameter `p` on objective `o`: mean at its high level minus mean at its low.
pub fn main_effect(rows: &[StudyRow], p: usize, o: usize) -> f64 {
    let levels = ALI2023_LEVELS[p].2;
    let mean = |level: f64| {
        let v: Vec<f64> = rows
            .iter()
            .filter(|r| r.values[p] == level)
            .map(|r| r.objectives[o])
            .collect();
        v.iter().sum::<f64>() / v.len().max(1) as f64
    };
    mean(levels[2]) - mean(levels[0])
}

fn summary(model: &Model, rows: &[StudyRow], front: &[usize]) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# Seed 001 study: spring rate x damping x unsprung mass\n"
    );
    let _ = writeln!(
        s,
        "Model: {} (`data/ali2023_quarter_car.json`). Assumed, not given in the paper:",
        md_text(&model.name)
    );
    for (k, v) in &model.assumptions {
        let _ = writeln!(s, "- {}: {}", md_code(k), md_text(v));
    }
    let _ = writeln!(
        s,
        "\nRandom road: ISO 8608 class {STUDY_ROAD_CLASS} at {STUDY_SPEED_M_S} m/s, RMS by the exact \
         Lyapunov route. Every design's numbers are in `study.csv`.\n"
    );
    let _ = writeln!(
        s,
        "## Main effects (mean at the high level minus mean at the low level)\n"
    );
    let _ = writeln!(
        s,
        "| parameter | body accel RMS [m/s²] | tyre deflection RMS [mm] | travel RMS [mm] |"
    );
    let _ = writeln!(s, "|---|---|---|---|");
    for (p, (_, label, levels)) in ALI2023_LEVELS.iter().enumerate() {
        let _ = writeln!(
            s,
            "| {label} {} → {} | {:+.4} | {:+.4} | {:+.4} |",
            levels[0],
            levels[2],
            main_effect(rows, p, 0),
            1e3 * main_effect(rows, p, 1),
            1e3 * main_effect(rows, p, 2)
        );
    }
    let _ = writeln!(
        s,
        "\n## Pareto front ({} of {} designs not dominated in all three RMS values)\n",
        front.len(),
        rows.len()
    );
    let _ = writeln!(
        s,
        "| k_s [N/m] | c_s [N s/m] | m_u [kg] | body accel [m/s²] | tyre defl. [mm] | travel [mm] |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|");
    let mut f = front.to_vec();
    f.sort_by(|&a, &b| rows[a].objectives[0].total_cmp(&rows[b].objectives[0]));
    for i in f {
        let r = &rows[i];
        let _ = writeln!(
            s,
            "| {} | {} | {} | {:.4} | {:.3} | {:.3} |",
            r.values[0],
            r.values[1],
            r.values[2],
            r.objectives[0],
            1e3 * r.objectives[1],
            1e3 * r.objectives[2]
        );
    }
    let _ = writeln!(
        s,
        "\nPlots: `effect_spring_stiffness_n_per_m.svg`, `effect_damping_n_s_per_m.svg`, \
         `effect_unsprung_mass_kg.svg` (transmissibility per level), `tradeoff.svg`."
    );
    s
}

/// Renders and writes the study directory atomically (see `atomic::write_report_dir`).
pub fn write_ali2023_study(dir: &Path, force: bool) -> Result<Vec<String>> {
    let model = ali2023_model()?;
    let files = render_ali2023_study(&model)?;
    atomic::write_report_dir(dir, &files, &model.name, force)?;
    Ok(files.into_iter().map(|f| f.0).collect())
}
