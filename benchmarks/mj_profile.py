"""Profile of one Moreau-Jean step (issue 10): the cost of each stage of
:func:`beltdrive.engine.moreau.moreau_step`, by a copy of the step that stops after stage
``stop`` (``STAGES``), repeated from one state (reached by ``--spin`` s of
``examples/cepon2009_moreau.toml`` from rest) many times; a stage's cost is the difference of
the processor times of consecutive stops.  Also the warm-start statistics of the LCP over the
spin-up (method 0: the previous basis was right, 1: block pivoting, 2: local search, -1: Lemke)
and the number of dense basis factorisations.

The copy must follow ``moreau_step``: ``--check`` compares its full step with the engine's.
"""

from __future__ import annotations

import argparse
import math
import time
import tomllib
from pathlib import Path

import numpy as np
from numba import njit

from beltdrive.engine import build
from beltdrive.engine.belt import belt_forces, gather_elements
from beltdrive.engine.bodies import add_generalised_forces, body_forces, body_kinematics, minv_times
from beltdrive.engine.bodies import inverse_inertia
from beltdrive.engine.constants import MAX_PIVOT_ROUNDS, MAX_SEARCH
from beltdrive.engine.contact import contact_apply, contact_kinematics
from beltdrive.engine.lcp.assemble import ContactSets, ScaledLCP
from beltdrive.engine.lcp.solve import solve_lcp
from beltdrive.engine.lcp.structured import BasisGeometry
from beltdrive.engine.lcp.warm import lcp_warm
from beltdrive.engine.moreau import _body_dot, _dot_cols, _subset, add_body_delassus, moreau_step, point_columns
from beltdrive.engine.moreau_system import with_moreau
from beltdrive.engine.tangent import (element_tangents, envelope_lu, envelope_solve, envelope_solve_sorted,
                                      iteration_matrix_into)
from beltdrive.model import parse_drive

EXAMPLE_MJ = Path(__file__).resolve().parent.parent / "examples" / "cepon2009_moreau.toml"

STAGES = ["bodies (kinematics, forces)", "gather + belt_forces", "element_tangents", "iteration_matrix",
          "envelope_lu", "smooth rhs + solve", "bodies free", "contact kinematics + candidates",
          "H columns + W^-1 H solve", "D = H^T W^-1 H", "D body part", "LCP assembly (A, b, scaling)",
          "LCP solve", "contact_apply", "impulse solve + update"]

FAST = True


