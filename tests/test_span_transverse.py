"""The spans' transverse vibration measured from the output nodes
(:func:`beltdrive.report.span_transverse_lines`, printed by ``beltdrive report``) and the moving
string's modes (:func:`beltdrive.report.string_modes`).

Checked on synthetic samples: the paper's belt laid on its path, one span displaced by a known
standing shape w(u, t) = a sin^2(pi u / l) sin(2 pi f t) (zero slope at both
tangent points, so the nodes on the pulleys stay where they are), slopes moved consistently; the
measure must return a at mid-span and a/2 at the quarter points at the frequency f, and nothing
on the other span. The string modes against the textbook limits.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
import xarray as xr

from beltdrive import geometry
from beltdrive.engine.build import belt_path_of, natural_length_of
from beltdrive.model import load_drive
from beltdrive.report import span_transverse_lines, string_modes

EXAMPLES = __import__("pathlib").Path(__file__).resolve().parents[1] / "examples"


def _synthetic(a=2e-4, f=100.0, span=1, n_t=500, dt=1e-3):
    drive = load_drive(EXAMPLES / "cepon2009_steady.toml")
    drive = drive.model_copy(update={"belt": drive.belt.model_copy(update={"elements": 40})})
    path = belt_path_of(drive)
    L0 = natural_length_of(drive, path)
    nodes0, _ = geometry.place_belt(path, 40, L0)
    sp = path.spans[span]
    e = (sp.end - sp.start) / sp.length
    nrm = np.array([-e[1], e[0]])
    u = (nodes0[:, :2] - sp.start) @ e
    on = (u > 0) & (u < sp.length) & (np.abs((nodes0[:, :2] - sp.start) @ nrm) < 1e-9)
    assert on.sum() >= 8  # the span holds nodes
    t = np.arange(n_t) * dt
    nodes = np.repeat(nodes0[None], n_t, axis=0)
    lam = np.linalg.norm(nodes0[:, 2:], axis=1)
    shape = np.sin(math.pi * u / sp.length) ** 2
    slope = math.pi / sp.length * np.sin(2 * math.pi * u / sp.length)  # d(shape)/du
    for k, tk in enumerate(t):
        amp = a * math.sin(2 * math.pi * f * tk)
        nodes[k, on, :2] += (amp * shape[on])[:, None] * nrm
        nodes[k, on, 2:] += (amp * slope[on] * lam[on])[:, None] * nrm
    ds = xr.Dataset(
        {"nodes": (("time", "node", "coord"), nodes),
         "span_tension_N": (("time", "span"), np.tile([299.0, 853.0], (n_t, 1))),
         "omega_rad_s": (("time", "pulley"), np.tile([60.0, 58.0], (n_t, 1)))},
        coords={"time": t, "pulley": ["driver", "driven"]},
        attrs={"drive_json": json.dumps(drive.model_dump(mode="json"))})
    return ds, drive


def test_a_known_standing_shape_is_measured():
    a, f = 2e-4, 100.0  # 100 Hz lies on a bin of the 0.5 s window
    ds, drive = _synthetic(a=a, f=f, span=1)
    res = span_transverse_lines(ds, drive, (0.0, 1.0))
    assert len(res) == 2
    quiet, moving = res
    # the displaced span: a at mid-span, a sin^2(pi/4) = a/2 at the quarter points, line at f
    expect = {0.25: a / 2, 0.5: a, 0.75: a / 2}
    for st in moving["stations"]:
        (fr, amp), = st["lines"]
        assert fr == pytest.approx(f, abs=1e-9)
        # the Hermite curve between the nodes carries the shape to O((L/l)^2): 3 % here
        assert amp == pytest.approx(expect[st["fraction"]], rel=0.03)
        assert st["std_m"] == pytest.approx(expect[st["fraction"]] / math.sqrt(2), rel=0.03)
    # the other span does not move
    for st in quiet["stations"]:
        assert st["std_m"] < 1e-12


def test_string_modes_limits():
    T, rhoA, l = 300.0, 0.1, 0.25
    c = math.sqrt(T / rhoA)
    # a string at rest without bending: f_n = n c / (2 l)
    np.testing.assert_allclose(string_modes(T, 1.0, rhoA, 0.0, l, 0.0), [n * c / (2 * l) for n in (1, 2, 3, 4)])
    # moving at v: (c^2 - v^2) / (2 l c) per mode (the axially moving string)
    v = 20.0
    np.testing.assert_allclose(string_modes(T, 1.0, rhoA, 0.0, l, v, 2), [n * (c * c - v * v) / (2 * l * c) for n in (1, 2)])
    # bending stiffness raises mode n by sqrt(1 + EI k^2 / T), k = n pi / l (pinned beam-string)
    EI = 0.02
    f2 = string_modes(T, 1.0, rhoA, EI, l, 0.0, 2)[1]
    assert f2 == pytest.approx(c / l * math.sqrt(1 + EI * (2 * math.pi / l) ** 2 / T))
    # the stretch lowers the mass per stretched length: c = sqrt(T lam / rhoA)
    assert string_modes(T, 1.1, rhoA, 0.0, l, 0.0, 1)[0] == pytest.approx(math.sqrt(1.1) * c / (2 * l))


def test_no_nodes_no_measure():
    ds, drive = _synthetic()
    assert span_transverse_lines(ds.drop_vars("nodes"), drive, (0.0, 1.0)) == []
    assert span_transverse_lines(ds, drive, (0.0, 0.005)) == []  # fewer than 8 samples
