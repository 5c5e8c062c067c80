"""Quasi-static design evaluator: the scoop grasp's end pose, kinematic finger closure, grasp quality.

This is the fast objective of the design agent (SPEC §2, §5), in the spirit of SynGrasp: no
dynamics, only geometry. For one object–wall pair and a design ``x = [δx, δy, l, w, γs, γh]``:

1. **Pose.** The hand is in a top grasp (z_H down) turned by γh about the vertical. It is
   pushed toward the wall until its first point touches it (ideally the plate, which is
   where the slide runs), centred on the object along the wall as the env centres it, and
   lowered until its first point touches the table or the object — where the slide along
   the wall would end.
2. **Feasibility.** The design is infeasible, and scores :data:`INFEASIBLE_SCORE`, when the
   plate faces away from the wall (the fingers would be on the wall side), when the plate
   lands on the object instead of passing between it and the wall, or when its tip stays
   higher than :func:`~scoop_gym.scene.task.max_tip_height` (1 cm below the object's top, at
   most half its height): the env's ``scoop_did_not_fit``.
3. **Closure.** Each finger closes along its synergy/tendon reference until one of its
   phalanges touches something; on the object that is a contact, the joints up to that
   phalanx stop and the distal ones keep closing (an adaptive finger wraps), on the table,
   the wall or the plate the finger stops.
4. **Plate contacts.** The fingers press the object onto the plate: rays from the plate's
   object-side face find the object's nearest patch (within :data:`PATCH_DEPTH`); its
   extreme points along the plate's width and length are contacts with the plate normal.
5. **Quality.** Hard-finger contacts → grasp matrix (torques over the object's
   characteristic length) → GII (or another index of ``QUALITY_METRICS``); objective
   ``quality + 1/(1 + Δγ)``.

Frames: the object's resting frame is the world (z up, table z = 0, origin at the centre of
its footprint); the wall's inward normal is ``u = (cos γc, sin γc, 0)`` and its face sits
``gap`` beyond the object's farthest point along ``u``. The object is its convex hull
(:class:`~scoop_gym.grasp.convex.ConvexBody`); phalanges are capsules on their centre lines.
The plate's lean at rest (the hinge stop) is neglected: at the end of the slide the wall has
pushed it parallel.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from scoop_gym.design.scoop import DEFAULT_THICKNESS, alignment_term, design_alignment
from scoop_gym.grasp.convex import ConvexBody
from scoop_gym.grasp.quality import QUALITY_METRICS
from scoop_gym.hands import get_hand
from scoop_gym.hands.base import HandSpec
from scoop_gym.hands.kinematics import ClosureTable, FingerChain, finger_chains
from scoop_gym.objects import ObjectSpec
from scoop_gym.scene.task import max_tip_height

NOMINAL_GAP = 0.011  # m, the middle of the scene's randomized gap (6–16 mm)
INFEASIBLE_SCORE = 0.0  # below every feasible objective (the alignment term alone is ≥ 0.389)
PATCH_DEPTH = 0.002  # m: plate rays that reach the object within this of the nearest form the patch
MAX_SQUEEZE = 0.02  # m: the fingers can press the object at most this far onto the plate
SIGMA_STEPS = 24  # closure samples over σ ∈ [0, 1]
PLATE_GRID = (7, 9)  # rays across the plate's width × along its length
FINGER_MU = 0.5  # friction coefficient used by friction-cone indices (Ferrari–Canny)


@dataclass(frozen=True)
class DesignEvaluation:
    """The quasi-static verdict on one design for one object–wall pair.

    Attributes:
        feasible: whether the design can be executed (see the module doc).
        reason: why not (``plate_faces_away``, ``scoop_did_not_fit``), or None.
        objective: ``quality + 1/(1 + Δγ)``, or ``INFEASIBLE_SCORE``.
        quality: the grasp quality index (GII by default), 0 when infeasible.
        alignment: Δγ, rad, in [0, π/2].
        contact_points: (n, 3) world frame (the object's resting frame), m.
        contact_normals: (n, 3) inward unit normals.
        contact_sources: which part made each contact: ``"plate"`` or a finger's name.
        hand_position: {H} origin at the end pose, m.
        tip_height: height of the plate tip above the table at the end pose, m.
    """

    feasible: bool
    reason: str | None
    objective: float
    quality: float
    alignment: float
    contact_points: np.ndarray
    contact_normals: np.ndarray
    contact_sources: tuple[str, ...]
    hand_position: np.ndarray
    tip_height: float


def _hand_rotation(gamma_h: float) -> np.ndarray:
    """{H} in the world for a top grasp turned by γh: Rz(γh) · Rx(π) (z_H down)."""
    c, s = math.cos(gamma_h), math.sin(gamma_h)
    return np.array([[c, s, 0.0], [s, -c, 0.0], [0.0, 0.0, -1.0]])


class TopGraspEvaluator:
    """Scores designs for one hand and one object–wall pair (see the module doc).

    Args:
        hand: hand name or :class:`HandSpec`.
        obj: the object.
        wall_angle: γc, rad, the direction from the object toward the wall in its resting frame.
        gap: object-to-wall distance, m.
        quality: a name in ``QUALITY_METRICS`` (``"gii"``, ``"min_singular_value"``, ``"ferrari_canny"``).
        thickness: plate thickness, m.
    """

    def __init__(self, hand: str | HandSpec, obj: ObjectSpec, wall_angle: float, gap: float = NOMINAL_GAP,
                 quality: str = "gii", thickness: float = DEFAULT_THICKNESS):
        self.spec = get_hand(hand) if isinstance(hand, str) else hand
        if quality not in QUALITY_METRICS:
            raise ValueError(f"unknown grasp quality {quality!r}; valid: {', '.join(QUALITY_METRICS)}")
        if not (math.isfinite(gap) and 0.0 <= gap <= 0.1):
            raise ValueError(f"gap must be in [0, 0.1] m, got {gap!r}")
        if not math.isfinite(wall_angle):
            raise ValueError(f"wall_angle must be finite, got {wall_angle!r}")
        self.object = obj
        self.wall_angle = float(wall_angle)
        self.gap = float(gap)
        self.quality_name = quality
        self._quality = QUALITY_METRICS[quality]
        self.thickness = float(thickness)
        self.body = ConvexBody(obj.hull_points())
        self.u = np.array([math.cos(wall_angle), math.sin(wall_angle), 0.0])
        self.wall_offset = float((obj.hull_points() @ self.u).max()) + self.gap  # u · p of the wall face
        self.com = np.asarray(obj.com, dtype=float)
        self.char_length = obj.characteristic_length
        self.chains: tuple[FingerChain, ...] = finger_chains(self.spec)
        sigma = np.linspace(0.0, 1.0, SIGMA_STEPS + 1)
        self.tables = tuple(ClosureTable.build(chain, sigma) for chain in self.chains)
        # Every finger's first closure stage in one array: one distance query per design.
        stage0 = [table.stages[0] for table in self.tables]
        self._stage0_points = np.concatenate([st[0] for st in stage0], axis=1)
        self._stage0_radii = np.concatenate([st[2] for st in stage0])
        ends = np.cumsum([len(st[1]) for st in stage0])
        self._stage0_slices = [slice(int(e - len(st[1])), int(e)) for e, st in zip(ends, stage0, strict=True)]
        # Open-hand points in {H} with their radii: palm box corners and bottom face, open phalanges.
        px, py, pz = self.spec.palm_size
        cx = self.spec.palm_center_x
        gx, gy = np.meshgrid(np.linspace(cx - px / 2, cx + px / 2, 5), np.linspace(-py / 2, py / 2, 5))
        bottom = np.column_stack([gx.ravel(), gy.ravel(), np.zeros(gx.size)])
        top = bottom[[0, 4, 20, 24]] - [0.0, 0.0, pz]
        finger_pts, finger_r = [], []
        for chain in self.chains:
            pts, _, r = chain.phalanx_points(np.zeros((1, chain.n_joints)))
            finger_pts.append(pts[0])
            finger_r.append(r)
        self._open_points = np.vstack([bottom, top, *finger_pts])
        self._open_radii = np.concatenate([np.zeros(len(bottom) + len(top)), *finger_r])

    # -- public ---------------------------------------------------------------------------------
    def evaluate(self, x: np.ndarray) -> DesignEvaluation:
        """Score the design vector ``x = [δx, δy, l, w, γs, γh]`` (m, rad)."""
        dx, dy, length, width, gamma_s, gamma_h = (float(v) for v in np.asarray(x, dtype=float).reshape(6))
        delta = float(design_alignment(gamma_h, gamma_s, self.wall_angle))
        R = _hand_rotation(gamma_h)
        t = self.thickness
        # The plate in {H}: centre (δx, δy, mount), normal n_s (toward the wall side), width
        # axis e_w, length along z_H.
        n_s = np.array([math.cos(gamma_s), math.sin(gamma_s), 0.0])
        e_w = np.array([-n_s[1], n_s[0], 0.0])
        e_l = np.array([0.0, 0.0, 1.0])
        root = np.array([dx, dy, self.spec.scoop_mount_z])
        n = R @ n_s
        if n @ self.u <= 0.0:
            return self._infeasible("plate_faces_away", delta)

        corners = np.array([root + a * t / 2 * n_s + b * width / 2 * e_w + c * length * e_l
                            for a in (-1, 1) for b in (-1, 1) for c in (0, 1)])
        tip = root + length * e_l + np.outer(np.linspace(-1, 1, 7) * width / 2, e_w)
        tip = np.vstack([tip + t / 2 * n_s, tip - t / 2 * n_s])
        local = np.vstack([self._open_points, corners, tip])
        radii = np.concatenate([self._open_radii, np.zeros(len(corners) + len(tip))])
        n_open = len(self._open_points)
        world = local @ R.T

        # Toward the wall until the first touch; centred on the object along the wall.
        shift = self.wall_offset - float((world @ self.u + radii).max())
        position = shift * self.u
        # Down until the first touch of the table or of the object's top.
        xy = world[:, :2] + position[:2]
        top, over = self.body.top_height(xy)
        need_table = radii - world[:, 2]
        need_object = np.where(over, top + radii - world[:, 2], -np.inf)
        height = float(max(need_table.max(), need_object.max()))
        position[2] = height
        if need_object.max() >= need_table.max() and int(np.argmax(need_object)) >= n_open:
            return self._infeasible("scoop_did_not_fit", delta, position)
        tip_height = height + float(world[n_open + len(corners):, 2].min())
        if tip_height > max_tip_height(self.object.height):
            return self._infeasible("scoop_did_not_fit", delta, position, tip_height)

        plate = _Plate(R @ root + position, n, R @ e_w, R @ e_l, width, length, t)
        points, normals, sources = self._plate_contacts(plate)
        if points is None:
            return self._infeasible("scoop_did_not_fit", delta, position, tip_height)
        world0 = self._stage0_points @ R.T + position
        stage0 = self._touches(world0, self._stage0_radii, plate)
        for fi, chain in enumerate(self.chains):
            p, nn = self._close_finger(fi, R, position, plate, [a[:, self._stage0_slices[fi]] for a in stage0])
            points.extend(p)
            normals.extend(nn)
            sources.extend([chain.name] * len(p))
        P = np.array(points, dtype=float).reshape(-1, 3)
        N = np.array(normals, dtype=float).reshape(-1, 3)
        quality = float(self._quality(P, N, self.com, self.char_length, mu=FINGER_MU)) if len(P) >= 2 else 0.0
        objective = quality + float(alignment_term(gamma_h, gamma_s, self.wall_angle))
        return DesignEvaluation(True, None, objective, quality, delta, P, N, tuple(sources), position, tip_height)

    def quality_of(self, verdict: DesignEvaluation, metric: str) -> float:
        """Another index of ``QUALITY_METRICS`` on a verdict's contacts (the geometry does not depend on it)."""
        if metric not in QUALITY_METRICS:
            raise ValueError(f"unknown grasp quality {metric!r}; valid: {', '.join(QUALITY_METRICS)}")
        if not verdict.feasible or len(verdict.contact_points) < 2:
            return 0.0
        return float(QUALITY_METRICS[metric](verdict.contact_points, verdict.contact_normals, self.com,
                                             self.char_length, mu=FINGER_MU))

    def evaluate_batch(self, X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Objectives (n,) and feasibility (n,) of design vectors ``X`` (n, 6)."""
        results = [self.evaluate(x) for x in np.asarray(X, dtype=float).reshape(-1, 6)]
        return np.array([r.objective for r in results]), np.array([r.feasible for r in results])

    # -- internals ------------------------------------------------------------------------------
    def _infeasible(self, reason, delta, position=None, tip_height=float("nan")) -> DesignEvaluation:
        empty = np.zeros((0, 3))
        pos = np.full(3, np.nan) if position is None else position
        return DesignEvaluation(False, reason, INFEASIBLE_SCORE, 0.0, delta, empty, empty, (), pos, tip_height)

    def _plate_contacts(self, plate: _Plate) -> tuple[list | None, list, list]:
        """The object's patch pressed onto the plate: up to 4 extreme points, plate normal inward.

        Returns ``(None, [], [])`` when the plate cuts into the object (it did not fit).
        """
        nw, nl = PLATE_GRID
        b, c = np.meshgrid(np.linspace(-0.5, 0.5, nw) * plate.width, np.linspace(0.0, 1.0, nl) * plate.length)
        b, c = b.ravel(), c.ravel()
        origins = plate.root - plate.thickness / 2 * plate.normal + np.outer(b, plate.e_w) + np.outer(c, plate.e_l)
        t, hit = self.body.ray_entry(origins, -plate.normal)
        if np.any(hit & (t < -1e-4)):
            return None, [], []
        hit &= t <= MAX_SQUEEZE
        if not np.any(hit):
            return [], [], []
        patch = hit & (t <= t[hit].min() + PATCH_DEPTH)
        bs, cs = b[patch], c[patch]
        surface = origins[patch] - t[patch, None] * plate.normal
        keep = sorted({int(np.argmin(bs)), int(np.argmax(bs)), int(np.argmin(cs)), int(np.argmax(cs))})
        points = [surface[i] for i in keep]
        return points, [-plate.normal] * len(points), ["plate"] * len(points)

    def _touches(self, world: np.ndarray, r: np.ndarray, plate: _Plate):
        """Distance to the object, facet, touching the object, touching anything, for points (K, m, 3)."""
        sd = self.body.signed_distance(world)
        on_object = sd <= r
        blocked = (on_object | (world[..., 2] <= r) | (world @ self.u >= self.wall_offset - r)
                   | plate.hits(world, r))
        return world, sd, on_object, blocked

    def _close_finger(self, fi: int, R: np.ndarray, position: np.ndarray, plate: _Plate, stage0):
        """Close finger ``fi`` kinematically; returns its object contacts (points, inward normals)."""
        chain, table = self.chains[fi], self.tables[fi]
        points, normals = [], []
        f, k0 = 0, 0  # joints [0, f) stopped at closure step k0
        origin, rotation = np.zeros(3), np.eye(3)  # the frame at the end of link f - 1, in {H}
        while f < chain.n_joints:
            stage = table.stages[f]
            link, r = stage[1], stage[2]
            if f == 0:
                world, sd, on_object, blocked = stage0
            else:
                local = origin + stage[0][k0:] @ rotation.T
                world, sd, on_object, blocked = self._touches(local @ R.T + position, r, plate)
            steps = np.flatnonzero(blocked.any(axis=1))
            if len(steps) == 0 or not on_object[steps[0]].any():
                break  # closed fully, or stopped by the table, the wall or the plate
            k = int(steps[0])
            i = int(np.argmin(np.where(on_object[k], sd[k] - r, np.inf)))
            A = self.body.normals[self.body.nearest_facet(world[k, i])]
            points.append(world[k, i] - sd[k, i] * A)
            normals.append(-A)
            # Stop the joints up to the touching link; the distal ones close on from here.
            j = int(link[i])
            k_abs = k0 + k
            rel_rotation = stage[4][k_abs, j - f]
            new_rotation = rotation @ rel_rotation
            origin = origin + rotation @ stage[3][k_abs, j - f] + new_rotation[:, 2] * chain.lengths[j]
            rotation = new_rotation
            f, k0 = j + 1, k_abs
        return points, normals


@dataclass(frozen=True)
class _Plate:
    """The plate at the end pose, world frame: root (centre of its hinge edge), normal (toward the wall)."""

    root: np.ndarray
    normal: np.ndarray
    e_w: np.ndarray
    e_l: np.ndarray
    width: float
    length: float
    thickness: float

    def hits(self, p: np.ndarray, r: np.ndarray) -> np.ndarray:
        """Whether capsule points ``p`` (..., 3) of radius ``r`` touch the plate."""
        d = p - self.root
        return ((np.abs(d @ self.normal) <= self.thickness / 2 + r) & (np.abs(d @ self.e_w) <= self.width / 2)
                & (d @ self.e_l >= 0.0) & (d @ self.e_l <= self.length))
