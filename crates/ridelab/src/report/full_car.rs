//! The full-car report (`ridelab report --model data/full_car.json`): modes with plan-view shape
//! diagrams, the corner-to-corner transmissibility matrix, the bounce/pitch/roll coupling
//! indices, ride on two tracks at the ISO classes and speeds, and the seat's comfort. The state
//! space is realised once and shared by every section. The half-car report is `report::mod`.

use crate::report::untrusted::{md_code, md_text};
use std::fmt::Write;

use serde_json::json;

use crate::analysis::modes::{modes, Mode};
use crate::analysis::random_response::{
    rms_spectral, RmsResult, RoadExcitation, Tracks, TwoTracks,
};
use crate::error::{Error, Result};
use crate::lti::{freqresp, FrequencyGrid, StateSpace};
use crate::model::full_car::{FullCar, CORNERS};
use crate::model::{Model, Vehicle};
use crate::plot::line_chart::{render_svg, LineChart, Series};
use crate::plot::plan_view::{plan_view_svg, PlanCorner};
use crate::report::{html, RenderedFile, REPORT_FMAX_HZ, REPORT_POINTS};
use crate::road::{Coherence, RoadSpectrum};

/// The ISO 8608 classes of the ride table.
pub const RIDE_CLASSES: [char; 4] = ['A', 'B', 'C', 'D'];
/// Its speeds, m/s.
pub const RIDE_SPEEDS_M_S: [f64; 3] = [10.0, 20.0, 30.0];
/// The spectral route's relative tolerance here.
const RIDE_TOL: f64 = 1e-8;

fn json_err(e: serde_json::Error) -> Error {
    Error::from(e)
}

/// Peak |H| over the grid and where: (value, Hz).
fn peak(values: impl Iterator<Item = (f64, f64)>) -> (f64, f64) {
    values.fold(
        (0.0, 0.0),
        |best, (f, v)| if v > best.0 { (v, f) } else { best },
    )
}

/// One ride run: two isotropic tracks at `speed`, class C; other classes by scaling.
fn ride_at(sys: &StateSpace, model: &Model, speed: f64, coherence: Coherence) -> Result<RmsResult> {
    let exc = RoadExcitation {
        road: RoadSpectrum::class('C')?,
        speed_m_s: speed,
        tracks: Tracks::TwoTracks(TwoTracks::from_sites(&model.road_sites()?, coherence)?),
        wheelbase_m: None,
    };
    rms_spectral(sys, &exc, &model.static_tyre_loads_n(), RIDE_TOL)
}

fn class_scale(c: char) -> Result<f64> {
    Ok((RoadSpectrum::class(c)?.gd_n0_m3 / RoadSpectrum::class('C')?.gd_n0_m3).sqrt())
}

fn cell(r: &RmsResult, name: &str) -> String {
    r.rms(name).map_or("-".into(), |v| format!("{v:.4}"))
}

