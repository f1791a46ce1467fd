"""Every constant of the engine, named once.

Numbers that are part of the physical model live in the drive file (:mod:`beltdrive.model`);
these are the numerical settings of the algorithms, the codes shared by the compiled
functions and their Python callers, and the slots of the counters.
"""

from __future__ import annotations

from enum import IntEnum

import numpy as np

#: options of every compiled function (compiled once per machine, cached next to the sources)
JIT = dict(cache=True, nogil=True)


class Status(IntEnum):
    """Outcome of an evaluation, a step or a run (the one status enumeration of the engine)."""

    OK = 0
    #: not even Lemke's algorithm (three covering vectors, the regularised LCP) solved the contact LCP
    LCP_FAILED = 1
    #: the state is no longer finite
    DIVERGED = 2
    #: stopped by the user (Ctrl-C) or a signal (SIGTERM)
    INTERRUPTED = 3
    #: a penetration deeper than ``solver.max_penetration_m`` (checked at the samples, in Python)
    PENETRATION = 4
    #: the belt's energy grew beyond ``solver.max_energy_growth`` (checked at the samples, in Python)
    ENERGY_GROWTH = 5


#: integer codes of :class:`Status` inside compiled code
STATUS_OK = int(Status.OK)
STATUS_LCP_FAILED = int(Status.LCP_FAILED)
STATUS_DIVERGED = int(Status.DIVERGED)

# --------------------------------------------------------------------------- pulley drives
KIND_FREE, KIND_TORQUE, KIND_SPEED, KIND_SPEED_TORQUE = 0, 1, 2, 3
DRIVE_KINDS = {"free": KIND_FREE, "torque": KIND_TORQUE, "speed": KIND_SPEED, "speed_torque": KIND_SPEED_TORQUE}

# --------------------------------------------------------------------------- body types (engine/bodies.py)
#: a pulley on a revolute joint to ground (one coordinate: its angle)
BODY_PULLEY = 0
#: a pulley on a tensioner arm pivoting about a fixed point (two coordinates: the pulley's angle,
#: the arm's angle)
BODY_ARM = 1
#: the dry friction torque of a tensioner arm is regularised, T_f tanh(theta_dot / w_eps), with
#: w_eps the larger of this speed [rad/s] and the speed below which the explicit step would be
#: unstable (4 T_f h / J_arm, see :func:`beltdrive.engine.build.arms_of`)
ARM_FRICTION_SPEED = 1e-3

# --------------------------------------------------------------------------- profiles
PROFILE_CONSTANT, PROFILE_RAMP, PROFILE_RAMP_HARMONIC, PROFILE_TABLE = 0, 1, 2, 3
#: columns of a profile term row: [type, start, value, ramp_time, amplitude, frequency, phase]
PROFILE_ROW = 7

# --------------------------------------------------------------------------- contact sets (results.nc)
SET_OPEN, SET_IMPACT, SET_SLIDING, SET_STICKING = 0, 1, 2, 3

#: a node is on a pulley when its gap is below this fraction of L^2/(2R) (the gap of a node one
#: element away from a tangent point): far above interpolation and penetration gaps
EDGE_GAP_FRACTION = 0.01
#: a contact point is closed when its gap is at most this [m], not at most 0: the belt laid on
#: the path has its nodes on a pulley's arc at gaps of +-1e-17 m (rounding), where a node point
#: of an element entering or leaving the pulley is active, and engine, oracle (and two machines)
#: would decide that tie by the last bit of the gap; 1e-12 m is far below any gap that matters
CLOSED_GAP_M = 1e-12
#: a member of I_H is sticking when |lambda_T| < mu0 lambda_N (1 - STICK_MARGIN) (else saturated)
STICK_MARGIN = 1e-9
#: velocity tolerances default to this fraction of the reference belt speed
VELOCITY_TOL_FRACTION = 1e-3

