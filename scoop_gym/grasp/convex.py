"""A convex polytope as half-spaces: the object's shape for the quasi-static evaluator.

The object is its convex hull (fingers and a plate touch an object from outside, so a hull
is what they feel, except inside a bowl's or mug's opening, which a top grasp does not
reach). The polytope is ``{p : A p + d ≤ 0}`` with unit outward facet normals ``A``.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import ConvexHull

MAX_HULL_POINTS = 80  # hull vertices kept (farthest-point subsample): bounds the facet count


def _farthest_points(points: np.ndarray, k: int) -> np.ndarray:
    """A deterministic farthest-point subsample of ``k`` of ``points``, keeping the extremes."""
    chosen = [int(np.argmax(points[:, 2]))]
    dist = np.linalg.norm(points - points[chosen[0]], axis=1)
    for _ in range(k - 1):
        i = int(np.argmax(dist))
        chosen.append(i)
        dist = np.minimum(dist, np.linalg.norm(points - points[i], axis=1))
    return points[np.sort(chosen)]


class ConvexBody:
    """Half-space form of the convex hull of ``points`` (N, 3), m.

    Coplanar facets of the hull's triangulation are merged, so a box has 6 planes.
    """

    def __init__(self, points: np.ndarray, max_points: int = MAX_HULL_POINTS):
        pts = np.asarray(points, dtype=float)
        hull = ConvexHull(pts)
        vertices = pts[hull.vertices]
        if len(vertices) > max_points:
            vertices = _farthest_points(vertices, max_points)
            hull = ConvexHull(vertices)
            vertices = vertices[hull.vertices]
        planes = np.unique(np.round(hull.equations, 9), axis=0)
        self.normals = planes[:, :3] / np.linalg.norm(planes[:, :3], axis=1, keepdims=True)
        self.offsets = planes[:, 3]
        self.vertices = vertices
        lo, hi = vertices.min(axis=0), vertices.max(axis=0)
        self.center = (lo + hi) / 2
        self.radius = float(np.linalg.norm(vertices - self.center, axis=1).max())

    def signed_distance(self, p: np.ndarray, reach: float = 0.02) -> np.ndarray:
        """``max_i (A_i p + d_i)`` for points ``p`` (..., 3), m, where it is below ``reach``.

        Exact depth (negative) inside; outside a lower bound on the distance that is exact
        off a facet's interior and only underestimates near edges and corners. Points more
        than ``reach`` outside the bounding sphere get their distance to that sphere (also a
        lower bound, and above ``reach``): only points near the body need the facets.
        """
        flat = np.ascontiguousarray(p).reshape(-1, 3)
        offset = flat - self.center
        out = np.sqrt(np.einsum("ij,ij->i", offset, offset)) - self.radius
        near = out <= reach
        if near.any():
            values = flat[near] @ self.normals.T
            values += self.offsets
            out[near] = values.max(axis=1)
        return out.reshape(p.shape[:-1])

    def nearest_facet(self, p: np.ndarray) -> int:
        """Index of the facet whose plane is farthest out at the point ``p`` (3,): its outward normal."""
        return int(np.argmax(self.normals @ p + self.offsets))

    def ray_entry(self, origins: np.ndarray, direction: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Where rays ``origins + t · direction`` (origins (m, 3), one unit direction) enter the body.

        Returns:
            ``(t (m,), hit (m,))``: the entry parameter in m (negative when the origin is inside)
            and whether the ray meets the body at all (for t in (-inf, inf)).
        """
        along = self.normals @ direction  # (F,)
        start = origins @ self.normals.T + self.offsets  # (m, F): A p + d
        entering = along < -1e-12
        leaving = along > 1e-12
        parallel = ~entering & ~leaving
        # Each facet class on its own columns (no division by the parallel facets' ~0, fewer elements).
        t_in = (-start[:, entering] / along[entering]).max(axis=1, initial=-np.inf)
        t_out = (-start[:, leaving] / along[leaving]).min(axis=1, initial=np.inf)
        hit = t_in <= t_out
        if parallel.any():
            hit &= ~np.any(start[:, parallel] > 0, axis=1)
        return t_in, hit

    def top_height(self, xy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Height of the body's upper surface above points ``xy`` (m, 2), and whether it is above them."""
        origins = np.empty((len(xy), 3))
        origins[:, :2], origins[:, 2] = xy, 1e3
        t, hit = self.ray_entry(origins, np.array([0.0, 0.0, -1.0]))
        return 1e3 - t, hit
