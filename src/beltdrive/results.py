"""Results: samples taken during a run, the NetCDF file and the summary.

``results.nc`` (NetCDF-4 classic model, :mod:`beltdrive.ncformat`) holds, against ``time`` [s]:

* ``theta_rad``, ``omega_rad_s``, ``drive_torque_Nm`` (applied torque of a
  torque-driven pulley; joint torque that realises the speed of a speed-driven
  one), ``belt_torque_Nm`` (torque the belt exerts on the pulley) — dims (time, pulley);
* ``nodes`` — nodal coordinates [x, y, x', y'] (dims time, node, coord);
* ``axial_force_N`` — true axial force at the recorded belt points (dims time, bp),
  with their material coordinate ``bp_x_m``;
* ``kinetic_energy_J``, ``strain_energy_J`` of the belt;
* contact and span quantities when the drive has contact (see :mod:`beltdrive.engine.output`).

The file grows while the run proceeds: ``time`` is an unlimited dimension, and the
:class:`Recorder` appends its samples in chunks of ``output.chunk_samples``
(:class:`ResultsFile`).  Between two chunks the file is closed, so a run stopped at any moment
(Ctrl-C, SIGTERM, SIGKILL, a crash) leaves a readable file holding every sample of the last
chunk written.  The global attributes ``status``, ``complete`` and ``message`` say whether the
run finished (:data:`STATUS_RUNNING` and ``complete = 0`` while it runs).

``summary.json`` holds the means over the averaging window (see README).
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .engine.output import RECORD_VARIABLES, record_layout

__all__ = ["Recorder", "ResultsFile", "write_results", "write_summary", "STATUS_RUNNING", "bytes_per_sample"]

#: the ``status`` attribute of results.nc while the run has not finished (or was killed)
STATUS_RUNNING = -1
#: target size of one HDF5 chunk of a time-dependent variable [bytes]
CHUNK_BYTES = 1 << 20


def _record_layout(system) -> dict:
    if hasattr(system, "model"):
        return record_layout(system)
    return system.contact.record_layout if system.contact is not None else {}


@dataclass
class Recorder:
    """Collects the samples of a system (:class:`~beltdrive.engine.system.System`, or the oracle's
    :class:`~beltdrive.oracle.system.CompiledSystem`) at output times: ``system.sample(t, y, ...)``
    gives what is recorded.

    Without ``sink`` every sample stays in memory (``data``, ``times``).  With a
    :class:`ResultsFile` ``sink`` the samples are appended to the file every ``chunk_samples``
    samples (and on :meth:`flush`), and the memory holds one chunk at most; the whole run is
    read back from the file where needed (:meth:`window_mean`, :meth:`dataset`).
    """

    system: object
    points_per_element: int = 1
    record_nodes: bool = True
    data: dict = field(default_factory=dict)
    times: list = field(default_factory=list)
    sink: "ResultsFile | None" = None
    chunk_samples: int = 200
    #: samples already in the sink
    n_flushed: int = 0

    def __post_init__(self) -> None:
        k = self.points_per_element
        self.bp_xi = (np.arange(k) + 0.5) / k

    def __call__(self, t: float, y: np.ndarray) -> None:
        rec = self.system.sample(t, y, self.bp_xi, self.record_nodes)
        self.times.append(t)
        for key, val in rec.items():
            self.data.setdefault(key, []).append(np.asarray(val))
        if self.sink is not None and len(self.times) >= self.chunk_samples:
            self.flush()

    @property
    def n_samples(self) -> int:
        """Samples taken (flushed and in memory)."""
        return self.n_flushed + len(self.times)

    @property
    def last(self) -> dict | None:
        """The last sample taken (in memory), or None."""
        if not self.times:
            return None
        return {key: vals[-1] for key, vals in self.data.items()}

    def flush(self) -> None:
        """Append the samples in memory to the sink (nothing without a sink)."""
        if self.sink is None or not self.times:
            return
        self.sink.append(self, self.n_flushed)
        self.n_flushed += len(self.times)
        self.times = []
        self.data = {}

    # ------------------------------------------------------------ output
    def dataset(self, attrs: dict | None = None):
        """The samples as an :class:`xarray.Dataset` (CF-style units in attributes): those in
        memory, or (with a sink) the whole file read back."""
        if self.sink is not None:
            import xarray as xr

            self.flush()
            with xr.open_dataset(self.sink.path) as ds:
                out = ds.load()
            if attrs:
                out.attrs.update(attrs)
            return out
        return self.memory_dataset(attrs)

    def memory_dataset(self, attrs: dict | None = None):
        """The samples in memory as an :class:`xarray.Dataset`."""
        import xarray as xr

        sysm = self.system
        L = sysm.mesh.element.L
        n_el = sysm.mesh.n_elements
        coords = {
            "time": ("time", np.asarray(self.times, dtype=float), {"units": "s", "long_name": "time"}),
            "pulley": ("pulley", np.array(sysm.names, dtype=object)),
            "bp": ("bp", np.arange(n_el * self.points_per_element)),
            "node": ("node", np.arange(sysm.mesh.n_nodes)),
            "coord": ("coord", np.array(["x", "y", "dx_dX", "dy_dX"], dtype=object)),
        }
        bp_x = ((np.arange(n_el)[:, None] + self.bp_xi[None, :]) * L).ravel()
        dims = dict(RECORD_VARIABLES)
        extra = _record_layout(sysm)
        dims.update(extra.get("vars", {}))
        coords.update(extra.get("coords", {}))
        data_vars = {}
        for key, vals in self.data.items():
            d, units, long = dims[key]
            data_vars[key] = (d, np.stack(vals) if vals else np.zeros((0,)), {"units": units, "long_name": long})
        ds = xr.Dataset(data_vars=data_vars, coords=coords, attrs=attrs or {})
        ds["bp_x_m"] = ("bp", bp_x, {"units": "m", "long_name": "material coordinate of recorded belt point"})
        return ds

    def window_mean(self, key: str, window: tuple[float, float]) -> np.ndarray | None:
        """Mean of a recorded quantity over samples with window[0] <= t <= window[1] (read back
        from the sink, window only, when the samples are in a file)."""
        if self.sink is not None:
            self.flush()
            return self.sink.window_mean(key, window)
        t = np.asarray(self.times)
        sel = (t >= window[0] - 1e-12) & (t <= window[1] + 1e-12)
        if not np.any(sel) or key not in self.data:
            return None
        return np.mean(np.stack(self.data[key])[sel], axis=0)


def bytes_per_sample(recorder: Recorder) -> int:
    """Size of one sample in memory [bytes] (from the last sample taken; 0 before the first)."""
    last = recorder.last
    return 0 if last is None else int(sum(np.asarray(v).nbytes for v in last.values()) + 8)


class ResultsFile:
    """``results.nc`` written while the run proceeds.

    The first :meth:`append` creates the file from the recorder's chunk through xarray (the same
    layout as a file written at once: :func:`beltdrive.ncformat.portable`, NETCDF4_CLASSIC), with
    ``time`` unlimited and every time-dependent variable chunked along time; later chunks are
    appended with netCDF4-python.  The file is opened and closed around every chunk, so that it
    is consistent on disk between chunks.  ``attrs``: the global attributes (``status`` is
    :data:`STATUS_RUNNING` and ``complete`` 0 until :meth:`finish`).
    """

    def __init__(self, path: str | Path, attrs: dict, exists: bool = False) -> None:
        # The writer takes no HDF5 file lock, so that a reader holding the file open (xarray,
        # ncview, a notebook watching the run) cannot make the next append fail.
        os.environ.setdefault("HDF5_USE_FILE_LOCKING", "FALSE")
        self.path = Path(path)
        self.attrs = dict(attrs)
        self.exists = exists

    def append(self, recorder: Recorder, start: int) -> None:
        """Write the recorder's samples in memory at time indices ``start``, ``start + 1``, ...
        (creating the file when it does not exist yet)."""
        if not self.exists:
            if start != 0:
                raise RuntimeError(f"{self.path}: cannot start a results file at sample {start}")
            self._create(recorder.memory_dataset(), recorder.chunk_samples)
            self.exists = True
            return
        import netCDF4

        with netCDF4.Dataset(self.path, "a") as nc:
            unlimited = nc.dimensions["time"].isunlimited()
            if unlimited:
                n = len(recorder.times)
                nc.variables["time"][start:start + n] = np.asarray(recorder.times, dtype=float)
                for key, vals in recorder.data.items():
                    nc.variables[key][start:start + n] = np.stack(vals)
        if unlimited:
            _fsync(self.path)
            return
        # A file whose time dimension is not its unlimited one (an empty dimension, e.g. a belt
        # without pulleys, is unlimited in the classic model): the whole file is rewritten.
        import xarray as xr

        with xr.open_dataset(self.path) as old:
            old = old.isel(time=slice(0, start)).load()
        new = recorder.memory_dataset()
        merged = xr.concat([old, new], dim="time", data_vars="minimal", coords="minimal", compat="override",
                           join="override")
        merged.attrs = old.attrs
        self._create(merged, recorder.chunk_samples, keep_attrs=True)

    def _create(self, ds, chunk_samples: int, keep_attrs: bool = False) -> None:
        from .ncformat import NC_FORMAT, portable

        if not keep_attrs:
            ds.attrs = {**self.attrs, "status": STATUS_RUNNING, "complete": 0,
                        "message": "running: the run has not finished (or was killed)"}
        ds, encoding = portable(ds)
        # the classic model has one unlimited dimension, and a dimension of length 0 is unlimited
        empty = [d for d, n in ds.sizes.items() if n == 0 and d != "time"]
        unlimited = [] if empty else ["time"]
        for name, var in ds.variables.items():
            if unlimited and var.dims and var.dims[0] == "time":
                row = int(np.prod(var.shape[1:], dtype=np.int64)) * var.dtype.itemsize
                ct = max(1, min(max(1, chunk_samples), CHUNK_BYTES // max(row, 1)))
                encoding.setdefault(name, {})["chunksizes"] = (ct, *var.shape[1:])
        tmp = self.path.with_name("." + self.path.name + ".partial")
        try:
            ds.to_netcdf(tmp, format=NC_FORMAT, encoding=encoding, unlimited_dims=unlimited)
            _fsync(tmp)
        except BaseException:
            tmp.unlink(missing_ok=True)
            raise
        tmp.replace(self.path)

    def finish(self, status: int, message: str, complete: bool, extra: dict | None = None) -> None:
        """Set the global attributes of the stopped run."""
        if not self.exists:
            return
        import netCDF4

        with netCDF4.Dataset(self.path, "a") as nc:
            nc.setncattr("status", np.int32(status))
            nc.setncattr("complete", np.int32(1 if complete else 0))
            nc.setncattr("message", message)
            for k, v in (extra or {}).items():
                nc.setncattr(k, v)
        _fsync(self.path)

    def n_samples(self) -> int:
        """Number of samples in the file (0 when there is none)."""
        if not self.path.exists():
            return 0
        import netCDF4

        with netCDF4.Dataset(self.path) as nc:
            return len(nc.dimensions["time"])

    def window_mean(self, key: str, window: tuple[float, float]) -> np.ndarray | None:
        """Mean of ``key`` over the samples with window[0] <= t <= window[1], reading the window only."""
        if not self.path.exists():
            return None
        import netCDF4

        with netCDF4.Dataset(self.path) as nc:
            if key not in nc.variables:
                return None
            nc.variables["time"].set_auto_mask(False)
            t = np.asarray(nc.variables["time"][:], dtype=float)
            sel = np.flatnonzero((t >= window[0] - 1e-12) & (t <= window[1] + 1e-12))
            if sel.size == 0:
                return None
            var = nc.variables[key]
            var.set_auto_mask(False)
            vals = np.asarray(var[int(sel[0]):int(sel[-1]) + 1], dtype=float)
        return np.mean(vals, axis=0)


def _fsync(path: Path) -> None:
    try:
        fd = os.open(path, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def write_summary(out_dir: str | Path, summary: dict) -> None:
    """Write ``summary.json`` into ``out_dir`` atomically (temporary file, then rename)."""
    out = Path(out_dir)
    tmp = out / ".summary.json.partial"
    try:
        tmp.write_text(json.dumps(summary, indent=2) + "\n")
        with open(tmp, "rb") as f:
            os.fsync(f.fileno())
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    tmp.replace(out / "summary.json")


def write_results(out_dir: str | Path, dataset, summary: dict) -> None:
    """Write a whole ``dataset`` as ``results.nc`` and ``summary`` as ``summary.json`` into
    ``out_dir`` (created if needed), each through a temporary file and a rename.  The NetCDF
    layout is :func:`beltdrive.ncformat.portable` (types MATLAB's ``ncread`` and h5py read).
    (:func:`beltdrive.simulation.simulate` writes results.nc incrementally instead.)"""
    from .ncformat import NC_FORMAT, portable

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    ds, encoding = portable(dataset)
    tmp_nc = out / ".results.nc.partial"
    try:
        ds.to_netcdf(tmp_nc, format=NC_FORMAT, encoding=encoding)
    except BaseException:
        tmp_nc.unlink(missing_ok=True)
        raise
    tmp_nc.replace(out / "results.nc")
    write_summary(out, summary)
