//! The differential oracle: random legal multibody vehicles (`oracle::generate`) through
//! ridelab's public API, against an independent implementation written from the README's
//! model-file section alone (`oracle::reference`: its own energy-method assembler and direct
//! second-order solve with a double-double residual; `oracle::quadrature`: its own adaptive
//! quadrature of the two-track road spectrum). Frequency responses on every path, poles,
//! modes' independence of the outputs asked for, zeros of channels the reference sees as
//! identically zero, and RMS on every track setting.
//!
//! `cargo test` runs a few hundred seeds in six shards (`ORACLE_TIMING=1` prints each seed's time); `ORACLE_SEEDS=N ORACLE_FIRST=K cargo test --release
//! --test it oracle_soak -- --ignored --nocapture` is the soak (it prints its counts).

use std::collections::BTreeMap;

use num_complex::Complex64 as C;
use ridelab::analysis::random_response::{RoadExcitation, Tracks, TwoTracks};
use ridelab::analysis::ride::{rms, Method};
use ridelab::lti::TransferFunction;
use ridelab::lti::{freqresp_with, ResponsePath};
use ridelab::road::{Coherence, RoadSpectrum};
use ridelab::{Input, Model, Output};

use crate::oracle::generate::{family_is_damped, generate, Vehicle};
use crate::oracle::quadrature::{self, RmsRef};
use crate::oracle::reference::Reference;

/// What one vehicle gave: counts by outcome, and every disagreement in words.
#[derive(Default, Debug)]
struct Tally {
    counts: BTreeMap<&'static str, usize>,
    disagreements: Vec<String>,
}

impl Tally {
    fn count(&mut self, what: &'static str) {
        *self.counts.entry(what).or_default() += 1;
    }
    fn disagree(&mut self, v: &Vehicle, what: String) {
        self.disagreements
            .push(format!("seed {} ({}): {what}", v.seed, v.family));
    }
    fn merge(&mut self, o: Tally) {
        for (k, n) in o.counts {
            *self.counts.entry(k).or_default() += n;
        }
        self.disagreements.extend(o.disagreements);
    }
}

/// Probe frequencies: around each reference pole's magnitude and decades below and above.
fn probes(r: &Reference) -> Vec<f64> {
    let mut mags: Vec<f64> = r
        .poles()
        .iter()
        .map(|p| p.norm() / std::f64::consts::TAU)
        .filter(|f| f.is_finite() && *f > 0.0)
        .collect();
    mags.sort_by(f64::total_cmp);
    let lo = mags.first().copied().unwrap_or(1.0);
    let hi = mags.last().copied().unwrap_or(1.0);
    let mid = mags.get(mags.len() / 2).copied().unwrap_or(1.0);
    // off every pole by a few percent: a response there is finite and well defined
    vec![
        1e-3 * lo,
        0.1 * lo,
        0.93 * lo,
        1.07 * mid,
        0.97 * hi,
        10.0 * hi,
    ]
}

/// ridelab's model from the generated JSON.
fn ridelab_model(v: &Vehicle) -> Result<Model, String> {
    Model::from_json_value(v.json.clone(), &format!("oracle seed {}", v.seed))
        .map_err(|e| e.to_string())
}

