"""The MuJoCo world and hand behind the envs (:class:`~scoop_gym.sim.world.World`, ``engine="mujoco"``).

A world's spec is rebuilt per episode (``reset_world``) and compiled when the hand is added; a world keeps its
last compiled scenes (:mod:`~scoop_gym.sim.mujoco.reuse`), and an episode with the same object, hand and scoop
as one of them rewrites that model instead, the model a compile would give. Stepping is ``mj_step`` on one
``MjData``: the same seed gives the same rollout bit for bit on one build of MuJoCo and one CPU.
"""

from __future__ import annotations

import mujoco
import numpy as np

from scoop_gym.sim.mujoco import model as build
from scoop_gym.sim.mujoco.contacts import Surface, pair_parameters
from scoop_gym.sim.mujoco.reuse import KEPT_SCENES, CompiledScene
from scoop_gym.sim.mujoco.soft import SoftPairs
from scoop_gym.sim.settings import SolverSettings
from scoop_gym.sim.world import ContactReading, Hand, World

OWNERS = ("none", "hand", "object", "table", "wall")
_HAND, _OBJECT, _TABLE, _WALL = 1, 2, 3, 4


class MujocoHand(Hand):
    """The hand in a compiled MuJoCo world: the wrist's target, the tendon motor, the readings."""

    def __init__(self, world: MujocoWorld, spec, scoop, layout: build.HandModel, position, orientation):
        self.world = world
        self._start_drives(spec, scoop, position, orientation, world.settings.time_step)
        m = world.model
        self._data = world.data
        self._root = m.body("hand").id
        # The wrist's slides: their velocities are {H}'s (world axes); their servos' ctrl is the target's
        # displacement from the start pose.
        self._slide_velocity = int(m.jnt_dofadr[m.joint("wrist_x").id])
        i = m.actuator("wrist_x").id
        self._wrist_ctrl = self._data.ctrl[i:i + 3]  # a view: writing it commands the servos
        self._fractions: dict[int, np.ndarray] = {}  # substeps -> the glide's k/n, k = 1..n, as a column
        self._start = np.asarray(position, dtype=float)
        qpos = [int(m.jnt_qposadr[m.joint(n).id]) for n in layout.joints]
        self._ctrl = np.array([m.actuator(n).id for n in layout.actuators])
        self._closed = np.asarray(layout.closed, dtype=float)
        active = ~np.asarray(layout.passive, dtype=bool)
        self._active_qpos = np.asarray(qpos)[active]
        self._active_closed = self._closed[active]
        self._hinge_qpos = None if layout.hinge is None else int(m.jnt_qposadr[m.joint(layout.hinge).id])
        self._plate = None if layout.plate_body is None else m.body(layout.plate_body).id
        if layout.hinge is not None:
            self._data.ctrl[m.actuator(layout.hinge).id] = spec.hinge_stop

    def glide_wrist(self, end, substeps: int, step) -> None:
        """:meth:`Hand.glide_wrist` in one loop: the servos' commands written straight into ``ctrl``, and the
        tendon driven only while it moves (a resting tendon leaves the springs' references as they are, and
        MuJoCo has nothing to do before the last step). The same commands, drives and steps as the generic
        loop, so the same rollout bit for bit."""
        path = self._wrist_path(end, substeps)
        ctrl = self._wrist_ctrl
        if self.sigma == self.tendon:
            for command in path:
                ctrl[:] = command
                step()
        else:
            drive = self.drive_step
            for command in path:
                ctrl[:] = command
                drive()
                step()
        self.target = self._start + command

    # -- the hooks of Hand ---------------------------------------------------------------------------
    def _wrist_path(self, end, substeps: int):
        # In the servos' terms, displacements from the start pose; every substep's at once (start + delta·k/n,
        # np.outer's products and the sums, as one at a time).
        start = self.target - self._start
        delta = np.asarray(end, dtype=float) - self.target
        fractions = self._fractions.get(substeps)
        if fractions is None:
            fractions = self._fractions[substeps] = (np.arange(1, substeps + 1) / substeps)[:, None]
        return start + fractions * delta

    def _move_wrist(self, command) -> None:
        self._wrist_ctrl[:] = command

    def _target_of(self, command) -> np.ndarray:
        return self._start + command

    def _drive_fingers(self, moved: bool) -> None:
        # The springs' references are the actuators' ctrl: only a moving tendon changes them.
        if moved:
            self._data.ctrl[self._ctrl] = self.tendon * self._closed

    # -- readings -------------------------------------------------------------------------------
    def position(self) -> np.ndarray:
        return self._data.xpos[self._root].copy()

    def velocity(self) -> np.ndarray:
        i = self._slide_velocity
        return self._data.qvel[i:i + 3].copy()

    def closure_and_hinge(self) -> tuple[float, float]:
        q = self._data.qpos
        closure = float((q[self._active_qpos] / self._active_closed).sum() / self._active_qpos.size)  # np.mean's sum
        return closure, (0.0 if self._hinge_qpos is None else float(q[self._hinge_qpos]))

    def scoop_tip(self) -> np.ndarray | None:
        if self._plate is None:
            return None
        d = self._data
        return d.xpos[self._plate] + d.xmat[self._plate].reshape(3, 3)[:, 2] * self.scoop.length


