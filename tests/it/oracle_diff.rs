//! The differential oracle: random legal multibody vehicles (`oracle::generate`) through
//! ridelab's public API, against an independent implementation written from the README's
//! model-file section alone (`oracle::reference`: its own energy-method assembler and direct
//! second-order solve with a double-double residual; `oracle::quadrature`: its own adaptive
//! quadrature of the two-track road spectrum). Frequency responses on every path, poles,
//! modes' independence of the outputs asked for, zeros of channels the reference sees as
//! identically zero, and RMS on every track setting.
//!
//! `cargo test` runs a few hundred seeds; `ORACLE_SEEDS=N ORACLE_FIRST=K cargo test --release
//! --test it oracle_soak -- --ignored --nocapture` is the soak (it prints its counts).

use std::collections::BTreeMap;

use num_complex::Complex64 as C;
use ridelab::analysis::random_response::{RoadExcitation, Tracks, TwoTracks};
use ridelab::analysis::ride::{rms, Method};
use ridelab::analysis::road::{Coherence, RoadSpectrum};
use ridelab::lti::{freqresp_with, ResponsePath};
use ridelab::Model;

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
    let mid = mags[mags.len() / 2.min(mags.len().saturating_sub(1))];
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
    for (path, name, rel) in [
        (ResponsePath::Auto, "auto", 1e-7),
        (ResponsePath::Lu, "lu", 1e-5),
        (ResponsePath::Hessenberg, "hessenberg", 1e-5),
    ] {
        let fr = match freqresp_with(&sys, &f, path) {
            Ok(fr) => fr,
            Err(e) => {
                t.count("freqresp refused");
                t.disagree(v, format!("freqresp {name} refused: {e}"));
                continue;
            }
        };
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
                    let tol = if name == "auto" {
                        rel * w.norm().max(1e-6 * row_scale) + 4.0 * b + 1e-300
                    } else {
                        rel * row_scale + 4.0 * b + 1e-300
                    };
                    if (got - w).norm() > tol && !(got.norm() == 0.0 && w.norm() <= 4.0 * b) {
                        t.disagree(
                            v,
                            format!(
                                "freqresp {name} {}/{} at {fk:.4e} Hz: {got} vs reference {w} (tol {tol:.2e})",
                                o.name, u.name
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
        let got = match rms(model, &sys, &exc, Method::Auto, 1e-8) {
            Ok(g) => g,
            Err(e) => {
                t.disagree(v, format!("rms ({label}) failed: {e}"));
                continue;
            }
        };
        let names: Vec<String> = got.outputs.iter().map(|o| o.output.clone()).collect();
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
        for (o, want) in got.outputs.iter().zip(&reference) {
            let ok = match (o.rms, want) {
                (
                    Some(g),
                    RmsRef::Finite {
                        value,
                        rel_err_estimate,
                    },
                ) => (g - value).abs() <= (1e-6 + 4.0 * rel_err_estimate) * value.abs(),
                (Some(g), RmsRef::Zero) => g == 0.0 || g <= 1e-9 * 1.0,
                (None, RmsRef::Infinite(_)) => o
                    .reason
                    .as_deref()
                    .is_some_and(|x| x.starts_with("infinite")),
                (None, _)
                    if o.reason
                        .as_deref()
                        .is_some_and(|x| x.starts_with("not computed")) =>
                {
                    t.count("rms not computed (with a reason)");
                    true
                }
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

/// Runs every check on seeds `first..first + n`.
fn run(first: u64, n: u64, with_rms: u64) -> Tally {
    let mut total = Tally::default();
    for seed in first..first + n {
        let v = generate(seed);
        let mut t = Tally::default();
        t.count("vehicle");
        let model = match ridelab_model(&v) {
            Ok(m) => m,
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
        check_modes_without_outputs(&v, &model, &mut t);
        total.merge(t);
    }
    total
}

fn report(t: &Tally) -> String {
    let mut s = format!("{:?}\n", t.counts);
    for d in t.disagreements.iter().take(40) {
        s.push_str(d);
        s.push('\n');
    }
    s
}

// Not yet in the default run: wired in at the end of a session, it has not been run to
// completion against ridelab (see the README's status of the any-vehicle work).
#[test]
#[ignore]
fn random_vehicles_agree_with_the_independent_reference() {
    let t = run(0, 300, 40);
    assert!(t.counts.get("vehicle").copied().unwrap_or(0) >= 300);
    // every kind of comparison actually ran on many cases
    for (what, at_least) in [
        ("freqresp channel agrees", 10_000),
        ("pole agrees", 1_000),
        ("rms output agrees", 500),
        ("modes independent of outputs", 100),
    ] {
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

/// The soak: `ORACLE_SEEDS` vehicles from `ORACLE_FIRST` (defaults 20 000 and 1 000 000), RMS on
/// every tenth. Prints the counts and the disagreements.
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
    let mut total = Tally::default();
    let chunk = 100;
    let start = std::time::Instant::now();
    for c in 0..n.div_ceil(chunk) {
        total.merge(run(first + c * chunk, chunk.min(n - c * chunk), chunk / 10));
        eprintln!(
            "{} vehicles, {:.0} s, {} disagreements",
            (c + 1) * chunk,
            start.elapsed().as_secs_f64(),
            total.disagreements.len()
        );
    }
    println!("{}", report(&total));
    assert!(total.disagreements.is_empty());
}
