//! `ridelab sweep`: evaluate a grid or Latin hypercube of model variants in parallel and write
//! one row per design as CSV (units in the header) or JSON lines; `--shard K/N` runs one slice.

use std::io::IsTerminal;
use std::path::PathBuf;
use std::time::Instant;

use indicatif::{ProgressBar, ProgressStyle};

use ridelab::lti::FrequencyGrid;
use ridelab::model::variation::ModelTemplate;
use ridelab::report::sweep_parts::{self, Manifest};
use ridelab::report::sweep_table::{sweep_csv, sweep_jsonl};
use ridelab::road::RoadSpectrum;
use ridelab::sweep::{
    grid_points, latin_hypercube, shard_range, MetricOptions, MetricSet, Outcome, Sweep, Variation,
};
use ridelab::time::control::ControllerSpec;
use ridelab::time::metrics::{time_metrics, TimeMetricOptions, CONTROLLER_KEY_PREFIX};
use ridelab::{Error, Result};

use super::sweep_cluster::{self, ClusterArgs, LogProgress, MergeArgs, PartFormat};

/// The most design points one run may hold (a guard against a typo in a count).
const MAX_DESIGNS: usize = ridelab::sweep::MAX_SWEEP_DESIGNS;

/// Shown at the end of `ridelab sweep --help` (each is run by the tests).
pub const EXAMPLES: &str = "Examples:\n  ridelab sweep --vary half_car.front.damping_n_s_per_m=800:2400:5 --metrics peaks,rms --out sweep.csv\n  ridelab sweep --samples 100 --vary half_car.front.spring_stiffness_n_per_m=15000:25000 --vary half_car.rear.spring_stiffness_n_per_m=15000:25000 --shard 1/4 --out part-1.csv\n  ridelab sweep --vary half_car.front.damping_n_s_per_m=800:2400:40 --emit-slurm sweep-dir --tasks 4";

#[derive(Debug, clap::Args)]
#[command(
    after_help = EXAMPLES,
    args_conflicts_with_subcommands = true,
    subcommand_negates_reqs = true
)]
pub struct Args {
    #[command(subcommand)]
    action: Option<Action>,
    #[command(flatten)]
    model: super::ModelArg,
    /// KEY=start:stop:count (grid axis) or, with --samples, KEY=lo:hi. KEY is a dotted
    /// numeric key of the model file, e.g. half_car.front.damping_n_s_per_m. Repeatable.
    #[arg(
        long,
        value_name = "KEY=RANGE",
        required = true,
        allow_hyphen_values = true
    )]
    vary: Vec<String>,
    /// Latin-hypercube sample count (instead of a full grid).
    #[arg(long, value_name = "N")]
    samples: Option<usize>,
    /// Seed of the Latin hypercube.
    #[arg(long, value_name = "N", default_value_t = 1)]
    seed: u64,
    /// Design (half car: coupled, dual_damper, ideal_decoupled; quarter car: passive).
    #[arg(long, value_name = "NAME")]
    design: Option<String>,
    /// Metric groups, comma separated: modes, peaks, rms, coupling (the default: all four),
    /// time (RMS and peak of simulated outputs on a seeded road; see the time options).
    #[arg(long, value_name = "GROUPS", value_delimiter = ',')]
    metrics: Vec<String>,
    /// Lowest frequency of the peak grid, Hz.
    #[arg(
        long,
        value_name = "HZ",
        default_value_t = 0.1,
        allow_negative_numbers = true
    )]
    fmin_hz: f64,
    /// Highest frequency of the peak grid, Hz.
    #[arg(
        long,
        value_name = "HZ",
        default_value_t = 20.0,
        allow_negative_numbers = true
    )]
    fmax_hz: f64,
    /// Points of the (linear) peak grid.
    #[arg(long, value_name = "N", default_value_t = 400)]
    points: usize,
    /// ISO 8608 road class for the RMS metrics.
    #[arg(long, value_name = "CLASS", default_value = "C")]
    road: char,
    /// Speed for the RMS metrics, m/s.
    #[arg(
        long,
        value_name = "SPEED",
        default_value_t = 20.0,
        allow_negative_numbers = true
    )]
    speed_m_s: f64,
    /// RMS metrics: every road input on its own uncorrelated road (default: the road model
    /// `rms` takes: one track with the rear delayed, or two tracks with --coherence).
    #[arg(long)]
    independent_tracks: bool,
    /// RMS metrics, full car and multibody models: left/right coherence of the two tracks —
    /// none, full or isotropic (as `rms --coherence`).
    #[arg(long, value_name = "MODEL", default_value = "isotropic")]
    coherence: String,
    #[command(flatten)]
    time: TimeArgs,
    /// Run only slice K of N (1-based), e.g. 2/8; slices concatenate to the full output.
    #[arg(long, value_name = "K/N")]
    shard: Option<String>,
    /// Skip designs that are invalid or fail (listed on stderr) instead of stopping.
    #[arg(long)]
    skip_invalid: bool,
    /// Output file: .csv or .jsonl (written atomically); not with --part-of or --emit-slurm.
    #[arg(long, value_name = "FILE", required_unless_present_any = ["part_of", "emit_slurm"])]
    out: Option<PathBuf>,
    #[command(flatten)]
    cluster: ClusterArgs,
}

