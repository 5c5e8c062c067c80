"""The vision step: a simulated depth camera, point clouds, plane segmentation and the selector's voxel grid.

One job per module:

- :mod:`~scoop_gym.perception.camera`: :class:`DepthCamera`, :func:`place_camera`, :class:`DepthFrame` (the engines
  capture frames: ``World.capture_depth``).
- :mod:`~scoop_gym.perception.cloud`: :func:`depth_to_points`.
- :mod:`~scoop_gym.perception.planes`: seeded RANSAC (:func:`ransac_plane`) and :func:`segment_scene`.
- :mod:`~scoop_gym.perception.voxels`: :func:`voxelize` and :func:`scene_grid`.

:func:`observe_voxels` runs them in order on one depth frame. Nothing here touches a world: the env captures the
frame (``world.capture_depth(camera, *place_camera(layout))``) and hands it over.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from scoop_gym.perception.camera import DepthCamera, DepthFrame, Intrinsics, place_camera
from scoop_gym.perception.cloud import depth_to_points, valid_pixels
from scoop_gym.perception.planes import Plane, Segmentation, fit_plane, ransac_plane, segment_scene
from scoop_gym.perception.voxels import GRID_EXTENT, GRID_SIZE, SceneGrid, grid_frame, scene_grid, voxelize


@dataclass(frozen=True)
class VoxelObservation:
    """What :func:`observe_voxels` saw.

    Attributes:
        grid: ``(32, 32, 32)`` uint8 occupancy of object and wall, in the frame of ``grid_origin`` and
            ``grid_rotation`` (x into the wall, z up).
        object_points: ``(No, 3)`` segmented object points, world frame, m.
        wall_points: ``(Nw, 3)`` wall points near the object, world frame, m.
        wall_normal: estimated wall normal, from the object into the wall.
        table_normal: estimated table normal, up.
        grid_origin: grid centre, world frame, m.
        grid_rotation: 3×3, columns = grid axes in the world.
        frame: the depth capture (depth, ground-truth segmentation mask, intrinsics, pose).
        segmentation: the full :class:`Segmentation` (planes and per-point masks over the cloud).
        timings: seconds spent in ``cloud``, ``segment`` and ``voxelize``.
    """

    grid: np.ndarray
    object_points: np.ndarray
    wall_points: np.ndarray
    wall_normal: np.ndarray
    table_normal: np.ndarray
    grid_origin: np.ndarray
    grid_rotation: np.ndarray
    frame: DepthFrame
    segmentation: Segmentation
    timings: dict[str, float]


def observe_voxels(frame: DepthFrame, viewpoint, rng: np.random.Generator) -> VoxelObservation:
    """Back-project one depth frame, segment it, voxelize object and wall.

    The frame should be captured before the hand moves into view (a hand hovering above the object is not
    taken for it — the object must rest on the table — but may occlude it).

    Args:
        frame: the depth capture (``World.capture_depth`` of the camera :func:`place_camera` placed).
        viewpoint: the camera's eye, m (world): RANSAC orients the planes' normals toward it.
        rng: the generator RANSAC draws from (e.g. one seeded from the env's ``np_random``).

    Returns:
        The :class:`VoxelObservation`; its timings are ``cloud``, ``segment`` and ``voxelize``, s.

    Raises:
        ValueError: the frame gives no table, wall or object in view.
    """
    t1 = time.perf_counter()
    points = depth_to_points(frame.depth, frame.intrinsics, frame.camera_pose)
    t2 = time.perf_counter()
    seg = segment_scene(points, rng, viewpoint=np.asarray(viewpoint, dtype=float))
    t3 = time.perf_counter()
    grid = scene_grid(seg.object_points, seg.wall_points, seg.wall_normal, up=seg.table_normal,
                      floor=-seg.table_plane.offset)
    t4 = time.perf_counter()
    return VoxelObservation(grid=grid.grid, object_points=seg.object_points, wall_points=seg.wall_points,
                            wall_normal=seg.wall_normal, table_normal=seg.table_normal, grid_origin=grid.origin,
                            grid_rotation=grid.rotation, frame=frame, segmentation=seg,
                            timings={"cloud": t2 - t1, "segment": t3 - t2, "voxelize": t4 - t3})


__all__ = [
    "GRID_EXTENT",
    "GRID_SIZE",
    "DepthCamera",
    "DepthFrame",
    "Intrinsics",
    "Plane",
    "SceneGrid",
    "Segmentation",
    "VoxelObservation",
    "depth_to_points",
    "fit_plane",
    "grid_frame",
    "observe_voxels",
    "place_camera",
    "ransac_plane",
    "scene_grid",
    "segment_scene",
    "valid_pixels",
    "voxelize",
]
