"""The comparison harness: both solvers on one scene, ``python -m comparisons.runout``.

``python -m comparisons.runout [SCENE] [--json] [--out DIR] [--quick] [--jobs N]`` runs the Lagrangian
moving-mesh solver (HSN89 Eqs. 6-13) and the Eulerian shock-capturing solver on the same scene and
reports how far the runout can be trusted:

* runout of each solver's finest run (front and rear at rest, deposit length, stop time, peak front
  speed; dimensionless and SI), the deposit's mass fraction per 50 mm, and for the Pluss experiments
  the paper's qualitative observations beside the computed values;
* the health of each solver's finest run (:func:`savage_hutter.diagnostics.health`: mass, h >= 0, energy
  where K is constant, grid-scale oscillation, u exactly 0 and a deposit held by friction at rest); every
  run's concerns join its warnings;
* a doubling ladder of resolutions per solver: change from rung to rung, observed order, the estimate of
  the converged runout and its error bar (:func:`comparisons.ladder.analyse`: Richardson's with a safety
  factor where the ladder shows an order, the finest rung with a wider bar where it does not), wall seconds
  per run; for the Eulerian margins, how far they move when the final deposit is read at h_front / 10 and
  10 h_front (:func:`threshold_sensitivity`);
* a work-precision comparison: error in runout against seconds, seconds needed for 1 % and 0.1 %
  (with a further ladder of the Lagrangian scheme with implicit viscosity);
* the artificial viscosity of the Lagrangian scheme (mu = 0, 0.01, 0.02, 0.03 at two resolutions)
  against the converged Eulerian runout; where mu = 0 fails, when and where;
* the cross-check verdict: the difference of the converged runouts against the sum of their estimated
  discretization errors (for the front and rear, plus the Eulerian margin threshold's share);
* what an option changes: the Eulerian without the ``h^2/2 dbeta/dxi`` term and the Lagrangian with
  the dissipative form of its viscosity, each beside the ladder run with the same cells;
* the fipy mass audit of each solver's finest resolution (:mod:`comparisons.mass_audit`), on a run of
  its own with dense output times, on two audit grids;
* the effects simulated (the core's :func:`savage_hutter.build_effects`).

Runs go to a pool of worker processes (``--jobs``, default the machine's cores): first the coarsest
rung of each ladder (their stop times set the audit runs' horizon), then the audit runs, then the
rest, the most expensive first. Each worker first runs every solver configuration once on four cells
(so compiling or loading the kernels is not timed), and a run that neither ends nor raises within the
plan's wall limit is stopped and reported as ``"timeout"``. Figures and ``report.json`` are written to a temporary directory beside ``--out`` and moved into
place at the end, so a failed or interrupted run leaves nothing half-written. A bad scene or option is
one line on stderr and exit status 2, before anything is written.
"""

from __future__ import annotations

import argparse
import importlib
import math
import multiprocessing
import os
import shutil
import signal
import sys
import tempfile
import time
import traceback
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from dataclasses import dataclass, field, replace
from pathlib import Path
from types import MappingProxyType

import numpy as np

import savage_hutter as sh
from savage_hutter import diagnostics

from . import ladder
from .mass_audit import AuditOptions, cell_averages, profile

__all__ = [
    "DEFAULT_SCENE", "SOLVERS", "VISCOSITIES", "Plan", "PLANS", "Task", "Run", "execute", "execute_audit_run",
    "warm_up",
    "audit_horizon",
    "run_summary", "deposit_quantiles", "deposit_distribution", "paper_observations", "runout_zone_start", "peak_front_speed",
    "THRESHOLD_FACTOR", "threshold_margins", "margins_at_thresholds", "threshold_sensitivity",
    "crosscheck", "ladder_caveats", "work_precision", "viscosity_rows", "variant_rows", "study", "main",
]

#: the embedded default scene
DEFAULT_SCENE = "pluss87"
SOLVERS = ("lagrangian", "eulerian")
#: the Lagrangian artificial viscosities of the sweep (the paper used 0.01 to 0.03)
VISCOSITIES = (0.0, 0.01, 0.02, 0.03)
#: deposit bins: 50 mm as the experiments measured; in a dimensionless scene 0.1 L
BIN_WIDTH_M = 0.05
BIN_WIDTH_DIMENSIONLESS = 0.1
#: "the rear stays nearly at rest": until it has moved this fraction of the released length
REAR_MOVED_FRACTION = 0.05
#: relative runout errors of the work-precision summary
TOLERANCES = (0.01, 0.001)
#: the paper's observations (experiment 88, 2000 g on the 50 deg chute; NOTES.md)
PAPER_SCENES = ("pluss87", "pluss28")


# ---------------------------------------------------------------------------------------------------
# plans
@dataclass(frozen=True)
class Plan:
    """What to run: the ladders, the viscosity sweep, the audit.

    Attributes
    ----------
    name : str
        ``"default"`` or ``"quick"``.
    lagrangian_cells, eulerian_cells : tuple of int
        The doubling ladders (cells across the released pile).
    viscosity_cells : tuple of int
        The two resolutions of the viscosity sweep.
    lagrangian_options, eulerian_options : tuple of (key, value)
        Options passed to the solvers' ``solve`` (the Lagrangian ladder's mu is the sweep's reference).
    audit : AuditOptions
        The fipy audit's settings.
    audit_grids : tuple of float
        Audit grid resolutions (cells per L) each audited run is audited on: a solver consistent with
        its own velocities gives an L1 distance that shrinks as the audit grid is refined.
    audit_rungs : int
        How many of the finest rungs of each ladder are audited (1 or 2).
    audit_spacing : float
        Output spacing (dimensionless time) of the audited runs: the audit interpolates the velocity
        linearly in time between outputs, and the stopping phase needs them dense.
    variants : tuple
        ``(solver, options)`` pairs run once beside that solver's ladder at its next-to-finest rung, to
        show what an option changes (default: the Eulerian without the ``h^2/2 dbeta/dxi`` term,
        ``beta_gradient = "none"``, and with a ten times wider dead band of the velocity slope below which
        Eq. (13) takes K_act, ``strain_min = 1e-2``, and with K chosen by the limited velocity slope
        instead of the central difference, ``k_slope = "limited"``: the K choice where the flow is
        nearly rigid moves the runout; NT with the limited projection of sessions 1-10,
        ``nt_projection = "limited"``; the Lagrangian with the dissipative forms of the viscosity,
        ``viscosity_form = "dissipative"`` and ``"dissipative_h2"``).
    extra_ladders : tuple
        Further ladders: ``(label, solver, options, cells)`` each (default: the Lagrangian scheme with
        implicit viscosity, whose step is not limited by it, for the work-precision comparison; and the
        Lagrangian scheme with a viscosity that vanishes under refinement, ``mu_times_cells = C``: each rung
        runs with ``mu = C / cells``, with the shock viscosity on, so that it converges to the inviscid
        equations the Eulerian solves: its cross-check with the Eulerian ladder is reported beside the main
        one, whose Lagrangian ladder keeps mu fixed, a term of its equations; harness_findings.md
        H-session10).
    run_limit : float
        Wall seconds after which the harness stops a run and reports it as ``"timeout"`` (a solver that
        neither finishes nor raises in that time; the default budget of the whole run is 3 minutes).
    audit_limit : float
        The same for an audit task (its run and its audits).
    """

    name: str
    lagrangian_cells: tuple
    eulerian_cells: tuple
    viscosity_cells: tuple
    lagrangian_options: tuple = (("mu", 0.02),)
    eulerian_options: tuple = (("scheme", "nt"), ("limiter", "minmod"))
    audit: AuditOptions = field(default_factory=AuditOptions)
    audit_rungs: int = 1
    audit_spacing: float = 0.025
    audit_grids: tuple = (24.0, 48.0)
    run_limit: float = 60.0
    audit_limit: float = 150.0
    variants: tuple = (("eulerian", (("beta_gradient", "none"),)),
                       ("eulerian", (("strain_min", 1e-2),)),
                       ("eulerian", (("k_slope", "limited"),)),
                       ("eulerian", (("nt_projection", "limited"),)),
                       ("lagrangian", (("viscosity_form", "dissipative"),)),
                       ("lagrangian", (("viscosity_form", "dissipative_h2"),)))
    extra_ladders: tuple = ()

    def cells(self, solver: str) -> tuple:
        return self.lagrangian_cells if solver == "lagrangian" else self.eulerian_cells

    def options(self, solver: str) -> dict:
        return dict(self.lagrangian_options if solver == "lagrangian" else self.eulerian_options)

    def describe(self) -> dict:
        return {"name": self.name, "lagrangian_cells": list(self.lagrangian_cells),
                "eulerian_cells": list(self.eulerian_cells), "viscosity_cells": list(self.viscosity_cells),
                "viscosities": list(VISCOSITIES), "lagrangian_options": dict(self.lagrangian_options),
                "eulerian_options": dict(self.eulerian_options),
                "audit": {"cells_per_length": list(self.audit_grids), "cfl": self.audit.cfl,
                          "rungs": self.audit_rungs, "output_spacing": self.audit_spacing},
                "run_limit_seconds": self.run_limit, "audit_limit_seconds": self.audit_limit,
                "extra_ladders": [{"label": lab, "solver": sv, "options": dict(op), "cells": list(cs)}
                                  for lab, sv, op, cs in self.extra_ladders]}


