"""The hard scenes of the stress suite (issue 7), each a function building a checked Scene.

Every scene is built through the core's one path (``sh.scene_from_dict`` or ``Scene.with_changes``), so
a hard scene is also a valid scene file. Numbers that are ours (not from a paper) are said to be so.
``HARD`` maps a name to its builder; ``constant_k`` gives the variant with isotropic pressure (K = 1),
where the mechanical energy is a Lyapunov functional (savage_hutter.energy).
"""

from __future__ import annotations

import math

import numpy as np

import savage_hutter as sh

__all__ = ["HARD", "constant_k", "chute", "static_margin", "build"]


def chute(*, slope=40.0, inclined=6.0, radius=2.0, runout=12.0, delta=25.0, phi=30.0, eps=0.5,
          rear=0.5, length=1.0, height=1.0, shape="cap", effects=None, name="chute") -> sh.Scene:
    """A dimensionless chute of Fig. 4's kind (incline, circular transition, horizontal run-out)."""
    d = {"name": name, "units": "dimensionless", "scales": {"eps": eps},
         "bed": {"type": "chute", "slope_deg": slope, "inclined_length": inclined, "radius": radius,
                 "runout_length": runout},
         "material": {"bed_friction_deg": delta, "internal_friction_deg": phi},
         "release": {"shape": shape, "rear": rear, "length": length, "height": height},
         "effects": dict(effects or {})}
    return sh.scene_from_dict(d, source=f"<stress:{name}>")


def chute60_delta15() -> sh.Scene:
    """The paper's chute (pluss87: Fig. 4, eps = 0.5, phi = 29) at 60 deg with delta = 15 deg: the mass
    arrives fast and a strong shock forms where it hits the horizontal run-out. The run-out is made
    4.5 m long (the chute's 1.70 m would let the mass run off its end) so the deposit forms on the bed."""
    return sh.load_scene("pluss87").with_changes(
        {"bed": {"slope_deg": 60, "runout_length": 4.5}, "material": {"bed_friction_deg": 15}},
        name="chute60_delta15")


def tai_curved_bed() -> sh.Scene:
    """A cap down a curved slope into a flat run-out, where it halts abruptly behind a shock that runs
    back up the flow (the third test of Tai, Noelle, Gray & Hutter 2002, JCP 175). Our numbers, in the
    spirit of theirs: 40 deg incline of 6 L, its inclination falling linearly to 0 over 3 L, a
    horizontal run-out of 9 L; delta = phi = 30 deg, so K = 2/cos^2 phi - 1 is constant; eps = 0.5."""
    d = {"name": "tai_curved_bed", "units": "dimensionless", "scales": {"eps": 0.5},
         "bed": {"type": "profile", "s": [0.0, 6.0, 9.0, 18.0], "zeta_deg": [40.0, 40.0, 0.0, 0.0]},
         "material": {"bed_friction_deg": 30.0, "internal_friction_deg": 30.0},
         "release": {"shape": "cap", "rear": 0.5, "length": 1.0, "height": 1.0}}
    return sh.scene_from_dict(d, source="<stress:tai_curved_bed>")


def box_on_chute() -> sh.Scene:
    """pluss87 with a box release: a thickness jump at both ends of the pile (a dam break on the chute)."""
    return sh.load_scene("pluss87").with_changes({"release": {"shape": "box"}}, name="box_on_chute")


def thick_pile() -> sh.Scene:
    """pluss87 with H = L (eps = 1): the earth-pressure term as large as the model allows."""
    return sh.load_scene("pluss87").with_changes({"scales": {"height": 0.30}}, name="thick_pile")


def thin_pile() -> sh.Scene:
    """pluss87 with H = L / 100 (eps = 0.01): almost no pressure gradient, a sliding block."""
    return sh.load_scene("pluss87").with_changes({"scales": {"height": 0.003}}, name="thin_pile")


def slow_start() -> sh.Scene:
    """pluss87's chute at 30 deg with delta = 29 deg (phi = 30): the net drive sin zeta - tan delta
    cos zeta = 0.020 is tiny, the pile creeps off and stops soon on the run-out."""
    return sh.load_scene("pluss87").with_changes(
        {"bed": {"slope_deg": 30}, "material": {"bed_friction_deg": 29, "internal_friction_deg": 30}},
        name="slow_start")


def no_motion() -> sh.Scene:
    """A cap on a 20 deg plane with delta = 25 deg (phi = 30) and eps = 0.005: static friction holds every
    point for K_act and K_pass alike (:func:`static_margin` > 0), so nothing may move at all. (With the
    bundled rest_plane's eps = 0.1 the front margin is *not* held: the pressure gradient at the cap's
    edge, eps K cos zeta 2 H / g0, exceeds the friction reserve there.)"""
    return sh.load_scene("rest_plane").with_changes({"scales": {"eps": 0.005}}, name="no_motion")


