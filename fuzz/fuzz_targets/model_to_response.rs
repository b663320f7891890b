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
        let f = [0.0, 1.3, 9.5];
        let reference = ridelab::freqresp(&sys, &f);
        // the default path must agree with the reference wherever the reference answers
        let auto = ridelab::lti::freqresp_fast(&sys, &f);
        if let (Ok(want), Ok(got)) = (&reference, &auto) {
            for i in 0..want.outputs.len() {
                let scale = (0..f.len())
                    .flat_map(|k| (0..want.inputs.len()).map(move |j| want.at(k, i, j).norm()))
                    .fold(0.0, f64::max);
                for k in 0..f.len() {
                    for j in 0..want.inputs.len() {
                        let (a, b) = (got.at(k, i, j), want.at(k, i, j));
                        assert!(a.re.is_finite() && a.im.is_finite(), "non-finite response returned as Ok");
                        assert!((a - b).norm() <= 1e-6 * scale, "auto {a} vs LU {b}");
                    }
                }
            }
        }
        assert_eq!(reference.is_ok(), auto.is_ok(), "the paths agree on refusing");
    }
}
