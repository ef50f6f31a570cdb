"""Kernels of the Lagrangian scheme (HSN89 Eqs. 6-13): each numba kernel equals its numpy twin, and the
identities the scheme relies on hold (mass per cell, exact gradients of a parabola, rest stays rest).

Also passes with ``NUMBA_DISABLE_JIT=1`` (the kernels then run as plain Python).
"""

from __future__ import annotations

import numpy as np
import pytest

import savage_hutter as sh
from lagrangian import _kernels as K
from lagrangian import moving_mesh as mm

#: the solvers' kernels these tests run (tests/conftest.py: the warm-up they wait for): the Lagrangian kernels only
SOLVER_KERNELS = ("lagrangian",)

RTOL = 1e-12


def _state(scene_name, cells=24, seed=0, changes=None, viscosity="explicit", mu=0.02, moving=True, form="paper",
           pressure="paper", k_form="node", shock=0.0, friction="node", drag_form=None):
    """A perturbed mesh on a scene: non-uniform spacing, velocities of both signs."""
    scene = sh.load_scene(scene_name)
    if changes:
        scene = scene.with_changes(changes)
    terms = mm.build_terms(scene, mm.Options(mu=mu, viscosity=viscosity, viscosity_form=form,
                                             pressure_form=pressure, k_form=k_form, shock_viscosity=shock,
                                             friction_form=friction, drag_form=drag_form))
    xi, mass, h, u = mm.initial_mesh(scene, cells)
    rng = np.random.default_rng(seed)
    dx = xi[1] - xi[0]
    xi = xi + 0.3 * dx * rng.uniform(-1.0, 1.0, xi.size)
    xi = xi + 2.0  # onto the curved part of a chute for some scenes
    h = mass / np.diff(xi)
    if moving:
        u = 0.5 + 0.4 * rng.standard_normal(xi.size)
    return scene, terms, xi, mass, h, u


CASES = [
    ("pluss87", None, "explicit"),            # pressure, Coulomb with curvature, explicit viscosity
    ("pluss87", None, "implicit"),            # the same, implicit viscosity
    ("fig8", None, "explicit"),               # variable friction, Eq. (20)
    ("fig7", {"effects": {"drag": 0.02}}, "implicit"),       # drag, curvature on the arc
    ("cap_plane", {"effects": {"earth_pressure": "off"}}, "explicit"),  # no pressure term
    ("cap_plane", {"effects": {"earth_pressure": "isotropic"}}, "explicit"),
    ("pluss87", None, "explicit", "dissipative"),   # the dissipative viscosity, explicit
    ("pluss87", None, "implicit", "dissipative"),   # ... and implicit
    ("fig7", {"effects": {"drag": 0.02}}, "explicit", "dissipative"),
    ("pluss87", None, "explicit", "dissipative_h2"),
    ("fig8", None, "implicit", "dissipative_h2"),
    ("pluss87", None, "explicit", "dissipative", "energy"),  # the energy-consistent pressure force
    ("fig7", {"effects": {"drag": 0.02}}, "implicit", "paper", "energy"),
    ("pluss87", None, "explicit", "paper", "paper", "dual"),  # K of the dual cell (F34)
    ("fig8", None, "implicit", "dissipative", "energy", "dual"),
    ("pluss87", None, "explicit", "paper", "paper", "dual", 1.0),  # the shock viscosity (F34)
    ("fig7", {"effects": {"drag": 0.02}}, "implicit", "dissipative", "paper", "dual", 2.0),
    ("cap_plane", {"effects": {"earth_pressure": "off"}}, "explicit", "dissipative", "paper", "node", 0.5),
    ("pluss87", None, "explicit", "dissipative", "energy", "dual", 0.5, "dual"),  # friction of the dual cell
    ("fig8", None, "implicit", "dissipative", "energy", "dual", 0.5, "dual"),     # ... with variable friction
    ("fig7", {"effects": {"drag": 0.02}}, "explicit", "paper", "paper", "node", 0.0, "dual"),
    ("pluss87", None, "explicit", "dissipative", "energy", "dual_update", 0.5, "dual"),  # the update gate (F35)
    ("fig8", None, "implicit", "dissipative", "energy", "dual_update", 0.5, "dual"),
    ("pluss87", None, "explicit", "dissipative", "energy", "dual_update", 0.5, "partly_held"),  # F36, session 11
    ("fig8", None, "implicit", "dissipative", "paper", "dual", 0.5, "partly_held"),
    ("cap_plane", None, "explicit", "paper", "paper", "node", 0.0, "partly_held"),
    ("pluss87", None, "explicit", "dissipative", "energy", "dual_smooth", 1.0, "dual"),  # smoothed cell K (session 13)
    ("fig7", {"effects": {"drag": 0.02}}, "implicit", "dissipative", "energy", "dual_smooth", 1.0, "dual"),
    ("pluss87", None, "explicit", "dissipative", "energy", "dual_update", 1.0, "released"),  # F36, session 13
    ("fig8", None, "implicit", "dissipative", "paper", "dual", 0.5, "released"),
    ("cap_plane", None, "explicit", "paper", "paper", "node", 0.0, "released"),
    ("pluss87", None, "explicit", "dissipative", "energy", "dual_update", 1.0, "swept"),  # session 14 (lagr15)
    ("fig8", None, "implicit", "dissipative", "paper", "dual", 0.5, "swept"),
    ("pluss87", None, "explicit", "dissipative", "energy", "dual_stop", 1.0, "swept"),  # session 15 (lags16)
    ("fig8", None, "implicit", "dissipative", "paper", "dual_stop", 1.0, "swept"),
    ("cap_plane", None, "explicit", "dissipative", "energy", "dual_stop", 1.0, "released"),
]
# (name, changes, viscosity, form, pressure, k_form, shock_viscosity, friction_form)
CASES = [c + ("paper", "paper", "node", 0.0, "node")[len(c) - 3:] for c in CASES]


def _ids(c):
    return (f"{c[0]}-{c[2]}-{c[3]}" + ("-" + "-".join(f"{k}" for k in c[1]["effects"]) if c[1] else "")
            + ("-energy-pressure" if c[4] == "energy" else "") + ("-dual-k" if c[5] == "dual" else "")
            + ("-dual-update-k" if c[5] == "dual_update" else "") + ("-dual-smooth-k" if c[5] == "dual_smooth" else "")
            + ("-dual-stop-k" if c[5] == "dual_stop" else "")
            + (f"-shock{c[6]:g}" if c[6] else "") + ("-dual-friction" if c[7] == "dual" else "")
            + ("-partly-held" if c[7] == "partly_held" else "") + ("-swept" if c[7] == "swept" else ""))


# ---------------------------------------------------------------------------------------------------
# composition of the terms from the effects
def _on(t):
    """Is a term argument's effect on (its flag; the curvature: break points given)?"""
    return t[0].size > 0 if isinstance(t[0], np.ndarray) else t[-1] == K.ON


def test_terms_follow_the_effects():
    t = mm.build_terms(sh.load_scene("pluss87"), mm.Options())
    assert _on(t.pressure) and _on(t.coulomb) and _on(t.curvature)
    assert not _on(t.variable) and not _on(t.drag) and _on(t.visc) and not _on(t.implicit)
    t = mm.build_terms(sh.load_scene("cap_plane"), mm.Options(mu=0.0, viscosity="implicit"))
    assert not _on(t.curvature)  # a plane has no curvature
    assert not _on(t.visc) and not _on(t.implicit)  # mu = 0: no viscosity at all
    t = mm.build_terms(sh.load_scene("fig8"), mm.Options(viscosity="implicit"))
    assert not _on(t.coulomb) and _on(t.variable) and _on(t.implicit)
    off = sh.load_scene("cap_plane").with_changes({"effects": {"earth_pressure": "off", "drag": 0.1}})
    t = mm.build_terms(off, mm.Options())
    assert not _on(t.pressure) and _on(t.drag) and t.drag[0] == pytest.approx(0.1 / off.eps)
    assert K.plain_term(t.pressure, "pressure") is None and K.plain_term(t.drag, "drag") == t.drag[:3]
    nocurv = sh.load_scene("pluss87").with_changes({"effects": {"curvature": False}})
    assert K.plain_curvature(mm.build_terms(nocurv, mm.Options()).curvature) is None


def test_terms_have_one_type_whatever_the_effects():
    """Every scene and option gives the kernels arguments of the same numba types (an effect that is off
    is its tuple with the flag OFF, the curvature three empty arrays), so one compiled signature of each
    kernel serves every run; the twins refuse a tuple without its flag."""
    import numba
    types = set()
    for name, changes in (("pluss87", None), ("cap_plane", {"effects": {"earth_pressure": "off", "drag": 0.1}}),
                          ("fig8", None), ("fig7", {"effects": {"drag": 0.02}})):
        scene = sh.load_scene(name).with_changes(changes) if changes else sh.load_scene(name)
        for opts in (mm.Options(), mm.Options(mu=0.0), mm.Options(viscosity="implicit", viscosity_form="dissipative"),
                     mm.Options(shock_viscosity=1.0, k_form="dual_update", friction_form="dual")):
            t = mm.build_terms(scene, opts)
            types.add(tuple(numba.typeof(x) for x in (*t.bed, *t.kernel_args())))
    assert len(types) == 1
    assert K.term("visc") == (0.0, 0.0, K.OFF) and K.term("visc", (0.02, K.PAPER)) == (0.02, K.PAPER, K.ON)
    with pytest.raises(ValueError):
        K.plain_term((0.02, K.PAPER), "visc")
    with pytest.raises(ValueError):
        K.term("shock", (0.5, 1.0))


@pytest.mark.parametrize("bad", [dict(mu=-0.1), dict(cfl=0.0), dict(cfl=1.5), dict(viscosity="crank"),
                                 dict(viscosity_form="none"), dict(pressure_form="dissipative"),
                                 dict(friction_form="mean"), dict(friction_form="partly"),
                                 dict(drag_form="central"), dict(drag_form=1.0)])
def test_options_are_checked(bad):
    with pytest.raises(ValueError):
        mm.Options(**bad)


# ---------------------------------------------------------------------------------------------------
# numba kernel == numpy twin
def test_lam_kappa_matches_bed():
    bed = sh.load_scene("pluss87").bed
    x = np.concatenate([np.linspace(-1.0, bed.end + 1.0, 301), bed.s])
    seg = np.ascontiguousarray(bed.lam_kappa_segments)
    np.testing.assert_array_equal(K.lam_kappa_np(x, bed.s, seg), bed.lam_kappa(x))


def test_node_forces_sweep_the_bed_like_the_core():
    """The kernel's segment sweep gives the core's zeta(xi), also on break points and beyond the ends, and
    lambda kappa averaged over the dual cells (friction = tan delta (cos zeta + lambda kappa u^2) exposes
    both). The average, not the point value: a boundary crossing a jump of lambda kappa (the start and
    end of the arc) would otherwise get the whole centrifugal load at once, which left a two-cell
    ripple in h behind the run-out shock (F4)."""
    scene = sh.load_scene("pluss87")
    bed = scene.bed
    terms = mm.build_terms(scene, mm.Options(mu=0.0))
    xi = np.unique(np.concatenate([np.linspace(-0.5, bed.end + 0.5, 200), bed.s]))
    n1 = xi.size
    u = np.full(n1, 0.7)
    h = np.ones(n1 - 1)
    a, r, cz = np.empty(n1), np.empty(n1), np.empty(n1)
    K.node_forces(xi, u, h, h * np.diff(xi), np.ones(n1, np.int8), *terms.bed, K.term("pressure"),
                  *terms.force_args()[1:], a, r, cz, 0.0)
    np.testing.assert_allclose(a, np.sin(bed.zeta(xi)), rtol=1e-13, atol=1e-15)
    np.testing.assert_allclose(cz, np.cos(bed.zeta(xi)), rtol=1e-13)
    mu = terms.coulomb[0]
    # lambda kappa enters as its average over each boundary's dual cell (centre behind to centre ahead;
    # margins: margin to the margin cell's centre), here by a fine midpoint rule on the core's lam_kappa
    mid = 0.5 * (xi[1:] + xi[:-1])
    lo, hi = np.concatenate((xi[:1], mid)), np.concatenate((mid, xi[-1:]))
    q = (np.arange(20000) + 0.5) / 20000
    lk_avg = np.array([np.mean(bed.lam_kappa(a + q * (b - a))) for a, b in zip(lo, hi)])
    np.testing.assert_allclose(r, mu * (np.cos(bed.zeta(xi)) + lk_avg * 0.49), rtol=1e-4, atol=1e-12)
    np.testing.assert_allclose(K.lam_kappa_dual_np(xi, *terms.curvature[::2]), lk_avg, rtol=1e-4, atol=1e-12)
    # away from the break points the average is the point value
    far = np.array([np.all(np.abs(bed.s - x) > 0.05) for x in xi])
    np.testing.assert_allclose(r[far], mu * (np.cos(bed.zeta(xi[far])) + bed.lam_kappa(xi[far]) * 0.49), rtol=1e-12)


@pytest.mark.parametrize("case", CASES, ids=_ids)
def test_node_forces_twin(case):
    name, changes, visc, form, pressure, kf, cq, ff = case
    scene, terms, xi, mass, h, u = _state(name, changes=changes, viscosity=visc, form=form, pressure=pressure,
                                          k_form=kf, shock=cq, friction=ff)
    n1 = xi.size
    u[4:10] = 0.0  # a resting stretch: the static K applies at boundaries 5 ... 8 where they have moved
    u[11:14] = (-0.3, 0.0, 0.4)  # a stagnation point at boundary 12 (friction_form="dual": the mean friction)
    u[15:18] = (0.2, -0.05, 0.3)  # a boundary moving against both neighbours
    u[0:2] = 0.0
    moved = np.ones(n1, np.int8)
    moved[7] = 0
    a, r, cz = np.empty(n1), np.empty(n1), np.empty(n1)
    K.node_forces(xi, u, h, mass, moved, *terms.bed, *terms.force_args(), a, r, cz, 0.0)
    a2, r2, cz2 = K.node_forces_np(xi, u, h, mass, moved, *terms.bed, *terms.force_args())
    np.testing.assert_allclose(a, a2, rtol=RTOL, atol=1e-14)
    np.testing.assert_allclose(r, r2, rtol=RTOL, atol=1e-14)
    np.testing.assert_allclose(cz, cz2, rtol=RTOL)
    assert np.all(r >= 0.0)


@pytest.mark.parametrize("case", CASES, ids=_ids)
def test_stable_dt_twin(case):
    name, changes, visc, form, pressure, kf, cq, ff = case
    scene, terms, xi, mass, h, u = _state(name, changes=changes, viscosity=visc, form=form, pressure=pressure,
                                          k_form=kf, shock=cq, friction=ff)
    cz = np.cos(scene.bed.zeta(xi))
    dt = K.stable_dt(xi, u, h, mass, cz, terms.pressure, terms.visc, terms.shock, 0.5)
    assert dt == pytest.approx(K.stable_dt_np(xi, u, h, mass, cz, terms.pressure, terms.visc, terms.shock, 0.5), rel=RTOL)
    dl = np.diff(xi)
    # the wave limit of every cell (with its own speed; dl.min() / |u|.max() mixes two cells and need not
    # bound it where there is no pressure term, e.g. the shock case without earth pressure)
    assert dt <= 0.5 * np.min(dl / np.maximum(np.abs(u[:-1]), np.abs(u[1:]))) * (1 + 1e-12)
    visc, shock = K.plain_term(terms.visc, "visc"), K.plain_term(terms.shock, "shock")
    if visc is not None and visc[1] == K.PAPER:
        assert dt <= 0.5 * dl.min() ** 2 / (2 * visc[0]) * (1 + 1e-12)
    elif visc is not None:  # the dissipative forms: 2 / the Gershgorin bound of M^-1 S
        a0 = K.viscous_accel_np(xi, np.zeros_like(u), mass, terms.visc[0], terms.visc[1])
        assert np.all(a0 == 0.0)
        mj = K.nodal_masses_np(mass)
        # Gershgorin: row j of M^-1 S sums to sum_i |S_ji| / M_j = 2 (c_{j-1} + c_j) / M_j (S from unit vectors)
        lam = np.array([np.sum(np.abs(K.viscous_accel_np(xi, np.eye(xi.size)[j], mass, terms.visc[0],
                                                         terms.visc[1]) * mj)) / mj[j] for j in range(xi.size)])
        assert dt <= 0.5 * 2.0 / lam.max() * (1 + 1e-12)
    if shock is not None:  # the shock viscosity: M_j over its two cells' tangent conductances
        k = 2.0 * shock[0] * h * np.maximum(-np.diff(u), 0.0)
        kj = np.concatenate(([0.0], k)) + np.concatenate((k, [0.0]))
        assert np.any(kj > 0.0)
        assert dt <= 0.5 * np.min(K.nodal_masses_np(mass)[kj > 0] / kj[kj > 0]) * (1 + 1e-12)


