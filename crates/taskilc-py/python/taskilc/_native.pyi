"""Type stubs of taskilc's compiled module (see the docstrings of the classes for more)."""

from os import PathLike
from pathlib import Path
from typing import Any, Callable, Dict, List, Literal, Optional, Sequence, Tuple, Union, final

import numpy as np
import numpy.typing as npt
from typing_extensions import deprecated

__version__: str
__all__ = [
    "ControlError",
    "Controller",
    "Experiment",
    "ExperimentError",
    "LawContext",
    "Learned",
    "Learner",
    "Result",
    "Robot",
    "SimulationError",
    "Trial",
    "__version__",
    "animate",
    "benchmark",
    "presets",
    "sweep",
]

_Path = Union[str, "PathLike[str]"]
_Array1 = npt.NDArray[np.float64]
_Array2 = npt.NDArray[np.float64]
_Flags = npt.NDArray[np.bool_]
_ArrayLike = npt.ArrayLike

class ExperimentError(ValueError):
    """An experiment, override, argument or array refused, with the command line's message."""

    file: str
    path: str
    value: str
    reason: str
    line: Optional[int]

class ControlError(RuntimeError):
    """A controller tick refused; `code` is the C ABI's status."""

    code: int

class SimulationError(RuntimeError):
    """A trial that failed numerically, with the command line's message."""

    trial: int
    time: float
    result: Optional["Result"]

def animate(folder: _Path, gif: Optional[_Path] = None, trials: Optional[str] = None) -> Path:
    """Rebuilds a run folder's animated player (animation.html), and with gif an animated GIF of the trials named; returns the player's path."""

def presets() -> List[str]:
    """The names of the built-in experiments."""

def benchmark(
    law: Optional[Callable[..., Any]] = None,
    *,
    name: Optional[str] = None,
    tasks: Optional[List[str]] = None,
    worlds: Optional[List[str]] = None,
    laws: Optional[List[str]] = None,
    trials: Optional[int] = None,
    jobs: Optional[int] = None,
    out: Optional[_Path] = None,
) -> Any:
    """The open benchmark (taskilc benchmark), a law of your own ranked in it; the leaderboard as a pandas DataFrame."""

def sweep(sweep: Union[_Path, Dict[str, Any]], jobs: Optional[int] = None) -> Any:
    """Runs a sweep (file or dict) on every core; the results table as a pandas DataFrame."""

@final
class Experiment:
    """An experiment read from a file, text, a dict or a built-in name, checked as the CLI checks it."""

    @staticmethod
    def load(path: _Path) -> "Experiment": ...
    @staticmethod
    def from_toml(
        text: str, name: str = "<string>", base_dir: Optional[_Path] = None
    ) -> "Experiment": ...
    @staticmethod
    def from_dict(
        d: Dict[str, Any], name: str = "<dict>", base_dir: Optional[_Path] = None
    ) -> "Experiment": ...
    @staticmethod
    def preset(name: str) -> "Experiment": ...
    def with_params(self, params: Dict[str, Any]) -> "Experiment": ...
    def to_toml(self) -> str: ...
    def to_dict(self) -> Dict[str, Any]: ...
    def validate(self) -> List[str]: ...
    def run(
        self,
        trials: Optional[int] = None,
        records: Union[str, Sequence[int], None] = None,
        law: Optional[Callable[[_Array2, _Array2, "LawContext"], _ArrayLike]] = None,
    ) -> "Result": ...
    def learner(self) -> "Learner": ...
    def certify(
        self,
        about: Union[str, int, None] = None,
        predict: int = 10,
        boundary: bool = True,
        robustness: bool = True,
    ) -> Dict[str, Any]: ...
    def controller(
        self,
        feedforward: Union[_ArrayLike, _Path, None] = None,
        force_correction_n: Optional[_ArrayLike] = None,
        *,
        force_feedforward: Optional[_ArrayLike] = None,  # deprecated: force_correction_n
    ) -> "Controller": ...
    def learn(
        self,
        log: Union[_Path, Dict[str, _ArrayLike]],
        feedforward: Union[_ArrayLike, _Path, None] = None,
        force_correction_n: Optional[_ArrayLike] = None,
        trial: int = 1,
        *,
        force_feedforward: Optional[_ArrayLike] = None,  # deprecated: force_correction_n
    ) -> "Learned": ...
    @property
    def robot(self) -> "Robot": ...
    @property
    def name(self) -> str: ...
    @property
    def description(self) -> str: ...
    @property
    def source(self) -> str: ...
    @property
    def trials(self) -> int: ...
    @property
    def dt(self) -> float: ...
    @property
    def samples(self) -> int: ...
    @property
    def duration(self) -> float: ...
    @property
    def overrides(self) -> List[str]: ...
    @property
    def warnings(self) -> List[str]: ...
    @property
    def parameters(self) -> List[Dict[str, str]]: ...

