//! Design sweeps: the list of design points (full-factorial grid or seeded Latin hypercube, and
//! deterministic shards of it), the per-design metrics (modes, transmissibility peaks, random-road
//! RMS, coupling) as plain rows, and a parallel runner over designs. Varying a model file lives
//! in `model::variation`; writing rows as CSV/JSON lines and the progress bar in the CLI.

use std::ops::Range;

use rayon::prelude::*;
use serde::Serialize;

use crate::analysis::modes::modes_of;
use crate::analysis::random_response::{
    rms_exact, rms_spectral, RoadExcitation, RoadModel, Tracks,
};
use crate::analysis::ride::require_decaying;
use crate::channel::ratio_unit;
use crate::channel::Label;
use crate::error::{Error, Result};
use crate::lti::eigen::Eigen;
use crate::lti::fast_freqresp::{ResponsePath, ResponsePlan, Threads};
use crate::lti::modal::ModalForm;
use crate::model::variation::ModelTemplate;
use crate::model::{Model, Vehicle};
use crate::rng::SplitMix64;
use crate::road::RoadSpectrum;
use crate::time::metrics::{time_metrics, TimeMetricOptions, CONTROLLER_KEY_PREFIX};

/// The most designs a sweep holds (`ridelab sweep` refuses more): the part manifests and the
/// row indices are sized by it.
pub const MAX_SWEEP_DESIGNS: usize = 10_000_000;

/// One varied key and its values.
#[derive(Debug, Clone, PartialEq)]
pub enum Variation {
    /// `count` values from `start` to `stop` inclusive (a grid axis).
    Grid {
        /// The dotted model key.
        key: String,
        /// The first value.
        start: f64,
        /// The last value.
        stop: f64,
        /// How many values.
        count: usize,
    },
    /// A range for Latin-hypercube sampling.
    Range {
        /// The dotted model key.
        key: String,
        /// The lower end.
        lo: f64,
        /// The upper end.
        hi: f64,
    },
}

impl Variation {
    /// The dotted model key it varies.
    pub fn key(&self) -> &str {
        match self {
            Variation::Grid { key, .. } | Variation::Range { key, .. } => key,
        }
    }
}

/// The full-factorial grid; the first variation varies slowest (like nested loops).
pub fn grid_points(vars: &[Variation]) -> Result<Vec<Vec<f64>>> {
    let mut axes = Vec::new();
    for v in vars {
        match v {
            Variation::Grid {
                start, stop, count, ..
            } => {
                let c = *count;
                axes.push(
                    (0..c)
                        .map(|i| {
                            if c == 1 {
                                *start
                            } else {
                                start + (stop - start) * i as f64 / (c - 1) as f64
                            }
                        })
                        .collect::<Vec<f64>>(),
                );
            }
            Variation::Range { key, .. } => {
                return Err(Error::argument(
                    "`vary`",
                    key,
                    "a grid needs KEY=start:stop:count (KEY=lo:hi is for `samples`)",
                ))
            }
        }
    }
    let total: usize = axes.iter().map(Vec::len).product();
    Ok((0..total)
        .map(|mut idx| {
            let mut point = vec![0.0; axes.len()];
            for (d, axis) in axes.iter().enumerate().rev() {
                point[d] = axis[idx % axis.len()];
                idx /= axis.len();
            }
            point
        })
        .collect())
}

/// `n` Latin-hypercube samples: each range cut into `n` equal strata, one sample per stratum
/// per key, strata shuffled independently per key (SplitMix64 from `seed`, so runs repeat).
pub fn latin_hypercube(vars: &[Variation], n: usize, seed: u64) -> Result<Vec<Vec<f64>>> {
    let mut rng = SplitMix64::new(seed);
    let mut columns = Vec::new();
    for v in vars {
        let (lo, hi) = match v {
            Variation::Range { lo, hi, .. } => (*lo, *hi),
            Variation::Grid { key, .. } => {
                return Err(Error::argument(
                    "`vary`",
                    key,
                    "with `samples`, give KEY=lo:hi (KEY=start:stop:count is a grid)",
                ))
            }
        };
        let mut perm: Vec<usize> = (0..n).collect();
        for i in (1..n).rev() {
            let j = (rng.next_u64() % (i as u64 + 1)) as usize;
            perm.swap(i, j);
        }
        columns.push(
            perm.iter()
                .map(|&s| lo + (hi - lo) * (s as f64 + rng.uniform()) / n as f64)
                .collect::<Vec<f64>>(),
        );
    }
    Ok((0..n)
        .map(|i| columns.iter().map(|c| c[i]).collect())
        .collect())
}

