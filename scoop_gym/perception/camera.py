"""A simulated depth camera: its optics, where it stands, and what one capture holds (the engines capture:
``scoop_gym.sim.bullet.camera``, ``scoop_gym.sim.mujoco.render``).

Frames. The camera frame {C} follows the computer-vision (OpenCV) convention: x right, y down, z along the
optical axis (forward), origin at the optical centre. ``camera_pose`` is the 4×4 transform world ← {C}.
Pixels are indexed ``(row v, column u)`` from the top-left corner, and a point ``(x, y, z)`` of {C} is seen at
``u = fx·x/z + cx``, ``v = fy·y/z + cy`` (where TinyRenderer samples pixel ``(v, u)``, see
:meth:`DepthCamera.intrinsics`). The intrinsics are read from the OpenGL projection matrix PyBullet renders
with, and the pose from its view matrix.

Depth images hold the distance along the optical axis (z of {C}), m, with 0 where the ray hit nothing before
the far plane (Kinect's convention for "no return").
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from scoop_gym.scene.scene import SceneLayout

# Kinect v1: 640×480 depth at 57° × 43° field of view; near mode 0.4–3 m. We keep its optics and shrink the
# resolution to 120×90: at the default placement (≈0.75 m to the object) its pixels cover ≈0.65 cm on the
# object, under the 1 cm voxels of the 32³ grid over 0.32 m, so that surfaces seen at a slant (a box's top)
# voxelize without holes. 80×60 (≈1 cm pixels) left rows of empty voxels across the large box's top (769
# voxels against 942 at 120×90 and 944 at 160×120); TinyRenderer draws 120×90 in ≈5 ms, once per episode.
KINECT_VFOV_DEG = 43.0
FAR_TOLERANCE = 1e-4
"""Pixels within this fraction of the far plane count as "no return" (the cleared depth buffer
linearizes to ``far`` within ≈1e-5 m)."""


@dataclass(frozen=True)
class Intrinsics:
    """Pinhole intrinsics of a ``width``×``height`` image, pixels (OpenCV convention, see module docstring).

    Attributes:
        fx: focal length along image columns, px.
        fy: focal length along image rows, px.
        cx: principal point column, px (``width / 2`` for a centred optical axis and TinyRenderer's sampling).
        cy: principal point row, px.
        width: image columns.
        height: image rows.
    """

    fx: float
    fy: float
    cx: float
    cy: float
    width: int
    height: int

    def __post_init__(self) -> None:
        for name in ("fx", "fy", "cx", "cy"):
            value = getattr(self, name)
            if not isinstance(value, int | float) or not math.isfinite(value):
                raise ValueError(f"intrinsics: {name} must be a finite number of pixels, got {value!r}")
        if self.fx <= 0 or self.fy <= 0:
            raise ValueError(f"intrinsics: fx and fy must be > 0 px, got fx={self.fx}, fy={self.fy}")
        for name in ("width", "height"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise ValueError(f"intrinsics: {name} must be an integer >= 1, got {value!r}")

    def as_matrix(self) -> np.ndarray:
        """The 3×3 camera matrix ``K``."""
        return np.array([[self.fx, 0.0, self.cx], [0.0, self.fy, self.cy], [0.0, 0.0, 1.0]])


@dataclass(frozen=True)
class DepthCamera:
    """A depth camera's image size and optics.

    The default is a Kinect v1 (43° vertical field of view, 4:3; clipping at 0.1 and 3 m, the far end of its
    near mode's 0.4–3 m) at a reduced 120×90 resolution, chosen so that a pixel covers less than the grid's
    1 cm voxel on the object at the default placement, and surfaces voxelize without holes (≈5 ms to render).

    Args:
        width: image columns, px (1–1024).
        height: image rows, px (1–1024).
        fov_deg: vertical field of view, degrees, in (0, 180). Pixels are square.
        near: near clipping plane, m, > 0.
        far: far clipping plane, m, > ``near``; rays that hit nothing closer report depth 0.

    Raises:
        ValueError: a field is not a finite number in its range (the message names it).
    """

    width: int = 120
    height: int = 90
    fov_deg: float = KINECT_VFOV_DEG
    near: float = 0.1
    far: float = 3.0

    def __post_init__(self) -> None:
        for name in ("width", "height"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or not 1 <= value <= 1024:
                raise ValueError(f"camera: {name} must be an integer in [1, 1024] px, got {value!r}")
        for name in ("fov_deg", "near", "far"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
                raise ValueError(f"camera: {name} must be a finite number, got {value!r}")
        if not 0.0 < self.fov_deg < 180.0:
            raise ValueError(f"camera: fov_deg must be in (0, 180) degrees, got {self.fov_deg!r}")
        if self.near <= 0.0:
            raise ValueError(f"camera: near must be > 0 m, got {self.near!r}")
        if self.far <= self.near:
            raise ValueError(f"camera: far must be > near = {self.near} m, got {self.far!r}")

    @property
    def aspect(self) -> float:
        """Width over height."""
        return self.width / self.height

    def intrinsics(self, projection: Sequence[float] | None = None) -> Intrinsics:
        """Pinhole intrinsics matching the OpenGL projection matrix ``projection`` (default: this camera's).

        With ``P`` the projection and {C} coordinates (z forward, y down), normalized device coordinates are
        ``x_ndc = P00·x/z − P02`` and ``y_ndc = −P11·y/z − P12``. TinyRenderer samples each pixel at a corner,
        not its centre, and flips rows: column ``u`` samples ``x_ndc = 2u/w − 1`` and row ``v`` (from the top)
        samples ``y_ndc = 1 − 2(v + 1)/h`` (measured: with these, table points land on z = 0 to 1e-6 m, while
        pixel-centre sampling puts them 3–4 mm off). Hence ``cx = (1 − P02)·w/2`` and
        ``cy = (1 + P12)·h/2 − 1``.
        """
        if projection is None:
            f = 1.0 / math.tan(math.radians(self.fov_deg) / 2.0)
            p00, p11, p02, p12 = f / self.aspect, f, 0.0, 0.0
        else:
            P = gl_matrix(projection, "projection")
            p00, p11, p02, p12 = P[0, 0], P[1, 1], P[0, 2], P[1, 2]
        w, h = self.width, self.height
        return Intrinsics(fx=float(p00 * w / 2.0), fy=float(p11 * h / 2.0), cx=float((1.0 - p02) * w / 2.0),
                          cy=float((1.0 + p12) * h / 2.0 - 1.0), width=w, height=h)

    def linearize(self, depth_buffer: np.ndarray) -> np.ndarray:
        """Metric depth along the optical axis, m, from PyBullet's nonlinear depth buffer ``d`` ∈ [0, 1]:
        ``z = far·near / (far − (far − near)·d)``; far-plane pixels (no hit) become 0."""
        d = np.asarray(depth_buffer, dtype=np.float64)
        z = self.far * self.near / (self.far - (self.far - self.near) * d)
        z[z >= self.far * (1.0 - FAR_TOLERANCE)] = 0.0
        return z


@dataclass(frozen=True)
class DepthFrame:
    """One capture.

    Attributes:
        depth: ``(height, width)`` depth along the optical axis, m; 0 = no return.
        segmentation: ``(height, width)`` int engine body id per pixel, −1 where nothing was hit. Ground
            truth for checking a segmentation, not something a real camera gives.
        intrinsics: pinhole intrinsics of ``depth``.
        camera_pose: 4×4 world ← {C} (OpenCV axes: x right, y down, z forward), m.
        view_matrix: the OpenGL view matrix of the capture (16 floats, column-major).
        projection_matrix: the OpenGL projection matrix (16 floats, column-major).
    """

    depth: np.ndarray
    segmentation: np.ndarray
    intrinsics: Intrinsics
    camera_pose: np.ndarray
    view_matrix: tuple[float, ...]
    projection_matrix: tuple[float, ...]


def place_camera(layout: SceneLayout, distance: float = 0.6, height: float = 0.5,
                 lateral: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """Eye and target of a Kinect on a robot's shoulder facing the wall, world frame, m.

    The camera stands on the room side of the wall (−x_W), ``distance`` from the object's centre along −x_W
    (0.6 m: a shoulder-mounted sensor of an arm that reaches the wall; with ``height`` that is a range of
    0.7–0.76 m to the object's centre, inside a Kinect's near-mode range, where its 43° field of view still
    takes in the object and a wall patch wider than the 0.32 m grid), ``lateral`` m along y_W, and ``height`` m
    above the table (0.5 m: a shoulder above a table-height workspace, and above the 0.4 m wall so the camera
    looks down on the object and its top face). It looks at the object's centre: the view pitches 32–38° down
    (objects 0.25–0.07 m tall), and the image spans from the table 0.2–0.25 m in front of the object to 0.30–0.37 m
    up the wall behind it, the wall filling the upper half of the image (≈0.85 m of it in view, of the 1 m wall).

    Args:
        layout: the scene built by :func:`~scoop_gym.scene.scene.build_scene`.
        distance: horizontal distance from the object's centre to the camera, m, > 0.
        height: camera height above the table, m, > 0.
        lateral: offset along the wall (y_W), m.

    Returns:
        ``(eye, target)``, world frame, m.

    Raises:
        ValueError: a non-finite or non-positive distance or height, or a non-finite lateral offset.
    """
    for name, value in (("distance", distance), ("height", height), ("lateral", lateral)):
        if not isinstance(value, int | float) or isinstance(value, bool) or not math.isfinite(value):
            raise ValueError(f"place_camera: {name} must be a finite number of metres, got {value!r}")
    if distance <= 0.0 or height <= 0.0:
        raise ValueError(f"place_camera: distance and height must be > 0 m, got {distance!r}, {height!r}")
    centre = layout.to_wall(layout.object_position)
    centre[0] = -(layout.gap + layout.object_depth / 2.0)  # the object's middle along x_W, the wall at 0
    centre[2] = layout.object_height / 2.0
    eye = np.array([centre[0] - distance, centre[1] + lateral, height])
    return layout.from_wall(eye), layout.from_wall(centre)


def checked_point(value, name: str) -> np.ndarray:
    """``value`` as a finite 3-vector (a camera's eye, target or up, world frame); a ValueError names ``name``."""
    v = np.asarray(value, dtype=float)
    if v.shape != (3,) or not np.all(np.isfinite(v)):
        raise ValueError(f"capture: {name} must be three finite numbers (m, world), got {value!r}")
    return v


def gl_matrix(values: Sequence[float], name: str) -> np.ndarray:
    """A 4×4 matrix from OpenGL's 16 column-major floats (a view or projection matrix)."""
    m = np.asarray(values, dtype=float)
    if m.size != 16:
        raise ValueError(f"{name} matrix must have 16 entries, got {m.size}")
    return m.reshape(4, 4).T