#: The extra ladder whose Lagrangian viscosity vanishes under refinement (mu = 1 / cells, implicit, with the
#: shock viscosity c_q = 0.5 that keeps a bore from ringing as mu falls): the Lagrangian's consistent
#: approximation of the inviscid equations, cross-checked against the Eulerian ladder
#: (harness_findings.md H-session10: at 1600-3200 cells its deposit's median is 1 mm from the Eulerian one).
VANISHING = "lagrangian_vanishing_viscosity"
VANISHING_OPTIONS = (("mu_times_cells", 1.0), ("shock_viscosity", 0.5), ("viscosity", "implicit"))


def rung_options(options, cells: int) -> tuple:
    """A ladder's options at one rung: ``mu_times_cells = C`` becomes ``mu = C / cells``."""
    d = dict(options)
    if "mu_times_cells" in d:
        d["mu"] = float(d.pop("mu_times_cells")) / cells
    return tuple(sorted(d.items()))


PLANS = MappingProxyType({
    # both ladders to 800 cells: to 400 the Eulerian three finest rungs showed the 99 % point converged to 0.4 mm,
    # which then moved +5 mm to 1600 cells (harness_findings H-session11); its error bar covers that from 800 on.
    # The Lagrangian 99 % point's bar to 400 (0.3 mm) missed its 800/1600-cell values by 0.6-0.7 mm (session 12)
    "default": Plan("default", tuple(ladder.doubling(25, 6)), tuple(ladder.doubling(25, 6)), (100, 200),
                    audit_rungs=1, audit_grids=(24.0, 48.0), run_limit=60.0, audit_limit=150.0,
                    extra_ladders=(("lagrangian_implicit", "lagrangian", (("mu", 0.02), ("viscosity", "implicit")),
                                    tuple(ladder.doubling(25, 6))),
                                   (VANISHING, "lagrangian", VANISHING_OPTIONS, tuple(ladder.doubling(25, 6))))),
    # the quick audit took 17-19 s of wall (warm cache, the machine loaded) and over 30 s with a cold numba cache
    # and fipy's first solve on a loaded machine (session 14's CI clone): its guard is 120 s
    "quick": Plan("quick", tuple(ladder.doubling(8, 4)), tuple(ladder.doubling(8, 4)), (16, 32),
                  audit_rungs=1, audit_grids=(16.0,), audit_spacing=0.05, run_limit=10.0, audit_limit=120.0,
                  extra_ladders=(("lagrangian_implicit", "lagrangian", (("mu", 0.02), ("viscosity", "implicit")),
                                  tuple(ladder.doubling(8, 4))),
                                 (VANISHING, "lagrangian", VANISHING_OPTIONS, tuple(ladder.doubling(8, 4))))),
})


# ---------------------------------------------------------------------------------------------------
# runs (executed in worker processes)
@dataclass(frozen=True)
class Task:
    """One solver run: which solver, how many cells, which options, and why it is run."""

    role: str  # "ladder" or "viscosity"
    solver: str
    cells: int
    options: tuple  # (key, value) pairs, sorted
    keep: bool = False  # return the whole Result (figures, audit)

    @property
    def label(self) -> str:
        opts = ", ".join(f"{k}={v}" for k, v in self.options)
        return f"{self.solver} {self.cells} cells ({opts})"

    def cost(self) -> float:
        """A rough relative cost, to start the longest runs first."""
        n = float(self.cells)
        if self.solver == "lagrangian":
            if dict(self.options).get("viscosity") == "implicit":
                return n * n
            mu = dict(self.options).get("mu", 0.02)
            # explicit viscosity: steps ~ cells^2 mu; mu = 0 may run long before it fails
            return n * n * (1.0 + n * max(mu, 0.02) / 4.0)
        return 4.0 * n * n


@dataclass
class Run:
    """The outcome of a :class:`Task`."""

    task: Task
    status: str  # "at rest", "not at rest", "failed" (SolverError), "timeout", "error" (anything else)
    seconds: float
    front: float | None = None
    rear: float | None = None
    stop_time: float | None = None
    peak_front_speed: float | None = None
    error: dict | None = None
    result: sh.Result | None = None
    wall: float = 0.0  # wall seconds in the worker, including the call
    t_final: float | None = None  # the last output time (the end of a run not at rest)
    quantiles: dict | None = None  # deposit quantiles of the last output (see deposit_quantiles)
    health: dict | None = None  # savage_hutter.diagnostics.health of the result (the stress suite's measures)
    margin_levels: dict | None = None  # the Eulerian margins at other thresholds (see margins_at_thresholds)

    @property
    def ok(self) -> bool:
        return self.status in ("at rest", "not at rest")


def peak_front_speed(t, front) -> float | None:
    """Largest speed of the front between consecutive output times (finite differences)."""
    t = np.asarray(t, dtype=float)
    f = np.asarray(front, dtype=float)
    if t.size < 2:
        return None
    dt = np.diff(t)
    ok = dt > 0
    if not np.any(ok):
        return None
    return float(np.max(np.diff(f)[ok] / dt[ok]))


def _truncate_at_rest(res: sh.Result) -> sh.Result:
    """Drop the output times after the first one at or after the stop time (they repeat the rest state).

    The first output at or after the stop time is kept: it is the state at rest (an output just before the
    stop time still moves)."""
    if res.stop_time is None:
        return res
    t = np.asarray(res.t)
    keep = t <= res.stop_time * (1 + 1e-12) + 1e-12
    after = np.flatnonzero(~keep)
    if after.size:
        keep[after[0]] = True
    if keep.all() or keep.sum() < 2:
        return res
    return sh.Result(t=res.t[keep], x=res.x[keep], h=res.h[keep], u=res.u[keep], front=res.front[keep],
                     rear=res.rear[keep], mass=res.mass[keep], seconds=res.seconds, solver=res.solver,
                     cells=res.cells, stop_time=res.stop_time, mass_out=res.mass_out[keep], info=res.info)


class RunTimeout(Exception):
    """Raised in a worker when a run exceeds its wall-clock limit."""


def _on_alarm(signum, frame):
    raise RunTimeout()


