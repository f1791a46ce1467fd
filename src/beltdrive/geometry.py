"""Belt path around pulleys and initial placement of the belt nodes.

The belt is a closed loop in the (x, y) plane.  It runs along the *route* (an
ordered list of pulleys) and wraps every pulley on its inner side,
counterclockwise (angles positive counterclockwise, seen from +z).  The path is
therefore a convex loop traversed counterclockwise, made of

* a wrap **arc** on every pulley (counterclockwise, curvature ``+1/R``), and
* a straight free **span** from pulley ``i`` to pulley ``i+1`` (and from the
  last pulley back to the first): the common external tangent that keeps both
  pulleys on its left.

Arc-length coordinate
---------------------
``s`` [m] is measured along the path in the running direction.  ``s = 0`` is
where the belt *arrives* on the first pulley of the route (the start of arc 0).
The segments follow each other in the order::

    arc 0, span 0 (pulley 0 -> 1), arc 1, span 1 (1 -> 2), ..., arc n-1, span n-1 (n-1 -> 0)

so segment ``2*i`` is arc ``i`` and segment ``2*i + 1`` is span ``i``.  A
belt with no pulleys (:func:`ring_path`) is a single circle: one arc, no spans.

Tangent construction
--------------------
For consecutive pulleys with centres ``c_i``, ``c_j`` and radii ``R_i``,
``R_j``, let ``d = c_j - c_i``, ``D = |d|`` and ``u = d / D``.  The belt leaves
pulley ``i`` at ``c_i + R_i m`` and arrives on pulley ``j`` at ``c_j + R_j m``,
where ``m`` is the unit vector from either centre to its tangent point,

    m = a u + b w,   a = (R_i - R_j) / D,   b = sqrt(1 - a**2),   w = rot(-90 deg) u,

i.e. ``m`` lies on the right of ``u``.  The span runs along ``t = rot(+90 deg) m``
(perpendicular to ``m``, with positive component along ``u``); both pulleys lie
on its left.  A common tangent exists only if ``D > |R_i - R_j|``.

Back-side wraps
---------------
A pulley with side ``sigma = -1`` (``wrap = "back"`` in the drive file) carries
the belt on its back: the belt turns *clockwise* around it and the pulley lies
on the belt's right.  The construction above holds with the signed radii
``rho = sigma R``: ``a = (rho_i - rho_j) / D``, tangent points ``c + rho m``.
Between an inner and a back pulley this is the *crossed* (internal) tangent,
which exists only if ``D > R_i + R_j``.  The arc on a back pulley runs
clockwise (curvature ``-1/R``); its polar angle decreases from
``angle_start`` to ``angle_start - wrap``.  The route must still go
counterclockwise around the region the belt encloses (total signed turning
``sum(sigma_i wrap_i) = 2 pi``), but the loop need not be convex.  A layout
with a back pulley is checked for a path that crosses itself and for a
pulley the belt would not touch (one that lies on the wrong side of the
straight tangent between its neighbours on the route).  The path of a layout
with inner wraps only is built by the original code, unchanged.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Sequence

import numpy as np
from scipy.optimize import brentq

__all__ = [
    "GeometryError",
    "Arc",
    "Span",
    "BeltPath",
    "belt_path",
    "ring_path",
    "stretch_from_tension",
    "tension_from_stretch",
    "natural_length_from_tension",
    "place_belt",
]

TWO_PI = 2.0 * math.pi
_WRAP_TOL = 1e-9  # [rad] a wrap angle this close to 0 (or 2 pi) means "no contact"
_TURN_TOL = 1e-6  # [rad] tolerance of the total-turning check (sum of wraps = 2 pi)


class GeometryError(ValueError):
    """A pulley layout the belt cannot be laid around; the message names the pulley(s)."""


# --------------------------------------------------------------------------- segments
def _frozen_vec(v: Sequence[float] | np.ndarray) -> np.ndarray:
    a = np.array(v, dtype=float).reshape(2)
    a.setflags(write=False)
    return a


@dataclass(frozen=True, eq=False)
class Arc:
    """Wrap arc of the belt on one pulley, counterclockwise (``side = +1``) or clockwise (``side = -1``).

    Attributes
    ----------
    pulley : int
        Index of the pulley in the route (``-1`` for the circle of :func:`ring_path`).
    center : numpy.ndarray, shape (2,)
        Pulley centre [m].
    radius : float
        Pulley radius [m].
    angle_start : float
        Polar angle on the pulley (about ``center``) where the belt arrives [rad],
        in (-pi, pi].
    wrap : float
        Wrap angle [rad], > 0; the belt leaves at ``angle_start + wrap``.
    s_start : float
        Path coordinate of the arrival point [m].
    length : float
        Arc length ``radius * wrap`` [m].
    side : int
        +1: inner wrap, the belt turns counterclockwise (curvature ``+1/R``);
        -1: back wrap, clockwise (curvature ``-1/R``).
    """

    pulley: int
    center: np.ndarray
    radius: float
    angle_start: float
    wrap: float
    s_start: float
    length: float
    side: int = 1

    def __post_init__(self) -> None:
        object.__setattr__(self, "center", _frozen_vec(self.center))
        if self.side not in (1, -1):
            raise GeometryError(f"arc side must be +1 (inner wrap) or -1 (back wrap), got {self.side}")

    @property
    def angle_end(self) -> float:
        """Polar angle where the belt leaves the pulley [rad] (``angle_start + side * wrap``)."""
        return self.angle_start + self.side * self.wrap

    @property
    def s_end(self) -> float:
        """Path coordinate where the belt leaves the pulley [m]."""
        return self.s_start + self.length


@dataclass(frozen=True, eq=False)
class Span:
    """Straight free span from pulley ``from_pulley`` to pulley ``to_pulley``.

    Attributes
    ----------
    from_pulley, to_pulley : int
        Route indices of the pulley the belt leaves and the one it arrives on.
    start, end : numpy.ndarray, shape (2,)
        Tangent points on the two pulleys [m].
    s_start : float
        Path coordinate of ``start`` [m].
    length : float
        Span length ``|end - start|`` [m].
    """

    from_pulley: int
    to_pulley: int
    start: np.ndarray
    end: np.ndarray
    s_start: float
    length: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "start", _frozen_vec(self.start))
        object.__setattr__(self, "end", _frozen_vec(self.end))

    @property
    def direction(self) -> np.ndarray:
        """Unit running direction of the span."""
        return (self.end - self.start) / self.length

    @property
    def s_end(self) -> float:
        """Path coordinate of ``end`` [m]."""
        return self.s_start + self.length


# --------------------------------------------------------------------------- path
@dataclass(frozen=True, eq=False)
class BeltPath:
    """Closed belt path: wrap arcs and free spans, traversed counterclockwise.

    See the module docstring for where ``s = 0`` is and the segment order
    (arc 0, span 0, arc 1, span 1, ..., span n-1).

    Attributes
    ----------
    arcs : tuple of Arc
        One arc per pulley, in route order.
    spans : tuple of Span
        ``spans[i]`` runs from pulley ``i`` to pulley ``(i + 1) % n``; empty for a ring.
    length : float
        Total path length [m].
    names : tuple of str
        Pulley names in route order (used in messages); may be empty.
    """

    arcs: tuple[Arc, ...]
    spans: tuple[Span, ...]
    length: float
    names: tuple[str, ...] = ()
    # per-segment tables for vectorised evaluation (built in __post_init__)
    _seg_start: np.ndarray = field(init=False, repr=False)
    _seg_is_arc: np.ndarray = field(init=False, repr=False)
    _seg_index: np.ndarray = field(init=False, repr=False)
    _seg_point: np.ndarray = field(init=False, repr=False)
    _seg_dir: np.ndarray = field(init=False, repr=False)
    _seg_radius: np.ndarray = field(init=False, repr=False)
    _seg_angle: np.ndarray = field(init=False, repr=False)
    _seg_side: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        segs: list[Arc | Span] = []
        if self.spans:
            if len(self.spans) != len(self.arcs):
                raise GeometryError("a belt path needs as many spans as arcs")
            for a, sp in zip(self.arcs, self.spans):
                segs += [a, sp]
        else:
            segs = list(self.arcs)
        if not segs:
            raise GeometryError("a belt path needs at least one arc")
        n = len(segs)
        start = np.empty(n)
        is_arc = np.empty(n, dtype=bool)
        index = np.empty(n, dtype=int)
        point = np.zeros((n, 2))  # arc: centre; span: start point
        direc = np.zeros((n, 2))  # span: unit direction
        radius = np.ones(n)
        angle = np.zeros(n)
        side = np.ones(n)
        for k, g in enumerate(segs):
            start[k] = g.s_start
            if isinstance(g, Arc):
                is_arc[k] = True
                index[k] = self.arcs.index(g)
                point[k] = g.center
                radius[k] = g.radius
                angle[k] = g.angle_start
                side[k] = float(g.side)
            else:
                is_arc[k] = False
                index[k] = self.spans.index(g)
                point[k] = g.start
                direc[k] = g.direction
        for name, arr in [
            ("_seg_start", start), ("_seg_is_arc", is_arc), ("_seg_index", index),
            ("_seg_point", point), ("_seg_dir", direc), ("_seg_radius", radius),
            ("_seg_angle", angle), ("_seg_side", side),
        ]:
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)

    # ------------------------------------------------------------------ queries
    @property
    def n_pulleys(self) -> int:
        """Number of pulleys on the route (0 for a ring)."""
        return 0 if not self.spans else len(self.arcs)

    @property
    def wraps(self) -> np.ndarray:
        """Wrap angles [rad] in route order."""
        return np.array([a.wrap for a in self.arcs])

    @property
    def segment_starts(self) -> np.ndarray:
        """Path coordinate [m] of the start of every segment, in segment order."""
        return self._seg_start

    def _segment(self, s: float | np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        sm = np.mod(np.asarray(s, dtype=float), self.length)
        sm = np.asarray(np.where(sm >= self.length, 0.0, sm))  # np.mod(-tiny, L) can round to L
        k = np.searchsorted(self._seg_start, sm, side="right") - 1
        k = np.asarray(np.clip(k, 0, len(self._seg_start) - 1))
        return sm, k

    def evaluate(self, s: float | np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Position, unit tangent and signed curvature at path coordinate(s) ``s``.

        Parameters
        ----------
        s : float or array_like
            Path coordinate [m]; taken modulo :attr:`length`.

        Returns
        -------
        pos : numpy.ndarray, shape ``s.shape + (2,)``
            Point on the path [m].
        tangent : numpy.ndarray, shape ``s.shape + (2,)``
            Unit tangent in the running direction.
        curvature : numpy.ndarray, shape ``s.shape``
            Signed curvature [1/m]: ``+1/R`` on counterclockwise (inner) arcs,
            ``-1/R`` on clockwise (back) arcs, 0 on spans, so that
            ``d tangent / ds = curvature * normal_left`` with
            ``normal_left = rot90(tangent)``.  A 0-d array for scalar ``s``.
        """
        sm, k = self._segment(s)
        ds = sm - self._seg_start[k]
        is_arc = self._seg_is_arc[k]
        p = self._seg_point[k]
        R = self._seg_radius[k]
        sg = self._seg_side[k]  # +1 / -1 (exact factors: an inner arc evaluates as before)
        phi = self._seg_angle[k] + (sg * ds) / R
        c, sn = np.cos(phi), np.sin(phi)
        arc_pos = p + np.asarray(R)[..., None] * np.stack([c, sn], axis=-1)
        arc_tan = np.asarray(sg)[..., None] * np.stack([-sn, c], axis=-1)
        d = self._seg_dir[k]
        span_pos = p + np.asarray(ds)[..., None] * d
        ia = np.asarray(is_arc)[..., None]
        pos = np.where(ia, arc_pos, span_pos)
        tan = np.where(ia, arc_tan, d)
        curv = np.where(is_arc, sg / R, 0.0)
        return pos, tan, curv

    def locate(self, s: float | np.ndarray) -> tuple[str, int] | tuple[np.ndarray, np.ndarray]:
        """Which segment the path coordinate ``s`` lies on.

        Segments are half-open, ``[s_start, s_start + length)``: a joint belongs
        to the segment that starts there.

        Parameters
        ----------
        s : float or array_like
            Path coordinate [m]; taken modulo :attr:`length`.

        Returns
        -------
        kind : str or numpy.ndarray of str
            ``"arc"`` or ``"span"``.
        index : int or numpy.ndarray of int
            Index into :attr:`arcs` or :attr:`spans`.  For an arc this is also
            the route index of its pulley (``arcs[index].pulley``).
        """
        _, k = self._segment(s)
        kind = np.where(self._seg_is_arc[k], "arc", "span")
        idx = self._seg_index[k]
        if np.ndim(k) == 0:
            return str(kind), int(idx)
        return kind, idx

    def local_coordinate(self, s: float | np.ndarray) -> np.ndarray:
        """Distance [m] from the start of the segment that ``s`` lies on (see :meth:`locate`)."""
        sm, k = self._segment(s)
        return sm - self._seg_start[k]


