//! Replays the fuzzer's corpus (`fuzz/corpus/model_to_response/`) through the same path as the
//! fuzz target: parse, build every design, one frequency response. Nothing may panic, and an
//! Ok result must be finite.

use crate::common;

use common::*;

#[test]
fn fuzz_corpus_replays_cleanly() {
    let dir = repo_path("fuzz/corpus/model_to_response");
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let Ok(bytes) = std::fs::read(entry.unwrap().path()) else {
            continue; // removed while a fuzzer minimises the corpus
        };
        n += 1;
        let Ok(text) = std::str::from_utf8(&bytes) else {
            continue;
        };
        let Ok(model) = ridelab::Model::from_json_str(text, "corpus") else {
            continue;
        };
        for design in model.design_names() {
            let Ok(sys) = model.state_space(Some(design)) else {
                continue;
            };
            if let Ok(fr) = ridelab::freqresp(&sys, &[0.0, 1.3, 9.5]) {
                for k in 0..3 {
                    for i in 0..fr.outputs.len() {
                        for j in 0..fr.inputs.len() {
                            let h = fr.at(k, i, j);
                            assert!(h.re.is_finite() && h.im.is_finite());
                        }
                    }
                }
            }
        }
    }
    assert!(n >= 6, "corpus holds at least the seed files ({n})");
}
