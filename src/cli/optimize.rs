//! `ridelab optimize`: the design in a box of model keys that minimises one sweep metric
//! subject to bounds on others (`ridelab::optimize`), as a table or JSON, and the model file
//! with the optimum written in (`--out best.json`).

use std::fmt::Write as _;
use std::path::PathBuf;

use ridelab::model::variation::ModelTemplate;
use ridelab::optimize::{optimize, pareto, Bound, Constraint, Optimum, Problem, Status};
use ridelab::plot::{render_svg, LineChart, Mark, Series};
use ridelab::road::RoadSpectrum;
use ridelab::sweep::{MetricOptions, Sweep};
use ridelab::{Error, Result};

use super::sweep::TimeArgs;

/// Shown at the end of `ridelab optimize --help` (each is run by the tests).
pub const EXAMPLES: &str = "Examples:\n  ridelab optimize --vary half_car.front.damping_n_s_per_m=500:3000 --vary half_car.rear.damping_n_s_per_m=500:3000 --minimize comfort_combined_m_s2 --subject-to 'rms_front_travel<=0.01246' --subject-to 'rms_rear_travel<=0.0161' --out best.json\n  ridelab optimize --model data/zhang2016_front_quarter.json --vary quarter_car.damping_n_s_per_m=200:5000 --minimize rms_body_accel --format json\n  ridelab optimize --model data/zhang2016_front_quarter.json --vary quarter_car.damping_n_s_per_m=200:5000 --pareto rms_body_accel,rms_travel --points 7 --plot front.svg";

#[derive(Debug, clap::Args)]
#[command(after_help = EXAMPLES)]
pub struct Args {
    #[command(flatten)]
    model: super::ModelArg,
    /// KEY=lo:hi: a numeric key of the model file (as `sweep --vary`) and its box. Repeatable.
    #[arg(
        long,
        value_name = "KEY=LO:HI",
        required = true,
        allow_hyphen_values = true
    )]
    vary: Vec<String>,
    /// The metric minimised: a column of `ridelab sweep` (rms_body_accel,
    /// comfort_combined_m_s2, mode1_freq_hz, peak_..., time_rms_..., dynamic_index, ...).
    #[arg(long, value_name = "METRIC", required_unless_present = "pareto")]
    minimize: Option<String>,
    /// METRIC<=VALUE or METRIC>=VALUE, a bound on another sweep column. Repeatable.
    #[arg(
        long = "subject-to",
        value_name = "CONSTRAINT",
        allow_hyphen_values = true
    )]
    subject_to: Vec<String>,
    /// Design (half car: coupled, dual_damper, ideal_decoupled).
    #[arg(long, value_name = "NAME")]
    design: Option<String>,
    /// Lowest frequency of the peak metrics' grid, Hz.
    #[arg(long, value_name = "HZ", default_value_t = 0.1)]
    fmin_hz: f64,
    /// Highest frequency of the peak metrics' grid, Hz.
    #[arg(long, value_name = "HZ", default_value_t = 20.0)]
    fmax_hz: f64,
    /// Points of the peak metrics' grid (`sweep --points`; here `--points` counts the Pareto
    /// front's points).
    #[arg(long, value_name = "N", default_value_t = 400)]
    grid_points: usize,
    /// METRIC_A,METRIC_B: trace the trade-off between two metrics (both minimised, under every
    /// --subject-to) instead of one optimum, on --points points.
    #[arg(long, value_name = "METRICS", value_delimiter = ',')]
    pareto: Vec<String>,
    /// Points of the Pareto front.
    #[arg(long, value_name = "N", default_value_t = 9)]
    points: usize,
    /// With --pareto: the front as an SVG figure.
    #[arg(long, value_name = "FILE")]
    plot: Option<PathBuf>,
    /// ISO 8608 road class of the RMS metrics.
    #[arg(long, value_name = "CLASS", default_value = "C")]
    road: char,
    /// Speed of the RMS metrics, m/s.
    #[arg(long, value_name = "SPEED", default_value_t = 20.0)]
    speed_m_s: f64,
    /// RMS metrics: every road input on its own uncorrelated road.
    #[arg(long)]
    independent_tracks: bool,
    /// RMS metrics, two tracks: none, full or isotropic.
    #[arg(long, value_name = "MODEL", default_value = "isotropic")]
    coherence: String,
    #[command(flatten)]
    time: TimeArgs,
    /// Starts: the box's centre, then Latin-hypercube points.
    #[arg(long, value_name = "N", default_value_t = 4)]
    starts: usize,
    /// Evaluations at most (all starts and the check).
    #[arg(long, value_name = "N", default_value_t = 400)]
    max_evaluations: usize,
    /// Seed of the starts.
    #[arg(long, value_name = "N", default_value_t = 1)]
    seed: u64,
    /// Relative improvement a neighbour must show for the check to call the optimum local.
    #[arg(long, value_name = "REL", default_value_t = 1e-4)]
    tolerance: f64,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Table)]
    format: Format,
    /// Write the model file with the optimum in it (JSON; written atomically).
    #[arg(long, value_name = "FILE")]
    out: Option<PathBuf>,
}

