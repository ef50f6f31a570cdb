"""The harness's measures, analysis, report and figures on synthetic runs (no solver is called here).

The synthetic results below are test fixtures with known answers (a uniform deposit, a front moving as
t^2, ...); the shipped harness only ever reports what the solvers return.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import savage_hutter as sh
from comparisons import ladder, report, runout
from comparisons.mass_audit import Audit


def _result(scene, t, front, rear, n=40, solver="lagrangian", stop_time=None):
    """A Result whose h is a parabola between rear and front (volume conserved) at each time."""
    t = np.asarray(t, dtype=float)
    front = np.asarray(front, dtype=float)
    rear = np.asarray(rear, dtype=float)
    vol = scene.release.volume
    xs, hs, us = [], [], []
    for f, r in zip(front, rear):
        e = np.linspace(r, f, n + 1)
        xc = 0.5 * (e[1:] + e[:-1])
        g = 0.5 * (f - r)
        eta = (xc - 0.5 * (f + r)) / g
        hs.append(3.0 * vol / (4.0 * g) * (1.0 - eta ** 2))
        xs.append(xc)
        us.append(np.zeros(n))
    return sh.Result(t=t, x=np.array(xs), h=np.array(hs), u=np.array(us), front=front, rear=rear,
                     mass=np.full(t.size, vol), seconds=0.5, solver=solver, cells=n, stop_time=stop_time)


def _run(solver, cells, front, rear, seconds, options=None, status="at rest", error=None, result=None,
         role="ladder"):
    opts = tuple(sorted((options or ({"mu": 0.02} if solver == "lagrangian" else {"scheme": "nt"})).items()))
    task = runout.Task(role, solver, cells, opts, keep=result is not None)
    return runout.Run(task, status, seconds, front, rear, 9.0 if status == "at rest" else None, 1.5, error,
                      result)


def test_peak_front_speed_of_a_uniformly_accelerating_front():
    t = np.linspace(0.0, 2.0, 21)
    # front = t^2: the largest difference quotient is over the last interval, t = 1.9 .. 2.0
    assert runout.peak_front_speed(t, t * t) == pytest.approx(3.9)
    assert runout.peak_front_speed([0.0], [1.0]) is None


def test_deposit_distribution_of_a_uniform_deposit_in_50_mm_bins():
    scene = sh.load_scene("pluss87")
    w = 0.05 / scene.scales.length
    o = runout.runout_zone_start(scene.bed)
    assert o == pytest.approx(scene.bed.s[2])
    rear, front = o + 0.5 * w, o + 2.5 * w
    x = np.linspace(rear, front, 201)
    res = sh.Result(t=np.array([0.0, 1.0]), x=np.array([x, x]), h=np.ones((2, x.size)), u=np.zeros((2, x.size)),
                    front=np.array([front, front]), rear=np.array([rear, rear]), mass=np.ones(2), seconds=0.0)
    d = runout.deposit_distribution(scene, res)
    fr = [b["fraction"] for b in d["bins"]]
    assert fr == pytest.approx([0.25, 0.5, 0.25], abs=1e-12)
    assert d["bins"][0]["from"] == pytest.approx(0.0, abs=1e-12)
    assert d["si"]["bins_mm"] == [[0.0, 50.0], [50.0, 100.0], [100.0, 150.0]]
    assert d["upstream_of_runout_zone"] == 0.0
    # a deposit reaching back onto the curve: the bins ahead of the zone are counted upstream
    res.rear[-1] = o - 1.5 * w
    res.x[-1] = np.linspace(o - 1.5 * w, front, 201)
    d = runout.deposit_distribution(scene, res)
    assert d["bins"][0]["from"] == pytest.approx(-2 * w)
    assert d["upstream_of_runout_zone"] == pytest.approx(1.5 / 4.0)
    assert sum(b["fraction"] for b in d["bins"]) == pytest.approx(1.0)


def test_run_summary_converts_to_si():
    scene = sh.load_scene("pluss87")
    r = _run("lagrangian", 100, 11.0, 7.0, 1.2)
    s = runout.run_summary(scene, r)
    L, T = scene.scales.length, scene.scales.time_scale
    assert s["length"] == pytest.approx(4.0)
    assert s["si"]["front_m"] == pytest.approx(11.0 * L)
    assert s["si"]["length_m"] == pytest.approx(4.0 * L)
    assert s["si"]["stop_time_s"] == pytest.approx(9.0 * T)
    assert s["si"]["peak_front_speed_m_per_s"] == pytest.approx(1.5 * math.sqrt(9.81 * L))
    assert s["front_beyond_runout_zone_start"] == pytest.approx(11.0 - scene.bed.s[2])
    assert s["warnings"] == []
    far = _run("lagrangian", 16, 42.0, 7.0, 1.0)
    assert "beyond the end of the bed" in runout.run_summary(scene, far)["warnings"][0]
    # a dimensionless scene has no SI values
    assert runout.run_summary(sh.load_scene("fig7"), r)["si"] is None


def test_paper_observations_on_known_trajectories():
    scene = sh.load_scene("pluss87")
    t = np.linspace(0.0, 10.0, 101)
    front = 1.0 + 0.1 * t * t
    rear = np.where(t < 3.0, 0.0, 0.2 * (t - 3.0) ** 2)
    rear = np.minimum(rear, front - 1.0)
    res = _result(scene, t, front, rear, stop_time=10.0)
    obs = runout.paper_observations(scene, res)
    # the rear has moved 0.05 L once 0.2 (t - 3)^2 >= 0.05: t = 3.5
    assert obs["rear_nearly_at_rest"]["t"] == pytest.approx(3.5)
    assert obs["rear_nearly_at_rest"]["s"] == pytest.approx(3.5 * scene.scales.time_scale)
    L = front - rear
    k = int(np.argmax(L))
    assert obs["length_maximum"]["t"] == pytest.approx(t[k])
    assert L[k] > L[-1] and obs["length_maximum"]["passes_maximum"] is True
    assert obs["motion_duration"]["s"] == pytest.approx(10.0 * scene.scales.time_scale)
    assert obs["motion_duration"]["paper_s"] == 1.4
    assert obs["motion_duration"]["t_front_stops"] == pytest.approx(10.0)  # the front moves to the end


def test_crosscheck_agrees_within_the_error_bound_and_disagrees_outside():
    scene = sh.load_scene("pluss87")
    cells = ladder.doubling(25, 4)
    a = ladder.analyse([10.0 + 1.0 / n for n in cells])  # converged 10, error bar 1.25/200
    b = ladder.analyse([10.004 - 1.0 / n for n in cells])  # converged 10.004, error bar 1.25/200
    c = runout.crosscheck(scene, a, b)
    assert c["verdict"] == "agree"
    assert c["difference"] == pytest.approx(-0.004)
    assert c["bound"] == pytest.approx(2.5 / 200)
    assert c["bound_parts"] == {"discretization": pytest.approx(2.5 / 200), "threshold": 0}
    assert c["si"]["difference_mm"] == pytest.approx(-0.004 * 300.0)
    far = ladder.analyse([10.2 - 1.0 / n for n in cells])
    assert runout.crosscheck(scene, a, far)["verdict"] == "disagree"
    assert runout.crosscheck(scene, a, ladder.analyse([None] * 4))["verdict"] == "undetermined"
    assert c["caveats"] == []
    osc = ladder.analyse([10.0, 10.2, 10.1, 10.15])
    runs = [_run("eulerian", 200, 10.15, 7.0, 1.0, status="not at rest")]
    runs[0].t_final = 100.0
    cav = runout.crosscheck(scene, a, osc, runs_e=runs)["caveats"]
    assert len(cav) == 2 and "show no order" in cav[0] and "200-cell run was not at rest" in cav[1]
    assert "two rungs only" in runout.crosscheck(scene, a, ladder.analyse([10.0, 10.1]))["caveats"][0]


def test_work_precision_uses_each_solver_s_own_estimate():
    scene = sh.load_scene("pluss87")
    cells = ladder.doubling(25, 4)
    ladders = {"lagrangian": [_run("lagrangian", n, 10.0 + 10.0 / n, 7.0, 1e-4 * n * n) for n in cells],
               "eulerian": [_run("eulerian", n, 9.0 + 10.0 / n, 7.0, 1e-3 * n * n) for n in cells]}
    analyses = {s: ladder.analyse([r.front for r in ladders[s]]) for s in ladders}
    wp = runout.work_precision(scene, ladders, analyses)
    travel = 10.0 - scene.release.front
    pts = wp["lagrangian"]["points"]
    assert [p["cells"] for p in pts] == cells
    assert pts[-1]["error"] == pytest.approx(10.0 / 200 / travel)
    need = wp["lagrangian"]["seconds_to"]["0.01"]
    # error = 10/(n travel) = 0.01 at n = 1000/travel; seconds = 1e-4 n^2 along the power law
    assert need["how"] == "interpolated"
    assert need["seconds"] == pytest.approx(1e-4 * (1000.0 / travel) ** 2, rel=1e-9)
    assert set(wp["eulerian"]["seconds_to"]) == {"0.01", "0.001"}


def test_viscosity_rows_measure_from_the_converged_eulerian_runout():
    scene = sh.load_scene("pluss87")
    ref = ladder.analyse([9.0 + 1.0 / n for n in ladder.doubling(25, 4)])
    fail = _run("lagrangian", 100, None, None, 3.0, {"mu": 0.0}, status="failed",
                error={"reason": "boundaries crossed", "t": 4.0, "xi": 6.0, "message": "x"}, role="viscosity")
    ok = _run("lagrangian", 100, 9.1, 7.0, 3.0, {"mu": 0.01}, role="viscosity")
    rows = runout.viscosity_rows(scene, [fail, ok], ref)
    assert rows[0]["status"] == "failed" and rows[0]["distance_from_eulerian"] is None
    assert rows[0]["si"]["failed_at_s"] == pytest.approx(4.0 * scene.scales.time_scale)
    assert rows[0]["si"]["failed_at_m"] == pytest.approx(6.0 * 0.3)
    assert rows[1]["distance_from_eulerian"] == pytest.approx(9.1 - ref.converged)
    assert rows[1]["si"]["distance_from_eulerian_mm"] == pytest.approx((9.1 - ref.converged) * 300.0)


def _assembled(scene_name="pluss87"):
    scene = sh.load_scene(scene_name)
    plan = runout.PLANS["quick"]
    assert [v[0] for v in plan.variants] == ["eulerian"] * 4 + ["lagrangian"] * 2
    t = np.linspace(0.0, 9.0, 46)
    s = np.clip(t / 9.0, 0, 1)
    ladders = {}
    for solver, f_end in (("lagrangian", 11.4), ("eulerian", 11.1)):
        runs = []
        for n in plan.cells(solver):
            fe = f_end + 2.0 / n
            res = _result(scene, t, 1.0 + (fe - 1.0) * s * (2 - s), 0.0 + (7.2 - 0.0) * s ** 2, solver=solver,
                          stop_time=9.0) if n == plan.cells(solver)[-1] else None
            runs.append(_run(solver, n, fe, 7.2, 1e-3 * n * n, plan.options(solver), result=res))
        ladders[solver] = runs
    visc = []
    for mu in runout.VISCOSITIES:
        for n in plan.viscosity_cells:
            if mu == 0.0:
                visc.append(_run("lagrangian", n, None, None, 2.0, {"mu": mu}, status="failed", role="viscosity",
                                 error={"reason": "boundaries crossed", "t": 5.0, "xi": 7.5, "message": ""}))
            else:
                res = _result(scene, t, 1.0 + 10.0 * s, 7.0 * s, stop_time=9.0)
                visc.append(_run("lagrangian", n, 11.0 + mu, 7.0, 0.5, {"mu": mu}, result=res, role="viscosity"))
    fin = ladders["lagrangian"][-1].task
    edges = np.linspace(0.0, 12.0, 13)
    audit = Audit("lagrangian", t, np.full(t.size, 0.01), edges, np.zeros((t.size, 12)), np.zeros((t.size, 12)),
                  1e-15, 100, 1.0)
    base = ladders["eulerian"][-2]
    variant = _run("eulerian", base.task.cells, base.front + 0.1, base.rear - 0.05, 1.0,
                   {**plan.options("eulerian"), "beta_gradient": "none"}, role="variant")
    rep, material = runout.assemble(scene, plan, 2, ladders, visc, {("lagrangian", fin.cells): [audit]},
                                    {("eulerian", ladders["eulerian"][-1].task.cells): "the run failed: x"},
                                    [variant])
    rep["timing"] = {"total_seconds": 1.0, "runs_and_audits_seconds": 0.5}
    return rep, material


def test_assembled_report_has_the_issue_s_keys_and_is_strict_json(tmp_path):
    rep, _ = _assembled()
    data = json.loads(report.to_json(rep))
    for key in ("scene", "units", "effects", "solvers", "convergence", "viscosity", "crosscheck", "mass_audit",
                "work_precision"):
        assert key in data
    for s in ("lagrangian", "eulerian"):
        for k in ("front", "rear", "length", "stop_time", "cells", "seconds", "status"):
            assert k in data["solvers"][s]
        assert all({"cells", "front", "rear", "seconds"} <= set(r) for r in data["convergence"][s])
    assert {r["mu"] for r in data["viscosity"]} == set(runout.VISCOSITIES)
    assert all({"mu", "front", "rear", "status"} <= set(r) for r in data["viscosity"])
    assert data["crosscheck"]["verdict"] in ("agree", "disagree")
    assert data["mass_audit"]["lagrangian"][0]["max_l1"] == pytest.approx(0.01)
    assert "error" in data["mass_audit"]["eulerian"][0]
    assert [e["name"] for e in data["effects"]] == [e.name for e in sh.build_effects(sh.load_scene("pluss87"))]
    assert data["paper"]["lagrangian"]["motion_duration"]["paper_s"] == 1.4
    v = data["variants"][0]
    assert v["changed"] == {"beta_gradient": "none"}
    assert v["front_change"] == pytest.approx(0.1) and v["rear_change"] == pytest.approx(-0.05)
    assert v["si"]["front_change_mm"] == pytest.approx(30.0)
    text = report.render(rep)
    assert "Cross-check verdict" in text and "Total time: 1.0 s" in text
    assert "beta_gradient = none" in text
    # the verdict says that the Lagrangian ladder's viscosity is held fixed (it does not vanish under refinement)
    assert "keeps its artificial viscosity fixed (mu = 0.02)" in text
    assert "boundaries crossed at t = " in text


def test_report_of_a_dimensionless_scene_renders():
    rep, _ = _assembled("fig7")
    assert rep["paper"] is None and rep["units"]["si"] is None
    text = report.render(rep)
    assert "dimensionless scene" in text
    json.loads(report.to_json(rep))


def test_clean_makes_strict_json():
    out = report.clean({"a": np.float64("nan"), "b": [np.int64(3), np.inf], "c": np.array([1.0, 2.0]),
                        1: np.bool_(True)})
    assert out == {"a": None, "b": [3, None], "c": [1.0, 2.0], "1": True}
    json.dumps(out, allow_nan=False)


def test_figures_are_drawn(tmp_path):
    from comparisons import figures

    rep, material = _assembled()
    files = figures.draw_all(rep, material, tmp_path)
    expected = {"trajectories.png", "profiles_on_bed.png", "kymograph_eulerian.png", "deposit.png",
                "convergence.png", "work_precision.png", "viscosity.png", "mass_audit.png"}
    assert set(files) == expected
    for f in expected:
        assert (tmp_path / f).stat().st_size > 10_000


@pytest.mark.parametrize("argv, needle", [
    (["no_such_scene"], "no such file or bundled scene"),
    (["--jobs", "0"], "--jobs"),
    (["--frobnicate"], "unrecognized arguments"),
    (["pluss87", "extra"], "unrecognized arguments"),
])
def test_bad_input_is_one_line_exit_2_and_nothing_written(tmp_path, capsys, monkeypatch, argv, needle):
    monkeypatch.chdir(tmp_path)
    out = tmp_path / "out"
    assert runout.main(argv + ["--out", str(out)]) == 2
    err = capsys.readouterr()
    assert err.out == ""
    assert len(err.err.strip().splitlines()) == 1 and needle in err.err
    assert list(tmp_path.iterdir()) == []


def test_bad_scene_file_and_out_on_a_file(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text('units = "si"\n[scales]\nlength = -1\n')
    assert runout.main([str(bad), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "scales.length" in err
    f = tmp_path / "file"
    f.write_text("x")
    assert runout.main(["pluss87", "--out", str(f)]) == 2
    assert "not a directory" in capsys.readouterr().err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.toml", "file"]


def test_audit_horizon():
    scene = sh.load_scene("pluss87")
    a = _run("lagrangian", 25, 11.0, 7.0, 0.1)  # stop time 9
    b = _run("eulerian", 25, 11.0, 7.0, 0.1, status="not at rest")
    b.t_final = 100.0
    assert runout.audit_horizon(scene, [a]) == pytest.approx(13.5)
    assert runout.audit_horizon(scene, [a, b]) == pytest.approx(150.0)
    failed = _run("lagrangian", 25, None, None, 0.1, status="failed")
    assert runout.audit_horizon(scene, [failed]) == 20.0
    with_end = scene.with_changes({"run": {"t_end": 1.0}})
    assert runout.audit_horizon(with_end, [a]) == pytest.approx(1.0 / scene.scales.time_scale)


def test_move_into_place(tmp_path):
    tmp = tmp_path / ".out.tmp"
    tmp.mkdir()
    (tmp / "a.png").write_text("new")
    out = tmp_path / "out"
    out.mkdir()
    (out / "a.png").write_text("old")
    (out / "keep.txt").write_text("keep")
    runout._move_into_place(tmp, out)
    assert (out / "a.png").read_text() == "new" and (out / "keep.txt").exists() and not tmp.exists()
    tmp.mkdir()
    (tmp / "b.png").write_text("b")
    runout._move_into_place(tmp, tmp_path / "fresh")
    assert (tmp_path / "fresh" / "b.png").exists() and not tmp.exists()


def test_wall_limit_stops_a_long_run_and_disarms():
    """The harness's wall-clock limit raises RunTimeout in the running code, and is gone afterwards."""
    import signal
    import time

    import comparisons.runout as runout

    alarm = runout._arm_wall_limit(0.2)
    t0 = time.perf_counter()
    try:
        with pytest.raises(runout.RunTimeout):
            while time.perf_counter() - t0 < 5.0:
                pass
    finally:
        runout._disarm_wall_limit(alarm)
    assert time.perf_counter() - t0 < 2.0
    assert signal.getitimer(signal.ITIMER_REAL) == (0.0, 0.0)
    assert runout._arm_wall_limit(None) is None


