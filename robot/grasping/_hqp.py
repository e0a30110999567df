"""Lexicographic solve of a stack of prioritised inequality tasks (APPLE eqs. 1-4).

Level p minimises its slack ||w_p|| subject to A_p qd <= b_p + w_p while every earlier level
keeps the slack it settled for (A_i qd <= b_i + w_i*, eq. 4). Rows arrive double-sided
(lower <= A qd <= upper, the paper's stacked [-J; J] form) and are normalised to unit norm, so a
slack is the distance in qd-space to the row's hyperplane and one badly scaled task can't
dominate a level; reported slacks are converted back to the rows' own units.

Backends, chosen by measurement (bench/hqp.py on the shared 2-core dev machine, process CPU
time, median over 56 controller states of reaches to five bench objects: 5 levels, median 29
rows, 7 joints): DAQP 0.11's native hierarchical mode 0.085 ms per full hierarchy (wrapper
included); the quadprog cascade (one QP per level, earlier levels frozen at max(w*, 0) + tol)
0.32 ms. Both agree level by level on random problems (tests/grasping). DAQP is the default;
quadprog is the exact reference.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np

from .._spatial import FloatArray
from ._errors import GraspingError
from ._tasks import Rows

Backend = Literal["daqp", "quadprog"]
BACKENDS: tuple[str, ...] = ("daqp", "quadprog")
_BIG = 1e30  # DAQP's "no bound"
_ZERO_ROW = 1e-10  # rows with a smaller norm are constant: satisfied or not, no qd changes that
FREEZE_TOL = 1e-7  # >= both solvers' feasibility tolerances (DAQP primal_tol 1e-6 scaled rows)


@dataclass(frozen=True)
class HQPResult:
    qd: FloatArray  # the P-th solution of eq. 4
    slacks: tuple[FloatArray, ...]  # per level, per row: violation >= 0 in the row's units
    status: str  # "ok" or "failed: <why>"
    backend: str

    @property
    def ok(self) -> bool:
        return self.status == "ok"


def level_violation(rows: Rows, qd: FloatArray) -> FloatArray:
    """Per-row slack a solution needs: max(A qd - upper, lower - A qd, 0)."""
    if rows.m == 0:
        return np.zeros(0)
    Ax = rows.A @ qd
    return np.maximum(np.maximum(Ax - rows.upper, rows.lower - Ax), 0.0)


def _validate(levels: Sequence[Rows], n: int) -> None:
    """Shapes per level (cheap); values are checked once on the stacked rows."""
    if not isinstance(n, int | np.integer) or n < 1:
        raise GraspingError(f"number of variables must be a positive integer, got {n!r}")
    if len(levels) == 0:
        raise GraspingError("solve_hierarchy needs at least one level")
    for p, r in enumerate(levels, 1):
        m = r.lower.shape[0] if r.lower.ndim == 1 else -1
        if r.A.ndim != 2 or r.A.shape[1] != n or r.A.shape[0] != m or r.upper.shape != (m,):
            raise GraspingError(
                f"level {p} ({r.name or 'unnamed'}): expected A (m×{n}) with lower/upper (m,), got "
                f"A {r.A.shape}, lower {r.lower.shape}, upper {r.upper.shape}"
            )


def _level_of(row: int, sizes: list[int], levels: Sequence[Rows]) -> str:
    p = int(np.searchsorted(np.cumsum(sizes), row, side="right"))
    return f"level {p + 1} ({levels[p].name or 'unnamed'})"


def solve_hierarchy(
    levels: Sequence[Rows], n: int, backend: Backend = "daqp", tol: float = FREEZE_TOL
) -> HQPResult:
    """Solve eq. 4 for p = 1..P and return qd, each level's slack and a status.

    A pure function: no state between calls. Bad input (shapes, NaN, inverted bounds, unknown
    backend) raises GraspingError; a solver that fails to converge returns status "failed: ..."
    with qd = 0, which callers treat as "hold position".
    """
    if backend not in BACKENDS:
        raise GraspingError(f"unknown HQP backend {backend!r}; known: {', '.join(BACKENDS)}")
    _validate(levels, n)
    # Everything on the stacked rows at once: a handful of numpy calls instead of a handful
    # per level (per-call overhead, not arithmetic, is the cost at these sizes).
    sizes = [r.m for r in levels]
    A = np.vstack([r.A for r in levels])
    lo = np.concatenate([r.lower for r in levels])
    hi = np.concatenate([r.upper for r in levels])
    if not np.isfinite(A.sum()) or np.isnan(lo).any() or np.isnan(hi).any():
        bad = np.nonzero(~np.isfinite(A).all(axis=1) | np.isnan(lo) | np.isnan(hi))[0]
        raise GraspingError(
            f"{_level_of(int(bad[0]), sizes, levels)}: rows contain NaN or inf in A"
        )
    inverted = lo > hi
    if inverted.any():
        i = int(np.argmax(inverted))
        raise GraspingError(
            f"{_level_of(i, sizes, levels)}: a row has lower > upper (inverted bounds: "
            f"{lo[i]} > {hi[i]})"
        )
    norm = np.sqrt(np.einsum("ij,ij->i", A, A))
    keep = norm > _ZERO_ROW
    inv = 1.0 / np.where(keep, norm, 1.0)
    level_id = np.repeat(np.arange(len(levels)), sizes)[keep]
    An, lon, hin = A[keep] * inv[keep, None], lo[keep] * inv[keep], hi[keep] * inv[keep]
    kept_sizes = np.bincount(level_id, minlength=len(levels))
    if backend == "daqp":
        qd, status = _solve_daqp(An, lon, hin, kept_sizes, n)
    else:
        qd, status = _solve_quadprog(An, lon, hin, kept_sizes, n, tol)
    if status != "ok" or not np.all(np.isfinite(qd)):
        qd = np.zeros(n)
        status = status if status != "ok" else "failed: non-finite solution"
    Ax = A @ qd
    v = np.maximum(np.maximum(Ax - hi, lo - Ax), 0.0)
    return HQPResult(qd, tuple(np.split(v, np.cumsum(sizes)[:-1])), status, backend)


def _solve_daqp(
    A: FloatArray, lo: FloatArray, hi: FloatArray, sizes: np.ndarray, n: int
) -> tuple[FloatArray, str]:
    import daqp

    if A.shape[0] == 0:
        return np.zeros(n), "ok"
    lo = np.where(lo > -_BIG, lo, -_BIG)
    hi = np.where(hi < _BIG, hi, _BIG)
    # A leading empty level makes the first real level soft as well: without it DAQP treats the
    # first level as hard and returns exitflag 3 (and qd = 0) when that level is infeasible.
    # Empty levels are dropped (repeated break points).
    bp = np.concatenate([[0], np.cumsum(sizes[sizes > 0])]).astype(np.int32)
    sense = np.zeros(A.shape[0], dtype=np.int32)
    x, _, flag, _ = daqp.solve(np.eye(n), np.zeros(n), A, hi, lo, sense, break_points=bp)
    if flag not in (1, 2):  # 1: optimal, 2: optimal with soft (slack) constraints
        return np.zeros(n), f"failed: daqp exitflag {flag}"
    return np.asarray(x, dtype=float), "ok"


def _one_sided(A: FloatArray, lo: FloatArray, hi: FloatArray) -> tuple[FloatArray, FloatArray]:
    """The paper's upper-bound form G x <= h of lo <= A x <= hi (finite sides only)."""
    up, dn = np.isfinite(hi), np.isfinite(lo)
    return np.vstack([A[up], -A[dn]]), np.concatenate([hi[up], -lo[dn]])


