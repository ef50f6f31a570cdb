"""The Eulerian solver's numba kernels against their numpy twins, and the laws they must keep."""

from __future__ import annotations

import functools
import math

import numpy as np
import pytest

import savage_hutter as sh
from eulerian import _kernels as K
from eulerian import finite_volume as fv

LIMITERS = ["minmod", "vanleer", "superbee", "mc"]


def _scene(kind: str):
    base = sh.load_scene("cap_plane")
    return {
        "cap": base,
        "chute": sh.load_scene("pluss87"),           # curvature load
        "variable": sh.load_scene("fig8"),           # Eq. (20)
        "drag": base.with_changes({"effects": {"drag": 0.01}}),
        "no_pressure": base.with_changes({"effects": {"earth_pressure": "off"}}),
        "isotropic": base.with_changes({"effects": {"earth_pressure": "isotropic"}}),
    }[kind]


def _random_state(setup, rng, frac_frozen=0.2):
    """A wet, rough state with dry stretches, some cells at rest, ghosts filled, random frozen flags."""
    N, n = setup.h0.size, setup.n
    h = np.abs(rng.normal(0.5, 0.3, N)) * (rng.random(N) > 0.15)
    q = h * rng.normal(0.2, 0.4, N) * (rng.random(N) > 0.2)
    K.fill_ghosts(h, q, n, True)
    frozen = np.zeros(N, dtype=np.bool_)
    frozen[K.G:K.G + n] = rng.random(n) < frac_frozen
    return h, q, frozen


@pytest.mark.parametrize("lim", range(4))
def test_limiter_twin_and_tvd(lim):
    rng = np.random.default_rng(lim)
    a, b = rng.normal(size=2000), rng.normal(size=2000)
    a[:50] = 0.0
    b[50:100] = -a[50:100]
    got = np.array([K._limit(x, y, lim) for x, y in zip(a, b)])
    np.testing.assert_allclose(got, K.limit_np(a, b, lim), rtol=1e-15, atol=0)
    # TVD: zero across a sign change, same sign, at most twice the smaller difference
    assert np.all(got[a * b <= 0] == 0.0)
    assert np.all(got * a >= 0)
    assert np.all(np.abs(got) <= 2.0 * np.minimum(np.abs(a), np.abs(b)) * (1 + 1e-15))
    # a straight line is reconstructed exactly
    assert K._limit(0.3, 0.3, lim) == pytest.approx(0.3, rel=1e-15)


def test_velocity_desingularized():
    hd = 1e-8
    h = np.array([0.0, 1e-12, 1e-9, 1e-8, 1e-3, 1.0])
    q = 0.5 * h
    got = np.array([K._vel(x, y, hd) for x, y in zip(h, q)])
    np.testing.assert_array_equal(got, K.vel_np(h, q, hd))
    assert got[0] == 0.0
    np.testing.assert_allclose(got[3:], 0.5, rtol=1e-15)        # u = q/h where h >= h_dry
    assert np.all(np.abs(got) <= 0.5 + 1e-15)                     # never above the true velocity


def test_coulomb_jit_is_the_core_law():
    rng = np.random.default_rng(1)
    u, a, r = rng.normal(size=500), rng.normal(size=500), np.abs(rng.normal(size=500))
    got = np.array([K._cu(x, y, z, 0.1) for x, y, z in zip(u, a, r)])
    want = sh.coulomb_update_array(u, a, r, 0.1)
    # the same stopping decisions exactly; the values to round-off of the operands (since the core's
    # a0791f5 the compiled u + dt a may be fused into one multiply-add)
    np.testing.assert_array_equal(got == 0.0, want == 0.0)
    scale = np.abs(u) + 0.1 * np.abs(a) + 0.1 * r
    assert np.all(np.abs(got - want) <= 4.0 * np.finfo(float).eps * scale)


def _rough_kt_state(setup, seed):
    """A random state for the KT stage tests: some cells at rest and held (rigid faces), some with
    q = 0 but not held, ghosts filled. Returns (h, q, frozen, held); :func:`_rough_flowed` gives the
    flowed flags that go with it."""
    rng = np.random.default_rng(seed)
    h, q, frozen = _random_state(setup, rng)
    N = h.size
    q[rng.random(N) < 0.3] = 0.0
    K.fill_ghosts(h, q, setup.n, True)
    held = (rng.random(N) < 0.5) | frozen
    return h, q, frozen, held


def _rough_flowed(h, seed):
    """Random ``flowed`` flags for a rough KT state (half the cells: a held cell's face to a neighbour that
    has flowed and moves into it takes the central flux, F33; to one that has not, the rigid one)."""
    return np.random.default_rng(seed + 1000).random(h.size) < 0.5


@pytest.mark.parametrize("kind", ["cap", "chute", "variable", "drag", "no_pressure", "isotropic"])
@pytest.mark.parametrize("bg", ["source", "none"])
@pytest.mark.parametrize("k_slope", ["limited", "central"])
def test_kt_stage_twin(kind, bg, k_slope):
    scene = _scene(kind)
    for lim in LIMITERS:
        setup = fv.build(scene, 20, fv.Options(scheme="kt", limiter=lim, beta_gradient=bg, k_slope=k_slope))
        h, q, frozen, held = _rough_kt_state(setup, 7)
        flowed = _rough_flowed(h, 7)
        n, N = setup.n, h.size
        lo, hi = K.G, K.G + n - 1
        h1, q1 = h.copy(), q.copy()
        w = np.zeros((18, N))
        ds, rs = np.zeros(N), np.zeros(N)
        rear, front = 1.0, 2.5
        dt, out, bad, clipped, amax = K.kt_stage(setup.code, h, q, h1, q1, frozen, held, flowed, lo, hi, lo, hi,
                                              -1.0, setup.geo, setup.par, w, ds, rs, rear, front, n)
        h1n, q1n, dtn, outn, dn, rn, amaxn = K.kt_stage_np(setup.code, h, q, frozen, -1.0, setup.geo, setup.par,
                                                           n, rear, front, held=held, flowed=flowed)
        assert bad == -1
        assert dt == pytest.approx(dtn, rel=1e-14)
        # the stage's wave-speed maximum (the second stage's CFL check, F21): the step's speed, and the
        # same when the stage is given its dt (as the second stage is)
        assert amax == pytest.approx(amaxn, rel=1e-14) and dt == setup.par[K.P_CFL] * setup.par[K.P_DX] / amax
        w2 = np.zeros((18, N))
        _, _, _, _, amax2 = K.kt_stage(setup.code, h, q, h.copy(), q.copy(), frozen, held, flowed, lo, hi, lo,
                                       hi, 0.5 * dt, setup.geo, setup.par, w2, ds.copy(), rs.copy(), rear, front, n)
        assert amax2 == amax
        np.testing.assert_allclose(h1[lo:hi + 1], h1n[lo:hi + 1], rtol=1e-13, atol=1e-15)
        np.testing.assert_allclose(q1[lo:hi + 1], q1n[lo:hi + 1], rtol=1e-12, atol=1e-14)
        live = ~frozen[lo:hi + 1]
        np.testing.assert_allclose(ds[lo:hi + 1][live], dn[live], rtol=1e-12, atol=1e-13)
        np.testing.assert_allclose(rs[lo:hi + 1][live], rn[live], rtol=1e-13, atol=1e-15)
        assert out == pytest.approx(outn, rel=1e-13, abs=1e-16)
        # frozen cells are untouched, bit for bit; h never negative at the CFL step (no clipping)
        assert np.array_equal(h1[frozen], h[frozen]) and np.array_equal(q1[frozen], q[frozen])
        assert clipped == 0.0 and np.all(h1 >= 0.0)


def test_kt_cux_is_the_core_law():
    rng = np.random.default_rng(2)
    u, a, r = rng.normal(size=500), rng.normal(size=500), np.abs(rng.normal(size=500))
    got = np.array([K._cux(x, y, z, 0.1) for x, y, z in zip(u, a, r)])
    want = sh.physics.coulomb_update_exact_array(u, a, r, 0.1)
    np.testing.assert_array_equal(got == 0.0, want == 0.0)
    scale = np.abs(u) + 0.1 * np.abs(a) + 0.1 * r
    assert np.all(np.abs(got - want) <= 4.0 * np.finfo(float).eps * scale)


