"""How the module's exceptions read in a notebook: IPython shows an exception with a
`_render_traceback_` method by what it returns, so a refusal (ExperimentError) or a trial that
blew up (SimulationError) reads as the command line's one line, with the line of the caller's
code that made the call, rather than as a traceback through the module."""

from __future__ import annotations

import os
import traceback
from typing import List

_HERE = os.path.dirname(os.path.abspath(__file__))


def _render(self: BaseException) -> List[str]:
    lines = [f"{type(self).__name__}: {self}"]
    frames = [
        f for f in traceback.extract_tb(self.__traceback__)
        if not os.path.abspath(f.filename).startswith(_HERE)
    ]
    if frames:
        f = frames[-1]
        where = f"  raised at {f.filename}, line {f.lineno}"
        lines.append(where + (f": {f.line.strip()}" if f.line else ""))
    return lines


def _show_in_notebooks() -> None:
    from . import _native

    for name in ("ExperimentError", "SimulationError", "ControlError"):
        setattr(getattr(_native, name), "_render_traceback_", _render)
