"""The invariants every run of a hard scene must keep (issue 7), as one checker for both solvers.

For a ``sh.Result`` of ``lagrangian.solve`` or ``eulerian.solve``:

* finite: every array of the result is finite (no NaN, no inf);
* h >= 0 everywhere, at every output time;
* mass conserved to round-off, counting what left the bed: ``mass + mass_out`` stays the released volume
  (relative error at most :data:`MASS_RTOL`), and ``mass`` is the sum of h times the cell widths;
* energy: where K is constant (isotropic pressure, delta = phi, or pressure off) the mechanical energy of
  ``savage_hutter.energy`` corrected for the curved-bed remainder never rises, from any output time to
  any later one, by more than a stated tolerance (relative to the energy released, or the peak kinetic
  energy if larger); elsewhere the budget
  is computed and reported (:class:`Figures`);
* rest: the mass comes to rest in finite time (``stop_time`` set, ``u`` exactly 0 at the end), the deposit
  is a static equilibrium (every interface between wet cells held by friction, for some K in
  [K_act, K_pass]: :func:`equilibrium_excess`), and it stays
  at rest when the run is continued: the scene is solved again with ``t_end = 10 * stop_time`` (and the
  first run's output times, continued on their spacing) and every state from the stop time on must
  have ``u`` exactly 0 and be the first run's deposit, bit for bit;
* no grid-scale oscillation: over each run of consecutive wet cells the second divided difference of h
  changes sign (ignoring values below :data:`OSC_REL` of the peak thickness) at most a bounded number of
  times, and never alternates over more than :data:`MAX_ALTERNATION` consecutive cells;
* bounded work: the steps taken (``info["steps"]`` when the solver reports it) stay below a bound.

Each check raises :class:`InvariantError` (an AssertionError) with the scene, solver, cells and the
figure that failed; :func:`check` runs them all and returns the measured :class:`Figures`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

import savage_hutter as sh
from savage_hutter import diagnostics
from savage_hutter.diagnostics import (constant_k, energy_rise, equilibrium_excess, oscillation,  # noqa: F401
                                      wet_cells)
from savage_hutter.energy import cell_widths, energy_budget

__all__ = ["InvariantError", "Figures", "check", "check_finite", "check_nonnegative", "check_mass",
           "energy_rise", "check_energy", "check_rest", "check_stays_at_rest", "continuation_times", "oscillation",
           "check_oscillation", "wet_cells", "mean_velocity", "equilibrium_excess", "check_equilibrium", "constant_k", "MASS_RTOL", "OSC_REL", "MAX_ALTERNATION"]

#: Relative mass error allowed: round-off of the sums over many steps (measured figures in test_stress).
MASS_RTOL = diagnostics.MASS_RTOL
#: Second differences smaller than this fraction of the peak thickness do not count as a sign.
OSC_REL = diagnostics.OSC_REL
#: Longest run of consecutive cells whose second differences alternate in sign.
MAX_ALTERNATION = 3


class InvariantError(AssertionError):
    """An invariant of the stress suite does not hold."""


@dataclass
class Figures:
    """What the checker measured on one run (for the report and the tests' messages)."""

    label: str
    steps: int | None = None
    mass_error: float = 0.0
    energy_rise: float | None = None        # relative to the energy released (constant K only)
    energy_summary: str = ""
    sign_changes: int = 0
    alternation: int = 0
    stop_time: float | None = None
    rest_drift: float | None = None         # max |h| change between the first run and the continued one
    extra: dict = field(default_factory=dict)

    def line(self) -> str:
        parts = [self.label, f"steps {self.steps}", f"mass err {self.mass_error:.1e}",
                 f"sign changes {self.sign_changes}", f"alternation {self.alternation}"]
        if self.energy_rise is not None:
            parts.append(f"energy rise {self.energy_rise:.2e}")
        if self.stop_time is not None:
            parts.append(f"stop {self.stop_time:.4g}")
        if self.rest_drift is not None:
            parts.append(f"rest drift {self.rest_drift:.1e}")
        return "; ".join(parts)


def _label(res) -> str:
    return f"{res.solver or '?'} cells={res.cells}"


def _fail(label: str, what: str) -> None:
    raise InvariantError(f"{label}: {what}")



# ------------------------------------------------------------------------------------------- checks
def check_finite(res, label: str = "") -> None:
    """Every array of the result is finite."""
    label = label or _label(res)
    for name in ("t", "x", "h", "u", "front", "rear", "mass", "mass_out"):
        a = np.asarray(getattr(res, name), dtype=float)
        if not np.all(np.isfinite(a)):
            bad = np.argwhere(~np.isfinite(a))[0]
            _fail(label, f"{name} is not finite at index {tuple(int(i) for i in bad)}")
    if res.stop_time is not None and not math.isfinite(res.stop_time):
        _fail(label, f"stop_time = {res.stop_time!r}")
    t = np.asarray(res.t)
    if t.size > 1 and np.any(np.diff(t) <= 0):
        _fail(label, "output times do not increase")


def check_nonnegative(res, label: str = "") -> None:
    """h >= 0 at every output time."""
    label = label or _label(res)
    h = np.asarray(res.h, dtype=float)
    if np.any(h < 0.0):
        k, i = np.argwhere(h < 0.0)[0]
        _fail(label, f"h = {h[k, i]:.3e} < 0 at t = {res.t[k]:.4g}, x = {res.x[k][i]:.4g}")


def check_mass(res, scene, label: str = "", rtol: float = MASS_RTOL) -> float:
    """mass + mass_out is the released volume, and mass is sum(h * widths); returns the relative error."""
    label = label or _label(res)
    m0 = scene.release.volume
    total = np.asarray(res.mass, float) + np.asarray(res.mass_out, float)
    err = float(np.max(np.abs(total - m0))) / m0
    if err > rtol:
        k = int(np.argmax(np.abs(total - m0)))
        _fail(label, f"mass + mass_out = {total[k]:.15g} at t = {res.t[k]:.4g}, released {m0:.15g} "
                     f"(relative error {err:.2e} > {rtol:.0e})")
    for k in (0, len(res.t) // 2, len(res.t) - 1):
        s = float(np.sum(np.asarray(res.h[k], float) * cell_widths(res, k)))
        if abs(s - res.mass[k]) > 1e3 * rtol * m0:
            _fail(label, f"sum(h * widths) = {s:.12g} but mass = {res.mass[k]:.12g} at t = {res.t[k]:.4g}")
    return err



def check_energy(res, scene, tol: float, label: str = "", form: str = "eq3") -> tuple[float, str]:
    """Where K is constant: the corrected energy never rises by more than ``tol`` times the energy
    released (or the peak kinetic energy, if larger). Returns (relative rise, budget summary); raises
    when the scene's K is not constant."""
    label = label or _label(res)
    if not constant_k(scene):
        raise ValueError(f"{scene.name}: K is not constant, the energy is reported, not asserted")
    rise, released, summary = energy_rise(res, scene, form)
    # round-off floor: E is a sum of O(|E0|) terms (its zero, the top of the bed, is arbitrary, so
    # |E0| is no scale for a rise; the energy released is)
    floor = 1e-12 * max(1.0, abs(float(energy_budget(res, scene, form).series.total[0])))
    if rise <= floor:
        return 0.0, summary
    rel = rise / released if released > 0.0 else math.inf
    if rel > tol:
        _fail(label, f"energy rose by {rise:.3e} = {rel:.2e} of the {released:.4g} released or in motion "
                     f"(> {tol:.1e}); "
                     f"{summary}")
    return rel, summary


def check_rest(res, label: str = "") -> float:
    """The run ended at rest in finite time: stop_time set, u exactly 0 at the last output."""
    label = label or _label(res)
    if res.stop_time is None:
        _fail(label, f"did not come to rest by t = {res.t[-1]:.4g} (max |u| = {np.max(np.abs(res.u[-1])):.3e})")
    if not (0.0 <= res.stop_time <= res.t[-1] * (1 + 1e-12)):
        _fail(label, f"stop_time {res.stop_time!r} outside the run [0, {res.t[-1]:.4g}]")
    u = np.asarray(res.u[-1], float)
    if np.any(u != 0.0):
        _fail(label, f"stop_time = {res.stop_time:.4g} but max |u| = {np.max(np.abs(u)):.3e} at the end")
    return float(res.stop_time)


def continuation_times(res, factor: float = 10.0) -> np.ndarray:
    """The first run's output times before its stop time T, continued on the same spacing to factor*T.

    Re-running with these times reproduces the first run's steps up to T (a solver shortens steps only
    to land on output times), so the deposit can be compared exactly.
    """
    T = float(res.stop_time)
    t = np.asarray(res.t, float)
    before = t[t < T * (1 - 1e-12)]
    d = float(np.median(np.diff(t))) if t.size > 2 else T / 10.0
    if not d > 0.0:
        d = T / 10.0
    start = before[-1] if before.size else 0.0
    k = np.arange(1, int(math.ceil((factor * T - start) / d)) + 1)
    ext = start + d * k
    ext = ext[ext < factor * T * (1 - 1e-12)]
    return np.concatenate([before, ext, [factor * T]])


def check_stays_at_rest(res, solve: Callable, scene, label: str = "", **options) -> tuple[float, object]:
    """Continue to ten times the stop time T: solve again with ``t_end = 10 T`` and the first run's
    output times (continued on their spacing, :func:`continuation_times`), then check that every state
    from T on has u exactly 0 and the first run's deposit (x and h). Returns (max |h| drift against the
    first run's deposit, the continued result); raises when anything moves after T."""
    label = label or _label(res)
    T = float(res.stop_time)
    if T <= 0.0:
        raise ValueError("stop_time 0: nothing moved; continue with an explicit t_end instead")
    times = continuation_times(res)
    r2 = solve(scene, res.cells, t_end=float(times[-1]), output_times=times, **options)
    check_finite(r2, label + " (continued)")
    if r2.stop_time is None:
        _fail(label, f"continued to 10 x stop time {T:.4g}: the continued run did not come to rest")
    t2 = np.asarray(r2.t)
    after = np.nonzero(t2 >= T * (1 - 1e-12))[0]
    if after.size == 0 or t2[-1] < times[-1] * (1 - 1e-12):
        _fail(label, f"continued run ends at t = {t2[-1]:.4g}, not at 10 x stop time {times[-1]:.4g}")
    last = len(res.t) - 1
    h_ref, x_ref = np.asarray(res.h[last], float), np.asarray(res.x[last], float)
    drift = 0.0
    for k in after:
        if np.any(np.asarray(r2.u[k]) != 0.0):
            _fail(label, f"continued to 10 x stop time: u != 0 at t = {t2[k]:.4g} "
                         f"(max |u| = {np.max(np.abs(r2.u[k])):.3e})")
        if np.asarray(r2.h[k]).shape != h_ref.shape:
            _fail(label, f"continued run has {np.asarray(r2.h[k]).shape} cells, the first {h_ref.shape}")
        dh = float(np.max(np.abs(np.asarray(r2.h[k], float) - h_ref)))
        dx = float(np.max(np.abs(np.asarray(r2.x[k], float) - x_ref)))
        drift = max(drift, dh, dx)
    if drift != 0.0:
        _fail(label, f"the deposit changes after the stop time {T:.4g} (continued to {times[-1]:.4g}): "
                     f"max |dh| or |dx| = {drift:.3e} against the first run (creep, or a run that depends "
                     f"on what comes after it)")
    return drift, r2



def check_equilibrium(res, scene, label: str = "", tol: float = 1e-12) -> float:
    """The final state of a run at rest is a static equilibrium (:func:`equilibrium_excess` <= tol)."""
    label = label or _label(res)
    ex, where = equilibrium_excess(res, scene)
    if ex > tol:
        _fail(label, f"at rest, but the deposit is not held by static friction at xi = {where:.4g}: the drive "
                     f"exceeds mu cos zeta by {ex:.3e} for every K in [K_act, K_pass]")
    return ex




def check_oscillation(res, bound: int, label: str = "", max_alternation: int = MAX_ALTERNATION,
                      rel: float = OSC_REL, per_wet: float = 0.0) -> tuple[int, int]:
    """No grid-scale oscillation at any output time: sign changes <= bound, alternation <= max.

    With ``per_wet > 0`` the bound on the sign changes at an output time is
    ``max(bound, per_wet * wet cells)``: a profile resolved with at least ``2 / per_wet`` cells per
    wavelength (two sign changes per wavelength) may have that many inflections however long it is;
    a grid-scale mode (wavelength 2 cells) is caught by ``max_alternation`` in any case."""
    label = label or _label(res)
    worst_c, worst_a, ka, worst_excess = 0, 0, 0, 0.0
    over = None
    for k in range(len(res.t)):
        c, a = oscillation(res.x[k], res.h[k], rel)
        allowed = max(bound, per_wet * wet_cells(res.h[k], rel)) if per_wet > 0.0 else bound
        worst_c = max(worst_c, c)
        if c - allowed > worst_excess:
            worst_excess, over = c - allowed, (c, allowed, k)
        if a > worst_a:
            worst_a, ka = a, k
    if over is not None:
        c, allowed, k = over
        _fail(label, f"{c} sign changes of the second difference of h at t = {res.t[k]:.4g} (> {allowed:.4g})")
    if worst_a > max_alternation:
        _fail(label, f"second difference of h alternates over {worst_a} consecutive cells at t = {res.t[ka]:.4g} "
                     f"(> {max_alternation}): a grid-scale oscillation")
    return worst_c, worst_a


def mean_velocity(res) -> np.ndarray:
    """Mass-weighted mean velocity per output time (its sign: where the mass as a whole goes)."""
    out = np.zeros(len(res.t))
    for k in range(len(res.t)):
        m = np.asarray(res.h[k], float) * cell_widths(res, k)
        tot = float(np.sum(m))
        out[k] = float(np.sum(m * np.asarray(res.u[k], float))) / tot if tot > 0.0 else 0.0
    return out


# ------------------------------------------------------------------------------------------- all of it
def check(res, scene, *, solve: Callable | None = None, options: dict | None = None,
          energy_tol: float | None = None, form: str = "eq3", osc_bound: int = 12,
          osc_rel: float = OSC_REL, osc_alternation: int = MAX_ALTERNATION,
          rest: bool = True, max_steps: int | None = None, label: str = "") -> Figures:
    """Run every invariant on one result; returns the measured figures. Raises one InvariantError that
    lists every invariant that failed (a non-finite result fails at once).

    ``solve`` (the solver's ``solve``) and ``options`` are needed for the continuation to ten times the
    stop time; ``energy_tol`` is asserted only where K is constant; ``rest=False`` for a run that is not
    expected to stop (e.g. cut at t_end on a plane).
    """
    label = label or f"{scene.name}: {_label(res)}"
    fig = Figures(label)
    failures: list[str] = []

    def attempt(fn, *args, **kw):
        try:
            return fn(*args, **kw)
        except InvariantError as exc:
            failures.append(str(exc).removeprefix(label + ": "))
            return None

    check_finite(res, label)  # nothing else means anything on a non-finite result
    attempt(check_nonnegative, res, label)
    fig.mass_error = attempt(check_mass, res, scene, label) or 0.0
    steps = res.info.get("steps") if isinstance(res.info, dict) else None
    fig.steps = int(steps) if steps is not None else None
    if max_steps is not None and fig.steps is not None and fig.steps > max_steps:
        failures.append(f"{fig.steps} steps > {max_steps}")
    if constant_k(scene) and energy_tol is not None:
        out = attempt(check_energy, res, scene, energy_tol, label, form)
        if out is not None:
            fig.energy_rise, fig.energy_summary = out
        else:
            fig.energy_summary = energy_rise(res, scene, form)[2]
    else:
        rise, released, fig.energy_summary = energy_rise(res, scene, form)
        fig.extra["energy_rise_reported"] = rise / released if released > 0 else rise
    fig.sign_changes, fig.alternation = (max(oscillation(res.x[k], res.h[k], osc_rel)[i] for k in range(len(res.t)))
                                         for i in (0, 1))
    attempt(check_oscillation, res, osc_bound, label, osc_alternation, osc_rel)
    if rest:
        fig.stop_time = attempt(check_rest, res, label)
        if fig.stop_time is not None:
            ex = attempt(check_equilibrium, res, scene, label)
            if ex is not None:
                fig.extra["equilibrium_excess"] = ex
        if fig.stop_time is not None and solve is not None:
            out = attempt(check_stays_at_rest, res, solve, scene, label, **(options or {}))
            if out is not None:
                fig.rest_drift = out[0]
    if failures:
        raise InvariantError(f"{label}: " + " | ".join(failures) + f"  [figures: {fig.line()}]")
    return fig


# ------------------------------------------------------------------------------------------- report
def report(cells: int = 16, names=None, solvers=("lagrangian", "eulerian")) -> list[str]:
    """One line per hard scene and solver: every invariant's figure and the energy budget, without
    raising (``python -m tests.stress.invariants [CELLS]``). Where K is not constant this is where the
    energy budget is reported."""
    import importlib
    import time

    from . import scenes as S

    lines = []
    for name in names or list(S.HARD) + [n + "+isotropic" for n in ("paper_chute", "chute60_delta15",
                                                                    "box_on_chute", "counter_slope")]:
        scene = S.build(name)
        for solver in solvers:
            mod = importlib.import_module(solver)
            if not hasattr(mod, "solve"):
                continue
            t0 = time.perf_counter()
            try:
                res = mod.solve(scene, cells)
            except sh.SolverError as exc:
                lines.append(f"{name:28s} {solver:10s} {cells:5d}  SolverError: {exc}")
                continue
            wall = time.perf_counter() - t0
            form = "eq3" if (res.info or {}).get("beta_gradient", "source") == "source" else "conservative"
            rise, released, summary = energy_rise(res, scene, form)
            osc = [oscillation(res.x[k], res.h[k], 1e-2) for k in range(len(res.t))]
            moving = float(np.max(np.abs(res.u[-1])))
            fails = []
            for fn, args in ((check_nonnegative, ()), (check_mass, (scene,)), (check_rest, ())):
                try:
                    fn(res, *args)
                except InvariantError as exc:
                    fails.append(str(exc).split(": ", 1)[-1][:60])
            lines.append(f"{name:28s} {solver:10s} {cells:5d}  {wall:6.2f} s  steps {res.info.get('steps')}  "
                         f"stop {res.stop_time if res.stop_time is None else round(res.stop_time, 3)}  "
                         f"max|u|end {moving:.1e}  E rise {rise / released if released else rise:.1e}"
                         f"{' (K const)' if constant_k(scene) else ''}  osc(1%) {max(o[0] for o in osc)}/"
                         f"{max(o[1] for o in osc)}  | {summary}" + (f"  | FAIL {'; '.join(fails)}" if fails else ""))
    return lines


if __name__ == "__main__":  # pragma: no cover
    import sys

    for line in report(int(sys.argv[1]) if len(sys.argv) > 1 else 16):
        print(line, flush=True)
