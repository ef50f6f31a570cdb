"""Run the fuzz regression scenes at every resolution of the fuzz's range, for one configuration.

    python -m tests.stress.sweep eulerian-kt            # every scene, 16-24 cells (the fuzz's range)
    python -m tests.stress.sweep lagrangian box-slump,arc-threshold-cap --cells 8-32
    python -m tests.stress.sweep lagrangian-dissipative plane-box-drag-head --cells 8,12,14,16-24,28,32,40,48

Each regression scene in :data:`tests.stress.test_fuzz.REGRESSIONS` is kept at the one resolution at
which a campaign found it. The fuzz itself draws the resolution from ``MIN_CELLS``-24, so a scene that
passes at its own resolution can fail at another. (Below ``MIN_CELLS``, with ``--cells``, the energy bound
is not the suite's calibrated one: session 9 found KT's ``box-slump`` failing at 14 cells and NT's
``arc-threshold-cap-rear`` at 10, and recorded neither.) This runs :func:`tests.stress.test_fuzz.fuzz_one`, with every
invariant, at each resolution and prints one line per scene: ``XFAIL`` where the scene is a known bug of
the configuration, whether its own resolution passes, and the resolutions that fail. It is a tool for
finding regression cases, not a test (the known-bug scenes fail at many resolutions). The exit status is
1 when a scene outside ``KNOWN_BUGS`` fails at some resolution, else 0.
"""
from __future__ import annotations

import argparse
import contextlib
import io
import sys

from tests.stress import test_fuzz as F


def sweep(cid: str, cases=None, cells=range(F.MIN_CELLS, 25), out=sys.stdout) -> list[tuple[str, list[int]]]:
    """Returns [(case, failing resolutions)] for the scenes outside KNOWN_BUGS that fail somewhere."""
    _, solver, options, energy = {c[0]: c for c in F.FUZZ_CONFIGS}[cid]
    new = []
    for case in cases or list(F.REGRESSIONS):
        data, own = F.REGRESSIONS[case]
        bad = []
        for n in cells:
            try:
                with contextlib.redirect_stdout(io.StringIO()):
                    F.fuzz_one(solver, data, n, options, energy)
            except AssertionError:
                bad.append(n)
        known = (cid, case) in F.KNOWN_BUGS
        own_ok = "FAIL" if own in bad else ("ok  " if own in cells else "-   ")
        print(f"{'XFAIL' if known else '     '} {case:36s} own {own:3d} {own_ok} fails at {bad}", file=out,
              flush=True)
        if bad and not known:
            new.append((case, bad))
    return new


def known_config(prog: str, cid: str) -> bool:
    """Whether ``cid`` is a fuzz configuration; if not, one line on stderr naming the known ones."""
    configs = [c[0] for c in F.FUZZ_CONFIGS]
    if cid not in configs:
        print(f"{prog}: unknown configuration {cid!r}; one of {', '.join(configs)}", file=sys.stderr)
        return False
    return True


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m tests.stress.sweep", description=__doc__.splitlines()[0])
    p.add_argument("config", help="a fuzz configuration: " + ", ".join(c[0] for c in F.FUZZ_CONFIGS))
    p.add_argument("cases", nargs="?", default=None, help="comma-separated regression scenes (default: all)")
    p.add_argument("--cells", default=f"{F.MIN_CELLS}-24", help="resolutions and ranges, comma-separated: 8,12,16-24 (default: %(default)s)")
    a = p.parse_args(argv)
    if not known_config("sweep", a.config):
        return 2
    cells = []  # a comma-separated list of resolutions and ranges lo-hi: 8,12,16-24,32
    for item in a.cells.split(","):
        lo, _, hi = item.partition("-")
        cells.extend(range(int(lo), int(hi or lo) + 1))
    cases = a.cases.split(",") if a.cases else None
    unknown = [c for c in cases or [] if c not in F.REGRESSIONS]
    if unknown:
        print(f"sweep: unknown regression scene(s) {', '.join(unknown)}", file=sys.stderr)
        return 2
    return 1 if sweep(a.config, cases, cells) else 0


if __name__ == "__main__":
    sys.exit(main())
