"""ANCF element and belt assembly: rigid-body motion, mass, uniform stretch (Section 2, Eqs. 1-10).

Every expectation is computed independently of the element code: rigid-body
kinematics, a dense numerical integral of the kinetic energy, rho*A*L0 and the
axial force of the Lagrangian strain, T = EA*lam*(lam^2 - 1)/2.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import simpson

from beltdrive.belt import build_mesh
from beltdrive.element import element_data, gauss, shape
from beltdrive.geometry import place_belt, ring_path

from _foundation_util import AREA, E_MOD, EA, ETA, INERTIA, RHO, RHOA, rigid_rates, rot, rotate_pairs

EPS = np.finfo(float).eps


def straight(L: float, angle: float, p1=(0.0, 0.0), lam: float = 1.0) -> np.ndarray:
    """Element coordinates (1, 8) of a straight element with uniform stretch lam."""
    t = np.array([math.cos(angle), math.sin(angle)])
    p1 = np.asarray(p1, dtype=float)
    return np.concatenate([p1, lam * t, p1 + lam * L * t, lam * t])[None, :]


def element(L: float = 0.05, eta: float = ETA):
    return element_data(L, RHO, E_MOD, eta, AREA, INERTIA)


def perturbed_loop(n: int, seed: int, amp: float = 0.05):
    """A closed loop of n elements: a ring with random perturbations of all nodal coordinates."""
    el = element_data(1.0 / n, RHO, E_MOD, ETA, AREA, INERTIA)
    mesh = build_mesh(el, n)
    nodes, _ = place_belt(ring_path((0.3, -0.2), 1.0 / (2 * math.pi)), n, 1.0)
    rng = np.random.default_rng(seed)
    nodes = nodes + amp * rng.standard_normal(nodes.shape) * np.array([1 / (2 * math.pi)] * 2 + [1.0] * 2)
    return el, mesh, mesh.nodes_to_elements(nodes)


# --------------------------------------------------------------------------- rigid motion
@pytest.mark.parametrize("angle", [0.0, 0.3, 2.5, math.pi, -2.0])
def test_rigid_motion_of_straight_element_gives_no_force(angle):
    L = 0.05
    el = element(L)
    E = straight(L, angle, p1=(0.7, -1.3))  # unstretched, rotated by a large angle and translated
    Ed = rigid_rates(E, v0=(3.0, -2.0), omega=40.0, centre=(0.1, 0.2))  # translation + rotation
    F_axial = el.axial_forces(E, Ed)
    F_bend = el.bending_forces(E)
    # Reference: the force of a 1 % stretch of the same element (about EA * 0.01 = 100 N).
    F_ref = np.max(np.abs(el.axial_forces(straight(L, angle, lam=1.01), np.zeros((1, 8)))))
    # Round-off only: |r'|^2 - 1 is exact to a few ulp, so the forces are ~ EA * 1e-15 and
    # K_M e cancels entries of size EI/L^3 * |e| ~ 300 N to ~1e-13 N.  1e-11 * F_ref = 1e-9 N.
    assert np.max(np.abs(F_axial)) < 1e-11 * F_ref
    assert np.max(np.abs(F_bend)) < 1e-11 * F_ref
    # the damping part alone (rigid velocity, strain rate r'.r'_dot = 0)
    assert np.max(np.abs(F_axial - el.axial_forces(E, np.zeros_like(E)))) < 1e-11 * F_ref


def test_rigid_rotation_of_a_loop_rotates_its_forces_and_has_no_damping():
    el, mesh, E = perturbed_loop(10, seed=3)
    rng = np.random.default_rng(4)
    Ed_generic = rng.standard_normal(E.shape)
    R = rot(1.234)
    F = mesh.internal_forces(E, Ed_generic)
    F_rot = mesh.internal_forces(rotate_pairs(E, R), rotate_pairs(Ed_generic, R))
    # Objectivity: forces of the rotated configuration are the rotated forces (round-off, 1e-12 of max|F|).
    assert np.max(np.abs(F_rot - rotate_pairs(F, R))) < 1e-12 * np.max(np.abs(F))

    # A rigid velocity field on the same (deformed) loop dissipates nothing: the
    # Kelvin force eta*A*int(eps_dot S_L) e vanishes because eps_dot = r'.(omega x r') = 0.
    Ed_rigid = rigid_rates(E, v0=(2.0, 1.0), omega=25.0, centre=(0.0, 0.5))
    F_damp_rigid = el.axial_forces(E, Ed_rigid) - el.axial_forces(E, np.zeros_like(E))
    assert el.dissipation(E, Ed_rigid) < 1e-20
    # Compare with the damping force of a generic velocity of the same size: 1e-12 relative (round-off).
    Ed_scaled = Ed_generic * np.linalg.norm(Ed_rigid) / np.linalg.norm(Ed_generic)
    F_damp_generic = el.axial_forces(E, Ed_scaled) - el.axial_forces(E, np.zeros_like(E))
    assert np.max(np.abs(F_damp_generic)) > 1.0  # the check below is not trivially satisfied
    assert np.max(np.abs(F_damp_rigid)) < 1e-12 * np.max(np.abs(F_damp_generic))


def _rigid_kinetic_energy_integral(curve, L, v0, omega, centre, n=4001):
    """0.5*rho*A*int |v0 + omega x (r(x) - c)|^2 dx over [0, L], by Simpson's rule on n points."""
    x = np.linspace(0.0, L, n)
    r = curve(x)
    v = np.asarray(v0) + omega * np.stack([-(r[:, 1] - centre[1]), r[:, 0] - centre[0]], axis=1)
    return 0.5 * RHOA * simpson(np.sum(v**2, axis=1), x=x)


