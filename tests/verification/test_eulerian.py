"""Verification of the Eulerian NOC/TVD solver against exact solutions (NOTES.md) and its invariants.

Observed orders are fitted over three or more resolutions. Figures measured when these tests were
written are quoted in the docstrings; the assertions are what the scheme must keep.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import brentq

import eulerian
import savage_hutter as sh
from eulerian import _kernels as K
from eulerian import finite_volume as fv

SCHEMES = ["nt", "kt"]


def _order(ns, errs):
    """Least-squares slope of log(err) against log(dx) (dx ~ 1/n)."""
    return float(-np.polyfit(np.log(ns), np.log(errs), 1)[0])


def _cell_averages(f, n, dx, sub=32):
    xf = (np.arange(n * sub) + 0.5) * dx / sub
    return f(xf).reshape(n, sub).mean(axis=1)


# ----------------------------------------------------------------------------- parabolic cap
def _cap_errors(scheme, cells_list, T=2.0, limiter="minmod"):
    scene = sh.load_scene("cap_plane")
    ex = sh.ParabolicCap.from_scene(scene)
    assert ex.valid(T)
    total, core, margins = [], [], []
    for cells in cells_list:
        r = eulerian.solve(scene, cells, output_times=[0.0, T], scheme=scheme, limiter=limiter)
        dx = r.info["dx"]
        x, h = r.x[-1], r.h[-1]
        e = np.abs(h - _cell_averages(lambda xi: ex.h(xi, T), x.size, dx)) * dx
        eta = (x - ex.x0(T)) / ex.g(T)
        total.append(e.sum())
        core.append(e[np.abs(eta) < 0.5].sum())
        margins.append(e[np.abs(np.abs(eta) - 1.0) < 0.2].sum())
    return np.array(total), np.array(core), np.array(margins)


@pytest.mark.parametrize("scheme", SCHEMES)
def test_cap_plane_convergence(scheme):
    """Parabolic cap (exact similarity solution) at t = 2, minmod, 25/50/100/200 cells across the pile.

    Measured L1(h) of the cell averages (00:50 UTC 2026-12-16, with the wet/dry margin reconstruction
    of eulerian._kernels._hslope/_wedge): kt 7.58e-3, 2.48e-3, 5.45e-4, 1.54e-4 (fitted order 1.91),
    nt 5.67e-3, 1.24e-3, 3.76e-4, 1.16e-4 (1.86); inside the pile (|xi - x0| < g/2) 2.03 / 2.18; the
    margins (|eta| in [0.8, 1.2]) 1.85 / 1.75, about half of the error. Before the margin treatment
    (minmod also against the dry side): kt 1.35, nt 1.10, margins 1.22 / 1.00, and the wet edge
    (h > 1e-8) ran 12-19 cells ahead of the exact front.

    Session 6 (F26: NT's gravity and friction on the cell's own volume; NT outputs interpolated in time
    inside a pair): nt 3.24e-3, 9.84e-4, 2.64e-4, 7.13e-5 (1.84; 2.3x smaller at 25 cells, 2.4x at 200),
    core 1.41e-3, 3.63e-4, 9.15e-5, 2.25e-5 (pairwise 1.96 / 1.99 / 2.03, fitted 1.990; it was 2.18,
    where the 2 % gravity deficit at the pile cancelled part of the flux error), margins 1.77. The core's
    order is asserted >= 1.95, not >= 2.0: a fitted order at the theoretical value is a coin toss for a
    second-order scheme (50/100/200/400 cells: nt 1.998, kt 1.9997, pairwise within 2 +- 0.03).
    """
    ns = np.array([25, 50, 100, 200])
    total, core, margins = _cap_errors(scheme, ns)
    assert np.all(np.diff(total) < 0) and np.all(np.diff(core) < 0)
    assert total[-1] < 2.5e-4
    assert _order(ns, total) >= 1.75
    assert _order(ns, margins) >= 1.65
    assert _order(ns, core) >= 1.95


@pytest.mark.parametrize("scheme", SCHEMES)
@pytest.mark.parametrize("limiter", ["mc", "vanleer", "superbee"])
def test_cap_order_with_every_limiter(scheme, limiter):
    """The margin treatment is the same for every limiter: at 50/100/200/400 cells the total L1 order is
    above 1.5 with each (measured kt: mc 1.79, vanleer 1.81, superbee 1.86; nt: 1.65, 1.73, 1.65;
    margins kt 1.68 / 1.72 / 1.75, nt 1.58 / 1.69 / 1.49)."""
    ns = np.array([50, 100, 200, 400])
    total, core, margins = _cap_errors(scheme, ns, limiter=limiter)
    assert _order(ns, total) >= 1.55
    assert _order(ns, margins) >= 1.4


@pytest.mark.parametrize("scheme", SCHEMES)
def test_cap_wet_edge_follows_the_exact_margins(scheme):
    """The wet region (h > h_dry) ends within a few cells of the exact front, at every resolution (no
    precursor film run ahead by numerical diffusion): measured 1.5-10.5 cells (kt) and 0.5-6.9 (nt)
    at 50-800 cells (before the margin treatment: 12-19 cells with minmod), and the front (h_front
    contour) converges."""
    scene = sh.load_scene("cap_plane")
    ex = sh.ParabolicCap.from_scene(scene)
    T = 2.0
    ferr = []
    for cells in [50, 100, 200]:
        r = eulerian.solve(scene, cells, output_times=[0.0, T], scheme=scheme)
        dx = r.info["dx"]
        wet = np.nonzero(r.h[-1] > 1e-8)[0]
        edge = (wet[-1] + 1) * dx
        assert edge - ex.front(T) < 9.0 * dx
        ferr.append(abs(r.front[-1] - ex.front(T)))
    assert ferr[0] > ferr[1] > ferr[2]


@pytest.mark.parametrize("scheme", SCHEMES)
def test_cap_plane_mass_to_roundoff(scheme):
    r = eulerian.solve("cap_plane", 40, t_end=3.0, scheme=scheme)
    m0 = r.mass[0]
    assert np.all(np.abs(r.mass + r.mass_out - m0) <= 1e-14 * m0 * 10)
    assert r.info["mass_clipped"] == 0.0
    assert np.all(r.h >= 0.0)


# ----------------------------------------------------------------------------- dam break
@pytest.mark.parametrize("scheme", SCHEMES)
def test_dambreak_fan_and_front_converge(scheme):
    """Mangeney et al. (2000) dam break at t = 4 (< t_valid = 8.8).

    Measured L1(h) over the fan (with the wet/dry margin rule, 2026-12-16): nt 6.22e-2, 3.07e-2,
    1.43e-2; kt 5.73e-2, 2.77e-2, 1.34e-2 at 40, 80, 160 cells across the 4-long reservoir (order
    ~1: the fan's head and tail are kinks; before the margin rule nt 5.20e-2, 2.78e-2, 1.36e-2, kt
    5.40e-2, 2.81e-2, 1.32e-2). The front (where h crosses 1e-2) against the exact position of that
    contour: nt -0.21, -0.10, -0.029; kt -0.17, -0.088, -0.027 at 80, 160, 320 cells (before: nt
    -0.21, -0.13, -0.045; kt -0.16, -0.11, -0.041). The tip of a wet/dry rarefaction (h vanishing
    quadratically) converges slowly: the margin rule assumes a linear margin.
    """
    scene = sh.load_scene("dambreak_plane")
    ex = sh.DamBreak.from_scene(scene)
    T = 4.0
    assert T < ex.t_valid
    ns = np.array([40, 80, 160])
    errs = []
    for cells in ns:
        r = eulerian.solve(scene, cells, output_times=[0.0, T], scheme=scheme)
        dx = r.info["dx"]
        x, h = r.x[-1], r.h[-1]
        X = x - ex.x_dam - 0.5 * ex.m * T * T
        fan = (X > -ex.c0 * T) & (X < 2.0 * ex.c0 * T)
        he = _cell_averages(lambda xi: ex.h(xi, T), x.size, dx)
        errs.append(np.abs(h - he)[fan].sum() * dx)
    assert np.all(np.diff(errs) < 0)
    assert _order(ns, errs) >= 0.85

    thr = 1e-2
    x_thr = ex.x_dam + 0.5 * ex.m * T * T + T * (2.0 * ex.c0 - 3.0 * math.sqrt(ex.beta * thr))
    ferr = []
    for cells in [80, 160, 320]:
        r = eulerian.solve(scene, cells, output_times=[0.0, T], scheme=scheme, h_front=thr)
        ferr.append(abs(r.front[-1] - x_thr))
    assert ferr[0] > ferr[1] > ferr[2]
    assert ferr[2] < 0.06


# ----------------------------------------------------------------------------- shock up the slope
def _shock_exact(scene):
    beta = scene.eps * scene.material.k_act * math.cos(float(scene.bed.zeta_nodes[0]))
    h1, u1 = scene.release.height, scene.release.velocity
    # jump conditions for a state (h2, 0) behind the shock: u1^2 = beta (h2-h1)^2 (h2+h1) / (2 h1 h2)
    h2 = brentq(lambda h2: beta * (h2 - h1) ** 2 * (h2 + h1) / (2 * h1 * h2) - u1 * u1, h1 * (1 + 1e-9), 50 * h1)
    return h1, h2, h1 * abs(u1) / (h2 - h1)


@pytest.mark.parametrize("scheme", SCHEMES)
def test_shock_moves_up_the_slope_at_the_jump_speed(scheme):
    """Uniform flow stopped at the wall: a shock climbs the slope at S = h1|u1|/(h2 - h1).

    Measured: |position - S t| <= 0.012 at t = 2..8 for 25 to 200 cells; nt <= 0.08 dx (0.0007 at 200
    cells). kt: the material behind the shock is held by friction, and held cells are rigid faces for
    KT (no numerical diffusion out of them, the upwind flux of what flows into them; see
    eulerian._kernels.kt_stage): the shock is sharper and its mid-height contour lags S t by 0.04-0.23 dx
    (max |error| 0.032, 0.018, 0.0091, 0.0045 at 25, 50, 100, 200 cells, first order; about the same
    lag at t = 4, 6, 8, so the speed is the jump-condition speed), and the first cells held at the wall
    take 2.5 % too much volume at every resolution (nt: 0.14 % ... 0.02 %).
    """
    scene = sh.load_scene("shock_plane")
    assert scene.material.k_act == pytest.approx(scene.material.k_pass)   # beta the same on both sides
    h1, h2, S = _shock_exact(scene)
    for cells in [25, 50, 100]:
        # the exact solution is for an infinite layer: it flows in through the lower end (transmissive)
        r = eulerian.solve(scene, cells, output_times=[0.0, 2.0, 4.0, 6.0, 8.0], scheme=scheme,
                           outlet="transmissive")
        dx = r.info["dx"]
        assert r.t[-1] == 8.0            # scene.run.t_end
        mid = 0.5 * (h1 + h2)
        for k in range(1, r.t.size):
            x, h = r.x[k], r.h[k]
            i = np.nonzero(h > mid)[0][-1]
            xs = x[i] + (h[i] - mid) / (h[i] - h[i + 1]) * dx
            assert abs(xs - S * r.t[k]) <= 0.25 * dx
        # behind the shock the material is at rest at the jump-condition thickness (friction balances
        # gravity exactly on this slope, a knife edge for the stopping rule: round-off leaves
        # velocities of order 1e-4 |u1| in a few cells)
        behind = r.x[-1] < S * 8.0 - 5 * dx
        assert np.all(np.abs(r.u[-1][behind]) <= 2e-3 * abs(scene.release.velocity))
        if scheme == "nt":
            assert np.max(np.abs(r.h[-1][behind] - h2)) < 0.015 * h2
        else:
            # kt with rigid held faces: the L1 error behind the shock is first order, 0.10-0.11 dx h2;
            # its pointwise error at the wall is a known defect (test_kt_wall_cells_overshoot below)
            assert np.abs(r.h[-1][behind] - h2).sum() * dx < 0.2 * dx * h2
        # inflow through the upper end is counted (negative mass_out): conserved to round-off
        assert r.mass_out[-1] < 0.0
        assert abs(r.mass[-1] + r.mass_out[-1] - r.mass[0]) < 1e-13


@pytest.mark.xfail(strict=True, reason="known defect of kt with rigid held faces: the wall cell takes 2.5 % too "
                   "much volume at every resolution (25-200 cells: max |h - h2| = 0.0247 h2); nt meets the same "
                   "1.5 % bound. Cause (notes/front.md): the captured shock leaves a start-up overshoot in the cells "
                   "it stops (wall cell 1.038 h2 at t = 0.79, 50 cells), the shallow-water analogue of 'wall "
                   "heating' (Noh 1987), and a held cell next to a held one is rigid, it cannot lose volume: the wall "
                   "cell and its neighbour are held in the same step, and the wall cell's 1.0247 h2 is locked in "
                   "(with rigid faces switched off it relaxes to 1.0 %); not the wall's mirror flux (the exact wall "
                   "pressure there gives 2.6 %). Since F33's shock-layer faces (session 7: a held cell's face to a "
                   "neighbour that has flowed and moves into it takes the central flux) only the wall cell is off: the "
                   "first cells hold 1.0247, 1.0026, 1.0015, 1.0010 h2 at each of 25, 50, 100 cells (1.0023, 1.0016, "
                   "1.0011 before session 12's excess diffusion at the shock layer's faces; before F33: "
                   "1.0248, 1.0218, 1.0198, 1.0166, ...); its L1 error is first order (the shock test above)")
def test_kt_wall_cells_overshoot():
    """The thickness behind the shock at the wall within 1.5 % of the jump-condition value, as for nt."""
    scene = sh.load_scene("shock_plane")
    h1, h2, S = _shock_exact(scene)
    for cells in [25, 50, 100]:
        r = eulerian.solve(scene, cells, output_times=[0.0, 8.0], scheme="kt", outlet="transmissive")
        behind = r.x[-1] < S * 8.0 - 5 * r.info["dx"]
        assert np.max(np.abs(r.h[-1][behind] - h2)) < 0.015 * h2


def test_beta_gradient_option_is_neutral_where_beta_is_constant_and_not_on_the_chute():
    a = eulerian.solve("shock_plane", 30, scheme="kt", beta_gradient="source", outlet="transmissive")
    b = eulerian.solve("shock_plane", 30, scheme="kt", beta_gradient="none", outlet="transmissive")
    assert np.array_equal(a.h, b.h)
    c = eulerian.solve("pluss87", 30, scheme="kt", beta_gradient="source", t_end=4.0)
    d = eulerian.solve("pluss87", 30, scheme="kt", beta_gradient="none", t_end=4.0)
    assert np.max(np.abs(c.h - d.h)) > 1e-3


# ----------------------------------------------------------------------------- rest
@pytest.mark.parametrize("scheme", SCHEMES)
def test_rest_plane_stays_exactly_at_rest(scheme):
    scene = sh.load_scene("rest_plane")
    r = eulerian.solve(scene, 40, output_times=np.linspace(0.0, 500.0, 11), scheme=scheme)
    assert r.stop_time == 0.0
    assert r.info["steps"] == 0
    for k in range(r.t.size):
        assert np.array_equal(r.h[k], r.h[0])
        assert np.all(r.u[k] == 0.0)


@pytest.mark.parametrize("scheme", SCHEMES)
def test_held_pile_does_not_creep_while_other_mass_moves(scheme):
    """A pile held by friction next to a moving blob: the pile stays bit for bit, mass is conserved,
    and everything comes to rest (the blob is stopped by friction before it reaches the pile)."""
    setup = fv.build(sh.load_scene("rest_plane"), 40, fv.Options(scheme=scheme))
    march = fv.March(setup)
    g, n = K.G, setup.n
    x = setup.x
    blob = (x > 0.3) & (x < 0.8)
    march.h[g:g + n][blob] = 0.4 * (1.0 - ((x[blob] - 0.55) / 0.25) ** 2)
    march.q[g:g + n][blob] = march.h[g:g + n][blob] * 0.3
    pile = x > 1.5
    h_pile = march.h[g:g + n][pile].copy()
    m0 = march.h[g:g + n].sum() * setup.dx
    for t in np.linspace(0.5, 20.0, 40):
        march.advance_to(t)
        h, q = march.physical()
        assert np.array_equal(h[pile], h_pile) and np.all(q[pile] == 0.0)
        assert abs(h.sum() * setup.dx + march.mass_out - m0) < 1e-14
    assert march.stop_time is not None and march.stop_time > 0.5
    h, q = march.physical()
    assert h[(x > 1.4) & (x < 1.95)].max() == 0.0   # the blob stopped short of the pile


# ----------------------------------------------------------------------------- Pluss experiments
@pytest.mark.parametrize("scheme", SCHEMES)
@pytest.mark.parametrize("name", ["pluss87", "pluss28"])
def test_pluss_runs_to_rest_in_the_runout(name, scheme):
    """The chute experiments stop, with the front in the horizontal run-out (beyond bed.s[2]).

    Measured at 50 cells: pluss87 front 11.35 (nt) / 11.35 (kt); pluss28 16.33 / 16.43 (dimensionless)
    (before the wet/dry margin rule: 11.50 / 11.43, 16.46 / 16.47; the 400-cell fronts are 11.35-11.38 and
    16.31-16.36).
    """
    scene = sh.load_scene(name)
    r = eulerian.solve(scene, 50, scheme=scheme, dt_out=0.5)
    assert r.stop_time is not None and 0.0 < r.stop_time < 40.0
    assert r.solver == "eulerian" and r.at_rest
    assert scene.bed.s[2] < r.front[-1] < scene.bed.end
    assert scene.bed.s[2] - 2.0 < r.rear[-1] < r.front[-1]
    assert np.all(r.u[-1] == 0.0)
    assert abs(r.mass[-1] + r.mass_out[-1] - r.mass[0]) < 1e-13
    assert r.mass_out[-1] == 0.0


# ----------------------------------------------------------------------------- KT stage-2 CFL check (F21)
def _pressureless_arc_box():
    # tests/stress/test_fuzz.py's regression "pressureless-arc-box": frictionless, earth pressure off, on
    # an arc bed that is downhill everywhere (zeta = zeta0 (1 - a xi) > 0 on the whole bed)
    return sh.scene_from_dict({
        "name": "arc-box", "units": "dimensionless", "scales": {"eps": 0.01},
        "bed": {"type": "arc", "slope_deg": 33.75, "a": 0.09375, "length": 8.0},
        "material": {"bed_friction_deg": 0.0, "internal_friction_deg": 15.0},
        "release": {"shape": "box", "rear": 0.978515625, "length": 1.646484375, "height": 1.0},
        "effects": {"curvature": False, "earth_pressure": "off", "drag": 0.0}}, source="<test>")


@pytest.mark.parametrize("cells", [16, 64])
def test_kt_no_upslope_jet_on_a_frictionless_downhill_bed(cells):
    """F21 (stress_findings.md): without friction and pressure every particle of a box released on a bed
    that is downhill everywhere accelerates downhill, u >= 0 at all times. KT's first stage nearly empties
    the rear margin cell (its sub-cell wedge holds the volume at the inner face) while its momentum keeps
    the gravity source of the whole start mass; the second stage then ran with the first stage's dt at a
    CFL number of 4.9 (16 cells; ~1.7e4 at 64) and threw the margin back upslope: u = -1.25 in 0.014 of
    volume at 16 cells, u = -3.9 at 64 before the fix. The step is now rejected and retried with
    ``cfl dx / a2`` (``K.KT_CFL_MAX``): no u < 0 at 16 and 64 cells, with 1 and 5 rejected steps."""
    scene = _pressureless_arc_box()
    times = np.linspace(0.0, 4.0, 201)
    r = eulerian.solve(scene, cells, output_times=times, scheme="kt")
    assert r.info["steps_rejected"] >= 1            # the rule is exercised here
    assert np.min(r.u) >= 0.0, (np.min(r.u), r.t[np.argmin(np.min(r.u, axis=1))])
    # the march does not depend on the output times (rejections included; outputs inside a step are
    # shortened copies reached by checked sub-steps): two outputs only, the same states and steps
    r2 = eulerian.solve(scene, cells, output_times=[0.0, 2.0, 4.0], scheme="kt")
    assert r2.info["steps"] == r.info["steps"] and r2.info["steps_rejected"] == r.info["steps_rejected"]
    assert np.array_equal(r2.h[1:], r.h[[100, 200]]) and np.array_equal(r2.u[1:], r.u[[100, 200]])


# ----------------------------------------------------------------------------- machinery
@pytest.mark.parametrize("scheme", SCHEMES)
@pytest.mark.parametrize("name", ["pluss87", "dambreak_plane"])
def test_active_window_is_identical_to_full_update(name, scheme):
    kw = {} if name == "pluss87" else {"t_end": 6.0}
    a = eulerian.solve(name, 30, scheme=scheme, window=True, **kw)
    b = eulerian.solve(name, 30, scheme=scheme, window=False, **kw)
    assert np.array_equal(a.t, b.t)
    assert np.array_equal(a.h, b.h) and np.array_equal(a.u, b.u)
    assert a.stop_time == b.stop_time and a.info["steps"] == b.info["steps"]
    assert b.info["window_fraction"] == 1.0
    assert a.info["window_fraction"] < (0.65 if name == "pluss87" else 0.4)


@pytest.mark.parametrize("scheme", SCHEMES)
def test_outflow_is_one_way(scheme):
    """F20: a frictionless cap crosses the top of a counter-slope that ends the bed; part leaves, the rest
    slides back. With the default outlet nothing re-enters: mass_out never falls, the mass that stays is
    conserved with it, and the corrected energy does not rise (it rose by 11 % of the energy in motion
    with the copied ghost state, at every resolution). The transmissive outlet keeps the old behaviour:
    mass flows back in (mass_out falls)."""
    from tests.stress.test_fuzz import REGRESSIONS
    from tests.stress.invariants import energy_rise
    scene = sh.scene_from_dict(REGRESSIONS["valley-outlet"][0], source="<valley-outlet>")
    for cells in (16, 64):
        r = eulerian.solve(scene, cells, t_end=12.0, scheme=scheme)
        assert r.info["outlet"] == "outflow"
        assert 0.3 * r.mass[0] < r.mass_out[-1] < 0.95 * r.mass[0]
        # NT: an output inside a pair is interpolated in time between the march's states, so its outflow
        # lies between theirs (with a shortened copy of the pair it could exceed the full pair's: -2.7e-3
        # of the mass at 16 cells, -3.5e-3 with F26's source; the copied ghosts gave -0.50)
        assert np.all(np.diff(r.mass_out) >= 0.0)
        np.testing.assert_allclose(r.mass + r.mass_out, r.mass[0], rtol=0, atol=1e-13)
        rise, scale, _ = energy_rise(r, scene, "eq3")
        assert rise <= 0.2 / cells * scale, rise / scale   # measured 1.7e-3 / 1.8e-4 (nt), 2.4e-3 / 2.2e-4 (kt)
    t = eulerian.solve(scene, 16, t_end=12.0, scheme=scheme, outlet="transmissive")
    assert np.min(np.diff(t.mass_out)) < -1e-2


def test_nt_output_inside_a_pair_is_continuous_in_time():
    """An NT output time inside a pair is interpolated in time between the march's states (F26, session
    6): just after a state of the march the output is that state, to O(the time elapsed), and outputs
    inside one pair lie on a straight line. A shortened pair (the rule before) projected onto the
    staggered grid and back whatever its length: 1e-10 after a state of the march it differed from it by
    the projection's diffusion (measured 1.4e-3 in h here, of h_max 0.91)."""
    setup = fv.build(sh.load_scene("cap_plane"), 40, fv.Options(scheme="nt"))
    a = fv.March(setup)
    a.advance_to(0.7)
    tn = a.t_march
    assert 0.0 < tn < 0.7 and a.ready == 1      # 0.7 lies inside a pair: the march stayed at tn
    b = fv.March(setup)
    b.advance_to(tn)                            # the march's own state at tn (a full pair ends there)
    assert b.ready == 0 and b.t_march == tn
    h_n, q_n = b.physical()
    out = []
    for k in (1, 2, 3):
        b.advance_to(tn + k * 1e-10)
        assert b.ready == 1 and b.t_march == tn
        out.append(b.physical())
    scale = h_n.max()
    assert np.max(np.abs(out[0][0] - h_n)) < 1e-7 * scale
    assert np.max(np.abs(out[0][1] - q_n)) < 1e-7 * scale
    np.testing.assert_allclose(out[2][0] - out[1][0], out[1][0] - out[0][0], rtol=0, atol=1e-14 * scale)
    # the output at 0.7 is the linear interpolation between the march's states at tn and at the end of
    # the pair, t1 (found by moving the target on until the march takes the pair; a march sent to t1
    # exactly lands on it)
    c = fv.March(setup)
    c.advance_to(tn)
    target = 0.7
    while c.t_march == tn:
        target += 1e-3
        c.advance_to(target)
    t1 = c.t_march
    d = fv.March(setup)
    d.advance_to(t1)
    assert d.ready == 0 and d.t_march == t1
    h1, q1 = d.physical()
    th = (0.7 - tn) / (t1 - tn)
    h7, q7 = a.physical()
    np.testing.assert_allclose(h7, h_n + th * (h1 - h_n), rtol=0, atol=1e-14 * scale)
    np.testing.assert_allclose(q7, q_n + th * (q1 - q_n), rtol=0, atol=1e-14 * scale)


