//! Time-domain sections of the reports: Zhang Figs. 6, 8, 11 and the semi-decoupled design's
//! equivalent transmissibility (in `reports/zhang2016`), and seed 003's and seed 002's controlled
//! suspensions (in `reports/controlled_suspensions`): SVG panels, extremes tables, JSON data and
//! findings written from the numbers. The runs themselves come from `studies::paper_runs`.

use ridelab::channel::{Input, Output};
use ridelab::report::untrusted::md_text;
use std::fmt::Write;

use serde_json::{json, Value};

use crate::paper_runs::{self, Extremes, RunSet};
use ridelab::analysis::coupling::DesignComparison;
use ridelab::error::{Error, Result};
use ridelab::lti::Realised;
use ridelab::model::Model;
use ridelab::plot::line_chart::{render_stacked_svg, LineChart, Mark, Series};
use ridelab::plot::time_series::{settled_end_s, time_series_svg};
use ridelab::plot::units::{readable, significant, typeset};
use ridelab::report::data::ensure_no_null;
use ridelab::report::html::escape;
use ridelab::report::RenderedFile;
use ridelab::time::equivalent::EquivalentTransmissibility;

/// Series in the JSON data are decimated to this interval (the SVGs and extremes use every
/// sample): enough to replot any of these figures.
pub const JSON_SERIES_DT_S: f64 = 0.005;

/// Markdown and HTML of a rendered section, with the files it adds.
#[derive(Debug, Clone, Default)]
pub struct Section {
    /// The section in Markdown.
    pub markdown: String,
    /// The section in HTML.
    pub html: String,
    /// The files it adds (SVG, CSV).
    pub files: Vec<RenderedFile>,
    /// The runs behind the section (Figs. 6, 8, 11 for Zhang), for the claims ledger.
    pub runsets: Vec<RunSet>,
}

fn svg_file(set: &RunSet) -> Result<RenderedFile> {
    let runs: Vec<(String, &ridelab::time::TimeResponse)> =
        set.runs.iter().map(|(l, r)| (l.clone(), r)).collect();
    Ok((
        format!("{}.svg", set.key),
        // the transient, as the papers' figures show it; the title says where it stops
        time_series_svg(
            &set.title,
            &runs,
            &set.outputs,
            Some(settled_end_s(&runs, &set.outputs)?),
        )?
        .into_bytes(),
    ))
}

/// One extremes row as printed: values to four significant figures in a unit that reads (mm,
/// kN; one display unit per SI unit in a table, from the table's largest value), and no time of
/// a peak for a signal that is zero throughout.
fn extremes_cells(set: &RunSet, e: &Extremes) -> [String; 8] {
    let largest = set
        .extremes
        .iter()
        .filter(|x| x.unit == e.unit)
        .fold(0.0f64, |m, x| m.max(x.max.abs()).max(x.min.abs()));
    let (k, unit) = readable(&e.unit, largest);
    let zero = e.max == 0.0 && e.min == 0.0;
    let at = |t: f64| {
        if zero {
            "-".to_string()
        } else {
            format!("{t:.3}")
        }
    };
    [
        e.run.clone(),
        e.output.clone(),
        typeset(&unit),
        significant(k * e.max, 4),
        at(e.time_of_max_s),
        significant(k * e.min, 4),
        at(e.time_of_min_s),
        significant(k * e.rms, 4),
    ]
}

const EXTREMES_HEAD: [&str; 8] = [
    "run", "output", "unit", "max", "at [s]", "min", "at [s]", "RMS",
];

fn extremes_markdown(set: &RunSet) -> String {
    let mut s = format!("| {} |\n|{}\n", EXTREMES_HEAD.join(" | "), "---|".repeat(8));
    for e in &set.extremes {
        let _ = writeln!(s, "| {} |", extremes_cells(set, e).join(" | "));
    }
    s.push('\n');
    s.push_str(&lift_off_text(set));
    s
}

/// Where these linear runs stop describing the car: every wheel that would leave the road, or
/// that none does.
fn lift_off_text(set: &RunSet) -> String {
    if set.lift_off.is_empty() {
        return "Every tyre's total load stays above zero in these runs: no wheel leaves the road, and the linear tyre holds.\n".into();
    }
    let mut s = String::from("Where a wheel would leave the road (the linear tyre pulls; the run's numbers after that instant are not the car's):\n\n");
    for l in &set.lift_off {
        let _ = writeln!(s, "- `{}`: {}", l.run, l.lift_off.describe());
    }
    s
}