def test_viscous_solve_twin_and_identities():
    rng = np.random.default_rng(3)
    xi = np.cumsum(rng.uniform(0.5, 1.5, 41)) * 0.02
    mass = rng.uniform(0.1, 1.0, 40) * np.diff(xi)
    rhs = rng.standard_normal(41)
    out, cp, dp = np.empty(41), np.empty(41), np.empty(41)
    K.viscous_solve(xi, mass, rhs, 0.7e-3, K.PAPER, out, cp, dp)
    np.testing.assert_allclose(out, K.viscous_solve_np(xi, mass, rhs, 0.7e-3, K.PAPER), rtol=1e-11, atol=1e-13)
    # the matrix (I - c D2) applied to the solution gives back rhs
    dl = np.diff(xi)
    d2 = np.zeros_like(out)
    d2[1:-1] = 2 * ((out[2:] - out[1:-1]) / dl[1:] - (out[1:-1] - out[:-2]) / dl[:-1]) / (dl[1:] + dl[:-1])
    np.testing.assert_allclose(out - 0.7e-3 * d2, rhs, rtol=1e-10, atol=1e-12)
    # end rows are the identity; a constant field does not diffuse; a zero field stays exactly zero
    assert out[0] == rhs[0] and out[-1] == rhs[-1]
    K.viscous_solve(xi, mass, np.full(41, 0.3), 0.7e-3, K.PAPER, out, cp, dp)
    np.testing.assert_allclose(out, 0.3, rtol=1e-13)
    K.viscous_solve(xi, mass, np.zeros(41), 0.7e-3, K.PAPER, out, cp, dp)
    assert np.all(out == 0.0)


@pytest.mark.parametrize("case", CASES, ids=_ids)
def test_kick_twin(case):
    name, changes, visc, form, pressure, kf, cq, ff = case
    scene, terms, xi, mass, h, u = _state(name, changes=changes, viscosity=visc, form=form, pressure=pressure,
                                          k_form=kf, shock=cq, friction=ff)
    a, r, _ = K.node_forces_np(xi, u, h, mass, np.zeros(xi.size, np.int8), *terms.bed, *terms.force_args())
    n1 = xi.size
    out, cp, dp = np.empty(n1), np.empty(n1), np.empty(n1)
    for dtau in (1e-4, 3e-2):
        K.kick(xi, u, mass, a, r, dtau, terms.implicit, out, cp, dp)
        np.testing.assert_allclose(out, K.kick_np(xi, u, mass, a, r, dtau, terms.implicit), rtol=RTOL, atol=1e-14)


def test_drift_twin_and_mass_per_cell():
    scene, terms, xi, mass, h, u = _state("cap_plane", cells=30)
    xi2, h2 = xi.copy(), h.copy()
    bad = K.drift(xi2, u, 0.01, mass, h2, 1e9)
    xn, hn, bad_np = K.drift_np(xi, u, 0.01, mass, 1e9)
    assert bad == bad_np == -1
    np.testing.assert_array_equal(xi2, xn)
    np.testing.assert_array_equal(h2, hn)
    np.testing.assert_allclose(h2 * np.diff(xi2), mass, rtol=1e-14)  # Eq. (6): each cell keeps its mass
    # Eq. (10) in its multiplicative form
    np.testing.assert_allclose(h2, h * np.diff(xi) / np.diff(xi2), rtol=1e-13)
    # velocities that make boundaries 7 and 8 cross
    v = np.zeros_like(u)
    v[7] = (xi[8] - xi[7]) * 2.0
    xi3, h3 = xi.copy(), h.copy()
    assert K.drift(xi3, v, 1.0, mass, h3, 1e9) == 7
    assert K.drift_np(xi, v, 1.0, mass, 1e9)[2] == 7
    # a cell squeezed past the thickness cap counts as collapsed
    v[7] = (xi[8] - xi[7]) * 0.999
    xi4, h4 = xi.copy(), h.copy()
    assert K.drift(xi4, v, 1.0, mass, h4, 100.0 * h.max()) == 7


def _advance_twins(terms, xi, mass, h, u, t_target, max_steps):
    """advance and advance_np from the same state (copies): [(status, xi, u, h, fstate, istate)] for each."""
    states = []
    for impl in ("numba", "numpy"):
        x, uu, hh = xi.copy(), u.copy(), h.copy()
        fs = np.zeros(K.N_FSTATE)
        fs[K.F_DT_MIN] = np.inf
        ist = np.zeros(3, dtype=np.int64)
        common = (x, uu, mass, hh, np.zeros(xi.size, np.int8), fs, ist, t_target, max_steps, True, 0.5,
                  100.0 * h.max(), *terms.bed, *terms.kernel_args())
        if impl == "numba":
            st = K.advance(*common, *(np.empty(xi.size) for _ in range(6)))
        else:
            st = K.advance_np(*common)
        states.append((st, x, uu, hh, fs, ist))
    return states


@pytest.mark.parametrize("case", CASES, ids=_ids)
def test_advance_twin(case):
    name, changes, visc, form, pressure, kf, cq, ff = case
    scene, terms, xi, mass, h, u = _state(name, cells=16, changes=changes, viscosity=visc, moving=False, form=form,
                                          pressure=pressure, k_form=kf, shock=cq, friction=ff)
    u = u + 0.2  # all moving downslope
    (s1, x1, u1, h1, f1, i1), (s2, x2, u2, h2, f2, i2) = _advance_twins(terms, xi, mass, h, u, 0.4, 60)
    assert s1 == s2
    assert s1 in (K.REACHED, K.CHUNK)
    np.testing.assert_array_equal(i1, i2)
    np.testing.assert_allclose(x1, x2, rtol=1e-11)
    np.testing.assert_allclose(u1, u2, rtol=1e-9, atol=1e-11)
    np.testing.assert_allclose(h1, h2, rtol=1e-9)
    np.testing.assert_allclose(f1, f2, rtol=1e-10)
    assert i1[K.I_STEPS] > 5


def _creeping_pile(delta_deg):
    """A flat cap on the 35 deg plane (K = 1, no viscosity: the drive does not depend on u) with velocities
    chosen so that the next update gives ``v = dtau r / 2`` at every boundary: a creep slower than
    friction stops in one update. Returns the arguments of :func:`advance` without the work arrays."""
    scene = sh.load_scene("cap_plane").with_changes({"material": {"bed_friction_deg": delta_deg,
                                                                  "internal_friction_deg": 40.0},
                                                     "release": {"height": 0.3},
                                                     "effects": {"earth_pressure": "isotropic"}})
    terms = mm.build_terms(scene, mm.Options(mu=0.0))
    xi, mass, h, u = mm.initial_mesh(scene, 20)
    moved = np.full(xi.size, K.FLOWED, np.int8)
    a, r, cz = K.node_forces_np(xi, u, h, mass, moved, *terms.bed, *terms.force_args())
    for _ in range(3):  # dt depends (weakly) on u
        dt = K.stable_dt_np(xi, u, h, mass, cz, terms.pressure, terms.visc, terms.shock, 0.5)
        u = 0.5 * dt * r + dt * (r - a)  # coulomb_update: u + dt a - dt r = dt r / 2
    fs = np.zeros(K.N_FSTATE)
    fs[K.F_DT_MIN] = np.inf
    fs[K.F_DT_PREV] = dt
    return [xi, u, mass, h, moved, fs, np.zeros(3, np.int64), 1.0, 1, True, 0.5, 1e9, *terms.bed,
            *terms.kernel_args()]


def _advance_both(args):
    out = []
    for impl in ("numba", "numpy"):
        # copies of the state; the bed arrays as the terms hold them (read-only: the compiled signature
        # of the advance_twin cases, no compilation of its own)
        a = [x.copy() if isinstance(x, np.ndarray) and k < 12 else x for k, x in enumerate(args)]
        if impl == "numba":
            st = K.advance(*a, *(np.empty(a[0].size) for _ in range(6)))
        else:
            st = K.advance_np(*a)
        out.append((st, a[1], a[4], a[5]))
    (s1, u1, m1, f1), (s2, u2, m2, f2) = out
    assert s1 == s2
    np.testing.assert_array_equal(u1, u2)
    np.testing.assert_array_equal(m1, m2)
    np.testing.assert_allclose(f1, f2, rtol=1e-12)
    return s1, u1, m1, f1


def test_end_game_twin_and_rule():
    """The end game (moving_mesh docstring, Rest): every moving boundary has flowed and is slower than
    friction stops in one update, and the state with u = 0 is held by static friction. Each update that
    finds this counts; the ENDGAME_UPDATES-th stops the run there, u = 0, the creep in F_U_CREEP."""
    args = _creeping_pile(40.0)
    # an update that finds the end game counts it and goes on
    st, u, moved, fs = _advance_both(args)
    assert st == K.CHUNK and fs[K.F_ENDGAME] == 1.0 and np.all(u != 0.0)
    # the ENDGAME_UPDATES-th stops: at rest at the level of the update, u = 0
    args[5][K.F_ENDGAME] = K.ENDGAME_UPDATES - 1
    st, u, moved, fs = _advance_both(args)
    assert st == K.AT_REST and np.all(u == 0.0)
    assert fs[K.F_T_REST] == 0.0 and fs[K.F_ENDGAME] == K.ENDGAME_UPDATES
    v = 0.5 * args[5][K.F_DT_PREV] * K.node_forces_np(*args[:5], *args[12:20], args[21])[1]  # dtau r / 2
    assert fs[K.F_U_CREEP] == pytest.approx(v.max(), rel=1e-6)
    # boundaries that never flowed (a release starting slowly) are no creep: not counted
    args[4][:] = K.MOVED
    st, u, moved, fs = _advance_both(args)
    assert st == K.CHUNK and fs[K.F_U_CREEP] == 0.0 and np.all(u != 0.0) and np.all(moved == K.MOVED)
    # a pile that static friction does not hold (delta 30 < zeta) is no creep either; the static test is
    # not made again for ENDGAME_RETRY steps
    args = _creeping_pile(30.0)
    args[5][K.F_ENDGAME] = K.ENDGAME_UPDATES - 1
    st, u, moved, fs = _advance_both(args)
    assert st == K.CHUNK and fs[K.F_ENDGAME] == K.ENDGAME_UPDATES - 1
    assert fs[K.F_ENDGAME_NEXT] == K.ENDGAME_RETRY
    # ... and while it waits, a held creep is not counted
    args = _creeping_pile(40.0)
    args[5][K.F_ENDGAME_NEXT] = 1.0
    st, u, moved, fs = _advance_both(args)
    assert st == K.CHUNK and fs[K.F_ENDGAME] == 0.0


def test_end_game_drops_the_viscosity_of_a_creep_static_friction_does_not_hold():
    """A creep (every moving boundary has flowed and is slower than dtau r) whose state with u = 0 static
    friction does not hold, K constant: the ENDGAME_DROP-th consecutive failed static test, made
    ENDGAME_DROP_TIME or more after the first, ends its step with the status INVISCID and F_INVISCID
    set, the caller goes on without the artificial viscosity (moving_mesh docstring, Rest). Not earlier,
    not with K_act != K_pass, not without a viscosity to drop, not a second time, and an update that is
    no creep or a static test that holds starts the count again."""
    def pile(delta, count, t0=-K.ENDGAME_DROP_TIME, visc=(1e-9, K.DISSIPATIVE)):
        args = _creeping_pile(delta)  # K = 1; delta 30 < zeta 35: not held, 40: held
        args[19] = K.term("visc", visc)  # a viscosity too weak to change the creep
        args[5][K.F_ENDGAME_SLIP] = count
        args[5][K.F_SLIP_T0] = t0
        return args

    st, u, moved, fs = _advance_both(pile(30.0, K.ENDGAME_DROP - 1))
    assert st == K.INVISCID and fs[K.F_INVISCID] == 1.0 and fs[K.F_ENDGAME_SLIP] == K.ENDGAME_DROP
    assert fs[K.F_ENDGAME] == 0.0 and np.all(u != 0.0)
    assert fs[K.F_T] > 0.0 and fs[K.F_DT_PREV] > 0.0  # the step was completed (drift, time)
    # the creep began less than ENDGAME_DROP_TIME ago: counted, not dropped
    st, u, moved, fs = _advance_both(pile(30.0, K.ENDGAME_DROP - 1, t0=-0.5 * K.ENDGAME_DROP_TIME))
    assert st == K.CHUNK and fs[K.F_ENDGAME_SLIP] == K.ENDGAME_DROP and fs[K.F_INVISCID] == 0.0
    # the first failed test of a creep starts its clock
    st, u, moved, fs = _advance_both(pile(30.0, 0, t0=-1.0))
    assert st == K.CHUNK and fs[K.F_ENDGAME_SLIP] == 1.0 and fs[K.F_SLIP_T0] == 0.0
    # once dropped, never again
    args = pile(30.0, K.ENDGAME_DROP - 1)
    args[5][K.F_INVISCID] = 1.0
    st, u, moved, fs = _advance_both(args)
    assert st == K.CHUNK and fs[K.F_ENDGAME_SLIP] == K.ENDGAME_DROP
    # no viscosity (mu = 0): nothing to drop, nothing counted
    st, u, moved, fs = _advance_both(pile(30.0, K.ENDGAME_DROP - 1, visc=None))
    assert st == K.CHUNK and fs[K.F_ENDGAME_SLIP] == K.ENDGAME_DROP - 1
    # K_act != K_pass (the inviscid scheme's K switching is not stable at a deposit's margin): not counted
    args = pile(30.0, K.ENDGAME_DROP - 1)
    eps, k, _, form, kf, on = args[14]
    args[14] = (eps, k, 1.5 * k, form, kf, on)
    st, u, moved, fs = _advance_both(args)
    assert st == K.CHUNK and fs[K.F_INVISCID] == 0.0 and fs[K.F_ENDGAME_SLIP] <= K.ENDGAME_DROP - 1
    # an update that is no creep (boundaries that never flowed) starts the count again
    args = pile(30.0, K.ENDGAME_DROP - 1)
    args[4][:] = K.MOVED
    st, u, moved, fs = _advance_both(args)
    assert st == K.CHUNK and fs[K.F_ENDGAME_SLIP] == 0.0
    # a static test that holds starts it again too (and counts for the end game)
    st, u, moved, fs = _advance_both(pile(40.0, K.ENDGAME_DROP - 1))
    assert st == K.CHUNK and fs[K.F_ENDGAME_SLIP] == 0.0 and fs[K.F_ENDGAME] == 1.0


def test_a_fixed_point_of_the_scheme_is_rest():
    """Velocities the update reproduces bit for bit and that move no boundary in floating point (a flat
    frictionless bed, no pressure: no drive, no resistance; |u dt| far below half an ulp of xi): the
    run is at rest at that level, the residual velocity in F_U_RESIDUAL (moving_mesh docstring, Rest)."""
    n = 10
    xi = np.linspace(1.0, 2.0, n + 1)
    mass = np.full(n, 0.1)
    fs = np.zeros(K.N_FSTATE)
    fs[K.F_DT_MIN] = np.inf
    bed_s, bed_z = np.array([0.0, 10.0]), np.zeros(2)
    bed_s.flags.writeable = bed_z.flags.writeable = False  # as the terms hold them
    args = [xi, np.full(n + 1, 1e-20), mass, mass / np.diff(xi), np.full(n + 1, K.FLOWED, np.int8), fs,
            np.zeros(3, np.int64), 1.0, 10, True, 0.5, 1e9, bed_s, bed_z,
            K.term("pressure"), K.term("coulomb", (0.0, K.FRICTION_NODE)), K.term("variable"), K.curvature_term(),
            K.term("drag"), K.term("visc", (0.02, K.DISSIPATIVE)), K.term("implicit"), K.term("shock"),
            K.term("wall", (0.0,))]
    st, u, moved, fs = _advance_both(args)
    assert st == K.AT_REST and fs[K.F_U_RESIDUAL] == 1e-20 and fs[K.F_T_REST] == 0.0
    assert fs[K.F_ENDGAME] == 0.0 and fs[K.F_INVISCID] == 0.0


def test_flowed_marks_boundaries_once_faster_than_friction_stops():
    """``moved``: FLOWED where an update left a boundary faster than dtau r, MOVED where it moved slower
    (and had not flowed), 0 where it never moved; FLOWED is kept."""
    args = _creeping_pile(40.0)
    args[4][:] = 0
    args[4][3] = K.FLOWED
    args[1][5] = 1.0  # fast
    dt_prev = args[5][K.F_DT_PREV]
    r = K.node_forces_np(*args[:5], *args[12:20], args[21])[1]  # mu cos zeta: no curvature, no drag
    st, u, moved, fs = _advance_both(args)
    dtau = 0.5 * (dt_prev + fs[K.F_DT_PREV])
    assert np.all(u != 0.0)
    fast = np.abs(u) > dtau * r
    assert fast[5] and not np.all(fast)
    np.testing.assert_array_equal(moved, np.where(fast | (np.arange(u.size) == 3), K.FLOWED, K.MOVED))


