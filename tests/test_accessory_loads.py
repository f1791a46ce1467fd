"""Loads of real accessories in the engine (issue 12, item 3): a torque that depends on the pulley's
speed (``a + b omega`` or a torque-speed table), bearing damping, wedge friction; the hub load,
slip ratio and bearing torque outputs; contact on the belt's back (``wrap = "back"``) with a belt
thickness.

The no-contact cases have closed-form solutions of J omega' = tau(omega); the contact cases are
checked against the static equilibrium of a belt at rest with a uniform tension (hub load of every
pulley = T (t_out - t_in), :func:`beltdrive.layout_steady.hub_loads`)."""

from __future__ import annotations

import copy
import math
import tomllib
from pathlib import Path

import numpy as np
import pytest

from beltdrive.engine import build
from beltdrive.layout_steady import hub_loads, layout_path
from beltdrive.model import parse_drive, simulator_unsupported
from beltdrive.simulation import simulate

ROOT = Path(__file__).resolve().parents[1]
BASE = tomllib.loads((ROOT / "examples" / "cepon2009_steady.toml").read_text())


def _no_contact_drive():
    d = copy.deepcopy(BASE)
    d["belt"]["elements"] = 12
    d["contact"] = {"enabled": False}
    # driver: omega = 200 t, bearing damping 0.01 N m s
    d["pulleys"][0]["bearing_damping_N_m_s"] = 0.01
    # driven: J omega' = a + b omega - c omega
    d["pulleys"][1].update(drive={"kind": "speed_torque", "torque_Nm": 2.0, "torque_per_speed_N_m_s": -0.3},
                           bearing_damping_N_m_s=0.2)
    # a third pulley away from the belt: a torque-speed table (1 N m at rest, rising 0.02 N m s)
    d["pulleys"].append({"name": "table", "center_m": [0.12, 0.5], "radius_m": 0.03, "inertia_kg_m2": 0.01,
                         "drive": {"kind": "speed_torque", "table_speed_rad_s": [-100.0, 0.0, 100.0],
                                   "table_torque_Nm": [1.0, 1.0, 3.0]}})
    d["belt"]["route"] = ["driver", "driven", "table"]
    d["solver"].update(step_s=5e-5, t_end_s=0.01, output_interval_s=1e-3)
    d["output"] = {"window_s": [0.0, 0.01]}
    return parse_drive(d)


