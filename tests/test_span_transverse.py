"""The spans' transverse vibration measured from the output nodes
(:func:`beltdrive.report.span_transverse_lines`, printed by ``beltdrive report``) and the moving
string's modes (:func:`beltdrive.report.string_modes`).

Checked on synthetic samples: the paper's belt laid on its path, one span displaced by a known
standing shape w(u, t) = a sin^2(pi u / l) sin(2 pi f t) (zero slope at both
tangent points, so the nodes on the pulleys stay where they are), slopes moved consistently; the
measure must return a at mid-span and a/2 at the quarter points at the frequency f, and nothing
on the other span. The string modes against the textbook limits. And the model itself: a
span's free transverse vibration against the string's first mode, the paper's damping (almost
none) and the transverse damping's decay rate c / (2 rho A).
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
from beltdrive.report import folded_frequency, folded_string_modes, span_transverse_lines, string_modes, tension_lines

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


def _span_drive(c: float):
    """The paper's belt (Kelvin damping 5000 Pa s) at rest on two fixed pulleys of R 0.08 m,
    0.25 m apart, under 300 N, with transverse damping c [N s/m^2]."""
    from beltdrive.model import parse_drive

    pulley = {"radius_m": 0.08, "inertia_kg_m2": 0.02, "friction": 0.8,
              "drive": {"kind": "speed", "profile": {"type": "constant", "value": 0.0}}}
    return parse_drive({
        "name": "span_free_vibration",
        "belt": {"density_kg_m3": 1036.0, "youngs_modulus_Pa": 1e8, "damping_Pa_s": 5000.0, "area_m2": 1e-4,
                 "inertia_m4": 2.08e-10, "elements": 40, "initial_tension_N": 300.0,
                 "transverse_damping_N_s_m2": c},
        "pulleys": [{"name": "a", "center_m": [0.0, 0.0], **pulley}, {"name": "b", "center_m": [0.25, 0.0], **pulley}],
        "contact": {"model_step_s": 4e-6},
        "solver": {"step_s": 5e-6, "t_end_s": 0.1, "progress": False}})


def _free_vibration(y_settled, c: float):
    """Mid-span transverse displacement [m] over 0.1 s after a first-mode velocity 0.05 m/s *
    sin(pi u / l) is given to the settled span's nodes; times [s]."""
    from beltdrive.engine import SaveAt, build, integrate
    from beltdrive.report import span_displacements

    drive = _span_drive(c)
    s = build(drive)
    nq = s.nq
    sp = s.path.spans[0]
    e = (sp.end - sp.start) / sp.length
    nrm = np.array([-e[1], e[0]])
    y0 = y_settled.copy()
    nodes, nd = y0[:nq].reshape(-1, 4), y0[nq:2 * nq].reshape(-1, 4)
    u = (nodes[:, :2] - sp.start) @ e
    on = (u > 0) & (u < sp.length) & (np.abs((nodes[:, :2] - sp.start) @ nrm) < 2e-3)
    lam = np.linalg.norm(nodes[:, 2:], axis=1)
    nd[on, :2] += (0.05 * np.sin(math.pi * u[on] / sp.length))[:, None] * nrm
    nd[on, 2:] += (0.05 * math.pi / sp.length * np.cos(math.pi * u[on] / sp.length) * lam[on])[:, None] * nrm
    ts, w = [], []

    def sample(t, y):
        ts.append(t)
        w.append(span_displacements(y[:nq].reshape(1, -1, 4), s.mesh, sp.start, sp.end, stations=(0.5,))[0, 0])

    res = integrate(s.model, s.data, y0, 0.1, 5e-6, SaveAt(every=10), sample)
    assert res.success and on.sum() >= 8
    return np.array(ts), np.array(w) - np.mean(w[len(w) // 2:]), sp


def test_free_transverse_vibration_of_a_span():
    """A span's first transverse mode, free (the belt at rest on fixed pulleys, settled first with
    strong transverse damping): its frequency is the string's with bending stiffness (pinned at the
    tangent points) to 5 % (measured -2.8 %: the contact at the span's ends is no ideal pin); the
    paper's model (Kelvin damping in the axial strain only) leaves it almost undamped, decay rate
    under 1 /s (measured 0.53 /s, a damping ratio of 0.08 %); and transverse damping c adds
    exactly c / (2 rho A) to the decay rate (measured within 0.3 %; the test asks 3 %)."""
    from scipy.signal import hilbert

    from beltdrive.engine import SaveAt, build, integrate

    settle = build(_span_drive(50.0))
    y_settled = integrate(settle.model, settle.data, settle.y0.copy(), 0.06, 5e-6, SaveAt(every=12000),
                          lambda t, y: None).y.copy()
    rates = {}
    for c in (0.0, 2.0):
        t, w, sp = _free_vibration(y_settled, c)
        up = np.where((w[:-1] < 0) & (w[1:] >= 0))[0]
        tz = t[up] - w[up] * (t[up + 1] - t[up]) / (w[up + 1] - w[up])
        f = (len(tz) - 1) / (tz[-1] - tz[0])
        env = np.abs(hilbert(w))
        m = (t > 0.01) & (t < 0.09)
        rates[c] = -np.polyfit(t[m], np.log(env[m]), 1)[0]
        assert np.abs(w).max() > 2e-5  # a real vibration (m)
        f1 = string_modes(300.0, 1.0 + 300.0 / 1e4, 0.1036, 1e8 * 2.08e-10, float(sp.length), 0.0, 1)[0]
        assert abs(f / f1 - 1.0) < 0.05
    assert 0.0 < rates[0.0] < 1.0
    assert (rates[2.0] - rates[0.0]) == pytest.approx(2.0 / (2 * 0.1036), rel=0.03)


def test_a_mode_above_the_nyquist_frequency_is_named_where_it_folds():
    """A 566.1 Hz vibration sampled at 1 kHz (the tight span's third string mode at the paper's
    output interval) shows in the spectrum at 1000 - 566.1 = 433.9 Hz; the report's helper names
    the mode that folds there and none that does not (the first two modes lie below 500 Hz, the
    fourth folds to 235.6 Hz)."""
    assert folded_frequency(566.1, 1000.0) == pytest.approx(433.9)
    assert folded_frequency(1433.9, 1000.0) == pytest.approx(433.9)
    assert folded_frequency(120.0, 1000.0) == pytest.approx(120.0)
    t = np.arange(2001) * 1e-3
    (line, amp), = tension_lines(t, 4.4 * np.sin(2 * np.pi * 566.1 * t + 0.3), 1)
    assert abs(line - 433.9) < 0.5 and amp == pytest.approx(4.4, rel=0.05)
    modes = [185.9, 374.0, 566.1, 764.4]
    assert folded_string_modes(line, modes, 500.0) == [(3, 566.1, pytest.approx(433.9))]
    assert folded_string_modes(374.0, modes, 500.0) == []  # resolved: no folding to suspect
    assert folded_string_modes(line, modes, 2000.0) == []  # sampled fast enough: every mode resolved
