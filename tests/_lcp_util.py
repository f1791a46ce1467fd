"""Shared helpers of the LCP regression tests (not a test module): a recorded state and the
contact LCP the engine builds at it."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from beltdrive.engine.belt import gather_elements
from beltdrive.engine.contact import contact_kinematics
from beltdrive.engine.lcp.assemble import full_scaled, lcp_assemble
from beltdrive.engine.rhs import kinematics, smooth_forces


def saved_state(path: Path) -> tuple[float, np.ndarray]:
    """(t, y) of a state recorded in ``path`` (an ``.npz`` with ``t`` and ``y``)."""
    f = np.load(path)
    return float(f["t"]), np.array(f["y"])


def stage_lcp(eng, t: float, y: np.ndarray):
    """The engine's stages up to the LCP at (t, y), on a copy of its data: ``(kinematics, sets,
    problem, scaled LCP matrix)``."""
    model = eng.model
    E, Ed, qb, bs = kinematics(model, t, y)
    h_belt, h_b = smooth_forces(model, E, Ed, qb, bs)
    kin = contact_kinematics(model.contact, model.pulleys, model.bodies, bs, E, Ed)
    sets_, prob = lcp_assemble(kin, gather_elements(h_belt, model.belt.conn), h_b, model.contact, model.pulleys,
                               model.bodies, bs, eng.data.copy())
    return kin, sets_, prob, full_scaled(prob.Am, prob.dsc, prob.ks)


def engine_and_oracle_at(drive, t: float, y: np.ndarray) -> tuple[dict, dict, float]:
    """One evaluation of ``drive`` at (t, y) by the engine and by the oracle (nodal coordinates,
    compliance contact): ``(engine counters, oracle counters, largest acceleration difference
    relative to the oracle's largest)``; the engine's evaluation must succeed."""
    from beltdrive.engine import build
    from beltdrive.engine.constants import STATUS_OK
    from beltdrive.oracle.contact import ContactModel
    from beltdrive.oracle.system import compile_drive

    eng = build(drive)
    ev = eng.evaluate(t, y)
    assert ev.status == STATUS_OK
    ref = compile_drive(drive, reduction="nodal", contact=False)
    ref.contact = ContactModel(ref, method="compliance")
    dy_ref = ref.rhs(t, y)
    nq = eng.nq
    diff = float(np.abs(ev.dy[nq:] - dy_ref[nq:]).max() / np.abs(dy_ref[nq:]).max())
    return eng.contact_counters(), ref.contact.counters, diff
