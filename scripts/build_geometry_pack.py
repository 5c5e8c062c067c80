"""Rebuild the shipped collision geometry of the built-in objects (scoop_gym.objects.packed).

    python scripts/build_geometry_pack.py                 # into envs_assets/objects/geometry/
    python scripts/build_geometry_pack.py --out /tmp/pack # elsewhere, e.g. to compare

Every bowl, mug and mesh of the built-in sets is built from scratch (trimesh, manifold3d, V-HACD in an empty
cache; PyBullet's V-HACD makes the parts). This script is the pack's only writer: ``scoop_gym.objects.packed``
only reads it. Run it in the locked environment (`make install`) after changing how solids or convex parts are made,
commit the folder, and bump the physics version if rollouts change. About 30 s on one core.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import sys
import tempfile
from collections.abc import Iterable
from pathlib import Path
from typing import Any

from scoop_gym.objects import builtin_objects, decomposition, geometry
from scoop_gym.objects.packed import INDEX_FILE, PACK_DIR, PACKED_SHAPES, source_key, write_exact_obj
from scoop_gym.sim.bullet.vhacd import vhacd


def build(specs: Iterable[Any], folder: str | os.PathLike) -> dict[str, dict[str, str]]:
    """Compute the geometry of every bowl, mug and mesh in ``specs`` from scratch into ``folder``.

    Nothing is read from the shipped pack or the decomposition cache: solids are rebuilt by trimesh and
    manifold3d, parts by V-HACD in an empty temporary cache. ``folder`` gets one file per solid, part set and
    hull, and an ``index.json`` naming each object's files.

    Args:
        specs: ObjectSpecs (others than bowls, mugs and meshes are skipped).
        folder: output folder (created; existing files of the same names are replaced).

    Returns:
        The index: ``{object name: {"mesh": file, "parts" or "hull": file}}``.
    """
    out = Path(folder)
    out.mkdir(parents=True, exist_ok=True)
    index: dict[str, dict[str, str]] = {}
    with tempfile.TemporaryDirectory(prefix="scoop_gym-pack-") as cache:
        for spec in specs:
            if spec.shape not in PACKED_SHAPES:
                continue
            solid = geometry.build_mesh(spec.shape, spec.params)
            entry = {"mesh": f"mesh-{source_key(spec.shape, spec.params)}.obj"}
            (out / entry["mesh"]).write_text(write_exact_obj(solid.vertices, solid.faces))
            key = decomposition.mesh_key(solid)
            if spec.is_concave:
                parts = decomposition.convex_parts_file(solid, vhacd, cache, use_pack=False)
                entry["parts"] = parts.name
                shutil.copyfile(parts, out / parts.name)
            else:
                hull = decomposition.clip_hull(geometry.hull_points(solid), solid.bounds)
                entry["hull"] = f"hull-{key}.obj"
                (out / entry["hull"]).write_text(write_exact_obj(hull.vertices))
            index[spec.name] = entry
    (out / INDEX_FILE).write_text(json.dumps(dict(sorted(index.items())), indent=1) + "\n")
    return index


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=str(PACK_DIR), help=f"output folder (default: {PACK_DIR})")
    args = parser.parse_args(argv)
    if args.out == str(PACK_DIR):
        shutil.rmtree(PACK_DIR, ignore_errors=True)  # no stale files of objects that changed
    index = build(builtin_objects().values(), args.out)
    print(f"{len(index)} objects -> {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
