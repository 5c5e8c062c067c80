"""Object layer: specs, built-in sets, name resolution, and PyBullet bodies that rest where they are put."""

from __future__ import annotations

import math
import os
import re

import numpy as np
import pybullet
import pytest
import trimesh
import yaml
from pybullet_utils.bullet_client import BulletClient
from resting import rest_drift

from scoop_gym.objects import (
    DEFAULT_MESH_MASS,
    LENGTH_RANGE,
    MASS_RANGE,
    ObjectSpec,
    builtin_objects,
    builtin_sets,
    get_object,
    load_object_set,
    object_mesh,
    resolve_objects,
    save_object_set,
)
from scoop_gym.sim.bullet import bodies
from scoop_gym.sim.bullet.bodies import resting_pose, spawn_object, world_hull_points

BUILTIN = builtin_objects()
TRAINING = load_object_set(builtin_sets()["training"])
DESIGN = load_object_set(builtin_sets()["design"])
SMALL = load_object_set(builtin_sets()["small"])
DT = 1.0 / 240.0


@pytest.fixture(scope="session")
def vhacd_cache(tmp_path_factory):
    """One decomposition cache for the whole session (V-HACD runs once per concave object)."""
    return tmp_path_factory.mktemp("vhacd")


@pytest.fixture
def pb():
    client = BulletClient(pybullet.DIRECT)
    client.setGravity(0.0, 0.0, -9.81)
    client.setTimeStep(DT)
    client.createMultiBody(0.0, client.createCollisionShape(pybullet.GEOM_PLANE))
    yield client
    client.disconnect()


def _box_mesh_file(path):
    trimesh.creation.box(extents=[0.05, 0.04, 0.03]).export(path)
    return path


def _tube_mesh_file(path):
    """An open tube (a cylinder without its caps): too open for trimesh to repair."""
    mesh = trimesh.creation.cylinder(radius=0.03, height=0.08, sections=32)
    mesh.update_faces(np.abs(mesh.face_normals[:, 2]) < 0.5)
    mesh.export(path)
    return path


# ---------------------------------------------------------------- built-in sets


def test_builtin_sets_have_the_spec_composition():
    assert set(builtin_sets()) == {"training", "design", "novel", "small"}
    assert len(TRAINING) == 10
    shapes = [s.shape for s in TRAINING]
    assert shapes.count("sphere") == 2 and shapes.count("box") == 2
    assert {"bowl", "mug"} <= set(shapes) and shapes.count("mesh") == 1  # hollow pair + plush toy
    poses = {s.params["pose"] for s in TRAINING if s.shape == "cylinder"}
    assert poses == {"standing", "lying"}
    assert get_object("large_box").params["size"] == (0.120, 0.160, 0.070)  # lies on a broad face
    assert 45 <= len(DESIGN) <= 60
    names = [s.name for s in TRAINING + DESIGN]
    assert len(names) == len(set(names)), "names must be unique across sets"
    cracker = get_object("cracker_box")
    assert cracker in DESIGN and cracker.mass == 0.411 and cracker.params["size"] == (0.060, 0.158, 0.210)


def _ycb_ids(set_name: str) -> set[str]:
    """The YCB numbers in the line comments of a set file's objects (``# 030: ...``)."""
    ids = set()
    for line in builtin_sets()[set_name].read_text().splitlines():
        if "{name:" in line and "#" in line:
            match = re.match(r"\s*(\d{3})(?![\d.])", line.split("#", 1)[1])
            ids |= {match.group(1)} if match else set()
    return ids