@njit(cache=True)
def staged(model, data, par, t, y, h, stop, stats):
    """moreau_step up to stage ``stop`` (1-based); stats[0..] gets nc, size, method, nfact."""
    belt = model.belt
    pul = model.pulleys
    bodies = model.bodies
    con = model.contact
    nq = model.layout.nq
    nb = model.layout.nb
    dof0 = bodies.dof0
    ndof = bodies.ndof
    th = par.theta
    q = y[:nq]
    v = y[nq:2 * nq]
    qb = y[2 * nq:2 * nq + nb].copy()
    ub_s = y[2 * nq + nb:].copy()
    bs0 = body_kinematics(model, t, qb, ub_s)
    u0 = bs0.u
    u_next = body_kinematics(model, t + h, qb, ub_s).u
    Qb = body_forces(model, qb, body_kinematics(model, t + th * h, qb, ub_s))
    free_c = np.zeros(nb, dtype=np.bool_)
    for bb in range(bodies.kind.shape[0]):
        for e in range(ndof[bb]):
            free_c[dof0[bb] + e] = bodies.free[bb, e]
    if stop == 1:
        return Qb[0], y
    conn = belt.conn
    E = gather_elements(q, conn)
    Ed = gather_elements(v, conn)
    f = belt_forces(belt, E, Ed, nq)
    if stop == 2:
        return f[0], y
    Kt, Ct = element_tangents(belt, E, Ed)
    if stop == 3:
        return Kt[0, 0, 0], y
    Lo = par.W[0]
    Up = par.W[1]
    iteration_matrix_into(Lo, Up, par.first, par.M, conn, Kt, Ct, h * th, h * h * th * th)
    if stop == 4:
        return Lo[0, 0], y
    if not envelope_lu(Lo, Up, par.first):
        return -1.0, y
    if stop == 5:
        return Lo[0, 0], y
    first = par.first
    r = np.empty((nq, 1))
    for i in range(nq):
        r[i, 0] = h * f[i]
    c2 = h * h * th
    for j in range(conn.shape[0]):
        a0 = 4 * conn[j, 0]
        b0 = 4 * conn[j, 1]
        for rr in range(8):
            s = 0.0
            for cc in range(8):
                s += Kt[j, rr, cc] * Ed[j, cc]
            gr = a0 + rr if rr < 4 else b0 + rr - 4
            r[gr, 0] -= c2 * s
    envelope_solve(Lo, Up, first, r)
    v_free = v + r[:, 0]
    if stop == 6:
        return v_free[0], y
    hQ = np.empty(nb)
    for i in range(nb):
        hQ[i] = h * Qb[i]
    du = np.zeros(nb)
    add_generalised_forces(bodies, bs0, du, hQ)
    u_free = np.empty(nb)
    for i in range(nb):
        u_free[i] = u0[i] + du[i] if free_c[i] else u_next[i]
    v_new = v_free
    u_new = u_free.copy()
    Q_imp = np.zeros(nb)
    par.last_pulley[:] = -1
    par.last_PN[:] = 0.0
    par.last_PT[:] = 0.0
    par.last_UT[:] = 0.0
    par.last_h[0] = h
    if stop == 7:
        return u_free[0], y
    c1 = h * (1.0 - th)
    qs = np.empty(nq)
    for i in range(nq):
        qs[i] = q[i] + c1 * v[i]
    qbs = np.empty(nb)
    for i in range(nb):
        qbs[i] = qb[i] + c1 * u0[i]
    Es = gather_elements(qs, conn)
    bss = body_kinematics(model, t, qbs, ub_s)
    kin0 = contact_kinematics(con, par.pulleys_la, bodies, bss, Es, Ed)
    la = par.lookahead
    n0 = kin0.idx.shape[0]
    hi0, hv0 = point_columns(con, conn, kin0.idx, kin0.m)
    nk = 0
    keep = np.empty(n0, dtype=np.int64)
    for i in range(n0):
        uN = _dot_cols(hi0, hv0, i, v_free) + _body_dot(kin0.GN, i, kin0.body[i], dof0, ndof, u_free)
        if kin0.gN[i] + la + h * th * min(uN, 0.0) <= 0.0:
            keep[nk] = i
            nk += 1
    kin = _subset(kin0, keep[:nk])
    nc = nk
    stats[0] = nc
    if stop == 8:
        return float(nc), y
    hiN, hvN = point_columns(con, conn, kin.idx, kin.m)
    hiT, hvT = point_columns(con, conn, kin.idx, kin.t)
    n2 = 2 * nc
    nd = kin.GN.shape[1]
    hi = np.empty((n2, 8), dtype=np.int64)
    hv = np.empty((n2, 8))
    G = np.empty((n2, nd))
    rb = np.empty(n2, dtype=np.int64)
    for i in range(nc):
        for a in range(8):
            hi[i, a] = hiN[i, a]
            hv[i, a] = hvN[i, a]
            hi[nc + i, a] = hiT[i, a]
            hv[nc + i, a] = hvT[i, a]
        for e in range(nd):
            G[i, e] = kin.GN[i, e]
            G[nc + i, e] = kin.GT[i, e]
        rb[i] = kin.body[i]
        rb[nc + i] = kin.body[i]
    # belt_delassus, split in two stages
    start = np.empty(n2, dtype=np.int64)
    for c in range(n2):
        s_ = hi[c, 0]
        for a in range(1, 8):
            s_ = min(s_, hi[c, a])
        start[c] = s_
    order = np.argsort(start, kind="mergesort")
    WH = np.zeros((nq, n2))
    st = np.empty(n2, dtype=np.int64)
    for j in range(n2):
        c = order[j]
        st[j] = start[c]
        for a in range(8):
            WH[hi[c, a], j] += hv[c, a]
    envelope_solve_sorted(Lo, Up, first, WH, st)
    if stop == 9:
        return WH[0, 0], y
    D = np.empty((n2, n2))
    row = np.empty(n2)
    for r_ in range(n2):
        row[:] = 0.0
        for a in range(8):
            w = hv[r_, a]
            k_ = hi[r_, a]
            for j in range(n2):
                row[j] += w * WH[k_, j]
        for j in range(n2):
            D[r_, order[j]] = row[j]
    if stop == 10:
        return D[0, 0], y
    add_body_delassus(D, bodies, bss, rb, G)
    if stop == 11:
        return D[0, 0], y
    Uf = np.empty(n2)
    for rr in range(n2):
        Uf[rr] = _dot_cols(hi, hv, rr, v_free) + _body_dot(G, rr, rb[rr], dof0, ndof, u_free)
    mu = np.empty(nc)
    for i in range(nc):
        p = kin.idx[i]
        stuck = data.memN[p] and data.memH[p] and not data.memK[p]
        mu[i] = pul.mu0[kin.pulley[i]] if stuck else pul.mu[kin.pulley[i]]
    size = 3 * nc
    b = np.zeros(size)
    for i in range(nc):
        b[i] = Uf[i] + par.gamma * (kin.gN[i] + la) / (h * th)
        b[nc + i] = Uf[nc + i]
    dsc = np.ones(size)
    for rr in range(n2):
        arr = D[rr, rr] - D[rr, nc + rr] * mu[rr] if rr < nc else D[rr, rr]
        dsc[rr] = 1.0 / math.sqrt(max(arr, 1e-300))
    Am = np.empty((n2, n2))
    mx = 0.0
    for rr in range(n2):
        for c in range(nc):
            Am[rr, c] = (D[rr, c] - D[rr, nc + c] * mu[c]) * dsc[rr] * dsc[c]
            Am[rr, nc + c] = D[rr, nc + c] * dsc[rr] * dsc[nc + c]
        for c in range(n2):
            mx = max(mx, abs(Am[rr, c]))
    for i in range(nc):
        mx = max(mx, abs(dsc[nc + i]))
        mx = max(mx, abs(2.0 * mu[i] * dsc[i]))
    bs = dsc * b
    guess = np.empty(size, dtype=np.bool_)
    for i in range(nc):
        p = kin.idx[i]
        guess[i] = data.memN[p]
        guess[nc + i] = data.memH[p]
        guess[2 * nc + i] = data.memK[p]
    ar = np.arange(nc)
    prob = ScaledLCP(b, dsc, Am, bs, guess, mx, (nc, nc, ar, mu.copy()))
    z = np.zeros(nc)
    sets_ = ContactSets(np.empty(0, dtype=np.int64), ar, ar.copy(), np.zeros(nc, dtype=np.bool_), z,
                        np.ones(nc, dtype=np.bool_), z.copy(), mu.copy(), mu.copy())
    stats[1] = size
    if stop == 12:
        return Am[0, 0], y
    if stop == 99:  # statistics only: the warm start's method and factorisations
        free = bodies.free
        Phi = np.zeros((free.shape[0], free.shape[1], free.shape[1]))
        for bq in range(free.shape[0]):
            inverse_inertia(bodies, bss, bq, Phi[bq])
        contact = par.contact_lcp
        geo = BasisGeometry(Am, dsc, prob.b, sets_.iN, sets_.iH, kin.idx, kin.body, kin.m, kin.t, kin.GN,
                            kin.GT, sets_.mu, sets_.mu0, sets_.stick, sets_.sgn, contact.cc, free, Phi, data.ckey,
                            data.cbuf)
        method, _x, _yl, basis, nfact, _yex = lcp_warm(Am, bs, prob.guess, prob.maxabs_As, prob.ks,
                                                       contact.check_tol, MAX_PIVOT_ROUNDS, MAX_SEARCH, dsc, geo,
                                                       contact.structured)
        stats[2] = method
        stats[3] = nfact
        nbasic = 0
        for i in range(size):
            if basis[i]:
                nbasic += 1
        stats[4] = nbasic
    sol = solve_lcp(prob, sets_, kin, par.contact_lcp, bodies, bss, data)
    if not sol.ok:
        return -2.0, y
    if stop == 13:
        return sol.x[0], y
    forces = contact_apply(sol, sets_, kin, con, belt, bodies, nq, nb, data)
    if stop == 14:
        return forces.resid, y
    dv = forces.gen.reshape((nq, 1)).copy()
    envelope_solve(Lo, Up, first, dv)
    v_new = v_free + dv[:, 0]
    for i in range(nb):
        Q_imp[i] = forces.Q[i]
    add_generalised_forces(bodies, bss, u_new, Q_imp)
    for i in range(nc):
        p = kin.idx[i]
        par.last_pulley[p] = kin.pulley[i]
        par.last_PN[p] = forces.lamN[i]
        par.last_PT[p] = forces.lamT[i]
        par.last_mu[p] = mu[i]
        par.last_UT[p] = _dot_cols(hiT, hvT, i, v_new) + _body_dot(kin.GT, i, kin.body[i], dof0, ndof, u_new)
        par.acc_PN[p] += forces.lamN[i]
        par.acc_PT[p] += forces.lamT[i]
    for i in range(nb):
        par.last_Q[i] = Q_imp[i]
        par.acc_Q[i] += Q_imp[i]
    par.acc_time[0] += h
    y_new = np.empty(y.shape[0])
    for i in range(nq):
        y_new[i] = q[i] + h * ((1.0 - th) * v[i] + th * v_new[i])
        y_new[nq + i] = v_new[i]
    for i in range(nb):
        y_new[2 * nq + i] = qb[i] + h * ((1.0 - th) * u0[i] + th * u_new[i])
        y_new[2 * nq + nb + i] = u_new[i]
    return 0.0, y_new


