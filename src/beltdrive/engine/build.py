"""Building the model from a drive file, once: geometry, element constants, the nodal mass
matrix and its factor, the contact points and their compliance, the contact law's parameters,
the profiles and the initial state.
"""

from __future__ import annotations

import numpy as np

from .. import geometry
from ..belt import build_mesh
from ..element import element_data, expand, shape, shape_dx
from ..model import Drive
from ..profiles import final_value
from .belt import skyline_cholesky, skyline_envelope
from .constants import ARM_FRICTION_SPEED, BODY_ARM, BODY_PULLEY, CHECK_TOL, DRIVE_KINDS, KIND_SPEED, VELOCITY_TOL_FRACTION
from .model import ArmModel, BeltModel, BodyModel, ContactModel, Layout, Model, PulleyModel, new_data
from .profiles import encode, profile_value
from .system import ContactPoints, System

__all__ = ["build", "belt_path_of", "natural_length_of", "contact_points", "contact_model", "model_step_of",
           "bodies_of"]


def belt_path_of(drive: Drive) -> geometry.BeltPath:
    """The belt's initial path: a ring, or the tangent path of the belt's centreline around the
    route's pulleys (at :meth:`Drive.centreline_radius_m`, back wraps on crossed tangents)."""
    if not drive.pulleys:
        ring = drive.belt.ring
        return geometry.ring_path(ring.center_m, ring.radius_m)
    from ..model import _geom_centre

    route = drive.route
    sides = [p.side for p in route]
    return geometry.belt_path([_geom_centre(p) for p in route], [drive.centreline_radius_m(p) for p in route],
                              names=[p.name for p in route], sides=sides if min(sides) < 0 else None)


def natural_length_of(drive: Drive, path: geometry.BeltPath) -> float:
    """The belt's natural length: given, or from the initial tension on the initial path."""
    b = drive.belt
    if b.natural_length_m is not None:
        return b.natural_length_m
    return geometry.natural_length_from_tension(path.length, b.youngs_modulus_Pa * b.area_m2, b.initial_tension_N)


def contact_points(points, wrap_edge_points, n_elements: int):
    """The possible contact points: element, fraction of its length, and whether the point is
    always a candidate (``contact.points``) or only on elements entering or leaving a pulley
    (``contact.wrap_edge_points``).  A material point is stored once: x = L of element j is
    x = 0 of element j+1."""
    always = sorted({x % 1.0 for x in points})
    edge = sorted({x % 1.0 for x in wrap_edge_points} - set(always))
    xis = sorted(set(always) | set(edge))
    elem, xi, is_always = [], [], []
    for j in range(n_elements):
        for x in xis:
            elem.append(j)
            xi.append(x)
            is_always.append(x in always)
    return np.array(elem, dtype=np.int64), np.array(xi, dtype=float), np.array(is_always, dtype=np.bool_)


def _pulleys(drive: Drive, g: np.ndarray) -> PulleyModel:
    ps = drive.pulleys
    ecc = np.array([p.eccentricity_m for p in ps], dtype=float).reshape(-1, 2)
    mass = np.array([p.mass_kg for p in ps], dtype=float)
    kind = np.array([DRIVE_KINDS[p.drive.kind] for p in ps], dtype=np.int64)
    st = [p.drive for p in ps]
    return PulleyModel(
        P=np.ascontiguousarray(np.array([p.center_m for p in ps], dtype=float).reshape(-1, 2)),
        ecc=np.ascontiguousarray(ecc),
        radius=np.array([drive.centreline_radius_m(p) for p in ps], dtype=float),
        mass=mass,
        J_P=np.array([p.inertia_kg_m2 for p in ps], dtype=float) + mass * np.sum(ecc**2, axis=1),
        kind=kind,
        free=np.ascontiguousarray(kind != KIND_SPEED),
        mu=np.array([p.mu_sliding * p.wedge_factor for p in ps], dtype=float),
        mu0=np.array([p.mu_static * p.wedge_factor for p in ps], dtype=float),
        g=g,
        damping=np.array([p.bearing_damping_N_m_s for p in ps], dtype=float),
        st_a=np.array([d.torque_Nm or 0.0 for d in st], dtype=float),
        st_b=np.array([d.torque_per_speed_N_m_s or 0.0 for d in st], dtype=float),
        st_table=np.array([d.table_speed_rad_s is not None for d in st], dtype=np.bool_),
        side=np.array([p.side for p in ps], dtype=np.int64),
    )


