"""Resolution ladders: observed order of convergence, Richardson extrapolation, work-precision.

A ladder is a sequence of runs whose resolution doubles from rung to rung (refinement ratio r = 2).
For a quantity q (a runout) converging as ``q_N = q* + C N^-p``, three consecutive rungs give the
observed order

    p = log(|q_N - q_{N/2}| / |q_{2N} - q_N|) / log r

and two rungs with an order give the Richardson estimate of the converged value

    q* ~ q_{2N} + (q_{2N} - q_N) / (r^p - 1),

whose distance from the finest rung estimates that rung's discretization error. :func:`analyse` reports
that distance with a safety factor (Roache's grid convergence index: 1.25 with an observed order) and with
the order at most 1, the order at which margins and bores converge; where no order is observed (the
changes oscillate, or do not fall) it does not extrapolate, and the error bar is Roache's for an assumed
order 1 (three times the last change), or three times the spread of the three finest rungs where the changes
do not fall. Against an exact solution the observed order comes from the errors themselves:
``p = log(e_N / e_{2N}) / log r``.

Everything here is plain arithmetic on sequences, independent of the solvers, and is unit-tested on
synthetic sequences with known limits and orders.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np

__all__ = [
    "doubling",
    "observed_order",
    "error_orders",
    "fitted_order",
    "richardson",
    "MIN_ORDER",
    "SAFETY_OBSERVED",
    "SAFETY_UNOBSERVED",
    "LadderAnalysis",
    "analyse",
    "seconds_to_tolerance",
]

#: Observed orders below this are not used for extrapolation (a ladder whose changes fall too slowly to be
#: in its asymptotic range: at p = 0.3 the Richardson distance is already 3.3 times the last change).
MIN_ORDER = 0.3


def doubling(base: int, rungs: int) -> list[int]:
    """The ladder ``base, 2 base, 4 base, ...`` with ``rungs`` entries."""
    if base < 1 or rungs < 1:
        raise ValueError(f"a ladder needs base >= 1 and rungs >= 1, got base = {base}, rungs = {rungs}")
    return [int(base) * 2 ** k for k in range(int(rungs))]


def _finite(x) -> bool:
    return x is not None and math.isfinite(x)


def observed_order(q_coarse: float, q_mid: float, q_fine: float, ratio: float = 2.0) -> float | None:
    """Observed order of three consecutive rungs, ``log(|q_mid - q_coarse| / |q_fine - q_mid|) / log r``.

    Returns None when it is not defined: a change that is zero, or changes of opposite sign (the
    sequence oscillates, so it is not yet in its asymptotic range).
    """
    if not (_finite(q_coarse) and _finite(q_mid) and _finite(q_fine)):
        return None
    d1 = q_mid - q_coarse
    d2 = q_fine - q_mid
    if d1 == 0.0 or d2 == 0.0 or (d1 > 0) != (d2 > 0):
        return None
    return math.log(abs(d1) / abs(d2)) / math.log(ratio)


def error_orders(errors: Sequence[float], ratio: float = 2.0) -> list[float | None]:
    """Observed order between consecutive rungs from errors against an exact answer, ``log(e_k/e_{k+1})/log r``.

    The first entry is None (no coarser rung); an entry is None where an error is zero or not finite.
    """
    out: list[float | None] = [None]
    for a, b in zip(errors[:-1], errors[1:]):
        if _finite(a) and _finite(b) and a > 0.0 and b > 0.0:
            out.append(math.log(a / b) / math.log(ratio))
        else:
            out.append(None)
    return out


def fitted_order(cells: Sequence[float], errors: Sequence[float]) -> float | None:
    """Least-squares slope p of ``log e = log C - p log N`` over the rungs with a positive finite error."""
    n = np.asarray(cells, dtype=float)
    e = np.asarray([np.nan if x is None else x for x in errors], dtype=float)
    ok = np.isfinite(e) & (e > 0) & np.isfinite(n) & (n > 0)
    if ok.sum() < 2:
        return None
    slope = np.polyfit(np.log(n[ok]), np.log(e[ok]), 1)[0]
    return float(-slope)


def richardson(q_coarse: float, q_fine: float, order: float, ratio: float = 2.0) -> float:
    """Richardson estimate of the converged value, ``q_fine + (q_fine - q_coarse) / (r^p - 1)``."""
    return q_fine + (q_fine - q_coarse) / (ratio ** order - 1.0)


#: Safety factors of the error estimate, as in Roache's grid convergence index (GCI): the Richardson distance
#: times 1.25 where three rungs show an order, and times 3 where the order is not observed.
SAFETY_OBSERVED = 1.25
SAFETY_UNOBSERVED = 3.0


@dataclass(frozen=True)
class LadderAnalysis:
    """What a ladder says about one quantity.

    Attributes
    ----------
    values : tuple
        The quantity per rung (None where the run failed).
    changes : tuple
        Change from the previous rung (None for the first rung or after a failed one).
    orders : tuple
        Observed order from the rung and the two before it (None where undefined).
    estimates : tuple
        Richardson estimate from the rung and the one before it, with the order observed at that rung
        (at most ``max_order``); None where no usable order was observed (no extrapolation then).
    order : float or None
        The order used for the final estimate (the finest observed order, at most ``max_order``; the
        ``fallback_order`` where none was observed).
    order_source : str
        ``"observed"``; ``"capped"`` (an observed order above ``max_order`` was used as ``max_order``);
        ``"oscillating"`` (the changes of the three finest rungs alternate in sign); ``"not converging"``
        (they have one sign but grow, or fall at an order below :data:`MIN_ORDER`, or one of them is 0);
        ``"assumed"`` (only two usable rungs); ``"constant"`` (the three finest values are equal: error 0);
        ``"none"`` (fewer). Without an observed order the ladder is not in its asymptotic range.
    converged : float or None
        The estimate of the converged value: Richardson's at the finest rung where an order was observed,
        else the finest value itself (no extrapolation without an order).
    error : float or None
        Estimated discretization error of the finest rung (see :func:`analyse`).
    richardson_error : float or None
        ``|converged - finest value|`` (the plain Richardson distance, without a safety factor; 0 where
        there was no extrapolation).
    spread : float or None
        Largest minus smallest value of the three finest usable rungs (None with fewer).
    """

    values: tuple
    changes: tuple
    orders: tuple
    estimates: tuple
    order: float | None
    order_source: str
    converged: float | None
    error: float | None
    richardson_error: float | None = None
    spread: float | None = None

    @property
    def finest(self) -> float | None:
        """The finest rung's value (the last one that did not fail)."""
        for v in reversed(self.values):
            if _finite(v):
                return v
        return None


