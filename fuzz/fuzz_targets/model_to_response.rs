//! Fuzz target: model-file bytes → parser → every design's state space → one frequency
//! response. Any input must give Ok or a clean Err; never a panic, and never a non-finite
//! number in an Ok result.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    ridelab_fuzz_check(data);
});

fn ridelab_fuzz_check(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let Ok(model) = ridelab::Model::from_json_str(text, "fuzz.json") else { return };
    for design in model.design_names() {
        let Ok(sys) = model.state_space(Some(design)) else { continue };
        if let Ok(fr) = ridelab::freqresp(&sys, &[0.0, 1.3, 9.5]) {
            for k in 0..fr.freq_hz.len() {
                for i in 0..fr.outputs.len() {
                    for j in 0..fr.inputs.len() {
                        let h = fr.at(k, i, j);
                        assert!(h.re.is_finite() && h.im.is_finite(), "non-finite response returned as Ok");
                    }
                }
            }
        }
    }
}
