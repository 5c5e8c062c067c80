"""Soft hands: specs and the builder that instantiates them in a PyBullet world."""

from scoop_gym.hands.base import FingerSpec, HandBody, HandSpec, JointSpec, build_hand, set_closure
from scoop_gym.hands.softhand import SOFTHAND
from scoop_gym.hands.ssg import SSG

HANDS: dict[str, HandSpec] = {"ssg": SSG, "softhand": SOFTHAND}


def get_hand(name: str) -> HandSpec:
    """The spec of hand ``name`` (``"ssg"`` or ``"softhand"``)."""
    try:
        return HANDS[name.lower()]
    except (KeyError, AttributeError):
        raise ValueError(f"unknown hand {name!r}; choose one of {sorted(HANDS)}") from None


__all__ = ["FingerSpec", "HandBody", "HandSpec", "JointSpec", "HANDS", "SOFTHAND", "SSG", "build_hand",
           "get_hand", "set_closure"]