# --------------------------------------------------------------------------- builders
def _check_spans_clear(spans, c, r, names, hint: str = "") -> None:
    """Raise :class:`GeometryError` when a free span runs through a pulley other than its two
    ends (centres ``c``, radii ``r``); ``hint`` is appended to the message."""
    for sp in spans:
        for k in range(len(r)):
            if k in (sp.from_pulley, sp.to_pulley):
                continue
            q = c[k] - sp.start
            tpar = min(max(float(q @ sp.direction), 0.0), sp.length)
            dist = float(np.hypot(*(q - tpar * sp.direction)))
            if dist < r[k] * (1.0 - 1e-9):
                raise GeometryError(
                    f"the free span from pulley {_label(sp.from_pulley, names)} to "
                    f"{_label(sp.to_pulley, names)} runs through pulley {_label(k, names)}{hint}")


def _label(i: int, names: Sequence[str] | None) -> str:
    return f"'{names[i]}'" if names else f"#{i}"


def belt_path(
    centers: Sequence[tuple[float, float]],
    radii: Sequence[float],
    names: Sequence[str] | None = None,
    sides: Sequence[int] | None = None,
) -> BeltPath:
    """Closed belt path around pulleys in route order.

    Every pulley is wrapped counterclockwise on its inner side unless
    ``sides`` marks it ``-1`` (a back-side wrap, clockwise; see the module
    notes).  With inner wraps only (``sides`` None or all +1) the path is
    built exactly as it always was.

    Parameters
    ----------
    centers : sequence of (x, y)
        Pulley centres [m] in route (running) order.
    radii : sequence of float
        Pulley radii [m], > 0.
    names : sequence of str, optional
        Pulley names, used in error messages.
    sides : sequence of int, optional
        +1 (inner wrap) or -1 (back wrap) per pulley, in route order.

    Returns
    -------
    BeltPath
        ``s = 0`` where the belt arrives on ``centers[0]``; segments ordered
        arc 0, span 0 (0 -> 1), arc 1, ..., span n-1 (n-1 -> 0).

    Raises
    ------
    GeometryError
        Fewer than two pulleys; a non-positive radius; consecutive pulleys
        with no common tangent (``D <= |R_i - R_j|``); a route that does not
        go counterclockwise around the layout or a pulley the belt cannot
        wrap on its inner side (total turning != 2 pi, or a zero wrap); a
        free span that runs through another pulley.  With back wraps also:
        a path that crosses itself, a pulley the belt would not touch, two
        pulleys too close for their crossed tangent.
    """
    c = np.asarray(centers, dtype=float)
    r = np.asarray(radii, dtype=float)
    if c.ndim != 2 or c.shape[1] != 2:
        raise GeometryError("centers must be a sequence of (x, y) pairs")
    n = c.shape[0]
    if r.shape != (n,):
        raise GeometryError(f"got {n} centres but {r.size} radii")
    if names is not None:
        names = [str(x) for x in names]
        if len(names) != n:
            raise GeometryError(f"got {n} centres but {len(names)} names")
    if n < 2:
        raise GeometryError("a closed belt needs at least two pulleys")
    if not (np.all(np.isfinite(c)) and np.all(np.isfinite(r))):
        raise GeometryError("pulley centres and radii must be finite")
    for i in range(n):
        if r[i] <= 0:
            raise GeometryError(f"pulley {_label(i, names)}: radius must be positive, got {r[i]}")
    if sides is not None:
        sg = [int(x) for x in sides]
        if len(sg) != n or any(x not in (1, -1) for x in sg):
            raise GeometryError(f"sides must be {n} values of +1 (inner) or -1 (back)")
        if any(x == -1 for x in sg):
            sga = np.array(sg, dtype=float)
            try:
                return _general_path(c, r, sga, names)
            except GeometryError as exc:
                try:  # the same layout listed the other way round?
                    _general_path(c[::-1].copy(), r[::-1].copy(), sga[::-1].copy(),
                                  names[::-1] if names else None)
                except GeometryError:
                    raise exc from None
                raise GeometryError(
                    "the route goes clockwise around the region the belt encloses; it must go "
                    "counterclockwise (reverse the route)") from None

    # tangent directions m_i (centre -> tangent point) of span i (pulley i -> i+1)
    m = np.empty((n, 2))
    for i in range(n):
        j = (i + 1) % n
        normal = _span_normal(c[i], c[j], r[i], r[j])
        if normal is None:
            D = math.hypot(*(c[j] - c[i]))
            raise GeometryError(
                f"pulleys {_label(i, names)} and {_label(j, names)} are consecutive on the route "
                f"but one lies inside the other (centre distance {D:g} m <= |R1 - R2| = "
                f"{abs(r[i] - r[j]):g} m): the belt has no free span between them"
            )
        m[i] = normal

    # wrap of pulley i: from m_{i-1} (arrival) to m_i (departure), counterclockwise
    ang = np.arctan2(m[:, 1], m[:, 0])
    ang_in = np.roll(ang, 1)  # arrival angle on pulley i = angle of span i-1
    wraps = np.mod(ang - ang_in, TWO_PI)
    for i in range(n):
        if wraps[i] <= _WRAP_TOL or wraps[i] >= TWO_PI - _WRAP_TOL:
            raise GeometryError(
                f"belt cannot touch pulley {_label(i, names)}: it lies on the straight line "
                f"between its neighbours on the route, so its wrap angle is zero"
            )
    total = float(np.sum(wraps))
    if abs(total - TWO_PI) > _TURN_TOL:
        raise GeometryError(_turning_message(c, m, wraps, total, names, r))

    # assemble arcs and spans
    arcs: list[Arc] = []
    spans: list[Span] = []
    s = 0.0
    for i in range(n):
        j = (i + 1) % n
        a0 = float(ang_in[i])
        arcs.append(Arc(pulley=i, center=c[i], radius=float(r[i]), angle_start=a0,
                        wrap=float(wraps[i]), s_start=s, length=float(r[i] * wraps[i])))
        s += arcs[-1].length
        p0 = c[i] + r[i] * m[i]
        p1 = c[j] + r[j] * m[i]
        L = float(np.hypot(*(p1 - p0)))
        spans.append(Span(from_pulley=i, to_pulley=j, start=p0, end=p1, s_start=s, length=L))
        s += L

    # a free span must not run through another pulley
    _check_spans_clear(spans, c, r, names,
                       hint=": the route must go counterclockwise around the outside of the layout")

    return BeltPath(arcs=tuple(arcs), spans=tuple(spans), length=s,
                    names=tuple(names) if names else ())


