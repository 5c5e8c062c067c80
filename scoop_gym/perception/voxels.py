"""Occupancy grids of fixed metric size, and the selector's scene grid in the frame of the estimated planes.

A grid of ``size``³ cells spans ``extent`` m per side, centred at ``origin``, with axes given by the columns of
``rotation``; ``grid[i, j, k]`` is the cell at grid coordinates
``((i + 0.5)·c − extent/2, (j + 0.5)·c − extent/2, (k + 0.5)·c − extent/2)``, ``c = extent / size``, give or take
the ``BOUNDARY_SHIFT`` that keeps surfaces at round positions in one cell.
"""

from __future__ import annotations

import base64
import math
from dataclasses import dataclass

import numpy as np

from scoop_gym.perception.planes import check_direction, check_points

GRID_SIZE = 32
"""Cells per side (the VoxNet-style selector's 32³ input, SPEC §2)."""

BOUNDARY_SHIFT = 1e-3
"""Cell boundaries sit this fraction of a cell (10 µm in the 32³ grid over 0.32 m) below their nominal place.

The scene grid is anchored on the table and centred on symmetric clouds, so the top of a 7 cm box, or the
column of pixels on the object's centre line, lies exactly on a nominal boundary; float rounding (≈1e-7 of a
cell) then drops such a surface into one cell or the next at random, and turning the scene by a wall angle
changed 28 % of a box's grid. Shifted by much more than the rounding, those surfaces fall in one cell."""

GRID_EXTENT = 0.32
"""Side of the grid, m: 1 cm cells, enough for the sets' objects (up to 0.25 m) and the wall behind them."""


@dataclass(frozen=True)
class SceneGrid:
    """A voxelized scene and the frame it lives in.

    Attributes:
        grid: ``(size, size, size)`` uint8 occupancy (1 = at least one point in the cell).
        origin: grid centre, world frame, m.
        rotation: 3×3, columns = the grid's x, y, z axes in the world.
        extent: side of the grid, m.
    """

    grid: np.ndarray
    origin: np.ndarray
    rotation: np.ndarray
    extent: float

    def to_grid(self, points: np.ndarray) -> np.ndarray:
        """World points ``(N, 3)`` in grid coordinates (m, origin at the grid centre)."""
        return (check_points(points, "points") - self.origin) @ self.rotation


def voxelize(points: np.ndarray, origin: np.ndarray, rotation: np.ndarray, size: int = GRID_SIZE,
             extent: float = GRID_EXTENT) -> np.ndarray:
    """Occupancy of ``points`` in a cubic grid (points outside it are ignored).

    Args:
        points: ``(N, 3)`` finite world points, m (N may be 0).
        origin: grid centre, world frame, m.
        rotation: 3×3 rotation (orthonormal, det +1), columns = grid axes in the world.
        size: cells per side, integer in [1, 512].
        extent: side of the grid, m, finite and > 0.

    Returns:
        ``(size, size, size)`` uint8 array, 1 where a cell holds a point.

    Raises:
        ValueError: wrong shapes, non-finite values, a non-rotation, bad ``size`` or ``extent`` ≤ 0.
    """
    p = check_points(points, "points")
    o = np.asarray(origin, dtype=float)
    if o.shape != (3,) or not np.all(np.isfinite(o)):
        raise ValueError(f"origin must be three finite numbers (m, world), got {origin!r}")
    R = check_rotation(rotation)
    if isinstance(size, bool) or not isinstance(size, int | np.integer) or not 1 <= size <= 512:
        raise ValueError(f"size must be an integer in [1, 512] cells, got {size!r}")
    if isinstance(extent, bool) or not isinstance(extent, int | float) or not math.isfinite(extent) or extent <= 0:
        raise ValueError(f"extent must be a finite length > 0 m, got {extent!r}")
    size = int(size)
    grid = np.zeros((size, size, size), dtype=np.uint8)
    if len(p) == 0:
        return grid
    idx = np.floor(((p - o) @ R + extent / 2.0) * (size / extent) + BOUNDARY_SHIFT).astype(np.int64)
    inside = np.all((idx >= 0) & (idx < size), axis=1)
    i = idx[inside]
    grid.reshape(-1)[(i[:, 0] * size + i[:, 1]) * size + i[:, 2]] = 1
    return grid