def test_small_set_is_built_in_and_held_out():
    assert 12 <= len(SMALL) <= 20
    assert resolve_objects("small") == SMALL and resolve_objects("fork,euro_coin_2") == SMALL[:1] + [
        get_object("euro_coin_2")]
    names = {s.name for s in SMALL}
    meshes = {s.params["path"] for s in SMALL if s.shape == "mesh"}
    for set_name in ("training", "design", "novel"):
        other = load_object_set(builtin_sets()[set_name])
        assert not names & {s.name for s in other}, set_name
        assert not meshes & {s.params["path"] for s in other if s.shape == "mesh"}, set_name  # same item, same mesh
    # No YCB item of the small set is in the design set, under any name.
    small_ids, design_ids = _ycb_ids("small"), _ycb_ids("design")
    assert {"030", "031", "032", "041"} <= small_ids and len(design_ids) >= 45
    assert not small_ids & design_ids


@pytest.mark.parametrize("name", [s.name for s in SMALL])
def test_small_objects_are_small_lie_flat_along_the_wall_and_in_range(name):
    spec = get_object(name)
    x, y, z = spec.bounds[1] - spec.bounds[0]
    assert MASS_RANGE[0] <= spec.mass <= 0.2  # a kilogram would not be a small object
    assert LENGTH_RANGE[0] <= min(x, y, z) and max(x, y, z) <= 0.25
    assert z <= min(x, y) + 1e-9, "lying flat: the height is the smallest extent"
    assert y >= x - 1e-9, "the long side lies along the wall (y)"


def test_builtin_meshes_are_small_and_watertight():
    meshes = {s.params["path"] for s in BUILTIN.values() if s.shape == "mesh"}
    assert meshes
    for path in meshes:
        assert os.path.getsize(path) < 50_000, path
        assert trimesh.load(path, force="mesh").is_watertight, path


@pytest.mark.parametrize("name", sorted(BUILTIN))
def test_hull_points_in_resting_frame(name):
    spec = BUILTIN[name]
    pts = spec.hull_points()
    assert pts.ndim == 2 and pts.shape[1] == 3 and len(pts) >= 4
    assert pts[:, 2].min() == 0.0
    assert np.allclose((pts[:, :2].min(0) + pts[:, :2].max(0)) / 2, 0.0, atol=1e-6)  # footprint centred
    assert spec.height == pytest.approx(pts[:, 2].max(), abs=1e-6)
    assert np.allclose(spec.footprint_half_extents, pts[:, :2].max(0), atol=1e-6)
    assert LENGTH_RANGE[0] <= spec.height <= LENGTH_RANGE[1] and spec.characteristic_length > 0
    assert np.all(spec.com >= spec.bounds[0] - 1e-9) and np.all(spec.com <= spec.bounds[1] + 1e-9)
    mesh = object_mesh(spec)
    assert mesh.is_watertight and mesh.bounds[0][2] == pytest.approx(0.0, abs=1e-9)


def test_geometry_of_primitives():
    lying = get_object("pringles_lying")
    assert lying.footprint_half_extents == pytest.approx((0.125, 0.0375))  # axis along x
    assert lying.height == pytest.approx(0.075)
    box = get_object("cracker_box")
    assert box.height == pytest.approx(0.210) and box.com == pytest.approx([0, 0, 0.105])
    assert box.characteristic_length == pytest.approx(0.5 * math.sqrt(0.060**2 + 0.158**2 + 0.210**2))
    mug = get_object("mug")  # the handle puts the cup axis (and the shell's COM) off the footprint centre
    assert mug.com[0] < -0.005 and mug.com[2] < mug.height / 2


# ---------------------------------------------------------------- YAML


def test_yaml_round_trip(tmp_path):
    specs = TRAINING + DESIGN
    path = save_object_set(tmp_path / "sets" / "all.yaml", specs, description="round trip")
    doc = yaml.safe_load(path.read_text())
    meshes = [d for d in doc["objects"] if "mesh" in d]
    assert meshes and all(not os.path.isabs(d["mesh"]) for d in meshes)  # relative to the YAML file
    assert load_object_set(path) == specs
    for spec in specs:
        assert ObjectSpec.from_dict(spec.to_dict()) == spec


