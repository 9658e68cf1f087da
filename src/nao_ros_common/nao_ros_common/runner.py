"""The one ``main()`` every node uses: init, spin, clean shutdown, clear start errors."""

from __future__ import annotations

import sys
from collections.abc import Callable

import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node

from nao_locomotion.parameters import ParameterError

#: Exit status of a node refused at start (bad parameters).
EXIT_BAD_PARAMETERS = 2


def run_node(factory: Callable[[], Node], args: list[str] | None = None) -> int:
    """Create the node from ``factory`` and spin it until Ctrl-C or shutdown.

    A :class:`ParameterError` raised while the node starts is logged as one clear
    message and ends the process with status 2.
    """
    rclpy.init(args=args if args is not None else sys.argv)
    node = None
    status = 0
    try:
        node = factory()
        executor = SingleThreadedExecutor()
        executor.add_node(node)
        executor.spin()
    except ParameterError as exc:
        rclpy.logging.get_logger("nao").fatal(f"refusing to start: {exc}")
        status = EXIT_BAD_PARAMETERS
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except Exception:
        # Ctrl-C shuts the context down under a callback that is publishing, or under a
        # node still starting: their "context is invalid" errors are the shutdown itself.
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
