"""Verification of the Lagrangian moving-mesh solver (HSN89 Eqs. 6-13) against exact solutions.

* Parabolic cap on a plane (``cap_plane``, mu = 0): the L1 error of h, measured as the difference of
  the cell thicknesses from the exact cell averages over the same (moving) cells, converges at second
  order; the point values at the cell centres converge at second order too (the average and the centre
  value of a parabola differ by O(dxi^2)). Front and rear against x0 +/- g.
* Dam break (``dambreak_plane``, mu = 0): the front (the last boundary, where h = 0) converges to
  2 c0 t + m t^2 / 2 from behind at order about 1/3: the dry front of the fan has h ~ s^2, so the margin
  cell of mass dm reaches ~ dm^(1/3) into it.
* Pile at rest (``rest_plane``): u = 0 and h unchanged, bit for bit.
* Mass conserved to round-off; ``pluss87`` and ``pluss28`` run to rest with the front in the run-out zone.
"""

from __future__ import annotations

import numpy as np
import pytest

import lagrangian
import savage_hutter as sh
from lagrangian import moving_mesh as mm
from lagrangian import _kernels as K


def _order(n, err):
    """Least-squares observed order of err ~ n^-p."""
    return -np.polyfit(np.log(np.asarray(n, float)), np.log(np.abs(np.asarray(err, float))), 1)[0]


def _cap_errors(cells, t, mu=0.0, viscosity="explicit", viscosity_form="paper"):
    scene = sh.load_scene("cap_plane")
    cap = sh.ParabolicCap.from_scene(scene)
    assert cap.valid(t)
    res = lagrangian.solve(scene, cells, t_end=t, output_times=[0.0, t], mu=mu, viscosity=viscosity,
                           viscosity_form=viscosity_form)
    xb = res.info["xi_boundaries"]
    dl = np.diff(xb)
    g, x0 = cap.g(t), cap.x0(t)

    def cumulative(x):  # exact volume behind x
        eta = np.clip((x - x0) / g, -1.0, 1.0)
        return cap.A * (eta - eta ** 3 / 3.0)

    h_avg = np.diff(cumulative(xb)) / dl
    return {
        "l1_avg": float(np.sum(np.abs(res.h[-1] - h_avg) * dl)),
        "l1_point": float(np.sum(np.abs(res.h[-1] - cap.h(res.x[-1], t)) * dl)),
        "front": float(res.front[-1] - cap.front(t)),
        "rear": float(res.rear[-1] - cap.rear(t)),
        "centre": float(0.5 * (res.front[-1] + res.rear[-1]) - x0),
        "result": res,
    }


CAP_CELLS = [50, 100, 200, 400]


@pytest.fixture(scope="module")
def cap_ladder():
    return [_cap_errors(n, 2.0) for n in CAP_CELLS]


def test_cap_l1_error_converges_at_second_order(cap_ladder):
    e = [c["l1_avg"] for c in cap_ladder]
    pairs = np.log2(np.array(e[:-1]) / np.array(e[1:]))
    assert _order(CAP_CELLS, e) >= 1.5, (e, pairs)
    assert np.all(pairs >= 1.5), pairs  # measured 2.69, 2.16, 1.99
    assert e[-1] < 1e-7  # measured 2.0e-8 at 400 cells
    p = [c["l1_point"] for c in cap_ladder]
    assert _order(CAP_CELLS, p) >= 1.9, p  # point values at the centres: measured 2.00


def test_cap_front_and_rear_follow_x0_plus_minus_g(cap_ladder):
    f = [c["front"] for c in cap_ladder]
    r = [c["rear"] for c in cap_ladder]
    assert _order(CAP_CELLS, f) >= 1.5, f  # measured 2.0 (1.1e-6 at 400 cells)
    assert _order(CAP_CELLS, r) >= 1.5, r
    assert abs(f[-1]) < 1e-5 and abs(r[-1]) < 1e-5
    # the centre of mass moves exactly as x0(t) on a plane (Eqs. 14-15), to round-off
    assert max(abs(c["centre"]) for c in cap_ladder) < 1e-11
    for c in cap_ladder:
        assert c["result"].mass[-1] == pytest.approx(sh.ParabolicCap.from_scene(sh.load_scene("cap_plane")).volume,
                                                     rel=1e-14)