@pytest.mark.parametrize("n", [10, 40, 160])
def test_deposit_quantiles_of_a_parabolic_deposit_converge_to_the_exact_ones(n):
    """Parabola h ~ 1 - eta^2 on [2, 6]: the volume behind eta is (eta - eta^3/3 + 2/3) / (4/3), so the
    median is the centre and the 1 % / 99 % points solve a cubic. The piecewise-linear reading of the
    cell values is second order: the error must fall by ~4 per doubling (asserted: below 2/n^2)."""
    from scipy.optimize import brentq

    scene = sh.load_scene("cap_plane")
    res = _result(scene, [0.0], [6.0], [2.0], n=n)
    q = runout.deposit_quantiles(res)
    assert set(q) == {"rear_1pct", "median", "front_99pct"}
    for name, f in runout.QUANTILES:
        eta = brentq(lambda e: (e - e ** 3 / 3.0 + 2.0 / 3.0) * 0.75 - f, -1.0, 1.0)
        exact = 4.0 + 2.0 * eta
        assert abs(q[name] - exact) < 2.0 / n ** 2, (name, q[name], exact)
    assert q["median"] == pytest.approx(4.0, abs=1e-12)
    assert q["rear_1pct"] < q["median"] < q["front_99pct"]


def test_deposit_quantiles_ignore_a_thin_tail_that_moves_the_margin():
    """A tail of 1e-4 of the peak over 2 L behind the pile moves the rear margin by 2 L and the 1 %
    quantile by less than 0.02 L: the quantity the cross-check compares is robust to margin definitions."""
    scene = sh.load_scene("cap_plane")
    res = _result(scene, [0.0], [6.0], [2.0], n=80)
    x = np.concatenate([np.linspace(0.05, 1.95, 20), res.x[0]])
    h = np.concatenate([np.full(20, 1e-4 * res.h[0].max()), res.h[0]])
    tailed = sh.Result(t=res.t, x=x[None], h=h[None], u=np.zeros((1, x.size)), front=res.front,
                       rear=np.array([0.0]), mass=res.mass, seconds=0.5, solver="lagrangian", cells=100)
    a, b = runout.deposit_quantiles(res), runout.deposit_quantiles(tailed)
    assert abs(b["rear_1pct"] - a["rear_1pct"]) < 0.02
    assert abs(b["median"] - a["median"]) < 0.01


