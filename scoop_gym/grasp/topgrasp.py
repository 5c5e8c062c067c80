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
3. **Closure, as SynGrasp closes a hand.** Each finger closes along its synergy/tendon
   reference until one of its phalanges touches something. The joints up to that phalanx
   stop and the distal ones keep closing from there (an adaptive finger wraps); on the
   object the touch is a contact, on the wall or the plate it is not, but the distal
   phalanges close on and may still reach the object. A touch counts where a phalanx meets
   an obstacle: the object within the phalanx's radius, the wall or the plate by more than
   :data:`GRAZE`. The table stops no finger: fingertips pressed onto it lift the wrist (by at
   most :data:`MAX_RISE`, :meth:`TopGraspEvaluator._rise`) and slide along it. The fingers
   close on the object pushed against the plate (:attr:`TopGraspEvaluator.squeeze`), where
   they would have to press it.
4. **Plate contacts.** The fingers press the object onto the plate: rays from the plate's
   object-side face find the object's nearest patch (within :data:`PATCH_DEPTH`); its
   extreme points along the plate's width and length are contacts with the plate normal.
5. **Quality.** The contacts, with their friction (finger pad × object, plate × object), the
   object's mass, the lift's acceleration and the hand's drive limits (each driven finger
   joint's tendon–spring torque where it stopped, the hinge's yield torque, and the moment
   arms of the contacts' normal forces about them) in a
   :class:`~scoop_gym.grasp.quality.GraspContext`, are scored by an index of
   ``QUALITY_METRICS`` (GII by default; ``force_margin`` is force-aware). Every index is
   push-only. A grasp without a finger contact on the object (the plate alone) scores 0 on
   every index: nothing presses the object onto the plate. Objective ``quality + 1/(1 + Δγ)``.

Frames: the object's resting frame is the world (z up, table z = 0, origin at the centre of
its footprint); the wall's inward normal is ``u = (cos γc, sin γc, 0)`` and its face sits
``gap`` beyond the object's farthest point along ``u``. The object is its convex hull
(:class:`~scoop_gym.grasp.convex.ConvexBody`); phalanges are capsules on their centre lines.
The plate's lean at rest (the hinge stop) is neglected: at the end of the slide the wall has
pushed it parallel.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from scoop_gym.control.scripted import LIFT_ACCELERATION
from scoop_gym.design.scoop import DEFAULT_THICKNESS, alignment_term, design_alignment
from scoop_gym.grasp.convex import ConvexBody
from scoop_gym.grasp.quality import DEFAULT_QUALITY, QUALITY_METRICS, GraspContext, cross3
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
BATCH_MEMO = 8192  # designs whose objective evaluate_batch remembers (a GA run draws 1000–3000)
GRAZE = 1e-4  # m: a phalanx must cut 0.1 mm into the wall or plate to be stopped (not just rest on it)
MAX_RISE = 0.010
"""m: how far the wrist rises while the fingers close, at most. The scripted controller eases off upward
(``ScoopGraspController._close``: 4 mm/s per newton of upward push beyond its 3 N stop force) while the tendon
closes; fingertips pressed onto the table by their springs push it up. Measured from the start of the close to
full tendon closure in dynamic trials: 2.4 and 4.8 mm (SSG, OS beside a soup can and an apple), 1.0 and 1.7 mm
(SoftHand, 2C beside an apple and a tuna can), 9.5 mm (2A beside the tuna can, the lowest hand)."""