fn extremes_html(set: &RunSet) -> String {
    let mut h = format!(
        "<table>\n<tr><th>{}</th></tr>\n",
        EXTREMES_HEAD.join("</th><th>")
    );
    for e in &set.extremes {
        let cells: Vec<String> = extremes_cells(set, e).iter().map(|c| escape(c)).collect();
        let _ = writeln!(h, "<tr><td>{}</td></tr>", cells.join("</td><td>"));
    }
    h.push_str("</table>\n");
    let lift = lift_off_text(set);
    let _ = writeln!(
        h,
        "<p>{}</p>",
        escape(&lift).replace("\n- ", "<br>").replace('`', "")
    );
    h
}

/// What the Fig. 6 force symbols mean (printed under its table).
const FORCE_SYMBOLS: &str = "f_df, f_dr: front and rear damper forces; f_c = K_c φ'': the coupled damping force; f_sf = f_df + f_c and f_sr = f_dr − f_c: the front and rear total suspension forces.";

/// The run set as JSON: extremes, assumptions and every series at [`JSON_SERIES_DT_S`].
pub fn runset_json(set: &RunSet) -> Result<Value> {
    let mut runs = serde_json::Map::new();
    let mut time_s = Vec::new();
    for (label, r) in &set.runs {
        let dt = r.time_s[1] - r.time_s[0];
        let stride = ((JSON_SERIES_DT_S / dt).round() as usize).max(1);
        time_s = r.time_s.iter().step_by(stride).copied().collect();
        let mut outs = serde_json::Map::new();
        for o in &set.outputs {
            let v: Vec<f64> = r.series(o)?.iter().step_by(stride).copied().collect();
            outs.insert(o.clone(), json!(v));
        }
        runs.insert(
            label.clone(),
            json!({"method": r.method, "solver_stats": r.stats, "outputs": outs}),
        );
    }
    let mut v = serde_json::to_value(set).map_err(Error::from)?;
    v["time_s"] = json!(time_s);
    v["runs"] = Value::Object(runs);
    Ok(v)
}

fn peak_abs(set: &RunSet, run: &str, output: &str) -> f64 {
    set.extreme(run, output)
        .map_or(f64::NAN, |e| e.max.abs().max(e.min.abs()))
}

/// The fraction of samples before `until_s` with one corner's (`front`, `rear`) MR command
/// at its maximum.
fn full_voltage_fraction(set: &RunSet, run: &str, corner: &str, until_s: f64) -> f64 {
    let Some((_, r)) = set.runs.iter().find(|(l, _)| l == run) else {
        return f64::NAN;
    };
    let Ok(cmd) = r.series(&format!("{corner}_mr_command")) else {
        return f64::NAN;
    };
    let n = r.time_s.partition_point(|&t| t < until_s).max(1);
    let vmax = cmd[..n].iter().fold(0.0f64, |m, v| m.max(*v));
    cmd[..n].iter().filter(|&&v| v > 0.0 && v == vmax).count() as f64 / n as f64
}

fn pct(a: f64, base: f64) -> f64 {
    100.0 * (a / base - 1.0)
}

