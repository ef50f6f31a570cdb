"""Scene fuzzing (issue 7): random valid scenes at coarse resolution through both solvers.

Hypothesis draws a bed (plane, chute, arc or profile, with its angles and lengths), a material with
delta <= phi, eps, a release (cap, box or profile; size and place), the effects (curvature, earth
pressure mode, drag, variable friction) and a coarse mesh. Every run must end either with the
invariants of invariants.py (finite, h >= 0, mass conserved counting what left the bed, the energy
tolerance where K is constant, no grid-scale oscillation (OSC_*), u exactly 0 from the stop time on) or with a
``SolverError`` that says when; never NaN, never more than a bounded number of steps, never a hang.

The examples are derandomized (the same in every CI run) and bounded (``MAX_EXAMPLES`` per solver,
about a minute in all); failures found while writing the suite are kept as explicit ``@example``
cases. Each example prints one line (pytest ``-s``). Longer, seeded campaigns, whose finds become
``REGRESSIONS``: ``python -m tests.stress.campaign <config> --examples N --seed S``; every regression scene
at each resolution of the fuzz's range: ``python -m tests.stress.sweep <config>``.
"""

from __future__ import annotations

import contextlib
import importlib
import io
import math
import time

import numpy as np
import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

import savage_hutter as sh
from savage_hutter.diagnostics import energy_form
from savage_hutter.energy import energy_budget

from . import invariants as inv
from . import scenes as S

pytestmark = pytest.mark.stress

#: Examples per configuration (bounded so the fuzz tests stay within about a minute in CI).
MAX_EXAMPLES = 20
#: Coarsest mesh fuzzed. The energy tolerance ENERGY_C / cells is calibrated from 16 cells (the coarse
#: hard scenes); at 8 cells the Eulerian NT scheme's rise on a frictionless chute reached 2.6 % (> 2.5 %)
#: while converging at second order (1.0e-2, 1.1e-3, 7.0e-5 at 8, 32, 128 cells; stress_findings.md
#: F15). 8-cell meshes are run by test_stress (pluss87 at 8 cells) and by the regression cases here.
MIN_CELLS = 16
#: Every fuzz run is cut at this dimensionless time (a plane steeper than delta never stops).
T_FUZZ = 12.0
#: Energy tolerance constant, as in test_stress: a rise of at most ENERGY_C / cells of what is released.
ENERGY_C = 0.2
#: The oscillation invariant (invariants.check_oscillation) at each output time, over the cells wetter
#: than OSC_REL of the peak: the second difference of h alternates in sign (+ - + ...) over at most
#: OSC_ALTERNATION consecutive cells (a grid-scale mode has a wavelength of 2 cells), and changes sign at
#: most max(OSC_CHANGES, OSC_PER_WET * wet cells) times (structure resolved with 16 or more cells per
#: wavelength on average may have as many inflections as its length allows). Measured on 800 random
#: examples per scheme (stress_findings.md F28 addendum): NT never alternated over more than 5 cells,
#: while the grid-scale staircase of F33 (KT) alternates over 9-11; the humps of F28 (NT, a pressureless
#: film with drag: the model's clustering, with a physical spacing) alternate over 3-4 cells and have
#: 19 sign changes among 184 wet cells at 16 cells. Until session 7 the fuzz bounded the sign changes
#: by 16 alone, which F28's resolved humps exceed and grid-scale modes of up to 16 cells pass.
OSC_ALTERNATION = 5
OSC_CHANGES = 16
OSC_PER_WET = 1.0 / 8.0
OSC_REL = 1e-2
#: Steps no run may exceed: the step limit a solver enforces must be below this.
MAX_STEPS = 5_000_000
#: Wall seconds one coarse run may take (a hang would exceed it by far).
MAX_SECONDS = 60.0


def _angles(draw):
    phi = draw(st.floats(15.0, 40.0))
    delta = draw(st.floats(0.0, 1.0)) * phi
    return round(delta, 3), round(phi, 3)


@st.composite
def scenes(draw):
    """A valid scene dict: bed, material (delta <= phi), eps, release, effects."""
    kind = draw(st.sampled_from(["plane", "chute", "arc", "profile"]))
    if kind == "plane":
        bed = {"type": "plane", "slope_deg": draw(st.floats(5.0, 60.0)), "length": draw(st.floats(6.0, 14.0))}
        end = bed["length"]
    elif kind == "chute":
        bed = {"type": "chute", "slope_deg": draw(st.floats(20.0, 60.0)), "inclined_length": draw(st.floats(2.5, 6.0)),
               "radius": draw(st.floats(0.5, 3.0)), "runout_length": draw(st.floats(4.0, 12.0))}
        end = bed["inclined_length"]
    elif kind == "arc":
        bed = {"type": "arc", "slope_deg": draw(st.floats(20.0, 50.0)), "a": draw(st.floats(0.0, 0.15)),
               "length": draw(st.floats(8.0, 14.0))}
        end = bed["length"]
    else:
        s1 = draw(st.floats(2.5, 6.0))
        s2 = s1 + draw(st.floats(0.5, 4.0))
        s3 = s2 + draw(st.floats(3.0, 8.0))
        z0 = draw(st.floats(20.0, 50.0))
        z2 = draw(st.floats(-25.0, 10.0))
        bed = {"type": "profile", "s": [0.0, s1, s2, s3], "zeta_deg": [z0, z0, z2, z2]}
        end = s1
    delta, phi = _angles(draw)
    eps = draw(st.sampled_from([0.01, 0.05, 0.1, 0.3, 0.5, 1.0]))
    shape = draw(st.sampled_from(["cap", "box", "profile"]))
    length = draw(st.floats(0.5, 2.0))
    height = draw(st.floats(0.3, 1.0))
    rear = draw(st.floats(0.0, 1.0)) * max(0.0, min(1.5, end - length - 0.1))
    if shape == "profile":
        top = draw(st.floats(0.05, 0.45))
        release = {"shape": "profile", "s": [rear, rear + top * length, rear + (1 - top) * length, rear + length],
                   "h": [0.0, height, height * draw(st.floats(0.2, 1.0)), 0.0]}
    else:
        release = {"shape": shape, "rear": rear, "length": length, "height": height}
    effects = {"curvature": draw(st.booleans()),
               "earth_pressure": draw(st.sampled_from(["active-passive", "active-passive", "isotropic", "off"])),
               "drag": draw(st.sampled_from([0.0, 0.0, 0.0, 0.002, 0.01]))}
    if draw(st.integers(0, 3)) == 0:
        df = draw(st.floats(0.0, 1.0)) * phi
        dr = draw(st.floats(0.0, 1.0)) * phi
        effects["variable_friction"] = {"front_deg": round(df, 3), "rear_deg": round(dr, 3)}
    return {"name": f"fuzz-{kind}-{shape}", "units": "dimensionless", "scales": {"eps": eps}, "bed": bed,
            "material": {"bed_friction_deg": delta, "internal_friction_deg": phi}, "release": release,
            "effects": effects}


def _solve(name):
    # both solvers have landed: a package without solve() is a broken install, not a skip
    return importlib.import_module(name).solve


#: the (solver, options) whose kernels this process has compiled (warm_up)
_WARM: set = set()


def warm_up(solver: str, options: dict | None = None) -> None:
    """Compile a configuration's kernels once per process, untimed: fuzz_one bounds each run's wall time
    (MAX_SECONDS), and numba's first compile in a fresh environment, on a loaded machine, can exceed it
    (session 13: 147 s and 168 s for 16-cell NT runs, with four jobs on the two cores). The run is the first
    regression scene at 8 cells to t = 1."""
    options = dict(options or {})
    key = (solver, repr(sorted(options.items())))
    if key in _WARM:
        return
    data, _ = next(iter(REGRESSIONS.values()))
    with contextlib.suppress(sh.SolverError), contextlib.redirect_stdout(io.StringIO()):
        _solve(solver)(sh.scene_from_dict(data, source="<warm-up>"), 8, t_end=1.0, **options)
    _WARM.add(key)


def fuzz_one(solver: str, data: dict, cells: int, options: dict | None = None, energy: bool = True) -> str:
    """Run one fuzz scene; returns "ok", "rest" or "error: ..." (a SolverError), raises when an
    invariant fails. ``energy=False`` reports the energy rise instead of asserting it. The configuration's
    kernels are compiled first (:func:`warm_up`), so the wall-time bound times the run alone."""
    scene = sh.scene_from_dict(data, source="<fuzz>")
    solve = _solve(solver)
    options = dict(options or {})
    warm_up(solver, options)
    t0 = time.perf_counter()
    try:
        res = solve(scene, cells, t_end=T_FUZZ, **options)
    except sh.SolverError as exc:
        wall = time.perf_counter() - t0
        assert wall < MAX_SECONDS, f"{wall:.1f} s before the SolverError"
        assert exc.t is None or (math.isfinite(exc.t) and 0.0 <= exc.t <= T_FUZZ * (1 + 1e-9)), exc.t
        assert exc.xi is None or math.isfinite(exc.xi), exc.xi
        print(f"\n[fuzz] {solver} {cells} {data['name']}: SolverError {exc} ({wall:.2f} s); scene {data!r}")
        return f"error: {exc}"
    wall = time.perf_counter() - t0
    label = f"{data['name']} {solver} {options or ''} {cells} cells"
    assert wall < MAX_SECONDS, f"{label}: {wall:.1f} s"
    inv.check_finite(res, label)
    inv.check_nonnegative(res, label)
    inv.check_mass(res, scene, label)
    steps = (res.info or {}).get("steps")
    assert steps is None or steps <= MAX_STEPS, f"{label}: {steps} steps"
    assert abs(res.t[-1] - T_FUZZ) <= 1e-9 * T_FUZZ, f"{label}: the run ended at {res.t[-1]!r}, not at t_end"
    form = energy_form(res)
    if inv.constant_k(scene) and energy:
        inv.check_energy(res, scene, ENERGY_C / cells, label, form)
    elif inv.constant_k(scene):
        rise, scale, _ = inv.energy_rise(res, scene, form)
        print(f"\n[fuzz] {label}: energy rise {rise / scale if scale else rise:.2e} (reported, not asserted)")
    inv.check_oscillation(res, OSC_CHANGES, label, max_alternation=OSC_ALTERNATION, rel=OSC_REL,
                          per_wet=OSC_PER_WET)
    if (scene.release.shape != "box" and "variable_friction" not in data["effects"]
            and S.static_margin(scene, pressure=(0.0, 1.0)) > 1e-3):
        # static friction holds every point of a continuous release (for K_act and K_pass; a box's edges
        # are jumps, never held), with its pressure gradient and without it: nothing may move. (Session 9:
        # with the gradient only, a pile that its pressure holds at the rear was asserted held; a mesh cell
        # that straddles the margin sees part of that gradient, and arc-near-threshold-cap moved in all four
        # configurations at 12 / 18 cells. The Lagrangian forms converge to rest there: h changes by 3.8e-3 /
        # 1.3e-3 / 6.9e-4 / 2.8e-4 / 0 at 12 / 16 / 18 / 20 / 24 cells, the energy never rises.)
        assert np.all(np.asarray(res.u) == 0.0), f"{label}: a pile held by static friction moved"
        assert np.array_equal(np.asarray(res.h)[-1], np.asarray(res.h)[0]), f"{label}: a held pile changed shape"
    status = "ok"
    if res.stop_time is not None:
        after = np.nonzero(np.asarray(res.t) >= res.stop_time)[0]
        for k in after:
            assert np.all(np.asarray(res.u[k]) == 0.0), f"{label}: u != 0 at t = {res.t[k]:.4g} after the stop time"
            assert np.array_equal(res.h[k], res.h[after[0]]), f"{label}: h changes after the stop time"
        status = "rest"
    print(f"\n[fuzz] {solver} {cells} {data['name']}: {status}, steps {steps}, {wall:.2f} s")
    return status


FUZZ_SETTINGS = settings(max_examples=MAX_EXAMPLES, deadline=None, derandomize=True, database=None,
                         suppress_health_check=[HealthCheck.too_slow], print_blob=True)


def _plane(slope, vf_front, vf_rear, rear):
    return {"name": "fuzz-plane-cap", "units": "dimensionless", "scales": {"eps": 0.01},
            "bed": {"type": "plane", "slope_deg": slope, "length": 6.0},
            "material": {"bed_friction_deg": 0.0, "internal_friction_deg": 15.0},
            "release": {"shape": "cap", "rear": rear, "length": 1.0, "height": 1.0},
            "effects": {"curvature": False, "earth_pressure": "active-passive", "drag": 0.0,
                        "variable_friction": {"front_deg": vf_front, "rear_deg": vf_rear}}}


def _held_short_cap():
    d = _plane(5.0, 0.0, 0.0, 0.43359375)
    d["material"] = {"bed_friction_deg": 15.0, "internal_friction_deg": 15.0}
    d["release"]["length"] = 0.5
    del d["effects"]["variable_friction"]
    return d


#: Failures found by this fuzzer, kept as regression cases (stress_findings.md F10, F13):
#: all mass leaves a short frictionless plane (front/rear became NaN), a pile held at once (the
#: Eulerian run ended at t = 0.12 instead of t_end), and a short cap held by static friction everywhere
#: (margin +0.089) whose rear the Eulerian scheme spread upslope, raising the energy by 8e-6; and (F19,
#: fixed in both solvers) a box on a gentle plane with delta = phi whose front slumped while the energy rose;
#: (F20) a valley whose counter-slope ends the bed: the Eulerian outflow ghosts fed the flow sliding back;
#: (F21) a pressureless box on a frictionless arc whose KT energy rose by an upslope jet;
#: (F22) a pressureless cap whose draining rear cells kept the momentum of their start volume (NT);
#: (F23, open) a cap against the wall on the static threshold whose Eulerian energy rises, nothing released.
def _frictionless_chute():
    return {"name": "fuzz-chute-cap", "units": "dimensionless", "scales": {"eps": 0.01},
            "bed": {"type": "chute", "slope_deg": 20.0, "inclined_length": 3.0, "radius": 1.0,
                    "runout_length": 4.0},
            "material": {"bed_friction_deg": 0.0, "internal_friction_deg": 15.0},
            "release": {"shape": "cap", "rear": 1.5, "length": 1.0, "height": 1.0},
            "effects": {"curvature": False, "earth_pressure": "isotropic", "drag": 0.0}}


def _profile_plane():
    d = _plane(5.0, 15.0, 0.0, 0.0)
    d["name"] = "fuzz-plane-profile"
    d["release"] = {"shape": "profile", "s": [0.0, 0.43632947121215004, 0.95992483666673, 1.39625430787888],
                    "h": [0.0, 1.0, 0.5, 0.0]}
    return d


def _box_slump():
    """A box on a 5 deg plane with delta = phi = 15 deg (K constant): its front slumps and stops (F19)."""
    return {"name": "fuzz-plane-box", "units": "dimensionless", "scales": {"eps": 0.05},
            "bed": {"type": "plane", "slope_deg": 5.0, "length": 6.0},
            "material": {"bed_friction_deg": 15.0, "internal_friction_deg": 15.0},
            "release": {"shape": "box", "rear": 1.5, "length": 2.0, "height": 1.0},
            "effects": {"curvature": False, "earth_pressure": "active-passive", "drag": 0.0}}


def _valley_outlet():
    """A frictionless cap slides into a valley and over the top of the counter-slope, where the bed ends;
    part of it leaves, the rest slides back (F20: the outflow ghosts fed the reversed flow)."""
    return {"name": "fuzz-profile-cap", "units": "dimensionless", "scales": {"eps": 0.01},
            "bed": {"type": "profile", "s": [0.0, 4.0, 5.0, 8.0], "zeta_deg": [20.0, 20.0, -13.0, -13.0]},
            "material": {"bed_friction_deg": 0.0, "internal_friction_deg": 15.0},
            "release": {"shape": "cap", "rear": 1.5, "length": 1.0, "height": 1.0},
            "effects": {"curvature": False, "earth_pressure": "isotropic", "drag": 0.0}}


def _pressureless_plane_cap():
    """Earth pressure off, frictionless 6 deg plane: a cap's rear cells drain while gravity drives them
    (F22: an NT output state held a film of h 1e-8 at u = 9580)."""
    return {"name": "fuzz-plane-cap", "units": "dimensionless", "scales": {"eps": 0.01},
            "bed": {"type": "plane", "slope_deg": 6.0, "length": 6.0},
            "material": {"bed_friction_deg": 0.0, "internal_friction_deg": 15.0},
            "release": {"shape": "cap", "rear": 0.75, "length": 0.9388069451215363, "height": 1.0},
            "effects": {"curvature": False, "earth_pressure": "off", "drag": 0.0}}


def _pressureless_arc_box():
    """A box on a frictionless arc bed (downhill everywhere), earth pressure off: KT's second stage ran at a
    CFL number of 4.9 on a rear margin cell its first stage had nearly emptied, an upslope jet (u = -1.3)
    raised the energy by 1.29e-2 of the energy in motion at 16 cells (> 0.2/16; F21, fixed by the
    stage-2 CFL check with step rejection in eulerian._kernels._kt_pair)."""
    return {"name": "fuzz-arc-box", "units": "dimensionless", "scales": {"eps": 0.01},
            "bed": {"type": "arc", "slope_deg": 33.75, "a": 0.09375, "length": 8.0},
            "material": {"bed_friction_deg": 0.0, "internal_friction_deg": 15.0},
            "release": {"shape": "box", "rear": 0.978515625, "length": 1.646484375, "height": 1.0},
            "effects": {"curvature": False, "earth_pressure": "off", "drag": 0.0}}


