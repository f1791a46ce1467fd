"""The belt as an assembly of ANCF elements: connectivity, QR reduction, Eqs. (10)-(13).

The element coordinates of all elements ``e = {e^1, ..., e^n}`` (8n values)
are tied by linear connectivity constraints ``C_eB e = c`` (node 2 of element j
equals node 1 of element j+1; a closed belt also ties the last element to the
first; tests may add constraints such as a clamp).  Eq. (11): the QR
decomposition of C_eB^T gives Q2, an orthonormal basis of the admissible
motions, and ``e = e_p + Q2 q_B`` (e_p = 0 for the homogeneous connectivity
constraints).  Eq. (13): ``q_B'' = Mbar^-1 Q2^T Q_eB`` with ``Mbar = Q2^T M Q2``
factorised once.

``reduction="nodal"`` replaces Q2 by the Boolean assembly matrix B (``e = B p``
with p the nodal coordinates); both span the same space, so they give the same
accelerations (a test proves it).  The nodal form has a banded mass matrix.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np
import scipy.linalg as sla

from .element import ElementData

__all__ = ["BeltMesh", "build_mesh"]


@dataclass
class BeltMesh:
    """Topology and reduction of the belt (constant during a run).

    Attributes
    ----------
    element : constant element data (all elements are equal)
    n_elements, n_nodes : counts (closed: equal; open: n_nodes = n_elements + 1)
    closed : whether the belt is a closed loop
    conn : (n_elements, 2) node indices of each element
    T : (8n, nq) map from reduced to element coordinates (Q2 or B)
    e_p : (8n,) particular solution of the constraints
    reduction : "qr" or "nodal"
    """

    element: ElementData
    n_elements: int
    n_nodes: int
    closed: bool
    conn: np.ndarray
    T: np.ndarray
    e_p: np.ndarray
    reduction: str
    mbar_cho: tuple
    mbar: np.ndarray

    @property
    def nq(self) -> int:
        return self.T.shape[1]

    @property
    def natural_length(self) -> float:
        return self.element.L * self.n_elements

    # ------------------------------------------------------------ coordinate maps
    def element_coords(self, q: np.ndarray) -> np.ndarray:
        """(n, 8) element coordinates e = e_p + T q."""
        return (self.e_p + self.T @ q).reshape(self.n_elements, 8)

    def element_rates(self, qd: np.ndarray) -> np.ndarray:
        """(n, 8) element velocities T q'."""
        return (self.T @ qd).reshape(self.n_elements, 8)

    def nodes_to_elements(self, nodes: np.ndarray) -> np.ndarray:
        """(n_nodes, 4) nodal coordinates -> (n, 8) element coordinates."""
        return np.concatenate([nodes[self.conn[:, 0]], nodes[self.conn[:, 1]]], axis=1)

    def reduced_from_nodes(self, nodes: np.ndarray) -> np.ndarray:
        """Reduced coordinates q with e_p + T q = element coordinates of ``nodes``.

        Exact when the nodes satisfy the constraints (least squares otherwise).
        """
        e = self.nodes_to_elements(nodes).ravel() - self.e_p
        if self.reduction == "nodal":
            return nodes.ravel().copy()
        return self.T.T @ e  # T orthonormal

    def reduced_rates_from_nodes(self, nodes_dot: np.ndarray) -> np.ndarray:
        ed = self.nodes_to_elements(nodes_dot).ravel()
        if self.reduction == "nodal":
            return nodes_dot.ravel().copy()
        return self.T.T @ ed

    def nodes(self, q: np.ndarray) -> np.ndarray:
        """(n_nodes, 4) nodal coordinates of reduced state q."""
        return self.nodes_of_elements(self.element_coords(q))

    def nodes_of_elements(self, E: np.ndarray) -> np.ndarray:
        """(n_nodes, 4) nodal coordinates of the element coordinates ``E`` (n, 8)."""
        out = np.empty((self.n_nodes, 4))
        out[self.conn[:, 0]] = E[:, :4]
        out[self.conn[:, 1]] = E[:, 4:]
        return out

    # ------------------------------------------------------------ dynamics
    def reduce_force(self, Qe: np.ndarray) -> np.ndarray:
        """Q2^T Q_eB (Eq. 13): element forces (n, 8) or (8n,) -> reduced forces (nq,)."""
        return self.T.T @ np.ravel(Qe)

    def solve_mass(self, f: np.ndarray) -> np.ndarray:
        """Mbar^-1 f with the factorisation computed once."""
        return sla.cho_solve(self.mbar_cho, f, check_finite=False)

    def internal_forces(self, E: np.ndarray, Ed: np.ndarray) -> np.ndarray:
        """(n, 8) elastic + damping + bending generalised forces (enter with a minus sign)."""
        return self.element.axial_forces(E, Ed) + self.element.bending_forces(E)

    def kinetic_energy(self, qd: np.ndarray) -> float:
        return 0.5 * float(qd @ self.mbar @ qd)

    def strain_energy(self, q: np.ndarray) -> float:
        return self.element.strain_energy(self.element_coords(q))