@pytest.mark.parametrize("viscosity", ["explicit", "implicit"])
def test_cap_with_artificial_viscosity_converges(viscosity):
    """u is linear in the cap, so mu d2u/dxi2 = 0 in the exact solution: with mu = 0.02 the scheme still
    converges to it (first order: the end boundaries carry no viscous term)."""
    cells = [50, 100, 200]
    e = [_cap_errors(n, 2.0, mu=0.02, viscosity=viscosity) for n in cells]
    assert _order(cells, [c["l1_avg"] for c in e]) >= 0.9  # measured 1.06
    assert _order(cells, [c["front"] for c in e]) >= 0.9  # measured 1.1
    assert abs(e[-1]["front"]) < 1e-3


def test_dam_break_front_converges():
    """The front converges to 2 c0 t + m t^2 / 2 from behind, at order ~ 1/3 (dry front, h ~ s^2)."""
    scene = sh.load_scene("dambreak_plane")
    db = sh.DamBreak.from_scene(scene)
    t = 4.0
    assert t < db.t_valid
    cells = [100, 200, 400, 800, 1600]
    err, fan = [], []
    for n in cells:
        res = lagrangian.solve(scene, n, t_end=t, output_times=[0.0, t], mu=0.0)
        err.append(res.front[-1] - db.front(t))
        xb = res.info["xi_boundaries"]
        dl = np.diff(xb)
        q = np.linspace(0.0, 1.0, 41)
        h_avg = np.trapezoid(db.h(xb[:-1, None] + q[None, :] * dl[:, None], t), q, axis=1)
        X = res.x[-1] - db.x_dam - 0.5 * db.m * t * t
        sel = X >= -db.c0 * t  # where the exact fan holds (the reservoir's rear has its own wave)
        fan.append(np.sum(np.abs(res.h[-1] - h_avg)[sel] * dl[sel]))
        assert res.mass[-1] == pytest.approx(scene.release.volume, rel=1e-14)
    err = np.array(err)
    assert np.all(err < 0.0)  # behind the exact front
    assert np.all(np.diff(np.abs(err)) < 0.0), err  # monotone convergence
    pairs = np.log2(np.abs(err[:-1] / err[1:]))
    assert np.all(pairs >= 0.25), pairs  # measured 0.27, 0.28, 0.29, 0.30 (rising to 1/3)
    assert abs(err[-1]) < 0.05 * (db.front(t) - db.x_dam)  # measured 3.9 % of the distance run
    # the thickness in the fan converges as well (measured orders 0.63 ... 0.88)
    assert np.all(np.diff(fan) < 0.0) and _order(cells, fan) >= 0.6, fan


@pytest.mark.parametrize("viscosity", ["explicit", "implicit"])
@pytest.mark.parametrize("mu", [0.0, 0.02])
def test_pile_held_by_friction_stays_exactly_at_rest(viscosity, mu):
    scene = sh.load_scene("rest_plane")
    res = lagrangian.solve(scene, 64, t_end=5.0, mu=mu, viscosity=viscosity)
    assert np.all(res.u == 0.0)
    assert np.all(res.h == res.h[0]) and np.all(res.x == res.x[0])  # bit for bit
    assert np.all(res.front == res.front[0]) and np.all(res.rear == res.rear[0])
    _, mass, h0, _ = mm.initial_mesh(scene, 64)
    assert np.array_equal(res.h[0], h0)
    assert res.stop_time == 0.0 and res.t[-1] == 5.0
    # run to rest: stops at once, the last (only) output time is the stop time
    rest = lagrangian.solve(scene, 64, mu=mu, viscosity=viscosity)
    assert rest.stop_time == 0.0 and rest.t.tolist() == [0.0] and np.all(rest.u == 0.0)