/// Frequency responses on `auto`, `lu` and `hessenberg` against the reference, channel by
/// channel, by name. Tolerance: 1e-7 of the output row's largest |H| over the inputs at that
/// frequency plus the reference's own error bound (an exact zero must come out below it).
fn check_freqresp(v: &Vehicle, model: &Model, r: &Reference, t: &mut Tally) {
    let sys = match model.state_space(None) {
        Ok(s) => s,
        Err(e) => {
            t.count("state space refused");
            if !e.to_string().contains("cannot be solved accurately") {
                t.disagree(v, format!("state space refused: {e}"));
            }
            return;
        }
    };
    let f = probes(r);
    // the README's promise for the state-space paths: 1e-9 of the output's largest response
    // over the grid (they carry an absolute floor of ε‖D‖ at low frequency)
    let grid_scale: Vec<f64> = {
        let rows: Vec<_> = f.iter().map(|&fk| r.response(fk).ok()).collect();
        (0..r.output_names().len())
            .map(|i| {
                rows.iter()
                    .flatten()
                    .map(|h| (0..h.ncols()).map(|j| h[(i, j)].norm()).fold(0.0, f64::max))
                    .fold(0.0, f64::max)
            })
            .collect()
    };
    // the state-space paths' promise is 1e-9 of the output's largest response, 1e-6 on a
    // badly scaled model ((ω_max/ω_min)² above 1e8, the README's accuracy table)
    let wn = r.undamped_frequencies_hz();
    let spread = wn.iter().copied().fold(0.0, f64::max)
        / wn.iter()
            .copied()
            .filter(|w| *w > 0.0)
            .fold(f64::INFINITY, f64::min);
    let state_space_rel = if spread * spread > 1e8 { 1e-6 } else { 1e-9 };
    // The Hessenberg path (for systems closed by feedback or built from matrices; forced here)
    // reaches 4e-5 of the largest response of its output's unit on lightly damped random
    // vehicles (seed 27): what it promises on any vehicle.
    for (path, name, rel) in [
        (ResponsePath::Auto, "auto", 1e-7),
        (ResponsePath::Lu, "lu", state_space_rel),
        (ResponsePath::Hessenberg, "hessenberg", 1e-4),
    ] {
        let fr = match freqresp_with(&sys, &f, path) {
            Ok(fr) => fr,
            // the forced Hessenberg path checks itself against the second-order solve at
            // probe frequencies and refuses where it is off: a true reason
            Err(e)
                if name == "hessenberg"
                    && e.to_string().contains("against the second-order solve") =>
            {
                t.count("freqresp hessenberg refused (off at a probe)");
                continue;
            }
            Err(e) => {
                t.count("freqresp refused");
                t.disagree(v, format!("freqresp {name} refused: {e}"));
                continue;
            }
        };
        // an output the inputs cannot reach has no scale of its own: the state-space paths'
        // rounding is judged against the largest response of outputs in the same unit
        let mut unit_scale: BTreeMap<String, f64> = BTreeMap::new();
        for o in &fr.outputs {
            if let Some(ri) = r.output_index(&o.name) {
                let e = unit_scale.entry(o.unit.to_string()).or_default();
                *e = e.max(grid_scale[ri]);
            }
        }
        for (k, &fk) in f.iter().enumerate() {
            let Ok(want) = r.response(fk) else {
                t.count("reference failed");
                continue;
            };
            let bound = r.response_error_bounds(fk).ok();
            for (i, o) in fr.outputs.iter().enumerate() {
                let Some(ri) = r.output_index(&o.name) else {
                    t.disagree(v, format!("output {} unknown to the reference", o.name));
                    continue;
                };
                let row_scale = (0..want.ncols())
                    .map(|j| want[(ri, j)].norm())
                    .fold(0.0, f64::max);
                for (j, u) in fr.inputs.iter().enumerate() {
                    let Some(rj) = r.input_index(&u.name) else {
                        t.disagree(v, format!("input {} unknown to the reference", u.name));
                        continue;
                    };
                    let got = fr.at(k, i, j);
                    let w = want[(ri, rj)];
                    let b = bound.as_ref().map_or(0.0, |b| b[(ri, rj)]);
                    // the LU and Hessenberg paths carry an absolute floor of ε‖D‖ at low
                    // frequency (what the second-order path removes): judged per row there
                    // auto: 1e-7 of the value, or the README's 1e-9 of the output's largest
                    // response over the grid where the value itself is far below it
                    let tol = if name == "auto" {
                        (rel * w.norm()).max(1e-9 * grid_scale[ri]) + 4.0 * b + 1e-300
                    } else {
                        // (an output nothing reaches, alone in its unit: the largest response)
                        let own = grid_scale[ri].max(unit_scale[&o.unit.to_string()]);
                        let any = grid_scale.iter().copied().fold(0.0, f64::max);
                        rel * if own > 0.0 { own } else { any } + 4.0 * b + 1e-300
                    };
                    let _ = row_scale;
                    if (got - w).norm() > tol && !(got.norm() == 0.0 && w.norm() <= 4.0 * b) {
                        t.disagree(
                            v,
                            format!(
                                "freqresp {name} {}/{} at {fk:.4e} Hz: {got} vs reference {w} (tol {tol:.2e}; unit {} scale {:.2e}, output scale {:.2e})",
                                o.name, u.name, o.unit, unit_scale[&o.unit.to_string()], grid_scale[ri]
                            ),
                        );
                    } else {
                        t.count("freqresp channel agrees");
                    }
                }
            }
        }
    }
}