def _connectivity(n_el: int, closed: bool) -> np.ndarray:
    """C_eB: rows e^j[4:8] - e^{j+1}[0:4] = 0."""
    n_links = n_el if closed else n_el - 1
    C = np.zeros((4 * n_links, 8 * n_el))
    for j in range(n_links):
        k = (j + 1) % n_el
        for c in range(4):
            C[4 * j + c, 8 * j + 4 + c] = 1.0
            C[4 * j + c, 8 * k + c] = -1.0
    return C


def build_mesh(
    element: ElementData,
    n_elements: int,
    closed: bool = True,
    reduction: Literal["qr", "nodal"] = "qr",
    extra_constraints: tuple[np.ndarray, np.ndarray] | None = None,
) -> BeltMesh:
    """Assemble the belt and compute Q2 (or B) and the factorised reduced mass.

    Parameters
    ----------
    element : data of one element
    n_elements : number of elements
    closed : closed loop (belt) or open chain (tests, free or constrained ends)
    reduction : "qr" (Eq. 11, the paper) or "nodal" (Boolean assembly)
    extra_constraints : (C, c) further linear constraints ``C e = c`` on the
        element coordinates, e.g. a clamp; only with ``reduction="qr"``.
    """
    n = n_elements
    n_nodes = n if closed else n + 1
    conn = np.stack([np.arange(n), (np.arange(n) + 1) % n_nodes], axis=1)
    C = _connectivity(n, closed)
    c = np.zeros(C.shape[0])
    if extra_constraints is not None:
        if reduction != "qr":
            raise ValueError("extra constraints need reduction='qr'")
        C = np.vstack([C, extra_constraints[0]])
        c = np.concatenate([c, extra_constraints[1]])
    if reduction == "qr":
        Q, R = np.linalg.qr(C.T, mode="complete")  # Eq. (11)
        m = C.shape[0]
        R1 = R[:m, :m]
        if np.min(np.abs(np.diag(R1))) < 1e-12 * np.max(np.abs(np.diag(R1))):
            raise ValueError("belt constraints are dependent")
        Q1, T = Q[:, :m], Q[:, m:]
        e_p = Q1 @ sla.solve_triangular(R1, c, trans="T")
    elif reduction == "nodal":
        T = np.zeros((8 * n, 4 * n_nodes))
        for j in range(n):
            for side in range(2):
                node = conn[j, side]
                for k in range(4):
                    T[8 * j + 4 * side + k, 4 * node + k] = 1.0
        e_p = np.zeros(8 * n)
    else:
        raise ValueError(f"unknown reduction {reduction!r}")
    # Mbar = T^T M T with M block diagonal (one 8x8 block per element).
    Tb = T.reshape(n, 8, -1)
    MT = np.einsum("ij,njq->niq", element.mass, Tb)
    mbar = np.einsum("nip,niq->pq", Tb, MT)
    mbar = 0.5 * (mbar + mbar.T)
    cho = sla.cho_factor(mbar)
    return BeltMesh(
        element=element,
        n_elements=n,
        n_nodes=n_nodes,
        closed=closed,
        conn=conn,
        T=T,
        e_p=e_p,
        reduction=reduction,
        mbar_cho=cho,
        mbar=mbar,
    )
