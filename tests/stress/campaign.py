"""A fuzz campaign: many random scenes for one configuration, beyond the few examples CI runs.

    python -m tests.stress.campaign eulerian-kt --examples 300 --seed 902
    python -m tests.stress.campaign lagrangian-dissipative --examples 50 --seed 1 --cells 16-24

The scenes are :func:`tests.stress.test_fuzz.scenes` (random valid beds, materials, releases and effects)
and each is checked by :func:`tests.stress.test_fuzz.fuzz_one`, with every invariant of the fuzz, at a
resolution drawn from ``--cells`` (default the fuzz's ``MIN_CELLS``-24, where its energy bound is
calibrated), after one untimed run that compiles the kernels (:func:`tests.stress.test_fuzz.warm_up`). The campaign stops at the first failure;
hypothesis then shrinks it and prints the smallest failing scene (its dict and cells), which is what goes
into ``REGRESSIONS`` (with a ``KNOWN_BUGS`` entry if it is not fixed at once). A seed makes a campaign repeatable on the same code. The exit status is 0
when every example passed, 1 on a failure, 2 on a bad argument.

Regression scenes are not drawn again here (they run in ``test_fuzz_regression``); known-bug families
can come back as new variants: check a find against ``KNOWN_BUGS`` with ``python -m tests.stress.sweep``.
"""
from __future__ import annotations

import argparse
import contextlib
import io
import sys
import time
import traceback

from hypothesis import HealthCheck, given, seed, settings
from hypothesis import strategies as st

from tests.stress import test_fuzz as F
from tests.stress.sweep import known_config


def campaign(cid: str, examples: int, rng_seed: int, cells=(F.MIN_CELLS, 24), out=None) -> bool:
    """Run one campaign; True when every example passed. A failure's shrunk example is printed."""
    out = out or sys.stdout
    _, solver, options, energy = {c[0]: c for c in F.FUZZ_CONFIGS}[cid]
    count = [0]

    def run(data, cells):
        count[0] += 1
        with contextlib.redirect_stdout(io.StringIO()):
            F.fuzz_one(solver, data, cells, options, energy)

    test = settings(max_examples=examples, deadline=None, database=None, derandomize=False,
                    suppress_health_check=list(HealthCheck), print_blob=True)(
        given(data=F.scenes(), cells=st.integers(*cells))(run))
    test = seed(rng_seed)(test)
    F.warm_up(solver, options)  # the kernels compiled before the first timed run
    t0 = time.perf_counter()
    try:
        test()
    except Exception:  # noqa: BLE001 - the shrunk failure is the campaign's result
        print(f"campaign {cid} (seed {rng_seed}): FAILED after {count[0]} runs, {time.perf_counter() - t0:.0f} s",
              file=out, flush=True)
        traceback.print_exc(file=out)
        return False
    print(f"campaign {cid} (seed {rng_seed}): {count[0]} runs passed in {time.perf_counter() - t0:.0f} s", file=out,
          flush=True)
    return True


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m tests.stress.campaign", description=__doc__.splitlines()[0])
    p.add_argument("config", help="a fuzz configuration: " + ", ".join(c[0] for c in F.FUZZ_CONFIGS))
    p.add_argument("--examples", default="100", help="random scenes to try (default: %(default)s)")
    p.add_argument("--seed", default="0", help="hypothesis's seed (default: %(default)s)")
    p.add_argument("--cells", default=f"{F.MIN_CELLS}-24", help="a range lo-hi of resolutions (default: %(default)s)")
    a = p.parse_args(argv)
    if not known_config("campaign", a.config):
        return 2
    try:
        examples, rng_seed = int(a.examples), int(a.seed)
        lo, hi = (int(v) for v in a.cells.split("-"))
    except ValueError:
        print(f"campaign: --examples and --seed take integers and --cells a range lo-hi, got {a.examples!r}, "
              f"{a.seed!r}, {a.cells!r}", file=sys.stderr)
        return 2
    if examples < 1 or not 2 <= lo <= hi:
        print(f"campaign: --examples must be >= 1 and --cells a range lo-hi with 2 <= lo <= hi, got {examples}, "
              f"{a.cells!r}", file=sys.stderr)
        return 2
    return 0 if campaign(a.config, examples, rng_seed, (lo, hi)) else 1


if __name__ == "__main__":
    sys.exit(main())
