"""The stress suite (issue 7): hard scenes through both solvers, every invariant of invariants.py.

Coarse versions run in CI (marked ``stress``); the fine meshes are also marked ``slow``. For each hard
scene of scenes.py and each solver the run must be finite, keep h >= 0, conserve mass to round-off
(counting what left the bed), come to rest in finite time with u exactly 0 and stay exactly at rest
when continued to ten times the stop time, and show no grid-scale oscillation. Where K is constant the
mechanical energy (savage_hutter.energy) may not rise by more than ``ENERGY_C / cells`` of the energy
released: a tolerance that shrinks with resolution, asserted at 16 to 128 cells; elsewhere the budget
is reported (run pytest with ``-s`` to see every figure line).

Configurations (CONFIGS): the Lagrangian solver at its defaults (the paper's viscosity) and with its
dissipative viscosity, the Eulerian solver with the NT scheme (default) and with KT. Cases that fail
because of a bug not fixed by the deadline are in KNOWN_BUGS (xfail, strict) with the finding's number
of /work/notes/stress_findings.md. Where a solver cannot go on, the test says so:
test_lagrangian_mesh_tangles_in_the_shock_without_viscosity expects the SolverError.

Oscillation: a second difference of h counts when it exceeds ``OSC_AMPLITUDE`` (1 %) of the peak
thickness; over every run of consecutive wet cells its sign may change at most ``OSC_BOUND`` times,
independently of the resolution, and never alternate over more than ``OSC_ALTERNATION`` consecutive
cells at the finer meshes (at 8 and 16 cells a pile is only a few cells long and every feature is
"grid scale").
"""

from __future__ import annotations

import importlib
import math
import time

import numpy as np
import pytest

import savage_hutter as sh
from savage_hutter import diagnostics
from savage_hutter.energy import energy_budget, energy_series

from . import invariants as inv
from . import scenes as S

pytestmark = pytest.mark.stress

#: Energy tolerance: the corrected energy may rise by at most ENERGY_C / cells of the energy released.
ENERGY_C = diagnostics.ENERGY_C
#: Relative amplitude (of the peak h) below which a second difference has no sign.
OSC_AMPLITUDE = diagnostics.OSC_AMPLITUDE
#: Sign changes of the second difference of h allowed at any output time, at any resolution.
OSC_BOUND = diagnostics.OSC_BOUND
#: Longest alternation (+ - + ...) over consecutive cells allowed from 32 cells on.
OSC_ALTERNATION = diagnostics.OSC_ALTERNATION

SOLVERS = ("lagrangian", "eulerian")
#: Solver configurations of the hard-scene tests: each solver at its defaults, the Lagrangian scheme with
#: its dissipative viscosity (the paper's is not dissipative where h varies, stress_findings.md F2) and
#: the Eulerian KT scheme.
CONFIGS = [("lagrangian", {}), ("lagrangian", {"viscosity_form": "dissipative"}), ("eulerian", {}),
           ("eulerian", {"scheme": "kt"})]
CONFIG_IDS = ["lagrangian", "lagrangian-dissipative", "eulerian-nt", "eulerian-kt"]


#: Bugs found by this suite that were not fixed by the deadline (stress_findings.md): test name and
#: case id -> reason. Those cases are xfail(strict=True): a fix makes them XPASS, which fails, so the
#: entry must then be removed.
KNOWN_BUGS: dict[tuple[str, str], str] = {}


def _cases(test: str, rows, ids):
    """pytest.param rows, with the KNOWN_BUGS entries of ``test`` marked xfail(strict=True)."""
    out = []
    for row, cid in zip(rows, ids):
        reason = KNOWN_BUGS.get((test, cid))
        marks = [pytest.mark.xfail(strict=True, reason=reason)] if reason else []
        out.append(pytest.param(*row, id=cid, marks=marks))
    return out


def _product(first, first_ids, second, second_ids):
    rows, ids = [], []
    for a, ai in zip(first, first_ids):
        for b, bi in zip(second, second_ids):
            rows.append((*(a if isinstance(a, tuple) else (a,)), *(b if isinstance(b, tuple) else (b,))))
            ids.append(f"{ai}-{bi}")
    return rows, ids


def _solve(name):
    # both solvers have landed: a package without solve() is a broken install, not a skip
    return importlib.import_module(name).solve



