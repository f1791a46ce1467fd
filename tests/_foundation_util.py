"""Shared helpers of the foundation tests (not a test module)."""

from __future__ import annotations

import math

import numpy as np

from beltdrive.model import parse_drive

# Table 1 of the paper (Cepon & Boltezar 2009)
RHO, E_MOD, ETA, AREA, INERTIA = 1036.0, 1.0e8, 5000.0, 1.0e-4, 2.08e-10
EA, EI, RHOA = E_MOD * AREA, E_MOD * INERTIA, RHO * AREA

#: Table 1's belt material as drive-file lines (no braces: it can be joined to str.format templates)
BELT_MATERIAL_TOML = """density_kg_m3 = 1036.0
youngs_modulus_Pa = 1.0e8
damping_Pa_s = 5000.0
area_m2 = 1.0e-4
inertia_m4 = 2.08e-10
"""

#: a free ring (no pulleys, 8 elements, L0 = 1 m at 10 m/s) as a str.format template of the step,
#: the end time and the output interval [s]; stability.stable_step: 2.0e-4 s
RING_TOML_TEMPLATE = """
name = "tiny_ring"
[belt]
""" + BELT_MATERIAL_TOML + """elements = 8
natural_length_m = 1.0
initial_speed_m_s = 10.0
ring = {{ center_m = [0.0, 0.0], radius_m = 0.159154943 }}
[solver]
step_s = {step}
t_end_s = {t_end}
output_interval_s = {out}
"""


def ring_drive(elements: int = 12, eta: float = ETA, speed: float = 0.0, natural_length: float = 1.0,
               radius: float | None = None, inertia: float = INERTIA, step: float = 1e-5, t_end: float = 1e-3,
               **solver):
    """A free ring (no pulleys); by default laid at its natural length (radius L0 / 2 pi)."""
    if radius is None:
        radius = natural_length / (2.0 * math.pi)
    return parse_drive({
        "name": "test_ring",
        "belt": dict(density_kg_m3=RHO, youngs_modulus_Pa=E_MOD, damping_Pa_s=eta, area_m2=AREA,
                     inertia_m4=inertia, elements=elements, natural_length_m=natural_length,
                     initial_speed_m_s=speed, ring={"radius_m": radius}),
        "solver": {"step_s": step, "t_end_s": t_end, "progress": False, **solver},
    })


def rotate_pairs(E: np.ndarray, R: np.ndarray) -> np.ndarray:
    """Apply the 2x2 rotation R to every (x, y) pair of element coordinates (n, 8)."""
    n = E.shape[0]
    return (E.reshape(n, 4, 2) @ R.T).reshape(n, 8)


def rot(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s], [s, c]])


def cross_z(omega: float, v: np.ndarray) -> np.ndarray:
    """omega e_z x v for an array of (x, y) pairs (..., 2)."""
    return omega * np.stack([-v[..., 1], v[..., 0]], axis=-1)


def rigid_rates(E: np.ndarray, v0, omega: float, centre) -> np.ndarray:
    """Element-coordinate rates of the rigid motion v(r) = v0 + omega x (r - centre).

    Positions (pairs 0 and 2) move with the rigid velocity field; slopes (pairs 1
    and 3) are material vectors and rotate: d r'/dt = omega x r'.
    """
    n = E.shape[0]
    P = E.reshape(n, 4, 2)
    out = np.empty_like(P)
    for a in (0, 2):
        out[:, a] = np.asarray(v0) + cross_z(omega, P[:, a] - np.asarray(centre))
    for a in (1, 3):
        out[:, a] = cross_z(omega, P[:, a])
    return out.reshape(n, 8)
