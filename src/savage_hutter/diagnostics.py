"""How sound a computed result is: the stress suite's measures, for any result of either solver.

A result can be finite, conserve its mass and come to rest, and still carry a numerical artefact: a
grid-scale wiggle at a shock, a deposit that no static friction could hold, an energy that rises where the
model's energy can only fall. :func:`health` measures each of these on one :class:`~savage_hutter.Result`
and names what is suspicious (:attr:`Health.concerns`), with the bounds the stress suite (``tests/stress``,
issue 7) holds both solvers to:

* **finite** and **h >= 0** at every output time;
* **mass**: ``mass + mass_out`` stays the released volume (relative error at most :data:`MASS_RTOL`);
* **energy**: where K is constant (isotropic pressure, delta = phi, or no earth pressure) the mechanical
  energy of :mod:`savage_hutter.energy`, corrected for the curved-bed remainder, cannot rise in the model;
  a rise of more than :data:`ENERGY_C` / cells of the energy released (or of the peak kinetic energy, if
  larger) is a concern. Where K switches (Eq. 13) the budget has the power of the switch in it: the rise is
  measured and shown, not judged;
* **grid-scale oscillation** (:func:`oscillation`): the second difference of h over consecutive wet cells
  (counted where it exceeds :data:`OSC_AMPLITUDE` of the peak thickness) changes sign at most
  ``max(OSC_BOUND, OSC_PER_WET * wet cells)`` times (a profile resolved with 16 or more cells per
  wavelength may have that many inflections however long it is), and never alternates (+ - + ...) over more than
  :data:`OSC_ALTERNATION` consecutive cells from :data:`OSC_FROM_CELLS` cells on, or
  :data:`OSC_ALTERNATION_COARSE` from :data:`OSC_COARSE_FROM_CELLS` (the fuzz's bound at its 16-24 cells);
  below that a pile is only a few cells long and every feature is grid scale;
* **rest**: a result with a stop time has ``u`` exactly 0 at its end, and its deposit is a static
  equilibrium (:func:`equilibrium_excess`: every interface between wet cells held by friction for some K in
  [K_act, K_pass]).
* **the bed's ends**: a front past the bed's lower end (``beyond_end`` > 0) or a rear above its top
  (``beyond_top`` > 0) is a concern. The Eulerian grid ends at both: a wall at the top, an outlet at the
  lower end that lets the mass out (``mass_out``, booked at the outlet). The Lagrangian mesh is not bounded
  by the bed (its option ``top="wall"`` gives it the wall at the top) and carries on along the bed's
  straight continuations at the end angles, so there the two solvers no longer solve the same problem, and
  the mass is not on the scene's bed.

The stress suite asserts these (``tests/stress/invariants.py`` uses the measures of this module); the
run-out harness (``python -m comparisons.runout``) reports them for its runs.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .effects import CoulombFriction, EarthPressure, VariableFriction, build_effects, find_effect
from .energy import cell_widths, energy_budget
from .physics import variable_mu

__all__ = ["Health", "health", "oscillation", "worst_oscillation", "wet_cells", "energy_rise", "energy_form",
           "equilibrium_excess", "constant_k", "MASS_RTOL", "OSC_REL", "OSC_AMPLITUDE", "ENERGY_C", "OSC_BOUND",
           "OSC_PER_WET", "OSC_ALTERNATION", "OSC_FROM_CELLS",
           "OSC_ALTERNATION_COARSE", "OSC_COARSE_FROM_CELLS"]

#: Relative mass error allowed: round-off of the sums over many steps.
MASS_RTOL = 1e-11
#: Thickness below this fraction of the peak is dry for :func:`oscillation` and :func:`wet_cells`.
OSC_REL = 1e-6
#: Second differences smaller than this fraction of the peak thickness have no sign (the stress suite's).
OSC_AMPLITUDE = 1e-2
#: Energy bound: the corrected energy may rise by at most ENERGY_C / cells of the energy released.
ENERGY_C = 0.2
#: Sign changes of the second difference of h allowed at any output time, at any resolution.
OSC_BOUND = 16
#: Sign changes allowed per wet cell beyond OSC_BOUND (two per wavelength of 16 cells).
OSC_PER_WET = 1.0 / 8.0
#: Longest alternation (+ - + ...) over consecutive cells allowed from OSC_FROM_CELLS cells on.
OSC_ALTERNATION = 4
OSC_FROM_CELLS = 32
#: The alternation allowed from OSC_COARSE_FROM_CELLS to OSC_FROM_CELLS cells (the fuzz's, tests/stress/test_fuzz.py).
OSC_ALTERNATION_COARSE = 5
OSC_COARSE_FROM_CELLS = 16


def constant_k(scene) -> bool:
    """True when K does not depend on the flow (isotropic, delta = phi, or no earth pressure)."""
    ep = find_effect(build_effects(scene), EarthPressure)
    return ep is None or ep.constant_k


def energy_form(res) -> str:
    """The momentum form a result's solver integrates, for the curved-bed remainder of the energy budget:
    ``"eq3"`` (Eq. 3; the Lagrangian scheme, and the Eulerian with ``beta_gradient = "source"``) or
    ``"conservative"`` (Tai et al.'s form, the Eulerian with ``beta_gradient = "none"``)."""
    if (res.solver or "") != "eulerian":
        return "eq3"
    info = getattr(res, "info", {}) or {}
    return "eq3" if info.get("beta_gradient", "source") == "source" else "conservative"


def energy_rise(res, scene, form: str = "eq3", budget=None) -> tuple[float, float, str]:
    """Largest rise of the corrected energy from any output time to a later one, the energy scale it is
    measured against, and the budget summary line.

    The scale is the energy released (E0 - min E) or, if larger, the peak kinetic energy: a nearly
    frictionless slide converts potential into kinetic energy while E hardly falls, and its numerical
    errors are a fraction of what is in motion. ``budget``: the result's
    :func:`~savage_hutter.energy.energy_budget` in ``form``, if already at hand."""
    b = energy_budget(res, scene, form) if budget is None else budget
    c = b.corrected
    running_min = np.minimum.accumulate(c)
    rise = float(np.max(c - running_min))
    scale = max(float(c[0] - np.min(c)), float(np.max(b.series.kinetic)))
    return rise, scale, b.summary()


def oscillation(x, h, rel: float = OSC_REL) -> tuple[int, int]:
    """(sign changes, longest alternation) of the second divided difference of h over wet cells.

    Wet cells are those with h above ``rel`` of the peak; within each run of consecutive wet cells the
    second divided difference, scaled by the local spacing squared (the plain second difference on a
    uniform grid), is given a sign where its magnitude exceeds ``rel`` times the peak. Returns the
    number of sign changes summed over the runs, and the longest stretch of consecutive cells whose
    signs alternate (+ - + ... : a grid-scale oscillation).
    """
    x = np.asarray(x, float)
    h = np.asarray(h, float)
    hmax = float(np.max(h)) if h.size else 0.0
    if hmax <= 0.0:
        return 0, 0
    wet = h > rel * hmax
    changes = 0
    longest = 0
    i = 0
    n = h.size
    while i < n:
        if not wet[i]:
            i += 1
            continue
        j = i
        while j < n and wet[j]:
            j += 1
        if j - i >= 3:
            xs, hs = x[i:j], h[i:j]
            dxl, dxr = np.diff(xs)[:-1], np.diff(xs)[1:]
            sl = np.diff(hs) / np.diff(xs)
            dd = 2.0 * (sl[1:] - sl[:-1]) / (dxl + dxr) * (0.5 * (dxl + dxr)) ** 2
            sig = np.where(np.abs(dd) > rel * hmax, np.sign(dd), 0.0)
            nz = sig[sig != 0.0]
            changes += int(np.count_nonzero(nz[1:] != nz[:-1]))
            # alternation over *consecutive* cells
            run = 1
            for a, b in zip(sig[:-1], sig[1:]):
                run = run + 1 if (a != 0.0 and b == -a) else 1
                longest = max(longest, run if run > 1 else 0)
        i = j
    return changes, longest


def wet_cells(h, rel: float = OSC_REL) -> int:
    """Number of cells with h above ``rel`` of the peak (the cells :func:`oscillation` looks at)."""
    h = np.asarray(h, float)
    hmax = float(np.max(h)) if h.size else 0.0
    return int(np.count_nonzero(h > rel * hmax)) if hmax > 0.0 else 0


def worst_oscillation(res, rel: float = OSC_AMPLITUDE) -> dict:
    """The largest sign-change count and the longest alternation of :func:`oscillation` over a result's
    output times, each with the output index and time where it occurs, and the output where the sign
    changes most exceed ``max(OSC_BOUND, OSC_PER_WET * wet cells)`` (``over``: (changes, allowed, t), or
    None)."""
    worst = {"sign_changes": 0, "sign_changes_t": None, "alternation": 0, "alternation_t": None,
             "alternation_k": None, "over": None}
    excess = 0.0
    for k in range(len(res.t)):
        c, a = oscillation(res.x[k], res.h[k], rel)
        allowed = max(OSC_BOUND, OSC_PER_WET * wet_cells(res.h[k], rel))  # the same wet cells as oscillation()
        if c - allowed > excess:
            excess = c - allowed
            worst["over"] = (c, allowed, float(res.t[k]))
        if c > worst["sign_changes"]:
            worst.update(sign_changes=c, sign_changes_t=float(res.t[k]))
        if a > worst["alternation"]:
            worst.update(alternation=a, alternation_t=float(res.t[k]), alternation_k=k)
    return worst


def equilibrium_excess(res, scene, k: int = -1, rel: float = 1e-3) -> tuple[float, float]:
    """How far the state of output ``k`` is from static equilibrium: the largest excess of the driving
    force over static friction, ``min_{K in [K_act, K_pass]} |sin zeta - eps K cos zeta h_xi| - mu cos
    zeta``, over the interfaces between consecutive wet cells (h above ``rel`` of the peak). At rest K is
    set-valued like friction (du/dxi = 0), hence the interval. Returns (excess, where); excess <= 0
    means every interface is held, as a deposit must be. Independent of how a solver decides "rest"."""
    x = np.asarray(res.x[k], float)
    h = np.asarray(res.h[k], float)
    if h.size < 2 or np.max(h) <= 0.0:
        return -math.inf, math.nan
    wet = h > rel * np.max(h)
    pair = wet[1:] & wet[:-1]
    if not np.any(pair):
        return -math.inf, math.nan
    xm = 0.5 * (x[1:] + x[:-1])[pair]
    hx = (np.diff(h) / np.diff(x))[pair]
    z = scene.bed.zeta(xm)
    eff = build_effects(scene)
    ep = find_effect(eff, EarthPressure)
    ka, kp, eps = (ep.k_act, ep.k_pass, ep.eps) if ep is not None else (0.0, 0.0, 0.0)
    d1 = np.sin(z) - eps * ka * np.cos(z) * hx
    d2 = np.sin(z) - eps * kp * np.cos(z) * hx
    lo, hi = np.minimum(d1, d2), np.maximum(d1, d2)
    drive = np.where((lo <= 0.0) & (hi >= 0.0), 0.0, np.minimum(np.abs(lo), np.abs(hi)))
    vf = find_effect(eff, VariableFriction)
    if vf is not None:
        mu = np.array([variable_mu(float(xx), float(res.rear[k]), float(res.front[k]), vf.mu_f, vf.mu_r)
                       for xx in xm])
    else:
        cf = find_effect(eff, CoulombFriction)
        mu = 0.0 if cf is None else cf.mu
    ex = drive - mu * np.cos(z)
    i = int(np.argmax(ex))
    return float(ex[i]), float(xm[i])


@dataclass
class Health:
    """What :func:`health` measured on one result, and the concerns it raises (empty: nothing found)."""

    solver: str
    cells: int
    finite: bool
    min_h: float
    mass_error: float
    constant_k: bool
    energy_rise: float | None          # relative to the energy released or in motion; None if not finite
    energy_bound: float                # ENERGY_C / cells (judged only where K is constant)
    sign_changes: int
    alternation: int
    alternation_t: float | None
    at_rest: bool                      # a stop time, and u exactly 0 at the last output
    equilibrium_excess: float | None   # of the last output, for a result at rest (<= 0: held)
    equilibrium_xi: float | None
    beyond_end: float = 0.0            # how far the front went past the bed's lower end (0: never)
    beyond_top: float = 0.0            # how far the rear went above the bed's top (0: never)
    concerns: list[str] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        return not self.concerns

    def as_dict(self) -> dict:
        return {k: getattr(self, k) for k in self.__dataclass_fields__} | {"ok": self.ok}


def health(res, scene, form: str | None = None) -> Health:
    """Measure one result against the stress suite's bounds (module docstring); never raises on a bad
    result: a non-finite one is reported as such, and nothing else is measured on it.

    ``form`` is the momentum form for the energy budget (default: :func:`energy_form` of the result)."""
    cells = int(res.cells or np.asarray(res.h[0]).size)
    solver = str(res.solver or "?")
    arrays = [np.asarray(getattr(res, name), dtype=float) for name in ("t", "h", "u", "front", "rear", "mass")]
    finite = all(bool(np.all(np.isfinite(a))) for a in arrays)
    ck = constant_k(scene)
    bound = ENERGY_C / cells
    if not finite:
        return Health(solver, cells, False, math.nan, math.nan, ck, None, bound, 0, 0, None, False, None, None,
                      concerns=["not finite: NaN or inf in the result"])
    concerns = []
    h = np.asarray(res.h, float)
    min_h = float(np.min(h))
    if min_h < 0.0:
        k, i = np.argwhere(h < 0.0)[0]
        concerns.append(f"negative thickness h = {min_h:.3e} (first at t = {res.t[k]:.4g})")
    m0 = scene.release.volume
    total = np.asarray(res.mass, float) + np.asarray(res.mass_out, float)
    mass_error = float(np.max(np.abs(total - m0))) / m0
    if mass_error > MASS_RTOL:
        concerns.append(f"mass not conserved: relative error {mass_error:.2e} (> {MASS_RTOL:.0e})")
    budget = energy_budget(res, scene, form or energy_form(res))
    rise, scale, _ = energy_rise(res, scene, budget=budget)
    b0 = float(budget.series.total[0])
    rel_rise = 0.0 if rise <= 1e-12 * max(1.0, abs(b0)) else (rise / scale if scale > 0 else math.inf)
    if ck and rel_rise > bound:
        concerns.append(f"the energy rose by {rel_rise:.2e} of the energy released, where K is constant and the "
                        f"model's energy cannot rise (> {ENERGY_C:g}/cells = {bound:.2e})")
    osc = worst_oscillation(res)
    if osc["over"] is not None:
        c, allowed, t = osc["over"]
        concerns.append(f"{c} sign changes of the second difference of h at t = {t:.4g} (> {allowed:.4g})")
    alt_bound = (OSC_ALTERNATION if cells >= OSC_FROM_CELLS else
                 OSC_ALTERNATION_COARSE if cells >= OSC_COARSE_FROM_CELLS else None)
    if alt_bound is not None and osc["alternation"] > alt_bound:
        k = osc["alternation_k"]
        concerns.append(f"grid-scale oscillation: the second difference of h alternates over {osc['alternation']} "
                        f"consecutive cells at t = {osc['alternation_t']:.4g} (> {alt_bound} at {cells} cells), "
                        f"{_span(res, k)}")
    at_rest = res.stop_time is not None and bool(np.all(np.asarray(res.u[-1], float) == 0.0))
    if res.stop_time is not None and not at_rest:
        concerns.append(f"a stop time ({res.stop_time:.4g}) but max |u| = {np.max(np.abs(res.u[-1])):.3e} at the end")
    front = np.asarray(res.front, float)
    beyond = max(0.0, float(np.max(front)) - float(scene.bed.end)) if front.size else 0.0
    if beyond > 0.0:
        k = int(np.argmax(front))
        concerns.append(f"the front went {beyond:.4g} past the bed's lower end (xi = {scene.bed.end:.4g}, at t = "
                        f"{res.t[k]:.4g}): the mesh carried on along the bed's straight continuation")
    rear = np.asarray(res.rear, float)
    above = max(0.0, float(scene.bed.start) - float(np.min(rear))) if rear.size else 0.0
    if above > 0.0:
        k = int(np.argmin(rear))
        concerns.append(f"the rear went {above:.4g} above the bed's top (xi = {scene.bed.start:.4g}, at t = "
                        f"{res.t[k]:.4g}): the mesh carried on along the bed's straight continuation, where the "
                        f"Eulerian grid has a wall")
    ex = where = None
    if at_rest:
        ex, where = equilibrium_excess(res, scene)
        if ex > 1e-12:
            concerns.append(f"the deposit is not held by static friction at xi = {where:.4g}: the drive exceeds "
                            f"mu cos zeta by {ex:.3e} for every K in [K_act, K_pass]")
    return Health(solver, cells, True, min_h, mass_error, ck, rel_rise, bound, osc["sign_changes"],
                  osc["alternation"], osc["alternation_t"], at_rest, ex, where, beyond, above, concerns)


def _span(res, k: int) -> str:
    """Where the wet part of output k lies (for a concern's message)."""
    x = np.asarray(res.x[k], float)
    h = np.asarray(res.h[k], float)
    wet = np.flatnonzero(h > OSC_AMPLITUDE * np.max(h))
    return f"in the pile at xi = {x[wet[0]]:.4g} to {x[wet[-1]]:.4g}" if wet.size else "in the pile"