#[derive(Debug, Clone, Copy, clap::ValueEnum)]
enum Format {
    Table,
    Json,
}

fn bound(spec: &str) -> Result<Bound> {
    let bad = |rule: &str| Error::argument("--vary", spec, rule);
    let (key, range) = spec
        .split_once('=')
        .ok_or_else(|| bad("must read KEY=LO:HI"))?;
    let (lo, hi) = range
        .split_once(':')
        .ok_or_else(|| bad("must read KEY=LO:HI"))?;
    let num = |s: &str| -> Result<f64> {
        s.trim()
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| bad("has an end that is not a finite number"))
    };
    let (lo, hi) = (num(lo)?, num(hi)?);
    if lo >= hi {
        return Err(bad("needs LO < HI"));
    }
    Ok(Bound {
        key: key.trim().to_string(),
        lo,
        hi,
    })
}

/// The metric minimised: --minimize, or the first of --pareto.
fn objective(a: &Args) -> Result<String> {
    match (&a.minimize, a.pareto.as_slice()) {
        (Some(m), []) => Ok(m.clone()),
        (None, [first, _]) => Ok(first.clone()),
        (Some(_), [_, ..]) => Err(Error::argument(
            "--minimize",
            a.minimize.as_deref().unwrap_or_default(),
            "goes with one optimum; --pareto names both metrics of a trade-off",
        )),
        (None, list) => Err(Error::argument(
            "--pareto",
            list.join(","),
            "takes two metrics, METRIC_A,METRIC_B (three-way fronts are not built yet)",
        )),
    }
}

fn problem(a: &Args, model: &ridelab::Model) -> Result<Problem> {
    let bounds = a
        .vary
        .iter()
        .map(|s| bound(s))
        .collect::<Result<Vec<_>>>()?;
    let subject_to = a
        .subject_to
        .iter()
        .map(|s| Constraint::parse(s))
        .collect::<Result<Vec<_>>>()?;
    let label = a
        .model
        .path
        .as_ref()
        .map_or("built-in Zhang 2016 model".to_string(), |p| {
            p.display().to_string()
        });
    let template = ModelTemplate::new(model, &label);
    for b in &bounds {
        template.check_key(&b.key)?;
    }
    let minimize = objective(a)?;
    let names: Vec<&str> = std::iter::once(minimize.as_str())
        .chain(a.pareto.iter().map(String::as_str))
        .chain(subject_to.iter().map(|c| c.metric.as_str()))
        .collect();
    let (mut metrics, time) = ridelab::optimize::metric_groups(&names);
    if metrics.coupling && !matches!(model.vehicle, ridelab::Vehicle::HalfCar(_)) {
        metrics.coupling = false;
    }
    let keys: Vec<&str> = bounds.iter().map(|b| b.key.as_str()).collect();
    ridelab::sweep::check_sweep(model, metrics, &keys)?;
    if let Some(d) = &a.design {
        model.state_space(Some(d))?;
    }
    ridelab::road::check_rms_speed(a.speed_m_s)?;
    let grid = ridelab::lti::FrequencyGrid::linear(a.fmin_hz, a.fmax_hz, a.grid_points)?;
    let options = MetricOptions {
        metrics,
        freq_hz: grid.freq_hz().to_vec(),
        road: RoadSpectrum::class(a.road)?,
        speed_m_s: a.speed_m_s,
        road_model: if a.independent_tracks {
            ridelab::analysis::random_response::RoadModel::Independent
        } else {
            ridelab::analysis::random_response::RoadModel::Default(ridelab::road::Coherence::parse(
                &a.coherence,
            )?)
        },
        time: if time {
            Some(a.time.options(model, a.road, a.speed_m_s)?)
        } else {
            None
        },
    };
    Ok(Problem {
        sweep: Sweep {
            template,
            keys: bounds.iter().map(|b| b.key.clone()).collect(),
            points: Vec::new(),
            design: a.design.clone(),
            options,
        },
        bounds,
        minimize,
        subject_to,
        starts: a.starts,
        max_evaluations: a.max_evaluations,
        seed: a.seed,
        tolerance: a.tolerance,
    })
}