def test_truncation_at_rest_keeps_the_first_output_at_rest():
    """Outputs every 0.1 and a stop at 9.313: the state at 9.4 is the deposit; the one at 9.3 still moves."""
    scene = sh.load_scene("pluss87")
    t = np.round(np.arange(0.0, 10.05, 0.1), 10)
    res = _result(scene, t, np.linspace(11.0, 11.4, t.size), np.linspace(7.0, 7.5, t.size), stop_time=9.313)
    cut = runout._truncate_at_rest(res)
    assert cut.t[-1] == pytest.approx(9.4) and cut.t[-2] == pytest.approx(9.3)
    assert cut.front[-1] == res.front[np.argmin(np.abs(t - 9.4))]
    exact = runout._truncate_at_rest(_result(scene, t, np.full(t.size, 11.0), np.full(t.size, 7.0), stop_time=9.4))
    assert exact.t[-1] == pytest.approx(9.5)  # an output at the stop time and the one after it (the same state)


def test_execute_measures_the_health_and_its_concerns_become_warnings():
    scene = sh.load_scene("pluss87")
    task = runout.Task("ladder", "eulerian", 16, (("scheme", "kt"),), keep=False)
    run = runout.execute(scene.raw, scene.source, task)
    assert run.status == "at rest"
    h = run.health
    assert h["finite"] and h["at_rest"] and h["ok"] and h["concerns"] == []
    assert h["mass_error"] < 1e-11 and h["equilibrium_excess"] <= 0.0
    assert runout.run_warnings(scene, run) == []
    sick = runout.Run(task, run.status, run.seconds, run.front, run.rear, run.stop_time, run.peak_front_speed,
                      health={**h, "ok": False, "concerns": ["grid-scale oscillation: made up"]})
    assert runout.run_warnings(scene, sick) == ["grid-scale oscillation: made up"]
    assert runout.run_summary(scene, sick)["health"]["concerns"] == ["grid-scale oscillation: made up"]
    rep, _ = _assembled()
    rep["solvers"]["lagrangian"]["health"] = runout.run_summary(scene, sick)["health"]
    rep["solvers"]["eulerian"]["health"] = h
    text = report.render(rep)
    assert "Health of the finest runs" in text and "grid-scale oscillation: made up" in text
    json.loads(report.to_json(rep))


