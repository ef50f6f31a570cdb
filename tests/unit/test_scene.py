"""Scenes: reading, conversion to dimensionless form, beds, releases, and a clear error per bad input."""

from __future__ import annotations

import copy
import math
import tomllib
from importlib import resources

import numpy as np
import pytest

import savage_hutter as sh


def _raw(name="pluss87"):
    text = resources.files("savage_hutter").joinpath("scenes", name + ".toml").read_text()
    return tomllib.loads(text)


def test_every_bundled_scene_loads_and_documents_its_source():
    names = sh.bundled_scenes()
    for n in ("pluss87", "pluss28", "fig7", "fig8", "cap_plane", "dambreak_plane", "rest_plane"):
        assert n in names
    for n in names:
        s = sh.load_scene(n)
        assert s.name == n
        text = resources.files("savage_hutter").joinpath("scenes", n + ".toml").read_text()
        assert text.lstrip().startswith("#"), f"{n}.toml has no comment saying where its numbers come from"


def test_pluss87_table_one():
    s = sh.load_scene("pluss87")
    assert s.eps == pytest.approx(0.5)
    assert s.scales.length == 0.30 and s.scales.height == 0.15
    assert math.degrees(s.material.delta) == pytest.approx(23)
    assert math.degrees(s.material.phi) == pytest.approx(29)
    assert s.release.shape == "cap" and s.release.rear == 0.0
    assert s.release.length == pytest.approx(1.0) and s.release.height == pytest.approx(1.0)
    # Fig. 4 chute in units of L: incline 1.70/0.30, arc R zeta0 / L, run-out 1.70/0.30
    inc, arc = 1.70 / 0.30, 0.245 * math.radians(50) / 0.30
    np.testing.assert_allclose(s.bed.s, [0, inc, inc + arc, inc + arc + 1.70 / 0.30])
    # a cap of L x H, 0.1 m wide, at 540 kg/m^3 weighs 1.62 kg (NOTES.md)
    assert s.release.volume * 0.30 * 0.15 * 0.10 * 540 == pytest.approx(1.62)


def test_pluss28_eps():
    assert sh.load_scene("pluss28").eps == pytest.approx(0.387, abs=5e-4)


def test_chute_bed_geometry():
    bed = sh.load_scene("pluss87").bed
    zeta0 = math.radians(50)
    inc, arc_end = bed.s[1], bed.s[2]
    assert bed.zeta(0.5 * inc) == pytest.approx(zeta0)
    assert bed.zeta(arc_end + 1) == 0.0
    assert bed.lam_kappa(0.5 * (inc + arc_end)) == pytest.approx(0.30 / 0.245)  # L/R on the arc
    assert bed.lam_kappa(0.5 * inc) == 0.0 and bed.lam_kappa(arc_end + 1.0) == 0.0
    # zeta is continuous through the transition
    for sb in bed.s[1:3]:
        assert bed.zeta(sb - 1e-9) == pytest.approx(bed.zeta(sb + 1e-9), abs=1e-8)
    # the drawing: the arc drops R (1 - cos zeta0) and runs R sin zeta0 horizontally
    X1, Z1 = bed.xy(inc)
    X2, Z2 = bed.xy(arc_end)
    R = 0.245 / 0.30
    assert X2 - X1 == pytest.approx(R * math.sin(zeta0), rel=1e-12)
    assert Z1 - Z2 == pytest.approx(R * (1 - math.cos(zeta0)), rel=1e-12)
    assert X1 == pytest.approx(inc * math.cos(zeta0)) and Z1 == pytest.approx(-inc * math.sin(zeta0))


def test_xy_matches_quadrature():
    for name in ("pluss87", "fig7"):
        bed = sh.load_scene(name).bed
        xi = np.linspace(0, bed.end, 20001)
        X, Z = bed.xy(xi)
        z = bed.zeta(xi)
        Xq = np.concatenate([[0], np.cumsum(0.5 * (np.cos(z[1:]) + np.cos(z[:-1])) * np.diff(xi))])
        Zq = -np.concatenate([[0], np.cumsum(0.5 * (np.sin(z[1:]) + np.sin(z[:-1])) * np.diff(xi))])
        np.testing.assert_allclose(X, Xq, atol=1e-6)
        np.testing.assert_allclose(Z, Zq, atol=1e-6)


