"""Tests of beltdrive.geometry: belt path around pulleys and belt placement."""

from __future__ import annotations

import math

import numpy as np
import pytest

from beltdrive.geometry import (
    Arc,
    BeltPath,
    GeometryError,
    Span,
    belt_path,
    natural_length_from_tension,
    place_belt,
    ring_path,
    stretch_from_tension,
)

TRIANGLE = dict(
    centers=[(0.0, 0.0), (0.5, 0.05), (0.2, 0.4)],
    radii=[0.08, 0.05, 0.1],
    names=["crank", "alternator", "idler"],
)


def _rot90(v: np.ndarray) -> np.ndarray:
    return np.stack([-v[..., 1], v[..., 0]], axis=-1)


def _on_path_distance(path: BeltPath, pts: np.ndarray) -> np.ndarray:
    """Distance of points from the path, sampled densely."""
    s = np.linspace(0.0, path.length, 20001)
    q, _, _ = path.evaluate(s)
    return np.min(np.linalg.norm(pts[:, None, :] - q[None, :, :], axis=-1), axis=1)


# --------------------------------------------------------------------------- two pulleys
def test_two_equal_pulleys() -> None:
    R, D = 0.1, 0.6
    p = belt_path([(0.0, 0.0), (D, 0.0)], [R, R], names=["a", "b"])
    assert p.length == pytest.approx(2 * D + 2 * math.pi * R, rel=1e-14)
    assert [a.wrap for a in p.arcs] == pytest.approx([math.pi, math.pi], rel=1e-14)
    assert [sp.length for sp in p.spans] == pytest.approx([D, D], rel=1e-14)
    assert all(isinstance(a, Arc) for a in p.arcs) and all(isinstance(s, Span) for s in p.spans)
    # s = 0: arrival on pulley 0 at its top; belt runs ccw so the lower span goes +x
    pos, t, k = p.evaluate(0.0)
    np.testing.assert_allclose(pos, [0.0, R], atol=1e-13)
    np.testing.assert_allclose(t, [-1.0, 0.0], atol=1e-13)
    assert float(k) == pytest.approx(1 / R)
    # lower span 0 -> 1 starts at (0, -R), ends at (D, -R)
    sp0 = p.spans[0]
    np.testing.assert_allclose(sp0.start, [0.0, -R], atol=1e-13)
    np.testing.assert_allclose(sp0.end, [D, -R], atol=1e-13)
    assert sp0.s_start == pytest.approx(math.pi * R)
    pos, t, k = p.evaluate(math.pi * R + 0.25 * D)
    np.testing.assert_allclose(pos, [0.25 * D, -R], atol=1e-13)
    np.testing.assert_allclose(t, [1.0, 0.0], atol=1e-13)
    assert float(k) == 0.0
    # middle of arc 1: rightmost point of pulley 1, moving up
    pos, t, k = p.evaluate(math.pi * R + D + 0.5 * math.pi * R)
    np.testing.assert_allclose(pos, [D + R, 0.0], atol=1e-13)
    np.testing.assert_allclose(t, [0.0, 1.0], atol=1e-13)
    # upper span 1 -> 0 goes -x at y = +R
    pos, t, k = p.evaluate(2 * math.pi * R + D + 0.5 * D)
    np.testing.assert_allclose(pos, [0.5 * D, R], atol=1e-14)
    np.testing.assert_allclose(t, [-1.0, 0.0], atol=1e-13)
    # periodic in s
    np.testing.assert_allclose(p.evaluate(0.123 + 3 * p.length)[0], p.evaluate(0.123)[0], atol=1e-13)
    np.testing.assert_allclose(p.evaluate(-0.01)[0], p.evaluate(p.length - 0.01)[0], atol=1e-13)
    # locate
    assert p.locate(0.0) == ("arc", 0)
    assert p.locate(math.pi * R + 0.1) == ("span", 0)
    assert p.locate(math.pi * R + D + 0.1) == ("arc", 1)
    assert p.locate(p.length - 1e-9) == ("span", 1)
    assert p.locate(p.length) == ("arc", 0)
    kinds, idx = p.locate(np.array([0.0, math.pi * R + 0.1]))
    assert list(kinds) == ["arc", "span"] and list(idx) == [0, 0]


