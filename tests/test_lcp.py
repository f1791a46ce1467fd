"""Tests of the LCP solvers: the oracle's Lemke (beltdrive.oracle.lcp) and the engine's warm start.

Tolerances used here, and why
-----------------------------
* ``BRUTE_TOL = 1e-9``: a complementary basis found by enumeration is accepted
  when ``x >= -tol``, ``y >= -tol`` and ``|x_i y_i| <= tol`` (relative to
  ``1 + max|x|``).  The test problems are well scaled (entries O(1),
  condition numbers <= ~1e4), so round-off in the small dense solves is
  ~1e-13; 1e-9 leaves a wide margin yet is far below any genuine violation.
* ``X_RTOL = 1e-9``: P-matrix solutions are unique, so Lemke's ``x`` must
  equal the brute-force ``x`` up to round-off, measured as
  ``max|dx| / (1 + max|x|)``.  Both are solves of the same principal
  subsystem, so they agree to ~1e-14 in practice.
* ``check_tol = 1e-8`` (the library default) for :func:`check_solution`.
* The ill-conditioned case (cond ~ 5e9) compares with ``1e-6``: the solution
  itself is only determined to ~eps * cond ~ 1e-6.
"""

from __future__ import annotations

import numpy as np
import pytest

from beltdrive.oracle.lcp import LCPResult, check_solution, lemke

BRUTE_TOL = 1e-9
X_RTOL = 1e-9


# --------------------------------------------------------------------------
# helpers
# --------------------------------------------------------------------------


def brute_force(A: np.ndarray, b: np.ndarray, tol: float = BRUTE_TOL) -> list[np.ndarray]:
    """All solutions found by enumerating the 2^n complementary bases."""
    n = b.size
    sols: list[np.ndarray] = []
    for mask in range(1 << n):
        alpha = [i for i in range(n) if (mask >> i) & 1]
        x = np.zeros(n)
        if alpha:
            sub = A[np.ix_(alpha, alpha)]
            if np.linalg.cond(sub) > 1e12:
                continue
            x[alpha] = np.linalg.solve(sub, -b[alpha])
        y = A @ x + b
        sx = 1.0 + np.abs(x).max()
        if x.min() >= -tol * sx and y.min() >= -tol * sx and np.abs(x * y).max() <= tol * sx:
            if not any(np.abs(x - s).max() <= 1e-7 * sx for s in sols):
                sols.append(x)
    return sols


def naive_lemke(A: np.ndarray, b: np.ndarray, max_iterations: int = 100) -> str:
    """Lemke with a plain minimum-ratio test (ties -> lowest row index, but z0
    preferred) and no lexicographic rule.  Returns "solved", "ray" or "cycle"
    (a (basis, entering variable) state repeats)."""
    n = b.size
    T = np.hstack([np.eye(n), -A, -np.ones((n, 1)), b[:, None]]).astype(float)
    basis = list(range(n))

    def pivot(r: int, c: int) -> None:
        T[r] /= T[r, c]
        for i in range(n):
            if i != r:
                T[i] -= T[i, c] * T[r]

    r = int(np.argmin(b))
    pivot(r, 2 * n)
    leaving, basis[r] = basis[r], 2 * n
    seen = set()
    for _ in range(max_iterations):
        entering = leaving + n if leaving < n else leaving - n
        state = (tuple(basis), entering)
        if state in seen:
            return "cycle"
        seen.add(state)
        col = T[:, entering]
        rows = [i for i in range(n) if col[i] > 1e-9]
        if not rows:
            return "ray"
        ratios = [T[i, -1] / col[i] for i in rows]
        rmin = min(ratios)
        ties = [i for i, rat in zip(rows, ratios) if rat <= rmin + 1e-9]
        r = ties[0]
        if basis.index(2 * n) in ties:
            r = basis.index(2 * n)
        pivot(r, entering)
        leaving, basis[r] = basis[r], entering
        if leaving == 2 * n:
            return "solved"
    return "max_iterations"


def assert_valid(A: np.ndarray, b: np.ndarray, res: LCPResult) -> None:
    assert isinstance(res, LCPResult)
    assert res.ok, res
    ok, viol, comp, resid = check_solution(A, b, res.x, res.y)
    assert ok, (viol, comp, resid)
    assert res.x.min() >= 0.0 and res.y.min() >= 0.0  # tiny negatives clipped
    np.testing.assert_allclose(res.y, A @ res.x + b, rtol=0, atol=1e-8 * (1 + np.abs(b).max()))


def rel_err(x: np.ndarray, ref: np.ndarray) -> float:
    return float(np.abs(x - ref).max() / (1.0 + np.abs(ref).max()))