/// Shard `k` of `n` (1-based) of `total` points: a contiguous block, so the shards' outputs
/// concatenated in order are the unsharded output.
pub fn shard_range(total: usize, k: usize, n: usize) -> Result<Range<usize>> {
    if n == 0 || k == 0 || k > n {
        return Err(Error::argument(
            "`shard`",
            format!("{k}/{n}"),
            "must be K/N with 1 <= K <= N",
        ));
    }
    Ok(total * (k - 1) / n..total * k / n)
}

/// A metric value.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum Cell {
    /// A count or index.
    Int(usize),
    /// A number in the column's unit.
    Num(f64),
    /// A label (a mode kind).
    Text(String),
    /// No value for this design: a mode slot the design does not fill (its modes are fewer
    /// than the slots), an RMS that is infinite or has no answer. Every design has the same
    /// columns; CSV writes an empty field, JSON `null`.
    Empty,
}

/// One named column of a design's row.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Column {
    /// The column's name (CSV header without the unit).
    pub name: String,
    /// SI unit, `"1"` for ratios, `""` for labels and indices.
    pub unit: String,
    /// This design's value.
    pub value: Cell,
}

fn col(name: impl Into<String>, unit: &str, value: Cell) -> Column {
    Column {
        name: name.into(),
        unit: unit.to_string(),
        value,
    }
}

/// Which metric groups a sweep computes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MetricSet {
    /// Natural frequencies, damping ratios and kinds of the modes.
    pub modes: bool,
    /// Transmissibility peaks and where they are.
    pub peaks: bool,
    /// Random-road RMS and ISO 2631-1 comfort.
    pub rms: bool,
    /// Zhang's coupling indexes (half car).
    pub coupling: bool,
}

impl MetricSet {
    /// Every frequency-domain group.
    pub const ALL: MetricSet = MetricSet {
        modes: true,
        peaks: true,
        rms: true,
        coupling: true,
    };
}

/// What each design is evaluated on.
#[derive(Debug, Clone)]
pub struct MetricOptions {
    /// Which groups.
    pub metrics: MetricSet,
    /// Grid for the transmissibility peaks (the peak is the largest grid value).
    pub freq_hz: Vec<f64>,
    /// Road for the RMS metrics.
    pub road: RoadSpectrum,
    /// Speed for the RMS metrics, m/s.
    pub speed_m_s: f64,
    /// The road model of the RMS metrics: by default the one `rms` takes (a half car on one
    /// track with the rear delayed, two tracks with a coherence for full cars and multibody
    /// models), so a sweep row reproduces in `rms` and in the report.
    pub road_model: RoadModel,
    /// Time-domain metrics (RMS and peak of simulated outputs), when asked for.
    pub time: Option<TimeMetricOptions>,
}

fn coupling_needs_half_car(model: &Model) -> Error {
    Error::argument(
        "metrics",
        "coupling",
        format!(
            "Zhang's coupling coefficient and dynamic index are defined for a half car; this model is a {} (ask for modes, peaks, rms or time)",
            model.kind()
        ),
    )
}

/// Refuses, before any design runs, metric groups the model cannot give (the coupling indexes
/// of anything but a half car) and a key varied twice (a row would claim both values).
pub fn check_sweep(model: &Model, metrics: MetricSet, keys: &[&str]) -> Result<()> {
    if metrics.coupling && !matches!(model.vehicle, Vehicle::HalfCar(_)) {
        return Err(coupling_needs_half_car(model));
    }
    for (i, k) in keys.iter().enumerate() {
        if keys[..i].contains(k) {
            return Err(Error::argument(
                "vary",
                k,
                "is varied twice: give each key once (a design has one value of it)",
            ));
        }
    }
    Ok(())
}