/// Renders every file of the full-car report in memory.
pub fn render_full_car_report(model: &Model) -> Result<Vec<RenderedFile>> {
    let Vehicle::FullCar(car) = &model.vehicle else {
        return Err(Error::argument(
            "model",
            &model.name,
            "the full-car report needs a full_car model",
        ));
    };
    let sys = model.state_space(None)?;
    let mut files: Vec<RenderedFile> = Vec::new();
    let mut md = String::new();
    let _ = writeln!(md, "# Full-car report: {}\n", md_text(&model.name));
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

    // Modes, one eigendecomposition of the shared state space.
    let ms = modes(&sys, &model.modal_coordinates(), None)?;
    let corners: [PlanCorner; 4] = std::array::from_fn(|k| {
        let (x, y) = car.corner_xy_m(CORNERS[k].0);
        PlanCorner {
            name: CORNERS[k].0,
            x_m: x,
            y_m: y,
        }
    });
    let seat = car.seat.as_ref().map(|s| (s.x_m, s.y_m));
    files.push((
        "modes_plan.svg".into(),
        plan_view_svg(&format!("Modes of {}", model.name), &ms, &corners, seat)?.into_bytes(),
    ));
    md += &modes_section(&ms);

    // Transmissibility, one frequency response for every section.
    let grid = FrequencyGrid::linear(0.0, REPORT_FMAX_HZ, REPORT_POINTS)?;
    let f = grid.freq_hz();
    let fr = freqresp(&sys, f)?;
    let inputs: Vec<String> = CORNERS.iter().map(|c| format!("road_{}", c.0)).collect();
    let mut matrix = Vec::new();
    let _ = writeln!(
        md,
        "## Corner-to-corner transmissibility\n\nPeak over 0–{REPORT_FMAX_HZ} Hz of |x_body / x_road|: the body point above each corner (rows) for a road input under one wheel (columns), [-] at the frequency in Hz. The diagonal is the corner's own quarter-car-like peak; the rest is what bounce, pitch and roll carry across the car.\n"
    );
    let _ = writeln!(md, "| body above \\ input | {} |", inputs.join(" | "));
    let _ = writeln!(md, "|---|{}", "---|".repeat(inputs.len()));
    for (corner, _, _) in CORNERS {
        let out = format!("{corner}_body_disp");
        let i = sys.output_index(&out)?;
        let mut row = Vec::new();
        let mut cells = Vec::new();
        for inp in &inputs {
            let j = sys.input_index(inp)?;
            let (v, at) = peak(
                f.iter()
                    .enumerate()
                    .map(|(k, &x)| (x, fr.at(k, i, j).norm())),
            );
            row.push(json!({"input": inp, "peak": v, "freq_hz": at}));
            cells.push(format!("{v:.3} @ {at:.2}"));
        }
        let _ = writeln!(md, "| {corner} | {} |", cells.join(" | "));
        matrix.push(json!({"output": out, "peaks": row}));
    }
    md.push('\n');
    let fl = sys.input_index("road_front_left")?;
    let chart = LineChart {
        title: "Body motion at each corner for a road input under the front-left wheel".into(),
        x_label: "frequency [Hz]".into(),
        y_label: "|x_body / x_road| [-]".into(),
        series: CORNERS
            .iter()
            .map(|(c, _, _)| {
                let i = sys
                    .output_index(&format!("{c}_body_disp"))
                    .expect("a full car output");
                let y: Vec<f64> = (0..f.len()).map(|k| fr.at(k, i, fl).norm()).collect();
                Series::xy(c.replace('_', "-"), f, &y)
            })
            .collect(),
        x_log: false,
        y_log: false,
        note: None,
        size_px: (760, 420),
        y_from_zero: true,
        x_range: None,
        annotations: vec![],
    };
    files.push((
        "transmissibility_front_left_input.svg".into(),
        render_svg(&chart)?.into_bytes(),
    ));
    let _ = writeln!(
        md,
        "![Body motion at each corner, front-left input](transmissibility_front_left_input.svg)\n"
    );

    md += &coupling_section(car);

    // Ride on two tracks: one spectral run per speed (class C), the classes by scaling.
    let mut ride_doc = Vec::new();
    let mut seat_rows = String::new();
    let _ = writeln!(
        md,
        "## Ride on two tracks\n\nRMS responses on ISO 8608 roads (waviness 2), left and right tracks related by Robson's isotropic coherence, each rear wheel on its track's road (a + b)/v later (exact in the spectral route, relative tolerance {RIDE_TOL:e}). Comfort: ISO 2631-1 a_v over the axes listed under the table.\n"
    );
    let seat_col = car.seat.is_some();
    let _ = writeln!(
        md,
        "| class | v [m/s] | body_accel [m/s²] | pitch_accel [rad/s²] | roll_accel [rad/s²] |{} front_left_travel [m] | front_left_tyre_load / static [-] | a_v [m/s²] | comfort |",
        if seat_col { " seat_accel [m/s²] |" } else { "" }
    );
    let _ = writeln!(
        md,
        "|---|---|---|---|---|{}---|---|---|---|",
        if seat_col { "---|" } else { "" }
    );
    let mut last_axes = String::new();
    for &v in &RIDE_SPEEDS_M_S {
        let base = ride_at(&sys, model, v, Coherence::Isotropic)?;
        for &c in &RIDE_CLASSES {
            let r = base.scaled(class_scale(c)?);
            let load = r
                .outputs
                .iter()
                .find(|o| o.output == "front_left_tyre_load")
                .and_then(|o| o.rms_fraction_of_static_load)
                .map_or("-".into(), |x| format!("{x:.3}"));
            let (av, label) = r.comfort.as_ref().map_or(("-".into(), "-".into()), |k| {
                (format!("{:.3}", k.combined_m_s2), k.label.clone())
            });
            if let Some(k) = &r.comfort {
                last_axes = k
                    .axes
                    .iter()
                    .map(|a| format!("{} ({}, {}, k = {})", a.axis, a.output, a.weighting, a.k))
                    .collect::<Vec<_>>()
                    .join(", ");
            }
            let _ = writeln!(
                md,
                "| {c} | {v} | {} | {} | {} |{} {} | {load} | {av} | {label} |",
                cell(&r, "body_accel"),
                cell(&r, "pitch_accel"),
                cell(&r, "roll_accel"),
                if seat_col {
                    format!(" {} |", cell(&r, "seat_accel"))
                } else {
                    String::new()
                },
                cell(&r, "front_left_travel"),
            );
            if c == 'C' && seat_col {
                let _ = writeln!(
                    seat_rows,
                    "| {v} | {} | {} | {} | {av} |",
                    cell(&r, "seat_accel"),
                    cell(&r, "seat_base_accel"),
                    cell(&r, "seat_travel"),
                );
            }
            ride_doc
                .push(json!({"class": c, "speed_m_s": v, "coherence": "isotropic", "result": r}));
        }
    }
    let _ = writeln!(md, "\nAxes in a_v: {last_axes}.\n");
    let _ = writeln!(
        md,
        "How the left/right coherence matters (class C, 20 m/s):\n"
    );
    let _ = writeln!(md, "| coherence | body_accel [m/s²] | roll_accel [rad/s²] | pitch_accel [rad/s²] | a_v [m/s²] |");
    let _ = writeln!(md, "|---|---|---|---|---|");
    for (name, coh) in [
        ("none", Coherence::None),
        ("isotropic", Coherence::Isotropic),
        ("full", Coherence::Full),
    ] {
        let r = ride_at(&sys, model, 20.0, coh)?;
        let av = r
            .comfort
            .as_ref()
            .map_or("-".into(), |k| format!("{:.3}", k.combined_m_s2));
        let _ = writeln!(
            md,
            "| {name} | {} | {} | {} | {av} |",
            cell(&r, "body_accel"),
            cell(&r, "roll_accel"),
            cell(&r, "pitch_accel")
        );
        ride_doc.push(json!({"class": 'C', "speed_m_s": 20.0, "coherence": name, "result": r}));
    }
    md.push_str("\nWith full coherence (the same road under both tracks) a symmetric car does not roll; `none` is the upper bound of roll.\n\n");
    if let Some(s) = &car.seat {
        let _ = writeln!(
            md,
            "## The seat\n\nSeat and driver {:.0} kg on {:.0} N/m and {:.0} N s/m at ({:.2}, {:.2}) m from the cg: on its own a {:.2} Hz, ζ = {:.2} isolator. Class C road, two isotropic tracks:\n",
            s.mass_kg,
            s.stiffness_n_per_m,
            s.damping_n_s_per_m,
            s.x_m,
            s.y_m,
            (s.stiffness_n_per_m / s.mass_kg).sqrt() / std::f64::consts::TAU,
            s.damping_n_s_per_m / (2.0 * (s.stiffness_n_per_m * s.mass_kg).sqrt()),
        );
        let _ = writeln!(md, "| v [m/s] | seat_accel [m/s²] | floor under the seat [m/s²] | seat_travel [m] | a_v [m/s²] |");
        let _ = writeln!(md, "|---|---|---|---|---|");
        md += &seat_rows;
        md.push('\n');
    }

    let doc = json!({
        "model": model.name,
        "modes": ms,
        "transmissibility_peaks": matrix,
        "coupling": coupling_json(car),
        "ride": ride_doc,
    });
    crate::report::data::ensure_no_null(&doc, "$")?;
    files.push((
        "data.json".into(),
        (serde_json::to_string_pretty(&doc).map_err(json_err)? + "\n").into_bytes(),
    ));
    files.push(("summary.md".into(), md.clone().into_bytes()));
    let page = html::page_from_markdown(&format!("Full-car report: {}", model.name), &md, &files)?;
    files.push(("index.html".into(), page.into_bytes()));
    Ok(files)
}

