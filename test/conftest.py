"""Shared fixtures: an isolated DDS domain per test run, and real node processes.

Integration tests talk real rclpy over Fast DDS on loopback. Every pytest run takes
its own ROS_DOMAIN_ID (from its pid) so concurrent runs on one machine never see each
other; node processes inherit it.
"""

from __future__ import annotations

import os
import pathlib
import signal
import subprocess
import time

import pytest

WORKSPACE = pathlib.Path(__file__).resolve().parent.parent
CONFIG_DIR = WORKSPACE / "config"


def _pick_domain_id() -> int:
    # Domain ids 1..100 map to distinct UDP port ranges; 0 is left to the user's shell.
    return 1 + os.getpid() % 100


os.environ["ROS_DOMAIN_ID"] = str(_pick_domain_id())
os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
os.environ.setdefault("MUJOCO_GL", "egl")


def executable(package: str, name: str) -> pathlib.Path:
    """Path of a node executable as `ros2 run` finds it."""
    path = WORKSPACE / "install" / package / "lib" / package / name
    if not path.exists():
        raise FileNotFoundError(f"{path} missing: build the workspace (make setup)")
    return path


class NodeProcess:
    """A node started as its own process; its output goes to a log file."""

    def __init__(self, package: str, name: str, args: list[str], log_dir: pathlib.Path,
                 env: dict[str, str] | None = None):
        self.name = name
        self.log_path = log_dir / f"{name}.log"
        self._log = open(self.log_path, "wb")  # noqa: SIM115 (closed in stop())
        self.proc = subprocess.Popen(
            [str(executable(package, name)), *args], stdout=self._log,
            stderr=subprocess.STDOUT, env={**os.environ, **(env or {})},
            start_new_session=True)

    def alive(self) -> bool:
        return self.proc.poll() is None

    def stop(self, sig: int = signal.SIGINT, timeout: float = 10.0) -> int:
        if self.alive():
            os.killpg(self.proc.pid, sig)
            try:
                self.proc.wait(timeout)
            except subprocess.TimeoutExpired:
                os.killpg(self.proc.pid, signal.SIGKILL)
                self.proc.wait()
        self._log.close()
        return self.proc.returncode

    def output(self) -> str:
        if not self._log.closed:
            self._log.flush()
        return self.log_path.read_text(errors="replace")


@pytest.hookimpl(wrapper=True, tryfirst=True)
def pytest_runtest_makereport(item, call):
    report = yield
    setattr(item, f"report_{report.when}", report)
    return report


@pytest.fixture
def start_node(tmp_path, request):
    """Factory fixture: ``start_node(package, executable, *ros_args)``; stopped at teardown.

    When the test failed, the tail of every node's log is printed (shown by pytest)."""
    started: list[NodeProcess] = []

    def start(package: str, name: str, *args: str, env: dict[str, str] | None = None
              ) -> NodeProcess:
        node = NodeProcess(package, name, list(args), tmp_path, env)
        started.append(node)
        return node

    yield start
    for node in reversed(started):
        node.stop()
    report = getattr(request.node, "report_call", None)
    if report is not None and report.failed:
        for node in started:
            tail = node.output().splitlines()[-40:]
            print(f"----- {node.name} (exit {node.proc.returncode}) -----", *tail, sep="\n")


def wait_for(predicate, timeout: float, period: float = 0.05) -> bool:
    """Poll ``predicate`` until it is true or ``timeout`` (wall seconds) passes."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return True
        time.sleep(period)
    return bool(predicate())