def test_draining_cells_keep_no_spurious_speed():
    """F22: without earth pressure the rear cells of a cap on a frictionless plane drain while gravity
    drives them; a cell that lost most of its volume in a pair kept the momentum of its start volume (an
    NT output at t = 1.68, 20 cells, held h 1.04e-8 at u = 9580 and the energy rose by 7.2e-2 of that in
    motion). Its speed is now bounded by twice the pair's largest wave speed plus what gravity and
    friction add; the momentum removed is reported and tiny."""
    from tests.stress.test_fuzz import REGRESSIONS
    from tests.stress.invariants import energy_rise
    scene = sh.scene_from_dict(REGRESSIONS["pressureless-plane-cap"][0], source="<pressureless-plane-cap>")
    for cells in (16, 20, 24):
        r = eulerian.solve(scene, cells, t_end=12.0)
        # films (h ~ 1e-7) still run ahead of the bulk (1.10), but no longer at 15 / 9580 / 96 (16 / 20 /
        # 24 cells, before): measured 3.43 / 1.63 / 1.96
        assert np.max(np.abs(r.u)) < 5.0, np.max(np.abs(r.u))
        assert r.info["momentum_capped"] < 1e-4                   # measured 2.2e-5 at 20 cells
        rise, scale, _ = energy_rise(r, scene, "eq3")
        assert rise <= 0.2 / cells * scale, rise / scale          # measured 5.5e-5 at 20 cells


