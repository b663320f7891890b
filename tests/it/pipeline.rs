//! `time::pipeline`: a sink on a second thread sees exactly the calls it would see on the
//! run's thread, in order; it stops the run when it says stop, and its error wins.

use ridelab::channel::Channel;
use ridelab::model::Model;
use ridelab::time::pipeline::{pipelined, PIPELINE_DEPTH};
use ridelab::time::response::{Collect, TimeSink};
use ridelab::time::scenario::{simulate_into, Suspension};
use ridelab::time::{RoadSignal, SolverStats};
use ridelab::{Error, Result};

/// Records every call; stops after `stop_after` blocks or fails at block `fail_at`.
#[derive(Default)]
struct Log {
    calls: Vec<String>,
    blocks: usize,
    stop_after: Option<usize>,
    fail_at: Option<usize>,
}

impl TimeSink for Log {
    fn start(&mut self, channels: &[Channel], method: &str) -> Result<()> {
        self.calls
            .push(format!("start {} {method}", channels.len()));
        Ok(())
    }
    fn block(&mut self, time_s: &[f64], values: &[f64]) -> Result<bool> {
        self.blocks += 1;
        if self.fail_at == Some(self.blocks) {
            return Err(Error::Numerical("disk full".into()));
        }
        self.calls.push(format!(
            "block {:?} {:?}",
            time_s,
            values.iter().sum::<f64>()
        ));
        Ok(self.stop_after.is_none_or(|n| self.blocks < n))
    }
    fn finish(&mut self, stats: SolverStats) -> Result<()> {
        self.calls.push(format!("finish {}", stats.accepted_steps));
        Ok(())
    }
}

/// A run of `n` blocks that stops when its sink says so; how many blocks it computed.
fn run(sink: &mut dyn TimeSink, n: usize) -> Result<usize> {
    sink.start(&[Channel::new("x", "m", "")], "test")?;
    for k in 0..n {
        let t = [k as f64, k as f64 + 0.5];
        if !sink.block(&t, &[2.0 * k as f64, 1.0])? {
            return Ok(k + 1);
        }
    }
    sink.finish(SolverStats {
        accepted_steps: n,
        ..SolverStats::default()
    })?;
    Ok(n)
}

#[test]
fn the_second_thread_sees_the_same_calls_in_the_same_order() {
    let mut direct = Log::default();
    run(&mut direct, 50).unwrap();
    let mut piped = Log::default();
    pipelined(&mut piped, |sink| run(sink, 50).map(|_| ())).unwrap();
    assert_eq!(direct.calls.len(), 52);
    assert_eq!(piped.calls, direct.calls);
}

#[test]
fn a_sink_that_stops_stops_the_run_within_the_queue_depth() {
    let mut piped = Log {
        stop_after: Some(3),
        ..Log::default()
    };
    let mut computed = 0;
    pipelined(&mut piped, |sink| {
        computed = run(sink, 1000)?;
        Ok(())
    })
    .unwrap();
    // the sink took 3 blocks; the run may have queued a few more before it heard
    assert_eq!(piped.blocks, 3);
    assert!(
        computed < 3 + PIPELINE_DEPTH + 3,
        "the run went on for {computed} blocks"
    );
    assert!(!piped.calls.iter().any(|c| c.starts_with("finish")));
}

#[test]
fn a_failing_sink_returns_its_error_and_stops_the_run() {
    let mut piped = Log {
        fail_at: Some(2),
        ..Log::default()
    };
    let mut computed = 0;
    let err = pipelined(&mut piped, |sink| {
        computed = run(sink, 1000)?;
        Ok(())
    })
    .unwrap_err();
    assert!(err.to_string().contains("disk full"), "{err}");
    assert!(computed < 2 + PIPELINE_DEPTH + 3, "ran {computed} blocks");
}

#[test]
fn a_failing_run_is_reported_after_the_sink_has_written_what_came() {
    let mut piped = Log::default();
    let err = pipelined(&mut piped, |sink| {
        run(sink, 5)?;
        Err(Error::Numerical("diverged".into()))
    })
    .unwrap_err();
    assert!(err.to_string().contains("diverged"));
    assert_eq!(piped.blocks, 5);
}

#[test]
fn a_controlled_run_through_the_pipeline_equals_the_direct_one() {
    // the MR car on a rough road: many blocks, every output
    let model = Model::zhang2016();
    let suspension = Suspension::Controller(
        ridelab::time::control::ControllerSpec::parse("mr-semi-decoupled").unwrap(),
    );
    let road = RoadSignal::parse("iso8608:class=C,speed_m_s=20,seed=3").unwrap();
    let roads = ridelab::time::scenario::road_inputs_with(
        &model,
        road,
        ridelab::time::scenario::RearRoad::Flat,
        ridelab::road::Coherence::parse("none").unwrap(),
    )
    .unwrap();
    let time_s = ridelab::time::time_grid(4.0, 0.001).unwrap();
    let mut direct = Collect::new();
    simulate_into(
        &model,
        &suspension,
        roads.clone(),
        &time_s,
        &[],
        &mut direct,
    )
    .unwrap();
    let mut piped = Collect::new();
    pipelined(&mut piped, |sink| {
        simulate_into(&model, &suspension, roads, &time_s, &[], sink)
    })
    .unwrap();
    let (a, b) = (direct.into_response(), piped.into_response());
    assert!(a.time_s.len() > 3 * ridelab::time::linear::TIME_BLOCK);
    assert_eq!(a.time_s, b.time_s);
    assert_eq!(a.values, b.values);
    assert_eq!(a.stats, b.stats);
}
