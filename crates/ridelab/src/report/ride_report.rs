//! The ride report of any model (`ridelab report --model my_car.json`): the car at a glance,
//! its modes, the transmissibility of every road input to the body motions it has, ride and
//! ISO 2631-1 comfort on ISO 8608 roads against speed, the left/right coherence (two tracks),
//! tyre-load and travel budgets with the places where a linear result stops holding, and the
//! coupling study where it applies. The state space is realised once and shared. The seed
//! papers' reproductions are in the `ridelab-studies` crate; the full car's plan view and
//! coupling indices are in `report::full_car`.

use std::fmt::Write;

use rayon::prelude::*;
use serde_json::json;

use crate::analysis::modes::{modes, Mode};
use crate::analysis::random_response::{output_psd, RmsResult, RoadExcitation, RoadModel};
use crate::analysis::ride::{rms, Method};
use crate::error::{Error, Result};
use crate::lti::{freqresp, FrequencyGrid, StateSpace};
use crate::model::{Model, Vehicle};
use crate::plot::line_chart::{render_figure, render_svg, LineChart, Mark, Series};
use crate::report::untrusted::{md_code, md_text};
use crate::report::{full_car, html, RenderedFile};
use crate::road::{Coherence, RoadClass, RoadSpectrum};

/// What a ride report covers.
#[derive(Debug, Clone, PartialEq)]
pub struct RideReportOptions {
    /// The transmissibility band's upper end, Hz (from 0).
    pub fmax_hz: f64,
    /// Points of the transmissibility grid.
    pub points: usize,
    /// The suspension travel (and spring deflection) a 3σ excursion is held against, m.
    pub travel_limit_m: f64,
    /// The speed of the budgets and of the PSD and coherence figures, m/s.
    pub speed_m_s: f64,
}

impl Default for RideReportOptions {
    /// 0–20 Hz on 1001 points, ±0.10 m of travel, 20 m/s.
    fn default() -> Self {
        RideReportOptions {
            fmax_hz: crate::report::REPORT_FMAX_HZ,
            points: crate::report::REPORT_POINTS,
            travel_limit_m: 0.10,
            speed_m_s: 20.0,
        }
    }
}

impl RideReportOptions {
    /// Refuses a band, grid, limit or speed the report cannot use (naming the field).
    pub fn check(&self) -> Result<()> {
        if !(self.fmax_hz.is_finite() && self.fmax_hz > 0.0 && self.fmax_hz <= 1e4) {
            return Err(Error::argument(
                "`fmax_hz`",
                self.fmax_hz,
                "must be in (0, 10000] Hz",
            ));
        }
        if !(11..=100_001).contains(&self.points) {
            return Err(Error::argument(
                "`points`",
                self.points,
                "must be 11 to 100001",
            ));
        }
        if !(self.travel_limit_m.is_finite() && self.travel_limit_m > 0.0) {
            return Err(Error::argument(
                "`travel_limit_m`",
                self.travel_limit_m,
                "must be a positive length in m",
            ));
        }
        crate::road::check_rms_speed(self.speed_m_s)
    }
}

/// The ISO 8608 classes of the ride tables and figures.
pub const RIDE_CLASSES: [RoadClass; 4] = [RoadClass::A, RoadClass::B, RoadClass::C, RoadClass::D];
/// The speeds of the comfort-against-speed figure, m/s (the ride table shows 10, 20 and 30).
pub const COMFORT_SPEEDS_M_S: [f64; 8] = [5.0, 10.0, 15.0, 20.0, 25.0, 30.0, 35.0, 40.0];
/// The ride table's speeds, m/s.
const TABLE_SPEEDS_M_S: [f64; 3] = [10.0, 20.0, 30.0];
/// The RMS tolerance (relative): ten times finer than the four digits the tables show, and a
/// tenth of the time of `ridelab rms`'s default 1e-8 on a vehicle whose contacts meet the road at
/// different times; the `rms` command at this tolerance gives these numbers exactly.
pub const RIDE_TOL: f64 = 1e-6;

/// The outputs a ride report reads from a model's state space.
#[derive(Debug, Clone, Default)]
struct Reads {
    /// Body motions (displacement outputs of sprung coordinates and body points), with unit.
    motions: Vec<(String, String)>,
    /// Tyres: their load output, static load (N), deflection output and stiffness (N/m).
    tyres: Vec<Tyre>,
    /// Suspension travels and spring deflections.
    travels: Vec<String>,
    /// Comfort outputs (accelerations ISO 2631-1 weights).
    comfort: Vec<String>,
    /// The roll acceleration of the body (two tracks).
    roll_accel: Option<String>,
}

/// A tyre as the budgets read it.
#[derive(Debug, Clone)]
struct Tyre {
    load: String,
    static_n: f64,
    deflection: String,
    stiffness_n_per_m: f64,
}

/// Every tyre's (load output, deflection output, stiffness).
fn tyre_springs(model: &Model) -> Vec<(String, String, f64)> {
    match &model.vehicle {
        Vehicle::QuarterCar(q) => vec![(
            "tyre_load".into(),
            "tyre_deflection".into(),
            q.tyre_stiffness_n_per_m,
        )],
        Vehicle::HalfCar(h) => [("front", &h.front), ("rear", &h.rear)]
            .into_iter()
            .map(|(e, c)| {
                (
                    format!("{e}_tyre_load"),
                    format!("{e}_tyre_deflection"),
                    c.tyre_stiffness_n_per_m,
                )
            })
            .collect(),
        Vehicle::FullCar(f) => crate::model::full_car::CORNERS
            .iter()
            .map(|(c, _, _)| {
                (
                    format!("{c}_tyre_load"),
                    format!("{c}_tyre_deflection"),
                    f.corner(c).tyre_stiffness_n_per_m,
                )
            })
            .collect(),
        Vehicle::Multibody(m) => m
            .contacts
            .iter()
            .map(|c| {
                (
                    format!("{}_force", c.name),
                    format!("{}_deflection", c.name),
                    c.stiffness_n_per_m,
                )
            })
            .collect(),
    }
}