def test_outlet_option_checked():
    with pytest.raises(sh.SceneError, match="outlet"):
        eulerian.solve("cap_plane", 10, t_end=0.1, outlet="wall")


def test_outflow_counted_mass_conserved():
    scene = sh.load_scene("cap_plane").with_changes({"bed": {"length": 3.0}})
    for scheme in SCHEMES:
        r = eulerian.solve(scene, 40, t_end=5.0, scheme=scheme)
        assert r.mass_out[-1] > 0.3 * r.mass[0]
        np.testing.assert_allclose(r.mass + r.mass_out, r.mass[0], rtol=0, atol=1e-14)
        assert np.all(np.diff(r.mass_out) >= -1e-15)


def test_solver_errors_name_time_and_place():
    setup = fv.build(sh.load_scene("cap_plane"), 20, fv.Options(scheme="kt"))
    march = fv.March(setup)
    march.advance_to(0.1)
    march.h[K.G + 30] = np.nan
    with pytest.raises(sh.SolverError) as err:
        march.advance_to(0.2)
    assert err.value.t is not None and abs(err.value.xi - (30 + 0.5) * setup.dx) <= 2.5 * setup.dx
    march = fv.March(setup)
    march.q[K.G + 30] = 1e9 * march.h[K.G + 30] + 1e9   # a blow-up: the step would collapse
    with pytest.raises(sh.SolverError, match="collapsed") as err:
        march.advance_to(0.2)
    assert err.value.t == 0.0
    with pytest.raises(sh.SolverError, match="step limit") as err:
        eulerian.solve("cap_plane", 20, t_end=2.0, max_steps=5)
    assert err.value.t is not None and 0.0 < err.value.t < 2.0