def test_speed_dependent_torque_and_bearing_damping_follow_their_ode():
    """J omega' = a + (b - c) omega from rest: omega = -a/(b - c) (1 - exp((b - c) t / J)); the
    table pulley J omega' = 1 + 0.02 omega: omega = 50 (exp(2 t) - 1) with J = 0.01; the speed-driven
    driver's joint torque is J alpha + c omega (it also drives its bearing)."""
    drive = _no_contact_drive()
    assert not simulator_unsupported(drive)
    out = simulate(drive, system=build(drive), progress=False)
    assert out.success
    rec = out.recorder
    t = np.asarray(rec.times)
    om = np.stack(rec.data["omega_rad_s"])
    tq = np.stack(rec.data["drive_torque_Nm"])
    br = np.stack(rec.data["bearing_torque_Nm"])
    J = 0.02  # driven pulley, no eccentricity
    lam = (-0.3 - 0.2) / J
    np.testing.assert_allclose(om[:, 1], -2.0 / (-0.5) * (1.0 - np.exp(lam * t)), rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(om[:, 2], 50.0 * (np.exp(2.0 * t) - 1.0), rtol=1e-9, atol=1e-12)
    # recorded: the drive's own torque on free pulleys, the bearing's apart
    np.testing.assert_allclose(tq[:, 1], 2.0 - 0.3 * om[:, 1], rtol=1e-12)
    np.testing.assert_allclose(br[:, 1], -0.2 * om[:, 1], rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(tq[:, 2], 1.0 + 0.02 * om[:, 2], rtol=1e-12)
    np.testing.assert_allclose(om[:, 0], 200.0 * t, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(tq[:, 0], 0.02 * 200.0 + 0.01 * om[:, 0], rtol=1e-12)
    np.testing.assert_allclose(br[:, 0], -0.01 * om[:, 0], rtol=1e-12, atol=1e-15)


def test_groove_angle_gives_wedge_friction():
    d = copy.deepcopy(BASE)
    d["pulleys"][1]["groove_angle_rad"] = math.radians(40.0)
    drive = parse_drive(d)
    assert not simulator_unsupported(drive)
    pul = build(drive).model.pulleys
    mu = drive.pulleys[1].friction
    assert pul.mu[1] == pytest.approx(mu / math.sin(math.radians(20.0)), rel=1e-15)
    assert pul.mu[0] == drive.pulleys[0].friction


def _at_rest(layout: dict, T0=300.0, thickness=0.0, n_el=60):
    """A belt at rest with uniform tension T0 on a layout of speed-driven pulleys held still."""
    d = copy.deepcopy(BASE)
    # a hundredth of the paper's bending stiffness: the shear of the bent belt at the short wrap of
    # the idler (a few N with the paper's EI) stays below 0.1 N, so the hub loads are those of the
    # tension alone
    d["belt"].update(elements=n_el, initial_tension_N=T0, thickness_m=thickness, route=layout["route"],
                     inertia_m4=2.08e-12)
    d["pulleys"] = []
    for name, (c, R, wrap) in layout["pulleys"].items():
        d["pulleys"].append({"name": name, "center_m": list(c), "radius_m": R, "inertia_kg_m2": 0.01,
                             "wrap": wrap, "drive": {"kind": "speed", "profile": {"type": "constant", "value": 0.0}}})
    d["solver"].update(step_s=2e-6, t_end_s=0.01, output_interval_s=2e-4)  # 60 elements: stable step ~3e-6 s
    d["output"] = {"window_s": [0.005, 0.01]}  # the belt's vibrations from the start (laid on the path) damped
    return parse_drive(d)


BACK_IDLER = {"route": ["driver", "idler", "driven"],
              "pulleys": {"driver": ((0.0, 0.0), 0.08, "inner"), "idler": ((0.17, -0.10), 0.06, "back"),
                          "driven": ((0.34, 0.0), 0.08, "inner")}}


@pytest.mark.parametrize("thickness", [0.0, 0.004])
def test_hub_loads_at_rest_are_the_span_tensions_with_a_back_idler(thickness):
    """At rest the belt's force on every pulley is T0 (t_out - t_in) (spans along the path of the
    belt's centreline, on R + thickness/2, back wraps on crossed tangents); the back idler is
    pushed away from the belt's loop."""
    T0 = 300.0
    drive = _at_rest(BACK_IDLER, T0=T0, thickness=thickness)
    assert not simulator_unsupported(drive)
    out = simulate(drive, progress=False)
    assert out.success
    ds = out.dataset()
    F = np.array([out.summary["pulleys"][p.name]["hub_load_vector_mean_N"] for p in drive.pulleys])
    path = layout_path(drive)
    F_ref = hub_loads(path, np.full(3, T0))  # route order = pulley order here
    assert np.abs(F - F_ref).max() < 0.01 * np.abs(F_ref).max()
    np.testing.assert_allclose(ds["hub_load_N"].values[-1],
                               np.hypot(ds["hub_load_x_N"].values[-1], ds["hub_load_y_N"].values[-1]), rtol=1e-12)
    # the idler carries the belt on its back: its hub load points away from the loop (down)
    assert F[1, 1] < -0.4 * T0
    # contact points on the idler, with wrap angles inside its (clockwise) wrap
    on = ds["contact_pulley"].values[-1] == 1
    assert on.sum() >= 3
    ang = ds["contact_wrap_angle_rad"].values[-1][on]
    wrap = [a.wrap for a in path.arcs if a.pulley == 1][0]
    assert np.all((ang > -0.2) & (ang < wrap + 0.2))


def test_back_idler_turns_backwards_with_the_belt():
    """A free back-side idler driven by the belt turns clockwise, at the belt speed over its
    centreline radius (unloaded: creep negligible), and the slip ratio output says so.  Both big
    pulleys follow the same speed ramp, so the belt speed is set (no torsional oscillation of a
    free pulley)."""
    d = copy.deepcopy(BASE)
    d["belt"].update(elements=40, route=["driver", "idler", "driven"], thickness_m=0.002)
    ramp = {"kind": "speed", "profile": {"type": "ramp", "value": 20.0, "ramp_time_s": 0.02}}
    d["pulleys"][0]["drive"] = ramp
    d["pulleys"][1]["drive"] = ramp
    d["pulleys"].insert(1, {"name": "idler", "center_m": [0.17, -0.10], "radius_m": 0.06, "inertia_kg_m2": 1e-4,
                            "wrap": "back", "drive": {"kind": "free"}})
    d["pulleys"][2]["center_m"] = [0.34, 0.0]
    d["solver"].update(t_end_s=0.05, output_interval_s=1e-3)
    d["output"] = {"window_s": [0.04, 0.05]}
    drive = parse_drive(d)
    out = simulate(drive, progress=False)
    assert out.success
    om = out.summary["pulleys"]
    R = np.array([p.radius_m for p in drive.pulleys]) + 0.001
    v = om["driver"]["omega_mean_rad_s"] * R[0]
    assert om["idler"]["omega_mean_rad_s"] == pytest.approx(-v / R[1], rel=0.02)
    # two speed-driven pulleys: no single driver to refer a slip ratio to
    assert out.summary["pulleys"]["idler"]["slip_ratio_mean"] is None


def test_slip_ratio_refers_to_the_speed_driven_pulley():
    from beltdrive.engine.output import slip_ratios

    d = copy.deepcopy(BASE)
    d["belt"]["thickness_m"] = 0.002
    d["pulleys"][1]["radius_m"] = 0.1
    s = build(parse_drive(d))
    # driver 60 rad/s on R = 0.08125 + 0.001, driven 48 rad/s on 0.1 + 0.001
    sr = slip_ratios(s, np.array([60.0, 48.0]))
    assert sr[0] == 0.0
    assert sr[1] == pytest.approx(1.0 - 48.0 * 0.101 / (60.0 * 0.08225), rel=1e-12)