def execute(scene_data: dict, scene_source: str, task: Task, limit: float | None = None) -> Run:
    """Run one task (in a worker process): rebuild the scene, call the solver, summarize the outcome.

    A :class:`savage_hutter.SolverError` is an outcome (status ``"failed"``, with its time and place); a
    run still going after ``limit`` wall seconds is stopped (status ``"timeout"``; the limit is a
    ``SIGALRM`` timer, so it takes effect when the solver next returns to Python); any other exception
    is reported as status ``"error"`` with its type and message.
    """
    wall0 = time.perf_counter()
    alarm = _arm_wall_limit(limit)
    try:
        scene = sh.scene_from_dict(scene_data, source=scene_source)
        mod = importlib.import_module(task.solver)
        solve = getattr(mod, "solve", None)
        if solve is None:
            where = getattr(mod, "__file__", None)
            raise RuntimeError(f"the {task.solver} package has no solve()" + (
                f" (imported as a namespace package from {list(getattr(mod, '__path__', []))}: its __init__.py "
                "was not run - a stale editable install? reinstall, or run from the project folder)"
                if where is None else f" ({where})"))
        # both solvers: to rest (or the scene's t_end), an output every 0.1 time units
        res = solve(scene, task.cells, t_end=None, output_times=None, **dict(task.options))
    except sh.SolverError as exc:
        secs = time.perf_counter() - wall0
        return Run(task, "failed", secs, error={"reason": exc.reason, "t": exc.t, "xi": exc.xi,
                                                 "message": str(exc)}, wall=secs)
    except RunTimeout:
        secs = time.perf_counter() - wall0
        return Run(task, "timeout", secs, error={"reason": f"stopped by the harness after {limit:g} s wall "
                                                           "(neither finished nor raised SolverError)",
                                                 "t": None, "xi": None, "message": "timeout"}, wall=secs)
    except Exception as exc:  # noqa: BLE001 - reported, not hidden
        secs = time.perf_counter() - wall0
        tb = traceback.extract_tb(exc.__traceback__)
        where = f"{Path(tb[-1].filename).name}:{tb[-1].lineno}" if tb else ""
        return Run(task, "error", secs, error={"reason": f"{type(exc).__name__}: {exc}", "t": None,
                                                "xi": None, "message": f"{type(exc).__name__}: {exc} ({where})"},
                   wall=secs)
    finally:
        _disarm_wall_limit(alarm)
    health = _health(scene, res)  # on the whole result (its info rows are per output time)
    res = _truncate_at_rest(res)
    status = "at rest" if res.stop_time is not None else "not at rest"
    run = Run(task, status, float(res.seconds), float(res.front[-1]), float(res.rear[-1]),
              None if res.stop_time is None else float(res.stop_time), peak_front_speed(res.t, res.front),
              wall=time.perf_counter() - wall0, t_final=float(res.t[-1]),
              quantiles=deposit_quantiles(res), health=health, margin_levels=margins_at_thresholds(res))
    if task.keep:
        res.info = {k: v for k, v in res.info.items() if not isinstance(v, np.ndarray) or v.size < 100_000}
        run.result = res
    return run


def _health(scene, res) -> dict | None:
    """The result's health (finite, h >= 0, mass, energy, grid-scale oscillation, rest), as a dict; a
    failure of the measurement itself is reported in it, not raised."""
    try:
        return diagnostics.health(res, scene).as_dict()
    except Exception as exc:  # noqa: BLE001 - a report, not a verdict on the run
        return {"concerns": [f"the health measures failed: {type(exc).__name__}: {exc}"], "ok": False}


#: how long a worker's warm-up waits for another worker compiling the same solver (then it goes on alone)
WARM_LOCK_TIMEOUT_S = 1800.0


def warm_up(scene_data: dict, scene_source: str, combos: tuple, locks: dict | None = None, turn=None) -> None:
    """Import the solvers and run each (solver, options) once on a few cells for a short time.

    Run once in every worker process (and in-process for ``jobs = 1``) before any timed run, so that
    the seconds of the first rung of a ladder do not include compiling or loading the numba kernels.
    A failure here is ignored: the real run reports it.

    ``locks`` (one lock per solver, shared by the pool's workers) and ``turn`` (a shared counter): each
    worker takes the solvers in an order of its own (the k-th worker to start rotates the list by k),
    each solver under its lock. On a fresh installation, with numba's cache empty, the first worker then
    compiles one solver while the second compiles the other, and each loads the other's kernels from the
    cache when it gets that lock, instead of both compiling both side by side (the Eulerian kernels take
    ~160 s, the Lagrangian ~50 s on one core of a 2-core machine). A lock not had within
    :data:`WARM_LOCK_TIMEOUT_S` is passed by (the worker compiles on its own).
    """
    try:
        scene = sh.scene_from_dict(scene_data, source=scene_source)
    except Exception:  # noqa: BLE001
        return
    t_end = 0.05 if scene.run.t_end is None else min(0.05, scene.run.t_end)
    solvers = list(dict.fromkeys(solver for solver, _ in combos))
    if turn is not None and solvers:
        with turn.get_lock():
            k = turn.value
            turn.value += 1
        solvers = solvers[k % len(solvers):] + solvers[:k % len(solvers)]
    for name in solvers:
        lock = (locks or {}).get(name)
        held = lock.acquire(timeout=WARM_LOCK_TIMEOUT_S) if lock is not None else False
        try:
            for solver, options in combos:
                if solver != name:
                    continue
                try:
                    importlib.import_module(solver).solve(scene, 4, t_end=t_end, output_times=[0.0, t_end],
                                                          **dict(options))
                except Exception:  # noqa: BLE001 - the timed run will say what is wrong
                    pass
        finally:
            if held:
                lock.release()


def _arm_wall_limit(limit):
    """Start a SIGALRM timer of ``limit`` wall seconds (main thread only) that raises RunTimeout.

    Returns what :func:`_disarm_wall_limit` needs: None when no timer was started, else the old handler.
    """
    if limit is None or not hasattr(signal, "setitimer") or not threading_is_main():
        return None
    old = signal.signal(signal.SIGALRM, _on_alarm)
    signal.setitimer(signal.ITIMER_REAL, float(limit))
    return (old,)


def _disarm_wall_limit(alarm) -> None:
    """Stop the timer of :func:`_arm_wall_limit` and restore the old handler."""
    if alarm is None:
        return
    signal.setitimer(signal.ITIMER_REAL, 0.0)
    old = alarm[0]
    signal.signal(signal.SIGALRM, old if old is not None else signal.SIG_DFL)


def threading_is_main() -> bool:
    """True in the main thread (where signal handlers can be installed)."""
    import threading

    return threading.current_thread() is threading.main_thread()


def audit_horizon(scene, probes: list[Run]) -> float:
    """How long the audit runs go: 1.5 x the longest stop time of the coarsest rungs (or their end time).

    The scene's t_end, when it has one, is used as it is.
    """
    if scene.run.t_end is not None:
        return float(scene.run.t_end)
    ends = [r.stop_time if r.stop_time is not None else r.t_final for r in probes if r.ok]
    ends = [e for e in ends if e is not None and math.isfinite(e) and e > 0]
    return 1.5 * max(ends) if ends else 20.0


def execute_audit_run(scene_data: dict, scene_source: str, task: Task, horizon: float, plan: Plan):
    """Run a solver with dense output times up to ``horizon`` and audit it with fipy (in a worker process).

    The audit interpolates the solver's velocity linearly in time between output times, so it is run on
    its own run with outputs every ``plan.audit_spacing`` (the ladder runs keep every 0.1). The whole
    task is stopped after ``plan.audit_limit`` wall seconds.
    """
    from .mass_audit import audit

    limit = plan.audit_limit
    alarm = _arm_wall_limit(limit)
    try:
        scene = sh.scene_from_dict(scene_data, source=scene_source)
        spacing = max(plan.audit_spacing, horizon / 2000.0)
        times = spacing * np.arange(int(math.floor(horizon / spacing + 1e-9)) + 1)
        if times[-1] < horizon:
            times = np.append(times, horizon)
        solve = importlib.import_module(task.solver).solve
        res = _truncate_at_rest(solve(scene, task.cells, t_end=horizon, output_times=times, **dict(task.options)))
        return task, [audit(res, scene, replace(plan.audit, cells_per_length=float(c))) for c in plan.audit_grids], None
    except RunTimeout:
        return task, None, f"stopped by the harness after {limit:g} s wall"
    except sh.SolverError as exc:
        return task, None, f"the run failed: {exc}"
    except Exception as exc:  # noqa: BLE001 - reported, not hidden
        return task, None, f"{type(exc).__name__}: {exc}"
    finally:
        _disarm_wall_limit(alarm)


# ---------------------------------------------------------------------------------------------------
# measures of one run
def _si(scene, kind: str, value):
    """``value`` (dimensionless) in SI: ``kind`` is "xi" (m), "t" (s) or "u" (m/s); None without scales."""
    if value is None or not scene.scales.has_si:
        return None
    if kind == "xi":
        return float(scene.scales.xi_to_m(value))
    if kind == "t":
        return float(scene.scales.t_to_s(value))
    if kind == "u":
        return float(scene.scales.u_to_m_per_s(value))
    raise ValueError(kind)


def runout_zone_start(bed) -> float | None:
    """Where the run-out zone begins: the start of the chute's horizontal straight (None for other beds)."""
    if bed.kind == "chute":
        return float(bed.s[2])
    return None


