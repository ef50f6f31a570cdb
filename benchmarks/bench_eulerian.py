"""Benchmark of the Eulerian solver (prints figures; not a test). Issue #4's figures in one run:

    python benchmarks/bench_eulerian.py [--quick]

1. Cell-steps per second of the bare kernel (``March.advance_to``, no py-pde) at 400, 1600 and 6400
   grid cells, single-threaded (the kernels have no parallel loops), window off: every grid cell is
   updated every step, wet or dry. Counted: ``March.cell_updates`` = updated cells x full steps (the
   kernel adds the window's width at the end of each step; the step an output inside it takes (KT's
   shortened copy, or the full NT pair an output is interpolated in) is not counted, and the timed runs
   end by the step limit so there is none). KT: one step = one SSP-RK2 step
   (two stages); NT: one step = one pair of staggered steps (per staggered step: twice the figure).
   The scene: the dam break on the 35 deg plane with the release over 90 % of the 30-long grid, each run
   from the release to t = 2, when the grid is still ~95 % wet and moving (the column ``wet``). The
   figure is the median over samples of >= 0.2 s (wall clock); the CPU-time figure beside it is less
   sensitive to other processes on a shared machine. Target (#4): >= 25 M for KT at every size.
   The ``-literal`` rows: the opt-in driver compiled for the one effect code (``March(specialize=True)``).
2. The py-pde machinery (Controller, trackers, MemoryStorage) against the bare kernel driven to the
   same 101 output times: overhead per output.
3. Compile and cache-load times of the kernels (fresh subprocesses, a fresh numba cache directory);
   the kernels take the effect code at run time, so one compile serves every combination (what CI pays
   with its empty cache), and a later solve with other effects compiles nothing.
4. Time to an L1 error of h below 1e-3 on the parabolic cap (t = 2) for each scheme (``solve()``).
5. What the active window saves on the Pluss chute and on the cap (and that it changes no bit).

Every section prints the load average: on a shared 2-core machine the figures halve when the other
core is busy; compare runs only at equal load (or interleave them).

Measured 2026-12-16 on this shared 2-core Xeon (interleaved runs, CPU-time medians, load 2.2; details in
the speed branch's notes): KT at 400 / 1600 / 6400 cells 16.0 / 15.3 / 15.4 M cell-steps/s before the
unsigned indices (main a642e35, with the wet/dry margin rule), 21.4 / 21.6 / 23.4 M after, and
27.8 / 25.4 / 25.8 M with the literal driver (``-literal``). Later the same night (speed2 branch, load
0.2-0.9, interleaved against main a693ffe): KT 15-18 / 16-20 / 17-20 M on main, 21.5-22 / 23-26 / 27 M
with the limiter-literal reconstruction, the fused KT loops and the cheaper first classification
(maxima 24 / 27.5 / 28.7 M). At 400 cells the first step of each run (every cell is classified at the
release) and the call cost 3 % of a 35-step run: the later steps run at 25.5 M (best of 30 runs).
Session 3 (2026-12-16, 03:00-04:10 UTC): the KT fluxes computed in the reconstruction's pass, the K
parameters hoisted, held_cells' slopes moved along a run of cells at rest (all bit-identical): one KT
stage at 400 cells 6.0 -> 5.45 us, a 35-step 400-cell run 557 -> 493 us (best of 300). Section 1 at
load ~1 (nothing else running in this VM; the host is shared), KT medians 400 / 1600 / 6400 cells, three
interleaved runs of 9 samples per size: 23.6 / 27.5 / 28.0, 25.4 / 28.1 / 29.7, 25.8 / 29.1 / 30.4 M
cell-steps/s (maxima 25.9 / 29.2 / 30.6). Then the March's work arrays were pre-faulted before the
clock (``_prefault``: a 35-step 400-cell run had paid the first touch of its fresh pages, tens of us),
and held_cells skips its pairs pass when no cell needs it: four interleaved runs 26.1-26.3 /
29.2-29.8 / 29.8-31.1, and the whole bench at 04:10 UTC (load 0.8-0.9): KT 25.6 / 29.4 / 30.8 M
(target met at every size; kt-literal 27.9 / 31.6 / 33.2; NT 16.8 / 17.8 / 18.6). The margin at 400
cells is thin (the first step's classification and the call are ~2 % of a 35-step run there); slow
phases of the shared host (NT's figures halve then too) pull single rows below it.
The sizes' samples are interleaved, but the schemes are timed one after another, so load changes
between schemes show up: compare versions by interleaving them.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import textwrap
import time

import numpy as np

import eulerian
import savage_hutter as sh
from eulerian import _kernels as K
from eulerian import finite_volume as fv


def _wet_scene(length: float):
    """A box release covering most of a plane bed: (almost) every cell is wet and moving."""
    return sh.load_scene("dambreak_plane").with_changes(
        {"bed": {"length": length}, "release": {"rear": 0.0, "length": 0.9 * length}})


T_CELL_STEPS = 2.0   # the timed runs of section 1 cover t in [0, 2]


def _load() -> str:
    """The 1/5/15-minute load averages (the figures halve when the other core is busy)."""
    return "load average %.2f %.2f %.2f" % os.getloadavg()


def _prefault(march: fv.March) -> None:
    """Write the March's zero-initialized work arrays once (with zeros: no value changes), before the clock.

    ``np.zeros`` takes fresh pages from the OS that are mapped only when first written: in a run of a
    few steps that first touch (~25 page faults for a 400-cell March, tens of us in this VM) lands in
    the timed march and weighs like several steps, while a solve pays it once over thousands of steps.
    The cell-step rate is the kernel's, so the pages are touched here."""
    for a in (march.w, march.hs, march.qs, march.h1, march.q1, march.hold, march.qold, march.hout, march.qout):
        a.fill(0.0)


