"""The Soft ScoopGripper (SSG): two tendon-driven soft fingers facing a passive scoop.

Its layout follows the published SSG prototype's description (two modular soft fingers of three ~33 mm
phalanges on a ~80 × 70 mm palm, ~0.3 kg; docs/modelling.md); no source gives its dimensions, so each is a
stated value with its reason below. The native scoop is catalog entry ``OS``.
"""

from __future__ import annotations

from scoop_gym.hands.base import FingerSpec, HandSpec, JointSpec

# No public drawing of the SSG's fingers, palm or plate mount was found (docs/modelling.md): every dimension below
# is a stated value, chosen by the principle its comment names, and scripts/validation's sensitivity study
# (`scoop-gym validate --what sensitivity`) varies each over its plausible range.
#
# Proximal to distal. The tendon: 30 N (stated) through moment arms of 16/12/8 mm (stated) gives 0.48/0.36/0.24
# N·m at rest under full tension. The joints: the SSG's fingers are modular, so the three flexures are taken as
# one module with one spring k; a free finger under full tension then comes to rest at q_i = r_i·T/k, in
# proportion to the moment arms. k is set so that the finger flexes 1.86 rad in all (106°, between a quarter and a
# half turn of the fingertip's direction, a stated mid-range; it was version 4's total): k = 0.58 N·m/rad, closed
# angles 0.827/0.620/0.413 rad. (Version 4's closed angles came from a rule no source gives, that the free fingers
# close onto the original plate; withdrawn, SPEC §5.)
TENDON_TENSION = 30.0
"""N, the tendon's full tension (stated)."""
MOMENT_ARMS = (0.016, 0.012, 0.008)
"""m, the tendon's moment arm at each joint, proximal to distal (stated)."""
TOTAL_FLEXION = 1.86
"""rad, the free finger's flexion summed over its three joints under full tension (stated mid-range)."""


def closed_angles(total_flexion: float = TOTAL_FLEXION, arms=MOMENT_ARMS) -> tuple[float, ...]:
    """Each joint's closed angle, rad: one spring for the three modules, so the angles go as the moment arms."""
    return tuple(round(total_flexion * r / sum(arms), 3) for r in arms)


_CLOSED = closed_angles()
_PHALANGES = tuple(
    JointSpec(length=length, width=0.020, thickness=0.016, mass=mass, closed=closed, lower=-0.3, upper=1.4,
              max_torque=arm * TENDON_TENSION)
    for length, mass, closed, arm in zip((0.036, 0.033, 0.030), (0.016, 0.014, 0.012), _CLOSED, MOMENT_ARMS,
                                         strict=True)
)

OPEN_TILT = 1.019
"""rad (58.4°): how far the open fingers lean away from the scoop. The real SSG grasped with scoop 1A, 65 mm long
(the source's Table II), so its open fingers end above that plate's tip, or the plate could never slide down
beside a low object: the finger's lowest point (its capsule's, 99 mm of phalanges and an 8 mm pad) at most 59.9 mm
below the palm, where 1A's tip hangs. This is the most upright open posture that fact allows (version 4's 20°
left them 101 mm down, below every catalog plate's tip but 1B's and 1C's)."""

# Fingers hang along +z_H, tilted OPEN_TILT away from the scoop when open; bases 32 mm toward the finger side of
# the palm's centre and 42 mm apart (two 20 mm-wide fingers, stated).
SSG = HandSpec(
    name="ssg",
    palm_size=(0.090, 0.075, 0.030),
    palm_mass=0.22,
    palm_center_x=0.0,
    fingers=(
        FingerSpec("left", base=(-0.032, 0.021, 0.0), base_rpy=(0.0, -OPEN_TILT, 0.0), joints=_PHALANGES),
        FingerSpec("right", base=(-0.032, -0.021, 0.0), base_rpy=(0.0, -OPEN_TILT, 0.0), joints=_PHALANGES),
    ),
)
