"""How finely the belt's mesh resolves each pulley's wrap: the numbers and the warnings that
``beltdrive run`` prints before it starts, ``summary.json`` keeps (``pulleys.NAME.mesh``) and
``beltdrive report`` prints.

The belt is meshed uniformly: every element has the length L = (path length) / (elements) of
the mounted belt, and its contact points (``contact.points``, two per element by default) are
L / n_points apart.  A pulley of radius R sees an element over the angle L / R.  Three things a
coarse mesh leaves unresolved (README, *Mesh resolution*, with the runs):

* the wrap itself (:data:`MAX_ELEMENT_ANGLE_DEG`): each element lands on the pulley as a
  piece of cubic curve that becomes an arc while its points stick, and the stretch this leaves
  in the stuck belt shifts the speed loss.  Measured (Moreau-Jean, speed loss against creep
  kinematics with the run's tensions): the paper's drive (R 0.081 m) -4.0 / +0.9 / 0.0 % at
  36 / 26 / 18 degrees per element; a 0.025 m motor pulley with a hundredth of the paper belt's
  bending stiffness +12.4 / +5.9 / +3.7 % at 57 / 29 / 14 degrees.
* the wrap's contact points (:data:`MIN_POINTS_ON_WRAP`): a wrap that holds fewer points has no
  stick and slip zones to speak of, and its contact distributions are a few samples.
* the landing of a stiff belt on a small pulley (:data:`BENDING_SHARE_LIMIT`): where the
  bending stiffness takes a noticeable part of the tension, EI / (R^2 T0), the belt lands with a
  concentrated force over about its bending length sqrt(EI / T0); elements longer than that
  leave the landing's slip unresolved (``benchmarks/small_pulley_bending.toml``: the speed loss
  0.040 / 0.021 / 0.021 rad/s at L = 1.0 / 0.51 / 0.26 bending lengths).

The numbers are those of the mounted belt at rest (tension T0); they are a guide for choosing
the mesh, not a convergence proof: halving the element length and comparing is.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

__all__ = ["WrapResolution", "wrap_resolution", "wrap_resolution_or_empty", "mesh_warnings",
           "MAX_ELEMENT_ANGLE_DEG", "MIN_POINTS_ON_WRAP", "BENDING_SHARE_LIMIT"]

#: the largest angle [deg] an element may span on a pulley before the run warns
MAX_ELEMENT_ANGLE_DEG = 20.0
#: the fewest contact points a wrap may hold before the run warns
MIN_POINTS_ON_WRAP = 4.0
#: EI / (R^2 T0) above which the landing's bending length must be resolved (L <= sqrt(EI / T0))
BENDING_SHARE_LIMIT = 0.02


@dataclass(frozen=True)
class WrapResolution:
    """The mesh on one pulley's wrap (the mounted belt at rest).

    Attributes
    ----------
    pulley : the pulley's name
    radius_m : R [m] (with half the belt thickness: the belt centreline's radius)
    wrap_deg : the wrap angle of the belt path [deg]
    element_length_m : L, the path length over the elements [m]
    element_angle_deg : L / R [deg]
    elements_on_wrap : the wrap over L / R
    points_on_wrap : the wrap over the contact points' spacing L / n_points
    bending_length_m : sqrt(EI / T0) [m] (None for a belt mounted without tension)
    bending_share : EI / (R^2 T0), the bending stiffness's part of the tension on this radius
    warnings : what the mesh leaves unresolved on this pulley (empty: nothing found)
    """

    pulley: str
    radius_m: float
    wrap_deg: float
    element_length_m: float
    element_angle_deg: float
    elements_on_wrap: float
    points_on_wrap: float
    bending_length_m: float | None
    bending_share: float | None
    warnings: list[str] = field(default_factory=list)

    def as_dict(self) -> dict:
        """The ``pulleys.NAME.mesh`` block of summary.json."""
        d = asdict(self)
        d.pop("pulley")
        return d


def _mounted_tension(drive, path_length_m: float) -> float | None:
    """T0 [N]: ``belt.initial_tension_N``, or the tension of the natural length stretched onto the
    path (None where that is not a tension)."""
    from .geometry import tension_from_stretch

    b = drive.belt
    if b.initial_tension_N is not None:
        return float(b.initial_tension_N)
    T = float(tension_from_stretch(b.youngs_modulus_Pa * b.area_m2, path_length_m / b.natural_length_m))
    return T if T > 0.0 else None


def wrap_resolution(drive) -> list[WrapResolution]:
    """The mesh on each pulley of ``drive``'s route (empty for a ring, which has no pulleys to wrap,
    and for a drive without contact)."""
    from .layout_steady import layout_path

    if drive.belt.ring is not None or not drive.contact.enabled or not drive.route:
        return []
    path = layout_path(drive)
    n = drive.belt.elements
    L = path.length / n
    n_pts = len(drive.contact.points)
    EI = drive.belt.youngs_modulus_Pa * drive.belt.inertia_m4
    T0 = _mounted_tension(drive, path.length)
    out = []
    for p, arc in zip(drive.route, path.arcs):
        R = float(arc.radius)
        wrap = float(arc.wrap)
        phi = L / R
        lam = math.sqrt(EI / T0) if T0 else None
        share = EI / (R * R * T0) if T0 else None
        pts = wrap / (phi / n_pts)
        warn = []
        if math.degrees(phi) > MAX_ELEMENT_ANGLE_DEG:
            warn.append(f"an element spans {math.degrees(phi):.0f} deg (more than {MAX_ELEMENT_ANGLE_DEG:g}): the "
                        f"speed loss and the zones depend on the mesh "
                        f"({math.ceil(n * math.degrees(phi) / MAX_ELEMENT_ANGLE_DEG)} elements or more for "
                        f"{MAX_ELEMENT_ANGLE_DEG:g} deg)")
        if pts < MIN_POINTS_ON_WRAP:
            warn.append(f"the wrap holds {pts:.1f} contact points (fewer than {MIN_POINTS_ON_WRAP:g}): its zones and "
                        f"contact distributions are not resolved")
        if share is not None and lam is not None and share > BENDING_SHARE_LIMIT and L > lam:
            warn.append(f"bending takes {100 * share:.3g} % of the tension (EI/(R^2 T0), more than "
                        f"{100 * BENDING_SHARE_LIMIT:g} %) and the elements are longer than the bending length "
                        f"sqrt(EI/T0) = {1e3 * lam:.1f} mm over which the belt lands: the landing is not resolved "
                        f"({math.ceil(path.length / lam)} elements or more for sqrt(EI/T0))")
        out.append(WrapResolution(p.name, R, math.degrees(wrap), L, math.degrees(phi), wrap / phi, pts, lam,
                                  share, warn))
    return out


def wrap_resolution_or_empty(drive) -> list[WrapResolution]:
    """:func:`wrap_resolution`, or an empty list where the layout's path cannot be built for it
    (a run, its summary and its report must not stop on a guide to the mesh)."""
    from .geometry import GeometryError

    try:
        return wrap_resolution(drive)
    except (GeometryError, ValueError, ArithmeticError):
        return []


def mesh_warnings(drive) -> list[str]:
    """One line per pulley whose wrap the mesh leaves unresolved (``beltdrive run`` prints them
    before it starts)."""
    lines = []
    for w in wrap_resolution_or_empty(drive):
        if w.warnings:
            lines.append(f"mesh on pulley {w.pulley!r} (R = {w.radius_m:g} m, {w.elements_on_wrap:.1f} elements of "
                         f"{1e3 * w.element_length_m:.1f} mm over its {w.wrap_deg:.0f} deg wrap): "
                         + "; ".join(w.warnings))
    return lines
