//! Second-order mechanical systems `M q'' + C q' + K q = K_i u + C_i u'` with named degrees of
//! freedom, inputs and outputs: the seam between `model` (which assembles it from bodies, springs
//! and contacts) and `lti` (which realises it as A, B, C, D in `lti::state_space`). Neither layer
//! imports the other through it.

use faer::Mat;

use crate::channel::Channel;
use crate::error::{Error, Result};

/// An output as a linear combination of q, q', q'', u and u' (all coefficient rows are dense).
///
/// Writing outputs on the mechanical level keeps their physical meaning visible
/// (travel = body point − wheel is `on_disp(&[1, -a, -1, 0])`), and lets the state-space layer
/// derive C, D and the input-rate term E exactly.
#[derive(Debug, Clone)]
pub struct OutputDef {
    /// The output's name and unit.
    pub channel: Channel,
    /// Coefficients on q (one per DOF).
    pub disp: Vec<f64>,
    /// Coefficients on q'.
    pub vel: Vec<f64>,
    /// Coefficients on q''.
    pub accel: Vec<f64>,
    /// Coefficients on u (one per input).
    pub input: Vec<f64>,
    /// Coefficients on u'.
    pub input_rate: Vec<f64>,
}

impl OutputDef {
    /// An output that is zero until coefficients are added.
    pub fn new(channel: Channel, n_dofs: usize, n_inputs: usize) -> Self {
        OutputDef {
            channel,
            disp: vec![0.0; n_dofs],
            vel: vec![0.0; n_dofs],
            accel: vec![0.0; n_dofs],
            input: vec![0.0; n_inputs],
            input_rate: vec![0.0; n_inputs],
        }
    }
    /// Adds `row` to the coefficients on q.
    pub fn on_disp(mut self, row: &[f64]) -> Self {
        self.disp.copy_from_slice(row);
        self
    }
    /// Adds `row` to the coefficients on q'.
    pub fn on_vel(mut self, row: &[f64]) -> Self {
        self.vel.copy_from_slice(row);
        self
    }
    /// Adds `row` to the coefficients on q''.
    pub fn on_accel(mut self, row: &[f64]) -> Self {
        self.accel.copy_from_slice(row);
        self
    }
    /// Adds `row` to the coefficients on u.
    pub fn on_input(mut self, row: &[f64]) -> Self {
        self.input.copy_from_slice(row);
        self
    }
    /// Adds `row` to the coefficients on u'.
    pub fn on_input_rate(mut self, row: &[f64]) -> Self {
        self.input_rate.copy_from_slice(row);
        self
    }
}

/// `M q'' + C q' + K q = K_i u + C_i u'`, with named DOFs, inputs and outputs.
///
/// Inputs are road displacements (K_i = tyre stiffness, C_i = tyre damping) or forces
/// (K_i = the force's direction in q, C_i = 0): one mechanism serves both.
#[derive(Debug, Clone)]
pub struct MechanicalSystem {
    /// The generalised coordinates q.
    pub dofs: Vec<Channel>,
    /// The inputs u (road displacements, m, or forces, N).
    pub inputs: Vec<Channel>,
    /// The outputs, as coefficients on q, q', q'', u, u'.
    pub outputs: Vec<OutputDef>,
    /// M (n x n).
    pub mass: Mat<f64>,
    /// C (n x n).
    pub damping: Mat<f64>,
    /// K (n x n).
    pub stiffness: Mat<f64>,
    /// K_i (n x inputs).
    pub input_stiffness: Mat<f64>,
    /// C_i (n x inputs).
    pub input_damping: Mat<f64>,
}

/// A static output feedback that closes a design's loop: the `actuators` inputs are driven by
/// `gain` × the `sensors` outputs (u_a = G y_s) and leave the closed system.
#[derive(Debug, Clone)]
pub struct OutputFeedback {
    /// The inputs driven by the loop (they are no longer inputs of the closed system).
    pub actuators: Vec<&'static str>,
    /// The outputs the loop reads.
    pub sensors: Vec<&'static str>,
    /// G (actuators × sensors).
    pub gain: Mat<f64>,
}

/// A design as its model defines it: a second-order form, and the feedback (if any) that closes
/// it. Every vehicle's designs come to `lti` in this one shape (`Model::design_form`), so the
/// realisation knows nothing about kinds of vehicle.
#[derive(Debug, Clone)]
pub struct DesignForm {
    /// M, C, K and the channels, before any loop is closed.
    pub mechanical: MechanicalSystem,
    /// The loop to close (Zhang's dual damper: wheel forces from the pitch acceleration).
    pub feedback: Option<OutputFeedback>,
}

impl MechanicalSystem {
    /// How many DOFs.
    pub fn n_dofs(&self) -> usize {
        self.dofs.len()
    }

    /// How many inputs.
    pub fn n_inputs(&self) -> usize {
        self.inputs.len()
    }

    /// Checks that every matrix and output row has the size the names imply and is finite.
    pub fn validate(&self) -> Result<()> {
        let (n, p) = (self.n_dofs(), self.n_inputs());
        let shapes = [
            ("mass", &self.mass, n, n),
            ("damping", &self.damping, n, n),
            ("stiffness", &self.stiffness, n, n),
            ("input_stiffness", &self.input_stiffness, n, p),
            ("input_damping", &self.input_damping, n, p),
        ];
        for (name, m, r, c) in shapes {
            if m.nrows() != r || m.ncols() != c {
                return Err(Error::Numerical(format!(
                    "{name} matrix is {}x{}, expected {r}x{c}",
                    m.nrows(),
                    m.ncols()
                )));
            }
            if !all_finite(m) {
                return Err(Error::Numerical(format!(
                    "{name} matrix has a non-finite entry"
                )));
            }
        }
        for o in &self.outputs {
            let ok = o.disp.len() == n
                && o.vel.len() == n
                && o.accel.len() == n
                && o.input.len() == p
                && o.input_rate.len() == p;
            if !ok {
                return Err(Error::Numerical(format!(
                    "output '{}' has coefficient rows of the wrong length",
                    o.channel.name
                )));
            }
        }
        Ok(())
    }

    /// Adds a force input acting on the DOFs along `direction` (generalised force per newton).
    pub fn with_force_input(mut self, channel: Channel, direction: &[f64]) -> Self {
        let n = self.n_dofs();
        let p = self.n_inputs();
        let ks = Mat::from_fn(n, p + 1, |i, j| {
            if j < p {
                self.input_stiffness[(i, j)]
            } else {
                direction[i]
            }
        });
        let cs = Mat::from_fn(n, p + 1, |i, j| {
            if j < p {
                self.input_damping[(i, j)]
            } else {
                0.0
            }
        });
        self.input_stiffness = ks;
        self.input_damping = cs;
        self.inputs.push(channel);
        for o in &mut self.outputs {
            o.input.push(0.0);
            o.input_rate.push(0.0);
        }
        self
    }
}

pub(crate) fn all_finite(m: &Mat<f64>) -> bool {
    (0..m.ncols()).all(|j| (0..m.nrows()).all(|i| m[(i, j)].is_finite()))
}

/// The input of a controlled force between body and wheel (`actuator_force`, with a corner
/// prefix on a half car); + pushes the body up and the wheel down.
pub(crate) fn actuator_channel(prefix: &str) -> Channel {
    Channel::new(
        format!("{prefix}actuator_force"),
        "N",
        "controlled force between body and wheel, + = pushes the body up",
    )
}
