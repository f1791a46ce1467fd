"""The engine: one implementation of the physics, compiled with Numba (every function runs
uncompiled with ``NUMBA_DISABLE_JIT=1``).

* :mod:`.model`: the immutable :class:`~.model.Model` and the mutable :class:`~.model.Data`;
  :mod:`.build` builds them from a drive file, :mod:`.system` holds them for Python;
* physics: :mod:`.belt` (element forces, mass solve), :mod:`.bodies` (the bodies: their
  coordinates, inertia and wheel kinematics, the one interface of the contact code to them),
  :mod:`.profiles`, :mod:`.contact` (kinematics, forces), :mod:`.lcp` (assembly, structured
  solve, warm start, Lemke, policy), :mod:`.rhs` (the right-hand side in stages);
* :mod:`.integrate`: RK4 over (model, data), the output specification, the run;
* :mod:`.output`: what a sample records;
* :mod:`.cache_guard`: Numba's cache is cleared when any engine source changed (Numba alone
  checks only each kernel's own file).
"""

from .build import build
from .constants import Status
from .integrate import SaveAt, integrate
from .model import Data, Model
from .system import System

from .cache_guard import guard as _guard_cache

_guard_cache()

__all__ = ["build", "Status", "SaveAt", "integrate", "Data", "Model", "System"]