/// The `time` metric group: every design simulated on one seeded road.
#[derive(Debug, clap::Args)]
pub(crate) struct TimeArgs {
    /// Time metrics: a controller SPEC acting on each design's passive car (as `simulate
    /// --controller`); its keys can be varied as `--vary controller.KEY=...`.
    #[arg(long, value_name = "SPEC", allow_hyphen_values = true)]
    controller: Option<String>,
    /// Time metrics: the road SPEC under the front wheel (default: iso8608 of --road and
    /// --speed-m-s, seed 1).
    #[arg(long, value_name = "SPEC", allow_hyphen_values = true)]
    time_road: Option<String>,
    /// Time metrics: the rear wheel's road, `delayed` (the front road wheelbase/speed later,
    /// one track) or `flat`.
    #[arg(long, value_name = "ROAD", default_value = "delayed")]
    time_rear_road: String,
    /// Time metrics: simulated before measuring, s (the start from rest).
    #[arg(
        long,
        value_name = "SECONDS",
        default_value_t = 2.0,
        allow_hyphen_values = true
    )]
    settle_s: f64,
    /// Time metrics: measured, s.
    #[arg(
        long,
        value_name = "SECONDS",
        default_value_t = 20.0,
        allow_hyphen_values = true
    )]
    duration_s: f64,
    /// Time metrics: sample interval, s.
    #[arg(
        long,
        value_name = "SECONDS",
        default_value_t = 0.001,
        allow_hyphen_values = true
    )]
    dt_s: f64,
    /// Time metrics: outputs measured, comma separated (default: body and pitch acceleration,
    /// travel and tyre loads).
    #[arg(long, value_name = "NAMES", value_delimiter = ',')]
    time_outputs: Vec<String>,
}

impl TimeArgs {
    /// The time metrics' options these flags give.
    pub(crate) fn options(
        &self,
        model: &ridelab::Model,
        road_class: char,
        speed_m_s: f64,
    ) -> Result<TimeMetricOptions> {
        use ridelab::time::RoadSignal;
        let spec = self
            .time_road
            .clone()
            .unwrap_or_else(|| format!("iso8608:class={road_class},speed_m_s={speed_m_s},seed=1"));
        let mut road = RoadSignal::parse(&spec)?;
        let rear_delayed = match self.time_rear_road.as_str() {
            "delayed" => true,
            "flat" => false,
            other => {
                return Err(Error::argument(
                    "--time-rear-road",
                    other,
                    "must be delayed or flat",
                ))
            }
        };
        if rear_delayed && road.speed_m_s().is_none() {
            return Err(Error::argument(
                "--time-road",
                &spec,
                "has no speed for the rear wheel's delay: use an iso8608 or bump road, or --time-rear-road flat",
            ));
        }
        for (name, v) in [
            ("--settle-s", self.settle_s),
            ("--duration-s", self.duration_s),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(Error::argument(
                    name,
                    v,
                    "must be zero or a positive number of seconds",
                ));
            }
        }
        // one realisation for every design (shared, not rebuilt per design)
        road.prepare(self.settle_s + self.duration_s)?;
        let opts = TimeMetricOptions {
            // the SPEC grammar is read here, once; designs get typed copies
            controller: self
                .controller
                .as_deref()
                .map(ControllerSpec::parse)
                .transpose()?,
            road,
            rear_delayed,
            settle_s: self.settle_s,
            duration_s: self.duration_s,
            dt_s: self.dt_s,
            outputs: self.time_outputs.clone(),
        };
        // a bad SPEC, output or grid fails before any work: one short run of the base model
        let probe = TimeMetricOptions {
            settle_s: 0.0,
            duration_s: (10.0 * self.dt_s)
                .min(self.settle_s + self.duration_s)
                .max(self.dt_s),
            ..opts.clone()
        };
        time_metrics(model, None, probe.controller.as_ref(), &probe)?;
        Ok(opts)
    }
}