def test_yaml_schema_errors_name_entry_and_field(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text(
        "objects:\n"
        "  - {name: ok, mass: 0.1, shape: sphere, radius: 0.03}\n"
        "  - {name: broken, mass: 0.1, shape: sphere}\n"
    )
    with pytest.raises(ValueError, match=r"objects\[1\].*broken.*radius"):
        load_object_set(bad)
    dup = tmp_path / "dup.yaml"
    dup.write_text("objects:\n" + "  - {name: twin, mass: 0.1, shape: sphere, radius: 0.03}\n" * 2)
    with pytest.raises(ValueError, match=r"objects\[1\].*duplicate.*twin"):
        load_object_set(dup)
    flat = tmp_path / "list.yaml"
    flat.write_text("- {name: a, mass: 0.1, shape: sphere, radius: 0.03}\n")
    with pytest.raises(ValueError, match="objects"):
        load_object_set(flat)
    with pytest.raises(OSError, match="nope.yaml"):
        load_object_set(tmp_path / "nope.yaml")


def test_yaml_mesh_paths_are_relative_to_the_file(tmp_path):
    (tmp_path / "meshes").mkdir()
    _box_mesh_file(tmp_path / "meshes" / "brick.stl")
    (tmp_path / "set.yaml").write_text(
        "objects:\n  - {name: brick, mass: 0.1, mesh: meshes/brick.stl, scale: 2}\n"
    )
    (spec,) = load_object_set(tmp_path / "set.yaml")
    assert spec.params["path"] == str((tmp_path / "meshes" / "brick.stl").resolve())
    assert spec.footprint_half_extents == pytest.approx((0.05, 0.04)) and spec.height == pytest.approx(0.06)


# ---------------------------------------------------------------- validation


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"mass": -0.1}, "mass"),
        ({"mass": 50.0}, "mass"),
        ({"mass": float("nan")}, "mass"),
        ({"friction": 3.0}, "friction"),
        ({"shape": "torus"}, "shape"),
        ({"params": {}}, "radius"),
        ({"params": {"radius": 0.001}}, "radius"),
        ({"params": {"radius": float("inf")}}, "radius"),
        ({"params": {"radius": 0.03, "colour": "red"}}, "colour"),
        ({"params": {"radius": 0.3}}, "extents"),
        ({"name": "a,b"}, "name"),
    ],
)
def test_bad_fields_are_named(kwargs, field):
    args = {"name": "ball", "mass": 0.1, "shape": "sphere", "params": {"radius": 0.03}, **kwargs}
    with pytest.raises(ValueError, match=field):
        ObjectSpec(**args)


def test_objects_as_thin_as_2_mm_are_accepted_thinner_ones_refused():
    card = ObjectSpec("card", 0.005, "box", {"size": [0.054, 0.086, 0.002]})
    assert card.height == pytest.approx(0.002)
    with pytest.raises(ValueError, match=r"size.*\[0\.002, 0\.5\] m"):
        ObjectSpec("foil", 0.005, "box", {"size": [0.054, 0.086, 0.0015]})


def test_bad_shape_params_are_named():
    with pytest.raises(ValueError, match="pose"):
        ObjectSpec("can", 0.3, "cylinder", {"radius": 0.03, "height": 0.1, "pose": "upside_down"})
    with pytest.raises(ValueError, match="size"):
        ObjectSpec("box", 0.3, "box", {"size": [0.1, 0.1]})
    with pytest.raises(ValueError, match="thickness"):
        ObjectSpec("cup", 0.1, "mug", {"radius": 0.03, "height": 0.08, "thickness": 0.02})
    with pytest.raises(ValueError, match="mass"):
        ObjectSpec.from_dict({"name": "x", "shape": "sphere", "radius": 0.03})


