"""HPIPM's OCP-QP interior-point solver called through its C API (ctypes).

CasADi's ``conic("hpipm")`` fixes every stage size when it is built and passes every
variable bound (±``inf`` stands for "none"). The condensed stage QPs of
:mod:`~nao_locomotion.mpc.eliminated_qp` change size with the contact schedule each tick,
and have one-sided bounds; HPIPM itself takes per-stage sizes, index sets of the bounded
variables and masks for the absent sides. This module calls the ``libhpipm`` shipped
inside the casadi wheel (a generic BLASFEO build), or the one in the directory named by
``NAO_MPC_HPIPM_DIR`` (which must hold ``libblasfeo.so`` and ``libhpipm.so``).

Stage k of the QP (k = 0 … N; no input, rows or dynamics at N):

    min Σ ½ [x; u]ᵀ [[Q, Sᵀ], [S, R]] [x; u] + qᵀ x + rᵀ u
    s.t. x_{k+1} = A x_k + B u_k + b,  lbx ≤ x[idxbx] ≤ ubx,  lbu ≤ u[idxbu] ≤ ubu,
         lg ≤ C x + D u ≤ ug          (a bound of ±inf is absent)
"""

from __future__ import annotations

import ctypes
import os
import pathlib
from dataclasses import dataclass, field

import numpy as np

MODES = {"speed_abs": 0, "speed": 1, "balance": 2, "robust": 3}
_P, _I = ctypes.c_void_p, ctypes.c_int


def _library_dir() -> pathlib.Path:
    custom = os.environ.get("NAO_MPC_HPIPM_DIR")
    if custom:
        return pathlib.Path(custom)
    import casadi

    return pathlib.Path(casadi.__file__).parent


def _load():
    directory = _library_dir()
    ctypes.CDLL(str(directory / "libblasfeo.so"), mode=ctypes.RTLD_GLOBAL)
    lib = ctypes.CDLL(str(directory / "libhpipm.so"))
    for name in ("d_ocp_qp_dim_memsize",):
        getattr(lib, name).argtypes, getattr(lib, name).restype = [_I], ctypes.c_size_t
    for name in ("d_ocp_qp_memsize", "d_ocp_qp_sol_memsize", "d_ocp_qp_ipm_arg_memsize"):
        getattr(lib, name).argtypes, getattr(lib, name).restype = [_P], ctypes.c_size_t
    lib.d_ocp_qp_ipm_ws_memsize.argtypes = [_P, _P]
    lib.d_ocp_qp_ipm_ws_memsize.restype = ctypes.c_size_t
    for name in ("dim", "", "sol", "ipm_arg", "ipm_ws"):
        fn = getattr(lib, f"d_ocp_qp_{name}_strsize" if name else "d_ocp_qp_strsize")
        fn.restype = ctypes.c_size_t
    lib.d_ocp_qp_dim_create.argtypes = [_I, _P, _P]
    for name in ("nx", "nu", "nbx", "nbu", "ng"):
        getattr(lib, f"d_ocp_qp_dim_set_{name}").argtypes = [_I, _I, _P]
    for name in ("d_ocp_qp_create", "d_ocp_qp_sol_create", "d_ocp_qp_ipm_arg_create"):
        getattr(lib, name).argtypes = [_P, _P, _P]
    lib.d_ocp_qp_ipm_ws_create.argtypes = [_P, _P, _P, _P]
    for name in STAGE_FIELDS + tuple(f"{b}_mask" for b in BOUNDS):
        getattr(lib, f"d_ocp_qp_set_{name}").argtypes = [_I, _P, _P]
    lib.d_ocp_qp_ipm_arg_set_default.argtypes = [_I, _P]
    for name in ("iter_max", "tol_stat", "tol_eq", "tol_ineq", "tol_comp", "warm_start",
                 "reg_prim"):
        getattr(lib, f"d_ocp_qp_ipm_arg_set_{name}").argtypes = [_P, _P]
    lib.d_ocp_qp_ipm_solve.argtypes = [_P, _P, _P, _P]
    for name in ("status", "iter"):
        getattr(lib, f"d_ocp_qp_ipm_get_{name}").argtypes = [_P, _P]
    for name in ("x", "u"):
        getattr(lib, f"d_ocp_qp_sol_get_{name}").argtypes = [_I, _P, _P]
    return lib


