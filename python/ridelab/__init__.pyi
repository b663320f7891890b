from os import PathLike
from typing import Any, Optional, Sequence, TypedDict

import numpy as np
import numpy.typing as npt

class Error(ValueError): ...

class Model:
    @staticmethod
    def from_file(path: str | PathLike[str]) -> Model: ...
    @staticmethod
    def from_json(text: str) -> Model: ...
    @staticmethod
    def builtin(name: str) -> Model: ...
    @property
    def name(self) -> str: ...
    @property
    def designs(self) -> list[str]: ...
    def state_space(self, design: Optional[str] = None) -> StateSpace: ...

class StateSpace:
    def __init__(
        self,
        a: npt.ArrayLike,
        b: npt.ArrayLike,
        c: npt.ArrayLike,
        d: npt.ArrayLike,
        inputs: Optional[Sequence[str]] = None,
        outputs: Optional[Sequence[str]] = None,
        states: Optional[Sequence[str]] = None,
    ) -> None: ...
    @property
    def A(self) -> npt.NDArray[np.float64]: ...
    @property
    def B(self) -> npt.NDArray[np.float64]: ...
    @property
    def C(self) -> npt.NDArray[np.float64]: ...
    @property
    def D(self) -> npt.NDArray[np.float64]: ...
    @property
    def E(self) -> npt.NDArray[np.float64]: ...
    @property
    def inputs(self) -> list[str]: ...
    @property
    def outputs(self) -> list[str]: ...
    @property
    def states(self) -> list[str]: ...
    @property
    def units(self) -> dict[str, str]: ...
    def to_control(self): ...

class Mode(TypedDict):
    natural_freq_hz: float
    natural_freq_rad_s: float
    damping_ratio: Optional[float]
    time_constant_s: Optional[float]
    pole: complex
    kind: str

def freqresp(sys: StateSpace, freq_hz: npt.ArrayLike) -> npt.NDArray[np.complex128]: ...
def modes(sys: StateSpace) -> list[Mode]: ...
def rms(
    model: Model,
    design: Optional[str] = None,
    road: str = "C",
    speed_m_s: float = 20.0,
    independent_tracks: bool = False,
    tolerance: float = 1e-8,
) -> dict[str, Optional[float]]: ...
def sweep(
    model: Model,
    vary: dict[str, npt.ArrayLike],
    metrics: Optional[Sequence[str]] = None,
    design: Optional[str] = None,
    road: str = "C",
    speed_m_s: float = 20.0,
    fmin_hz: float = 0.1,
    fmax_hz: float = 20.0,
    points: int = 400,
) -> dict[str, npt.NDArray[np.float64] | list[str]]: ...
def optimize(
    model: Model,
    vary: dict[str, tuple[float, float]],
    minimize: str,
    subject_to: Optional[Sequence[str]] = None,
    design: Optional[str] = None,
    road: str = "C",
    speed_m_s: float = 20.0,
    starts: int = 4,
    max_evaluations: int = 400,
    seed: int = 1,
    tolerance: float = 1e-4,
) -> dict[str, Any]: ...
def pareto(
    model: Model,
    vary: dict[str, tuple[float, float]],
    metrics: tuple[str, str],
    points: int = 9,
    subject_to: Optional[Sequence[str]] = None,
    design: Optional[str] = None,
    road: str = "C",
    speed_m_s: float = 20.0,
    starts: int = 4,
    max_evaluations: int = 400,
    seed: int = 1,
    tolerance: float = 1e-4,
) -> dict[str, Any]: ...
def to_control(sys: StateSpace): ...