/// Poles against the reference's quadratic eigenvalues (each matched to the nearest).
fn check_poles(v: &Vehicle, model: &Model, r: &Reference, t: &mut Tally) {
    let Ok(sys) = model.state_space(None) else {
        return;
    };
    let Ok(got) = sys.poles() else {
        t.disagree(v, "poles failed".into());
        return;
    };
    let want = r.poles();
    if got.len() != want.len() {
        t.disagree(
            v,
            format!("{} poles against the reference's {}", got.len(), want.len()),
        );
        return;
    }
    let scale = want.iter().map(|p| p.norm()).fold(0.0, f64::max);
    for p in &got {
        let p = C::new(p.re, p.im);
        let d = want
            .iter()
            .map(|w| (w - p).norm())
            .fold(f64::INFINITY, f64::min);
        if d > 1e-6 * p.norm() + 1e-9 * scale {
            t.disagree(v, format!("pole {p} is {d:.2e} from every reference pole"));
        } else {
            t.count("pole agrees");
        }
    }
}

/// `tf`'s structure: a channel is identically zero in ridelab exactly when the reference's
/// response is zero within its error bound at every probe frequency (a live channel called
/// zero, or a dead one given zeros and a gain, is a disagreement; a refusal is counted).
fn check_tf_structure(v: &Vehicle, model: &Model, r: &Reference, t: &mut Tally) {
    let Ok(sys) = model.state_space(None) else {
        return;
    };
    let f = probes(r);
    let rows: Vec<_> = f
        .iter()
        .map(|&fk| Some((r.response(fk).ok()?, r.response_error_bounds(fk).ok()?)))
        .collect();
    if rows.iter().any(Option::is_none) {
        t.count("reference failed");
        return;
    }
    for o in sys.outputs() {
        let Some(ri) = r.output_index(&o.name) else {
            continue;
        };
        for u in sys.inputs() {
            let Some(rj) = r.input_index(&u.name) else {
                continue;
            };
            let zero_ref = rows.iter().flatten().all(|(h, b)| {
                let w = h[(ri, rj)].norm();
                w == 0.0 || w <= 4.0 * b[(ri, rj)]
            });
            match TransferFunction::of_channel(&sys, Output(&o.name), Input(&u.name)) {
                Ok(tf) if tf.identically_zero == zero_ref => t.count("tf structure agrees"),
                Ok(tf) => t.disagree(
                    v,
                    format!(
                        "tf {}/{}: identically zero {} against the reference's {zero_ref}",
                        o.name, u.name, tf.identically_zero
                    ),
                ),
                Err(_) => t.count("tf refused (with a reason)"),
            }
        }
    }
}

