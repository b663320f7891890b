//! Design optimisation: the values of a model's keys (any the sweep may vary, in a box) that
//! minimise one sweep metric subject to bounds on others, by COBYLA (Powell's derivative-free
//! method with constraints, the `cobyla` crate) from several starts, then checked, not trusted:
//! a small design of experiments around the optimum looks for a better feasible neighbour.
//! Every number is a sweep column, computed by [`Sweep`]'s own evaluation, so an optimum's
//! metrics are the numbers `sweep`, `rms` and the report give for the same design.

use std::collections::HashMap;
use std::sync::Mutex;

use rayon::prelude::*;
use serde::Serialize;

use crate::error::{Error, Result};
use crate::model::Model;
use crate::sweep::{latin_hypercube, Cell, MetricSet, Sweep, Variation};

/// One varied key and its box.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Bound {
    /// The key (as `sweep --vary` takes it).
    pub key: String,
    /// Lower end.
    pub lo: f64,
    /// Upper end.
    pub hi: f64,
}

/// Which side of its limit a constrained metric must stay.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Relation {
    /// metric ≤ limit.
    AtMost,
    /// metric ≥ limit.
    AtLeast,
}

/// `metric <= limit` or `metric >= limit`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Constraint {
    /// A sweep column.
    pub metric: String,
    /// Its side.
    pub relation: Relation,
    /// The limit, in the column's unit.
    pub limit: f64,
}

impl Constraint {
    /// Reads `METRIC<=VALUE` or `METRIC>=VALUE`.
    ///
    /// # Errors
    /// Text without `<=` or `>=`, an empty metric, or a limit that is not a finite number.
    pub fn parse(text: &str) -> Result<Constraint> {
        let bad = |rule: &str| Error::argument("`subject_to`", text, rule);
        let (metric, relation, limit) = if let Some((m, v)) = text.split_once("<=") {
            (m, Relation::AtMost, v)
        } else if let Some((m, v)) = text.split_once(">=") {
            (m, Relation::AtLeast, v)
        } else {
            return Err(bad("must read METRIC<=VALUE or METRIC>=VALUE"));
        };
        let metric = metric.trim();
        if metric.is_empty() {
            return Err(bad("names no metric before the comparison"));
        }
        let limit: f64 = limit
            .trim()
            .parse()
            .ok()
            .filter(|v: &f64| v.is_finite())
            .ok_or_else(|| bad("has a limit that is not a finite number"))?;
        Ok(Constraint {
            metric: metric.to_string(),
            relation,
            limit,
        })
    }
}

/// What to optimise.
#[derive(Debug, Clone)]
pub struct Problem {
    /// The model, the design and the metric options every evaluation uses (its `keys` are the
    /// bounds' keys; its `points` are not used).
    pub sweep: Sweep,
    /// One box per key of `sweep.keys`, in that order.
    pub bounds: Vec<Bound>,
    /// The sweep column minimised.
    pub minimize: String,
    /// The constraints.
    pub subject_to: Vec<Constraint>,
    /// Starts: the box's centre, then Latin-hypercube points (seeded).
    pub starts: usize,
    /// Evaluations at most, over all starts and the check.
    pub max_evaluations: usize,
    /// Seed of the starts.
    pub seed: u64,
    /// Relative improvement the check must find in a neighbour to call the optimum local.
    pub tolerance: f64,
}

/// One evaluated design.
#[derive(Debug, Clone, Serialize)]
pub struct Evaluated {
    /// The keys' values.
    pub values: Vec<f64>,
    /// The minimised metric (`None`: the design was refused or the metric has no value).
    pub objective: Option<f64>,
    /// Each constraint's metric.
    pub constrained: Vec<Option<f64>>,
    /// Why there is no value, if so.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reason: Option<String>,
    /// The largest relative violation of a constraint (0 when feasible; 1 for a refused design).
    pub violation: f64,
}

impl Evaluated {
    /// Every constraint met and a value to compare.
    pub fn feasible(&self) -> bool {
        self.objective.is_some() && self.violation == 0.0
    }
}

/// How a search ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// Feasible, and no neighbour within the check's radius is better by the tolerance.
    Confirmed,
    /// Feasible, but a neighbour the check found is better: a local result.
    Local,
    /// No start reached a feasible design: `best` is the least violating one.
    Infeasible,
}

