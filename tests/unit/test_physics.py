"""The pointwise laws of the core: Eq. (5), the stopping rule, drag, Eq. (20), effects."""

from __future__ import annotations

import math

import numpy as np
import pytest

import savage_hutter as sh
from savage_hutter.physics import coulomb_update, coulomb_update_array, coulomb_update_exact, coulomb_update_exact_array

rad = math.radians


@pytest.mark.parametrize("phi_deg", [20.0, 29.0, 35.0, 45.0])
def test_earth_pressure_rankine_at_zero_bed_friction(phi_deg):
    s = math.sin(rad(phi_deg))
    ka, kp = sh.earth_pressure(rad(phi_deg), 0.0)
    assert ka == pytest.approx((1 - s) / (1 + s), rel=1e-12)
    assert kp == pytest.approx((1 + s) / (1 - s), rel=1e-12)


@pytest.mark.parametrize("phi_deg", [10.0, 25.0, 29.0, 40.0])
def test_earth_pressure_equal_at_delta_phi(phi_deg):
    phi = rad(phi_deg)
    ka, kp = sh.earth_pressure(phi, phi)
    assert ka == pytest.approx(2 / math.cos(phi) ** 2 - 1, rel=1e-12)
    assert kp == pytest.approx(ka, rel=1e-12)


def test_earth_pressure_paper_values():
    ka, kp = sh.earth_pressure(rad(35), rad(30))
    assert round(ka, 4) == 1.0133
    assert round(kp, 4) == 2.9479


def test_earth_pressure_ordered():
    for phi in np.linspace(5, 60, 12):
        for d in np.linspace(0, phi, 7):
            ka, kp = sh.earth_pressure(rad(phi), rad(d))
            assert 0 < ka <= kp


def test_earth_pressure_rejects_delta_above_phi():
    with pytest.raises(ValueError, match="exceeds"):
        sh.earth_pressure(rad(25), rad(26))


def test_select_k_eq13():
    assert sh.select_k(0.3, 0.5, 2.0) == 0.5
    assert sh.select_k(0.0, 0.5, 2.0) == 0.5
    assert sh.select_k(-1e-9, 0.5, 2.0) == 2.0


def test_stopping_rule_never_reverses():
    # moving downslope with strong friction: stops, does not turn round
    assert coulomb_update(0.1, 0.0, 10.0, 0.1) == 0.0
    assert coulomb_update(-0.1, 0.0, 10.0, 0.1) == 0.0
    # decelerates without stopping
    assert coulomb_update(1.0, 0.0, 1.0, 0.1) == pytest.approx(0.9)


def test_stopping_rule_static_friction_holds():
    # at rest, driving force within static friction: stays at rest, exactly
    for a in np.linspace(-0.99, 0.99, 9):
        assert coulomb_update(0.0, a, 1.0, 0.05) == 0.0
    # driving force beyond friction: starts to move in its direction with the net force
    assert coulomb_update(0.0, 1.5, 1.0, 0.1) == pytest.approx(0.05)
    assert coulomb_update(0.0, -1.5, 1.0, 0.1) == pytest.approx(-0.05)


def test_stopping_rule_exact_for_constant_forces():
    # du/dt = a - R sgn(u), a < R, from u0 > 0: stops at t* = u0 / (R - a) and stays
    u0, a, R = 1.0, 0.3, 0.8
    dt = 0.01
    u = u0
    t = 0.0
    while t < 5.0:
        u = coulomb_update(u, a, R, dt)
        t += dt
        exact = max(u0 - (R - a) * t, 0.0)
        assert abs(u - exact) < 1e-12 or (exact == 0.0 and u == 0.0)
    assert u == 0.0


def test_stopping_rule_propagates_nan():
    nan = float("nan")
    for args in ((nan, 0.1, 1.0), (0.0, nan, 1.0), (0.0, 0.1, nan)):
        assert math.isnan(coulomb_update(*args, 0.1))
    with np.errstate(invalid="ignore"):
        out = coulomb_update_array(np.array([nan, 0.0, 0.0]), np.array([0.1, nan, 0.1]), np.array([1.0, 1.0, nan]), 0.1)
    assert np.all(np.isnan(out))
    numba = pytest.importorskip("numba")
    assert math.isnan(numba.njit(sh.physics.coulomb_update)(0.0, nan, 1.0, 0.1))


