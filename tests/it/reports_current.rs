//! The report committed under `reports/zhang2016/` is what the code produces now. If this
//! fails after a deliberate change, regenerate it with `cargo run --release -- report`.
//! Text files (SVG, HTML, Markdown) must match exactly; JSON and CSV numerically (1e-9
//! relative, 2e-7 absolute: the peak-frequency tolerance of the golden test).

use crate::common;

use common::*;
use ridelab::Model;
use ridelab_studies::render_coupling_report;

#[test]
fn committed_report_is_current() {
    let (_, files) = render_coupling_report(&Model::zhang2016()).unwrap();
    assert_report_dir_current(
        "reports/zhang2016",
        &files,
        "regenerate with `cargo run --release -- report` and commit",
    );
}

#[test]
fn committed_controlled_report_is_current() {
    let files = ridelab_studies::time_domain::render_controlled_report(
        &Model::thuan(),
        &Model::patil2012(),
    )
    .unwrap();
    assert_report_dir_current(
        "reports/controlled_suspensions",
        &files,
        "regenerate with `cargo run --release -- report` and commit",
    );
}

#[test]
fn committed_full_car_report_is_current() {
    let model = Model::from_file(&repo_path("data/full_car_seat.json")).unwrap();
    let files = ridelab::report::ride_report::render_ride_report(
        &model,
        &ridelab::report::ride_report::RideReportOptions::default(),
    )
    .unwrap();
    assert_report_dir_current(
        "reports/full_car_seat",
        &files,
        "regenerate with `cargo run --release -- report --model data/full_car_seat.json` and commit",
    );
}

#[test]
fn committed_truck_report_is_current() {
    let model = Model::from_file(&repo_path("data/truck_3axle_cab.json")).unwrap();
    let files = ridelab::report::ride_report::render_ride_report(
        &model,
        &ridelab::report::ride_report::RideReportOptions::default(),
    )
    .unwrap();
    assert_report_dir_current(
        "reports/truck_3axle_cab",
        &files,
        "regenerate with `cargo run --release -- report --model data/truck_3axle_cab.json` and commit",
    );
}