# ---------------------------------------------------------------------------------------------------
# identities of the scheme
def test_interior_gradient_of_a_parabola_is_exact():
    """Cell averages of a parabola on a uniform mesh: Eq. (11)'s difference is h'(xi_j) exactly."""
    scene = sh.load_scene("cap_plane").with_changes({"material": {"bed_friction_deg": 0.0}})
    terms = mm.build_terms(scene, mm.Options(mu=0.0))
    xi, mass, h, u = mm.initial_mesh(scene, 20)
    a, r, cz = K.node_forces_np(xi, u, h, mass, np.zeros(xi.size, np.int8), *terms.bed, *terms.force_args())
    zeta = scene.bed.zeta_nodes[0]
    rel = scene.release
    slope = -2.0 * rel.height * (xi - rel.centre) / (0.5 * rel.length) ** 2
    eps, k_act = terms.pressure[:2]
    expected = np.sin(zeta) - eps * k_act * np.cos(zeta) * slope
    np.testing.assert_allclose(a[1:-1], expected[1:-1], rtol=1e-12, atol=1e-13)
    # margins: one-sided, from h = 0 at the margin to the margin cell's centre
    assert a[0] == pytest.approx(np.sin(zeta) - eps * k_act * np.cos(zeta) * 2 * h[0] / (xi[1] - xi[0]), rel=1e-14)
    assert a[-1] == pytest.approx(np.sin(zeta) + eps * k_act * np.cos(zeta) * 2 * h[-1] / (xi[-1] - xi[-2]), rel=1e-14)
    # ... which tends to the margin slope of the parabola at first order
    assert abs(2 * h[0] / (xi[1] - xi[0]) - slope[0]) < 2.0 * (xi[1] - xi[0]) * rel.height / (0.5 * rel.length) ** 2


def test_static_k_of_a_deposit():
    """At a boundary that came to rest among resting neighbours K may be anything in [K_act, K_pass]
    (set-valued at du/dxi = 0, like static friction): the value nearest to holding it is taken. A boundary
    that has not moved yet (the release at t = 0) keeps Eq. (13)'s K_act."""
    scene = sh.load_scene("cap_plane")
    terms = mm.build_terms(scene, mm.Options(mu=0.0))
    xi, mass, h, u = mm.initial_mesh(scene, 20)
    eps, k_act, k_pass = terms.pressure[:3]
    zeta = scene.bed.zeta_nodes[0]
    a0, _, _ = K.node_forces_np(xi, u, h, mass, np.zeros(21, np.int8), *terms.bed, *terms.force_args())
    a1, _, _ = K.node_forces_np(xi, u, h, mass, np.ones(21, np.int8), *terms.bed, *terms.force_args())
    out = np.empty(21), np.empty(21), np.empty(21)
    K.node_forces(xi, u, h, mass, np.ones(21, np.int8), *terms.bed, *terms.force_args(), *out, 0.0)
    np.testing.assert_allclose(out[0], a1, rtol=1e-13, atol=1e-15)
    q = np.empty(21)
    q[0] = 2 * h[0] / (xi[1] - xi[0])
    q[-1] = -2 * h[-1] / (xi[-1] - xi[-2])
    q[1:-1] = (h[1:] - h[:-1]) / (0.5 * (xi[2:] - xi[:-2]))
    q *= eps * np.cos(zeta)
    np.testing.assert_allclose(a0, np.sin(zeta) - k_act * q, rtol=1e-13, atol=1e-15)
    k = np.where(q != 0.0, np.clip(np.sin(zeta) / np.where(q != 0.0, q, 1.0), k_act, k_pass), k_act)
    np.testing.assert_allclose(a1, np.sin(zeta) - k * q, rtol=1e-13, atol=1e-15)
    assert np.all(np.abs(a1) <= np.abs(a0) + 1e-15)
    rear = q > 0
    assert np.any(a1[rear] == 0.0)  # behind the centre some boundaries are held by a K in the bracket


def test_bound_margins_twin_and_rule():
    """The margins cannot outrun u + 2c of the cell behind them; slower margins are left alone."""
    scene, terms, xi, mass, h, u = _state("dambreak_plane", cells=12)
    cz = np.cos(scene.bed.zeta(xi))
    eps, k_act = terms.pressure[:2]
    c_front = np.sqrt(eps * k_act * cz[-1] * h[-1])
    c_rear = np.sqrt(eps * k_act * cz[0] * h[0])
    v = u.copy()
    v[-1] = v[-2] + 5.0 * c_front  # too fast
    v[0] = v[1] - 1.0 * c_rear     # within the bound
    w = v.copy()
    K.bound_margins(w, h, cz, terms.pressure)
    np.testing.assert_array_equal(w, K.bound_margins_np(v, h, cz, terms.pressure))
    assert w[-1] == pytest.approx(v[-2] + 2.0 * c_front, rel=1e-14)
    assert w[0] == v[0] and np.array_equal(w[1:-1], v[1:-1])
    z = np.zeros_like(v)
    K.bound_margins(z, h, cz, terms.pressure)
    assert np.all(z == 0.0)  # rest stays rest
    w2 = v.copy()
    K.bound_margins(w2, h, cz, K.term("pressure"))  # no pressure: no bound
    assert np.array_equal(w2, v)


@pytest.mark.parametrize("viscosity", ["explicit", "implicit"])
def test_rest_stays_exactly_at_rest(viscosity):
    """The rest_plane pile: |a| <= R at every boundary, and a kick from u = 0 gives u = 0 exactly."""
    scene = sh.load_scene("rest_plane")
    terms = mm.build_terms(scene, mm.Options(viscosity=viscosity))
    xi, mass, h, u = mm.initial_mesh(scene, 40)
    a, r, _ = K.node_forces_np(xi, u, h, mass, np.zeros(xi.size, np.int8), *terms.bed, *terms.force_args())
    assert np.all(np.abs(a) <= r)
    out, cp, dp = (np.empty(xi.size) for _ in range(3))
    K.kick(xi, u, mass, a, r, 0.01, terms.implicit, out, cp, dp)
    assert np.all(out == 0.0)
    assert np.all(K.kick_np(xi, u, mass, a, r, 0.01, terms.implicit) == 0.0)
    x2, h2 = xi.copy(), h.copy()
    assert K.drift(x2, out, 0.01, mass, h2, 1e9) == -1
    assert np.array_equal(x2, xi) and np.array_equal(h2, h)


def test_initial_mesh_masses_are_exact():
    scene = sh.load_scene("pluss87")
    xi, mass, h, u = mm.initial_mesh(scene, 50)
    assert xi[0] == scene.release.rear and xi[-1] == pytest.approx(scene.release.front, rel=1e-15)
    np.testing.assert_allclose(np.diff(xi), scene.release.length / 50, rtol=1e-12)
    assert mass.sum() == pytest.approx(scene.release.volume, rel=1e-14)
    np.testing.assert_allclose(mass, scene.release.cell_masses(xi), rtol=0, atol=0)
    np.testing.assert_array_equal(h, mass / np.diff(xi))
    assert np.all(u == scene.release.velocity)


# ---------------------------------------------------------------------------------------------------
# the dissipative viscosity: the divergence of cell stresses over lumped nodal masses
def _random_mesh(seed=5, n=30):
    rng = np.random.default_rng(seed)
    xi = np.cumsum(rng.uniform(0.5, 1.5, n + 1)) * 0.03
    mass = rng.uniform(0.05, 1.0, n) * np.diff(xi)
    u = rng.standard_normal(n + 1)
    return xi, mass, u


FORMS = {"dissipative": K.DISSIPATIVE, "dissipative_h2": K.DISSIPATIVE_H2}


@pytest.mark.parametrize("name", list(FORMS))
def test_dissipative_viscosity_conserves_momentum_and_dissipates(name):
    """sum_j M_j a_j = 0 (the stresses telescope) and sum_j M_j u_j a_j = -sum_i sigma_i du_i <= 0."""
    form = FORMS[name]
    xi, mass, u = _random_mesh()
    mj = K.nodal_masses_np(mass)
    acc = K.viscous_accel_np(xi, u, mass, 0.02, form)
    assert abs(np.sum(mj * acc)) < 1e-14 * np.sum(np.abs(mj * acc))
    power = np.sum(mj * u * acc)
    h = mass / np.diff(xi)
    if form == K.DISSIPATIVE:
        sigma = 0.02 * h / np.diff(xi) * np.diff(u)
        sigma[0] = sigma[-1] = 0.0  # no stress in the margin cells
    else:
        sigma = 0.02 * h * h / np.diff(xi) * np.diff(u)
    assert power < 0.0 and power == pytest.approx(-np.sum(sigma * np.diff(u)), rel=1e-12)
    # the paper's form does neither (its margins feel nothing, the interior pull has no reaction)
    accp = K.viscous_accel_np(xi, u, mass, 0.02, K.PAPER)
    assert abs(np.sum(mj * accp)) > 1e-3 * np.sum(np.abs(mj * accp))
    # where h and the spacing are uniform, the dissipative form is the paper's mu d2u/dxi2
    xu = np.linspace(0.0, 1.0, 31)
    mu_ = np.full(30, 1.0 / 30)  # h = 1 (= H, the thickness scale)
    np.testing.assert_allclose(K.viscous_accel_np(xu, u, mu_, 0.02, form)[2:-2],
                               K.viscous_accel_np(xu, u, mu_, 0.02, K.PAPER)[2:-2], rtol=1e-9)
    # the kernel gives the same at every node (through node_forces with nothing else differing)
    scene = sh.load_scene("cap_plane").with_changes({"effects": {"earth_pressure": "off"}})
    terms = mm.build_terms(scene, mm.Options(viscosity_form=name, shock_viscosity=0.0,
                                             friction_form="node"))  # the mu term alone
    a = np.empty(xi.size), np.empty(xi.size), np.empty(xi.size)
    K.node_forces(xi, u, h, mass, np.ones(xi.size, np.int8), *terms.bed, *terms.force_args(), *a, 0.0)
    a0, _, _ = K.node_forces_np(xi, u, h, mass, np.ones(xi.size, np.int8), *terms.bed,
                                *mm.build_terms(scene, mm.Options(mu=0.0)).force_args())
    np.testing.assert_allclose(a[0] - a0, acc, rtol=1e-11, atol=1e-13)


@pytest.mark.parametrize("name", list(FORMS))
@pytest.mark.parametrize("coef", [1e-5, 1e-3, 1.0])
def test_dissipative_implicit_solve_conserves_momentum_and_dissipates(coef, name):
    """Backward Euler (M + coef S) v = M rhs: sum M v = sum M rhs, sum M v^2 <= sum M rhs^2, any step."""
    form = FORMS[name]
    xi, mass, rhs = _random_mesh(seed=9)
    n1 = xi.size
    out, cp, dp = np.empty(n1), np.empty(n1), np.empty(n1)
    K.viscous_solve(xi, mass, rhs, coef, form, out, cp, dp)
    np.testing.assert_allclose(out, K.viscous_solve_np(xi, mass, rhs, coef, form), rtol=1e-10, atol=1e-13)
    mj = K.nodal_masses_np(mass)
    assert np.sum(mj * out) == pytest.approx(np.sum(mj * rhs), rel=1e-12, abs=1e-14)
    assert np.sum(mj * out ** 2) < np.sum(mj * rhs ** 2)
    # it solves the system: v - coef M^-1 div sigma(v) = rhs
    np.testing.assert_allclose(out - coef * K.viscous_accel_np(xi, out, mass, 1.0, form), rhs,
                               rtol=1e-10, atol=1e-12)
    K.viscous_solve(xi, mass, np.zeros(n1), coef, form, out, cp, dp)
    assert np.all(out == 0.0)  # rest stays rest


@pytest.mark.parametrize("name", list(FORMS))
def test_dissipative_explicit_step_limit_keeps_the_update_dissipative(name):
    """The explicit limit min_j M_j / (c_{j-1} + c_j) (2 / the Gershgorin bound of M^-1 S) is never
    below the paper's dxi_min^2 / (2 mu), and at it a forward-Euler viscous update does not raise
    sum M u^2 (checked at the limit itself, cfl = 1)."""
    xi, mass, u = _random_mesh(seed=11)
    h = mass / np.diff(xi)
    cz = np.ones(xi.size)
    form = FORMS[name]
    visc = K.term("visc", (0.02, form))
    off = K.term("pressure"), K.term("shock")
    dt = K.stable_dt(xi, np.zeros_like(u), h, mass, cz, off[0], visc, off[1], 1.0)
    assert dt == pytest.approx(K.stable_dt_np(xi, np.zeros_like(u), h, mass, cz, None, visc, None, 1.0), rel=1e-13)
    if form == K.DISSIPATIVE:
        assert dt >= min(np.sqrt(np.diff(xi).min()), np.diff(xi).min() ** 2 / (2 * 0.02)) * (1 - 1e-12)
    mj = K.nodal_masses_np(mass)
    for seed in range(5):
        v = np.random.default_rng(seed).standard_normal(xi.size)
        v2 = v + dt * K.viscous_accel_np(xi, v, mass, 0.02, form)
        assert np.sum(mj * v2 ** 2) <= np.sum(mj * v ** 2) * (1 + 1e-13)


@pytest.mark.parametrize("cells", [2, 3, 7, 24])
def test_nodal_masses_twin_and_margin_weights(cells):
    """Lumped masses: the kernel equals its twin; they sum to the mass; a margin carries a quarter of its
    cell, the boundary next to it three quarters (the margin cell the wedge of the margin gradient)."""
    rng = np.random.default_rng(cells)
    mass = rng.uniform(0.5, 2.0, cells)
    mj = K.nodal_masses_np(mass)
    assert np.array_equal(mj, np.array([K._nodal_mass(mass, j, cells) for j in range(cells + 1)]))
    assert mj.sum() == pytest.approx(mass.sum(), rel=1e-14)
    assert mj[0] == 0.25 * mass[0] and mj[-1] == 0.25 * mass[-1]
    if cells > 2:
        assert mj[1] == 0.75 * mass[0] + 0.5 * mass[1] and mj[-2] == 0.5 * mass[-2] + 0.75 * mass[-1]
        np.testing.assert_array_equal(mj[2:-2], 0.5 * mass[1:-2] + 0.5 * mass[2:-1])
    else:
        assert mj[1] == 0.75 * mass[0] + 0.75 * mass[1]


def _pressure_forces(scene, xi, mass, form="paper", speed=0.0):
    """(the scheme's pressure force M_j a_j on each boundary, -dP/dxi_j of the energy functional's
    pressure energy P = sum beta m_i^2 / (2 dl_i), beta) for the pile at rest or sliding as a block at
    ``speed`` (no strain: K = K_act), on a plane; ``form`` the pressure form."""
    terms = mm.build_terms(scene, mm.Options(mu=0.0, pressure_form=form))
    h = mass / np.diff(xi)
    u = np.full(xi.size, float(speed))
    a, r, cz = K.node_forces_np(xi, u, h, mass, np.zeros(xi.size, np.int8), *terms.bed, *terms.force_args())
    zeta = scene.bed.zeta_nodes[0]
    beta = terms.pressure[0] * terms.pressure[1] * np.cos(zeta)
    hh = np.concatenate(([0.0], h, [0.0]))  # dP/dxi_j = beta (h_j^2 - h_{j-1}^2) / 2, h = 0 outside
    return K.nodal_masses_np(mass) * (a - np.sin(zeta)), -0.5 * beta * (hh[1:] ** 2 - hh[:-1] ** 2), beta


@pytest.mark.parametrize("shape", ["box", "cap"])
def test_margin_closure_conserves_energy_with_the_lumped_masses(shape):
    """The margin gradient's force on the margin's lumped mass is exactly -dP/dxi of the cells' pressure
    energy at the margin, for a step (box) and a smooth margin (cap), on a perturbed mesh: the margin
    closure does no spurious work in the energy sum M_j u_j^2/2 + P (stress_findings.md F19). With the
    mass m/2 (the lumping before) the margin force would do twice the work that P pays."""
    scene = sh.load_scene("cap_plane").with_changes({"release": {"shape": shape},
                                                     "effects": {"earth_pressure": "isotropic"}})
    xi, mass, _, _ = mm.initial_mesh(scene, 40)
    rng = np.random.default_rng(7)
    xi = xi + 0.2 * (xi[1] - xi[0]) * rng.uniform(-1.0, 1.0, xi.size)
    force, exact, _ = _pressure_forces(scene, xi, mass)
    for j in (0, xi.size - 1):
        assert exact[j] != 0.0
        assert force[j] == pytest.approx(exact[j], rel=1e-12), j
        m = mass[min(j, mass.size - 1)]
        assert force[j] / (0.25 * m) * (0.5 * m) == pytest.approx(2.0 * exact[j], rel=1e-12)