def _profiles(drive: Drive):
    """Each pulley's profile; a speed-dependent torque table as a profile over the speed."""
    from ..model import Table

    out = []
    for p in drive.pulleys:
        d = p.drive
        if d.kind == "speed_torque" and d.table_speed_rad_s is not None:
            out.append(Table(type="table", time_s=list(d.table_speed_rad_s), value=list(d.table_torque_Nm)))
        else:
            out.append(d.profile)
    return encode(out)


def bodies_of(pul: PulleyModel, arm_of=None) -> BodyModel:
    """The bodies of a drive and their coordinates, one body per pulley in the order of the
    pulleys: a pulley body (one coordinate, its angle; free unless speed-driven), or, where
    ``arm_of[k] >= 0`` (the index of its tensioner arm), an arm body (the pulley's angle, then the
    arm angle, which is free)."""
    npul = pul.P.shape[0]
    arm = np.full(npul, -1, dtype=np.int64) if arm_of is None else np.asarray(arm_of, dtype=np.int64)
    ndof = np.where(arm >= 0, 2, 1).astype(np.int64)
    nd = int(ndof.max()) if npul else 1
    free = np.zeros((npul, nd), dtype=np.bool_)
    free[:, 0] = pul.free
    if nd > 1:
        free[arm >= 0, 1] = True
    dof0 = np.concatenate([[0], np.cumsum(ndof)[:-1]]).astype(np.int64) if npul else np.zeros(0, dtype=np.int64)
    return BodyModel(kind=np.where(arm >= 0, BODY_ARM, BODY_PULLEY).astype(np.int64), dof0=dof0, ndof=ndof,
                     free=free, wheel=np.arange(npul, dtype=np.int64), wheel_body=np.arange(npul, dtype=np.int64),
                     arm=arm)


def arms_of(drive: Drive, step_s: float) -> ArmModel:
    """The tensioner arms of ``drive`` (in the order of their pulleys).  The dry friction is
    regularised with w_eps = max(ARM_FRICTION_SPEED, 4 T_f h / J): the friction's rate
    T_f / w_eps then stays below J / (4 h), inside RK4's stability region at the step h."""
    ps = [p for p in drive.pulleys if p.tensioner is not None]
    rows = []
    for p in ps:
        t = p.tensioner
        L = float(np.hypot(p.center_m[0] - t.pivot_m[0], p.center_m[1] - t.pivot_m[1]))
        J = t.arm_inertia_kg_m2 + p.mass_kg * L * L
        rows.append((t.pivot_m, L, J, t.spring_stiffness_N_m_rad, t.preload_Nm, p.arm_angle_nominal_rad,
                     t.damping_N_m_s, t.friction_torque_Nm,
                     max(ARM_FRICTION_SPEED, 4.0 * t.friction_torque_Nm * step_s / J)))
    col = lambda i: np.array([r[i] for r in rows], dtype=float)
    return ArmModel(pivot=np.array([r[0] for r in rows], dtype=float).reshape(-1, 2), L=col(1), J=col(2),
                    k=col(3), preload=col(4), theta_n=col(5), c=col(6), Tf=col(7), w_eps=col(8))


