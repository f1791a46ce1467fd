"""The belt on its pulleys over time (``beltdrive animate DIR --out drive.mp4|drive.gif``).

Each frame is one sample of ``results.nc``:

* the belt's centre line (the element interpolation of the recorded nodes), coloured by the
  axial force (one colour scale for the whole animation);
* the pulleys, with a radius drawn from the centre so that their rotation shows;
* the contact forces: at every contact point the force of the pulley on the belt per unit
  length, ``f_N m + f_T t`` (normal m outward, tangent t in the running direction), drawn from
  the belt outward, coloured by the point's contact set (stick, slip, impact): the stick and
  slip zones of that instant (a sliding point's line leans by the friction angle); a scale
  bar gives N/m.

The format follows the suffix of ``--out``: ``.gif`` (matplotlib's Pillow writer), ``.mp4``
(matplotlib's FFmpeg writer, with the ``ffmpeg`` binary of the imageio-ffmpeg package), or
``.png`` for one frame (``--at`` S, default the last sample).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .engine.constants import SET_IMPACT, SET_SLIDING, SET_STICKING
from .rundata import Run

__all__ = ["animate_run", "frame_indices", "ffmpeg_path", "AnimationError", "FORMATS"]

FORMATS = (".gif", ".mp4", ".png")
SET_COLOURS = {SET_STICKING: "tab:green", SET_SLIDING: "tab:red", SET_IMPACT: "tab:orange"}
SET_LABELS = {SET_STICKING: "stick", SET_SLIDING: "slip", SET_IMPACT: "impact"}


class AnimationError(ValueError):
    """An animation that cannot be written (unknown format, no ffmpeg)."""


def ffmpeg_path() -> str:
    """The ``ffmpeg`` binary shipped by the imageio-ffmpeg package (a dependency)."""
    try:
        import imageio_ffmpeg
    except ImportError:  # pragma: no cover - a dependency
        raise AnimationError("MP4 needs the imageio-ffmpeg package (pip install imageio-ffmpeg); "
                             "or write a .gif") from None
    return imageio_ffmpeg.get_ffmpeg_exe()


def frame_indices(times: np.ndarray, t_start: float | None, t_stop: float | None, max_frames: int) -> np.ndarray:
    """Sample indices of the frames: those in [t_start, t_stop], evenly thinned to at most
    ``max_frames`` (first and last kept)."""
    t = np.asarray(times)
    lo = -np.inf if t_start is None else t_start - 1e-12
    hi = np.inf if t_stop is None else t_stop + 1e-12
    idx = np.flatnonzero((t >= lo) & (t <= hi))
    if idx.size > max_frames:
        idx = idx[np.unique(np.round(np.linspace(0, idx.size - 1, max_frames)).astype(int))]
    return idx


class _Scene:
    """The artists of one frame, updated in place."""

    def __init__(self, run: Run, frames: np.ndarray, dpi: int) -> None:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        from matplotlib.collections import LineCollection
        from matplotlib.lines import Line2D
        from matplotlib.patches import Circle

        self.run = run
        ds = run.ds
        sysm = run.system
        pul = sysm.model.pulleys
        self.R = pul.radius
        n_pul = len(sysm.names)
        F = ds["axial_force_N"].values[frames]
        fmin, fmax = float(np.nanmin(F)), float(np.nanmax(F))
        if fmax - fmin < 1e-9 * max(abs(fmax), 1.0):
            fmin, fmax = fmin - 1.0, fmax + 1.0
        self.norm = matplotlib.colors.Normalize(fmin, fmax)
        self.cmap = matplotlib.colormaps["plasma"]
        self.contact = run.has_contact
        # force scale: the 99th percentile of f_N over the frames (not the impact peaks) is
        # drawn as 0.3 of the smallest radius
        f_ref = 1.0
        if self.contact:
            fN = np.abs(ds["f_N_N_m"].values[frames])
            fN = fN[np.isfinite(fN) & (fN > 0)]
            f_ref = float(np.percentile(fN, 99)) if fN.size else 1.0
        self.f_ref = f_ref
        r_min = float(np.min(self.R)) if n_pul else 0.05
        self.len_N = 0.3 * r_min / f_ref
        # extent: every belt point and pulley rim over the frames, plus the force lines
        pts = np.concatenate([run.belt_curve(i, 2).reshape(-1, 2) for i in frames])
        if n_pul:
            c = np.concatenate([run.pulley_centres(i) for i in frames])
            rr = np.tile(self.R, len(frames))
            pts = np.concatenate([pts, c - rr[:, None], c + rr[:, None]])
        pad = 0.4 * r_min + 0.02 * float(np.ptp(pts, axis=0).max())
        lo, hi = pts.min(axis=0) - pad, pts.max(axis=0) + pad

        # an even number of pixels each way (the yuv420p frames of an MP4 need it)
        w_px = 800
        h_px = int(round((w_px * 0.8 * (hi[1] - lo[1]) / (hi[0] - lo[0]) + 160) / 2)) * 2
        self.fig, self.ax = plt.subplots(figsize=(w_px / dpi, h_px / dpi), dpi=dpi)
        ax = self.ax
        ax.set_aspect("equal")
        ax.set_xlim(lo[0], hi[0])
        ax.set_ylim(lo[1], hi[1])
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.grid(True, lw=0.3, alpha=0.4)
        self.circles, self.spokes, self.labels = [], [], []
        for k in range(n_pul):
            circ = Circle((0, 0), self.R[k], fc="0.92", ec="0.35", lw=1.0, zorder=1)
            ax.add_patch(circ)
            self.circles.append(circ)
            (sp,) = ax.plot([], [], "-", color="0.35", lw=1.2, zorder=2)
            self.spokes.append(sp)
            self.labels.append(ax.text(0, 0, sysm.names[k], ha="center", va="center", fontsize=9,
                                       color="0.25", zorder=2.5,
                                       bbox=dict(boxstyle="round,pad=0.2", fc="0.92", ec="none", alpha=0.85)))
        self.belt = LineCollection([], cmap=self.cmap, norm=self.norm, linewidths=3.0, zorder=4)
        ax.add_collection(self.belt)
        cb = self.fig.colorbar(self.belt, ax=ax, shrink=0.8, pad=0.02)
        cb.set_label("belt axial force [N]")
        self.forces = LineCollection([], linewidths=1.3, zorder=3)
        ax.add_collection(self.forces)
        self.title = ax.set_title("", pad=34 if self.contact else 6)
        if self.contact:
            handles = [Line2D([], [], color=SET_COLOURS[s], lw=2, label=SET_LABELS[s])
                       for s in (SET_STICKING, SET_SLIDING, SET_IMPACT)]
            ax.legend(handles=handles, loc="lower center", fontsize=8, ncol=3, bbox_to_anchor=(0.5, 1.0),
                      frameon=False, title="contact force on the belt per unit length, f_N m + f_T t",
                      title_fontsize=8)
            # scale bar
            ref = _nice(self.f_ref)
            x0, y0 = lo[0] + 0.04 * (hi[0] - lo[0]), lo[1] + 0.05 * (hi[1] - lo[1])
            ax.plot([x0, x0 + ref * self.len_N], [y0, y0], "-", color="0.2", lw=2)
            ax.text(x0, y0 + 0.012 * (hi[1] - lo[1]), f"{ref:g} N/m", fontsize=8, color="0.2")
        self.fig.tight_layout()

    def draw(self, i: int):
        run, ds = self.run, self.run.ds
        t = float(ds["time"].values[i])
        curve = run.belt_curve(i, 8)  # (n_el, 9, 2)
        segs = np.concatenate([curve[:, :-1, None, :], curve[:, 1:, None, :]], axis=2).reshape(-1, 2, 2)
        F = ds["axial_force_N"].values[i]
        per_el = F.size // curve.shape[0]
        # colour of each segment: the recorded point of its element nearest to it
        seg_xi = (np.arange(8) + 0.5) / 8
        bp_xi = (np.arange(per_el) + 0.5) / per_el
        near = np.abs(seg_xi[:, None] - bp_xi[None, :]).argmin(axis=1)
        self.belt.set_segments(segs)
        self.belt.set_array(F.reshape(curve.shape[0], per_el)[:, near].ravel())
        if self.circles:
            c = run.pulley_centres(i)
            theta = ds["theta_rad"].values[i]
            for k, (circ, sp) in enumerate(zip(self.circles, self.spokes)):
                circ.center = tuple(c[k])
                sp.set_data([c[k, 0], c[k, 0] + self.R[k] * np.cos(theta[k])],
                            [c[k, 1], c[k, 1] + self.R[k] * np.sin(theta[k])])
                self.labels[k].set_position((c[k, 0], c[k, 1] - 0.5 * self.R[k]))
        if self.contact:
            kk = ds["contact_pulley"].values[i]
            on = kk >= 0
            r = run.contact_points(i)[on]
            cen = run.pulley_centres(i)[kk[on]]
            m = r - cen
            m /= np.maximum(np.linalg.norm(m, axis=1, keepdims=True), 1e-300)
            tan = np.stack([-m[:, 1], m[:, 0]], axis=1)  # running direction on a counterclockwise wrap
            fN = ds["f_N_N_m"].values[i][on]
            fT = ds["f_T_N_m"].values[i][on]
            sets = ds["contact_set"].values[i][on]
            tip = r + self.len_N * (fN[:, None] * m + fT[:, None] * tan)
            self.forces.set_segments(np.stack([r, tip], axis=1))
            self.forces.set_colors([SET_COLOURS.get(int(s), "0.5") for s in sets])
        self.title.set_text(f"{run.drive.name}: t = {t:.4f} s")
        return [self.belt, self.forces, self.title, *self.circles, *self.spokes]


def _nice(x: float) -> float:
    """1, 2 or 5 times a power of ten, not above x."""
    if x <= 0:
        return 1.0
    e = np.floor(np.log10(x))
    for m in (5.0, 2.0, 1.0):
        if m * 10 ** e <= x:
            return float(m * 10 ** e)
    return float(10 ** e)


def animate_run(run: Run, out: str | Path, fps: float = 20.0, max_frames: int = 200,
                t_start: float | None = None, t_stop: float | None = None, at: float | None = None,
                dpi: int = 100) -> Path:
    """Write the animation of ``run`` to ``out`` (.gif, .mp4) or one frame (.png, at time ``at``)."""
    out = Path(out)
    suffix = out.suffix.lower()
    if suffix not in FORMATS:
        raise AnimationError(f"--out {out}: unknown format '{suffix}' (use {', '.join(FORMATS)})")
    ds = run.ds
    if "nodes" not in ds:
        raise AnimationError("the run recorded no belt nodes (output.nodes = false in its drive file): there is no "
                             "belt to draw; run it again with output.nodes = true")
    times = ds["time"].values
    if suffix == ".png":
        i = len(times) - 1 if at is None else int(np.abs(times - at).argmin())
        frames = np.array([i])
    else:
        frames = frame_indices(times, t_start, t_stop, max_frames)
    if frames.size == 0:
        raise AnimationError(f"no samples between {t_start} and {t_stop} s")
    scene = _Scene(run, frames, dpi)
    import matplotlib.pyplot as plt
    from matplotlib import animation

    out.parent.mkdir(parents=True, exist_ok=True)
    try:
        if suffix == ".png":
            scene.draw(int(frames[0]))
            scene.fig.savefig(out, dpi=dpi)
            return out
        if suffix == ".mp4":
            import matplotlib

            matplotlib.rcParams["animation.ffmpeg_path"] = ffmpeg_path()
            writer = animation.FFMpegWriter(fps=fps, codec="libx264", extra_args=["-pix_fmt", "yuv420p"])
        else:
            writer = animation.PillowWriter(fps=fps)
        anim = animation.FuncAnimation(scene.fig, lambda n: scene.draw(int(frames[n])), frames=len(frames),
                                       blit=False)
        anim.save(out, writer=writer, dpi=dpi)
    finally:
        plt.close(scene.fig)
    return out