def test_second_solve_does_not_compile():
    eulerian.solve("cap_plane", 20, t_end=0.5, scheme="nt")
    n_sig = len(K.advance.signatures)
    r = eulerian.solve("pluss87", 20, t_end=0.5, scheme="kt", limiter="mc")   # other effects, scheme
    assert len(K.advance.signatures) == n_sig
    assert r.seconds < 1.0


@pytest.mark.slow
@pytest.mark.parametrize("scheme", SCHEMES)
def test_specialized_driver_is_bit_identical(scheme):
    """March(specialize=True): the driver compiled with the effect code a literal (K.advance_for; one
    compile per combination, ~10 s, hence slow) gives the same bits as the generic one, output by output."""
    setup = fv.build(sh.load_scene("pluss87"), 40, fv.Options(scheme=scheme))
    a, b = fv.March(setup), fv.March(setup, specialize=True)
    for t in np.linspace(0.25, 12.0, 48):
        a.advance_to(t)
        b.advance_to(t)
        for x, y in zip(a.physical(), b.physical()):
            assert np.array_equal(x, y)
    assert a.steps == b.steps and a.stop_time == b.stop_time and a.stop_time is not None
    assert b._advance is K.advance_for(setup.code) and a._advance is K.advance
    # and through the public option
    r1 = eulerian.solve("pluss87", 40, scheme=scheme)
    r2 = eulerian.solve("pluss87", 40, scheme=scheme, specialize=True)
    assert np.array_equal(r1.h, r2.h) and np.array_equal(r1.u, r2.u) and r1.stop_time == r2.stop_time
    assert r2.info["specialize"] is True and r1.info["specialize"] is False


