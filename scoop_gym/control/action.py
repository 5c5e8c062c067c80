"""The action of ScoopGrasp-v0: a Cartesian wrist velocity in {W} and a closure command.

``a = [v_x, v_y, v_z, c] ∈ [-1, 1]^4``: wrist velocity along x_W (into the wall), y_W
(along it) and z_W (up), scaled by :data:`MAX_SPEED`, and the finger closure σ = (c + 1) / 2.
"""

from __future__ import annotations

import numpy as np

ACTION_SIZE = 4
MAX_SPEED = 0.2  # m/s, wrist speed at |a| = 1 (a cautious arm speed near a wall)


def encode_action(velocity_w, sigma: float) -> np.ndarray:
    """Action for wrist velocity ``velocity_w`` (m/s, {W}) and closure ``sigma`` ∈ [0, 1]."""
    # Scalar clipping (numpy's call overhead on 4 values is most of a controller step); same values as np.clip.
    v = [min(max(x / MAX_SPEED, -1.0), 1.0) for x in np.asarray(velocity_w, dtype=float).tolist()]
    return np.array([*v, 2.0 * min(max(float(sigma), 0.0), 1.0) - 1.0], dtype=np.float32)


def decode_action(action) -> tuple[np.ndarray, float]:
    """Wrist velocity (m/s, {W}) and closure σ of a (clipped) action."""
    # Clipped one scalar at a time: numpy.clip's call overhead is most of a step's decoding time.
    a = [min(max(x, -1.0), 1.0) for x in np.asarray(action, dtype=float).tolist()]
    return np.array(a[:3]) * MAX_SPEED, (a[3] + 1.0) / 2.0
