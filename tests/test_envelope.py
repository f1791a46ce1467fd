"""The linear algebra of the Moreau-Jean step (issue 10) against dense NumPy: the iteration
matrix in its two triangles (:func:`beltdrive.engine.tangent.iteration_matrix_into`), its
envelope LU and the substitutions that skip the leading zeros of sorted right-hand sides
(:func:`~beltdrive.engine.tangent.envelope_solve_sorted`), the belt's Delassus matrix
``H^T W^-1 H`` (:func:`beltdrive.engine.lcp.saddle.belt_delassus`) and the basis blocks of the scaled
LCP (:func:`beltdrive.engine.lcp.assemble.scaled_submatrix`).

Tolerances: the factorisation has no pivoting and W is dominated by the mass (condition number
~1e3 here), so the solves agree with LAPACK's to ~1e-13 of the solution's scale; 1e-10 is asked.
The envelope substitution that skips exact zeros must equal the full one bit for bit, and a
block of the scaled LCP matrix is a copy of entries (exact).
"""

from __future__ import annotations

import numpy as np
import pytest

from beltdrive.engine import build
from beltdrive.engine.belt import gather_elements, skyline_envelope
from beltdrive.engine.lcp.assemble import full_scaled, scaled_submatrix
from beltdrive.engine.lcp.saddle import belt_delassus
from beltdrive.engine.moreau import moreau_params
from beltdrive.engine.tangent import (assemble_dense, element_tangents, envelope_lu, envelope_solve,
                                      envelope_solve_sorted, iteration_matrix, iteration_matrix_into)
from beltdrive.model import load_drive

EXAMPLES = __import__("pathlib").Path(__file__).resolve().parents[1] / "examples"


@pytest.fixture(scope="module")
def setup():
    drive = load_drive(EXAMPLES / "cepon2009_moreau.toml")
    drive = drive.model_copy(update={"belt": drive.belt.model_copy(update={"elements": 12})})
    sysm = build(drive)
    rng = np.random.default_rng(3)
    nq = sysm.nq
    p = sysm.y0[:nq] + 1e-3 * rng.standard_normal(nq)
    pd = 5.0 * rng.standard_normal(nq)
    conn = sysm.model.belt.conn
    Kt, Ct = element_tangents(sysm.model.belt, gather_elements(p, conn), gather_elements(pd, conn))
    par = moreau_params(sysm, theta=0.6, gamma=0.5)
    h, th = 5e-5, 0.6
    return sysm, par, conn, Kt, Ct, h * th, h * h * th * th


def _factor(par, conn, Kt, Ct, a, b):
    nq = par.M.shape[0]
    Lo = np.zeros((nq, nq))
    Up = np.zeros((nq, nq))
    iteration_matrix_into(Lo, Up, par.first, par.M, conn, Kt, Ct, a, b)
    assert envelope_lu(Lo, Up, par.first)
    return Lo, Up


def test_iteration_matrix_is_mass_plus_tangents(setup):
    sysm, par, conn, Kt, Ct, a, b = setup
    W = iteration_matrix(par.M, conn, Kt, Ct, a, b)
    nq = par.M.shape[0]
    ref = par.M + assemble_dense(conn, a * Ct + b * Kt, nq)
    assert np.allclose(W, ref, rtol=0.0, atol=1e-12 * np.abs(ref).max())
    # the envelope holds the whole pattern
    first = skyline_envelope(np.abs(ref), 0.0)
    assert np.all(first >= par.first)


def test_envelope_solves_match_dense(setup):
    sysm, par, conn, Kt, Ct, a, b = setup
    W = iteration_matrix(par.M, conn, Kt, Ct, a, b)
    Lo, Up = _factor(par, conn, Kt, Ct, a, b)
    nq = W.shape[0]
    rng = np.random.default_rng(0)
    B = rng.standard_normal((nq, 5))
    X = envelope_solve(Lo, Up, par.first, B.copy())
    ref = np.linalg.solve(W, B)
    assert np.abs(X - ref).max() <= 1e-10 * np.abs(ref).max()
    # right-hand sides zero above sorted starts: the same bits as the full substitution
    start = np.sort(rng.integers(0, nq, 7))
    Bs = rng.standard_normal((nq, 7))
    for c in range(7):
        Bs[:start[c], c] = 0.0
    Xs = envelope_solve_sorted(Lo, Up, par.first, Bs.copy(), start)
    Xf = envelope_solve(Lo, Up, par.first, Bs.copy())
    assert np.array_equal(Xs, Xf)


def test_belt_delassus_is_ht_winv_h(setup):
    sysm, par, conn, Kt, Ct, a, b = setup
    W = iteration_matrix(par.M, conn, Kt, Ct, a, b)
    Lo, Up = _factor(par, conn, Kt, Ct, a, b)
    nq = W.shape[0]
    rng = np.random.default_rng(1)
    n = 9
    ne = conn.shape[0]
    elems = rng.integers(0, ne, n)
    hi = np.empty((n, 8), dtype=np.int64)
    for i, j in enumerate(elems):
        hi[i] = np.r_[4 * conn[j, 0] + np.arange(4), 4 * conn[j, 1] + np.arange(4)]
    hv = rng.standard_normal((n, 8))
    H = np.zeros((nq, n))
    for c in range(n):
        H[hi[c], c] = hv[c]
    D = belt_delassus(Lo, Up, par.first, hi, hv)
    ref = H.T @ np.linalg.solve(W, H)
    assert np.abs(D - ref).max() <= 1e-10 * np.abs(ref).max()


def test_scaled_submatrix_is_a_block_of_full_scaled():
    rng = np.random.default_rng(2)
    nN, nH = 4, 3
    nr = nN + nH
    Am = rng.standard_normal((nr, nr))
    dsc = rng.uniform(0.5, 2.0, nr + nH)
    hpos = np.array([0, -1, 2], dtype=np.int64)
    ks = (nN, nH, hpos, rng.uniform(0.1, 0.9, nH))
    As = full_scaled(Am, dsc, ks)
    for F in (np.arange(nr + nH), np.array([0, 2, 4, 5, 8, 9]), np.array([1, 6, 9]), np.array([3])):
        assert np.array_equal(scaled_submatrix(Am, dsc, ks, F), As[np.ix_(F, F)])
