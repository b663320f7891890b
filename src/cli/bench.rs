//! `ridelab bench`: the standard workloads timed in-process (median of repeated runs), so a user
//! sees ridelab's speed on their own machine; `--export DIR` writes the workloads' matrices for
//! `benches/python_control.py`.

use ridelab::plot::units::significant;
use std::path::PathBuf;
use std::time::Instant;

use serde::Serialize;
use serde_json::json;

use ridelab::{Error, Model, Result};
use ridelab_studies::render_coupling_report;
use ridelab_studies::workloads::{
    half_car_sweep, half_car_system, iso60_export, iso60_workload, linear_grid,
    mr_equivalent_workload, quarter_car_system, random800_system, simulate_workload, system_json,
    time_sweep, ResponseWorkload, SimulateRoute,
};

use super::TableFormat;

/// Shown at the end of `ridelab bench --help` (each is run by the tests).
pub const EXAMPLES: &str = "Examples:\n  ridelab bench --repeats 3\n  ridelab bench --format json";

#[derive(Debug, clap::Args)]
#[command(after_help = EXAMPLES)]
pub struct Args {
    /// Output format.
    #[arg(long, value_enum, default_value = "table")]
    format: TableFormat,
    /// Timed runs per workload (the median is reported).
    #[arg(long, value_name = "N", default_value_t = 5)]
    repeats: usize,
    /// Run only the workloads whose names contain this text.
    #[arg(long, value_name = "TEXT")]
    only: Option<String>,
    /// Write the workloads' systems as JSON into this directory (for benches/python_control.py)
    /// instead of timing.
    #[arg(long, value_name = "DIR")]
    export: Option<PathBuf>,
}

#[derive(Debug, Serialize)]
struct Timing {
    name: &'static str,
    median_s: f64,
    per_s: f64,
    per: &'static str,
    runs: usize,
    note: String,
}

fn time<F: FnMut() -> Result<String>>(repeats: usize, mut f: F) -> Result<(f64, String)> {
    let mut note = f()?; // warm-up: page faults, thread pool start
    let mut samples = Vec::with_capacity(repeats);
    for _ in 0..repeats {
        let t = Instant::now();
        note = f()?;
        samples.push(t.elapsed().as_secs_f64());
    }
    samples.sort_by(f64::total_cmp);
    Ok((samples[samples.len() / 2], note))
}

/// Times a sweep (every design must succeed), in designs per second.
fn time_sweep_run(
    name: &'static str,
    sweep: &ridelab::sweep::Sweep,
    repeats: usize,
    what: &str,
) -> Result<Timing> {
    let n = sweep.points.len();
    let (median_s, note) = time(repeats, || {
        let out = sweep.run(0..n, &|| {});
        let bad = out
            .iter()
            .filter(|o| matches!(o, ridelab::sweep::Outcome::Invalid { .. }))
            .count();
        if bad > 0 {
            return Err(Error::Numerical(format!("{bad} sweep designs failed")));
        }
        Ok(format!(
            "{n} designs{what} on {} threads",
            rayon::current_num_threads()
        ))
    })?;
    Ok(Timing {
        name,
        median_s,
        per_s: n as f64 / median_s,
        per: "designs",
        runs: repeats,
        note,
    })
}

