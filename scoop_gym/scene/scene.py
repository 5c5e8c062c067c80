"""The scene: a table, a fixed vertical wall at γc and an object resting against it.

Frames. World: z up, the table is the plane z = 0. The wall's orientation γc is the angle
about z of u = (cos γc, sin γc, 0), the horizontal unit vector from the object toward the
wall. The task frame {W} has its origin on the wall face at table height, at the foot of
the perpendicular from the object's centre; x_W = u (into the wall), z_W = z, y_W = z_W × x_W.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from scoop_gym.objects import ObjectSpec

WALL_HALF = (0.025, 0.5, 0.2)  # thickness, length, height half extents, m
# Both engines multiply the two coefficients of a contact (PyBullet's rule, kept for MuJoCo): these are
# multipliers on the object's own friction (object–table = μ_obj, object–wall = 0.3 μ_obj, ABS plate–wall = 0.24).
WALL_FRICTION = 0.3
TABLE_FRICTION = 1.0


@dataclass(frozen=True)
class Randomization:
    """Ranges the scene draws from at each reset (all from the env's seeded generator).

    Attributes:
        gap: object-to-wall distance range, m, used when the env's ``gap`` is None.
        yaw: half-range of the object's yaw about its wall-facing pose, rad.
        flip: also turn the object by a half turn with probability 1/2.
        lateral: half-range of the object's shift along the wall, m (moves the wall origin).
        friction_scale: multiplicative range on the object's friction.
        mass_scale: multiplicative range on the object's mass.
    """

    gap: tuple[float, float] = (0.006, 0.016)
    yaw: float = math.radians(10.0)
    flip: bool = True
    lateral: float = 0.005
    friction_scale: tuple[float, float] = (0.85, 1.15)
    mass_scale: tuple[float, float] = (0.9, 1.1)

    @staticmethod
    def none() -> Randomization:
        """No randomization: the nominal scene (gap in the middle of its range)."""
        return Randomization(gap=(0.011, 0.011), yaw=0.0, flip=False, lateral=0.0,
                             friction_scale=(1.0, 1.0), mass_scale=(1.0, 1.0))


@dataclass(frozen=True)
class SceneLayout:
    """Where things are after a build.

    Attributes:
        wall_angle: γc, rad.
        gap: object-to-wall distance, m.
        wall_origin: origin of {W} in the world, m.
        wall_rotation: 3×3 rotation of {W} in the world (columns x_W, y_W, z_W).
        object_yaw: object's yaw in the world, rad.
        object_position: object's resting-frame origin in the world, m.
        object_height: object's height, m.
        object_depth: object's extent along x_W (perpendicular to the wall), m.
        object_mass: mass after randomization, kg.
        object_friction: friction after randomization.
    """

    wall_angle: float
    gap: float
    wall_origin: np.ndarray
    wall_rotation: np.ndarray
    object_yaw: float
    object_position: np.ndarray
    object_height: float
    object_depth: float
    object_mass: float
    object_friction: float

    def to_wall(self, p_world: np.ndarray) -> np.ndarray:
        """A world point expressed in {W}, m."""
        return self.wall_rotation.T @ (np.asarray(p_world) - self.wall_origin)

    def from_wall(self, p_wall: np.ndarray) -> np.ndarray:
        """A {W} point expressed in the world, m."""
        return self.wall_origin + self.wall_rotation @ np.asarray(p_wall)


def wall_rotation(wall_angle: float) -> np.ndarray:
    """Rotation of {W} in the world for wall orientation γc (rad)."""
    c, s = math.cos(wall_angle), math.sin(wall_angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def draw_layout(obj: ObjectSpec, wall_angle: float, gap: float | None, rng: np.random.Generator,
                randomization: Randomization, object_yaw: float | None = None) -> SceneLayout:
    """Where the wall and the object go, and the object's mass and friction: every random draw of a scene.

    Args:
        obj: the object.
        wall_angle: γc, rad.
        gap: object-to-wall distance, m, or None to draw it from ``randomization.gap``.
        rng: the env's generator; every random draw of the scene comes from it.
        randomization: the ranges.
        object_yaw: the object's yaw in the world, rad (plus the randomized offset, never
            flipped), so that the wall is at ``wall_angle − object_yaw`` in the object's own
            frame: the object–wall pairs of the design set. None: the object faces the wall.
    """
    r = randomization
    # Draw in a fixed order so that the same seed gives the same scene.
    gap_value = float(rng.uniform(*r.gap)) if gap is None else float(gap)
    yaw_offset = float(rng.uniform(-r.yaw, r.yaw)) if r.yaw > 0 else 0.0
    flipped = bool(r.flip and rng.random() < 0.5)
    lateral = float(rng.uniform(-r.lateral, r.lateral)) if r.lateral > 0 else 0.0
    friction = obj.friction * float(rng.uniform(*r.friction_scale))
    mass = obj.mass * float(rng.uniform(*r.mass_scale))
    if gap_value < 0:
        raise ValueError(f"gap must be >= 0 m, got {gap_value}")

    # The object's resting frame sits at the world origin, turned to face the wall.
    if object_yaw is None:
        yaw = wall_angle + yaw_offset + (math.pi if flipped else 0.0)
    else:
        yaw = object_yaw + yaw_offset
    R = wall_rotation(wall_angle)
    u = R[:, 0]
    hull = obj.hull_points()
    c, s = math.cos(yaw), math.sin(yaw)
    hull_world = hull[:, :2] @ np.array([[c, s], [-s, c]])  # rotate xy by yaw
    toward_wall = hull_world @ u[:2]
    depth = float(toward_wall.max() - toward_wall.min())
    wall_origin = u * (float(toward_wall.max()) + gap_value) + R[:, 1] * lateral
    wall_origin[2] = 0.0
    return SceneLayout(
        wall_angle=float(wall_angle),
        gap=gap_value,
        wall_origin=wall_origin,
        wall_rotation=R,
        object_yaw=yaw,
        object_position=np.zeros(3),
        object_height=float(obj.height),
        object_depth=depth,
        object_mass=mass,
        object_friction=friction,
    )


def wall_centre(layout: SceneLayout) -> np.ndarray:
    """Centre of the wall box (half extents :data:`WALL_HALF`), m, world: its face on {W}'s y–z plane."""
    u = layout.wall_rotation[:, 0]
    return layout.wall_origin + u * WALL_HALF[0] + np.array([0.0, 0.0, WALL_HALF[2]])