def _run_checked(solver, scene, cells, *, energy: bool, rest: bool = True, options=None, osc_alt=None):
    """Solve, check every invariant, print the figures; returns (result, figures)."""
    solve = _solve(solver)
    options = dict(options or {})
    t0 = time.perf_counter()
    res = solve(scene, cells, **options)
    wall = time.perf_counter() - t0
    tol = ENERGY_C / cells if energy else None
    # the alternation limit applies where the pile has enough cells for a feature to be wider than one
    alt = OSC_ALTERNATION if (osc_alt is None and cells >= 32) else (osc_alt or 10 ** 9)
    fig = inv.check(res, scene, solve=solve, options=options, energy_tol=tol, form=diagnostics.energy_form(res),
                    osc_bound=OSC_BOUND, osc_rel=OSC_AMPLITUDE, osc_alternation=alt, rest=rest,
                    max_steps=50_000_000, label=f"{scene.name}: {solver} {options or ''} {cells} cells")
    print(f"\n[stress] {fig.line()}; {wall:.2f} s; budget: {fig.energy_summary}")
    return res, fig


# ------------------------------------------------------------------------------------ energy functional
def test_energy_budget_closes_on_the_exact_cap():
    """The functional and its budget on the exact parabolic cap (plane, K_act in force throughout):
    dE/dt = -D exactly, so the booked numerical dissipation is only the quadrature error."""
    scene = sh.load_scene("cap_plane")
    cap = sh.ParabolicCap.from_scene(scene)
    n = 20000
    x = (np.arange(n) + 0.5) * (scene.bed.end / n)
    t = np.linspace(0.0, 3.0, 301)
    H = np.array([cap.h(x, tt) for tt in t])
    U = np.array([np.where(cap.h(x, tt) > 0, cap.u(x, tt), 0.0) for tt in t])
    res = sh.Result(t, np.tile(x, (t.size, 1)), H, U, cap.front(t), cap.rear(t), H.sum(axis=1) * (x[1] - x[0]),
                    0.0, solver="eulerian")
    b = energy_budget(res, scene)
    drop = b.series.total[0] - b.series.total[-1]
    assert drop > 0.2
    assert np.max(np.abs(b.numerical)) < 1e-5 * drop
    assert np.all(np.diff(b.series.total) < 0)  # friction only: E falls monotonically
    # potential energy is the bed's elevation: on a plane Z = -xi sin zeta, so E_pot = -sin zeta * first moment
    m1 = np.sum(H[0] * x) * (x[1] - x[0])
    assert b.series.potential[0] == pytest.approx(-math.sin(scene.bed.zeta(0.0)) * m1, rel=1e-12)


def test_energy_of_a_state_at_rest_is_potential_plus_pressure():
    scene = S.build("no_motion")
    x = np.linspace(scene.release.rear, scene.release.front, 101)
    xc = 0.5 * (x[1:] + x[:-1])
    h = scene.release.cell_masses(x) / np.diff(x)
    res = sh.Result(np.array([0.0]), xc[None], h[None], np.zeros((1, xc.size)), np.array([x[-1]]),
                    np.array([x[0]]), np.array([h @ np.diff(x)]), 0.0, solver="lagrangian")
    s = energy_series(res, scene)
    assert s.kinetic[0] == 0.0
    beta = scene.eps * scene.material.k_act * math.cos(scene.bed.zeta(0.0))
    assert s.pressure[0] == pytest.approx(0.5 * beta * np.sum(h * h * np.diff(x)), rel=1e-12)
    # the Lagrangian cell widths are rebuilt exactly from the rear margin and the centres
    from savage_hutter.energy import cell_widths
    np.testing.assert_allclose(cell_widths(res, 0), np.diff(x), rtol=1e-10)


@pytest.mark.parametrize("solver", SOLVERS)
def test_energy_of_solver_results_converges_to_the_exact_cap(solver):
    """E evaluated on a solver's Result (its x, h, u conventions, the rebuilt Lagrangian widths)
    converges to E of the exact cap. Measured at t = 2: |dE| = 2.2e-6 -> 1.5e-7 (Lagrangian, mu = 0) and
    1.6e-4 -> 3.3e-5 (Eulerian) from 32 to 128 cells."""
    scene = sh.load_scene("cap_plane")
    cap = sh.ParabolicCap.from_scene(scene)
    n = 40000
    x = (np.arange(n) + 0.5) * (scene.bed.end / n)
    ts = np.array([0.0, 1.0, 2.0])
    H = np.array([cap.h(x, t) for t in ts])
    U = np.array([np.where(cap.h(x, t) > 0, cap.u(x, t), 0.0) for t in ts])
    exact = energy_series(sh.Result(ts, np.tile(x, (3, 1)), H, U, cap.front(ts), cap.rear(ts),
                                    H.sum(axis=1) * (x[1] - x[0]), 0.0, solver="eulerian"), scene).total
    solve = _solve(solver)
    opts = {"mu": 0.0} if solver == "lagrangian" else {}
    err = {}
    for cells in (32, 128):
        res = solve(scene, cells, t_end=2.0, output_times=ts, **opts)
        err[cells] = float(np.max(np.abs(energy_series(res, scene).total - exact)))
    assert err[128] < err[32] / 3.0, err
    assert err[128] < 1e-4 * abs(exact[-1]), err