def _usable(p) -> bool:
    return p is not None and p >= MIN_ORDER


def analyse(values: Sequence[float | None], ratio: float = 2.0, fallback_order: float = 1.0,
            max_order: float = 1.0, safety_observed: float = SAFETY_OBSERVED,
            safety_unobserved: float = SAFETY_UNOBSERVED) -> LadderAnalysis:
    """Analyse one quantity along a doubling ladder: changes, observed orders, converged value and error bar.

    The estimate is made at the finest rung with a change (``d``, from the rung before it):

    * an order observed on the three finest rungs, at least :data:`MIN_ORDER` (the changes have one sign
      and fall): Richardson's estimate with ``p = min(observed, max_order)``, and the error bar
      ``safety_observed |d| / (r^p - 1)`` (Roache's GCI, safety factor 1.25);
    * no usable order: the ladder is not in its asymptotic range and there is no order to extrapolate
      with, so the estimate is the finest value itself; the error bar is Roache's for an assumed order,
      ``safety_unobserved |d| / (r^fallback - 1)`` (3 |d| for order 1), where the changes of the three
      finest rungs alternate in sign (``"oscillating"``: the finest rung lies inside the oscillation) or
      where there are only two rungs (``"assumed"``); where they have one sign but do not fall at a usable
      order (``"not converging"``: they grow, or fall slower than MIN_ORDER, or one is 0), it is
      ``safety_unobserved`` times the spread of the three finest values, ``3 (|d1| + |d2|)``, which for a
      power law covers the true error down to an order of 0.21 (below that no short ladder can tell).

    Parameters
    ----------
    values : sequence of float or None
        The quantity at each rung, coarse to fine; None (or NaN) where a run failed.
    ratio : float
        Refinement ratio between rungs (2 for a doubling ladder).
    fallback_order : float
        Order assumed where none was observed (the schemes' order at a margin: 1).
    max_order : float
        The extrapolation and the error bar use at most this order. Default 1: the quantities the harness
        ladders (margins, volume quantiles of a deposit with margins and bores) converge at first order
        at best, whatever the schemes' order in smooth flow; an observed order above it (a lucky triplet)
        would make the error bar optimistic. Reported as ``order_source = "capped"``; the observed orders
        themselves are kept in ``orders``.
    safety_observed, safety_unobserved : float
        The safety factors (:data:`SAFETY_OBSERVED`, :data:`SAFETY_UNOBSERVED`).
    """
    vals = [v if _finite(v) else None for v in values]
    n = len(vals)
    changes: list[float | None] = [None] * n
    orders: list[float | None] = [None] * n
    estimates: list[float | None] = [None] * n
    for k in range(1, n):
        if vals[k] is not None and vals[k - 1] is not None:
            changes[k] = vals[k] - vals[k - 1]
        if k >= 2 and all(vals[j] is not None for j in (k - 2, k - 1, k)):
            orders[k] = observed_order(vals[k - 2], vals[k - 1], vals[k], ratio)
        if changes[k] is not None and _usable(orders[k]):
            estimates[k] = richardson(vals[k - 1], vals[k], min(orders[k], max_order), ratio)
    # the finest rung with a change
    last = max((k for k in range(n) if changes[k] is not None), default=None)
    if last is None:
        return LadderAnalysis(tuple(vals), tuple(changes), tuple(orders), tuple(estimates), None, "none",
                              None, None)
    d = abs(changes[last])
    fine = vals[last]
    triplet = last >= 2 and vals[last - 2] is not None
    spread = (max(vals[last - 2:last + 1]) - min(vals[last - 2:last + 1])) if triplet else None
    p = orders[last]
    if triplet and spread == 0.0:
        # the three finest rungs agree exactly (a quantity that has stopped changing)
        return LadderAnalysis(tuple(vals), tuple(changes), tuple(orders), tuple(estimates), None, "constant", fine,
                              0.0, 0.0, 0.0)
    if _usable(p):
        source = "capped" if p > max_order + 1e-9 else "observed"
        p_used = min(p, max_order)
        conv = estimates[last]
        err = safety_observed * d / (ratio ** p_used - 1.0)
    else:
        p_used = fallback_order
        conv = fine
        err = safety_unobserved * d / (ratio ** fallback_order - 1.0)
        if not triplet:
            source = "assumed"
        elif changes[last - 1] * changes[last] < 0.0:
            source = "oscillating"
        else:
            source = "not converging"
            err = max(err, safety_unobserved * spread)
    return LadderAnalysis(tuple(vals), tuple(changes), tuple(orders), tuple(estimates), p_used, source, conv, err,
                          abs(conv - fine), spread)


