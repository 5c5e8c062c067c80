"""Convex decomposition of concave meshes with PyBullet's V-HACD, cached on disk.

A decomposition is stored as ``<cache>/<key>.obj`` (one ``o`` group per convex part), where ``key`` hashes
the mesh bytes (vertices already scaled, so scale is part of the key) and the V-HACD settings: a second spawn
reads the file and a changed mesh gets a new file, never a stale one. Files are written atomically (temporary
file, then ``os.replace``), so parallel workers can share one cache.
"""

from __future__ import annotations

import hashlib
import json
import os
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import trimesh

from scoop_gym.atomic import atomic_write_text
from scoop_gym.objects import packed

CACHE_ENV = "SCOOP_GYM_CACHE"
"""Environment variable naming the scoop_gym cache root (decompositions go to its ``vhacd/`` folder)."""

VHACD_PARAMS: dict[str, Any] = {
    # PyBullet's V-HACD starts at 64 voxels along the longest side and refines only while below
    # `resolution`, so 50k voxels gives ~2-3 mm voxels on hand-sized objects in 0.1-2 s (measured on 2 cores);
    # the library default (1e6) takes 10-20 s.
    "resolution": 50_000,
    "depth": 20,
    "concavity": 0.0025,
    "planeDownsampling": 4,
    "convexhullDownsampling": 4,
    "maxNumVerticesPerCH": 64,
}
"""V-HACD settings (part of the cache key)."""

COLLISION_MARGIN = 0.001
"""Collision margin of convex-hull shapes, m (PyBullet's default for meshes, set explicitly by the builder).

Bullet inflates a convex hull by its margin, so parts are clipped to the object's bounding box shrunk by the
margin: in contact, the object's outer extents (and the table contact at z = 0) are exact.
"""

_FORMAT = "scoop_gym-vhacd-2"  # bump when the file layout or the pre/post-processing changes


def default_cache_dir() -> Path:
    """Folder for decompositions: ``$SCOOP_GYM_CACHE/vhacd``, else ``$XDG_CACHE_HOME`` or ``~/.cache``."""
    root = os.environ.get(CACHE_ENV)
    if root:
        return Path(root).expanduser() / "vhacd"
    xdg = os.environ.get("XDG_CACHE_HOME")
    return (Path(xdg) if xdg else Path.home() / ".cache") / "scoop_gym" / "vhacd"


def mesh_key(mesh: trimesh.Trimesh, params: dict[str, Any] | None = None) -> str:
    """Hex digest identifying ``mesh`` (its vertex and face bytes) and the V-HACD settings."""
    digest = hashlib.sha256(_FORMAT.encode())
    digest.update(
        json.dumps({**(params or VHACD_PARAMS), "margin": COLLISION_MARGIN}, sort_keys=True).encode()
    )
    digest.update(np.ascontiguousarray(mesh.vertices, dtype="<f8").tobytes())
    digest.update(np.ascontiguousarray(mesh.faces, dtype="<i8").tobytes())
    return digest.hexdigest()[:24]


def visual_mesh_file(mesh: trimesh.Trimesh, cache_dir: str | os.PathLike | None = None) -> Path:
    """Return an OBJ of ``mesh`` for a visual shape, written once into the cache.

    PyBullet leaks ~140 KiB per reset for visual meshes given as vertex lists in DIRECT mode;
    the same mesh loaded from a file does not (measured over 300 resets).
    """
    folder = Path(cache_dir).expanduser() if cache_dir is not None else default_cache_dir()
    digest = hashlib.sha256(b"visual-v1")
    digest.update(np.ascontiguousarray(mesh.vertices, dtype="<f8").tobytes())
    digest.update(np.ascontiguousarray(mesh.faces, dtype="<i8").tobytes())
    target = folder / f"visual-{digest.hexdigest()[:24]}.obj"
    if target.is_file():
        return target
    text = mesh.export(file_type="obj", include_normals=False, include_color=False, include_texture=False)
    return atomic_write_text(target, text)