def test_stopping_rule_array_twin():
    rng = np.random.default_rng(1)
    u, a, R = rng.normal(size=(3, 200))
    R = np.abs(R)
    dt = 0.37
    arr = coulomb_update_array(u, a, R, dt)
    ref = np.array([coulomb_update(*args, dt) for args in zip(u, a, R)])
    np.testing.assert_array_equal(arr, ref)


def test_basal_resistance_curvature_load():
    mu, zeta = 0.4, rad(30)
    assert sh.basal_resistance(2.0, zeta, 0.0, mu) == pytest.approx(mu * math.cos(zeta))
    assert sh.basal_resistance(2.0, zeta, 0.5, mu) == pytest.approx(mu * (math.cos(zeta) + 2.0))
    # a convex bed that would pull the base into tension gives no friction, never a negative one
    assert sh.basal_resistance(3.0, zeta, -1.0, mu) == 0.0


def test_drag_is_eq1_and_finite_at_margins():
    assert sh.drag_resistance(2.0, 0.5, 0.1, 1e-6) == pytest.approx(0.1 * 4 / 0.5)
    assert math.isfinite(sh.drag_resistance(2.0, 0.0, 0.1, 1e-6))


def test_variable_mu_eq20():
    mu_f, mu_r = math.tan(rad(15)), math.tan(rad(10))
    assert sh.variable_mu(3.0, 2.0, 4.0, mu_f, mu_r) == pytest.approx(0.5 * (mu_f + mu_r))
    assert sh.variable_mu(4.0, 2.0, 4.0, mu_f, mu_r) == pytest.approx(mu_f)
    assert sh.variable_mu(2.0, 2.0, 4.0, mu_f, mu_r) == pytest.approx(mu_r)
    assert sh.variable_mu(3.5, 2.0, 4.0, mu_f, mu_r) == pytest.approx(mu_r + 0.75 * (mu_f - mu_r))
    assert sh.variable_mu(9.0, 2.0, 4.0, mu_f, mu_r) == pytest.approx(mu_f)  # held beyond the front


def test_laws_compile_with_numba():
    numba = pytest.importorskip("numba")
    cu = numba.njit(sh.physics.coulomb_update)
    br = numba.njit(sh.physics.basal_resistance)
    vm = numba.njit(sh.physics.variable_mu)
    sk = numba.njit(sh.physics.select_k)
    assert cu(0.0, 0.5, 1.0, 0.1) == 0.0
    assert br(1.0, 0.3, 0.2, 0.5) == pytest.approx(sh.basal_resistance(1.0, 0.3, 0.2, 0.5))
    assert vm(3.5, 2.0, 4.0, 0.3, 0.2) == pytest.approx(sh.variable_mu(3.5, 2.0, 4.0, 0.3, 0.2))
    assert sk(-1.0, 0.5, 2.0) == 2.0


def _scene(**changes):
    return sh.load_scene("pluss87").with_changes(changes)


def test_effects_default_chute():
    eff = sh.build_effects(sh.load_scene("pluss87"))
    kinds = [type(e) for e in eff]
    assert kinds == [sh.Gravity, sh.EarthPressure, sh.CoulombFriction]
    assert eff[2].curvature is True
    assert eff[1].k_act == pytest.approx(sh.earth_pressure(rad(29), rad(23))[0])


def test_effects_off_are_absent():
    eff = sh.build_effects(_scene(effects={"earth_pressure": "off", "curvature": False}))
    assert sh.find_effect(eff, sh.EarthPressure) is None
    assert sh.find_effect(eff, sh.Drag) is None
    assert sh.find_effect(eff, sh.CoulombFriction).curvature is False


def test_effects_curvature_absent_on_plane_even_if_asked():
    eff = sh.build_effects(sh.load_scene("cap_plane"))
    assert sh.load_scene("cap_plane").effects.curvature is True
    assert sh.find_effect(eff, sh.CoulombFriction).curvature is False


