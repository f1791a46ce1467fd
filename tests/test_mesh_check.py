"""The mesh's resolution of each wrap (beltdrive.mesh_check): the numbers against the layout's
geometry by hand, the warnings at their thresholds, and where a run shows them (stderr before the
run, summary.json's pulleys.NAME.mesh, the report)."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

from beltdrive.cli import main
from beltdrive.geometry import tension_from_stretch
from beltdrive.mesh_check import (BENDING_SHARE_LIMIT, MAX_ELEMENT_ANGLE_DEG, MIN_POINTS_ON_WRAP, mesh_warnings,
                                  wrap_resolution)
from beltdrive.model import load_drive, parse_drive

from _foundation_util import EA, EI, ring_drive

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def _two(R1: float, R2: float, D: float, elements: int, *, tension: float | None = 500.0,
         natural_length: float | None = None, points=(0.25, 0.75), inertia: float = 2.08e-10) -> dict:
    belt = {"density_kg_m3": 1036.0, "youngs_modulus_Pa": 1e8, "area_m2": 1e-4, "inertia_m4": inertia,
            "elements": elements}
    if natural_length is None:
        belt["initial_tension_N"] = tension
    else:
        belt["natural_length_m"] = natural_length
    return {"name": "two", "belt": belt,
            "pulleys": [{"name": "a", "center_m": [0.0, 0.0], "radius_m": R1, "inertia_kg_m2": 1e-3,
                         "drive": {"kind": "speed", "profile": {"type": "constant", "value": 10.0}}},
                        {"name": "b", "center_m": [D, 0.0], "radius_m": R2, "inertia_kg_m2": 1e-3}],
            "contact": {"points": list(points)},
            "solver": {"step_s": 1e-5, "t_end_s": 1e-3}}


def _open_belt(R1: float, R2: float, D: float) -> tuple[float, float, float]:
    """Path length and the two wraps [rad] of an open belt, by hand."""
    beta = math.asin((R2 - R1) / D)
    w1, w2 = math.pi - 2 * beta, math.pi + 2 * beta
    return 2 * math.sqrt(D * D - (R2 - R1) ** 2) + R1 * w1 + R2 * w2, w1, w2


def test_the_numbers_are_the_layouts_geometry():
    R1, R2, D, n = 0.03, 0.09, 0.3, 50
    length, w1, w2 = _open_belt(R1, R2, D)
    res = {w.pulley: w for w in wrap_resolution(parse_drive(_two(R1, R2, D, n), "two"))}
    L = length / n
    for name, R, wrap in (("a", R1, w1), ("b", R2, w2)):
        w = res[name]
        assert w.radius_m == R and w.wrap_deg == pytest.approx(math.degrees(wrap), rel=1e-9)
        assert w.element_length_m == pytest.approx(L, rel=1e-9)
        assert w.element_angle_deg == pytest.approx(math.degrees(L / R), rel=1e-9)
        assert w.elements_on_wrap == pytest.approx(wrap * R / L, rel=1e-9)
        assert w.points_on_wrap == pytest.approx(2 * wrap * R / L, rel=1e-9)  # two points per element
        assert w.bending_length_m == pytest.approx(math.sqrt(EI / 500.0), rel=1e-12)
        assert w.bending_share == pytest.approx(EI / (R * R * 500.0), rel=1e-12)
    # a belt given by its natural length: T0 is the tension of that length stretched onto the path
    L0 = length / (1 + 0.03)
    w = wrap_resolution(parse_drive(_two(R1, R2, D, n, natural_length=L0), "two"))[0]
    T0 = float(tension_from_stretch(EA, length / L0))
    assert T0 > 0 and w.bending_share == pytest.approx(EI / (R1 * R1 * T0), rel=1e-9)
    # three points per element: half as many again on the wrap
    w3 = wrap_resolution(parse_drive(_two(R1, R2, D, n, points=(0.2, 0.5, 0.8)), "two"))[0]
    assert w3.points_on_wrap == pytest.approx(1.5 * res["a"].points_on_wrap, rel=1e-12)


def test_each_warning_at_its_threshold():
    R1, R2, D = 0.03, 0.09, 0.3
    length, w1, _ = _open_belt(R1, R2, D)
    # the element angle: the count the warning proposes is the first without it
    d = parse_drive(_two(R1, R2, D, 40, inertia=2.08e-12), "two")
    (w,) = [x for x in wrap_resolution(d) if x.pulley == "a"]
    assert w.element_angle_deg > MAX_ELEMENT_ANGLE_DEG and len(w.warnings) == 1
    need = math.ceil(40 * w.element_angle_deg / MAX_ELEMENT_ANGLE_DEG)
    assert f"{need} elements or more" in w.warnings[0]
    for n, warned in ((need - 1, True), (need, False)):
        w = wrap_resolution(parse_drive(_two(R1, R2, D, n, inertia=2.08e-12), "two"))[0]
        assert (w.element_angle_deg > MAX_ELEMENT_ANGLE_DEG) == warned and bool(w.warnings) == warned
    # the points on a wrap: the three-pulley example's tensioner (a 24 deg wrap) on a mesh whose
    # elements span less than 20 deg of it, the belt's bending taken out (the angle and the
    # landing warnings off)
    ex = load_drive(EXAMPLES / "tensioner_three_pulley.toml")
    (t,) = [w for w in wrap_resolution(ex) if w.pulley == "tensioner"]
    n = math.ceil(ex.belt.elements * t.element_angle_deg / MAX_ELEMENT_ANGLE_DEG)
    ex = ex.model_copy(update={"belt": ex.belt.model_copy(update={"elements": n, "inertia_m4": 1e-13})})
    (t,) = [w for w in wrap_resolution(ex) if w.pulley == "tensioner"]
    assert t.element_angle_deg <= MAX_ELEMENT_ANGLE_DEG and t.points_on_wrap < MIN_POINTS_ON_WRAP
    assert len(t.warnings) == 1 and "contact points" in t.warnings[0]
    # the bending length: where bending takes more than the limit, elements longer than sqrt(EI/T0)
    stiff = _two(R1, R2, D, 200, inertia=2e-9)  # EI = 0.2 N m^2: share 0.44, bending length 20 mm
    w = wrap_resolution(parse_drive(stiff, "two"))[0]
    assert w.bending_share > BENDING_SHARE_LIMIT and w.element_length_m < w.bending_length_m
    assert not any("bending" in x for x in w.warnings)
    n_long = math.floor(length / w.bending_length_m) - 1
    w = wrap_resolution(parse_drive(_two(R1, R2, D, n_long, inertia=2e-9), "two"))[0]
    assert any("bending length" in x for x in w.warnings)
    # the same elements with a soft belt (share below the limit): no bending warning
    soft = wrap_resolution(parse_drive(_two(R1, R2, D, n_long, inertia=2e-11), "two"))[0]
    assert soft.bending_share < BENDING_SHARE_LIMIT and not any("bending" in x for x in soft.warnings)


def test_the_paper_drive_and_the_rings_have_no_warning():
    # the paper's drive at 40 elements: 17.9 deg per element, 20 points on each half wrap
    d = load_drive(EXAMPLES / "cepon2009_steady.toml")
    ws = wrap_resolution(d)
    assert [w.pulley for w in ws] == ["driver", "driven"]
    assert all(w.element_angle_deg == pytest.approx(17.9, abs=0.05) and not w.warnings for w in ws)
    assert mesh_warnings(d) == []
    assert wrap_resolution(ring_drive()) == [] and mesh_warnings(ring_drive()) == []


def test_a_run_warns_and_records_its_mesh(tmp_path, capsys):
    # 81 mm elements on 0.05 m pulleys: 93 deg each; the driven pulley free (no load), which the
    # report read as a load profile and stopped on with a TypeError before 2026-12-25
    drive = _two(0.05, 0.05, 0.25, 10)
    drive["solver"] = {"step_s": 2e-5, "t_end_s": 4e-4, "output_interval_s": 2e-4}
    from beltdrive.toml_writer import dumps

    f = tmp_path / "two.toml"
    f.write_text(dumps(drive))
    out = tmp_path / "out"
    assert main(["run", str(f), "--out", str(out), "--no-progress"]) == 0
    err = capsys.readouterr().err
    lines = [ln for ln in err.splitlines() if ln.startswith("warning: mesh on pulley")]
    assert len(lines) == 2 and all("an element spans 93 deg" in ln for ln in lines)
    # 3.9 contact points on each half wrap; bending takes 1.7 % of the tension (below 2 %)
    assert all("holds 3.9 contact points" in ln and "landing" not in ln for ln in lines)
    s = json.loads((out / "summary.json").read_text())
    for name in ("a", "b"):
        m = s["pulleys"][name]["mesh"]
        assert m["element_angle_deg"] == pytest.approx(93.3, abs=0.1) and len(m["warnings"]) == 2
    assert main(["report", str(out)]) == 0
    assert capsys.readouterr().out.count("  warning: mesh on pulley") == 2


def test_run_warns_of_a_rounded_output_interval_and_an_absurd_stretch():
    """beltdrive.preflight: an output interval off by its rounding to whole steps by more than 1 %
    (1.5e-5 s at 1e-5 s: every 2 steps), not one off by 0.1 % (1 ms at 3e-6 s: 333 steps); a
    tension that stretches the belt beyond 30 % (units), not the paper's 5 %."""
    from beltdrive.geometry import stretch_from_tension
    from beltdrive.preflight import MAX_MOUNTED_STRAIN, run_warnings

    def warns(**solver_or_belt):
        d = _two(0.08, 0.08, 0.3, 60)
        for k, v in solver_or_belt.items():
            (d["belt"] if k == "initial_tension_N" else d["solver"])[k] = v
        return run_warnings(parse_drive(d, "two"))

    assert warns() == []
    (w,) = warns(step_s=1e-5, output_interval_s=1.5e-5)
    assert "output_interval_s = 1.5e-05 s" in w and "every 2 steps (2e-05 s)" in w
    assert warns(step_s=3e-6, output_interval_s=1e-3) == []
    assert stretch_from_tension(EA, 550.0) - 1 < MAX_MOUNTED_STRAIN and warns(initial_tension_N=550.0) == []
    (w,) = warns(initial_tension_N=1e7)
    assert f"stretches the belt by {100 * (stretch_from_tension(EA, 1e7) - 1):.0f} %" in w and "units" in w


