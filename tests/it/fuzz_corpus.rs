//! Replays the fuzzer's corpus (`fuzz/corpus/model_to_response/`) through the fuzz target's
//! path — parse, build every design, a frequency response — on every response path: the
//! default (`auto`) and the fast ones must agree with the reference LU path wherever it
//! answers, and refuse where it refuses (one pole rule). Nothing may panic; refusals must be
//! the documented kinds; a minimum number of models must be compared, so the replay cannot
//! pass by skipping everything.

use crate::common;

use common::*;
use ridelab::lti::fast_freqresp::{freqresp_with, ResponsePath};
use ridelab::Error;

/// Agreement between paths, relative to the largest response of the same output over the
/// grid and inputs: the corpus holds models at the edges of the accepted ranges (stiffness
/// ratios to 1e12 that pass the resolvability check), where the paths' rounding is up to
/// κ(A_scaled)·ε ≈ 1e-8; 1e-6 leaves margin and still catches any wrong path (the repeated-mode
/// fault was 1e-2).
const AGREE: f64 = 1e-6;

#[test]
fn fuzz_corpus_replays_on_every_path() {
    let dir = repo_path("fuzz/corpus/model_to_response");
    let f = [0.0, 1.3, 9.5];
    let (mut n, mut parsed, mut compared) = (0, 0, 0);
    for entry in std::fs::read_dir(&dir).unwrap() {
        let Ok(bytes) = std::fs::read(entry.unwrap().path()) else {
            continue; // removed while a fuzzer minimises the corpus
        };
        n += 1;
        let Ok(text) = std::str::from_utf8(&bytes) else {
            continue; // not UTF-8: the CLI refuses it before parsing (tested in bad_inputs)
        };
        let model = match ridelab::Model::from_json_str(text, "corpus") {
            Ok(m) => m,
            Err(e) => {
                assert!(e.is_user_error(), "a parse failure is the user's: {e}");
                assert!(!e.to_string().contains('\n'), "one-line message: {e}");
                continue;
            }
        };
        parsed += 1;
        for design in model.design_names() {
            let sys = match model.state_space(Some(design)) {
                Ok(s) => s,
                Err(e) => {
                    assert!(
                        matches!(
                            e,
                            Error::BadlyScaled(_)
                                | Error::Numerical(_)
                                | Error::InvalidField { .. }
                        ),
                        "{design}: {e}"
                    );
                    continue;
                }
            };
            let reference = ridelab::freqresp(&sys, &f);
            for path in [
                ResponsePath::Auto,
                ResponsePath::Hessenberg,
                ResponsePath::Modal,
            ] {
                let got = freqresp_with(&sys, &f, path);
                match (&reference, got) {
                    (Ok(want), Ok(got)) => {
                        for i in 0..want.outputs.len() {
                            let scale = (0..f.len())
                                .flat_map(|k| (0..want.inputs.len()).map(move |j| (k, j)))
                                .map(|(k, j)| want.at(k, i, j).norm())
                                .fold(0.0, f64::max);
                            for (k, fk) in f.iter().enumerate() {
                                for j in 0..want.inputs.len() {
                                    let (a, b) = (got.at(k, i, j), want.at(k, i, j));
                                    assert!(a.re.is_finite() && a.im.is_finite());
                                    assert!(
                                        (a - b).norm() <= AGREE * scale,
                                        "{design} {path:?} {} at {} Hz: {a} vs LU {b}",
                                        want.outputs[i].name,
                                        fk
                                    );
                                }
                            }
                        }
                        if path == ResponsePath::Auto {
                            compared += 1;
                        }
                    }
                    // the modal path may refuse a model it cannot do accurately
                    (Ok(_), Err(e)) if path == ResponsePath::Modal => {
                        assert!(e.to_string().contains("not accurate"), "{e}")
                    }
                    (Ok(_), Err(e)) => panic!("{design} {path:?} refused where LU answers: {e}"),
                    (Err(Error::PoleOnGrid { .. }), Err(Error::PoleOnGrid { .. })) => {}
                    (Err(Error::PoleOnGrid { .. }), Err(e)) if path == ResponsePath::Modal => {
                        assert!(e.to_string().contains("not accurate"), "{e}")
                    }
                    (Err(want), got) => {
                        panic!(
                            "{design} {path:?}: LU refused ({want}) but got {:?}",
                            got.map(|_| ())
                        )
                    }
                }
            }
        }
    }
    assert!(n >= 6, "corpus holds at least the seed files ({n})");
    eprintln!("corpus: {n} inputs, {parsed} models, {compared} designs compared on every path");
    assert!(
        compared >= 100,
        "too few designs compared ({compared} of {parsed} models)"
    );
}