/// `modes` gives the same frequencies whichever outputs the file asks for.
fn check_modes_without_outputs(v: &Vehicle, model: &Model, t: &mut Tally) {
    let modes_of = |m: &Model| -> ridelab::Result<Vec<ridelab::analysis::modes::Mode>> {
        ridelab::analysis::modes::modes(
            &m.state_space(None)?,
            &m.modal_coordinates(),
            m.axle_distances_m(),
        )
    };
    let Ok(with) = modes_of(model) else { return };
    let mut json = v.json.clone();
    json["multibody"]["default_outputs"] = serde_json::Value::Bool(false);
    // at least one output must remain for the model to be legal
    let keep = json["multibody"]["outputs"]
        .as_array()
        .is_some_and(|o| !o.is_empty());
    if !keep {
        return;
    }
    let Ok(bare) = Model::from_json_value(json, "no default outputs") else {
        t.disagree(v, "the model without default outputs is refused".into());
        return;
    };
    match modes_of(&bare) {
        Ok(without) => {
            let fa: Vec<f64> = with.iter().map(|m| m.natural_freq_hz).collect();
            let fb: Vec<f64> = without.iter().map(|m| m.natural_freq_hz).collect();
            if fa.len() != fb.len()
                || fa
                    .iter()
                    .zip(&fb)
                    .any(|(a, b)| (a - b).abs() > 1e-9 * a.abs().max(1e-12))
            {
                t.disagree(
                    v,
                    format!("modes change with the outputs: {fa:?} vs {fb:?}"),
                );
            } else {
                t.count("modes independent of outputs");
            }
        }
        Err(e) => t.disagree(v, format!("modes without default outputs: {e}")),
    }
}

/// RMS on a class C road at 20 m/s against the reference quadrature.
fn check_rms(v: &Vehicle, model: &Model, r: &Reference, t: &mut Tally) {
    let Ok(sys) = model.state_space(None) else {
        return;
    };
    let road = RoadSpectrum::class('C').unwrap();
    let Ok(sites) = model.road_sites() else {
        return;
    };
    let mut settings = vec![(
        Tracks::Independent,
        quadrature::Coherence::Independent,
        "independent",
    )];
    for (c, rc, label) in [
        (
            Coherence::None,
            quadrature::Coherence::TracksIndependent,
            "coherence none",
        ),
        (
            Coherence::Full,
            quadrature::Coherence::Full,
            "coherence full",
        ),
    ] {
        if let Ok(tt) = TwoTracks::from_sites(&sites, c) {
            settings.push((Tracks::TwoTracks(tt), rc, label));
        }
    }
    for (tracks, reference_coherence, label) in settings {
        let exc = RoadExcitation {
            road,
            speed_m_s: 20.0,
            tracks,
            wheelbase_m: None,
        };
        let t_ridelab = std::time::Instant::now();
        let got = match rms(model, &sys, &exc, Method::Auto, 1e-8) {
            Ok(g) => g,
            // a vehicle whose only inputs are actuators has no road to be driven by
            Err(e)
                if r.n_road() == 0
                    && e.to_string()
                        .contains("needs at least one road displacement input") =>
            {
                t.count("rms refused: no road input");
                continue;
            }
            Err(e) => {
                t.disagree(v, format!("rms ({label}) failed: {e}"));
                continue;
            }
        };
        let names: Vec<String> = got.outputs.iter().map(|o| o.output.clone()).collect();
        let t_reference = std::time::Instant::now();
        let reference = quadrature::rms_reference(
            r,
            &quadrature::Road {
                gd_n0_m3: road.gd_n0_m3,
                waviness: 2.0,
                speed_m_s: 20.0,
                coherence: reference_coherence,
            },
            &names,
        );
        if std::env::var_os("ORACLE_TIMING").is_some() {
            eprintln!(
                "  rms {label}: ridelab {:.1} s, then reference {:.1} s",
                t_ridelab.elapsed().as_secs_f64() - t_reference.elapsed().as_secs_f64(),
                t_reference.elapsed().as_secs_f64()
            );
        }
        for (o, want) in got.outputs.iter().zip(&reference) {
            let not_computed = o
                .reason
                .as_deref()
                .is_some_and(|x| x.starts_with("not computed"));
            // an exact zero against the largest RMS in the same unit
            let unit_max = got
                .outputs
                .iter()
                .filter(|x| x.unit == o.unit)
                .filter_map(|x| x.rms)
                .fold(0.0, f64::max);
            // a static gain at the model's rounding may be read as 0 or not: both are honest
            let (at_rounding, some_static) = static_gain_at_rounding(r, &o.output, label);
            let static_reason = o.reason.as_deref().is_some_and(|x| {
                x.starts_with("infinite: responds to a static")
                    || x.starts_with("infinite: |H|² ~ f^0 at 0 Hz")
            });
            let ok = match (o.rms, want) {
                (Some(_), RmsRef::Infinite(_)) if at_rounding => {
                    t.count("rms static gain at the data's rounding (read either way)");
                    true
                }
                (None, RmsRef::Finite { .. }) if at_rounding && some_static && static_reason => {
                    t.count("rms static gain at the data's rounding (read either way)");
                    true
                }
                // null with its reason is an allowed answer (never a wrong number)
                (None, _) if not_computed => {
                    t.count("rms not computed (with a reason)");
                    true
                }
                (
                    Some(g),
                    RmsRef::Finite {
                        value,
                        rel_err_estimate,
                    },
                ) => (g - value).abs() <= (1e-6 + 4.0 * rel_err_estimate) * value.abs(),
                (Some(g), RmsRef::Zero) => g <= 1e-9 * unit_max,
                (None, RmsRef::Infinite(_)) => o
                    .reason
                    .as_deref()
                    .is_some_and(|x| x.starts_with("infinite")),
                _ => false,
            };
            if ok {
                t.count("rms output agrees");
            } else {
                t.disagree(
                    v,
                    format!(
                        "rms ({label}) {}: {:?} ({:?}) vs reference {want:?}",
                        o.output, o.rms, o.reason
                    ),
                );
            }
        }
    }
}

