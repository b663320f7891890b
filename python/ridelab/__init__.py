"""ridelab from Python: vehicle models, state space, frequency responses, poles and
random-road RMS, computed by the Rust library (``ridelab._ridelab``).

>>> import ridelab, numpy as np
>>> m = ridelab.Model.builtin("zhang2016")
>>> sys = m.state_space("coupled")
>>> H = ridelab.freqresp(sys, np.linspace(0.0, 20.0, 401))   # (401, outputs, inputs)
"""

from ._ridelab import Error, Model, StateSpace, freqresp, modes, optimize, pareto, rms, sweep

__all__ = ["Error", "Model", "StateSpace", "freqresp", "modes", "optimize", "pareto", "rms", "sweep", "to_control"]


def to_control(sys):
    """``sys`` as a python-control ``StateSpace`` (needs ``pip install control``).

    The input-rate term E (outputs that feel the road's rate through tyre damping) has no
    place in a proper python-control system: such a system is refused rather than truncated.
    """
    import numpy as np

    try:
        import control
    except ImportError as e:  # pragma: no cover - depends on the user's environment
        raise ImportError("to_control needs python-control: pip install control") from e
    if np.any(sys.E != 0.0):
        raise Error(
            "E is not zero: outputs that depend on the input rate are improper and have no "
            "python-control StateSpace; select outputs without it"
        )
    return control.ss(
        sys.A, sys.B, sys.C, sys.D, inputs=sys.inputs, outputs=sys.outputs, states=sys.states
    )


StateSpace.to_control = to_control
