//! `ridelab simulate`: a time response of a linear design (exact discretisation) or a controlled
//! suspension (adaptive Dormand–Prince) to a road SPEC, as CSV or JSON, optionally plotted.

use std::path::PathBuf;

use serde_json::{json, Map};

use ridelab::plot::time_series::{settled_end_s, time_series_svg};
use ridelab::report::time_table::{time_csv, write_time_json, TimeCsv};
use ridelab::time::control::CONTROLLER_GRAMMAR;
use ridelab::time::lift_off::{LiftOff, WatchLiftOff};
use ridelab::time::response::Collect;
use ridelab::time::road::ROAD_GRAMMAR;
use ridelab::time::scenario::{road_inputs_with, simulate_into, RearRoad, Suspension};
use ridelab::time::{time_grid, RoadSignal};
use ridelab::{Error, Result};

use super::DataFormat;

/// Shown at the end of `ridelab simulate --help` (each is run by the tests).
pub const EXAMPLES: &str = "Examples:\n  ridelab simulate --road pulse --duration-s 4 --outputs body_accel,pitch_accel --plot pulse.svg --out pulse.csv\n  ridelab simulate --road iso8608:class=C,speed_m_s=20 --rear-road delayed --duration-s 10 --controller skyhook --out road.csv";

#[derive(Debug, clap::Args)]
#[command(after_help = format!("Road SPEC: {ROAD_GRAMMAR}\n\nController SPEC: {CONTROLLER_GRAMMAR}\n\n{EXAMPLES}"))]
pub struct Args {
    #[command(flatten)]
    model: super::ModelArg,
    #[command(flatten)]
    suspension: super::SuspensionArg,
    /// The road under the front wheel (the only wheel of a quarter car), e.g. `pulse`,
    /// `sine:amp_m=0.025,freq_hz=1.5`, `iso8608:class=C,speed_m_s=20,seed=1`.
    #[arg(long, value_name = "SPEC", allow_hyphen_values = true)]
    road: String,
    /// The rear wheel's road: a SPEC, `delayed` (the front road wheelbase/speed later) or
    /// nothing (default: flat, as in Zhang's Figs. 8 and 11).
    #[arg(long, value_name = "SPEC", allow_hyphen_values = true)]
    rear_road: Option<String>,
    /// Vehicle speed for `--rear-road delayed` when the front road has none, m/s.
    #[arg(long, value_name = "SPEED", allow_hyphen_values = true)]
    speed_m_s: Option<f64>,
    /// Full car and multibody models: left/right coherence of a random road's two tracks —
    /// none, full (the same road under both) or isotropic (Robson's isotropic surface).
    #[arg(long, value_name = "MODEL", default_value = "isotropic")]
    coherence: String,
    /// Length of the run, s.
    #[arg(long, value_name = "SECONDS", allow_hyphen_values = true)]
    duration_s: f64,
    /// Output sample interval, s (also the exact-discretisation step).
    #[arg(
        long,
        value_name = "SECONDS",
        default_value_t = 0.001,
        allow_hyphen_values = true
    )]
    dt_s: f64,
    /// Outputs to write, comma-separated (default: all).
    #[arg(long, value_name = "NAMES", value_delimiter = ',')]
    outputs: Vec<String>,
    /// Output format.
    #[arg(long, value_enum, default_value = "csv")]
    format: DataFormat,
    /// Write the data here (default: stdout).
    #[arg(long, value_name = "FILE")]
    out: Option<PathBuf>,
    /// Also plot the chosen outputs over time as SVG (the whole run; see --plot-until-s).
    #[arg(long, value_name = "FILE")]
    plot: Option<PathBuf>,
    /// End the plot's time axis at S seconds (the plot's title then says how much of the run it
    /// shows); `--plot-until-s settled` ends it a little after the last output settles to within 5 %.
    #[arg(long, value_name = "S", requires = "plot")]
    plot_until_s: Option<String>,
}