def convex_parts_file(
    mesh: trimesh.Trimesh,
    decompose: Callable[..., None] | None,
    cache_dir: str | os.PathLike | None = None,
    params: dict[str, Any] | None = None,
    use_pack: bool = True,
) -> Path:
    """Return an OBJ of convex parts approximating ``mesh`` (same frame, metres), computing it if not cached.

    Args:
        mesh: closed mesh to decompose.
        decompose: V-HACD as ``decompose(source_obj, target_obj, log, **params)``
            (:func:`scoop_gym.sim.bullet.vhacd.vhacd`); only called when the parts are neither shipped nor
            cached, and may be None where they always are.
        cache_dir: cache folder; :func:`default_cache_dir` if None.
        params: V-HACD settings; :data:`VHACD_PARAMS` if None.
        use_pack: return the shipped parts of a built-in object's solid when there are some
            (:mod:`scoop_gym.objects.packed`); False computes them (what rebuilding the pack does).

    Raises:
        RuntimeError: V-HACD produced no parts, or the parts must be computed and ``decompose`` is None.
    """
    params = dict(params or VHACD_PARAMS)
    key = mesh_key(mesh, params)
    shipped = packed.packed_parts(key) if use_pack else None
    if shipped is not None:
        return shipped
    folder = Path(cache_dir).expanduser() if cache_dir is not None else default_cache_dir()
    target = folder / f"{key}.obj"
    if target.is_file():
        return target
    if decompose is None:
        raise RuntimeError("the convex parts of this mesh are neither shipped nor cached, and no V-HACD was "
                           "given to compute them (scoop_gym.sim.bullet.vhacd.vhacd, with PyBullet installed)")
    folder.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix=".vhacd-", dir=folder) as tmp:
        stretch = _tie_break(mesh.extents)
        src, out, log = (os.path.join(tmp, name) for name in ("in.obj", "out.obj", "log.txt"))
        stretched = mesh.copy()
        stretched.apply_scale(stretch)
        stretched.export(
            src, file_type="obj", include_normals=False, include_color=False, include_texture=False
        )
        decompose(src, out, log, **params)
        raw = Path(out).read_text() if os.path.isfile(out) else ""
        parts = [clip_hull(points, mesh.bounds) for points in read_parts(raw, stretch)]
        parts = [part for part in parts if part is not None]
        if not parts:
            raise RuntimeError(f"V-HACD produced no convex parts for a mesh with {len(mesh.faces)} faces")
        partial = os.path.join(tmp, "result.obj")
        Path(partial).write_text(_write_parts(parts))
        os.replace(partial, target)
    return target


def _tie_break(extents: np.ndarray) -> np.ndarray:
    """Per-axis stretch that makes the longest extent unique.

    PyBullet's V-HACD picks the voxel axis with strict comparisons: when x and y tie (any round bowl), it
    grids along z and a flat object gets ~10x the voxels (and time). Stretching one axis by 0.1 % avoids that;
    the map is linear, so the parts stay convex after undoing it.
    """
    stretch = np.ones(3)
    longest = int(np.argmax(extents))
    if np.sum(np.isclose(extents, extents[longest], rtol=1e-4)) > 1:
        stretch[longest] = 1.001
    return stretch


def read_parts(obj_text: str, stretch: np.ndarray) -> list[np.ndarray]:
    """Vertices of each ``o`` group of a V-HACD OBJ, with the tie-break stretch undone."""
    parts: list[list[list[float]]] = []
    for line in obj_text.splitlines():
        if line.startswith("o ") or not parts and line.startswith("v "):
            parts.append([])
        if line.startswith("v "):
            parts[-1].append([float(v) for v in line.split()[1:4]])
    return [np.asarray(p, dtype=float) / stretch for p in parts if len(p) >= 4]


def clip_hull(
    points: np.ndarray, bounds: np.ndarray, margin: float = COLLISION_MARGIN
) -> trimesh.Trimesh | None:
    """Convex hull of ``points`` clipped to ``bounds`` shrunk by ``margin`` on every side; None if empty.

    V-HACD hulls wrap surface voxels, so they stick out of the object by up to a voxel (2-3 mm on hand-sized
    objects); clipping to the bounding box removes that, and the shrink compensates Bullet's collision margin.
    The result stays convex (an intersection of convex sets).
    """
    from manifold3d import Manifold

    lo, hi = np.asarray(bounds[0], dtype=float) + margin, np.asarray(bounds[1], dtype=float) - margin
    box = Manifold.cube(tuple(hi - lo)).translate(tuple(lo))
    clipped = (Manifold.hull_points(np.asarray(points, dtype=float)) ^ box).to_mesh()
    verts, faces = np.asarray(clipped.vert_properties)[:, :3], np.asarray(clipped.tri_verts)
    if len(faces) < 4:
        return None
    hull = trimesh.Trimesh(verts, faces)
    return hull if hull.volume > 1e-12 else None  # drop slivers (< 1 mm^3)


def _write_parts(parts: list[trimesh.Trimesh]) -> str:
    lines, offset = [f"# {_FORMAT}: convex parts from V-HACD, clipped to the mesh bounds (m)"], 1
    for i, part in enumerate(parts):
        lines.append(f"o part_{i}")
        lines.extend("v {:.9g} {:.9g} {:.9g}".format(*v) for v in part.vertices)
        lines.extend("f {} {} {}".format(*(f + offset)) for f in part.faces)
        offset += len(part.vertices)
    return "\n".join(lines) + "\n"