def test_vanishing_viscosity_ladder_runs_mu_over_cells_and_is_cross_checked():
    """The extra Lagrangian ladder with mu = C / cells (the inviscid equations' consistent approximation) gets
    its own cross-check against the Eulerian ladder, rendered beside the main one."""
    assert runout.rung_options((("mu_times_cells", 2.0), ("shock_viscosity", 0.5)), 400) == (
        ("mu", 2.0 / 400), ("shock_viscosity", 0.5))
    assert runout.rung_options((("mu", 0.02),), 400) == (("mu", 0.02),)
    plan = runout.PLANS["default"]
    groups, tasks = runout._tasks(plan)
    van = groups["extra"][runout.VANISHING]
    assert [t.cells for t in van] == [25, 50, 100, 200, 400, 800]
    assert all(dict(t.options)["mu"] == pytest.approx(1.0 / t.cells) and dict(t.options)["shock_viscosity"] == 0.5
               and "mu_times_cells" not in dict(t.options) for t in van)
    scene = sh.load_scene("pluss87")
    qplan = runout.PLANS["quick"]
    rep, _ = _assembled()
    ladders = {s: [_run(s, n, 11.1 + 2.0 / n, 7.2, 0.01, qplan.options(s)) for n in qplan.cells(s)]
               for s in ("lagrangian", "eulerian")}
    van_runs = [_run("lagrangian", n, 11.1 + 1.0 / n ** 2, 7.2, 0.01, dict(runout.rung_options(runout.VANISHING_OPTIONS, n)),
                     role="extra") for n in qplan.cells("lagrangian")]
    rep, _ = runout.assemble(scene, qplan, 2, ladders, [], {}, {}, [], {runout.VANISHING: van_runs})
    ex = rep["extra_ladders"][runout.VANISHING]
    assert ex["options"]["mu_times_cells"] == 1.0
    assert ex["crosscheck"]["verdict"] in ("agree", "disagree") and "quantiles" in ex["crosscheck"]
    assert "crosscheck" not in rep["extra_ladders"].get("lagrangian_implicit", {})
    rep["timing"] = {"total_seconds": 1.0, "runs_and_audits_seconds": 0.5}
    text = report.render(rep)
    assert "with the Lagrangian viscosity vanishing under refinement" in text
    json.loads(report.to_json(rep))