def _timed(setup: fv.Setup, steps: int, min_seconds: float, specialize: bool) -> tuple[int, float, float]:
    """Runs of ``steps`` full steps each from the release (March objects built before the clock starts)
    until ``min_seconds`` have passed: (cell updates, wall seconds, CPU seconds of this process)."""
    updates = 0
    wall = cpu = 0.0
    while wall < min_seconds:
        marches = [fv.March(setup, specialize) if specialize else fv.March(setup)
                   for _ in range(max(1, int(2e5 / (setup.n * steps))))]
        for m in marches:
            m.ist[K.ST_MAXSTEPS] = steps
            _prefault(m)
        w0, c0 = time.perf_counter(), time.process_time()
        for m in marches:
            try:
                m.advance_to(1e9)
            except sh.SolverError:
                pass                           # the step limit ends the run (no output step)
        wall += time.perf_counter() - w0
        cpu += time.process_time() - c0
        updates += sum(m.cell_updates for m in marches)
        assert all(m.steps == steps for m in marches)
    return updates, wall, cpu


def cell_steps(quick: bool) -> dict:
    print(f"1. bare kernel, every grid cell updated each step (window off), single thread ({_load()} before)")
    print("   dam break on the 35 deg plane, release over 90 % of the 30-long grid, from t = 0 to t = 2 (the")
    print("   grid stays ~95 % wet and moving); cell-steps = updated cells x full steps (KT: one SSP-RK2 step of")
    print("   two stages; NT: one pair of staggered steps); median over samples of >= 0.2 s each, the three")
    print("   sizes sampled in turn")
    print(f"{'scheme':>10} {'cells':>6} {'steps':>6} {'wet':>5} {'Mcell-steps/s':>14} {'(CPU time)':>11} {'spread':>12}")
    reps = 3 if quick else 9
    scene = _wet_scene(30.0)
    rates: dict = {}
    first_call = {}
    import inspect
    literal = "specialize" in inspect.signature(fv.March).parameters     # (older versions: no such option)
    for scheme, specialize in (("kt", False), ("nt", False)) + ((("kt", True), ("nt", True)) if literal else ()):
        label = scheme + "-literal" * specialize
        runs = []
        for n in (400, 1600, 6400):
            cells = int(round(n * 0.9))          # release length 27 of the 30-long bed
            setup = fv.build(scene, cells, fv.Options(scheme=scheme, window=False))
            probe = fv.March(setup, specialize) if specialize else fv.March(setup)
            t0 = time.perf_counter()
            probe.advance_to(1e-9)                # compile / load
            first_call.setdefault(label, time.perf_counter() - t0)
            probe.advance_to(T_CELL_STEPS)        # the steps to t = 2
            h, _ = probe.physical()
            runs.append((setup, probe.steps, float(np.mean(h > setup.options.h_dry)), [], []))
        # the samples of the three sizes interleaved (400, 1600, 6400, 400, ...): a slow phase of the
        # shared host then slows every size alike instead of one row
        for _ in range(reps):
            for setup, steps, _wet, wall, cpu in runs:
                u, w, c = _timed(setup, steps, 0.2, specialize)
                wall.append(u / w / 1e6)
                cpu.append(u / c / 1e6)
        for setup, steps, wet, wall, cpu in runs:
            rates[label, setup.n] = float(np.median(wall))
            rates[label + "-cpu", setup.n] = float(np.median(cpu))
            print(f"{label:>10} {setup.n:>6} {steps:>6} {wet:>5.2f} "
                  f"{np.median(wall):>14.1f} {np.median(cpu):>11.1f} {min(wall):>5.1f}-{max(wall):<5.1f}")
    print(f"   ({_load()} after; NT per staggered step: twice its figure)")
    print("   -literal: fv.March(setup, specialize=True), the driver compiled for this effect code alone (same")
    print("   bits; one compile per combination). First call (compile or cache load): "
          + ", ".join(f"{k} {v:.2f} s" for k, v in first_call.items()))
    kt = min(rates["kt", n] for n in (400, 1600, 6400))
    ktc = min(rates["kt-cpu", n] for n in (400, 1600, 6400))
    print(f"   kt target >= 25 M cell-steps/s at every size: wall clock {'met' if kt >= 25.0 else 'NOT met'} "
          f"(lowest {kt:.1f} M), CPU time {'met' if ktc >= 25.0 else 'NOT met'} (lowest {ktc:.1f} M), at load "
          f"{os.getloadavg()[0]:.2f} on {os.cpu_count()} cores (wall clock counts only on a quiet machine)")
    return rates


