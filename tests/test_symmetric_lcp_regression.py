"""Regression: the contact LCP of a drive symmetric in its pulleys (issue 13, RK4 at 80 elements).

The free-running drive of ``tests/test_stick_zone.py`` (two equal pulleys, R 0.08 m, both turning
at 60 rad/s) at 80 elements, RK4 with 1e-6 s, stopped at t = 0.010323 s with
``lcp_solver = "lemke"`` ("the contact LCP of size 244 was not solved by Lemke's algorithm
(iteration limit)"), and at 0.055839 s with the warm start (size 250).  Both wraps stick, and the
rows of the two wraps are equal in A and b up to round-off.  The covering vectors of ones and of
1 + |b|/max|b| keep those ties, and the lexicographic ratio test, which breaks ties within a
tolerance, cycled until the iteration limit (12 250 pivots; 100 000 do not help either).  The
mechanical block is well conditioned (condition ~2e4): not the singular case of
``test_stick_lcp_regression.py``, and the regularised solve cycles too.  A covering vector with no
two entries equal (:func:`~beltdrive.engine.lcp.lemke.spread_covering`) solves it in under 200
pivots; it is now the solver's last try, after the regularised LCP.

``data/symmetric_ties_state.npz`` holds the failing step's fourth RK4 stage (t, y) of the
``"lemke"`` run.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from _lcp_util import engine_and_oracle_at, saved_state, stage_lcp

from beltdrive.engine import build
from beltdrive.engine.constants import CHECK_TOL, LEMKE_MAX_ITERATIONS, LEMKE_SOLVED, STATUS_OK
from beltdrive.engine.lcp.lemke import lemke as engine_lemke
from beltdrive.engine.lcp.lemke import spread_covering
from beltdrive.model import parse_drive
from beltdrive.oracle.lcp import check_solution, lemke

STATE = Path(__file__).with_name("data") / "symmetric_ties_state.npz"
OMEGA, R = 60.0, 0.08


def _drive(lcp_solver: str = "lemke"):
    """The free-running drive of test_stick_zone.py at 80 elements, RK4 with 1e-6 s."""
    pulley = {"radius_m": R, "inertia_kg_m2": 0.02, "friction": 0.8,
              "drive": {"kind": "speed", "profile": {"type": "constant", "value": OMEGA}}}
    return parse_drive({
        "name": "free_running_80",
        "belt": {"density_kg_m3": 1036.0, "youngs_modulus_Pa": 1e8, "damping_Pa_s": 5000.0, "area_m2": 1e-4,
                 "inertia_m4": 2.08e-10, "elements": 80, "initial_tension_N": 300.0,
                 "initial_speed_m_s": OMEGA * R},
        "pulleys": [{"name": "driver", "center_m": [0.0, 0.0], **pulley},
                    {"name": "driven", "center_m": [0.25, 0.0], **pulley}],
        "contact": {"lcp_solver": lcp_solver},
        "solver": {"integrator": "rk4", "step_s": 1e-6, "t_end_s": 0.04, "progress": False},
        "output": {"window_s": [0.02, 0.04]},
    })


@pytest.fixture(scope="module")
def state():
    return saved_state(STATE)


def test_spread_covering_has_no_two_equal_entries():
    d = spread_covering(1000)
    assert d.min() >= 1.0 and d.max() < 2.0
    assert np.unique(d).size == d.size
    assert np.diff(np.sort(d)).min() > 1e-4  # well apart, not only different


def test_lemke_gets_through_the_ties_of_a_symmetric_drive(state):
    """At the saved state the two wraps' rows tie; Lemke with the first two covering vectors hits
    the iteration limit (what stopped the run); with the spread covering it solves the LCP, in the
    engine and in the oracle, to the same solution."""
    t, y = state
    eng = build(_drive())
    kin, sets_, prob, As = stage_lcp(eng, t, y)
    bs = prob.bs
    n = bs.size
    assert n == 244
    # the ties: every row of b has a partner equal to 1e-6 of |b| (the other wrap's row)
    d = np.abs(bs[:, None] - bs[None, :])
    np.fill_diagonal(d, np.inf)
    assert np.all(d.min(axis=1) <= 1e-6 * np.abs(bs).max())
    nr = len(sets_.iN) + len(sets_.iH)
    sv = np.linalg.svd(As[:nr, :nr], compute_uv=False)
    assert sv[0] / sv[-1] < 1e6  # well conditioned: not the singular full-stick case
    it = 50 * (n + 1)
    for cover in (np.ones(n), 1.0 + np.abs(bs) / max(1.0, np.abs(bs).max())):
        status, *_ = engine_lemke(As, bs, cover, it, 1e-12, CHECK_TOL)
        assert status == LEMKE_MAX_ITERATIONS
    status, x, yv, iterations = engine_lemke(As, bs, spread_covering(n), it, 1e-12, CHECK_TOL)
    assert status == LEMKE_SOLVED and iterations < 2 * n
    assert check_solution(As, bs, x, yv, CHECK_TOL)[0]  # by the oracle's check
    ref = lemke(As, bs, covering=1.0 + np.mod(np.arange(n) * 0.6180339887498949, 1.0), check_tol=CHECK_TOL)
    assert ref.ok
    np.testing.assert_allclose(ref.x, x, rtol=0, atol=1e-8 * np.abs(x).max())


def test_engine_and_oracle_take_the_third_covering_vector_alike(state):
    """The engine (Lemke only) and the oracle both need the two retries (the regularised LCP fails
    between them) at the saved state, and give the same accelerations; the warm-start engine solves
    it too."""
    t, y = state
    c, c_ref, diff = engine_and_oracle_at(_drive(), t, y)
    assert c["lcp_retries"] == 2 and c["lcp_failures"] == 0 and c["lcp_regularised"] == 0
    assert c_ref["lcp_retries"] == 2
    assert diff < 1e-9
    warm = build(_drive("warm"))
    assert warm.evaluate(t, y).status == STATUS_OK