def p_matrix(rng: np.random.Generator, n: int, kind: str) -> np.ndarray:
    if kind == "spd":  # symmetric positive definite
        M = rng.standard_normal((n, n))
        return M @ M.T + 0.1 * np.eye(n)
    if kind == "diagdom":  # non-symmetric, strictly diagonally dominant, positive diagonal
        R = rng.standard_normal((n, n))
        return R + np.diag(np.abs(R).sum(axis=1) + 0.1 * rng.uniform(0.5, 2.0, n))
    if kind == "pd_nonsym":  # SPD + skew: x^T A x > 0 but A != A^T
        M = rng.standard_normal((n, n))
        S = rng.standard_normal((n, n))
        return M @ M.T + 0.1 * np.eye(n) + (S - S.T)
    raise ValueError(kind)


def friction_lcp(rng: np.random.Generator, m: int) -> tuple[np.ndarray, np.ndarray]:
    """Small Coulomb-friction-like LCP with the block structure
    [[N, -W, 0], [-W^T, T, I], [2 mu, -I, 0]], N and T SPD (taken from one
    SPD matrix K = [[N, -W], [-W^T, T]])."""
    M = rng.standard_normal((2 * m, 2 * m))
    K = M @ M.T + 0.05 * np.eye(2 * m)
    N, W, Tt = K[:m, :m], -K[:m, m:], K[m:, m:]
    mu = np.diag(rng.uniform(0.1, 0.8, m))
    Z, I = np.zeros((m, m)), np.eye(m)
    A = np.block([[N, -W, Z], [-W.T, Tt, I], [2.0 * mu, -I, Z]])
    b = np.concatenate([rng.standard_normal(m), rng.standard_normal(m), np.zeros(m)])
    return A, b


# --------------------------------------------------------------------------
# agreement with brute force on P-matrices
# --------------------------------------------------------------------------


@pytest.mark.parametrize("kind", ["spd", "diagdom", "pd_nonsym"])
def test_p_matrix_matches_brute_force(kind: str) -> None:
    rng = np.random.default_rng({"spd": 1, "diagdom": 2, "pd_nonsym": 3}[kind])
    count = 0
    for n in range(1, 9):
        for _ in range(9):  # 3 kinds x 8 sizes x 9 = 216 problems
            A = p_matrix(rng, n, kind)
            b = rng.standard_normal(n) * rng.choice([1e-3, 1.0, 1e3])
            sols = brute_force(A, b)
            assert len(sols) == 1  # P-matrix: unique solution
            res = lemke(A, b)
            assert_valid(A, b, res)
            assert rel_err(res.x, sols[0]) <= X_RTOL
            if np.all(b >= 0):
                assert res.status == "trivial"
            count += 1
    assert count == 72


def test_covering_vector_does_not_change_p_matrix_solution() -> None:
    rng = np.random.default_rng(11)
    for n in (3, 6, 8):
        A = p_matrix(rng, n, "diagdom")
        b = rng.standard_normal(n)
        ref = brute_force(A, b)[0]
        for d in (np.ones(n), rng.uniform(0.1, 10.0, n)):
            res = lemke(A, b, covering=d)
            assert_valid(A, b, res)
            assert rel_err(res.x, ref) <= X_RTOL


def test_ill_conditioned_nearly_dependent_rows() -> None:
    # Neighbouring contact points: a smooth kernel over closely spaced points
    # gives nearly dependent rows.  A = K + 1e-9 (I + skew) is positive
    # definite (a non-symmetric P-matrix) with condition number ~5e9.
    n = 8
    s = np.linspace(0.0, 1.0, n)
    K = np.exp(-((s[:, None] - s[None, :]) / 1.0) ** 2)
    for seed in range(8):
        rng = np.random.default_rng(seed)
        S = rng.standard_normal((n, n))
        A = K + 1e-9 * np.eye(n) + 1e-9 * (S - S.T)
        assert np.linalg.cond(A) > 1e9
        # planted solution (unique, since A is a P-matrix)
        x0 = np.where(rng.random(n) < 0.6, rng.uniform(0.5, 1.0, n), 0.0)
        y0 = np.where(x0 == 0.0, rng.uniform(0.0, 1.0, n), 0.0)
        b = y0 - A @ x0
        res = lemke(A, b)
        assert_valid(A, b, res)
        assert rel_err(res.x, x0) <= 1e-6
        sols = brute_force(A, b, tol=1e-7)
        assert len(sols) == 1
        assert rel_err(res.x, sols[0]) <= 1e-6


# --------------------------------------------------------------------------
# degenerate problems
# --------------------------------------------------------------------------