/// The check around the optimum.
#[derive(Debug, Clone, Serialize)]
pub struct LocalCheck {
    /// Its radius, as a fraction of each key's box.
    pub radius: f64,
    /// Neighbours evaluated.
    pub neighbours: usize,
    /// Feasible neighbours.
    pub feasible_neighbours: usize,
    /// The best neighbour, when it beats the optimum by more than the tolerance.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub better: Option<Evaluated>,
}

/// One start's search.
#[derive(Debug, Clone, Serialize)]
pub struct Start {
    /// Where it started.
    pub from: Vec<f64>,
    /// What it reached.
    pub reached: Evaluated,
    /// COBYLA's word for why it stopped.
    pub stop: String,
}

/// The answer.
#[derive(Debug, Clone, Serialize)]
pub struct Optimum {
    /// How it ended.
    pub status: Status,
    /// The varied keys, in the order of every `values`.
    pub keys: Vec<String>,
    /// The best design (least violating when infeasible).
    pub best: Evaluated,
    /// Which constraints the best design sits on (within 1e-3 of the limit, relative).
    pub active: Vec<bool>,
    /// The model's own design, for comparison (when it lies in the box or not).
    pub start: Evaluated,
    /// Every start.
    pub starts: Vec<Start>,
    /// The check.
    pub check: LocalCheck,
    /// Designs evaluated (each once: repeats are cached).
    pub evaluations: usize,
}

/// The metric groups a sweep row needs for the named columns (fewer groups, faster designs),
/// and whether the time metrics are among them: `rms_*` and `comfort_*` the RMS group, `mode*`
/// the modes, `peak_*` the peaks, `coupling_coefficient_kg_m` and `dynamic_index` the coupling,
/// `time_*` the time metrics; any other name asks for every frequency-domain group, so that a
/// name the sweep has not is refused with the list of those it has.
pub fn metric_groups(names: &[&str]) -> (MetricSet, bool) {
    let mut m = MetricSet {
        modes: false,
        peaks: false,
        rms: false,
        coupling: false,
    };
    let mut time = false;
    for n in names {
        if n.starts_with("rms_") || n.starts_with("comfort_") {
            m.rms = true;
        } else if n.starts_with("mode") {
            m.modes = true;
        } else if n.starts_with("peak_") {
            m.peaks = true;
        } else if *n == "coupling_coefficient_kg_m" || *n == "dynamic_index" {
            m.coupling = true;
        } else if n.starts_with("time_") {
            time = true;
        } else {
            m = MetricSet::ALL;
        }
    }
    (m, time)
}

/// The check's radius, a fraction of each key's box.
pub const CHECK_RADIUS: f64 = 0.02;
/// A constraint within this (relative) of its limit is active.
const ACTIVE_TOL: f64 = 1e-3;

struct Evaluator<'a> {
    problem: &'a Problem,
    cache: Mutex<HashMap<Vec<u64>, Evaluated>>,
    progress: &'a (dyn Fn(usize, Option<f64>) + Sync),
}

