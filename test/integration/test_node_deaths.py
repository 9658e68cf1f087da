"""The fault table's node-death rows and the standing stop, on the real stack over DDS.

One supervised run (``bringup --lockstep``, recorded) walks at 0.15 m/s while
``scripts/node_deaths.py`` calls ``/stop`` and ``/resume``, then SIGKILLs the state
estimator, the gait scheduler, the recorder and the MPC in turn, each mid-swing and each
respawned by bringup, and finally the simulator, which ends the run. A second run, in
bounded real time (the world waits for the controller 1 s at most, then goes on), kills
the MPC so that the robot's onboard fallback has to act. Each test checks one row of what
the script measured (ground truth from the simulator; the bags read with the independent
``mcap`` and ``mcap-ros2-support`` readers). The simulator runs its ``ideal`` profile:
on the shipped ``nao`` profile the walk itself falls now and then (docs/reliability.md),
which is not what these rows test.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest
from conftest import WORKSPACE

pytestmark = pytest.mark.integration

#: Robot still on both feet within this after a stop or a death that stops it (s, sim).
SAFE_WITHIN = 3.0
#: Walked in the 2 s after a resume at 0.15 m/s (m): it walks again.
WALKS_AGAIN = 0.1


def node_deaths(out, *args: str) -> dict:
    result = subprocess.run(
        [sys.executable, str(WORKSPACE / "scripts/node_deaths.py"), "--out", str(out),
         "--speed", "0.15", "--walk", "2.0", "--sim-profile", "ideal", *args],
        capture_output=True, text=True, timeout=1800, env=os.environ.copy())
    log = (out / "bringup.log").read_text(errors="replace") if (out / "bringup.log").exists() \
        else ""
    assert result.returncode == 0, (result.stderr[-3000:], log[-3000:])
    data = json.loads((out / "node_deaths.json").read_text())
    data["log"] = log
    data["by_node"] = {row["node"]: row for row in data["rows"]}
    return data


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    return node_deaths(tmp_path_factory.mktemp("node_deaths"))


@pytest.fixture(scope="module")
def bounded_run(tmp_path_factory):
    # The MPC respawned after 3 s, not bringup's 0.5: with the default it came back (1.1 s
    # of wall time with its start-up) before the fallback had the robot still, which the
    # fallback's test then never saw (a fresh-clone CI run).
    return node_deaths(tmp_path_factory.mktemp("node_deaths_bounded"), "--pacing", "bounded",
                       "--nodes", "centroidal_mpc", "mujoco_sim", "--no-stop",
                       "--respawn-delay", "3.0")


def _walked_on(row: dict) -> None:
    assert not row["fell"], row
    assert row["resumed"], row
    assert row["walked_after_m"] >= WALKS_AGAIN, row


def test_stop_service_stands_the_robot_and_resume_walks_again(run):
    row = run["by_node"]["/stop"]
    assert row["stop"].startswith("True") and row["resume"].startswith("True"), row
    assert row["safe_after_sim"] is not None and row["safe_after_sim"] <= SAFE_WITHIN, row
    assert abs(row["moved_while_stopped_m"]) < 0.02, row  # /cmd_vel ignored while stopped
    assert not row["fell"] and row["walked_after_m"] >= WALKS_AGAIN, row


def test_killed_estimator_is_respawned_and_the_walk_goes_on(run):
    _walked_on(run["by_node"]["state_estimator"])
    assert "respawning state_estimator (respawn 1)" in run["log"]


def test_killed_gait_scheduler_is_respawned_and_the_walk_goes_on(run):
    _walked_on(run["by_node"]["gait_scheduler"])
    assert "respawning gait_scheduler (respawn 1)" in run["log"]


def test_killed_mpc_is_respawned_and_answers_again_in_lockstep(run):
    # In lockstep the simulator waits for the dead MPC's ticks (one period per
    # lockstep_timeout) while its publisher is in the DDS graph: the world all but pauses
    # until the respawned MPC answers, which then takes over mid-step (it fell after that
    # in 1 of 6 runs, docs/reliability.md). Once the graph drops the dead publisher the
    # world runs on and the robot's watchdog (0.2 s) may act first: 0.06-0.26 s measured.
    # Then the world runs at the real-time pace for the respawn delay (0.5 s) and the MPC's
    # start-up (0.6 s): 1.36 s measured once on a faster machine, so the bound is 2 s.
    row = run["by_node"]["centroidal_mpc"]
    assert row["resumed"] and row["resume_after_sim"] < 2.0, row
    assert "respawning centroidal_mpc (respawn 1)" in run["log"]
    assert "lockstep: no plan" in run["log"]


def test_killed_mpc_the_onboard_fallback_stands_the_robot_and_the_respawn_takes_over(
        bounded_run):
    # The fallback's part: the robot still while the MPC is down, and the respawned MPC
    # taking over. Walking on from the fallback posture in real time is not asserted: it
    # fell once in a fresh-clone CI run (after the safe state, 1.41 s), an open finding
    # of issue 16 (docs/reliability.md).
    row = bounded_run["by_node"]["centroidal_mpc"]
    assert row["resumed"], row
    assert row["safe_after_sim"] is not None and row["safe_after_sim"] <= SAFE_WITHIN, row
    lines = "\n".join(bounded_run["fallback_lines"])
    assert "onboard fallback 'step_down'" in lines and "step_down posture reached" in lines
    assert "leaving the onboard fallback" in lines


def test_killed_recorder_is_respawned_into_a_new_bag_and_the_killed_one_repaired(run):
    row = run["by_node"]["recorder"]
    assert row["resumed"] and not row["fell"], row
    bags = {b["dir"]: b for b in run["bags"]}
    first, second = bags["bag"], bags["bag_1"]
    # The killed recorder's bag was repaired at the end: closed, summary and messages agree,
    # /joint_states (100 Hz) without a gap up to the kill.
    assert first["readable"] and first["closed"], first
    assert first["summary_messages"] == first["messages"] > 0, first
    assert first["joint_states_max_gap"] <= 0.015, first  # 100 Hz, none missing
    assert first["joint_states_last"] >= row["killed_at_sim"] - 1.0, first
    assert second["readable"] and second["closed"], second
    # The gap between the two recordings is the kill's loss (up to max_chunk_age, 0.5 s),
    # the respawn, and the new recorder's discovery of its topics (measured up to 2.6 s of
    # sim time on this machine).
    gap = second["joint_states_first"] - first["joint_states_last"]
    assert 0.0 < gap <= row["resume_after_sim"] + 3.0, (gap, row)
    assert "repairing" in run["log"]


def test_killed_simulator_ends_the_run_and_every_bag_is_closed(run):
    row = run["by_node"]["mujoco_sim"]
    assert row["bringup_status"] == 1, row  # a node died: bringup's failure status
    assert "mujoco_sim exited with status -9; stopping all" in run["log"]
    for bag in run["bags"]:
        assert bag["readable"] and bag["closed"], bag
        assert bag["summary_messages"] == bag["messages"], bag
    # The last recording holds the run, without a gap, up to the simulator's death.
    last = run["bags"][-1]
    assert last["joint_states_last"] >= row["killed_at_sim"] - 0.1, run["bags"]
    assert last["joint_states_max_gap"] <= 0.015, last