def test_kinetic_energy_of_rigid_motion_of_straight_element():
    L, angle, p1 = 0.3, 0.7, np.array([0.2, -0.1])
    v0, omega, centre = np.array([1.5, -0.4]), 30.0, np.array([0.5, 0.8])
    el = element(L)
    E = straight(L, angle, p1=p1)
    Ed = rigid_rates(E, v0, omega, centre)[0]
    T_ancf = 0.5 * Ed @ el.mass @ Ed
    t = np.array([math.cos(angle), math.sin(angle)])
    T_num = _rigid_kinetic_energy_integral(lambda x: p1 + x[:, None] * t, L, v0, omega, centre)
    # Closed form of a thin rod: 0.5 m |v_G|^2 + 0.5 (m L^2/12) omega^2.
    m = RHOA * L
    vG = v0 + omega * np.array([-(p1 + 0.5 * L * t - centre)[1], (p1 + 0.5 * L * t - centre)[0]])
    T_rod = 0.5 * m * vG @ vG + 0.5 * m * L**2 / 12.0 * omega**2
    # The integrand is quadratic in x: Simpson is exact, so only round-off remains (1e-12).
    assert T_ancf == pytest.approx(T_num, rel=1e-12)
    assert T_ancf == pytest.approx(T_rod, rel=1e-12)


@pytest.mark.parametrize("reduction", ["qr", "nodal"])
def test_kinetic_energy_of_rigid_motion_of_a_loop(reduction):
    """0.5 qd^T Mbar qd of the assembled loop = dense integral of the rigid-motion kinetic energy."""
    el, mesh, E = perturbed_loop(8, seed=5)
    mesh = build_mesh(el, 8, reduction=reduction)
    v0, omega, centre = np.array([0.4, -1.1]), 12.0, np.array([0.3, 0.1])
    nodes = E[:, :4].copy()  # node j = first node of element j
    nodes_dot = rigid_rates(mesh.nodes_to_elements(nodes), v0, omega, centre)[:, :4]
    T_ancf = mesh.kinetic_energy(mesh.reduced_rates_from_nodes(nodes_dot))
    T_num = 0.0
    for j in range(8):
        def curve(x, e=E[j]):
            s = shape(x / el.L, el.L)
            return np.einsum("ga,ak->gk", s, e.reshape(4, 2))
        T_num += _rigid_kinetic_energy_integral(curve, el.L, v0, omega, centre)
    # The integrand is a degree-6 polynomial; Simpson on 4001 points errs by ~1e-15 relative.
    assert T_ancf == pytest.approx(T_num, rel=1e-11)


# --------------------------------------------------------------------------- mass
@pytest.mark.parametrize("reduction", ["qr", "nodal"])
@pytest.mark.parametrize("closed", [True, False])
def test_total_mass_equals_rho_A_L0(reduction, closed):
    n, L0 = 10, 0.87
    el = element_data(L0 / n, RHO, E_MOD, ETA, AREA, INERTIA)
    ux = np.array([1.0, 0, 0, 0, 1.0, 0, 0, 0])  # unit x-translation of one element
    assert ux @ el.mass @ ux == pytest.approx(RHOA * L0 / n, rel=1e-13)  # 1^T M 1 (x): round-off
    mesh = build_mesh(el, n, closed=closed, reduction=reduction)
    nodes_dot = np.zeros((mesh.n_nodes, 4))
    nodes_dot[:, 0] = 1.0  # uniform unit x-velocity
    m = 2.0 * mesh.kinetic_energy(mesh.reduced_rates_from_nodes(nodes_dot))
    assert m == pytest.approx(RHOA * L0, rel=1e-12)  # round-off of Q2^T M Q2 (1e-12)


