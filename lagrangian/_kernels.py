"""Numba kernels of the Lagrangian moving-mesh scheme, HSN89 Eqs. (6)-(13), each with a numpy twin.

The mesh: ``n`` cells between ``n + 1`` boundaries ``xi[0] < ... < xi[n]`` (rear to front). Each cell
keeps its mass ``mass[i]`` (Eq. 6); its thickness is ``h[i] = mass[i] / (xi[i+1] - xi[i])`` (Eq. 10).
Boundary velocities ``u[j]`` live half a step behind/ahead of the positions (Eq. 9).

Effects are composed the way the core hands them out: each optional term is an argument, a tuple of its
constants followed by a flag, :data:`ON` (the effect is present) or :data:`OFF` (absent: the constants are
0 and not read; :func:`term` builds both). Every argument has one numba type whatever the scene, so each
kernel compiles once (and is cached on disk, ``cache=True``) for every combination of effects; a kernel
tests the flag (a branch, ``if _on(term)``) and an effect that is off is not evaluated. (Until session 10
a term was ``None`` where absent and numba compiled every kernel again for each combination of ``None``
and tuples: 77 signatures in the unit and verification tests alone.) The numpy twins take the same
arguments (or ``None`` for an absent term) and read them through :func:`plain_term`. A tuple without its
flag is not a term argument: the twins refuse it, the kernels would read its last constant as the flag.

Term arguments (built by :func:`lagrangian.moving_mesh.build_terms`; ``on`` the flag):

``pressure``  ``(eps, k_act, k_pass, form, kf, on)``  Eq. (3) pressure gradient, K from Eq. (13);
                                                     ``form`` :data:`PRESSURE_PAPER` or
                                                     :data:`PRESSURE_ENERGY`, ``kf`` :data:`K_NODE`,
                                                     :data:`K_DUAL` or :data:`K_DUAL_UPDATE` (below)
``coulomb``   ``(mu, ff, on)``                       constant tan delta; ``ff`` the friction form
                                                     :data:`FRICTION_NODE`, :data:`FRICTION_DUAL`,
                                                     :data:`FRICTION_PARTLY_HELD`,
                                                     :data:`FRICTION_RELEASED` or :data:`FRICTION_SWEPT`
``variable``  ``(mu_f, mu_r, ff, on)``               Eq. (20) over the current pile; ``ff`` as above
``curvature`` ``(s, lam_kappa_segments, cum)``       curvature load lambda kappa u^2, lambda kappa
                                                     averaged over each boundary's dual cell
                                                     (``cum`` = its integral at the break points);
                                                     read-only float arrays, all three empty where
                                                     the load is off (:func:`curvature_term`)
``drag``      ``(c_over_eps, h_min, form, on)``      Eq. (1) drag (c/eps) u^2/h; ``form`` the thickness
                                                     read at a boundary, :data:`DRAG_CENTRED`,
                                                     :data:`DRAG_UPWIND` or :data:`DRAG_LIMITED`
                                                     (:func:`drag_thickness_np`)
``visc``      ``(mu, form, on)``                     artificial viscosity, explicit
``implicit``  ``(mu, form, on)``                     artificial viscosity, implicit (tridiagonal)
``shock``     ``(c_q, on)``                          quadratic (von Neumann-Richtmyer) viscosity in
                                                     compression, explicit in either viscosity mode
``wall``      ``(top, on)``                          a wall at the bed's top, xi = top (the Eulerian
                                                     grid's wall): :func:`wall_hold` and :func:`wall_clip`
                                                     (:func:`advance`); off, the rear margin runs on
                                                     along the bed's straight continuation

``form`` is :data:`PAPER` (0.0: the paper's acceleration mu d2u/dxi2 at the interior boundaries) or
:data:`DISSIPATIVE` (1.0: the divergence of the cell stresses sigma_i = mu h_i (u_{i+1} - u_i) / dl_i
over the lumped nodal masses of :func:`nodal_masses_np`, none in the two margin cells) or :data:`DISSIPATIVE_H2` (2.0: the same
with sigma_i = mu h_i^2 (u_{i+1} - u_i) / dl_i in every cell); see :mod:`lagrangian.moving_mesh` for the
derivation.

The pressure ``form`` (fourth entry of ``pressure``; the margins are the same in both) is
:data:`PRESSURE_PAPER` (0.0: Eq. (11)'s difference ``(h_j - h_{j-1}) / ((xi_{j+1} - xi_{j-1}) / 2)`` at the
interior boundaries) or :data:`PRESSURE_ENERGY` (1.0: the dual-cell integral of ``-beta h h_xi`` over the
lumped mass, ``-K beta(xi_j) (h_j^2 - h_{j-1}^2) / (2 M_j)``, which is ``-dP/dxi_j / M_j`` of the pressure
energy ``P = sum beta m_i h_i / 2`` where beta is constant: ``pressure_form="energy"`` of
:func:`lagrangian.solve`, stress_findings.md F32; see :mod:`lagrangian.moving_mesh`, Pressure force). In
both forms a boundary at rest (``u_j == 0``) takes Eq. (11)'s difference: the static balance.

K at the interior boundaries (fifth entry of ``pressure``) is :data:`K_NODE` (0.0: Eq. (13) at the
boundary, by the sign of ``u_{j+1} - u_{j-1}``) or :data:`K_DUAL` (1.0: each cell's K by the sign of its own
strain ``u_{i+1} - u_i``, averaged over the boundary's dual cell with the weights of its lumped mass,
where the boundary flows through its dual cell, ``u_j^2 > (xi_{j+1} - xi_{j-1}) mu cos zeta_j``, and the
node K elsewhere; ``k_form="dual"`` of :func:`lagrangian.solve`, stress_findings.md F34) or
:data:`K_DUAL_UPDATE` (2.0: the same mean where the boundary is faster than the friction at rest removes in
one update, ``|u_j| > dt_prev mu cos zeta_j``, and the node K elsewhere; ``k_form="dual_update"``,
stress_findings.md F35) or :data:`K_DUAL_SMOOTH` (3.0: ``K_DUAL_UPDATE`` with each cell's K by the sign of its
strain rate smoothed 1 / 2 / 1 over the cell and its two neighbours, :func:`smoothed_strain_rates_np`;
``k_form="dual_smooth"``, an option, stress_findings.md F34 session-13 addendum) or :data:`K_DUAL_STOP` (4.0:
``K_DUAL_UPDATE``, and at a boundary whose dual cell stops, j - 1, j and j + 1 each ``FLOWED`` and within
``|u| <= dt_prev mu cos zeta_j``, K set-valued in [K_act, K_pass] like static friction,
:func:`_stopping_among_stopping`;
``k_form="dual_stop"``, an option, stress_findings.md F35 session-15 addendum).
The margins take the margin cell's K in all five.

The friction form (last entry of ``coulomb`` / ``variable``) is :data:`FRICTION_NODE` (0.0: Coulomb's
friction at the boundary, ``-R sgn(u_j)``, with the stopping rule: the boundary's dual cell moves as one)
or :data:`FRICTION_DUAL` (1.0: where u changes sign inside the dual cell of an interior boundary, the
mass-weighted mean of the kinetic friction over the dual cell, u linear in each interior cell, half-cells
whose other boundary is slower than ``dt_prev R`` read with the boundary; elsewhere the same as
``FRICTION_NODE``: :func:`dual_friction_sign_np`, ``friction_form="dual"`` of :func:`lagrangian.solve`,
stress_findings.md F34 session-9 addendum). :func:`node_forces` takes the previous step ``dt_prev`` for
that bound (0 reads every half-cell; :func:`advance` passes its own; no default in the kernel: an omitted
argument is another signature, another compile; the twin's default is 0). :data:`FRICTION_PARTLY_HELD` (2.0,
``friction_form="partly_held"``, an option, stress_findings.md F36 session-11 addendum) is ``FRICTION_DUAL``
and, at a release edge (:func:`release_edge_np`: an interior boundary 2 <= j <= n-2 with one neighbour at
rest, the other moving away from it, j at rest or moving with it) where the held half of the dual cell is in
static balance, the forces of the moving half alone over M_j: its gravity, its kinetic friction ``w_m R`` (as
``r``), the pressure between the held cell's face thickness (:func:`face_thickness_np`) and the moving cell's
centre, the viscous and shock terms; taken only where that drives j away from the held cell beyond ``w_m R``
(see :mod:`lagrangian.moving_mesh`, The partly held dual cell). :data:`FRICTION_RELEASED` (3.0,
``friction_form="released"``, the dissipative default since session 13, F36 session-13 addendum) is
``FRICTION_PARTLY_HELD`` at the release edges where the held region shrinks only (:func:`_released_from_held`,
the RELEASED bits of ``moved`` that :func:`advance` keeps with :func:`update_release_flags`).
:data:`FRICTION_SWEPT` (4.0, ``friction_form="swept"``, the dissipative default since session 14, F34 session-14
addendum) is ``FRICTION_RELEASED`` and, at an interior boundary driven beyond its friction (``|a0| > R``, a0 the
drive before the friction) that reverses within the update, where the update sweeps the velocity span of its
interior half-cells, the mean of sgn(u) over the dual cell and over the update, ``-R s`` in the drive and no
stopping rule (:func:`swept_friction_sign_np`; the update's length read as ``dt_prev``).

The ``shock`` term (``shock_viscosity`` of :func:`lagrangian.solve`, stress_findings.md F34) is a pressure
``q_i = c_q h_i min(u_{i+1} - u_i, 0)^2`` in every cell (the margin cells too), 0 where a cell extends;
boundary j gets ``-(q_j - q_{j-1}) / M_j`` over its lumped mass (:func:`shock_accel_np`). The forces
telescope (momentum), their power ``sum_i q_i (u_{i+1} - u_i)`` is <= 0, and where u is smooth q is
O(dl^2) (the jump over one cell squared): see :mod:`lagrangian.moving_mesh`, Shock viscosity.

Exactly one of ``coulomb`` / ``variable`` is on; at most one of ``visc`` / ``implicit``.

The twins (suffix ``_np``) compute the same thing with numpy arrays and the core's laws vectorized;
``tests/unit/test_lagrangian_kernels.py`` holds each pair equal.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from scipy.linalg import solve_banded

from savage_hutter import physics

__all__ = [
    "ON", "OFF", "TERM_CONSTANTS", "term", "plain_term", "curvature_term", "plain_curvature",
    "PAPER", "DISSIPATIVE", "DISSIPATIVE_H2", "PRESSURE_PAPER", "PRESSURE_ENERGY", "K_NODE", "K_DUAL", "K_DUAL_UPDATE",
    "K_DUAL_SMOOTH", "K_DUAL_STOP", "smoothed_strain_rates_np",
    "DRAG_CENTRED", "DRAG_UPWIND", "DRAG_LIMITED", "DRAG_THETA_SCALE", "drag_thickness_np",
    "FRICTION_NODE", "FRICTION_DUAL", "FRICTION_PARTLY_HELD", "FRICTION_RELEASED", "FRICTION_SWEPT",
    "NO_SIGN_CHANGE", "swept_friction_sign_np",
    "dual_friction_sign_np", "release_edge_np", "face_thickness_np", "MOVE_BITS", "RELEASED_BEHIND", "RELEASED_AHEAD",
    "update_release_flags", "update_release_flags_np", "released_from_held_np",
    "nodal_masses_np",
    "viscous_accel_np", "shock_pressures_np", "shock_accel_np",
    "REACHED", "AT_REST", "CHUNK", "TANGLED", "NONFINITE", "INVISCID", "MOVED", "FLOWED", "ENDGAME_UPDATES",
    "ENDGAME_DROP",
    "node_forces", "viscous_solve", "kick", "bound_margins", "stable_dt", "wall_hold", "wall_clip", "drift", "advance",
    "lam_kappa_np", "lam_kappa_cumulative", "lam_kappa_dual_np", "node_forces_np", "viscous_solve_np", "kick_np",
    "bound_margins_np", "stable_dt_np", "wall_hold_np", "wall_clip_np", "drift_np",
    "advance_np",
]

# the core's pointwise laws, compiled (not rewritten)
_coulomb_update = njit(cache=True, inline="always")(physics.coulomb_update)
_basal_resistance = njit(cache=True, inline="always")(physics.basal_resistance)
_select_k = njit(cache=True, inline="always")(physics.select_k)
_drag_resistance = njit(cache=True, inline="always")(physics.drag_resistance)
_variable_mu = njit(cache=True, inline="always")(physics.variable_mu)

# viscosity forms (second entry of the ``visc`` / ``implicit`` tuples)
PAPER = 0.0
DISSIPATIVE = 1.0
DISSIPATIVE_H2 = 2.0

# pressure forms (fourth entry of the ``pressure`` tuple)
PRESSURE_PAPER = 0.0
PRESSURE_ENERGY = 1.0

# K at the interior boundaries (fifth entry of the ``pressure`` tuple)
K_NODE = 0.0
K_DUAL = 1.0
K_DUAL_UPDATE = 2.0
K_DUAL_SMOOTH = 3.0
K_DUAL_STOP = 4.0

# friction forms (last entry of the ``coulomb`` / ``variable`` tuples)
FRICTION_NODE = 0.0
FRICTION_DUAL = 1.0
FRICTION_PARTLY_HELD = 2.0
FRICTION_RELEASED = 3.0
FRICTION_SWEPT = 4.0
# drag forms (third entry of the ``drag`` tuple): the thickness h of (c/eps) u^2 / h at an interior boundary
DRAG_CENTRED = 0.0
DRAG_UPWIND = 1.0
DRAG_LIMITED = 2.0
#: the limited drag's scale of theta (:func:`drag_thickness_np`): centred for theta >= 1 / DRAG_THETA_SCALE
DRAG_THETA_SCALE = 4.0
#: :func:`dual_friction_sign_np`'s value where u does not change sign inside the dual cell (Coulomb's rule)
NO_SIGN_CHANGE = 2.0

# status codes returned by :func:`advance`
REACHED = 0     # t reached t_target exactly
AT_REST = 1     # every boundary at rest, confirmed by the next step
CHUNK = 2       # max_steps taken (return to the caller for progress and the step limit)
TANGLED = 3     # a cell length fell to 0 (boundaries crossed) or its thickness passed h_cap
NONFINITE = 4   # a velocity or the step became non-finite
INVISCID = 5    # the end game dropped the artificial viscosity: the caller goes on without it (visc, implicit off)

# indices into the float and int state arrays of :func:`advance`
(F_T, F_DT_PREV, F_DT_MIN, F_DT_MAX, F_DT_SUM, F_T_REST, F_U_RESIDUAL, F_U_CREEP, F_ENDGAME, F_ENDGAME_NEXT,
 F_ENDGAME_SLIP, F_INVISCID, F_SLIP_T0) = range(13)
#: size of the float state of :func:`advance`
N_FSTATE = 13
#: ``moved`` codes: 0 never moved, MOVED moved, FLOWED once faster than friction stops in one update
MOVED = 1
FLOWED = 2
#: the bits of ``moved`` above MOVED | FLOWED (``friction_form="released"`` and ``"swept"`` only): the boundary's neighbour
#: behind (RELEASED_BEHIND) / ahead (RELEASED_AHEAD) is at rest, and the held region there is not growing towards
#: the boundary: it left rest beside it, the neighbour came to rest moving away from it, or it speeds up away
#: from the neighbour (:func:`update_release_flags`)
MOVE_BITS = 3
RELEASED_BEHIND = 4
RELEASED_AHEAD = 8
#: the end game stops a creep at the ENDGAME_UPDATES-th update that finds it (see :func:`advance`)
ENDGAME_UPDATES = 100
#: after a static test that fails, the end game tests again ENDGAME_RETRY steps later at the earliest
ENDGAME_RETRY = 16
#: with K constant, the ENDGAME_DROP-th consecutive static test that fails in a creep drops the artificial
#: viscosity (status INVISCID), once that creep has lasted ENDGAME_DROP_TIME (dimensionless time) as well
ENDGAME_DROP = 100
ENDGAME_DROP_TIME = 10.0
I_STEPS, I_PENDING, I_WHERE = range(3)


# ---------------------------------------------------------------------------------------------------
# the term arguments: one type for each, whether its effect is on or off (see the module docstring)
#: the last entry of a term tuple: its effect is on (ON) or off (OFF: its constants are 0 and not read)
ON = 1.0
OFF = 0.0
#: the number of constants of each term tuple (the flag not counted)
TERM_CONSTANTS = {"pressure": 5, "coulomb": 2, "variable": 3, "drag": 3, "visc": 2, "implicit": 2, "shock": 1,
                  "wall": 1}


def term(name, constants=None):
    """The kernel argument of term ``name``: ``(*constants, ON)`` (floats), or ``(0.0, ..., OFF)`` where
    ``constants`` is None (the effect is absent)."""
    k = TERM_CONSTANTS[name]
    if constants is None:
        return (0.0,) * k + (OFF,)
    if len(constants) != k:
        raise ValueError(f"the {name} term takes {k} constants, got {len(constants)}")
    return tuple(float(c) for c in constants) + (ON,)


def plain_term(t, name):
    """The constants of a term argument of :func:`term` (the numpy twins' form): None where it is None or
    off, else the tuple without its flag."""
    if t is None:
        return None
    k = TERM_CONSTANTS[name]
    if len(t) != k + 1:
        raise ValueError(f"the {name} term argument has {k + 1} entries (constants and flag), got {len(t)}")
    return None if t[k] == OFF else tuple(t[:k])


def _frozen(a):
    a = np.ascontiguousarray(a, dtype=float)
    if a.flags.writeable:
        a = a.view()
        a.flags.writeable = False
    return a


def curvature_term(s=None, segments=None, cum=None):
    """The kernel argument ``curvature``: ``(s, segments, cum)`` as read-only contiguous float arrays, or
    three empty ones where ``s`` is None (no curvature load): one type either way."""
    if s is None:
        return (_NO_ARRAY, _NO_ARRAY, _NO_ARRAY)
    return (_frozen(s), _frozen(segments), _frozen(cum))


def plain_curvature(curvature):
    """None where ``curvature`` is None or off (empty arrays), else the tuple itself (the twins' form)."""
    if curvature is None or curvature[0].size == 0:
        return None
    return curvature


_NO_ARRAY = _frozen(np.empty(0))


@njit(cache=True, inline="always")
def _on(t):
    """Is the effect of term argument ``t`` on (its flag, the last entry)?"""
    return t[-1] != OFF


@njit(cache=True, inline="always")
def _curved(curvature):
    """Is the curvature load on (the break points non-empty)?"""
    return curvature[0].size > 0


# ---------------------------------------------------------------------------------------------------
# bed geometry
def lam_kappa_np(x, s, segments):
    """lambda kappa at ``x`` (the rule of ``Bed.lam_kappa``: the segment downstream of a break point,
    0 beyond the bed ends); the numpy twin of the segment sweep in :func:`node_forces`."""
    x = np.asarray(x, dtype=float)
    k = np.searchsorted(s, x, side="right") - 1
    inside = (k >= 0) & (k < segments.size)
    return np.where(inside, segments[np.clip(k, 0, segments.size - 1)], 0.0)


def lam_kappa_cumulative(s, segments):
    """The integral of lambda kappa from the bed's top to each break point ``s`` (piecewise linear in
    between, constant beyond the ends where lambda kappa = 0)."""
    return np.concatenate(([0.0], np.cumsum(segments * np.diff(s))))


@njit(cache=True, inline="always")
def _interp_sorted(xp, fp, x):
    """``np.interp(x, xp, fp)`` for one point (the same formula, held constant beyond the ends)."""
    m = xp.size
    if x <= xp[0]:
        return fp[0]
    if x >= xp[m - 1]:
        return fp[m - 1]
    k = np.searchsorted(xp, x, side="right") - 1
    slope = (fp[k + 1] - fp[k]) / (xp[k + 1] - xp[k])
    return slope * (x - xp[k]) + fp[k]


def lam_kappa_dual_np(xi, s, cum):
    """lambda kappa averaged over each boundary's dual cell: from the centre of the cell behind to the
    centre of the cell ahead (the margin boundaries: from the margin to the margin cell's centre)."""
    mid = 0.5 * (xi[1:] + xi[:-1])
    lo = np.concatenate((xi[:1], mid))
    hi = np.concatenate((mid, xi[-1:]))
    return (np.interp(hi, s, cum) - np.interp(lo, s, cum)) / (hi - lo)


# ---------------------------------------------------------------------------------------------------
# forces at the boundaries, Eq. (11)
@njit(cache=True, inline="always")
def _neighbours_at_rest(u, j, n):
    if j == 0:
        return u[1] == 0.0
    if j == n:
        return u[n - 1] == 0.0
    return u[j - 1] == 0.0 and u[j + 1] == 0.0


@njit(cache=True, inline="always")
def _stopping_among_stopping(u, moved, j, n, v_stop):
    """``K_DUAL_STOP``: have boundary j and its neighbours each flowed (``FLOWED``: they are stopping, not
    starting) and are they each at rest or slower than ``v_stop`` (the friction at rest's stop in one update),
    with ``v_stop > 0``?"""
    if not v_stop > 0.0:
        return False
    lo = j - 1 if j > 0 else j
    hi = j + 1 if j < n else j
    for k in range(lo, hi + 1):
        if abs(u[k]) > v_stop or (moved[k] & MOVE_BITS) != FLOWED:
            return False
    return True


@njit(cache=True, inline="always")
def _flows_through_dual_cell(xi, u, j, czj, mu, kf, dt_prev):
    """The gate of the dual K at interior boundary j: where it is closed, the cells' strains are read as the
    noise of the stopping, not a resolved deformation, and Eq. (13)'s node K is kept (the stopping phase of a
    deposit held by compression). ``K_DUAL`` (``k_form="dual"``): does the boundary move faster than the
    friction at rest (``mu cos zeta``) stops it within its dual cell, ``u_j^2 > 2 L_j mu cos zeta_j`` (L_j =
    (xi_{j+1} - xi_{j-1}) / 2)? ``K_DUAL_UPDATE`` (``k_form="dual_update"``): is it faster than that friction
    removes in one update, ``|u_j| > dt_prev mu cos zeta_j`` (the stopping rule's scale; stress_findings.md
    F35: on a coarse mesh the first closes on a whole pile still sliding at 0.3, and the node K then feeds
    an odd-even mode of u)? ``K_DUAL_SMOOTH`` has the gate of ``K_DUAL_UPDATE``. ``mu`` the friction
    coefficient at the boundary."""
    if kf == K_DUAL_UPDATE or kf == K_DUAL_SMOOTH or kf == K_DUAL_STOP:
        return abs(u[j]) > dt_prev * mu * czj
    return u[j] * u[j] > (xi[j + 1] - xi[j - 1]) * mu * czj


@njit(cache=True, inline="always")
def _smoothed_strain_rate(xi, u, i, n):
    """Cell i's strain rate ``e_i = (u_{i+1} - u_i) / dl_i`` smoothed with the weights 1 / 2 / 1 over cells i-1,
    i, i+1 (a missing neighbour, beyond a margin cell, replaced by cell i), times 4: ``e_{i-1} + 2 e_i +
    e_{i+1}``. Its sign is Eq. (13)'s for cell i with ``k_form="dual_smooth"`` (:data:`K_DUAL_SMOOTH`)."""
    e = (u[i + 1] - u[i]) / (xi[i + 1] - xi[i])
    em = (u[i] - u[i - 1]) / (xi[i] - xi[i - 1]) if i > 0 else e
    ep = (u[i + 2] - u[i + 1]) / (xi[i + 2] - xi[i + 1]) if i < n - 1 else e
    return em + 2.0 * e + ep


def smoothed_strain_rates_np(xi, u):
    """Numpy twin of :func:`_smoothed_strain_rate` for every cell."""
    e = np.diff(np.asarray(u, dtype=float)) / np.diff(xi)
    return np.concatenate(([e[0]], e[:-1])) + 2.0 * e + np.concatenate((e[1:], [e[-1]]))


@njit(cache=True, inline="always")
def _cell_conductance(xi, mass, i, mu, form):
    """c_i of cell i, so that sigma_i = c_i (u_{i+1} - u_i), 0 outside the mesh.

    ``DISSIPATIVE``: c_i = mu h_i / dl_i = mu m_i / dl_i^2, 0 in the two margin cells (where h -> 0 and the
    operator (1/h) (h u_xi)_xi is singular). ``DISSIPATIVE_H2``: c_i = mu h_i^2 / dl_i (h in units of H) in
    every cell, the operator (1/h) (mu h^2 u_xi)_xi, regular at the margins.
    """
    n = xi.size - 1
    if i < 0 or i >= n:
        return 0.0
    dl = xi[i + 1] - xi[i]
    if form == DISSIPATIVE_H2:
        return mu * mass[i] * mass[i] / (dl * dl * dl)
    if i == 0 or i == n - 1:
        return 0.0
    return mu * mass[i] / (dl * dl)


@njit(cache=True, inline="always")
def _nodal_mass(mass, j, n):
    """The lumped mass M_j of boundary j: the mass of its dual cell, from the centre of the cell behind
    to the centre of the cell ahead. An interior cell is uniform (half of its mass on each side); a margin
    cell is the wedge the margin gradient assumes (h = 0 at the margin), whose outer half holds a quarter
    of its mass: ``M_0 = m_0 / 4``, ``M_1 = 3 m_0 / 4 + m_1 / 2``, ... (see :func:`nodal_masses_np`)."""
    if j == 0:
        return 0.25 * mass[0]
    if j == n:
        return 0.25 * mass[n - 1]
    m = 0.75 * mass[0] if j == 1 else 0.5 * mass[j - 1]
    if j == n - 1:
        m += 0.75 * mass[n - 1]
    else:
        m += 0.5 * mass[j]
    return m


@njit(cache=True, inline="always")
def _dissipative_accel(xi, u, mass, j, n, mu, form):
    """The dissipative viscous acceleration at boundary j: ``(sigma_j - sigma_{j-1}) / M_j``."""
    mj = _nodal_mass(mass, j, n)
    if mj <= 0.0:
        return 0.0
    s = 0.0
    if j < n:
        s += _cell_conductance(xi, mass, j, mu, form) * (u[j + 1] - u[j])
    if j > 0:
        s -= _cell_conductance(xi, mass, j - 1, mu, form) * (u[j] - u[j - 1])
    return s / mj


def _conductances_np(xi, mass, mu, form):
    """Twin of ``_cell_conductance`` for all cells."""
    dl = np.diff(xi)
    if form == DISSIPATIVE_H2:
        return mu * mass * mass / dl ** 3
    c = mu * mass / dl ** 2
    c[0] = 0.0
    c[-1] = 0.0
    return c


def nodal_masses_np(mass):
    """Lumped nodal masses, the twin of ``_nodal_mass``: ``M_j = (m_{j-1} + m_j) / 2`` at the interior
    boundaries, a quarter of the margin cell's mass at a margin and three quarters of it at the
    boundary next to it (the margin cell a wedge, h = 0 at the margin).

    Why a quarter: the margin gradient ``-/+ 2 h / dxi`` (``node_forces``) puts the force
    ``beta h^2 / 2 = -dP/dxi_margin`` (P = beta m^2 / (2 dxi), the margin cell's pressure energy) on the
    mass m/4, so the scheme's margin closure conserves ``sum M_j u_j^2 / 2 + P`` with exactly these weights
    (with m/2 it would inject ``beta h^2 |u| / 2``: stress_findings.md F19). This is the summation-by-parts
    property of a boundary closure and its energy norm (Kreiss & Scherer 1974; Strand 1994, J. Comput.
    Phys. 110): the closure fixes the boundary weights of the norm in which the scheme is stable.
    """
    n = mass.size
    m = np.empty(n + 1)
    m[1:n] = 0.5 * mass[:-1] + 0.5 * mass[1:]
    m[1] = 0.75 * mass[0] + (0.75 if n == 2 else 0.5) * mass[1]
    m[n - 1] = (0.75 if n == 2 else 0.5) * mass[n - 2] + 0.75 * mass[n - 1]
    m[0] = 0.25 * mass[0]
    m[n] = 0.25 * mass[n - 1]
    return m


def viscous_accel_np(xi, u, mass, mu, form):
    """The viscous acceleration at every boundary (numpy): the paper's ``mu d2u/dxi2`` at the interior
    boundaries (``form = PAPER``) or the stress divergence ``(sigma_j - sigma_{j-1}) / M_j`` with
    ``sigma_i = mu h_i (u_{i+1} - u_i) / dl_i`` at all of them (``form = DISSIPATIVE``)."""
    n = xi.size - 1
    dl = np.diff(xi)
    acc = np.zeros(n + 1)
    if form != PAPER:
        sigma = _conductances_np(xi, mass, mu, form) * np.diff(u)
        flux = np.concatenate(([0.0], sigma, [0.0]))
        mj = nodal_masses_np(mass)
        acc = np.where(mj > 0.0, (flux[1:] - flux[:-1]) / np.where(mj > 0.0, mj, 1.0), 0.0)
    else:
        acc[1:n] = mu * 2.0 * ((u[2:] - u[1:n]) / dl[1:] - (u[1:n] - u[:-2]) / dl[:-1]) / (dl[:-1] + dl[1:])
    return acc


@njit(cache=True, inline="always")
def _shock_pressure(u, h, i, n, cq):
    """q_i of cell i: ``cq h_i min(u_{i+1} - u_i, 0)^2`` (0 outside the mesh and where the cell extends)."""
    if i < 0 or i >= n:
        return 0.0
    d = u[i + 1] - u[i]
    if d >= 0.0:
        return 0.0
    return cq * h[i] * d * d


@njit(cache=True, inline="always")
def _drag_weight(theta):
    """The limited drag's weight of the centred thickness: ``min(1, 2 s / (1 + s))``, van Leer's weight of
    ``s = DRAG_THETA_SCALE theta``, for theta > 0; 0 (the upstream cell) for theta <= 0 (:func:`drag_thickness_np`)."""
    if theta <= 0.0:
        return 0.0
    s = DRAG_THETA_SCALE * theta
    return min(1.0, 2.0 * s / (1.0 + s))


@njit(cache=True, inline="always")
def _drag_thickness(xi, u, h, mass, j, n, form):
    """The thickness of the drag (c/eps) u_j^2 / h at boundary j (:func:`drag_thickness_np`)."""
    if j == 0:
        return h[0]
    if j == n:
        return h[n - 1]
    hc = (mass[j - 1] + mass[j]) / (xi[j + 1] - xi[j - 1])
    if form == DRAG_CENTRED or u[j] == 0.0:
        return hc
    if u[j] > 0.0:  # the cell behind the boundary is upstream
        up = j - 1
        dn = j
        uu = j - 2
    else:
        up = j
        dn = j - 1
        uu = j + 1
    hup = h[up]
    if form == DRAG_UPWIND:
        return hup
    if uu < 0 or uu >= n:  # next to a margin: no second upstream cell, the centred reading
        return hc
    dd = h[dn] - hup
    if dd == 0.0:
        return hc
    return hup + _drag_weight((hup - h[uu]) / dd) * (hc - hup)


@njit(cache=True, inline="always")
def _shock_accel(u, h, mass, j, n, cq):
    """The shock viscosity's acceleration at boundary j: ``-(q_j - q_{j-1}) / M_j``."""
    mj = _nodal_mass(mass, j, n)
    if mj <= 0.0:
        return 0.0
    return (_shock_pressure(u, h, j - 1, n, cq) - _shock_pressure(u, h, j, n, cq)) / mj


def shock_pressures_np(u, h, cq):
    """The shock viscosity's cell pressures ``q_i = cq h_i min(u_{i+1} - u_i, 0)^2`` (numpy)."""
    d = np.minimum(np.diff(u), 0.0)
    return cq * h * d * d


def shock_accel_np(u, h, mass, cq):
    """The shock viscosity's acceleration at every boundary (numpy): ``-(q_j - q_{j-1}) / M_j`` with the
    cell pressures of :func:`shock_pressures_np`, none outside the pile (the margins feel their cell's)."""
    q = shock_pressures_np(u, h, cq)
    flux = np.concatenate(([0.0], -q, [0.0]))
    mj = nodal_masses_np(mass)
    return np.where(mj > 0.0, (flux[1:] - flux[:-1]) / np.where(mj > 0.0, mj, 1.0), 0.0)


@njit(cache=True)
def _half_cell_sign(uj, uk, v_stop):
    """The mean of sgn(u) over the half of a cell next to a boundary with velocity ``uj`` (the cell's other
    boundary ``uk``), u linear from ``uj`` at the boundary to ``m = (uj + uk) / 2`` at the cell's centre:
    ``(uj + m) / (|uj| + |m|)`` (sgn where the two agree); ``NO_SIGN_CHANGE`` where ``|uk| <= v_stop`` (the
    other boundary no faster than friction stops in one update: the half at rest, or the stopping rule's
    noise, read with the boundary)."""
    if abs(uk) <= v_stop:
        return NO_SIGN_CHANGE
    m = 0.5 * (uj + uk)
    if m == 0.0 and uj == 0.0:
        return NO_SIGN_CHANGE
    return (uj + m) / (abs(uj) + abs(m))


@njit(cache=True)
def _dual_friction_sign(u, mass, j, n, v_stop):
    """``FRICTION_DUAL`` at interior boundary j: the mean of sgn(u) over its dual cell, weighted by the
    shares of its lumped mass, where u changes sign inside the dual cell; ``NO_SIGN_CHANGE`` elsewhere.

    u is linear in each cell (its strain is uniform); the half-cells in the two margin cells move with the
    boundary (the margin cell is read as a wedge, and with its unequal weights the mean would not keep the
    friction's power <= 0). u changes sign inside the dual cell where ``u_j != 0`` and a half-cell's centre
    velocity has the other sign, or where ``u_j == 0`` and the two half-cells move in opposite directions (a
    stagnation point); a boundary at rest next to a resting half-cell, or between two half-cells moving the
    same way, keeps Coulomb's rule (static friction). A half-cell whose centre moves no faster than
    ``v_stop`` (what friction stops in one update) is read with the boundary. See :func:`dual_friction_sign_np`."""
    uj = u[j]
    gl = NO_SIGN_CHANGE
    gr = NO_SIGN_CHANGE
    if j >= 2:  # the half of cell j-1 next to j (an interior cell)
        gl = _half_cell_sign(uj, u[j - 1], v_stop)
    if j <= n - 2:  # the half of cell j next to j
        gr = _half_cell_sign(uj, u[j + 1], v_stop)
    if uj == 0.0:
        if gl == NO_SIGN_CHANGE or gr == NO_SIGN_CHANGE or gl * gr >= 0.0:
            return NO_SIGN_CHANGE
    else:
        su = 1.0 if uj > 0.0 else -1.0
        if gl == NO_SIGN_CHANGE:
            gl = su
        if gr == NO_SIGN_CHANGE:
            gr = su
        if gl == su and gr == su:
            return NO_SIGN_CHANGE
    wl = 0.75 * mass[0] if j == 1 else 0.5 * mass[j - 1]
    wr = 0.75 * mass[n - 1] if j == n - 1 else 0.5 * mass[j]
    return (wl * gl + wr * gr) / (wl + wr)


def dual_friction_sign_np(u, mass, v_stop=0.0):
    """Twin of ``_dual_friction_sign`` at every boundary (``NO_SIGN_CHANGE`` at the margins and wherever u
    does not change sign inside the dual cell).

    ``friction_form="dual"``: Coulomb's friction ``-R sgn(u)`` averaged over boundary j's dual cell (the
    centre of the cell behind to the centre of the cell ahead) with the weights of its lumped mass, u
    linear in each interior cell (from ``u_j`` at the boundary to ``m = (u_j + u_k) / 2`` at the centre: the
    half's mean sign is ``(u_j + m) / (|u_j| + |m|)``), the halves in the margin cells moving with u_j.
    Where u has one sign on the dual cell this is sgn(u_j), Coulomb's rule at the boundary (which keeps
    its stopping rule); it differs where u changes sign inside it, and the boundary then feels the mean
    kinetic friction of the material of its dual cell (``-R s_j``, no stopping rule for it): at a
    stagnation point of a spreading pile (u_j = 0 between half-cells moving apart) the friction of the two
    halves cancels instead of holding the whole dual cell at rest. Power: each interior cell i gives
    ``w (u_i g_i + u_{i+1} g_{i+1}) >= 0`` (both halves share the centre velocity m and the weight w, and
    ``|g| <= 1``, so the half moving with m outweighs the other), hence ``sum_j M_j u_j s_j >= 0``: the
    friction's power ``-sum_j M_j R_j u_j s_j`` stays <= 0 where R is the same on the two halves.

    ``v_stop`` (scalar or per boundary; :func:`node_forces` passes ``dt_prev R_j``, the velocity friction
    removes in one update): a half-cell whose other boundary moves no faster is read with the boundary (as
    where it has the boundary's sign, or at rest where u_j = 0). The mean sign's slope in u_j reaches
    ``4 / |u_k|`` (at u_j = 0), so the mean friction's ``R |ds/du_j|`` would exceed what one explicit update
    can follow (~ 2 / dtau) where ``|u_k| < dtau R``: there, as in a deposit's stopping phase, where the
    velocities are the stopping rule's noise, Coulomb's rule with its stopping is kept."""
    u = np.asarray(u, dtype=float)
    n = u.size - 1
    out = np.full(n + 1, NO_SIGN_CHANGE)
    if n < 3:
        return out
    j = np.arange(1, n)
    uj = u[1:n]
    ml = 0.5 * (u[:n - 1] + uj)
    mr = 0.5 * (uj + u[2:])
    vs = np.broadcast_to(np.asarray(v_stop, dtype=float), (n + 1,))[1:n]
    with np.errstate(divide="ignore", invalid="ignore"):
        gl = np.where((np.abs(u[:n - 1]) > vs) & (np.abs(uj) + np.abs(ml) > 0.0),
                      (uj + ml) / (np.abs(uj) + np.abs(ml)), NO_SIGN_CHANGE)
        gr = np.where((np.abs(u[2:]) > vs) & (np.abs(uj) + np.abs(mr) > 0.0),
                      (uj + mr) / (np.abs(uj) + np.abs(mr)), NO_SIGN_CHANGE)
    gl = np.where(j >= 2, gl, NO_SIGN_CHANGE)
    gr = np.where(j <= n - 2, gr, NO_SIGN_CHANGE)
    su = np.sign(uj)
    moving = uj != 0.0
    gl_m = np.where(gl == NO_SIGN_CHANGE, su, gl)
    gr_m = np.where(gr == NO_SIGN_CHANGE, su, gr)
    change_moving = moving & ~((gl_m == su) & (gr_m == su))
    change_rest = ~moving & (gl != NO_SIGN_CHANGE) & (gr != NO_SIGN_CHANGE) & (gl * gr < 0.0)
    wl = 0.5 * mass[:n - 1]
    wr = 0.5 * mass[1:]
    wl[0] = 0.75 * mass[0]
    wr[-1] = 0.75 * mass[-1]
    s = (wl * np.where(moving, gl_m, gl) + wr * np.where(moving, gr_m, gr)) / (wl + wr)
    out[1:n] = np.where(change_moving | change_rest, s, NO_SIGN_CHANGE)
    return out



@njit(cache=True, inline="always")
def _shifted_half_sign(p, q, d):
    """The mean of sgn(u) over a half-cell on which u is linear from ``p + d`` to ``q + d`` (the half-cell of
    :func:`_half_cell_sign` shifted by d): ``clip((p + q + 2 d) / |p - q|, -1, 1)``; ``sgn(p + d)`` for a point."""
    a = p + d
    b = q + d
    if a > 0.0 and b > 0.0:
        return 1.0
    if a < 0.0 and b < 0.0:
        return -1.0
    ln = abs(p - q)
    if ln == 0.0:
        return 0.0
    return min(max((a + b) / ln, -1.0), 1.0)


@njit(cache=True, inline="always")
def _shifted_half_slope(p, q, d):
    """The derivative of :func:`_shifted_half_sign` in d (``2 / |p - q|`` where the half-cell holds the sign
    change, 0 elsewhere)."""
    ln = abs(p - q)
    if ln == 0.0:
        return 0.0
    y = (p + q + 2.0 * d) / ln
    return 2.0 / ln if -1.0 < y < 1.0 else 0.0


@njit(cache=True, inline="always")
def _block_time(pl, ql, pr, qr, wl, wr, a0, rj, d_end):
    """The time the dual cell needs, moving as a block under ``a0 - rj S(d)``, to shift its velocities by
    ``d_end``: ``int_0^d_end dd / (a0 - rj S(d))``, S the mass-weighted mean sign of its two halves shifted
    by d (piecewise linear in d; exact between its break points, where a half's sign change enters or leaves
    it). ``|a0| > rj``: the integrand keeps the sign of a0."""
    bp = np.empty(6)
    m = 0
    for (p, q) in ((pl, ql), (pr, qr)):
        ln = abs(p - q)
        if ln == 0.0:
            bp[m] = -p
            m += 1
        else:
            bp[m] = 0.5 * (ln - p - q)
            bp[m + 1] = 0.5 * (-ln - p - q)
            m += 2
    lo = min(0.0, d_end)
    hi = max(0.0, d_end)
    pts = np.empty(m + 2)
    k = 0
    pts[k] = lo
    k += 1
    for i in range(m):
        if lo < bp[i] < hi:
            pts[k] = bp[i]
            k += 1
    pts[k] = hi
    k += 1
    pts = np.sort(pts[:k])
    w = wl + wr
    t = 0.0
    for i in range(k - 1):
        x0 = pts[i]
        x1 = pts[i + 1]
        if x1 <= x0:
            continue
        xm = 0.5 * (x0 + x1)
        sm = (wl * _shifted_half_sign(pl, ql, xm) + wr * _shifted_half_sign(pr, qr, xm)) / w
        sl = (wl * _shifted_half_slope(pl, ql, xm) + wr * _shifted_half_slope(pr, qr, xm)) / w
        c0 = a0 - rj * sm  # the net acceleration at xm, and its slope in d: c0 + c1 (d - xm)
        c1 = -rj * sl
        if c1 == 0.0:
            t += (x1 - x0) / c0
        else:
            t += math.log((c0 + c1 * (x1 - xm)) / (c0 + c1 * (x0 - xm))) / c1
    return t if d_end >= 0.0 else -t


#: bisection steps of :func:`_swept_friction_sign` (the bracket shrinks to 2^-SWEPT_ITERATIONS of 2 dtau R)
SWEPT_ITERATIONS = 60


@njit(cache=True)
def _swept_friction_sign(u, mass, j, n, a0, rj, dtau):
    """``FRICTION_SWEPT`` at interior boundary j, in an update of length ``dtau`` with the drive without friction
    ``a0`` and the friction ``rj``: the dual cell (``"dual"``'s halves, u linear from ``u_j`` to each half-cell's
    centre, the margin cells' halves moving with the boundary) moves as a block under the mean kinetic friction
    of its material, ``dd/dt = a0 - rj S(d)`` (S the mass-weighted mean sign of the dual cell shifted by d),
    exactly over the update (:func:`_block_time`; for a point this is ``coulomb_update_exact``): its change d
    and the mean sign over the update ``s = (a0 - d / dtau) / rj``. Returned where the drive exceeds the friction
    (``|a0| > rj``: not held), the boundary moves against the drive and reverses within the update, the update
    sweeps the velocity span of each interior half-cell (``|d| >= |u_k - u_j| / 2``) and ``|s| < 1``;
    ``NO_SIGN_CHANGE`` elsewhere (and where ``dtau == 0``)."""
    uj = u[j]
    if not (dtau > 0.0 and rj > 0.0 and abs(a0) > rj and uj * a0 < 0.0 and abs(uj) < dtau * (abs(a0) + rj)):
        return NO_SIGN_CHANGE
    pl = uj
    ql = 0.5 * (u[j - 1] + uj) if j >= 2 else uj
    pr = uj
    qr = 0.5 * (uj + u[j + 1]) if j <= n - 2 else uj
    wl = 0.75 * mass[0] if j == 1 else 0.5 * mass[j - 1]
    wr = 0.75 * mass[n - 1] if j == n - 1 else 0.5 * mass[j]
    lo = dtau * (a0 - rj)
    hi = dtau * (a0 + rj)
    for _ in range(SWEPT_ITERATIONS):  # the block's time to d grows with |d| (d of the sign of a0)
        mid = 0.5 * (lo + hi)
        if (_block_time(pl, ql, pr, qr, wl, wr, a0, rj, mid) > dtau) == (a0 > 0.0):
            hi = mid
        else:
            lo = mid
    d = 0.5 * (lo + hi)
    if not (uj * (uj + d) < 0.0):
        return NO_SIGN_CHANGE
    if (j >= 2 and abs(d) < 0.5 * abs(u[j - 1] - uj)) or (j <= n - 2 and abs(d) < 0.5 * abs(u[j + 1] - uj)):
        return NO_SIGN_CHANGE
    s = (a0 - d / dtau) / rj
    if not (-1.0 < s < 1.0):
        return NO_SIGN_CHANGE
    return s


def swept_friction_sign_np(u, mass, a0, r, dtau):
    """Twin of ``_swept_friction_sign`` at every boundary (``NO_SIGN_CHANGE`` at the margins and where it does
    not apply), with its own integration of the block's time (scipy's quad over the mean sign of the shifted
    dual cell, break points given) and the same bisection."""
    from scipy.integrate import quad
    u = np.asarray(u, dtype=float)
    n = u.size - 1
    out = np.full(n + 1, NO_SIGN_CHANGE)
    for j in range(1, n):
        uj, a, rj = u[j], a0[j], r[j]
        if not (dtau > 0.0 and rj > 0.0 and abs(a) > rj and uj * a < 0.0 and abs(uj) < dtau * (abs(a) + rj)):
            continue
        halves = [(uj, 0.5 * (u[j - 1] + uj) if j >= 2 else uj, 0.75 * mass[0] if j == 1 else 0.5 * mass[j - 1]),
                  (uj, 0.5 * (uj + u[j + 1]) if j <= n - 2 else uj, 0.75 * mass[n - 1] if j == n - 1 else 0.5 * mass[j])]
        w = sum(h[2] for h in halves)

        def sign(d):
            tot = 0.0
            for p, q, wh in halves:
                lo_, hi_ = min(p, q) + d, max(p, q) + d
                if lo_ > 0.0:
                    g = 1.0
                elif hi_ < 0.0:
                    g = -1.0
                elif hi_ == lo_:
                    g = 0.0
                else:
                    g = (max(hi_, 0.0) - max(-lo_, 0.0)) / (hi_ - lo_)  # the share above 0 less the share below
                tot += wh * g
            return tot / w

        brk = []
        for p, q, _ in halves:
            brk += [-p] if p == q else [0.5 * (abs(p - q) - p - q), 0.5 * (-abs(p - q) - p - q)]

        def block_time(d_end):
            lo_, hi_ = min(0.0, d_end), max(0.0, d_end)
            pts = [x for x in brk if lo_ < x < hi_]
            val = quad(lambda d: 1.0 / (a - rj * sign(d)), lo_, hi_, points=pts or None, epsabs=1e-14, epsrel=1e-12,
                       limit=200)[0]
            return val if d_end >= 0.0 else -val

        lo, hi = dtau * (a - rj), dtau * (a + rj)
        for _ in range(SWEPT_ITERATIONS):
            mid = 0.5 * (lo + hi)
            if (block_time(mid) > dtau) == (a > 0.0):
                hi = mid
            else:
                lo = mid
        d = 0.5 * (lo + hi)
        if not uj * (uj + d) < 0.0:
            continue
        if (j >= 2 and abs(d) < 0.5 * abs(u[j - 1] - uj)) or (j <= n - 2 and abs(d) < 0.5 * abs(u[j + 1] - uj)):
            continue
        s = (a - d / dtau) / rj
        if -1.0 < s < 1.0:
            out[j] = s
    return out


@njit(cache=True, inline="always")
def _release_edge(u, j, n):
    """``FRICTION_PARTLY_HELD``: is interior boundary j (2 <= j <= n - 2) at a release edge? -1 where its
    neighbour behind is at rest (cell j-1 held) and the one ahead moves away (``u_{j+1} > 0``), with ``u_j``
    at rest or moving with it (``u_j >= 0``); +1 for the mirror image (cell j held, ``u_{j-1} < 0``,
    ``u_j <= 0``); 0 elsewhere (:func:`release_edge_np`)."""
    if j < 2 or j > n - 2:
        return 0
    if u[j - 1] == 0.0 and u[j + 1] > 0.0 and u[j] >= 0.0:
        return -1
    if u[j + 1] == 0.0 and u[j - 1] < 0.0 and u[j] <= 0.0:
        return 1
    return 0


@njit(cache=True, inline="always")
def _face_thickness(xi, h, j, side):
    """The held cell's thickness at boundary j (its face at the release edge, ``side`` of
    :func:`_release_edge`): the held cell's h extrapolated linearly from its centre to x_j along the slope
    between its centre and its other neighbour's (the frozen wedge; not limited: :func:`face_thickness_np`)."""
    ih = j - 1 if side < 0 else j
    io = ih + side
    ci = 0.5 * (xi[ih] + xi[ih + 1])
    co = 0.5 * (xi[io] + xi[io + 1])
    return h[ih] + (h[ih] - h[io]) / (ci - co) * (xi[j] - ci)


def release_edge_np(u):
    """Twin of ``_release_edge`` at every boundary (0 at the margins and next to them)."""
    u = np.asarray(u, dtype=float)
    n = u.size - 1
    out = np.zeros(n + 1, dtype=np.int64)
    if n < 4:
        return out
    j = np.arange(2, n - 1)
    behind = (u[j - 1] == 0.0) & (u[j + 1] > 0.0) & (u[j] >= 0.0)
    ahead = (u[j + 1] == 0.0) & (u[j - 1] < 0.0) & (u[j] <= 0.0)
    out[2:n - 1] = np.where(behind, -1, np.where(ahead, 1, 0))
    return out


def face_thickness_np(xi, h, j, side):
    """Twin of ``_face_thickness`` for one boundary."""
    ih = j - 1 if side < 0 else j
    io = ih + side
    ci = 0.5 * (xi[ih] + xi[ih + 1])
    co = 0.5 * (xi[io] + xi[io + 1])
    return h[ih] + (h[ih] - h[io]) / (ci - co) * (xi[j] - ci)


@njit(cache=True, inline="always")
def _released_from_held(u, moved, j, side):
    """``FRICTION_RELEASED``: is the release edge at j (``side`` of :func:`_release_edge`) one where the held
    region shrinks? The first mover (j if it moves, else its neighbour away from the held cell) carries the
    RELEASED bit of the held side (:func:`update_release_flags`). At a stopping edge (the held region growing
    towards the mover: the held boundary came to rest moving with it, and it slows down behind it) the bit is
    clear."""
    k = j
    if u[j] == 0.0:
        k = j - side
    bit = RELEASED_BEHIND if side < 0 else RELEASED_AHEAD
    return (moved[k] & bit) != 0


@njit(cache=True)
def update_release_flags(u, unew, moved):
    """The RELEASED bits of ``moved`` over one update (old velocities ``u``, new ``unew``; in place). A boundary
    at rest after the update has none. A moving boundary k gets RELEASED_BEHIND where its neighbour behind is at
    rest after the update and either k leaves rest in it, or that neighbour came to rest in it from a velocity
    away from k (``u_{k-1} < 0``: a stagnation point, the held region not growing towards k), or k speeds up
    away from it (``unew_k > u_k > 0``); RELEASED_AHEAD is the mirror image. A bit is cleared when that neighbour
    moves. So a bit stays clear at a stopping edge (the held region growing towards k: the neighbour came to rest
    moving with k, and k slows down behind it)."""
    n = u.size - 1
    for k in range(n + 1):
        m = moved[k]
        if unew[k] == 0.0:
            m = m & MOVE_BITS
        else:
            if k > 0 and unew[k - 1] == 0.0 and (u[k] == 0.0 or u[k - 1] < 0.0 or unew[k] > u[k] > 0.0):
                m = m | RELEASED_BEHIND
            if k < n and unew[k + 1] == 0.0 and (u[k] == 0.0 or u[k + 1] > 0.0 or unew[k] < u[k] < 0.0):
                m = m | RELEASED_AHEAD
            if k > 0 and unew[k - 1] != 0.0:
                m = m & ~RELEASED_BEHIND
            if k < n and unew[k + 1] != 0.0:
                m = m & ~RELEASED_AHEAD
        moved[k] = m


def update_release_flags_np(u, unew, moved):
    """Twin of :func:`update_release_flags`; returns a new ``moved``."""
    u = np.asarray(u, dtype=float)
    unew = np.asarray(unew, dtype=float)
    m = np.array(moved, dtype=np.int8)
    rest = unew == 0.0
    behind = np.zeros(u.size, dtype=bool)
    ahead = np.zeros(u.size, dtype=bool)
    behind[1:] = rest[:-1]  # the neighbour behind at rest after the update
    ahead[:-1] = rest[1:]
    away_b = np.zeros(u.size, dtype=bool)
    away_a = np.zeros(u.size, dtype=bool)
    away_b[1:] = u[:-1] < 0.0  # it was moving away (before the update)
    away_a[:-1] = u[1:] > 0.0
    start = u == 0.0
    set_b = ~rest & behind & (start | away_b | ((unew > u) & (u > 0.0)))  # or it speeds up away from it
    set_a = ~rest & ahead & (start | away_a | ((unew < u) & (u < 0.0)))
    clr_b = np.zeros(u.size, dtype=bool)
    clr_a = np.zeros(u.size, dtype=bool)
    clr_b[1:] = ~rest[:-1]
    clr_a[:-1] = ~rest[1:]
    m = np.where(set_b, m | RELEASED_BEHIND, m)
    m = np.where(set_a, m | RELEASED_AHEAD, m)
    m = np.where(~rest & clr_b, m & ~RELEASED_BEHIND, m)
    m = np.where(~rest & clr_a, m & ~RELEASED_AHEAD, m)
    m = np.where(rest, m & MOVE_BITS, m)
    return m.astype(np.int8)


def released_from_held_np(u, moved, j, side):
    """Twin of ``_released_from_held`` for one release edge."""
    k = j if u[j] != 0.0 else j - side
    return bool(int(moved[k]) & (RELEASED_BEHIND if side < 0 else RELEASED_AHEAD))


@njit(cache=True)
def node_forces(xi, u, h, mass, moved, bed_s, bed_z, pressure, coulomb, variable, curvature, drag, visc, shock,
                a, r, cz, dt_prev):
    """Eq. (11) at every boundary: driving acceleration ``a``, resistance magnitude ``r``, and ``cz`` = cos zeta.

    ``moved[j]`` is nonzero once boundary j has moved (MOVED, or FLOWED once faster than friction
    stops in one update: :func:`advance`): at such a boundary, at rest among resting
    neighbours (du/dxi = 0 in a deposit), K is set-valued in [K_act, K_pass] like static friction and the
    value nearest to holding it is taken. The released pile at t = 0 has not moved: there Eq. (13)'s
    active state applies, as in the similarity solutions.

    ``a`` = gravity + pressure gradient (+ explicit viscosity at interior boundaries, + the shock viscosity
    ``-(q_j - q_{j-1}) / M_j`` at every boundary); ``r`` = Coulomb
    friction with the curvature load (+ drag). Velocities ``u`` at the old half step, positions at the
    new level. h = 0 at the margins: the gradient at an end boundary is one-sided, from h = 0 at the
    margin to the thickness of the margin cell at its centre, ``+/- 2 h_cell / dxi_cell``. At the
    interior boundaries Eq. (11)'s difference (``pressure[3] == PRESSURE_PAPER``) or
    ``(h_j^2 - h_{j-1}^2) / (2 M_j)`` (``PRESSURE_ENERGY``; at the margins the two are the same). K at an
    interior boundary by the sign of ``u_{j+1} - u_{j-1}`` (``pressure[4] == K_NODE``) or the mean of its two
    cells' K, each by the sign of the cell's strain, weighted by their shares of the lumped mass M_j
    (``K_DUAL``, ``K_DUAL_UPDATE``: where the boundary flows, their two gates, :func:`_flows_through_dual_cell`;
    ``K_DUAL_UPDATE`` reads ``dt_prev``).

    One compiled signature for every combination of effects: the flags of the terms are values, tested
    in the loop (``p_on`` pressure, ``v_on`` visc, ``s_on`` shock, ``c_on`` curvature, ``var_on`` variable,
    else coulomb, ``d_on`` drag).
    """
    p_on, v_on, s_on, c_on, var_on, d_on = (_on(pressure), _on(visc), _on(shock), _curved(curvature), _on(variable),
                                            _on(drag))
    n = xi.size - 1
    rear = xi[0]
    front = xi[n]
    nb = bed_s.size
    k = np.searchsorted(bed_s, rear, side="right") - 1  # bed segment of the node (-1: before the top)
    k_const = -2  # the straight segment whose sin and cos are at hand
    # the friction law: a constant tan delta (coulomb) or Eq. (20) (variable), and its form
    mu_const = 0.0
    ff = FRICTION_NODE
    if not var_on:  # exactly one of the two is on
        mu_const = coulomb[0]
        ff = coulomb[1]
    else:
        ff = variable[2]
    sz_const = cz_const = 0.0
    for j in range(n + 1):
        x = xi[j]
        while k + 1 < nb and bed_s[k + 1] <= x:  # the nodes are in order: sweep the segments
            k += 1
        # zeta(xi), piecewise linear as np.interp (held constant beyond the ends)
        key = -2
        if k < 0:
            zeta = bed_z[0]
            key = -1
        elif k >= nb - 1:
            zeta = bed_z[nb - 1]
            key = nb - 1
        elif bed_z[k + 1] == bed_z[k]:
            zeta = bed_z[k]
            key = k
        else:
            zeta = (bed_z[k + 1] - bed_z[k]) / (bed_s[k + 1] - bed_s[k]) * (x - bed_s[k]) + bed_z[k]
        if key == -2:
            czj = math.cos(zeta)
            szj = math.sin(zeta)
        else:  # a straight stretch: one sin and cos for all its nodes
            if key != k_const:
                k_const = key
                sz_const = math.sin(zeta)
                cz_const = math.cos(zeta)
            czj = cz_const
            szj = sz_const
        mu = mu_const
        if var_on:  # Eq. (20) with x0, g from the current rear and front
            mu = _variable_mu(x, rear, front, variable[0], variable[1])
        aj = szj  # Eq. (3): gravity along the bed
        kj = 0.0
        q = 0.0
        if p_on:
            if j == 0:  # rear margin: one-sided, h = 0 at xi[0], h[0] at the first centre
                grad = h[0] / (0.5 * (xi[1] - xi[0]))
                dudxi = u[1] - u[0]
            elif j == n:  # front margin: one-sided, h = 0 at xi[n]
                grad = -h[n - 1] / (0.5 * (xi[n] - xi[n - 1]))
                dudxi = u[n] - u[n - 1]
            elif pressure[3] == PRESSURE_ENERGY and u[j] != 0.0:
                # (h_j^2 - h_{j-1}^2) / 2 over the lumped mass: -dP/dxi_j / M_j. A boundary at rest takes
                # Eq. (11)'s difference (below): its static balance; it does no work either way
                grad = 0.5 * (h[j] + h[j - 1]) * (h[j] - h[j - 1]) / _nodal_mass(mass, j, n)
                dudxi = u[j + 1] - u[j - 1]
            else:  # Eq. (11): (h_i - h_{i-1}) / (xi_i - xi_{i-1}), centres by Eq. (12)
                grad = (h[j] - h[j - 1]) / (0.5 * (xi[j + 1] - xi[j - 1]))
                dudxi = u[j + 1] - u[j - 1]
            # Eq. (13): K active or passive by the sign of du/dxi
            kj = _select_k(dudxi, pressure[1], pressure[2])
            if pressure[4] != K_NODE and 0 < j < n and _flows_through_dual_cell(xi, u, j, czj, mu, pressure[4],
                                                                               dt_prev):
                # K of each cell by its own strain (the sign of its length rate), averaged over the mass
                # of the boundary's dual cell: Eq. (13) where the two cells agree
                wl = 0.75 * mass[0] if j == 1 else 0.5 * mass[j - 1]
                wr = 0.75 * mass[n - 1] if j == n - 1 else 0.5 * mass[j]
                el = u[j] - u[j - 1]
                er = u[j + 1] - u[j]
                if pressure[4] == K_DUAL_SMOOTH:  # each cell's K by its strain rate smoothed 1 / 2 / 1
                    el = _smoothed_strain_rate(xi, u, j - 1, n)
                    er = _smoothed_strain_rate(xi, u, j, n)
                kj = ((wl * _select_k(el, pressure[1], pressure[2])
                       + wr * _select_k(er, pressure[1], pressure[2])) / (wl + wr))
            q = pressure[0] * czj * grad
            if (moved[j] & MOVE_BITS) != 0 and q != 0.0 and (
                    (u[j] == 0.0 and _neighbours_at_rest(u, j, n))
                    or (pressure[4] == K_DUAL_STOP and _stopping_among_stopping(u, moved, j, n, dt_prev * mu * czj))):
                # a boundary that has come to rest among resting neighbours (K_DUAL_STOP: or whose dual cell
                # stops, its strains the noise of the stopping): K is set-valued like static friction,
                # anywhere in [K_act, K_pass]; the one that brings the drive nearest to zero
                kj = min(max(aj / q, pressure[1]), pressure[2])
            aj -= kj * q
        if v_on:
            if visc[1] != PAPER:  # (sigma_j - sigma_{j-1}) / M_j, sigma_i = c_i (u_{i+1} - u_i)
                aj += _dissipative_accel(xi, u, mass, j, n, visc[0], visc[1])
            elif 0 < j < n:  # the paper's artificial viscosity mu d2u/dxi2, non-uniform spacing
                dlm = xi[j] - xi[j - 1]
                dlp = xi[j + 1] - xi[j]
                aj += visc[0] * 2.0 * ((u[j + 1] - u[j]) / dlp - (u[j] - u[j - 1]) / dlm) / (dlm + dlp)
        if s_on:  # -(q_j - q_{j-1}) / M_j, q_i = c_q h_i min(du_i, 0)^2
            aj += _shock_accel(u, h, mass, j, n, shock[0])
        lk = 0.0
        if c_on:  # lambda kappa averaged over the dual cell (0 beyond the bed ends)
            lo = xi[0] if j == 0 else 0.5 * (xi[j - 1] + x)
            hi = xi[n] if j == n else 0.5 * (x + xi[j + 1])
            lk = (_interp_sorted(curvature[0], curvature[2], hi)
                  - _interp_sorted(curvature[0], curvature[2], lo)) / (hi - lo)
        rj = _basal_resistance(u[j], zeta, lk, mu)
        sw = NO_SIGN_CHANGE
        if ff == FRICTION_SWEPT and 0 < j < n:
            # the dual cell's mean kinetic friction over the update, where it is not held (see the docstring)
            sw = _swept_friction_sign(u, mass, j, n, aj, rj, dt_prev)
            if sw != NO_SIGN_CHANGE:
                aj -= rj * sw
                rj = 0.0
        if ff != FRICTION_NODE and 0 < j < n and sw == NO_SIGN_CHANGE:
            sj = _dual_friction_sign(u, mass, j, n, dt_prev * rj)
            if sj != NO_SIGN_CHANGE:  # u changes sign inside the dual cell: its mean kinetic friction
                aj -= rj * sj
                rj = 0.0
            elif (ff == FRICTION_PARTLY_HELD or ff == FRICTION_RELEASED or ff == FRICTION_SWEPT) and p_on:
                side = _release_edge(u, j, n)
                if side != 0 and ff != FRICTION_PARTLY_HELD and not _released_from_held(u, moved, j, side):
                    side = 0  # a stopping edge: the held region grows towards the mover
                if side != 0:  # a release edge: the dual cell's held half in static balance (see the docstring)
                    hf = _face_thickness(xi, h, j, side)
                    if hf > 0.0:
                        hl = hf if side < 0 else h[j - 1]
                        hr = h[j] if side < 0 else hf
                        mj = _nodal_mass(mass, j, n)
                        if pressure[3] == PRESSURE_ENERGY and u[j] != 0.0:
                            gf = 0.5 * (hr + hl) * (hr - hl) / mj
                        else:
                            gf = (hr - hl) / (0.5 * (xi[j + 1] - xi[j - 1]))
                        qf = pressure[0] * czj * gf
                        wh = 0.5 * mass[j - 1] if side < 0 else 0.5 * mass[j]  # the held half
                        wm = mj - wh  # the moving half
                        if abs(wh * szj + mj * kj * (qf - q)) <= wh * rj:  # the held half can be held
                            ap = aj + kj * (q - qf) - wh / mj * szj  # the moving half's forces over M_j
                            rp = wm / mj * rj  # its kinetic friction
                            if -side * ap > rp:  # the moving half drives j away from the held cell
                                aj = ap
                                rj = rp
        if d_on:  # the thickness at a boundary by the drag form (_drag_thickness)
            rj += _drag_resistance(u[j], _drag_thickness(xi, u, h, mass, j, n, drag[2]), drag[0], drag[1])
        a[j] = aj
        r[j] = rj
        cz[j] = czj


_v_basal = np.vectorize(physics.basal_resistance, otypes=[float])
_v_drag = np.vectorize(physics.drag_resistance, otypes=[float])
_v_variable_mu = np.vectorize(physics.variable_mu, otypes=[float])


def _partly_held_np(xi, u, h, mass, a, r, k, q, zeta, pressure, dual, moved=None):
    """``FRICTION_PARTLY_HELD`` in the twin: at each release edge (:func:`release_edge_np`) outside ``dual``,
    the forces of the moving half of the dual cell over M_j, where the held half can be held (see
    :func:`node_forces`); ``a``, ``r`` after the friction, ``k``, ``q`` the node's K and its pressure factor.
    ``moved`` given (``FRICTION_RELEASED``): only where the held region shrinks (:func:`released_from_held_np`)."""
    a, r = a.copy(), r.copy()
    u = np.asarray(u, dtype=float)
    n = xi.size - 1
    edge = release_edge_np(u)
    mj_all = nodal_masses_np(mass)
    for j in np.flatnonzero((edge != 0) & ~dual):
        side = int(edge[j])
        if moved is not None and not released_from_held_np(u, moved, j, side):
            continue
        hf = face_thickness_np(xi, h, j, side)
        if not hf > 0.0:
            continue
        hl, hr = (hf, h[j]) if side < 0 else (h[j - 1], hf)
        mj = mj_all[j]
        if pressure[3] == PRESSURE_ENERGY and u[j] != 0.0:
            gf = 0.5 * (hr + hl) * (hr - hl) / mj
        else:
            gf = (hr - hl) / (0.5 * (xi[j + 1] - xi[j - 1]))
        qf = pressure[0] * np.cos(zeta[j]) * gf
        wh = 0.5 * mass[j - 1] if side < 0 else 0.5 * mass[j]
        wm = mj - wh
        g = np.sin(zeta[j])
        if abs(wh * g + mj * k[j] * (qf - q[j])) <= wh * r[j]:
            ap = a[j] + k[j] * (q[j] - qf) - wh / mj * g
            rp = wm / mj * r[j]
            if -side * ap > rp:
                a[j], r[j] = ap, rp
    return a, r


def drag_thickness_np(xi, u, h, mass, form=DRAG_CENTRED):
    """The thickness h of the drag (c/eps) u_j^2 / h at each boundary (the twin of the kernels' reading).

    The margins take their margin cell's thickness. At an interior boundary:

    - ``DRAG_CENTRED`` (0.0): the mass of its two cells over their length, ``(m_{j-1} + m_j) / (xi_{j+1} -
      xi_{j-1})``, the published scheme's and the default.
    - ``DRAG_UPWIND`` (1.0): the thickness of the cell upstream of the boundary by the sign of u_j (the cell
      behind where u_j > 0): where the drag balances gravity, u_j = f(h_up), and the kinematic wave, which
      runs downstream relative to the material, is read upwind (monotone). It changes the drag by O(dl).
    - ``DRAG_LIMITED`` (2.0): ``h_up + phi (h_c - h_up)``, h_c the centred thickness, with the weight
      ``phi = min(1, 2 s / (1 + s))`` (van Leer's of ``s = DRAG_THETA_SCALE theta``, capped at the centred
      reading) for theta > 0 and 0 for theta <= 0, ``theta = (h_up - h_uu) / (h_dn - h_up)`` the ratio of the
      upstream to the downstream difference: upstream at an extremum or a kink of h (theta <= 0: the drag
      heads' kinematic shock), centred where h is monotone with theta >= 1 / DRAG_THETA_SCALE (a tail whose
      cells thicken by up to a factor 4 from one to the next: theta = 1 / ratio), a smooth blend in between;
      centred next to a margin (boundaries 1 and n - 1 read towards the margin, where there is no second
      upstream cell). (Session 15 had van Leer's weight of theta itself, ``phi`` in [0, 2], with h = 0 beyond
      a margin: a tail's theta ~ 1 / 3 gave phi ~ 1 / 2, O(1) more drag in every tail, and failed
      ``chute-cap-drag-tail-18``; F34 session-15 and session-16 addenda.)

    Where u_j = 0 the drag vanishes; the centred value is returned."""
    xi, u, h, mass = (np.asarray(v, dtype=float) for v in (xi, u, h, mass))
    n = xi.size - 1
    hn = np.empty(n + 1)
    hn[0] = h[0]
    hn[n] = h[n - 1]
    hc = (mass[:-1] + mass[1:]) / (xi[2:] - xi[:-2])
    hn[1:n] = hc
    if form == DRAG_CENTRED:
        return hn
    hp = np.concatenate(([0.0, 0.0], h, [0.0, 0.0]))  # h[i] at hp[i + 2]; h = 0 beyond the margins
    j = np.arange(1, n)
    pos = u[1:n] > 0.0
    up = np.where(pos, j - 1, j)
    dn = np.where(pos, j, j - 1)
    uu = np.where(pos, j - 2, j + 1)
    hup = h[up]
    if form == DRAG_UPWIND:
        val = hup
    else:
        dd = h[dn] - hup
        theta = (hup - hp[uu + 2]) / np.where(dd != 0.0, dd, 1.0)
        sc = DRAG_THETA_SCALE * np.maximum(theta, 0.0)
        phi = np.minimum(1.0, 2.0 * sc / (1.0 + sc))  # van Leer's of the scaled theta, capped at 1
        margin = (uu < 0) | (uu >= n)  # next to a margin: centred
        val = np.where((dd != 0.0) & ~margin, hup + phi * (hc - hup), hc)
    hn[1:n] = np.where(u[1:n] != 0.0, val, hc)
    return hn


def node_forces_np(xi, u, h, mass, moved, bed_s, bed_z, pressure, coulomb, variable, curvature, drag, visc, shock,
                   dt_prev=0.0):
    """Numpy twin of :func:`node_forces`; returns ``(a, r, cz)``."""
    pressure, coulomb, variable, drag, visc, shock = (
        plain_term(t, k) for t, k in ((pressure, "pressure"), (coulomb, "coulomb"), (variable, "variable"),
                                      (drag, "drag"), (visc, "visc"), (shock, "shock")))
    curvature = plain_curvature(curvature)
    n = xi.size - 1
    zeta = np.interp(xi, bed_s, bed_z)
    a = np.sin(zeta)
    dl = np.diff(xi)
    if pressure is not None:
        grad = np.empty(n + 1)
        grad[0] = h[0] / (0.5 * dl[0])
        grad[n] = -h[n - 1] / (0.5 * dl[n - 1])
        grad[1:n] = (h[1:] - h[:-1]) / (0.5 * (xi[2:] - xi[:-2]))
        if pressure[3] == PRESSURE_ENERGY:  # at moving boundaries; a boundary at rest keeps Eq. (11)'s
            energy = 0.5 * (h[1:] + h[:-1]) * (h[1:] - h[:-1]) / nodal_masses_np(mass)[1:n]
            grad[1:n] = np.where(np.asarray(u)[1:n] != 0.0, energy, grad[1:n])
        dudxi = np.empty(n + 1)
        dudxi[0] = u[1] - u[0]
        dudxi[n] = u[n] - u[n - 1]
        dudxi[1:n] = u[2:] - u[:-2]
        k = np.where(dudxi >= 0.0, pressure[1], pressure[2])
        if pressure[4] != K_NODE and n > 1:
            du = smoothed_strain_rates_np(xi, u) if pressure[4] == K_DUAL_SMOOTH else np.diff(u)
            kc = np.where(du >= 0.0, pressure[1], pressure[2])  # K of each cell by its (smoothed) strain
            wl = 0.5 * mass[:-1]
            wr = 0.5 * mass[1:]
            wl[0] = 0.75 * mass[0]
            wr[-1] = 0.75 * mass[-1]
            if variable is not None:
                mu_rest = _v_variable_mu(xi, xi[0], xi[n], variable[0], variable[1])
            else:
                mu_rest = np.full(n + 1, coulomb[0])
            # only where the boundary flows (the gate of _flows_through_dual_cell)
            if pressure[4] in (K_DUAL_UPDATE, K_DUAL_SMOOTH, K_DUAL_STOP):
                # faster than friction at rest removes in one update
                flows = np.abs(u[1:n]) > dt_prev * mu_rest[1:n] * np.cos(zeta[1:n])
            else:  # faster than friction at rest stops it within its dual cell
                flows = u[1:n] ** 2 > (xi[2:] - xi[:-2]) * mu_rest[1:n] * np.cos(zeta[1:n])
            k[1:n] = np.where(flows, (wl * kc[:-1] + wr * kc[1:]) / (wl + wr), k[1:n])
        q = pressure[0] * np.cos(zeta) * grad
        nb_rest = np.empty(n + 1, dtype=bool)
        nb_rest[0] = u[1] == 0.0
        nb_rest[n] = u[n - 1] == 0.0
        nb_rest[1:n] = (u[:-2] == 0.0) & (u[2:] == 0.0)
        static = ((np.asarray(moved) & MOVE_BITS) != 0) & (q != 0.0) & (u == 0.0) & nb_rest
        if pressure[4] == K_DUAL_STOP and dt_prev > 0.0:
            # a boundary stopping among stopping neighbours: each of j-1, j, j+1 has flowed and is within the
            # friction at rest's stop in one update (_stopping_among_stopping)
            if variable is not None:
                mu_rest = _v_variable_mu(xi, xi[0], xi[n], variable[0], variable[1])
            else:
                mu_rest = np.full(n + 1, coulomb[0])
            v_stop = dt_prev * mu_rest * np.cos(zeta)
            au = np.abs(np.asarray(u, dtype=float))
            flowed = (np.asarray(moved) & MOVE_BITS) == FLOWED
            slow = (au <= v_stop) & flowed
            lo = np.concatenate(([True], (au[:-1] <= v_stop[1:]) & flowed[:-1]))
            hi = np.concatenate(((au[1:] <= v_stop[:-1]) & flowed[1:], [True]))
            stopping = (v_stop > 0.0) & slow & lo & hi
            static = static | (((np.asarray(moved) & MOVE_BITS) != 0) & (q != 0.0) & stopping)
        kstar = np.clip(a / np.where(q != 0.0, q, 1.0), pressure[1], pressure[2])
        k = np.where(static, kstar, k)
        a = a - k * q
    else:
        k = q = np.zeros(n + 1)
    if visc is not None:
        a = a + viscous_accel_np(xi, u, mass, visc[0], visc[1])
    if shock is not None:
        a = a + shock_accel_np(u, h, mass, shock[0])
    lk = lam_kappa_dual_np(xi, curvature[0], curvature[2]) if curvature is not None else np.zeros(n + 1)
    if variable is not None:
        mu = _v_variable_mu(xi, xi[0], xi[n], variable[0], variable[1])
    else:
        mu = np.full(n + 1, coulomb[0])
    r = _v_basal(u, zeta, lk, mu)
    ff = coulomb[1] if coulomb is not None else variable[2]
    if ff != FRICTION_NODE:
        sw = np.full(n + 1, NO_SIGN_CHANGE)
        if ff == FRICTION_SWEPT:
            sw = swept_friction_sign_np(u, mass, a, r, dt_prev)
            swept = sw != NO_SIGN_CHANGE
            a = np.where(swept, a - r * sw, a)
            r = np.where(swept, 0.0, r)
        s = dual_friction_sign_np(u, mass, dt_prev * r)
        s = np.where(sw != NO_SIGN_CHANGE, NO_SIGN_CHANGE, s)
        dual = (s != NO_SIGN_CHANGE) | (sw != NO_SIGN_CHANGE)
        a = np.where(dual, a - r * s, a)
        r = np.where(dual, 0.0, r)
        if ff == FRICTION_PARTLY_HELD and pressure is not None:
            a, r = _partly_held_np(xi, u, h, mass, a, r, k, q, zeta, pressure, dual)
        elif ff in (FRICTION_RELEASED, FRICTION_SWEPT) and pressure is not None:
            a, r = _partly_held_np(xi, u, h, mass, a, r, k, q, zeta, pressure, dual, moved)
    if drag is not None:
        r = r + _v_drag(u, drag_thickness_np(xi, u, h, mass, drag[2]), drag[0], drag[1])
    return a, r, np.cos(zeta)


# ---------------------------------------------------------------------------------------------------
# implicit viscosity: (I - c D2) v = rhs, D2 the paper's non-uniform second difference at interior
# boundaries, or (I + c M^-1 S) v = rhs, S the stiffness of the dissipative form (all boundaries)
@njit(cache=True)
def viscous_solve(xi, mass, rhs, coef, form, out, cp, dp):
    """Solve ``(I - coef D) v = rhs`` (Thomas algorithm), ``coef = mu dtau``; ``out`` may be ``rhs``.

    ``form = PAPER``: D the paper's second difference at the interior boundaries, end rows the identity.
    ``form = DISSIPATIVE``: ``D v = M^-1 div sigma`` with ``sigma_i = h_i (v_{i+1} - v_i) / dl_i`` (per unit
    mu) at every boundary; the matrix is ``M^-1 (M + coef S)`` with S symmetric positive semi-definite,
    so backward Euler dissipates for any step and keeps sum M_j v_j (momentum).
    """
    n = xi.size - 1
    for j in range(n + 1):
        if form != PAPER:
            mj = _nodal_mass(mass, j, n)
            if mj > 0.0:
                am = -coef * _cell_conductance(xi, mass, j - 1, 1.0, form) / mj
                ap = -coef * _cell_conductance(xi, mass, j, 1.0, form) / mj
            else:
                am = ap = 0.0
        elif 0 < j < n:
            dlm = xi[j] - xi[j - 1]
            dlp = xi[j + 1] - xi[j]
            am = -2.0 * coef / (dlm * (dlm + dlp))
            ap = -2.0 * coef / (dlp * (dlm + dlp))
        else:
            am = ap = 0.0
        if j == 0:
            den = 1.0 - am - ap
            cp[0] = ap / den
            dp[0] = rhs[0] / den
        else:
            den = 1.0 - am - ap - am * cp[j - 1]
            cp[j] = ap / den
            dp[j] = (rhs[j] - am * dp[j - 1]) / den
    out[n] = dp[n]
    for j in range(n - 1, -1, -1):
        out[j] = dp[j] - cp[j] * out[j + 1]


def viscous_solve_np(xi, mass, rhs, coef, form):
    """Numpy twin of :func:`viscous_solve` (``scipy.linalg.solve_banded``)."""
    n = xi.size - 1
    dl = np.diff(xi)
    am = np.zeros(n + 1)
    ap = np.zeros(n + 1)
    if form != PAPER:
        mj = nodal_masses_np(mass)
        k = _conductances_np(xi, mass, 1.0, form)
        safe = np.where(mj > 0.0, mj, 1.0)
        am[1:] = np.where(mj[1:] > 0.0, -coef * k / safe[1:], 0.0)
        ap[:n] = np.where(mj[:n] > 0.0, -coef * k / safe[:n], 0.0)
    else:
        am[1:n] = -2.0 * coef / (dl[:-1] * (dl[:-1] + dl[1:]))
        ap[1:n] = -2.0 * coef / (dl[1:] * (dl[:-1] + dl[1:]))
    ab = np.zeros((3, n + 1))
    ab[1, :] = 1.0 - am - ap
    ab[0, 1:] = ap[:n]   # super-diagonal: row j, column j+1
    ab[2, :n] = am[1:]   # sub-diagonal: row j, column j-1
    return solve_banded((1, 1), ab, rhs)


# ---------------------------------------------------------------------------------------------------
# the velocity update with the stopping rule
@njit(cache=True)
def kick(xi, u, mass, a, r, dtau, implicit, out, cp, dp):
    """Eq. (11): ``u -> out`` over ``dtau`` with the core's stopping rule at every boundary.

    Explicit viscosity is already in ``a``. With ``implicit`` the update under gravity, pressure and
    friction comes first, then its result is diffused implicitly, ``(I - dtau mu D2) out = u*``. Either
    way a state is at rest exactly when |a| <= r at every boundary (the diffusion of a zero field is
    zero), as in the continuum, whatever the step.
    """
    n = xi.size - 1
    for j in range(n + 1):
        out[j] = _coulomb_update(u[j], a[j], r[j], dtau)
    if _on(implicit):
        viscous_solve(xi, mass, out, implicit[0] * dtau, implicit[1], out, cp, dp)


def kick_np(xi, u, mass, a, r, dtau, implicit):
    """Numpy twin of :func:`kick`."""
    implicit = plain_term(implicit, "implicit")
    us = physics.coulomb_update_array(u, a, r, dtau)
    if implicit is None:
        return us
    return viscous_solve_np(xi, mass, us, implicit[0] * dtau, implicit[1])


@njit(cache=True)
def bound_margins(u, h, cz, pressure):
    """The margins may not outrun the dry-front speed of the cell behind them (Ritter's u + 2c with
    c = sqrt(eps K_act cos zeta h)): ``u[n] <= u[n-1] + 2c``, ``u[0] >= u[1] - 2c``, in place."""
    if _on(pressure):
        n = u.size - 1
        c = math.sqrt(pressure[0] * pressure[1] * cz[n] * h[n - 1])
        if u[n] > u[n - 1] + 2.0 * c:
            u[n] = u[n - 1] + 2.0 * c
        c = math.sqrt(pressure[0] * pressure[1] * cz[0] * h[0])
        if u[0] < u[1] - 2.0 * c:
            u[0] = u[1] - 2.0 * c


def bound_margins_np(u, h, cz, pressure):
    """Numpy twin of :func:`bound_margins`; returns a new array."""
    u = np.array(u, dtype=float)
    pressure = plain_term(pressure, "pressure")
    if pressure is not None:
        u[-1] = min(u[-1], u[-2] + 2.0 * np.sqrt(pressure[0] * pressure[1] * cz[-1] * h[-1]))
        u[0] = max(u[0], u[1] - 2.0 * np.sqrt(pressure[0] * pressure[1] * cz[0] * h[0]))
    return u


# ---------------------------------------------------------------------------------------------------
# the time step
@njit(cache=True)
def stable_dt(xi, u, h, mass, cz, pressure, visc, shock, cfl):
    """Adaptive step: ``cfl`` times the least of dxi / (|u| + sqrt(eps K cos zeta h)) over the cells
    (K = K_pass, the larger; cos zeta the larger of the cell's two boundaries), dxi_min^2 / (2 mu) for
    explicit viscosity, and sqrt(dxi_min) (a point accelerated from rest by |a| <= 1, gravity's scale).
    With the shock viscosity also ``min_j M_j / (k_{j-1} + k_j)``, ``k_i = 2 c_q h_i |min(du_i, 0)|`` the
    tangent conductance of cell i (dq_i / d du_i): 2 over the Gershgorin bound of its linearization."""
    n = xi.size - 1
    dlmin = np.inf
    rate = 0.0
    for i in range(n):
        dl = xi[i + 1] - xi[i]
        s = max(abs(u[i]), abs(u[i + 1]))
        if _on(pressure):
            s += math.sqrt(pressure[0] * max(pressure[1], pressure[2]) * max(cz[i], cz[i + 1]) * h[i])
        if s > rate * dl:
            rate = s / dl
        if dl < dlmin:
            dlmin = dl
    dt = math.sqrt(dlmin)
    if rate > 0.0:
        dt = min(dt, 1.0 / rate)
    if _on(visc):
        if visc[0] > 0.0:
            if visc[1] != PAPER:  # 2 / (Gershgorin bound of M^-1 S): min_j M_j / (c_{j-1} + c_j)
                for j in range(n + 1):
                    cj = (_cell_conductance(xi, mass, j - 1, visc[0], visc[1])
                          + _cell_conductance(xi, mass, j, visc[0], visc[1]))
                    if cj > 0.0:
                        dt = min(dt, _nodal_mass(mass, j, n) / cj)
            else:
                dt = min(dt, dlmin * dlmin / (2.0 * visc[0]))
    if _on(shock):
        if shock[0] > 0.0:
            kl = 0.0  # tangent conductance of the cell behind boundary j
            for j in range(n + 1):
                kr = 0.0
                if j < n:
                    d = u[j + 1] - u[j]
                    if d < 0.0:
                        kr = -2.0 * shock[0] * h[j] * d
                if kl + kr > 0.0:
                    dt = min(dt, _nodal_mass(mass, j, n) / (kl + kr))
                kl = kr
    return cfl * dt


def stable_dt_np(xi, u, h, mass, cz, pressure, visc, shock, cfl):
    """Numpy twin of :func:`stable_dt`."""
    pressure, visc, shock = plain_term(pressure, "pressure"), plain_term(visc, "visc"), plain_term(shock, "shock")
    dl = np.diff(xi)
    s = np.maximum(np.abs(u[:-1]), np.abs(u[1:]))
    if pressure is not None:
        s = s + np.sqrt(pressure[0] * max(pressure[1], pressure[2]) * np.maximum(cz[:-1], cz[1:]) * h)
    dlmin = dl.min()
    dt = math.sqrt(dlmin)
    rate = float(np.max(s / dl))
    if rate > 0.0:
        dt = min(dt, 1.0 / rate)
    if visc is not None and visc[0] > 0.0:
        if visc[1] != PAPER:
            c = _conductances_np(xi, mass, visc[0], visc[1])
            cj = np.concatenate(([0.0], c)) + np.concatenate((c, [0.0]))
            pos = cj > 0.0
            if np.any(pos):
                dt = min(dt, float(np.min(nodal_masses_np(mass)[pos] / cj[pos])))
        else:
            dt = min(dt, dlmin * dlmin / (2.0 * visc[0]))
    if shock is not None and shock[0] > 0.0:
        k = 2.0 * shock[0] * h * np.maximum(-np.diff(u), 0.0)
        kj = np.concatenate(([0.0], k)) + np.concatenate((k, [0.0]))
        pos = kj > 0.0
        if np.any(pos):
            dt = min(dt, float(np.min(nodal_masses_np(mass)[pos] / kj[pos])))
    return cfl * dt


# ---------------------------------------------------------------------------------------------------
# the wall at the bed's top
@njit(cache=True)
def wall_hold(xi, u, v, wall):
    """The wall at the bed's top holds the rear boundary where it is at the wall and not moving away
    (``xi[0] <= top``, ``u[0] <= 0``): a drive or a velocity ``v[0]`` into the wall is set to 0 in place
    (the wall's reaction; it does no work). ``v`` is the drive ``a`` before an update, or the new velocity
    after it (``u`` then the same array)."""
    if _on(wall) and xi[0] <= wall[0] and u[0] <= 0.0 and v[0] < 0.0:
        v[0] = 0.0


def wall_hold_np(xi, u, v, wall):
    """Numpy twin of :func:`wall_hold`; returns a new array."""
    v = np.array(v, dtype=float)
    wall = plain_term(wall, "wall")
    if wall is not None and xi[0] <= wall[0] and u[0] <= 0.0 and v[0] < 0.0:
        v[0] = 0.0
    return v


@njit(cache=True)
def wall_clip(xi, mass, h, h_cap, wall):
    """A rear boundary that a drift carried past the wall at the bed's top is put back onto it, and the
    rear cell's thickness follows (its mass is kept). Returns 0 (the rear cell's length <= 0 or its
    thickness over ``h_cap``: a collapse) or -1."""
    if _on(wall) and xi[0] < wall[0]:
        xi[0] = wall[0]
        dl = xi[1] - xi[0]
        if not (dl > 0.0 and mass[0] <= h_cap * dl):
            return 0
        h[0] = mass[0] / dl
    return -1


def wall_clip_np(xi, mass, h, h_cap, wall):
    """Numpy twin of :func:`wall_clip`; returns ``(xi, h, bad)``."""
    xi, h = np.array(xi, dtype=float), np.array(h, dtype=float)
    wall = plain_term(wall, "wall")
    if wall is not None and xi[0] < wall[0]:
        xi[0] = wall[0]
        dl = xi[1] - xi[0]
        if not (dl > 0.0 and mass[0] <= h_cap * dl):
            return xi, h, 0
        h[0] = mass[0] / dl
    return xi, h, -1


# ---------------------------------------------------------------------------------------------------
# positions and thicknesses, Eqs. (9)-(10)
@njit(cache=True)
def drift(xi, u, dt, mass, h, h_cap):
    """Eq. (9) ``xi += u dt`` and Eq. (10) ``h = mass / dxi`` in place; returns the first cell whose
    length is <= 0 (boundaries crossed) or whose thickness would exceed ``h_cap`` (a collapsing cell),
    or -1."""
    n = xi.size - 1
    for j in range(n + 1):
        xi[j] += dt * u[j]
    bad = -1
    for i in range(n):
        dl = xi[i + 1] - xi[i]
        if dl > 0.0 and mass[i] <= h_cap * dl:
            h[i] = mass[i] / dl
        elif bad < 0:
            bad = i
    return bad


def drift_np(xi, u, dt, mass, h_cap):
    """Numpy twin of :func:`drift`; returns ``(xi, h, bad)``."""
    xn = xi + dt * u
    dl = np.diff(xn)
    ok = (dl > 0.0) & (mass <= h_cap * dl)
    bad = -1 if ok.all() else int(np.argmin(ok))
    h = np.where(ok, mass / np.where(ok, dl, 1.0), np.nan)
    return xn, h, bad


# ---------------------------------------------------------------------------------------------------
# the time loop
@njit(cache=True)
def advance(xi, u, mass, h, moved, fstate, istate, t_target, max_steps, stop_at_rest, cfl, h_cap, bed_s, bed_z,
            pressure, coulomb, variable, curvature, drag, visc, implicit, shock, wall, a, r, cz, unew, cp, dp):
    """Step Eqs. (9)-(11) until ``t_target`` (hit exactly), rest, ``max_steps`` or a failure; returns a status.

    Variable steps: the velocity update of level n spans half the previous and half the next step,
    ``dtau = (dt_prev + dt) / 2`` (the paper's scheme when dt is constant; ``dt_prev = 0`` at t = 0 makes
    the first update the half step from the initial velocities). Rest: a velocity update that leaves
    every boundary exactly at rest, followed (after a drift that moves nothing) by a second that does
    too; the rest time is the level of the first. Also a fixed point of the scheme (an update that
    reproduces every nonzero velocity and a drift that moves nothing in floating point), and the end
    game: an update after which every moving boundary has flowed (``moved == FLOWED``) and is slower
    than ``dtau r``, while the state with u = 0 is held (``|a| <= r`` from :func:`node_forces` at u = 0,
    K set-valued where ``moved``); the ``ENDGAME_UPDATES``-th such update stops the run at its level with
    u set to 0 (the largest velocity set to 0 in ``F_U_CREEP``, the count in ``F_ENDGAME``; after a static
    test that fails the next is made ``ENDGAME_RETRY`` steps later at the earliest, ``F_ENDGAME_NEXT``,
    for the cost of a creep that is slow but not held). With K constant (no pressure, or K_act = K_pass),
    the ``ENDGAME_DROP``-th consecutive static test that fails in a creep (counted in ``F_ENDGAME_SLIP``;
    an update that is no creep or a test that holds resets it; only with a viscosity to drop), made
    ``ENDGAME_DROP_TIME`` or more after the first of them (``F_SLIP_T0``), ends its step with the status
    ``INVISCID`` and ``F_INVISCID`` set: the caller goes on without the artificial viscosity (``visc``, ``implicit`` off),
    so that the slide the viscosity kept to an exponential approach ends in a static balance. ``moved``
    is updated by every update: MOVED where a boundary has moved, FLOWED where an update left it faster
    than ``dtau r``. See :mod:`lagrangian.moving_mesh` (Rest). ``fstate``/``istate`` carry t, dt_prev,
    step statistics, the pending-rest flag and where a failure happened.
    """
    t = fstate[F_T]
    dt_prev = fstate[F_DT_PREV]
    n = xi.size - 1
    ff_released = (variable[2] if _on(variable) else coulomb[1]) >= FRICTION_RELEASED  # RELEASED or SWEPT
    for _ in range(max_steps):
        if t >= t_target:
            fstate[F_T] = t
            fstate[F_DT_PREV] = dt_prev
            return REACHED
        node_forces(xi, u, h, mass, moved, bed_s, bed_z, pressure, coulomb, variable, curvature, drag, visc, shock, a, r,
                    cz, dt_prev)
        wall_hold(xi, u, a, wall)
        dt = stable_dt(xi, u, h, mass, cz, pressure, visc, shock, cfl)
        if not (dt > 0.0 and dt < np.inf):
            fstate[F_T] = t
            istate[I_WHERE] = -1
            return NONFINITE
        rem = t_target - t
        landing = False
        if dt >= rem:
            dt = rem
            landing = True
        elif 2.0 * dt > rem:
            dt = 0.5 * rem  # two equal steps rather than a tiny last one
        dtau = 0.5 * (dt_prev + dt)
        kick(xi, u, mass, a, r, dtau, implicit, unew, cp, dp)
        bound_margins(unew, h, cz, pressure)
        wall_hold(xi, unew, unew, wall)
        if ff_released:
            update_release_flags(u, unew, moved)
        moving = False
        frozen = True  # the update reproduces every velocity and the drift will move no boundary
        creep = True  # every moving boundary has flowed and is slower than friction stops in one update
        umax = 0.0
        drop = False
        for j in range(n + 1):
            v = unew[j]
            # the stopping rule maps a NaN drive to 0 (comparisons with NaN are false): test its inputs too
            if not (math.isfinite(v) and math.isfinite(a[j]) and math.isfinite(r[j])):
                fstate[F_T] = t
                istate[I_WHERE] = j
                return NONFINITE
            if v != 0.0:
                moving = True
                slow = abs(v) <= dtau * r[j]
                if not (slow and (moved[j] & MOVE_BITS) == FLOWED):
                    creep = False
                if not slow:
                    moved[j] = (moved[j] & ~MOVE_BITS) | FLOWED
                elif (moved[j] & MOVE_BITS) == 0:
                    moved[j] = moved[j] | MOVED
                if frozen and (v != u[j] or xi[j] + dt * v != xi[j]):
                    frozen = False
                umax = max(umax, abs(v))
            u[j] = v
        if moving and frozen:
            # a fixed point of the scheme: the same velocities again and positions that do not change in
            # floating point (|u dt| below half an ulp of xi), so every later step repeats this one
            if stop_at_rest:
                fstate[F_T] = t
                fstate[F_DT_PREV] = dt_prev
                fstate[F_T_REST] = t
                fstate[F_U_RESIDUAL] = umax
                return AT_REST
        if moving and creep and stop_at_rest and istate[I_STEPS] >= fstate[F_ENDGAME_NEXT]:
            # the end game: is the state with these velocities set to 0 held by static friction (u = 0 at
            # every boundary: the viscosity vanishes, K is set-valued wherever a boundary has moved)?
            for j in range(n + 1):
                cp[j] = 0.0
            # (dt_prev 0.0: every half-cell read)
            node_forces(xi, cp, h, mass, moved, bed_s, bed_z, pressure, coulomb, variable, curvature, drag, visc,
                        shock, a, r, cz, 0.0)
            wall_hold(xi, cp, a, wall)
            held = True
            for j in range(n + 1):
                if not (abs(a[j]) <= r[j] and abs(u[j]) <= dtau * r[j]):
                    held = False
                    break
            if held:
                fstate[F_ENDGAME] += 1.0
                fstate[F_ENDGAME_SLIP] = 0.0
            else:  # a state that static friction does not hold: not again for a while (the cost)
                fstate[F_ENDGAME_NEXT] = istate[I_STEPS] + ENDGAME_RETRY
                if (_on(visc) or _on(implicit)) and (not _on(pressure) or pressure[1] == pressure[2]):
                    # a creep held back only by the artificial viscosity, K constant: the ENDGAME_DROP-th such
                    # test, ENDGAME_DROP_TIME after the first, drops it
                    fstate[F_ENDGAME_SLIP] += 1.0
                    if fstate[F_ENDGAME_SLIP] == 1.0:
                        fstate[F_SLIP_T0] = t
                    if (fstate[F_ENDGAME_SLIP] >= ENDGAME_DROP and t - fstate[F_SLIP_T0] >= ENDGAME_DROP_TIME
                            and fstate[F_INVISCID] == 0.0):
                        drop = True
            if held and fstate[F_ENDGAME] >= ENDGAME_UPDATES:
                for j in range(n + 1):
                    u[j] = 0.0
                fstate[F_T] = t
                fstate[F_DT_PREV] = dt_prev
                fstate[F_T_REST] = t
                fstate[F_U_CREEP] = umax
                return AT_REST
        if not (moving and creep):
            fstate[F_ENDGAME_SLIP] = 0.0  # the failed static tests are counted over an uninterrupted creep
        if moving:
            istate[I_PENDING] = 0
        elif istate[I_PENDING] == 1:
            if stop_at_rest:
                fstate[F_T] = t
                fstate[F_DT_PREV] = dt_prev
                return AT_REST
        else:
            istate[I_PENDING] = 1
            fstate[F_T_REST] = t
        bad = drift(xi, u, dt, mass, h, h_cap)
        if bad < 0:
            bad = wall_clip(xi, mass, h, h_cap, wall)
        if bad >= 0:
            fstate[F_T] = t + dt
            istate[I_WHERE] = bad
            return TANGLED
        t = t_target if landing else t + dt
        dt_prev = dt
        istate[I_STEPS] += 1
        fstate[F_DT_SUM] += dt
        if dt < fstate[F_DT_MIN]:
            fstate[F_DT_MIN] = dt
        if dt > fstate[F_DT_MAX]:
            fstate[F_DT_MAX] = dt
        if drop:  # at the end of the step: the caller goes on from the next one without the viscosity
            fstate[F_INVISCID] = 1.0
            fstate[F_T] = t
            fstate[F_DT_PREV] = dt_prev
            return INVISCID
    fstate[F_T] = t
    fstate[F_DT_PREV] = dt_prev
    return CHUNK


def advance_np(xi, u, mass, h, moved, fstate, istate, t_target, max_steps, stop_at_rest, cfl, h_cap, bed_s, bed_z,
               pressure, coulomb, variable, curvature, drag, visc, implicit, shock, wall):
    """Numpy twin of :func:`advance` (same arguments without the work arrays; updates in place)."""
    t = fstate[F_T]
    dt_prev = fstate[F_DT_PREV]
    for _ in range(max_steps):
        if t >= t_target:
            fstate[F_T] = t
            fstate[F_DT_PREV] = dt_prev
            return REACHED
        a, r, cz = node_forces_np(xi, u, h, mass, moved, bed_s, bed_z, pressure, coulomb, variable, curvature, drag, visc,
                                  shock, dt_prev)
        a = wall_hold_np(xi, u, a, wall)
        dt = stable_dt_np(xi, u, h, mass, cz, pressure, visc, shock, cfl)
        if not (0.0 < dt < np.inf):
            fstate[F_T] = t
            istate[I_WHERE] = -1
            return NONFINITE
        rem = t_target - t
        landing = False
        if dt >= rem:
            dt = rem
            landing = True
        elif 2.0 * dt > rem:
            dt = 0.5 * rem
        dtau = 0.5 * (dt_prev + dt)
        unew = bound_margins_np(kick_np(xi, u, mass, a, r, dtau, implicit), h, cz, pressure)
        unew = wall_hold_np(xi, unew, unew, wall)
        ok = np.isfinite(unew) & np.isfinite(a) & np.isfinite(r)
        if not np.all(ok):
            fstate[F_T] = t
            istate[I_WHERE] = int(np.argmin(ok))
            return NONFINITE
        if (plain_term(variable, "variable") or plain_term(coulomb, "coulomb"))[-1] >= FRICTION_RELEASED:
            moved[:] = update_release_flags_np(u, unew, moved)
        nzu = unew != 0.0
        drop = False
        frozen = bool(np.all((unew[nzu] == u[nzu]) & (xi[nzu] + dt * unew[nzu] == xi[nzu])))
        slow = np.abs(unew) <= dtau * r
        creep = bool(np.all(slow[nzu] & ((moved[nzu] & MOVE_BITS) == FLOWED)))
        u[:] = unew
        moved[nzu & ((moved & MOVE_BITS) == 0)] |= MOVED
        moved[~slow] = (moved[~slow] & ~MOVE_BITS) | FLOWED
        if np.any(nzu) and frozen and stop_at_rest:
            fstate[F_T] = t
            fstate[F_DT_PREV] = dt_prev
            fstate[F_T_REST] = t
            fstate[F_U_RESIDUAL] = float(np.max(np.abs(unew)))
            return AT_REST
        if np.any(nzu) and creep and stop_at_rest and istate[I_STEPS] >= fstate[F_ENDGAME_NEXT]:
            a0, r0, _ = node_forces_np(xi, np.zeros_like(u), h, mass, moved, bed_s, bed_z, pressure, coulomb, variable,
                                       curvature, drag, visc, shock)
            a0 = wall_hold_np(xi, np.zeros_like(u), a0, wall)
            held = bool(np.all((np.abs(a0) <= r0) & (np.abs(u) <= dtau * r0)))
            if held:
                fstate[F_ENDGAME] += 1.0
                fstate[F_ENDGAME_SLIP] = 0.0
            else:
                fstate[F_ENDGAME_NEXT] = istate[I_STEPS] + ENDGAME_RETRY
                p_ = plain_term(pressure, "pressure")
                if ((plain_term(visc, "visc") is not None or plain_term(implicit, "implicit") is not None)
                        and (p_ is None or p_[1] == p_[2])):
                    fstate[F_ENDGAME_SLIP] += 1.0
                    if fstate[F_ENDGAME_SLIP] == 1.0:
                        fstate[F_SLIP_T0] = t
                    drop = bool(fstate[F_ENDGAME_SLIP] >= ENDGAME_DROP and t - fstate[F_SLIP_T0] >= ENDGAME_DROP_TIME
                                and fstate[F_INVISCID] == 0.0)
            if held and fstate[F_ENDGAME] >= ENDGAME_UPDATES:
                fstate[F_T] = t
                fstate[F_DT_PREV] = dt_prev
                fstate[F_T_REST] = t
                fstate[F_U_CREEP] = float(np.max(np.abs(u)))
                u[:] = 0.0
                return AT_REST
        if not (np.any(nzu) and creep):
            fstate[F_ENDGAME_SLIP] = 0.0
        if np.any(nzu):
            istate[I_PENDING] = 0
        elif istate[I_PENDING] == 1:
            if stop_at_rest:
                fstate[F_T] = t
                fstate[F_DT_PREV] = dt_prev
                return AT_REST
        else:
            istate[I_PENDING] = 1
            fstate[F_T_REST] = t
        xn, hn, bad = drift_np(xi, u, dt, mass, h_cap)
        if bad < 0:
            xn, hn, bad = wall_clip_np(xn, mass, hn, h_cap, wall)
        xi[:] = xn
        if bad >= 0:
            fstate[F_T] = t + dt
            istate[I_WHERE] = bad
            return TANGLED
        h[:] = hn
        t = t_target if landing else t + dt
        dt_prev = dt
        istate[I_STEPS] += 1
        fstate[F_DT_SUM] += dt
        fstate[F_DT_MIN] = min(fstate[F_DT_MIN], dt)
        fstate[F_DT_MAX] = max(fstate[F_DT_MAX], dt)
        if drop:
            fstate[F_INVISCID] = 1.0
            fstate[F_T] = t
            fstate[F_DT_PREV] = dt_prev
            return INVISCID
    fstate[F_T] = t
    fstate[F_DT_PREV] = dt_prev
    return CHUNK
