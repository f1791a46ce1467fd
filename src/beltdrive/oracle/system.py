"""The oracle's system: the reference NumPy right-hand side in the paper's reduced coordinates
(Q2 from the QR decomposition of the connectivity, Eqs. 11-13), an independent check of the
engine (:mod:`beltdrive.engine`) used by the tests and the benchmark.

State vector ``y = [q_B, q_B', theta, omega]``: reduced belt coordinates
(Eq. 12) and their rates, then every pulley's angle and angular velocity.

Pulleys (Section 2, Fig. 1): rigid, revolute joint to ground at P; the only
degree of freedom is theta, so Eq. (14) reduces to ``J_P theta'' = torque``
with the inertia about P, ``J_P = J + m |e|^2``.  A speed-driven pulley follows
its profile exactly (its column of H_qq is zero) and the joint torque needed
for that is an output.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .. import geometry
from ..belt import BeltMesh, build_mesh
from ..element import element_data
from ..engine.build import belt_path_of, natural_length_of
from ..engine.constants import DRIVE_KINDS as _KINDS
from ..engine.constants import KIND_FREE, KIND_SPEED, KIND_TORQUE
from ..model import Drive
from ..profiles import evaluate

__all__ = ["PulleySet", "CompiledSystem", "compile_drive", "nodal_state", "reduced_state", "KIND_FREE", "KIND_TORQUE",
           "KIND_SPEED"]



def rot(theta: float) -> np.ndarray:
    """Transformation matrix A(theta) of Eq. (15)."""
    c, s = np.cos(theta), np.sin(theta)
    return np.array([[c, -s], [s, c]])


def rot_dtheta(theta: float) -> np.ndarray:
    """A_theta = dA/dtheta."""
    c, s = np.cos(theta), np.sin(theta)
    return np.array([[-s, -c], [c, -s]])


@dataclass
class PulleySet:
    """Arrays describing all pulleys (in drive-file order)."""

    names: list[str]
    P: np.ndarray  # (np, 2) joint positions [m]
    radius: np.ndarray  # (np,) [m]
    ecc: np.ndarray  # (np, 2) eccentricity in the pulley frame [m]
    mass: np.ndarray  # (np,) [kg]
    J_P: np.ndarray  # (np,) inertia about P [kg m^2]
    kind: np.ndarray  # (np,) KIND_*
    profiles: list[Any]
    theta0: np.ndarray
    mu: np.ndarray  # sliding friction
    mu0: np.ndarray  # static friction

    @property
    def n(self) -> int:
        return len(self.names)

    def centre(self, k: int, theta: float) -> np.ndarray:
        """Geometric centre P + A(theta) u_e [m]."""
        return self.P[k] + rot(theta) @ self.ecc[k]

    def prescribed(self, t: float, theta: np.ndarray, omega: np.ndarray):
        """Angular velocity (profile where speed-driven, state otherwise), prescribed
        accelerations (0 where not prescribed) and external torques at time t."""
        om = omega.copy()
        alpha = np.zeros(self.n)
        torque = np.zeros(self.n)
        for k, (kind, prof) in enumerate(zip(self.kind, self.profiles)):
            if kind == KIND_SPEED:
                om[k], alpha[k] = evaluate(prof, t)
            elif kind == KIND_TORQUE:
                torque[k] = evaluate(prof, t)[0]
        return om, alpha, torque

    def gravity_torque(self, theta: np.ndarray, g: np.ndarray) -> np.ndarray:
        """Torque about P of the weight acting at the geometric centre [N m]."""
        out = np.zeros(self.n)
        for k in range(self.n):
            arm = rot(theta[k]) @ self.ecc[k]
            out[k] = self.mass[k] * (arm[0] * g[1] - arm[1] * g[0])
        return out


@dataclass
class CompiledSystem:
    """Everything constant of a drive, and the right-hand side of the equations of motion."""

    drive: Drive
    mesh: BeltMesh
    pulleys: PulleySet
    path: geometry.BeltPath
    gravity: np.ndarray
    y0: np.ndarray
    belt_gravity: np.ndarray  # (n, 8) generalised gravity forces
    route: list[int] = field(default_factory=list)  # pulley indices in running order
    contact: Any = None
    counters: dict = field(default_factory=lambda: {"rhs": 0})

    # ------------------------------------------------------------ layout
    @property
    def nq(self) -> int:
        return self.mesh.nq

    @property
    def layout(self):
        from ..engine.model import Layout

        return Layout(nq=self.nq, nb=self.pulleys.n)  # one body coordinate per pulley

    @property
    def n_state(self) -> int:
        return 2 * self.nq + 2 * self.pulleys.n

    def split(self, y: np.ndarray):
        nq, npul = self.nq, self.pulleys.n
        return y[:nq], y[nq:2 * nq], y[2 * nq:2 * nq + npul], y[2 * nq + npul:]

    # ------------------------------------------------------------ dynamics
    def rhs(self, t: float, y: np.ndarray, info: dict | None = None) -> np.ndarray:
        """dy/dt of Eq. (27) with the contact forces of Section 3 (when enabled).

        ``info``, when given, receives the quantities worth recording
        (contact forces, pulley torques).
        """
        self.counters["rhs"] += 1
        q, qd, theta, omega = self.split(y)
        mesh = self.mesh
        E = mesh.element_coords(q)
        Ed = mesh.element_rates(qd)
        Qe = self.belt_gravity - mesh.internal_forces(E, Ed)
        pul = self.pulleys
        om, alpha_p, torque_ext = pul.prescribed(t, theta, omega)
        torque = torque_ext + pul.gravity_torque(theta, self.gravity)
        free = pul.kind != KIND_SPEED
        # h of Eq. (25): accelerations without contact forces.
        h_belt = mesh.solve_mass(mesh.reduce_force(Qe))
        h_pul = np.where(free, torque / pul.J_P, alpha_p)
        belt_torque = np.zeros(pul.n)
        if self.contact is not None:
            dq_c, belt_torque = self.contact.forces(t, E, Ed, theta, om, h_belt, h_pul, info)
            h_belt = h_belt + dq_c
            h_pul = h_pul + np.where(free, belt_torque / pul.J_P, 0.0)
        if info is not None:
            info["belt_torque"] = belt_torque
            # Joint torque that realises a prescribed speed (reaction), or the applied torque.
            react = pul.J_P * alpha_p - belt_torque - pul.gravity_torque(theta, self.gravity)
            info["drive_torque"] = np.where(free, torque_ext, react)
            info["omega"] = om
        dtheta = om
        return np.concatenate([qd, h_belt, dtheta, h_pul])

    @property
    def names(self) -> list[str]:
        return self.pulleys.names

    @property
    def has_contact(self) -> bool:
        return self.contact is not None

    @property
    def rhs_evaluations(self) -> int:
        return self.counters["rhs"]

    def sample(self, t: float, y: np.ndarray, bp_xi: np.ndarray, record_nodes: bool = True) -> dict:
        """The recorded quantities at (t, y) (as :func:`beltdrive.engine.output.sample`); the
        counters and the contact model's memory are left as they were."""
        info: dict = {}
        saved = self.contact.snapshot() if self.contact is not None else None
        rhs_count = self.counters["rhs"]
        self.rhs(t, y, info)
        self.counters["rhs"] = rhs_count
        if saved is not None:
            self.contact.restore(saved)
        q, qd, theta, _ = self.split(y)
        E = self.mesh.element_coords(q)
        Ed = self.mesh.element_rates(qd)
        rec = {
            "theta_rad": theta.copy(),
            "omega_rad_s": info["omega"].copy(),
            "drive_torque_Nm": info["drive_torque"].copy(),
            "belt_torque_Nm": info["belt_torque"].copy(),
            "axial_force_N": self.mesh.element.axial_force(E, Ed, bp_xi).ravel(),
            "kinetic_energy_J": self.mesh.kinetic_energy(qd),
            "strain_energy_J": self.mesh.strain_energy(q),
        }
        if record_nodes:
            rec["nodes"] = self.mesh.nodes(q)
        rec["bearing_torque_Nm"] = np.zeros(len(theta))  # the oracle's pulleys have no bearing damping
        rec.update(info.get("record", {}))
        if self.contact is not None:
            from ..engine.output import slip_ratios

            rec["slip_ratio"] = slip_ratios(self.contact._output_view(), info["omega"])
        return rec

    def energy(self, y: np.ndarray) -> dict:
        """Kinetic and strain energy of the belt [J] (gravity and pulleys excluded)."""
        q, qd, _, _ = self.split(y)
        return {"kinetic": self.mesh.kinetic_energy(qd), "strain": self.mesh.strain_energy(q)}


