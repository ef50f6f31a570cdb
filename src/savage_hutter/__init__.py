"""The shared core of the Savage-Hutter avalanche package (Hutter, Savage & Nohguchi 1989, HSN89).

What the problem *is*: scenes (bed, material, release, effects, scales), the pointwise laws of
Eqs. (1), (3), (5) and (20), the effects a scene calls for, exact solutions, the similarity solutions of
Eqs. (14)-(19), and the :class:`Result` type both solvers return. No time stepping, no plotting.
"""

from __future__ import annotations

from .beds import Bed, arc_bed, chute_bed, plane_bed, profile_bed
from .effects import (CoulombFriction, Drag, EarthPressure, Gravity, VariableFriction, build_effects,
                      find_effect)
from .errors import SceneError, SolverError
from .exact import DamBreak, ParabolicCap
from .physics import (basal_resistance, coulomb_update, coulomb_update_array, drag_resistance,
                      earth_pressure, select_k, variable_mu)
from .result import Result
from . import diagnostics, energy, similarity  # noqa: E402  (health of a result; mechanical energy; Eqs. 14-19)
from .scene import (EffectsConfig, Material, Release, Run, Scales, Scene, bundled_scenes, load_scene,
                    scene_from_dict)

__version__ = "0.1.0"

__all__ = [
    "Bed", "arc_bed", "chute_bed", "plane_bed", "profile_bed",
    "CoulombFriction", "Drag", "EarthPressure", "Gravity", "VariableFriction", "build_effects", "find_effect",
    "SceneError", "SolverError",
    "DamBreak", "ParabolicCap",
    "basal_resistance", "coulomb_update", "coulomb_update_array", "drag_resistance", "earth_pressure",
    "select_k", "variable_mu",
    "Result",
    "EffectsConfig", "Material", "Release", "Run", "Scales", "Scene", "bundled_scenes", "load_scene",
    "scene_from_dict",
    "diagnostics",
    "energy",
    "similarity",
]