# --------------------------------------------------------------------------- uniform stretch
@pytest.mark.parametrize("lam", [1.05, 0.97])
def test_uniformly_stretched_straight_element(lam):
    """True force T = EA*lam*(lam^2 - 1)/2 (= stretch x second Piola-Kirchhoff force EA*(lam^2-1)/2)."""
    L, angle = 0.05, 0.4
    el = element(L)
    E = straight(L, angle, p1=(0.1, 0.2), lam=lam)
    xi = np.linspace(0.0, 1.0, 7)
    T_expected = EA * lam * (lam**2 - 1.0) / 2.0
    S2_expected = EA * (lam**2 - 1.0) / 2.0
    T = el.axial_force(E, np.zeros_like(E), xi)
    lam_g, eps, _ = el.strain(E, np.zeros_like(E), xi)
    # Exact polynomial kinematics: equality to round-off (1e-12 relative).
    np.testing.assert_allclose(T, T_expected, rtol=1e-12)
    np.testing.assert_allclose(EA * eps, S2_expected, rtol=1e-12)
    np.testing.assert_allclose(lam_g, lam, rtol=1e-14)
    # Generalised force from virtual work: dW = T t.(dr2 - dr1); slopes carry nothing
    # (int S_a' dx = S_a(L) - S_a(0) = 0 for the slope shape functions).
    t = np.array([math.cos(angle), math.sin(angle)])
    Q_expected = np.concatenate([-T_expected * t, [0, 0], T_expected * t, [0, 0]])
    Q = el.axial_forces(E, np.zeros_like(E))[0]
    np.testing.assert_allclose(Q, Q_expected, rtol=0, atol=1e-12 * abs(T_expected))
    # Kelvin term: uniform stretch rate lam_dot gives eps_dot = lam*lam_dot and
    # T = lam*(EA*eps + eta*A*eps_dot).
    lam_dot = 0.8
    Ed = np.concatenate([[0, 0], lam_dot * t, lam_dot * L * t, lam_dot * t])[None, :]
    T_visc = el.axial_force(E, Ed, xi)
    np.testing.assert_allclose(T_visc, lam * (S2_expected + ETA * AREA * lam * lam_dot), rtol=1e-12)


def _ring_power(n: int, lam: float):
    """Virtual power of the generalised axial forces of a ring (radius R, stretch lam) under
    a uniform radial expansion R_dot = 1, and the Gauss-point axial forces."""
    L0 = 1.0
    R = lam * L0 / (2 * math.pi)
    el = element_data(L0 / n, RHO, E_MOD, ETA, AREA, INERTIA)
    mesh = build_mesh(el, n)
    nodes, _ = place_belt(ring_path((0.1, -0.2), R), n, L0)
    E = mesh.nodes_to_elements(nodes)
    phi = np.arange(n) * 2 * math.pi / n
    # radial expansion at unit rate: r_dot = n_hat, and the slope lam*t grows as lam_dot = 2 pi / L0
    nd = np.stack([np.cos(phi), np.sin(phi), -(2 * math.pi / L0) * np.sin(phi), (2 * math.pi / L0) * np.cos(phi)],
                  axis=1)
    Ed = mesh.nodes_to_elements(nd)
    Q = el.axial_forces(E, np.zeros_like(E))  # elastic part
    xi, _ = gauss(5)
    return float(np.sum(Ed * Q)), el.axial_force(E, np.zeros_like(E), xi)


def test_uniformly_stretched_ring():
    """e_dot . Q for R_dot = 1 equals T * d(length)/dt = T * 2 pi (virtual work, dW = T d(length))."""
    lam = 1.02
    T = EA * lam * (lam**2 - 1.0) / 2.0
    P48, Tg48 = _ring_power(48, lam)
    P24, _ = _ring_power(24, lam)
    err48 = P48 / (2 * math.pi * T) - 1.0
    err24 = P24 / (2 * math.pi * T) - 1.0
    # The only error is the Hermite interpolation of the circle, O((2 pi/n)^4): measured
    # -3.5e-4 (n = 24) and -2.2e-5 (n = 48).  Tolerance 1e-4 at n = 48, and the error must
    # fall with the 4th power of the element length (ratio 16; accept 12-20).
    assert abs(err48) < 1e-4
    assert 12.0 < err24 / err48 < 20.0
    # Recorded true axial force at the Gauss points (measured within 3.1e-5 at n = 48).
    np.testing.assert_allclose(Tg48, T, rtol=1e-4)