def _wall_threshold_cap():
    """A cap against the wall (rear 0) on a 9 deg plane, isotropic pressure, variable friction (Eq. 20)
    from 7.875 deg at its rear to 10.5 deg at its front: the rear cells are near the static threshold and
    the pile barely moves (F23: the Eulerian energy rises with nothing released)."""
    return {"name": "fuzz-plane-cap", "units": "dimensionless", "scales": {"eps": 0.01},
            "bed": {"type": "plane", "slope_deg": 9.0, "length": 6.0},
            "material": {"bed_friction_deg": 0.0, "internal_friction_deg": 21.0},
            "release": {"shape": "cap", "rear": 0.0, "length": 1.0, "height": 0.5},
            "effects": {"curvature": False, "earth_pressure": "isotropic", "drag": 0.0,
                        "variable_friction": {"front_deg": 10.5, "rear_deg": 7.875}}}


def _pressureless_valley(shape, eps, s, zeta, rear, effects):
    """A release on a valley profile (20 deg down, then up a counter-slope), no earth pressure, no bed
    friction (F25/F26, found by the wide campaigns of session 5)."""
    return {"name": f"fuzz-profile-{shape}", "units": "dimensionless", "scales": {"eps": eps},
            "bed": {"type": "profile", "s": s, "zeta_deg": zeta},
            "material": {"bed_friction_deg": 0.0, "internal_friction_deg": 15.0},
            "release": {"shape": shape, "rear": rear, "length": 1.0, "height": 1.0},
            "effects": {"curvature": False, "earth_pressure": "off", **effects}}


def _chute(slope, inclined, radius):
    return {"type": "chute", "slope_deg": slope, "inclined_length": inclined, "radius": radius,
            "runout_length": 4.0}


def _plane_bed(slope):
    return {"type": "plane", "slope_deg": slope, "length": 6.0}


def _arc(slope):
    return {"type": "arc", "slope_deg": slope, "a": 0.125, "length": 8.0}


def _case(bed, delta, phi, release, pressure, eps=0.01, curvature=False, drag=0.0, **effects):
    """A regression scene in the fuzzer's own form (its name from the bed and the release shape):
    release = (shape, rear, length, height); the effects beyond pressure, curvature and drag by keyword."""
    shape, rear, length, height = release
    return {"name": f"fuzz-{bed['type']}-{shape}", "units": "dimensionless", "scales": {"eps": eps},
            "bed": bed, "material": {"bed_friction_deg": delta, "internal_friction_deg": phi},
            "release": {"shape": shape, "rear": rear, "length": length, "height": height},
            "effects": {"curvature": curvature, "earth_pressure": pressure, "drag": drag, **effects}}


REGRESSIONS = {"all-mass-leaves": (_plane(6.0, 0.0, 0.0, 1.5), 8),
               "held-at-once": (_plane(5.0, 15.0, 15.0, 0.0), 8),
               "held-short-cap": (_held_short_cap(), 8),
               "frictionless-chute": (_frictionless_chute(), 16),
               "profile-negative-h": (_profile_plane(), 21),
               "box-slump": (_box_slump(), 18),
               "valley-outlet": (_valley_outlet(), 16),
               "pressureless-plane-cap": (_pressureless_plane_cap(), 20),
               "pressureless-arc-box": (_pressureless_arc_box(), 16),
               "wall-threshold-cap": (_wall_threshold_cap(), 16),
               "pressureless-valley-box": (_pressureless_valley(
                   "box", 0.05, [0.0, 3.0, 5.0, 8.0], [20.0, 20.0, -5.0, -5.0], 0.0,
                   {"drag": 0.002, "variable_friction": {"front_deg": 3.75, "rear_deg": 0.0}}), 16),
               "pressureless-valley-cap": (_pressureless_valley(
                   "cap", 0.01, [0.0, 3.0, 4.0, 8.0], [20.0, 20.0, -6.0, -6.0], 1.5, {"drag": 0.0}), 16),
               "pressureless-arc-box-long": (_case(
                   {"type": "arc", "slope_deg": 38.0, "a": 0.146484375, "length": 12.0}, 0.0, 15.0,
                   ("box", 1.5, 2.0, 0.75), "off"), 17),
               "pressureless-drag-chute": (_case(
                   _chute(41.0, 6.0, 3.0), 0.0, 15.0, ("cap", 1.5, 0.5, 1.0), "off", drag=0.002), 16),
               "wall-frictionless-rear-cap": (_case(
                   {"type": "plane", "slope_deg": 5.0, "length": 6.0}, 0.0, 15.0, ("cap", 0.0, 1.0, 1.0),
                   "isotropic", variable_friction={"front_deg": 15.0, "rear_deg": 0.0}), 16),
               "film-speed-chute": (_case(
                   _chute(23.5, 4.0, 1.5), 18.713, 32.812, ("cap", 1.125, 0.5445145311765328, 0.625), "off",
                   curvature=True), 20),
               "arc-pressureless-rear-unheld": (_case(
                   _arc(35.0), 27.0, 27.0, ("cap", 1.5, 1.0, 1.0), "off"), 24),
               "arc-threshold-cap": (_case(
                   _arc(27.0), 21.0, 21.0, ("cap", 1.5, 1.0, 0.3125), "active-passive"), 16),
               "chute-threshold-box": (_case(
                   _chute(20.0, 3.0, 1.0), 26.0, 32.0, ("box", 0.375, 0.5, 0.75), "isotropic"), 18),
               "valley-box-isotropic": (_case(
                   {"type": "profile", "s": [0.0, 3.0, 4.0, 7.0], "zeta_deg": [20.0, 20.0, -1.0, -1.0]},
                   0.0, 15.0, ("box", 0.9, 2.0, 1.0), "isotropic", eps=0.05), 16),
               "arc-threshold-cap-rear": (_case(
                   _arc(23.0), 20.0, 20.0, ("cap", 0.5625, 1.0, 0.5), "active-passive"), 16),
               "held-deposit-staircase": (_case(
                   _chute(21.0, 2.5, 1.0), 19.25, 22.0, ("box", 0.0, 0.5, 0.75), "isotropic", eps=0.5,
                   curvature=True, drag=0.01), 17),
               "arc-box-rear-staircase": (_case(
                   _arc(38.0), 17.5, 35.0, ("box", 1.5, 0.5, 0.5), "active-passive", eps=1.0), 16),
               "plane-box-rear-staircase": (_case(
                   _plane_bed(6.0), 4.0, 16.0, ("box", 1.5, 0.75, 0.5), "active-passive", eps=0.3), 16),
               "chute-box-rear-wiggle": (_case(
                   _chute(51.0, 3.0, 2.0), 0.0, 17.0, ("box", 0.0, 1.0, 0.3125), "active-passive", eps=0.3,
                   curvature=True, drag=0.01, variable_friction={"front_deg": 17.0, "rear_deg": 0.0}), 16),
               "chute-box-front-wiggle": (_case(
                   _chute(20.0, 5.0, 3.0), 0.0, 15.0, ("box", 0.0, 1.5, 1.0), "active-passive", drag=0.01,
                   variable_friction={"front_deg": 0.0, "rear_deg": 15.0}), 16),
               "profile-box-isotropic-wiggle": (_case(
                   {"type": "profile", "s": [0.0, 5.44921875, 5.94921875, 8.94921875],
                    "zeta_deg": [34.40625, 34.40625, 0.0, 0.0]}, 10.391, 20.0, ("box", 0.0, 1.375, 0.578125),
                   "isotropic", eps=0.3, curvature=True), 16),
               "chute-cap-rear-bore": (_case(
                   _chute(20.0, 3.0, 1.0), 0.0, 15.0, ("cap", 0.0, 1.0, 1.0), "active-passive", eps=1.0,
                   variable_friction={"front_deg": 15.0, "rear_deg": 0.0}), 16),
               "chute-cap-rear-bore-20": (_case(
                   _chute(20.0, 3.0, 1.0), 0.0, 15.0, ("cap", 0.0, 1.0, 1.0), "active-passive", eps=1.0,
                   variable_friction={"front_deg": 15.0, "rear_deg": 0.0}), 20),
               "profile-cap-rear-bore": (_case(
                   {"type": "profile", "s": [0.0, 3.0, 4.0, 7.0], "zeta_deg": [20.0, 20.0, 0.0, 0.0]}, 11.25, 15.0,
                   ("cap", 1.5, 1.0, 1.0), "active-passive", eps=0.3), 16),
               "plane-cap-spread-wiggle": (_case(
                   _plane_bed(5.0), 0.0, 15.0, ("cap", 0.0, 1.5, 0.5), "active-passive", eps=1.0,
                   variable_friction={"front_deg": 0.0, "rear_deg": 7.5}), 16),
               # session 9: lag9's variant with a constant friction of 3.75 deg
               # (test_dual_friction_releases_the_stagnation_point)
               "plane-cap-spread-375": (_case(
                   _plane_bed(5.0), 3.75, 15.0, ("cap", 0.0, 1.5, 0.5), "active-passive", eps=1.0), 16),
               # session 9: a lagrangian-dissipative campaign (seed 901, after 653 examples) on main 4a64026;
               # this and the next fixed in session 10 (lag10, F35: k_form="dual_update", the dissipative default)
               "arc-cap-rest-wiggle": (_case(
                   {"type": "arc", "slope_deg": 26.0, "a": 0.125, "length": 8.0}, 14.5, 29.0,
                   ("cap", 0.0, 1.5, 1.0), "active-passive", eps=0.3), 17),
               # session 9: a lagrangian-dissipative campaign (seed 905, after 275 examples) on main 4a64026
               "arc-cap-valley-wiggle": (_case(
                   {"type": "arc", "slope_deg": 38.0, "a": 0.140625, "length": 10.0}, 10.0, 20.0,
                   ("cap", 0.0, 2.0, 1.0), "active-passive", eps=0.3, drag=0.002), 16),
               "arc-near-threshold-cap": (_case(
                   {"type": "arc", "slope_deg": 38.0, "a": 0.109375, "length": 8.0}, 30.938, 33.0,
                   ("cap", 1.3125, 1.0, 1.0), "isotropic"), 18),
               "chute-cap-runout-wiggle": (_case(
                   _chute(20.0, 3.0, 1.0), 7.5, 15.0, ("cap", 0.9, 2.0, 1.0), "active-passive", eps=0.3), 16),
               "plane-box-drag-head": (_case(
                   _plane_bed(28.0), 0.0, 15.0, ("box", 0.0, 2.0, 1.0), "active-passive", drag=0.01,
                   variable_friction={"front_deg": 0.0, "rear_deg": 0.0}), 16),
               "profile-box-rear-hump": (_case(
                   {"type": "profile", "s": [0.0, 3.0, 4.0, 7.0], "zeta_deg": [20.0, 20.0, 0.0, 0.0]}, 17.75, 35.5,
                   ("box", 0.65625, 1.0, 0.75), "isotropic", eps=0.3), 16),
               "chute-cap-front-staircase": (_case(
                   {"type": "chute", "slope_deg": 56.3125, "inclined_length": 2.75, "radius": 0.5,
                    "runout_length": 7.0}, 10.329, 20.0, ("cap", 0.0, 1.5, 1.0), "isotropic", eps=0.05,
                   drag=0.002), 16),
               "chute-box-deposit-alternation": (_case(
                   _chute(56.0, 3.0, 1.0), 18.0, 36.0, ("box", 0.0, 1.0, 1.0), "isotropic", eps=0.05,
                   curvature=True), 16),
               # F29 addendum (session 6, branch f29): the wall rules in NT's projection let this rear leave the
               # wall, and NT then roughened the pile on the counter-slope (17 sign changes at 16 cells, main <= 3;
               # 15 with the F31 slopes, session 8); NT does not take them (wall8), KT does: a guard
               "wall-rules-valley-profile": ({
                   "name": "fuzz-profile-profile", "units": "dimensionless", "scales": {"eps": 0.01},
                   "bed": {"type": "profile", "s": [0.0, 4.0, 5.0, 9.0], "zeta_deg": [28.0, 28.0, -16.0, -16.0]},
                   "material": {"bed_friction_deg": 0.0, "internal_friction_deg": 15.0},
                   "release": {"shape": "profile", "s": [0.0, 0.25, 0.75, 1.0], "h": [0.0, 1.0, 1.0, 0.0]},
                   "effects": {"curvature": True, "earth_pressure": "active-passive", "drag": 0.0,
                               "variable_friction": {"front_deg": 0.0, "rear_deg": 15.0}}}, 16),
               # wall8 (session 8): an output inside the step from the state the march then found at rest; the
               # next call classified that state again, differently (the frozen cells' rested flags), and
               # stopped there: the output after the stop time showed motion (KT 20 cells: stop 9.1995, u =
               # -6e-4 at t = 9.24); the march now takes the step it decided (advance, ST_KEEP): stop 9.2706
               "wall-profile-cap-output-stop": (_case(
                   {"type": "profile", "s": [0.0, 5.0, 9.0, 12.0], "zeta_deg": [45.0, 45.0, -16.0, -16.0]},
                   15.016, 31.0, ("cap", 0.0, 0.5, 0.375), "active-passive", eps=0.3, curvature=True), 20),
               # wall8 (session 8): the march reached t = 9.47999998, 2.2e-8 before an output (KT 16 cells); the
               # output's copy of the step was given dt = 2.2e-8 < A_COLLAPSE cfl dx, which _kt_pair took for a
               # collapse and returned after the first stage, and the copy combined it with a stale second stage:
               # mass + mass_out off by 4.1e-4 at that output only. A dt the caller gives is now run in full
               "wall-profile-cap-short-output": (_case(
                   {"type": "profile", "s": [0.0, 4.961243755299613, 5.461243755299613, 10.586243755299613],
                    "zeta_deg": [44.75789789903384, 44.75789789903384, 0.0, 0.0]}, 6.082, 24.328,
                   ("cap", 0.0, 1.638671875, 0.75), "off", eps=0.3, curvature=True, drag=0.002), 16),
               # wall8 (session 8, NT campaign seed 96, the same on main): F29's cap without earth pressure and
               # with 3.75 deg of rear friction
               "wall-pressureless-rear-cap": (_case(
                   {"type": "plane", "slope_deg": 5.0, "length": 6.0}, 0.0, 15.0, ("cap", 0.0, 1.0, 1.0), "off",
                   variable_friction={"front_deg": 15.0, "rear_deg": 3.75}), 16),
               # session 10: a lagrangian-dissipative campaign (fuzzwide seed 1001, 300 examples asked) on lag10;
               # older than k_form="dual_update" (lag10, /work/notes/lag10.md; F36)
               "plane-cap-held-between-movers": (_case(
                   _plane_bed(6.0), 0.0, 15.0, ("cap", 0.0, 2.0, 1.0), "active-passive", eps=1.0,
                   variable_friction={"front_deg": 11.25, "rear_deg": 0.0}), 16),
               # session 10: a lagrangian-dissipative campaign (fuzzwide seed 1002, after 460 runs) on lag10 (F36)
               "plane-cap-rear-rest-chain": (_case(
                   _plane_bed(11.0), 11.25, 15.0, ("cap", 0.0, 1.0, 1.0), "active-passive", eps=1.0), 16),
               # session 11 (lag12): `python -m tests.stress.campaign lagrangian-dissipative --examples 2000 --seed
               # 1202` (after 1294 runs) on lag12 with friction_form="partly_held"; it fails with "dual" (the default) too
               "chute-box-held-middle-wiggle": (_case(
                   _chute(20.0, 3.0, 1.0), 0.0, 28.5, ("box", 0.0, 2.0, 1.0), "active-passive", eps=0.3,
                   variable_friction={"front_deg": 0.0, "rear_deg": 21.375}), 16),
               # session 10: `python -m tests.stress.campaign lagrangian --examples 1000 --seed 1012` (after 214 runs)
               "chute-cap-delta-phi-wiggle": ({
                   "name": "fuzz-chute-cap", "units": "dimensionless", "scales": {"eps": 0.3},
                   "bed": {"type": "chute", "slope_deg": 20.0, "inclined_length": 3.0, "radius": 1.0,
                           "runout_length": 4.0},
                   "material": {"bed_friction_deg": 15.0, "internal_friction_deg": 15.0},
                   "release": {"shape": "cap", "rear": 0.0, "length": 2.0, "height": 1.0},
                   "effects": {"curvature": False, "earth_pressure": "active-passive", "drag": 0.0}}, 16),
               # session 10: `python -m tests.stress.campaign eulerian --examples 1000 --seed 1013` (after 747 runs)
               "wall-frictionless-rear-profile": ({
                   "name": "fuzz-plane-profile", "units": "dimensionless", "scales": {"eps": 0.01},
                   "bed": {"type": "plane", "slope_deg": 5.0, "length": 6.0},
                   "material": {"bed_friction_deg": 0.0, "internal_friction_deg": 15.0},
                   "release": {"shape": "profile", "s": [0.0, 0.25, 0.75, 1.0], "h": [0.0, 1.0, 1.0, 0.0]},
                   "effects": {"curvature": False, "earth_pressure": "isotropic", "drag": 0.0,
                               "variable_friction": {"front_deg": 15.0, "rear_deg": 0.0}}}, 16),
               # session 11: `python -m tests.stress.campaign eulerian-kt --examples 400 --seed 1211` (after 862 runs)
               # on kt12; KT fails it on main too (at 17-19, 21, 22)
               "profile-box-pressureless-staircase": ({
                   "name": "fuzz-profile-box", "units": "dimensionless", "scales": {"eps": 1.0},
                   "bed": {"type": "profile", "s": [0.0, 3.0, 4.0, 7.0], "zeta_deg": [29.0, 29.0, 2.0, 2.0]},
                   "material": {"bed_friction_deg": 11.25, "internal_friction_deg": 15.0},
                   "release": {"shape": "box", "rear": 0.75, "length": 0.75, "height": 1.0},
                   "effects": {"curvature": False, "earth_pressure": "off", "drag": 0.002}}, 16),
               # session 11 (lead): `python -m tests.stress.campaign lagrangian-dissipative --examples 1500 --seed 1114`
               # (after 987 runs) on main 2187233
               "chute-cap-runout-drag-wiggle": ({
                   "name": "fuzz-chute-cap", "units": "dimensionless", "scales": {"eps": 0.3},
                   "bed": {"type": "chute", "slope_deg": 34.0, "inclined_length": 5.0, "radius": 3.0,
                           "runout_length": 4.0},
                   "material": {"bed_friction_deg": 6.938, "internal_friction_deg": 37.0},
                   "release": {"shape": "cap", "rear": 1.5, "length": 2.0, "height": 1.0},
                   "effects": {"curvature": True, "earth_pressure": "active-passive", "drag": 0.01}}, 17),
               # session 11 (lead): `python -m tests.stress.campaign lagrangian --examples 1500 --seed 1116` (after 191
               # runs) on main
               "plane-arc-cap-stretch-wiggle": ({
                   "name": "fuzz-arc-cap", "units": "dimensionless", "scales": {"eps": 1.0},
                   "bed": {"type": "arc", "slope_deg": 20.0, "a": 0.0, "length": 8.0},
                   "material": {"bed_friction_deg": 0.0, "internal_friction_deg": 15.0},
                   "release": {"shape": "cap", "rear": 0.0, "length": 1.0, "height": 1.0},
                   "effects": {"curvature": False, "earth_pressure": "active-passive", "drag": 0.0,
                               "variable_friction": {"front_deg": 0.0, "rear_deg": 15.0}}}, 17),
               # session 11 (lead): `python -m tests.stress.campaign eulerian-kt --examples 3000 --seed 1115` (after
               # 1402 runs) on main; F29's family (a frictionless rear margin at the wall)
               "wall-frictionless-rear-small-cap": ({
                   "name": "fuzz-plane-cap", "units": "dimensionless", "scales": {"eps": 0.05},
                   "bed": {"type": "plane", "slope_deg": 5.0, "length": 6.0},
                   "material": {"bed_friction_deg": 0.0, "internal_friction_deg": 15.0},
                   "release": {"shape": "cap", "rear": 0.0, "length": 0.75, "height": 0.5},
                   "effects": {"curvature": False, "earth_pressure": "isotropic", "drag": 0.0,
                               "variable_friction": {"front_deg": 15.0, "rear_deg": 0.0}}}, 16),
               # session 12 (lead): `python -m tests.stress.campaign lagrangian-dissipative --seed 1362` (after 337
               # runs) on main: a frictionless cap that runs past the lower end of an arc bed (zeta -27.9 deg there)
               # and back; the bed's drawing (Bed.xy) beyond the end was wrong, so the energy of the mass beyond it
               # rose by 1.4e-2 of the released at every resolution (both Lagrangian forms; fixed in Bed.xy)
               "arc-cap-past-the-end": ({
                   "name": "fuzz-arc-cap", "units": "dimensionless", "scales": {"eps": 0.1},
                   "bed": {"type": "arc", "slope_deg": 30.0, "a": 0.1484375, "length": 13.0},
                   "material": {"bed_friction_deg": 0.0, "internal_friction_deg": 15.0},
                   "release": {"shape": "cap", "rear": 0.0, "length": 1.0, "height": 1.0},
                   "effects": {"curvature": False, "earth_pressure": "isotropic", "drag": 0.0}}, 16),
               # session 12 (lead): `python -m tests.stress.campaign lagrangian --seed 1361` (after 686 runs) on main
               "profile-box-stop-bore": (_case({"type": "profile", "s": [0.0, 3.0, 4.0, 7.0],
                                                "zeta_deg": [20.0, 20.0, 0.0, 0.0]}, 15.0, 15.0,
                                               ("box", 0.0, 1.0, 1.0), "active-passive", eps=0.3), 16),
               # session 12 (lead): `python -m tests.stress.campaign lagrangian-dissipative --seed 1365` (after 1319
               # runs) on main
               "chute-profile-held-rear-bore": ({
                   "name": "fuzz-chute-profile", "units": "dimensionless", "scales": {"eps": 1.0},
                   "bed": {"type": "chute", "slope_deg": 20.0, "inclined_length": 3.0, "radius": 1.0,
                           "runout_length": 4.0},
                   "material": {"bed_friction_deg": 9.5, "internal_friction_deg": 19.0},
                   "release": {"shape": "profile", "s": [0.0, 0.5, 1.5, 2.0], "h": [0.0, 0.875, 0.875, 0.0]},
                   "effects": {"curvature": False, "earth_pressure": "active-passive", "drag": 0.0}}, 17),
               # session 12 (lead): `python -m tests.stress.campaign lagrangian-dissipative --seed 1370` (after 1161
               # runs) on main
               "profile-box-reversal-dual-wiggle": (_case({"type": "profile", "s": [0.0, 3.0, 4.0, 7.0],
                                                           "zeta_deg": [33.0, 33.0, -14.0, -14.0]}, 8.0, 16.0,
                                                          ("box", 0.0, 1.0, 0.5), "active-passive", eps=0.3,
                                                          variable_friction={"front_deg": 4.0, "rear_deg": 0.0}), 16),
               # session 12 (lag13): `python -m tests.stress.campaign lagrangian-dissipative --examples 800 --seed
               # 1340` with shock_viscosity=1.0 (/work/notes/lag13/camp_opt.py); main (c_q 0.5) fails it the same way
               "plane-cap-spread-eps05": ({
                   "name": "fuzz-plane-cap", "units": "dimensionless", "scales": {"eps": 0.5},
                   "bed": {"type": "plane", "slope_deg": 5.0, "length": 6.0},
                   "material": {"bed_friction_deg": 3.75, "internal_friction_deg": 15.0},
                   "release": {"shape": "cap", "rear": 0.0, "length": 2.0, "height": 1.0},
                   "effects": {"curvature": False, "earth_pressure": "active-passive", "drag": 0.0}}, 16),
               # session 12 (lag13): `python -m tests.stress.campaign lagrangian-dissipative --examples 800 --seed
               # 1341` with shock_viscosity=1.0 (after 608 runs); main (c_q 0.5) fails it the same way
               "profile-drag-counter-slope": ({
                   "name": "fuzz-profile-profile", "units": "dimensionless", "scales": {"eps": 0.3},
                   "bed": {"type": "profile", "s": [0.0, 4.0, 8.0, 11.0], "zeta_deg": [34.0, 34.0, -15.0, -15.0]},
                   "material": {"bed_friction_deg": 0.0, "internal_friction_deg": 15.0},
                   "release": {"shape": "profile", "s": [0.0, 0.5, 1.5, 2.0], "h": [0.0, 1.0, 1.0, 0.0]},
                   "effects": {"curvature": False, "earth_pressure": "isotropic", "drag": 0.01,
                               "variable_friction": {"front_deg": 0.0, "rear_deg": 0.0}}}, 16),
               # session 12 (lag13): `python -m tests.stress.campaign lagrangian-dissipative --examples 800 --seed
               # 1342` on main (after 347 runs)
               "arc-box-frictionless-energy": ({
                   "name": "fuzz-arc-box", "units": "dimensionless", "scales": {"eps": 1.0},
                   "bed": {"type": "arc", "slope_deg": 20.0, "a": 0.140625, "length": 12.0},
                   "material": {"bed_friction_deg": 15.0, "internal_friction_deg": 15.0},
                   "release": {"shape": "box", "rear": 0.0, "length": 2.0, "height": 1.0},
                   "effects": {"curvature": False, "earth_pressure": "active-passive", "drag": 0.0,
                               "variable_friction": {"front_deg": 0.0, "rear_deg": 0.0}}}, 16),
               # session 12 (lag13): `python -m tests.stress.campaign lagrangian-dissipative --examples 800 --seed
               # 1343` on lag13 (c_q 1.0, after 393 runs); main (c_q 0.5) fails it the same way at 16 cells
               "plane-box-slump-held-wiggle": ({
                   "name": "fuzz-plane-box", "units": "dimensionless", "scales": {"eps": 0.3},
                   "bed": {"type": "plane", "slope_deg": 17.0, "length": 6.0},
                   "material": {"bed_friction_deg": 18.75, "internal_friction_deg": 25.0},
                   "release": {"shape": "box", "rear": 0.0, "length": 2.0, "height": 1.0},
                   "effects": {"curvature": False, "earth_pressure": "active-passive", "drag": 0.0,
                               "variable_friction": {"front_deg": 25.0, "rear_deg": 18.75}}}, 16),
               # session 12 (lag13): a lagrangian-dissipative campaign (seed 1344, after 628 runs) with
               # friction_form="partly_held" on lag13; the default ("dual") fails it the same way, with c_q 0.5 too
               "profile-box-runout-k-wiggle": ({
                   "name": "fuzz-profile-box", "units": "dimensionless", "scales": {"eps": 0.1},
                   "bed": {"type": "profile", "s": [0.0, 3.0, 6.0, 9.0], "zeta_deg": [21.0, 21.0, 0.0, 0.0]},
                   "material": {"bed_friction_deg": 4.0, "internal_friction_deg": 32.0},
                   "release": {"shape": "box", "rear": 0.0, "length": 2.0, "height": 1.0},
                   "effects": {"curvature": False, "earth_pressure": "active-passive", "drag": 0.0}}, 16),
               # session 12 (lag13): `python -m tests.stress.campaign lagrangian-dissipative --examples 800 --seed
               # 1345` on lag13 (after 172 runs); main's defaults fail it the same way
               "arc-box-drag-head": ({
                   "name": "fuzz-arc-box", "units": "dimensionless", "scales": {"eps": 0.01},
                   "bed": {"type": "arc", "slope_deg": 28.0, "a": 0.0, "length": 8.0},
                   "material": {"bed_friction_deg": 0.0, "internal_friction_deg": 15.0},
                   "release": {"shape": "box", "rear": 0.0, "length": 1.0, "height": 0.375},
                   "effects": {"curvature": False, "earth_pressure": "active-passive", "drag": 0.002}}, 16),
               # session 12 (kt13): `python -m tests.stress.campaign eulerian-kt --examples 1600 --seed 1321` (after
               # 1775 runs) on kt13; KT fails it on main too, with the same figures
               "plane-profile-frictionless-front": ({
                   "name": "fuzz-plane-profile", "units": "dimensionless", "scales": {"eps": 0.01},
                   "bed": {"type": "plane", "slope_deg": 5.0, "length": 6.0},
                   "material": {"bed_friction_deg": 33.0, "internal_friction_deg": 33.0},
                   "release": {"shape": "profile", "s": [0.0, 0.5, 1.5, 2.0], "h": [0.0, 0.5, 0.5, 0.0]},
                   "effects": {"curvature": False, "earth_pressure": "active-passive", "drag": 0.0,
                               "variable_friction": {"front_deg": 0.0, "rear_deg": 33.0}}}, 16),
               # session 13 (kt14): `python -m tests.stress.campaign eulerian-kt --examples 800 --seed 1467` (after 388
               # runs) on branch kt14-wedge; KT fails it on main too, with the same figures
               "profile-cap-pressureless-staircase": ({
                   "name": "fuzz-profile-cap", "units": "dimensionless", "scales": {"eps": 0.5},
                   "bed": {"type": "profile", "s": [0.0, 4.0, 5.0, 9.0], "zeta_deg": [37.0, 37.0, 0.0, 0.0]},
                   "material": {"bed_friction_deg": 11.5, "internal_friction_deg": 23.0},
                   "release": {"shape": "cap", "rear": 0.0, "length": 2.0, "height": 1.0},
                   "effects": {"curvature": False, "earth_pressure": "off", "drag": 0.002}}, 16)}