/// The (output, input) channels whose peaks a sweep reports.
pub fn peak_channels(model: &Model) -> Vec<(Label, Label)> {
    let fixed = |v: &[(&'static str, &'static str)]| -> Vec<(Label, Label)> {
        v.iter().map(|&(o, i)| (o.into(), i.into())).collect()
    };
    match &model.vehicle {
        Vehicle::QuarterCar(_) => fixed(&[
            ("body_accel", "road"),
            ("travel", "road"),
            ("tyre_deflection", "road"),
            ("tyre_load", "road"),
        ]),
        Vehicle::HalfCar(_) => fixed(&[
            ("body_accel", "road_front"),
            ("pitch_accel", "road_front"),
            ("front_body_accel", "road_front"),
            ("rear_body_accel", "road_front"),
            ("front_travel", "road_front"),
            ("rear_travel", "road_front"),
            ("front_tyre_load", "road_front"),
        ]),
        Vehicle::FullCar(f) => {
            let mut v = fixed(&[
                ("body_accel", "road_front_left"),
                ("pitch_accel", "road_front_left"),
                ("roll_accel", "road_front_left"),
                ("front_left_body_accel", "road_front_left"),
                ("front_left_travel", "road_front_left"),
                ("rear_left_travel", "road_front_left"),
                ("front_left_tyre_load", "road_front_left"),
            ]);
            if f.seat.is_some() {
                v.push(("seat_accel".into(), "road_front_left".into()));
            }
            v
        }
        Vehicle::Multibody(m) => {
            let input: Label = m.input_names()[0].clone().into();
            m.modal_coordinates()
                .into_iter()
                .map(|c| (format!("{}_accel", c.output).into(), input.clone()))
                .chain(
                    m.contacts
                        .iter()
                        .map(|c| (format!("{}_force", c.name).into(), input.clone())),
                )
                .collect()
        }
    }
}