def _tangent(ci: np.ndarray, cj: np.ndarray, rho_i: float, rho_j: float) -> np.ndarray | None:
    """Unit vector ``m`` of the common tangent from circle i to circle j with signed radii
    (tangent points ``c + rho m``; circle on the belt's left for rho > 0, right for rho < 0);
    None if it does not exist (``D <= |rho_i - rho_j|``)."""
    d = cj - ci
    D = math.hypot(d[0], d[1])
    if D <= abs(rho_i - rho_j):
        return None
    u = d / D
    w = np.array([u[1], -u[0]])
    a = (rho_i - rho_j) / D
    b = math.sqrt(max(0.0, 1.0 - a * a))
    return a * u + b * w


def _segments_cross(p0: np.ndarray, p1: np.ndarray, q0: np.ndarray, q1: np.ndarray) -> bool:
    """Whether the closed segments p0-p1 and q0-q1 intersect (collinear overlaps included)."""
    def orient(a, b, c):
        return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])

    scale = max(float(np.max(np.abs([p0, p1, q0, q1]))), 1.0)
    eps = 1e-14 * scale * scale
    d1, d2 = orient(q0, q1, p0), orient(q0, q1, p1)
    d3, d4 = orient(p0, p1, q0), orient(p0, p1, q1)
    if ((d1 > eps and d2 < -eps) or (d1 < -eps and d2 > eps)) and \
            ((d3 > eps and d4 < -eps) or (d3 < -eps and d4 > eps)):
        return True

    def on(a, b, c, dd):  # c on segment a-b, given orient(a, b, c) = dd ~ 0
        return abs(dd) <= eps and min(a[0], b[0]) - 1e-12 * scale <= c[0] <= max(a[0], b[0]) + 1e-12 * scale \
            and min(a[1], b[1]) - 1e-12 * scale <= c[1] <= max(a[1], b[1]) + 1e-12 * scale

    return on(q0, q1, p0, d1) or on(q0, q1, p1, d2) or on(p0, p1, q0, d3) or on(p0, p1, q1, d4)