def test_effects_drag_variable_isotropic():
    eff = sh.build_effects(_scene(effects={"drag": 0.01, "earth_pressure": "isotropic",
                                           "variable_friction": {"front_deg": 25, "rear_deg": 20}}))
    assert sh.find_effect(eff, sh.Drag).c_over_eps == pytest.approx(0.01 / 0.5)
    ep = sh.find_effect(eff, sh.EarthPressure)
    assert ep.k_act == ep.k_pass == 1.0 and ep.constant_k
    vf = sh.find_effect(eff, sh.VariableFriction)
    assert vf.mu_f == pytest.approx(math.tan(rad(25))) and vf.mu_r == pytest.approx(math.tan(rad(20)))
    assert sh.find_effect(eff, sh.CoulombFriction) is None


def _reversing_trajectory(u0, a, R, t):
    """Exact u(t) of du/dt = a - R sgn(u) from u0 > 0 with a < -R: stops at t*, then moves back."""
    ts = u0 / (R - a)
    return u0 - (R - a) * t if t <= ts else (a + R) * (t - ts)


def test_exact_stopping_rule_reverses_within_the_step():
    """F25: where the drive opposes the motion and exceeds friction, the motion reverses within the step;
    coulomb_update leaves the point at rest (an error of up to (|a| - R) dt), coulomb_update_exact
    reverses it exactly, from any step's start on the exact trajectory."""
    u0, a, R = 0.05, -0.9, 0.4
    ts = u0 / (R - a)
    for dt in (0.3 * ts, 0.9 * ts, 1.1 * ts, 2.0 * ts, 7.0 * ts):
        got = coulomb_update_exact(u0, a, R, dt)
        assert got == pytest.approx(_reversing_trajectory(u0, a, R, dt), rel=1e-13, abs=1e-16)
    # the old rule: at rest where the exact solution has reversed by (a + R)(dt - t*)
    dt = 1.5 * ts
    assert coulomb_update(u0, a, R, dt) == 0.0 and coulomb_update_exact(u0, a, R, dt) < 0.0
    # marching with any step follows the exact trajectory (constant forces), the mirror image too
    for dt in (0.013, 0.05, 0.17):
        u = u0
        um = -u0
        for k in range(1, 40):
            u = coulomb_update_exact(u, a, R, dt)
            um = coulomb_update_exact(um, -a, R, dt)
            want = _reversing_trajectory(u0, a, R, k * dt)
            assert u == pytest.approx(want, rel=1e-12, abs=1e-15)
            assert um == pytest.approx(-want, rel=1e-12, abs=1e-15)


def test_exact_stopping_rule_is_coulomb_update_without_a_reversal():
    """Everywhere but a reversal within the step: coulomb_update's value, bit for bit (friction holds,
    stops, decelerates, or the drive accelerates)."""
    rng = np.random.default_rng(3)
    u, a, R = rng.normal(size=(3, 4000))
    R = np.abs(R)
    u[:200] = 0.0
    dt = 0.37
    old = np.array([coulomb_update(*v, dt) for v in zip(u, a, R)])
    new = np.array([coulomb_update_exact(*v, dt) for v in zip(u, a, R)])
    rev = (u * a < 0.0) & (np.abs(a) > R) & (np.abs(u) < dt * (R + np.abs(a)))
    assert 100 < np.count_nonzero(rev) < 3000
    assert np.array_equal(old[~rev], new[~rev])
    # a reversal: the sign of the drive, never faster than the net acceleration over the step
    assert np.all(np.sign(new[rev]) == np.sign(a[rev]))
    assert np.all(np.abs(new[rev]) <= (np.abs(a[rev]) - R[rev]) * dt)
    # the array twin, and NaN propagation
    np.testing.assert_array_equal(coulomb_update_exact_array(u, a, R, dt), new)
    nan = float("nan")
    for args in ((nan, 0.1, 1.0), (0.0, nan, 1.0), (0.0, 0.1, nan), (0.1, -2.0, nan)):
        assert math.isnan(coulomb_update_exact(*args, 0.1))
    numba = pytest.importorskip("numba")
    jit = numba.njit(sh.physics.coulomb_update_exact)
    got = np.array([jit(*v, dt) for v in zip(u, a, R)])
    np.testing.assert_array_equal(got == 0.0, new == 0.0)
    assert np.all(np.abs(got - new) <= 4.0 * np.finfo(float).eps * (np.abs(u) + dt * (np.abs(a) + R)))