@pytest.mark.parametrize("viscosity", ["explicit", "implicit"])
@pytest.mark.parametrize("name", ["pluss87", "pluss28"])
def test_chute_experiments_run_to_rest_in_the_run_out(name, viscosity):
    scene = sh.load_scene(name)
    res = lagrangian.solve(scene, 100, viscosity=viscosity)
    assert res.stop_time is not None and res.at_rest
    assert res.t[-1] == res.stop_time and np.all(np.diff(res.t) > 0.0)
    assert np.all(res.u[-1] == 0.0) and np.all(res.info["u_boundaries"] == 0.0)
    arc_end = scene.bed.s[2]
    assert arc_end < res.rear[-1] < res.front[-1] < scene.bed.end  # the whole deposit on the run-out
    # mass conserved to round-off at every output time
    np.testing.assert_allclose(res.mass, scene.release.volume, rtol=1e-13)
    assert np.all(res.h >= 0.0) and np.all(np.isfinite(res.h)) and np.all(np.diff(res.x, axis=1) > 0.0)
    # the rest is a true rest: a further step of Eq. (11) from the final state leaves every boundary at rest
    from lagrangian import _kernels as K
    terms = mm.build_terms(scene, mm.Options(viscosity=viscosity))
    xb = res.info["xi_boundaries"]
    _, mass, _, _ = mm.initial_mesh(scene, 100)
    zero = np.zeros(xb.size)
    a, r, cz = K.node_forces_np(xb, zero, res.h[-1], mass, np.ones(xb.size, np.int8), *terms.bed, *terms.force_args())
    for dtau in (res.info["dt_min"], res.info["dt_mean"]):
        assert np.all(K.kick_np(xb, zero, mass, a, r, dtau, terms.implicit) == 0.0)


def test_viscosity_modes_agree_on_the_runout():
    """Explicit and implicit viscosity solve the same equations: their runouts agree closely."""
    scene = sh.load_scene("pluss87")
    ex = lagrangian.solve(scene, 100, viscosity="explicit")
    im = lagrangian.solve(scene, 100, viscosity="implicit")
    assert abs(ex.front[-1] - im.front[-1]) < 0.01
    assert abs(ex.rear[-1] - im.rear[-1]) < 0.02
    assert im.info["steps"] < ex.info["steps"]  # no viscous step limit


def test_output_times_are_hit_exactly_and_the_result_is_complete():
    scene = sh.load_scene("cap_plane")
    times = [0.0, 0.1, 0.35, 1.0, 1.7]
    res = lagrangian.solve(scene, 40, t_end=1.7, output_times=times)
    assert res.t.tolist() == times
    assert res.solver == "lagrangian" and res.cells == 40 and res.stop_time is None
    assert res.x.shape == res.h.shape == res.u.shape == (5, 40)
    assert res.front.shape == res.rear.shape == res.mass.shape == (5,)
    xb, ub = res.info["xi_boundaries"], res.info["u_boundaries"]
    assert xb.shape == ub.shape == (41,)
    np.testing.assert_array_equal(res.x[-1], 0.5 * (xb[1:] + xb[:-1]))
    np.testing.assert_array_equal(res.u[-1], 0.5 * (ub[1:] + ub[:-1]))
    assert res.front[-1] == xb[-1] and res.rear[-1] == xb[0]
    for k in ("steps", "dt_min", "dt_max", "dt_mean", "mu", "viscosity", "cfl"):
        assert k in res.info
    assert res.info["dt_min"] <= res.info["dt_mean"] <= res.info["dt_max"]
    assert res.seconds > 0.0


def test_scene_t_end_is_used_when_none_is_given():
    scene = sh.load_scene("cap_plane").with_changes({"run": {"t_end": 0.8}})
    res = lagrangian.solve(scene, 20)
    assert res.t[-1] == pytest.approx(0.8, rel=1e-15) and res.stop_time is None


def test_run_to_rest_without_rest_ends_at_the_time_limit():
    """A pile that never stops (the cap keeps accelerating down the plane) ends at the safe bound."""
    scene = sh.load_scene("cap_plane")
    res = lagrangian.solve(scene, 8, mu=0.0)
    assert res.stop_time is None and not res.at_rest
    assert res.t[-1] == pytest.approx(mm.time_limit(scene))
    assert res.info["reason"].startswith("time limit")


def test_a_shock_without_viscosity_is_a_solver_error():
    """With mu = 0 the deposit forms a shock and boundaries cross: a SolverError naming t and xi."""
    scene = sh.load_scene("pluss87")
    with pytest.raises(sh.SolverError) as exc:
        lagrangian.solve(scene, 50, mu=0.0)
    e = exc.value
    assert "boundaries crossed" in e.reason
    assert e.t is not None and 0.0 < e.t < 20.0
    assert e.xi is not None and scene.bed.s[1] < e.xi < scene.bed.end