@njit(cache=True)
def repeat_staged(model, data, par, t, y, h, stop, reps):
    stats = np.zeros(8)
    s = 0.0
    for _ in range(reps):
        c, _y = staged(model, data, par, t, y, h, stop, stats)
        s += c
    return s


@njit(cache=True)
def repeat_engine(model, data, par, t, y, h, reps):
    s = 0.0
    for _ in range(reps):
        st, yn = moreau_step(model, data, par, t, y, h)
        s += yn[0]
    return s


@njit(cache=True)
def spin_stats(model, data, par, y, h, k0, k1, out):
    """Steps k0+1..k1 by the staged copy with statistics; out[k] = (nc, size, method, nfact, nbasic)."""
    stats = np.zeros(8)
    for k in range(k0 + 1, k1 + 1):
        stats[:] = 0.0
        c, y = staged(model, data, par, (k - 1) * h, y, h, 99, stats)
        for j in range(5):
            out[k - 1, j] = stats[j]
    return y


def setup(elements: int):
    data = tomllib.loads(EXAMPLE_MJ.read_text())
    data["belt"]["elements"] = elements
    drive = parse_drive(data)
    sysm = with_moreau(build(drive))
    return sysm, drive.solver.step_s


def profile(elements: int, spin: float, reps: int, rounds: int) -> dict:
    sysm, h = setup(elements)
    n_spin = int(round(spin / h))
    out = np.zeros((n_spin, 5))
    c0 = time.process_time()
    y = spin_stats(sysm.model, sysm.data, sysm.par, sysm.y0.copy(), h, 0, n_spin, out)
    spin_cpu = time.process_time() - c0
    meth = out[:, 2]
    m_all = {int(m): int((meth == m).sum()) for m in np.unique(meth)}
    last = out[-200:]
    tk = n_spin * h
    res = {"elements": elements, "nq": sysm.model.layout.nq, "spin_s": spin, "spin_cpu_s": spin_cpu,
           "nc_last": int(out[-1, 0]), "lcp_size_last": int(out[-1, 1]), "nc_range_last200": [int(last[:, 0].min()),
                                                                                               int(last[:, 0].max())],
           "warm_methods_spin": m_all, "factorisations_mean_spin": float(out[:, 3].mean()),
           "factorisations_mean_last200": float(last[:, 3].mean()), "basis_size_last": int(out[-1, 4]),
           "lemke_calls_spin": int(sysm.contact_counters()["lemke_calls"])}
    # stage times: min over rounds of each stop's time per call
    stops = list(range(1, len(STAGES) + 1))
    best = {s: math.inf for s in stops}
    best_engine = math.inf
    # warm the compiled code
    for s in stops:
        repeat_staged(sysm.model, sysm.data.copy(), sysm.copy().par, tk, y, h, s, 2)
    repeat_engine(sysm.model, sysm.data.copy(), sysm.copy().par, tk, y, h, 2)
    for _ in range(rounds):
        for s in stops:
            d = sysm.data.copy()
            p = sysm.copy().par
            c0 = time.process_time()
            repeat_staged(sysm.model, d, p, tk, y, h, s, reps)
            best[s] = min(best[s], (time.process_time() - c0) / reps * 1e6)
        d = sysm.data.copy()
        p = sysm.copy().par
        c0 = time.process_time()
        repeat_engine(sysm.model, d, p, tk, y, h, reps)
        best_engine = min(best_engine, (time.process_time() - c0) / reps * 1e6)
    cum = [best[s] for s in stops]
    parts = [cum[0]] + [cum[i] - cum[i - 1] for i in range(1, len(cum))]
    res["stages_us"] = dict(zip(STAGES, parts))
    res["staged_full_us"] = cum[-1]
    res["engine_step_us"] = best_engine
    return res