def run_warnings(scene, run: Run) -> list[str]:
    """What is suspicious about a run that ended: mass beyond the ends of the bed, not at rest, and the
    concerns of its health (:func:`savage_hutter.diagnostics.health`: the stress suite's bounds)."""
    out = []
    if run.ok and (run.front is None or not math.isfinite(run.front)):
        out.append("no mass left on the bed at the end of the run (it left the lower end)")
    if run.front is not None and run.front > scene.bed.end * (1 + 1e-9):
        out.append(f"front beyond the end of the bed (xi = {run.front:.4g}, the bed ends at {scene.bed.end:.4g})")
    if run.rear is not None and run.rear < scene.bed.start - 1e-9:
        out.append(f"rear above the top of the bed (xi = {run.rear:.4g})")
    if run.status == "not at rest" and run.t_final is not None:
        out.append(f"not at rest at the end of the run, t = {run.t_final:.4g}")
    if run.health:
        out.extend(run.health.get("concerns", []))
    return out


def run_summary(scene, run: Run) -> dict:
    """Runout figures of one run, dimensionless with the SI values under ``si``."""
    length = None if run.front is None else run.front - run.rear
    out = {"cells": run.task.cells, "options": dict(run.task.options), "status": run.status,
           "front": run.front, "rear": run.rear, "length": length, "stop_time": run.stop_time,
           "peak_front_speed": run.peak_front_speed, "seconds": run.seconds, "error": run.error,
           "warnings": run_warnings(scene, run), "t_final": run.t_final, "quantiles": run.quantiles,
           "health": run.health}
    out["si"] = None if not scene.scales.has_si else {
        "front_m": _si(scene, "xi", run.front), "rear_m": _si(scene, "xi", run.rear),
        "quantiles_m": None if not run.quantiles else {k: _si(scene, "xi", v) for k, v in run.quantiles.items()},
        "length_m": _si(scene, "xi", length), "stop_time_s": _si(scene, "t", run.stop_time),
        "peak_front_speed_m_per_s": _si(scene, "u", run.peak_front_speed)}
    rz = runout_zone_start(scene.bed)
    if rz is not None and run.front is not None:
        out["front_beyond_runout_zone_start"] = run.front - rz
        if out["si"] is not None:
            out["si"]["front_beyond_runout_zone_start_m"] = _si(scene, "xi", run.front - rz)
    return out


#: The Eulerian margins (where h crosses ``h_front``) are also read on each run's final deposit at
#: ``h_front`` times and divided by this factor: how far the margins depend on the threshold.
THRESHOLD_FACTOR = 10.0


def threshold_margins(x, h, level: float) -> tuple[float, float] | None:
    """(rear, front) where the cell values ``h`` at the uniform cell centres ``x`` cross ``level``.

    The Eulerian solver's own margin rule at another threshold (:func:`eulerian._kernels.margins`, called
    on ``h`` padded with its ghost cells): linear interpolation between the centres of the first (last)
    cell above ``level`` and its outer neighbour, h = 0 beyond the grid's ends, the result kept within the
    grid. None where no cell exceeds ``level``.
    """
    from eulerian import _kernels as EK

    x = np.asarray(x, dtype=float)
    h = np.asarray(h, dtype=float)
    n = h.size
    if n < 2 or not np.any(h > level):
        return None
    dx = float(x[1] - x[0])
    padded = np.zeros(n + 2 * EK.G)
    padded[EK.G:EK.G + n] = h
    rear, front = EK.margins(padded, n, dx, float(level), EK.G, EK.G + n - 1)
    origin = float(x[0]) - 0.5 * dx
    return origin + float(rear), origin + float(front)


def margins_at_thresholds(res: sh.Result, factor: float = THRESHOLD_FACTOR) -> dict | None:
    """An Eulerian result's final margins at ``h_front / factor`` and ``h_front * factor``.

    ``{"h_front", "factor", "below": (rear, front), "above": (rear, front)}`` (an entry None where no cell
    exceeds that level); None for a result without a margin threshold (the Lagrangian's margin is its end
    node, where h = 0).
    """
    thr = (res.info or {}).get("h_front")
    if res.solver != "eulerian" or not isinstance(thr, (int, float)) or not thr > 0:
        return None
    x, h = res.x[-1], res.h[-1]
    return {"h_front": float(thr), "factor": float(factor), "below": threshold_margins(x, h, thr / factor),
            "above": threshold_margins(x, h, thr * factor)}


def threshold_sensitivity(runs: list[Run], margin: str) -> dict | None:
    """How far the finest good run's ``margin`` ("front" or "rear") moves with its threshold.

    ``{"h_front", "factor", "cells", "shift_below", "shift_above", "sensitivity"}``: the shifts of the margin
    read at ``h_front / factor`` and ``h_front * factor`` on the same final deposit, and the larger of the
    two in size (None for a ladder without a threshold, the Lagrangian's). A definition's uncertainty, not
    a discretization error: the cross-check adds it to its bound, stated as such.
    """
    good = [r for r in runs if r.ok]
    if not good or good[-1].margin_levels is None:
        return None
    r = good[-1]
    m = r.margin_levels
    k = 1 if margin == "front" else 0
    here = r.front if margin == "front" else r.rear
    shifts = {}
    for side in ("below", "above"):
        v = m.get(side)
        shifts[side] = None if v is None else float(v[k]) - float(here)
    sizes = [abs(v) for v in shifts.values() if v is not None]
    return {"h_front": m["h_front"], "factor": m["factor"], "cells": r.task.cells,
            "shift_below": shifts["below"], "shift_above": shifts["above"],
            "sensitivity": max(sizes) if sizes else None}


#: Fractions of the deposit's volume behind the reported quantile positions (rear, centre, front).
QUANTILES = (("rear_1pct", 0.01), ("median", 0.5), ("front_99pct", 0.99))


def deposit_quantiles(res: sh.Result, fractions=QUANTILES) -> dict | None:
    """Where the volume of the last output behind xi reaches 1 %, 50 % and 99 % of the whole.

    Front and rear as the solvers report them are margin definitions that differ (the Lagrangian margin
    node, where h = 0, against the Eulerian crossing of ``h_front``): a thin tail left behind or ahead
    moves one and not the other. Volume quantiles do not depend on that; both solvers' profiles are read
    the same way (piecewise linear, zero at the margins, :func:`comparisons.mass_audit.profile`) and the
    quantile is exact for that profile (a quadratic in each segment). None when there is no deposit.
    """
    rear, front = float(res.rear[-1]), float(res.front[-1])
    if not (math.isfinite(rear) and math.isfinite(front) and front > rear):
        return None
    xs, hs = profile(res.x[-1], res.h[-1], rear, front)
    w = np.diff(xs)
    seg = 0.5 * (hs[1:] + hs[:-1]) * w
    cum = np.concatenate([[0.0], np.cumsum(seg)])
    total = float(cum[-1])
    if not total > 0.0:
        return None
    out = {}
    for name, f in fractions:
        v = f * total
        k = int(min(max(np.searchsorted(cum, v, side="right") - 1, 0), seg.size - 1))
        r = v - cum[k]  # volume needed inside segment k: ha s + (hb - ha) s^2 / (2 w) = r
        ha, hb, wk = float(hs[k]), float(hs[k + 1]), float(w[k])
        a = 0.5 * (hb - ha) / wk if wk > 0 else 0.0
        if abs(a) * wk <= 1e-12 * max(ha, hb, 1e-300):
            sk = r / ha if ha > 0 else 0.0
        else:
            disc = max(ha * ha + 4.0 * a * r, 0.0)
            sk = 2.0 * r / (ha + math.sqrt(disc)) if ha + math.sqrt(disc) > 0 else 0.0
        out[name] = float(xs[k] + min(max(sk, 0.0), wk))
    return out