#[derive(Debug, clap::Subcommand)]
enum Action {
    /// Check every part of a sweep directory (--part-of, --emit-slurm) and join them into one
    /// file, byte for byte the unsharded sweep's output; names any missing or damaged part with
    /// the command that runs it again.
    Merge(MergeArgs),
}

fn parse_number(spec: &str, part: &str) -> Result<f64> {
    part.trim()
        .parse::<f64>()
        .ok()
        .filter(|v| v.is_finite())
        .ok_or_else(|| Error::InvalidArgument {
            name: "--vary".into(),
            value: spec.to_string(),
            rule: format!("'{part}' is not a finite number"),
        })
}

fn parse_variation(spec: &str) -> Result<Variation> {
    let bad = |rule: &str| Error::InvalidArgument {
        name: "--vary".into(),
        value: spec.to_string(),
        rule: rule.to_string(),
    };
    let (key, range) = spec
        .split_once('=')
        .ok_or_else(|| bad("must be KEY=start:stop:count or KEY=lo:hi"))?;
    let parts: Vec<&str> = range.split(':').collect();
    match parts.as_slice() {
        [a, b, c] => {
            let (start, stop) = (parse_number(spec, a)?, parse_number(spec, b)?);
            let count: usize = c
                .trim()
                .parse()
                .ok()
                .filter(|&n| n >= 1)
                .ok_or_else(|| bad("count must be a whole number >= 1"))?;
            if count > 1 && start == stop {
                return Err(bad(
                    "start and stop are equal; use count 1 for a fixed value",
                ));
            }
            Ok(Variation::Grid {
                key: key.to_string(),
                start,
                stop,
                count,
            })
        }
        [a, b] => {
            let (lo, hi) = (parse_number(spec, a)?, parse_number(spec, b)?);
            if lo >= hi {
                return Err(bad("lo must be below hi"));
            }
            Ok(Variation::Range {
                key: key.to_string(),
                lo,
                hi,
            })
        }
        _ => Err(bad("must be KEY=start:stop:count or KEY=lo:hi")),
    }
}

/// The frequency-domain groups asked for, and whether `time` was.
fn parse_metrics(list: &[String]) -> Result<(MetricSet, bool)> {
    if list.is_empty() {
        return Ok((MetricSet::ALL, false));
    }
    let mut time = false;
    let mut m = MetricSet {
        modes: false,
        peaks: false,
        rms: false,
        coupling: false,
    };
    for name in list {
        match name.trim() {
            "modes" => m.modes = true,
            "peaks" => m.peaks = true,
            "rms" => m.rms = true,
            "coupling" => m.coupling = true,
            "time" => time = true,
            other => {
                return Err(Error::InvalidArgument {
                    name: "--metrics".into(),
                    value: other.to_string(),
                    rule: "must be one of modes, peaks, rms, coupling, time".into(),
                })
            }
        }
    }
    Ok((m, time))
}

fn parse_shard(spec: &str) -> Result<(usize, usize)> {
    let bad = || Error::InvalidArgument {
        name: "--shard".into(),
        value: spec.to_string(),
        rule: "must be K/N with 1 <= K <= N".into(),
    };
    let (k, n) = spec.split_once('/').ok_or_else(bad)?;
    let k: usize = k.trim().parse().map_err(|_| bad())?;
    let n: usize = n.trim().parse().map_err(|_| bad())?;
    Ok((k, n))
}

#[derive(Debug, Clone, Copy)]
enum Format {
    Csv,
    Jsonl,
}