/// Which outputs of `sys` the report shows: the sprung coordinates (not a wheel, nor a body
/// that carries a tyre), the body points over the wheels and the seat, every tyre load, every
/// travel or spring deflection that is not a tyre's.
fn reads(model: &Model, sys: &StateSpace) -> Reads {
    let has = |o: &str| sys.output_index(o).is_ok();
    let unit = |o: &str| {
        sys.output_index(o)
            .map(|i| sys.outputs[i].unit.to_string())
            .unwrap_or_default()
    };
    let tyre_bodies: Vec<String> = match &model.vehicle {
        Vehicle::Multibody(m) => m.contacts.iter().map(|c| c.body.clone()).collect(),
        _ => Vec::new(),
    };
    let mut motions: Vec<(String, String)> = model
        .modal_coordinates()
        .into_iter()
        .filter(|c| &*c.group != "wheel" && !tyre_bodies.iter().any(|b| **b == *c.group))
        .map(|c| (c.output.to_string(), unit(&c.output)))
        .filter(|(o, _)| has(o))
        .collect();
    for ch in &sys.outputs {
        let n = &*ch.name;
        if n.ends_with("_body_disp") && !motions.iter().any(|(o, _)| o == n) {
            motions.push((n.to_string(), ch.unit.to_string()));
        }
    }
    let springs = tyre_springs(model);
    let tyres = model
        .static_tyre_loads_n()
        .into_iter()
        .filter_map(|(o, n)| {
            let (_, d, k) = springs.iter().find(|(l, _, _)| **l == *o)?;
            (has(&o) && has(d)).then(|| Tyre {
                load: o.to_string(),
                static_n: n,
                deflection: d.clone(),
                stiffness_n_per_m: *k,
            })
        })
        .collect();
    let travels = sys
        .outputs
        .iter()
        .filter(|c| {
            &*c.unit == "m"
                && (c.name.ends_with("travel") || c.name.ends_with("_deflection"))
                && !c.name.contains("tyre")
        })
        .map(|c| c.name.to_string())
        .collect();
    let comfort = crate::analysis::random_response::comfort_channels(sys)
        .into_iter()
        .map(|(o, _)| o.to_string())
        .collect();
    let roll_accel = ["roll_accel"]
        .into_iter()
        .map(String::from)
        .chain(
            motions
                .iter()
                .filter(|(o, u)| u == "rad" && o.ends_with("_roll"))
                .map(|(o, _)| format!("{o}_accel")),
        )
        .find(|o| has(o));
    Reads {
        motions,
        tyres,
        travels,
        comfort,
        roll_accel,
    }
}

/// The road inputs of `full` to the outputs the report reads.
fn report_system(full: &StateSpace, reads: &Reads) -> Result<StateSpace> {
    let roads: Vec<String> = full
        .inputs
        .iter()
        .filter(|c| &*c.unit == "m")
        .map(|c| c.name.to_string())
        .collect();
    let mut outs: Vec<String> = Vec::new();
    let mut add = |o: &str| {
        if full.output_index(o).is_ok() && !outs.iter().any(|x| x == o) {
            outs.push(o.to_string());
        }
    };
    for (o, _) in &reads.motions {
        add(o);
        add(&format!("{o}_accel"));
    }
    for o in reads
        .comfort
        .iter()
        .chain(&reads.travels)
        .chain(&reads.roll_accel)
    {
        add(o);
    }
    for t in &reads.tyres {
        add(&t.load);
        add(&t.deflection);
    }
    for o in ["seat_base_accel", "seat_travel"] {
        add(o);
    }
    if roads.is_empty() || outs.is_empty() {
        return Ok(full.clone());
    }
    full.select(&roads, &outs)
}

/// One ride run of the report: `ridelab rms` on class C at `speed` (other classes by scaling
/// the result, exact for a linear model).
fn ride_c(model: &Model, sys: &StateSpace, speed: f64, road_model: RoadModel) -> Result<RmsResult> {
    let exc = RoadExcitation::for_model(
        model,
        RoadSpectrum::iso8608(RoadClass::C),
        speed,
        road_model,
    )?;
    rms(model, sys, &exc, Method::Auto, RIDE_TOL)
}

fn class_scale(c: RoadClass) -> f64 {
    (RoadSpectrum::iso8608(c).gd_n0_m3 / RoadSpectrum::iso8608(RoadClass::C).gd_n0_m3).sqrt()
}

fn fmt(v: Option<f64>, digits: usize) -> String {
    v.map_or("–".into(), |v| format!("{v:.digits$}"))
}

/// P(a Gaussian dynamic load falls below −static) for RMS/static = `ratio`: the fraction of
/// time a wheel would leave the road, where the linear model no longer holds.
pub fn lift_off_fraction(ratio: f64) -> f64 {
    if ratio <= 0.0 {
        0.0
    } else {
        0.5 * pxfm::f_erfc(1.0 / (ratio * std::f64::consts::SQRT_2))
    }
}

