"""ScoopGrasp-v0: one scoop grasp trial per episode."""

from __future__ import annotations

import math
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.utils import EzPickle

from scoop_gym.control.action import ACTION_SIZE, decode_action
from scoop_gym.control.phases import Phase
from scoop_gym.control.pose_grasp import hand_points
from scoop_gym.control.signals import STATE_SIZE
from scoop_gym.design import ORIGINAL_SCOOP, ScoopDesign, resolve_scoop
from scoop_gym.envs import MAX_EPISODE_STEPS
from scoop_gym.hands import get_hand
from scoop_gym.objects import ObjectSpec, resolve_objects
from scoop_gym.perception import GRID_SIZE, DepthCamera, observe_voxels, place_camera
from scoop_gym.scene.scene import Randomization, SceneLayout, draw_layout
from scoop_gym.scene.task import Evaluation, ScoopTask, SuccessCriteria
from scoop_gym.sim import DEFAULT_ENGINE, make_world
from scoop_gym.sim.settings import SolverSettings
from scoop_gym.sim.transforms import matrix_from_quaternion, multiply_quaternions, quaternion_from_euler
from scoop_gym.sim.world import ContactReading, Hand

START_CLEARANCE = 0.015  # m between the hand's lowest point and the object top at the start
START_WALL_DISTANCE = 0.02  # m between the scoop plate (or palm edge) and the wall at the start
SETTLE_TIME = 0.2  # s for the object and the wrist to come to rest before the episode starts
WRIST_LEAD = 0.004  # m the wrist target may run ahead of the hand (anti-windup when blocked)
OBS_MODES = ("state", "voxel")
VOXEL_SHAPE = (1, GRID_SIZE, GRID_SIZE, GRID_SIZE)  # channel, x (into the wall), y, z (up)
_FLOAT32_MAX = float(np.finfo(np.float32).max)


