"""Pointwise laws of the Savage-Hutter model, each written once (HSN89 Eqs. 1, 3, 5, 20).

The scalar laws below use only arithmetic and ``math``/``numpy`` calls that numba compiles, so a solver
can ``numba.njit`` them into its kernels instead of writing them again; they also work element-wise on
numpy arrays where noted. All angles are radians, all quantities dimensionless (NOTES.md scaling).
"""

from __future__ import annotations

import math

import numpy as np

__all__ = [
    "earth_pressure",
    "select_k",
    "basal_resistance",
    "coulomb_update",
    "coulomb_update_exact",
    "variable_mu",
    "drag_resistance",
]


def earth_pressure(phi: float, delta: float) -> tuple[float, float]:
    """Active and passive earth-pressure coefficients, Eq. (5) of HSN89 (with its square root).

    ``K_act/pass = 2 / cos^2 phi * (1 -/+ sqrt(1 - cos^2 phi / cos^2 delta)) - 1``

    Parameters
    ----------
    phi, delta : float
        Internal and basal friction angles in radians, ``0 <= delta <= phi < pi/2``.

    Returns
    -------
    (k_act, k_pass) : tuple of float
        ``k_act <= k_pass``; equal (``2/cos^2 phi - 1``) at ``delta = phi``.

    Raises
    ------
    ValueError
        If ``delta > phi`` (the coefficient is not real) or an angle is out of range.
    """
    if not (0.0 < phi < 0.5 * math.pi) or not (0.0 <= delta < 0.5 * math.pi):
        raise ValueError(f"friction angles out of range: phi = {phi!r}, delta = {delta!r} (radians)")
    if delta > phi:
        raise ValueError(f"bed friction angle delta = {math.degrees(delta):g} deg exceeds the internal "
                         f"friction angle phi = {math.degrees(phi):g} deg: Eq. (5) has no real value")
    c2p = math.cos(phi) ** 2
    root = math.sqrt(max(0.0, 1.0 - c2p / math.cos(delta) ** 2))
    return 2.0 / c2p * (1.0 - root) - 1.0, 2.0 / c2p * (1.0 + root) - 1.0


def select_k(dudxi: float, k_act: float, k_pass: float) -> float:
    """Eq. (13): K_act where the material extends (du/dxi > 0), K_pass where it is compressed.

    At du/dxi = 0 exactly the active value is taken (the paper's ``>=``). Scalar (numba-compatible);
    on arrays use ``np.where(dudxi >= 0, k_act, k_pass)``.
    """
    return k_act if dudxi >= 0.0 else k_pass


def basal_resistance(u: float, zeta: float, lam_kappa: float, mu: float) -> float:
    """Magnitude of the Coulomb basal resistance, Eqs. (1) and (3): ``mu (cos zeta + lambda kappa u^2)``.

    ``mu = tan delta`` (or the local value of Eq. 20). The curvature load ``lambda kappa u^2`` enters the
    normal load; a convex bed can unload the base, and the load is never taken below zero (no
    tension at the base). Pass ``lam_kappa = 0`` where curvature is not simulated.
    """
    load = math.cos(zeta) + lam_kappa * u * u
    return mu * load if load > 0.0 else 0.0


def drag_resistance(u: float, h: float, c_over_eps: float, h_min: float) -> float:
    """Magnitude of the viscous ("fluidization") drag of Eq. (1) in dimensionless form: ``(c/eps) u^2 / h``.

    It grows without bound as h -> 0 at the margins; ``h`` is taken no smaller than ``h_min`` so the
    value stays finite. The stopping rule of :func:`coulomb_update` keeps it from reversing motion.
    """
    return c_over_eps * u * u / (h if h > h_min else h_min)


def variable_mu(xi: float, rear: float, front: float, mu_f: float, mu_r: float) -> float:
    """Eq. (20): ``mu(xi) = 1/2 [(mu_F - mu_R)(xi - x0)/g + (mu_F + mu_R)]`` over the pile.

    ``x0 = (front + rear)/2`` and ``g = (front - rear)/2`` are the pile's current centre and half-length;
    outside the pile the value is held at the end value (mu_R behind the rear, mu_F ahead of the front).
    """
    g = 0.5 * (front - rear)
    if g <= 0.0:
        return 0.5 * (mu_f + mu_r)
    r = (xi - 0.5 * (front + rear)) / g
    if r > 1.0:
        r = 1.0
    elif r < -1.0:
        r = -1.0
    return 0.5 * ((mu_f - mu_r) * r + (mu_f + mu_r))