/// Renders every file of the ride report of `model` in memory.
///
/// # Errors
/// A model whose state space or modes cannot be computed, or options that [`RideReportOptions::check`]
/// refuses. A ride run that fails is that section's note, not the report's failure.
pub fn render_ride_report(model: &Model, opts: &RideReportOptions) -> Result<Vec<RenderedFile>> {
    opts.check()?;
    let full = model.state_space(None)?;
    let reads = reads(model, &full);
    // every section reads these outputs of the road inputs only (an RMS over a model's every
    // output costs several times more, and an actuator input is not the road's)
    let sys = report_system(&full, &reads)?;
    let mut files: Vec<RenderedFile> = Vec::new();
    let mut md = String::new();
    let _ = writeln!(md, "# Ride report: {}\n", md_text(&model.name));
    if let Some(src) = &model.source {
        let _ = writeln!(md, "Source: {}\n", md_text(src));
    }
    if !model.assumptions.is_empty() {
        let _ = writeln!(md, "Assumed values:\n");
        for (k, v) in &model.assumptions {
            let _ = writeln!(md, "- {}: {}", md_code(k), md_text(v));
        }
        md.push('\n');
    }
    let ms = modes(&full, &model.modal_coordinates(), model.axle_distances_m())?;

    // the ride runs first: the glance and the warnings read them
    let road_model = RoadModel::default();
    let runs: Vec<(f64, Result<RmsResult>)> = COMFORT_SPEEDS_M_S
        .par_iter()
        .map(|&v| (v, ride_c(model, &sys, v, road_model)))
        .collect();
    let at_speed: std::result::Result<RmsResult, String> =
        match runs.iter().find(|(v, _)| *v == opts.speed_m_s) {
            Some((_, r)) => r.as_ref().cloned().map_err(|e| e.to_string()),
            None => ride_c(model, &sys, opts.speed_m_s, road_model).map_err(|e| e.to_string()),
        };
    let budgets = at_speed.as_ref().ok().map(|r| budgets(&reads, r, opts));

    md += &glance(model, &ms, &reads, budgets.as_ref());
    md += &modes_section(model, &ms, &mut files)?;
    let (tr_md, peaks) = transmissibility_section(&sys, &reads, opts, &mut files)?;
    md += &tr_md;
    let (ride_md, ride_doc) = ride_section(model, &sys, &reads, &runs, opts, &mut files)?;
    md += &ride_md;
    let mut coherence_doc = serde_json::Value::Null;
    if model.on_two_tracks() {
        let (c_md, c_doc) = coherence_section(model, &sys, &reads, &at_speed, opts, &mut files)?;
        md += &c_md;
        coherence_doc = c_doc;
    }
    md += &budget_section(budgets.as_ref(), at_speed.as_ref().err(), opts);
    let mut coupling_doc = serde_json::Value::Null;
    match &model.vehicle {
        Vehicle::HalfCar(h) => {
            let m = crate::analysis::CouplingMetrics::of(h);
            let _ = writeln!(
                md,
                "## Front–rear coupling\n\nZhang et al.'s coupling coefficient K_c = (M a b − J)/(a + b) = {:.2} kg m and dynamic index DI = J/(M a b) = {:.4}: at DI = 1 a force at one axle does not move the body over the other, and front and rear act as two quarter cars (m_sf = {:.1} kg, m_sr = {:.1} kg). The coupling study of this car (coupled against Zhang's dual damper and the ideal decoupled car, Fig. 7 style) is this report's coupling-study form.\n",
                m.coupling_coefficient,
                m.dynamic_index,
                m.equivalent_sprung_mass_front_kg,
                m.equivalent_sprung_mass_rear_kg
            );
            let d = crate::decouple::decouple(model)?;
            md += &crate::report::decoupling::decoupling_markdown(&d);
            coupling_doc = json!({
                "decoupling": d,
                "coupling_coefficient_kg_m": m.coupling_coefficient,
                "dynamic_index": m.dynamic_index,
                "equivalent_sprung_mass_front_kg": m.equivalent_sprung_mass_front_kg,
                "equivalent_sprung_mass_rear_kg": m.equivalent_sprung_mass_rear_kg,
            });
        }
        Vehicle::FullCar(car) => {
            md += &full_car::coupling_section(car);
            coupling_doc = full_car::coupling_json(car);
            if let Ok(r) = &at_speed {
                md += &full_car::seat_section(car, r, opts.speed_m_s);
            }
        }
        _ => {}
    }

    let doc = json!({
        "model": model.name,
        "options": {
            "fmax_hz": opts.fmax_hz,
            "points": opts.points,
            "travel_limit_m": opts.travel_limit_m,
            "speed_m_s": opts.speed_m_s,
        },
        "modes": ms,
        "transmissibility_peaks": peaks,
        "ride": ride_doc,
        "coherence": coherence_doc,
        "budgets": budgets.as_ref().map(Budgets::to_json),
        "coupling": coupling_doc,
    });
    let doc = strip_nulls(doc);
    crate::report::data::ensure_no_null(&doc, "$")?;
    files.push((
        "data.json".into(),
        (serde_json::to_string_pretty(&doc).map_err(Error::from)? + "\n").into_bytes(),
    ));
    files.push(("summary.md".into(), md.clone().into_bytes()));
    let page = html::page_from_markdown(&format!("Ride report: {}", model.name), &md, &files)?;
    files.push(("index.html".into(), page.into_bytes()));
    crate::report::strip_figure_data(&mut files);
    Ok(files)
}

/// `doc` without the keys whose value is null (a section the model does not have).
fn strip_nulls(doc: serde_json::Value) -> serde_json::Value {
    match doc {
        serde_json::Value::Object(m) => serde_json::Value::Object(
            m.into_iter()
                .filter(|(_, v)| !v.is_null())
                .map(|(k, v)| (k, strip_nulls(v)))
                .collect(),
        ),
        other => other,
    }
}

