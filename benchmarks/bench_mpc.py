"""Benchmark of the centroidal MPC: real-time iteration vs IPOPT on the same OCP.

A walking-in-place schedule (0.1 s double support, 0.3 s swing, alternating, 2 cm) is
run for ``TICKS`` control periods with the MPC's own model as the plant (the first
planned input applied to the nonlinear dynamics, plus estimation-like noise). Per tick
the solve time and its phases (median and p95 ms of the linearisation, the QP with the
elimination, HPIPM alone, the rest of the tick), QP iterations and constraint violation
are recorded; at a few ticks the
same OCP is solved to convergence (Gauss-Newton SQP to 1e-9 and IPOPT, exact Hessian)
and the RTI plan's distance to it is reported beside the times. Times are wall clock and
thread CPU (the latter is what one core spends, less sensitive to other jobs on this shared
machine; the load average is reported). ``closed_loop_walk``: the same figures for the
MPC's ticks inside the whole in-process stack (MuJoCo, estimator, gait scheduler, low level;
``nao_locomotion.loop``) walking at 0.2 m/s on the estimated state, where joint velocity
limits bind — the ticks the node really solves. Both report failed ticks by cause, ticks
with an active slack and the largest slack. Prints ONE JSON line. The QP alternatives
are compared in ``bench_mpc_solvers.py``.

``--compare-seed``: the default (issue 14's slacked, elastic MPC) against the seed's hard QP (no
slacks, no accepted last iterates, unscaled forces) in the same process,
alternating rounds of the model-plant (with the RTI plan's distance to the converged plan
at 3 ticks) and closed-loop runs, with the ratios of their times (shared-machine noise
cancels partly). ``--compare-before``: the same for the default against ``BEFORE``, the
swing feedback before issue 14's fix (full height feedback at node 0, no tilt feedback).
"""

from __future__ import annotations

import argparse
import json
import os
import time
from dataclasses import replace

import casadi as ca
import numpy as np

from nao_locomotion.gait.contact_schedule import ContactSchedule
from nao_locomotion.mpc import CentroidalMPC, MpcConfig
from nao_locomotion.mpc.compiled import optimization_level
from nao_locomotion.mpc.ipopt_reference import IpoptReference
from nao_locomotion.mpc.soft_constraints import SLACK_ACTIVE

TICKS = 400
REFERENCE_TICKS = (40, 80, 120, 240, 360)
DOUBLE, SWING, HEIGHT = 0.1, 0.3, 0.02
CLOSED_LOOP_S = 5.0  #: sim seconds of the in-process closed-loop walk
SEED_QP = {"soft_constraints": False, "qp_accept_tol": 0.0, "qp_force_scale": 1.0}
#: the swing rows before issue 14's fix: node 0 asks the full height feedback, ω_x = ω_y = 0
BEFORE = {"swing_tilt_gain": 0.0, "node0_height_correction": 10.0}


def answer_figures(results) -> dict:
    """Failed ticks by cause, ticks with an active slack and the largest slack."""
    causes: dict[str, int] = {}
    for r in results:
        if not r.ok:
            causes[r.cause] = causes.get(r.cause, 0) + 1
    slacks = [r.slack for r in results if r.ok]
    violation = [r.constraint_violation for r in results if r.ok]
    return {"failure_causes": causes, "slack_ticks": int(sum(s > SLACK_ACTIVE for s in slacks)),
            "slack_max": float(max(slacks, default=0.0)),
            "fresh_plan_violation_p99_max": [float(np.percentile(violation, 99)),
                                             float(np.max(violation))] if violation else []}


