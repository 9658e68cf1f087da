"""The swing sole's path before the foothold window (``mpc/swing_path.py``): its points,
the forward share of its weight, and the stage parameters the references fill with it."""

import numpy as np
import pytest
from schedules import bare_references

from nao_locomotion.gait.contact_schedule import ContactSchedule
from nao_locomotion.mpc.capture_growth import CaptureGrowth, GrowthMemory
from nao_locomotion.mpc.ocp import P_FOOT_W, P_FOOT_XY
from nao_locomotion.mpc.references import ReferenceState
from nao_locomotion.mpc.swing_path import forward_share, path_points, smoothstep

DT, NODES, SWING_NODES = 0.02, 26, 15  # a 0.3 s swing of the left sole, touchdown at node 15
WIDTH, WINDOW, SIDE_SPEED = 0.1, 0.6, 0.05


def test_smoothstep_ends_flat_at_zero_and_one():
    s = np.array([-0.5, 0.0, 0.25, 0.5, 0.75, 1.0, 1.5])
    assert smoothstep(s) == pytest.approx([0.0, 0.0, 0.15625, 0.5, 0.84375, 1.0, 1.0])
    slope = (smoothstep(np.array([1e-6, 1.0])) - smoothstep(np.array([0.0, 1.0 - 1e-6]))) / 1e-6
    assert np.abs(slope) == pytest.approx([0.0, 0.0], abs=1e-5)


def test_the_path_starts_at_the_anchor_and_ends_at_the_target():
    anchor, target = np.array([-0.1, 0.05]), np.array([0.14, 0.06])
    points = path_points(np.array([0.2, 0.6, 1.0]), anchor, target)
    assert points[0] == pytest.approx(anchor)
    assert points[-1] == pytest.approx(target)
    # Re-anchored at s0 = 0.2: the share at 0.6 is (b(0.6) - b(0.2)) / (1 - b(0.2)).
    share = (0.648 - 0.104) / (1 - 0.104)
    assert points[1] == pytest.approx(anchor + share * (target - anchor))


def test_until_lift_the_path_holds_the_anchor():
    anchor, target = np.array([-0.1, 0.05]), np.array([0.14, 0.05])
    points = path_points(np.array([0.0, 0.1, 0.2, 0.6, 1.0]), anchor, target, lift=0.2)
    assert points[:3] == pytest.approx(np.tile(anchor, (3, 1)))
    assert points[3] == pytest.approx(anchor + 0.5 * (target - anchor))  # halfway at 0.6
    assert points[4] == pytest.approx(target)


def test_the_forward_share_is_taken_in_the_heading_frame():
    straight = np.eye(2)
    assert forward_share(np.array([0.2, 0.0]), straight) == pytest.approx(1.0)
    assert forward_share(np.array([0.0, -0.1]), straight) == pytest.approx(0.0)
    assert forward_share(np.array([0.1, 0.1]), straight) == pytest.approx(np.sqrt(0.5))
    turned = np.array([[0.0, -1.0], [1.0, 0.0]])  # heading +90°: forward is world +y
    assert forward_share(np.array([0.0, 0.2]), turned) == pytest.approx(1.0)
    assert forward_share(np.array([1e-4, 0.0]), straight) == 0.0  # no travel, no direction


def swing_parameters(path_weight, command, progress0=0.0, quiet=None):
    """Stage parameters of a robot at rest, soles WIDTH apart, the left sole swinging from
    node 0 at ``progress0``, under ``command``; ``quiet``: with a push gate (hold 1 s,
    decay 1 s) whose last detected push was this long (s) ago."""
    contact = np.ones((NODES, 2))
    contact[:SWING_NODES, 0] = 0.0
    progress = np.zeros((NODES, 2))
    progress[:SWING_NODES, 0] = progress0 + (1 - progress0) * np.arange(SWING_NODES) / SWING_NODES
    schedule = ContactSchedule(0.0, DT, contact, np.zeros((NODES, 2)), progress)
    soles = (np.array([[0.0, WIDTH / 2, 0.0], [0.0, -WIDTH / 2, 0.0]]), np.zeros(2),
             np.tile([0.0, 0.0, 1.0], (2, 1)))
    growth = None if quiet is None else CaptureGrowth(0.0, 0.0, 10.0, 1.0, trigger=1.0,
                                                      onset=1.0, hold=1.0, decay=1.0)
    ref = bare_references(WIDTH, foothold_window=WINDOW, path_weight=path_weight,
                          path_side_speed=SIDE_SPEED, growth=growth)
    if quiet is not None:
        ref.state = ReferenceState(np.zeros(2), 0.0, 0.0, GrowthMemory(quiet=quiet))
    p = ref.stage_references(0.0, schedule, command, np.array([0.0, 0.0, 0.3]),
                             np.zeros(3), 0.0, soles)
    return p, progress[:, 0], ref.footholds[0, :2], soles[0][0, :2]