/// The first things a reader wants: the body and wheel modes, the static loads, the warnings.
fn glance(model: &Model, ms: &[Mode], reads: &Reads, budgets: Option<&Budgets>) -> String {
    let mut md = String::from("## The car at a glance\n\n| quantity | value |\n|---|---|\n");
    let _ = writeln!(md, "| kind | {} |", model.kind().replace('_', " "));
    let by_freq = |a: &&Mode, b: &&Mode| a.natural_freq_hz.total_cmp(&b.natural_freq_hz);
    for (what, m) in [
        ("lowest mode", ms.iter().min_by(by_freq)),
        ("highest mode", ms.iter().max_by(by_freq)),
        (
            "least damped mode",
            ms.iter()
                .min_by(|a, b| a.damping_ratio.total_cmp(&b.damping_ratio)),
        ),
    ] {
        if let Some(m) = m {
            let _ = writeln!(
                md,
                "| {what} | {} at {:.3} Hz, ζ = {:.3} |",
                md_code(&m.kind),
                m.natural_freq_hz,
                m.damping_ratio
            );
        }
    }
    for t in &reads.tyres {
        let _ = writeln!(
            md,
            "| static load, {} | {:.0} N |",
            md_code(&t.load),
            t.static_n
        );
    }
    md.push('\n');
    if let Some(b) = budgets {
        if b.warnings.is_empty() {
            let _ = writeln!(
                md,
                "No warning: on classes A–D at {} m/s every tyre keeps its static load beyond 3σ of its dynamic load and every travel stays within ±{} m at 3σ (see the budgets).\n",
                b.speed_m_s, b.travel_limit_m
            );
        } else {
            md.push_str("**Where a linear result stops holding:**\n\n");
            for w in &b.warnings {
                let _ = writeln!(md, "- {w}");
            }
            md.push('\n');
        }
    }
    md
}

fn modes_section(model: &Model, ms: &[Mode], files: &mut Vec<RenderedFile>) -> Result<String> {
    let mut md = String::from("## Modes\n\nDamped modes of the state space, named by where the motion is (the coordinate holding most kinetic energy, or the phase pattern across axles and sides).\n\n| mode | f_n [Hz] | ζ [-] | most energy |\n|---|---|---|---|\n");
    for m in ms {
        let top = m
            .shape
            .iter()
            .max_by(|a, b| a.energy_fraction.total_cmp(&b.energy_fraction))
            .map_or(String::new(), |c| {
                format!("{} {:.1} %", c.coordinate, 100.0 * c.energy_fraction)
            });
        let _ = writeln!(
            md,
            "| {} | {:.3} | {:.3} | {top} |",
            md_code(&m.kind),
            m.natural_freq_hz,
            m.damping_ratio
        );
    }
    md.push('\n');
    match &model.vehicle {
        Vehicle::FullCar(car) => {
            files.push((
                "modes_plan.svg".into(),
                full_car::plan_view(model, car, ms)?.into_bytes(),
            ));
            md.push_str("![Plan view of every mode](modes_plan.svg)\n\n");
        }
        Vehicle::HalfCar(_) | Vehicle::QuarterCar(_) => {
            files.push((
                "mode_shapes.svg".into(),
                crate::plot::mode_shape::mode_shapes_svg(
                    &format!("Mode shapes of {}", model.name),
                    ms,
                    model.axle_distances_m(),
                )?
                .into_bytes(),
            ));
            md.push_str("![Mode shapes](mode_shapes.svg)\n\n");
        }
        _ => {}
    }
    files.push(("mode_map.svg".into(), mode_map(model, ms)?.into_bytes()));
    md.push_str("![Where the modes sit](mode_map.svg)\n\n");
    Ok(md)
}

/// Natural frequency against damping ratio, one marker series per body (the group holding
/// most of the mode's energy).
fn mode_map(model: &Model, ms: &[Mode]) -> Result<String> {
    let group_of = |m: &Mode| -> String {
        let coords = model.modal_coordinates();
        m.shape
            .iter()
            .max_by(|a, b| a.energy_fraction.total_cmp(&b.energy_fraction))
            .and_then(|c| coords.iter().find(|k| *k.output == *c.coordinate))
            .map_or("other".into(), |k| k.group.to_string())
    };
    let mut groups: Vec<String> = Vec::new();
    for m in ms {
        let g = group_of(m);
        if !groups.contains(&g) {
            groups.push(g);
        }
    }
    let marks = [Mark::Dots, Mark::Circles, Mark::Crosses];
    let series = groups
        .iter()
        .enumerate()
        .map(|(k, g)| {
            let pick: Vec<&Mode> = ms.iter().filter(|m| group_of(m) == *g).collect();
            Series::marked(
                g.replace('_', " "),
                &pick.iter().map(|m| m.natural_freq_hz).collect::<Vec<_>>(),
                &pick.iter().map(|m| m.damping_ratio).collect::<Vec<_>>(),
                marks[k / 6 % marks.len()],
            )
        })
        .collect();
    render_svg(&LineChart {
        title: "Modes: natural frequency and damping".into(),
        x_label: "natural frequency [Hz]".into(),
        y_label: "damping ratio ζ [-]".into(),
        series,
        x_log: true,
        y_log: false,
        note: Some("one marker per mode, by the body that holds most of its energy".into()),
        size_px: (900, 420),
        y_from_zero: true,
        x_range: None,
        annotations: vec![],
    })
}