@pytest.mark.parametrize("R1,R2", [(0.05, 0.12), (0.12, 0.05)])
def test_two_unequal_pulleys(R1: float, R2: float) -> None:
    D = 0.5
    p = belt_path([(0.1, -0.2), (0.1 + D * math.cos(0.7), -0.2 + D * math.sin(0.7))], [R1, R2])
    beta = math.asin((R2 - R1) / D)
    assert p.arcs[0].wrap == pytest.approx(math.pi - 2 * beta, rel=1e-13)
    assert p.arcs[1].wrap == pytest.approx(math.pi + 2 * beta, rel=1e-13)
    big = 1 if R2 > R1 else 0
    assert p.arcs[big].wrap > p.arcs[1 - big].wrap
    Ls = math.sqrt(D**2 - (R2 - R1) ** 2)
    assert [sp.length for sp in p.spans] == pytest.approx([Ls, Ls], rel=1e-13)
    total = 2 * Ls + R1 * (math.pi - 2 * beta) + R2 * (math.pi + 2 * beta)
    assert p.length == pytest.approx(total, rel=1e-13)
    assert sum(a.wrap for a in p.arcs) == pytest.approx(2 * math.pi, rel=1e-14)


def test_tangent_construction() -> None:
    """Span endpoints lie on their pulleys, span is perpendicular to both radii."""
    p = belt_path(**TRIANGLE)
    c = np.array(TRIANGLE["centers"])
    r = np.array(TRIANGLE["radii"])
    for sp in p.spans:
        i, j = sp.from_pulley, sp.to_pulley
        mi = (sp.start - c[i]) / r[i]
        mj = (sp.end - c[j]) / r[j]
        np.testing.assert_allclose(np.linalg.norm(mi), 1.0, rtol=1e-14)
        np.testing.assert_allclose(mi, mj, atol=1e-14)  # same m on both pulleys
        t = sp.direction
        assert abs(t @ mi) < 1e-14  # perpendicular: a tangent line
        # both centres on the left of the running direction
        nl = _rot90(t)
        assert (c[i] - sp.start) @ nl == pytest.approx(r[i], rel=1e-13)
        assert (c[j] - sp.start) @ nl == pytest.approx(r[j], rel=1e-13)
        # m . u = (R_i - R_j) / D, m on the right of u
        d = c[j] - c[i]
        D = np.linalg.norm(d)
        u = d / D
        assert mi @ u == pytest.approx((r[i] - r[j]) / D, rel=1e-13)
        assert u[0] * mi[1] - u[1] * mi[0] < 0


# --------------------------------------------------------------------------- three pulleys
def test_triangle_wraps_and_continuity() -> None:
    p = belt_path(**TRIANGLE)
    assert sum(a.wrap for a in p.arcs) == pytest.approx(2 * math.pi, rel=1e-13)
    assert all(a.wrap > 0 for a in p.arcs)
    assert p.length == pytest.approx(sum(a.length for a in p.arcs) + sum(s.length for s in p.spans))
    assert p.arcs[0].s_start == 0.0
    # segment order arc 0, span 0, arc 1, span 1, arc 2, span 2
    starts = p.segment_starts
    exp = []
    for a, sp in zip(p.arcs, p.spans):
        exp += [a.s_start, sp.s_start]
    np.testing.assert_allclose(starts, exp)
    assert np.all(np.diff(starts) > 0)
    eps = 1e-9
    for sb in list(starts) + [p.length]:
        pa, ta, _ = p.evaluate(sb - eps)
        pb, tb, _ = p.evaluate(sb + eps)
        assert np.linalg.norm(pa - pb) < 3 * eps
        assert np.linalg.norm(ta - tb) < 1e-7
    # arcs end where spans start, spans end where arcs start
    for i, (a, sp) in enumerate(zip(p.arcs, p.spans)):
        end = a.center + a.radius * np.array([math.cos(a.angle_end), math.sin(a.angle_end)])
        np.testing.assert_allclose(end, sp.start, atol=1e-14)
        nxt = p.arcs[(i + 1) % 3]
        st = nxt.center + nxt.radius * np.array([math.cos(nxt.angle_start), math.sin(nxt.angle_start)])
        np.testing.assert_allclose(st, sp.end, atol=1e-14)


