//! `ridelab rms`: RMS of every output on an ISO 8608 road, with ISO 2631-1 comfort values.

use ridelab::plot::units::significant;
use std::fmt::Write;

use clap::ValueEnum;
use serde_json::json;

use super::flags::as_flags;
use super::TableFormat as Format;
use ridelab::analysis::random_response::{RmsResult, RoadExcitation, RoadModel};
use ridelab::analysis::ride::{rms, Method};
use ridelab::report::data::ensure_no_null;
use ridelab::road::{check_rms_speed, Coherence, RoadSpectrum};
use ridelab::{Error, Result};

/// Shown at the end of `ridelab rms --help` (each is run by the tests).
pub const EXAMPLES: &str = "Examples:\n  ridelab rms --road C --speed-m-s 20\n  ridelab rms --model data/ali2023_quarter_car.json --road B --speed-m-s 25 --format json";

#[derive(Debug, clap::Args)]
#[command(after_help = EXAMPLES)]
pub struct Args {
    #[command(flatten)]
    model: super::ModelArg,
    /// Design (half car: coupled, dual_damper, ideal_decoupled; quarter car: passive).
    #[arg(long, value_name = "NAME")]
    design: Option<String>,
    /// ISO 8608 class A–H (geometric mean of the class).
    #[arg(
        long,
        value_name = "CLASS",
        conflicts_with = "gd_n0",
        required_unless_present = "gd_n0"
    )]
    road: Option<char>,
    /// Explicit G_d(n0) in m³ (n0 = 0.1 cycles/m, one-sided).
    #[arg(long = "gd-n0", value_name = "M3", allow_negative_numbers = true)]
    gd_n0: Option<f64>,
    /// Waviness w of G_d(n) = G_d(n0) (n/n0)^-w.
    #[arg(
        long,
        value_name = "W",
        default_value_t = 2.0,
        allow_negative_numbers = true
    )]
    waviness: f64,
    /// Vehicle speed, m/s.
    #[arg(
        long = "speed-m-s",
        value_name = "SPEED",
        allow_negative_numbers = true
    )]
    speed_m_s: f64,
    /// Comfort weighting.
    #[arg(long, value_enum, default_value = "iso2631")]
    weighting: WeightingArg,
    /// Half car: front and rear roads uncorrelated (default: one track, rear delayed by L/v).
    #[arg(long)]
    independent_tracks: bool,
    /// Full car and multibody models: left/right coherence of the two tracks — none, full (the
    /// same road under both) or isotropic (Robson's isotropic surface, waviness 2).
    #[arg(long, value_name = "MODEL", default_value = "isotropic")]
    coherence: String,
    /// Route: auto = exact Lyapunov where it applies (w = 2, no front/rear correlation).
    #[arg(long, value_enum, default_value = "auto")]
    method: MethodArg,
    /// Relative tolerance of the spectral integration.
    #[arg(
        long,
        value_name = "REL",
        default_value = "1e-8",
        allow_negative_numbers = true
    )]
    tolerance: f64,
    /// Output format.
    #[arg(long, value_enum, default_value = "table")]
    format: Format,
}

#[derive(Debug, Clone, Copy, ValueEnum)]
enum WeightingArg {
    Iso2631,
    None,
}

#[derive(Debug, Clone, Copy, ValueEnum)]
enum MethodArg {
    Auto,
    Lyapunov,
    Spectral,
}

pub fn run(a: Args) -> Result<()> {
    let model = a.model.load()?;
    check_rms_speed(a.speed_m_s)?;
    if !(a.tolerance.is_finite() && (1e-12..=1e-2).contains(&a.tolerance)) {
        return Err(Error::InvalidArgument {
            name: "--tolerance".into(),
            value: a.tolerance.to_string(),
            rule: "must be between 1e-12 and 1e-2".into(),
        });
    }
    let road = match (a.road, a.gd_n0) {
        (Some(c), _) => RoadSpectrum::class(c)?.with_waviness(a.waviness)?,
        (None, Some(g)) => RoadSpectrum::explicit(g, a.waviness)?,
        (None, None) => unreachable!("clap requires one of --road, --gd-n0"),
    };
    let road_model = if a.independent_tracks {
        RoadModel::Independent
    } else {
        RoadModel::Default(Coherence::parse(&a.coherence)?)
    };
    let exc = RoadExcitation::for_model(&model, road, a.speed_m_s, road_model)?;
    let design = a
        .design
        .clone()
        .unwrap_or_else(|| model.design_names()[0].to_string());
    let sys = model.state_space(Some(&design))?;
    let method = match a.method {
        MethodArg::Auto => Method::Auto,
        MethodArg::Lyapunov => Method::Lyapunov,
        MethodArg::Spectral => Method::Spectral,
    };
    let mut r = rms(&model, &sys, &exc, method, a.tolerance)?;
    let comfort_reason = if matches!(a.weighting, WeightingArg::None) {
        r.comfort = None;
        Some("not asked for (--weighting none)".to_string())
    } else if r.comfort.is_none() {
        Some(
            "the model has no output named body_accel: ISO 2631-1 comfort weights the body \
             centre's vertical acceleration (in a multibody file, an acceleration output named \
             body_accel, and seat_accel for the seat)"
                .to_string(),
        )
    } else {
        None
    };
    match a.format {
        Format::Json => {
            let mut doc = json!({
                "model": model.name, "design": design, "road": road, "speed_m_s": a.speed_m_s,
                "tracks": if sys.inputs().len() > 1 { serde_json::to_value(exc.tracks).unwrap_or_default() } else { json!("single") },
                "method": r.method, "outputs": r.outputs, "comfort": r.comfort,
                "accuracy": accuracy(&r),
            });
            if let Some(why) = &comfort_reason {
                doc["comfort_reason"] = json!(why);
            }
            ensure_no_null(&doc, "$")?;
            say!(
                "{}",
                serde_json::to_string_pretty(&doc).map_err(Error::from)?
            );
        }
        Format::Table => {
            let mut t = table(&ridelab::error::printable(&model.name), &design, &exc, &r);
            if let (Some(why), WeightingArg::Iso2631) = (&comfort_reason, a.weighting) {
                t.push_str(&format!("ISO 2631-1 comfort: none: {why}\n"));
            }
            say_raw!("{}", t)
        }
    }
    Ok(())
}

