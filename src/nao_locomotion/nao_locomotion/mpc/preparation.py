"""The real-time iteration's split of a tick: preparation before the estimate, feedback after.

Diehl's real-time iteration does the part of a Gauss-Newton step that needs no measurement
while the controller would otherwise wait for one. In this OCP node 0 is the estimate,
pinned, and stage k ≥ 1 of the linearisation depends only on the plan and the stage
parameters. So once a plan is sent, :meth:`CentroidalMPC.prepare
<nao_locomotion.mpc.controller.CentroidalMPC.prepare>` readies the tick one control period
later:

1. the plan shifted to that tick (node 0 its own prediction);
2. stage parameters from the schedule aligned to that tick (its last node repeated), the
   last command and the state the plan predicts there, as the estimate: the references
   do not see the estimate of that tick (its node 0 does);
3. the linearisation of the whole horizon and the elimination of stages 1 … N-1
   (:class:`~nao_locomotion.mpc.stage_reduction.StageReduction`).

When the tick's estimate and schedule arrive, the feedback phase takes the prepared stage
parameters if the schedule is the one expected, else recomputes them from the real one
(the same predicted state and command), adds node 0's height and tilt feedback from the
new estimate, and redoes, stage by stage, what changed: stage 0 always (the new
estimate), and every stage whose parameters differ from the prepared ones (a phase change
entering the horizon's end, a touchdown; the whole horizon's linearisation when many
changed, but the elimination of those stages alone). HPIPM then solves. The result is the
Gauss-Newton step the full tick would take from references made from the state the last
plan predicted. A tick at another time than prepared is solved in full.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from nao_locomotion.gait.contact_schedule import ContactSchedule
from nao_locomotion.mpc.references import ReferenceState

#: A tick within this of the prepared time (s) is the prepared tick (stamps are in ns).
TIME_TOL = 1e-6
#: Stage parameters closer than this (SI units) to the prepared ones are the same: the
#: swing height reference is a running sum, whose rounding differs with the node it
#: starts at (1e-18 m).
PARAM_TOL = 1e-9
#: Past this many changed stages the horizon's linearisation is called again rather than
#: one stage's that often (about 0.09 ms a stage against 1.8 ms for all 25).
PER_STAGE_LIMIT = 8


@dataclass
class Preparation:
    """What the preparation phase made for the tick at ``t``.

    Attributes:
        t: the tick's time (s, node 0).
        X / U: the shifted plan (N+1, nx) / (N, nu), node 0 predicted.
        schedule: the schedule it expected (the last one aligned to ``t``).
        params: (N+1, N_PARAM) stage parameters it was linearised with, but node 0's
            height and tilt feedback (the estimate's, at the tick).
        stage_bounds: the schedule's unshifted stage bounds.
        blocks: the linearisation's stage blocks (valid until the next full one).
        reductions: ``id(qp)`` -> the reduction of stages 1 … N-1 for each QP solved.
        reference_states: the reference generator's memory before and after ``params``.
        footholds: the footholds ``params`` place (2, 3).
        command / measurement: the command and ``(com, com velocity, yaw, soles)`` the
            references were made from (the last command, the state the plan predicts).
        time: wall time it took (s).
    """

    t: float
    X: np.ndarray
    U: np.ndarray
    schedule: ContactSchedule
    params: np.ndarray
    stage_bounds: tuple
    blocks: dict
    reductions: dict
    reference_states: tuple[ReferenceState | None, ReferenceState | None]
    footholds: np.ndarray
    command: np.ndarray
    measurement: tuple[np.ndarray, np.ndarray, float, tuple]
    time: float = 0.0

    def matches(self, t: float, sqp_iterations: int) -> bool:
        """Whether a tick at ``t`` taking ``sqp_iterations`` can use this preparation."""
        return sqp_iterations <= 1 and abs(t - self.t) <= TIME_TOL

    def expected(self, schedule: ContactSchedule) -> bool:
        """Whether ``schedule`` gives the prepared stage parameters: the same flags at every
        node and swing references at nodes 0 … N-1 (node N's enter only its terminal
        cost, which does not read them)."""
        a, b = schedule, self.schedule
        return (np.array_equal(a.contact, b.contact)
                and np.allclose(a.swing_vz[:-1], b.swing_vz[:-1], rtol=0.0, atol=PARAM_TOL)
                and np.allclose(a.swing_progress[:-1], b.swing_progress[:-1], rtol=0.0,
                                atol=PARAM_TOL))

    def changed_stages(self, params: np.ndarray) -> tuple[np.ndarray, bool]:
        """((N+1,) stages 0 … N-1 to linearise and eliminate again, whether the terminal
        node changed) for the tick's stage parameters ``params``."""
        differ = np.any(np.abs(params - self.params) > PARAM_TOL, axis=1)
        redo = differ.copy()
        redo[0] = True
        redo[-1] = False
        return redo, bool(differ[-1])

    @staticmethod
    def per_stage(redo: np.ndarray) -> bool:
        """Whether to linearise the ``redo`` stages one by one (else the whole horizon)."""
        return int(redo.sum()) <= PER_STAGE_LIMIT


def copy_reference_state(state: ReferenceState | None) -> ReferenceState | None:
    return None if state is None else ReferenceState(
        state.com_xy.copy(), state.yaw, state.t, state.capture.copy(),
        None if state.floor is None else state.floor.copy(), state.offset_mean.copy())