def grid_frame(object_points: np.ndarray, wall_normal: np.ndarray, up: np.ndarray = (0.0, 0.0, 1.0),
               floor: float | None = None, wall: float | None = None,
               extent: float = GRID_EXTENT) -> tuple[np.ndarray, np.ndarray]:
    """The scene grid's frame from the estimated planes.

    Axes: z = ``up`` (the table normal), x = the wall normal (into the wall) made orthogonal to z, y = z × x.
    Centre: along x, midway between the object's front (its point farthest from the wall) and the wall, so that
    object and wall both fit for objects up to ≈``extent`` deep (centring on the partial cloud's centroid, which
    lies toward the camera, pushed the wall out of a 0.32 m grid behind a 0.25 m-deep lying cylinder); along y,
    at the object cluster's centroid; along z, half the extent above the floor, so that the grid's bottom face
    lies on the table and holds objects up to ``extent`` tall. The object sits in the middle of the grid in x
    and y, the wall on its +x side. Rotating the scene about the vertical rotates this frame with it.

    Args:
        object_points: ``(N ≥ 1, 3)`` object points, m.
        wall_normal: wall normal pointing from the object into the wall (not parallel to ``up``).
        up: table normal, pointing up.
        floor: height of the table along ``up`` (``up · p`` on the table), m; None = the lowest object point.
        wall: position of the wall along the grid's x axis (``x · p`` on the wall), m; None = the object's
            point nearest to the wall.
        extent: side of the grid, m.

    Returns:
        ``(origin, rotation)``.

    Raises:
        ValueError: bad shapes or values, no object points, a wall normal parallel to ``up``.
    """
    obj = check_points(object_points, "object_points")
    if len(obj) == 0:
        raise ValueError("object_points must hold at least one point to centre the grid on")
    rotation = grid_axes(wall_normal, up)
    x, y, z = rotation.T
    if isinstance(extent, bool) or not isinstance(extent, int | float) or not math.isfinite(extent) or extent <= 0:
        raise ValueError(f"extent must be a finite length > 0 m, got {extent!r}")
    along_x = obj @ x
    if floor is None:
        floor = float((obj @ z).min())
    if wall is None:
        wall = float(along_x.max())
    for name, value in (("floor", floor), ("wall", wall)):
        if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
            raise ValueError(f"{name} must be a finite position (m) or None, got {value!r}")
    centre = np.array([(float(along_x.min()) + float(wall)) / 2.0, float((obj @ y).mean()),
                       float(floor) + extent / 2.0])
    return rotation @ centre, rotation


def grid_axes(wall_normal: np.ndarray, up: np.ndarray = (0.0, 0.0, 1.0)) -> np.ndarray:
    """Rotation whose columns are x = ``wall_normal`` made orthogonal to ``up``, y = z × x, z = ``up``.

    Raises:
        ValueError: non-finite or zero vectors, or ``wall_normal`` parallel to ``up``.
    """
    z = check_direction(up, "up")
    n = check_direction(wall_normal, "wall_normal")
    x = n - (n @ z) * z
    if np.linalg.norm(x) < 1e-6:
        raise ValueError("wall_normal must not be parallel to up (a wall is vertical)")
    x /= np.linalg.norm(x)
    return np.column_stack([x, np.cross(z, x), z])


def scene_grid(object_points: np.ndarray, wall_points: np.ndarray, wall_normal: np.ndarray,
               up: np.ndarray = (0.0, 0.0, 1.0), floor: float | None = None, wall: float | None = None,
               size: int = GRID_SIZE, extent: float = GRID_EXTENT) -> SceneGrid:
    """Voxelize object and wall points together in the frame of :func:`grid_frame`.

    The wall voxels are part of the grid on purpose: they tell poses of the same object against the wall
    apart (SPEC §2, Selector).

    Args:
        object_points: ``(No ≥ 1, 3)`` object points, m.
        wall_points: ``(Nw, 3)`` wall points near the object, m (Nw may be 0).
        wall_normal: wall normal pointing from the object into the wall.
        up: table normal, pointing up.
        floor: table height along ``up``, m, or None (lowest object point).
        wall: wall position along the grid's x axis, m, or None: the median of the wall points (the object's
            point nearest to the wall without wall points).
        size: cells per side.
        extent: side of the grid, m.

    Returns:
        The :class:`SceneGrid`.
    """
    wall_pts = check_points(wall_points, "wall_points")
    if wall is None and len(wall_pts):
        wall = float(np.median(wall_pts @ grid_axes(wall_normal, up)[:, 0]))
    origin, rotation = grid_frame(object_points, wall_normal, up, floor, wall, extent)
    points = np.vstack([np.asarray(object_points, dtype=float), wall_pts])
    return SceneGrid(voxelize(points, origin, rotation, size, extent), origin, rotation, float(extent))


def check_rotation(rotation: np.ndarray) -> np.ndarray:
    """``rotation`` as a float 3×3 proper rotation, or a ValueError."""
    R = np.asarray(rotation, dtype=float)
    if R.shape != (3, 3):
        raise ValueError(f"rotation must be a 3×3 matrix, got shape {R.shape}")
    if not np.all(np.isfinite(R)):
        raise ValueError("rotation must be finite")
    if not np.allclose(R.T @ R, np.eye(3), atol=1e-6) or np.linalg.det(R) < 0:
        raise ValueError("rotation must be orthonormal with determinant +1 (columns = grid axes in the world)")
    return R


def pack_grid(grid: np.ndarray) -> str:
    """A uint8 occupancy grid as base64 of its packed bits (C order): how datasets store grids."""
    return base64.b64encode(np.packbits(np.asarray(grid, dtype=np.uint8).ravel())).decode("ascii")


def unpack_grid(text: str, size: int) -> np.ndarray:
    """Inverse of :func:`pack_grid` for a ``(size, size, size)`` grid (uint8)."""
    bits = np.unpackbits(np.frombuffer(base64.b64decode(text), dtype=np.uint8))
    if len(bits) < size**3:
        raise ValueError(f"a packed grid holds {len(bits)} cells, expected {size ** 3}")
    return bits[: size**3].reshape(size, size, size)
