"""The immutable model and the mutable data of a compiled drive (as MuJoCo's mjModel / mjData).

:class:`Model` holds everything constant, built once from the drive file by
:func:`beltdrive.engine.build.build`: named, typed fields (NamedTuples of arrays and
numbers, which the compiled functions take as they are).  :class:`Data` holds what a run
changes: the warm-start memory of the LCP (the basis of the previous solution per material
point), the caches of the LCP assembly and of the structured basis solve, and the counters.
Nothing else is mutable.  A sample, a finite-difference Jacobian or any other probe works on
``data.copy()`` and leaves the run as it was.

The state vector is laid out once, by :class:`Layout`: ``[p, p', theta, omega]`` with ``p`` the
nodal belt coordinates (4 per node: x, y, dx/dX, dy/dX), then the coordinates of the bodies and
their velocities (each body's block as it declares it in :class:`BodyModel`; a pulley: its angle
and angular velocity).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit

from .constants import JIT, LCP_CACHE_SLOTS, N_COUNTERS

__all__ = ["Layout", "BeltModel", "PulleyModel", "BodyModel", "ArmModel", "ContactModel", "ProfileTable", "Model", "Data", "new_data",
           "belt_positions", "belt_rates", "body_coordinates", "body_rates"]


class Layout(NamedTuple):
    """The state layout: offsets of the named blocks of y."""

    nq: int  # belt coordinates
    nb: int  # body coordinates (the degrees of freedom the bodies declare; a pulley: one)

    @property
    def n_state(self) -> int:
        return 2 * self.nq + 2 * self.nb

    @property
    def q(self) -> slice:
        return slice(0, self.nq)

    @property
    def qd(self) -> slice:
        return slice(self.nq, 2 * self.nq)

    @property
    def theta(self) -> slice:
        return slice(2 * self.nq, 2 * self.nq + self.nb)

    @property
    def omega(self) -> slice:
        return slice(2 * self.nq + self.nb, self.n_state)

    def blocks(self) -> list[slice]:
        return [self.q, self.qd, self.theta, self.omega]


@njit(inline="always", **JIT)
def belt_positions(layout, y):
    return y[:layout.nq]


@njit(inline="always", **JIT)
def belt_rates(layout, y):
    return y[layout.nq:2 * layout.nq]


@njit(inline="always", **JIT)
def body_coordinates(layout, y):
    return y[2 * layout.nq:2 * layout.nq + layout.nb]


@njit(inline="always", **JIT)
def body_rates(layout, y):
    return y[2 * layout.nq + layout.nb:]


class BeltModel(NamedTuple):
    """The belt in nodal coordinates (Eqs. 1-13): ``conn`` (n, 2) nodes of each element; ``dsdx``
    (G, 4) shape-function derivatives at the axial Gauss points, ``wL`` their weights times L;
    ``EA`` [N], ``etaA`` [N s]; ``Kb`` the 8x8 bending matrix (Eq. 9); ``grav`` (n, 8) element
    gravity forces [N]; ``Ls``, ``first`` the envelope Cholesky factor of the scalar mass matrix
    M_s (M = M_s (x) I_2) and its envelope; ``cT`` the transverse damping [N s/m^2] (a viscous
    force ``-cT (n . r_dot) n`` per unit unstretched length, n the belt's unit normal; not in the
    paper) and ``Sg`` (G, 4) the shape functions at the axial Gauss points, where it is integrated."""

    conn: np.ndarray
    dsdx: np.ndarray
    wL: np.ndarray
    EA: float
    etaA: float
    Kb: np.ndarray
    grav: np.ndarray
    Ls: np.ndarray
    first: np.ndarray
    cT: float
    Sg: np.ndarray


class PulleyModel(NamedTuple):
    """Rigid pulleys on revolute joints (Section 2): joint ``P`` (np, 2) [m], eccentricity ``ecc``
    (np, 2) in the pulley frame [m], ``radius`` [m] the radius of the belt's centreline on the
    pulley (``radius_m + belt.thickness_m / 2``: where the contact acts), ``mass`` [kg], inertia
    about P ``J_P`` [kg m^2]; ``kind`` (KIND_*), ``free`` (not speed-driven: the pulley's degree of
    freedom is integrated and its inverse inertia enters the contact problem); friction ``mu``,
    ``mu0`` (times the wedge factor 1/sin(beta/2) of a grooved pulley); ``g`` the gravity vector
    [m/s^2]; ``damping`` the bearing damping [N m s] (torque ``-damping omega``); a speed-dependent
    torque (KIND_SPEED_TORQUE): ``st_a + st_b omega`` [N m], or, where ``st_table``, the pulley's
    profile of the :class:`ProfileTable` read with omega [rad/s] in place of time (a torque-speed
    table); ``side`` +1 inner wrap, -1 back wrap."""

    P: np.ndarray
    ecc: np.ndarray
    radius: np.ndarray
    mass: np.ndarray
    J_P: np.ndarray
    kind: np.ndarray
    free: np.ndarray
    mu: np.ndarray
    mu0: np.ndarray
    g: np.ndarray
    damping: np.ndarray
    st_a: np.ndarray
    st_b: np.ndarray
    st_table: np.ndarray
    side: np.ndarray


class BodyModel(NamedTuple):
    """What each rigid body declares (:mod:`beltdrive.engine.bodies`): its type ``kind``
    (BODY_*), its block of the body coordinates (``dof0`` the first, ``ndof`` their number), which
    of them are ``free`` (nbody, nd) (integrated under forces; else prescribed), and the wheel
    (pulley index of :class:`PulleyModel`) it carries; ``wheel_body`` (np,) the body carrying each
    wheel.  nd = ``free.shape[1]`` is the largest block."""

    kind: np.ndarray
    dof0: np.ndarray
    ndof: np.ndarray
    free: np.ndarray
    wheel: np.ndarray
    wheel_body: np.ndarray
    arm: np.ndarray


class ArmModel(NamedTuple):
    """Tensioner arms (bodies of type BODY_ARM; ``BodyModel.arm`` indexes them): pivot (na, 2)
    [m], arm length ``L`` [m], inertia about the pivot ``J`` with the pulley's mass,
    ``arm_inertia_kg_m2 + m L^2`` [kg m^2], spring stiffness ``k`` [N m/rad], ``preload`` [N m] at
    the nominal angle ``theta_n`` [rad], viscous damping ``c`` [N m s], dry friction torque ``Tf``
    [N m] regularised with the speed ``w_eps`` [rad/s]."""

    pivot: np.ndarray
    L: np.ndarray
    J: np.ndarray
    k: np.ndarray
    preload: np.ndarray
    theta_n: np.ndarray
    c: np.ndarray
    Tf: np.ndarray
    w_eps: np.ndarray


class ContactModel(NamedTuple):
    """The possible contact points and the contact law (Section 3).

    ``enabled``: false for a belt without pulleys or a drive with contact off.  ``elem``,
    ``S4`` (P, 4): element and shape-function values of each material point; ``always``: listed
    in ``contact.points``; ``first_pt``: at x = 0 (also x = L of the previous element); ``L``
    the element length [m]; ``cc`` (P, P) the scalar compliance c_ij
    (``S(x_i) Mbar^-1 S(x_j)^T = c_ij I_2``); penalty ``Kp`` [N/m], ``Cp`` [N s/m]; velocity
    tolerances ``tol_N``, ``tol_T`` [m/s]; ``inv_tau`` the velocity relaxation [1/s];
    ``check_tol`` the acceptance tolerance of LCP solutions; ``warm``: warm-started LCP
    (``lcp_solver = "warm"``) or Lemke from scratch; ``structured``: basis systems solved through
    the mechanics (:func:`~beltdrive.engine.lcp.structured.structured_basis_solve`);
    ``coincident``: the tangential reference point is the pulley's material point at the belt
    point (``contact.tangential_reference = "coincident"``), else the surface point c + R m;
    ``proj_depth`` [m]: RK4 projects the continuous set's points to no deeper than this after
    every step (``solver.gap_projection_m``, :mod:`beltdrive.engine.projection`), 0: no projection.
    """

    enabled: bool
    elem: np.ndarray
    S4: np.ndarray
    always: np.ndarray
    first_pt: np.ndarray
    L: float
    cc: np.ndarray
    Kp: float
    Cp: float
    tol_N: float
    tol_T: float
    inv_tau: float
    check_tol: float
    warm: bool
    structured: bool
    coincident: bool
    proj_depth: float


class ProfileTable(NamedTuple):
    """Every pulley's profile in one encoding (:mod:`beltdrive.engine.profiles`): pulley k owns the
    term rows ``term_range[k, 0] <= r < term_range[k, 1]`` of ``terms`` (summed when ``is_sum[k]``);
    a table term owns ``tab_t[tab_range[r, 0]:tab_range[r, 1]]`` and the same slice of ``tab_v``."""

    term_range: np.ndarray
    is_sum: np.ndarray
    terms: np.ndarray
    tab_range: np.ndarray
    tab_t: np.ndarray
    tab_v: np.ndarray


class Model(NamedTuple):
    """Everything constant of a compiled drive."""

    layout: Layout
    belt: BeltModel
    pulleys: PulleyModel
    bodies: BodyModel
    arms: ArmModel
    contact: ContactModel
    profiles: ProfileTable


class Data(NamedTuple):
    """What a run changes.

    ``memN``, ``memH``, ``memK`` (P,) bool: the basis of the previous LCP solution per material
    point (lambda_N, lambda_H01, kappa_2 basic), the warm start's guess.  ``gkey``, ``gbuf``: the
    compliance gathered for the current LCP rows (``gkey[0]`` their number, then their material
    points); ``ckey``, ``cbuf``: the inverses of c_FF of the last sets of full points (see
    :func:`~beltdrive.engine.lcp.structured.structured_basis_solve`).  The caches never change a
    result (c is constant).  ``counters``: slots ``C_*`` of :mod:`beltdrive.engine.constants`.
    """

    memN: np.ndarray
    memH: np.ndarray
    memK: np.ndarray
    gkey: np.ndarray
    gbuf: np.ndarray
    ckey: np.ndarray
    cbuf: np.ndarray
    counters: np.ndarray

    def copy(self) -> "Data":
        """An independent copy (a probe on it leaves this data as it is)."""
        return Data(*(a.copy() for a in self))

    def probe(self) -> "Data":
        """A copy for one evaluation that must leave the run as it is (a sample): the warm-start
        memory and the counters copied, the caches shared (they never change a result, and a
        cache of 2 x 4 P^2 values is not worth copying at every sample)."""
        return self._replace(memN=self.memN.copy(), memH=self.memH.copy(), memK=self.memK.copy(),
                             counters=self.counters.copy())


def new_data(n_points: int) -> Data:
    """Fresh data for a model with ``n_points`` possible contact points: every normal force and
    every lambda_H01 basic (continuous, sticking), empty caches, zero counters."""
    P = n_points
    P1 = P + 1
    ckey = np.zeros(LCP_CACHE_SLOTS * P1 + 1, dtype=np.int64)
    ckey[0:LCP_CACHE_SLOTS * P1:P1] = -1
    gkey = np.zeros(2 * P + 1, dtype=np.int64)
    gkey[0] = -1
    return Data(memN=np.ones(P, dtype=np.bool_), memH=np.ones(P, dtype=np.bool_), memK=np.zeros(P, dtype=np.bool_),
                gkey=gkey, gbuf=np.zeros(max(1, 4 * P * P)), ckey=ckey, cbuf=np.zeros(max(1, LCP_CACHE_SLOTS * P * P)),
                counters=np.zeros(N_COUNTERS))
