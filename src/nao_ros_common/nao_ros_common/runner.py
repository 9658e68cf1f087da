"""The one ``main()`` every node uses: init, spin, clean shutdown, clear start errors.

Nodes spin on rclpy's C++ ``EventsExecutor`` (``rclpy.experimental``): per message it
costs about a quarter of the ``SingleThreadedExecutor``'s Python wait-set loop (98 µs
against 375 µs per JointState on this machine), which is what lets the whole stack run
in real time on two cores. Two of its rough edges are handled here:

* On SIGINT/SIGTERM rclpy's own handler shuts the context down under the executor, whose
  ``spin()`` then busy-loops and never returns. The runner installs rclpy without signal
  handlers, catches the signals itself (``signal.set_wakeup_fd``: the C-level handler
  writes the signal number to a pipe even while the main thread is inside C++), and a
  watcher thread completes a stop future.
* The executor only returns from ``spin_until_future_complete`` at a timeout or when
  it next wakes, so it is re-entered every ``SPIN_SLICE`` seconds to look at that future.

``NAO_ROS_EXECUTOR=single`` selects the ``SingleThreadedExecutor`` instead (debugging).
``NAO_ROS_PROFILE=DIR`` profiles the spinning thread with ``cProfile`` and writes
``DIR/<node>.prof`` at exit (``python -m pstats``): where a node's CPU goes.
"""

from __future__ import annotations

import cProfile
import gc
import os
import signal
import sys
import threading
from collections.abc import Callable

import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions
from rclpy.task import Future

from nao_locomotion.parameters import ParameterError
from nao_ros_common.discovery import localhost_by_default

#: Exit status of a node refused at start (bad parameters).
EXIT_BAD_PARAMETERS = 2
#: Longest the runner takes to notice a stop request (s, wall).
SPIN_SLICE = 0.2
STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)


def make_executor():
    """The executor nodes spin on (see the module docstring)."""
    if os.environ.get("NAO_ROS_EXECUTOR", "events") == "single":
        return SingleThreadedExecutor()
    from rclpy.experimental.events_executor import EventsExecutor

    return EventsExecutor()


class StopRequest:
    """A future completed by SIGINT/SIGTERM, whatever the main thread is doing."""

    def __init__(self):
        self.future = Future()
        self._read, write = os.pipe()
        os.set_blocking(write, False)
        self._previous = {s: signal.signal(s, lambda *_: None) for s in STOP_SIGNALS}
        self._previous_fd = signal.set_wakeup_fd(write)
        threading.Thread(target=self._watch, name="stop-request", daemon=True).start()

    def _watch(self) -> None:
        number = os.read(self._read, 1)
        if not self.future.done():
            self.future.set_result(number[0] if number else None)

    def restore(self) -> None:
        signal.set_wakeup_fd(self._previous_fd)
        for sig, handler in self._previous.items():
            signal.signal(sig, handler)


def spin(node: Node) -> None:
    """Spin ``node`` until SIGINT/SIGTERM or the context shuts down (profiled if
    ``NAO_ROS_PROFILE`` names a directory)."""
    directory = os.environ.get("NAO_ROS_PROFILE")
    if not directory:
        _spin(node)
        return
    profile = cProfile.Profile()
    profile.enable()
    try:
        _spin(node)
    finally:
        profile.disable()
        os.makedirs(directory, exist_ok=True)
        profile.dump_stats(os.path.join(directory, f"{node.get_name()}.prof"))


def _spin(node: Node) -> None:
    executor = make_executor()
    executor.add_node(node)
    stop = StopRequest()
    try:
        while rclpy.ok() and not stop.future.done():
            executor.spin_until_future_complete(stop.future, timeout_sec=SPIN_SLICE)
    finally:
        stop.restore()
        executor.remove_node(node)
        executor.shutdown()


def run_node(factory: Callable[[], Node], args: list[str] | None = None) -> int:
    """Create the node from ``factory`` and spin it until Ctrl-C or shutdown.

    Discovery stays on this machine unless the environment says otherwise
    (:func:`~nao_ros_common.discovery.localhost_by_default`). A :class:`ParameterError`
    raised while the node starts is logged as one clear message and ends the process with
    status 2.
    """
    localhost_by_default()
    rclpy.init(args=args if args is not None else sys.argv,
               signal_handler_options=SignalHandlerOptions.NO)
    node = None
    status = 0
    try:
        node = factory()
        # What start-up built (models, solvers, compiled functions) lives until the end:
        # move it out of the cyclic collector's generations, so its passes stay short
        # while the node has a deadline.
        gc.collect()
        gc.freeze()
        spin(node)
    except ParameterError as exc:
        rclpy.logging.get_logger("nao").fatal(f"refusing to start: {exc}")
        status = EXIT_BAD_PARAMETERS
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except Exception:
        # A stop request shuts the context down under a callback that is publishing, or
        # under a node still starting: their "context is invalid" errors are the shutdown.
        if rclpy.ok():
            raise
    finally:
        if node is not None:
            close = getattr(node, "close", None)
            if close is not None:
                close()
            node.destroy_node()
        rclpy.try_shutdown()
    return status