pub fn run(a: Args) -> Result<()> {
    let model = a.model.load()?;
    let p = problem(&a, &model)?;
    if let Some(out) = &a.out {
        // refused before the work, not after
        super::require_extension(out, "--out", "json")?;
    }
    let shown = std::sync::atomic::AtomicUsize::new(0);
    let progress = |n: usize, best: Option<f64>| {
        // a line every 25 designs: long runs show they move, short ones stay quiet
        if n >= shown.load(std::sync::atomic::Ordering::Relaxed) + 25 {
            shown.store(n, std::sync::atomic::Ordering::Relaxed);
            eprintln!(
                "ridelab: optimize: {n} designs evaluated, best feasible {} so far",
                best.map_or("none".into(), |b| format!("{}={b:.6}", p.minimize))
            );
        }
    };
    if let [_, second] = a.pareto.as_slice() {
        eprintln!(
            "ridelab: optimize: tracing {} points of {} against {} ({} searches) ...",
            a.points, p.minimize, second, a.points
        );
        return run_pareto(&a, &model, &p, second, &|_, _| {});
    }
    if a.plot.is_some() {
        return Err(Error::argument(
            "--plot",
            a.plot
                .as_ref()
                .map(|p| p.display().to_string())
                .unwrap_or_default(),
            "draws a Pareto front: give --pareto A,B",
        ));
    }
    let result = optimize(&p, &progress)?;
    if let Some(out) = &a.out {
        let best = ridelab::optimize::model_of(&p, &result.best.values)?;
        let text = serde_json::to_string_pretty(&best.to_json()).map_err(Error::from)? + "\n";
        ridelab::atomic::write(out, text.as_bytes())?;
    }
    let text = match a.format {
        Format::Json => {
            let mut doc = serde_json::to_value(&result).map_err(Error::from)?;
            doc["model"] = serde_json::json!(model.name);
            doc["minimize"] = serde_json::json!(p.minimize);
            doc["subject_to"] = serde_json::json!(p.subject_to);
            doc["bounds"] = serde_json::json!(p.bounds);
            if let Some(o) = &a.out {
                doc["written"] = serde_json::json!(o.display().to_string());
            }
            serde_json::to_string_pretty(&doc).map_err(Error::from)? + "\n"
        }
        Format::Table => table(&p, &result),
    };
    super::write_stdout(format_args!("{text}"))
}

fn cell(v: Option<f64>) -> String {
    v.map_or("–".into(), |v| format!("{v:.6}"))
}