pub fn run(a: Args) -> Result<()> {
    let model = a.model.load()?;
    let front = RoadSignal::parse(&a.road)?;
    let rear = match a.rear_road.as_deref() {
        None => RearRoad::Flat,
        Some("delayed") => RearRoad::Delayed {
            speed_m_s: a.speed_m_s,
        },
        Some(spec) => RearRoad::Signal(RoadSignal::parse(spec)?),
    };
    if let Some(v) = a.speed_m_s {
        ridelab::road::check_speed(v)?;
    }
    if let Some(p) = &a.plot {
        super::require_extension(p, "--plot", "svg")?;
    }
    let plot_until = match a.plot_until_s.as_deref() {
        None => None,
        Some("settled") => Some(PlotEnd::Settled),
        Some(v) => match v.parse::<f64>() {
            Ok(t) if t.is_finite() && t > 0.0 => Some(PlotEnd::At(t)),
            _ => {
                return Err(Error::argument(
                    "--plot-until-s",
                    v,
                    "must be a positive number of seconds or `settled`",
                ))
            }
        },
    };
    let suspension = a.suspension.suspension()?;
    let coherence = ridelab::road::Coherence::parse(&a.coherence)?;
    let roads = road_inputs_with(&model, front, rear, coherence)?;
    let time_s = time_grid(a.duration_s, a.dt_s)?;
    let mut context = Map::new();
    context.insert("model".into(), json!(model.name));
    match &suspension {
        Suspension::Design(d) => {
            let name = d
                .clone()
                .unwrap_or_else(|| model.design_names()[0].to_string());
            context.insert("design".into(), json!(name));
        }
        Suspension::Controller(c) => {
            context.insert("controller".into(), json!(c));
            context.insert("controller_label".into(), json!(c.label()));
        }
    }
    context.insert("road".into(), json!(a.road));
    if model.on_two_tracks() {
        context.insert("coherence".into(), json!(a.coherence));
    }
    context.insert(
        "rear_road".into(),
        json!(a.rear_road.as_deref().unwrap_or("flat")),
    );

    if a.plot.is_none() {
        // Streamed: CSV rows leave as they are computed; JSON (laid out per channel) holds the
        // values, never the text.
        let mut out = super::Output::open(a.out.as_ref())?;
        let mut put = |chunk: &str| -> Result<bool> {
            out.put(chunk)?;
            Ok(!out.closed())
        };
        match a.format {
            DataFormat::Csv => {
                // formatted and written on the second core while the run goes on
                let mut csv = TimeCsv::new(&mut put);
                let mut lifted = Vec::new();
                ridelab::time::pipeline::pipelined(&mut csv, |sink| {
                    let mut watch = WatchLiftOff::new(sink, model.static_tyre_loads_n());
                    let run =
                        simulate_into(&model, &suspension, roads, &time_s, &a.outputs, &mut watch);
                    lifted = watch.lift_offs();
                    run
                })?;
                warn_lift_off(&lifted);
            }
            DataFormat::Json => {
                let mut all = Collect::with_capacity(time_s.len());
                let lifted =
                    run_watched(&model, &suspension, roads, &time_s, &a.outputs, &mut all)?;
                warn_lift_off(&lifted);
                context.insert("lift_off".into(), json!(lifted));
                write_time_json(&all.into_response(), &context, &mut put)?;
            }
        }
        return out.finish();
    }

    let mut all = Collect::with_capacity(time_s.len());
    let lifted = run_watched(&model, &suspension, roads, &time_s, &a.outputs, &mut all)?;
    warn_lift_off(&lifted);
    context.insert("lift_off".into(), json!(lifted));
    let resp = all.into_response();
    // with a plot, the data file and the SVG are written together (all or none), so the text
    // is built whole first (about 24 bytes a number)
    ridelab::budget::check_memory(
        &format!(
            "the text of {} samples x {} outputs",
            resp.time_s.len(),
            resp.channels.len()
        ),
        24.0 * (resp.time_s.len() * (resp.channels.len() + 1)) as f64,
        "--duration-s / --dt-s / --outputs",
        format!("{} samples", resp.time_s.len()),
    )?;
    let text = match a.format {
        DataFormat::Csv => time_csv(&resp),
        DataFormat::Json => {
            let mut text = String::new();
            write_time_json(&resp, &context, &mut |chunk: &str| {
                text.push_str(chunk);
                Ok(true)
            })?;
            text
        }
    };
    let mut plot_svg = None;
    if let Some(p) = &a.plot {
        let label = match &suspension {
            Suspension::Design(d) => d.clone().unwrap_or_else(|| model.design_names()[0].into()),
            Suspension::Controller(c) => c.label(),
        };
        let shown: Vec<String> = if a.outputs.is_empty() {
            default_plot_outputs(&resp)
        } else {
            a.outputs.clone()
        };
        let runs = [(label, &resp)];
        let end_s = match plot_until {
            None => None,
            Some(PlotEnd::At(t)) => Some(t),
            Some(PlotEnd::Settled) => Some(settled_end_s(&runs, &shown)?),
        };
        let svg = time_series_svg(
            &format!("{} — {}", model.name, a.road),
            &runs,
            &shown,
            end_s,
        )?;
        plot_svg = Some((p.as_path(), svg));
    }
    let side: Vec<(&std::path::Path, &[u8])> =
        plot_svg.iter().map(|(p, s)| (*p, s.as_bytes())).collect();
    super::emit_with(a.out.as_ref(), &text, &side)?;
    if let Some(p) = &a.plot {
        eprintln!("wrote {}", p.display());
    }
    Ok(())
}

/// Runs into `sink` while watching every tyre for lift-off (the linear model's limit).
fn run_watched(
    model: &ridelab::Model,
    suspension: &Suspension,
    roads: Vec<RoadSignal>,
    time_s: &[f64],
    outputs: &[String],
    sink: &mut dyn ridelab::time::response::TimeSink,
) -> Result<Vec<LiftOff>> {
    let mut watch = WatchLiftOff::new(sink, model.static_tyre_loads_n());
    simulate_into(model, suspension, roads, time_s, outputs, &mut watch)?;
    Ok(watch.lift_offs())
}

/// One warning line per tyre that would have left the road.
fn warn_lift_off(lifted: &[LiftOff]) {
    for l in lifted {
        eprintln!("warning: {}", l.describe());
    }
}

/// Where `--plot-until-s` ends the time axis.
#[derive(Debug, Clone, Copy)]
enum PlotEnd {
    At(f64),
    Settled,
}

/// With no `--outputs`, the plot shows what engineers read first (not all ~30 channels).
fn default_plot_outputs(r: &ridelab::time::TimeResponse) -> Vec<String> {
    let wanted = [
        "body_accel",
        "pitch_accel",
        "front_travel",
        "rear_travel",
        "travel",
        "front_tyre_deflection",
        "tyre_deflection",
    ];
    wanted
        .iter()
        .filter(|w| r.channel_index(w).is_ok())
        .map(|w| w.to_string())
        .collect()
}