def test_step_limit_is_a_solver_error(monkeypatch):
    monkeypatch.setattr(mm, "step_limit", lambda cells: 10)
    monkeypatch.setattr(mm, "CHUNK_STEPS", 5)
    with pytest.raises(sh.SolverError) as exc:
        lagrangian.solve(sh.load_scene("pluss87"), 20)
    e = exc.value
    assert "step limit" in e.reason and e.t is not None
    # it says where: the centre of the smallest cell, on the bed near the release
    assert e.xi is not None and 0.0 <= e.xi < sh.load_scene("pluss87").bed.end and "smallest cell" in e.reason


@pytest.mark.parametrize("viscosity_form", ["paper", "dissipative"])
@pytest.mark.parametrize("what", ["u", "h"])
def test_a_non_finite_value_is_a_solver_error_never_nan_output(monkeypatch, what, viscosity_form):
    """A NaN slipped into the state (here by the initial mesh) ends the run with a SolverError naming t
    and xi; no Result with NaN comes out."""
    real = mm.initial_mesh

    def poisoned(scene, cells):
        xi, mass, h, u = real(scene, cells)
        if what == "u":
            u[5] = np.nan
        else:
            h[5] = np.nan
        return xi, mass, h, u

    monkeypatch.setattr(mm, "initial_mesh", poisoned)
    with pytest.raises(sh.SolverError) as exc:
        lagrangian.solve(sh.load_scene("pluss87"), 20, viscosity_form=viscosity_form)
    e = exc.value
    assert "non-finite" in e.reason and e.t == 0.0 and e.xi is not None and np.isfinite(e.xi)


def _back_to_the_top():
    """A cap on a bed that rises from its top at 15 deg (delta 10, isotropic, eps 0.3): it slides back to the
    top and, against the wall there, comes to rest."""
    return sh.scene_from_dict({
        "name": "back-to-the-top", "units": "dimensionless", "scales": {"eps": 0.3},
        "bed": {"type": "profile", "s": [0.0, 6.0], "zeta_deg": [-15.0, -15.0]},
        "material": {"bed_friction_deg": 10.0, "internal_friction_deg": 20.0},
        "release": {"shape": "cap", "rear": 1.0, "length": 1.0, "height": 1.0},
        "effects": {"curvature": False, "earth_pressure": "isotropic", "drag": 0.0}}, source="<test>")


@pytest.mark.parametrize("viscosity_form", ["paper", "dissipative"])
def test_the_wall_at_the_top_stops_a_pile_that_slides_back(viscosity_form):
    """F38 (session 12): with ``top="wall"`` the bed's top is a wall, as the Eulerian grid's. A pile that slides
    back to it stops there: its rear boundary reaches xi = 0 and stays at it (never above), the run comes to
    rest with u exactly 0, the mass is kept; the dissipative form's energy never rises. With ``top="open"``
    (the default) the rear runs on above the top and the pile never stops. Measured: at rest at t = 21.1 (paper) / 13.0
    (dissipative) at 32 cells, front 1.218 / 1.416; NT at 64 cells 13.2, front 1.335."""
    from savage_hutter import diagnostics
    scene = _back_to_the_top()
    res = lagrangian.solve(scene, 32, viscosity_form=viscosity_form, top="wall")
    assert res.info["top"] == "wall"
    assert res.stop_time is not None and np.all(res.u[-1] == 0.0)
    assert np.min(res.rear) == 0.0 and res.rear[-1] == 0.0 and res.info["u_boundaries"][0] == 0.0
    np.testing.assert_allclose(res.mass, scene.release.volume, rtol=1e-12)
    hl = diagnostics.health(res, scene)
    assert hl.beyond_top == 0.0 and hl.mass_error < 1e-12
    if viscosity_form == "dissipative":
        assert hl.ok, hl.concerns
    open_top = lagrangian.solve(scene, 32, viscosity_form=viscosity_form, t_end=8.0)
    assert open_top.info["top"] == "open" and np.min(open_top.rear) < -5.0 and open_top.stop_time is None


def test_the_wall_leaves_a_pile_pulled_away_from_the_top_alone():
    """A release against the top that gravity pulls away from it (pluss87: the rear starts at xi = 0) runs bit
    for bit as with the top open: the wall acts only on a rear that is at it and driven into it."""
    scene = sh.load_scene("pluss87")
    a = lagrangian.solve(scene, 40, top="wall")
    b = lagrangian.solve(scene, 40)
    assert a.info["steps"] == b.info["steps"] and a.stop_time == b.stop_time
    np.testing.assert_array_equal(np.asarray(a.h), np.asarray(b.h))
    np.testing.assert_array_equal(a.front, b.front)
    np.testing.assert_array_equal(a.rear, b.rear)