BOUNDS = ("lbx", "ubx", "lbu", "ubu", "lg", "ug")
STAGE_FIELDS = ("A", "B", "b", "Q", "S", "R", "q", "r", "idxbx", "idxbu", "C", "D", *BOUNDS)


@dataclass
class Stage:
    """One stage of the QP; matrices as numpy arrays in their natural (row, col) shape."""

    Q: np.ndarray
    q: np.ndarray
    R: np.ndarray | None = None
    S: np.ndarray | None = None
    r: np.ndarray | None = None
    A: np.ndarray | None = None
    B: np.ndarray | None = None
    b: np.ndarray | None = None
    idxbx: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int32))
    lbx: np.ndarray = field(default_factory=lambda: np.zeros(0))
    ubx: np.ndarray = field(default_factory=lambda: np.zeros(0))
    idxbu: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int32))
    lbu: np.ndarray = field(default_factory=lambda: np.zeros(0))
    ubu: np.ndarray = field(default_factory=lambda: np.zeros(0))
    C: np.ndarray | None = None
    D: np.ndarray | None = None
    lg: np.ndarray = field(default_factory=lambda: np.zeros(0))
    ug: np.ndarray = field(default_factory=lambda: np.zeros(0))

    @property
    def nx(self) -> int:
        return self.Q.shape[0]

    @property
    def nu(self) -> int:
        return 0 if self.R is None else self.R.shape[0]


class _Buffer:
    """Growable byte buffer handed to HPIPM's ``*_create`` (HPIPM aligns inside)."""

    def __init__(self):
        self.array = np.zeros(0, dtype=np.uint8)

    def at_least(self, size: int) -> int:
        if self.array.size < size:
            self.array = np.zeros(int(size * 1.5) + 64, dtype=np.uint8)
        return self.array.ctypes.data


