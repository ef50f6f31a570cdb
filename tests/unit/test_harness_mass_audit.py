"""The fipy mass audit against exact advection answers (comparisons.mass_audit)."""

from __future__ import annotations

import numpy as np
import pytest

import savage_hutter as sh
from comparisons import ladder
from comparisons import mass_audit as ma


def _bump(x):
    return np.where(np.abs(x - 1.0) < 0.5, np.cos(np.pi * (x - 1.0)) ** 2, 0.0)


def _exact_averages(f, edges, refine=200):
    xf = np.linspace(edges[0], edges[-1], refine * (edges.size - 1) + 1)
    F = np.concatenate([[0.0], np.cumsum(0.5 * (f(xf)[1:] + f(xf)[:-1]) * np.diff(xf))])
    return np.diff(np.interp(edges, xf, F)) / np.diff(edges)


def test_cell_averages_of_a_piecewise_linear_profile_are_exact_and_conservative():
    xp = np.array([0.3, 0.5, 1.2, 2.0])
    fp = np.array([0.0, 1.0, 0.4, 0.0])
    edges = np.linspace(0.0, 2.5, 11)
    avg = ma.cell_averages(xp, fp, edges)
    exact = _exact_averages(lambda x: np.interp(x, xp, fp, left=0.0, right=0.0), edges, refine=4000)
    assert np.allclose(avg, exact, atol=1e-6)
    total = np.sum(0.5 * (fp[1:] + fp[:-1]) * np.diff(xp))
    assert np.sum(avg * np.diff(edges)) == pytest.approx(total, rel=1e-14)


def test_profile_adds_zero_margins_outside_the_points():
    xs, hs = ma.profile(np.array([0.5, 1.0, 1.5]), np.array([0.2, 1.0, 0.2]), 0.25, 1.75)
    assert list(xs) == [0.25, 0.5, 1.0, 1.5, 1.75]
    assert hs[0] == 0.0 and hs[-1] == 0.0
    # points on or outside the margins (an Eulerian grid) are kept as they are / dropped
    xs, hs = ma.profile(np.array([0.0, 0.5, 1.0, 2.0]), np.array([0.0, 0.3, 0.0, 0.0]), 0.0, 1.0)
    assert list(xs) == [0.0, 0.5, 1.0]


def test_face_velocities_use_wet_points_and_hold_beyond():
    x = np.array([0.0, 1.0, 2.0, 3.0])
    h = np.array([0.0, 1.0, 1.0, 0.0])
    u = np.array([99.0, 1.0, 2.0, -99.0])
    faces = np.array([-1.0, 0.5, 1.5, 2.5, 4.0])
    assert np.allclose(ma.face_velocities(x, h, u, faces, 1e-3), [1.0, 1.0, 1.5, 2.0, 2.0])
    assert np.all(ma.face_velocities(x, 0 * h, u, faces, 1e-3) == 0.0)


# (0.3, 0.4) and (0.6, -0.25) take 11-29 s on a loaded 2-core machine (speeds up to 2.3): slow since session 14
@pytest.mark.parametrize("a, b", [(0.3, 0.0), pytest.param(0.3, 0.4, marks=pytest.mark.slow),
                                  pytest.param(0.6, -0.25, marks=pytest.mark.slow)])
def test_advect_converges_to_the_exact_linear_advection(a, b):
    """u = a + b xi: characteristics are exponentials, h is carried with the factor e^{-bt}."""
    T = 2.0
    errors = []
    for n in (50, 100, 200):
        edges = np.linspace(0.0, 5.0, n + 1)
        h0 = _exact_averages(_bump, edges)
        h, steps = ma.advect(h0, edges, lambda t: a + b * edges, np.array([0.0, 1.0, T]), cfl=0.4)
        exact = _exact_averages(lambda x: ma.exact_linear_advection(_bump, a, b, x, T), edges)
        dx = edges[1] - edges[0]
        # conservative to round-off (walls at both ends, no mass reaches them)
        assert np.sum(h[-1]) * dx == pytest.approx(np.sum(h0) * dx, rel=1e-12)
        assert steps >= T * abs(a + b * 5.0) / (0.4 * dx) * 0.5
        errors.append(np.sum(np.abs(h[-1] - exact)) * dx / (np.sum(exact) * dx))
    # a TVD (van Leer) scheme: second order in smooth parts, clipped at the extremum
    assert ladder.fitted_order([50, 100, 200], errors) > 1.3
    assert errors[-1] < 0.015


def test_advect_rejects_a_non_uniform_grid():
    with pytest.raises(ValueError):
        ma.advect(np.zeros(3), np.array([0.0, 1.0, 1.5, 3.0]), lambda t: np.zeros(4), np.array([0.0, 1.0]))


def _exact_cap_result(n_points, times):
    """A Result holding the exact parabolic cap of cap_plane at its cell centres (a test fixture)."""
    scene = sh.load_scene("cap_plane")
    cap = sh.ParabolicCap.from_scene(scene)
    xs, hs, us = [], [], []
    for t in times:
        g, x0 = cap.g(t), cap.x0(t)
        e = np.linspace(x0 - g, x0 + g, n_points + 1)
        xc = 0.5 * (e[1:] + e[:-1])
        xs.append(xc)
        hs.append(cap.h(xc, t))
        us.append(cap.u(xc, t))
    t = np.asarray(times)
    res = sh.Result(t=t, x=np.array(xs), h=np.array(hs), u=np.array(us), front=cap.front(t), rear=cap.rear(t),
                    mass=np.full(t.size, cap.volume), seconds=0.0, solver="exact", cells=n_points)
    return scene, res


@pytest.mark.slow  # 27 s on a loaded 2-core machine (session 14); test_audit_sees_... stays in the default set
def test_audit_of_the_exact_cap_is_small_and_shrinks_with_the_audit_grid():
    times = np.linspace(0.0, 3.0, 31)
    scene, res = _exact_cap_result(400, times)
    out = []
    for cpl in (16, 32, 64):
        a = ma.audit(res, scene, ma.AuditOptions(cells_per_length=cpl))
        assert a.t.shape == times.shape and a.l1.shape == times.shape
        assert a.mass_drift < 1e-12
        out.append(a.max_l1)
    assert out[2] < out[1] < out[0]
    assert out[2] < 0.01
    s = a.summary()
    assert s["grid_cells"] == a.edges.size - 1 and len(s["l1"]) == times.size


def test_audit_sees_a_thickness_inconsistent_with_the_velocity():
    """A creeping deposit: the same velocities, but h shifted downslope by 0.2 L at the end."""
    times = np.linspace(0.0, 3.0, 31)
    scene, res = _exact_cap_result(400, times)
    good = ma.audit(res, scene, ma.AuditOptions(cells_per_length=32)).final_l1
    res.x[-1] = res.x[-1] + 0.2
    res.front[-1] += 0.2
    res.rear[-1] += 0.2
    bad = ma.audit(res, scene, ma.AuditOptions(cells_per_length=32)).final_l1
    assert bad > 10 * good and bad > 0.05
