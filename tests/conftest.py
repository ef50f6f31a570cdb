"""Test set-up: floating-point errors raise, matplotlib draws off-screen, fipy uses scipy."""

from __future__ import annotations

import ast
import os
import re

os.environ.setdefault("MPLBACKEND", "Agg")
os.environ.setdefault("FIPY_SOLVERS", "scipy")

import matplotlib  # noqa: E402

matplotlib.use("Agg")

import numpy as np  # noqa: E402
import pytest  # noqa: E402


@pytest.fixture(autouse=True)
def _raise_on_fp_errors():
    """numpy floating-point errors (overflow, invalid, divide) raise inside every test."""
    old = np.seterr(all="raise", under="ignore")
    try:
        yield
    finally:
        np.seterr(**old)


# ---------------------------------------------------------------------------------------------------
# The numba cache, warmed while the tests start (a distributed run: pytest-xdist, the README's -n auto)
#
# On a fresh checkout every process that runs a solver first compiles its kernels (Eulerian ~160 s,
# Lagrangian ~50 s on one core of this 2-core machine): the two xdist workers and the quick job's two
# worker processes would each compile both, four cold compiles of the same kernels. Instead the xdist
# controller starts one warm-up process per solver before the workers (tests.warm_cache), and they run
# side by side while the workers begin with the test files that need no solver (the order below). A test
# in a file that names a solver waits until that solver's warm-up has ended (its ``.done`` file), then
# loads the kernels from the cache. The workers run at a lower priority (nice + 5) while the warm-ups
# run, so that the Eulerian compile, the longest task, keeps a core. Whether a file needs a solver is read
# off its source (a module-level ``SOLVER_KERNELS = (...)``, else whether it names ``eulerian``,
# ``lagrangian`` or the harness ``comparisons``): a file wrongly
# taken to need one only waits, one wrongly taken to need none compiles what it needs itself.
# SAVAGE_HUTTER_NO_WARMUP=1 turns all this off; a warm-up that fails is only reported (the tests then
# compile what they need and show any error themselves).
_WARM_DIR = "SAVAGE_HUTTER_WARM_DIR"
_SOLVERS = ("eulerian", "lagrangian")
_NEEDS: dict = {}


def _needs(path) -> tuple:
    """The solvers whose kernels the tests of the file ``path`` may run: its ``SOLVER_KERNELS = (...)``
    where it declares them, else read off its source."""
    key = str(path)
    if key not in _NEEDS:
        try:
            text = open(key, encoding="utf-8").read()
        except OSError:
            text = "eulerian lagrangian"
        declared = re.search(r"^SOLVER_KERNELS = (\(.*\))", text, re.M)
        if declared:
            _NEEDS[key] = tuple(ast.literal_eval(declared.group(1)))
        else:
            both = "comparisons" in text or "_solve(" in text
            _NEEDS[key] = tuple(s for s in _SOLVERS if both or s in text)
    return _NEEDS[key]


@pytest.hookimpl(optionalhook=True)
def pytest_xdist_setupnodes(config, specs):
    """Before the xdist workers start: the warm-up processes, one per solver (see above)."""
    if os.environ.get("SAVAGE_HUTTER_NO_WARMUP", "") not in ("", "0"):
        return
    import subprocess
    import sys
    import tempfile
    import time
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    warm_dir = tempfile.mkdtemp(prefix="sh-warm-")
    env = dict(os.environ, PYTHONPATH=str(root) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    procs = {name: subprocess.Popen([sys.executable, "-m", "tests.warm_cache", name, "--done",
                                     os.path.join(warm_dir, name + ".done")], cwd=root, env=env,
                                    stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
             for name in _SOLVERS}
    os.environ[_WARM_DIR] = warm_dir          # inherited by the workers, which start after this hook
    config._sh_warm = (procs, warm_dir, time.perf_counter())


def pytest_configure(config):
    if hasattr(config, "workerinput") and os.environ.get(_WARM_DIR) and hasattr(os, "nice"):
        try:
            os.nice(5)
        except OSError:
            pass


def pytest_unconfigure(config):
    warm = getattr(config, "_sh_warm", None)
    if warm is None:
        return
    import shutil
    import sys

    procs, warm_dir, _ = warm
    notes = []
    for name, proc in procs.items():
        if proc.poll() is None:
            proc.kill()
            proc.wait()
            notes.append(f"{name} still running at the end, killed")
        else:
            try:
                status = open(os.path.join(warm_dir, name + ".done"), encoding="utf-8").read().strip()
            except OSError:
                status = f"exit {proc.returncode}"
            notes.append(f"{name}: {status}")
    shutil.rmtree(warm_dir, ignore_errors=True)
    print("numba warm-up: " + "; ".join(notes), file=sys.stderr)


def pytest_collection_modifyitems(session, config, items):
    """In a warmed run, the files that need no solver first, then those needing the Lagrangian only, then
    the rest (each group in pytest's order; the xdist option --no-loadscope-reorder keeps this order)."""
    if not os.environ.get(_WARM_DIR):
        return
    rank = {(): 0, ("lagrangian",): 1}
    order = {id(it): k for k, it in enumerate(items)}
    items.sort(key=lambda it: (rank.get(_needs(it.path), 2), order[id(it)]))


def pytest_runtest_setup(item):
    """In a warmed run, wait until the warm-ups of the solvers the test's file needs have ended."""
    warm_dir = os.environ.get(_WARM_DIR)
    if not warm_dir:
        return
    import time

    for name in _needs(item.path):
        done = os.path.join(warm_dir, name + ".done")
        t0 = time.monotonic()
        while not os.path.exists(done) and time.monotonic() - t0 < 1800.0:
            time.sleep(0.2)
    if all(os.path.exists(os.path.join(warm_dir, n + ".done")) for n in _SOLVERS) and hasattr(os, "nice"):
        _renice_once()


_RENICED = []


def _renice_once():
    """Back to normal priority once both warm-ups have ended (where the OS lets a process raise it)."""
    if _RENICED:
        return
    _RENICED.append(True)
    try:
        os.nice(-5)
    except OSError:
        pass