# session 11 (nt12): the same scene at 20 cells, where NT with the memory projection still fails (it passes at its
# own 16 cells and at 17-19, 23, 24)
REGRESSIONS["wall-frictionless-rear-profile-20"] = (REGRESSIONS["wall-frictionless-rear-profile"][0], 20)
# session 12 (lag13): the run-out drag wiggle at 20 cells, where the dissipative form with c_q = 1.0 still fails (it
# passes at its own 17 cells and at 16, 18, 22-24)
REGRESSIONS["chute-cap-runout-drag-wiggle-20"] = (REGRESSIONS["chute-cap-runout-drag-wiggle"][0], 20)
# session 12 (lag13): the lead's reversal wiggle at 18 cells, where the dissipative form with c_q = 1.0 still fails
REGRESSIONS["profile-box-reversal-dual-wiggle-18"] = (REGRESSIONS["profile-box-reversal-dual-wiggle"][0], 18)
# session 13 (lag14): F36's held-between-movers at 18 cells, the rear rest chain at 17 and the held-rear bore at 18,
# where the dissipative form with friction_form="released" still fails (it passes them at their own 16 / 16 / 17 cells)
REGRESSIONS["plane-cap-held-between-movers-18"] = (REGRESSIONS["plane-cap-held-between-movers"][0], 18)
REGRESSIONS["plane-cap-rear-rest-chain-17"] = (REGRESSIONS["plane-cap-rear-rest-chain"][0], 17)
REGRESSIONS["chute-profile-held-rear-bore-18"] = (REGRESSIONS["chute-profile-held-rear-bore"][0], 18)
# session 13 (lag14): `python -m tests.stress.campaign lagrangian-dissipative --seed 1401`, after 227 runs: a
# frictionless trapezoid with drag on the 29 deg plane (F34's drag-head family); main's "dual" fails it the same way
REGRESSIONS["plane-profile-drag-head"] = ({
    "name": "fuzz-plane-profile", "units": "dimensionless", "scales": {"eps": 0.01},
    "bed": {"type": "plane", "slope_deg": 29.0, "length": 6.0},
    "material": {"bed_friction_deg": 0.0, "internal_friction_deg": 15.0},
    "release": {"shape": "profile", "s": [0.0, 0.0625, 0.9375, 1.0], "h": [0.0, 0.5, 0.5, 0.0]},
    "effects": {"curvature": False, "earth_pressure": "active-passive", "drag": 0.002}}, 16)
# session 13 (lag14): `python -m tests.stress.campaign lagrangian-dissipative --seed 1402`, after 679 runs: a box down
# 26 deg onto a -14 deg counter-slope that climbs and reverses (profile-box-reversal-dual-wiggle's family); main's
# "dual" fails it the same way
REGRESSIONS["profile-box-climb-reversal-wiggle"] = ({
    "name": "fuzz-profile-box", "units": "dimensionless", "scales": {"eps": 0.1},
    "bed": {"type": "profile", "s": [0.0, 3.0, 4.0, 7.0], "zeta_deg": [26.0, 26.0, -14.0, -14.0]},
    "material": {"bed_friction_deg": 2.125, "internal_friction_deg": 17.0},
    "release": {"shape": "box", "rear": 0.0, "length": 1.0, "height": 1.0},
    "effects": {"curvature": False, "earth_pressure": "active-passive", "drag": 0.0}}, 16)

# session 13 (lead): `python -m tests.stress.campaign lagrangian-dissipative --examples 1000 --seed 1512` (after 498
# runs) on main with the released friction; the dual friction (main's default before session 13) fails it too
REGRESSIONS["plane-profile-slow-spread"] = ({
    "name": "fuzz-plane-profile", "units": "dimensionless", "scales": {"eps": 1.0},
    "bed": {"type": "plane", "slope_deg": 5.0, "length": 6.0},
    "material": {"bed_friction_deg": 4.5, "internal_friction_deg": 18.0},
    "release": {"shape": "profile", "s": [0.0, 0.25, 0.75, 1.0], "h": [0.0, 0.5, 0.25, 0.0]},
    "effects": {"curvature": False, "earth_pressure": "isotropic", "drag": 0.002}}, 16)
# session 15 (lagd16): the same at 17 cells, where the dissipative form with the option drag_form="limited" still fails
# (it passes the scene's own 16 cells); main (the centred drag) and the paper form fail it at 17 too, NT and KT pass
REGRESSIONS["plane-profile-slow-spread-17"] = (REGRESSIONS["plane-profile-slow-spread"][0], 17)

# session 14 (lagr15): `python -m tests.stress.campaign lagrangian-dissipative --examples 800 --seed 1642` (after 652
# runs) on lagr15 ("swept"); main ("released") gives the same figures, and the paper form fails it too
REGRESSIONS["plane-box-slump-stop-wiggle"] = ({
    "name": "fuzz-plane-box", "units": "dimensionless", "scales": {"eps": 0.5},
    "bed": {"type": "plane", "slope_deg": 5.0, "length": 6.0},
    "material": {"bed_friction_deg": 15.0, "internal_friction_deg": 30.0},
    "release": {"shape": "box", "rear": 0.0, "length": 2.0, "height": 1.0},
    "effects": {"curvature": False, "earth_pressure": "active-passive", "drag": 0.0}}, 16)
