"""One depth capture of a PyBullet world with its headless TinyRenderer (the env's camera,
:mod:`scoop_gym.perception.camera` says what it is and where it stands)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from scoop_gym.perception.camera import DepthCamera, DepthFrame, checked_point, gl_matrix
from scoop_gym.sim.bullet.client import BulletClient, pybullet


def projection_matrix(pb: BulletClient, camera: DepthCamera) -> tuple[float, ...]:
    """PyBullet's OpenGL projection matrix of ``camera`` (16 floats, column-major)."""
    return tuple(pb.computeProjectionMatrixFOV(float(camera.fov_deg), camera.aspect, float(camera.near),
                                               float(camera.far)))


def capture(pb: BulletClient, camera: DepthCamera, eye: Sequence[float], target: Sequence[float],
            up: Sequence[float] = (0.0, 0.0, 1.0)) -> DepthFrame:
    """Render one depth image with PyBullet's headless TinyRenderer.

    Args:
        pb: the world's ``BulletClient``, never the global connection.
        camera: image size and optics.
        eye: camera position, world frame, m.
        target: a point on the optical axis, world frame, m (≠ ``eye``).
        up: world direction that appears up in the image (not parallel to ``target − eye``).

    Returns:
        The depth image (m, 0 = no return), segmentation mask, intrinsics and camera pose.

    Raises:
        ValueError: ``eye``, ``target`` or ``up`` are not finite 3-vectors, or the view is degenerate.
    """
    if not isinstance(camera, DepthCamera):
        raise ValueError(f"camera must be a DepthCamera, got {type(camera).__name__}")
    e, t, u = (checked_point(v, name) for v, name in ((eye, "eye"), (target, "target"), (up, "up")))
    forward = t - e
    if np.linalg.norm(forward) < 1e-9:
        raise ValueError("capture: target must differ from eye")
    if np.linalg.norm(np.cross(forward / np.linalg.norm(forward), u)) < 1e-6 * max(np.linalg.norm(u), 1e-300):
        raise ValueError("capture: up must not be parallel to the viewing direction (target − eye)")
    view = tuple(pb.computeViewMatrix(e.tolist(), t.tolist(), u.tolist()))
    projection = projection_matrix(pb, camera)
    w, h = camera.width, camera.height
    _, _, _, depth_buffer, seg = pb.getCameraImage(w, h, view, projection, shadow=0,
                                                          renderer=pybullet.ER_TINY_RENDERER)
    depth = camera.linearize(np.asarray(depth_buffer, dtype=np.float64).reshape(h, w))
    segmentation = np.asarray(seg, dtype=np.int32).reshape(h, w)
    # view = world → OpenGL eye frame (x right, y up, z backward); {C} flips y and z.
    pose = np.linalg.inv(gl_matrix(view, "view")) @ np.diag([1.0, -1.0, -1.0, 1.0])
    return DepthFrame(depth=depth, segmentation=segmentation, intrinsics=camera.intrinsics(projection),
                      camera_pose=pose, view_matrix=view, projection_matrix=projection)
