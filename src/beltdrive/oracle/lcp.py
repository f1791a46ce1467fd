"""The oracle's LCP solver: Lemke's algorithm from scratch, on NumPy (an independent check of
:mod:`beltdrive.engine.lcp`).

The linear complementarity problem

The linear complementarity problem LCP(A, b) is: given a square matrix ``A``
(n x n) and a vector ``b`` (n), find ``x`` such that

.. math::

    x \\ge 0, \\qquad y = A x + b \\ge 0, \\qquad x^T y = 0 .

In the belt-drive model this is Eq. 36 of the contact formulation: ``A`` comes
from a Coulomb-friction formulation, so it is generally *not* symmetric, and it
may be ill-conditioned (neighbouring contact points give nearly dependent rows).

The solver here is the textbook Lemke method with an artificial variable
``z0`` and a covering vector ``d > 0`` (default all ones), run on a dense
tableau.  It is written by hand on NumPy: one Python loop over pivots, each
pivot an in-place rank-1 update of the tableau (BLAS ``dger``).

Algorithm
---------
The augmented system ``y - A x - d z0 = b`` is held as the tableau
``T = B^{-1} [I, -A, -d | b]`` where ``B`` is the current basis.  Column
``j < n`` belongs to ``y_j``, column ``n + j`` to ``x_j``, column ``2n`` to
``z0`` and the last column is the right-hand side ``q = B^{-1} b``.  Because
the ``y`` columns start as the identity, ``T[:, :n]`` is always ``B^{-1}``;
its rows give the lexicographic tie-break.

1. If ``b >= 0`` then ``x = 0`` solves the problem (status ``"trivial"``).
2. ``z0`` enters; the row with the most negative ``b_i / d_i`` (lexicographic
   minimum of ``(b_i, e_i^T) / d_i``) leaves.  After this pivot ``q >= 0``.
3. The complement of the variable that just left enters.  Minimum-ratio test
   over rows with a positive entry in the entering column (entries
   ``<= pivot_tol * scale`` do not count); ties are broken lexicographically
   with the rows of ``B^{-1}``, which makes the choice unique and rules out
   cycling on degenerate problems.  If ``z0`` is among the tied rows it is
   chosen (this ends the run one pivot earlier).
4. Stop when ``z0`` leaves (solution), when the entering column has no
   positive entry (secondary ray, status ``"ray"``), or after
   ``max_iterations`` pivots (status ``"max_iterations"``).

The solution read from the tableau is polished: with ``alpha`` the set of
basic ``x`` variables, ``A[alpha, alpha] x_alpha = -b[alpha]`` is solved
directly (LU), which removes the round-off accumulated over many pivots.  If
the polished value fails :func:`check_solution` (e.g. a singular or badly
conditioned ``A[alpha, alpha]``), the tableau value is checked too and the one
with the better merit is kept.  ``y`` is always recomputed as
``A x + b``; tiny negative entries (``>= -check_tol`` relative) of ``x`` and
``y`` are clipped to zero, and the result is checked: a solution that fails
the check is returned with status ``"check_failed"``.

Tolerances
----------
* ``pivot_tol`` (default 1e-12): an entry of the entering column is a
  pivot candidate only if it exceeds ``pivot_tol * scale`` with
  ``scale = max(1, max|A|, max|d|)`` (the scale of the tableau's columns).
  Smaller entries are round-off of a zero and pivoting on them would blow up
  the tableau (ill-conditioned ``A``).
* Ratio ties (internal, ``_TIE_TOL = 1e-10``): row ``i`` ties with the
  minimum-ratio row when ``q_i - c_i * ratio_min <= _TIE_TOL * max|q|``, i.e.
  when the pivot would leave it at zero up to round-off.  Treating a near tie
  as a tie costs at most a ``1e-10``-relative infeasibility, far below
  ``check_tol``; missing a true (degenerate) tie because of round-off would
  lose the anti-cycling guarantee, so the tolerance errs on the large side.
* ``check_tol`` (default 1e-8): acceptance threshold of
  :func:`check_solution`; generous relative to machine precision because
  ``A`` may be ill-conditioned (errors ~ eps * cond(A)).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike
from scipy.linalg.blas import dger

from ..engine.constants import LEMKE_ITERATIONS_PER_ROW, LEMKE_PIVOT_TOL, LEMKE_TIE_TOL

__all__ = ["LCPResult", "lemke", "check_solution"]

#: Relative tolerance that decides whether two ratios in the minimum-ratio
#: test tie (see the module docstring).
_TIE_TOL = LEMKE_TIE_TOL


@dataclass(frozen=True)
class LCPResult:
    """Outcome of :func:`lemke`.

    Attributes
    ----------
    x : numpy.ndarray
        The solution (or, when ``ok`` is false, the last iterate's ``x``).
    y : numpy.ndarray
        ``A x + b`` recomputed from ``x`` (tiny negatives clipped to zero when
        the solution is accepted).
    status : str
        ``"solved"``: a solution was found by pivoting.
        ``"trivial"``: ``b >= 0``, so ``x = 0``.
        ``"ray"``: termination on a secondary ray, no solution found.
        ``"max_iterations"``: the pivot limit was reached.
        ``"check_failed"``: pivoting ended but the solution failed
        :func:`check_solution` (numerical trouble).
    iterations : int
        Number of pivots performed (the initial ``z0`` pivot included).
    residual : float
        ``max |y - (A x + b)|`` (absolute, in the units of ``b``).
    complementarity : float
        ``max |x_i y_i|`` (absolute).
    """

    x: np.ndarray
    y: np.ndarray
    status: str
    iterations: int
    residual: float
    complementarity: float

    @property
    def ok(self) -> bool:
        """True when a valid solution was returned (``solved`` or ``trivial``)."""
        return self.status in ("solved", "trivial")


def _max_abs(a: np.ndarray) -> float:
    return float(np.abs(a).max()) if a.size else 0.0


def check_solution(
    A: ArrayLike,
    b: ArrayLike,
    x: ArrayLike,
    y: ArrayLike,
    tol: float = 1e-8,
) -> tuple[bool, float, float, float]:
    """Check that ``(x, y)`` solves LCP(A, b).

    All measures are relative to the problem scale.  With
    ``sx = max(1, max|x|)`` and ``scale = 1 + max|b| + max|A| * sx`` (the size
    of the terms of ``A x + b``; equal to ``1 + max|b| + max|A|`` when
    ``|x| <= 1``):

    * violation = ``max(0, -min(x) / sx, -min(y) / scale)``
    * complementarity = ``max |x_i y_i| / (sx * scale)``
    * residual = ``max |y - (A x + b)| / scale``

    Parameters
    ----------
    A : array_like, shape (n, n)
    b : array_like, shape (n,)
    x, y : array_like, shape (n,)
        Candidate solution and slack.
    tol : float, optional
        Acceptance threshold for each of the three relative measures.

    Returns
    -------
    ok : bool
        True if all three measures are ``<= tol`` and everything is finite.
    violation : float
        Relative violation of ``x >= 0`` and ``y >= 0``.
    complementarity : float
        Relative complementarity error.
    residual : float
        Relative residual of ``y = A x + b``.
    """
    A = np.asarray(A, dtype=float)
    b = np.asarray(b, dtype=float).reshape(-1)
    x = np.asarray(x, dtype=float).reshape(-1)
    y = np.asarray(y, dtype=float).reshape(-1)
    n = b.size
    if A.shape != (n, n) or x.shape != (n,) or y.shape != (n,):
        raise ValueError(
            f"shape mismatch: A {A.shape}, b {b.shape}, x {x.shape}, y {y.shape}"
        )
    if n == 0:
        return True, 0.0, 0.0, 0.0
    if not (np.all(np.isfinite(x)) and np.all(np.isfinite(y))):
        return False, float("inf"), float("inf"), float("inf")
    sx = max(1.0, _max_abs(x))
    scale = 1.0 + _max_abs(b) + _max_abs(A) * sx
    violation = max(0.0, -float(x.min()) / sx, -float(y.min()) / scale)
    complementarity = float(np.max(np.abs(x * y))) / (sx * scale)
    residual = float(np.max(np.abs(y - (A @ x + b)))) / scale
    ok = violation <= tol and complementarity <= tol and residual <= tol
    return bool(ok), violation, complementarity, residual


def _lexmin_row(
    T: np.ndarray,
    rows: np.ndarray,
    cvals: np.ndarray,
    n: int,
    z0_row: int,
) -> int:
    """Lexicographic minimum-ratio row.

    ``rows`` are the candidate rows, ``cvals > 0`` their entries in the
    entering column.  Compares ``(q_i, B^{-1}_{i,:}) / c_i`` lexicographically,
    where ``q`` is the last column of ``T`` and ``B^{-1} = T[:, :n]``.
    Returns ``z0_row`` if it ties at the first (rhs) stage.
    """
    if rows.size == 1:
        return int(rows[0])
    # Stage -1 compares q (the last column), stage j the column j of B^{-1}; a tie at the
    # rhs stage that includes z0's row goes to z0.  Ties are tested in the column's units:
    # the pivot would leave row i at col_i - c_i * rmin.
    for stage, j in enumerate([-1, *range(n)]):
        col = T[:, j]
        v = col[rows]
        ratios = v / cvals
        k = int(ratios.argmin())
        tol = _TIE_TOL * float(np.abs(col).max())
        sel = (v - cvals * ratios[k]) <= tol
        sel[k] = True
        if np.count_nonzero(sel) == 1:
            return int(rows[k])
        rows = rows[sel]
        cvals = cvals[sel]
        if stage == 0 and z0_row >= 0 and np.any(rows == z0_row):
            return z0_row
    # Rows of B^{-1} are linearly independent, so an exact tie is impossible;
    # only reachable through round-off.  Take the smallest remaining ratio.
    return int(rows[int(np.argmin(T[rows, -1] / cvals))])


def _finish(
    A: np.ndarray,
    b: np.ndarray,
    x: np.ndarray,
    check_tol: float,
) -> tuple[np.ndarray, np.ndarray, bool, float]:
    """Clip ``x``, recompute and clip ``y``, check.  Returns (x, y, ok, merit)."""
    sx = max(1.0, _max_abs(x))
    x = np.where((x < 0.0) & (x >= -check_tol * sx), 0.0, x)
    y = A @ x + b
    scale = 1.0 + _max_abs(b) + _max_abs(A) * max(1.0, _max_abs(x))
    y = np.where((y < 0.0) & (y >= -check_tol * scale), 0.0, y)
    ok, v, c, r = check_solution(A, b, x, y, check_tol)
    return x, y, ok, max(v, c, r)


def _result(
    A: np.ndarray, b: np.ndarray, x: np.ndarray, y: np.ndarray, status: str, it: int
) -> LCPResult:
    n = b.size
    if n:
        residual = float(np.max(np.abs(y - (A @ x + b))))
        complementarity = float(np.max(np.abs(x * y)))
    else:
        residual = complementarity = 0.0
    return LCPResult(
        x=x,
        y=y,
        status=status,
        iterations=it,
        residual=residual,
        complementarity=complementarity,
    )


def lemke(
    A: ArrayLike,
    b: ArrayLike,
    *,
    covering: ArrayLike | None = None,
    max_iterations: int | None = None,
    pivot_tol: float = LEMKE_PIVOT_TOL,
    check_tol: float = 1e-8,
) -> LCPResult:
    """Solve LCP(A, b) by Lemke's complementary pivoting method.

    Finds ``x >= 0`` with ``y = A x + b >= 0`` and ``x^T y = 0``.

    Parameters
    ----------
    A : array_like, shape (n, n)
        The LCP matrix; need not be symmetric.
    b : array_like, shape (n,)
        The constant vector.
    covering : array_like, shape (n,), optional
        Covering vector ``d > 0`` of the artificial variable ``z0``
        (default: all ones).
    max_iterations : int, optional
        Maximum number of pivots (default ``50 * (n + 1)``).
    pivot_tol : float, optional
        Entries of the entering column ``<= pivot_tol * scale``,
        ``scale = max(1, max|A|, max|d|)``, are not pivot candidates.
    check_tol : float, optional
        Tolerance of the final :func:`check_solution` and of the clipping
        of tiny negative entries of ``x`` and ``y``.

    Returns
    -------
    LCPResult
        ``result.ok`` tells whether ``result.x`` is a (checked) solution.

    Raises
    ------
    ValueError
        On inconsistent shapes, non-finite data or a non-positive
        covering vector.

    Notes
    -----
    Lemke's method always terminates (anti-cycling by the lexicographic
    ratio test).  It is guaranteed to find a solution for P-matrices (unique
    solution), and for copositive-plus matrices whenever the problem is
    feasible; otherwise it may end on a secondary ray even if a solution
    exists.  For P-matrices the path is usually about ``n`` pivots (more when
    ``A`` is ill-conditioned); on general matrices it can be much longer
    (a random 59 x 59 Gaussian matrix took 4395 pivots to reach a ray), which
    is what ``max_iterations`` guards against.
    """
    A = np.asarray(A, dtype=float)
    b = np.asarray(b, dtype=float).reshape(-1)
    n = b.size
    if A.ndim != 2 or A.shape != (n, n):
        raise ValueError(f"A must be ({n}, {n}) to match b, got {A.shape}")
    if not (np.all(np.isfinite(A)) and np.all(np.isfinite(b))):
        raise ValueError("A and b must be finite")
    if covering is None:
        d = np.ones(n)
    else:
        d = np.asarray(covering, dtype=float).reshape(-1)
        if d.shape != (n,):
            raise ValueError(f"covering must have shape ({n},), got {d.shape}")
        if not (np.all(np.isfinite(d)) and np.all(d > 0.0)):
            raise ValueError("covering must be finite and strictly positive")
    if max_iterations is None:
        max_iterations = LEMKE_ITERATIONS_PER_ROW * (n + 1)

    # Trivial case (includes n == 0).
    if n == 0 or float(b.min()) >= 0.0:
        x = np.zeros(n)
        y = b.copy()
        return _result(A, b, x, y, "trivial", 0)

    # Tableau T = [I, -A, -d | b], Fortran order for the in-place BLAS update.
    m = 2 * n + 2
    T = np.zeros((n, m), order="F")
    T[:, :n] = np.eye(n)
    T[:, n : 2 * n] = -A
    T[:, 2 * n] = -d
    T[:, -1] = b
    z0 = 2 * n  # variable id (and column) of z0
    basis = np.arange(n)  # basis[i]: variable id basic in row i (y_i at start)
    thr = pivot_tol * max(1.0, _max_abs(A), _max_abs(d))
    u = np.empty(n)

    def pivot(r: int, c: int) -> None:
        nonlocal T
        prow = T[r, :] / T[r, c]
        u[:] = T[:, c]
        u[r] -= 1.0
        # T <- T - u prow^T; row r becomes prow, column c becomes e_r.
        T = dger(-1.0, u, prow, a=T, overwrite_a=1)
        T[:, c] = 0.0
        T[r, c] = 1.0

    # Initial pivot: z0 enters, lexicographic minimum of (b_i, e_i)/d_i leaves.
    all_rows = np.arange(n)
    r = _lexmin_row(T, all_rows, d, n, -1)
    pivot(r, z0)
    leaving = int(basis[r])
    basis[r] = z0
    z0_row = r
    iterations = 1
    status = "max_iterations"

    while iterations < max_iterations:
        entering = leaving + n if leaving < n else leaving - n
        col = T[:, entering]
        rows = (col > thr).nonzero()[0]
        if rows.size == 0:
            status = "ray"
            break
        r = _lexmin_row(T, rows, col[rows], n, z0_row)
        pivot(r, entering)
        leaving = int(basis[r])
        basis[r] = entering
        iterations += 1
        if leaving == z0:
            status = "solved"
            break

    # Read x from the tableau.
    q = T[:, -1]
    x = np.zeros(n)
    is_x = (basis >= n) & (basis < 2 * n)
    alpha = basis[is_x] - n
    x[alpha] = q[is_x]

    if status != "solved":
        y = A @ x + b
        return _result(A, b, x, y, status, iterations)

    # Polish: solve A[alpha, alpha] x_alpha = -b[alpha] directly on the final
    # basis (removes round-off accumulated over the pivots).  Fall back to the
    # tableau values if that fails the check; keep whichever is better.
    best = None
    if alpha.size:
        try:
            xa = np.linalg.solve(A[np.ix_(alpha, alpha)], -b[alpha])
        except np.linalg.LinAlgError:
            xa = None
        if xa is not None and np.all(np.isfinite(xa)):
            xr = np.zeros(n)
            xr[alpha] = xa
            best = _finish(A, b, xr, check_tol)
    if best is None or not best[2]:
        cand = _finish(A, b, x, check_tol)
        if best is None or cand[2] or cand[3] < best[3]:
            best = cand
    x, y, ok, _ = best
    return _result(A, b, x, y, "solved" if ok else "check_failed", iterations)