# session 15 (lagd16): `python -m tests.stress.campaign lagrangian-dissipative --examples 800 --seed 1700` (after 715
# runs) on lagd16; no drag, so drag_form plays no part: main fails it the same way (both Lagrangian forms), NT and KT pass
REGRESSIONS["arc-cap-slow-slide-wiggle"] = ({
    "name": "fuzz-arc-cap", "units": "dimensionless", "scales": {"eps": 1.0},
    "bed": {"type": "arc", "slope_deg": 20.0, "a": 0.0, "length": 8.0},
    "material": {"bed_friction_deg": 18.0, "internal_friction_deg": 18.0},
    "release": {"shape": "cap", "rear": 0.0, "length": 2.0, "height": 1.0},
    "effects": {"curvature": False, "earth_pressure": "active-passive", "drag": 0.0}}, 16)
# session 15 (lagd16): `python -m tests.stress.campaign lagrangian-dissipative --examples 800 --seed 1701` (after 577
# runs) on lagd16 with drag_form="limited" the dissipative default: the thin frictionless rear tail slides with drag into
# the deposit, alternation 6 at 18 cells; every configuration's default (the centred drag) passes it (4 at most at 8-48)
REGRESSIONS["chute-cap-drag-tail-18"] = ({
    "name": "fuzz-chute-cap", "units": "dimensionless", "scales": {"eps": 0.3},
    "bed": {"type": "chute", "slope_deg": 25.0, "inclined_length": 6.0, "radius": 2.0, "runout_length": 4.0},
    "material": {"bed_friction_deg": 14.25, "internal_friction_deg": 19.0},
    "release": {"shape": "cap", "rear": 1.5, "length": 1.0, "height": 1.0},
    "effects": {"curvature": False, "earth_pressure": "active-passive", "drag": 0.01,
                "variable_friction": {"front_deg": 14.25, "rear_deg": 0.0}}}, 18)
# session 15 (lagd16): `python -m tests.stress.campaign lagrangian-dissipative --examples 800 --seed 1702` (after 656
# runs) on lagd16 (its defaults are main's, bit for bit): a frictionless-front trapezoid with drag, F34's drag-head family
REGRESSIONS["arc-profile-drag-head"] = ({
    "name": "fuzz-arc-profile", "units": "dimensionless", "scales": {"eps": 0.1},
    "bed": {"type": "arc", "slope_deg": 25.0, "a": 0.0, "length": 8.0},
    "material": {"bed_friction_deg": 0.0, "internal_friction_deg": 16.0},
    "release": {"shape": "profile", "s": [0.0, 0.1875, 1.3125, 1.5], "h": [0.0, 1.0, 1.0, 0.0]},
    "effects": {"curvature": False, "earth_pressure": "active-passive", "drag": 0.002,
                "variable_friction": {"front_deg": 0.0, "rear_deg": 16.0}}}, 16)
# session 15 (lagd16): `python -m tests.stress.campaign lagrangian-dissipative --examples 800 --seed 1703` (after 225
# runs) on lagd16 (main's defaults): plane-box-drag-head's box on a 26 deg plane (an arc with a = 0)
REGRESSIONS["arc-box-drag-head-26"] = ({
    "name": "fuzz-arc-box", "units": "dimensionless", "scales": {"eps": 0.01},
    "bed": {"type": "arc", "slope_deg": 26.0, "a": 0.0, "length": 8.0},
    "material": {"bed_friction_deg": 0.0, "internal_friction_deg": 15.0},
    "release": {"shape": "box", "rear": 0.0, "length": 2.0, "height": 1.0},
    "effects": {"curvature": False, "earth_pressure": "active-passive", "drag": 0.01}}, 16)
# session 15 (lead): `python -m tests.stress.campaign lagrangian-dissipative --examples 800 --seed 1704` (after 207
# runs) on lagd16 (main's defaults): a frictionless trapezoid with its peak near the rear, drag, on an 18 deg plane
REGRESSIONS["plane-profile-drag-head-18-20"] = ({
    "name": "fuzz-plane-profile", "units": "dimensionless", "scales": {"eps": 0.01},
    "bed": {"type": "plane", "slope_deg": 18.0, "length": 6.0},
    "material": {"bed_friction_deg": 0.0, "internal_friction_deg": 15.0},
    "release": {"shape": "profile", "s": [0.0, 0.421875, 0.578125, 1.0], "h": [0.0, 1.0, 0.21875, 0.0]},
    "effects": {"curvature": False, "earth_pressure": "active-passive", "drag": 0.002}}, 20)
# session 15 (lead): `python -m tests.stress.campaign eulerian --examples 800 --seed 1761` (after 668 runs) on main
# 53b85ed: wall-frictionless-rear-cap's family (F29), a longer, thinner cap with drag
REGRESSIONS["wall-frictionless-rear-drag-cap"] = ({
    "name": "fuzz-plane-cap", "units": "dimensionless", "scales": {"eps": 0.01},
    "bed": {"type": "plane", "slope_deg": 5.0, "length": 6.0},
    "material": {"bed_friction_deg": 0.0, "internal_friction_deg": 15.0},
    "release": {"shape": "cap", "rear": 0.0, "length": 2.0, "height": 0.5},
    "effects": {"curvature": False, "earth_pressure": "isotropic", "drag": 0.002,
                "variable_friction": {"front_deg": 15.0, "rear_deg": 0.0}}}, 16)

# session 16 (lagd17): `python -m tests.stress.campaign lagrangian-dissipative --examples 800 --seed 1800` (after 706
# runs) on lagd17; no drag, so drag_form plays no part: main's code gives the same figures (both Lagrangian forms fail)
REGRESSIONS["plane-box-vf-slump-wiggle"] = ({
    "name": "fuzz-plane-box", "units": "dimensionless", "scales": {"eps": 0.3},
    "bed": {"type": "plane", "slope_deg": 5.0, "length": 6.0},
    "material": {"bed_friction_deg": 15.0, "internal_friction_deg": 15.0},
    "release": {"shape": "box", "rear": 0.0, "length": 2.0, "height": 1.0},
    "effects": {"curvature": False, "earth_pressure": "active-passive", "drag": 0.0,
                "variable_friction": {"front_deg": 7.5, "rear_deg": 0.0}}}, 16)

