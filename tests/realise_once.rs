//! A report realises each design's state space once (its own test binary: the count is
//! process-wide, so no other test may run beside it).

use ridelab::lti::realisations;
use ridelab::Model;
use ridelab_studies::render_coupling_report;

#[test]
fn the_half_car_report_realises_each_system_once() {
    let model = Model::zhang2016();
    // the decoupling section searches a gain over variants of the car: each a model of its
    // own, realised once; counted apart
    let before = realisations();
    ridelab::decouple::decouple(&model).unwrap();
    let searched = realisations() - before;
    let before = realisations();
    render_coupling_report(&model).unwrap();
    let n = realisations() - before - searched;
    // three designs, the same three without damping (undamped modes), and the semi-decoupled
    // MR loop twice (Fig. 11 and the harmonic tests: its plant and the passive car it checks),
    // plus the harmonic tests' default design; before the designs were shared this was 80+
    assert_eq!(n, 11, "the Zhang report realised {n} state spaces");
}