def _solve_quadprog(
    A_all: FloatArray, lo_all: FloatArray, hi_all: FloatArray, sizes: np.ndarray, n: int, tol: float
) -> tuple[FloatArray, str]:
    import quadprog

    cuts = np.cumsum(sizes)[:-1]
    normed = zip(np.split(A_all, cuts), np.split(lo_all, cuts), np.split(hi_all, cuts), strict=True)
    frozen_G: list[FloatArray] = []
    frozen_h: list[FloatArray] = []
    x = np.zeros(n)
    eps = 1e-9  # quadprog needs a positive definite Hessian: a whisper of ||qd||^2
    for A, lo, hi in normed:
        G, h = _one_sided(A, lo, hi)
        m = G.shape[0]
        if m == 0:
            continue
        nz = n + m
        H = np.diag(np.concatenate([np.full(n, eps), np.ones(m)]))
        # quadprog: min 1/2 z'Hz - a'z  s.t.  C'z >= b.   Current level: G x - w <= h.
        C_rows = [np.hstack([-G, np.eye(m)])]
        b_rows = [-h]
        if frozen_G:
            Gf = np.vstack(frozen_G)
            C_rows.append(np.hstack([-Gf, np.zeros((Gf.shape[0], m))]))
            b_rows.append(-np.concatenate(frozen_h))
        C = np.vstack(C_rows)
        try:
            z = quadprog.solve_qp(H, np.zeros(nz), C.T, np.concatenate(b_rows), 0)[0]
        except ValueError as exc:
            return np.zeros(n), f"failed: quadprog {exc}"
        x, w = z[:n], z[n:]
        frozen_G.append(G)
        frozen_h.append(h + np.maximum(w, 0.0) + tol)
    return x, "ok"