#: Regression cases still failing at the deadline because of an open bug: (solver, case) -> reason.
#: They run as xfail(strict=True) in test_fuzz_regression and are left out of the @examples.
KNOWN_BUGS: dict[tuple[str, str], str] = {
    ("lagrangian-dissipative", "plane-box-vf-slump-wiggle"): (
        "session 16 (lagd17, open, not diagnosed; found by `python -m tests.stress.campaign lagrangian-dissipative "
        "--examples 800 --seed 1800` after 706 runs; no drag, main's code gives the same figures): a box (length 2, "
        "height 1, rear at the wall, eps 0.3, active-passive, delta = phi = 15) on the 5 deg plane with variable "
        "friction 7.5 deg at the front and 0 at the rear: at t = 9.96 the second difference of h alternates over 6 "
        "cells at 16 cells; 4 / 6 / 5 / 6 6 4 4 4 4 4 3 3 / 3 / 3 / 2 / 2 at 8 / 12 / 14 / 16-24 / 28 / 32 / 40 / 48 "
        "cells (failing at 12, 16 and 17; main's code); NT and KT pass at 16. plane-box-slump-stop-wiggle's bed "
        "and box"),
    ("lagrangian", "plane-box-vf-slump-wiggle"): (
        "session 16 (lagd17, open, not diagnosed): the paper form on the same scene: 5 / 7 / 7 / 6 7 6 6 6 6 6 6 5 / 4 "
        "/ 3 / 3 / 2 at 8 / 12 / 14 / 16-24 / 28 / 32 / 40 / 48 cells (main's code)"),
    ("lagrangian-dissipative", "plane-profile-slow-spread"): (
        "session 13 (lead, open, diagnosed in session 14 below; found by `python -m tests.stress.campaign "
        "lagrangian-dissipative --seed 1512` after 498 runs): a profile release (h 0.5 at the rear to 0.25, eps 1, "
        "isotropic, drag 0.002) on a 5 deg plane with delta 4.5 (just below the slope: a slow start): at t = 8.04 the "
        "second difference of h alternates over 6 cells at 16 cells; it fails at 16 and 17 of 16-24; with "
        "friction_form='dual' (the default before session 13) at 16-19 and 22-24; the paper form at 16, 17, 19-24; NT "
        "and KT pass at 16-24. Session 14 (lag15, diagnosed, stress_findings.md F36 session-14 addendum): the "
        "stagnation point becomes a held region in the fine runs (t ~ 2.9, both sides within their static range), but "
        "the dual friction's mean kinetic friction has no stopping rule, so at 16 cells boundary 4 creeps through 0 "
        "where the fine runs hold it; cell 4 keeps a bump, which the released reading then over-drains; a gate to the "
        "node reading there passes it at 16-24 but breaks plane-cap-held-between-movers at 16 (not taken)"),
    ("lagrangian-dissipative", "chute-cap-runout-drag-wiggle-20"): (
        "session 11 (lead, open; at 20 cells since session 12, where c_q = 1.0 still fails: 3 / 4 / 3 / 3 / 3 / 6 / 6 "
        "/ 6 / 2 / 4 / 3 / 3 / 3 at 8 / 12 / 16-24 / 32 / 48 cells, passing at its own 17; found by `python -m "
        "tests.stress.campaign lagrangian-dissipative --seed 1114` after 987 runs): the dissipative Lagrangian form, "
        "a cap of length 2 on the 34 deg chute (radius 3), delta 6.9 deg, phi 37, eps 0.3, active-passive, "
        "curvature, drag 0.01: at t ~ 5.2 the second "
        "difference of h alternates over 6 cells at 17 cells; 3 / 4 / 3 / 6 / 3 / 6 / "
        "6 / 5 / 2 / 4 / 4 / 6 / 3 at 8 / 12 / 16-24 / 32 / 48 cells (failing at 17, 19, 20 and 32); the paper form "
        "4 / 4 / 4 / 6 / 5 / 4 / 5 / 4 / 6 / 6 / 6 / 6 / 3, with shock_viscosity=0.5 4 / 4 / 4 / 6 / 5 / 4 / 5 / 6 / 6 / "
        "6 / 6 / 6 / 3 (so not an unresolved bore); NT "
        "and KT pass at 8-48. Diagnosed (session 12, lag13, /work/notes/lag13.md): Eq. (13)'s K switch, K_pass / "
        "K_act = 4.0 / 0.273 = 14.6, in a flow the drag holds near a terminal speed (strains +0.005..+0.02 per "
        "cell): a weak compression wave from the arc runs back through the pile (t ~ 3.1-5) and on the coarse mesh "
        "is an odd-even pattern of passive and active cells (17 cells, t = 4.58, cells 3-8: du -23 / +17 / -8 / -9 / "
        "+10 e-3), which h follows; the 136-cell solution has a passive zone 3 fine cells wide there. With K held "
        "at K_act in the solver: alternation 2 at every one of 16-24 and 32; drag 0: at most 3; isotropic: 3. "
        "Session 13 (lagk14): the option k_form='dual_smooth' (K of each cell by its strain rate smoothed 1 / 2 / 1) "
        "passes it at 8 / 12 / 16-24 / 32 "
        "/ 48 cells (test_dual_smooth_k_option_passes_the_k_switch_wiggles); not the default (F34 session-13 "
        "addendum)"),
    ("lagrangian-dissipative", "profile-drag-counter-slope"): (
        "session 12 (lag13, open, not diagnosed; found by a lagrangian-dissipative campaign, seed 1341, with "
        "shock_viscosity=1.0, which main's 0.5 fails the same way): a frictionless trapezoid (eps 0.3, isotropic, "
        "drag 0.01) down 34 deg onto a -15 deg counter-slope: at t = 12 the second difference of h alternates over "
        "6 cells at 16 cells; 3 / 5 / 6 / 4 / 4 / 3 / 4 / 4 / 4 / 4 / 3 / 3 / 3 at 8 / 12 / 16-24 / 32 / 48 cells "
        "(failing at 16 alone; c_q 1.0 the same at 16, cfl 0.25 too, mu 0.04 4); NT and KT pass at 16-24"),
    ("eulerian", "wall-frictionless-rear-profile-20"): (
        "stress_findings.md F29 / F31 nt12 addendum (session 11, open): wall-frictionless-rear-profile (F29's scene "
        "with a trapezoid release: a 5 deg plane, isotropic pressure, friction 0 deg at the rear on the wall to 15 at "
        "the front, eps 0.01) at 20 cells: with NT's memory projection the rear margin leaves the wall and its last "
        "cell (a sliver, h 0.018) is pushed upslope (u -0.003 to -0.011 over t = 5.8-12) while the held cells "
        "behind it exchange volume by the pressure-speed share of the projection (h 0.342 -> 0.379 in the first of "
        "them): the energy rises by 1.92e-2 of the 5.1e-4 released (> 0.2/20); it fails at 20, 21 and 22 of 16-24 "
        "(1.9e-2, 2.0e-2, 1.6e-2); the limited projection (the scheme before session 11) failed at every one of "
        "16-24 (0.19 at 16 cells). Making the faces between two held cells memory-only passes it at 16-24 but "
        "breaks chute-threshold-box at 19 (not taken); KT and both Lagrangian forms pass at 20. Session 12 (nt13, "
        "stress_findings.md F29/F31 nt13 addendum): the rise is the held cells 2 and 3 exchanging 2.7e-3 per pair "
        "through staggered cell 2|3, whose weight is c/a_max ~ 0.4 at u = 0; nine weight variants that pass it at "
        "16-24 each break one or two other regression scenes"),
    ("lagrangian", "chute-cap-delta-phi-wiggle"): (
        "session 10 (open in the paper form's default; found by `python -m tests.stress.campaign lagrangian --seed 1012` after 214 "
        "runs): the Lagrangian paper form, a cap of length 2 on the 20 deg chute, delta = phi = 15 deg, eps 0.3: the "
        "second difference of h alternates over 6 cells at t = 12 at 16 cells (16, 18 and 19 of 16-24 fail); the "
        "dissipative form, NT and KT pass at 16-24. Diagnosed (session 11): the family of chute-cap-runout-wiggle "
        "(F34): the shock viscosity of the dissipative form (shock_viscosity=0.5) passes every invariant at 8-48 "
        "cells in the paper form too (alternation 5 / 5 / 6 / 6 / 6 / 5 / 4 / 4 / 3 at 8 / 12 / 16 / 18 / 19 / 20 / "
        "24 / 32 / 48 cells without it, 4 / 3 / 3 / 4 / 3 / 3 / 2 / 2 / 2 with it); the paper form keeps the "
        "published scheme (test_shock_viscosity_closes_paper_form_runout_wiggles)"),
    ("eulerian-kt", "wall-pressureless-rear-cap"): (
        "stress_findings.md F29 wall8 addendum (session 8, open): KT on the same scene: 0.108 of the 2.0e-4 "
        "released at 16 cells (main 0.103); 20 and 24 cells pass (main: 24 fails, 3.1e-2)"),
    ("eulerian-kt", "arc-threshold-cap"): (
        "stress_findings.md F31 (session 6, open; the F23 family; kt12 and kt13 addenda): KT on the same scene: 0.24 of "
        "the released at 16 cells; 0.17 / 0.47 / 0.25 / 0.13 / 2.8e-2 / 0.12 at 18 / 19 / 20 / 21 / 22 / 24 (22 and 24 "
        "were 0.34 and 0.40 before session 12's excess diffusion at the shock layer's faces), 8.1e-2 at 32; 17 "
        "passes (23 passed when this was written; 8.9e-3 against the bound 8.7e-3 there in session 13, kt14 and "
        "the lead). The rear margin cell, unheld, slides slowly into the pile, which stays held and has not "
        "flowed: a rigid face; where the cell behind it is released, their face is central between two moving "
        "cells that have not flowed, and its diffusion at the speed |u| + c lifts volume into the margin cell"),
    ("eulerian-kt", "arc-threshold-cap-rear"): (
        "stress_findings.md F31 (session 6, open; the F23 family; kt12 and kt13 addenda): KT on the same scene: 8.3e-2 "
        "of the released at 16 cells (> 0.2/16; 6.9e-2 before session 12's excess diffusion at the shock layer's "
        "faces), 4.2e-2 / 3.4e-2 / 1.7e-2 / 1.2e-2 / 1.4e-2 / 1.2e-2 at 17 / 18 / 19 / 20 / 21 / 23; 22 and 24 pass "
        "(7.7e-3, 6.3e-3; before, every resolution of 16-24 failed: 1.5e-2 at 22, 1.3e-2 at 24)"),
    ("lagrangian", "profile-box-isotropic-wiggle"): (
        "stress_findings.md F34 addendum (session 7, open): the Lagrangian paper form, a box on a 34.4 deg slope "
        "with a short bend to the flat, isotropic pressure (K = 1: not the K switching), curvature: at t = 5.52 "
        "the second difference of h alternates over 6 cells (> 5; 5 at 5.64-6.12) at 16 cells, ripples of 2-5 % "
        "of the peak where u has its maximum; 3 at 8, 12, 20, 24, 2 at 32, 48; the same with k_form='dual'; "
        "the dissipative form 2-3. Found by a lagrangian campaign (seed 77, 248 examples, k_form='dual')"),
    ("lagrangian", "chute-cap-rear-bore"): (
        "stress_findings.md F34 addendum (session 7, open): the Lagrangian paper form, a cap on the 20 deg chute, "
        "eps 1, active-passive, friction 0 deg at the rear and 15 at the front: the frictionless rear slides "
        "back into the pile (rear margin u 1.82 into u 0.45-0.58) and the bore it makes is not resolved by mu = "
        "0.02 (its viscous width 2 mu / du ~ 0.03 against cells of 0.13-0.5): the second difference of h "
        "alternates over 6 cells at 16 cells; 6 / 6 / 6 / 5 / 5 / 4 / 3 at 8 / 12 / 16 / 20 / 24 / 32 / 48 "
        "(k_form='node' 6 / 5 / 6 / 6 / 6 / 5 / 3); NT and KT pass. The shock viscosity (session 8, lag8) "
        "passes it (shock_viscosity=0.5: 3 / 4 / 4 / 3 / 3 / 3 / 2) but is not the paper form's default: it "
        "moves the paper form's deposit rear (pluss87 +0.27 / +0.13 / +0.04 at 100 / 200 / 400 cells); "
        "decided in session 9: the paper form stays the published scheme (test_shock_viscosity_closes_f34_rear_bores)"),
    ("lagrangian", "profile-cap-rear-bore"): (
        "stress_findings.md F34 addendum (session 8, open): the Lagrangian paper form, a cap on a 20 deg slope "
        "that turns to the flat over one unit, active-passive, eps 0.3, delta 11.25: the front part comes to rest "
        "on the flat while the rear still slides down (u 0.66 / 0.41 / 0.09 into the resting pile at t = 8.16): "
        "a bore at the rear, and h alternates over 6-7 cells ahead of it: 6 / 7 / 6 / 4 / 4 / 3 / 3 at 8 / 12 / "
        "16 / 20 / 24 / 32 / 48 cells. Found by a lagrangian-dissipative campaign (session 8, seed 82, 430 "
        "examples); NT 2, KT 3-4. shock_viscosity=0.5 passes it (4 / 3 / 3 / 3 / 4 / 4 / 2; lag8), not the paper "
        "form's default (test_shock_viscosity_closes_f34_rear_bores)"),
    ("lagrangian", "plane-cap-spread-375"): (
        "stress_findings.md F34 session-9 addendum (lag9, open for the paper form): the spreading cap with a "
        "constant friction of 3.75 deg: Coulomb's rule holds the boundary at the stagnation point as if its "
        "whole dual cell were at rest, the strains beside it jump and h keeps the pattern: alternation 7 at 16 "
        "cells (8 at 12); the paper form fails at 9-21 cells. The dissipative form's friction_form='dual' (the mean kinetic "
        "friction of the dual cell where u changes sign inside it) passes at 8-48, NT and KT at 8-24; the paper "
        "form keeps the published rule"),
    ("lagrangian", "chute-cap-runout-wiggle"): (
        "stress_findings.md F34 (open; session-8 closing note): the Lagrangian paper form, a cap on the 20 deg "
        "chute (delta 7.5, active-passive, eps 0.3): alternation 6 at 12 and 16 cells (4 / 6 / 6 / 4 / 4 / 4 / 3 "
        "at 8 / 12 / 16 / 20 / 24 / 32 / 48), the same on da88eae; the dissipative form 3 / 4 / 4 / 3 / 2 / 2 / 2 "
        "(on da88eae 6 at 20 cells: fixed by the energy pressure and the shock viscosity), NT 2-3, KT 2-3. "
        "Found by a lagrangian campaign on main (session 8, seed 112, after ~300 examples). Session 11: "
        "shock_viscosity=0.5 passes every invariant in the paper form at 8-48 cells (alternation 3 / 4 / 4 / 4 / "
        "4 / 4 / 3 / 2 / 2 at 8 / 12 / 16 / 18 / 19 / 20 / 24 / 32 / 48); the paper form keeps the published "
        "scheme (test_shock_viscosity_closes_paper_form_runout_wiggles)"),
    ("lagrangian", "plane-box-drag-head"): (
        "stress_findings.md F34 addendum (session 7, open): the Lagrangian paper form, a frictionless box on the "
        "28 deg plane, eps 0.01, drag 0.01 (c/eps = 1): at t = 11.76 the whole pile stretches (u rises "
        "monotonically to the front) but h at the front alternates (0.528, 0.500, 0.636, 0.599, 0.759, 0.709: the "
        "spacing alternates): an imprint of the margin's early transient that a nearly pressureless flow keeps "
        "(each cell's h changes only by its own strain, and the viscosity acts on u, not on h). 6 / 6 / 6 / 5 / 5 / "
        "4 / 3 at 8 / 12 / 16 / 20 / 24 / 32 / 48 cells, the same with k_form='dual'; NT and KT pass. Found by a "
        "lagrangian campaign (seed 79, 269 examples, k_form='dual')"),
    ("lagrangian", "plane-cap-held-between-movers"): (
        "stress_findings.md F36 (session 10, lag11, open): the Lagrangian paper form on the same scene: 5 / 6 / 6 "
        "/ 6 / 6 / 7 / 6 / 8 / 8 / 8 / 6 / 7 / 4 at 8 / 12 / 16-24 / 32 / 48 cells"),
    ("eulerian-kt", "wall-frictionless-rear-small-cap"): (
        "session 11 (lead, open, F29's family; found by `python -m tests.stress.campaign eulerian-kt --seed 1115` "
        "after 1402 runs): a small cap (length 0.75, height 0.5, eps 0.05) with its rear at the wall of a 5 deg "
        "plane, isotropic pressure, variable friction 0 deg at the rear to 15 at the front: the pile hardly moves "
        "(2.4e-7 released at 16 cells, of a total energy of 5.7e-3) and KT's energy rises by 1.22 times that at 16 "
        "cells; it fails at 16, 17, 18 and 23 of 8-48. NT passes at 16-24 but fails at 12 (193 times the 2.4e-9 "
        "released), 32 and 48 (2.4e-2 and 2.0e-2 of the released, against 0.2/cells)"),
    ("lagrangian", "wall-frictionless-rear-small-cap"): (
        "session 11 (lead, open, F29's family): the Lagrangian paper form on the same scene, with the energy "
        "asserted as on every regression: it rises by 9.8 / 4.5 / 2.0 / 1.2 / 0.85 / 0.58 / 0.54 times the energy "
        "released at 8 / 12 / 16 / 20 / 24 / 32 / 48 cells (the fuzz itself does not assert the paper form's energy, "
        "F14, and passes it at 8-48). Session 12 (lag13): of that, the margin cells' potential (the dissipative "
        "form's reason) is half at 16 cells; with the scheme's lumped potential it is still 0.95 / 0.74 / 0.60 at "
        "16 / 20 / 24 cells, the paper pressure's own work next to the margins (F32)"),
    ("lagrangian", "plane-cap-spread-eps05"): (
        "session 12 (lag13, open): the paper form on the same scene: 5 / 6 / 7 / 7 / 6 / 7 / 6 / 6 / 6 / 6 / 6 / 4 / "
        "2 at 8 / 12 / 16-24 / 32 / 48 cells (the same with shock_viscosity=0.5)"),
    ("lagrangian", "profile-drag-counter-slope"): (
        "session 12 (lag13, open, not diagnosed): the paper form on the same scene: 3 / 5 / 6 / 4 / 3 / 4 / 4 / 4 / "
        "4 / 3 / 3 / 3 / 3 at 8 / 12 / 16-24 / 32 / 48 cells (failing at 16 alone)"),
    ("lagrangian-dissipative", "profile-box-runout-k-wiggle"): (
        "session 12 (lag13, open, not diagnosed; found by a lagrangian-dissipative campaign, seed 1344, with "
        "friction_form='partly_held'; the default fails it the same way, on main too): a box down 21 deg onto the "
        "run-out, delta 4, phi 32 (K_pass / K_act = 3.25 / 0.32 = 10.3), eps 0.1: at t = 6.96 the second difference of h "
        "alternates over 6 cells at 16 cells; 4 / 4 / 6 / 4 / 4 / 4 / 4 / 3 / 3 / 3 / 3 / 3 / 2 at 8 / 12 / 16-24 / "
        "32 / 48 cells (failing at 16 alone; c_q 0.5 and partly_held the same at 16); the paper form, NT and KT "
        "pass at 16. Session 13 (lagk14): the option "
        "k_form='dual_smooth' (K of each cell by its strain rate smoothed 1 / 2 / 1) passes it at 8 / 12 / 16-24 / 32 "
        "/ 48 cells (test_dual_smooth_k_option_passes_the_k_switch_wiggles); not the default (F34 session-13 "
        "addendum)"),
    ("lagrangian", "plane-arc-cap-stretch-wiggle"): (
        "session 11 (lead, open in the paper form's default; found by `python -m tests.stress.campaign lagrangian "
        "--seed 1116` after 191 runs): the Lagrangian paper form, a cap of length 1 on a 20 deg plane (an arc with "
        "a = 0), eps 1, active-passive, variable friction 0 deg at the front and 15 at the rear: at t = 1.8 the second difference of "
        "h alternates over 6 cells at 17 cells; 5 / 5 / 4 / 6 / 5 / 4 / 4 / 4 / 3 / 4 / 4 / 2 / 2 at 8 / 12 / 16-24 / "
        "32 / 48 cells (failing at 17 alone); the same with shock_viscosity=0.5 and with k_form='node'; the "
        "dissipative form 3 / 3 / 3 / 3 / 3 / 3 / 3 / 3 / 3 / 3 / 3 / 2 / 2; NT and KT pass at 8-48. Diagnosed "
        "(session 12, lead): the family of plane-cap-spread-375 (F34 session-9 addendum): the rear spreads upslope "
        "(u -0.56 .. 1.18 at t = 0.72) and Coulomb's rule holds the boundary at the stagnation point as if its whole "
        "dual cell were at rest (one boundary at u = 0 at t = 1.8); friction_form='dual' passes every invariant in "
        "the paper form at 8-48 cells (alternation 2-3; test_dual_friction_closes_paper_form_stretch_wiggle); the "
        "paper form keeps the published rule"),
    ("lagrangian", "profile-box-stop-bore"): (
        "session 12 (lead, open in the paper form's default; found by `python -m tests.stress.campaign lagrangian "
        "--seed 1361` after 686 runs): the Lagrangian paper form, a box on a 20 deg slope that turns to the flat over "
        "one unit, delta = phi = 15 deg (K constant), eps 0.3: the front stops on the flat while the rear comes down "
        "into it, and at t = 11.76 h alternates over 6 cells at 16 cells; 3 / 5 / 6 / 5 / 5 / 5 / 5 / 5 / 4 / 4 / 4 / "
        "3 / 3 at 8 / 12 / 16-24 / 32 / 48 cells. The bores' family (F34): shock_viscosity=0.5 gives 3 / 4 / 4 / 4 / "
        "3 / 3 / 3 / 3 / 3 / 2 / 2 / 2 / 2 (its energy at 48 cells still rises by 6.1e-3 of the released, > 0.2/48, "
        "as without it: the paper form's energy is asserted on regressions alone, F14); the dissipative form "
        "(3 / 3 / 3 / 3 / 3 / 4 / 2 ... 2), NT and KT pass every invariant at 8-48"),
    ("lagrangian", "chute-profile-held-rear-bore"): (
        "session 12 (lead, open, not diagnosed): the Lagrangian paper form on the same scene: 5 / 7 / 7 / 10 / 7 / 6 / "
        "6 / 6 / 6 / 6 / 6 / 6 / 5 at 8 / 12 / 16-24 / 32 / 48 cells (failing at 12-32); with shock_viscosity=0.5 "
        "5 / 4 / 6 / 6 / 5 / 6 / 6 / 6 / 7 / 8 / 9 / 9 / 4: at 24 cells the held middle keeps an odd-even pattern of "
        "h (0.301, 0.282, 0.304, 0.288, 0.297, 0.283 at t = 10.68), so not the bores' family alone"),
    ("lagrangian-dissipative", "plane-cap-held-between-movers-18"): (
        "at 18 cells since the dissipative form's friction_form='released' (session 13, lag14, stress_findings.md "
        "F36 session-13 addendum), which passes it at its own 16 cells but not at 18, 22 and 23 of 16-24: 4 / 6 / 4 / "
        "4 / 6 / 5 / 4 / 4 / 6 / 6 / 4 / 4 / 3 at 8 / 12 / 16-24 / 32 / 48 cells ('dual' 4 / 4 / 6 / 6 / 6 / 6 / 6 / 8 "
        "/ 8 / 8 / 8 / 6 / 4). F36 (session 10, lag11): a cap of length 2 on the 6 deg plane, eps 1, active-passive, "
        "variable friction 0 deg at the rear and 11.25 at the front; the stagnation region between the two "
        "spreading piles is held boundary by boundary and grows and shrinks by whole dual cells; NT and KT pass"),
    ("lagrangian", "plane-cap-held-between-movers-18"): (
        "stress_findings.md F36 (session 10, lag11, open): the Lagrangian paper form on the same scene at 18 cells (6)"),
    ("lagrangian-dissipative", "plane-cap-rear-rest-chain-17"): (
        "at 17 cells since the dissipative form's friction_form='released' (session 13, lag14, stress_findings.md "
        "F36 session-13 addendum), which passes it at its own 16 cells but not at 17 and 21-23: 4 / 5 / 5 / 6 / 4 / "
        "4 / 4 / 6 / 6 / 6 / 4 / 4 / 2 at 8 / 12 / 16-24 / 32 / 48 cells ('dual' 4 / 5 / 7 / 7 / 7 / 8 / 6 / 6 / 5 / "
        "5 / 5 / 4 / 2). F36 (session 10, lag11): a cap of length 1 on the 11 deg plane, delta 11.25, eps 1, "
        "active-passive: the rear comes to rest one boundary at a time and the release edge steps back by whole "
        "dual cells; NT and KT pass"),
    ("lagrangian", "plane-cap-rear-rest-chain-17"): (
        "stress_findings.md F36 (session 10, lag11, open): the Lagrangian paper form on the same scene at 17 cells (7)"),
    ("lagrangian-dissipative", "chute-profile-held-rear-bore-18"): (
        "at 18 cells since the dissipative form's friction_form='released' (session 13, lag14), which passes it at "
        "16, 17 and 19-24 but not at 18: 3 / 3 / 4 / 4 / 6 / 4 / 4 / 4 / 4 / 4 / 3 / 3 / 2 at 8 / 12 / 16-24 / 32 / 48 "
        "cells ('dual' 3 / 3 / 4 / 6 / 6 / 4 / 4 / 4 / 6 / 4 / 3 / 3 / 3). Session 12 (lead, open, not diagnosed; "
        "found by `python -m tests.stress.campaign lagrangian-dissipative --seed 1365`): a trapezoid release (eps "
        "1, active-passive, delta 9.5, phi 19) on the 20 deg chute with a bend of radius 1: the middle of the pile "
        "comes to rest on the run-out while its rear still comes down into it; NT and KT pass at 8-48"),
    ("lagrangian", "chute-profile-held-rear-bore-18"): (
        "session 12 (lead, open, not diagnosed): the Lagrangian paper form on the same scene at 18 cells (7)"),
    ("lagrangian-dissipative", "plane-box-slump-stop-wiggle"): (
        "session 14 (lagr15, open, not diagnosed; found by `python -m tests.stress.campaign lagrangian-dissipative "
        "--examples 800 --seed 1642` after 652 runs; main's 'released' and this branch's 'swept' give the same "
        "figures): a box (eps 0.5, active-passive, delta 15, phi 30) on the 5 deg plane, which friction stops after "
        "it slumps: at t = 11.04 the second difference of h alternates over 6 cells at 16 cells; 5 / 5 / 6 / 6 / 4 / "
        "5 / 5 / 5 / 2 / 4 / 4 / 3 / 4 at 8 / 12 / 16-24 / 32 / 48 cells (failing at 16 and 17); NT and KT pass at "
        "16. Session 15 (lags16, diagnosed, stress_findings.md F35 session-15 addendum): 64-144 cells rest at t ~ "
        "4.5-5; on 8-48 cells the front half, creeping to rest below the dual K's update gate, restarts where a "
        "stopping boundary's node K reads its neighbours' stopping noise as compression (K_pass / K_act = 5.9), and "
        "creeps on past t = 12. The option k_form='dual_stop' (K set-valued like static friction where the dual "
        "cell stops) passes it at 8-48 cells (test_dual_stop_k_option_stops_the_slump); not the default: pluss87 "
        "(implicit) then does not come to rest at 3200 cells by t = 120 and in one of 400 / 800 / 1600 (the slow "
        "tests)"),
    ("lagrangian", "plane-box-slump-stop-wiggle"): (
        "session 14 (lagr15, open, not diagnosed): the paper form on the same scene: 8 at t = 11.64 at 16 cells; "
        "3 / 5 / 8 / 6 / 4 / 7 / 6 / 8 / 3 / 5 / 6 / 6 / 4 at 8 / 12 / 16-24 / 32 / 48 cells"),
    ("lagrangian-dissipative", "plane-profile-slow-spread-17"): (
        "session 15 (lagd16, open; F36 session-14 addendum's stagnation point read by the dual friction): the "
        "dissipative form at 17 cells, alternation 6 at t = 8.76 with the centred drag (main) and 6 with "
        "session 15's drag_form='limited' (then an option), which passed the scene's own 16 cells (5); session "
        "16's limited drag (the default) gives the centred drag's figures; NT and KT pass"),
    ("lagrangian", "plane-profile-slow-spread-17"): (
        "session 15 (lagd16, open): the Lagrangian paper form on the same scene at 17 cells (7 at t = 11.28)"),
    ("lagrangian-dissipative", "arc-cap-slow-slide-wiggle"): (
        "session 15 (lagd16, open, not diagnosed; found by `python -m tests.stress.campaign lagrangian-dissipative "
        "--examples 800 --seed 1700` after 715 runs; no drag, main gives the same figures): a cap (length 2, height 1) "
        "on a 20 deg plane (an arc with a = 0) with delta 18 deg (a slow slide), phi 18, eps 1, active-passive: at t = "
        "8.16 the second difference of h alternates over 7 cells at 16 cells; 4 / 5 / 7 7 7 7 7 5 7 7 7 / 5 / 3 at "
        "8 / 12 / 16-24 / 32 / 48 cells (main's code); NT and KT pass at 8-48"),
    ("lagrangian", "arc-cap-slow-slide-wiggle"): (
        "session 15 (lagd16, open): the Lagrangian paper form on the same scene: 5 / 9 / 10 10 11 11 11 10 8 8 8 / 6 / 4 "
        "at 8 / 12 / 16-24 / 32 / 48 cells"),
    ("eulerian", "wall-frictionless-rear-drag-cap"): (
        "session 15 (lead, open, not diagnosed; F29's family; found by `python -m tests.stress.campaign eulerian "
        "--examples 800 --seed 1761` after 668 runs on main 53b85ed): a cap (length 2, height 0.5, eps 0.01) with its "
        "rear at the wall of a 5 deg plane, isotropic pressure, drag 0.002, variable friction 0 deg at the rear to 15 "
        "at the front: NT's energy rises by 5.55e-2 of the 3.3e-3 released or in motion at 16 cells (> 0.2/16); "
        "4.89e-2 / 3.99e-2 / 3.51e-2 / 2.76e-2 / 2.09e-2 / 2.29e-2 / 1.76e-2 / 1.36e-2 at 17-24, failing at each of "
        "16-24; 8, 12, 14 and 28-48 pass. Both Lagrangian forms and KT pass at 16"),
    ("lagrangian", "plane-profile-slow-spread"): (
        "session 13 (lead, open, not diagnosed): the paper form on the same scene fails at 16, 17 and 19-24 of 16-24 "
        "(the fuzz's invariants without the energy, which it does not assert for the paper form); at 16 and 20 cells "
        "the second difference of h alternates over 7 cells (t = 9.72, 9.12)"),
    ("lagrangian", "chute-cap-runout-drag-wiggle"): (
        "session 11 (lead, open, not diagnosed): the Lagrangian paper form on the same scene: fails at 17, 22-24 and "
        "32 cells (alternation 6); shock_viscosity=0.5 does not cure it. The dissipative form's mechanism (session "
        "12, lag13): with K held at K_act in the solver 2 / 2 / 2 / 2 / 2 / 2 / 2 / 2 / 2 / 3 at 16-24 / 32"),
    ("lagrangian", "chute-box-held-middle-wiggle"): (
        "stress_findings.md F36 session-11 addendum (lag12, open): the Lagrangian paper form on the same scene: "
        "alternation 7 / 7 / 9 / 7 / 7 / 7 / 6 / 6 / 6 at 16-24 cells. Session 12 (lag13): the bore that runs back "
        "from the held region (the dissipative form passes with its c_q = 1.0); the paper form with "
        "shock_viscosity=1.0 4 / 4 / 4 / 4 / 4 / 4 / 4 / 3 / 3 at 16-24 (0.5: 5 / 4 / 5 / 6 / 5 / 4 / 5 / 4 / 4), "
        "not its default (the published scheme, session 9)"),
    ("lagrangian", "plane-cap-rear-rest-chain"): (
        "stress_findings.md F36 (session 10, lag11, open): the Lagrangian paper form on the same scene: 6 / 7 / 7 "
        "/ 7 / 7 / 7 / 7 / 7 / 7 / 5 / 5 / 4 / 3 at 8 / 12 / 16-24 / 32 / 48 cells (failing at 16-22)"),
    ("eulerian-kt", "pressureless-arc-box-long"): (
        "stress_findings.md F26 (session 5, open; diagnosed session 6, kt26 addendum): KT on the same scene: "
        "1.178e-2 at 17 cells against 0.2/17 = 1.176e-2 (6.35e-3 / 6.25e-3 at 32; 24, 64, 128 cells pass). "
        "KT's first-order error at a pressureless delta shock: after the turn on the counter-slope the local-"
        "speed diffusion of the mass flux moves the spike's mass uphill against the converging stream (a "
        "centroid drift the momentum does not carry); no principled fix within KT"),
}
#: Regression cases where the paper's (non-dissipative) viscosity gains energy by design (F14):
#: their energy is reported for it and the gain pinned by test_paper_viscosity_gains_energy_on_a_frictionless_chute.
#: valley-outlet (frictionless too): the paper form gains 2.6e-2 of the energy in motion at 16 ... 256 cells
#: (1.30e-2 / 1.31e-2 absolute at 16 / 256), the dissipative form 1.8e-5 at 16 cells and 0 from 32 on.
#: valley-box-isotropic (frictionless, F32): the paper form gains 5.4e-2 of the released at 16 cells.
PAPER_VISCOSITY_GAINS = {"frictionless-chute", "valley-outlet", "valley-box-isotropic"}


