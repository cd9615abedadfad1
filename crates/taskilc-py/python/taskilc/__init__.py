"""taskilc: iterative learning control of redundant robot arms in task space.

A robot arm with more joints than its task has coordinates learns, trial after trial, the
feedforward v_n that makes its endpoint trace a specified path (Arimoto, Sekimoto and
Kawamura), with no inverse kinematics and no cost function:

    u   = -C qdot - J(q)^T (k dx + zeta_1 sqrt(k) dxdot - v_n)      (eq. 2)
    v_n = v_{n-1} - Phi dxdot_{n-1}                                  (eq. 3)

The Rust core, from Python, numpy in and out:

>>> import taskilc
>>> exp = taskilc.Experiment.preset("lissajous").with_params({"learning.phi": 6.0})
>>> result = exp.run()
>>> result.trials[-1].x.shape        # (samples, 2): the endpoint's x and y in metres
(3001, 2)

Experiments are the command line's TOML files (Experiment.load, from_toml, from_dict,
preset), checked by the same rules: a refusal raises ExperimentError with the command line's
one-line message; a trial that blows up raises SimulationError (from Experiment.run with the
trials before it as its `result`). Experiment.learner() steps
the learning loop yourself; Experiment.robot gives H(q), h(q, qdot), J(q) and x(q);
taskilc.sweep runs a sweep file's cases on every core into a pandas table. On a real robot
(or a plant you simulate, MuJoCo say), Experiment.controller() gives the torque of each tick
and Experiment.learn() the next trial's feedforward from what was logged.
"""

from importlib.util import find_spec as _find_spec

from . import _native
from ._native import *  # noqa: F401,F403  (the names are the compiled module's __all__)
from ._sweep import sweep  # noqa: F811  (on clusters, with progress)
from ._certificate import Certificate
from ._errors import _show_in_notebooks
from ._figure import Figure
from ._progress import Interrupted

__all__ = list(_native.__all__)
__all__ += ["Certificate", "Figure", "Interrupted"]
if _find_spec("pandas") is not None:  # `from taskilc import *` must not need pandas
    __all__ += ["SweepResult"]
_show_in_notebooks()


def __getattr__(name: str):  # taskilc.SweepResult, a DataFrame: pandas imported when named
    if name == "SweepResult":
        from ._sweep import _result_class

        return _result_class()
    raise AttributeError(f"module 'taskilc' has no attribute {name!r}")