def counter_slope() -> sh.Scene:
    """A bed that falls and rises again: 35 deg for 5 L, the inclination turning linearly to -30 deg
    over 3 L, then a 30 deg counter-slope of 8 L. delta = 12 deg (phi = 30, eps = 0.1) is well below
    30 deg, so the mass runs up the counter-slope, reverses (sgn u changes), slides back and comes to
    rest in the hollow, where |zeta| <= delta (our numbers)."""
    d = {"name": "counter_slope", "units": "dimensionless", "scales": {"eps": 0.1},
         "bed": {"type": "profile", "s": [0.0, 5.0, 8.0, 16.0], "zeta_deg": [35.0, 35.0, -30.0, -30.0]},
         "material": {"bed_friction_deg": 12.0, "internal_friction_deg": 30.0},
         "release": {"shape": "cap", "rear": 1.0, "length": 1.0, "height": 1.0}}
    return sh.scene_from_dict(d, source="<stress:counter_slope>")


def variable_friction() -> sh.Scene:
    """Fig. 8's material and friction (Eq. 20: delta_F = 15, delta_R = 10, phi = 25 deg, eps = 0.1,
    K from delta = 12.5) on a 40 deg chute of 4 L with a radius of 2 L and a run-out of 14 L."""
    return chute(slope=40.0, inclined=4.0, radius=2.0, runout=14.0, delta=12.5, phi=25.0, eps=0.1, rear=0.5,
                 effects={"variable_friction": {"front_deg": 15.0, "rear_deg": 10.0}}, name="variable_friction")


def drag_thin_margins() -> sh.Scene:
    """pluss87 with the drag of Eq. (1) (c = 0.01, i.e. (c/eps) u^2/h = 0.02 u^2/h) and a released
    profile with long thin margins (1/20 of the peak over the outer fifths): the drag term is stiff where
    h -> 0."""
    L = 0.30
    return sh.load_scene("pluss87").with_changes(
        {"effects": {"drag": 0.01},
         "release": {"shape": "profile", "rear": None, "s": [0.0, 0.2 * L, 0.5 * L, 0.8 * L, L],
                     "h": [0.0, 0.0075, 0.15, 0.0075, 0.0]}},
        name="drag_thin_margins")


def paper_chute() -> sh.Scene:
    """pluss87 as bundled (for the very coarse and the fine meshes)."""
    return sh.load_scene("pluss87")


HARD = {
    "chute60_delta15": chute60_delta15,
    "tai_curved_bed": tai_curved_bed,
    "box_on_chute": box_on_chute,
    "thick_pile": thick_pile,
    "thin_pile": thin_pile,
    "slow_start": slow_start,
    "no_motion": no_motion,
    "counter_slope": counter_slope,
    "variable_friction": variable_friction,
    "drag_thin_margins": drag_thin_margins,
    "paper_chute": paper_chute,
}


def build(name: str) -> sh.Scene:
    """The hard scene called ``name`` (``name + "+isotropic"`` for its constant-K variant)."""
    if name.endswith("+isotropic"):
        return constant_k(HARD[name[: -len("+isotropic")]]())
    return HARD[name]()


def constant_k(scene: sh.Scene) -> sh.Scene:
    """The scene with isotropic longitudinal pressure (K = 1): the energy functional can only fall."""
    return scene.with_changes({"effects": {"earth_pressure": "isotropic"}}, name=scene.name + "+isotropic")


def static_margin(scene: sh.Scene, n: int = 20001, pressure: tuple[float, ...] = (1.0,)) -> float:
    """Smallest margin of static friction over the released pile, for both K_act and K_pass:
    ``min(tan delta cos zeta - |sin zeta - eps K cos zeta h0_xi|)``; positive means every point is held
    at rest (NOTES.md, "Where u = 0 the Coulomb term is set-valued"). K is the scene's: K_act and K_pass
    of the material, 1 with isotropic pressure, 0 with earth pressure off (session 6: the material's K
    were taken whatever the effects said, so a pressureless cap whose rear lies on a slope steeper than
    delta counted as held, and the fuzz asserted that it did not move).

    ``pressure`` scales the earth-pressure gradient; the margin is the smallest over the scales given.
    ``pressure=(0.0, 1.0)`` asks whether the pile is held whatever fraction of its pressure gradient a mesh
    sees: the drive is convex in the scale, so the two ends bound every scale between them (session 9: a
    cell that straddles a margin sees only part of the gradient there, so a pile that only its pressure
    holds need not be held on a coarse mesh; ``arc-near-threshold-cap`` in test_fuzz.py)."""
    rel, bed, mat = scene.release, scene.bed, scene.material
    xi = np.linspace(rel.rear, rel.front, n)[1:-1]
    hx = np.gradient(rel.thickness(xi), xi)
    z = bed.zeta(xi)
    ep = sh.find_effect(sh.build_effects(scene), sh.EarthPressure)
    ks = (ep.k_act, ep.k_pass) if ep is not None else (0.0,)
    worst = math.inf
    for K in {lam * k for k in ks for lam in pressure}:
        drive = np.abs(np.sin(z) - scene.eps * K * np.cos(z) * hx)
        worst = min(worst, float(np.min(math.tan(mat.delta) * np.cos(z) - drive)))
    return worst
