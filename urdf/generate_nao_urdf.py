"""Write ``urdf/nao.urdf``: the project's NAO H25 V5 model with primitive geometry.

Inertial figures, joint placements, axes and limits are the published NAO V5 figures
(collected in ``shared/reference``); geometry is primitive (boxes, capsules, spheres)
so the model has no mesh dependency. Units: metres, kilograms, radians, N·m, rad/s.

Run ``python urdf/generate_nao_urdf.py`` to regenerate; ``test_model.py`` checks the
committed file is what this script writes.
"""

from __future__ import annotations

import math
import pathlib
from dataclasses import dataclass, field

S2 = math.sqrt(0.5)

# Sole outline relative to the sole frame (m): NAO's sole is 160 x 89 mm.
SOLE_FRONT, SOLE_BACK, SOLE_INNER, SOLE_OUTER = 0.110, 0.050, 0.0388, 0.0500
# Documented ankle-to-sole distance (m).
FOOT_HEIGHT = 0.04519
# FSR z in the ankle frame (m), as the reference places them.
FSR_Z = -0.04511
FOOT_BOX_HEIGHT = 0.02


@dataclass
class Inertial:
    mass: float
    com: tuple[float, float, float]
    inertia: tuple[float, float, float, float, float, float]  # ixx ixy ixz iyy iyz izz


@dataclass
class Link:
    name: str
    inertial: Inertial | None = None
    geometry: list[str] = field(default_factory=list)  # URDF <geometry> + <origin> bodies


@dataclass
class Joint:
    name: str
    kind: str
    parent: str
    child: str
    xyz: tuple[float, float, float]
    axis: tuple[float, float, float] | None = None
    limit: tuple[float, float, float, float] | None = None  # lower upper effort velocity
    mimic: str | None = None


def box(size, xyz=(0.0, 0.0, 0.0)):
    return (f'<origin xyz="{_v(xyz)}" rpy="0 0 0"/>',
            f'<box size="{_v(size)}"/>')


def capsule_z(length, radius, z_top=0.0):
    """A vertical cylinder of ``length`` hanging down from ``z_top`` (URDF has no capsule)."""
    return (f'<origin xyz="0 0 {z_top - length / 2:.6g}" rpy="0 0 0"/>',
            f'<cylinder length="{length:.6g}" radius="{radius:.6g}"/>')


def capsule_x(length, radius, x0=0.0):
    return (f'<origin xyz="{x0 + length / 2:.6g} 0 0" rpy="0 {math.pi / 2:.9f} 0"/>',
            f'<cylinder length="{length:.6g}" radius="{radius:.6g}"/>')


def sphere(radius, xyz=(0.0, 0.0, 0.0)):
    return (f'<origin xyz="{_v(xyz)}" rpy="0 0 0"/>', f'<sphere radius="{radius:.6g}"/>')


def _v(values):
    return " ".join(f"{v:.9g}" for v in values)


def build() -> tuple[list[Link], list[Joint]]:
    links = [
        Link("torso", Inertial(1.04956, (-0.00413, 0.0, 0.04342),
                               (0.00308361, 1.43116e-05, -3.30211e-05, 0.0028835,
                                -2.70793e-05, 0.0015924)),
             [box((0.085, 0.12, 0.13), (-0.01, 0.0, 0.045))]),
        Link("Neck", Inertial(0.07842, (-1e-05, 0.0, -0.02742),
                              (1.60324e-05, 1.57e-09, 3.16276e-09, 1.70394e-05,
                               -5.295e-08, 5.53372e-06))),
        Link("Head", Inertial(0.60533, (-0.00112, 0.0, 0.05258),
                              (0.000957766, 8.78814e-06, 5.33702e-06, 0.000816836,
                               -2.99579e-05, 0.000984976)),
             [sphere(0.058, (0.0, 0.0, 0.055))]),
        Link("imu_link"),
    ]
    joints = [
        Joint("HeadYaw", "revolute", "torso", "Neck", (0, 0, 0.1265), (0, 0, 1),
              (-2.08567, 2.08567, 1.547, 8.26797)),
        Joint("HeadPitch", "revolute", "Neck", "Head", (0, 0, 0), (0, 1, 0),
              (-0.671952, 0.514872, 1.532, 7.19407)),
        Joint("imu_joint", "fixed", "torso", "imu_link", (-0.008, 0.00606, 0.027)),
    ]
    for side in ("L", "R"):
        _leg(side, links, joints)
        _arm(side, links, joints)
    return links, joints