@pytest.mark.parametrize("viscosity_form", ["paper", "dissipative"])
@pytest.mark.parametrize("shape", ["box", "cap"])
def test_energy_pressure_forces_are_minus_dP_dxi_everywhere(shape, viscosity_form):
    """With ``pressure_form="energy"`` the pressure force on every moving boundary is -dP/dxi_j of the
    pressure energy P = sum beta m_i h_i / 2, on a perturbed mesh, including the boundaries next to the
    margins (where Eq. (11)'s difference leaves beta (h_0 - h_1) h_0 / 4, first order at a margin
    that is not smooth: stress_findings.md F32). So the forces sum to zero (momentum) and do no work in
    sum M_j u_j^2 / 2 + P. A boundary at rest takes Eq. (11)'s difference, its static balance (it does no
    work): the pile at rest gets the paper form's forces exactly. The kernel equals its twin, with some
    boundaries at rest and some moving."""
    scene = sh.load_scene("cap_plane").with_changes({"release": {"shape": shape},
                                                     "effects": {"earth_pressure": "isotropic"}})
    xi, mass, _, _ = mm.initial_mesh(scene, 40)
    rng = np.random.default_rng(11)
    xi = xi + 0.3 * (xi[1] - xi[0]) * rng.uniform(-1.0, 1.0, xi.size)
    force, exact, _ = _pressure_forces(scene, xi, mass, "energy", speed=0.5)
    scale = np.max(np.abs(exact))
    np.testing.assert_allclose(force, exact, rtol=1e-12, atol=1e-14 * scale)
    assert abs(np.sum(force)) <= 1e-13 * scale
    # the paper's form (Eq. 11) differs next to the margins, by beta (h_0 - h_1) h_0 / 4 on a uniform mesh:
    # O(1) where the margin is a step (the box on the perturbed mesh), O(dl^2) at the cap's smooth margin
    paper, _, _ = _pressure_forces(scene, xi, mass)
    gap = 1e-2 if shape == "box" else 1e-4
    assert abs(paper[1] - exact[1]) > gap * scale and abs(paper[-2] - exact[-2]) > gap * scale
    np.testing.assert_array_equal(_pressure_forces(scene, xi, mass, "energy")[0], paper)  # at rest
    terms = mm.build_terms(scene, mm.Options(viscosity_form=viscosity_form, pressure_form="energy"))
    h = mass / np.diff(xi)
    u = np.where(rng.uniform(size=xi.size) < 0.5, 0.0, 0.5)  # some boundaries at rest, some moving
    out = np.empty(xi.size), np.empty(xi.size), np.empty(xi.size)
    K.node_forces(xi, u, h, mass, np.zeros(xi.size, np.int8), *terms.bed, *terms.force_args(), *out, 0.0)
    a, _, _ = K.node_forces_np(xi, u, h, mass, np.zeros(xi.size, np.int8), *terms.bed, *terms.force_args())
    np.testing.assert_allclose(out[0], a, rtol=1e-13, atol=1e-15)


def test_energy_pressure_force_on_a_curved_bed_is_the_dual_cell_integral():
    """On a curved bed (fig7's arc, K_act != K_pass) the ``"energy"`` pressure force is
    -K_j beta(xi_j) (h_j^2 - h_{j-1}^2) / 2: the dual-cell integral of Eq. (3)'s -beta h h_xi with beta at
    the boundary (the model has no pressure energy there; the curved-bed work W of the energy budget is the
    remainder), K by Eq. (13) at the node (``k_form="node"``)."""
    scene = sh.load_scene("fig7")
    terms = mm.build_terms(scene, mm.Options(mu=0.0, pressure_form="energy", k_form="node"))
    xi, mass, h, _ = mm.initial_mesh(scene, 30)
    rng = np.random.default_rng(3)
    u = 0.5 + 0.2 * rng.standard_normal(xi.size)
    a, _, cz = K.node_forces_np(xi, u, h, mass, np.zeros(xi.size, np.int8), *terms.bed, *terms.force_args())
    eps, k_act, k_pass = terms.pressure[:3]
    du = np.concatenate(([u[1] - u[0]], u[2:] - u[:-2], [u[-1] - u[-2]]))
    k = np.where(du >= 0.0, k_act, k_pass)
    hh = np.concatenate(([0.0], h, [0.0]))
    zeta = scene.bed.zeta(xi)
    expected = -k * eps * np.cos(zeta) * 0.5 * (hh[1:] ** 2 - hh[:-1] ** 2)
    np.testing.assert_allclose(K.nodal_masses_np(mass) * (a - np.sin(zeta)), expected, rtol=1e-12,
                               atol=1e-14 * np.max(np.abs(expected)))


def test_interior_pressure_forces_conserve_on_a_uniform_mesh():
    """On the cap's uniform initial mesh the interior forces are -dP/dxi exactly, except next to the
    margins, where the three-quarter weight leaves beta (h_0 - h_1) h_0 / 4 (O(dl^2) at a smooth margin)."""
    scene = sh.load_scene("cap_plane").with_changes({"effects": {"earth_pressure": "isotropic"}})
    xi, mass, h, _ = mm.initial_mesh(scene, 40)
    force, exact, beta = _pressure_forces(scene, xi, mass)
    np.testing.assert_allclose(force[2:-2], exact[2:-2], rtol=1e-12, atol=1e-15 * np.max(np.abs(exact)))
    assert force[1] - exact[1] == pytest.approx(beta * (h[0] - h[1]) * h[0] / 4, rel=1e-9)
    assert force[-2] - exact[-2] == pytest.approx(-beta * (h[-1] - h[-2]) * h[-1] / 4, rel=1e-9)


def test_dual_k_is_the_mass_weighted_k_of_the_two_cells():
    """``k_form="dual"`` (F34): each cell's K by the sign of its own strain u_{i+1} - u_i, and a boundary
    the mean of its two cells' K weighted by their shares of its lumped mass (M_1 = 3 m_0/4 + m_1/2 next
    to the margin). Where both cells deform alike it is Eq. (13)'s node K (``"node"``); at a local
    extremum of u it lies strictly between K_act and K_pass. The margins take the margin cell's K."""
    scene = sh.load_scene("cap_plane").with_changes({"material": {"bed_friction_deg": 0.0}})
    nodal = mm.build_terms(scene, mm.Options(mu=0.0))
    dual = mm.build_terms(scene, mm.Options(mu=0.0, k_form="dual"))
    xi, mass, h, _ = mm.initial_mesh(scene, 10)
    eps, k_act, k_pass = nodal.pressure[:3]
    assert k_pass > k_act
    u = np.array([0.0, 0.1, 0.3, 0.6, 0.5, 0.45, 0.46, 0.5, 0.6, 0.7, 0.9])  # extrema at 3 and 5
    moved = np.zeros(11, np.int8)
    zeta = scene.bed.zeta_nodes[0]
    q = eps * np.cos(zeta) * np.concatenate(([h[0] / (0.5 * (xi[1] - xi[0]))],
                                             (h[1:] - h[:-1]) / (0.5 * (xi[2:] - xi[:-2])),
                                             [-h[-1] / (0.5 * (xi[-1] - xi[-2]))]))
    kc = np.where(np.diff(u) >= 0.0, k_act, k_pass)
    w = 0.5 * mass
    expected = np.empty(11)
    expected[0], expected[-1] = kc[0], kc[-1]
    expected[1:-1] = (w[:-1] * kc[:-1] + w[1:] * kc[1:]) / (w[:-1] + w[1:])
    expected[1] = (0.75 * mass[0] * kc[0] + 0.5 * mass[1] * kc[1]) / (0.75 * mass[0] + 0.5 * mass[1])
    expected[9] = (0.5 * mass[8] * kc[8] + 0.75 * mass[9] * kc[9]) / (0.5 * mass[8] + 0.75 * mass[9])
    out = np.empty(11), np.empty(11), np.empty(11)
    for terms, k in ((dual, expected), (nodal, None)):
        a_np, _, _ = K.node_forces_np(xi, u, h, mass, moved, *terms.bed, *terms.force_args())
        K.node_forces(xi, u, h, mass, moved, *terms.bed, *terms.force_args(), *out, 0.0)
        np.testing.assert_allclose(out[0], a_np, rtol=RTOL, atol=1e-15)
        if k is not None:
            np.testing.assert_allclose(a_np, np.sin(zeta) - k * q, rtol=1e-12, atol=1e-14)
            a_dual = a_np
        else:
            a_node = a_np
    # the same K wherever both cells of a boundary deform alike; between K_act and K_pass at the extrema
    same = np.array([j == 0 or j == 10 or (u[j] - u[j - 1] >= 0) == (u[j + 1] - u[j] >= 0) for j in range(11)])
    np.testing.assert_allclose(a_dual[same], a_node[same], rtol=1e-12, atol=1e-14)
    assert not same[3] and not same[5] and np.count_nonzero(~same) == 2
    for j in (3, 5):
        assert k_act < expected[j] < k_pass
    # with friction, a boundary slower than friction at rest stops within its dual cell keeps the node K
    rough = scene.with_changes({"material": {"bed_friction_deg": 20.0}})
    threshold = np.concatenate(([0.0], xi[2:] - xi[:-2], [0.0])) * np.tan(np.radians(20.0)) * np.cos(zeta)
    # scale u (the signs of its differences, hence both K's, unchanged) so that boundary 3 flows, 5 not
    u = u * np.sqrt(0.5 * (threshold[3] / u[3] ** 2 + threshold[5] / u[5] ** 2))
    flows = u ** 2 > threshold
    assert flows[3] and not flows[5]
    for kf in ("dual", "node"):
        t = mm.build_terms(rough, mm.Options(mu=0.0, k_form=kf))
        a_np, _, _ = K.node_forces_np(xi, u, h, mass, moved, *t.bed, *t.force_args())
        K.node_forces(xi, u, h, mass, moved, *t.bed, *t.force_args(), *out, 0.0)
        np.testing.assert_allclose(out[0], a_np, rtol=RTOL, atol=1e-15)
        if kf == "dual":
            a_rough_dual = a_np
    ka, kp = t.pressure[1:3]  # delta changes K_act and K_pass
    kc = np.where(np.diff(u) >= 0.0, ka, kp)
    mean = (w[:-1] * kc[:-1] + w[1:] * kc[1:]) / (w[:-1] + w[1:])
    mean[0] = (0.75 * mass[0] * kc[0] + 0.5 * mass[1] * kc[1]) / (0.75 * mass[0] + 0.5 * mass[1])
    mean[-1] = (0.5 * mass[8] * kc[8] + 0.75 * mass[9] * kc[9]) / (0.5 * mass[8] + 0.75 * mass[9])
    k_node = np.where(np.concatenate(([u[1] - u[0]], u[2:] - u[:-2], [u[-1] - u[-2]])) >= 0.0, ka, kp)
    k_rough = k_node.copy()
    k_rough[1:-1] = np.where(flows[1:-1], mean, k_node[1:-1])
    np.testing.assert_allclose(a_rough_dual, np.sin(zeta) - k_rough * q, rtol=1e-12, atol=1e-14)


# ---------------------------------------------------------------------------------------------------
# the shock viscosity (quadratic, in compression only; stress_findings.md F34)
@pytest.mark.parametrize("bad", [-0.5, float("nan"), float("inf"), True, "one"])
def test_shock_viscosity_is_checked(bad):
    """A bad ``shock_viscosity`` raises the package's SceneError (a ValueError) naming the option, from the
    options and from ``lagrangian.solve`` alike."""
    with pytest.raises(sh.SceneError, match="shock_viscosity"):
        mm.Options(shock_viscosity=bad)
    import lagrangian
    with pytest.raises(sh.SceneError, match="shock_viscosity"):
        lagrangian.solve(sh.load_scene("cap_plane"), 4, t_end=0.1, shock_viscosity=bad)


def _shock_state(n=23, seed=5):
    """A non-uniform mesh on the pluss87 chute with velocities of both signs (cells compressing and
    extending), no other term but gravity: the shock term is a(shock) - a(no shock)."""
    scene = sh.load_scene("pluss87")
    xi, mass, h, _ = mm.initial_mesh(scene, n)
    rng = np.random.default_rng(seed)
    xi = xi + 0.3 * (xi[1] - xi[0]) * rng.uniform(-1.0, 1.0, xi.size) + 2.0
    h = mass / np.diff(xi)
    u = 0.5 + 0.4 * rng.standard_normal(xi.size)
    return scene, xi, mass, h, u


def _shock_accel_kernel(scene, xi, mass, h, u, cq):
    """The shock term through both node_forces kernels (numba, numpy); asserts they agree."""
    base = mm.Options(mu=0.0)
    with_q = mm.Options(mu=0.0, shock_viscosity=cq)
    moved = np.ones(xi.size, np.int8)
    out = []
    for opts in (base, with_q):
        t = mm.build_terms(scene, opts)
        a = np.empty(xi.size), np.empty(xi.size), np.empty(xi.size)
        K.node_forces(xi, u, h, mass, moved, *t.bed, *t.force_args(), *a, 0.0)
        a_np, r_np, _ = K.node_forces_np(xi, u, h, mass, moved, *t.bed, *t.force_args())
        np.testing.assert_allclose(a[0], a_np, rtol=RTOL, atol=1e-14)
        np.testing.assert_allclose(a[1], r_np, rtol=RTOL, atol=1e-14)
        out.append(a[0])
    assert mm.build_terms(scene, base).shock == K.term("shock") and mm.build_terms(scene, with_q).shock == (cq, K.ON)
    return out[1] - out[0]


def test_shock_viscosity_twin_momentum_power_and_compression_only():
    """q_i = c_q h_i min(du_i, 0)^2 in every cell, boundary j gets -(q_j - q_{j-1}) / M_j: the kernels
    agree with each other and with this formula; the forces M_j a_j sum to zero (momentum); their power
    sum_j M_j u_j a_j = sum_i q_i du_i = -c_q sum h_i |min(du_i, 0)|^3 <= 0 (it never adds energy); a cell
    that extends carries none, so a flow extending everywhere feels nothing at all."""
    scene, xi, mass, h, u = _shock_state()
    cq = 1.5
    du = np.diff(u)
    assert np.any(du < 0.0) and np.any(du > 0.0)
    acc = _shock_accel_kernel(scene, xi, mass, h, u, cq)
    q = cq * h * np.minimum(du, 0.0) ** 2
    mj = K.nodal_masses_np(mass)
    expected = (np.concatenate(([0.0], q)) - np.concatenate((q, [0.0]))) / mj
    np.testing.assert_allclose(acc, expected, rtol=1e-10, atol=1e-12 * np.max(np.abs(expected)))
    np.testing.assert_allclose(K.shock_accel_np(u, h, mass, cq), expected, rtol=1e-13, atol=1e-15)
    np.testing.assert_allclose(K.shock_pressures_np(u, h, cq), q, rtol=1e-14)
    force = mj * K.shock_accel_np(u, h, mass, cq)
    assert abs(force.sum()) <= 1e-13 * np.abs(force).sum()
    power = np.dot(force, u)
    assert power < 0.0
    assert power == pytest.approx(-cq * np.sum(h * np.maximum(-du, 0.0) ** 3), rel=1e-12)
    # only the compressed cells' boundaries feel it
    comp = du < 0.0
    touched = np.concatenate((comp, [False])) | np.concatenate(([False], comp))
    assert np.all(acc[~touched] == 0.0) and np.all(acc[touched & (np.abs(expected) > 0)] != 0.0)
    # expansion everywhere: exactly nothing, and so nothing in the step limit either
    up = np.sort(u)
    assert np.all(_shock_accel_kernel(scene, xi, mass, h, up, cq) == 0.0)
    assert np.all(K.shock_accel_np(up, h, mass, cq) == 0.0)
    cz = np.cos(scene.bed.zeta(xi))
    t = mm.build_terms(scene, mm.Options(mu=0.0, shock_viscosity=cq))
    for impl in (K.stable_dt, K.stable_dt_np):
        no_visc, no_shock = K.term("visc"), K.term("shock")
        assert impl(xi, up, h, mass, cz, t.pressure, no_visc, t.shock, 0.5) == impl(xi, up, h, mass, cz, t.pressure,
                                                                                    no_visc, no_shock, 0.5)


