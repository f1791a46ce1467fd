"""A finished run as the viewing commands (``plot``, ``animate``, ``export``) read it.

:func:`load_run` reads ``DIR/results.nc`` and ``DIR/summary.json`` and the drive stored in the
results file; :class:`Run` adds what the figures need: the averaging window, span labels, the
belt's centre line and the contact points in the plane.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .model import Drive, DriveFileError, parse_drive

__all__ = ["RunDirError", "Run", "load_run", "unit_label"]


class RunDirError(ValueError):
    """A folder that holds no readable results of ``beltdrive run``."""


#: CF unit strings of results.nc in the notation of axis labels and CSV headers
_UNIT_LABELS = {"rad s-1": "rad/s", "N m-1": "N/m", "m s-1": "m/s", "1": "-"}


def unit_label(units: str) -> str:
    """``"rad s-1"`` -> ``"rad/s"`` (axis labels, CSV headers)."""
    return _UNIT_LABELS.get(units, units)


@dataclass
class Run:
    """The results of one run (loaded into memory)."""

    path: Path
    ds: object  # xarray.Dataset
    summary: dict
    drive: Drive
    _system: object = field(default=None, repr=False)
    #: averaging window [s] replacing the run's own (``--window`` of plot and export)
    window_override: tuple[float, float] | None = None

    @property
    def window(self) -> tuple[float, float]:
        """The averaging window [s]: ``window_override``, else summary.json's ``window_s``."""
        if self.window_override is not None:
            return float(self.window_override[0]), float(self.window_override[1])
        w = self.summary.get("window_s") or [float(self.ds["time"][0]), float(self.ds["time"][-1])]
        return float(w[0]), float(w[1])

    @property
    def pulley_names(self) -> list[str]:
        return [str(n) for n in self.ds["pulley"].values] if "pulley" in self.ds.coords else []

    @property
    def has_contact(self) -> bool:
        return "contact_pulley" in self.ds.variables

    def span_labels(self) -> list[str]:
        """``"driver -> driven"`` for each span of ``span_tension_N`` (from summary.json)."""
        n = self.ds.sizes.get("span", 0)
        spans = self.summary.get("spans") or []
        if len(spans) == n:
            return [f"{s['from']} -> {s['to']}" for s in spans]
        return [f"span {i}" for i in range(n)]

    # ------------------------------------------------------------ geometry in the plane
    @property
    def system(self):
        """The compiled drive (:func:`beltdrive.engine.build.build`): mesh, pulley geometry and
        the possible contact points."""
        if self._system is None:
            from .engine.build import build

            self._system = build(self.drive)
        return self._system

    def pulley_centres(self, i: int) -> np.ndarray:
        """(n_pulleys, 2) geometric centres at sample ``i`` [m]: Eq. (15) for a pulley on a fixed
        bearing, and where its arm holds it for a tensioner pulley (the engine's
        :func:`beltdrive.engine.bodies.wheel_centres` of the body coordinates recorded at ``i``:
        the pulleys' angles ``theta_rad``, the arms' angles ``arm_angle_rad``)."""
        from .engine.bodies import wheel_centres
        from .engine.constants import BODY_ARM

        model = self.system.model
        bodies = model.bodies
        qb = np.zeros(int(np.sum(bodies.ndof)))
        theta = self.ds["theta_rad"].values[i]
        arm = self.ds["arm_angle_rad"].values[i] if "arm_angle_rad" in self.ds else None
        for b in range(bodies.kind.shape[0]):
            qb[bodies.dof0[b]] = theta[bodies.wheel[b]]  # a pulley's angle: the body's first coordinate
            if bodies.kind[b] == BODY_ARM:
                qb[bodies.dof0[b] + 1] = arm[bodies.arm[b]]
        return wheel_centres(model, qb)

    def belt_curve(self, i: int, per_element: int = 8) -> np.ndarray:
        """(n_elements, per_element + 1, 2) points of the belt's centre line at sample ``i``: the
        element interpolation r = S(x) e (:func:`beltdrive.element.centre_line`) [m]."""
        from .element import centre_line

        mesh = self.system.mesh
        return centre_line(mesh.nodes_to_elements(self.ds["nodes"].values[i]), mesh.element.L, per_element)

    def contact_points(self, i: int) -> np.ndarray:
        """(n_cp, 2) positions of the possible contact points at sample ``i`` [m]."""
        pts = self.system.points
        E = self.system.mesh.nodes_to_elements(self.ds["nodes"].values[i])[pts.elem]
        return np.stack([np.sum(E[:, 0::2] * pts.S4, axis=1), np.sum(E[:, 1::2] * pts.S4, axis=1)], axis=-1)


def load_run(path: str | Path) -> Run:
    """Read a run's folder.

    Raises
    ------
    RunDirError
        No ``results.nc``/``summary.json`` there, or they cannot be read.
    """
    import xarray as xr

    d = Path(path)
    if not d.is_dir():
        raise RunDirError(f"{d}: no such folder (run `beltdrive run DRIVE --out {d}` first)")
    missing = [f for f in ("results.nc", "summary.json") if not (d / f).is_file()]
    if missing:
        raise RunDirError(f"{d}: no {' and no '.join(missing)} (run `beltdrive run` first)")
    try:
        summary = json.loads((d / "summary.json").read_text())
        with xr.open_dataset(d / "results.nc") as ds:
            ds = ds.load()
    except (OSError, ValueError) as exc:
        raise RunDirError(f"{d}: cannot read the results ({exc})") from None
    if "drive_json" not in ds.attrs:
        raise RunDirError(f"{d}/results.nc: no drive_json attribute (not written by beltdrive run)")
    try:
        drive = parse_drive(json.loads(ds.attrs["drive_json"]))
    except (DriveFileError, ValueError) as exc:
        raise RunDirError(f"{d}/results.nc: the stored drive is not valid ({exc})") from None
    if ds.sizes.get("time", 0) == 0:
        raise RunDirError(f"{d}/results.nc: holds no samples")
    return Run(path=d, ds=ds, summary=summary, drive=drive)
