//! Command-line arguments (clap derive) and the dispatch to one function per subcommand.

/// `println!` for commands: every line goes through [`write_stdout`] (in a function returning
/// `Result`), so a closed pipe or a full disk never panics.
macro_rules! say {
    () => {
        $crate::cli::write_stdout(format_args!("\n"))?
    };
    ($($t:tt)*) => {
        $crate::cli::write_stdout(format_args!("{}\n", format_args!($($t)*)))?
    };
}

/// `print!` for commands, as [`say!`].
macro_rules! say_raw {
    ($($t:tt)*) => {
        $crate::cli::write_stdout(format_args!($($t)*))?
    };
}

pub(crate) mod alloc;
mod bench;
mod bode;
mod channels;
mod check;
mod coupling;
mod decouple;
mod equivalent;
pub(crate) mod flags;
mod freqresp;
mod grid;
mod modes;
mod optimize;
mod report;
mod rms;
mod simulate;
mod study;
mod sweep;
mod sweep_cluster;
mod tf;

use std::path::PathBuf;

use clap::{Parser, Subcommand, ValueEnum};

use ridelab::{atomic, Model, Result};

#[derive(Debug, Parser)]
#[command(
    name = "ridelab",
    version,
    about = "Frequency-domain analysis of vehicle suspensions"
)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Write a report: the built-in half car's coupling study (Zhang et al. 2016), or the ride report of --model FILE.
    Report(report::Args),
    /// Complex frequency response H(j2πf) of chosen channels, as JSON or CSV.
    Freqresp(freqresp::Args),
    /// Coupling coefficient, dynamic index and rear leakage of a half car.
    Coupling(coupling::Args),
    /// Eigen-modes: frequencies (Hz and rad/s), damping, kinds, shapes, pitch centres.
    Modes(modes::Args),
    /// Poles, zeros, gain and polynomials of one channel (for display).
    Tf(tf::Args),
    /// Bode plot (magnitude and phase) of one channel as SVG.
    Bode(bode::Args),
    /// RMS of every output on an ISO 8608 random road, with ISO 2631-1 comfort values.
    Rms(rms::Args),
    /// Validate a model file and print what was understood.
    Check(check::Args),
    /// List a design's input, output and state names with units.
    Channels(channels::Args),
    /// Evaluate many model variants (grid or Latin hypercube) in parallel, as CSV or JSON lines.
    Sweep(Box<sweep::Args>),
    /// What would stop a half car's front road from reaching its rear: DI = 1 inertia or centre of gravity, the dual damper's best gain.
    Decouple(decouple::Args),
    /// The design in a box of model keys that minimises one metric subject to bounds on others.
    Optimize(Box<optimize::Args>),
    /// Write seed 001's quarter-car parameter study (27 designs, effects, Pareto front).
    Study(study::Args),
    /// Time response to a road (pulse, sine, step, bump, ISO 8608), linear or controlled.
    Simulate(simulate::Args),
    /// Equivalent transmissibility of a controlled suspension (one harmonic run per frequency).
    Equivalent(equivalent::Args),
    /// Time the standard workloads on this machine (median seconds and throughput).
    Bench(bench::Args),
}

pub fn run(cli: Cli) -> Result<()> {
    ridelab::settings::set(settings_from_env()?);
    match cli.command {
        Command::Report(a) => report::run(a),
        Command::Freqresp(a) => freqresp::run(a),
        Command::Coupling(a) => coupling::run(a),
        Command::Modes(a) => modes::run(a),
        Command::Tf(a) => tf::run(a),
        Command::Bode(a) => bode::run(a),
        Command::Rms(a) => rms::run(a),
        Command::Check(a) => check::run(a),
        Command::Channels(a) => channels::run(a),
        Command::Sweep(a) => sweep::run(*a),
        Command::Optimize(a) => optimize::run(*a),
        Command::Decouple(a) => decouple::run(a),
        Command::Bench(a) => bench::run(a),
        Command::Study(a) => study::run(a),
        Command::Simulate(a) => simulate::run(a),
        Command::Equivalent(a) => equivalent::run(a),
    }
}

/// `--model FILE`, shared by every subcommand.
#[derive(Debug, Clone, clap::Args)]
pub struct ModelArg {
    /// Model file (JSON); default: the built-in Zhang et al. 2016 Table 1 half car.
    #[arg(long = "model", value_name = "FILE")]
    path: Option<PathBuf>,
}

impl ModelArg {
    /// The model named by `--model`, or the built-in Zhang 2016 half car.
    fn load(&self) -> Result<Model> {
        match &self.path {
            Some(p) => Model::from_file(p),
            None => Ok(Model::zhang2016()),
        }
    }
}

/// The one home for writing to stdout. A closed pipe (`ridelab modes | head`) is the reader's
/// choice: output stops quietly and the command carries on with its work (a report still
/// writes every directory), exit 0. Any other write error (a full disk) is an error.
pub(crate) fn write_stdout(args: std::fmt::Arguments<'_>) -> Result<()> {
    use std::io::Write;
    use std::sync::atomic::Ordering;
    if STDOUT_CLOSED.load(Ordering::Relaxed) {
        return Ok(());
    }
    let mut out = std::io::stdout().lock();
    match out.write_fmt(args).and_then(|()| out.flush()) {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => {
            STDOUT_CLOSED.store(true, Ordering::Relaxed);
            Ok(())
        }
        Err(e) => Err(ridelab::Error::io("<stdout>", e)),
        Ok(()) => Ok(()),
    }
}