def pde_overhead() -> None:
    print(f"\n2. py-pde machinery against the bare kernel (cap_plane, 100 cells, t_end = 2, 101 outputs; "
          f"medians of 5; {_load()})")
    times = np.linspace(0.0, 2.0, 101)
    for scheme in ("kt", "nt"):
        eulerian.solve("cap_plane", 100, output_times=times, scheme=scheme)
        tp = []
        tb = []
        for _ in range(5):
            r = eulerian.solve("cap_plane", 100, output_times=times, scheme=scheme)
            tp.append(r.seconds)
            setup = fv.build(sh.load_scene("cap_plane"), 100, fv.Options(scheme=scheme))
            march = fv.March(setup)
            t0 = time.perf_counter()
            for t in times[1:]:
                march.advance_to(t)
                march.physical()
            tb.append(time.perf_counter() - t0)
        p, b = np.median(tp), np.median(tb)
        print(f"   {scheme}: solve() {p * 1e3:.1f} ms, bare kernel {b * 1e3:.1f} ms, overhead "
              f"{(p - b) * 1e3:.1f} ms = {(p - b) / 100 * 1e6:.0f} us per output ({r.info['steps']} steps)")


def compile_times() -> None:
    print(f"\n3. compile and cache-load times (fresh processes, a fresh numba cache directory; {_load()})")
    code = textwrap.dedent("""
        import time
        t0 = time.perf_counter()
        import eulerian
        from eulerian import _kernels as K
        t1 = time.perf_counter()
        eulerian.solve("cap_plane", 20, t_end=0.1, scheme="kt")
        t2 = time.perf_counter()
        n1 = len(K.advance.signatures)
        eulerian.solve("pluss87", 20, t_end=0.1, scheme="nt", limiter="mc")
        t3 = time.perf_counter()
        eulerian.solve("fig8", 20, t_end=0.1, scheme="kt", beta_gradient="none")
        t4 = time.perf_counter()
        print(f"{t1 - t0:.2f} {t2 - t1:.2f} {t3 - t2:.3f} {t4 - t3:.3f} {n1} {len(K.advance.signatures)}")
    """)
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache)
        for label in ("empty cache (compile)", "warm cache (load)"):
            out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                                 check=True).stdout.split()
            print(f"   {label:>22}: import {out[0]} s, first solve {out[1]} s; then, other scheme, limiter and "
                  f"effects: {out[2]} s, {out[3]} s (driver signatures {out[4]} -> {out[5]})")
    print("   The kernels take the effect code at run time: one compile covers every scheme, limiter and effect")
    print("   combination, so the cold compile above is what a CI run (empty cache) pays, once.")


