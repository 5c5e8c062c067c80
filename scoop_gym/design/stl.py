"""Print-ready scoop solids (STL, millimetres).

Part frame (mm), matching the scoop frame {S} of ``scoop.py`` before the ``(dx, dy)`` placement:

* ``z`` along the scoop axis ``z_s``, from the hinge edge (``z = 0``) toward the plate tip (``z = l``); the
  mounting tab occupies ``-tab_height <= z <= 0``.
* ``x`` is the mounting-face normal: the tab's flat back face (screwed to the hinge, the palm or the adapter)
  is the plane ``x = 0``, and the part lies at ``x >= 0``.
* ``y = z × x``, the width direction; the part is centred on ``y = 0``.

The plate (``l × w × thickness``) is rotated by ``gamma_s`` about its own long axis relative to the mounting
face, so once the tab is screwed flat the plate sits at ``gamma_s`` (plate normal ``(cos γs, sin γs, 0)``).
The tab's cross section is the convex hull of a flat ``tab_thickness``-deep block and the plate's tilted
section, which fills the wedge between them, and two M3 clearance holes run through it along ``x``. The result
is one watertight solid.
"""

from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np
import trimesh

from scoop_gym.atomic import atomic_write_bytes
from scoop_gym.design.scoop import ScoopDesign

TAB_HEIGHT_MM = 12.0
"""Mounting tab height along ``z_s``, mm."""
TAB_THICKNESS_MM = 6.0
"""Depth of the flat part of the tab along the mounting-face normal, mm."""
HOLE_DIAMETER_MM = 3.2
"""M3 clearance hole (ISO 273 fine fit 3.2 mm)."""
_OVERLAP_MM = 1.0  # the plate reaches this far into the tab, so the union has no coplanar touching faces
_HOLE_SECTIONS = 32


def _plate_section(design: ScoopDesign, x_c: float) -> np.ndarray:
    """Corners (4, 2) of the plate's tilted cross-section in the part's ``xy`` plane, mm."""
    t, w, g = design.thickness * 1e3, design.width * 1e3, design.gamma_s
    n = np.array([math.cos(g), math.sin(g)])  # plate normal
    u = np.array([-math.sin(g), math.cos(g)])  # in-plane width direction
    c = np.array([x_c, 0.0])
    return np.array([c + sn * t / 2 * n + su * w / 2 * u for sn in (-1, 1) for su in (-1, 1)])


def scoop_mesh(
    design: ScoopDesign,
    *,
    tab_height: float = TAB_HEIGHT_MM,
    tab_thickness: float = TAB_THICKNESS_MM,
    hole_diameter: float = HOLE_DIAMETER_MM,
) -> trimesh.Trimesh:
    """Build the printable scoop: tilted plate + mounting tab with two through holes (mm; frame: module doc).

    Args:
        design: The scoop design (its ``length``, ``width``, ``gamma_s`` and ``thickness`` are used; ``dx``,
            ``dy`` are placement on the hand, not geometry).
        tab_height: Tab height along ``z_s``, mm.
        tab_thickness: Depth of the tab's flat block along the mounting-face normal, mm.
        hole_diameter: Diameter of the two screw holes, mm (at ``y = ±w/4``, mid-height of the tab).

    Returns:
        A watertight, single-body ``trimesh.Trimesh`` in millimetres.
    """
    if not isinstance(design, ScoopDesign):
        raise TypeError(f"design must be a ScoopDesign, got {type(design).__name__}")
    for label, val in (
        ("tab_height", tab_height),
        ("tab_thickness", tab_thickness),
        ("hole_diameter", hole_diameter),
    ):
        if not (math.isfinite(val) and val > 0):
            raise ValueError(f"{label} must be a positive number of mm, got {val!r}")
    length, w, t, g = design.length * 1e3, design.width * 1e3, design.thickness * 1e3, design.gamma_s
    if hole_diameter >= min(tab_height, w / 2):
        raise ValueError(
            f"hole_diameter {hole_diameter} mm does not fit a {tab_height} mm tab of a {w:.4g} mm scoop"
        )

    # Plate axis position: centred in the flat block when untilted, pushed forward so a tilted plate stays at
    # x >= 0.
    x_c = max(tab_thickness / 2, (w / 2) * abs(math.sin(g)) + (t / 2) * math.cos(g))
    section = _plate_section(design, x_c)

    plate = trimesh.creation.box(extents=(t, w, length + _OVERLAP_MM))
    tf = trimesh.transformations.rotation_matrix(g, [0, 0, 1])
    tf[:3, 3] = [x_c, 0.0, (length - _OVERLAP_MM) / 2]
    plate.apply_transform(tf)

    block = np.array([[0.0, -w / 2], [0.0, w / 2], [tab_thickness, -w / 2], [tab_thickness, w / 2]])
    xy = np.vstack([block, section])
    pts = np.vstack([np.column_stack([xy, np.full(len(xy), z)]) for z in (-tab_height, 0.0)])
    tab = trimesh.convex.convex_hull(pts)

    depth = float(pts[:, 0].max()) + 2.0
    holes = []
    for y in (-w / 4, w / 4):
        cyl = trimesh.creation.cylinder(radius=hole_diameter / 2, height=depth + 2.0, sections=_HOLE_SECTIONS)
        tfh = trimesh.transformations.rotation_matrix(math.pi / 2, [0, 1, 0])
        tfh[:3, 3] = [depth / 2, y, -tab_height / 2]
        cyl.apply_transform(tfh)
        holes.append(cyl)

    solid = trimesh.boolean.union([tab, plate], engine="manifold")
    solid = trimesh.boolean.difference([solid, *holes], engine="manifold")
    solid.merge_vertices()
    if not (solid.is_watertight and solid.is_volume and solid.body_count == 1):
        raise RuntimeError(f"scoop mesh for {design!r} is not a single watertight solid")  # should not happen
    solid.units = "mm"
    return solid


def export_stl(design: ScoopDesign, path: str | os.PathLike[str], **kwargs: float) -> Path:
    """Write the scoop solid of ``scoop_mesh(design, **kwargs)`` to a binary STL (mm), atomically.

    Args:
        design: The scoop design.
        path: Destination ``.stl`` file; parent folders are created.
        **kwargs: Passed to ``scoop_mesh`` (``tab_height``, ``tab_thickness``, ``hole_diameter``, mm).

    Returns:
        The path written.
    """
    return atomic_write_bytes(path, scoop_mesh(design, **kwargs).export(file_type="stl"))
