"""Ladder maths on synthetic sequences with known limits and orders (comparisons.ladder)."""

from __future__ import annotations

import math

import pytest

from comparisons import ladder


def _sequence(limit, c, p, cells):
    return [limit + c * n ** (-p) for n in cells]


def test_doubling():
    assert ladder.doubling(25, 4) == [25, 50, 100, 200]
    with pytest.raises(ValueError):
        ladder.doubling(0, 3)


def test_an_order_above_one_is_capped_and_the_estimate_stays_conservative():
    cells = ladder.doubling(10, 5)
    q = _sequence(7.25, 3.0, 3.0, cells)
    a = ladder.analyse(q)  # max_order = 1: the margins' order
    assert a.orders[-1] == pytest.approx(3.0)
    assert a.order_source == "capped" and a.order == 1.0
    d = q[-1] - q[-2]
    assert a.converged == pytest.approx(q[-1] + d)
    assert a.richardson_error == pytest.approx(abs(d))
    assert a.error == pytest.approx(1.25 * abs(d))
    assert a.error >= abs(q[-1] - 7.25)  # never optimistic
    assert ladder.analyse(q, max_order=4.0).converged == pytest.approx(7.25)


@pytest.mark.parametrize("p, max_order", [(0.5, 1.0), (1.0, 1.0), (2.0, 2.0)])
@pytest.mark.parametrize("c", [3.0, -0.7])
def test_observed_order_and_richardson_recover_the_limit(p, max_order, c):
    cells = ladder.doubling(10, 5)
    q = _sequence(7.25, c, p, cells)
    assert ladder.observed_order(*q[-3:]) == pytest.approx(p, rel=1e-10)
    a = ladder.analyse(q, max_order=max_order)
    assert a.order_source == "observed"
    assert a.order == pytest.approx(p, rel=1e-10)
    assert a.converged == pytest.approx(7.25, rel=1e-12, abs=1e-12)
    # the Richardson distance is the finest rung's true error; the error bar is 1.25 times it (Roache's GCI)
    assert a.richardson_error == pytest.approx(abs(q[-1] - 7.25), rel=1e-8)
    assert a.error == pytest.approx(1.25 * abs(q[-1] - 7.25), rel=1e-8)
    assert a.changes[0] is None and a.orders[0] is None and a.orders[1] is None
    assert a.changes[2] == pytest.approx(q[2] - q[1])
    assert a.spread == pytest.approx(max(q[-3:]) - min(q[-3:]))


def test_the_error_bar_covers_the_true_error_of_a_power_law():
    """q_N = q* + C N^-p: whatever the order from 0.25 up, the error bar of the finest rung is at least its
    true error |C N^-p| (below 0.3 no order is used and the bar is 3 (4^p - 1) |C N^-p|, which stays above it
    down to p = 0.21; slower than that, no ladder of this length can tell)."""
    for p in (0.25, 0.3, 0.45, 0.7, 1.0, 1.3, 2.0, 3.0, 4.0):
        for c in (-10.0, -0.01, 0.5, 7.0):
            for base in (4, 25, 200):
                q = _sequence(1.0, c, p, ladder.doubling(base, 4))
                a = ladder.analyse(q)
                assert a.error >= abs(q[-1] - 1.0) * (1 - 1e-9), (p, c, base, a)


def test_oscillating_changes_give_no_order_and_no_extrapolation():
    q = [1.0, 1.2, 1.1, 1.15]
    assert ladder.observed_order(*q[:3]) is None
    a = ladder.analyse(q, fallback_order=1.0)
    assert a.orders[2] is None and a.orders[3] is None and a.estimates[3] is None
    assert a.order_source == "oscillating" and a.order == 1.0
    assert a.converged == 1.15 and a.richardson_error == 0.0
    assert a.spread == pytest.approx(0.1)
    assert a.error == pytest.approx(3 * 0.05)  # Roache's 3 |d| for an assumed order 1


def test_growing_changes_give_no_order():
    """Changes that grow (the pluss87 Eulerian front over 100-200-400 cells: -1.2, -1.8 mm) are not a
    converging ladder: no order, no extrapolation, 3 x the spread."""
    q = [1519.20, 1518.03, 1516.19]
    assert ladder.observed_order(*q) < 0
    a = ladder.analyse(q)
    assert a.order_source == "not converging"
    assert a.converged == 1516.19
    assert a.error == pytest.approx(3 * (1519.20 - 1516.19))


def test_an_order_below_the_minimum_is_not_used():
    q = _sequence(2.0, 1.0, 0.2, ladder.doubling(10, 4))
    a = ladder.analyse(q)
    assert a.orders[-1] == pytest.approx(0.2) and a.order_source == "not converging"
    assert a.converged == q[-1] and a.error == pytest.approx(3 * (q[-3] - q[-1]))


def test_two_rungs_assume_order_one_with_the_factor_three():
    a = ladder.analyse([1.0, 1.3])
    assert a.order_source == "assumed" and a.order == 1.0
    assert a.converged == 1.3 and a.error == pytest.approx(0.9) and a.spread is None