def coulomb_update(u: float, a_drive: float, resistance: float, dt: float) -> float:
    """The stopping rule: advance ``u`` by ``dt`` under a driving acceleration and a resisting one.

    Friction opposes motion, can stop it, and never reverses it; a point at rest stays at rest while
    the driving force is within the resistance (static friction):

        u* = u + dt a_drive
        u_new = 0                                  if |u*| <= dt R
        u_new = u* - dt R sgn(u*)                  otherwise

    This is the exact update of ``du/dt = a - R sgn(u)`` (set-valued at u = 0) for constant a and R
    over the step, except where the drive opposes the motion and exceeds the resistance (``u a < 0``,
    ``|a| > R``) and the point stops within the step: the exact solution then reverses, while this
    rule returns 0 when ``|u + dt a| <= dt R`` (the reversal delayed to the next step) and otherwise
    applies the resistance against the final direction over the whole step
    (:func:`coulomb_update_exact` is exact there too). ``resistance``
    (R >= 0) is :func:`basal_resistance` plus any drag. The same rule applies to the momentum ``hu``
    with ``h a`` and ``h R``.
    """
    us = u + dt * a_drive
    lim = dt * resistance
    if us > lim:
        return us - lim
    if us < -lim:
        return us + lim
    if abs(us) <= lim:
        return 0.0
    return us + lim  # a NaN in u, a_drive or resistance propagates: it is never swallowed as "at rest"


def coulomb_update_exact(u: float, a_drive: float, resistance: float, dt: float) -> float:
    """:func:`coulomb_update`, exact also where the motion reverses within the step.

    When the drive opposes the motion and exceeds the resistance (``u a < 0``, ``|a| > R``), the point
    stops at ``t* = |u| / (R + |a|)``; if ``t* < dt`` it then moves off in the drive's direction, with the
    net acceleration ``a - R sgn(a)``, for the rest of the step:

        u_new = (a - R sgn a) (dt - t*)

    where :func:`coulomb_update` returns 0 (the reversal delayed to the next step: a velocity error of
    up to ``(|a| - R) dt`` at each reversal) or, when ``|u + dt a| > dt R``, ``u + dt (a - R sgn a)``
    (the resistance against the final direction over the whole step: an error of
    ``2 R |u| / (R + |a|)``). Every other case is :func:`coulomb_update`'s, computed by
    the same operations (bit for bit). A NaN propagates.
    """
    us = u + dt * a_drive
    lim = dt * resistance
    if u * a_drive < 0.0 and abs(a_drive) > resistance:
        tr = abs(u) / (resistance + abs(a_drive))
        if tr < dt:
            if a_drive > 0.0:
                return (a_drive - resistance) * (dt - tr)
            return (a_drive + resistance) * (dt - tr)
    if us > lim:
        return us - lim
    if us < -lim:
        return us + lim
    if abs(us) <= lim:
        return 0.0
    return us + lim


def coulomb_update_exact_array(u: np.ndarray, a_drive: np.ndarray, resistance: np.ndarray, dt) -> np.ndarray:
    """Element-wise :func:`coulomb_update_exact` on arrays (the numpy twin)."""
    u = np.asarray(u, float)
    a = np.asarray(a_drive, float)
    r = np.asarray(resistance, float)
    with np.errstate(divide="ignore", invalid="ignore"):
        tr = np.abs(u) / (r + np.abs(a))
    rev = (u * a < 0.0) & (np.abs(a) > r) & (tr < dt)
    net = np.where(a > 0.0, a - r, a + r)
    return np.where(rev, net * (dt - tr), coulomb_update_array(u, a, r, dt))


def coulomb_update_array(u: np.ndarray, a_drive: np.ndarray, resistance: np.ndarray, dt) -> np.ndarray:
    """Element-wise :func:`coulomb_update` on arrays (the numpy twin used by tests and numpy paths)."""
    us = u + dt * a_drive
    lim = dt * resistance
    return np.where(us > lim, us - lim, np.where(us < -lim, us + lim, np.where(np.abs(us) <= lim, 0.0, us + lim)))