def _mirror(side, v):
    """Mirror a left-side y value for the right side."""
    return v if side == "L" else -v


def _leg(side, links, joints):
    s = side
    lo = s.lower()
    def m(x, y, z):
        return (x, _mirror(side, y), z)

    # Right-side inertia products ixy, iyz change sign under the y mirror.
    def inert(mass, com, i):
        ixx, ixy, ixz, iyy, iyz, izz = i
        if side == "R":
            ixy, iyz = -ixy, -iyz
        return Inertial(mass, m(*com), (ixx, ixy, ixz, iyy, iyz, izz))

    links += [
        Link(f"{s}Pelvis", inert(0.06981, (-0.00781, -0.01114, 0.02661),
                                  (2.3407e-05, 1.07922e-06, -1.76003e-06, 4.76355e-05,
                                   2.76058e-06, 4.97021e-05))),
        Link(f"{s}Hip", inert(0.14053, (-0.01549, 0.00029, -0.00515),
                               (2.38445e-05, -6.53605e-07, 7.12893e-06, 6.08246e-05,
                                -2.14072e-07, 5.43691e-05))),
        Link(f"{s}Thigh", inert(0.38968, (0.00138, 0.00221, -0.05373),
                                 (0.000509844, 2.11296e-06, 5.64129e-05, 0.000465358,
                                  -7.91029e-06, 0.000301098)),
             [capsule_z(0.085, 0.028, -0.005)]),
        Link(f"{s}Tibia", inert(0.30142, (0.00453, 0.00225, -0.04936),
                                 (0.000446171, 3.70584e-06, -3.09008e-05, 0.000388084,
                                  6.01953e-06, 0.000185516)),
             [capsule_z(0.085, 0.026, -0.005)]),
        Link(f"{s}Ankle", inert(0.13416, (0.00045, 0.00029, 0.00685),
                                 (3.22034e-05, -8.83212e-09, 4.27549e-06, 6.7943e-05,
                                  2.84849e-07, 5.48269e-05))),
        Link(f"{lo}_ankle", inert(0.17184, (0.02542, 0.0033, -0.03239),
                                   (8.72911e-05, 8.71925e-06, -2.10563e-06, 0.000353024,
                                    3.73459e-07, 0.000412846)),
             [box((SOLE_FRONT + SOLE_BACK, SOLE_INNER + SOLE_OUTER, FOOT_BOX_HEIGHT),
                  ((SOLE_FRONT - SOLE_BACK) / 2,
                   _mirror(side, (SOLE_OUTER - SOLE_INNER) / 2),
                   -FOOT_HEIGHT + FOOT_BOX_HEIGHT / 2))]),
        Link(f"{lo}_sole"),
    ]
    roll = (-0.379435, 0.79046) if side == "L" else (-0.79046, 0.379435)
    ankle_roll = (-0.397761, 0.768992) if side == "L" else (-0.768992, 0.397761)
    ankle_pitch = (-1.18944, 0.922581) if side == "L" else (-1.1863, 0.932006)
    joints += [
        Joint(f"{s}HipYawPitch", "revolute", "torso", f"{s}Pelvis", m(0, 0.05, -0.085),
              (0, S2, -S2) if side == "L" else (0, S2, S2),
              (-1.14529, 0.740718, 3.348, 4.16174),
              mimic="LHipYawPitch" if side == "R" else None),
        Joint(f"{s}HipRoll", "revolute", f"{s}Pelvis", f"{s}Hip", (0, 0, 0), (1, 0, 0),
              (*roll, 3.348, 4.16174)),
        Joint(f"{s}HipPitch", "revolute", f"{s}Hip", f"{s}Thigh", (0, 0, 0), (0, 1, 0),
              (-1.53589, 0.48398, 3.023, 6.40239)),
        Joint(f"{s}KneePitch", "revolute", f"{s}Thigh", f"{s}Tibia", (0, 0, -0.1), (0, 1, 0),
              (-0.0923279, 2.11255, 3.023, 6.40239)),
        Joint(f"{s}AnklePitch", "revolute", f"{s}Tibia", f"{s}Ankle", (0, 0, -0.1029),
              (0, 1, 0), (*ankle_pitch, 3.023, 6.40239)),
        Joint(f"{s}AnkleRoll", "revolute", f"{s}Ankle", f"{lo}_ankle", (0, 0, 0), (1, 0, 0),
              (*ankle_roll, 3.348, 4.16174)),
        Joint(f"{lo}_sole_joint", "fixed", f"{lo}_ankle", f"{lo}_sole", (0, 0, -FOOT_HEIGHT)),
    ]
    # Sole corners (contact points of the MPC), in the sole frame.
    inner, outer = -_mirror(side, SOLE_INNER), _mirror(side, SOLE_OUTER)
    left_y, right_y = (outer, inner) if side == "L" else (inner, outer)
    for tag, x, y in (("front_left", SOLE_FRONT, left_y), ("front_right", SOLE_FRONT, right_y),
                      ("back_left", -SOLE_BACK, left_y), ("back_right", -SOLE_BACK, right_y)):
        links.append(Link(f"{lo}_sole_{tag}"))
        joints.append(Joint(f"{lo}_sole_{tag}_joint", "fixed", f"{lo}_sole", f"{lo}_sole_{tag}",
                            (x, y, 0.0)))
    # Force-sensitive resistors, in the ankle frame (reference positions, mm -> m).
    fsr = {"L": {"FL": (70.25, 29.9), "FR": (70.25, -23.1), "RL": (-30.25, 29.9),
                 "RR": (-29.65, -19.1)},
           "R": {"FL": (70.25, 23.1), "FR": (70.25, -29.9), "RL": (-30.25, 19.1),
                 "RR": (-29.65, -29.9)}}[side]
    for tag, (x, y) in fsr.items():
        links.append(Link(f"{s}Fsr{tag}_frame"))
        joints.append(Joint(f"{s}Fsr{tag}_joint", "fixed", f"{lo}_ankle", f"{s}Fsr{tag}_frame",
                            (x / 1000, y / 1000, FSR_Z)))