/// Findings of Figs. 8 and 11, from the extremes; `paper`: the model is the paper's (cite its
/// figures).
pub fn zhang_time_findings(fig8: &RunSet, fig11: &RunSet, paper: bool) -> Vec<String> {
    let fig = |n: &str| {
        if paper {
            format!(" (Fig. {n})")
        } else {
            String::new()
        }
    };
    let mut out = Vec::new();
    let c_phi = peak_abs(fig8, "coupled", "pitch_accel");
    let c_dr = peak_abs(fig8, "coupled", "rear_travel");
    for d in ["dual_damper", "ideal_decoupled"] {
        out.push(format!(
            "Rounded pulse{}, `{d}`: peak |pitch accel| {:.3} rad/s² ({:+.1} % against coupled {c_phi:.3}), peak |rear travel| {} mm ({:+.1} % against {:.2} mm).",
            fig("8"),
            peak_abs(fig8, d, "pitch_accel"),
            pct(peak_abs(fig8, d, "pitch_accel"), c_phi),
            significant(1e3 * peak_abs(fig8, d, "rear_travel"), 3),
            pct(peak_abs(fig8, d, "rear_travel"), c_dr),
            1e3 * c_dr
        ));
    }
    let mr = "semi_decoupled_mr";
    let c11 = peak_abs(fig11, "coupled", "pitch_accel");
    let (front_on, rear_on) = (
        full_voltage_fraction(fig11, mr, "front", 2.0),
        full_voltage_fraction(fig11, mr, "rear", 2.0),
    );
    let why = if front_on < 0.5 {
        ": at 0 V its force (c0a = 2100 N s/m between wheel and road) already exceeds the desired |K_c φ''| most of the time"
    } else {
        ""
    };
    out.push(format!(
        "Semi-decoupled with MR dampers{}: peak |pitch accel| {:.3} rad/s² ({:+.1} % against coupled, dual damper {:+.1} %), peak |body accel| {:.3} m/s² ({:+.1} %), peak |rear travel| {:.2} mm ({:+.1} %). The front damper is at full voltage {:.0} % of the first 2 s (the rear {:.0} %){why}.",
        fig("11"),
        peak_abs(fig11, mr, "pitch_accel"),
        pct(peak_abs(fig11, mr, "pitch_accel"), c11),
        pct(peak_abs(fig11, "dual_damper", "pitch_accel"), c11),
        peak_abs(fig11, mr, "body_accel"),
        pct(peak_abs(fig11, mr, "body_accel"), peak_abs(fig11, "coupled", "body_accel")),
        1e3 * peak_abs(fig11, mr, "rear_travel"),
        pct(peak_abs(fig11, mr, "rear_travel"), peak_abs(fig11, "coupled", "rear_travel")),
        100.0 * front_on,
        100.0 * rear_on,
    ));
    out
}

/// T_g, T_sr and T_df: the linear designs' |H| and the MR design's equivalent curve.
fn equivalent_svg(cmp: &DesignComparison, eq: &EquivalentTransmissibility) -> Result<String> {
    let panels = [
        ("body_disp", "t_g", "T_g body centre"),
        ("rear_body_disp", "t_sr", "T_sr rear body"),
        ("front_travel", "t_df", "T_df front travel"),
    ];
    let mut charts = Vec::new();
    for (output, key, title) in panels {
        let mut series: Vec<Series> = cmp
            .designs
            .iter()
            .map(|d| {
                Series::xy(
                    d.design.name().to_string(),
                    &cmp.freq_hz,
                    &d.curve(key).values,
                )
            })
            .collect();
        let c = eq
            .curves
            .iter()
            .find(|c| c.output == output)
            .ok_or_else(|| Error::Numerical(format!("no equivalent curve for {output}")))?;
        series.push(Series::marked(
            format!(
                "semi-decoupled MR (equivalent, {} cm; test points)",
                100.0 * eq.amp_m
            ),
            &eq.freq_hz,
            &c.fundamental,
            Mark::Dots,
        ));
        let first = charts.is_empty();
        charts.push(LineChart {
            title: title.to_string(),
            x_label: "frequency [Hz]".into(),
            y_label: format!("{} [-]", key.replace("t_", "T_")),
            series,
            x_log: false,
            note: first.then(|| "front tyre excited; linear designs: |H| on the dense grid; MR: fundamental of the steady response / input amplitude at each harmonic test".into()),
            size_px: (900, 320),
            y_from_zero: true,
            ..Default::default()
        });
    }
    render_stacked_svg(
        "Equivalent transmissibility: the linear designs and the semi-decoupled MR design",
        &charts,
        (900, 30 + 320 * charts.len() as u32),
    )
}

/// The frequencies of the equivalent-transmissibility runs (a run per point, so fewer than the
/// linear grid): 0.5–20 Hz with the body and wheel-hop peaks resolved.
pub fn equivalent_grid_hz() -> Vec<f64> {
    let mut f: Vec<f64> = (1..=8).map(|k| 0.25 * k as f64).collect(); // 0.25–2 Hz
    f.extend((1..=9).map(|k| 2.0 + k as f64)); // 3–11 Hz
    f.extend([12.5, 15.0, 17.5, 20.0]);
    f
}