impl Evaluator<'_> {
    fn values(&self, u: &[f64]) -> Vec<f64> {
        self.problem
            .bounds
            .iter()
            .zip(u)
            .map(|(b, u)| b.lo + u.clamp(0.0, 1.0) * (b.hi - b.lo))
            .collect()
    }

    fn at_values(&self, values: Vec<f64>) -> Evaluated {
        let key: Vec<u64> = values.iter().map(|v| v.to_bits()).collect();
        if let Some(e) = self.cache.lock().map_or(None, |c| c.get(&key).cloned()) {
            return e;
        }
        let e = self.compute(values);
        let (n, best) = match self.cache.lock() {
            Ok(mut c) => {
                c.insert(key, e.clone());
                let best = c
                    .values()
                    .filter(|e| e.feasible())
                    .filter_map(|e| e.objective)
                    .min_by(f64::total_cmp);
                (c.len(), best)
            }
            Err(_) => (0, None),
        };
        (self.progress)(n, best);
        e
    }

    fn at(&self, u: &[f64]) -> Evaluated {
        self.at_values(self.values(u))
    }

    fn compute(&self, values: Vec<f64>) -> Evaluated {
        let p = self.problem;
        let refused = |values: Vec<f64>, reason: String| Evaluated {
            values,
            objective: None,
            constrained: vec![None; p.subject_to.len()],
            reason: Some(reason),
            violation: 1.0,
        };
        let row = match p.sweep.evaluate(&values) {
            Ok(r) => r,
            Err(e) => return refused(values, e.to_string()),
        };
        let read = |name: &str| -> Option<f64> {
            row.iter()
                .find(|c| c.name == name)
                .and_then(|c| match c.value {
                    Cell::Num(v) if v.is_finite() => Some(v),
                    Cell::Int(k) => Some(k as f64),
                    _ => None,
                })
        };
        let objective = read(&p.minimize);
        let constrained: Vec<Option<f64>> = p.subject_to.iter().map(|c| read(&c.metric)).collect();
        let mut violation: f64 = 0.0;
        let mut reason = None;
        if objective.is_none() {
            violation = 1.0;
            reason = Some(format!("{} has no value for this design", p.minimize));
        }
        for (c, v) in p.subject_to.iter().zip(&constrained) {
            match v {
                Some(v) => violation = violation.max((-slack(c, *v)).max(0.0)),
                None => {
                    violation = 1.0;
                    reason = Some(format!("{} has no value for this design", c.metric));
                }
            }
        }
        Evaluated {
            values,
            objective,
            constrained,
            reason,
            violation,
        }
    }
}

/// A constraint's slack relative to its limit: ≥ 0 when met.
fn slack(c: &Constraint, v: f64) -> f64 {
    let scale = c.limit.abs().max(f64::MIN_POSITIVE);
    match c.relation {
        Relation::AtMost => (c.limit - v) / scale,
        Relation::AtLeast => (v - c.limit) / scale,
    }
}

/// Better: feasible before infeasible, then the smaller objective, or the smaller violation.
fn better(a: &Evaluated, b: &Evaluated) -> bool {
    match (a.feasible(), b.feasible()) {
        (true, false) => true,
        (false, true) => false,
        (true, true) => a.objective < b.objective,
        (false, false) => a.violation < b.violation,
    }
}

fn check_problem(p: &Problem) -> Result<()> {
    if p.bounds.is_empty() {
        return Err(Error::argument(
            "`vary`",
            "none",
            "give at least one KEY=lo:hi to optimise",
        ));
    }
    if p.bounds.len() != p.sweep.keys.len()
        || p.bounds.iter().zip(&p.sweep.keys).any(|(b, k)| b.key != *k)
    {
        return Err(Error::Numerical(
            "the bounds and the sweep's keys differ".into(),
        ));
    }
    for b in &p.bounds {
        if !(b.lo.is_finite() && b.hi.is_finite() && b.lo < b.hi) {
            return Err(Error::argument(
                "`vary`",
                format!("{}={}:{}", b.key, b.lo, b.hi),
                "needs finite lo < hi",
            ));
        }
    }
    if !(1..=64).contains(&p.starts) {
        return Err(Error::argument("`starts`", p.starts, "must be 1 to 64"));
    }
    if !(10..=1_000_000).contains(&p.max_evaluations) {
        return Err(Error::argument(
            "`max_evaluations`",
            p.max_evaluations,
            "must be 10 to 1000000",
        ));
    }
    if !(p.tolerance.is_finite() && p.tolerance > 0.0 && p.tolerance < 1.0) {
        return Err(Error::argument(
            "`tolerance`",
            p.tolerance,
            "must be in (0, 1)",
        ));
    }
    Ok(())
}