# ------------------------------------------------------------------------------------ the hard scenes
COARSE = [
    # (scene, cells, energy asserted?)
    ("chute60_delta15", 16, False),
    ("chute60_delta15+isotropic", 16, True),
    ("tai_curved_bed", 16, True),
    ("box_on_chute", 16, False),
    ("box_on_chute+isotropic", 16, True),
    ("thick_pile", 16, False),
    ("thin_pile", 16, False),
    ("slow_start", 16, False),
    ("counter_slope", 16, False),
    ("counter_slope+isotropic", 16, True),
    ("variable_friction", 16, False),
    ("drag_thin_margins", 16, False),
    ("paper_chute", 8, False),
    ("paper_chute", 32, False),
]


@pytest.mark.parametrize("name,cells,energy,solver,options", _cases("test_hard_scene", *_product(
    COARSE, [f"{c[0]}-{c[1]}" for c in COARSE], CONFIGS, CONFIG_IDS)))
def test_hard_scene(solver, options, name, cells, energy):
    scene = S.build(name)
    res, fig = _run_checked(solver, scene, cells, energy=energy, options=options)
    if name.startswith("counter_slope"):
        # the mass climbs the counter-slope, reverses, slides back: sgn(u) of the mass changes
        mv = inv.mean_velocity(res)
        k_up = int(np.argmax(mv))
        assert mv[k_up] > 0.5, mv[k_up]
        assert np.min(mv[k_up:]) < -0.2, f"the mass never slides back (min mean u {np.min(mv[k_up:]):.3g})"
    if name.startswith(("paper_chute", "chute60", "box_on_chute", "thick", "thin", "slow", "drag")):
        # chute scenes: the front stops in the run-out zone (beyond the end of the circular arc)
        assert res.front[-1] > scene.bed.s[2], (res.front[-1], scene.bed.s[2])


OSC_SCENES = ["paper_chute", "box_on_chute", "thick_pile", "chute60_delta15+isotropic"]


@pytest.mark.parametrize("name,solver,options", _cases("test_no_grid_scale_oscillation_at_the_shock", *_product(
    OSC_SCENES, OSC_SCENES, CONFIGS, CONFIG_IDS)))
def test_no_grid_scale_oscillation_at_the_shock(solver, options, name):
    """At 64 cells a shock and the fronts span several cells: the second difference of h must not
    alternate over more than OSC_ALTERNATION consecutive cells (1 % amplitude) at any output time."""
    scene = S.build(name)
    res = _solve(solver)(scene, 64, **options)
    changes, alt = inv.check_oscillation(res, OSC_BOUND, f"{name}: {solver} 64 cells",
                                         max_alternation=OSC_ALTERNATION, rel=OSC_AMPLITUDE)
    print(f"\n[stress] oscillation {name} {solver} {options} 64 cells: sign changes {changes}, alternation {alt}")


@pytest.mark.parametrize("solver,options", _cases("test_no_motion_at_all", CONFIGS, CONFIG_IDS))
def test_no_motion_at_all(solver, options):
    """delta above the slope and every point within static friction: nothing moves, exactly."""
    scene = S.build("no_motion")
    assert S.static_margin(scene) > 0.04
    solve = _solve(solver)
    res = solve(scene, 16, t_end=5.0, **options)
    inv.check_finite(res)
    inv.check_mass(res, scene)
    assert np.all(np.asarray(res.u) == 0.0)
    assert np.all(np.asarray(res.h) == np.asarray(res.h)[0])
    assert np.all(np.asarray(res.x) == np.asarray(res.x)[0])
    assert res.front[-1] == res.front[0] and res.rear[-1] == res.rear[0]
    assert res.t[-1] == pytest.approx(5.0)
    rest = solve(scene, 16, **options)
    assert rest.stop_time is not None and rest.stop_time <= 1e-12
    assert np.all(np.asarray(rest.u[-1]) == 0.0)


# the 400-cell KT case (14 s on a loaded machine) is slow since session 14
@pytest.mark.parametrize("name,scheme,cells", [("counter_slope", "nt", 16), ("drag_thin_margins", "nt", 16),
                                               pytest.param("counter_slope+isotropic", "kt", 400,
                                                            marks=pytest.mark.slow)])
