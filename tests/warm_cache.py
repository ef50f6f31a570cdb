"""Fill the numba cache: ``python -m tests.warm_cache eulerian|lagrangian [--done FILE]``.

Run by ``tests/conftest.py`` at the start of a distributed test run (pytest-xdist), one process per
solver at the same time, so that the two solvers' kernels compile once each, side by side on two cores,
instead of once in every test process that needs them (the two xdist workers and the quick job's two
worker processes: four cold compiles of the same kernels on a fresh checkout). Every later process loads
the kernels from the cache (``cache=True``: ``__pycache__`` beside the sources). With a warm cache this
takes a few seconds (the imports and the cache loads). ``--done FILE``: written at the end, whatever
happened (``ok in N s`` or the error), so that the tests waiting for it go on.

The solves are tiny (pluss87 at 8 cells to t = 0.05): what they exercise is the argument types of the
solvers' drivers, which are the same for every scene and option (the Eulerian driver takes the effect
code at run time, the Lagrangian kernels take every effect as a term of one numba type).
"""

from __future__ import annotations

import os
import sys


def warm(which: str) -> None:
    import savage_hutter as sh

    scene = sh.load_scene("pluss87")
    times = [0.0, 0.05]
    if which == "eulerian":
        import eulerian

        for scheme in ("kt", "nt"):
            eulerian.solve(scene, 8, t_end=0.05, output_times=times, scheme=scheme)
    elif which == "lagrangian":
        import lagrangian

        for form in ("paper", "dissipative"):
            lagrangian.solve(scene, 8, t_end=0.05, output_times=times, viscosity_form=form)
    else:
        raise SystemExit(f"warm_cache: unknown solver {which!r} (eulerian or lagrangian)")


def main(argv: list[str]) -> int:
    import time

    done = None
    if "--done" in argv:
        k = argv.index("--done")
        done = argv[k + 1]
        argv = argv[:k] + argv[k + 2:]
    t0 = time.perf_counter()
    status, code = "ok", 0
    try:
        for name in argv:
            warm(name)
    except BaseException as exc:  # noqa: BLE001 - reported in the done file; the tests show real errors
        status, code = f"failed: {type(exc).__name__}: {exc}", 1
    finally:
        if done is not None:
            tmp = done + ".tmp"
            with open(tmp, "w", encoding="utf-8") as f:
                f.write(f"{status} in {time.perf_counter() - t0:.0f} s\n")
            os.replace(tmp, done)       # the waiters see the file whole or not at all
    return code


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