/// The Zhang report's time-domain section.
pub fn zhang_section(realised: &Realised, cmp: &DesignComparison) -> Result<Section> {
    let model = realised.model;
    let paper = crate::is_zhang_table1(model);
    let mut fig6 = paper_runs::zhang_fig6(realised)?;
    let mut fig8 = paper_runs::zhang_fig8(realised)?;
    let mut fig11 = paper_runs::zhang_fig11(realised)?;
    if !paper {
        // Titled by what they show: the figure numbers are the paper's, not this model's.
        fig6.title =
            "Damper and coupled damping forces, coupled car, 2.5 cm at 1.5 Hz (front)".into();
        fig8.title = "Rounded pulse on the front tyre: coupled vs decoupled".into();
        fig11.title =
            "Rounded pulse on the front tyre: coupled, decoupled, semi-decoupled MR".into();
    }
    let eq = paper_runs::zhang_semi_decoupled_equivalent(model, &equivalent_grid_hz())?;
    let mut sec = Section::default();
    let sets = [&fig6, &fig8, &fig11];
    for s in sets {
        sec.files.push(svg_file(s)?);
    }
    let eq_svg = equivalent_svg(cmp, &eq)?;
    sec.files.push((
        "fig_equivalent_transmissibility.svg".into(),
        eq_svg.clone().into_bytes(),
    ));
    let doc = json!({
        "model": model.name,
        "figures": sets.iter().map(|s| runset_json(s)).collect::<Result<Vec<_>>>()?,
        "semi_decoupled_equivalent_transmissibility": eq,
    });
    ensure_no_null(&doc, "$")?;
    sec.files.push((
        "time.json".into(),
        (serde_json::to_string_pretty(&doc).map_err(Error::from)? + "\n").into_bytes(),
    ));

    let findings = zhang_time_findings(&fig8, &fig11, paper);
    let heading = if paper {
        "Time responses (Figs. 6, 8, 11)"
    } else {
        "Time responses"
    };
    let md = &mut sec.markdown;
    let _ = writeln!(md, "\n## {heading}\n");
    let _ = writeln!(
        md,
        "Linear designs by exact discretisation (cubic hold of the road, 1 ms); the semi-decoupled MR design by adaptive Dormand–Prince (rtol 1e-7), its harmonic tests below by the Rosenbrock-W scheme ROS34PW2 (see there). The rear road is flat{}.\n",
        if paper { ", as in the paper" } else { "" }
    );
    for f in &findings {
        let _ = writeln!(md, "- {f}");
    }
    let _ = writeln!(
        md,
        "\nAssumed for the semi-decoupled design (Zhang et al. do not give them):\n"
    );
    for a in paper_runs::semi_decoupled_assumptions() {
        let _ = writeln!(md, "- {a}");
    }
    for s in sets {
        let symbols = if s.key.starts_with("fig6") {
            format!("{FORCE_SYMBOLS}\n\n")
        } else {
            String::new()
        };
        let _ = writeln!(
            md,
            "\n### {}\n\nRoad `{}`; extremes from {} s on.\n\n{}\n{symbols}![{k}.svg]({k}.svg)",
            s.title,
            s.road,
            s.extremes_from_s,
            extremes_markdown(s),
            k = s.key
        );
    }
    let _ = writeln!(md, "\n### Equivalent transmissibility of the semi-decoupled design\n\nHarmonic test at {} cm on the front tyre, one run per frequency; {}.\n\n![fig_equivalent_transmissibility.svg](fig_equivalent_transmissibility.svg)", 100.0 * eq.amp_m, eq.protocol());

    let h = &mut sec.html;
    let _ = write!(h, "<h2>{heading}</h2>\n<ul>");
    for f in &findings {
        let _ = write!(h, "<li>{}</li>", escape(f).replace('`', ""));
    }
    h.push_str("</ul>\n<p>Assumed for the semi-decoupled design:</p>\n<ul>");
    for a in paper_runs::semi_decoupled_assumptions() {
        let _ = write!(h, "<li>{}</li>", escape(&a));
    }
    h.push_str("</ul>\n");
    for (s, (name, svg)) in sets.iter().zip(&sec.files) {
        let _ = writeln!(
            h,
            "<h3>{}</h3>\n{}{}<figure id=\"{}\">\n{}\n</figure>",
            escape(&s.title),
            extremes_html(s),
            if s.key.starts_with("fig6") {
                format!("<p>{}</p>\n", escape(FORCE_SYMBOLS))
            } else {
                String::new()
            },
            escape(name),
            String::from_utf8_lossy(svg)
        );
    }
    let _ = writeln!(h, "<h3>Equivalent transmissibility of the semi-decoupled design</h3>\n<p>Harmonic test at {} cm on the front tyre, one run per frequency; {}.</p>\n<figure id=\"fig_equivalent_transmissibility.svg\">\n{eq_svg}\n</figure>", 100.0 * eq.amp_m, ridelab::report::html::escape(&eq.protocol().replace('`', "")));
    sec.runsets = vec![fig6, fig8, fig11];
    Ok(sec)
}