def _arm(side, links, joints):
    s = side
    lo = s.lower()
    def m(x, y, z):
        return (x, _mirror(side, y), z)


    def inert(mass, com, i_left, i_right=None):
        return Inertial(mass, m(*com), i_left if side == "L" or i_right is None else i_right)

    links += [
        Link(f"{s}Shoulder", inert(0.09304, (-0.00165, -0.02663, 0.00014),
                                    (1.83025e-05, 2.06011e-06, 1.88776e-09, 1.39005e-05,
                                     -3.66592e-07, 2.01862e-05),
                                    (1.83025e-05, -2.06011e-06, 1.88776e-09, 1.39005e-05,
                                     3.66592e-07, 2.01862e-05))),
        Link(f"{s}Bicep", inert(0.15777, (0.02455, 0.00563, 0.0033),
                                 (8.7181e-05, -2.53381e-05, -1.4213e-05, 0.000274712,
                                  4.71439e-07, 0.000241812),
                                 (0.000103401, 5.48849e-05, -1.32643e-05, 0.00027077,
                                  9.16707e-06, 0.000254529)),
             [capsule_x(0.09, 0.022, 0.005)]),
        Link(f"{s}Elbow", inert(0.06483, (-0.02744, 0.0, -0.00014),
                                 (5.59588e-06, 4.21e-09, 2.92241e-07, 2.66179e-05,
                                  -1.84e-09, 2.76294e-05))),
        Link(f"{s}ForeArm", inert(0.07761, (0.02556, 0.00281, 0.00076),
                                   (2.46746e-05, 3.23152e-06, 1.58221e-06, 3.83837e-05,
                                    1.39194e-07, 3.59708e-05),
                                   (2.47331e-05, -3.2418e-06, 9.06451e-07, 3.84719e-05,
                                    -1.38804e-07, 3.59319e-05)),
             [capsule_x(0.05, 0.02, 0.0)]),
        Link(f"{lo}_wrist", inert(0.18533, (0.03434, -0.00088, 0.00308),
                                   (6.86477e-05, 1.15465e-07, -2.87254e-06, 0.000135756,
                                    2.67539e-06, 0.000133228),
                                   (6.86477e-05, 1.13165e-05, -2.87254e-06, 0.000135756,
                                    3.68003e-06, 0.000133228)),
             [box((0.06, 0.045, 0.035), (0.035, 0.0, 0.0))]),
        # The gripper carries the mass of the eight finger links that this model fixes.
        Link(f"{lo}_gripper", Inertial(9 * 2e-06, (0.0, 0.0, 0.0),
                                       (9e-09, 0.0, 0.0, 9e-09, 0.0, 9e-09))),
    ]
    roll = (-0.314159, 1.32645) if side == "L" else (-1.32645, 0.314159)
    elbow_roll = (-1.54462, -0.0349066) if side == "L" else (0.0349066, 1.54462)
    joints += [
        Joint(f"{s}ShoulderPitch", "revolute", "torso", f"{s}Shoulder", m(0, 0.098, 0.1),
              (0, 1, 0), (-2.08567, 2.08567, 1.329, 8.26797)),
        Joint(f"{s}ShoulderRoll", "revolute", f"{s}Shoulder", f"{s}Bicep", (0, 0, 0), (0, 0, 1),
              (*roll, 1.7835 if side == "L" else 1.783, 7.19407)),
        Joint(f"{s}ElbowYaw", "revolute", f"{s}Bicep", f"{s}Elbow", m(0.105, 0.015, 0),
              (1, 0, 0), (-2.08567, 2.08567, 1.547, 8.26797)),
        Joint(f"{s}ElbowRoll", "revolute", f"{s}Elbow", f"{s}ForeArm", (0, 0, 0), (0, 0, 1),
              (*elbow_roll, 1.532, 7.19407)),
        Joint(f"{s}WristYaw", "revolute", f"{s}ForeArm", f"{lo}_wrist", (0.05595, 0, 0),
              (1, 0, 0), (-1.82387, 1.82387, 0.4075, 24.6229)),
        Joint(f"{s}Hand", "revolute", f"{lo}_wrist", f"{lo}_gripper",
              (0.05775, 0, -0.01231 if side == "L" else -0.01213), (1, 0, 0),
              (0.0, 1.0, 0.292, 8.33)),
    ]


