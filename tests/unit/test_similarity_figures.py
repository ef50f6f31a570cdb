"""Figures 7 and 8 (similarity solutions) render with Agg; the command refuses bad arguments."""

from __future__ import annotations

import matplotlib.image as mpimg
import numpy as np
import pytest

from comparisons import similarity as figs

#: the solvers' kernels these tests run (tests/conftest.py: the warm-up they wait for): the similarity solutions and their figures only
SOLVER_KERNELS = ()


# figure 8 (17 s on a loaded machine) is slow since session 14; figure 7 keeps the rendering in the default set
@pytest.mark.parametrize("number,name", [(7, "fig7_similarity_arc.png"),
                                         pytest.param(8, "fig8_phase_orbits.png", marks=pytest.mark.slow)])
def test_figures_render(tmp_path, capsys, number, name):
    out = tmp_path / "figs"
    assert figs.main(["--figure", str(number), "--out", str(out)]) == 0
    path = out / name
    assert capsys.readouterr().out.strip() == str(path)
    assert [p.name for p in out.iterdir()] == [name]
    assert path.stat().st_size > 50_000
    img = mpimg.imread(path)
    assert img.shape[0] > 600 and img.shape[1] > 1200
    # non-trivial: many distinct colours, and not mostly blank
    rgb = img[..., :3].reshape(-1, 3)
    assert np.unique(np.round(rgb, 2), axis=0).shape[0] > 50
    assert (rgb.mean(axis=1) < 0.9).mean() > 0.02


@pytest.mark.parametrize("argv", [
    ["--figure", "9", "--out", "{tmp}/x"],
    ["--figure", "seven", "--out", "{tmp}/x"],
    ["--figure", "7"],
    ["--out", "{tmp}/x"],
    ["--figure", "8", "--out", "{tmp}/x", "--bogus"],
    ["--figure", "7", "--out", "{tmp}/afile"],
    [],
])
def test_bad_arguments_one_line_exit_2_nothing_written(tmp_path, capsys, argv):
    (tmp_path / "afile").write_text("not a directory")
    before = sorted(p.name for p in tmp_path.iterdir())
    with pytest.raises(SystemExit) as exc:
        figs.main([a.replace("{tmp}", str(tmp_path)) for a in argv])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "error" in err
    assert sorted(p.name for p in tmp_path.iterdir()) == before
    assert (tmp_path / "afile").read_text() == "not a directory"
