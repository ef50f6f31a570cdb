"""Benchmark of NT's active window under the two projections (prints figures; not a test):

    python benchmarks/bench_nt_window.py [--cells 400] [--reps 5]

The dam break (``dambreak_plane``, its default end time: the mass leaves the 30-long bed) with NT minmod,
``nt_projection="limited"`` and ``"memory"``, the runs interleaved: steps, cell updates, the window fraction
(``info["window_fraction"]``: updated cells over steps x grid cells) and the median wall time of ``reps``
solves (py-pde machinery included; the first solve of each, which loads the numba cache, is not timed).
The cell updates and the window fraction are deterministic; the seconds are not (print the load average
beside them: on a shared 2-core machine they halve when the other core is busy).

What it shows (session 12, stress_findings.md F29/F31 nt13 addendum): with ``"memory"`` the window covers
about 0.69 of the grid against 0.31 (2.2 times the cell updates). A film of 10-100 h_dry left where the
dam break's rear turned round (t ~ 0.5-1.5) does not follow the flow: the momentum its edge cells lose
below h_dry each pair holds it at u ~ 0.3 and later slows it to ~0.01, and the memory projection (its
weight there is |u| / a_max ~ 0.1) no longer spreads it below h_dry, where it would stop. One cell of it
above h_dry keeps the single active window open from x ~ 2 to the front.
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

import eulerian


def _load() -> str:
    return "load average %.2f %.2f %.2f" % os.getloadavg()


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cells", type=int, default=400)
    ap.add_argument("--reps", type=int, default=5)
    args = ap.parse_args()
    projections = ("limited", "memory")
    print(f"dam break, NT minmod, {args.cells} cells, median of {args.reps} interleaved solves ({_load()} before)")
    last = {p: eulerian.solve("dambreak_plane", args.cells, nt_projection=p) for p in projections}
    seconds: dict[str, list[float]] = {p: [] for p in projections}
    for _ in range(args.reps):
        for p in projections:
            t0 = time.perf_counter()
            last[p] = eulerian.solve("dambreak_plane", args.cells, nt_projection=p)
            seconds[p].append(time.perf_counter() - t0)
    for p in projections:
        i = last[p].info
        print(f"   {p:>8}: steps {i['steps']}, cell updates {i['cell_updates']}, window fraction "
              f"{i['window_fraction']:.3f}, median {np.median(seconds[p]):.3f} s (min {min(seconds[p]):.3f} s), "
              f"ended {i['stop_reason']} at t = {last[p].t[-1]:g}")
    print(f"   ({_load()} after)")


if __name__ == "__main__":
    main()