@pytest.mark.parametrize("bad", [dict(cells=1), dict(cells=2.5), dict(t_end=-1.0), dict(mu=-0.01),
                                 dict(cfl=2.0), dict(viscosity="none"), dict(pressure_form="eq11"), dict(top="closed"),
                                 dict(output_times=[0.0, 2.0, 1.0]),
                                 dict(t_end=1.0, output_times=[0.0, 2.0])])
def test_bad_arguments_are_refused(bad):
    args = dict(cells=10)
    args.update(bad)
    with pytest.raises(ValueError):
        lagrangian.solve(sh.load_scene("cap_plane"), **args)


def test_progress_bar(capsys):
    lagrangian.solve(sh.load_scene("cap_plane"), 10, t_end=0.5, progress=True)
    assert "lagrangian cap_plane" in capsys.readouterr().err


def test_effects_are_those_of_the_scene():
    scene = sh.load_scene("fig8")  # variable friction, Eq. (20)
    res = lagrangian.solve(scene, 40, t_end=1.0)
    assert any("variable basal friction" in d for d in res.info["effects"])
    drag = sh.load_scene("cap_plane").with_changes({"effects": {"drag": 0.01}})
    r0 = lagrangian.solve(sh.load_scene("cap_plane"), 40, t_end=3.0)
    r1 = lagrangian.solve(drag, 40, t_end=3.0)
    assert r1.front[-1] < r0.front[-1]  # drag slows the pile
    np.testing.assert_allclose(r1.mass, drag.release.volume, rtol=1e-14)


# ---------------------------------------------------------------------------------------------------
# longer studies
@pytest.mark.slow
def test_cap_ladder_to_1600_cells():
    cells = [100, 200, 400, 800, 1600]
    e = [_cap_errors(n, 4.0)["l1_avg"] for n in cells]
    assert _order(cells, e) >= 1.5, e


@pytest.mark.slow
@pytest.mark.parametrize("viscosity", ["explicit", "implicit"])
def test_pluss87_runout_settles(viscosity):
    """With mu = 0.02 the runout settles as the cells double (measured changes <= 0.010 L past 200 cells)."""
    scene = sh.load_scene("pluss87")
    runs = [lagrangian.solve(scene, n, viscosity=viscosity) for n in (200, 400, 800)]
    for key in ("front", "rear"):
        v = np.array([getattr(r, key)[-1] for r in runs])
        assert np.all(np.abs(np.diff(v)) < 0.012), (key, v)


@pytest.mark.slow
def test_dam_break_front_ladder_with_vanishing_viscosity():
    """With mu = 0 the uniform reservoir chatters between K_act and K_pass at round-off and some
    resolutions tangle (measured: 1200 and 3200 cells); a vanishing viscosity mu = 0.1 dxi keeps every
    resolution up to 3200 cells, and the front still converges to the exact one from behind."""
    scene = sh.load_scene("dambreak_plane")
    db = sh.DamBreak.from_scene(scene)
    cells = [200, 400, 800, 1600, 3200]
    err = np.array([lagrangian.solve(scene, n, t_end=4.0, output_times=[0.0, 4.0],
                                     mu=0.1 * scene.release.length / n).front[-1] - db.front(4.0) for n in cells])
    assert np.all(err < 0.0) and np.all(np.diff(np.abs(err)) < 0.0), err
    assert _order(cells, err) >= 0.22, err  # measured 0.26 (errors -0.223 ... -0.108)


# ---------------------------------------------------------------------------------------------------
# the dissipative form of the artificial viscosity (F2 of the stress findings)
def _box_isotropic():
    """pluss87 with a box release (a dam break on the chute) and K = 1: E - W cannot rise (energy.py)."""
    return sh.load_scene("pluss87").with_changes({"release": {"shape": "box"},
                                                   "effects": {"earth_pressure": "isotropic"}})


def _energy_rise(res, scene):
    from savage_hutter.energy import energy_budget
    c = energy_budget(res, scene).corrected
    return float(np.max(c - np.minimum.accumulate(c))), float(c[0] - np.min(c))


