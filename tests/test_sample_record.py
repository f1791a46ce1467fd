"""The recorded quantities of a sample against direct evaluations (engine/output.py): the span
tensions (vectorised over the spans, the spans' reference cached on the system) against a loop
over every span and every contact point, and the bodies' part of a sample in one compiled call
against the separate kernels."""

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