def test_evaluate_derivatives() -> None:
    """tangent = d pos / ds and d tangent / ds = curvature * normal_left (finite differences)."""
    p = belt_path(**TRIANGLE)
    s = np.linspace(0.0, p.length, 997, endpoint=False) + 1e-4
    h = 1e-6
    pos, t, k = p.evaluate(s)
    assert pos.shape == (s.size, 2) and t.shape == (s.size, 2) and k.shape == (s.size,)
    np.testing.assert_allclose(np.linalg.norm(t, axis=1), 1.0, rtol=1e-14)
    # skip samples within h of a joint (curvature jumps there)
    b = np.concatenate([p.segment_starts, [p.length]])
    ok = np.min(np.abs(s[:, None] - b[None, :]), axis=1) > 2 * h
    pp, tp, _ = p.evaluate(s + h)
    pm, tm, _ = p.evaluate(s - h)
    np.testing.assert_allclose(((pp - pm) / (2 * h))[ok], t[ok], atol=1e-8)
    np.testing.assert_allclose(((tp - tm) / (2 * h))[ok], (k[:, None] * _rot90(t))[ok], atol=1e-5)
    # curvature values: 1/R on arcs, 0 on spans
    for kind, idx, kk in zip(*p.locate(s), k):
        if kind == "arc":
            assert kk == pytest.approx(1 / p.arcs[idx].radius)
        else:
            assert kk == 0.0


def test_four_pulleys_with_default_labels() -> None:
    c = [(0, 0), (1, 0), (1.2, 0.6), (0.1, 0.8)]
    r = [0.1, 0.15, 0.07, 0.2]
    p = belt_path(c, r)
    assert sum(p.wraps) == pytest.approx(2 * math.pi)
    assert p.n_pulleys == 4 and p.names == ()


# --------------------------------------------------------------------------- errors
def test_clockwise_route_raises() -> None:
    c = list(reversed(TRIANGLE["centers"]))
    r = list(reversed(TRIANGLE["radii"]))
    n = list(reversed(TRIANGLE["names"]))
    with pytest.raises(GeometryError, match="counterclockwise"):
        belt_path(c, r, n)


def test_pulley_inside_hull_raises() -> None:
    c = [(0.0, 0.0), (0.4, 0.3), (1.0, 0.0), (0.5, 0.8)]  # pulley 'inner' inside the triangle
    r = [0.1, 0.05, 0.1, 0.1]
    names = ["a", "inner", "b", "c"]
    with pytest.raises(GeometryError, match="cannot wrap pulley 'inner'"):
        belt_path(c, r, names)


def test_span_through_pulley_raises() -> None:
    # ccw route with positive wraps summing to 2 pi, but the big pulley pokes
    # through the span small -> left (the small pulley is inside the hull of the others)
    c = [(0.40, -0.53), (-0.66, 0.49), (-0.34, -0.46)]
    r = [0.013, 0.106, 0.63]
    with pytest.raises(GeometryError, match="span from pulley 'small' to 'left' runs through pulley 'big'"):
        belt_path(c, r, ["small", "left", "big"])
    # a pulley exactly on the line between its neighbours has zero wrap
    with pytest.raises(GeometryError, match="cannot touch pulley 'mid'"):
        belt_path([(0.0, 0.0), (0.5, 0.0), (1.0, 0.0), (0.5, 0.9)], [0.1, 0.1, 0.1, 0.1],
                  ["a", "mid", "b", "top"])