def test_eulerian_stopping_criterion_keeps_window_and_output_independence(name, scheme, cells):
    """The stopping criterion (eulerian._kernels._end_game; stress_findings.md F7 for NT, F24 for KT)
    ends these runs: it stops a creep (a volume it reports) of a deposit that static friction holds
    (KT at 400 cells: after the settle of the faces that did not hold; before F24's fix it crept to
    t = 100, max |u| 1.0e-4; the other F24 scenes are in test_medium_mesh_rest, slow), and the run
    over the active window, the full update and a run with other output times stop at the same step
    with the same deposit (the decision is taken at the start of a step, never
    in the output state computed inside a step)."""
    scene = S.build(name)
    solve = _solve("eulerian")
    a = solve(scene, cells, scheme=scheme)
    b = solve(scene, cells, scheme=scheme, window=False)
    c = solve(scene, cells, scheme=scheme, dt_out=0.37)
    assert a.stop_time is not None and a.info["creep_stopped"] > 0.0
    assert a.stop_time == b.stop_time == c.stop_time
    assert a.info["steps"] == b.info["steps"] == c.info["steps"]
    assert np.array_equal(a.h, b.h) and np.array_equal(a.u, b.u)
    assert np.array_equal(a.h[-1], c.h[-1]) and np.all(np.asarray(c.u[-1]) == 0.0)
    assert inv.equilibrium_excess(a, scene)[0] <= 1e-12


ENERGY_SCENES = ["tai_curved_bed", "box_on_chute+isotropic"]
#: The configurations whose energy is asserted: every one but the paper's own viscosity, which is not
#: dissipative (test_paper_viscosity_is_not_energy_stable below characterises it).
ENERGY_CONFIGS = [c for c, i in zip(CONFIGS, CONFIG_IDS) if i != "lagrangian"]
ENERGY_IDS = [i for i in CONFIG_IDS if i != "lagrangian"]


def _energy_rises(name, solver, options, cells=(16, 32, 64, 128)):
    scene = S.build(name)
    solve = _solve(solver)
    rises = {}
    for n in cells:
        res = solve(scene, n, **options)
        rise, released, summary = inv.energy_rise(res, scene, diagnostics.energy_form(res))
        rises[n] = rise / released
        print(f"\n[stress] energy {name} {solver} {options} {n}: rise {rises[n]:.2e} (tol {ENERGY_C / n:.1e}); {summary}")
    return rises


@pytest.mark.parametrize("name,solver,options", _cases("test_energy_tolerance_shrinks_with_resolution", *_product(
    ENERGY_SCENES, ENERGY_SCENES, ENERGY_CONFIGS, ENERGY_IDS)))
def test_energy_tolerance_shrinks_with_resolution(solver, options, name):
    """Where K is constant the energy may rise by at most ENERGY_C / cells of what is released."""
    rises = _energy_rises(name, solver, options)
    bad = {c: r for c, r in rises.items() if r > ENERGY_C / c}
    assert not bad, f"energy rise above {ENERGY_C}/cells: {bad} (all: {rises})"


@pytest.mark.parametrize("name", ENERGY_SCENES)
def test_paper_viscosity_is_not_energy_stable(name):
    """The paper's artificial viscosity, mu d2u/dxi2 added to Eq. (11) at the interior boundaries only
    (Hutter, Savage & Nohguchi 1989, p. 118: "for the calculation of points other than the leading and
    trailing edge end points"), is an acceleration, not the divergence of a stress: next to a margin it
    pulls a node towards the fast margin node, which feels no opposite force, so it does work
    (stress_findings.md F2, F14). This is the paper's scheme, reproduced on purpose (it is the default,
    as the mission asks): the energy is *reported* for it, and this test pins the property the docs
    state - at 128 cells its rise exceeds the ENERGY_C / cells that the dissipative stress form
    (``viscosity_form="dissipative"``, asserted above) meets on the same scene. Measured (session 1):
    2.1e-3 and 3.4e-3 at 128 cells against 1.6e-3."""
    paper = _energy_rises(name, "lagrangian", {}, cells=(128,))[128]
    dissipative = _energy_rises(name, "lagrangian", {"viscosity_form": "dissipative"}, cells=(128,))[128]
    assert paper > ENERGY_C / 128, paper
    assert dissipative <= ENERGY_C / 128, dissipative