#: Fuzzed configurations: (id, solver, options, energy asserted). The Lagrangian default (the paper's
#: viscosity) is not dissipative where h varies (stress_findings.md F2, F14: +5.4 % of the energy in
#: motion on a frictionless chute, at every resolution), so its energy is reported, and asserted for
#: the dissipative viscosity; F14's case is kept below as an xfail regression of the default.
FUZZ_CONFIGS = [("lagrangian", "lagrangian", {}, False),
                ("lagrangian-dissipative", "lagrangian", {"viscosity_form": "dissipative"}, True),
                ("eulerian", "eulerian", {}, True),
                ("eulerian-kt", "eulerian", {"scheme": "kt"}, True)]


@pytest.mark.parametrize("cid,solver,options,energy", FUZZ_CONFIGS, ids=[c[0] for c in FUZZ_CONFIGS])
def test_fuzz_scenes(cid, solver, options, energy):
    _solve(solver)  # skip before hypothesis starts when the solver is missing

    def run(data, cells):
        fuzz_one(solver, data, cells, options, energy)

    for case, (data, cells) in REGRESSIONS.items():
        if (cid, case) not in KNOWN_BUGS:
            run = example(data=data, cells=cells)(run)
    FUZZ_SETTINGS(given(data=scenes(), cells=st.integers(MIN_CELLS, 24))(run))()


def _regression_params():
    out = []
    for case in REGRESSIONS:
        for cid, solver, options, energy in FUZZ_CONFIGS:
            reason = KNOWN_BUGS.get((cid, case))
            marks = [pytest.mark.xfail(strict=True, reason=reason)] if reason else []
            # the paper's viscosity: energy asserted on every regression but the one that shows its gain
            assert_energy = energy or case not in PAPER_VISCOSITY_GAINS
            out.append(pytest.param(solver, options, case, assert_energy, id=f"{case}-{cid}", marks=marks))
    return out


@pytest.mark.parametrize("solver,options,case,energy", _regression_params())
def test_fuzz_regression(solver, options, case, energy):
    """The failing seeds of the fuzzer one by one, every invariant asserted (the energy too, except for
    the paper's viscosity on the case that shows its energy gain, PAPER_VISCOSITY_GAINS)."""
    data, cells = REGRESSIONS[case]
    fuzz_one(solver, data, cells, options, energy=energy)


def test_dual_k_closes_f34_rear():
    """F34 (stress_findings.md): on ``chute-box-rear-wiggle`` the central difference of Eq. (13) flips K
    between neighbouring boundaries at a local extremum of u, and h wiggles over 6 cells at 16 cells. With
    ``k_form="dual"`` (the default: each cell's K by its own strain, their mass-weighted mean at a boundary
    that flows through its dual cell) every invariant holds at 8-48 cells; ``"node"`` fails at 16. Measured
    (session 7), alternation at 8 / 12 / 16 / 20 / 24 / 32 / 48 cells: node 4 / 4 / 6 / 2 / 3 / 2 / 2, dual
    3 / 3 / 3 / 2 / 3 / 2 / 2."""
    data, _ = REGRESSIONS["chute-box-rear-wiggle"]
    for cells in (8, 12, 16, 20, 24, 32, 48):
        fuzz_one("lagrangian", data, cells, {"k_form": "dual"}, energy=False)
    scene = sh.scene_from_dict(data, source="<fuzz>")
    res = _solve("lagrangian")(scene, 16, t_end=T_FUZZ, k_form="node")
    assert max(inv.oscillation(x, h, OSC_REL)[1] for x, h in zip(res.x, res.h)) > OSC_ALTERNATION


@pytest.mark.parametrize("case", ["arc-cap-rest-wiggle", "arc-cap-valley-wiggle"])
def test_dual_update_k_closes_f35(case):
    """F35 (stress_findings.md): a cap decelerating on the arc (or sloshing to rest in its valley) slows below
    ``sqrt(2 L_j mu cos zeta)``, where ``k_form="dual"``'s gate gives every boundary the node K while the pile
    still slides at 0.3 (17 cells): at the rear, where the pressure force outweighs the net drive, an
    odd-even mode of u makes the node K alternate P / A between neighbouring boundaries and the larger K
    brakes the slower ones more, so the mode grows and h alternates over 6 cells. ``"dual_update"`` (the
    dissipative default: the node K only where |u_j| is below what friction at rest removes in one update)
    passes every invariant at 16-24 and 32 cells; ``"dual"`` fails at the regression's own resolution.
    Measured (session 10), alternation at 8 / 12 / 16 / 20 / 24 / 32 / 48 cells: rest wiggle dual 2 / 4 / 4 /
    3 / 5 / 3 / 0 (6 at 17), dual_update 0 / 0 / 2 / 2 / 2 / 0 / 0; valley wiggle dual 0 / 3 / 6 / 4 / 4 / 6 /
    3, dual_update 0 / 2 / 2 / 4 / 3 / 2 / 0."""
    data, own = REGRESSIONS[case]
    for cells in list(range(MIN_CELLS, 25)) + [32]:
        fuzz_one("lagrangian", data, cells, {"viscosity_form": "dissipative"}, energy=True)
    scene = sh.scene_from_dict(data, source="<fuzz>")
    # the control at session 10's c_q = 0.5: with the session-12 default c_q = 1.0 "dual" passes the valley
    # wiggle at its 17 cells too (5); and at session 10's friction_form "dual": with the session-13 default
    # "released" the k_form "dual" control passes the rest wiggle too (3 at its 17 cells); and at session 10's
    # centred drag (the default): with the option drag_form="limited" (session 15, lagd16) it gives 5 at its 16 cells
    res = _solve("lagrangian")(scene, own, t_end=T_FUZZ, viscosity_form="dissipative", k_form="dual",
                               shock_viscosity=0.5, friction_form="dual", drag_form="centred")
    assert max(inv.oscillation(x, h, OSC_REL)[1] for x, h in zip(res.x, res.h)) > OSC_ALTERNATION


@pytest.mark.parametrize("case", ["chute-cap-runout-drag-wiggle-20", "profile-box-runout-k-wiggle",
                                  "plane-box-slump-held-wiggle"])
def test_dual_smooth_k_option_passes_the_k_switch_wiggles(case):
    """Session 13 (lagk14; stress_findings.md F34 session-13 addendum): ``k_form="dual_smooth"``, an option of the
    dissipative form, not its default. Eq. (13)'s K of each cell by the sign of its strain rate smoothed
    1 / 2 / 1 over the cell and its two neighbours: a weak compression wave on a coarse mesh (K_pass / K_act =
    14.6 on the drag wiggle's chute, 10.3 on the k wiggle's run-out) no longer becomes an odd-even pattern of
    passive and active cells. Asserted: every invariant at 16-24 cells with the option, and the default failing
    at the scene's own resolution (these three stay strict xfails of the default). Measured, alternation at
    8 / 12 / 16-24 / 32 / 48 cells with the option: drag wiggle 3 / 3 / 4 4 4 4 4 4 4 4 4 / 4 / 4 (default
    3 / 4 / 3 3 3 6 6 6 2 4 3 / 3 / 3); k wiggle 3 / 3 / 3 ... 3 / 2 / 2 (default 4 / 4 / 6 4 4 4 4 3 3 3 3 / 3 /
    2); slump held 4 / 3 / 4 3 4 3 3 5 3 3 2 / 2 / 2 (default 4 / 5 / 7 3 6 3 5 3 4 4 4 / 3 / 2). Not the
    default: it fails ``chute-box-front-wiggle`` at 16 and 17 cells, and ``chute-profile-held-rear-bore`` at 19-24.
    Since session 13's ``friction_form="released"`` default (lag14), the default passes
    ``plane-box-slump-held-wiggle`` too, so its control is the dual friction it was found with; the option passes
    all three at 16-24 with either friction (measured by the lead after the merge)."""
    data, own = REGRESSIONS[case]
    opts = {"viscosity_form": "dissipative", "k_form": "dual_smooth"}
    for cells in range(MIN_CELLS, 25):
        fuzz_one("lagrangian", data, cells, opts, energy=True)
    control = {"viscosity_form": "dissipative"}
    if case == "plane-box-slump-held-wiggle":
        control["friction_form"] = "dual"
    if case == "chute-cap-runout-drag-wiggle-20":  # the option drag_form="limited" (session 15) passes it
        control["drag_form"] = "centred"
    with pytest.raises(AssertionError, match="alternates"):
        fuzz_one("lagrangian", data, own, control, energy=True)


@pytest.mark.parametrize("case", ["chute-box-held-middle-wiggle", "chute-box-front-wiggle"])
def test_shock_viscosity_one_closes_the_dissipative_held_middle_and_front(case):
    """Session 12 (lag13; lagrangian.moving_mesh, Shock viscosity): the dissipative form's c_q is 1.0 (0.5 in
    sessions 8-11), the smallest of 0.25 / 0.5 / 1 / 2 that closes the bores of the regression set at the
    fuzz's 16-24 cells. ``chute-box-held-middle-wiggle``: the rear slides into a region of the pile that has come
    to rest and the material arriving there makes a bore one cell wide that runs back cell by cell (16 cells,
    t = 9.0: du = -0.45 across one cell), h alternating over 7 cells with c_q = 0.5. ``chute-box-front-wiggle``
    (F34's drag head, not touched as such): 6 at its 16 cells at the last output with 0.5, 4 with 1.0. Asserted:
    every invariant at 16-24 cells with the default, and the alternation over the bound at 16 cells with 0.5.
    Measured, alternation at 8 / 12 / 16-24 / 32 / 48 cells, 0.5 -> 1.0: held middle 5 / 5 / 7 4 4 5 3 3 4 5 2 /
    4 / 2 -> 5 / 3 / 4 3 2 3 3 3 4 4 4 / 4 / 4; front 6 / 5 / 6 4 4 4 4 4 4 4 4 / 4 / 3 -> 6 / 5 / 4 4 4 4 4 4 4
    4 4 / 4 / 3."""
    import lagrangian.moving_mesh as mm
    assert mm.SHOCK_VISCOSITY_DEFAULTS["dissipative"] == 1.0
    data, own = REGRESSIONS[case]
    for cells in range(MIN_CELLS, 25):
        fuzz_one("lagrangian", data, cells, {"viscosity_form": "dissipative"}, energy=True)
    scene = sh.scene_from_dict(data, source="<fuzz>")
    # the control with the centred drag (the default): with the option drag_form="limited" (session 15, lagd16)
    # c_q = 0.5 passes the front wiggle too (a drag head: alternation 2 at 16 cells)
    res = _solve("lagrangian")(scene, own, t_end=T_FUZZ, viscosity_form="dissipative", shock_viscosity=0.5,
                               drag_form="centred")
    assert max(inv.oscillation(x, h, OSC_REL)[1] for x, h in zip(res.x, res.h)) > OSC_ALTERNATION


