"""Scenes: a bed, a material, a released pile, the effects to simulate and the scales, read from TOML.

The file format is described in the README and in DESIGN.md. Everything is checked when the scene is
read; what is stored is dimensionless (the paper's scaling, NOTES.md): lengths along the bed in units of
L, thickness in units of H, time in sqrt(L/g), velocity in sqrt(g L), angles in radians.
"""

from __future__ import annotations

import copy
import math
import tomllib
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from .beds import Bed, arc_bed, chute_bed, plane_bed, profile_bed
from .errors import SceneError
from .physics import earth_pressure

__all__ = [
    "Scales",
    "Material",
    "Release",
    "EffectsConfig",
    "Run",
    "Scene",
    "load_scene",
    "scene_from_dict",
    "bundled_scenes",
]


# ---------------------------------------------------------------------------------------------------
# dataclasses
@dataclass(frozen=True)
class Scales:
    """The scaling of NOTES.md. ``length`` L and ``height`` H in metres (None in a dimensionless scene)."""

    units: str
    eps: float
    length: float | None = None
    height: float | None = None
    g: float = 9.81

    @property
    def has_si(self) -> bool:
        """True when SI conversions are available (an SI scene)."""
        return self.length is not None

    def _need_si(self) -> None:
        if not self.has_si:
            raise ValueError("this scene is dimensionless: it has no SI scales")

    def xi_to_m(self, xi):
        """Distance along the bed: dimensionless -> metres."""
        self._need_si()
        return np.asarray(xi) * self.length

    def h_to_m(self, h):
        """Thickness: dimensionless -> metres."""
        self._need_si()
        return np.asarray(h) * self.height

    @property
    def time_scale(self) -> float:
        """sqrt(L/g) in seconds."""
        self._need_si()
        return math.sqrt(self.length / self.g)

    @property
    def velocity_scale(self) -> float:
        """sqrt(g L) in m/s."""
        self._need_si()
        return math.sqrt(self.g * self.length)

    def t_to_s(self, t):
        """Time: dimensionless -> seconds."""
        return np.asarray(t) * self.time_scale

    def u_to_m_per_s(self, u):
        """Velocity: dimensionless -> m/s."""
        return np.asarray(u) * self.velocity_scale


@dataclass(frozen=True)
class Material:
    """A granular material: bed friction angle delta and internal friction angle phi (radians)."""

    delta: float
    phi: float
    density: float | None = None  # bulk density, kg/m^3 (for reports only)

    @property
    def k_act(self) -> float:
        """Active earth-pressure coefficient, Eq. (5)."""
        return earth_pressure(self.phi, self.delta)[0]

    @property
    def k_pass(self) -> float:
        """Passive earth-pressure coefficient, Eq. (5)."""
        return earth_pressure(self.phi, self.delta)[1]

    @property
    def tan_delta(self) -> float:
        return math.tan(self.delta)


