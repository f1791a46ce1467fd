"""Drawing of a drive's layout: pulleys, belt path, tensioner arms and span tensions (matplotlib).

``beltdrive analytic DRIVE --plot layout.png`` calls :func:`draw_layout` with the
steady-state path (tensioner arm at its equilibrium) and the span tensions.
"""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

import numpy as np

from .geometry import BeltPath

__all__ = ["draw_layout"]


def draw_layout(drive, png, path: BeltPath | None = None, spans: Sequence[dict] | None = None,
                title: str | None = None) -> Path:
    """Draw ``drive``'s layout to the PNG file ``png`` and return its path.

    Parameters
    ----------
    drive : beltdrive.model.Drive
        The drive (pulleys, route, tensioners).
    png : str or Path
        Output file.
    path : BeltPath, optional
        The belt centreline to draw (default: the layout at the pulleys' ``center_m``,
        :func:`beltdrive.layout_steady.layout_path`).  Pulleys are drawn at the centres of the
        path's arcs, so a tensioner pulley appears where ``path`` puts it.
    spans : sequence of dict, optional
        ``{"from", "to", "tension_N"}`` in running order (the ``spans`` of the analytic JSON);
        each span is labelled with its tension.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Circle

    from .layout_steady import layout_path

    if path is None:
        path = layout_path(drive)
    route = drive.route
    fig, ax = plt.subplots(figsize=(7.0, 7.0))
    s = np.linspace(0.0, path.length, 4000)
    pos, _, _ = path.evaluate(s)
    ax.plot(np.append(pos[:, 0], pos[0, 0]), np.append(pos[:, 1], pos[0, 1]), "-", color="tab:blue",
            lw=2.0, label="belt centreline")
    # running direction arrows at span midpoints
    label_at = []  # where the span labels go: inside the axes, clear of the title
    for k, sp in enumerate(path.spans):
        mid = 0.5 * (sp.start + sp.end)
        d = sp.direction
        ax.annotate("", xy=mid + 0.012 * d, xytext=mid - 0.012 * d,
                    arrowprops=dict(arrowstyle="->", color="tab:blue", lw=1.5))
        if spans is not None and k < len(spans):
            n = np.array([-d[1], d[0]])
            txt = f"{spans[k]['tension_N']:.0f} N"
            ax.text(*(mid - 0.022 * n), txt, fontsize=8, ha="center", va="center", color="tab:blue")
            label_at.append(mid - 0.034 * n)
    for arc, p in zip(path.arcs, route):
        back = p.wrap == "back"
        c = arc.center
        ax.add_patch(Circle(tuple(c), p.radius_m, facecolor="0.85" if not back else "wheat",
                            edgecolor="k", lw=1.0, zorder=3))
        ax.plot(*c, "k+", ms=6, zorder=4)
        role = p.drive.kind if p.tensioner is None else "tensioner"
        label = f"{p.name}\n({'back, ' if back else ''}{role})"
        ax.text(c[0], c[1] - 0.35 * p.radius_m, label, fontsize=7, ha="center", va="top", zorder=5)
        if p.tensioner is not None:
            pv = np.asarray(p.tensioner.pivot_m, dtype=float)
            ax.plot([pv[0], c[0]], [pv[1], c[1]], "-", color="tab:red", lw=3.0, zorder=4, label="tensioner arm")
            ax.plot(*pv, "o", color="tab:red", ms=6, zorder=5)
    if label_at:
        ax.update_datalim(np.array(label_at))
        ax.autoscale_view()
    ax.set_aspect("equal")
    ax.grid(alpha=0.3)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(title or f"{drive.name}: belt path {path.length:.4f} m, {len(route)} pulleys")
    handles, labels = ax.get_legend_handles_labels()
    uniq = dict(zip(labels, handles))
    ax.legend(uniq.values(), uniq.keys(), loc="best", fontsize=8)
    fig.tight_layout()
    out = Path(png)
    fig.savefig(out, dpi=130)
    plt.close(fig)
    return out