def test_run_warns_of_moreau_jeans_transport_damping_at_high_belt_speed():
    """beltdrive.preflight: theta > 1/2 dissipates (theta - 1/2) rho A v^4 h sum(phi/R) round the
    wraps (by hand below); at 40 m/s with 10 N m, theta 0.6 and 5e-5 s that is 2.1 % of the load's
    power and the run warns; at theta 0.503, with RK4 or at the paper's 4.9 m/s it does not."""
    from beltdrive.preflight import MAX_TRANSPORT_DAMPING, run_warnings, transport_damping_W

    def drive(omega, theta=0.6, integrator="moreau_jean"):
        d = _two(0.08125, 0.08125, 0.253, 40, tension=300.0)
        d["pulleys"][0]["drive"]["profile"]["value"] = omega
        d["pulleys"][1]["drive"] = {"kind": "torque", "profile": {"type": "constant", "value": -10.0}}
        d["solver"].update({"step_s": 5e-5, "t_end_s": 0.6})
        if integrator == "moreau_jean":
            d["solver"].update({"integrator": integrator, "theta": theta})
        return parse_drive(d, "two")

    damping, v, load = transport_damping_W(drive(492.3))
    assert v == pytest.approx(492.3 * 0.08125) and load == pytest.approx(10.0 * 492.3)
    by_hand = 0.1 * 1036.0 * 1e-4 * v**4 * 5e-5 * (2 * math.pi / 0.08125)  # wraps of pi on equal pulleys
    assert damping == pytest.approx(by_hand, rel=1e-9)
    assert damping / load == pytest.approx(0.021, abs=0.001) and damping / load > MAX_TRANSPORT_DAMPING
    assert [w for w in run_warnings(drive(492.3)) if "damps the belt's transport" in w]
    for quiet in (drive(492.3, theta=0.503), drive(492.3, integrator="rk4"), drive(60.0)):
        assert not [w for w in run_warnings(quiet) if "damps the belt's transport" in w]
    assert transport_damping_W(drive(492.3, integrator="rk4")) is None
