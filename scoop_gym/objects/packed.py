"""Collision geometry of the built-in objects, shipped as package data so that it never drifts.

A bowl, a mug or a mesh file becomes a solid through trimesh and manifold3d (surfaces of revolution, boolean
unions, vertex merging, hole filling), and a concave solid becomes convex parts through V-HACD and manifold3d
clipping. Each release of those libraries may round differently, and a mug built by manifold3d 4.0 grasps
differently from one built by 3.5 (issue 12). So the results of those steps for every object of the built-in
sets lie in ``envs_assets/objects/geometry/`` (installed as ``scoop_gym/assets/objects/geometry``), written
with every float exact, and are read before anything is computed:

- ``mesh-<source key>.obj``: the solid in its resting frame. The source key hashes what the solid is built
  from (shape and parameters; for a mesh file, its bytes and scale), so a user's object with the same inputs
  gets the same solid.
- ``<mesh key>.obj``: the convex parts of a concave solid, the very file :func:`decomposition.convex_parts_file`
  would cache (``decomposition.mesh_key``: the solid's bytes and the V-HACD settings).
- ``hull-<mesh key>.obj``: the clipped convex hull of a convex mesh (its vertices are the collision shape).

``scripts/build_geometry_pack.py`` writes them (this module only reads); ``tests/test_geometry_pack.py`` rebuilds
them into an empty cache and compares. Objects outside the built-in sets are computed and cached as before.
"""

from __future__ import annotations

import hashlib
import importlib.resources
import json
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
import trimesh

PACK_DIR = Path(str(importlib.resources.files("scoop_gym.assets") / "objects" / "geometry"))
"""The shipped geometry (read-only at run time)."""

PACKED_SHAPES = ("bowl", "mug", "mesh")
"""Shapes whose solids libraries build (primitives have native collision shapes and exact formulas)."""

INDEX_FILE = "index.json"
_FORMAT = "scoop_gym-geometry-1"  # part of the source key: bump when the construction of solids changes


def source_key(shape: str, params: Mapping[str, Any]) -> str:
    """Hex digest of what a solid is built from: shape and parameters, a mesh file by its bytes and scale.

    Raises:
        OSError: a mesh file cannot be read.
    """
    digest = hashlib.sha256(f"{_FORMAT}/{shape}".encode())
    if shape == "mesh":
        digest.update(Path(params["path"]).read_bytes())
        digest.update(json.dumps({"scale": float(params["scale"])}).encode())
    else:
        digest.update(json.dumps(dict(params), sort_keys=True, default=list).encode())
    return digest.hexdigest()[:24]


def packed_mesh(shape: str, params: Mapping[str, Any], folder: Path = PACK_DIR) -> trimesh.Trimesh | None:
    """The shipped solid built from ``shape`` and ``params``, or None if none is shipped."""
    try:
        path = folder / f"mesh-{source_key(shape, params)}.obj"
    except OSError:
        return None  # the caller's own loader reports the unreadable file
    if not path.is_file():
        return None
    vertices, faces = read_exact_obj(path)
    return trimesh.Trimesh(vertices, faces, process=False)


def packed_parts(mesh_key: str, folder: Path = PACK_DIR) -> Path | None:
    """The shipped convex-parts OBJ of a concave solid (by ``decomposition.mesh_key``), or None."""
    path = folder / f"{mesh_key}.obj"
    return path if path.is_file() else None


def packed_hull(mesh_key: str, folder: Path = PACK_DIR) -> np.ndarray | None:
    """The shipped clipped-hull vertices ``(N, 3)`` (m) of a convex mesh, or None."""
    path = folder / f"hull-{mesh_key}.obj"
    return read_exact_obj(path)[0] if path.is_file() else None


def write_exact_obj(vertices: np.ndarray, faces: np.ndarray | None = None) -> str:
    """OBJ text whose floats read back bit for bit (``repr`` of each float64)."""
    lines = [f"# {_FORMAT}"]
    lines += ["v " + " ".join(repr(float(x)) for x in v) for v in np.asarray(vertices, dtype=float)]
    if faces is not None:
        lines += ["f " + " ".join(str(int(i) + 1) for i in f) for f in np.asarray(faces)]
    return "\n".join(lines) + "\n"


def read_exact_obj(path: str | os.PathLike) -> tuple[np.ndarray, np.ndarray]:
    """Vertices ``(N, 3)`` float64 and faces ``(M, 3)`` int64 (0-based) of an OBJ from :func:`write_exact_obj`."""
    vertices, faces = [], []
    for line in Path(path).read_text(encoding="utf-8").splitlines():
        if line.startswith("v "):
            vertices.append([float(x) for x in line.split()[1:4]])
        elif line.startswith("f "):
            faces.append([int(i) - 1 for i in line.split()[1:4]])
    return np.asarray(vertices, dtype=float).reshape(-1, 3), np.asarray(faces, dtype=np.int64).reshape(-1, 3)