fn modes_section(ms: &[Mode]) -> String {
    let mut md = String::from("## Modes\n\nDamped modes of the state space, named by where the motion is (body modes by their energy, wheel modes by the four-wheel pattern: `wheel_hop_bounce` all in phase, `_pitch` front against rear, `_roll` left against right, `_warp` diagonals; `front_axle_tramp` one axle's wheels against each other).\n\n| mode | f_n [Hz] | ζ [-] | most energy |\n|---|---|---|---|\n");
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
            m.kind, m.natural_freq_hz, m.damping_ratio
        );
    }
    md.push_str("\n![Plan view of every mode](modes_plan.svg)\n\n");
    md
}

fn coupling_json(car: &FullCar) -> serde_json::Value {
    let (a, b) = (car.cg_to_front_axle_m, car.cg_to_rear_axle_m);
    let t = 0.5 * (car.front_track_m + car.rear_track_m);
    json!({
        "pitch_dynamic_index": car.pitch_dynamic_index(),
        "pitch_inertia_for_decoupling_kg_m2": car.body_mass_kg * a * b,
        "pitch_coupling_coefficient_kg_m": (a * b * car.body_mass_kg - car.pitch_inertia_kg_m2) / (a + b),
        "roll_dynamic_index": car.roll_dynamic_index(),
        "roll_inertia_for_decoupling_kg_m2": car.body_mass_kg * (t / 2.0).powi(2),
        "roll_coupling_coefficient_kg_m": (t * t / 4.0 * car.body_mass_kg - car.roll_inertia_kg_m2) / t,
    })
}

