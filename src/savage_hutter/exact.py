"""Exact solutions of Eqs. (2)-(3) of HSN89 used to verify both solvers (NOTES.md).

* :class:`ParabolicCap`: the similarity solution on a plane, Eqs. (14)-(17) with zeta and K constant,
  in closed form (t as a function of the half-length g, inverted numerically).
* :class:`DamBreak`: the dam break on an inclined plane with Coulomb friction of Mangeney, Heinrich &
  Roche (2000), Pure Appl. Geophys. 157, 1081-1096.

Both are dimensionless and take ``beta = eps K cos zeta`` and ``m = sin zeta - tan delta cos zeta``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .effects import CoulombFriction, EarthPressure, build_effects, find_effect

__all__ = ["ParabolicCap", "DamBreak"]


def _plane_constants(scene):
    """(zeta, m, beta) of a scene on a plane with constant friction, for the exact solutions."""
    if scene.bed.kind != "plane":
        raise ValueError(f"{scene.source}: the exact solutions need a plane bed, got {scene.bed.kind!r}")
    effects = build_effects(scene)
    fr = find_effect(effects, CoulombFriction)
    if fr is None:
        raise ValueError(f"{scene.source}: the exact solutions need constant Coulomb friction")
    ep = find_effect(effects, EarthPressure)
    zeta = float(scene.bed.zeta_nodes[0])
    m = math.sin(zeta) - fr.mu * math.cos(zeta)
    # spreading (du/dxi >= 0 everywhere): the active coefficient
    k = ep.k_act if ep is not None else 0.0
    return zeta, m, scene.eps * k * math.cos(zeta), fr.mu


@dataclass(frozen=True)
class ParabolicCap:
    """Parabolic cap on a plane, released with half-length ``g0``, centre ``x00``, velocity ``u00``.

    ``h = (A/g)(1 - eta^2/g^2)``, ``u = u0 + (dg/dt / g) eta``, ``eta = xi - x0`` with
    ``x0 = x00 + u00 t + m t^2/2`` and ``t(g) = [sqrt(g (g - g0)) + g0 ln((sqrt g + sqrt(g - g0))/sqrt g0)]/sqrt c``,
    ``c = 4 beta A / g0``. Exact while the whole pile moves downslope (u >= 0, so sgn(u) = 1
    everywhere) or for a frictionless bed; see :meth:`valid`.
    """

    g0: float
    A: float
    beta: float
    m: float
    x00: float = 0.0
    u00: float = 0.0
    frictionless: bool = False

    @classmethod
    def from_scene(cls, scene) -> "ParabolicCap":
        """The exact solution for a scene with a ``cap`` release on a ``plane`` bed."""
        if scene.release.shape != "cap":
            raise ValueError(f"{scene.source}: the parabolic-cap solution needs a cap release")
        _, m, beta, mu = _plane_constants(scene)
        r = scene.release
        g0 = 0.5 * r.length
        return cls(g0, r.height * g0, beta, m, r.centre, r.velocity, mu == 0.0)

    @property
    def c(self) -> float:
        return 4.0 * self.beta * self.A / self.g0

    @property
    def volume(self) -> float:
        """Volume 4A/3 (conserved)."""
        return 4.0 * self.A / 3.0

    def time_of(self, g):
        """t(g), the closed form of NOTES.md."""
        g = np.asarray(g, dtype=float)
        d = np.sqrt(np.maximum(g - self.g0, 0.0))
        return (np.sqrt(g) * d + self.g0 * np.log((np.sqrt(g) + d) / math.sqrt(self.g0))) / math.sqrt(self.c)

    def g(self, t):
        """Half-length g(t), inverting :meth:`time_of` (to about 1e-14 relative)."""
        from scipy.optimize import brentq  # lazily: importing scipy.optimize costs ~1-1.5 s (the CLIs' start)

        ts = np.atleast_1d(np.asarray(t, dtype=float))
        out = np.empty_like(ts)
        for i, ti in enumerate(ts):
            if ti <= 0.0 or self.beta == 0.0:
                out[i] = self.g0
                continue
            hi = self.g0 + self.c * ti * ti / (4.0 * self.g0) + 1e-12  # g'' <= g''(0) = c/(2 g0)
            lo = max(self.g0, math.sqrt(self.c) * ti - self.g0 * (1.0 + math.log(4.0 * hi / self.g0)))
            if self.time_of(lo) > ti:
                lo = self.g0
            out[i] = brentq(lambda g: float(self.time_of(g)) - ti, lo, hi, xtol=1e-15, rtol=1e-15, maxiter=200)
        return out if np.ndim(t) else float(out[0])

    def dg_dt(self, t):
        """f = dg/dt = sqrt(c (1 - g0/g))."""
        g = self.g(t)
        return np.sqrt(self.c * np.maximum(1.0 - self.g0 / g, 0.0))

    def x0(self, t):
        """Centre of mass, Eq. (14)-(15) on a plane."""
        t = np.asarray(t, dtype=float)
        return self.x00 + self.u00 * t + 0.5 * self.m * t * t

    def u0(self, t):
        return self.u00 + self.m * np.asarray(t, dtype=float)

    def front(self, t):
        return self.x0(t) + self.g(t)

    def rear(self, t):
        return self.x0(t) - self.g(t)

    def h(self, xi, t: float):
        """Thickness at positions ``xi`` and one time ``t``."""
        g = self.g(t)
        eta = (np.asarray(xi, dtype=float) - self.x0(t)) / g
        return np.where(np.abs(eta) < 1.0, self.A / g * (1.0 - eta * eta), 0.0)

    def u(self, xi, t: float):
        """Velocity (defined inside the pile; extended linearly outside)."""
        g = self.g(t)
        return self.u0(t) + self.dg_dt(t) / g * (np.asarray(xi, dtype=float) - self.x0(t))

    def valid(self, t: float) -> bool:
        """True while the solution is exact up to ``t``: frictionless, or the rear never moved upslope.

        The rear velocity ``u0 - dg/dt`` is ``u00 + int_0^t (m - g'') dt``; with ``g''`` decreasing,
        the minimum over [0, t] is at an end, so checking both ends suffices.
        """
        if self.frictionless:
            return True
        return bool(self.u00 >= 0.0 and self.u0(t) - self.dg_dt(t) >= -1e-12)


@dataclass(frozen=True)
class DamBreak:
    """Dam break on an inclined plane with Coulomb friction (Mangeney et al. 2000).

    A reservoir of depth ``h0`` behind ``x_dam``, dry ahead, released from rest. With
    ``X = xi - x_dam - m t^2/2`` and ``c0 = sqrt(beta h0)``:
    ``h = h0, u = m t`` for ``X < -c0 t``; ``h = (2 c0 - X/t)^2/(9 beta)``, ``u = 2/3 (c0 + X/t) + m t`` in the
    fan; dry for ``X > 2 c0 t`` (front at ``x_dam + 2 c0 t + m t^2/2``). For a reservoir of length
    ``length`` (a box release) it holds for ``X >= -c0 t`` until ``t = length / (2 c0)``.
    """

    h0: float
    beta: float
    m: float
    x_dam: float = 0.0
    length: float = math.inf

    @classmethod
    def from_scene(cls, scene) -> "DamBreak":
        """The dam break at the front of a ``box`` release on a ``plane`` bed (m > 0 needed)."""
        if scene.release.shape != "box":
            raise ValueError(f"{scene.source}: the dam-break solution needs a box release")
        _, m, beta, _ = _plane_constants(scene)
        if m <= 0.0:
            raise ValueError(f"{scene.source}: the dam-break solution needs a slope steeper than delta")
        r = scene.release
        return cls(r.height, beta, m, r.front, r.length)

    @property
    def c0(self) -> float:
        return math.sqrt(self.beta * self.h0)

    @property
    def t_valid(self) -> float:
        """Until when the solution holds for X >= -c0 t with a finite reservoir."""
        return self.length / (2.0 * self.c0)

    def front(self, t):
        t = np.asarray(t, dtype=float)
        return self.x_dam + 2.0 * self.c0 * t + 0.5 * self.m * t * t

    def _X(self, xi, t):
        return np.asarray(xi, dtype=float) - self.x_dam - 0.5 * self.m * t * t

    def h(self, xi, t: float):
        X = self._X(xi, t)
        c0 = self.c0
        if t <= 0.0:
            return np.where(X <= 0.0, self.h0, 0.0)
        fan = (2.0 * c0 - X / t) ** 2 / (9.0 * self.beta)
        return np.where(X < -c0 * t, self.h0, np.where(X <= 2.0 * c0 * t, fan, 0.0))

    def u(self, xi, t: float):
        """Velocity (0 where dry)."""
        X = self._X(xi, t)
        c0 = self.c0
        if t <= 0.0:
            return np.zeros_like(X)
        fan = 2.0 / 3.0 * (c0 + X / t) + self.m * t
        return np.where(X < -c0 * t, self.m * t, np.where(X <= 2.0 * c0 * t, fan, 0.0))
