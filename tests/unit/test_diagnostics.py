"""savage_hutter.diagnostics: the health of a result, each concern raised by a defect made on purpose."""

from __future__ import annotations

import math

import numpy as np
import pytest

import savage_hutter as sh
from savage_hutter import diagnostics as d

eulerian = pytest.importorskip("eulerian")


def _copy(res, cells=None, **arrays):
    """A copy of a result with some arrays replaced (copied first, so the cached result stays intact)."""
    fields = {k: np.array(getattr(res, k), copy=True) for k in ("t", "x", "h", "u", "front", "rear", "mass", "mass_out")}
    fields.update(arrays)
    return sh.Result(**fields, seconds=res.seconds, solver=res.solver, cells=cells or res.cells,
                     stop_time=res.stop_time, info=dict(res.info))


@pytest.fixture(scope="module")
def isotropic_cap():
    """pluss87 with isotropic pressure (K = 1 constant: the energy is judged), solved to rest in the run-out."""
    scene = sh.load_scene("pluss87").with_changes({"effects": {"earth_pressure": "isotropic"}},
                                                  name="pluss87-isotropic")
    res = eulerian.solve(scene, 40, scheme="kt")
    assert res.stop_time is not None
    return scene, res


def test_oscillation_counts_a_sawtooth_and_not_a_smooth_profile():
    x = np.arange(20.0)
    smooth = 1.0 - ((x - 9.5) / 10.0) ** 2
    assert d.oscillation(x, smooth) == (0, 0)
    saw = smooth + 0.05 * (-1.0) ** np.arange(20)
    changes, alt = d.oscillation(x, saw)
    assert alt == 18 and changes == 17  # every one of the 18 second differences alternates


def test_a_sound_result_has_no_concerns(isotropic_cap):
    scene, res = isotropic_cap
    hl = d.health(res, scene)
    assert hl.finite and hl.constant_k and hl.at_rest, hl
    assert hl.ok and hl.concerns == [], hl.concerns
    assert hl.mass_error < d.MASS_RTOL and hl.min_h >= 0.0
    assert hl.alternation <= d.OSC_ALTERNATION and hl.equilibrium_excess <= 0.0
    assert hl.energy_bound == pytest.approx(d.ENERGY_C / 40)
    assert hl.as_dict()["ok"] is True


def test_each_defect_raises_its_concern(isotropic_cap):
    scene, res = isotropic_cap
    h = np.array(res.h, copy=True)
    k = len(res.t) // 2
    wet = np.flatnonzero(h[k] > 0.2 * h[k].max())
    saw = h.copy()
    saw[k, wet] *= 1.0 + 0.2 * (-1.0) ** np.arange(wet.size)
    assert any("grid-scale oscillation" in c for c in d.health(_copy(res, h=saw), scene).concerns)

    neg = h.copy()
    neg[k, wet[0]] = -1e-3
    assert any("negative thickness" in c for c in d.health(_copy(res, h=neg), scene).concerns)

    mass = np.array(res.mass, copy=True)
    mass[-1] *= 1.0 + 1e-6
    assert any("mass not conserved" in c for c in d.health(_copy(res, mass=mass), scene).concerns)

    nan = h.copy()
    nan[k, wet[0]] = math.nan
    bad = d.health(_copy(res, h=nan), scene)
    assert not bad.finite and bad.concerns == ["not finite: NaN or inf in the result"]

    u = np.array(res.u, copy=True)
    u[-1, wet[0]] = 1e-3
    assert any("a stop time" in c for c in d.health(_copy(res, u=u), scene).concerns)


def test_an_energy_rise_is_judged_only_where_k_is_constant(isotropic_cap):
    scene, res = isotropic_cap
    # carry the deposit at the last output back up the chute, from the run-out zone onto the incline:
    # a gain of potential energy that nothing paid for
    x = np.array(res.x, copy=True, dtype=float)
    shift = 5.0
    x[-1] -= shift
    lifted = _copy(res, x=x, front=np.array(res.front, float) - np.r_[np.zeros(len(res.t) - 1), shift],
                   rear=np.array(res.rear, float) - np.r_[np.zeros(len(res.t) - 1), shift])
    hl = d.health(lifted, scene)
    assert hl.energy_rise > hl.energy_bound
    assert any("energy rose" in c for c in hl.concerns)
    # with K_act / K_pass (Eq. 13) the budget has the switch's power in it: measured, not judged
    ap = scene.with_changes({"effects": {"earth_pressure": "active-passive"}}, name="pluss87-ap")
    hl_ap = d.health(lifted, ap)
    assert not hl_ap.constant_k and not any("energy rose" in c for c in hl_ap.concerns)


def test_a_deposit_no_friction_could_hold_is_a_concern(isotropic_cap):
    scene, res = isotropic_cap
    # the same deposit with half the bed friction: the run-out zone is level, but the deposit's slope
    # is more than tan(delta / 2) can hold
    steep = scene.with_changes({"material": {"bed_friction_deg": 11.5}}, name="pluss87-isotropic-11")
    hl = d.health(res, steep)
    assert hl.equilibrium_excess > 0.0
    assert any("not held by static friction" in c for c in hl.concerns)


def test_energy_form_follows_the_solver_and_beta_gradient(isotropic_cap):
    _, res = isotropic_cap
    assert d.energy_form(res) == "eq3"
    other = _copy(res)
    other.info["beta_gradient"] = "none"
    assert d.energy_form(other) == "conservative"
    other.solver = "lagrangian"
    assert d.energy_form(other) == "eq3"


