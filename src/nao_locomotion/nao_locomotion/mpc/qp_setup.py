"""The QPs a CentroidalMPC solves, from its configuration.

* ``soft_constraints`` off (the seed's hard QP): the eliminated QP, and a slacked copy
  that only classifies its failures (:mod:`~nao_locomotion.mpc.failure`);
* on: the slacked QP, after the hard one when ``elastic``;
* the full OCP QP through CasADi (``qp_solver: structured``, or HPIPM's C API unavailable:
  no gcc, …), without slacks.
"""

from __future__ import annotations

import subprocess
from dataclasses import dataclass, replace

from nao_locomotion.mpc.config import MpcConfig
from nao_locomotion.mpc.eliminated_qp import EliminatedQp
from nao_locomotion.mpc.soft_constraints import SlackPenalties
from nao_locomotion.mpc.structured_qp import StructuredQp

DIAGNOSTIC_MU0 = 1e3  #: barrier start of the slacked QP that classifies the hard QP's failures


@dataclass
class QpSet:
    """The QP of each step (``qp``), the hard one solved before it (``hard``, elastic),
    the one classifying failures (``diagnostic``), the slack weights and which QP it is."""

    qp: EliminatedQp | StructuredQp
    penalties: SlackPenalties
    note: str
    hard: EliminatedQp | None = None
    diagnostic: EliminatedQp | None = None


def build_qps(cfg: MpcConfig, ocp, N: int) -> QpSet:
    """The QPs of ``ocp`` (a CentroidalOcp) over N stages for ``cfg``."""
    penalties = SlackPenalties(cfg.slack_stance_velocity, cfg.slack_swing_velocity,
                               cfg.slack_joint_velocity, cfg.slack_joint_position,
                               stages=cfg.slack_stages)
    accept = cfg.qp_accept_tol or None
    note = cfg.qp_solver

    def eliminated(mu0, **kw) -> EliminatedQp:
        qp = EliminatedQp(N, ocp.ndx, ocp.nu, ocp.ng, max_iter=cfg.qp_max_iter,
                          tol=cfg.qp_tol, inf=cfg.bound_inf, mode=cfg.qp_mode, mu0=mu0, **kw)
        qp.input_scale[ocp.nj:] = cfg.qp_force_scale
        return qp

    if cfg.qp_solver == "eliminated":
        try:
            if not cfg.soft_constraints:
                diagnostic = eliminated(  # slacks at every stage
                    DIAGNOSTIC_MU0, penalties=replace(penalties, stages=N + 1))
                return QpSet(eliminated(None, accept_tol=accept), penalties, note,
                             diagnostic=diagnostic)
            qp = eliminated(cfg.qp_mu0 or None, penalties=penalties, accept_tol=accept)
            qp.soft_inputs[:ocp.nj] = True
            hard = eliminated(None, accept_tol=accept) if cfg.elastic else None
            return QpSet(qp, penalties, note, hard=hard)
        except (OSError, subprocess.CalledProcessError) as exc:
            note = f"structured (eliminated unavailable: {exc})"
    # The full QP keeps CasADi's preset barrier start, and has no slacks.
    return QpSet(StructuredQp(N, ocp.ndx, ocp.nu, ocp.ng, max_iter=cfg.qp_max_iter,
                              tol=cfg.qp_tol, inf=cfg.bound_inf, mode=cfg.qp_mode),
                 penalties, note)