pub fn run(a: Args) -> Result<()> {
    if let Some(dir) = &a.export {
        return export(dir);
    }
    if a.repeats == 0 {
        return Err(Error::InvalidArgument {
            name: "--repeats".into(),
            value: "0".into(),
            rule: "must be at least 1".into(),
        });
    }
    let wanted = |name: &str| a.only.as_deref().is_none_or(|o| name.contains(o));
    let mut results = Vec::new();
    let mut response = |name: &'static str, sys, points: usize| -> Result<()> {
        if !wanted(name) {
            return Ok(());
        }
        eprintln!("bench: {name} ...");
        let mut w = ResponseWorkload::new(sys, points);
        let (median_s, note) = time(a.repeats, || Ok(format!("{} path", w.run()?.name())))?;
        results.push(Timing {
            name,
            median_s,
            per_s: points as f64 / median_s,
            per: "frequency points",
            runs: a.repeats,
            note,
        });
        Ok(())
    };
    response("halfcar_freqresp_20000", half_car_system()?, 20_000)?;
    response("quartercar_freqresp_20000", quarter_car_system()?, 20_000)?;
    response("random800_freqresp_1000", random800_system(), 1_000)?;
    if wanted("halfcar_sweep_1000") {
        eprintln!("bench: halfcar_sweep_1000 ...");
        let sweep = half_car_sweep(100)?;
        results.push(time_sweep_run("halfcar_sweep_1000", &sweep, a.repeats, "")?);
    }
    for (name, route) in [
        ("halfcar_simulate_exact_20s", SimulateRoute::Exact),
        ("halfcar_simulate_integrated_20s", SimulateRoute::Integrated),
        ("halfcar_simulate_mr_20s", SimulateRoute::MrSemiDecoupled),
    ] {
        if !wanted(name) {
            continue;
        }
        eprintln!("bench: {name} ...");
        let (median_s, note) = time(a.repeats, || {
            Ok(format!(
                "{} samples (1 ms) of 20 s",
                simulate_workload(route)?
            ))
        })?;
        results.push(Timing {
            name,
            median_s,
            per_s: 20_001.0 / median_s,
            per: "samples",
            runs: a.repeats,
            note,
        });
    }
    for (name, controller) in [
        ("halfcar_simulate_iso60_linear", None),
        ("halfcar_simulate_iso60_skyhook", Some("skyhook")),
        ("halfcar_simulate_iso60_mr", Some("mr-semi-decoupled")),
    ] {
        if !wanted(name) {
            continue;
        }
        eprintln!("bench: {name} ...");
        let (median_s, note) = time(a.repeats, || {
            Ok(format!(
                "60 s of class C road at 1 ms, 8 outputs, {} kB of CSV",
                iso60_workload(controller)? / 1000
            ))
        })?;
        results.push(Timing {
            name,
            median_s,
            per_s: 60_001.0 / median_s,
            per: "samples",
            runs: a.repeats,
            note,
        });
    }
    for (name, stiff_scheme) in [
        ("halfcar_equivalent_mr_21", true),
        ("halfcar_equivalent_mr_21_dopri5", false),
    ] {
        if !wanted(name) {
            continue;
        }
        eprintln!("bench: {name} ...");
        let (median_s, note) = time(a.repeats, || {
            let s = mr_equivalent_workload(stiff_scheme)?;
            Ok(format!(
                "21 harmonic tests of the MR car by {} (rtol {:.0e}): {} steps, {} right-hand sides",
                s.method, s.rtol, s.accepted_steps, s.rhs_evaluations
            ))
        })?;
        results.push(Timing {
            name,
            median_s,
            per_s: 21.0 / median_s,
            per: "frequencies",
            runs: a.repeats,
            note,
        });
    }
    for (name, controller) in [
        ("halfcar_time_sweep_1000_passive", None),
        ("halfcar_time_sweep_1000_skyhook", Some("skyhook")),
    ] {
        if wanted(name) {
            eprintln!("bench: {name} ...");
            let sweep = time_sweep(controller, 1000)?;
            results.push(time_sweep_run(name, &sweep, a.repeats, " x 22 s of road")?);
        }
    }
    if wanted("report_zhang2016") {
        eprintln!("bench: report_zhang2016 ...");
        let model = Model::zhang2016();
        let (median_s, note) = time(a.repeats, || {
            let (_, files) = render_coupling_report(&model)?;
            Ok(format!("{} files rendered in memory", files.len()))
        })?;
        results.push(Timing {
            name: "report_zhang2016",
            median_s,
            per_s: 1.0 / median_s,
            per: "reports",
            runs: a.repeats,
            note,
        });
    }
    match a.format {
        TableFormat::Json => {
            let doc = json!({"workloads": results, "threads": rayon::current_num_threads()});
            say!(
                "{}",
                serde_json::to_string_pretty(&doc).map_err(Error::from)?
            );
        }
        TableFormat::Table => {
            say!(
                "{:<32} {:>12} {:>16}  note",
                "workload",
                "median",
                "throughput"
            );
            for r in &results {
                // Three significant figures: a report every 2.9 s is 0.345 reports/s, not 0.
                say!(
                    "{:<32} {:>10} ms {:>12} {}/s  {}",
                    r.name,
                    significant(r.median_s * 1e3, 4),
                    significant(r.per_s, 3),
                    r.per,
                    r.note
                );
            }
        }
    }
    Ok(())
}

fn export(dir: &std::path::Path) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    let write = |name: &str, doc: serde_json::Value| -> Result<()> {
        let path = dir.join(name);
        ridelab::atomic::write(&path, doc.to_string().as_bytes())
    };
    write(
        "halfcar_freqresp_20000.json",
        json!({"system": system_json(&half_car_system()?), "freq_hz": linear_grid(20_000)}),
    )?;
    write(
        "random800_freqresp_1000.json",
        json!({"system": system_json(&random800_system()), "freq_hz": linear_grid(1_000)}),
    )?;
    let sweep = half_car_sweep(100)?;
    let mut systems = Vec::new();
    for p in &sweep.points {
        let sys = sweep.model_at(p)?.state_space(Some("coupled"))?;
        systems.push(system_json(&sys));
    }
    write(
        "halfcar_sweep_1000.json",
        json!({"systems": systems, "freq_hz": sweep.options.freq_hz}),
    )?;
    write("halfcar_simulate_iso60.json", iso60_export()?)?;
    say!("wrote 4 workload files to {}", dir.display());
    Ok(())
}
