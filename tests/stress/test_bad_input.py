"""Bad input (issue 7): a table of malformed scene files and option values.

Each of the 37 malformed scene files gives a ``SceneError`` naming the file and the key at fault;
through ``python -m savage_hutter`` and ``python -m comparisons.runout`` (12 files, one per kind of
fault, as both commands read scenes through ``load_scene``) it gives one line on stderr, exit status 2,
and no output file (none written, none left half-written). Each bad solver option (21 values) gives a
``SceneError`` naming the option, and each bad option of the runout command (6) one line and exit 2.
"""

from __future__ import annotations

import importlib
import importlib.util
import math
import os
import subprocess
import sys
import tomllib
from importlib import resources
from pathlib import Path

import pytest

import savage_hutter as sh

#: the solvers' kernels these tests run (tests/conftest.py: the warm-up they wait for): none, the CLIs fail
#: on the input before any solver runs, and the solvers check their options before any kernel
SOLVER_KERNELS = ()

pytestmark = pytest.mark.stress


# ------------------------------------------------------------------------------ a tiny TOML writer
def _value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        if isinstance(v, float) and math.isnan(v):
            return "nan"
        if isinstance(v, float) and math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, list):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{ " + ", ".join(f"{k} = {_value(x)}" for k, x in v.items()) + " }"
    raise TypeError(type(v))


def to_toml(d: dict) -> str:
    """Write nested dicts as TOML: top-level scalars first, then one [table] per top-level dict."""
    lines = [f"{k} = {_value(v)}" for k, v in d.items() if not isinstance(v, dict)]
    for k, v in d.items():
        if isinstance(v, dict):
            lines.append(f"\n[{k}]")
            lines.extend(f"{kk} = {_value(vv)}" for kk, vv in v.items())
    return "\n".join(lines) + "\n"


def _base() -> dict:
    return tomllib.loads(resources.files("savage_hutter").joinpath("scenes", "pluss87.toml").read_text())


def _dimless() -> dict:
    return tomllib.loads(resources.files("savage_hutter").joinpath("scenes", "cap_plane.toml").read_text())


def _set(table, **kv):
    def m(d):
        d.setdefault(table, {}).update(kv)
    return m


def _pop(table, key=None):
    def m(d):
        if key is None:
            d.pop(table)
        else:
            d[table].pop(key)
    return m


def _profile_bed(s, z):
    def m(d):
        d["bed"] = {"type": "profile", "s": s, "zeta_deg": z}
    return m


def _profile_release(s, h):
    def m(d):
        d["release"] = {"shape": "profile", "s": s, "h": h}
    return m


