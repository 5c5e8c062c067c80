"""The phases of a scoop grasp (SPEC §2 "Grasp execution")."""

from __future__ import annotations

from enum import IntEnum


class Phase(IntEnum):
    """Scoop grasp phases, in the order they happen.

    APPROACH: move toward the wall until the scoop (or the palm) touches it.
    SLIDE: slide down along the wall at constant speed, holding a constant normal force.
    CLOSE: close the fingers, squeezing the object against the scoop.
    LIFT: lift, carry away from the wall, and hold.
    """

    APPROACH = 0
    SLIDE = 1
    CLOSE = 2
    LIFT = 3


FAILURE_REASONS = (
    "no_wall_contact",  # the hand never touched the wall
    "hit_object",  # the hand knocked the object before closing
    "scoop_did_not_fit",  # the scoop did not get between wall and object
    "slip_during_lift",  # the hand rose and the object stayed on the table
    "dropped",  # the object was lifted and then fell
    "not_lifted_enough",  # held, but not carried to the final position within the time limit
    "unstable",  # the physics blew up
)
"""Named reasons an episode can fail with (``info["failure_reason"]``)."""
