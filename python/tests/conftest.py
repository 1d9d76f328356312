"""Shared fixtures: the repository (for its scenarios and models) and the
CLI binary the results are compared with (DRILLSIM_BIN, else `drillsim`
on PATH; .ci/run sets DRILLSIM_BIN, and a missing binary fails there)."""

from __future__ import annotations

import os
import shutil
import subprocess
from pathlib import Path
from typing import List

import pytest

REPO = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def repo() -> Path:
    return REPO


@pytest.fixture(scope="session")
def cli() -> str:
    exe = os.environ.get("DRILLSIM_BIN") or shutil.which("drillsim")
    if not exe:
        if os.environ.get("CI"):
            pytest.fail("DRILLSIM_BIN is not set and no drillsim on PATH")
        pytest.skip("no drillsim binary (set DRILLSIM_BIN)")
    return exe


def run_cli(cli: str, args: List[str], cwd: Path) -> "subprocess.CompletedProcess[str]":
    return subprocess.run(
        [cli, "--quiet", *args], cwd=cwd, capture_output=True, text=True, timeout=600
    )