@pytest.mark.parametrize("kind", ["no_pressure", "cap"])
def test_kt_stage_reverses_within_the_stage(kind):
    """F25: a uniform layer moving slowly up a plane steeper than delta stops within the stage and slides
    back: KT's stage takes the exact reversal of coulomb_update_exact, q1 = h (g - R)(dt - t*) with
    t* = |u0| / (g + R) (g = geo[2], R = geo[5] per unit h), where coulomb_update would leave it at rest
    or short of it; the twin the same."""
    setup = fv.build(_scene(kind), 20, fv.Options(scheme="kt"))
    n, N, g = setup.n, setup.h0.size, K.G
    drive, res = setup.geo[2], setup.geo[5]
    i = np.arange(g + 3, g + n - 3)
    assert np.all(drive[i] > res[i] + 1e-3)   # the plane is steeper than delta
    dt = 0.02
    u0 = -0.4 * (drive[g + n // 2] + res[g + n // 2]) * dt
    h = np.full(N, 0.3)
    q = h * u0
    K.fill_ghosts(h, q, n, True)
    lo, hi = g, g + n - 1
    none = np.zeros(N, dtype=np.bool_)
    h1, q1 = h.copy(), q.copy()
    K.kt_stage(setup.code, h, q, h1, q1, none, none, none, lo, hi, lo, hi, dt, setup.geo, setup.par,
               np.zeros((18, N)), np.zeros(N), np.zeros(N), 1.0, 2.5, n)
    ts = abs(u0) / (drive[i] + res[i])
    assert np.all(ts < dt)
    want = 0.3 * (drive[i] - res[i]) * (dt - ts)
    np.testing.assert_allclose(q1[i], want, rtol=1e-10)
    old = np.array([sh.coulomb_update(0.3 * u0, 0.3 * d, 0.3 * r, dt) for d, r in zip(drive[i], res[i])])
    assert np.all(np.abs(old - want) > 1e-3 * np.abs(want))
    h1n, q1n, *_ = K.kt_stage_np(setup.code, h, q, none, dt, setup.geo, setup.par, n, 1.0, 2.5)
    np.testing.assert_allclose(q1n[i], q1[i], rtol=1e-12)
    np.testing.assert_allclose(h1n[lo:hi + 1], h1[lo:hi + 1], rtol=1e-13)


@pytest.mark.parametrize("k_slope", ["limited", "central"])
def test_kt_no_passive_k_where_friction_stops_the_neighbourhood_within_a_cell(k_slope):
    """KT's K switch (Eq. 13): a compression counts (K_pass) only where the cell or a neighbour moves
    faster than friction stops within one cell, u^2 > 2 dx R/h (R/h = geo[5], the resistance at rest);
    a slower neighbourhood takes K as at rest (K_act). On a uniform layer compressed by a linear velocity
    ramp through 0 (du/dxi < 0 everywhere, far beyond the strain_min dead band) the cells near the
    ramp's zero take K_act, the others K_pass, exactly by that bound (stress_findings.md F12)."""
    setup = fv.build(_scene("chute"), 20, fv.Options(scheme="kt", k_slope=k_slope))
    n, N, g = setup.n, setup.h0.size, K.G
    x = setup.geo[0]
    h = np.full(N, 0.3)
    uc = np.sqrt(2.0 * setup.dx * setup.geo[5])
    xm = x[g + n // 2]
    u = -0.5 * uc[g + n // 2] * (x - xm) / (10.0 * setup.dx)   # |u| = u_c at 10 cells from the zero
    q = h * u
    K.fill_ghosts(h, q, n, True)
    lo, hi = g + 2, g + n - 3
    none = np.zeros(N, dtype=np.bool_)
    w = np.zeros((18, N))
    K.kt_stage(setup.code, h, q, h.copy(), q.copy(), none, none, none, lo, hi, lo, hi, -1.0, setup.geo, setup.par,
               w, np.zeros(N), np.zeros(N), 1.0, 2.5, n)
    i = np.arange(lo, hi + 1)
    k = w[4, i] / (setup.par[K.P_EPS] * setup.geo[3, i])
    u2 = np.maximum(np.maximum(u[i - 1] ** 2, u[i] ** 2), u[i + 1] ** 2)
    slow = u2 <= uc[i] ** 2
    assert 10 < np.count_nonzero(slow) < i.size - 10
    np.testing.assert_allclose(k[slow], setup.par[K.P_KACT], rtol=1e-12)
    np.testing.assert_allclose(k[~slow], setup.par[K.P_KPASS], rtol=1e-12)
    # the twin takes the same velocity differences
    uv = K.vel_np(h, q, setup.par[K.P_HDRY])
    du = np.zeros(N)
    du[1:-1] = K.limit_np(uv[1:-1] - uv[:-2], uv[2:] - uv[1:-1], 0)
    if k_slope == "central":
        du = K.kslope_np(h, uv, setup.par[K.P_HFRONT])
    assert np.array_equal(K.slow_k_np(setup.code, du, uv, setup.geo, setup.par)[i] == 0.0, slow)


@pytest.mark.parametrize("kind", ["cap", "chute", "variable", "drag", "no_pressure"])
@pytest.mark.parametrize("k_slope", ["limited", "central"])
def test_nt_half_twin(kind, k_slope):
    scene = _scene(kind)
    # the memory projection (nt_projection "memory") with minmod only (it reads the limiter's slopes the same way)
    for lim, proj in [(lim, "limited") for lim in LIMITERS] + [("minmod", "memory")]:
        setup = fv.build(scene, 20, fv.Options(scheme="nt", limiter=lim, k_slope=k_slope, nt_projection=proj))
        rng = np.random.default_rng(11)
        h, q, frozen = _random_state(setup, rng)
        n, N = setup.n, h.size
        # cells that have flowed (the limiter's h slope) and not (the MC slope, F31): at random, and all
        for flowed in (rng.random(N) < 0.5, np.ones(N, dtype=np.bool_)):
            mem = np.zeros(N)      # nt_projection "memory": the memory slopes of off = 0, read by off = -1
            for off in (0, -1):
                # off = 0: base -> staggered (frozen cells kept); -1: staggered -> base
                jlo, jhi = (K.G - 1, K.G + n - 1) if off == 0 else (K.G, K.G + n - 1)
                hB, qB = np.zeros(N), np.zeros(N)
                w = np.zeros((18, N))
                if off == -1:
                    w[3] = memk
                hr, hl, fl = np.zeros(N), np.zeros(N), np.zeros(N)
                dt, umax = 0.2 * setup.dx, 3.0
                bad, clipped = K.nt_half(setup.code, h, q, hB, qB, frozen, flowed, off == 0, jlo, jhi, off, dt, umax,
                                         setup.geo, setup.geos, setup.par, w, hr, hl, fl, 1.0, 2.5)
                hBn, qBn, fln, hrn, hln = K.nt_half_np(setup.code, h, q, frozen, off == 0, jlo, jhi, off, dt, umax,
                                                       setup.geo, setup.geos, setup.par, 1.0, 2.5, flowed,
                                                       memory=mem)
                if off == 0:
                    memk = w[3].copy()
                    ks = slice(jlo - 1, jhi + 2)
                    np.testing.assert_allclose(memk[ks], mem[ks], rtol=1e-13, atol=1e-15)
                    assert np.any(mem[ks] != 0.0) == (proj == "memory")
                sl = slice(jlo, jhi + 1)
                assert bad == -1 and clipped == 0.0
                np.testing.assert_allclose(hB[sl], hBn[sl], rtol=1e-13, atol=1e-15)
                np.testing.assert_allclose(qB[sl], qBn[sl], rtol=1e-12, atol=1e-14)
                ks = slice(jlo + off, jhi + off + 2)
                np.testing.assert_allclose(fl[ks], fln[ks], rtol=1e-13, atol=1e-15)
                np.testing.assert_allclose(hr[ks], hrn[ks], rtol=1e-14, atol=1e-16)
                np.testing.assert_allclose(hl[ks], hln[ks], rtol=1e-14, atol=1e-16)
                assert np.all(hB[sl] >= 0.0)


@pytest.mark.parametrize("kind", ["cap", "chute", "variable", "isotropic"])
def test_held_and_frozen_twins(kind):
    setup = fv.build(_scene(kind), 20, fv.Options())
    rng = np.random.default_rng(3)
    h, q, _ = _random_state(setup, rng)
    q[rng.random(q.size) < 0.5] = 0.0
    K.fill_ghosts(h, q, setup.n, True)
    rested = rng.random(h.size) < 0.1
    held = np.ones(h.size, dtype=np.bool_)
    g, n = K.G, setup.n
    K.held_cells(setup.code, h, q, rested, held, setup.geo, setup.geos, setup.par, g, g + n - 1, 1.0, 2.5, n,
                 np.zeros(h.size), np.zeros(h.size))
    heldn = K.held_cells_np(setup.code, h, q, rested, setup.geo, setup.par, 1.0, 2.5, geos=setup.geos)
    assert np.array_equal(held[g:g + n], heldn[g:g + n])
    assert held.any() and not held[g:g + n].all()
    frozen = np.zeros(h.size, dtype=np.bool_)
    K.frozen_cells(held, frozen, g, g + n - 1, n)
    assert np.array_equal(frozen[g:g + n], K.frozen_cells_np(held, n)[g:g + n])


def _wall_threshold_cap_state(scheme="nt"):
    """The fuzz regression wall-threshold-cap at t = 0 (stress_findings.md F23): a cap against the wall on a
    9 deg plane, isotropic, friction 7.875 deg at its rear to 10.5 deg at its front, 16 cells per unit."""
    data = {"name": "wall-cap", "units": "dimensionless", "scales": {"eps": 0.01},
            "bed": {"type": "plane", "slope_deg": 9.0, "length": 6.0},
            "material": {"bed_friction_deg": 0.0, "internal_friction_deg": 21.0},
            "release": {"shape": "cap", "rear": 0.0, "length": 1.0, "height": 0.5},
            "effects": {"curvature": False, "earth_pressure": "isotropic", "drag": 0.0,
                        "variable_friction": {"front_deg": 10.5, "rear_deg": 7.875}}}
    setup = fv.build(sh.scene_from_dict(data, source="<test>"), 16, fv.Options(scheme=scheme))
    h, q = setup.h0.copy(), np.zeros(setup.h0.size)
    K.fill_ghosts(h, q, setup.n, True)
    rear, front = K.margins(h, setup.n, setup.par[K.P_DX], setup.par[K.P_HFRONT], K.G, K.G + setup.n - 1)
    return setup, h, q, rear, front


def test_wall_cell_of_the_threshold_cap_is_held_on_its_own():
    """F23, F29: the cap's rear margin on the wall. The mirror made the wall cell flat (the wall face carrying
    beta h0^2/2 although the cap's h is 0 there), which drove it beyond its friction; F23's chain rule then held
    it with the block of the first three cells. With the wall rules (_wall_slope: the wall cell's inner slope
    where h rises away from the wall; KT's reconstruction and its static test) it is held on its own, as the
    same cap's rear margin cell away from the wall is, without chains. NT keeps the flat wall cell (its
    projection does not take the rules, nor does its static test): there the chain holds it, as before. Neither
    scheme takes a step."""
    for scheme in ("kt", "nt"):
        setup, h, q, rear, front = _wall_threshold_cap_state(scheme)
        g, n, N = K.G, setup.n, h.size
        rested = np.zeros(N, dtype=np.bool_)
        alone = K.held_cells_np(setup.code, h, q, rested, setup.geo, setup.par, rear, front, setup.geos,
                                chain=False)
        if scheme == "kt":
            assert alone[g:g + n].all()
        else:
            assert np.nonzero(~alone[g:g + n])[0].tolist() == [0]
        held = np.zeros(N, dtype=np.bool_)
        K.held_cells(setup.code, h, q, rested, held, setup.geo, setup.geos, setup.par, g, g + n - 1, rear, front,
                     n, np.zeros(N), np.zeros(N))
        assert held[g:g + n].all()
        assert np.array_equal(held[g:g + n], K.held_cells_np(setup.code, h, q, rested, setup.geo, setup.par, rear,
                                                             front, setup.geos)[g:g + n])
        m = fv.March(fv.build(setup.scene, 16, fv.Options(scheme=scheme)))
        m.advance_to(1.0)
        assert m.at_rest and m.steps == 0 and m.stop_time == 0.0
    # the wall cell's west face: the cap (h = 2 xi - 2 xi^2) continued linearly from inside, 2/3 * 2 dx^2 off its
    # h(0) = 0 (the mirror's flat cell put h0 = 0.06 there); even across the wall (its image's east face)
    hw, he = K.hfaces_np(h, 0, setup.par[K.P_HFRONT], wall=True)
    dx = setup.par[K.P_DX]
    assert hw[g] == pytest.approx(4.0 / 3.0 * dx * dx, rel=1e-9) and he[g - 1] == hw[g]


def _random_block_state(setup, rng):
    """A box's cells with a random-walk thickness (steps of 0.05 in 30 % of the cells) around 0.5."""
    h = setup.h0.copy()
    idx = np.nonzero(h > 0)[0]
    h[idx] = np.maximum(0.5 + 0.05 * np.cumsum(rng.normal(size=idx.size) * (rng.random(idx.size) < 0.3)), 0.0)
    return h


def test_chain_twin_on_perturbed_blocks():
    """held_cells and its twin agree on chains: a box on a 9 deg plane with friction 9.3 deg and a random-walk
    thickness (its steps drive single cells beyond friction that only a longer block holds), random cells set
    moving (runs pushed by a moving neighbour are not held as chains) and random rested flags. (The F23 cap
    against the wall was the case before F29's wall rules; it is now held cell by cell.)"""
    data = {"name": "block", "units": "dimensionless", "scales": {"eps": 0.01},
            "bed": {"type": "plane", "slope_deg": 9.0, "length": 6.0},
            "material": {"bed_friction_deg": 9.3, "internal_friction_deg": 21.0},
            "release": {"shape": "box", "rear": 0.5, "length": 1.0, "height": 0.5},
            "effects": {"curvature": False, "earth_pressure": "isotropic", "drag": 0.0}}
    setup = fv.build(sh.scene_from_dict(data, source="<test>"), 16, fv.Options(scheme="kt"))
    g, n, N = K.G, setup.n, setup.h0.size
    rng = np.random.default_rng(23)
    fired = 0
    for _ in range(200):
        h = _random_block_state(setup, rng)
        q = np.where(rng.random(N) < 0.15, 1e-3 * rng.normal(size=N), 0.0) * (h > 0)
        K.fill_ghosts(h, q, n, True)
        rested = rng.random(N) < 0.05
        rear, front = K.margins(h, n, setup.par[K.P_DX], setup.par[K.P_HFRONT], g, g + n - 1)
        held = np.ones(N, dtype=np.bool_)
        K.held_cells(setup.code, h, q, rested, held, setup.geo, setup.geos, setup.par, g, g + n - 1, rear, front,
                     n, np.zeros(N), np.zeros(N))
        twin = K.held_cells_np(setup.code, h, q, rested, setup.geo, setup.par, rear, front, setup.geos)
        assert np.array_equal(held[g:g + n], twin[g:g + n])
        old = K.held_cells_np(setup.code, h, q, rested, setup.geo, setup.par, rear, front, setup.geos, chain=False)
        fired += int(np.any(twin[g:g + n] & ~old[g:g + n]))
    assert 10 <= fired <= 190        # the chains decide some of the cases, not all


def test_wall_is_exact_and_mass_flux_zero_across_frozen_faces():
    """The reflective wall passes no mass (mirror ghosts), and no mass crosses a frozen cell's faces."""
    setup = fv.build(_scene("cap"), 20, fv.Options(scheme="kt"))
    rng = np.random.default_rng(5)
    h, q, frozen = _random_state(setup, rng, frac_frozen=0.0)
    frozen[K.G + 10] = True
    n, N = setup.n, h.size
    lo, hi = K.G, K.G + n - 1
    w = np.zeros((18, N))
    h1, q1 = h.copy(), q.copy()
    K.kt_stage(setup.code, h, q, h1, q1, frozen, np.zeros(N, dtype=np.bool_), np.zeros(N, dtype=np.bool_), lo, hi,
               lo, hi, -1.0, setup.geo, setup.par, w, np.zeros(N), np.zeros(N), 0.0, 0.0, n)
    fh = w[5]
    assert fh[K.G - 1] == 0.0                               # wall face
    assert fh[K.G + 9] == 0.0 and fh[K.G + 10] == 0.0       # both faces of the frozen cell


def test_margins_subcell():
    """Front and rear where h crosses the threshold, linear between cell centres (exact for a ramp)."""
    n, dx, thr = 40, 0.1, 0.05
    x = (np.arange(n) + 0.5) * dx
    prof = np.clip(1.0 - np.abs(x - 2.0) / 1.0, 0.0, None)   # hat: h = thr at 2 -/+ 0.95
    h = np.zeros(n + 2 * K.G)
    h[K.G:K.G + n] = prof
    rear, front = K.margins(h, n, dx, thr, K.G, K.G + n - 1)
    assert rear == pytest.approx(1.05, abs=1e-12) and front == pytest.approx(2.95, abs=1e-12)
    assert all(np.isnan(K.margins(np.zeros_like(h), n, dx, thr, K.G, K.G + n - 1)))


def test_code_roundtrip():
    for args in [(0, 3, 2, 1, 1, 0, 1), (1, 0, 0, 0, 0, 1, 0)]:
        assert K.decode(K.make_code(*args)) == args


def test_implicit_drag_solves_the_core_law_and_never_reverses():
    """``_drag`` returns u_new with u_new + dt drag_resistance(u_new, h, c/eps, h_dry) = u (the core's law,
    Eq. 1), |u_new| <= |u|, the same sign, and finite however thin the layer; its twin agrees."""
    setup = fv.build(_scene("drag"), 20, fv.Options(scheme="kt"))
    par, code = setup.par, setup.code
    assert K.decode(code)[5] == 1
    rng = np.random.default_rng(2)
    h = 10.0 ** rng.uniform(-9, 0, 400)
    u = rng.normal(scale=5.0, size=400)
    q = h * u
    dt = 0.01
    qn = np.array([K._drag(code, a, b, par, dt) for a, b in zip(q, h)])
    np.testing.assert_array_equal(qn, K.drag_np(code, q, h, par, dt))
    un = qn / h
    res = un + dt * np.sign(un) * np.array([sh.physics.drag_resistance(a, b, par[K.P_COE], par[K.P_HDRY])
                                             for a, b in zip(un, h)])
    np.testing.assert_allclose(res, u, rtol=1e-10, atol=1e-12)
    assert np.all(np.isfinite(qn)) and np.all(np.abs(un) <= np.abs(u)) and np.all(un * u >= 0.0)
    # without drag in the scene: unchanged
    s0 = fv.build(_scene("cap"), 20, fv.Options(scheme="kt"))
    assert K._drag(s0.code, 0.3, 1e-6, s0.par, dt) == 0.3


def _wedge_averages(n, dx, xf, sigma, sub=4096):
    """Cell averages of h = max(0, sigma (xf - x)) (a pile ending at xf with a finite slope)."""
    x = (np.arange(n * sub) + 0.5) * dx / sub
    return np.clip(sigma * (xf - x), 0.0, None).reshape(n, sub).mean(axis=1)


@pytest.mark.parametrize("lim", range(4))
def test_margin_reconstruction_is_exact_for_a_linear_margin(lim):
    """A linear profile ending inside a cell (the margin of the cap) is reconstructed exactly by the
    wet/dry margin rule, wherever the margin lies in the cell and for every limiter: the face values
    of the margin cell and of its inner neighbour are the profile's, 0 towards the outside (the limiter
    against the dry side gives, with minmod, h/2 at the dry face of the margin cell)."""
    n, dx, sigma, thr = 16, 0.1, 2.0, 1e-4
    for frac in (0.05, 0.3, 0.5, 0.7, 0.95):
        xf = (9 + frac) * dx
        h = _wedge_averages(n, dx, xf, sigma)
        m = 9                                           # the margin cell
        exact = lambda x: max(0.0, sigma * (xf - x))    # noqa: E731
        hw, he = K._hfaces(h, m, lim, thr)
        assert hw == pytest.approx(exact(m * dx), rel=1e-6) and he == 0.0
        hw1, he1 = K._hfaces(h, m - 1, lim, thr)
        assert hw1 == pytest.approx(exact((m - 1) * dx), rel=1e-6)
        assert he1 == pytest.approx(exact(m * dx), rel=1e-6)
        # the mirror image (a rear margin) is the mirror reconstruction
        hm = h[::-1].copy()
        hwm, hem = K._hfaces(hm, n - 1 - m, lim, thr)
        assert hwm == 0.0 and hem == pytest.approx(hw, rel=1e-12)
        # NT: the half volumes of the wedge (all of it in the inner half when it ends there)
        sl, centre, wedge = K._nt_margin(h, m, lim, thr)
        outer = 0.5 * h[m] + 0.125 * sl
        want = 0.5 * sigma * max(0.0, xf - (m + 0.5) * dx) ** 2 / dx
        assert wedge and outer == pytest.approx(want, rel=1e-6, abs=1e-12)
        assert centre == pytest.approx(exact((m + 0.5) * dx), rel=1e-6, abs=1e-12)


def test_margin_reconstruction_twins_positivity_and_range():
    """The numpy twins of _hslope/_wedge/_hfaces/_nt_margin agree with them on rough states with dry
    stretches and thin films; every face value is >= 0 and within the range of the cell and its
    neighbour on that side (as TVD reconstructions; an outside neighbour, h <= thr, counting as 0),
    NT's half volumes are >= 0. Limiter 4 is NT's h slope in a cell that has not flowed (MC, and the
    second-order one-sided slope next to a margin cell; F31)."""
    rng = np.random.default_rng(4)
    for lim in range(5):
        for trial in range(20):
            N = 40
            h = np.abs(rng.normal(0.5, 0.3, N)) * (rng.random(N) > 0.3)
            h[rng.random(N) < 0.1] = 10.0 ** rng.uniform(-9, -3)
            thr = 1e-4
            i = np.arange(3, N - 3)
            sl = np.array([K._hslope(h, k, lim, thr) for k in i])
            np.testing.assert_array_equal(sl, K.hslope_np(h, lim, thr)[i])
            fw = np.array([K._hfaces(h, k, lim, thr) for k in i])
            hw, he = K.hfaces_np(h, lim, thr)
            np.testing.assert_array_equal(fw[:, 0], hw[i])
            np.testing.assert_array_equal(fw[:, 1], he[i])
            nm = [K._nt_margin(h, k, lim, thr) for k in i]
            s_np, c_np, w_np = K.nt_margin_np(h, lim, thr)
            np.testing.assert_array_equal([x[0] for x in nm], s_np[i])
            np.testing.assert_array_equal([x[1] for x in nm], c_np[i])
            np.testing.assert_array_equal([x[2] for x in nm], w_np[i])
            tol = 1e-14
            assert np.all(fw >= 0.0)
            # (a neighbour thinner than thr is outside the pile: its side counts as 0)
            hl = np.where(h[i - 1] <= thr, 0.0, h[i - 1])
            hr = np.where(h[i + 1] <= thr, 0.0, h[i + 1])
            lo_w, hi_w = np.minimum(h[i], hl), np.maximum(h[i], h[i - 1])
            lo_e, hi_e = np.minimum(h[i], hr), np.maximum(h[i], h[i + 1])
            assert np.all((fw[:, 0] >= lo_w - tol) & (fw[:, 0] <= hi_w + tol))
            assert np.all((fw[:, 1] >= lo_e - tol) & (fw[:, 1] <= hi_e + tol))
            assert np.all(0.5 * h[i] + 0.125 * s_np[i] >= -tol) and np.all(0.5 * h[i] - 0.125 * s_np[i] >= -tol)


def test_k_slope_central_difference_one_sided_at_thin_neighbours():
    """_kslope (the K choice of k_slope="central") and its twin: the central difference inside the
    pile, one-sided next to a cell thinner than h_front, 0 with no wet neighbour; unlike the limited
    slope it keeps the trend's sign at a local extremum of u."""
    hw = 1e-4
    h = np.array([0.0, 1e-5, 0.5, 0.6, 0.7, 0.6, 0.5, 1e-5, 0.0, 0.3, 0.0])
    u = np.array([0.0, 0.9, 1.0, 1.2, 1.1, 0.7, 0.6, 0.1, 0.0, 2.0, 0.0])
    want = {2: 1.2 - 1.0,            # left neighbour thinner than h_front: one-sided to the right
            3: 0.5 * (1.1 - 1.0),    # a local maximum of u: the limited slope is 0, the trend is > 0
            4: 0.5 * (0.7 - 1.2),    # decreasing: K_pass
            6: 0.6 - 0.7,            # right neighbour thin: one-sided to the left
            9: 0.0}                  # no wet neighbour
    twin = K.kslope_np(h, u, hw)
    for i, v in want.items():
        assert K._kslope(h, u, i, hw) == pytest.approx(v, abs=1e-15), i
        assert twin[i] == pytest.approx(v, abs=1e-15), i
    assert K._limit(u[3] - u[2], u[4] - u[3], K.LIMITERS["minmod"]) == 0.0  # what "limited" gives there


def test_k_slope_defaults_and_bad_value():
    assert fv.Options(scheme="nt").k_slope_used == "central"
    assert fv.Options(scheme="kt").k_slope_used == "limited"
    assert fv.Options(scheme="kt", k_slope="central").k_slope_used == "central"
    with pytest.raises(ValueError, match="k_slope"):
        fv.Options(k_slope="upwind")


# ----------------------------------------------------------------------------- unsigned indices
@functools.lru_cache(maxsize=None)
def _kt_signed():
    """The KT stage compiled as written (signed indices), once for all the tests below."""
    from numba import njit

    return njit(K._AS_WRITTEN["kt_stage"])


@pytest.mark.parametrize("limiter", sorted(K.LIMITERS))
def test_unsigned_index_rewrite_is_bit_identical(limiter):
    """The kernels are compiled with unsigned array indices (``K._kernel``, for speed); compiled as
    written (signed indices with numba's wraparound) the KT stage gives the same bits, on a rough state
    with dry stretches, cells at rest, held and frozen flags and a narrower speed span (the NT half step
    and whole solves: the slow test below). Its reconstruction, compiled once per limiter with the
    limiter a literal (``K._kt_recon``), gives the same bits as with the limiter a run-time argument."""
    kt_signed = _kt_signed()
    assert K._UNSIGNED and K.kt_stage.py_func is not K._AS_WRITTEN["kt_stage"]
    setup = fv.build(_scene("chute"), 20, fv.Options(scheme="kt", limiter=limiter))
    h, q, frozen, held = _rough_kt_state(setup, 13)
    flowed = _rough_flowed(h, 13)
    n, N = setup.n, h.size
    lo, hi = K.G, K.G + n - 1
    res = []
    for f in (K.kt_stage, kt_signed):
        w = np.zeros((18, N))
        h1, q1, ds, rs = h.copy(), q.copy(), np.zeros(N), np.zeros(N)
        out = f(setup.code, h, q, h1, q1, frozen, held, flowed, lo, hi, lo + 2, hi - 3, -1.0, setup.geo, setup.par,
                w, ds, rs, 1.0, 2.5, n)
        res.append((out, h1, q1, ds, rs, w))
    assert res[0][0] == res[1][0] and res[0][0][2] == -1
    for a, b in zip(res[0][1:], res[1][1:]):
        assert np.array_equal(a, b)
    # the reconstruction and fluxes with the limiter a run-time int64 (a call from python) against the
    # literal one inside kt_stage: the rows it writes (faces of h and u, beta, fluxes, cell velocities,
    # wave speeds; the fluxes before kt_stage's positivity pass, which scales none on this state)
    w = np.zeros((18, N))
    # (row 14: the resistance at rest per unit mass that kt_stage writes for _kt_recon's excess jump where the
    # friction is not a constant Coulomb one without curvature, as here)
    g = setup.geo
    for i in range(lo - 2, hi + 3):
        w[14, i] = K._resist(setup.code, 0.0, h[i], g[1, i], g[4, i], g[0, i], g[5, i], setup.par, 1.0, 2.5)
    K._kt_recon(setup.code, h, q, held, flowed, frozen, lo - 1, hi + 1, lo + 1, hi - 3, setup.geo, setup.par, w,
                K.LIMITERS[limiter])
    # (sig[13]: the limiter; the wall rules on, by default, over the whole span: kt_stage's two calls
    # together, the wall cells' and the hot one's, give the same bits)
    assert any("Literal" not in str(sig[13]) for sig in K._kt_recon.signatures)
    rows = [0, 1, 2, 3, 4, 5, 6, 7, 12, 13]
    assert np.array_equal(w[rows], res[0][-1][rows]) and np.count_nonzero(w[rows]) > 0


_SOLVES = """
import hashlib, numpy as np, eulerian
d = hashlib.sha256()
for scheme in ("kt", "nt"):
    for name, kw in (("pluss87", {}), ("fig8", {}), ("dambreak_plane", {"t_end": 3.0, "window": False}),
                     ("cap_plane", {"t_end": 2.0, "limiter": "mc", "beta_gradient": "none"})):
        r = eulerian.solve(name, 30, scheme=scheme, **kw)
        for a in (r.t, r.h, r.u, r.mass_out):
            d.update(np.ascontiguousarray(a).tobytes())
print(d.hexdigest())
"""


@pytest.mark.slow
def test_whole_solves_bit_identical_signed_and_in_bounds(tmp_path):
    """Whole solves (both schemes, window on and off, several effect sets) give the same bits with the
    kernels compiled as written (EULERIAN_SIGNED_INDICES=1), and no index of the unsigned kernels is out
    of range (NUMBA_BOUNDSCHECK=1: a negative index would be a huge unsigned one). Fresh numba caches."""
    import os
    import subprocess
    import sys

    def run(tag, **env):
        e = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / tag), **env)
        return subprocess.run([sys.executable, "-c", _SOLVES], env=e, capture_output=True, text=True,
                              check=True).stdout.strip()

    plain = run("plain")
    assert run("signed", EULERIAN_SIGNED_INDICES="1") == plain
    assert run("bounds", NUMBA_BOUNDSCHECK="1") == plain


@pytest.mark.parametrize("kind", ["cap", "chute", "variable", "isotropic"])
def test_settle_faces_twin_conserves_and_holds(kind):
    """The rest test's deadlock resolution: faces between cells that stayed at rest, which static
    friction does not hold, are brought to the nearest gradient it holds by a conservative transfer
    (kernel and twin equal; the volume is kept; every face settled holds afterwards unless limited by
    the thickness the giving cell has; cells not rested, moving or frozen are untouched)."""
    setup = fv.build(_scene(kind), 20, fv.Options(scheme="kt"))
    rng = np.random.default_rng(13)
    h, q, frozen = _random_state(setup, rng, frac_frozen=0.1)
    q[rng.random(q.size) < 0.6] = 0.0
    rested = rng.random(h.size) < 0.8
    g, n = K.G, setup.n
    h0 = h.copy()
    hk = h.copy()
    m = K.settle_faces(setup.code, hk, q, rested, frozen, g, g + n - 1, setup.geos, setup.par, 1.0, 2.5)
    hn, mn = K.settle_faces_np(setup.code, h, q, rested, frozen, g, g + n - 1, setup.geos, setup.par, 1.0, 2.5)
    assert m == mn and m > 0
    np.testing.assert_allclose(hk, hn, rtol=1e-13, atol=1e-15)
    assert abs(hk.sum() - h0.sum()) <= 1e-13 * h0.sum()
    assert np.all(hk >= 0.0)
    touched = np.nonzero(hk != h0)[0]
    assert not np.any(frozen[touched]) and np.all(rested[touched]) and np.all(q[touched] == 0.0)
    # the last face moved holds (none after it moved its cells again), unless the transfer was limited
    ex = K.face_excess_np(setup.code, hk, setup.geos, setup.par, 1.0, 2.5)
    j = int(touched.max()) - 1
    if min(hk[j], hk[j + 1]) > 0.0:
        assert ex[j] == 0.0
    # repeated passes end (the cascade terminates) in a state every considered face holds, which a
    # further pass keeps bit for bit
    for _ in range(500):
        if K.settle_faces(setup.code, hk, q, rested, frozen, g, g + n - 1, setup.geos, setup.par, 1.0, 2.5) == 0:
            break
    else:
        raise AssertionError("settling did not end in 500 passes")
    ex = K.face_excess_np(setup.code, hk, setup.geos, setup.par, 1.0, 2.5)
    thr = setup.par[K.P_HREST]
    j = np.arange(g, g + n - 1)
    cand = (~frozen[j] & ~frozen[j + 1] & rested[j] & rested[j + 1] & (q[j] == 0.0) & (q[j + 1] == 0.0)
            & (hk[j] > thr) & (hk[j + 1] > thr))
    assert np.all(ex[j][cand] == 0.0)
    h4 = hk.copy()
    assert K.settle_faces(setup.code, h4, q, rested, frozen, g, g + n - 1, setup.geos, setup.par, 1.0, 2.5) == 0
    assert np.array_equal(h4, hk)


def _admissible_ramp(setup):
    """A wet state whose every face is in static equilibrium: the gradient that balances gravity with
    K halfway between K_act and K_pass (a K in the set, so the face holds), ghosts filled."""
    g, n, dx = K.G, setup.n, setup.dx
    par = setup.par
    kmid = 0.5 * (par[K.P_KACT] + par[K.P_KPASS])
    h = np.zeros(setup.h0.size)
    h[g] = 0.2
    for j in range(g, g + n - 1):
        h[j + 1] = h[j] + dx * setup.geos[2, j] / (par[K.P_EPS] * kmid * setup.geos[3, j])
    q = np.zeros_like(h)
    K.fill_ghosts(h, q, n, True)
    return h, q


@pytest.mark.parametrize("kind", ["cap", "chute", "variable", "drag"])
def test_end_game_twin_and_its_conditions(kind):
    """The stopping criterion (kernel and twin equal): a deposit whose cells that are not held have
    flowed and are slower than tau R is stopped (nonzero): at rest (1) when it is statically
    admissible, 2 when one face friction does not hold (the deadlock's settle follows); one fast cell
    or one cell that never flowed, and it is not (0); a film (h <= h_rest) does not count, however
    fast."""
    setup = fv.build(_scene(kind), 20, fv.Options(scheme="nt"))
    g, n, N = K.G, setup.n, setup.h0.size
    par, code = setup.par, setup.code
    lo, hi = g, g + n - 1
    rng = np.random.default_rng(5)
    tau = 0.01
    rear, front = 1.0, 2.5
    h, q = _admissible_ramp(setup)
    i = np.arange(N)
    u_stop = tau * K.resist_np(code, 0.0, h, setup.geo[1], setup.geo[4], setup.geo[0], par, rear, front)

    def both(h, q, held, flowed):
        a = K._end_game(code, h, q, held, flowed, lo, hi, setup.geo, setup.geos, par, rear, front, n, tau)
        b = K.end_game_np(code, h, q, held, flowed, lo, hi, setup.geo, setup.geos, par, rear, front, n, tau)
        assert a == b
        return a

    held = rng.random(N) < 0.3
    flowed = np.ones(N, dtype=np.bool_)
    slow = h * u_stop * rng.uniform(-0.99, 0.99, N) * ~held
    assert both(h, slow, held, flowed) == 1
    k = g + n // 2
    while held[k]:
        k += 1
    fast = slow.copy()
    fast[k] = 1.01 * h[k] * u_stop[k]
    assert both(h, fast, held, flowed) == 0
    fresh = flowed.copy()
    fresh[k] = False
    assert both(h, slow, held, fresh) == 0
    assert both(h, slow, held | (i == k), fresh) == 1     # held cells need not have flowed
    bent = h.copy()
    bent[k + 1:hi + 1] += 20.0 * (h[k + 1] - h[k])    # the face k+1/2 21 times as steep, the others as before
    K.fill_ghosts(bent, slow, n, True)
    assert not K.face_holds_np(code, bent, setup.geos, par, rear, front)[k]
    assert both(bent, slow, held, flowed) == 2
    assert both(bent, fast, held, flowed) == 0
    film = h.copy()
    film[k] = 0.5 * par[K.P_HREST]
    film_q = slow.copy()
    film_q[k] = film[k] * 10.0                        # a fast film
    assert both(film, film_q, held, flowed) == 1
    # random states: the twin agrees (mostly not at rest)
    for _ in range(20):
        hr, qr, _ = _random_state(setup, rng)
        qr *= rng.choice([1e-6, 1e-3, 1.0])
        hr = np.where(rng.random(N) < 0.5, h, hr)
        both(hr, qr, rng.random(N) < 0.5, rng.random(N) < 0.9)


@pytest.mark.parametrize("flowed", [False, True])
def test_nt_projection_of_a_parabolic_flank(flowed):
    """F31 (stress_findings.md): the NT pair's projection onto the staggered grid and back, with no flux
    (dt -> 0), on a parabolic cap at rest (16 cells). The net volume through a base face over the pair is
    ``T = R_i - L^s_i`` (the right half of base cell i less the left half of staggered cell i). In cells
    that have not flowed (MC slopes, the second-order slope next to the margin cell) no volume crosses
    the faces of the flanks; the cells at the top and the margin cells themselves move at most a small
    fraction of that. With the run's minmod slopes (cells that have flowed) every flank face carries a
    quarter of the second difference towards the margin: the transport that carried a creeping pile
    down its thickness gradient whatever its velocity. (The limited projection, ``nt_projection =
    "limited"``; the default memory projection removes the rest: test_nt_memory_projection_at_rest.)"""
    setup = fv.build(_scene("cap"), 20, fv.Options(scheme="nt", nt_projection="limited"))
    N, n, G = setup.h0.size, setup.n, K.G
    dx = setup.dx
    # the cap over cells 2 .. 17 (the margins at faces 2 and 18): exact cell averages of 1 - x^2
    edges = (np.arange(n + 1) - 10.0) / 8.0
    prim = np.clip(edges, -1.0, 1.0) - np.clip(edges, -1.0, 1.0) ** 3 / 3.0
    h = np.zeros(N)
    h[G:G + n] = np.diff(prim) * 8.0
    q = np.zeros(N)
    K.fill_ghosts(h, q, n, True)
    frozen = np.zeros(N, dtype=np.bool_)
    fl = np.full(N, flowed)
    dt, umax = 1e-12 * dx, 1.0
    hs, qs, _, half_r, _ = K.nt_half_np(setup.code, h, q, frozen, True, G - 1, G + n - 1, 0, dt, umax, setup.geo,
                                        setup.geos, setup.par, 1.0, 2.5, fl)
    K.fill_ghosts(hs, qs, n, True)   # (the staggered ghosts: no mass reaches them)
    _, _, _, _, half_ls = K.nt_half_np(setup.code, hs, qs, frozen, False, G, G + n - 1, -1, dt, umax, setup.geos,
                                       setup.geo, setup.par, 1.0, 2.5, fl)
    T = (half_r - half_ls)[G:G + n]           # T[i]: the face between cells i and i+1
    d2 = 2.0 / 64.0                           # |second difference| of the cell averages
    # (cells 2 .. 17 wet: cell 2 the margin cell, 3 next to it, the top at face 9 | 10)
    if not flowed:
        np.testing.assert_allclose(T[4:7], 0.0, atol=1e-12)      # faces 4 | 5 ... 6 | 7
        np.testing.assert_allclose(T[12:15], 0.0, atol=1e-12)    # faces 12 | 13 ... 14 | 15
        assert np.max(np.abs(T)) < 0.08 * d2                     # the top (MC clips the extremum), the margins
    else:
        np.testing.assert_allclose(T[2:8], -d2 / 8.0, rtol=1e-9)     # faces 2 | 3 ... 7 | 8: towards the rear
        np.testing.assert_allclose(T[11:17], d2 / 8.0, rtol=1e-9)    # faces 11 | 12 ... 16 | 17: the front



@pytest.mark.parametrize("kind", ["cap", "no_pressure"])
@pytest.mark.parametrize("wall", [False, True])
def test_nt_memory_projection_at_rest(kind, wall):
    """nt_projection "memory" (the default; stress_findings.md F29/F31, nt12 addendum): the pair's
    projection onto the staggered grid and back, with no flux (dt -> 0), on a cap at rest whose slopes
    are limited at the margins, at the top and (``wall``) at the mirror's flat wall cell, a cap's rear on
    the wall. The net volume through a base face over the pair, ``T = R_i - L^s_i``, is
    ``w (S - M)/8`` with S the limited staggered slope, M the memory slope (the base halves back) and w
    the local Courant number over the pair's: no volume crosses a face where nothing moves and there is
    no pressure wave speed (no earth pressure), nor at a margin or at the wall's kink (only |u| counts
    there); with the limited (minmod) projection the flank faces carry an eighth of the second difference
    (0.4 % of the cap's peak) per pair."""
    G = K.G
    n = 20
    edges = (np.arange(n + 1) - (8.0 if wall else 10.0)) / 8.0    # the rear margin on the wall, or at cell 2
    prim = np.clip(edges, -1.0, 1.0) - np.clip(edges, -1.0, 1.0) ** 3 / 3.0

    def transfer(projection):
        setup = fv.build(_scene(kind), n, fv.Options(scheme="nt", nt_projection=projection))
        N = setup.h0.size
        h = np.zeros(N)
        h[G:G + n] = np.diff(prim) * 8.0
        q = np.zeros(N)
        K.fill_ghosts(h, q, n, True)
        frozen = np.zeros(N, dtype=np.bool_)
        fl = np.ones(N, dtype=np.bool_)
        dt, umax = 1e-12 * setup.dx, 1.0
        mem = np.zeros(N)
        hs, qs, _, half_r, _ = K.nt_half_np(setup.code, h, q, frozen, True, G - 1, G + n - 1, 0, dt, umax,
                                            setup.geo, setup.geos, setup.par, 1.0, 2.5, fl, memory=mem)
        K.fill_ghosts_stag(hs, qs, n, True)
        _, _, _, _, half_ls = K.nt_half_np(setup.code, hs, qs, frozen, False, G, G + n - 1, -1, dt, umax,
                                           setup.geos, setup.geo, setup.par, 1.0, 2.5, fl, memory=mem)
        T = (half_r - half_ls)[G:G + n]            # T[i]: the face between cells i and i+1
        # the kinks: the staggered cell centred on face i, or a staggered neighbour, outside the pile
        # (h <= h_front), and the wall's two staggered cells where h rises away from the wall
        k = np.arange(G, G + n)
        hf = setup.par[K.P_HFRONT]
        kink = (hs[k - 1] <= hf) | (hs[k] <= hf) | (hs[k + 1] <= hf) | ((k <= G) & (hs[G - 1] < hs[G]))
        return T, h[G:G + n], kink

    T, h, kink = transfer("memory")
    Tl, _, _ = transfer("limited")
    assert np.max(np.abs(Tl[:-1])) > 3e-3 * h.max()
    assert np.count_nonzero(kink & (np.abs(Tl) > 1e-4)) >= 2
    if wall:
        # the limited projection fills the flat wall cell from the next one, 3 % of the peak per pair (F29)
        assert Tl[0] < -0.03 * h.max() and abs(T[0]) < 1e-15
    if kind == "no_pressure":
        np.testing.assert_allclose(T, 0.0, atol=1e-15)
    else:
        np.testing.assert_allclose(T[kink], 0.0, atol=1e-15)
        assert np.all(np.abs(T) <= np.abs(Tl) + 1e-15)

def _kt_stage_both(setup, h, q, held=None, flowed=None):
    """One KT stage of the kernel and of its twin (no cell frozen): (h1 kernel, h1 twin, faces of the kernel)."""
    n, N = setup.n, h.size
    frozen = np.zeros(N, dtype=np.bool_)
    held = np.zeros(N, dtype=np.bool_) if held is None else held
    flowed = np.zeros(N, dtype=np.bool_) if flowed is None else flowed
    lo, hi = K.G, K.G + n - 1
    h1, q1 = h.copy(), q.copy()
    w = np.zeros((18, N))
    K.kt_stage(setup.code, h, q, h1, q1, frozen, held, flowed, lo, hi, lo, hi, -1.0, setup.geo, setup.par, w,
               np.zeros(N), np.zeros(N), 1.0, 2.5, n)
    h1n = K.kt_stage_np(setup.code, h, q, frozen, -1.0, setup.geo, setup.par, n, 1.0, 2.5, held=held,
                        flowed=flowed)[0]
    return h1, h1n, (w[1].copy(), w[0].copy())


@pytest.mark.parametrize("lim", range(4))
def test_wall_rules_exact_for_a_linear_pile_and_twins(lim):
    """F29: where h rises away from the wall the wall cell takes its inner slope (the mirror made it flat) and a
    wall cell holding less than half its neighbour's slope the margin wedge (_wall_slope, _wall_wedge; KT's
    reconstruction and held_cells). For a linear h at the wall, h(0) = H >= 0: the face values are exact (the
    wall face h(0), even across the wall: no mass flux through it), in the twin and in the kernel's KT stage.
    The twins agree on random states, also with a thin wall cell (the wedge) and with h falling away from the
    wall (where the rules do not act)."""
    setup = fv.build(_scene("isotropic"), 20, fv.Options(scheme="kt", limiter=LIMITERS[lim]))
    g, n, N = K.G, setup.n, setup.h0.size
    dx = setup.dx
    thr = setup.par[K.P_HFRONT]
    x = (np.arange(N) - g + 0.5) * dx
    for H in (0.0, 0.3):
        h = np.where(np.arange(N) >= g, H + 2.0 * x, 0.0)
        h[g + 12:] = 0.0
        q = np.zeros(N)
        K.fill_ghosts(h, q, n, True)
        hw, he = K.hfaces_np(h, lim, thr, wall=True)
        np.testing.assert_allclose(hw[g:g + 4], H + 2.0 * (x[g:g + 4] - 0.5 * dx), rtol=1e-13, atol=1e-15)
        np.testing.assert_allclose(he[g:g + 4], H + 2.0 * (x[g:g + 4] + 0.5 * dx), rtol=1e-13, atol=1e-15)
        assert he[g - 1] == hw[g]
        h1, h1n, (kw, ke) = _kt_stage_both(setup, h, q)
        np.testing.assert_allclose(kw[g:g + 4], hw[g:g + 4], rtol=1e-13, atol=1e-15)
        np.testing.assert_allclose(ke[g - 1:g + 4], he[g - 1:g + 4], rtol=1e-13, atol=1e-15)
        np.testing.assert_allclose(h1[g:g + n], h1n[g:g + n], rtol=1e-13, atol=1e-15)
    rng = np.random.default_rng(29)
    acted = {"slope": 0, "wedge": 0, "flat": 0}
    for _ in range(40):
        h = np.abs(rng.normal(0.5, 0.3, N))
        kind = rng.integers(3)
        if kind == 0:
            h[g + 1] = h[g] + abs(rng.normal(0.0, 0.3))         # rising away from the wall
        elif kind == 1:
            h[g] = 10.0 ** rng.uniform(-3, -1.5)                 # a thin wall cell: the wedge
            h[g + 1] = 0.3 + h[g] + rng.random()
            h[g + 2] = h[g + 1] + 0.2 + rng.random()
        else:
            h[g + 1] = h[g] * rng.uniform(0.2, 1.0)             # falling: the rules do not act
        q = h * rng.normal(0.2, 0.4, N)
        K.fill_ghosts(h, q, n, True)
        side = K._wall_wedge(h, g, K.hslope_np(h, lim, thr)[g + 1], thr)[0]
        s0 = K._wall_slope(h, g, 0.0, thr)
        acted["wedge" if side else ("slope" if s0 != 0.0 else "flat")] += 1
        held = rng.random(N) < 0.3
        flowed = rng.random(N) < 0.7
        h1, h1n, _ = _kt_stage_both(setup, h, q, held, flowed)
        np.testing.assert_allclose(h1[g:g + n], h1n[g:g + n], rtol=1e-13, atol=1e-15)
        hw, he = K.hfaces_np(h, lim, thr, wall=True)
        assert he[g - 1] == hw[g] and hw[g] >= 0.0
    assert min(acted.values()) > 0, acted


def test_march_does_not_depend_on_an_output_inside_the_last_step():
    """advance (ST_KEEP): a call that ends inside a step (an output) leaves the step it decided to the next
    call, which takes it without classifying the state again. Classified again, the state gave another
    result (the frozen cells' rested flags are set before the step): on this scene (fuzz regression
    wall-profile-cap-output-stop, KT 20 cells) an output at t = 9.24 made the march stop at 9.1995, after
    that output had shown motion; without the output it stops at 9.2706. Both now stop at the same time,
    with the same final state. Since session 13 (kt14: an outward-moving margin wedge's top at most the inner
    neighbour's face value, :func:`eulerian._kernels._kt_recon`) the scene no longer stops at 9.27 with its
    front at the bed's end: its pile slides back down the counter-slope and stops at t = 37.592 in the valley,
    as main's KT and NT do at 40 cells (37.33, 36.36); the last step is 37.554 -> 37.592, and the output
    inside it is taken at 37.57."""
    from tests.stress.test_fuzz import REGRESSIONS
    data, cells = REGRESSIONS["wall-profile-cap-output-stop"]
    setup = fv.build(sh.scene_from_dict(data, source="<test>"), cells, fv.Options(scheme="kt"))
    ends = []
    for outputs in ([37.4, 37.7], [37.4, 37.57, 37.65, 37.7]):
        m = fv.March(setup)
        for t in outputs:
            m.advance_to(t)
            if m.stop_time is None:
                h, q = m.physical()
                assert np.any(q != 0.0)
        ends.append((m.stop_time, m.steps, m.h.copy()))
    assert ends[0][0] is not None and ends[0][0] > 37.57
    assert ends[0][0] == ends[1][0] and ends[0][1] == ends[1][1]
    assert np.array_equal(ends[0][2], ends[1][2])


@pytest.mark.parametrize("scheme", ["kt", "nt"])
def test_output_just_after_the_march_time(scheme):
    """An output a tiny interval after the march's time (below A_COLLAPSE cfl dx; fuzz regression
    wall-profile-cap-short-output: 2.2e-8): its copy of the step runs in full (_kt_pair took a given dt that
    short for a collapse and returned after the first stage, and the copy combined it with a stale second
    stage: 4.1e-4 of mass lost in that output). The output is the state to within the tiny step, mass with
    what left conserved."""
    setup = fv.build(sh.load_scene("pluss87"), 40, fv.Options(scheme=scheme))
    m = fv.March(setup)
    m.advance_to(1.3)
    tm = m.t_march
    assert 1.0 < tm < 1.3
    g, n = K.G, setup.n
    h0 = m.h[g:g + n].copy()
    m = fv.March(setup)               # the same march (its steps do not depend on the output times)
    m.advance_to(tm + 1e-9 * setup.dx)
    assert m.t_march == tm
    h, q = m.physical()
    assert m.ready == 1
    assert np.max(np.abs(h - h0)) < 1e-6
    assert abs(h.sum() * setup.dx + m.mass_out - m.mass0) < 1e-12 * m.mass0


def test_excess_jump_diffuses_only_what_static_friction_cannot_hold():
    """KT's diffused jump at a face of material at rest or held (session 11): the excess of the free-surface
    jump D = h_R - h_L - dx s/beta over the static cone T = dx R/beta, bounded by the cells' content. It is 0
    on a face friction holds (an unheld flank where the plain diffusion lifts volume upslope), it has D's sign
    (so the diffusive flux -a/2 X moves volume down the free surface: beta D X >= 0, the gravity + pressure
    energy does not rise), and it is never more than a side holds."""
    dx, b, s, R = 0.0625, 0.0115, 0.37, 0.356       # arc-threshold-cap's rear: eps 0.01, zeta 21.8 deg, delta 21
    dbg, t = dx * s / b, dx * R / b
    # a flank thicker downslope whose surface lies within the cone: nothing, where h_R - h_L = 0.08 > 0
    assert K._excess_jump(0.03, 0.11, b, b, s, s, 2 * R, dx) == 0.0
    # beyond the cone: D - T or D + T
    hl, hr = 0.5, 0.5 + dbg + t + 0.2
    assert K._excess_jump(hl, hr, b, b, s, s, 2 * R, dx) == pytest.approx(0.2, rel=1e-12)
    hl, hr = 3.0, 3.0 + dbg - t - 0.3
    assert K._excess_jump(hl, hr, b, b, s, s, 2 * R, dx) == pytest.approx(-0.3, rel=1e-12)
    # frictionless, eps small: the apparent bed's jump dwarfs the layer, the excess is bounded by the content
    assert K._excess_jump(0.01, 0.2, b, b, s, s, 0.0, dx) == pytest.approx(-0.01, rel=1e-12)
    rng = np.random.default_rng(1111)
    for _ in range(2000):
        hl, hr = rng.random(2) * 2.0
        bl, br = 10.0 ** rng.uniform(-3, 0, 2)
        sl, sr = rng.uniform(-0.8, 0.8, 2)
        rs = rng.uniform(0.0, 1.5) * (rng.random() > 0.2)
        x = K._excess_jump(hl, hr, bl, br, sl, sr, rs, dx)
        bf = 0.5 * (bl + br)
        d = hr - hl - dx * 0.5 * (sl + sr) / bf
        assert x * d >= 0.0 and -hl <= x <= hr
        assert (x == 0.0) == (abs(d) <= dx * 0.5 * rs / bf or (d > 0 and hr == 0.0) or (d < 0 and hl == 0.0))
        assert abs(x) <= max(abs(d) - dx * 0.5 * rs / bf, 0.0) + 1e-15


def _front_stage(u_margin, u_nb, held_margin=False, held_cells=(10,), hm=0.008, flowed_margin=True):
    """One KT stage on a pile whose right margin is a convex toe (plane-profile-frictionless-front's front at
    t ~ 2.5, 16 cells): a thick cell (0.164, held), a thin one (0.0658) and the margin cell (hm) beside dry bed
    (``flowed_margin``: whether the margin cell has flowed); checks the numpy twin's new h against the kernel's
    and returns the margin cell's west face value, its inner neighbour's east face value, the wedge's top and
    the new h of the margin cell."""
    setup = fv.build(sh.load_scene("cap_plane"), 20, fv.Options(scheme="kt"))
    N, n, g = setup.h0.size, setup.n, K.G
    h, q = np.zeros(N), np.zeros(N)
    i = g + 12
    h[g:i - 2] = 0.5
    h[i - 2], h[i - 1], h[i] = 0.164, 0.0658, hm
    q[i - 1], q[i] = u_nb * h[i - 1], u_margin * h[i]
    K.fill_ghosts(h, q, n, True)
    frozen = np.zeros(N, dtype=np.bool_)
    held = np.zeros(N, dtype=np.bool_)
    for k in held_cells:
        held[g + k] = True
    held[i] = held_margin
    flowed = np.zeros(N, dtype=np.bool_)
    flowed[i] = flowed_margin
    w = np.zeros((18, N))
    ds, rs = np.zeros(N), np.zeros(N)
    h1 = h.copy()
    K.kt_stage(setup.code, h, q, h1, q.copy(), frozen, held, flowed, g, g + n - 1, g, g + n - 1, -1.0,
               setup.geo, setup.par, w, ds, rs, 0.0, 1.0, n)
    h1n, *_ = K.kt_stage_np(setup.code, h, q, frozen, -1.0, setup.geo, setup.par, n, 0.0, 1.0, held=held,
                            flowed=flowed)
    s = min(h[i - 2] - h[i - 1], 2.0 * (h[i - 1] - h[i]))   # the inner neighbour's slope (next to the margin)
    np.testing.assert_allclose(h1[g:g + n], h1n[g:g + n], rtol=1e-13, atol=1e-15)   # the twin's rule
    return w[1, i], w[0, i - 1], math.sqrt(2.0 * h[i] * s), h1n[i]


def test_kt_front_wedge_top_at_most_the_neighbours_face():
    """A margin wedge of a cell that has flowed, moving outward (a front) or at rest and not held, has its top
    at most the inner neighbour's face value (session 13, kt14; session 14, kt15; fuzz
    plane-profile-frictionless-front, chute-threshold-box): its top sqrt(2 h s) is above that face on a convex
    toe, and the central diffusion against it fed the moving front cell too little (its momentum grew while
    nothing left it: the energy rose) or, at rest, lifted its volume into the thicker neighbour. A draining
    margin (moving inward) and a held one keep the wedge."""
    for um, un in [(0.12, 0.06), (0.0, 0.0)]:
        west, nb, top, _ = _front_stage(um, un)
        assert top > nb >= 2.0 * 0.008                 # the wedge's top would be above the neighbour's face
        assert west == nb                              # the top clamped at it (a wedge of that top)
        west, nb, top, _ = _front_stage(um, un, hm=0.0199)
        assert top > 2.0 * 0.0199 > nb                 # the clamped wedge would not hold the cell's volume
        assert west == pytest.approx(2.0 * 0.0199, rel=1e-15)   # the linear faces (margin slope 2 h)
    for um, un, held_margin in [(-0.05, -0.02, False), (0.0, 0.0, True)]:
        for hm in (0.008, 0.0199):
            west, nb, top, _ = _front_stage(um, un, held_margin=held_margin, hm=hm)
            assert west == pytest.approx(top, rel=1e-15)   # the wedge kept


def test_kt_front_wedge_kept_where_the_margin_never_flowed():
    """The clamp of the front wedge's top acts only in a margin cell that has flowed (session 14, kt15): a
    margin cell that has never flowed (a released margin in its first steps) keeps the wedge of main, moving
    outward or at rest. On drag_thin_margins (KT, 400 cells) this leaves out the first stage of the two
    released-front cells, and the run rests at t = 94.04 (100.35 without the gate, past the slow rest test's
    t_max of 100; main 92.63). The control: the same states with the margin cell flowed are clamped."""
    for um, un in [(0.12, 0.06), (0.0, 0.0)]:
        for hm in (0.008, 0.0199):
            west, nb, top, h_kept = _front_stage(um, un, hm=hm, flowed_margin=False)
            assert top > nb                                # the wedge's top above the neighbour's face
            assert west == pytest.approx(top, rel=1e-15)   # the wedge kept (main's reconstruction)
            west_c, _, _, h_clamped = _front_stage(um, un, hm=hm, flowed_margin=True)
            assert west_c < top                            # control: clamped once the cell has flowed
            assert h_clamped != h_kept                     # and the stage's new h differs


def _stop_front(ts, stopped=(True, True), held_at=2, flowed=True, dt=0.1):
    """_kt_stop_front_dt on a row of 10 cells: cells 3 and 4 move at the step's start (q > 0, stop times ``ts``
    under the resistance r = 0.2 h and no drive), ``stopped`` says which of them the first stage stopped (q1 = 0),
    the cell ``held_at`` is held (None: none), every other cell moves on."""
    n = 10
    h = np.full(n, 0.01)
    r = 0.2 * h
    d = np.zeros(n)
    q = np.full(n, 0.05 * 0.01)
    q1 = q.copy()
    for k, (i, t) in enumerate(zip((3, 4), ts)):
        q[i] = t * r[i]
        if stopped[k]:
            q1[i] = 0.0
    held = np.zeros(n, dtype=np.bool_)
    if held_at is not None:
        held[held_at] = True
        q[held_at] = q1[held_at] = 0.0
    fl = np.full(n, bool(flowed))
    par = np.zeros(K.P_SIZE)
    par[K.P_HREST] = 1e-4
    return K._kt_stop_front_dt(h, q, h.copy(), q1, d, r, 1, n - 2, np.zeros(n, dtype=np.bool_), held, fl, dt, par)


def test_kt_step_resolves_a_stop_front():
    """A stop front that would cross two cells in one KT step (session 15, kt16; F33): two neighbours next to a held
    cell that both stop in the first stage, 0.05 apart, shorten the step of 0.1 to 0.05, so that the held region
    grows by at most one cell per step (fuzz profile-box-pressureless-staircase and profile-cap-pressureless-
    staircase: a front locked at two cells per step made an odd-even staircase of the deposit). Controls, each
    leaving the step alone: only one of them stops; no held neighbour (a pair stopping inside a moving region:
    wall-frictionless-rear-profile's creeping rear); cells that have not flowed; a front faster than four cells
    per step (stops less than dt / 4 apart)."""
    assert _stop_front((0.01, 0.06)) == pytest.approx(0.05, rel=1e-12)
    assert _stop_front((0.06, 0.01)) == pytest.approx(0.05, rel=1e-12)          # either order
    assert _stop_front((0.01, 0.06), held_at=5) == pytest.approx(0.05, rel=1e-12)  # the held cell ahead
    assert _stop_front((0.01, 0.06), stopped=(True, False)) == 0.1
    assert _stop_front((0.01, 0.06), held_at=None) == 0.1
    assert _stop_front((0.01, 0.06), held_at=7) == 0.1                          # held, but not next to the pair
    assert _stop_front((0.01, 0.06), flowed=False) == 0.1
    assert _stop_front((0.01, 0.03)) == 0.1                                     # 0.02 < dt / 4