@dataclass(frozen=True, eq=False)
class Release:
    """The released pile (dimensionless): a parabolic ``cap``, a ``box``, or a tabulated ``profile``.

    For ``cap`` and ``box``: ``rear`` edge, ``length`` along the bed and ``height``. For ``profile``:
    thickness ``h_nodes`` at positions ``s_nodes``, linear between. ``velocity`` is the initial uniform
    velocity.
    """

    shape: str
    rear: float
    length: float
    height: float
    velocity: float = 0.0
    s_nodes: np.ndarray | None = None
    h_nodes: np.ndarray | None = None

    @property
    def front(self) -> float:
        return self.rear + self.length

    @property
    def centre(self) -> float:
        return self.rear + 0.5 * self.length

    def thickness(self, xi):
        """Initial thickness h0(xi) (0 outside the pile)."""
        x = np.asarray(xi, dtype=float)
        if self.shape == "cap":
            g0 = 0.5 * self.length
            eta = (x - self.centre) / g0
            return np.where(np.abs(eta) < 1.0, self.height * (1.0 - eta * eta), 0.0)
        if self.shape == "box":
            return np.where((x >= self.rear) & (x <= self.front), self.height, 0.0)
        inside = (x >= self.s_nodes[0]) & (x <= self.s_nodes[-1])
        return np.where(inside, np.interp(x, self.s_nodes, self.h_nodes), 0.0)

    @property
    def volume(self) -> float:
        """Dimensionless volume per unit width (units of L H): 2/3 L H for a cap, L H for a box."""
        if self.shape == "cap":
            return 2.0 / 3.0 * self.length * self.height
        if self.shape == "box":
            return self.length * self.height
        return float(np.trapezoid(self.h_nodes, self.s_nodes))

    def cell_masses(self, edges) -> np.ndarray:
        """Exact volume of the release between consecutive (increasing) ``edges`` (for cell averages).

        Never negative: where the release ends with h -> 0 its cumulative volume is flat, and two
        round-off evaluations at edges 1 ulp apart can decrease by 1e-16 (stress_findings.md F16); the
        cumulative volume is made monotone before the differences, so the masses still sum to the
        cumulative volume at the last edge exactly.
        """
        e = np.asarray(edges, dtype=float)
        return np.diff(np.maximum.accumulate(self.cumulative(e)))

    def cumulative(self, xi):
        """Volume of the release behind ``xi`` (exact for every shape)."""
        x = np.asarray(xi, dtype=float)
        if self.shape == "cap":
            g0 = 0.5 * self.length
            eta = np.clip((x - self.centre) / g0, -1.0, 1.0)
            return self.height * g0 * (eta - eta ** 3 / 3.0 + 2.0 / 3.0)
        if self.shape == "box":
            return self.height * (np.clip(x, self.rear, self.front) - self.rear)
        s, h = self.s_nodes, self.h_nodes
        cum = np.concatenate([[0.0], np.cumsum(0.5 * (h[1:] + h[:-1]) * np.diff(s))])
        xc = np.clip(x, s[0], s[-1])
        k = np.clip(np.searchsorted(s, xc, side="right") - 1, 0, s.size - 2)
        d = xc - s[k]
        slope = (h[k + 1] - h[k]) / (s[k + 1] - s[k])
        return cum[k] + h[k] * d + 0.5 * slope * d * d


@dataclass(frozen=True)
class EffectsConfig:
    """What the scene asks to simulate (see :func:`savage_hutter.build_effects` for what is used)."""

    curvature: bool = True
    earth_pressure: str = "active-passive"
    drag: float = 0.0
    variable_friction: tuple[float, float] | None = None  # (delta_F, delta_R) in radians


@dataclass(frozen=True)
class Run:
    """Run settings: ``t_end`` dimensionless, or None to run until the mass is at rest."""

    t_end: float | None = None


@dataclass(frozen=True, eq=False)
class Scene:
    """A complete scene (dimensionless). Build with :func:`load_scene` or :func:`scene_from_dict`."""

    name: str
    description: str
    scales: Scales
    bed: Bed
    material: Material
    release: Release
    effects: EffectsConfig = field(default_factory=EffectsConfig)
    run: Run = field(default_factory=Run)
    source: str = "<python>"
    raw: dict = field(default_factory=dict, repr=False)

    @property
    def eps(self) -> float:
        """Aspect ratio eps = H / L."""
        return self.scales.eps

    @property
    def units(self) -> str:
        return self.scales.units

    def with_changes(self, changes: dict, name: str | None = None) -> "Scene":
        """A new scene: ``changes`` (nested tables, as in the file) merged into this scene's file data
        and checked again. ``{"material": {"bed_friction_deg": 20}}`` changes delta; a value ``None``
        removes a key."""
        data = copy.deepcopy(self.raw)
        _merge(data, changes)
        if name is not None:
            data["name"] = name
        return scene_from_dict(data, source=self.source)


def _merge(dst: dict, src: dict) -> None:
    for k, v in src.items():
        if v is None:
            dst.pop(k, None)
        elif isinstance(v, dict) and isinstance(dst.get(k), dict):
            _merge(dst[k], v)
        else:
            dst[k] = copy.deepcopy(v)


# ---------------------------------------------------------------------------------------------------
# reading and checking
_SCENE_DIR = "scenes"


def bundled_scenes() -> list[str]:
    """Names of the scenes shipped with the package."""
    d = resources.files("savage_hutter").joinpath(_SCENE_DIR)
    return sorted(p.name[:-5] for p in d.iterdir() if p.name.endswith(".toml"))