pub fn run(a: Args) -> Result<()> {
    if let Some(Action::Merge(m)) = a.action {
        return sweep_cluster::merge(m);
    }
    // arguments -> checked plan -> where it goes -> rows written
    let format = output_format(&a)?;
    let model = a.model.load()?;
    let sweep = plan(&a, &model)?;
    match destination(&a, &model, sweep.points.len(), format)? {
        Some(dest) => write_rows(&a, &sweep, &dest, format),
        None => Ok(()), // Slurm files emitted, or a finished part skipped
    }
}

/// CSV or JSON lines: from `--out`'s extension, else (cluster parts) `--format`.
fn output_format(a: &Args) -> Result<Format> {
    Ok(
        match a
            .out
            .as_ref()
            .map(|o| o.extension().and_then(|e| e.to_str()))
        {
            Some(Some("csv")) => Format::Csv,
            Some(Some("jsonl")) => Format::Jsonl,
            Some(_) => {
                return Err(Error::InvalidArgument {
                    name: "--out".into(),
                    value: a
                        .out
                        .as_ref()
                        .map(|o| o.display().to_string())
                        .unwrap_or_default(),
                    rule: "must end in .csv or .jsonl".into(),
                })
            }
            None => match a.cluster.format {
                PartFormat::Csv => Format::Csv,
                PartFormat::Jsonl => Format::Jsonl,
            },
        },
    )
}

/// The sweep the arguments describe, every key, metric, count and option checked before any
/// design is evaluated.
fn plan(a: &Args, model: &ridelab::Model) -> Result<Sweep> {
    let label = a
        .model
        .path
        .as_ref()
        .map_or("built-in Zhang 2016 model".to_string(), |p| {
            p.display().to_string()
        });
    let template = ModelTemplate::new(model, &label);
    let vars = a
        .vary
        .iter()
        .map(|s| parse_variation(s))
        .collect::<Result<Vec<_>>>()?;
    let (mut metrics, time_metrics_wanted) = parse_metrics(&a.metrics)?;
    if a.metrics.is_empty() {
        // the default is every group the model has: the coupling indexes are a half car's
        metrics.coupling = matches!(model.vehicle, ridelab::Vehicle::HalfCar(_));
    }
    let keys: Vec<&str> = vars.iter().map(|v| v.key()).collect();
    ridelab::sweep::check_sweep(model, metrics, &keys).map_err(|e| match e {
        Error::InvalidArgument { name, value, rule } => Error::InvalidArgument {
            name: format!("--{name}"),
            value,
            rule,
        },
        other => other,
    })?;
    for v in &vars {
        if let Some(key) = v.key().strip_prefix(CONTROLLER_KEY_PREFIX) {
            let Some(base) = a.time.controller.as_deref().filter(|_| time_metrics_wanted) else {
                return Err(Error::argument(
                    "--vary",
                    v.key(),
                    "sets a controller key: it needs --metrics time and --controller SPEC",
                ));
            };
            let lo = match v {
                Variation::Grid { start, .. } => *start,
                Variation::Range { lo, .. } => *lo,
            };
            // the key must be one the controller takes
            ControllerSpec::parse(base)?.with_parameters(&[(key, lo)])?;
        } else {
            template.check_key(v.key())?;
        }
    }
    if !time_metrics_wanted && a.time.controller.is_some() {
        return Err(Error::argument(
            "--controller",
            a.time.controller.as_deref().unwrap_or_default(),
            "is for the time metrics: add --metrics time",
        ));
    }
    if let Some(d) = &a.design {
        model.state_space(Some(d))?; // an unknown design fails before any work
    }
    let predicted = match a.samples {
        Some(n) => n,
        None => vars
            .iter()
            .map(|v| match v {
                Variation::Grid { count, .. } => *count,
                Variation::Range { .. } => 1,
            })
            .try_fold(1usize, |acc, c| acc.checked_mul(c))
            .unwrap_or(usize::MAX),
    };
    if predicted == 0 || predicted > MAX_DESIGNS {
        return Err(Error::InvalidArgument {
            name: if a.samples.is_some() {
                "--samples"
            } else {
                "--vary"
            }
            .into(),
            value: predicted.to_string(),
            rule: format!("a sweep holds 1 to {MAX_DESIGNS} designs"),
        });
    }
    // the points themselves are held for the whole run (a vector of the varied values each)
    ridelab::budget::check_memory(
        &format!("{predicted} design points"),
        predicted as f64 * (48.0 + 8.0 * vars.len() as f64),
        if a.samples.is_some() {
            "--samples"
        } else {
            "--vary"
        },
        format!("{predicted} designs"),
    )?;
    let points = match a.samples {
        Some(n) => latin_hypercube(&vars, n, a.seed)?,
        None => grid_points(&vars)?,
    };
    let grid = FrequencyGrid::linear(a.fmin_hz, a.fmax_hz, a.points)?;
    ridelab::road::check_rms_speed(a.speed_m_s)?;
    Ok(Sweep {
        template,
        keys: vars.iter().map(|v| v.key().to_string()).collect(),
        points,
        design: a.design.clone(),
        options: MetricOptions {
            metrics,
            freq_hz: grid.freq_hz().to_vec(),
            road: RoadSpectrum::class(a.road)?,
            speed_m_s: a.speed_m_s,
            road_model: if a.independent_tracks {
                ridelab::analysis::random_response::RoadModel::Independent
            } else {
                ridelab::analysis::random_response::RoadModel::Default(
                    ridelab::road::Coherence::parse(&a.coherence)?,
                )
            },
            time: if time_metrics_wanted {
                Some(a.time.options(model, a.road, a.speed_m_s)?)
            } else {
                None
            },
        },
    })
}