@pytest.mark.parametrize("form", ["dissipative", "dissipative_h2"])
@pytest.mark.parametrize("viscosity", ["explicit", "implicit"])
def test_dissipative_viscosity_never_raises_the_energy(viscosity, form):
    """K constant (isotropic): with the dissipative forms the corrected energy never rises, at two time
    steps (cfl 0.5 and 0.25; measured rise exactly 0 at both); the paper's form raises it (measured
    2.4e-3 of the released energy at 64 cells, explicit)."""
    scene = _box_isotropic()
    for cfl in (0.5, 0.25):
        res = lagrangian.solve(scene, 64, viscosity=viscosity, viscosity_form=form, cfl=cfl)
        rise, released = _energy_rise(res, scene)
        assert released > 0.1
        assert rise <= 1e-12 * released, (cfl, rise / released)
        assert res.stop_time is not None
        np.testing.assert_allclose(res.mass, scene.release.volume, rtol=1e-13)
    paper = lagrangian.solve(scene, 64, viscosity=viscosity)
    rise, released = _energy_rise(paper, scene)
    assert rise > 1e-4 * released  # F2: the paper's term is not dissipative at the margins


@pytest.mark.parametrize("form", ["dissipative", "dissipative_h2"])
def test_dissipative_viscosity_cap_converges_with_vanishing_viscosity(form):
    """The dissipative terms (1/h)(mu h u_xi)_xi and (1/h)(mu h^2 u_xi)_xi do not vanish on the cap (u
    linear, h not uniform): at fixed mu they converge to their own viscous solutions (measured L1 0.044
    ... 0.039 and 0.0359 ... 0.0359 at mu = 0.02), and with mu = 0.1 dxi to the exact cap at first order
    (measured 0.98 and 0.99); the front too (h2 form: -4.1e-3 ... -5.4e-4)."""
    scene = sh.load_scene("cap_plane")
    runs = [_cap_errors(n, 2.0, mu=0.1 * scene.release.length / n, viscosity_form=form) for n in CAP_CELLS]
    e = [c["l1_avg"] for c in runs]
    assert np.all(np.diff(e) < 0.0) and _order(CAP_CELLS, e) >= 0.9, e
    if form == "dissipative_h2":
        f = [c["front"] for c in runs]
        assert _order(CAP_CELLS, f) >= 0.9, f


@pytest.mark.parametrize("form", ["dissipative", "dissipative_h2"])
@pytest.mark.parametrize("viscosity", ["explicit", "implicit"])
def test_dissipative_viscosity_pluss87_runs_to_rest(viscosity, form):
    scene = sh.load_scene("pluss87")
    res = lagrangian.solve(scene, 100, viscosity=viscosity, viscosity_form=form)
    assert res.at_rest and np.all(res.u[-1] == 0.0)
    assert scene.bed.s[2] < res.rear[-1] < res.front[-1] < scene.bed.end
    np.testing.assert_allclose(res.mass, scene.release.volume, rtol=1e-13)
    assert res.info["viscosity_form"] == form


