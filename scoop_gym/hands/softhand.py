"""The Pisa/IIT SoftHand: five compliant fingers driven by one adaptive synergy.

19 joints as in the real hand: index, middle, ring and little finger each have an
abduction joint (a passive spring) and three flexion joints; the thumb has three. In a
top grasp the palm faces down, the four fingers point away from the scoop side (−x_H)
and curl down and back toward the scoop; the thumb sits on the −y_H side and curls across
under the palm. The scoop is mounted by an adapter on the palm's +x_H side.
Dimensions from the SoftHand's human-sized design (~0.5 kg with the adapter; index
45/25/20 mm phalanges) in docs/modelling.md.
"""

from __future__ import annotations

import math

from scoop_gym.hands.base import FingerSpec, HandSpec, JointSpec


def _finger(length_scale: float, torque_scale: float = 1.0) -> tuple[JointSpec, ...]:
    s, k = length_scale, torque_scale
    # Synergy reference: the distal joints close less than the proximal ones, as on the real hand.
    return (
        JointSpec(0.0, 0.018, 0.016, 0.002, axis=(1.0, 0.0, 0.0), lower=-0.15, upper=0.15, max_torque=0.2,
                  passive=True),
        JointSpec(0.045 * s, 0.018, 0.016, 0.012, closed=1.0, lower=-0.1, upper=1.6, max_torque=0.45 * k),
        JointSpec(0.026 * s, 0.017, 0.015, 0.007, closed=1.0, lower=-0.1, upper=1.6, max_torque=0.33 * k),
        JointSpec(0.021 * s, 0.016, 0.014, 0.005, closed=0.8, lower=-0.1, upper=1.6, max_torque=0.22 * k),
    )


_THUMB = (
    JointSpec(0.040, 0.020, 0.018, 0.014, axis=(1.0, 0.0, 0.0), closed=-0.9, lower=-1.4, upper=0.1,
              max_torque=0.30),
    JointSpec(0.030, 0.019, 0.016, 0.008, axis=(1.0, 0.0, 0.0), closed=-0.8, lower=-1.4, upper=0.1,
              max_torque=0.22),
    JointSpec(0.024, 0.018, 0.015, 0.006, axis=(1.0, 0.0, 0.0), closed=-0.6, lower=-1.4, upper=0.1,
              max_torque=0.15),
)

# Open fingers point outward (−x_H), 0.5 rad below the palm plane: pitch −(π/2 − 0.5). Fully
# closed, the fingertips come back under the palm near x_H ≈ 0, ~50 mm below it.
_OPEN_PITCH = -(math.pi / 2 - 0.5)

SOFTHAND = HandSpec(
    name="softhand",
    palm_size=(0.075, 0.085, 0.030),
    palm_mass=0.36,
    palm_center_x=-0.0075,
    fingers=(
        FingerSpec("index", base=(-0.045, 0.029, 0.004), base_rpy=(0.0, _OPEN_PITCH, 0.0), joints=_finger(1.0)),
        FingerSpec("middle", base=(-0.045, 0.010, 0.004), base_rpy=(0.0, _OPEN_PITCH, 0.0),
                   joints=_finger(1.08)),
        FingerSpec("ring", base=(-0.045, -0.009, 0.004), base_rpy=(0.0, _OPEN_PITCH, 0.0),
                   joints=_finger(1.0)),
        FingerSpec("little", base=(-0.045, -0.028, 0.004), base_rpy=(0.0, _OPEN_PITCH, 0.0),
                   joints=_finger(0.82, 0.8)),
        # Thumb on the −y side, open pointing outward (−y_H) and down; flexes about x toward +y.
        FingerSpec("thumb", base=(-0.01, -0.045, 0.004), base_rpy=(1.5, 0.0, 0.0), joints=_THUMB),
    ),
    hinge_yield=1.0,
)