fn coupling_section(car: &FullCar) -> String {
    let (a, b) = (car.cg_to_front_axle_m, car.cg_to_rear_axle_m);
    let t = 0.5 * (car.front_track_m + car.rear_track_m);
    let m = car.body_mass_kg;
    let mut md = String::from("## Bounce, pitch and roll coupling\n\nZhang et al.'s dynamic index, DI = J/(M a b) for pitch, and its roll analogue J_x/(M (t/2)²) with t the mean track: at DI = 1 a force at one axle (one side) does not move the body point over the other, so front and rear (left and right) behave as independent quarter cars. The coupling coefficient K = (M a b − J)/(a + b) (roll: (M t²/4 − J_x)/t) is the gain of the coupled damping force that Zhang's dual-damper design cancels.\n\n| motion | DI [-] | inertia now [kg m²] | inertia for DI = 1 [kg m²] | coupling coefficient [kg m] |\n|---|---|---|---|---|\n");
    let _ = writeln!(
        md,
        "| pitch | {:.4} | {:.1} | {:.1} | {:.2} |",
        car.pitch_dynamic_index(),
        car.pitch_inertia_kg_m2,
        m * a * b,
        (a * b * m - car.pitch_inertia_kg_m2) / (a + b)
    );
    let _ = writeln!(
        md,
        "| roll | {:.4} | {:.1} | {:.1} | {:.2} |\n",
        car.roll_dynamic_index(),
        car.roll_inertia_kg_m2,
        m * t * t / 4.0,
        (t * t / 4.0 * m - car.roll_inertia_kg_m2) / t
    );
    md
}
