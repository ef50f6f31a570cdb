"""Both solvers against exact solutions through comparisons.convergence, at small sizes.

The same functions draw the convergence figure (``python -m comparisons.convergence``), so the figure
and these tests cannot drift apart. Targets: a smooth solution (the parabolic cap) converges at order
1.5 or better in L1 (issues 3 and 4); solutions with a discontinuity or a kink (a shock, a dry front)
converge at first order in L1 at best, so at least 0.8 over these sizes.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from comparisons import convergence as cv

CELLS = (100, 200, 400)


def test_shock_exact_solution_satisfies_the_jump_conditions_and_conserves_mass():
    scene = cv.shock_scene()
    ex = cv.ShockUpSlope.from_scene(scene)
    hs, us, s = ex.h_star, ex.u_star, ex.shock_speed
    # Rankine-Hugoniot: mass and momentum (falling frame, the thin layer at rest)
    assert s * (hs - ex.h_l) == pytest.approx(hs * us, rel=1e-12)
    assert s * hs * us == pytest.approx(hs * us * us + 0.5 * ex.beta * (hs * hs - ex.h_l ** 2), rel=1e-10)
    # a shock that runs up the slope, and the exact solution holds past the comparison time
    assert s < 0.0 and float(ex.shock(4.0)) < ex.step
    assert ex.t_valid > cv.CASES["shock"].t
    x = np.linspace(0.0, scene.bed.end, 400_001)
    for t in (0.5, 4.0):
        h = ex.h(x, t)
        assert np.trapezoid(h, x) == pytest.approx(scene.release.volume, rel=1e-5)
        # continuous except at the shock
        jumps = np.nonzero(np.abs(np.diff(h)) > 1e-3)[0]
        assert jumps.size == 1 and abs(x[jumps[0]] - float(ex.shock(t))) < 1e-3


def _table(res):
    return [(r["cells"], r["l1"], r["position"]) for r in res["rows"]]


def _orders(case, solver, options):
    res = cv.study(case, solver, options, CELLS)
    assert all(r["status"] == "ok" for r in res["rows"]), [r["error"] for r in res["rows"]]
    l1 = [r["l1"] for r in res["rows"]]
    assert all(math.isfinite(e) and e > 0 for e in l1)
    return res


@pytest.mark.parametrize("solver, options", [
    ("lagrangian", {"mu": 0.0}),
    ("eulerian", {"scheme": "nt", "limiter": "minmod"}),
    ("eulerian", {"scheme": "kt", "limiter": "minmod"}),
])
def test_cap_converges_at_order_one_and_a_half(solver, options):
    """The issues' target for the smooth cap: order 1.5 of the L1 error over the whole pile.

    Eulerian, minmod, 100/200/400 cells (with the wet/dry margin reconstruction, eulerian._kernels
    _hslope/_wedge): L1/volume kt 8.98e-4, 2.51e-4, 6.79e-5 (fitted order 1.86), nt 6.38e-4, 1.89e-4,
    5.21e-5 (1.81); front error kt 1.4e-2, 6.0e-3, 2.4e-3, nt 4.3e-3, 1.8e-3, 5.9e-4. Before it (the
    minmod slope against the dry side): kt 1.36, nt 1.17 - the margins held the order back.
    """
    res = _orders("cap", solver, options)
    errs = [r["position"] for r in res["rows"]]
    assert errs[-1] < errs[0], errs  # the front converges
    assert res["fitted_order_l1"] >= 1.5, _table(res)


@pytest.mark.parametrize("solver, options", [
    ("lagrangian", {"mu": 0.0}),
    ("eulerian", {"scheme": "nt", "limiter": "minmod"}),
    ("eulerian", {"scheme": "kt", "limiter": "minmod"}),
])
def test_cap_interior_converges_at_second_order(solver, options):
    """Inside the pile (|xi - x0| < g/2), away from the margins, both schemes are second order."""
    res = _orders("cap", solver, options)
    assert res["fitted_order_l1_core"] >= 1.9, [(r["cells"], r["l1_core"]) for r in res["rows"]]


@pytest.mark.parametrize("case, solver, options", [
    ("dambreak", "lagrangian", {"mu": 0.0}),
    ("dambreak", "eulerian", {"scheme": "nt", "limiter": "minmod"}),
    ("dambreak", "eulerian", {"scheme": "kt", "limiter": "minmod"}),
    ("shock", "eulerian", {"scheme": "nt", "limiter": "minmod"}),
    ("shock", "eulerian", {"scheme": "kt", "limiter": "minmod"}),
])
def test_discontinuous_cases_converge_at_first_order(case, solver, options):
    res = _orders(case, solver, options)
    assert res["fitted_order_l1"] >= 0.8, _table(res)
    if case == "shock":
        # the captured shock is within two cells of the jump conditions' position at the finest size
        dx = (cv.shock_scene().release.length) / CELLS[-1]
        assert res["rows"][-1]["position"] < 2 * dx


def test_the_lagrangian_shock_with_viscosity_converges_to_a_smeared_shock_not_the_exact_one():
    """mu = 0.02 is a fixed viscosity: the L1 error levels off instead of falling (what the table shows)."""
    res = _orders("shock", "lagrangian", {"mu": 0.02})
    l1 = [r["l1"] for r in res["rows"]]
    assert l1[-1] > 0.5 * l1[0]