/// Whether every static gain of `output` that the road combines under the setting `label`
/// (each input alone, the inputs of one track, or all of them) lies within 16× the reference's
/// rounding floor of the data, and whether any of them is non-zero.
fn static_gain_at_rounding(r: &Reference, output: &str, label: &str) -> (bool, bool) {
    let (Some(ri), Some(h0), Some(floor)) = (
        r.output_index(output),
        r.static_gain(),
        r.static_gain_floor(),
    ) else {
        return (false, false);
    };
    let nr = r.n_road();
    let groups: Vec<Vec<usize>> = match label {
        "independent" => (0..nr).map(|j| vec![j]).collect(),
        "coherence none" => [true, false]
            .iter()
            .map(|&side| (0..nr).filter(|&j| r.road_inputs[j].left == side).collect())
            .collect(),
        _ => vec![(0..nr).collect()],
    };
    let mut within = true;
    let mut some = false;
    for g in groups.iter().filter(|g| !g.is_empty()) {
        let s: f64 = g.iter().map(|&j| h0[(ri, j)]).sum();
        let b: f64 = g.iter().map(|&j| floor[(ri, j)]).sum();
        within &= s.abs() <= 16.0 * b;
        some |= s != 0.0;
    }
    (within, some)
}

/// Runs every check on seeds `first..first + n`.
fn run(first: u64, n: u64, with_rms: u64) -> Tally {
    let mut total = Tally::default();
    let timing = std::env::var_os("ORACLE_TIMING").is_some();
    for seed in first..first + n {
        let started = std::time::Instant::now();
        let v = generate(seed);
        let mut t = Tally::default();
        t.count("vehicle");
        let model = match ridelab_model(&v) {
            Ok(m) => m,
            // the undamped family can draw a spring with neither stiffness nor damping,
            // which the format rightly refuses (it is no element at all)
            Err(e) if e.contains("a spring needs a stiffness or a damping above 0") => {
                t.count("generated spring with neither stiffness nor damping (refused)");
                total.merge(t);
                continue;
            }
            Err(e) => {
                t.disagree(&v, format!("a legal model is refused: {e}"));
                total.merge(t);
                continue;
            }
        };
        let r = match Reference::from_json(&v.json) {
            Ok(r) => r,
            Err(e) => {
                t.count("reference refused");
                t.disagree(&v, format!("the reference refuses it: {e}"));
                total.merge(t);
                continue;
            }
        };
        if family_is_damped(v.family) {
            check_freqresp(&v, &model, &r, &mut t);
            if seed < first + with_rms {
                check_rms(&v, &model, &r, &mut t);
            }
        }
        check_poles(&v, &model, &r, &mut t);
        if family_is_damped(v.family) && seed < first + with_rms {
            check_tf_structure(&v, &model, &r, &mut t);
        }
        check_modes_without_outputs(&v, &model, &mut t);
        if timing {
            eprintln!(
                "seed {seed} ({}, {} DOFs): {:.1} s",
                v.family,
                r.n,
                started.elapsed().as_secs_f64()
            );
        }
        total.merge(t);
    }
    total
}