#: extrapolate a work-precision line at most this factor in error beyond the finest rung
EXTRAPOLATION_REACH = 10.0


def seconds_to_tolerance(errors: Sequence[float | None], seconds: Sequence[float | None],
                         tol: float) -> tuple[float | None, str]:
    """Wall seconds needed for an error ``tol``, from a work-precision sequence (log-log interpolation).

    Parameters
    ----------
    errors, seconds : sequences
        Error and wall time per rung (coarse to fine); entries that are None, non-finite or not positive
        are skipped.
    tol : float
        Target error (same units as ``errors``).

    Returns
    -------
    (seconds, how) : tuple
        ``how`` is ``"measured"`` (a rung already reaches ``tol``: the cheapest such rung's seconds
        when no coarser rung brackets it), ``"interpolated"`` (between two rungs, log-log),
        ``"extrapolated"`` (beyond the finest rung along the slope of the last two, at most
        :data:`EXTRAPOLATION_REACH` times below the finest rung's error), ``"out of reach"`` (seconds
        None: farther than that) or ``"unknown"`` (seconds None: fewer than two usable rungs, or errors
        not decreasing).
    """
    pts = [(float(e), float(s)) for e, s in zip(errors, seconds)
           if _finite(e) and _finite(s) and e > 0.0 and s > 0.0]
    if not pts:
        return None, "unknown"
    # the first rung reaching the tolerance
    for k, (e, s) in enumerate(pts):
        if e <= tol:
            if k == 0:
                return s, "measured"
            e0, s0 = pts[k - 1]
            if e0 > e:
                w = math.log(e0 / tol) / math.log(e0 / e)
                return math.exp(math.log(s0) + w * math.log(s / s0)), "interpolated"
            return s, "measured"
    if len(pts) < 2:
        return None, "unknown"
    (e0, s0), (e1, s1) = pts[-2], pts[-1]
    if not (e1 < e0) or not (s1 > s0):
        return None, "unknown"
    if tol * EXTRAPOLATION_REACH < e1:
        return None, "out of reach"
    w = math.log(e1 / tol) / math.log(e0 / e1)
    return math.exp(math.log(s1) + w * math.log(s1 / s0)), "extrapolated"
