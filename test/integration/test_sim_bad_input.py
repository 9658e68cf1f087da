"""Bad input rows of the fault table on the simulator: plans stamped far in the future or
the past, an external wrench of 1e6 N. Each is refused with a rate-limited warning and
the simulator keeps running; a far-future plan does not block the valid plans after it.
NaN and unknown-joint plans, NaN sole wrenches and wrong-frame pushes are in
test_sim_node.py.
"""

from __future__ import annotations

import time

import pytest
from conftest import wait_for
from geometry_msgs.msg import WrenchStamped
from test_sim_node import Controller, standing_plan, start_sim

from nao_ros_common.conversions import seconds_to_stamp

pytestmark = pytest.mark.integration


@pytest.fixture
def controller():
    c = Controller(answer_ticks=False)
    yield c
    c.close()


def test_plans_stamped_far_away_and_huge_pushes_are_refused(start_node, controller):
    sim = start_sim(start_node, "pacing:=realtime", "command_timeout:=0.5")
    assert wait_for(lambda: controller.sim_time() > 0.5, 30.0), sim.output()
    assert wait_for(lambda: controller.plan_pub.get_subscription_count() > 0
                    and controller.push_pub.get_subscription_count() > 0, 10.0)
    now = controller.sim_time()
    controller.plan_pub.publish(standing_plan(seconds_to_stamp(now + 1e6)))
    assert wait_for(lambda: "plan refused: stamped" in sim.output(), 10.0), sim.output()
    # The valid plans after it are taken: the watchdog never trips.
    for _ in range(30):
        controller.plan_pub.publish(standing_plan(seconds_to_stamp(controller.sim_time())))
        time.sleep(0.05)
    assert "older than the current one" not in sim.output()
    assert "watchdog" not in sim.output(), sim.output()
    time.sleep(2.1)  # rclpy's throttle: one line per call site per 2 s
    controller.plan_pub.publish(standing_plan(seconds_to_stamp(0.0)))
    assert wait_for(lambda: "s before the clock" in sim.output(), 10.0), sim.output()
    push = WrenchStamped()
    push.header.frame_id = "world"
    push.wrench.force.x = 1e6
    for _ in range(20):
        controller.push_pub.publish(push)
        time.sleep(0.01)
    assert wait_for(lambda: "external wrench refused: |force| 1e+06 N" in sim.output(), 10.0), \
        sim.output()
    assert sim.output().count("external wrench refused") <= 2
    t = controller.sim_time()
    assert wait_for(lambda: controller.sim_time() > t + 0.5, 10.0)
    assert sim.alive()
    assert [m.data for m in controller.messages("/sim/fallen")] == [False]