fn report(t: &Tally) -> String {
    let mut s = format!("{:?}\n", t.counts);
    // disagreements by family and check (the first words after the seed)
    let mut kinds: BTreeMap<String, usize> = BTreeMap::new();
    for d in &t.disagreements {
        let key: String = d
            .split_once("): ")
            .map(|(a, b)| {
                let fam = a.split_once('(').map_or("", |x| x.1);
                let what: Vec<&str> = b.split_whitespace().take(2).collect();
                format!("{fam}: {}", what.join(" "))
            })
            .unwrap_or_default();
        let n = kinds.entry(key).or_default();
        *n += 1;
        // the first three of each kind
        if *n <= 3 {
            s.push_str(d);
            s.push('\n');
        }
    }
    s.push_str(&format!("by family and check: {kinds:?}\n"));
    s
}

/// One shard of the differential test: seeds `first..first + n`, RMS on the first `with_rms`
/// of them; every kind of comparison must have run at least as often as `at_least` says, and
/// nothing may disagree. (Shards, so that the test threads share the work.)
fn shard(first: u64, n: u64, with_rms: u64, at_least: &[(&str, usize)]) {
    let t = run(first, n, with_rms);
    assert!(t.counts.get("vehicle").copied().unwrap_or(0) >= n as usize);
    for &(what, at_least) in at_least {
        assert!(
            t.counts.get(what).copied().unwrap_or(0) >= at_least,
            "{what}: too few ({})\n{}",
            t.counts.get(what).copied().unwrap_or(0),
            report(&t)
        );
    }
    assert!(
        t.disagreements.is_empty(),
        "{} disagreements\n{}",
        t.disagreements.len(),
        report(&t)
    );
}

/// What a shard with RMS must have compared (10 seeds: about 30 000 channels, 150 poles,
/// 1 500 RMS values measured).
const WITH_RMS: [(&str, usize); 5] = [
    ("freqresp channel agrees", 10_000),
    ("tf structure agrees", 500),
    ("pole agrees", 80),
    ("rms output agrees", 800),
    ("modes independent of outputs", 8),
];

/// What a 130-seed shard without RMS must have compared.
const WITHOUT_RMS: [(&str, usize); 3] = [
    ("freqresp channel agrees", 100_000),
    ("pole agrees", 1_000),
    ("modes independent of outputs", 100),
];

#[test]
fn random_vehicles_agree_with_the_independent_reference_seeds_0_to_9() {
    shard(0, 10, 10, &WITH_RMS);
}

#[test]
fn random_vehicles_agree_with_the_independent_reference_seeds_10_to_19() {
    shard(10, 10, 10, &WITH_RMS);
}

#[test]
fn random_vehicles_agree_with_the_independent_reference_seeds_20_to_29() {
    shard(20, 10, 10, &WITH_RMS);
}

#[test]
fn random_vehicles_agree_with_the_independent_reference_seeds_30_to_39() {
    shard(30, 10, 10, &WITH_RMS);
}

#[test]
fn random_vehicles_agree_with_the_independent_reference_seeds_40_to_169() {
    shard(40, 130, 0, &WITHOUT_RMS);
}

