"""How far each hand's fingers reach toward the plate as they close (docs/experiments.md, docs/design.md).

    python scripts/closed_reach.py

For each finger of each hand, along the free closure ``q = σ·q_closed`` (σ from 0 to 1 in steps of 0.01), the
farthest point of its capsules along x_H (toward the plate: a scoop's face sits at δx, OS's at 50 mm) and where
the fully closed fingertip ends, from the evaluator's forward kinematics (``hands.kinematics.finger_chains``, which
``tests/test_hand_geometry.py`` checks against both engines to 1 mm).
"""

from __future__ import annotations

import sys

import numpy as np


def main() -> int:
    from scoop_gym.hands import get_hand
    from scoop_gym.hands.kinematics import finger_chains

    for hand in ("ssg", "softhand"):
        for chain in finger_chains(get_hand(hand)):
            reach, at = -np.inf, 0.0
            for sigma in np.linspace(0.0, 1.0, 101):
                points, _, radii = chain.phalanx_points(np.asarray(chain.closed)[None] * sigma)
                x = float((points[0, :, 0] + radii).max())
                if x > reach:
                    reach, at = x, float(sigma)
            tip = chain.phalanx_points(np.asarray(chain.closed)[None])[0][0, -1]
            print(f"{hand:8s} {chain.name:8s} farthest x_H {1e3 * reach:6.1f} mm (at σ {at:.2f}); closed tip at "
                  f"x {1e3 * tip[0]:.1f}, y {1e3 * tip[1]:.1f}, z {1e3 * tip[2]:.1f} mm")
    return 0


if __name__ == "__main__":
    sys.exit(main())