def _general_path(c: np.ndarray, r: np.ndarray, sg: np.ndarray, names: Sequence[str] | None) -> BeltPath:
    """Belt path of a layout with back-side wraps (signed radii ``rho = sg * r``; module notes)."""
    n = c.shape[0]
    rho = sg * r
    wrap_word = {1.0: "inner", -1.0: "back"}
    m = np.empty((n, 2))
    for i in range(n):
        j = (i + 1) % n
        mi = _tangent(c[i], c[j], rho[i], rho[j])
        if mi is None:
            D = math.hypot(*(c[j] - c[i]))
            if sg[i] != sg[j]:
                raise GeometryError(
                    f"pulleys {_label(i, names)} ({wrap_word[sg[i]]}) and {_label(j, names)} "
                    f"({wrap_word[sg[j]]}) are consecutive on the route but too close for the crossed "
                    f"span between an inner and a back wrap (centre distance {D:g} m <= R1 + R2 = "
                    f"{r[i] + r[j]:g} m)")
            raise GeometryError(
                f"pulleys {_label(i, names)} and {_label(j, names)} are consecutive on the route "
                f"but one lies inside the other (centre distance {D:g} m <= |R1 - R2| = "
                f"{abs(r[i] - r[j]):g} m): the belt has no free span between them")
        m[i] = mi

    # polar angles on the pulleys: departure of span i on pulley i, arrival of span i-1 on pulley i
    q = sg[:, None] * m  # centre -> departure point of span i, on pulley i
    ang_out = np.arctan2(q[:, 1], q[:, 0])
    qin = sg[:, None] * np.roll(m, 1, axis=0)  # centre -> arrival point of span i-1, on pulley i
    ang_in = np.arctan2(qin[:, 1], qin[:, 0])
    wraps = np.where(sg > 0, np.mod(ang_out - ang_in, TWO_PI), np.mod(ang_in - ang_out, TWO_PI))
    for i in range(n):
        if wraps[i] <= _WRAP_TOL or wraps[i] >= TWO_PI - _WRAP_TOL:
            raise GeometryError(
                f"belt cannot touch pulley {_label(i, names)}: it lies on the straight line "
                f"between its neighbours on the route, so its wrap angle is zero")
    total = float(np.sum(sg * wraps))
    if abs(total + TWO_PI) <= _TURN_TOL:
        raise GeometryError(
            "the route goes clockwise around the region the belt encloses; it must go "
            "counterclockwise (reverse the route)")

    # a pulley on the wrong side of the straight tangent between its neighbours is not touched
    if n >= 3:
        for i in range(n):
            h, j = (i - 1) % n, (i + 1) % n
            mh = _tangent(c[h], c[j], rho[h], rho[j])
            if mh is None:
                continue
            p0 = c[h] + rho[h] * mh
            t = np.array([-mh[1], mh[0]])
            left = np.array([-t[1], t[0]])
            dl = float((c[i] - p0) @ left)  # > 0: on the belt's left (inside the loop)
            if (sg[i] < 0 and dl <= -r[i]) or (sg[i] > 0 and dl >= r[i]):
                where = "outside" if sg[i] < 0 else "inside"
                raise GeometryError(
                    f"the belt would not touch {wrap_word[sg[i]]} pulley {_label(i, names)}: it lies "
                    f"{where} the straight span from {_label(h, names)} to {_label(j, names)} (its "
                    f"neighbours on the route, {abs(dl) - r[i]:.6g} m clear of it); a back pulley must "
                    f"press the belt into the loop, an inner pulley push it out")

    arcs: list[Arc] = []
    spans: list[Span] = []
    s = 0.0
    for i in range(n):
        j = (i + 1) % n
        arcs.append(Arc(pulley=i, center=c[i], radius=float(r[i]), angle_start=float(ang_in[i]),
                        wrap=float(wraps[i]), s_start=s, length=float(r[i] * wraps[i]), side=int(sg[i])))
        s += arcs[-1].length
        p0 = c[i] + rho[i] * m[i]
        p1 = c[j] + rho[j] * m[i]
        L = float(np.hypot(*(p1 - p0)))
        spans.append(Span(from_pulley=i, to_pulley=j, start=p0, end=p1, s_start=s, length=L))
        s += L

    _check_spans_clear(spans, c, r, names)
    for a in range(n):
        for b in range(a + 1, n):
            A, B = spans[a], spans[b]
            if _segments_cross(A.start, A.end, B.start, B.end):
                raise GeometryError(
                    f"the belt path crosses itself: the span from {_label(A.from_pulley, names)} to "
                    f"{_label(A.to_pulley, names)} crosses the span from {_label(B.from_pulley, names)} "
                    f"to {_label(B.to_pulley, names)}")

    if abs(total - TWO_PI) > _TURN_TOL:
        raise GeometryError(
            f"the belt's tangent turns by {total / TWO_PI:g} x 2 pi around the route instead of once "
            f"(2 pi): inner pulleys must lie inside the loop, back pulleys outside it")
    return BeltPath(arcs=tuple(arcs), spans=tuple(spans), length=s,
                    names=tuple(names) if names else ())