def test_classic_cycling_example() -> None:
    # Degenerate vertex: after the first pivot the rhs is (1, 0, 0) and the
    # plain ratio test (lowest-index tie-break) cycles through the bases
    # {z0,y2,x1} -> {z0,x3,x1} -> {z0,x2,x1} -> {z0,y3,x1} -> {z0,y2,x1} ...
    A = np.array([[-1.0, 1.0, 2.0], [2.0, 2.0, 0.0], [-2.0, 0.0, 1.0]])
    b = np.array([-1.0, -1.0, -1.0])
    assert naive_lemke(A, b) == "cycle"
    res = lemke(A, b)
    assert res.status == "solved"
    assert_valid(A, b, res)
    sols = brute_force(A, b)
    assert len(sols) == 1
    np.testing.assert_allclose(res.x, [0.0, 0.5, 1.0], atol=1e-12)
    assert res.iterations <= 10


@pytest.mark.parametrize(
    "A, b",
    [
        # all initial ratios tie
        (np.eye(4), -np.ones(4)),
        (np.ones((3, 3)) + np.eye(3), -np.ones(3)),
        # zeros in b, P-matrix
        (np.array([[2.0, 1, 0, 0], [1, 2, 1, 0], [0, 1, 2, 1], [0, 0, 1, 2]]),
         np.array([0.0, -1.0, 0.0, -1.0])),
        # duplicated rows and columns (PSD, singular): x1 + x2 = 1 non-unique
        (np.array([[1.0, 1, 0], [1, 1, 0], [0, 0, 1]]), np.array([-1.0, -1.0, 0.0])),
        # duplicated contact with a friction-like coupling, repeated ratios
        (np.array([[2.0, 2, -1, -1], [2, 2, -1, -1], [1, 1, 1, 1], [1, 1, 1, 1]]),
         np.array([-1.0, -1.0, 0.0, 0.0])),
        # b = 0 (trivial)
        (np.array([[0.0, -1], [1, 0]]), np.zeros(2)),
    ],
)
def test_degenerate_instances(A: np.ndarray, b: np.ndarray) -> None:
    res = lemke(A, b)
    assert res.status in ("solved", "trivial")
    assert_valid(A, b, res)


def test_degenerate_planted_psd_problems() -> None:
    # Integer PSD (A = G G^T + skew, hence copositive-plus) low-rank matrices
    # with a planted complementary solution in which x_i = y_i = 0 for many i
    # (degenerate).  The LCP is feasible, so Lemke must solve it.
    rng = np.random.default_rng(7)
    n_solved = 0
    for _ in range(60):
        n = int(rng.integers(2, 9))
        k = int(rng.integers(1, n + 1))
        G = rng.integers(-2, 3, (n, k)).astype(float)
        S = rng.integers(-1, 2, (n, n)).astype(float)
        A = G @ G.T + (S - S.T)
        kind = rng.integers(0, 3, n)  # 0: x>0, 1: y>0, 2: both zero
        x0 = np.where(kind == 0, rng.integers(1, 3, n), 0).astype(float)
        y0 = np.where(kind == 1, rng.integers(1, 3, n), 0).astype(float)
        b = y0 - A @ x0
        res = lemke(A, b)
        assert res.status in ("solved", "trivial"), res
        assert_valid(A, b, res)
        n_solved += res.status == "solved"
    assert n_solved > 20


# --------------------------------------------------------------------------
# no solution, trivial, n = 0
# --------------------------------------------------------------------------


@pytest.mark.parametrize(
    "A, b",
    [
        (np.array([[-1.0]]), np.array([-1.0])),
        (-np.eye(3) - 0.1 * np.ones((3, 3)), np.array([-1.0, -2.0, -0.5])),
        # skew (copositive-plus) and infeasible: y2 = -x1 - 1 < 0
        (np.array([[0.0, 1.0], [-1.0, 0.0]]), np.array([-1.0, -1.0])),
    ],
)
def test_no_solution_reports_ray(A: np.ndarray, b: np.ndarray) -> None:
    assert brute_force(A, b) == []
    res = lemke(A, b)
    assert res.status == "ray"
    assert not res.ok
    assert res.x.shape == b.shape and res.y.shape == b.shape


def test_nonnegative_b_is_trivial() -> None:
    rng = np.random.default_rng(3)
    A = rng.standard_normal((5, 5))
    b = np.abs(rng.standard_normal(5))
    b[2] = 0.0
    res = lemke(A, b)
    assert res.status == "trivial" and res.ok
    assert res.iterations == 0
    np.testing.assert_array_equal(res.x, np.zeros(5))
    np.testing.assert_array_equal(res.y, b)
    assert res.residual == 0.0 and res.complementarity == 0.0