/// Where this run's rows go: the shard it runs and its file (`--out`, or a part of a
/// `--part-of` directory). `None` when there is nothing to evaluate here: Slurm files emitted
/// (`--emit-slurm`), or a part already complete (`--resume`).
fn destination(
    a: &Args,
    model: &ridelab::Model,
    total: usize,
    format: Format,
) -> Result<Option<Destination>> {
    if a.cluster.resume && a.cluster.part_of.is_none() {
        return Err(Error::InvalidArgument {
            name: "--resume".into(),
            value: "(set)".into(),
            rule: "needs --part-of DIR (it skips a shard whose part there is complete)".into(),
        });
    }
    let ext = match format {
        Format::Csv => "csv",
        Format::Jsonl => "jsonl",
    };
    if let Some(dir) = &a.cluster.emit_slurm {
        let tasks = a.cluster.tasks.unwrap_or(4);
        check_tasks(tasks, total)?;
        let m = Manifest::new(canonical_args(a)?, fingerprint(model), total, tasks, ext);
        sweep_cluster::emit_slurm(dir, &m, &a.cluster)?;
        return Ok(None);
    }
    let (k, n) = match (&a.shard, a.cluster.shard_from_env) {
        (Some(s), _) => parse_shard(s)?,
        (None, true) => sweep_cluster::shard_from_env(a.cluster.tasks)?,
        (None, false) => (1, 1),
    };
    let range = shard_range(total, k, n)?;
    let part = match &a.cluster.part_of {
        Some(dir) => {
            check_tasks(n, total)?;
            let m = Manifest::new(canonical_args(a)?, fingerprint(model), total, n, ext);
            let m = sweep_cluster::manifest_for(dir, m)?;
            if a.cluster.resume {
                if let Some(rows) = sweep_cluster::already_done(dir, &m, k) {
                    eprintln!(
                        "sweep: part {k} of {n} in {} is complete ({rows} rows), skipped (--resume)",
                        dir.display()
                    );
                    return Ok(None);
                }
            }
            Some((dir.clone(), m))
        }
        None => None,
    };
    let target = match (&part, &a.out) {
        (Some((dir, m)), _) => dir.join(m.part_name(k)),
        (None, Some(out)) => out.clone(),
        (None, None) => unreachable!("clap requires --out without --part-of"),
    };

    Ok(Some(Destination {
        k,
        n,
        range,
        part,
        target,
    }))
}

/// One run's share of a sweep and its file.
struct Destination {
    /// This shard, 1-based, of `n`.
    k: usize,
    n: usize,
    /// The designs it evaluates.
    range: std::ops::Range<usize>,
    /// The cluster part directory and its manifest, when writing a part.
    part: Option<(PathBuf, Manifest)>,
    /// The file written.
    target: PathBuf,
}

