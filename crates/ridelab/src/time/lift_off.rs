//! Where a linear run stops describing the car: a tyre's dynamic load below minus its static
//! load means the wheel would leave the road, which a linear tyre (it pulls as well as pushes)
//! does not. Watched as the samples stream past; the run itself is unchanged.

use serde::Serialize;

use crate::channel::{Channel, Label};
use crate::error::Result;
use crate::time::response::{SolverStats, TimeResponse, TimeSink};

/// A tyre whose linear load fell below zero in total: the wheel would have left the road.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LiftOff {
    /// The tyre-load output (`front_tyre_load`, ...).
    pub output: String,
    /// Its static load, N.
    pub static_load_n: f64,
    /// The least dynamic load of the run, N (below −`static_load_n`).
    pub min_dynamic_load_n: f64,
    /// When the total load first went below zero, s.
    pub first_time_s: f64,
}

impl LiftOff {
    /// One line for a person: what happened, when, and what it means for the numbers.
    pub fn describe(&self) -> String {
        format!(
            "{}: the dynamic load reaches {:.0} N, below minus the static {:.0} N, first at {:.3} s: \
             the wheel would leave the road there, which this linear model does not represent \
             (its tyre pulls); the run's numbers from {:.3} s on are not the car's",
            self.output, self.min_dynamic_load_n, self.static_load_n, self.first_time_s, self.first_time_s
        )
    }
}

/// The lift-offs of a run already held (the same watch as a streamed run's, replayed over its
/// samples): every channel named in `static_loads` whose total load fell below zero.
pub fn lift_offs_in(run: &TimeResponse, static_loads: Vec<(Label, f64)>) -> Result<Vec<LiftOff>> {
    /// Takes every block and keeps nothing: the watch is what is wanted.
    struct Discard;
    impl TimeSink for Discard {
        fn start(&mut self, _: &[Channel], _: &str) -> Result<()> {
            Ok(())
        }
        fn block(&mut self, _: &[f64], _: &[f64]) -> Result<bool> {
            Ok(true)
        }
        fn finish(&mut self, _: SolverStats) -> Result<()> {
            Ok(())
        }
    }
    let mut sink = Discard;
    let mut watch = WatchLiftOff::new(&mut sink, static_loads);
    watch.start(&run.channels, &run.method)?;
    let width = run.channels.len();
    let mut row_major = Vec::with_capacity(width * run.time_s.len());
    for k in 0..run.time_s.len() {
        row_major.extend(run.values.iter().map(|c| c[k]));
    }
    watch.block(&run.time_s, &row_major)?;
    watch.finish(run.stats)?;
    Ok(watch.lift_offs())
}

/// Passes every block on to `inner` and watches the tyre-load channels named in
/// `static_loads` (as `Model::static_tyre_loads_n` gives them).
pub struct WatchLiftOff<'a, S: TimeSink + ?Sized> {
    inner: &'a mut S,
    static_loads: Vec<(Label, f64)>,
    // (column, static load, least dynamic load, first time below −static)
    watched: Vec<(usize, f64, f64, Option<f64>)>,
    names: Vec<String>,
    width: usize,
}

impl<'a, S: TimeSink + ?Sized> WatchLiftOff<'a, S> {
    /// Watches `static_loads` on the way to `inner`.
    pub fn new(inner: &'a mut S, static_loads: Vec<(Label, f64)>) -> Self {
        WatchLiftOff {
            inner,
            static_loads,
            watched: Vec::new(),
            names: Vec::new(),
            width: 0,
        }
    }

    /// The tyres that lifted off, in channel order (empty: every tyre stayed on the road).
    pub fn lift_offs(&self) -> Vec<LiftOff> {
        self.watched
            .iter()
            .filter_map(|&(col, static_n, min_n, first)| {
                first.map(|t| LiftOff {
                    output: self.names[col].clone(),
                    static_load_n: static_n,
                    min_dynamic_load_n: min_n,
                    first_time_s: t,
                })
            })
            .collect()
    }
}

impl<S: TimeSink + ?Sized> TimeSink for WatchLiftOff<'_, S> {
    fn start(&mut self, channels: &[Channel], method: &str) -> Result<()> {
        self.width = channels.len();
        self.names = channels.iter().map(|c| c.name.to_string()).collect();
        self.watched = channels
            .iter()
            .enumerate()
            .filter_map(|(k, c)| {
                let (_, n) = self.static_loads.iter().find(|(name, _)| *name == c.name)?;
                Some((k, *n, f64::INFINITY, None))
            })
            .collect();
        self.inner.start(channels, method)
    }

    fn block(&mut self, time_s: &[f64], values: &[f64]) -> Result<bool> {
        for (i, t) in time_s.iter().enumerate() {
            let row = &values[i * self.width..(i + 1) * self.width];
            for w in &mut self.watched {
                let v = row[w.0];
                w.2 = w.2.min(v);
                if w.3.is_none() && v < -w.1 {
                    w.3 = Some(*t);
                }
            }
        }
        self.inner.block(time_s, values)
    }

    fn holds_values(&self) -> bool {
        self.inner.holds_values()
    }

    fn finish(&mut self, stats: SolverStats) -> Result<()> {
        self.inner.finish(stats)
    }
}

#[cfg(test)]
mod tests {
    use super::WatchLiftOff;
    use crate::time::response::Collect;
    use crate::time::scenario::{road_inputs, simulate_into, RearRoad, Suspension};
    use crate::time::{time_grid, RoadSignal};
    use crate::Model;

    fn run(road: &str) -> (Vec<super::LiftOff>, crate::time::TimeResponse) {
        let model = Model::zhang2016();
        let roads = road_inputs(&model, RoadSignal::parse(road).unwrap(), RearRoad::Flat).unwrap();
        let t = time_grid(3.0, 1e-3).unwrap();
        let mut all = Collect::with_capacity(t.len());
        let mut watch = WatchLiftOff::new(&mut all, model.static_tyre_loads_n());
        simulate_into(
            &model,
            &Suspension::Design(None),
            roads,
            &t,
            &[],
            &mut watch,
        )
        .unwrap();
        let found = watch.lift_offs();
        (found, all.into_response())
    }

    #[test]
    fn a_tall_bump_lifts_the_wheel_and_a_small_one_does_not() {
        let (found, resp) = run("bump:height_m=0.15,length_m=0.3,speed_m_s=15,start_s=0.5");
        let front = found
            .iter()
            .find(|l| l.output == "front_tyre_load")
            .expect("front lifts off");
        // a second route: the first sample whose total load is negative, from the held run
        let load = resp.series("front_tyre_load").unwrap();
        let k = load.iter().position(|v| *v < -front.static_load_n).unwrap();
        assert_eq!(front.first_time_s, resp.time_s[k]);
        let least = load.iter().copied().fold(f64::INFINITY, f64::min);
        assert_eq!(front.min_dynamic_load_n, least);
        assert!(front.describe().contains("would leave the road"));
        let (none, quiet) = run("bump:height_m=0.005,length_m=0.5,speed_m_s=10,start_s=0.5");
        assert!(none.is_empty(), "{none:?}");
        // a held run replayed gives what the stream gave
        let loads = Model::zhang2016().static_tyre_loads_n();
        assert_eq!(super::lift_offs_in(&resp, loads.clone()).unwrap(), found);
        assert!(super::lift_offs_in(&quiet, loads).unwrap().is_empty());
    }
}
