"""A node sets the niceness, or the real-time policy, of the thread that runs its
callbacks."""

import os
import threading

import pytest
import rclpy
from rclpy.node import Node

from nao_ros_common.process_priority import apply_nice_adjustment, apply_realtime_priority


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


def test_an_adjustment_adds_to_the_inherited_niceness_of_the_calling_thread_only(node):
    before = os.getpriority(os.PRIO_PROCESS, 0)
    result, after = in_thread(lambda: apply_nice_adjustment(node, 3))
    assert result == after == min(before + 3, 19)
    assert os.getpriority(os.PRIO_PROCESS, 0) == before
    # Past 19 the niceness stays at 19, as nice -n does.
    result, after = in_thread(lambda: apply_nice_adjustment(node, 39))
    assert result == after == 19


@pytest.mark.skipif(os.geteuid() != 0, reason="lowering niceness needs root here")
def test_a_negative_adjustment_is_applied_with_privileges(node):
    def lower():
        base = os.getpriority(os.PRIO_PROCESS, 0)
        return base, apply_nice_adjustment(node, -2)

    (base, lowered), after = in_thread(lower)
    assert lowered == after == base - 2


def test_priority_zero_leaves_the_normal_scheduler(node):
    (applied, policy), _ = in_thread(lambda: (apply_realtime_priority(node, 0),
                                              os.sched_getscheduler(0)))
    assert (applied, policy) == (False, os.SCHED_OTHER)


@pytest.mark.skipif(os.geteuid() != 0, reason="SCHED_FIFO needs root here")
def test_a_realtime_priority_puts_the_calling_thread_only_under_sched_fifo(node):
    def apply():
        applied = apply_realtime_priority(node, 7)
        return applied, os.sched_getscheduler(0), os.sched_getparam(0).sched_priority

    (applied, policy, priority), _ = in_thread(apply)
    assert (applied, policy, priority) == (True, os.SCHED_FIFO, 7)
    assert os.sched_getscheduler(0) == os.SCHED_OTHER