/// Minimises `problem.minimize` subject to `problem.subject_to` over the box; `progress` is
/// called after each new evaluation with the count and the best feasible value so far.
///
/// # Errors
/// A problem [`Problem`]'s fields refuse (no key, an empty box, no metric of that name at the
/// model's own design: the message lists the metrics there are), or a model whose own design
/// cannot be evaluated at all.
pub fn optimize(
    problem: &Problem,
    progress: &(dyn Fn(usize, Option<f64>) + Sync),
) -> Result<Optimum> {
    check_problem(problem)?;
    let ev = Evaluator {
        problem,
        cache: Mutex::new(HashMap::new()),
        progress,
    };
    // the model's own design: names the metrics there are, and is the comparison
    let own: Vec<f64> = problem
        .sweep
        .keys
        .iter()
        .map(|k| problem.sweep.template.value(k))
        .collect::<Result<_>>()?;
    let row = problem.sweep.evaluate(&own)?;
    for name in
        std::iter::once(&problem.minimize).chain(problem.subject_to.iter().map(|c| &c.metric))
    {
        if !row.iter().any(|c| c.name == *name) {
            let names: Vec<&str> = row.iter().map(|c| c.name.as_str()).collect();
            return Err(Error::argument(
                "`minimize`",
                name,
                format!(
                    "is not a metric of this sweep (metrics: {})",
                    names.join(", ")
                ),
            ));
        }
    }
    let start = ev.at_values(own);
    let d = problem.bounds.len();
    let vars: Vec<Variation> = (0..d)
        .map(|k| Variation::Range {
            key: format!("u{k}"),
            lo: 0.0,
            hi: 1.0,
        })
        .collect();
    let mut froms = vec![vec![0.5; d]];
    if problem.starts > 1 {
        froms.extend(latin_hypercube(&vars, problem.starts - 1, problem.seed)?);
    }
    let per_start = (problem.max_evaluations * 4 / 5 / problem.starts).max(2 * d + 4);
    let starts: Vec<Start> = froms
        .par_iter()
        .map(|u0| search(&ev, u0, per_start))
        .collect();
    let mut best = starts
        .iter()
        .map(|s| &s.reached)
        .fold(None::<&Evaluated>, |b, e| match b {
            Some(b) if !better(e, b) => Some(b),
            _ => Some(e),
        })
        .cloned()
        .unwrap_or_else(|| start.clone());
    if better(&start, &best)
        && start
            .values
            .iter()
            .zip(&problem.bounds)
            .all(|(v, b)| *v >= b.lo && *v <= b.hi)
    {
        best = start.clone();
    }
    // the check; one more search from a better neighbour, then the check again
    let mut check = local_check(&ev, &best, problem.tolerance);
    if let Some(n) = check.better.clone() {
        let u: Vec<f64> = unit(problem, &n.values);
        let polished = search(&ev, &u, per_start / 2 + d + 2).reached;
        best = if better(&polished, &n) { polished } else { n };
        check = local_check(&ev, &best, problem.tolerance);
    }
    let status = if !best.feasible() {
        Status::Infeasible
    } else if check.better.is_some() {
        Status::Local
    } else {
        Status::Confirmed
    };
    let active = problem
        .subject_to
        .iter()
        .zip(&best.constrained)
        .map(|(c, v)| v.is_some_and(|v| slack(c, v).abs() <= ACTIVE_TOL))
        .collect();
    let evaluations = ev.cache.lock().map_or(0, |c| c.len());
    Ok(Optimum {
        status,
        keys: problem.sweep.keys.clone(),
        best,
        active,
        start,
        starts,
        check,
        evaluations,
    })
}

/// One point of a trade-off.
#[derive(Debug, Clone, Serialize)]
pub struct ParetoPoint {
    /// The keys' values.
    pub values: Vec<f64>,
    /// The two metrics there, in the order of [`ParetoFront::metrics`].
    pub objectives: [f64; 2],
    /// The bound on the second metric this point was found under (`None`: the two ends).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub bound: Option<f64>,
    /// Its search's status.
    pub status: Status,
}

/// The trade-off between two metrics: the designs no other found design beats in both.
#[derive(Debug, Clone, Serialize)]
pub struct ParetoFront {
    /// The varied keys.
    pub keys: Vec<String>,
    /// The two metrics, both minimised.
    pub metrics: [String; 2],
    /// Their units.
    pub units: [String; 2],
    /// The non-dominated points, by the first metric.
    pub points: Vec<ParetoPoint>,
    /// Points found but dominated by another (a search that stopped short), dropped.
    pub dominated: usize,
    /// Designs evaluated over every search.
    pub evaluations: usize,
}

