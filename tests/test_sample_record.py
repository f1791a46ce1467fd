"""The recorded quantities of a sample against direct evaluations (engine/output.py): the span
tensions (vectorised over the spans, the spans' reference cached on the system) against a loop
over every span and every contact point, the bodies' part of a sample in one compiled call
against the separate kernels, and the compiled point lengths, strains and wrap angles against
the NumPy formulas they replaced."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from beltdrive.engine import build
from beltdrive.engine.belt import gather_elements
from beltdrive.engine.bodies import bearing_torques, body_kinematics, joint_torques, wheel_angles, wheel_torques
from beltdrive.engine.output import body_record, span_tensions
from beltdrive.model import load_drive

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


@pytest.fixture(scope="module", params=["cepon2009_steady.toml", "tensioner_three_pulley.toml",
                                        "fead_serpentine.toml"])
def system(request):
    return build(load_drive(EXAMPLES / request.param))


def _perturbed(system, seed):
    """A belt state near the initial one (positions moved by ~0.1 mm, random rates) and wheel
    centres moved by up to 2 mm."""
    rng = np.random.default_rng(seed)
    p, pd, _, _ = system.split(system.y0)
    p = p + 1e-4 * rng.standard_normal(p.shape)
    pd = rng.standard_normal(pd.shape)
    conn = system.model.belt.conn
    c0 = system.centres0
    c_now = c0 + 2e-3 * rng.uniform(-1, 1, c0.shape)
    return gather_elements(p, conn), gather_elements(pd, conn), c_now, c0


def test_span_tensions_against_a_loop_over_spans_and_points(system):
    pts = system.points
    for seed in range(3):
        E, Ed, c_now, c0 = _perturbed(system, seed)
        got = span_tensions(system, E, Ed, c_now, c0)
        spans = system.path.spans
        assert got.shape == (len(spans),) and len(spans) >= 2
        for s_i, span in enumerate(spans):
            a, b = system.route[span.from_pulley], system.route[span.to_pulley]
            mid = 0.5 * (span.start + span.end) + 0.5 * ((c_now[a] - c0[a]) + (c_now[b] - c0[b]))
            best, d_best = -1, np.inf
            for i in range(pts.n):  # the belt point nearest the shifted midpoint
                r = pts.S4[i] @ E[pts.elem[i]].reshape(4, 2)
                d = float(np.sum((r - mid) ** 2))
                if d < d_best:
                    best, d_best = i, d
            j = pts.elem[best]
            want = system.element.axial_force(E[j:j + 1], Ed[j:j + 1], np.array([pts.xi[best]]))[0, 0]
            assert got[s_i] == pytest.approx(want, rel=1e-12, abs=1e-9)


def test_body_record_is_the_separate_kernels(system):
    model = system.model
    rng = np.random.default_rng(4)
    _, _, qb, ub = system.split(system.y0)
    qb = np.ascontiguousarray(qb + rng.uniform(-1, 1, qb.shape))
    ub = np.ascontiguousarray(ub + rng.uniform(-5, 5, ub.shape))
    Q = rng.standard_normal(qb.shape)
    t = 0.013
    bs, theta, joint, belt, bearing = body_record(model, t, qb, ub, Q)
    bs1 = body_kinematics(model, t, qb, ub)
    np.testing.assert_array_equal(bs.w, bs1.w)
    np.testing.assert_array_equal(bs.c, bs1.c)
    np.testing.assert_array_equal(theta, wheel_angles(model, qb))
    np.testing.assert_array_equal(joint, joint_torques(model, qb, bs1, Q))
    np.testing.assert_array_equal(belt, wheel_torques(model, Q))
    np.testing.assert_array_equal(bearing, bearing_torques(model, bs1))


def _lengths_numpy(X, active, L_tot, dS4, elem, E):
    """The tributary lengths as the NumPy code before they were compiled (the oracle)."""
    act = np.flatnonzero(active)
    Xa = X[act]
    order = np.argsort(Xa)
    Xs = Xa[order]
    if len(Xs) > 1:
        nxt = np.empty_like(Xs)
        nxt[:-1] = Xs[1:] - Xs[:-1]
        nxt[-1] = Xs[0] - Xs[-1] + L_tot
        trib = np.empty_like(Xs)
        trib[1:] = 0.5 * (nxt[1:] + nxt[:-1])
        trib[0] = 0.5 * (nxt[0] + nxt[-1])
    else:
        trib = np.full(len(Xs), L_tot)
    length = np.full(len(X), np.nan)
    length[act[order]] = trib
    ds = np.einsum("pa,pak->pk", dS4, E[elem].reshape(-1, 4, 2))
    return length * np.linalg.norm(ds, axis=1)


def test_point_lengths_against_the_numpy_formula(system):
    from beltdrive.engine.output import _point_lengths

    pts = system.points
    L_tot = float(system.mesh.natural_length)
    E, _, _, _ = _perturbed(system, 7)
    rng = np.random.default_rng(8)
    masks = [np.zeros(pts.n, dtype=bool), np.eye(1, pts.n, 5, dtype=bool)[0], np.ones(pts.n, dtype=bool)]
    masks += [rng.random(pts.n) < f for f in (0.05, 0.3, 0.7)]
    for active in masks:
        got = _point_lengths(pts.X, active, L_tot, pts.dS4, pts.elem, E)
        want = _lengths_numpy(pts.X, active, L_tot, pts.dS4, pts.elem, E)
        np.testing.assert_array_equal(np.isnan(got), np.isnan(want))
        np.testing.assert_allclose(got[active], want[active], rtol=1e-13)
    # one active point stands for the whole loop, times its stretch
    one = _point_lengths(pts.X, masks[1], L_tot, pts.dS4, pts.elem, E)
    assert one[5] == pytest.approx(L_tot * np.linalg.norm(pts.dS4[5] @ E[pts.elem[5]].reshape(4, 2)), rel=1e-13)


def test_strain_kernel_against_einsum():
    from beltdrive.element import element_data

    el = element_data(0.02, 1036.0, 1e8, 5000.0, 1e-4, 2.08e-10)
    rng = np.random.default_rng(9)
    E = rng.standard_normal((7, 8))
    Ed = rng.standard_normal((7, 8))
    for ds in (rng.standard_normal((3, 4)), rng.standard_normal((7, 2, 4))):
        lam, eps, epsd = el._strain_at(E, Ed, ds)
        sub = "ga,nak->ngk" if ds.ndim == 2 else "nga,nak->ngk"
        rp = np.einsum(sub, ds, E.reshape(7, 4, 2))
        rpd = np.einsum(sub, ds, Ed.reshape(7, 4, 2))
        np.testing.assert_allclose(lam, np.linalg.norm(rp, axis=2), rtol=1e-13)
        np.testing.assert_allclose(eps, 0.5 * (np.sum(rp * rp, axis=2) - 1.0), rtol=1e-12, atol=1e-14)
        np.testing.assert_allclose(epsd, np.sum(rp * rpd, axis=2), rtol=1e-12, atol=1e-14)
        assert el._strain_at(E, None, ds)[2] is None
    want = 0.5 * el.EA * np.sum((0.5 * (np.sum(np.einsum("ga,nak->ngk", el.axial_dsdx, E.reshape(7, 4, 2)) ** 2,
                                                       axis=2) - 1.0)) ** 2 * el.axial_wL)
    want += 0.5 * np.einsum("ni,ij,nj->", E, el.bending, E)
    assert el.strain_energy(E) == pytest.approx(want, rel=1e-12)


def test_wrap_angles_against_the_numpy_formula():
    from beltdrive.engine.output import _wrap_angles

    rng = np.random.default_rng(10)
    phi = rng.uniform(-np.pi, np.pi, 50)
    m = np.column_stack([np.cos(phi), np.sin(phi)])
    pulley = rng.integers(0, 3, 50)
    side = np.array([1.0, -1.0, 1.0])
    start = np.array([0.3, -2.0, 3.0])
    wrap = np.array([3.0, 1.2, 2 * np.pi])
    got = _wrap_angles(m, pulley, side, start, wrap)
    ang = (side[pulley] * (np.arctan2(m[:, 1], m[:, 0]) - start[pulley])) % (2 * np.pi)
    want = np.where(ang > 0.5 * (wrap[pulley] + 2 * np.pi), ang - 2 * np.pi, ang)
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-14)
    assert (got < 0).any() and (got > 0).any()