/// The accuracy evidence of the route taken (only the keys that apply).
fn accuracy(r: &RmsResult) -> serde_json::Value {
    let mut m = serde_json::Map::new();
    if let Some(v) = r.lyapunov_relative_residual {
        m.insert("lyapunov_relative_residual".into(), json!(v));
    }
    if let Some(v) = r.integration_relative_tolerance {
        m.insert("integration_relative_tolerance".into(), json!(v));
    }
    serde_json::Value::Object(m)
}

fn table(model: &str, design: &str, exc: &RoadExcitation, r: &RmsResult) -> String {
    let mut s = String::new();
    let road = exc.road.class.map_or_else(
        || format!("G_d(n0) = {:e} m^3", exc.road.gd_n0_m3),
        |c| format!("ISO 8608 class {c}"),
    );
    let _ = writeln!(
        s,
        "'{model}', design {design}: {road}, w = {}, {} m/s ({} km/h), method {}",
        exc.road.waviness,
        exc.speed_m_s,
        exc.speed_m_s * 3.6,
        r.method
    );
    let _ = writeln!(s, "{:<24} {:>14} {:<8} note", "output", "rms", "unit");
    for o in &r.outputs {
        let (v, note) = match (o.rms, &o.reason) {
            (Some(v), _) => (
                significant(v, 4),
                o.rms_fraction_of_static_load.map_or(String::new(), |f| {
                    format!("{:.2} % of static load", 100.0 * f)
                }),
            ),
            (None, Some(why)) if why.starts_with("infinite") => ("inf".to_string(), as_flags(why)),
            (None, Some(why)) => ("-".to_string(), as_flags(why)),
            (None, None) => ("-".to_string(), String::new()),
        };
        let _ = writeln!(s, "{:<24} {:>14} {:<8} {}", o.output, v, o.unit, note);
    }
    if let Some(c) = &r.comfort {
        let _ = writeln!(
            s,
            "ISO 2631-1: a_wk (body) = {:.4} m/s^2",
            c.body_accel_wk_rms_m_s2
        );
        if let Some(v) = c.seat_accel_wk_rms_m_s2 {
            let _ = writeln!(s, "            a_wk (seat) = {v:.4} m/s^2");
        }
        if let Some(r) = c.roll_accel_we_rms_rad_s2 {
            let _ = writeln!(
                s,
                "            a_we (roll) = {r:.4} rad/s^2 (k = {} m/rad)",
                c.k_roll_m_per_rad.unwrap_or_default()
            );
        }
        if let Some(p) = c.pitch_accel_we_rms_rad_s2 {
            let _ = writeln!(
                s,
                "            a_we (pitch) = {p:.4} rad/s^2 (k = {} m/rad)",
                c.k_pitch_m_per_rad
            );
        }
        let axes: Vec<String> = c
            .axes
            .iter()
            .map(|a| format!("{} ({})", a.axis, a.output))
            .collect();
        let _ = writeln!(s, "            combined over {}", axes.join(", "));
        let _ = writeln!(
            s,
            "            a_v = {:.4} m/s^2: {}  [{}]",
            c.combined_m_s2, c.label, c.note
        );
    }
    if let Some(res) = r.lyapunov_relative_residual {
        let _ = writeln!(s, "Lyapunov relative residual {res:.1e}");
    }
    if let Some(t) = r.integration_relative_tolerance {
        let _ = writeln!(s, "spectral integration to relative tolerance {t:.0e}");
    }
    s
}
