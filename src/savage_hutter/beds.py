"""Bed geometry: inclination zeta(xi) and curvature lambda*kappa(xi) along the bed, Fig. 1 of HSN89.

Every bed of the package (plane, chute, arc, profile) is one shape: the inclination angle zeta is
continuous and piecewise linear in the dimensionless arc length xi, so the scaled curvature
lambda*kappa = -d zeta / d xi is piecewise constant (kappa > 0 where the bed is concave, zeta decreasing
downstream). This one representation gives exact bed drawings (zeta linear in xi integrates in closed
form) and lets every solver treat every bed the same way.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["Bed", "plane_bed", "chute_bed", "arc_bed", "profile_bed"]


@dataclass(frozen=True, eq=False)
class Bed:
    """A bed whose inclination is continuous and piecewise linear in arc length (dimensionless).

    Parameters
    ----------
    kind : str
        ``"plane"``, ``"chute"``, ``"arc"`` or ``"profile"``.
    s : ndarray
        Break points in dimensionless arc length, strictly increasing, ``s[0] = 0``; ``s[-1]`` is the
        bed end.
    zeta_nodes : ndarray
        Inclination angle (radians, positive downhill) at the break points.
    params : dict
        The defining parameters, for reports (SI or dimensionless as in the scene).
    """

    kind: str
    s: np.ndarray
    zeta_nodes: np.ndarray
    params: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        s = np.asarray(self.s, dtype=float)
        z = np.asarray(self.zeta_nodes, dtype=float)
        if s.ndim != 1 or s.shape != z.shape or s.size < 2:
            raise ValueError("bed break points and angles must be 1-d arrays of equal length >= 2")
        if np.any(np.diff(s) <= 0):
            raise ValueError("bed break points must increase strictly")
        s.setflags(write=False)
        z.setflags(write=False)
        object.__setattr__(self, "s", s)
        object.__setattr__(self, "zeta_nodes", z)
        # lambda*kappa on each segment: -d zeta / d xi
        lk = -np.diff(z) / np.diff(s)
        lk.setflags(write=False)
        object.__setattr__(self, "_lam_kappa_segments", lk)

    # ------------------------------------------------------------------ geometry
    @property
    def start(self) -> float:
        """Dimensionless arc length of the top of the bed (always 0)."""
        return float(self.s[0])

    @property
    def end(self) -> float:
        """Dimensionless arc length of the lower end of the bed."""
        return float(self.s[-1])

    @property
    def lam_kappa_segments(self) -> np.ndarray:
        """lambda*kappa on each segment between break points (read-only)."""
        return self._lam_kappa_segments  # type: ignore[attr-defined]

    @property
    def has_curvature(self) -> bool:
        """True where some segment is curved (a plane bed has none)."""
        return bool(np.any(self.lam_kappa_segments != 0.0))

    def zeta(self, xi):
        """Inclination angle zeta(xi) in radians; constant continuation beyond the ends."""
        return np.interp(xi, self.s, self.zeta_nodes)

    def lam_kappa(self, xi):
        """Scaled curvature lambda*kappa(xi) = -d zeta/d xi (= L/R on a circular arc); 0 beyond the ends.

        At a break point the value of the segment downstream of it is returned.
        """
        x = np.asarray(xi, dtype=float)
        idx = np.searchsorted(self.s, x, side="right") - 1
        inside = (idx >= 0) & (idx < self.lam_kappa_segments.size)
        out = np.where(inside, self.lam_kappa_segments[np.clip(idx, 0, self.lam_kappa_segments.size - 1)], 0.0)
        return out if out.ndim else float(out)

    def dzeta_dxi(self, xi):
        """d zeta / d xi = -lambda*kappa."""
        return -self.lam_kappa(xi)

    def xy(self, xi):
        """The bed drawn in the plane: horizontal distance X and elevation Z at arc length xi.

        Both are dimensionless (units of L) and measured from the top of the bed; Z decreases downhill.
        Exact for the piecewise-linear inclination (closed-form integrals of cos and sin).
        """
        x = np.atleast_1d(np.asarray(xi, dtype=float))
        # X, Z at the break points
        ds = np.diff(self.s)
        z0, z1 = self.zeta_nodes[:-1], self.zeta_nodes[1:]
        dX = _int_cos(z0, z1, ds)
        dZ = -_int_sin(z0, z1, ds)
        Xn = np.concatenate([[0.0], np.cumsum(dX)])
        Zn = np.concatenate([[0.0], np.cumsum(dZ)])
        xc = np.clip(x, self.s[0], self.s[-1])
        idx = np.clip(np.searchsorted(self.s, xc, side="right") - 1, 0, ds.size - 1)
        za = self.zeta_nodes[idx]
        X = Xn[idx] + _int_cos(za, self.zeta(xc), xc - self.s[idx])
        Z = Zn[idx] - _int_sin(za, self.zeta(xc), xc - self.s[idx])
        # beyond the ends: the straight continuation at the end angle (as zeta), from the end point
        beyond = x - xc
        ze = np.where(x > self.s[-1], self.zeta_nodes[-1], self.zeta_nodes[0])
        X = X + np.cos(ze) * beyond
        Z = Z - np.sin(ze) * beyond
        if np.ndim(xi) == 0:
            return float(X[0]), float(Z[0])
        return X, Z

    def describe(self) -> str:
        """One line: the kind and its defining parameters."""
        ps = ", ".join(f"{k} = {v:g}" if isinstance(v, (int, float)) else f"{k} = {v}" for k, v in self.params.items())
        return f"{self.kind} ({ps})" if ps else self.kind


def _int_cos(za, zb, length):
    """Integral of cos(zeta) over a segment of given length with zeta linear from za to zb."""
    za, zb, length = np.broadcast_arrays(np.asarray(za, float), np.asarray(zb, float), np.asarray(length, float))
    dz = zb - za
    small = np.abs(dz) < 1e-12
    safe = np.where(small, 1.0, dz)
    curved = (np.sin(zb) - np.sin(za)) / safe * length
    straight = np.cos(0.5 * (za + zb)) * length
    return np.where(small, straight, curved)


def _int_sin(za, zb, length):
    """Integral of sin(zeta) over a segment of given length with zeta linear from za to zb."""
    za, zb, length = np.broadcast_arrays(np.asarray(za, float), np.asarray(zb, float), np.asarray(length, float))
    dz = zb - za
    small = np.abs(dz) < 1e-12
    safe = np.where(small, 1.0, dz)
    curved = (np.cos(za) - np.cos(zb)) / safe * length
    straight = np.sin(0.5 * (za + zb)) * length
    return np.where(small, straight, curved)


def plane_bed(zeta0: float, length: float, params: dict | None = None) -> Bed:
    """A plane inclined at zeta0 (radians) of dimensionless length ``length``."""
    return Bed("plane", np.array([0.0, length]), np.array([zeta0, zeta0]), params or {})


def chute_bed(zeta0: float, inclined: float, radius: float, runout: float, params: dict | None = None) -> Bed:
    """The chute of Fig. 4: a straight incline at zeta0, a circular arc of radius R down to horizontal,
    a horizontal run-out. Lengths dimensionless (units of L); lambda*kappa = L/R = 1/radius on the arc."""
    arc = radius * zeta0
    s = np.array([0.0, inclined, inclined + arc, inclined + arc + runout])
    z = np.array([zeta0, zeta0, 0.0, 0.0])
    return Bed("chute", s, z, params or {})


def arc_bed(zeta0: float, a: float, length: float, params: dict | None = None) -> Bed:
    """The bed of Fig. 7: zeta = zeta0 (1 - a xi), so lambda*kappa = a zeta0 everywhere."""
    return Bed("arc", np.array([0.0, length]), np.array([zeta0, zeta0 * (1.0 - a * length)]), params or {})


def profile_bed(s, zeta, params: dict | None = None) -> Bed:
    """A tabulated bed: inclination ``zeta`` (radians) at arc lengths ``s`` (dimensionless), linear between."""
    return Bed("profile", np.asarray(s, float), np.asarray(zeta, float), params or {})
