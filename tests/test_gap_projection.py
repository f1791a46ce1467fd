"""RK4's post-step gap projection (``solver.gap_projection_m``, :mod:`beltdrive.engine.projection`;
issue 13, docs/stick_zone_friction.md, item 18).

The projection is checked against a dense computation written here from its definition (the
least change of the belt's positions in the metric of its mass matrix that lifts every deep point
of the continuous set to the projection depth, keeps the others' gaps and keeps the tangential
position of every point that may stick), and on a free-running belt whose wrapped points must
then lie at the projection depth, with no friction in the stick zone.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from beltdrive.engine.build import build
from beltdrive.engine.constants import C_GAP_PROJECTIONS, C_MAX_GAP_PROJECTED, PROJECTION_TRIGGER, SET_STICKING
from beltdrive.engine.projection import project_gaps
from beltdrive.model import DriveFileError, load_drive, parse_drive
from beltdrive.report import stick_friction_scatter
from beltdrive.simulation import integrated_system, simulate
from test_stick_zone import _drive as free_running_drive

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
DEPTH = 1e-6  # m


def _paper_drive(elements=60, **solver):
    d = load_drive(EXAMPLES / "cepon2009_steady.toml")
    return d.model_copy(update={
        "belt": d.belt.model_copy(update={"elements": elements}),
        "contact": d.contact.model_copy(update={"wrap_edge_points": []}),
        "solver": d.solver.model_copy(update={"gap_projection_m": DEPTH, **solver})})


def _points(sysm, y):
    """Positions (P, 2) of every contact point of ``sysm`` at ``y`` (numpy, from the nodes)."""
    n = sysm.drive.belt.elements
    nodes = y[:4 * n].reshape(n, 4)
    conn = sysm.model.belt.conn
    r = np.zeros((sysm.points.n, 2))
    for p, (j, S) in enumerate(zip(sysm.points.elem, sysm.points.S4)):
        a, b = nodes[conn[j, 0]], nodes[conn[j, 1]]
        r[p] = S[0] * a[:2] + S[1] * a[2:] + S[2] * b[:2] + S[3] * b[2:]
    return r


def _gaps(sysm, y):
    """Gap of every contact point to its nearest pulley, its pulley and the outward normal."""
    r = _points(sysm, y)
    c = np.array([p.center_m for p in sysm.drive.pulleys])
    R = np.array([p.radius_m for p in sysm.drive.pulleys])
    d = np.linalg.norm(r[:, None, :] - c[None], axis=2) - R[None]
    k = np.argmin(d, axis=1)
    m = (r - c[k]) / np.linalg.norm(r - c[k], axis=1)[:, None]
    return d[np.arange(len(k)), k], k, m


def _pressed(sysm, seed=3):
    """The initial state (belt and pulleys at rest) with the nodes on a wrap pressed into their
    pulley by 2-20 um, but for half of them (in pairs: the points between two of them stay within
    the projection depth; positions only)."""
    y = sysm.y0.copy()
    n = sysm.drive.belt.elements
    nodes = y[:4 * n].reshape(n, 4)
    rng = np.random.default_rng(seed)
    for p in sysm.drive.pulleys:
        c = np.array(p.center_m)
        for i, nd in enumerate(nodes):
            dist = np.linalg.norm(nd[:2] - c)
            if dist < p.radius_m + 1e-9 and i % 4 > 1:
                nd[:2] -= rng.uniform(2e-6, 2e-5) * (nd[:2] - c) / dist
    return y


def test_the_projection_is_the_least_change_onto_the_surface():
    sysm = build(_paper_drive())
    y = _pressed(sysm)
    g, k, m = _gaps(sysm, y)
    closed = np.flatnonzero(g <= 0.0)
    assert len(closed) > 10 and g.min() < -1e-5
    # at rest every closed point is in the continuous set and may stick: a normal row and a
    # tangential row each; the deep ones lifted to -DEPTH, the others kept
    t = np.stack([-m[:, 1], m[:, 0]], axis=1)
    nq = sysm.model.layout.nq
    conn = sysm.model.belt.conn
    rows, target = [], []
    for p in closed:
        for direction, tgt in ((m[p], max(0.0, -DEPTH - g[p])), (t[p], 0.0)):
            w = np.zeros(nq)
            for a in range(4):
                base = 4 * conn[sysm.points.elem[p], a // 2] + 2 * (a % 2)
                w[base:base + 2] += sysm.points.S4[p, a] * direction
            rows.append(w)
            target.append(tgt)
    W = np.array(rows)
    Mi_Wt = np.linalg.solve(sysm.mesh.mbar, W.T)
    dq_ref = Mi_Wt @ np.linalg.solve(W @ Mi_Wt, np.array(target))

    data = sysm.data.copy()
    y_new = project_gaps(sysm.model, data, 0.0, y)
    dq = y_new[:nq] - y[:nq]
    np.testing.assert_allclose(dq, dq_ref, rtol=1e-6, atol=1e-6 * np.abs(dq_ref).max())
    np.testing.assert_array_equal(y_new[nq:], y[nq:])  # rates, pulleys: not moved
    g_new, _, _ = _gaps(sysm, y_new)
    deep = closed[g[closed] < -DEPTH]
    kept = closed[g[closed] >= -DEPTH]
    assert len(deep) > 5 and len(kept) > 0
    np.testing.assert_allclose(g_new[deep], -DEPTH, atol=2e-9)  # second order in 20 um on 0.08 m
    np.testing.assert_allclose(g_new[kept], g[kept], atol=2e-9)
    r0, r1 = _points(sysm, y), _points(sysm, y_new)
    np.testing.assert_allclose(np.einsum("pk,pk->p", t[closed], r1[closed] - r0[closed]), 0.0, atol=2e-9)
    assert data.counters[C_GAP_PROJECTIONS] == 1
    assert data.counters[C_MAX_GAP_PROJECTED] == pytest.approx(max(target), rel=1e-12)
    # nothing deeper than the depth (the belt laid on its path: the interpolation's gaps of 0.4 um
    # at most): nothing moves, nothing is counted
    assert _gaps(sysm, sysm.y0)[0].min() > -DEPTH
    np.testing.assert_array_equal(project_gaps(sysm.model, data, 0.0, sysm.y0), sysm.y0)
    assert data.counters[C_GAP_PROJECTIONS] == 1


def test_impact_points_keep_their_penalty_law():
    """A point that moves into its pulley faster than the normal tolerance is an impact: not
    projected."""
    sysm = build(_paper_drive())
    y = _pressed(sysm)
    nq = sysm.model.layout.nq
    tol_N = sysm.model.contact.tol_N
    y[nq:2 * nq] = 0.0
    n = sysm.drive.belt.elements
    rates = y[nq:2 * nq].reshape(n, 4)
    c = np.array(sysm.drive.pulleys[0].center_m)
    for nd, rd in zip(y[:nq].reshape(n, 4), rates):  # the driver's nodes moving inward at 10 tol_N
        dist = np.linalg.norm(nd[:2] - c)
        if dist < sysm.drive.pulleys[0].radius_m + 1e-3:
            rd[:2] = -10.0 * tol_N * (nd[:2] - c) / dist
    g, k, _ = _gaps(sysm, y)
    on_driven = (g <= 0.0) & (k == 1)
    y_new = project_gaps(sysm.model, sysm.data.copy(), 0.0, y)
    g_new, _, _ = _gaps(sysm, y_new)
    on_driver = (g <= 0.0) & (k == 0)
    np.testing.assert_allclose(g_new[on_driver], g[on_driver], atol=1e-7)  # impacts (coupled only)
    assert np.all(g_new[on_driven & (g < -DEPTH)] > -DEPTH - 2e-9)


def _free_running(window=(0.05, 0.1), **solver):
    """The free-running belt of tests/test_stick_zone.py (two pulleys at the same prescribed
    speed, no load) at 40 elements, with ``solver`` changed."""
    d = free_running_drive()
    return d.model_copy(update={"belt": d.belt.model_copy(update={"elements": 40}),
                                "solver": d.solver.model_copy(update=solver),
                                "output": d.output.model_copy(update={"window_s": tuple(window)})})


@pytest.fixture(scope="module")
def free_runs():
    out = {}
    for key, solver in (("plain", {}), ("projected", {"gap_projection_m": DEPTH})):
        run = simulate(_free_running(**solver))
        assert run.success, run.integration.message
        out[key] = run
    return out


def test_a_free_running_belt_lies_at_the_projection_depth(free_runs):
    """The issue's test: a belt wrapped on a turning pulley in steady state, no load.  With the
    projection every sticking point of contact.points past 30 deg lies between the projection depth's trigger (twice
    the depth) and the surface, within 0.1 um (the
    penalty landing's penetration, up to 3 penalty depths, is gone), and the stick zone carries
    no friction beyond a few percent of the normal force.  (40 elements: at 20 the projection
    gives a scatter ratio of 0.069 against 0.040 without it, docs/stick_zone_friction.md, item 18.)"""
    plain, proj = free_runs["plain"], free_runs["projected"]
    for k in (0, 1):
        ds = proj.dataset().sel(time=slice(0.05, 0.1))
        ang = np.degrees(ds["contact_wrap_angle_rad"].values)
        # the points of contact.points (the edge points get no rows: test_the_edge_points_get_no_rows)
        always = proj.system.model.contact.always[None, :]
        on = (ds["contact_pulley"].values == k) & (ang >= 30.0) & (ds["contact_set"].values == SET_STICKING) & always
        assert on.sum() > 200
        g = ds["gN_m"].values[on]
        assert np.all(g > -PROJECTION_TRIGGER * DEPTH - 1e-7) and np.all(g <= 0.0)
        g_plain = plain.dataset().sel(time=slice(0.05, 0.1))
        on_p = (g_plain["contact_pulley"].values == k) & (np.degrees(g_plain["contact_wrap_angle_rad"].values) >= 30.0)
        assert np.std(g_plain["gN_m"].values[on_p]) > 10.0 * np.std(g)  # the landing's spread, without
        sc = stick_friction_scatter(proj.dataset(), k, (0.05, 0.1))
        assert sc["zone_deg"][1] > 150.0
        assert sc["ratio"] < 0.05 and abs(sc["f_T_mean_N_m"]) < 0.01 * sc["f_N_mean_N_m"]
    c = proj.summary["contact"]
    assert c["gap_projections"] > 0 and 0 < c["max_gap_projected_m"] < 1e-4
    assert plain.summary["contact"]["gap_projections"] == 0


def test_a_resumed_run_with_the_projection_is_the_uninterrupted_one(tmp_path, monkeypatch, interrupt_at):
    """Stopped (as by SIGINT) at half the run and resumed from its checkpoint, the run ends in the
    uninterrupted run's state, bit for bit: the projection depends on the state alone."""
    from beltdrive import simulation

    d = _free_running(window=(0.002, 0.004), gap_projection_m=DEPTH, t_end_s=0.004, output_interval_s=2e-4)
    ref = simulation.simulate(d, out_dir=tmp_path / "ref")
    assert ref.success and ref.summary["contact"]["gap_projections"] > 0
    interrupt_at(0.002)
    first = simulation.simulate(d, out_dir=tmp_path / "cut")
    assert first.summary["status"] == "interrupted"
    monkeypatch.undo()
    again = simulation.simulate(d, out_dir=tmp_path / "cut", resume=True)
    assert again.success
    np.testing.assert_array_equal(again.integration.y, ref.integration.y)
    # beltdrive report says how often the projection moved the belt and how far at most
    from beltdrive.report import format_report, steady_report

    text = format_report(steady_report(tmp_path / "ref"))
    c = ref.summary["contact"]
    assert f"{c['gap_projections']:.6g}" in text.split("gap_projections (RK4 steps projected)")[1].splitlines()[0]
    assert "max_gap_projected_m (largest lift)" in text


@pytest.mark.parametrize("solver, message", [
    ({"integrator": "moreau_jean", "gap_projection_m": DEPTH}, "gap_stabilisation"),
    ({"gap_projection_m": 1e-3}, "1 % of the smallest pulley radius"),
    ({"gap_projection_m": -1e-6}, "gap_projection_m"),
])
def test_bad_projection_settings_are_refused(solver, message):
    d = _paper_drive().model_dump(mode="json", exclude_none=True)
    d["solver"].pop("gap_projection_m")
    d["solver"].update(solver)
    with pytest.raises(DriveFileError, match="gap_projection_m") as err:
        parse_drive(d)
    assert message in str(err.value)


def test_the_oracle_has_no_projection():
    from beltdrive.oracle.system import compile_drive

    d = _paper_drive(elements=8)
    with pytest.raises(ValueError, match="solver.gap_projection_m"):
        integrated_system(d, compile_drive(d))


def test_the_edge_points_get_no_rows():
    """The edge points (nodes and midpoints of the elements entering or leaving a wrap) join the
    contact problem while their element enters; an element's two stuck points already hold its
    coordinates, so the projection gives the edge points no rows (with them, near-redundant rows
    moved a point 0.34 mm once; docs/stick_zone_friction.md, item 18)."""
    from beltdrive.engine.contact import contact_kinematics
    from beltdrive.engine.projection import projection_rows
    from beltdrive.engine.rhs import kinematics

    d = _paper_drive(elements=40)
    d = d.model_copy(update={"contact": d.contact.model_copy(update={"wrap_edge_points": [0.0, 0.5, 1.0]})})
    sysm = build(d)
    y = _pressed(sysm)
    model = sysm.model
    E, Ed, qb, bs = kinematics(model, 0.0, y)
    kin = contact_kinematics(model.contact, model.pulleys, model.bodies, bs, E, Ed)
    edge_closed = ~model.contact.always[kin.idx]
    assert edge_closed.sum() >= 2  # edge points are in contact
    point, direction, target = projection_rows(model.contact, kin, DEPTH)
    assert len(point) > 0 and np.all(model.contact.always[kin.idx[point]])
    assert len(point) == 2 * int((~edge_closed).sum())  # a normal and a tangential row per point
