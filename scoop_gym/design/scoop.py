"""The scoop design: a thin rigid plate placed on the palm of a soft hand.

Frames (SPEC §2):

* Hand frame {H}: origin at the palm centre; ``z_H`` is the approach direction out of the palm (it points down
  in a top grasp); ``x_H`` points from the finger side toward the scoop side; ``y_H = z_H × x_H``.
* Scoop frame {S}: origin at the scoop's centre, displaced by ``(dx, dy)`` from the {H} origin in the
  ``x_H y_H`` plane; ``z_s`` is parallel to ``z_H`` (the plate's long axis); the plate is rotated by
  ``gamma_s`` about ``z_s`` (right-handed), so ``gamma_s = 0`` puts the plate normal along ``x_H`` and
  ``gamma_s > 0`` turns it toward ``y_H``.

All fields are SI (m, rad). ``from_mm_deg`` / ``as_mm_deg`` convert for the paper's table and for display.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np

ABS_DENSITY = 1040.0
"""Density of ABS(-M30), kg/m³ (SPEC §5; Stratasys ABS-M30 datasheet ≈ 1.04 g/cm³)."""

DEFAULT_THICKNESS = 0.003
"""Plate thickness, m (≈ 3 mm printed ABS plate, SPEC §5)."""

DESIGN_FIELDS: tuple[str, ...] = ("dx", "dy", "length", "width", "gamma_s")
"""Order of the design vector ``x̂ = [δx, δy, l, w, γs]`` (SPEC §2)."""

DESIGN_BOUNDS: dict[str, tuple[float, float]] = {
    # Every catalog scoop of SPEC §2 lies inside with margin (catalog ranges: dx 35..70 mm, dy -15..15 mm,
    # l 45..110 mm, w 55..80 mm, gamma_s -25..25 deg). Treat as read-only.
    "dx": (0.0, 0.09),
    "dy": (-0.04, 0.04),
    "length": (0.03, 0.14),
    "width": (0.03, 0.10),
    "gamma_s": (math.radians(-45.0), math.radians(45.0)),
}
"""Allowed range (lo, hi), inclusive, of each design field, SI units (m, rad)."""

THICKNESS_BOUNDS: tuple[float, float] = (0.0005, 0.02)
"""Allowed plate thickness, m (0.5..20 mm); not a design variable, only sanity-checked."""

_ANGLE_FIELDS = frozenset({"gamma_s"})
_BOUND_TOL = 1e-9  # relative slack that absorbs float round-off of unit/mm conversions at the bounds


def _fmt_range(name: str, value: float, lo: float, hi: float) -> str:
    """Human-readable "value is out of range" message with SI and mm/deg units."""
    if name in _ANGLE_FIELDS:
        return (
            f"ScoopDesign.{name} = {value:.6g} rad ({math.degrees(value):.4g} deg) is out of range "
            f"[{lo:.6g}, {hi:.6g}] rad ([{math.degrees(lo):.4g}, {math.degrees(hi):.4g}] deg)"
        )
    return (
        f"ScoopDesign.{name} = {value:.6g} m ({value * 1e3:.4g} mm) is out of range "
        f"[{lo:.6g}, {hi:.6g}] m ([{lo * 1e3:.4g}, {hi * 1e3:.4g}] mm)"
    )


def _as_real(name: str, value: Any) -> float:
    """Coerce ``value`` to a finite float or raise ``ValueError`` naming the field."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ValueError(f"ScoopDesign.{name} must be a real number, got {value!r} ({type(value).__name__})")
    out = float(value)
    if not math.isfinite(out):
        raise ValueError(f"ScoopDesign.{name} must be finite, got {out!r}")
    return out


def _check_range(name: str, value: float, lo: float, hi: float) -> float:
    """Return ``value`` clamped by at most the round-off slack, or raise ``ValueError``."""
    slack = _BOUND_TOL * (hi - lo)
    if value < lo - slack or value > hi + slack:
        raise ValueError(_fmt_range(name, value, lo, hi))
    return min(max(value, lo), hi)