def test_shock_viscosity_step_does_not_raise_the_kinetic_energy():
    """Explicit, at the step limit stable_dt sets for it (cfl = 1: M_j over the two cells' tangent
    conductances 2 c_q h_i |du_i|), an update by the shock term alone lowers sum M_j u_j^2 / 2 and keeps
    sum M_j u_j, whatever the compression."""
    scene, xi, mass, h, u = _shock_state(n=31, seed=8)
    u = 3.0 * u  # strong compressions
    mj = K.nodal_masses_np(mass)
    cz = np.cos(scene.bed.zeta(xi))
    for cq in (0.5, 1.0, 2.0, 8.0):
        shock = K.term("shock", (cq,))
        dt = K.stable_dt_np(xi, u, h, mass, cz, None, None, shock, 1.0)
        assert dt == pytest.approx(K.stable_dt(xi, u, h, mass, cz, K.term("pressure"), K.term("visc"), shock, 1.0),
                                   rel=RTOL)
        assert dt < K.stable_dt_np(xi, u, h, mass, cz, None, None, None, 1.0)  # the shock limit acts
        v = u + dt * K.shock_accel_np(u, h, mass, cq)
        assert np.dot(mj, v ** 2) < np.dot(mj, u ** 2)
        assert np.dot(mj, v) == pytest.approx(np.dot(mj, u), rel=1e-13)


def test_shock_viscosity_is_second_order_small_where_the_flow_is_smooth():
    """On a smooth compressing flow (the cap's uniform mesh, u linear and decreasing) the jump over one
    cell is u_xi dl, so q = O(dl^2) and the acceleration at the interior boundaries is
    -c_q dl^2 u_xi^2 h_xi / h + ...: O(dl^2) on the middle half of the pile (towards a margin h_xi / h grows
    like 1 / distance, so a few cells from it the acceleration is O(dl)); at a margin, q of the margin cell
    over its quarter mass, 4 c_q u_xi^2 dl: O(dl). Measured at 20 / 40 / 80 / 160 cells, the ratios of
    successive maxima are 4 (to 2 %) and 2."""
    scene = sh.load_scene("cap_plane")
    interior, margin = [], []
    for n in (20, 40, 80, 160):
        xi, mass, h, _ = mm.initial_mesh(scene, n)
        u = 0.5 - 0.3 * (xi - xi[0])
        acc = K.shock_accel_np(u, h, mass, 1.0)
        assert np.all(np.isfinite(acc)) and np.count_nonzero(acc) >= acc.size - 1  # ~0 at the centre: symmetry
        mid = np.abs(xi - 0.5 * (xi[0] + xi[-1])) <= 0.25 * (xi[-1] - xi[0])  # the middle half of the pile
        interior.append(np.max(np.abs(acc[mid])))
        margin.append(max(abs(acc[0]), abs(acc[-1])))
        assert margin[-1] == pytest.approx(4.0 * 0.3 ** 2 * (xi[1] - xi[0]), rel=1e-12)
    interior, margin = np.array(interior), np.array(margin)
    np.testing.assert_allclose(interior[:-1] / interior[1:], 4.0, rtol=0.02)
    np.testing.assert_allclose(margin[:-1] / margin[1:], 2.0, rtol=1e-9)


def test_shock_viscosity_defaults_by_viscosity_form_and_info():
    """``shock_viscosity=None`` (the default) takes the viscosity form's c_q: 0 for the paper's scheme, 1.0
    for ``"dissipative"`` (stress_findings.md F34, lag8 addendum; 0.5 until session 12), 0 for
    ``"dissipative_h2"``; the terms carry it (the flag OFF when 0) and ``info["shock_viscosity"]`` records the
    number used."""
    import lagrangian
    assert mm.SHOCK_VISCOSITY_DEFAULTS == {"paper": 0.0, "dissipative": 1.0, "dissipative_h2": 0.0}
    scene = sh.load_scene("cap_plane")
    for form, cq in mm.SHOCK_VISCOSITY_DEFAULTS.items():
        opts = mm.Options(viscosity_form=form)
        assert opts.shock_viscosity == cq
        assert K.plain_term(mm.build_terms(scene, opts).shock, "shock") == ((cq,) if cq > 0.0 else None)
        assert mm.Options(viscosity_form=form, shock_viscosity=1.5).shock_viscosity == 1.5
        res = lagrangian.solve(scene, 8, t_end=0.2, viscosity_form=form)
        assert res.info["shock_viscosity"] == cq
    assert lagrangian.solve(scene, 8, t_end=0.2, shock_viscosity=2).info["shock_viscosity"] == 2.0


# ---------------------------------------------------------------------------------------------------
# friction of the dual cell (friction_form="dual", stress_findings.md F34 session-9 addendum)
def _dual_sign_by_quadrature(u, mass, q=4000):
    """The mean of sgn(u) over each interior boundary's dual cell by a fine midpoint rule: u linear in each
    interior cell, the halves in the margin cells moving with the boundary, weights the lumped shares."""
    n = u.size - 1
    s = np.full(n + 1, np.nan)
    f = (np.arange(q) + 0.5) / q * 0.5  # positions in the half-cell next to the boundary, in cell lengths
    for j in range(1, n):
        wl = 0.75 * mass[0] if j == 1 else 0.5 * mass[j - 1]
        wr = 0.75 * mass[n - 1] if j == n - 1 else 0.5 * mass[j]
        gl = np.sign(u[j]) if j == 1 else np.mean(np.sign(u[j] + f * (u[j - 1] - u[j])))
        gr = np.sign(u[j]) if j == n - 1 else np.mean(np.sign(u[j] + f * (u[j + 1] - u[j])))
        s[j] = (wl * gl + wr * gr) / (wl + wr)
    return s


def test_dual_friction_is_the_mean_sign_of_the_dual_cell_where_u_changes_sign():
    rng = np.random.default_rng(11)
    for trial in range(20):
        n = int(rng.integers(3, 30))
        u = rng.standard_normal(n + 1) * 0.3 + rng.uniform(-0.2, 0.2)
        u[rng.uniform(size=n + 1) < 0.15] = 0.0
        mass = rng.uniform(0.05, 1.0, n)
        s = K.dual_friction_sign_np(u, mass)
        assert s[0] == s[n] == K.NO_SIGN_CHANGE
        ref = _dual_sign_by_quadrature(u, mass)
        for j in range(1, n):
            if s[j] != K.NO_SIGN_CHANGE:
                assert abs(s[j]) <= 1.0 and s[j] == pytest.approx(ref[j], abs=2e-3)
            else:  # no sign change inside the dual cell: Coulomb's rule at the boundary
                assert u[j] == 0.0 or ref[j] == np.sign(u[j])
        # where u has one sign everywhere nothing changes
        for sgn in (1.0, -1.0):
            assert np.all(K.dual_friction_sign_np(sgn * (np.abs(u) + 0.01), mass) == K.NO_SIGN_CHANGE)


def test_dual_friction_cases_at_rest_and_at_a_stagnation_point():
    mass = np.full(6, 0.2)
    s = K.dual_friction_sign_np(np.array([-0.5, -0.4, -0.2, 0.0, 0.2, 0.4, 0.5]), mass)
    assert s[3] == 0.0  # a stagnation point between equal halves moving apart: their frictions cancel
    assert np.all(s[[1, 2, 4, 5]] == K.NO_SIGN_CHANGE)
    # at rest next to a resting half, or between halves moving the same way: Coulomb's rule (static)
    assert K.dual_friction_sign_np(np.array([0.0, 0.0, 0.0, 0.0, 0.3, 0.4, 0.5]), mass)[3] == K.NO_SIGN_CHANGE
    assert K.dual_friction_sign_np(np.array([0.1, 0.2, 0.3, 0.0, 0.3, 0.4, 0.5]), mass)[3] == K.NO_SIGN_CHANGE
    # a slow boundary against a faster opposite neighbour: part of its dual cell moves the other way
    u = np.array([0.3, 0.3, -0.6, 0.1, 0.3, 0.4, 0.5])
    s = K.dual_friction_sign_np(u, mass)
    m = 0.5 * (u[2] + u[3])  # the centre of cell 2
    assert s[3] == pytest.approx(0.5 * ((u[3] + m) / (abs(u[3]) + abs(m)) + 1.0), rel=1e-14)


def test_dual_friction_reads_halves_slower_than_one_update_with_the_boundary():
    """``v_stop`` (``dt_prev R``: what friction stops in one update): a half-cell whose other boundary is no
    faster is read with the boundary; the mean sign's slope ``4 / |u_k|`` would be too steep for one
    explicit update there (a deposit's stopping noise), and Coulomb's rule with its stopping is kept."""
    mass = np.full(6, 0.2)
    u = np.array([-0.5, -0.4, -0.2, 0.0, 0.01, 0.4, 0.5])
    assert K.dual_friction_sign_np(u, mass, 0.005)[3] == pytest.approx(0.0)  # both halves count
    assert K.dual_friction_sign_np(u, mass, 0.02)[3] == K.NO_SIGN_CHANGE  # the right half is read as at rest
    u = np.array([0.3, 0.3, -0.004, 0.001, 0.3, 0.4, 0.5])
    assert K.dual_friction_sign_np(u, mass, 0.001)[3] != K.NO_SIGN_CHANGE
    assert K.dual_friction_sign_np(u, mass, 0.01)[3] == K.NO_SIGN_CHANGE  # the slow neighbour moves with it
    vs = np.full(7, 0.01)
    vs[3] = 0.001  # per boundary
    assert K.dual_friction_sign_np(u, mass, vs)[3] != K.NO_SIGN_CHANGE
    # the slope that sets the bound: d s / d u_j at u_j = 0 is (w_k / W) 4 / |u_k|
    uk, eps_ = 0.02, 1e-9
    s0 = K.dual_friction_sign_np(np.array([0.0, 0.0, -0.3, -eps_, uk, 0.0, 0.0]), mass)[3]
    s1 = K.dual_friction_sign_np(np.array([0.0, 0.0, -0.3, -2 * eps_, uk, 0.0, 0.0]), mass)[3]
    assert (s0 - s1) / eps_ == pytest.approx(0.5 * 4.0 / uk, rel=1e-5)


def test_dual_friction_power_is_not_positive():
    """sum_j M_j u_j s_j >= 0 (s = sgn(u_j) where there is no sign change): the friction's power
    ``-R sum_j M_j u_j s_j`` stays <= 0 (each interior cell's two halves share the centre velocity)."""
    rng = np.random.default_rng(5)
    for trial in range(500):
        n = int(rng.integers(2, 20))
        u = rng.standard_normal(n + 1) * rng.uniform(0.01, 1.0) + rng.uniform(-0.3, 0.3)
        u[rng.uniform(size=n + 1) < 0.2] = 0.0
        mass = rng.uniform(0.01, 1.0, n)
        s = K.dual_friction_sign_np(u, mass)
        s = np.where(s == K.NO_SIGN_CHANGE, np.sign(u), s)
        power = np.sum(K.nodal_masses_np(mass) * u * s)
        assert power >= -1e-15 * np.sum(K.nodal_masses_np(mass) * np.abs(u)), (u, mass)


def test_dual_friction_through_node_forces():
    """``friction_form="dual"``: the boundaries whose dual cell holds a sign change of u take ``-R s_j`` in
    the drive and only the drag as resistance (no stopping rule); elsewhere the forces are the node form's,
    bit for bit; the numba kernel equals its twin."""
    scene = sh.load_scene("cap_plane").with_changes({"effects": {"drag": 0.02}})
    xi, mass, h, u = mm.initial_mesh(scene, 12)
    u = np.array([-0.2, -0.15, -0.1, -0.05, 0.0, 0.05, 0.1, 0.15, 0.2, 0.25, 0.3, 0.35, 0.4])
    moved = np.ones(xi.size, np.int8)
    out = {}
    for ff in ("node", "dual"):
        # k_form "dual": the dissipative default "dual_update" reads dt_prev too, and this test varies it
        terms = mm.build_terms(scene, mm.Options(viscosity_form="dissipative", friction_form=ff, k_form="dual"))
        a, r, cz = np.empty(xi.size), np.empty(xi.size), np.empty(xi.size)
        K.node_forces(xi, u, h, mass, moved, *terms.bed, *terms.force_args(), a, r, cz, 0.0)
        a2, r2, _ = K.node_forces_np(xi, u, h, mass, moved, *terms.bed, *terms.force_args())
        np.testing.assert_allclose(a, a2, rtol=RTOL, atol=1e-14)
        np.testing.assert_allclose(r, r2, rtol=RTOL, atol=1e-14)
        out[ff] = a.copy(), r.copy()
        # with the previous step: halves whose other boundary is slower than dt_prev R are read as Coulomb's
        for dtp in (0.1, 2.0):
            K.node_forces(xi, u, h, mass, moved, *terms.bed, *terms.force_args(), a, r, cz, dtp)
            a3, r3, _ = K.node_forces_np(xi, u, h, mass, moved, *terms.bed, *terms.force_args(), dtp)
            np.testing.assert_allclose(a, a3, rtol=RTOL, atol=1e-14)
            np.testing.assert_allclose(r, r3, rtol=RTOL, atol=1e-14)
            if ff == "dual" and dtp == 2.0:  # 2 R > 0.05 = |u_k| at the stagnation point: Coulomb's rule
                an = out["node"]
                assert np.all(a == an[0]) and np.all(r == an[1])
    s = K.dual_friction_sign_np(u, mass)
    dual = s != K.NO_SIGN_CHANGE
    assert list(np.flatnonzero(dual)) == [4]  # the stagnation point
    (an, rn), (ad, rd) = out["node"], out["dual"]
    assert np.all(an[~dual] == ad[~dual]) and np.all(rn[~dual] == rd[~dual])
    basal = rn[4]  # u_4 = 0: no drag, Coulomb's R
    assert rd[4] == 0.0 and ad[4] == pytest.approx(an[4] - basal * s[4], rel=1e-14)


def test_friction_form_defaults_by_viscosity_form_and_info():
    """``friction_form=None`` takes the viscosity form's: ``"swept"`` for ``"dissipative"`` (session 14; ``"released"``
    in session 13), ``"node"`` for the
    paper's scheme and ``"dissipative_h2"``; the terms carry it and ``info["friction_form"]`` records it."""
    import lagrangian
    assert mm.FRICTION_FORM_DEFAULTS == {"paper": "node", "dissipative": "swept", "dissipative_h2": "node"}
    scene = sh.load_scene("cap_plane")
    fig8 = sh.load_scene("fig8")
    for form, ff in mm.FRICTION_FORM_DEFAULTS.items():
        assert mm.Options(viscosity_form=form).friction_form == ff
        assert mm.build_terms(scene, mm.Options(viscosity_form=form)).coulomb[1] == mm.FRICTION_FORMS[ff]
        assert mm.build_terms(fig8, mm.Options(viscosity_form=form)).variable[2] == mm.FRICTION_FORMS[ff]
        assert lagrangian.solve(scene, 8, t_end=0.2, viscosity_form=form).info["friction_form"] == ff
    assert lagrangian.solve(scene, 8, t_end=0.2, friction_form="dual").info["friction_form"] == "dual"


