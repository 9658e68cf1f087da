"""A group of node processes started together, logged with prefixes, stopped together;
the ones given a back-off are restarted when they die (see :mod:`respawn_policy`)."""

from __future__ import annotations

import contextlib
import os
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field

from nao_bringup.respawn_policy import RespawnBackoff, RespawnParams


@dataclass
class ProcessSpec:
    """One process of the group: a display name and its command line."""

    name: str
    command: list[str]
    env: dict[str, str] = field(default_factory=dict)
    #: the spec of its n-th restart (n = 1, 2, ...), when it differs (a new bag directory)
    respawn_spec: Callable[[int], ProcessSpec] | None = None


class ManagedProcess:
    """A child process whose output is copied line by line with a ``[name]`` prefix."""

    def __init__(self, spec: ProcessSpec, out=None):
        self.spec = spec
        self._out = out or sys.stdout
        self.proc = subprocess.Popen(
            spec.command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
            env={**os.environ, **spec.env}, start_new_session=True)
        self._pump = threading.Thread(target=self._copy_output, daemon=True)
        self._pump.start()

    def _copy_output(self) -> None:
        prefix = f"[{self.spec.name}] "
        for raw in iter(self.proc.stdout.readline, b""):
            self._out.write(prefix + raw.decode(errors="replace"))
            self._out.flush()

    @property
    def returncode(self) -> int | None:
        return self.proc.poll()

    def signal(self, sig: int) -> None:
        if self.proc.poll() is None:
            with contextlib.suppress(ProcessLookupError):
                os.killpg(self.proc.pid, sig)

    def wait(self, timeout: float) -> bool:
        try:
            self.proc.wait(timeout)
        except subprocess.TimeoutExpired:
            return False
        self._pump.join(timeout=1.0)
        return True


class ProcessGroup:
    """Start processes in order; report the first that exits; stop the rest cleanly.

    Stopping sends SIGINT (nodes finalise, the recorder closes its bag), then SIGTERM
    and finally SIGKILL to whatever is still running after ``grace`` seconds each.
    ``respawn`` names the processes restarted when they die, with their back-off; the
    others' death is for :meth:`supervise` to report.
    """

    def __init__(self, specs: list[ProcessSpec], grace: float = 10.0, out=None,
                 respawn: dict[str, RespawnParams] | None = None):
        self._specs = specs
        self._grace = grace
        self._out = out or sys.stdout
        self.processes: list[ManagedProcess] = []
        self._backoff = {name: RespawnBackoff(p) for name, p in (respawn or {}).items()}
        #: restarts per name so far
        self.respawns: dict[str, int] = {name: 0 for name in self._backoff}

    def start(self, names: list[str] | None = None) -> None:
        """Start the specs named (all not yet started when None), in spec order."""
        started = {p.spec.name for p in self.processes}
        for spec in self._specs:
            if spec.name in started or (names is not None and spec.name not in names):
                continue
            self.processes.append(self._launch(spec))

    def _launch(self, spec: ProcessSpec) -> ManagedProcess:
        self._log(f"starting {spec.name}: {' '.join(spec.command)}")
        process = ManagedProcess(spec, self._out)
        if spec.name in self._backoff:
            self._backoff[spec.name].started(time.monotonic())
        return process

    def supervise(self, now: float | None = None) -> ManagedProcess | None:
        """Restart the dead processes that have a back-off once their delay is over (each
        death and restart logged); the first dead process without one, if any.
        ``now``: monotonic wall time (s)."""
        now = time.monotonic() if now is None else now
        for index, p in enumerate(self.processes):
            backoff = self._backoff.get(p.spec.name)
            if p.returncode is None:
                continue
            if backoff is None:
                return p
            if backoff.restart_at is None:
                restart = backoff.died(now)
                self._log(f"{p.spec.name} exited with status {p.returncode}; respawning "
                          f"in {restart - now:.1f} s")
            elif backoff.due(now):
                n = self.respawns[p.spec.name] = self.respawns[p.spec.name] + 1
                base = next(s for s in self._specs if s.name == p.spec.name)
                spec = base.respawn_spec(n) if base.respawn_spec else base
                self._log(f"respawning {p.spec.name} (respawn {n})")
                self.processes[index] = self._launch(spec)
        return None

    def first_exited(self) -> ManagedProcess | None:
        """The first process that has exited, if any."""
        for p in self.processes:
            if p.returncode is not None:
                return p
        return None

    def stop(self, order: list[str] | None = None) -> dict[str, int | None]:
        """Stop every process (in ``order`` of names first, then the rest, reversed)."""
        names = order or []
        ordered = [p for n in names for p in self.processes if p.spec.name == n]
        ordered += [p for p in reversed(self.processes) if p not in ordered]
        for p in ordered:
            for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGKILL):
                if p.returncode is not None:
                    break
                p.signal(sig)
                if p.wait(self._grace):
                    break
                self._log(f"{p.spec.name} still running after {signal.Signals(sig).name}")
        return {p.spec.name: p.returncode for p in self.processes}

    def _log(self, text: str) -> None:
        self._out.write(f"[bringup] {time.strftime('%H:%M:%S')} {text}\n")
        self._out.flush()