/// The trade-off between `problem.minimize` and `second` (both minimised, under
/// `problem.subject_to`) on `points` points, by ε-constraints: the two single-metric optima
/// give the ends, and each point between minimises the first metric with the second bounded
/// at an even step between its ends.
///
/// # Errors
/// As [`optimize`]; fewer than 2 or more than 200 points; no feasible end.
pub fn pareto(
    problem: &Problem,
    second: &str,
    points: usize,
    progress: &(dyn Fn(usize, Option<f64>) + Sync),
) -> Result<ParetoFront> {
    if !(2..=200).contains(&points) {
        return Err(Error::argument("`points`", points, "must be 2 to 200"));
    }
    let mut evaluations = 0;
    let mut run = |p: &Problem| -> Result<Optimum> {
        let r = optimize(p, progress)?;
        evaluations += r.evaluations;
        Ok(r)
    };
    // the second metric's own optimum: the front's low end in it
    let mut by_second = problem.clone();
    by_second.minimize = second.to_string();
    let low = run(&by_second)?;
    let first_end = run(problem)?;
    for (r, what) in [(&low, second), (&first_end, problem.minimize.as_str())] {
        if r.status == Status::Infeasible {
            return Err(Error::argument(
                "`subject_to`",
                what,
                "leaves no feasible design to minimise: the trade-off has no end",
            ));
        }
    }
    let (low_first, _) = metric_at(problem, &low.best.values, &problem.minimize)?;
    let (b_hi, second_unit) = metric_at(problem, &first_end.best.values, second)?;
    let b_lo = low.best.objective.unwrap_or(f64::NAN);
    let mut found = vec![
        ParetoPoint {
            values: first_end.best.values.clone(),
            objectives: [first_end.best.objective.unwrap_or(f64::NAN), b_hi],
            bound: None,
            status: first_end.status,
        },
        ParetoPoint {
            values: low.best.values.clone(),
            objectives: [low_first, b_lo],
            bound: None,
            status: low.status,
        },
    ];
    for k in 1..points.saturating_sub(1) {
        let eps = b_hi + (b_lo - b_hi) * k as f64 / (points - 1) as f64;
        let mut p = problem.clone();
        p.subject_to.push(Constraint {
            metric: second.to_string(),
            relation: Relation::AtMost,
            limit: eps,
        });
        let r = run(&p)?;
        if r.status == Status::Infeasible {
            continue;
        }
        let b = r
            .best
            .constrained
            .last()
            .copied()
            .flatten()
            .unwrap_or(f64::NAN);
        found.push(ParetoPoint {
            values: r.best.values.clone(),
            objectives: [r.best.objective.unwrap_or(f64::NAN), b],
            bound: Some(eps),
            status: r.status,
        });
    }
    let (_, first_unit) = metric_at(problem, &first_end.best.values, &problem.minimize)?;
    let units = [first_unit, second_unit];
    let objectives: Vec<Vec<f64>> = found.iter().map(|p| p.objectives.to_vec()).collect();
    let keep = crate::sweep::pareto_front(&objectives);
    let dominated = found.len() - keep.len();
    let mut front: Vec<ParetoPoint> = keep.into_iter().map(|i| found[i].clone()).collect();
    front.sort_by(|a, b| a.objectives[0].total_cmp(&b.objectives[0]));
    Ok(ParetoFront {
        keys: problem.sweep.keys.clone(),
        metrics: [problem.minimize.clone(), second.to_string()],
        units,
        points: front,
        dominated,
        evaluations,
    })
}

/// The metric `name` (value, unit) at the design `values`: an end of a front, read as
/// `optimize` reads it.
fn metric_at(p: &Problem, values: &[f64], name: &str) -> Result<(f64, String)> {
    let row = p.sweep.evaluate(values)?;
    row.iter()
        .find(|c| c.name == name)
        .and_then(|c| match c.value {
            Cell::Num(v) if v.is_finite() => Some((v, c.unit.clone())),
            _ => None,
        })
        .ok_or_else(|| {
            Error::argument(
                "`pareto`",
                name,
                "has no value at an end of the front (is it a metric of this sweep?)",
            )
        })
}