def test_empty_problem() -> None:
    res = lemke(np.zeros((0, 0)), np.zeros(0))
    assert res.status == "trivial" and res.ok
    assert res.x.shape == (0,) and res.y.shape == (0,)
    assert res.iterations == 0
    assert check_solution(np.zeros((0, 0)), np.zeros(0), np.zeros(0), np.zeros(0)) == (
        True, 0.0, 0.0, 0.0,
    )


# --------------------------------------------------------------------------
# friction-like non-symmetric LCP
# --------------------------------------------------------------------------


def test_friction_block_lcp() -> None:
    rng = np.random.default_rng(3)
    compared = 0
    for _ in range(60):
        m = int(rng.integers(1, 4))  # n = 3 m <= 9
        A, b = friction_lcp(rng, m)
        assert not np.allclose(A, A.T)
        res = lemke(A, b)
        assert_valid(A, b, res)
        sols = brute_force(A, b)
        assert len(sols) >= 1
        if len(sols) == 1:
            assert rel_err(res.x, sols[0]) <= X_RTOL
            compared += 1
    assert compared > 30


# --------------------------------------------------------------------------
# warm start: guess, block principal pivoting, local search, Lemke
# --------------------------------------------------------------------------


def _warm(A, b, guess, rounds=8, search=40, nH=0, mu0=None):
    """The engine's warm start (beltdrive.engine.lcp.warm.lcp_warm, dense basis solves) on LCP(A, b):
    nH = 0 for a general problem, else the friction structure of :func:`friction_lcp`.
    Returns (method, x, y, basis, factorisations) with method 0 guess, 1 pivoting, 2 search, -1 none."""
    from beltdrive.engine.lcp.structured import BasisGeometry
    from beltdrive.engine.lcp.warm import lcp_warm

    n = len(b)
    nN = n - 2 * nH
    nr = nN + nH
    ks = (nN, nH, np.arange(nH, dtype=np.int64), np.asarray(mu0 if mu0 is not None else np.zeros(0), dtype=float))
    e, ei, eb = np.zeros(0), np.zeros(0, dtype=np.int64), np.zeros(0, dtype=bool)
    geo = BasisGeometry(np.zeros((0, 0)), e, e, ei, ei, ei, ei, np.zeros((0, 2)), np.zeros((0, 2)), np.zeros((0, 1)),
                        np.zeros((0, 1)), e, e, eb, e, np.zeros((0, 0)), np.zeros((0, 1), dtype=bool),
                        np.zeros((0, 1, 1)), np.zeros(1, dtype=np.int64), np.zeros(1))
    Am = np.ascontiguousarray(A[:nr, :nr], dtype=float)
    method, x, y, basis, nfact, _ = lcp_warm(Am, np.asarray(b, dtype=float), np.asarray(guess, dtype=bool),
                                             float(np.abs(A).max()), ks, 1e-7, rounds, search, np.ones(n), geo, False)
    return method, x, y, basis, nfact


def test_warm_start_stages_find_the_unique_solution() -> None:
    """On P-matrix problems (one solution) every stage of the engine's warm start ends at Lemke's
    solution: the right guess in one solve, a guess with one or two wrong entries by pivoting, and,
    with the pivoting switched off, by the local search alone (it only exchanges infeasible indices,
    so it is not complete: Lemke's algorithm remains the last resort)."""
    rng = np.random.default_rng(11)
    methods = {0: {}, 8: {}}
    for k in range(40):
        n = 12
        A = p_matrix(rng, n, "spd" if k % 2 else "diagdom")
        b = rng.standard_normal(n)
        ref = lemke(A, b)
        assert ref.ok
        true_basis = ref.x > 0
        method, x, y, basis, nfact = _warm(A, b, true_basis)
        assert method == 0 and nfact == 1
        assert rel_err(x, ref.x) <= X_RTOL
        wrong = true_basis.copy()
        flip = rng.choice(n, size=1 + k % 2, replace=False)
        wrong[flip] = ~wrong[flip]
        for rounds in (8, 0):
            method, x, y, basis, nfact = _warm(A, b, wrong, rounds=rounds)
            if method >= 0:
                assert rel_err(x, ref.x) <= X_RTOL
                np.testing.assert_array_equal(basis, true_basis)
            methods[rounds][method] = methods[rounds].get(method, 0) + 1
            if rounds == 0:
                assert method in (2, -1)
    assert methods[8].get(1, 0) >= 36  # measured: 40 of 40
    assert methods[0].get(2, 0) >= 36  # measured: 40 of 40