/// Per road input: |H| from it to every body motion, translations and rotations in panels of
/// their own; the peaks as a table (body motion × input).
fn transmissibility_section(
    sys: &StateSpace,
    reads: &Reads,
    opts: &RideReportOptions,
    files: &mut Vec<RenderedFile>,
) -> Result<(String, serde_json::Value)> {
    let roads: Vec<String> = sys
        .inputs
        .iter()
        .filter(|c| &*c.unit == "m")
        .map(|c| c.name.to_string())
        .collect();
    let mut md = format!(
        "## Transmissibility\n\nPeak over 0–{} Hz ({} points) of |H| from each road input (columns) to each body motion (rows): m/m for translations, rad/m for rotations, at the frequency in Hz. A figure per input follows.\n\n",
        opts.fmax_hz, opts.points
    );
    if reads.motions.is_empty() || roads.is_empty() {
        md.push_str("The model has no body motion or no road input to show.\n\n");
        return Ok((md, json!([])));
    }
    let grid = FrequencyGrid::linear(0.0, opts.fmax_hz, opts.points)?;
    let f = grid.freq_hz();
    let fr = freqresp(sys, f)?;
    let _ = writeln!(
        md,
        "| body motion \\ input | {} |",
        roads
            .iter()
            .map(|r| md_code(r))
            .collect::<Vec<_>>()
            .join(" | ")
    );
    let _ = writeln!(md, "|---|{}", "---|".repeat(roads.len()));
    let mut peaks = Vec::new();
    for (o, unit) in &reads.motions {
        let i = sys.output_index(o)?;
        let mut cells = Vec::new();
        let mut row = Vec::new();
        for r in &roads {
            let j = sys.input_index(r)?;
            let (v, at) = (0..f.len())
                .map(|k| (fr.at(k, i, j).norm(), f[k]))
                .fold((0.0, 0.0), |b, x| if x.0 > b.0 { x } else { b });
            cells.push(format!("{v:.3} @ {at:.2}"));
            row.push(json!({"input": r, "peak": v, "freq_hz": at, "unit": format!("{unit}/m")}));
        }
        let _ = writeln!(md, "| {} | {} |", md_code(o), cells.join(" | "));
        peaks.push(json!({"output": o, "peaks": row}));
    }
    md.push('\n');
    for r in &roads {
        let j = sys.input_index(r)?;
        let panel = |unit: &str, label: &str| -> Option<LineChart> {
            let series: Vec<Series> = reads
                .motions
                .iter()
                .filter(|(_, u)| u == unit)
                .map(|(o, _)| {
                    let i = sys.output_index(o).expect("a listed output");
                    let y: Vec<f64> = (0..f.len()).map(|k| fr.at(k, i, j).norm()).collect();
                    Series::xy(o.replace('_', " "), f, &y)
                })
                .collect();
            (!series.is_empty()).then(|| LineChart {
                title: label.into(),
                x_label: "frequency [Hz]".into(),
                y_label: format!("|H| [{unit}/m]"),
                series,
                size_px: (900, 380),
                y_from_zero: true,
                ..Default::default()
            })
        };
        let charts: Vec<LineChart> = [panel("m", "translations"), panel("rad", "rotations")]
            .into_iter()
            .flatten()
            .collect();
        let h = 380 * charts.len() as u32;
        let svg = render_figure(
            &format!("Body motions for a road input at {r}"),
            &charts,
            (900, h),
        )?
        .svg;
        let name = format!("transmissibility_{r}.svg");
        files.push((name.clone(), svg.into_bytes()));
        let _ = writeln!(md, "![Body motions for {r}]({name})\n");
    }
    Ok((md, json!(peaks)))
}