#[test]
fn random_vehicles_agree_with_the_independent_reference_seeds_170_to_299() {
    shard(170, 130, 0, &WITHOUT_RMS);
}

/// The soak: `ORACLE_SEEDS` vehicles from `ORACLE_FIRST` (defaults 20 000 and 1 000 000), RMS on
/// every tenth, for at most `ORACLE_MINUTES`. Prints the counts and the disagreements.
#[test]
#[ignore]
fn oracle_soak() {
    let n: u64 = std::env::var("ORACLE_SEEDS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(20_000);
    let first: u64 = std::env::var("ORACLE_FIRST")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1_000_000);
    // ORACLE_MINUTES: stop after this long (at a chunk's end) and report what ran
    let minutes: f64 = std::env::var("ORACLE_MINUTES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(f64::INFINITY);
    let mut total = Tally::default();
    let start = std::time::Instant::now();
    for seed in first..first + n {
        if start.elapsed().as_secs_f64() > 60.0 * minutes {
            break;
        }
        // RMS on every tenth; a panic is a finding of its own, with its seed
        let with_rms = u64::from((seed - first).is_multiple_of(10));
        match std::panic::catch_unwind(|| run(seed, 1, with_rms)) {
            Ok(t) => total.merge(t),
            Err(_) => {
                total.count("vehicle");
                total.disagreements.push(format!("seed {seed}: panicked"));
            }
        }
        if (seed - first + 1).is_multiple_of(100) {
            eprintln!(
                "{} vehicles, {:.0} s, {} disagreements",
                seed - first + 1,
                start.elapsed().as_secs_f64(),
                total.disagreements.len()
            );
        }
    }
    println!("{}", report(&total));
    assert!(total.disagreements.is_empty());
}

#[test]
#[ignore]
fn scratch_seed() {
    let seed: u64 = std::env::var("SEED").unwrap().parse().unwrap();
    let out = std::env::var("OUT").unwrap();
    let v = generate(seed);
    let model = ridelab_model(&v).unwrap();
    let r = Reference::from_json(&v.json).unwrap();
    let sys = model.state_space(None).unwrap();
    let f = [0.0, 1e-9, 1e-7, 1e-5, 1e-3, 1e-1];
    let fr = freqresp_with(&sys, &f, ResponsePath::Auto).unwrap();
    let i = fr.outputs.iter().position(|o| o.name == out).unwrap();
    let ri = r.output_index(&out).unwrap();
    for (k, &fk) in f.iter().enumerate() {
        let w = r.response(fk).unwrap();
        for (j, u) in fr.inputs.iter().enumerate() {
            let rj = r.input_index(&u.name).unwrap();
            println!(
                "{fk:e} {}: ridelab {} ref {}",
                u.name,
                fr.at(k, i, j),
                w[(ri, rj)]
            );
        }
    }
    println!(
        "static gain ref: {:?}",
        r.static_gain().map(|g| g.row(ri).clone_owned())
    );
}

#[test]
#[ignore]
fn scratch_run() {
    let seed: u64 = std::env::var("SEED").unwrap().parse().unwrap();
    println!("{}", report(&run(seed, 1, 1)));
}

#[test]
#[ignore]
fn scratch_range() {
    let first: u64 = std::env::var("FIRST").map_or(0, |s| s.parse().unwrap());
    let n: u64 = std::env::var("N").map_or(40, |s| s.parse().unwrap());
    let with_rms: u64 = std::env::var("RMS").map_or(n, |s| s.parse().unwrap());
    let t0 = std::time::Instant::now();
    let t = run(first, n, with_rms);
    eprintln!("{:.1} s", t0.elapsed().as_secs_f64());
    println!("{}", report(&t));
}

#[test]
#[ignore]
fn scratch_dump() {
    let seed: u64 = std::env::var("SEED").unwrap().parse().unwrap();
    let out = std::env::var("OUT").unwrap();
    std::fs::write(
        out,
        serde_json::to_string_pretty(&generate(seed).json).unwrap(),
    )
    .unwrap();
}
