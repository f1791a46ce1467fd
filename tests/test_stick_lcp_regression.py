"""Regression: the full-stick LCP of a long wrapped stretch (issues 11 and 13).

The paper's drive at 32 elements with the second penalty set of Fig. 10 (K_p = 1e5 N/m,
C_p = 3e2 N s/m) stopped at t = 0.028 s: "LCP of size 114 not solved by Lemke's algorithm (ray
termination)".  During the start-up every closed point sticks (all in I_N and I_H), and the rows
of that LCP are dependent to round-off: the paper's points (L/4 and 3L/4 of every element, and 0,
L/2, L of the elements entering or leaving a pulley) constrain the C1 cubic belt in both
directions, and along the wrapped chain they leave two spline modes that grow and decay by a
factor 12.6 per element; with the extra points closed at one end of the chain only, the mode that
is small there is fixed only to 12.6^-k over k elements.  The Delassus matrix is then
singular (condition ~1e16), the contact forces along its null direction are undetermined, and
Lemke's pivoting breaks down.  It is not caused by the tangential reference point: the same
singular LCPs occur with ``tangential_reference = "surface"`` (13 of the first 100 samples), which
got through them by chance.  The solver now retries on the LCP with a tiny diagonal
regularisation and accepts its solution only if it solves the exact LCP within ``CHECK_TOL``.

``data/soft_penalty_full_stick.npz`` holds a state (t, y) of that run in the failing step: its
second RK4 stage, t = 0.028268 s (the engine's and the oracle's Lemke both fail on its LCP with
either covering vector).
"""

from __future__ import annotations

import tomllib
from pathlib import Path

import numpy as np
import pytest
from _lcp_util import engine_and_oracle_at, saved_state, stage_lcp

from beltdrive.engine import build
from beltdrive.engine.constants import CHECK_TOL, LCP_REGULARISATION, LEMKE_SOLVED
from beltdrive.engine.lcp.lemke import lemke as engine_lemke
from beltdrive.engine.lcp.lemke import spread_covering
from beltdrive.engine.lcp.solve import lemke_regularised
from beltdrive.model import parse_drive
from beltdrive.oracle.lcp import check_solution, lemke
from beltdrive.simulation import simulate

ROOT = Path(__file__).resolve().parents[1]
STATE = Path(__file__).with_name("data") / "soft_penalty_full_stick.npz"


def _soft_drive(**contact):
    """examples/cepon2009_steady.toml at 32 elements with Fig. 10's second penalty set, the step
    that ``beltdrive reproduce`` chooses for it (8e-6 s)."""
    data = tomllib.loads((ROOT / "examples" / "cepon2009_steady.toml").read_text())
    data["belt"]["elements"] = 32
    data["contact"].update({"penalty_stiffness_N_m": 1.0e5, "penalty_damping_N_s_m": 3.0e2, **contact})
    data["solver"].update({"step_s": 8.0e-6, "t_end_s": 0.04, "progress": False})
    data["output"] = {"window_s": [0.02, 0.04]}
    return parse_drive(data, name="soft_penalty")


@pytest.fixture(scope="module")
def state():
    return saved_state(STATE)


def test_full_stick_lcp_is_singular_and_the_regularised_solve_solves_it(state):
    """At the saved state every closed point sticks, the mechanical block is singular to
    round-off, plain Lemke fails with both covering vectors, and the regularised solve returns a
    solution of the exact LCP."""
    t, y = state
    eng = build(_soft_drive(lcp_solver="lemke"))
    kin, sets_, prob, As = stage_lcp(eng, t, y)
    nN, nH = len(sets_.iN), len(sets_.iH)
    assert len(sets_.iS) == 0 and nN == nH == len(kin.idx) > 30  # every closed point: I_N and I_H
    sv = np.linalg.svd(prob.Am, compute_uv=False)
    assert sv[-1] / sv[0] < 1e-13  # the cause: dependent rows
    # the dependence is the belt's (the compliance of the sticking points), not the pulleys'
    cc = eng.model.contact.cc
    for k in (0, 1):
        pts = kin.idx[kin.pulley == k]
        ev = np.linalg.eigvalsh(cc[np.ix_(pts, pts)])
        if ev[0] < 1e-12 * ev[-1]:
            break
    else:
        pytest.fail("no pulley's sticking points have a singular compliance")
    n = len(prob.bs)
    it = 50 * (n + 1)
    cover2 = 1.0 + np.abs(prob.bs) / max(1.0, np.abs(prob.bs).max())
    for cover in (np.ones(n), cover2):
        status, *_ = engine_lemke(As, prob.bs, cover, it, 1e-12, CHECK_TOL)
        assert status not in (0, 1)  # what stopped the run
    assert not lemke(As, prob.bs, check_tol=CHECK_TOL).ok  # the oracle's Lemke too
    ok, x, yv, calls = lemke_regularised(As, prob.bs, nN + nH, it, CHECK_TOL)
    assert ok and 1 <= calls <= len(LCP_REGULARISATION)
    assert check_solution(As, prob.bs, x, yv, CHECK_TOL)[0]  # the exact LCP, by the oracle's check
    # why the regularisation comes before the spread covering vector (the solver's last try):
    # that one solves the exact LCP too, but with a far larger component along the null direction
    status, xs, ys, _ = engine_lemke(As, prob.bs, spread_covering(n), it, 1e-12, CHECK_TOL)
    assert status == LEMKE_SOLVED and check_solution(As, prob.bs, xs, ys, CHECK_TOL)[0]
    null = np.linalg.svd(prob.Am)[2][-1]
    nr = nN + nH
    assert abs(null @ xs[:nr]) > 10.0 * abs(null @ x[:nr])


def test_engine_and_oracle_solve_the_full_stick_state_alike(state):
    """The engine (Lemke only, no warm start) and the oracle both take the regularised path at the
    saved state and give the same accelerations."""
    t, y = state
    c, c_ref, diff = engine_and_oracle_at(_soft_drive(lcp_solver="lemke"), t, y)
    assert c["lcp_regularised"] == 1 and c["lcp_failures"] == 0
    assert c_ref["lcp_regularised"] == 1
    assert diff < 1e-9


def test_soft_penalty_drive_runs_through_the_full_stick_start():
    """The run that stopped at t = 0.028 s (default contact law and solver) now runs on."""
    out = simulate(_soft_drive(), t_end=0.04)
    assert out.success, out.integration.message
    c = out.summary["contact"]
    assert c["lcp_failures"] == 0 and c["lcp_regularised"] >= 1


def test_two_point_constraints_leave_a_mode_growing_12_6_fold_per_element():
    """The transfer matrix (node values and slopes from one node to the next) of a cubic Hermite
    element whose points L/4 and 3L/4 are held has the eigenvalues 12.6 and 1/12.6 (computed
    from the engine's shape functions): the conditioning of a sticking chain of k elements whose
    free modes are fixed at one end only grows like 12.6^k."""
    from beltdrive.element import shape

    L = 0.03
    S = np.asarray(shape(np.array([0.25, 0.75]), L)).reshape(2, 4)  # columns: v0, s0, v1, s1
    T = -np.linalg.solve(S[:, 2:], S[:, :2])
    ev = np.sort(np.abs(np.linalg.eigvals(T)))
    assert ev[0] * ev[1] == pytest.approx(1.0, rel=1e-12)  # det T = 1: one mode grows as the other decays
    assert ev[1] == pytest.approx((19.0 + 4.0 * 22.0 ** 0.5) / 3.0, rel=1e-12)  # 12.587...