def _pulley_set(drive: Drive) -> PulleySet:
    ps = drive.pulleys
    ecc = np.array([p.eccentricity_m for p in ps], dtype=float).reshape(-1, 2)
    mass = np.array([p.mass_kg for p in ps], dtype=float)
    return PulleySet(
        names=[p.name for p in ps],
        P=np.array([p.center_m for p in ps], dtype=float).reshape(-1, 2),
        radius=np.array([p.radius_m for p in ps], dtype=float),
        ecc=ecc,
        mass=mass,
        J_P=np.array([p.inertia_kg_m2 for p in ps], dtype=float) + mass * np.sum(ecc**2, axis=1),
        kind=np.array([_KINDS[p.drive.kind] for p in ps], dtype=int),
        profiles=[p.drive.profile for p in ps],
        theta0=np.array([p.initial_angle_rad for p in ps], dtype=float),
        mu=np.array([p.mu_sliding for p in ps], dtype=float),
        mu0=np.array([p.mu_static for p in ps], dtype=float),
    )


def compile_drive(drive: Drive, reduction: str = "qr", contact: bool | None = None) -> CompiledSystem:
    """Compile a validated drive into a :class:`CompiledSystem`.

    Raises
    ------
    geometry.GeometryError
        When the belt cannot be wrapped around the pulleys.
    """
    b = drive.belt
    if b.transverse_damping_N_s_m2 > 0:
        raise NotImplementedError("the oracle has no transverse damping (belt.transverse_damping_N_s_m2)")
    path = belt_path_of(drive)
    L0 = natural_length_of(drive, path)
    el = element_data(L0 / b.elements, b.density_kg_m3, b.youngs_modulus_Pa, b.damping_Pa_s, b.area_m2,
                      b.inertia_m4, reduced_axial=b.reduced_axial_integration)
    mesh = build_mesh(el, b.elements, closed=True, reduction=reduction)
    nodes, nodes_dot = geometry.place_belt(path, b.elements, L0, speed=b.initial_speed_m_s)
    pul = _pulley_set(drive)
    g = np.array(drive.gravity_m_s2, dtype=float)
    q0 = mesh.reduced_from_nodes(nodes)
    qd0 = mesh.reduced_rates_from_nodes(nodes_dot)
    omega0 = np.array([evaluate(p, 0.0)[0] if k == KIND_SPEED else 0.0 for k, p in zip(pul.kind, pul.profiles)])
    y0 = np.concatenate([q0, qd0, pul.theta0, omega0])
    belt_g = np.tile(el.gravity_force(g), (b.elements, 1))
    index = {p.name: k for k, p in enumerate(drive.pulleys)}
    system = CompiledSystem(drive=drive, mesh=mesh, pulleys=pul, path=path, gravity=g, y0=y0,
                            belt_gravity=belt_g, route=[index[p.name] for p in drive.route])
    use_contact = drive.contact.enabled and pul.n > 0 if contact is None else contact
    if use_contact:
        from .contact import ContactModel  # imported lazily: the belt alone does not need it

        system.contact = ContactModel(system)
    return system