def _span_normal(ci: np.ndarray, cj: np.ndarray, ri: float, rj: float) -> np.ndarray | None:
    """Unit direction from a pulley's centre to the tangent point of the inner-wrap span from
    pulley i to pulley j (the outward normal of the span: the loop's inside on its left); None
    where one pulley lies inside the other."""
    d = cj - ci
    D = math.hypot(d[0], d[1])
    if D <= abs(ri - rj):
        return None
    u = d / D
    w = np.array([u[1], -u[0]])  # u rotated by -90 deg
    a = (ri - rj) / D
    return a * u + math.sqrt(max(0.0, 1.0 - a * a)) * w


def _inside_neighbours_span(c: np.ndarray, r: np.ndarray, i: int) -> bool:
    """Whether pulley ``i`` lies wholly on the inner side of the span its two neighbours on the
    route would have without it: then the belt cannot reach it on its inner side."""
    n = len(r)
    a_, b_ = (i - 1) % n, (i + 1) % n
    out = _span_normal(c[a_], c[b_], r[a_], r[b_])
    return out is not None and float(out @ c[i]) + r[i] < float(out @ c[a_]) + r[a_] - 1e-12


def _turning_message(c: np.ndarray, m: np.ndarray, wraps: np.ndarray, total: float,
                     names: Sequence[str] | None, r: np.ndarray | None = None) -> str:
    """Explain a total turning != 2 pi: a clockwise route or a pulley inside the loop."""
    n = len(wraps)
    head = (f"the belt's tangent turns by {total / TWO_PI:g} x 2 pi around the route instead of "
            f"once (2 pi)")
    x, y = c[:, 0], c[:, 1]
    area = 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))
    prev = c - np.roll(c, 1, axis=0)
    nxt = np.roll(c, -1, axis=0) - c
    cross = prev[:, 0] * nxt[:, 1] - prev[:, 1] * nxt[:, 0]
    if n >= 3 and area < 0 and np.all(cross <= 0):
        return (f"{head}: the route goes clockwise around the layout; it must go "
                f"counterclockwise (reverse the route)")
    bad = [i for i in range(n) if cross[i] < 0]
    if r is not None and n >= 3:  # the pulleys the belt between their neighbours passes outside of
        bad = [i for i in range(n) if _inside_neighbours_span(c, r, i)] or bad
    if not bad:
        t = np.stack([-m[:, 1], m[:, 0]], axis=1)
        tp = np.roll(t, 1, axis=0)
        tc = tp[:, 0] * t[:, 1] - tp[:, 1] * t[:, 0]
        bad = [i for i in range(n) if wraps[i] > math.pi and tc[i] < 0]
    if not bad:
        bad = [int(np.argmax(wraps))]
    which = ", ".join(_label(i, names) for i in bad)
    return (f"{head}: belt cannot wrap pulley {which} on its inner side counterclockwise "
            f"(it lies inside the loop formed by the others); the route must go "
            f"counterclockwise around the outside of the layout")