@dataclass(frozen=True)
class ScoopDesign:
    """A scoop plate design ``x̂ = [dx, dy, length, width, gamma_s]`` (SI units; frames: module docstring).

    Instances validate on construction: a non-finite or out-of-bounds field raises ``ValueError`` naming the
    field, the value and the allowed range (see ``DESIGN_BOUNDS``). ``dataclasses.replace`` re-validates.

    Attributes:
        dx: Displacement of the scoop centre from the {H} origin along ``x_H``, m.
        dy: Displacement of the scoop centre from the {H} origin along ``y_H``, m.
        length: Plate length ``l`` along ``z_s`` (the approach direction), m.
        width: Plate width ``w`` (in-plane, perpendicular to ``z_s``), m.
        gamma_s: Plate rotation about ``z_s``, rad; 0 = plate normal along ``x_H``.
        thickness: Plate thickness, m (default 3 mm ABS plate); not part of the design vector.
        name: Optional label (e.g. the catalog name ``"1A"``). Excluded from equality and hashing: two designs
            with the same geometry compare equal whatever their names.
    """

    dx: float
    dy: float
    length: float
    width: float
    gamma_s: float = 0.0
    thickness: float = DEFAULT_THICKNESS
    name: str | None = field(default=None, compare=False)

    FIELDS: ClassVar[tuple[str, ...]] = DESIGN_FIELDS
    DESIGN_BOUNDS: ClassVar[dict[str, tuple[float, float]]] = DESIGN_BOUNDS

    def __post_init__(self) -> None:
        for f in DESIGN_FIELDS:
            lo, hi = DESIGN_BOUNDS[f]
            object.__setattr__(self, f, _check_range(f, _as_real(f, getattr(self, f)), lo, hi))
        t = _as_real("thickness", self.thickness)
        object.__setattr__(self, "thickness", _check_range("thickness", t, *THICKNESS_BOUNDS))
        if self.name is not None and not isinstance(self.name, str):
            raise ValueError(f"ScoopDesign.name must be a string or None, got {self.name!r}")

    # ------------------------------------------------------------------ constructors / conversions
    @classmethod
    def from_mm_deg(
        cls,
        dx: float,
        dy: float,
        length: float,
        width: float,
        gamma_s: float = 0.0,
        *,
        thickness: float = DEFAULT_THICKNESS * 1e3,
        name: str | None = None,
    ) -> ScoopDesign:
        """Build a design from millimetres and degrees (the units of the SPEC §2 table).

        Args:
            dx: Scoop centre offset along ``x_H``, mm.
            dy: Scoop centre offset along ``y_H``, mm.
            length: Plate length, mm.
            width: Plate width, mm.
            gamma_s: Plate rotation about ``z_s``, deg.
            thickness: Plate thickness, mm.
            name: Optional label.
        """
        vals = {
            "dx": dx,
            "dy": dy,
            "length": length,
            "width": width,
            "gamma_s": gamma_s,
            "thickness": thickness,
        }
        v = {k: _as_real(k, x) for k, x in vals.items()}
        return cls(
            dx=v["dx"] * 1e-3,
            dy=v["dy"] * 1e-3,
            length=v["length"] * 1e-3,
            width=v["width"] * 1e-3,
            gamma_s=math.radians(v["gamma_s"]),
            thickness=v["thickness"] * 1e-3,
            name=name,
        )

    def as_mm_deg(self) -> dict[str, float]:
        """The five design fields in mm and deg (rounded to 1e-6 to hide float noise), for display."""
        out = {f: round(getattr(self, f) * 1e3, 6) for f in DESIGN_FIELDS if f not in _ANGLE_FIELDS}
        out["gamma_s"] = round(math.degrees(self.gamma_s), 6)
        return {f: out[f] for f in DESIGN_FIELDS}

    def to_vector(self) -> np.ndarray:
        """Design vector ``[dx, dy, length, width, gamma_s]`` (m, m, m, m, rad), float64, shape (5,)."""
        return np.array([getattr(self, f) for f in DESIGN_FIELDS], dtype=np.float64)

    @classmethod
    def from_vector(
        cls, v: Sequence[float] | np.ndarray, *, thickness: float = DEFAULT_THICKNESS, name: str | None = None
    ) -> ScoopDesign:
        """Inverse of ``to_vector``: ``v = [dx, dy, length, width, gamma_s]`` in SI units."""
        arr = _as_vector(v, "design vector")
        return cls(*(float(x) for x in arr), thickness=thickness, name=name)

    @classmethod
    def bounds(cls) -> tuple[np.ndarray, np.ndarray]:
        """Lower and upper bounds of the design vector, SI, each shape (5,) (for optimizers)."""
        lo = np.array([DESIGN_BOUNDS[f][0] for f in DESIGN_FIELDS], dtype=np.float64)
        hi = np.array([DESIGN_BOUNDS[f][1] for f in DESIGN_FIELDS], dtype=np.float64)
        return lo, hi

    def to_unit(self) -> np.ndarray:
        """Design vector mapped affinely from ``DESIGN_BOUNDS`` onto ``[-1, 1]^5`` (``ScoopDesign-v0``)."""
        lo, hi = self.bounds()
        return np.clip(2.0 * (self.to_vector() - lo) / (hi - lo) - 1.0, -1.0, 1.0)

    @classmethod
    def from_unit(
        cls,
        u: Sequence[float] | np.ndarray,
        *,
        clip: bool = False,
        thickness: float = DEFAULT_THICKNESS,
        name: str | None = None,
    ) -> ScoopDesign:
        """Inverse of ``to_unit``.

        Args:
            u: Normalized design, shape (5,), entries in ``[-1, 1]``.
            clip: Clip entries into ``[-1, 1]`` instead of raising ``ValueError`` for values outside.
            thickness: Plate thickness, m.
            name: Optional label.
        """
        arr = _as_vector(u, "normalized design vector")
        if clip:
            arr = np.clip(arr, -1.0, 1.0)
        elif np.any(np.abs(arr) > 1.0 + _BOUND_TOL):
            bad = [
                f"{f}={x:.6g}" for f, x in zip(DESIGN_FIELDS, arr, strict=True) if abs(x) > 1.0 + _BOUND_TOL
            ]
            raise ValueError(f"normalized design vector entries must lie in [-1, 1]; got {', '.join(bad)}")
        lo, hi = cls.bounds()
        v = np.clip(lo + (np.clip(arr, -1.0, 1.0) + 1.0) * 0.5 * (hi - lo), lo, hi)
        return cls.from_vector(v, thickness=thickness, name=name)

    def to_dict(self, full: bool = False) -> dict[str, Any]:
        """Plain dict ``{dx, dy, length, width, gamma_s}`` in SI units (JSON-friendly floats).

        Args:
            full: Also include ``thickness`` and ``name`` (if set), so ``from_dict`` round-trips everything.
        """
        out: dict[str, Any] = {f: float(getattr(self, f)) for f in DESIGN_FIELDS}
        if full:
            out["thickness"] = float(self.thickness)
            if self.name is not None:
                out["name"] = self.name
        return out

    @classmethod
    def from_dict(cls, d: Mapping[str, Any], *, strict: bool = True) -> ScoopDesign:
        """Build from a mapping with keys ``dx, dy, length, width, gamma_s`` (SI; all required).

        Optional keys: ``thickness`` (m) and ``name``. Units are SI only (no mm/deg variant).

        Args:
            d: The mapping.
            strict: Raise ``ValueError`` for unknown keys (catches typos such as ``"gamma"``); with ``False``
                they are ignored.
        """
        if not isinstance(d, Mapping):
            raise ValueError(f"a scoop design dict is required, got {type(d).__name__}")
        missing = [f for f in DESIGN_FIELDS if f not in d]
        if missing:
            raise ValueError(
                f"scoop design dict is missing {missing}; "
                f"required keys (SI units: m, rad): {list(DESIGN_FIELDS)}"
            )
        allowed = set(DESIGN_FIELDS) | {"thickness", "name"}
        unknown = sorted(str(k) for k in d if k not in allowed)
        if strict and unknown:
            raise ValueError(f"unknown scoop design keys {unknown}; allowed: {sorted(allowed)}")
        kwargs: dict[str, Any] = {f: d[f] for f in DESIGN_FIELDS}
        if "thickness" in d:
            kwargs["thickness"] = d["thickness"]
        return cls(**kwargs, name=d.get("name"))

    @classmethod
    def sample(cls, rng: np.random.Generator, *, thickness: float = DEFAULT_THICKNESS) -> ScoopDesign:
        """Draw a design uniformly within ``DESIGN_BOUNDS`` from ``rng`` (never the global RNG)."""
        if not isinstance(rng, np.random.Generator):
            raise TypeError(f"rng must be a numpy.random.Generator, got {type(rng).__name__}")
        lo, hi = cls.bounds()
        return cls.from_vector(rng.uniform(lo, hi), thickness=thickness)

    # ------------------------------------------------------------------ derived quantities
    @property
    def volume(self) -> float:
        """Plate volume ``l · w · thickness``, m³ (mounting tab excluded)."""
        return self.length * self.width * self.thickness

    @property
    def mass(self) -> float:
        """Plate mass at ``ABS_DENSITY``, kg (mounting tab excluded)."""
        return self.volume * ABS_DENSITY


