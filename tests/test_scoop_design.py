"""ScoopDesign, catalogs, and STL export."""

from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pytest
import trimesh

from scoop_gym.design import (
    ABS_DENSITY,
    CATALOGS,
    DESIGN_BOUNDS,
    DESIGN_FIELDS,
    ORIGINAL_SCOOP,
    SUPPORTED_HANDS,
    ScoopDesign,
    alignment_term,
    design_alignment,
    export_stl,
    load_catalog,
    resolve_scoop,
    resolve_scoop_list,
    save_catalog,
    scoop_mesh,
)

# SPEC §2 table: dx, dy, l, w in mm, gamma_s in deg.
TABLE = {
    ("ssg", "1A"): (50, 5, 65, 55, -6),
    ("ssg", "1B"): (55, -10, 110, 80, 15),
    ("ssg", "1C"): (70, -15, 110, 60, -25),
    ("ssg", "OS"): (50, 0, 101, 70, 0),
    ("softhand", "2A"): (35, 15, 45, 60, 0),
    ("softhand", "2B"): (40, 0, 60, 80, 15),
    ("softhand", "2C"): (35, -10, 75, 65, 15),
    ("softhand", "2D"): (50, -5, 65, 75, 25),
}
ALL_SCOOPS = [CATALOGS[h][n] for h, n in TABLE]


# ---------------------------------------------------------------------------------------------- catalog table
def test_catalog_matches_spec_table():
    assert SUPPORTED_HANDS == ("ssg", "softhand")
    assert {(h, n) for h in CATALOGS for n in CATALOGS[h]} == set(TABLE)
    assert ORIGINAL_SCOOP == {"ssg": "OS", "softhand": None}
    for (hand, name), (dx, dy, l, w, g) in TABLE.items():
        d = CATALOGS[hand][name]
        assert d.name == name
        np.testing.assert_allclose(
            d.to_vector(), [dx / 1e3, dy / 1e3, l / 1e3, w / 1e3, math.radians(g)], atol=1e-12
        )
        assert d.as_mm_deg() == {"dx": dx, "dy": dy, "length": l, "width": w, "gamma_s": g}
        assert d == ScoopDesign.from_mm_deg(dx, dy, l, w, g)


@pytest.mark.parametrize("design", ALL_SCOOPS, ids=lambda d: d.name)
def test_bounds_contain_every_catalog_scoop_with_margin(design):
    for f in DESIGN_FIELDS:
        lo, hi = DESIGN_BOUNDS[f]
        margin = 0.05 * (hi - lo)
        assert lo + margin < getattr(design, f) < hi - margin, f


# ---------------------------------------------------------------------------------------------- the dataclass
def test_mass_is_abs_plate():
    d = CATALOGS["ssg"]["1A"]
    assert d.thickness == pytest.approx(0.003)
    assert d.mass == pytest.approx(0.065 * 0.055 * 0.003 * ABS_DENSITY)
    assert 0.005 < d.mass < 0.05  # ~11 g for a 65 × 55 × 3 mm ABS plate


def test_frozen_name_excluded_from_equality_and_hash():
    a = ScoopDesign.from_mm_deg(50, 5, 65, 55, -6, name="x")
    b = ScoopDesign.from_mm_deg(50, 5, 65, 55, -6, name="y")
    assert a == b and hash(a) == hash(b)
    assert a == CATALOGS["ssg"]["1A"]
    assert a != dataclasses.replace(a, width=0.056)
    with pytest.raises(dataclasses.FrozenInstanceError):
        a.dx = 0.01  # type: ignore[misc]


def test_fields_are_plain_floats():
    d = ScoopDesign(np.float32(0.05), np.int64(0), 0.1, 0.07, np.float64(0.1))
    assert all(type(getattr(d, f)) is float for f in DESIGN_FIELDS)
    json.dumps(d.to_dict())


@pytest.mark.parametrize("design", ALL_SCOOPS, ids=lambda d: d.name)
def test_vector_unit_dict_round_trips(design):
    v = design.to_vector()
    assert v.shape == (5,) and v.dtype == np.float64
    assert ScoopDesign.from_vector(v) == design
    u = design.to_unit()
    assert np.all(np.abs(u) <= 1.0)
    back = ScoopDesign.from_unit(u)
    np.testing.assert_allclose(back.to_vector(), v, atol=1e-12)
    d = design.to_dict()
    assert list(d) == ["dx", "dy", "length", "width", "gamma_s"]
    assert ScoopDesign.from_dict(d) == design
    full = ScoopDesign.from_dict(design.to_dict(full=True))
    assert full == design and full.name == design.name and full.thickness == design.thickness


