"""The linear inverted pendulum's push limits for the shipped gait (an upper bound).

Pushes of 0.1 s on NAO standing evenly on both soles, in four directions, caught with 0,
1, 2 or any number of steps (``nao_locomotion.gait.capturability``). The figures come
from the shipped parameters and model: the swing and double-support times of
``GaitParams``, the step reach of ``MpcConfig`` (``max_step_length`` ahead or behind; no
sideways step, see below), the sole corners, mass and standing CoM height of
``urdf/nao.urdf``. A step starts at the push's end and lands one swing later; later steps
follow every swing plus double support.

Sideways, the sole on the pushed side carries the whole weight by the time the capture
point leaves the soles (docs/walking.md, "Push recovery by stepping"), and the other
sole may not cross it, so the gait has no sideways step: the row "sideways, a step
out" is what a step of ``max_extra_width`` beyond the stance width would add.

Run: ``. scripts/ros_env.sh && python scripts/capture_limits.py`` (``--duration``,
``--swing``, ``--reach`` change the push and the gait).
"""

from __future__ import annotations

import argparse

import numpy as np
import pinocchio as pin

from nao_locomotion.gait.capturability import StepLimits, largest_push
from nao_locomotion.gait.gait_scheduler import GaitParams
from nao_locomotion.model import CORNER_FRAMES, SOLE_FRAMES, load_robot_model
from nao_locomotion.mpc.config import MpcConfig

STEPS = (0, 1, 2, 20)


def standing_figures() -> tuple[float, float, np.ndarray]:
    """Mass (kg), CoM height above the soles (m), and the left sole's reach (4,) (m):
    from the corners' centroid (where the MPC holds the standing CoM) to the front and
    the back edge, and from the sole origin to the outer and the inner edge."""
    robot = load_robot_model()
    model, data = robot.model, robot.model.createData()
    q = robot.nominal_configuration()
    com = pin.centerOfMass(model, data, q)
    pin.framesForwardKinematics(model, data, q)
    sole = data.oMf[model.getFrameId(SOLE_FRAMES[0])]
    corners = np.array([sole.actInv(data.oMf[model.getFrameId(f)].translation)
                        for f in CORNER_FRAMES[SOLE_FRAMES[0]]])
    centre = corners[:, 0].mean()
    reach = np.array([corners[:, 0].max() - centre, centre - corners[:, 0].min(),
                      corners[:, 1].max(), -corners[:, 1].min()])
    return pin.computeTotalMass(model), float(com[2] - sole.translation[2]), reach


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    gait, mpc = GaitParams(), MpcConfig()
    parser.add_argument("--duration", type=float, default=0.1, help="push duration (s)")
    parser.add_argument("--swing", type=float, default=gait.swing_duration,
                        help="swing duration (s)")
    parser.add_argument("--reach", type=float, default=mpc.max_step_length,
                        help="step reach ahead or behind (m)")
    args = parser.parse_args()
    mass, height, reach = standing_figures()
    step_time = args.swing + gait.double_support_duration
    # Pushed sideways the pushed side's sole is the stance; the CoM starts half the
    # stance width inside its ankle.
    half_width = 0.5 * mpc.stance_width
    rows = [("forward", reach[0], args.reach, 0.0), ("backward", reach[1], args.reach, 0.0),
            ("sideways", reach[2], 0.0, -half_width),
            ("sideways, a step out", reach[2], mpc.max_extra_width, -half_width)]
    print(f"mass {mass:.2f} kg, CoM height {height:.3f} m, push {args.duration} s, "
          f"swing {args.swing} s, step time {step_time:.2f} s, reach {args.reach} m")
    print("| push | " + " | ".join(f"{n} steps" if n < STEPS[-1] else "any steps"
                                     for n in STEPS) + " |")
    print("|---" * (len(STEPS) + 1) + "|")
    for name, cop, step, com_start in rows:
        limits = StepLimits(height, cop, step, args.swing, step_time)
        forces = [largest_push(limits, mass, args.duration, com_start, n) for n in STEPS]
        print(f"| {name} | " + " | ".join(f"{f:.1f} N" for f in forces) + " |")


if __name__ == "__main__":
    main()
