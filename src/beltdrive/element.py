"""Planar ANCF beam element of Berzeri and Shabana (no shear), Section 2 of the paper.

Element coordinates ``e = [r1, r1', r2, r2']`` (8 values: position and slope
dr/dx at both nodes, x the material coordinate along the unstretched element
of length L).  Cubic Hermite shape functions, ``r(x) = S(x) e``.

Quadrature (Gauss-Legendre, n points integrate degree 2n-1 exactly):

* mass matrix, integrand S^T S of degree 6: 4 points (exact);
* bending, integrand S''^T S'' of degree 2: 2 points (exact), Eq. (9);
* axial force, integrand eps * S_L e of degree 8 in x: 5 points (exact),
  Eqs. (4)-(6).  ``reduced`` axial integration uses 3 points (a known remedy
  against membrane locking; an option, not the default).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np
from numba import njit

__all__ = [
    "shape",
    "shape_dx",
    "shape_dxx",
    "centre_line",
    "ElementData",
    "element_data",
    "AXIAL_POINTS_FULL",
    "AXIAL_POINTS_REDUCED",
]

AXIAL_POINTS_FULL = 5
AXIAL_POINTS_REDUCED = 3


def shape(xi: np.ndarray, L: float) -> np.ndarray:
    """Hermite shape-function values [s1, s2, s3, s4] at xi = x/L (shape (..., 4))."""
    xi = np.asarray(xi, dtype=float)
    return np.stack(
        [
            1 - 3 * xi**2 + 2 * xi**3,
            L * (xi - 2 * xi**2 + xi**3),
            3 * xi**2 - 2 * xi**3,
            L * (-(xi**2) + xi**3),
        ],
        axis=-1,
    )


def shape_dx(xi: np.ndarray, L: float) -> np.ndarray:
    """d/dx of :func:`shape` (shape (..., 4))."""
    xi = np.asarray(xi, dtype=float)
    return np.stack(
        [
            (-6 * xi + 6 * xi**2) / L,
            1 - 4 * xi + 3 * xi**2,
            (6 * xi - 6 * xi**2) / L,
            -2 * xi + 3 * xi**2,
        ],
        axis=-1,
    )


def centre_line(E: np.ndarray, L: float, per_element: int) -> np.ndarray:
    """(n, per_element + 1, 2) points [m] of the centre line r = S(x) e of the elements with
    coordinates E (n, 8: r1, r1', r2, r2') and length L [m], at equal steps of x along each."""
    S = shape(np.linspace(0.0, 1.0, per_element + 1), L)
    return np.stack([E[:, 0::2] @ S.T, E[:, 1::2] @ S.T], axis=-1)


def shape_dxx(xi: np.ndarray, L: float) -> np.ndarray:
    """d²/dx² of :func:`shape` (shape (..., 4))."""
    xi = np.asarray(xi, dtype=float)
    return np.stack(
        [
            (-6 + 12 * xi) / L**2,
            (-4 + 6 * xi) / L,
            (6 - 12 * xi) / L**2,
            (-2 + 6 * xi) / L,
        ],
        axis=-1,
    )


@functools.lru_cache(maxsize=64)
def _shape_dx_at(xi: tuple, L: float) -> np.ndarray:
    """:func:`shape_dx` at the positions ``xi`` (a tuple: the samples ask for the same few
    positions every time), read-only."""
    ds = shape_dx(np.array(xi, dtype=float), L)
    ds.flags.writeable = False
    return ds


def expand(s: np.ndarray) -> np.ndarray:
    """Scalar shape functions (..., 4) -> the 2x8 matrix S = [s1 I, s2 I, s3 I, s4 I]."""
    out = np.zeros(s.shape[:-1] + (2, 8))
    for a in range(4):
        out[..., 0, 2 * a] = s[..., a]
        out[..., 1, 2 * a + 1] = s[..., a]
    return out


def gauss(n: int) -> tuple[np.ndarray, np.ndarray]:
    """Gauss-Legendre points and weights on [0, 1]."""
    x, w = np.polynomial.legendre.leggauss(n)
    return 0.5 * (x + 1.0), 0.5 * w


@njit(cache=True, nogil=True)
def _strain_kernel(E, Ed, ds, rate):
    """Stretch ``lambda = |r'|``, Lagrangian strain ``eps = (|r'|^2 - 1) / 2`` and (``rate``) its
    rate ``r' . r'_dot`` of every element at G positions, each (n, G): ``r' = sum_a ds_ga r_a``
    over the element's 4 nodal vectors of ``E`` (n, 8) (``Ed`` its rates); ``ds`` (1, G, 4) the
    shape-function x-derivatives at the same positions on every element, or (n, G, 4) each
    element its own.  Compiled: the samples call it on small arrays, where NumPy's per-call cost
    is most of the time."""
    n = E.shape[0]
    G = ds.shape[1]
    per = ds.shape[0] > 1
    lam = np.empty((n, G))
    eps = np.empty((n, G))
    epsd = np.zeros((n, G))
    for e in range(n):
        d = ds[e] if per else ds[0]
        for g in range(G):
            rx = 0.0
            ry = 0.0
            vx = 0.0
            vy = 0.0
            for a in range(4):
                rx += d[g, a] * E[e, 2 * a]
                ry += d[g, a] * E[e, 2 * a + 1]
                if rate:
                    vx += d[g, a] * Ed[e, 2 * a]
                    vy += d[g, a] * Ed[e, 2 * a + 1]
            l2 = rx * rx + ry * ry
            lam[e, g] = np.sqrt(l2)
            eps[e, g] = 0.5 * (l2 - 1.0)
            if rate:
                epsd[e, g] = rx * vx + ry * vy
    return lam, eps, epsd


@dataclass(frozen=True)
class ElementData:
    """Constant matrices and quadrature data of one element (all elements are equal).

    Attributes
    ----------
    L : element length [m] (unstretched)
    mass : 8x8 mass matrix rho*A*int S^T S dx [kg, kg m]
    bending : 8x8 bending stiffness EI*int S''^T S'' dx, Eq. (9)
    gravity : 8-vector int S^T dx times rho*A; multiply by g componentwise via :meth:`gravity_force`
    axial_dsdx : (G, 4) shape-function x-derivatives at the axial Gauss points
    axial_wL : (G,) Gauss weights times L
    EA, etaA : axial stiffness [N] and Kelvin damping [N s]
    """

    L: float
    mass: np.ndarray
    bending: np.ndarray
    int_S: np.ndarray
    axial_xi: np.ndarray
    axial_dsdx: np.ndarray
    axial_wL: np.ndarray
    EA: float
    etaA: float
    rhoA: float

    def gravity_force(self, g: np.ndarray) -> np.ndarray:
        """Generalised gravity force of one element, rho*A*int S^T g dx (8,)."""
        return self.rhoA * self.int_S @ np.asarray(g, dtype=float)

    def axial_forces(self, E: np.ndarray, Edot: np.ndarray) -> np.ndarray:
        """Generalised axial elastic plus Kelvin damping forces, Eq. (6), for all elements.

        Parameters
        ----------
        E, Edot : (n, 8) element coordinates and their rates.

        Returns
        -------
        (n, 8) the vector (K_l + C_l) e of every element (internal force; it
        enters the equations of motion with a minus sign).
        """
        n = E.shape[0]
        Ea = E.reshape(n, 4, 2)
        Ead = Edot.reshape(n, 4, 2)
        rp = np.einsum("ga,nak->ngk", self.axial_dsdx, Ea)
        rpd = np.einsum("ga,nak->ngk", self.axial_dsdx, Ead)
        eps = 0.5 * (np.einsum("ngk,ngk->ng", rp, rp) - 1.0)
        epsd = np.einsum("ngk,ngk->ng", rp, rpd)
        sig = (self.EA * eps + self.etaA * epsd) * self.axial_wL
        F = np.einsum("ga,ng,ngk->nak", self.axial_dsdx, sig, rp)
        return F.reshape(n, 8)

    def bending_forces(self, E: np.ndarray) -> np.ndarray:
        """K_M e for all elements, Eq. (9) (n, 8)."""
        return E @ self.bending.T

    def strain(self, E: np.ndarray, Edot: np.ndarray, xi: np.ndarray):
        """Stretch lambda = |r'|, Lagrangian strain eps and its rate at positions xi (n, len(xi))."""
        return self._strain_at(E, Edot, _shape_dx_at(tuple(np.ravel(np.asarray(xi, dtype=float))), self.L))

    def _strain_at(self, E: np.ndarray, Edot: np.ndarray | None, ds: np.ndarray):
        """:meth:`strain` with the shape-function derivatives ``ds`` at the positions, (G, 4) the
        same on every element or (n, G, 4) per element (``Edot`` None: the rate is not computed,
        None is returned for it)."""
        ds3 = np.ascontiguousarray(ds, dtype=float).reshape(-1, ds.shape[-2], 4)
        E = np.ascontiguousarray(E, dtype=float)
        rate = Edot is not None
        Ed = np.ascontiguousarray(Edot, dtype=float) if rate else E
        lam, eps, epsd = _strain_kernel(E, Ed, ds3, rate)
        return lam, eps, (epsd if rate else None)

    def axial_force(self, E: np.ndarray, Edot: np.ndarray, xi: np.ndarray) -> np.ndarray:
        """True axial force (tension) [N] at positions xi of every element (n, len(xi)).

        The second Piola-Kirchhoff force ``A*(E*eps + eta*eps_dot)`` (Eq. 1) times the
        stretch ``lambda = |r'|``: the force transmitted through the deformed cross-section.
        """
        return self.axial_force_with(E, Edot, _shape_dx_at(tuple(np.ravel(np.asarray(xi, dtype=float))), self.L))

    def axial_force_with(self, E: np.ndarray, Edot: np.ndarray, ds: np.ndarray) -> np.ndarray:
        """:meth:`axial_force` with the shape-function x-derivatives ``ds`` at the positions:
        (G, 4) the same G positions on every element, or (n, G, 4) each element its own."""
        lam, eps, epsd = self._strain_at(E, Edot, ds)
        return lam * (self.EA * eps + self.etaA * epsd)

    def strain_energy(self, E: np.ndarray) -> float:
        """Axial plus bending strain energy [J], with the axial quadrature of the forces
        (exact with full integration; with reduced integration the energy whose gradient
        the forces are)."""
        _, eps, _ = self._strain_at(E, None, self.axial_dsdx)
        axial = 0.5 * self.EA * np.sum(eps**2 * self.axial_wL)
        bend = 0.5 * float(np.sum((E @ self.bending) * E))
        return float(axial + bend)

    def dissipation(self, E: np.ndarray, Edot: np.ndarray) -> float:
        """Dissipated power int eta*A*eps_dot^2 dx over all elements [W] (axial quadrature of the forces)."""
        _, _, epsd = self._strain_at(E, Edot, self.axial_dsdx)
        return float(self.etaA * np.sum(epsd**2 * self.axial_wL))


def element_data(
    L: float,
    rho: float,
    E: float,
    eta: float,
    A: float,
    I: float,
    reduced_axial: bool = False,
) -> ElementData:
    """Build the constant element data for an element of length ``L`` [m].

    Parameters are the density rho [kg/m^3], Young's modulus E [Pa], Kelvin
    damping factor eta [Pa s], area A [m^2] and second moment I [m^4].
    """
    xm, wm = gauss(4)
    S = expand(shape(xm, L))
    mass = rho * A * L * np.einsum("g,gij,gik->jk", wm, S, S)
    int_S = L * np.einsum("g,gij->ji", wm, S)  # (8, 2)
    xb, wb = gauss(2)
    Sxx = expand(shape_dxx(xb, L))
    bending = E * I * L * np.einsum("g,gij,gik->jk", wb, Sxx, Sxx)
    xa, wa = gauss(AXIAL_POINTS_REDUCED if reduced_axial else AXIAL_POINTS_FULL)
    return ElementData(
        L=L,
        mass=mass,
        bending=bending,
        int_S=int_S,
        axial_xi=xa,
        axial_dsdx=shape_dx(xa, L),
        axial_wL=wa * L,
        EA=E * A,
        etaA=eta * A,
        rhoA=rho * A,
    )
