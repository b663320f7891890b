//! The README's library example: Bode/transmissibility data from a model file.

use ridelab::{freqresp, FrequencyGrid, HalfCarDesign, Input, Model, Output, Vehicle};

fn main() -> Result<(), ridelab::Error> {
    // The built-in Table 1 (data/zhang2016_table1.json); your own car: Model::from_file(path)?
    let model = Model::zhang2016();
    let Vehicle::HalfCar(car) = &model.vehicle else {
        unreachable!()
    };
    let sys = car.state_space(HalfCarDesign::DualDamper)?; // A, B, C, D (+ E), named channels
    let grid = FrequencyGrid::linear(0.0, 20.0, 401)?; // Hz, 0.05 Hz steps
    let h = freqresp(&sys, grid.freq_hz())?; // complex H(j2πf), never via polynomials
    let t_sr = h.channel(Output("rear_body_disp"), Input("road_front"))?; // rear transmissibility |T_sr|
    println!(
        "K_c = {:.1} kg m, |T_sr(1.3 Hz)| = {:.3}",
        car.coupling_coefficient_kg_m(),
        t_sr[26].norm()
    );
    Ok(())
}