def deposit_distribution(scene, res: sh.Result) -> dict:
    """The deposit's mass fraction per bin along the run-out zone (50 mm, or 0.1 L without SI scales).

    Bins are aligned on the start of the run-out zone (the chute's horizontal straight; the top of the
    bed otherwise); positions are measured from it (negative: on the curve or the incline). The thickness
    is the last output's piecewise-linear profile (zero at the margins), integrated exactly per bin.
    """
    w = BIN_WIDTH_M / scene.scales.length if scene.scales.has_si else BIN_WIDTH_DIMENSIONLESS
    origin = runout_zone_start(scene.bed)
    origin = scene.bed.start if origin is None else origin
    rear, front = float(res.rear[-1]), float(res.front[-1])
    if not (math.isfinite(rear) and math.isfinite(front) and front > rear):
        return None  # no deposit on the bed (the mass left it)
    xs, hs = profile(res.x[-1], res.h[-1], rear, front)
    k0 = math.floor((rear - origin) / w + 1e-9)
    k1 = math.ceil((front - origin) / w - 1e-9)
    k1 = max(k1, k0 + 1)
    edges = origin + w * np.arange(k0, k1 + 1)
    vol = cell_averages(xs, hs, edges) * w
    total = float(np.sum(vol))
    frac = vol / total if total > 0 else vol
    rel = edges - origin
    bins = [{"from": float(a), "to": float(b), "fraction": float(f)} for a, b, f in zip(rel[:-1], rel[1:], frac)]
    out = {"origin": float(origin), "width": float(w), "bins": bins,
           "upstream_of_runout_zone": float(np.sum(frac[rel[1:] <= 1e-12]))}
    if scene.scales.has_si:
        out["si"] = {"origin_m": _si(scene, "xi", origin), "width_mm": BIN_WIDTH_M * 1000.0,
                     "bins_mm": [[round(float(a) * scene.scales.length * 1000.0, 6),
                                  round(float(b) * scene.scales.length * 1000.0, 6)] for a, b in zip(rel[:-1], rel[1:])]}
    return out


def _first_time(t, cond) -> float | None:
    idx = np.nonzero(cond)[0]
    return float(t[idx[0]]) if idx.size else None


def paper_observations(scene, res: sh.Result) -> dict:
    """The computed values beside the paper's observations (experiment 88, NOTES.md).

    * the rear stays nearly at rest for about 0.5 s: the time until the rear has moved
      :data:`REAR_MOVED_FRACTION` of the released length;
    * the length passes a maximum and shrinks to its final value: time and value of the maximum;
    * the front runs well into the horizontal part; the rear stops soon after reaching it;
    * the motion lasts about 1.4 s (2000 g release): the stop time.
    """
    t = np.asarray(res.t)
    rear = np.asarray(res.rear)
    front = np.asarray(res.front)
    length = front - rear
    moved = REAR_MOVED_FRACTION * scene.release.length
    t_rear = _first_time(t, rear - rear[0] >= moved)
    k_max = int(np.argmax(length))
    rz = runout_zone_start(scene.bed)
    t_rear_rz = None if rz is None else _first_time(t, rear >= rz)
    moving = np.nonzero(np.abs(np.diff(rear)) > 1e-9)[0]
    t_rear_stop = float(t[moving[-1] + 1]) if moving.size else None
    fmoving = np.nonzero(np.abs(np.diff(front)) > 1e-9)[0]
    t_front_stop = float(t[fmoving[-1] + 1]) if fmoving.size else None
    s = lambda kind, v: _si(scene, kind, v)  # noqa: E731
    obs = {
        "rear_nearly_at_rest": {
            "paper": "the rear stays nearly at rest for about 0.5 s (experiment 88, 2000 g, 50 deg)",
            "paper_s": 0.5, "definition": f"time until the rear has moved {REAR_MOVED_FRACTION:g} L",
            "t": t_rear, "s": s("t", t_rear), "moved_m": s("xi", moved)},
        "length_maximum": {
            "paper": "the pile length passes a maximum, then shrinks to its final value",
            "t": float(t[k_max]), "s": s("t", float(t[k_max])), "max_length": float(length[k_max]),
            "max_length_m": s("xi", float(length[k_max])), "final_length": float(length[-1]),
            "final_length_m": s("xi", float(length[-1])),
            "passes_maximum": bool(length[k_max] > length[-1] * (1 + 1e-6) and k_max < length.size - 1)},
        "rear_stops_after_reaching_horizontal": {
            "paper": "the rear stops soon after it reaches the horizontal part",
            "t_reaches": t_rear_rz, "s_reaches": s("t", t_rear_rz), "t_stops": t_rear_stop,
            "s_stops": s("t", t_rear_stop)},
        "motion_duration": {
            "paper": "the whole motion lasts about 1.4 s (experiment 88, 2000 g; Table I lists "
                     f"{'1500' if scene.name == 'pluss87' else '500'} g for this experiment)",
            "paper_s": 1.4, "t": res.stop_time, "s": s("t", res.stop_time),
            "t_front_stops": t_front_stop, "s_front_stops": s("t", t_front_stop)},
    }
    if rz is not None:
        obs["front_into_runout_zone"] = {
            "paper": "the front runs well into the horizontal part before decelerating",
            "beyond_start": float(front[-1] - rz), "beyond_start_m": s("xi", float(front[-1] - rz))}
    return obs


# ---------------------------------------------------------------------------------------------------
# analysis across runs
def _ladder_rows(scene, runs: list[Run]) -> tuple[list[dict], ladder.LadderAnalysis, ladder.LadderAnalysis]:
    fronts = [r.front if r.ok else None for r in runs]
    rears = [r.rear if r.ok else None for r in runs]
    af = ladder.analyse(fronts)
    ar = ladder.analyse(rears)
    rows = []
    for k, r in enumerate(runs):
        row = {"cells": r.task.cells, "front": r.front, "rear": r.rear, "seconds": r.seconds,
               "status": r.status, "stop_time": r.stop_time,
               "change_front": af.changes[k], "order_front": af.orders[k], "richardson_front": af.estimates[k],
               "change_rear": ar.changes[k], "order_rear": ar.orders[k], "richardson_rear": ar.estimates[k],
               "error": r.error, "warnings": run_warnings(scene, r), "quantiles": r.quantiles}
        if scene.scales.has_si:
            row["si"] = {"front_m": _si(scene, "xi", r.front), "rear_m": _si(scene, "xi", r.rear),
                         "change_front_mm": None if af.changes[k] is None else 1e3 * _si(scene, "xi", af.changes[k]),
                         "change_rear_mm": None if ar.changes[k] is None else 1e3 * _si(scene, "xi", ar.changes[k]),
                         "stop_time_s": _si(scene, "t", r.stop_time)}
        rows.append(row)
    return rows, af, ar


def _analysis_dict(scene, a: ladder.LadderAnalysis, threshold: dict | None = None) -> dict:
    out = {"converged": a.converged, "error": a.error, "order": a.order, "order_source": a.order_source,
           "finest": a.finest, "richardson_error": a.richardson_error, "spread": a.spread,
           "threshold": threshold}
    if scene.scales.has_si:
        mm = lambda v: None if v is None else 1e3 * _si(scene, "xi", v)  # noqa: E731
        out["si"] = {"converged_m": _si(scene, "xi", a.converged), "error_mm": mm(a.error)}
        if threshold is not None:
            out["si"]["threshold_mm"] = {k: mm(threshold[k]) for k in ("shift_below", "shift_above", "sensitivity")}
    return out


def ladder_caveats(name: str, a: ladder.LadderAnalysis, runs: list[Run] | None = None) -> list[str]:
    """What weakens a ladder's error estimate: no observed order at the finest rung, rungs not at rest."""
    out = []
    if a.converged is not None and a.order_source == "oscillating":
        out.append(f"{name}: the three finest rungs show no order (their changes alternate in sign): not in the "
                   f"asymptotic range, no extrapolation; the error bar is {ladder.SAFETY_UNOBSERVED:g} x the last change "
                   f"(order {a.order:g} assumed)")
    elif a.converged is not None and a.order_source == "not converging":
        out.append(f"{name}: the three finest rungs show no order (their changes do not fall): not in the asymptotic "
                   f"range, no extrapolation; the error bar is {ladder.SAFETY_UNOBSERVED:g} x their spread")
    elif a.converged is not None and a.order_source == "assumed":
        out.append(f"{name}: two rungs only, no order observed; the error bar is {ladder.SAFETY_UNOBSERVED:g} x the "
                   f"last change (order {a.order:g} assumed)")
    for r in runs or []:
        if r.status == "not at rest":
            out.append(f"{name}: the {r.task.cells}-cell run was not at rest at its end (t = {r.t_final:.4g}); "
                       "its final front is used")
        elif not r.ok:
            out.append(f"{name}: the {r.task.cells}-cell run {r.status}")
    return out