/// Evaluates the destination's designs a block at a time and streams their rows out, with
/// progress; the file appears only when complete.
fn write_rows(a: &Args, sweep: &Sweep, dest: &Destination, format: Format) -> Result<()> {
    let Destination {
        k,
        n,
        range,
        part,
        target,
    } = dest;
    let (k, n, range, target) = (*k, *n, range.clone(), target.clone());
    let bar = if std::io::stderr().is_terminal() && range.len() >= 200 {
        let b = ProgressBar::new(range.len() as u64);
        b.set_style(
            ProgressStyle::with_template("{bar:40} {pos}/{len} designs, {per_sec}, eta {eta}")
                .map_err(|e| Error::Numerical(e.to_string()))?,
        );
        b
    } else {
        ProgressBar::hidden()
    };
    // off a terminal (a scheduler's log), a line every few seconds instead of a bar
    let log = (!std::io::stderr().is_terminal() && (n > 1 || range.len() >= 200))
        .then(|| LogProgress::new(format!("sweep shard {k}/{n}"), range.len()));
    // Rows stream to the output a block at a time (the part's checksum is kept as it goes),
    // so a run holds one block of rows: the block is sized from one design's columns, about
    // 180 bytes a cell with its text, to fit the memory limit.
    let probe = if range.is_empty() {
        Vec::new()
    } else {
        sweep.run(range.start..range.start + 1, &|| {})
    };
    let block = match probe.first() {
        Some(Outcome::Done { row, .. }) => {
            let cells = (row.len() + sweep.keys.len() + 1) as f64;
            let fits = ridelab::budget::memory_limit_bytes() / (180.0 * cells);
            if fits < 1.0 {
                ridelab::budget::check_memory(
                    &format!("one design's {cells} columns"),
                    180.0 * cells,
                    "--metrics",
                    cells,
                )?;
            }
            (fits as usize).clamp(1, ROWS_PER_BLOCK)
        }
        _ => ROWS_PER_BLOCK,
    };
    let mut sink = match &part {
        Some((dir, m)) => RowSink::Part(sweep_parts::PartWriter::create(dir, m, k)?),
        None => RowSink::File(ridelab::atomic::StreamFile::create(&target)?, &target),
    };
    let started = Instant::now();
    let mut header_pending = k == 1 && matches!(format, Format::Csv);
    let header_needed = header_pending;
    let (mut invalid, mut rows) = (0, 0);
    let mut start = range.start;
    while start < range.end {
        let end = range.end.min(start + block);
        let outcomes = sweep.run(start..end, &|| {
            bar.inc(1);
            if let Some(l) = &log {
                l.inc();
            }
        });
        for o in &outcomes {
            match o {
                Outcome::Invalid {
                    index,
                    values,
                    reason,
                } => {
                    let at = describe(&sweep.keys, values);
                    if !a.skip_invalid {
                        // the unfinished output is dropped: nothing is written
                        return Err(Error::InvalidArgument {
                            name: format!("design {index}"),
                            value: at,
                            rule: format!("{reason} (--skip-invalid skips such designs)"),
                        });
                    }
                    invalid += 1;
                    eprintln!(
                        "skipped design {index} ({at}): {}",
                        super::flags::as_flags(reason)
                    );
                }
                Outcome::Done { .. } => rows += 1,
            }
        }
        let text = match format {
            Format::Csv => sweep_csv(&sweep.keys, &outcomes, header_pending),
            Format::Jsonl => sweep_jsonl(&sweep.keys, &outcomes),
        };
        if rows > 0 {
            header_pending = false;
        }
        sink.put(text.as_bytes())?;
        start = end;
    }
    bar.finish_and_clear();
    let elapsed = started.elapsed().as_secs_f64();
    if invalid > 0 && rows == 0 && (n == 1 || header_needed) {
        // an empty file (no header either) would pass for a result
        return Err(Error::InvalidArgument {
            name: "--skip-invalid".into(),
            value: format!("{invalid} of {invalid} designs skipped"),
            rule: format!(
                "every design of this run is invalid (reasons above), so there is nothing to write \
                 (not even the CSV header); narrow the ranges; {} was not written",
                target.display()
            ),
        });
    }
    sink.finish(rows)?;
    eprintln!(
        "sweep: {} designs (shard {k}/{n}: {}..{}), {invalid} skipped, {:.0} designs/s, wrote {}",
        range.len(),
        range.start,
        range.end,
        range.len() as f64 / elapsed.max(1e-9),
        target.display()
    );
    Ok(())
}

