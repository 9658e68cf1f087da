"""bringup's process supervision with real child processes."""

import io
import signal
import sys
import time

from nao_bringup.process_group import ProcessGroup, ProcessSpec
from nao_bringup.respawn_policy import RespawnParams

# A child that prints, then waits for SIGINT and reports it before exiting 0.
WAITER = """
import signal, sys, time
def stop(*_):
    print("got SIGINT", flush=True)
    sys.exit(0)
signal.signal(signal.SIGINT, stop)
print("ready", flush=True)
while True:
    time.sleep(0.05)
"""


def _wait_until(predicate, timeout=10.0):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline and not predicate():
        time.sleep(0.02)
    return predicate()


def test_output_is_prefixed_and_sigint_stops_cleanly():
    out = io.StringIO()
    group = ProcessGroup([ProcessSpec("a", [sys.executable, "-c", WAITER]),
                          ProcessSpec("b", [sys.executable, "-c", WAITER])], out=out)
    group.start()
    assert _wait_until(lambda: "[a] ready" in out.getvalue() and "[b] ready" in out.getvalue())
    codes = group.stop(["b"])
    assert codes == {"a": 0, "b": 0}
    text = out.getvalue()
    assert "[a] ready" in text and "[b] ready" in text
    assert text.index("[b] got SIGINT") < text.index("[a] got SIGINT")


def test_a_dying_process_is_reported_and_the_rest_are_stopped():
    out = io.StringIO()
    group = ProcessGroup([ProcessSpec("waiter", [sys.executable, "-c", WAITER]),
                          ProcessSpec("crash", [sys.executable, "-c", "raise SystemExit(3)"])],
                         out=out)
    group.start()
    assert _wait_until(lambda: "[waiter] ready" in out.getvalue())
    assert _wait_until(lambda: group.first_exited() is not None)
    assert group.first_exited().spec.name == "crash"
    codes = group.stop()
    assert codes["crash"] == 3 and codes["waiter"] == 0


def test_a_process_ignoring_sigint_is_escalated():
    ignore = "import signal, time\nsignal.signal(signal.SIGINT, signal.SIG_IGN)\n" \
             "print('up', flush=True)\ntime.sleep(60)"
    out = io.StringIO()
    group = ProcessGroup([ProcessSpec("stubborn", [sys.executable, "-c", ignore])],
                         grace=0.5, out=out)
    group.start()
    assert _wait_until(lambda: "[stubborn] up" in out.getvalue())
    codes = group.stop()
    assert codes["stubborn"] == -signal.SIGTERM
    assert "still running after SIGINT" in out.getvalue()


def test_a_respawned_process_is_restarted_after_its_back_off_and_the_others_end_the_run():
    # "crash" dies at once every time: restarts 0.2 s, then 0.4 s after each death.
    out = io.StringIO()
    marker = [sys.executable, "-c", "print('life', flush=True); raise SystemExit(3)"]
    group = ProcessGroup([ProcessSpec("waiter", [sys.executable, "-c", WAITER]),
                          ProcessSpec("crash", marker),
                          ProcessSpec("fatal", [sys.executable, "-c", "import time\n"
                                               "time.sleep(4.0)"])],
                         out=out, respawn={"crash": RespawnParams(0.2, 0.4, 10.0),
                                           "waiter": RespawnParams()})
    group.start()
    started = time.monotonic()
    dead = None
    while dead is None and time.monotonic() - started < 20.0:
        dead = group.supervise()
        time.sleep(0.01)
    elapsed = time.monotonic() - started
    codes = group.stop()
    text = out.getvalue()
    assert dead is not None and dead.spec.name == "fatal"
    # In 4 s: deaths at ~0, 0.2, 0.6, 1.0, ... plus each start-up (0.05-0.5 s): 3 to 11.
    assert 3 <= group.respawns["crash"] <= 11, text
    assert text.count("[crash] life") in (group.respawns["crash"], group.respawns["crash"] + 1)
    assert "crash exited with status 3; respawning in 0.2 s" in text
    assert "crash exited with status 3; respawning in 0.4 s" in text
    assert group.respawns["waiter"] == 0 and codes["waiter"] == 0
    assert 3.9 <= elapsed <= 12.0