def crosscheck(scene, front_l: ladder.LadderAnalysis, front_e: ladder.LadderAnalysis,
               runs_l: list[Run] | None = None, runs_e: list[Run] | None = None, margin: str | None = None) -> dict:
    """Cross-check verdict: |converged_L - converged_E| against the bound error_L + error_E (+ thresholds).

    ``agree`` when the difference is within the bound, ``disagree`` otherwise, ``undetermined`` when a
    ladder gave no estimate. The bound is the sum of the two estimated discretization errors
    (:func:`comparisons.ladder.analyse`) and, for a margin (``margin = "front"`` or ``"rear"``), of each
    ladder's :func:`threshold_sensitivity` (the Eulerian margin is where h crosses ``h_front``, the
    Lagrangian's where h = 0): ``bound_parts`` holds the two sums. ``caveats`` lists what weakens an
    estimate (:func:`ladder_caveats`); a verdict with caveats is as good as its weakest ladder.
    """
    thr_l = threshold_sensitivity(runs_l, margin) if (margin and runs_l) else None
    thr_e = threshold_sensitivity(runs_e, margin) if (margin and runs_e) else None
    out = {"quantity": "front at rest (runout)", "lagrangian": _analysis_dict(scene, front_l, thr_l),
           "eulerian": _analysis_dict(scene, front_e, thr_e),
           "caveats": ladder_caveats("Lagrangian", front_l, runs_l) + ladder_caveats("Eulerian", front_e, runs_e)}
    if front_l.converged is None or front_e.converged is None:
        out.update(verdict="undetermined", difference=None, bound=None, ratio=None, bound_parts=None)
        return out
    diff = front_l.converged - front_e.converged
    disc = front_l.error + front_e.error
    thr = sum(t["sensitivity"] for t in (thr_l, thr_e) if t is not None and t["sensitivity"] is not None)
    bound = disc + thr
    verdict = "agree" if abs(diff) <= bound else "disagree"
    out.update(verdict=verdict, difference=diff, bound=bound,
               ratio=(abs(diff) / bound) if bound > 0 else None,
               bound_parts={"discretization": disc, "threshold": thr})
    if scene.scales.has_si:
        out["si"] = {"difference_mm": 1e3 * _si(scene, "xi", diff), "bound_mm": 1e3 * _si(scene, "xi", bound),
                     "bound_parts_mm": {"discretization": 1e3 * _si(scene, "xi", disc),
                                        "threshold": 1e3 * _si(scene, "xi", thr)}}
    return out


def work_precision(scene, ladders: dict, analyses: dict) -> dict:
    """Error in runout against wall seconds per solver, and the seconds needed for 1 % and 0.1 %.

    The error of a rung is its distance from that solver's own estimate of the converged runout
    (Richardson's, or the finest rung where its ladder shows no order), relative to the distance the front
    travels (estimate minus the released pile's front); ``finest_error`` is the finest rung's estimated
    error (the ladder's error bar, :func:`comparisons.ladder.analyse`) on the same scale.
    """
    out: dict = {"reference": "each solver's estimate of its converged front at rest (Richardson's where its "
                              "ladder shows an order, else its finest rung)",
                 "relative_to": "distance travelled by the front (converged front - released front)",
                 "tolerances": list(TOLERANCES)}
    for name, runs in ladders.items():
        a = analyses[name]
        pts = []
        if a.converged is not None:
            travel = a.converged - scene.release.front
            for r in runs:
                err = abs(r.front - a.converged) / travel if (r.ok and travel > 0) else None
                pts.append({"cells": r.task.cells, "seconds": r.seconds, "error": err,
                            "error_abs": None if not r.ok else abs(r.front - a.converged)})
        errs = [p["error"] for p in pts]
        secs = [p["seconds"] for p in pts]
        travel = None if a.converged is None else a.converged - scene.release.front
        fin = (a.error / travel) if (travel is not None and travel > 0 and a.error is not None) else None
        need = {}
        for tol in TOLERANCES:
            s, how = ladder.seconds_to_tolerance(errs, secs, tol) if pts else (None, "unknown")
            if a.order_source in ("oscillating", "not converging", "assumed") and (fin is None or fin > tol):
                # no order: the distances from the finest rung say nothing below its own error bar
                s, how = None, "unknown (no order observed)"
            need[f"{tol:g}"] = {"seconds": s, "how": how}
        out[name] = {"points": pts, "seconds_to": need, "reference_source": a.order_source, "finest_error": fin}
    return out


def viscosity_rows(scene, runs: list[Run], front_e: ladder.LadderAnalysis) -> list[dict]:
    """The viscosity sweep: each run's runout and its distance from the converged Eulerian runout."""
    ref = front_e.converged
    rows = []
    for r in runs:
        mu = dict(r.task.options).get("mu")
        row = {"mu": mu, "cells": r.task.cells, "front": r.front, "rear": r.rear, "status": r.status,
               "stop_time": r.stop_time, "seconds": r.seconds, "error": r.error,
               "warnings": run_warnings(scene, r),
               "distance_from_eulerian": (r.front - ref) if (r.ok and ref is not None) else None}
        if scene.scales.has_si:
            err = r.error or {}
            row["si"] = {"front_m": _si(scene, "xi", r.front), "rear_m": _si(scene, "xi", r.rear),
                         "distance_from_eulerian_mm": None if row["distance_from_eulerian"] is None
                         else 1e3 * _si(scene, "xi", row["distance_from_eulerian"]),
                         "failed_at_s": _si(scene, "t", err.get("t")), "failed_at_m": _si(scene, "xi", err.get("xi"))}
        rows.append(row)
    return rows


def variant_rows(scene, variants: list[Run], ladders: dict) -> list[dict]:
    """Each variant run beside the ladder run of the same solver and cells: what the option changes."""
    rows = []
    for r in variants:
        twin = next((b for b in ladders.get(r.task.solver, []) if b.task.cells == r.task.cells), None)
        changed = {k: v for k, v in r.task.options if twin is None or dict(twin.task.options).get(k) != v}
        d_front = (r.front - twin.front) if (twin is not None and r.ok and twin.ok) else None
        d_rear = (r.rear - twin.rear) if (twin is not None and r.ok and twin.ok) else None
        row = {"solver": r.task.solver, "cells": r.task.cells, "options": dict(r.task.options), "changed": changed,
               "status": r.status, "error": r.error, "front": r.front, "rear": r.rear, "stop_time": r.stop_time,
               "seconds": r.seconds, "reference_front": None if twin is None else twin.front,
               "reference_rear": None if twin is None else twin.rear,
               "front_change": d_front, "rear_change": d_rear}
        if scene.scales.has_si:
            row["si"] = {"front_m": _si(scene, "xi", r.front),
                         "front_change_mm": None if d_front is None else 1e3 * _si(scene, "xi", d_front),
                         "rear_change_mm": None if d_rear is None else 1e3 * _si(scene, "xi", d_rear)}
        rows.append(row)
    return rows


# ---------------------------------------------------------------------------------------------------
# the study
def _tasks(plan: Plan) -> tuple[dict, list[Task]]:
    ladders: dict = {}
    for solver in SOLVERS:
        cells = plan.cells(solver)
        opts = tuple(sorted(plan.options(solver).items()))
        # keep the finest result (figures), and the Lagrangian rungs that stand in for sweep runs
        keep = {cells[-1]} | (set(plan.viscosity_cells) if solver == "lagrangian" else set())
        ladders[solver] = [Task("ladder", solver, c, opts, keep=c in keep) for c in cells]
    visc = []
    for mu in VISCOSITIES:
        for c in plan.viscosity_cells:
            opts = tuple(sorted({**plan.options("lagrangian"), "mu": mu}.items()))
            visc.append(Task("viscosity", "lagrangian", c, opts, keep=True))
    # a sweep run identical to a ladder run is not run twice
    ladder_keys = {(t.solver, t.cells, t.options) for t in ladders["lagrangian"]}
    visc_new = [t for t in visc if (t.solver, t.cells, t.options) not in ladder_keys]
    variants = []
    for solver, v in plan.variants:
        cs = plan.cells(solver)
        vcell = cs[-2] if len(cs) > 1 else cs[-1]
        variants.append(Task("variant", solver, vcell, tuple(sorted({**plan.options(solver), **dict(v)}.items()))))
    extra = {lab: [Task("extra", sv, c, rung_options(op, c)) for c in cs]
             for lab, sv, op, cs in plan.extra_ladders}
    return {"ladders": ladders, "viscosity": visc, "viscosity_new": visc_new, "variants": variants,
            "extra": extra}, \
        [t for s in SOLVERS for t in ladders[s]] + visc_new + variants + [t for ts in extra.values() for t in ts]


