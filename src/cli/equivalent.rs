//! `ridelab equivalent`: the harmonic-test (equivalent) transmissibility of a controlled or
//! linear suspension, beside the linear model's |H|, as JSON or CSV and optionally an SVG.

use ridelab::{Input, Output};
use std::path::PathBuf;

use serde_json::json;

use ridelab::lti::Spacing;
use ridelab::plot::line_chart::{render_stacked_svg, LineChart, Mark, Series};
use ridelab::time::control::CONTROLLER_GRAMMAR;
use ridelab::time::equivalent::{equivalent_transmissibility, HarmonicTest, Settle};
use ridelab::{Error, Result};

use super::grid::GridArgs;
use super::DataFormat;

/// Shown at the end of `ridelab equivalent --help` (each is run by the tests).
pub const EXAMPLES: &str = "Examples:\n  ridelab equivalent --controller skyhook --outputs body_disp --fmin-hz 0.5 --fmax-hz 10 --points 20 --plot eq.svg --out eq.json";

#[derive(Debug, clap::Args)]
#[command(after_help = format!("Controller SPEC: {CONTROLLER_GRAMMAR}\n\n{EXAMPLES}"))]
#[command(
    mut_arg("fmin_hz", |a| a.help("Lowest frequency of a spaced grid, Hz [default: 0.5]")),
    mut_arg("fmax_hz", |a| a.help("Highest frequency of a spaced grid, Hz [default: 20]")),
    mut_arg("points", |a| a.help("Number of grid points [default: 40]")),
    mut_arg("spacing", |a| a.help("Grid spacing [default: linear]"))
)]
pub struct Args {
    #[command(flatten)]
    model: super::ModelArg,
    #[command(flatten)]
    suspension: super::SuspensionArg,
    /// The road input driven (default: the front / only wheel); the others stay flat.
    #[arg(long, value_name = "NAME")]
    input: Option<String>,
    /// Outputs (displacements give transmissibility in m/m), comma-separated.
    #[arg(
        long,
        value_name = "NAMES",
        value_delimiter = ',',
        default_value = "body_disp"
    )]
    outputs: Vec<String>,
    /// Harmonic amplitude, m (a nonlinear system's curve depends on it).
    #[arg(
        long,
        value_name = "METRES",
        default_value_t = 0.025,
        allow_hyphen_values = true
    )]
    amp_m: f64,
    /// A fixed settle instead of a measured one: at least this many seconds and 10 periods at
    /// each frequency, then 4 periods measured (the transient left is not estimated).
    #[arg(
        long,
        value_name = "SECONDS",
        allow_hyphen_values = true,
        conflicts_with_all = ["tolerance", "max_settle_s"]
    )]
    settle_s: Option<f64>,
    /// Settle each frequency until the transient left in every ratio is estimated below this
    /// share of it (blocks of whole periods of at least 0.5 s; the last block is measured).
    #[arg(
        long,
        value_name = "RELATIVE",
        default_value_t = 1e-3,
        allow_hyphen_values = true
    )]
    tolerance: f64,
    /// The longest settle allowed at one frequency, s; a frequency still settling then is
    /// flagged (`converged: false` with the reason) and warned about.
    #[arg(
        long,
        value_name = "SECONDS",
        default_value_t = 40.0,
        allow_hyphen_values = true
    )]
    max_settle_s: f64,
    /// The integrator of a controlled run that is not stepped exactly: `auto` takes the
    /// Rosenbrock-W scheme (ROS34PW2, rtol a tenth of --tolerance, at most 1e-4) for a loop with
    /// stiff states of its own (the MR damper) and Dormand–Prince (rtol 1e-7) otherwise;
    /// `dormand-prince` always the latter (a second route).
    #[arg(long, value_enum, default_value = "auto")]
    integrator: Integrator,
    /// Grid (default 0.5–20 Hz, 40 linear points); one simulation per point.
    #[command(flatten)]
    grid: GridArgs,
    /// Output format.
    #[arg(long, value_enum, default_value = "json")]
    format: DataFormat,
    /// Write the data here (default: stdout).
    #[arg(long, value_name = "FILE")]
    out: Option<PathBuf>,
    /// Also plot the curves beside the linear |H| of the model's default design.
    #[arg(long, value_name = "FILE")]
    plot: Option<PathBuf>,
}