/// The default directory of the controlled-suspension reproductions.
pub const CONTROLLED_REPORT_DIR: &str = "reports/controlled_suspensions";

/// Seed 003's Tables 4–5 (passive, sine), as far as the extracted text can be read.
const THUAN_TABLE: [(&str, f64, f64); 9] = [
    ("body_disp", 0.048, -0.041),
    ("front_body_disp", 0.0698, -0.0282),
    ("front_body_vel", 0.4697, -0.356),
    ("front_body_accel", 7.108, -6.721),
    ("front_travel", 0.0846, -0.075),
    ("rear_body_disp", 0.0886, -0.0432),
    ("rear_body_vel", 0.6672, -0.5338),
    ("rear_body_accel", 11.25, -12.55),
    ("rear_travel", 0.07925, -0.0931),
];

/// The semi-active half car of seed 003 and the lab rig of seed 002, as one report directory.
pub fn render_controlled_report(
    thuan_model: &Model,
    patil_model: &Model,
) -> Result<Vec<RenderedFile>> {
    let thuan_designs = thuan_model.realise()?;
    let sine = paper_runs::thuan(&thuan_designs, false)?;
    let step = paper_runs::thuan(&thuan_designs, true)?;
    let eq_grid = equivalent_grid_hz();
    let thuan_eq = ridelab::time::equivalent::equivalent_transmissibility(
        thuan_model,
        &ridelab::time::scenario::Suspension::Controller(
            ridelab::time::control::ControllerSpec::parse(paper_runs::THUAN_CONTROLLER)?,
        ),
        &[
            "body_disp",
            "front_body_disp",
            "rear_body_disp",
            "front_travel",
        ],
        &eq_grid,
        &ridelab::time::equivalent::HarmonicTest::default(),
    )?;
    let thuan_lin = ridelab::lti::freqresp(thuan_designs.system(None)?, &fine_grid())?;
    let study = paper_runs::patil(&patil_model.realise()?, &eq_grid)?;
    let (rig, rig_exact, rig_eq) = (
        &study.runs,
        &study.exact_body_transmissibility,
        &study.active_equivalent,
    );
    let mut files = vec![svg_file(&sine)?, svg_file(&step)?, svg_file(rig)?];
    let patil_paper = "Patil and Joshi (2012)";
    let patil_claims = crate::claims::patil2012(&study, &eq_grid);
    let thuan_paper = "Le Minh Thuan (specialised project, semi-active half car)";
    let thuan_modes = ridelab::analysis::modes::design_modes(&thuan_designs)?;
    let thuan_claims = crate::claims::thuan(&sine, &thuan_modes);
    let claims_doc =
        crate::claims::claims_json(&[(thuan_paper, &thuan_claims), (patil_paper, &patil_claims)]);
    ensure_no_null(&claims_doc, "$")?;
    files.push((
        "claims.json".into(),
        (serde_json::to_string_pretty(&claims_doc).map_err(Error::from)? + "\n").into_bytes(),
    ));

    // Semi-active vs passive transmissibility (front input), and the rig's.
    let mut charts = Vec::new();
    for (output, title) in [
        ("body_disp", "body centre"),
        ("front_body_disp", "body above the front axle"),
        ("rear_body_disp", "body above the rear axle"),
        ("front_travel", "front travel"),
    ] {
        let lin = thuan_lin.channel(Output(output), Input("road_front"))?;
        let c = thuan_eq
            .curves
            .iter()
            .find(|c| c.output == output)
            .expect("requested above");
        charts.push(LineChart {
            title: title.to_string(),
            x_label: "frequency [Hz]".into(),
            y_label: format!("{output} / road_front [-]"),
            series: vec![
                Series::xy(
                    "passive (linear)",
                    &fine_grid(),
                    &lin.iter().map(|z| z.norm()).collect::<Vec<_>>(),
                ),
                Series::marked(
                    "semi-active on-off skyhook (equivalent; test points)",
                    &thuan_eq.freq_hz,
                    &c.fundamental,
                    Mark::Dots,
                ),
            ],
            x_log: false,
            note: None,
            size_px: (900, 300),
            y_from_zero: true,
            ..Default::default()
        });
    }
    files.push((
        "thuan_equivalent_transmissibility.svg".into(),
        render_stacked_svg(
            &format!(
                "Seed 003: passive |H| and the semi-active equivalent ({} cm, front tyre)",
                100.0 * thuan_eq.amp_m
            ),
            &charts,
            (900, 30 + 300 * charts.len() as u32),
        )?
        .into_bytes(),
    ));
    // the exact curves drawn on the fine grid (the test grid's ~20 points made polylines)
    let fine = fine_grid();
    let rig_curve = |k: usize| -> Result<Vec<f64>> {
        Ok(ridelab::lti::freqresp(&study.systems[k].1, &fine)?
            .channel(Output("body_disp"), Input("road"))?
            .iter()
            .map(|z| z.norm())
            .collect())
    };
    let rig_chart = LineChart {
        title: "Seed 002 rig: body transmissibility, passive vs active skyhook".into(),
        x_label: "frequency [Hz]".into(),
        y_label: "body_disp / road [-]".into(),
        series: vec![
            Series::xy("passive |H|", &fine, &rig_curve(0)?),
            Series::xy("active skyhook |H| (closed loop)", &fine, &rig_curve(1)?),
            Series::xy(
                "active skyhook, harmonic test (integrated)",
                &rig_eq.freq_hz,
                &rig_eq.curves[0].fundamental,
            ),
        ],
        x_log: false,
        note: Some(
            "the integrated harmonic test must lie on the closed-loop |H|: the law is linear"
                .into(),
        ),
        size_px: (900, 380),
        y_from_zero: true,
        ..Default::default()
    };
    files.push((
        "patil_transmissibility.svg".into(),
        ridelab::plot::line_chart::render_svg(&rig_chart)?.into_bytes(),
    ));

    let doc = json!({
        "thuan_model": thuan_model.name,
        "patil_model": patil_model.name,
        "figures": [runset_json(&sine)?, runset_json(&step)?, runset_json(rig)?],
        "thuan_semi_active_equivalent_transmissibility": thuan_eq,
        "patil_transmissibility": {"freq_hz": eq_grid, "exact": rig_exact.iter().map(|(l, v)| json!({"design": l, "body_disp": v})).collect::<Vec<_>>(), "active_equivalent": rig_eq},
    });
    ensure_no_null(&doc, "$")?;
    files.push((
        "data.json".into(),
        (serde_json::to_string_pretty(&doc).map_err(Error::from)? + "\n").into_bytes(),
    ));

    let mut md = String::from("# Controlled suspensions of the seed papers\n\nWritten by `ridelab report`. Linear runs, and controlled runs that are linear between controller samples (on–off rules decided at 1 kHz), by exact discretisation (cubic hold of the road); the rest by adaptive Dormand–Prince (rtol 1e-7), controllers decided at 1 kHz; the rig's active-skyhook harmonic test by the integrator on purpose, as a second route.\n\n## Seed 003: passive vs semi-active half car\n\n");
    let _ = writeln!(
        md,
        "Model: {}.\n\nAssumed (the paper does not give them):\n",
        md_text(&thuan_model.name)
    );
    for a in &sine.assumptions {
        let _ = writeln!(md, "- {a}");
    }
    for f in thuan_findings(&sine, &step) {
        let _ = writeln!(md, "- {f}");
    }
    md.push_str("\n### Passive, sine: ours against the paper's Tables 4–5\n\nThe paper's road is unknown, so these need not agree; they show the scale.\n\n| quantity | unit | paper max | ours max | paper min | ours min |\n|---|---|---|---|---|---|\n");
    for (o, pmax, pmin) in THUAN_TABLE {
        if let Some(e) = sine.extreme("passive", o) {
            let _ = writeln!(
                md,
                "| {o} | {} | {pmax} | {} | {pmin} | {} |",
                typeset(&e.unit),
                significant(e.max, 4),
                significant(e.min, 4)
            );
        }
    }
    for s in [&sine, &step] {
        let _ = writeln!(md, "\n### {}\n\nRoad `{}`, rear on the same track; extremes from {} s on.\n\n{}\n![{k}.svg]({k}.svg)", s.title, s.road, s.extremes_from_s, extremes_markdown(s), k = s.key);
    }
    let _ = writeln!(
        md,
        "\nHarmonic tests at {} cm on the front tyre, one run per frequency; {}.\n\n![thuan_equivalent_transmissibility.svg](thuan_equivalent_transmissibility.svg)",
        100.0 * thuan_eq.amp_m,
        thuan_eq.protocol()
    );
    md.push_str(&crate::claims::claims_markdown(thuan_paper, &thuan_claims));
    md.push_str("\n## Seed 002: the lab rig, passive vs active\n\n");
    let _ = writeln!(md, "Model: {}.\n\nAssumed:\n", md_text(&patil_model.name));
    for a in &rig.assumptions {
        let _ = writeln!(md, "- {a}");
    }
    let worst = rig_exact[1]
        .1
        .iter()
        .zip(&rig_eq.curves[0].fundamental)
        .map(|(a, b)| (a - b).abs() / a)
        .fold(0.0, f64::max);
    let _ = writeln!(
        md,
        "- Body displacement peak {:.2} mm passive, {:.2} mm active ({:+.1} %); body acceleration peak {:.2} vs {:.2} m/s².\n- The integrated active run's harmonic test equals the closed-loop |H| to {:.1e} relative at every test frequency (a second route through the integrator).",
        1e3 * peak_abs(rig, "passive", "body_disp"),
        1e3 * peak_abs(rig, "active_skyhook", "body_disp"),
        pct(peak_abs(rig, "active_skyhook", "body_disp"), peak_abs(rig, "passive", "body_disp")),
        peak_abs(rig, "passive", "body_accel"),
        peak_abs(rig, "active_skyhook", "body_accel"),
        worst
    );
    let _ = writeln!(md, "\nExtremes from {} s on (past the start of the cam).\n\n{}\n![patil_rig.svg](patil_rig.svg)\n\n![patil_transmissibility.svg](patil_transmissibility.svg)", rig.extremes_from_s, extremes_markdown(rig));
    md.push_str(&crate::claims::claims_markdown(patil_paper, &patil_claims));
    let page = ridelab::report::html::page_from_markdown(
        "ridelab: controlled suspensions of the seed papers",
        &md,
        &files,
    )?;
    files.push(("index.html".into(), page.into_bytes()));
    files.push(("summary.md".into(), md.into_bytes()));
    ridelab::report::strip_figure_data(&mut files);
    Ok(files)
}

