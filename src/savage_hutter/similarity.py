"""Similarity solutions of HSN89, Eqs. (14)-(19), with the variable basal friction of Eq. (20).

The pile keeps the shape of a parabolic cap, ``h = (A/g)(1 - eta^2/g^2)``, and a velocity linear in
``eta = xi - x0``: ``u = u0 + (dg/dt / g) eta``. Putting this into Eq. (3) and matching the terms of order
``eta^0`` and ``eta^1`` gives six ordinary differential equations for the centre ``x0``, its velocity
``u0``, the half-length ``g``, its rate ``f = dg/dt`` and the drawing coordinates ``X, Y`` (horizontal
and vertical-downward distance from the initial centre, Fig. 6):

    dx0/dt = u0                                                                        (14)
    du0/dt = sin zeta - s mu cos zeta                                                  (15)
    dg/dt  = f                                                                         (16)
    df/dt  = F = 2 eps K A cos zeta / g^2 + g zeta' (cos zeta + s mu sin zeta)
                 - s (mu_F - mu_R) cos zeta / 2                                          (17)
    dX/dt  = u0 cos zeta,   dY/dt = u0 sin zeta                                         (18), (19)

with zeta, zeta' = d zeta / d xi evaluated at x0 and ``s = sgn(u0)`` (the friction opposes the motion
of the centre; the whole pile is assumed to move in that direction, which is the similarity
assumption). ``mu`` is ``tan delta`` for Coulomb friction; for Eq. (20),
``mu(xi) = mu_bar + (mu_F - mu_R) eta / (2 g)`` with ``mu_bar = (mu_F + mu_R)/2``, so the centre feels
``mu_bar`` and the ``eta^1`` part of ``-s mu(xi) cos zeta(xi)`` adds, multiplied by ``g``, both
``g zeta' s mu_bar sin zeta`` and ``-s (mu_F - mu_R) cos zeta / 2`` (F is the front, at larger xi, in
either direction of motion). On a plane (zeta' = 0) this is NOTES.md's form with its ``cos zeta``.

Choices, stated once:

* The curvature load ``lambda kappa u^2`` of Eq. (3) is *not* included by default (Eq. 15 as printed
  and in NOTES.md; the paper assumes small curvature for the similarity solution), whatever the
  ``curvature`` field of the scene's friction record says. ``curvature_load=True`` adds it to the
  centre (``- s mu lambda kappa u0^2``) and its linear part to Eq. (17),
  ``- s lambda kappa (2 mu u0 f + (mu_F - mu_R) u0^2 / 2)`` (lambda kappa = -zeta').
* ``cos zeta`` of the pressure term is taken at the centre (the order-eta^1 matching).
* K: ``K_act`` while ``f > 0``, ``K_pass`` while ``f < 0``. At ``f = 0`` with
  ``F(K_act) <= 0 <= F(K_pass)`` the pile moves as a rigid body: ``f`` stays exactly 0 and the K in force
  is the value in ``[K_act, K_pass]`` that makes ``F = 0``, until ``F(K_act)`` rises through 0 (the pile
  extends) or ``F(K_pass)`` falls through 0 (it contracts). Without earth pressure K = 0.
* The centre stops when ``u0`` reaches 0 where static friction holds, ``|sin zeta| <= mu cos zeta`` at
  ``x0``; the integration ends there (the run-out). Where it does not hold, the motion reverses
  (``s`` changes sign), e.g. a pile that ran up a rising bed slides back.
* ``zeta'`` is piecewise constant: the bed's break points are events, and between them zeta is the
  exact linear function of that piece, so both integrators see a smooth right-hand side.
* Drag (Eq. 1, ``u^2/h``) has no similarity form: a scene with drag is refused.

Two integrators share the event logic: ``"rk4"``, the paper's classical fixed-step fourth-order
Runge-Kutta (events located to the same order by root-finding on the step length), and ``"scipy"``,
scipy's DOP853 (the method of ``solve_ivp``, driven step by step so that mode changes are exact) with
events located on its dense output.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .effects import CoulombFriction, Drag, EarthPressure, VariableFriction, build_effects, find_effect
from .errors import SolverError

__all__ = ["SimilarityModel", "SimilaritySolution", "integrate", "rigid_segment", "METHODS"]

METHODS = ("scipy", "rk4")
_T_MAX = 100.0          # default end time when neither t_end nor the scene's run.t_end is given
_MAX_MODE_CHANGES = 100_000
_RTOL = 1e-11
_ATOL = 1e-12
_RK4_DT = 1e-3

# branches of the spreading equation
_EXTEND, _RIGID, _CONTRACT = 1, 0, -1
_BRANCH_NAME = {_EXTEND: "extending", _RIGID: "rigid", _CONTRACT: "contracting"}


@dataclass(frozen=True)
class SimilarityModel:
    """The constants of Eqs. (14)-(19) for one scene, and the right-hand side (dimensionless).

    Build with :meth:`from_scene`. ``nodes`` are the bed's break points where ``zeta'`` jumps; region
    ``r`` (between ``nodes[r-1]`` and ``nodes[r]``) has ``zeta = zeta_ref[r] + slope[r] (x - x_ref[r])``.
    """

    eps: float
    A: float
    g0: float
    x00: float
    u00: float
    k_act: float
    k_pass: float
    mu: float                  # tan delta, or mu_bar = (mu_F + mu_R)/2 for Eq. (20)
    dmu: float                 # mu_F - mu_R (0 for Coulomb friction)
    nodes: tuple = ()
    x_ref: tuple = (0.0,)
    zeta_ref: tuple = (0.0,)
    slope: tuple = (0.0,)
    curvature_load: bool = False

    @classmethod
    def from_scene(cls, scene, curvature_load: bool = False) -> "SimilarityModel":
        """Constants from ``scene``: a parabolic-cap release, g0 = half its length, A = height g0.

        ``curvature_load=True`` adds the curvature load ``lambda kappa u^2`` of Eq. (3) to the normal
        load (not in the paper's Eqs. 15, 17): ``- s mu lambda kappa u0^2`` in du0/dt and its
        ``eta``-derivative times g in df/dt. The paper's form is the default.

        Raises
        ------
        ValueError
            If the release is not a parabolic cap, or the scene simulates drag.
        """
        rel = scene.release
        if rel.shape != "cap":
            raise ValueError(f"{scene.source}: the similarity solution needs a parabolic-cap release "
                             f"(release.shape = \"cap\"), got {rel.shape!r}")
        effects = build_effects(scene)
        if find_effect(effects, Drag) is not None:
            raise ValueError(f"{scene.source}: the similarity solution has no form for the drag of "
                             f"Eq. (1) (effects.drag = {scene.effects.drag:g}); set it to 0")
        ep = find_effect(effects, EarthPressure)
        k_act, k_pass = (ep.k_act, ep.k_pass) if ep is not None else (0.0, 0.0)
        vf = find_effect(effects, VariableFriction)
        if vf is not None:
            mu, dmu = 0.5 * (vf.mu_f + vf.mu_r), vf.mu_f - vf.mu_r
        else:
            mu, dmu = find_effect(effects, CoulombFriction).mu, 0.0
        g0 = 0.5 * rel.length
        nodes, x_ref, zeta_ref, slope = _bed_regions(scene.bed)
        return cls(scene.eps, rel.height * g0, g0, rel.centre, rel.velocity, k_act, k_pass, mu, dmu,
                   nodes, x_ref, zeta_ref, slope, bool(curvature_load))

    # ------------------------------------------------------------------ bed
    def region(self, x: float, direction: int = 1) -> int:
        """Index of the bed region holding ``x``; at a break point, the one ``direction`` leads into."""
        side = "right" if direction >= 0 else "left"
        return int(np.searchsorted(np.asarray(self.nodes, dtype=float), x, side=side))

    def zeta(self, x: float, r: int) -> tuple[float, float]:
        """(zeta, d zeta / d xi) at ``x`` on the linear piece of region ``r``."""
        k = self.slope[r]
        return self.zeta_ref[r] + k * (x - self.x_ref[r]), k

    # ------------------------------------------------------------------ Eqs. (15), (17)
    def drive(self, x0: float, s: int, r: int, u0: float = 0.0) -> float:
        """du0/dt, Eq. (15): ``sin zeta - s mu cos zeta`` at the centre (``- s mu lambda kappa u0^2``
        more with the optional curvature load)."""
        z, dz = self.zeta(x0, r)
        load = math.cos(z)
        if self.curvature_load:
            load -= dz * u0 * u0                                         # lambda kappa = -zeta'
            if load < 0.0:
                raise SolverError("the centre's normal load cos zeta + lambda kappa u0^2 is negative "
                                  "(the pile leaves a convex bed)", xi=x0)
        return math.sin(z) - s * self.mu * load

    def forcing(self, x0: float, g: float, k: float, s: int, r: int, u0: float = 0.0,
                f: float = 0.0) -> float:
        """df/dt, Eq. (17) with Eq. (20): the forcing F of the spreading rate for a given K.

        ``u0`` and ``f`` matter only with the optional curvature load, which adds
        ``- s lambda kappa (2 mu u0 f + (mu_F - mu_R) u0^2 / 2)``.
        """
        z, dz = self.zeta(x0, r)
        c, sn = math.cos(z), math.sin(z)
        out = (2.0 * self.eps * k * self.A * c / (g * g)                 # Eq. (17): earth pressure
               + g * dz * (c + s * self.mu * sn)                         # Eq. (17): bed curvature
               - 0.5 * s * self.dmu * c)                                 # Eq. (20): friction gradient
        if self.curvature_load:                                          # d/d eta of mu lambda kappa u^2
            out += s * dz * (2.0 * self.mu * u0 * f + 0.5 * self.dmu * u0 * u0)
        return out

    def rigid_k(self, x0: float, g: float, s: int, r: int, u0: float = 0.0) -> float:
        """The K in ``[K_act, K_pass]`` that holds f = 0 (rigid motion): F(K) = 0."""
        if self.k_pass <= self.k_act:
            return self.k_act
        rest = self.forcing(x0, g, 0.0, s, r, u0)
        z, _ = self.zeta(x0, r)
        k = -rest * g * g / (2.0 * self.eps * self.A * math.cos(z))
        return min(max(k, self.k_act), self.k_pass)

    def k_of(self, branch: int, x0: float, g: float, s: int, r: int, u0: float = 0.0) -> float:
        """The K in force on a branch (extending, contracting, rigid)."""
        if branch == _EXTEND:
            return self.k_act
        if branch == _CONTRACT:
            return self.k_pass
        return self.rigid_k(x0, g, s, r, u0)

    def rhs(self, y, s: int, branch: int, r: int) -> list:
        """Right-hand side of Eqs. (14)-(19) for state (x0, u0, g, f, X, Y) in one mode."""
        x0, u0, g, f = y[0], y[1], y[2], y[3]
        z, _ = self.zeta(x0, r)
        c, sn = math.cos(z), math.sin(z)
        du0 = self.drive(x0, s, r, u0)                                   # Eq. (15)
        if branch == _RIGID:
            dg = df = 0.0                                                # rigid body: f stays 0
        else:
            k = self.k_act if branch == _EXTEND else self.k_pass
            dg = f                                                       # Eq. (16)
            df = self.forcing(x0, g, k, s, r, u0, f)                     # Eqs. (17), (20)
        return [u0, du0, dg, df, u0 * c, u0 * sn]                        # Eqs. (14), (18), (19)

    def decide(self, x0: float, g: float, s: int, r: int, u0: float = 0.0) -> int:
        """Branch at f = 0: extend if F(K_act) > 0, contract if F(K_pass) < 0, else rigid."""
        if self.forcing(x0, g, self.k_act, s, r, u0) > 0.0:
            return _EXTEND
        if self.forcing(x0, g, self.k_pass, s, r, u0) < 0.0:
            return _CONTRACT
        return _RIGID

    def holds(self, x0: float, r: int) -> bool:
        """Static friction holds the centre at rest: ``|sin zeta| <= mu cos zeta``."""
        z, _ = self.zeta(x0, r)
        return abs(math.sin(z)) <= self.mu * math.cos(z)


def _bed_regions(bed):
    """Break points where d zeta/d xi jumps (constant continuation beyond the ends) and the linear
    zeta of each region between them, from ``bed.zeta`` and ``bed.dzeta_dxi``."""
    s = np.asarray(bed.s, dtype=float)
    seg = -np.asarray(bed.lam_kappa_segments, dtype=float)      # d zeta/d xi on each segment
    slopes = np.concatenate([[0.0], seg, [0.0]])               # with the outer continuations
    nodes = tuple(float(s[j]) for j in range(s.size) if slopes[j] != slopes[j + 1])
    x_ref, zeta_ref, slope = [], [], []
    for r in range(len(nodes) + 1):
        if not nodes:
            xm = float(s[0])
        elif r == 0:
            xm = nodes[0] - 1.0
        elif r == len(nodes):
            xm = nodes[-1] + 1.0
        else:
            xm = 0.5 * (nodes[r - 1] + nodes[r])
        x_ref.append(xm)
        zeta_ref.append(float(bed.zeta(xm)))
        slope.append(float(bed.dzeta_dxi(xm)))
    return nodes, tuple(x_ref), tuple(zeta_ref), tuple(slope)


@dataclass(frozen=True, eq=False)
class SimilaritySolution:
    """A similarity solution, Eqs. (14)-(19): arrays over the output times (dimensionless).

    Attributes
    ----------
    t, x0, u0, g, f, X, Y : ndarray
        Time, centre of mass, its velocity, half-length, ``dg/dt``, horizontal and vertical (downward)
        distance of the centre from its initial position.
    k : ndarray
        Earth-pressure coefficient in force (K_act extending, K_pass contracting, the value holding
        f = 0 while rigid; 0 without earth pressure).
    rigid : ndarray of bool
        True where the pile moves as a rigid body (f held at 0).
    rigid_intervals : tuple of (t_start, t_end)
        The rigid intervals, end points located as events.
    stopped : bool
        True when the centre came to rest where friction holds; ``stop_time`` is then that time
        (the last output), else None.
    transitions : tuple of (t, str)
        The mode at t = 0 and every change after it, in order: "extending", "rigid", "contracting"
        (the spreading branch), "reversed" (u0 changed sign), "stopped".
    """

    t: np.ndarray
    x0: np.ndarray
    u0: np.ndarray
    g: np.ndarray
    f: np.ndarray
    X: np.ndarray
    Y: np.ndarray
    k: np.ndarray
    rigid: np.ndarray
    rigid_intervals: tuple
    stopped: bool
    stop_time: float | None
    transitions: tuple
    method: str
    model: SimilarityModel = field(repr=False)

    @property
    def front(self) -> np.ndarray:
        """Front position ``x0 + g``."""
        return self.x0 + self.g

    @property
    def rear(self) -> np.ndarray:
        """Rear position ``x0 - g``."""
        return self.x0 - self.g

    @property
    def volume(self) -> float:
        """Volume of the cap, 4A/3 (conserved)."""
        return 4.0 * self.model.A / 3.0


def rigid_segment(scene) -> tuple[float, float]:
    """End points A and B of the rigid-body segment of Fig. 8b (plane, variable friction, Eq. 20).

    At f = 0 on a plane ``F(K) = cos zeta [2 eps K A / g^2 - (mu_F - mu_R)/2]`` (downslope motion), so
    ``F(K_act) <= 0 <= F(K_pass)`` for ``g`` in
    ``[sqrt(4 eps K_act A / (mu_F - mu_R)), sqrt(4 eps K_pass A / (mu_F - mu_R))]``; cos zeta cancels.

    Raises
    ------
    ValueError
        If the bed is not a plane, the friction is not variable with ``mu_F > mu_R``, or there is no
        earth pressure.
    """
    m = SimilarityModel.from_scene(scene)
    if scene.bed.kind != "plane" or m.nodes:
        raise ValueError(f"{scene.source}: the rigid segment AB is defined on a plane bed")
    if m.dmu <= 0.0:
        raise ValueError(f"{scene.source}: the rigid segment AB needs variable friction with "
                         f"mu_F > mu_R (Eq. 20)")
    if m.k_pass <= 0.0:
        raise ValueError(f"{scene.source}: the rigid segment AB needs earth pressure")
    return (math.sqrt(4.0 * m.eps * m.k_act * m.A / m.dmu), math.sqrt(4.0 * m.eps * m.k_pass * m.A / m.dmu))


# ---------------------------------------------------------------------------------------------------
# events and the driver
def _events(model: SimilarityModel, s: int, branch: int, r: int):
    """Event functions (name, e(y), direction) of one mode: e crosses 0 in ``direction``."""
    ev = [("u0", lambda y: y[1], -s)]
    if r < len(model.nodes):
        ev.append(("bed+", lambda y, b=model.nodes[r]: y[0] - b, 1))
    if r > 0:
        ev.append(("bed-", lambda y, b=model.nodes[r - 1]: y[0] - b, -1))
    if branch == _EXTEND:
        ev.append(("f0", lambda y: y[3], -1))
    elif branch == _CONTRACT:
        ev.append(("f0", lambda y: y[3], 1))
    else:
        ka, kp = model.k_act, model.k_pass
        ev.append(("extend", lambda y: model.forcing(y[0], y[2], ka, s, r, y[1]), 1))
        ev.append(("contract", lambda y: model.forcing(y[0], y[2], kp, s, r, y[1]), -1))
    return ev


class _RK4Stepper:
    """Classical fixed-step fourth-order Runge-Kutta on the grid t = n dt (after an event, one short step
    back to the grid); the state inside a step is the RK4 step from its start."""

    def __init__(self, fun, t, y, t_end, dt):
        self.fun, self.t, self.y, self.t_end, self.dt = fun, t, np.asarray(y, float), t_end, dt
        self.t_old = self.y_old = None

    def _step(self, t, y, h):
        f = self.fun
        k1 = np.asarray(f(t, y))
        k2 = np.asarray(f(t + 0.5 * h, y + 0.5 * h * k1))
        k3 = np.asarray(f(t + 0.5 * h, y + 0.5 * h * k2))
        k4 = np.asarray(f(t + h, y + h * k3))
        return y + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)

    def step(self) -> bool:
        """One step to the next multiple of dt (a short one after an event); True at t_end."""
        self.t_old, self.y_old = self.t, self.y
        n = math.floor(self.t / self.dt + 1e-9) + 1
        t_next = n * self.dt
        if t_next - self.t < 1e-6 * self.dt:
            t_next = (n + 1) * self.dt
        last = t_next >= self.t_end - 1e-9 * self.dt
        if last:
            t_next = self.t_end
        self.y = self._step(self.t, self.y, t_next - self.t)
        self.t = t_next
        return last

    def state_at(self, t):
        return self._step(self.t_old, self.y_old, t - self.t_old)


class _DOP853Stepper:
    """scipy's DOP853 (solve_ivp's eighth-order method) with its dense output inside a step."""

    def __init__(self, fun, t, y, t_end, rtol, atol):
        from scipy.integrate import DOP853  # lazily, as brentq below: scipy costs ~1 s at import

        self.solver = DOP853(fun, t, np.asarray(y, float), t_end, rtol=rtol, atol=atol,
                             first_step=min(1e-4, t_end - t))
        self.t, self.y = t, np.asarray(y, float)
        self.t_old = self.y_old = None
        self._dense = None

    def step(self) -> bool:
        sv = self.solver
        msg = sv.step()
        if sv.status == "failed":
            raise SolverError(f"DOP853 failed in the similarity solution: {msg}", t=sv.t)
        self.t_old, self.y_old = self.t, self.y
        self.t, self.y = sv.t, sv.y.copy()
        self._dense = None
        return sv.status == "finished"

    def state_at(self, t):
        if self._dense is None:
            self._dense = self.solver.dense_output()
        return self._dense(t)


def integrate(scene, t_end: float | None = None, method: str = "scipy", dt: float | None = None,
              rtol: float = _RTOL, atol: float = _ATOL, curvature_load: bool = False) -> SimilaritySolution:
    """Integrate the similarity solution, Eqs. (14)-(19) (with Eq. 20), of a parabolic-cap release.

    Parameters
    ----------
    scene : Scene
        Any bed; the release must be a parabolic cap (g0 = half its length, A = height g0, volume 4A/3),
        starting with ``dg/dt = 0`` and ``u0`` = the release velocity.
    t_end : float, optional
        Dimensionless end time; default the scene's ``run.t_end``, else 100. The integration ends
        earlier when the pile stops.
    method : {"scipy", "rk4"}
        ``"scipy"``: DOP853 with tolerances ``rtol``, ``atol``; ``"rk4"``: classical Runge-Kutta with
        fixed step ``dt`` (default 1e-3).
    dt : float, optional
        For ``"rk4"`` the step; for ``"scipy"`` the output spacing (dense output at multiples of dt;
        default: the solver's own steps). Event times are always in the output.
    rtol, atol : float
        Tolerances of DOP853 (default 1e-11, 1e-12).
    curvature_load : bool
        Add the curvature load ``lambda kappa u^2`` to the friction (not in the paper's similarity
        equations; see :meth:`SimilarityModel.from_scene`). Default False, the paper's Eqs. (15), (17).

    Returns
    -------
    SimilaritySolution

    Raises
    ------
    ValueError
        For a release that is not a cap, drag in the scene, an unknown method, or a non-positive
        ``t_end``, ``dt``, ``rtol`` or ``atol``.
    SolverError
        If the integrator fails, the modes change without end, or g reaches 0 (without earth pressure
        the pile can focus to a point on a concave bed: the similarity solution ends there).
    """
    if method not in METHODS:
        raise ValueError(f"unknown method {method!r}: choose one of {', '.join(METHODS)}")
    if t_end is None:
        t_end = scene.run.t_end if scene.run.t_end is not None else _T_MAX
    t_end = float(t_end)
    if not (math.isfinite(t_end) and t_end > 0.0):
        raise ValueError(f"t_end must be a positive finite time, got {t_end!r}")
    if dt is not None:
        dt = float(dt)
        if not (math.isfinite(dt) and dt > 0.0):
            raise ValueError(f"dt must be positive and finite, got {dt!r}")
    if method == "rk4" and dt is None:
        dt = _RK4_DT
    if not (rtol > 0.0 and atol > 0.0):
        raise ValueError(f"rtol and atol must be positive, got {rtol!r}, {atol!r}")
    model = SimilarityModel.from_scene(scene, curvature_load)
    return _drive(model, t_end, method, dt, rtol, atol)


def _drive(model: SimilarityModel, t_end: float, method: str, dt, rtol, atol) -> SimilaritySolution:
    """The hybrid integration: smooth pieces between mode changes (events), one stepper per piece."""
    t = 0.0
    y = np.array([model.x00, model.u00, model.g0, 0.0, 0.0, 0.0])
    ts: list = []
    ys: list = []
    ks: list = []
    transitions: list = []
    rigid_intervals: list = []
    rigid_start = None

    # direction of motion at the start
    r = model.region(y[0], 1)
    if model.u00 != 0.0:
        s = 1 if model.u00 > 0.0 else -1
    else:
        z, _ = model.zeta(y[0], r)
        s = 1 if math.sin(z) > 0.0 else -1
    r = model.region(y[0], s)
    stopped = model.u00 == 0.0 and model.holds(y[0], r)
    branch = model.decide(y[0], y[2], s, r, y[1])

    def record(tt, yy):
        ts.append(tt)
        ys.append(np.array(yy, dtype=float))
        ks.append(model.k_of(branch, yy[0], yy[2], s, r, yy[1]))

    if branch == _RIGID and not stopped:
        rigid_start = 0.0
    transitions.append((0.0, "stopped" if stopped else _BRANCH_NAME[branch]))
    record(t, y)
    n_changes = 0
    while not stopped and t < t_end:
        n_changes += 1
        if n_changes > _MAX_MODE_CHANGES:
            raise SolverError("the similarity solution changes mode without end", t=t, xi=float(y[0]))
        fun = (lambda tt, yy, s=s, b=branch, r=r: model.rhs(yy, s, b, r))
        if method == "rk4":
            stepper = _RK4Stepper(fun, t, y, t_end, dt)
        else:
            stepper = _DOP853Stepper(fun, t, y, t_end, rtol, atol)
        events = _events(model, s, branch, r)
        hit = None
        while True:
            finished = stepper.step()
            y_old, y_new = stepper.y_old, stepper.y
            if not np.all(np.isfinite(y_new)) or y_new[2] <= 0.0:
                if model.k_pass == 0.0:
                    why = ("the pile focuses to a point (g reaches 0): without earth pressure nothing "
                           "resists the contraction on a concave bed; the similarity solution ends")
                else:
                    why = ("a step left the domain g > 0 in a violent compression" +
                           (": reduce dt" if method == "rk4" else ""))
                raise SolverError(why, t=stepper.t, xi=float(y_old[0]))
            # earliest event crossing in this step: armed only if strictly before its crossing
            best = None
            for name, e, d in events:
                if d * e(y_old) < 0.0 <= d * e(y_new):
                    te = _locate(lambda tt, e=e, d=d: d * e(stepper.state_at(tt)), stepper.t_old, stepper.t)
                    if best is None or te < best[0]:
                        best = (te, name)
            if best is not None:
                hit = best
                break
            _output_points(stepper, dt if method == "scipy" else None, record, finished=finished)
            if finished:
                break
        if hit is None:
            t, y = stepper.t, stepper.y
            break
        te, name = hit
        _output_points(stepper, dt if method == "scipy" else None, record, upto=te)
        ye = np.array(stepper.state_at(te), dtype=float)
        t, y = te, ye
        old_branch = branch
        was_rigid = branch == _RIGID
        # ---- the mode change
        if name == "u0":
            y[1] = 0.0
            if model.holds(y[0], r):
                stopped = True
            else:
                z, _ = model.zeta(y[0], r)
                s = 1 if math.sin(z) > 0.0 else -1
                r = model.region(y[0], s)
                transitions.append((te, "reversed"))
                if branch == _RIGID:
                    branch = model.decide(y[0], y[2], s, r, y[1])
        elif name in ("bed+", "bed-"):
            y[0] = model.nodes[r] if name == "bed+" else model.nodes[r - 1]
            r += 1 if name == "bed+" else -1
            if branch == _RIGID:
                branch = model.decide(y[0], y[2], s, r, y[1])
        elif name == "f0":
            y[3] = 0.0
            branch = model.decide(y[0], y[2], s, r, y[1])
        elif name == "extend":
            branch = _EXTEND
        else:  # "contract"
            branch = _CONTRACT
        if branch != _RIGID and was_rigid:
            rigid_intervals.append((rigid_start, te))
            rigid_start = None
        if branch == _RIGID and not was_rigid:
            rigid_start = te
            y[3] = 0.0
        if stopped:
            transitions.append((te, "stopped"))
        elif branch != old_branch:
            transitions.append((te, _BRANCH_NAME[branch]))
        if ts and te == ts[-1]:  # an output time that is also the event time: keep the new mode
            del ts[-1], ys[-1], ks[-1]
        record(te, y)
    if rigid_start is not None:
        rigid_intervals.append((rigid_start, t))

    tt = np.asarray(ts)
    Y = np.asarray(ys)
    rigid = np.zeros(tt.size, dtype=bool)
    for a, b in rigid_intervals:
        rigid |= (tt >= a) & (tt <= b)
    for arr in (tt, Y, rigid):
        arr.setflags(write=False)
    kk = np.asarray(ks)
    kk.setflags(write=False)
    cols = [Y[:, j] for j in range(6)]
    return SimilaritySolution(tt, *cols, kk, rigid, tuple(rigid_intervals), stopped,
                              t if stopped else None, tuple(transitions), method, model)


def _output_points(stepper, dt, record, upto=None, finished=False):
    """Record the output of one step: its end, or with ``dt`` the dense output at the multiples of dt
    in the step (and the final time); with ``upto`` (an event time) only the points before it."""
    if dt is None:
        if upto is None:
            record(stepper.t, stepper.y)
        return
    ta = stepper.t_old
    tb = stepper.t if upto is None else upto
    tol = 1e-12 * max(1.0, tb)
    tn = [n * dt for n in range(math.floor(ta / dt + 1e-9) + 1, math.floor(tb / dt + 1e-9) + 1)
          if n * dt < tb - tol]
    if tn:
        states = np.asarray(stepper.state_at(np.array(tn))).reshape(6, len(tn))  # dense output, vectorized
        for j, tj in enumerate(tn):
            record(tj, states[:, j])
    if upto is None and (finished or abs(tb - round(tb / dt) * dt) <= tol):
        record(stepper.t, stepper.y)


def _locate(fun, ta: float, tb: float) -> float:
    """Root of ``fun`` in [ta, tb] with fun(ta) < 0 <= fun(tb) (an end point if rounding disagrees)."""
    fa = fun(ta)
    if fa >= 0.0:
        return ta
    if fun(tb) < 0.0:
        return tb
    from scipy.optimize import brentq

    return brentq(fun, ta, tb, xtol=1e-15, rtol=1e-15, maxiter=200)
