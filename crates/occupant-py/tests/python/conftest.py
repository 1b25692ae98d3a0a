"""Shared fixtures: the repository and the `occupant` binary the Rust driver
(crates/occupant-py/tests/python_package.rs) points to with OCCUPANT_REPO and
OCCUPANT_BIN; the command line's results are what the package must equal."""

import csv
import json
import os
import subprocess
from pathlib import Path

import pytest

REPO = Path(os.environ.get("OCCUPANT_REPO", Path(__file__).resolve().parents[4]))
SCENARIOS = REPO / "crates/occupant-runtime/scenarios"


@pytest.fixture(scope="session")
def occupant_bin() -> str:
    b = os.environ.get("OCCUPANT_BIN")
    if not b:
        pytest.skip("OCCUPANT_BIN is not set (run through `cargo test -p occupant-py`)")
    return b


def cli(bin_: str, *args: str) -> str:
    run = subprocess.run([bin_, *map(str, args)], capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    return run.stdout


def history(path: Path) -> tuple[list[str], list[list[float]]]:
    """history.csv as (header, columns of floats)."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    return header, [[float(r[i]) for r in body] for i in range(len(header))]


def summary(path: Path) -> dict:
    return json.loads(path.read_text())
