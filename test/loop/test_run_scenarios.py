"""scripts/run_scenarios.py: a sweep in parallel processes gives the serial run's figures."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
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


def _children(pid: int) -> set[int]:
    tasks = Path(f"/proc/{pid}/task")
    return {int(c) for task in tasks.iterdir()
            for c in (task / "children").read_text().split()} if tasks.exists() else set()


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except FileNotFoundError:
        return False
    return state != "Z"


def test_killing_a_parallel_sweep_stops_its_workers():
    sweep = subprocess.Popen([sys.executable, str(SCRIPT), "stand_60s", "--seeds", "0", "1",
                              "--jobs", "2"], stdout=subprocess.DEVNULL,
                             stderr=subprocess.DEVNULL)
    workers: set[int] = set()
    try:
        deadline = time.monotonic() + 60.0
        while len(workers) < 2 and time.monotonic() < deadline:
            workers = {c for c in _children(sweep.pid)
                       if b"spawn_main" in Path(f"/proc/{c}/cmdline").read_bytes()}
            time.sleep(0.2)
        assert len(workers) == 2, "the sweep started no two workers"
        time.sleep(3.0)  # into their 60 s runs
        os.kill(sweep.pid, signal.SIGTERM)
        sweep.wait(10.0)
        deadline = time.monotonic() + 10.0
        while any(_alive(w) for w in workers) and time.monotonic() < deadline:
            time.sleep(0.1)
        assert not any(_alive(w) for w in workers), "workers kept running without the sweep"
    finally:
        sweep.kill()
        sweep.wait()
        for w in filter(_alive, workers):  # not to leave them behind when this fails
            os.kill(w, signal.SIGKILL)