# (id, base, mutation, key named, a word of the reason)
CASES = [
    ("unknown-key", _base, _set("material", bed_fricton_deg=20), "material.bed_fricton_deg", "unknown key"),
    ("unknown-table", _base, lambda d: d.update(extra={"a": 1}), "extra", "unknown key"),
    ("missing-key", _base, _pop("material", "internal_friction_deg"), "material.internal_friction_deg", "missing"),
    ("missing-table", _base, _pop("bed"), "bed", "missing"),
    ("missing-units", _base, _pop("units"), "units", "missing"),
    ("bad-units", _base, lambda d: d.update(units="imperial"), "units", "must be one of"),
    ("string-for-number", _base, _set("bed", radius="0.245"), "bed.radius", "must be a number"),
    ("bool-for-number", _base, _set("scales", length=True), "scales.length", "must be a number"),
    ("nan", _base, _set("material", bed_friction_deg=float("nan")), "material.bed_friction_deg", "finite"),
    ("inf", _base, _set("bed", inclined_length=float("inf")), "bed.inclined_length", "finite"),
    ("slope-past-vertical", _base, _set("bed", slope_deg=95), "bed.slope_deg", "must be <"),
    ("delta-above-phi", _base, _set("material", bed_friction_deg=30), "material.bed_friction_deg", "exceeds"),
    ("negative-length", _base, _set("bed", inclined_length=-1.7), "bed.inclined_length", "positive"),
    ("zero-height", _base, _set("scales", height=0), "scales.height", "positive"),
    ("negative-g", _base, _set("scales", g=-9.81), "scales.g", "positive"),
    ("release-off-bed", _base, _set("release", rear=3.5), "release.length", "does not fit"),
    ("negative-rear", _base, _set("release", rear=-0.1), "release.rear", "must be >="),
    ("profile-not-increasing", _base, _profile_bed([0, 2, 1.5, 4], [40, 30, 20, 0]), "bed.s", "increase"),
    ("profile-not-from-0", _base, _profile_bed([0.5, 2, 4], [40, 30, 0]), "bed.s", "must start at 0"),
    ("profile-length-mismatch", _base, _profile_bed([0, 2, 4], [40, 0]), "bed.zeta_deg", "values but s has"),
    ("profile-angle-90", _base, _profile_bed([0, 2, 4], [40, 90, 0]), "bed.zeta_deg", "out of range"),
    ("profile-entry-not-number", _base, _profile_bed([0, "2", 4], [40, 30, 0]), "bed.s", "entry 1"),
    ("release-h-negative", _base, _profile_release([0, 0.1, 0.2], [0, -0.05, 0]), "release.h", "negative"),
    ("release-h-zero", _base, _profile_release([0, 0.1, 0.2], [0, 0, 0]), "release.h", "zero everywhere"),
    ("unknown-bed-type", _base, _set("bed", type="helix"), "bed.type", "must be one of"),
    ("unknown-release-shape", _base, _set("release", shape="sphere"), "release.shape", "must be one of"),
    ("eps-in-si-scene", _base, _set("scales", eps=0.5), "scales.eps", "derived"),
    ("length-in-dimensionless", _dimless, _set("scales", length=0.3), "scales.length", "SI scene"),
    ("bad-earth-pressure", _base, _set("effects", earth_pressure="anisotropic"), "effects.earth_pressure",
     "must be one of"),
    ("negative-drag", _base, _set("effects", drag=-0.1), "effects.drag", "must be >="),
    ("curvature-not-bool", _base, _set("effects", curvature="yes"), "effects.curvature", "true or false"),
    ("variable-friction-true", _base, _set("effects", variable_friction=True), "effects.variable_friction", "angles"),
    ("variable-friction-angle", _base, _set("effects", variable_friction={"front_deg": 95, "rear_deg": 10}),
     "effects.variable_friction.front_deg", "must be <"),
    ("variable-friction-key", _base, _set("effects", variable_friction={"front_deg": 15, "back_deg": 10}),
     "effects.variable_friction.rear_deg", "missing"),
    ("zero-t-end", _base, _set("run", t_end=0), "run.t_end", "positive"),
    ("velocity-string", _base, _set("release", velocity="fast"), "release.velocity", "must be a number"),
    ("arc-past-vertical", _dimless, lambda d: d.update(bed={"type": "arc", "slope_deg": 40, "a": 1.0, "length": 4.0}),
     "bed.length", "past vertical"),
]


@pytest.fixture(params=CASES, ids=[c[0] for c in CASES])
def bad_file(request, tmp_path):
    cid, base, mutate, key, reason = request.param
    d = base()
    mutate(d)
    p = tmp_path / f"{cid}.toml"
    p.write_text(to_toml(d), encoding="utf-8")
    return p, key, reason


def test_the_table_is_large_enough():
    assert len(CASES) >= 20
    assert len({c[3] for c in CASES}) >= 20  # at least 20 different keys named
    assert set(CLI_CASES) <= {c[0] for c in CASES}


def test_writer_round_trips():
    d = _base()
    assert tomllib.loads(to_toml(d)) == d
    assert sh.load_scene  # the unmodified file loads through the same writer:


def test_unmodified_file_loads(tmp_path):
    p = tmp_path / "good.toml"
    p.write_text(to_toml(_base()))
    s = sh.load_scene(p)
    assert s.eps == pytest.approx(0.5)


def test_scene_error_names_file_and_key(bad_file):
    p, key, reason = bad_file
    with pytest.raises(sh.SceneError) as info:
        sh.load_scene(p)
    msg = str(info.value)
    assert info.value.key == key, msg
    assert msg.startswith(f"{p}: {key}: "), msg
    assert reason in msg, msg
    assert "\n" not in msg


#: The command-line contract (one line, exit 2, nothing written) is checked on one file per kind of
#: fault; both commands read scenes through ``load_scene``, which the test above checks on every file.
CLI_CASES = ["unknown-key", "missing-table", "bad-units", "string-for-number", "nan", "delta-above-phi",
             "zero-height", "release-off-bed", "profile-not-increasing", "release-h-zero",
             "variable-friction-true", "arc-past-vertical"]


@pytest.fixture(params=CLI_CASES)
def cli_bad_file(request, tmp_path):
    case = next(c for c in CASES if c[0] == request.param)
    cid, base, mutate, key, reason = case
    d = base()
    mutate(d)
    p = tmp_path / f"{cid}.toml"
    p.write_text(to_toml(d), encoding="utf-8")
    return p, key, reason


def _files(folder: Path) -> list[str]:
    return sorted(str(q.relative_to(folder)) for q in folder.rglob("*"))