def test_dual_update_k_gate_and_defaults():
    """``k_form="dual_update"`` (F35, the dissipative default): the dual K (the mass-weighted mean of the two
    cells' K) wherever the boundary is faster than the friction at rest removes in one update,
    ``|u_j| > dt_prev mu cos zeta_j``, Eq. (13)'s node K elsewhere (the stopping rule's scale: the cells'
    strains there are the noise of the stopping). At ``dt_prev = 0`` every moving boundary takes the dual K;
    where the dual-cell gate of ``"dual"`` (``u_j^2 > 2 L_j mu cos zeta_j``) is closed on a slow but sliding
    pile, the update gate is open. The numba kernel equals its twin; the defaults by viscosity form."""
    import lagrangian
    assert mm.K_FORM_DEFAULTS == {"paper": "dual", "dissipative": "dual_update", "dissipative_h2": "dual"}
    scene = sh.load_scene("cap_plane").with_changes({"material": {"bed_friction_deg": 20.0}})
    for form, kf in mm.K_FORM_DEFAULTS.items():
        assert mm.Options(viscosity_form=form).k_form == kf
        assert mm.build_terms(scene, mm.Options(viscosity_form=form)).pressure[4] == mm.K_FORMS[kf]
        assert lagrangian.solve(scene, 8, t_end=0.2, viscosity_form=form).info["k_form"] == kf
    assert lagrangian.solve(scene, 8, t_end=0.2, viscosity_form="dissipative", k_form="dual").info["k_form"] == "dual"
    with pytest.raises(ValueError, match="k_form"):
        mm.Options(k_form="cell")
    xi, mass, h, _ = mm.initial_mesh(scene, 10)
    moved = np.zeros(11, np.int8)
    zeta = scene.bed.zeta_nodes[0]
    mu_cz = np.tan(np.radians(20.0)) * np.cos(zeta)
    # extrema of u at 3 and 5 (the two K's differ there), everything slow against the dual-cell gate
    u = 0.05 * np.array([1.0, 1.1, 1.3, 1.6, 1.5, 1.45, 1.46, 1.5, 1.6, 1.7, 1.9])
    assert np.all(u[1:-1] ** 2 <= (xi[2:] - xi[:-2]) * mu_cz)
    dtp = 0.5 * (u[3] + u[5]) / mu_cz  # boundary 3 faster than one update's friction, 5 slower
    assert abs(u[3]) > dtp * mu_cz >= abs(u[5])
    terms = {kf: mm.build_terms(scene, mm.Options(mu=0.0, k_form=kf)) for kf in ("node", "dual", "dual_update")}
    out = np.empty(11), np.empty(11), np.empty(11)
    acc = {}
    for kf, t in terms.items():
        for d in (0.0, dtp):
            a_np, r_np, _ = K.node_forces_np(xi, u, h, mass, moved, *t.bed, *t.force_args(), d)
            K.node_forces(xi, u, h, mass, moved, *t.bed, *t.force_args(), *out, d)
            np.testing.assert_allclose(out[0], a_np, rtol=RTOL, atol=1e-15)
            np.testing.assert_allclose(out[1], r_np, rtol=RTOL, atol=1e-15)
            acc[kf, d] = a_np
    # "dual" is closed everywhere here: the node K, whatever dt_prev
    np.testing.assert_array_equal(acc["dual", 0.0], acc["node", 0.0])
    np.testing.assert_array_equal(acc["dual", dtp], acc["node", 0.0])
    # "dual_update" at dt_prev = 0: the dual K at every interior boundary (all move)
    ka, kp = terms["node"].pressure[1:3]
    kc = np.where(np.diff(u) >= 0.0, ka, kp)
    w = 0.5 * mass
    mean = (w[:-1] * kc[:-1] + w[1:] * kc[1:]) / (w[:-1] + w[1:])
    mean[0] = (0.75 * mass[0] * kc[0] + 0.5 * mass[1] * kc[1]) / (0.75 * mass[0] + 0.5 * mass[1])
    mean[-1] = (0.5 * mass[8] * kc[8] + 0.75 * mass[9] * kc[9]) / (0.5 * mass[8] + 0.75 * mass[9])
    k_node = np.where(np.concatenate(([u[1] - u[0]], u[2:] - u[:-2], [u[-1] - u[-2]])) >= 0.0, ka, kp)
    q = terms["node"].pressure[0] * np.cos(zeta) * np.concatenate((
        [h[0] / (0.5 * (xi[1] - xi[0]))], (h[1:] - h[:-1]) / (0.5 * (xi[2:] - xi[:-2])),
        [-h[-1] / (0.5 * (xi[-1] - xi[-2]))]))
    k_all = k_node.copy()
    k_all[1:-1] = mean
    np.testing.assert_allclose(acc["dual_update", 0.0], np.sin(zeta) - k_all * q, rtol=1e-12, atol=1e-14)
    assert not np.array_equal(acc["dual_update", 0.0], acc["node", 0.0])
    # with dt_prev: boundary 3 (faster than dt_prev mu cos zeta) keeps the dual mean, 5 (slower) the node K
    flows = np.abs(u) > dtp * mu_cz
    assert flows[3] and not flows[5]
    k_gate = k_node.copy()
    k_gate[1:-1] = np.where(flows[1:-1], mean, k_node[1:-1])
    np.testing.assert_allclose(acc["dual_update", dtp], np.sin(zeta) - k_gate * q, rtol=1e-12, atol=1e-14)
    assert k_gate[3] != k_node[3] and k_gate[5] == k_node[5]


def test_dual_smooth_k_is_the_update_gate_with_smoothed_cell_strain_rates():
    """``k_form="dual_smooth"`` (an option, session 13, stress_findings.md F34 session-13 addendum): the gate of
    ``"dual_update"``, and each cell's K by the sign of its strain rate smoothed 1 / 2 / 1,
    ``e_{i-1} + 2 e_i + e_{i+1}`` (a missing neighbour replaced by the cell). An isolated compressed cell in an
    extending flow (the odd-even pattern of passive and active cells of a weak compression wave) is read
    active; where the strain rates change sign smoothly it is ``"dual_update"``'s K. Kernel equals twin."""
    scene = sh.load_scene("cap_plane").with_changes({"material": {"bed_friction_deg": 20.0}})
    assert mm.Options(k_form="dual_smooth").k_form == "dual_smooth"
    assert mm.build_terms(scene, mm.Options(k_form="dual_smooth")).pressure[4] == K.K_DUAL_SMOOTH
    xi, mass, h, _ = mm.initial_mesh(scene, 10)
    xi = xi * (1.0 + 0.05 * np.sin(np.arange(11.0)))  # a non-uniform mesh
    h = mass / np.diff(xi)
    moved = np.zeros(11, np.int8)
    zeta = scene.bed.zeta_nodes[0]
    e = np.diff(xi) * 0.0 + 0.3
    e[4] = -0.1  # one compressed cell among extending ones: passive for "dual_update", active smoothed
    e[7] = e[8] = -0.4  # a compressed zone two cells wide: passive in both (cell 6 extends: its smoothed
    e[6] = 0.02         # rate 0.3 + 0.04 - 0.4 < 0 reads it passive)
    u = 0.5 + np.concatenate(([0.0], np.cumsum(e * np.diff(xi))))
    sm = K.smoothed_strain_rates_np(xi, u)
    ed = np.diff(u) / np.diff(xi)
    np.testing.assert_allclose(sm, np.concatenate(([ed[0]], ed[:-1])) + 2 * ed + np.concatenate((ed[1:], [ed[-1]])))
    for i in range(10):
        assert sm[i] == pytest.approx(K._smoothed_strain_rate(xi, u, i, 10), rel=1e-13)
    assert ed[4] < 0.0 < sm[4] and ed[6] > 0.0 > sm[6] and sm[7] < 0.0 and sm[8] < 0.0
    out = np.empty(11), np.empty(11), np.empty(11)
    acc = {}
    for kf in ("dual_update", "dual_smooth"):
        t = mm.build_terms(scene, mm.Options(mu=0.0, k_form=kf))
        for d in (0.0, 1e3):
            a_np, r_np, _ = K.node_forces_np(xi, u, h, mass, moved, *t.bed, *t.force_args(), d)
            K.node_forces(xi, u, h, mass, moved, *t.bed, *t.force_args(), *out, d)
            np.testing.assert_allclose(out[0], a_np, rtol=RTOL, atol=1e-15)
            np.testing.assert_allclose(out[1], r_np, rtol=RTOL, atol=1e-15)
            acc[kf, d] = a_np
    t = mm.build_terms(scene, mm.Options(mu=0.0, k_form="dual_smooth"))
    ka, kp = t.pressure[1:3]
    kc = np.where(sm >= 0.0, ka, kp)
    w = 0.5 * mass
    wl, wr = w[:-1].copy(), w[1:].copy()
    wl[0], wr[-1] = 0.75 * mass[0], 0.75 * mass[-1]
    k_node = np.where(np.concatenate(([u[1] - u[0]], u[2:] - u[:-2], [u[-1] - u[-2]])) >= 0.0, ka, kp)
    k_all = k_node.copy()
    k_all[1:-1] = (wl * kc[:-1] + wr * kc[1:]) / (wl + wr)
    q = t.pressure[0] * np.cos(zeta) * np.concatenate((
        [h[0] / (0.5 * (xi[1] - xi[0]))], (h[1:] - h[:-1]) / (0.5 * (xi[2:] - xi[:-2])),
        [-h[-1] / (0.5 * (xi[-1] - xi[-2]))]))  # Eq. (11)'s difference: the paper pressure form of Options()
    np.testing.assert_allclose(acc["dual_smooth", 0.0], np.sin(zeta) - k_all * q, rtol=1e-12, atol=1e-14)
    # the smoothed K differs from the cells' own at boundaries 4, 5 (cell 4) and 6, 7 (cell 6) only
    diff = np.flatnonzero(acc["dual_smooth", 0.0] != acc["dual_update", 0.0])
    assert set(diff) == {4, 5, 6, 7}, diff
    # the update gate: a step so long that no boundary flows gives the node K in both
    np.testing.assert_array_equal(acc["dual_smooth", 1e3], acc["dual_update", 1e3])


# the partly held dual cell at a release edge (friction_form="partly_held", stress_findings.md F36 session-11 addendum)
def test_release_edge_and_face_thickness_twins():
    rng = np.random.default_rng(3)
    for trial in range(200):
        n = int(rng.integers(2, 16))
        u = rng.standard_normal(n + 1) * 0.2
        u[rng.uniform(size=n + 1) < 0.4] = 0.0
        e = K.release_edge_np(u)
        for j in range(n + 1):
            assert e[j] == K._release_edge(u, j, n) if 2 <= j <= n - 2 else e[j] == 0
            if e[j] != 0:  # one neighbour at rest, the other moving away from it, j at rest or with it
                hb, mb = j + e[j], j - e[j]
                assert u[hb] == 0.0 and u[mb] * (mb - j) > 0.0 and u[j] * (mb - j) >= 0.0
    xi = np.array([0.0, 0.3, 0.5, 0.9, 1.0, 1.4])
    h = 0.2 + 0.5 * (0.5 * (xi[1:] + xi[:-1]))  # linear in x: the extrapolation is exact
    for j, side in ((2, -1), (3, -1), (2, 1), (3, 1)):
        hf = K.face_thickness_np(xi, h, j, side)
        assert hf == pytest.approx(0.2 + 0.5 * xi[j], rel=1e-14)
        assert hf == K._face_thickness(xi, h, j, side)


@pytest.mark.parametrize("pressure", ["paper", "energy"])
def test_partly_held_dual_cell_at_a_release_edge(pressure):
    """``friction_form="partly_held"``: at a release edge (boundary j with the neighbour on one side at rest, the
    cell there held, and the other moving away; j at rest or moving with it) where the held half of j's dual
    cell is in static balance and the moving half drives j away (beyond its kinetic friction ``w_m R``), j feels
    the moving half only: its gravity, that friction, the pressure between the held cell's face (its h
    extrapolated along the slope from its other neighbour) and the moving cell's centre, the viscous and shock
    terms, over ``M_j``. Elsewhere it is ``"dual"`` bit for bit, and the numba kernel equals its twin."""
    def plane(slope_deg):  # F36's plane-cap-rear-rest-chain: a bed that holds a point at rest (R > g)
        return sh.scene_from_dict({
            "name": "rest-edge", "units": "dimensionless", "scales": {"eps": 1.0},
            "bed": {"type": "plane", "slope_deg": slope_deg, "length": 6.0},
            "material": {"bed_friction_deg": 11.25, "internal_friction_deg": 15.0},
            "release": {"shape": "cap", "rear": 0.0, "length": 1.0, "height": 0.1},
            "effects": {"curvature": False, "earth_pressure": "active-passive", "drag": 0.0}}, source="<test>")

    scene, mirror = plane(11.0), plane(-11.0)
    n = 12
    xi = np.linspace(0.0, 1.0, n + 1) + 0.005 * np.sin(np.arange(n + 1))  # non-uniform
    xc = 0.5 * (xi[1:] + xi[:-1])
    # a held wedge rising to boundary 8 (cells 0-7) and a drained stretch ahead: h peaks at the release edge
    h = np.where(np.arange(n) < 8, 0.05 + 0.1 * xc, np.array([0.0] * 8 + [0.1, 0.08, 0.05, 0.02]))
    mass = h * np.diff(xi)
    moved = np.ones(n + 1, np.int8)
    changed = 0
    # edges: j with u_{j-1} = 0 and u_{j+1} > 0, u_j >= 0 (or the mirror image)
    up = np.array([0.05, 0.1, 0.15, 0.2])
    seen = {}
    for u, edges, hh, xx, sc in ((np.concatenate(([0.0] * 9, up)), [8, 9], h, xi, scene),      # 8 at rest
                                 (np.concatenate(([0.0] * 8, [0.004], up)), [7, 8], h, xi, scene),  # 8 moving with 9
                                 (-np.concatenate(([0.0] * 9, up))[::-1], [3, 4], np.ascontiguousarray(h[::-1]), -xi[::-1],
                                  mirror)):  # contiguous, as the solver passes it (a view compiles node_forces anew)
        xi, h = xx, hh
        mass = h * np.diff(xi)
        zeta = sc.bed.zeta(xi)
        out = {}
        for ff in ("dual", "partly_held"):
            terms = mm.build_terms(sc, mm.Options(viscosity_form="dissipative", pressure_form=pressure,
                                                     friction_form=ff, k_form="dual"))
            a, r, cz = np.empty(n + 1), np.empty(n + 1), np.empty(n + 1)
            K.node_forces(xi, u, h, mass, moved, *terms.bed, *terms.force_args(), a, r, cz, 0.05)
            a2, r2, _ = K.node_forces_np(xi, u, h, mass, moved, *terms.bed, *terms.force_args(), 0.05)
            np.testing.assert_allclose(a, a2, rtol=RTOL, atol=1e-14)
            np.testing.assert_allclose(r, r2, rtol=RTOL, atol=1e-14)
            out[ff] = a.copy(), r.copy(), terms
        (ad, rd, td), (ap, rp, _) = out["dual"], out["partly_held"]
        assert list(np.flatnonzero(K.release_edge_np(u))) == edges
        others = np.ones(n + 1, bool)
        others[edges] = False
        assert np.all(ad[others] == ap[others]) and np.all(rd[others] == rp[others])
        for j in edges:
            side = int(K.release_edge_np(u)[j])
            ih = j - 1 if side < 0 else j
            hf = K.face_thickness_np(xi, h, j, side)
            hm = h.copy()
            hm[ih] = hf  # the pressure between the face and the moving cell's centre
            am = K.node_forces_np(xi, u, hm, mass, moved, *td.bed, *td.force_args(), 0.05)[0][j]
            mj = K.nodal_masses_np(mass)[j]
            wh = 0.5 * mass[ih]
            g = np.sin(zeta[j])
            held_half = wh * g + mj * (ad[j] - am)  # its gravity and pressure
            expect_a, expect_r = am - wh / mj * g, (mj - wh) / mj * rd[j]
            if abs(held_half) > wh * rd[j] or -side * expect_a <= expect_r:
                # the held half cannot be held, or the moving half does not drive j away: the block's forces
                assert ap[j] == ad[j] and rp[j] == rd[j]
            else:
                assert ap[j] == pytest.approx(expect_a, rel=1e-12) and rp[j] == pytest.approx(expect_r, rel=1e-12)
                changed += 1
        seen[edges[0]] = ap, rp
    assert changed == 3  # at rest (8 of the first state), in motion (8 of the second), in the mirror image (4)
    np.testing.assert_allclose(seen[3][0], -seen[8][0][::-1], rtol=1e-12)  # the mirror image of the first state
    np.testing.assert_allclose(seen[3][1], seen[8][1][::-1], rtol=1e-12)
    # a deposit at rest: nothing changes
    u0 = np.zeros(n + 1)
    res = []
    for ff in ("dual", "partly_held"):
        terms = mm.build_terms(scene, mm.Options(viscosity_form="dissipative", friction_form=ff))
        res.append(K.node_forces_np(xi, u0, h, mass, moved, *terms.bed, *terms.force_args(), 0.05)[:2])
    assert np.all(res[0][0] == res[1][0]) and np.all(res[0][1] == res[1][1])


def test_wall_kernels_and_their_twins():
    """F38: the wall at the bed's top. ``wall_hold`` sets a drive or a velocity into the wall to 0 where the rear
    boundary is at it and not moving away; ``wall_clip`` puts a rear that a drift carried past it back onto it,
    the rear cell's thickness from its mass; both do nothing with the wall off or the rear below the top."""
    on, off = K.term("wall", (0.0,)), K.term("wall")
    xi = np.array([0.0, 0.1, 0.3])
    for u0, v0, want in ((0.0, -1.0, 0.0), (-0.2, -1.0, 0.0), (0.1, -1.0, -1.0), (0.0, 0.5, 0.5)):
        u = np.array([u0, 0.2, 0.3])
        v = np.array([v0, 0.4, 0.5])
        w = v.copy()
        K.wall_hold(xi, u, w, on)
        assert w[0] == want and np.array_equal(w[1:], v[1:])
        np.testing.assert_array_equal(K.wall_hold_np(xi, u, v, on), w)
        w = v.copy()
        K.wall_hold(xi, u, w, off)
        assert np.array_equal(w, v) and np.array_equal(K.wall_hold_np(xi, u, v, off), v)
    below = xi + 0.05  # the rear below the top: not at the wall
    w = np.array([-1.0, 0.4, 0.5])
    K.wall_hold(below, np.zeros(3), w, on)
    assert w[0] == -1.0
    mass = np.array([0.05, 0.1])
    past = np.array([-0.02, 0.1, 0.3])
    x, h = past.copy(), mass / np.diff(past)
    assert K.wall_clip(x, mass, h, 1e9, on) == -1
    assert x[0] == 0.0 and h[0] == pytest.approx(0.05 / 0.1) and h[1] == pytest.approx(0.1 / 0.2)
    xn, hn, bad = K.wall_clip_np(past, mass, mass / np.diff(past), 1e9, on)
    assert bad == -1 and np.array_equal(xn, x) and np.array_equal(hn, h)
    x2, h2 = past.copy(), mass / np.diff(past)
    assert K.wall_clip(x2, mass, h2, 1e9, off) == -1 and np.array_equal(x2, past)
    # a rear cell that the clip would squeeze past h_cap: a collapse
    assert K.wall_clip(past.copy(), mass, mass / np.diff(past), 0.1, on) == 0
    assert K.wall_clip_np(past, mass, mass / np.diff(past), 0.1, on)[2] == 0