def test_unreadable_and_open_meshes_are_refused(tmp_path):
    missing = tmp_path / "missing.obj"
    with pytest.raises(OSError, match="missing.obj"):
        ObjectSpec("ghost", 0.1, "mesh", {"path": missing})
    garbage = tmp_path / "garbage.stl"
    garbage.write_bytes(b"\x00not a mesh\x01" * 4)
    with pytest.raises(OSError, match="garbage.stl"):
        ObjectSpec("junk", 0.1, "mesh", {"path": garbage})
    tube = _tube_mesh_file(tmp_path / "tube.ply")
    assert not trimesh.load(tube).is_watertight
    with pytest.raises(ValueError, match="watertight"):
        ObjectSpec("leaky", 0.1, "mesh", {"path": tube})


# ---------------------------------------------------------------- resolution


def test_resolve_objects_forms(tmp_path):
    assert resolve_objects("training") == TRAINING
    assert [s.name for s in resolve_objects("tennis_ball")] == ["tennis_ball"]
    combo = resolve_objects("tennis_ball, training,cracker_box")
    assert [s.name for s in combo] == ["tennis_ball", *(s.name for s in TRAINING), "cracker_box"]
    path = save_object_set(tmp_path / "two.yaml", [get_object("mug"), get_object("bowl")])
    assert [s.name for s in resolve_objects(str(path))] == ["mug", "bowl"]
    assert [s.name for s in resolve_objects(path)] == ["mug", "bowl"]
    (mesh,) = resolve_objects(str(_box_mesh_file(tmp_path / "Brick 01.stl")))
    assert mesh.name == "Brick_01" and mesh.mass == DEFAULT_MESH_MASS and mesh.shape == "mesh"
    spec = get_object("apple")
    assert resolve_objects(spec) == [spec]
    assert [s.name for s in resolve_objects(["apple", spec, "plum,orange"])] == [
        "apple",
        "apple",
        "plum",
        "orange",
    ]


def test_resolve_objects_unknown_name_suggests_close_matches(tmp_path):
    with pytest.raises(ValueError, match="tennis_ball"):
        resolve_objects("tenis_ball")
    with pytest.raises(ValueError, match="training"):
        resolve_objects("trainig")
    with pytest.raises(ValueError, match="cracker_box"):
        get_object("craker_box")
    with pytest.raises(OSError, match="absent.yaml"):
        resolve_objects(str(tmp_path / "absent.yaml"))
    with pytest.raises(ValueError):
        resolve_objects(" , ")


# ---------------------------------------------------------------- PyBullet bodies


@pytest.mark.parametrize("name", sorted(BUILTIN))
def test_every_builtin_object_spawns_and_rests(pb, vhacd_cache, name):
    spec = BUILTIN[name]
    body = spawn_object(pb, spec, position_xy=(0.2, -0.1), yaw=0.7, cache_dir=vhacd_cache)
    assert pb.getDynamicsInfo(body, -1)[0] == pytest.approx(spec.mass)
    assert pb.getDynamicsInfo(body, -1)[1] == pytest.approx(spec.friction)
    start, _ = resting_pose(pb, body)
    assert start == pytest.approx((0.2, -0.1, 0.0), abs=1e-6)  # PyBullet stores float32
    for _ in range(240):
        pb.stepSimulation()
    lowest = world_hull_points(pb, body, spec)[:, 2].min()
    assert abs(lowest) < 0.003, f"lowest point {lowest * 1000:.2f} mm off the table"
    pos, _ = resting_pose(pb, body)
    speed = np.linalg.norm(pb.getBaseVelocity(body)[0])
    if spec.shape == "sphere":  # may roll, but must stay on the table, centre at its radius, and settle
        com_z = pb.getBasePositionAndOrientation(body)[0][2]
        assert com_z == pytest.approx(spec.params["radius"], abs=0.003)
        assert speed < 0.01
    else:
        assert math.dist(pos[:2], start[:2]) < 0.02
        assert speed < 0.01


@pytest.mark.parametrize("name", [s.name for s in SMALL])
def test_small_objects_rest_on_the_table_for_5_s(name):
    """In the scene of ScoopGrasp-v0, with nothing touching it, each small object stays within 1 mm for 5 s."""
    assert rest_drift(get_object(name), seconds=5.0) < 1e-3