def test_storage_hdf5_and_progress(tmp_path):
    from pde import FileStorage

    path = tmp_path / "run.h5"
    r = eulerian.solve("cap_plane", 20, output_times=[0.0, 0.5, 1.0], storage=path, progress=True)
    st = FileStorage(path, write_mode="read_only")
    np.testing.assert_allclose(st.times, r.t)
    np.testing.assert_array_equal(st.data[-1][0], r.h[-1])
    st.close()
    assert r.h.shape == (3, r.info["n_cells_grid"]) and r.x.shape == r.h.shape
    assert r.front[0] == pytest.approx(sh.load_scene("cap_plane").release.front, abs=0.05)


@pytest.mark.slow
@pytest.mark.parametrize("scheme", SCHEMES)
@pytest.mark.parametrize("name", ["pluss87", "pluss28"])
def test_runout_ladder_converges(name, scheme):
    """With beta_gradient = "source" both schemes come to rest at every rung and the run-out settles.

    Measured fronts at 50, 100, 200, 400 cells (with the wet/dry margin rule, 2026-12-16): pluss87 kt
    11.35, 11.37, 11.35, 11.36, nt 11.35, 11.34, 11.33, 11.33; pluss28 kt 16.43, 16.38, 16.36, 16.35, nt
    16.33, 16.32, 16.31, 16.30 (before it: pluss87 kt 11.43, 11.43, 11.38, 11.38, nt 11.50, 11.43, 11.38,
    11.35; pluss28 kt 16.47, 16.41, 16.38, 16.36, nt 16.46, 16.39, 16.34, 16.31). (With
    beta_gradient = "none" the deposits do not come to rest at 100-200 cells and more; see the report.)
    """
    fronts = []
    for cells in [50, 100, 200, 400]:
        r = eulerian.solve(name, cells, scheme=scheme, dt_out=1.0, t_max=60.0)
        assert r.stop_time is not None
        fronts.append(r.front[-1])
    d = np.abs(np.diff(fronts))
    assert d[-1] < 0.05 and d[-1] <= d[:-1].max()
