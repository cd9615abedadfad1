"""Progress of long runs and sweeps, and what an interrupted one leaves.

A bar is tqdm's (its notebook bar in Jupyter, where ipywidgets are there to draw it; its
terminal bar elsewhere) where tqdm is installed, else one text line rewritten in place on
stderr. `progress=None` (the default of every call that takes it) shows one in an interactive
session (a Jupyter kernel, or a terminal) once the work has run for half a second, and none in
a script whose stderr is not a terminal or in a test; `True` always, `False` never.
"""

from __future__ import annotations

import importlib.util
import sys
import time
from typing import Any, Callable, Optional

#: how long work runs before an automatic bar appears (s)
DELAY_S = 0.5


class Interrupted(KeyboardInterrupt):
    """A run or sweep stopped by the kernel's interrupt button (or Ctrl-C): `result` holds
    what finished (a Result of the trials run, a sweep's table of the cases done), or None
    when nothing had. In a notebook the interrupted cell's exception is `sys.last_value`, so
    `sys.last_value.result` recovers it. A KeyboardInterrupt, so that scripts stop as they
    would."""

    def __init__(self, message: str, result: Any = None):
        super().__init__(message)
        self.result = result


def _in_notebook() -> bool:
    shell = sys.modules.get("IPython")
    if shell is None:
        return False
    try:
        ip = shell.get_ipython()  # type: ignore[attr-defined]
    except Exception:
        return False
    # a Jupyter kernel (JupyterLab, the Notebook, VS Code, Colab's shell too) runs IPKernelApp
    return ip is not None and (
        ip.__class__.__name__ == "ZMQInteractiveShell" or "IPKernelApp" in getattr(ip, "config", {})
    )


def _interactive() -> bool:
    if _in_notebook():
        return True
    try:
        return sys.stderr is not None and sys.stderr.isatty()
    except (AttributeError, ValueError):
        return False


class _Line:
    """The fallback bar: one line on stderr, rewritten with a carriage return (which Jupyter's
    output areas honour, as terminals do)."""

    def __init__(self, total: int, desc: str, unit: str):
        self.total, self.desc, self.unit = total, desc, unit
        self.started = time.monotonic()
        self.shown = 0.0

    def update_to(self, n: int, note: str = "") -> None:
        now = time.monotonic()
        if n < self.total and now - self.shown < 0.1:
            return
        self.shown = now
        elapsed = now - self.started
        eta = elapsed / n * (self.total - n) if n else float("nan")
        tail = f", about {eta:.0f} s left" if n and n < self.total else ""
        extra = f" · {note}" if note else ""
        sys.stderr.write(
            f"\r{self.desc}: {self.unit} {n}/{self.total} in {elapsed:.1f} s{tail}{extra}   "
        )
        sys.stderr.flush()

    def close(self) -> None:
        sys.stderr.write("\n")
        sys.stderr.flush()


class _Tqdm:
    def __init__(self, total: int, desc: str, unit: str):
        # tqdm's notebook bar is a widget: without ipywidgets it fails half-made (and its
        # destructor then prints a traceback into the cell), so the text bar stands in
        if _in_notebook() and importlib.util.find_spec("ipywidgets") is not None:
            from tqdm.notebook import tqdm

            self.bar = tqdm(total=total, desc=desc, unit=unit)
        else:
            from tqdm import tqdm as text_bar

            self.bar = text_bar(total=total, desc=desc, unit=unit, file=sys.stderr)

    def update_to(self, n: int, note: str = "") -> None:
        self.bar.update(n - self.bar.n)
        if note:
            self.bar.set_postfix_str(note, refresh=False)

    def close(self) -> None:
        self.bar.close()


def _have_tqdm() -> bool:
    try:
        import tqdm  # noqa: F401
    except ImportError:
        return False
    return True


class Progress:
    """The progress of `total` steps (trials, cases): `update(n, note)` says that n are done,
    `close()` ends it. With `progress=None` the bar appears only once DELAY_S has passed, so
    short work shows nothing. A callable given as `progress` is called as `progress(n, total)`
    instead of drawing anything."""

    def __init__(self, total: int, desc: str, unit: str, progress: Any = None):
        self.total, self.desc, self.unit = total, desc, unit
        self.started = time.monotonic()
        self.bar: Optional[Any] = None
        self.callback: Optional[Callable[[int, int], Any]] = None
        if callable(progress) and not isinstance(progress, bool):
            self.callback = progress
            self.mode = "callback"
        elif progress is None:
            self.mode = "auto" if _interactive() else "off"
        elif progress:
            self.mode = "on"
        else:
            self.mode = "off"
        if self.mode == "on":
            self._open()

    def _open(self) -> None:
        self.bar = (_Tqdm if _have_tqdm() else _Line)(self.total, self.desc, self.unit)

    def update(self, n: int, note: str = "") -> None:
        if self.callback is not None:
            self.callback(n, self.total)
            return
        if self.bar is None and self.mode == "auto" and n < self.total:
            if time.monotonic() - self.started >= DELAY_S:
                self._open()
        if self.bar is not None:
            self.bar.update_to(n, note)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
            self.bar = None


def bar(total: int, desc: str, unit: str, progress: Any = None) -> Progress:
    """The Progress of a call's `progress` argument (None, True, False, or a callable
    `f(done, total)`)."""
    return Progress(total, desc, unit, progress)