/// The library's settings from this process's environment: the only place ridelab reads it.
/// An explicit memory budget that is not a positive number of MiB is refused (it would
/// otherwise be ignored without a word).
/// The environment variable that sets an explicit memory budget for the run, MiB (the library's
/// `settings.memory_limit_bytes`; its messages name that, and [`flags::as_flags`] writes it as this).
pub(crate) const MEMORY_LIMIT_ENV: &str = "RIDELAB_MEMORY_LIMIT_MB";

fn settings_from_env() -> Result<ridelab::settings::Settings> {
    use ridelab::settings::Settings;
    let var = |k: &str| std::env::var(k).ok();
    let memory_limit_bytes = match var(MEMORY_LIMIT_ENV) {
        None => None,
        Some(v) => match v.trim().parse::<f64>() {
            Ok(mb) if mb.is_finite() && mb > 0.0 && mb <= 1e12 => Some(mb * (1u64 << 20) as f64),
            _ => {
                return Err(ridelab::Error::argument(
                    MEMORY_LIMIT_ENV,
                    ridelab::error::printable(&v),
                    "must be a positive number of MiB (the run's memory budget)",
                ))
            }
        },
    };
    Ok(Settings {
        memory_limit_bytes,
        read_timeout_s: var("RIDELAB_READ_TIMEOUT_S")
            .and_then(|v| v.parse().ok())
            .unwrap_or(Settings::DEFAULT.read_timeout_s),
        test_kill_after_part: var("RIDELAB_TEST_KILL_AFTER_PART").and_then(|v| v.parse().ok()),
        test_write_delay_ms: var("RIDELAB_TEST_WRITE_DELAY_MS").and_then(|v| v.parse().ok()),
        test_no_exchange: var("RIDELAB_TEST_NO_EXCHANGE").is_some(),
    })
}

/// Set once the reader of stdout has gone away.
static STDOUT_CLOSED: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// A command's whole text to `--out` (atomically) or stdout, with side files (`--plot`): all files of
/// the run are written or none.
fn emit_with(out: Option<&PathBuf>, text: &str, side: &[(&std::path::Path, &[u8])]) -> Result<()> {
    let mut files: Vec<(&std::path::Path, &[u8])> = side.to_vec();
    if let Some(p) = out {
        files.push((p.as_path(), text.as_bytes()));
    }
    atomic::write_all(&files)?;
    match out {
        Some(_) => Ok(()),
        None => write_stdout(format_args!("{text}")),
    }
}

/// A data command's output, written as it is produced: `--out` through an
/// [`atomic::StreamFile`] (renamed into place by [`Output::finish`], removed on an error), or
/// stdout through [`write_stdout`], where a closed pipe ends the output quietly
/// ([`Output::closed`] lets the command stop computing). Callers write in chunks of kilobytes.
pub(crate) enum Output {
    File(atomic::StreamFile, PathBuf),
    Stdout,
}

impl Output {
    pub(crate) fn open(out: Option<&PathBuf>) -> Result<Output> {
        Ok(match out {
            Some(p) => Output::File(atomic::StreamFile::create(p)?, p.clone()),
            None => Output::Stdout,
        })
    }

    /// True once the reader of stdout has gone away.
    pub(crate) fn closed(&self) -> bool {
        matches!(self, Output::Stdout) && STDOUT_CLOSED.load(std::sync::atomic::Ordering::Relaxed)
    }

    pub(crate) fn put(&mut self, text: &str) -> Result<()> {
        use std::io::Write;
        match self {
            Output::File(f, shown) => f
                .write_all(text.as_bytes())
                .map_err(|e| ridelab::Error::io(&*shown, e)),
            Output::Stdout => write_stdout(format_args!("{text}")),
        }
    }

    /// Completes the output: puts the file in place (stdout is flushed as it goes).
    pub(crate) fn finish(self) -> Result<()> {
        match self {
            Output::File(f, _) => f.commit(),
            Output::Stdout => Ok(()),
        }
    }
}

/// Refuses an output path whose extension is not `ext` (an SVG written to `x.png` would be
/// a file no viewer opens).
fn require_extension(path: &std::path::Path, option: &str, ext: &str) -> Result<()> {
    if path.extension().and_then(|e| e.to_str()) == Some(ext) {
        return Ok(());
    }
    Err(ridelab::Error::InvalidArgument {
        name: option.into(),
        value: path.display().to_string(),
        rule: format!(
            "must name a .{ext} file (ridelab writes {} only)",
            ext.to_uppercase()
        ),
    })
}

/// `--format table|json` of the commands that print a table by default.
#[derive(Debug, Clone, Copy, ValueEnum)]
enum TableFormat {
    Table,
    Json,
}

/// `--format json|csv` of the data commands.
#[derive(Debug, Clone, Copy, ValueEnum)]
enum DataFormat {
    Json,
    Csv,
}

/// `--design NAME | --controller SPEC`, shared by `simulate` and `equivalent`.
#[derive(Debug, Clone, clap::Args)]
pub struct SuspensionArg {
    /// A linear design of the model (default: passive / coupled); simulated exactly.
    #[arg(long, value_name = "NAME", conflicts_with = "controller")]
    design: Option<String>,
    /// A controlled suspension (SPEC below): stepped exactly where the loop is linear between
    /// controller samples (active laws, sampled on-off rules), else integrated with error
    /// control; `solver_stats` in the JSON says which.
    #[arg(long, value_name = "SPEC", allow_hyphen_values = true)]
    controller: Option<String>,
}

impl SuspensionArg {
    fn suspension(&self) -> Result<ridelab::time::scenario::Suspension> {
        use ridelab::time::scenario::Suspension;
        Ok(match &self.controller {
            Some(spec) => {
                Suspension::Controller(ridelab::time::control::ControllerSpec::parse(spec)?)
            }
            None => Suspension::Design(self.design.clone()),
        })
    }
}