# --------------------------------------------------------------------------- state conversion
def nodal_state(reference: CompiledSystem, y: np.ndarray) -> np.ndarray:
    """State of ``reference`` (any reduction) in the engine's nodal coordinates."""
    nq = reference.nq
    q, qd, rest = y[:nq], y[nq:2 * nq], y[2 * nq:]
    p = reference.mesh.nodes(q).ravel()
    E = reference.mesh.element_rates(qd)
    nodes_dot = np.empty((reference.mesh.n_nodes, 4))
    nodes_dot[reference.mesh.conn[:, 0]] = E[:, :4]
    nodes_dot[reference.mesh.conn[:, 1]] = E[:, 4:]
    return np.concatenate([p, nodes_dot.ravel(), rest])


def reduced_state(reference: CompiledSystem, engine, y: np.ndarray) -> np.ndarray:
    """An engine state, or state derivative, in the coordinates of ``reference`` (the map is
    linear: the belt's connectivity constraints are homogeneous, e_p = 0)."""
    if np.any(reference.mesh.e_p != 0.0):
        raise ValueError("reference has inhomogeneous constraints")
    nq = engine.nq
    p, pd, rest = y[:nq], y[nq:2 * nq], y[2 * nq:]
    if reference.mesh.reduction == "nodal":
        return np.concatenate([p, pd, rest])
    T = reference.mesh.T
    return np.concatenate([T.T @ (engine.mesh.T @ p), T.T @ (engine.mesh.T @ pd), rest])
