//! Criterion benches of the standard workloads (the same code `ridelab bench` times), plus the
//! reference LU path as the in-run baseline the fast paths are compared against.

use criterion::{criterion_group, criterion_main, Criterion};
use ridelab::lti::{freqresp, FrequencyGrid};
use ridelab::Model;
use ridelab_studies::render_coupling_report;
use ridelab_studies::workloads::{
    half_car_sweep, half_car_system, quarter_car_system, random800_system, ResponseWorkload,
};

/// The allocator the `ridelab` binary uses, so both time the same thing.
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn responses(c: &mut Criterion) {
    faer::set_global_parallelism(faer::Par::Seq); // as the CLI does
    let mut g = c.benchmark_group("freqresp");
    g.sample_size(20);
    let mut half = ResponseWorkload::new(half_car_system().unwrap(), 20_000);
    g.bench_function("halfcar_freqresp_20000", |b| b.iter(|| half.run().unwrap()));
    let mut quarter = ResponseWorkload::new(quarter_car_system().unwrap(), 20_000);
    g.bench_function("quartercar_freqresp_20000", |b| {
        b.iter(|| quarter.run().unwrap())
    });
    // Baseline in the same run: the reference path, one complex LU per frequency.
    let sys = half_car_system().unwrap();
    let grid = FrequencyGrid::linear(0.01, 20.0, 20_000).unwrap();
    g.bench_function("halfcar_freqresp_20000_reference_lu", |b| {
        b.iter(|| freqresp(&sys, grid.freq_hz()).unwrap())
    });
    g.sample_size(10);
    let mut big = ResponseWorkload::new(random800_system(), 1_000);
    g.bench_function("random800_freqresp_1000", |b| b.iter(|| big.run().unwrap()));
    g.finish();
}

fn sweeps_and_reports(c: &mut Criterion) {
    let mut g = c.benchmark_group("sweep");
    g.sample_size(10);
    let sweep = half_car_sweep(100).unwrap();
    let n = sweep.points.len();
    g.bench_function("halfcar_sweep_1000", |b| b.iter(|| sweep.run(0..n, &|| {})));
    let model = Model::zhang2016();
    g.bench_function("report_zhang2016", |b| {
        b.iter(|| render_coupling_report(&model).unwrap())
    });
    g.finish();
}

fn time_responses(c: &mut Criterion) {
    use ridelab_studies::workloads::{simulate_workload, SimulateRoute};
    let mut g = c.benchmark_group("simulate");
    g.sample_size(10);
    // The integrated route is the baseline: same car, same road, adaptive Dormand–Prince.
    for (name, route) in [
        ("halfcar_simulate_exact_20s", SimulateRoute::Exact),
        ("halfcar_simulate_integrated_20s", SimulateRoute::Integrated),
        ("halfcar_simulate_mr_20s", SimulateRoute::MrSemiDecoupled),
    ] {
        g.bench_function(name, |b| b.iter(|| simulate_workload(route).unwrap()));
    }
    g.finish();
}

criterion_group!(benches, responses, sweeps_and_reports, time_responses);
criterion_main!(benches);
