//! Static output feedback: close the loop `u_act = K y_sens` around a state-space system. The
//! dual-damper design of the half car is built this way (actuator forces from pitch acceleration).

use faer::prelude::*;
use faer::Mat;

use crate::error::{Error, Result};
use crate::lti::state_space::StateSpace;
use crate::second_order::all_finite;

/// Closes `u_act = gain · y_sens` (gain is `actuators × sensors`) and removes the actuator inputs.
///
/// With `F = (I − K D_sa)⁻¹ K`: `A + B_a F C_s`, `B_u + B_a F D_su`, `C + D_a F C_s`,
/// `D_u + D_a F D_su`. The sensors must not depend on an input rate (E_s = 0), or the loop
/// would need the rate of the remaining inputs.
pub fn close_static_loop(
    sys: &StateSpace,
    actuators: &[&str],
    sensors: &[&str],
    gain: &Mat<f64>,
) -> Result<StateSpace> {
    let ia: Vec<usize> = actuators
        .iter()
        .map(|s| sys.input_index(s))
        .collect::<Result<_>>()?;
    let is: Vec<usize> = sensors
        .iter()
        .map(|s| sys.output_index(s))
        .collect::<Result<_>>()?;
    if gain.nrows() != ia.len() || gain.ncols() != is.len() {
        return Err(Error::Numerical(format!(
            "feedback gain is {}x{}, expected {}x{} (actuators x sensors)",
            gain.nrows(),
            gain.ncols(),
            ia.len(),
            is.len()
        )));
    }
    let iu: Vec<usize> = (0..sys.inputs.len()).filter(|j| !ia.contains(j)).collect();
    let n = sys.n_states();
    let ny = sys.outputs.len();

    let sub = |m: &Mat<f64>, rows: &[usize], cols: &[usize]| {
        Mat::from_fn(rows.len(), cols.len(), |i, j| m[(rows[i], cols[j])])
    };
    let all_states: Vec<usize> = (0..n).collect();
    let all_outputs: Vec<usize> = (0..ny).collect();
    let b_a = sub(&sys.b, &all_states, &ia);
    let b_u = sub(&sys.b, &all_states, &iu);
    let c_s = sub(&sys.c, &is, &all_states);
    let d_sa = sub(&sys.d, &is, &ia);
    let d_su = sub(&sys.d, &is, &iu);
    let d_a = sub(&sys.d, &all_outputs, &ia);
    let d_u = sub(&sys.d, &all_outputs, &iu);
    let e_s = sub(&sys.e, &is, &(0..sys.inputs.len()).collect::<Vec<_>>());
    let e_a = sub(&sys.e, &all_outputs, &ia);
    if !all_finite(&e_s) || e_s.norm_max() != 0.0 || e_a.norm_max() != 0.0 {
        return Err(Error::Numerical(
            "feedback needs sensors and actuator channels without input-rate terms".to_string(),
        ));
    }

    let na = ia.len();
    let loop_matrix = Mat::<f64>::identity(na, na) - gain * &d_sa;
    let f = loop_matrix.partial_piv_lu().solve(gain);
    if !all_finite(&f) || (&loop_matrix * &f - gain).norm_max() > 1e-10 * (1.0 + gain.norm_max()) {
        return Err(Error::Numerical(
            "the feedback loop is algebraically ill-posed (I − K D is singular)".to_string(),
        ));
    }
    let fc = &f * &c_s;
    let fd = &f * &d_su;
    let closed = StateSpace {
        a: &sys.a + &b_a * &fc,
        b: &b_u + &b_a * &fd,
        c: &sys.c + &d_a * &fc,
        d: &d_u + &d_a * &fd,
        e: sub(&sys.e, &all_outputs, &iu),
        states: sys.states.clone(),
        inputs: iu.iter().map(|&j| sys.inputs[j].clone()).collect(),
        second_order: sys
            .second_order
            .as_ref()
            .and_then(|f| f.close_static_loop(&ia, &is, &iu, gain))
            .map(std::sync::Arc::new),
        outputs: sys.outputs.clone(),
    };
    closed.check_finite()?;
    Ok(closed)
}