class HpipmOcpSolver:
    """Solve stage-wise QPs of horizon N with HPIPM (sizes may change every call).

    Args:
        horizon: N. mode: HPIPM's preset ("speed_abs", "speed", "balance", "robust").
        max_iter / tol: iteration cap and tolerance of all four residuals.
    """

    def __init__(self, horizon: int, *, mode: str = "balance", max_iter: int = 50,
                 tol: float = 1e-6):
        self.N, self.mode, self.max_iter, self.tol = horizon, MODES[mode], max_iter, tol
        self.lib = lib = _load()
        self._struct = {name: np.zeros(getattr(
            lib, f"d_ocp_qp_{name}_strsize" if name else "d_ocp_qp_strsize")() + 64,
            dtype=np.uint8) for name in ("dim", "", "sol", "ipm_arg", "ipm_ws")}
        self._ptr = {name: a.ctypes.data for name, a in self._struct.items()}
        self._mem = {name: _Buffer() for name in self._struct}
        self._keep = []

    def _arr(self, a, dtype=np.float64) -> int:
        a = np.ascontiguousarray(a, dtype=dtype)
        self._keep.append(a)
        return a.ctypes.data

    def _mat(self, m) -> int:
        return self._arr(np.asarray(m).T)  # column-major, as HPIPM reads it

    def solve(self, stages: list[Stage]):
        """(xs, us, status, iterations): per-stage solutions, HPIPM status (0 = success)."""
        lib, p, N = self.lib, self._ptr, self.N
        self._keep = []
        dim = p["dim"]
        lib.d_ocp_qp_dim_create(N, dim, self._mem["dim"].at_least(lib.d_ocp_qp_dim_memsize(N)))
        for k, st in enumerate(stages):
            lib.d_ocp_qp_dim_set_nx(k, st.nx, dim)
            lib.d_ocp_qp_dim_set_nu(k, st.nu, dim)
            lib.d_ocp_qp_dim_set_nbx(k, len(st.idxbx), dim)
            lib.d_ocp_qp_dim_set_nbu(k, len(st.idxbu), dim)
            lib.d_ocp_qp_dim_set_ng(k, len(st.lg), dim)
        qp, sol, arg, ws = p[""], p["sol"], p["ipm_arg"], p["ipm_ws"]
        lib.d_ocp_qp_create(dim, qp, self._mem[""].at_least(lib.d_ocp_qp_memsize(dim)))
        lib.d_ocp_qp_sol_create(dim, sol, self._mem["sol"].at_least(lib.d_ocp_qp_sol_memsize(dim)))
        lib.d_ocp_qp_ipm_arg_create(dim, arg, self._mem["ipm_arg"].at_least(
            lib.d_ocp_qp_ipm_arg_memsize(dim)))
        lib.d_ocp_qp_ipm_arg_set_default(self.mode, arg)
        iter_max, tol = ctypes.c_int(self.max_iter), ctypes.c_double(self.tol)
        lib.d_ocp_qp_ipm_arg_set_iter_max(ctypes.byref(iter_max), arg)
        for name in ("tol_stat", "tol_eq", "tol_ineq", "tol_comp"):
            getattr(lib, f"d_ocp_qp_ipm_arg_set_{name}")(ctypes.byref(tol), arg)
        lib.d_ocp_qp_ipm_ws_create(dim, arg, ws, self._mem["ipm_ws"].at_least(
            lib.d_ocp_qp_ipm_ws_memsize(dim, arg)))
        for k, st in enumerate(stages):
            self._set_stage(k, st, qp)
        lib.d_ocp_qp_ipm_solve(qp, sol, arg, ws)
        status, iters = ctypes.c_int(), ctypes.c_int()
        lib.d_ocp_qp_ipm_get_status(ws, ctypes.byref(status))
        lib.d_ocp_qp_ipm_get_iter(ws, ctypes.byref(iters))
        xs, us = [], []
        for k, st in enumerate(stages):
            x, u = np.zeros(st.nx), np.zeros(st.nu)
            lib.d_ocp_qp_sol_get_x(k, sol, x.ctypes.data)
            lib.d_ocp_qp_sol_get_u(k, sol, u.ctypes.data)
            xs.append(x), us.append(u)
        self._keep = []
        return xs, us, status.value, iters.value

    def _set_stage(self, k: int, st: Stage, qp: int):
        lib = self.lib
        lib.d_ocp_qp_set_Q(k, self._mat(st.Q), qp)
        lib.d_ocp_qp_set_q(k, self._arr(st.q), qp)
        if st.nu:
            lib.d_ocp_qp_set_R(k, self._mat(st.R), qp)
            lib.d_ocp_qp_set_r(k, self._arr(st.r), qp)
            if st.nx:
                lib.d_ocp_qp_set_S(k, self._mat(st.S), qp)
        if st.A is not None:
            if st.nx:
                lib.d_ocp_qp_set_A(k, self._mat(st.A), qp)
            if st.nu:
                lib.d_ocp_qp_set_B(k, self._mat(st.B), qp)
            lib.d_ocp_qp_set_b(k, self._arr(st.b), qp)
        for idx, lo, hi, kind in ((st.idxbx, st.lbx, st.ubx, "x"), (st.idxbu, st.lbu, st.ubu, "u"),
                                  (None, st.lg, st.ug, "g")):
            if not len(lo):
                continue
            if idx is not None:
                getattr(lib, f"d_ocp_qp_set_idxb{kind}")(k, self._arr(idx, np.int32), qp)
            if kind == "g":
                if st.nx:
                    lib.d_ocp_qp_set_C(k, self._mat(st.C), qp)
                if st.nu:
                    lib.d_ocp_qp_set_D(k, self._mat(st.D), qp)
            name_lo, name_hi = ("lg", "ug") if kind == "g" else (f"lb{kind}", f"ub{kind}")
            for name, bound in ((name_lo, lo), (name_hi, hi)):
                bound = np.asarray(bound, dtype=float)
                finite = np.isfinite(bound)
                getattr(lib, f"d_ocp_qp_set_{name}")(k, self._arr(np.where(finite, bound, 0.0)),
                                                     qp)
                if not finite.all():
                    getattr(lib, f"d_ocp_qp_set_{name}_mask")(k, self._arr(finite * 1.0), qp)