/// Designs evaluated (in parallel) and written per block: enough to keep every core busy, few
/// enough that the rows held are small beside any memory limit.
const ROWS_PER_BLOCK: usize = 4096;

/// Where a sweep's rows go: its `--out` file or a cluster part.
enum RowSink<'a> {
    File(ridelab::atomic::StreamFile, &'a PathBuf),
    Part(sweep_parts::PartWriter<'a>),
}

impl RowSink<'_> {
    fn put(&mut self, bytes: &[u8]) -> Result<()> {
        use std::io::Write;
        match self {
            RowSink::File(f, path) => f.write_all(bytes).map_err(|e| Error::io(path.as_path(), e)),
            RowSink::Part(p) => p.put(bytes),
        }
    }

    fn finish(self, rows: usize) -> Result<()> {
        match self {
            RowSink::File(f, _) => f.commit(),
            RowSink::Part(p) => p.finish(rows).map(|_| ()),
        }
    }
}

fn check_tasks(tasks: usize, designs: usize) -> Result<()> {
    if tasks == 0 || tasks > designs {
        return Err(Error::InvalidArgument {
            name: "--tasks".into(),
            value: tasks.to_string(),
            rule: format!("must be between 1 and the number of designs ({designs})"),
        });
    }
    Ok(())
}

/// The sweep's arguments in one canonical form (what the manifest records and every shard's
/// command repeats): the model's path absolute, defaults written out.
fn canonical_args(a: &Args) -> Result<Vec<String>> {
    let mut w: Vec<String> = Vec::new();
    if let Some(p) = &a.model.path {
        let abs = std::fs::canonicalize(p).map_err(|e| Error::io(p, e))?;
        w.extend(["--model".into(), abs.display().to_string()]);
    }
    for v in &a.vary {
        w.extend(["--vary".into(), v.clone()]);
    }
    if let Some(n) = a.samples {
        w.extend([
            "--samples".into(),
            n.to_string(),
            "--seed".into(),
            a.seed.to_string(),
        ]);
    }
    if let Some(d) = &a.design {
        w.extend(["--design".into(), d.clone()]);
    }
    if !a.metrics.is_empty() {
        w.extend(["--metrics".into(), a.metrics.join(",")]);
    }
    w.extend([
        "--fmin-hz".into(),
        a.fmin_hz.to_string(),
        "--fmax-hz".into(),
        a.fmax_hz.to_string(),
        "--points".into(),
        a.points.to_string(),
        "--road".into(),
        a.road.to_string(),
        "--speed-m-s".into(),
        a.speed_m_s.to_string(),
        "--coherence".into(),
        a.coherence.clone(),
    ]);
    if a.independent_tracks {
        w.push("--independent-tracks".into());
    }
    let t = &a.time;
    if let Some(c) = &t.controller {
        w.extend(["--controller".into(), c.clone()]);
    }
    if let Some(r) = &t.time_road {
        w.extend(["--time-road".into(), r.clone()]);
    }
    if !t.time_outputs.is_empty() {
        w.extend(["--time-outputs".into(), t.time_outputs.join(",")]);
    }
    w.extend([
        "--time-rear-road".into(),
        t.time_rear_road.clone(),
        "--settle-s".into(),
        t.settle_s.to_string(),
        "--duration-s".into(),
        t.duration_s.to_string(),
        "--dt-s".into(),
        t.dt_s.to_string(),
    ]);
    if a.skip_invalid {
        w.push("--skip-invalid".into());
    }
    Ok(w)
}

/// The model as parsed, fingerprinted (the file may change between the split and a re-run).
fn fingerprint(model: &ridelab::Model) -> String {
    format!(
        "{:016x}",
        sweep_parts::fnv1a64(model.to_json().to_string().as_bytes())
    )
}

fn describe(keys: &[String], values: &[f64]) -> String {
    keys.iter()
        .zip(values)
        .map(|(k, v)| format!("{k} = {v}"))
        .collect::<Vec<_>>()
        .join(", ")
}
