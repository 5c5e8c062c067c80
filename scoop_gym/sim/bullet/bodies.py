"""PyBullet bodies from engine-neutral specs: the table, the wall and an object.

An object's base (link) frame is its resting frame: z up, lowest point at z = 0, footprint centred. Note that
PyBullet's ``getBasePositionAndOrientation`` reports the *inertial* frame (centre of mass); use
:func:`resting_pose` to read the base frame back.
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence

import numpy as np

from scoop_gym.objects import geometry, packed
from scoop_gym.objects.body import ROLLING_FRICTION, SPINNING_FRICTION, object_rgba, principal_inertia
from scoop_gym.objects.decomposition import (
    COLLISION_MARGIN,
    clip_hull,
    convex_parts_file,
    mesh_key,
    visual_mesh_file,
)
from scoop_gym.objects.spec import ObjectSpec
from scoop_gym.sim.bullet.client import BulletClient, pybullet
from scoop_gym.sim.bullet.vhacd import vhacd

_LYING = (0.0, math.sqrt(0.5), 0.0, math.sqrt(0.5))  # +90 deg about y: cylinder axis z -> x
WALL_RGBA = (0.8, 0.8, 0.75, 1.0)


def add_table(pb: BulletClient, friction: float) -> int:
    """A static plane at z = 0 with lateral friction ``friction``; returns its body id."""
    table = pb.createMultiBody(0.0, pb.createCollisionShape(pybullet.GEOM_PLANE))
    pb.changeDynamics(table, -1, lateralFriction=friction)
    return table


def add_wall(pb: BulletClient, half_extents, centre, yaw: float, friction: float) -> int:
    """A static box of ``half_extents`` (m) at ``centre`` (m, world) turned by ``yaw`` (rad) about z."""
    col = pb.createCollisionShape(pybullet.GEOM_BOX, halfExtents=half_extents)
    vis = pb.createVisualShape(pybullet.GEOM_BOX, halfExtents=half_extents, rgbaColor=WALL_RGBA)
    wall = pb.createMultiBody(0.0, col, vis, list(centre), pybullet.getQuaternionFromEuler([0.0, 0.0, yaw]))
    pb.changeDynamics(wall, -1, lateralFriction=friction)
    return wall


def spawn_object(
    pb: BulletClient,
    spec: ObjectSpec,
    position_xy: Sequence[float] = (0.0, 0.0),
    yaw: float = 0.0,
    cache_dir: str | os.PathLike | None = None,
) -> int:
    """Create ``spec`` as a dynamic body resting on the plane z = 0.

    Primitives use native collision shapes; bowls, mugs and concave meshes use a V-HACD decomposition
    cached in ``cache_dir``; convex meshes use their convex hull directly.

    Args:
        pb: the world's ``BulletClient`` to build in (never the global pybullet state).
        spec: the object.
        position_xy: ``(x, y)`` of the resting-frame origin in the world, m.
        yaw: rotation about the world z axis, rad.
        cache_dir: folder for decompositions (default ``$SCOOP_GYM_CACHE/vhacd``, else
            ``~/.cache/scoop_gym/vhacd``).

    Returns:
        The PyBullet body id.

    Raises:
        TypeError: ``spec`` is not an ObjectSpec.
        ValueError: non-finite or malformed position or yaw.
    """
    if not isinstance(spec, ObjectSpec):
        raise TypeError(f"spec must be an ObjectSpec, got {type(spec).__name__}")
    xy = np.asarray(position_xy, dtype=float)
    if xy.shape != (2,) or not np.all(np.isfinite(xy)):
        raise ValueError(f"position_xy must be two finite numbers (m), got {position_xy!r}")
    if not math.isfinite(float(yaw)):
        raise ValueError(f"yaw must be finite (rad), got {yaw!r}")
    moments, axes = principal_inertia(spec.inertia)
    body = pb.createMultiBody(
        baseMass=spec.mass,
        baseCollisionShapeIndex=_collision_shape(pb, spec, cache_dir),
        baseVisualShapeIndex=_visual_shape(pb, spec, cache_dir),
        basePosition=(float(xy[0]), float(xy[1]), 0.0),
        baseOrientation=pb.getQuaternionFromEuler((0.0, 0.0, float(yaw))),
        baseInertialFramePosition=spec.com.tolist(),
        baseInertialFrameOrientation=axes,
    )
    pb.changeDynamics(
        body,
        -1,
        lateralFriction=spec.friction,
        rollingFriction=ROLLING_FRICTION,
        spinningFriction=SPINNING_FRICTION,
        restitution=0.0,
        localInertiaDiagonal=moments,
    )
    if spec.shape in ("bowl", "mug", "mesh"):
        pb.changeDynamics(body, -1, collisionMargin=COLLISION_MARGIN)
    return body


def resting_pose(pb: BulletClient, body: int) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """World pose ``(position, quaternion xyzw)`` of a body's base frame (= the object's resting frame)."""
    com_pos, com_orn = pb.getBasePositionAndOrientation(body)
    local_pos, local_orn = pb.getDynamicsInfo(body, -1)[3:5]
    inv_pos, inv_orn = pb.invertTransform(local_pos, local_orn)
    return pb.multiplyTransforms(com_pos, com_orn, inv_pos, inv_orn)


def world_hull_points(pb: BulletClient, body: int, spec: ObjectSpec) -> np.ndarray:
    """The spec's hull points at the body's current pose, ``(N, 3)`` in the world frame, m."""
    pos, orn = resting_pose(pb, body)
    rot = np.asarray(pb.getMatrixFromQuaternion(orn), dtype=float).reshape(3, 3)
    return spec.hull_points() @ rot.T + np.asarray(pos)


def _collision_shape(pb: BulletClient, spec: ObjectSpec, cache_dir: str | os.PathLike | None) -> int:
    p = spec.params
    if spec.shape == "sphere":
        return pb.createCollisionShape(
            pb.GEOM_SPHERE, radius=p["radius"], collisionFramePosition=spec.com.tolist()
        )
    if spec.shape == "cylinder":
        orn = _LYING if p["pose"] == "lying" else (0.0, 0.0, 0.0, 1.0)
        return pb.createCollisionShape(
            pb.GEOM_CYLINDER,
            radius=p["radius"],
            height=p["height"],
            collisionFramePosition=spec.com.tolist(),
            collisionFrameOrientation=orn,
        )
    if spec.shape == "box":
        half = [s / 2.0 for s in p["size"]]
        return pb.createCollisionShape(
            pb.GEOM_BOX, halfExtents=half, collisionFramePosition=spec.com.tolist()
        )
    # Meshes: convex hulls that Bullet inflates by COLLISION_MARGIN, hence clipped to the shrunk bounding box.
    solid = geometry.shape_mesh(spec.shape, p)
    if not spec.is_concave:  # convex mesh: PyBullet builds the hull of the given vertices
        hull = packed.packed_hull(mesh_key(solid))  # shipped for built-in objects (objects.packed)
        if hull is None:
            hull = clip_hull(spec.hull_points(), spec.bounds).vertices
        return pb.createCollisionShape(pb.GEOM_MESH, vertices=hull.tolist())
    parts = convex_parts_file(solid, vhacd, cache_dir)
    # flags=0: PyBullet makes one convex hull per `o` group of the OBJ (a compound), which a dynamic body
    # needs; GEOM_FORCE_CONCAVE_TRIMESH would give a static-only triangle mesh.
    return pb.createCollisionShape(pb.GEOM_MESH, fileName=str(parts), meshScale=[1.0, 1.0, 1.0], flags=0)


def _visual_shape(pb: BulletClient, spec: ObjectSpec, cache_dir=None) -> int:
    p, rgba = spec.params, object_rgba(spec)
    if spec.shape == "sphere":
        return pb.createVisualShape(
            pb.GEOM_SPHERE, radius=p["radius"], visualFramePosition=spec.com.tolist(), rgbaColor=rgba
        )
    if spec.shape == "cylinder":
        orn = _LYING if p["pose"] == "lying" else (0.0, 0.0, 0.0, 1.0)
        return pb.createVisualShape(
            pb.GEOM_CYLINDER,
            radius=p["radius"],
            length=p["height"],
            visualFramePosition=spec.com.tolist(),
            visualFrameOrientation=orn,
            rgbaColor=rgba,
        )
    if spec.shape == "box":
        half = [s / 2.0 for s in p["size"]]
        return pb.createVisualShape(
            pb.GEOM_BOX, halfExtents=half, visualFramePosition=spec.com.tolist(), rgbaColor=rgba
        )
    # From a cached file: vertex-list visual meshes leak in PyBullet (decomposition.visual_mesh_file).
    path = visual_mesh_file(geometry.shape_mesh(spec.shape, p), cache_dir)
    return pb.createVisualShape(pb.GEOM_MESH, fileName=str(path), rgbaColor=rgba)