/// The ride table (classes A–D × 10, 20, 30 m/s), comfort against speed, PSDs on class C.
fn ride_section(
    model: &Model,
    sys: &StateSpace,
    reads: &Reads,
    runs: &[(f64, Result<RmsResult>)],
    opts: &RideReportOptions,
    files: &mut Vec<RenderedFile>,
) -> Result<(String, serde_json::Value)> {
    let exc0 = RoadExcitation::for_model(
        model,
        RoadSpectrum::iso8608(RoadClass::C),
        opts.speed_m_s,
        RoadModel::default(),
    )?;
    let mut md = format!(
        "## Ride and comfort on ISO 8608 roads\n\nRMS responses on ISO 8608 roads (waviness 2, the classes' geometric means), {}; by the RMS route every command takes, at a relative tolerance of {RIDE_TOL:e} (ten times finer than the four digits shown), each class from class C by scaling (exact for a linear model). Comfort: ISO 2631-1 a_v over the axes listed under the table.\n\n",
        match exc0.tracks {
            crate::analysis::random_response::Tracks::OneTrack =>
                "one track (the rear wheel reads the front's road wheelbase/speed later)".to_string(),
            _ => "two tracks on Robson's isotropic surface, each contact delayed by its distance behind the front-most".to_string(),
        }
    );
    let cols: Vec<&String> = reads.comfort.iter().collect();
    let _ = writeln!(
        md,
        "| class | v [m/s] |{} a_v [m/s²] | comfort |",
        cols.iter()
            .map(|c| format!(" {} RMS [{}] |", md_code(c), unit_of(sys, c)))
            .collect::<String>()
    );
    let _ = writeln!(md, "|---|---|{}---|---|", "---|".repeat(cols.len()));
    let mut doc = Vec::new();
    let mut axes_note = String::new();
    for (v, r) in runs {
        match r {
            Ok(r) => {
                for c in RIDE_CLASSES {
                    let s = r.scaled(class_scale(c));
                    if TABLE_SPEEDS_M_S.contains(v) {
                        let (av, label) =
                            s.comfort.as_ref().map_or(("–".into(), "–".into()), |k| {
                                (format!("{:.3}", k.combined_m_s2), k.label.clone())
                            });
                        let _ = writeln!(
                            md,
                            "| {} | {v} |{} {av} | {label} |",
                            c.letter(),
                            cols.iter()
                                .map(|o| format!(" {} |", fmt(s.rms(o), 4)))
                                .collect::<String>()
                        );
                    }
                    if let Some(k) = &s.comfort {
                        axes_note = k
                            .axes
                            .iter()
                            .map(|a| {
                                format!("{} ({}, {}, k = {})", a.axis, a.output, a.weighting, a.k)
                            })
                            .collect::<Vec<_>>()
                            .join(", ");
                    }
                    doc.push(json!({"class": c.letter(), "speed_m_s": v, "result": s}));
                }
            }
            Err(e) => {
                if TABLE_SPEEDS_M_S.contains(v) {
                    let _ = writeln!(
                        md,
                        "| – | {v} | {} not computed: {} |",
                        "– |".repeat(cols.len()),
                        md_text(&e.to_string())
                    );
                }
                doc.push(json!({"speed_m_s": v, "reason": e.to_string()}));
            }
        }
    }
    md.push('\n');
    if axes_note.is_empty() {
        md.push_str("No comfort value: ISO 2631-1 weights the body centre's vertical acceleration (`body_accel`) and the seat's (`seat_accel`); this model has neither.\n\n");
    } else {
        let _ = writeln!(md, "Axes in a_v: {axes_note}.\n");
        // comfort against speed, one curve per class
        let series: Vec<Series> = RIDE_CLASSES
            .iter()
            .map(|&c| {
                let pts: Vec<(f64, f64)> = runs
                    .iter()
                    .filter_map(|(v, r)| {
                        let r = r.as_ref().ok()?.scaled(class_scale(c));
                        Some((*v, r.comfort?.combined_m_s2))
                    })
                    .collect();
                Series {
                    label: format!("class {}", c.letter()),
                    points: pts,
                    ..Series::default()
                }
            })
            .collect();
        files.push((
            "comfort_against_speed.svg".into(),
            render_svg(&LineChart {
                title: "ISO 2631-1 comfort against speed".into(),
                x_label: "speed [m/s]".into(),
                y_label: "a_v [m/s²]".into(),
                series,
                y_log: true,
                note: Some(comfort_scale_note()),
                size_px: (900, 440),
                ..Default::default()
            })?
            .into_bytes(),
        ));
        md.push_str("![Comfort against speed](comfort_against_speed.svg)\n\n");
    }
    // PSDs of the comfort outputs (or the body motions' accelerations) on class C
    let psd_outputs: Vec<String> = if reads.comfort.is_empty() {
        reads
            .motions
            .iter()
            .map(|(o, _)| format!("{o}_accel"))
            .filter(|o| sys.output_index(o).is_ok())
            .take(4)
            .collect()
    } else {
        reads.comfort.clone()
    };
    if !psd_outputs.is_empty() {
        let roads: Vec<String> = sys
            .inputs
            .iter()
            .filter(|c| &*c.unit == "m")
            .map(|c| c.name.to_string())
            .collect();
        let sub = sys.select(&roads, &psd_outputs)?;
        let f = log_grid(0.1, opts.fmax_hz.max(1.0) * 2.0, 400);
        match output_psd(&sub, &exc0, &f) {
            Ok(p) => {
                let panel = |unit: &str| -> Option<LineChart> {
                    let series: Vec<Series> = psd_outputs
                        .iter()
                        .enumerate()
                        .filter(|(i, _)| &*sub.outputs[*i].unit == unit)
                        .map(|(i, o)| Series::xy(o.replace('_', " "), &f, &p[i]))
                        .filter(|s| s.points.iter().any(|q| q.1 > 0.0))
                        .collect();
                    (!series.is_empty()).then(|| LineChart {
                        title: if unit == "m/s^2" {
                            "accelerations".into()
                        } else {
                            "angular accelerations".into()
                        },
                        x_label: "frequency [Hz]".into(),
                        y_label: format!("PSD [({unit})²/Hz]"),
                        series,
                        x_log: true,
                        y_log: true,
                        size_px: (900, 400),
                        ..Default::default()
                    })
                };
                let charts: Vec<LineChart> =
                    ["m/s^2", "rad/s^2"].into_iter().filter_map(panel).collect();
                if !charts.is_empty() {
                    let h = 400 * charts.len() as u32;
                    let svg = render_figure(
                        &format!(
                            "PSD of the comfort outputs, class C at {} m/s",
                            opts.speed_m_s
                        ),
                        &charts,
                        (900, h),
                    )?
                    .svg;
                    files.push(("psd_comfort.svg".into(), svg.into_bytes()));
                    md.push_str("![PSD of the comfort outputs](psd_comfort.svg)\n\n");
                }
            }
            Err(e) => {
                let _ = writeln!(md, "PSD not computed: {}\n", md_text(&e.to_string()));
            }
        }
    }
    Ok((md, json!(doc)))
}

/// The unit of output `o`, as the tables write it (`m/s²`).
fn unit_of(sys: &StateSpace, o: &str) -> String {
    sys.output_index(o)
        .map(|i| sys.outputs[i].unit.replace("^2", "²"))
        .unwrap_or_default()
}

/// ISO 2631-1 Annex C's comfort scale in one line.
fn comfort_scale_note() -> String {
    let bands: Vec<String> = crate::analysis::comfort::COMFORT_SCALE
        .iter()
        .map(|(lo, hi, w)| {
            if hi.is_finite() {
                format!("{lo}–{hi} {w}")
            } else {
                format!("> {lo} {w}")
            }
        })
        .collect();
    format!("ISO 2631-1 Annex C, m/s²: {}", bands.join("; "))
}

/// n points from `lo` to `hi`, logarithmically spaced.
fn log_grid(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|k| lo * (hi / lo).powf(k as f64 / (n - 1) as f64))
        .collect()
}

