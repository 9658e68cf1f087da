"""In-process loop parameters from a simulator profile and ``group.name=value`` overrides.

The scenario scripts (``scripts/run_scenarios.py``, ``benchmarks/mpc_every_tick.py``) take
``--set`` items; the groups are:

* ``mpc.<MpcConfig field>``, ``gait.<GaitParams field>``, ``filter.<CommandFilterParams
  field>``, ``estimator.<EstimatorParams field>``, ``tick.<MpcTickParams field>``;
* ``lowlevel.<LowLevelParams field>`` (e.g. ``lowlevel.control_mode=stiffness``);
* ``sim.<name>``: any simulator parameter by its name in ``config/mujoco_sim.yaml``
  (e.g. ``sim.plant_seed=1``);
* ``loop.<LoopParams field>`` (e.g. ``loop.plan_latency=0.02``).

A profile whose IMU measures no yaw makes the estimator integrate it from the gyro, as the
nodes do (``yaw_source: auto``), unless ``estimator.yaw_source`` is set.
"""

from __future__ import annotations

from dataclasses import replace

from nao_locomotion.loop import LoopParams
from nao_locomotion.parameters import from_parameters, parameter_values
from nao_locomotion.sim import SimParams
from nao_locomotion.sim.profiles import sim_profile

GROUPS = ("mpc", "lowlevel", "gait", "filter", "estimator", "tick", "loop", "sim")


class OverrideError(ValueError):
    """A ``--set`` item that is not ``group.name=value`` with a known group."""


def parse_value(text: str):
    """``"3"`` → 3, ``"0.5"`` → 0.5, ``"true"``/``"false"`` → bool, ``"0.9,0.9"`` → a
    list of those (e.g. ``sim.friction_range=0.9,0.9``), anything else as is."""
    if "," in text:
        return [parse_value(part) for part in text.split(",")]
    for cast in (int, float):
        try:
            return cast(text)
        except ValueError:
            pass
    return {"true": True, "false": False}.get(text.lower(), text)


def grouped_overrides(settings: list[str]) -> dict[str, dict]:
    """``["mpc.qp_tol=1e-5", …]`` → ``{"mpc": {"qp_tol": 1e-05}, …}`` (every group present)."""
    groups: dict[str, dict] = {g: {} for g in GROUPS}
    for item in settings:
        key, _, text = item.partition("=")
        group, _, name = key.partition(".")
        if group not in groups or not name or not text:
            raise OverrideError(f"bad --set {item!r}: use group.name=value, group in "
                                f"{list(GROUPS)}")
        groups[group][name] = parse_value(text)
    return groups


def loop_params(settings: list[str], profile: str = "ideal") -> LoopParams:
    """The loop's parameters on ``profile`` with the ``settings`` applied.

    Raises OverrideError for a malformed item, ParameterError for an unknown name or a
    value of the wrong type or out of range (the nodes' schema checks, ``lowlevel`` too),
    TypeError for an unknown ``loop`` field.
    """
    def checked(current, overrides: dict):  # types and ranges as the node schemas check
        return from_parameters(type(current), {**parameter_values(current), **overrides})

    base = LoopParams(sim=sim_profile(profile))
    g = grouped_overrides(settings)
    sim = from_parameters(SimParams, {**parameter_values(base.sim), **g["sim"]})
    sim = replace(sim, low_level=checked(sim.low_level, g["lowlevel"]))
    if not sim.imu.measures_yaw:
        g["estimator"].setdefault("yaw_source", "gyro")

    return replace(base, sim=sim, mpc=checked(base.mpc, g["mpc"]),
                   gait=checked(base.gait, g["gait"]),
                   command_filter=checked(base.command_filter, g["filter"]),
                   estimator=checked(base.estimator, g["estimator"]),
                   tick=checked(base.tick, g["tick"]), **g["loop"])