def _progress(total: int, quiet: bool):
    if quiet:
        return None
    from tqdm import tqdm

    return tqdm(total=total, desc="runs", unit="run", file=sys.stderr, leave=False, dynamic_ncols=True)


def study(scene, plan: Plan, jobs: int, quiet: bool = False) -> tuple[dict, dict]:
    """Run everything of ``plan`` on ``scene``; return (report, material for the figures).

    The report is the JSON-ready dict described in :mod:`comparisons.report`.
    """
    t_start = time.perf_counter()
    groups, tasks = _tasks(plan)
    data, source = scene.raw, scene.source
    runs: dict[Task, Run] = {}
    audits: dict = {}
    audit_errors: dict = {}
    audit_tasks = [Task("audit", s, t.cells, t.options) for s in SOLVERS
                   for t in groups["ladders"][s][-plan.audit_rungs:]]
    # the coarsest rungs first: they give the audit runs their time horizon
    probes = [groups["ladders"][s][0] for s in SOLVERS]
    rest = sorted((t for t in tasks if t not in probes), key=lambda t: -t.cost())
    bar = _progress(len(tasks) + len(audit_tasks), quiet)

    def done(run: Run) -> None:
        runs[run.task] = run
        if bar is not None:
            bar.set_postfix_str(f"{run.task.solver} {run.task.cells}: {run.status} {run.wall:.1f} s", refresh=False)
            bar.update(1)

    def audited(item) -> None:
        task, a, err = item
        if a is not None:
            audits[(task.solver, task.cells)] = a
        else:
            audit_errors[(task.solver, task.cells)] = err
        if bar is not None:
            bar.set_postfix_str(f"audit {task.solver} {task.cells}", refresh=False)
            bar.update(1)

    combos = tuple(dict.fromkeys((t.solver, t.options) for t in tasks))
    try:
        if jobs <= 1:
            warm_up(data, source, combos)
            for t in probes:
                done(execute(data, source, t, plan.run_limit))
            horizon = audit_horizon(scene, [runs[t] for t in probes])
            for t in audit_tasks:
                audited(execute_audit_run(data, source, t, horizon, plan))
            for t in rest:
                done(execute(data, source, t, plan.run_limit))
        else:
            ctx = multiprocessing.get_context()
            locks = {solver: ctx.Lock() for solver in dict.fromkeys(solver for solver, _ in combos)}
            with ProcessPoolExecutor(max_workers=jobs, mp_context=ctx, initializer=warm_up,
                                     initargs=(data, source, combos, locks, ctx.Value("i", 0))) as pool:
                for t, fut in [(t, pool.submit(execute, data, source, t, plan.run_limit)) for t in probes]:
                    try:
                        done(fut.result())
                    except Exception as exc:  # noqa: BLE001 - a worker that died
                        msg = f"worker process failed: {type(exc).__name__}: {exc}"
                        done(Run(t, "error", 0.0, error={"reason": msg, "t": None, "xi": None, "message": msg}))
                horizon = audit_horizon(scene, [runs[t] for t in probes])
                # the audit runs are the longest tasks: they go first
                pending = {pool.submit(execute_audit_run, data, source, t, horizon, plan): ("audit", t)
                           for t in audit_tasks}
                pending.update({pool.submit(execute, data, source, t, plan.run_limit): ("run", t) for t in rest})
                while pending:
                    finished, _ = wait(pending, return_when=FIRST_COMPLETED)
                    for fut in finished:
                        kind, t = pending.pop(fut)
                        try:
                            item = fut.result()
                        except Exception as exc:  # noqa: BLE001 - a worker that died (BrokenProcessPool)
                            msg = f"worker process failed: {type(exc).__name__}: {exc}"
                            item = (Run(t, "error", 0.0, error={"reason": msg, "t": None, "xi": None, "message": msg})
                                    if kind == "run" else (t, None, msg))
                        if kind == "run":
                            done(item)
                        else:
                            audited(item)
    finally:
        if bar is not None:
            bar.close()
    t_runs = time.perf_counter() - t_start

    ladders = {s: [runs[t] for t in groups["ladders"][s]] for s in SOLVERS}
    visc_runs = [runs[t] if t in runs else _ladder_twin(runs, t) for t in groups["viscosity"]]
    variant_runs = [runs[t] for t in groups["variants"]]
    extra_runs = {lab: [runs[t] for t in ts] for lab, ts in groups["extra"].items()}
    report, material = assemble(scene, plan, jobs, ladders, visc_runs, audits, audit_errors, variant_runs,
                                extra_runs)
    report["timing"] = {"runs_and_audits_seconds": t_runs,
                        "cpu_seconds_in_runs": float(sum(r.wall for r in runs.values()))}
    return report, material


def _ladder_twin(runs: dict, task: Task) -> Run:
    for t, r in runs.items():
        if t.role == "ladder" and (t.solver, t.cells, t.options) == (task.solver, task.cells, task.options):
            return r
    raise KeyError(task)


def _finest(runs: list[Run]) -> Run:
    """The finest run of a ladder that ended well (else the finest one)."""
    for r in reversed(runs):
        if r.ok:
            return r
    return runs[-1]


def assemble(scene, plan: Plan, jobs: int, ladders: dict, visc_runs: list, audits: dict,
             audit_errors: dict, variant_runs: list | None = None, extra_runs: dict | None = None
             ) -> tuple[dict, dict]:
    """The report dict and the figure material from the finished runs."""
    effects = sh.build_effects(scene)
    rep: dict = {"scene": _scene_dict(scene), "units": _units(scene),
                 "effects": [{"name": e.name, "description": e.describe()} for e in effects],
                 "plan": {**plan.describe(), "jobs": jobs}}
    rep["solvers"] = {}
    rep["deposit"] = {}
    rep["paper"] = {} if scene.name in PAPER_SCENES else None
    finest = {}
    for s in SOLVERS:
        f = _finest(ladders[s])
        finest[s] = f
        rep["solvers"][s] = run_summary(scene, f)
        if f.result is not None and f.ok and f.front is not None and math.isfinite(f.front):
            rep["deposit"][s] = deposit_distribution(scene, f.result)
            if rep["paper"] is not None:
                rep["paper"][s] = paper_observations(scene, f.result)
        else:
            rep["deposit"][s] = None
            if rep["paper"] is not None:
                rep["paper"][s] = None
    rep["convergence"] = {}
    analyses = {}
    rear_analyses = {}
    for s in SOLVERS:
        rows, af, ar = _ladder_rows(scene, ladders[s])
        rep["convergence"][s] = rows
        analyses[s] = af
        rear_analyses[s] = ar
    rep["convergence_summary"] = {s: {q: _analysis_dict(scene, a[s], threshold_sensitivity(ladders[s], q))
                                      for q, a in (("front", analyses), ("rear", rear_analyses))} for s in SOLVERS}
    rep["crosscheck"] = _crosscheck_all(scene, ladders["lagrangian"], ladders["eulerian"], analyses["lagrangian"],
                                        rear_analyses["lagrangian"], analyses["eulerian"], rear_analyses["eulerian"])
    rep["extra_ladders"] = {}
    extra_analyses = {}
    plan_options = {lab: dict(op) for lab, _, op, _ in plan.extra_ladders}
    for lab, rs in (extra_runs or {}).items():
        rows, af, ar = _ladder_rows(scene, rs)
        extra_analyses[lab] = af
        rep["extra_ladders"][lab] = {"solver": rs[0].task.solver, "options": plan_options.get(lab, dict(rs[0].task.options)),
                                     "rows": rows, "front": _analysis_dict(scene, af, threshold_sensitivity(rs, "front")),
                                     "rear": _analysis_dict(scene, ar, threshold_sensitivity(rs, "rear"))}
        if "mu_times_cells" in plan_options.get(lab, {}):
            rep["extra_ladders"][lab]["crosscheck"] = _crosscheck_all(scene, rs, ladders["eulerian"], af, ar,
                                                                      analyses["eulerian"], rear_analyses["eulerian"])
    rep["work_precision"] = work_precision(scene, {**ladders, **(extra_runs or {})}, {**analyses, **extra_analyses})
    rep["viscosity"] = viscosity_rows(scene, visc_runs, analyses["eulerian"])
    rep["variants"] = variant_rows(scene, variant_runs or [], ladders)
    rep["mass_audit"] = {"method": "fipy VanLeerConvectionTerm (explicit TVD), the solver's velocity "
                                   "interpolated on a fixed uniform grid; L1 distance relative to the volume",
                         "cells_per_length": list(plan.audit_grids),
                         "output_spacing": plan.audit_spacing,
                         "note": "each audited run is a run of its own with outputs every output_spacing, "
                                 "to 1.5 x the coarsest rungs' stop time"}
    for s in SOLVERS:
        entries = []
        for t in [r.task for r in ladders[s]][-plan.audit_rungs:]:
            if (s, t.cells) in audits:
                for c, a in zip(plan.audit_grids, audits[(s, t.cells)]):
                    entries.append({"cells": t.cells, "cells_per_length": c, **a.summary()})
            else:
                entries.append({"cells": t.cells, "error": audit_errors.get((s, t.cells), "not run")})
        rep["mass_audit"][s] = entries
    material = {"scene": scene, "finest": {s: finest[s].result for s in SOLVERS},
                "viscosity": visc_runs, "ladders": ladders}
    return rep, material


