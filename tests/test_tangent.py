"""Tangent stiffness and damping of the belt's smooth forces (:mod:`beltdrive.engine.tangent`)
against central finite differences of the engine's element forces
(:func:`beltdrive.engine.belt.belt_forces`) at random states.

Tolerance, and why: the element force is a cubic polynomial in e and bilinear in (e, e'), so a
central difference of step d has a truncation error of d^2/6 times the third derivative, here
~EA d^2 |D|^3; with d = 1e-6 of the coordinate scale this is ~1e-12 of the force derivative,
and the round-off of the difference, eps |F| / d, is ~1e-9 of it.  The test asks 1e-6 of the
largest entry of the matrix (the issue's figure); a wrong term (a missing factor 2, the
etaA r' r_dot'^T term, the bending matrix) is off by far more.
"""

from __future__ import annotations

import numpy as np
import pytest

from beltdrive.engine import build
from beltdrive.engine.belt import belt_forces, gather_elements
from beltdrive.engine.tangent import assemble_dense, element_tangents
from beltdrive.model import load_drive

EXAMPLES = __import__("pathlib").Path(__file__).resolve().parents[1] / "examples"


@pytest.fixture(scope="module")
def sysm():
    drive = load_drive(EXAMPLES / "cepon2009_steady.toml")
    drive = drive.model_copy(update={"belt": drive.belt.model_copy(update={"elements": 12})})
    return build(drive)


def _state(sysm, seed):
    """A random state near the wrapped belt: positions perturbed by ~1e-3 m (slopes by ~1e-2, so
    the strain is ~1e-2, ten times the drive's), rates of ~5 m/s with random stretching."""
    rng = np.random.default_rng(seed)
    nq = sysm.nq
    p = sysm.y0[:nq] + 1e-3 * rng.standard_normal(nq) * np.tile([1.0, 1.0, 10.0, 10.0], nq // 4)
    pd = sysm.y0[nq:2 * nq] + 5.0 * rng.standard_normal(nq)
    return p, pd


def _force(belt, conn, p, pd):
    nq = p.shape[0]
    return belt_forces(belt, gather_elements(p, conn), gather_elements(pd, conn), nq)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_tangents_match_finite_differences(sysm, seed):
    belt = sysm.model.belt
    conn = belt.conn
    nq = sysm.nq
    p, pd = _state(sysm, seed)
    Kt_e, Ct_e = element_tangents(belt, gather_elements(p, conn), gather_elements(pd, conn))
    Kt = assemble_dense(conn, Kt_e, nq)
    Ct = assemble_dense(conn, Ct_e, nq)
    Kfd = np.empty((nq, nq))
    Cfd = np.empty((nq, nq))
    dq = np.full(nq, 1e-6 * np.abs(p).max())
    dv = 1e-6 * np.abs(pd).max()
    for i in range(nq):
        e = np.zeros(nq)
        e[i] = dq[i]
        # the nodal force is -F + gravity: K_t = -df/dq, C_t = -df/dq'
        Kfd[:, i] = -(_force(belt, conn, p + e, pd) - _force(belt, conn, p - e, pd)) / (2 * dq[i])
        e[i] = dv
        Cfd[:, i] = -(_force(belt, conn, p, pd + e) - _force(belt, conn, p, pd - e)) / (2 * dv)
    assert np.abs(Kt - Kfd).max() <= 1e-6 * np.abs(Kt).max()
    assert np.abs(Ct - Cfd).max() <= 1e-6 * np.abs(Ct).max()
    # the damping matrix is symmetric positive semidefinite; the stiffness is not symmetric
    # where the belt stretches (etaA r' r_dot'^T): the test state must show that term
    np.testing.assert_allclose(Ct, Ct.T, rtol=0, atol=1e-12 * np.abs(Ct).max())
    assert np.linalg.eigvalsh(Ct).min() > -1e-10 * np.abs(Ct).max()
    assert np.abs(Kt - Kt.T).max() > 1e-6 * np.abs(Kt).max()


def test_bending_alone_is_the_constant_bending_matrix(sysm):
    """Without axial stiffness and damping the tangent stiffness is the assembled K_M (Eq. 9)."""
    belt = sysm.model.belt._replace(EA=0.0, etaA=0.0)
    conn = belt.conn
    p, pd = _state(sysm, 3)
    Kt_e, Ct_e = element_tangents(belt, gather_elements(p, conn), gather_elements(pd, conn))
    assert np.all(Ct_e == 0.0)
    for j in range(conn.shape[0]):
        np.testing.assert_array_equal(Kt_e[j], belt.Kb)


@pytest.mark.parametrize("seed", [0, 1])
def test_transverse_damping_tangents_match_finite_differences(sysm, seed):
    """With transverse damping (``belt.transverse_damping_N_s_m2``) the tangents still match the
    forces' central differences: the damping's velocity derivative and, through the belt normal,
    its position derivative (the random rates make the latter large)."""
    belt = sysm.model.belt._replace(cT=50.0)
    conn = belt.conn
    nq = sysm.nq
    p, pd = _state(sysm, seed)
    Kt_e, Ct_e = element_tangents(belt, gather_elements(p, conn), gather_elements(pd, conn))
    Kt0_e, Ct0_e = element_tangents(sysm.model.belt, gather_elements(p, conn), gather_elements(pd, conn))
    Ct = assemble_dense(conn, Ct_e, nq)
    dq = 1e-6 * np.abs(p).max()
    dv = 1e-6 * np.abs(pd).max()
    Kfd = np.empty((nq, nq))
    Cfd = np.empty((nq, nq))
    for i in range(nq):
        e = np.zeros(nq)
        e[i] = dq
        Kfd[:, i] = -(_force(belt, conn, p + e, pd) - _force(belt, conn, p - e, pd)) / (2 * dq)
        e[i] = dv
        Cfd[:, i] = -(_force(belt, conn, p, pd + e) - _force(belt, conn, p, pd - e)) / (2 * dv)
    dK = assemble_dense(conn, Kt_e - Kt0_e, nq)
    dC = assemble_dense(conn, Ct_e - Ct0_e, nq)
    # the damping's own share is checked against its own scale, not hidden in the axial terms'
    dK_fd = Kfd - assemble_dense(conn, Kt0_e, nq)
    dC_fd = Cfd - assemble_dense(conn, Ct0_e, nq)
    assert np.abs(dC).max() > 1.0 and np.abs(dK).max() > 1.0
    assert np.abs(dC - dC_fd).max() <= 1e-6 * np.abs(dC).max()
    assert np.abs(dK - dK_fd).max() <= 1e-5 * np.abs(dK).max()
    assert np.linalg.eigvalsh(0.5 * (Ct + Ct.T)).min() > -1e-10 * np.abs(Ct).max()