def test_xy_beyond_the_ends_is_the_straight_continuation():
    """Beyond its ends the bed continues straight at its end angles (as zeta does): a mass that runs off an arc
    bed that ends on a ramp (Fig. 7's, and the fuzz's arcs) is weighed on that line. Session 12: beyond the lower
    end xy stretched the last segment's ramp of zeta over the extra length instead, and the Lagrangian energy of
    a pile that ran past the end of an arc rose by 1.4e-2 of the released at every resolution."""
    for name in ("pluss87", "fig7"):
        bed = sh.load_scene(name).bed
        for end, sign in ((bed.end, 1.0), (bed.start, -1.0)):
            Xe, Ze = bed.xy(end)
            ze = float(bed.zeta(end))
            d = sign * np.array([1e-9, 0.1, 0.9, 3.0])
            X, Z = bed.xy(end + d)
            np.testing.assert_allclose(X, Xe + np.cos(ze) * d, rtol=0, atol=1e-12)
            np.testing.assert_allclose(Z, Ze - np.sin(ze) * d, rtol=0, atol=1e-12)
            assert bed.xy(float(end + d[1])) == pytest.approx((X[1], Z[1]), abs=1e-12)
    assert sh.load_scene("fig7").bed.zeta(sh.load_scene("fig7").bed.end) < 0  # a ramp at the end: the case that broke


def test_arc_bed_fig7():
    bed = sh.load_scene("fig7").bed
    zeta0 = math.radians(40)
    for xi in (0.0, 2.5, 7.0, 11.0):
        assert bed.zeta(xi) == pytest.approx(zeta0 * (1 - 0.1 * xi))
        assert bed.lam_kappa(xi) == pytest.approx(0.1 * zeta0)
    assert bed.zeta(11.0) < 0  # rises beyond xi = 10


def test_profile_bed_and_release():
    d = {"units": "dimensionless", "scales": {"eps": 0.2},
         "bed": {"type": "profile", "s": [0, 4, 8, 12], "zeta_deg": [40, 20, -10, -10]},
         "material": {"bed_friction_deg": 20, "internal_friction_deg": 30},
         "release": {"shape": "profile", "s": [1, 1.5, 2], "h": [0, 1, 0]}}
    s = sh.scene_from_dict(d)
    assert s.bed.zeta(2.0) == pytest.approx(math.radians(30))
    assert s.bed.lam_kappa(6.0) == pytest.approx(math.radians(30) / 4)
    assert s.bed.lam_kappa(10.0) == 0.0 and s.bed.has_curvature
    assert s.release.volume == pytest.approx(0.5)
    assert s.release.rear == 1.0 and s.release.front == 2.0
    edges = np.linspace(1, 2, 11)
    assert s.release.cell_masses(edges).sum() == pytest.approx(0.5, rel=1e-14)


@pytest.mark.parametrize("shape", ["cap", "box"])
def test_release_cell_masses_are_exact(shape):
    s = sh.load_scene("cap_plane").with_changes({"release": {"shape": shape}})
    from scipy.integrate import quad

    edges = np.linspace(s.release.rear, s.release.front, 7)
    exact = [quad(lambda x: float(s.release.thickness(x)), a, b, epsabs=1e-13)[0] for a, b in zip(edges, edges[1:])]
    np.testing.assert_allclose(s.release.cell_masses(edges), exact, rtol=1e-10)
    assert s.release.cell_masses(edges).sum() == pytest.approx(s.release.volume, rel=1e-14)


def test_si_conversion_and_t_end():
    d = _raw()
    d["run"] = {"t_end": 1.4}
    d["release"]["velocity"] = 1.0
    s = sh.scene_from_dict(d)
    assert s.run.t_end == pytest.approx(1.4 / math.sqrt(0.30 / 9.81))
    assert s.release.velocity == pytest.approx(1.0 / math.sqrt(9.81 * 0.30))
    assert s.scales.t_to_s(s.run.t_end) == pytest.approx(1.4)
    assert s.scales.xi_to_m(2.0) == pytest.approx(0.60)


def test_scene_built_in_python():
    s = sh.scene_from_dict({"units": "dimensionless", "scales": {"eps": 0.1},
                            "bed": {"type": "plane", "slope_deg": 30, "length": 10},
                            "material": {"bed_friction_deg": 20, "internal_friction_deg": 30},
                            "release": {"shape": "box", "rear": 1.0}})
    assert s.release.length == 1.0 and s.release.height == 1.0 and s.bed.end == 10.0
    assert not s.bed.has_curvature
    v = s.with_changes({"material": {"bed_friction_deg": 25}}, name="steeper")
    assert math.degrees(v.material.delta) == pytest.approx(25) and v.name == "steeper"
    assert math.degrees(s.material.delta) == pytest.approx(20)  # the original is unchanged


