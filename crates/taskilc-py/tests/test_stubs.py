"""The type stubs describe the compiled module: every class, method, property and signature
(mypy's stubtest against the installed module)."""

import subprocess
import sys

import pytest

pytest.importorskip("mypy")


def test_stubs_match_the_module(tmp_path):
    done = subprocess.run(
        [sys.executable, "-m", "mypy.stubtest", "taskilc._native", "--ignore-disjoint-bases"],
        capture_output=True, text=True, cwd=tmp_path,
    )
    assert done.returncode == 0, done.stdout + done.stderr
