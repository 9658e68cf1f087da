"""Parameters of the centroidal MPC (one schema; the ROS node declares the same)."""

from __future__ import annotations

from dataclasses import dataclass, fields

from nao_locomotion.model import LEG_JOINTS
from nao_locomotion.parameters import Param, validate


@dataclass(frozen=True)
class MpcConfig:
    """Problem size, physics options, cost weights and solver settings.

    Weights multiply squared residuals (cost = Σ w r²) in the residual's unit.
    """

    horizon: int = 25  #: number of intervals N
    dt: float = 0.02  #: node spacing (s)
    joints: tuple[str, ...] = LEG_JOINTS  #: joints the MPC moves; the rest hold nominal
    friction: float = 0.5  #: μ of the friction cone
    #: edges of the inner friction pyramid per corner, on the cone (3: triangle, fewer QP
    #: variables, inscribed μ/2; 4: square |F_x|, |F_y| ≤ μ/√2 F_z)
    friction_edges: int = 3
    semi_implicit: bool = False  #: q⁺ from v(h⁺) instead of the spec's explicit Euler
    swing_z_gain: float = 20.0  #: swing foot height feedback in v_z (1/s), 0 = the spec's v_z = ref
    w_linear_momentum: float = 10.0  #: (kg m/s)⁻²
    w_angular_momentum: float = 100.0  #: (kg m²/s)⁻²
    w_com_xy: float = 200.0  #: CoM x/y tracking of the reference (m⁻²)
    w_base_height: float = 200.0  #: m⁻²
    w_base_orientation: float = 200.0  #: rad⁻²
    w_joint: float = 5.0  #: joint posture to nominal (rad⁻²)
    w_hip_coupling: float = 1.0e4  #: LHipYawPitch − RHipYawPitch, one motor (rad⁻²)
    w_joint_velocity: float = 0.01  #: (rad/s)⁻²
    w_force: float = 1.0e-3  #: corner force to the even weight split (N⁻²)
    w_foothold: float = 1.0e4  #: swing foot x/y to its foothold, late swing (m⁻²)
    w_foot_yaw: float = 100.0  #: swing foot yaw to its target, late swing (rad⁻²)
    terminal_factor: float = 10.0  #: terminal cost = factor × stage state cost
    foothold_window: float = 0.6  #: swing progress from which the foothold cost applies
    stance_width: float = 0.10  #: nominal distance between the sole centres (m)
    capture_gain: float = 1.0  #: capture-point feedback of the foothold (1 = full)
    com_reference_slack: float = 0.03  #: CoM reference kept within this of the estimate (m)
    #: planned joint speeds stay within this fraction of the URDF limits (headroom for the
    #: low level's feedback, which adds to the planned speed)
    joint_velocity_fraction: float = 1.0
    qp_max_iter: int = 50  #: interior-point iteration cap per QP
    qp_tol: float = 1.0e-6  #: QP residual tolerance
    bound_inf: float = 1.0e4  #: stands for an infinite bound in the QP
    #: QP of each Gauss-Newton step: "eliminated" = stage equality rows eliminated, HPIPM's
    #: C API (same solution, ~3x faster); "structured" = the full OCP QP via CasADi's HPIPM
    qp_solver: str = "eliminated"
    #: HPIPM preset ("speed_abs", "speed", "balance", "robust")
    qp_mode: str = "balance"


CHOICES = {"qp_solver": ("structured", "eliminated"),
           "qp_mode": ("speed_abs", "speed", "balance", "robust")}


def mpc_schema() -> tuple[Param, ...]:
    """The MpcConfig fields as a parameter schema (joints as a string list)."""
    ranges = {
        "horizon": (2, 200), "friction_edges": (3, 4), "dt": (1e-3, 0.2), "friction": (0.05, 2.0),
        "swing_z_gain": (0.0, 100.0), "terminal_factor": (0.0, 1e4),
        "foothold_window": (0.0, 1.0), "stance_width": (0.0, 0.3), "capture_gain": (0.0, 3.0),
        "com_reference_slack": (0.0, 1.0), "qp_max_iter": (1, 1000), "qp_tol": (1e-12, 1e-2),
        "bound_inf": (1.0, 1e8), "joint_velocity_fraction": (0.1, 1.0),
    }
    params = []
    defaults = MpcConfig()
    for f in fields(MpcConfig):
        value = getattr(defaults, f.name)
        if isinstance(value, tuple):
            value = list(value)
        low, high = ranges.get(f.name, (0.0, 1e8) if isinstance(value, float) else (None, None))
        unit = "s" if f.name == "dt" else ""
        params.append(Param(f.name, value, unit, f"centroidal MPC {f.name}", low, high,
                            CHOICES.get(f.name)))
    return tuple(params)


def config_from_parameters(overrides) -> MpcConfig:
    """MpcConfig from a mapping of overrides (validated against :func:`mpc_schema`)."""
    values = validate(mpc_schema(), overrides)
    values["joints"] = tuple(values["joints"])
    return MpcConfig(**values)
