"""The belt's transverse damping (``belt.transverse_damping_N_s_m2``, not in the paper): a viscous
force -c (n . r_dot) n per unit length normal to the belt.

Checked against hand values on straight and curved elements: no force on a belt moving along its
own path (a straight belt sliding along itself, a ring turning rigidly about its centre), and on
a straight belt moving obliquely the consistent load of the normal velocity's share alone, with
the exact resultant c v L per element (the Gauss rule integrates the cubic shape functions
exactly); and the power balance of a free ring with the engine's forces. The tangents are
checked in ``test_tangent.py``; what the damping does to a drive's spans is in the README
(*Stick-zone friction (issue 13)*, items 8 and 9).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from beltdrive.engine import build
from beltdrive.element import gauss, shape, shape_dx
from beltdrive.engine.belt import belt_forces, gather_elements
from beltdrive.model import DriveFileError, load_drive, parse_drive

EXAMPLES = __import__("pathlib").Path(__file__).resolve().parents[1] / "examples"


@pytest.fixture(scope="module")
def belt_model():
    drive = load_drive(EXAMPLES / "cepon2009_steady.toml")
    drive = drive.model_copy(update={"belt": drive.belt.model_copy(update={"elements": 12})})
    return build(drive).model.belt


def _straight(n, L, angle):
    """Nodal coordinates of a straight open chain of n elements of length L along ``angle``."""
    t = np.array([math.cos(angle), math.sin(angle)])
    p = np.concatenate([np.r_[k * L * t, t] for k in range(n + 1)])
    conn = np.array([[k, k + 1] for k in range(n)], dtype=np.int64)
    return p, conn


def _damping_force(belt, conn, p, pd, c):
    """The nodal transverse damping force (the nodal force with damping minus without)."""
    nq = p.shape[0]
    E, Ed = gather_elements(p, conn), gather_elements(pd, conn)
    with_c = belt._replace(cT=c, conn=conn, grav=np.zeros((conn.shape[0], 8)))
    without = belt._replace(cT=0.0, conn=conn, grav=np.zeros((conn.shape[0], 8)))
    return belt_forces(with_c, E, Ed, nq) - belt_forces(without, E, Ed, nq)


@pytest.mark.parametrize("angle", [0.0, 0.7, 2.5])
def test_straight_belt(belt_model, angle):
    n, c = 3, 40.0
    L = float(belt_model.wL.sum())
    p, conn = _straight(n, L, angle)
    t = np.array([math.cos(angle), math.sin(angle)])
    nrm = np.array([-t[1], t[0]])
    nq = p.shape[0]
    # sliding along itself: no force
    pd = np.tile(np.r_[3.0 * t, 0.0, 0.0], n + 1)
    np.testing.assert_allclose(_damping_force(belt_model, conn, p, pd, c), 0.0, atol=1e-12)
    # moving normal to itself at v (and along itself at 3 m/s): the resultant is -c v n L per element,
    # and the nodal force is the consistent load -c v n (L/2, L^2/12, L/2, -L^2/12) per element
    v = 0.8
    pd = np.tile(np.r_[3.0 * t + v * nrm, 0.0, 0.0], n + 1)
    f = _damping_force(belt_model, conn, p, pd, c).reshape(n + 1, 4)
    np.testing.assert_allclose(f[:, :2].sum(axis=0), -c * v * n * L * nrm, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(f[1, :2], -c * v * L * nrm, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(f[0, 2:], -c * v * L**2 / 12 * nrm, rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(f[-1, 2:], c * v * L**2 / 12 * nrm, rtol=1e-12, atol=1e-14)
    assert nq == 4 * (n + 1)


def test_turning_ring_feels_no_transverse_damping(belt_model):
    """A ring of radius R turning rigidly at omega: every point moves along the belt's tangent, up to
    the cubic interpolation's error between the nodes (relative ~ (L/R)^4)."""
    n, R, omega, c = 48, 0.1, 60.0, 40.0
    phi = np.linspace(0.0, 2 * math.pi, n, endpoint=False)
    L = R * 2 * math.pi / n
    p = np.concatenate([np.r_[R * math.cos(a), R * math.sin(a), -math.sin(a), math.cos(a)] for a in phi])
    pd = np.concatenate([np.r_[-R * omega * math.sin(a), R * omega * math.cos(a),
                              -omega * math.cos(a), -omega * math.sin(a)] for a in phi])
    conn = np.array([[k, (k + 1) % n] for k in range(n)], dtype=np.int64)
    xg, wg = gauss(belt_model.wL.size)
    belt = belt_model._replace(Sg=np.ascontiguousarray(shape(xg, L)), dsdx=np.ascontiguousarray(shape_dx(xg, L)),
                               wL=np.ascontiguousarray(wg * L))
    f = _damping_force(belt, conn, p, pd, c)
    # against the force of a ring moving normal to itself at the same speed R omega
    scale = c * R * omega * L
    assert np.abs(f).max() < 1e-4 * scale


