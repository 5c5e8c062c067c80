"""The stated values of docs/modelling.md (parameters no source gives) and their plausible ranges.

Each :class:`StatedParameter` knows the hands it moves, its default, the settings the study tries (its low and
high ends and the default at least), why that range is plausible, and how a setting turns into the hand specs and
scene randomization a trial runs with (:meth:`StatedParameter.apply`). The defaults are the package's own (a
setting equal to the default gives the unchanged specs), so the study measures the model as it ships.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass

from scoop_gym.hands import HANDS, HandSpec
from scoop_gym.hands import ssg as ssg_module
from scoop_gym.scene.scene import Randomization

HAND_NAMES = ("ssg", "softhand")


@dataclass(frozen=True)
class Variant:
    """What one setting changes: every hand's spec and the scene's randomization."""

    hands: dict[str, HandSpec]
    randomization: Randomization


@dataclass(frozen=True)
class StatedParameter:
    """A stated value: where it lives, its unit, default and the settings the study tries.

    Attributes:
        name: ``"<hand or scene>.<parameter>"``.
        hands: the hands it moves (the conclusions of the other hand are not re-measured for it).
        unit: its unit (``"×"`` for a multiplier of the defaults).
        default: the package's value.
        values: the settings tried, low to high, the default among them.
        reason: why the range is plausible (docs/modelling.md gives the source of each default).
        designs: whether the quasi-static evaluator sees it, so the GA designs are re-run for it.
        change: ``change(value) -> Variant``.
    """

    name: str
    hands: tuple[str, ...]
    unit: str
    default: float
    values: tuple[float, ...]
    reason: str
    designs: bool
    change: Callable[[float], Variant]

    def __post_init__(self) -> None:
        if self.default not in self.values or list(self.values) != sorted(self.values) or len(self.values) < 3:
            raise ValueError(f"{self.name}: values must be sorted, at least low, default and high, got {self.values}")

    def apply(self, value: float) -> Variant:
        """The specs and randomization of this parameter at ``value`` (the others at their defaults)."""
        return self.change(float(value))


def default_variant() -> Variant:
    """The model as it ships: every hand's spec and the scene's randomization at their defaults."""
    return Variant(_defaults(), Randomization())


def _defaults(**hands: HandSpec) -> dict[str, HandSpec]:
    return {name: hands.get(name, HANDS[name]) for name in HAND_NAMES}


def _ssg(change_finger: Callable[[object], object]) -> Variant:
    spec = HANDS["ssg"]
    fingers = tuple(change_finger(f) for f in spec.fingers)
    return Variant(_defaults(ssg=dataclasses.replace(spec, fingers=fingers)), Randomization())


def _ssg_finger_scale(scale: float) -> Variant:
    """Phalanx lengths and masses times ``scale`` (the thickness, the pad, stays)."""
    return _ssg(lambda f: dataclasses.replace(f, joints=tuple(
        dataclasses.replace(j, length=j.length * scale, mass=j.mass * scale) for j in f.joints)))


def _ssg_finger_base(x: float) -> Variant:
    return _ssg(lambda f: dataclasses.replace(f, base=(x, *f.base[1:])))


def _ssg_open_tilt(tilt: float) -> Variant:
    return _ssg(lambda f: dataclasses.replace(f, base_rpy=(0.0, -tilt, 0.0)))


def _ssg_total_flexion(total: float) -> Variant:
    closed = ssg_module.closed_angles(total)
    return _ssg(lambda f: dataclasses.replace(f, joints=tuple(
        dataclasses.replace(j, closed=c) for j, c in zip(f.joints, closed, strict=True))))


def _ssg_tendon(tension: float) -> Variant:
    """The tendon's full tension: every joint's torque at rest (and so its spring) scales, the closed angles stay."""
    return _ssg(lambda f: dataclasses.replace(f, joints=tuple(
        dataclasses.replace(j, max_torque=arm * tension)
        for j, arm in zip(f.joints, ssg_module.MOMENT_ARMS, strict=True))))


def _softhand_h_shift(shift: float) -> Variant:
    """{H} placed ``shift`` m farther toward the fingers along the palm: palm and finger bases move by −shift in {H}
    (so the heel nears the plates for shift < 0)."""
    spec = HANDS["softhand"]
    fingers = tuple(dataclasses.replace(f, base=(f.base[0] - shift, *f.base[1:])) for f in spec.fingers)
    return Variant(_defaults(softhand=dataclasses.replace(spec, palm_center_x=spec.palm_center_x - shift,
                                                          fingers=fingers)), Randomization())


def _softhand_torque(scale: float) -> Variant:
    """The synergy's torques at rest (and the explicit springs) times ``scale``; the closed angles stay."""
    spec = HANDS["softhand"]
    fingers = tuple(dataclasses.replace(f, joints=tuple(
        dataclasses.replace(j, max_torque=j.max_torque * scale,
                            stiffness=None if j.stiffness is None else j.stiffness * scale) for j in f.joints))
        for f in spec.fingers)
    return Variant(_defaults(softhand=dataclasses.replace(spec, fingers=fingers)), Randomization())


