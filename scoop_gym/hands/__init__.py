"""Soft hands: the engine-neutral specs of the SSG and the SoftHand (the engines build them: ``sim/``)."""

from scoop_gym.hands.base import FingerSpec, HandSpec, JointSpec
from scoop_gym.hands.softhand import SOFTHAND
from scoop_gym.hands.ssg import SSG

HANDS: dict[str, HandSpec] = {"ssg": SSG, "softhand": SOFTHAND}


def get_hand(name: str | HandSpec) -> HandSpec:
    """The spec of hand ``name`` (``"ssg"`` or ``"softhand"``); a :class:`HandSpec` (a variant of one of them,
    e.g. the sensitivity study's) is returned as it is."""
    if isinstance(name, HandSpec):
        if name.name not in HANDS:
            raise ValueError(f"a hand spec must be a variant of one of {sorted(HANDS)}, got {name.name!r}")
        return name
    try:
        return HANDS[name.lower()]
    except (KeyError, AttributeError):
        raise ValueError(f"unknown hand {name!r}; choose one of {sorted(HANDS)}") from None


__all__ = ["FingerSpec", "HandSpec", "JointSpec", "HANDS", "SOFTHAND", "SSG", "get_hand"]