def test_a_last_change_of_zero_after_one_that_is_not_has_no_order():
    a = ladder.analyse([1.0, 1.4, 1.4])
    assert a.order_source == "not converging" and a.error == pytest.approx(3 * 0.4)
    b = ladder.analyse([1.0, 1.4, 1.4, 1.4])
    assert b.order_source == "constant" and b.error == 0.0 and b.converged == 1.4


def test_the_harness_rungs_of_the_pluss87_eulerian_front_cover_its_finer_runs():
    """Measured (session 11, NT minmod, h_front = 1e-4 H; mm from the run-out zone start): the front at
    100 / 200 / 400 cells, the harness's finest rungs, and at 800 - 6400 cells (changes that grow, then
    turn). The old estimate (order 1 assumed, no factor) was 1514.4 +/- 1.8 mm; the 3200- and 6400-cell
    fronts are at 1522.0 and 1520.7."""
    harness = [1519.20, 1518.03, 1516.19]
    finer = [1517.91, 1520.18, 1522.00, 1520.69]
    a = ladder.analyse(harness)
    assert a.order_source == "not converging"
    assert all(abs(v - a.converged) <= a.error for v in finer)
    # its 1 % volume point oscillates (100 cells stop 0.8 s earlier); 3 x the last change covers the finer rungs
    # to 3200 cells (the 6400-cell one, 399.2, lies 0.3 mm beyond it)
    q1 = ladder.analyse([416.70, 401.94, 403.15])
    assert q1.order_source == "oscillating" and q1.error == pytest.approx(3 * 1.21)
    assert all(abs(v - q1.converged) <= q1.error for v in [401.97, 400.53, 399.88])


def test_zero_change_has_no_order():
    assert ladder.observed_order(1.0, 1.0, 1.0) is None
    assert ladder.observed_order(1.0, 2.0, 2.0) is None


def test_failed_rungs_are_skipped():
    cells = ladder.doubling(10, 5)
    q = _sequence(2.0, 1.0, 1.0, cells)
    q[0] = None
    q[1] = float("nan")
    a = ladder.analyse(q)
    assert a.values[1] is None
    assert a.changes[1] is None and a.changes[2] is None
    assert a.orders[4] == pytest.approx(1.0)
    assert a.converged == pytest.approx(2.0)
    assert a.finest == q[-1]


def test_failed_finest_rung_falls_back_to_the_last_good_one():
    q = _sequence(2.0, 1.0, 2.0, ladder.doubling(10, 4))
    q[-1] = None
    a = ladder.analyse(q, max_order=2.0)
    assert a.order == pytest.approx(2.0)
    assert a.converged == pytest.approx(2.0)
    assert a.finest == q[2]


def test_single_rung_gives_no_estimate():
    a = ladder.analyse([3.0])
    assert a.converged is None and a.error is None and a.order_source == "none"


def test_error_orders_and_fit():
    cells = ladder.doubling(20, 4)
    e = [5.0 * n ** -1.5 for n in cells]
    orders = ladder.error_orders(e)
    assert orders[0] is None
    assert all(o == pytest.approx(1.5) for o in orders[1:])
    assert ladder.fitted_order(cells, e) == pytest.approx(1.5)
    assert ladder.error_orders([1.0, 0.0])[1] is None
    assert ladder.fitted_order([1, 2], [1.0, None]) is None


def test_seconds_to_tolerance():
    # seconds grow as N^2, errors fall as N^-1: s = 1e-4 N^2, e = 1/N
    cells = [10, 20, 40, 80]
    e = [1.0 / n for n in cells]
    s = [1e-4 * n * n for n in cells]
    # reached between rungs: log-log interpolation is exact for a power law
    sec, how = ladder.seconds_to_tolerance(e, s, 1.0 / 30)
    assert how == "interpolated" and sec == pytest.approx(1e-4 * 900)
    # beyond the finest rung, within reach of the extrapolation
    sec, how = ladder.seconds_to_tolerance(e, s, 1.0 / 400)
    assert how == "extrapolated" and sec == pytest.approx(1e-4 * 400 ** 2)
    # too far beyond it
    assert ladder.seconds_to_tolerance(e, s, 1.0 / 1000) == (None, "out of reach")
    # already reached by the coarsest rung
    sec, how = ladder.seconds_to_tolerance(e, s, 0.5)
    assert how == "measured" and sec == pytest.approx(0.01)
    # errors that do not fall: no estimate
    assert ladder.seconds_to_tolerance([0.1, 0.2], [1.0, 2.0], 0.01) == (None, "unknown")
    assert ladder.seconds_to_tolerance([None, 0.2], [1.0, 2.0], 0.01) == (None, "unknown")
    assert math.isclose(ladder.seconds_to_tolerance([0.2, 0.0, 0.1], [1.0, 2.0, 4.0], 0.15)[0],
                        math.exp(math.log(1.0) + math.log(0.2 / 0.15) / math.log(2.0) * math.log(4.0)))