def _velocity_tolerances(drive: Drive, path, natural_length: float, pul: PulleyModel) -> tuple[float, float]:
    """Normal and tangential velocity tolerances of the sets of Eq. (28) [m/s].

    Default: ``VELOCITY_TOL_FRACTION`` of the reference belt speed (the largest final surface
    speed of a speed-driven pulley, the initial belt speed, at least 1 m/s); the tangential one
    at least the relative velocity the friction cone changes in one model step,
    ``mu0 p h / (rho A)``, with the contact pressure p = 2 T0 / R_min of a belt at twice its rest
    tension T0."""
    cfg = drive.contact
    b = drive.belt
    v = [abs(final_value(p.drive.profile)) * p.radius_m for p in drive.pulleys if p.drive.kind == "speed"]
    v.append(abs(b.initial_speed_m_s))
    v_ref = max(max(v), 1.0)
    lam = path.length / natural_length
    T0 = max(geometry.tension_from_stretch(b.youngs_modulus_Pa * b.area_m2, lam), 0.0)
    p = 2.0 * T0 / float(np.min(pul.radius))
    cone = float(np.max(pul.mu0)) * p * model_step_of(drive) / (b.density_kg_m3 * b.area_m2)
    tol_N = cfg.normal_velocity_tol_m_s or VELOCITY_TOL_FRACTION * v_ref
    tol_T = cfg.tangential_velocity_tol_m_s or max(VELOCITY_TOL_FRACTION * v_ref, cone)
    return tol_N, tol_T


def model_step_of(drive: Drive) -> float:
    """The step the contact model's step-scaled parameters refer to (the default tangential
    tolerance and the relaxation time): ``contact.model_step_s``, else ``solver.step_s``."""
    return drive.contact.model_step_s if drive.contact.model_step_s is not None else drive.solver.step_s


def contact_model(drive: Drive, mesh, path, pul: PulleyModel, enabled: bool = True):
    """The contact model (points, compliance, contact law) of ``drive``'s belt against the pulleys
    ``pul``, and its points for the output (all empty when not ``enabled``)."""
    cfg = drive.contact
    el = mesh.element
    n = mesh.n_elements
    elem, xi, always = contact_points(cfg.points, cfg.wrap_edge_points, n)
    if not enabled:
        elem, xi, always = elem[:0], xi[:0], always[:0]
    S4 = np.ascontiguousarray(shape(xi, el.L)).reshape(-1, 4)
    points = ContactPoints(elem=elem, xi=xi, X=(elem + xi) * el.L, S4=S4, dS4=shape_dx(xi, el.L).reshape(-1, 4))
    if not enabled:
        return ContactModel(enabled=False, elem=elem, S4=S4, always=always, first_pt=always, L=float(el.L),
                            cc=np.zeros((0, 0)), Kp=0.0, Cp=0.0, tol_N=0.0, tol_T=0.0, inv_tau=0.0,
                            check_tol=CHECK_TOL, warm=True, structured=True, coincident=True, proj_depth=0.0), points
    # The compliance of the material points, S(x_i) Mbar^-1 S(x_j)^T = c_ij I_2 (the element mass
    # matrix does not couple x and y), made exactly symmetric.
    Tb = mesh.T.reshape(n, 8, -1)
    Pf = np.einsum("pij,pjq->piq", expand(S4), Tb[elem]).reshape(2 * len(elem), -1)
    C = (Pf @ mesh.solve_mass(Pf.T)).reshape(len(elem), 2, len(elem), 2)
    cc = np.ascontiguousarray(C[:, 0, :, 0])
    cc = np.ascontiguousarray(0.5 * (cc + cc.T))
    tol_N, tol_T = _velocity_tolerances(drive, path, mesh.natural_length, pul)
    k = cfg.velocity_relaxation_steps
    inv_tau = 1.0 / (k * model_step_of(drive)) if k > 0 else 0.0
    return ContactModel(enabled=True, elem=elem, S4=S4, always=always, first_pt=np.ascontiguousarray(xi == 0.0),
                        L=float(el.L), cc=cc, Kp=float(cfg.penalty_stiffness_N_m), Cp=float(cfg.penalty_damping_N_s_m),
                        tol_N=float(tol_N), tol_T=float(tol_T), inv_tau=float(inv_tau), check_tol=CHECK_TOL,
                        warm=cfg.lcp_solver == "warm", structured=True,
                        coincident=cfg.tangential_reference == "coincident",
                        proj_depth=float(drive.solver.gap_projection_m or 0.0)), points


