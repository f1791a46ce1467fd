"""A compiled drive as Python sees it: the model, the data of the run, the initial state and what
the output needs of the drive (element, mesh, path, names).  Built by
:func:`beltdrive.engine.build.build`."""

from __future__ import annotations

import dataclasses
import functools
from dataclasses import dataclass, replace

import numpy as np

from ..belt import BeltMesh
from ..element import ElementData
from ..geometry import BeltPath
from ..model import Drive
from .constants import CONTACT_COUNTERS, C_RHS, FLOAT_COUNTERS, STATUS_OK
from .integrate import SimulationError
from .model import Data, Model
from .rhs import evaluate, rhs

__all__ = ["ContactPoints", "System"]


@dataclass(frozen=True)


class ContactPoints:
    """The possible contact points for the output: element, fraction ``xi`` of its length,
    material coordinate ``X`` [m], shape functions and their x-derivatives there."""

    elem: np.ndarray
    xi: np.ndarray
    X: np.ndarray
    S4: np.ndarray
    dS4: np.ndarray

    @property
    def n(self) -> int:
        return len(self.elem)


@dataclass


class System:
    """Model, data, initial state and the drive's description."""

    drive: Drive
    model: Model
    data: Data
    y0: np.ndarray
    element: ElementData
    mesh: BeltMesh  # nodal mesh (output: nodes, energies)
    path: BeltPath
    route: list[int]  # pulley indices in running order
    names: list[str]
    theta0: np.ndarray
    points: ContactPoints
    #: reported in summary.json (performance.engine)
    engine: str = "compiled"

    # ------------------------------------------------------------ layout
    @property
    def layout(self):
        return self.model.layout

    @property
    def nq(self) -> int:
        return self.model.layout.nq

    @property
    def n_state(self) -> int:
        return self.model.layout.n_state

    @property
    def has_contact(self) -> bool:
        return bool(self.model.contact.enabled)

    @functools.cached_property
    def centres0(self) -> np.ndarray:
        """The wheel centres in the initial state (np, 2) [m] (computed once: ``y0`` is not
        changed after the system is built)."""
        from .bodies import wheel_centres

        return wheel_centres(self.model, np.ascontiguousarray(self.split(self.y0)[2]))

    def split(self, y: np.ndarray):
        """``(p, p', theta, omega)`` views of y."""
        return tuple(y[s] for s in self.layout.blocks())

    def copy(self) -> "System":
        """The same model with a copy of the data: a probe on it leaves this run as it is."""
        return replace(self, data=self.data.copy())

    def base_fields(self) -> dict:
        """The fields of :class:`System` of this system (what a subclass for another
        integrator, :mod:`~beltdrive.engine.moreau_system` or :mod:`~beltdrive.engine.rk4_mean`,
        is built from)."""
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(System)}

    # ------------------------------------------------------------ dynamics
    def evaluate(self, t: float, y: np.ndarray):
        """The :class:`~beltdrive.engine.rhs.Evaluation` at (t, y) on this system's data."""
        return evaluate(self.model, self.data, float(t), np.ascontiguousarray(y, dtype=float))

    def rhs(self, t: float, y: np.ndarray) -> np.ndarray:
        """dy/dt at (t, y) (updates the data: warm-start memory, counters)."""
        st, dy = rhs(self.model, self.data, float(t), np.ascontiguousarray(y, dtype=float))
        if st != STATUS_OK:
            raise SimulationError(f"the contact LCP at t = {t:.6g} s could not be solved")
        return dy

    def sample(self, t: float, y: np.ndarray, bp_xi: np.ndarray, record_nodes: bool = True) -> dict:
        """What a sample records at (t, y) (:func:`beltdrive.engine.output.sample`); leaves this
        system's data as it is."""
        from .output import sample

        return sample(self, t, y, bp_xi, record_nodes)

    # ------------------------------------------------------------ counters
    @property
    def rhs_evaluations(self) -> int:
        return int(self.data.counters[C_RHS])

    def contact_counters(self) -> dict:
        """The contact counters of summary.json."""
        c = self.data.counters
        return {k: (float(c[i]) if k in FLOAT_COUNTERS else int(c[i])) for k, i in CONTACT_COUNTERS.items()}

    def energy(self, y: np.ndarray) -> dict:
        """Kinetic and strain energy of the belt [J] (gravity and pulleys excluded)."""
        p, pd, _, _ = self.split(y)
        return {"kinetic": self.mesh.kinetic_energy(pd), "strain": self.mesh.strain_energy(p)}
