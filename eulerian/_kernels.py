"""Numba kernels of the Eulerian solver (conservative Savage-Hutter equations, NOTES.md) and numpy twins.

State: cell averages ``h`` and ``q = h u`` on a uniform grid with ``G`` ghost cells each side
(physical cells ``G .. G + n - 1``). Geometry arrays ``geo[6, N]`` hold, per cell centre, ``xi``,
``zeta``, ``sin zeta``, ``cos zeta``, ``lambda kappa`` and the basal resistance without curvature load; a second array gives the same at the
staggered centres (the base cells' right faces) for the Nessyahu-Tadmor scheme.

The scheme, limiter and effects a run calls for are encoded in one integer ``code`` (decimal digits,
see :func:`make_code`) that every kernel takes at run time: one compile (cached on disk) serves every
combination, and each effect test is a loop-invariant, well-predicted branch. (Measured 2026-12-16:
compiling each combination with ``code`` a numba literal makes the KT step another 20-30 % faster, but
costs a full compile, 10-15 s, per combination, and the default tests use 27 of them; opt-in:
:func:`advance_for`.) One digit is the exception: the KT reconstruction and fluxes (:func:`_kt_recon`)
are compiled once per limiter in their hot call, with the limiter a numba literal (the digit that
matters for speed; four compiles, and one for the few cells next to the wall). The array indices of
the kernels are compiled unsigned (:func:`_kernel`).

Every kernel here has a plain-numpy twin (``*_np``) that updates *all* cells; ``tests/unit`` holds them
equal. The pointwise laws come from the core (:mod:`savage_hutter.physics`), jitted, never rewritten.
"""

from __future__ import annotations

import ast
import inspect
import math
import os
import textwrap

import numpy as np
from numba import njit

from savage_hutter import physics as _phys

__all__ = ["G", "make_code", "decode", "advance"]

# ---------------------------------------------------------------------------------------------------
# unsigned array indices
# numba wraps every signed integer index (``a[i]`` reads ``a[i + len(a)]`` when i < 0): a compare, an add and
# a select per access, and the array lengths stay live in registers, which in the KT stage spills the
# loops' pointers to the stack. Every index in these kernels is >= 0 by construction (the ghost cells
# cover every stencil), so :func:`_kernel` rewrites each variable index ``a[expr]`` of a kernel into
# ``a[np.uint64(expr)]`` before numba compiles it (the same bits, no wraparound): the KT step runs about
# 1.5x faster, with bit-identical results. The source is left as written. Set the environment variable
# EULERIAN_SIGNED_INDICES=1 (before import) to compile the kernels as written, e.g. to compare; run
# with NUMBA_BOUNDSCHECK=1 to check that no index is out of range (a negative one would be huge).
_UNSIGNED = os.environ.get("EULERIAN_SIGNED_INDICES", "0") in ("", "0")


class _Unsign(ast.NodeTransformer):
    """``a[e]`` -> ``a[np.uint64(e)]`` for every index ``e`` that is not a constant or a slice."""

    @staticmethod
    def _wrap(e):
        if isinstance(e, (ast.Constant, ast.Slice)) or (isinstance(e, ast.UnaryOp)
                                                          and isinstance(e.operand, ast.Constant)):
            return e
        return ast.Call(func=ast.Attribute(value=ast.Name(id="np", ctx=ast.Load()), attr="uint64",
                                           ctx=ast.Load()), args=[e], keywords=[])

    def visit_Subscript(self, node):
        self.generic_visit(node)
        if isinstance(node.slice, ast.Tuple):
            node.slice.elts = [self._wrap(e) for e in node.slice.elts]
        else:
            node.slice = self._wrap(node.slice)
        return node


def _unsigned_indices(fn):
    """``fn`` recompiled from its own source with unsigned array indices (same file, lines, globals);
    ``fn`` itself where its source cannot be read (e.g. an installation without .py files)."""
    try:
        src = inspect.getsource(fn)
    except (OSError, TypeError):
        return fn
    tree = ast.parse(textwrap.dedent(src))
    fdef = tree.body[0]
    fdef.decorator_list = []
    _Unsign().visit(fdef)
    ast.increment_lineno(tree, fn.__code__.co_firstlineno - 1)
    ast.fix_missing_locations(tree)
    ns: dict = {}
    exec(compile(tree, fn.__code__.co_filename, "exec"), fn.__globals__, ns)
    new = ns[fn.__name__]
    new.__qualname__ = fn.__qualname__
    new.__doc__ = fn.__doc__
    return new


_AS_WRITTEN: dict = {}   # name -> the kernel's python function as written (tests compile it signed)


def _kernel(fn):
    """``njit(cache=True)`` of ``fn`` with unsigned array indices (see above) and numpy's error model.

    ``error_model="numpy"``: a float division by zero gives inf/nan (caught by the march's finiteness
    checks) instead of numba's test-and-raise on every division, which costs ~5-15 % of the KT step.
    No division in these kernels divides by zero (it would have raised), so the results are the same.
    """
    _AS_WRITTEN[fn.__name__] = fn
    return njit(cache=True, error_model="numpy")(_unsigned_indices(fn) if _UNSIGNED else fn)


G = 5  # ghost cells each side (the NT pair reads 4 cells beyond the updated range, its margin slopes 5)
# a wave speed above 1e6 sqrt(g L) is a blow-up, not a flow: the march stops with an error (no hang)
A_COLLAPSE = 1e-6
# KT: the largest CFL number ``a2 dt / dx`` of the second stage accepted (F21, :func:`_kt_pair`): the CFL
# condition of the three-cell stencil (Clawpack's cfl_max), and the retries of one step
KT_CFL_MAX = 1.0
KT_MAX_REJECT = 8

# core pointwise laws, jitted (not rewritten)
_cu = njit(cache=True)(_phys.coulomb_update)
# KT: the stopping rule exact also across a reversal within the step (F25: the delayed reversal of
# ``coulomb_update``, aliased by a turning point sweeping over the grid, roughens a pressureless flow)
_cux = njit(cache=True)(_phys.coulomb_update_exact)
_basal = njit(cache=True)(_phys.basal_resistance)
_dragr = njit(cache=True)(_phys.drag_resistance)
_vmu = njit(cache=True)(_phys.variable_mu)
_selk = njit(cache=True)(_phys.select_k)


# indices into the float parameter vector ``par``
P_EPS, P_KACT, P_KPASS, P_MU, P_MUF, P_MUR, P_COE, P_HDRY, P_DX, P_CFL, P_HFRONT, P_AFLOOR, P_DUMIN, P_HREST, P_KSLOPE, P_OUTLET, P_NTPROJ = range(17)
P_SIZE = 17
#: values of par[P_OUTLET]: the lower end (see :func:`fill_ghosts`)
OUTLETS = {"transmissive": 0.0, "outflow": 1.0}
#: values of par[P_KSLOPE]: which velocity difference's sign selects K (Eq. 13), see :func:`_kslope`
K_SLOPES = {"limited": 0.0, "central": 1.0}
#: values of par[P_NTPROJ]: NT's projection back onto the base grid (the memory projection of :func:`nt_half`)
NT_PROJECTIONS = {"limited": 0.0, "memory": 1.0}
# indices into the persistent integer (ist) and float (fst) vectors of :func:`advance`
ST_STEPS, ST_LO, ST_HI, ST_BAD, ST_UPDATES, ST_MAXSTEPS, ST_INIT, ST_PARTIAL, ST_REJECTED, ST_KEEP = range(10)
ST_ISIZE = 10
ST_MASS_OUT, ST_DT, ST_CLIPPED, ST_FILM, ST_REAR, ST_OUTPART, ST_CREEP, ST_CAPPED = range(8)
ST_FSIZE = 8


# status returned by advance
REACHED, AT_REST, NONFINITE, STEP_LIMIT, EMPTY, DT_COLLAPSE = 0, 1, 2, 3, 4, 5

SCHEMES = {"kt": 0, "nt": 1}
LIMITERS = {"minmod": 0, "vanleer": 1, "superbee": 2, "mc": 3}
BETA_GRADIENT = {"none": 0, "source": 1}


def make_code(scheme: int, limiter: int, pressure: int, friction: int, curvature: int, drag: int,
              beta_gradient: int) -> int:
    """The integer that selects scheme, limiter and effects (one decimal digit per choice).

    ``pressure``: 0 absent, 1 constant K, 2 active/passive by the sign of du/dxi; ``friction``: 0
    Coulomb, 1 variable (Eq. 20); ``curvature``, ``drag``: 0/1; ``beta_gradient``: 0 none, 1 source.
    """
    return (scheme * 1000000 + limiter * 100000 + pressure * 10000 + friction * 1000 + curvature * 100
            + drag * 10 + beta_gradient)