/// 0–20 Hz at 0.05 Hz, for the linear curves of the controlled report.
fn fine_grid() -> Vec<f64> {
    (0..=400).map(|k| 0.05 * k as f64).collect()
}

/// Seed 003's headline numbers, ours: body displacement and travel, semi-active vs passive.
pub fn thuan_findings(sine: &RunSet, step: &RunSet) -> Vec<String> {
    let mut out = Vec::new();
    for s in [sine, step] {
        let b = |run: &str, o: &str| peak_abs(s, run, o);
        out.push(format!(
            "{}: peak |body displacement| {:.1} mm passive, {:.1} mm semi-active ({:+.1} %{}); peak |travel| front {:+.1} %, rear {:+.1} %{}; peak |front body accel| {:+.1} %.",
            s.key,
            1e3 * b("passive", "body_disp"),
            1e3 * b("semi_active", "body_disp"),
            pct(b("semi_active", "body_disp"), b("passive", "body_disp")),
            if std::ptr::eq(s, sine) { "; the thesis: 'reduced to 58.97 %' on its unstated road" } else { "" },
            pct(b("semi_active", "front_travel"), b("passive", "front_travel")),
            pct(b("semi_active", "rear_travel"), b("passive", "rear_travel")),
            if std::ptr::eq(s, sine) { " (the thesis: -5.89 %, -13.17 %, 'almost the same'; see the claims below)" } else { "" },
            pct(b("semi_active", "front_body_accel"), b("passive", "front_body_accel")),
        ));
    }
    out
}