/// `values` in the box's unit coordinates.
fn unit(problem: &Problem, values: &[f64]) -> Vec<f64> {
    problem
        .bounds
        .iter()
        .zip(values)
        .map(|(b, v)| ((v - b.lo) / (b.hi - b.lo)).clamp(0.0, 1.0))
        .collect()
}

/// One COBYLA run from `u0` (unit coordinates).
fn search(ev: &Evaluator, u0: &[f64], max_eval: usize) -> Start {
    let p = ev.problem;
    let d = u0.len();
    // a refused design gives the search the objective of the last design that had one, and a
    // violated constraint: it steers back into the valid region
    let last = Mutex::new(0.0f64);
    let objective = |u: &[f64], _: &mut ()| -> f64 {
        let e = ev.at(u);
        match e.objective {
            Some(v) => {
                if let Ok(mut l) = last.lock() {
                    *l = v;
                }
                v
            }
            None => last.lock().map_or(0.0, |l| *l),
        }
    };
    let valid = |u: &[f64], _: &mut ()| -> f64 {
        if ev.at(u).objective.is_some() {
            1.0
        } else {
            -1.0
        }
    };
    let each: Vec<Box<dyn cobyla::Func<()> + '_>> = (0..p.subject_to.len())
        .map(|i| {
            Box::new(move |u: &[f64], _: &mut ()| -> f64 {
                match ev.at(u).constrained[i] {
                    Some(v) => slack(&p.subject_to[i], v),
                    None => -1.0,
                }
            }) as Box<dyn cobyla::Func<()> + '_>
        })
        .collect();
    let mut cons: Vec<&dyn cobyla::Func<()>> = vec![&valid];
    for c in &each {
        cons.push(c.as_ref());
    }
    let stop = cobyla::StopTols {
        ftol_rel: 1e-9,
        xtol_abs: vec![1e-5; d],
        ..cobyla::StopTols::default()
    };
    let bounds = vec![(0.0, 1.0); d];
    let (stop, u) = match cobyla::minimize(
        objective,
        u0,
        &bounds,
        &cons,
        (),
        max_eval,
        cobyla::RhoBeg::All(0.2),
        Some(stop),
    ) {
        Ok((status, u, _)) => (format!("{status:?}"), u),
        Err((status, u, _)) => (format!("{status:?}"), u),
    };
    Start {
        from: ev.values(u0),
        reached: ev.at(&u),
        stop,
    }
}

/// Neighbours at ±radius of each key's box (every corner and edge midpoint of the 3^d grid up
/// to three keys, the 2d axis points beyond), inside the box; the best feasible one if it beats
/// `best` by more than `tolerance` (relative).
fn local_check(ev: &Evaluator, best: &Evaluated, tolerance: f64) -> LocalCheck {
    let p = ev.problem;
    let u = unit(p, &best.values);
    let d = u.len();
    let h = CHECK_RADIUS;
    let mut offsets: Vec<Vec<f64>> = Vec::new();
    if d <= 3 {
        for k in 0..3usize.pow(d as u32) {
            let o: Vec<f64> = (0..d)
                .map(|i| (((k / 3usize.pow(i as u32)) % 3) as f64 - 1.0) * h)
                .collect();
            if o.iter().any(|x| *x != 0.0) {
                offsets.push(o);
            }
        }
    } else {
        for i in 0..d {
            for s in [-h, h] {
                let mut o = vec![0.0; d];
                o[i] = s;
                offsets.push(o);
            }
        }
    }
    let pts: Vec<Vec<f64>> = offsets
        .iter()
        .map(|o| {
            u.iter()
                .zip(o)
                .map(|(a, b)| (a + b).clamp(0.0, 1.0))
                .collect()
        })
        .filter(|q: &Vec<f64>| *q != u)
        .collect();
    let evaluated: Vec<Evaluated> = pts.par_iter().map(|q| ev.at(q)).collect();
    let feasible: Vec<&Evaluated> = evaluated.iter().filter(|e| e.feasible()).collect();
    let better_one = match best.objective.filter(|_| best.feasible()) {
        Some(f) => feasible
            .iter()
            .filter(|e| e.objective.is_some_and(|g| g < f - tolerance * f.abs()))
            .min_by(|a, b| {
                a.objective
                    .partial_cmp(&b.objective)
                    .unwrap_or(std::cmp::Ordering::Equal)
            })
            .map(|e| (*e).clone()),
        // an infeasible best: any feasible neighbour is better
        None => feasible
            .iter()
            .min_by(|a, b| {
                a.objective
                    .partial_cmp(&b.objective)
                    .unwrap_or(std::cmp::Ordering::Equal)
            })
            .map(|e| (*e).clone()),
    };
    LocalCheck {
        radius: h,
        neighbours: evaluated.len(),
        feasible_neighbours: feasible.len(),
        better: better_one,
    }
}