/// Two tracks: the same road under no, Robson's isotropic and full left/right coherence.
fn coherence_section(
    model: &Model,
    sys: &StateSpace,
    reads: &Reads,
    at_speed: &std::result::Result<RmsResult, String>,
    opts: &RideReportOptions,
    files: &mut Vec<RenderedFile>,
) -> Result<(String, serde_json::Value)> {
    let v = opts.speed_m_s;
    let mut md = format!(
        "## Left and right tracks\n\nThe same class C road at {v} m/s with the left and right tracks uncorrelated (`none`, the upper bound of roll), related by Robson's isotropic coherence (the default), or identical (`full`: a symmetric car does not roll).\n\n"
    );
    let shown: Vec<String> = reads
        .comfort
        .iter()
        .cloned()
        .chain(reads.roll_accel.iter().cloned())
        .fold(Vec::new(), |mut a, o| {
            if !a.contains(&o) {
                a.push(o);
            }
            a
        });
    let _ = writeln!(
        md,
        "| coherence |{} a_v [m/s²] |\n|---|{}---|",
        shown
            .iter()
            .map(|o| format!(" {} RMS [{}] |", md_code(o), unit_of(sys, o)))
            .collect::<String>(),
        "---|".repeat(shown.len())
    );
    let cohs = [Coherence::None, Coherence::Isotropic, Coherence::Full];
    let results: Vec<Result<RmsResult>> = cohs
        .par_iter()
        .map(|&c| match (c, at_speed) {
            // the ride section's own run at this speed: the default road model
            (Coherence::Isotropic, Ok(r)) => Ok(r.clone()),
            _ => ride_c(model, sys, v, RoadModel::Default(c)),
        })
        .collect();
    let mut doc = Vec::new();
    for (c, r) in cohs.iter().zip(&results) {
        match r {
            Ok(r) => {
                let _ = writeln!(
                    md,
                    "| {} |{} {} |",
                    c.name(),
                    shown
                        .iter()
                        .map(|o| format!(" {} |", fmt(r.rms(o), 4)))
                        .collect::<String>(),
                    fmt(r.comfort.as_ref().map(|k| k.combined_m_s2), 3)
                );
                doc.push(json!({"coherence": c.name(), "result": r}));
            }
            Err(e) => {
                let _ = writeln!(
                    md,
                    "| {} | not computed: {} |",
                    c.name(),
                    md_text(&e.to_string())
                );
                doc.push(json!({"coherence": c.name(), "reason": e.to_string()}));
            }
        }
    }
    md.push('\n');
    // the picture: the PSD of the roll (else the first comfort output) under each coherence
    if let Some(o) = reads
        .roll_accel
        .clone()
        .or_else(|| reads.comfort.first().cloned())
    {
        let roads: Vec<String> = sys
            .inputs
            .iter()
            .filter(|c| &*c.unit == "m")
            .map(|c| c.name.to_string())
            .collect();
        let sub = sys.select(&roads, std::slice::from_ref(&o))?;
        let unit = sub.outputs[0].unit.to_string();
        let f = log_grid(0.1, opts.fmax_hz.max(1.0) * 2.0, 400);
        let mut series = Vec::new();
        for c in cohs {
            let exc = RoadExcitation::for_model(
                model,
                RoadSpectrum::iso8608(RoadClass::C),
                v,
                RoadModel::Default(c),
            )?;
            let p = output_psd(&sub, &exc, &f)?;
            let pts: Vec<(f64, f64)> = f
                .iter()
                .zip(&p[0])
                .map(|(a, b)| (*a, *b))
                .filter(|q| q.1 > 0.0)
                .collect();
            if !pts.is_empty() {
                series.push(Series {
                    label: c.name().into(),
                    points: pts,
                    ..Series::default()
                });
            }
        }
        if !series.is_empty() {
            files.push((
                "coherence.svg".into(),
                render_svg(&LineChart {
                    title: format!("PSD of {o}: left/right coherence, class C at {v} m/s"),
                    x_label: "frequency [Hz]".into(),
                    y_label: format!("PSD [({unit})²/Hz]"),
                    series,
                    x_log: true,
                    y_log: true,
                    note: Some("full coherence: the same road under both tracks".into()),
                    size_px: (900, 440),
                    ..Default::default()
                })?
                .into_bytes(),
            ));
            md.push_str("![Left/right coherence](coherence.svg)\n\n");
        }
    }
    Ok((md, json!(doc)))
}

/// The tyre-load and travel budgets at one speed, classes A–D, and what leaves them.
#[derive(Debug, Clone)]
struct Budgets {
    speed_m_s: f64,
    travel_limit_m: f64,
    /// (load output, static N, k_t·RMS(δ)/static per class)
    tyres: Vec<(String, f64, Vec<Option<f64>>)>,
    /// (output, 3σ per class, m)
    travels: Vec<(String, Vec<Option<f64>>)>,
    warnings: Vec<String>,
}

impl Budgets {
    fn to_json(&self) -> serde_json::Value {
        json!({
            "speed_m_s": self.speed_m_s,
            "travel_limit_m": self.travel_limit_m,
            "tyres": self.tyres.iter().map(|(o, s, r)| json!({
                "output": o,
                "static_load_n": s,
                "per_class": RIDE_CLASSES.iter().zip(r).map(|(c, x)| match x {
                    Some(x) => json!({"class": c.letter(), "elastic_load_rms_fraction_of_static": x, "lift_off_fraction": lift_off_fraction(*x)}),
                    None => json!({"class": c.letter(), "reason": "the tyre deflection has no finite RMS"}),
                }).collect::<Vec<_>>(),
            })).collect::<Vec<_>>(),
            "travels": self.travels.iter().map(|(o, t)| json!({
                "output": o,
                "per_class": RIDE_CLASSES.iter().zip(t).map(|(c, x)| match x {
                    Some(x) => json!({"class": c.letter(), "three_sigma_m": x}),
                    None => json!({"class": c.letter(), "reason": "no finite RMS"}),
                }).collect::<Vec<_>>(),
            })).collect::<Vec<_>>(),
            "warnings": self.warnings,
        })
    }
}