def _as_vector(v: Sequence[float] | np.ndarray, what: str) -> np.ndarray:
    """Validate a length-5 finite float vector."""
    try:
        arr = np.asarray(v, dtype=np.float64).reshape(-1)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{what} must be 5 numbers {list(DESIGN_FIELDS)}, got {v!r}") from exc
    if arr.shape != (len(DESIGN_FIELDS),):
        raise ValueError(f"{what} must have 5 entries {list(DESIGN_FIELDS)}, got shape {np.shape(v)}")
    if not np.all(np.isfinite(arr)):
        bad = [f for f, x in zip(DESIGN_FIELDS, arr, strict=True) if not np.isfinite(x)]
        raise ValueError(f"{what} must be finite; non-finite entries: {bad}")
    return arr


def design_alignment(gamma_h: float, gamma_s: float, gamma_c: float) -> float:
    """Misalignment ``Δγ`` between the scoop plate and the wall, rad, in ``[0, π/2]``.

    SPEC §2 writes ``Δγ = |γh + γs − γc|`` with every angle about the upward vertical. Here γs turns the
    plate about ``z_s = z_H``, which points *down* in a top grasp, so in the world the plate normal is at
    ``γh − γs`` and ``Δγ = |γh − γs − γc|`` (the env yaws the hand by ``γc + γs`` for that reason). The
    difference is wrapped modulo π (a plate is symmetric under a half turn about its normal axis), then
    folded so that ``Δγ`` and ``π − Δγ`` count the same. Arrays broadcast; scalars return a float.

    Args:
        gamma_h: Hand rotation about the object's vertical z axis, rad.
        gamma_s: Scoop rotation about ``z_s`` (``z_H``, down), rad.
        gamma_c: Wall orientation about the object's z axis, rad.
    """
    d = np.mod(np.asarray(gamma_h, dtype=np.float64) - gamma_s - gamma_c, math.pi)
    d = np.minimum(d, math.pi - d)
    return float(d) if np.ndim(d) == 0 else d


def alignment_term(gamma_h: float, gamma_s: float, gamma_c: float) -> float:
    """Second design-objective term ``1 / (1 + Δγ)``, ``Δγ = design_alignment(...)``; in [0.389, 1]."""
    return 1.0 / (1.0 + design_alignment(gamma_h, gamma_s, gamma_c))