def test_unit_corners_hit_bounds():
    lo, hi = ScoopDesign.bounds()
    np.testing.assert_allclose(ScoopDesign.from_unit(-np.ones(5)).to_vector(), lo)
    np.testing.assert_allclose(ScoopDesign.from_unit(np.ones(5)).to_vector(), hi)
    mid = ScoopDesign.from_unit(np.zeros(5))
    np.testing.assert_allclose(mid.to_vector(), (lo + hi) / 2)
    assert mid.gamma_s == pytest.approx(0.0)


def test_from_unit_out_of_range():
    u = np.array([0.0, 0.0, 1.5, 0.0, 0.0])
    with pytest.raises(ValueError, match="length"):
        ScoopDesign.from_unit(u)
    assert ScoopDesign.from_unit(u, clip=True).length == pytest.approx(DESIGN_BOUNDS["length"][1])
    with pytest.raises(ValueError, match="gamma_s"):
        ScoopDesign.from_unit([0, 0, 0, 0, np.nan], clip=True)
    with pytest.raises(ValueError, match="5 entries"):
        ScoopDesign.from_unit([0, 0, 0])


@pytest.mark.parametrize(
    ("field", "value", "unit_hint"),
    [
        ("dx", -0.01, "mm"),
        ("dy", 0.05, "mm"),
        ("length", 0.2, "mm"),
        ("width", 0.01, "mm"),
        ("gamma_s", math.radians(60), "deg"),
        ("thickness", 0.05, "mm"),
    ],
)
def test_out_of_range_raises_naming_field_and_range(field, value, unit_hint):
    kwargs = CATALOGS["ssg"]["OS"].to_dict() | {field: value}
    with pytest.raises(ValueError) as exc:
        ScoopDesign(**kwargs)
    msg = str(exc.value)
    assert field in msg and "range" in msg and unit_hint in msg


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf, "5", None, True])
def test_non_finite_or_non_number_raises(bad):
    kwargs = CATALOGS["ssg"]["OS"].to_dict() | {"width": bad}
    with pytest.raises(ValueError, match="width"):
        ScoopDesign(**kwargs)


def test_mm_message_readable():
    with pytest.raises(ValueError, match=r"length = 0\.2 m \(200 mm\).*\[30, 140\] mm"):
        ScoopDesign.from_mm_deg(50, 0, 200, 70, 0)


def test_from_dict_rejects_missing_and_unknown_keys():
    d = CATALOGS["ssg"]["OS"].to_dict()
    with pytest.raises(ValueError, match="gamma_s"):
        ScoopDesign.from_dict({k: v for k, v in d.items() if k != "gamma_s"})
    with pytest.raises(ValueError, match="gamma"):
        ScoopDesign.from_dict(d | {"gamma": 0.1})
    assert ScoopDesign.from_dict(d | {"weight": 0.3}, strict=False) == CATALOGS["ssg"]["OS"]


def test_sample_within_bounds_and_seeded():
    a = [ScoopDesign.sample(np.random.default_rng(3)) for _ in range(2)]
    assert a[0] == a[1]
    rng = np.random.default_rng(0)
    lo, hi = ScoopDesign.bounds()
    vs = np.array([ScoopDesign.sample(rng).to_vector() for _ in range(200)])
    assert np.all(vs >= lo) and np.all(vs <= hi)
    assert np.all(vs.std(axis=0) > 0.2 * (hi - lo))  # spread over the box, not clustered
    with pytest.raises(TypeError):
        ScoopDesign.sample(0)  # type: ignore[arg-type]


# ---------------------------------------------------------------------------------------------- alignment
def test_design_alignment_half_turn_symmetry_and_range():
    assert design_alignment(0.0, 0.0, 0.0) == 0.0
    assert design_alignment(0.5, 0.1, 0.4) == pytest.approx(0.0, abs=1e-12)  # gamma_h = gamma_c + gamma_s
    assert design_alignment(math.pi, 0.0, 0.0) == pytest.approx(0.0, abs=1e-12)  # half turn: same plate
    assert design_alignment(0.0, 0.0, math.pi / 2) == pytest.approx(math.pi / 2)  # worst: perpendicular
    assert design_alignment(0.0, 0.2, 0.0) == pytest.approx(0.2)
    assert design_alignment(0.0, -0.2, 0.0) == pytest.approx(0.2)
    assert design_alignment(0.0, 0.0, 3.0) == pytest.approx(math.pi - 3.0)
    assert design_alignment(2 * math.pi + 0.1, 0.0, 0.0) == pytest.approx(0.1)
    g = np.random.default_rng(1).uniform(-10, 10, size=(3, 500))
    d = design_alignment(*g)
    assert d.shape == (500,) and np.all((d >= 0) & (d <= math.pi / 2 + 1e-12))
    assert alignment_term(0.0, 0.0, 0.0) == 1.0
    assert alignment_term(0.0, 0.0, math.pi / 2) == pytest.approx(1 / (1 + math.pi / 2))