def _object_moments(obj) -> list[float]:
    """The object's principal moments of inertia at its nominal mass, kg·m² (model.add_object's)."""
    from scoop_gym.objects.body import principal_inertia

    return list(principal_inertia(obj.inertia)[0])


class MujocoWorld(World):
    """A table, a wall, an object and a hand in one MuJoCo model.

    Attributes:
        kept_scenes: how many compiled scenes the world keeps for later episodes with the same object, hand and
            scoop (:mod:`~scoop_gym.sim.mujoco.reuse`; 0: compile every episode).
        scenes_reused: episodes that rewrote a kept scene instead of compiling.

    Args:
        gui: not available (MuJoCo renders off-screen here, ``render_mode="rgb_array"``).
        settings: solver settings (the physics step and control rate; ``cone_friction`` and
            ``solver_iterations`` are PyBullet's and not used: MuJoCo's friction is always its elliptic cone
            (model.new_spec), and Newton's method iterates to MuJoCo's tolerance).
    """

    engine = "mujoco"

    def __init__(self, gui: bool = False, settings: SolverSettings | None = None):
        if gui:
            raise ValueError("render_mode='human' opens PyBullet's GUI; with engine='mujoco' use 'rgb_array'")
        self.settings = settings or SolverSettings()
        self.model = self.data = None
        self._renderer = None
        self._kept: list[CompiledScene] = []  # the last compiled scenes, most recent last
        self._quat, self._velocity = np.zeros(4), np.zeros(6)  # the object's readings' buffers
        self.kept_scenes = KEPT_SCENES
        self.scenes_reused = 0
        self.reset_world()

    def reset_world(self) -> None:
        self._spec = None  # built when a compile needs it (a kept scene needs none)
        self._scene = None  # (object, layout) of add_scene
        self._surfaces: list[Surface] = []
        self.model = self.data = None
        self._pending = False
        self.hand: MujocoHand | None = None
        self._close_renderer()

    def close(self) -> None:
        self._close_renderer()
        self.model = self.data = None

    # -- building ---------------------------------------------------------------------------------
    def add_scene(self, obj, layout) -> None:
        if self._scene is not None:
            raise RuntimeError("this world has a scene already; reset_world() first")
        if self.hand is not None:  # the hand's readings are bound to the model it was compiled in
            raise RuntimeError("add the scene before the hand (reset_world() first)")
        # Built and compiled when first used: in a trial the hand follows at once, and one compile builds both
        # (or a kept scene serves, and nothing is built).
        self._scene = (obj, layout)
        self._pending = True

    def _spec_with_scene(self) -> mujoco.MjSpec:
        """This episode's spec, the scene in it (built on first use)."""
        if self._spec is None:
            from scoop_gym.objects.body import ROLLING_FRICTION, SPINNING_FRICTION
            from scoop_gym.scene.scene import TABLE_FRICTION, WALL_FRICTION, WALL_HALF, wall_centre

            self._spec = build.new_spec(self.settings)
            if self._scene is not None:
                obj, layout = self._scene
                self._surfaces += build.add_table_and_wall(self._spec, layout, WALL_HALF, wall_centre(layout),
                                                           TABLE_FRICTION, WALL_FRICTION)
                self._surfaces += build.add_object(self._spec, obj, layout, ROLLING_FRICTION, SPINNING_FRICTION)
        return self._spec

    def add_hand(self, spec, scoop, position, orientation) -> MujocoHand:
        if self.hand is not None:
            raise RuntimeError("this world has a hand already; reset_world() first")
        kept = self._kept_scene(spec, scoop, position, orientation)
        if kept is not None:
            hand = kept.hand
        else:
            hand = build.add_hand(self._spec_with_scene(), spec, scoop, position, orientation)
            self._surfaces += hand.surfaces
            self._compile()
            if self._scene is not None:
                self._keep(CompiledScene(self._scene[0], spec, scoop, self.model, hand, list(self._surfaces),
                                         _object_moments(self._scene[0]), self.settings.time_step, self.data,
                                         self._soft))
        self.hand = MujocoHand(self, spec, scoop, hand, position, orientation)
        return self.hand

    def _kept_scene(self, spec, scoop, position, orientation) -> CompiledScene | None:
        """The kept scene of this object, hand and scoop rewritten for this episode (now this world's model and
        data), or None."""
        from scoop_gym.scene.scene import wall_centre

        if self._scene is None:
            return None
        obj, layout = self._scene
        for k, kept in enumerate(self._kept):
            if kept.matches(obj, spec, scoop):
                data = kept.place(layout, wall_centre(layout), position, orientation)
                if data is None:
                    return None
                self._kept.append(self._kept.pop(k))
                self._surfaces = list(kept.surfaces)
                kept.soft.start(data)
                self._start(kept.model, data, kept.soft)
                self.scenes_reused += 1
                return kept
        return None

    def _keep(self, scene: CompiledScene) -> None:
        self._kept.append(scene)
        excess = len(self._kept) - max(self.kept_scenes, 0)
        if excess > 0:
            del self._kept[:excess]

    def _ready(self) -> None:
        """Compile a scene added since the last compile (a world without its hand, read or stepped)."""
        if self._pending:
            self._compile()

    def _compile(self) -> None:
        """Add the contact pairs and compile: a fresh model and data (with the scene at rest, the hand open)."""
        spec = self._spec_with_scene()
        for pair in list(spec.pairs):
            spec.delete(pair)
        surfaces = self._surfaces
        dt = self.settings.time_step
        for i, a in enumerate(surfaces):
            for b in surfaces[i + 1:]:
                if {a.owner, b.owner} in ({"table", "wall"},) or a.owner == b.owner:
                    continue
                spec.add_pair(geomname1=a.geom, geomname2=b.geom, **pair_parameters(a, b, dt))
        m = spec.compile()
        data = mujoco.MjData(m)
        mujoco.mj_forward(m, data)
        self._start(m, data)

    def _start(self, m, data, soft: SoftPairs | None = None) -> None:
        """Make ``m`` and ``data`` (after ``mj_forward``: the scene at rest, the hand open) this world's, with
        ``soft``, its soft pairs started for ``data`` (None: new ones)."""
        self._pending = False
        self._close_renderer()
        self.model, self.data = m, data
        surfaces = self._surfaces
        # The pairs' parameters act from the first step's contacts.
        self._soft = SoftPairs(m, data, surfaces) if soft is None else soft
        owner = np.zeros(m.ngeom, dtype=np.int8)
        plate = [False] * m.ngeom
        for s in surfaces:
            gid = m.geom(s.geom).id
            owner[gid] = OWNERS.index(s.owner)
            plate[gid] = s.plate
        self._owner, self._owner_list, self._plate_list = owner, owner.tolist(), plate
        self._object = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "object")  # −1: a hand alone, no scene
        # The hand's bodies (the wrist's carriers too, which touch nothing), for the wrench; none before the hand.
        root = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "wrist_x")
        self._hand_root = root
        bodies = np.flatnonzero(m.body_rootid == root) if root >= 0 else np.zeros(0, dtype=int)
        # A slice where they are consecutive (they are: the hand is built last): the same rows, no gather.
        consecutive = len(bodies) and bodies[-1] - bodies[0] == len(bodies) - 1
        self._hand_bodies = slice(int(bodies[0]), int(bodies[-1]) + 1) if consecutive else bodies
        self._step = self._stepper()

    def _stepper(self):
        """One physics step: ``mj_step``, and once per control period (``settings.substeps`` steps) the soft
        pairs follow MuJoCo's inverse weights (:meth:`~scoop_gym.sim.mujoco.soft.SoftPairs.track`). Part of
        the step, so that whatever drives the world (the env, a raw replay) steps the same physics."""
        model, data, step, track, period = self.model, self.data, mujoco.mj_step, self._soft.track, \
            self.settings.substeps
        count = 0

        def physics_step() -> None:
            nonlocal count
            step(model, data)
            count += 1
            if count == period:
                count = 0
                track(data)
        return physics_step

    @property
    def physics_step(self):
        self._ready()
        return self._step

    # -- readings -------------------------------------------------------------------------------
    def read_contacts(self, origin) -> ContactReading:
        """This step's contacts. The wrench is MuJoCo's own sum of the contact forces on the hand's bodies
        (``cfrc_ext`` after ``mj_rnePostConstraint``; the wrist has no equality constraint that would add to
        it), moved to {H}'s origin; the normal forces per pair of bodies come from the contacts' constraint
        forces (the normal row of each elliptic contact; an excluded contact has no rows). Scalar Python: a
        step has 0-30 contacts, too few for numpy's per-call cost."""
        self._ready()
        m, d = self.model, self.data
        n = d.ncon
        sums = [0.0] * 5  # hand_wall, hand_object, scoop_object, object_table, object_wall
        touching_wall = touching_object = False
        wrench = np.zeros(6)
        if n:
            contacts = d.contact
            geoms = contacts.geom[:n].tolist()
            addresses = contacts.efc_address[:n].tolist()
            efc = d.efc_force  # an elliptic contact's first row is its normal
            normals = [float(efc[a]) if a >= 0 else 0.0 for a in addresses]
            owner, plate = self._owner_list, self._plate_list
            touches_hand = False
            for (g1, g2), normal in zip(geoms, normals, strict=True):
                a, b = owner[g1], owner[g2]
                if a == _HAND or b == _HAND:
                    touches_hand = True
                    other = b if a == _HAND else a
                    if other == _WALL:
                        touching_wall = True
                        sums[0] += normal
                    elif other == _OBJECT:
                        touching_object = True
                        sums[1] += normal
                        if plate[g1] or plate[g2]:
                            sums[2] += normal
                elif a == _OBJECT or b == _OBJECT:
                    other = b if a == _OBJECT else a
                    if other == _TABLE:
                        sums[3] += normal
                    elif other == _WALL:
                        sums[4] += normal
            if touches_hand:
                mujoco.mj_rnePostConstraint(m, d)
                tx, ty, tz, fx, fy, fz = d.cfrc_ext[self._hand_bodies].sum(axis=0).tolist()
                cx, cy, cz = d.subtree_com[self._hand_root].tolist()
                ox, oy, oz = np.asarray(origin, dtype=float).tolist()
                rx, ry, rz = cx - ox, cy - oy, cz - oz  # the torques are about the hand tree's centre of mass
                wrench[:] = (fx, fy, fz, tx + ry * fz - rz * fy, ty + rz * fx - rx * fz, tz + rx * fy - ry * fx)
        hand_wall, hand_object, scoop_object, object_table, object_wall = sums
        scoop = scoop_object if self.hand is not None and self.hand.scoop is not None else None
        return ContactReading(hand_wall, hand_object, scoop, object_table, object_wall, touching_wall,
                              touching_object, wrench)

    def object_pose(self) -> tuple:
        self._ready()
        d, i = self.data, self._object
        quat = self._quat
        mujoco.mju_mat2Quat(quat, d.ximat[i])
        w, x, y, z = quat.tolist()
        return tuple(d.xipos[i].tolist()), (x, y, z, w)

    def object_velocity(self) -> tuple:
        self._ready()
        velocity = self._velocity
        mujoco.mj_objectVelocity(self.model, self.data, mujoco.mjtObj.mjOBJ_BODY, self._object, velocity, 0)
        return tuple(velocity[3:].tolist())  # (angular, linear) at the centre of mass, world axes

    # -- images ---------------------------------------------------------------------------------
    def capture_depth(self, camera, eye, target, up=(0.0, 0.0, 1.0)):
        from scoop_gym.sim.mujoco.render import ray_depth

        self._ready()
        return ray_depth(self.model, self.data, camera, eye, target, up)

    def render_rgb(self, layout) -> np.ndarray:
        from scoop_gym.sim.mujoco.render import side_view

        self._ready()
        if self._renderer is None:
            self._renderer = mujoco.Renderer(self.model, 240, 320)
        return side_view(self._renderer, self.data, layout)

    def _close_renderer(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    def __del__(self):
        try:
            self._close_renderer()
        except Exception:  # interpreter shutdown: the GL context may be gone already
            pass

