"""Fill the numba cache before the tests run: ``python -m tests.warm_cache eulerian|lagrangian``.

Run by ``tests/conftest.py`` at the start of a distributed test run (pytest-xdist), one process per
solver at the same time, so that the two solvers' kernels compile once each, side by side on two cores,
instead of once in every test process that needs them (the two xdist workers and the quick job's two
worker processes: four cold compiles of the same kernels on a fresh checkout). Every later process loads
the kernels from the cache (``cache=True``: ``__pycache__`` beside the sources). With a warm cache this
takes a few seconds (the imports and the cache loads).

The solves are tiny (pluss87 at 8 cells to t = 0.05): what they exercise is the argument types of the
solvers' drivers, which are the same for every scene and option (the Eulerian driver takes the effect
code at run time, the Lagrangian kernels take every effect as a term of one numba type).
"""

from __future__ import annotations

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


if __name__ == "__main__":
    for name in sys.argv[1:]:
        warm(name)