def check(elements: int, spin: float) -> float:
    """The staged copy's full step against moreau_step from the same state (max |diff| / max |y|)."""
    sysm, h = setup(elements)
    n_spin = int(round(spin / h))
    out = np.zeros((n_spin, 5))
    y = spin_stats(sysm.model, sysm.data, sysm.par, sysm.y0.copy(), h, 0, n_spin, out)
    s2 = sysm.copy()
    k, y_ref, st = s2.stepper(s2.model, s2.data, sysm.y0.copy(), 0.0, h, 0, n_spin)
    return float(np.abs(y - y_ref).max() / np.abs(y_ref).max())


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--elements", type=int, nargs="*", default=[40, 160])
    ap.add_argument("--spin", type=float, default=0.05)
    ap.add_argument("--reps", type=int, nargs="*", default=None, help="repetitions per element count")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--check", action="store_true")
    ap.add_argument("--json")
    a = ap.parse_args()
    import json
    import os
    allres = []
    for i, n in enumerate(a.elements):
        if a.check:
            print(f"{n} elements: staged copy vs moreau_step after {a.spin} s: {check(n, a.spin):.3e}")
            continue
        reps = a.reps[i] if a.reps else max(20, int(400 * (40 / n) ** 2))
        r = profile(n, a.spin, reps, a.rounds)
        r["load"] = os.getloadavg()
        allres.append(r)
        print(json.dumps({k: v for k, v in r.items() if k != "stages_us"}))
        tot = r["staged_full_us"]
        for k, v in r["stages_us"].items():
            print(f"  {k:36s} {v:9.1f} us  {100 * v / tot:5.1f} %")
        print(f"  {'sum (staged copy)':36s} {tot:9.1f} us;  engine moreau_step {r['engine_step_us']:.1f} us")
    if a.json:
        Path(a.json).write_text(json.dumps(allres, indent=1))


if __name__ == "__main__":
    main()
