"""A node sets the niceness of the thread that runs its callbacks."""

import os
import threading

import pytest
import rclpy
from rclpy.node import Node

from nao_ros_common.process_priority import apply_niceness


@pytest.fixture
def node():
    context = rclpy.Context()
    rclpy.init(context=context)
    n = Node("priority_probe", context=context)
    yield n
    n.destroy_node()
    rclpy.shutdown(context=context)


def in_thread(function):
    """Run ``function`` in a thread of its own (niceness is per thread on Linux) and
    return (its result, that thread's niceness after it)."""
    out = {}

    def target():
        out["result"] = function()
        out["niceness"] = os.getpriority(os.PRIO_PROCESS, 0)

    thread = threading.Thread(target=target)
    thread.start()
    thread.join()
    return out["result"], out["niceness"]


def test_a_higher_niceness_is_set_on_the_calling_thread_only(node):
    before = os.getpriority(os.PRIO_PROCESS, 0)
    target = min(before + 3, 19)
    result, after = in_thread(lambda: apply_niceness(node, target))
    assert result == after == target
    assert os.getpriority(os.PRIO_PROCESS, 0) == before


@pytest.mark.skipif(os.geteuid() != 0, reason="lowering niceness needs root here")
def test_a_lower_niceness_is_set_with_privileges(node):
    def lower():
        base = os.getpriority(os.PRIO_PROCESS, 0)
        return base, apply_niceness(node, base - 2)

    (base, lowered), after = in_thread(lower)
    assert lowered == after == base - 2