def ring_path(center: tuple[float, float], radius: float) -> BeltPath:
    """Circular belt path with no pulleys (initial shape of a free ring).

    Parameters
    ----------
    center : (x, y)
        Circle centre [m].
    radius : float
        Circle radius [m], > 0.

    Returns
    -------
    BeltPath
        One counterclockwise arc with ``pulley = -1``, ``wrap = 2 pi`` and no
        spans; ``s = 0`` at polar angle 0, i.e. at ``center + (radius, 0)``.
    """
    if not (radius > 0 and math.isfinite(radius)):
        raise GeometryError(f"ring radius must be positive and finite, got {radius}")
    L = TWO_PI * radius
    arc = Arc(pulley=-1, center=np.asarray(center, dtype=float), radius=float(radius),
              angle_start=0.0, wrap=TWO_PI, s_start=0.0, length=L)
    return BeltPath(arcs=(arc,), spans=(), length=L)


# --------------------------------------------------------------------------- stretch
def tension_from_stretch(EA: float, lam):
    """True axial force [N] of a belt at rest at uniform stretch ``lam``, the belt's force law
    ``T = EA * lam * (lam**2 - 1) / 2`` (``T = lam * EA * eps_L``, ``eps_L = (lam**2 - 1) / 2``);
    :func:`stretch_from_tension` is its inverse."""
    return EA * lam * (lam * lam - 1.0) / 2.0