def render(links: list[Link], joints: list[Joint]) -> str:
    out = ['<?xml version="1.0"?>',
           "<!-- NAO H25 V5 for the nao_mpc_ros stack. Generated by urdf/generate_nao_urdf.py;",
           "     edit the script, not this file. Primitive geometry, no meshes. -->",
           '<robot name="nao">']
    for link in links:
        out.append(f'  <link name="{link.name}">')
        if link.inertial is not None:
            i = link.inertial
            ixx, ixy, ixz, iyy, iyz, izz = i.inertia
            out += ["    <inertial>",
                    f'      <mass value="{i.mass:.9g}"/>',
                    f'      <origin xyz="{_v(i.com)}" rpy="0 0 0"/>',
                    f'      <inertia ixx="{ixx:.9g}" ixy="{ixy:.9g}" ixz="{ixz:.9g}" '
                    f'iyy="{iyy:.9g}" iyz="{iyz:.9g}" izz="{izz:.9g}"/>',
                    "    </inertial>"]
        for origin, geom in link.geometry:
            for tag in ("visual", "collision"):
                out += [f"    <{tag}>", f"      {origin}",
                        f"      <geometry>{geom}</geometry>", f"    </{tag}>"]
        out.append("  </link>")
    for j in joints:
        out.append(f'  <joint name="{j.name}" type="{j.kind}">')
        out += [f'    <parent link="{j.parent}"/>', f'    <child link="{j.child}"/>',
                f'    <origin xyz="{_v(j.xyz)}" rpy="0 0 0"/>']
        if j.axis is not None:
            out.append(f'    <axis xyz="{_v(j.axis)}"/>')
        if j.limit is not None:
            lo, hi, effort, vel = j.limit
            out.append(f'    <limit lower="{lo:.9g}" upper="{hi:.9g}" effort="{effort:.9g}" '
                       f'velocity="{vel:.9g}"/>')
        if j.mimic is not None:
            out.append(f'    <mimic joint="{j.mimic}" multiplier="1" offset="0"/>')
        out.append("  </joint>")
    out.append("</robot>")
    return "\n".join(out) + "\n"


def main() -> None:
    path = pathlib.Path(__file__).with_name("nao.urdf")
    path.write_text(render(*build()))
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
