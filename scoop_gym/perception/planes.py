"""Seeded RANSAC plane fitting, and the vision step's scene segmentation: table, wall, object.

:func:`segment_scene` follows the source's vision step: fit the table (the dominant plane with a near-vertical
normal) and remove it; fit the wall (the dominant remaining plane with a near-horizontal normal) and keep only
the wall points near the object; what remains above the table and in front of the wall is the object.
Everything is numpy (plus :func:`scipy.ndimage.label` for the object's connected component), and every random
draw comes from the caller's ``np.random.Generator``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import ndimage

PLANE_THRESHOLD = 0.004
"""Inlier distance to a plane, m. TinyRenderer depth is exact to well under 1 mm at 1 m; 4 mm keeps the
inliers of a flat surface and loses only the lowest 4 mm of an object resting on the table."""

RANSAC_ITERATIONS = 128
"""Plane hypotheses per fit. With an inlier fraction of 0.4 (the smaller of table and wall in the default
view), the chance that no triple is all inliers is (1 − 0.4³)^128 ≈ 2e-4; the constraint on the normal rejects
most mixed triples before they are scored."""

SCORE_POINTS = 1024
"""Hypotheses are scored on at most this many points (drawn once per fit); the winner is refined on all."""

NORMAL_TOLERANCE_DEG = 15.0
"""How far from vertical (table) or horizontal (wall) a normal may be, degrees."""

WALL_RADIUS = 0.20
"""Wall points are kept within this distance of the object cluster's centroid, measured along the wall (from the
centroid's projection on the wall plane), m: the patch behind the object, as large as the wall's side of the
0.32 m grid (±0.16 m along the wall), dropping the wall far to the sides, which carries nothing about the pose."""

CLUSTER_CELL = 0.02
"""Cell size of the connected-component step that isolates the object, m (two 1 cm pixels)."""

SUPPORT_TOLERANCE = 0.02
"""A cluster counts as resting on the table if its lowest point is within this height, m."""


@dataclass(frozen=True)
class Plane:
    """The plane ``normal · p + offset = 0`` (unit ``normal``), world frame, m."""

    normal: np.ndarray
    offset: float

    def distance(self, points: np.ndarray) -> np.ndarray:
        """Signed distances of ``(N, 3)`` points, m (positive on the side ``normal`` points to)."""
        return np.asarray(points, dtype=float) @ self.normal + self.offset

    def flipped(self) -> Plane:
        """The same plane with the opposite normal."""
        return Plane(-self.normal, -self.offset)

    def project(self, point: np.ndarray) -> np.ndarray:
        """The foot of the perpendicular from ``point`` (3,) on the plane."""
        p = np.asarray(point, dtype=float)
        return p - self.distance(p) * self.normal


@dataclass(frozen=True)
class Segmentation:
    """The result of :func:`segment_scene`; masks index the input points.

    Attributes:
        object_points: ``(No, 3)`` points of the object cluster, m.
        wall_points: ``(Nw, 3)`` wall points within ``wall_radius`` of the object centroid's foot on the wall, m.
        wall_normal: unit normal of the wall, pointing from the object into the wall.
        table_normal: unit normal of the table, pointing up (toward the object).
        wall_plane: the wall plane, normal = ``wall_normal``.
        table_plane: the table plane, normal = ``table_normal``.
        object_mask: which input points are the object.
        wall_mask: which input points are the kept wall points.
        table_mask: which input points are table inliers.
    """

    object_points: np.ndarray
    wall_points: np.ndarray
    wall_normal: np.ndarray
    table_normal: np.ndarray
    wall_plane: Plane
    table_plane: Plane
    object_mask: np.ndarray
    wall_mask: np.ndarray
    table_mask: np.ndarray


def fit_plane(points: np.ndarray) -> Plane:
    """Least-squares plane through ``(N ≥ 3, 3)`` points (the smallest principal axis is the normal).

    Raises:
        ValueError: fewer than 3 points, non-finite points, or points on a line.
    """
    p = check_points(points, "points")
    if len(p) < 3:
        raise ValueError(f"fit_plane needs at least 3 points, got {len(p)}")
    centroid = p.mean(axis=0)
    q = p - centroid
    eigenvalues, eigenvectors = np.linalg.eigh(q.T @ q)  # ascending; 3×3, cheaper than an SVD of N×3
    if eigenvalues[1] <= 1e-12 * max(eigenvalues[2], 1e-300):
        raise ValueError("fit_plane: the points are collinear (no unique plane)")
    normal = eigenvectors[:, 0] / np.linalg.norm(eigenvectors[:, 0])
    return Plane(normal, float(-normal @ centroid))


def ransac_plane(points: np.ndarray, rng: np.random.Generator, threshold: float = PLANE_THRESHOLD,
                 iterations: int = RANSAC_ITERATIONS, axis: np.ndarray | None = None,
                 angle_range: tuple[float, float] = (0.0, 90.0)) -> tuple[Plane, np.ndarray]:
    """The plane with the most inliers among random 3-point hypotheses, refined by least squares.

    Args:
        points: ``(N, 3)`` finite points, m.
        rng: the generator all draws come from (same generator state → same plane).
        threshold: inlier distance, m, > 0.
        iterations: number of 3-point hypotheses, ≥ 1.
        axis: with ``angle_range``, a constraint on the normal: the unsigned angle between normal and ``axis``
            must lie in ``angle_range`` (degrees, within [0, 90]). None: any plane.
        angle_range: ``(min_deg, max_deg)``; e.g. ``(0, 15)`` about ``up`` for a table, ``(75, 90)`` for a wall.

    Returns:
        ``(plane, inliers)``: the refined plane (normal sign arbitrary) and the boolean inlier mask.

    Raises:
        ValueError: bad arguments, fewer than 3 points, or no hypothesis meets the constraint.
    """
    p = check_points(points, "points")
    if not isinstance(rng, np.random.Generator):
        raise ValueError(f"rng must be a numpy.random.Generator, got {type(rng).__name__}")
    if not isinstance(threshold, int | float) or not math.isfinite(threshold) or threshold <= 0:
        raise ValueError(f"threshold must be a finite distance > 0 m, got {threshold!r}")
    if isinstance(iterations, bool) or not isinstance(iterations, int | np.integer) or iterations < 1:
        raise ValueError(f"iterations must be an integer >= 1, got {iterations!r}")
    lo, hi = (float(a) for a in angle_range)
    if not 0.0 <= lo <= hi <= 90.0:
        raise ValueError(f"angle_range must satisfy 0 <= min <= max <= 90 degrees, got {angle_range!r}")
    if axis is not None:
        axis = check_direction(axis, "axis")
    if len(p) < 3:
        raise ValueError(f"RANSAC needs at least 3 points, got {len(p)}")

    def admissible(normals: np.ndarray) -> np.ndarray:
        if axis is None:
            return np.ones(len(normals), dtype=bool)
        cos = np.clip(np.abs(normals @ axis), 0.0, 1.0)
        return (cos <= math.cos(math.radians(lo)) + 1e-12) & (cos >= math.cos(math.radians(hi)) - 1e-12)

    triples = p[rng.integers(0, len(p), size=(int(iterations), 3))]
    normals = np.cross(triples[:, 1] - triples[:, 0], triples[:, 2] - triples[:, 0])
    norms = np.linalg.norm(normals, axis=1)
    keep = norms > 1e-12
    normals = normals[keep] / norms[keep, None]
    anchors = triples[keep, 0]
    keep = admissible(normals)
    normals, anchors = normals[keep], anchors[keep]
    if len(normals) == 0:
        raise ValueError("RANSAC found no plane hypothesis meeting the normal constraint")
    offsets = -np.einsum("ij,ij->i", normals, anchors)
    # Score every hypothesis on the same random subset: the inlier fraction of 1024 points is within ±3 %
    # (2σ) of the full cloud's, enough to tell the dominant plane, at a fraction of the cost.
    sample = p if len(p) <= SCORE_POINTS else p[rng.choice(len(p), SCORE_POINTS, replace=False)]
    counts = (np.abs(sample @ normals.T + offsets) < threshold).sum(axis=0)
    best = int(np.argmax(counts))  # first maximum: deterministic
    plane = Plane(normals[best], float(offsets[best]))
    inliers = np.abs(plane.distance(p)) < threshold
    for _ in range(2):  # least-squares refinement on the inliers, kept only if it stays admissible
        try:
            refined = fit_plane(p[inliers])
        except ValueError:
            break
        if not admissible(refined.normal[None])[0]:
            break
        refined_inliers = np.abs(refined.distance(p)) < threshold
        if refined_inliers.sum() < inliers.sum():
            break
        plane, inliers = refined, refined_inliers
    return plane, inliers


def segment_scene(points: np.ndarray, rng: np.random.Generator, up: np.ndarray = (0.0, 0.0, 1.0),
                  viewpoint: np.ndarray | None = None, threshold: float = PLANE_THRESHOLD,
                  wall_radius: float = WALL_RADIUS, iterations: int = RANSAC_ITERATIONS) -> Segmentation:
    """Split a scene cloud into table, wall (near the object) and object.

    1. Table: RANSAC plane with normal within 15° of ``up`` (the dominant horizontal surface); its inliers
       are removed, and so is everything below it.
    2. Wall: RANSAC plane with normal within 15° of horizontal among the remaining points. Its normal is
       turned to point away from ``viewpoint`` (the camera stands on the room side), or, without a viewpoint,
       away from the majority of the points left off both planes (the object stands in front of the wall).
    3. Object: the points more than ``threshold`` above the table and in front of the wall (off its plane, on
       the room side: the wall's top and end faces lie behind its face and drop out), reduced to the largest
       2 cm-connected cluster resting on the table (lowest point within 2 cm of it), so that stray surfaces —
       a hand hovering above — are not taken for the object.
    4. Wall points: wall inliers within ``wall_radius`` of the foot of the perpendicular from the object
       cluster's centroid on the wall (a disc on the wall behind the object, whatever the object's depth).

    Args:
        points: ``(N, 3)`` finite world points, m.
        rng: the generator RANSAC draws from.
        up: the world's up direction (gravity is known to a robot).
        viewpoint: the camera position, world frame, m, or None.
        threshold: plane inlier distance, m.
        wall_radius: radius of the kept wall disc behind the object's centroid, m, > 0.
        iterations: RANSAC hypotheses per plane.

    Returns:
        The :class:`Segmentation`.

    Raises:
        ValueError: bad inputs, no table or wall plane found, or no object points left.
    """
    p = check_points(points, "points")
    up = check_direction(up, "up")
    if not isinstance(wall_radius, int | float) or not math.isfinite(wall_radius) or wall_radius <= 0:
        raise ValueError(f"wall_radius must be a finite distance > 0 m, got {wall_radius!r}")
    if viewpoint is not None:
        viewpoint = np.asarray(viewpoint, dtype=float)
        if viewpoint.shape != (3,) or not np.all(np.isfinite(viewpoint)):
            raise ValueError(f"viewpoint must be three finite numbers (m, world), got {viewpoint!r}")
    if len(p) < 6:
        raise ValueError(f"segment_scene needs at least 6 points (two planes), got {len(p)}")
    tol = NORMAL_TOLERANCE_DEG

    table, table_mask = ransac_plane(p, rng, threshold, iterations, axis=up, angle_range=(0.0, tol))
    if table.normal @ up < 0:
        table = table.flipped()
    height = table.distance(p)
    above = ~table_mask & (height > 0.0)
    rest = np.flatnonzero(above)
    if len(rest) < 3:
        raise ValueError("segment_scene: no points left above the table to fit a wall to")
    wall, wall_in_rest = ransac_plane(p[rest], rng, threshold, iterations, axis=up, angle_range=(90.0 - tol, 90.0))
    wall_inliers = np.zeros(len(p), dtype=bool)
    wall_inliers[rest[wall_in_rest]] = True
    signed = wall.distance(p)
    candidates = above & ~wall_inliers & (height > threshold)
    if viewpoint is not None:
        facing_camera = wall.distance(viewpoint) < 0.0
    else:
        facing_camera = np.count_nonzero(signed[candidates] < 0.0) >= np.count_nonzero(signed[candidates] > 0.0)
    if not facing_camera:
        wall = wall.flipped()
        signed = -signed
    candidates &= signed < -threshold
    object_mask = _resting_cluster(p, candidates, height)
    if not object_mask.any():
        raise ValueError("segment_scene: no object points found above the table in front of the wall")
    foot = wall.project(p[object_mask].mean(axis=0))
    wall_mask = wall_inliers & (np.linalg.norm(p - foot, axis=1) < wall_radius)
    return Segmentation(object_points=p[object_mask], wall_points=p[wall_mask], wall_normal=wall.normal,
                        table_normal=table.normal, wall_plane=wall, table_plane=table, object_mask=object_mask,
                        wall_mask=wall_mask, table_mask=table_mask)


def _resting_cluster(points: np.ndarray, candidates: np.ndarray, height: np.ndarray) -> np.ndarray:
    """Mask of the largest 26-connected cluster (cells of ``CLUSTER_CELL``) among ``candidates`` whose lowest
    point is within ``SUPPORT_TOLERANCE`` of the table; the largest cluster overall if none rests on it."""
    index = np.flatnonzero(candidates)
    out = np.zeros(len(points), dtype=bool)
    if len(index) == 0:
        return out
    cells = np.floor(points[index] / CLUSTER_CELL).astype(np.int64)
    cells -= cells.min(axis=0)
    grid = np.zeros(cells.max(axis=0) + 1, dtype=bool)
    grid[tuple(cells.T)] = True
    labels, n = ndimage.label(grid, structure=np.ones((3, 3, 3), dtype=bool))
    point_labels = labels[tuple(cells.T)]
    sizes = np.bincount(point_labels, minlength=n + 1)
    lowest = np.full(n + 1, np.inf)
    np.minimum.at(lowest, point_labels, height[index])
    resting = lowest <= SUPPORT_TOLERANCE
    resting[0] = False
    pool = np.flatnonzero(resting) if resting.any() else np.arange(1, n + 1)
    best = pool[np.argmax(sizes[pool])]
    out[index[point_labels == best]] = True
    return out


def check_points(points: np.ndarray, name: str) -> np.ndarray:
    """``points`` as a float ``(N, 3)`` finite array, or a ValueError naming ``name``."""
    p = np.asarray(points, dtype=float)
    if p.ndim != 2 or p.shape[1] != 3:
        raise ValueError(f"{name} must be an (N, 3) array of points, got shape {p.shape}")
    if not np.all(np.isfinite(p)):
        raise ValueError(f"{name} must be finite")
    return p


def check_direction(vector: np.ndarray, name: str) -> np.ndarray:
    """``vector`` as a unit (3,) float array, or a ValueError naming ``name``."""
    v = np.asarray(vector, dtype=float)
    if v.shape != (3,) or not np.all(np.isfinite(v)):
        raise ValueError(f"{name} must be three finite numbers, got {vector!r}")
    norm = float(np.linalg.norm(v))
    if norm < 1e-12:
        raise ValueError(f"{name} must not be the zero vector")
    return v / norm