def build(drive: Drive) -> System:
    """Compile ``drive`` into a :class:`~beltdrive.engine.system.System` (model, fresh data,
    initial state).

    Raises
    ------
    geometry.GeometryError
        When the belt cannot be wrapped around the pulleys.
    """
    b = drive.belt
    rest = None
    if any(p.tensioner is not None for p in drive.pulleys):
        # the static equilibrium of belt and arm at rest (computed): the path at the arm angle
        # where the spring balances the belt's uniform tension, and the natural length
        from ..layout_steady import rest_state

        rest = rest_state(drive)
        path = rest.path
        L0 = rest.natural_length_m
    else:
        path = belt_path_of(drive)
        L0 = natural_length_of(drive, path)
    n = b.elements
    el = element_data(L0 / n, b.density_kg_m3, b.youngs_modulus_Pa, b.damping_Pa_s, b.area_m2, b.inertia_m4,
                      reduced_axial=b.reduced_axial_integration)
    mesh = build_mesh(el, n, closed=True, reduction="nodal")
    g = np.array(drive.gravity_m_s2, dtype=float)
    # M = M_s (x) I_2 over the (even, odd) nodal dofs: one scalar envelope Cholesky factor.
    Ms = mesh.mbar[0::2, 0::2]
    Ms = np.ascontiguousarray(0.5 * (Ms + Ms.T))
    first = skyline_envelope(Ms, 0.0)
    Ls = skyline_cholesky(Ms, first)
    conn = np.ascontiguousarray(mesh.conn, dtype=np.int64)
    belt = BeltModel(conn=conn, dsdx=np.ascontiguousarray(el.axial_dsdx, dtype=float),
                     wL=np.ascontiguousarray(el.axial_wL, dtype=float), EA=float(el.EA), etaA=float(el.etaA),
                     Kb=np.ascontiguousarray(el.bending, dtype=float),
                     grav=np.ascontiguousarray(np.tile(el.gravity_force(g), (n, 1))), Ls=Ls, first=first,
                     cT=float(b.transverse_damping_N_s_m2),
                     Sg=np.ascontiguousarray(shape(el.axial_xi, el.L), dtype=float))
    pul = _pulleys(drive, g)
    npul = len(drive.pulleys)
    contact, points = contact_model(drive, mesh, path, pul, enabled=bool(drive.contact.enabled and npul > 0))
    profiles = _profiles(drive)
    arm_of = np.cumsum([p.tensioner is not None for p in drive.pulleys]) - 1
    arm_of = np.where([p.tensioner is not None for p in drive.pulleys], arm_of, -1) if npul else arm_of
    bodies = bodies_of(pul, arm_of)
    arms = arms_of(drive, drive.solver.step_s)
    layout = Layout(nq=mesh.nq, nb=int(bodies.ndof.sum()))
    model = Model(layout=layout, belt=belt, pulleys=pul, bodies=bodies, arms=arms, contact=contact,
                  profiles=profiles)
    # initial state: the belt laid on its path, the pulleys at their initial angles and speeds, a
    # tensioner arm at rest at its equilibrium angle
    nodes, nodes_dot = geometry.place_belt(path, n, L0, speed=b.initial_speed_m_s)
    theta0 = np.array([p.initial_angle_rad for p in drive.pulleys], dtype=float)
    omega0 = np.array([profile_value(profiles, k, 0.0)[0] if pul.kind[k] == KIND_SPEED else 0.0
                       for k in range(npul)])
    qb0, ub0 = [], []
    for k in range(npul):
        qb0.append(theta0[k])
        ub0.append(omega0[k])
        if arm_of[k] >= 0:
            qb0.append(rest.arm_angle_rad)
            ub0.append(0.0)
    y0 = np.concatenate([nodes.ravel(), nodes_dot.ravel(), np.array(qb0, dtype=float), np.array(ub0, dtype=float)])
    index = {p.name: k for k, p in enumerate(drive.pulleys)}
    return System(drive=drive, model=model, data=new_data(points.n), y0=y0, element=el, mesh=mesh, path=path,
                  route=[index[p.name] for p in drive.route], names=[p.name for p in drive.pulleys],
                  theta0=theta0, points=points)
