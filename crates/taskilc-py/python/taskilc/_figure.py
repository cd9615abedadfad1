"""`taskilc.Figure`: one of the figures `taskilc run` (or `taskilc sweep`, `taskilc certify`)
draws, as an object: shown inline as SVG in a notebook, kept with `save`."""

from __future__ import annotations

import os
import uuid
from typing import Any, Callable, Optional, Union


class Figure:
    """A figure: `name` (its file stem, "paths"), `svg` (its SVG text, fonts as outlines, so it
    looks the same everywhere). `save("p.svg")` writes the SVG; `save("p.png")` draws it as
    PNG (where the figure's maker can: a run's figures can). Shown inline in Jupyter."""

    def __init__(self, name: str, svg: str, png: Optional[Callable[[str], Any]] = None):
        self.name = name
        self.svg = svg
        self._png = png

    def _repr_svg_(self) -> str:
        return self.svg

    def __repr__(self) -> str:
        return f"<taskilc.Figure {self.name!r}: SVG of {len(self.svg)} bytes>"

    def save(self, path: Union[str, "os.PathLike[str]"]) -> str:
        """Writes the figure to `path`, by its extension: .svg (the SVG text) or .png; the
        file is written whole or not at all. Returns the path."""
        path = os.fspath(path)
        ext = os.path.splitext(path)[1].lower()
        if ext == ".png":
            if self._png is None:
                raise ValueError(f"{path}: figure {self.name!r} can be saved as .svg only")
            self._png(path)
            return path
        if ext != ".svg":
            raise ValueError(f"{path}: give a file ending in .svg or .png")
        write_atomically(path, self.svg.encode("utf-8"))
        return path


def write_atomically(path: str, data: bytes) -> None:
    """Writes `data` to `path` whole or not at all: into a new file beside it, then renamed
    over it (its permissions the umask's, as any new file's)."""
    folder, base = os.path.split(os.path.abspath(path))
    staged = os.path.join(folder, f".{base}.{os.getpid()}.{uuid.uuid4().hex[:8]}.part")
    try:
        with open(staged, "xb") as f:
            f.write(data)
        os.replace(staged, path)
    except BaseException:
        if os.path.exists(staged):
            os.unlink(staged)
        raise