fn table(p: &Problem, r: &Optimum) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{}",
        match r.status {
            Status::Confirmed => format!(
                "optimum: no feasible design within ±{:.0} % of each key's box is better by more than {:e} (relative)",
                100.0 * r.check.radius,
                p.tolerance
            ),
            Status::Local => "a local optimum: the check found a better neighbour (below); try more --starts".into(),
            Status::Infeasible => "infeasible: no start met every constraint; the least violating design is shown".into(),
        }
    );
    let _ = writeln!(s, "{:<44} {:>14} {:>14}", "", "optimum", "model's own");
    for (k, key) in r.keys.iter().enumerate() {
        let _ = writeln!(
            s,
            "{key:<44} {:>14.6} {:>14.6}",
            r.best.values[k], r.start.values[k]
        );
    }
    let _ = writeln!(
        s,
        "{:<44} {:>14} {:>14}",
        format!("minimize {}", p.minimize),
        cell(r.best.objective),
        cell(r.start.objective)
    );
    for (i, c) in p.subject_to.iter().enumerate() {
        let op = match c.relation {
            ridelab::optimize::Relation::AtMost => "<=",
            ridelab::optimize::Relation::AtLeast => ">=",
        };
        let _ = writeln!(
            s,
            "{:<44} {:>14} {:>14}{}",
            format!("{} {op} {}", c.metric, c.limit),
            cell(r.best.constrained[i]),
            cell(r.start.constrained[i]),
            if r.active[i] { "  (active)" } else { "" }
        );
    }
    let _ = writeln!(
        s,
        "{} designs evaluated from {} starts; check: {} neighbours, {} feasible",
        r.evaluations,
        r.starts.len(),
        r.check.neighbours,
        r.check.feasible_neighbours
    );
    if let Some(b) = &r.check.better {
        let _ = writeln!(
            s,
            "better neighbour: {} = {} at {:?}",
            p.minimize,
            cell(b.objective),
            b.values
        );
    }
    s
}

fn run_pareto(
    a: &Args,
    model: &ridelab::Model,
    p: &Problem,
    second: &str,
    progress: &(dyn Fn(usize, Option<f64>) + Sync),
) -> Result<()> {
    if a.out.is_some() {
        return Err(Error::argument(
            "--out",
            a.out
                .as_ref()
                .map(|p| p.display().to_string())
                .unwrap_or_default(),
            "writes one optimum's model file; a front's designs are in its JSON (--format json)",
        ));
    }
    if let Some(plot) = &a.plot {
        super::require_extension(plot, "--plot", "svg")?;
    }
    let front = pareto(p, second, a.points, progress)?;
    if let Some(plot) = &a.plot {
        let x: Vec<f64> = front.points.iter().map(|q| q.objectives[0]).collect();
        let y: Vec<f64> = front.points.iter().map(|q| q.objectives[1]).collect();
        let chart = LineChart {
            title: format!("Trade-off of {}", model.name),
            x_label: format!("{} [{}]", front.metrics[0], front.units[0]),
            y_label: format!("{} [{}]", front.metrics[1], front.units[1]),
            series: vec![
                Series::xy("", &x, &y),
                Series::marked("Pareto-optimal designs", &x, &y, Mark::Dots),
            ],
            note: Some(format!(
                "each point minimises {} with {} bounded; {} designs evaluated",
                front.metrics[0], front.metrics[1], front.evaluations
            )),
            size_px: (760, 460),
            ..Default::default()
        };
        ridelab::atomic::write(plot, render_svg(&chart)?.as_bytes())?;
    }
    let text = match a.format {
        Format::Json => {
            let mut doc = serde_json::to_value(&front).map_err(Error::from)?;
            doc["model"] = serde_json::json!(model.name);
            doc["subject_to"] = serde_json::json!(p.subject_to);
            doc["bounds"] = serde_json::json!(p.bounds);
            serde_json::to_string_pretty(&doc).map_err(Error::from)? + "\n"
        }
        Format::Table => {
            let mut s = format!(
                "{} Pareto-optimal designs of {} against {} ({} found dominated, {} designs evaluated)\n",
                front.points.len(),
                front.metrics[0],
                front.metrics[1],
                front.dominated,
                front.evaluations
            );
            let _ = writeln!(
                s,
                "columns: {}, {}, {}",
                front.metrics[0],
                front.metrics[1],
                front.keys.join(", ")
            );
            for q in &front.points {
                let _ = write!(s, "{:>14.6} {:>14.6}", q.objectives[0], q.objectives[1]);
                for v in &q.values {
                    let _ = write!(s, " {v:>14.4}");
                }
                s.push('\n');
            }
            s
        }
    };
    super::write_stdout(format_args!("{text}"))
}