/// The model of a design (`values` in the order of the problem's keys): what `--out best.json`
/// writes.
///
/// # Errors
/// A design the model file's rules refuse.
pub fn model_of(problem: &Problem, values: &[f64]) -> Result<Model> {
    problem.sweep.model_at(values)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::random_response::RoadModel;
    use crate::model::variation::ModelTemplate;
    use crate::road::{RoadClass, RoadSpectrum};
    use crate::sweep::MetricOptions;

    fn quarter_car_problem() -> Problem {
        let model = Model::from_json_str(
            r#"{"name": "q", "quarter_car": {"sprung_mass_kg": 285.4, "unsprung_mass_kg": 60,
            "spring_stiffness_n_per_m": 16812, "damping_n_s_per_m": 1000, "tyre_stiffness_n_per_m": 190000}}"#,
            "q.json",
        )
        .unwrap();
        let key = "quarter_car.damping_n_s_per_m".to_string();
        Problem {
            sweep: Sweep {
                template: ModelTemplate::new(&model, "q"),
                keys: vec![key.clone()],
                points: vec![],
                design: None,
                options: MetricOptions {
                    metrics: MetricSet {
                        modes: false,
                        peaks: false,
                        rms: true,
                        coupling: false,
                    },
                    freq_hz: vec![1.0],
                    road: RoadSpectrum::iso8608(RoadClass::C),
                    speed_m_s: 20.0,
                    road_model: RoadModel::default(),
                    time: None,
                },
            },
            bounds: vec![Bound {
                key,
                lo: 200.0,
                hi: 5000.0,
            }],
            minimize: "rms_body_accel".into(),
            subject_to: vec![],
            starts: 1,
            max_evaluations: 100,
            seed: 1,
            tolerance: 1e-4,
        }
    }

    /// The check is what keeps a search that stopped early from being called an optimum: far
    /// from c* it finds the better neighbour, at c* it finds none.
    #[test]
    fn the_check_finds_a_better_neighbour_exactly_when_there_is_one() {
        let p = quarter_car_problem();
        let ev = Evaluator {
            problem: &p,
            cache: Mutex::new(HashMap::new()),
            progress: &|_, _| {},
        };
        let far = ev.at_values(vec![3000.0]);
        let c = local_check(&ev, &far, 1e-4);
        let b = c.better.expect("a better neighbour of 3000 N s/m");
        assert!(b.values[0] < 3000.0 && b.objective < far.objective);
        // c* = k_s sqrt((m_s + m_u)/k_t), the comfort optimum of this car
        let c_star = 16812.0 * (345.4f64 / 190000.0).sqrt();
        let at = ev.at_values(vec![c_star]);
        assert!(local_check(&ev, &at, 1e-4).better.is_none());
    }

    #[test]
    fn constraints_read_both_ways_and_refuse_nonsense() {
        let c = Constraint::parse("rms_front_travel <= 0.012").unwrap();
        assert_eq!(c.metric, "rms_front_travel");
        assert_eq!(c.relation, Relation::AtMost);
        assert_eq!(c.limit, 0.012);
        assert!((slack(&c, 0.006) - 0.5).abs() < 1e-12);
        assert!(slack(&c, 0.018) < 0.0);
        let g = Constraint::parse("mode1_freq_hz>=1").unwrap();
        assert_eq!(g.relation, Relation::AtLeast);
        assert!(slack(&g, 0.9) < 0.0 && slack(&g, 1.1) > 0.0);
        for bad in ["x<0.1", "<=3", "x<=inf", "x>=abc"] {
            assert!(Constraint::parse(bad).is_err(), "{bad}");
        }
    }
}
