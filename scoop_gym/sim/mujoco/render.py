"""Images of a MuJoCo world: a depth camera by ray casting, and the env's side view.

The depth camera casts one ray per pixel (``mj_multiRay``) through the pixel the intrinsics name, so that its
frames feed the same point-cloud code as PyBullet's TinyRenderer captures (``perception/``), without an
OpenGL context. The side view for ``render_mode="rgb_array"`` is MuJoCo's off-screen renderer (EGL by default,
``MUJOCO_GL`` chooses).
"""

from __future__ import annotations

import math

import mujoco
import numpy as np


def look_at(eye, target, up) -> np.ndarray:
    """4×4 world ← {C} of a camera at ``eye`` looking at ``target`` (OpenCV axes: x right, y down, z forward)."""
    e, t, u = (np.asarray(v, dtype=float) for v in (eye, target, up))
    z = t - e
    if np.linalg.norm(z) < 1e-9:
        raise ValueError("capture: target must differ from eye")
    z /= np.linalg.norm(z)
    x = np.cross(z, u)
    if np.linalg.norm(x) < 1e-6 * max(np.linalg.norm(u), 1e-300):
        raise ValueError("capture: up must not be parallel to the viewing direction (target − eye)")
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    pose = np.eye(4)
    pose[:3, 0], pose[:3, 1], pose[:3, 2], pose[:3, 3] = x, y, z, e
    return pose


def _opengl_matrices(pose: np.ndarray, camera) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """The OpenGL view and projection matrices (16 floats, column-major) of ``pose`` and ``camera``, as PyBullet
    reports them."""
    view = np.linalg.inv(pose @ np.diag([1.0, -1.0, -1.0, 1.0]))
    f = 1.0 / math.tan(math.radians(camera.fov_deg) / 2.0)
    n, far = camera.near, camera.far
    proj = np.array([[f / camera.aspect, 0, 0, 0], [0, f, 0, 0],
                     [0, 0, (far + n) / (n - far), 2 * far * n / (n - far)], [0, 0, -1, 0]])
    return tuple(view.T.ravel().tolist()), tuple(proj.T.ravel().tolist())


def ray_depth(model, data, camera, eye, target, up=(0.0, 0.0, 1.0)):
    """One :class:`~scoop_gym.perception.camera.DepthFrame`: depth along the optical axis (m, 0 = no return
    before ``camera.far``), the MuJoCo body id per pixel (−1: nothing), the camera's intrinsics and pose."""
    from scoop_gym.perception.camera import DepthCamera, DepthFrame, checked_point

    if not isinstance(camera, DepthCamera):
        raise ValueError(f"camera must be a DepthCamera, got {type(camera).__name__}")
    e, t, u = (checked_point(v, name) for v, name in ((eye, "eye"), (target, "target"), (up, "up")))
    pose = look_at(e, t, u)
    K = camera.intrinsics()
    w, h = camera.width, camera.height
    cols, rows = np.meshgrid(np.arange(w, dtype=float), np.arange(h, dtype=float))
    rays_c = np.stack([(cols - K.cx) / K.fx, (rows - K.cy) / K.fy, np.ones_like(cols)], axis=-1).reshape(-1, 3)
    scale = np.linalg.norm(rays_c, axis=1)  # |ray| per unit of depth
    directions = (rays_c / scale[:, None]) @ pose[:3, :3].T
    n = len(directions)
    geom = np.zeros(n, dtype=np.int32)
    dist = np.zeros(n)
    mujoco.mj_multiRay(model, data, e, directions.ravel(), None, 1, -1, geom, dist, None, n, camera.far * 2.0)
    depth = np.where(geom >= 0, dist / scale, 0.0)
    hit = (geom >= 0) & (depth >= camera.near) & (depth < camera.far)
    depth = np.where(hit, depth, 0.0).reshape(h, w)
    bodies = np.where(hit, model.geom_bodyid[np.clip(geom, 0, None)], -1).astype(np.int32).reshape(h, w)
    view, projection = _opengl_matrices(pose, camera)
    return DepthFrame(depth=depth, segmentation=bodies, intrinsics=K, camera_pose=pose, view_matrix=view,
                      projection_matrix=projection)


SIDE_VIEW_EYE_W = (-0.1487, -0.4085, 0.1165)
"""The side view's eye relative to its target, m, in {W}: where PyBullet's camera of the env's view stands
(0.45 m away, yaw γc − 20°, pitch −15°, ``Sim.render_rgb``), so that both engines show the same view."""


def side_view(renderer, data, layout) -> np.ndarray:
    """The env's side view (240×320×3 uint8): along the wall, a little from the room side."""
    target = layout.from_wall([-0.07, 0.0, 0.08])
    offset = layout.wall_rotation @ np.asarray(SIDE_VIEW_EYE_W)
    distance = float(np.linalg.norm(offset))
    camera = mujoco.MjvCamera()
    camera.type = mujoco.mjtCamera.mjCAMERA_FREE
    camera.lookat[:] = target
    camera.distance = distance
    camera.azimuth = math.degrees(math.atan2(-offset[1], -offset[0]))
    camera.elevation = math.degrees(math.asin(-offset[2] / distance))
    renderer.update_scene(data, camera)
    return renderer.render().copy()