def test_negative_transverse_damping_is_refused():
    drive = load_drive(EXAMPLES / "cepon2009_steady.toml").model_dump()
    drive["belt"]["transverse_damping_N_s_m2"] = -1.0
    with pytest.raises(DriveFileError, match="transverse_damping_N_s_m2"):
        parse_drive(drive)


def _ring_system(c: float, oval: float):
    """The engine's 12-element free ring (no Kelvin damping) spinning at 20 m/s, with an
    ovalisation velocity ``oval`` [m/s] * cos(2 phi) along the radius, and transverse damping c."""
    from _foundation_util import ring_drive

    drive = ring_drive(elements=12, eta=0.0, speed=20.0)
    drive = drive.model_copy(update={"belt": drive.belt.model_copy(update={"transverse_damping_N_s_m2": c})})
    s = build(drive)
    y0 = s.y0.copy()
    nq = s.nq
    nodes = y0[:nq].reshape(-1, 4)
    phi = np.arctan2(nodes[:, 1], nodes[:, 0])
    nd = y0[nq:2 * nq].reshape(-1, 4)
    nd[:, 0] += oval * np.cos(2 * phi) * np.cos(phi)
    nd[:, 1] += oval * np.cos(2 * phi) * np.sin(phi)
    return s, y0


def _transverse_power(s, y, c):
    """int c (n . r_dot)^2 dx over the belt [W], evaluated here with the element's own shape
    functions at 8 Gauss points (not the engine's 5)."""
    nq = s.nq
    conn = s.model.belt.conn
    E = gather_elements(np.ascontiguousarray(y[:nq]), conn)
    Ed = gather_elements(np.ascontiguousarray(y[nq:2 * nq]), conn)
    L = float(s.model.belt.wL.sum())
    xg, wg = gauss(8)
    S, Sx = shape(xg, L), shape_dx(xg, L)
    P = 0.0
    for j in range(E.shape[0]):
        e, ed = E[j].reshape(4, 2), Ed[j].reshape(4, 2)
        for g in range(xg.size):
            rp = Sx[g] @ e
            v = S[g] @ ed
            n = np.array([-rp[1], rp[0]]) / np.hypot(*rp)
            P += c * float(n @ v) ** 2 * wg[g] * L
    return P


@pytest.mark.parametrize("oval", [0.0, 1.0])
def test_power_balance_of_a_ring(oval):
    """qd^T M qdd + dU/dt = -int c (n . r_dot)^2 dx on a spinning, ovalising free ring without
    Kelvin damping: the engine's damping force does exactly the work of the stated force law, and
    a ring that only spins (oval = 0: it moves along itself) loses nothing to it."""
    c = 5.0
    s, y0 = _ring_system(c, oval)
    nq = s.nq
    q, qd = y0[:nq], y0[nq:2 * nq]
    qdd = s.rhs(0.0, y0)[nq:2 * nq]
    d = 1e-7
    dUdt = (s.mesh.strain_energy(q + d * qd) - s.mesh.strain_energy(q - d * qd)) / (2 * d)
    power = float(qd @ s.mesh.mbar @ qdd) + dUdt
    P = _transverse_power(s, y0, c)
    speed_scale = c * 20.0**2 * 1.0  # c v^2 L: the loss if the 20 m/s were all normal
    if oval == 0.0:
        assert P < 1e-6 * speed_scale
        assert abs(power) < 1e-6 * speed_scale
    else:
        assert P > 1.0  # W: a state with real transverse motion (c 1 m/s^2 * ~1/2 m)
        assert abs(power / -P - 1.0) < 1e-6