# ------------------------------------------------------------------ bad input: one test per kind
def _bad(mutate, key, reason):
    d = _raw()
    mutate(d)
    with pytest.raises(sh.SceneError) as info:
        sh.scene_from_dict(d, source="bad.toml")
    msg = str(info.value)
    assert msg.startswith("bad.toml: "), msg
    assert info.value.key == key, msg
    assert key in msg and reason in msg, msg
    assert isinstance(info.value, ValueError)


def test_unknown_key():
    _bad(lambda d: d["material"].update(bed_fricton_deg=20), "material.bed_fricton_deg", "unknown key")


def test_unknown_top_level_table():
    _bad(lambda d: d.update(extra={"a": 1}), "extra", "unknown key")


def test_missing_key():
    _bad(lambda d: d["material"].pop("internal_friction_deg"), "material.internal_friction_deg", "missing")


def test_missing_table():
    _bad(lambda d: d.pop("bed"), "bed", "missing")


def test_wrong_type():
    _bad(lambda d: d["bed"].update(radius="0.245"), "bed.radius", "must be a number")


def test_bool_is_not_a_number():
    _bad(lambda d: d["scales"].update(length=True), "scales.length", "must be a number")


def test_nan():
    _bad(lambda d: d["material"].update(bed_friction_deg=float("nan")), "material.bed_friction_deg", "finite")


def test_out_of_range_angle():
    _bad(lambda d: d["bed"].update(slope_deg=95), "bed.slope_deg", "must be <")


def test_delta_above_phi():
    _bad(lambda d: d["material"].update(bed_friction_deg=30), "material.bed_friction_deg", "exceeds")


def test_negative_length():
    _bad(lambda d: d["bed"].update(inclined_length=-1.7), "bed.inclined_length", "must be positive")


def test_zero_length():
    _bad(lambda d: d["scales"].update(height=0), "scales.height", "must be positive")


def test_release_off_the_bed():
    _bad(lambda d: d["release"].update(rear=3.5), "release.length", "does not fit on the bed")


def test_profile_not_increasing():
    def m(d):
        d["bed"] = {"type": "profile", "s": [0, 2, 1.5, 4], "zeta_deg": [40, 30, 20, 0]}
    _bad(m, "bed.s", "must increase strictly")


def test_unknown_choice():
    _bad(lambda d: d["bed"].update(type="helix"), "bed.type", "must be one of")


def test_eps_in_si_scene():
    _bad(lambda d: d["scales"].update(eps=0.5), "scales.eps", "derived")


def test_variable_friction_true_without_angles():
    _bad(lambda d: d.update(effects={"variable_friction": True}), "effects.variable_friction", "angles")


def test_not_toml(tmp_path):
    p = tmp_path / "broken.toml"
    p.write_text("units = 'si\n[bed\n")
    with pytest.raises(sh.SceneError) as info:
        sh.load_scene(p)
    assert str(p) in str(info.value) and "not a valid TOML" in str(info.value)


def test_no_such_scene(tmp_path):
    with pytest.raises(sh.SceneError, match="no such file or bundled scene"):
        sh.load_scene("pluss99")
    with pytest.raises(sh.SceneError, match="no such file"):
        sh.load_scene(tmp_path / "absent.toml")


def test_file_roundtrip(tmp_path):
    text = resources.files("savage_hutter").joinpath("scenes", "pluss28.toml").read_text()
    p = tmp_path / "mine.toml"
    p.write_text(text.replace('name = "pluss28"\n', ""))
    s = sh.load_scene(p)
    assert s.name == "mine" and s.source == str(p)
    assert s.eps == pytest.approx(sh.load_scene("pluss28").eps)


def test_release_cell_masses_never_negative_where_a_profile_ends():
    """F16 (stress_findings.md): grid edges 1 ulp either side of a profile's end, where the cumulative
    volume is flat, gave a cell mass of -1.1e-16; the masses must be >= 0 and still sum to the volume."""
    d = {"name": "f16", "units": "dimensionless", "scales": {"eps": 0.01},
         "bed": {"type": "plane", "slope_deg": 5.0, "length": 6.0},
         "material": {"bed_friction_deg": 0.0, "internal_friction_deg": 15.0},
         "release": {"shape": "profile", "s": [0.0, 0.43632947121215004, 0.95992483666673, 1.39625430787888],
                     "h": [0.0, 1.0, 0.5, 0.0]}}
    rel = sh.scene_from_dict(d).release
    for cells in range(5, 60):
        edges = np.arange(3 * cells) * (rel.length / cells)
        m = rel.cell_masses(edges)
        assert m.min() >= 0.0, cells
        assert m.sum() == pytest.approx(rel.volume, rel=1e-14)
