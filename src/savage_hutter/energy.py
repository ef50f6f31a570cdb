"""Mechanical energy of a Savage-Hutter state and its budget, derived from Eqs. (2)-(3) of HSN89.

Derivation (dimensionless variables of NOTES.md; beta = eps K cos zeta)
-----------------------------------------------------------------------
Multiply the momentum balance, Eq. (3),

    u_t + u u_xi = sin zeta - sgn(u) R - eps K cos zeta h_xi,
    R = tan delta (cos zeta + lambda kappa u^2)_+  (+ (c/eps) u^2 / h with drag),

by ``h u`` and use the mass balance, Eq. (2), ``h_t + (h u)_xi = 0``. Term by term:

* inertia: ``h u (u_t + u u_xi) = (h u^2/2)_t + (h u^3/2)_xi`` (kinetic energy and its flux);
* gravity: with the elevation ``Z(xi)`` of the bed (units of L, measured from its top),
  ``dZ/dxi = -sin zeta``, so ``h u sin zeta = -h u Z' = -[(h Z)_t + (h u Z)_xi]``: the potential
  energy density is ``h Z`` -- the bed's own elevation, exact on every bed, curved or not (the same
  factor rho g H L^2 scales the kinetic and potential energies, so no eps appears here);
* earth pressure, with K constant: ``-beta h h_xi u`` and ``(beta h^2/2)_t = -beta h (h u)_xi`` add to
  ``-beta (h^2 u)_xi = -(beta h^2 u)_xi + beta' h^2 u``; the pressure energy density is ``beta h^2/2``,
  the potential energy of the column's thickness about its base (for K = 1, ``eps h^2 cos zeta / 2``);
* friction and drag: ``-h |u| R <= 0`` (the curvature load is never taken below zero, so R >= 0).

Hence, with

    E = int [ h u^2/2 + h Z(xi) + beta(xi) h^2/2 ] dxi,

    dE/dt = - int h |u| R dxi                         (D: basal friction and drag, >= 0 dissipated)
            + int beta'(xi) h^2 u dxi                   (W: the curved-bed remainder)
            + int eps (K_ref - K) cos zeta h h_xi u dxi (P_K: K differs from the K_ref used in E)
            - (what the scheme dissipates numerically, at shocks and fronts).

On a plane with constant K (isotropic pressure, delta = phi, or earth pressure off) ``W = P_K = 0`` and
E can only fall. On a curved bed ``beta' = eps K sin zeta lambda kappa`` (zeta' = -lambda kappa) is not
zero: the model of Eq. (3) has no exact energy there (no density e(h, xi) closes the budget, since the
remainder is quadratic in h); the treatment here keeps ``beta(xi)`` local in E and books the remainder
``W`` explicitly, so ``E - int_0^t W dt`` is what cannot rise. For the conservative form of Tai et al.
(2002), ``(hu)_t + (h u^2 + beta h^2/2)_xi = h s``, the same steps give the remainder ``W / 2``; a solver
that adds the term ``h^2/2 dbeta/dxi`` back (so that it solves Eq. 3) has ``W``. Where K switches
between K_act and K_pass (Eq. 13), E is evaluated with a reference ``K_ref`` (K_act by default) and the
power ``P_K`` of the difference is booked; that budget is reported, not asserted.

Mass that leaves the lower end of the bed (``Result.mass_out``, Eulerian) carries its energy away; E
books it at rest at the bed's end, ``mass_out * Z(end)`` (its kinetic and pressure energy at the
outlet are dropped), so E stays a functional that can only fall where the model's E does.

Discretely, each cell contributes its mass ``m_i = h_i w_i`` (width ``w_i``) times
``u_i^2/2 + Z(x_i) + beta(x_i) h_i / 2``. For the Lagrangian result ``u_i`` is the mean of the two
boundary velocities (what the Result holds), so its kinetic energy is a slight underestimate of the
scheme's own (mean of squares); when the Result carries the boundary velocities (``info["u_edges"]``,
one row per output) the kinetic energy is taken from them with the lumped boundary masses instead,
the scheme's own ``sum M_j u_j^2 / 2``: ``info["nodal_masses"]`` when the result gives them (the
Lagrangian scheme's: a quarter of the margin cell at a margin, lagrangian.moving_mesh, **Lumped masses**),
else ``M_j = (m_{j-1} + m_j) / 2``. Where the result gives the scheme's lumped masses and its boundary
positions (``info["edges"]``) the potential energy is read the same way, ``sum M_j Z(xi_j)`` (session 12,
stress_findings.md lag13 addendum): the scheme's gravity acts on those masses at the boundaries, and this is
the only potential of them under which a rigid slide accelerates as one. With the cell centres instead
(``sum m_i Z(x_i)``) the two readings differ in the margin cells alone, by ``sin zeta (m_0 dl_0 - m_{n-1}
dl_{n-1}) / 4`` on a plane, which is of the order of the energy a pile near its threshold releases: a margin
cell that stretches while the other end is held showed a rise the scheme does not make (10.5 times the energy
released, ``wall-frictionless-rear-small-cap`` at 16 cells). Everything is dimensionless: E is in units of
rho g H L^2 per unit width.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .effects import CoulombFriction, Drag, EarthPressure, VariableFriction, build_effects, find_effect

__all__ = ["EnergySeries", "EnergyBudget", "cell_widths", "state_energy", "energy_series", "energy_budget"]


@dataclass(frozen=True)
class EnergySeries:
    """Mechanical energy per output time, the functional E of this module (dimensionless).

    Attributes
    ----------
    t : ndarray
        Output times.
    kinetic, potential, pressure : ndarray
        ``sum m u^2/2``, ``sum m Z(x)``, ``sum m beta h/2`` per output time.
    outflow : ndarray
        ``mass_out * Z(bed end)``: the mass that left the bed, booked at rest at the outlet.
    total : ndarray
        Their sum, E.
    k_ref : float
        The earth-pressure coefficient used in ``pressure``.
    constant_k : bool
        True when K does not depend on the flow (E is then a Lyapunov functional on a plane).
    """

    t: np.ndarray
    kinetic: np.ndarray
    potential: np.ndarray
    pressure: np.ndarray
    outflow: np.ndarray
    total: np.ndarray
    k_ref: float
    constant_k: bool


@dataclass(frozen=True)
class EnergyBudget:
    """The budget of :class:`EnergySeries` over a run: what fell, where it went (all dimensionless).

    ``dissipated[k]``, ``curved_work[k]`` and ``k_work[k]`` are the time integrals (trapezoid over the
    output times) of D, W and P_K of the module docstring from t[0] to t[k]; ``numerical[k] =
    E[0] - E[k] - dissipated[k] + curved_work[k] + k_work[k]`` is what the scheme itself removed (it
    includes the quadrature error of the time integrals: dense output times make it small).
    ``corrected = E - curved_work - k_work`` is the energy that cannot rise in the continuous model.
    """

    series: EnergySeries
    dissipated: np.ndarray
    curved_work: np.ndarray
    k_work: np.ndarray
    numerical: np.ndarray
    corrected: np.ndarray

    def summary(self) -> str:
        """One line: E at start and end, and the shares of the drop."""
        E = self.series.total
        drop = E[0] - E[-1]
        scale = abs(drop) if drop != 0.0 else 1.0
        return (f"E0 = {E[0]:.6g}, E_end = {E[-1]:.6g}, drop = {drop:.4g}: friction/drag "
                f"{self.dissipated[-1] / scale:.1%}, curved-bed work {-self.curved_work[-1] / scale:+.1%}, "
                f"K switching {-self.k_work[-1] / scale:+.1%}, numerical {self.numerical[-1] / scale:.1%}")


def cell_widths(result, k: int) -> np.ndarray:
    """Widths of the cells of output ``k`` of a Result (what turns ``h`` into masses).

    Uses ``result.info["edges"]`` when the solver provides it. Otherwise: Eulerian (fixed grid) the
    spacing of the cell centres; Lagrangian the boundaries rebuilt from the rear margin and the cell
    centres (each centre is the midpoint of its two boundaries, Eq. 12).
    """
    edges = result.info.get("edges") if isinstance(result.info, dict) else None
    if edges is not None:
        e = np.asarray(edges, dtype=float)
        e = e[k] if e.ndim == 2 else e
        return np.diff(e)
    x = np.asarray(result.x[k], dtype=float)
    if x.size == 1:
        return np.array([float(result.front[k] - result.rear[k])])
    if result.solver == "lagrangian":
        e = np.empty(x.size + 1)
        e[0] = float(result.rear[k])
        for i in range(x.size):
            e[i + 1] = 2.0 * x[i] - e[i]
        return np.diff(e)
    dx = np.diff(x)
    return np.concatenate([dx[:1], 0.5 * (dx[1:] + dx[:-1]), dx[-1:]])


def _k_ref(effects) -> tuple[float, float, bool]:
    """(k_ref, eps, constant) for the earth-pressure term: K_act by default; 0 when pressure is off."""
    ep = find_effect(effects, EarthPressure)
    if ep is None:
        return 0.0, 0.0, True
    return ep.k_act, ep.eps, ep.constant_k


def state_energy(scene, x, h, u, widths, k_ref: float | None = None) -> tuple[float, float, float]:
    """Kinetic, potential and earth-pressure energy of one state, the functional E of this module.

    Parameters
    ----------
    scene : Scene
    x, h, u, widths : array_like
        Cell positions, thicknesses, velocities and widths (dimensionless).
    k_ref : float, optional
        K in the pressure energy; default K_act of the scene (0 when earth pressure is off).

    Returns
    -------
    (kinetic, potential, pressure) : tuple of float
    """
    eff = build_effects(scene)
    kr, eps, _ = _k_ref(eff)
    if k_ref is not None:
        kr = k_ref
    x = np.asarray(x, float)
    h = np.asarray(h, float)
    u = np.asarray(u, float)
    m = h * np.asarray(widths, float)
    _, Z = scene.bed.xy(x)
    beta = eps * kr * np.cos(scene.bed.zeta(x))
    return (float(np.sum(0.5 * m * u * u)), float(np.sum(m * Z)), float(np.sum(0.5 * m * beta * h)))


def energy_series(result, scene, k_ref: float | None = None) -> EnergySeries:
    """Mechanical energy E (kinetic + gravitational + earth pressure) at every output time of a Result.

    See the module docstring for the derivation from Eqs. (2)-(3).
    """
    eff = build_effects(scene)
    kr, _, const = _k_ref(eff)
    if k_ref is not None:
        kr = k_ref
    n = len(result.t)
    ke, pe, we = np.empty(n), np.empty(n), np.empty(n)
    info = result.info if isinstance(result.info, dict) else {}
    u_edges = info.get("u_edges")
    edges = info.get("edges")
    nodal = info.get("nodal_masses")
    nodal = None if nodal is None else np.asarray(nodal, float)
    for k in range(n):
        w = cell_widths(result, k)
        ke[k], pe[k], we[k] = state_energy(scene, result.x[k], result.h[k], result.u[k], w, kr)
        if u_edges is not None and np.ndim(u_edges) == 2:
            # Lagrangian: the boundary velocities with the lumped boundary masses (the scheme's own
            # kinetic energy, sum M_j u_j^2 / 2), not the cell means
            if nodal is not None:
                M = nodal
            else:
                m = np.asarray(result.h[k], float) * w
                M = np.concatenate([[0.5 * m[0]], 0.5 * (m[1:] + m[:-1]), [0.5 * m[-1]]])
            ue = np.asarray(u_edges[k], float)
            ke[k] = float(np.sum(0.5 * M * ue * ue))
            if nodal is not None and edges is not None and np.ndim(edges) == 2:
                # the scheme's own potential: its lumped masses at its boundaries (module docstring)
                pe[k] = float(np.sum(M * scene.bed.xy(np.asarray(edges[k], float))[1]))
    mo = np.zeros(n) if result.mass_out is None else np.asarray(result.mass_out, float)
    out = mo * scene.bed.xy(scene.bed.end)[1]
    return EnergySeries(np.asarray(result.t, float), ke, pe, we, out, ke + pe + we + out, kr, const)


def _rates(scene, effects, x, h, u, w, front, rear, k_ref, form_factor):
    """(D, W, P_K) of the module docstring for one state."""
    bed = scene.bed
    zeta = bed.zeta(x)
    cz = np.cos(zeta)
    lk = bed.lam_kappa(x)
    m = h * w
    wet = h > 0.0
    au = np.abs(u)
    # friction, Eqs. (1), (3), (20)
    fr = find_effect(effects, CoulombFriction)
    vf = find_effect(effects, VariableFriction)
    curv = (fr.curvature if fr is not None else vf.curvature)
    if vf is not None:
        g = 0.5 * (front - rear)
        r = np.clip((x - 0.5 * (front + rear)) / g, -1.0, 1.0) if g > 0.0 else np.zeros_like(x)
        mu = 0.5 * ((vf.mu_f - vf.mu_r) * r + (vf.mu_f + vf.mu_r))
    else:
        mu = np.full_like(x, fr.mu)
    load = cz + (lk * u * u if curv else 0.0)
    D = float(np.sum(m * au * mu * np.maximum(load, 0.0)))
    dr = find_effect(effects, Drag)
    if dr is not None:
        D += float(np.sum(np.where(wet, w * dr.c_over_eps * au ** 3, 0.0)))
    ep = find_effect(effects, EarthPressure)
    if ep is None or x.size < 2:
        return D, 0.0, 0.0
    # curved-bed remainder W: beta' h^2 u with beta' = eps K sin zeta lambda kappa
    W = form_factor * float(np.sum(w * ep.eps * k_ref * np.sin(zeta) * lk * h * h * u))
    PK = 0.0
    if not ep.constant_k or k_ref != ep.k_act:
        dudx = np.gradient(u, x)
        dhdx = np.gradient(h, x)
        K = np.where(dudx >= 0.0, ep.k_act, ep.k_pass)
        PK = float(np.sum(w * ep.eps * (k_ref - K) * cz * h * dhdx * u))
    return D, W, PK


def _cumtrapz(t, f):
    out = np.zeros_like(f)
    if f.size > 1:
        out[1:] = np.cumsum(0.5 * (f[1:] + f[:-1]) * np.diff(t))
    return out


def energy_budget(result, scene, form: str = "eq3", k_ref: float | None = None) -> EnergyBudget:
    """The energy budget of a run (module docstring): E, friction work, curved-bed and K-switch work.

    Parameters
    ----------
    result : Result
    scene : Scene
    form : {"eq3", "conservative"}
        The form of the momentum balance the solver integrates: Eq. (3) (remainder W) or the
        conservative form of Tai et al. (2002) without the ``h^2/2 dbeta/dxi`` term (remainder W/2).
    k_ref : float, optional
        K in the pressure energy (default K_act).
    """
    if form not in ("eq3", "conservative"):
        raise ValueError(f"form must be 'eq3' or 'conservative', got {form!r}")
    series = energy_series(result, scene, k_ref)
    eff = build_effects(scene)
    n = len(result.t)
    D, W, PK = np.zeros(n), np.zeros(n), np.zeros(n)
    ff = 1.0 if form == "eq3" else 0.5
    for k in range(n):
        x = np.asarray(result.x[k], float)
        D[k], W[k], PK[k] = _rates(scene, eff, x, np.asarray(result.h[k], float), np.asarray(result.u[k], float),
                                   cell_widths(result, k), float(result.front[k]), float(result.rear[k]),
                                   series.k_ref, ff)
    t = series.t
    dis, cw, kw = _cumtrapz(t, D), _cumtrapz(t, W), _cumtrapz(t, PK)
    E = series.total
    num = E[0] - E - dis + cw + kw
    return EnergyBudget(series, dis, cw, kw, num, E - cw - kw)