/// Every metric of one design, in a fixed column order.
pub fn evaluate_design(
    model: &Model,
    design: Option<&str>,
    opts: &MetricOptions,
) -> Result<Vec<Column>> {
    let mut row = Vec::new();
    let m = opts.metrics;
    if !(m.modes || m.peaks || m.rms || m.coupling) {
        return time_columns(model, design, opts, row);
    }
    let full = model.state_space(design)?;
    // One eigendecomposition serves the modes, the modal response and the modal covariance.
    let eig = Eigen::of_system(&full)?;
    if opts.metrics.modes {
        let found = modes_of(
            &full,
            &eig,
            &model.modal_coordinates(),
            model.axle_distances_m(),
        )?;
        // One slot per state, the most modes a design can have (every pole real): a damper
        // that goes overdamped turns one mode into two, and the columns must not move.
        let slots = full.n_states();
        for k in 1..=slots {
            let m = found.get(k - 1);
            row.push(col(
                format!("mode{k}_kind"),
                "",
                m.map_or(Cell::Empty, |m| Cell::Text(m.kind.clone())),
            ));
            row.push(col(
                format!("mode{k}_freq_hz"),
                "Hz",
                m.map_or(Cell::Empty, |m| Cell::Num(m.natural_freq_hz)),
            ));
            row.push(col(
                format!("mode{k}_damping_ratio"),
                "1",
                m.map_or(Cell::Empty, |m| Cell::Num(m.damping_ratio)),
            ));
        }
    }
    if opts.metrics.peaks {
        let channels = peak_channels(model);
        let inputs: Vec<&str> = {
            let mut v: Vec<&str> = channels.iter().map(|c| c.1.as_ref()).collect();
            v.dedup();
            v
        };
        let outputs: Vec<&str> = channels.iter().map(|c| c.0.as_ref()).collect();
        let sys = full.select(&inputs, &outputs)?;
        // The modal form gates itself (κ(V), residual, probes against LU); else Hessenberg.
        let plan = match ModalForm::from_eigen(&sys, &eig) {
            Ok(form) => ResponsePlan::Modal(form),
            Err(_) => ResponsePlan::new(&sys, ResponsePath::Hessenberg, opts.freq_hz.len())?,
        };
        let (ny, nu) = (sys.outputs.len(), sys.inputs.len());
        let mut values = vec![faer::c64::new(0.0, 0.0); opts.freq_hz.len() * ny * nu];
        plan.evaluate_into(&sys, &opts.freq_hz, &mut values, Threads::Single)?;
        for (i, (out, inp)) in channels.iter().enumerate() {
            let j = inputs
                .iter()
                .position(|x| *x == inp.as_ref())
                .expect("input listed");
            // argmax on |H|² (no hypot per point), one square root at the end
            let (k, peak_sq) = (0..opts.freq_hz.len())
                .map(|k| (k, values[(k * ny + i) * nu + j].norm_sqr()))
                .fold((0, f64::NEG_INFINITY), |a, b| if b.1 > a.1 { b } else { a });
            let peak = peak_sq.sqrt();
            let unit = ratio_unit(&sys.outputs[i], &sys.inputs[j]);
            row.push(col(format!("peak_{out}_per_{inp}"), &unit, Cell::Num(peak)));
            row.push(col(
                format!("peak_{out}_per_{inp}_freq_hz"),
                "Hz",
                Cell::Num(opts.freq_hz[k]),
            ));
        }
    }
    if opts.metrics.rms {
        let exc = RoadExcitation::for_model(model, opts.road, opts.speed_m_s, opts.road_model)?;
        require_decaying(model, &full, &eig.lambda)?;
        let loads = model.static_tyre_loads_n();
        // correlated inputs (one track with the rear delayed, two coherent tracks) have no
        // Lyapunov route: the spectral one, as `rms` takes
        let correlated = match exc.tracks {
            Tracks::OneTrack => full.inputs().iter().filter(|c| c.unit == "m").count() > 1,
            Tracks::TwoTracks(_) => true,
            Tracks::Independent => false,
        };
        let unsure = |r: &crate::analysis::random_response::RmsResult| {
            r.outputs.iter().any(|o| {
                o.reason
                    .as_deref()
                    .is_some_and(|x| x.starts_with("not computed"))
            })
        };
        // The safe route (spectral integration, ms instead of µs) for a design whose
        // Lyapunov forward-error estimate is over tolerance.
        let exact = if correlated {
            Err(Error::Numerical("correlated inputs".into()))
        } else {
            rms_exact(&full, &exc, &loads, Some(&eig))
        };
        let r = match exact {
            Ok(r) if !unsure(&r) => r,
            Ok(_) | Err(Error::Numerical(_) | Error::Decomposition { .. }) => {
                rms_spectral(&full, &exc, &loads, 1e-8)?
            }
            Err(e) => return Err(e),
        };
        // A row never drops a column silently: an RMS no route can vouch for refuses the
        // design (with --skip-invalid it is skipped and counted).
        if let Some(o) = r.outputs.iter().find(|o| {
            o.reason
                .as_deref()
                .is_some_and(|x| x.starts_with("not computed"))
        }) {
            return Err(Error::Numerical(format!(
                "rms_{}: {}",
                o.output,
                o.reason.as_deref().unwrap_or_default()
            )));
        }
        row.push(col("rms_road_model", "", Cell::Text(exc.road_model_name())));
        for o in &r.outputs {
            let v = o.rms.map_or(Cell::Empty, Cell::Num);
            row.push(col(format!("rms_{}", o.output), &o.unit, v));
        }
        let comfort = r.comfort.as_ref();
        row.push(col(
            "comfort_wk_rms_m_s2",
            "m/s^2",
            comfort.map_or(Cell::Empty, |c| Cell::Num(c.body_accel_wk_rms_m_s2)),
        ));
        row.push(col(
            "comfort_combined_m_s2",
            "m/s^2",
            comfort.map_or(Cell::Empty, |c| Cell::Num(c.combined_m_s2)),
        ));
    }
    if opts.metrics.coupling {
        let Vehicle::HalfCar(h) = &model.vehicle else {
            return Err(coupling_needs_half_car(model));
        };
        {
            row.push(col(
                "coupling_coefficient_kg_m",
                "kg m",
                Cell::Num(h.coupling_coefficient_kg_m()),
            ));
            row.push(col("dynamic_index", "1", Cell::Num(h.dynamic_index())));
        }
    }
    time_columns(model, design, opts, row)
}