# ---------------------------------------------------------------------------------------------- resolve_scoop
def test_resolve_scoop_variants():
    os_ = CATALOGS["ssg"]["OS"]
    assert resolve_scoop("ssg", "OS") is os_
    assert resolve_scoop("SSG", "os") is os_
    assert resolve_scoop("ssg", "original") is os_
    assert resolve_scoop("softhand", "2b") is CATALOGS["softhand"]["2B"]
    assert resolve_scoop("ssg", None) is None
    assert resolve_scoop("softhand", "None") is None
    d = ScoopDesign.from_mm_deg(40, 1, 80, 50, 10)
    assert resolve_scoop("softhand", d) is d
    assert resolve_scoop("ssg", d.to_dict()) == d
    assert resolve_scoop("ssg", d.to_vector()) == d
    assert resolve_scoop("ssg", list(d.to_vector())) == d


def test_resolve_scoop_errors():
    with pytest.raises(ValueError, match=r"1A, 1B, 1C, OS, none"):
        resolve_scoop("ssg", "9Z")
    with pytest.raises(ValueError, match="is a scoop of hand 'softhand'"):
        resolve_scoop("ssg", "2A")
    with pytest.raises(ValueError, match="ssg, softhand"):
        resolve_scoop("robotiq", "OS")
    with pytest.raises(ValueError, match="no original scoop"):
        resolve_scoop("softhand", "original")
    with pytest.raises(ValueError, match="length"):
        resolve_scoop("ssg", CATALOGS["ssg"]["OS"].to_dict() | {"length": 1.0})
    with pytest.raises(TypeError):
        resolve_scoop("ssg", 3.0)  # type: ignore[arg-type]


# ---------------------------------------------------------------------------------------------- catalog files
def test_catalog_json_round_trip(tmp_path):
    path = tmp_path / "sub" / "catalog.json"
    save_catalog(path, "ssg", CATALOGS["ssg"], meta={"source": "test"})
    assert [p.name for p in path.parent.iterdir()] == ["catalog.json"]  # no temporary file left behind
    hand, scoops = load_catalog(path)
    assert hand == "ssg"
    assert list(scoops) == list(CATALOGS["ssg"])
    for name, d in scoops.items():
        assert d == CATALOGS["ssg"][name] and d.name == name
    doc = json.loads(path.read_text())
    assert doc["meta"] == {"source": "test"}
    assert set(doc["scoops"][0]) >= {"name", "dx", "dy", "length", "width", "gamma_s"}
    # designs carrying names are accepted as a list too
    save_catalog(path, "softhand", list(CATALOGS["softhand"].values()))
    assert load_catalog(path) == ("softhand", CATALOGS["softhand"])


def test_load_catalog_errors(tmp_path):
    with pytest.raises(FileNotFoundError):
        load_catalog(tmp_path / "missing.json")
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    with pytest.raises(ValueError, match="JSON"):
        load_catalog(bad)
    entry = {"name": "C1", **CATALOGS["ssg"]["1A"].to_dict()}
    for doc, match in [
        ({"hand": "gripper", "scoops": [entry]}, "ssg, softhand"),
        ({"hand": "ssg", "scoops": [entry | {"width": 0.5}]}, r"scoops\[0\].*C1.*width"),
        ({"hand": "ssg", "scoops": [{k: v for k, v in entry.items() if k != "dy"}]}, "dy"),
        ({"hand": "ssg", "scoops": [entry, entry]}, "duplicate"),
        ({"hand": "ssg", "scoops": [entry | {"name": "none"}]}, "reserved"),
        ({"hand": "ssg"}, "scoops"),
    ]:
        bad.write_text(json.dumps(doc))
        with pytest.raises(ValueError, match=match):
            load_catalog(bad)


