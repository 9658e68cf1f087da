"""scripts/run_scenarios.py: a sweep in parallel processes gives the serial run's figures."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

SCRIPT = Path(__file__).resolve().parents[2] / "scripts" / "run_scenarios.py"


def _rows(*args: str) -> list[dict]:
    out = subprocess.run([sys.executable, str(SCRIPT), *args], check=True,
                         capture_output=True, text=True, timeout=300).stdout
    return [json.loads(line) for line in out.splitlines()]


def _figures(row: dict) -> dict:
    """A row without its wall-clock figures (solve times), which no run repeats."""
    return {k: v for k, v in row.items() if not k.startswith("solve_ms")}


def test_two_jobs_give_the_serial_figures_in_the_serial_order():
    sweep = ("walk_fwd_0.2", "--seeds", "0", "1", "--profile", "ideal", "nao",
             "--duration", "0.4")
    serial = _rows(*sweep, "--jobs", "1")
    parallel = _rows(*sweep, "--jobs", "2")
    assert [(r["profile"], r["seed"]) for r in serial] == [
        ("ideal", 0), ("ideal", 1), ("nao", 0), ("nao", 1)]
    assert [_figures(r) for r in parallel] == [_figures(r) for r in serial]
    # The runs differ from each other, so equal rows are not equal by construction.
    assert len({r["vel_rmse"] for r in serial}) == 4
