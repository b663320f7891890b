//! Studies built on the library, not part of its core: the seed papers' reproductions
//! (`paper_runs`: Zhang's time figures, seed 002's rig) and the standard benchmark workloads
//! (`workloads`, timed by `ridelab bench` and `cargo bench`). Reports render them in `report`.

pub mod paper_runs;
pub mod workloads;