@pytest.mark.parametrize("case", ["chute-cap-rear-bore", "profile-cap-rear-bore"])
def test_shock_viscosity_closes_f34_rear_bores(case):
    """F34 (stress_findings.md, lag8 addendum): a rear that slides into a slower or resting pile makes a bore
    far narrower than the cells, and h rings ahead of it. The shock viscosity (a quadratic viscosity in
    compression, ``q_i = c_q h_i min(du_i, 0)^2``: the bore spread over a number of cells set by c_q at every
    resolution) is the dissipative form's default (c_q = 0.5 in sessions 8-11, 1.0 since session 12); with it
    every invariant holds at 8-48 cells
    on both scenes, without it the alternation is 6 (at 20 cells, resp. 16). The paper form passes with it
    too (its default stays 0: the strict xfails). Measured (session 8, on the energy pressure of the
    dissipative default), alternation at 8 / 12 / 16 / 20 / 24 / 32 / 48 cells: chute-cap-rear-bore
    dissipative c_q = 0: 4 / 5 / 4 / 6 / 6 / 4 / 2, 0.5: 3 / 3 / 3 / 3 / 3 / 2 / 2; paper 0: 6 / 6 / 6 / 5 /
    5 / 4 / 3, 0.5: 3 / 4 / 4 / 3 / 3 / 3 / 2; profile-cap-rear-bore dissipative 0: 4 / 5 / 6 / 4 / 3 / 2 / 2,
    0.5: 4 / 3 / 3 / 2 / 2 / 2 / 2; paper 0: 6 / 7 / 6 / 4 / 4 / 3 / 3, 0.5: 4 / 3 / 3 / 3 / 4 / 4 / 2.
    Session 10 (the dissipative form's k_form="dual_update", F35), dissipative c_q = 0 at 8 / 12 / 16-24 / 32 /
    48 cells: chute-cap-rear-bore 4 / 5 / 4 4 4 6 6 6 6 6 4 / 4 / 2 (the same with "dual"),
    profile-cap-rear-bore 6 / 5 / 4 6 3 4 3 4 3 3 2 / 2 / 2 ("dual": 6 / 5 / 6 6 6 4 4 4 4 4 3 / 2 / 2): the
    control without the shock viscosity is taken at 17 cells for the profile scene (16 passes now)."""
    import lagrangian.moving_mesh as mm
    assert mm.SHOCK_VISCOSITY_DEFAULTS["dissipative"] == 1.0 and mm.SHOCK_VISCOSITY_DEFAULTS["paper"] == 0.0
    data, _ = REGRESSIONS[case]
    for cells in (8, 12, 16, 20, 24, 32, 48):
        fuzz_one("lagrangian", data, cells, {"viscosity_form": "dissipative"}, energy=True)
        fuzz_one("lagrangian", data, cells, {"shock_viscosity": 0.5}, energy=False)
    scene = sh.scene_from_dict(data, source="<fuzz>")
    # the control with session 8-12's friction_form "dual": with the session-13 default "released" the profile
    # scene passes without the shock viscosity at 17 cells too (alternation 4, "dual" 6)
    res = _solve("lagrangian")(scene, 20 if case == "chute-cap-rear-bore" else 17, t_end=T_FUZZ,
                               viscosity_form="dissipative", shock_viscosity=0.0, friction_form="dual")
    assert max(inv.oscillation(x, h, OSC_REL)[1] for x, h in zip(res.x, res.h)) > OSC_ALTERNATION
    assert res.info["shock_viscosity"] == 0.0


@pytest.mark.parametrize("case", ["chute-cap-runout-wiggle", "chute-cap-delta-phi-wiggle"])
def test_shock_viscosity_closes_paper_form_runout_wiggles(case):
    """F34 (stress_findings.md, session-11 addendum): two caps on the 20 deg chute whose front parts slow in
    the run-out while the rear still comes down (delta 7.5 deg; delta = phi = 15 deg, so K is constant). In
    the paper form (mu = 0.02 alone) h rings over 6 cells at 12-19 cells; with the dissipative form's
    shock viscosity (c_q = 0.5) the paper form passes every invariant, the energy too, at 8-48 cells. The
    paper form's default stays the published scheme (its strict xfails). Measured (session 11),
    alternation at 8 / 12 / 16 / 18 / 19 / 20 / 24 / 32 / 48 cells: runout wiggle c_q = 0 4 / 6 / 6 / 5 / 6 /
    4 / 4 / 4 / 3, 0.5 3 / 4 / 4 / 4 / 4 / 4 / 3 / 2 / 2; delta-phi wiggle 0 5 / 5 / 6 / 6 / 6 / 5 / 4 / 4 /
    3, 0.5 4 / 3 / 3 / 4 / 3 / 3 / 2 / 2 / 2."""
    data, own = REGRESSIONS[case]
    for cells in (8, 12, 16, 20, 24, 32, 48):
        fuzz_one("lagrangian", data, cells, {"shock_viscosity": 0.5}, energy=True)
    scene = sh.scene_from_dict(data, source="<fuzz>")
    res = _solve("lagrangian")(scene, own, t_end=T_FUZZ)
    assert res.info["shock_viscosity"] == 0.0
    assert max(inv.oscillation(x, h, OSC_REL)[1] for x, h in zip(res.x, res.h)) > OSC_ALTERNATION


def test_dual_friction_releases_the_stagnation_point():
    """F34 session-9 addendum (stress_findings.md): ``plane-cap-spread-wiggle`` with a constant friction of
    3.75 deg: the cap spreads on the 5 deg plane, its rear upslope. Under Coulomb's rule at the boundary
    (``friction_form="node"``) the boundary at the stagnation point (u_j = 0 between half-cells moving
    apart) is held as if its whole dual cell were at rest, the strains beside it jump, and h keeps the
    pattern: the second difference alternates over 8 cells at 12 cells. ``"dual"`` (the dissipative default in sessions 9-12:
    the mean kinetic friction of the dual cell where u changes sign inside it) passes every invariant at
    8-48 cells. Measured (session 9), alternation at 8 / 12 / 16 / 20 / 24 / 32 / 48 cells: node 5 / 8 / 7 /
    6 / 4 / 3 / 2, dual 4 / 4 / 4 / 4 / 4 / 3 / 2. (The regression scene itself, with its variable friction,
    still fails at 16 cells: its strict xfail.)"""
    data, _ = REGRESSIONS["plane-cap-spread-wiggle"]
    variant = {**data, "material": {**data["material"], "bed_friction_deg": 3.75},
               "effects": {k: v for k, v in data["effects"].items() if k != "variable_friction"}}
    for cells in (8, 12, 16, 20, 24, 32, 48):
        fuzz_one("lagrangian", variant, cells, {"viscosity_form": "dissipative", "friction_form": "dual"}, energy=True)
    solve = _solve("lagrangian")
    scene = sh.scene_from_dict(variant, source="<fuzz>")
    res = solve(scene, 12, t_end=T_FUZZ, viscosity_form="dissipative", friction_form="node")
    assert max(inv.oscillation(x, h, OSC_REL)[1] for x, h in zip(res.x, res.h)) > OSC_ALTERNATION
    # session 13: the dissipative default is "released" ("dual" and the partly held dual cell where the held
    # region shrinks), test_released_dual_cell_default; session 14: "swept" ("released" and, where a boundary
    # reverses within the update, the dual cell's friction over the update), test_swept_friction_reversal
    assert solve(scene, 8, t_end=0.5, viscosity_form="dissipative").info["friction_form"] == "swept"


def test_dual_friction_closes_paper_form_stretch_wiggle():
    """``plane-arc-cap-stretch-wiggle`` (session 12 diagnosis): a cap on the 20 deg plane, frictionless at its
    front, 15 deg at its rear, eps 1. Its rear spreads upslope while the front runs away, and in the paper form
    (Coulomb's rule at the boundary, ``friction_form="node"``) the boundary at the stagnation point is held as
    if its whole dual cell were at rest: h rings over 6 cells at 17 cells, as in ``plane-cap-spread-375``.
    With the dissipative form's ``friction_form="dual"`` the paper form passes every invariant, the energy
    too, at 8-48 cells. The paper form keeps the published rule (its strict xfail). Measured (session 12),
    alternation at 8 / 12 / 16 / 17 / 18 / 19 / 20 / 24 / 32 / 48 cells: node 5 / 5 / 4 / 6 / 5 / 4 / 4 / 4 / 2 /
    2, dual 3 / 3 / 3 / 2 / 3 / 2 / 2 / 2 / 2 / 2."""
    data, own = REGRESSIONS["plane-arc-cap-stretch-wiggle"]
    for cells in (8, 12, 16, 17, 20, 24, 32, 48):
        fuzz_one("lagrangian", data, cells, {"friction_form": "dual"}, energy=True)
    scene = sh.scene_from_dict(data, source="<fuzz>")
    res = _solve("lagrangian")(scene, own, t_end=T_FUZZ)
    assert res.info["friction_form"] == "node"
    assert max(inv.oscillation(x, h, OSC_REL)[1] for x, h in zip(res.x, res.h)) > OSC_ALTERNATION


#: a cap on the 5 deg plane that friction holds (delta 7.5), eps 0.3: a campaign find of session 11 (seed 1203,
#: after 435 runs) with friction_form="partly_held", which "dual" passes at 16-24 (F36 session-11 addendum)
PARTLY_HELD_CREEP_CAP = _case(_plane_bed(5.0), 7.5, 15.0, ("cap", 0.0, 1.0, 1.0), "active-passive", eps=0.3)
#: a box on the 5 deg plane, friction 0 deg at the front and 15 at the rear, eps 0.3: a campaign find of session 12
#: (seed 1346, after 410 runs) with friction_form="partly_held" as the default, which "dual" passes at 8-48
PARTLY_HELD_BOX = _case(_plane_bed(5.0), 0.0, 15.0, ("box", 0.0, 2.0, 1.0), "active-passive", eps=0.3,
                        variable_friction={"front_deg": 0.0, "rear_deg": 15.0})


def test_partly_held_dual_cell_option():
    """F36 session-11 addendum (stress_findings.md): the held region of a spreading cap shrinks by whole dual
    cells, and its release edge comes late: the held cell is a frozen wedge, and the central difference of the
    cells' means holds the edge boundary until the draining cell's mean has fallen to the held cell's.
    ``friction_form="partly_held"`` (an option: at a release edge the held half of the dual cell in static
    balance, the boundary driven by the moving half, with the pressure from the held wedge's face) passes F36's
    two scenes and ``plane-cap-spread-wiggle`` at their 16 cells (every invariant), where ``"dual"`` fails (their
    strict xfails). It is not the default: on a cap whose front creeps to rest on a bed that holds it, the face
    extrapolated through the cap's top drives the edge boundary on (a stopping edge read as a release edge), the
    edge stick-slips and h alternates over 6 cells at 16 cells, where ``"dual"`` passes. Measured (session 11),
    alternation at 8 / 12 / 16 / 17 / 18 / 19 / 20 / 21 / 22 / 23 / 24 / 32 / 48 cells, dual -> partly_held:
    held-between-movers 4 4 6 6 6 6 6 8 8 8 8 6 4 -> 4 6 4 4 6 5 4 4 6 6 4 4 3; rear-rest-chain 4 5 7 7 7 8 6 6 5 5 5
    4 2 -> 4 5 5 6 4 4 4 6 6 6 4 4 2; spread-wiggle 2 5 6 5 5 5 5 5 5 5 4 3 2 -> 2 3 4 4 3 4 4 4 3 4 4 2 2; the
    creeping cap 3 3 3 3 3 3 2 2 2 2 2 2 0 -> 2 4 6 4 4 5 5 4 4 3 2 2 0."""
    options = {"viscosity_form": "dissipative", "friction_form": "partly_held"}
    for case in ("plane-cap-held-between-movers", "plane-cap-rear-rest-chain", "plane-cap-spread-wiggle"):
        data, cells = REGRESSIONS[case]
        fuzz_one("lagrangian", data, cells, options, energy=True)
    fuzz_one("lagrangian", PARTLY_HELD_CREEP_CAP, 16, {"viscosity_form": "dissipative", "friction_form": "dual"},
             energy=True)
    scene = sh.scene_from_dict(PARTLY_HELD_CREEP_CAP, source="<fuzz>")
    # the control at session 11's c_q = 0.5: with the session-12 default c_q = 1.0 partly_held passes the creeping
    # cap at 16 cells too (4; /work/notes/lag13.md, not yet measured at 17-24)
    res = _solve("lagrangian")(scene, 16, t_end=T_FUZZ, **options, shock_viscosity=0.5)
    assert max(inv.oscillation(x, h, OSC_REL)[1] for x, h in zip(res.x, res.h)) > OSC_ALTERNATION
    # session 12: why it stays an option with c_q 1.0 (lagrangian.moving_mesh, The partly held dual cell)
    fuzz_one("lagrangian", PARTLY_HELD_BOX, 16, {"viscosity_form": "dissipative", "friction_form": "dual"},
             energy=True)
    res = _solve("lagrangian")(sh.scene_from_dict(PARTLY_HELD_BOX, source="<fuzz>"), 16, t_end=T_FUZZ, **options)
    assert max(inv.oscillation(x, h, OSC_REL)[1] for x, h in zip(res.x, res.h)) > OSC_ALTERNATION


def test_released_dual_cell_default():
    """F36 session-13 addendum (stress_findings.md): ``friction_form="released"``, the dissipative default of
    session 13 (since session 14 ``"swept"``, which is ``"released"`` but at a boundary reversing within the
    update: test_swept_friction_reversal; this test runs the default), takes ``"partly_held"``'s reading only at the release edges where the held region shrinks (the
    mover left rest beside the held boundary, the held boundary came to rest from the other direction, or the
    mover speeds up away from it), not at a stopping edge, where a deposit grows towards the mover. Asserted:
    it passes every invariant on the F36 family's scenes where ``"dual"`` (the default of sessions 9-12) fails
    (the control), at their own resolutions and, for those it closes at every one, at 16-24 cells; and on the
    two campaign finds against ``"partly_held"`` (the creeping cap of seed 1203 and the box of seed 1346) at
    16-24, where ``"partly_held"`` fails the box (the control). Measured (session 13), alternation at 8 / 12 /
    16-24 / 32 / 48 cells, dual -> released: spread-wiggle 2 5 6 5 5 5 5 5 5 5 4 3 2 -> 2 3 4 4 3 4 4 4 3 4 4 2 2;
    spread-eps05 4 4 6 6 6 6 6 4 6 6 4 3 2 -> 4 4 4 4 3 4 4 4 3 3 3 3 2; box-slump-held-wiggle 4 5 7 3 6 3 5 3 4 4 4
    3 2 -> 3 3 3 3 3 4 3 4 3 3 3 3 3; held-between-movers 4 4 6 6 6 6 6 8 8 8 8 6 4 -> 4 6 4 4 6 5 4 4 6 6 4 4 3
    (failing at 18, 22, 23: the strict xfail of its 18-cell variant); rear-rest-chain 4 5 7 7 7 8 6 6 5 5 5 4 2 -> 4
    5 5 6 4 4 4 6 6 6 4 4 2 (17, 21-23: its 17-cell variant); the box 2 2 2 2 2 2 2 2 2 2 2 0 0 -> 2 2 2 3 2 2 2 3 2
    2 4 0 0 (partly_held 4 6 6 5 7 5 6 6 6 8 7 6 3)."""
    dissipative = {"viscosity_form": "dissipative"}
    solve = _solve("lagrangian")
    # session 14: the default is "swept", which is "released" but where a boundary reverses within the update
    assert solve(sh.scene_from_dict(PARTLY_HELD_BOX, source="<fuzz>"), 8, t_end=0.5,
                 **dissipative).info["friction_form"] == "swept"

    def alternation(data, cells, **options):
        res = solve(sh.scene_from_dict(data, source="<fuzz>"), cells, t_end=T_FUZZ, **dissipative, **options)
        return max(inv.oscillation(x, h, OSC_REL)[1] for x, h in zip(res.x, res.h))

    for case in ("plane-cap-spread-wiggle", "plane-cap-spread-eps05", "plane-box-slump-held-wiggle",
                 "plane-cap-held-between-movers", "plane-cap-rear-rest-chain", "chute-profile-held-rear-bore"):
        data, own = REGRESSIONS[case]
        fuzz_one("lagrangian", data, own, dissipative, energy=True)
        assert alternation(data, own, friction_form="dual") > OSC_ALTERNATION, case
    for case in ("plane-cap-spread-wiggle", "plane-cap-spread-eps05", "plane-box-slump-held-wiggle"):
        for cells in range(16, 25):
            fuzz_one("lagrangian", REGRESSIONS[case][0], cells, dissipative, energy=True)
    for cells in range(16, 25):
        fuzz_one("lagrangian", PARTLY_HELD_BOX, cells, dissipative, energy=True)
        fuzz_one("lagrangian", PARTLY_HELD_CREEP_CAP, cells, dissipative, energy=True)
    assert alternation(PARTLY_HELD_BOX, 16, friction_form="partly_held") > OSC_ALTERNATION


#: every resolution the drag-form tests run: the fuzz's 16-24 and 8 / 12 / 14 / 28 / 32 / 40 / 48 around it
DRAG_CELLS = (8, 12, 14, *range(16, 25), 28, 32, 40, 48)


@pytest.mark.parametrize("case", ["plane-box-drag-head", "arc-box-drag-head", "plane-profile-drag-head",
                                  "arc-profile-drag-head", "arc-box-drag-head-26", "plane-profile-drag-head-18-20"])
