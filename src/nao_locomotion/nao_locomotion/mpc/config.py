"""Parameters of the centroidal MPC: one dataclass whose fields carry unit, range and
meaning (``nao_locomotion.parameters.param``); the ROS node's schema is generated from it.

The horizon (``horizon_nodes``, ``horizon_dt``) is the stack's shared timing
(:class:`~nao_locomotion.stack_timing.StackTiming`). A new field is a new parameter of the
node: add its line to ``config/centroidal_mpc.yaml`` (``test/nodes`` checks it).
"""

from __future__ import annotations

from dataclasses import dataclass

from nao_locomotion.model import LEG_JOINTS
from nao_locomotion.parameters import param, same_param
from nao_locomotion.stack_timing import StackTiming

ONE = "dimensionless"  #: unit of pure numbers
#: The joints the MPC moves by default: the legs, and the shoulder pitches, which swing the
#: arms against the legs' yaw momentum (docs/walking.md, "Arm swing").
MPC_JOINTS: tuple[str, ...] = (*LEG_JOINTS, "LShoulderPitch", "RShoulderPitch")
#: Upper bound of the weights and other open-ended figures: it only refuses typos.
W_MAX = 1e8


@dataclass(frozen=True)
class MpcConfig:
    """Problem size, physics options, cost weights and solver settings.

    Weights multiply squared residuals (cost = Σ w r², dimensionless), so a weight's unit
    is the inverse square of its residual's.
    """

    horizon_nodes: int = same_param(StackTiming, "horizon_nodes")
    horizon_dt: float = same_param(StackTiming, "horizon_dt")
    joints: tuple[str, ...] = param(MPC_JOINTS, "URDF joint names", "joints the MPC moves; the "
                                    "others hold their nominal angle")
    friction: float = param(0.5, ONE, "friction coefficient μ of the sole-floor contact", 0.05, 2.0)
    friction_edges: int = param(3, "edges", "edges of the inner friction pyramid per corner (3: "
                                "triangle, inscribed μ/2, fewer QP variables; 4: square |F_x|, "
                                "|F_y| <= μ/√2 F_z)", 3, 4)
    semi_implicit: bool = param(False, "", "integrate q from the velocity of the next momentum h⁺ "
                                "instead of the spec's explicit Euler step")
    swing_z_gain: float = param(20.0, "1/s", "swing sole height feedback K in v_z + K (z - z_ref) "
                                "= v_z_ref (0 = the spec's v_z = v_z_ref)", 0.0, 100.0)
    swing_tilt_gain: float = param(10.0, "1/s", "swing sole tilt feedback K_t in ω_x,y = K_t (n "
                                   "× e_z)_x,y, n the sole normal (0 = the spec's ω_x = ω_y "
                                   "= 0, which keeps the lift-off tilt to touchdown)", 0.0, 100.0)
    swing_path_weight: float = param(0.7, ONE, "before foothold_window a swing sole's x/y is "
                                     "weighed towards a smooth path from where it is to its "
                                     "foothold at this share of w_foothold's square root, "
                                     "times the step's forward share |dx|/|d|, times 1 - the "
                                     "capture-growth gate's share (none while a detected "
                                     "push is caught; 0 = off: the "
                                     "sole lagged early and landed short, docs/walking.md "
                                     "'The swing sole's path')", 0.0, 1.0)
    swing_path_lift: float = param(0.2, ONE, "swing progress until which the path holds the "
                                   "sole where it lifted off (it rises first: a path moving "
                                   "from lift-off dragged the toe)", 0.0, 0.9)
    swing_path_side_speed: float = param(0.01, "m/s", "the path's weight falls linearly to 0 "
                                         "at this sideways command |v_y|, so it acts on "
                                         "forward and turning commands only: walking forward "
                                         "and sideways its sideways pull made 4 of 15 walks "
                                         "fall (0 of 15 without), at 0.05 m/s 2 of 15 in the "
                                         "sideways ramp", 1e-3, 1.0)
    node0_height_correction: float = param(0.2, "m/s", "largest height correction K (z - "
                                           "z_ref) node 0 asks of a swing sole (its measured "
                                           "height; 0.05 left the sole off its reference and "
                                           "landing tilted, docs/mpc.md 'Flat landing')",
                                           0.0, 10.0)
    node0_tilt_correction: float = param(2.0, "rad/s", "largest tilt correction K_t |n × e_z| "
                                         "node 0 asks of a swing sole", 0.0, 100.0)
    floor_time: float = param(0.0, "s", "time constant of the normal of the floor plane (the "
                              "stance soles' measured normal, through their origins) whose "
                              "height at the foothold a swing sole's height reference ends "
                              "at (0, the default: a level floor at z = 0; 0.2 on a sloped "
                              "floor, docs/walking.md 'The sloped floor')", 0.0, 10.0)
    w_linear_momentum: float = param(10.0, "(kg m/s)^-2", "weight of the forward and vertical "
                                     "linear momentum (reference heading frame) to m times "
                                     "the command, and of the sideways one on a command "
                                     "without v_y", 0.0, W_MAX)
    w_lateral_momentum: float = param(2.0, "(kg m/s)^-2", "weight of the sideways linear "
                                      "momentum (reference heading frame) to m times the "
                                      "command while walking sideways at lateral_momentum_"
                                      "speed or more (w_linear_momentum at none, linear in "
                                      "between): the CoM's lateral velocity swings about the "
                                      "command every step, and at 10 the plan narrowed the "
                                      "side steps to damp that sway", 0.0, W_MAX)
    lateral_momentum_speed: float = param(0.05, "m/s", "sideways command |v_y| from which "
                                          "the sideways momentum has w_lateral_momentum",
                                          1e-3, 1.0)
    w_angular_momentum: float = param(300.0, "(kg m^2/s)^-2", "weight of the angular momentum "
                                      "about the CoM to (0, 0, I_zz wz)", 0.0, W_MAX)
    w_com_xy: float = param(200.0, "m^-2", "weight of the CoM x/y to its reference path",
                            0.0, W_MAX)
    w_base_height: float = param(200.0, "m^-2", "weight of the base height to its nominal",
                                 0.0, W_MAX)
    w_base_orientation: float = param(200.0, "rad^-2", "weight of the base orientation to level "
                                      "at the reference heading", 0.0, W_MAX)
    w_joint: float = param(5.0, "rad^-2", "weight of the joint angles to the standing pose",
                           0.0, W_MAX)
    w_hip_coupling: float = param(1.0e4, "rad^-2", "weight of LHipYawPitch - RHipYawPitch (NAO "
                                  "drives both with one motor)", 0.0, W_MAX)
    w_joint_velocity: float = param(0.01, "(rad/s)^-2", "weight of the leg joint velocities to "
                                    "zero", 0.0, W_MAX)
    w_arm_velocity: float = param(1.0, "(rad/s)^-2", "weight of the velocities of the arm "
                                  "joints in joints (those not of the legs) to zero on a "
                                  "command without forward speed: standing, pushed and turning "
                                  "on the spot, free arms swung against each other for momentum "
                                  "the body did not follow", 0.0, W_MAX)
    w_arm_velocity_walking: float = param(0.01, "(rad/s)^-2", "that weight at a forward or "
                                          "backward speed of arm_swing_speed or more "
                                          "(w_arm_velocity at none, linear in between): the arms "
                                          "swing against the legs' yaw momentum", 0.0, W_MAX)
    arm_swing_speed: float = param(0.2, "m/s", "commanded |vx| from which the arms' velocity has "
                                   "w_arm_velocity_walking", 1e-3, 1.0)
    w_force: float = param(5.0e-3, "N^-2", "weight of each corner force to the even split of m g",
                           0.0, W_MAX)
    w_foothold: float = param(1.0e4, "m^-2", "weight of a swing sole's x/y to its foothold (late "
                              "swing and touchdown)", 0.0, W_MAX)
    w_foot_yaw: float = param(100.0, "rad^-2", "weight of a swing sole's yaw to its target",
                              0.0, W_MAX)
    w_sole_clearance: float = param(0.0, "m^-2", "weight of a swing sole's shortfall from "
                                    "being apart from the other sole, sideways or fore and "
                                    "aft, by their outlines' clearance plus "
                                    "sole_clearance_margin (one-sided; 0 = off, the default: "
                                    "3e4 halved the feet's touching but landed the soles "
                                    "0.5-0.9° more tilted, docs/walking.md 'The feet "
                                    "touching')", 0.0, W_MAX)
    sole_clearance_margin: float = param(0.0025, "m", "margin a swing sole keeps beyond touching "
                                         "the other sole", 0.0, 0.1)
    terminal_factor: float = param(10.0, ONE, "terminal cost = this factor times the stage state "
                                   "cost", 0.0, 1.0e4)
    foothold_window: float = param(0.6, ONE, "swing progress (0 lift-off .. 1 touchdown) from "
                                   "which the foothold cost applies", 0.0, 1.0)
    stance_width: float = param(0.1, "m", "nominal lateral distance between the sole centres",
                                0.0, 0.3)
    capture_gain: float = param(1.0, ONE, "capture-point feedback gain of the foothold (1 = full)",
                                0.0, 3.0)
    capture_position_gain: float = param(
        1.0, ONE, "share of the CoM's offset from its reference (less its slow mean) that "
        "moves the foothold, with capture_gain's velocity part the measured capture "
        "point's lead (0 = velocity part only)", 0.0, 3.0)
    capture_position_mean_time: float = param(
        1.0, "s", "time constant of the mean of the CoM's offset from its reference that "
        "the foothold's position part leaves out (a walk's steady lag; 0: none)", 0.0, 10.0)
    capture_position_sway_time: float = param(
        0.2, "s", "lateral band of the foothold's position part per m/s of sideways "
        "command, within which it does not act (a sideways walk's sway)", 0.0, 2.0)
    capture_growth_gain: float = param(1.0, ONE, "share of the capture-point error's growth "
                                       "e (e^{ω t_td} - 1) until the next touchdown added to "
                                       "its foothold (0 = off, 1 = the linear pendulum's)",
                                       0.0, 3.0)
    capture_growth_deadband: float = param(0.02, "m", "per heading axis, the part of the "
                                           "capture-point error (from its mean) that does not "
                                           "grow the foothold: unpushed sway and noise",
                                           0.0, 0.2)
    capture_growth_max: float = param(10.0, ONE, "upper bound of the growth factor "
                                      "e^{ω t_td}", 1.0, 100.0)
    capture_growth_bias_time: float = param(1.0, "s", "time constant of the capture-point "
                                            "error's mean (the walk's lag behind its "
                                            "reference)", 0.01, 100.0)
    capture_growth_sway_time: float = param(0.2, "s", "the lateral capture_growth_deadband "
                                            "widens by this times the sideways command "
                                            "|v_y| (the side-stepping sway)", 0.0, 10.0)
    capture_growth_trigger: float = param(0.04, "m", "a push is detected when the counted "
                                          "capture-point error (beyond the deadband) stays "
                                          "at least this for capture_growth_onset; only "
                                          "then does the growth act", 0.0, 0.5)
    capture_growth_onset: float = param(0.04, "s", "how long the counted error stays at or "
                                        "above capture_growth_trigger to be a push (not a "
                                        "one-tick velocity spike)", 0.0, 1.0)
    capture_growth_hold: float = param(1.5, "s", "the growth acts this long after the last "
                                       "detected push (the swing in progress and the "
                                       "recovery steps)", 0.0, 10.0)
    capture_growth_decay: float = param(0.5, "s", "then its share falls linearly to 0 over "
                                        "this", 0.0, 10.0)
    com_reference_slack: float = param(0.03, "m", "the CoM reference is kept within this of the "
                                       "estimate", 0.0, 1.0)
    joint_velocity_fraction: float = param(1.0, ONE, "planned joint speeds stay within this "
                                           "fraction of the URDF limits (headroom for the low "
                                           "level's feedback)", 0.1, 1.0)
    # Slacks and QP settings of the failure handling (issue 14, docs/mpc.md).
    soft_constraints: bool = param(True, "", "exact L1 slacks on the rows a measured state "
                                   "can violate (see slack_stages) and the estimate's joint "
                                   "angles projected into their limits (False: the seed's hard "
                                   "QP, which failed 48 ticks per 10,000 on the nao profile, "
                                   "docs/mpc.md)")
    elastic: bool = param(True, "", "with soft_constraints: solve the seed's hard QP first and "
                          "the slacked QP only when it fails (a slacked QP takes ~5 more "
                          "interior-point iterations even where its slacks stay zero)")
    slack_stages: int = param(2, "stages", "stages 0 … this − 1 have soft rows (sole velocity, "
                              "joint velocity limits) and nodes 1 … this soft joint position "
                              "limits; stage 0's sole rows are not eliminated", 1, 200)
    slack_stance_velocity: float = param(1.0e6, "1/(m/s)", "L1 weight of a stance sole's "
                                         "velocity row slack (per m/s or rad/s)", 0.0, W_MAX)
    slack_swing_velocity: float = param(1.0e3, "1/(m/s)", "L1 weight of a swing sole's height "
                                        "or orientation row slack (per m/s or rad/s)",
                                        0.0, W_MAX)
    slack_joint_velocity: float = param(1.0e4, "1/(rad/s)", "L1 weight of a joint velocity "
                                        "limit's slack", 0.0, W_MAX)
    slack_joint_position: float = param(1.0e6, "1/rad", "L1 weight of a joint position limit's "
                                        "slack", 0.0, W_MAX)
    slack_limit: float = param(0.5, "SI unit of the row", "a plan whose largest slack "
                               "exceeds this is not sent: the tick fails (excessive_slack) "
                               "and the previous plan is shifted", 0.0, W_MAX)
    qp_accept_tol: float = param(1.0e-4, "SI units of each residual", "an iterate HPIPM stops "
                                 "at (iteration cap, minimum step) is used when all its "
                                 "residuals are at most this (0: never)", 0.0, 1.0)
    qp_mu0: float = param(1.0e3, "cost units", "HPIPM's initial barrier parameter of the "
                          "slacked QP, of the order of the slack weights (they bound the "
                          "multipliers); 0: the preset's", 0.0, 1.0e6)
    qp_force_scale: float = param(1.0, "N", "unit of the QP's friction-edge multipliers (λ = "
                                  "this × the QP variable); 10 N took fewer iterations "
                                  "(docs/mpc.md)", 1e-3, 1e3)
    qp_max_iter: int = param(50, "iterations", "interior-point iteration cap per QP", 1, 1000)
    qp_tol: float = param(1.0e-6, "SI units of each residual", "HPIPM's absolute tolerance on the "
                          "stationarity, equality, inequality and complementarity residuals",
                          1e-12, 0.01)
    bound_inf: float = param(1.0e4, "SI unit of each bound", "a QP bound at or beyond ± this is "
                             "absent (stands for infinity)", 1.0, W_MAX)
    qp_solver: str = param("eliminated", "", "QP of each Gauss-Newton step: eliminated = stage "
                           "equality rows eliminated, HPIPM C API; structured = full OCP QP via "
                           "CasADi's HPIPM", choices=("structured", "eliminated"))
    qp_mode: str = param("balance", "", "HPIPM preset, fastest to most robust: speed_abs, speed, "
                         "balance, robust", choices=("speed_abs", "speed", "balance", "robust"))
    yaw_reference_slack: float = param(0.2, "rad", "the heading reference is kept within this of "
                                       "the estimate", 0.0, 3.2)
    com_relax_time: float = param(0.3, "s", "time constant of the CoM reference's move to the "
                                  "sole corners' centre when standing on both soles", 0.001, 10.0)
    max_step_length: float = param(0.16, "m", "a foothold lies at most this far ahead of or "
                                   "behind the stance sole (its heading frame)", 0.0, 0.3)
    min_width_fraction: float = param(1.0, ONE, "a foothold keeps at least this fraction of the "
                                      "stance width from the stance sole, sideways", 0.0, 3.0)
    max_extra_width: float = param(0.15, "m", "a foothold lies at most this much wider than the "
                                   "stance width from the stance sole", 0.0, 0.3)
    side_step_lead: float = param(1.0, ONE, "walking sideways, this fraction of the trailing "
                                  "sole's lateral v_y T_swing / 2 foothold term is moved to the "
                                  "leading sole (the trailing one cannot close in past the "
                                  "stance width)", 0.0, 2.0)
    max_foot_yaw: float = param(0.4, "rad", "a foothold's yaw stays within this of the stance "
                                "sole's", 0.0, 1.6)
