//! Every integration test in one binary (one link and one set of monomorphisations instead of
//! two dozen: it cut the CI test build by minutes). One module per concern; `common` holds the
//! shared helpers and the independent routes.

mod common;

mod accuracy;
mod any_vehicle_cases;
mod architecture;
mod bad_inputs;
mod claims;
mod cli;
mod decouple;
mod decoupling;
mod eigen_routes;
mod fast_freqresp;
mod figures;
mod freqresp_identities;
mod fuzz_corpus;
mod golden;
mod hard_models;
mod memory_budget;
mod model_file;
mod modes;
mod multibody;
mod optimize;
// the independent reference, written apart from the code under test: its style is its own
#[allow(clippy::all)]
mod oracle;
mod oracle_diff;
mod pipeline;
mod process_edges;
mod properties;
mod quarter_car;
mod random_road;
mod refusals_round3;
mod reports_current;
mod ride_report;
mod road_profile;
mod second_order_route;
mod simulate_cli;
mod state_space_api;
mod study;
mod svg_structure;
mod sweep;
mod sweep_cluster;
mod time_controlled;
mod time_exact;
mod time_golden;
mod time_linear;
mod time_stiff;
mod untrusted_text;
