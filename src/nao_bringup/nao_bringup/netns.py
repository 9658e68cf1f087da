"""Network namespaces joined by a veth pair: two "hosts" on one Linux machine (root only).

:class:`Hosts` creates each namespace with its loopback up, joins pairs of them by a veth
link on a /24 and removes everything on :meth:`Hosts.close` (deleting a namespace
deletes its end of a veth, and the peer end with it). Processes run in a namespace
through ``ip netns exec``, each in its own process group so a stop reaches its children;
:meth:`Hosts.close` stops those still running (SIGINT, then SIGKILL after a grace time)
before the namespaces go.

Used by ``two_hosts`` (robot and offboard) and by the exposure test (a third, outside
host).
"""

from __future__ import annotations

import contextlib
import os
import shutil
import signal
import subprocess
import time
from dataclasses import dataclass

#: Seconds a process gets to exit after SIGINT before SIGKILL.
STOP_GRACE = 10.0


class NetnsUnavailableError(RuntimeError):
    """Network namespaces cannot be made here (not root, no ``ip``, or the kernel refuses)."""


def ip(*args: str, check: bool = True) -> subprocess.CompletedProcess:
    return subprocess.run(["ip", *args], check=check, capture_output=True, text=True)


def netns_unavailable_reason() -> str:
    """Why namespaces cannot be made here, or "" when they can (a probe namespace)."""
    if os.geteuid() != 0:
        return "network namespaces need root"
    if shutil.which("ip") is None:
        return "the ip command (iproute2) is missing"
    probe = f"nao-probe-{os.getpid()}"
    made = ip("netns", "add", probe, check=False)
    if made.returncode != 0:
        return f"ip netns add failed: {made.stderr.strip()}"
    ip("netns", "del", probe, check=False)
    return ""


def existing_namespaces() -> set[str]:
    out = ip("netns", "list", check=False).stdout
    return {line.split()[0] for line in out.splitlines() if line.strip()}


@dataclass(frozen=True)
class Link:
    """A veth pair: ``a`` end in namespace ``ns_a`` with ``addr_a``, ``b`` likewise (/24)."""

    ns_a: str
    dev_a: str
    addr_a: str
    ns_b: str
    dev_b: str
    addr_b: str


class Hosts:
    """Namespaces ``names`` (created now; refused if one exists) and their links."""

    def __init__(self, names: list[str]):
        reason = netns_unavailable_reason()
        if reason:
            raise NetnsUnavailableError(reason)
        taken = set(names) & existing_namespaces()
        if taken:
            raise NetnsUnavailableError(f"network namespaces {sorted(taken)} exist already "
                                   "(another run, or left over: ip netns del NAME)")
        self.names: list[str] = []
        self.links: list[Link] = []
        self.processes: list[subprocess.Popen] = []
        try:
            for name in names:
                ip("netns", "add", name)
                self.names.append(name)
                self.run(name, ["ip", "link", "set", "lo", "up"])
        except BaseException:
            self.close()
            raise

    def run(self, ns: str, argv: list[str]) -> subprocess.CompletedProcess:
        """Run a short command in ``ns`` and wait for it (raises on failure)."""
        return subprocess.run(["ip", "netns", "exec", ns, *argv], check=True,
                              capture_output=True, text=True)

    def connect(self, link: Link) -> Link:
        """Create the veth pair of ``link`` and bring both ends up."""
        ip("link", "add", link.dev_a, "netns", link.ns_a, "type", "veth",
           "peer", "name", link.dev_b, "netns", link.ns_b)
        self.links.append(link)
        for ns, dev, addr in ((link.ns_a, link.dev_a, link.addr_a),
                              (link.ns_b, link.dev_b, link.addr_b)):
            self.run(ns, ["ip", "addr", "add", f"{addr}/24", "dev", dev])
            self.run(ns, ["ip", "link", "set", dev, "up"])
        return link

    def set_link(self, link: Link, up: bool) -> None:
        """Bring the ``a`` end of ``link`` up or down (the peer loses its carrier too)."""
        self.run(link.ns_a, ["ip", "link", "set", link.dev_a, "up" if up else "down"])

    def popen(self, ns: str, argv: list[str], env: dict[str, str], private_shm: bool = False,
              **kwargs) -> subprocess.Popen:
        """Start ``argv`` in ``ns`` with ``env`` (the whole environment), in its own
        process group; :meth:`close` stops it if it still runs. ``private_shm``: in a
        mount namespace of its own with an empty ``/dev/shm``, as on another machine
        (Fast DDS's shared-memory transport then cannot reach past the namespace)."""
        if private_shm:
            argv = ["unshare", "--mount", "--propagation", "private", "sh", "-c",
                    'mount -t tmpfs -o size=256m tmpfs /dev/shm && exec "$@"', "sh", *argv]
        proc = subprocess.Popen(["ip", "netns", "exec", ns, *argv], env=env,
                                start_new_session=True, **kwargs)
        self.processes.append(proc)
        return proc

    def stop(self, procs: list[subprocess.Popen], grace: float = STOP_GRACE) -> list[int]:
        """SIGINT to each process group together, SIGKILL to those still running after
        ``grace`` s; their exit statuses."""
        for sig in (signal.SIGINT, signal.SIGKILL):
            for proc in procs:
                if proc.poll() is None:
                    with contextlib.suppress(ProcessLookupError):
                        os.killpg(proc.pid, sig)
            end = time.monotonic() + grace
            for proc in procs:
                with contextlib.suppress(subprocess.TimeoutExpired):
                    proc.wait(max(0.0, end - time.monotonic()))
        return [proc.wait() for proc in procs]

    def close(self) -> None:
        """Stop every process still running, kill whatever else runs in the namespaces
        (``ip netns pids``: grandchildren, orphans), delete the namespaces."""
        self.stop(list(reversed(self.processes)))
        self.processes.clear()
        for name in reversed(self.names):
            for pid in ip("netns", "pids", name, check=False).stdout.split():
                with contextlib.suppress(ProcessLookupError, ValueError):
                    os.kill(int(pid), signal.SIGKILL)
            # A namespace whose last processes are still exiting can refuse for a moment.
            for _ in range(50):
                if ip("netns", "del", name, check=False).returncode == 0 \
                        or name not in existing_namespaces():
                    break
                time.sleep(0.1)
        self.names.clear()
        self.links.clear()

    def __enter__(self) -> Hosts:
        return self

    def __exit__(self, *_exc) -> None:
        self.close()
