"""Start the MPC where the robot will be when its plan takes effect (plan latency).

A plan computed from the state at ``t`` reaches the low level only at ``t + δ``; until
then the low level runs the plans already sent. Solving from the measured state and
stamping ``t`` makes the low level execute the plan from node δ/dt on: the first,
best-informed nodes (pinned to the measurement) are never run, the sole-wrench
feed-forward (node 0) arrives δ late against the joint plan, and the controller
reacts to a state that has moved on under the committed plans.

The remedy here: predict the MPC state x = [h_com, q] over ``[t, t + δ]`` with the plans
already committed to the low level — each over the stretch of time it is the one in
force — and solve from that prediction with the plan stamped ``t + δ``, its arrival.
The prediction adds each committed plan's own predicted increment (momentum change from
its planned forces, configuration change along its planned motion) to the measured state,
so a plan's offset from the measurement cancels. Before any plan the robot is taken to
hold still.

Stamping ``t + δ`` with δ an upper quantile of the measured latency (:class:`LatencyEstimate`)
keeps the prediction right under jitter: the low level holds a plan that arrives before its
stamp until then (``sim.low_level``), so most plans take effect exactly at ``t + δ``.

Constant-velocity prediction (``q ⊕ v δ``, h unchanged) ignores the committed forces and
joint motion; it is kept as ``constant_velocity`` for comparison.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from nao_locomotion.mpc import Observation

MODES = ("none", "committed_plan", "constant_velocity")
#: How long before a new plan's arrival the committed plans are kept (s): longer than any
#: latency compensated (``LatencyEstimate.max_latency``, 0.1 s by default).
KEEP = 1.0


@dataclass(frozen=True)
class CommittedPlan:
    """What the compensation needs of a sent plan (an MpcResult's timeline).

    Attributes:
        arrival: sim time it takes effect at the low level (s).
        t0, dt: time of node 0 and node spacing (s).
        q: (N+1, nq) planned configurations of the MPC's (reduced) model.
        momentum: (N+1, 6) planned centroidal momentum (world, kg m/s, kg m²/s).
        joint_velocities: (N, nj) planned joint velocities (rad/s), piecewise constant.
    """

    arrival: float
    t0: float
    dt: float
    q: np.ndarray
    momentum: np.ndarray
    joint_velocities: np.ndarray

    @classmethod
    def of_result(cls, result, arrival: float) -> CommittedPlan:
        return cls(arrival, result.t0, result.dt, result.q.copy(), result.momentum.copy(),
                   result.joint_velocities.copy())

    def _node(self, t: float) -> tuple[int, float]:
        n = self.q.shape[0] - 1
        s = float(np.clip((t - self.t0) / self.dt, 0.0, n))
        k = min(int(np.floor(s)), n - 1)
        return k, s - k

    def state(self, model: pin.Model, t: float) -> tuple[np.ndarray, np.ndarray]:
        """(h, q) of the plan at sim time ``t`` (s), linear between nodes."""
        k, w = self._node(t)
        q = pin.interpolate(model, self.q[k], self.q[k + 1], w)
        return (1.0 - w) * self.momentum[k] + w * self.momentum[k + 1], q

    def joint_velocity(self, t: float) -> np.ndarray:
        k, _ = self._node(t)
        return self.joint_velocities[min(k, len(self.joint_velocities) - 1)]


class LatencyCompensator:
    """Predicts the MPC's initial state over the plan latency from the committed plans.

    Use: :meth:`commit` every plan handed on (with the time it takes effect),
    :meth:`predict` before solving a tick. ``model`` is the MPC's pinocchio model (the
    reduced one of ``CentroidalMPC.model``).
    """

    def __init__(self, model: pin.Model):
        self.model = model
        self.data = model.createData()
        self.reset()

    def reset(self) -> None:
        self._plans: list[CommittedPlan] = []

    def commit(self, result, arrival: float) -> None:
        """Record a plan (an MpcResult) that takes effect at ``arrival`` (s, sim time)."""
        self._plans.append(CommittedPlan.of_result(result, arrival))
        self._plans.sort(key=lambda p: p.arrival)
        # Predictions start at a measurement, at most a latency before the plan it starts:
        # without one (no compensation) nothing else would ever drop the old plans.
        self._forget_before(arrival - KEEP)

    @property
    def plans_kept(self) -> int:
        """How many committed plans are kept (bounded by :data:`KEEP`)."""
        return len(self._plans)

    def _forget_before(self, t: float) -> None:
        """Drop the plans superseded before ``t`` (s): no prediction from t on uses them."""
        while len(self._plans) > 1 and self._plans[1].arrival <= t + 1e-9:
            self._plans.pop(0)

    def _pieces(self, t: float, t_end: float) -> list[tuple[CommittedPlan, float, float]]:
        """(plan, a, b): the plan in force over [a, b], covering [t, t_end] where known."""
        self._forget_before(t)
        pieces = []
        for i, plan in enumerate(self._plans):
            a = max(plan.arrival, t)
            b = min(self._plans[i + 1].arrival, t_end) if i + 1 < len(self._plans) else t_end
            if b > a + 1e-12:
                pieces.append((plan, a, b))
        return pieces

    def predict(self, x0: np.ndarray, t: float, latency: float
                ) -> tuple[np.ndarray, np.ndarray]:
        """Reduced-model (q, v) at ``t + latency`` from the measured x0 = [h, q] at ``t``.

        The returned v reproduces the predicted momentum exactly (h = A(q) v, the only
        velocity information of the MPC state); its joint part is the committed plan's
        velocity at ``t + latency`` (zero without a plan).
        """
        m = self.model
        h, q = x0[:6].copy(), x0[6:].copy()
        v_j = np.zeros(m.nv - 6)
        for plan, a, b in self._pieces(t, t + latency):
            h_a, q_a = plan.state(m, a)
            h_b, q_b = plan.state(m, b)
            h += h_b - h_a
            q = pin.integrate(m, q, pin.difference(m, q_a, q_b))
            v_j = plan.joint_velocity(b - 1e-9)
        return q, velocity_of_momentum(m, self.data, q, h, v_j)


def compensated_start(mpc, compensator: LatencyCompensator, q: np.ndarray, v: np.ndarray,
                      t: float, latency: float) -> tuple[np.ndarray, np.ndarray, float]:
    """(q, v, t_plan): where ``mpc`` (a CentroidalMPC) starts a tick measured at ``t`` (s)
    whose plan takes effect ``latency`` s later; unchanged for no latency or a state the
    MPC refuses (its ``step`` then reports the bad state itself)."""
    if latency <= 0.0:
        return q, v, t
    try:
        x0 = mpc.initial_state(Observation(q, v))
    except ValueError:
        return q, v, t
    return (*compensator.predict(x0, t, latency), t + latency)


def velocity_of_momentum(model: pin.Model, data: pin.Data, q: np.ndarray, h: np.ndarray,
                         v_joints: np.ndarray) -> np.ndarray:
    """v = [v_b, v_j] with A(q) v = h for given joint velocities (free-flyer model)."""
    A = pin.computeCentroidalMap(model, data, q)
    v_b = np.linalg.solve(A[:, :6], h - A[:, 6:] @ v_joints)
    return np.r_[v_b, v_joints]


def constant_velocity(model: pin.Model, q: np.ndarray, v: np.ndarray, latency: float
                      ) -> tuple[np.ndarray, np.ndarray]:
    """(q ⊕ v latency, v): constant-velocity prediction (the node's former
    ``compensate_latency``), kept for comparison."""
    return pin.integrate(model, q, v * latency), v


class LatencyEstimate:
    """Running upper quantile of the measured plan latency (s), the δ to predict over.

    Args:
        window: number of recent latencies kept.
        quantile: fraction of them the estimate covers (0.75: three plans in four arrive
            before their stamp and wait for it).
        max_latency: cap (s): beyond it the estimate is stale anyway.
        resolution: the estimate is held until the quantile moves more than this (s) from
            it, then rounded up to a multiple of it (0: the quantile itself). Consecutive
            ticks then start exactly one period apart, which the MPC's preparation of the
            next tick needs (``CentroidalMPC.prepare``).
    """

    def __init__(self, window: int = 50, quantile: float = 0.75, max_latency: float = 0.1,
                 resolution: float = 0.0):
        if (window < 1 or not 0.0 <= quantile <= 1.0 or max_latency < 0.0
                or resolution < 0.0):
            raise ValueError("window >= 1, quantile in [0, 1], max_latency >= 0 and "
                             "resolution >= 0 required")
        self.window, self.quantile, self.max_latency = window, quantile, max_latency
        self.resolution = resolution
        self.reset()

    def reset(self) -> None:
        self._lags: list[float] = []
        self._value = 0.0

    def update(self, latency: float) -> None:
        """Add one measured latency (s); non-finite or negative values are ignored."""
        if not (np.isfinite(latency) and latency >= 0.0):
            return
        self._lags.append(min(float(latency), self.max_latency))
        del self._lags[:-self.window]
        q, res = float(np.quantile(self._lags, self.quantile)), self.resolution
        if res <= 0.0:
            self._value = q
        elif len(self._lags) == 1 or abs(q - self._value) > res:
            self._value = min(float(np.ceil(q / res - 1e-9)) * res, self.max_latency)

    @property
    def value(self) -> float:
        """The estimate (s); 0 before any measurement (no compensation)."""
        return self._value