class ScoopGraspEnv(gym.Env, EzPickle):
    """A soft hand with a scoop grasps an object that sits against a wall.

    ## Description
    One episode is one scoop grasp trial (SPEC §2): a soft hand — the two-finger Soft
    ScoopGripper (``hand="ssg"``) or the Pisa/IIT SoftHand (``"softhand"``) — carries a
    scoop plate on its palm. It starts above the object, next to the wall, rotated about
    the vertical so that the plate is parallel to the wall (yaw γc + γs: γs turns the plate
    about the approach axis z_H, which points down). The agent drives
    the wrist and the fingers: approach the wall, slide the scoop down between wall and
    object under force control, close, lift and carry. The reference policy is
    :class:`scoop_gym.control.scripted.ScoopGraspController`.

    ## Action Space
    ``Box(-1, 1, (4,), float32)``: wrist velocity along x_W (into the wall), y_W (along the
    wall), z_W (up), each times 0.2 m/s, and the finger closure σ = (a₃ + 1) / 2 (tendon or
    synergy reference, 0 open, 1 closed). Held for one control step (``control_dt``, 25 ms
    by default).

    ## Observation Space
    ``obs_mode="state"``: ``Box(-inf, inf, (23,), float32)``, SI units, task frame {W}
    (origin on the wall face at table height, x_W into the wall, z_W up); layout in
    :data:`scoop_gym.control.signals.STATE_LAYOUT`: phase one-hot (4), wrist force (3, N)
    and torque (3, N·m) of the 6-axis wrist F/T reading (the external wrench through the
    hand's contacts, docs/modelling.md), hand position (3, m) and
    velocity (3, m/s), closure commanded (1) and measured (1), scoop hinge deflection (1,
    rad), perceived object height and depth (2, m), scoop length (1, m; 0 without a scoop),
    time (1, s).

    ``obs_mode="voxel"``: ``Dict(state=<the above>, voxels=Box(0, 1, (1, 32, 32, 32), float32))``
    (one channel first, as a 3-D convolution takes it).
    The voxels are the vision step of SPEC §2 (:func:`scoop_gym.perception.observe_voxels`):
    a simulated depth camera on the room side sees object and wall before the hand moves in,
    RANSAC removes the table and keeps the wall near the object, and object and wall points
    are voxelized in a 0.32 m cube whose frame follows the estimated wall (x into the wall,
    z up). The grid is captured at reset and stays the same for the episode.

    ## Rewards
    Potential-based shaping on the object's rise toward the lift height (``5 · Δ min(rise,
    h) / h``) plus 10 on success. Each term is in ``info["reward_terms"]``.

    ## Starting State
    The object rests in a stable pose at ``gap`` from the wall, facing it with a random
    yaw (±10°, and a half turn with probability ½), friction ±15 % and mass ±10 % (see
    :class:`scoop_gym.scene.scene.Randomization`). The hand is 2 cm from the wall, its
    lowest point 1.5 cm above the object, fingers open.

    ## Episode End
    Terminated on success (object lifted 6 cm and carried 3 cm from the wall, held for
    0.25 s), when the hand knocks the object before closing (``hit_object``), when the hand
    has risen 3 cm after closing and no longer touches the object (``dropped`` or
    ``slip_during_lift``), or on a physics blow-up (``unstable``). Truncated after ``max_episode_steps`` control steps
    (default 200 = 5 s, :data:`scoop_gym.envs.MAX_EPISODE_STEPS`). ``info["failure_reason"]`` names why an episode
    that ended failed. The id is registered with the same ``max_episode_steps``: the ``TimeLimit`` wrapper of
    ``gym.make`` truncates on the env's own last step (where the env may also terminate: then both flags are set).
    ``gym.make(id, max_episode_steps=N)`` only moves that wrapper (Gymnasium does not pass it on): a smaller N cuts
    episodes short without a ``failure_reason``, a larger one changes nothing. For another cap, construct
    ``ScoopGraspEnv(max_episode_steps=N)``.

    ## Arguments
    - ``hand``: ``"ssg"`` or ``"softhand"``, or a ``HandSpec`` variant of one (``dataclasses.replace`` of it, as
      the sensitivity study makes).
    - ``scoop``: a catalog name (``"1A"``, ``"OS"``, ``"2B"``, …), a ``ScoopDesign``, a dict of
      its fields (SI), or ``None`` / ``"none"`` for no scoop. Default ``"original"``: the hand's
      original scoop (``OS`` on the SSG, none on the SoftHand).
    - ``object``: a built-in object or set name, an ``ObjectSpec``, a YAML or mesh path, or a
      comma-separated list; with several objects one is drawn per reset.
    - ``wall_angle``: γc in rad, or ``None`` to draw it uniformly in [0, 2π) per reset.
    - ``gap``: object-to-wall distance in m, or ``None`` to draw it per reset.
    - ``randomize``: apply the pose/friction/mass randomization (default True), or the ``Randomization`` to
      draw from.
    - ``render_mode``: ``None``, ``"rgb_array"`` (headless: PyBullet's TinyRenderer, MuJoCo's off-screen renderer)
      or ``"human"`` (PyBullet's GUI; refused on MuJoCo).
    - ``obs_mode``: ``"state"`` or ``"voxel"``.
    - ``solver``: :class:`scoop_gym.sim.settings.SolverSettings` (time step, iterations, substeps, friction model).
    - ``max_episode_steps``: control steps before truncation (default 200).
    - ``object_yaw``: the object's yaw in the world, rad, or None (default) for an object that
      faces the wall (yaw = γc, or γc + π at random). With a yaw, the wall stands at
      ``wall_angle − object_yaw`` in the object's own frame: the object–wall pairs of the
      design set (``scoop-gym design``) are replayed with ``object_yaw=0``.
    - ``engine``: the physics engine, ``"pybullet"`` (default) or ``"mujoco"`` (the mujoco extra): the same
      hands, scene, task, observations and rewards (docs/engines.md).
    - ``hand_yaw``: an extra turn of the hand about the vertical, rad, on top of the plate-parallel
      start orientation (default 0). With no scoop it sets the hand pose of a grasp from a chosen
      pose (:class:`scoop_gym.control.pose_grasp.PoseGraspController`, with
      ``criteria=SuccessCriteria(require_wall_contact=False)``).

    ``reset(options={"scoop": ..., "object": ..., "wall_angle": ..., "gap": ..., "object_yaw": ...,
    "hand_yaw": ...})`` changes any of these for that episode and the following ones without rebuilding the env.

    ## Version History
    - v0: initial release. Since then, without a version bump (no outcome of the built-in
      training set changes): ``obs_mode="voxel"``, ``object_yaw`` and ``hand_yaw`` added; the
      ``scoop_did_not_fit`` test allows the tip up to half the height of objects under 2 cm
      (it used to ask for a tip below the table). Physics version 2 (``scoop_gym.sim.settings.PHYSICS_VERSION``):
      360 Hz instead of 240 Hz and a friction pyramid instead of the cone, since outcomes at 240 Hz
      agreed only 93.6 % with a 4× finer step. Registered with ``max_episode_steps``, the env's own cap
      (rollouts unchanged). Physics version 3: the hands from sources (elastic tendon-driven joints
      closing in 1 s, SSG fingers that close onto the original scoop, the SoftHand's URDF kinematics with
      an opposable thumb), a smooth lift, and 200 control steps (5 s) per episode instead of 160. Physics
      version 4: damped finger joints, the settle before an episode on the springs, the SoftHand's palm and
      finger bases from the URDF's palm link. The ``engine`` argument (MuJoCo beside PyBullet; PyBullet's rollouts
      unchanged). The id stays v0 (SPEC's contract); versions 1 and 2 replay at
      commit 13c5f89, version 3 at 3957bcc.
    """

    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": 40}

    def __init__(self, hand: str = "ssg", scoop: Any = "original", object: Any = "cracker_box",
                 wall_angle: float | None = None, gap: float | None = None, randomize: bool | Randomization = True,
                 render_mode: str | None = None, obs_mode: str = "state", solver: SolverSettings | None = None,
                 max_episode_steps: int = MAX_EPISODE_STEPS["ScoopGrasp-v0"], criteria: SuccessCriteria | None = None,
                 object_yaw: float | None = None, hand_yaw: float = 0.0, engine: str = DEFAULT_ENGINE):
        EzPickle.__init__(self, hand, scoop, object, wall_angle, gap, randomize, render_mode, obs_mode, solver,
                          max_episode_steps, criteria, object_yaw, hand_yaw, engine)
        self.hand_spec = get_hand(hand)
        self.hand_name = self.hand_spec.name
        self._open_hand = hand_points(self.hand_spec)  # the open hand's points and radii in {H}, m (start poses)
        if isinstance(scoop, str) and scoop.lower() == "original":
            scoop = ORIGINAL_SCOOP[self.hand_name]
        self.scoop: ScoopDesign | None = resolve_scoop(self.hand_name, scoop)
        self.objects: list[ObjectSpec] = resolve_objects(object)
        self.wall_angle = self._check_angle(wall_angle)
        self.gap = self._check_gap(gap)
        self.object_yaw = self._check_angle(object_yaw)
        self.hand_yaw = self._check_hand_yaw(hand_yaw)
        if render_mode not in (None, *self.metadata["render_modes"]):
            raise ValueError(f"render_mode must be None, 'rgb_array' or 'human', got {render_mode!r}")
        if obs_mode not in OBS_MODES:
            raise ValueError(f"obs_mode must be one of {', '.join(map(repr, OBS_MODES))}, got {obs_mode!r}")
        if max_episode_steps < 1:
            raise ValueError(f"max_episode_steps must be >= 1, got {max_episode_steps}")
        self.render_mode = render_mode
        self.obs_mode = obs_mode
        if isinstance(randomize, Randomization):
            self.randomization = randomize
        else:
            self.randomization = Randomization() if randomize else Randomization.none()
        self.max_episode_steps = int(max_episode_steps)
        self.world = make_world(engine, gui=render_mode == "human", settings=solver)
        self.engine = self.world.engine
        self.control_dt = self.world.settings.control_dt
        self.metadata = {**self.metadata, "render_fps": int(round(1.0 / self.control_dt))}
        self.task = ScoopTask(criteria or SuccessCriteria(), self.control_dt)
        self.action_space = gym.spaces.Box(-1.0, 1.0, (ACTION_SIZE,), np.float32)
        state_space = gym.spaces.Box(-np.inf, np.inf, (STATE_SIZE,), np.float32)
        if obs_mode == "state":
            self.observation_space = state_space
        else:
            grid = gym.spaces.Box(0.0, 1.0, VOXEL_SHAPE, np.float32)
            self.observation_space = gym.spaces.Dict({"state": state_space, "voxels": grid})
        self._voxels: np.ndarray | None = None
        self.camera = DepthCamera()  # the room-side depth camera of obs_mode="voxel"
        self.last_view = None  # the VoxelObservation of the last reset (obs_mode="voxel")
        self.hand: Hand | None = None
        self.layout: SceneLayout | None = None
        self.object: ObjectSpec | None = None
        self._steps = 0
        self._potential = 0.0
        self._contacts: ContactReading | None = None
        self._contact_forces: dict[str, float] = {}
        self._hand_position = np.zeros(3)
        self._hand_velocity = np.zeros(3)

    # -- argument checks -----------------------------------------------------------------------
    @staticmethod
    def _check_angle(wall_angle):
        if wall_angle is None:
            return None
        a = float(wall_angle)
        if not math.isfinite(a):
            raise ValueError(f"wall_angle must be a finite angle in rad or None, got {wall_angle!r}")
        return a

    @staticmethod
    def _check_hand_yaw(hand_yaw):
        a = float(hand_yaw)
        if not math.isfinite(a):
            raise ValueError(f"hand_yaw must be a finite angle in rad, got {hand_yaw!r}")
        return a

    @staticmethod
    def _check_gap(gap):
        if gap is None:
            return None
        g = float(gap)
        if not (math.isfinite(g) and 0.0 <= g <= 0.1):
            raise ValueError(f"gap must be in [0, 0.1] m or None, got {gap!r}")
        return g

    # -- Gymnasium API -------------------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        options = dict(options or {})
        unknown = set(options) - {"scoop", "object", "wall_angle", "gap", "object_yaw", "hand_yaw"}
        if unknown:
            raise ValueError(f"unknown reset option(s) {sorted(unknown)}; use scoop, object, wall_angle, gap, "
                             "object_yaw, hand_yaw")
        if "scoop" in options:
            self.scoop = resolve_scoop(self.hand_name, options["scoop"])
        if "object" in options:
            self.objects = resolve_objects(options["object"])
        if "wall_angle" in options:
            self.wall_angle = self._check_angle(options["wall_angle"])
        if "gap" in options:
            self.gap = self._check_gap(options["gap"])
        if "object_yaw" in options:
            self.object_yaw = self._check_angle(options["object_yaw"])
        if "hand_yaw" in options:
            self.hand_yaw = self._check_hand_yaw(options["hand_yaw"])

        rng = self.np_random
        self.object = self.objects[int(rng.integers(len(self.objects)))] if len(self.objects) > 1 \
            else self.objects[0]
        wall_angle = float(rng.uniform(0.0, 2 * math.pi)) if self.wall_angle is None else self.wall_angle

        self.world.reset_world()
        self.layout = draw_layout(self.object, wall_angle, self.gap, rng, self.randomization, self.object_yaw)
        self.world.add_scene(self.object, self.layout)
        if self.obs_mode == "voxel":
            # Look before the hand is in view. The scene's draws are done: this draw changes nothing physical.
            eye, target = place_camera(self.layout)
            frame = self.world.capture_depth(self.camera, eye, target)
            seen = observe_voxels(frame, eye, np.random.default_rng(int(rng.integers(2**63))))
            self.last_view = seen  # points, planes and grid frame, e.g. to augment the grid
            self._voxels = seen.grid.astype(np.float32)[None]
        self.hand = self._place_hand(self.layout)
        self._step_simulation = self.world.physics_step
        # Let the object settle and the hand hang still, on its springs.
        self.hand.hold(int(round(SETTLE_TIME / self.world.settings.time_step)), self._step_simulation)
        self._read_state()
        self.task.reset(self.layout.to_wall(np.asarray(self._object_pose[0])), self._object_up())
        self._steps = 0
        self._potential = 0.0
        return self._observation(self._state_vector(Phase.APPROACH)), self._info(None, {})

    def step(self, action):
        if self.hand is None:
            raise RuntimeError("call reset() before step()")
        action = np.asarray(action, dtype=float)
        if action.shape != (ACTION_SIZE,):
            raise ValueError(f"action must have shape ({ACTION_SIZE},), got {action.shape}")
        values = action.tolist()
        if not all(map(math.isfinite, values)):
            raise ValueError(f"action must be finite, got {values}")
        velocity_w, sigma = decode_action(values)
        hand, layout = self.hand, self.layout
        # Integrate the wrist target in {W}; keep it within WRIST_LEAD of the hand (anti-windup).
        hand_w = self._hand_w  # read after the last physics step
        target_w = layout.to_wall(hand.target) + velocity_w * self.control_dt
        lead = target_w - hand_w
        norm = math.sqrt(lead.dot(lead))  # numpy.linalg.norm's own formula for a vector
        if norm > WRIST_LEAD:
            target_w = hand_w + lead * (WRIST_LEAD / norm)
        target_w[2] = max(target_w[2], 0.0)
        hand.set_closure(sigma)
        hand.glide_wrist(layout.from_wall(target_w), self.world.settings.substeps, self._step_simulation)
        self._steps += 1

        evaluation = self._evaluate()
        h = self.task.criteria.lift_height
        potential = min(max(evaluation.object_rise, 0.0), h) / h
        terms = {"lift_shaping": 5.0 * (potential - self._potential), "success": 10.0 * evaluation.is_success}
        self._potential = potential
        reward = float(sum(terms.values()))
        terminated = evaluation.terminated
        truncated = not terminated and self._steps >= self.max_episode_steps
        failure = evaluation.failure_reason
        if truncated and not evaluation.is_success:
            failure = self.task.failure_reason()
        obs = self._state_vector(evaluation.phase)
        return self._observation(obs), reward, terminated, truncated, self._info(failure, terms, evaluation)

    def render(self):
        if self.render_mode != "rgb_array" or self.layout is None:
            return None
        return self.world.render_rgb(self.layout)

    def close(self):
        self.world.close()
        self.hand = None

    # -- internals ------------------------------------------------------------------------------
    def _observation(self, state: np.ndarray):
        """The observation of ``obs_mode`` from this step's state vector."""
        if self.obs_mode == "state":
            return state
        return {"state": state, "voxels": self._voxels.copy()}  # a fresh array per step, as Gymnasium asks

    def _place_hand(self, layout: SceneLayout) -> Hand:
        """Build the hand at its start pose: plate parallel to the wall, above the object."""
        scoop = self.scoop
        gamma_s = scoop.gamma_s if scoop is not None else 0.0
        # {H} in a top grasp: z_H down, x_H turned by the hand yaw ψ about the world vertical.
        # γs turns the plate about z_s = z_H, which points down: in the world the plate normal
        # is at ψ − γs, so the plate is parallel to the wall for ψ = γc + γs.
        gamma_h = layout.wall_angle + gamma_s + self.hand_yaw
        orientation = multiply_quaternions(quaternion_from_euler([0, 0, gamma_h]),
                                           quaternion_from_euler([math.pi, 0.0, 0.0]))
        R = matrix_from_quaternion(orientation)
        spec = self.hand_spec
        # The hand's extent toward the wall (x_W) and below the palm, from points of {H}.
        front = [np.array([spec.palm_center_x + sx * spec.palm_size[0] / 2, sy * spec.palm_size[1] / 2, 0.0])
                 for sx in (-1, 1) for sy in (-1, 1)]
        finger_points, finger_radii = self._open_hand
        lowest = _finger_reach(finger_points, finger_radii)
        if scoop is not None:
            # The plate leans toward the wall at rest (hinge_stop): its tip is the front-most point.
            lean = math.sin(spec.hinge_stop) * scoop.length
            n = np.array([math.cos(scoop.gamma_s), math.sin(scoop.gamma_s), 0.0])
            for side in (-1, 1):
                edge = np.array([scoop.dx, scoop.dy, 0.0]) + side * scoop.width / 2 * np.array([-n[1], n[0], 0.0])
                front.append(edge + n * (scoop.thickness / 2 + lean))
            lowest = max(lowest, spec.scoop_mount_z + scoop.length)
        x_w = layout.wall_rotation[:, 0]
        # Place {H} so that its front-most point is START_WALL_DISTANCE from the wall and its
        # centre line passes over the object's centre.
        face_along_wall = max(float((R @ p) @ x_w) for p in front)
        # The open fingers too (their pads' half thickness included): turned by hand_yaw they can lead the palm.
        # For the catalog scoops and no scoop at hand_yaw 0 they never do, so those start poses are unchanged.
        face_along_wall = max(face_along_wall, float(((finger_points @ R.T) @ x_w + finger_radii).max()))
        hand_x = -START_WALL_DISTANCE - face_along_wall
        obj_w = layout.to_wall(layout.object_position)
        hand_w = np.array([hand_x, obj_w[1], layout.object_height + START_CLEARANCE + lowest])
        return self.world.add_hand(spec, scoop, layout.from_wall(hand_w), orientation)

    def _read_state(self) -> None:
        """Read the contacts and the hand's and the object's states once per control step.

        Sets ``self._contacts`` (the :class:`~scoop_gym.sim.world.ContactReading`, wrist wrench included),
        ``self._contact_forces`` (its normal forces, N, for ``info``), ``self._hand_position`` /
        ``self._hand_velocity`` ({H} origin, m, and m/s, world; ``self._hand_w`` the position in {W}), and
        ``self._object_pose`` (centre of mass, m, and principal axes' orientation, xyzw, world).
        """
        hand = self.hand
        self._hand_position = hand.position()
        contacts = self.world.read_contacts(self._hand_position)
        self._contacts = contacts
        self._contact_forces = contacts.forces()
        self._touching_wall = contacts.touching_wall
        self._touching_object = contacts.touching_object
        self._hand_velocity = hand.velocity()
        self._hand_w = self.layout.to_wall(self._hand_position)
        self._object_pose = self.world.object_pose()

    def _object_up(self) -> np.ndarray:
        """The object's body z axis in the world (for its tilt)."""
        return matrix_from_quaternion(self._object_pose[1])[:, 2].copy()

    def _scoop_tip_w(self) -> np.ndarray | None:
        """Centre of the scoop's free edge in {W}, m, or None without a scoop."""
        tip = self.hand.scoop_tip()
        return None if tip is None else self.layout.to_wall(tip)

    def _evaluate(self) -> Evaluation:
        self._read_state()
        hand_pos = self._hand_position
        com_w = self.layout.to_wall(np.array(self._object_pose[0]))
        hand = hand_pos.tolist()
        speeds = (_speed(self.world.object_velocity()), _speed(self._hand_velocity.tolist()))
        finite = all(map(math.isfinite, com_w.tolist())) and all(map(math.isfinite, hand)) \
            and all(map(math.isfinite, self._contact_forces.values()))
        return self.task.update(
            hand_z=hand[2], closure_command=self.hand.sigma, touching_wall=self._touching_wall,
            object_com_w=com_w, object_up=self._object_up, hand_touches_object=self._touching_object,
            scoop_tip_w=self._scoop_tip_w, object_height=self.layout.object_height, max_speed=max(speeds),
            finite=finite,
        )

    def _state_vector(self, phase: Phase) -> np.ndarray:
        """This step's state observation (layout :data:`scoop_gym.control.signals.STATE_LAYOUT`), float32."""
        hand, layout = self.hand, self.layout
        R = layout.wall_rotation
        wrench = self._contacts.wrench
        closure, hinge = hand.closure_and_hinge()
        onehot = [0.0] * _PHASES
        onehot[int(phase)] = 1.0
        values = [*onehot, *(R.T @ wrench[:3]).tolist(), *(R.T @ wrench[3:]).tolist(), *self._hand_w.tolist(),
                  *(R.T @ self._hand_velocity).tolist(), hand.sigma, closure, hinge, layout.object_height,
                  layout.object_depth, 0.0 if self.scoop is None else self.scoop.length, self._steps * self.control_dt]
        # A blow-up ends the episode ("unstable"); its last observation stays finite, also in float32.
        if not (all(map(math.isfinite, values)) and max(map(abs, values)) <= _FLOAT32_MAX):
            values = [v if math.isfinite(v) and abs(v) <= _FLOAT32_MAX else 0.0 for v in values]
        # Computed in float64, rounded to float32 value by value (as astype does).
        return np.array(values, dtype=np.float32)

    def _info(self, failure: str | None, terms: dict, evaluation: Evaluation | None = None) -> dict:
        phase = evaluation.phase if evaluation is not None else Phase.APPROACH
        return {
            "phase": _PHASE_NAMES[phase],
            "is_success": bool(evaluation.is_success) if evaluation is not None else False,
            "failure_reason": failure,
            "contact_forces": dict(self._contact_forces),
            "object": self.object.name if self.object is not None else None,
            "wall_angle": self.layout.wall_angle if self.layout is not None else None,
            "gap": self.layout.gap if self.layout is not None else None,
            "object_rise": evaluation.object_rise if evaluation is not None else 0.0,
            "reward_terms": terms,
        }


_PHASES = len(Phase)
_PHASE_NAMES = {phase: phase.name.lower() for phase in Phase}  # info["phase"], looked up once per step


def _speed(velocity) -> float:
    """Magnitude of a velocity (m/s), for the blow-up test."""
    x, y, z = velocity
    return math.sqrt(x * x + y * y + z * z)


def _finger_reach(points: np.ndarray, radii: np.ndarray) -> float:
    """Lowest point of the open fingers below the palm (z_H), m: their capsules' lowest points (the open hand's
    ``points`` and ``radii`` in {H}, m, of :func:`~scoop_gym.control.pose_grasp.hand_points`)."""
    return max(0.0, float((points[:, 2] + radii).max()))