@pytest.mark.parametrize("command", [(0.3, 0.0, 0.0), (0.2, 0.02, 0.0)])
def test_a_forward_step_weighs_its_early_nodes_towards_the_path(command):
    p, progress, foothold, start = swing_parameters(0.7, command)
    early = np.flatnonzero((progress < WINDOW) & (np.arange(NODES) < SWING_NODES))
    late = np.flatnonzero((progress >= WINDOW) & (np.arange(NODES) < SWING_NODES))
    travel = foothold - start
    share = abs(travel[0]) / np.linalg.norm(travel)
    if command[1] == 0.0:
        assert share == pytest.approx(1.0)
    else:
        assert 0.9 < share < 1.0
    side = 1.0 - command[1] / SIDE_SPEED  # the weight fades with the sideways command
    assert p[early, P_FOOT_W.start] == pytest.approx(0.7 * share * side)
    expected = start + np.outer(smoothstep(progress[early]), travel)
    assert p[early, P_FOOT_XY.start:P_FOOT_XY.start + 2] == pytest.approx(expected)
    # From the window on and at touchdown: the foothold itself at full weight.
    for k in [*late, SWING_NODES]:
        assert p[k, P_FOOT_W.start] == 1.0
        assert p[k, P_FOOT_XY.start:P_FOOT_XY.start + 2] == pytest.approx(foothold)
    # The stance sole has no foothold weight.
    assert not p[:, P_FOOT_W.start + 1].any()


def test_a_swing_in_progress_is_anchored_where_the_sole_is():
    p, progress, foothold, start = swing_parameters(0.7, (0.3, 0.0, 0.0), progress0=0.3)
    first = p[0, P_FOOT_XY.start:P_FOOT_XY.start + 2]
    assert first == pytest.approx(start)  # node 0: the measured sole, not the lift-off
    early = np.flatnonzero(progress[:SWING_NODES] < WINDOW)
    shares = (p[early, P_FOOT_XY.start] - start[0]) / (foothold[0] - start[0])
    b = smoothstep(progress[early])
    assert shares == pytest.approx((b - b[0]) / (1 - b[0]))


def test_side_steps_and_path_weight_zero_leave_the_early_nodes_free():
    for weight, command in ((0.7, (0.0, 0.1, 0.0)), (0.7, (0.3, SIDE_SPEED, 0.0)),
                            (0.0, (0.3, 0.0, 0.0))):
        p, progress, _, _ = swing_parameters(weight, command)
        early = (progress < WINDOW) & (np.arange(NODES) < SWING_NODES)
        assert not p[early, P_FOOT_W.start].any(), (weight, command)
        assert p[SWING_NODES, P_FOOT_W.start] == 1.0


def test_while_a_push_is_caught_the_path_lets_go():
    command = (0.3, 0.0, 0.0)
    free, progress, _, _ = swing_parameters(0.7, command)
    early = (progress < WINDOW) & (np.arange(NODES) < SWING_NODES)
    for quiet, share in ((0.5, 0.0), (1.5, 0.5), (3.0, 1.0)):  # in the hold, decaying, after
        p, _, _, _ = swing_parameters(0.7, command, quiet=quiet)
        assert p[early, P_FOOT_W.start] == pytest.approx(share * free[early, P_FOOT_W.start])