def load_scene(name_or_path: str | Path) -> Scene:
    """Read a scene: a bundled name (``"pluss87"``) or a path to a TOML file.

    Raises
    ------
    SceneError
        Naming the file, the key and the reason, for any input that cannot be used.
    """
    text: str
    p = Path(name_or_path)
    if p.suffix == ".toml" or p.exists() or "/" in str(name_or_path):
        source = str(p)
        try:
            text = p.read_text(encoding="utf-8")
        except FileNotFoundError:
            raise SceneError(source, "", "no such file") from None
        except (OSError, UnicodeDecodeError) as exc:
            raise SceneError(source, "", f"cannot be read ({exc})") from None
    else:
        name = str(name_or_path)
        res = resources.files("savage_hutter").joinpath(_SCENE_DIR, name + ".toml")
        if not res.is_file():
            raise SceneError(name, "", "no such file or bundled scene (bundled: "
                             + ", ".join(bundled_scenes()) + ")")
        source = f"{name}.toml (bundled)"
        text = res.read_text(encoding="utf-8")
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise SceneError(source, "", f"not a valid TOML file ({exc})") from None
    if "name" not in data and p.suffix == ".toml":
        data["name"] = p.stem
    return scene_from_dict(data, source=source)


class _Table:
    """Checked access to one TOML table: every key read is ticked off, leftovers are unknown keys."""

    def __init__(self, source: str, prefix: str, data: Any) -> None:
        self.source = source
        self.prefix = prefix
        if not isinstance(data, dict):
            raise SceneError(source, prefix, f"must be a table, got {type(data).__name__}")
        self.data = data
        self.seen: set[str] = set()

    def key(self, k: str) -> str:
        return f"{self.prefix}.{k}" if self.prefix else k

    def error(self, k: str, reason: str) -> SceneError:
        return SceneError(self.source, self.key(k), reason)

    def has(self, k: str) -> bool:
        return k in self.data

    def raw(self, k: str, default=..., required: bool = False):
        self.seen.add(k)
        if k not in self.data:
            if required or default is ...:
                raise self.error(k, "missing (required)")
            return default
        return self.data[k]

    def number(self, k, default=..., *, lo=None, hi=None, lo_open=False, hi_open=False, required=False):
        v = self.raw(k, default, required)
        if v is None:
            return None
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise self.error(k, f"must be a number, got {type(v).__name__} {v!r}")
        v = float(v)
        if not math.isfinite(v):
            raise self.error(k, f"must be finite, got {v!r}")
        if lo is not None and (v < lo or (lo_open and v == lo)):
            raise self.error(k, f"must be {'>' if lo_open else '>='} {lo:g}, got {v:g}")
        if hi is not None and (v > hi or (hi_open and v == hi)):
            raise self.error(k, f"must be {'<' if hi_open else '<='} {hi:g}, got {v:g}")
        return v

    def positive(self, k, default=..., required=False):
        v = self.raw(k, default, required)
        if v is None:
            return None
        self.seen.discard(k)
        v = self.number(k, v)
        if v <= 0.0:
            raise self.error(k, f"must be positive, got {v:g}")
        return v

    def string(self, k, default=..., choices=None, required=False):
        v = self.raw(k, default, required)
        if not isinstance(v, str):
            raise self.error(k, f"must be a string, got {type(v).__name__} {v!r}")
        if choices is not None and v not in choices:
            raise self.error(k, f"must be one of {', '.join(repr(c) for c in choices)}, got {v!r}")
        return v

    def boolean(self, k, default=...):
        v = self.raw(k, default)
        if not isinstance(v, bool):
            raise self.error(k, f"must be true or false, got {type(v).__name__} {v!r}")
        return v

    def array(self, k, *, min_len=2):
        v = self.raw(k, required=True)
        if not isinstance(v, list):
            raise self.error(k, f"must be an array of numbers, got {type(v).__name__}")
        if len(v) < min_len:
            raise self.error(k, f"needs at least {min_len} values, got {len(v)}")
        for i, x in enumerate(v):
            if isinstance(x, bool) or not isinstance(x, (int, float)):
                raise self.error(k, f"entry {i} must be a number, got {type(x).__name__} {x!r}")
            if not math.isfinite(float(x)):
                raise self.error(k, f"entry {i} must be finite, got {x!r}")
        return np.array(v, dtype=float)

    def angle(self, k, *, lo, hi, lo_open=False, hi_open=True, default=...):
        return math.radians(self.number(k, default, lo=lo, hi=hi, lo_open=lo_open, hi_open=hi_open))

    def table(self, k, required=False) -> "_Table":
        v = self.raw(k, {} if not required else ..., required)
        return _Table(self.source, self.key(k), v)

    def finish(self) -> None:
        unknown = [k for k in self.data if k not in self.seen]
        if unknown:
            known = ", ".join(sorted(self.seen))
            raise self.error(unknown[0], f"unknown key (known here: {known})")