def time_to_accuracy() -> None:
    print(f"\n4. time to L1(h) <= 1e-3 on the parabolic cap at t = 2: the coarsest grid of 40-400 cells that reaches "
          f"it, solve() median of 5 ({_load()})")
    scene = sh.load_scene("cap_plane")
    ex = sh.ParabolicCap.from_scene(scene)
    for scheme in ("kt", "nt"):
        for cells in (40, 50, 60, 70, 85, 100, 120, 140, 170, 200, 240, 280, 340, 400):
            r = eulerian.solve(scene, cells, output_times=[0.0, 2.0], scheme=scheme)
            dx = r.info["dx"]
            sub = 32
            xf = (np.arange(r.x.shape[1] * sub) + 0.5) * dx / sub
            he = ex.h(xf, 2.0).reshape(-1, sub).mean(axis=1)
            err = np.abs(r.h[-1] - he).sum() * dx
            if err <= 1e-3:
                t = float(np.median([eulerian.solve(scene, cells, output_times=[0.0, 2.0],
                                                    scheme=scheme).seconds for _ in range(5)]))
                print(f"   {scheme}: {cells} cells across the pile, L1 = {err:.2e}, {t * 1e3:.1f} ms "
                      f"({r.info['steps']} steps)")
                break
        else:
            print(f"   {scheme}: not reached by 400 cells (L1 = {err:.2e})")


def window_saving() -> None:
    print(f"\n5. the active window (100 cells; {_load()})")
    for name, kw in (("pluss87", {}), ("cap_plane", {"t_end": 4.0})):
        for scheme in ("kt", "nt"):
            a = eulerian.solve(name, 100, scheme=scheme, window=True, **kw)
            b = eulerian.solve(name, 100, scheme=scheme, window=False, **kw)
            ta = min(eulerian.solve(name, 100, scheme=scheme, window=True, **kw).seconds for _ in range(2))
            tb = min(eulerian.solve(name, 100, scheme=scheme, window=False, **kw).seconds for _ in range(2))
            same = np.array_equal(a.h, b.h)
            print(f"   {name:>9} {scheme}: cell updates {a.info['window_fraction'] * 100:.0f}% of the full "
                  f"grid, {ta * 1e3:.0f} ms vs {tb * 1e3:.0f} ms full, identical: {same}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    args = ap.parse_args()
    import numba
    print(f"bench_eulerian: {time.strftime('%Y-%m-%d %H:%M:%S UTC', time.gmtime())}, {os.cpu_count()} cores, "
          f"numba {numba.__version__}, {eulerian.__file__}")
    cell_steps(args.quick)
    pde_overhead()
    compile_times()
    time_to_accuracy()
    window_saving()


if __name__ == "__main__":
    main()