@final
class Result:
    """A run's kept records, every trial's metrics and the CLI's summary.json as a dict."""

    @property
    def trials(self) -> List["Trial"]: ...
    def trial(self, n: int) -> "Trial": ...
    @property
    def metrics(self) -> List[Dict[str, Any]]: ...
    @property
    def summary(self) -> Dict[str, Any]: ...
    @property
    def warnings(self) -> List[str]: ...
    @property
    def compute_s(self) -> float: ...
    def to_pandas(self) -> Any: ...
    def write(self, folder: _Path) -> Path: ...
    def __len__(self) -> int: ...

@final
class Trial:
    """One trial's record: numpy float64 arrays of shape (samples, ...), SI units, radians."""

    @property
    def trial(self) -> int: ...
    @property
    def metrics(self) -> Dict[str, Any]: ...
    @property
    def task(self) -> List[str]: ...
    @property
    def t(self) -> _Array1: ...
    @property
    def x(self) -> _Array2: ...
    @property
    def x_d(self) -> _Array2: ...
    @property
    def xdot(self) -> _Array2: ...
    @property
    def xdot_d(self) -> _Array2: ...
    @property
    def dx(self) -> _Array2: ...
    @property
    def dxdot(self) -> _Array2: ...
    @property
    def q(self) -> _Array2: ...
    @property
    def qdot(self) -> _Array2: ...
    @property
    def v(self) -> _Array2: ...
    @property
    def u(self) -> _Array2: ...
    @property
    def lambda_n(self) -> Optional[_Array1]: ...
    @property
    def force_correction_n(self) -> Optional[_Array1]: ...
    @property
    def pen_height_m(self) -> Optional[_Array1]: ...
    @property
    def lambda_d_n(self) -> Optional[float]: ...
    @property
    @deprecated("Trial.lam is deprecated: use Trial.lambda_n")
    def lam(self) -> Optional[_Array1]: ...
    @property
    @deprecated("Trial.sigma is deprecated: use Trial.force_correction_n")
    def sigma(self) -> Optional[_Array1]: ...
    @property
    @deprecated("Trial.phi is deprecated: use Trial.pen_height_m")
    def phi(self) -> Optional[_Array1]: ...
    @property
    @deprecated("Trial.lam_d is deprecated: use Trial.lambda_d_n")
    def lam_d(self) -> Optional[float]: ...
    @property
    def x_meas(self) -> Optional[_Array2]: ...
    @property
    def xdot_meas(self) -> Optional[_Array2]: ...
    @property
    def pen_down(self) -> Optional[_Flags]: ...
    @property
    def contact_phase(self) -> Optional[_Flags]: ...
    def columns(self) -> List[str]: ...
    def to_dict(self) -> Dict[str, _Array1]: ...
    def to_pandas(self) -> Any: ...
    def __len__(self) -> int: ...

@final
class LawContext:
    """The lifted model of the trial just run, for a learning law written in Python."""

    @property
    def trial(self) -> int: ...
    @property
    def points(self) -> int: ...
    @property
    def learned(self) -> int: ...
    def apply_G(self, dv: _ArrayLike) -> _Array2: ...
    def apply_GT(self, w: _ArrayLike) -> _Array2: ...