def decode(code: int) -> tuple[int, int, int, int, int, int, int]:
    """Inverse of :func:`make_code` (python side)."""
    return tuple((code // 10 ** k) % 10 for k in (6, 5, 4, 3, 2, 1, 0))  # type: ignore[return-value]


# ---------------------------------------------------------------------------------------------------
# scalar helpers
@_kernel
def _limit(a, b, lim):
    """TVD-limited slope from the one-sided differences a (left) and b (right)."""
    if a * b <= 0.0:
        return 0.0
    s = 1.0 if a > 0.0 else -1.0
    aa = abs(a)
    bb = abs(b)
    if lim == 0:  # minmod
        return s * min(aa, bb)
    if lim == 1:  # van Leer
        return 2.0 * a * b / (a + b)
    if lim == 2:  # superbee
        return s * max(min(2.0 * aa, bb), min(aa, 2.0 * bb))
    # monotonized central
    return s * min(2.0 * aa, 2.0 * bb, 0.5 * (aa + bb))


@_kernel
def _hslope(h, i, lim, thr):
    """Slope of h in cell i: the TVD limiter inside the pile, the wet/dry margin rule at its edges.

    At a margin the thickness has a kink (it vanishes with a finite slope), so a difference taken
    across the kink measures neither side's slope, and the limiter, comparing it with the inner
    difference, clips the slope (minmod: to the smaller, a first-order flattening that diffuses the
    kink and lets the margin run ahead). A cell counts as *outside* the pile when ``h <= thr``
    (``h_front``: the thickness that defines the front and the rear). A wet cell with an outside
    neighbour on one side (the margin cell) or with a margin cell there (the cell next to it), and
    not on both sides, takes the one-sided difference on its inner side, ``h_i - h_{i-1}`` (for a
    margin on the right), provided h falls towards the margin; it is bounded only so that the face
    values stay within the neighbouring averages: ``|s| <= 2 h_i`` in the margin cell (face value >= 0
    towards the outside) and ``|s| <= 2 |h_{i+1} - h_i|`` next to it. Otherwise, and for every cell
    inside the pile, the limiter's slope. Reads ``h[i-2 .. i+2]``.
    ``lim = 4`` (NT's slope in a cell that has not flowed, :func:`nt_half`): MC's slope inside the pile,
    and next to the margin cell the slope at its centre of the parabola through its average and its two
    inner neighbours', ``(3 d1 - d2)/2`` with d1, d2 the inner differences (exact for a linear or
    parabolic profile; the difference into the margin cell is not used), within the same bound and the
    inner face value's (``|s| <= 2 |d1|``), and >= 0.
    """
    return _slope5(h[i - 2], h[i - 1], h[i], h[i + 1], h[i + 2], lim, thr)


@_kernel
def _wall_slope(h, k, s, thr):
    """The slope of cell k next to the wall at xi = 0, given ``s``, its slope by :func:`_hslope` (the
    slope of every other cell, returned unchanged). KT's reconstruction and the static test of
    :func:`held_cells` for KT; NT (projection and static test) does not take it (see below).

    The wall mirrors h (even) and q (odd) across xi = 0 (:func:`fill_ghosts`). The even image has a
    kink at the wall wherever ``h_xi != 0`` there, as a margin has: a difference taken across the wall
    measures neither side's slope, and the limiter, comparing it with the inner one, flattens the
    wall cell (its slope is 0 whatever the profile). Where h rises away from the wall that flattened
    cell holds its volume too close to the wall: KT's diffusion at the face to the next cell moves
    volume into it, upslope, and the wall face carries ``beta h_0^2/2`` against a cap's margin on it
    (stress_findings.md F23, F29). So, where h rises away from the wall (and only there; where it
    falls, e.g. behind a shock reflected at the wall, the limiter keeps the wall cell flat: a
    one-sided slope would overshoot the wall face above both averages), the wall cell G takes its
    inner difference ``b = h_1 - h_0 > 0`` bounded by ``2 h_0`` (the wall face value >= 0: the wet/dry
    margin cell's rule of :func:`_hslope`), and its mirror image G-1 the opposite slope (so the
    reconstruction stays even across the wall: no mass flux through it). Exact for a linear h at the
    wall (a margin on it or not). A wall cell thinner than ``thr`` keeps the rules of :func:`_hslope`.

    NT's projection onto the staggered grid and back moves 9/64 of ``h_xi dx^2`` per pair into the
    flat wall cell of a linear h (with this rule and the same rule for the first staggered cell: none).
    Those rules were tried (session 6, branch f29; session 8, wall8) and are not taken: they let a rear
    leave the wall that NT held there, and NT's coarse meshes then roughen the pile where it turns back
    (fuzz: 19 sign changes of the second difference at 16 cells, stress_findings.md F29 wall8 addendum).
    """
    if k == G or k == G - 1:
        rises, r = _wall_rule(h[G], h[G + 1], thr)
        if rises:
            return r if k == G else -r
    return s


@_kernel
def _wall_rule(h0, h1, thr):
    """The rule of :func:`_wall_slope` from the thicknesses h0, h1 of the wall cell G and the next one
    (scalars, for :func:`_kt_recon`): (whether it applies, the wall cell's slope)."""
    b = h1 - h0
    if h0 > thr and b > 0.0:
        return True, (b if b < 2.0 * h0 else 2.0 * h0)
    return False, 0.0


@_kernel
def _wall_wedge(h, k, s1, thr):
    """The sub-cell wedge of the wall cell G (and of its mirror image G-1): (side, s) as :func:`_wedge`,
    (0, 0.0) for every other cell (base grid).

    Where h rises away from the wall (the rule of :func:`_wall_slope`) and the wall cell holds less
    than half the slope ``s = s1`` of the next cell (G+1, given by the caller: the slope of that cell its
    scheme uses), ``h_0 < s/2``, the pile's rear margin has left the wall
    and lies inside the wall cell: the wall face is outside the pile, as the outside face of a margin
    cell is. The wall cell then holds the wedge of :func:`_wedge` (side -1: outside towards the wall;
    h 0 at the wall face, ``sqrt(2 h_0 s)`` at the inner one) and its image the mirrored wedge (side
    +1). The mirror's flat wall cell fed such a cell from the next one through KT's central diffusion
    while all of it moved away from the wall: a film that crept downslope for ever without draining,
    its volume moved upslope (stress_findings.md F29). KT and :func:`held_cells` only (see
    :func:`_wall_slope`)."""
    if k == G or k == G - 1:
        if _wall_wedged(h[G], h[G + 1], h[G + 2], s1, thr):
            return (-1 if k == G else 1), s1
    return 0, 0.0


@_kernel
def _wall_wedged(h0, h1, h2, s1, thr):
    """Whether the wall cell holds the wedge of :func:`_wall_wedge`, from the thicknesses h0, h1, h2 of the
    cells G, G+1, G+2 and the slope s1 of G+1 (scalars, for :func:`_kt_recon`)."""
    return h0 > thr and h1 > h0 and h1 > thr and h2 > thr and s1 > 0.0 and h0 < 0.5 * s1


@_kernel
def _wall_faces(h, k, s1, thr, hw, he):
    """Face values (west, east) of cell k given those of :func:`_faces5`, ``hw, he``: the wall wedge's
    (:func:`_wall_wedge`) for the wall cell and its image when it holds one, else ``hw, he``."""
    side, s = _wall_wedge(h, k, s1, thr)
    if side == -1:
        return 0.0, math.sqrt(2.0 * h[G] * s)
    if side == 1:
        return math.sqrt(2.0 * h[G] * s), 0.0
    return hw, he


@_kernel
def _slope5(hm2, hm, h0, hp, hp2, lim, thr):
    """:func:`_hslope` of a cell with thickness h0 and neighbours hm2, hm | hp, hp2 (scalars: no array
    is passed in the hot loops)."""
    a = h0 - hm
    b = hp - h0
    if h0 > thr:
        rd = hp <= thr
        ld = hm <= thr
        rm = (not rd) and hp2 <= thr
        lm = (not ld) and hm2 <= thr
        if (rd or rm) and not (ld or lm):
            if a < 0.0 and (rd or b < 0.0):
                bound = 2.0 * h0 if rd else -2.0 * b
                if lim == 4 and rm:
                    # second order: the slope at the centre of the parabola through this cell's and its
                    # two inner neighbours' averages, within the face-value bounds
                    sq = -(1.5 * a - 0.5 * (hm - hm2))
                    return -min(max(sq, 0.0), -2.0 * a, bound)
                return a if -a < bound else -bound
        elif (ld or lm) and not (rd or rm):
            if b > 0.0 and (ld or a > 0.0):
                bound = 2.0 * h0 if ld else 2.0 * a
                if lim == 4 and lm:
                    sq = 1.5 * b - 0.5 * (hp2 - hp)
                    return min(max(sq, 0.0), 2.0 * b, bound)
                return b if b < bound else bound
    return _limit(a, b, lim)


@_kernel
def _wedge(h, i, lim, thr):
    """The sub-cell wedge of a partly filled margin cell i: (side, s), side = +1 (outside on the right),
    -1 (on the left) or 0 (no wedge), ``s > 0`` the inner slope (the neighbour's, per cell).

    A margin cell (outside neighbour on one side, two wet cells on the other) holding less than half
    its inner neighbour's slope, ``h_i < s/2``, is only partly filled: h there is the inner profile
    continued to a sub-cell margin, a wedge of slope ``s`` that holds the cell's volume and ends
    ``sqrt(2 h_i / s)`` cells from the inner face. A linear profile with a margin inside the cell is
    represented exactly; at ``h_i = s/2`` the wedge fills the cell and the linear reconstruction of
    :func:`_hslope` takes over continuously. Reads ``h[i-3 .. i+3]``.
    """
    h0 = h[i]
    if h0 > thr:
        if h[i + 1] <= thr and h[i - 1] > thr and h[i - 2] > thr:
            s = -_hslope(h, i - 1, lim, thr)
            if s > 0.0 and h0 < 0.5 * s:
                return 1, s
        elif h[i - 1] <= thr and h[i + 1] > thr and h[i + 2] > thr:
            s = _hslope(h, i + 1, lim, thr)
            if s > 0.0 and h0 < 0.5 * s:
                return -1, s
    return 0, 0.0


@_kernel
def _hfaces(h, i, lim, thr):
    """Face values (west, east) of h in cell i (KT, and the static drive of :func:`held_cells`).

    Linear with the slope of :func:`_hslope`; in a partly filled margin cell (:func:`_wedge`) the
    wedge's: ``sqrt(2 h_i s)`` at the inner face (at most ``h`` of the inner neighbour: within the
    neighbouring averages) and 0 towards the outside. The wedge holds a draining rear cell's volume
    at its inner face, so the cell empties in finite time as the exact margin passes (a linear
    reconstruction drains it only exponentially and leaves a film behind the rear); its outflow is
    bounded by the cell's content in :func:`kt_stage`.
    """
    side, s = _wedge(h, i, lim, thr)
    if side == 1:
        return math.sqrt(2.0 * h[i] * s), 0.0
    if side == -1:
        return 0.0, math.sqrt(2.0 * h[i] * s)
    sl = _hslope(h, i, lim, thr)
    return h[i] - 0.5 * sl, h[i] + 0.5 * sl


@_kernel
def _faces5(hm2, hm, h0, hp, hp2, sm, s0, sp, thr):
    """:func:`_hfaces` of a cell (thickness h0, neighbours hm2, hm | hp, hp2) from the slopes sm, s0, sp
    of :func:`_hslope` of the cell and its two neighbours, computed once per cell."""
    if h0 > thr:
        if hp <= thr:
            if hm > thr and hm2 > thr:
                s = -sm
                if s > 0.0 and h0 < 0.5 * s:
                    return math.sqrt(2.0 * h0 * s), 0.0
        elif hm <= thr and hp2 > thr:
            s = sp
            if s > 0.0 and h0 < 0.5 * s:
                return 0.0, math.sqrt(2.0 * h0 * s)
    return h0 - 0.5 * s0, h0 + 0.5 * s0


@_kernel
def _nt_margin5(hm2, hm, h0, hp, hp2, sm, s0, sp, thr):
    """:func:`_nt_margin` of a cell from the slopes sm, s0, sp of :func:`_hslope` computed once per cell."""
    side = 0
    s = 0.0
    if h0 > thr:
        if hp <= thr:
            if hm > thr and hm2 > thr:
                s = -sm
                if s > 0.0 and h0 < 0.5 * s:
                    side = 1
        elif hm <= thr and hp2 > thr:
            s = sp
            if s > 0.0 and h0 < 0.5 * s:
                side = -1
    if side == 0:
        return s0, h0, False
    sw, centre = _wedge_halves(h0, s, side)
    return sw, centre, True


@_kernel
def _wedge_halves(h0, s, side):
    """The NT reading of a margin wedge (see :func:`_nt_margin`): the slope that gives the wedge's two
    half volumes (signed by ``side``) and its value at the cell centre."""
    top = math.sqrt(2.0 * h0 * s)
    ell = 2.0 * h0 / top
    outer = 0.5 * s * (ell - 0.5) * (ell - 0.5) if ell > 0.5 else 0.0
    centre = top * (1.0 - 0.5 / ell) if ell > 0.5 else 0.0
    sw = 8.0 * (outer - 0.5 * h0)
    return (sw if side == 1 else -sw), centre


@_kernel
def _nt_margin(h, k, lim, thr):
    """The reconstruction of cell k for NT: (slope, centre value, wedge?).

    NT reads a reconstruction only through the volumes of the cell's two halves (``h/2 +- s/8``) and
    the value at the cell centre (where the predictor evaluates the flux). Inside the pile: the slope
    of :func:`_hslope` and the cell average. For the wedge of :func:`_wedge` (inner face value
    ``top = sqrt(2 h s)``, length ``l = 2 h / top`` cells): the slope that gives its half volumes (the
    outer half holds ``s (l - 1/2)^2 / 2`` when ``l > 1/2``, nothing otherwise; ``|slope| <= 4 h``, so
    both halves are >= 0) and its value at the centre, ``top (1 - 1/(2 l))`` or 0: no flux at the
    centre of a cell whose wedge ends before it.
    """
    side, s = _wedge(h, k, lim, thr)
    h0 = h[k]
    if side == 0:
        return _hslope(h, k, lim, thr), h0, False
    sl, centre = _wedge_halves(h0, s, side)
    return sl, centre, True


@_kernel
def _vel(h, q, h_dry):
    """Desingularized velocity: q/h where h >= h_dry, 2 h q / (h^2 + h_dry^2) below (-> 0 as h -> 0)."""
    if h >= h_dry:
        return q / h
    return 2.0 * h * q / (h * h + h_dry * h_dry)


@_kernel
def _kslope(h, uc, i, hw):
    """The velocity difference across cell i whose sign selects K with ``k_slope="central"`` (Eq. 13):
    ``(u_{i+1} - u_{i-1}) / 2``, the sign of du/dxi as the Lagrangian scheme takes it at a node; one-sided
    where a neighbour is thinner than ``hw`` (h_front: the velocity of a film or of the diffusive tail
    ahead of a front is no velocity of the flow), 0 with no such neighbour.

    The alternative, ``k_slope="limited"``, takes the TVD-limited velocity slope of the reconstruction,
    which is 0 at every local extremum of u, so K = K_act in every such cell whatever the trend of the
    flow. Where the flow is nearly rigid (du/dxi ~ 0 over a long stretch, as in the run-out zone) the
    two choices put K_act or K_pass on different cells, and K jumps by K_pass / K_act there: the runout
    depends on this choice at the 0.1 L level (pluss87, see eulerian.solve)."""
    wl = h[i - 1] > hw
    wr = h[i + 1] > hw
    if wl and wr:
        return 0.5 * (uc[i + 1] - uc[i - 1])
    if wl:
        return uc[i] - uc[i - 1]
    if wr:
        return uc[i + 1] - uc[i]
    return 0.0


@_kernel
def _beta(code, du, cosz, par):
    """beta = eps K cos zeta with K by the sign of du/dxi (Eq. 13; a slope |du| <= par[P_DUMIN] counts
    as 0, hence K_act); 0 without earth pressure."""
    return _beta_s((code // 10000) % 10, du, cosz, par[P_EPS], par[P_KACT], par[P_KPASS], par[P_DUMIN])


@_kernel
def _beta_s(pr, du, cosz, eps, kact, kpass, dumin):
    """:func:`_beta` with the pressure digit and the parameters passed as scalars (hoisted out of the
    reconstruction loop: numba cannot prove that the work rows written there leave ``par`` alone)."""
    if pr == 0:
        return 0.0
    if pr == 1:
        return eps * kact * cosz
    # a velocity difference below dumin (par[P_DUMIN] = strain-rate threshold * dx) is no gradient:
    # without this dead band a uniform flow, or a deposit nearly at rest, flips K between K_act and
    # K_pass from cell to cell on noise, and the pressure jumps this causes keep the noise alive
    if abs(du) <= dumin:
        du = 0.0
    return eps * _selk(du, kact, kpass) * cosz


@_kernel
def _resist(code, u, h, zeta, lamk, x, rb, par, rear, front):
    """Resisting acceleration R >= 0 of the stopping rule: basal Coulomb friction (+ curvature load), Eqs. (1), (3), (20).

    The drag of Eq. (1) is not in R: it is applied implicitly by :func:`_drag` after the stopping rule.

    ``rb`` is the core's basal resistance of the cell without curvature load, evaluated once at set-up
    (constant Coulomb friction: R does not depend on u then, and the cosine need not be taken again).
    """
    fr = (code // 1000) % 10
    curv = (code // 100) % 10
    dr = (code // 10) % 10
    if fr == 0 and curv == 0:
        r = rb
    else:
        lk = lamk if curv == 1 else 0.0
        if fr == 0:
            mu = par[P_MU]
        else:
            mu = _vmu(x, rear, front, par[P_MUF], par[P_MUR])
        r = _basal(u, zeta, lk, mu)
    return r


@_kernel
def _drag(code, q, h, par, dt):
    """Drag of Eq. (1), ``(c/eps) u^2 / h``, applied implicitly after the stopping rule.

    ``u_new + dt (c/eps) u_new |u_new| / max(h, h_dry) = u`` (u = q/h the velocity the Coulomb
    stopping rule left), solved in closed form: ``q_new = 2 q / (1 + sqrt(1 + 4 k |q| / h))`` with
    ``k = dt (c/eps) / max(h, h_dry)`` (|q|/h = |u|). It never reverses motion, never blows up however thin the
    layer, and relaxes a thin film to its terminal speed instead of stopping it and letting it
    restart every step (which an explicit drag at the stage's start velocity, or at a predicted
    velocity the stopping rule set to 0, does). Without drag in the scene: q unchanged.
    """
    if (code // 10) % 10 == 0 or q == 0.0 or h <= 0.0:
        return q
    hh = h if h > par[P_HDRY] else par[P_HDRY]
    k = dt * par[P_COE] / hh
    return 2.0 * q / (1.0 + math.sqrt(1.0 + 4.0 * k * abs(q) / h))


# ---------------------------------------------------------------------------------------------------
# boundaries
@_kernel
def fill_ghosts(h, q, n, oneway):
    """Wall at xi = 0 (mirror: h even, q odd); zero-gradient at the lower end (a copy of the last cell),
    except that with ``oneway`` (``outlet="outflow"``, the default) nothing re-enters: while the last
    cell flows back (q < 0) the ghosts are dry (h = q = 0). What crossed the end has left the bed
    (``mass_out``); a copy would feed a flow that turns back at the end with mass and momentum from
    beyond it (stress_findings.md F20). ``outlet="transmissive"`` keeps the copy: the continuation of
    a uniform state beyond the end (the infinite layer of the shock test)."""
    back = oneway and q[G + n - 1] < 0.0
    for k in range(G):
        h[G - 1 - k] = h[G + k]
        q[G - 1 - k] = -q[G + k]
        if back:
            h[G + n + k] = 0.0
            q[G + n + k] = 0.0
        else:
            h[G + n + k] = h[G + n - 1]
            q[G + n + k] = q[G + n - 1]


@_kernel
def fill_ghosts_stag(h, q, n, oneway):
    """Staggered grid: cell G-1 is centred on the wall (q = 0 there), mirror beyond; at the lower end
    the rule of :func:`fill_ghosts` (a copy, or dry while the last cell flows back when ``oneway``)."""
    q[G - 1] = 0.0
    for k in range(1, G):
        h[G - 1 - k] = h[G - 1 + k]
        q[G - 1 - k] = -q[G - 1 + k]
    back = oneway and q[G + n - 1] < 0.0
    for k in range(1, G + 1):
        if G + n - 1 + k < h.size:
            if back:
                h[G + n - 1 + k] = 0.0
                q[G + n - 1 + k] = 0.0
            else:
                h[G + n - 1 + k] = h[G + n - 1]
                q[G + n - 1 + k] = q[G + n - 1]


# ---------------------------------------------------------------------------------------------------
# static friction: which cells are held at rest
@_kernel
def held_cells(code, h, q, rested, held, geo, geos, par, i0, i1, rear, front, n, dsv, rsv):
    """Mark cells held by static friction, i in [i0, i1]: at rest and the static drive within friction.

    The static drive is exactly what the KT update computes for a neighbourhood at rest:
    ``-(P_{i+1/2} - P_{i-1/2})/dx + h sin zeta (+ h^2/2 dbeta/dxi)``, ``P = (beta_L h_L^2 + beta_R h_R^2)/4``
    from the limited reconstruction, K = K_act (du/dxi = 0). A cell that stayed at rest through the
    last step (``rested``, decided by the scheme's own stopping rule) also counts as held. Static
    friction is a constraint on a static region, not on a cell: a cell at rest whose own drive exceeds
    its friction is still held when, together with a neighbour held on its own, the pair is (the
    pressure at their common face is internal to the pair and cancels): the thin edge cell of a pile
    is pushed by the pressure of its thick neighbour, which its own friction alone cannot balance.
    Chains (F23): a maximal run [a, b] of wet cells at rest held neither alone nor in a pair is held
    as a whole when the block it forms with the wet cells at rest held alone that adjoin it (on both
    sides, up to the first cell that is not; at least one) satisfies ``|sum d| <= sum R`` (the
    internal face pressures cancel), every face of the run holds (:func:`_faces_hold`), and no
    moving wet neighbour (q != 0, h > h_rest) adjoins the run (a run that a moving mass pushes is its
    front, not a static region). A run that fails any of these is left unheld as a whole. The case
    it was made for (F23): a cap against the wall on the static threshold, whose wall cell (flat by the
    mirror, the wall face carrying ``beta h_0^2/2``) was driven beyond its friction while the block of
    three cells held; with F29's wall rules (:func:`_wall_slope`, KT only: the static drive is KT's
    reconstruction) that cell is held on its own; NT's reconstruction keeps the flat wall cell, and so
    does its static test (with the rules there, pluss87 NT's front at 100 cells moved by 1.5e-3 and the
    runout ladder's increments lost their order). Steps in a pile's thickness still make such blocks
    (tests/unit: a random-walk box on its threshold).
    The chains are looked for between the first and last cell the pairs left unheld (no extra scan).
    Every held wet cell must also be in static equilibrium across its faces (:func:`_faces_hold`).
    ``dsv``, ``rsv``: work arrays for the drives and resistances of the cells at rest.
    """
    lim = (code // 100000) % 10
    bg = code % 10
    dx = par[P_DX]
    hd = par[P_HDRY]
    hf = par[P_HFRONT]
    # the wall rules (KT's reconstruction) act where the wall cell is thicker than wt: never for NT
    wt = hf if (code // 1000000) % 10 == 0 else math.inf
    last = -10          # the last cell whose neighbourhood was reconstructed (its values are reused)
    hW0 = hE0 = hWp = hEp = 0.0
    bm = b0 = bp = 0.0
    s0 = sp = sq = 0.0
    lone = False        # some wet cell at rest is not held on its own (the pairs below)
    for i in range(i0, i1 + 1):
        # (dsv, rsv are written for the wet cells at rest only: the pairs read no other)
        if q[i] != 0.0:
            held[i] = False
            continue
        if h[i] <= hd:
            held[i] = True
            continue
        # faces of cells i-1, i, i+1 as kt_stage reconstructs them (wet/dry margin rule included), from
        # the slopes of cells i-2 .. i+2 (_faces5, as _hfaces); in a run of cells at rest (the last cell
        # was i-1) its faces, betas and slopes are moved along and only cell i+2's slope is new
        if last == i - 1:
            hEm = hE0
            hW0 = hWp
            hE0 = hEp
            bm = b0
            b0 = bp
            s0 = sp
            sp = sq
        else:
            bm = _beta(code, 0.0, geo[3, i - 1], par)
            b0 = _beta(code, 0.0, geo[3, i], par)
            sn = _wall_slope(h, i - 2, _hslope(h, i - 2, lim, hf), wt)
            sm = _wall_slope(h, i - 1, _hslope(h, i - 1, lim, hf), wt)
            s0 = _wall_slope(h, i, _hslope(h, i, lim, hf), wt)
            sp = _wall_slope(h, i + 1, _hslope(h, i + 1, lim, hf), wt)
            hEm = _faces5(h[i - 3], h[i - 2], h[i - 1], h[i], h[i + 1], sn, sm, s0, hf)[1]
            hW0, hE0 = _faces5(h[i - 2], h[i - 1], h[i], h[i + 1], h[i + 2], sm, s0, sp, hf)
            if i <= G + 1:
                # the wall cell's wedge and its image (_wall_wedge)
                hEm = _wall_faces(h, i - 1, _hslope(h, G + 1, lim, hf), wt, 0.0, hEm)[1]
                hW0, hE0 = _wall_faces(h, i, _hslope(h, G + 1, lim, hf), wt, hW0, hE0)
        bp = _beta(code, 0.0, geo[3, i + 1], par)
        sq = _wall_slope(h, i + 2, _hslope(h, i + 2, lim, hf), wt)
        hWp, hEp = _faces5(h[i - 1], h[i], h[i + 1], h[i + 2], h[i + 3], s0, sp, sq, hf)
        if i + 1 <= G:
            hWp, hEp = _wall_faces(h, i + 1, _hslope(h, G + 1, lim, hf), wt, hWp, hEp)
        last = i
        pl = 0.25 * (bm * hEm * hEm + b0 * hW0 * hW0)
        pr = 0.25 * (b0 * hE0 * hE0 + bp * hWp * hWp)
        drive = -(pr - pl) / dx + h[i] * geo[2, i]
        if bg == 1:
            drive += 0.5 * h[i] * h[i] * (bp - bm) / (2.0 * dx)
        r = h[i] * _resist(code, 0.0, h[i], geo[1, i], geo[4, i], geo[0, i], geo[5, i], par, rear, front)
        dsv[i] = drive
        rsv[i] = r
        held[i] = rested[i] or abs(drive) <= r
        if held[i]:
            held[i] = _faces_hold(code, h, q, i, geos, par, rear, front, n)
        if not held[i]:
            lone = True
    # pairs: a wet cell at rest not held alone, next to a wet cell held alone
    left = False        # some wet cell at rest is held neither alone nor in a pair (the chains below) ...
    clo = i1            # ... the first and the last such cell (the chains are looked for between them)
    chi = i0
    for i in range(i0, i1 + 1 if lone else i0):
        if held[i] or q[i] != 0.0 or h[i] <= hd:
            continue
        ok = False
        for j in (i - 1, i + 1):
            if i0 <= j <= i1 and q[j] == 0.0 and h[j] > hd and abs(dsv[j]) <= rsv[j] and \
                    abs(dsv[i] + dsv[j]) <= rsv[i] + rsv[j]:
                ok = True
        if ok:
            held[i] = _faces_hold(code, h, q, i, geos, par, rear, front, n)
        if not held[i]:
            if not left:
                clo = i
            left = True
            chi = i
    # chains (F23): a maximal run [a, b] of wet cells at rest held neither alone nor in a pair, with
    # the wet cells at rest held alone that adjoin it on either side (at least one): the block holds
    # when |sum of drives| <= sum of resistances (its internal face pressures cancel) and every face
    # of the run holds; then the whole run is held (else none of it)
    i = clo
    while left and i <= chi:
        if held[i] or q[i] != 0.0 or h[i] <= hd:
            i += 1
            continue
        a = i
        b = i
        while b + 1 <= i1 and not held[b + 1] and q[b + 1] == 0.0 and h[b + 1] > hd:
            b += 1
        ds = 0.0
        rs = 0.0
        for k in range(a, b + 1):
            ds += dsv[k]
            rs += rsv[k]
        nb = 0
        j = a - 1
        while j >= i0 and held[j] and q[j] == 0.0 and h[j] > hd and abs(dsv[j]) <= rsv[j]:
            ds += dsv[j]
            rs += rsv[j]
            nb += 1
            j -= 1
        j = b + 1
        while j <= i1 and held[j] and q[j] == 0.0 and h[j] > hd and abs(dsv[j]) <= rsv[j]:
            ds += dsv[j]
            rs += rsv[j]
            nb += 1
            j += 1
        # (a run that a moving neighbour pushes is not a static region: it is the moving mass's front)
        pushed = (a - 1 >= G and q[a - 1] != 0.0 and h[a - 1] > par[P_HREST]) or \
            (b + 1 <= G + n - 1 and q[b + 1] != 0.0 and h[b + 1] > par[P_HREST])
        if nb > 0 and not pushed and abs(ds) <= rs:
            ok = True
            for k in range(a, b + 1):
                if not _faces_hold(code, h, q, k, geos, par, rear, front, n):
                    ok = False
                    break
            if ok:
                for k in range(a, b + 1):
                    held[k] = True
        i = b + 1


@_kernel
def _face_holds(code, h, j, geos, par, rear, front):
    """Static equilibrium across the face j+1/2 between two wet cells at rest (Eq. 3 with u = 0):
    ``min_{K in [K_act, K_pass]} |sin zeta - eps K cos zeta (h_{j+1} - h_j)/dx| <= R`` at the face (K
    set-valued at rest, like friction), within 1e-13 (round-off on a slope where friction balances
    gravity exactly): where :func:`_face_excess` is 0."""
    return _face_excess(code, h, j, geos, par, rear, front) == 0.0


@_kernel
def _faces_hold(code, h, q, i, geos, par, rear, front, n):
    """Both faces of cell i that it shares with a wet physical neighbour at rest (h > h_rest, q = 0)
    are held (a face to a moving neighbour is no static interface)."""
    thr = par[P_HREST]
    if h[i] <= thr:
        return True
    if (i - 1 >= G and h[i - 1] > thr and q[i - 1] == 0.0
            and not _face_holds(code, h, i - 1, geos, par, rear, front)):
        return False
    if (i + 1 <= G + n - 1 and h[i + 1] > thr and q[i + 1] == 0.0
            and not _face_holds(code, h, i, geos, par, rear, front)):
        return False
    return True


@_kernel
def _face_excess(code, h, j, geos, par, rear, front):
    """Signed excess of the static drive over friction at the face j+1/2 between two cells at rest
    (per unit mass, the K in [K_act, K_pass] nearest to holding): 0 where the face holds (within
    1e-13, as :func:`_face_holds`), else ``sgn(a) (|a| - R)``, ``a = sin zeta - eps K cos zeta hx``."""
    pr = (code // 10000) % 10
    hx = (h[j + 1] - h[j]) / par[P_DX]
    sz = geos[2, j]
    ba = _beta(code, 0.0, geos[3, j], par)
    bp = ba
    if pr == 2:
        bp = par[P_EPS] * par[P_KPASS] * geos[3, j]
    d1 = sz - ba * hx
    d2 = sz - bp * hx
    if d1 * d2 <= 0.0:
        return 0.0
    d = d1 if abs(d1) < abs(d2) else d2
    r = _resist(code, 0.0, 1.0, geos[1, j], geos[4, j], geos[0, j], geos[5, j], par, rear, front)
    e = abs(d) - r
    if e <= 1e-13:
        return 0.0
    return e if d > 0.0 else -e


@_kernel
def _face_transfer(code, h, j, geos, par, rear, front):
    """Thickness to move from cell j to cell j+1 (negative: the other way) that brings the gradient
    of the face j+1/2 to the nearest one static friction holds (for some K in [K_act, K_pass]); 0
    where the face holds or no gradient can (no earth pressure). At most what the giving cell has."""
    if _face_excess(code, h, j, geos, par, rear, front) == 0.0:
        return 0.0
    pr = (code // 10000) % 10
    ba = _beta(code, 0.0, geos[3, j], par)
    bp = ba
    if pr == 2:
        bp = par[P_EPS] * par[P_KPASS] * geos[3, j]
    if ba <= 0.0:
        return 0.0
    hx = (h[j + 1] - h[j]) / par[P_DX]
    sz = geos[2, j]
    r = _resist(code, 0.0, 1.0, geos[1, j], geos[4, j], geos[0, j], geos[5, j], par, rear, front)
    if sz - ba * hx > 0.0:
        c = sz - r          # driven downslope: the smallest gradient that holds, beta hx = sz - R
        hxs = c / bp if c > 0.0 else c / ba
    else:
        c = sz + r          # driven upslope: the largest gradient that holds, beta hx = sz + R
        hxs = c / ba if c >= 0.0 else c / bp
    d = 0.5 * (hxs - hx) * par[P_DX]
    if d > h[j]:
        d = h[j]
    elif -d > h[j + 1]:
        d = -h[j + 1]
    return d


@_kernel
def settle_faces(code, h, q, rested, frozen, i0, i1, geos, par, rear, front):
    """A deposit that has come to rest by the update's own (cell) balances, but has faces that static
    friction does not hold (the face balance of :func:`_face_holds`), gives way there: between two wet
    cells (h > h_rest) that stayed at rest through the last step, the thickness that brings the face
    to the nearest gradient friction holds moves across it (conservative; left to right, each face
    seeing those settled before it; frozen cells are not touched). Returns the number of faces moved."""
    thr = par[P_HREST]
    m = 0
    for j in range(i0, i1):
        if frozen[j] or frozen[j + 1] or not (rested[j] and rested[j + 1]):
            continue
        if q[j] != 0.0 or q[j + 1] != 0.0 or h[j] <= thr or h[j + 1] <= thr:
            continue
        d = _face_transfer(code, h, j, geos, par, rear, front)
        if d != 0.0:
            h[j] -= d
            h[j + 1] += d
            m += 1
    return m


@_kernel
def _end_game(code, h, q, held, flowed, lo, hi, geo, geos, par, rear, front, n, tau):
    """The stopping criterion of both schemes: has the deposit on [lo, hi] come to rest up to the creep
    that NT's staggered averaging and KT's stage updates sustain (see the module docstring of
    :mod:`eulerian`)? Returns 0 (no), 1 (at rest: the state is final once those cells are stopped) or
    2 (they may be stopped, but some face does not hold: :func:`advance` stops them and settles).

    Not 0: every cell there that is not held is a film (``h <= h_rest``) or has flowed (``flowed``: it
    was once faster than the threshold, set by :func:`advance`) and is slower than the speed friction
    removes in one step of the march, ``|u| <= tau R`` (``tau = 2 dt`` for the NT pair, ``dt`` for KT;
    R the basal resistance per unit mass). 1: also every face between two cells thicker than
    ``h_rest``, the faces to the frozen cells at both ends included, is in static equilibrium for some K
    in [K_act, K_pass] (:func:`_face_holds`). Where such a balance exists, the stopping rule stops a
    cell that slow within one step: the threshold is the rule's own, O(dx) at fixed CFL, and vanishes
    under refinement."""
    thr = par[P_HREST]
    g0 = G
    g1 = G + n - 1
    for i in range(lo, hi + 1):
        if held[i] or h[i] <= thr:
            continue
        if not flowed[i]:
            return 0
        u = _vel(h[i], q[i], par[P_HDRY])
        r = _resist(code, u, h[i], geo[1, i], geo[4, i], geo[0, i], geo[5, i], par, rear, front)
        if abs(u) > tau * r:
            return 0
    for j in range(max(lo - 1, g0), min(hi, g1 - 1) + 1):
        if h[j] > thr and h[j + 1] > thr and not _face_holds(code, h, j, geos, par, rear, front):
            return 2
    return 1


@_kernel
def frozen_cells(held, frozen, i0, i1, n):
    """Frozen: the cell and the cells within 2 of it are held (ghost neighbours count as held)."""
    for i in range(i0, i1 + 1):
        f = True
        for k in range(i - 2, i + 3):
            if G <= k < G + n and not held[k]:
                f = False
                break
        frozen[i] = f


@_kernel
def _excess_jump(hl, hr, bl, br, sl, sr, rsum, dx):
    """The jump of h that KT's central mass flux diffuses at the shock layer's face into a held cell where the
    plain diffusion would move volume up the free surface (:func:`_kt_recon`): the excess of the free-surface
    jump over what static friction holds.

    At rest Eq. (3) balances ``beta h_xi = sin zeta + F`` with ``|F| <= R`` (R the resistance at rest per
    unit mass). With the face's ``beta_f``, ``s_f`` and ``R_f`` the means of its two cells' (``rsum`` the
    sum of the two R), ``D = h_R - h_L - dx s_f / beta_f`` is the jump of ``h + B_g`` (``B_g`` the apparent
    bed of gravity, whose jump is ``-dx s_f / beta_f``) and ``T = dx R_f / beta_f`` the most friction holds
    (the apparent bed of the hydrostatic reconstruction with static friction: Audusse et al. 2004, Bouchut
    et al. 2003, wb10). Returns ``D - clip(D, -T, T)``, bounded by the cells' content to
    ``[-h_L, h_R]`` (the hydrostatic reconstruction's ``h* >= 0``). First order (cell values)."""
    bf = 0.5 * (bl + br)
    d = hr - hl - dx * 0.5 * (sl + sr) / bf
    t = dx * 0.5 * rsum / bf
    if d > t:
        x = d - t
    elif d < -t:
        x = d + t
    else:
        return 0.0
    if x < -hl:
        return -hl
    if x > hr:
        return hr
    return x


@_kernel
def _kt_recon(code, h, q, held, flowed, frozen, a0, a1, m0, m1, geo, par, w, lim, wall=True):
    """The reconstruction and the fluxes of :func:`kt_stage`: faces of h, u, beta and the wave speeds
    sqrt(beta h) of cells [a0, a1] into the rows of ``w``, the fluxes of the faces between them into
    ``w[5]`` (h) and ``w[6]`` (hu), in one pass (each face as soon as both its cells are reconstructed).
    Returns the largest wave speed over the faces [m0, m1] of [a0, a1]. ``lim`` is passed as a literal:
    one compile per limiter. ``wall``: with KT's wall rules (:func:`_wall_slope`, :func:`_wall_wedge`),
    which change the slopes of the wall cell G and its image G-1, and so the faces of the cells G-1 .. G+1
    (G+1's through its margin rule); ``wall=False`` is right only for a span that starts at ``a0 >= G + 2``.
    :func:`kt_stage` takes the cells up to G+2 in a call of their own with the rules (``wall=True``) and
    the rest of the span, from G+2 on, in the hot call without them (``wall=False``): the cell G+2 is
    reconstructed by both, the same way, the face G+3/2 is the first call's, and the span's largest wave
    speed the larger of the two: bit for bit the one loop with the rules in it. ``wall`` is a literal in
    both calls, ``lim`` only in the hot one: five compiles. (Until session 16 the limiter was a literal in
    the wall call too, eight compiles of ~13-16 s each: with a run-time limiter numba's reference-count
    pruning fails on the function, ~40 NRT calls are left in it, ~0.25 us per call; it gives up on large
    functions and on any call to a kernel that is not inlined. The wall call runs only while the active
    window reaches the wall, on at most three cells, so its ~0.25 us per stage is not worth three compiles:
    a cold compile of the Eulerian kernels took 218 s with eight on this machine, 159 s with five with a
    test run on the other core.)
    Measured (perf9, 400 cells, one stage): the rules inside the one loop made the stage 0.8 us (15 %)
    slower, 0.25 us of it those NRT calls; split, the stage is as fast as before the rules.

    K (Eq. 13) by the sign of the velocity difference (``k_slope``), with one KT rule for a deposit
    coming to rest: a compression (du < -dumin) selects K_pass only where the cell or one of its
    neighbours moves faster than friction stops within one cell, ``u^2 > 2 dx R/h`` (``R/h = geo[5]``,
    the basal resistance at rest); a slower neighbourhood takes K as at rest (du = 0, K_act). Such a
    neighbourhood comes to rest before it has moved by one cell: the sign of its velocity differences
    is the grid-scale noise of the stopping, not a deformation the grid resolves. Without the rule, on
    pluss87 the rear slope of the deposit (eps K_act h_x < tan delta < eps K_pass h_x) fails wherever
    that noise is compressive: the K_pass patches slide back into the cells behind them (a held cell
    next to one is pushed beyond friction), the failure spreads and roughens h at grid scale, and from
    ~800 cells on the deposit creeps with |u| ~ 1e-3 .. 3e-2 (800 cells rest at t = 52, 1600 and 3200
    cells never; the strain_min dead band, ``dumin = strain_min dx``, is far below that noise).
    With it they rest at t = 9.2 (stress_findings.md F12). The runouts move by at most 1.4e-3 L
    (pluss87 / pluss28, 100-400 cells).

    The diffusion at the shock layer's face into a held cell (sessions 11-12, kt12, kt13). The central mass
    flux diffuses ``a (h_R - h_L)/2`` at the speed ``a = |u| + sqrt(beta h)``, which does not vanish at rest.
    Moving a volume dm from cell j to cell i changes the gravity + pressure energy by about ``dm beta_f D``,
    ``D = h_i - h_j - dx s_f / beta_f`` the jump of the free surface over the apparent bed of gravity
    (:func:`_excess_jump`, cell values). Where h_R - h_L and D differ in sign the diffusion moves volume up
    the free surface and the energy rises. At a face between a held cell and a wet neighbour that has flowed
    and moves into it (F33's shock-layer face, below) this is F29: a frictionless rear creeping into a held
    pile on a gentle slope at small eps (the apparent bed falls far faster than the pile rises), where the
    diffusion out of the held cell beats the advection into it and lifts volume upslope, until the two
    balance in a stationary state with u != 0 and no mass flux (wall-frictionless-rear-cap: the energy
    rose by 1.8e-2 of the released at 16 cells). There, and only where the plain central flux runs
    against the arriving stream (out of the held cell) and h_R - h_L and D differ in sign, the flux diffuses
    ``D - clip(D, -T, T)`` instead (``T = dx R_f / beta_f``, the most static friction holds, bounded by the
    cells' content): it has D's sign, so it moves volume down the free surface, and nothing across a face
    friction holds. The momentum flux and the sources are unchanged. Everywhere else the plain diffusion
    stays: a stopping shock's layer, whose diffusion moves volume down the free surface (D and h_R - h_L
    agree), keeps its dissipation (with the excess there too, as on branch ``kt12-excess`` or with only the
    direction condition, a box stopping on a run-out took an odd-even staircase, alternation 6-8 at 16-24
    cells, main 2, KT campaign seed 1320; seed 1213's profile release 6 at 23 cells); the face moving away
    from the held cell (the drain behind a release) and faces between two moving cells or two cells at rest
    are unchanged. Measured (KT, minmod, the fuzz's regressions, 16-24 cells): wall-frictionless-rear-cap
    passes at every resolution (before: 16, 17 failed; 6.3e-3 of the released at 16 cells),
    wall-frictionless-rear-profile too (before: 21, 23), arc-threshold-cap-rear passes at 22 and 24
    (before: none), no other scene changes its verdict; the wall cell behind a stopping shock keeps its
    1.0247 h2 (test_kt_wall_cells_overshoot).

    A front's wedge (session 13, kt14). The sub-cell wedge of a margin cell (:func:`_faces5`) continues the
    inner neighbour's slope s to a margin inside the cell: top ``sqrt(2 h s)`` at the inner face, 0 at the outer
    one. Where the profile is convex towards the margin (a thin front sliding away from a held or slower pile:
    the neighbour's slope is steep, the margin cell's own inner difference mild) that top exceeds the
    neighbour's own face value, and the wedge is not the profile: its outer face carries nothing while the
    cell moves outward, and the central diffusion at its inner face, against the high top, feeds it too
    little to fill it. The cell then gains momentum from gravity while no volume leaves it: the energy rises
    (fuzz plane-profile-frictionless-front: +2.7e-2 of the released at 16 cells, the frictionless front cell
    h 0.014 -> 0.027 at u 0.09 -> 0.26 over t = 1.9-3.1 beside a held pile). So in a margin cell that moves
    outward the wedge's top is at most the inner neighbour's face value ``tp``: a wedge of top ``tp`` (length
    ``2 h / tp``) where that still holds the cell's volume (``tp >= 2 h``), else the cell's linear faces (its
    margin slope, :func:`_slope5`). The same in a margin cell at rest that is not held: there the central
    diffusion against the high top lifted volume out of the margin cell into its thicker neighbour, upslope,
    while both crept down (fuzz chute-threshold-box, a box held but at its front edge: 1.4e-2 of the released
    at 18 cells, the front cell u = 0 between creeps; session 9's box-slump mechanism). A draining rear (moving
    inward) and a held margin keep the wedge (a held cell's faces are rigid, and its static drive is
    :func:`held_cells`'), as does a front whose wedge is the continued profile (top at most tp: the linear
    margin, for which the top is tp exactly; the parabolic cap's order is kept, 1.807 against 1.813). Without
    the motion condition (session 9's patch 2) rears and held margins changed too; with the linear faces for
    every outward-moving margin cell (no top condition) the cap's total order fell to 1.706 (< 1.75).

    Only in a margin cell that has flowed (``flowed``, session 14, kt15): the convex toe is what the flow makes
    of a front that slides away from a held or slower pile (both fuzz cases' margin cells had flowed for a
    long time); a margin cell that has never flowed (a released margin in its first steps, a cell a slow film
    has filled) keeps the wedge, as on main. Measured (drag_thin_margins KT, 400 cells): the clamp acts only
    while the front runs out (t < 6, 577 stages in 553 cells, and one cell at t = 60); the gate leaves out
    the first stage of each of the two released-front cells 400 and 434 (not yet flowed). With it the run
    rests at t = 94.04 (main 92.63, without the gate 100.35 > the test's t_max of 100). That end game is
    chaotic: a deposit's rear flank creeping at u ~ 3-4e-3 while a film thinner than h_rest feeds it, and
    when it stops depends on details of the deposit (main itself rests at 137.05 at 380 cells); see
    stress_findings.md F31, kt15 addendum."""
    hd = par[P_HDRY]
    hf = par[P_HFRONT]
    hrs = par[P_HREST]
    hE = w[0]
    hW = w[1]
    uE = w[2]
    uW = w[3]
    bt = w[4]
    fh = w[5]
    fq = w[6]
    uc = w[7]
    cE = w[12]
    cW = w[13]
    # the velocity and the slope of h of each cell are computed once, one cell ahead of the faces
    # (kept in registers: u_m, u_0, u_p and s_m, s_0, s_p of the cells i-1, i, i+1)
    u_m = _vel(h[a0 - 1], q[a0 - 1], hd)
    u_0 = _vel(h[a0], q[a0], hd)
    uc[a0 - 1] = u_m
    uc[a0] = u_0
    s_m = _slope5(h[a0 - 3], h[a0 - 2], h[a0 - 1], h[a0], h[a0 + 1], lim, hf)
    s_0 = _slope5(h[a0 - 2], h[a0 - 1], h[a0], h[a0 + 1], h[a0 + 2], lim, hf)
    # the wall rules (wall: the span starts at a0 <= G + 1; kt_stage's wall call), decided once: the slopes
    # of the wall cell and its image, +-rw where h rises away from the wall (_wall_slope), and the wall
    # cell's wedge (_wall_wedge) with its inner face value tw; from scalars (with the rules computed here
    # through _wall_slope, _wall_wedge and _hslope numba's reference-count pruning failed on this
    # function: ~40 NRT calls per call; in the hot loop any test of them slowed every cell)
    wr = False
    rw = 0.0
    wedge = False
    tw = 0.0
    if wall and a0 <= G + 1:
        wr, rw = _wall_rule(h[G], h[G + 1], hf)
        if wr:
            s1 = _slope5(h[G - 1], h[G], h[G + 1], h[G + 2], h[G + 3], lim, hf)
            if _wall_wedged(h[G], h[G + 1], h[G + 2], s1, hf):
                wedge = True
                tw = math.sqrt(2.0 * h[G] * s1)
            if a0 == G:
                s_m = -rw
                s_0 = rw
            elif a0 == G + 1:
                s_m = rw
            else:
                s_0 = -rw
    pr = (code // 10000) % 10
    eps = par[P_EPS]
    kact = par[P_KACT]
    kpass = par[P_KPASS]
    dumin = par[P_DUMIN]
    twodx = 2.0 * par[P_DX]
    limited = par[P_KSLOPE] == 0.0
    # the resistance at rest per unit mass of the excess jump: geo[5] with constant friction and no curvature,
    # else w[14] (written by kt_stage)
    plainr = (code // 1000) % 10 == 0 and (code // 100) % 10 == 0
    dxp = par[P_DX]
    ilast = h.size - G - 1
    amax = 0.0
    # the east side of the cell before (the west side of its east face), in registers
    hl = ul = bl = cl = 0.0
    for i in range(a0, a1 + 1):
        u_p = _vel(h[i + 1], q[i + 1], hd)
        uc[i + 1] = u_p
        s_p = _slope5(h[i - 1], h[i], h[i + 1], h[i + 2], h[i + 3], lim, hf)
        if wr and i < G:
            s_p = rw   # the wall cell's (i + 1 = G: a0 >= G - 1)
        # limited reconstruction of h and of the velocity (face velocities stay within the
        # neighbouring cells' range: no spurious speeds where a face thickness is tiny);
        # h with the wet/dry margin rule (_hfaces, from the slopes computed once per cell)
        hw, he = _faces5(h[i - 2], h[i - 1], h[i], h[i + 1], h[i + 2], s_m, s_0, s_p, hf)
        # a margin wedge of a cell that has flowed, moving outward (a front) or at rest and not held: its top at
        # most the inner neighbour's face value, a wedge of that top where it holds the cell's volume
        # (tp >= 2 h), else the linear faces (see the docstring)
        if he == 0.0 and flowed[i] and (u_0 > 0.0 or (u_0 == 0.0 and not held[i])) and hw > h[i - 1] + 0.5 * s_m:
            tp = h[i - 1] + 0.5 * s_m
            if tp >= 2.0 * h[i]:
                hw = tp
            else:
                hw = h[i] - 0.5 * s_0
                he = h[i] + 0.5 * s_0
        elif hw == 0.0 and flowed[i] and (u_0 < 0.0 or (u_0 == 0.0 and not held[i])) and he > h[i + 1] - 0.5 * s_p:
            tp = h[i + 1] - 0.5 * s_p
            if tp >= 2.0 * h[i]:
                he = tp
            else:
                hw = h[i] - 0.5 * s_0
                he = h[i] + 0.5 * s_0
        if wedge and i <= G:
            if i < G:
                hw = tw
                he = 0.0
            else:
                hw = 0.0
                he = tw
        hW[i] = hw
        hE[i] = he
        su = _limit(u_0 - u_m, u_p - u_0, lim)
        ue = u_0 + 0.5 * su
        uw = u_0 - 0.5 * su
        uE[i] = ue
        uW[i] = uw
        # Eq. (13): K by the sign of du/dxi (the limited slope, or the central difference: _kslope)
        du = su if limited else _kslope(h, uc, i, hf)
        if du < -dumin and pr == 2:
            # compression (K_pass) only where the neighbourhood moves faster than friction stops
            # within one cell (see the docstring)
            uc2 = twodx * geo[5, i]
            if u_m * u_m <= uc2 and u_0 * u_0 <= uc2 and u_p * u_p <= uc2:
                du = 0.0
        b = _beta_s(pr, du, geo[3, i], eps, kact, kpass, dumin)
        bt[i] = b
        ce = math.sqrt(b * he)
        cw = math.sqrt(b * hw)
        cE[i] = ce
        cW[i] = cw
        if i > a0:
            # the face j + 1/2 between cells j = i - 1 (left: hl, ul, bl, cl) and i (right)
            j = i - 1
            hr = hw
            ur = uw
            br = b
            ql = hl * ul
            qr = hr * ur
            al = abs(ul) + cl
            ar = abs(ur) + cw
            a = al if al > ar else ar
            if m0 <= j <= m1 and a > amax:
                amax = a
            # the jump the central mass flux diffuses: h_R - h_L, or at the shock layer's face into a held cell,
            # where the flux runs against the arriving stream and the diffusion up the free surface, only its
            # excess over what static friction holds (see the docstring)
            dh = hr - hl
            if not (held[j] or held[i] or frozen[j] or frozen[i]):
                # (the common case: neither side held nor frozen, the central flux of the last branch below)
                fh[j] = 0.5 * (ql + qr) - 0.5 * a * dh
                fq[j] = 0.5 * (ql * ul + 0.5 * bl * hl * hl + qr * ur + 0.5 * br * hr * hr) - 0.5 * a * (qr - ql)
            else:
                # A wet side held by static friction at the step's start (for both stages) is rigid: no
                # volume leaves it by numerical diffusion, neither into a moving neighbour nor into a dry
                # one, and a moving neighbour sees it as a wall: the face carries the upwind flux of what
                # the moving side brings into it, ``(q u + beta h^2/2)`` of the moving side, or nothing
                # when it moves away (then only its own pressure). The central diffusion
                # ``a (h_R - h_L)/2`` would lift volume out of a held deposit onto a margin on a slope
                # steeper than delta, from where it slides back: a stationary state in which the mass
                # flux vanishes but u does not, so the deposit never comes to rest. The flux is one per
                # face: mass and momentum stay conserved.
                # Energy at the wall (F19): the rigid face does not move, so it may do no work. Per unit
                # width, the face adds ``u_i (p_face - beta h_i^2/2) / dx`` to the moving cell i's energy
                # (v_i . F_face less the entropy flux beta h_i^2 u_i / 2 of its own state; v the energy
                # variables): when the moving side moves away (no mass through the face) the face
                # pressure must not exceed its own, beta h_i^2/2. Its reconstructed face value next to
                # a thicker held cell is larger than its mean (a box's slumping front: the wall pushed
                # the sliding cells on for ever, +5.4e-4 of energy at 18 cells), so it is taken at most
                # the mean there; where the reconstruction is the smaller (a margin wedge) it stays.
                # The layer of a captured stopping shock (F33): a held side that has flowed (``flowed``:
                # once faster than the speed friction removes in one step, the stopping criterion's
                # distinction between a flow and a creep, :func:`_end_game`) is not rigid at its face to
                # a wet neighbour (h > h_rest) that has flowed and moves into it: flowing mass that has
                # stopped there and flowing mass that arrives; that face takes the central flux. The
                # mass arriving stops inside the shock layer, which spans the held cell and the moving
                # one (the shock moves, the face does not). A rigid face gave the held cell the whole
                # upwind flux until the moving cell stopped in turn, and switched the held cell's face
                # from the central flux to the upwind one at the moment of its hold (its drive jumped
                # beyond friction, upslope, and released it at every other hold): it locked the shock's
                # phase relative to the grid into the deposit, an odd-even staircase. Where either has
                # not flowed the face stays rigid: a neighbour that creeps in (the central diffusion, at
                # the speed |u| + c that does not vanish at rest, moved the volume of a pile at its
                # static threshold: fuzz arc-threshold-cap, 8x the energy rise, F31), and a cell held
                # because it was dry at the step's start that the first stage wetted (an advancing front
                # in the second stage, as before).
                # The other side of the layer (session 11, kt12): a held side that has flowed is not rigid
                # either at its face to a wet neighbour that has flowed and moves away from it, where the
                # central flux carries volume out of the held side after it (fc: its sign is that of the
                # neighbour's velocity). A rigid face let nothing out of the held cell while its neighbour
                # drained, and the cells held in turn kept the volume they had at their hold (F33's
                # profile-box-rear-hump and chute-cap-front-staircase: a hump, and the deposit quantized to
                # the steps of the march). Where the central flux would carry volume into the held cell,
                # against the neighbour's motion, the face stays rigid: that is diffusion lifting volume
                # from the thicker moving side into the held one (wall-frictionless-rear-profile: the energy
                # rose by 2.4e-2 of the released at 16 cells without this condition, 1.1e-2 with it, as
                # before). Without the flags (f33's away experiment, session 7) drag_thin_margins KT 400
                # crept for ever; with them it rests (test_medium_mesh_rest).
                dryl = hl <= hd and h[j] <= hd
                dryr = hr <= hd and h[i] <= hd
                # (an isolated held cell inside a moving region is no static region: not rigid)
                fc = 0.5 * (ql + qr) - 0.5 * a * (hr - hl)
                rigl = held[j] and not dryl and (held[j - 1] or held[i]) and not (
                    (q[i] < 0.0 or (q[i] > 0.0 and fc > 0.0)) and h[i] > hrs and flowed[i] and flowed[j])
                rigr = held[i] and not dryr and (held[j] or held[i + 1]) and not (
                    (q[j] > 0.0 or (q[j] < 0.0 and fc < 0.0)) and h[j] > hrs and flowed[j] and flowed[i])
                if (frozen[j] or frozen[i] or (rigl and (rigr or dryr or (q[i] == 0.0 and h[i] > hrs)))
                        or (rigr and (dryl or (q[j] == 0.0 and h[j] > hrs)))):
                    fh[j] = 0.0
                    fq[j] = 0.25 * (bl * hl * hl + br * hr * hr)
                elif rigr:
                    fh[j] = ql if ql > 0.0 else 0.0
                    # moving away from the wall: its pressure at most the moving cell's own (F19)
                    hp = h[j] if (ql <= 0.0 and h[j] < hl) else hl
                    fq[j] = fh[j] * ul + 0.5 * bl * hp * hp
                elif rigl:
                    fh[j] = qr if qr < 0.0 else 0.0
                    hp = h[i] if (qr >= 0.0 and h[i] < hr) else hr
                    fq[j] = fh[j] * ur + 0.5 * br * hp * hp
                else:
                    # (the shock layer's face into the held cell: the excess jump where the central flux fc runs
                    # out of the held cell, against the neighbour's motion, and h_R - h_L and D differ in sign)
                    if (((held[j] and q[i] < 0.0 and fc > 0.0) or (held[i] and q[j] > 0.0 and fc < 0.0))
                            and h[j] > hrs and h[i] > hrs
                            and bl + b > 0.0 and G <= j and i <= ilast
                            and dh * (h[i] - h[j] - dxp * (geo[2, j] + geo[2, i]) / (bl + b)) < 0.0):
                        dh = _excess_jump(h[j], h[i], bl, b, geo[2, j], geo[2, i],
                                          (geo[5, j] + geo[5, i]) if plainr else (w[14, j] + w[14, i]), dxp)
                    fh[j] = 0.5 * (ql + qr) - 0.5 * a * dh
                    fq[j] = (0.5 * (ql * ul + 0.5 * bl * hl * hl + qr * ur + 0.5 * br * hr * hr)
                             - 0.5 * a * (qr - ql))
        hl = he
        ul = ue
        bl = b
        cl = ce
        u_m = u_0
        u_0 = u_p
        s_m = s_0
        s_0 = s_p
    return amax


# ---------------------------------------------------------------------------------------------------
# Kurganov-Tadmor: one forward-Euler stage
@_kernel
def kt_stage(code, h, q, h1, q1, frozen, held, flowed, lo, hi, slo, shi, dt, geo, par, w, dsave, rsave, rear, front,
             n):
    """One forward-Euler stage of the KT semi-discrete central scheme on cells [lo, hi].

    Fluxes ``H = (F(U_L) + F(U_R))/2 - a/2 (U_R - U_L)`` from limited reconstructions of h (with the
    wet/dry margin rule, :func:`_hfaces`) and of the (desingularized) cell velocities u, face
    momentum h u; the volume leaving a cell in the stage is bounded by its content; the mass flux is zero across
    any face of a frozen cell. Momentum: ``q1 = coulomb_update_exact(q, drive, h R, dt)`` with h, R at the
    stage's start (the stopping rule, exact also where the cell reverses within the stage: F25). ``dt < 0``: the
    step is chosen here, ``cfl dx / a_max`` over the faces of the non-frozen span [slo, shi].
    The drive and the resistance ``h R`` of each updated cell are saved in ``dsave`` and ``rsave`` (the
    SSP-RK2 combination applies the stopping rule once more to their averages). ``held``: the cells held by
    static friction at the step's start (rigid faces, :func:`_kt_recon`); ``flowed``: the cells that have
    flowed (:func:`advance`): a held cell and a neighbour moving into it that have both flowed share the
    layer of a stopping shock, a face with the central flux (F33).
    Returns (dt, outflow volume through the lower end, index of a non-finite cell or -1, clipped mass,
    a_max): ``a_max`` the largest face wave speed ``|u| + sqrt(beta h)`` of this stage's reconstruction
    over the faces of [slo, shi] (at least ``a_floor``), taken in the reconstruction's pass for either
    sign of dt: the second stage's is the CFL check of the step (:func:`_kt_pair`, F21).
    ``w`` is a work array of shape (>= 16, N) (rows 8-11 are ``dsave``/``rsave`` of the caller).

    Speed (2026-12-16, shared 2-core Xeon, bare kernel, window off, dam break, minmod): see
    benchmarks/bench_eulerian.py for the figures. One KT stage on 400 cells (best of 6 fresh processes,
    the stage called in a compiled loop): 6.0 us before session 3's changes, 5.45 us after; the 35-step
    400-cell bench run 557 -> 493 us (best of 300 runs), i.e. 25.1 -> 28.4 M cell-steps/s at best.
    What it takes, each bit-identical to the straightforward loops: the reconstruction and the fluxes
    are one pass compiled per limiter (:func:`_kt_recon`): each cell's velocity and slope are computed
    once, in registers, and each face's flux as soon as both its cells are reconstructed, from
    registers; the wave-speed maximum is taken in that pass; a face with neither side held nor
    frozen takes the central flux before the rigid-face tests; the update decodes its effect digits
    once; the positivity rescaling pass runs only
    when some cell lost more than it held.
    """
    lim = (code // 100000) % 10
    bg = code % 10
    dx = par[P_DX]
    hd = par[P_HDRY]
    # the rows of w are indexed as w[row, i], not through views (hE = w[0], ...): this function calls
    # _kt_recon, and a function with calls keeps its reference counts (numba's pruning gives up), so
    # each view cost two atomic updates per stage; seven views were ~0.1 us of a stage (perf9). Rows:
    # 0 hE, 1 hW, 4 beta, 5 mass flux, 6 momentum flux, 7 cell velocities (_kt_recon), 14 the
    # positivity factors
    a0 = lo - 1
    a1 = hi + 1
    # dt < 0: the largest wave speed over the faces [m0, m1] of the non-frozen span, taken in _kt_recon
    m0 = max(slo - 1, a0)
    m1 = min(shi, a1 - 1)
    # the reconstruction and the fluxes (one pass). The cells up to G+2 (the wall rules act on them) in a
    # call of their own, with the rules and a run-time limiter (one compile); the hot call, from G+2 on,
    # has no rules (a short extra call instead of the rules' tests in the hot loop, which slowed each
    # cell, see _kt_recon) and is compiled once per limiter (the literal argument: the limiter's
    # branches are constants there; the limiter is the one digit of the code that matters for speed)
    if not ((code // 1000) % 10 == 0 and (code // 100) % 10 == 0):
        # the resistance at rest per unit mass for _kt_recon's excess jump (row 14 is free until the positivity
        # factors below), only where the gate can read it: the two cells of a face between a held cell and a
        # neighbour moving into it (in every cell the _resist calls made pluss87 KT 400 cells ~15 % slower, in a
        # held cell and its neighbours still ~12 %)
        for i in range(a0, a1 + 1):
            if held[i] and (q[i - 1] > 0.0 or q[i + 1] < 0.0):
                for k in range(i - 1, i + 2):
                    w[14, k] = _resist(code, 0.0, h[k], geo[1, k], geo[4, k], geo[0, k], geo[5, k], par, rear, front)
    amax = 0.0
    b0 = a0
    if a0 <= G + 1:
        b0 = min(a1, G + 2)
        amax = _kt_recon(code, h, q, held, flowed, frozen, a0, b0, m0, m1, geo, par, w, lim, True)
    if b0 < a1 or a0 > G + 1:
        if lim == 0:
            am = _kt_recon(code, h, q, held, flowed, frozen, b0, a1, m0, m1, geo, par, w, 0, False)
        elif lim == 1:
            am = _kt_recon(code, h, q, held, flowed, frozen, b0, a1, m0, m1, geo, par, w, 1, False)
        elif lim == 2:
            am = _kt_recon(code, h, q, held, flowed, frozen, b0, a1, m0, m1, geo, par, w, 2, False)
        else:
            am = _kt_recon(code, h, q, held, flowed, frozen, b0, a1, m0, m1, geo, par, w, 3, False)
        if am > amax:
            amax = am
    if amax < par[P_AFLOOR]:
        amax = par[P_AFLOOR]
    if dt < 0.0:
        dt = par[P_CFL] * dx / amax
    lam = dt / dx
    # Positivity: a cell may not lose more volume than it holds. With a linear reconstruction the
    # CFL condition guarantees it (outflow <= cfl (h_W + h_E) = 2 cfl h); the sub-cell wedge of a
    # margin cell holds more at its inner face (sqrt(2 h s) > 2 h), and a nearly empty margin cell
    # would be driven negative. The mass flux leaving such a cell (and the advective part of its
    # momentum flux; not the pressure) is scaled by th = h / outflow, so that it empties in the
    # stage; a flux leaves exactly one cell, so this is conservative. th = 1 elsewhere.
    scaled = False
    for i in range(lo, hi + 1):
        th = 1.0
        if not frozen[i]:
            o = lam * (max(w[5, i], 0.0) + max(-w[5, i - 1], 0.0))
            if o > h[i]:
                th = h[i] / o * (1.0 - 1e-12)
                scaled = True
        w[14, i] = th
    for i in range(a0, a1 if scaled else a0):
        th = 1.0
        if w[5, i] > 0.0 and lo <= i <= hi:
            th = w[14, i]
        elif w[5, i] < 0.0 and lo <= i + 1 <= hi:
            th = w[14, i + 1]
        if th < 1.0:
            pf = 0.25 * (w[4, i] * w[0, i] * w[0, i] + w[4, i + 1] * w[1, i + 1] * w[1, i + 1])
            w[5, i] *= th
            w[6, i] = pf + th * (w[6, i] - pf)
    bad = -1
    clipped = 0.0
    hrs = par[P_HREST]
    # (the effect digits of the update, decoded once: constant Coulomb friction without curvature
    # needs no call of _resist, no drag none of _drag)
    plain_r = (code // 1000) % 10 == 0 and (code // 100) % 10 == 0
    has_drag = (code // 10) % 10 != 0
    for i in range(lo, hi + 1):
        if frozen[i]:
            h1[i] = h[i]
            q1[i] = q[i]
            continue
        hn = h[i] - lam * (w[5, i] - w[5, i - 1])
        if hn < 0.0:
            clipped -= hn
            hn = 0.0
        drive = -(w[6, i] - w[6, i - 1]) / dx + h[i] * geo[2, i]
        if bg == 1:
            drive += 0.5 * h[i] * h[i] * (w[4, i + 1] - w[4, i - 1]) / (2.0 * dx)
        # resistance at the stage's start state (explicit, so that SSP-RK2 stays second order)
        if plain_r:
            r = h[i] * geo[5, i]
        else:
            r = h[i] * _resist(code, w[7, i], h[i], geo[1, i], geo[4, i], geo[0, i], geo[5, i], par, rear, front)
        rsave[i] = r
        if held[i] and q[i] == 0.0 and h[i] > hd and (abs(drive) <= r or not (
                (q[i - 1] != 0.0 and h[i - 1] > hrs) or (q[i + 1] != 0.0 and h[i + 1] > hrs))):
            # held by static friction at the step's start (held_cells: the cell balance, its pair and
            # its faces), and not pushed beyond friction by a moving neighbour: exactly at rest. The
            # hold test decides, not this stage's cell balance: a held state produces no update, and
            # the rigid faces stay rigid in the second stage (drive saved as 0 for the Heun average)
            qn = 0.0
            drive = 0.0
        elif hn <= hd:
            qn = 0.0
        elif has_drag:
            qn = _drag(code, _cux(q[i], drive, r, dt), hn, par, dt)
        else:
            qn = _cux(q[i], drive, r, dt)
        dsave[i] = drive
        if bad < 0 and not (math.isfinite(hn) and math.isfinite(qn)):
            bad = i
        h1[i] = hn
        q1[i] = qn
    out = 0.0
    if hi == G + n - 1:
        out = dt * w[5, hi]
    return dt, out, bad, clipped, amax


# ---------------------------------------------------------------------------------------------------
# Nessyahu-Tadmor: one staggered half of a pair
@_kernel
def nt_half(code, h, q, hB, qB, frozen, flowed, use_frozen, jlo, jhi, off, dt, umax, geoA, geoB, par, w, half_r,
            half_l, flim, rear, front):
    """One staggered NT step (predictor-corrector): B cell j lies between A cells j+off and j+off+1.

    Predictor ``U_k^{n+1/2} = U_k - dt/(2 dx) F'_k (+ sources, stopping rule over dt/2)``, corrector
    ``U_B = (U_a + U_b)/2 + (U'_a - U'_b)/8 - dt/dx (F(U_b^{n+1/2}) - F(U_a^{n+1/2}))`` with the momentum
    sources applied by ``coulomb_update``: gravity and the basal resistance (per unit mass at the
    predicted half-time states) act on the B cell's own volume averaged over the step,
    ``hbar = (h_B^n + h_B^{n+1})/2`` (``h_B^n`` its staggered average), so that on a plane the gravity
    of a pair is exactly ``g sin zeta`` times the mass (F26: the trapezoid ``(h_a^{n+1/2} +
    h_b^{n+1/2})/2`` of the predicted centre values, the sub-cell wedge's centre value among them, put
    2 % too little gravity on a pressureless pile concentrated in a few cells). Likewise the predictor
    puts them on the predicted volume ``h^{n+1/2}`` (not on ``h^n``), so that the predicted velocity
    gains ``dt/2`` of gravity, not ``dt/2 h^n / h^{n+1/2}`` of it: at a draining margin (``h^{n+1/2}``
    well below ``h^n``) the mass flux left a staggered cell faster than gravity had accelerated it and
    the nearly emptied cell kept a spurious upslope momentum (with the corrector's rule alone: u = -16
    in the staggered cell behind a rear margin, a film thrown upslope at -1.9).
    ``h'`` and ``u'`` are TVD-limited differences (h' with the wet/dry margin rule and the sub-cell
    wedge of :func:`_nt_margin`); ``q' = u h' + h u'`` and ``F' = A(U) U'``.
    ``h'`` in a cell that has flowed (``flowed``, kept by :func:`advance`: once faster than the speed
    friction removes in one pair) is the run's limiter's; in a cell that has not (a staggered cell: when
    neither base cell has) it is the monotonized central (MC) one, and next to a margin cell the slope of
    the parabola through the cell and its two inner neighbours (:func:`_slope5` with ``lim = 4``),
    whatever the run's limiter (F31). The reason: the pair's projection onto the staggered grid and back
    moves, whatever the velocity, the volume ``(e_a - e_b)/8`` per half step through the face between
    A cells a and b, e the error of their slopes. Minmod takes the smaller one-sided difference, so on a
    curved flank e is half the second difference, with one sign all along the flank, and a pile at rest
    or creeping is carried down its thickness gradient by an eighth of the second difference per pair
    through every flank face: uniformly, so it drains the cell at the top (or next to a frozen block)
    into the margin cell, at the rate dx^2/dt that the wave speed sets, not the motion (the margin
    rule's one-sided inner difference does the same in the two cells at a margin). MC's slope is the
    central difference wherever the one-sided ones agree within a factor 3 (exact on a parabola: no
    volume crosses a smooth flank) and keeps the face values within the neighbouring averages, so the
    projection creates no extremum; only the faces at the top, where every TVD slope is clipped (0.08 of
    the second difference on a parabola, minmod 0.14), and at the margin cell keep a transport. A flow's
    cells take the run's limiter once they have flowed (a release that starts slowly takes MC until then).
    The projection (the B cells' start volumes and the A halves saved below) takes the reconstruction's
    slopes, except with ``nt_projection = "memory"`` (``par[P_NTPROJ]``) in the second half step (off = -1):
    there the staggered cells take the blend below (written over their slopes once the predictor has used
    them), with the memory slopes the first half step leaves in ``w[3]``. The memory projection (the default; stress_findings.md
    F29/F31 nt12 addendum):
    The pair's projection (base -> staggered -> base) moves the volume ``(P_k - M_k)/8`` through the
    base face at the centre of staggered cell k, whatever the velocity, where ``P_k`` is the slope the
    second half step gives the cell and ``M_k = 2 (h_{k+1} - h_k) - (s_k + s_{k+1})/2`` (base cells,
    first half step) the one whose halves are the base halves the cell was made of. That volume is the
    scheme's numerical diffusion. With the limited slope it goes as ``dx^2/dt`` (set by the largest wave
    speed, or the speed floor) wherever a slope is limited (margins, the mirror's flat wall cell, extrema),
    also in a pile at rest or creeping: it fills margin and wall cells upslope, spreads films into dry
    cells and humps to both sides (F23, F29, F31). Here ``P_k = M_k + w_k (S_k - M_k)``, S_k the limited
    slope and ``w_k = min(1, a_k / a_max)`` the local Courant number over the pair's (cfl): the
    diffusion goes as the local speed (as KT's), and the round trip is the identity where nothing
    moves. ``a_k`` is the largest ``|u| + c`` of cells k-1..k+1; at a kink that a limited slope cannot
    represent, where the cell or a neighbour is outside the pile (``h <= h_front``) or at the wall
    when h rises away from it (the mirror's kink: a margin on the wall; where h falls towards the
    interior, behind a shock reflected there, the wall cells keep ``|u| + c``), only ``|u|``: a margin or a
    cap's rear on the wall at rest keeps its volume, and what moves it is its motion. ``|P_k| <= 4 h_k``
    (both halves >= 0). The q slope follows by the chain rule, ``u_k P_k + h_k u'_k`` (a memory of q
    made the energy of frictionless flows rise). The mirror images (k < G-1) are set from the cells
    they mirror (h slopes odd, q slopes even). (Twin: :func:`nt_memory_np`.)
    With ``use_frozen``, frozen A cells keep their state in the predictor and B cells
    between two frozen A cells get q = 0. Positivity: outgoing mass fluxes of a B cell are scaled so
    that it cannot empty below zero. For the exact bookkeeping of the transfers through the faces the
    halves of the A cells (``half_r = h/2 + h'/8``, ``half_l = h/2 - h'/8``) and the limited mass fluxes
    at the A centres (``flim``) are saved. Returns (index of a non-finite B cell or -1, clipped mass).
    """
    lim = (code // 100000) % 10
    pr = (code // 10000) % 10
    bg = code % 10
    dx = par[P_DX]
    hd = par[P_HDRY]
    hf = par[P_HFRONT]
    lam = dt / dx
    uc = w[0]
    bt = w[1]
    sr = w[2]       # slopes of h (_hslope), once per cell
    sh = w[4]
    sq = w[5]
    hp = w[6]
    qp = w[7]
    Fph = w[8]
    Fpq = w[9]
    th = w[11]
    # the predictor runs one cell beyond the cells it feeds, for the positivity factors
    k0 = jlo + off - 1
    k1 = jhi + off + 2
    for k in range(k0 - 2, k1 + 3):
        uc[k] = _vel(h[k], q[k], hd)
    for k in range(k0 - 1, k1 + 2):
        # the slope of h: the limiter's in a cell that has flowed, the monotonized central one (MC) in a
        # cell that has not (F31, see the docstring); a staggered cell has flowed with either base cell
        fk = flowed[k] if off == 0 else (flowed[k] or flowed[k + 1])
        sr[k] = _slope5(h[k - 2], h[k - 1], h[k], h[k + 1], h[k + 2], lim if fk else 4, hf)
        if pr == 2:
            if par[P_KSLOPE] == 0.0:
                du = _limit(uc[k] - uc[k - 1], uc[k + 1] - uc[k], lim)
            else:
                du = _kslope(h, uc, k, par[P_HFRONT])
            b = _beta(code, du, geoA[3, k], par)
        else:
            b = _beta(code, 0.0, geoA[3, k], par)
        bt[k] = b
    for k in range(k0, k1 + 1):
        # limited slopes of h and u; those of q = h u and of the fluxes follow by the chain rule
        # (F' = A(U) U'), so no slope is clipped at an extremum of q or F that h and u do not have
        # (the wet/dry margin rule: margin slopes and sub-cell wedges, see _nt_margin)
        shk, hck, wedge = _nt_margin5(h[k - 2], h[k - 1], h[k], h[k + 1], h[k + 2], sr[k - 1], sr[k], sr[k + 1], hf)
        suk = _limit(uc[k] - uc[k - 1], uc[k + 1] - uc[k], lim)
        if wedge:
            suk = 0.0   # the velocity is uniform in a wedge (no momentum without volume in its halves)
        sh[k] = shk
        sq[k] = uc[k] * shk + h[k] * suk
        sfh = sq[k]
        sfq = uc[k] * uc[k] * shk + 2.0 * h[k] * uc[k] * suk + bt[k] * h[k] * shk
        # the chain-rule slope sfq holds beta fixed inside the cell (the form of Eq. 3); the
        # conservative form (beta_gradient "none") adds the gradient of beta in the flux
        src = 0.0
        if bg == 0:
            src = -0.5 * h[k] * h[k] * (bt[k + 1] - bt[k - 1]) / (2.0 * dx)
        if use_frozen and frozen[k]:
            hpk = h[k]
            qpk = q[k]
        else:
            hpk = h[k] - 0.5 * lam * sfh
            if hpk < 0.0:
                hpk = 0.0
            # gravity and friction on the predicted volume (F26, see the docstring)
            drive = -sfq / dx + hpk * geoA[2, k] + src
            if hpk <= hd:
                qpk = 0.0
            else:
                r = _resist(code, uc[k], h[k], geoA[1, k], geoA[4, k], geoA[0, k], geoA[5, k], par, rear,
                                 front)
                qpk = _drag(code, _cu(q[k], drive, hpk * r, 0.5 * dt), hpk, par, 0.5 * dt)
            if wedge:
                # the predicted state at the centre of a wedge: its value there, with the velocity
                # the predictor gives the cell
                qpk = hck * _vel(hpk, qpk, hd) if hpk > hd else 0.0
                hpk = hck
        # the predicted velocity is bounded by the step's speed (a thin predicted layer must not
        # carry a large mass flux)
        up = _vel(hpk, qpk, hd)
        if up > umax:
            up = umax
        elif up < -umax:
            up = -umax
        qpk = hpk * up
        hp[k] = hpk
        qp[k] = qpk
        Fph[k] = qpk
        Fpq[k] = qpk * up + 0.5 * bt[k] * hpk * hpk
    # the slopes of the projection (the B cells' start volumes and the halves): the reconstruction's, or
    # with nt_projection "memory" in the second half step the staggered cells' blend (see the docstring),
    # written over sh and sq (the predictor, above, was their last other use; a second pair of arrays read
    # below made LLVM keep their loads in the loops: the half step 25 % slower)
    if par[P_NTPROJ] != 0.0:
        mh = w[3]
        if off == 0:
            # the memory slope of staggered cell k (between base cells k and k+1): the slope whose halves
            # are the base cells' halves it was made of (kept in w[3] for the second half step)
            for k in range(k0, k1):
                mh[k] = 2.0 * (h[k + 1] - h[k]) - 0.5 * (sh[k] + sh[k + 1])
        else:
            amx = 0.5 * umax
            bf = 0.0
            if pr != 0:
                bf = par[P_EPS] * max(par[P_KACT], par[P_KPASS])
            for k in range(k0 - 1, k1 + 2):
                th[k] = abs(uc[k]) + math.sqrt(bf * geoA[3, k] * max(h[k], 0.0))
            wall = h[G - 1] < h[G]
            for k in range(max(k0, G - 1), k1 + 1):
                if (k <= G and wall) or h[k - 1] <= hf or h[k] <= hf or h[k + 1] <= hf:
                    al = max(abs(uc[k - 1]), abs(uc[k]), abs(uc[k + 1]))
                else:
                    al = max(th[k - 1], th[k], th[k + 1])
                wt = al / amx if amx > 0.0 else 1.0
                if wt > 1.0:
                    wt = 1.0
                pk = mh[k] + wt * (sh[k] - mh[k])
                bd = 4.0 * h[k]
                if pk > bd:
                    pk = bd
                elif pk < -bd:
                    pk = -bd
                sq[k] = sq[k] + uc[k] * (pk - sh[k])
                sh[k] = pk
            for k in range(k0, min(k1 + 1, G - 1)):
                # the mirror images: h slopes odd, q slopes even
                sh[k] = -sh[2 * (G - 1) - k]
                sq[k] = sq[2 * (G - 1) - k]
    # positivity: the volume leaving a staggered cell through its two ends may not exceed what the
    # reconstruction puts in it; outgoing mass fluxes are scaled by th (conservative: a flux leaves
    # exactly one cell)
    for j in range(jlo - 1, jhi + 2):
        a = j + off
        b = a + 1
        c = 0.5 * (h[a] + h[b]) + 0.125 * (sh[a] - sh[b])
        o = lam * (max(Fph[b], 0.0) + max(-Fph[a], 0.0))
        th[j] = 1.0 if o <= c else c / o * (1.0 - 1e-12)
    for k in range(jlo + off, jhi + off + 2):
        # the flux at A centre k leaves B cell k-off-1 (if > 0) or B cell k-off (if < 0)
        f = th[k - off - 1] if Fph[k] > 0.0 else th[k - off]
        flim[k] = Fph[k] * f
        if f < 1.0:
            # the advective momentum flux leaves with the volume (not the pressure): a nearly
            # emptied staggered cell keeps no momentum without volume
            pk = 0.5 * bt[k] * hp[k] * hp[k]
            Fpq[k] = pk + f * (Fpq[k] - pk)
        half_r[k] = 0.5 * h[k] + 0.125 * sh[k]
        half_l[k] = 0.5 * h[k] - 0.125 * sh[k]
    bad = -1
    clipped = 0.0
    for j in range(jlo, jhi + 1):
        a = j + off
        b = a + 1
        fa = flim[a]
        fb = flim[b]
        h0 = 0.5 * (h[a] + h[b]) + 0.125 * (sh[a] - sh[b])   # the B cell's average at the start
        hn = h0 - lam * (fb - fa)
        if hn < 0.0:
            clipped -= hn
            hn = 0.0
        qa = 0.5 * (q[a] + q[b]) + 0.125 * (sq[a] - sq[b])
        # gravity on the B cell's own volume, averaged over the step (F26)
        hbar = 0.5 * (h0 + hn)
        drive = -(Fpq[b] - Fpq[a]) / dx + hbar * geoB[2, j]
        if bg == 1:
            # h^2/2 dbeta/dxi between the two predicted states: with the flux difference this makes
            # -(beta_a + beta_b)/2 (P_b - P_a)/dx, P = h^2/2, the form of Eq. (3); exactly no force
            # from a jump of K where h is uniform
            drive += (bt[b] - bt[a]) / dx * 0.25 * (hp[a] * hp[a] + hp[b] * hp[b])
        if hn <= hd or (use_frozen and frozen[a] and frozen[b]):
            qn = 0.0
        else:
            # the resistance per unit mass at the half time (the predicted states), on the B cell's
            # own volume hbar, as gravity
            hm = 0.5 * (hp[a] + hp[b])
            um = _vel(hm, 0.5 * (qp[a] + qp[b]), hd)
            r = _resist(code, um, hm, geoB[1, j], geoB[4, j], geoB[0, j], geoB[5, j], par, rear, front)
            qn = _drag(code, _cu(qa, drive, hbar * r, dt), hn, par, dt)
        if bad < 0 and not (math.isfinite(hn) and math.isfinite(qn)):
            bad = j
        hB[j] = hn
        qB[j] = qn
    return bad, clipped


# ---------------------------------------------------------------------------------------------------
# margins
@_kernel
def margins(h, n, dx, thr, i0, i1):
    """Front and rear: where h crosses ``thr``, linearly interpolated between cell centres.

    Returns (rear, front); (nan, nan) when no cell of [i0, i1] exceeds ``thr``.
    """
    first = -1
    last = -1
    for i in range(max(i0, G), min(i1, G + n - 1) + 1):
        if h[i] > thr:
            if first < 0:
                first = i
            last = i
    if first < 0:
        return math.nan, math.nan
    # rear: between first-1 (<= thr) and first (> thr)
    hm = h[first - 1] if first > G else 0.0
    rear = (first - G + 0.5) * dx - dx * (h[first] - thr) / (h[first] - hm)
    hp = h[last + 1] if last < G + n - 1 else 0.0
    front = (last - G + 0.5) * dx + dx * (h[last] - thr) / (h[last] - hp)
    return max(rear, 0.0), min(front, n * dx)


@_kernel
def _kt_stop_front_dt(h, q, h1, q1, ds, rs, lo, hi, frozen, held, flowed, dt, par):
    """The step a stop front allows (session 15, kt16; stress_findings.md F33): ``dt``, or shorter where the
    boundary of a held region would advance by two cells or more within it.

    As a flow decelerates to rest, the region that friction holds grows into it at a speed of its own, the
    stop front's ``V = a / |du/dx|`` (a the deceleration), which has nothing to do with the wave speeds of the
    CFL condition. A pressureless film on a run-out (fuzz profile-box-pressureless-staircase) stopped from its
    rear forwards at V ~ 0.94, two cells per step of dt = cfl dx / a_floor: each step stopped a pair of cells,
    one early in the step, one late, and the first stage moved both with their start velocities for the whole
    step, so what each lost before it stopped depended on where its stop fell in the step. The front was
    locked at two cells per step, and the deposit took the pair's pattern: an odd-even staircase (increments
    3.0e-5 / 5.0e-5 against 4.1e-5, alternation 7 at 16 cells). Two neighbours ``i, i + 1`` that both stop in
    the first stage (moving at the step's start, ``q1 = 0``, wet beyond h_rest, both flowed), one of them next
    to a held cell (the held region's boundary), stop ``|ts_{i+1} - ts_i|`` apart (``ts = |q| / (r - sgn(q) d)``,
    the Coulomb stop time of the stage's drive d and resistance r, ``ds``/``rs``): the step is shortened to that,
    so that the front crosses at most one cell per step. A front faster than four cells per step (a
    nearly simultaneous stop: neighbours that stop less than dt / 4 apart, at nearly the same phase) is left
    alone: resolving it would cost more than four steps per step. Returns the step, ``dt`` when nothing
    shortens it."""
    hrs = par[P_HREST]
    best = dt
    for i in range(lo, hi):
        if (q1[i] == 0.0 and q[i] != 0.0 and q1[i + 1] == 0.0 and q[i + 1] != 0.0 and not frozen[i]
                and not frozen[i + 1] and h1[i] > hrs and h1[i + 1] > hrs and flowed[i] and flowed[i + 1]
                and (held[i - 1] or held[i + 2])):
            n0 = rs[i] - (ds[i] if q[i] > 0.0 else -ds[i])
            n1 = rs[i + 1] - (ds[i + 1] if q[i + 1] > 0.0 else -ds[i + 1])
            if n0 > 0.0 and n1 > 0.0:
                dv = abs(abs(q[i + 1]) / n1 - abs(q[i]) / n0)
                if 0.25 * dt <= dv < best:
                    best = dv
    return best


@_kernel
def _kt_pair(code, h, q, h1, q1, hs, qs, frozen, held, flowed, ulo, uhi, lo, hi, dt, geo, par, w, rear, front, n):
    """The two stages of one KT step from (h, q): stage 1 into (h1, q1), stage 2 into (hs, qs), with
    the drives and resistances in ``w[8]``-``w[11]`` for :func:`_kt_heun`. ``dt < 0``: chosen by the
    first stage (``cfl dx / a_max``). The second stage is checked against the CFL condition (F21):
    it runs with the first stage's dt on the first stage's state, whose wave speeds ``a2`` can exceed
    those of the step's start by far where the first stage nearly emptied a cell (a margin cell whose
    sub-cell wedge holds its volume at the inner face: the volume leaves, the momentum of the gravity
    source of the whole start mass stays, q1/h1 is large). When ``a2 dt > KT_CFL_MAX dx`` the step is
    rejected and retried with ``dt = cfl dx / a2`` (Clawpack's rule), at most ``KT_MAX_REJECT`` times.
    Returns (dt, out1, out2, bad1, bad2, clipped1, clipped2, rejections); a dt it chose (``dt < 0`` given,
    or a retry) below ``A_COLLAPSE cfl dx`` only on a collapse (then the stages' results are incomplete); a
    dt given that short (an output just after the march's time) is run in full."""
    dx = par[P_DX]
    tries = 0
    chosen = dt < 0.0
    while True:
        dt, out1, bad1, cl1, _ = kt_stage(code, h, q, h1, q1, frozen, held, flowed, ulo, uhi, lo, hi, dt, geo, par,
                                          w, w[8], w[9], rear, front, n)
        if (chosen or tries > 0) and dt < A_COLLAPSE * par[P_CFL] * dx:
            # (a dt the caller gives may be that short: an output just after the march's time, whose copy of
            # the step must run both stages; returned here, the copy combined the first stage with a stale
            # second one, wall8)
            return dt, out1, 0.0, bad1, -1, cl1, 0.0, tries
        fill_ghosts(h1, q1, n, par[P_OUTLET] != 0.0)
        _, out2, bad2, cl2, a2 = kt_stage(code, h1, q1, hs, qs, frozen, held, flowed, ulo, uhi, lo, hi, dt, geo,
                                          par, w, w[10], w[11], rear, front, n)
        if a2 * dt <= KT_CFL_MAX * dx or tries >= KT_MAX_REJECT or bad1 >= 0 or bad2 >= 0:
            return dt, out1, out2, bad1, bad2, cl1, cl2, tries
        tries += 1
        dt = par[P_CFL] * dx / a2


@_kernel
def _kt_heun(code, H, Q, hs, w, dt, ulo, uhi, frozen, par):
    """Heun's combination of the two KT stages (:func:`_kt_pair`) into (H, Q): h = (h + h2)/2; momentum:
    the stopping rule applied to the whole step with the averaged drive and resistance (the same as
    (q + q2)/2 while the sign holds; exactly 0 where friction stops the cell, which averaging would only
    halve)."""
    d1 = w[8]
    r1 = w[9]
    d2 = w[10]
    r2 = w[11]
    for i in range(ulo, uhi + 1):
        if frozen[i]:
            continue
        hn = 0.5 * (H[i] + hs[i])
        if hn <= par[P_HDRY]:
            qn = 0.0
        else:
            qn = _drag(code, _cux(Q[i], 0.5 * (d1[i] + d2[i]), 0.5 * (r1[i] + r2[i]), dt), hn, par, dt)
        H[i] = hn
        Q[i] = qn


@_kernel
def _kt_output(code, H, Q, h1, q1, hs, qs, frozen, held, flowed, ulo, uhi, lo, hi, tau, geo, par, w, rear, front, n,
               fst):
    """The state ``tau`` after (H, Q) (a copy of the march's state: an output inside a step), in place.

    One shortened copy of the step, checked like a step of the march (:func:`_kt_pair`): the first
    stage's state depends on the step's length, and a shorter step can leave a nearly empty cell that the
    full one emptied (16 cells of F21's case: u = -56 in an output). Should its second stage exceed
    ``KT_CFL_MAX``, the output is reached by shorter steps of the copy, each checked; the march's own
    steps are not affected. Returns (volume out through the lower end, index of a non-finite cell, -1
    if none, or -2 on a collapsing step); the clipped volume is added to ``fst``."""
    vout = 0.0
    bad = -1
    while True:
        d, o1, o2, b1, b2, c1, c2, _ = _kt_pair(code, H, Q, h1, q1, hs, qs, frozen, held, flowed, ulo, uhi, lo, hi,
                                                tau, geo, par, w, rear, front, n)
        if d < tau and d < A_COLLAPSE * par[P_CFL] * par[P_DX]:
            return vout, -2
        _kt_heun(code, H, Q, hs, w, d, ulo, uhi, frozen, par)
        vout += 0.5 * (o1 + o2)
        fst[ST_CLIPPED] += 0.5 * (c1 + c2) * par[P_DX]
        bad = b1 if b1 >= 0 else b2
        if d >= tau or bad >= 0:
            return vout, bad
        tau -= d
        fill_ghosts(H, Q, n, par[P_OUTLET] != 0.0)


# ---------------------------------------------------------------------------------------------------
# the driver
@_kernel
def advance(code, h, q, t, t_target, n, geo, geos, par, held, rested, frozen, flowed, hs, qs, h1, q1, hold, qold,
            w, ist, fst, full, hout, qout):
    """March the state (h, q) from t with its own CFL steps up to t_target, or until all mass is at rest.

    The march never shortens a step for an output: when the next step would pass t_target, the state
    at t_target is computed into (hout, qout) and the march itself stays at t (so the trajectory does
    not depend on the output times). KT: a shortened copy of that step. NT: the full pair, taken into
    (hout, qout), and the output interpolated linearly in time between the states at t and t + 2 dt
    (a shortened pair diffuses as a full one: its projection does not scale with dt). Returns (t, status, ready):
    ``ready = 1`` when (hout, qout) hold the state at t_target, 0 when (h, q) themselves are at
    t_target (or at rest).

    Each macro step (one SSP-RK2 step of KT, or a pair of staggered NT steps that returns to the base
    grid) (1) marks the cells held by static friction and the frozen ones (held with held neighbours
    within 2 cells), (2) takes the non-frozen span as the active window, (3) updates that window only
    (or every cell when ``full``; the result is the same), and (4) checks that every value is finite.
    KT: a step whose second stage would exceed the CFL condition (``a2 dt > KT_CFL_MAX dx``, a2 the
    second stage's largest wave speed) is rejected and retried with ``dt = cfl dx / a2``
    (:func:`_kt_pair`, F21; counted in ``ist[ST_REJECTED]``); the step is decided on its full length
    before an output inside it is computed (:func:`_kt_output`, the shortened copy checked the same
    way), so the rejections do not depend on the output times either. The common step runs the code
    it ran before the check (the retry is out of line), bit for bit.
    The march ends at rest when every cell is frozen, when all that is not held is a film thinner than
    ``h_rest``, or when :func:`_end_game` finds the deposit at rest up to a creep; those cells are
    stopped where they are (when a face of the stopped deposit does not hold, it settles first, as in
    the deadlock below). ``flowed`` marks the cells that have flowed, once faster than that criterion's
    threshold (persistent, like ``rested``).
    Persistent counters live in ``ist``/``fst`` (indices ``ST_*``).
    """
    scheme = (code // 1000000) % 10
    fr = (code // 1000) % 10
    g0 = G
    g1 = G + n - 1
    status = REACHED
    ready = 0
    fst[ST_OUTPART] = 0.0
    # the rows of w the KT march and the classification pass on, as views taken once per call (a view
    # taken in the loop costs two atomic reference-count updates per step: the calls there keep numba
    # from pruning them)
    ds1 = w[8]
    rs1 = w[9]
    ds2 = w[10]
    rs2 = w[11]
    dsv = w[15]
    rsv = w[16]
    if ist[ST_INIT] == 0:
        # the first call: classify every cell
        for i in range(h.size):
            rested[i] = False
            held[i] = True
        ist[ST_LO] = g0
        ist[ST_HI] = g1
        ist[ST_INIT] = 1
    passes = 0
    while t < t_target:
        if ist[ST_STEPS] >= ist[ST_MAXSTEPS]:
            status = STEP_LIMIT
            break
        fill_ghosts(h, q, n, par[P_OUTLET] != 0.0)
        rear = 0.0
        front = 0.0
        if fr == 1:
            rear, front = margins(h, n, par[P_DX], par[P_HFRONT], g0, g1)
            if not math.isfinite(front):
                rear, front = 0.0, 0.0
        if ist[ST_KEEP] == 1:
            # the call before ended inside the step from this state (an output): the step it decided is
            # taken now. Classifying the state again would not give the same result (the frozen cells'
            # rested flags are set before the step), so the march would depend on the output times and an
            # output inside that step could show motion after the stop time the next classification finds
            ist[ST_KEEP] = 0
            lo = np.int64(ist[ST_LO])
            hi = np.int64(ist[ST_HI])
        else:
            # (1) held and frozen near the previous window (elsewhere nothing changed: still frozen)
            c0 = max(g0, ist[ST_LO] - 4)
            c1 = min(g1, ist[ST_HI] + 4)
            held_cells(code, h, q, rested, held, geo, geos, par, c0, c1, rear, front, n, dsv, rsv)
            for k in range(G):
                # the ghosts are held as the cells they mirror (wall) or copy (outflow), and have flowed as
                # they have (KT's shock-layer faces, F33: at the wall both sides of the face then take the
                # central flux, whose mass flux between mirror states is 0; with the ghost's flag unset, a
                # held wall cell released in the first stage saw its mirror move into it in the second and
                # took the rigid face's upwind flux through the wall; NT's h slopes read them too, F31)
                held[G - 1 - k] = held[G + k]
                held[G + n + k] = held[G + n - 1]
                flowed[G - 1 - k] = flowed[G + k]
                flowed[G + n + k] = flowed[G + n - 1]
            f0 = max(g0, c0 - 2)
            f1 = min(g1, c1 + 2)
            frozen_cells(held, frozen, f0, f1, n)
            # (np.int64: a literal -1 would make numba compile kt_stage once more, for lo = hi = -1, while
            # it types this loop)
            lo = np.int64(-1)
            hi = np.int64(-1)
            hmov = 0.0
            for i in range(f0, f1 + 1):
                if frozen[i]:
                    # a frozen cell keeps its state (q = 0) through this step: it will have rested in it.
                    # Said here, not after the step, because the window update below leaves the rested
                    # flags of the cells outside it alone; with them stale, a cell that froze and later
                    # came back into the classification range could be judged differently with and
                    # without the window (found with the central-difference K choice, pluss87 NT 30 cells)
                    rested[i] = True
                if not frozen[i]:
                    if lo < 0:
                        lo = i
                    hi = i
                    if not held[i] and h[i] > hmov:
                        hmov = h[i]
            if lo < 0:
                status = AT_REST
                break
            if hmov <= par[P_HREST]:
                # all that is not held by friction is a film thinner than h_rest (the residue numerical diffusion
                # leaves behind a stopped or stopping mass, which on a slope steeper than delta would trickle
                # for ever): it is stopped where it is, and the state is final
                for i in range(lo, hi + 1):
                    if not held[i]:
                        fst[ST_FILM] += h[i] * par[P_DX]
                        q[i] = 0.0
                status = AT_REST
                break
            # the stopping criterion: a deposit whose cells that are not held only creep (slower than the
            # friction of one step of the march removes) is stopped where it is; when it is statically
            # admissible the state is final, else (some face that friction does not hold) the stopped deposit
            # goes on to the settle below (fst[ST_DT] = 0 before the first step: never a release at t = 0)
            eg = 0
            if fst[ST_DT] > 0.0:
                eg = _end_game(code, h, q, held, flowed, lo, hi, geo, geos, par, rear, front, n,
                               (2.0 if scheme == 1 else 1.0) * fst[ST_DT])
            if eg > 0:
                nstop = 0
                for i in range(lo, hi + 1):
                    if not held[i] and (eg == 1 or q[i] != 0.0):
                        if h[i] <= par[P_HREST]:
                            fst[ST_FILM] += h[i] * par[P_DX]
                        else:
                            fst[ST_CREEP] += h[i] * par[P_DX]
                        q[i] = 0.0
                        nstop += 1
                if eg == 1:
                    status = AT_REST
                    break
                if nstop > 0 and passes < 10000:
                    # (stopped where they are, as a step of the stopping rule would: the deadlock test below
                    # then sees a deposit at rest)
                    for i in range(lo, hi + 1):
                        rested[i] = True
                    passes += 1
                    continue
            # the rest test's deadlock: every cell thicker than h_rest stayed at rest through the last step
            # (the cells' balances hold), but not every one is held (a face balance does not): those faces
            # settle, and the classification starts again on the settled state (no step is taken)
            hq = 0.0
            for i in range(lo, hi + 1):
                if (q[i] != 0.0 or not rested[i]) and h[i] > hq:
                    hq = h[i]
            if hq <= par[P_HREST] and passes < 10000:
                if settle_faces(code, h, q, rested, frozen, max(lo, g0), min(hi, g1), geos, par, rear, front) > 0:
                    passes += 1
                    continue
            passes = 0
            ist[ST_LO] = lo
            ist[ST_HI] = hi
        ulo = g0 if full else lo
        uhi = g1 if full else hi
        # keep the old state of the window for the rested flags
        for i in range(ulo, uhi + 1):
            hold[i] = h[i]
            qold[i] = q[i]
        bad = -1
        partial = False
        clip0 = fst[ST_CLIPPED]
        cap0 = fst[ST_CAPPED]
        H = h
        Q = q
        if scheme == 0:
            # ---- KT + SSP-RK2
            # the stage writes every cell of [ulo, uhi]; the G cells beyond each end (read by the
            # second stage's reconstruction) are copied
            for i in range(max(0, ulo - G), ulo):
                h1[i] = h[i]
                q1[i] = q[i]
            for i in range(uhi + 1, min(h.size, uhi + G + 1)):
                h1[i] = h[i]
                q1[i] = q[i]
            dt, out1, bad1, cl1, _ = kt_stage(code, h, q, h1, q1, frozen, held, flowed, ulo, uhi, lo, hi, -1.0, geo,
                                              par, w, ds1, rs1, rear, front, n)
            if dt < A_COLLAPSE * par[P_CFL] * par[P_DX]:
                status = DT_COLLAPSE
                break
            # a stop front that would cross two cells or more in the step: the step shortened to the interval
            # between the two stops, the first stage taken again (kt16, F33: _kt_stop_front_dt)
            dtv = _kt_stop_front_dt(h, q, h1, q1, ds1, rs1, lo, hi, frozen, held, flowed, dt, par)
            if dtv < dt:
                dt, out1, bad1, cl1, _ = kt_stage(code, h, q, h1, q1, frozen, held, flowed, ulo, uhi, lo, hi, dtv,
                                                  geo, par, w, ds1, rs1, rear, front, n)
            fill_ghosts(h1, q1, n, par[P_OUTLET] != 0.0)
            _, out2, bad2, cl2, a2 = kt_stage(code, h1, q1, hs, qs, frozen, held, flowed, ulo, uhi, lo, hi, dt, geo,
                                              par, w, ds2, rs2, rear, front, n)
            if a2 * dt > KT_CFL_MAX * par[P_DX] and bad1 < 0 and bad2 < 0:
                # the second stage beyond the CFL condition (F21, :func:`_kt_pair`): the step is rejected and
                # retried with cfl dx / a2 (a rare path, out of line: the common step's code stays as it was)
                dt, out1, out2, bad1, bad2, cl1, cl2, tries = _kt_pair(code, h, q, h1, q1, hs, qs, frozen, held,
                                                                        flowed, ulo, uhi, lo, hi, par[P_CFL] * par[P_DX] / a2,
                                                                        geo, par, w, rear, front, n)
                if dt < A_COLLAPSE * par[P_CFL] * par[P_DX]:
                    status = DT_COLLAPSE
                    break
                if t + dt <= t_target:
                    ist[ST_REJECTED] += tries + 1
            if t + dt > t_target:
                # the output lies inside this step: a shortened copy of it, the march stays at t (the step
                # was decided, and if need be rejected, on its full length: the march's steps do not depend
                # on the output times). The copy is checked like a step (:func:`_kt_output`)
                partial = True
                for i in range(h.size):
                    hout[i] = h[i]
                    qout[i] = q[i]
                H = hout
                Q = qout
                vout, bad = _kt_output(code, H, Q, h1, q1, hs, qs, frozen, held, flowed, ulo, uhi, lo, hi,
                                       t_target - t, geo, par, w, rear, front, n, fst)
                if bad == -2:
                    status = DT_COLLAPSE
                    break
            else:
                # Heun: h = (h + h2)/2; momentum: the stopping rule applied to the whole step with the
                # averaged drive and resistance (the same as (q + q2)/2 while the sign holds; exactly 0
                # where friction stops the cell, which averaging would only halve)
                d1 = ds1
                r1 = rs1
                d2 = ds2
                r2 = rs2
                for i in range(ulo, uhi + 1):
                    if frozen[i]:
                        continue
                    hn = 0.5 * (h[i] + hs[i])
                    if hn <= par[P_HDRY]:
                        qn = 0.0
                    else:
                        qn = _drag(code, _cux(q[i], 0.5 * (d1[i] + d2[i]), 0.5 * (r1[i] + r2[i]), dt), hn, par, dt)
                    h[i] = hn
                    q[i] = qn
                vout = 0.5 * (out1 + out2)  # dt * flux: a volume already
                fst[ST_CLIPPED] += 0.5 * (cl1 + cl2) * par[P_DX]
                bad = bad1 if bad1 >= 0 else bad2
            t_new = t + dt
        else:
            # ---- NT: a pair of staggered steps with one dt
            amax = 0.0
            for i in range(max(g0, lo - 1), min(g1, hi + 1) + 1):
                u = _vel(h[i], q[i], par[P_HDRY])
                bmax = par[P_EPS] * max(par[P_KACT], par[P_KPASS]) * geo[3, i]
                if (code // 10000) % 10 == 0:
                    bmax = 0.0
                a = abs(u) + math.sqrt(bmax * h[i])
                if a > amax:
                    amax = a
            if amax < par[P_AFLOOR]:
                amax = par[P_AFLOOR]
            dt = par[P_CFL] * par[P_DX] / amax
            if dt < A_COLLAPSE * par[P_CFL] * par[P_DX]:
                status = DT_COLLAPSE
                break
            if t + 2.0 * dt > t_target:
                # the output lies inside this pair: the pair is taken in full into (hout, qout), and the
                # output is interpolated linearly in time between the march's state at t and that one
                # (below); the march stays at t. Not a shortened pair: the NT pair's projection onto the
                # staggered grid and back moves volume whatever its length (its numerical diffusion goes
                # as dx^2/dt), so a short pair took out through the outlet more than the full pair did
                partial = True
                for i in range(h.size):
                    hout[i] = h[i]
                    qout[i] = q[i]
                H = hout
                Q = qout
            # base -> staggered: stag j between base j and j+1; j in [ulo-4, uhi+3] within [g0-1, g1]
            jlo = max(g0 - 1, ulo - 4)
            jhi = min(g1, uhi + 3)
            RA = w[12]
            FA = w[14]
            LB = w[16]
            FB = w[17]
            umax = 2.0 * amax  # bound of predicted velocities (generous: accelerating fronts have c -> 0)
            # (the ghosts' flowed flags, which nt_half's h slopes read, were set with the held cells above)
            bad1, cl1 = nt_half(code, H, Q, hs, qs, frozen, flowed, True, jlo, jhi, 0, dt, umax, geo, geos, par, w,
                                RA, w[13], FA, rear, front)
            fill_ghosts_stag(hs, qs, n, par[P_OUTLET] != 0.0)
            # staggered -> base: base i between stag i-1 and i
            bad2, cl2 = nt_half(code, hs, qs, h1, q1, frozen, flowed, False, ulo, uhi, -1, dt, umax, geos, geo, par,
                                w, w[15], LB, FB, rear, front)
            # Net volume (/dx) through the base face between cells i and i+1 (the centre of staggered
            # cell i) over the pair: T = R_i - L^s_i + dt/dx (F_i + F^s_i), with R_i the right half of
            # base cell i, L^s_i the left half of staggered cell i and F, F^s the limited mass fluxes
            # of the two half steps at base centre i and at the face. The pair is h_i - (T_{i+1/2} -
            # T_{i-1/2}). Frozen cells keep their state: T = 0 on every face of a frozen cell (and at
            # the wall), so the volume they would have exchanged stays with the neighbour. Should a
            # cell come out negative, its deficit is taken from the next cell down (the transfer
            # through its right face is reduced): conservative and h >= 0.
            lam = dt / par[P_DX]
            # the speed no cell that drains in the pair may exceed (see below): twice the pair's
            # largest wave speed (the dry-front speed u + 2c of its states) and what gravity and
            # friction add over the pair
            ucap = 2.0 * amax + 2.0 * dt * (1.0 + par[P_MU] + par[P_MUF] + par[P_MUR])
            gl = 0.0
            gr = 0.0
            for i in range(ulo, uhi + 1):
                if (i == g0) or frozen[i - 1] or frozen[i]:
                    gl = 0.0
                else:
                    gl = RA[i - 1] - LB[i - 1] + lam * (FA[i - 1] + FB[i - 1]) if i == ulo else gl
                right_zero = frozen[i] or (i < g1 and frozen[i + 1])
                gr = 0.0 if right_zero else RA[i] - LB[i] + lam * (FA[i] + FB[i])
                if i == g1 and gr < 0.0 and par[P_OUTLET] != 0.0:
                    # one-way outlet: no volume enters through the lower end (the staggered cell on it
                    # holds only what came from inside; its return is not let in: fill_ghosts, F20)
                    gr = 0.0
                if frozen[i]:
                    H[i] = hold[i]
                    Q[i] = qold[i]
                else:
                    hn = hold[i] - (gr - gl)
                    if hn < 0.0:
                        if right_zero:
                            cl2 -= hn
                        else:
                            gr += hn
                        hn = 0.0
                    H[i] = hn
                    qn = q1[i] if hn > par[P_HDRY] else 0.0
                    if abs(qn) > ucap * hn:
                        # no cell is faster than the pair's speed bound ucap: a cell that lost most of
                        # its volume keeps the momentum its start volume took from the sources (gravity
                        # on all of it), and a film beside a thick moving cell can take from the
                        # projection a momentum out of proportion to its volume (F22: a film of h 1e-8
                        # at |u| ~ 1e4; F30: h 5.8e-8 at 1.2e4, not draining). The momentum removed is
                        # booked in ST_CAPPED
                        qc = math.copysign(ucap * hn, qn)
                        fst[ST_CAPPED] += abs(qn - qc) * par[P_DX]
                        qn = qc
                    Q[i] = qn
                gl = gr
            vout = gr * par[P_DX] if uhi == g1 else 0.0
            fst[ST_CLIPPED] += (cl1 * 0.5 + cl2) * par[P_DX]
            bad = bad1 if bad1 >= 0 else bad2
            t_new = t + 2.0 * dt
        # (4) finite? (KT: every stage value was checked, and Heun's averages of finite values are finite)
        if bad < 0 and scheme != 0:
            for i in range(ulo, uhi + 1):
                if not (math.isfinite(H[i]) and math.isfinite(Q[i])):
                    bad = i
                    break
        if bad >= 0:
            ist[ST_BAD] = bad
            status = NONFINITE
            break
        if partial:
            ist[ST_PARTIAL] += 1
            ist[ST_KEEP] = 1   # the next call takes this step from this state (see above)
            if scheme == 1:
                # NT: the state at t_target between the march's states at t and t + 2 dt (a convex
                # combination: h >= 0, the volume with what left conserved, the outflow monotone); the
                # counters of the pair are the march's to book when it takes the pair
                th = (t_target - t) / (2.0 * dt)
                for i in range(ulo, uhi + 1):
                    hout[i] = h[i] + th * (hout[i] - h[i])
                    qout[i] = q[i] + th * (qout[i] - q[i])
                vout = th * vout
                fst[ST_CLIPPED] = clip0
                fst[ST_CAPPED] = cap0
            fst[ST_OUTPART] = vout
            fill_ghosts(hout, qout, n, par[P_OUTLET] != 0.0)
            ready = 1
            break
        fst[ST_MASS_OUT] += vout
        ist[ST_UPDATES] += uhi - ulo + 1
        for i in range(ulo, uhi + 1):
            rested[i] = (qold[i] == 0.0) and (q[i] == 0.0)
        # the stopping criterion (_end_game) needs to know which cells have flowed: been faster than the
        # speed friction removes in one step of the march (2 dt for the NT pair, dt for KT)
        tau = (2.0 if scheme == 1 else 1.0) * dt
        for i in range(ulo, uhi + 1):
            if q[i] != 0.0 and not flowed[i] and h[i] > par[P_HREST]:
                u = _vel(h[i], q[i], par[P_HDRY])
                r = _resist(code, u, h[i], geo[1, i], geo[4, i], geo[0, i], geo[5, i], par, rear, front)
                if abs(u) > tau * r:
                    flowed[i] = True
        ist[ST_STEPS] += 1
        fst[ST_DT] = dt
        t = t_new
    fill_ghosts(h, q, n, par[P_OUTLET] != 0.0)
    return t, status, ready


# the driver with the effect code a compile-time constant (opt-in: fv.March(setup, specialize=True))
_SPECIALIZED: dict = {}


def advance_for(code: int):
    """:func:`advance` compiled for one effect code with ``code`` a numba literal.

    Every effect test is then a compile-time constant and LLVM drops absent effects: the KT step runs
    ~20-30 % faster, with the same bits. The price is a full compile (10-15 s; cached on disk, like the
    generic driver) per combination instead of one for all, hence not the default (the default tests use
    27 combinations, CI starts with an empty cache). Called like :func:`advance` (``code`` is ignored: the
    compiled one is used).
    """
    fn = _SPECIALIZED.get(code)
    if fn is None:
        fn = _SPECIALIZED[code] = _specialize(int(code))
    return fn


def _specialize(literal_code: int):
    # literal_code is a closure variable: numba types it as a literal, and so do the kernels it is passed to
    @njit(cache=True)
    def advance_literal(code, h, q, t, t_target, n, geo, geos, par, held, rested, frozen, flowed, hs, qs, h1, q1,
                        hold, qold, w, ist, fst, full, hout, qout):
        return advance(literal_code, h, q, t, t_target, n, geo, geos, par, held, rested, frozen, flowed, hs, qs,
                       h1, q1, hold, qold, w, ist, fst, full, hout, qout)
    return advance_literal


# ===================================================================================================
# numpy twins (every cell at once; held equal to the kernels by tests/unit/test_eulerian_kernels.py)
def limit_np(a, b, lim):
    """Twin of :func:`_limit` on arrays."""
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    same = a * b > 0.0
    s = np.sign(a)
    aa, bb = np.abs(a), np.abs(b)
    with np.errstate(divide="ignore", invalid="ignore"):
        if lim == 0:
            r = s * np.minimum(aa, bb)
        elif lim == 1:
            r = 2.0 * a * b / np.where(same, a + b, 1.0)
        elif lim == 2:
            r = s * np.maximum(np.minimum(2.0 * aa, bb), np.minimum(aa, 2.0 * bb))
        else:
            r = s * np.minimum(np.minimum(2.0 * aa, 2.0 * bb), 0.5 * (aa + bb))
    return np.where(same, r, 0.0)


def hslope_np(h, lim, thr):
    """Twin of :func:`_hslope` for every cell: the margin rule for cells 2 .. N-3, the limiter at 1 and N-2."""
    h = np.asarray(h, dtype=float)
    N = h.size
    s = np.zeros(N)
    s[1:-1] = limit_np(h[1:-1] - h[:-2], h[2:] - h[1:-1], lim)
    i = np.arange(2, N - 2)
    h0 = h[i]
    a = h0 - h[i - 1]
    b = h[i + 1] - h0
    rd = h[i + 1] <= thr
    ld = h[i - 1] <= thr
    rm = ~rd & (h[i + 2] <= thr)
    lm = ~ld & (h[i - 2] <= thr)
    wet = h0 > thr
    right = wet & (rd | rm) & ~(ld | lm) & (a < 0.0) & (rd | (b < 0.0))
    left = wet & (ld | lm) & ~(rd | rm) & (b > 0.0) & (ld | (a > 0.0))
    bound_r = np.where(rd, 2.0 * h0, -2.0 * b)
    bound_l = np.where(ld, 2.0 * h0, 2.0 * a)
    s_r = np.where(-a < bound_r, a, -bound_r)
    s_l = np.where(b < bound_l, b, bound_l)
    if lim == 4:
        # the second-order slope of the cell next to a margin cell (see _slope5)
        sq_r = -(1.5 * a - 0.5 * (h[i - 1] - h[i - 2]))
        sq_l = 1.5 * b - 0.5 * (h[i + 2] - h[i + 1])
        s_r = np.where(rm, -np.minimum(np.minimum(np.maximum(sq_r, 0.0), -2.0 * a), bound_r), s_r)
        s_l = np.where(lm, np.minimum(np.minimum(np.maximum(sq_l, 0.0), 2.0 * b), bound_l), s_l)
    s[i] = np.where(right, s_r, np.where(left, s_l, s[i]))
    return s


def wedge_np(h, lim, thr, sl=None):
    """Twin of :func:`_wedge` for every cell (cells 3 .. N-4; 0 elsewhere); returns (side, s). ``sl``: the
    slopes of :func:`hslope_np` if already computed (per cell, e.g. with limiters that differ by cell)."""
    h = np.asarray(h, dtype=float)
    N = h.size
    if sl is None:
        sl = hslope_np(h, lim, thr)
    side = np.zeros(N, dtype=np.int64)
    s = np.zeros(N)
    i = np.arange(3, N - 3)
    h0 = h[i]
    wet = h0 > thr
    mr = wet & (h[i + 1] <= thr) & (h[i - 1] > thr) & (h[i - 2] > thr)
    ml = wet & ~mr & (h[i - 1] <= thr) & (h[i + 1] > thr) & (h[i + 2] > thr)
    s_r = -sl[i - 1]
    s_l = sl[i + 1]
    wr = mr & (s_r > 0.0) & (h0 < 0.5 * s_r)
    wl = ml & (s_l > 0.0) & (h0 < 0.5 * s_l)
    side[i] = np.where(wr, 1, np.where(wl, -1, 0))
    s[i] = np.where(wr, s_r, np.where(wl, s_l, 0.0))
    return side, s


def wall_np(h, sl, side, s, lim, thr):
    """Twin of :func:`_wall_slope` and :func:`_wall_wedge` (arrays with the wall at xi = 0 between the
    ghost G-1 and the cell G, ghosts filled): the slopes ``sl`` and the wedges ``(side, s)`` of
    :func:`hslope_np` / :func:`wedge_np` with those of the wall cell and its image replaced (copies)."""
    sl = np.array(sl, dtype=float)
    side = np.array(side)
    s = np.array(s, dtype=float)
    h0 = h[G]
    b = h[G + 1] - h0
    if h0 > thr and b > 0.0:
        r = b if b < 2.0 * h0 else 2.0 * h0
        sw = sl[G + 1]
        sl[G], sl[G - 1] = r, -r
        if h[G + 1] > thr and h[G + 2] > thr:
            if sw > 0.0 and h0 < 0.5 * sw:
                side[G], side[G - 1] = -1, 1
                s[G], s[G - 1] = sw, sw
    return sl, side, s


def hfaces_np(h, lim, thr, wall=False):
    """Twin of :func:`_hfaces` for every cell; returns (west, east). ``wall``: with the wall rules of
    :func:`wall_np` (as the solver's kernels reconstruct; :func:`_hfaces` itself has none)."""
    h = np.asarray(h, dtype=float)
    sl = hslope_np(h, lim, thr)
    side, s = wedge_np(h, lim, thr)
    if wall:
        sl, side, s = wall_np(h, sl, side, s, lim, thr)
    top = np.sqrt(2.0 * h * s * (side != 0))
    hw = np.where(side == 1, top, np.where(side == -1, 0.0, h - 0.5 * sl))
    he = np.where(side == 1, 0.0, np.where(side == -1, top, h + 0.5 * sl))
    return hw, he


def nt_margin_np(h, lim, thr, sl=None):
    """Twin of :func:`_nt_margin` for every cell; returns (slope, centre value, wedge?). ``sl``: as in
    :func:`wedge_np`."""
    h = np.asarray(h, dtype=float)
    if sl is None:
        sl = hslope_np(h, lim, thr)
    side, s = wedge_np(h, lim, thr, sl)
    w = side != 0
    top = np.sqrt(2.0 * h * s * w)
    with np.errstate(divide="ignore", invalid="ignore"):
        ell = np.where(w, 2.0 * h / np.where(w, top, 1.0), 1.0)
        outer = np.where(ell > 0.5, 0.5 * s * (ell - 0.5) * (ell - 0.5), 0.0)
        centre = np.where(ell > 0.5, top * (1.0 - 0.5 / ell), 0.0)
    sl_w = 8.0 * (outer - 0.5 * h)
    slope = np.where(side == 1, sl_w, np.where(side == -1, -sl_w, sl))
    return slope, np.where(w, centre, h), w


def vel_np(h, q, h_dry):
    """Twin of :func:`_vel`."""
    h = np.asarray(h, dtype=float)
    q = np.asarray(q, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        wet = q / np.where(h >= h_dry, h, 1.0)
    return np.where(h >= h_dry, wet, 2.0 * h * q / (h * h + h_dry * h_dry))


def kslope_np(h, uc, hd):
    """Twin of :func:`_kslope` for every interior index (0 at the two ends of the array)."""
    out = np.zeros(h.size)
    wl = h[:-2] > hd
    wr = h[2:] > hd
    c = 0.5 * (uc[2:] - uc[:-2])
    left = uc[1:-1] - uc[:-2]
    right = uc[2:] - uc[1:-1]
    out[1:-1] = np.where(wl & wr, c, np.where(wl, left, np.where(wr, right, 0.0)))
    return out


def beta_np(code, du, cosz, par):
    """Twin of :func:`_beta`."""
    pr = (code // 10000) % 10
    if pr == 0:
        return np.zeros_like(np.asarray(cosz, dtype=float))
    if pr == 1:
        return par[P_EPS] * par[P_KACT] * cosz
    du = np.where(np.abs(du) <= par[P_DUMIN], 0.0, du)
    return par[P_EPS] * np.where(du >= 0.0, par[P_KACT], par[P_KPASS]) * cosz


def slow_k_np(code, du, uc, geo, par):
    """The velocity differences of the KT reconstruction with a compression (du < -dumin) in a
    neighbourhood slower than friction stops within one cell (u^2 <= 2 dx R/h for the cell and both
    neighbours, ``R/h = geo[5]``) set to 0, as :func:`_kt_recon` does before Eq. (13)."""
    if (code // 10000) % 10 != 2:
        return du
    c2 = 2.0 * par[P_DX] * geo[5]
    u2 = uc * uc
    slow = np.zeros(du.size, dtype=bool)
    slow[1:-1] = (u2[:-2] <= c2[1:-1]) & (u2[1:-1] <= c2[1:-1]) & (u2[2:] <= c2[1:-1])
    return np.where((du < -par[P_DUMIN]) & slow, 0.0, du)


def resist_np(code, u, h, zeta, lamk, x, par, rear, front):
    """Twin of :func:`_resist` (the core's laws on arrays)."""
    fr = (code // 1000) % 10
    curv = (code // 100) % 10
    dr = (code // 10) % 10
    lk = lamk if curv == 1 else 0.0
    if fr == 0:
        mu = par[P_MU]
    else:
        g = 0.5 * (front - rear)
        r = np.clip((x - 0.5 * (front + rear)) / g, -1.0, 1.0) if g > 0 else 0.0
        mu = 0.5 * ((par[P_MUF] - par[P_MUR]) * r + (par[P_MUF] + par[P_MUR]))
    load = np.cos(zeta) + lk * u * u
    R = mu * np.maximum(load, 0.0)
    return R


def drag_np(code, q, h, par, dt):
    """Twin of :func:`_drag`."""
    q = np.asarray(q, dtype=float)
    if (code // 10) % 10 == 0:
        return q
    hh = np.maximum(h, par[P_HDRY])
    k = dt * par[P_COE] / hh
    with np.errstate(divide="ignore", invalid="ignore"):
        qn = 2.0 * q / (1.0 + np.sqrt(1.0 + 4.0 * k * np.abs(q) / np.where(h > 0.0, h, 1.0)))
    return np.where((q == 0.0) | (h <= 0.0), q, qn)


def fill_ghosts_np(h, q, n, oneway=True):
    """Twin of :func:`fill_ghosts` (in place)."""
    h[G - 1::-1][:G] = h[G:2 * G]
    q[G - 1::-1][:G] = -q[G:2 * G]
    back = oneway and q[G + n - 1] < 0.0
    h[G + n:G + n + G] = 0.0 if back else h[G + n - 1]
    q[G + n:G + n + G] = 0.0 if back else q[G + n - 1]


def face_holds_np(code, h, geos, par, rear, front):
    """Twin of :func:`_face_holds` for every face j+1/2, j = 0 .. N-2 (bool array of length N-1)."""
    return face_excess_np(code, h, geos, par, rear, front) == 0.0


def held_cells_np(code, h, q, rested, geo, par, rear, front, geos=None, chain=True):
    """Twin of :func:`held_cells` over the physical cells (ghosts filled); returns held (bool, all cells).
    ``chain=False``: without the chain rule (the rule before F23, for comparisons)."""
    lim = (code // 100000) % 10
    bg = code % 10
    dx = par[P_DX]
    N = h.size
    i = np.arange(G, N - G)
    hW, hE = hfaces_np(h, lim, par[P_HFRONT], wall=(code // 1000000) % 10 == 0)
    b = beta_np(code, np.zeros(N), geo[3], par)
    pl = 0.25 * (b[i - 1] * hE[i - 1] ** 2 + b[i] * hW[i] ** 2)
    pr = 0.25 * (b[i] * hE[i] ** 2 + b[i + 1] * hW[i + 1] ** 2)
    drive = -(pr - pl) / dx + h[i] * geo[2, i]
    if bg == 1:
        drive = drive + 0.5 * h[i] * h[i] * (b[i + 1] - b[i - 1]) / (2.0 * dx)
    R = h[i] * resist_np(code, 0.0, h[i], geo[1, i], geo[4, i], geo[0, i], par, rear, front)
    held = np.ones(N, dtype=bool)
    n = N - 2 * G
    fh = face_holds_np(code, h, geos, par, rear, front)        # face j+1/2 at index j
    thr = par[P_HREST]
    wet = h > thr
    left_ok = ~((i - 1 >= G) & wet[i - 1] & (q[i - 1] == 0.0)) | fh[i - 1]
    right_ok = ~((i + 1 <= G + n - 1) & wet[i + 1] & (q[i + 1] == 0.0)) | fh[i]
    faces = ~wet[i] | (left_ok & right_ok)
    rest = q[i] == 0.0
    wet0 = h[i] > par[P_HDRY]
    alone = rest & wet0 & (np.abs(drive) <= R)
    held[i] = np.where(~rest, False, ~wet0 | ((rested[i] | (np.abs(drive) <= R)) & faces))
    # pairs with a neighbour held alone (inside the physical range)
    m = i.size
    pair = np.zeros(m, dtype=bool)
    for off in (-1, 1):
        k = np.arange(m) + off
        ok = (k >= 0) & (k < m)
        kk = np.clip(k, 0, m - 1)
        pair |= ok & alone[kk] & (np.abs(drive + drive[kk]) <= R + R[kk])
    cand = rest & wet0 & ~held[i] & pair & faces
    held[i] = held[i] | cand
    # chains: a maximal run of wet cells at rest held neither alone nor in a pair, with the adjoining
    # wet cells at rest held alone (at least one), holds as a whole when |sum d| <= sum R and every
    # face of the run holds
    hi_ = held[i].copy()
    free = rest & wet0 & ~hi_
    prop = rest & wet0 & hi_ & (np.abs(drive) <= R)
    k = 0
    while chain and k < m:
        if not free[k]:
            k += 1
            continue
        a = k
        while k + 1 < m and free[k + 1]:
            k += 1
        b = k
        lo_ = a
        while lo_ - 1 >= 0 and prop[lo_ - 1]:
            lo_ -= 1
        hi2 = b
        while hi2 + 1 < m and prop[hi2 + 1]:
            hi2 += 1
        # (summed in the kernel's order: the run, then outwards to the left, then to the right)
        order = list(range(a, b + 1)) + list(range(a - 1, lo_ - 1, -1)) + list(range(b + 1, hi2 + 1))
        ds = rs = 0.0
        for c in order:
            ds += float(drive[c])
            rs += float(R[c])
        pushed = (a - 1 >= 0 and q[i[a - 1]] != 0.0 and h[i[a - 1]] > thr) or \
            (b + 1 < m and q[i[b + 1]] != 0.0 and h[i[b + 1]] > thr)
        if (lo_ < a or hi2 > b) and not pushed and abs(ds) <= rs and faces[a:b + 1].all():
            held[i[a:b + 1]] = True
        k = b + 1
    return held


def face_excess_np(code, h, geos, par, rear, front):
    """Twin of :func:`_face_excess` for every face j+1/2, j = 0 .. N-2."""
    pr = (code // 10000) % 10
    j = np.arange(h.size - 1)
    hx = (h[j + 1] - h[j]) / par[P_DX]
    sz = geos[2, j]
    ba = beta_np(code, np.zeros(j.size), geos[3, j], par)
    bp = par[P_EPS] * par[P_KPASS] * geos[3, j] if pr == 2 else ba
    d1 = sz - ba * hx
    d2 = sz - bp * hx
    d = np.where(np.abs(d1) < np.abs(d2), d1, d2)
    r = resist_np(code, 0.0, np.ones(j.size), geos[1, j], geos[4, j], geos[0, j], par, rear, front)
    e = np.abs(d) - r
    return np.where((d1 * d2 <= 0.0) | (e <= 1e-13), 0.0, np.where(d > 0.0, e, -e))


def settle_faces_np(code, h, q, rested, frozen, i0, i1, geos, par, rear, front):
    """Twin of :func:`settle_faces` (the faces in sequence, as the kernel: each sees those settled
    before it); returns (settled h, faces moved)."""
    pr = (code // 10000) % 10
    h = np.array(h, dtype=float)
    thr = par[P_HREST]
    m = 0
    for j in range(i0, i1):
        if frozen[j] or frozen[j + 1] or not (rested[j] and rested[j + 1]) or q[j] != 0.0 or q[j + 1] != 0.0 \
                or h[j] <= thr or h[j + 1] <= thr:
            continue
        e = face_excess_np(code, h[j:j + 2], geos[:, j:j + 1], par, rear, front)[0]
        ba = float(beta_np(code, np.zeros(1), geos[3, j:j + 1], par)[0])
        if e == 0.0 or ba <= 0.0:
            continue
        bp = par[P_EPS] * par[P_KPASS] * geos[3, j] if pr == 2 else ba
        hx = (h[j + 1] - h[j]) / par[P_DX]
        sz = geos[2, j]
        r = float(resist_np(code, 0.0, np.ones(1), geos[1, j:j + 1], geos[4, j:j + 1], geos[0, j:j + 1], par, rear,
                            front)[0])
        if sz - ba * hx > 0.0:
            c = sz - r
            hxs = c / bp if c > 0.0 else c / ba
        else:
            c = sz + r
            hxs = c / ba if c >= 0.0 else c / bp
        d = min(max(0.5 * (hxs - hx) * par[P_DX], -h[j + 1]), h[j])
        if d != 0.0:
            h[j] -= d
            h[j + 1] += d
            m += 1
    return h, m


def end_game_np(code, h, q, held, flowed, lo, hi, geo, geos, par, rear, front, n, tau):
    """Twin of :func:`_end_game`."""
    thr = par[P_HREST]
    i = np.arange(lo, hi + 1)
    u = vel_np(h[i], q[i], par[P_HDRY])
    r = resist_np(code, u, h[i], geo[1, i], geo[4, i], geo[0, i], par, rear, front)
    cand = ~held[i] & (h[i] > thr)
    cells = np.all(~cand | (flowed[i] & (np.abs(u) <= tau * r)))
    j = np.arange(max(lo - 1, G), min(hi, G + n - 2) + 1)
    fh = face_holds_np(code, h, geos, par, rear, front)
    faces = np.all(~((h[j] > thr) & (h[j + 1] > thr)) | fh[j])
    return 0 if not cells else (1 if faces else 2)


def frozen_cells_np(held, n):
    """Twin of :func:`frozen_cells` over the physical cells (ghost neighbours count as held)."""
    N = held.size
    hp = held.copy()
    hp[:G] = True
    hp[G + n:] = True
    fr = np.zeros(N, dtype=bool)
    i = np.arange(G, G + n)
    fr[i] = hp[i - 2] & hp[i - 1] & hp[i] & hp[i + 1] & hp[i + 2]
    return fr


def kt_stage_np(code, h, q, frozen, dt, geo, par, n, rear, front, slo=None, shi=None, held=None, flowed=None):
    """Twin of :func:`kt_stage` on all physical cells; returns (h1, q1, dt, out, drive, hR, a_max)."""
    if held is None:
        held = np.zeros(h.size, dtype=bool)
    if flowed is None:
        flowed = np.zeros(h.size, dtype=bool)
    lim = (code // 100000) % 10
    bg = code % 10
    dx = par[P_DX]
    hd = par[P_HDRY]
    N = h.size
    slo = G if slo is None else slo
    shi = G + n - 1 if shi is None else shi
    uc = vel_np(h, q, hd)
    su = np.zeros(N)
    hW, hE = hfaces_np(h, lim, par[P_HFRONT], wall=True)
    # a margin wedge of a cell that has flowed, moving outward (a front) or at rest and not held: its top at most
    # the inner neighbour's face value (_kt_recon); the wall cell's own wedge stays
    sl0 = hslope_np(h, lim, par[P_HFRONT])
    side0, ws0 = wedge_np(h, lim, par[P_HFRONT], sl0)
    sl, wside, _ = wall_np(h, sl0, side0, ws0, lim, par[P_HFRONT])
    fr = np.zeros(N)
    fl = np.zeros(N)
    fr[1:] = h[:-1] + 0.5 * sl[:-1]          # the inner neighbour's face value (margin on the right)
    fl[:-1] = h[1:] - 0.5 * sl[1:]           # (margin on the left)
    rest = (uc == 0.0) & ~held
    outr = (side0 == 1) & flowed & ((uc > 0.0) | rest) & (hW > fr)
    outl = (side0 == -1) & flowed & ((uc < 0.0) | rest) & (hE > fl)
    if wside[G] != side0[G]:
        outr[G - 1:G + 1] = False
        outl[G - 1:G + 1] = False
    keepr = outr & (fr >= 2.0 * h)
    keepl = outl & (fl >= 2.0 * h)
    lin = (outr & ~keepr) | (outl & ~keepl)
    hW = np.where(keepr, fr, np.where(lin, h - 0.5 * sl, hW))
    hE = np.where(keepl, fl, np.where(lin, h + 0.5 * sl, hE))
    su[1:-1] = limit_np(uc[1:-1] - uc[:-2], uc[2:] - uc[1:-1], lim)
    uE, uW = uc + 0.5 * su, uc - 0.5 * su
    du = su if par[P_KSLOPE] == 0.0 else kslope_np(h, uc, par[P_HFRONT])
    bt = beta_np(code, slow_k_np(code, du, uc, geo, par), geo[3], par)
    j = np.arange(G - 1, G + n)          # faces j+1/2
    hl, hr, ul, ur = hE[j], hW[j + 1], uE[j], uW[j + 1]
    bl, br = bt[j], bt[j + 1]
    a = np.maximum(np.abs(ul) + np.sqrt(bl * hl), np.abs(ur) + np.sqrt(br * hr))
    sel = (j >= slo - 1) & (j <= shi)
    amax = max(float(a[sel].max()) if sel.any() else 0.0, par[P_AFLOOR])
    if dt < 0.0:
        dt = par[P_CFL] * dx / amax
    ql, qr = hl * ul, hr * ur
    dryl = (hl <= hd) & (h[j] <= hd)
    dryr = (hr <= hd) & (h[j + 1] <= hd)
    hp = np.concatenate((held[:1], held, held[-1:]))      # held[k-1], held[k+1] for every k
    nb = hp[:-2] | hp[2:]
    hrs = par[P_HREST]
    # (a held side that has flowed is not rigid at a face to a wet neighbour that has flowed and moves into
    # it: a stopping shock's layer, F33;
    # it, or that moves away from it where the central flux carries volume out of the held side, after it)
    fc = 0.5 * (ql + qr) - 0.5 * a * (hr - hl)
    rigl = held[j] & ~dryl & nb[j] & ~(((q[j + 1] < 0.0) | ((q[j + 1] > 0.0) & (fc > 0.0))) & (h[j + 1] > hrs)
                                       & flowed[j + 1] & flowed[j])
    rigr = held[j + 1] & ~dryr & nb[j + 1] & ~(((q[j] > 0.0) | ((q[j] < 0.0) & (fc < 0.0))) & (h[j] > hrs)
                                               & flowed[j] & flowed[j + 1])
    zero = (frozen[j] | frozen[j + 1] | (rigl & (rigr | dryr | ((q[j + 1] == 0.0) & (h[j + 1] > hrs))))
            | (rigr & (dryl | ((q[j] == 0.0) & (h[j] > hrs)))))
    onlyr = ~zero & rigr
    onlyl = ~zero & ~rigr & rigl
    # the diffused jump: at the shock layer's face into a held cell, where the central flux runs out of it against
    # the neighbour's motion and h_R - h_L and D differ in sign, only its excess over static friction (_excess_jump)
    r0 = resist_np(code, np.zeros(N), h, geo[1], geo[4], geo[0], par, rear, front)
    gate = (((held[j] & (q[j + 1] < 0.0) & (fc > 0.0)) | (held[j + 1] & (q[j] > 0.0) & (fc < 0.0)))
            & (h[j] > hrs) & (h[j + 1] > hrs) & (bl + br > 0.0) & (j >= G) & (j + 1 <= G + n - 1))
    bf = np.where(gate, 0.5 * (bl + br), 1.0)
    dd = h[j + 1] - h[j] - dx * 0.5 * (geo[2, j] + geo[2, j + 1]) / bf
    tt = dx * 0.5 * (r0[j] + r0[j + 1]) / bf
    xs = np.clip(np.where(dd > tt, dd - tt, np.where(dd < -tt, dd + tt, 0.0)), -h[j], h[j + 1])
    gate &= (hr - hl) * dd < 0.0
    dh = np.where(gate, xs, hr - hl)
    fh = np.where(zero, 0.0, 0.5 * (ql + qr) - 0.5 * a * dh)
    fh = np.where(onlyr, np.maximum(ql, 0.0), fh)
    fh = np.where(onlyl, np.minimum(qr, 0.0), fh)
    fq = 0.5 * (ql * ul + 0.5 * bl * hl * hl + qr * ur + 0.5 * br * hr * hr) - 0.5 * a * (qr - ql)
    fq = np.where(zero, 0.25 * (bl * hl * hl + br * hr * hr), fq)
    # a moving side that moves away from a rigid face: the face pressure at most its own (F19)
    hpl = np.where((ql <= 0.0) & (h[j] < hl), h[j], hl)
    hpr = np.where((qr >= 0.0) & (h[j + 1] < hr), h[j + 1], hr)
    fq = np.where(onlyr, fh * ul + 0.5 * bl * hpl * hpl, fq)
    fq = np.where(onlyl, fh * ur + 0.5 * br * hpr * hpr, fq)
    i = np.arange(G, G + n)
    k = i - (G - 1)  # index of face i+1/2 in j
    # outflow bounded by the content (the sub-cell wedges of margin cells)
    lam = dt / dx
    o = lam * (np.maximum(fh[k], 0.0) + np.maximum(-fh[k - 1], 0.0))
    with np.errstate(divide="ignore", invalid="ignore"):
        thi = np.where(~frozen[i] & (o > h[i]), h[i] / np.where(o > 0.0, o, 1.0) * (1.0 - 1e-12), 1.0)
    thc = np.ones(N)
    thc[i] = thi
    thf = np.where(fh > 0.0, thc[j], np.where(fh < 0.0, thc[j + 1], 1.0))
    pf = 0.25 * (bl * hl * hl + br * hr * hr)
    fh = np.where(thf < 1.0, fh * thf, fh)
    fq = np.where(thf < 1.0, pf + thf * (fq - pf), fq)
    hn = h[i] - dt / dx * (fh[k] - fh[k - 1])
    hn = np.maximum(hn, 0.0)
    drive = -(fq[k] - fq[k - 1]) / dx + h[i] * geo[2, i]
    if bg == 1:
        drive = drive + 0.5 * h[i] * h[i] * (bt[i + 1] - bt[i - 1]) / (2.0 * dx)
    r = h[i] * resist_np(code, uc[i], h[i], geo[1, i], geo[4, i], geo[0, i], par, rear, front)
    qn = np.where(hn <= hd, 0.0, drag_np(code, _phys.coulomb_update_exact_array(q[i], drive, r, dt), hn, par, dt))
    hrs = par[P_HREST]
    moving_nb = ((q[i - 1] != 0.0) & (h[i - 1] > hrs)) | ((q[i + 1] != 0.0) & (h[i + 1] > hrs))
    hold = held[i] & (q[i] == 0.0) & (h[i] > hd) & ((np.abs(drive) <= r) | ~moving_nb)
    qn = np.where(hold, 0.0, qn)
    drive = np.where(hold, 0.0, drive)
    h1, q1 = h.copy(), q.copy()
    h1[i] = np.where(frozen[i], h[i], hn)
    q1[i] = np.where(frozen[i], q[i], qn)
    return h1, q1, dt, dt * fh[-1], drive, r, amax


def nt_half_np(code, h, q, frozen, use_frozen, jlo, jhi, off, dt, umax, geoA, geoB, par, rear, front, flowed=None,
               memory=None):
    """Twin of :func:`nt_half`; returns (hB, qB, flim, half_r, half_l) as full-size arrays (B cells jlo..jhi).
    ``flowed``: the base cells that have flowed (None: every cell). ``memory`` (nt_projection "memory"):
    off = 0, an array the staggered cells' memory slopes are written into (the kernel's ``w[3]``);
    off = -1, those slopes (None: zeros)."""
    lim = (code // 100000) % 10
    bg = code % 10
    dx = par[P_DX]
    hd = par[P_HDRY]
    lam = dt / dx
    N = h.size
    k0 = jlo + off - 1
    k1 = jhi + off + 2
    uc = vel_np(h, q, hd)
    k = np.arange(k0 - 1, k1 + 2)
    bt = np.zeros(N)
    du = (limit_np(uc[k] - uc[k - 1], uc[k + 1] - uc[k], lim) if par[P_KSLOPE] == 0.0
          else kslope_np(h, uc, par[P_HFRONT])[k])
    bt[k] = beta_np(code, du, geoA[3, k], par)
    k = np.arange(k0, k1 + 1)
    sh = np.zeros(N)
    sq = np.zeros(N)
    if flowed is None:
        fk = np.ones(N, dtype=bool)
    else:
        fk = np.asarray(flowed, dtype=bool).copy()
        if off != 0:
            fk[:-1] = fk[:-1] | fk[1:]   # a staggered cell has flowed with either base cell
    sl_h = np.where(fk, hslope_np(h, lim, par[P_HFRONT]), hslope_np(h, 4, par[P_HFRONT]))
    sl_all, hc_all, wd_all = nt_margin_np(h, lim, par[P_HFRONT], sl_h)
    shk, hck, wedge = sl_all[k], hc_all[k], wd_all[k]
    suk = np.where(wedge, 0.0, limit_np(uc[k] - uc[k - 1], uc[k + 1] - uc[k], lim))
    sh[k] = shk
    sq[k] = uc[k] * shk + h[k] * suk
    sfh = sq[k]
    sfq = uc[k] * uc[k] * shk + 2.0 * h[k] * uc[k] * suk + bt[k] * h[k] * shk
    src = -0.5 * h[k] * h[k] * (bt[k + 1] - bt[k - 1]) / (2.0 * dx) if bg == 0 else 0.0
    hpk = np.maximum(h[k] - 0.5 * lam * sfh, 0.0)
    drive = -sfq / dx + hpk * geoA[2, k] + src
    r = hpk * resist_np(code, uc[k], h[k], geoA[1, k], geoA[4, k], geoA[0, k], par, rear, front)
    qpk = np.where(hpk <= hd, 0.0, drag_np(code, _phys.coulomb_update_array(q[k], drive, r, 0.5 * dt), hpk,
                                           par, 0.5 * dt))
    qpk = np.where(wedge, np.where(hpk > hd, hck * vel_np(hpk, qpk, hd), 0.0), qpk)
    hpk = np.where(wedge, hck, hpk)
    if use_frozen:
        fz = frozen[k]
        hpk = np.where(fz, h[k], hpk)
        qpk = np.where(fz, q[k], qpk)
    up = np.clip(vel_np(hpk, qpk, hd), -umax, umax)
    qpk = hpk * up
    hp = np.zeros(N)
    qp = np.zeros(N)
    Fph = np.zeros(N)
    Fpq = np.zeros(N)
    hp[k], qp[k] = hpk, qpk
    Fph[k] = qpk
    Fpq[k] = qpk * up + 0.5 * bt[k] * hpk * hpk
    ph, pq = sh, sq
    if par[P_NTPROJ] != 0.0:
        if off == 0:
            if memory is not None:
                kk = np.arange(k0, k1)
                memory[kk] = 2.0 * (h[kk + 1] - h[kk]) - 0.5 * (sh[kk] + sh[kk + 1])
        else:
            ph, pq = nt_memory_np(code, h, uc, sh, sq, np.zeros(N) if memory is None else memory, k0, k1, umax,
                                  geoA, par)
    th = np.zeros(N)
    j = np.arange(jlo - 1, jhi + 2)
    a, b = j + off, j + off + 1
    c = 0.5 * (h[a] + h[b]) + 0.125 * (ph[a] - ph[b])
    o = lam * (np.maximum(Fph[b], 0.0) + np.maximum(-Fph[a], 0.0))
    with np.errstate(divide="ignore", invalid="ignore"):
        th[j] = np.where(o <= c, 1.0, c / np.where(o > 0, o, 1.0) * (1.0 - 1e-12))
    kk = np.arange(jlo + off, jhi + off + 2)
    flim = np.zeros(N)
    f = np.where(Fph[kk] > 0.0, th[kk - off - 1], th[kk - off])
    flim[kk] = Fph[kk] * f
    pk = 0.5 * bt[kk] * hp[kk] * hp[kk]
    Fpq[kk] = np.where(f < 1.0, pk + f * (Fpq[kk] - pk), Fpq[kk])
    half_r = np.zeros(N)
    half_l = np.zeros(N)
    half_r[kk] = 0.5 * h[kk] + 0.125 * ph[kk]
    half_l[kk] = 0.5 * h[kk] - 0.125 * ph[kk]
    j = np.arange(jlo, jhi + 1)
    a, b = j + off, j + off + 1
    h0 = 0.5 * (h[a] + h[b]) + 0.125 * (ph[a] - ph[b])
    hn = np.maximum(h0 - lam * (flim[b] - flim[a]), 0.0)
    qa = 0.5 * (q[a] + q[b]) + 0.125 * (pq[a] - pq[b])
    hbar = 0.5 * (h0 + hn)
    drive = -(Fpq[b] - Fpq[a]) / dx + hbar * geoB[2, j]
    if bg == 1:
        drive = drive + (bt[b] - bt[a]) / dx * 0.25 * (hp[a] * hp[a] + hp[b] * hp[b])
    hm = 0.5 * (hp[a] + hp[b])
    um = vel_np(hm, 0.5 * (qp[a] + qp[b]), hd)
    r = hbar * resist_np(code, um, hm, geoB[1, j], geoB[4, j], geoB[0, j], par, rear, front)
    qn = drag_np(code, _phys.coulomb_update_array(qa, drive, r, dt), hn, par, dt)
    stop = hn <= hd
    if use_frozen:
        stop = stop | (frozen[a] & frozen[b])
    qn = np.where(stop, 0.0, qn)
    hB = np.zeros(N)
    qB = np.zeros(N)
    hB[j], qB[j] = hn, qn
    return hB, qB, flim, half_r, half_l


def nt_memory_np(code, h, uc, sh, sq, mh, k0, k1, umax, geo, par):
    """Twin of the memory projection of :func:`nt_half` (second half step): returns the projection slopes (ph, pq) of the staggered cells k0..k1
    (and their mirror images), full-size arrays equal to ``sh``, ``sq`` elsewhere."""
    N = h.size
    hf = par[P_HFRONT]
    bf = par[P_EPS] * max(par[P_KACT], par[P_KPASS]) if (code // 10000) % 10 != 0 else 0.0
    a = np.abs(uc) + np.sqrt(bf * geo[3] * np.maximum(h, 0.0))
    au = np.abs(uc)
    k = np.arange(max(k0, G - 1), k1 + 1)
    kinked = ((k <= G) & (h[G - 1] < h[G])) | (h[k - 1] <= hf) | (h[k] <= hf) | (h[k + 1] <= hf)
    al = np.where(kinked, np.maximum(np.maximum(au[k - 1], au[k]), au[k + 1]),
                  np.maximum(np.maximum(a[k - 1], a[k]), a[k + 1]))
    amx = 0.5 * umax
    wt = np.minimum(al / amx, 1.0) if amx > 0.0 else np.ones(k.size)
    ph = sh.copy()
    pq = sq.copy()
    p = mh[k] + wt * (sh[k] - mh[k])
    p = np.clip(p, -4.0 * h[k], 4.0 * h[k])
    ph[k] = p
    pq[k] = sq[k] + uc[k] * (p - sh[k])
    km = np.arange(k0, min(k1 + 1, G - 1))
    ph[km] = -ph[2 * (G - 1) - km]
    pq[km] = pq[2 * (G - 1) - km]
    return ph, pq
