"""Shared fixtures: the command-line tool the Python results are compared with, and the
repository's folders."""

import os
import pathlib
import subprocess

import pytest

REPO = pathlib.Path(__file__).resolve().parents[3]


def _binary() -> pathlib.Path:
    given = os.environ.get("TASKILC_BIN")
    if given:
        return pathlib.Path(given)
    path = REPO / "target" / "release" / "taskilc"
    if not path.exists():
        subprocess.run(
            ["cargo", "build", "--release", "-q", "-p", "taskilc-cli"], cwd=REPO, check=True
        )
    return path


@pytest.fixture(scope="session")
def repo() -> pathlib.Path:
    return REPO


@pytest.fixture(scope="session")
def cli():
    """Runs `taskilc ARGS...`; returns the completed process (text output)."""
    binary = _binary()

    def run(*args, check=True):
        done = subprocess.run(
            [str(binary), *map(str, args)], capture_output=True, text=True, cwd=REPO
        )
        if check and done.returncode != 0:
            raise AssertionError(f"taskilc {' '.join(map(str, args))}: {done.stderr}")
        return done

    return run