def test_resolve_scoop_list(tmp_path):
    c1 = ScoopDesign.from_mm_deg(45, 0, 90, 60, 5, name="C1")
    c2 = ScoopDesign.from_mm_deg(60, -5, 70, 50, -10, name="C2")
    path = tmp_path / "catalog.json"
    save_catalog(path, "ssg", [c1, c2])
    got = resolve_scoop_list("ssg", f"{path},os, none")
    assert got == [("C1", c1), ("C2", c2), ("OS", CATALOGS["ssg"]["OS"]), ("none", None)]
    assert resolve_scoop_list("softhand", "2A,2a,NONE") == [
        ("2A", CATALOGS["softhand"]["2A"]),
        ("none", None),
    ]
    assert resolve_scoop_list("ssg", ["1A", "1B"]) == [(n, CATALOGS["ssg"][n]) for n in ("1A", "1B")]
    with pytest.raises(ValueError, match="not 'softhand'"):
        resolve_scoop_list("softhand", str(path))
    with pytest.raises(FileNotFoundError):
        resolve_scoop_list("ssg", str(tmp_path / "nope.json"))
    with pytest.raises(ValueError, match="valid names"):
        resolve_scoop_list("ssg", "1A,XX")
    with pytest.raises(ValueError, match="no scoops"):
        resolve_scoop_list("ssg", " , ")
    clash = tmp_path / "clash.json"
    save_catalog(clash, "ssg", {"OS": c1})
    with pytest.raises(ValueError, match="two different"):
        resolve_scoop_list("ssg", f"OS,{clash}")


# ---------------------------------------------------------------------------------------------- STL
def _expected_volume_mm3(d: ScoopDesign, tab_h=12.0, tab_t=6.0, hole_d=3.2) -> float:
    """Untilted part: plate + tab block − two through holes (the holes run through the 6 mm tab)."""
    l, w, t = d.length * 1e3, d.width * 1e3, d.thickness * 1e3
    return l * w * t + tab_h * w * tab_t - 2 * math.pi * (hole_d / 2) ** 2 * tab_t


@pytest.mark.parametrize("design", ALL_SCOOPS, ids=lambda d: d.name)
def test_stl_is_single_watertight_solid(design):
    m = scoop_mesh(design)
    assert m.is_watertight and m.is_volume and m.body_count == 1
    ext = m.extents
    w, t, g = design.width * 1e3, design.thickness * 1e3, abs(design.gamma_s)
    # the tab spans the width; a slightly tilted plate's corners may stick out by t·sin γs
    assert ext[1] == pytest.approx(max(w, w * math.cos(g) + t * math.sin(g)), abs=1e-4)
    assert ext[2] == pytest.approx(design.length * 1e3 + 12.0, abs=1e-6)  # plate + tab along z_s
    assert m.bounds[0][0] == pytest.approx(0.0, abs=1e-9)  # flat mounting face at x = 0


def test_stl_volume_untilted():
    for d in (CATALOGS["ssg"]["OS"], CATALOGS["softhand"]["2A"]):
        m = scoop_mesh(d)
        assert m.volume == pytest.approx(_expected_volume_mm3(d), rel=0.02)
        assert m.extents[0] == pytest.approx(6.0)  # the plate sits inside the 6 mm tab depth


def test_stl_tilt_is_built_in():
    base = CATALOGS["softhand"]["2C"]  # gamma_s = 15 deg
    flat = dataclasses.replace(base, gamma_s=0.0)
    m_tilt, m_flat = scoop_mesh(base), scoop_mesh(flat)
    assert m_tilt.volume > m_flat.volume  # the wedge is filled
    assert m_tilt.extents[0] > m_flat.extents[0] + 5.0
    g = base.gamma_s
    for m, gam in ((m_tilt, g), (m_flat, 0.0)):
        # the large faces of the plate (below the tab) have normals ±(cos γs, sin γs, 0)
        sel = (m.triangles_center[:, 2] > 20.0) & (np.abs(m.face_normals[:, 2]) < 1e-6)
        areas, normals = m.area_faces[sel], m.face_normals[sel]
        big = normals[areas > 0.5 * areas.max()]
        expect = np.array([math.cos(gam), math.sin(gam), 0.0])
        np.testing.assert_allclose(np.abs(big @ expect), 1.0, atol=1e-6)
    # mirrored tilt gives the mirrored part
    neg = scoop_mesh(dataclasses.replace(base, gamma_s=-g))
    assert neg.volume == pytest.approx(m_tilt.volume, rel=1e-6)
    np.testing.assert_allclose(neg.bounds[:, [0, 2]], m_tilt.bounds[:, [0, 2]], atol=1e-6)


def test_export_stl_atomic_and_loadable(tmp_path):
    d = CATALOGS["ssg"]["1B"]
    out = export_stl(d, tmp_path / "stl" / "1B.stl")
    assert [p.name for p in out.parent.iterdir()] == ["1B.stl"]
    loaded = trimesh.load(out)
    assert loaded.is_watertight
    assert loaded.volume == pytest.approx(scoop_mesh(d).volume, rel=1e-6)


def test_scoop_mesh_rejects_bad_input():
    with pytest.raises(TypeError):
        scoop_mesh({"dx": 0.05})  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="tab_height"):
        scoop_mesh(CATALOGS["ssg"]["OS"], tab_height=-1.0)