def test_rest_after_the_end_game_drops_the_viscosity():
    """F5, F24: drag with thin margins (pluss87, c = 0.01, a profile release with thin ends, K = 1). The
    rear margin creeps with a velocity that drag and viscosity bring down only asymptotically, on a state
    that static friction does not hold at u = 0. It used to end at a fixed point of the scheme (measured
    at 32 cells: t = 94.8, residual |u| = 2.2e-13). With K = 1 the end game now drops the artificial
    viscosity after ENDGAME_DROP failed static tests of the creep over ENDGAME_DROP_TIME; the margin
    slides on to a static balance and the run rests by the update (measured: viscosity dropped at
    t = 83.33, rest at 83.70, the rear within 6e-8 of the fixed point's, the front the same). The final
    state is held at every boundary; continued with a t_end, the outputs after the stop time hold the
    rest state."""
    L = 0.30
    scene = sh.load_scene("pluss87").with_changes(
        {"effects": {"drag": 0.01, "earth_pressure": "isotropic"},
         "release": {"shape": "profile", "rear": None, "s": [0.0, 0.2 * L, 0.5 * L, 0.8 * L, L],
                     "h": [0.0, 0.0075, 0.15, 0.0075, 0.0]}})
    res = lagrangian.solve(scene, 32)
    assert res.at_rest and "dropped the artificial viscosity" in res.info["reason"], res.info["reason"]
    assert 0.0 < res.info["inviscid_from"] < res.stop_time
    assert res.info["rest_residual_u"] == 0.0 and res.info["rest_creep_u"] == 0.0  # a rest by the update
    assert np.all(res.u[-1] == 0.0) and res.t[-1] == res.stop_time < mm.time_limit(scene)
    # a static balance: |a| <= R at every boundary with u = 0 (viscosity and drag vanish there)
    terms = mm.build_terms(scene, mm.Options())
    mass = mm.initial_mesh(scene, 32)[1]
    xi = res.info["edges"][-1]
    a, r, _ = K.node_forces_np(xi, np.zeros_like(xi), res.h[-1], mass, np.full(xi.size, K.FLOWED, np.int8),
                               *terms.bed, *terms.force_args())
    assert np.all(np.abs(a) <= r)
    more = lagrangian.solve(scene, 32, t_end=2.0 * res.stop_time,
                            output_times=[res.stop_time * 0.5, res.stop_time * 1.5, 2.0 * res.stop_time])
    # other output times shorten other steps: the same rest, reached at a slightly different time
    assert more.at_rest and abs(more.stop_time - res.stop_time) < 0.05 * res.stop_time
    np.testing.assert_array_equal(more.x[1], more.x[2])
    assert np.all(more.u[1:] == 0.0)


def _longest_alternation(h, rel=1e-2):
    """Longest run of consecutive cells whose second difference of h (counted where it exceeds ``rel``
    of the peak) alternates in sign: a grid-scale oscillation."""
    dd = h[2:] - 2.0 * h[1:-1] + h[:-2]
    sig = np.where(np.abs(dd) > rel * h.max(), np.sign(dd), 0.0)
    longest = run = 0
    for a, b in zip(sig[:-1], sig[1:]):
        run = run + 1 if (a != 0.0 and b == -a) else 0
        longest = max(longest, run + 1 if run else 0)
    return longest


@pytest.mark.parametrize("form", ["paper", "dissipative"])
@pytest.mark.parametrize("isotropic", [False, True])
def test_no_ripple_behind_the_run_out_shock(isotropic, form):
    """F4: lambda kappa sampled at the boundaries gave a boundary crossing the start of the arc the whole
    centrifugal friction at once, and h rippled behind the run-out shock (longest alternation of the
    second difference at 32 / 64 / 128 cells, paper form: 6 / 5 / 5, isotropic 9 / 10 / 12). Averaged
    over the dual cells: measured 3 / 2 / 2 for both; at most 4 (the stress suite's bound)."""
    scene = sh.load_scene("pluss87")
    if isotropic:
        scene = scene.with_changes({"effects": {"earth_pressure": "isotropic"}})
    for cells in (32, 64):
        res = lagrangian.solve(scene, cells, viscosity_form=form)
        worst = max(_longest_alternation(res.h[k]) for k in range(len(res.t)))
        assert worst <= 4, (cells, worst)


@pytest.mark.slow
def test_dissipative_pluss87_runout_settles_and_differs_from_the_paper_form_by_o_mu():
    """Implicit, 400 / 800 / 1600 cells: the dissipative runout settles as the cells double; its distance
    from the paper form's runout does not vanish with N (an O(mu) change of the model; measured: front
    -64.5 / -61.4 / -59.4 mm, rear +76.4 / +75.8 / +75.7 mm, with L = 0.3 m)."""
    scene = sh.load_scene("pluss87")
    cells = (400, 800, 1600)
    d = [lagrangian.solve(scene, n, viscosity="implicit", viscosity_form="dissipative") for n in cells]
    p = [lagrangian.solve(scene, n, viscosity="implicit") for n in cells]
    for key in ("front", "rear"):
        v = np.array([getattr(r, key)[-1] for r in d])
        assert np.all(np.abs(np.diff(v)) < 0.012), (key, v)
    assert all(r.at_rest for r in d)
    gap_front = np.array([a.front[-1] - b.front[-1] for a, b in zip(d, p)])
    gap_rear = np.array([a.rear[-1] - b.rear[-1] for a, b in zip(d, p)])
    assert np.all(gap_front < -0.1) and np.all(gap_rear > 0.1), (gap_front, gap_rear)