def test_other_errors() -> None:
    with pytest.raises(GeometryError, match="at least two"):
        belt_path([(0.0, 0.0)], [0.1])
    with pytest.raises(GeometryError, match="'small' and 'big'.*inside"):
        belt_path([(0.0, 0.0), (0.05, 0.0)], [0.01, 0.2], ["small", "big"])
    with pytest.raises(GeometryError, match="radius"):
        belt_path([(0.0, 0.0), (1.0, 0.0)], [0.1, -0.1])
    with pytest.raises(GeometryError, match="radii"):
        belt_path([(0.0, 0.0), (1.0, 0.0)], [0.1])
    with pytest.raises(GeometryError):
        ring_path((0.0, 0.0), 0.0)
    assert issubclass(GeometryError, ValueError)


# --------------------------------------------------------------------------- ring
def test_ring_path() -> None:
    p = ring_path((0.3, -0.1), 0.2)
    assert p.length == pytest.approx(2 * math.pi * 0.2)
    assert len(p.arcs) == 1 and p.spans == () and p.arcs[0].pulley == -1
    assert p.arcs[0].wrap == pytest.approx(2 * math.pi)
    pos, t, k = p.evaluate(0.0)
    np.testing.assert_allclose(pos, [0.5, -0.1], atol=1e-13)
    np.testing.assert_allclose(t, [0.0, 1.0], atol=1e-13)
    assert float(k) == pytest.approx(5.0)
    pos, t, k = p.evaluate(0.25 * p.length)
    np.testing.assert_allclose(pos, [0.3, 0.1], atol=1e-13)
    assert p.locate(1.0) == ("arc", 0)


# --------------------------------------------------------------------------- stretch
@pytest.mark.parametrize("T", [0.0, 1.0, 150.0, 5e3, 2e5, 3e7, -10.0, -1e4, -0.19 * 1e5])
def test_stretch_from_tension(T: float) -> None:
    EA = 1e5
    lam = stretch_from_tension(EA, T)
    assert EA * lam * (lam**2 - 1) / 2 == pytest.approx(T, rel=1e-12, abs=1e-9)
    assert lam > 1 / math.sqrt(3)
    assert (lam > 1) == (T > 0) and (lam < 1) == (T < 0)


def test_stretch_monotone_and_limits() -> None:
    EA = 2.3e4
    Ts = np.linspace(-0.19 * EA, 3 * EA, 200)
    lams = [stretch_from_tension(EA, T) for T in Ts]
    assert np.all(np.diff(lams) > 0)
    assert stretch_from_tension(EA, 0.0) == 1.0
    with pytest.raises(ValueError):
        stretch_from_tension(EA, -0.2 * EA)  # beyond -EA/(3 sqrt 3)
    with pytest.raises(ValueError):
        stretch_from_tension(0.0, 1.0)


def test_natural_length_from_tension() -> None:
    assert natural_length_from_tension(1.7, 1e5, 0.0) == 1.7
    L0 = natural_length_from_tension(1.7, 1e5, 300.0)
    lam = 1.7 / L0
    assert 1e5 * lam * (lam**2 - 1) / 2 == pytest.approx(300.0, rel=1e-12)