def walking_schedule(t0: float, horizon: int, dt: float) -> ContactSchedule:
    """Alternating steps in place, starting with 0.2 s of double support at t = 0."""
    times = t0 + dt * np.arange(horizon + 1)
    contact = np.ones((horizon + 1, 2))
    vz = np.zeros((horizon + 1, 2))
    progress = np.zeros((horizon + 1, 2))
    period = DOUBLE + SWING
    for k, t in enumerate(times):
        phase = t - 0.2
        if phase < 0:
            continue
        step = int(phase // period)
        s = (phase - step * period - DOUBLE) / SWING
        if 0 <= s < 1:
            foot = step % 2
            contact[k, foot] = 0.0
            progress[k, foot] = s
            vz[k, foot] = HEIGHT * 16 * (2 * s * (1 - s) ** 2 - 2 * s**2 * (1 - s)) / SWING
    return ContactSchedule(t0, dt, contact, vz, progress)


def observation_from_state(mpc, x, rng, noise=True):
    """Full-model estimate (q, v) whose reduced state is x, with a little noise."""
    q_red = x[6:].copy()
    v_red = np.asarray(mpc.ocp.dyn.velocity(x[:6], q_red, np.zeros(mpc.ocp.nj))).ravel()
    if noise:
        q_red[7:] += rng.normal(scale=1e-3, size=q_red.size - 7)
        v_red += rng.normal(scale=0.01, size=v_red.size)
    return mpc.full_observation(q_red, v_red)


def plant_step(mpc, period):
    """The MPC's nonlinear model over one control period (s), whatever its node spacing."""
    x, u = ca.SX.sym("x", mpc.ocp.nx), ca.SX.sym("u", mpc.ocp.nu)
    return ca.Function("plant", [x, u], [mpc.ocp.dyn.discrete(x, u, period)])


def run(config, ticks, reference_ticks=(), period=0.02):
    """Closed loop on the model; returns figures (and the MPC, for the IPOPT reference)."""
    start = time.perf_counter()
    mpc = CentroidalMPC(config)
    startup = time.perf_counter() - start
    ipopt = IpoptReference(mpc) if reference_ticks else None
    plant = plant_step(mpc, period)
    rng = np.random.default_rng(0)
    N, dt = config.horizon_nodes, config.horizon_dt
    x = np.r_[np.zeros(6), mpc.standing_configuration(full=False)]
    times, cpu_times, iters, viols, failures, results = [], [], [], [], 0, []
    phases = {"linearize_time": [], "qp_time": [], "qp_total_time": []}
    rti_errors, force_errors, ipopt_times, ipopt_iters, ipopt_errors = [], [], [], [], []
    for tick in range(ticks):
        t = tick * period
        schedule = walking_schedule(t, N, dt)
        obs = observation_from_state(mpc, x, rng)
        before = mpc.snapshot()
        tick_start, cpu_start = time.perf_counter(), time.thread_time()
        result = mpc.step(obs, t, schedule)
        times.append(time.perf_counter() - tick_start)
        cpu_times.append(time.thread_time() - cpu_start)
        iters.append(result.qp_iterations)
        viols.append(result.constraint_violation)
        results.append(result)
        for name, values in phases.items():
            values.append(1e3 * result.extras.get(name, np.nan))
        failures += not result.ok
        if tick in reference_ticks:
            after = mpc.snapshot()
            mpc.restore(before)
            converged = mpc.step(obs, t, schedule, sqp_iterations=30)
            x0 = np.r_[converged.momentum[0], converged.q[0]]
            X_plan, U_plan, params = mpc.plan
            X, _, wall, it, ok = ipopt.solve(x0, params, schedule, X_plan, U_plan)
            mpc.restore(after)
            ipopt_times.append(wall)
            ipopt_iters.append(it)
            ipopt_errors.append(float(np.abs(X[:, 6:] - converged.q).max()) if ok else np.nan)
            rti_errors.append(float(np.abs(result.q - converged.q).max()))
            force_errors.append(float(np.abs(result.corner_forces
                                             - converged.corner_forces).max()))
        u0 = np.r_[result.joint_velocities[0], result.corner_forces[0].ravel()]
        x = np.asarray(plant(x, u0)).ravel()
    ms, cpu = 1e3 * np.array(times), 1e3 * np.array(cpu_times)
    qp = getattr(mpc.qp, "solver", None)
    figures = {
        "qp_solver": config.qp_solver, "qp_mode": config.qp_mode,
        "hpipm_build": str(getattr(qp, "directory", "casadi conic plugin")),
        "linearisation_build": optimization_level(mpc.compiled_functions()[0]),
        "N": N, "dt": dt, "joints": len(config.joints), "variables": mpc.qp.nz,
        "constraints": mpc.qp.na,
        "reduced_qp_variables_rows": list(getattr(mpc.qp, "last_sizes", (mpc.qp.nz, mpc.qp.na))),
        "ticks": ticks, "failures": failures,
        "median_ms": round(float(np.median(ms)), 2),
        "p95_ms": round(float(np.percentile(ms, 95)), 2), "max_ms": round(float(ms.max()), 2),
        "cpu_median_ms": round(float(np.median(cpu)), 2),
        "cpu_p95_ms": round(float(np.percentile(cpu, 95)), 2),
        "cpu_max_ms": round(float(cpu.max()), 2),
        "qp_ms_median": round(float(np.median(phases["qp_total_time"])), 2),
        **{f"{label}_ms_median_p95": [round(float(np.median(v)), 2),
                                      round(float(np.percentile(v, 95)), 2)]
           for label, v in (("linearize", phases["linearize_time"]),
                            ("qp_with_elimination", phases["qp_total_time"]),
                            ("hpipm", phases["qp_time"]),
                            ("rest_of_tick", ms - np.add(phases["linearize_time"],
                                                         phases["qp_total_time"])))},
        "qp_iterations_median": float(np.median(iters)),
        "qp_iterations_p95": float(np.percentile(iters, 95)), "qp_iterations_max": int(max(iters)),
        "constraint_violation_max": float(np.nanmax(viols)), "startup_s": round(startup, 2),
        **answer_figures(results),
    }
    if reference_ticks:
        ipopt_median = 1e3 * float(np.median(ipopt_times))
        figures.update({
            "rti_vs_converged_q_max_rad": max(rti_errors),
            "rti_vs_converged_force_max_N": max(force_errors),
            "ipopt_exact_hessian_median_ms": round(ipopt_median, 1),
            "ipopt_iterations": ipopt_iters,
            "ipopt_vs_sqp_q_max_rad": max(ipopt_errors),
            "ratio_ipopt_to_rti_median": round(ipopt_median / figures["median_ms"], 1),
        })
    return figures


def closed_loop(duration=CLOSED_LOOP_S, command=(0.2, 0.0, 0.0), config=None):
    """MPC ticks of the whole stack in one process (MuJoCo, estimator, gait, low level),
    walking on the estimated state: what the node's ticks cost, unlike the model plant."""
    from nao_locomotion.loop.scenarios import Scenario
    from nao_locomotion.loop.stack_loop import StackLoop

    scenario = Scenario("walk", duration, ((0.0, command),))
    params = scenario.loop_params(None)
    loop = StackLoop(replace(params, mpc=config or params.mpc))
    mpc, step = loop.mpc, loop.mpc.step
    wall, cpu, iters, failures, results = [], [], [], 0, []

    def timed(*args, **kwargs):
        nonlocal failures
        start, cpu_start = time.perf_counter(), time.thread_time()
        result = step(*args, **kwargs)
        wall.append(1e3 * (time.perf_counter() - start))
        cpu.append(1e3 * (time.thread_time() - cpu_start))
        iters.append(result.qp_iterations)
        results.append(result)
        failures += not result.ok
        return result

    mpc.step = timed
    records = loop.run(scenario.duration + scenario.offset, scenario.request,
                       pushes=scenario.push_times())
    return {"command": list(command), "ticks": len(wall), "failures": failures,
            "median_ms": round(float(np.median(wall)), 2),
            "p95_ms": round(float(np.percentile(wall, 95)), 2),
            "max_ms": round(float(np.max(wall)), 2),
            "cpu_median_ms": round(float(np.median(cpu)), 2),
            "cpu_p95_ms": round(float(np.percentile(cpu, 95)), 2),
            "cpu_max_ms": round(float(np.max(cpu)), 2),
            "qp_iterations_median": float(np.median(iters)),
            "qp_iterations_p95": float(np.percentile(iters, 95)),
            "qp_iterations_max": int(np.max(iters)),
            "qp_resolves": int(getattr(mpc.qp, "resolves", 0)),
            "fell": bool(any(r.fallen for r in records)), **answer_figures(results)}


def compare_seed(rounds=2, configs=None):
    """Two configurations alternating (default: the default, slacked and elastic, vs the
    seed's hard QP); medians and the ratios of the first to the second."""
    keys = ("median_ms", "p95_ms", "cpu_median_ms", "cpu_p95_ms", "qp_iterations_median",
            "rti_vs_converged_q_max_rad", "rti_vs_converged_force_max_N",
            "qp_iterations_p95", "qp_iterations_max", "failures", "failure_causes",
            "slack_ticks", "slack_max", "fresh_plan_violation_p99_max")
    configs = configs or {"default": MpcConfig(),
                          "seed_qp": replace(MpcConfig(), **SEED_QP)}
    first, second = configs
    out = {name: {"model_plant": [], "closed_loop_walk": []} for name in configs}
    for _ in range(rounds):
        for name, config in configs.items():
            plant = run(config, TICKS // 2, REFERENCE_TICKS[:3])
            walk = closed_loop(config=config)
            out[name]["model_plant"].append({k: plant[k] for k in keys if k in plant})
            out[name]["closed_loop_walk"].append({k: walk[k] for k in keys if k in walk})
    ratios = {}
    for part in ("model_plant", "closed_loop_walk"):
        for k in ("median_ms", "p95_ms", "cpu_median_ms", "cpu_p95_ms"):
            ratio = [d[k] / s[k] for d, s in zip(out[first][part], out[second][part],
                                                  strict=True)]
            ratios[f"{part}_{k}"] = [round(r, 3) for r in ratio]
    return {"rounds": out, f"ratio_{first}_to_{second}": ratios}


def main():
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--compare-seed", action="store_true",
                        help="the slacked MPC against the seed's hard QP, alternating")
    parser.add_argument("--compare-before", action="store_true",
                        help="the default against the swing feedback before issue 14's fix")
    parser.add_argument("--rounds", type=int, default=2,
                        help="rounds of --compare-seed / --compare-before")
    parser.add_argument("--seed-qp", action="store_true",
                        help="benchmark the seed's hard QP instead of the default")
    args = parser.parse_args()
    load = os.getloadavg()
    if args.compare_before:
        configs = {"default": MpcConfig(), "before": replace(MpcConfig(), **BEFORE)}
        print(json.dumps({"bench": "mpc_vs_before", **compare_seed(args.rounds, configs),
                          "load_average_before_after": [round(v, 2)
                                                        for v in load + os.getloadavg()]}))
        return
    if args.compare_seed:
        print(json.dumps({"bench": "mpc_vs_seed_qp", **compare_seed(args.rounds),
                          "load_average_before_after": [round(v, 2)
                                                        for v in load + os.getloadavg()]}))
        return
    config = replace(MpcConfig(), **SEED_QP) if args.seed_qp else MpcConfig()
    figures = run(config, TICKS, REFERENCE_TICKS)
    coarse = run(replace(config, horizon_nodes=12, horizon_dt=0.04), TICKS // 2)
    walking = closed_loop(config=config)
    print(json.dumps({
        "bench": "mpc", "solver": "RTI: compiled Gauss-Newton linearisation + one QP "
        f"({figures['qp_solver']}, HPIPM {figures['qp_mode']})",
        **figures,
        "coarse_N12_dt0.04": {k: coarse[k] for k in (
            "median_ms", "p95_ms", "max_ms", "cpu_median_ms", "cpu_p95_ms", "qp_ms_median",
            "qp_iterations_median", "failures", "constraint_violation_max")},
        "closed_loop_walk": walking,
        "load_average_before_after": [round(v, 2) for v in load + os.getloadavg()],
    }))


if __name__ == "__main__":
    main()