def test_threshold_margins_of_a_linear_wedge_are_exact():
    x = (np.arange(40) + 0.5) * 0.25  # cell centres, dx = 0.25
    h = np.maximum(0.0, 1.0 - np.abs(x - 5.0) / 2.0)  # a tent: h = level at 5 -/+ 2 (1 - level)
    for level in (0.1, 0.5, 0.9):
        rear, front = runout.threshold_margins(x, h, level)
        assert rear == pytest.approx(5.0 - 2.0 * (1.0 - level), abs=1e-12)
        assert front == pytest.approx(5.0 + 2.0 * (1.0 - level), abs=1e-12)
    # below the first wet cell's value the crossing is interpolated towards the dry neighbour's 0 (as the solver)
    assert runout.threshold_margins(x, h, 0.01)[0] == pytest.approx(2.875 + 0.25 * 0.01 / 0.0625, abs=1e-12)
    assert runout.threshold_margins(x, h, 2.0) is None


def test_threshold_levels_of_an_eulerian_run_and_their_sensitivity():
    """The harness reads each Eulerian run's final margins at h_front / 10 and 10 h_front with the solver's
    own rule (at h_front it gives the solver's front and rear); the Lagrangian has no threshold."""
    scene = sh.load_scene("pluss87")
    run = runout.execute(scene.raw, scene.source, runout.Task("ladder", "eulerian", 16, (("scheme", "nt"),), keep=True))
    m = run.margin_levels
    assert m["h_front"] == 1e-4 and m["factor"] == 10.0
    res = run.result
    assert runout.threshold_margins(res.x[-1], res.h[-1], m["h_front"]) == (
        pytest.approx(run.rear, abs=1e-12), pytest.approx(run.front, abs=1e-12))
    (rb, fb), (ra, fa) = m["below"], m["above"]
    assert rb <= run.rear <= ra and fa <= run.front <= fb
    t = runout.threshold_sensitivity([run], "front")
    assert t["shift_below"] == pytest.approx(fb - run.front) and t["shift_above"] == pytest.approx(fa - run.front)
    assert t["sensitivity"] == pytest.approx(max(fb - run.front, run.front - fa)) and t["cells"] == 16
    assert runout.threshold_sensitivity([run], "rear")["sensitivity"] == pytest.approx(max(run.rear - rb, ra - run.rear))
    lag = _run("lagrangian", 16, 11.0, 7.0, 1.0)
    assert lag.margin_levels is None and runout.threshold_sensitivity([lag], "front") is None


