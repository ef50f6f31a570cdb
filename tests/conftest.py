"""Test set-up: floating-point errors raise, matplotlib draws off-screen, fipy uses scipy."""

from __future__ import annotations

import os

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


@pytest.hookimpl(optionalhook=True)
def pytest_xdist_setupnodes(config, specs):
    """Before the xdist workers start (the README's test command runs ``-n auto``): fill the numba cache,
    one process per solver side by side (:mod:`tests.warm_cache`), so that no test process compiles the
    kernels cold. Skipped with ``SAVAGE_HUTTER_NO_WARMUP=1``; a failure here is only reported (the tests
    then compile what they need, and show any error themselves)."""
    if os.environ.get("SAVAGE_HUTTER_NO_WARMUP", "") not in ("", "0"):
        return
    import subprocess
    import sys
    import time
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    env = dict(os.environ, PYTHONPATH=str(root) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    t0 = time.perf_counter()
    procs = {name: subprocess.Popen([sys.executable, "-m", "tests.warm_cache", name], cwd=root, env=env,
                                    stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
             for name in ("eulerian", "lagrangian")}
    notes = []
    for name, proc in procs.items():
        try:
            out, _ = proc.communicate(timeout=1800)
        except subprocess.TimeoutExpired:
            proc.kill()
            out, _ = proc.communicate()
        if proc.returncode != 0:
            notes.append(f"{name} failed (exit {proc.returncode}): {out.strip().splitlines()[-1:] or ''}")
    msg = f"numba cache warmed in {time.perf_counter() - t0:.0f} s (eulerian and lagrangian side by side)"
    print(msg + ("; " + "; ".join(notes) if notes else ""), file=sys.stderr)