def test_local_search_budget() -> None:
    """Without pivoting rounds and search solves the warm start gives up (Lemke's algorithm is
    then used); with a budget of one solve a guess two exchanges away is not reached either."""
    rng = np.random.default_rng(12)
    A = p_matrix(rng, 10, "spd")
    b = rng.standard_normal(10)
    ref = lemke(A, b)
    wrong = ref.x > 0
    wrong[:2] = ~wrong[:2]
    assert _warm(A, b, wrong, rounds=0, search=0)[0] == -1
    assert _warm(A, b, wrong, rounds=0, search=1)[0] == -1
    method, x, *_ = _warm(A, b, wrong, rounds=0, search=40)
    assert method == 2 and rel_err(x, ref.x) <= X_RTOL


def test_local_search_partner_moves_on_friction_lcps() -> None:
    """Friction-like (non-symmetric, not P) problems: the local search, with the friction pair
    as a partner move, returns a checked solution or gives up; never a wrong one."""
    rng = np.random.default_rng(13)
    searched = 0
    for _ in range(60):
        m = int(rng.integers(2, 4))
        A, b = friction_lcp(rng, m)
        ref = lemke(A, b)
        if not ref.ok:
            continue
        guess = ref.x > 0
        guess[rng.integers(0, 3 * m)] ^= True
        method, x, y, basis, _ = _warm(A, b, guess, rounds=0, nH=m, mu0=0.5 * np.diag(A[2 * m:, :m]))
        if method < 0:
            continue
        ok, *_ = check_solution(A, b, x, y)
        assert ok
        searched += method == 2
    assert searched > 20


# --------------------------------------------------------------------------
# limits, checks, validation
# --------------------------------------------------------------------------


def test_max_iterations() -> None:
    A = np.array([[-1.0, 1.0, 2.0], [2.0, 2.0, 0.0], [-2.0, 0.0, 1.0]])
    b = -np.ones(3)
    assert lemke(A, b).iterations > 1
    res = lemke(A, b, max_iterations=1)
    assert res.status == "max_iterations" and not res.ok
    assert res.iterations == 1


def test_check_solution_flags_wrong_x() -> None:
    rng = np.random.default_rng(21)
    A = p_matrix(rng, 6, "diagdom")
    b = rng.standard_normal(6)
    res = lemke(A, b)
    assert check_solution(A, b, res.x, res.y)[0]

    # perturbed x (complementarity/residual broken)
    x = res.x + 1e-3
    y = A @ x + b
    ok, viol, comp, resid = check_solution(A, b, x, y)
    assert not ok and max(viol, comp) > 1e-8

    # y not equal to A x + b
    ok, viol, comp, resid = check_solution(A, b, res.x, res.y + 1e-3)
    assert not ok and resid > 1e-8

    # negative x
    x = res.x.copy()
    x[0] = -1e-3
    ok, viol, _, _ = check_solution(A, b, x, A @ x + b)
    assert not ok and viol >= 1e-3 / 2

    # x = 0 when b has negative entries: y < 0
    ok, viol, _, _ = check_solution(A, b, np.zeros(6), b)
    assert not ok and viol > 0

    # non-finite input
    assert not check_solution(A, b, np.full(6, np.nan), b)[0]


def test_check_failed_status_with_impossible_tolerance() -> None:
    rng = np.random.default_rng(4)
    A = p_matrix(rng, 8, "pd_nonsym")
    b = rng.standard_normal(8)
    assert lemke(A, b).status == "solved"
    # round-off alone (~1e-16) exceeds a tolerance of 1e-300
    res = lemke(A, b, check_tol=1e-300)
    assert res.status == "check_failed" and not res.ok


def test_result_fields_and_input_validation() -> None:
    A = np.array([[2.0, 1.0], [0.0, 3.0]])
    b = np.array([-2.0, -3.0])
    res = lemke(A, b)
    assert res.status == "solved"
    np.testing.assert_allclose(res.x, [0.5, 1.0], atol=1e-14)
    assert res.residual <= 1e-12 and res.complementarity <= 1e-12
    with pytest.raises(AttributeError):
        res.status = "x"  # type: ignore[misc]
    with pytest.raises(ValueError):
        lemke(np.eye(3), np.ones(2))
    with pytest.raises(ValueError):
        lemke(np.eye(2), -np.ones(2), covering=[1.0, 0.0])
    with pytest.raises(ValueError):
        lemke(np.eye(2), np.array([np.nan, 1.0]))
    # lists are accepted
    assert lemke([[1.0]], [-1.0]).x.tolist() == [1.0]
