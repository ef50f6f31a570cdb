"""The harness command end to end: ``python -m comparisons.runout --quick --json`` in a subprocess.

Checks the keys of the JSON object the issue lists, that the figures and report.json were written, and
that a bad scene is one line on stderr, exit status 2, and nothing written.
"""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
FIGURES = {"trajectories.png", "profiles_on_bed.png", "kymograph_eulerian.png", "deposit.png",
           "convergence.png", "work_precision.png", "viscosity.png", "mass_audit.png", "report.json"}


#: A hang guard, not a speed bound (speed is the benchmarks' business): in a fresh venv the quick job compiles
#: every numba kernel first, in each of its two workers, and on a loaded 2-core machine that took over 300 s
#: (session 14: the CI clone's first run, with two other test runs on the machine; 19 s with a warm cache).
HANG_GUARD_S = 1200


def _run(args, cwd):
    env = dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""),
               MPLBACKEND="Agg", FIPY_SOLVERS="scipy")
    # its own process group, so that a hang takes the job's worker processes down with it (subprocess.run's
    # timeout kills the parent only, and its workers ran on, orphaned, through the rest of the suite)
    proc = subprocess.Popen([sys.executable, "-m", "comparisons.runout", *args], cwd=cwd, env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True)
    try:
        out, err = proc.communicate(timeout=HANG_GUARD_S)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.communicate()
        pytest.fail(f"comparisons.runout {' '.join(args)} did not finish in {HANG_GUARD_S} s (a hang guard); "
                    f"its process group was killed")
    return subprocess.CompletedProcess(proc.args, proc.returncode, out, err)


@pytest.fixture(scope="module")
def quick(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("quick")
    out = tmp / "out"
    proc = _run(["pluss87", "--quick", "--json", "--out", str(out), "--jobs", "2"], tmp)
    return proc, out


def test_quick_json_has_the_keys(quick):
    proc, out = quick
    assert proc.returncode == 0, proc.stderr[-3000:]
    data = json.loads(proc.stdout)  # exactly one JSON object on stdout
    for key in ("scene", "units", "effects", "solvers", "convergence", "viscosity", "crosscheck", "mass_audit",
                "work_precision"):
        assert key in data, key
    assert data["scene"]["name"] == "pluss87"
    assert data["units"]["si"]["L_m"] == pytest.approx(0.30)
    assert [e["name"] for e in data["effects"]] == ["gravity", "earth_pressure", "coulomb_friction"]
    for s in ("lagrangian", "eulerian"):
        so = data["solvers"][s]
        for k in ("front", "rear", "length", "stop_time", "cells", "seconds", "status"):
            assert k in so, (s, k)
        assert set(so["si"]) >= {"front_m", "rear_m", "length_m", "stop_time_s"}
        rungs = data["convergence"][s]
        assert len(rungs) >= 4
        assert [r["cells"] for r in rungs] == [rungs[0]["cells"] * 2 ** k for k in range(len(rungs))]
        for r in rungs:
            assert {"cells", "front", "rear", "seconds"} <= set(r)
        assert isinstance(data["mass_audit"][s], list) and data["mass_audit"][s]
        assert set(data["work_precision"][s]) == {"points", "seconds_to", "reference_source", "finest_error"}
    assert {r["mu"] for r in data["viscosity"]} == {0.0, 0.01, 0.02, 0.03}
    for r in data["viscosity"]:
        assert {"mu", "front", "rear", "status"} <= set(r)
    assert data["crosscheck"]["verdict"] in ("agree", "disagree", "undetermined")
    # the Eulerian margins carry their threshold sensitivity, which joins the margins' bound; the Lagrangian's none
    cs = data["convergence_summary"]
    assert cs["lagrangian"]["front"]["threshold"] is None
    thr = cs["eulerian"]["front"]["threshold"]
    assert thr["h_front"] == 1e-4 and thr["sensitivity"] >= 0.0
    parts = data["crosscheck"]["bound_parts"]
    assert parts["threshold"] == pytest.approx(thr["sensitivity"])
    assert data["crosscheck"]["bound"] == pytest.approx(parts["discretization"] + parts["threshold"])
    qs = data["crosscheck"]["quantiles"]
    assert set(qs) == {"rear_1pct", "median", "front_99pct"}
    for s in ("lagrangian", "eulerian"):
        fin = [qs[k]["finest"][s] for k in ("rear_1pct", "median", "front_99pct")]
        assert data["solvers"][s]["rear"] <= fin[0] < fin[1] < fin[2] <= data["solvers"][s]["front"], (s, fin)
    assert data["timing"]["total_seconds"] > 0


def test_quick_runs_give_finite_runouts_on_the_bed(quick):
    proc, _ = quick
    data = json.loads(proc.stdout)
    for s in ("lagrangian", "eulerian"):
        so = data["solvers"][s]
        assert so["status"] in ("at rest", "not at rest"), (s, so["status"], so["error"])
        assert math.isfinite(so["front"]) and so["rear"] < so["front"]
        # pluss87: the front stops in the run-out zone
        assert so["front_beyond_runout_zone_start"] > 0.0


def test_quick_wrote_figures_and_report(quick):
    proc, out = quick
    assert proc.returncode == 0
    missing = FIGURES - {p.name for p in out.iterdir()}
    # a figure left out says why in the report (e.g. an audit stopped by its wall limit draws no mass_audit.png)
    assert not missing, (missing, {s: [e.get("error") for e in json.loads(proc.stdout)["mass_audit"][s]]
                                   for s in ("lagrangian", "eulerian")})
    assert json.loads((out / "report.json").read_text())["scene"]["name"] == "pluss87"
    # nothing temporary left beside the output
    assert [p.name for p in out.parent.iterdir() if p.name.startswith(".")] == []


def test_bad_scene_is_one_line_exit_2_nothing_written(tmp_path):
    proc = _run(["no_such_scene", "--json"], tmp_path)
    assert proc.returncode == 2
    assert proc.stdout == ""
    assert len(proc.stderr.strip().splitlines()) == 1
    assert "no_such_scene" in proc.stderr
    assert list(tmp_path.iterdir()) == []


def test_study_in_process_with_one_job():
    """jobs = 1 runs everything in this process (no pool): the same report from a tiny plan."""
    import savage_hutter as sh
    from comparisons import runout

    plan = runout.Plan("tiny", (4, 8, 16, 32), (4, 8, 16, 32), (8, 16), audit_grids=(8.0,), audit_spacing=0.1,
                       run_limit=30.0)
    rep, material = runout.study(sh.load_scene("pluss87"), plan, jobs=1, quiet=True)
    assert [r["cells"] for r in rep["convergence"]["lagrangian"]] == [4, 8, 16, 32]
    assert len(rep["viscosity"]) == 8
    assert {a["cells_per_length"] for s in ("lagrangian", "eulerian") for a in rep["mass_audit"][s]
            if "max_l1" in a} == {8.0}
    assert material["finest"]["lagrangian"] is not None
    assert [v["changed"] for v in rep["variants"]] == [{"beta_gradient": "none"}, {"strain_min": 1e-2},
                                                       {"k_slope": "limited"}, {"nt_projection": "limited"},
                                                       {"viscosity_form": "dissipative"},
                                                       {"viscosity_form": "dissipative_h2"}]