# --------------------------------------------------------------------------- placement
def test_place_belt_on_pulleys() -> None:
    p = belt_path(**TRIANGLE)
    n, speed = 40, 3.5
    L0 = 0.98 * p.length
    lam = p.length / L0
    e0, ed0 = place_belt(p, n, L0, speed=speed, s0=0.01)
    assert e0.shape == (n, 4) and ed0.shape == (n, 4)
    # positions on the path at the right s
    s = 0.01 + np.arange(n) * p.length / n
    pos, t, k = p.evaluate(s)
    np.testing.assert_allclose(e0[:, :2], pos, atol=1e-13)
    assert np.max(_on_path_distance(p, e0[:, :2])) < 1e-4
    # node spacing along the path
    assert np.allclose(np.diff(s), p.length / n)
    # slopes: |r'| = lambda along the tangent
    np.testing.assert_allclose(np.linalg.norm(e0[:, 2:], axis=1), lam, rtol=1e-14)
    np.testing.assert_allclose(e0[:, 2:], lam * t, atol=1e-13)
    # velocities tangent, magnitude = speed
    np.testing.assert_allclose(np.linalg.norm(ed0[:, :2], axis=1), speed, rtol=1e-14)
    cross = ed0[:, 0] * e0[:, 3] - ed0[:, 1] * e0[:, 2]
    np.testing.assert_allclose(cross, 0.0, atol=1e-13)
    assert np.all(np.einsum("ij,ij->i", ed0[:, :2], e0[:, 2:]) > 0)
    # slope rate: speed * lam * curvature * normal_left (zero on spans)
    np.testing.assert_allclose(ed0[:, 2:], speed * lam * k[:, None] * _rot90(t), atol=1e-12)
    # the closing node is not repeated
    assert np.linalg.norm(e0[-1, :2] - e0[0, :2]) > 0.5 * p.length / n
    # default: at rest
    e1, ed1 = place_belt(p, n, L0)
    np.testing.assert_allclose(e1[0, :2], p.evaluate(0.0)[0])
    assert np.all(ed1 == 0.0)


def test_place_belt_ring() -> None:
    R, speed = 0.25, -2.0
    p = ring_path((0.0, 0.0), R)
    L0 = 0.95 * p.length
    lam = p.length / L0
    n = 12
    e0, ed0 = place_belt(p, n, L0, speed=speed)
    phi = 2 * math.pi * np.arange(n) / n
    np.testing.assert_allclose(e0[:, 0], R * np.cos(phi), atol=1e-13)
    np.testing.assert_allclose(e0[:, 1], R * np.sin(phi), atol=1e-13)
    t = np.stack([-np.sin(phi), np.cos(phi)], axis=1)
    nl = -np.stack([np.cos(phi), np.sin(phi)], axis=1)  # towards the centre
    np.testing.assert_allclose(e0[:, 2:], lam * t, atol=1e-13)
    np.testing.assert_allclose(ed0[:, :2], speed * t, atol=1e-13)
    np.testing.assert_allclose(ed0[:, 2:], speed * lam / R * nl, atol=1e-14)
    # consistency with a finite-difference time derivative of the moving belt
    h = 1e-7
    ep, _ = place_belt(p, n, L0, s0=speed * h)
    em, _ = place_belt(p, n, L0, s0=-speed * h)
    np.testing.assert_allclose((ep - em) / (2 * h), ed0, atol=1e-6)


def test_place_belt_errors() -> None:
    p = ring_path((0.0, 0.0), 0.1)
    with pytest.raises(ValueError):
        place_belt(p, 0, 0.5)
    with pytest.raises(ValueError):
        place_belt(p, 10, 0.0)


def test_a_pulley_inside_the_loop_is_named_alone():
    """An idler placed inside the belt loop on the slack span (its circle short of the span the
    driver and the driven pulley would have without it): the message names that idler only."""
    with pytest.raises(GeometryError) as exc:
        belt_path([(0.0, 0.0), (0.2, -0.02), (0.4, 0.0)], [0.08, 0.04, 0.08], names=["driver", "idler", "driven"])
    msg = str(exc.value)
    assert "cannot wrap pulley 'idler' on its inner side" in msg and "'driver'" not in msg and "'driven'" not in msg