def test_advance_twin_with_the_wall():
    """advance and its twin agree with the wall on (F38): a cap next to the top of a bed that rises from it,
    its rear driven into the wall."""
    scene = sh.scene_from_dict({
        "name": "into-the-wall", "units": "dimensionless", "scales": {"eps": 0.3},
        "bed": {"type": "profile", "s": [0.0, 6.0], "zeta_deg": [-15.0, -15.0]},
        "material": {"bed_friction_deg": 10.0, "internal_friction_deg": 20.0},
        "release": {"shape": "cap", "rear": 0.02, "length": 1.0, "height": 1.0},
        "effects": {"curvature": False, "earth_pressure": "isotropic", "drag": 0.0}}, source="<test>")
    terms = mm.build_terms(scene, mm.Options(viscosity_form="dissipative", pressure_form="energy", top="wall"))
    assert terms.wall == K.term("wall", (0.0,))
    xi, mass, h, u = mm.initial_mesh(scene, 16)
    u = u - 0.3  # all moving towards the top
    (s1, x1, u1, h1, _, _), (s2, x2, u2, h2, _, _) = _advance_twins(terms, xi, mass, h, u, 0.6, 400)
    assert s1 == s2 and s1 in (K.REACHED, K.CHUNK)
    assert x1[0] == 0.0 and u1[0] >= 0.0  # the rear reached the wall and stays at it
    np.testing.assert_allclose(x1, x2, rtol=1e-11, atol=1e-14)
    np.testing.assert_allclose(u1, u2, rtol=1e-9, atol=1e-11)
    np.testing.assert_allclose(h1, h2, rtol=1e-9)


def test_release_flags_twin_and_rule():
    """``friction_form="released"`` (stress_findings.md F36 session-13 addendum): the RELEASED bits of ``moved``
    over one update, kernel against twin on random states, and the rule on the three events it reads: a boundary
    leaving rest beside a resting one, a neighbour coming to rest from a velocity away from it (a stagnation
    point), a boundary speeding up away from a resting neighbour; a stopping edge (the neighbour came to rest
    moving with it, and it slows down) keeps its bit clear, and the bits never touch MOVED / FLOWED."""
    rng = np.random.default_rng(7)
    for trial in range(300):
        n = int(rng.integers(2, 14))
        u = rng.standard_normal(n + 1) * 0.2
        u[rng.uniform(size=n + 1) < 0.4] = 0.0
        unew = u + rng.standard_normal(n + 1) * 0.1
        unew[rng.uniform(size=n + 1) < 0.4] = 0.0
        moved = rng.integers(0, 16, n + 1).astype(np.int8)
        m1 = moved.copy()
        K.update_release_flags(u, unew, m1)
        m2 = K.update_release_flags_np(u, unew, moved)
        np.testing.assert_array_equal(m1, m2)
        np.testing.assert_array_equal(m1 & K.MOVE_BITS, moved & K.MOVE_BITS)
        assert np.all(m1[unew == 0.0] == (moved[unew == 0.0] & K.MOVE_BITS))
    B, A = K.RELEASED_BEHIND, K.RELEASED_AHEAD

    def flags(u, unew, moved=None):
        moved = np.full(len(u), K.FLOWED, np.int8) if moved is None else np.asarray(moved, np.int8)
        out = moved.copy()
        K.update_release_flags(np.asarray(u, float), np.asarray(unew, float), out)
        return out

    # boundary 2 leaves rest beside resting 1 (and 3): both bits
    assert flags([0, 0, 0, 0], [0, 0, 0.1, 0])[2] == K.FLOWED | B | A
    # a stopping edge: 1 comes to rest moving with 2 (+), 2 slows down: no bit
    assert flags([0, 0.05, 0.1, 0.2], [0, 0, 0.09, 0.2])[2] == K.FLOWED
    # ... and if 2 speeds up away from the resting 1: RELEASED_BEHIND
    assert flags([0, 0.05, 0.1, 0.2], [0, 0, 0.11, 0.2])[2] == K.FLOWED | B
    # a stagnation point: 1 comes to rest from -0.05 (away from 2), 2 slows down: RELEASED_BEHIND
    assert flags([-0.1, -0.05, 0.1, 0.2], [-0.1, 0, 0.09, 0.2])[2] == K.FLOWED | B
    # the mirror images
    assert flags([-0.2, -0.1, -0.05, 0], [-0.2, -0.11, 0, 0])[1] == K.FLOWED | A
    assert flags([-0.2, -0.1, -0.05, 0], [-0.2, -0.09, 0, 0])[1] == K.FLOWED
    assert flags([-0.2, -0.1, 0.05, 0.1], [-0.2, -0.09, 0, 0.1])[1] == K.FLOWED | A
    # a bit stays while the neighbour rests, and goes when it moves or the boundary stops
    assert flags([0, 0, 0.1, 0.2], [0, 0, 0.09, 0.2], [0, 0, K.FLOWED | B, 0])[2] == K.FLOWED | B
    assert flags([0, 0, 0.1, 0.2], [0, 0.01, 0.09, 0.2], [0, 0, K.FLOWED | B, 0])[2] == K.FLOWED
    assert flags([0, 0, 0.1, 0.2], [0, 0, 0.0, 0.2], [0, 0, K.FLOWED | B, 0])[2] == K.FLOWED


def test_advance_twin_with_the_release_flags():
    """advance and advance_np agree from a state of F36's plane-cap-rear-rest-chain with ``friction_form="released"``
    (the dissipative default) in which the rear is held and the release edge steps back: the velocities, the
    positions and ``moved`` with its RELEASED bits, to t = 6 (13 steps); the reading is taken at some of them."""
    from tests.stress.test_fuzz import REGRESSIONS
    scene = sh.scene_from_dict(REGRESSIONS["plane-cap-rear-rest-chain"][0], source="<test>")
    terms = mm.build_terms(scene, mm.Options(viscosity_form="dissipative", friction_form="released"))
    assert terms.coulomb[1] == K.FRICTION_RELEASED
    xi, mass, h, u = mm.initial_mesh(scene, 16)
    moved = np.zeros(xi.size, np.int8)
    fs = np.zeros(K.N_FSTATE)
    fs[K.F_DT_MIN] = np.inf
    ist = np.zeros(3, dtype=np.int64)
    work = [np.empty(xi.size) for _ in range(6)]
    args = (terms.bed, terms.kernel_args())
    st = K.advance(xi, u, mass, h, moved, fs, ist, 3.3, 100000, True, 0.5, 100.0 * h.max(), *args[0], *args[1], *work)
    assert st == K.REACHED and np.any(u == 0.0) and np.any(moved & (K.RELEASED_BEHIND | K.RELEASED_AHEAD))
    out = []
    dual = mm.build_terms(scene, mm.Options(viscosity_form="dissipative", friction_form="dual")).kernel_args()
    for impl, kargs in (("numba", args[1]), ("numpy", args[1]), ("numba", dual)):
        x, uu, hh, mv, f, i = xi.copy(), u.copy(), h.copy(), moved.copy(), fs.copy(), ist.copy()
        common = (x, uu, mass, hh, mv, f, i, 6.0, 80, True, 0.5, 100.0 * h.max(), *args[0], *kargs)
        s = K.advance(*common, *work) if impl == "numba" else K.advance_np(*common)
        out.append((s, x, uu, mv, i[K.I_STEPS] - ist[K.I_STEPS]))
    (s1, x1, u1, m1, n1), (s2, x2, u2, m2, n2), (s3, x3, u3, m3, n3) = out
    assert s1 == s2 == K.REACHED and n1 == n2 > 10
    np.testing.assert_allclose(x1, x2, rtol=1e-11)
    np.testing.assert_allclose(u1, u2, rtol=1e-9, atol=1e-11)
    np.testing.assert_array_equal(m1, m2)
    # the reading was taken: "dual" from the same state ends elsewhere (and sets no RELEASED bit)
    assert np.max(np.abs(u3 - u1)) > 1e-3 and not np.any(m3 & ~K.MOVE_BITS & ~moved)


# ---------------------------------------------------------------------------------------------------
# friction_form="swept" (session 14, lagr15; stress_findings.md F34 session-14 addendum)
def _block_by_substeps(u, mass, j, a0, r, dtau, steps=20000):
    """The dual cell of boundary j moving as a block under its mean kinetic friction, dd/dt = a0 - r S(d), by
    many small explicit steps (S the mean of sgn(u) over the halves of the dual cell shifted by d, sampled)."""
    n = u.size - 1
    x = (np.arange(200) + 0.5) / 200
    halves = [(u[j], 0.5 * (u[j - 1] + u[j]) if j >= 2 else u[j], 0.75 * mass[0] if j == 1 else 0.5 * mass[j - 1]),
              (u[j], 0.5 * (u[j] + u[j + 1]) if j <= n - 2 else u[j],
               0.75 * mass[n - 1] if j == n - 1 else 0.5 * mass[j])]
    # the weighted mean of sign(v + d) over the sampled velocities v of both halves, (W(v > -d) - W(v < -d)) / W,
    # counted in the sorted samples with their cumulated weights: the same sampled block as averaging
    # np.sign(...) over each half, ties (sign 0) included, without numpy passes over the samples in each of the
    # many small steps (that took ~40 s of CI)
    v = np.concatenate([(1 - x) * p + x * q for p, q, _ in halves])
    wv = np.concatenate([np.full(x.size, w / x.size) for *_, w in halves])
    order = np.argsort(v, kind="stable")
    v, cw = v[order], np.concatenate(([0.0], np.cumsum(wv[order])))
    wsum = cw[-1]
    d, h = 0.0, dtau / steps
    for _ in range(steps):
        sgn = (wsum - cw[np.searchsorted(v, -d, "right")] - cw[np.searchsorted(v, -d, "left")]) / wsum
        d += h * (a0 - r * sgn)
    return d


def test_swept_friction_sign_twin_and_rule():
    """``FRICTION_SWEPT`` (stress_findings.md F34 session-14 addendum): kernel against twin on random states; it
    acts only where the drive without friction exceeds R, the boundary reverses within the update and the update
    sweeps the half-cells' velocity spans, and there ``u_j + dtau (a0 - R s)`` is where the dual cell, moving as a
    block under its mean kinetic friction, ends the update (against many small steps). For a point (a dual cell
    of two margin halves) it is ``coulomb_update_exact``, the exact reversal, not ``coulomb_update``'s (the
    control); where the boundary does not reverse, or friction holds it, NO_SIGN_CHANGE."""
    from savage_hutter import physics
    rng = np.random.default_rng(15)
    hits = 0
    for trial in range(100):  # ~110 reversals of ~500 boundaries (300 trials took ~35 s in the twin's quad)
        n = int(rng.integers(2, 10))
        u = rng.standard_normal(n + 1) * 0.02
        mass = rng.uniform(0.2, 1.0, n)
        a0 = rng.standard_normal(n + 1) * 0.3
        r = rng.uniform(0.0, 0.2, n + 1)
        dtau = float(rng.uniform(0.0, 0.3))
        s2 = K.swept_friction_sign_np(u, mass, a0, r, dtau)
        for j in range(1, n):
            s1 = K._swept_friction_sign(u, mass, j, n, a0[j], r[j], dtau)
            assert s1 == pytest.approx(s2[j], rel=1e-8, abs=1e-10)
            if s1 != K.NO_SIGN_CHANGE:
                hits += 1
                assert abs(a0[j]) > r[j] and -1.0 < s1 < 1.0
                d = dtau * (a0[j] - r[j] * s1)
                assert u[j] * (u[j] + d) < 0.0  # it reverses within the update
                if hits <= 12:
                    assert d == pytest.approx(_block_by_substeps(u, mass, j, a0[j], r[j], dtau), rel=2e-3, abs=1e-6)
        assert s2[0] == s2[n] == K.NO_SIGN_CHANGE
    assert hits > 30
    # a point: the exact reversal of the stopping rule
    mass = np.array([0.5, 0.5])
    for uj, a0, r, dtau in ((0.02, -0.3, 0.05, 0.12), (-0.01, 0.2, 0.1, 0.2), (0.001, -1.0, 0.5, 0.01)):
        s = K._swept_friction_sign(np.array([uj, uj, uj]), mass, 1, 2, a0, r, dtau)
        assert s != K.NO_SIGN_CHANGE
        exact = physics.coulomb_update_exact(uj, a0, r, dtau)
        assert uj + dtau * (a0 - r * s) == pytest.approx(exact, rel=1e-10)
        assert abs(physics.coulomb_update(uj, a0, r, dtau) - exact) > 1e-4
    # no reversal within the update, a drive within the friction (held: the stopping rule), no step, at rest
    for uj, a0, r, dtau in ((0.2, -0.3, 0.05, 0.12), (0.02, -0.04, 0.05, 0.12), (0.02, -0.3, 0.05, 0.0),
                            (0.0, -0.3, 0.05, 0.12), (0.02, 0.3, 0.05, 0.12)):
        assert K._swept_friction_sign(np.array([uj, uj, uj]), mass, 1, 2, a0, r, dtau) == K.NO_SIGN_CHANGE
    # a sign change that the update does not sweep across the dual cell (a half-cell's span beyond |d|): none
    u = np.array([0.0, 0.5, 0.01, 0.0, 0.0])
    assert K._swept_friction_sign(u, np.ones(4), 2, 4, -0.3, 0.1, 0.12) == K.NO_SIGN_CHANGE
    u = np.array([0.0, 0.03, 0.01, -0.01, 0.0])
    assert K._swept_friction_sign(u, np.ones(4), 2, 4, -0.3, 0.1, 0.12) != K.NO_SIGN_CHANGE


def _reversal_state(cells=18, t=9.72):
    """The state of ``profile-box-reversal-dual-wiggle`` at t (dissipative, default friction), where the sign
    change of u sweeps through the pile; returns (terms, xi, u, mass, h, moved, fstate, istate)."""
    from tests.stress.test_fuzz import REGRESSIONS
    scene = sh.scene_from_dict(REGRESSIONS["profile-box-reversal-dual-wiggle"][0], source="<test>")
    terms = mm.build_terms(scene, mm.Options(viscosity_form="dissipative"))
    xi, mass, h, u = mm.initial_mesh(scene, cells)
    moved = np.zeros(xi.size, np.int8)
    fs = np.zeros(K.N_FSTATE)
    fs[K.F_DT_MIN] = np.inf
    ist = np.zeros(3, dtype=np.int64)
    work = [np.empty(xi.size) for _ in range(6)]
    for target in np.linspace(0.0, 12.0, 101):  # the fuzz's outputs: the same steps
        if target > t + 1e-9:
            break
        st = K.advance(xi, u, mass, h, moved, fs, ist, target, 100000, True, 0.5, 100.0 * h.max(), *terms.bed,
                       *terms.kernel_args(), *work)
        assert st == K.REACHED
    return terms, xi, u, mass, h, moved, fs, ist