@pytest.mark.parametrize("cells, flagged_from", [(40, 5), (20, 6), (12, None)])
def test_the_alternation_bound_follows_the_resolution(isotropic_cap, cells, flagged_from):
    """Alternation allowed: 4 from 32 cells (the hard scenes'), 5 from 16 (the fuzz's), none below 16."""
    scene, res = isotropic_cap
    k = len(res.t) // 2
    wet = np.flatnonzero(res.h[k] > 0.3 * res.h[k].max())
    seen = []
    for alt in range(1, 9):
        h = np.array(res.h, copy=True)
        # a sign pattern of the second difference alternating over `alt` consecutive cells in the middle of the pile
        i0 = wet[wet.size // 2 - alt // 2]
        bump = np.zeros(h.shape[1])
        bump[i0:i0 + alt] = 0.3 * h[k].max() * (-1.0) ** np.arange(alt)
        h[k] += np.where(h[k] > 0, bump, 0.0)
        got = d.oscillation(res.x[k], h[k], d.OSC_AMPLITUDE)[1]
        flagged = any("grid-scale oscillation" in c for c in d.health(_copy(res, cells=cells, h=h), scene).concerns)
        bound = {40: d.OSC_ALTERNATION, 20: d.OSC_ALTERNATION_COARSE, 12: None}[cells]
        assert flagged == (bound is not None and got > bound), (alt, got, flagged)
        seen.append((got, flagged))
    assert min(g for g, _ in seen) <= 3 and max(g for g, _ in seen) >= 7, seen  # the bounds are crossed
    assert (flagged_from is None) == (not any(f for _, f in seen))
    if flagged_from is not None:
        assert min(g for g, f in seen if f) == flagged_from


def test_a_front_past_the_bed_end_is_a_concern():
    """A frictionless cap on an arc bed that ends on a ramp (the stress regression ``arc-cap-past-the-end``): the
    Lagrangian mesh runs past the lower end along the bed's straight continuation and back, and health names it;
    the Eulerian grid lets the mass out at the end instead (mass_out > 0) and its front never passes it."""
    lagrangian = pytest.importorskip("lagrangian")
    scene = sh.scene_from_dict({
        "name": "arc-cap-past-the-end", "units": "dimensionless", "scales": {"eps": 0.1},
        "bed": {"type": "arc", "slope_deg": 30.0, "a": 0.1484375, "length": 13.0},
        "material": {"bed_friction_deg": 0.0, "internal_friction_deg": 15.0},
        "release": {"shape": "cap", "rear": 0.0, "length": 1.0, "height": 1.0},
        "effects": {"curvature": False, "earth_pressure": "isotropic", "drag": 0.0}}, source="<test>")
    lag = d.health(lagrangian.solve(scene, 16, t_end=12.0, viscosity_form="dissipative"), scene)
    assert 0.5 < lag.beyond_end < 1.5, lag.beyond_end  # the front reaches xi = 13.98
    assert [c for c in lag.concerns if "past the bed's lower end" in c], lag.concerns
    eul = eulerian.solve(scene, 64, t_end=12.0)
    assert np.max(eul.mass_out) > 0.0
    hl = d.health(eul, scene)
    assert hl.beyond_end == 0.0 and not [c for c in hl.concerns if "lower end" in c], hl.concerns


def test_a_rear_above_the_bed_top_is_a_concern():
    """A cap at the top of a gentle plane whose frictionless rear spreads upslope (the stress regression
    ``wall-frictionless-rear-small-cap``): the Lagrangian rear (``top="open"``, the default) goes above xi = 0
    and health names it; with ``top="wall"`` it stays at the top, as the Eulerian rear does."""
    lagrangian = pytest.importorskip("lagrangian")
    scene = sh.scene_from_dict({
        "name": "small-cap-at-the-top", "units": "dimensionless", "scales": {"eps": 0.05},
        "bed": {"type": "plane", "slope_deg": 5.0, "length": 6.0},
        "material": {"bed_friction_deg": 0.0, "internal_friction_deg": 15.0},
        "release": {"shape": "cap", "rear": 0.0, "length": 0.75, "height": 0.5},
        "effects": {"curvature": False, "earth_pressure": "isotropic", "drag": 0.0,
                    "variable_friction": {"front_deg": 15.0, "rear_deg": 0.0}}}, source="<test>")
    lag = d.health(lagrangian.solve(scene, 16, t_end=12.0, top="open"), scene)
    assert 0.01 < lag.beyond_top < 0.1 and lag.beyond_end == 0.0, (lag.beyond_top, lag.beyond_end)
    assert [c for c in lag.concerns if "above the bed's top" in c], lag.concerns
    walled = d.health(lagrangian.solve(scene, 16, t_end=12.0, top="wall"), scene)
    assert walled.beyond_top == 0.0 and not [c for c in walled.concerns if "top" in c], walled.concerns
    hl = d.health(eulerian.solve(scene, 32, t_end=12.0), scene)
    assert hl.beyond_top == 0.0 and not [c for c in hl.concerns if "top" in c], hl.concerns


def test_a_sound_result_stays_on_its_bed(isotropic_cap):
    scene, res = isotropic_cap
    hl = d.health(res, scene)
    assert hl.beyond_end == 0.0 and hl.beyond_top == 0.0