def _both(**fields) -> Callable[[float], Variant]:
    """A ``HandSpec`` field set on both hands (``field=None``: the value itself; ``field="×"``: times the hand's
    own default)."""
    (field, mode), = fields.items()

    def change(value: float) -> Variant:
        hands = {name: dataclasses.replace(HANDS[name], **{field: value if mode is None
                                                            else getattr(HANDS[name], field) * value})
                 for name in HAND_NAMES}
        return Variant(hands, Randomization())
    return change


def _randomization(scale: float) -> Variant:
    """Every half-range of the scene's draws times ``scale`` about its middle (gap, yaw, shift, friction, mass)."""
    r = Randomization()
    if scale == 1.0:  # the shipped ranges exactly (the middle-and-half arithmetic would round them)
        return Variant(_defaults(), r)

    def spread(low: float, high: float) -> tuple[float, float]:
        mid, half = (low + high) / 2, (high - low) / 2
        return (mid - scale * half, mid + scale * half)

    randomization = dataclasses.replace(r, gap=spread(*r.gap), yaw=r.yaw * scale, lateral=r.lateral * scale,
                                        friction_scale=spread(*r.friction_scale), mass_scale=spread(*r.mass_scale))
    return Variant(_defaults(), randomization)


_SSG, _SOFTHAND = HANDS["ssg"], HANDS["softhand"]

PARAMETERS: tuple[StatedParameter, ...] = (
    StatedParameter("ssg.finger_scale", ("ssg",), "×", 1.0, (0.8, 1.0, 1.2),
                    "the prototype's 'about 33 mm' phalanges, read to ±20 %", True, _ssg_finger_scale),
    StatedParameter("ssg.finger_base_x", ("ssg",), "m", _SSG.fingers[0].base[0], (-0.042, -0.032, -0.022),
                    "±10 mm: the bases stay inside the 90 mm palm's finger half", True, _ssg_finger_base),
    StatedParameter("ssg.open_tilt", ("ssg",), "rad", ssg_module.OPEN_TILT, (ssg_module.OPEN_TILT, 1.2, 1.4),
                    "from the bound scoop 1A sets (the most upright posture, the default) out to 80°, fingers "
                    "short of horizontal", True, _ssg_open_tilt),
    StatedParameter("ssg.total_flexion", ("ssg",), "rad", ssg_module.TOTAL_FLEXION,
                    (1.3, ssg_module.TOTAL_FLEXION, 2.6),
                    "a free closed finger turning its tip by 75°–150°", True, _ssg_total_flexion),
    StatedParameter("ssg.tendon_tension", ("ssg",), "N", ssg_module.TENDON_TENSION, (20.0, 30.0, 45.0),
                    "grasp forces of about 3–9 N per finger, about the 5–10 N reported for soft hands",
                    True, _ssg_tendon),
    StatedParameter("softhand.h_shift", ("softhand",), "m", 0.0, (-0.005, 0.0, 0.010),
                    "{H} along the palm: the heel from touching the nearest plates (−5 mm) to 15 mm inside them",
                    True, _softhand_h_shift),
    StatedParameter("softhand.drive_torque", ("softhand",), "×", 1.0, (0.67, 1.0, 1.33),
                    "the stated 5–10 N per fingertip, its ends", True, _softhand_torque),
    StatedParameter("closure_time", HAND_NAMES, "s", _SSG.closure_time, (0.5, 1.0, 2.0),
                    "SPEC §5's 'of the order of a second', halved and doubled", False, _both(closure_time=None)),
    StatedParameter("joint_damping_time", HAND_NAMES, "s", _SSG.joint_damping_time, (0.015, 0.035, 0.08),
                    "from half critical damping of the SSG's 9 Hz ringing to twice it", False,
                    _both(joint_damping_time=None)),
    StatedParameter("pad_friction", HAND_NAMES, "", _SSG.finger_friction, (1.2, 1.6, 2.0),
                    "silicone on dry surfaces, μ about 1–2 (times the object's own)", True,
                    _both(finger_friction=None)),
    StatedParameter("hinge_yield", HAND_NAMES, "×", 1.0, (0.5, 1.0, 2.0),
                    "the scoop hinge's yield torque (0.8 N·m SSG, 1.0 N·m SoftHand) halved and doubled", True,
                    _both(hinge_yield="×")),
    StatedParameter("pad_contact_radius", HAND_NAMES, "m", _SSG.pad_contact_radius, (0.0033, 0.0045, 0.0071),
                    "Hertz contact of a 10 mm silicone pad at 5 N over E* = 1 … 0.1 MPa", False,
                    _both(pad_contact_radius=None)),
    StatedParameter("scene.randomization", HAND_NAMES, "×", 1.0, (0.5, 1.0, 1.5),
                    "the scene's draws (gap, yaw, shift, friction, mass) at half and 1.5 times their ranges",
                    False, _randomization),
)
"""Every stated value of docs/modelling.md that the study varies (tests/test_sensitivity.py checks the doc's table
names each)."""


def parameter(name: str) -> StatedParameter:
    """The parameter called ``name``; a ValueError lists the names."""
    for p in PARAMETERS:
        if p.name == name:
            return p
    raise ValueError(f"unknown stated parameter {name!r}; choose from {', '.join(p.name for p in PARAMETERS)}")