def test_swept_friction_through_node_forces_and_advance():
    """``friction_form="swept"`` (the dissipative default since session 14) on a state of the reversal wiggle
    (18 cells, t = 9.72): kernel against twin, node_forces and advance; the boundaries the sign change crosses
    within the update take ``-R s`` with s the mean over the dual cell and the update (r = 0); every other
    boundary's forces are ``"released"``'s bit for bit (the control); advance then differs from ``"released"``."""
    terms, xi, u, mass, h, moved, fs, ist = _reversal_state()
    assert terms.coulomb[1] == K.FRICTION_SWEPT or terms.variable[2] == K.FRICTION_SWEPT
    assert np.any(u > 0.0) and np.any(u < 0.0)
    dtp = fs[K.F_DT_PREV]
    assert dtp > 0.0
    scene_terms = {}
    for ff in ("swept", "released"):
        opts = mm.Options(viscosity_form="dissipative", friction_form=ff)
        from tests.stress.test_fuzz import REGRESSIONS
        scene = sh.scene_from_dict(REGRESSIONS["profile-box-reversal-dual-wiggle"][0], source="<test>")
        scene_terms[ff] = mm.build_terms(scene, opts)
    out = {}
    for ff, tm in scene_terms.items():
        a, r, cz = np.empty(xi.size), np.empty(xi.size), np.empty(xi.size)
        K.node_forces(xi, u, h, mass, moved, *tm.bed, *tm.force_args(), a, r, cz, dtp)
        a2, r2, _ = K.node_forces_np(xi, u, h, mass, moved, *tm.bed, *tm.force_args(), dtp)
        np.testing.assert_allclose(a, a2, rtol=RTOL, atol=1e-14)
        np.testing.assert_allclose(r, r2, rtol=RTOL, atol=1e-14)
        out[ff] = a.copy(), r.copy()
    (a_s, r_s), (a_r, r_r) = out["swept"], out["released"]
    changed = (a_s != a_r) | (r_s != r_r)
    assert 1 <= np.count_nonzero(changed) <= 3
    assert np.all(r_s[changed] == 0.0)
    for j in np.flatnonzero(changed):  # a boundary reversing within the update, its drive beyond R
        assert u[j] != 0.0 and u[j] * (u[j] + dtp * a_s[j]) < 0.0
    # advance: kernel against twin over 6 updates, and against "released"
    ends = []
    for impl, tm in (("numba", scene_terms["swept"]), ("numpy", scene_terms["swept"]),
                     ("numba", scene_terms["released"])):
        x, uu, hh, mv, f, i = xi.copy(), u.copy(), h.copy(), moved.copy(), fs.copy(), ist.copy()
        common = (x, uu, mass, hh, mv, f, i, 10.44, 6, True, 0.5, 100.0 * h.max(), *tm.bed, *tm.kernel_args())
        st = K.advance(*common, *(np.empty(xi.size) for _ in range(6))) if impl == "numba" else K.advance_np(*common)
        ends.append((st, x, uu, hh, mv))
    (s1, x1, u1, h1, m1), (s2, x2, u2, h2, m2), (s3, x3, u3, h3, m3) = ends
    assert s1 == s2
    np.testing.assert_allclose(x1, x2, rtol=1e-11)
    np.testing.assert_allclose(u1, u2, rtol=1e-9, atol=1e-11)
    np.testing.assert_allclose(h1, h2, rtol=1e-9)
    np.testing.assert_array_equal(m1, m2)
    assert np.max(np.abs(u3 - u1)) > 1e-3


def test_dual_stop_k_is_set_valued_where_the_dual_cell_stops():
    """``k_form="dual_stop"`` (session 15, lags16, an option; stress_findings.md F35 session-15
    addendum): ``"dual_update"``, and at a boundary whose dual cell stops, each of ``u_{j-1}, u_j, u_{j+1}`` (one
    neighbour at a margin) having flowed (``FLOWED``) and within the friction at rest's stop in one update,
    ``|u| <= dt_prev mu cos zeta_j``, K set-valued in [K_act, K_pass] like static friction: the value nearest to
    holding it, as at a boundary at rest among resting neighbours. The velocity differences there are the noise
    of the stopping; the node K would read them as compression (K_pass) or extension. At ``dt_prev = 0`` (the
    first update and the end game's static test), and where one of the three has not flowed (a pile starting from
    rest), it is ``"dual_update"``. Kernel equals twin."""
    scene = sh.load_scene("cap_plane").with_changes({"material": {"bed_friction_deg": 20.0}})
    assert mm.Options(k_form="dual_stop").k_form == "dual_stop"
    assert mm.build_terms(scene, mm.Options(k_form="dual_stop")).pressure[4] == K.K_DUAL_STOP
    n = 10
    xi, mass, h, _ = mm.initial_mesh(scene, n)
    xi = xi * (1.0 + 0.05 * np.sin(np.arange(n + 1.0)))  # a non-uniform mesh
    h = mass / np.diff(xi)
    zeta = scene.bed.zeta_nodes[0]
    mu_cz = np.tan(np.radians(20.0)) * np.cos(zeta)
    dtp = 0.1
    v = dtp * mu_cz  # the stop in one update
    # boundaries 0-5 stopping (|u| <= v, the signs of the differences mixed), 6 slow but 7 fast, 8-10 fast
    u = v * np.array([0.3, 0.5, 0.2, 0.9, -0.4, 0.6, 0.8, 3.0, 4.0, 5.0, 6.0])
    moved = np.full(n + 1, K.FLOWED, np.int8)
    started = moved.copy()
    started[2] = K.MOVED  # boundary 2 has moved but not flowed (a pile starting from rest): 1-3 are not stopping
    out = np.empty(n + 1), np.empty(n + 1), np.empty(n + 1)
    acc = {}
    for kf in ("dual_update", "dual_stop"):
        t = mm.build_terms(scene, mm.Options(mu=0.0, shock_viscosity=0.0, k_form=kf))
        for d in (0.0, dtp):
            for mv in (moved, np.full(n + 1, K.MOVED, np.int8), started):
                a_np, r_np, _ = K.node_forces_np(xi, u, h, mass, mv, *t.bed, *t.force_args(), d)
                K.node_forces(xi, u, h, mass, mv, *t.bed, *t.force_args(), *out, d)
                np.testing.assert_allclose(out[0], a_np, rtol=RTOL, atol=1e-15)
                np.testing.assert_allclose(out[1], r_np, rtol=RTOL, atol=1e-15)
                acc[kf, d, int(mv[0]), int(mv[2])] = a_np
    t = mm.build_terms(scene, mm.Options(mu=0.0, shock_viscosity=0.0, k_form="dual_stop"))
    ka, kp = t.pressure[1:3]
    assert kp / ka > 2.0
    q = t.pressure[0] * np.cos(zeta) * np.concatenate((
        [h[0] / (0.5 * (xi[1] - xi[0]))], (h[1:] - h[:-1]) / (0.5 * (xi[2:] - xi[:-2])),
        [-h[-1] / (0.5 * (xi[-1] - xi[-2]))]))  # Eq. (11)'s difference: the paper pressure form of Options()
    kstar = np.clip(np.sin(zeta) / q, ka, kp)
    stopping = [0, 1, 2, 3, 4, 5]  # 6 is slow, but its neighbour 7 is not: 6 is not stopping
    f, m = K.FLOWED, K.MOVED
    np.testing.assert_allclose(acc["dual_stop", dtp, f, f][stopping], np.sin(zeta) - kstar[stopping] * q[stopping],
                               rtol=1e-12, atol=1e-14)
    assert np.all(np.abs(acc["dual_stop", dtp, f, f][stopping]) <= np.abs(acc["dual_update", dtp, f, f][stopping]))
    # the set-valued K differs from the node K somewhere in the stopping patch (the control), nowhere else
    diff = set(np.flatnonzero(acc["dual_stop", dtp, f, f] != acc["dual_update", dtp, f, f]))
    assert diff and diff <= set(stopping), diff
    # a boundary that has moved but not flowed (starting) and its neighbours: "dual_update"'s K
    started_diff = set(np.flatnonzero(acc["dual_stop", dtp, f, m] != acc["dual_update", dtp, f, m]))
    assert started_diff == diff - {1, 2, 3}, (started_diff, diff)
    # no previous step, or nothing has flowed: "dual_update" bit for bit
    np.testing.assert_array_equal(acc["dual_stop", 0.0, f, f], acc["dual_update", 0.0, f, f])
    np.testing.assert_array_equal(acc["dual_stop", dtp, m, m], acc["dual_update", dtp, m, m])


# ---------------------------------------------------------------------------------------------------
# the drag's thickness at a boundary (drag_form; stress_findings.md F34 session-15 addendum)
def _drag_profile():
    """A non-uniform mesh of 9 cells; h rises linearly on cells 0-4, peaks at cell 5, falls after it."""
    xi = np.array([0.0, 0.9, 2.0, 3.0, 4.1, 5.0, 6.2, 7.0, 8.1, 9.0])
    h = np.array([0.1, 0.2, 0.3, 0.4, 0.5, 0.9, 0.6, 0.55, 0.5])
    return xi, h, h * np.diff(xi)


def test_drag_thickness_forms():
    """``drag_form``: ``"centred"`` is the published reading (the mass of the two cells over their length);
    ``"upwind"`` the cell upstream by the sign of u_j; ``"limited"`` (session 16's weight) centred where h is
    monotone with theta >= 1 / DRAG_THETA_SCALE and next to a margin, upwind at an extremum of h (theta <= 0),
    ``min(1, van Leer(4 theta))`` between, never beyond the centred value. The margins take the margin cell,
    u_j = 0 the centred value."""
    xi, h, mass = _drag_profile()
    n = xi.size - 1

    def centred(h, mass):
        return np.concatenate(([h[0]], (mass[:-1] + mass[1:]) / (xi[2:] - xi[:-2]), [h[-1]]))

    hc = centred(h, mass)
    up = np.full(n + 1, 0.4)
    down = -up
    np.testing.assert_array_equal(K.drag_thickness_np(xi, up, h, mass, K.DRAG_CENTRED), hc)
    hu = K.drag_thickness_np(xi, up, h, mass, K.DRAG_UPWIND)
    np.testing.assert_array_equal(hu[1:n], h[:-1])  # u > 0: the cell behind
    np.testing.assert_array_equal(K.drag_thickness_np(xi, down, h, mass, K.DRAG_UPWIND)[1:n], h[1:])  # ... ahead
    assert hu[0] == h[0] and hu[n] == h[-1]
    assert K.DRAG_THETA_SCALE == 4.0
    hl = K.drag_thickness_np(xi, up, h, mass, K.DRAG_LIMITED)
    # linear rise on cells 0-4 (theta = 1 at boundaries 2-4, boundary 1 next to the rear margin), the rise
    # steepening at boundary 5 (theta = 1/4: van Leer's phi of 4 theta = 1): all centred
    np.testing.assert_allclose(hl[1:6], hc[1:6], rtol=1e-15)
    assert hl[6] == h[5]  # boundary 6, behind it the peak: theta < 0, upwind
    np.testing.assert_allclose(hl[7:n], hc[7:n], rtol=1e-15)  # the fall behind the peak: theta 6 and 1, centred
    hd = K.drag_thickness_np(xi, down, h, mass, K.DRAG_LIMITED)
    assert hd[5] == h[5]  # u < 0: ahead of boundary 5 (upstream) the peak: upwind
    assert hd[n - 1] == hc[n - 1]  # next to the front margin, read towards it: centred
    # a thin tail, cells thickening by 5 and 6: boundary 2 theta = 0.04 / 0.25 = 0.16, phi = 1.28 / 1.64 (a blend)
    ht = np.array([0.01, 0.05, 0.3, 0.5, 0.6, 0.65, 0.7, 0.72, 0.73])
    mt = ht * np.diff(xi)
    hct = centred(ht, mt)
    tl = K.drag_thickness_np(xi, up, ht, mt, K.DRAG_LIMITED)
    assert tl[1] == hct[1]  # next to the margin: centred (session 15's weight: theta 0.25, phi 0.4 with h = 0 behind)
    assert tl[2] == pytest.approx(ht[1] + 1.28 / 1.64 * (hct[2] - ht[1]), rel=1e-14) and ht[1] < tl[2] < hct[2]
    # the weight is in [0, 1]: the limited thickness lies between the upstream cell's and the centred one
    for hh, mm_, uu in ((h, mass, up), (h, mass, down), (ht, mt, up), (ht, mt, down)):
        lim = K.drag_thickness_np(xi, uu, hh, mm_, K.DRAG_LIMITED)
        hup = K.drag_thickness_np(xi, uu, hh, mm_, K.DRAG_UPWIND)
        cen = centred(hh, mm_)
        assert np.all(lim >= np.minimum(hup, cen) * (1 - 1e-15)) and np.all(lim <= np.maximum(hup, cen) * (1 + 1e-15))
    u = up.copy()
    u[3] = 0.0
    assert K.drag_thickness_np(xi, u, h, mass, K.DRAG_LIMITED)[3] == hc[3]
    # the drag is a resistance in every form (the stopping rule keeps it from reversing motion): r >= 0
    for form in (K.DRAG_CENTRED, K.DRAG_UPWIND, K.DRAG_LIMITED):
        assert np.all(K.drag_thickness_np(xi, up, h, mass, form) > 0.0)


@pytest.mark.parametrize("drag_form", ["centred", "upwind", "limited"])
@pytest.mark.parametrize("name,changes,visc,form", [
    ("fig7", {"effects": {"drag": 0.02}}, "explicit", "dissipative"),
    ("cap_plane", {"effects": {"earth_pressure": "off", "drag": 0.01}}, "implicit", "paper")])
def test_drag_forms_twins(drag_form, name, changes, visc, form):
    """Each drag form: node_forces equals its twin (velocities of both signs, a resting stretch), and
    advance equals advance_np."""
    scene, terms, xi, mass, h, u = _state(name, changes=changes, viscosity=visc, form=form, drag_form=drag_form)
    assert terms.drag[2] == mm.DRAG_FORMS[drag_form]
    n1 = xi.size
    u[4:7] = 0.0
    u[11:14] = (-0.3, 0.0, 0.4)
    moved = np.ones(n1, np.int8)
    a, r, cz = np.empty(n1), np.empty(n1), np.empty(n1)
    K.node_forces(xi, u, h, mass, moved, *terms.bed, *terms.force_args(), a, r, cz, 0.0)
    a2, r2, _ = K.node_forces_np(xi, u, h, mass, moved, *terms.bed, *terms.force_args())
    np.testing.assert_allclose(a, a2, rtol=RTOL, atol=1e-14)
    np.testing.assert_allclose(r, r2, rtol=RTOL, atol=1e-14)
    hn = K.drag_thickness_np(xi, u, h, mass, mm.DRAG_FORMS[drag_form])
    drag = K.plain_term(terms.drag, "drag")
    terms0 = mm.build_terms(scene.with_changes({"effects": {"drag": 0.0}}),
                            mm.Options(viscosity=visc, viscosity_form=form, pressure_form="paper", k_form="node",
                                       shock_viscosity=0.0, friction_form="node", drag_form=drag_form))
    _, r0, _ = K.node_forces_np(xi, u, h, mass, moved, *terms0.bed, *terms0.force_args())
    np.testing.assert_allclose(r - r0, drag[0] * u * u / np.maximum(hn, drag[1]), rtol=1e-12, atol=1e-14)
    scene, terms, xi, mass, h, u = _state(name, cells=16, changes=changes, viscosity=visc, moving=False, form=form,
                                          drag_form=drag_form)
    (s1, x1, u1, h1, _, i1), (s2, x2, u2, h2, _, i2) = _advance_twins(terms, xi, mass, h, u + 0.2, 0.4, 60)
    assert s1 == s2 and s1 in (K.REACHED, K.CHUNK)
    np.testing.assert_array_equal(i1, i2)
    np.testing.assert_allclose(x1, x2, rtol=1e-11)
    np.testing.assert_allclose(u1, u2, rtol=1e-9, atol=1e-11)


def test_drag_form_defaults_by_viscosity_form_and_info():
    """``drag_form=None`` is ``"centred"`` (the published reading) in the paper form and ``"dissipative_h2"``,
    ``"limited"`` in the dissipative form (session 16; an option in session 15); ``info["drag_form"]`` records it;
    each default is bit for bit its named form, and the other form changes the result."""
    import lagrangian
    assert mm.DRAG_FORM_DEFAULTS == {"paper": "centred", "dissipative": "limited", "dissipative_h2": "centred"}
    scene = sh.load_scene("cap_plane").with_changes({"effects": {"drag": 0.01}})
    for form, df in mm.DRAG_FORM_DEFAULTS.items():
        assert mm.Options(viscosity_form=form).drag_form == df
        assert mm.build_terms(scene, mm.Options(viscosity_form=form)).drag[2] == mm.DRAG_FORMS[df]
        assert lagrangian.solve(scene, 8, t_end=0.2, viscosity_form=form).info["drag_form"] == df
    for form, other in (("paper", "limited"), ("dissipative", "centred")):
        a = lagrangian.solve(scene, 12, t_end=1.0, viscosity_form=form)
        b = lagrangian.solve(scene, 12, t_end=1.0, viscosity_form=form, drag_form=mm.DRAG_FORM_DEFAULTS[form])
        c = lagrangian.solve(scene, 12, t_end=1.0, viscosity_form=form, drag_form=other)
        np.testing.assert_array_equal(np.asarray(a.h), np.asarray(b.h))
        assert np.max(np.abs(np.asarray(c.h) - np.asarray(a.h))) > 0.0, form
