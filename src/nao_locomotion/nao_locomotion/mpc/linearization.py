"""The Gauss-Newton linearisation of the OCP along a plan, as stage blocks of the QP.

One compiled, mapped CasADi function evaluates all N stages at once; the terminal node and
single stages (the real-time iteration's feedback phase, :mod:`~nao_locomotion.mpc.preparation`)
have functions of their own. Blocks are per stage: ``A`` (N, ndx, ndx), ``B`` (N, ndx, nu),
``b`` (N, ndx), ``C`` (N, ng, ndx), ``D`` (N, ng, nu), ``c`` (N, ng), ``Q`` (N+1, ndx, ndx),
``S`` (N, nu, ndx), ``R`` (N, nu, nu), ``qx`` (N+1, ndx), ``qu`` (N, nu), ``cost`` (N, 1).
"""

from __future__ import annotations

import numpy as np

from nao_locomotion.mpc.compiled import BufferedFunction, compiled_map


class Linearization:
    """Stage blocks of ``ocp`` (a CentroidalOcp) over a horizon of N stages.

    Args:
        compile: compile the per-stage function to C (see :func:`compiled_map`).
    """

    def __init__(self, ocp, horizon: int, compile: bool = True):
        self.ocp, self.N = ocp, horizon
        self._horizon = BufferedFunction(compiled_map(ocp.f_linearize, horizon, compile))
        self._stage = BufferedFunction(compiled_map(ocp.f_linearize, 1, compile))
        self._terminal = BufferedFunction(ocp.f_linearize_terminal)
        f = ocp.f_linearize  # (name, rows, columns per stage) of each output
        self._layout = [(f.name_out(i), f.size1_out(i), f.size2_out(i))
                        for i in range(f.n_out())]

    def horizon(self, X, U, P) -> tuple[dict, float]:
        """(stage blocks, cost) of the QP at the plan X (N+1, nx), U (N, nu) with stage
        parameters P (N+1, N_PARAM).

        The matrices other than Q are views into the function's output buffers (a
        transposed copy of ~1 MB per tick saved): valid until the next call.
        """
        N, ndx = self.N, self.ocp.ndx
        out = self._horizon(X[:N].T, U.T, X[1:].T, P[:N].T)
        q_n, qx_n, cost_n = self._terminal(X[N], P[N])
        blocks: dict[str, np.ndarray] = {}
        for (name, rows, cols), flat in zip(self._layout, out, strict=True):
            # Column-major (rows, N * cols): stage k's block is the k-th run of rows * cols.
            if cols == 1:
                blocks[name] = flat.reshape(N, rows).copy()
            elif name == "Q":  # with the terminal block as stage N
                blocks[name] = np.empty((N + 1, rows, cols))
                blocks[name][:N] = flat.reshape(N, cols, rows).transpose(0, 2, 1)
                blocks[name][N] = q_n.reshape(ndx, ndx)
            else:
                blocks[name] = flat.reshape(N, cols, rows).transpose(0, 2, 1)
        blocks["qx"] = np.vstack([blocks["qx"], qx_n])
        cost = float(blocks["cost"].sum() + cost_n[0])
        return blocks, cost

    def stages(self, blocks: dict, X, U, P, stages: np.ndarray, terminal: bool) -> None:
        """Linearise again, in place in ``blocks``, the stages ``stages`` (N+1,) marks and,
        with ``terminal``, the terminal node."""
        for k in np.flatnonzero(stages[:self.N]):
            out = self._stage(X[k], U[k], X[k + 1], P[k])
            for (name, rows, cols), flat in zip(self._layout, out, strict=True):
                blocks[name][k] = flat.reshape(rows) if cols == 1 else flat.reshape(cols, rows).T
        if terminal:
            q_n, qx_n, _ = self._terminal(X[self.N], P[self.N])
            blocks["Q"][self.N] = q_n.reshape(self.ocp.ndx, self.ocp.ndx)
            blocks["qx"][self.N] = qx_n
