"""The stress suite's command-line tools (tests.stress.campaign, tests.stress.sweep): arguments and exit status."""

from __future__ import annotations

import pytest

pytest.importorskip("hypothesis")

from tests.stress import campaign, sweep  # noqa: E402
from tests.stress import test_fuzz as F  # noqa: E402


@pytest.mark.parametrize("argv", [["no-such-config"], ["eulerian", "--examples", "many"],
                                  ["eulerian", "--cells", "24-16"], ["eulerian", "--examples", "0"],
                                  ["eulerian", "--seed", "x"], ["eulerian", "--cells", "16"]])
def test_campaign_bad_argument_is_one_line_exit_2(argv, capsys):
    assert campaign.main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("campaign: ")


def test_sweep_unknown_configuration_or_scene_is_exit_2(capsys):
    assert sweep.main(["no-such-config"]) == 2
    assert sweep.main(["eulerian", "no-such-scene"]) == 2
    assert all(line.startswith("sweep: ") for line in capsys.readouterr().err.strip().splitlines())


def test_campaign_runs_the_examples_and_reports_a_failure(monkeypatch, capsys):
    seen = []

    def passing(solver, data, cells, options=None, energy=True):
        seen.append((solver, cells, dict(options or {})))
        return ""

    monkeypatch.setattr(F, "warm_up", lambda solver, options=None: None)  # its own test below
    monkeypatch.setattr(F, "fuzz_one", passing)
    assert campaign.main(["eulerian-kt", "--examples", "5", "--seed", "3", "--cells", "17-19"]) == 0
    assert len(seen) == 5 and all(s == "eulerian" and 17 <= c <= 19 and o == {"scheme": "kt"} for s, c, o in seen)
    assert "5 runs passed" in capsys.readouterr().out

    def failing(solver, data, cells, options=None, energy=True):
        raise AssertionError("an invariant failed")

    monkeypatch.setattr(F, "fuzz_one", failing)
    assert campaign.main(["lagrangian", "--examples", "5", "--seed", "3"]) == 1
    out = capsys.readouterr().out
    assert "FAILED after" in out and "an invariant failed" in out


def test_the_kernels_are_compiled_once_before_the_first_timed_run(monkeypatch):
    # fuzz_one bounds each run's wall time; a first numba compile on a loaded machine exceeded it (session 13:
    # 147 s for a 16-cell NT run), so the configuration's solver is warmed first, untimed, once per process
    calls = []

    def fake_solve(scene, cells, t_end=None, **options):
        calls.append((cells, t_end, options))

    monkeypatch.setattr(F, "_solve", lambda name: fake_solve)
    monkeypatch.setattr(F, "_WARM", set())
    F.warm_up("eulerian", {"scheme": "kt"})
    F.warm_up("eulerian", {"scheme": "kt"})
    assert calls == [(8, 1.0, {"scheme": "kt"})]
    F.warm_up("eulerian")
    assert calls[1:] == [(8, 1.0, {})]
    order = []
    monkeypatch.setattr(F, "warm_up", lambda solver, options=None: order.append(("warm", solver, options)))
    monkeypatch.setattr(F, "fuzz_one", lambda solver, data, cells, options=None, energy=True: order.append("run"))
    assert campaign.main(["eulerian-kt", "--examples", "2", "--seed", "3"]) == 0
    assert order == [("warm", "eulerian", {"scheme": "kt"}), "run", "run"]
