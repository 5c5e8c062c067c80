"""The shipped collision geometry of the built-in objects is what the code and the lock build, and it is used.

Installed from the lock, a rebuild from scratch must equal the shipped files byte for byte. In any other
environment (newer trimesh or manifold3d, say) the rebuild may round differently: the test then checks it
within a stated tolerance and reports the drift as a warning, while the objects keep loading the shipped files.
"""

from __future__ import annotations

import importlib.util
import json
import warnings
from pathlib import Path

import numpy as np
import pytest
import trimesh

from scoop_gym import provenance
from scoop_gym.objects import builtin_objects, geometry
from scoop_gym.objects.decomposition import convex_parts_file, mesh_key
from scoop_gym.objects.packed import INDEX_FILE, PACK_DIR, packed_mesh, read_exact_obj


def _pack_writer():
    """``scripts/build_geometry_pack.py``, the pack's only writer (the package only reads the pack)."""
    path = Path(__file__).resolve().parents[1] / "scripts" / "build_geometry_pack.py"
    spec = importlib.util.spec_from_file_location("build_geometry_pack", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


build = _pack_writer().build
VOLUME_RTOL = 0.03  # parts' summed volume, relative
BOUNDS_ATOL = 1e-3  # m, every corner of the bounding box


@pytest.fixture(scope="module")
def rebuilt(tmp_path_factory):
    folder = tmp_path_factory.mktemp("pack")
    return folder, build(builtin_objects().values(), folder)


def _parts(text: str) -> list[np.ndarray]:
    groups: list[list[list[float]]] = []
    for line in text.splitlines():
        if line.startswith("o "):
            groups.append([])
        elif line.startswith("v "):
            groups[-1].append([float(x) for x in line.split()[1:4]])
    return [np.asarray(g) for g in groups]


def _summary(points: list[np.ndarray]) -> tuple[float, np.ndarray]:
    volume = sum(trimesh.convex.convex_hull(p).volume for p in points)
    every = np.vstack(points)
    return volume, np.array([every.min(axis=0), every.max(axis=0)])


def test_every_built_in_bowl_mug_and_mesh_is_shipped(rebuilt):
    _, index = rebuilt
    shipped = json.loads((PACK_DIR / INDEX_FILE).read_text())
    expected = {o.name for o in builtin_objects().values() if o.shape in ("bowl", "mug", "mesh")}
    assert set(index) == set(shipped) == expected
    for entry in shipped.values():
        assert all((PACK_DIR / name).is_file() for name in entry.values())


def test_a_rebuild_equals_the_shipped_geometry(rebuilt):
    folder, index = rebuilt
    shipped = json.loads((PACK_DIR / INDEX_FILE).read_text())
    # Per object and file kind: a solid that rounds differently also renames its parts (their key hashes it).
    differing = [f"{name} {kind}" for name, entry in index.items() for kind, f in entry.items()
                 if kind not in shipped.get(name, {})
                 or (folder / f).read_bytes() != (PACK_DIR / shipped[name][kind]).read_bytes()]
    status = provenance.describe()
    if status["locked"] or not differing:
        assert index == shipped and not differing, f"the lock's libraries rebuild other geometry: {differing}"
        return
    # Not the lock: the rebuild may round differently; it must still be the same objects.
    drift = []
    for name, entry in index.items():
        new_v, _ = read_exact_obj(folder / entry["mesh"])
        old_v, _ = read_exact_obj(PACK_DIR / shipped[name]["mesh"])
        kind = "parts" if "parts" in entry else "hull"
        if kind == "parts":
            new, old = _parts((folder / entry[kind]).read_text()), _parts((PACK_DIR / shipped[name][kind]).read_text())
        else:
            new, old = [read_exact_obj(folder / entry[kind])[0]], [read_exact_obj(PACK_DIR / shipped[name][kind])[0]]
        (vol_new, box_new), (vol_old, box_old) = _summary(new), _summary(old)
        assert np.abs(np.array([new_v.min(0), new_v.max(0)]) - [old_v.min(0), old_v.max(0)]).max() < BOUNDS_ATOL, name
        assert abs(vol_new - vol_old) <= VOLUME_RTOL * vol_old, f"{name}: parts volume {vol_new} vs {vol_old}"
        assert np.abs(box_new - box_old).max() < BOUNDS_ATOL, name
        if any(d.startswith(f"{name} ") for d in differing):
            drift.append(f"{name} (parts volume {vol_new / vol_old - 1:+.1e} relative)")
    warnings.warn(f"not the locked environment ({len(provenance.lock_drift())} distributions differ): the "
                  f"geometry rebuilt here drifts from the shipped files, within tolerance, on {len(drift)} objects: "
                  f"{', '.join(drift)}; "
                  "built-in objects keep using the shipped files", stacklevel=1)


def test_built_in_objects_load_the_shipped_solids_and_parts(tmp_path):
    mug = builtin_objects()["coffee_mug"]
    shipped = json.loads((PACK_DIR / INDEX_FILE).read_text())["coffee_mug"]
    solid = geometry.shape_mesh(mug.shape, mug.params)
    vertices, faces = read_exact_obj(PACK_DIR / shipped["mesh"])
    assert np.array_equal(solid.vertices, vertices) and np.array_equal(solid.faces, faces)
    # The decomposition comes from the package, with nothing computed into the (empty) cache.
    parts = convex_parts_file(solid, None, tmp_path)
    assert parts == PACK_DIR / shipped["parts"] and parts.name == f"{mesh_key(solid)}.obj"
    assert not any(tmp_path.iterdir())


def test_objects_outside_the_built_in_sets_are_built_as_before(tmp_path):
    params = {"radius": 0.041, "height": 0.09, "thickness": 0.004, "handle": True}  # no built-in mug is this one
    assert packed_mesh("mug", params) is None
    assert geometry.shape_mesh("mug", params).is_watertight