# --------------------------------------------------------------------------- LCP
#: relative acceptance tolerance of an LCP solution (signs, complementarity, residual): the
#: round-off of the pivoting grows with the condition number of A (up to ~1e8 for neighbouring
#: points of a stiff belt), so relative errors of ~1e-8 are round-off, not failures
CHECK_TOL = 1e-7
#: block principal pivoting rounds of the warm start before the local search
MAX_PIVOT_ROUNDS = 8
#: basis solves of the warm start's greedy local search
MAX_SEARCH = 40
#: block principal pivoting rounds that did not reduce the number of infeasible variables before
#: the warm start gives up pivoting (after the first, each such round exchanges one variable only)
MAX_STALLS = 2
#: Moreau-Jean's impulse LCP (issue 10): more pivoting rounds and stalls (exchanges of a single
#: variable) before the local search and Lemke's algorithm.  Its basis solves reuse the step's
#: factor (Sherman-Morrison-Woodbury), so a round costs a fraction of one dense Lemke run on the
#: formed Delassus matrix, which at 160 elements and long steps took most of the step's time;
#: raised from 40 / 12 on 2026-12-25 for fine meshes on large wraps, where Lemke's algorithm on
#: the formed matrix (size 1728 at 480 elements on a 0.2 m pulley) costs seconds per call
#: (docs/moreau_jean.md, "Pivoting")
MJ_MAX_PIVOT_ROUNDS = 200
MJ_MAX_STALLS = 60
#: Lemke's iteration limit is LEMKE_ITERATIONS_PER_ROW * (size + 1)
LEMKE_ITERATIONS_PER_ROW = 50
#: the last covering vector of Lemke's algorithm (after the regularised LCP) is d_i = 1 + frac(i *
#: LEMKE_SPREAD) (the golden ratio's conjugate: no two rows get the same entry).  The first two
#: (all ones, 1 + |b|/max|b|) keep the exact ties of a drive symmetric in its pulleys (equal rows
#: for the two wraps), on which the lexicographic ratio test, with its tolerance, can cycle until
#: the iteration limit
LEMKE_SPREAD = 0.6180339887498949
#: pivot threshold of Lemke's algorithm, relative to max(1, |A|, |d|)
LEMKE_PIVOT_TOL = 1e-12
#: ties of the lexicographic ratio test, relative to the column's largest entry
LEMKE_TIE_TOL = 1e-10
#: Cholesky pivots below this fraction of the diagonal entry count as singular
CHOL_PIVOT_TOL = 1e-13
#: the written-out LU is used up to this size, LAPACK above
SMALL_SOLVE_MAX = 12
#: cached inverses of c_FF (structured basis solve)
LCP_CACHE_SLOTS = 4
#: bit mask that clears the sign bit of a float64
ABS_MASK = np.uint64(0x7FFFFFFFFFFFFFFF)
#: diagonal regularisations of the mechanical block (its unit diagonal, in the scaled LCP) tried in
#: turn when Lemke's algorithm fails on the exact LCP (both covering vectors).  The full-stick LCP
#: of a long wrapped stretch is numerically singular (near-redundant rows: C1 cubic elements
#: constrained at two points each plus the wrap-edge points, condition ~1e16), and Lemke breaks
#: down on it.  Each is at most CHECK_TOL / 10, so a solution of the regularised LCP is a
#: solution of the exact one within CHECK_TOL; it is accepted only if it passes that check.
LCP_REGULARISATION = (1e-9, 1e-8)
#: Lemke outcomes
LEMKE_SOLVED, LEMKE_TRIVIAL, LEMKE_RAY, LEMKE_MAX_ITERATIONS, LEMKE_CHECK_FAILED = 0, 1, 2, 3, 4
LEMKE_STATUS_NAMES = ("solved", "trivial", "ray termination", "iteration limit", "check failed")

# --------------------------------------------------------------------------- RK4's gap projection
#: diagonal regularisation of the projection's Delassus matrix, relative to its largest diagonal
#: entry (engine/projection.py): bounds the multipliers of near-redundant rows, whose
#: combinations move nothing
PROJECTION_REGULARISATION = 1e-10
#: the projection runs when a point of the continuous set lies deeper than this many projection
#: depths, and then lifts every point deeper than one depth to it
PROJECTION_TRIGGER = 2.0
#: a projection that would move a closed contact point farther than this many times the largest
#: lift it asks for is not made (counted): near-redundant rows amplify what their regularisation
#: leaves
PROJECTION_MAX_MOVE = 4.0

# --------------------------------------------------------------------------- counters (Data.counters)
C_RHS, C_LCP_SOLVES, C_MAX_LCP_SIZE, C_MAX_LCP_RESIDUAL, C_MAX_PENETRATION, C_LEMKE_CALLS, C_LCP_RETRIES, \
    C_LCP_FAILURES, C_FAILED_SIZE, C_FAILED_STATUS, C_LCP_REGULARISED, C_GAP_PROJECTIONS, C_MAX_GAP_PROJECTED, \
    C_GAP_PROJECTIONS_REFUSED = range(14)
N_COUNTERS = 14
#: the counters of summary.json ("contact"), with their slots
CONTACT_COUNTERS = {"lcp_solves": C_LCP_SOLVES, "lcp_failures": C_LCP_FAILURES, "lcp_retries": C_LCP_RETRIES,
                    "lcp_regularised": C_LCP_REGULARISED, "lemke_calls": C_LEMKE_CALLS, "max_lcp_size": C_MAX_LCP_SIZE,
                    "max_lcp_residual": C_MAX_LCP_RESIDUAL, "max_penetration_m": C_MAX_PENETRATION,
                    "gap_projections": C_GAP_PROJECTIONS, "max_gap_projected_m": C_MAX_GAP_PROJECTED,
                    "gap_projections_refused": C_GAP_PROJECTIONS_REFUSED}
#: the counters that hold a maximum (floats in summary.json); the others are counts
FLOAT_COUNTERS = ("max_lcp_residual", "max_penetration_m", "max_gap_projected_m")
