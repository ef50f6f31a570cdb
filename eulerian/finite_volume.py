"""Set-up of the Eulerian finite-volume solver: grid, geometry, parameters, the state and its march.

The conservative Savage-Hutter system (NOTES.md; Tai, Noelle, Gray & Hutter 2002)

    h_t + (h u)_xi = 0,
    (h u)_t + (h u^2 + beta h^2 / 2)_xi = h sin zeta [+ h^2/2 dbeta/dxi] - sgn(u) h R,

with ``beta = eps K cos zeta`` and ``R`` the basal resistance (Coulomb, curvature load, drag), is
solved on a uniform grid of spacing ``dx = release length / cells`` covering the bed from its top
(a wall) to its lower end (outflow); the last cell may end up to one cell beyond ``bed.end`` (the
bed is continued at its end angle). The march itself is :func:`eulerian._kernels.advance`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

import savage_hutter as sh
from savage_hutter.effects import CoulombFriction, Drag, EarthPressure, VariableFriction

from . import _kernels as K

__all__ = ["Options", "Setup", "build", "March"]


@dataclass(frozen=True)
class Options:
    """Numerical options of the Eulerian solver (checked when built).

    Attributes
    ----------
    scheme : {"nt", "kt"}
        Nessyahu-Tadmor staggered central scheme (pairs of staggered steps) or Kurganov-Tadmor
        semi-discrete central scheme with SSP-RK2.
    limiter : {"minmod", "vanleer", "superbee", "mc"}
        TVD slope limiter of the reconstruction.
    cfl : float
        Courant number; the step is ``cfl dx / a_max`` over the active window (a_max the largest
        local wave speed ``|u| + sqrt(beta h)``), in (0, 0.5].
    beta_gradient : {"source", "none"}
        Treatment of ``h^2/2 dbeta/dxi`` (slope changes and jumps of K between cells). ``"source"``
        adds it to the momentum balance (KT: ``h_i^2/2 (beta_{i+1} - beta_{i-1}) / (2 dx)``; NT:
        ``(beta_b - beta_a)/dx (h_a^2 + h_b^2)/4`` between the predicted states), so that the
        pressure force is Eq. (3)'s ``-beta h h_xi``; ``"none"`` drops it (the conservative form of
        Tai et al. 2002). Identical when beta is constant.
    window : bool
        Update only the active window (the cells not frozen, see :mod:`eulerian`); False updates
        every cell. The two give the same result (tested).
    h_dry : float
        Dry threshold (units of H): below it the velocity is desingularized,
        ``u = 2 h q / (h^2 + h_dry^2)``, and the momentum of a cell is set to zero.
    h_front : float
        Thickness that defines the front and the rear (units of H), located to sub-cell accuracy by
        linear interpolation of h between cell centres. It is also where the reconstruction takes a
        cell as outside the pile (the wet/dry margin rule, :func:`eulerian._kernels._hslope`).
    max_steps : int
        Step limit; reaching it raises :class:`savage_hutter.SolverError`.
    h_rest : float
        The run is at rest when everything thicker than ``h_rest`` (units of H) is frozen: a film
        thinner than that which still moves (the residue numerical diffusion leaves, which on a slope
        steeper than delta trickles for ever) is stopped where it is; its volume is reported.
    strain_min : float
        Strain-rate threshold of the K switch (units of sqrt(g/L)): where the limited velocity slope
        ``|du/dxi| <= strain_min`` the flow counts as not deforming, and K = K_act as at du/dxi = 0
        (Eq. 13). K is set-valued there; without the threshold noise flips K between cells.
    outlet : {"outflow", "transmissive"}
        The lower end of the grid (:func:`eulerian._kernels.fill_ghosts`). ``"outflow"``: what crosses
        it has left the bed and nothing re-enters (zero-gradient while the last cell flows out, dry
        while it flows back). ``"transmissive"``: zero-gradient always, the continuation of the state
        at the end beyond it (an infinite uniform layer, as in the shock test); a flow that turns back
        at the end is then fed with mass and momentum from beyond it.
    k_slope : {"central", "limited"} or None
        Which velocity difference's sign selects K in Eq. (13) (:func:`eulerian._kernels._kslope`):
        ``"central"`` ``(u_{i+1} - u_{i-1})/2`` (as the Lagrangian scheme at its nodes), ``"limited"``
        the TVD-limited slope of the reconstruction (0, hence K_act, at every local extremum of u).
        None: the scheme's default, ``"central"`` for NT and ``"limited"`` for KT (with central K the
        KT deposits keep an odd-even velocity mode and do not come to rest; stress_findings.md F17).
    nt_projection : {"memory", "limited"}
        NT's projection of the staggered cells back onto the base grid
        (:func:`eulerian._kernels.nt_half`). ``"memory"`` (default): the staggered slopes blend the
        limited slope with the one that gives back the base cells' halves, by the local Courant number,
        so the pair's numerical diffusion goes as the local speed and a pile at rest keeps its volume
        where it is (stress_findings.md F29/F31, nt12 addendum). ``"limited"``: the limited slope (the
        scheme before session 11; its diffusion goes as dx^2/dt wherever a slope is limited).
        KT ignores it.
    """

    scheme: str = "nt"
    limiter: str = "minmod"
    cfl: float = 0.45
    beta_gradient: str = "source"
    window: bool = True
    h_dry: float = 1e-8
    h_front: float = 1e-4
    max_steps: int = 5_000_000
    strain_min: float = 1e-3
    h_rest: float = 1e-4
    k_slope: str | None = None
    outlet: str = "outflow"
    nt_projection: str = "memory"

    @property
    def k_slope_used(self) -> str:
        """The K slope in effect (the scheme's default when ``k_slope`` is None)."""
        if self.k_slope is not None:
            return self.k_slope
        return "central" if self.scheme == "nt" else "limited"

    def __post_init__(self) -> None:
        if self.scheme not in K.SCHEMES:
            raise ValueError(f"scheme must be one of {sorted(K.SCHEMES)}, got {self.scheme!r}")
        if self.limiter not in K.LIMITERS:
            raise ValueError(f"limiter must be one of {sorted(K.LIMITERS)}, got {self.limiter!r}")
        if self.beta_gradient not in K.BETA_GRADIENT:
            raise ValueError(f"beta_gradient must be one of {sorted(K.BETA_GRADIENT)}, got {self.beta_gradient!r}")
        if not (0.0 < self.cfl <= 0.5):
            raise ValueError(f"cfl must be in (0, 0.5], got {self.cfl!r}")
        if not (self.h_dry > 0.0 and self.h_front > self.h_dry):
            raise ValueError("need 0 < h_dry < h_front")
        if not (self.h_dry <= self.h_rest <= self.h_front):
            raise ValueError("need h_dry <= h_rest <= h_front")
        if not (self.strain_min >= 0.0):
            raise ValueError("strain_min must be >= 0")
        if self.k_slope is not None and self.k_slope not in K.K_SLOPES:
            raise ValueError(f"k_slope must be one of {sorted(K.K_SLOPES)} or None, got {self.k_slope!r}")
        if self.outlet not in K.OUTLETS:
            raise ValueError(f"outlet must be one of {sorted(K.OUTLETS)}, got {self.outlet!r}")
        if self.nt_projection not in K.NT_PROJECTIONS:
            raise ValueError(f"nt_projection must be one of {sorted(K.NT_PROJECTIONS)}, got {self.nt_projection!r}")
        if self.max_steps < 1:
            raise ValueError("max_steps must be positive")


@dataclass
class Setup:
    """Everything the kernels need for one scene, resolution and option set."""

    scene: sh.Scene
    options: Options
    cells: int
    n: int
    dx: float
    code: int
    par: np.ndarray
    geo: np.ndarray
    geos: np.ndarray
    h0: np.ndarray
    q0: np.ndarray
    effects: tuple = field(default_factory=tuple)

    @property
    def x(self) -> np.ndarray:
        """Cell centres of the physical cells."""
        return (np.arange(self.n) + 0.5) * self.dx

    @property
    def length(self) -> float:
        return self.n * self.dx


def _geometry(bed: sh.Bed, x: np.ndarray, mu: float) -> np.ndarray:
    """geo[6, len(x)]: xi, zeta, sin zeta, cos zeta, lambda kappa at the points x, and the core's basal
    resistance there at rest (no curvature load), ``basal_resistance(0, zeta, 0, mu)``."""
    z = bed.zeta(x)
    rb = np.array([sh.basal_resistance(0.0, float(zi), 0.0, mu) for zi in z])
    return np.array([x, z, np.sin(z), np.cos(z), bed.lam_kappa(x), rb], dtype=float)


def build(scene: sh.Scene, cells: int, options: Options) -> Setup:
    """Grid, geometry, effect code and initial cell averages for ``scene`` at ``cells`` across the pile."""
    if int(cells) != cells or cells < 2:
        raise ValueError(f"cells must be an integer >= 2, got {cells!r}")
    cells = int(cells)
    rel = scene.release
    dx = rel.length / cells
    n = int(math.ceil(scene.bed.end / dx - 1e-9))
    N = n + 2 * K.G
    idx = np.arange(N)
    # base cells; the left ghosts mirror the first cells (sin zeta negated: the wall's mirror image)
    effects = sh.build_effects(scene)
    cf = sh.find_effect(effects, CoulombFriction)
    # geo[5], the basal resistance at rest, is what the update uses with constant friction; with the
    # variable friction of Eq. (20) (computed per cell and step) only KT's slow-neighbourhood K rule
    # reads it, and takes the smaller of the two coefficients
    vf0 = sh.find_effect(effects, VariableFriction)
    mu_const = cf.mu if cf is not None else (min(vf0.mu_f, vf0.mu_r) if vf0 is not None else 0.0)
    xb = (idx - K.G + 0.5) * dx
    geo = _geometry(scene.bed, np.abs(xb), mu_const)
    geo[0] = xb
    geo[2, : K.G] = -geo[2, : K.G]
    # staggered cells: centred on the base cells' right faces; cell G-1 is centred on the wall
    xs = (idx - K.G + 1.0) * dx
    geos = _geometry(scene.bed, np.abs(xs), mu_const)
    geos[0] = xs
    geos[2, : K.G - 1] = -geos[2, : K.G - 1]
    geos[2, K.G - 1] = 0.0  # symmetric about the wall
    geo = np.ascontiguousarray(geo)
    geos = np.ascontiguousarray(geos)

    ep = sh.find_effect(effects, EarthPressure)
    vf = sh.find_effect(effects, VariableFriction)
    dr = sh.find_effect(effects, Drag)
    if ep is None:
        pressure = 0
    elif ep.constant_k:
        pressure = 1
    else:
        pressure = 2
    fr = cf if cf is not None else vf
    par = np.zeros(K.P_SIZE)
    par[K.P_EPS] = scene.eps
    par[K.P_KACT] = ep.k_act if ep is not None else 0.0
    par[K.P_KPASS] = ep.k_pass if ep is not None else 0.0
    par[K.P_MU] = cf.mu if cf is not None else 0.0
    par[K.P_MUF] = vf.mu_f if vf is not None else 0.0
    par[K.P_MUR] = vf.mu_r if vf is not None else 0.0
    par[K.P_COE] = dr.c_over_eps if dr is not None else 0.0
    par[K.P_HDRY] = options.h_dry
    par[K.P_DX] = dx
    par[K.P_CFL] = options.cfl
    par[K.P_HFRONT] = options.h_front
    # speed floor: the speed gained from rest crossing one cell under unit acceleration
    par[K.P_AFLOOR] = math.sqrt(dx)
    par[K.P_DUMIN] = options.strain_min * dx
    par[K.P_HREST] = options.h_rest
    par[K.P_KSLOPE] = K.K_SLOPES[options.k_slope_used]
    par[K.P_OUTLET] = K.OUTLETS[options.outlet]
    par[K.P_NTPROJ] = K.NT_PROJECTIONS[options.nt_projection]
    code = K.make_code(K.SCHEMES[options.scheme], K.LIMITERS[options.limiter], pressure,
                       0 if cf is not None else 1, int(bool(fr.curvature)), int(dr is not None),
                       K.BETA_GRADIENT[options.beta_gradient])

    edges = np.arange(n + 1) * dx
    h0 = np.zeros(N)
    h0[K.G:K.G + n] = rel.cell_masses(edges) / dx
    q0 = np.zeros(N)
    q0[K.G:K.G + n] = h0[K.G:K.G + n] * rel.velocity
    return Setup(scene, options, cells, n, dx, code, par, geo, geos, h0, q0, effects)


class March:
    """The persistent state of one run and its march in time (the kernel's arrays and counters).

    ``advance_to(t)`` moves the state to time t (exactly) or until all mass is at rest; it raises
    :class:`savage_hutter.SolverError` on a non-finite value or the step limit.
    """

    def __init__(self, setup: Setup, specialize: bool = False) -> None:
        self.s = setup
        # specialize: the driver compiled for this effect code alone (K.advance_for; faster, same bits,
        # one compile per combination)
        self._advance = K.advance_for(setup.code) if specialize else K.advance
        N = setup.h0.size
        self.h = setup.h0.copy()
        self.q = setup.q0.copy()
        self.held = np.ones(N, dtype=np.bool_)
        self.rested = np.zeros(N, dtype=np.bool_)
        self.frozen = np.zeros(N, dtype=np.bool_)
        self.flowed = np.zeros(N, dtype=np.bool_)   # cells that have flowed (K._end_game)
        self.hs = np.zeros(N)
        self.qs = np.zeros(N)
        self.h1 = np.zeros(N)
        self.q1 = np.zeros(N)
        self.hold = np.zeros(N)
        self.qold = np.zeros(N)
        self.w = np.zeros((18, N))
        self.ist = np.zeros(K.ST_ISIZE, dtype=np.int64)
        self.ist[K.ST_MAXSTEPS] = setup.options.max_steps
        self.fst = np.zeros(K.ST_FSIZE)
        self.hout = np.zeros(N)
        self.qout = np.zeros(N)
        self.ready = 0          # 1: (hout, qout) hold the state at time t; 0: (h, q) do
        self.t_march = 0.0      # time of (h, q): the march never shortens a step for an output
        self.t = 0.0
        self.status = K.REACHED
        self.stop_time: float | None = None
        self.finished_at: float | None = None   # when the state stopped changing (rest or empty bed)
        self.mass0 = float(self.h[K.G:K.G + setup.n].sum() * setup.dx)

    # ------------------------------------------------------------------
    @property
    def at_rest(self) -> bool:
        return self.status in (K.AT_REST, K.EMPTY)

    def advance_to(self, t_target: float) -> float:
        """Advance to ``t_target`` (or to rest); returns the time reached (``t_target``).

        The state at ``t_target`` is available from :meth:`physical`; the march itself may stay at an
        earlier time (its steps do not depend on the output times).
        """
        t_target = float(t_target)
        if self.at_rest:
            # the state is final: it is the state at any later time
            self.t = max(self.t, t_target)
            self.ready = 0
            return self.t
        if t_target <= self.t:
            return self.t
        s = self.s
        t, status, ready = self._advance(s.code, self.h, self.q, self.t_march, t_target, s.n, s.geo, s.geos,
                                     s.par, self.held, self.rested, self.frozen, self.flowed, self.hs, self.qs,
                                     self.h1, self.q1, self.hold, self.qold, self.w, self.ist, self.fst,
                                     not s.options.window, self.hout, self.qout)
        self.t_march = float(t)
        self.status = int(status)
        self.ready = int(ready)
        if status == K.NONFINITE:
            i = int(self.ist[K.ST_BAD])
            raise sh.SolverError("non-finite thickness or momentum", t=self.t_march,
                                 xi=(i - K.G + 0.5) * s.dx)
        if status == K.DT_COLLAPSE:
            raise sh.SolverError("time step collapsed (wave speed above 1e6 sqrt(g L))", t=self.t_march)
        if status == K.STEP_LIMIT:
            raise sh.SolverError(f"step limit of {s.options.max_steps} steps reached", t=self.t_march)
        if status == K.AT_REST:
            g, n = K.G, s.n
            self.finished_at = self.t_march
            if np.any(self.h[g:g + n] > s.options.h_dry):
                self.stop_time = self.t_march
            else:
                self.status = K.EMPTY   # all mass has left the bed: finished, but not "at rest"
            self.ready = 0
        self.t = t_target
        return self.t

    # ------------------------------------------------------------------ views
    def physical(self) -> tuple[np.ndarray, np.ndarray]:
        """(h, q) of the physical cells at time ``t`` (copies)."""
        g, n = K.G, self.s.n
        h, q = (self.hout, self.qout) if self.ready else (self.h, self.q)
        return h[g:g + n].copy(), q[g:g + n].copy()

    def velocity(self, h: np.ndarray, q: np.ndarray) -> np.ndarray:
        """Desingularized velocity, 0 where dry."""
        hd = self.s.options.h_dry
        wet = h > hd
        u = np.zeros(np.shape(h))
        u[wet] = q[wet] / h[wet]
        return u

    def margins(self, h: np.ndarray) -> tuple[float, float]:
        """(rear, front) of the mass: where h crosses ``h_front``, linearly interpolated.

        With no cell above ``h_front`` (a film only): the faces of the first and last cells holding any
        mass; with no mass left on the bed (all of it flowed out): both at the lower end of the grid.
        """
        g, n = K.G, self.s.n
        hh = np.zeros(n + 2 * g)
        hh[g:g + n] = h
        rear, front = K.margins(hh, n, self.s.dx, self.s.options.h_front, g, g + n - 1)
        if math.isfinite(front):
            return rear, front
        wet = np.nonzero(np.asarray(h) > 0.0)[0]
        if wet.size == 0:
            return self.s.length, self.s.length
        return float(wet[0] * self.s.dx), float((wet[-1] + 1) * self.s.dx)

    @property
    def mass_out(self) -> float:
        """Volume that has left the lower end by time ``t``."""
        return float(self.fst[K.ST_MASS_OUT] + (self.fst[K.ST_OUTPART] if self.ready else 0.0))

    @property
    def steps(self) -> int:
        return int(self.ist[K.ST_STEPS])

    @property
    def cell_updates(self) -> int:
        return int(self.ist[K.ST_UPDATES])
