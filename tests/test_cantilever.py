"""Static cantilever: an open belt clamped at node 0 through extra linear constraints
(position and slope), solved on the reduced equations Q2^T (Q_ext - Q_int(e_p + Q2 q)) = 0."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import quad, solve_bvp

from beltdrive.belt import build_mesh
from beltdrive.element import element_data

from _foundation_util import AREA, E_MOD, EI, INERTIA, RHO

N_EL, LENGTH = 10, 1.0
# Table 1 section: EA = 1e4 N, EI = 0.0208 N m^2, EA L^2/EI = 4.8e5.  The largest load
# below, P = EI/L^2 = 0.0208 N, strains the axis by ~P/EA = 2e-6: inextensible for practical
# purposes, so |r''| (Eq. 8) is the true curvature and the elastica applies.
# (With EA 100 times larger the 10-element result stiffens by 0.18 %: membrane locking.)


def _cantilever():
    el = element_data(LENGTH / N_EL, RHO, E_MOD, 0.0, AREA, INERTIA)
    C = np.zeros((4, 8 * N_EL))
    C[np.arange(4), np.arange(4)] = 1.0  # e^1[0:4] = node 0: position (0, 0), slope (1, 0)
    c = np.array([0.0, 0.0, 1.0, 0.0])
    mesh = build_mesh(el, N_EL, closed=False, extra_constraints=(C, c))
    assert mesh.nq == 4 * (N_EL + 1) - 4
    return mesh


def _newton(f, q, tol):
    """Newton's method with a central-difference Jacobian of the reduced residual."""
    for _ in range(30):
        r = f(q)
        J = np.empty((q.size, q.size))
        for j in range(q.size):
            d = 1e-6 * max(1.0, abs(q[j]))
            qp, qm = q.copy(), q.copy()
            qp[j] += d
            qm[j] -= d
            J[:, j] = (f(qp) - f(qm)) / (2 * d)
        dq = np.linalg.solve(J, r)
        q = q - dq
        if np.max(np.abs(dq)) < 1e-12 and np.max(np.abs(f(q))) < tol:
            return q
    raise AssertionError("Newton did not converge")


def _tip(alphas):
    """Tip state for the load steps P = alpha*EI/L^2 (downward, -y), each from the previous."""
    mesh = _cantilever()
    nodes = np.zeros((N_EL + 1, 4))
    nodes[:, 0] = np.linspace(0.0, LENGTH, N_EL + 1)
    nodes[:, 2] = 1.0
    q = mesh.T.T @ (mesh.nodes_to_elements(nodes).ravel() - mesh.e_p)
    # the clamp holds: e_p + Q2 q reproduces the straight, clamped belt
    np.testing.assert_allclose(mesh.element_coords(q), mesh.nodes_to_elements(nodes), atol=1e-14)
    for alpha in alphas:
        P = alpha * EI / LENGTH**2
        Q_ext = np.zeros(8 * N_EL)
        Q_ext[8 * (N_EL - 1) + 5] = -P  # y-force on the last node (node 2 of the last element)

        def f(q):
            E = mesh.element_coords(q)
            return mesh.reduce_force(Q_ext - mesh.internal_forces(E, np.zeros_like(E)).ravel())

        q = _newton(f, q, tol=1e-6 * P)
    nd = mesh.nodes(q)
    assert np.allclose(nd[0], [0.0, 0.0, 1.0, 0.0], atol=1e-14)  # clamp kept
    tip = nd[-1]
    return {"v": -tip[1] / LENGTH, "u": 1.0 - tip[0] / LENGTH, "rot": math.atan2(-tip[3], tip[2])}


def test_small_tip_load_gives_linear_deflection():
    alpha = 1e-3  # P L^2 / EI: geometric nonlinearity changes the deflection by O(alpha^2)
    tip = _tip([alpha])
    expected = alpha / 3.0  # P L^3 / (3 EI), divided by L
    # Cubic Hermite elements contain the cubic deflection curve exactly; measured -1.2e-7.
    assert tip["v"] == pytest.approx(expected, rel=5e-3)
    assert tip["rot"] == pytest.approx(alpha / 2.0, rel=5e-3)  # P L^2 / (2 EI)


def _elastica(alpha: float):
    """Inextensible elastica of a cantilever with a tip load: theta'' = -alpha cos(theta),
    theta(0) = 0, theta'(1) = 0 (s = arc length / L, theta the downward tangent angle)."""
    s = np.linspace(0.0, 1.0, 101)
    sol = solve_bvp(lambda s, y: np.vstack([y[1], -alpha * np.cos(y[0])]),
                    lambda ya, yb: np.array([ya[0], yb[1]]), s, np.zeros((2, s.size)), tol=1e-10,
                    max_nodes=100000)
    assert sol.success
    th = lambda x: float(sol.sol(x)[0])  # noqa: E731
    v = quad(lambda x: math.sin(th(x)), 0.0, 1.0, epsabs=1e-13)[0]
    u = 1.0 - quad(lambda x: math.cos(th(x)), 0.0, 1.0, epsabs=1e-13)[0]
    return {"v": v, "u": u, "rot": th(1.0)}


def test_large_tip_load_matches_the_elastica():
    # Mattiasson (1981) / Bisshopp & Drucker, P L^2/EI = 1: tip deflection 0.30172 L,
    # shortening 0.05643 L, rotation 0.46135 rad.
    published = {"v": 0.30172, "u": 0.05643, "rot": 0.46135}
    ref = _elastica(1.0)
    for key, val in published.items():
        assert ref[key] == pytest.approx(val, abs=1e-5)  # the 5 printed digits
    tip = _tip(np.linspace(0.1, 1.0, 10))  # load steps of 0.1
    # Measured with 10 elements: v -0.02 %, u -0.03 %, rotation -0.01 %; tolerance 1 %.
    for key in published:
        assert tip[key] == pytest.approx(ref[key], rel=1e-2)
        assert tip[key] == pytest.approx(published[key], rel=1e-2)
