"""The tensioner arm as a body of the engine (issue 12, item 2), what is verified so far: the
state starts from the static equilibrium of belt and arm computed by
:func:`beltdrive.layout_steady.rest_state`, and the arm's body Jacobian carries the contact forces
into the arm: the belt's moment on the arm coordinate is the moment of the hub load about the
pivot.  (``beltdrive run`` still rejects a tensioner: its dynamics are not validated yet, see
the README.)"""

from __future__ import annotations

import copy
import tomllib
from pathlib import Path

import numpy as np

from beltdrive.engine import SaveAt, build, integrate
from beltdrive.layout_steady import rest_state
from beltdrive.model import parse_drive
from beltdrive.results import Recorder

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = tomllib.loads((ROOT / "examples" / "tensioner_three_pulley.toml").read_text())


def _drive(t_end=0.01, elements=30):
    d = copy.deepcopy(EXAMPLE)
    d["belt"]["elements"] = elements
    d["pulleys"][2]["drive"] = {"kind": "free"}
    d["solver"].update(t_end_s=t_end, output_interval_s=1e-3)
    d["output"] = {"window_s": [0.0, t_end]}
    return parse_drive(d)


def test_the_run_starts_from_the_rest_equilibrium_of_belt_and_arm():
    drive = _drive()
    s = build(drive)
    rs = rest_state(drive)
    b = s.model.bodies
    assert list(b.ndof) == [1, 2, 1] and list(b.arm) == [-1, 0, -1]
    qb, ub = s.split(s.y0)[2:]
    assert qb[b.dof0[1] + 1] == rs.arm_angle_rad and ub[b.dof0[1] + 1] == 0.0
    assert abs(s.mesh.natural_length - rs.natural_length_m) < 1e-12
    c = s.centres0[1]
    arms = s.model.arms
    assert abs(np.hypot(*(c - arms.pivot[0])) - arms.L[0]) < 1e-15


def test_the_belt_moment_on_the_arm_is_the_hub_load_moment_about_the_pivot():
    """G^T lambda on the arm coordinate (the arm column of the body Jacobian) equals
    ((c - pivot) x F)_z with F the hub load summed from the same contact forces."""
    drive = _drive(t_end=0.004)
    s = build(drive)
    rec = Recorder(s)
    res = integrate(s.model, s.data, s.y0, drive.solver.t_end_s, drive.solver.step_s,
                    SaveAt.interval(drive.solver.output_interval_s, drive.solver.step_s), rec)
    assert res.success, res.message
    piv = s.model.arms.pivot[0]
    L = s.model.arms.L[0]
    for i in range(len(rec.times)):
        phi = rec.data["arm_angle_rad"][i][0]
        r = L * np.array([np.cos(phi), np.sin(phi)])
        F = np.array([rec.data["hub_load_x_N"][i][1], rec.data["hub_load_y_N"][i][1]])
        assert abs(np.hypot(*F)) > 50.0
        moment = r[0] * F[1] - r[1] * F[0]
        assert abs(rec.data["arm_belt_moment_Nm"][i][0] - moment) < 1e-9 * abs(moment)
        # the spring torque is the example's: preload - k (phi - phi_n)
        a = s.model.arms
        np.testing.assert_allclose(rec.data["arm_torque_Nm"][i][0],
                                   a.preload[0] - a.k[0] * (phi - a.theta_n[0]) - a.c[0] * rec.data["arm_rate_rad_s"][i][0],
                                   rtol=1e-12)