def test_base_frame_is_resting_frame_and_inertia_matches(pb, vhacd_cache):
    box = get_object("cracker_box")
    body = spawn_object(pb, box, position_xy=(0.3, 0.1), yaw=math.pi / 2)
    lo, hi = pb.getAABB(body)
    assert lo[2] == pytest.approx(0.0, abs=1e-3) and hi[2] == pytest.approx(0.210, abs=1e-3)
    assert hi[0] - lo[0] == pytest.approx(0.158, abs=2e-3)  # turned a quarter about z
    x, y, z = box.params["size"]
    expected = np.array([y * y + z * z, x * x + z * z, x * x + y * y]) * box.mass / 12
    assert np.allclose(pb.getDynamicsInfo(body, -1)[2], expected, rtol=1e-6)
    mug = get_object("mug")
    body = spawn_object(pb, mug, position_xy=(-0.3, 0.0), cache_dir=vhacd_cache)
    com_world = pb.getBasePositionAndOrientation(body)[0]
    assert np.allclose(com_world, np.array([-0.3, 0.0, 0.0]) + mug.com, atol=1e-6)
    assert sum(pb.getDynamicsInfo(body, -1)[2]) == pytest.approx(np.trace(mug.inertia), rel=1e-6)


def test_bowl_is_hollow(pb, vhacd_cache):
    bowl = get_object("bowl")
    spawn_object(pb, bowl, cache_dir=vhacd_cache)
    marble = get_object("large_marble")
    ball = pb.createMultiBody(
        marble.mass,
        pb.createCollisionShape(pybullet.GEOM_SPHERE, radius=marble.params["radius"]),
        basePosition=(0.0, 0.0, bowl.height + 0.03),
    )
    for _ in range(480):
        pb.stepSimulation()
    z = pb.getBasePositionAndOrientation(ball)[0][2]
    assert z < 0.5 * bowl.height, "the marble should fall into the bowl, not rest on a lid"


def test_vhacd_cache_hit_and_invalidation(tmp_path, monkeypatch):
    cache = tmp_path / "cache"
    spec = ObjectSpec("tumbler", 0.1, "mug", {"radius": 0.03, "height": 0.06, "handle": False})
    first = BulletClient(pybullet.DIRECT)
    spawn_object(first, spec, cache_dir=cache)
    first.disconnect()
    def decompositions():  # the cache also holds the visual meshes (visual-*.obj)
        return sorted(p for p in cache.glob("*.obj") if not p.name.startswith("visual-"))

    files = decompositions()
    assert len(files) == 1 and not list(cache.glob(".vhacd-*"))
    stamp = files[0].stat().st_mtime_ns
    calls = []
    real_vhacd = bodies.vhacd
    monkeypatch.setattr(bodies, "vhacd", lambda *a, **k: calls.append(a) or real_vhacd(*a, **k))
    second = BulletClient(pybullet.DIRECT)
    spawn_object(second, spec, cache_dir=cache)  # a cache hit must not call V-HACD
    assert calls == [] and files[0].stat().st_mtime_ns == stamp
    taller = ObjectSpec("tumbler", 0.1, "mug", {"radius": 0.03, "height": 0.07, "handle": False})
    spawn_object(second, taller, cache_dir=cache)  # a changed mesh gets its own decomposition
    second.disconnect()
    assert len(calls) == 1 and len(decompositions()) == 2


def test_spawn_rejects_bad_arguments(pb):
    with pytest.raises(TypeError):
        spawn_object(pb, "cracker_box")
    with pytest.raises(ValueError, match="position_xy"):
        spawn_object(pb, get_object("apple"), position_xy=(0.0, float("nan")))
    with pytest.raises(ValueError, match="yaw"):
        spawn_object(pb, get_object("apple"), yaw=float("inf"))