def test_the_margin_threshold_joins_the_bound_of_the_margins_only():
    scene = sh.load_scene("pluss87")
    cells = ladder.doubling(25, 4)
    a = ladder.analyse([10.0 + 1.0 / n for n in cells])  # converged 10, error bar 1.25/200
    b = ladder.analyse([10.02 - 1.0 / n for n in cells])  # converged 10.02, error bar 1.25/200
    runs_e = [_run("eulerian", n, 10.02 - 1.0 / n, 7.0, 1.0) for n in cells]
    assert runout.crosscheck(scene, a, b, runs_e=runs_e)["verdict"] == "disagree"  # no margin: no threshold
    runs_e[-1].margin_levels = {"h_front": 1e-4, "factor": 10.0, "below": (6.99, runs_e[-1].front + 0.004),
                                "above": (7.01, runs_e[-1].front - 0.015)}
    c = runout.crosscheck(scene, a, b, runs_e=runs_e, margin="front")
    assert c["eulerian"]["threshold"]["sensitivity"] == pytest.approx(0.015)
    assert c["bound_parts"] == {"discretization": pytest.approx(2.5 / 200), "threshold": pytest.approx(0.015)}
    assert c["bound"] == pytest.approx(0.0125 + 0.015) and c["verdict"] == "agree"
    assert c["si"]["bound_parts_mm"]["threshold"] == pytest.approx(4.5)
    assert runout.crosscheck(scene, a, b, runs_e=runs_e, margin="rear")["bound_parts"]["threshold"] == pytest.approx(0.01)
    rep, _ = _assembled()
    rep["crosscheck"] = {**c, "rear": runout.crosscheck(scene, a, b, runs_e=runs_e, margin="rear"), "quantiles": {}}
    rep["convergence_summary"]["eulerian"]["front"] = c["eulerian"]
    text = report.render(rep)
    assert "mm discretization + 4.5 mm margin threshold" in text
    assert "margin threshold: read at h_front / 10 and x 10" in text and "+1.2 mm / -4.5 mm" in text