fn budgets(reads: &Reads, r: &RmsResult, opts: &RideReportOptions) -> Budgets {
    let v = opts.speed_m_s;
    let mut warnings = Vec::new();
    // The wheel leaves the road when the tyre's deflection gives back its static compression:
    // k_t·δ against the static load. (A damped tyre's total load has no finite RMS on an ISO
    // 8608 road, whose velocity is white: c_t·ż_road.)
    let tyres: Vec<(String, f64, Vec<Option<f64>>)> = reads
        .tyres
        .iter()
        .map(|t| {
            let per: Vec<Option<f64>> = RIDE_CLASSES
                .iter()
                .map(|&c| {
                    r.scaled(class_scale(c))
                        .rms(&t.deflection)
                        .map(|s| t.stiffness_n_per_m * s / t.static_n)
                })
                .collect();
            (t.load.clone(), t.static_n, per)
        })
        .collect();
    for (o, _, per) in &tyres {
        if let Some((c, x)) = RIDE_CLASSES
            .iter()
            .zip(per)
            .find_map(|(c, x)| x.filter(|x| *x > 1.0 / 3.0).map(|x| (c, x)))
        {
            warnings.push(format!(
                "from class {} at {v} m/s, the tyre whose load is `{o}` gives back {:.2} of its static compression (RMS): the wheel would leave the road {:.2} % of the time (Gaussian), where the linear model no longer holds",
                c.letter(),
                x,
                100.0 * lift_off_fraction(x)
            ));
        }
    }
    let travels: Vec<(String, Vec<Option<f64>>)> = reads
        .travels
        .iter()
        .map(|o| {
            let per = RIDE_CLASSES
                .iter()
                .map(|&c| r.scaled(class_scale(c)).rms(o).map(|s| 3.0 * s))
                .collect();
            (o.clone(), per)
        })
        .collect();
    for (o, per) in &travels {
        if let Some((c, x)) = RIDE_CLASSES
            .iter()
            .zip(per)
            .find_map(|(c, x)| x.filter(|x| *x > opts.travel_limit_m).map(|x| (c, x)))
        {
            warnings.push(format!(
                "from class {} at {v} m/s, `{o}` reaches ±{x:.3} m at 3σ, beyond the ±{} m limit: a real suspension would meet its bump stops there",
                c.letter(),
                opts.travel_limit_m
            ));
        }
    }
    Budgets {
        speed_m_s: v,
        travel_limit_m: opts.travel_limit_m,
        tyres,
        travels,
        warnings,
    }
}

fn budget_section(
    b: Option<&Budgets>,
    failed: Option<&String>,
    opts: &RideReportOptions,
) -> String {
    let mut md = String::from("## Tyre-load and travel budgets\n\n");
    let Some(b) = b else {
        let _ = writeln!(
            md,
            "Not computed at {} m/s: {}\n",
            opts.speed_m_s,
            failed.map_or(String::new(), |e| md_text(e))
        );
        return md;
    };
    let _ = writeln!(
        md,
        "At {} m/s. The wheel leaves the road when its tyre gives back the static compression: the tyre's elastic load k_t·δ (δ its deflection) falls below minus the static load. On a random road δ is Gaussian: with RMS(k_t·δ)/static above 1/3 that happens more than 0.13 % of the time, and the linear result stops holding there. (The elastic load, not the total: a damped tyre's load follows the road's velocity, which is white on an ISO 8608 road, so its RMS is infinite.) A travel's 3σ is held against the report's travel limit, ±{} m.\n",
        b.speed_m_s, b.travel_limit_m
    );
    let classes: Vec<String> = RIDE_CLASSES
        .iter()
        .map(|c| c.letter().to_string())
        .collect();
    if !b.tyres.is_empty() {
        let _ = writeln!(
            md,
            "| tyre load | static [N] | {} |\n|---|---|{}",
            classes
                .iter()
                .map(|c| format!("RMS(k_t δ) / static, class {c}"))
                .collect::<Vec<_>>()
                .join(" | "),
            "---|".repeat(classes.len())
        );
        for (o, n, per) in &b.tyres {
            let _ = writeln!(
                md,
                "| {} | {n:.0} | {} |",
                md_code(o),
                per.iter()
                    .map(|x| fmt(*x, 3))
                    .collect::<Vec<_>>()
                    .join(" | ")
            );
        }
        md.push('\n');
    }
    if !b.travels.is_empty() {
        let _ = writeln!(
            md,
            "| travel | {} |\n|---|{}",
            classes
                .iter()
                .map(|c| format!("3σ [m], class {c}"))
                .collect::<Vec<_>>()
                .join(" | "),
            "---|".repeat(classes.len())
        );
        for (o, per) in &b.travels {
            let _ = writeln!(
                md,
                "| {} | {} |",
                md_code(o),
                per.iter()
                    .map(|x| fmt(*x, 4))
                    .collect::<Vec<_>>()
                    .join(" | ")
            );
        }
        md.push('\n');
    }
    md
}

#[cfg(test)]
mod tests {
    use super::lift_off_fraction;

    #[test]
    fn lift_off_is_the_gaussian_tail_below_minus_static() {
        // RMS = static/3: P(z < −3) = 0.0013499
        assert!((lift_off_fraction(1.0 / 3.0) - 1.349_898e-3).abs() < 1e-8);
        // RMS = static: P(z < −1) = 0.158655
        assert!((lift_off_fraction(1.0) - 0.158_655_25).abs() < 1e-7);
        assert_eq!(lift_off_fraction(0.0), 0.0);
    }
}