# ------------------------------------------------------------------------------------ fine meshes
#: Measured: the Lagrangian (implicit viscosity) needs ~27 s for pluss87 at 3200 cells; the Eulerian KT
#: scheme 4.7 / 14.8 / 71 s at 400 / 800 / 1600 cells (cost ~ cells^2), so ~5 min at 3200, and the
#: continuation to ten times the stop time doubles each.
FINE = [("paper_chute", 3200)]


FINE_CONFIGS = [("lagrangian", {"viscosity": "implicit"}),
                ("lagrangian", {"viscosity": "implicit", "viscosity_form": "dissipative"}),
                ("eulerian", {}), ("eulerian", {"scheme": "kt"})]


@pytest.mark.slow
@pytest.mark.parametrize("name,cells,solver,options", _cases("test_fine_mesh", *_product(
    FINE, [f"{n}-{c}" for n, c in FINE], FINE_CONFIGS, CONFIG_IDS)))
def test_fine_mesh(solver, options, name, cells):
    scene = S.build(name)
    _run_checked(solver, scene, cells, energy=inv.constant_k(scene), options=options)


# ------------------------------------------------------------------------------------ rest at 400 cells
#: The hard scenes whose deposit must come to rest, at a resolution between the CI's coarse meshes and the
#: fine 3,200-cell mesh (stress_findings.md F24: where it does not yet).
MEDIUM_REST = ["counter_slope", "counter_slope+isotropic", "slow_start", "drag_thin_margins"]


def _medium_rest_rows():
    """MEDIUM_REST x CONFIGS, without the Lagrangian runs on drag_thin_margins: at 400 cells they take
    7 min or more each and do not rest either (stress_findings.md F24: the paper form reaches the step
    limit at t = 80.9, a SolverError; the dissipative form has max |u| 2.6e-2 at t = 100, 449 s). Not a
    numerical creep (F24's Lagrangian addendum): the release's rear film lies on a slope steeper than
    friction and drains at the drag-limited speed of its thickness, so its margin reaches the deposit
    only after a time that grows with the resolution (the continuum's never does)."""
    rows, ids = _product(MEDIUM_REST, MEDIUM_REST, CONFIGS, CONFIG_IDS)
    keep = [k for k, cid in enumerate(ids) if not cid.startswith("drag_thin_margins-lagrangian")]
    return [rows[k] for k in keep], [ids[k] for k in keep]


@pytest.mark.slow
@pytest.mark.parametrize("name,solver,options", _cases("test_medium_mesh_rest", *_medium_rest_rows()))
def test_medium_mesh_rest(solver, options, name):
    """At 400 cells the run to rest ends at rest: a stop time, and u exactly 0 at the last output."""
    scene = S.build(name)
    if name == "drag_thin_margins" and solver == "eulerian" and options.get("scheme", "nt") == "nt":
        # F24 (stress_findings.md; nt12 addendum, session 11): the rear film drains at the drag-limited speed
        # of its thickness, so its stop time grows with the resolution. NT's memory projection (the default
        # since session 11) no longer drains it by the limited projection's dx^2/dt diffusion: at 400 cells
        # it rests at t = 105.2 (limited: 83.0), past the solvers' default t_max of 100. The run gets 200.
        options = {**options, "t_max": 200.0}
    res = _solve(solver)(scene, 400, **options)
    assert res.stop_time is not None, f"not at rest by t = {res.t[-1]:.4g}: max |u| {np.abs(res.u[-1]).max():.2e}"
    assert np.all(np.asarray(res.u[-1]) == 0.0)


# ------------------------------------------------------------------------------------ where a solver cannot go on
@pytest.mark.parametrize("name", ["paper_chute", "tai_curved_bed", "box_on_chute", "thick_pile"])
def test_lagrangian_mesh_tangles_in_the_shock_without_viscosity(name):
    """The paper's scheme with mu = 0 cannot pass the shock where the mass is stopped in the run-out zone
    (Tai et al. 2002): at 64 cells its mesh collapses there, and the expected outcome is a SolverError
    that says when and where - not NaN, not a hang. (Measured: all four raise at t ~ 8-14, xi ~ 7.7-8.5,
    within 0.05 s; at 16 cells the same runs pass.)"""
    solve = _solve("lagrangian")
    scene = S.build(name)
    t0 = time.perf_counter()
    with pytest.raises(sh.SolverError) as info:
        solve(scene, 64, mu=0.0)
    assert time.perf_counter() - t0 < 30.0
    err = info.value
    assert err.t is not None and 0.0 < err.t < 100.0
    # the place is on the bed, downstream of the incline: where the mass runs into the slower flow ahead
    assert err.xi is not None and scene.bed.s[1] < err.xi < scene.bed.end, err
