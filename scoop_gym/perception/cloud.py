"""Depth image → point cloud in the world frame."""

from __future__ import annotations

import numpy as np

from scoop_gym.perception.camera import Intrinsics


def valid_pixels(depth: np.ndarray) -> np.ndarray:
    """Boolean ``(height, width)`` mask of pixels with a depth return (depth > 0).

    Row-major order of its True entries is the order of :func:`depth_to_points`' rows, so ``labels[mask]``
    gives per-point labels of any per-pixel image ``labels``.

    Raises:
        ValueError: ``depth`` is not a 2-D array of finite, non-negative numbers.
    """
    d = _check_depth(depth)
    return d > 0.0


def depth_to_points(depth: np.ndarray, intrinsics: Intrinsics, camera_pose: np.ndarray) -> np.ndarray:
    """Back-project every pixel with a return into the world frame.

    Args:
        depth: ``(height, width)`` depth along the optical axis, m; 0 = no return (far plane), dropped.
        intrinsics: pinhole intrinsics of ``depth`` (OpenCV convention, see :mod:`~scoop_gym.perception.camera`).
        camera_pose: 4×4 world ← camera transform (rotation part orthonormal), m.

    Returns:
        ``(N, 3)`` float64 world points, m, one per valid pixel in row-major pixel order.

    Raises:
        ValueError: wrong shapes, non-finite or negative depths, image size differing from the intrinsics, or a
            pose that is not a finite rigid transform.
    """
    d = _check_depth(depth)
    if not isinstance(intrinsics, Intrinsics):
        raise ValueError(f"intrinsics must be an Intrinsics, got {type(intrinsics).__name__}")
    if d.shape != (intrinsics.height, intrinsics.width):
        raise ValueError(f"depth has shape {d.shape}, intrinsics describe (height, width) = "
                         f"({intrinsics.height}, {intrinsics.width})")
    T = check_pose(camera_pose, "camera_pose")
    rows, cols = np.nonzero(d > 0.0)
    z = d[rows, cols]
    cam = np.empty((z.size, 3))
    cam[:, 0] = (cols - intrinsics.cx) / intrinsics.fx * z
    cam[:, 1] = (rows - intrinsics.cy) / intrinsics.fy * z
    cam[:, 2] = z
    return cam @ T[:3, :3].T + T[:3, 3]


def check_pose(pose: np.ndarray, name: str) -> np.ndarray:
    """``pose`` as a float 4×4 rigid transform, or a ValueError naming ``name``."""
    T = np.asarray(pose, dtype=float)
    if T.shape != (4, 4):
        raise ValueError(f"{name} must be a 4×4 transform, got shape {T.shape}")
    if not np.all(np.isfinite(T)):
        raise ValueError(f"{name} must be finite")
    R = T[:3, :3]
    if not np.allclose(R.T @ R, np.eye(3), atol=1e-6) or not np.allclose(T[3], [0.0, 0.0, 0.0, 1.0]):
        raise ValueError(f"{name} must be a rigid transform (orthonormal rotation, last row 0 0 0 1)")
    return T


def _check_depth(depth: np.ndarray) -> np.ndarray:
    d = np.asarray(depth, dtype=float)
    if d.ndim != 2 or d.size == 0:
        raise ValueError(f"depth must be a non-empty 2-D (height, width) array, got shape {d.shape}")
    if not np.all(np.isfinite(d)):
        raise ValueError("depth must be finite (use 0 for pixels without a return)")
    if np.any(d < 0.0):
        raise ValueError("depth must be >= 0 m (0 = no return)")
    return d
