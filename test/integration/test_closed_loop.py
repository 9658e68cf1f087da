"""The closed loop over real nodes in sim-time lockstep: the MPC keeps NAO up and walking.

Simulator, estimator, gait scheduler and MPC run as separate processes over DDS; the
MPC sees only the estimate. Assertions are on MuJoCo ground truth.
"""

from __future__ import annotations

import math
import signal

import numpy as np
import pytest
from conftest import CONFIG_DIR, wait_for
from stack_harness import StackObserver, node_args, start_stack

from nao_locomotion.parameters import load_yaml

pytestmark = pytest.mark.integration

#: Wall-clock allowance per simulated second (lockstep runs at 0.1-0.4x real time on a
#: loaded 2-core machine), plus the MPC's start-up.
WALL_PER_SIM_SECOND = 25.0
STARTUP = 120.0


def _run_until(observer: StackObserver, t: float) -> float:
    """Run until ``t`` s of sim time after the MPC took control; the absolute sim time."""
    t0 = observer.wait_control(STARTUP)
    assert observer.wait_sim_time(t0 + t, WALL_PER_SIM_SECOND * (t + 1.0)), \
        f"sim time stuck at {observer.sim_time:.2f} s"
    return t0 + t


def _mpc_ticks(observer: StackObserver) -> int:
    with observer.lock:
        return sum(1 for _, d in observer.diagnostics if "solve_time_ms" in d)


@pytest.fixture
def observer_factory():
    made = []

    def make(profile=None):
        obs = StackObserver(profile)
        made.append(obs)
        return obs

    yield make
    for obs in made:
        obs.close()


def test_steps_in_place_without_falling(start_node, observer_factory):
    observer = observer_factory()
    start_stack(start_node, {"gait_scheduler": {"step_in_place": "true"}})
    t1 = _run_until(observer, 1.0)
    start = observer.position_at(t1)
    t5 = _run_until(observer, 5.0)
    end = observer.position_at(t5)
    assert not observer.fallen
    assert _mpc_ticks(observer) >= 5.0 / 0.02 * 0.95
    # Every plan says whether it missed its deadline, and the count adds them up.
    with observer.lock:
        plans = [d for _, d in observer.diagnostics if "solve_time_ms" in d]
    assert {d["late"] for d in plans} <= {"True", "False"}
    # Counted from the first plan the observer saw (a start-up tick may come before it).
    counted = int(plans[-1]["late_ticks"]) - int(plans[0]["late_ticks"])
    assert counted == sum(d["late"] == "True" for d in plans[1:])
    # Each sole really left the floor (FSRs read nothing) for several swings of 0.3 s.
    assert observer.unloaded_time("l", t1, t5) > 0.5
    assert observer.unloaded_time("r", t1, t5) > 0.5
    assert np.linalg.norm((end - start)[:2]) < 0.05
    assert abs(end[2] - start[2]) < 0.02


def test_walks_forward_at_least_60_percent_of_the_command(start_node, observer_factory):
    speed, t_start, walk = 0.2, 1.0, 5.0
    observer = observer_factory(lambda t: (speed if t >= t_start else 0.0, 0.0, 0.0))
    start_stack(start_node)
    t0 = observer.wait_control(STARTUP)
    # Measured from when the stack had the command (the gait scheduler's filtered command
    # left zero): on a loaded machine this test's own thread can publish it late in sim
    # time, and lockstep does not wait for it.
    assert wait_for(lambda: any(vx > 0.0 for _, vx in observer.filtered),
                    WALL_PER_SIM_SECOND * (t_start + 2.0), period=0.1), "no command arrived"
    with observer.lock:
        t_go = next(t for t, vx in observer.filtered if vx > 0.0)
    end = _run_until(observer, t_go - t0 + walk)
    assert not observer.fallen
    distance = observer.position_at(end)[0] - observer.position_at(t_go)[0]
    assert distance >= 0.6 * speed * walk, \
        f"walked {distance:.3f} m; the command arrived {t_go - t0 - t_start:.2f} s late"


def test_over_speed_is_clamped_then_stops_and_starts_again(start_node, observer_factory):
    # 1 m/s and a NaN burst: the gait clamps to its limit and refuses the NaN.
    def profile(t):
        if t < 1.0:
            return (0.0, 0.0, 0.0)
        if t < 1.5:
            return (math.nan, 0.0, 0.0)
        if t < 4.0:
            return (1.0, 0.0, 0.0)
        if t < 6.0:
            return (0.0, 0.0, 0.0)
        return (0.1, 0.0, 0.0)

    observer = observer_factory(profile)
    nodes = start_stack(start_node)
    t0 = _run_until(observer, 8.0) - 8.0
    assert not observer.fallen
    assert all(n.alive() for n in nodes.values())
    with observer.lock:
        filtered = np.array(observer.filtered)
    limit = load_yaml(CONFIG_DIR / "gait_scheduler.yaml", "gait_scheduler")["max_forward_speed"]
    assert filtered[:, 1].max() <= limit + 1e-9
    assert np.all(np.isfinite(filtered[:, 1]))
    stopped = observer.position_at(t0 + 5.5)[0]
    assert abs(observer.position_at(t0 + 6.0)[0] - stopped) < 0.02
    assert observer.position_at(t0 + 8.0)[0] - observer.position_at(t0 + 6.0)[0] > 0.05
    assert "refused" in nodes["gait_scheduler"].output()


def test_killed_mpc_leaves_the_robot_standing_and_a_restart_takes_over(
        start_node, observer_factory):
    observer = observer_factory()
    nodes = start_stack(start_node)
    killed_at = _run_until(observer, 1.5)
    nodes["centroidal_mpc"].stop(signal.SIGKILL)
    assert observer.wait_sim_time(killed_at + 2.0, WALL_PER_SIM_SECOND * 3.0)
    assert not observer.fallen
    assert "watchdog" in nodes["mujoco_sim"].output()
    ticks_before = _mpc_ticks(observer)
    start_node("nao_mpc_ros", "centroidal_mpc", *node_args("centroidal_mpc"))
    assert wait_for(lambda: _mpc_ticks(observer) > ticks_before + 50, STARTUP + 60.0)
    assert observer.wait_sim_time(observer.sim_time + 1.0, WALL_PER_SIM_SECOND * 2.0)
    assert not observer.fallen