def stretch_from_tension(EA: float, tension: float) -> float:
    """Uniform stretch of a belt at rest carrying axial force ``tension``.

    Solves ``tension = EA * lam * (lam**2 - 1) / 2`` (true axial force of the
    Lagrangian-strain Kelvin belt, ``T = lam * EA * eps_L`` with
    ``eps_L = (lam**2 - 1) / 2``) on its monotone branch ``lam > 1/sqrt(3)``.

    Parameters
    ----------
    EA : float
        Axial stiffness [N], > 0.
    tension : float
        Axial force [N]; negative is compression.

    Returns
    -------
    float
        Stretch ``lam`` = current length / natural length (1 for zero tension).

    Raises
    ------
    ValueError
        ``EA <= 0``, or ``tension <= -EA / (3 sqrt 3)`` (about -0.192 EA), the
        largest compression this strain measure can carry.
    """
    if not (EA > 0 and math.isfinite(EA)):
        raise ValueError(f"EA must be positive and finite, got {EA}")
    if not math.isfinite(tension):
        raise ValueError(f"tension must be finite, got {tension}")
    if tension == 0.0:
        return 1.0
    lam_min = 1.0 / math.sqrt(3.0)
    t_min = -EA / (3.0 * math.sqrt(3.0))
    if tension <= t_min:
        raise ValueError(
            f"tension {tension:g} N is more compressive than the limit -EA/(3 sqrt 3) = "
            f"{t_min:g} N of the Lagrangian-strain belt"
        )
    tau = 2.0 * tension / EA

    def f(lam: float) -> float:
        return 2.0 * tension_from_stretch(1.0, lam) - tau

    if tau > 0:
        lo, hi = 1.0, 1.0 + tau  # f(1) = -tau < 0, f(1 + tau) >= tau > 0 ... >= 0
    else:
        lo, hi = lam_min, 1.0
    lam = brentq(f, lo, hi, xtol=1e-15, rtol=4 * np.finfo(float).eps, maxiter=200)
    # one Newton polish step (derivative 3 lam^2 - 1 > 0 on this branch)
    dfl = 3.0 * lam * lam - 1.0
    if dfl > 0:
        lam2 = lam - f(lam) / dfl
        if lo <= lam2 <= hi and abs(f(lam2)) <= abs(f(lam)):
            lam = lam2
    return float(lam)