/// Appends the time metrics (when asked for) and refuses a row with a non-finite number.
fn time_columns(
    model: &Model,
    design: Option<&str>,
    opts: &MetricOptions,
    mut row: Vec<Column>,
) -> Result<Vec<Column>> {
    if let Some(t) = &opts.time {
        let m = time_metrics(model, design, t.controller.as_ref(), t)?;
        for (i, c) in m.channels.iter().enumerate() {
            row.push(col(
                format!("time_rms_{}", c.name),
                &c.unit,
                Cell::Num(m.rms[i]),
            ));
            row.push(col(
                format!("time_peak_{}", c.name),
                &c.unit,
                Cell::Num(m.peak_abs[i]),
            ));
        }
        // a linear run past a wheel's lift-off is not the car's: say where it starts
        row.push(col("time_lift_off_tyres", "", Cell::Int(m.lift_off.len())));
        row.push(col(
            "time_first_lift_off_s",
            "s",
            m.lift_off
                .iter()
                .map(|l| l.first_time_s)
                .min_by(f64::total_cmp)
                .map_or(Cell::Empty, Cell::Num),
        ));
    }
    if let Some(c) = row
        .iter()
        .find(|c| matches!(c.value, Cell::Num(v) if !v.is_finite()))
    {
        return Err(Error::Numerical(format!("{} is not finite", c.name)));
    }
    Ok(row)
}

/// A sweep: a model, the keys it varies and the design points.
#[derive(Debug, Clone)]
pub struct Sweep {
    /// The model every design is a variant of.
    pub template: ModelTemplate,
    /// The varied keys, in the order of each point's values.
    pub keys: Vec<String>,
    /// One value per key for every design.
    pub points: Vec<Vec<f64>>,
    /// The design evaluated (None: the default).
    pub design: Option<String>,
    /// What each design is evaluated on.
    pub options: MetricOptions,
}

/// The outcome of one design point.
#[derive(Debug, Clone)]
pub enum Outcome {
    /// Index, varied values and metric columns.
    Done {
        /// The design's index in the sweep.
        index: usize,
        /// Its values of the varied keys.
        values: Vec<f64>,
        /// Its metric columns.
        row: Vec<Column>,
    },
    /// A point whose model or analysis was refused, with the reason.
    Invalid {
        /// The design's index in the sweep.
        index: usize,
        /// Its values of the varied keys.
        values: Vec<f64>,
        /// Why it was refused.
        reason: String,
    },
}

impl Sweep {
    /// Evaluates the points in `range` in parallel (order kept), calling `progress` after each.
    pub fn run(&self, range: Range<usize>, progress: &(dyn Fn() + Sync)) -> Vec<Outcome> {
        self.points[range.clone()]
            .par_iter()
            .enumerate()
            .map(|(i, values)| {
                let index = range.start + i;
                let out = self.evaluate(values);
                progress();
                match out {
                    Ok(row) => Outcome::Done {
                        index,
                        values: values.clone(),
                        row,
                    },
                    Err(e) => Outcome::Invalid {
                        index,
                        values: values.clone(),
                        reason: e.to_string(),
                    },
                }
            })
            .collect()
    }

    /// The model of one design point (`values` in the order of `keys`).
    pub fn model_at(&self, values: &[f64]) -> Result<Model> {
        let assignments: Vec<(&str, f64)> = self
            .keys
            .iter()
            .map(String::as_str)
            .zip(values.iter().copied())
            .filter(|(k, _)| !k.starts_with(CONTROLLER_KEY_PREFIX))
            .collect();
        self.template.variant(&assignments)
    }