# The plate's test points (TopGraspEvaluator.evaluate): its corners' signs along its normal, width and length
# axes, in the order (-1, 1) × (-1, 1) × (0, 1), and its tip's 7 points across the width.
_CORNER_SIGNS = np.array([(a, b, c) for a in (-1, 1) for b in (-1, 1) for c in (0, 1)], dtype=float)
_TIP_SPREAD = np.linspace(-1, 1, 7)
_ORIGIN, _IDENTITY = np.zeros(3), np.eye(3)  # a finger's base frame in _close_finger, read-only
_ORIGIN.flags.writeable = _IDENTITY.flags.writeable = False
# The plate's rays (TopGraspEvaluator._plate_contacts): fractions of its width and length.
_PLATE_B, _PLATE_C = (g.ravel() for g in np.meshgrid(np.linspace(-0.5, 0.5, PLATE_GRID[0]),
                                                      np.linspace(0.0, 1.0, PLATE_GRID[1])))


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
        hand_position: {H} origin at the end pose, m; with :attr:`TopGraspEvaluator.squeeze`, relative to the
            object pushed onto the plate (the hand set back from where the slide ended by the object's gap).
        tip_height: height of the plate tip above the table at the end pose, m.
        context: the contacts' friction and the hand's drive limits (None when infeasible).
        finger_angles: each finger's joint angles at the end of the closure, rad, in spec order (empty
            when infeasible).
        rise: how far the wrist rose off the table while the fingers closed, m (at most :data:`MAX_RISE`).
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
    context: GraspContext | None = None
    finger_angles: tuple[np.ndarray, ...] = ()
    rise: float = 0.0

    @property
    def finger_contacts(self) -> int:
        """Contacts made by fingers (not the plate)."""
        return sum(source != "plate" for source in self.contact_sources)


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
        quality: a name in ``QUALITY_METRICS`` (``"gii"``, ``"min_singular_value"``, ``"ferrari_canny"``,
            ``"force_margin"``).
        thickness: plate thickness, m.
    """

    squeeze = True
    """Close the fingers on the object pushed against the plate (see :meth:`evaluate`), not where it stood."""

    def __init__(self, hand: str | HandSpec, obj: ObjectSpec, wall_angle: float, gap: float = NOMINAL_GAP,
                 quality: str = DEFAULT_QUALITY, thickness: float = DEFAULT_THICKNESS):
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
        self._batch_memo: dict[bytes, tuple[float, bool]] = {}
        self.body = ConvexBody(obj.hull_points())
        self.u = np.array([math.cos(wall_angle), math.sin(wall_angle), 0.0])
        self.wall_offset = float((obj.hull_points() @ self.u).max()) + self.gap  # u · p of the wall face
        self.com = np.asarray(obj.com, dtype=float)
        self.char_length = obj.characteristic_length
        self.chains: tuple[FingerChain, ...] = finger_chains(self.spec)
        # PyBullet multiplies the two bodies' coefficients (docs/modelling.md, "Friction").
        self.finger_mu = self.spec.finger_friction * obj.friction
        self.plate_mu = self.spec.scoop_friction * obj.friction
        # Drives: every finger joint, then the scoop hinge. A tendon- or synergy-driven joint presses with
        # τ = k (σ q_closed − q): at full tension, stopped at σ_s of its closure, k |q_closed| (1 − σ_s)
        # (max_torque (1 − σ_s) with the default spring); a passive spring joint is no drive (it yields to
        # its stop); the hinge holds up to its yield torque.
        self._joint_offsets = np.cumsum([0] + [chain.n_joints for chain in self.chains])
        joints = [j for finger in self.spec.fingers for j in finger.joints]
        self._is_drive = np.array([not (j.passive or j.closed == 0.0) for j in joints])
        self._full_torque = np.array([j.spring * abs(j.closed) if drive else 0.0
                                      for j, drive in zip(joints, self._is_drive, strict=True)], dtype=float)
        self.n_drives = len(self._full_torque) + 1
        sigma = np.linspace(0.0, 1.0, SIGMA_STEPS + 1)
        self.tables = tuple(ClosureTable.build(chain, sigma) for chain in self.chains)
        # Per finger and stage f, the points that closing does not move (those at joint f itself, the end of
        # the stopped links): they cannot newly touch anything, so they neither stop nor make contacts.
        self._moving = tuple(tuple(np.ptp(stage[0], axis=0).max(axis=-1) > 1e-12 for stage in table.stages)
                             for table in self.tables)
        # Every finger's first closure stage in one array: one distance query per design.
        stage0 = [table.stages[0] for table in self.tables]
        self._stage0_points = np.concatenate([st[0] for st in stage0], axis=1)
        self._stage0_radii = np.concatenate([st[2] for st in stage0])
        ends = np.cumsum([len(st[1]) for st in stage0])
        self._stage0_slices = [slice(int(e - len(st[1])), int(e)) for e, st in zip(ends, stage0, strict=True)]
        # How far below {H} the freely closing fingers reach at each closure step, so far (z_H points down):
        # the height the wrist must rise to, less its height, to keep them on the table (see _rise).
        self._dive = np.maximum.accumulate((self._stage0_points[..., 2] + self._stage0_radii).max(axis=1))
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
        # The pose's test points are the open hand, the plate's 8 corners and its 14 tip points (see evaluate):
        # their radii, and the corners' signs along (n_s, e_w, e_l), do not depend on the design.
        self._pose_radii = np.concatenate([self._open_radii, np.zeros(len(_CORNER_SIGNS) + 2 * len(_TIP_SPREAD))])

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

        a, b, c = _CORNER_SIGNS.T[:, :, None]  # the corner (a, b, c) is root + a t/2 n_s + b w/2 e_w + c l e_l
        corners = root + a * t / 2 * n_s + b * width / 2 * e_w + c * length * e_l
        tip = root + length * e_l + np.outer(_TIP_SPREAD * width / 2, e_w)
        tip = np.vstack([tip + t / 2 * n_s, tip - t / 2 * n_s])
        local = np.vstack([self._open_points, corners, tip])
        radii = self._pose_radii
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
        # The fingers close on the object where they press it: against the plate. Physical reason: at the end
        # of the slide the plate lies on the wall and the object stands its gap (6–16 mm, less the plate)
        # away; the fingers that are to pinch it must push it there, and an elastic finger presses only as far
        # as its closed shape reaches (k (σ q_closed − q) is 0 at q_closed). A plate beyond the fingertips'
        # reach (the SSG's close 8 mm past OS's face) is pressed by no finger; closing the fingers on the
        # object where it stood counted contacts that cannot push it onto the plate.
        wall_offset = self.wall_offset
        if points and self.squeeze:
            gap = float(min((p - plate.root) @ -n for p in points)) - t / 2  # the object's distance from the face
            shift = -gap * n
            plate = dataclasses.replace(plate, root=plate.root + shift)
            position = position + shift
            wall_offset += float(shift @ self.u)
        levers = [self._plate_levers(plate, point) for point in points]
        torques = np.r_[self._full_torque, self.spec.hinge_yield]
        angles = []
        # {H} at each closure step: the wrist rises off the table as the fingers close (_rise).
        rise = self._rise(height)
        positions = np.repeat(position[None], len(rise), axis=0)
        positions[:, 2] += rise
        world0 = self._stage0_points @ R.T + positions[:, None]
        stage0 = self._touches(world0, self._stage0_radii, plate, wall_offset)
        for fi, chain in enumerate(self.chains):
            p, nn, lev, sigma = self._close_finger(fi, R, positions, plate, wall_offset,
                                                   [a[:, self._stage0_slices[fi]] for a in stage0])
            points.extend(p)
            normals.extend(nn)
            levers.extend(lev)
            sources.extend([chain.name] * len(p))
            start = self._joint_offsets[fi]
            torques[start:start + chain.n_joints] *= 1.0 - sigma
            angles.append(sigma * chain.closed)
        P = np.array(points, dtype=float).reshape(-1, 3)
        N = np.array(normals, dtype=float).reshape(-1, 3)
        sources = tuple(sources)
        mu = np.where(np.array([s == "plate" for s in sources], dtype=bool), self.plate_mu, self.finger_mu)
        context = GraspContext(self.object.mass, mu, np.array(levers, dtype=float).reshape(-1, self.n_drives).T,
                               torques, sources, LIFT_ACCELERATION)
        angles = tuple(angles)
        verdict = DesignEvaluation(True, None, 0.0, 0.0, delta, P, N, sources, position, tip_height, context,
                                   angles, float(rise[-1]))
        quality = self._score(verdict, self._quality)
        objective = quality + float(alignment_term(gamma_h, gamma_s, self.wall_angle))
        return DesignEvaluation(True, None, objective, quality, delta, P, N, sources, position, tip_height, context,
                                angles, float(rise[-1]))

    def quality_of(self, verdict: DesignEvaluation, metric: str) -> float:
        """Another index of ``QUALITY_METRICS`` on a verdict's contacts (the geometry does not depend on it)."""
        if metric not in QUALITY_METRICS:
            raise ValueError(f"unknown grasp quality {metric!r}; valid: {', '.join(QUALITY_METRICS)}")
        return self._score(verdict, QUALITY_METRICS[metric])

    def _score(self, verdict: DesignEvaluation, index) -> float:
        """The index on a feasible verdict's contacts; 0 without a finger contact on the object."""
        if not verdict.feasible or verdict.finger_contacts == 0 or len(verdict.contact_points) < 2:
            return 0.0
        return float(index(verdict.contact_points, verdict.contact_normals, self.com, self.char_length,
                           context=verdict.context))

    def evaluate_batch(self, X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Objectives (n,) and feasibility (n,) of design vectors ``X`` (n, 6).

        Designs seen before are not evaluated again (a GA's crossover of identical parents repeats about one
        design in seven): the verdict is a function of the design alone.
        """
        X = np.asarray(X, dtype=float).reshape(-1, 6)
        scores, feasible = np.empty(len(X)), np.empty(len(X), dtype=bool)
        for i, x in enumerate(X):
            key = x.tobytes()
            hit = self._batch_memo.get(key)
            if hit is None:
                if len(self._batch_memo) >= BATCH_MEMO:
                    self._batch_memo.clear()
                verdict = self.evaluate(x)
                hit = self._batch_memo[key] = (verdict.objective, verdict.feasible)
            scores[i], feasible[i] = hit
        return scores, feasible

    # -- internals ------------------------------------------------------------------------------
    def _infeasible(self, reason, delta, position=None, tip_height=float("nan")) -> DesignEvaluation:
        empty = np.zeros((0, 3))
        pos = np.full(3, np.nan) if position is None else position
        return DesignEvaluation(False, reason, INFEASIBLE_SCORE, 0.0, delta, empty, empty, (), pos, tip_height)

    def _plate_contacts(self, plate: _Plate) -> tuple[list | None, list, list]:
        """The object's patch pressed onto the plate: up to 4 extreme points, plate normal inward.

        Returns ``(None, [], [])`` when the plate cuts into the object (it did not fit).
        """
        b, c = _PLATE_B * plate.width, _PLATE_C * plate.length
        origins = plate.root - plate.thickness / 2 * plate.normal + np.outer(b, plate.e_w) + np.outer(c, plate.e_l)
        t, hit = self.body.ray_entry(origins, -plate.normal)
        if (hit & (t < -1e-4)).any():
            return None, [], []
        hit &= t <= MAX_SQUEEZE
        if not hit.any():
            return [], [], []
        patch = hit & (t <= t[hit].min() + PATCH_DEPTH)
        bs, cs = b[patch], c[patch]
        surface = origins[patch] - t[patch, None] * plate.normal
        keep = sorted({int(np.argmin(bs)), int(np.argmax(bs)), int(np.argmin(cs)), int(np.argmax(cs))})
        points = [surface[i] for i in keep]
        return points, [-plate.normal] * len(points), ["plate"] * len(points)

    def _plate_levers(self, plate: _Plate, point: np.ndarray) -> np.ndarray:
        """A plate contact's lever arms (n_drives,): the moment arm of its normal force about the hinge axis
        (the plate's width axis at its root), which is its distance along the plate; no finger joint."""
        levers = np.zeros(self.n_drives)
        levers[-1] = abs(float((point - plate.root) @ plate.e_l))
        return levers

    def _rise(self, height: float) -> np.ndarray:
        """How far the wrist has risen above its end-of-slide height ``height`` (m) at each closure step, m.

        Physical reason: a fingertip that closing drives into the table does not stop its finger. The SSG's
        open fingers lean 20° away from the plate, so their tips first swing 5.6 mm lower as they close; the
        SoftHand's straight fingers swing down by 64 mm. Pressed onto the table by their springs, they push the
        hand up, and the scripted controller yields to that push while the fingers close (1–9.5 mm in dynamic
        trials, :data:`MAX_RISE`); what the wrist does not yield the fingers slide along the table
        (:meth:`_touches`). The rise is what keeps the freely closing fingers on the table, never undone, at
        most ``MAX_RISE``: fingers that stop on the object earlier would have pushed less, so it is an upper
        bound.
        """
        return np.clip(self._dive - height, 0.0, MAX_RISE)

    def _touches(self, world: np.ndarray, r: np.ndarray, plate: _Plate, wall_offset: float):
        """Distance to the object, facet, touching the object, touching anything, for points (K, m, 3).

        The table stops no phalanx (physical reason: an elastic finger pressed onto the table by its spring
        slides along it, pushing the wrist up, :meth:`_rise`, and sweeps across it, as the dynamic fingers do:
        a finger whose tip is stopped there closes on in the dynamics). Points that would cut into the table
        are moved onto it (the finger lies flat on the table) before the object and obstacles are tested.
        """
        world = world.copy()
        world[..., 2] = np.maximum(world[..., 2], r)
        sd = self.body.signed_distance(world)
        on_object = sd <= r
        reach = r - GRAZE
        blocked = on_object | (world @ self.u >= wall_offset - reach) | plate.hits(world, reach)
        return world, sd, on_object, blocked

    def _close_finger(self, fi: int, R: np.ndarray, positions: np.ndarray, plate: _Plate, wall_offset: float,
                      stage0):
        """Close finger ``fi`` kinematically; its object contacts (points, inward normals, lever arms) and the
        closure fraction σ at which each joint stopped (1 for a joint that closed fully).

        At the first closure step where any phalanx touches something, the joints up to the most
        proximal touching phalanx stop there; the distal joints close on from that step (a more distal
        phalanx touching at the same step stops them at once, in the next pass). A phalanx that
        touches the object makes a contact; the table, the wall and the plate only stop it.
        """
        chain, table = self.chains[fi], self.tables[fi]
        points, normals, levers = [], [], []
        n_joints = chain.n_joints
        joint_origins = np.zeros((n_joints, 3))  # {H}, of the joints stopped so far
        joint_axes = np.zeros((n_joints, 3))
        sigma = np.ones(n_joints)
        f, k0 = 0, 0  # joints [0, f) stopped at closure step k0
        origin, rotation = _ORIGIN, _IDENTITY  # the frame at the end of link f - 1, in {H} (never written to)
        while f < n_joints:
            stage = table.stages[f]
            link, r = stage[1], stage[2]
            if f == 0:
                world, sd, on_object, blocked = stage0
            else:
                local = origin + stage[0][k0:] @ rotation.T
                world, sd, on_object, blocked = self._touches(local @ R.T + positions[k0:, None], r, plate,
                                                              wall_offset)
            moving = self._moving[fi][f]
            on_object, blocked = on_object & moving, blocked & moving
            steps = blocked.any(axis=1)
            k = int(steps.argmax())  # the first step where something touches, if any
            if not steps[k]:
                break  # closed fully
            k_abs = k0 + k
            j = int(link[blocked[k]].min())  # the most proximal touching phalanx
            for m in range(f, j + 1):  # stop joints f..j where they are
                joint_origins[m] = origin + rotation @ stage[3][k_abs, m - f]
                joint_axes[m] = rotation @ stage[4][k_abs, m - f] @ chain.axes[m]
            sigma[f:j + 1] = table.sigma[k_abs]
            touching = on_object[k] & (link == j)
            if touching.any():
                i = int(np.argmin(np.where(touching, sd[k] - r, np.inf)))
                A = self.body.normals[self.body.nearest_facet(world[k, i])]
                point = world[k, i] - sd[k, i] * A
                points.append(point)
                normals.append(-A)
                levers.append(self._finger_levers(fi, point, -A, joint_origins[:j + 1] @ R.T + positions[k_abs],
                                                  joint_axes[:j + 1] @ R.T))
            # The distal joints close on from here.
            new_rotation = rotation @ stage[4][k_abs, j - f]
            origin = origin + rotation @ stage[3][k_abs, j - f] + new_rotation[:, 2] * chain.lengths[j]
            rotation = new_rotation
            f, k0 = j + 1, k_abs
        return points, normals, levers, sigma

    def _finger_levers(self, fi: int, point: np.ndarray, normal: np.ndarray, origins: np.ndarray,
                       axes: np.ndarray) -> np.ndarray:
        """A finger contact's lever arms (n_drives,): the moment arm of its normal force about each joint
        up to its phalanx, ``|a_k · ((p − o_k) × n)|`` (an abduction axis in the plane of the force carries
        little of it); 0 for the other drives."""
        levers = np.zeros(self.n_drives)
        arm = np.abs(np.einsum("ij,ij->i", axes, cross3(point - origins, normal)))
        start = self._joint_offsets[fi]
        levers[start:start + len(arm)] = arm * self._is_drive[start:start + len(arm)]
        return levers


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
        along = d @ self.e_l
        return ((np.abs(d @ self.normal) <= self.thickness / 2 + r) & (np.abs(d @ self.e_w) <= self.width / 2)
                & (along >= 0.0) & (along <= self.length))