@final
class Learner:
    """The learning loop, stepped from Python; feedforward (v_n) can be read and replaced."""

    def run_trial(self) -> Trial: ...
    @property
    def feedforward(self) -> _Array2: ...
    @feedforward.setter
    def feedforward(self, v: _ArrayLike) -> None: ...
    @property
    def force_correction_n(self) -> Optional[_Array1]: ...
    @property
    @deprecated("Learner.force_feedforward is deprecated: use Learner.force_correction_n")
    def force_feedforward(self) -> Optional[_Array1]: ...
    @property
    def trials_done(self) -> int: ...
    @property
    def t(self) -> _Array1: ...

@final
class Robot:
    """An experiment's robot, or a robot file's chain: kinematics and dynamics at a state
    (radians, SI units)."""

    @staticmethod
    def from_mjcf(
        path: _Path,
        *,
        base_body: Optional[str] = None,
        tip_body: Optional[str] = None,
        tip_site: Optional[str] = None,
        tool_m: Optional[Sequence[float]] = None,
        gravity_mps2: Optional[Sequence[float]] = None,
        armature: Literal["file", "ignore"] = "file",
        damping: Literal["file", "ignore"] = "file",
        inertia: Literal["warn", "strict"] = "warn",
        task: str = "xyz",
    ) -> "Robot": ...
    @staticmethod
    def from_urdf(
        path: _Path,
        *,
        base_link: Optional[str] = None,
        tip_link: Optional[str] = None,
        tool_m: Optional[Sequence[float]] = None,
        gravity_mps2: Optional[Sequence[float]] = None,
        damping: Optional[Literal["file", "ignore"]] = None,
        inertia: Literal["warn", "strict"] = "warn",
        task: str = "xyz",
    ) -> "Robot": ...
    @property
    def name(self) -> str: ...
    @property
    def dof(self) -> int: ...
    @property
    def task(self) -> List[str]: ...
    @property
    def total_mass(self) -> float: ...
    @property
    def q0(self) -> _Array1: ...
    @property
    def joint_names(self) -> List[str]: ...
    @property
    def armature(self) -> _Array1: ...
    @property
    def joint_damping(self) -> _Array1: ...
    @property
    def warnings(self) -> List[str]: ...
    def mass_matrix(self, q: _ArrayLike) -> _Array2: ...
    def bias_torque(self, q: _ArrayLike, qdot: _ArrayLike) -> _Array1: ...
    def gravity_torque(self, q: _ArrayLike) -> _Array1: ...
    def jacobian(self, q: _ArrayLike) -> _Array2: ...
    def tool_position(self, q: _ArrayLike) -> _Array1: ...
    def tool_velocity(self, q: _ArrayLike, qdot: _ArrayLike) -> _Array1: ...
    def constraint(self, q: _ArrayLike) -> Optional[Tuple[float, _Array1]]: ...

@final
class Controller:
    """The controller of one trial on a real robot: eq. 2 (eq. 26) per tick."""

    def torque(self, t: float, q: _ArrayLike, qdot: _ArrayLike) -> _Array1: ...
    def torque_at_tick(self, tick: int, q: _ArrayLike, qdot: _ArrayLike) -> _Array1: ...
    def set_feedforward(
        self,
        feedforward: Union[_ArrayLike, _Path],
        force_correction_n: Optional[_ArrayLike] = None,
        *,
        force_feedforward: Optional[_ArrayLike] = None,  # deprecated: force_correction_n
    ) -> None: ...
    def set_limits(
        self,
        torque_nm: Optional[_ArrayLike] = None,
        feedforward_n: Optional[float] = None,
        tracking_error_m: Optional[float] = None,
    ) -> None: ...
    def reset(self) -> None: ...
    @property
    def stopped(self) -> bool: ...
    @property
    def dof(self) -> int: ...
    @property
    def samples(self) -> int: ...
    @property
    def dt(self) -> float: ...
    @property
    def period_s(self) -> float: ...

@final
class Learned:
    """The next trial's feedforward, and the logged trial's record and metrics."""

    @property
    def feedforward(self) -> _Array2: ...
    @property
    def force_correction_n(self) -> Optional[_Array1]: ...
    @property
    @deprecated("Learned.force_feedforward is deprecated: use Learned.force_correction_n")
    def force_feedforward(self) -> Optional[_Array1]: ...
    @property
    def trial(self) -> Trial: ...
    @property
    def metrics(self) -> Dict[str, Any]: ...
    def write(self, path: _Path) -> Path: ...