    /// The metric columns of one design point (`values` in the order of `keys`; `controller.`
    /// keys set the controller SPEC's keys): one sweep row.
    ///
    /// # Errors
    /// A design the model file's rules or an analysis refuse.
    pub fn evaluate(&self, values: &[f64]) -> Result<Vec<Column>> {
        let controller_keys: Vec<(&str, f64)> = self
            .keys
            .iter()
            .zip(values)
            .filter(|(k, _)| k.starts_with(CONTROLLER_KEY_PREFIX))
            .map(|(k, v)| (k.as_str(), *v))
            .collect();
        let model = self.model_at(values)?;
        match &self.options.time {
            Some(t) if !controller_keys.is_empty() => {
                let base = t.controller.as_ref().ok_or_else(|| {
                    Error::argument(
                        "`vary`",
                        controller_keys[0].0,
                        "sets a controller key: give `controller` SPEC",
                    )
                })?;
                let mut opts = self.options.clone();
                opts.time = Some(TimeMetricOptions {
                    controller: Some(base.with_parameters(&controller_keys)?),
                    ..t.clone()
                });
                evaluate_design(&model, self.design.as_deref(), &opts)
            }
            _ => evaluate_design(&model, self.design.as_deref(), &self.options),
        }
    }
}

/// Indices of the points not dominated in all of `objectives` (smaller is better): the Pareto
/// front, in input order.
pub fn pareto_front(objectives: &[Vec<f64>]) -> Vec<usize> {
    (0..objectives.len())
        .filter(|&i| {
            !(0..objectives.len()).any(|j| {
                j != i
                    && objectives[j]
                        .iter()
                        .zip(&objectives[i])
                        .all(|(a, b)| a <= b)
                    && objectives[j].iter().zip(&objectives[i]).any(|(a, b)| a < b)
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_varies_the_first_key_slowest() {
        let vars = [
            Variation::Grid {
                key: "a".into(),
                start: 1.0,
                stop: 2.0,
                count: 2,
            },
            Variation::Grid {
                key: "b".into(),
                start: 0.0,
                stop: 1.0,
                count: 3,
            },
        ];
        let p = grid_points(&vars).unwrap();
        assert_eq!(p.len(), 6);
        assert_eq!(p[0], vec![1.0, 0.0]);
        assert_eq!(p[1], vec![1.0, 0.5]);
        assert_eq!(p[3], vec![2.0, 0.0]);
    }

    #[test]
    fn latin_hypercube_puts_one_sample_in_every_stratum() {
        let vars = [
            Variation::Range {
                key: "a".into(),
                lo: 10.0,
                hi: 20.0,
            },
            Variation::Range {
                key: "b".into(),
                lo: -1.0,
                hi: 1.0,
            },
        ];
        let n = 50;
        let p = latin_hypercube(&vars, n, 3).unwrap();
        for (d, (lo, hi)) in [(10.0, 20.0), (-1.0, 1.0)].into_iter().enumerate() {
            let mut strata: Vec<usize> = p
                .iter()
                .map(|x| ((x[d] - lo) / (hi - lo) * n as f64).floor() as usize)
                .collect();
            strata.sort_unstable();
            assert_eq!(strata, (0..n).collect::<Vec<_>>());
        }
        assert_eq!(
            p,
            latin_hypercube(&vars, n, 3).unwrap(),
            "seeded: repeatable"
        );
        assert_ne!(p, latin_hypercube(&vars, n, 4).unwrap());
    }

    #[test]
    fn shards_tile_the_design_list() {
        for total in [0, 1, 7, 27, 1000] {
            for n in 1..=5 {
                let mut next = 0;
                for k in 1..=n {
                    let r = shard_range(total, k, n).unwrap();
                    assert_eq!(r.start, next);
                    next = r.end;
                }
                assert_eq!(next, total);
            }
        }
        assert!(shard_range(10, 0, 3).is_err());
        assert!(shard_range(10, 4, 3).is_err());
    }

    #[test]
    fn pareto_front_keeps_only_non_dominated_points() {
        let pts = vec![
            vec![1.0, 5.0],
            vec![2.0, 2.0],
            vec![3.0, 3.0], // dominated by (2, 2)
            vec![5.0, 1.0],
            vec![2.0, 2.0], // a tie is not domination
        ];
        assert_eq!(pareto_front(&pts), vec![0, 1, 3, 4]);
    }
}
