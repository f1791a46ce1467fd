"""The impulse LCP of Moreau-Jean time stepping without its matrix (:mod:`beltdrive.engine.lcp.saddle`,
issue 10) against the dense LCP built here with NumPy: the Delassus matrix ``D = H^T W^-1 H +
G M_b^-1 G^T`` (belt part column by column from W's factor, bodies' part from the inverse of
their free inertia blocks by NumPy), ``A`` of the unknowns ``[P_N, P_H01, kappa_2]`` and ``b``.
On the points and bodies of running drives (pulleys driven by speed and by torque, a tensioner
arm with two coordinates on one body):

* the saddle-point basis solve against ``np.linalg.solve`` of ``A_FF x_F = -b_F`` for every kind
  of basis a point can have (stick, slide in either direction, tangential only, open);
* the matrix-free product ``As x + bs`` and the lazily formed dense block against A;
* whole steps with the structured and the dense basis solves: the same trajectory.

Tolerance: the same linear systems solved two ways; the Delassus matrix of neighbouring
sticking points has a condition number up to ~1e8, so 1e-7 of the solution's scale is asked
(the warm start accepts solutions at CHECK_TOL = 1e-7 of its scale); products 1e-10.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from beltdrive.engine import build
from beltdrive.engine.belt import gather_elements
from beltdrive.engine.bodies import body_kinematics, inverse_inertia
from beltdrive.engine.contact import contact_kinematics
from beltdrive.engine.lcp.saddle import (WOODBURY_CACHE, WOODBURY_MAX_ROWS, SaddleGeometry, approximate_scaling, belt_delassus,
                                         saddle_basis_solve, saddle_dense_block, saddle_factor_buffers, saddle_matvec)
from beltdrive.engine.lcp.warm import _basis_solution, repair_basis
from beltdrive.engine.moreau import impulse_lcp, moreau_steps, point_columns
from beltdrive.engine.moreau_system import with_moreau
from beltdrive.engine.tangent import element_tangents, envelope_lu, iteration_matrix_into
from beltdrive.model import load_drive

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def _geometry(example, n_el, t_run, rng):
    """A state of ``example`` (Moreau-Jean, ``n_el`` elements, ``t_run`` s from rest), the impulse
    LCP of its candidate points with random free velocities and gap terms, and that LCP's dense
    unscaled ``A`` (3 nc, 3 nc) and ``b`` built with NumPy."""
    d = load_drive(EXAMPLES / example)
    d = d.model_copy(update={"belt": d.belt.model_copy(update={"elements": n_el}),
                             "solver": d.solver.model_copy(update={"integrator": "moreau_jean", "step_s": 5e-5})})
    sysm = with_moreau(build(d))
    model, par = sysm.model, sysm.par
    h = 5e-5
    k, y, st = moreau_steps(model, sysm.data, sysm.y0.copy(), 0.0, h, 0, int(round(t_run / h)), par)
    assert st == 0
    nq, nb = model.layout.nq, model.layout.nb
    conn = model.belt.conn
    E = gather_elements(y[:nq], conn)
    Ed = gather_elements(y[nq:2 * nq], conn)
    bs = body_kinematics(model, k * h, y[2 * nq:2 * nq + nb].copy(), y[2 * nq + nb:].copy())
    kin = contact_kinematics(model.contact, par.pulleys_la, model.bodies, bs, E, Ed)  # the candidates
    nc = kin.idx.shape[0]
    assert nc >= 6
    Kt, Ct = element_tangents(model.belt, E, Ed)
    W0 = np.zeros((2, nq, nq))
    th = par.theta
    iteration_matrix_into(W0[0], W0[1], par.first, par.M, conn, Kt, Ct, h * th, (h * th) ** 2)
    LU = W0.copy()
    assert envelope_lu(LU[0], LU[1], par.first)
    hiN, hvN = point_columns(model.contact, conn, kin.idx, kin.m)
    hiT, hvT = point_columns(model.contact, conn, kin.idx, kin.t)
    nbody, nd = model.bodies.free.shape
    Phi = np.zeros((nbody, nd, nd))
    for b in range(nbody):
        inverse_inertia(model.bodies, bs, b, Phi[b])
    mu = model.pulleys.mu[kin.pulley].copy()
    Uf = rng.standard_normal(2 * nc)
    gterm = 0.1 * rng.standard_normal(nc)
    dsc = approximate_scaling(model.contact.cc, kin.idx, kin.body, kin.GN, kin.GT, Phi, nc)
    prob = impulse_lcp(Uf, gterm, mu, np.zeros(3 * nc, dtype=np.bool_), dsc)
    P = model.contact.elem.shape[0]
    geo = SaddleGeometry(prob.dsc, prob.b, prob.bs, prob.ks, prob.maxabs_As, 1e-7, mu, W0, LU, par.first, conn,
                         model.contact.elem[kin.idx], hiN, hvN, hiT, hvT, kin.body, kin.GN, kin.GT, Phi,
                         np.zeros(2 * (nq + 2 * P) ** 2), np.empty((2 * nc, 2 * nc)), np.zeros(1, dtype=np.bool_),
                         saddle_factor_buffers(nq, nc, nbody, nd))
    # the dense LCP, independently: D from W's factor (belt) and NumPy's inverse of the free
    # inertia blocks (bodies)
    D = belt_delassus(LU[0], LU[1], par.first, np.vstack([hiN, hiT]), np.vstack([hvN, hvT]))
    G = np.vstack([kin.GN, kin.GT])
    rb = np.concatenate([kin.body, kin.body])
    for b in range(nbody):
        fr = np.flatnonzero(model.bodies.free[b])
        Minv = np.zeros((nd, nd))
        if fr.size:
            Minv[np.ix_(fr, fr)] = np.linalg.inv(bs.M[b][np.ix_(fr, fr)])
        on = rb == b
        D[np.ix_(on, on)] += G[on] @ Minv @ G[on].T
    A = np.zeros((3 * nc, 3 * nc))
    A[:2 * nc, :nc] = D[:, :nc] - D[:, nc:] * mu[None, :]
    A[:2 * nc, nc:2 * nc] = D[:, nc:]
    A[nc:2 * nc, 2 * nc:] = np.eye(nc)
    A[2 * nc:, :nc] = np.diag(2.0 * mu)
    A[2 * nc:, nc:2 * nc] = -np.eye(nc)
    return prob, geo, nc, Phi, A


def _bases(nc, rng, n):
    """Random repaired bases over [P_N, P_H01, kappa_2]: per point stick, slide -, slide +,
    tangential only, kappa_2 only or open, each with its probability."""
    out = []
    for _ in range(n):
        kind = rng.choice(6, size=nc, p=[0.45, 0.15, 0.15, 0.05, 0.05, 0.15])
        basis = np.zeros(3 * nc, dtype=np.bool_)
        basis[:nc] = np.isin(kind, (0, 1, 2))
        basis[nc:2 * nc] = np.isin(kind, (0, 2, 3, 4))
        basis[2 * nc:] = np.isin(kind, (2, 4))
        out.append(repair_basis(basis, nc, nc))
    out.append(np.concatenate([np.ones(2 * nc, dtype=np.bool_), np.zeros(nc, dtype=np.bool_)]))  # all stick
    return out


CASES = [("cepon2009_moreau.toml", 16, 0.03), ("tensioner_three_pulley.toml", 24, 0.01)]


@pytest.mark.parametrize("example, n_el, t_run", CASES)
def test_saddle_solve_matches_dense(example, n_el, t_run):
    rng = np.random.default_rng(7)
    prob, geo, nc, Phi, A = _geometry(example, n_el, t_run, rng)
    if example.startswith("tensioner"):
        assert np.any(Phi[:, 1, 1] > 0.0)  # an arm: two free coordinates on one body
    assert np.any(Phi[:, 0, 0] > 0.0) and np.any(Phi[:, 0, 0] == 0.0)  # torque- and speed-driven pulleys
    b = prob.b
    solved = 0
    for basis in _bases(nc, rng, 12):
        F = np.flatnonzero(basis)
        ref = np.zeros(3 * nc)
        ref[F] = np.linalg.solve(A[np.ix_(F, F)], -b[F])
        ok, xu, ys = saddle_basis_solve(basis, geo)
        assert ok
        scale = max(1.0, np.abs(ref).max())
        assert np.abs(xu - ref).max() <= 1e-7 * scale
        # its y is As x + bs, zero on the basis rows
        np.testing.assert_allclose(ys, prob.dsc * (A @ xu + b), rtol=0, atol=1e-7 * np.abs(ys).max())
        assert np.abs(ys[F]).max() <= 1e-7 * max(1.0, np.abs(ys).max())
        # the warm start's basis solution, structured and dense (the lazily formed block)
        for structured in (True, False):
            ok_w, xs_w, _y, _yf = _basis_solution(np.empty((0, 0)), prob.bs, basis, prob.dsc, prob.ks, geo, structured)
            assert ok_w and np.abs(xs_w * prob.dsc - ref).max() <= 1e-7 * scale
        solved += 1
    assert solved >= 8


@pytest.mark.parametrize("example, n_el, t_run", CASES)
def test_matrix_free_product_and_dense_block(example, n_el, t_run):
    rng = np.random.default_rng(3)
    prob, geo, nc, Phi, A = _geometry(example, n_el, t_run, rng)
    dsc = prob.dsc
    for _ in range(3):
        xs = rng.standard_normal(3 * nc)
        ref = dsc * (A @ (dsc * xs) + prob.b)
        np.testing.assert_allclose(saddle_matvec(geo, xs), ref, rtol=0, atol=1e-10 * np.abs(ref).max())
    Am = saddle_dense_block(geo)
    ref = (dsc[:2 * nc, None] * A[:2 * nc, :2 * nc] * dsc[None, :2 * nc])
    np.testing.assert_allclose(Am, ref, rtol=0, atol=1e-12 * np.abs(ref).max())
    assert geo.have_A[0] and saddle_dense_block(geo) is not None
    # the scaling is that of the mass matrix's compliance (W = M + h theta C_t + (h theta)^2 K_t
    # is stiffer along the belt, so the scaled diagonal is below one there), positive
    assert np.all(np.diag(Am)[:nc] > 0.0) and np.all(np.diag(Am)[nc:] > 0.0)


def _factorised(example, n_el, t_run, seed, stick=True):
    """:func:`_geometry` with every point's basis sticking (``stick``) or sliding backwards (P_T =
    -mu P_N) solved, its factor kept in ``geo.fac``:
    ``(prob, geo, nc, A, base, rng)`` (``rng`` seeded with ``seed``, after :func:`_geometry`'s draws)."""
    rng = np.random.default_rng(seed)
    prob, geo, nc, Phi, A = _geometry(example, n_el, t_run, rng)
    base = np.zeros(3 * nc, dtype=np.bool_)
    base[:2 * nc if stick else nc] = True
    ok, _x, _y = saddle_basis_solve(base, geo)
    assert ok and geo.fac.info[0] == 1
    return prob, geo, nc, A, base, rng


# per point: stick, slide -, slide +, tangential only, open (over [P_N, P_H01, kappa_2])
_KINDS = [(1, 1, 0), (1, 0, 0), (1, 1, 1), (0, 1, 0), (0, 0, 0)]


@pytest.mark.parametrize("example, n_el, t_run", CASES)
def test_later_bases_of_a_step_solved_from_its_factor(example, n_el, t_run):
    """After the first basis of a step is factorised, bases that differ from it in 1-4 points (up
    to 8 rows) are solved by the Woodbury update of that factor (it is kept: the stored row codes
    stay the first basis's), with the dense solution's accuracy and that of a fresh
    factorisation; a basis that differs in more rows than WOODBURY_MAX_ROWS is factorised anew."""
    prob, geo, nc, A, base, rng = _factorised(example, n_el, t_run, 11)
    b = prob.b
    fac = geo.fac
    codes = (fac.rowN.copy(), fac.rowT.copy())
    for _ in range(30):
        basis = base.copy()
        for i in rng.choice(nc, rng.integers(1, 5), replace=False):
            basis[i], basis[nc + i], basis[2 * nc + i] = _KINDS[rng.integers(len(_KINDS))]
        F = np.flatnonzero(basis)
        ref = np.zeros(3 * nc)
        ref[F] = np.linalg.solve(A[np.ix_(F, F)], -b[F])
        scale = max(1.0, np.abs(ref).max())
        ok, xu, ys = saddle_basis_solve(basis, geo)
        assert ok and np.abs(xu - ref).max() <= 1e-7 * scale
        np.testing.assert_allclose(ys, prob.dsc * (A @ xu + b), rtol=0, atol=1e-7 * np.abs(ys).max())
        assert np.array_equal(fac.rowN, codes[0]) and np.array_equal(fac.rowT, codes[1])  # updated, not refactorised
    # one point sliding: by the update, then from a fresh factor; they agree to round-off
    basis = base.copy()
    basis[nc] = False
    ok, xu, _y = saddle_basis_solve(basis, geo)
    assert ok and fac.rowT[0] == 1  # updated
    fac.info[0] = 0
    ok, xf, _y = saddle_basis_solve(basis, geo)
    assert ok and fac.rowT[0] == 2  # factorised
    assert np.abs(xf - xu).max() <= 1e-10 * max(1.0, np.abs(xf).max())
    # many changed rows: factorised anew
    fac.info[0] = 0
    ok, _x, _y = saddle_basis_solve(base, geo)
    assert ok and np.all(fac.rowT == 1)
    far = base.copy()
    n_open = WOODBURY_MAX_ROWS // 2 + 1  # that many points open: both their rows change
    assert n_open < nc
    far[:n_open] = False
    far[nc:nc + n_open] = False
    ok, xu, _y = saddle_basis_solve(far, geo)
    F = np.flatnonzero(far)
    ref = np.zeros(3 * nc)
    ref[F] = np.linalg.solve(A[np.ix_(F, F)], -b[F])
    assert ok and np.abs(xu - ref).max() <= 1e-7 * max(1.0, np.abs(ref).max())
    assert np.count_nonzero(fac.rowN == 0) == n_open


@pytest.mark.parametrize("example, n_el, t_run", CASES + [("cepon2009_moreau.toml", 40, 0.03)])
def test_update_columns_cached_per_factor(example, n_el, t_run):
    """The update's columns ``A0^-1 e_r`` are solved once per factor and row and reused: bases that
    open the points one after another from a basis of sliding points (two changed rows each;
    sticking everywhere, the 40-element case's four points on an element entering a pulley
    over-constrain it: a singular basis), then pairs of neighbours, through more rows than the cache
    holds (it starts afresh when full), each against the dense solution."""
    prob, geo, nc, A, base, _rng = _factorised(example, n_el, t_run, 5, stick=False)
    b = prob.b
    fac = geo.fac
    assert fac.info[4] == 0
    seen = set()
    resets = 0
    for rnd in range(2):
        for i in range(nc):
            basis = base.copy()
            basis[i] = False  # point i open: both its rows change (U_N = 0 -> P_N = 0, P_T = -mu P_N -> 0)
            if rnd == 1 and i + 1 < nc:
                basis[i + 1] = False  # and its neighbour: one new, one cached pair
            F = np.flatnonzero(basis)
            ref = np.zeros(3 * nc)
            ref[F] = np.linalg.solve(A[np.ix_(F, F)], -b[F])
            n_before = fac.info[4]
            ok, xu, ys = saddle_basis_solve(basis, geo)
            assert ok and np.abs(xu - ref).max() <= 1e-7 * max(1.0, np.abs(ref).max())
            np.testing.assert_allclose(ys, prob.dsc * (A @ xu + b), rtol=0, atol=1e-7 * np.abs(ys).max())
            assert np.all(fac.rowN == 1)  # updated, not refactorised
            rows = {2 * i, 2 * i + 1} | ({2 * i + 2, 2 * i + 3} if rnd == 1 and i + 1 < nc else set())
            new = rows - seen  # the model of the cache: new columns appended, a full cache starts afresh
            if n_before + len(new) > WOODBURY_CACHE:
                seen, n_before, new = set(), 0, rows
                resets += 1
            seen |= new
            assert fac.info[4] == n_before + len(new)
            assert all(fac.slot_col[r] >= 0 for r in rows)
    assert resets >= 1 or 2 * nc <= WOODBURY_CACHE  # the full cache met where the rows outnumber it
    if n_el == 40:
        assert 2 * nc > WOODBURY_CACHE and resets >= 1  # the case that fills the cache


def test_saddle_solve_rejects_unrepaired_basis():
    rng = np.random.default_rng(1)
    prob, geo, nc, Phi, A = _geometry("cepon2009_moreau.toml", 16, 0.03, rng)
    basis = np.zeros(3 * nc, dtype=np.bool_)
    basis[2 * nc] = True  # kappa_2 basic, P_H01 not
    ok, _x, _y = saddle_basis_solve(basis, geo)
    assert not ok


def test_structured_and_dense_steps_agree():
    """200 Moreau-Jean steps of the paper's drive (16 elements, from 0.03 s) with the basis
    systems solved through W and densely: the same trajectory to round-off."""
    d = load_drive(EXAMPLES / "cepon2009_moreau.toml")
    d = d.model_copy(update={"belt": d.belt.model_copy(update={"elements": 16})})
    h = d.solver.step_s
    s0 = with_moreau(build(d))
    k, y, st = moreau_steps(s0.model, s0.data, s0.y0.copy(), 0.0, h, 0, 600, s0.par)
    ys = []
    for structured in (True, False):
        s = s0.copy()
        par = s.par._replace(contact_lcp=s.par.contact_lcp._replace(structured=structured))
        k2, y2, st2 = moreau_steps(s.model, s.data, y.copy(), 0.0, h, 600, 800, par)
        assert st2 == 0 and k2 == 800
        ys.append(y2)
    nq = s0.model.layout.nq
    for sl in (slice(0, nq), slice(nq, 2 * nq), slice(2 * nq, None)):
        a, b = ys[0][sl], ys[1][sl]
        assert np.abs(a - b).max() <= 1e-8 * max(1.0, np.abs(b).max())