/// Which scheme integrates a controlled harmonic run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum Integrator {
    Auto,
    DormandPrince,
}

pub fn run(a: Args) -> Result<()> {
    let model = a.model.load()?;
    if let Some(p) = &a.plot {
        super::require_extension(p, "--plot", "svg")?;
    }
    let grid = a.grid.grid(Some((0.5, 20.0, 40, Spacing::Linear)))?;
    let suspension = a.suspension.suspension()?;
    let linear = model.state_space(a.suspension.design.as_deref())?;
    let input = match &a.input {
        Some(name) => linear.input_index(name)?,
        None => 0,
    };
    let outputs: Vec<&str> = a.outputs.iter().map(String::as_str).collect();
    for o in &outputs {
        linear.output_index(o)?;
    }
    let test = HarmonicTest {
        amp_m: a.amp_m,
        input,
        settle: match a.settle_s {
            Some(settle_s) => Settle::Fixed { settle_s },
            None => Settle::Converged {
                tolerance: a.tolerance,
                max_s: a.max_settle_s,
            },
        },
        stiff_scheme: a.integrator == Integrator::Auto,
        ..HarmonicTest::default()
    };
    ridelab::time::equivalent::check_size(&model.state_space(None)?, grid.freq_hz(), &test)?;
    let warnings = transient_warnings(&linear, &a, &grid)?;
    for w in &warnings {
        eprintln!("ridelab: warning: {w}");
    }
    eprintln!(
        "ridelab: {} harmonic runs ({} cm on {}) ...",
        grid.len(),
        100.0 * a.amp_m,
        linear.inputs()[input].name
    );
    let eq = equivalent_transmissibility(&model, &suspension, &outputs, grid.freq_hz(), &test)?;
    let mut warnings = warnings;
    let unsettled = eq.unconverged_hz();
    if !unsettled.is_empty() {
        let hz: Vec<String> = unsettled.iter().map(|f| f.to_string()).collect();
        warnings.push(format!(
            "at {} Hz the ratios did not settle within --tolerance {}: those values hold a \
             transient or a response that does not repeat (each frequency's `settling` says how \
             much, why, and what was measured instead)",
            hz.join(", "),
            a.tolerance
        ));
        eprintln!(
            "ridelab: warning: {}",
            warnings.last().expect("just pushed")
        );
    }
    let fr = ridelab::lti::freqresp(&linear, grid.freq_hz())?;
    let input_name = linear.inputs()[input].name.clone();
    let lin: Vec<Vec<f64>> = outputs
        .iter()
        .map(|o| {
            Ok(fr
                .channel(Output(o), Input(&input_name))?
                .iter()
                .map(|z| z.norm())
                .collect())
        })
        .collect::<Result<_>>()?;
    let text = match a.format {
        DataFormat::Json => {
            let v = json!({
                "model": model.name,
                "input": input_name,
                "equivalent": eq,
                "linear_design": a.suspension.design.clone().unwrap_or_else(|| model.design_names()[0].to_string()),
                "warnings": warnings,
                "linear_magnitude": outputs.iter().zip(&lin).map(|(o, v)| json!({"output": o, "values": v})).collect::<Vec<_>>(),
            });
            ridelab::report::data::ensure_no_null(&v, "$")?;
            serde_json::to_string_pretty(&v).map_err(Error::from)? + "\n"
        }
        DataFormat::Csv => {
            let mut s = String::from("freq_hz");
            for o in &outputs {
                s.push_str(&format!(",{o}_fundamental,{o}_peak,{o}_rms,{o}_linear"));
            }
            // how each row settled (empty where a fixed settle does not say)
            s.push_str(",settle_s,measured_s,converged,transient_estimate\n");
            for (k, f) in eq.freq_hz.iter().enumerate() {
                s.push_str(&f.to_string());
                for (c, l) in eq.curves.iter().zip(&lin) {
                    s.push_str(&format!(
                        ",{},{},{},{}",
                        c.fundamental[k], c.peak[k], c.rms[k], l[k]
                    ));
                }
                let st = &eq.settling[k];
                let text = |v: Option<String>| v.unwrap_or_default();
                s.push_str(&format!(
                    ",{},{},{},{}\n",
                    st.settle_s,
                    st.measured_s,
                    text(st.converged.map(|c| c.to_string())),
                    text(st.transient_estimate.map(|e| e.to_string()))
                ));
            }
            s
        }
    };
    let mut plot_svg = None;
    if let Some(p) = &a.plot {
        // |H| on a dense grid: the harmonic tests are too sparse to show where a peak is.
        let (lo, hi) = eq
            .freq_hz
            .iter()
            .fold((f64::INFINITY, 0.0f64), |(a, b), f| (a.min(*f), b.max(*f)));
        let dense_hz: Vec<f64> = (0..=800)
            .map(|k| lo + (hi - lo) * k as f64 / 800.0)
            .collect();
        let dense = ridelab::lti::freqresp(&linear, &dense_hz)?;
        let dense_mag = |output: &str| -> Result<Vec<f64>> {
            Ok(dense
                .channel(Output(output), Input(&input_name))?
                .iter()
                .map(|z| z.norm())
                .collect())
        };
        let charts: Vec<LineChart> = eq
            .curves
            .iter()
            .map(|c| -> Result<LineChart> {
                let l = &dense_mag(&c.output)?;
                Ok(LineChart {
                    title: c.output.clone(),
                    x_label: "frequency [Hz]".into(),
                    y_label: format!("{} / {} [-]", c.output, input_name),
                    series: vec![
                        Series::xy("linear |H|", &dense_hz, l),
                        Series::marked(
                            format!("equivalent, {} cm (fundamental)", 100.0 * a.amp_m),
                            &eq.freq_hz,
                            &c.fundamental,
                            Mark::Dots,
                        ),
                        Series::marked("equivalent (peak)", &eq.freq_hz, &c.peak, Mark::Crosses),
                    ],
                    x_log: false,
                    note: None,
                    size_px: (900, 320),
                    y_from_zero: true,
                    ..Default::default()
                })
            })
            .collect::<Result<_>>()?;
        let svg = render_stacked_svg(
            &format!(
                "{}: equivalent transmissibility, {} cm at {input_name}",
                model.name,
                100.0 * a.amp_m
            ),
            &charts,
            (900, 30 + 320 * charts.len() as u32),
        )?;
        plot_svg = Some((p.as_path(), svg));
    }
    let side: Vec<(&std::path::Path, &[u8])> =
        plot_svg.iter().map(|(p, s)| (*p, s.as_bytes())).collect();
    super::emit_with(a.out.as_ref(), &text, &side)
}