def _increasing(t: _Table, k: str, arr: np.ndarray) -> None:
    bad = np.nonzero(np.diff(arr) <= 0)[0]
    if bad.size:
        i = int(bad[0])
        raise t.error(k, f"must increase strictly: entry {i + 1} ({arr[i + 1]:g}) <= entry {i} ({arr[i]:g})")


def scene_from_dict(data: dict, source: str = "<python>") -> Scene:
    """Check a scene given as nested dicts (the TOML file's tables) and build it.

    This is the one path from file data to a :class:`Scene`; :func:`load_scene` parses TOML and calls it.
    """
    raw = copy.deepcopy(data)
    top = _Table(source, "", data)
    name = top.string("name", "unnamed")
    description = top.string("description", "")
    units = top.string("units", choices=("si", "dimensionless"), required=True)

    # scales ---------------------------------------------------------------------------------------
    sc = top.table("scales", required=True)
    if units == "si":
        L = sc.positive("length", required=True)
        H = sc.positive("height", required=True)
        g = sc.positive("g", 9.81)
        if sc.has("eps"):
            sc.raw("eps")
            raise sc.error("eps", "is derived as height/length in an SI scene; give it only in a "
                                  "dimensionless one")
        scales = Scales("si", H / L, L, H, g)
    else:
        eps = sc.positive("eps", required=True)
        for k in ("length", "height", "g"):
            if sc.has(k):
                sc.raw(k)
                raise sc.error(k, "belongs to an SI scene; a dimensionless scene gives only eps")
        scales = Scales("dimensionless", eps)
    sc.finish()
    Ls = scales.length if units == "si" else 1.0  # divides lengths along the bed
    Hs = scales.height if units == "si" else 1.0  # divides thicknesses

    # bed ------------------------------------------------------------------------------------------
    bt = top.table("bed", required=True)
    btype = bt.string("type", choices=("plane", "chute", "arc", "profile"), required=True)
    width = bt.positive("width", None)
    params: dict = {}
    if btype == "plane":
        zeta0 = bt.angle("slope_deg", lo=-90, hi=90, lo_open=True)
        length = bt.positive("length", required=True)
        params = {"slope_deg": math.degrees(zeta0), "length": length}
        bed = plane_bed(zeta0, length / Ls, params)
    elif btype == "chute":
        zeta0 = bt.angle("slope_deg", lo=0, hi=90, lo_open=True)
        inc = bt.positive("inclined_length", required=True)
        rad = bt.positive("radius", required=True)
        run = bt.positive("runout_length", required=True)
        params = {"slope_deg": math.degrees(zeta0), "inclined_length": inc, "radius": rad, "runout_length": run}
        bed = chute_bed(zeta0, inc / Ls, rad / Ls, run / Ls, params)
    elif btype == "arc":
        zeta0 = bt.angle("slope_deg", lo=-90, hi=90, lo_open=True)
        a = bt.number("a", lo=0.0)
        length = bt.positive("length", required=True)
        end_angle = math.degrees(zeta0 * (1.0 - a * length / Ls))
        if not (-90.0 < end_angle < 90.0):
            raise bt.error("length", f"the arc turns to {end_angle:g} deg at its end, past vertical")
        params = {"slope_deg": math.degrees(zeta0), "a": a, "length": length}
        bed = arc_bed(zeta0, a * Ls, length / Ls, params)
    else:
        s = bt.array("s")
        zdeg = bt.array("zeta_deg")
        if s.size != zdeg.size:
            raise bt.error("zeta_deg", f"has {zdeg.size} values but s has {s.size}")
        if s[0] != 0.0:
            raise bt.error("s", f"must start at 0 (the top of the bed), got {s[0]:g}")
        _increasing(bt, "s", s)
        if np.any(np.abs(zdeg) >= 90.0):
            i = int(np.nonzero(np.abs(zdeg) >= 90.0)[0][0])
            raise bt.error("zeta_deg", f"entry {i} = {zdeg[i]:g} deg is out of range (-90, 90)")
        params = {"points": int(s.size), "length": float(s[-1])}
        bed = profile_bed(s / Ls, np.radians(zdeg), params)
    if width is not None:
        params["width"] = width
    bt.finish()

    # material -------------------------------------------------------------------------------------
    mt = top.table("material", required=True)
    delta = mt.angle("bed_friction_deg", lo=0, hi=90)
    phi = mt.angle("internal_friction_deg", lo=0, hi=90, lo_open=True)
    if delta > phi:
        raise mt.error("bed_friction_deg", f"delta = {math.degrees(delta):g} deg exceeds the internal "
                                           f"friction angle phi = {math.degrees(phi):g} deg (Eq. 5 needs delta <= phi)")
    density = mt.positive("density", None)
    mt.finish()
    material = Material(delta, phi, density)

    # release --------------------------------------------------------------------------------------
    rt = top.table("release", required=True)
    shape = rt.string("shape", choices=("cap", "box", "profile"), required=True)
    vel = rt.number("velocity", 0.0)
    vel = vel / math.sqrt(scales.g * scales.length) if units == "si" else vel
    if shape == "profile":
        rs = rt.array("s")
        rh = rt.array("h")
        if rs.size != rh.size:
            raise rt.error("h", f"has {rh.size} values but s has {rs.size}")
        _increasing(rt, "s", rs)
        if np.any(rh < 0):
            i = int(np.nonzero(rh < 0)[0][0])
            raise rt.error("h", f"entry {i} = {rh[i]:g} is negative")
        if not np.any(rh > 0):
            raise rt.error("h", "is zero everywhere: nothing is released")
        if rs[0] < 0:
            raise rt.error("s", f"starts at {rs[0]:g}, above the top of the bed")
        rs, rh = rs / Ls, rh / Hs
        release = Release("profile", float(rs[0]), float(rs[-1] - rs[0]), float(rh.max()), vel, rs, rh)
        rear_key, len_key = "s", "s"
    else:
        rear = rt.number("rear", 0.0, lo=0.0)
        length = rt.positive("length", scales.length if units == "si" else 1.0)
        height = rt.positive("height", scales.height if units == "si" else 1.0)
        release = Release(shape, rear / Ls, length / Ls, height / Hs, vel)
        rear_key, len_key = "rear", "length"
    rt.finish()
    if release.front > bed.end * (1 + 1e-12):
        raise rt.error(len_key, f"the release reaches {release.front * Ls:g} but the bed ends at "
                                f"{bed.end * Ls:g}: it does not fit on the bed")
    if release.rear < 0:
        raise rt.error(rear_key, "the release starts above the top of the bed")

    # effects --------------------------------------------------------------------------------------
    et = top.table("effects")
    curv = et.boolean("curvature", True)
    ep = et.string("earth_pressure", "active-passive", choices=("active-passive", "isotropic", "off"))
    drag = et.number("drag", 0.0, lo=0.0)
    vf_raw = et.raw("variable_friction", False)
    vf = None
    if isinstance(vf_raw, bool):
        if vf_raw:
            raise et.error("variable_friction", "true needs the angles: give { front_deg = ..., rear_deg = ... }")
    else:
        vt = _Table(source, et.key("variable_friction"), vf_raw)
        df = vt.angle("front_deg", lo=0, hi=90)
        dr = vt.angle("rear_deg", lo=0, hi=90)
        vt.finish()
        vf = (df, dr)
    et.finish()
    effects = EffectsConfig(curv, ep, drag, vf)

    # run ------------------------------------------------------------------------------------------
    rn = top.table("run")
    t_end = rn.positive("t_end", None)
    rn.finish()
    if t_end is not None and units == "si":
        t_end = t_end / math.sqrt(scales.length / scales.g)
    top.finish()

    return Scene(name, description, scales, bed, material, release, effects, Run(t_end), source, raw)