def natural_length_from_tension(path_length: float, EA: float, tension: float) -> float:
    """Natural (unstretched) belt length that gives ``tension`` when laid on a path.

    Parameters
    ----------
    path_length : float
        Length of the path the belt is laid on [m].
    EA : float
        Axial stiffness [N].
    tension : float
        Axial force [N] at rest, uniform along the belt.

    Returns
    -------
    float
        ``path_length / stretch_from_tension(EA, tension)`` [m].
    """
    return float(path_length) / stretch_from_tension(EA, tension)


# --------------------------------------------------------------------------- placement
def place_belt(
    path: BeltPath,
    n_elements: int,
    natural_length: float,
    speed: float = 0.0,
    s0: float = 0.0,
) -> tuple[np.ndarray, np.ndarray]:
    """Nodal coordinates and velocities of a uniformly stretched belt laid on ``path``.

    Node ``k`` (``k = 0 .. n_elements - 1``) sits at ``s_k = s0 + k * L / n_elements``
    with ``L = path.length``; the closing node ``n_elements`` equals node 0 and
    is not repeated.  The stretch is uniform, ``lam = L / natural_length``, so
    the material coordinate is ``X = (s - s0) / lam``.

    Parameters
    ----------
    path : BeltPath
        Path to lay the belt on.
    n_elements : int
        Number of ANCF elements (= number of distinct nodes), >= 1.
    natural_length : float
        Unstretched belt length [m], > 0.
    speed : float, optional
        Belt speed along the path [m/s] (positive = running direction).
    s0 : float, optional
        Path coordinate of node 0 [m].

    Returns
    -------
    e0 : numpy.ndarray, shape (n_elements, 4)
        ``[x, y, dx/dX, dy/dX]`` per node: position and slope ``lam * t``.
    edot0 : numpy.ndarray, shape (n_elements, 4)
        Time derivatives for a belt moving along the path with ``speed``:
        ``r_dot = speed * t`` and ``r'_dot = speed * lam * curvature * normal_left``.
    """
    n = int(n_elements)
    if n != n_elements or n < 1:
        raise ValueError(f"n_elements must be a positive integer, got {n_elements}")
    if not (natural_length > 0 and math.isfinite(natural_length)):
        raise ValueError(f"natural_length must be positive and finite, got {natural_length}")
    lam = path.length / natural_length
    s = s0 + np.arange(n) * (path.length / n)
    pos, tan, kappa = path.evaluate(s)
    nl = np.stack([-tan[:, 1], tan[:, 0]], axis=1)
    e0 = np.hstack([pos, lam * tan])
    edot0 = np.hstack([speed * tan, (speed * lam * kappa)[:, None] * nl])
    return e0, edot0