def test_limited_drag_closes_f34_drag_heads(case):
    """F34 session-15 and session-16 addenda (stress_findings.md, helpers lagd16, lagd17): ``drag_form="limited"``,
    the dissipative default since session 16. A frictionless release with drag and nearly no pressure (eps 0.01)
    runs at the drag-balanced speed u = f(h), rising with h, so h obeys a kinematic wave that runs downstream
    relative to the material. The centred drag (the published reading, main's before session 16) reads the
    thickness of the boundary's two cells: a centred (dispersive) reading of that wave, which leaves an odd-even
    head at the front (alternation 6 at 12-16 cells). The limited form reads the upstream cell at an extremum or
    kink of h (the head) and the centred one where h is monotone (session 16: up to a cell-to-cell ratio of 4,
    and next to a margin). Asserted: the default is "limited"; every invariant at 8, 12, 14, 16-24, 28, 32, 40, 48
    cells with it (the cure), and the centred drag failing the alternation bound at the scene's own resolution
    (the control). Measured, alternation at 8 / 12 / 14 / 16-24 / 28 / 32 / 40 / 48 cells, centred -> limited
    (session 16's): plane-box 6 6 6 6 6 6 6 5 5 5 5 5 4 4 3 2 -> 2 at every one (0 at 48); arc-box 5 6 6 6 5 5 5 5 5
    5 5 4 4 4 4 3 -> 4 4 4 4 4 4 4 4 4 4 4 4 4 3 3 3; plane-profile 5 6 6 6 5 5 5 4 4 4 4 4 4 3 3 2 -> 4 4 4 4 4 3
    3 3 4 4 4 4 4 4 3 3; arc-profile (seed 1702) 4 5 5 6 6 5 5 5 5 4 4 4 3 3 3 3 -> 4 3 3 3 3 3 3 3 2 2 2 3 3 2 2 2;
    arc-box-26 (seed 1703) 6 6 6 6 5 5 5 5 5 5 5 5 4 4 2 2 -> 2 at every one (0 at 48); plane-profile-18-20 (seed
    1704) 4 3 3 4 3 4 3 6 3 4 3 3 3 3 2 3 -> 4 3 3 4 3 4 3 4 3 4 3 3 3 3 2 2."""
    dissipative = {"viscosity_form": "dissipative"}
    solve = _solve("lagrangian")
    data, own = REGRESSIONS[case]
    assert solve(sh.scene_from_dict(data, source="<fuzz>"), 8, t_end=0.5, **dissipative).info["drag_form"] == "limited"
    for cells in DRAG_CELLS:
        fuzz_one("lagrangian", data, cells, dissipative, energy=True)
    res = solve(sh.scene_from_dict(data, source="<fuzz>"), own, t_end=T_FUZZ, **dissipative, drag_form="centred")
    assert max(inv.oscillation(x, h, OSC_REL)[1] for x, h in zip(res.x, res.h)) > OSC_ALTERNATION


@pytest.mark.parametrize("case,cells", [
    ("chute-cap-drag-tail-18", DRAG_CELLS),
    # main (the centred drag) fails it at 19-21 (chute-cap-runout-drag-wiggle-20, a strict xfail: the K switch)
    ("chute-cap-runout-drag-wiggle", (8, 12, 14, 16, 17, 18, 22, 23, 24, 28, 32, 40, 48))])
def test_limited_drag_keeps_the_rear_tails(case, cells):
    """F34 session-16 addendum (stress_findings.md, helper lagd17): the limited drag takes the centred reading in a
    rear tail. Session 15's weight (van Leer's of theta itself, h = 0 beyond a margin) read a tail whose cells
    thicken by a factor ~3 from one to the next (theta = 1 / 3) half-way to the thinner upstream cell: O(1) more
    drag in every tail. It failed ``chute-cap-drag-tail-18`` at 18 cells (6: the drag-balanced tail slides off
    the 25 deg slope into the held deposit, whose rear cell froze thinner) and ``chute-cap-runout-drag-wiggle``
    at 24 (6), both of which the centred drag passes. Asserted: every invariant with the default at the
    resolutions the centred drag passes (at 8 / 12 / 14 / 16-24 / 28 / 32 / 40 / 48). Measured, session 15's
    weight -> session 16's: drag tail 2 4 2 4 4 6 3 4 4 4 2 4 3 3 3 3 -> 4 2 2 2 4 4 2 2 4 4 2 2 3 2 3 3 (the
    centred drag's figures, identical); run-out wiggle 3 2 2 2 2 2 2 2 2 3 2 6 4 3 4 2 -> 3 4 4 3 3 3 6 6 6 4 3 3 4
    3 4 3 (centred 3 4 4 3 3 3 6 6 6 2 4 3 4 3 3 3)."""
    data = REGRESSIONS[case][0]
    for n in cells:
        fuzz_one("lagrangian", data, n, {"viscosity_form": "dissipative"}, energy=True)


def test_swept_friction_reversal():
    """F34 session-14 addendum (stress_findings.md, helper lagr15): ``friction_form="swept"``, the dissipative
    default since session 14. A pile that climbs a counter-slope and reverses decelerates nearly as a block
    (drive ~ -0.24, R ~ 0.03-0.05, du ~ 0.015 per cell at 18 cells) with the step at the output spacing (0.12),
    so the sign change of u crosses about two boundaries per update, and each boundary it crosses took a
    friction impulse wrong by up to 2 R dt (the stopping rule's resistance of the final direction over the whole
    update, or a stop at 0; the dual cell's mean sign of the start held for the whole update) by the phase of
    the crossing in the step: h alternated over 7-9 cells. ``"swept"`` gives such a boundary (drive beyond R,
    reversing within the update) the mean of sgn(u) over its dual cell and over the update. Asserted: every
    invariant on both reversal scenes at 16-24 cells (the cure), and ``"released"`` (the session-13 default)
    failing them at 18 and 16 cells (the control). Measured, alternation at 8 / 12 / 16-24 / 32 / 48 cells,
    released -> swept: reversal-dual-wiggle 2 2 3 3 7 2 9 5 2 5 4 5 2 -> 2 at every one; climb-reversal-wiggle
    2 2 7 5 2 6 7 3 2 2 2 2 2 -> 2 at every one."""
    dissipative = {"viscosity_form": "dissipative"}
    solve = _solve("lagrangian")

    def alternation(data, cells, **options):
        res = solve(sh.scene_from_dict(data, source="<fuzz>"), cells, t_end=T_FUZZ, **dissipative, **options)
        return max(inv.oscillation(x, h, OSC_REL)[1] for x, h in zip(res.x, res.h))

    for case, control in (("profile-box-reversal-dual-wiggle", 18), ("profile-box-climb-reversal-wiggle", 16)):
        data = REGRESSIONS[case][0]
        for cells in range(16, 25):
            fuzz_one("lagrangian", data, cells, dissipative, energy=True)
        assert alternation(data, control, friction_form="released") > OSC_ALTERNATION, case


@pytest.mark.parametrize("cells", [18, 48, 96, 192])
def test_box_slump_energy_does_not_rise_at_any_resolution(cells):
    """F19 (stress_findings.md): the slumping box front, Lagrangian with the dissipative viscosity. With the
    margin masses m/4 of the margin closure (lagrangian._kernels.nodal_masses_np) the corrected energy never
    rises (measured 0 at 18 ... 192 cells); with m/2 it rose by 6.7e-2, 0.24, 0.22 of the energy released at
    18, 48, 96 cells. The paper's viscosity passes at 18 cells and gains at 48 and more (F14: 3.5e-2, 0.21,
    0.45 at 48, 96, 192), which is its own property, not the margin's."""
    data, _ = REGRESSIONS["box-slump"]
    scene = sh.scene_from_dict(data, source="<fuzz>")
    res = _solve("lagrangian")(scene, cells, t_end=T_FUZZ, viscosity_form="dissipative")
    inv.check_finite(res)
    inv.check_mass(res, scene)
    rise, scale, summary = inv.energy_rise(res, scene, "eq3")
    assert scale > 1e-3, summary
    assert rise <= ENERGY_C / cells * scale, (rise / scale, summary)


@pytest.mark.parametrize("cells", [16, 24])
def test_small_cap_energy_rise_is_the_margin_cells_potential(cells):
    """``wall-frictionless-rear-small-cap``, dissipative form (session 12, lag13): what the suite's energy saw
    rise was the difference of two potentials of the margin cells, not energy the scheme makes. The suite put
    each cell's mass at its centre, ``sum m_i Z(x_i)``; the scheme's gravity acts on the lumped masses at the
    boundaries (M_0 = m_0 / 4, ...), whose potential is ``sum M_j Z(x_j)``. On a plane the two differ by
    exactly ``sin zeta (m_0 dl_0 - m_{n-1} dl_{n-1}) / 4``. The frictionless rear margin runs up the slope and
    back (its cell 0.0469 -> 0.0685 long at 16 cells) while the front is held, so the centre reading rises by
    m_0 sin zeta dl_0 / 4 against the scheme's: 1.32e-6 at 16 cells, 10.5 times the 1.25e-7 released. Since
    session 12 the suite reads a Lagrangian result's potential with the lumped masses, as it reads its kinetic
    energy (savage_hutter.energy). Asserted: the suite's potential is the lumped one, the centre reading
    differs from it by the formula and would fail the bound, and the suite's rise is within it (measured
    1.0e-5 of the released at 16 cells, 0 at 20-48)."""
    data, _ = REGRESSIONS["wall-frictionless-rear-small-cap"]
    scene = sh.scene_from_dict(data, source="<fuzz>")
    res = _solve("lagrangian")(scene, cells, t_end=T_FUZZ, viscosity_form="dissipative")
    budget = energy_budget(res, scene, "eq3")
    rise, scale, summary = inv.energy_rise(res, scene, "eq3", budget=budget)
    assert rise <= ENERGY_C / cells * scale, (rise / scale, summary)
    edges = np.asarray(res.info["edges"])
    lumped = np.asarray(res.info["nodal_masses"])
    _, z = scene.bed.xy(edges.ravel())
    v_lumped = (z.reshape(edges.shape) * lumped).sum(axis=1)
    np.testing.assert_allclose(budget.series.potential, v_lumped, rtol=0.0, atol=1e-15)
    dl = np.diff(edges, axis=1)
    m = res.h * dl
    v_centres = np.array([np.sum(mk * scene.bed.xy(np.asarray(xk))[1]) for mk, xk in zip(m, res.x)])
    sz = math.sin(math.radians(data["bed"]["slope_deg"]))
    np.testing.assert_allclose(v_centres - v_lumped, sz * (m[:, 0] * dl[:, 0] - m[:, -1] * dl[:, -1]) / 4.0,
                               rtol=0.0, atol=1e-15)
    centres = budget.corrected - v_lumped + v_centres
    centres_rise = float(np.max(centres - np.minimum.accumulate(centres)))
    assert centres_rise > ENERGY_C / cells * scale, (centres_rise / scale, summary)


def test_energy_pressure_closes_f32():
    """F32 (stress_findings.md): a frictionless box through a valley, K = 1, the dissipative viscosity.
    Eq. (11)'s pressure difference at the two boundaries next to the margins is not -dP/dxi of the
    pressure energy (it leaves beta (h_0 - h_1) h_0 / 4 on a uniform mesh), so the pressure forces do not
    sum to zero and do work on the moving pile: its energy rises by ~0.21/cells of the energy in motion.
    With ``pressure_form="energy"`` (-dP/dxi over the lumped masses) it stays within ENERGY_C / cells;
    since session 8 that is the dissipative form's default (``pressure_form=None``), asserted here too.
    Measured (session 7), rise / energy in motion at 8 / 16 / 32 cells: paper pressure 2.68e-2 / 1.33e-2 /
    6.9e-3, energy pressure 2.03e-2 / 7.5e-3 / 2.0e-3."""
    data, _ = REGRESSIONS["valley-box-isotropic"]
    scene = sh.scene_from_dict(data, source="<fuzz>")
    solve = _solve("lagrangian")
    rises = {}
    for cells, pform in ((8, "energy"), (16, "energy"), (32, "energy"), (16, "paper")):
        res = solve(scene, cells, t_end=T_FUZZ, viscosity_form="dissipative", pressure_form=pform)
        rise, scale, _ = inv.energy_rise(res, scene, "eq3")
        rises[cells, pform] = rise / scale
    default = solve(scene, 16, t_end=T_FUZZ, viscosity_form="dissipative")
    assert default.info["pressure_form"] == "energy"
    rise, scale, _ = inv.energy_rise(default, scene, "eq3")
    assert rise / scale == rises[16, "energy"]
    print(f"\n[fuzz] valley-box-isotropic, dissipative, energy rise: {rises}")
    assert rises[16, "paper"] > ENERGY_C / 16
    for (cells, pform), r in rises.items():
        if pform == "energy":
            assert r <= ENERGY_C / cells, (cells, r)


def test_paper_viscosity_gains_energy_on_a_frictionless_chute():
    """F14 (stress_findings.md): with nothing to dissipate, the paper's viscosity (the default form)
    gains energy at every resolution, the dissipative stress form does not. Pins the property the
    docs state (measured in session 1: +5.41e-2 / 5.36e-2 / 5.35e-2 of the energy in motion at 8 / 32 /
    128 cells; dissipative 4.5e-3 / 0 / 0)."""
    data, cells = REGRESSIONS["frictionless-chute"]
    scene = sh.scene_from_dict(data, source="<fuzz>")
    solve = _solve("lagrangian")
    rises = {}
    for form in ("paper", "dissipative"):
        res = solve(scene, 32, t_end=T_FUZZ, viscosity_form=form)
        rise, scale, _ = inv.energy_rise(res, scene, "eq3")
        rises[form] = rise / scale
    print(f"\n[fuzz] frictionless chute, 32 cells, energy rise: {rises}")
    assert rises["paper"] > 1e-2
    assert rises["dissipative"] <= ENERGY_C / 32


def _profiles(h):
    """A Result-like object with one output per row of h, on a uniform grid of unit spacing."""
    h = np.atleast_2d(np.asarray(h, float))
    x = np.broadcast_to(np.arange(h.shape[1], dtype=float), h.shape)
    return type("Profiles", (), {"t": np.arange(h.shape[0], dtype=float), "x": x, "h": h})()


def _fuzz_oscillation(res):
    return inv.check_oscillation(res, OSC_CHANGES, "synthetic", max_alternation=OSC_ALTERNATION, rel=OSC_REL,
                                 per_wet=OSC_PER_WET)


def test_fuzz_oscillation_invariant_tells_resolved_humps_from_grid_scale_modes():
    """The fuzz's oscillation invariant (OSC_*): humps resolved with 20 cells per wavelength over 200 wet
    cells (20 sign changes: more than OSC_CHANGES, what the fuzz bounded before session 7) pass; the same
    film with a wavelength of 10 cells (40 changes > 200 / 8) fails on the count; an odd-even mode of
    amplitude 2 % over 8 cells of a smooth cap fails on the alternation, as does a 4-cell-wavelength mode over
    the whole film."""
    i = np.arange(200)
    changes, alternation = _fuzz_oscillation(_profiles(1.0 + 0.3 * np.sin(2 * np.pi * (i + 0.25) / 20.0)))
    assert changes > OSC_CHANGES and alternation <= 2
    with pytest.raises(inv.InvariantError, match="sign changes"):
        _fuzz_oscillation(_profiles(1.0 + 0.3 * np.sin(2 * np.pi * (i + 0.25) / 10.0)))
    cap = np.clip(1.0 - ((i - 100) / 60.0) ** 2, 0.0, None)
    assert _fuzz_oscillation(_profiles(cap))[1] == 0
    mode = cap + np.where((i >= 90) & (i < 98), 0.02 * (-1.0) ** i, 0.0)
    with pytest.raises(inv.InvariantError, match="alternates over"):
        _fuzz_oscillation(_profiles(mode))
    with pytest.raises(inv.InvariantError, match="sign changes"):
        _fuzz_oscillation(_profiles(1.0 + 0.3 * np.sin(2 * np.pi * (i + 0.5) / 4.0)))


def test_dual_stop_k_option_stops_the_slump():
    """Session 15 (lags16; stress_findings.md F35 session-15 addendum): ``plane-box-slump-stop-wiggle`` (campaign
    seed 1642), a box (eps 0.5, active-passive, delta 15, phi 30) on the 5 deg plane that friction stops. 64-144
    cells come to rest at t ~ 4.5-5. On 8-48 cells with the default ``k_form="dual_update"`` the front half,
    creeping to rest (u ~ 1e-3, the drive with K_act 0.255 against R = 0.267 at 16 cells), restarts: a stopping
    boundary's node K reads its neighbours' stopping noise as compression (u_12 - u_10 = -6e-4 at boundary 11,
    t = 4.13: K_pass, 5.9 x K_act, drive 1.07), a chain of restarts follows, boundary 15 reaches 0.31, and the
    pile creeps on past t = 12 with a grid-scale pattern of u and h (alternation 6 at 16 and 17 cells; its strict
    xfail). ``k_form="dual_stop"``, an option, takes the set-valued K where the dual cell stops. Asserted: every
    invariant at 8, 12, 16-24, 32 and 48 cells with the option, the pile at rest by t = 6 at 16 cells, and the
    default still moving at t = 12 (the control). Measured, alternation at 8 / 12 / 16-24 / 32 / 48 cells:
    default 5 5 6 6 4 5 5 5 2 4 4 3 4, the option 2 2 2 2 2 2 3 2 2 2 2 2 2. Not the default: pluss87 (implicit,
    dissipative) does not come to rest at 3200 cells by t = 120 with it (max |u| 2.7e-6)."""
    data, own = REGRESSIONS["plane-box-slump-stop-wiggle"]
    opts = {"viscosity_form": "dissipative", "k_form": "dual_stop"}
    for cells in (8, 12, *range(MIN_CELLS, 25), 32, 48):
        fuzz_one("lagrangian", data, cells, opts, energy=True)
    scene = sh.scene_from_dict(data, source="<fuzz>")
    res = _solve("lagrangian")(scene, own, t_end=T_FUZZ, **opts)
    assert res.info["k_form"] == "dual_stop"
    assert res.info["reason"] == "at rest"
    at6 = int(np.argmin(np.abs(np.asarray(res.t) - 6.0)))
    assert np.all(np.asarray(res.info["u_edges"][at6]) == 0.0)
    res = _solve("lagrangian")(scene, own, t_end=T_FUZZ, viscosity_form="dissipative")
    assert res.info["k_form"] == "dual_update"
    assert np.max(np.abs(res.info["u_edges"][-1])) > 0.05