def _one_line_exit_2(cmd, cwd: Path, key: str, before: list[str]) -> None:
    env = dict(os.environ, MPLBACKEND="Agg", FIPY_SOLVERS="scipy")
    r = subprocess.run(cmd, capture_output=True, text=True, cwd=cwd, env=env, timeout=120)
    assert r.returncode == 2, (r.returncode, r.stdout[-500:], r.stderr[-2000:])
    assert r.stdout == "", r.stdout[-500:]
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1, r.stderr[-2000:]
    assert key in lines[0] and "Traceback" not in r.stderr
    assert _files(cwd) == before, "a file was written or left behind"


def test_inspector_one_line_exit_2(cli_bad_file):
    p, key, _ = cli_bad_file
    before = _files(p.parent)
    _one_line_exit_2([sys.executable, "-m", "savage_hutter", str(p), "--plot", str(p.parent / "bed.png")],
                     p.parent, key, before)


def _runout_missing() -> bool:
    return importlib.util.find_spec("comparisons.runout") is None


RUNOUT_SKIP = pytest.mark.skipif(_runout_missing(), reason="comparisons.runout does not exist yet (issue 6): "
                                                           "its bad-input checks run once it lands")


@RUNOUT_SKIP
def test_runout_one_line_exit_2(cli_bad_file):
    p, key, _ = cli_bad_file
    out = p.parent / "report"
    before = _files(p.parent)
    _one_line_exit_2([sys.executable, "-m", "comparisons.runout", str(p), "--quick", "--json", "--out", str(out)],
                     p.parent, key, before)
    assert not out.exists()


RUNOUT_OPTIONS = [
    (["--jobs", "0"], "--jobs"),
    (["--jobs", "-2"], "--jobs"),
    (["--jobs", "two"], "--jobs"),
    (["--bogus"], "--bogus"),
    (["--out", "{tmp}/a_file/report"], "--out"),
    (["pluss99"], "pluss99"),
]


@RUNOUT_SKIP
@pytest.mark.parametrize("args,key", RUNOUT_OPTIONS, ids=[" ".join(a) for a, _ in RUNOUT_OPTIONS])
def test_runout_bad_option_one_line_exit_2(args, key, tmp_path):
    (tmp_path / "a_file").write_text("not a folder")
    before = _files(tmp_path)
    args = [a.replace("{tmp}", str(tmp_path)) for a in args]
    if args[0].startswith("--"):
        args = ["pluss87", *args]
    _one_line_exit_2([sys.executable, "-m", "comparisons.runout", *args, "--quick", "--json"], tmp_path, key, before)


# ------------------------------------------------------------------------------ bad option values
def _solver(name):
    # both solvers have landed: a package without solve() is a broken install, not a skip
    return importlib.import_module(name).solve


OPTION_CASES = [
    ("lagrangian", {"cells": 0}, "cells"),
    ("lagrangian", {"cells": -5}, "cells"),
    ("lagrangian", {"cells": 2.5}, "cells"),
    ("lagrangian", {"mu": -0.01}, "mu"),
    ("lagrangian", {"mu": float("nan")}, "mu"),
    ("lagrangian", {"cfl": 0.0}, "cfl"),
    ("lagrangian", {"cfl": 5.0}, "cfl"),
    ("lagrangian", {"viscosity": "semi"}, "viscosity"),
    ("lagrangian", {"t_end": -1.0}, "t_end"),
    ("lagrangian", {"t_end": float("inf")}, "t_end"),
    ("lagrangian", {"output_times": [0.5, 0.2]}, "output_times"),
    ("lagrangian", {"output_times": [-1.0, 0.5]}, "output_times"),
    ("eulerian", {"cells": 0}, "cells"),
    ("eulerian", {"cells": "10"}, "cells"),
    ("eulerian", {"scheme": "lxf"}, "scheme"),
    ("eulerian", {"limiter": "minmodd"}, "limiter"),
    ("eulerian", {"k_slope": "upwind"}, "k_slope"),
    ("eulerian", {"specialize": "yes"}, "specialize"),
    ("eulerian", {"cfl": -0.1}, "cfl"),
    ("eulerian", {"cfl": 2.0}, "cfl"),
    ("eulerian", {"t_end": 0.0}, "t_end"),
    ("eulerian", {"output_times": [0.5, 0.5]}, "output_times"),
    ("eulerian", {"output_times": [float("nan")]}, "output_times"),
]


@pytest.mark.parametrize("solver,opts,key", OPTION_CASES,
                         ids=[f"{s}-{k}-{list(o.values())[0]!r}" for s, o, k in OPTION_CASES])
def test_bad_option_is_a_scene_error(solver, opts, key):
    solve = _solver(solver)
    scene = sh.load_scene("cap_plane")
    kw = {"cells": 8, "t_end": 0.05}
    kw.update(opts)
    cells = kw.pop("cells")
    with pytest.raises(sh.SceneError) as info:
        solve(scene, cells, **kw)
    assert key in info.value.key, str(info.value)
    assert key in str(info.value)