/// A linear design whose slowest mode outlasts the settling time: the measured periods still
/// hold the free transient, so the ratios are not the steady-state ones. (A controller's
/// damping is its own; the warning is for linear designs, whose poles say it exactly.)
fn transient_warnings(
    linear: &ridelab::StateSpace,
    a: &Args,
    grid: &ridelab::FrequencyGrid,
) -> Result<Vec<String>> {
    let Some(settle_s) = a.settle_s else {
        // a measured settle judges the transient itself (and flags what did not settle)
        return Ok(Vec::new());
    };
    if a.suspension.controller.is_some() {
        return Ok(Vec::new());
    }
    let slowest = linear
        .poles()?
        .iter()
        .map(|p| -p.re)
        .fold(f64::INFINITY, f64::min);
    let f_max = grid.freq_hz().iter().fold(0.0, |m: f64, &f| m.max(f));
    let settle = settle_s.max(10.0 / f_max.max(f64::MIN_POSITIVE));
    // 5 time constants leave e^-5 < 1 % of the transient
    if slowest <= 0.0 {
        return Ok(vec![
            "the design has an undamped mode (a pole on the imaginary axis): its transient never \
             decays, so the ratios include it and depend on --settle-s"
                .to_string(),
        ]);
    }
    let tau = 1.0 / slowest;
    if 5.0 * tau > settle {
        return Ok(vec![format!(
            "the slowest mode decays with time constant {tau:.3} s; after the {settle:.3} s of \
             settling {:.1} % of the transient is left in the measured periods; use \
             --settle-s {:.0} or more for steady-state ratios",
            100.0 * (-settle / tau).exp(),
            (5.0 * tau).ceil()
        )]);
    }
    Ok(Vec::new())
}