def test_warm_up_takes_each_solver_under_its_lock_in_an_order_of_its_own(monkeypatch):
    """The pool's warm-up (runout.warm_up): the k-th worker rotates the solvers by k, and runs each
    solver's combinations while it holds that solver's lock (so that on a cold cache the two workers
    compile different solvers side by side, and each loads the other's kernels afterwards)."""
    import multiprocessing
    import types

    locks = {"lagrangian": multiprocessing.Lock(), "eulerian": multiprocessing.Lock()}
    turn = multiprocessing.Value("i", 0)
    calls = []

    def fake_module(name):
        def solve(scene, cells, **kw):
            # the lock of the solver being warmed is held (a second acquire fails), the other one is free
            other = "eulerian" if name == "lagrangian" else "lagrangian"
            calls.append((name, kw.get("mu"), locks[name].acquire(block=False), locks[other].acquire(block=False)))
            locks[other].release()
        return types.SimpleNamespace(solve=solve)

    monkeypatch.setattr(runout, "importlib", types.SimpleNamespace(import_module=fake_module))
    scene = sh.load_scene("pluss87")
    combos = (("lagrangian", (("mu", 0.01),)), ("eulerian", ()), ("lagrangian", (("mu", 0.02),)))
    runout.warm_up(scene.raw, scene.source, combos, locks, turn)
    assert calls == [("lagrangian", 0.01, False, True), ("lagrangian", 0.02, False, True),
                     ("eulerian", None, False, True)]
    calls.clear()
    runout.warm_up(scene.raw, scene.source, combos, locks, turn)     # the second worker: the other order
    assert [c[0] for c in calls] == ["eulerian", "lagrangian", "lagrangian"]
    assert turn.value == 2
    for lock in locks.values():                                      # every lock released
        assert lock.acquire(block=False)
        lock.release()
    calls.clear()
    runout.warm_up(scene.raw, scene.source, combos)                  # in-process (jobs = 1): no locks, as listed
    assert [c[0] for c in calls] == ["lagrangian", "lagrangian", "eulerian"]