def _crosscheck_all(scene, runs_l, runs_e, front_l, rear_l, front_e, rear_e) -> dict:
    """The cross-check of a Lagrangian ladder against an Eulerian one: the front's verdict, with the rear's
    under ``"rear"`` and the volume quantiles' (which do not depend on how a margin is defined) under
    ``"quantiles"``."""
    out = crosscheck(scene, front_l, front_e, runs_l, runs_e, margin="front")
    out["rear"] = crosscheck(scene, rear_l, rear_e, runs_l, runs_e, margin="rear")
    out["rear"]["quantity"] = "rear at rest"
    out["quantiles"] = {}
    for name, f in QUANTILES:
        an = {s: ladder.analyse([r.quantiles.get(name) if (r.ok and r.quantiles) else None for r in rs])
              for s, rs in (("lagrangian", runs_l), ("eulerian", runs_e))}
        c = crosscheck(scene, an["lagrangian"], an["eulerian"], runs_l, runs_e)
        c["quantity"] = f"{100 * f:g} % of the deposit's volume behind"
        c["finest"] = {s: (_finest(rs).quantiles or {}).get(name) for s, rs in (("lagrangian", runs_l),
                                                                                 ("eulerian", runs_e))}
        out["quantiles"][name] = c
    return out


def _scene_dict(scene) -> dict:
    r = scene.release
    out = {"name": scene.name, "description": scene.description, "source": scene.source,
           "units": scene.units, "eps": scene.eps, "bed": scene.bed.describe(), "bed_end": scene.bed.end,
           "runout_zone_start": runout_zone_start(scene.bed),
           "release": {"shape": r.shape, "rear": r.rear, "front": r.front, "length": r.length,
                       "height": r.height, "volume": r.volume},
           "material": {"delta_deg": math.degrees(scene.material.delta),
                        "phi_deg": math.degrees(scene.material.phi),
                        "k_act": scene.material.k_act, "k_pass": scene.material.k_pass}}
    width = scene.bed.params.get("width")
    if scene.scales.has_si and width is not None and scene.material.density is not None:
        out["mass_kg"] = r.volume * scene.scales.length * scene.scales.height * width * scene.material.density
    return out


def _units(scene) -> dict:
    out = {"position": "dimensionless: arc length along the bed from its top, in units of L",
           "thickness": "dimensionless: units of H", "time": "dimensionless: units of sqrt(L/g)",
           "velocity": "dimensionless: units of sqrt(g L)"}
    if scene.scales.has_si:
        sc = scene.scales
        out["si"] = {"L_m": sc.length, "H_m": sc.height, "g_m_per_s2": sc.g, "time_scale_s": sc.time_scale,
                     "velocity_scale_m_per_s": sc.velocity_scale,
                     "note": "SI values are under 'si' keys: m along the bed from its top, s, m/s, mm"}
    else:
        out["si"] = None
    return out


# ---------------------------------------------------------------------------------------------------
# command line
class _Parser(argparse.ArgumentParser):
    """argparse with errors on one line (exit 2)."""

    def error(self, message: str):  # type: ignore[override]
        self.exit(2, f"{self.prog}: error: {message}\n")


def _parser() -> argparse.ArgumentParser:
    p = _Parser(prog="python -m comparisons.runout",
                description="Run both solvers on a scene: runout, convergence, viscosity, cross-check, "
                            "mass audit, figures.")
    p.add_argument("scene", nargs="?", default=DEFAULT_SCENE,
                   help=f"a bundled scene name or a path to a .toml file (default: {DEFAULT_SCENE})")
    p.add_argument("--json", action="store_true", help="print one JSON object on stdout (no progress bars)")
    p.add_argument("--out", metavar="DIR", default=None, help="figure directory (default: runout-<scene>/)")
    p.add_argument("--quick", action="store_true", help="a short ladder (CI, smoke tests; under a minute)")
    p.add_argument("--jobs", metavar="N", type=_positive_int, default=None,
                   help="parallel worker processes for the runs (default: the machine's cores)")
    return p


def _positive_int(text: str) -> int:
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a positive integer, got {text!r}") from None
    if n < 1:
        raise argparse.ArgumentTypeError(f"must be a positive integer, got {text!r}")
    return n


def _fail(message: str) -> int:
    sys.stderr.write("python -m comparisons.runout: error: " + " ".join(message.split()) + "\n")
    return 2


def main(argv: list[str] | None = None) -> int:
    """The command line; returns the exit status (0 done, 1 an unexpected failure, 2 bad input)."""
    t0 = time.perf_counter()
    try:
        args = _parser().parse_args(argv)
    except SystemExit as exc:  # --help (0) or a bad option (2, one line already on stderr)
        return int(exc.code or 0)
    try:
        scene = sh.load_scene(args.scene)
    except sh.SceneError as exc:
        return _fail(str(exc))
    out = Path(args.out) if args.out is not None else Path(f"runout-{scene.name}")
    if out.exists() and not out.is_dir():
        return _fail(f"--out {out}: exists and is not a directory")
    parent = out.resolve().parent
    if parent.exists() and not parent.is_dir():
        return _fail(f"--out {out}: its parent is not a directory")
    jobs = args.jobs if args.jobs is not None else (os.cpu_count() or 1)
    plan = PLANS["quick" if args.quick else "default"]
    os.environ.setdefault("FIPY_SOLVERS", "scipy")

    try:
        parent.mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.tmp-", dir=parent))
    except OSError as exc:
        return _fail(f"--out {out}: cannot write there ({exc.strerror or exc})")
    from . import report as report_mod

    try:
        rep, material = study(scene, plan, jobs, quiet=args.json)
        from . import figures

        files = figures.draw_all(rep, material, tmp)
        rep["figures"] = [str(out / f) for f in files]
        rep["timing"]["total_seconds"] = time.perf_counter() - t0
        (tmp / "report.json").write_text(report_mod.to_json(rep) + "\n", encoding="utf-8")
        _move_into_place(tmp, out)
    except KeyboardInterrupt:
        shutil.rmtree(tmp, ignore_errors=True)
        sys.stderr.write("interrupted: nothing written\n")
        return 130
    except Exception:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    rep["timing"]["total_seconds"] = time.perf_counter() - t0
    if args.json:
        sys.stdout.write(report_mod.to_json(rep) + "\n")
    else:
        sys.stdout.write(report_mod.render(rep))
    return 0


def _move_into_place(tmp: Path, out: Path) -> None:
    """Move the finished files from ``tmp`` into ``out`` (a rename when ``out`` does not exist yet)."""
    if not out.exists():
        os.replace(tmp, out)
        return
    for f in sorted(tmp.iterdir()):
        os.replace(f, out / f.name)
    tmp.rmdir()


if __name__ == "__main__":
    from comparisons.runout import main as _main

    sys.exit(_main())
